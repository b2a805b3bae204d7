"""IIR Laguerre realisation (thesis 3.2.2): transfer function, thesis coefficients, delays,
exactness, convergence to the FIR filter, error norms, streaming, JSON and C export."""

from __future__ import annotations

import math
import subprocess
import warnings

import needs
import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy import integrate, signal

import orthodiff as od
from orthodiff.discrete import iir
from orthodiff.discrete.iir import (
    AliasingWarning,
    IIRFilter,
    InexactHoldWarning,
    UnstableIIRWarning,
    error_norm_quadrature,
    laguerre_h,
    laguerre_tf,
)

GCC = needs.GCC


def quiet(fn, *a, **k):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", iir.IIRDesignWarning)
        return fn(*a, **k)


# ---------------------------------------------------------------------- continuous model


@pytest.mark.parametrize("alpha,N,theta,n", [(1, 1, 0.7, 1), (3, 2, "min-delay", 2),
                                             (2, 1, "delay-free", 0), (5, 0, "min-delay", 3)])
def test_rational_tf_matches_2_59_and_quadrature(alpha, N, theta, n):
    d = od.Laguerre(alpha=alpha, N=N, T=2e-2, theta=theta)
    num, den = laguerre_tf(d, n)
    w = np.array([0.3, 3.0, 40.0, 700.0])
    H = np.polyval(num, 1j * w) / np.polyval(den, 1j * w)
    # (2.59) as implemented by the core ...
    np.testing.assert_allclose(H, d.frequency_response(w, n), rtol=1e-12)
    # ... and an independent Fourier integral of the kernel derivative (QAWF)
    for wk, hk in zip(w[:2], H[:2]):
        re = integrate.quad(lambda t: d.kernel_derivative(t, n), 0, np.inf, weight="cos",
                            wvar=wk, limit=400)[0]
        im = -integrate.quad(lambda t: d.kernel_derivative(t, n), 0, np.inf, weight="sin",
                             wvar=wk, limit=400)[0]
        assert abs(complex(re, im) - hk) < 1e-7 * max(1.0, abs(hk))


def test_h_coefficients_3_18_equal_the_expanded_numerator():
    d = od.Laguerre(alpha=2, N=3, T=1.0, theta=1.3)
    from numpy.polynomial import polynomial as P
    from scipy.special import eval_genlaguerre

    acc = np.zeros(d.N + 1)
    for m in range(d.N + 1):
        term = P.polymul([0] * m + [eval_genlaguerre(m, 2, 1.3)], P.polypow([1, 1], d.N - m))
        acc[: term.size] += term
    # coefficient of u^(N-m) is h_m
    np.testing.assert_allclose(laguerre_h(d), acc[::-1], rtol=1e-13)


def test_first_derivative_has_gain_plus_i_w_sign_of_3_16_corrected():
    d = od.Laguerre(alpha=1, N=1, T=1e-2, theta=0.4)
    num, den = laguerre_tf(d, 1)
    w = 1e-4
    H = np.polyval(num, 1j * w) / np.polyval(den, 1j * w)
    assert abs(H / (1j * w) - 1) < 1e-5
    # (3.17): numerator s (1 + (3 - theta) s T), the thesis' (3.16) has the opposite sign
    np.testing.assert_allclose(num, [(3 - 0.4) * 1e-2, 1.0, 0.0], rtol=1e-13)


# ---------------------------------------------------------------------- thesis coefficients


