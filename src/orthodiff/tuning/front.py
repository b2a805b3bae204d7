"""The delay/accuracy front of :func:`orthodiff.tuning.autotune` (issue 11, item 2).

A tuned result answers for one delay.  Its :attr:`~orthodiff.tuning.AutotuneResult.front` is
the set of Pareto-optimal designs over the families, the polynomial degrees N in {0, 1, 2}, the
evaluation points theta (the smallest delay of the raised degree of exactness, the delay-free
point, half-way between them, and the centroid of the weight: :data:`THETA_FRACTIONS`), a
coarse grid of shapes (:func:`front_shapes`: Jacobi ``(alpha, beta)``, Laguerre ``alpha``) and
the scales T: no design of the grid has both a smaller delay and a smaller estimated error
than a point of the front.  Each point is a realised FIR filter whose error is estimated from
the data alone by :func:`~orthodiff.tuning.derivative_rmse` (the frequency-domain unbiased
risk plus the estimated power of the derivative), so no truth is needed to trade delay for
accuracy: :meth:`Front.pick` returns the best point within a delay budget.

How it is computed, and why it is cheap
---------------------------------------
The periodogram, its noise floor and the estimated derivative power are computed once per
signal (:class:`ErrorEstimate`); a filter's estimate then costs one real FFT of its taps
zero-padded to the record length (its response on the periodogram's grid) and a few dot
products.  A design costs one :func:`~orthodiff.discrete.fir.design_fir` call; the windows of
the infinite Laguerre and Hermite kernels are scale invariant (``span * T`` seconds), so each
shape's truncation is found once.  Every (family, N, theta, shape) is scanned over windows
growing by :data:`COARSE_RATIO` from ``order + 2`` samples to ``max_window``, until its
estimate exceeds :data:`STOP_FACTOR` times its smallest one (a longer window of the same
configuration has a larger delay and, past the bias/variance optimum, a larger error).  The
windows of the configurations that came within :data:`REFINE_MARGIN` of the provisional front
are then refined by :data:`FINE_RATIO`, and the Pareto filter applied to all (a point must
improve on the previous one by :data:`MIN_GAIN`).  On the shipped
example (2,000 samples, three families) that is about 1,400 designs in 0.43 s.

Which estimates are trusted
---------------------------
The unbiased risk weights the noise of every periodogram bin by ``|D_k|^2 = w_k^(2n)``; for a
filter that leaves much of a strong line or of the high band unmatched (long delay-free
windows, second derivatives at low SNR) that noise dominates and the estimate can err by a
factor of five, always picked as "best" among hundreds of designs.  :class:`ErrorEstimate`
therefore also computes a plug-in estimate from the signal bins of
:func:`~orthodiff.tuning.derivative_power`; a design enters the front only where the two agree
within :data:`AGREEMENT` (each point states both).  Even so the smallest estimate of many is
slightly optimistic (the designs whose estimate happens to err low are preferred).

What the front does not impose
------------------------------
The bounds (3.30b) on J and (3.30c) on the Nyquist attenuation are proxies for what the
estimate measures directly on the data: a realised filter that passes noise or distorts the
signal has a large estimated error.  They are not imposed on the front; each point reports
its realised Nyquist attenuation (``nyquist_attenuation_db``), the aliasing of content above
the Nyquist frequency being the one thing the samples cannot show.

Hermite designs keep the centre ``mu`` the tuner uses (the smallest centre whose truncated
kernel starts at lag 0): a larger ``mu`` shifts the same weights back, adding delay without
reducing the error beyond the truncation tolerance, so it would never be on the front.
"""

from __future__ import annotations

import json
import math
import time
import warnings
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from .._validation import OrthodiffWarning, check_int, check_order, check_positive
from .measures import (
    LagTables,
    SignalSpectrum,
    _spectrum,
    derivative_rmse_interval,
    signal_bins,
    use_spectrum,
)

__all__ = [
    "FRONT_FAMILIES",
    "FRONT_N",
    "AGREEMENT",
    "COARSE_RATIO",
    "FINE_RATIO",
    "MIN_GAIN",
    "REFINE_MARGIN",
    "STOP_FACTOR",
    "THETA_FRACTIONS",
    "ErrorEstimate",
    "attach_front",
    "Front",
    "FrontPoint",
    "FrontSpec",
    "compute_front",
    "front_shapes",
    "pareto",
]

#: The families a front can cover.
FRONT_FAMILIES = ("jacobi", "laguerre", "hermite")
#: Polynomial degrees of the front's grid (the tuned N is added if it is not among them).
FRONT_N = (0, 1, 2)
#: Evaluation points of N >= 1, as fractions of the way from the smallest delay of the raised
#: degree of exactness (0, ``theta="min-delay"``) to the delay-free point (1,
#: ``theta="delay-free"``) or, negative, to the centroid of the weight (-1: the zero of p_1,
#: the evaluation point of N = 0, a larger delay: a longer, better-centred fit, what second
#: derivatives profit from).  N = 0 has only the zero of p_1.
THETA_FRACTIONS = (-1.0, 0.0, 0.5, 1.0)
#: A configuration's scan of windows stops once its estimate exceeds this multiple of its
#: smallest one (past the bias/variance optimum).
STOP_FACTOR = 1.6
#: Ratio of successive windows of the first, coarse scan of every configuration.
COARSE_RATIO = 1.5
#: Ratio of successive windows where the coarse scan came near the front (within
#: :data:`REFINE_MARGIN` of its error at the same delay).
FINE_RATIO = 1.08
REFINE_MARGIN = 0.1
#: A point of the front improves the estimated error of the previous one by at least this
#: fraction (finer steps are below the estimate's resolution and only lengthen the table).
MIN_GAIN = 0.01
#: Largest ratio between the two estimates (:class:`ErrorEstimate`) of a design on the front.
AGREEMENT = 1.3


