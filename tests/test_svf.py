"""State-variable filter (Corollary 3.1) and high-gain differentiator (3.24, Corollary 3.2)."""

from __future__ import annotations

import math
import subprocess
import warnings

import needs
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate

import orthodiff as od
from orthodiff.discrete import iir
from orthodiff.discrete.iir import laguerre_h, laguerre_state_space
from orthodiff.discrete.svf import HighGainDifferentiator

GCC = needs.GCC


def quiet(fn, *a, **k):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", iir.IIRDesignWarning)
        return fn(*a, **k)


def _ss_response(A, B, C, D, w):
    M = 1j * w[:, None, None] * np.eye(A.shape[0])[None] - A[None]
    sol = np.linalg.solve(M, np.broadcast_to(B.ravel(), (w.size, A.shape[0]))[..., None])
    return ((C[None] @ sol)[..., 0] + D.ravel()[None]).T


# ---------------------------------------------------------------------- Corollary 3.1


@pytest.mark.parametrize("alpha,N,theta", [(3, 1, "min-delay"), (2, 2, 0.4), (4, 0, "min-delay")])
def test_continuous_svf_outputs_are_the_laguerre_derivative_filters(alpha, N, theta):
    d = od.Laguerre(alpha=alpha, N=N, T=1e-2, theta=theta)
    orders = list(range(alpha + 1))
    A, B, C, D = laguerre_state_space(d, orders)
    w = np.array([0.5, 20.0, 300.0, 5000.0])
    H = _ss_response(A, B, C, D, w)
    for r, l in enumerate(orders):
        np.testing.assert_allclose(H[r], d.frequency_response(w, l), rtol=1e-9)
    # the literal (3.21b) in its unscaled controllable canonical form, outputs (3.22a) with the
    # index corrected: y_l = sum_m h_{N-m} / T^(abar-m) x_{m+l+1} (1-based x)
    T, abar = d.T, alpha + N + 1
    h = laguerre_h(d)
    A2 = np.diag(np.ones(abar - 1), 1)
    A2[-1] = [-math.comb(abar, m) / T ** (abar - m) for m in range(abar)]
    B2 = np.zeros(abar)
    B2[-1] = 1.0
    C2 = np.zeros((len(orders), abar))
    for r, l in enumerate(orders):
        for m in range(N + 1):
            C2[r, m + l] = h[N - m] / T ** (abar - m)
    H2 = _ss_response(A2, B2, C2, np.zeros(len(orders)), w)
    np.testing.assert_allclose(H2, H, rtol=1e-7)


@pytest.mark.parametrize("method", ["bilinear", "euler", "backward_diff", "zoh", "foh"])
def test_discrete_svf_equals_the_iir_filters_of_each_order(method):
    d = od.Laguerre(alpha=3, N=1, T=1e-2)
    ts = 5e-4
    s = quiet(d.state_variable_filter, ts, order=2, method=method)
    t = np.arange(2000) * ts
    y = np.sin(9 * t) + 0.3 * np.cos(40 * t) + t
    out = s.apply(y)
    assert out.shape == (3, y.size)
    w = np.array([1.0, 30.0, 400.0])
    for l in range(3):
        f = quiet(d.to_iir, ts, order=l, method=method)
        ref = f.apply(y)
        np.testing.assert_allclose(out[l], ref, rtol=0, atol=1e-9 * np.max(np.abs(ref)))
        np.testing.assert_allclose(s.frequency_response(w)[l], f.frequency_response(w),
                                   rtol=1e-8)
        assert math.isclose(s.delays[l], f.delay, rel_tol=1e-14, abs_tol=1e-18)
    assert s.matched == (method in ("bilinear", "zoh", "foh"))