@pytest.mark.thesis
@pytest.mark.parametrize("T,ts,theta", [(1e-2, 1e-3, 0.6), (3e-3, 1e-3, 2.2), (0.5, 0.01, 1.0)])
def test_example_3_6_bilinear_coefficients(T, ts, theta):
    d = od.Laguerre(alpha=1, N=1, T=T, theta=theta)
    f = quiet(d.to_iir, ts, order=1, method="bilinear")
    b, a = f.ba
    p = np.array([8 * T**3 + 12 * ts * T**2 + 6 * ts**2 * T + ts**3,
                  -24 * T**3 - 12 * ts * T**2 + 6 * ts**2 * T + 3 * ts**3,
                  24 * T**3 - 12 * ts * T**2 - 6 * ts**2 * T + 3 * ts**3,
                  -8 * T**3 + 12 * ts * T**2 - 6 * ts**2 * T + ts**3])
    q = np.array([-4 * T * ts * theta + 12 * ts * T + 2 * ts**2,
                  4 * T * ts * theta - 12 * ts * T + 2 * ts**2,
                  4 * T * ts * theta - 12 * ts * T - 2 * ts**2,
                  -4 * T * ts * theta + 12 * ts * T - 2 * ts**2])
    np.testing.assert_allclose(a, p / p[0], rtol=1e-12)
    np.testing.assert_allclose(b, q / p[0], rtol=1e-10, atol=1e-14 * np.abs(q).max() / p[0])
    c = f.cost("direct")
    assert (c.multiplications, c.additions, c.coefficients, c.past_inputs, c.past_outputs) == (
        7, 6, 7, 3, 3)
    assert c.operations == 13


@pytest.mark.thesis
def test_section_4_1_3_coefficients_and_costs():
    T, ts = 2.8e-3, 1e-4
    d = od.Laguerre(alpha=5, N=0, T=T)
    fF = d.to_iir(ts, order=1)
    fy = d.to_iir(ts, order=3)
    p0 = 64 * T**6 + 192 * T**5 * ts + 240 * T**4 * ts**2 + 160 * T**3 * ts**3 + \
        60 * T**2 * ts**4 + 12 * T * ts**5 + ts**6
    pn = -np.array([
        -384 * T**6 - 768 * T**5 * ts - 480 * T**4 * ts**2 + 120 * T**2 * ts**4
        + 48 * T * ts**5 + 6 * ts**6,
        960 * T**6 + 960 * T**5 * ts - 240 * T**4 * ts**2 - 480 * T**3 * ts**3
        - 60 * T**2 * ts**4 + 60 * T * ts**5 + 15 * ts**6,
        -1280 * T**6 + 960 * T**4 * ts**2 - 240 * T**2 * ts**4 + 20 * ts**6,
        960 * T**6 - 960 * T**5 * ts - 240 * T**4 * ts**2 + 480 * T**3 * ts**3
        - 60 * T**2 * ts**4 - 60 * T * ts**5 + 15 * ts**6,
        -384 * T**6 + 768 * T**5 * ts - 480 * T**4 * ts**2 + 120 * T**2 * ts**4
        - 48 * T * ts**5 + 6 * ts**6,
        64 * T**6 - 192 * T**5 * ts + 240 * T**4 * ts**2 - 160 * T**3 * ts**3
        + 60 * T**2 * ts**4 - 12 * T * ts**5 + ts**6]) / p0
    # y_k = sum p_n y_{k-n} + ...  <=>  a = [1, -p_1, ..., -p_6]
    for f in (fF, fy):
        np.testing.assert_allclose(f.a[1:], -pn, rtol=1e-11)
    qF = np.array([2, 8, 10, 0, -10, -8, -2]) * ts**5 / p0
    qy = np.array([8, 0, -24, 0, 24, 0, -8]) * ts**3 / p0
    np.testing.assert_allclose(fF.b, qF, rtol=1e-12, atol=0)
    np.testing.assert_allclose(fy.b, qy, rtol=1e-12, atol=0)
    assert fF.b[3] == 0.0 and fy.b[1] == fy.b[3] == fy.b[5] == 0.0  # exact zeros
    cF, cy = fF.cost("direct"), fy.cost("direct")
    assert (cF.multiplications, cF.additions, cF.past_inputs, cF.past_outputs) == (12, 11, 6, 6)
    assert (cy.multiplications, cy.additions, cy.past_inputs, cy.past_outputs) == (10, 9, 6, 6)
    assert cF.operations + cy.operations == 42  # "42 arithmetic operations" for the residual
    # 16 coefficients: the six p_n are shared by both filters
    assert np.array_equal(fF.a, fy.a)
    assert cF.coefficients + cy.coefficients - 6 == 16
    assert cF.past_outputs + cy.past_outputs == 12 and cF.past_inputs + cy.past_inputs == 12
    # the SOS realisation counted in transposed direct form II
    s = fF.cost()
    assert s.past_inputs == 0 and s.past_outputs == 6
    assert s.multiplications == int(np.count_nonzero(fF.sos[:, [0, 1, 2, 4, 5]]))


