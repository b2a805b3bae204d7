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

The table is what :data:`PROVIDERS` register today; this module names none of the classes
(the notch filter of the detection application included): a type is found through the
registry of :mod:`orthodiff._format`.

Floats are written by :mod:`json` with ``repr`` (the shortest string that reads back to the
same float64), so a round trip is exact: the taps are equal bit for bit.

Reading is safe on untrusted text: every malformed document is a ValueError naming the key
and the rule, and sizes are bounded before anything is allocated
(:data:`orthodiff._format.LIMITS`: at most 2**26 characters and 2**22 values of text, nesting
32, strings 256 characters, integers below 2**1023, design degree N <= 1000, derivative
order <= 64, 2**21 FIR taps, 2**14 recursive integer taps of polynomial degree < 128, 64 IIR
sections, 128 state-variable states).  Data realised from a stored design (taps, sections,
matrices, integer taps, delay) are recomputed from it and must agree to a relative 1e-6
(ValueError; an :class:`ExportMismatchWarning` beyond 1e-9) unless the document declares
``"method": "custom"``; a loaded unstable IIR or state-variable filter warns
(``UnstableIIRWarning``) as ``to_iir`` does.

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
            f"type={_format.short_repr(kind)} is unknown; it must be one of "
            f"{_format.registered_types()}"
        )
    return cls


def from_dict(d: dict):
    """Rebuild any design or filter from its dict, dispatching on ``d["type"]``.

    The class registered for the type (importing :data:`PROVIDERS` if it is not registered
    yet) rebuilds the object with its own ``from_dict``, which checks the rest of the dict.

    Parameters
    ----------
    d : dict
        ``obj.to_dict()`` output, e.g. read from a JSON file.

    Returns
    -------
    object
        A design (``Jacobi``, ``Laguerre``, ``Hermite``) or a filter (``FIRFilter``,
        ``IIRFilter``, ...), equal to the one written.

    Raises
    ------
    ValueError
        If ``d`` is not a dict, is not JSON data within :data:`orthodiff._format.LIMITS`
        (:func:`orthodiff._format.check_document`), its type is unknown, or the class refuses
        its content; every entry is checked (type, range, size) before anything is allocated,
        and realised data (taps, sections, matrices, delay) stored with a design must be
        those the design realises (see the class's ``from_dict``).

    Examples
    --------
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
    kind = d.get("type")
    cls = _cls_for(kind)
    try:
        return cls.from_dict(d)
    except (TypeError, KeyError, IndexError, AttributeError, OverflowError, RecursionError,
            MemoryError) as exc:
        # every from_dict checks its entries; this is the net for a rule one of them missed
        raise ValueError(
            f"type={kind!r} document is malformed ({type(exc).__name__}: "
            f"{_format.short_repr(str(exc), 200)})"
        ) from None


def from_json(s: str | bytes):
    """Rebuild a design or filter from a JSON string written by ``to_json()``.

    Parameters
    ----------
    s : str or bytes
        JSON text of one object (``obj.to_json()`` or :func:`to_json`).

    Returns
    -------
    object
        As :func:`from_dict`; floats read back bit for bit.

    Raises
    ------
    ValueError
        If ``s`` is not text, not valid JSON (``NaN`` and ``Infinity`` included), longer or
        deeper than :data:`orthodiff._format.LIMITS` allow, or :func:`from_dict` refuses it.

    Examples
    --------
    >>> import orthodiff as od
    >>> d = od.Jacobi(alpha=3, beta=3, N=1, T=3.6e-3)
    >>> od.from_json(d.to_json()) == d
    True
    """
    return from_dict(_format.loads(s))


def to_json(obj, **kwargs) -> str:
    """``json.dumps(obj.to_dict(), allow_nan=False, **kwargs)`` (e.g. ``indent=2``).

    The same text as ``obj.to_json(**kwargs)``; floats are written as their shortest repr,
    so :func:`from_json` rebuilds the object exactly.

    Parameters
    ----------
    obj : object
        Anything with a ``to_dict()`` method (a design or a filter).
    **kwargs
        Passed to :func:`json.dumps`.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        If ``obj`` has no ``to_dict``, or its dict holds NaN or inf.

    Examples
    --------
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

    Parameters
    ----------
    obj : DiscreteFilter
        A realisation with a C form (FIR, IIR, state-variable, recursive, notch).
    name : str
        Prefix of the files and of the C symbols (``name_state``, ``name_init``,
        ``name_step``): a C identifier of at most 51 characters, neither a keyword nor
        reserved, nor (case-insensitively) the name of a standard C header such as ``math``
        (see :func:`orthodiff._c99.check_c_name`).

    Returns
    -------
    dict of str to str
        File name to source text.

    Raises
    ------
    ValueError
        If ``obj`` has no ``to_c`` (e.g. a continuous design: discretise it first), or
        ``name`` is not a valid C name.

    Examples
    --------
    >>> import orthodiff as od
    >>> f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
    >>> sorted(od.export.to_c(f, "djac"))
    ['djac.c', 'djac.h']
    >>> od.export.to_c(f.differentiator, "djac")
    Traceback (most recent call last):
    ...
    ValueError: obj=Jacobi(alpha=2.0, beta=2.0, N=0, T=0.01, theta='min-delay') has no C form (to_c)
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
    """Deprecated: ``d.to_dict()`` (a DeprecationWarning names it).

    Examples
    --------
    >>> import warnings, orthodiff as od
    >>> d = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2)
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     old = design_to_dict(d)
    >>> old == d.to_dict(), str(caught[0].message)
    (True, 'orthodiff.export.design_to_dict is deprecated; use d.to_dict()')
    """
    _deprecated("design_to_dict", "d.to_dict()")
    return d.to_dict()


