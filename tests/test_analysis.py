"""Error norm J (3.12): converged quadrature, alignment, thesis / toolbox numbers."""

from __future__ import annotations

import math
import re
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


# ------------------------------------------------ mutation holes of analysis.py (issue 15)
# docs/mutation.md, "discrete/analysis.py against tests/test_analysis.py": H1-H9.
from orthodiff.discrete.analysis import error_norm_of_responses, fir_response  # noqa: E402


class _FlatDesign:
    """A continuous 'design' whose target response ``(i w)^n G(w)`` is 1 at every frequency:
    J of a discrete response ``Hd`` is then ``mean |Hd - 1|^2`` over the band."""

    delay = 0.0
    T = 1e-3
    support = (0.0, 1e-3)

    def __init__(self, value=1.0):
        self.value = value

    def frequency_response(self, w, n=0):
        return np.full(np.shape(w), self.value, dtype=complex)


class _DuckFilter:
    """Only the attributes error_norm documents: frequency_response, delay, ts, order and
    differentiator (not a DiscreteFilter)."""

    def __init__(self, differentiator, response, ts=1e-3, order=0, delay=0.0):
        self.differentiator = differentiator
        self._response = response
        self.ts, self.order, self.delay = ts, order, delay

    def frequency_response(self, w):
        return self._response(np.asarray(w, dtype=float))


class _NoParent:
    ts, order, delay = 1e-3, 0, 0.0

    def frequency_response(self, w):
        return np.ones(np.shape(w), dtype=complex)


# J of Hd = 1 + eps cos(k w) against 1 on [0, Omega]: eps^2 (1/2 + sin(2 k Omega) / (4 k Omega))
_EPS, _K, _TS = 1e-4, 0.05, 1e-3
_OMEGA = math.pi / _TS


def _ripple_exact(eps=_EPS, k=_K, omega=_OMEGA):
    return eps**2 * (0.5 + math.sin(2 * k * omega) / (4 * k * omega))


def _ripple_filter():
    return _DuckFilter(_FlatDesign(), lambda w: 1.0 + _EPS * np.cos(_K * w), ts=_TS)


def _ripple_rule(M, eps=_EPS, k=_K, omega=_OMEGA):
    """J of the ripple by one M-node Gauss-Legendre rule (numpy's, not the library's)."""
    x, wq = np.polynomial.legendre.leggauss(M)
    w = 0.5 * omega * (x + 1.0)
    return float((eps * np.cos(k * w)) ** 2 @ wq / wq.sum())


def test_fir_response_keeps_the_shape_of_2d_w_on_the_direct_path():
    """H1: fewer than 128 taps: the direct sum; a (3, 40) w gives a (3, 40) response."""
    taps = np.random.default_rng(3).standard_normal(50)
    w = np.linspace(-4000.0, 4000.0, 120).reshape(3, 40)
    h = fir_response(taps, 1e-3, w, 2e-4)
    assert h.shape == (3, 40)
    np.testing.assert_allclose(h, _direct_response(taps, 1e-3, w, 2e-4), rtol=0,
                               atol=1e-12 * np.abs(taps).sum())


def test_fir_response_non_finite_frequencies_on_the_fft_path_give_nan_without_warnings():
    """H2: 200 taps x 200 frequencies (FFT path) with inf, -inf, nan and grid points (0,
    +-Nyquist, 2 pi / ts): NaN in both parts exactly at the non-finite entries, the direct sum
    elsewhere, and no warning (no cast of NaN to int, no division by a zero distance)."""
    rng = np.random.default_rng(5)
    ts = 1e-3
    taps = rng.standard_normal(200)
    w = rng.uniform(-2, 2, 200) * np.pi / ts
    w[:4] = [0.0, np.pi / ts, -np.pi / ts, 2 * np.pi / ts]
    bad = np.zeros(200, bool)
    bad[[10, 50, 51, 199]] = True
    w[[10, 50, 51, 199]] = [np.inf, -np.inf, np.nan, np.nan]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for shift in (0.0, 3e-4):
            h = fir_response(taps, ts, w, shift)
            assert h.shape == (200,)
            # the direct sum (20 taps) gives the same NaNs, silently as well
            short = fir_response(taps[:20], ts, w, shift)
            assert np.array_equal(np.isnan(short.real) & np.isnan(short.imag), bad)
            assert np.array_equal(np.isnan(h.real), bad)
            assert np.array_equal(np.isnan(h.imag), bad)
            assert np.abs(h[~bad] - _direct_response(taps, ts, w[~bad], shift)).max() \
                <= 1e-12 * np.abs(taps).sum()