# ---------------------------------------------------------------------- bad input & warnings


def test_bad_input():
    with pytest.raises(ValueError, match="alpha=2.5.*integer"):
        od.Laguerre(alpha=2.5, N=0, T=1e-2).to_iir(1e-3, order=1)
    with pytest.raises(ValueError, match="alpha.*n-1"):
        od.Laguerre(alpha=1, N=0, T=1e-2).to_iir(1e-3, order=3)
    d = od.Laguerre(alpha=3, N=0, T=1e-2)
    with pytest.raises(ValueError, match="method='tustin'"):
        d.to_iir(1e-3, order=1, method="tustin")
    with pytest.raises(ValueError, match="prewarp.*bilinear"):
        d.to_iir(1e-3, order=1, method="zoh", prewarp=100.0)
    with pytest.raises(ValueError, match="prewarp.*Nyquist"):
        d.to_iir(1e-3, order=1, prewarp=4000.0)
    with pytest.raises(ValueError, match="ts"):
        d.to_iir(-1e-3, order=1)
    f = d.to_iir(1e-3, order=1)
    with pytest.raises(ValueError, match="NaN"):
        f.apply([1.0, np.nan, 2.0])
    with pytest.raises(ValueError, match="initial"):
        f.apply([1.0, 2.0], initial="warm")
    with pytest.raises(ValueError, match="form"):
        f.with_form("lattice")
    with pytest.raises(ValueError, match="axis"):
        f.apply(np.ones((3, 4)), axis=2)
    with pytest.raises(ValueError, match="name"):
        f.to_c("1abc")


def test_warnings_are_specific_categories():
    d = od.Laguerre(alpha=3, N=0, T=1e-2)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        d.to_iir(1e-3, order=1)  # a sound design: no warning at all
    with pytest.warns(UnstableIIRWarning):
        f = quiet_alias(d.to_iir, 2.5e-2, order=1, method="euler")
    assert not f.stable
    with pytest.warns(AliasingWarning):
        d.to_iir(1.2e-2, order=1)
    with pytest.warns(InexactHoldWarning):
        d.to_iir(1e-3, order=2, method="zoh")
    assert issubclass(UnstableIIRWarning, od.OrthodiffWarning)
    assert issubclass(AliasingWarning, iir.IIRDesignWarning)


def quiet_alias(fn, *a, **k):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AliasingWarning)
        return fn(*a, **k)


# ---------------------------------------------------------------------- frequency response


def _mapped_s(w, ts, method, prewarp=None):
    x = np.exp(-1j * w * ts)
    if method == "bilinear":
        K = 2 / ts if prewarp is None else prewarp / math.tan(prewarp * ts / 2)
        return K * (1 - x) / (1 + x)
    if method == "euler":
        return (1 - x) / (ts * x)
    return (1 - x) / ts


@pytest.mark.parametrize("method,prewarp", [("bilinear", None), ("bilinear", 300.0),
                                            ("euler", None), ("backward_diff", None)])
@pytest.mark.parametrize("alpha,N,n", [(1, 1, 1), (4, 2, 2), (6, 1, 0)])
def test_substitution_methods_equal_the_continuous_tf_at_the_mapped_s(method, prewarp, alpha,
                                                                      N, n):
    d = od.Laguerre(alpha=alpha, N=N, T=2e-2)
    ts = 1e-3
    f = quiet(d.to_iir, ts, order=n, method=method, prewarp=prewarp)
    num, den = laguerre_tf(d, n)
    w = np.linspace(1.0, 0.95 * math.pi / ts, 37)
    s = _mapped_s(w, ts, method, prewarp)
    Hc = np.polyval(num, s) / np.polyval(den, s)
    np.testing.assert_allclose(f.frequency_response(w), Hc, rtol=1e-9,
                               atol=1e-12 * np.abs(Hc).max())


