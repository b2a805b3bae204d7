"""Hermite differentiator facts the mutation audit of ``families/hermite.py`` found untested
(docs/mutation.md, the hermite.py section).

Every reference is computed independently of the package's internals: the kernel
``g(t) = e^{-u^2} P(u) / T`` (``u = (mu - t) / T``) with ``P = sum_m H_m(theta) H_m /
(sqrt(pi) 2^m m!)`` built as a ``numpy.polynomial.hermite.Hermite`` series and its lag
derivatives by the product rule on polynomials (``d/du [e^{-u^2} Q] = e^{-u^2} (Q' - 2 u Q)``;
the package uses ``H_{m+l}``); the evaluation point as the largest root of ``H_{N+1}`` from
``hermroots``; the frequency response, group delay and step response by ``scipy.integrate.quad``
of the kernel; the N = 0 cutoff by the Gaussian fact ``|G| = exp(-(w T)^2 / 4)``; the FIR
window by the distribution function (3.9) of ``|g^(order)|`` integrated with ``quad``.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.polynomial import hermite as H
from numpy.polynomial import polynomial as P
from scipy import integrate, optimize, special

import orthodiff as od
from orthodiff._validation import CutoffAboveNyquistError

# ---------------------------------------------------------------------------- references


def theta_ref(N, theta="min-delay"):
    if N == 0 or theta == "min-delay":
        return float(np.max(H.hermroots([0.0] * (N + 1) + [1.0])))
    return float(theta)


def poly_ref(N, theta):
    """Power-basis coefficients of ``P(u) = sum_m H_m(theta) H_m(u) / (sqrt(pi) 2^m m!)``."""
    c = [special.eval_hermite(m, theta) / (math.sqrt(math.pi) * 2**m * math.factorial(m))
         for m in range(N + 1)]
    return H.herm2poly(c)


def kernel_ref(N, T, mu, theta, n=0):
    """``t -> d^n g / dt^n`` by the product rule on ``e^{-u^2} Q(u)``, ``du/dt = -1/T``."""
    q = poly_ref(N, theta)
    for _ in range(n):
        q = P.polysub(P.polyder(q), P.polymulx(2.0 * np.asarray(q)))

    def f(t):
        u = (mu - np.asarray(t, dtype=float)) / T
        return (-1.0 / T) ** n / T * np.exp(-(u**2)) * P.polyval(u, q)

    return f


def response_ref(g, mu, T, w, moment=0):
    """``int t^moment g(t) e^{-i w t} dt`` by quad over ``mu +- 14 T``."""
    a, b = mu - 14 * T, mu + 14 * T
    re = integrate.quad(lambda t: t**moment * g(t) * math.cos(w * t), a, b, limit=400,
                        epsabs=1e-11, epsrel=1e-11)[0]
    im = integrate.quad(lambda t: -(t**moment) * g(t) * math.sin(w * t), a, b, limit=400,
                        epsabs=1e-11, epsrel=1e-11)[0]
    return complex(re, im)


def window_ref(N, T, mu, theta, order, tol):
    """Lags where the distribution function of ``|g^(order)|`` reaches tol and 1 - tol."""
    gk = kernel_ref(N, T, mu, theta, order)
    a, b = mu - 14 * T, mu + 14 * T
    q = poly_ref(N, theta)
    for _ in range(order):
        q = P.polysub(P.polyder(q), P.polymulx(2.0 * np.asarray(q)))
    roots = P.polyroots(q) if len(q) > 1 else np.array([])
    pts = sorted(mu - T * r.real for r in roots if abs(r.imag) < 1e-9)
    pts = [p for p in pts if a < p < b]
    total = integrate.quad(lambda t: abs(gk(t)), a, b, points=pts or None, limit=400,
                           epsabs=1e-14, epsrel=1e-12)[0]

    def F(x):
        return integrate.quad(lambda t: abs(gk(t)), a, x, limit=400, epsabs=1e-14,
                              epsrel=1e-12)[0] / total

    start = optimize.brentq(lambda x: F(x) - tol, a, mu, xtol=1e-12 * T)
    end = optimize.brentq(lambda x: F(x) - (1 - tol), mu, b, xtol=1e-12 * T)
    return start, end


DESIGNS = [  # N, T, mu, theta
    (0, 1e-3, 12e-3, "min-delay"),
    (1, 0.91e-3, 30e-3, "min-delay"),
    (2, 2.0, 25.0, 0.4),
    (3, 0.5, 8.0, "min-delay"),
]


# ---------------------------------------------------------------------------- kernel


@pytest.mark.parametrize("N, T, mu, theta", DESIGNS)
@pytest.mark.parametrize("n", [0, 1, 2, 3])
def test_kernel_derivatives_match_the_product_rule_reference(N, T, mu, theta, n):
    d = od.Hermite(N=N, T=T, mu=mu, theta=theta)
    th = theta_ref(N, theta)
    assert d.theta == pytest.approx(th, rel=1e-12, abs=1e-14)
    ref = kernel_ref(N, T, mu, th, n)
    t = mu + T * np.array([-4.0, -1.3, -0.2, 0.0, 0.7, 1.9, 3.5])
    got = d.kernel_derivative(t, n)
    scale = np.max(np.abs(ref(mu + T * np.linspace(-5, 5, 201))))
    np.testing.assert_allclose(got, ref(t), rtol=1e-10, atol=1e-12 * scale)


@pytest.mark.parametrize("N, T, mu, theta", DESIGNS)
@pytest.mark.parametrize("order", [0, 1, 2])
def test_kernel_at_the_fir_window_ends_matches_the_reference(N, T, mu, theta, order):
    d = od.Hermite(N=N, T=T, mu=mu, theta=theta)
    ts = T / 7.3
    realised, cells = d.fir_window(ts, order=order)
    ref = kernel_ref(realised.N, realised.T, realised.mu, realised.theta, order)
    t = np.array([0.0, cells * ts, 0.5 * cells * ts])
    np.testing.assert_allclose(realised.kernel_derivative(t, order), ref(t), rtol=1e-9,
                               atol=1e-14 / T ** (order + 1))


@settings(max_examples=30, deadline=None)
@given(N=st.integers(0, 4), T=st.floats(1e-4, 1e3), shift=st.floats(-3.0, 3.0),
       theta=st.floats(-1.5, 1.5))
def test_kernel_matches_the_reference_over_scales(N, T, shift, theta):
    mu = 12 * T
    d = od.Hermite(N=N, T=T, mu=mu, theta=theta if N else "min-delay")
    ref = kernel_ref(N, T, mu, theta_ref(N, theta if N else "min-delay"))
    t = np.array([mu + shift * T])
    scale = np.max(np.abs(ref(mu + T * np.linspace(-5, 5, 201))))
    np.testing.assert_allclose(d.kernel(t), ref(t), rtol=1e-9, atol=1e-12 * scale)


# ---------------------------------------------------------------------------- spectra


@pytest.mark.parametrize("N, T, mu, theta", DESIGNS[1:])
def test_frequency_response_and_group_delay_match_quadrature(N, T, mu, theta):
    d = od.Hermite(N=N, T=T, mu=mu, theta=theta)
    g = kernel_ref(N, T, mu, d.theta)
    for x in (0.0, 0.6, 1.7, 3.1):
        w = x / T
        G = response_ref(g, mu, T, w)
        assert abs(d.frequency_response([w])[0] - G) < 1e-9 * max(1.0, abs(G))
        tg = response_ref(g, mu, T, w, moment=1)
        assert d.group_delay([w])[0] == pytest.approx((tg / G).real, rel=1e-8, abs=1e-9 * T)


def test_cutoff_of_n0_is_the_gaussian_minus_3db_point():
    # |G| = exp(-(w T)^2 / 4) = 10^(-3/20)  ->  w T = sqrt(0.6 ln 10)
    for T in (1e-3, 0.37, 5.0):
        d = od.Hermite(N=0, T=T, mu=12 * T)
        assert d.cutoff == pytest.approx(math.sqrt(0.6 * math.log(10)) / T, rel=1e-12)


@pytest.mark.parametrize("N, T, mu, theta", DESIGNS[1:] + [(2, 1.0, 12.0, "delay-free")])
def test_cutoff_is_the_lowest_minus_3db_frequency_by_quadrature(N, T, mu, theta):
    d = od.Hermite(N=N, T=T, mu=mu, theta=theta)
    g = kernel_ref(N, T, mu, d.theta)
    level = 10 ** (-3 / 20)
    wc = d.cutoff
    assert abs(response_ref(g, mu, T, wc)) == pytest.approx(level, rel=1e-8)
    below = np.linspace(0.0, wc, 60)[:-1]
    assert all(abs(response_ref(g, mu, T, w)) > level for w in below)


@pytest.mark.parametrize("N, T, mu, theta", DESIGNS)
def test_step_response_is_the_integral_of_the_kernel(N, T, mu, theta):
    d = od.Hermite(N=N, T=T, mu=mu, theta=theta)
    g = kernel_ref(N, T, mu, d.theta)
    t = mu + T * np.array([-3.0, -0.4, 0.0, 0.9, 2.5, 6.0])
    ref = [integrate.quad(g, 0.0, x, limit=400, epsabs=1e-14)[0] for x in t]
    np.testing.assert_allclose(d.step_response(t), ref, rtol=1e-9, atol=1e-12)


def test_no_asymptote_and_an_infinite_stopband_exponent():
    d = od.Hermite(N=1, T=1.0, mu=12.0)
    assert d.stopband_exponent == math.inf
    assert d.support == (-math.inf, math.inf)
    with pytest.raises(ValueError, match=r"^Hermite has a Gaussian stop band, no power-law "
                       r"asymptote or low-pass approximation \(section 3\.1\.1 uses the -3 dB "
                       r"cutoff only\)$"):
        d.asymptote_coefficient()


# ---------------------------------------------------------------------------- parameters


@pytest.mark.parametrize("kw, msg", [
    (dict(N=1, T=0.0, mu=1.0), r"^T=0\.0 must be > 0"),
    (dict(N=1, T=-1e-3, mu=1.0), r"^T=-0\.001 must be > 0"),
    (dict(N=1, T=1.0, mu=0.0), r"^mu=0\.0 must be > 0"),
    (dict(N=1, T=1.0, mu=-2.0), r"^mu=-2\.0 must be > 0"),
    (dict(N=-1, T=1.0, mu=1.0), r"^N=-1 must be an integer >= 0"),
])
def test_bad_parameters_are_refused_naming_the_parameter(kw, msg):
    with pytest.raises(ValueError, match=msg):
        od.Hermite(**kw)


@pytest.mark.parametrize("T, N, order", [(1e-3, 0, 0), (1e-3, 1, 1), (2.5, 3, 2), (0.1, 0, 4)])
def test_default_mu_is_the_documented_formula(T, N, order):
    assert od.Hermite.default_mu(T, N=N, order=order) == pytest.approx(
        (math.sqrt(2 * (N + order) + 1) + 9) * T, rel=1e-15)


def test_default_mu_defaults_and_messages():
    assert od.Hermite.default_mu(2.0) == pytest.approx(10 * 2.0, rel=1e-15)
    assert od.Hermite.default_mu(2.0, 4) == pytest.approx((3 + 9) * 2.0, rel=1e-15)
    for kw, msg in [(dict(T=0.0), r"^T=0\.0 must be > 0"),
                    (dict(T=1.0, N=-1), r"^N=-1 must be an integer >= 0"),
                    (dict(T=1.0, order=-1), r"^order=-1 must be an integer >= 0")]:
        with pytest.raises(ValueError, match=msg):
            od.Hermite.default_mu(**kw)


def test_params_report_the_theta_as_requested():
    assert od.Hermite(N=2, T=1.0, mu=12.0, theta=0.4).params() == dict(
        N=2, T=1.0, mu=12.0, theta=0.4)
    assert od.Hermite(N=2, T=1.0, mu=12.0).params()["theta"] == "min-delay"
    assert od.Hermite(N=2, T=1.0, mu=12.0, theta="delay-free").params()["theta"] == "delay-free"


# ---------------------------------------------------------------------------- from_cutoff


def test_from_cutoff_defaults_to_n0_min_delay_and_the_gaussian_scale():
    d = od.Hermite.from_cutoff(1000.0, mu=2e-2)
    assert (d.N, d.mu, d.theta_mode, d.theta) == (0, 2e-2, "min-delay", 0.0)
    assert d.T == pytest.approx(math.sqrt(0.6 * math.log(10)) / 1000.0, rel=1e-12)


@pytest.mark.parametrize("N, theta", [(1, "min-delay"), (3, "min-delay"), (2, 0.4)])
def test_from_cutoff_passes_n_mu_theta_through(N, theta):
    d = od.Hermite.from_cutoff(500.0, N=N, mu=0.1, theta=theta)
    assert (d.N, d.mu) == (N, 0.1)
    assert d.theta == pytest.approx(theta_ref(N, theta), rel=1e-12)
    # the -3 dB point of the quadrature response of the returned design is the request
    g = kernel_ref(N, d.T, d.mu, d.theta)
    assert abs(response_ref(g, d.mu, d.T, 500.0)) == pytest.approx(10 ** (-3 / 20), rel=1e-8)


def test_from_cutoff_delay_free_solves_for_t():
    d = od.Hermite.from_cutoff(800.0, N=2, mu=3e-2, theta="delay-free")
    assert d.theta_mode == "delay-free" and d.mu == 3e-2
    assert d.theta == pytest.approx(d.mu / d.T, rel=1e-12)
    assert d.delay == pytest.approx(0.0, abs=1e-15)
    g = kernel_ref(2, d.T, d.mu, d.theta)
    assert abs(response_ref(g, d.mu, d.T, 800.0)) == pytest.approx(10 ** (-3 / 20), rel=1e-7)


def test_from_cutoff_checks_cutoff_and_ts():
    with pytest.raises(ValueError, match=r"^cutoff=-1\.0 must be > 0"):
        od.Hermite.from_cutoff(-1.0, mu=1.0)
    with pytest.raises(ValueError, match=r"^ts=0\.0 must be > 0"):
        od.Hermite.from_cutoff(1.0, mu=1.0, ts=0.0)
    with pytest.raises(CutoffAboveNyquistError, match=r"ts=0\.001"):
        od.Hermite.from_cutoff(1e4, mu=1.0, ts=1e-3)
    # below Nyquist ts is accepted and T is not rounded to it
    a = od.Hermite.from_cutoff(1e3, N=1, mu=1.0, ts=1e-3)
    assert a == od.Hermite.from_cutoff(1e3, N=1, mu=1.0)


# ---------------------------------------------------------------------------- fir_window


@pytest.mark.parametrize("N, T, mu, theta", DESIGNS)
@pytest.mark.parametrize("order", [0, 1, 2])
def test_fir_window_matches_the_distribution_function(N, T, mu, theta, order):
    tol = 1e-4
    d = od.Hermite(N=N, T=T, mu=mu, theta=theta)
    start, end = window_ref(N, T, mu, d.theta, order, tol)
    # a sampling period that puts the window in the middle of a cell: the count is decided
    cells_ref = 23
    ts = (end - start) / (cells_ref - 0.5)
    realised, cells = d.fir_window(ts, order=order, tol=tol)
    assert cells == cells_ref
    assert realised.mu == pytest.approx(mu - start, abs=2e-5 * T)
    assert (realised.N, realised.T, realised.theta) == (d.N, d.T, d.theta)


def test_fir_window_too_small_mu_names_mu_tol_and_the_mu_to_choose():
    d = od.Hermite(N=1, T=1.0, mu=2.0)
    start, _ = window_ref(1, 1.0, 2.0, d.theta, 1, 1e-4)
    with pytest.raises(ValueError, match=r"^mu=2\.0 is too small: with tol=0\.0001 the kernel "
                       r"starts at lag -1\.1\d* < 0 \(it would need future samples\); choose "
                       r"mu >= 3\.1\d*$") as e:
        d.fir_window(0.1, order=1)
    suggested = float(str(e.value).rsplit(">= ", 1)[1])
    assert suggested == pytest.approx(2.0 - start, abs=2e-5)
    realised, _ = od.Hermite(N=1, T=1.0, mu=suggested + 1e-9).fir_window(0.1, order=1)
    assert realised.mu == pytest.approx(suggested, abs=2e-5)


@pytest.mark.parametrize("N, order", [(1, 0), (2, 1)])
def test_delay_free_fir_window_starts_at_lag_zero_of_the_shifted_design(N, order):
    tol = 1e-4
    d = od.Hermite(N=N, T=1.0, mu=12.0, theta="delay-free")
    ts = 0.05
    realised, cells = d.fir_window(ts, order=order, tol=tol)
    assert realised.theta_mode == "delay-free"
    assert realised.theta == pytest.approx(realised.mu / realised.T, rel=1e-12)
    assert realised.delay == pytest.approx(0.0, abs=1e-12)
    start, end = window_ref(N, 1.0, realised.mu, realised.theta, order, tol)
    assert start == pytest.approx(0.0, abs=2e-5)  # the rule's grid error (T = 1)
    assert cells == math.ceil((end - start) / ts)


@pytest.mark.parametrize("theta, ts", [("min-delay", 1e-7), ("delay-free", 1e-6)])
def test_fir_window_counts_beyond_max_taps_are_returned(theta, ts):
    # fir_window only counts (discretize refuses more than MAX_TAPS = 2**20 taps)
    d = od.Hermite(N=1, T=1.0, mu=30.0, theta=theta)
    realised, cells = d.fir_window(ts, order=1)
    start, end = window_ref(1, 1.0, realised.mu, realised.theta, 1, 1e-4)
    assert cells > 2**20
    assert cells == pytest.approx((end - start) / ts, rel=1e-4)


@pytest.mark.parametrize("theta", ["min-delay", "delay-free"])
def test_fir_window_of_no_finite_count_names_the_design_t_ts_and_the_span(theta):
    d = od.Hermite(N=1, T=1.0, mu=30.0, theta=theta)
    with pytest.raises(ValueError) as e:
        d.fir_window(1e-320, order=1)
    m = re.fullmatch(r"the FIR window of Hermite\(N=1, T=1\.0, mu=(\S+), theta='" + theta
                     + r"'\) \(T=1\.0 s\) at ts=1e-320 s spans (\S+) s = inf samples, not a "
                     r"finite count: shorten the window \(a smaller T, i\.e\. a higher cutoff\) "
                     r"or sample more slowly \(decimate to a larger ts\)", str(e.value))
    assert m, str(e.value)
    mu_r = float(m.group(1))
    th = mu_r if theta == "delay-free" else theta_ref(1)
    start, end = window_ref(1, 1.0, mu_r, th, 1, 1e-4)
    assert start == pytest.approx(0.0, abs=2e-5)
    assert float(m.group(2)) == pytest.approx(end - start, rel=1e-5)


@pytest.mark.parametrize("theta", ["min-delay", "delay-free"])
def test_a_window_shorter_than_one_sample_is_one_cell(theta):
    _, cells = od.Hermite(N=1, T=1.0, mu=12.0, theta=theta).fir_window(100.0, order=0)
    assert cells == 1


def test_parameters_are_stored_as_python_int_and_float():
    d = od.Hermite(N=np.int64(2), T=1, mu=np.float32(12.0))
    assert (type(d.N), type(d.T), type(d.mu)) == (int, float, float)
    assert (d.N, d.T, d.mu) == (2, 1.0, 12.0)


def test_no_floating_point_error_when_underflow_raises():
    d = od.Hermite(N=2, T=1.0, mu=12.0, theta=0.4)
    with np.errstate(under="raise"):
        k = d.kernel_derivative([0.0, 12.0, 60.0], 2)
        G = d.frequency_response([0.0, 60.0, 1e3])
        h = d.step_response([0.0, 12.0, 60.0])
    assert k[2] == 0.0 and G[2] == 0.0 and h[2] == pytest.approx(1.0, abs=1e-15)


def test_step_response_with_a_centre_near_lag_zero():
    # mu = 1.5 T: the e^{-u0^2} terms of (2.45) at lag 0 are not negligible
    d = od.Hermite(N=3, T=1.0, mu=1.5, theta=0.4)
    g = kernel_ref(3, 1.0, 1.5, d.theta)
    t = np.array([0.3, 1.5, 2.7, 5.0])
    ref = [integrate.quad(g, 0.0, x, epsabs=1e-14)[0] for x in t]
    np.testing.assert_allclose(d.step_response(t), ref, rtol=1e-10, atol=1e-13)


def test_from_cutoff_with_a_scale_far_above_mu():
    # fixed theta: cutoff * T is a constant of (N, theta); T = 1000 mu is still a design
    c1 = od.Hermite(N=1, T=1.0, mu=1e-3).cutoff
    d = od.Hermite.from_cutoff(c1 / 2.0, N=1, mu=1e-3)
    assert d.T == pytest.approx(2.0, rel=1e-12) and d.mu == 1e-3


@pytest.mark.parametrize("N, theta", [(1, "delay-free"), (3, "delay-free"), (2, "min-delay"),
                                      (3, 0.4)])
def test_fir_window_of_the_realised_design_is_the_realised_design(N, theta):
    # the realised design already starts at lag 0: windowing it again keeps it (it used to
    # be refused as "mu too small" for a start of -1.5e-10 s, rounding of the shift)
    d = od.Hermite(N=N, T=1.0, mu=12.0, theta=theta)
    r, cells = d.fir_window(1e-3, order=1)
    r2, cells2 = r.fir_window(1e-3, order=1)
    assert r2.mu == pytest.approx(r.mu, abs=1e-9) and cells2 == cells


def test_from_cutoff_delay_free_hits_the_cutoff_to_rounding():
    for N, mu, wc in ((2, 3e-2, 800.0), (1, 1e-2, 1000.0), (3, 0.1, 50.0)):
        d = od.Hermite.from_cutoff(wc, N=N, mu=mu, theta="delay-free")
        assert d.cutoff == pytest.approx(wc, rel=1e-13)


def test_fir_window_count_near_the_float_range_is_returned():
    # span / ts = 6.2e307 is finite (a count); (end + start) / ts would overflow
    d = od.Hermite(N=1, T=1.0, mu=30.0)
    realised, cells = d.fir_window(1e-307, order=1)
    start, end = window_ref(1, 1.0, 30.0, d.theta, 1, 1e-4)
    assert cells == pytest.approx((end - start) / 1e-307, rel=1e-5)


@pytest.mark.parametrize("short", [5e-4, 1e-6])
def test_fir_window_refuses_a_mu_short_by_a_fraction_of_a_sample(short):
    # only rounding (below 1e-6 ts) is forgiven, not part of a sample of future input
    d = od.Hermite(N=1, T=1.0, mu=2.0)
    start, _ = window_ref(1, 1.0, 2.0, d.theta, 1, 1e-4)
    ok, _ = od.Hermite(N=1, T=1.0, mu=2.0 - start + 1e-4).fir_window(1e-3, order=1)
    with pytest.raises(ValueError, match=r"is too small"):
        od.Hermite(N=1, T=1.0, mu=ok.mu - short).fir_window(1e-3, order=1)
