"""Continuous-time differentiators: properties over random valid parameters."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import integrate
from strategies import any_family, hermite, jacobi, laguerre

import orthodiff as od

pytestmark = pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")


def integral(d, f, n=0):
    """int f(t) dt over the kernel's support by adaptive quadrature (independent of the
    closed forms in the library).  For Jacobi, f is assumed to carry the end-point factors
    t^(alpha-n) (T-t)^(beta-n) of the order-n kernel, which QUADPACK's algebraic weight
    handles exactly.  Integrates in the scaled time u = (t - start) / T with the integrand
    T^(n+1) f (dimensionless for an order-n kernel), so the tolerances hold at every T."""
    T = d.T
    s = T ** (n + 1)
    if d.family == "jacobi":
        a, b = d.alpha - n, d.beta - n

        def smooth(u):
            u = min(max(u, 1e-12), 1 - 1e-12)  # QAWS may touch the ends
            return s * f(T * u) / (u**a * (1 - u) ** b)

        return integrate.quad(
            smooth, 0.0, 1.0, weight="alg", wvar=(a, b), limit=400, epsabs=1e-13, epsrel=1e-12
        )[0] / T**n
    if d.family == "hermite":
        c = d.mu
        return integrate.quad(lambda u: s * f(c + T * u), -12.0, 12.0, limit=400, epsabs=1e-13,
                              epsrel=1e-12)[0] / T**n
    if d.family == "laguerre":
        top = d.alpha + d.N + 20 + 15 * math.sqrt(d.alpha + d.N + 3)
        return integrate.quad(lambda u: s * f(T * u), 0, top, limit=400, epsabs=1e-13,
                              epsrel=1e-12)[0] / T**n


@given(any_family)
def test_kernel_integrates_to_one(case):
    d, _ = case
    assert integral(d, lambda t: float(d.kernel(t))) == pytest.approx(1.0, abs=1e-8)


@given(st.one_of(jacobi(margin=1.2), laguerre(margin=1.2), hermite()))
def test_kernel_derivative_matches_numerical_differentiation(case):
    d, n = case
    n = max(n, 1)
    lo, hi = d.support
    if d.family == "hermite":
        ts = d.mu + d.T * np.linspace(-2.5, 2.5, 7)
    elif d.family == "laguerre":
        ts = d.T * np.linspace(0.3, 6.0, 7)
    else:
        ts = d.T * np.linspace(0.1, 0.9, 7)
    h = 1e-5 * d.T
    num = (d.kernel_derivative(ts + h, n - 1) - d.kernel_derivative(ts - h, n - 1)) / (2 * h)
    ana = d.kernel_derivative(ts, n)
    span = {"jacobi": np.linspace(0.05, 0.95, 200) * d.T,
            "laguerre": np.linspace(0.1, 10.0, 200) * d.T}.get(
        d.family, d.mu + d.T * np.linspace(-3.0, 3.0, 200) if d.family == "hermite" else None)
    scale = np.max(np.abs(d.kernel_derivative(span, n)))
    assert np.allclose(ana, num, rtol=1e-5, atol=1e-6 * scale)


@given(any_family, st.integers(0, 10_000))
def test_polynomials_up_to_degree_of_exactness_are_exact_at_the_delay(case, seed):
    d, n = case
    deg = d.degree_of_exactness(n)
    rng = np.random.default_rng(seed)
    coef = rng.uniform(-1, 1, deg + 1)
    q = np.polynomial.Polynomial(coef)  # in the scaled time t / T
    p = np.polynomial.Polynomial(coef / d.T ** np.arange(deg + 1))  # p(t) = q(t / T)
    t_now = 0.37 * d.T
    est = integral(d, lambda tau: float(d.kernel_derivative(tau, n)) * p(t_now - tau), n)
    truth = p.deriv(n)(t_now - d.delay) if n else p(t_now - d.delay)
    mag = max(1.0, float(np.sum(np.abs(q.deriv(n).coef))) * (
        1 + abs(t_now / d.T) + abs(d.delay / d.T)) ** deg) / d.T**n
    assert est == pytest.approx(truth, abs=1e-7 * mag)


@given(any_family)
def test_one_degree_more_is_not_exact(case):
    """The degree of exactness is sharp: t^(deg+1) is not reproduced (Corollary 2.2)."""
    d, n = case
    deg = d.degree_of_exactness(n) + 1
    p = np.polynomial.Polynomial([0] * deg + [d.T**-deg])  # (t / T)^deg
    est = integral(d, lambda tau: float(d.kernel_derivative(tau, n)) * p(0.0 - tau), n)
    truth = p.deriv(n)(-d.delay) if n else p(-d.delay)
    assert abs(est - truth) > 1e-6 / d.T**n


@given(any_family, st.sampled_from([0.0, 0.3, 1.0, 3.0, 10.0, 40.0]))
def test_frequency_response_matches_numerical_fourier_integral(case, wT):
    d, n = case
    w = wT / d.T
    re = integral(d, lambda t: float(d.kernel_derivative(t, n)) * math.cos(w * t), n)
    im = -integral(d, lambda t: float(d.kernel_derivative(t, n)) * math.sin(w * t), n)
    ana = complex(d.frequency_response(np.array([w]), n)[0])
    mag = integral(d, lambda t: abs(float(d.kernel_derivative(t, n))), n)
    assert abs(ana - complex(re, im)) <= 1e-7 * max(mag, d.T**-n)


@given(any_family)
def test_frequency_response_low_frequency_gain(case):
    d, n = case
    w = 1e-4 / d.T
    g = d.frequency_response(np.array([w]), n)[0]
    assert g == pytest.approx((1j * w) ** n, rel=1e-3 + 2 * w * abs(d.delay))
    # exact at the delay up to the degree of exactness: G(w) e^(i w delay) = (i w)^n + o(w^n)
    assert g * np.exp(1j * w * d.delay) == pytest.approx((1j * w) ** n, rel=1e-6)


def test_degree_of_exactness_follows_corollary_2_2():
    jac = dict(alpha=2.0, beta=1.5, T=1.0)
    assert od.Jacobi(N=0, **jac).degree_of_exactness(1) == 2  # N = 0: N + 1
    assert od.Jacobi(N=2, **jac).degree_of_exactness(1) == 4  # zero of p_3: N + 1
    assert od.Jacobi(N=2, theta="delay-free", **jac).degree_of_exactness(1) == 3
    assert od.Jacobi(N=2, theta=0.1, **jac).degree_of_exactness(0) == 2
    other_zero = float(np.sort(__import__("scipy").special.roots_jacobi(3, 2.0, 1.5)[0])[0])
    assert od.Jacobi(N=2, theta=other_zero, **jac).degree_of_exactness(2) == 5
    assert od.Laguerre(alpha=1, N=1, T=1, theta="delay-free").degree_of_exactness(1) == 2
    assert od.Hermite(N=3, T=1, mu=5).degree_of_exactness(0) == 4


def test_min_delay_picks_the_zero_with_smallest_delay():
    d = od.Jacobi(alpha=3, beta=3, N=1, T=3.6e-3)
    assert d.theta == pytest.approx(1 / 3)  # zeros of P_2^(3,3) are +-1/3
    assert d.delay == pytest.approx(1.2e-3)
    lag = od.Laguerre(alpha=3, N=1, T=0.6e-3)
    assert lag.theta == pytest.approx(5 - math.sqrt(5))  # L_2^(3): x^2 - 10x + 20
    her = od.Hermite(N=1, T=1e-3, mu=1e-2)
    assert her.theta == pytest.approx(1 / math.sqrt(2))
    assert her.delay == pytest.approx(1e-2 - 1e-3 / math.sqrt(2))


def test_n0_delay_is_the_centre_of_mass():
    """Corollary 2.3: for N = 0 the delay is the zero of p_1, the kernel's mean lag."""
    for d in (
        od.Jacobi(alpha=2.5, beta=0.5, N=0, T=2.0),
        od.Laguerre(alpha=1.5, N=0, T=0.5),
        od.Hermite(N=0, T=0.5, mu=4.0),
    ):
        mean = integral(d, lambda t, d=d: t * float(d.kernel(t)))
        assert d.delay == pytest.approx(mean, rel=1e-8)
    assert od.Jacobi(alpha=2.5, beta=0.5, N=0, T=2.0).delay == pytest.approx(2 * 3.5 / 5)