@pytest.mark.parametrize("method", ["zoh", "foh"])
def test_hold_methods_equal_scipy_cont2discrete(method):
    d = od.Laguerre(alpha=2, N=1, T=5e-3, theta=0.5)
    ts = 1e-3
    f = d.to_iir(ts, order=1, method=method)
    num, den = laguerre_tf(d, 1)
    bd, ad, _ = signal.cont2discrete((num, den), ts, method=method)
    w = np.linspace(1.0, 0.95 * math.pi / ts, 25)
    _, ref = signal.freqz(bd.ravel(), ad, worN=w * ts)
    np.testing.assert_allclose(f.frequency_response(w), ref, rtol=1e-8)


def test_response_converges_to_the_continuous_one():
    d = od.Laguerre(alpha=4, N=1, T=1e-2)
    w = np.array([1.0, 10.0, 50.0, 150.0])
    errs = []
    for ts in (1e-3, 5e-4, 2.5e-4):
        f = d.to_iir(ts, order=1)
        hd = f.frequency_response(w) * np.exp(1j * w * (f.delay - d.delay))
        errs.append(np.max(np.abs(hd - d.frequency_response(w, 1)) / np.abs(
            d.frequency_response(w, 1))))
    assert errs[-1] < 2e-3
    assert errs[0] / errs[1] > 3.5 and errs[1] / errs[2] > 3.5  # O(ts^2)


@pytest.mark.parametrize("method", iir.METHODS)
@pytest.mark.parametrize("alpha,N,theta,n", [(3, 1, "min-delay", 1), (2, 2, 0.5, 0),
                                             (4, 1, "delay-free", 1)])
def test_low_frequency_phase_agrees_with_the_stored_delay(method, alpha, N, theta, n):
    d = od.Laguerre(alpha=alpha, N=N, T=1e-2, theta=theta)
    ts = 5e-4
    f = d.to_iir(ts, order=n, method=method)
    w = 2e-3 / d.T
    cont = -np.angle(d.frequency_response(np.array([w]), n)[0] / 1j**n) / w
    # the discrete and the continuous phase delay differ by the stored shift
    assert abs((f.low_frequency_delay(w) - cont) - (f.delay - d.delay)) < 1e-3 * ts
    if method == "bilinear":
        assert f.delay == d.delay
    expected = {"bilinear": 0, "euler": -n * ts / 2, "backward_diff": n * ts / 2,
                "zoh": ts / 2, "foh": 0}[method]
    assert math.isclose(f.delay - d.delay, expected, abs_tol=1e-15)


def test_prewarped_delay_and_gain():
    d = od.Laguerre(alpha=3, N=0, T=1e-2)
    ts, w0 = 1e-3, 1500.0
    f = d.to_iir(ts, order=1, prewarp=w0)
    c = (w0 * ts / 2) / math.tan(w0 * ts / 2)
    assert math.isclose(f.delay, c * d.delay, rel_tol=1e-14)
    w = 0.05
    h = f.frequency_response(np.array([w]))[0]
    assert abs(abs(h) / w - c) < 1e-6  # the derivative gain is scaled by c
    assert abs(f.low_frequency_delay(w) - f.delay) < 1e-5 * f.delay


# ---------------------------------------------------------------------- time domain


@settings(max_examples=40, deadline=None)
@example(alpha=3, N=2, n=3, method="bilinear", theta="delay-free", seed=119)  # rounding-bound
@given(alpha=st.integers(1, 6), N=st.integers(0, 2), n=st.integers(0, 3),
       method=st.sampled_from(["bilinear", "euler", "backward_diff"]),
       theta=st.sampled_from(["min-delay", "delay-free"]), seed=st.integers(0, 2**16))
