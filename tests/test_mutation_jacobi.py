"""Jacobi differentiator facts the mutation run of ``families/jacobi.py`` found untested
(docs/mutation/jacobi.md, the holes of the survivors and of the 85 "no tests" mutants of
``_log_endpoint_coefficients``).

Every reference is computed independently of the package's internals: the kernel as the
reproducing kernel ``g(t) = (2/T) w(u) sum_m P_m(theta) P_m(u) / h_m``, ``u = 1 - 2t/T``,
``w = (1-u)^alpha (1+u)^beta``, with ``P_m`` from ``scipy.special.eval_jacobi`` and the norms
``h_m`` from their gamma-function closed form (the package uses DLMF 18.9.16 and its own
log-norms); ``theta`` as the largest root of ``P_{N+1}`` by bracketing and ``brentq``; the
window-end amplitudes from the behaviour ``A t^alpha`` of that kernel at lag 0 (and
``B (T-t)^beta`` at lag T) and the Fourier integral ``Gamma(p+1) / w^(p+1)`` of such an end,
evaluated in ``mpmath`` for the huge values; the primitives by ``scipy.integrate.quad`` of the
kernel; the Bessel zeros by ``mpmath.besseljzero``.
"""

from __future__ import annotations

import json
import math
import re
import sys
import warnings

import mpmath
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import integrate, optimize, special

import orthodiff as od
from orthodiff._validation import (
    MAX_TAPS,
    CutoffAboveNyquistError,
    WindowTooLongError,
)
from orthodiff.discrete.recursive import design_recursive

# ---------------------------------------------------------------------------- references


def _h(m, a, b):
    """Squared norm of P_m^(a,b) on [-1, 1] with the weight (1-u)^a (1+u)^b."""
    if m == 0:
        return 2.0 ** (a + b + 1) * special.beta(a + 1, b + 1)
    lg = math.lgamma
    return math.exp((a + b + 1) * math.log(2) - math.log(2 * m + a + b + 1)
                    + lg(m + a + 1) + lg(m + b + 1) - lg(m + a + b + 1) - lg(m + 1))


def _largest_root(k, a, b):
    """Largest zero of P_k^(a,b): the last sign change on a fine grid, refined by brentq."""
    x = np.linspace(-1.0, 1.0, 4001)[1:-1]
    p = special.eval_jacobi(k, a, b, x)
    i = np.nonzero(np.sign(p[1:]) != np.sign(p[:-1]))[0][-1]
    return optimize.brentq(lambda s: special.eval_jacobi(k, a, b, s), x[i], x[i + 1],
                           xtol=1e-15)


def _theta(a, b, N, theta="min-delay"):
    if N == 0 or theta == "min-delay":
        return _largest_root(N + 1, a, b)
    if theta == "delay-free":
        return 1.0
    return float(theta)


def _kernel(a, b, N, T, theta="min-delay"):
    th = _theta(a, b, N, theta)
    c = [special.eval_jacobi(m, a, b, th) / _h(m, a, b) for m in range(N + 1)]

    def g(t):
        u = 1.0 - 2.0 * t / T
        s = sum(cm * special.eval_jacobi(m, a, b, u) for m, cm in enumerate(c))
        return 2.0 / T * (1.0 - u) ** a * (1.0 + u) ** b * s

    return g


def _endpoint_amplitudes(a, b, N, theta="min-delay"):
    """(a0, aT): |G| ~ a0 / (wT)^(a+1) + aT / (wT)^(b+1), from g ~ A t^a at lag 0."""
    th = _theta(a, b, N, theta)
    s1 = sum(special.eval_jacobi(m, a, b, th) * special.eval_jacobi(m, a, b, 1.0) / _h(m, a, b)
             for m in range(N + 1))
    sm1 = sum(special.eval_jacobi(m, a, b, th) * special.eval_jacobi(m, a, b, -1.0)
              / _h(m, a, b) for m in range(N + 1))
    f = 2.0 ** (a + b + 1)
    return f * math.gamma(a + 1) * abs(s1), f * math.gamma(b + 1) * abs(sm1)


