"""Leaf helpers of the dict/JSON format shared by every serialisable object, and the type
registry that :func:`orthodiff.export.from_dict` dispatches on.

Each module that defines a serialisable class registers it here when it is imported
(``@register("fir")``); nothing in this module knows the classes.

Examples
--------
>>> from orthodiff._format import check_type
>>> check_type({"type": "fir", "format_version": 1}, "fir")
'fir'
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np

from ._validation import OrthodiffWarning, warn

__all__ = [
    "FORMAT_VERSION",
    "LIMITS",
    "MISMATCH_RTOL",
    "REALISED_RTOL",
    "ExportMismatchWarning",
    "check_document",
    "check_realised",
    "check_realised_arrays",
    "check_type",
    "dumps",
    "get_int",
    "get_matrix",
    "get_number",
    "get_str",
    "get_vector",
    "jsonable",
    "loads",
    "lookup",
    "register",
    "registered_types",
    "require",
    "short_repr",
]

#: Version of the dict layout written by orthodiff (stored as ``"format_version"``).
FORMAT_VERSION = 1

_REGISTRY: dict[str, type] = {}

#: Bounds on what a document may hold, checked before anything is allocated from it: a
#: larger value is a ValueError naming the key and the bound.  ``document_chars`` and
#: ``items`` bound the JSON text and its number of values (so parsing it needs at most a few
#: hundred MB); ``depth``, ``string_chars`` and ``int_bits`` every value in it (an integer
#: of up to 1023 bits converts to a finite float); the others the parameters that size the
#: arrays a filter or design allocates: the polynomial degree ``N`` of a design, a derivative
#: ``order``, the ``taps`` of an FIR filter, the ``integer_taps`` of a recursive filter (whose
#: sequence must be a polynomial of at most ``degree`` in the tap index: loading costs
#: ``integer_taps * degree`` exact integer operations), the ``sections`` of an IIR filter
#: (its direct form has at most ``2 * sections`` poles) and the ``states`` of a
#: state-variable filter.
LIMITS = {
    "document_chars": 2**26,
    "items": 2**22,
    "depth": 32,
    "string_chars": 256,
    "int_bits": 1023,
    "N": 1000,
    "order": 64,
    "taps": 2**21,
    "integer_taps": 2**14,
    "degree": 128,
    "sections": 64,
    "states": 128,
}

#: Relative agreement (to the largest magnitude of each array) of realised data with the
#: data recomputed from the stored design: beyond it, an :class:`ExportMismatchWarning`
#: (the file was written by a version of orthodiff whose arithmetic differs).
REALISED_RTOL = 1e-9
#: Beyond this relative disagreement the realised data do not come from the stored design:
#: a ValueError (unless the document declares ``"method": "custom"``).
MISMATCH_RTOL = 1e-6


class ExportMismatchWarning(OrthodiffWarning):
    """A loaded design realises different values (theta, delay, cutoff) from those stored with
    it, e.g. because it was written by a version of orthodiff with another definition.

    Issued by :func:`check_realised`, which ``Differentiator.from_dict`` calls on the
    ``"realised"`` entry of the dict (relative tolerance 1e-9).

    Examples
    --------
    >>> import warnings, orthodiff as od
    >>> d = od.Laguerre(alpha=3, N=1, T=6e-4).to_dict()
    >>> d["realised"]["delay"] = 1e-3          # as if written with another definition
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     _ = od.Differentiator.from_dict(d)
    >>> caught[0].category.__name__
    'ExportMismatchWarning'
    >>> print(caught[0].message)
    the loaded Laguerre realises delay=0.0016583592135001259, the stored value is 0.001; ...
    """


def register(kind: str):
    """Class decorator: ``cls.from_dict`` rebuilds objects whose dict has ``"type": kind``.

    Each serialisable class registers itself when its module is imported, so the front door
    (:func:`orthodiff.export.from_dict`) finds it by :func:`lookup` without importing it by
    name.  Registering the same class again (a module reload) is allowed; another class under
    a taken ``kind`` is an error.

    Parameters
    ----------
    kind : str
        The value of the ``"type"`` key the class writes in ``to_dict``.

    Returns
    -------
    callable
        The decorator; it returns the class unchanged.

    Raises
    ------
    ValueError
        If ``kind`` is already registered by a class of another name.

    Examples
    --------
    >>> import orthodiff.discrete.fir        # registers "fir" on import
    >>> @register("fir")
    ... class Spline:
    ...     pass
    Traceback (most recent call last):
    ...
    ValueError: type='fir' is already registered by FIRFilter
    """

    def deco(cls):
        other = _REGISTRY.get(kind)
        if other is not None and other.__qualname__ != cls.__qualname__:
            raise ValueError(f"type={kind!r} is already registered by {other.__qualname__}")
        _REGISTRY[kind] = cls
        return cls

    return deco


def lookup(kind: str):
    """The class registered for ``kind``, or None.

    Only modules imported so far have registered (:func:`orthodiff.export.from_dict` imports
    the providers before giving up).

    Examples
    --------
    >>> import orthodiff.discrete.fir
    >>> lookup("fir").__name__, lookup("spline")
    ('FIRFilter', None)
    """
    return _REGISTRY.get(kind)


def registered_types() -> tuple[str, ...]:
    """The type names registered so far (modules register on import), sorted.

    Examples
    --------
    >>> import orthodiff.discrete.fir, orthodiff.discrete.iir
    >>> {"fir", "iir"} <= set(registered_types())
    True
    """
    return tuple(sorted(_REGISTRY))


def jsonable(v: Any) -> Any:
    """Python scalars for numpy scalars (json refuses np.float64 in some versions).

    Other values are returned unchanged; numpy booleans become ``bool``.

    Examples
    --------
    >>> jsonable(np.float64(0.5)), jsonable(np.int64(3)), jsonable("x")
    (0.5, 3, 'x')
    """
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v)
    return v


def short_repr(v, limit: int = 80) -> str:
    """A bounded ``repr`` for messages: nested values and long strings or lists are elided
    (:mod:`reprlib`), so a hostile document never makes a huge or recursive message.

    Parameters
    ----------
    v : object
        Any value.
    limit : int
        Longest result, in characters.

    Returns
    -------
    str

    Examples
    --------
    >>> short_repr(list(range(100)))
    '[0, 1, 2, 3, 4, 5, ...]'
    >>> len(short_repr("x" * 10**6)) <= 80
    True
    """
    import reprlib

    r = reprlib.Repr()
    r.maxstring = limit
    r.maxother = limit
    r.maxlevel = 3
    text = r.repr(v)
    return text if len(text) <= limit else text[: limit - 3] + "..."


_JSON_SCALARS = (str, bool, type(None))


def check_document(d, what: str = "document") -> None:
    """Refuse (ValueError) a document that is not JSON data within :data:`LIMITS`.

    Walks the whole value without recursion and checks, naming the path of the first
    offence: only dicts with string keys, lists (or tuples), strings, bools, None and real
    numbers; nesting at most ``LIMITS["depth"]``; strings and keys at most
    ``LIMITS["string_chars"]`` characters; numbers finite (JSON has no NaN or infinity, and
    orthodiff never writes them) and integers below ``2**LIMITS["int_bits"]`` in magnitude;
    at most ``LIMITS["items"]`` values in all.

    Parameters
    ----------
    d : object
        The decoded document.
    what : str
        Its name in the messages.

    Raises
    ------
    ValueError
        For the first value that breaks a rule.

    Examples
    --------
    >>> check_document({"type": "fir", "taps": [1.0, 2]})
    >>> check_document({"type": "fir", "taps": [1.0, float("nan")]})
    Traceback (most recent call last):
    ...
    ValueError: document['taps'][1]=nan must be a finite number (JSON has no NaN or infinity)
    """
    import numbers

    max_depth = LIMITS["depth"]
    max_chars = LIMITS["string_chars"]
    big = 1 << LIMITS["int_bits"]
    budget = LIMITS["items"]
    stack = [(d, what, 0)]
    count = 0
    while stack:
        v, path, depth = stack.pop()
        count += 1
        if count > budget:
            raise ValueError(f"{what} holds more than {budget} values; the limit is "
                             f"LIMITS['items']={budget}")
        if isinstance(v, dict):
            if depth >= max_depth:
                raise ValueError(f"{path} is nested deeper than {max_depth} levels "
                                 "(LIMITS['depth'])")
            if count + len(v) > budget:
                raise ValueError(f"{what} holds more than {budget} values; the limit is "
                                 f"LIMITS['items']={budget}")
            for k, item in v.items():
                if not isinstance(k, str) or len(k) > max_chars:
                    raise ValueError(f"{path} has the key {short_repr(k)}: keys must be "
                                     f"strings of at most {max_chars} characters")
                stack.append((item, f"{path}[{k!r}]", depth + 1))
        elif isinstance(v, (list, tuple)):
            if depth >= max_depth:
                raise ValueError(f"{path} is nested deeper than {max_depth} levels "
                                 "(LIMITS['depth'])")
            if count + len(v) > budget:
                raise ValueError(f"{path} holds {len(v)} values; the limit is "
                                 f"LIMITS['items']={budget}")
            kinds = set(map(type, v))
            if (kinds <= {float} and all(map(math.isfinite, v))) or (
                    kinds == {int} and max(map(abs, v)) < big):  # numbers only: at C speed
                count += len(v)
                continue
            for i, item in enumerate(v):
                stack.append((item, f"{path}[{i}]", depth + 1))
        elif isinstance(v, str):
            if len(v) > max_chars:
                raise ValueError(f"{path}={short_repr(v)} is longer than {max_chars} "
                                 "characters (LIMITS['string_chars'])")
        elif isinstance(v, _JSON_SCALARS):
            pass
        elif isinstance(v, numbers.Integral):
            if abs(int(v)) >= big:
                raise ValueError(f"{path}={short_repr(v)} is too large: integers must be "
                                 f"below 2**{LIMITS['int_bits']} in magnitude")
        elif isinstance(v, numbers.Real):
            if not math.isfinite(float(v)):
                raise ValueError(f"{path}={v!r} must be a finite number (JSON has no NaN or "
                                 "infinity)")
        else:
            raise ValueError(f"{path} is a {type(v).__name__}: a document holds only dicts, "
                             "lists, strings, numbers, booleans and null")


_REQUIRED = object()


def _get(d: dict, key: str, what: str, default):
    if key in d:
        return d[key]
    if default is _REQUIRED:
        raise ValueError(f"{what} dict has no {key!r} entry (keys: {short_repr(sorted(d))})")
    return default


def _is_number(v) -> bool:
    import numbers

    return isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_))


def _as_float(v) -> float:
    try:
        return float(v)
    except OverflowError:
        return math.inf


def get_number(d: dict, key: str, what: str, default=_REQUIRED, *, none: bool = False):
    """``d[key]`` as a finite float (``default`` if absent; ``None`` allowed with ``none``).

    Parameters
    ----------
    d : dict
        A dict read from JSON.
    key : str
        The entry.
    what : str
        What ``d`` describes, for the messages.
    default : object, optional
        Returned if ``key`` is absent (omitted: the key is required).
    none : bool
        Whether ``null`` is a valid value (returned as None).

    Returns
    -------
    float or None

    Raises
    ------
    ValueError
        If the entry is missing, or not a finite real number (bools are not numbers).

    Examples
    --------
    >>> get_number({"ts": 1e-3}, "ts", "fir")
    0.001
    >>> get_number({"ts": [1e-3]}, "ts", "fir")
    Traceback (most recent call last):
    ...
    ValueError: fir: ts=[0.001] must be a finite number
    """
    v = _get(d, key, what, default)
    if v is None and (none or default is None):
        return None
    if v is default and default is not _REQUIRED:
        return v
    if not _is_number(v):
        raise ValueError(f"{what}: {key}={short_repr(v)} must be a finite number")
    f = _as_float(v)
    if not math.isfinite(f):
        raise ValueError(f"{what}: {key}={short_repr(v)} must be a finite number")
    return f


def get_int(d: dict, key: str, what: str, lo: int, hi: int, default=_REQUIRED, *,
            none: bool = False):
    """``d[key]`` as an int in ``[lo, hi]`` (``default`` if absent; ``None`` with ``none``).

    Parameters
    ----------
    d, key, what, default, none
        As in :func:`get_number`.
    lo, hi : int
        The admissible range (bools and integral floats are not integers).

    Returns
    -------
    int or None

    Raises
    ------
    ValueError
        If the entry is missing, not an integer, or out of range.

    Examples
    --------
    >>> get_int({"order": 1}, "order", "fir", 0, 64)
    1
    >>> get_int({"order": 10**9}, "order", "fir", 0, 64)
    Traceback (most recent call last):
    ...
    ValueError: fir: order=1000000000 must be an integer in [0, 64]
    """
    import numbers

    v = _get(d, key, what, default)
    if v is None and (none or default is None):
        return None
    if v is default and default is not _REQUIRED:
        return v
    if (isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Integral)
            or not lo <= int(v) <= hi):
        raise ValueError(f"{what}: {key}={short_repr(v)} must be an integer in [{lo}, {hi}]")
    return int(v)


def get_str(d: dict, key: str, what: str, choices=None, default=_REQUIRED, *,
            none: bool = False):
    """``d[key]`` as a string (one of ``choices`` if given; ``None`` allowed with ``none``).

    Parameters
    ----------
    d, key, what, default, none
        As in :func:`get_number`.
    choices : iterable of str, optional
        The admissible values.

    Returns
    -------
    str or None

    Raises
    ------
    ValueError
        If the entry is missing, not a string, or not one of ``choices``.

    Examples
    --------
    >>> get_str({"method": "zoh"}, "method", "fir", ("zoh", "foh"))
    'zoh'
    >>> get_str({"method": ["zoh"]}, "method", "fir", ("zoh", "foh"))
    Traceback (most recent call last):
    ...
    ValueError: fir: method=['zoh'] must be one of ('zoh', 'foh')
    """
    v = _get(d, key, what, default)
    if v is None and (none or default is None):
        return None
    if v is default and default is not _REQUIRED:
        return v
    if choices is not None:
        if not isinstance(v, str) or v not in choices:
            raise ValueError(f"{what}: {key}={short_repr(v)} must be one of {tuple(choices)}")
    elif not isinstance(v, str):
        raise ValueError(f"{what}: {key}={short_repr(v)} must be a string")
    return v


def get_vector(d: dict, key: str, what: str, max_len: int, *, min_len: int = 1,
               integer: bool = False, default=_REQUIRED, none: bool = False):
    """``d[key]``, a list of ``min_len..max_len`` numbers, as a float64 array (a list of
    ints with ``integer``); the length is checked before anything is allocated.

    Parameters
    ----------
    d, key, what, default, none
        As in :func:`get_number`.
    max_len, min_len : int
        The admissible number of entries.
    integer : bool
        Entries must be integers (returned as a list of Python ints, exact).

    Returns
    -------
    ndarray or list of int or None

    Raises
    ------
    ValueError
        If the entry is missing, not a list, of the wrong length, or holds a non-number.

    Examples
    --------
    >>> get_vector({"taps": [1, -1]}, "taps", "fir", 10)
    array([ 1., -1.])
    >>> get_vector({"taps": [1, "x"]}, "taps", "fir", 10)
    Traceback (most recent call last):
    ...
    ValueError: fir: taps[1]='x' must be a number (taps is a list of numbers)
    """
    v = _get(d, key, what, default)
    if v is None and (none or default is None):
        return None
    if not isinstance(v, (list, tuple)):
        raise ValueError(f"{what}: {key}={short_repr(v)} must be a list of numbers")
    if not min_len <= len(v) <= max_len:
        need = f"{min_len}" if min_len == max_len else f"{min_len} to {max_len}"
        raise ValueError(f"{what}: {key} has {len(v)} entries; it must have {need}")
    ok = (lambda x: isinstance(x, int) and not isinstance(x, bool)) if integer else _is_number
    fast = {int} if integer else {int, float}
    for i, x in enumerate(v if not set(map(type, v)) <= fast else ()):  # else all fine
        if not ok(x):
            kind = ("an integer", "integers") if integer else ("a number", "numbers")
            raise ValueError(f"{what}: {key}[{i}]={short_repr(x)} must be {kind[0]} ({key} is "
                             f"a list of {kind[1]})")
    if integer:
        return [int(x) for x in v]
    try:
        out = np.array(v, dtype=np.float64)
    except OverflowError:
        out = np.array([math.inf])
    if not np.all(np.isfinite(out)):
        raise ValueError(f"{what}: {key} must hold finite numbers")
    return out


def get_matrix(d: dict, key: str, what: str, max_rows: int, max_cols: int, *,
               cols: int | None = None, default=_REQUIRED, none: bool = False,
               empty: bool = False):
    """``d[key]``, a list of equal-length lists of numbers, as a 2-D float64 array (at most
    ``max_rows`` x ``max_cols``, or exactly ``cols`` columns).

    Parameters
    ----------
    d, key, what, default, none
        As in :func:`get_number`.
    max_rows, max_cols : int
        The largest admissible shape.
    cols : int, optional
        The exact number of columns.
    empty : bool
        Accept ``[]`` (no rows: a ``(0, cols)`` array; needs ``cols``).

    Returns
    -------
    ndarray or None

    Raises
    ------
    ValueError
        If the entry is missing, not a non-empty list of equal-length lists of numbers, or
        too large.

    Examples
    --------
    >>> get_matrix({"A": [[1, 0], [0, 1]]}, "A", "svf", 4, 4).shape
    (2, 2)
    >>> get_matrix({"A": [[1, 0], [0]]}, "A", "svf", 4, 4)
    Traceback (most recent call last):
    ...
    ValueError: svf: A[1] has 1 entries; it must have 2
    """
    v = _get(d, key, what, default)
    if v is None and (none or default is None):
        return None
    if empty and cols is not None and isinstance(v, (list, tuple)) and not v:
        return np.zeros((0, cols))
    if not isinstance(v, (list, tuple)) or not v:
        raise ValueError(f"{what}: {key}={short_repr(v)} must be a non-empty list of rows")
    if len(v) > max_rows:
        raise ValueError(f"{what}: {key} has {len(v)} rows; at most {max_rows} are allowed")
    first = v[0]
    n = cols if cols is not None else (len(first) if isinstance(first, (list, tuple)) else 0)
    if not 1 <= n <= max_cols:
        raise ValueError(f"{what}: {key}[0] must be a list of 1 to {max_cols} numbers")
    rows = []
    for i, row in enumerate(v):
        rows.append(get_vector({f"{key}[{i}]": row}, f"{key}[{i}]", what, n, min_len=n))
    return np.array(rows)


def check_realised_arrays(what: str, pairs, *, custom_hint: str) -> None:
    """Compare realised data stored in a document with those recomputed from its design.

    For each ``(key, stored, recomputed)``: a different shape, or a difference beyond
    :data:`MISMATCH_RTOL` times the largest magnitude of ``recomputed`` (of ``ts`` for
    scalars given with a scale), is a ValueError; beyond :data:`REALISED_RTOL` an
    :class:`ExportMismatchWarning` (written by a version with other rounding).

    Parameters
    ----------
    what : str
        The document's type, for the messages.
    pairs : iterable of (str, array_like, array_like, float or None)
        Key, stored value, recomputed value and the scale of the comparison (None: the
        largest magnitude of the recomputed value, at least the smallest normal float).
    custom_hint : str
        How to load data that deliberately differ from the design (e.g. declare
        ``"method": "custom"``), appended to the error.

    Raises
    ------
    ValueError
        If a stored value does not come from the design.

    Examples
    --------
    >>> check_realised_arrays("fir", [("delay", 1e-3, 1e-3, 1e-4)], custom_hint="")
    >>> check_realised_arrays("fir", [("delay", 0.123, 1e-3, 1e-4)], custom_hint="hint")
    Traceback (most recent call last):
    ...
    ValueError: fir: the stored delay=0.123 is not what the stored design realises (0.001, ...
    """
    for key, stored, now, scale in pairs:
        s = np.asarray(stored)
        n = np.asarray(now)
        if s.shape != n.shape:
            raise ValueError(
                f"{what}: the stored {key} has shape {s.shape}, the stored design realises "
                f"shape {n.shape}; {custom_hint}"
            )
        if n.size == 0:
            continue
        ref = float(np.max(np.abs(n))) if scale is None else float(scale)
        ref = max(ref, np.finfo(float).tiny)
        err = float(np.max(np.abs(s - n))) / ref
        if err > MISMATCH_RTOL:
            shown = short_repr(s.tolist() if s.ndim else s.item())
            exp = short_repr(n.tolist() if n.ndim else n.item())
            raise ValueError(
                f"{what}: the stored {key}={shown} is not what the stored design realises "
                f"({exp}, relative difference {err:.3g} > {MISMATCH_RTOL}); {custom_hint}"
            )
        if err > REALISED_RTOL:
            warn(
                f"{what}: the stored {key} differs from what the stored design realises by "
                f"{err:.3g} (relative, > {REALISED_RTOL}); the file was probably written by "
                "another version of orthodiff; the stored values are used",
                ExportMismatchWarning,
            )


def require(d: dict, key: str, what: str):
    """``d[key]``, or a ValueError naming the missing key and the keys present.

    Parameters
    ----------
    d : dict
        A dict read from JSON.
    key : str
        The entry needed.
    what : str
        What ``d`` describes (e.g. its type ``"fir"``), for the message.

    Returns
    -------
    object
        ``d[key]``.

    Raises
    ------
    ValueError
        If ``key`` is not in ``d``.

    Examples
    --------
    >>> require({"ts": 1e-3}, "ts", "fir")
    0.001
    >>> require({"ts": 1e-3}, "taps", "fir")
    Traceback (most recent call last):
    ...
    ValueError: fir dict has no 'taps' entry (keys: ['ts'])
    """
    if key not in d:
        raise ValueError(f"{what} dict has no {key!r} entry (keys: {sorted(d)})")
    return d[key]


def check_type(d, expected: str | tuple[str, ...]) -> str:
    """The ``"type"`` of dict ``d`` if it is one of ``expected`` and its format version is
    readable, else a ValueError.

    A dict without ``"format_version"`` counts as the current :data:`FORMAT_VERSION`; a newer
    version than this orthodiff writes is refused.

    Parameters
    ----------
    d : dict
        A dict read from JSON.
    expected : str or tuple of str
        The type name(s) the caller can rebuild.

    Returns
    -------
    str
        ``d["type"]``.

    Raises
    ------
    ValueError
        If ``d`` is not a dict, breaks :func:`check_document`, its type is not one of
        ``expected``, or its format version is not an integer in ``1..FORMAT_VERSION``.

    Examples
    --------
    >>> check_type({"type": "iir"}, ("fir", "iir"))
    'iir'
    >>> check_type({"type": "iir"}, "fir")
    Traceback (most recent call last):
    ...
    ValueError: type='iir' must be one of ('fir',)
    >>> check_type({"type": "fir", "format_version": 99}, "fir")
    Traceback (most recent call last):
    ...
    ValueError: format_version=99 is newer than this orthodiff understands (1); upgrade orthodiff
    """
    if not isinstance(d, dict):
        msg = f"expected a dict with a 'type' key, got {type(d).__name__}"
        raise ValueError(msg)  # noqa: TRY004 - the house rule: bad input is a ValueError
    check_document(d)
    kind = d.get("type")
    exp = (expected,) if isinstance(expected, str) else expected
    if not isinstance(kind, str) or kind not in exp:
        raise ValueError(f"type={short_repr(kind)} must be one of {exp}")
    version = d.get("format_version", FORMAT_VERSION)
    if isinstance(version, bool) or not isinstance(version, int) or version < 1:
        raise ValueError(
            f"format_version={short_repr(version)} must be an integer from 1 to "
            f"{FORMAT_VERSION}"
        )
    if version > FORMAT_VERSION:
        raise ValueError(
            f"format_version={version!r} is newer than this orthodiff understands "
            f"({FORMAT_VERSION}); upgrade orthodiff"
        )
    return kind


def check_realised(obj, info: dict, stacklevel: int = 3) -> None:
    """Warn (:class:`ExportMismatchWarning`) where ``obj`` realises another theta, delay or
    cutoff than the stored ``info`` (relative tolerance 1e-9).

    Parameters
    ----------
    obj : object
        The rebuilt object; ``float(obj.theta)`` etc. are compared (an attribute whose
        ``float()`` raises ValueError, such as an undefined cutoff, counts as NaN).
    info : dict
        The stored values; keys missing or ``None`` are not checked.
    stacklevel : int
        Passed to :func:`warnings.warn` (3: the caller of the function that calls this one).

    Examples
    --------
    >>> import warnings
    >>> from types import SimpleNamespace
    >>> check_realised(SimpleNamespace(theta=0.5), {"theta": 0.5, "delay": None})  # silent
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     check_realised(SimpleNamespace(theta=0.5), {"theta": 0.6})
    >>> print(caught[0].message)
    the loaded SimpleNamespace realises theta=0.5, the stored value is 0.6; ...
    """
    for key in ("theta", "delay", "cutoff"):
        stored = info.get(key)
        if stored is None:
            continue
        if not _is_number(stored) or not math.isfinite(_as_float(stored)):
            raise ValueError(f"realised {key}={short_repr(stored)} must be a finite number "
                             "or null")
        try:
            now = float(getattr(obj, key))
        except (ValueError, ArithmeticError):  # undefined, or overflows for extreme params
            now = math.nan
        if not math.isclose(now, float(stored), rel_tol=1e-9, abs_tol=1e-300):
            warnings.warn(
                f"the loaded {type(obj).__name__} realises {key}={now!r}, the stored value is "
                f"{stored!r}; the file was probably written by another version of orthodiff",
                ExportMismatchWarning,
                stacklevel=stacklevel,
            )


def dumps(d: dict, **kwargs) -> str:
    """``json.dumps(d, allow_nan=False, **kwargs)``: floats as their shortest repr, so a round
    trip is bit-exact; NaN/inf are refused (they are not JSON).

    Parameters
    ----------
    d : dict
        A JSON-ready dict (``to_dict()`` output).
    **kwargs
        Passed to :func:`json.dumps` (e.g. ``indent=2``).

    Returns
    -------
    str

    Raises
    ------
    ValueError
        If ``d`` holds NaN or inf (the :mod:`json` error).

    Examples
    --------
    >>> s = dumps({"ts": 0.1, "taps": [1 / 3]})
    >>> s
    '{"ts": 0.1, "taps": [0.3333333333333333]}'
    >>> loads(s)["taps"][0] == 1 / 3
    True
    >>> dumps({"x": float("nan")})
    Traceback (most recent call last):
    ...
    ValueError: Out of range float values are not JSON compliant...
    """
    import json

    return json.dumps(d, allow_nan=False, **kwargs)


def loads(s) -> Any:
    """``json.loads`` within :data:`LIMITS`, with a ValueError naming the problem for text
    that is not JSON, too long, too deeply nested or holding NaN/Infinity.

    The text is at most ``LIMITS["document_chars"]`` characters with at most
    ``LIMITS["items"]`` values (counted before parsing); the value it decodes is checked by
    :func:`check_document` when a ``from_dict`` reads it (through :func:`check_type`).
    ``NaN``, ``Infinity`` and ``-Infinity`` (which :mod:`json` would accept but are not JSON,
    and which orthodiff never writes) are refused.

    Parameters
    ----------
    s : str or bytes
        JSON text.

    Returns
    -------
    object
        The decoded value (a dict for orthodiff's files).

    Raises
    ------
    ValueError
        If ``s`` is not text, not valid JSON, or breaks a limit.

    Examples
    --------
    >>> loads('{"type": "fir"}')
    {'type': 'fir'}
    >>> loads("{type: fir}")
    Traceback (most recent call last):
    ...
    ValueError: not valid JSON: Expecting property name enclosed in double quotes: ...
    >>> loads('{"ts": NaN}')
    Traceback (most recent call last):
    ...
    ValueError: not valid JSON: NaN is not a JSON number (orthodiff writes only finite numbers)
    """
    import json

    if isinstance(s, (bytes, bytearray)):
        sep = b","
    elif isinstance(s, str):
        sep = ","
    else:
        raise ValueError(f"JSON text must be str or bytes, got {type(s).__name__}")
    if len(s) > LIMITS["document_chars"]:
        raise ValueError(f"the JSON text has {len(s)} characters; the limit is "
                         f"LIMITS['document_chars']={LIMITS['document_chars']}")
    if s.count(sep) >= LIMITS["items"]:
        raise ValueError(f"the JSON text holds more than {LIMITS['items']} values "
                         "(LIMITS['items'])")

    def constant(name):
        raise ValueError(f"{name} is not a JSON number (orthodiff writes only finite numbers)")

    try:
        out = json.loads(s, parse_constant=constant)
    except RecursionError:
        raise ValueError(f"not valid JSON: nested deeper than {LIMITS['depth']} levels "
                         "(LIMITS['depth'])") from None
    except (TypeError, ValueError) as exc:  # JSONDecodeError and UnicodeDecodeError included
        raise ValueError(f"not valid JSON: {str(exc)[:200]}") from None
    return out
