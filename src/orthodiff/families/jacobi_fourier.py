"""The Fourier transform of the Jacobi kernel, accurate in relative terms, and the Bessel
zeros of its spectral zeros (section 3.1.3): numerics owned by :class:`orthodiff.Jacobi`.

The transform (:func:`jacobi_fourier`) is evaluated, for each dimensionless frequency
``z = w T``, by whichever of three quadratures is accurate in *relative* terms there:

* large ``|z|`` (above ``8 + 2 (max(alpha, beta) + deg Q)``): the integral over the window
  ``x = t / T in [0, 1]`` is deformed into the lower half plane,
  ``int_0^1 = int_0^{-i inf} - int_1^{1 - i inf}``.  Each end-point contribution is a
  Laplace integral ``int_0^inf y^p h(y) e^{-z y} dy`` with ``h`` smooth, evaluated by
  generalised Gauss-Laguerre quadrature.  Nothing cancels inside either integral, so the tiny
  stop-band values (``|G| ~ (w T)^{-1-min(alpha, beta)}``) come out with full relative
  accuracy; only the sum of the two contributions can cancel, which happens only near the
  true zeros of ``|G|`` (``alpha`` close to ``beta``).  The result is kept where that sum is
  well conditioned (``sum |terms| / |sum| <= 1e4``) or ``|z|`` is beyond
  ``8 + 3 (max(alpha, beta) + deg Q)``;
* elsewhere: Gauss-Jacobi quadrature of the polynomial part against the exponential on the
  real window (the response is not small there, so absolute accuracy is relative accuracy);
* where that real-window sum is ill conditioned (``|z| > 8``, large ``alpha, beta``: a nearly
  Gaussian kernel), a polygon through the saddle points of the integrand, if it is better
  conditioned.

This replaces the closed form with confluent hypergeometric functions ``1F1(a; b; -i w T)``,
which ``scipy.special.hyp1f1`` evaluates wrongly for large arguments.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from scipy import special

from .._validation import check_int, check_real

__all__ = [
    "bessel_zeros",
    "first_moment_transform",
    "frequency_response",
    "jacobi_fourier",
    "kernel_parts",
    "norm2_log",
    "norm_ratio_log",
]

# ---------------------------------------------------------------------------- quadrature rules


def _golub_welsch_jacobi(M: int, a: float, b: float) -> tuple[np.ndarray, np.ndarray]:
    """Gauss rule of the weight (1-u)^a (1+u)^b on [-1, 1] by Golub-Welsch: nodes and
    weights (summing to one) from the symmetric Jacobi matrix of the monic P_k^(a,b)
    (three-term recurrence, DLMF 18.9.2 normalised)."""
    from scipy.linalg import eigh_tridiagonal

    k = np.arange(M, dtype=float)
    s = 2 * k + a + b
    diag = np.empty(M)
    diag[0] = (b - a) / (a + b + 2)
    diag[1:] = (b - a) * (b + a) / (s[1:] * (s[1:] + 2))
    off2 = np.empty(M - 1)
    if M > 1:
        # k = 1 with the factor (1 + a + b) cancelled (it vanishes for Chebyshev T)
        off2[0] = 4 * (1 + a) * (1 + b) / ((2 + a + b) ** 2 * (3 + a + b))
        kk, sk = k[2:], s[2:]
        off2[1:] = 4 * kk * (kk + a) * (kk + b) * (kk + a + b) / (sk * sk * (sk + 1) * (sk - 1))
    u, vec = eigh_tridiagonal(diag, np.sqrt(off2))
    wts = vec[0] ** 2
    return u, wts / wts.sum()


@lru_cache(maxsize=128)
def _gauss_jacobi_x(M: int, a: float, b: float) -> tuple[np.ndarray, np.ndarray]:
    """Nodes x in (0, 1) and weights (summing to one) for the weight x^a (1-x)^b."""
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        u, wts = special.roots_jacobi(M, a, b)
    if not (np.all(np.isfinite(u)) and np.all(np.isfinite(wts)) and wts.sum() > 0):
        # scipy's Newton refinement fails for large a = b (NaN nodes from M ~ 300 at
        # a = b = 500) and its weights overflow for a + b above ~1020
        u, wts = _golub_welsch_jacobi(M, a, b)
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


def _kernel_coefficients(alpha: float, beta: float, pvals: np.ndarray):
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
        ratio = norm_ratio_log(a, b, np.arange(N + 1))  # B 2^(a+b+1) / h_m
        for m in range(N + 1):
            lc = float(ratio[m]) + lg(m + a + 1) - lg(a + 1) - lg(m + 1)
            cm = pvals[m] * sign**m * math.exp(lc)
            term = 1.0
            for k in range(m + 1):
                out[k] += cm * term
                term *= (k - m) * (m + a + b + 1 + k) / ((a + 1 + k) * (k + 1))
        return out

    return expand(alpha, beta, 1.0), expand(beta, alpha, -1.0)


def _polyval(c: np.ndarray, x):
    """sum_k c[k] x^k by Horner (complex x allowed)."""
    acc = np.zeros(np.shape(x), dtype=np.result_type(x, float)) + c[-1]
    for ck in c[-2::-1]:
        acc = acc * x + ck
    return acc


_SD_MIN = 8.0  # below this w T the end-point expansion is never used
# largest rounding condition sum|terms| / |sum| accepted without looking for a better path
_SD_COND = 1e4
_POLY_NODES = 80  # Gauss nodes per segment of the saddle-point polygon (checked against 2x)
_EPS = float(np.finfo(float).eps)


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
            # the rounding condition says nothing of the quadrature error (the former 40
            # nodes per segment were too few for large unequal exponents in the transition
            # band, with a perfect condition): the change from doubling the nodes, in units
            # of eps, counts as condition too
            g2, _ = _polygon_terms(a, b, c0, zf, verts, 2 * _POLY_NODES)
            cond = np.maximum(m, np.abs(g - g2) / _EPS) / np.abs(g2)
            g = g2
            if best is None:
                best = (g, cond)
            else:
                take = cond < best[1]
                best = (np.where(take, g, best[0]), np.where(take, cond, best[1]))
    return best


def jacobi_fourier(alpha: float, beta: float, c0, c1, z, qfun=None) -> np.ndarray:
    """``int_0^1 x^a (1-x)^b Q(x) e^{-i z x} dx / B(a+1, b+1)`` for real z (any sign).

    Three evaluations, each exact in exact arithmetic, differ in their rounding condition
    ``sum |terms| / |sum|``: the window-end (steepest-descent) form, a polygon through the
    saddle point, and Gauss-Jacobi quadrature on the real window.  For every frequency the
    best conditioned one that is also converged is used, so the result is accurate in
    relative terms for ``|z|`` up to many thousands (see the module docstring).

    Parameters
    ----------
    alpha, beta : float
        Exponents ``a, b`` of the weight (> -1).
    c0, c1 : array_like of float
        Monomial coefficients (ascending powers) of the polynomial ``Q`` in ``x`` and in
        ``1 - x`` (:func:`kernel_parts` gives them for a Jacobi design).
    z : array_like of float
        Dimensionless frequencies ``w T`` (any sign; negative z give the conjugate).
    qfun : callable, optional
        ``qfun(x)`` evaluates ``Q`` at real nodes more accurately than the monomials (used by
        the real-window quadrature); default: the monomials ``c0``.

    Returns
    -------
    numpy.ndarray of complex
        The integral, the shape of ``z``.

    Examples
    --------
    With ``a = b = 0`` and ``Q = 1`` the integral is ``(1 - e^{-iz}) / (iz)``: ``-2i / pi`` at
    ``z = pi`` and zero at ``z = 2 pi``.

    >>> import math
    >>> v = jacobi_fourier(0.0, 0.0, [1.0], [1.0], [0.0, math.pi, 2 * math.pi])
    >>> [round(abs(complex(x)), 6) for x in v], round(2 / math.pi, 6)
    ([1.0, 0.63662, 0.0], 0.63662)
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