def test_matched_derivatives_share_one_delay_on_polynomials():
    d = od.Laguerre(alpha=4, N=2, T=5e-3)
    ts = 2.5e-4
    s = d.state_variable_filter(ts, order=3)
    assert s.matched and s.orders == (0, 1, 2, 3) and s.delay == d.delay
    k = np.arange(4000)
    t = k * ts
    p = np.polynomial.Polynomial([0.3, -1.0, 2.0, 0.5], domain=[0, 1], window=[-1, 1])
    out = s.apply(p(t))
    tau = s.delay
    for l in range(4):
        ref = p.deriv(l)(t - tau) if l else p(t - tau)
        assert np.max(np.abs(out[l, -300:] - ref[-300:])) < 1e-7 * (1 + np.abs(ref[-300:]).max())


def test_apply_shape_axis_initial_and_nan():
    d = od.Laguerre(alpha=2, N=1, T=1e-2)
    s = d.state_variable_filter(1e-3, order=2)
    rng = np.random.default_rng(0)
    y = rng.normal(size=(2, 150, 3)).cumsum(axis=1)
    out = s.apply(y, axis=1)
    assert out.shape == (3, 2, 150, 3)
    np.testing.assert_allclose(out[:, 1, :, 2], s.apply(y[1, :, 2]), rtol=1e-12, atol=1e-12)
    c = np.full(40, -3.5)
    st_ = s.apply(c, initial="steady")
    np.testing.assert_allclose(st_[0], -3.5, rtol=1e-12)
    assert np.max(np.abs(st_[1:])) < 1e-10
    yb = y[0, :, 0].copy()
    yb[20] = np.inf
    ob = s.apply(yb, nan_policy="propagate")
    assert np.all(np.isnan(ob[:, 20:])) and np.all(np.isfinite(ob[:, :20]))
    with pytest.raises(ValueError, match="NaN or inf"):
        s.apply(yb)


def test_bad_input():
    with pytest.raises(ValueError, match="alpha=1.5.*integer"):
        od.Laguerre(alpha=1.5, N=0, T=1e-2).state_variable_filter(1e-3, order=1)
    with pytest.raises(ValueError, match="order=3.*alpha"):
        od.Laguerre(alpha=2, N=0, T=1e-2).state_variable_filter(1e-3, order=3)
    with pytest.raises(ValueError, match="method"):
        od.Laguerre(alpha=2, N=0, T=1e-2).state_variable_filter(1e-3, method="rk4")
    with pytest.warns(iir.UnstableIIRWarning):
        quiet_alias(od.Laguerre(alpha=2, N=0, T=1e-2).state_variable_filter, 3e-2,
                    method="euler")
    with pytest.raises(ValueError, match="Hurwitz"):
        HighGainDifferentiator(n=2, T=1e-2, coefficients=(-1.0, 1.0))
    with pytest.raises(ValueError, match="binom"):
        HighGainDifferentiator(n=2, T=1e-2, coefficients=(3.0, 2.0)).laguerre_equivalents()


def quiet_alias(fn, *a, **k):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", iir.AliasingWarning)
        return fn(*a, **k)


def test_error_norm_per_order():
    """One J per output, each equal to an independent quadrature (scipy.integrate.quad) of the
    same output's IIR realisation; error_norm() is one float (the highest order)."""
    from scipy import integrate

    d = od.Laguerre(alpha=3, N=1, T=1e-2)
    s = d.state_variable_filter(5e-4, order=2)
    J = s.error_norms()
    assert J.shape == (3,)
    assert isinstance(s.error_norm(), float) and s.error_norm() == J[2]
    assert s.error_norm(order=0) == J[0]
    with pytest.raises(ValueError, match="order=3"):
        s.error_norm(order=3)
    for l in range(3):
        f = d.to_iir(5e-4, order=l)
        shift = f.delay - d.delay

        def hd(w, f=f, shift=shift):
            return f.frequency_response(np.array([w]))[0] * np.exp(1j * w * shift)

        def hc(w, l=l):
            return d.frequency_response(np.array([w]), l)[0]

        top = math.pi / 5e-4
        num = integrate.quad(lambda w: abs(hd(w) - hc(w)) ** 2, 0, top, limit=400)[0]
        den = integrate.quad(lambda w: abs(hc(w)) ** 2, 0, top, limit=400)[0]
        ref = 10 * math.log10(num / den)
        assert abs(J[l] - ref) < 1e-4
        assert abs(J[l] - f.error_norm()) < 1e-6
    assert J[0] < J[1] < J[2] < -20