def _log_amplitudes_mp(a, b, N, theta):
    """log(a0), log(aT) in mpmath (for parameters whose amplitudes overflow a float)."""
    mpmath.mp.dps = 40
    a, b = mpmath.mpf(a), mpmath.mpf(b)

    def h(m):
        return (2 ** (a + b + 1) / (2 * m + a + b + 1) * mpmath.gamma(m + a + 1)
                * mpmath.gamma(m + b + 1) / (mpmath.gamma(m + a + b + 1) * mpmath.factorial(m)))

    th = mpmath.mpf(theta)
    s1 = sum(mpmath.jacobi(m, a, b, th) * mpmath.jacobi(m, a, b, 1) / h(m) for m in range(N + 1))
    sm1 = sum(mpmath.jacobi(m, a, b, th) * mpmath.jacobi(m, a, b, -1) / h(m)
              for m in range(N + 1))
    base = (a + b + 1) * mpmath.log(2)
    return (float(base + mpmath.loggamma(a + 1) + mpmath.log(abs(s1))),
            float(base + mpmath.loggamma(b + 1) + mpmath.log(abs(sm1))))


def _G2(g, t, T):
    """int_0^t (t - s) g(s) ds, the second primitive of the kernel (G_2(T) + t - T beyond)."""
    def inner(x):
        return integrate.quad(lambda s: (x - s) * g(s), 0.0, x, limit=200,
                              epsabs=1e-13, epsrel=1e-12)[0]
    if t <= T:
        return inner(t)
    return inner(T) + (t - T)


# ---------------------------------------------------------------------------- construction


def test_parameters_are_stored_as_validated_python_numbers():
    # __post_init__ 29, 30, 37, 38, 45, 46, 54, 55: the validated values are the stored ones
    d = od.Jacobi(alpha=3, beta=np.int64(2), N=np.int64(1), T=1)
    assert type(d.alpha) is float and type(d.beta) is float
    assert type(d.N) is int and type(d.T) is float
    assert repr(d) == "Jacobi(alpha=3.0, beta=2.0, N=1, T=1.0, theta='min-delay')"
    assert json.loads(d.to_json())["params"]["N"] == 1


@pytest.mark.parametrize(("kw", "msg"), [
    (dict(alpha=1.0, beta="x"), "beta='x' must be a real number"),
    (dict(alpha=1.0, beta=math.inf), "beta=inf must be finite"),
    (dict(alpha=1.0, beta=-1), "beta=-1 must be > -1"),
    (dict(alpha=-1, beta=1.0), "alpha=-1 must be > -1"),
])
def test_bad_alpha_and_beta_messages(kw, msg):
    # __post_init__ 9, 13, 14 (beta's name), 19 (beta = -1 exactly)
    with pytest.raises(ValueError, match="^" + re.escape(msg) + "$"):
        od.Jacobi(T=1.0, **kw)


@pytest.mark.parametrize("make", [
    lambda **kw: od.Jacobi.legendre(**kw),
    lambda **kw: od.Jacobi.gegenbauer(0.25, **kw),
    lambda **kw: od.Jacobi.chebyshev(4, **kw),
])
def test_named_cases_default_to_N_0_and_pass_N_and_theta(make):
    # legendre/gegenbauer/chebyshev 1 (default N), 11/25/31 (N dropped), 13/27/33 (theta dropped)
    d0 = make(T=1.0)
    assert d0.N == 0 and d0.theta_mode == "min-delay"
    d = make(N=2, T=1.0, theta="delay-free")
    assert d.N == 2 and d.theta_mode == "delay-free" and d.theta == 1.0
    d = make(N=2, T=1.0, theta=0.25)
    assert d.theta == 0.25 and d.params()["theta"] == 0.25


def test_named_cases_have_the_weights_of_table_2_1():
    assert (od.Jacobi.legendre(T=1.0).alpha, od.Jacobi.legendre(T=1.0).beta) == (0.0, 0.0)
    for lam in (-0.25, 0.25, 0.5, 1.0, 2.5):  # gegenbauer 13 (lam <= +0.5), 16 (lam == 1)
        d = od.Jacobi.gegenbauer(lam, T=1.0)
        assert (d.alpha, d.beta) == (lam - 0.5, lam - 0.5)
    table = {1: (-0.5, -0.5), 2: (0.5, 0.5), 3: (-0.5, 0.5), 4: (0.5, -0.5)}
    for kind, ab in table.items():
        d = od.Jacobi.chebyshev(kind, T=1.0)
        assert (d.alpha, d.beta) == ab


