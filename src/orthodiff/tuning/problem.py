"""One tuning problem (3.30): the signal, the options, the candidate designs and their caches.

The parameters split into the *scale* T and the *shape* s (Jacobi ``(alpha, beta)``, Laguerre
``alpha``, Hermite none).  For a shape, :meth:`TuningProblem.solve_scale` finds the scale with
``kappa_P(s, T) = kappa`` by bracketing from the systematic tuning of section 3.1 (the cutoff
below which a fraction ``kappa`` of the signal's power lies, turned into T by (3.2b), (3.6) or
the -3 dB rule) and Brent's method (Laguerre, Hermite) or integer bisection of the window
(Jacobi: its window is a whole number of samples).  :meth:`TuningProblem.evaluate` then fills
a :class:`Candidate` with every quantity the constraints and the objective need.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .measures import SignalSpectrum, aligned_power, use_spectrum
from .options import Constraints, Realization, SearchOptions

__all__ = [
    "FAMILIES",
    "INFEASIBLE",
    "Candidate",
    "NoScaleError",
    "TuningProblem",
    "check_kappa",
    "initial_shape",
    "realised_attenuation_db",
    "search_error_norm_db",
    "shape_bounds",
]

#: The families the tuner knows.
FAMILIES = ("jacobi", "laguerre", "hermite")
#: Objective offset of infeasible points (feasible ones are delays in samples).
INFEASIBLE = 1e6


def check_kappa(kappa) -> float:
    """``kappa`` as a float in (0, 1], or a ValueError naming it.

    Parameters
    ----------
    kappa : float
        Target power ratio (3.29).

    Returns
    -------
    float

    Examples
    --------
    >>> check_kappa(0.99)
    0.99
    >>> check_kappa(1.5)
    Traceback (most recent call last):
    ...
    ValueError: kappa=1.5 must lie in (0, 1] (the fraction of the signal's power the ...
    """
    if isinstance(kappa, bool) or not isinstance(kappa, (int, float, np.floating, np.integer)):
        raise ValueError(f"kappa={kappa!r} must be a number in (0, 1] or 'auto'")
    k = float(kappa)
    if not (0.0 < k <= 1.0):
        raise ValueError(f"kappa={kappa!r} must lie in (0, 1] (the fraction of the signal's "
                         "power the smoothed signal keeps, (3.29))")
    return k


def shape_bounds(family: str, order: int, bounds=None) -> list:
    """The box of the shape search: ``[(lo, hi)]`` per shape parameter of ``family``.

    Parameters
    ----------
    family : {"jacobi", "laguerre", "hermite"}
    order : int
        Derivative order (a shape parameter must exceed ``order - 1``).
    bounds : dict, optional
        ``{"alpha": (lo, hi), "beta": (lo, hi)}``; default ``(order - 1 + 0.05, 16)``.

    Returns
    -------
    list of (float, float)
        Empty for Hermite (no shape parameter).

    Examples
    --------
    >>> shape_bounds("jacobi", 1, {"beta": (2, 5)})
    [(0.05, 16.0), (2.0, 5.0)]
    """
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


def initial_shape(family: str, order: int, box) -> tuple:
    """The systematic tuning of section 3.1 / Table 3.1: ``alpha = beta = max(3, order)``,
    clipped to the box.

    Parameters
    ----------
    family : {"jacobi", "laguerre", "hermite"}
    order : int
        Derivative order.
    box : list of (lo, hi)
        The shape box (:func:`shape_bounds`).

    Returns
    -------
    tuple
        One value per shape parameter.

    Examples
    --------
    >>> initial_shape("jacobi", 1, [(0.05, 16.0), (0.05, 2.0)])
    (3.0, 2.0)
    """
    s = [max(3.0, float(order))] * len(box)
    return tuple(min(max(v, b[0]), b[1]) for v, b in zip(s, box))


def realised_attenuation_db(filt, w: float, reference: float) -> float:
    """``20 log10 |H(w)| / |H(reference)|`` of a discrete filter ``filt``: the aliasing
    measure (3.30c) of the realised filter at ``w = pi / ts`` with the cutoff as reference.

    The thesis states (3.30c) for the continuous response ``w^n G(w)``; the sampled, truncated
    and tap-corrected filter is what aliases, and where the continuous response falls off
    fast (a Gaussian Hermite kernel: thousands of dB at Nyquist) the realised one stays some
    tens of dB down.

    Parameters
    ----------
    filt : DiscreteFilter
        With ``frequency_response`` (a state-variable filter: its highest order).
    w, reference : float
        Frequencies in rad/s.

    Returns
    -------
    float
        dB; ``-inf`` for an exact zero (e.g. a bilinear IIR filter at Nyquist).

    Examples
    --------
    >>> import math, orthodiff as od
    >>> d = od.Hermite(N=1, T=2.7e-3, mu=8.6e-3)       # the shipped example's tuning
    >>> f = d.discretize(2e-4, order=1)
    >>> cont = float(d.attenuation(math.pi / 2e-4, 1, db=True))
    >>> real = realised_attenuation_db(f, math.pi / 2e-4, d.cutoff)
    >>> round(cont), round(real)             # the continuous design, the 84 taps
    (-3846, -102)
    """
    H = np.abs(np.asarray(filt.frequency_response(np.array([float(w), float(reference)]))))
    if H.ndim == 2:
        H = H[-1]
    with np.errstate(divide="ignore"):
        return float(20.0 * np.log10(H[0] / H[1]))


def search_error_norm_db(fn) -> float:
    """J (3.12) in dB as the search evaluates it: :func:`orthodiff.discrete.analysis.error_norm`
    to a relative accuracy of 1e-3 with at most 1024 nodes (singular kernels, alpha near
    ``order - 1``, would make the full refinement expensive); ``+inf`` where J is undefined
    (a ValueError of the quadrature, or NaN), so such a point is infeasible.

    Examples
    --------
    >>> import orthodiff as od
    >>> f = od.Jacobi(alpha=35, beta=36, N=0, T=22 * 5e-3).discretize(5e-3, order=0)
    >>> round(search_error_norm_db(f), 1)
    -91.2
    """
    from ..discrete.analysis import error_norm

    try:
        with np.errstate(all="ignore"):
            J = float(error_norm(fn, rtol=1e-3, max_nodes=1024))
    except ValueError:
        return math.inf
    return math.inf if math.isnan(J) else J


@dataclass
class Candidate:
    """One shape of the search with every quantity its constraints and objective need.

    Attributes
    ----------
    shape : tuple
        The shape parameters (Jacobi ``(alpha, beta)``, Laguerre ``(alpha,)``, Hermite ``()``).
    design : Differentiator or None
        The realised design at the scale solving kappa_P = kappa (None: no scale found).
    kappa_p, kappa_cost
        The reached ratio (3.29) and the cost (3.30a).
    delay, window, error_norm_db, nyquist_db, noise_gain, disturbance_db, group_delay
        The quantities of the n-th derivative FIR filter the constraints and the objective use
        (``error_norm_db`` NaN where it was not needed).
    objective, feasible, violations, reason
        The secondary objective (penalised if infeasible), whether every constraint holds,
        the violated constraints and their excess, why no design exists (``"long"``,
        ``"short"`` or the core's message).
    secondary : float
        The secondary objective without the penalty (what ties between relaxed designs are
        broken by).

    Examples
    --------
    >>> c = Candidate(shape=(3.0,))
    >>> c.feasible, c.objective
    (False, inf)
    """

    shape: tuple
    design: Any = None
    kappa_p: float = math.nan
    kappa_cost: float = math.inf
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
    secondary: float = math.inf

    def summary(self, ts: float) -> dict:
        """The JSON-ready dict of ``AutotuneResult.local_solutions``.

        Examples
        --------
        >>> Candidate(shape=(3.0,), reason="long").summary(1e-3)["reason"]
        'long'
        """
        d = self.design
        out = {"shape": [float(v) for v in self.shape], "objective": self.objective,
               "feasible": self.feasible, "kappa_p": self.kappa_p, "kappa_cost": self.kappa_cost}
        if d is not None:
            out.update(T=d.T, delay=self.delay, delay_samples=self.delay / ts, window=self.window,
                       error_norm_db=self.error_norm_db, nyquist_attenuation_db=self.nyquist_db)
        if self.violations:
            out["violations"] = dict(self.violations)
        if self.reason:
            out["reason"] = self.reason
        return out


class NoScaleError(Exception):
    """No scale reaches kappa within the admissible windows: ``kind`` is ``"long"`` (the window
    would exceed ``max_window``) or ``"short"`` (even the shortest window attenuates more).

    Examples
    --------
    >>> NoScaleError("long").kind
    'long'
    """

    def __init__(self, kind: str, msg: str = ""):
        super().__init__(msg or kind)
        self.kind = kind


class TuningProblem:
    """Everything one tuning run of one family shares: the signal, the options and the caches.

    Parameters
    ----------
    y : ndarray, 1-d
        The checked (and, if asked, centred) signal.
    ts : float
        Sampling period in seconds.
    order : int
        Derivative order.
    family : {"jacobi", "laguerre", "hermite"}
    kappa : float
        Target power ratio (3.29).
    N, theta
        Polynomial degree and evaluation point of the designs.
    constraints : Constraints
        Checked against ``ts`` by the tuner (disturbances below Nyquist).
    search : SearchOptions
        ``prefer`` and ``max_window`` are used here (``max_window`` None: half the record).
    realization : Realization
        The FIR discretisation options.
    box : list of (lo, hi)
        The shape box (:func:`shape_bounds`).
    progress : callable, optional
        Object with ``tick()``, called once per kappa_P evaluation.
    kp_cache : dict, optional
        ``(family, shape, window) -> (kappa_P, order-0 FIR)`` of whole-sample (Jacobi) windows;
        independent of kappa, so ``kappa="risk"`` shares it between its candidates.
    spectrum : SignalSpectrum, optional
        The record's spectral quantities (of ``y``), shared between the problems of one
        tuning call; None: computed here.  kappa_P is evaluated from it wherever
        :func:`~orthodiff.tuning.measures.use_spectrum` says so (long records), by
        convolution otherwise and wherever ``exact`` is set.
    deferred : bool
        True: the tuned result leaves its estimated RMSE (NaN) and, where kappa_P came from
        the spectrum, its check by convolution to the caller (the ``kappa="risk"`` scan
        finishes only the results it keeps).

    Examples
    --------
    >>> import orthodiff as od
    >>> s = od.examples.two_sines()
    >>> prob = TuningProblem(s.y, s.ts, 1, "laguerre", 0.99, box=[(0.05, 16.0)])
    >>> c = prob.evaluate((3.0,))
    >>> abs(c.kappa_p - 0.99) < 1e-6, c.window > 0
    (True, True)
    """

    def __init__(self, y, ts, order, family, kappa, *, N=1, theta="min-delay",
                 center=False, constraints: Constraints | None = None,
                 search: SearchOptions | None = None, realization: Realization | None = None,
                 box=(), progress=None, kp_cache=None, spectrum=None, deferred=False):
        constraints = constraints if constraints is not None else Constraints()
        search = search if search is not None else SearchOptions()
        realization = realization if realization is not None else Realization()
        self.y = y
        self.n = y.size
        if spectrum is None or spectrum.n != y.size:
            spectrum = SignalSpectrum(y, ts)
        self.spectrum = spectrum
        self.c = spectrum.cumulative
        #: True: every kappa_P by convolution (the finishing refinement of the tuner)
        self.exact = False
        #: (taps, delay, kappa_P) of the last order-0 filter checked by convolution
        self.exact_kappa = None
        self.deferred = bool(deferred)
        self.ts, self.order, self.family, self.kappa = ts, order, family, kappa
        self.N, self.theta, self.center = N, theta, center
        self.method, self.normalize = realization.method, realization.normalize
        self.tol = realization.tol
        self.j_max, self.kn_max = constraints.j_max, constraints.kn_max
        self.max_delay = constraints.max_delay
        self.disturbances = constraints.disturbances
        self.gd_band = constraints.group_delay_band
        self.gd_weights = constraints.group_delay_weights
        self.prefer, self.bounds = search.prefer, list(box)
        self.max_window = search.max_window if search.max_window is not None else self.n // 2
        self.min_window = order + 2
        self.evaluations = 0  # kappa_P evaluations
        self.spectral_evaluations = 0  # of which from the spectrum
        self.cache: dict = {}
        self.window_cache: dict = {}
        self.kp_cache: dict = kp_cache if kp_cache is not None else {}
        self.progress = progress
        self.wk = spectrum.power_cutoff(kappa)

    # -- designs -------------------------------------------------------------------------
    def make(self, shape, T):
        """The continuous design of ``shape`` at scale ``T`` (Hermite: the default centre)."""
        from ..families import Hermite, Jacobi, Laguerre

        if self.family == "jacobi":
            return Jacobi(alpha=shape[0], beta=shape[1], N=self.N, T=T, theta=self.theta)
        if self.family == "laguerre":
            return Laguerre(alpha=shape[0], N=self.N, T=T, theta=self.theta)
        return Hermite(N=self.N, T=T, mu=Hermite.default_mu(T, self.N, self.order),
                       theta=self.theta)

    def unit_window(self, shape, order):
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
        from ..discrete.fir import design_fir

        d = self.make(shape, T)
        if self.family == "jacobi":
            L = round(T / self.ts)
            return design_fir(d, self.ts, order, self.method, normalize=self.normalize,
                              cells=L)
        span, start = self.unit_window(shape, order)
        L = max(1, math.ceil(span * T / self.ts - 1e-9))
        if self.family == "hermite":
            d = d.with_params(mu=d.mu - start * T)
        return design_fir(d, self.ts, order, self.method, normalize=self.normalize, cells=L)

    def window_of(self, shape, T, order=0) -> int:
        """FIR window (samples) of ``shape`` at scale ``T``."""
        if self.family == "jacobi":
            return round(T / self.ts)
        span, _ = self.unit_window(shape, order)
        return max(1, math.ceil(span * T / self.ts - 1e-9))

    def kappa_of(self, f) -> float:
        """kappa_P (3.29) of the order-0 FIR ``f`` on the problem's signal (one evaluation)."""
        self.evaluations += 1
        if self.progress is not None:
            self.progress.tick()
        L = f.taps.size
        if not self.exact and use_spectrum(self.n, L):
            self.spectral_evaluations += 1
            return self.spectrum.kappa_p(f)
        out = np.convolve(self.y, f.taps, mode="valid")
        den = aligned_power(self.c, self.n, L, f.delay / self.ts)
        return float(np.mean(out * out) / den)

    # -- the scale solving kappa_P = kappa -------------------------------------------------
    def initial_T(self, shape) -> float:
        """The scale of the systematic tuning (the power cutoff), clipped to the bounds."""
        d1 = self.make(shape, 1.0)
        T = d1.cutoff / self.wk  # every family's cutoff scales like 1/T
        lo, hi = self.T_bounds(shape)
        return min(max(T, lo), hi)

    def T_bounds(self, shape):
        """The scales whose windows lie between ``order + 2`` and ``max_window`` samples."""
        if self.family == "jacobi":
            return self.min_window * self.ts, self.max_window * self.ts
        span, _ = self.unit_window(shape, self.order)
        span0, _ = self.unit_window(shape, 0)
        span = max(span, span0)
        return self.min_window * self.ts / span, self.max_window * self.ts / span

    def solve_scale(self, shape):
        """``(T, order-0 FIR, kappa_P)`` with kappa_P(shape, T) = kappa; raises
        :class:`NoScaleError`."""
        from scipy import optimize  # not at import time: the CLI builds its parser cheaply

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
                    raise NoScaleError("long")
                b = a
                a = min(a + step, uhi)
                ga = g(a)
            lo_u, hi_u = b, a
        else:
            while ga <= 0:
                if a <= ulo:
                    raise NoScaleError("short")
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
                key = (self.family, shape, L) + (("exact",) if self.exact else ())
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
                    raise NoScaleError("long")
                b = a
                a = min(Lmax, max(a + 1, round(a * 1.6)))
            lo_L, hi_L = b, a
        else:
            a = L0
            while g(a) <= 0:
                if a <= Lmin:
                    raise NoScaleError("short")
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
    def evaluate(self, shape, *, lazy_best: float | None = None) -> Candidate:
        """The :class:`Candidate` of ``shape`` (cached); J is skipped where it cannot decide
        (a point already infeasible, or with an objective not below ``lazy_best``)."""
        shape = tuple(round(float(v), 12) for v in shape)
        if shape in self.cache:
            return self.cache[shape]
        cand = Candidate(shape=shape)
        try:
            T, f0, kp = self.solve_scale(shape)
        except NoScaleError as exc:
            cand.reason = exc.kind
            cand.objective = INFEASIBLE + 5.0
            cand.violations = {"kappa": exc.kind}
            self.cache[shape] = cand
            return cand
        except ValueError as exc:  # a design the core refuses (e.g. non-finite kernel)
            cand.reason = str(exc)
            cand.objective = INFEASIBLE + 6.0
            self.cache[shape] = cand
            return cand
        self.fill(cand, T, kp, lazy_best)
        self.cache[shape] = cand
        return cand

    def fill(self, cand, T, kp, lazy_best=None, with_j=True):
        """Evaluate the constraints and the objective of ``cand`` at scale ``T``."""
        from ..spectra import attenuation

        shape = cand.shape
        fn = self.fir(shape, T, self.order)
        d = fn.differentiator
        cand.design, cand.kappa_p = d, kp
        cand.kappa_cost = abs(kp - self.kappa) / self.kappa
        cand.delay, cand.window = fn.delay, fn.window
        cand.noise_gain = float(np.dot(fn.taps, fn.taps))
        wn = math.pi / self.ts
        cand.nyquist_db = realised_attenuation_db(fn, wn, d.cutoff)
        cand.disturbance_db = tuple(float(attenuation(d, w, self.order, db=True))
                                    for w, _ in self.disturbances)
        viol = {}
        try:  # the realised design and the one discretised at the end (Hermite: unshifted)
            wc = max(float(d.cutoff), float(self.make(shape, T).cutoff))
        except (ValueError, OverflowError, ZeroDivisionError):
            wc = math.nan
        if wc > wn:  # no realisation on this grid reaches it (the core refuses it)
            viol["cutoff_above_nyquist"] = 20.0 * math.log10(wc / wn)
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
        cand.objective = cand.secondary = obj
        # J is only needed where it can decide: not for points already infeasible or worse
        skip_j = bool(viol) or (lazy_best is not None and obj >= lazy_best)
        if with_j and not skip_j:
            cand.error_norm_db = search_error_norm_db(fn)
            if cand.error_norm_db > self.j_max:
                viol["j_max"] = cand.error_norm_db - self.j_max
        cand.violations = viol
        cand.feasible = not viol and not math.isnan(cand.error_norm_db)
        if viol:
            cand.objective = INFEASIBLE * (1.0 + sum(min(v, 100.0) for v in viol.values()) / 1e3)
        return cand

    def relaxation(self, cand) -> tuple[float, dict]:
        """How far ``cand`` is from meeting every bound: ``(total in dB, {name: (requested,
        reached, unit)})`` over the violated ones, J (3.12) computed if it was skipped.

        The measure is :func:`orthodiff.tuning.results.relaxation_db`: dB bounds (``j_max``,
        ``kn_max``, disturbances) count their excess in dB, ``max_delay`` and ``max_window``
        ``20 log10(reached / requested)``.  ``(inf, {})`` for a shape without a design.

        Examples
        --------
        >>> import orthodiff as od
        >>> from orthodiff.tuning import Constraints
        >>> s = od.examples.two_sines()
        >>> prob = TuningProblem(s.y, s.ts, 1, "hermite", 0.99,
        ...                      constraints=Constraints(kn_max=-200.0))
        >>> total, parts = prob.relaxation(prob.evaluate(()))
        >>> sorted(parts), total == parts["kn_max"][1] + 200.0
        (['kn_max'], True)
        """
        if cand.design is None:
            return math.inf, {}
        try:
            if float(cand.design.cutoff) > math.pi / self.ts:
                return math.inf, {}  # no realisation on this grid: not a design to return
        except (ValueError, OverflowError, ZeroDivisionError):
            pass
        if math.isnan(cand.error_norm_db):
            fn = self.fir(cand.shape, cand.design.T, self.order)
            cand.error_norm_db = search_error_norm_db(fn)
            if cand.error_norm_db > self.j_max:
                cand.violations = dict(cand.violations, j_max=cand.error_norm_db - self.j_max)
            cand.feasible = not cand.violations
            cand.objective = cand.secondary if cand.feasible else INFEASIBLE * (
                1.0 + sum(min(v, 100.0) for v in cand.violations.values()) / 1e3)
        parts, total = {}, 0.0
        if cand.error_norm_db > self.j_max:
            parts["j_max"] = (self.j_max, cand.error_norm_db, "dB")
            total += cand.error_norm_db - self.j_max
        if cand.nyquist_db > self.kn_max:
            parts["kn_max"] = (self.kn_max, cand.nyquist_db, "dB")
            total += cand.nyquist_db - self.kn_max
        if self.max_delay is not None and cand.delay > self.max_delay:
            parts["max_delay"] = (self.max_delay, cand.delay, "s")
            total += 20.0 * math.log10(cand.delay / self.max_delay)
        if cand.window > self.max_window:
            parts["max_window"] = (self.max_window, cand.window, "samples")
            total += 20.0 * math.log10(cand.window / self.max_window)
        for (w, amax), a in zip(self.disturbances, cand.disturbance_db):
            if a > amax:
                parts[f"disturbance@{w:g}"] = (amax, a, "dB")
                total += a - amax
        return total, parts

    def edge_kappa(self, shape, kind: str) -> float:
        """kappa_P of ``shape`` at its shortest (``kind="short"``) or longest (``"long"``)
        admissible window: the largest and the smallest kappa its level sets reach.

        Examples
        --------
        >>> import orthodiff as od
        >>> s = od.examples.two_sines()
        >>> prob = TuningProblem(s.y, s.ts, 1, "laguerre", 0.99, box=[(0.05, 16.0)])
        >>> prob.edge_kappa((3.0,), "long") < 0.99 < prob.edge_kappa((3.0,), "short")
        True
        """
        lo, hi = self.T_bounds(shape)
        T = lo if kind == "short" else hi
        if self.family == "jacobi":
            T = round(T / self.ts) * self.ts
        return self.kappa_of(self.fir(shape, T, 0))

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