def test_polynomial_exactness_in_steady_state(alpha, N, n, method, theta, seed):
    if n > alpha or (N == 0 and theta == "delay-free"):
        return
    d = od.Laguerre(alpha=alpha, N=N, T=4e-3, theta=theta)
    ts = 2e-4
    f = quiet(d.to_iir, ts, order=n, method=method)
    # exact degree: the continuous degree of exactness, capped by the substitution's accuracy
    cap = n + 1 if (n >= 1 or method != "bilinear") else n + 2
    deg = min(d.degree_of_exactness(n), cap)
    rng = np.random.default_rng(seed)
    c = rng.normal(size=deg + 1)
    k = np.arange(int(80 * d.T / ts) + 400)
    t = k * ts
    tc = t[-1] / 2
    p = np.polynomial.Polynomial(c, domain=[tc - 1, tc + 1], window=[-1, 1])
    x = p(t)
    ref = p.deriv(n)(t - f.delay) if n else p(t - f.delay)
    tail = slice(-200, None)
    scale = np.max(np.abs(ref[tail])) + 1.0
    # The design's exactness, free of float64 rounding: the same sections run in extended
    # precision. In float64 the sections' rounding (their states near poles at z = 1 are far
    # larger than the input) reaches 5e-7 here (seed 3320: 8.7e-7 where the long double run
    # is 3.7e-9 off), 50x the input's rounding through the overall gain, so float64 is checked
    # for what it is: apply runs scipy's sosfilt on these sections.
    ld = signal.sosfilt(f.sos.astype(np.longdouble), x.astype(np.longdouble))
    impulse = np.zeros(t.size)
    impulse[0] = 1.0
    gain = np.sum(np.abs(signal.sosfilt(f.sos, impulse)))
    rounding = 1000 * np.finfo(np.longdouble).eps * gain * np.max(np.abs(x))
    assert np.max(np.abs(ld[tail] - ref[tail])) < 1e-7 * scale + rounding
    np.testing.assert_allclose(f.apply(x), signal.sosfilt(f.sos, x), rtol=1e-12,
                               atol=1e-12 * np.max(np.abs(ld)))


def test_iir_output_converges_to_the_fir_output():
    d = od.Laguerre(alpha=4, N=1, T=1e-2)
    errs = []
    for ts in (1e-3, 5e-4, 2.5e-4):
        t = np.arange(int(1.5 / ts)) * ts
        y = np.sin(23 * t) + 0.5 * np.cos(61 * t + 0.3) + t**2
        fir = d.discretize(ts, order=1, method="trapezoidal", tol=1e-9)
        f = d.to_iir(ts, order=1)
        assert math.isclose(fir.delay, f.delay, rel_tol=1e-12)
        a, b = fir.apply(y), f.apply(y)
        tail = slice(int(0.8 / ts), None)
        errs.append(np.max(np.abs(a[tail] - b[tail])) / np.max(np.abs(a[tail])))
    assert errs[-1] < 2e-4
    assert errs[0] > 3 * errs[1] > 9 * errs[2]


def test_apply_axis_shape_initial_and_nan_policy():
    d = od.Laguerre(alpha=3, N=1, T=1e-2)
    f = d.to_iir(1e-3, order=1)
    rng = np.random.default_rng(1)
    y = rng.normal(size=(3, 200, 2)).cumsum(axis=1)
    out = f.apply(y, axis=1)
    assert out.shape == y.shape
    np.testing.assert_allclose(out[1, :, 0], f.apply(y[1, :, 0]), rtol=0, atol=1e-13)
    # steady start: a constant input gives exactly no derivative from the first sample
    c = np.full(50, 7.25)
    assert np.max(np.abs(f.apply(c, initial="steady"))) < 1e-12
    assert np.max(np.abs(f.apply(c))) > 1.0  # while the rest start has a transient
    g = d.to_iir(1e-3, order=0)
    np.testing.assert_allclose(g.apply(c, initial="steady"), 7.25, rtol=1e-12)
    steady = f.apply(y, axis=1, initial="steady")
    np.testing.assert_allclose(steady[2, :, 1], f.apply(y[2, :, 1], initial="steady"),
                               rtol=0, atol=1e-12)
    yb = y[0, :, 0].copy()
    yb[57] = np.nan
    ob = f.apply(yb, nan_policy="propagate")
    assert np.all(np.isnan(ob[57:])) and np.all(np.isfinite(ob[:57]))
    np.testing.assert_array_equal(ob[:57], f.apply(y[0, :, 0])[:57])