def front_shapes(family: str, order: int) -> tuple:
    """The coarse grid of shapes the front tries for ``family`` and derivative ``order``.

    Jacobi: every pair ``(alpha, beta)`` of the values ``v``; Laguerre: every ``alpha`` of
    ``v``; Hermite: no shape parameter.  ``v`` starts just above ``order - 1`` (a kernel
    singular at a window end is still admissible) and grows to about four times ``order + 1``
    (smooth kernels, steep stop bands: what second derivatives need).

    Parameters
    ----------
    family : {"jacobi", "laguerre", "hermite"}
    order : int
        Derivative order n.

    Returns
    -------
    tuple of tuple
        The shapes (``()`` alone for Hermite).

    Examples
    --------
    >>> front_shapes("laguerre", 1)
    ((0.5,), (2.0,), (4.0,), (8.0,))
    >>> len(front_shapes("jacobi", 2)), front_shapes("hermite", 2)
    (12, ((),))
    """
    order = check_order(order)
    if family not in FRONT_FAMILIES:
        raise ValueError(f"family={family!r} must be one of {FRONT_FAMILIES}")
    lo = max(order - 1.0, 0.0) + 0.5
    vals = sorted({lo, float(order + 1), float(2 * order + 2), float(4 * order + 4)})
    if family == "hermite":
        return ((),)
    if family == "laguerre":
        return tuple((v,) for v in vals)
    # alpha (the newest samples' end) above 2 (order + 1) never reached the fronts of the test
    # problems: a kernel that vanishes steeply at lag 0 only adds delay
    return tuple((a, b) for a in vals[:3] for b in vals)


