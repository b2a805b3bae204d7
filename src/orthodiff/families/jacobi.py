"""Jacobi (algebraic) differentiators, thesis section 2.4.3 and 3.1.3."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from scipy import special

from .._format import register
from .._validation import check_positive, check_real
from .base import Differentiator, _check_N


@lru_cache(maxsize=64)
def _gauss_jacobi(M: int, alpha: float, beta: float) -> tuple[np.ndarray, np.ndarray]:
    x, wts = special.roots_jacobi(M, alpha, beta)
    x.setflags(write=False)
    wts.setflags(write=False)
    return x, wts


@register("jacobi")
@dataclass(frozen=True, kw_only=True, repr=False)
class Jacobi(Differentiator):
    """Jacobi differentiator on the finite window ``[0, T]`` of lags.

    The weight is ``(1-u)^alpha (1+u)^beta`` with ``u = 1 - 2 t / T``: ``alpha`` shapes the
    kernel at the newest samples (lag 0), ``beta`` at the oldest (lag T).

    Parameters
    ----------
    alpha, beta : float
        Real, > -1; for a derivative of order n both must exceed n - 1.
    N : int
        Polynomial degree of the projection (N = 0: minimal differentiator).
    T : float
        Window length in seconds.
    theta : float or {"min-delay", "delay-free"}
        Evaluation point in (-1, 1] (1 is delay-free).

    Examples
    --------
    >>> import orthodiff as od
    >>> d = od.Jacobi(alpha=3, beta=3, N=1, T=3.6e-3)
    >>> round(d.delay / 2e-4, 3)
    6.0
    """

    family = "jacobi"
    alpha: float
    beta: float
    N: int = 0
    T: float
    theta: float | str = "min-delay"
    theta_mode: str = field(init=False, default="", compare=False)

    def __post_init__(self):
        a = check_real("alpha", self.alpha)
        b = check_real("beta", self.beta)
        if a <= -1:
            raise ValueError(f"alpha={self.alpha!r} must be > -1")
        if b <= -1:
            raise ValueError(f"beta={self.beta!r} must be > -1")
        object.__setattr__(self, "alpha", a)
        object.__setattr__(self, "beta", b)
        object.__setattr__(self, "N", _check_N(self.N))
        object.__setattr__(self, "T", check_positive("T", self.T))
        self._setup_theta()

    # ---------------------------------------------------------------- named special cases
    @classmethod
    def legendre(cls, *, N: int = 0, T: float, theta="min-delay") -> Jacobi:
        """Legendre differentiator: alpha = beta = 0 (Table 2.1)."""
        return cls(alpha=0.0, beta=0.0, N=N, T=T, theta=theta)

    @classmethod
    def gegenbauer(cls, lam: float, *, N: int = 0, T: float, theta="min-delay") -> Jacobi:
        """Gegenbauer differentiator C^(lam): alpha = beta = lam - 1/2 (lam > -1/2, lam != 0)."""
        lam = check_real("lam", lam)
        if lam <= -0.5 or lam == 0:
            raise ValueError(f"lam={lam!r} must be > -1/2 and != 0 (Table 2.1)")
        return cls(alpha=lam - 0.5, beta=lam - 0.5, N=N, T=T, theta=theta)

    @classmethod
    def chebyshev(cls, kind: int, *, N: int = 0, T: float, theta="min-delay") -> Jacobi:
        """Chebyshev differentiator of the first to fourth kind (T, U, V, W of Table 2.1)."""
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
        """Window T from a cutoff frequency (rad/s) by (3.6): where the asymptote meets 0 dB.

        With ``ts`` the window is rounded to the nearest whole number of samples and the
        realised ``T`` and ``cutoff`` are those of the returned object.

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
            L = max(1, round(T / ts))
            T = L * ts
        return probe.with_params(T=T)

    @classmethod
    def with_spectral_zero(cls, w_zero: float, k: int = 2, alpha: float = 5.0) -> Jacobi:
        """alpha = beta, N = 0 design whose k-th spectral zero lies at ``w_zero`` (rad/s).

        ``|G|`` vanishes at the zeros of ``J_{alpha+1/2}(w T / 2)`` (section 3.1.3), so
        ``T = 2 j_{alpha+1/2, k} / w_zero``.

        >>> import orthodiff as od
        >>> round(od.Jacobi.with_spectral_zero(946.1, k=2, alpha=5).T * 1e3, 2)  # 4.1.2
        27.41
        """
        from ..spectra import window_for_spectral_zero

        T = window_for_spectral_zero(w_zero, k, alpha)
        return cls(alpha=alpha, beta=alpha, N=0, T=T)

    def spectral_zeros(self, k: int = 3):
        """First k zeros (rad/s) of the amplitude spectrum (alpha = beta, N = 0 only)."""
        from ..spectra import spectral_zeros

        return spectral_zeros(self, k)

    def envelopes(self, w, n: int = 0):
        """Lower and upper envelopes (3.4) of the amplitude spectrum; see
        :func:`orthodiff.spectra.envelopes`."""
        from ..spectra import envelopes

        return envelopes(self, w, n)

    # ---------------------------------------------------------------- family hooks
    def params(self) -> dict:
        th = self.theta if self.theta_mode == "custom" else self.theta_mode
        return dict(alpha=self.alpha, beta=self.beta, N=self.N, T=self.T, theta=th)

    def _norm2_log(self, m):
        a, b = self.alpha, self.beta
        m = np.asarray(m, dtype=float)
        lg = special.gammaln
        base = (a + b + 1) * math.log(2)
        # m = 0 in the beta-function form, which also covers a + b + 1 = 0 (Chebyshev T)
        h0 = base + lg(a + 1) + lg(b + 1) - lg(a + b + 2)
        mm = np.maximum(m, 1.0)
        hm = (
            base + lg(mm + a + 1) + lg(mm + b + 1)
            - lg(mm + 1) - np.log(2 * mm + a + b + 1) - lg(mm + a + b + 1)
        )
        return np.where(m == 0, h0, hm)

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
                other = 2.0 ** (b if edge == 1.0 else a)
                lim = (-2.0) ** l * special.poch(m + 1, l) * other * special.eval_jacobi(
                    m + l, a, b, edge
                )
                v = 0.0 if expo > 0 else (lim if expo == 0 else math.copysign(math.inf, lim))
                val = np.where(at, v, val)
        return val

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
        return (0.0, self.T)

    # ---------------------------------------------------------------- spectra and tuning
    def _endpoint_coefficients(self) -> tuple[float, float]:
        """Amplitudes a0, aT of the high-frequency terms a0/(wT)^(alpha+1), aT/(wT)^(beta+1).

        Near lag 0 the kernel behaves like A t^alpha, near lag T like B (T-t)^beta; a
        Fourier integral of such an end point decays like Gamma(p+1) / |w|^(p+1).  This is
        the asymptote (3.3) of the thesis, derived independently.
        """
        a, b = self.alpha, self.beta
        m = np.arange(self.N + 1)
        lg = special.gammaln
        p1 = np.exp(lg(m + a + 1) - lg(m + 1) - lg(a + 1))  # P_m(1)
        pm1 = (-1.0) ** m * np.exp(lg(m + b + 1) - lg(m + 1) - lg(b + 1))  # P_m(-1)
        s1 = float(np.dot(self._coeffs, p1))
        sm1 = float(np.dot(self._coeffs, pm1))
        base = (a + b + 1) * math.log(2)
        a0 = math.exp(base + lg(a + 1)) * abs(s1)
        aT = math.exp(base + lg(b + 1)) * abs(sm1)
        return a0, aT

    @property
    def stopband_slope(self) -> float:
        """Asymptotic slope of the amplitude spectrum in dB/decade: -20 (1 + min(alpha, beta))."""
        return -20.0 * (1.0 + min(self.alpha, self.beta))

    def asymptote_coefficient(self) -> float:
        """q with |G(w)| ~ q / (w T)^mu for large w, mu = 1 + min(alpha, beta) (3.3)."""
        a0, aT = self._endpoint_coefficients()
        if self.alpha < self.beta:
            return a0
        if self.alpha > self.beta:
            return aT
        return max(a0, aT)

    @property
    def cutoff(self) -> float:
        """(3.6): the frequency where the asymptote q / (w T)^mu equals one, in rad/s."""
        mu = 1.0 + min(self.alpha, self.beta)
        q = self.asymptote_coefficient()
        if q == 0:
            raise ValueError("the asymptote vanishes for these parameters; no cutoff (3.6)")
        return q ** (1.0 / mu) / self.T

    def _frequency_response0(self, w):
        # Relative accuracy also in the stop band: window-end (steepest-descent) integrals,
        # saddle-point polygons and Gauss-Jacobi quadrature, see orthodiff.spectra.
        from ..spectra import jacobi_frequency_response

        return jacobi_frequency_response(self, w)

    def _fir_window(self, ts, order, tol):
        L = round(self.T / ts)
        if L < 1:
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
        order: int = 0,
        bits: int | None = None,
        *,
        input_bits: int = 16,
        lsb: float | None = None,
        state_bits: int | None = 64,
        method: str = "midpoint",
        normalize: str | None = "poly",
    ):
        """Recursive exact-integer realisation (section 3.2.3) for integer alpha and beta.

        Per-sample cost independent of the window; see
        :func:`orthodiff.discrete.recursive.design_recursive` for the parameters.

        >>> import orthodiff as od
        >>> f = od.Jacobi(alpha=3, beta=3, N=1, T=3.4e-3).to_recursive(2e-4, order=1)
        >>> f.window, f.degree, f.cost().past_outputs
        (17, 6, 7)
        """
        from ..discrete.recursive import design_recursive

        return design_recursive(
            self, ts, order, bits, input_bits=input_bits, lsb=lsb, state_bits=state_bits,
            method=method, normalize=normalize,
        )
