"""Laguerre differentiators, thesis section 2.4.2, 3.1.2 and 3.2.2 (FIR part)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import special

from .._format import register
from .._validation import (
    ORDER_NOT_GIVEN,
    as_float_array,
    check_cutoff_below_nyquist,
    check_order,
    check_positive,
    check_window_cells,
    order_or_default,
)
from .base import Differentiator, _check_exponent, _check_N

#: Largest admissible alpha (:class:`Laguerre` refuses larger ones, see its constructor).
ALPHA_MAX = 1e6

#: ``P(0)`` (the leading term of the kernel's polynomial factor at lag 0) is taken as zero when
#: ``|sum_m L_m(theta)| <= _P0_RTOL sum_m |L_m(theta)|``: it is zero in exact arithmetic and
#: nonzero only by rounding (e.g. theta = alpha + 2 with N = 1).
_P0_RTOL = 1e-12

#: Smallest relative tail mass the FIR window rule resolves (smaller ``tol`` are taken as this).
_TOL_FLOOR = 1e-280


@register("laguerre")
@dataclass(frozen=True, kw_only=True, repr=False)
class Laguerre(Differentiator):
    """Laguerre differentiator on the infinite window of lags ``[0, inf)`` (section 2.4.2).

    The weight is ``u^alpha exp(-u)`` with ``u = t / T``: the kernel decays exponentially
    into the past, so for integer alpha it is a rational filter (:meth:`to_iir`,
    :meth:`state_variable_filter`); :meth:`discretize` truncates it to an FIR filter.  The
    delay is ``theta T`` and the cutoff (3.2b) is ``|sum_m L_m(theta)|^(1/(alpha+1)) / T``.

    Parameters
    ----------
    alpha : float
        Real, > -1 and <= :data:`ALPHA_MAX` (1e6); for a derivative of order n it must exceed
        n - 1.  The stopband slope is -20 (alpha + 1) dB/decade.  The normalisation
        ``1 / Gamma(alpha + 1)`` is applied in log space, so large alpha (the factor
        underflows for alpha >= 171) is evaluated without underflow.
    N : int
        Polynomial degree, >= 0.
    T : float
        Time scale in seconds, > 0.
    theta : float or {"min-delay", "delay-free"}
        Evaluation point: ``"min-delay"`` (default) the smallest zero of ``L_{N+1}^(alpha)``,
        ``"delay-free"`` 0 (not allowed with N = 0), or a float, normally in ``[0, inf)``.
        With N = 0 theta is always the zero ``alpha + 1`` of ``L_1^(alpha)``.

    Raises
    ------
    ValueError
        If alpha is <= -1 or > 1e6, N is not a non-negative integer, T is not positive, or theta is
        not admissible.

    Examples
    --------
    >>> import orthodiff as od
    >>> d = od.Laguerre(alpha=3, N=1, T=0.6e-3)
    >>> round(d.delay * 1e3, 4), d.degree_of_exactness(1)  # delay in ms
    (1.6584, 3)
    >>> od.Laguerre(alpha=3, N=0, T=1e-3).delay  # (alpha + 1) T
    0.004
    """

    family = "laguerre"
    alpha: float
    N: int = 0
    T: float
    theta: float | str = "min-delay"
    theta_mode: str = field(init=False, default="", compare=False)

    def __post_init__(self):
        a = _check_exponent(
            "alpha", self.alpha, ALPHA_MAX,
            "the kernel u^alpha e^-u / Gamma(alpha + 1) is evaluated in log space, whose "
            "rounding grows like 1e-16 alpha ln(alpha) relative (3e-9 at alpha = 1e6); such a "
            "kernel is a Gaussian of width sqrt(alpha) T delayed by alpha T: use a smaller "
            "alpha or a Hermite design")
        object.__setattr__(self, "alpha", a)
        object.__setattr__(self, "N", _check_N(self.N))
        object.__setattr__(self, "T", check_positive("T", self.T))
        self._setup_theta()
        # c_m = L_m(theta) m! / Gamma(m + alpha + 1) in log space (sign, log|c_m|): the
        # factor 1 / Gamma(alpha + 1) underflows for alpha >= 171 (and u^alpha overflows).
        m = np.arange(self.N + 1)
        lm = np.array([float(self._poly(int(k), self.theta)) for k in m])
        with np.errstate(divide="ignore"):
            logc = np.log(np.abs(lm)) - self._norm2_log(m)
        object.__setattr__(self, "_lm", lm)
        object.__setattr__(self, "_logc", logc)
        object.__setattr__(self, "_sgnc", np.sign(lm))

    @classmethod
    def from_cutoff(
        cls, cutoff: float, *, alpha: float, N: int = 0, theta="min-delay", ts: float | None = None
    ) -> Laguerre:
        """Scale T from a cutoff frequency by (3.2b).

        The cutoff is proportional to ``1 / T``, so ``T = cutoff(T=1) / cutoff``.

        Parameters
        ----------
        cutoff : float
            Cutoff frequency in rad/s, > 0.
        alpha : float
            Weight exponent, as for :class:`Laguerre`.
        N : int
            Polynomial degree.
        theta : float or {"min-delay", "delay-free"}
            Evaluation point, as for :class:`Laguerre`.
        ts : float, optional
            Accepted (and checked to be > 0) for symmetry with the other families; the
            Laguerre window is truncated at discretisation, so T is not rounded.

        Returns
        -------
        Laguerre

        Raises
        ------
        ValueError
            If ``cutoff`` or ``ts`` is not positive, the parameters are not admissible, or
            the cutoff is undefined (``sum_m L_m(theta) = 0``).

        Examples
        --------
        >>> import orthodiff as od
        >>> d = od.Laguerre.from_cutoff(2010.6, alpha=3, N=1)
        >>> round(d.T * 1e3, 4), round(d.cutoff, 6)
        (0.6082, 2010.6)
        """
        wc = check_positive("cutoff", cutoff)
        if ts is not None:
            check_cutoff_below_nyquist(wc, check_positive("ts", ts))
        probe = cls(alpha=alpha, N=N, T=1.0, theta=theta)
        return probe.with_params(T=probe.cutoff / wc)

    def params(self) -> dict:
        """Constructor arguments ``alpha, N, T, theta`` (theta as requested).

        >>> import orthodiff as od
        >>> od.Laguerre(alpha=3, N=1, T=1e-3, theta=0.5).params()
        {'alpha': 3.0, 'N': 1, 'T': 0.001, 'theta': 0.5}
        """
        th = self.theta if self.theta_mode == "custom" else self.theta_mode
        return dict(alpha=self.alpha, N=self.N, T=self.T, theta=th)

    def _norm2_log(self, m):
        m = np.asarray(m, dtype=float)
        return special.gammaln(m + self.alpha + 1) - special.gammaln(m + 1)

    def _poly(self, m, x):
        return special.eval_genlaguerre(m, self.alpha, x)

    def _zeros(self, k):
        return np.sort(special.roots_genlaguerre(k, self.alpha)[0])

    def _wd(self, u, m, l, logscale):
        # exp(logscale) d^l/du^l [e^-u u^a L_m^(a)] for u > 0 (0 elsewhere), in log space;
        # DLMF 18.9.24 iterated: d^l[e^-u u^a L_m^(a)] = (m+1)_l e^-u u^(a-l) L_{m+l}^(a-l)
        a = self.alpha - l
        pos = u > 0
        uu = np.where(pos, u, 1.0)
        with np.errstate(over="ignore", under="ignore"):
            e = np.exp(logscale + math.log(special.poch(m + 1, l)) - uu + a * np.log(uu))
            val = e * special.eval_genlaguerre(m + l, a, uu)
        return np.where(pos, val, 0.0)

    def _wsum(self, u, l):
        # sum_m c_m d^l/du^l [e^-u u^a L_m^(a)](u) for u > 0, 0 elsewhere: d^l g / du^l * T
        acc = np.zeros(np.shape(u), dtype=float)
        with np.errstate(invalid="ignore"):
            for m in range(self.N + 1):
                if self._sgnc[m]:
                    acc = acc + self._sgnc[m] * self._wd(u, m, l, self._logc[m])
        return acc

    def _limit_at0(self, n):
        """``lim_{u -> 0+} d^n/du^n [u^alpha e^-u P(u)]`` (u = t / T, so ``g^(n)(0+)`` is this
        over ``T^(n+1)``).

        By the series ``u^alpha e^-u P(u) = sum_j e_j u^(alpha+j)`` with ``e_0 = P(0)`` the
        n-th derivative is ``sum_j e_j (alpha+j)_(n falling) u^(alpha+j-n)``; with
        ``alpha > n - 1`` every exponent but the first is positive.  So the limit is 0 for
        ``alpha > n``, ``n! P(0)`` for ``alpha = n``, the infinity of the sign of ``P(0)``
        for ``alpha < n`` and 0 if ``P(0)`` vanishes.  ``P(0) = sum_m L_m(theta) / Gamma(
        alpha + 1)`` (``c_m L_m^(alpha)(0) = L_m(theta) / Gamma(alpha + 1)``); it is taken
        as zero when below ``_P0_RTOL`` times the sum of the magnitudes of its terms
        (zero in exact arithmetic, nonzero by rounding).
        """
        a = self.alpha
        if a > n:
            return 0.0
        s, scale = float(np.sum(self._lm)), float(np.sum(np.abs(self._lm)))
        if abs(s) <= _P0_RTOL * scale:
            return 0.0
        if a < n:
            return math.copysign(math.inf, s)
        return float(math.factorial(n) * s * math.exp(-special.gammaln(a + 1)))

    def kernel_derivative(self, t, n: int = 0) -> np.ndarray:
        """``d^n g / dt^n`` at the lags ``t`` (see :meth:`Differentiator.kernel_derivative`).

        Computed in log space (``u^alpha e^-u / Gamma(alpha + 1)`` as one exponential), so
        large alpha neither underflows nor overflows.  At ``t = 0`` the value is the
        right-hand limit: 0 for ``alpha > n``, ``n! P(0) / T^(n+1)`` for ``alpha = n`` and,
        for ``alpha < n``, the integrable singularity
        ``~ alpha (alpha-1) ... (alpha-n+1) u^(alpha-n) P(0)``: the infinity of the sign of
        ``P(0) = sum_m c_m L_m^(alpha)(0)``, or 0 when ``P(0)`` vanishes (the next term of
        the series, ``u^(alpha-n+1)``, then sets the limit).

        Examples
        --------
        >>> import orthodiff as od
        >>> d = od.Laguerre(alpha=1.5, N=1, T=1.0, theta=5.0)  # c_0 > 0 > c_1
        >>> float(d.kernel_derivative([0.0], 2)[0])
        -inf
        >>> d = od.Laguerre(alpha=1.25, N=1, T=1.0, theta=3.25)  # P(0) = 0
        >>> float(d.kernel_derivative([0.0], 2)[0])
        0.0
        """
        n = check_order(n)
        self._check_order_rule(n)
        t = as_float_array("t", t)
        u = t / self.T
        val = self._wsum(u, n)
        at0 = u == 0
        if np.any(at0):
            val = np.where(at0, self._limit_at0(n), val)
        return val / self.T ** (n + 1)

    def _u_of_lag(self, t):
        return t / self.T

    @property
    def _du_dt(self):
        return 1.0 / self.T

    def _delay_of_theta(self, theta):
        return self.T * theta

    def _delay_free_theta(self):
        return 0.0

    def _pick_min_delay(self, zeros):
        return zeros[0]

    def _check_order_rule(self, n):
        if n > 0 and not self.alpha > n - 1:
            raise ValueError(
                f"alpha={self.alpha!r}: a Laguerre differentiator of order n={n} needs "
                f"alpha > n-1={n - 1}"
            )

    @property
    def support(self):
        """The lags ``(0, inf)`` in seconds."""
        return (0.0, math.inf)

    @property
    def stopband_exponent(self) -> float:
        """mu = alpha + 1 of the stop-band decay ``|G| ~ q / (w T)^mu`` (3.1a).

        >>> import orthodiff as od
        >>> od.Laguerre(alpha=3, N=1, T=1.0).stopband_exponent
        4.0
        """
        return 1.0 + self.alpha

    def asymptote_coefficient(self) -> float:
        """q = ``|sum_n L_n(theta)|`` with ``|G(w)| ~ q / (w T)^(alpha+1)`` for large w (3.1a).

        >>> import orthodiff as od
        >>> od.Laguerre(alpha=2, N=0, T=1.0).asymptote_coefficient()
        1.0
        """
        return abs(float(sum(self._poly(m, self.theta) for m in range(self.N + 1))))

    @property
    def cutoff(self) -> float:
        """(3.2b): ``|sum_n L_n(theta)|^(1/(alpha+1)) / T`` in rad/s.

        Where the asymptote :meth:`asymptote_coefficient` ``/ (w T)^(alpha+1)`` meets 0 dB; a
        ValueError if the sum vanishes.

        >>> import orthodiff as od
        >>> od.Laguerre(alpha=1, N=0, T=1e-3).cutoff  # L_0 = 1: 1 / T
        1000.0
        """
        q = self.asymptote_coefficient()
        if q == 0:
            raise ValueError("sum of L_n(theta) vanishes; the cutoff (3.2b) is undefined")
        return q ** (1.0 / self.stopband_exponent) / self.T

    def _frequency_response0(self, w):
        # int_0^inf e^-u u^a L_m(u) e^{-s u} du = Gamma(m+a+1)/m! s^m / (1+s)^(m+a+1), s = i w T
        s = 1j * np.asarray(w, dtype=float) * self.T
        g = np.zeros(s.shape, dtype=complex)
        for m in range(self.N + 1):
            lm = self._poly(m, self.theta)
            g = g + lm * s**m * np.exp(-(m + self.alpha + 1) * np.log1p(s))
        return g

    def _moment_ratio(self, w):
        s = 1j * w * self.T
        g = np.zeros(s.shape, dtype=complex)
        gs = np.zeros(s.shape, dtype=complex)
        a = self.alpha
        for m in range(self.N + 1):
            lm = float(self._poly(m, self.theta))
            base = np.exp(-(m + a + 1) * np.log1p(s))  # (1+s)^-(m+a+1)
            term = lm * s**m * base
            g = g + term
            # d/ds [s^m (1+s)^-(m+a+1)] = m s^(m-1) (1+s)^-(m+a+1) - (m+a+1) s^m (1+s)^-(m+a+2)
            if m:
                gs = gs + lm * m * s ** (m - 1) * base
            gs = gs - (m + a + 1) * term / (1 + s)
        return -self.T * gs / g

    def _step_sum(self, x):
        # sum_{m>=1} c_m / m e^-x x^(a+1) L_{m-1}^(a+1)(x), x > 0 (0 elsewhere), in log space
        a = self.alpha
        acc = np.zeros(np.shape(x), dtype=float)
        if self.N:
            pos = x > 0
            lx = np.log(np.where(pos, x, 1.0))
            with np.errstate(over="ignore", under="ignore"):
                for m in range(1, self.N + 1):
                    if self._sgnc[m]:
                        e = np.exp(self._logc[m] - math.log(m) + (a + 1) * lx - x)
                        acc = acc + self._sgnc[m] * e * special.eval_genlaguerre(m - 1, a + 1, x)
            acc = np.where(pos, acc, 0.0)
        return acc

    def _step_response(self, t):
        # (2.55), with x = t / T in the polynomial term and the weight of alpha + 1
        x = np.maximum(t / self.T, 0.0)
        return special.gammainc(self.alpha + 1, x) + self._step_sum(x)

    def _primitive2(self, t):
        # G_2(t) = T int_0^u h, u = t / T, p = a + 1, P the regularised lower incomplete gamma:
        #   m = 0:  u P(p,u) - p P(p+1,u) = (u - p) P(p,u) + u^p e^-u / Gamma(p)
        #   m = 1:  c_1 Gamma(p+1) P(p+1,u) = L_1^(a)(theta) [P(p,u) - u^p e^-u / Gamma(p+1)]
        #   m >= 2: c_m / (m (m-1)) e^-u u^(a+2) L_{m-2}^(a+2)(u)
        # (d/du [e^-u u^(a+1) L_{m-1}^(a+1)] = m e^-u u^a L_m^(a), DLMF 18.9.24 inverted).
        a = self.alpha
        p = a + 1.0
        u = np.maximum(t / self.T, 0.0)
        pos = u > 0
        lu = np.log(np.where(pos, u, 1.0))
        P = special.gammainc(p, u)
        with np.errstate(under="ignore"):
            e = np.where(pos, np.exp(p * lu - u - special.gammaln(p)), 0.0)  # u^p e^-u/G(p)
        g2 = (u - p) * P + e
        if self.N >= 1:
            g2 = g2 + float(self._poly(1, self.theta)) * (P - e / p)
        for m in range(2, self.N + 1):
            if self._sgnc[m]:
                with np.errstate(over="ignore", under="ignore"):
                    wgt = np.exp(self._logc[m] - math.log(m * (m - 1)) + (a + 2.0) * lu - u)
                g2 = g2 + np.where(pos, self._sgnc[m] * wgt
                                   * special.eval_genlaguerre(m - 2, a + 2, u), 0.0)
        return self.T * g2

    def _sign_change_points(self, n):
        """Real parts > 0 of the roots of the polynomial factor of ``g^(n)``, ascending.

        ``d^n/du^n [u^alpha e^-u P(u)] = e^-u u^(alpha-n) Q(u)`` with
        ``Q = sum_m c_m (m+1)_n L_{m+n}^(alpha-n)``; the roots of ``Q`` are the eigenvalues of
        its comrade matrix (the Jacobi matrix of the orthonormal ``L_k^(alpha-n)``, its last
        row corrected by the coefficients).  Every sign change of ``g^(n)`` on ``(0, inf)`` is
        among the points; extra points (complex or even roots) do no harm to the mass sums.
        """
        b = self.alpha - n
        k = np.arange(n, self.N + n + 1)
        m = k - n
        with np.errstate(divide="ignore"):
            logd = (self._logc + np.log(special.poch(m + 1.0, n))
                    + 0.5 * (special.gammaln(k + b + 1) - special.gammaln(k + 1.0)))
        d = np.zeros(self.N + n + 1)
        d[n:] = self._sgnc * np.exp(logd - np.max(logd))
        D = int(np.flatnonzero(np.abs(d) > 1e-10)[-1])  # degree (max |d| = 1), tiny top dropped
        if D == 0:
            return np.zeros(0)
        j = np.arange(D, dtype=float)
        M = np.diag(2.0 * j + 1.0 + b)
        off = -np.sqrt(j[1:] * (j[1:] + b))
        M[j[1:].astype(int), j[:-1].astype(int)] = off
        M[j[:-1].astype(int), j[1:].astype(int)] = off
        M[D - 1, :] -= -math.sqrt(D * (D + b)) * d[:D] / d[D]
        r = np.linalg.eigvals(M).real
        return np.sort(r[np.isfinite(r) & (r > 0)])

    def _mass_primitive(self, u, n):
        # G with G' = d^n/du^n [u^alpha e^-u P(u)] and G(inf) = 0: d^(n-1)/du^(n-1) for n >= 1
        # (0 at u = 0 since alpha > n - 1), minus the complementary step response for n = 0
        if n:
            return self._wsum(u, n - 1)
        return self._step_sum(u) - special.gammaincc(self.alpha + 1, u)

    def _tail_quantile(self, n, tol):
        """u where the mass of ``|g^(n)|`` beyond u is ``tol`` of its total (3.9), exactly.

        Between consecutive sign changes ``r_i`` of ``g^(n)`` the mass of ``|g^(n)|`` is
        ``|G(r_{i+1}) - G(r_i)|`` for a primitive G (:meth:`_mass_primitive`, ``G(inf) = 0``),
        so the distribution function is exact at the points; the end is solved by brentq
        within its interval (in log space on the last one).
        """
        from scipy.optimize import brentq

        pts = np.concatenate(([0.0], self._sign_change_points(n)))
        Gp = self._mass_primitive(pts, n)
        mass = np.abs(np.diff(np.append(Gp, 0.0)))  # of [pts_i, pts_{i+1}], the last to inf
        tail = np.cumsum(mass[::-1])[::-1]  # mass beyond pts_i
        # below 1e-280 of the total the tail is not representable (it underflows near there):
        # smaller tolerances give the window of 1e-280
        target = max(tol, _TOL_FLOOR) * tail[0]
        i = int(np.flatnonzero(tail >= target)[-1])
        lo = float(pts[i])
        G1 = lambda x: float(self._mass_primitive(np.array([x]), n)[0])  # noqa: E731
        if i + 1 < len(pts):
            rest, hi, Ghi = float(tail[i + 1]), float(pts[i + 1]), float(Gp[i + 1])
            f = lambda x: abs(Ghi - G1(x)) + rest - target  # noqa: E731
        else:
            lt = math.log(target)
            f = lambda x: math.log(max(abs(G1(x)), 1e-320)) - lt  # noqa: E731
            hi = None
        if not f(lo) > 0:  # the tail is target at lo itself (to rounding)
            return lo
        if hi is not None:
            if not f(hi) < 0:  # the tail beyond hi is target (to rounding)
                return hi
            return brentq(f, lo, hi, xtol=1e-13 * hi, rtol=1e-15)
        hi = max(2.0 * lo, self.alpha + self.N + n + 2.0)
        for _ in range(64):  # |G| ~ e^-u u^(alpha+N): a few doublings at most
            if f(hi) <= 0:
                break
            lo, hi = hi, 2.0 * hi
        else:  # pragma: no cover - only if the total itself is below ~1e-40
            return hi
        return brentq(f, lo, hi, xtol=1e-13 * hi, rtol=1e-15)

    def _fir_window(self, ts, order, tol):
        end = self.T * self._tail_quantile(order, tol)
        check_window_cells(end / ts, design=self, T=self.T, ts=ts, span=end, limit=None)
        L = max(1, math.ceil(end / ts - 1e-9))
        return self, L

    # -- IIR and state-variable realisations (section 3.2.2; orthodiff.discrete.iir / svf)
    def to_iir(self, ts: float, order: int = ORDER_NOT_GIVEN, method: str = "bilinear",
               prewarp: float | None = None):
        """IIR realisation (3.17)-(3.19) for integer alpha, as second-order sections.

        For integer alpha the Laplace transform of the kernel is rational with the
        ``(alpha + N + 1)``-fold pole ``-1/T``; it is discretised by ``method`` (see
        :mod:`orthodiff.discrete.iir` for the delays each method adds).

        Parameters
        ----------
        ts : float
            Sampling period in seconds.
        order : int
            Derivative order n (alpha > n - 1).
            Always pass it: omitting it is deprecated (it falls back to 0, the smoother,
            with a ``DeprecationWarning``).
        method : {"bilinear", "euler", "backward_diff", "zoh", "foh"}
            Discretisation of the continuous transfer function (as in
            :func:`scipy.signal.cont2discrete`).
        prewarp : float, optional
            Frequency in rad/s where the bilinear map is exact (bilinear only; not advisable
            for a differentiator, it scales the n-th derivative gain).

        Returns
        -------
        orthodiff.discrete.iir.IIRFilter
            Second-order sections; its ``ba`` is the direct form of the thesis (Example 3.6,
            section 4.1.3) and its ``delay`` (seconds) includes the method's shift.

        Raises
        ------
        ValueError
            If alpha is not an integer, or an argument breaks its rule.

        Examples
        --------
        >>> import orthodiff as od
        >>> f = od.Laguerre(alpha=5, N=0, T=2.8e-3).to_iir(1e-4, order=1)
        >>> f.filter_order, f.n_sections, round(f.delay * 1e3, 6)
        (6, 3, 16.8)
        """
        from ..discrete.iir import design_iir

        order = order_or_default(order, "to_iir")
        return design_iir(self, ts, order, method, prewarp)

    def state_variable_filter(self, ts: float, order: int = 1, method: str = "bilinear",
                              prewarp: float | None = None, *, max_order: int | None = None):
        """Matched estimates of the derivatives of orders 0..order from one state-variable
        filter (Corollary 3.1, (3.21)-(3.22), (3.26)); integer alpha >= order.

        Parameters
        ----------
        ts : float
            Sampling period in seconds.
        order : int
            Highest derivative order; orders 0..order are estimated from one state.
        method : {"bilinear", "euler", "backward_diff", "zoh", "foh"}
            Discretisation of the continuous state space (as in :meth:`to_iir`).
        prewarp : float, optional
            Frequency in rad/s where the bilinear map is exact (bilinear only).
        max_order : int, optional
            Deprecated name of ``order``.

        Returns
        -------
        orthodiff.discrete.svf.StateVariableFilter
            Its ``apply`` adds a leading axis of length ``order + 1``.

        Examples
        --------
        >>> import orthodiff as od
        >>> s = od.Laguerre(alpha=3, N=1, T=1e-2).state_variable_filter(1e-3, order=2)
        >>> s.orders, s.matched
        ((0, 1, 2), True)
        """
        from ..discrete.svf import design_svf

        return design_svf(self, ts, order, method, prewarp, max_order=max_order)