class ErrorEstimate:
    """The estimated RMSE of :func:`~orthodiff.tuning.derivative_rmse` for many filters on one
    signal: the spectra are computed once, each filter costs one FFT of its taps.

    Beside it, :meth:`estimates` returns a second, plug-in estimate from the same spectra,
    ``sqrt(mean_k wt_k (|H_k - D_k|^2 S_k + s2 |H_k|^2))`` with ``S_k = P_k - s2`` in the
    bins :func:`~orthodiff.tuning.measures.signal_bins` counts as signal and 0 in the others.
    ``derivative_rmse`` adds the unbiased risk's ``(|H_k - D_k|^2 - |D_k|^2) (P_k - s2)`` of
    the other bins, which weights their noise by ``|D_k|^2 = w_k^(2n)``; where a filter
    leaves much of the high band unmatched, that noise dominates and the two estimates part.
    The front keeps only designs on which they agree (:data:`AGREEMENT`).

    Parameters
    ----------
    y : array_like, 1-d
        The measured signal (finite, not constant, at least 16 samples).
    ts : float
        Sampling period in seconds.
    order : int
        Derivative order n of the filters.
    center : bool
        Remove the mean first (as ``derivative_rmse`` does by default).

    Examples
    --------
    >>> import math, orthodiff as od
    >>> s = od.examples.two_sines()
    >>> f = od.Jacobi(alpha=3, beta=3, N=1, T=40 * s.ts).discretize(s.ts, order=1)
    >>> est = ErrorEstimate(s.y, s.ts, 1)
    >>> math.isclose(est.rmse(f), od.tuning.derivative_rmse(f, s.y), rel_tol=1e-9)
    True
    """

    def __init__(self, y, ts: float, order: int, *, center: bool = True):
        self.ts = check_positive("ts", ts)
        self.order = check_order(order)
        n, P, s2, wt = _spectrum(y, center, "the front's error estimate")
        self.n = n
        self.om = 2 * math.pi * np.fft.rfftfreq(n, self.ts)
        sig = signal_bins(P, s2)  # the bins derivative_power counts as signal
        a = wt * (P - s2) / n
        self._a = a                                  # every bin: |H - D|^2 (P - s2)
        self._s = np.where(sig, a, 0.0)              # the signal bins alone (the plug-in)
        self._b = wt * s2 / n                        # the noise the filter passes
        # the unbiased risk's -|D|^2 (P - s2) in the noise bins; |D|^2 = w^(2n), no delay
        self._k = float(np.dot(np.where(sig, 0.0, a), self.om ** (2 * self.order)))
        self._jw = (1j * self.om) ** self.order
        self._s2 = float(s2)
        self._lags = None  # LagTables of the weights a and s (long records, on demand)

    def response(self, filt) -> np.ndarray:
        """The filter's response on the periodogram's grid ``2 pi k / (n ts)``.

        Examples
        --------
        >>> import numpy as np, orthodiff as od
        >>> s = od.examples.two_sines()
        >>> f = od.Jacobi(alpha=2, beta=2, N=0, T=10 * s.ts).discretize(s.ts, order=1)
        >>> est = ErrorEstimate(s.y, s.ts, 1)
        >>> bool(np.allclose(est.response(f), f.frequency_response(est.om)))
        True
        """
        taps = getattr(filt, "taps", None)
        if taps is not None and taps.size <= self.n:
            return np.fft.rfft(taps, self.n)
        H = np.asarray(filt.frequency_response(self.om))
        return H[-1] if H.ndim == 2 else H

    def estimates(self, H: np.ndarray, delay: float) -> tuple[float, float]:
        """``(rmse, plug-in rmse)`` of a filter with response ``H`` (on the grid) and delay
        ``delay`` (seconds): the first is :func:`~orthodiff.tuning.derivative_rmse`.

        Examples
        --------
        >>> import orthodiff as od
        >>> s = od.examples.two_sines()
        >>> f = od.Jacobi(alpha=3, beta=3, N=1, T=40 * s.ts).discretize(s.ts, order=1)
        >>> est = ErrorEstimate(s.y, s.ts, 1)
        >>> r, p = est.estimates(est.response(f), f.delay)
        >>> bool(abs(r / p - 1) < 0.05)
        True
        """
        D = self._jw * np.exp(-1j * self.om * delay)
        H2 = H.real ** 2 + H.imag ** 2
        E = H - D
        E2 = E.real ** 2 + E.imag ** 2
        noise = float(np.dot(self._b, H2))
        M = float(np.dot(self._a, E2)) - self._k + noise
        rmse = math.sqrt(max(M, noise, 0.0))
        plug = math.sqrt(max(float(np.dot(self._s, E2)) + noise, 0.0))
        return rmse, plug

    def estimates_from_taps(self, taps, delay: float, max_window: int):
        """:meth:`estimates` of an FIR filter from its taps in O(window) (the record's
        :class:`~orthodiff.tuning.measures.LagTables`, built once for windows up to
        ``max_window``), equal to it up to rounding; None where the tables do not serve
        (a delay outside them).

        ``sum_k a_k |H_k - D_k|^2 = sum a |H|^2 - 2 sum a Re(H conj D) + sum a |D|^2``, the
        first two from the tables, the last a constant (``|D_k|^2 = w_k^(2n)``), and the noise
        part ``s2 mean_k |H_k|^2 = s2 sum(taps^2)`` (Parseval).

        Examples
        --------
        >>> import math, orthodiff as od
        >>> s = od.examples.two_sines()
        >>> f = od.Jacobi(alpha=3, beta=3, N=1, T=40 * s.ts).discretize(s.ts, order=1)
        >>> est = ErrorEstimate(s.y, s.ts, 1)
        >>> r, p = est.estimates(est.response(f), f.delay)
        >>> r2, p2 = est.estimates_from_taps(f.taps, f.delay, 100)
        >>> math.isclose(r, r2, rel_tol=1e-9), math.isclose(p, p2, rel_tol=1e-9)
        (True, True)
        """
        if self._lags is None or self._lags[0][0].max_lag < min(max_window, self.n - 1):
            w2n = self.om ** (2 * self.order)
            self._lags = tuple(
                (LagTables(c, self.n, self.ts, self.order, max_window), float(np.dot(c, w2n)))
                for c in (self._a, self._s))
        h = np.asarray(taps, dtype=float)
        noise = self._s2 * float(np.dot(h, h))
        out = []
        for lt, d2 in self._lags:
            x = lt.cross(h, delay)
            if x is None:
                return None
            out.append(lt.power(h) - 2.0 * x + d2)
        M = out[0] - self._k + noise
        rmse = math.sqrt(max(M, noise, 0.0))
        plug = math.sqrt(max(out[1] + noise, 0.0))
        return rmse, plug

    def rmse(self, filt) -> float:
        """The estimated RMSE of ``filt`` (equal to ``derivative_rmse(filt, y)``).

        Examples
        --------
        >>> import orthodiff as od
        >>> s = od.examples.two_sines()
        >>> f = od.Laguerre(alpha=3, N=1, T=3 * s.ts).discretize(s.ts, order=1)
        >>> r = ErrorEstimate(s.y, s.ts, 1).rmse(f)
        >>> bool(abs(r / od.tuning.derivative_rmse(f, s.y) - 1) < 1e-9)
        True
        """
        if int(getattr(filt, "order", 0)) != self.order:
            raise ValueError(f"the filter is of order {filt.order}; this estimate is for "
                             f"order {self.order}")
        return self.estimates(self.response(filt), float(filt.delay))[0]