def test_delay_free_has_zero_delay():
    assert od.Jacobi(alpha=1, beta=2, N=1, T=1, theta="delay-free").delay == 0
    assert od.Laguerre(alpha=1, N=2, T=1, theta="delay-free").delay == 0
    assert od.Hermite(N=1, T=1, mu=5, theta="delay-free").delay == pytest.approx(0, abs=1e-15)


def test_jacobi_symmetry_2_69():
    """g^(beta,alpha)(T/2 + t) = g^(alpha,beta)_{-theta}(T/2 - t)."""
    t = np.linspace(-0.45, 0.45, 19)
    a = od.Jacobi(alpha=1.5, beta=3.0, N=2, T=1.0, theta=0.2)
    b = od.Jacobi(alpha=3.0, beta=1.5, N=2, T=1.0, theta=-0.2)
    assert np.allclose(b.kernel(0.5 + t), a.kernel(0.5 - t), rtol=1e-12, atol=1e-14)


def test_minimal_jacobi_closed_form():
    """g_0 = w(theta_T(t)) / (2^(a+b) T B(a+1, b+1)) (section 2.4.3)."""
    a, b, T = 2.3, 0.7, 0.8
    d = od.Jacobi(alpha=a, beta=b, N=0, T=T)
    t = np.linspace(0.01, 0.79, 9)
    u = 1 - 2 * t / T
    beta_fn = __import__("scipy").special.beta(a + 1, b + 1)
    ref = (1 - u) ** a * (1 + u) ** b / (2 ** (a + b) * T * beta_fn)
    assert np.allclose(d.kernel(t), ref, rtol=1e-12)