@pytest.mark.parametrize(("lam", "msg"), [
    ("x", "lam='x' must be a real number"),
    (-0.5, "lam=-0.5 must be > -1/2 and != 0 (Table 2.1)"),
    (0, "lam=0.0 must be > -1/2 and != 0 (Table 2.1)"),
    (-2.0, "lam=-2.0 must be > -1/2 and != 0 (Table 2.1)"),
])
def test_gegenbauer_refusals(lam, msg):
    # gegenbauer 5, 9, 10 (the name), 12 (lam = -1/2 exactly), 16 (lam = 0 accepted)
    with pytest.raises(ValueError, match="^" + re.escape(msg) + "$"):
        od.Jacobi.gegenbauer(lam, T=1.0)


def test_custom_theta_is_reported_by_params_and_repr():
    # params 2, 5, 6
    d = od.Jacobi(alpha=2, beta=2, N=1, T=1.0, theta=0.25)
    assert d.params() == dict(alpha=2.0, beta=2.0, N=1, T=1.0, theta=0.25)
    assert repr(d) == "Jacobi(alpha=2.0, beta=2.0, N=1, T=1.0, theta=0.25)"


@pytest.mark.parametrize(("a", "b", "N"), [(1.0, 2.0, 2), (0.5, -0.5, 3), (2.0, 2.0, 2)])
def test_min_delay_theta_is_the_largest_zero(a, b, N):
    # _pick_min_delay 1 (zeros[+1]: the same for N = 1 only)
    d = od.Jacobi(alpha=a, beta=b, N=N, T=1.0)
    assert d.theta == pytest.approx(_largest_root(N + 1, a, b), abs=1e-12)
    assert d.delay == pytest.approx((1 - d.theta) / 2, abs=1e-12)


# ---------------------------------------------------------------------------- from_cutoff


def test_from_cutoff_defaults_and_closed_form_legendre_window():
    # N = 0, alpha = beta = 0: g = 1/T, G = (1 - e^{-iwT}) / (iwT): each window end
    # contributes 1/(wT), q = 1, mu = 1, T = 1/wc.  from_cutoff 1 (default N = 1)
    d = od.Jacobi.from_cutoff(2000.0, alpha=0, beta=0)
    assert d.N == 0
    assert d.T == pytest.approx(1.0 / 2000.0, rel=1e-12)
    # from_cutoff 42: T/ts = 0.5 rounds to 0 samples, and at least one is kept (max(1, ...))
    d = od.Jacobi.from_cutoff(2000.0, alpha=0, beta=0, N=0, ts=1e-3)
    assert d.T == pytest.approx(1e-3, rel=1e-12)


def test_from_cutoff_passes_theta():
    # from_cutoff 21: the probe's theta is the returned design's theta
    a0, aT = _endpoint_amplitudes(2.0, 2.0, 1, "delay-free")
    q = max(a0, aT)
    d = od.Jacobi.from_cutoff(500.0, alpha=2, beta=2, N=1, theta="delay-free")
    assert d.theta_mode == "delay-free" and d.theta == 1.0
    assert d.T == pytest.approx(q ** (1 / 3) / 500.0, rel=1e-9)


def test_from_cutoff_ts_message():
    # from_cutoff 27, 31, 32
    with pytest.raises(ValueError, match="^" + re.escape("ts=-1 must be > 0") + "$"):
        od.Jacobi.from_cutoff(100.0, alpha=2, beta=2, ts=-1)


# ---------------------------------------------------------------------------- spectral zeros


def _j(nu, k):
    return float(mpmath.besseljzero(nu, k))


def test_with_spectral_zero_defaults_k_2_alpha_5():
    # with_spectral_zero 1 (k = 3), 2 (alpha = 6)
    d = od.Jacobi.with_spectral_zero(946.1)
    assert (d.alpha, d.beta, d.N) == (5.0, 5.0, 0)
    assert d.T == pytest.approx(2 * _j(5.5, 2) / 946.1, rel=1e-12)


@pytest.mark.parametrize(("k", "alpha"), [(1, 0.0), (1, 2.0), (3, 5.0), (4, 1.5)])
def test_with_spectral_zero_puts_the_k_th_zero_at_w_zero(k, alpha):
    # with_spectral_zero 19 (k >= 2), 28 (alpha <= 1 refused), 42 ([+1] instead of [-1])
    d = od.Jacobi.with_spectral_zero(1000.0, k=k, alpha=alpha)
    assert d.T == pytest.approx(2 * _j(alpha + 0.5, k) / 1000.0, rel=1e-12)
    # the response vanishes there: J_{alpha+1/2}(w T / 2) = 0 (section 3.1.3)
    g = od.Jacobi(alpha=alpha, beta=alpha, N=0, T=1.0)
    assert abs(g.frequency_response([2 * _j(alpha + 0.5, k)])[0]) < 1e-10


