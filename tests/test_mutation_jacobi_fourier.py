"""Facts about the Jacobi kernel's Fourier transform and the Bessel zeros that the mutation run
of ``families/jacobi_fourier.py`` found untested (docs/mutation/jacobi_fourier.md).

Every reference is computed independently of the package's internals:

* the kernel polynomial ``Q(x) = B 2^(a+b+1) sum_m P_m(theta) P_m(1-2x) / h_m`` (the
  reproducing kernel of the Jacobi weight, ``B = B(a+1, b+1)``) is evaluated in ``mpmath``
  (the explicit sum DLMF 18.5.8, the gamma-function norms ``h_m``) at ``N + 1`` points and
  its monomial coefficients are solved for in 60 digits (the package: DLMF 18.5.7, log-norms);
* each monomial's transform is the confluent hypergeometric closed form
  ``int_0^1 x^(a+k) (1-x)^b e^(-izx) dx = B(a+k+1, b+1) 1F1(a+k+1; a+b+k+2; -iz)`` in
  ``mpmath`` (the package uses Gauss-Jacobi / Gauss-Laguerre quadrature and deformed paths);
* for ``alpha = beta``, ``N = 0`` the Bessel closed form
  ``G = e^(-iz/2) Gamma(a+3/2) (4/z)^(a+1/2) J_(a+1/2)(z/2)``;
* the Bessel zeros by ``mpmath.besseljzero``, by the exact zeros ``m pi`` of ``J_(1/2)`` and
  ``(m - 1/2) pi`` of ``J_(-1/2)``, or (beyond mpmath's range) by the sign change of
  ``mpmath.besselj`` across the returned value and its constant sign below it.
"""

from __future__ import annotations

import math
import re
import warnings

import mpmath
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from orthodiff.families import jacobi_fourier as jf

# ---------------------------------------------------------------------------- references

_DPS = 60


def _q_coefficients(a, b, theta, N):
    """Monomial coefficients (mpf, ascending) of the kernel polynomial Q, in mpmath."""
    a_, b_ = mpmath.mpf(a), mpmath.mpf(b)
    B = mpmath.beta(a_ + 1, b_ + 1)
    xs = [mpmath.mpf(k + 1) / (N + 2) for k in range(N + 1)]

    def h(m):
        return (2 ** (a_ + b_ + 1) / (2 * m + a_ + b_ + 1) * mpmath.gamma(m + a_ + 1)
                * mpmath.gamma(m + b_ + 1) / (mpmath.gamma(m + a_ + b_ + 1) * mpmath.factorial(m)))

    def p(m, u):  # DLMF 18.5.8: sum_s C(m+a, m-s) C(m+b, s) ((u-1)/2)^s ((u+1)/2)^(m-s)
        return mpmath.fsum(mpmath.binomial(m + a_, m - s) * mpmath.binomial(m + b_, s)
                           * ((u - 1) / 2) ** s * ((u + 1) / 2) ** (m - s) for s in range(m + 1))

    def q(x):
        s = mpmath.fsum(p(m, mpmath.mpf(theta)) * p(m, 1 - 2 * x) / h(m) for m in range(N + 1))
        return B * 2 ** (a_ + b_ + 1) * s

    V = mpmath.matrix([[x**k for k in range(N + 1)] for x in xs])
    c = mpmath.lu_solve(V, mpmath.matrix([q(x) for x in xs]))
    return [c[k] for k in range(N + 1)]


def _transform_ref(a, b, theta, N, z, moment=False):
    """int_0^1 x^a (1-x)^b Q(x) [x if moment] e^(-izx) dx / B(a+1, b+1), by 1F1 in mpmath."""
    with mpmath.workdps(_DPS):
        c = _q_coefficients(a, b, theta, N)
        if moment:
            c = [mpmath.mpf(0)] + c
        a_, b_ = mpmath.mpf(a), mpmath.mpf(b)
        B = mpmath.beta(a_ + 1, b_ + 1)
        out = []
        for zz in np.atleast_1d(z):
            s = mpmath.mpc(0)
            for k, ck in enumerate(c):
                s += ck * mpmath.beta(a_ + k + 1, b_ + 1) * mpmath.hyp1f1(
                    a_ + k + 1, a_ + b_ + k + 2, -1j * mpmath.mpf(float(zz)))
            out.append(complex(s / B))
    return np.array(out)