@dataclass(frozen=True, eq=False)
class FrontPoint:
    """One design of the delay/accuracy front: a realised filter and its estimated error.

    Attributes
    ----------
    family : str
        ``"jacobi"``, ``"laguerre"`` or ``"hermite"``.
    N : int
        Polynomial degree.
    theta : float
        The realised evaluation point.
    theta_mode : str
        ``"min-delay"``, ``"delay-free"`` or ``"custom"`` (a value between them).
    shape : tuple
        Jacobi ``(alpha, beta)``, Laguerre ``(alpha,)``, Hermite ``(mu,)`` (the realised
        centre, seconds).
    T : float
        Scale in seconds.
    delay, delay_samples : float
        Delay of the estimate in seconds and samples (``filter.delay``; the mid-point rule's
        half sample included, so a delay-free design has -0.5 samples).
    window : int or None
        FIR window in samples (``filter.window``; None for an IIR filter).
    rmse : float
        Estimated root-mean-square error of the derivative at the filter's delay, from the data
        alone (:func:`~orthodiff.tuning.derivative_rmse`), in units of y / s^n.
    plugin_rmse : float
        The second, plug-in estimate of :class:`ErrorEstimate` (the front keeps designs on
        which the two agree within :data:`AGREEMENT`).
    rmse_interval : (float, float) or None
        The uncertainty interval ``(low, high)`` of ``rmse``
        (:func:`~orthodiff.tuning.derivative_rmse_interval`).
    noise_gain : float
        White-noise power gain ``sum(taps**2)`` (units of s^-2n): the output variance per unit
        input variance of white noise.
    filter : DiscreteFilter
        The realised filter of order n (``filter.differentiator`` is its continuous design).
    nyquist_attenuation_db : float
        ``|H(pi/ts)| / |H(w_c)|`` of the realised filter in dB, the measure (3.30c).
    source : str
        ``"grid"`` (a design of the front's grid) or ``"autotune"`` (the tuned design itself).

    Examples
    --------
    >>> import orthodiff as od
    >>> s = od.examples.two_sines()
    >>> r = od.autotune(s.y, s.ts, family="hermite")
    >>> p = r.front[0]
    >>> p.delay == p.filter.delay and p.window == p.filter.window
    True
    """

    family: str
    N: int
    theta: float
    theta_mode: str
    shape: tuple
    T: float
    delay: float
    delay_samples: float
    window: int | None
    rmse: float
    noise_gain: float
    filter: Any = field(repr=False)
    plugin_rmse: float = math.nan
    rmse_interval: tuple | None = None
    nyquist_attenuation_db: float = math.nan
    source: str = "grid"

    @property
    def differentiator(self):
        """The realised continuous design (``filter.differentiator``)."""
        return self.filter.differentiator

    @property
    def params(self) -> dict:
        """The constructor arguments of the realised design."""
        return self.filter.differentiator.params()

    def apply(self, y, *args, **kwargs):
        """The derivative estimate of ``y``: ``self.filter.apply(y, ...)``.

        Examples
        --------
        >>> import numpy as np, orthodiff as od
        >>> s = od.examples.two_sines()
        >>> p = od.autotune(s.y, s.ts, family="hermite").pick()
        >>> bool(np.array_equal(p.apply(s.y), p.filter.apply(s.y), equal_nan=True))
        True
        """
        return self.filter.apply(y, *args, **kwargs)

    def shape_text(self) -> str:
        """The shape as ``alpha=.., beta=..`` / ``alpha=..`` / ``mu=..`` text."""
        if self.family == "jacobi":
            return f"alpha={self.shape[0]:.3g}, beta={self.shape[1]:.3g}"
        if self.family == "laguerre":
            return f"alpha={self.shape[0]:.3g}"
        return f"mu={self.shape[0]:.4g}"

    def to_dict(self) -> dict:
        """The point as a JSON-ready dict (the realised design, not the taps).

        Examples
        --------
        >>> import orthodiff as od
        >>> s = od.examples.two_sines()
        >>> d = od.autotune(s.y, s.ts, family="hermite").front[0].to_dict()
        >>> d["family"], sorted(d)[:4]
        ('hermite', ['N', 'T', 'delay', 'delay_samples'])
        """
        d = self.filter.differentiator

        def num(v):
            return float(v) if v is not None and math.isfinite(v) else None

        att = num(self.nyquist_attenuation_db)
        return {
            "family": self.family, "N": self.N, "theta": self.theta,
            "theta_mode": self.theta_mode, "shape": [float(v) for v in self.shape],
            "T": self.T, "delay": self.delay, "delay_samples": self.delay_samples,
            "window": self.window, "rmse": num(self.rmse), "plugin_rmse": num(self.plugin_rmse),
            "rmse_interval": (None if self.rmse_interval is None
                              else [num(v) for v in self.rmse_interval]),
            "noise_gain": num(self.noise_gain), "nyquist_attenuation_db": att,
            "source": self.source, "method": getattr(self.filter, "method", None),
            "normalize": getattr(self.filter, "normalize", None),
            "differentiator": d.to_dict() if d is not None else None,
        }


@dataclass(frozen=True)
class FrontSpec:
    """What a result needs to compute its front lazily: the (checked) signal and the options
    of the realisation.

    Attributes
    ----------
    y : ndarray
        The signal the tuner used (centred when the tuner centred it).
    ts : float
        Sampling period in seconds.
    order : int
        Derivative order.
    N : int
        The tuned N (added to :data:`FRONT_N`).
    method, normalize, tol
        The FIR discretisation (:class:`~orthodiff.tuning.Realization`).
    max_window : int
        Longest window in samples.

    Examples
    --------
    >>> import orthodiff as od
    >>> s = od.examples.two_sines()
    >>> spec = FrontSpec(y=s.y, ts=s.ts, order=1, max_window=1000)
    >>> spec.method, spec.N
    ('midpoint', 1)
    """

    y: Any = field(repr=False)
    ts: float
    order: int
    N: int = 1
    method: str = "midpoint"
    normalize: str | None = "poly"
    tol: float = 1e-4
    max_window: int | None = None

    def compute(self, families, results=()) -> Front:
        """:func:`compute_front` of this signal over ``families``, with the tuned results'
        designs as candidates (the first of ``results`` is the one marked as chosen)."""
        return compute_front(self.y, self.ts, self.order, families,
                             N=tuple(sorted(set(FRONT_N) | {self.N})), method=self.method,
                             normalize=self.normalize, tol=self.tol, max_window=self.max_window,
                             results=results, center=True)