def test_with_spectral_zero_one_sample_window_on_the_grid():
    # with_spectral_zero 58 (max(2, ...)): T/ts = 1/1.2 rounds to one sample
    T = 2 * math.pi / 1000.0
    d = od.Jacobi.with_spectral_zero(1000.0, k=1, alpha=0, ts=1.2 * T)
    assert d.T == pytest.approx(1.2 * T, rel=1e-12)


@pytest.mark.parametrize(("kw", "msg"), [
    (dict(w_zero=-1.0), "w_zero=-1.0 must be > 0"),
    (dict(w_zero=1000.0, k=0), "k=0 must be an integer >= 1"),
    (dict(w_zero=1000.0, k=1.0), "k=1.0 must be an integer >= 1"),
    (dict(w_zero=1000.0, alpha="x"), "alpha='x' must be a real number"),
    (dict(w_zero=1000.0, alpha=-1), "alpha=-1 must be > -1"),
    (dict(w_zero=1000.0, alpha=-1.5), "alpha=-1.5 must be > -1"),
    (dict(w_zero=1000.0, ts=-1), "ts=-1 must be > 0"),
])
def test_with_spectral_zero_refusals(kw, msg):
    # with_spectral_zero 8, 16, 17, 21, 25, 26, 29, 30, 46, 50, 51
    with pytest.raises(ValueError, match="^" + re.escape(msg) + "$"):
        od.Jacobi.with_spectral_zero(**kw)


def test_spectral_zeros_default_three_and_message():
    # spectral_zeros 1 (k = 4), 7, 8 (the message)
    d = od.Jacobi(alpha=2, beta=2, N=0, T=0.5)
    z = d.spectral_zeros()
    assert z.shape == (3,)
    np.testing.assert_allclose(z, [2 * _j(2.5, k) / 0.5 for k in (1, 2, 3)], rtol=1e-12)
    d = od.Jacobi(alpha=2, beta=2, N=1, T=0.5)
    msg = (f"{d!r}: spectral zeros exist in closed form for Jacobi differentiators with "
           "alpha = beta and N = 0 only (section 3.1.3)")
    with pytest.raises(ValueError, match="^" + re.escape(msg) + "$"):
        d.spectral_zeros()


# ---------------------------------------------------------------------------- envelopes


@pytest.mark.parametrize(("a", "b"), [(2.0, 2.0), (1.0, 3.0), (3.0, 0.5)])
def test_envelopes_closed_form_n0_default_and_w_zero(a, b):
    # N = 0: a0 = Gamma(a+1) / B(a+1, b+1), aT = Gamma(b+1) / B(a+1, b+1).
    # envelopes 1 (default n = 1), 36 (w > 1), 8-11 (warnings at w = 0), 31, 35 (value at 0)
    T = 0.5
    B = special.beta(a + 1, b + 1)
    a0, aT = math.gamma(a + 1) / B, math.gamma(b + 1) / B
    w = np.array([0.0, 0.5, -0.5, 10.0, 1e3])
    d = od.Jacobi(alpha=a, beta=b, N=0, T=T)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        lo, up = d.envelopes(w)
    assert lo.dtype == np.float64 and up.dtype == np.float64
    assert lo[0] == math.inf and up[0] == math.inf
    wa = np.abs(w[1:])
    A, Bt = a0 / (wa * T) ** (a + 1), aT / (wa * T) ** (b + 1)
    np.testing.assert_allclose(lo[1:], np.abs(A - Bt), rtol=1e-12, atol=0)
    np.testing.assert_allclose(up[1:], A + Bt, rtol=1e-12)
    lo1, up1 = d.envelopes(w[1:], n=1)
    np.testing.assert_allclose(up1, wa * (A + Bt), rtol=1e-12)


# ---------------------------------------------------------------------------- order rule


@pytest.mark.parametrize(("a", "b", "n"), [(0.0, 2.0, 1), (-0.5, 2.0, 1), (1.0, 3.0, 2),
                                          (3.0, 1.0, 2), (2.0, 0.5, 2)])