def test_duck_typed_filter_with_the_documented_attributes_and_zero_error():
    """H3: an object with only frequency_response, delay, ts, order, differentiator works; its
    response equals the parent's exactly (same delay), so J = 0 and -inf dB."""
    d = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2)
    duck = _DuckFilter(d, lambda w: d.frequency_response(w, 1), order=1, delay=d.delay)
    assert error_norm(duck, db=False) == 0.0
    assert error_norm(duck) == -math.inf
    # the same class with a response off by 1 %: J = 1e-4, -40 dB
    off = _DuckFilter(d, lambda w: 1.01 * d.frequency_response(w, 1), order=1, delay=d.delay)
    assert error_norm(off, db=False) == pytest.approx(1e-4, rel=1e-9)
    assert error_norm(off) == pytest.approx(-40.0, abs=1e-7)


def test_duck_typed_filter_without_differentiator_is_refused_naming_it():
    """H3/H7: no ``differentiator`` attribute at all: the documented ValueError, not an
    AttributeError, and the message says what J compares."""
    msg = (r"has no continuous parent \(filt\.differentiator is None\); the error norm "
           r"\(3\.12\) compares a discrete filter with its continuous differentiator")
    with pytest.raises(ValueError, match=msg):
        error_norm(_NoParent())
    with pytest.raises(ValueError, match=msg):
        error_spectrum(_NoParent(), [1.0])


def _reference_J_of_response(filt, omega=None):
    """(3.12) by scipy quad on 16 sub-intervals, from ``filt.frequency_response`` aligned by
    ``exp(-i w (parent.delay - filt.delay))`` (any realisation, not only FIR)."""
    parent = filt.differentiator
    omega = math.pi / filt.ts if omega is None else omega
    shift = parent.delay - filt.delay

    def hd(w):
        return np.exp(-1j * w * shift) * filt.frequency_response(np.array([w]))[0]

    def hc(w):
        return parent.frequency_response(np.array([w]), filt.order)[0]

    edges = np.linspace(0.0, omega, 17)
    den = sum(integrate.quad(lambda w: abs(hc(w)) ** 2, a, b, limit=100, epsabs=0,
                             epsrel=1e-10)[0] for a, b in zip(edges[:-1], edges[1:]))
    num = sum(integrate.quad(lambda w: abs(hd(w) - hc(w)) ** 2, a, b, limit=100,
                             epsabs=1e-16 * den, epsrel=1e-9)[0]
              for a, b in zip(edges[:-1], edges[1:]))
    return num / den


