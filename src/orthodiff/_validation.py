"""Shared input checks: every failure is a ``ValueError`` naming the value and the rule."""

from __future__ import annotations

import math
import numbers

import numpy as np

__all__ = [
    "NAN_POLICIES",
    "OrthodiffWarning",
    "WindowRoundingWarning",
    "TruncationWarning",
    "check_real",
    "check_positive",
    "check_order",
    "check_int",
    "check_axis",
    "check_choice",
    "warn",
]


#: The NaN policies of every filter's ``apply`` and ``stream``: ``"raise"`` refuses non-finite
#: input, ``"propagate"`` makes exactly the outputs whose window holds one NaN.  Estimators,
#: which may drop samples, also accept ``"omit"``.
NAN_POLICIES = ("raise", "propagate")


class OrthodiffWarning(UserWarning):
    """Base class of the warnings emitted by orthodiff."""


class WindowRoundingWarning(OrthodiffWarning):
    """A window was rounded to whole samples; the realised values differ from the request."""


class TruncationWarning(OrthodiffWarning):
    """An infinite kernel was truncated in a way that deserves attention."""


def warn(message: str, category: type[Warning]) -> None:
    """``warnings.warn`` attributed to the first caller outside orthodiff, however deep in the
    library the warning arises."""
    import os
    import sys
    import warnings

    pkg = os.path.dirname(os.path.abspath(__file__))
    level = 2  # 1 would be this function, 2 its caller
    frame = sys._getframe(1)
    while frame is not None and os.path.abspath(frame.f_code.co_filename).startswith(pkg):
        frame = frame.f_back
        level += 1
    warnings.warn(message, category, stacklevel=level)


def check_real(name: str, value) -> float:
    """Return ``value`` as a finite float or raise ``ValueError`` naming it."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name}={value!r} must be a real number")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name}={value!r} must be finite")
    return v


def check_positive(name: str, value) -> float:
    v = check_real(name, value)
    if v <= 0:
        raise ValueError(f"{name}={value!r} must be > 0")
    return v


def check_int(name: str, value, minimum: int = 0) -> int:
    """Integers (and integral floats such as 2.0 are refused: an order is an int)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name}={value!r} must be an integer >= {minimum}")
    v = int(value)
    if v < minimum:
        raise ValueError(f"{name}={value!r} must be an integer >= {minimum}")
    return v


def check_order(order) -> int:
    return check_int("order", order, 0)


def check_axis(axis, ndim: int) -> int:
    """The non-negative index of ``axis`` in an array of ``ndim`` dimensions (like numpy's
    ``normalize_axis_index``, but a ``ValueError`` naming the value)."""
    if isinstance(axis, bool) or not isinstance(axis, (int, np.integer)):
        raise ValueError(f"axis={axis!r} must be an integer")
    if not -ndim <= axis < ndim:
        raise ValueError(f"axis={axis!r} is out of range for y with {ndim} dimensions")
    return int(axis) % ndim


def check_choice(name: str, value, choices) -> None:
    """``value`` must be one of ``choices`` (e.g. a nan_policy)."""
    if value not in choices:
        raise ValueError(f"{name}={value!r} must be one of {choices}")


def as_float_array(name: str, value) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be an array of real numbers ({exc})") from None
    return arr