def test_order_rule_refuses_alpha_or_beta_not_above_n_minus_1(a, b, n):
    # _check_order_rule 3 (n > 1), 6 and 9 (>=), 13-16 (the message)
    d = od.Jacobi(alpha=a, beta=b, N=0, T=1.0)
    msg = (f"alpha={a!r}, beta={b!r}: a Jacobi differentiator of order n={n} needs "
           f"alpha > n-1={n - 1} and beta > n-1={n - 1}")
    with pytest.raises(ValueError, match="^" + re.escape(msg) + "$"):
        d.frequency_response([1.0], n=n)


def test_order_rule_accepts_alpha_and_beta_above_n_minus_1():
    d = od.Jacobi(alpha=1.001, beta=1.5, N=0, T=1.0)
    assert np.isfinite(d.frequency_response([1.0], n=2)).all()
    assert np.isfinite(od.Jacobi(alpha=-0.5, beta=-0.5, N=0, T=1.0).kernel([0.3])).all()


# ---------------------------------------------------------------------------- kernel ends


@pytest.mark.parametrize(("a", "b", "N"), [(0.0, 0.5, 0), (0.5, 0.0, 0), (0.0, 1.5, 1),
                                          (2.5, 0.0, 2), (0.0, 0.0, 2), (0.0, 3.0, 1)])
def test_kernel_at_the_window_ends_and_outside(a, b, N):
    # _wd 67 (2 * b instead of 2 ** b), 70 (2 ** b at both ends), 10 (u < 2: lags before 0)
    T = 0.8
    d = od.Jacobi(alpha=a, beta=b, N=N, T=T)
    g = _kernel(a, b, N, T)
    k = d.kernel([0.0, T, 0.3 * T, -0.25 * T, -0.6 * T, 1.3 * T])
    for i, t in enumerate((0.0, T, 0.3 * T)):
        ref = g(t)
        if (t == 0.0 and a > 0) or (t == T and b > 0):
            ref = 0.0
        assert k[i] == pytest.approx(ref, rel=1e-10, abs=1e-12)
    assert list(k[3:]) == [0.0, 0.0, 0.0]


def test_kernel_singular_end_is_plus_infinity():
    # alpha < 0: g ~ A t^alpha with A > 0 at lag 0 (N = 0), B (T-t)^beta at lag T
    d = od.Jacobi(alpha=-0.5, beta=-0.25, N=0, T=1.0)
    assert list(d.kernel([0.0, 1.0])) == [math.inf, math.inf]


# ---------------------------------------------------------------------------- amplitudes


@pytest.mark.parametrize("theta", [-0.5, 0.5, "min-delay"])
def test_asymptote_coefficient_of_equal_exponents_is_the_larger_end(theta):
    # asymptote_coefficient 2 (alpha <= beta returns a0 for alpha == beta)
    d = od.Jacobi(alpha=2, beta=2, N=1, T=1.0, theta=theta)
    a0, aT = _endpoint_amplitudes(2.0, 2.0, 1, theta)
    assert d.endpoint_coefficients() == pytest.approx((a0, aT), rel=1e-10)
    assert d.asymptote_coefficient() == pytest.approx(max(a0, aT), rel=1e-10)
    assert d.cutoff == pytest.approx(max(a0, aT) ** (1 / 3), rel=1e-10)


@pytest.mark.parametrize(("a", "b", "N", "theta"), [
    (1.5, 2.5, 2, "min-delay"), (3.0, 1.0, 3, 0.3), (2.0, 2.0, 2, "delay-free"),
    (0.5, -0.5, 3, -0.4),
])
def test_endpoint_coefficients_of_higher_degrees(a, b, N, theta):
    # endpoint_coefficients: P_m(+-1) for m >= 2 (the terms lgamma(m + 1) vanish for m <= 1)
    d = od.Jacobi(alpha=a, beta=b, N=N, T=1.0, theta=theta)
    assert d.endpoint_coefficients() == pytest.approx(_endpoint_amplitudes(a, b, N, theta),
                                                      rel=1e-10)


def _x(a):  # log of the N = 0, alpha = beta amplitude before |s|: (2a+1) ln 2 + lgamma(a+1)
    return (2 * a + 1) * math.log(2) + math.lgamma(a + 1)


