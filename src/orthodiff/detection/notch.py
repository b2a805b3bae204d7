"""Second-order notch filter of thesis 4.1.3, discretised by the bilinear transform with
frequency prewarping at the notch frequency.

Continuous prototype (Tietze et al., 13.8)::

    H(s) = (1 + (s/w0)^2) / (1 + s/(w0 Q) + (s/w0)^2)

Bilinear transform ``s = c (z - 1)/(z + 1)``; with ``prewarp=True`` ``c = w0 / tan(w0 ts/2)``,
which places the discrete zero exactly at ``w0`` (``prewarp=False``: ``c = 2/ts``).  With
``x = w0 ts / 2`` and ``sc = sin(x) cos(x)`` the coefficients are::

    b0 = b2 = Q / (Q + sc),   b1 = a1 = Q (2 - 4 cos^2 x) / (Q + sc),   a2 = (Q - sc)/(Q + sc)

and ``r~_k = b0 r_k + b1 r_{k-1} + b2 r_{k-2} - a1 r~_{k-1} - a2 r~_{k-2}``.  The thesis prints
``p_{1,N}, p_{2,N}`` (its feedback coefficients, used with a + sign) with the sign of ``a1, a2``
instead of ``-a1, -a2``: as printed the recursion is not a notch (and not stable); the tests
check the corrected coefficients against the printed formulas up to that sign, against the
unit DC gain, the zero at w0 and scipy's bilinear transform.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import signal

from .._format import register
from .._validation import as_float_array, check_axis, check_choice, check_positive
from ..discrete.base import Cost, DiscreteFilter

__all__ = ["NotchFilter", "NotchStream"]

NAN_POLICIES = ("raise", "propagate")


@register("notch")
@dataclass(frozen=True, eq=False)
class NotchFilter(DiscreteFilter):
    """Discrete second-order notch at ``w0`` rad/s with quality factor ``Q``.

    Parameters
    ----------
    w0 : float
        Notch frequency in rad/s (below the Nyquist frequency pi/ts).
    Q : float
        Quality factor (> 0); the -3 dB stopband width is about w0/Q.
    ts : float
        Sampling period in seconds.
    prewarp : bool
        Prewarp the bilinear transform at ``w0`` (default, as in 4.1.3).

    Attributes
    ----------
    b, a : ndarray
        Numerator and denominator in powers of z^-1 (a[0] = 1), read-only.
    delay : float
        Low-frequency group delay in seconds (``sum k b_k / sum b_k - sum k a_k / sum a_k``
        samples); the notch is a pass-through at low frequency, so ``order = 0``.

    Examples
    --------
    >>> from orthodiff.detection import NotchFilter
    >>> f = NotchFilter(w0=946.1, Q=30, ts=1e-4)
    >>> h0, hr = abs(f.frequency_response(0.0)), abs(f.frequency_response(946.1))
    >>> bool(hr < 1e-9), round(float(h0), 12)
    (True, 1.0)
    >>> f.cost().operations
    9
    """

    w0: float
    Q: float
    ts: float
    prewarp: bool = True
    b: np.ndarray = field(init=False, repr=False)
    a: np.ndarray = field(init=False, repr=False)
    order: int = field(init=False, default=0)
    delay: float = field(init=False, default=0.0)
    differentiator: None = field(init=False, default=None, repr=False)

    def __post_init__(self):
        w0 = check_positive("w0", self.w0)
        Q = check_positive("Q", self.Q)
        ts = check_positive("ts", self.ts)
        if not isinstance(self.prewarp, (bool, np.bool_)):
            raise ValueError(f"prewarp={self.prewarp!r} must be True or False")
        if w0 * ts >= math.pi:
            raise ValueError(
                f"w0={w0!r} rad/s must be below the Nyquist frequency pi/ts={math.pi / ts!r}"
            )
        x = w0 * ts / 2
        if self.prewarp:
            t = math.tan(x)
        else:
            t = w0 * ts / 2  # c = 2/ts: s/w0 = (z-1)/((w0 ts/2)(z+1))
        # with S = s/w0 = (z-1)/(t (z+1)); multiply through by t^2 (z+1)^2 / (1 + t^2)
        n0 = 1.0 + t * t
        b = np.array([n0, 2 * t * t - 2, n0])
        a = np.array([n0 + t / Q, 2 * t * t - 2, n0 - t / Q])
        b, a = b / a[0], a / a[0]
        b.setflags(write=False)
        a.setflags(write=False)
        kk = np.arange(3)
        delay_samples = float(kk @ b / b.sum() - kk @ a / a.sum())
        object.__setattr__(self, "w0", w0)
        object.__setattr__(self, "Q", Q)
        object.__setattr__(self, "ts", ts)
        object.__setattr__(self, "prewarp", bool(self.prewarp))
        object.__setattr__(self, "b", b)
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "delay", delay_samples * ts)

    # ------------------------------------------------------------------ analysis
    def continuous_response(self, w) -> np.ndarray:
        """The prototype H(i w) of the continuous notch."""
        s = 1j * as_float_array("w", w) / self.w0
        return (1 + s * s) / (1 + s / self.Q + s * s)

    def frequency_response(self, w) -> np.ndarray:
        """``H(e^{i w ts})`` at w in rad/s."""
        w = as_float_array("w", w)
        _, h = signal.freqz(self.b, self.a, worN=np.atleast_1d(w).ravel() * self.ts)
        return h.reshape(w.shape)

    def cost(self) -> Cost:
        """5 multiplications, 4 additions, 5 coefficients, 2 past inputs and 2 past outputs
        (direct form I, as counted in 4.1.3; the transposed form used by :meth:`to_c` stores
        two state values instead of four)."""
        return Cost(multiplications=5, additions=4, coefficients=5, past_inputs=2,
                    past_outputs=2)

    # ------------------------------------------------------------------ application
    def apply(self, y, axis: int = -1, *, nan_policy: str = "raise") -> np.ndarray:
        """Filter ``y`` along ``axis`` from a zero state; same shape out.

        ``nan_policy="propagate"``: leading non-finite samples (e.g. the warm-up NaNs of an
        FIR residual) give NaN and the recursion starts, from a zero state, at the first finite
        sample; a non-finite sample after that makes every later output NaN (the recursion
        has infinite memory).  ``"raise"`` refuses any non-finite sample.
        """
        check_choice("nan_policy", nan_policy, NAN_POLICIES)
        y = as_float_array("y", y)
        if y.ndim == 0:
            raise ValueError("y must be an array with at least one dimension")
        axis = check_axis(axis, y.ndim)
        x = np.moveaxis(y, axis, -1)
        bad = ~np.isfinite(x)
        if bad.any() and nan_policy == "raise":
            raise ValueError(
                "y contains NaN or inf; clean the data or pass nan_policy='propagate' (leading "
                "NaNs are then treated as a warm-up)"
            )
        if not bad.any():
            return np.moveaxis(signal.lfilter(self.b, self.a, x, axis=-1), -1, axis)
        flat = x.reshape(-1, x.shape[-1])
        out = np.full(flat.shape, np.nan)
        for i, row in enumerate(flat):
            s = NotchStream(self, nan_policy="propagate")
            out[i] = s.process(row)
        return np.moveaxis(out.reshape(x.shape), -1, axis)

    def stream(self, *, nan_policy: str = "raise") -> NotchStream:
        return NotchStream(self, nan_policy=nan_policy)

    # ------------------------------------------------------------------ export
    def to_dict(self) -> dict:
        return {"type": "notch", "w0": self.w0, "Q": self.Q, "ts": self.ts,
                "prewarp": self.prewarp, "b": self.b.tolist(), "a": self.a.tolist(),
                "delay": self.delay}

    @classmethod
    def from_dict(cls, d: dict) -> NotchFilter:
        """Rebuild from :meth:`to_dict`; stored coefficients must agree with the design."""
        if not isinstance(d, dict) or d.get("type") != "notch":
            raise ValueError(f"d must be a dict with type='notch', got {str(d)[:80]}")
        try:
            f = cls(w0=d["w0"], Q=d["Q"], ts=d["ts"], prewarp=d.get("prewarp", True))
        except KeyError as exc:
            raise ValueError(f"notch dict lacks the key {exc.args[0]!r}") from None
        for key in ("b", "a"):
            if key in d and not np.allclose(d[key], getattr(f, key), rtol=1e-12, atol=0):
                raise ValueError(f"stored {key}={d[key]!r} does not match the design "
                                 f"{getattr(f, key).tolist()!r}")
        return f

    def to_c(self, name: str) -> dict[str, str]:
        """C99 ``{"name.h", "name.c"}``: transposed direct form II with ``double`` state.

        Semantics equal :class:`NotchStream` with ``nan_policy="propagate"``: outputs are NAN
        until the first finite input, from which the recursion starts at a zero state.
        """
        from .._c99 import check_c_name

        name = check_c_name(name)
        M = name.upper()
        b0, b1, b2 = (f"{v:.17g}" for v in self.b)
        _, a1, a2 = (f"{v:.17g}" for v in self.a)
        h = f"""/* {name}.h - generated by orthodiff: second-order notch filter.
 * w0 = {self.w0!r} rad/s, Q = {self.Q!r}, ts = {self.ts!r} s, prewarp = {self.prewarp}.
 * y[k] = b0 x[k] + b1 x[k-1] + b2 x[k-2] - a1 y[k-1] - a2 y[k-2] (transposed direct form II).
 * Outputs are NAN until the first finite input; the recursion then starts at a zero state.
 */