def test_sos_and_direct_forms_agree_for_a_low_order_design_and_sos_is_robust_at_order_14():
    d = od.Laguerre(alpha=2, N=0, T=1e-2)
    f = d.to_iir(1e-3, order=1)
    y = np.sin(np.arange(500) * 3e-2)
    np.testing.assert_allclose(f.with_form("direct").apply(y), f.apply(y), rtol=0, atol=1e-11)
    # abar = 14: the SOS realisation still follows the continuous response at low frequency
    d14 = od.Laguerre(alpha=10, N=3, T=1e-2)
    f14 = d14.to_iir(1e-3, order=3)
    assert f14.filter_order == 14 and f14.n_sections == 7
    w = np.array([2.0, 20.0])
    hc = d14.frequency_response(w, 3)
    err_sos = np.abs(f14.frequency_response(w) * np.exp(1j * w * (f14.delay - d14.delay)) / hc
                     - 1)
    assert np.all(err_sos < 1e-3)


# ---------------------------------------------------------------------- error norm (Fig. 3.10)


def _j_trapezoid(f, d, omega, aligned=True):
    w = np.linspace(0.0, omega, 40001)
    shift = f.delay - d.delay if aligned else 0.0
    hd = f.frequency_response(w) * np.exp(1j * w * shift)
    hc = d.frequency_response(w, f.order)
    return 10 * np.log10(np.trapezoid(np.abs(hd - hc) ** 2, w) / np.trapezoid(np.abs(hc) ** 2,
                                                                              w))


def test_error_norm_against_an_independent_rule():
    d = od.Laguerre(alpha=1, N=1, T=1e-2)
    f = d.to_iir(1e-3, order=1)
    assert abs(f.error_norm() - _j_trapezoid(f, d, math.pi / f.ts)) < 0.01
    with pytest.warns(DeprecationWarning, match="error_norm_of_responses"):
        shift = f.delay - d.delay
        J = error_norm_quadrature(lambda w: f.frequency_response(w) * np.exp(1j * w * shift),
                                  lambda w: d.frequency_response(w, 1), math.pi / f.ts)
    assert abs(f.error_norm() - J) < 1e-6


def _bilinear_laguerre_j_closed_form(ratio, ts=1e-3):
    """Raw J (3.12) of the bilinear Laguerre filter of Example 3.6 without orthodiff.

    Continuous first-derivative response of N = 1, alpha = 1 (theta = 3 - sqrt(3), the smallest
    zero of L_2^(1) = (x^2 - 6x + 6)/2; L_1^(1)(x) = 2 - x):
    G(s) = s [1/(1+sT)^2 + L_1(theta) sT/(1+sT)^3]; the bilinear filter is G at
    s = (2/ts) j tan(w ts / 2); J by adaptive quadrature on [0, pi/ts].
    """
    from scipy.integrate import quad

    T, th = ratio * ts, 3 - math.sqrt(3)

    def G(s):
        u = s * T
        return s * (1 / (1 + u) ** 2 + (2 - th) * u / (1 + u) ** 3)

    num = quad(lambda w: abs(G(2j / ts * math.tan(w * ts / 2)) - G(1j * w)) ** 2, 0,
               math.pi / ts, limit=400)[0]
    den = quad(lambda w: abs(G(1j * w)) ** 2, 0, math.pi / ts, limit=400)[0]
    return 10 * math.log10(num / den)