def norm2_log(alpha: float, beta: float, m) -> np.ndarray:
    """log of the squared norm ``h_m = ||P_m^(alpha,beta)||^2`` on [-1, 1] (Table 2.1).

    ``m = 0`` in the beta-function form ``2^(a+b+1) B(a+1, b+1)``, which also covers
    ``a + b + 1 = 0`` (Chebyshev T).

    Parameters
    ----------
    alpha, beta : float
        Jacobi parameters (> -1).
    m : int or array_like of int
        Degrees (>= 0).

    Returns
    -------
    numpy.ndarray
        ``log h_m``, the shape of ``m``.

    Examples
    --------
    >>> import math
    >>> round(math.exp(float(norm2_log(0.0, 0.0, 2))), 12)  # Legendre: 2 / (2m + 1)
    0.4
    """
    a, b = float(alpha), float(beta)
    m = np.asarray(m, dtype=float)
    lg = special.gammaln
    base = (a + b + 1) * math.log(2)
    h0 = base + lg(a + 1) + lg(b + 1) - lg(a + b + 2)
    mm = np.maximum(m, 1.0)
    hm = (
        base + lg(mm + a + 1) + lg(mm + b + 1)
        - lg(mm + 1) - np.log(2 * mm + a + b + 1) - lg(mm + a + b + 1)
    )
    return np.where(m == 0, h0, hm)


