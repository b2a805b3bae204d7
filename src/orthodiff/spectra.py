"""Spectra of the continuous differentiators: frequency responses, group delay, step responses,
low-pass approximations (thesis 3.1), spectral zeros (3.1.3).

The Jacobi Fourier transform is evaluated by two quadratures that are each accurate in
*relative* terms where they are used:

* ``w T <= z_split``: Gauss-Jacobi quadrature of the polynomial part against the exponential
  (the response is not small there, so absolute accuracy is relative accuracy);
* ``w T > z_split``: the integral over the window ``x = t / T in [0, 1]`` is deformed into the
  lower half plane, ``int_0^1 = int_0^{-i inf} - int_1^{1 - i inf}``.  Each end-point
  contribution is a Laplace integral ``int_0^inf y^p h(y) e^{-z y} dy`` with ``h`` smooth,
  evaluated by generalised Gauss-Laguerre quadrature.  Nothing cancels inside either
  integral, so the tiny stop-band values (``|G| ~ (w T)^{-1-min(alpha, beta)}``) come out with
  full relative accuracy; only the sum of the two contributions can cancel, which happens only
  near the true zeros of ``|G|`` (``alpha`` close to ``beta``).

This replaces the closed form with confluent hypergeometric functions ``1F1(a; b; -i w T)``,
which ``scipy.special.hyp1f1`` evaluates wrongly for large arguments.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np
from scipy import special

from ._validation import as_float_array, check_int, check_order, check_positive, check_real

if TYPE_CHECKING:  # pragma: no cover
    from .families.base import Differentiator
    from .families.jacobi import Jacobi

__all__ = [
    "frequency_response",
    "amplitude",
    "phase",
    "group_delay",
    "step_response",
    "lowpass_approximation",
    "asymptote",
    "envelopes",
    "stopband_slope",
    "local_slope",
    "attenuation",
    "spectral_zeros",
    "bessel_zeros",
    "window_for_spectral_zero",
]

# ---------------------------------------------------------------------------- quadrature rules


@lru_cache(maxsize=128)
def _gauss_jacobi_x(M: int, a: float, b: float) -> tuple[np.ndarray, np.ndarray]:
    """Nodes x in (0, 1) and weights (summing to one) for the weight x^a (1-x)^b."""
    u, wts = special.roots_jacobi(M, a, b)
    x = 0.5 * (1.0 - u)
    wts = wts / wts.sum()
    x.setflags(write=False)
    wts.setflags(write=False)
    return x, wts


@lru_cache(maxsize=128)
def _gauss_laguerre(M: int, a: float) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights (summing to one) for the weight s^a e^{-s} on (0, inf)."""
    with np.errstate(over="ignore", invalid="ignore"):
        s, wts = special.roots_genlaguerre(M, a)
    if not (np.all(np.isfinite(wts)) and np.all(np.isfinite(s)) and wts.sum() > 0):
        # Golub-Welsch with normalised weights (large a overflows Gamma(a+1) in scipy's weights)
        from scipy.linalg import eigh_tridiagonal

        k = np.arange(M, dtype=float)
        diag = 2 * k + a + 1
        off = np.sqrt(k[1:] * (k[1:] + a))
        s, vec = eigh_tridiagonal(diag, off)
        wts = vec[0] ** 2
    wts = wts / wts.sum()
    s.setflags(write=False)
    wts.setflags(write=False)
    return s, wts


# ---------------------------------------------------------------------------- Jacobi transform


def _jacobi_kernel_coefficients(alpha: float, beta: float, pvals: np.ndarray):
    """Monomial coefficients of the kernel polynomial about both window ends.

    The lag kernel is ``g(t) = x^a (1-x)^b Q(x) / (T B(a+1, b+1))`` with ``x = t / T``; returns
    the coefficients of ``Q`` in powers of ``x`` (about lag 0) and of ``x' = 1 - x`` (about lag
    T).  ``pvals[m] = P_m^(a,b)(theta)``.  ``Q(x) = B 2^(a+b+1) sum_m c_m P_m(1 - 2x)``, and
    ``P_m(1-2x) = (a+1)_m/m! sum_k (-m)_k (m+a+b+1)_k / ((a+1)_k k!) x^k`` (DLMF 18.5.7).
    """
    N = len(pvals) - 1
    lg = special.gammaln

    def expand(a, b, sign):
        out = np.zeros(N + 1)
        lb = lg(a + b + 2) - lg(a + 1) - lg(b + 1)  # -log B(a+1, b+1)
        for m in range(N + 1):
            if m == 0:
                lc = 0.0
            else:
                # B 2^(a+b+1) / h_m
                lc = (
                    math.log(2 * m + a + b + 1)
                    + lg(m + 1)
                    + lg(m + a + b + 1)
                    - lg(m + a + 1)
                    - lg(m + b + 1)
                    - lb
                )
            lc += lg(m + a + 1) - lg(a + 1) - lg(m + 1)
            cm = pvals[m] * sign**m * math.exp(lc)
            term = 1.0
            for k in range(m + 1):
                out[k] += cm * term
                term *= (k - m) * (m + a + b + 1 + k) / ((a + 1 + k) * (k + 1))
        return out

    return expand(alpha, beta, 1.0), expand(beta, alpha, -1.0)