def test_max_order_is_a_deprecated_name_of_order():
    d = od.Laguerre(alpha=3, N=1, T=1e-2)
    with pytest.warns(DeprecationWarning, match="order"):
        old = d.state_variable_filter(1e-3, max_order=2)
    assert old.to_json() == d.state_variable_filter(1e-3, order=2).to_json()


# ---------------------------------------------------------------------- streaming & export


@settings(max_examples=40, deadline=None)
@given(cuts=st.lists(st.integers(0, 400), max_size=5), steps=st.integers(0, 4),
       initial=st.sampled_from(["zero", "steady"]))
def test_stream_any_chunking_equals_apply(cuts, steps, initial):
    d = od.Laguerre(alpha=3, N=1, T=1e-2)
    s = quiet(d.state_variable_filter, 1e-3, order=3)
    y = np.sin(np.arange(400) * 0.03) + 2.0
    ref = s.apply(y, initial=initial)
    r = s.stream(initial=initial)
    pieces, pos = [], 0
    for c in sorted(cuts):
        if c > pos:
            pieces.append(r.process(y[pos:c]))
            pos = c
    for _ in range(steps):
        if pos < y.size:
            v = r.step(y[pos])
            assert v.shape == (4,)
            pieces.append(v[:, None])
            pos += 1
    pieces.append(r.process(y[pos:]))
    out = np.concatenate(pieces, axis=1)
    scale = np.max(np.abs(ref), axis=1, keepdims=True)
    assert np.all(np.abs(out - ref) <= 1e-12 * scale)


@pytest.mark.needs_gcc
def test_c_export_all_orders_and_highest(tmp_path):
    d = od.Laguerre(alpha=5, N=0, T=2.8e-3)
    s = d.state_variable_filter(1e-4, order=3)
    src = s.to_c("svf3")
    h = src["svf3.h"]
    assert "void svf3_step_all(svf3_state *s, double x, double out[SVF3_NOUT]);" in h
    assert "double svf3_step(svf3_state *s, double x);" in h
    for k, v in src.items():
        (tmp_path / k).write_text(v)
    rng = np.random.default_rng(5)
    y = np.cumsum(rng.normal(size=2000)) * 1e-2
    (tmp_path / "in.txt").write_text("\n".join(repr(float(v)) for v in y))
    (tmp_path / "main.c").write_text(r"""
#include <stdio.h>
#include "svf3.h"
int main(void) {
    svf3_state a, b; double x, out[SVF3_NOUT]; int i;
    FILE *fp = fopen("in.txt", "r");
    svf3_init(&a); svf3_init(&b);
    while (fscanf(fp, "%lf", &x) == 1) {
        svf3_step_all(&a, x, out);
        for (i = 0; i < SVF3_NOUT; ++i) printf("%.17g ", out[i]);
        printf("%.17g\n", svf3_step(&b, x));
    }
    fclose(fp);
    return 0;
}
""")
    subprocess.run([GCC, "-std=c99", "-O2", "-Wall", "-Werror", "-o", "run", "main.c",
                    "svf3.c"], cwd=tmp_path, check=True, capture_output=True)
    res = subprocess.run([str(tmp_path / "run")], cwd=tmp_path, check=True,
                         capture_output=True, text=True)
    c_out = np.array([[float(v) for v in line.split()] for line in res.stdout.splitlines()]).T
    py = s.apply(y)
    scale = np.max(np.abs(py), axis=1, keepdims=True)
    assert np.all(np.abs(c_out[:4] - py) <= 1e-12 * scale)
    np.testing.assert_array_equal(c_out[4], c_out[3])


