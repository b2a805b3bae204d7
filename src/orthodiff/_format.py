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

from ._validation import OrthodiffWarning

__all__ = [
    "FORMAT_VERSION",
    "ExportMismatchWarning",
    "check_realised",
    "check_type",
    "dumps",
    "jsonable",
    "loads",
    "lookup",
    "register",
    "registered_types",
    "require",
]

#: Version of the dict layout written by orthodiff (stored as ``"format_version"``).
FORMAT_VERSION = 1

_REGISTRY: dict[str, type] = {}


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
        If ``d`` is not a dict, its type is not one of ``expected``, or its format version is
        not an integer <= :data:`FORMAT_VERSION`.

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
    kind = d.get("type")
    exp = (expected,) if isinstance(expected, str) else expected
    if kind not in exp:
        raise ValueError(f"type={kind!r} must be one of {exp}")
    version = d.get("format_version", FORMAT_VERSION)
    if not isinstance(version, int) or version > FORMAT_VERSION:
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
        try:
            now = float(getattr(obj, key))
        except ValueError:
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
    """``json.loads`` with a ValueError naming the problem for text that is not JSON.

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
        If ``s`` is not text or not valid JSON.

    Examples
    --------
    >>> loads('{"type": "fir"}')
    {'type': 'fir'}
    >>> loads("{type: fir}")
    Traceback (most recent call last):
    ...
    ValueError: not valid JSON: Expecting property name enclosed in double quotes: ...
    """
    import json

    try:
        return json.loads(s)
    except (TypeError, json.JSONDecodeError) as exc:
        raise ValueError(f"not valid JSON: {exc}") from None