def attach_front(res, y, ts, order, N, search, realization):
    """``res`` (an AutotuneResult or AutotuneComparison) with the :class:`FrontSpec` its
    ``front`` is computed from on first access (the hook of the tuner; nothing is computed
    here).

    Parameters
    ----------
    res : AutotuneResult or AutotuneComparison
    y : ndarray
        The checked signal the tuner used.
    ts : float
    order, N : int
    search : SearchOptions
        Its ``max_window`` bounds the front's windows.
    realization : Realization
        The FIR discretisation of the front's designs.

    Returns
    -------
    AutotuneResult or AutotuneComparison

    Examples
    --------
    >>> import orthodiff as od
    >>> s = od.examples.two_sines()
    >>> r = od.autotune(s.y, s.ts, family="hermite")
    >>> r.front_spec.order, "front" in vars(r)      # not computed until asked for
    (1, False)
    """
    spec = FrontSpec(y=y, ts=ts, order=order, N=N, method=realization.method,
                     normalize=realization.normalize, tol=realization.tol,
                     max_window=search.max_window)
    if hasattr(res, "results") and hasattr(res, "best"):
        results = {k: replace(r, front_spec=spec) for k, r in res.results.items()}
        return replace(res, results=results, best=results[res.best.family])
    return replace(res, front_spec=spec)


def pareto(points, min_gain: float = 0.0) -> tuple:
    """The points no other point dominates, by increasing delay: the delay strictly grows and
    the estimated error strictly falls along the result (ties: the first of the smaller error).

    Parameters
    ----------
    points : iterable of FrontPoint
        (anything with ``delay`` and ``rmse``).
    min_gain : float in [0, 1)
        Thin the front to steps larger than the estimate's resolution: from the point of
        smallest error towards smaller delays, a point is kept only if its error exceeds that
        of the last point kept by the factor ``1 / (1 - min_gain)``; the point of smallest
        delay replaces the last point kept if it is not kept itself (so both ends stay, and
        every step still gains ``min_gain``).  A point whose ``source`` is ``"autotune"`` is
        kept whenever it is undominated.

    Returns
    -------
    tuple

    Examples
    --------
    >>> from types import SimpleNamespace as P
    >>> pts = [P(delay=1, rmse=5), P(delay=2, rmse=6), P(delay=2, rmse=3), P(delay=3, rmse=3)]
    >>> [(p.delay, p.rmse) for p in pareto(pts)]
    [(1, 5), (2, 3)]
    >>> pts = [P(delay=d, rmse=r) for d, r in [(0, 9), (1, 5), (2, 4.9), (3, 1), (4, 0.99)]]
    >>> [(p.delay, p.rmse) for p in pareto(pts, 0.05)]
    [(0, 9), (2, 4.9), (4, 0.99)]
    """
    pts = sorted((p for p in points if math.isfinite(p.rmse)), key=lambda p: (p.delay, p.rmse))
    out = []
    best = math.inf
    for p in pts:
        if p.rmse < best:  # a later point of the same delay is worse
            out.append(p)
            best = p.rmse
    if min_gain <= 0.0 or len(out) < 3:
        return tuple(out)
    kept = [out[-1]]
    for p in reversed(out[:-1]):
        if p.rmse * (1.0 - min_gain) > kept[-1].rmse or getattr(p, "source", "") == "autotune":
            kept.append(p)
    if kept[-1] is not out[0]:
        if getattr(kept[-1], "source", "") == "autotune" or len(kept) == 1:
            kept.append(out[0])
        else:
            kept[-1] = out[0]
    return tuple(reversed(kept))


