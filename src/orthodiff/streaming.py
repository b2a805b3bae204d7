"""Deprecated location of :class:`orthodiff.discrete.fir.FIRStream`.

Every stream now sits next to its filter (``orthodiff.discrete.fir.FIRStream``,
``orthodiff.discrete.iir.IIRStream``, ...); create one with ``f.stream()``.  This module keeps
the old import path for one release.
"""

from .discrete.fir import FIRStream

__all__ = ["FIRStream"]
