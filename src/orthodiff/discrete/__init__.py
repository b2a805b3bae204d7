"""Discrete realisations of the continuous differentiators.

One module per realisation, each with its design function, filter, stream, dict and C form:
:mod:`~orthodiff.discrete.fir` (thesis 3.2.1), :mod:`~orthodiff.discrete.iir` and
:mod:`~orthodiff.discrete.svf` (3.2.2), :mod:`~orthodiff.discrete.recursive` (3.2.3);
:mod:`~orthodiff.discrete.base` holds the shared interface and
:mod:`~orthodiff.discrete.analysis` the error norm J (3.12).  Only ``base`` and ``fir`` are
imported with the package; the other modules load on first use
(``orthodiff.discrete.IIRFilter`` etc.).

Examples
--------
>>> import orthodiff.discrete as odd
>>> odd.IIRFilter.__module__, issubclass(odd.RecursiveJacobi, odd.DiscreteFilter)
('orthodiff.discrete.iir', True)
"""

import importlib

from .base import Cost, DiscreteFilter
from .fir import FIRFilter

_LAZY = {
    "IIRFilter": "iir",
    "StateVariableFilter": "svf",
    "HighGainDifferentiator": "svf",
    "RecursiveJacobi": "recursive",
    "StateOverflowError": "recursive",
    "QuantizationWarning": "recursive",
    "QuantisationWarning": "recursive",
    "error_norm": "analysis",
    "IrregularEstimate": "irregular",
    "IrregularStream": "irregular",
    "GapWarning": "irregular",
}


def __getattr__(name):
    if name in _LAZY:
        return getattr(importlib.import_module(f"orthodiff.discrete.{_LAZY[name]}"), name)
    raise AttributeError(f"module 'orthodiff.discrete' has no attribute {name!r}")


__all__ = ["Cost", "DiscreteFilter", "FIRFilter", *sorted(_LAZY)]