@dataclass(frozen=True, eq=False, repr=False)
class Front:
    """The delay/accuracy front: a tuple of :class:`FrontPoint` by increasing delay (and
    decreasing estimated error), with the tuned design and the scan's totals.

    Attributes
    ----------
    points : tuple of FrontPoint
        The Pareto-optimal designs.
    chosen : FrontPoint or None
        The design autotune returned, evaluated the same way (on the front or dominated).
    order : int
        Derivative order.
    ts : float
        Sampling period in seconds.
    families : tuple of str
        The families the grid covered.
    evaluations : int
        Designs whose error was estimated.
    seconds : float
        Wall time of the computation.
    candidates : ndarray
        ``(delay, rmse)`` of every design evaluated whose two estimates agree (for plots).

    Examples
    --------
    >>> import orthodiff as od
    >>> s = od.examples.two_sines()
    >>> front = od.autotune(s.y, s.ts, family="jacobi").front
    >>> all(a.delay < b.delay and a.rmse > b.rmse for a, b in zip(front, front[1:]))
    True
    >>> front.pick(max_delay=10 * s.ts).delay <= 10 * s.ts
    True
    """

    points: tuple
    chosen: FrontPoint | None
    order: int
    ts: float
    families: tuple
    evaluations: int
    seconds: float
    candidates: Any = field(default=None, repr=False)

    def __len__(self) -> int:
        return len(self.points)

    def __iter__(self):
        return iter(self.points)

    def __getitem__(self, i):
        return self.points[i]

    @property
    def delays(self) -> np.ndarray:
        """Delays of the points in seconds."""
        return np.array([p.delay for p in self.points])

    @property
    def rmses(self) -> np.ndarray:
        """Estimated RMSEs of the points."""
        return np.array([p.rmse for p in self.points])

    def chosen_index(self) -> int | None:
        """Index of the tuned design on the front, or None if a point dominates it."""
        for i, p in enumerate(self.points):
            if p is self.chosen:
                return i
        return None

    def dominating(self, point: FrontPoint) -> tuple:
        """The points of the front with a delay and an estimated error no larger than
        ``point``'s (``point`` itself if it is on the front)."""
        return tuple(p for p in self.points if p.delay <= point.delay and p.rmse <= point.rmse)

    def pick(self, max_delay: float | None = None, *,
             max_delay_samples: float | None = None) -> FrontPoint:
        """The point of smallest estimated error whose delay is within a budget.

        Parameters
        ----------
        max_delay : float, optional
            Budget in seconds.
        max_delay_samples : float, optional
            Budget in samples (instead of ``max_delay``).  Neither: the point of smallest
            estimated error of the whole front (the last one).

        Returns
        -------
        FrontPoint

        Raises
        ------
        ValueError
            If the budget is below the smallest delay on the front (the message names it), or
            both budgets are given.

        Examples
        --------
        >>> import orthodiff as od
        >>> s = od.examples.two_sines()
        >>> front = od.autotune(s.y, s.ts, family="hermite").front
        >>> front.pick() is front[-1]
        True
        >>> front.pick(max_delay_samples=-5)
        Traceback (most recent call last):
        ...
        ValueError: max_delay_samples=-5 is below the smallest delay on the front, ...
        """
        if max_delay is not None and max_delay_samples is not None:
            raise ValueError(f"give max_delay={max_delay!r} (s) or max_delay_samples="
                             f"{max_delay_samples!r}, not both")
        if not self.points:
            raise ValueError("the front is empty: no design of the grid has a finite estimate")
        if max_delay is None and max_delay_samples is None:
            return self.points[-1]
        if max_delay_samples is not None:
            name, given = "max_delay_samples", max_delay_samples
            budget = _finite("max_delay_samples", max_delay_samples) * self.ts
        else:
            name, given = "max_delay", max_delay
            budget = _finite("max_delay", max_delay)
        tol = 1e-9 * self.ts
        within = [p for p in self.points if p.delay <= budget + tol]
        if not within:
            p0 = self.points[0]
            raise ValueError(
                f"{name}={given!r} is below the smallest delay on the front, {p0.delay:.6g} s "
                f"({p0.delay_samples:.4g} samples, {p0.family} N={p0.N}); allow at least that "
                "delay")
        return min(within, key=lambda p: p.rmse)

    def plot(self, ax=None, **kwargs):
        """Draw the front (see :func:`orthodiff.plotting.plot_front`); returns the axes.

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> import matplotlib.pyplot as plt, orthodiff as od
        >>> s = od.examples.two_sines()
        >>> front = od.autotune(s.y, s.ts, family="hermite").front
        >>> ax = front.plot()
        >>> len(ax.lines[0].get_xdata()) == len(front)
        True
        >>> plt.close(ax.figure)
        """
        from ..plotting import plot_front

        return plot_front(self, ax=ax, **kwargs)

    def to_list(self) -> list:
        """The points as a list of JSON-ready dicts."""
        return [p.to_dict() for p in self.points]

    def to_json(self, **kw) -> str:
        """:meth:`to_list` as JSON (``kw`` passed to ``json.dumps``)."""
        return json.dumps(self.to_list(), **kw)

    def __repr__(self) -> str:
        head = (f"delay/accuracy front: order {self.order}, {len(self.points)} Pareto-optimal "
                f"of {self.evaluations} designs ({', '.join(self.families)}), "
                f"{self.seconds:.2f} s")
        cols = ("", "family", "N", "theta", "shape", "T (s)", "delay (s)", "delay (samples)",
                "window", f"est. RMSE d{self.order}y/dt{self.order}", "interval", "noise gain")
        rows = []
        for p in self.points:
            rows.append(("*" if p is self.chosen else "", p.family, str(p.N),
                         p.theta_mode if p.theta_mode != "custom" else f"{p.theta:.4g}",
                         p.shape_text(), f"{p.T:.4g}", f"{p.delay:.4g}",
                         f"{p.delay_samples:.2f}", "IIR" if p.window is None else str(p.window),
                         f"{p.rmse:.4g}", _interval_text(p.rmse_interval),
                         f"{p.noise_gain:.3g}"))
        w = [max(len(c), *(len(r[i]) for r in rows)) if rows else len(c)
             for i, c in enumerate(cols)]
        lines = [head, "  " + "  ".join(c.ljust(wi) for c, wi in zip(cols, w)).rstrip()]
        lines += ["  " + "  ".join(v.ljust(wi) for v, wi in zip(r, w)).rstrip() for r in rows]
        c = self.chosen
        if c is not None:
            if self.chosen_index() is not None:
                lines.append("  * autotune's choice (on the front)")
            else:
                dom = self.dominating(c)
                lines.append(f"  autotune's choice ({c.family}, delay {c.delay_samples:.2f} "
                             f"samples, est. RMSE {c.rmse:.4g}) is dominated by "
                             f"{len(dom)} point(s) of the front")
        return "\n".join(lines)

    __str__ = __repr__


def _interval_text(iv) -> str:
    if iv is None:
        return "-"
    return f"[{iv[0]:.3g}, {iv[1]:.3g}]"


def _finite(name, v) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name}={v!r} must be a number")
    v = float(v)
    if not math.isfinite(v):
        raise ValueError(f"{name}={v!r} must be finite")
    return v


