"""Jacobi (algebraic) differentiators, thesis section 2.4.3 and 3.1.3."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import special

from .._format import register
from .._validation import (
    ORDER_NOT_GIVEN,
    check_cutoff_below_nyquist,
    check_design_below_nyquist,
    check_int,
    check_order,
    check_positive,
    check_real,
    check_window_cells,
    order_or_default,
)
from .base import Differentiator, _check_exponent, _check_N, _finite_freqs

#: The largest admissible ``alpha`` and ``beta``.  Above it scipy's Gauss-Jacobi rule (the
#: nodes of the min-delay evaluation point and the quadrature of the spectrum) breaks down:
#: its weights carry ``2^(alpha+beta+1)``, which overflows past ``alpha + beta ~ 1020``, and its
#: Newton refinement of the nodes fails from ``alpha ~ 700``.  Such a kernel is already a
#: near-Gaussian bump of width ~``T / sqrt(alpha + beta)`` (or a spike of width ~``T / alpha``
#: at a window end): a Hermite design, or a shorter window, gives the same shape.
PARAM_MAX = 500.0


def _check_param(name: str, value) -> float:
    """alpha or beta: real, in (-1, PARAM_MAX]."""
    return _check_exponent(
        name, value, PARAM_MAX,
        "beyond it the Gauss-Jacobi rule behind the evaluation point and the spectrum over- "
        "and underflows float64; such a kernel is a near-Gaussian of width "
        "~T/sqrt(alpha + beta) (a spike of width ~T/alpha at a window end), so use a Hermite "
        "design or a shorter window T")


@register("jacobi")
@dataclass(frozen=True, kw_only=True, repr=False)
class Jacobi(Differentiator):
    """Jacobi differentiator on the finite window ``[0, T]`` of lags (section 2.4.3).

    The weight is ``(1-u)^alpha (1+u)^beta`` with ``u = 1 - 2 t / T``: ``alpha`` shapes the
    kernel at the newest samples (lag 0), ``beta`` at the oldest (lag T).  The estimate of the
    n-th derivative uses the samples of the last ``T`` seconds only (an FIR filter after
    :meth:`discretize`); the delay is ``(1 - theta) T / 2`` and the amplitude spectrum falls
    by ``-20 (1 + min(alpha, beta))`` dB/decade above :attr:`cutoff` (3.3), (3.6).

    Parameters
    ----------
    alpha, beta : float
        Real, > -1 and <= :data:`PARAM_MAX` (500); for a derivative of order n both must
        exceed n - 1.
    N : int
        Polynomial degree of the projection (N = 0: minimal differentiator), >= 0.
    T : float
        Window length in seconds, > 0.
    theta : float or {"min-delay", "delay-free"}
        Evaluation point: ``"min-delay"`` (default) the largest zero of ``P_{N+1}`` (raised
        degree of exactness, smallest such delay), ``"delay-free"`` 1 (not allowed with
        N = 0), or a float, normally in ``(-1, 1]``; a float above 1 gives a negative delay
        (extrapolation).  With N = 0 theta is always the zero of ``P_1`` (Corollary 2.3).

    Raises
    ------
    ValueError
        If alpha or beta is <= -1 or > 500, N is not a non-negative integer, T is not
        positive, or
        theta is not admissible (see above).

    See Also
    --------
    Laguerre, Hermite : the infinite-window families.

    Examples
    --------
    >>> import orthodiff as od
    >>> d = od.Jacobi(alpha=3, beta=3, N=1, T=3.6e-3)
    >>> round(d.delay / 2e-4, 3), d.degree_of_exactness(1)  # delay in samples of 0.2 ms
    (6.0, 3)
    >>> od.Jacobi(alpha=3, beta=3, N=1, T=3.6e-3, theta="delay-free").delay
    0.0
    """

    family = "jacobi"
    alpha: float
    beta: float
    N: int = 0
    T: float
    theta: float | str = "min-delay"
    theta_mode: str = field(init=False, default="", compare=False)

    def __post_init__(self):
        a = _check_param("alpha", self.alpha)
        b = _check_param("beta", self.beta)
        object.__setattr__(self, "alpha", a)
        object.__setattr__(self, "beta", b)
        object.__setattr__(self, "N", _check_N(self.N))
        object.__setattr__(self, "T", check_positive("T", self.T))
        self._setup_theta()

    # ---------------------------------------------------------------- named special cases
    @classmethod
    def legendre(cls, *, N: int = 0, T: float, theta="min-delay") -> Jacobi:
        """Legendre differentiator: alpha = beta = 0 (Table 2.1), for smoothing (order 0 only).

        Parameters
        ----------
        N : int
            Polynomial degree.
        T : float
            Window length in seconds.
        theta : float or {"min-delay", "delay-free"}
            Evaluation point, as for :class:`Jacobi`.

        Returns
        -------
        Jacobi

        Examples
        --------
        >>> import math, orthodiff as od
        >>> d = od.Jacobi.legendre(N=1, T=1.0)  # theta = 1 / sqrt(3), the zero of P_2
        >>> round(d.delay - (1 - 1 / math.sqrt(3)) / 2, 12)
        0.0
        """
        return cls(alpha=0.0, beta=0.0, N=N, T=T, theta=theta)

    @classmethod
    def gegenbauer(cls, lam: float, *, N: int = 0, T: float, theta="min-delay") -> Jacobi:
        """Gegenbauer differentiator ``C^(lam)``: alpha = beta = lam - 1/2 (Table 2.1).

        Parameters
        ----------
        lam : float
            Gegenbauer parameter, > -1/2 and != 0.
        N : int
            Polynomial degree.
        T : float
            Window length in seconds.
        theta : float or {"min-delay", "delay-free"}
            Evaluation point, as for :class:`Jacobi`.

        Returns
        -------
        Jacobi

        Raises
        ------
        ValueError
            If ``lam <= -1/2`` or ``lam == 0``.

        Examples
        --------
        >>> import orthodiff as od
        >>> d = od.Jacobi.gegenbauer(1.0, T=1.0)
        >>> d.alpha, d.beta
        (0.5, 0.5)
        """
        lam = check_real("lam", lam)
        if lam <= -0.5 or lam == 0:
            raise ValueError(f"lam={lam!r} must be > -1/2 and != 0 (Table 2.1)")
        return cls(alpha=lam - 0.5, beta=lam - 0.5, N=N, T=T, theta=theta)

    @classmethod
    def chebyshev(cls, kind: int, *, N: int = 0, T: float, theta="min-delay") -> Jacobi:
        """Chebyshev differentiator of the first to fourth kind (T, U, V, W of Table 2.1).

        ``(alpha, beta)`` is ``(-1/2, -1/2)``, ``(1/2, 1/2)``, ``(-1/2, 1/2)`` and
        ``(1/2, -1/2)`` for kinds 1 to 4.

        Parameters
        ----------
        kind : {1, 2, 3, 4}
            The kind.
        N : int
            Polynomial degree.
        T : float
            Window length in seconds.
        theta : float or {"min-delay", "delay-free"}
            Evaluation point, as for :class:`Jacobi`.

        Returns
        -------
        Jacobi

        Raises
        ------
        ValueError
            If ``kind`` is not 1, 2, 3 or 4.

        Examples
        --------
        >>> import orthodiff as od
        >>> d = od.Jacobi.chebyshev(3, T=1.0)
        >>> d.alpha, d.beta
        (-0.5, 0.5)
        """
        table = {1: (-0.5, -0.5), 2: (0.5, 0.5), 3: (-0.5, 0.5), 4: (0.5, -0.5)}
        if kind not in table:
            raise ValueError(f"kind={kind!r} must be 1, 2, 3 or 4")
        a, b = table[kind]
        return cls(alpha=a, beta=b, N=N, T=T, theta=theta)

    @classmethod
    def from_cutoff(
        cls,
        cutoff: float,
        *,
        alpha: float,
        beta: float,
        N: int = 0,
        theta="min-delay",
        ts: float | None = None,
    ) -> Jacobi:
        """Window T from a cutoff frequency by (3.6): where the asymptote meets 0 dB.

        The cutoff is proportional to ``1 / T``, so ``T = cutoff(T=1) / cutoff``.

        Parameters
        ----------
        cutoff : float
            Cutoff frequency in rad/s, > 0.
        alpha, beta : float
            Weight exponents, as for :class:`Jacobi`.
        N : int
            Polynomial degree.
        theta : float or {"min-delay", "delay-free"}
            Evaluation point, as for :class:`Jacobi`.
        ts : float, optional
            Sampling period in seconds: the window is rounded to the nearest whole number
            (at least one) of samples, and the realised ``T`` and ``cutoff`` are those of the
            returned object.

        Returns
        -------
        Jacobi

        Raises
        ------
        ValueError
            If ``cutoff`` or ``ts`` is not positive, or the parameters are not admissible.

        Examples
        --------
        >>> import orthodiff as od
        >>> d = od.Jacobi.from_cutoff(2010.6, alpha=3, beta=3, N=1)
        >>> round(d.T * 1e3, 4), round(d.cutoff, 1)
        (3.7867, 2010.6)
        """
        wc = check_positive("cutoff", cutoff)
        probe = cls(alpha=alpha, beta=beta, N=N, T=1.0, theta=theta)
        T = probe.cutoff / wc  # cutoff is proportional to 1/T
        if ts is not None:
            ts = check_positive("ts", ts)
            check_cutoff_below_nyquist(wc, ts)
            L = max(1, round(T / ts))
            T = L * ts
        return probe.with_params(T=T)

    @classmethod
    def with_spectral_zero(cls, w_zero: float, k: int = 2, alpha: float = 5.0, *,
                           ts: float | None = None) -> Jacobi:
        """alpha = beta, N = 0 design whose k-th spectral zero lies at ``w_zero``.

        ``|G|`` vanishes at the zeros of ``J_{alpha+1/2}(w T / 2)`` (section 3.1.3), so
        ``T = 2 j_{alpha+1/2, k} / w_zero``: a notch on a known disturbance frequency.

        Parameters
        ----------
        w_zero : float
            Frequency of the zero in rad/s, > 0.
        k : int
            Which zero (1 = the first), >= 1.
        alpha : float
            ``alpha = beta``, > -1.
        ts : float, optional
            Sampling period: the window is rounded to the nearest whole number of samples (as in
            :meth:`from_cutoff`), which moves the zero by at most half a sample's share; the
            realised zero is ``spectral_zeros(k)[-1]``.

        Returns
        -------
        Jacobi

        Examples
        --------
        >>> import orthodiff as od
        >>> round(od.Jacobi.with_spectral_zero(946.1, k=2, alpha=5).T * 1e3, 2)  # 4.1.2
        27.41
        >>> d = od.Jacobi.with_spectral_zero(946.1, k=2, alpha=5, ts=1e-4)  # on the grid
        >>> round(d.T / 1e-4, 9), round(float(d.spectral_zeros(2)[-1]), 1)
        (274.0, 946.5)
        >>> d = od.Jacobi.with_spectral_zero(1000.0, k=1, alpha=0)  # sinc: T = 2 pi / w_zero
        >>> bool(abs(d.frequency_response([1000.0])[0]) < 1e-12)
        True
        """
        from . import jacobi_fourier as jf

        w_zero = check_positive("w_zero", w_zero)
        k = check_int("k", k, 1)
        alpha = _check_param("alpha", alpha)
        T = float(2.0 * jf.bessel_zeros(alpha + 0.5, k)[-1] / w_zero)
        if ts is not None:
            ts = check_positive("ts", ts)
            T = max(1, round(T / ts)) * ts
        return cls(alpha=alpha, beta=alpha, N=0, T=T)

    def spectral_zeros(self, k: int = 3) -> np.ndarray:
        """The first ``k`` frequencies (rad/s) where ``|G| = 0`` (alpha = beta, N = 0 only).

        ``G(w) = e^{-i w T / 2} Gamma(alpha + 3/2) (4 / (w T))^(alpha + 1/2)
        J_{alpha+1/2}(w T / 2)`` (section 3.1.3), so the zeros are ``2 j_{alpha+1/2, k} / T``.

        Parameters
        ----------
        k : int
            Number of zeros, >= 1.

        Returns
        -------
        numpy.ndarray
            ``k`` ascending frequencies in rad/s.

        Raises
        ------
        ValueError
            If ``alpha != beta`` or ``N != 0`` (no closed form).

        Examples
        --------
        >>> import orthodiff as od
        >>> d = od.Jacobi(alpha=0, beta=0, N=0, T=1.0)  # sinc: zeros at 2 pi k / T
        >>> [round(float(z), 6) for z in d.spectral_zeros(2)]
        [6.283185, 12.566371]
        """
        from . import jacobi_fourier as jf

        if self.alpha != self.beta or self.N != 0:
            raise ValueError(
                f"{self!r}: spectral zeros exist in closed form for Jacobi differentiators with "
                "alpha = beta and N = 0 only (section 3.1.3)"
            )
        return 2.0 * jf.bessel_zeros(self.alpha + 0.5, k) / self.T

    def envelopes(self, w, n: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper envelopes (3.4) of ``|(i w)^n G(w)|``.

        With ``A = a0 / (w T)^(alpha+1)`` and ``B = aT / (w T)^(beta+1)`` the amplitudes of
        the two window-end contributions (:meth:`endpoint_coefficients`), ``|G|`` lies between
        ``|A - B|`` and ``A + B`` asymptotically (large ``w T``).

        Parameters
        ----------
        w : array_like of float
            Angular frequencies in rad/s (the sign is ignored).
        n : int
            Derivative order (>= 0): both envelopes are multiplied by ``|w|^n``.

        Returns
        -------
        lower, upper : numpy.ndarray
            The envelopes, the shape of ``w`` (at ``w = 0``: ``inf``).

        Examples
        --------
        >>> import orthodiff as od
        >>> d = od.Jacobi(alpha=2, beta=2, N=0, T=1.0)
        >>> lo, up = d.envelopes([1e3])
        >>> bool(lo[0] <= abs(d.frequency_response([1e3])[0]) <= up[0])
        True
        """
        n = check_order(n)
        w = np.abs(_finite_freqs(w))
        # in logs: |w|^n a0 / (w T)^(alpha+1) overflows or underflows a float long before the
        # envelopes do (alpha in the tens, w T deep in the stop band or near 0)
        la0, laT = self._log_endpoint_coefficients()
        pos = w > 0
        lw = np.log(np.where(pos, w, 1.0))
        lwT = lw + math.log(self.T)
        lA = la0 + n * lw - (self.alpha + 1) * lwT
        lB = laT + n * lw - (self.beta + 1) * lwT
        hi, d = np.maximum(lA, lB), -np.abs(lA - lB)
        with np.errstate(over="ignore", under="ignore", divide="ignore"):
            # A + B = e^hi (1 + e^d), |A - B| = e^hi (1 - e^d), d <= 0 (-inf: one end vanishes)
            up = np.exp(hi + np.log1p(np.exp(d)))
            lo = np.exp(hi + np.log(-np.expm1(d)))
        return np.where(pos, lo, np.inf), np.where(pos, up, np.inf)

    # ---------------------------------------------------------------- family hooks
    def params(self) -> dict:
        """Constructor arguments ``alpha, beta, N, T, theta`` (theta as requested).

        >>> import orthodiff as od
        >>> od.Jacobi(alpha=3, beta=3, N=1, T=1e-2).params()
        {'alpha': 3.0, 'beta': 3.0, 'N': 1, 'T': 0.01, 'theta': 'min-delay'}
        """
        th = self.theta if self.theta_mode == "custom" else self.theta_mode
        return dict(alpha=self.alpha, beta=self.beta, N=self.N, T=self.T, theta=th)

    def _norm2_log(self, m):
        from . import jacobi_fourier as jf

        return jf.norm2_log(self.alpha, self.beta, m)

    def _poly(self, m, x):
        return special.eval_jacobi(m, self.alpha, self.beta, x)

    def _zeros(self, k):
        return np.sort(special.roots_jacobi(k, self.alpha, self.beta)[0])

    def _wd(self, u, m, l):
        # DLMF 18.9.16 iterated:
        # d^l[w^(a,b) P_m^(a,b)] = (-2)^l (m+1)_l w^(a-l,b-l) P_{m+l}^(a-l,b-l)
        a, b = self.alpha - l, self.beta - l
        inside = (u > -1) & (u < 1)
        uu = np.where(inside, u, 0.0)
        with np.errstate(divide="ignore"):
            wgt = np.exp(a * np.log1p(-uu) + b * np.log1p(uu))
        val = (-2.0) ** l * special.poch(m + 1, l) * wgt * special.eval_jacobi(m + l, a, b, uu)
        val = np.where(inside, val, 0.0)
        # the closed window's end points: value of the limit (0, finite, or inf)
        for edge, expo in ((1.0, a), (-1.0, b)):
            at = u == edge
            if np.any(at):
                lim = self._edge_factor(m, l, edge)
                v = 0.0 if expo > 0 else (lim if expo == 0 else math.copysign(math.inf, lim))
                val = np.where(at, v, val)
        return val

    def _edge_factor(self, m, l, edge):
        # the finite factor of d^l[w P_m] at a window end u = +-1: the term is
        # (1 -+ u)^(exponent - l) times (-2)^l (m+1)_l 2^(other exponent - l) P_{m+l}(edge)
        a, b = self.alpha - l, self.beta - l
        other = 2.0 ** (b if edge == 1.0 else a)
        return (-2.0) ** l * special.poch(m + 1, l) * other * special.eval_jacobi(m + l, a, b,
                                                                                   edge)

    def _singular_limit(self, u, n):
        # at an end where the exponent a - n (or b - n) is negative every term of the sum is
        # (1 -+ u)^(a-n) times a finite factor: the sum is that power times the sum of the
        # factors, so its limit is the infinity of their sum's sign (NaN if they cancel)
        out = np.full(np.shape(u), np.nan)
        a, b = self.alpha - n, self.beta - n
        for edge, expo in ((1.0, a), (-1.0, b)):
            at = u == edge
            if expo >= 0 or not np.any(at):
                continue
            lead = sum(c * self._edge_factor(m, n, edge)
                       for m, c in enumerate(self._coeffs) if c != 0.0)
            if lead != 0.0 and math.isfinite(lead):
                out = np.where(at, math.copysign(math.inf, lead), out)
        return out

    def _u_of_lag(self, t):
        return 1.0 - 2.0 * t / self.T

    @property
    def _du_dt(self):
        return -2.0 / self.T

    def _delay_of_theta(self, theta):
        return (1.0 - theta) * self.T / 2.0

    def _delay_free_theta(self):
        return 1.0

    def _pick_min_delay(self, zeros):
        return zeros[-1]

    def _check_order_rule(self, n):
        if n > 0 and not (self.alpha > n - 1 and self.beta > n - 1):
            raise ValueError(
                f"alpha={self.alpha!r}, beta={self.beta!r}: a Jacobi differentiator of order "
                f"n={n} needs alpha > n-1={n - 1} and beta > n-1={n - 1}"
            )

    @property
    def support(self):
        """The window ``(0, T)`` of lags in seconds."""
        return (0.0, self.T)

    # ---------------------------------------------------------------- spectra and tuning
    def endpoint_coefficients(self) -> tuple[float, float]:
        """Amplitudes a0, aT of the high-frequency terms a0/(wT)^(alpha+1), aT/(wT)^(beta+1).

        Near lag 0 the kernel behaves like A t^alpha, near lag T like B (T-t)^beta; a
        Fourier integral of such an end point decays like Gamma(p+1) / |w|^(p+1).  This is
        the asymptote (3.3) of the thesis, derived independently.

        Returns
        -------
        a0, aT : float
            The dimensionless amplitudes of the contributions of lag 0 and lag T.

        Examples
        --------
        >>> import orthodiff as od
        >>> a0, aT = od.Jacobi(alpha=3, beta=3, N=0, T=1.0).endpoint_coefficients()
        >>> round(a0, 6), round(aT, 6)  # Gamma(4) / B(4, 4) = 6 * 140
        (840.0, 840.0)
        """
        a, b = self.alpha, self.beta
        m = np.arange(self.N + 1)
        lg = special.gammaln
        p1 = np.exp(lg(m + a + 1) - lg(m + 1) - lg(a + 1))  # P_m(1)
        pm1 = (-1.0) ** m * np.exp(lg(m + b + 1) - lg(m + 1) - lg(b + 1))  # P_m(-1)
        s1 = float(np.dot(self._coeffs, p1))
        sm1 = float(np.dot(self._coeffs, pm1))
        base = (a + b + 1) * math.log(2)

        def amp(x, s):  # inf where the amplitude overflows (alpha or beta in the hundreds)
            return math.exp(x) * abs(s) if x < 709.0 else math.inf

        return amp(base + lg(a + 1), s1), amp(base + lg(b + 1), sm1)

    def _log_endpoint_coefficients(self) -> tuple[float, float]:
        """log of :meth:`endpoint_coefficients` (-inf for a vanishing one), without overflow."""
        a, b = self.alpha, self.beta
        m = np.arange(self.N + 1)
        lg = special.gammaln
        p1 = np.exp(lg(m + a + 1) - lg(m + 1) - lg(a + 1))  # P_m(1)
        pm1 = (-1.0) ** m * np.exp(lg(m + b + 1) - lg(m + 1) - lg(b + 1))  # P_m(-1)
        s1 = abs(float(np.dot(self._coeffs, p1)))
        sm1 = abs(float(np.dot(self._coeffs, pm1)))
        base = (a + b + 1) * math.log(2)
        la0 = base + float(lg(a + 1)) + math.log(s1) if s1 > 0 else -math.inf
        laT = base + float(lg(b + 1)) + math.log(sm1) if sm1 > 0 else -math.inf
        return la0, laT

    @property
    def stopband_exponent(self) -> float:
        """mu = 1 + min(alpha, beta) of the stop-band decay ``|G| ~ q / (w T)^mu`` (3.3).

        >>> import orthodiff as od
        >>> od.Jacobi(alpha=3, beta=5, N=1, T=1.0).stopband_exponent
        4.0
        """
        return 1.0 + min(self.alpha, self.beta)

    def asymptote_coefficient(self) -> float:
        """q with ``|G(w)| ~ q / (w T)^mu`` for large w, mu = 1 + min(alpha, beta) (3.3).

        The amplitude of the window end with the smaller exponent (:meth:`endpoint_coefficients`;
        the larger of the two if ``alpha == beta``).

        >>> import orthodiff as od
        >>> round(od.Jacobi(alpha=3, beta=3, N=0, T=1.0).asymptote_coefficient(), 9)
        840.0
        """
        a0, aT = self.endpoint_coefficients()
        if self.alpha < self.beta:
            return a0
        if self.alpha > self.beta:
            return aT
        return max(a0, aT)

    @property
    def cutoff(self) -> float:
        """(3.6): the frequency where the asymptote ``q / (w T)^mu`` equals one, in rad/s.

        ``q^(1/mu) / T``; a ValueError if ``q = 0``.

        >>> import orthodiff as od
        >>> round(od.Jacobi(alpha=2, beta=2, N=0, T=1.0).cutoff ** 3, 9)  # q = 60, mu = 3
        60.0
        """
        mu = self.stopband_exponent
        q = self.asymptote_coefficient()
        if q == 0:
            raise ValueError("the asymptote vanishes for these parameters; no cutoff (3.6)")
        if math.isinf(q):  # q overflows a float, q^(1/mu) does not: take logs
            la0, laT = self._log_endpoint_coefficients()
            a, b = self.alpha, self.beta
            lq = la0 if a < b else laT if a > b else max(la0, laT)
            return math.exp(lq / mu) / self.T
        return q ** (1.0 / mu) / self.T

    def _frequency_response0(self, w):
        # Relative accuracy also in the stop band: window-end (steepest-descent) integrals,
        # saddle-point polygons and Gauss-Jacobi quadrature, see families.jacobi_fourier.
        from . import jacobi_fourier as jf

        return jf.frequency_response(self.alpha, self.beta, self.theta, self.N, self.T, w)

    def _moment_ratio(self, w):
        from . import jacobi_fourier as jf

        p = (self.alpha, self.beta, self.theta, self.N, self.T)
        return jf.first_moment_transform(*p, w) / jf.frequency_response(*p, w)

    def _step_response(self, t):
        # regularised incomplete beta function (thesis section 2.4.3, corrected: the sum runs
        # over m >= 1 and carries a factor 1 / (2 m)):
        # h(t) = I_x(a+1, b+1) + sum_{m=1}^N c_m / (2m) (1-u)^(a+1) (1+u)^(b+1)
        #        P_{m-1}^(a+1, b+1)(u), x = t / T, u = 1 - 2x; h = 1 for t >= T
        a, b, c = self.alpha, self.beta, self._coeffs
        x = np.clip(t / self.T, 0.0, 1.0)
        u = 1.0 - 2.0 * x
        h = special.betainc(a + 1, b + 1, x)
        if self.N:
            # (1-u)^(a+1) (1+u)^(b+1) from x itself: 1 - u computed from u loses the relative
            # precision of a lag near 0 (and 1 + u near T)
            inside = (x > 0) & (x < 1)
            xi = np.where(inside, x, 0.5)
            ln2 = math.log(2.0)
            with np.errstate(under="ignore", over="ignore"):
                wgt = np.exp((a + 1) * (ln2 + np.log(xi)) + (b + 1) * (ln2 + np.log1p(-xi)))
            wgt = np.where(inside, wgt, 0.0)
            for m in range(1, self.N + 1):
                h = h + c[m] / (2 * m) * wgt * special.eval_jacobi(m - 1, a + 1, b + 1, u)
        return np.where(t >= self.T, 1.0, h)

    def _primitive2(self, t):
        # G_2(t) = int_0^t h with h the step response above, x = t / T, u = 1 - 2x,
        # p = a + 1, q = b + 1:
        #   m = 0:  T [x I_x(p,q) - p/(p+q) I_x(p+1,q)]
        #   m = 1:  c_1 / 2 * T / 2 * 2^(a+b+3) B(p+1, q+1) I_x(p+1, q+1)
        #   m >= 2: c_m / (2m) * T / 2 * w^(a+2,b+2)(u) P_{m-2}^(a+2,b+2)(u) / (2(m-1))
        # with I_x(p+1,q) = I_x(p,q) - x^p (1-x)^q / (p B(p,q)) and
        # I_x(p+1,q+1) = I_x(p+1,q) + x^(p+1) (1-x)^q / (q B(p+1,q)) (DLMF 8.17.20-21):
        # one incomplete beta function per point.  Beyond T: G_2(T) + (t - T).
        a, b, c, T = self.alpha, self.beta, self._coeffs, self.T
        p, q = a + 1.0, b + 1.0
        x = np.clip(t / T, 0.0, 1.0)
        inside = (x > 0) & (x < 1)
        xi = np.where(inside, x, 0.5)
        lx, l1x = np.log(xi), np.log1p(-xi)
        lb = special.betaln(p, q)
        I = special.betainc(p, q, x)
        with np.errstate(under="ignore"):
            pw = np.where(inside, np.exp(p * lx + q * l1x - lb), 0.0)  # x^p (1-x)^q / B
        Ip1 = I - pw / p
        g2 = T * (I * (x - p / (p + q)) + pw / (p + q))
        if self.N >= 1:
            # 2^(a+b+3) B(p+1, q+1) c_1 T / 4, and B(p+1,q+1) = B(p,q) p q / ((p+q)(p+q+1))
            lb11 = lb + math.log(p * q / ((p + q) * (p + q + 1.0)))
            coef = c[1] * T / 4.0 * math.exp((a + b + 3.0) * math.log(2.0) + lb11)
            lb10 = lb + math.log(p / (p + q))  # B(p+1, q)
            with np.errstate(under="ignore"):
                pw11 = np.where(inside, np.exp((p + 1.0) * lx + q * l1x - lb10), 0.0)
            g2 = g2 + coef * (Ip1 + pw11 / q)
        if self.N >= 2:
            u = 1.0 - 2.0 * xi
            ln2 = math.log(2.0)
            with np.errstate(under="ignore", over="ignore"):  # (1-u)^(a+2) (1+u)^(b+2)
                wgt = np.where(inside, np.exp((a + 2) * (ln2 + lx) + (b + 2) * (ln2 + l1x)),
                               0.0)
            for m in range(2, self.N + 1):
                g2 = g2 + (c[m] * T / (8.0 * m * (m - 1)) * wgt
                           * special.eval_jacobi(m - 2, a + 2, b + 2, u))
        end = float(np.atleast_1d(g2[x >= 1])[0]) if np.any(x >= 1) else None
        if end is None:
            return g2
        return np.where(t >= T, end + (t - T), g2)

    def _fir_window(self, ts, order, tol):
        L = check_window_cells(self.T / ts, design=self, T=self.T, ts=ts, span=self.T,
                               limit=None)
        if L < 1:
            check_design_below_nyquist(self, ts)  # the usual cause: say so, as realisations do
            raise ValueError(
                f"T={self.T!r} is shorter than half a sample of ts={ts!r}; the window needs at "
                "least one sample"
            )
        realised = self
        if not math.isclose(L * ts, self.T, rel_tol=1e-9):
            self._round_window_warning(self.T, L * ts, ts)
            realised = self.with_params(T=L * ts)
        return realised, L

    # ---------------------------------------------------------------- recursive realisation
    def to_recursive(
        self,
        ts: float,
        order: int = ORDER_NOT_GIVEN,
        bits: int | None = None,
        *,
        input_bits: int = 16,
        lsb: float | None = None,
        state_bits: int | None = 64,
        method: str = "midpoint",
        normalize: str | None = "poly",
    ):
        """Recursive exact-integer realisation (section 3.2.3) for integer alpha and beta.

        The FIR filter of :meth:`discretize` computed recursively in integer arithmetic:
        per-sample cost independent of the window, output equal to the FIR output up to the
        quantisation of the taps.  Shorthand for
        :func:`orthodiff.discrete.recursive.design_recursive`, which documents the details.

        Parameters
        ----------
        ts : float
            Sampling period in seconds (the window is rounded to whole samples).
        order : int
            Derivative order n (alpha, beta > n - 1).
            Always pass it: omitting it is deprecated (it falls back to 0, the smoother,
            with a ``DeprecationWarning``).
        bits : int, optional
            Fractional bits of the taps; ``None``: the largest value whose proven state bound
            fits ``state_bits``.
        input_bits : int
            Signed width of the integer input counts.
        lsb : float, optional
            Quantisation step of float input; ``None``: the input is integer counts.
        state_bits : int or None
            Word of the states (<= 64); ``None``: Python integers.
        method, normalize : str
            As for :meth:`discretize` (the taps must be a polynomial in the tap index:
            ``"midpoint"`` or ``"zoh"``).

        Returns
        -------
        orthodiff.discrete.recursive.RecursiveJacobi

        Raises
        ------
        ValueError
            If alpha or beta is not an integer, or an argument breaks its rule.
        orthodiff.discrete.recursive.StateOverflowError
            If the proven state bound exceeds ``state_bits``.

        Examples
        --------
        >>> import orthodiff as od
        >>> f = od.Jacobi(alpha=3, beta=3, N=1, T=3.4e-3).to_recursive(2e-4, order=1)
        >>> f.window, f.degree, f.cost().past_outputs
        (17, 6, 7)
        """
        from ..discrete.recursive import design_recursive

        order = order_or_default(order, "to_recursive")
        return design_recursive(
            self, ts, order, bits, input_bits=input_bits, lsb=lsb, state_bits=state_bits,
            method=method, normalize=normalize,
        )