def norm_ratio_log(alpha: float, beta: float, m) -> np.ndarray:
    """``log(h_0 / h_m)`` = ``log(2^(a+b+1) B(a+1, b+1) / ||P_m||^2)``, exactly 0 for m = 0.

    The one implementation of the Jacobi norm ratio (used by the kernel coefficients and the
    Fourier transform).

    Parameters
    ----------
    alpha, beta : float
        Jacobi parameters (> -1).
    m : int or array_like of int
        Degrees (>= 0).

    Returns
    -------
    numpy.ndarray
        The log ratio, the shape of ``m``.

    Examples
    --------
    >>> import numpy as np
    >>> [round(float(r), 12) for r in np.exp(norm_ratio_log(0.0, 0.0, [0, 1, 2]))]  # 2m + 1
    [1.0, 3.0, 5.0]
    """
    r = norm2_log(alpha, beta, 0) - norm2_log(alpha, beta, m)
    return np.where(np.asarray(m) == 0, 0.0, r)


def kernel_parts(alpha: float, beta: float, theta: float, N: int):
    """(c0, c1, qfun) of the kernel polynomial Q of a Jacobi design (see :func:`jacobi_fourier`).

    The lag kernel is ``g(t) = x^a (1-x)^b Q(x) / (T B(a+1, b+1))`` with ``x = t / T``.

    Parameters
    ----------
    alpha, beta : float
        Jacobi parameters (> -1).
    theta : float
        The realised evaluation point.
    N : int
        Polynomial degree.

    Returns
    -------
    c0 : numpy.ndarray
        Coefficients of ``Q`` in ascending powers of ``x`` (about lag 0).
    c1 : numpy.ndarray
        Coefficients of ``Q`` in ascending powers of ``1 - x`` (about lag T).
    qfun : callable
        ``qfun(x)`` evaluates ``Q`` at real ``x`` through the Jacobi polynomials.

    Examples
    --------
    >>> c0, c1, qfun = kernel_parts(2.0, 2.0, 0.5, 1)
    >>> [round(float(c), 12) for c in c0], [round(float(c), 12) for c in c1]
    ([4.5, -7.0], [-2.5, 7.0])
    >>> round(float(qfun(0.3)), 12)  # 4.5 - 7 x at x = 0.3
    2.4
    """
    a, b = float(alpha), float(beta)
    m = np.arange(N + 1)
    pvals = np.array([special.eval_jacobi(int(k), a, b, theta) for k in m], dtype=float)
    c0, c1 = _kernel_coefficients(a, b, pvals)
    e = pvals * np.exp(norm_ratio_log(a, b, m))

    def qfun(x):
        u = 1.0 - 2.0 * np.asarray(x)
        acc = np.zeros(np.shape(u))
        for k, ek in enumerate(e):
            acc = acc + ek * special.eval_jacobi(k, a, b, u)
        return acc

    return c0, c1, qfun