def _bessel_closed_form(a, z):
    """G of alpha = beta = a, N = 0 (theta irrelevant) at z > 0, in mpmath."""
    with mpmath.workdps(40):
        out = []
        for zz in np.atleast_1d(z):
            zm = mpmath.mpf(float(zz))
            nu = a + mpmath.mpf(1) / 2
            g = (mpmath.expj(-zm / 2) * mpmath.gamma(nu + 1) * (4 / zm) ** nu
                 * mpmath.besselj(nu, zm / 2))
            out.append(complex(g))
    return np.array(out)


def _rel(v, r):
    return np.abs(np.asarray(v) - r) / np.abs(r)


# ---------------------------------------------------------------------------- the transform

# (alpha, beta, theta, N, z, relative tolerance).  The grids reach all three evaluations: the
# real-window Gauss-Jacobi sum (small z), the saddle-point polygon (alpha, beta in the
# hundreds, z from ~30 to a few hundred) and the window-end Laguerre sums in all three
# node bands (z far beyond 8 + 2 (max(alpha, beta) + N)).  See docs/mutation/jacobi_fourier.md
# (bug B1) for the frequencies left out of the large-alpha grids.
_CASES = [
    (0.0, 0.0, 0.0, 0, np.geomspace(0.5, 3000.0, 20), 1e-10),
    (2.0, 3.0, 0.3, 2, np.geomspace(0.5, 3000.0, 25), 1e-10),
    (20.0, 5.0, -0.2, 3, np.geomspace(0.5, 3000.0, 25), 1e-10),
    (0.5, -0.5, 0.7, 4, np.geomspace(0.5, 3000.0, 20), 1e-10),
    (200.0, 200.0, 0.1, 1,
     np.concatenate([np.geomspace(30.0, 363.0, 14), np.geomspace(948.0, 3000.0, 6)]), 1e-8),
    (80.0, 20.0, -0.36, 3, np.geomspace(1.0, 3000.0, 30), 1e-8),
    (100.0, 100.0, 0.121, 2, np.geomspace(1.0, 3000.0, 30), 1e-8),
]


@pytest.mark.parametrize("a, b, theta, N, z, tol", _CASES)
def test_transform_is_accurate_in_relative_terms(a, b, theta, N, z, tol):
    ref = _transform_ref(a, b, theta, N, z)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning from any of the evaluations
        v = jf.frequency_response(a, b, theta, N, 1.0, z)
        vneg = jf.frequency_response(a, b, theta, N, 1.0, -z)
    assert np.all(_rel(v, ref) < tol)
    assert np.all(_rel(vneg, np.conj(ref)) < tol)  # G(-w) = conj G(w) for a real kernel


def test_transform_window_length_scales_the_frequency():
    # G depends on w T only: T = 0.01 s at w is T = 1 s at w / 100
    z = np.geomspace(1.0, 2000.0, 12)
    ref = _transform_ref(3.0, 1.0, -0.4, 2, z)
    v = jf.frequency_response(3.0, 1.0, -0.4, 2, 0.01, z / 0.01)
    assert np.all(_rel(v, ref) < 1e-10)


@pytest.mark.parametrize("a", [0.0, 2.5, 40.0, 300.0])
def test_transform_of_symmetric_constant_kernel_is_the_bessel_closed_form(a):
    z = np.geomspace(0.5, 3000.0, 25)
    if a == 300.0:  # bug B1: wrong around z = 674, 772 (docs/mutation/jacobi_fourier.md)
        z = z[(z < 600.0) | (z > 850.0)]
    ref = _bessel_closed_form(a, z)
    v = jf.jacobi_fourier(a, a, [1.0], [1.0], z)
    assert np.all(_rel(v, ref) < 1e-6)


@pytest.mark.parametrize("a, b, N", [(150.0, 40.0, 2), (300.0, 100.0, 1), (200.0, 20.0, 3),
                                     (400.0, 50.0, 2), (100.0, 10.0, 4)])
def test_transform_of_unequal_large_exponents_in_the_transition_band(a, b, N):
    # bug B1: od.Jacobi(alpha=150, beta=40, N=2) at w T = 298.7 (|G| = 1.3e-8) was 70 times
    # too large, (300, 100, N=1) 100 % off for w T in 299..589, (400, 50, N=2) likewise: the
    # saddle polygon's 40 nodes were too few while its rounding condition looked perfect.  Now
    # the change from doubling the nodes counts in its condition.
    import orthodiff as od

    theta = od.Jacobi(alpha=a, beta=b, N=N, T=1.0).theta
    z = np.geomspace(50.0, 3000.0, 25)
    ref = _transform_ref(a, b, theta, N, z)
    v = jf.frequency_response(a, b, theta, N, 1.0, z)
    assert np.all(_rel(v, ref) < 1e-8)