def design_from_dict(d: dict, *, check: bool = True):
    """Deprecated: ``orthodiff.Differentiator.from_dict(d, check=check)``.

    Parameters
    ----------
    d : dict
        ``design.to_dict()`` output.
    check : bool
        Warn (``ExportMismatchWarning``) if the rebuilt design realises another theta,
        delay or cutoff than stored.

    Examples
    --------
    >>> import warnings, orthodiff as od
    >>> d = od.Laguerre(alpha=3, N=1, T=6e-4)
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     same = design_from_dict(d.to_dict()) == d
    >>> same, caught[0].category.__name__
    (True, 'DeprecationWarning')
    """
    from .families.base import Differentiator

    _deprecated("design_from_dict", "orthodiff.Differentiator.from_dict(d)")
    return Differentiator.from_dict(d, check=check)


def filter_to_dict(fir) -> dict:
    """Deprecated: ``fir.to_dict()``.

    Examples
    --------
    >>> import warnings, orthodiff as od
    >>> f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     old = filter_to_dict(f)
    >>> old == f.to_dict(), str(caught[0].message)
    (True, 'orthodiff.export.filter_to_dict is deprecated; use fir.to_dict()')
    """
    _deprecated("filter_to_dict", "fir.to_dict()")
    return fir.to_dict()


def fir_from_dict(d: dict):
    """Deprecated: ``orthodiff.FIRFilter.from_dict(d)``.

    Examples
    --------
    >>> import warnings, numpy as np, orthodiff as od
    >>> f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     g = fir_from_dict(f.to_dict())
    >>> bool(np.array_equal(g.taps, f.taps)), caught[0].category.__name__
    (True, 'DeprecationWarning')
    """
    from .discrete.fir import FIRFilter

    _deprecated("fir_from_dict", "orthodiff.FIRFilter.from_dict(d)")
    return FIRFilter.from_dict(d)


def fir_to_c(fir, name: str) -> dict[str, str]:
    """Deprecated: ``fir.to_c(name)``.

    Parameters
    ----------
    fir : FIRFilter
        The filter.
    name : str
        Prefix of the C files and symbols.

    Examples
    --------
    >>> import warnings, orthodiff as od
    >>> f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     src = fir_to_c(f, "djac")
    >>> src == f.to_c("djac"), str(caught[0].message)
    (True, 'orthodiff.export.fir_to_c is deprecated; use fir.to_c(name)')
    """
    _deprecated("fir_to_c", "fir.to_c(name)")
    return fir.to_c(name)


def check_c_name(name) -> str:
    """Deprecated: :func:`orthodiff._c99.check_c_name` (the C helpers are a leaf module).

    >>> import warnings, orthodiff as od
    >>> with warnings.catch_warnings(record=True) as w:
    ...     warnings.simplefilter("always")
    ...     od.export.check_c_name("djac")
    'djac'
    >>> w[0].category.__name__
    'DeprecationWarning'
    """
    from ._c99 import check_c_name as check

    _deprecated("check_c_name", "orthodiff._c99.check_c_name")
    return check(name)
