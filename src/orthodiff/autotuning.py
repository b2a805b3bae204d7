"""Automatic tuning from the measured signal alone (thesis section 3.4, outlook of chapter 6).

The power ratio (3.29) between the smoothed signal ``f_hat`` (the order-0 filter of a design
applied to the measurement) and the measurement itself,

    kappa_P(p) = P(f_hat) / P(f),     P(f) = mean of f^2,

is driven to a requested value ``kappa`` (problem (3.30)) under the discretisation constraint
``J(n, p) <= j_max`` (3.30b, the error norm (3.12) of the n-th derivative FIR filter) and the
aliasing constraint (3.30c) ``w_N^n |G(w_N)| / (w_c^n |G(w_c)|) <= kn_max``.

How the problem is solved
-------------------------
The thesis observes (Figs. 3.21, 3.22) that kappa_P decreases monotonically with the scale T
for a fixed shape, and that for Laguerre and Jacobi whole level sets ``kappa_P = kappa`` exist:
(3.30a) has a continuum of exact minimisers.  We therefore split the parameters into the
*scale* T and the *shape* s (Jacobi ``(alpha, beta)``, Laguerre ``alpha``, Hermite none):

1. for a shape s, the scale solving ``kappa_P(s, T) = kappa`` is found by bracketing from the
   systematic tuning of section 3.1 (the cutoff below which a fraction ``kappa`` of the
   signal's power lies, turned into T by (3.2b), (3.6) or the -3 dB rule) and Brent's method
   (Laguerre, Hermite) or integer bisection of the window (Jacobi; its window is a whole number
   of samples, the last mismatch is removed by a one-dimensional solve in beta at the end);
2. among the shapes on the level set, the one minimising a secondary objective is chosen:
   the estimation delay (default, the quantity Remark 3.1 cares about) or the white-noise gain
   of the derivative filter, plus the optional group-delay penalty; constraints enter as
   penalties and are verified at the end;
3. the search over s is global and deterministic for a given ``seed``: a scrambled Sobol
   sample of the shape box plus the systematic initial shape, local bounded Nelder-Mead (or
   bounded Brent in one dimension) from the best distinct starts, or scipy's
   ``differential_evolution`` with the seed.  All local solutions found are reported.

kappa_P and the delay.  The estimate at sample k refers to the time ``t_k - delay``; P(f) is
taken over the same stretch of the signal's time axis as P(f_hat) (the cumulative power of the
measurement is interpolated at the delayed end points).  Without this alignment the ratio of a
record holding a few periods of a slow sine depends on where the stretch starts and even
exceeds 1 (the shipped example: kappa_P(T) is then not monotone).
"""

from __future__ import annotations

import json
import math
import sys
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._validation import (
    OrthodiffWarning,
    as_float_array,
    check_choice,
    check_int,
    check_order,
    check_positive,
)

__all__ = [
    "AutotuneResult",
    "AutotuneComparison",
    "AutotuneWarning",
    "autotune",
    "kappa_p",
    "suggest_kappa",
    "derivative_risk",
    "KAPPA_RISK_FACTORS",
    "add_tune_arguments",
    "cli_tune",
    "cmd_tune",
]

FAMILIES = ("jacobi", "laguerre", "hermite")
PREFER = ("delay", "noise")
STRATEGIES = ("multistart", "differential_evolution")
REALIZATIONS = ("fir", "iir")
_INFEASIBLE = 1e6  # objective offset of infeasible points (feasible ones are delays in samples)


class AutotuneWarning(OrthodiffWarning):
    """The tuner reached its target only approximately (e.g. a whole-sample Jacobi window)."""


# ----------------------------------------------------------------------------- kappa_P


def _aligned_power(c: np.ndarray, n: int, L: int, d: float) -> float:
    """Mean of y^2 over the time stretch the valid estimates [L-1, n-1] refer to (delay d)."""
    a = max(L - 1 - d, 0.0)
    b = min(n - d, float(n))
    if not b > a:
        return float("nan")
    idx = np.arange(n + 1, dtype=float)
    return float((np.interp(b, idx, c) - np.interp(a, idx, c)) / (b - a))


def kappa_p(filt, y, *, center: bool = False) -> float:
    """The power ratio (3.29) of an order-0 filter ``filt`` on the signal ``y``.

    ``P(f_hat)`` is the mean square of the valid outputs, ``P(f)`` the mean square of ``y`` over
    the stretch of time those outputs estimate (shifted by ``filt.delay``, fractional delays by
    interpolating the cumulative power).  With ``center`` the mean of ``y`` is removed first.

    Examples
    --------
    >>> import orthodiff as od
    >>> s = od.examples.two_sines()
    >>> f = od.Jacobi(alpha=3, beta=3, N=1, T=60 * s.ts).discretize(s.ts, order=0)
    >>> round(kappa_p(f, s.y), 4)
    0.9907
    """
    if getattr(filt, "order", 0) != 0:
        raise ValueError(f"kappa_P (3.29) compares the smoothed signal (order 0) with the signal; "
                         f"got a filter of order={filt.order}")
    y = _check_signal(y, center)
    n = y.size
    taps = getattr(filt, "taps", None)
    if taps is not None:
        L = taps.size
        if n < L + 1:
            raise ValueError(f"y has {n} samples, fewer than the filter window of {L} + 1")
        out = np.convolve(y, taps, mode="valid")
    else:  # IIR: skip the transient
        L = int(filt.settling_samples()) + 1
        if n < 2 * L:
            raise ValueError(f"y has {n} samples, fewer than twice the IIR settling time {L}")
        out = filt.apply(y, initial="steady")[L - 1:]
    c = np.concatenate([[0.0], np.cumsum(y * y)])
    den = _aligned_power(c, n, L, filt.delay / filt.ts)
    return float(np.mean(out * out) / den)


def _check_signal(y, center: bool) -> np.ndarray:
    y = as_float_array("y", y)
    if y.ndim != 1:
        raise ValueError(f"y must be one-dimensional (got shape {y.shape})")
    if not np.all(np.isfinite(y)):
        i = int(np.argmax(~np.isfinite(y)))
        raise ValueError(f"y contains NaN or inf (first at index {i}); kappa_P (3.29) needs "
                         "finite samples: clean or interpolate the data first")
    if y.size and np.all(y == y[0]):
        what = "all zero" if y[0] == 0 else f"constant ({y[0]!r})"
        raise ValueError(f"y is {what}: kappa_P (3.29) is undefined (P(f) = 0) or equal to 1 "
                         "for every filter, so there is nothing to tune against")
    if center:
        y = y - y.mean()
    return y


