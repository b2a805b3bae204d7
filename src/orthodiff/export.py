"""The front door of serialisation: rebuild any design or filter from its JSON or dict, and
write any realisation's C99 source.

Every serialisable class owns its dict form (``to_dict``/``from_dict``) and its C form
(``to_c``) and registers its ``"type"`` in :mod:`orthodiff._format` when its module is
imported; this module only dispatches.  Nothing in the core imports it.

===============  ==========================================================
``"jacobi"``     :class:`orthodiff.Jacobi`
``"laguerre"``   :class:`orthodiff.Laguerre`
``"hermite"``    :class:`orthodiff.Hermite`
``"fir"``        :class:`orthodiff.discrete.fir.FIRFilter`
``"iir"``        :class:`orthodiff.discrete.iir.IIRFilter`
``"svf"``        :class:`orthodiff.discrete.svf.StateVariableFilter`
``"recursive"``  :class:`orthodiff.discrete.recursive.RecursiveJacobi`
``"notch"``      :class:`orthodiff.detection.notch.NotchFilter`
===============  ==========================================================

Floats are written by :mod:`json` with ``repr`` (the shortest string that reads back to the
same float64), so a round trip is exact: the taps are equal bit for bit.

Examples
--------
>>> import numpy as np, orthodiff as od
>>> f = od.Jacobi(alpha=2, beta=2, N=1, T=1e-2).discretize(1e-3, order=1)
>>> g = od.from_json(f.to_json())
>>> bool(np.array_equal(g.taps, f.taps)), g.differentiator == f.differentiator
(True, True)
"""

from __future__ import annotations

import importlib
import warnings

from . import _format
from ._format import FORMAT_VERSION, ExportMismatchWarning

__all__ = [
    "FORMAT_VERSION",
    "ExportMismatchWarning",
    "from_dict",
    "from_json",
    "to_c",
    "to_json",
    # deprecated aliases of the objects' own methods, kept for one release
    "design_from_dict",
    "design_to_dict",
    "filter_to_dict",
    "fir_from_dict",
    "fir_to_c",
]

# The packages whose modules register serialisable types when imported.  They are imported on
# the first lookup of a type not registered yet, so that ``from_json`` works in a fresh
# interpreter without importing the realisations at ``import orthodiff``.
PROVIDERS = (
    "orthodiff.families",
    "orthodiff.discrete.fir",
    "orthodiff.discrete.iir",
    "orthodiff.discrete.svf",
    "orthodiff.discrete.recursive",
    "orthodiff.detection",
)


def _cls_for(kind):
    cls = _format.lookup(kind) if isinstance(kind, str) else None
    if cls is None:
        for mod in PROVIDERS:
            importlib.import_module(mod)
        cls = _format.lookup(kind) if isinstance(kind, str) else None
    if cls is None:
        raise ValueError(
            f"type={kind!r} is unknown; it must be one of {_format.registered_types()}"
        )
    return cls


def from_dict(d: dict):
    """Rebuild any design or filter from its dict, dispatching on ``d["type"]``.

    >>> import orthodiff as od
    >>> d = od.Laguerre(alpha=3, N=1, T=6e-4)
    >>> od.export.from_dict(d.to_dict()) == d
    True
    >>> od.export.from_dict({"type": "spline"})
    Traceback (most recent call last):
    ...
    ValueError: type='spline' is unknown; it must be one of (...)
    """
    if not isinstance(d, dict):
        msg = f"expected a dict with a 'type' key, got {type(d).__name__}"
        raise ValueError(msg)  # noqa: TRY004 - the house rule: bad input is a ValueError
    return _cls_for(d.get("type")).from_dict(d)


def from_json(s: str | bytes):
    """Rebuild a design or filter from a JSON string written by ``to_json()``.

    >>> import orthodiff as od
    >>> d = od.Jacobi(alpha=3, beta=3, N=1, T=3.6e-3)
    >>> od.from_json(d.to_json()) == d
    True
    """
    return from_dict(_format.loads(s))


def to_json(obj, **kwargs) -> str:
    """``json.dumps(obj.to_dict(), allow_nan=False, **kwargs)`` (e.g. ``indent=2``).

    >>> import orthodiff as od
    >>> print(od.export.to_json(od.Laguerre(alpha=3, N=0, T=1e-3), indent=1)[:22])
    {
     "type": "laguerre",
    """
    to_dict = getattr(obj, "to_dict", None)
    if to_dict is None:
        raise ValueError(f"obj={obj!r} has no to_dict()")
    return _format.dumps(to_dict(), **kwargs)


def to_c(obj, name: str) -> dict[str, str]:
    """C99 sources ``{"name.h": ..., "name.c": ...}`` of any realisation (``obj.to_c(name)``).

    >>> import orthodiff as od
    >>> f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
    >>> sorted(od.export.to_c(f, "djac"))
    ['djac.c', 'djac.h']
    """
    method = getattr(obj, "to_c", None)
    if method is None:
        raise ValueError(f"obj={obj!r} has no C form (to_c)")
    return method(name)


# ---------------------------------------------------------------------- deprecated aliases


def _deprecated(old: str, new: str) -> None:
    warnings.warn(f"orthodiff.export.{old} is deprecated; use {new}", DeprecationWarning,
                  stacklevel=3)


def design_to_dict(d) -> dict:
    """Deprecated: ``d.to_dict()``."""
    _deprecated("design_to_dict", "d.to_dict()")
    return d.to_dict()


def design_from_dict(d: dict, *, check: bool = True):
    """Deprecated: ``orthodiff.Differentiator.from_dict(d)``."""
    from .families.base import Differentiator

    _deprecated("design_from_dict", "orthodiff.Differentiator.from_dict(d)")
    return Differentiator.from_dict(d, check=check)


def filter_to_dict(fir) -> dict:
    """Deprecated: ``fir.to_dict()``."""
    _deprecated("filter_to_dict", "fir.to_dict()")
    return fir.to_dict()


def fir_from_dict(d: dict):
    """Deprecated: ``orthodiff.FIRFilter.from_dict(d)``."""
    from .discrete.fir import FIRFilter

    _deprecated("fir_from_dict", "orthodiff.FIRFilter.from_dict(d)")
    return FIRFilter.from_dict(d)


def fir_to_c(fir, name: str) -> dict[str, str]:
    """Deprecated: ``fir.to_c(name)``."""
    _deprecated("fir_to_c", "fir.to_c(name)")
    return fir.to_c(name)


def check_c_name(name) -> str:
    """Deprecated: :func:`orthodiff._c99.check_c_name`."""
    from ._c99 import check_c_name as check

    return check(name)