@pytest.mark.thesis
def test_error_norms_of_the_schemes_fig_3_10():
    """Example 3.6 (N = 1, alpha = 1, first derivative), ts = 1 ms, T/ts = 2..20.

    Raw comparison (the discrete response against the continuous one, no delay correction):
    the thesis' ranking -- bilinear lowest (foh, which the thesis does not show, ties), forward
    difference by far the worst for small T/ts.  With the stored delays aligned (the
    convention of ``error_norm``) zoh's half-sample lag is compensated and zoh comes first.
    """
    d0 = od.Laguerre(alpha=1, N=1, T=1.0)
    raw, aligned = {}, {}
    for ratio in (2, 5, 10, 20):
        d = d0.with_params(T=ratio * 1e-3)
        for m in iir.METHODS:
            f = quiet(d.to_iir, 1e-3, order=1, method=m)
            raw[ratio, m] = _j_trapezoid(f, d, math.pi / f.ts, aligned=False)
            aligned[ratio, m] = f.error_norm()
            assert abs(aligned[ratio, m] - _j_trapezoid(f, d, math.pi / f.ts)) < 0.02
    for ratio in (2, 5, 10, 20):
        others = [raw[ratio, m] for m in ("euler", "backward_diff", "zoh")]
        assert raw[ratio, "bilinear"] < min(others) - 1.0
        assert abs(raw[ratio, "foh"] - raw[ratio, "bilinear"]) < 1.0
        assert aligned[ratio, "zoh"] < aligned[ratio, "bilinear"]
    assert raw[2, "euler"] > max(raw[2, m] for m in iir.METHODS if m != "euler") + 4
    assert raw[2, "euler"] > 0.0  # the error exceeds the signal
    # -18.41 dB: Fig. 3.10 (T/ts = 10) has no printed value; derived independently below
    assert raw[10, "bilinear"] == pytest.approx(_bilinear_laguerre_j_closed_form(10), abs=0.01)
    assert raw[10, "bilinear"] == pytest.approx(-18.41, abs=0.01)
    for m in iir.METHODS:
        assert raw[20, m] < raw[5, m] and aligned[20, m] < aligned[5, m]


# ---------------------------------------------------------------------- streaming


@settings(max_examples=15, deadline=None)
@given(cuts=st.lists(st.integers(0, 300), min_size=0, max_size=6),
       form=st.sampled_from(["sos", "direct"]), initial=st.sampled_from(["zero", "steady"]),
       steps=st.integers(0, 5))
def test_stream_any_chunking_equals_apply(cuts, form, initial, steps):
    d = od.Laguerre(alpha=4, N=1, T=1e-2)
    f = d.to_iir(1e-3, order=2).with_form(form)
    y = np.sin(np.arange(300) * 2e-2) * 3 + 1.5
    ref = f.apply(y, initial=initial)
    s = f.stream(initial=initial)
    pieces = []
    pos = 0
    for c in sorted(cuts):
        pieces.append(s.process(y[pos:c]) if c > pos else np.zeros(0))
        pos = max(pos, c)
    for _ in range(steps):
        if pos < y.size:
            pieces.append(np.array([s.step(y[pos])]))
            pos += 1
    pieces.append(s.process(y[pos:]))
    out = np.concatenate(pieces)
    np.testing.assert_allclose(out, ref, rtol=0, atol=1e-12 * np.max(np.abs(ref)))


def test_stream_nan_reset_and_state():
    f = od.Laguerre(alpha=2, N=0, T=1e-2).to_iir(1e-3, order=1)
    y = np.cos(np.arange(100) * 0.05)
    s = f.stream(nan_policy="propagate")
    a = s.process(y[:40])
    assert math.isnan(s.step(np.inf)) and math.isnan(s.step(1.0))
    assert np.all(np.isnan(s.process(y[:5])))
    s.reset()
    np.testing.assert_allclose(s.process(y), f.apply(y), atol=1e-13)
    yb = y.copy()
    yb[40] = np.nan
    s.reset()
    ob = np.concatenate([s.process(yb[:30]), s.process(yb[30:])])
    np.testing.assert_array_equal(np.isnan(ob), np.isnan(f.apply(yb, nan_policy="propagate")))
    np.testing.assert_allclose(a, ob[:40], atol=1e-13)
    r = f.stream()
    with pytest.raises(ValueError, match="sample 0 of the stream is nan"):
        r.step(np.nan)
    r.reset(x0=2.0)  # steady state of the constant 2
    assert abs(r.step(2.0)) < 1e-12
    assert r.state.shape == (f.n_sections, 2)