#ifndef {M}_H
#define {M}_H

#define {M}_TS {self.ts:.17g}
#define {M}_W0 {self.w0:.17g}

typedef struct {{
    double z1, z2;  /* transposed direct form II state */
    int started;    /* 0 until the first finite input */
}} {name}_state;

void {name}_init({name}_state *s);
double {name}_step({name}_state *s, double x);

#endif /* {M}_H */
"""
        c = f"""/* {name}.c - generated by orthodiff; see {name}.h. C99. */
#include <math.h>
#include "{name}.h"

static const double B0 = {b0}, B1 = {b1}, B2 = {b2};
static const double A1 = {a1}, A2 = {a2};

void {name}_init({name}_state *s)
{{
    s->z1 = 0.0;
    s->z2 = 0.0;
    s->started = 0;
}}

double {name}_step({name}_state *s, double x)
{{
    double y;
    if (!s->started) {{
        if (!isfinite(x)) {{
            return NAN;
        }}
        s->started = 1;
    }}
    y = B0 * x + s->z1;
    s->z1 = B1 * x - A1 * y + s->z2;
    s->z2 = B2 * x - A2 * y;
    return y;
}}
"""
        return {f"{name}.h": h, f"{name}.c": c}

    def __repr__(self) -> str:
        return (f"NotchFilter(w0={self.w0!r}, Q={self.Q!r}, ts={self.ts!r}, "
                f"prewarp={self.prewarp!r}, delay={self.delay!r})")


class NotchStream:
    """Sample-by-sample runner of a :class:`NotchFilter` (transposed direct form II).

    Any chunking of :meth:`process` / :meth:`step` reproduces :meth:`NotchFilter.apply`.
    """

    __slots__ = ("filter", "nan_policy", "_z", "_started", "samples_seen")

    def __init__(self, notch: NotchFilter, *, nan_policy: str = "raise"):
        check_choice("nan_policy", nan_policy, NAN_POLICIES)
        self.filter = notch
        self.nan_policy = nan_policy
        self.reset()

    def reset(self, state=None) -> None:
        """Zero state (default) or the two transposed-direct-form values ``state``."""
        self._z = np.zeros(2)
        self._started = False
        self.samples_seen = 0
        if state is not None:
            z = as_float_array("state", state).ravel()
            if z.shape != (2,) or not np.all(np.isfinite(z)):
                raise ValueError(f"state={state!r} must be two finite numbers")
            self._z = z.copy()
            self._started = True

    @property
    def state(self) -> np.ndarray:
        return self._z.copy()

    def step(self, x) -> float:
        try:
            v = float(x)
        except (TypeError, ValueError):
            raise ValueError(f"x={x!r} must be a real scalar sample") from None
        return float(self.process(np.array([v]))[0])

    def process(self, chunk) -> np.ndarray:
        x = as_float_array("chunk", chunk)
        if x.ndim != 1:
            raise ValueError(f"chunk must be 1-D, got shape {x.shape}")
        out = np.full(x.shape, np.nan)
        if x.size == 0:
            return out
        finite = np.isfinite(x)
        if not finite.all() and self.nan_policy == "raise":
            i = int(np.flatnonzero(~finite)[0])
            raise ValueError(
                f"sample {self.samples_seen + i} of the stream is NaN or inf; clean the data "
                "or create the stream with nan_policy='propagate'"
            )
        start = 0
        if not self._started:
            idx = np.flatnonzero(finite)
            if idx.size == 0:
                self.samples_seen += x.size
                return out
            start = int(idx[0])
            self._started = True
        f = self.filter
        out[start:], self._z = signal.lfilter(f.b, f.a, x[start:], zi=self._z)
        self.samples_seen += x.size
        return out