# ---------------------------------------------------------------------- high gain


@pytest.mark.parametrize("n", [1, 2, 3, 5])
def test_corollary_3_2_transfer_functions(n):
    T = 4e-3
    hg = HighGainDifferentiator(n=n, T=T)
    w = np.array([0.2, 30.0, 250.0, 4000.0])
    H = hg.frequency_response(w)
    eq = hg.laguerre_equivalents()
    assert len(eq) == n
    for m, (d, k) in enumerate(eq, start=1):
        assert (d.alpha, d.N, k) == (m - 1, n - m, m - 1)
        np.testing.assert_allclose(H[m - 1], d.frequency_response(w, k), rtol=1e-11)
    # the state-space matrices (3.24b) give the same responses (a dense solve, less accurate)
    A, B, C, D = hg.state_space()
    if n <= 3:
        np.testing.assert_allclose(_ss_response(A, B, C, D, w), H, rtol=1e-8)
    delays = hg.delays()
    assert all(abs(v) < 1e-15 for v in delays[:-1])
    assert math.isclose(delays[-1], n * T, rel_tol=1e-12)  # "the delay is T n"
    assert math.isclose(eq[-1][0].delay, n * T, rel_tol=1e-12)


def test_corollary_3_2_time_domain_exponential_convergence():
    """|x_m(t) - int_0^t g_m^(m-1)(t - tau) f(tau) dtau| < k1 exp(-k2 t) for arbitrary x0."""
    n, T = 3, 1e-2
    hg = HighGainDifferentiator(n=n, T=T)
    t = np.linspace(0.0, 0.6, 24001)
    f = np.sin(7 * t) + 0.5 * t**2
    x0 = np.array([2.0, -30.0, 500.0])
    X = hg.simulate(t, f, x0=x0)
    eq = hg.laguerre_equivalents()
    errs = []
    for tk in (0.05, 0.1, 0.2, 0.4):
        k = int(round(tk / (t[1] - t[0])))
        row = []
        for m, (d, order) in enumerate(eq, start=1):
            conv = integrate.quad(
                lambda tau, d=d, order=order, tk=tk: d.kernel_derivative(tk - tau, order)
                * (math.sin(7 * tau) + 0.5 * tau**2), 0.0, tk, limit=400, epsabs=1e-12)[0]
            row.append(abs(X[m - 1, k] - conv))
        errs.append(max(row))
    # exponential decay of the initial-condition error (down to the simulation accuracy)
    assert errs[0] > 1e-3
    assert errs[1] < 0.05 * errs[0] and errs[2] < 1e-3 * errs[0]
    assert errs[3] < 1e-6


def test_high_gain_discretisation_and_general_coefficients():
    hg = HighGainDifferentiator(n=3, T=1e-2)
    s = hg.discretize(5e-4)
    assert s.orders == (0, 1, 2) and not s.matched
    np.testing.assert_allclose(s.delays, hg.delays(), atol=1e-18)
    w = np.array([1.0, 20.0])
    hd = s.frequency_response(w) * np.exp(1j * np.outer(np.array(s.delays)
                                                         - np.array(hg.delays()), w))
    np.testing.assert_allclose(hd, hg.frequency_response(w), rtol=2e-3)
    # a non-binomial Hurwitz polynomial: the state still estimates f, f', f'' at low frequency
    g = HighGainDifferentiator(n=3, T=1e-2, coefficients=(2.0, 2.0, 1.0))
    assert not g.binomial
    H = g.frequency_response(np.array([1e-3]))
    np.testing.assert_allclose(H[:, 0] / np.array([1, 1e-3j, (1e-3j) ** 2]), 1.0, atol=1e-4)
    # its delays: the low-frequency phase of each state
    dl = g.delays()
    wl = 1e-2
    Hl = g.frequency_response(np.array([wl]))[:, 0]
    for m in range(3):
        assert abs(-np.angle(Hl[m] / (1j) ** m) / wl - dl[m]) < 1e-6