# ---------------------------------------------------------------------- export


def test_from_dict_names_the_missing_entry():
    """The round trip itself is in tests/test_contract.py (every realisation and form)."""
    with pytest.raises(ValueError, match="sos"):
        IIRFilter.from_dict({"type": "iir", "b": [1.0], "a": [1.0], "ts": 1.0, "order": 0,
                             "delay": 0.0})


@pytest.mark.needs_gcc
@pytest.mark.parametrize("form", ["sos", "direct"])
def test_c_export_matches_python_sample_by_sample(tmp_path, form):
    d = od.Laguerre(alpha=5, N=0, T=2.8e-3)
    f = d.to_iir(1e-4, order=3).with_form(form)
    name = "lag3"
    src = f.to_c(name)
    assert "double lag3_step(lag3_state *s, double x);" in src["lag3.h"]
    assert "void lag3_init(lag3_state *s);" in src["lag3.h"]
    for k, v in src.items():
        (tmp_path / k).write_text(v)
    rng = np.random.default_rng(3)
    y = np.cumsum(rng.normal(size=3000)) * 1e-2 + 0.7
    (tmp_path / "in.txt").write_text("\n".join(repr(float(v)) for v in y))
    main = r"""
#include <stdio.h>
#include "lag3.h"
int main(int argc, char **argv) {
    lag3_state s; double x; int first = 1; int steady = argc > 1;
    FILE *fp = fopen("in.txt", "r");
    lag3_init(&s);
    while (fscanf(fp, "%lf", &x) == 1) {
        if (first && steady) { lag3_init_steady(&s, x); }
        first = 0;
        printf("%.17g\n", lag3_step(&s, x));
    }
    fclose(fp);
    return 0;
}
"""
    (tmp_path / "main.c").write_text(main)
    exe = tmp_path / "run"
    subprocess.run([GCC, "-std=c99", "-O2", "-Wall", "-Werror", "-o", str(exe), "main.c",
                    "lag3.c"], cwd=tmp_path, check=True, capture_output=True)
    for steady, initial in ((False, "zero"), (True, "steady")):
        args = [str(exe)] + (["s"] if steady else [])
        res = subprocess.run(args, cwd=tmp_path, check=True, capture_output=True, text=True)
        c_out = np.array([float(v) for v in res.stdout.split()])
        py = f.apply(y, initial=initial)
        np.testing.assert_allclose(c_out, py, rtol=0, atol=1e-12 * np.max(np.abs(py)))


@pytest.mark.parametrize("method", ["bilinear", "euler", "backward_diff"])
def test_many_coincident_poles_whose_direct_gain_overflows_still_realise(method):
    # alpha + N + 1 = 63 poles at -1/T: (2/ts + 1/T)^63 is beyond 1e308 while the gain
    # (about 1e-130) is a float64; it is summed in logarithms. A ramp's slope comes out exact
    # in steady state, with no numpy warning on the way.
    d = od.Laguerre(alpha=60, N=2, T=1e-3)
    ts = 1e-5
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        f = quiet(d.to_iir, ts, order=1, method=method)
        out = f.apply(3.0 * np.arange(40_000) * ts + 1.0)
    assert f.stable
    np.testing.assert_allclose(out[-100:], 3.0, rtol=1e-6)


def test_a_gain_beyond_the_float64_range_is_a_value_error_naming_the_poles():
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        with pytest.raises(ValueError, match="172 coincident poles at -1/T and a continuous "
                           "gain of about 10\\^516, beyond the float64 range: use the FIR"):
            od.Laguerre(alpha=171, N=0, T=1e-3).to_iir(1e-4, order=1)
        with pytest.raises(ValueError, match="bilinear IIR realisation with 172 coincident "
                           "poles at ts=0.01 s has a gain of about 10\\^-394"):
            quiet(od.Laguerre(alpha=171, N=0, T=1.0).to_iir, 0.01, order=1)
