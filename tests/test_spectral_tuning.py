"""Tuning whose cost does not grow with the record (issue 12, item 4): kappa_P (3.29) and the
risk from the record's spectrum (:class:`orthodiff.tuning.measures.SignalSpectrum`), checked
against the time-domain measures, and the tuner on long records against the time-domain tuner.

Tolerances.  :meth:`SignalSpectrum.kappa_p` is the time-domain kappa_P rewritten exactly
(the full convolution's energy from the autocorrelation, minus the 2 (L - 1) edge outputs),
so the two differ by rounding only: the FFT autocorrelation carries an absolute error of a
few ``eps log2(n) r_y[0]`` per lag, which the ``2L - 1`` lags weigh by ``|h|_1^2``; relative
to the valid outputs' energy (at least ``kappa r_y[0] / 2`` here) that is far below the
``1e-9`` asserted.  The plain periodogram estimate (no edge terms) differs by the edges: the
bound ``(L - 1) / n * max(y^2) / mean(y^2) * (2 |h|_1^2 + kappa)`` is derived in
:func:`test_periodogram_kappa_within_the_edge_bound` and asserted as such.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import assume, given, reject, settings
from hypothesis import strategies as st

import orthodiff as od
from orthodiff.tuning import SearchOptions, autotune, measures
from orthodiff.tuning.measures import (
    SignalSpectrum,
    derivative_risk,
    derivative_rmse_interval,
    kappa_p,
    use_spectrum,
)

FAST = SearchOptions(n_starts=2, n_local=1, maxiter=12)


def _signal(kind: str, n: int, ts: float, seed: int, f_rel: float, offset: float):
    """A record of ``n`` samples: a tone (frequency ``f_rel`` of Nyquist), a linear chirp up
    to it, white noise, or a noisy step; plus an offset."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * ts
    wn = math.pi / ts
    if kind == "tone":
        y = 3.0 * np.sin(f_rel * wn * t + rng.uniform(0, 2 * math.pi))
    elif kind == "chirp":
        T = n * ts
        y = np.sin(0.5 * f_rel * wn * t * t / T)
    elif kind == "noise":
        y = rng.standard_normal(n)
    else:  # step
        y = np.where(np.arange(n) >= rng.integers(1, n - 1), 1.0, 0.0)
        y = y + 0.05 * rng.standard_normal(n)
    return y + offset


def _order0(family: str, shape: float, width: float, ts: float, order: int = 0):
    """An FIR filter (order 0 by default) of ``family`` with a window of about ``width``
    samples (a design the sampling grid cannot realise, its cutoff above Nyquist, is not a
    case)."""
    try:
        return _design(family, shape, width, ts, order)
    except ValueError:  # CutoffAboveNyquistError and other refusals of the core
        reject()