# ------------------------------------------------------------------------ the computation
class _Config:
    """One (family, N, theta, shape): its designs at any window."""

    def __init__(self, family, N, frac, shape, order, ts, tol):
        from ..families import Hermite, Jacobi, Laguerre

        self.family, self.N, self.frac, self.shape = family, N, frac, shape
        self.order, self.ts = order, ts
        if family == "jacobi":
            self.cls = Jacobi
            self.kw = dict(alpha=shape[0], beta=shape[1], N=N)
        elif family == "laguerre":
            self.cls = Laguerre
            self.kw = dict(alpha=shape[0], N=N)
        else:
            self.cls = Hermite
            self.kw = dict(N=N)
        if family == "jacobi":
            self.span, self.start = 1.0, 0.0
        else:
            d1 = self._make(1.0, "min-delay")
            ts_ref = 1e-6
            realised, L = d1.fir_window(ts_ref, order, tol)
            self.span = L * ts_ref
            self.start = d1.mu - realised.mu if family == "hermite" else 0.0
        # theta as the designs are built with: the mode (min-delay, delay-free) or a value;
        # during the scan the realised value (scale invariant), which skips the root finding
        t0 = float(self._make(1.0, "min-delay").theta)
        if N == 0 or frac == 0.0:
            self.spec, self.value = "min-delay", t0
        else:
            if frac < 0:  # towards the centroid: the zero of p_1 (the N = 0 design's theta)
                kw, self.kw = self.kw, dict(self.kw, N=0)
                t1 = float(self._make(1.0, "min-delay").theta)
                self.kw = kw
            elif family == "hermite":  # the delay-free point of the realised (shifted) centre
                t1 = self._make(1.0, "min-delay").mu - self.start
            else:
                t1 = float(self._make(1.0, "delay-free").theta)
            self.value = float(t0 + abs(frac) * (t1 - t0))
            self.spec = "delay-free" if frac == 1.0 else self.value

    def _make(self, T, theta):
        kw = dict(self.kw, T=T, theta=theta)
        if self.family == "hermite":
            kw["mu"] = self.cls.default_mu(T, self.N, self.order)
        return self.cls(**kw)

    def design(self, L: int, method, normalize, exact: bool = False):
        """The FIR filter of ``L`` cells (``exact``: theta as its mode, for the front)."""
        from ..discrete.fir import design_fir

        T = L * self.ts / self.span
        d = self._make(T, self.spec if exact else self.value)
        if self.family == "hermite":
            d = d.with_params(mu=d.mu - self.start * T)
        return design_fir(d, self.ts, self.order, method, normalize=normalize, cells=L)


def _windows(lo: int, hi: int, ratio: float) -> list:
    out, L = [], float(lo)
    while round(L) <= hi:
        if not out or round(L) > out[-1]:
            out.append(int(round(L)))
        L *= ratio
    if out and out[-1] < hi:
        out.append(hi)
    return out


def _point(filt, rmse, plug, source="grid") -> FrontPoint:
    from .problem import realised_attenuation_db

    d = filt.differentiator
    fam = d.family
    shape = ((d.alpha, d.beta) if fam == "jacobi" else (d.alpha,) if fam == "laguerre"
             else (d.mu,))
    taps = getattr(filt, "taps", None)
    gain = float(np.dot(taps, taps)) if taps is not None else math.nan
    try:
        att = realised_attenuation_db(filt, math.pi / filt.ts, d.cutoff)
    except ValueError:
        att = math.nan
    return FrontPoint(family=fam, N=d.N, theta=float(d.theta), theta_mode=d.theta_mode,
                      shape=tuple(float(v) for v in shape), T=float(d.T),
                      delay=float(filt.delay), delay_samples=float(filt.delay) / filt.ts,
                      window=getattr(filt, "window", None), rmse=rmse, plugin_rmse=plug,
                      noise_gain=gain, filter=filt, nyquist_attenuation_db=att, source=source)


def _agree(r: float, p: float) -> bool:
    return math.isfinite(r) and r > 0 and p > 0 and max(r / p, p / r) <= AGREEMENT


