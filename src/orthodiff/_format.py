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

import json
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
    it, e.g. because it was written by a version of orthodiff with another definition."""


def register(kind: str):
    """Class decorator: ``cls.from_dict`` rebuilds objects whose dict has ``"type": kind``."""

    def deco(cls):
        other = _REGISTRY.get(kind)
        if other is not None and other.__qualname__ != cls.__qualname__:
            raise ValueError(f"type={kind!r} is already registered by {other.__qualname__}")
        _REGISTRY[kind] = cls
        return cls

    return deco


def lookup(kind: str):
    """The class registered for ``kind``, or None."""
    return _REGISTRY.get(kind)


def registered_types() -> tuple[str, ...]:
    """The type names registered so far (modules register on import)."""
    return tuple(sorted(_REGISTRY))


def jsonable(v: Any) -> Any:
    """Python scalars for numpy scalars (json refuses np.float64 in some versions).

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
    """``d[key]``, or a ValueError naming the missing key and the keys present."""
    if key not in d:
        raise ValueError(f"{what} dict has no {key!r} entry (keys: {sorted(d)})")
    return d[key]


def check_type(d, expected: str | tuple[str, ...]) -> str:
    """The ``"type"`` of dict ``d`` if it is one of ``expected`` and its format version is
    readable, else a ValueError."""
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
    cutoff than the stored ``info`` (relative tolerance 1e-9)."""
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
    trip is bit-exact; NaN/inf are refused (they are not JSON)."""
    return json.dumps(d, allow_nan=False, **kwargs)


def loads(s) -> Any:
    """``json.loads`` with a ValueError naming the problem for text that is not JSON."""
    try:
        return json.loads(s)
    except (TypeError, json.JSONDecodeError) as exc:
        raise ValueError(f"not valid JSON: {exc}") from None