def _shift_coefficients(c: np.ndarray) -> np.ndarray:
    """Coefficients of p(1 - x') in powers of x' for p(x) = sum c_k x^k."""
    n = c.size
    out = np.zeros(n)
    for k in range(n):
        # x^k = (1 - x')^k = sum_j binom(k, j) (-x')^j
        for j in range(k + 1):
            out[j] += c[k] * math.comb(k, j) * (-1.0) ** j
    return out


def _polyval(c: np.ndarray, x):
    """sum_k c[k] x^k by Horner (complex x allowed)."""
    acc = np.zeros(np.shape(x), dtype=np.result_type(x, float)) + c[-1]
    for ck in c[-2::-1]:
        acc = acc * x + ck
    return acc


_SD_MIN = 8.0  # below this w T the end-point expansion is never used
# largest rounding condition sum|terms| / |sum| accepted without looking for a better path
_SD_COND = 1e4
_POLY_NODES = 40  # Gauss nodes per segment of the saddle-point polygon


def _far_point(alpha: float, beta: float, degree: int) -> float:
    """w T above which the end-point (steepest-descent) evaluation is always used."""
    return _SD_MIN + 3.0 * (max(alpha, beta) + degree)


def _cexp_i(phase: np.ndarray) -> np.ndarray:
    """exp(i phase) for real phase via cos/sin (numpy's complex exp is ~10x slower)."""
    out = np.empty(phase.shape, dtype=complex)
    out.real = np.cos(phase)
    out.imag = np.sin(phase)
    return out


def _cpow1p(p: float, y: np.ndarray) -> np.ndarray:
    """(1 + i y)^p for real y (principal branch) with real arithmetic."""
    mag = np.exp(0.5 * p * np.log1p(y * y))
    out = _cexp_i(p * np.arctan(y))
    out *= mag
    return out