def _design(family, shape, width, ts, order):
    shape = max(shape, order - 1 + 0.3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", od.OrthodiffWarning)
        if family == "jacobi":
            d = od.Jacobi(alpha=shape, beta=1.0 + 0.5 * shape, N=1, T=round(width) * ts)
        elif family == "laguerre":
            d = od.Laguerre(alpha=shape, N=1, T=width * ts / (4.0 + 3.0 * shape))
        else:
            T = width * ts / 8.0
            d = od.Hermite(N=1, T=T, mu=od.Hermite.default_mu(T, 1, order))
        return d.discretize(ts, order=order)


signals = st.tuples(st.sampled_from(["tone", "chirp", "noise", "step"]),
                    st.integers(400, 6000),                 # n
                    st.floats(-6.0, 0.0),                   # log10 ts
                    st.integers(0, 2 ** 16),                # seed
                    st.floats(0.002, 0.9),                  # frequency / Nyquist
                    st.sampled_from([0.0, 0.5, -40.0]))     # offset
filters = st.tuples(st.sampled_from(["jacobi", "laguerre", "hermite"]),
                    st.floats(0.3, 8.0),                    # shape (alpha)
                    st.floats(3.0, 300.0))                  # about this many taps


@settings(max_examples=60, deadline=None)
@given(signals, filters)
def test_spectral_kappa_equals_the_time_domain_kappa(sig, flt):
    kind, n, lts, seed, f_rel, offset = sig
    ts = 10.0 ** lts
    y = _signal(kind, n, ts, seed, f_rel, offset)
    f = _order0(flt[0], flt[1], flt[2], ts)
    assume(f.window <= n // 2)
    exact = kappa_p(f, y)
    spec = SignalSpectrum(y, ts)
    # rounding: relative 1e-9, or the FFT autocorrelation's absolute error (a few
    # eps log2(n) r_y[0] per lag, weighed by |h|_1^2) where kappa_P is tiny (a tone the
    # filter stops: kappa_P ~ 1e-9)
    h1 = float(np.sum(np.abs(f.taps)))
    assert abs(spec.kappa_p(f) - exact) <= 1e-9 * exact + 1e-13 * h1 * h1
    # the energy of the valid outputs itself, not only the ratio
    out = np.convolve(y, f.taps, mode="valid")
    r0 = float(y @ y)
    assert abs(spec.filtered_energy(f.taps) - float(out @ out)) <= (
        1e-9 * float(out @ out) + 1e-13 * h1 * h1 * r0)


@settings(max_examples=60, deadline=None)
@given(signals, filters)
def test_periodogram_kappa_within_the_edge_bound(sig, flt):
    """kappa_S = E_full / r0 against kappa = E_valid / A (A the aligned energy, r0 = A + B):
    kappa_S - kappa = (A E_e - B E_valid) / (A (A + B)), so |kappa_S - kappa| <=
    (E_e + kappa B) / r0, with the edge outputs' energy E_e <= 2 (L - 1) |h|_1^2 max(y^2) and
    the energy B outside the aligned stretch (total length L - 1) <= (L - 1) max(y^2)."""
    kind, n, lts, seed, f_rel, offset = sig
    ts = 10.0 ** lts
    y = _signal(kind, n, ts, seed, f_rel, offset)
    f = _order0(flt[0], flt[1], flt[2], ts)
    L = f.window
    assume(L <= n // 2)
    exact = kappa_p(f, y)
    approx = SignalSpectrum(y, ts).kappa_p_periodogram(f)
    h1 = float(np.sum(np.abs(f.taps)))
    bound = (L - 1) / n * float(np.max(y * y) / np.mean(y * y)) * (2 * h1 * h1 + exact)
    assert abs(approx - exact) <= bound * (1 + 1e-9) + 1e-12


def test_periodogram_kappa_converges_like_window_over_record():
    """On a stationary record (a tone with noise) the plain spectral estimate approaches the
    time-domain kappa_P as the record grows, about ten times closer per ten times longer."""
    f = _order0("jacobi", 3.0, 60, 2e-4)
    errs = []
    for n in (4_000, 40_000, 400_000):
        s = od.examples.two_sines(duration=n * 2e-4)
        errs.append(abs(SignalSpectrum(s.y, s.ts).kappa_p_periodogram(f) / kappa_p(f, s.y) - 1))
    assert errs[0] > 3 * errs[1] > 9 * errs[2]
    assert errs[2] < 60 / 400_000


@settings(max_examples=30, deadline=None)
@given(signals, st.sampled_from(["jacobi", "laguerre", "hermite"]), st.floats(0.3, 8.0),
       st.floats(3.0, 300.0), st.integers(0, 2))
def test_spectral_risk_equals_the_time_domain_risk(sig, family, shape, width, order):
    kind, n, lts, seed, f_rel, offset = sig
    ts = 10.0 ** lts
    y = _signal(kind, n, ts, seed, f_rel, offset)
    f = _order0(family, shape, width, ts, order)
    assume(f.window <= n // 2)
    spec = SignalSpectrum(y, ts)
    R, noise = spec.risk_terms(f)
    R0 = derivative_risk(f, y)
    e, e0 = spec.rmse_interval(f), derivative_rmse_interval(f, y)
    # R is a difference that may cancel to about zero, and derivative_risk forms it from
    # |H - D|^2 - |D|^2 (both ~ w^(2n) at high frequencies): compare on the scale of the
    # error and of the cancelling |D|^2 P
    P, _, wt, _ = spec.periodogram()
    d2p = float(np.dot(wt, spec.omega ** (2 * order) * P) / n)
    scale = max(abs(R0), noise, e0.rmse ** 2, d2p)
    assert abs(R - R0) <= 1e-9 * scale
    for a, b in zip(e, e0):
        assert a == pytest.approx(b, rel=1e-7, abs=1e-9 * math.sqrt(scale))


def test_switch_rule():
    assert not use_spectrum(measures.SPECTRAL_MIN_SAMPLES - 1, 10)
    assert use_spectrum(measures.SPECTRAL_MIN_SAMPLES, 10)
    n = 10 * measures.SPECTRAL_MIN_SAMPLES
    assert use_spectrum(n, n // measures.SPECTRAL_MIN_WINDOWS)
    assert not use_spectrum(n, n // measures.SPECTRAL_MIN_WINDOWS + 1)


class _Spy:
    """Counts SignalSpectrum.kappa_p calls (and optionally biases them)."""

    def __init__(self, monkeypatch, bias=0.0):
        self.calls = 0
        orig = SignalSpectrum.kappa_p

        def kp(spec, filt):
            self.calls += 1
            return orig(spec, filt) * (1.0 + bias)

        monkeypatch.setattr(SignalSpectrum, "kappa_p", kp)


def test_short_records_are_tuned_in_the_time_domain(monkeypatch):
    spy = _Spy(monkeypatch)
    s = od.examples.two_sines()
    r = autotune(s.y, s.ts, order=1, family="laguerre", kappa=0.99, search=FAST)
    assert spy.calls == 0 and r.kappa_cost < 1e-6


@pytest.fixture(scope="module")
def long_record():
    # 200,000 samples: 40 s of the shipped two sines at the same SNR
    return od.examples.two_sines(duration=40.0)


@pytest.mark.parametrize("family", ["jacobi", "laguerre", "hermite"])
def test_long_record_hits_kappa_on_the_exact_measure(long_record, family, monkeypatch):
    s = long_record
    spy = _Spy(monkeypatch)
    r = autotune(s.y, s.ts, order=1, family=family, kappa=0.99, search=FAST)
    assert spy.calls > 10  # the search ran on the spectrum
    y = s.y - s.y.mean()  # order 1: centred powers
    f0 = r.differentiator.discretize(s.ts, order=0)
    exact = kappa_p(f0, y)  # the time-domain (3.29), by convolution
    assert exact == pytest.approx(r.kappa_p, rel=1e-12)
    assert abs(exact - 0.99) / 0.99 < 1e-6  # the tuner's precision (cost (3.30a) <= 1e-6)
    if family != "jacobi":  # a continuous scale: the root itself
        assert abs(exact - 0.99) / 0.99 < 1e-8


def test_a_biased_spectrum_is_corrected_on_the_exact_measure(long_record, monkeypatch):
    """The finish: kappa_P of the solution by convolution; where the spectral value differs
    (here a bias of 1e-7 is injected), the scale is solved again on the exact measure."""
    s = long_record
    _Spy(monkeypatch, bias=1e-7)
    r = autotune(s.y, s.ts, order=1, family="hermite", kappa=0.99)
    exact = kappa_p(r.differentiator.discretize(s.ts, order=0), s.y - s.y.mean())
    assert abs(exact - 0.99) / 0.99 < 1e-9  # not the 1e-7 of the biased spectrum


def test_risk_finishes_its_kept_results_on_the_exact_measure(long_record, monkeypatch):
    """kappa="risk" defers the convolution of its scan's results to the ones it keeps; a
    kept result whose spectral kappa_P is off (a bias injected) is tuned again exactly."""
    s = long_record
    _Spy(monkeypatch, bias=1e-7)
    r = autotune(s.y, s.ts, order=1, family="hermite", kappa="risk")
    exact = kappa_p(r.differentiator.discretize(s.ts, order=0), s.y - s.y.mean())
    assert exact == pytest.approx(r.kappa_p, rel=1e-12)
    assert abs(exact - r.kappa) / r.kappa < 1e-9
    assert r.kappa in [k for k, _ in r.kappa_scan]


def _force_time_domain(monkeypatch):
    monkeypatch.setattr(measures, "SPECTRAL_MIN_SAMPLES", 10 ** 12)


@pytest.fixture(scope="module")
def mid_record():
    # 30,000 samples: long enough for the spectral path, short enough to run both
    return od.examples.swept_sine(duration=30.0, fs=1000.0, snr_db=30.0)


@pytest.mark.parametrize("family, kappa", [("jacobi", 0.95), ("laguerre", 0.95),
                                           ("hermite", 0.95), ("jacobi", "auto")])
def test_same_design_as_the_time_domain_tuner(mid_record, family, kappa, monkeypatch):
    """Both tuners on one record; "auto" asks for a kappa no Jacobi design meets the bounds
    at, so the relaxation is compared too."""
    s = mid_record
    assert use_spectrum(s.y.size, 100)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", od.tuning.RelaxedConstraintWarning)
        spec = autotune(s.y, s.ts, order=1, family=family, kappa=kappa, search=FAST)
        with monkeypatch.context() as m:
            _force_time_domain(m)
            spy = _Spy(m)
            time = autotune(s.y, s.ts, order=1, family=family, kappa=kappa, search=FAST)
            assert spy.calls == 0
    assert spec.relaxed.keys() == time.relaxed.keys()
    assert spec.kappa == pytest.approx(time.kappa, rel=1e-9)
    assert spec.window == time.window
    np.testing.assert_allclose(spec.local_solutions[0]["shape"],
                               time.local_solutions[0]["shape"], rtol=1e-6, atol=1e-9)
    assert spec.differentiator.T == pytest.approx(time.differentiator.T, rel=1e-8)
    assert spec.kappa_p == pytest.approx(time.kappa_p, rel=1e-9, abs=0.0)
    assert spec.rmse == pytest.approx(time.rmse, rel=1e-8)


def test_risk_same_choice_as_the_time_domain_tuner(mid_record, monkeypatch):
    s = mid_record
    spec = autotune(s.y, s.ts, order=1, family="hermite", kappa="risk")
    with monkeypatch.context() as m:
        _force_time_domain(m)
        time = autotune(s.y, s.ts, order=1, family="hermite", kappa="risk")
    assert spec.kappa == time.kappa and spec.window == time.window
    assert spec.rmse == pytest.approx(time.rmse, rel=1e-8)
    assert spec.risk == pytest.approx(time.risk, rel=1e-7)
    np.testing.assert_allclose(spec.rmse_interval, time.rmse_interval, rtol=1e-8)
    np.testing.assert_allclose(np.array(spec.kappa_scan), np.array(time.kappa_scan),
                               rtol=1e-7)


def test_bad_input():
    with pytest.raises(ValueError, match="constant"):
        SignalSpectrum(np.ones(100), 1e-3)
    with pytest.raises(ValueError, match="ts"):
        SignalSpectrum(np.arange(100.0), 0.0)
    y = np.random.default_rng(0).standard_normal(50)
    spec = SignalSpectrum(y, 1e-3)
    with pytest.raises(ValueError, match="taps"):
        spec.filtered_energy(np.ones(51))
    f1 = od.Jacobi(alpha=2, beta=2, N=1, T=10e-3).discretize(1e-3, order=1)
    with pytest.raises(ValueError, match="order=1"):
        spec.kappa_p(f1)
    f0 = od.Jacobi(alpha=2, beta=2, N=1, T=60e-3).discretize(1e-3, order=0)
    with pytest.raises(ValueError, match="fewer than the filter window"):
        spec.kappa_p(f0)


@settings(max_examples=40, deadline=None)
@given(st.integers(64, 5000), st.integers(0, 3), st.integers(1, 60), st.floats(-5.0, 70.0),
       st.floats(-6.0, 0.0), st.integers(0, 2 ** 16))
def test_lag_tables_equal_the_sums_over_the_bins(n, order, L, d, lts, seed):
    """LagTables against the direct sums over the n // 2 + 1 bins; the tolerance is relative
    to the sum of the magnitudes (the FFTs' rounding; the interpolation error of V is far
    below it)."""
    from orthodiff.tuning.measures import LagTables

    assume(L < n // 2)
    ts = 10.0 ** lts
    rng = np.random.default_rng(seed)
    K = n // 2 + 1
    c = rng.exponential(1.0, K) * np.exp(-np.arange(K) / (0.1 * K))
    h = rng.standard_normal(L)
    lt = LagTables(c, n, ts, order, 64)
    w = 2 * math.pi * np.fft.rfftfreq(n, ts)
    H = np.fft.rfft(h, n)
    D = (1j * w) ** order * np.exp(-1j * w * d * ts)
    assert lt.power(h) == pytest.approx(float(np.dot(c, np.abs(H) ** 2)),
                                        abs=1e-12 * float(np.dot(c, np.abs(H) ** 2)))
    x = lt.cross(h, d * ts)
    ref = float(np.dot(c, (H * np.conj(D)).real))
    assert abs(x - ref) <= 1e-12 * float(np.dot(c, np.abs(H) * np.abs(D)))


def test_lag_tables_refuse_what_they_do_not_cover():
    from orthodiff.tuning.measures import LagTables

    lt = LagTables(np.ones(513), 1024, 1e-3, 1, 32)
    with pytest.raises(ValueError, match="max_lag=32"):
        lt.power(np.ones(40))
    assert lt.cross(np.ones(10), 500e-3) is None  # a delay outside the tables
    with pytest.raises(ValueError, match="bins"):
        LagTables(np.ones(100), 1024, 1e-3, 1, 32)


def test_front_same_as_the_time_domain_front(mid_record, monkeypatch):
    from orthodiff.tuning.front import compute_front

    s = mid_record
    kw = dict(N=[1], theta_fractions=(0.0,))
    spec = compute_front(s.y, s.ts, 1, ["jacobi", "hermite"], **kw)
    with monkeypatch.context() as m:
        _force_time_domain(m)
        time = compute_front(s.y, s.ts, 1, ["jacobi", "hermite"], **kw)
    assert len(spec) == len(time) > 3
    np.testing.assert_allclose(spec.delays, time.delays, rtol=1e-12)
    np.testing.assert_allclose(spec.rmses, time.rmses, rtol=1e-9)
    np.testing.assert_allclose([p.rmse_interval for p in spec],
                               [p.rmse_interval for p in time], rtol=1e-8)
    np.testing.assert_allclose(spec.candidates, time.candidates, rtol=1e-9)
