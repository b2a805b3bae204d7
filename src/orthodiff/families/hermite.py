"""Hermite differentiators, thesis section 2.4.1, 3.1.1 and 3.2.1."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import special

from .._format import register
from .._validation import (
    TruncationWarning,
    check_cutoff_below_nyquist,
    check_order,
    check_positive,
    check_window_cells,
    warn,
)
from .base import Differentiator, _check_N, truncation_lags

_MINUS_3DB = 10 ** (-3 / 20)


@register("hermite")
@dataclass(frozen=True, kw_only=True, repr=False)
class Hermite(Differentiator):
    """Hermite differentiator: Gaussian weight ``exp(-u^2)`` with ``u = (mu - t) / T``
    (section 2.4.1).

    The kernel lives on the whole real line of lags and is centred at the lag ``mu``; ``mu``
    must be large enough that the part at negative lags (the future) is negligible
    (:meth:`default_mu` gives such a centre).  The FIR discretisation truncates the kernel
    symmetrically in mass around ``mu`` and shifts it to start at lag 0; the realised
    (smaller) ``mu`` and delay are those of the filter.  The delay is ``mu - theta T``; the
    stop band is Gaussian (faster than any power of w), the cutoff is the -3 dB frequency.

    Parameters
    ----------
    N : int
        Polynomial degree, >= 0.
    T : float
        Scale in seconds, > 0.
    mu : float
        Centre of the kernel in seconds, > 0.
    theta : float or {"min-delay", "delay-free"}
        Evaluation point: ``"min-delay"`` (default) the largest zero of ``H_{N+1}``,
        ``"delay-free"`` ``mu / T`` (not allowed with N = 0), or a float.  With N = 0 theta
        is always 0, the zero of ``H_1`` (delay ``mu``).

    Raises
    ------
    ValueError
        If N is not a non-negative integer, T or mu is not positive, or theta is not
        admissible.

    Examples
    --------
    >>> import orthodiff as od
    >>> d = od.Hermite(N=1, T=0.91e-3, mu=90e-3)
    >>> round((d.mu - d.delay) * 1e3, 4)  # theta T in ms: theta = 1 / sqrt(2)
    0.6435
    >>> od.Hermite(N=0, T=1e-3, mu=1e-2).delay  # N = 0: the delay is mu
    0.01
    """

    family = "hermite"
    N: int = 0
    T: float
    mu: float
    theta: float | str = "min-delay"
    theta_mode: str = field(init=False, default="", compare=False)

    def __post_init__(self):
        object.__setattr__(self, "N", _check_N(self.N))
        object.__setattr__(self, "T", check_positive("T", self.T))
        object.__setattr__(self, "mu", check_positive("mu", self.mu))
        self._setup_theta()

    @staticmethod
    def default_mu(T: float, N: int = 0, order: int = 0) -> float:
        """The centre used where none is given: ``(sqrt(2 (N + order) + 1) + 9) T``.

        The Gaussian envelope of ``g^(order)`` is negligible (below 1e-12 of its mass) beyond
        ``sqrt(2 (N + order) + 1) + 9`` scales from the centre, so the kernel at negative lags
        (the future) does not matter; the same half-width bounds the truncation grid of
        :meth:`fir_window`.

        Parameters
        ----------
        T : float
            Scale in seconds.
        N : int
            Polynomial degree.
        order : int
            Derivative order the design is for.

        Returns
        -------
        float
            The centre ``mu`` in seconds.

        Examples
        --------
        >>> import orthodiff as od
        >>> round(od.Hermite.default_mu(1e-3, N=1, order=1) * 1e3, 4)
        11.2361
        """
        T = check_positive("T", T)
        return _halfwidth(_check_N(N), check_order(order)) * T

    @classmethod
    def from_cutoff(
        cls, cutoff: float, *, N: int = 0, mu: float, theta="min-delay", ts: float | None = None
    ) -> Hermite:
        """Scale T such that ``|G(cutoff)| = -3 dB`` (section 3.1.1).

        For a fixed theta the cutoff is proportional to ``1 / T``; a delay-free design
        (``theta = mu / T`` moves with T) is solved for T with Brent's method.

        Parameters
        ----------
        cutoff : float
            Cutoff frequency in rad/s, > 0.
        N : int
            Polynomial degree.
        mu : float
            Centre of the kernel in seconds (kept as given).
        theta : float or {"min-delay", "delay-free"}
            Evaluation point, as for :class:`Hermite`.
        ts : float, optional
            Accepted (and checked to be > 0) for symmetry with the other families; T is not
            rounded.

        Returns
        -------
        Hermite

        Raises
        ------
        ValueError
            If ``cutoff`` or ``ts`` is not positive, or the parameters are not admissible.

        Examples
        --------
        >>> import orthodiff as od
        >>> round(od.Hermite.from_cutoff(2010.6, N=1, mu=90e-3).T * 1e3, 4)
        0.9102
        >>> d = od.Hermite.from_cutoff(1000.0, N=1, mu=1e-2, theta="delay-free")
        >>> round(d.cutoff, 6), d.delay
        (1000.0, 0.0)
        """
        wc = check_positive("cutoff", cutoff)
        if ts is not None:
            check_cutoff_below_nyquist(wc, check_positive("ts", ts))
        probe = cls(N=N, T=1.0, mu=mu, theta=theta)
        if probe.theta_mode != "delay-free":
            return probe.with_params(T=probe.cutoff / wc)

        # delay-free: theta = mu / T moves with T; solve cutoff(T) = wc
        from scipy import optimize

        def gap(logT):
            return math.log(probe.with_params(T=math.exp(logT)).cutoff / wc)

        lo, hi = math.log(mu) - 30, math.log(mu) + 5
        T = math.exp(optimize.brentq(gap, lo, hi, xtol=1e-14))
        return probe.with_params(T=T)

    def params(self) -> dict:
        """Constructor arguments ``N, T, mu, theta`` (theta as requested).

        >>> import orthodiff as od
        >>> od.Hermite(N=1, T=1e-3, mu=1e-2).params()
        {'N': 1, 'T': 0.001, 'mu': 0.01, 'theta': 'min-delay'}
        """
        th = self.theta if self.theta_mode == "custom" else self.theta_mode
        return dict(N=self.N, T=self.T, mu=self.mu, theta=th)

    def _norm2_log(self, m):
        m = np.asarray(m, dtype=float)
        return 0.5 * math.log(math.pi) + m * math.log(2) + special.gammaln(m + 1)

    def _poly(self, m, x):
        return special.eval_hermite(m, x)

    def _zeros(self, k):
        return np.sort(special.roots_hermite(k)[0])

    def _wd(self, u, m, l):
        # d^l/du^l [e^{-u^2} H_m(u)] = (-1)^l e^{-u^2} H_{m+l}(u)
        # far out (|u| above about 27) e^{-u^2} is 0 while H_{m+l}(u) may overflow: 0 * inf
        # would be NaN where the limit is 0
        with np.errstate(under="ignore", over="ignore", invalid="ignore"):
            gauss = np.exp(-(u**2))
            val = (-1.0) ** l * gauss * special.eval_hermite(m + l, u)
        return np.where(gauss == 0.0, 0.0, val)

    def _u_of_lag(self, t):
        return (self.mu - t) / self.T

    @property
    def _du_dt(self):
        return -1.0 / self.T

    def _delay_of_theta(self, theta):
        return self.mu - self.T * theta

    def _delay_free_theta(self):
        return self.mu / self.T

    def _pick_min_delay(self, zeros):
        return zeros[-1]

    def _check_order_rule(self, n):
        return None

    @property
    def support(self):
        """The whole line of lags ``(-inf, inf)``: the kernel is Gaussian."""
        return (-math.inf, math.inf)

    def _poly_factor(self, x):
        """sum_m H_m(theta) (i x)^m / (2^m m!) with x = w T."""
        x = np.asarray(x, dtype=float)
        acc = np.zeros(x.shape, dtype=complex)
        for m in range(self.N + 1):
            hm = self._poly(m, self.theta)
            acc = acc + hm * (0.5j * x) ** m / math.factorial(m)
        return acc

    def _frequency_response0(self, w):
        # int e^{-u^2} H_m(u) e^{i y u} du = sqrt(pi) (i y)^m e^{-y^2/4},  y = w T
        w = np.asarray(w, dtype=float)
        x = w * self.T
        with np.errstate(under="ignore"):
            return np.exp(-1j * w * self.mu) * np.exp(-(x**2) / 4) * self._poly_factor(x)

    @property
    def cutoff(self) -> float:
        """The lowest frequency (rad/s) where the amplitude ``|G|`` falls to -3 dB.

        >>> import orthodiff as od
        >>> d = od.Hermite(N=0, T=1e-3, mu=1e-2)  # |G| = exp(-(w T)^2 / 4)
        >>> round(d.cutoff, 3), round(float(d.amplitude([d.cutoff], db=True)[0]), 9)
        (1175.394, -3.0)
        """
        xmax = 8.0 * math.sqrt(self.N + 1.0) + 4.0 * abs(self.theta) + 20.0
        x = np.linspace(0.0, xmax, 4001)
        with np.errstate(under="ignore"):
            amp = np.abs(self._poly_factor(x)) * np.exp(-(x**2) / 4)
        below = np.nonzero(amp <= _MINUS_3DB)[0]
        if below.size == 0:  # pragma: no cover - the Gaussian always wins eventually
            raise ValueError("no -3 dB crossing found for this Hermite differentiator")
        k = below[0]
        from scipy import optimize

        def f(xx):
            return float(np.abs(self._poly_factor(xx)) * math.exp(-(xx**2) / 4)) - _MINUS_3DB

        xc = optimize.brentq(f, x[k - 1], x[k], xtol=1e-15)
        return xc / self.T

    @property
    def stopband_exponent(self) -> float:
        """``inf``: the Gaussian stop band decays faster than any power of w.

        >>> import orthodiff as od
        >>> od.Hermite(N=0, T=1.0, mu=10.0).stopband_exponent
        inf
        """
        return math.inf

    def asymptote_coefficient(self) -> float:
        """A Hermite design has no power-law asymptote: always a ValueError.

        >>> import orthodiff as od
        >>> od.Hermite(N=0, T=1.0, mu=10.0).asymptote_coefficient()
        Traceback (most recent call last):
        ...
        ValueError: Hermite has a Gaussian stop band, no power-law asymptote ...
        """
        raise ValueError(
            "Hermite has a Gaussian stop band, no power-law asymptote or low-pass "
            "approximation (section 3.1.1 uses the -3 dB cutoff only)"
        )

    def _moment_ratio(self, w):
        # G = e^{-i w mu} e^{-x^2/4} P(x), x = w T
        x = w * self.T
        p = np.zeros(x.shape, dtype=complex)
        dp = np.zeros(x.shape, dtype=complex)
        for m in range(self.N + 1):
            hm = float(special.eval_hermite(m, self.theta))
            p = p + hm * (0.5j * x) ** m / math.factorial(m)
            if m:
                dp = dp + hm * 0.5j * (0.5j * x) ** (m - 1) / math.factorial(m - 1)
        return self.mu + 1j * self.T * dp / p - 0.5j * x * self.T

    def _step_response(self, t):
        # (2.45) with the squared norm of H_m
        c = self._coeffs
        u0 = self.mu / self.T
        u = (self.mu - t) / self.T
        h = 0.5 * (special.erf(u0) - special.erf(u))
        # long after the kernel e^{-u^2} is 0 while H_{m-1}(u) may overflow: the term is 0
        with np.errstate(under="ignore", over="ignore", invalid="ignore"):
            eu = np.exp(-(u**2))
            for m in range(1, self.N + 1):
                far = np.where(eu == 0.0, 0.0, eu * special.eval_hermite(m - 1, u))
                h = h - c[m] * (math.exp(-(u0**2)) * special.eval_hermite(m - 1, u0) - far)
        return h

    def _primitive2(self, t):
        # G_2(t) = T int_u^u0 h(v) dv, u = (mu - t) / T, u0 = mu / T, E_k(v) = e^-v^2 H_k(v):
        #   m = 0:  (1/2) [u (erfc(u0) - erfc(u)) + (e^-u^2 - e^-u0^2) / sqrt(pi)]
        #   m >= 1: c_m [int_u^u0 E_{m-1} - E_{m-1}(u0) (u0 - u)], with
        #           int_u^u0 E_0 = sqrt(pi)/2 (erfc(u) - erfc(u0)),
        #           int_u^u0 E_k = E_{k-1}(u) - E_{k-1}(u0) for k >= 1.
        c = self._coeffs
        u0 = self.mu / self.T
        u = (self.mu - t) / self.T
        rp = 1.0 / math.sqrt(math.pi)
        # long after the kernel e^{-u^2} is 0 while u^2 or H_{m-2}(u) may overflow: the
        # e^{-u^2} H_{m-2}(u) term is 0 there
        with np.errstate(under="ignore", over="ignore", invalid="ignore"):
            eu, eu0 = np.exp(-(u**2)), math.exp(-(u0**2))
            ec, ec0 = special.erfc(u), float(special.erfc(u0))
            g2 = 0.5 * (u * (ec0 - ec) + (eu - eu0) * rp)
            for m in range(1, self.N + 1):
                if m == 1:
                    integral = 0.5 * math.sqrt(math.pi) * (ec - ec0)
                else:
                    far = np.where(eu == 0.0, 0.0, eu * special.eval_hermite(m - 2, u))
                    integral = far - eu0 * float(special.eval_hermite(m - 2, u0))
                end = eu0 * float(special.eval_hermite(m - 1, u0))
                g2 = g2 + c[m] * (integral - end * (u0 - u))
        return self.T * g2

    def _fir_window(self, ts, order, tol):
        def window(d):
            halfwidth = _halfwidth(d.N, order) * d.T
            grid = np.linspace(d.mu - halfwidth, d.mu + halfwidth, 8001)
            return truncation_lags(d, order, grid, tol)

        start, end = window(self)
        # a start below 0 by rounding only (a realised design fed back) is a start at 0
        if start < -max(1e-6 * ts, 1e-12 * self.mu):
            raise ValueError(
                f"mu={self.mu!r} is too small: with tol={tol!r} the kernel starts at lag "
                f"{start!r} < 0 (it would need future samples); choose mu >= "
                f"{self.mu - start!r}"
            )
        realised = self.with_params(mu=self.mu - start)
        if self.theta_mode == "delay-free":
            # theta = mu / T follows the shifted centre, which reshapes the kernel: iterate
            # until the truncated window starts at lag 0 (a few steps; the Gaussian envelope
            # that decides the tails hardly moves)
            for _ in range(50):
                start, end = window(realised)
                # (the shift converges to rounding, ~1e-16 mu: a ts below ~1e-10 mu
                # would otherwise never settle)
                if abs(start) <= max(1e-6 * ts, 1e-12 * realised.mu):
                    break
                realised = realised.with_params(mu=realised.mu - start)
            else:  # pragma: no cover - not seen; keep the prediction explicit
                warn(
                    "the delay-free Hermite window did not settle; the filter keeps "
                    f"mu={realised.mu!r} (see FIRFilter.delay)",
                    TruncationWarning,
                )
            check_window_cells((end - start) / ts, design=realised, T=self.T, ts=ts,
                               span=end - start, limit=None)
            return realised, max(1, math.ceil((end - start) / ts - 1e-9))
        check_window_cells((end - start) / ts, design=realised, T=self.T, ts=ts,
                           span=end - start, limit=None)
        L = max(1, math.ceil((end - start) / ts - 1e-9))
        return realised, L


def _halfwidth(N: int, order: int) -> float:
    """Half-width, in scales T, beyond which the Gaussian envelope of g^(order) is negligible."""
    return math.sqrt(2.0 * (N + order) + 1.0) + 9.0