def test_endpoint_amplitude_overflowing_just_past_exp_range_is_inf():
    # endpoint_coefficients 59 (no guard), 64 (guard at 710): exp(709.9) overflows math.exp,
    # the amplitude itself is above the float range
    a = optimize.brentq(lambda s: _x(s) - 709.9, 100.0, 200.0)
    d = od.Jacobi(alpha=a, beta=a, N=0, T=1.0)
    la0, laT = _log_amplitudes_mp(a, a, 0, d.theta)
    assert la0 > math.log(sys.float_info.max)
    assert d.endpoint_coefficients() == (math.inf, math.inf)
    assert d.cutoff == pytest.approx(math.exp(la0 / (a + 1)), rel=1e-12)


@pytest.mark.parametrize(("a", "b", "N", "theta"), [
    (300.0, 350.0, 0, "min-delay"), (350.0, 300.0, 0, "min-delay"),
    (300.0, 300.0, 0, "min-delay"), (300.0, 340.0, 1, "min-delay"),
    (340.0, 300.0, 1, 0.5), (300.0, 300.0, 2, 0.3), (300.0, 300.0, 2, -0.3),
    (320.0, 300.0, 3, "delay-free"), (300.0, 320.0, 2, -0.9),
    # very unequal exponents: the sums s1, s-1 are below 1 (their logs negative)
    (300.0, 500.0, 0, "min-delay"), (500.0, 300.0, 0, "min-delay"), (300.0, 500.0, 1, 0.2),
    (500.0, 300.0, 1, -0.2),
])
def test_cutoff_of_overflowing_amplitudes_from_logs(a, b, N, theta):
    # _log_endpoint_coefficients (85 "no tests" mutants) through cutoff's overflow branch:
    # cutoff = q^(1/mu) / T, q the amplitude of the end with the smaller exponent (the larger
    # if equal), in mpmath
    T = 0.01
    d = od.Jacobi(alpha=a, beta=b, N=N, T=T, theta=theta)
    assert math.isinf(d.asymptote_coefficient())
    la0, laT = _log_amplitudes_mp(a, b, N, d.theta)
    lq = la0 if a < b else laT if a > b else max(la0, laT)
    mu = 1 + min(a, b)
    assert d.cutoff == pytest.approx(math.exp(lq / mu) / T, rel=1e-11)


# ---------------------------------------------------------------------------- primitives


@pytest.mark.parametrize(("a", "b", "N"), [(1.5, 2.5, 3), (0.5, 1.0, 2), (2.0, 0.5, 1),
                                          (3.0, 3.0, 3)])
def test_kernel_primitive_2_against_quadrature(a, b, N):
    # _primitive2 65 (pw * p), 132-135 (u for m >= 2), 178 (8m/(m-1), equal at m = 2),
    # 193 (a - 2), 10 and 16 (x not clipped at 1 beyond the window)
    T = 0.7
    d = od.Jacobi(alpha=a, beta=b, N=N, T=T)
    g = _kernel(a, b, N, T)
    t = np.array([0.1, 0.35, 0.6, 1.0, 1.5]) * T
    got = d.kernel_primitive(t, k=2)
    ref = [_G2(g, float(s), T) for s in t]
    np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-12 * T)
    # beyond T: G_2(T) + t - T, with G_2(T) = T - delay (the first moment is the delay)
    assert got[-1] == pytest.approx(T - d.delay + 0.5 * T, rel=1e-10)
    # _primitive2 10, 16 (x not clipped at 1): lags beyond T only, G_2(T) is not on the grid
    beyond = d.kernel_primitive(np.array([1.5, 1.2]) * T, k=2)
    np.testing.assert_allclose(beyond, T - d.delay + np.array([0.5, 0.2]) * T, rtol=1e-10)


def test_step_response_and_primitive_work_under_floating_point_traps():
    # _step_response 45, 47; _primitive2 47, 106, 139, 141: the weights underflow for lags
    # near 0 with large exponents; the results are still the values (0 there)
    a, b, N, T = 50.0, 40.0, 3, 1.0
    d = od.Jacobi(alpha=a, beta=b, N=N, T=T)
    t = np.array([1e-10, 0.3, 0.5, 1.0 - 1e-10])
    with np.errstate(all="raise"):
        h = d.step_response(t)
        g2 = d.kernel_primitive(t, k=2)
    g = _kernel(a, b, N, T)
    href = [integrate.quad(g, 0.0, s, limit=200, epsabs=1e-13)[0] for s in t[1:3]]
    np.testing.assert_allclose(h[1:3], href, rtol=1e-8, atol=1e-12)
    assert h[0] == pytest.approx(0.0, abs=1e-300) and h[3] == pytest.approx(1.0, abs=1e-9)
    np.testing.assert_allclose(g2[1:3], [_G2(g, s, T) for s in t[1:3]], rtol=1e-8, atol=1e-12)
    assert g2[0] == pytest.approx(0.0, abs=1e-300)