def suggest_kappa(y, ts: float, *, center: bool = True) -> float:
    """A data-driven kappa (the thesis' open question 1): the signal fraction of the power.

    The white-noise floor is estimated as the median of the periodogram over the upper half of
    the band (where a band-limited signal has no power), and ``kappa = 1 - noise / total``.

    >>> import orthodiff as od
    >>> s = od.examples.two_sines()
    >>> 0.99 < suggest_kappa(s.y, s.ts) < 1.0
    True
    """
    check_positive("ts", ts)
    y = _check_signal(y, center)
    n = y.size
    if n < 16:
        raise ValueError(f"y has {n} samples; suggest_kappa needs at least 16")
    Y = np.abs(np.fft.rfft(y * np.hanning(n))) ** 2
    floor = float(np.median(Y[Y.size // 2:]))
    # periodogram bins of white noise have the mean floor / ln 2 (exponential distribution)
    noise_share = floor / math.log(2) * Y.size / float(np.sum(Y))
    return float(min(max(1.0 - noise_share, 1e-3), 1.0))


def _noise_floor(y: np.ndarray) -> tuple[np.ndarray, float, np.ndarray]:
    """Tapered periodogram ``Y`` of ``y``, its white-noise level per bin (the median over the
    upper half of the band divided by ln 2, as in :func:`suggest_kappa`) and the window.

    The window is a Tukey window with 25 % cosine tapers: flat over most of the record, so the
    risk weights the samples (nearly) uniformly like an RMSE does, and, like Hann, with a
    continuous first derivative, so the leakage of a strong low-frequency signal into the
    high-frequency bins (where the ideal derivative weights it by w^2) falls off as 1/w^6."""
    from scipy.signal.windows import tukey

    w = tukey(y.size, 0.25)
    Y = np.abs(np.fft.rfft(y * w)) ** 2
    return Y, float(np.median(Y[Y.size // 2:])) / math.log(2), w


#: Multiples c of the estimated noise share s tried by ``kappa="risk"`` (kappa = 1 - c s).
KAPPA_RISK_FACTORS = (1.0, 1.4, 2.0, 2.8, 4.0)


def derivative_risk(filt, y, *, center: bool = True) -> float:
    """Estimated mean-square error of ``filt`` (n-th derivative) at its own delay, from ``y`` alone.

    A frequency-domain unbiased risk estimate (Stein's idea applied bin by bin): with the
    periodogram ``Y_k`` of the measurement tapered by a window ``w`` (Tukey, 25 % cosine
    tapers), its white-noise level ``s2`` (the median over the upper half of the band, as in
    :func:`suggest_kappa`), the filter's response ``H_k`` and the ideal delayed derivative
    ``D_k = (i w_k)^n exp(-i w_k delay)``,

        R = mean_k [ (|H_k - D_k|^2 - |D_k|^2) (Y_k / sum(w^2) - s2) + s2 |H_k|^2 ].

    ``E[Y_k / sum(w^2)] = S_k + s2`` makes ``R + mean_k |D_k|^2 S_k`` an unbiased estimate of the
    (window-weighted) mean-square error of the estimate against ``y^(n)(t - delay)``; the term
    ``mean_k |D_k|^2 S_k`` (the power of the true derivative) does not depend on the filter and
    is left out, since its estimate is dominated by the noise at high frequencies.  ``R`` thus
    ranks filters by their expected error; it may be negative.  For pure white noise of
    variance ``s2``, ``E[R] = s2 * sum(taps**2)`` (Parseval).

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> y = np.random.default_rng(0).standard_normal(2 ** 14)
    >>> f = od.Jacobi(alpha=2, beta=2, N=1, T=20e-3).discretize(1e-3, order=1)
    >>> r = derivative_risk(f, y)
    >>> bool(abs(r / np.sum(f.taps ** 2) - 1) < 0.1)
    True
    """
    y = _check_signal(y, center)
    n = y.size
    if n < 16:
        raise ValueError(f"y has {n} samples; derivative_risk needs at least 16")
    order = int(getattr(filt, "order", 0))
    ts = float(filt.ts)
    Y, floor, w = _noise_floor(y)
    sw2 = float(np.sum(w * w))
    om = 2 * math.pi * np.fft.rfftfreq(n, ts)
    H = np.asarray(filt.frequency_response(om))
    D = (1j * om) ** order * np.exp(-1j * om * float(filt.delay))
    s2 = floor / sw2
    P = Y / sw2
    R = (np.abs(H - D) ** 2 - np.abs(D) ** 2) * (P - s2) + s2 * np.abs(H) ** 2
    wt = np.full(Y.size, 2.0)
    wt[0] = 1.0
    if n % 2 == 0:
        wt[-1] = 1.0
    return float(np.dot(wt, R) / n)


# ----------------------------------------------------------------------------- candidates


@dataclass
class _Candidate:
    shape: tuple
    design: Any = None
    kappa_p: float = math.nan
    cost: float = math.inf
    delay: float = math.inf
    window: int = 0
    error_norm_db: float = math.nan
    nyquist_db: float = math.nan
    noise_gain: float = math.nan
    disturbance_db: tuple = ()
    group_delay: tuple = ()
    objective: float = math.inf
    feasible: bool = False
    violations: dict = field(default_factory=dict)
    reason: str = ""

    def summary(self, ts: float) -> dict:
        d = self.design
        out = {"shape": [float(v) for v in self.shape], "objective": self.objective,
               "feasible": self.feasible, "kappa_p": self.kappa_p, "cost": self.cost}
        if d is not None:
            out.update(T=d.T, delay=self.delay, delay_samples=self.delay / ts, window=self.window,
                       error_norm_db=self.error_norm_db, nyquist_attenuation_db=self.nyquist_db)
        if self.violations:
            out["violations"] = dict(self.violations)
        if self.reason:
            out["reason"] = self.reason
        return out


class _NoScale(Exception):
    def __init__(self, kind: str, msg: str):
        super().__init__(msg)
        self.kind = kind


class _Problem:
    """Everything one tuning run shares: the signal, the options and the caches."""

    def __init__(self, y, ts, order, family, kappa, N, theta, method, normalize, tol, center,
                 j_max, kn_max, max_delay, disturbances, gd_band, gd_weights, prefer, bounds,
                 max_window, progress, kp_cache=None):
        self.y = y
        self.n = y.size
        self.c = np.concatenate([[0.0], np.cumsum(y * y)])
        self.ts, self.order, self.family, self.kappa = ts, order, family, kappa
        self.N, self.theta, self.method, self.normalize, self.tol = N, theta, method, normalize, tol
        self.center = center
        self.j_max, self.kn_max, self.max_delay = j_max, kn_max, max_delay
        self.disturbances, self.gd_band, self.gd_weights = disturbances, gd_band, gd_weights
        self.prefer, self.bounds, self.max_window = prefer, bounds, max_window
        self.min_window = order + 2
        self.evaluations = 0  # kappa_P evaluations
        self.cache: dict = {}
        self.window_cache: dict = {}
        # (family, shape, window) -> (kappa_P, order-0 FIR) of whole-sample (Jacobi) windows;
        # independent of kappa, so ``kappa="risk"`` shares it between its candidates
        self.kp_cache: dict = kp_cache if kp_cache is not None else {}
        self.progress = progress
        self.wk = _power_cutoff(y, ts, kappa)

    # -- designs -------------------------------------------------------------------------
    def make(self, shape, T):
        from .families import Hermite, Jacobi, Laguerre

        if self.family == "jacobi":
            return Jacobi(alpha=shape[0], beta=shape[1], N=self.N, T=T, theta=self.theta)
        if self.family == "laguerre":
            return Laguerre(alpha=shape[0], N=self.N, T=T, theta=self.theta)
        return Hermite(N=self.N, T=T, mu=Hermite.default_mu(T, self.N, self.order),
                       theta=self.theta)

    def _unit_window(self, shape, order):
        """(end - start, start) of the truncated kernel in units of T (scale invariant)."""
        key = (shape, order)
        if key not in self.window_cache:
            d1 = self.make(shape, 1.0)
            ts_ref = 1e-6
            realised, L = d1.fir_window(ts_ref, order, self.tol)
            start = d1.mu - realised.mu if self.family == "hermite" else 0.0
            self.window_cache[key] = (L * ts_ref, start)
        return self.window_cache[key]

    def fir(self, shape, T, order):
        """The FIR filter ``design.discretize`` would return (fast path for infinite kernels)."""
        from .discrete.fir import design_fir

        d = self.make(shape, T)
        if self.family == "jacobi":
            L = round(T / self.ts)
            return design_fir(d, self.ts, order, self.method, normalize=self.normalize,
                              cells=L)
        span, start = self._unit_window(shape, order)
        L = max(1, math.ceil(span * T / self.ts - 1e-9))
        if self.family == "hermite":
            d = d.with_params(mu=d.mu - start * T)
        return design_fir(d, self.ts, order, self.method, normalize=self.normalize,
                              cells=L)

    def window_of(self, shape, T, order=0) -> int:
        if self.family == "jacobi":
            return round(T / self.ts)
        span, _ = self._unit_window(shape, order)
        return max(1, math.ceil(span * T / self.ts - 1e-9))

    def kappa_of(self, f) -> float:
        self.evaluations += 1
        if self.progress is not None:
            self.progress.tick()
        L = f.taps.size
        out = np.convolve(self.y, f.taps, mode="valid")
        den = _aligned_power(self.c, self.n, L, f.delay / self.ts)
        return float(np.mean(out * out) / den)

    # -- the scale solving kappa_P = kappa -------------------------------------------------
    def initial_T(self, shape) -> float:
        d1 = self.make(shape, 1.0)
        T = d1.cutoff / self.wk  # every family's cutoff scales like 1/T
        lo, hi = self.T_bounds(shape)
        return min(max(T, lo), hi)

    def T_bounds(self, shape):
        if self.family == "jacobi":
            return self.min_window * self.ts, self.max_window * self.ts
        span, _ = self._unit_window(shape, self.order)
        span0, _ = self._unit_window(shape, 0)
        span = max(span, span0)
        return self.min_window * self.ts / span, self.max_window * self.ts / span

    def solve_scale(self, shape):
        """T (and its FIR) with kappa_P(shape, T) = kappa; raises _NoScale."""
        from scipy import optimize  # not at import time: the CLI builds its parser from here

        lo, hi = self.T_bounds(shape)
        T0 = self.initial_T(shape)
        if self.family == "jacobi":
            return self._solve_window(shape, round(T0 / self.ts), round(lo / self.ts),
                                      round(hi / self.ts))

        def g(logT):
            return self.kappa_of(self.fir(shape, math.exp(logT), 0)) - self.kappa

        u0, ulo, uhi = math.log(T0), math.log(lo), math.log(hi)
        step = math.log(1.6)
        g0 = g(u0)
        a, ga = u0, g0
        if g0 > 0:  # not attenuating enough: longer scale
            while ga > 0:
                if a >= uhi:
                    raise _NoScale("long", "")
                b = a
                a = min(a + step, uhi)
                ga = g(a)
            lo_u, hi_u = b, a
        else:
            while ga <= 0:
                if a <= ulo:
                    raise _NoScale("short", "")
                b = a
                a = max(a - step, ulo)
                ga = g(a)
            lo_u, hi_u = a, b
        u = optimize.brentq(g, lo_u, hi_u, xtol=1e-10, rtol=1e-9, maxiter=60)
        T = math.exp(u)
        f0 = self.fir(shape, T, 0)
        return T, f0, self.kappa_of(f0)

    def _solve_window(self, shape, L0, Lmin, Lmax):
        cache = {}

        def g(L):
            if L not in cache:
                key = (self.family, shape, L)
                if key not in self.kp_cache:
                    f0 = self.fir(shape, L * self.ts, 0)
                    self.kp_cache[key] = (self.kappa_of(f0), f0)
                kp, f0 = self.kp_cache[key]
                cache[L] = (kp - self.kappa, f0)
            return cache[L][0]

        L0 = min(max(L0, Lmin), Lmax)
        if g(L0) > 0:
            a = L0
            while g(a) > 0:
                if a >= Lmax:
                    raise _NoScale("long", "")
                b = a
                a = min(Lmax, max(a + 1, round(a * 1.6)))
            lo_L, hi_L = b, a
        else:
            a = L0
            while g(a) <= 0:
                if a <= Lmin:
                    raise _NoScale("short", "")
                b = a
                a = max(Lmin, min(a - 1, round(a / 1.6)))
            lo_L, hi_L = a, b
        while hi_L - lo_L > 1:  # g(lo) > 0 >= g(hi)
            mid = (lo_L + hi_L) // 2
            if g(mid) > 0:
                lo_L = mid
            else:
                hi_L = mid
        L = lo_L if abs(g(lo_L)) < abs(g(hi_L)) else hi_L
        f0 = cache[L][1]
        return L * self.ts, f0, cache[L][0] + self.kappa

    # -- one shape, all quantities ------------------------------------------------------------
    def evaluate(self, shape, *, lazy_best: float | None = None) -> _Candidate:
        shape = tuple(round(float(v), 12) for v in shape)
        if shape in self.cache:
            return self.cache[shape]
        cand = _Candidate(shape=shape)
        try:
            T, f0, kp = self.solve_scale(shape)
        except _NoScale as exc:
            cand.reason = exc.kind
            cand.objective = _INFEASIBLE + 5.0
            cand.violations = {"kappa": exc.kind}
            self.cache[shape] = cand
            return cand
        except ValueError as exc:  # a design the core refuses (e.g. non-finite kernel)
            cand.reason = str(exc)
            cand.objective = _INFEASIBLE + 6.0
            self.cache[shape] = cand
            return cand
        self.fill(cand, T, kp, lazy_best)
        self.cache[shape] = cand
        return cand

    def fill(self, cand, T, kp, lazy_best=None, with_j=True):
        from .spectra import attenuation

        shape = cand.shape
        fn = self.fir(shape, T, self.order)
        d = fn.differentiator
        cand.design, cand.kappa_p = d, kp
        cand.cost = abs(kp - self.kappa) / self.kappa
        cand.delay, cand.window = fn.delay, fn.window
        cand.noise_gain = float(np.dot(fn.taps, fn.taps))
        wn = math.pi / self.ts
        cand.nyquist_db = float(attenuation(d, wn, self.order, db=True))
        cand.disturbance_db = tuple(float(attenuation(d, w, self.order, db=True))
                                    for w, _ in self.disturbances)
        viol = {}
        if cand.nyquist_db > self.kn_max:
            viol["kn_max"] = cand.nyquist_db - self.kn_max
        if self.max_delay is not None and cand.delay > self.max_delay:
            viol["max_delay"] = (cand.delay - self.max_delay) / self.ts
        for (w, amax), a in zip(self.disturbances, cand.disturbance_db):
            if a > amax:
                viol[f"disturbance@{w:g}"] = a - amax
        if fn.window > self.max_window:
            viol["max_window"] = fn.window - self.max_window
        obj = self.secondary(cand, fn, d)
        cand.objective = obj
        # J is only needed where it can decide: not for points already infeasible or worse
        skip_j = bool(viol) or (lazy_best is not None and obj >= lazy_best)
        if with_j and not skip_j:
            # power-of-two Gauss-Legendre rules (cached) instead of error_norm's refinement:
            # singular kernels (alpha near order - 1) would make that refinement expensive
            cand.error_norm_db = _quick_error_norm_db(fn)
            if cand.error_norm_db > self.j_max:
                viol["j_max"] = cand.error_norm_db - self.j_max
        cand.violations = viol
        cand.feasible = not viol and not math.isnan(cand.error_norm_db)
        if viol:
            cand.objective = _INFEASIBLE * (1.0 + sum(min(v, 100.0) for v in viol.values()) / 1e3)
        return cand

    def secondary(self, cand, fn, d) -> float:
        """The objective on the level set, in samples (delay) or dB (noise gain)."""
        ts = self.ts
        if self.prefer == "delay":
            obj = cand.delay / ts
        else:  # white-noise power gain of the derivative filter (taps in units of ts^-n)
            g = cand.noise_gain * ts ** (2 * self.order)
            obj = 10 * math.log10(g) + 1000.0  # offset keeps feasible objectives positive
        if self.gd_band is not None:
            w = np.linspace(self.gd_band[0], self.gd_band[1], 33)
            gd = np.asarray(d.group_delay(w), dtype=float)
            cand.group_delay = (float(np.mean(gd)), float(np.var(gd)))
            wm, wv = self.gd_weights
            obj += wm * cand.group_delay[0] / ts + wv * cand.group_delay[1] / ts**2
        return obj


_LEGGAUSS: dict = {}


def _quick_error_norm_db(fn, rtol: float = 1e-3) -> float:
    """J (3.12) in dB by Gauss-Legendre rules of power-of-two sizes M and 2M (cached nodes),
    doubling while the two differ by more than ``rtol`` (relative) up to 2^10 nodes.
    The reported value at the solution is :func:`orthodiff.discrete.analysis.error_norm`."""
    from .discrete.analysis import error_spectrum

    omega = math.pi / fn.ts
    span = max(fn.window * fn.ts, getattr(fn.differentiator, "T", 0.0))
    k = max(6, math.ceil(math.log2(0.6 * span * omega + 24)))
    prev = None
    while True:
        M = 1 << k
        if M not in _LEGGAUSS:
            from scipy.special import roots_legendre

            _LEGGAUSS[M] = roots_legendre(M)
        x, wq = _LEGGAUSS[M]
        w = 0.5 * omega * (x + 1.0)
        with np.errstate(all="ignore"):
            hd, hc = error_spectrum(fn, w)
            num = float(np.dot(wq, np.abs(hd - hc) ** 2))
            den = float(np.dot(wq, np.abs(hc) ** 2))
        if not (den > 0 and math.isfinite(num)):
            return math.inf
        J = num / den
        if prev is not None and (abs(J - prev) <= rtol * J or k >= 10):
            break
        prev = J
        k += 1
    return 10 * math.log10(J) if J > 0 else -math.inf


def _power_cutoff(y, ts, kappa) -> float:
    """The frequency (rad/s) below which a fraction kappa of the signal's power lies."""
    n = y.size
    Y = np.abs(np.fft.rfft(y)) ** 2
    if n % 2 == 0:
        Y[1:-1] *= 2
    else:
        Y[1:] *= 2
    cum = np.cumsum(Y) / np.sum(Y)
    k = int(np.searchsorted(cum, kappa))
    k = min(max(k, 1), Y.size - 1)
    return 2 * math.pi * k / (n * ts)


# ----------------------------------------------------------------------------- results


def _fmt(v, spec=".4g"):
    if v is None:
        return "-"
    if isinstance(v, float) and math.isnan(v):
        return "-"
    return format(v, spec) if isinstance(v, (int, float)) else str(v)


@dataclass(frozen=True, eq=False, repr=False)
class AutotuneResult:
    """Outcome of :func:`autotune` for one family.

    Attributes
    ----------
    differentiator : Differentiator
        The realised continuous design (window rounded, Hermite mu shifted).
    filter : DiscreteFilter
        The n-th derivative filter (FIR; IIR for ``realization="iir"``).
    kappa, kappa_p, cost
        Requested ratio, reached ratio (3.29) of the realised order-0 filter and (3.30a).
    error_norm_db, nyquist_attenuation_db
        J (3.12) of the n-th derivative FIR filter and the left side of (3.30c), in dB.
    delay, delay_samples, window, cutoff
        Delay (s and samples), FIR window (samples), cutoff (rad/s, family definition).
    evaluations, seconds
        kappa_P evaluations and wall time of the search.
    local_solutions : tuple of dict
        The distinct local solutions of the shape search, best first (the chosen one first).
    constraints : dict
        name -> {"value", "bound", "ok"} at the solution.
    integer : dict or None
        For integer Laguerre alpha: the continuous optimum, the closest-integer design with the
        same cutoff (the thesis' hand procedure of section 3.4.2) and the integer optimum.
    """

    family: str
    order: int
    kappa: float
    kappa_p: float
    cost: float
    differentiator: Any
    filter: Any
    error_norm_db: float
    nyquist_attenuation_db: float
    delay: float
    delay_samples: float
    window: int | None
    cutoff: float
    evaluations: int
    seconds: float
    local_solutions: tuple = ()
    constraints: dict = field(default_factory=dict)
    objective: float = math.nan
    prefer: str = "delay"
    strategy: str = "multistart"
    seed: int = 0
    integer: dict | None = None
    fir_filter: Any = None
    ts: float = math.nan
    risk: float | None = None
    kappa_scan: tuple = ()

    @property
    def params(self) -> dict:
        return self.differentiator.params()

    @property
    def feasible(self) -> bool:
        return all(c["ok"] for c in self.constraints.values())

    def to_dict(self) -> dict:
        d = {
            "type": "autotune",
            "family": self.family,
            "order": self.order,
            "kappa": self.kappa,
            "kappa_p": self.kappa_p,
            "cost": self.cost,
            "differentiator": self.differentiator.to_dict(),
            "filter": self.filter.to_dict(),
            "error_norm_db": self.error_norm_db,
            "nyquist_attenuation_db": self.nyquist_attenuation_db,
            "delay": self.delay,
            "delay_samples": self.delay_samples,
            "window": self.window,
            "cutoff": self.cutoff,
            "evaluations": self.evaluations,
            "seconds": self.seconds,
            "objective": self.objective,
            "prefer": self.prefer,
            "strategy": self.strategy,
            "seed": self.seed,
            "constraints": self.constraints,
            "local_solutions": list(self.local_solutions),
            "integer": self.integer,
            "ts": self.ts,
            "risk": self.risk,
            "kappa_scan": [list(v) for v in self.kappa_scan],
        }
        return _jsonable(d)

    def to_json(self, **kw) -> str:
        return json.dumps(self.to_dict(), **kw)

    def _rows(self) -> list[tuple[str, str]]:
        p = self.differentiator.params()
        par = ", ".join(f"{k}={_fmt(v, '.4g') if isinstance(v, float) else v}"
                        for k, v in p.items() if k != "theta")
        rows = [
            ("parameters", par),
            ("cutoff freq. in rad/s", _fmt(self.cutoff, ".2f")),
            ("delay in samples", _fmt(self.delay_samples, ".2f")),
            ("window length (samples)", _fmt(self.window, "d") if self.window else "IIR"),
            ("kappa_P reached", _fmt(self.kappa_p, ".6f")),
            ("cost (3.30a)", _fmt(self.cost, ".2e")),
            ("J (3.12) in dB", _fmt(self.error_norm_db, ".1f")),
            ("Nyquist att. (3.30c) in dB", _fmt(self.nyquist_attenuation_db, ".1f")),
            ("local solutions", str(len(self.local_solutions))),
            ("evaluations / seconds", f"{self.evaluations} / {self.seconds:.2f}"),
        ]
        if self.risk is not None:
            rows.append(("derivative risk (est.)", _fmt(self.risk, ".4g")))
        return rows

    def __repr__(self) -> str:
        head = (f"autotune: {self.family} differentiator, order {self.order}, "
                f"kappa={self.kappa:g}, prefer={self.prefer}")
        rows = self._rows()
        w = max(len(r[0]) for r in rows)
        lines = [head] + [f"  {k:<{w}}  {v}" for k, v in rows]
        bad = [k for k, c in self.constraints.items() if not c["ok"]]
        if bad:
            lines.append(f"  VIOLATED: {', '.join(bad)}")
        return "\n".join(lines)

    __str__ = __repr__


@dataclass(frozen=True, eq=False, repr=False)
class AutotuneComparison:
    """The results of ``family="all"``, side by side (like Tables 3.8-3.10)."""

    results: dict
    best: AutotuneResult
    seconds: float

    def __getitem__(self, family: str) -> AutotuneResult:
        return self.results[family]

    def __iter__(self):
        return iter(self.results.values())

    @property
    def evaluations(self) -> int:
        return sum(r.evaluations for r in self.results.values())

    def to_dict(self) -> dict:
        return {"type": "autotune_comparison", "best": self.best.family, "seconds": self.seconds,
                "results": {k: r.to_dict() for k, r in self.results.items()}}

    def to_json(self, **kw) -> str:
        return json.dumps(self.to_dict(), **kw)

    def __repr__(self) -> str:
        fams = list(self.results)
        cols = [self.results[f]._rows() for f in fams]
        names = [r[0] for r in cols[0]]
        heads = [f"{f} diff." + (" *" if self.results[f] is self.best else "") for f in fams]
        table = [[c[i][1] for c in cols] for i in range(len(names))]
        w0 = max(len(n) for n in names)
        ws = [max(len(h), *(len(row[j]) for row in table)) for j, h in enumerate(heads)]
        r0 = self.results[fams[0]]
        lines = [f"autotune: order {r0.order}, kappa={r0.kappa:g}, prefer={r0.prefer} "
                 f"(* = chosen), {self.seconds:.2f} s"]
        lines.append("  " + " " * w0 + "  " + "  ".join(h.ljust(w) for h, w in zip(heads, ws)))
        for n_, row in zip(names, table):
            cells = "  ".join(v.ljust(w) for v, w in zip(row, ws))
            lines.append("  " + n_.ljust(w0) + "  " + cells)
        return "\n".join(lines)

    __str__ = __repr__


def _jsonable(v):
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, (np.floating, float)):
        f = float(v)
        return f if math.isfinite(f) else (None if math.isnan(f) else str(f))
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, np.bool_):
        return bool(v)
    return v


# ----------------------------------------------------------------------------- progress


class _Progress:
    """Calls ``callback(evaluations, elapsed_seconds)`` at most every 0.1 s."""

    def __init__(self, callback):
        self.callback = callback
        self.t0 = time.perf_counter()
        self.last = 0.0
        self.count = 0

    def tick(self):
        self.count += 1
        now = time.perf_counter() - self.t0
        if now - self.last >= 0.1:
            self.last = now
            self.callback(self.count, now)


class TerminalProgress:
    """A progress indicator on ``stream`` (stderr) shown only after ``after`` seconds and only
    if the stream is a TTY; ``close()`` erases it.  Use as ``autotune(..., progress=p)``."""

    def __init__(self, stream=None, after: float = 1.0, label: str = "tuning"):
        self.stream = sys.stderr if stream is None else stream
        self.after = after
        self.label = label
        self.shown = False
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = bool(isatty and isatty())

    def __call__(self, evaluations: int, elapsed: float) -> None:
        if not self.enabled or elapsed < self.after:
            return
        spin = "|/-\\"[evaluations // 4 % 4]
        self.stream.write(f"\r{self.label} {spin} {evaluations} evaluations, {elapsed:.1f} s")
        self.stream.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown:
            self.stream.write("\r\033[K")
            self.stream.flush()
            self.shown = False


# ----------------------------------------------------------------------------- the tuner


def _check_kappa(kappa) -> float:
    if isinstance(kappa, bool) or not isinstance(kappa, (int, float, np.floating, np.integer)):
        raise ValueError(f"kappa={kappa!r} must be a number in (0, 1] or 'auto'")
    k = float(kappa)
    if not (0.0 < k <= 1.0):
        raise ValueError(f"kappa={kappa!r} must lie in (0, 1] (the fraction of the signal's "
                         "power the smoothed signal keeps, (3.29))")
    return k


def _shape_bounds(family, order, bounds):
    lo = max(order - 1.0, -1.0) + 0.05
    hi = 16.0
    if family == "hermite":
        return []
    names = ("alpha", "beta") if family == "jacobi" else ("alpha",)
    out = []
    bounds = dict(bounds or {})
    unknown = sorted(set(bounds) - set(names))
    if unknown:
        raise ValueError(f"bounds {unknown} do not apply to family={family!r} (shape "
                         f"parameters: {names})")
    for nm in names:
        b = bounds.get(nm, (lo, hi))
        if len(b) != 2 or not (b[0] < b[1]):
            raise ValueError(f"bounds[{nm!r}]={b!r} must be (low, high) with low < high")
        if b[0] <= order - 1 or b[0] <= -1:
            raise ValueError(f"bounds[{nm!r}]={b!r}: {nm} must exceed order-1={order - 1} "
                             "(and -1) for a derivative of this order")
        out.append((float(b[0]), float(b[1])))
    return out


def _initial_shape(family, order, box):
    """The systematic tuning of section 3.1 / Table 3.1: alpha = beta = max(3, order)."""
    s = [max(3.0, float(order))] * len(box)
    return tuple(min(max(v, b[0]), b[1]) for v, b in zip(s, box))


def autotune(
    y,
    ts: float,
    order: int = 1,
    family: str = "jacobi",
    kappa: float | str = 0.99,
    N: int = 1,
    theta="min-delay",
    *,
    j_max: float = -60.0,
    kn_max: float = -50.0,
    max_delay: float | None = None,
    disturbances=(),
    group_delay_band: tuple[float, float] | None = None,
    group_delay_weights: tuple[float, float] = (1.0, 1.0),
    integer_alpha: bool = False,
    realization: str = "fir",
    prefer: str = "delay",
    strategy: str = "multistart",
    seed: int = 0,
    n_starts: int | None = None,
    n_local: int = 3,
    maxiter: int = 40,
    popsize: int = 8,
    bounds: dict | None = None,
    max_window: int | None = None,
    method: str = "midpoint",
    normalize: str | None = "poly",
    tol: float = 1e-4,
    center: bool = False,
    iir_method: str = "bilinear",
    progress: Callable[[int, float], None] | None = None,
    _warm: tuple = (),
    _kp_cache: dict | None = None,
):
    """Tune a differentiator from the measured signal alone by solving (3.30).

    Parameters
    ----------
    y : array_like, 1-d
        The measured signal (finite, not constant).
    ts : float
        Sampling period in seconds.
    order : int
        Derivative order n the filter is for (constraints (3.30b,c) are those of the n-th
        derivative filter; kappa_P uses the order-0 filter of the same design).
    family : {"jacobi", "laguerre", "hermite", "all"}
        ``"all"`` tunes the three and returns an :class:`AutotuneComparison`.
    kappa : float in (0, 1], "auto" or "risk"
        Target power ratio (3.29); ``"auto"`` uses :func:`suggest_kappa` (one minus the
        estimated noise share s of the power).  ``"risk"`` tunes for each
        ``kappa = 1 - c s``, c in :data:`KAPPA_RISK_FACTORS`, and keeps the design (and, with
        ``family="all"``, the family) of smallest :func:`derivative_risk`, the estimated
        mean-square error of the derivative at the filter's delay (no truth needed); the
        result's ``risk`` and ``kappa_scan`` report it.  The factors are scanned with a cheap,
        warm-started search; only the kappa of smallest risk is tuned with the full settings.
    N, theta
        Polynomial degree and evaluation point (not optimised).
    j_max, kn_max : float
        Bounds in dB on the error norm (3.30b) and the relative Nyquist attenuation (3.30c).
    max_delay : float, optional
        Largest tolerable delay in seconds (Remark 3.1).
    disturbances : sequence of (w, max_db)
        Known disturbance frequencies (rad/s) and the largest relative attenuation
        ``w^n |G(w)| / (w_c^n |G(w_c)|)`` in dB allowed there (the eigenmode of section 4.1).
    group_delay_band, group_delay_weights
        Band ``(w1, w2)`` in rad/s on which ``weights[0] * mean + weights[1] * variance`` of the
        group delay (in units of the record length) is added to the objective (chapter 6).
    integer_alpha : bool
        Laguerre only: restrict alpha to integers (realisable as an IIR filter); the result's
        ``integer`` reports the continuous optimum and the thesis' closest-integer design.
    realization : {"fir", "iir"}
        ``"iir"`` (Laguerre, implies ``integer_alpha``) returns ``Laguerre.to_iir`` as
        ``filter``; the constraints are checked on the FIR discretisation, as in section 3.4.2.
    prefer : {"delay", "noise"}
        Which point of the level set ``kappa_P = kappa`` to take: the smallest delay, or the
        smallest white-noise gain of the derivative filter.
    strategy : {"multistart", "differential_evolution"}
        Global search over the shape; both are deterministic for a given ``seed``.
    n_starts, n_local, maxiter, popsize
        Sobol starts (default 8 for Jacobi, 6 for Laguerre), local solves, iterations per local
        solve, DE population multiplier.
    bounds : dict, optional
        ``{"alpha": (lo, hi), "beta": (lo, hi)}``; default ``(order - 1 + 0.05, 16)``.
    max_window : int, optional
        Longest FIR window in samples (default half the record: kappa_P needs valid outputs).
    method, normalize, tol
        FIR discretisation options (see :meth:`Differentiator.discretize`).
    center : bool
        Remove the signal's mean before computing powers (the thesis does not; a large offset
        otherwise makes every kappa below ``1 - offset share`` unreachable).
    progress : callable, optional
        ``progress(evaluations, elapsed_seconds)``, called at most every 0.1 s.
    _warm : tuple of shapes
        Internal (used by ``kappa="risk"``): extra starting shapes of the multistart search.
    _kp_cache : dict, optional
        Internal (used by ``kappa="risk"``): kappa_P of whole-sample windows, shared between
        runs on the same signal with the same discretisation options.

    Returns
    -------
    AutotuneResult or AutotuneComparison

    Examples
    --------
    >>> import orthodiff as od
    >>> from orthodiff.autotuning import autotune
    >>> s = od.examples.two_sines()
    >>> r = autotune(s.y, s.ts, order=1, family="laguerre", kappa=0.99, n_starts=3, n_local=1)
    >>> abs(r.kappa_p - 0.99) < 1e-4 and r.error_norm_db <= -60
    True
    """
    t_start = time.perf_counter()
    if isinstance(kappa, str) and kappa == "risk":
        kw = {k: v for k, v in locals().items() if k not in ("t_start", "kappa")}
        return _autotune_by_risk(kw, t_start)
    ts = check_positive("ts", ts)
    order = check_order(order)
    N = check_int("N", N, 0)
    fam = str(family).lower()
    if fam not in FAMILIES + ("all",):
        raise ValueError(f"family={family!r} must be one of {FAMILIES + ('all',)}")
    check_choice("prefer", prefer, PREFER)
    check_choice("strategy", strategy, STRATEGIES)
    check_choice("realization", realization, REALIZATIONS)
    j_max = float(j_max)
    kn_max = float(kn_max)
    if not (math.isfinite(j_max) and math.isfinite(kn_max)):
        raise ValueError(f"j_max={j_max!r} and kn_max={kn_max!r} must be finite (dB)")
    if max_delay is not None:
        max_delay = check_positive("max_delay", max_delay)
    dist = []
    for item in disturbances or ():
        try:
            w, a = item
        except (TypeError, ValueError):
            raise ValueError(
                f"disturbances entry {item!r} must be a pair (w in rad/s, max_db)") from None
        w = check_positive("disturbance frequency", w)
        if w >= math.pi / ts:
            raise ValueError(f"disturbance frequency w={w!r} rad/s must lie below the Nyquist "
                             f"frequency pi/ts={math.pi / ts!r}")
        dist.append((w, float(a)))
    gd_band = None
    if group_delay_band is not None:
        w1, w2 = (float(v) for v in group_delay_band)
        if not (0 <= w1 < w2 <= math.pi / ts):
            raise ValueError(f"group_delay_band={group_delay_band!r} must satisfy "
                             f"0 <= w1 < w2 <= pi/ts={math.pi / ts!r}")
        gd_band = (w1, w2)
    gdw = tuple(float(v) for v in group_delay_weights)
    if len(gdw) != 2 or min(gdw) < 0:
        raise ValueError(f"group_delay_weights={group_delay_weights!r} must be two numbers >= 0")
    y = _check_signal(y, center)
    if isinstance(kappa, str):
        if kappa != "auto":
            raise ValueError(f"kappa={kappa!r} must be a number in (0, 1], 'auto' or 'risk'")
        kappa = suggest_kappa(y, ts, center=False)
    kappa = _check_kappa(kappa)
    seed = check_int("seed", seed, 0)
    n_local = check_int("n_local", n_local, 1)
    maxiter = check_int("maxiter", maxiter, 1)
    popsize = check_int("popsize", popsize, 1)
    min_len = 2 * (order + 2)
    if y.size < min_len:
        raise ValueError(f"y has {y.size} samples, shorter than any admissible window: a filter "
                         f"of order {order} needs at least {order + 2} taps and kappa_P as many "
                         f"valid outputs (>= {min_len} samples)")
    if max_window is None:
        max_window = y.size // 2
    max_window = check_int("max_window", max_window, order + 2)
    if max_window >= y.size:
        raise ValueError(f"max_window={max_window} must be smaller than the {y.size} samples")
    if integer_alpha or realization == "iir":
        if fam not in ("laguerre",):
            raise ValueError(f"integer_alpha/realization='iir' apply to the Laguerre family "
                             f"(IIR realisation of section 3.2.2), not family={family!r}")
    prog = _Progress(progress) if progress is not None else None

    common = dict(y=y, ts=ts, order=order, kappa=kappa, N=N, theta=theta, method=method,
                  normalize=normalize, tol=tol, center=center, j_max=j_max, kn_max=kn_max,
                  max_delay=max_delay, disturbances=tuple(dist), gd_band=gd_band,
                  gd_weights=gdw, prefer=prefer, max_window=max_window, progress=prog,
                  kp_cache=_kp_cache)
    opts = dict(strategy=strategy, seed=seed, n_starts=n_starts, n_local=n_local,
                maxiter=maxiter, popsize=popsize, integer_alpha=integer_alpha or
                realization == "iir", realization=realization, iir_method=iir_method,
                warm=tuple(_warm))
    if fam == "all":
        results, errors = {}, {}
        for f in FAMILIES:
            try:
                results[f] = _tune_family(f, bounds=None, t0=time.perf_counter(),
                                          common=common, **opts)
            except ValueError as exc:
                errors[f] = str(exc)
        if not results:
            raise ValueError("no family admits a solution: " +
                             "; ".join(f"{k}: {v}" for k, v in errors.items()))
        best = min(results.values(), key=lambda r: r.objective)
        return AutotuneComparison(results=results, best=best,
                                  seconds=time.perf_counter() - t_start)
    return _tune_family(fam, bounds=bounds, t0=t_start, common=common, **opts)


#: Effort of the kappa scan of ``kappa="risk"``: every candidate kappa is tuned with these
#: (capped by the caller's) settings, warm-started from the previous candidate's shape; only the
#: candidate of smallest risk is then re-tuned with the full settings.
_RISK_SCAN_EFFORT = dict(n_starts=0, n_local=1, maxiter=10)
#: Effort of the refinement at the kappa of smallest risk (capped by the caller's settings);
#: the search is warm-started from the scan's shape.
_RISK_REFINE_EFFORT = dict(n_local=2, maxiter=40)


def _risk_shape(r) -> tuple:
    locs = r.local_solutions
    return tuple(locs[0]["shape"]) if locs and "shape" in locs[0] else ()


def _autotune_by_risk(kw, t_start):
    """``kappa="risk"``: tune on a grid of kappas, keep the smallest derivative_risk.

    The scan is cheap: each kappa is tuned with :data:`_RISK_SCAN_EFFORT` (few starts, one
    short local solve), the search warm-started from the shape found for the previous (larger)
    kappa, whose level set lies close by; the kappa of smallest risk is then tuned again with
    the caller's full settings (warm-started from its scan shape) and the better of the two
    kept.  Families without a shape parameter (Hermite) need no search, hence no refinement.
    """
    import dataclasses

    y = _check_signal(kw["y"], kw["center"])
    ts = check_positive("ts", kw["ts"])
    fam = str(kw["family"]).lower()
    if fam not in FAMILIES + ("all",):
        raise ValueError(f"family={kw['family']!r} must be one of {FAMILIES + ('all',)}")
    share = max(1.0 - suggest_kappa(y, ts, center=False), 1e-4)
    kappas = sorted({1.0 - c * share for c in KAPPA_RISK_FACTORS if 1.0 - c * share > 0.0},
                    reverse=True)
    fams = FAMILIES if fam == "all" else (fam,)
    n_starts = kw.get("n_starts")
    full_starts = n_starts if n_starts is not None else 8
    cheap = dict(n_starts=min(_RISK_SCAN_EFFORT["n_starts"], full_starts),
                 n_local=min(_RISK_SCAN_EFFORT["n_local"], kw["n_local"]),
                 maxiter=min(_RISK_SCAN_EFFORT["maxiter"], kw["maxiter"]))
    refine = dict(n_local=min(_RISK_REFINE_EFFORT["n_local"], kw["n_local"]),
                  maxiter=min(_RISK_REFINE_EFFORT["maxiter"], kw["maxiter"]))
    best: dict = {}
    scan: dict = {f: [] for f in fams}
    evals: dict = {f: 0 for f in fams}
    errors = []
    kp_cache: dict = {}  # kappa_P of (shape, whole-sample window): shared by the candidates

    def tune(f, k, warm, **effort):
        with warnings.catch_warnings():
            # the scan's whole-sample mismatches are not the caller's concern; the final
            # result is re-checked below
            warnings.simplefilter("ignore", AutotuneWarning)
            r = autotune(**{**kw, **effort, "family": f, "kappa": k, "_warm": warm,
                                  "_kp_cache": kp_cache})
        evals[f] += r.evaluations
        return r, derivative_risk(r.filter, y, center=True)

    for f in fams:
        warm: tuple = ()
        for k in kappas:
            try:
                r, rk = tune(f, k, warm, **cheap)
            except ValueError as exc:
                errors.append(f"{f}, kappa={k:.6g}: {exc}")
                continue
            sh = _risk_shape(r)
            warm = (sh,) if sh else ()
            scan[f].append([k, rk])
            if f not in best or rk < best[f][0]:
                best[f] = (rk, r, sh)
        if f not in best or not best[f][2]:
            continue  # no solution, or nothing to refine (no shape parameters)
        rk0, r0, sh = best[f]
        try:
            r, rk = tune(f, r0.kappa, (sh,), **refine)
        except ValueError:  # pragma: no cover - the scan found a feasible point here
            continue
        if rk < rk0:
            best[f] = (rk, r, _risk_shape(r))
            for entry in scan[f]:
                if entry[0] == r0.kappa:
                    entry[1] = rk
    if not best:
        raise ValueError("kappa='risk': no kappa of the scan " + ", ".join(f"{k:.6g}" for k in
                         kappas) + " admits a solution: " + "; ".join(errors))
    sec = time.perf_counter() - t_start
    out = {f: dataclasses.replace(r, risk=rk, kappa_scan=tuple(tuple(e) for e in scan[f]),
                                  seconds=sec, evaluations=evals[f])
           for f, (rk, r, _) in best.items()}
    for r in out.values():
        if r.cost > 1e-6:
            warnings.warn(
                f"{r.family}: kappa_P reaches {r.kappa_p:.7g} instead of {r.kappa:g} (cost "
                f"(3.30a) {r.cost:.2e}): the window is a whole number of samples ({r.window}) "
                "and kappa_P jumps where it grows; the constraints hold", AutotuneWarning,
                stacklevel=3)
    if fam != "all":
        return out[fam]
    chosen = min(out.values(), key=lambda r: r.risk)
    return AutotuneComparison(results=out, best=chosen, seconds=sec)


def _tune_family(fam, *, bounds, t0, common, strategy, seed, n_starts, n_local, maxiter,
                 popsize, integer_alpha, realization, iir_method, warm=()):
    order = common["order"]
    box = _shape_bounds(fam, order, bounds)
    prob = _Problem(family=fam, bounds=box, **common)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OrthodiffWarning)
        if not box:
            sols = [prob.evaluate(())]
        elif integer_alpha:
            lo, hi = box[0]
            alphas = list(range(math.floor(lo) + 1 if math.floor(lo) + 1 > order - 1 else
                                math.ceil(lo), math.floor(hi) + 1))
            alphas = [a for a in alphas if lo <= a <= hi]
            if not alphas:
                raise ValueError(f"bounds {box[0]!r} contain no integer alpha")
            sols = sorted((prob.evaluate((float(a),)) for a in alphas),
                          key=lambda c: c.objective)
        else:
            sols = _search(prob, box, strategy, seed, n_starts, n_local, maxiter, popsize,
                           warm=warm)
    best = sols[0]
    if not best.feasible:
        raise ValueError(_infeasible_message(prob, sols))
    sols = sols[1:]
    # Jacobi: remove the whole-sample mismatch with a one-dimensional solve in the shape
    if fam == "jacobi":
        best = _polish_jacobi(prob, best, box)
    elif fam == "laguerre" and not integer_alpha:
        best = _polish_laguerre(prob, best, box)
    integer_info = None
    if integer_alpha:
        integer_info = _integer_report(prob, best, box, strategy, seed, n_starts, n_local,
                                       maxiter, popsize)
    return _finish(prob, fam, best, sols, t0, strategy, seed, realization, iir_method,
                   integer_info)


def _search(prob, box, strategy, seed, n_starts, n_local, maxiter, popsize, warm=()):
    from scipy import optimize

    dim = len(box)
    lo = np.array([b[0] for b in box])
    hi = np.array([b[1] for b in box])
    best_feasible = [math.inf]

    def f(x):
        x = np.clip(np.asarray(x, dtype=float), lo, hi)
        c = prob.evaluate(tuple(x), lazy_best=best_feasible[0])
        if c.feasible:
            best_feasible[0] = min(best_feasible[0], c.objective)
        return c.objective

    starts = [np.array(_initial_shape(prob.family, prob.order, box))]
    starts += [np.clip(np.asarray(w, dtype=float), lo, hi) for w in warm if len(w) == dim]
    if strategy == "multistart":
        m = n_starts if n_starts is not None else (8 if dim == 2 else 6)
        if m > 0:
            from scipy.stats import qmc  # imported only when needed (about 1 s cold)

            sob = qmc.Sobol(dim, scramble=True, seed=seed)
            pts = sob.random(max(1, 1 << max(0, math.ceil(math.log2(m)))))[:m]
            starts += list(qmc.scale(pts, lo, hi))
        vals = [f(s) for s in starts]
        order_idx = np.argsort(vals, kind="stable")
    else:
        res = optimize.differential_evolution(
            f, list(zip(lo, hi)), seed=seed, maxiter=maxiter, popsize=popsize, polish=False,
            init="sobol", tol=1e-3, x0=starts[0], updating="immediate")
        pop = [res.x] + [p for p in getattr(res, "population", [])]
        starts = [np.asarray(p) for p in pop]
        vals = [f(s) for s in starts]
        order_idx = np.argsort(vals, kind="stable")
    chosen = []
    span = hi - lo
    for i in order_idx:
        s = starts[i]
        if all(np.max(np.abs(s - c) / span) > 0.15 for c in chosen):
            chosen.append(s)
        if len(chosen) >= n_local:
            break
    locs = []
    for s in chosen:
        if dim == 1:
            a, b = max(lo[0], s[0] - 0.35 * span[0]), min(hi[0], s[0] + 0.35 * span[0])
            r = optimize.minimize_scalar(lambda v: f([v]), bounds=(a, b), method="bounded",
                                         options={"xatol": 1e-3, "maxiter": maxiter})
            x = np.array([r.x])
            # the bounded search never tries its end points: the best start may be better
            if f(s) < f(x):
                x = s
        else:
            r = optimize.minimize(f, s, method="Nelder-Mead", bounds=list(zip(lo, hi)),
                                  options={"maxfev": maxiter, "xatol": 1e-3, "fatol": 1e-7,
                                           "initial_simplex": _simplex(s, lo, hi)})
            x = r.x if r.fun <= f(s) else s
        c = prob.evaluate(tuple(np.clip(x, lo, hi)))
        if math.isnan(c.error_norm_db) and c.design is not None:
            prob.fill(c, c.design.T, c.kappa_p)
        locs.append(c)
    # distinct local solutions, best first
    locs.sort(key=lambda c: c.objective)
    out = []
    for c in locs:
        if all(max(abs(a - b) / s for a, b, s in zip(c.shape, o.shape, span)) > 1e-3
               for o in out):
            out.append(c)
    return out


def _simplex(s, lo, hi):
    dim = len(s)
    step = 0.15 * (hi - lo)
    pts = [np.array(s, dtype=float)]
    for i in range(dim):
        p = np.array(s, dtype=float)
        p[i] = p[i] + step[i] if p[i] + step[i] <= hi[i] else p[i] - step[i]
        pts.append(p)
    return np.array(pts)


def _polish_jacobi(prob, best, box):
    """At a fixed whole-sample window, move beta (then alpha) so that kappa_P = kappa."""
    from scipy import optimize

    if best.cost < 1e-9:
        return best
    a, b = best.shape
    L = round(best.design.T / prob.ts)
    T = L * prob.ts
    tried = []
    for idx in (1, 0):
        lo, hi = box[idx]
        cur = best.shape[idx]

        def g(v, idx=idx):
            shape = (v, b) if idx == 0 else (a, v)
            return prob.kappa_of(prob.fir(shape, T, 0)) - prob.kappa

        g0 = g(cur)
        # kappa_P grows with beta (weight moves to recent samples) and falls with alpha;
        # search for a sign change on either side
        for direction in (1, -1):
            step = 0.02 * (hi - lo)
            x0, gx0 = cur, g0
            for _ in range(12):
                x1 = min(max(x0 + direction * step, lo), hi)
                if x1 == x0:
                    break
                gx1 = g(x1)
                if gx0 * gx1 <= 0:
                    v = optimize.brentq(g, min(x0, x1), max(x0, x1), xtol=1e-12, rtol=1e-12)
                    shape = (v, b) if idx == 0 else (a, v)
                    cand = _Candidate(shape=tuple(shape))
                    f0 = prob.fir(shape, T, 0)
                    prob.fill(cand, T, prob.kappa_of(f0))
                    if cand.feasible:
                        tried.append(cand)
                    break
                x0, gx0 = x1, gx1
                step *= 1.5
        if tried:
            break
    if not tried:
        return best
    return min(tried, key=lambda c: (c.cost > 1e-6, c.objective))


def _polish_laguerre(prob, best, box):
    """The window of an infinite kernel is a whole number of samples, so kappa_P(T) jumps
    (by about the truncated mass) where the window grows; if the root fell on a jump, a tiny
    change of alpha moves the jump away from the crossing."""
    if best.cost < 1e-9:
        return best
    lo, hi = box[0]
    a = best.shape[0]
    for rel in (1e-4, 3e-4, 1e-3, 3e-3, 1e-2):
        for sgn in (1, -1):
            v = min(max(a * (1 + sgn * rel), lo), hi)
            c = prob.evaluate((v,))
            if c.design is not None and math.isnan(c.error_norm_db):
                prob.fill(c, c.design.T, c.kappa_p)
            if c.feasible and c.cost < 1e-9:
                return c
    return best


def _integer_report(prob, best, box, strategy, seed, n_starts, n_local, maxiter, popsize):
    from .families import Laguerre

    cont = _search(prob, box, strategy, seed, n_starts, n_local, maxiter, popsize)[0]
    info = {"integer_optimum": best.summary(prob.ts), "continuous_optimum": cont.summary(prob.ts)}
    if cont.design is not None:
        ar = float(round(cont.shape[0]))
        if ar <= prob.order - 1:
            ar += 1.0
        d = Laguerre.from_cutoff(cont.design.cutoff, alpha=ar, N=prob.N, theta=prob.theta)
        c = _Candidate(shape=(ar,))
        f0 = prob.fir((ar,), d.T, 0)
        prob.fill(c, d.T, prob.kappa_of(f0))
        info["closest_integer_same_cutoff"] = c.summary(prob.ts)
    return info


def _infeasible_message(prob, sols) -> str:
    kinds = [c.reason for c in sols]
    if kinds and all(k == "long" for k in kinds):
        return (f"kappa={prob.kappa:g} is not reached by any admissible filter: it needs a window "
                f"longer than max_window={prob.max_window} samples (the signal has {prob.n}); "
                "raise kappa or record a longer signal")
    if kinds and all(k == "short" for k in kinds):
        return (f"kappa={prob.kappa:g} is so close to 1 that even a {prob.min_window}-sample "
                "window attenuates more; lower kappa")
    feas = [c for c in sols if c.design is not None]
    if not feas:
        return f"no admissible design found for family={prob.family!r}: {sols[0].reason}"
    c = min(feas, key=lambda c: c.objective)
    v = c.violations
    bounds = {"j_max": ("j_max", prob.j_max, "dB", c.error_norm_db),
              "kn_max": ("kn_max", prob.kn_max, "dB", c.nyquist_db),
              "max_delay": ("max_delay", prob.max_delay, "s", c.delay),
              "max_window": ("max_window", prob.max_window, "samples", c.window)}
    parts = []
    if "max_delay" in v:
        reach = _smallest_admissible_delay(prob)
        bounds["max_delay"] = ("max_delay", prob.max_delay, "s", reach)
    for k in v:
        if k == "max_delay" and bounds[k][3] is None:
            parts.append(f"max_delay={prob.max_delay!r} s ({prob.max_delay / prob.ts:.3g} "
                         "samples), or j_max/kn_max: no evaluated design meets both")
        elif k == "max_delay":
            name, b, unit, val = bounds[k]
            parts.append(f"max_delay={b!r} s ({b / prob.ts:.3g} samples): the smallest delay of "
                         f"an admissible filter found is {val:.4g} s ({val / prob.ts:.4g} "
                         "samples)")
        elif k in bounds:
            name, b, unit, val = bounds[k]
            parts.append(f"{name}={b!r} {unit} (best reached {val:.4g} {unit})")
        else:
            parts.append(f"{k} (exceeded by {v[k]:.3g} dB)")
    if prob.n <= 2 * c.window and "j_max" in v:
        parts.append(f"the signal of {prob.n} samples may be shorter than any admissible window")
    return (f"no {prob.family} differentiator with kappa_P={prob.kappa:g} satisfies the "
            f"constraints; relax " + ", ".join(parts))


def _smallest_admissible_delay(prob):
    """Smallest delay among evaluated designs that break only the delay bound."""
    pool = [c for c in prob.cache.values() if c.design is not None
            and set(c.violations) <= {"max_delay"}]
    pool.sort(key=lambda c: c.delay)
    for c in pool:
        if math.isnan(c.error_norm_db):
            c.error_norm_db = _quick_error_norm_db(prob.fir(c.shape, c.design.T, prob.order))
        if c.error_norm_db <= prob.j_max:
            return c.delay
    return None


def _finish(prob, fam, best, sols, t0, strategy, seed, realization, iir_method, integer_info):
    ts, order = prob.ts, prob.order
    d = prob.make(best.shape, best.design.T)  # Hermite: the unshifted mu
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OrthodiffWarning)
        fir_n = d.discretize(ts, order, prob.method, tol=prob.tol, normalize=prob.normalize)
        fir_0 = d.discretize(ts, 0, prob.method, tol=prob.tol, normalize=prob.normalize)
    realised = fir_n.differentiator
    kp = kappa_p(fir_0, prob.y)
    filt = fir_n
    if realization == "iir":
        filt = realised.to_iir(ts, order, method=iir_method)
    from .discrete.analysis import error_norm
    from .spectra import attenuation

    # error_norm's refinement targets a relative accuracy that round-off denies far below
    # -200 dB; a J far below the bound is reported from the capped rule (within ~1e-3 of J)
    J = _quick_error_norm_db(fir_n)
    if J > prob.j_max - 20.0:
        J = float(error_norm(fir_n, db=True))
    kN = float(attenuation(realised, math.pi / ts, order, db=True))
    cons = {
        "j_max": {"value": J, "bound": prob.j_max, "ok": J <= prob.j_max},
        "kn_max": {"value": kN, "bound": prob.kn_max, "ok": kN <= prob.kn_max},
    }
    if prob.max_delay is not None:
        cons["max_delay"] = {"value": filt.delay, "bound": prob.max_delay,
                             "ok": filt.delay <= prob.max_delay * (1 + 1e-12)}
    for (w, amax) in prob.disturbances:
        a = float(attenuation(realised, w, order, db=True))
        cons[f"disturbance@{w:g}"] = {"value": a, "bound": amax, "ok": a <= amax}
    if realization == "iir":
        cons["iir_error_norm_db"] = {"value": float(filt.error_norm()), "bound": None, "ok": True}
    locs = [best.summary(ts)] + [c.summary(ts) for c in sols if c.shape != best.shape]
    for c in locs[1:]:
        if "delay" in c and "delay" in locs[0]:
            c["delay_vs_chosen_samples"] = (c["delay"] - locs[0]["delay"]) / ts
        c["objective_vs_chosen"] = c["objective"] - locs[0]["objective"]
    cost = abs(kp - prob.kappa) / prob.kappa
    if cost > 1e-6:
        warnings.warn(
            f"kappa_P reaches {kp:.7g} instead of {prob.kappa:g} (cost (3.30a) {cost:.2e}): the "
            f"window is a whole number of samples ({getattr(fir_n, 'window', '?')}) and kappa_P "
            "jumps where it grows; the constraints hold", AutotuneWarning, stacklevel=3)
    return AutotuneResult(
        family=fam, order=order, kappa=prob.kappa, kappa_p=kp,
        cost=cost, differentiator=realised, filter=filt,
        error_norm_db=J, nyquist_attenuation_db=kN, delay=filt.delay,
        delay_samples=filt.delay / ts, window=getattr(filt, "window", None),
        cutoff=realised.cutoff, evaluations=prob.evaluations,
        seconds=time.perf_counter() - t0, local_solutions=tuple(locs), constraints=cons,
        objective=best.objective, prefer=prob.prefer, strategy=strategy, seed=seed,
        integer=integer_info, fir_filter=fir_n, ts=ts,
    )


# ----------------------------------------------------------------------------- CLI


def add_tune_arguments(p) -> None:
    """The arguments of ``orthodiff tune`` (call on the subparser)."""
    p.add_argument("input", nargs="?", help="CSV (with header) or NPY; omitted: shipped example")
    p.add_argument("--column", help="signal column (name or index)")
    p.add_argument("--time-column", help="uniformly sampled time column (default 't'/'time')")
    p.add_argument("--ts", type=float, help="sampling period in seconds (instead of a time column)")
    p.add_argument("--order", type=int, default=1, help="derivative order n (default 1)")
    p.add_argument("--family", default="all", choices=FAMILIES + ("all",))
    p.add_argument("--kappa", default="0.99",
                   help="target power ratio kappa_P in (0, 1], 'auto' or 'risk' (default 0.99)")
    p.add_argument("--N", type=int, default=1, help="polynomial degree N (default 1)")
    p.add_argument("--max-delay", type=float, help="largest tolerable delay in seconds")
    p.add_argument("--j-max", type=float, default=-60.0, help="bound on J (3.12) in dB")
    p.add_argument("--kn-max", type=float, default=-50.0,
                   help="bound on the relative Nyquist attenuation (3.30c) in dB")
    p.add_argument("--prefer", default="delay", choices=PREFER)
    p.add_argument("--integer-alpha", action="store_true",
                   help="Laguerre: integer alpha (IIR-realisable)")
    p.add_argument("--center", action="store_true", help="remove the mean before the powers")
    p.add_argument("--seed", type=int, default=0, help="seed of the global search (default 0)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")


def cli_tune(a, stderr=None):
    """Run ``orthodiff tune`` for parsed arguments ``a``; returns the JSON dict (``--json``) or
    the text to print.  Shows a progress indicator on ``stderr`` (default ``sys.stderr``) for
    searches longer than a second, only on a TTY and never with ``--json``."""
    from .examples import two_sines

    if a.input is None:
        if a.column or a.time_column:
            raise ValueError("--column/--time-column need an INPUT file")
        sig = two_sines()
        y, ts = sig.y, sig.ts
        if a.ts is not None and a.ts != ts:
            raise ValueError(f"the shipped example is sampled at ts={ts}; drop --ts")
    else:
        from .io import read_table, select_signal

        table = read_table(a.input)
        _, y, ts, _ = select_signal(table, a.column, a.time_column, a.ts)
    kappa = a.kappa
    if isinstance(kappa, str) and kappa not in ("auto", "risk"):
        try:
            kappa = float(kappa)
        except ValueError:
            raise ValueError(f"--kappa={a.kappa!r} must be a number in (0, 1], 'auto' or "
                             "'risk'") from None
    bar = None
    if not a.json:
        bar = TerminalProgress(stderr if stderr is not None else sys.stderr, after=1.0)
        if not bar.enabled:
            bar = None
    fam = a.family
    if a.integer_alpha and fam == "all":
        fam = "laguerre"
    try:
        res = autotune(y, ts, order=a.order, family=fam, kappa=kappa, N=a.N,
                       j_max=a.j_max, kn_max=a.kn_max, max_delay=a.max_delay, prefer=a.prefer,
                       integer_alpha=a.integer_alpha, center=a.center, seed=a.seed,
                       progress=bar)
    finally:
        if bar is not None:
            bar.close()
    if a.json:
        d = res.to_dict()
        d["input"] = a.input or "shipped example (thesis Example 3.8, synthetic)"
        return d
    return str(res)


def cmd_tune(a) -> int:
    """``orthodiff tune``: prints the table (or JSON) on stdout; returns the exit code."""
    out = cli_tune(a)
    print(json.dumps(out) if isinstance(out, dict) else out)
    return 0
