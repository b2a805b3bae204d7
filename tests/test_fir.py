"""FIR discretisation and batch application."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import orthodiff as od

TS = 2e-4


def designs():
    return [
        od.Jacobi.from_cutoff(2010.6, alpha=3, beta=3, N=1, ts=TS),
        od.Jacobi.from_cutoff(900.0, alpha=2.5, beta=4.2, N=2, ts=TS),
        od.Laguerre.from_cutoff(2010.6, alpha=3, N=1),
        od.Laguerre.from_cutoff(1500.0, alpha=2.3, N=0),
        od.Hermite.from_cutoff(2010.6, N=1, mu=90e-3),
        od.Hermite.from_cutoff(1200.0, N=2, mu=20e-3),
    ]


def poly_signal(deg, seed, n=400, ts=TS):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * ts
    # scale coefficients so that every term matters over the record
    coef = rng.uniform(-1, 1, deg + 1) / (n * ts) ** np.arange(deg + 1)
    coef[0] += 100.0  # a large offset must not leak into derivatives
    return t, np.polynomial.Polynomial(coef)


#: (design, order, method) whose realisation is far from the continuous design: the
#: trapezoidal rule under-samples the second derivative of Laguerre(alpha=2.3) on 51 taps
#: (25 % off in the pass band).  It says so (DesignWarning), and it is still exact for
#: polynomials, which the test below checks.
UNDER_SAMPLED = {(3, 2, "trapezoidal"): "51-tap FIR realisation of Laguerre.* by 25% "}


@pytest.mark.parametrize("method", ["midpoint", "trapezoidal", "zoh", "foh"])
@pytest.mark.parametrize("di", range(6))
@pytest.mark.parametrize("order", [0, 1, 2])
def test_exact_for_polynomials_up_to_the_order(method, di, order):
    d = designs()[di]
    if d.family == "laguerre" and d.alpha <= order - 1 or (
        d.family == "jacobi" and min(d.alpha, d.beta) <= order - 1
    ):
        pytest.skip("order not admissible")
    off = UNDER_SAMPLED.get((di, order, method))
    with (pytest.warns(od.DesignWarning, match=off) if off else warnings.catch_warnings()):
        if not off:
            warnings.simplefilter("error", od.DesignWarning)
        f = d.discretize(TS, order=order, method=method)
    for deg in range(order + 1):
        t, p = poly_signal(deg, 7 * deg + order, n=f.window + 50)
        y = p(t)
        out = f.apply(y)[f.window - 1 :]
        truth = p.deriv(order)(t[f.window - 1 :] - f.delay)
        # rounding: the taps of a derivative sum to ~0 while each sees the offset of 100
        atol = 1e-13 * np.sum(np.abs(f.taps)) * np.max(np.abs(y)) * f.window
        assert np.allclose(out, truth, rtol=1e-9, atol=atol), (deg, order)


@pytest.mark.parametrize("di", range(6))
@pytest.mark.parametrize("order", [1, 2])
def test_doe_normalisation_is_exact_up_to_degree_of_exactness(di, order):
    d = designs()[di]
    f = d.discretize(TS, order=order, normalize="doe")
    gamma = f.differentiator.degree_of_exactness(order)
    t, p = poly_signal(gamma, 3 + di, n=f.window + 40)
    out = f.apply(p(t))[f.window - 1 :]
    truth = p.deriv(order)(t[f.window - 1 :] - f.delay)
    assert np.allclose(out, truth, rtol=1e-7, atol=1e-7 * np.max(np.abs(truth)))
    m = f.moments(gamma)
    expect = np.zeros(gamma + 1)
    expect[order] = 1.0
    lag = np.abs(f.delay - np.arange(f.window) * TS)
    scale = [np.sum(np.abs(f.taps) * lag**j) / math.factorial(j) for j in range(gamma + 1)]
    assert np.all(np.abs(m - expect) <= 1e-11 * np.array(scale))


def test_doe_correction_is_small():
    """The DoE correction is a minimal change of quadrature taps that are already nearly
    exact: relative change well below 1 % for a well-resolved window."""
    d = od.Jacobi.from_cutoff(2010.6, alpha=3, beta=3, N=1, ts=TS)
    raw = d.discretize(TS, order=1, normalize=None).taps
    cor = d.discretize(TS, order=1, normalize="doe").taps
    assert np.linalg.norm(cor - raw) / np.linalg.norm(raw) < 1e-2


def test_moment_normalisation_leaks_an_offset_like_the_toolbox():
    """(3.11) alone fixes only the n-th moment: a ramp plus a large offset then leaks into
    the derivative estimate (the toolbox's failure); "poly" does not leak."""
    d = od.Jacobi(alpha=1.5, beta=2.5, N=1, T=10 * TS)  # 10 taps: resolved, no DesignWarning
    t = np.arange(50) * TS
    y = t / TS + 100.0  # unit ramp in samples, offset 100
    leak = d.discretize(TS, order=1, normalize="moment")
    ok = d.discretize(TS, order=1)
    assert abs(np.sum(leak.taps)) > 1e-3 * np.sum(np.abs(leak.taps))
    assert abs(leak.apply(y)[-1] * TS - 1) > 0.1
    assert ok.apply(y)[-1] * TS == pytest.approx(1, rel=1e-12)


@pytest.mark.parametrize("method, shift", [("midpoint", 0.5), ("zoh", 0.5),
                                            ("trapezoidal", 0.0), ("foh", 0.0)])
def test_delay_bookkeeping(method, shift):
    d = od.Jacobi(alpha=2, beta=2, N=1, T=20 * TS)
    f = d.discretize(TS, order=1, method=method)
    assert f.delay == pytest.approx(d.delay - shift * TS)
    assert f.delay_samples == pytest.approx(d.delay / TS - shift)
    assert f.window == (20 if shift else 21)
    assert f.ts == TS and f.order == 1


def test_midpoint_taps_are_kernel_samples_at_cell_centres():
    d = od.Jacobi(alpha=2, beta=3, N=1, T=10 * TS)
    f = d.discretize(TS, order=1, normalize=None)
    k = np.arange(10)
    assert np.allclose(f.taps, TS * d.kernel_derivative((k + 0.5) * TS, 1), rtol=1e-14)


@pytest.mark.thesis
def test_example_3_7_taps():
    """Example 3.7: alpha = beta = 1, N = 0, first derivative, mid-point rule:
    w_i = 6 (L - 1 - 2 i) / (L^2 T) (times ts from the quadrature, T = L ts)."""
    L = 12
    d = od.Jacobi(alpha=1, beta=1, N=0, T=L * TS)
    f = d.discretize(TS, order=1, normalize=None)
    i = np.arange(L)
    assert np.allclose(f.taps, 6 * (L - 1 - 2 * i) / (L**2 * d.T), rtol=1e-12)
    # with the (3.11) normalisation the factor becomes 6 / ((L^2 - 1) T), as in the recursion
    g = d.discretize(TS, order=1, normalize="moment")
    assert np.allclose(g.taps, 6 * (L - 1 - 2 * i) / ((L**2 - 1) * d.T), rtol=1e-12)


def test_jacobi_window_rounding_is_reported():
    d = od.Jacobi(alpha=3, beta=3, N=1, T=3.7e-3)
    with pytest.warns(od.WindowRoundingWarning, match="rounded"):
        f = d.discretize(TS, order=1)
    assert f.window == round(3.7e-3 / TS) == 18
    assert f.differentiator.T == pytest.approx(18 * TS)
    assert f.delay == pytest.approx(f.differentiator.delay - TS / 2)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        od.Jacobi.from_cutoff(2010.6, alpha=3, beta=3, N=1, ts=TS).discretize(TS, order=1)


def test_laguerre_truncation_follows_the_distribution_function():
    d = od.Laguerre(alpha=3, N=1, T=0.6e-3)
    for tol in (1e-3, 1e-4, 1e-6):
        f = d.discretize(TS, order=1, tol=tol, normalize=None)
        t = np.linspace(0, 200 * d.T, 400001)
        a = np.abs(d.kernel_derivative(t, 1))
        cum = np.concatenate([[0.0], np.cumsum((a[1:] + a[:-1]) / 2 * np.diff(t))])
        end = np.interp(1 - tol, cum / cum[-1], t) / TS  # in samples, to ~1e-6
        # the window ends at the first sample boundary after Phi = 1 - tol (a grid 50 times
        # finer than the rule's): exactly, since no end is within 0.005 samples of a boundary
        # (42.993, 52.919, 70.692 samples); tests/test_audit.py checks it against quad
        assert 0.005 <= end - math.floor(end) <= 0.995, end
        assert f.window == math.ceil(end)
    assert d.discretize(TS, 1, tol=1e-6).window > d.discretize(TS, 1, tol=1e-3).window


def test_hermite_truncation_shifts_mu_and_the_delay():
    d = od.Hermite(N=1, T=0.91e-3, mu=90e-3)
    f = d.discretize(TS, order=1)
    r = f.differentiator
    assert r.T == d.T and r.theta == d.theta and r.mu < d.mu
    assert f.delay == pytest.approx(r.mu - r.T * r.theta - TS / 2)
    # the mass outside the window is ~ tol at each end
    t = np.linspace(r.mu - 12 * r.T, r.mu + 12 * r.T, 200001)
    a = np.abs(r.kernel_derivative(t, 1))
    inside = (t >= 0) & (t <= f.window * TS)
    lost = a[~inside].sum() / a.sum()
    assert 1e-4 < lost < 3e-4
    with pytest.raises(ValueError, match="mu=0.001 is too small"):
        od.Hermite(N=1, T=0.91e-3, mu=1e-3).discretize(TS, order=1)


@given(st.integers(0, 3), st.integers(1, 4), st.sampled_from([0, 1, -1]))
def test_apply_any_axis_same_shape(ndim_extra, k, axis_choice):
    f = od.Jacobi(alpha=2, beta=2, N=1, T=8 * TS).discretize(TS, order=1)
    rng = np.random.default_rng(k)
    shape = [3] * ndim_extra + [40]
    y = rng.normal(size=shape)
    ax = -1 if axis_choice != 0 or ndim_extra == 0 else 0
    y = np.moveaxis(y, -1, ax)
    out = f.apply(y, axis=ax)
    assert out.shape == y.shape
    ref = np.apply_along_axis(lambda v: f.apply(v), ax, y)
    assert np.allclose(out, ref, equal_nan=True)
    lead = np.take(out, np.arange(f.window - 1), axis=ax)
    assert np.all(np.isnan(lead))
    assert np.all(np.isfinite(np.take(out, np.arange(f.window - 1, 40), axis=ax)))


def test_direct_and_fft_paths_agree():
    from orthodiff.discrete import fir

    d = od.Jacobi(alpha=5, beta=5, N=0, T=274e-4)
    f = d.discretize(1e-4, order=3)
    assert f.window == 274
    y = np.random.default_rng(0).normal(size=(2, 5000))
    fast = fir._convolve_valid(y, f.taps)
    direct = np.stack([np.convolve(r, f.taps, mode="valid") for r in y])
    assert np.allclose(fast, direct, rtol=1e-9, atol=1e-9 * np.abs(direct).max())


def test_apply_input_errors_and_nan_policy():
    f = od.Jacobi(alpha=2, beta=2, N=1, T=10 * TS).discretize(TS, order=1)
    with pytest.raises(ValueError, match="empty.*10 samples"):
        f.apply([])
    with pytest.raises(ValueError, match="fewer than the filter window of 10"):
        f.apply(np.ones(9))
    y = np.sin(np.arange(60.0) / 5)
    bad = y.copy()
    bad[30] = np.nan
    with pytest.raises(ValueError, match="NaN or inf.*index \\(30,\\)"):
        f.apply(bad)
    out = f.apply(bad, nan_policy="propagate")
    ref = f.apply(y)
    hit = np.zeros(60, bool)
    hit[30:40] = True
    hit[:9] = True
    assert np.all(np.isnan(out[hit]))
    assert np.allclose(out[~hit], ref[~hit])
    with pytest.raises(ValueError, match="nan_policy='skip'"):
        f.apply(y, nan_policy="skip")
    with pytest.raises(ValueError, match="axis=3"):
        f.apply(y, axis=3)
    with pytest.raises(TypeError, match="y has dtype <U1"):
        f.apply(["a", "b"])
    assert np.array_equal(bad[np.isfinite(bad)], y[np.isfinite(bad)])  # input untouched


def test_discretize_argument_errors():
    d = od.Jacobi(alpha=2, beta=2, N=1, T=10 * TS)
    with pytest.raises(ValueError, match="ts=0"):
        d.discretize(0, order=1)
    with pytest.raises(ValueError, match="method='simpson'"):
        d.discretize(TS, order=1, method="simpson")
    with pytest.raises(ValueError, match="normalize='all'"):
        d.discretize(TS, order=1, normalize="all")
    with pytest.raises(ValueError, match="tol=0"):
        od.Laguerre(alpha=2, N=0, T=1e-3).discretize(TS, 1, tol=0)
    with pytest.raises(ValueError, match="at least 3 taps"):
        od.Jacobi(alpha=3, beta=3, N=0, T=2 * TS).discretize(TS, order=2)
    with pytest.raises(ValueError, match="infinite"):
        od.Jacobi(alpha=0.5, beta=2, N=0, T=10 * TS).discretize(TS, order=1, method="trapezoidal")
    f = od.Jacobi(alpha=2, beta=2, N=1, T=10 * TS).discretize(TS, 1)
    taps = f.taps  # a writable copy: changing it leaves the filter as it was
    taps[0] = 1.0
    assert f.taps[0] != 1.0


def test_differentiate_convenience_matches_explicit_pipeline():
    t = np.arange(2000) * TS
    y = np.sin(2 * np.pi * 10 * t)
    out = od.differentiate(y, TS, order=1, family="jacobi", cutoff=2010.6, alpha=3, beta=3, N=1)
    f = od.Jacobi.from_cutoff(2010.6, alpha=3, beta=3, N=1, ts=TS).discretize(TS, 1)
    assert np.array_equal(out, f.apply(y), equal_nan=True)
    ok = slice(f.window, None)
    truth = 2 * np.pi * 10 * np.cos(2 * np.pi * 10 * (t - f.delay))
    assert np.max(np.abs(out[ok] - truth[ok])) < 1e-3 * 2 * np.pi * 10
    hz = od.differentiate(y, TS, cutoff_hz=2010.6 / (2 * np.pi), family="laguerre")
    assert hz.shape == y.shape


@given(
    st.sampled_from(["jacobi", "laguerre", "hermite"]),
    st.integers(0, 2),
    st.integers(0, 2),
    st.floats(0.5, 6.0),
    st.floats(8.0, 60.0),
    st.sampled_from(["midpoint", "zoh", "foh", "trapezoidal"]),
)
def test_exactness_property_over_random_designs(family, order, N, alpha, samples, method):
    """Every discrete filter is exact for polynomials of degree <= order, whatever the design;
    with normalize="doe" up to the degree of exactness at its stated delay."""
    T = samples * TS
    kw = dict(N=N)
    if family in ("jacobi", "laguerre"):
        kw["alpha"] = alpha + order
    if family == "jacobi":
        kw["beta"] = 0.7 * alpha + order
    d = od.design(family, T=T / (4 if family == "laguerre" else 1), ts=TS, order=order, **kw)
    if method == "trapezoidal" and family == "jacobi":
        method = "midpoint"  # end points may be singular for alpha - order in (-1, 0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", od.WindowRoundingWarning)
        # exactness holds whatever the design, also for the under-sampled ones (singular
        # kernels on few trapezoidal taps) whose DesignWarning is true
        warnings.simplefilter("ignore", od.DesignWarning)
        for normalize in ("poly", "doe"):
            f = d.discretize(TS, order=order, method=method, normalize=normalize)
            deg = order if normalize == "poly" else f.differentiator.degree_of_exactness(order)
            m = f.moments(deg)
            expect = np.zeros(deg + 1)
            expect[order] = 1.0
            lag = np.abs(f.delay - np.arange(f.window) * TS)
            scale = [np.sum(np.abs(f.taps) * lag**j) / math.factorial(j) for j in range(deg + 1)]
            assert np.all(np.abs(m - expect) <= 1e-9 * np.array(scale) + 1e-300)


def test_delay_free_hermite_window_starts_at_lag_zero():
    """theta = mu / T moves with the truncation shift; the realised design stays delay-free."""
    d = od.Hermite(N=1, T=1e-3, mu=0.05, theta="delay-free")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        f = d.discretize(TS, order=1, method="trapezoidal")
    r = f.differentiator
    assert r.theta_mode == "delay-free" and r.delay == pytest.approx(0, abs=1e-15)
    assert r.mu < d.mu and f.delay == pytest.approx(0, abs=1e-15)
    # the kernel's mass before lag 0 is the truncation tolerance
    t = np.linspace(r.mu - 15 * r.T, 0, 20001)
    lost = np.trapezoid(np.abs(r.kernel_derivative(t, 1)), t)
    total = np.trapezoid(np.abs(r.kernel_derivative(np.linspace(r.mu - 15 * r.T, r.mu + 15 * r.T,
                                                                 200001), 1)),
                         np.linspace(r.mu - 15 * r.T, r.mu + 15 * r.T, 200001))
    assert lost / total == pytest.approx(1e-4, rel=0.05)


def test_zoh_and_foh_taps_of_a_singular_smoothing_kernel_are_exact():
    """Jacobi beta = -0.6 (g ~ (T - t)^-0.6 at the far end): the ZOH taps are differences of
    the step response and the FOH end cells are integrated by parts, so both equal QUADPACK's
    algebraic-weight quadrature of each cell (a 16-point Gauss rule was 1e-2 off there)."""
    from scipy import integrate

    d, ts, L = od.Jacobi(alpha=0.7, beta=-0.6, N=1, T=1.0), 0.1, 10
    zoh = d.discretize(ts, order=0, method="zoh", normalize=None).taps
    foh = d.discretize(ts, order=0, method="foh", normalize=None).taps
    ref_z, ref_f = np.zeros(L), np.zeros(L + 1)
    for i in range(L):
        lo, hi = i * ts, (i + 1) * ts
        wv = (0.7 if i == 0 else 0.0, -0.6 if i == L - 1 else 0.0)  # t^alpha (T-t)^beta

        def f(tau, w=lambda s: 1.0, i=i, lo=lo):
            tau = min(max(tau, 1e-14), 1 - 1e-14)
            div = (tau**0.7 if i == 0 else 1.0) * ((1 - tau) ** -0.6 if i == L - 1 else 1.0)
            return float(d.kernel(np.array([tau]))[0]) * w((tau - lo) / ts) / div

        q = dict(weight="alg", wvar=wv, epsabs=0, epsrel=1e-13, limit=200)
        ref_z[i] = integrate.quad(f, lo, hi, **q)[0]
        ref_f[i] += integrate.quad(lambda x: f(x, lambda s: 1 - s), lo, hi, **q)[0]
        ref_f[i + 1] += integrate.quad(lambda x: f(x, lambda s: s), lo, hi, **q)[0]
    assert np.max(np.abs(zoh - ref_z)) < 1e-11
    assert np.max(np.abs(foh - ref_f)) < 1e-11