@given(a=st.floats(-0.9, 6.0), b=st.floats(-0.9, 6.0), N=st.integers(0, 3),
       x=st.floats(0.02, 0.98))
def test_step_response_against_quadrature(a, b, N, x):
    T = 2.0
    d = od.Jacobi(alpha=a, beta=b, N=N, T=T)
    th = _theta(a, b, N)
    c = [special.eval_jacobi(m, a, b, th) / _h(m, a, b) for m in range(N + 1)]

    def f(t):  # g(t) = f(t) t^a: the end singularity at lag 0 goes to quad's weight
        u = 1.0 - 2.0 * t / T
        s = sum(cm * special.eval_jacobi(m, a, b, u) for m, cm in enumerate(c))
        return 2.0 / T * (2.0 / T) ** a * (2.0 * (T - t) / T) ** b * s

    ref = integrate.quad(f, 0.0, x * T, weight="alg", wvar=(a, 0.0), epsabs=1e-13,
                         epsrel=1e-11)[0]
    # int |g| <= sqrt(h_0) ||S||_w = sqrt(h_0 sum c_m^2 h_m) (Cauchy-Schwarz)
    scale = math.sqrt(_h(0, a, b) * sum(cm**2 * _h(m, a, b) for m, cm in enumerate(c)))
    assert d.step_response([x * T])[0] == pytest.approx(ref, abs=1e-9 * scale)


# ---------------------------------------------------------------------------- FIR window


def test_fir_window_of_a_non_finite_count_names_design_T_ts_and_span():
    # _fir_window 3-6 (the arguments of the message)
    d = od.Jacobi(alpha=2, beta=2, N=0, T=1e300)
    msg = (f"the FIR window of {d!r} (T=1e+300 s) at ts=1e-300 s spans 1e+300 s = inf "
           "samples, not a finite count: shorten the window (a smaller T, i.e. a higher "
           "cutoff) or sample more slowly (decimate to a larger ts)")
    with pytest.raises(WindowTooLongError, match="^" + re.escape(msg) + "$"):
        d.fir_window(1e-300, order=0)


def test_fir_window_counts_windows_longer_than_max_taps():
    # _fir_window 12 (limit=None dropped: MAX_TAPS would apply to a mere count)
    ts = 1e-3
    d = od.Jacobi(alpha=2, beta=2, N=0, T=(MAX_TAPS + 10) * ts)
    realised, cells = d.fir_window(ts, order=0)
    assert cells == MAX_TAPS + 10


def test_fir_window_of_one_sample():
    # _fir_window 14, 15 (L <= 1, L < 2): one cell is a window; Legendre N = 0 has cutoff 1/T
    d = od.Jacobi(alpha=0, beta=0, N=0, T=1e-3)
    realised, cells = d.fir_window(1e-3, order=0)
    assert cells == 1 and realised == d


def test_fir_window_shorter_than_half_a_sample():
    # _fir_window 16-19: the Nyquist check of the design itself (Legendre: cutoff 1/T = 5000
    # rad/s > pi/ts)
    d = od.Jacobi(alpha=0, beta=0, N=0, T=2e-4)
    with pytest.raises(CutoffAboveNyquistError, match=re.escape(repr(d))):
        d.fir_window(1e-3, order=0)
    # _fir_window 20-22: Chebyshev T (alpha = beta = -1/2): q = Gamma(1/2) / B(1/2, 1/2) =
    # 1/sqrt(pi), mu = 1/2, cutoff = 1/(pi T) = 796 rad/s < pi/ts: the window message
    d = od.Jacobi.chebyshev(1, T=4e-4)
    assert d.cutoff == pytest.approx(1 / (math.pi * 4e-4), rel=1e-12)
    msg = ("T=0.0004 is shorter than half a sample of ts=0.001; the window needs at least one "
           "sample")
    with pytest.raises(ValueError, match="^" + re.escape(msg) + "$"):
        d.fir_window(1e-3, order=0)


