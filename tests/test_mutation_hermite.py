"""Hermite differentiator facts the full-mapping mutation re-run of ``families/hermite.py``
found untested (docs/mutation/hermite_rerun.md): the second primitive ``G_2`` (closed form
in erfc and Hermite functions, session 5) and the floating-point guards of the kernel far
from its centre.

Every reference is independent of the package's internals: the kernel
``g(t) = e^{-u^2} P(u) / T`` (``u = (mu - t) / T``) with
``P = sum_m H_m(theta) H_m / (sqrt(pi) 2^m m!)`` as a ``numpy.polynomial.hermite`` series
(the package uses its own coefficients and recurrences of ``e^{-u^2} H_k``); the evaluation
point as the largest root of ``H_{N+1}`` from ``hermroots``; ``G_2(t) = int_0^t (t - r) g(r) dr``
(Cauchy's formula for the repeated integral) by ``scipy.integrate.quad``, cross-checked for
N = 0 against its closed form in ``mpmath.erfc``.  The centre is put near lag 0
(``mu = 1.5 T``) so that the terms at lag 0 (``e^{-u0^2}``, ``erfc(u0)``) matter.
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.polynomial import hermite as H
from scipy import integrate, special

import orthodiff as od

# ---------------------------------------------------------------------------- references


def _theta(N, theta):
    if N == 0 or theta == "min-delay":
        return float(np.max(H.hermroots([0.0] * (N + 1) + [1.0])))
    return float(theta)


def _kernel_ref(N, T, mu, theta):
    """``t -> g(t)`` as ``e^{-u^2} P(u) / T`` with P a Hermite series in u."""
    th = _theta(N, theta)
    c = [special.eval_hermite(m, th) / (math.sqrt(math.pi) * 2**m * math.factorial(m))
         for m in range(N + 1)]

    def g(t):
        u = (mu - t) / T
        return math.exp(-(u * u)) * float(H.hermval(u, c)) / T

    return g


def _g2_ref(g, mu, T, t):
    """``int_0^t (t - r) g(r) dr`` by quad, split at the centre."""
    if t == 0.0:
        return 0.0
    pts = [mu] if 0.0 < mu < t else None
    return integrate.quad(lambda r: (t - r) * g(r), 0.0, t, points=pts, limit=400,
                          epsabs=1e-14, epsrel=1e-12)[0]


LAGS = np.array([0.0, 0.2, 0.9, 1.5, 2.3, 3.7, 6.0, 11.0])


# ------------------------------------------------------------------ G_2 (second primitive)


@pytest.mark.parametrize(("N", "theta"), [(N, theta) for N in range(5)
                                          for theta in ("min-delay", 0.4, -0.7)
                                          if N > 0 or theta == "min-delay"])  # N = 0: theta 0
def test_second_primitive_is_the_repeated_integral_of_the_kernel(N, theta):
    T, mu = 1.0, 1.5
    d = od.Hermite(N=N, T=T, mu=mu, theta=theta)
    g = _kernel_ref(N, T, mu, theta)
    ref = [_g2_ref(g, mu, T, float(t)) for t in LAGS]
    np.testing.assert_allclose(d.kernel_primitive(LAGS, k=2), ref, rtol=1e-10, atol=1e-13)


@given(N=st.integers(0, 5), T=st.floats(0.05, 20.0), ratio=st.floats(0.3, 4.0),
       theta=st.floats(-1.5, 1.5), frac=st.floats(0.0, 6.0))
def test_second_primitive_matches_quadrature_over_scales(N, T, ratio, theta, frac):
    mu = ratio * T
    th = "min-delay" if N == 0 else theta
    d = od.Hermite(N=N, T=T, mu=mu, theta=th)
    g = _kernel_ref(N, T, mu, th)
    t = frac * mu + 0.5 * frac * T
    ref = _g2_ref(g, mu, T, t)
    got = float(d.kernel_primitive([t], k=2)[0])
    scale = T * T * max(1.0, *(abs(float(special.eval_hermite(m, d.theta))) for m in
                              range(N + 1)))
    assert got == pytest.approx(ref, rel=1e-9, abs=1e-12 * scale)


def test_second_primitive_of_n0_is_the_erfc_closed_form():
    # g = e^{-u^2} / (sqrt(pi) T): G_2(t) = (T/2) [u (erfc u0 - erfc u) + (e^{-u^2} - e^{-u0^2})
    # / sqrt(pi)] with u = (mu - t)/T, u0 = mu/T (integration by parts), in 30 digits
    T, mu = 0.5, 0.6
    d = od.Hermite(N=0, T=T, mu=mu)
    mpmath.mp.dps = 30
    for t in (0.1, 0.6, 1.3, 4.0):
        u, u0 = mpmath.mpf(mu - t) / T, mpmath.mpf(mu) / T
        ref = T / 2 * (u * (mpmath.erfc(u0) - mpmath.erfc(u))
                       + (mpmath.exp(-u * u) - mpmath.exp(-u0 * u0)) / mpmath.sqrt(mpmath.pi))
        assert float(d.kernel_primitive([t], k=2)[0]) == pytest.approx(float(ref), rel=1e-13)


def test_second_primitive_is_0_at_lag_0_and_its_slope_is_the_step_response():
    # G_2(0) = 0 and G_2'(t) = G_1(t) = int_0^t g, by quad (central difference of G_2)
    d = od.Hermite(N=3, T=1.0, mu=1.5, theta=0.4)
    g = _kernel_ref(3, 1.0, 1.5, 0.4)
    assert float(d.kernel_primitive([0.0], k=2)[0]) == 0.0
    h = 1e-5
    for t in (0.5, 1.5, 2.5):
        slope = (d.kernel_primitive([t + h], k=2)[0] - d.kernel_primitive([t - h], k=2)[0]) / (
            2 * h)
        assert slope == pytest.approx(integrate.quad(g, 0.0, t, epsabs=1e-14)[0], abs=1e-8)


def test_second_primitive_has_no_floating_point_error_when_underflow_raises():
    # e^{-u^2} underflows at lags far from the centre: the documented value is still returned
    d = od.Hermite(N=3, T=1.0, mu=12.0, theta=0.4)
    g = _kernel_ref(3, 1.0, 12.0, 0.4)
    with np.errstate(under="raise"):
        v = d.kernel_primitive([0.0, 40.0], k=2)
    assert v[0] == 0.0
    assert v[1] == pytest.approx(_g2_ref(g, 12.0, 1.0, 40.0), rel=1e-12)


# ------------------------------------------------------------- the kernel far from its centre


@pytest.mark.parametrize("t", [1e120, 1e160, 1e200, -1e200])
@pytest.mark.parametrize("n", [0, 1, 2])
def test_kernel_far_from_the_centre_is_0_without_a_floating_point_error(t, n):
    # |u| = 1e120 .. 1e200: e^{-u^2} = 0 exactly, u^2 and H_{N+n}(u) overflow; the limit of
    # e^{-u^2} H(u) is 0, and no overflow / invalid error reaches the caller
    d = od.Hermite(N=3, T=1.0, mu=12.0, theta=0.4)
    with np.errstate(over="raise", invalid="raise"):
        k = d.kernel_derivative([t], n) if n else d.kernel([t])
    assert k[0] == 0.0


# ------------------------------------------------------------------- delay-free from_cutoff


def _amplitude_mp(N, T, mu, w):
    """``|G(w)|`` of the delay-free design in 40 digits: ``int e^{-u^2} H_m(u) e^{iyu} du =
    sqrt(pi) (iy)^m e^{-y^2/4}`` (DLMF 18.17.35) summed with ``H_m(mu/T) / (sqrt(pi) 2^m m!)``."""
    mpmath.mp.dps = 40
    th, x = mpmath.mpf(mu) / mpmath.mpf(T), mpmath.mpf(w) * mpmath.mpf(T)
    s = sum(mpmath.hermite(m, th) / (2**m * mpmath.factorial(m)) * (1j * x) ** m
            for m in range(N + 1))
    return abs(s) * mpmath.exp(-x * x / 4)


@pytest.mark.parametrize("N, mu, wc", [(4, 2.425, 1.434), (1, 6.529, 4.919),
                                       (5, 1.509e-6, 1126692.888), (3, 0.1, 967.227),
                                       (4, 136.48, 0.006)])
def test_delay_free_from_cutoff_is_minus_3db_at_the_cutoff_to_rounding(N, mu, wc):
    # Brent's method on log T to xtol 1e-14: the amplitude at the requested cutoff is
    # 10^(-3/20) to about 1e-14 (brentq's default xtol 2e-12 leaves 5e-13 .. 5e-12)
    d = od.Hermite.from_cutoff(wc, N=N, mu=mu, theta="delay-free")
    assert d.mu == mu and d.theta == pytest.approx(mu / d.T, rel=1e-15)
    ref = mpmath.mpf(10) ** (mpmath.mpf(-3) / 20)
    assert float(abs(_amplitude_mp(N, d.T, mu, wc) / ref - 1)) < 1e-13


# ------------------------------------------------- the primitives long after the kernel (bug)


@pytest.mark.parametrize("N", [3, 5])
@pytest.mark.parametrize("t", [1e80, 1e160, 1e300])
def test_primitives_long_after_the_kernel_are_finite_without_a_floating_point_error(N, t):
    # e^{-u^2} = 0 while H_k(u) overflows (|u| = t / T): the terms' limit is 0, so
    # G_1(t) = int_0^inf g and G_2(t) = t int_0^inf g - int_0^inf r g(r) dr (quad)
    T, mu = 1.0, 1.5
    d = od.Hermite(N=N, T=T, mu=mu, theta=0.4)
    g = _kernel_ref(N, T, mu, 0.4)
    m0 = integrate.quad(g, 0.0, mu + 30 * T, points=[mu], epsabs=1e-14, limit=400)[0]
    m1 = integrate.quad(lambda r: r * g(r), 0.0, mu + 30 * T, points=[mu], epsabs=1e-14,
                        limit=400)[0]
    with np.errstate(over="raise", invalid="raise"):
        g1 = d.kernel_primitive([t], k=1)[0]
        g2 = d.kernel_primitive([t], k=2)[0]
        h = d.step_response([t])[0]
    assert g1 == pytest.approx(m0, abs=1e-13) and h == pytest.approx(m0, abs=1e-13)
    assert g2 == pytest.approx(t * m0 - m1, rel=1e-12)