@pytest.mark.parametrize("make", [
    lambda: od.Laguerre(alpha=3, N=1, T=1e-2).to_iir(5e-4, order=1),
    lambda: od.Jacobi(alpha=3, beta=3, N=1, T=0.05).to_recursive(1e-3, order=1),
])
def test_error_norm_of_non_fir_realisations_agrees_with_adaptive_quadrature(make):
    """H4: the generic path exp(-i w shift) * filt.frequency_response(w): an IIR filter (shift
    0) and a recursive Jacobi filter (shift ts / 2, the mid-point rule's half sample)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the Laguerre IIR's aliasing warning
        f = make()
    J = error_norm(f, db=False)
    assert J == pytest.approx(_reference_J_of_response(f), rel=1e-6)
    omega = 0.3 * math.pi / f.ts
    assert error_norm(f, db=False, omega=omega) == pytest.approx(
        _reference_J_of_response(f, omega), rel=1e-6)


def test_error_norm_hands_filters_with_their_own_norm_their_options():
    """H4: the state-variable filter defines J itself; error_norm passes it db and omega."""
    s = od.Laguerre(alpha=3, N=1, T=1e-2).state_variable_filter(5e-4, order=2)
    for kw in ({}, {"db": False}, {"omega": 2000.0}, {"db": False, "omega": 2000.0}):
        assert error_norm(s, **kw) == s.error_norm(**kw)
    values = {error_norm(s), error_norm(s, db=False), error_norm(s, omega=2000.0),
              error_norm(s, db=False, omega=2000.0)}
    assert len(values) == 4  # every option changes the value, so none may be dropped


def test_error_norm_default_rtol_converges_where_a_loose_one_does_not():
    """H5: Hd = 1 + eps cos(k w) against 1 up to Nyquist: the 32- and 64-node start rules are
    far off (k Omega = 157 rad), so the default rtol (1e-7) must refine to the exact J while
    rtol = 0.5 (or 1) stops at 64 nodes; the criterion is relative (J = 5e-9 here)."""
    exact = _ripple_exact()
    assert abs(_ripple_rule(64) - exact) > 0.1 * exact  # the refinement is needed
    f = _ripple_filter()
    assert error_norm(f, db=False) == pytest.approx(exact, rel=1e-9)
    assert error_norm(f) == pytest.approx(10 * math.log10(exact), abs=1e-8)
    assert error_norm_of_responses(lambda w: (1.0 + _EPS * np.cos(_K * w), np.ones_like(w)),
                                   _OMEGA) == pytest.approx(exact, rel=1e-9)
    for loose in (0.5, 1.0):
        assert error_norm(f, db=False, rtol=loose) == pytest.approx(_ripple_rule(64), rel=1e-9)
        J = error_norm_of_responses(lambda w: (1.0 + _EPS * np.cos(_K * w), np.ones_like(w)),
                                    _OMEGA, rtol=loose)
        assert J == pytest.approx(_ripple_rule(64), rel=1e-9)
        assert abs(J - exact) > 0.1 * exact


def test_max_nodes_caps_the_rule_and_its_value_is_returned():
    """H5: rtol unreachable: the rule at the cap is returned (max_nodes below the start:
    the start rule alone), from error_norm and from error_norm_of_responses."""
    f = _ripple_filter()
    for cap, M in ((1, 32), (32, 32), (64, 64), (128, 128)):
        assert error_norm(f, db=False, rtol=1e-15, max_nodes=cap) == pytest.approx(
            _ripple_rule(M), rel=1e-12)
        J = error_norm_of_responses(
            lambda w: (1.0 + _EPS * np.cos(_K * w), np.ones_like(w)), _OMEGA, rtol=1e-15,
            start_nodes=32, max_nodes=cap)
        assert type(J) is float
        assert J == pytest.approx(_ripple_rule(M), rel=1e-12)


@pytest.mark.parametrize("start, sizes", [
    (32, [32 << i for i in range(7)]),          # 64 times the start
    (4096, [4096 << i for i in range(5)]),      # at most 65536
    (32768, [32768, 65536, 131072]),            # but two doublings at least
])
def test_default_node_cap_is_as_documented(start, sizes):
    """H5: never converging (cos(1e6 w) on [0, 1] is resolved by none of the rules), the rules
    tried double from the start to the documented default cap."""
    seen = []

    def responses(w):
        seen.append(w.size)
        return 1.0 + np.cos(1e6 * w), np.ones_like(w)

    J = error_norm_of_responses(responses, 1.0, rtol=1e-300, start_nodes=start)
    assert seen == sizes
    assert type(J) is float and 0.0 < J < 2.0


_UNDEFINED = r"vanishes or is not finite on \[0, omega=1\.0\]; J \(3\.12\) is undefined"


@pytest.mark.parametrize("responses", [
    lambda w: (w, 0.0 * w),                                        # vanishes
    lambda w: (np.zeros_like(w), np.full_like(w, 1e200)),          # |Hc|^2 overflows
    lambda w: (np.full_like(w, np.inf), np.full_like(w, np.inf)),  # inf - inf
    lambda w: (np.full_like(w, np.nan), np.ones_like(w)),
])
def test_vanishing_or_non_finite_response_is_refused_without_warnings(responses):
    """H6: the documented ValueError naming the response, and no RuntimeWarning before it."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match="^the continuous response " + _UNDEFINED):
            error_norm_of_responses(responses, 1.0)
        with pytest.raises(ValueError, match="^the test's target " + _UNDEFINED):
            error_norm_of_responses(responses, 1.0, what="the test's target")