def test_fir_window_rounds_an_off_grid_window_and_keeps_an_on_grid_one():
    # _fir_window 24 (inverted test), 31 (L / ts), 32 (rel_tol ~1), 39, 42 (L / ts)
    ts = 1e-3
    d = od.Jacobi(alpha=2, beta=2, N=0, T=1.04e-2)
    msg = (f"T=0.0104 is not a whole number of samples of ts=0.001; the window was rounded to "
           f"T={10 * ts!r} (10 samples). Pass ts to from_cutoff (or a T that is a multiple of "
           "ts) to design on the sample grid.")
    with pytest.warns(od.WindowRoundingWarning, match="^" + re.escape(msg) + "$"):
        realised, cells = d.fir_window(ts, order=0)
    assert cells == 10 and realised.T == 10 * ts
    d = od.Jacobi(alpha=3, beta=3, N=1, T=3.6e-3)  # 18 samples of 0.2 ms, 18 * 2e-4 != 3.6e-3
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        realised, cells = d.fir_window(2e-4, order=1)
    assert cells == 18 and realised is d


# ---------------------------------------------------------------------------- to_recursive


def test_to_recursive_defaults_and_pass_through():
    # to_recursive 1 (input_bits 17), 19, 20, 22, 28-31 (arguments dropped or None)
    d = od.Jacobi(alpha=3, beta=3, N=1, T=3.4e-3)
    f = d.to_recursive(2e-4, order=1)
    assert (f.input_bits, f.lsb, f.state_bits, f.method, f.normalize) == (
        16, None, 64, "midpoint", "poly")
    kw = dict(input_bits=12, lsb=1e-3, state_bits=None, method="zoh", normalize="moment")
    f = d.to_recursive(2e-4, order=1, **kw)
    r = design_recursive(d, 2e-4, 1, **kw)
    assert (f.input_bits, f.lsb, f.state_bits, f.method, f.normalize) == (
        12, 1e-3, None, "zoh", "moment")
    assert f.integer_taps == r.integer_taps and f.scale == r.scale
    f = d.to_recursive(2e-4, order=1, state_bits=32, normalize=None)
    assert f.state_bits == 32 and f.normalize is None


def test_to_recursive_without_order_warns_naming_itself():
    # to_recursive 9, 12, 13
    msg = ("to_recursive(): pass order= explicitly: order=0 is the smoother, order=1 the first "
           "derivative; the default will be removed")
    with pytest.warns(DeprecationWarning, match="^" + re.escape(msg) + "$"):
        f = od.Jacobi(alpha=3, beta=3, N=1, T=3.4e-3).to_recursive(2e-4)
    assert f.order == 0


def _envelopes_mp(a, b, w, n, T):
    """|A - B| and A + B, A = a0 |w|^n / (wT)^(a+1), N = 0 amplitudes, in mpmath (floats)."""
    mpmath.mp.dps = 40
    a, b, w, T = mpmath.mpf(a), mpmath.mpf(b), mpmath.mpf(w), mpmath.mpf(T)
    B = mpmath.beta(a + 1, b + 1)
    A = mpmath.gamma(a + 1) / B * w**n / (w * T) ** (a + 1)
    Bt = mpmath.gamma(b + 1) / B * w**n / (w * T) ** (b + 1)
    return float(abs(A - Bt)), float(A + Bt)


@pytest.mark.parametrize(("a", "b"), [(60.0, 61.0), (60.0, 60.0), (2.0, 3.5)])
def test_envelopes_at_w_zero_and_far_out_without_warnings(a, b):
    # bug found by the envelope tests: for n >= 1 the value at w = 0 was nan (0 * inf, with a
    # RuntimeWarning) instead of the documented inf, and (w T)^(alpha+1) overflowed ("overflow
    # encountered in power") for alpha in the tens; now the envelopes are formed in logs
    T = 0.5
    d = od.Jacobi(alpha=a, beta=b, N=0, T=T)
    w = np.array([0.0, 1e-200, 3.0, 100.0, 1e6, 1e300])
    for n in (0, 1, 2):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            with np.errstate(all="raise"):
                lo, up = d.envelopes(w, n)
        assert lo[0] == math.inf and up[0] == math.inf
        for i in range(1, len(w)):
            rlo, rup = _envelopes_mp(a, b, w[i], n, T)
            assert up[i] == pytest.approx(rup, rel=1e-12, abs=0.0)
            assert lo[i] == pytest.approx(rlo, rel=1e-12, abs=0.0)
