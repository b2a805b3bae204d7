"""Error norm J (3.12): converged quadrature, alignment, thesis / toolbox numbers."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate

import orthodiff as od
from orthodiff.discrete.analysis import error_norm, error_spectrum
from orthodiff.discrete.fir import FIRFilter


def reference_J(filt, omega=None):
    """Independent evaluation of (3.12): adaptive scipy quad on sub-intervals of the band,
    the discrete response written out tap by tap."""
    parent = filt.differentiator
    ts = filt.ts
    omega = math.pi / ts if omega is None else omega
    taps = np.asarray(filt.taps)
    lags = np.arange(taps.size) * ts + (parent.delay - filt.delay)

    def hd(w):
        return np.sum(taps * np.exp(-1j * w * lags))

    def hc(w):
        return parent.frequency_response(np.array([w]), filt.order)[0]

    edges = np.linspace(0.0, omega, 17)
    den = sum(
        integrate.quad(lambda w: abs(hc(w)) ** 2, a, b, limit=100, epsabs=0, epsrel=1e-10)[0]
        for a, b in zip(edges[:-1], edges[1:])
    )
    # the error integrand is ~1e-10 of the signal one: an absolute tolerance of 1e-19 den
    num = sum(
        integrate.quad(
            lambda w: abs(hd(w) - hc(w)) ** 2, a, b, limit=100, epsabs=1e-19 * den, epsrel=1e-9
        )[0]
        for a, b in zip(edges[:-1], edges[1:])
    )
    return num / den


FILTERS = [
    lambda: od.Jacobi(alpha=35, beta=36, N=0, T=22 * 5e-3).discretize(5e-3, order=0),
    lambda: od.Jacobi(alpha=3, beta=3, N=1, T=3.6e-3).discretize(2e-4, order=1),
    lambda: od.Jacobi(alpha=2, beta=2, N=1, T=20e-3).discretize(1e-3, order=2, normalize="moment"),
    lambda: od.Laguerre(alpha=3, N=1, T=0.6e-3).discretize(2e-4, order=1),
    lambda: od.Hermite(N=1, T=0.9e-3, mu=20e-3).discretize(2e-4, order=1, method="trapezoidal"),
]


@pytest.mark.parametrize("make", FILTERS)
def test_error_norm_agrees_with_adaptive_quadrature(make):
    f = make()
    J = error_norm(f, db=False)
    ref = reference_J(f)
    assert J == pytest.approx(ref, rel=1e-6)
    assert error_norm(f) == pytest.approx(10 * math.log10(ref), abs=1e-5)


def test_error_norm_quadrature_converged_under_refinement():
    f = od.Jacobi(alpha=3, beta=3, N=1, T=0.1).discretize(1e-3, order=1)  # 100 taps
    assert f.window == 100
    a = error_norm(f, db=False)
    b = error_norm(f, db=False, rtol=1e-11)
    assert a == pytest.approx(b, rel=1e-7)


@pytest.mark.thesis
def test_table_5_1_and_reference_toolbox_values():
    # alpha=35, beta=36, N=0, wc=500 rad/s, ts=5 ms, mid-point. The toolbox's
    # get_discretizationError gives -91.2 dB with a 22-sample window and -82.3 dB with the
    # 21 samples its flooring produces; (3.12) as defined gives the same numbers.
    ts = 5e-3
    d = od.Jacobi.from_cutoff(500.0, alpha=35, beta=36, N=0)
    assert d.T / ts == pytest.approx(21.394, abs=1e-3)
    j22 = error_norm(d.with_params(T=22 * ts).discretize(ts, order=0))
    j21 = error_norm(d.with_params(T=21 * ts).discretize(ts, order=0))
    assert j22 == pytest.approx(-91.2, abs=0.1)
    assert j21 == pytest.approx(-82.3, abs=0.1)
    # the thesis' -99.3 dB is not reproduced by (3.12): it is 8 dB lower
    assert j22 > -99.3 + 5
    # mirrored parameters give the same norm (Table 5.1 lists equal values)
    j22m = error_norm(od.Jacobi(alpha=36, beta=35, N=0, T=22 * ts).discretize(ts, order=0))
    assert j22m == pytest.approx(j22, abs=1e-6)


@pytest.mark.parametrize("normalize", ["poly", "moment", None])
def test_normalisations_all_evaluate(normalize):
    d = od.Jacobi(alpha=3, beta=3, N=1, T=20e-3)
    f = d.discretize(1e-3, order=1, normalize=normalize)
    J = error_norm(f)
    assert -80 < J < -20
    assert J == pytest.approx(10 * math.log10(reference_J(f)), abs=1e-4)


def test_half_sample_alignment_is_what_makes_the_midpoint_rule_accurate():
    d = od.Jacobi(alpha=4, beta=4, N=0, T=40e-3)
    f = d.discretize(1e-3, order=0)
    hd, hc = error_spectrum(f, np.array([5.0, 20.0]))
    np.testing.assert_allclose(hd, hc, rtol=1e-5)
    # dropping the half-sample shift leaves a phase error ~ w ts / 2
    raw = f.frequency_response(np.array([20.0]))
    assert abs(raw[0] - hc[1]) / abs(hc[1]) == pytest.approx(20.0 * 1e-3 / 2, rel=0.05)
    # the filter's method delegates to the same function
    assert f.error_norm() == error_norm(f)


def test_omega_and_db_options():
    f = od.Laguerre(alpha=3, N=1, T=0.6e-3).discretize(2e-4, order=1)
    Jn = error_norm(f, db=False)
    J_half = error_norm(f, omega=math.pi / 2e-4 / 2, db=False)
    assert 0 < J_half < Jn  # aliasing error concentrates near Nyquist
    assert J_half == pytest.approx(reference_J(f, omega=math.pi / 2e-4 / 2), rel=1e-6)


def test_error_norm_bad_inputs():
    f = FIRFilter(taps=[0.5, 0.5], ts=1e-3, order=0, delay=0.5e-3)
    with pytest.raises(ValueError, match="no continuous parent"):
        error_norm(f)
    g = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=0)
    with pytest.raises(ValueError, match="omega"):
        error_norm(g, omega=-1.0)


def test_error_norm_decreases_with_finer_sampling():
    d = od.Jacobi(alpha=3, beta=3, N=1, T=10e-3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        js = [error_norm(d.discretize(10e-3 / L, order=1)) for L in (10, 20, 40)]
    assert js[0] > js[1] > js[2]


# --------------------------------------------------------------- O(L log L) responses (item 15)
def _direct_response(taps, ts, w, shift=0.0):
    """The former evaluation: the whole (frequencies x taps) phase matrix, cos/sin summed."""
    ph = np.multiply.outer(np.asarray(w, float), np.arange(len(taps)) * ts + shift)
    return np.cos(ph) @ taps - 1j * (np.sin(ph) @ taps)


@settings(max_examples=30, deadline=None)
@given(L=st.integers(1, 700), M=st.integers(1, 700), seed=st.integers(0, 2**32 - 1),
       span=st.sampled_from([1.0, 2.0, 7.5]), shift=st.sampled_from([0.0, 5e-4, -3.2e-3]))
def test_fir_response_equals_the_direct_sum(L, M, seed, span, shift):
    """FFT + interpolation (from 128 taps and frequencies) and the blocked direct sum equal
    the full phase-matrix sum to rounding, for any frequency (negative, beyond Nyquist)."""
    from orthodiff.discrete.analysis import fir_response

    rng = np.random.default_rng(seed)
    ts = 1e-3
    taps = rng.standard_normal(L)
    w = rng.uniform(-span, span, M) * np.pi / ts
    w[: min(M, 3)] = [0.0, np.pi / ts, 2 * np.pi / (8 * ts)][: min(M, 3)]  # grid points too
    got = fir_response(taps, ts, w, shift)
    want = _direct_response(taps, ts, w, shift)
    assert got.shape == w.shape
    assert np.abs(got - want).max() <= 1e-12 * np.abs(taps).sum()


def test_frequency_responses_of_fir_and_recursive_use_the_fast_path():
    f = od.Jacobi(alpha=3, beta=3, N=1, T=0.5).discretize(1e-3, order=1)  # 500 taps
    w = np.linspace(0.0, np.pi / 1e-3, 3000).reshape(3, 1000)
    h = f.frequency_response(w)
    assert h.shape == (3, 1000)
    assert np.abs(h - _direct_response(f.taps, 1e-3, w)).max() < 1e-12 * np.abs(f.taps).sum()
    r = od.Jacobi(alpha=3, beta=3, N=1, T=0.2).to_recursive(1e-3, order=1)
    q = r.quantized_taps
    assert np.allclose(r.frequency_response(w[0]), _direct_response(q, 1e-3, w[0]),
                       rtol=0, atol=1e-12 * np.abs(q).sum())


def test_fir_response_memory_stays_bounded():
    """1e5 taps at 5e4 frequencies: the phase matrix would take 40 GB."""
    import tracemalloc

    from orthodiff.discrete.analysis import fir_response

    taps = np.random.default_rng(1).standard_normal(100_000)
    w = np.linspace(0.0, np.pi, 50_000)
    tracemalloc.start()
    h = fir_response(taps, 1.0, w)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 200e6, peak
    idx = [0, 12_345, 49_999]
    assert np.allclose(h[idx], _direct_response(taps, 1.0, w[idx]), rtol=0,
                       atol=1e-12 * np.abs(taps).sum())


def _former_error_norm(filt):
    """The former algorithm: one global Gauss-Legendre rule (doubled to 1e-7) with the direct
    response, for filters short enough for it."""
    from scipy.special import roots_legendre

    parent = filt.differentiator
    omega = math.pi / filt.ts
    shift = parent.delay - filt.delay
    M = int(min(max(32, 0.6 * filt.window * filt.ts * omega + 24), 1 << 16))
    prev = None
    while True:
        x, wq = roots_legendre(M)
        w = 0.5 * omega * (x + 1.0)
        hd = _direct_response(filt.taps, filt.ts, w, shift)
        hc = parent.frequency_response(w, filt.order)
        J = (np.abs(hd - hc) ** 2 @ wq) / (np.abs(hc) ** 2 @ wq)
        if prev is not None and abs(J - prev) <= 1e-7 * J:
            return J
        prev, M = J, 2 * M


@pytest.mark.parametrize("make", [
    lambda: od.Jacobi(alpha=3, beta=3, N=1, T=0.3).discretize(1e-3, order=1),       # 300 taps
    lambda: od.Jacobi(alpha=2, beta=5, N=2, T=0.5).discretize(1e-3, order=2),       # 500 taps
    lambda: od.Laguerre(alpha=3, N=1, T=2e-2).discretize(1e-3, order=1),            # 350 taps
    lambda: od.Jacobi(alpha=4, beta=4, N=0, T=0.4).discretize(1e-3, order=0, method="foh"),
])
def test_error_norm_of_long_windows_equals_the_former_algorithm(make):
    f = make()
    assert f.window >= 300
    assert error_norm(f, db=False) == pytest.approx(_former_error_norm(f), rel=5e-7)


def test_error_norm_golden_values_of_long_windows():
    """J of 1000- and 3000-tap filters as the former O(L^2) code computed them (0.66 s and
    13.7 s then; a fraction of a second now)."""
    for L, old in ((1000, -135.60879858606734), (3000, -159.464989239192)):
        f = od.Jacobi(alpha=3, beta=3, N=1, T=L * 1e-3).discretize(1e-3, order=1)
        assert f.error_norm() == pytest.approx(old, abs=1e-5)  # dB: J to 2e-6 relative


def test_composite_rule_beyond_1024_nodes_integrates_oscillations():
    from orthodiff.discrete.analysis import _leggauss

    for M in (1000, 1025, 5000, 40_000):
        x, wq = _leggauss(M)
        assert x.size >= M and np.all(np.diff(x) > 0) and abs(wq.sum() - 2.0) < 1e-13
        k = 0.25 * M  # about M / 12 periods over [-1, 1]
        assert np.cos(k * x) @ wq == pytest.approx(2 * math.sin(k) / k, abs=1e-12)