def test_named_jacobi_special_cases():
    assert (od.Legendre(N=1, T=1).alpha, od.Legendre(N=1, T=1).beta) == (0.0, 0.0)
    g = od.Gegenbauer(2.0, N=0, T=1)
    assert (g.alpha, g.beta) == (1.5, 1.5)
    kinds = {1: (-0.5, -0.5), 2: (0.5, 0.5), 3: (-0.5, 0.5), 4: (0.5, -0.5)}
    for k, ab in kinds.items():
        c = od.Chebyshev(k, N=1, T=1)
        assert (c.alpha, c.beta) == ab
        assert integral(c, lambda t, c=c: float(c.kernel(t))) == pytest.approx(1, abs=1e-7)
    with pytest.raises(ValueError, match="kind"):
        od.Chebyshev(5, T=1)
    with pytest.raises(ValueError, match="lam"):
        od.Gegenbauer(-0.7, T=1)


@pytest.mark.parametrize("family", ["jacobi", "laguerre", "hermite"])
@pytest.mark.parametrize("N", [0, 1, 3])
def test_from_cutoff_realises_the_cutoff(family, N):
    wc = 2010.6
    d = od.design(family, cutoff=wc, N=N, order=1)
    assert d.cutoff == pytest.approx(wc, rel=1e-10)
    # the definition, on the spectrum of the returned design (not through .cutoff):
    if family == "hermite":  # section 3.1.1: |G(wc)| = -3 dB
        assert abs(d.frequency_response([wc])[0]) == pytest.approx(10 ** (-3 / 20), rel=1e-10)
        return
    # Laguerre (3.2b) / Jacobi (3.6): the stop-band asymptote q / (w T)^mu meets 0 dB at wc,
    # i.e. |G(w)| (w / wc)^mu -> 1.  A symmetric Jacobi kernel has that asymptote at both
    # window ends (q at lag 0, q' <= q at lag T); they interfere, so over one period 2 pi / T
    # the product swings between q + q' and q - q' (in units of q): their mean is 1.
    mu = d.stopband_exponent
    w = 1e3 * wc + np.linspace(0.0, 2 * np.pi / d.T, 4001)
    r = np.abs(d.frequency_response(w)) * (w / wc) ** mu
    if family == "laguerre":
        assert r == pytest.approx(np.ones_like(r), rel=1e-5)
    else:
        assert (r.max() + r.min()) / 2 == pytest.approx(1.0, rel=1e-3)


@pytest.mark.parametrize("N", [0, 1, 3])
def test_asymmetric_jacobi_from_cutoff_meets_its_asymptote(N):
    """alpha < beta: the lag-0 end alone sets the asymptote, |G(w)| (w / wc)^mu -> 1."""
    wc = 2010.6
    d = od.Jacobi.from_cutoff(wc, alpha=2, beta=4, N=N)
    w = 1e3 * wc
    assert abs(d.frequency_response([w])[0]) * 1e3**d.stopband_exponent == pytest.approx(
        1.0, rel=1e-5)


def test_cutoff_definitions():
    # Laguerre (3.2b)
    d = od.Laguerre(alpha=3, N=1, T=0.6e-3)
    s = 1 + (4 - d.theta)
    assert d.cutoff == pytest.approx(abs(s) ** 0.25 / 0.6e-3)
    # Hermite: -3 dB
    h = od.Hermite(N=1, T=1e-3, mu=1e-2)
    assert abs(h.frequency_response([h.cutoff])[0]) == pytest.approx(10 ** (-3 / 20), rel=1e-10)
    # Jacobi: the asymptote q / (wT)^mu meets 0 dB at the cutoff and |G| follows the
    # asymptote at high frequency (measured on the true spectrum, alpha != beta)
    j = od.Jacobi(alpha=2, beta=4, N=1, T=1.0)
    w = np.array([400.0, 800.0])
    ratio = np.abs(j.frequency_response(w)) * w**3 / j.asymptote_coefficient()
    assert np.allclose(ratio, 1, rtol=2e-2)
    assert j.asymptote_coefficient() / (j.cutoff * j.T) ** 3 == pytest.approx(1)


def test_jacobi_cutoff_matches_thesis_formula_3_6():
    """(3.6) with r, s of (3.3) for alpha = beta = 3, N = 1: q/Gamma(mu) = 3360."""
    d = od.Jacobi(alpha=3, beta=3, N=1, T=1.0)
    assert d.cutoff == pytest.approx(3360 ** 0.25)