def frequency_response(alpha, beta, theta, N, T, w) -> np.ndarray:
    """G(w) of the Jacobi differentiator (n = 0) with these parameters, accurate in relative
    terms (what :meth:`orthodiff.Jacobi.frequency_response` evaluates).

    Parameters
    ----------
    alpha, beta : float
        Jacobi parameters (> -1).
    theta : float
        The realised evaluation point.
    N : int
        Polynomial degree.
    T : float
        Window length in seconds.
    w : array_like of float
        Angular frequencies in rad/s.

    Returns
    -------
    numpy.ndarray of complex
        ``G(w)``, the shape of ``w``.

    Examples
    --------
    >>> round(abs(complex(frequency_response(2.0, 2.0, 0.0, 0, 1.0, [0.0])[0])), 12)
    1.0
    """
    w = np.asarray(w, dtype=float)
    c0, c1, qfun = kernel_parts(alpha, beta, theta, N)
    return jacobi_fourier(alpha, beta, c0, c1, w * T, qfun)


def first_moment_transform(alpha, beta, theta, N, T, w) -> np.ndarray:
    """Fourier transform of ``t g(t)`` (in seconds) of the Jacobi kernel.

    ``F{t g}(w) / G(w)`` gives the group delay and the local slope in closed form; at
    ``w = 0`` it is the first moment of the kernel.

    Parameters
    ----------
    alpha, beta : float
        Jacobi parameters (> -1).
    theta : float
        The realised evaluation point.
    N : int
        Polynomial degree.
    T : float
        Window length in seconds.
    w : array_like of float
        Angular frequencies in rad/s.

    Returns
    -------
    numpy.ndarray of complex
        The transform in seconds, the shape of ``w``.

    Examples
    --------
    >>> v = complex(first_moment_transform(2.0, 2.0, 0.0, 0, 1.0, [0.0])[0])  # mean lag T / 2
    >>> round(v.real, 12), round(v.imag, 12)
    (0.5, 0.0)
    """
    w = np.asarray(w, dtype=float)
    c0, c1, qfun = kernel_parts(alpha, beta, theta, N)
    c0x = np.concatenate([[0.0], c0])  # x Q(x)
    c1x = np.concatenate([c1, [0.0]]) - np.concatenate([[0.0], c1])  # (1 - x') Q1(x')
    return T * jacobi_fourier(
        alpha, beta, c0x, c1x, w * T, lambda x: np.asarray(x) * qfun(x)
    )


# ---------------------------------------------------------------------------- Bessel zeros


def bessel_zeros(nu: float, k: int) -> np.ndarray:
    """The first ``k`` positive zeros of ``J_nu`` (any real ``nu > -1``).

    Integer orders use :func:`scipy.special.jn_zeros`; other orders bracket the sign changes
    of :func:`scipy.special.jv` on a grid finer than the zero spacing (> pi/2 beyond the
    first zero, which exceeds ``nu``) and refine them with Brent's method.

    Parameters
    ----------
    nu : float
        Order of the Bessel function, > -1.
    k : int
        Number of zeros, >= 1.

    Returns
    -------
    numpy.ndarray
        The ``k`` smallest positive zeros, ascending.

    Raises
    ------
    ValueError
        If ``nu <= -1`` or ``k < 1``.

    Examples
    --------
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
        upper *= 2  # the first zero ~ nu + 1.856 nu^(1/3) is beyond it for nu > ~1100
        x = np.linspace(1e-6, upper, int(upper / 0.1) + 2)
        f = special.jv(nu, x)