def compute_front(y, ts: float, order: int = 1, families=FRONT_FAMILIES, *, N=FRONT_N,
                  theta_fractions=THETA_FRACTIONS, shapes: dict | None = None,
                  method: str = "midpoint", normalize: str | None = "poly", tol: float = 1e-4,
                  max_window: int | None = None, results=(), center: bool = True) -> Front:
    """The delay/accuracy front of the signal ``y`` (see the module's description).

    Parameters
    ----------
    y : array_like, 1-d
        The measured signal (finite, not constant, at least 16 samples).
    ts : float
        Sampling period in seconds.
    order : int
        Derivative order n.
    families : sequence of str
        Families of the grid (of :data:`FRONT_FAMILIES`).
    N : sequence of int
        Polynomial degrees.
    theta_fractions : sequence of float in [-1, 1]
        Evaluation points of N >= 1 (see :data:`THETA_FRACTIONS`): from the smallest delay of
        the raised degree of exactness (0) to the delay-free point (1) or to the centroid of
        the weight (-1).
    shapes : dict, optional
        family -> sequence of shapes (default :func:`front_shapes`).
    method, normalize, tol
        The FIR discretisation (see :func:`~orthodiff.discrete.fir.design_fir`).
    max_window : int, optional
        Longest window in samples (default half the record).
    results : sequence of AutotuneResult
        Tuned results whose filters join the candidates; the first is the ``chosen`` design.
    center : bool
        Remove the mean before estimating (a constant has no derivative).

    Returns
    -------
    Front

    Examples
    --------
    >>> import orthodiff as od
    >>> s = od.examples.two_sines()
    >>> front = compute_front(s.y, s.ts, 1, ["laguerre"], N=[1])
    >>> front.families, front[0].delay < front[-1].delay, front[0].rmse > front[-1].rmse
    (('laguerre',), True, True)
    """
    from .measures import check_signal

    t0 = time.perf_counter()
    ts = check_positive("ts", ts)
    order = check_order(order)
    y = check_signal(y, center)
    fams = tuple(dict.fromkeys(str(f).lower() for f in families))
    for f in fams:
        if f not in FRONT_FAMILIES:
            raise ValueError(f"family {f!r} must be one of {FRONT_FAMILIES}")
    Ns = tuple(sorted({check_int("N", v, 0) for v in N}))
    fracs = tuple(float(v) for v in theta_fractions)
    if any(not (-1.0 <= v <= 1.0) for v in fracs):
        raise ValueError(f"theta_fractions={theta_fractions!r} must lie in [-1, 1]")
    hi = y.size // 2 if max_window is None else check_int("max_window", max_window, order + 2)
    if hi >= y.size:
        raise ValueError(f"max_window={max_window} must be smaller than the {y.size} samples")
    lo = order + 2
    if hi < lo:
        raise ValueError(f"y has {y.size} samples: too short for a window of {lo} samples "
                         "and as many valid outputs")
    est = ErrorEstimate(y, ts, order, center=False)  # y is centred already if asked
    cands: dict = {}  # (config index, L) -> (delay, rmse, plug)
    configs = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OrthodiffWarning)
        for fam in fams:
            fam_shapes = (shapes or {}).get(fam) or front_shapes(fam, order)
            for n_ in Ns:
                for frac in (fracs if n_ > 0 else (0.0,)):
                    for shape in fam_shapes:
                        try:
                            configs.append(_Config(fam, n_, frac, tuple(shape), order, ts, tol))
                        except ValueError:
                            continue  # a shape the family refuses for this order

        def run(ci, L):
            if (ci, L) in cands:
                return cands[(ci, L)]
            try:
                f = configs[ci].design(L, method, normalize)
            except ValueError:
                cands[(ci, L)] = None
                return None
            rp = (est.estimates_from_taps(f.taps, f.delay, hi)
                  if use_spectrum(est.n, f.taps.size) else None)
            r, p = rp if rp is not None else est.estimates(np.fft.rfft(f.taps, est.n), f.delay)
            cands[(ci, L)] = (f.delay, r, p)
            return cands[(ci, L)]

        # stage 1: every configuration on a coarse grid of windows, up to past its optimum
        coarse = _windows(lo, hi, COARSE_RATIO)
        scanned = {}
        for ci in range(len(configs)):
            best, done = math.inf, []
            for L in coarse:
                c = run(ci, L)
                if c is None:
                    continue
                done.append(L)
                e = max(c[1], c[2])
                best = min(best, e)
                if e > STOP_FACTOR * best:
                    break
            scanned[ci] = done
        # stage 2: refine the windows of the configurations near the provisional front
        prov = _front_of(cands)
        for ci, done in scanned.items():
            for i, L in enumerate(done):
                c = cands[(ci, L)]
                if not _agree(c[1], c[2]) or c[1] > (1 + REFINE_MARGIN) * _envelope(prov, c[0]):
                    continue
                a = done[i - 1] if i > 0 else lo
                b = done[i + 1] if i + 1 < len(done) else min(hi, round(L * COARSE_RATIO))
                for L2 in _windows(a, b, FINE_RATIO):
                    run(ci, L2)
        keys = _front_keys(cands)
        # the front's points, with theta as its mode (the same taps), and the tuned designs
        pts = []
        spectral = use_spectrum(est.n)
        for ci, L in keys:
            f = configs[ci].design(L, method, normalize, exact=True)
            rp = est.estimates_from_taps(f.taps, f.delay, hi) if spectral else None
            r, p = rp if rp is not None else est.estimates(est.response(f), f.delay)
            pts.append(_point(f, r, p))
        chosen = None
        for i, res in enumerate(results):
            filt = res.filter
            r, p = est.estimates(est.response(filt), float(filt.delay))
            pt = _point(filt, r, p, source="autotune")
            if _agree(r, p):
                pts.append(pt)
            if i == 0:
                chosen = pt
    front = pareto(pts, MIN_GAIN)
    # the uncertainty of the front's estimates (and the tuned design's): one call each
    done = {}
    # long records: the intervals from the record's periodograms, computed once
    spec = SignalSpectrum(y, ts, risk_center=False) if use_spectrum(y.size) else None
    for p in front + ((chosen,) if chosen is not None else ()):
        if id(p) not in done:
            e = (spec.rmse_interval(p.filter) if spec is not None
                 else derivative_rmse_interval(p.filter, y, center=False))
            done[id(p)] = replace(p, rmse_interval=(e.low, e.high))
    front = tuple(done[id(p)] for p in front)
    chosen = done[id(chosen)] if chosen is not None else None
    trusted = [c for c in cands.values() if c is not None and _agree(c[1], c[2])]
    delays = np.array([c[0] for c in trusted])
    errs = np.array([c[1] for c in trusted])
    return Front(points=front, chosen=chosen, order=order, ts=ts, families=fams,
                 evaluations=len(cands) + len(results), seconds=time.perf_counter() - t0,
                 candidates=np.column_stack([delays, errs]) if delays.size else
                 np.empty((0, 2)))


def _front_of(cands) -> list:
    """(delay, rmse) of the Pareto front of the agreeing candidates, by increasing delay."""
    return [cands[k][:2] for k in _front_keys(cands)]


def _front_keys(cands) -> list:
    items = [(v[0], v[1], k) for k, v in cands.items() if v is not None and _agree(v[1], v[2])]
    items.sort(key=lambda t: (t[0], t[1]))
    out, best = [], math.inf
    for _d, r, k in items:
        if r < best:
            out.append(k)
            best = r
    return out


def _envelope(front, delay: float) -> float:
    """The smallest error of the front within ``delay`` (inf before its first point)."""
    best = math.inf
    for d, r in front:
        if d > delay:
            break
        best = r
    return best