# ------------------------------------------------------------------ validation rules
@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: od.Jacobi(alpha=-1, beta=1, N=0, T=1), "alpha=-1 must be > -1"),
        (lambda: od.Jacobi(alpha=1, beta=-1.5, N=0, T=1), "beta=-1.5 must be > -1"),
        (lambda: od.Jacobi(alpha=1, beta=1, N=-1, T=1), "N=-1"),
        (lambda: od.Jacobi(alpha=1, beta=1, N=1.5, T=1), "N=1.5"),
        (lambda: od.Jacobi(alpha=1, beta=1, N=1, T=0), "T=0 must be > 0"),
        (lambda: od.Jacobi(alpha=1, beta=1, N=1, T=float("nan")), "T=nan"),
        (lambda: od.Jacobi(alpha="a", beta=1, N=1, T=1), "alpha='a'"),
        (lambda: od.Laguerre(alpha=-2, N=0, T=1), "alpha=-2"),
        (lambda: od.Laguerre(alpha=1, N=0, T=-1), "T=-1"),
        (lambda: od.Hermite(N=0, T=1, mu=0), "mu=0"),
        (lambda: od.Hermite(N=0, T=1, mu=1, theta="fast"), "theta='fast'"),
        (lambda: od.Jacobi(alpha=1, beta=1, N=0, T=1, theta="delay-free"), "N=0"),
        (lambda: od.Jacobi(alpha=1, beta=1, N=0, T=1, theta=0.5), "no effect for N=0"),
        (lambda: od.Jacobi.from_cutoff(-3, alpha=1, beta=1), "cutoff=-3"),
        (lambda: od.design("bessel", cutoff=1.0), "family='bessel'"),
        (lambda: od.design("laguerre", cutoff=1.0, beta=2), "beta"),
        (lambda: od.design("jacobi", cutoff=1.0, T=1.0), "exactly one"),
    ],
)
def test_invalid_parameters_raise(make, match):
    with pytest.raises(ValueError, match=match):
        make()


@pytest.mark.parametrize(
    "d", [od.Jacobi(alpha=0.5, beta=3, N=1, T=1), od.Jacobi(alpha=3, beta=0.5, N=1, T=1),
          od.Laguerre(alpha=0.5, N=1, T=1)]
)
def test_order_rule_is_checked_at_the_call_that_needs_it(d):
    d.kernel_derivative([0.3], 1)  # alpha > 0 = n - 1: fine
    for call in (
        lambda: d.kernel_derivative([0.3], 2),
        lambda: d.frequency_response([1.0], 2),
        lambda: d.degree_of_exactness(2),
        lambda: d.discretize(0.01, order=2),
    ):
        with pytest.raises(ValueError, match="n-1=1"):
            call()
    with pytest.raises(ValueError, match="order=-1"):
        d.kernel_derivative([0.3], -1)


def test_realised_values_are_stored_and_inputs_untouched():
    t = np.array([0.1, 0.2])
    keep = t.copy()
    d = od.Jacobi(alpha=2, beta=2, N=1, T=1, theta="min-delay")
    d.kernel(t)
    assert np.array_equal(t, keep)
    assert isinstance(d.theta, float) and d.theta_mode == "min-delay"
    assert d.with_params(T=2.0).theta_mode == "min-delay"
    from dataclasses import FrozenInstanceError

    with pytest.raises(FrozenInstanceError):
        d.T = 3.0  # frozen


@given(any_family, st.floats(1e-4, 1e3))
def test_scaling_in_T(case, T):
    """g_T(t) = g_1(t / T) / T and delay_T = T delay_1 (the time transformation of Table 2.2)."""
    d, n = case
    kw = {"mu": d.mu * T} if d.family == "hermite" else {}
    dT = d.with_params(T=d.T * T, **kw)
    t = np.linspace(0.05, 0.95, 7) * d.T
    assert np.allclose(dT.kernel_derivative(t * T, n) * T ** (n + 1), d.kernel_derivative(t, n),
                       rtol=1e-9, atol=1e-12 / d.T ** (n + 1))
    assert dT.delay == pytest.approx(d.delay * T, rel=1e-12, abs=1e-12 * T * d.T)
    assert dT.cutoff == pytest.approx(d.cutoff / T, rel=1e-9)


def test_warnings_point_at_the_callers_line():
    """orthodiff._validation.warn attributes a warning to the first frame outside the package,
    however deep the library raises it (here: discretize -> design_fir -> fir_window)."""
    import warnings

    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        od.Jacobi(alpha=2, beta=2, N=0, T=1.05e-2).discretize(1e-3, order=0)
    assert [x.category for x in w] == [od.WindowRoundingWarning]
    assert w[0].filename == __file__
