"""Irregularly sampled signals (issue 13): kernel primitives, batch estimate, stream, errors."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate, special
from strategies import hermite, jacobi, laguerre

import orthodiff as od
from orthodiff.discrete.irregular import (
    DEFAULT_GAP_STEPS,
    GapWarning,
    IrregularEstimate,
    IrregularStream,
)

pytestmark = pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")


# ---------------------------------------------------------------------- helpers


def jittered(rng, n, ts, jitter=0.4, drop=0.1, t0=0.0):
    """Stamps with steps ts * U(1 - jitter, 1 + jitter) and a fraction ``drop`` removed."""
    t = t0 + np.cumsum(ts * rng.uniform(1 - jitter, 1 + jitter, n))
    keep = rng.random(n) >= drop
    keep[:2] = True
    return t[keep]


def poly_and_derivative(rng, degree, order, t0, scale):
    """p(t) = sum a_j ((t - t0) / scale)^j and its order-th derivative."""
    a = rng.uniform(-1, 1, degree + 1)
    p = np.polynomial.Polynomial(a, domain=[t0, t0 + scale], window=[0, 1])
    return p, p.deriv(order)


def window_of(d, order, ts):
    return d.T if d.family == "jacobi" else d.fir_window(ts, order=order)[1] * ts


def design(draw_family, data, ts_cells=(12, 30)):
    """A design with a window of ts_cells samples of the nominal step."""
    d, n = data.draw(draw_family())
    cells = data.draw(st.integers(*ts_cells))
    if d.family == "jacobi":
        ts = d.T / cells
    else:
        W0 = window_of(d, n, d.T / 4)
        ts = W0 / 4 / cells * 4  # about `cells` samples per window
    return d, n, ts


@st.composite
def hermite_far(draw, order=None):
    """Hermite designs whose centre is far enough from lag 0 for the FIR window."""
    d, n = draw(hermite(order=order))
    mu = od.Hermite.default_mu(d.T, d.N, n) * draw(st.floats(1.0, 1.5))
    return od.Hermite(N=d.N, T=d.T, mu=mu, theta=d.theta_mode if d.N else "min-delay"), n


families = st.sampled_from([jacobi, laguerre, hermite_far])


# ---------------------------------------------------------------------- primitives


def _jacobi_smooth_part(d, tau):
    """``g(tau) / (tau^alpha (T - tau)^beta)`` of a Jacobi kernel from its definition
    (scipy's Jacobi polynomials and norms; no cancellation in ``1 -+ u`` near the ends)."""
    a, b, T = d.alpha, d.beta, d.T
    u = 1.0 - 2.0 * tau / T
    acc = 0.0
    for m in range(d.N + 1):
        if m == 0:
            h = 2 ** (a + b + 1) * special.gamma(a + 1) * special.gamma(b + 1) / special.gamma(
                a + b + 2)
        else:
            h = (2 ** (a + b + 1) / (2 * m + a + b + 1) * special.gamma(m + a + 1)
                 * special.gamma(m + b + 1) / (special.gamma(m + a + b + 1) * math.factorial(m)))
        acc += special.eval_jacobi(m, a, b, d.theta) / h * special.eval_jacobi(m, a, b, u)
    return (2.0 / T) ** (1 + a + b) * acc


def _integral_of_kernel(d, L):
    """int_0^L g by adaptive quadrature, the end-point singularities t^alpha (lag 0) and
    (T - t)^beta (Jacobi, lag T) taken by QUADPACK's algebraic weight (independent of the
    closed forms)."""
    opts = dict(epsabs=0.0, epsrel=1e-12, limit=400)
    if d.family == "hermite":
        g = lambda s: float(d.kernel(np.array([s]))[0])  # noqa: E731
        return integrate.quad(g, 0.0, L, points=[d.mu] if 0 < d.mu < L else None, **opts)[0]
    a, T = d.alpha, d.T
    if d.family == "laguerre":
        def near0(s):
            s = max(s, 1e-13 * T)  # QAWS may touch the end
            return float(d.kernel(np.array([s]))[0]) / s**a

        return integrate.quad(near0, 0.0, L, weight="alg", wvar=(a, 0.0), **opts)[0]
    if L >= T:
        return integrate.quad(lambda s: _jacobi_smooth_part(d, s), 0.0, T, weight="alg",
                              wvar=(a, d.beta), **opts)[0]
    return integrate.quad(lambda s: _jacobi_smooth_part(d, s) * (T - s) ** d.beta, 0.0, L,
                          weight="alg", wvar=(a, 0.0), **opts)[0]


@settings(max_examples=30, deadline=None)
@given(data=st.data())
def test_kernel_primitives_equal_quadrature_of_the_kernel(data):
    fam = data.draw(families)
    d, _ = data.draw(fam(order=0) if fam is hermite_far else fam(order=0, margin=0.05))
    if d.family == "jacobi":
        span = d.T
    elif d.family == "laguerre":
        span = (d.alpha + d.N + 1 + 10 * math.sqrt(d.alpha + d.N + 2)) * d.T
    else:
        span = d.mu + 10 * d.T
    x = np.array(data.draw(st.lists(st.floats(0.0, 1.2), min_size=1, max_size=3)))
    if d.family == "jacobi":  # next to the end an integrable singularity defeats QUADPACK
        x = np.where(np.abs(x - 1) < 1e-3, 1.0, x)
    lags = x * span
    G1 = lambda s: float(d.kernel_primitive(np.array([s]), 1)[0])  # noqa: E731
    got1 = d.kernel_primitive(lags, 1)
    got2 = d.kernel_primitive(lags, 2)
    for L, v1, v2 in zip(lags, got1, got2):
        pts = [d.T] if d.family == "jacobi" and L > d.T else None
        ref2 = integrate.quad(G1, 0.0, L, points=pts, epsabs=0.0, epsrel=1e-12,
                              limit=400)[0] if L > 0 else 0.0
        assert v1 == pytest.approx(_integral_of_kernel(d, L), rel=1e-9, abs=1e-11)
        assert v2 == pytest.approx(ref2, rel=1e-9, abs=1e-11 * span)
    assert np.all(d.kernel_primitive(-lags - 1e-3 * d.T, 2) == 0.0)


@settings(max_examples=25, deadline=None)
@given(family=st.sampled_from(["jacobi", "laguerre", "hermite"]), a=st.integers(0, 6),
       b=st.integers(0, 6), N=st.integers(0, 3), n=st.integers(0, 3),
       log2T=st.integers(-10, 6), theta=st.sampled_from(["min-delay", "delay-free"]))
def test_fast_forms_of_g2_equal_the_closed_forms(family, a, b, N, n, log2T, theta):
    """G2 evaluated as a Chebyshev series (Jacobi, integer shapes), exp(-u) times a
    polynomial (Laguerre, integer alpha) or erfc and exp(-u^2) times a polynomial (Hermite)
    equals the closed forms of kernel_primitive/kernel_derivative."""
    from orthodiff.discrete.irregular import _Plan

    a = max(a, n)
    th = theta if N else "min-delay"
    T = 2.0**log2T
    if family == "jacobi":
        d = od.Jacobi(alpha=a, beta=max(b, n), N=N, T=T, theta=th)
    elif family == "laguerre":
        d = od.Laguerre(alpha=a, N=N, T=T, theta=th)
    else:
        mu = od.Hermite.default_mu(T, N, n) * (1 + b / 6)
        d = od.Hermite(N=N, T=T, mu=mu, theta="min-delay" if th == "delay-free" else th)
    plan = _Plan(d, n, T / 7, np.inf, "poly", 1e-4)
    assert plan.poly is not None
    x = np.random.default_rng(a + 7 * b).uniform(0, plan.W, 300)
    ref = plan.g2_exact(x)
    np.testing.assert_allclose(plan.g2(x), ref, rtol=0, atol=1e-13 * np.max(np.abs(ref)))
    if family == "laguerre":  # a non-integer shape uses the closed forms
        assert _Plan(d.with_params(alpha=a + 0.5), n, T / 7, np.inf, "poly", 1e-4).poly is None
    if family == "jacobi":  # a non-integer shape: the factored form, where it checks out
        dj = d.with_params(alpha=a + 0.37, beta=max(b, n) + 0.71)
        plan = _Plan(dj, n, T / 7, np.inf, "poly", 1e-4)
        x = np.r_[x, plan.W * np.geomspace(1e-12, 1e-3, 10),
                  plan.W * (1 - np.geomspace(1e-12, 1e-3, 10))]
        ref = plan.g2_exact(x)
        np.testing.assert_allclose(plan.g2(x), ref, rtol=0, atol=1e-14 * np.max(np.abs(ref)))


def test_kernel_primitive_rejects_bad_k_and_lags():
    d = od.Laguerre(alpha=2, N=1, T=1.0)
    for k in (0, 3, True, 1.5):
        with pytest.raises(ValueError, match="must be 1 .* or 2"):
            d.kernel_primitive([1.0], k)
    with pytest.raises(ValueError, match="finite lags"):
        d.kernel_primitive([np.nan], 1)


# ---------------------------------------------------------------------- exactness


@settings(max_examples=40, deadline=None)
@given(data=st.data(), normalize=st.sampled_from(["poly", "doe"]))
def test_polynomials_are_exact_at_the_delay_on_jittered_stamps(data, normalize):
    fam = data.draw(families)
    d, n, ts = design(fam, data)
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    t0 = data.draw(st.sampled_from([0.0, 1e3 * d.T, -5.0 * d.T]))
    W = window_of(d, n, ts)
    t = jittered(rng, int(3 * W / ts) + 10, ts, t0=t0)
    degree = n if normalize == "poly" else d.with_params().degree_of_exactness(n)
    if d.family == "hermite":
        degree = n if normalize == "poly" else d.fir_window(
            float(np.median(np.diff(t))), order=n)[0].degree_of_exactness(n)
    p, dp = poly_and_derivative(rng, degree, n, t0, W)
    r = d.estimate(t, p(t), n, max_gap=np.inf, normalize=normalize)
    ok = r.valid
    assert ok.sum() > 0.3 * t.size
    assert r.dropped["not filled"] == (~ok).sum()
    ref = dp(r.time[ok])
    scale = np.max(np.abs(dp(np.linspace(t[0], t[-1], 200)))) + 1.0 / W**n
    np.testing.assert_allclose(r.values[ok], ref, rtol=0, atol=1e-9 * scale)
    # output times between the stamps (a uniform grid): exact as well, at the same delay
    at = np.linspace(t[0], t[-1], t.size // 2 + 3)
    ra = d.estimate(t, p(t), n, at=at, max_gap=np.inf, normalize=normalize)
    assert ra.delay == r.delay and ra.valid.sum() > 0.3 * at.size
    np.testing.assert_allclose(ra.values[ra.valid], dp(ra.time[ra.valid]), rtol=0,
                               atol=1e-9 * scale)


def test_poly_is_not_exact_beyond_the_order_but_doe_is():
    """The 'doe' correction is needed for degrees above the order: a real difference."""
    rng = np.random.default_rng(5)
    d = od.Jacobi(alpha=3, beta=3, N=1, T=2e-2)
    t = jittered(rng, 300, 1e-3)
    y = (t / d.T) ** 3
    truth = 3 * (r_time := d.estimate(t, y, 1, max_gap=np.inf).time) ** 2 / d.T**3
    poly = d.estimate(t, y, 1, max_gap=np.inf)
    doe = d.estimate(t, y, 1, max_gap=np.inf, normalize="doe")
    ok = poly.valid
    assert np.max(np.abs(doe.values[ok] - truth[ok])) < 1e-9 / d.T
    assert np.max(np.abs(poly.values[ok] - truth[ok])) > 1e-4 / d.T
    assert r_time.size == t.size


# ---------------------------------------------------------------------- uniform stamps = FOH FIR


UNIFORM = [
    (od.Jacobi(alpha=3, beta=3, N=1, T=20e-3), 1, 1e-3, "poly"),
    (od.Jacobi(alpha=2, beta=4, N=2, T=0.5, theta="delay-free"), 2, 0.025, "doe"),
    (od.Jacobi(alpha=0, beta=0, N=0, T=8.0), 0, 0.5, None),
    (od.Laguerre(alpha=3, N=1, T=2e-4), 1, 1e-4, "poly"),
    (od.Laguerre(alpha=2, N=0, T=3.0), 2, 1.0, "doe"),
    (od.Hermite(N=1, T=2e-3, mu=od.Hermite.default_mu(2e-3, 1, 1)), 1, 1e-3, "poly"),
    (od.Hermite(N=0, T=5.0, mu=60.0), 0, 2.0, None),
]


@pytest.mark.parametrize(("d", "n", "ts", "normalize"), UNIFORM)
def test_uniform_stamps_give_the_foh_fir(d, n, ts, normalize):
    f = d.discretize(ts, order=n, method="foh", normalize=normalize)
    k = np.arange(3 * f.window + 20)
    t = 7.0 * ts + k * ts
    y = np.sin(2.1 * k / f.window) + 0.4 * np.cos(5.3 * k / f.window) + 0.1 * k / f.window
    r = d.estimate(t, y, n, normalize=normalize)
    want = f.apply(y)
    assert np.array_equal(np.isnan(want), ~r.valid)
    assert r.delay == f.delay
    scale = np.max(np.abs(want[r.valid]))
    np.testing.assert_allclose(r.values[r.valid], want[r.valid], rtol=0, atol=1e-10 * scale)


def _foh_weights_by_quad(d, n, ts, L):
    """Raw FOH taps by adaptive quadrature (reference): QUADPACK's algebraic end-point weight
    (QAWS) takes the singular factor t^(alpha-n) of the first cell and (T-t)^(beta-n) of the
    last one exactly."""
    T = d.T
    out = np.zeros(L + 1)
    jacobi = isinstance(d, od.Jacobi)  # the other kernels are smooth at the far end
    a, b = d.alpha - n, (d.beta - n if jacobi else 0.0)
    W = T if jacobi else L * ts
    for i in range(L):
        lo, hi = i * ts, (i + 1) * ts
        for up, j in ((False, i), (True, i + 1)):
            def f(tau, up=up, lo=lo, i=i):
                tau = min(max(tau, 1e-13 * W), W * (1 - 1e-13))  # QAWS may touch the ends
                s = (tau - lo) / ts
                k = float(d.kernel_derivative(np.array([tau]), n)[0])
                return k * (s if up else 1 - s) / (tau**a if i == 0 else 1.0) / (
                    (W - tau) ** b if i == L - 1 else 1.0)

            wv = (a if i == 0 else 0.0, b if i == L - 1 else 0.0)
            out[j] += integrate.quad(f, lo, hi, weight="alg", wvar=wv, epsabs=0,
                                     epsrel=1e-13, limit=200)[0]
    return out


def _weights_of_estimate(d, n, ts, L, normalize=None):
    """The weights estimate() gives on a uniform grid: the response to a unit impulse."""
    t = np.arange(3 * L + 3) * ts
    y = np.zeros(t.size)
    y[L + 1] = 1.0
    r = d.estimate(t, y, n, normalize=normalize)
    return r.values[L + 1 : 2 * L + 2]


@pytest.mark.parametrize(("d", "n", "L"), [
    (od.Jacobi(alpha=1.5, beta=0.6, N=1, T=1.0), 1, 12),
    (od.Jacobi(alpha=1.5, beta=0.6, N=1, T=1.0), 1, 300),  # > FOH_EXACT_CELLS: Gauss inside
    (od.Laguerre(alpha=1.5, N=1, T=0.1), 2, 40),  # g'' ~ t^-0.5 at lag 0
])
def test_non_integer_shapes_the_estimate_and_the_foh_fir_equal_adaptive_quadrature(d, n, L):
    """For a kernel singular at a window end both the estimate on uniform stamps and the FOH
    FIR (its end cells integrated by parts, exactly) equal adaptive quadrature with the
    end-point weights; a 16-point Gauss rule on the end cells was off by 1.7e-2 (Jacobi) and
    6e-2 (Laguerre n = 2, the FIR's output)."""
    ts = d.T / 12 if isinstance(d, od.Jacobi) and L == 12 else (
        d.T / L if isinstance(d, od.Jacobi) else 0.1 * d.T)
    if not isinstance(d, od.Jacobi):
        L = d.fir_window(ts, order=n)[1]
    ref = _foh_weights_by_quad(d, n, ts, L)
    fir = d.discretize(ts, order=n, method="foh", normalize=None).taps
    scale = np.max(np.abs(ref))
    assert np.max(np.abs(fir - ref)) / scale < 1e-10
    if L <= 40:
        mine = _weights_of_estimate(d, n, ts, L)
        assert np.max(np.abs(mine - ref)) / scale < 1e-10


@pytest.mark.parametrize(("d", "n"), [
    (od.Jacobi(alpha=3, beta=3, N=1, T=20e-3), 1),
    (od.Jacobi(alpha=2.5, beta=1.5, N=1, T=20e-3), 0),
    (od.Laguerre(alpha=3, N=1, T=1e-3), 1),
])
def test_noisy_samples_on_near_duplicate_stamps_stay_accurate(d, n):
    """A pair of stamps 1e-10 steps apart with unrelated values: the second differences of
    G2 would carry eps W / h (1e-6); the Gauss rule of narrow cells keeps the estimate
    continuous as the spacing shrinks (the limit is a jump of the interpolant)."""
    rng = np.random.default_rng(8)
    ts = 1e-3
    t = np.cumsum(ts * rng.uniform(0.6, 1.4, 300))
    j = np.sort(rng.choice(np.arange(5, 295), 40, replace=False))
    y = np.sin(300 * t) + 0.1 * rng.standard_normal(t.size)
    extra = 0.1 * rng.standard_normal(j.size)
    outs = []
    for gap in (1e-10, 1e-12):
        t2 = np.insert(t, j + 1, t[j] + gap * ts)
        y2 = np.insert(y, j + 1, extra)
        r = d.estimate(t2, y2, n, normalize=None, max_gap=np.inf, ts=ts)
        outs.append(np.delete(r.values, j + 1 + np.arange(j.size)))
    ok = np.isfinite(outs[0])
    scale = np.max(np.abs(outs[0][ok]))
    assert np.max(np.abs(outs[0][ok] - outs[1][ok])) < 1e-9 * scale


# ---------------------------------------------------------------------- output times


def test_at_on_a_uniform_grid():
    rng = np.random.default_rng(11)
    d = od.Jacobi(alpha=3, beta=3, N=1, T=2e-2)
    t = jittered(rng, 400, 1e-3)
    at = np.arange(np.ceil(t[0] / 1e-3), np.floor(t[-1] / 1e-3)) * 1e-3
    y = 2.0 - 4.0 * t
    r = d.estimate(t, y, 1, at=at, max_gap=np.inf)
    assert np.array_equal(r.t, at)
    assert np.allclose(r.values[r.valid], -4.0, rtol=0, atol=1e-9)
    assert r.dropped["not filled"] == np.count_nonzero(at < t[0] + d.T - 1e-12)
    one = d.estimate(t, y, 1, at=float(at[-1]), max_gap=np.inf)
    assert one.values.shape == (1,) and one.values[0] == pytest.approx(r.values[-1], abs=1e-9)
    # on the stamps, at= gives the default outputs
    sub = t[50::37]
    r2 = d.estimate(t, np.sin(60 * t), 1, at=sub, max_gap=np.inf)
    r3 = d.estimate(t, np.sin(60 * t), 1, max_gap=np.inf)
    np.testing.assert_allclose(r2.values, r3.values[50::37], rtol=1e-12, atol=1e-12)
    # between stamps the window uses the sample after the output time: exact on a line
    mid = 0.5 * (t[100:300:7] + t[101:301:7])
    r4 = d.estimate(t, 3 * t + 1, 1, at=mid, max_gap=np.inf)
    assert np.allclose(r4.values, 3.0, rtol=0, atol=1e-9)


def test_smoothing_between_stamps_on_a_uniform_grid_is_exact_for_a_line():
    d = od.Laguerre(alpha=2, N=1, T=2e-3)
    rng = np.random.default_rng(12)
    t = jittered(rng, 600, 1e-3)
    at = np.linspace(t[0], t[-1], 333)
    r = d.estimate(t, 5 * t - 2, 0, at=at, max_gap=np.inf, normalize="doe")
    ok = r.valid
    assert np.allclose(r.values[ok], 5 * r.time[ok] - 2, rtol=0, atol=1e-9)


# ---------------------------------------------------------------------- gaps and warm-up


def test_gaps_give_nan_with_the_right_counts_and_warn():
    ts = 1e-3
    d = od.Jacobi(alpha=2, beta=2, N=0, T=10 * ts)
    t = np.r_[np.arange(40), np.arange(48, 120)] * ts  # one step of 8 ts after index 39
    b = 40  # first stamp after the gap
    with pytest.warns(GapWarning, match=r"dropped .* max_gap=0\.004"):
        r = d.estimate(t, np.cos(t), 1)
    assert r.max_gap == pytest.approx(DEFAULT_GAP_STEPS * ts)
    expect_gap = (t >= t[b]) & (t < t[b] + d.T - 1e-12)
    expect_warm = t < t[0] + d.T - 1e-12
    assert r.dropped == {"not filled": expect_warm.sum(), "gap": expect_gap.sum(),
                         "too few samples": 0, "non-finite y": 0}
    assert np.array_equal(~r.valid, expect_gap | expect_warm)
    assert np.all(np.isnan(r.values[~r.valid])) and np.all(np.isfinite(r.values[r.valid]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r2 = d.estimate(t, np.cos(t), 1, max_gap=np.inf)
    assert r2.dropped["gap"] == 0 and r2.dropped["not filled"] == expect_warm.sum()


def test_warm_up_alone_does_not_warn():
    t = np.arange(100) * 1e-3
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).estimate(t, t, 1)
    assert r.dropped["not filled"] == 10


def test_too_few_samples_for_the_exactness_conditions():
    # a window of about two samples cannot hold the 6 conditions of 'doe' with N = 2
    d = od.Jacobi(alpha=3, beta=3, N=2, T=2.5e-3)
    t = np.arange(50) * 1e-3
    r = d.estimate(t, t, 1, normalize="doe")
    assert r.dropped["too few samples"] == 50 - r.dropped["not filled"]
    assert not r.valid.any()


def test_nan_policy_propagate_marks_exactly_the_windows_holding_the_sample():
    ts = 1e-3
    d = od.Jacobi(alpha=2, beta=2, N=0, T=10 * ts)
    t = np.arange(80) * ts
    y = np.sin(30 * t)
    y[37] = np.nan
    r = d.estimate(t, y, 1, nan_policy="propagate")
    fir = d.discretize(ts, order=1, method="foh").apply(y, nan_policy="propagate")
    assert np.array_equal(np.isnan(fir), ~r.valid)
    assert r.dropped["non-finite y"] == 11
    np.testing.assert_allclose(r.values[r.valid], fir[r.valid], rtol=0, atol=1e-10)


# ---------------------------------------------------------------------- stream = batch


@settings(max_examples=25, deadline=None)
@given(data=st.data())
def test_streaming_equals_batch_for_any_chunking(data):
    fam = data.draw(families)
    d, n, ts = design(fam, data, ts_cells=(8, 20))
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    t = jittered(rng, 120, ts, drop=0.15, t0=data.draw(st.sampled_from([0.0, 1e4 * ts])))
    y = np.sin(3.0 * t / (20 * ts)) + rng.normal(0, 0.01, t.size)
    max_gap = data.draw(st.sampled_from([None, np.inf]))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GapWarning)
        ref = d.estimate(t, y, n, max_gap=max_gap, ts=ts).values
    s = IrregularStream(d, n, ts=ts, max_gap=max_gap)
    cuts = np.sort(rng.choice(np.arange(1, t.size), size=rng.integers(0, 12), replace=False))
    outs = []
    for part in np.split(np.arange(t.size), cuts):
        if part.size == 1 and rng.random() < 0.5:
            outs.append(np.array([s.step(t[part[0]], y[part[0]])]))
        else:
            outs.append(s.process(t[part], y[part]))
    out = np.concatenate(outs)
    assert np.array_equal(np.isnan(out), np.isnan(ref))
    scale = np.nanmax(np.abs(ref)) if np.isfinite(ref).any() else 1.0
    np.testing.assert_allclose(out, ref, rtol=0, atol=1e-12 * scale)
    # memory: the samples of the last window and the one before it
    assert len(s._t) == min(t.size, np.count_nonzero(t > t[-1] - s.window + 1e-9 * s.window) + 1)


def test_stream_equals_batch_with_nan_gaps_and_near_duplicate_stamps():
    rng = np.random.default_rng(21)
    d = od.Laguerre(alpha=2.5, N=1, T=1.5e-3)
    t = jittered(rng, 300, 1e-3)
    t = np.sort(np.r_[t, t[40:200:17] + 1e-11])  # near-duplicate stamps (Gauss cells)
    t = np.r_[t[:150], t[150:] + 0.02]  # a gap of 20 ms
    y = np.sin(200 * t) + 0.05 * rng.standard_normal(t.size)
    y[[30, 31, 260]] = np.nan
    with pytest.warns(GapWarning):
        ref = d.estimate(t, y, 1, ts=1e-3, nan_policy="propagate")
    s = IrregularStream(d, 1, ts=1e-3, nan_policy="propagate")
    out = np.r_[[s.step(a, b) for a, b in zip(t[:120], y[:120])], s.process(t[120:], y[120:])]
    np.testing.assert_allclose(out, ref.values, rtol=0, atol=1e-12, equal_nan=True)
    assert s.dropped == ref.dropped and s.samples_seen == t.size
    assert ref.dropped["non-finite y"] > 0 and ref.dropped["gap"] > 0
    with pytest.raises(TypeError):
        s.step("1.0", 1.0)
    with pytest.raises(ValueError, match="finite seconds"):
        s.step(np.nan, 1.0)
    s2 = IrregularStream(d, 1, ts=1e-3)
    s2.step(0.0, 1.0)
    with pytest.raises(ValueError, match="sample 1 of the stream is nan"):
        s2.step(1e-3, np.nan)
    assert s2.samples_seen == 1 and "IrregularStream(order=1" in repr(s2)


def test_stream_refuses_a_stamp_not_after_the_previous_one():
    s = IrregularStream(od.Jacobi(alpha=2, beta=2, N=0, T=1e-2), 1, ts=1e-3)
    s.step(0.0, 1.0)
    s.step(1e-3, 1.0)
    for bad in (1e-3, 0.5e-3):
        with pytest.raises(ValueError, match="not after the previous stamp"):
            s.step(bad, 1.0)
    with pytest.raises(ValueError, match="strictly increasing"):
        s.process([2e-3, 4e-3, 3e-3], [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="give the nominal step ts"):
        IrregularStream(od.Laguerre(alpha=2, N=0, T=1e-3), 1)


# ---------------------------------------------------------------------- od.differentiate(t=)


def test_differentiate_with_stamps():
    rng = np.random.default_rng(4)
    t = jittered(rng, 500, 1e-3)
    y = 4.0 * t - 1.0
    out = od.differentiate(y, t=t, T=2e-2, max_gap=np.inf)
    d = od.design("jacobi", T=2e-2, order=1)
    ref = d.estimate(t, y, 1, max_gap=np.inf)
    np.testing.assert_array_equal(out, ref.values)
    assert np.allclose(out[ref.valid], 4.0)
    with pytest.raises(ValueError, match="exactly one of ts"):
        od.differentiate(y, 1e-3, t=t, T=2e-2)
    with pytest.raises(ValueError, match="exactly one of ts"):
        od.differentiate(y, T=2e-2)
    with pytest.raises(ValueError, match="method='trapezoidal' does not apply"):
        od.differentiate(y, t=t, T=2e-2, method="trapezoidal")
    with pytest.raises(ValueError, match="must be 1-D"):
        od.differentiate(np.zeros((2, t.size)), t=t, T=2e-2)
    with pytest.raises(ValueError, match="max_gap applies to irregular"):
        od.differentiate(y, 1e-3, T=2e-2, max_gap=1.0)


# ---------------------------------------------------------------------- bad input


D = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2)
T_OK = np.arange(30) * 1e-3


@pytest.mark.parametrize(("kwargs", "match"), [
    (dict(t=T_OK[::-1], y=T_OK), r"t is not sorted at index 1: t\[0\]=0\.029"),
    (dict(t=np.r_[T_OK[:5], T_OK[4:]], y=np.r_[T_OK[:5], T_OK[4:]]), "t is repeated at index 5"),
    (dict(t=np.r_[T_OK[:3], np.nan, T_OK[4:]], y=T_OK), r"t\[3\]=nan is not finite"),
    (dict(t=np.r_[T_OK[:3], np.inf], y=T_OK[:4]), r"t\[3\]=inf is not finite"),
    (dict(t=T_OK, y=T_OK[:-1]), "t has 30 stamps but y has 29 samples"),
    (dict(t=T_OK[:1], y=T_OK[:1]), "t has 1 sample"),
    (dict(t=T_OK, y=T_OK, at=[0.0, 0.05]), r"at\[1\]=0\.05 is outside the stamps"),
    (dict(t=T_OK, y=T_OK, at=[-1e-3]), r"at\[0\]=-0\.001 is outside"),
    (dict(t=T_OK, y=T_OK, at=[0.02, 0.01]), "at is not sorted at index 1"),
    (dict(t=T_OK, y=np.r_[T_OK[:7], np.nan, T_OK[8:]]), r"y\[7\]=nan is not finite"),
    (dict(t=T_OK, y=T_OK, max_gap=0.0), "max_gap=0.0 must be > 0"),
    (dict(t=T_OK, y=T_OK, max_gap="1"), "max_gap='1' must be a positive number"),
    (dict(t=T_OK, y=T_OK, normalize="moment"), "normalize='moment' must be one of"),
    (dict(t=T_OK, y=T_OK, nan_policy="omit"), "nan_policy='omit' must be one of"),
    (dict(t=np.zeros((2, 15)), y=np.zeros((2, 15))), "t must be a 1-D array"),
])
def test_bad_input_is_a_clear_error(kwargs, match):
    kwargs.setdefault("order", 1)
    with pytest.raises(ValueError, match=match):
        D.estimate(**kwargs)


def test_bad_types_and_orders():
    with pytest.raises(TypeError):
        D.estimate(["a", "b"], [1.0, 2.0], 1)
    with pytest.raises(ValueError, match="order"):
        od.Jacobi(alpha=0.5, beta=2, N=0, T=1e-2).estimate(T_OK, T_OK, 2)


# ---------------------------------------------------------------------- the result object


def test_result_object():
    t = np.arange(60) * 1e-3
    r = D.estimate(t, 2 * t, 1)
    assert isinstance(r, IrregularEstimate) and isinstance(r, od.IrregularEstimate)
    assert len(r) == 60 and np.array_equal(np.asarray(r), r.values, equal_nan=True)
    assert np.array_equal(r.time, r.t - r.delay)
    assert r.window == D.T and r.order == 1 and r.differentiator == D
    with pytest.raises(ValueError):
        r.values[0] = 1.0
    text = repr(r)
    assert "60 outputs" in text and "'not filled': 10" in text and "Jacobi(" in text