@pytest.mark.xfail(strict=True, reason="known: alpha = beta >= ~300 beyond w T = 2 alpha (two "
                   "saddle points, |G| < 1e-50 of the pass band) loses relative accuracy")
def test_transform_of_equal_large_exponents_beyond_the_two_saddle_point():
    z = np.array([700.0, 800.0])
    assert np.all(_rel(jf.jacobi_fourier(300.0, 300.0, [1.0], [1.0], z),
                       _bessel_closed_form(300.0, z)) < 1e-6)


@pytest.mark.parametrize("a, b, theta, N, tol", [(50.0, 50.0, 0.2, 8, 1e-11),
                                                 (100.0, 2.0, 0.9, 5, 1e-5)])
def test_real_window_sum_uses_the_jacobi_form_of_q(a, b, theta, N, tol):
    # at small z the monomials of Q cancel (1e-9 .. 1e-1 relative error); qfun does not
    z = np.linspace(0.1, 20.0, 8)
    ref = _transform_ref(a, b, theta, N, z)
    assert np.all(_rel(jf.frequency_response(a, b, theta, N, 1.0, z), ref) < tol)
    fm = jf.first_moment_transform(a, b, theta, N, 1.0, z)
    ref_m = _transform_ref(a, b, theta, N, z, moment=True)
    assert np.all(_rel(fm, ref_m) < tol)


@pytest.mark.parametrize("a, b, theta, N", [(2.0, 3.0, 0.3, 2), (20.0, 5.0, -0.2, 3),
                                            (0.0, 0.0, 0.5, 1)])
def test_first_moment_transform_at_all_frequencies(a, b, theta, N):
    # F{t g}(w) in seconds, T = 0.5 s: T * int x^(a+1) (1-x)^b Q(x) e^(-izx) dx / B
    T = 0.5
    z = np.geomspace(0.5, 3000.0, 25)
    ref = T * _transform_ref(a, b, theta, N, z, moment=True)
    v = jf.first_moment_transform(a, b, theta, N, T, z / T)
    assert np.all(_rel(v, ref) < 1e-9)


def test_jacobi_fourier_defaults_to_the_monomials_and_keeps_the_shape_of_z():
    # a = b = 0, Q = 1: (1 - e^(-iz)) / (iz); no qfun given
    z = np.array([[0.5, 3.0, 20.0], [50.0, 400.0, -7.0]])
    exact = (1 - np.exp(-1j * z)) / (1j * z)
    v = jf.jacobi_fourier(0.0, 0.0, [1.0], [1.0], z)
    assert v.shape == (2, 3)
    assert np.allclose(v, exact, rtol=1e-12, atol=0)
    s = jf.jacobi_fourier(0.0, 0.0, [1.0], [1.0], 3.0)
    assert s.shape == ()
    assert abs(complex(s) - exact[0, 1]) < 1e-13
    # integer coefficients and frequencies are numbers like any other
    vi = jf.jacobi_fourier(0, 0, [1], [1], np.array([3, 20]))
    assert np.allclose(vi, exact[0, 1:], rtol=1e-12, atol=0)


def test_jacobi_fourier_monomial_default_of_degree_one():
    # a = b = 0, Q(x) = 1 - x (c1: Q = x' in x' = 1 - x), no qfun, small z (real-window sum):
    # int_0^1 (1 - x) e^(-sx) dx = (1 - e^(-s)) / s - (1 - e^(-s)) / s^2 + e^(-s) / s, s = iz
    z = np.array([0.5, 3.0, 7.0])
    s = 1j * z
    e = np.exp(-s)
    exact = (1 - e) / s - (1 - e) / s**2 + e / s
    v = jf.jacobi_fourier(0.0, 0.0, [1.0, -1.0], [0.0, 1.0], z)
    assert np.allclose(v, exact, rtol=1e-12, atol=0)