def _endpoint_terms(a: float, b: float, c0, c1, zf: np.ndarray):
    """The two end-point contributions I0 (lag 0) and I1 (lag T) for z > 0."""
    m = max(a, b) + c0.size
    r = (zf - _SD_MIN) / m
    i0 = np.empty(zf.shape, dtype=complex)
    i1 = np.empty(zf.shape, dtype=complex)
    bands = [r < 4, (r >= 4) & (r < 8), r >= 8]
    extra = int(0.25 * max(a, b))  # the end-point saddles sharpen with alpha, beta
    for sel, M in zip(bands, (24 + extra, 16 + extra // 2, 12)):
        if np.any(sel):
            i0[sel], i1[sel] = _endpoint_terms_m(a, b, c0, c1, zf[sel], M)
    return i0, i1


def _endpoint_terms_m(a: float, b: float, c0, c1, zf: np.ndarray, M: int):
    lg = special.gammaln
    inv = 1.0 / zf
    logz = np.log(zf)
    # end point x = 0 on the path x = -i y
    s, wts = _gauss_laguerre(M, a)
    y = np.multiply.outer(inv, s)
    h0 = _cpow1p(b, y) * _polyval(c0, -1j * y)
    i0 = (h0 @ wts) * np.exp(lg(a + b + 2) - lg(b + 1) - (a + 1) * logz - 0.5j * math.pi * (a + 1))
    # end point x = 1 on the path x = 1 - i y
    s, wts = _gauss_laguerre(M, b)
    y = np.multiply.outer(inv, s)
    h1 = np.conj(_cpow1p(a, y)) * _polyval(c1, 1j * y)
    i1 = (h1 @ wts) * np.exp(
        lg(a + b + 2) - lg(a + 1) - (b + 1) * logz + 0.5j * math.pi * (b - 1) - 1j * zf
    )
    return i0, i1


def _saddles(a: float, b: float, zf: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The two roots of ``d/dx [a log x + b log(1-x) - i z x] = 0``: i z x^2 - (a+b+iz) x + a."""
    A = 1j * zf
    B = -(a + b + 1j * zf)
    disc = np.sqrt(B * B - 4 * A * a)
    r1 = (-B + disc) / (2 * A)
    r2 = (-B - disc) / (2 * A)
    return r1, r2


def _polygon_terms(a: float, b: float, c0, zf: np.ndarray, verts: np.ndarray, M: int = 0):
    """``int x^a (1-x)^b Q(x) e^{-izx} dx / B`` along the polygon 0 -> verts[:, 0] -> ... -> 1
    (all vertices in the open lower half of the strip 0 < Re x < 1).

    Gauss-Jacobi with the end-point singularity as weight on the first and last segments,
    Gauss-Legendre in between.  Returns the value and ``sum |terms|``.
    """
    M = M or _POLY_NODES
    lg = special.gammaln
    lnorm = lg(a + b + 2) - lg(a + 1) - lg(b + 1)
    c0 = np.asarray(c0, dtype=float)
    z_ = zf[:, None]
    K = verts.shape[1]
    total = np.zeros(zf.shape, dtype=complex)
    mag = np.zeros(zf.shape)

    def add(logfac, x, w):
        nonlocal total, mag
        L = logfac - 1j * z_ * x + lnorm
        t = w[None, :] * np.exp(L) * _polyval(c0, x)
        total = total + t.sum(axis=1)
        mag = mag + np.abs(t).sum(axis=1)

    # first segment 0 -> p: x = p v, x^a = p^a v^a (weight), dx = p dv
    p = verts[:, :1]
    v, w = _gauss_jacobi_x(M, a, 0.0)
    x = p * v[None, :]
    add((a + 1) * np.log(p) + b * np.log1p(-x) - math.log(a + 1), x, w)
    # middle segments
    if K > 1:
        v, w = _gauss_jacobi_x(M, 0.0, 0.0)
        for k in range(K - 1):
            p, q = verts[:, k : k + 1], verts[:, k + 1 : k + 2]
            x = p + (q - p) * v[None, :]
            add(np.log(q - p) + a * np.log(x) + b * np.log1p(-x), x, w)
    # last segment p -> 1: x = p + (1 - p) v, 1 - x = (1 - p)(1 - v) (weight)
    p = verts[:, -1:]
    v, w = _gauss_jacobi_x(M, 0.0, b)
    x = p + (1 - p) * v[None, :]
    add((b + 1) * np.log(1 - p) + a * np.log(x) - math.log(b + 1), x, w)
    return total, mag


def _saddle_path(a: float, b: float, c0, zf: np.ndarray):
    """Best conditioned of the polygons through one or both saddle points.

    Used in the transition region of large ``alpha, beta`` where the kernel is nearly
    Gaussian: neither the window-end expansion nor real-axis quadrature is accurate in
    relative terms there.  Returns (value, condition).
    """
    r1, r2 = _saddles(a, b, zf)

    def valid(r):
        return (r.imag < 0) & (r.real > 0) & (r.real < 1)

    fallback = 0.5 - 0.5j
    r1 = np.where(valid(r1), r1, fallback)
    r2 = np.where(valid(r2), r2, fallback)
    lo = np.where(r1.real <= r2.real, r1, r2)
    hi = np.where(r1.real <= r2.real, r2, r1)
    best = None
    with np.errstate(all="ignore"):
        for verts in (r1[:, None], r2[:, None], np.stack([lo, hi], axis=1)):
            g, m = _polygon_terms(a, b, c0, zf, verts)
            cond = m / np.abs(g)
            cond = np.where(np.isfinite(cond), cond, np.inf)
            if best is None:
                best = (g, cond)
            else:
                take = cond < best[1]
                best = (np.where(take, g, best[0]), np.where(take, cond, best[1]))
    return best


def jacobi_fourier(alpha: float, beta: float, c0, c1, z, qfun=None) -> np.ndarray:
    """``int_0^1 x^a (1-x)^b Q(x) e^{-i z x} dx / B(a+1, b+1)`` for real z (any sign).

    ``c0`` and ``c1`` are the monomial coefficients of ``Q`` in ``x`` and in ``1 - x``;
    ``qfun(x)`` (optional) evaluates ``Q`` at real nodes more accurately than the monomials.

    Three evaluations, each exact in exact arithmetic, differ in their rounding condition
    ``sum |terms| / |sum|``: the window-end (steepest-descent) form, a polygon through the
    saddle point, and Gauss-Jacobi quadrature on the real window.  For every frequency the
    best conditioned one that is also converged is used, so the result is accurate in
    relative terms for ``|z|`` up to many thousands (see the module docstring).
    """
    z = np.asarray(z, dtype=float)
    c0 = np.asarray(c0, dtype=float)
    c1 = np.asarray(c1, dtype=float)
    a, b = float(alpha), float(beta)
    deg = c0.size - 1
    zabs = np.abs(z).ravel()
    out = np.empty(zabs.shape, dtype=complex)
    done = np.zeros(zabs.shape, dtype=bool)
    cand = zabs > _SD_MIN + 2.0 * (max(a, b) + deg)
    if np.any(cand):
        zf = zabs[cand]
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            i0, i1 = _endpoint_terms(a, b, c0, c1, zf)
            g = i0 - i1
            ok = ((np.abs(i0) + np.abs(i1)) <= _SD_COND * np.abs(g)) | (zf > _far_point(a, b, deg))
        idx = np.flatnonzero(cand)[ok]
        out[idx] = g[ok]
        done[idx] = True
    near = ~done
    if np.any(near):
        zn = zabs[near]
        kappa = float(zn.max()) / 2.0
        M = int(deg / 2 + 0.6 * kappa + 8.0 * kappa ** (1 / 3) + 24)
        x, wts = _gauss_jacobi_x(M, a, b)
        q = qfun(x) if qfun is not None else _polyval(c0, x)
        terms = _cexp_i(-np.multiply.outer(zn, x)) * (wts * q)
        gj = terms.sum(axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            cond_gj = np.abs(terms).sum(axis=1) / np.abs(gj)
        res = gj
        poor = (cond_gj > _SD_COND) & (zn > _SD_MIN)
        if np.any(poor):
            gp, cond_p = _saddle_path(a, b, c0, zn[poor])
            better = cond_p < cond_gj[poor]
            sub = res[poor]
            sub[better] = gp[better]
            res[poor] = sub
        out[near] = res
    out = np.where(z.ravel() < 0, np.conj(out), out)
    return out.reshape(z.shape)


def _jacobi_parts(d: Jacobi):
    """(c0, c1, qfun) of the kernel polynomial Q of a Jacobi design (see jacobi_fourier)."""
    a, b = d.alpha, d.beta
    m = np.arange(d.N + 1)
    pvals = np.array([special.eval_jacobi(int(k), a, b, d.theta) for k in m], dtype=float)
    c0, c1 = _jacobi_kernel_coefficients(a, b, pvals)
    lg = special.gammaln
    # B(a+1, b+1) 2^(a+b+1) / h_m, exactly 1 for m = 0
    mm = np.maximum(m, 1)
    lw = (
        np.log(2 * mm + a + b + 1)
        + lg(mm + 1)
        + lg(mm + a + b + 1)
        - lg(mm + a + 1)
        - lg(mm + b + 1)
        - (lg(a + b + 2) - lg(a + 1) - lg(b + 1))
    )
    lw[0] = 0.0
    e = pvals * np.exp(lw)

    def qfun(x):
        u = 1.0 - 2.0 * np.asarray(x)
        acc = np.zeros(np.shape(u))
        for k, ek in enumerate(e):
            acc = acc + ek * special.eval_jacobi(k, a, b, u)
        return acc

    return c0, c1, qfun


def jacobi_frequency_response(d: Jacobi, w) -> np.ndarray:
    """G(w) of a Jacobi differentiator (n = 0), accurate in relative terms."""
    w = np.asarray(w, dtype=float)
    c0, c1, qfun = _jacobi_parts(d)
    return jacobi_fourier(d.alpha, d.beta, c0, c1, w * d.T, qfun)


def _jacobi_first_moment_transform(d: Jacobi, w) -> np.ndarray:
    """Fourier transform of t g(t) (seconds)."""
    w = np.asarray(w, dtype=float)
    c0, c1, qfun = _jacobi_parts(d)
    c0x = np.concatenate([[0.0], c0])  # x Q(x)
    c1x = np.concatenate([c1, [0.0]]) - np.concatenate([[0.0], c1])  # (1 - x') Q1(x')
    return d.T * jacobi_fourier(
        d.alpha, d.beta, c0x, c1x, w * d.T, lambda x: np.asarray(x) * qfun(x)
    )


# ---------------------------------------------------------------------------- public functions


def _family(d) -> str:
    fam = getattr(d, "family", None)
    if fam not in ("jacobi", "laguerre", "hermite"):
        raise ValueError(f"d={d!r} must be a Jacobi, Laguerre or Hermite differentiator")
    return fam


def _freqs(w) -> np.ndarray:
    w = as_float_array("w", w)
    if not np.all(np.isfinite(w)):
        raise ValueError("w must contain finite frequencies only (rad/s)")
    return w


def _moment_ratio(d: Differentiator, w: np.ndarray) -> np.ndarray:
    """``F{t g}(w) / G(w)`` in seconds; its real part is the group delay and
    ``w Im(...)`` the logarithmic slope ``d ln|G| / d ln w``."""
    fam = _family(d)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore", under="ignore"):
        if fam == "jacobi":
            return _jacobi_first_moment_transform(d, w) / jacobi_frequency_response(d, w)
        if fam == "laguerre":
            s = 1j * w * d.T
            g = np.zeros(s.shape, dtype=complex)
            gs = np.zeros(s.shape, dtype=complex)
            a = d.alpha
            for m in range(d.N + 1):
                lm = float(special.eval_genlaguerre(m, a, d.theta))
                base = np.exp(-(m + a + 1) * np.log1p(s))  # (1+s)^-(m+a+1)
                term = lm * s**m * base
                g = g + term
                # d/ds [s^m (1+s)^-(m+a+1)] = m s^(m-1) (1+s)^-(m+a+1) - (m+a+1) s^m (1+s)^-(m+a+2)
                if m:
                    gs = gs + lm * m * s ** (m - 1) * base
                gs = gs - (m + a + 1) * term / (1 + s)
            return -d.T * gs / g
        # hermite: G = e^{-i w mu} e^{-x^2/4} P(x), x = w T
        x = w * d.T
        p = np.zeros(x.shape, dtype=complex)
        dp = np.zeros(x.shape, dtype=complex)
        for m in range(d.N + 1):
            hm = float(special.eval_hermite(m, d.theta))
            p = p + hm * (0.5j * x) ** m / math.factorial(m)
            if m:
                dp = dp + hm * 0.5j * (0.5j * x) ** (m - 1) / math.factorial(m - 1)
        return d.mu + 1j * d.T * dp / p - 0.5j * x * d.T


def frequency_response(d: Differentiator, w, n: int = 0) -> np.ndarray:
    """``(i w)^n G(w)`` of a continuous differentiator (same as ``d.frequency_response``).

    >>> import orthodiff as od
    >>> d = od.Jacobi(alpha=3, beta=3, N=1, T=0.01)
    >>> float(abs(frequency_response(d, [0.0])[0]))
    1.0
    """
    _family(d)
    return d.frequency_response(w, n)


def amplitude(d: Differentiator, w, n: int = 0, db: bool = False) -> np.ndarray:
    """``|(i w)^n G(w)|``, optionally in dB (``20 log10``).

    >>> import orthodiff as od
    >>> d = od.Laguerre(alpha=3, N=0, T=1e-3)
    >>> float(amplitude(d, [1e3], db=True)[0]) < 0
    True
    """
    a = np.abs(frequency_response(d, w, n))
    if db:
        with np.errstate(divide="ignore"):
            return 20.0 * np.log10(a)
    return a


def phase(d: Differentiator, w, n: int = 0, unwrap: bool = True) -> np.ndarray:
    """Phase of ``(i w)^n G(w)`` in radians, unwrapped along the last axis by default
    (sample ``w`` densely enough for the unwrapping: steps well below ``pi / group delay``).

    >>> import numpy as np, orthodiff as od
    >>> d = od.Jacobi(alpha=2, beta=2, N=0, T=1.0)
    >>> float(np.round(phase(d, [0.0, 0.1])[1], 6))  # -w T / 2 for a symmetric kernel
    -0.05
    """
    ph = np.angle(frequency_response(d, w, n))
    return np.unwrap(ph) if unwrap and ph.ndim else ph


def group_delay(d: Differentiator, w) -> np.ndarray:
    """Group delay ``-d arg G / d w`` in seconds (the factor ``(i w)^n`` adds none).

    Computed in closed form as ``Re(F{t g}(w) / G(w))``, so ``group_delay(d, 0)`` is the
    first moment of the kernel, equal to ``d.delay`` whenever the degree of exactness is at
    least one.

    >>> import orthodiff as od
    >>> d = od.Laguerre(alpha=3, N=1, T=1e-3)
    >>> bool(abs(group_delay(d, [0.0])[0] - d.delay) < 1e-15)
    True
    """
    w = _freqs(w)
    return np.real(_moment_ratio(d, w))


def local_slope(d: Differentiator, w, n: int = 0) -> np.ndarray:
    """Slope of the amplitude spectrum of ``(i w)^n G`` in dB per decade at ``w``:
    ``20 (n + d ln|G| / d ln w)`` (closed form, no finite differences).

    >>> import orthodiff as od
    >>> d = od.Laguerre(alpha=3, N=0, T=1.0)
    >>> round(float(local_slope(d, [1e6])[0]), 3)
    -80.0
    """
    n = check_order(n)
    w = _freqs(w)
    return 20.0 * (n + w * np.imag(_moment_ratio(d, w)))


def stopband_slope(d: Differentiator, n: int = 0) -> float:
    """Asymptotic stop-band slope of ``|(i w)^n G|`` in dB per decade.

    ``-20 (1 + min(alpha, beta) - n)`` for Jacobi (3.3), ``-20 (1 + alpha - n)`` for
    Laguerre (3.2); ``-inf`` for Hermite (Gaussian decay).

    >>> import orthodiff as od
    >>> stopband_slope(od.Jacobi(alpha=3, beta=5, N=1, T=1.0), n=1)
    -60.0
    """
    n = check_order(n)
    fam = _family(d)
    if fam == "hermite":
        return -math.inf
    mu = 1.0 + (min(d.alpha, d.beta) if fam == "jacobi" else d.alpha)
    return -20.0 * (mu - n)


def _asymptote_parts(d: Differentiator) -> tuple[float, float]:
    """(q, mu) with |G| ~ q / (w T)^mu for large w."""
    fam = _family(d)
    if fam == "jacobi":
        return d.asymptote_coefficient(), 1.0 + min(d.alpha, d.beta)
    if fam == "laguerre":
        s = float(sum(special.eval_genlaguerre(m, d.alpha, d.theta) for m in range(d.N + 1)))
        return abs(s), 1.0 + d.alpha
    raise ValueError(
        f"{type(d).__name__} has a Gaussian stop band, no power-law asymptote or low-pass "
        "approximation (section 3.1.1 uses the -3 dB cutoff only)"
    )


def asymptote(d: Differentiator, w, n: int = 0) -> np.ndarray:
    """High-frequency asymptote of ``|(i w)^n G(w)|``: ``w^n (w_c / w)^mu``.

    Jacobi (3.3) with ``mu = 1 + min(alpha, beta)`` (the amplitude ``q / (w T)^mu`` of the
    dominant window end, derived from the end-point behaviour of the kernel); Laguerre (3.1a)
    with ``mu = alpha + 1``.  For ``alpha = beta`` the larger of the two end-point amplitudes is
    used (the spectrum oscillates between the envelopes of :func:`envelopes`).

    >>> import orthodiff as od
    >>> d = od.Laguerre(alpha=2, N=0, T=1.0)
    >>> float(asymptote(d, [d.cutoff])[0])
    1.0
    """
    n = check_order(n)
    w = np.abs(_freqs(w))
    q, mu = _asymptote_parts(d)
    with np.errstate(divide="ignore"):
        return w**n * q / (w * d.T) ** mu


def lowpass_approximation(d: Differentiator, w, n: int = 0) -> np.ndarray:
    """Piecewise low-pass approximation of ``|(i w)^n G(w)|``: ``w^n`` times 1 in the pass
    band ``|w| <= w_c`` and ``(w_c / |w|)^mu`` above; (3.2) for Laguerre, (3.7) for Jacobi.

    >>> import orthodiff as od
    >>> d = od.Jacobi(alpha=2, beta=3, N=0, T=1.0)
    >>> [round(float(v), 6) for v in lowpass_approximation(d, [0.5 * d.cutoff, 10 * d.cutoff])]
    [1.0, 0.001]
    """
    n = check_order(n)
    w = np.abs(_freqs(w))
    q, mu = _asymptote_parts(d)
    wc = d.cutoff
    with np.errstate(divide="ignore"):
        return w**n * np.where(w <= wc, 1.0, (wc / np.where(w > 0, w, 1.0)) ** mu)


def envelopes(d: Jacobi, w, n: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper envelopes (3.4) of ``|(i w)^n G(w)|`` of a Jacobi differentiator.

    With ``A = a0 / (w T)^(alpha+1)`` and ``B = aT / (w T)^(beta+1)`` the amplitudes of the
    two window-end contributions (:meth:`Jacobi._endpoint_coefficients`), ``|G|`` lies between
    ``|A - B|`` and ``A + B`` asymptotically.

    >>> import orthodiff as od
    >>> d = od.Jacobi(alpha=2, beta=2, N=0, T=1.0)
    >>> lo, up = envelopes(d, [1e3])
    >>> bool(lo[0] <= abs(d.frequency_response([1e3])[0]) <= up[0])
    True
    """
    if _family(d) != "jacobi":
        raise ValueError(f"envelopes (3.4) are defined for Jacobi differentiators, not {d!r}")
    n = check_order(n)
    w = np.abs(_freqs(w))
    a0, aT = d._endpoint_coefficients()
    with np.errstate(divide="ignore", invalid="ignore"):
        zA = a0 / (w * d.T) ** (d.alpha + 1)
        zB = aT / (w * d.T) ** (d.beta + 1)
        lo = np.where(w > 0, np.abs(zA - zB), np.inf)
    return w**n * lo, w**n * (zA + zB)


def attenuation(d: Differentiator, w, n: int = 0, db: bool = False, reference=None):
    """Relative attenuation ``w^n |G(w)| / (w_c^n |G(w_c)|)`` (left side of (3.30c)).

    ``reference`` defaults to the cutoff ``d.cutoff``.  With ``w`` the Nyquist frequency
    ``pi / ts`` this is the aliasing measure of the automatic tuning (3.30c).

    >>> import math, orthodiff as od
    >>> d = od.Jacobi.from_cutoff(500.0, alpha=3, beta=3, N=0)
    >>> float(attenuation(d, math.pi / 1e-3, db=True)) < -60
    True
    """
    n = check_order(n)
    wr = d.cutoff if reference is None else check_positive("reference", reference)
    w = _freqs(w)
    num = np.abs(frequency_response(d, np.abs(w), n))
    den = float(np.abs(frequency_response(d, [wr], n))[0])
    r = num / den
    if db:
        with np.errstate(divide="ignore"):
            r = 20.0 * np.log10(r)
    return r[()] if np.ndim(r) == 0 else r


# ---------------------------------------------------------------------------- step responses


def step_response(d: Differentiator, t) -> np.ndarray:
    """Step response ``h(t) = int_0^t g(tau) d tau`` (the output for a unit step at t = 0).

    Closed forms: Hermite (2.45) (with the squared norm of ``H_m``), Laguerre (2.55) (with
    ``x = t / T`` in the polynomial term and the weight of ``alpha + 1``), Jacobi via the
    regularised incomplete beta function (thesis section 2.4.3, corrected: the sum runs over
    ``m >= 1`` and carries a factor ``1 / (2 m)``)::

        h(t) = I_x(alpha+1, beta+1)
               + sum_{m=1}^N c_m / (2m) (1-u)^(alpha+1) (1+u)^(beta+1) P_{m-1}^(alpha+1, beta+1)(u)

    with ``x = t / T``, ``u = 1 - 2x`` and ``c_m = P_m(theta) / ||P_m||^2``.  ``h = 0`` for
    ``t < 0`` (and 1 for ``t >= T`` for Jacobi).

    >>> import orthodiff as od
    >>> d = od.Jacobi(alpha=2, beta=2, N=0, T=1.0)
    >>> float(step_response(d, [0.5])[0])
    0.5
    """
    fam = _family(d)
    t = as_float_array("t", t)
    if not np.all(np.isfinite(t)):
        raise ValueError("t must contain finite times only (seconds)")
    c = d._coeffs
    if fam == "jacobi":
        a, b = d.alpha, d.beta
        x = np.clip(t / d.T, 0.0, 1.0)
        u = 1.0 - 2.0 * x
        h = special.betainc(a + 1, b + 1, x)
        if d.N:
            with np.errstate(divide="ignore", invalid="ignore"):
                wgt = np.exp((a + 1) * np.log1p(-u) + (b + 1) * np.log1p(u))
            wgt = np.where((x > 0) & (x < 1), wgt, 0.0)
            for m in range(1, d.N + 1):
                h = h + c[m] / (2 * m) * wgt * special.eval_jacobi(m - 1, a + 1, b + 1, u)
        h = np.where(t >= d.T, 1.0, h)
    elif fam == "laguerre":
        a = d.alpha
        x = np.maximum(t / d.T, 0.0)
        h = special.gammainc(a + 1, x)
        if d.N:
            with np.errstate(divide="ignore", under="ignore"):
                wgt = np.where(x > 0, np.exp((a + 1) * np.log(np.where(x > 0, x, 1.0)) - x), 0.0)
            for m in range(1, d.N + 1):
                h = h + c[m] / m * wgt * special.eval_genlaguerre(m - 1, a + 1, x)
    else:
        u0 = d.mu / d.T
        u = (d.mu - t) / d.T
        h = 0.5 * (special.erf(u0) - special.erf(u))
        with np.errstate(under="ignore"):
            for m in range(1, d.N + 1):
                h = h - c[m] * (
                    math.exp(-(u0**2)) * special.eval_hermite(m - 1, u0)
                    - np.exp(-(u**2)) * special.eval_hermite(m - 1, u)
                )
    return np.where(t < 0, 0.0, h)


# ---------------------------------------------------------------------------- spectral zeros


def bessel_zeros(nu: float, k: int) -> np.ndarray:
    """The first ``k`` positive zeros of ``J_nu`` (any real ``nu > -1``).

    Integer orders use :func:`scipy.special.jn_zeros`; other orders bracket the sign changes
    of :func:`scipy.special.jv` on a grid finer than the zero spacing (> pi/2 beyond the
    first zero, which exceeds ``nu``) and refine them with Brent's method.

    >>> [round(float(z), 6) for z in bessel_zeros(0.5, 2)]  # sin(x) / sqrt(x)
    [3.141593, 6.283185]
    """
    from scipy import optimize

    nu = check_real("nu", nu)
    if nu <= -1:
        raise ValueError(f"nu={nu!r} must be > -1")
    k = check_int("k", k, 1)
    if nu >= 0 and float(nu).is_integer():
        return special.jn_zeros(int(nu), k)
    # zeros of J_nu interlace with spacing -> pi; the first exceeds nu (nu > 0)
    upper = max(nu, 0.0) + (k + 2) * math.pi + 10.0
    x = np.linspace(1e-6, upper, int(upper / 0.1) + 2)
    f = special.jv(nu, x)
    roots: list[float] = []
    while True:
        idx = np.flatnonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0)
        roots = [
            optimize.brentq(lambda s: special.jv(nu, s), x[i], x[i + 1], xtol=1e-15, rtol=1e-15)
            for i in idx[:k]
        ]
        if len(roots) >= k:
            return np.array(roots[:k])
        upper *= 2  # pragma: no cover - the grid above always holds k zeros
        x = np.linspace(1e-6, upper, int(upper / 0.1) + 2)
        f = special.jv(nu, x)


def _check_symmetric_minimal(d) -> None:
    if _family(d) != "jacobi" or d.alpha != d.beta or d.N != 0:
        raise ValueError(
            f"{d!r}: spectral zeros exist in closed form for Jacobi differentiators with "
            "alpha = beta and N = 0 only (section 3.1.3)"
        )


def spectral_zeros(d: Jacobi, k: int = 3) -> np.ndarray:
    """The first ``k`` frequencies (rad/s) where ``|G| = 0`` for alpha = beta, N = 0.

    ``G(w) = e^{-i w T / 2} Gamma(alpha + 3/2) (4 / (w T))^(alpha + 1/2) J_{alpha+1/2}(w T / 2)``
    (section 3.1.3), so the zeros are ``2 j_{alpha+1/2, k} / T``.

    >>> import orthodiff as od
    >>> d = od.Jacobi(alpha=0, beta=0, N=0, T=1.0)  # sinc: zeros at 2 pi k / T
    >>> [round(float(z), 6) for z in spectral_zeros(d, 2)]
    [6.283185, 12.566371]
    """
    _check_symmetric_minimal(d)
    return 2.0 * bessel_zeros(d.alpha + 0.5, k) / d.T


def window_for_spectral_zero(w_zero: float, k: int = 2, alpha: float = 5.0) -> float:
    """Window T (s) of the Jacobi differentiator with alpha = beta, N = 0 whose k-th
    spectral zero lies at ``w_zero`` (rad/s): ``T = 2 j_{alpha+1/2, k} / w_zero``.

    >>> round(window_for_spectral_zero(946.1, k=2, alpha=5) * 1e3, 2)  # section 4.1.2
    27.41
    """
    w_zero = check_positive("w_zero", w_zero)
    k = check_int("k", k, 1)
    alpha = check_real("alpha", alpha)
    if alpha <= -1:
        raise ValueError(f"alpha={alpha!r} must be > -1")
    return float(2.0 * bessel_zeros(alpha + 0.5, k)[-1] / w_zero)