def test_error_norm_names_the_parent_whose_response_vanishes():
    """H6: error_norm's message names the continuous design."""
    parent = _FlatDesign(0.0)
    f = _DuckFilter(parent, lambda w: np.ones_like(w, dtype=complex), ts=1e-3)
    with pytest.raises(ValueError, match=re.escape(
            f"the continuous response of {parent!r} vanishes or is not finite on "
            f"[0, omega={math.pi / 1e-3!r}]")):
        error_norm(f)


def test_bad_omega_and_rtol_messages_name_the_parameter():
    """H7: the message names the argument and its value."""
    g = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=0)
    ones = lambda w: (np.ones_like(w), np.ones_like(w))  # noqa: E731
    with pytest.raises(ValueError, match=r"^omega=-1\.0 must be > 0"):
        error_norm(g, omega=-1.0)
    with pytest.raises(ValueError, match=r"^omega=-1\.0 must be > 0"):
        error_norm_of_responses(ones, -1.0)
    with pytest.raises(ValueError, match=r"^rtol=0 must be > 0"):
        error_norm_of_responses(ones, 1.0, rtol=0)
    with pytest.raises(ValueError, match=r"^rtol=0\.0 must be > 0"):
        error_norm(g, rtol=0.0)


def test_error_norm_of_responses_returns_float_or_array_for_stacked_responses():
    """H8: scalar responses give a float; responses with a leading axis an array of the
    per-row J, each converged."""
    rows = [lambda w: 1.0 + _EPS * np.cos(_K * w), lambda w: 1.1 * np.ones_like(w)]
    single = [error_norm_of_responses(lambda w, r=r: (r(w), np.ones_like(w)), _OMEGA)
              for r in rows]
    assert all(type(J) is float for J in single)
    assert single == pytest.approx([_ripple_exact(), 0.01], rel=1e-9)
    J = error_norm_of_responses(
        lambda w: (np.stack([r(w) for r in rows]), np.ones((2, w.size))), _OMEGA)
    assert isinstance(J, np.ndarray) and J.shape == (2,)
    np.testing.assert_allclose(J, single, rtol=1e-9)


def test_fir_subclass_overriding_frequency_response_is_used():
    """H9: an FIRFilter subclass with its own frequency_response is not replaced by the taps'
    fast response."""

    class Doubled(FIRFilter):
        def frequency_response(self, w):
            return 2.0 * super().frequency_response(w)

    f = od.Jacobi(alpha=3, beta=3, N=1, T=2e-2).discretize(1e-3, order=1)
    g = Doubled(taps=f.taps, ts=f.ts, order=f.order, delay=f.delay, method=f.method,
                normalize=f.normalize, differentiator=f.differentiator)
    w = np.array([10.0, 300.0, 2000.0])
    hd_f, hc_f = error_spectrum(f, w)
    hd_g, hc_g = error_spectrum(g, w)
    np.testing.assert_allclose(hd_g, 2.0 * hd_f, rtol=1e-13)
    np.testing.assert_array_equal(hc_g, hc_f)
    assert error_norm(g, db=False) == pytest.approx(
        _reference_J_of_response(g), rel=1e-6)


@pytest.mark.parametrize("L", [137, 140, 256])
def test_fir_response_around_nyquist_for_odd_and_even_fft_lengths(L):
    """The FFT length is a fast length >= 8 L, odd for 137 or 140 taps (1125 points): the
    stencils of frequencies near Nyquist reach the last rfft bin from both sides and must
    use the conjugate symmetry only above K / 2."""
    from scipy.fft import next_fast_len

    assert next_fast_len(8 * L, real=True) % 2 == (L in (137, 140))
    rng = np.random.default_rng(L)
    ts = 1e-3
    taps = rng.standard_normal(L)
    w = np.pi / ts * (1.0 + np.linspace(-0.05, 0.05, 201))  # Nyquist in the middle
    got = fir_response(taps, ts, w)
    assert np.abs(got - _direct_response(taps, ts, w)).max() <= 1e-12 * np.abs(taps).sum()