def test_jacobi_fourier_of_the_zero_polynomial_is_zero_without_warnings():
    # all terms zero: the conditions sum|terms| / |sum| are 0/0, which must stay silent
    z = np.array([0.5, 5.0, 50.0, 500.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        v = jf.jacobi_fourier(1.0, 2.0, [0.0], [0.0], z)
    assert np.all(v == 0)


@given(a=st.floats(0.0, 30.0), b=st.floats(0.0, 30.0), theta=st.floats(-0.9, 0.9),
       N=st.integers(0, 3))
def test_kernel_parts_coefficients_against_mpmath(a, b, theta, N):
    c0, c1, qfun = jf.kernel_parts(a, b, theta, N)
    with mpmath.workdps(_DPS):
        cq = _q_coefficients(a, b, theta, N)
        ref = [float(c) for c in cq]
        # Q(1 - x') in powers of x'
        ref1 = [float(mpmath.fsum(cq[k] * math.comb(k, j) * (-1) ** j for k in range(j, N + 1)))
                for j in range(N + 1)]
    scale = max(1.0, max(abs(r) for r in ref))
    assert c0.shape == (N + 1,) and c1.shape == (N + 1,)
    assert np.allclose(c0, ref, rtol=1e-9, atol=1e-10 * scale)
    assert np.allclose(c1, ref1, rtol=1e-9, atol=1e-10 * scale)
    x = np.array([0.1, 0.5, 0.8])
    assert np.allclose(qfun(x), np.polyval(ref[::-1], x), rtol=1e-9, atol=1e-10 * scale)


# ---------------------------------------------------------------------------- Bessel zeros


@pytest.mark.parametrize("nu, k", [(0.0, 3), (3.0, 2), (0.3, 1), (2.5, 1), (7.25, 4),
                                   (-0.9, 3), (-0.3, 2)])
def test_bessel_zeros_against_mpmath(nu, k):
    z = jf.bessel_zeros(nu, k)
    assert z.shape == (k,)
    with mpmath.workdps(30):
        if nu >= 0:
            ref = [float(mpmath.besseljzero(nu, m)) for m in range(1, k + 1)]
        else:  # mpmath's besseljzero needs nu >= 0: roots of besselj near the returned values,
            # each bracketed by a sign change, and none below the first
            ref = [float(mpmath.findroot(lambda s: mpmath.besselj(nu, s), float(zz)))
                   for zz in z]
            for zz in ref:
                lo, hi = mpmath.besselj(nu, zz * (1 - 1e-9)), mpmath.besselj(nu, zz * (1 + 1e-9))
                assert lo * hi < 0
            grid = np.linspace(1e-4, ref[0] * (1 - 1e-6), 200)
            signs = {int(mpmath.sign(mpmath.besselj(nu, g))) for g in grid}
            assert len(signs) == 1
            assert np.all(np.diff(ref) > 1.0)  # distinct zeros
    assert np.allclose(z, ref, rtol=1e-12, atol=0)


def test_bessel_zeros_of_half_orders_are_multiples_of_pi():
    # J_(1/2)(x) = sqrt(2/(pi x)) sin x, J_(-1/2)(x) = sqrt(2/(pi x)) cos x
    m = np.arange(1, 61)
    assert np.allclose(jf.bessel_zeros(0.5, 60), m * np.pi, rtol=1e-13, atol=0)
    assert np.allclose(jf.bessel_zeros(-0.5, 1), [np.pi / 2], rtol=1e-13, atol=0)
    assert np.allclose(jf.bessel_zeros(0.5, 1), [np.pi], rtol=1e-13, atol=0)


@pytest.mark.parametrize("nu", [1500.5, 2000.25])
def test_bessel_zeros_of_large_orders(nu):
    # the first zero, ~ nu + 1.856 nu^(1/3), lies beyond the first grid (nu + 3 pi + 10 for
    # k = 1): the grid is extended.  Checked by the sign change of mpmath's J_nu across each
    # zero and its constant sign on (nu / 2, first zero).
    z = jf.bessel_zeros(nu, 2)
    assert z.shape == (2,) and z[0] > nu + 3 * math.pi + 10.0 and z[1] > z[0]
    with mpmath.workdps(30):
        for zz in z:
            lo = mpmath.besselj(nu, zz * (1 - 1e-12))
            hi = mpmath.besselj(nu, zz * (1 + 1e-12))
            assert lo * hi < 0
        grid = np.linspace(nu / 2, z[0] * (1 - 1e-9), 25)
        assert all(mpmath.besselj(nu, g) > 0 for g in grid)
        mid = np.linspace(z[0] * (1 + 1e-9), z[1] * (1 - 1e-9), 8)
        assert all(mpmath.besselj(nu, g) < 0 for g in mid)


def test_bessel_zeros_refusals():
    with pytest.raises(ValueError, match=re.escape("nu=-1.0 must be > -1")):
        jf.bessel_zeros(-1.0, 1)
    with pytest.raises(ValueError, match=re.escape("nu='a' must be a real number")):
        jf.bessel_zeros("a", 1)
    with pytest.raises(ValueError, match=re.escape("k=0 must be an integer >= 1")):
        jf.bessel_zeros(0.5, 0)
    assert jf.bessel_zeros(-0.999, 1).shape == (1,)


# ---------------------------------------------------------------------------- the rule at the bound


def _moment(a, b, k):
    """E[x^k] of the normalised weight x^a (1-x)^b on (0, 1): B(a+k+1, b+1) / B(a+1, b+1)."""
    return math.exp(sum(math.log((a + 1 + j) / (a + b + 2 + j)) for j in range(k)))


@pytest.mark.parametrize("M, a, b", [(1, 500.0, 500.0), (2, 0.0, 0.0), (12, 500.0, 500.0),
                                     (12, 500.0, 3.0), (9, 3.0, 500.0), (7, -0.5, -0.5),
                                     (6, 0.5, -0.5), (8, -0.9, 2.0)])
def test_golub_welsch_nodes_are_the_jacobi_zeros(M, a, b):
    # the eigenvalues of the recurrence matrix are the zeros of P_M^(a,b) (sign changes of
    # mpmath's P_M across each, all M of them distinct in (-1, 1)); the weights integrate
    # x^k exactly against the normalised weight for k < 2M
    u, w = jf._golub_welsch_jacobi(M, a, b)
    assert u.shape == (M,) and w.shape == (M,)
    assert np.all(np.diff(np.sort(u)) > 0) and np.all(np.abs(u) < 1)
    with mpmath.workdps(40):
        for uu in u:
            d = 1e-9 * max(1e-3, 1 - abs(uu))
            lo = mpmath.jacobi(M, a, b, mpmath.mpf(uu) - d)
            hi = mpmath.jacobi(M, a, b, mpmath.mpf(uu) + d)
            assert lo * hi < 0
    assert np.all(w > 0) and abs(w.sum() - 1) < 1e-14
    x = 0.5 * (1 - u)
    for k in range(min(2 * M, 12)):
        assert abs((w * x**k).sum() / _moment(a, b, k) - 1) < 1e-11


@pytest.mark.parametrize("M, a, b", [(308, 500.0, 500.0), (390, 500.0, 500.0),
                                     (20, 1500.0, 10.0)])
def test_gauss_jacobi_rule_where_scipy_fails(M, a, b):
    # scipy's roots_jacobi gives NaN nodes and weights for a = b = 500 from M = 308 (its Newton
    # step is 0/0) and infinite weights for a = 1500, b = 10 (overflow in exp); the rule must
    # still be a Gauss rule of the weight, with no RuntimeWarning
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        x, w = jf._gauss_jacobi_x.__wrapped__(M, a, b)
    assert np.all(np.isfinite(x)) and np.all((x > 0) & (x < 1))
    assert np.all(w >= 0) and abs(w.sum() - 1) < 1e-13  # tail weights (< 1e-60) underflow
    for k in range(12):
        assert abs((w * x**k).sum() / _moment(a, b, k) - 1) < 1e-11


_BOUND = [(500.0, 500.0), (500.0, 3.0), (3.0, 500.0), (500.0, 0.0)]


@pytest.mark.parametrize("a, b", _BOUND)
@pytest.mark.parametrize("N", [0, 1, 2, 3, 4])
def test_frequency_response_at_the_parameter_bound(a, b, N):
    import orthodiff as od

    d = od.Jacobi(alpha=a, beta=b, N=N, T=1.0)
    w = d.cutoff * np.array([0.1, 1.0, 3.0])
    ref = _transform_ref(a, b, d.theta, N, w)
    for n in (0, 1) if min(a, b) > 0 else (0,):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            v = d.frequency_response(w, n)
        assert np.all(np.isfinite(v))
        assert np.all(_rel(v, (1j * w) ** n * ref) < 1e-6)  # 5e-8 seen at |G| ~ 1e-240
    if a == b and N == 0:
        assert np.all(_rel(v, 1j * w * _bessel_closed_form(a, w)) < 1e-8)
