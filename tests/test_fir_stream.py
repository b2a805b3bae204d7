"""FIRStream: any chunking of step/process equals FIRFilter.apply, warm-up and NaN included."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import orthodiff as od
from orthodiff.discrete.fir import _FFT_MIN_TAPS, FIRStream


def _filters():
    return {
        "jacobi18": od.Jacobi(alpha=3, beta=3, N=1, T=3.6e-3).discretize(2e-4, order=1),
        "laguerre": od.Laguerre(alpha=3, N=1, T=6e-4).discretize(2e-4, order=1),
        "jacobi274": od.Jacobi(alpha=5, beta=5, N=0, T=27.4e-3).discretize(1e-4, order=1),
        "single": od.FIRFilter(taps=[2.5], ts=1.0, order=0, delay=0.0),
        "two": od.FIRFilter(taps=[1.0, -1.0], ts=0.5, order=1, delay=0.25),
    }


FILTERS = _filters()


def _scale(f, y):
    """Natural rounding scale of an output: sum |taps| * max |y|."""
    return float(np.sum(np.abs(f.taps)) * max(1.0, np.max(np.abs(y[np.isfinite(y)]), initial=0.0)))


def _assert_same(out, ref, f, y, rtol=1e-12):
    assert out.shape == ref.shape
    np.testing.assert_array_equal(np.isnan(out), np.isnan(ref))
    ok = ~np.isnan(ref)
    err = np.max(np.abs(out[ok] - ref[ok]), initial=0.0)
    assert err <= rtol * _scale(f, y), (err, _scale(f, y))


def _run_chunks(s, y, cuts):
    parts, i = [], 0
    for c in cuts:
        if c == 0:  # a zero-length chunk is legal; use step() as a "chunk of one" sometimes
            parts.append(s.process(y[i:i]))
            continue
        if c == 1:
            parts.append(np.array([s.step(y[i])]))
        else:
            parts.append(s.process(y[i : i + c]))
        i += c
    parts.append(s.process(y[i:]))
    return np.concatenate(parts)


def test_window_sizes_cover_both_convolution_paths():
    assert FILTERS["jacobi18"].window == 18
    assert FILTERS["jacobi274"].window == 274 > _FFT_MIN_TAPS


@pytest.mark.parametrize("key", list(FILTERS))
def test_step_by_step_equals_apply(key):
    f = FILTERS[key]
    rng = np.random.default_rng(1)
    y = 5.0 + rng.normal(size=f.window + 300)
    s = f.stream()
    out = np.array([s.step(v) for v in y])
    ref = f.apply(y)
    _assert_same(out, ref, f, y)
    assert np.isnan(out[: f.window - 1]).all() and not np.isnan(out[f.window - 1 :]).any()


@pytest.mark.parametrize("key", ["jacobi18", "jacobi274", "single", "two"])
@settings(max_examples=15, deadline=None)
@given(data=st.data())
def test_any_chunking_equals_apply(key, data):
    f = FILTERS[key]
    n = data.draw(st.integers(f.window, f.window + 4 * f.window + 50), label="n")
    seed = data.draw(st.integers(0, 2**32 - 1), label="seed")
    cuts = data.draw(st.lists(st.integers(0, 2 * f.window + 3), max_size=12), label="cuts")
    y = np.random.default_rng(seed).normal(size=n) * 10.0 + 3.0
    total = 0
    fitting = []
    for c in cuts:
        if total + c > n:
            break
        fitting.append(c)
        total += c
    s = f.stream()
    _assert_same(_run_chunks(s, y, fitting), f.apply(y), f, y)
    assert s.samples_seen == n


def test_long_chunk_uses_fft_path_and_matches():
    f = FILTERS["jacobi274"]
    y = np.cumsum(np.random.default_rng(5).normal(size=20 * f.window))
    s = f.stream()
    out = np.concatenate([s.process(y[:7]), s.process(y[7:])])
    _assert_same(out, f.apply(y), f, y)


@pytest.mark.parametrize("key", ["jacobi18", "two"])
@settings(max_examples=15, deadline=None)
@given(data=st.data())
def test_propagate_nan_matches_apply(key, data):
    f = FILTERS[key]
    n = data.draw(st.integers(f.window, 3 * f.window + 20))
    bad = data.draw(st.lists(st.integers(0, n - 1), max_size=4))
    kinds = data.draw(st.lists(st.sampled_from([np.nan, np.inf, -np.inf]), min_size=4,
                               max_size=4))
    cuts = data.draw(st.lists(st.integers(0, f.window + 3), max_size=10))
    y = np.random.default_rng(len(bad)).normal(size=n)
    for i, b in enumerate(bad):
        y[b] = kinds[i]
    ref = f.apply(y, nan_policy="propagate")
    fitting, total = [], 0
    for c in cuts:
        if total + c > n:
            break
        fitting.append(c)
        total += c
    s = FIRStream(f, nan_policy="propagate")
    _assert_same(_run_chunks(s, y, fitting), ref, f, y)
    s.reset()
    _assert_same(np.array([s.step(v) for v in y]), ref, f, y)


def test_nan_raises_by_default_and_keeps_state():
    f = FILTERS["jacobi18"]
    y = np.arange(60.0) * 0.1
    s = f.stream()
    first = s.process(y[:30])
    with pytest.raises(ValueError, match="sample 30 of the stream is nan"):
        s.step(math.nan)
    with pytest.raises(ValueError, match=r"sample 32 of the stream \(chunk\[2\]\) is inf"):
        s.process([1.0, 2.0, np.inf, 3.0])
    assert s.samples_seen == 30
    rest = s.process(y[30:])
    _assert_same(np.concatenate([first, rest]), f.apply(y), f, y)


def test_bad_inputs():
    f = FILTERS["two"]
    s = f.stream()
    with pytest.raises(TypeError, match="real number.*one number to step"):
        s.step([1.0, 2.0])
    with pytest.raises(TypeError, match="real number"):
        s.step("abc")
    with pytest.raises(ValueError, match="1-D"):
        s.process(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="1-D"):
        s.process(1.0)
    with pytest.raises(ValueError, match="nan_policy"):
        FIRStream(f, nan_policy="omit")
    with pytest.raises(ValueError, match="history"):
        s.reset(history=[1.0, np.nan])
    with pytest.raises(ValueError, match="FIRFilter"):
        FIRStream(object())
    assert s.process([]).shape == (0,)


def test_reset_with_history_equals_apply_on_concatenation():
    f = FILTERS["jacobi18"]
    rng = np.random.default_rng(3)
    past = rng.normal(size=40)
    y = rng.normal(size=50)
    ref = f.apply(np.concatenate([past, y]))[past.size :]
    s = f.stream()
    s.process(rng.normal(size=13))  # garbage that reset must forget
    s.reset(history=past)
    assert s.ready
    _assert_same(np.array([s.step(v) for v in y]), ref, f, y)
    # a short history shortens the warm-up accordingly
    s.reset(history=past[-5:])
    out = s.process(y)
    ref_short = f.apply(np.concatenate([past[-5:], y]))[5:]
    _assert_same(out, ref_short, f, y)
    assert np.isnan(out).sum() == f.window - 1 - 5


def test_reset_scalar_is_steady_state_start():
    """A constant past: an order-1 filter exact on constants outputs 0 from the first step; an
    order-0 filter outputs the constant (sum of taps = 1 after 'poly' normalisation)."""
    f1 = FILTERS["jacobi18"]
    s = f1.stream()
    s.reset(history=4.0)
    assert abs(s.step(4.0)) < 1e-9 * np.sum(np.abs(f1.taps)) * 4.0
    f0 = od.Jacobi(alpha=3, beta=3, N=1, T=3.6e-3).discretize(2e-4, order=0)
    s0 = f0.stream()
    s0.reset(history=-2.5)
    assert s0.step(-2.5) == pytest.approx(-2.5, rel=1e-12)
    # history property
    s0.reset(history=[1.0, 2.0, 3.0])
    h = s0.history
    assert h.shape == (f0.window - 1,)
    np.testing.assert_array_equal(h[-3:], [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(h[:-3], 0.0)


def test_stream_is_fresh_and_independent():
    f = FILTERS["two"]
    a, b = f.stream(), f.stream()
    a.process([1.0, 2.0, 3.0])
    assert math.isnan(b.step(1.0))
    assert a.step(5.0) == pytest.approx(2.0)  # 5 - 3
    assert "FIRStream(window=2" in repr(a)


def test_old_import_path_is_the_same_class():
    import orthodiff.streaming

    assert orthodiff.streaming.FIRStream is FIRStream is od.FIRStream
    assert type(FILTERS["two"].stream()) is FIRStream
