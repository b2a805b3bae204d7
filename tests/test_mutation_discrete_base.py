"""Tests for the mutation holes of ``orthodiff.discrete.base`` (issue 15).

The mutants are classified in docs/mutation/discrete_base.md; each test names the mutants it
kills.  The facts asserted come from sources independent of the library:

* ``np.convolve`` of a test-defined FIR filter's taps over the whole record, against the
  base class's default chunk runner (``DiscreteFilter._chunk``, one stream per lane, which
  every realisation of orthodiff overrides, so only a realisation written outside the
  library runs it: the tests write one, with its own sample-by-sample stream);
* ``scipy.signal.bilinear`` of the continuous Laguerre response ``s^k (1 + s T)^-(alpha+1)``
  (``N = 0``) and ``scipy.signal.lfilter`` of its impulse, for the l1 gain named by the
  overflow messages, and the ``.6g`` format of that message written out in full;
* the definition of J of (3.12) integrated with ``scipy.integrate.quad``;
* the decorators applied to trivial functions and classes defined in the tests, so that
  mutmut sees a test call them.
"""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import integrate, signal

import orthodiff as od
from orthodiff.discrete import base
from orthodiff.discrete.base import Cost, DiscreteFilter


# ------------------------------------------------------------------ a realisation from outside
def _nout(f):
    return getattr(f, "n_outputs", None)


class _TapStream:
    """Sample-by-sample FIR stream written out by hand (a ring of past inputs)."""

    def __init__(self, filt, nan_policy="raise"):
        self.filter = filt
        self.nan_policy = nan_policy
        self.past = [0.0] * (len(filt.taps[0]) - 1)
        self.samples_seen = 0

    def step(self, x):
        x = float(x)
        hist = [x, *self.past]
        outs = [sum(t * v for t, v in zip(taps, hist, strict=False)) for taps in self.filter.taps]
        self.past = hist[:-1] if self.past else []
        self.samples_seen += 1
        return outs[0] if _nout(self.filter) is None else np.array(outs)

    def process(self, chunk):
        res = [self.step(v) for v in np.asarray(chunk)]
        if _nout(self.filter) is None:
            return np.array(res, dtype=np.float64)
        return np.array(res, dtype=np.float64).reshape(len(res), -1).T

    def reset(self):
        self.past = [0.0] * len(self.past)
        self.samples_seen = 0


class _Taps:
    """A causal FIR realisation (zero initial state) written outside the library, running
    the base class's ``apply_chunk`` and default ``_chunk``; ``n_outputs`` set: one output per
    row of ``taps`` (leading output axis, as the state-variable filter); without it, no
    ``n_outputs`` attribute at all (as FIR, IIR ...).  Not a subclass of
    DiscreteFilter (``test_chunks.py`` checks that every subclass is one of orthodiff's), the
    base class's methods are borrowed."""

    apply_chunk = DiscreteFilter.apply_chunk
    _chunk_state = DiscreteFilter._chunk_state
    _chunk = DiscreteFilter._chunk

    def __init__(self, *taps, multi=False):
        self.taps = [np.asarray(t, dtype=float) for t in taps]
        if multi:
            self.n_outputs = len(taps)

    def apply(self, y, axis=-1, *, nan_policy="raise"):  # pragma: no cover - not used
        raise NotImplementedError

    def stream(self, nan_policy="raise"):
        return _TapStream(self, nan_policy)


def _convolve_lanes(y, taps, axis):
    """The reference: ``np.convolve`` of every lane of the whole record, first len(y) outputs."""
    return np.apply_along_axis(lambda v: np.convolve(v, taps)[: len(v)], axis, y)


def _run_chunks(f, y, cuts, axis):
    n = y.shape[axis]
    bounds = [0, *sorted(c % (n + 1) for c in cuts), n]
    outs, state = [], None
    for a, b in zip(bounds[:-1], bounds[1:], strict=True):
        idx = [slice(None)] * y.ndim
        idx[axis] = slice(a, b)
        o, state = f.apply_chunk(y[tuple(idx)], state, axis)
        outs.append(o)
    return outs, state


shapes = st.sampled_from([(23,), (3, 17), (2, 3, 11), (4, 1, 9), (5, 5)])


@given(shape=shapes, data=st.data())
def test_default_chunk_runner_is_the_convolution_of_the_whole_record(shape, data):
    """Kills ``_chunk`` 1-18, 20, 22, 23, 25, 26, 28, 30-32, 34, 35, 40-43, 46, 53-57, 60-63,
    66-68 (a single-output realisation, any split, 1-D to 3-D, any axis)."""
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    axis = data.draw(st.integers(-len(shape), len(shape) - 1))
    y = rng.standard_normal(shape)
    taps = rng.standard_normal(data.draw(st.integers(1, 5)))
    f = _Taps(taps)
    cuts = data.draw(st.lists(st.integers(0, 50), max_size=4))
    outs, state = _run_chunks(f, y, cuts, axis)
    got = np.concatenate(outs, axis=axis)
    assert got.shape == y.shape
    np.testing.assert_allclose(got, _convolve_lanes(y, taps, axis), rtol=1e-12, atol=1e-12)
    assert state["samples"] == y.shape[axis]


@given(shape=shapes, data=st.data())
def test_default_chunk_runner_of_a_multi_output_realisation(shape, data):
    """Kills ``_chunk`` 38, 39, 44, 45, 58, 59, 64, 65 (the outputs on a leading axis, as
    ``apply`` of a state-variable filter shapes them: ``(n_outputs,) + y.shape``)."""
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    axis = data.draw(st.integers(-len(shape), len(shape) - 1))
    y = rng.standard_normal(shape)
    t1, t2 = rng.standard_normal(3), rng.standard_normal(3)
    f = _Taps(t1, t2, multi=True)
    cuts = data.draw(st.lists(st.integers(0, 50), max_size=3))
    outs, _ = _run_chunks(f, y, cuts, axis)
    ax = axis % len(shape)
    got = np.concatenate(outs, axis=ax + 1)
    assert got.shape == (2, *shape)
    np.testing.assert_allclose(got[0], _convolve_lanes(y, t1, ax), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(got[1], _convolve_lanes(y, t2, ax), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("multi", [False, True])
def test_default_chunk_runner_with_no_lanes(multi):
    """Kills ``_chunk`` 47-52 (an empty set of lanes: shape (0, n) in, the outputs' shape out,
    and the record goes on)."""
    f = _Taps([1.0, 2.0], [3.0, 0.0], multi=True) if multi else _Taps([1.0, 2.0])
    y = np.zeros((0, 7))
    out, state = f.apply_chunk(y)
    assert out.shape == ((2, 0, 7) if multi else (0, 7))
    out, state = f.apply_chunk(y, state)
    assert out.shape == ((2, 0, 7) if multi else (0, 7))
    assert state["samples"] == 14


def test_default_chunk_runner_leaves_the_state_as_it_was():
    """A chunk run twice from the same state gives the same outputs (the state is never
    changed in place): kills ``_chunk`` 22 (and 17, 18, 23 by their errors)."""
    taps = np.array([0.5, -1.0, 2.0])
    f = _Taps(taps)
    y = np.arange(12.0).reshape(2, 6) ** 2
    _, s = f.apply_chunk(y[:, :4])
    a, _ = f.apply_chunk(y[:, 4:], s)
    b, _ = f.apply_chunk(y[:, 4:], s)
    ref = _convolve_lanes(y, taps, -1)[:, 4:]
    np.testing.assert_allclose(a, ref, rtol=1e-13, atol=0)
    np.testing.assert_allclose(b, ref, rtol=1e-13, atol=0)


# ------------------------------------------------------------------ decorators and Cost
def test_signal_apply_defaults_filter_complex_and_keep_float32():
    """``signal_apply()`` applied here to a trivial ``apply`` (times 3): kills
    ``signal_apply`` 1 (complex refused by default) and 2 (float64 for float32 input)."""

    class Triple:
        @base.signal_apply()
        def apply(self, y, axis=-1):
            return 3.0 * np.asarray(y, dtype=np.float64)

    y = np.array([1.0 + 2.0j, -0.5 + 0.25j])
    out = Triple().apply(y)
    assert out.dtype == np.complex128
    np.testing.assert_array_equal(out, 3.0 * y)
    out32 = Triple().apply(np.array([1.5, -2.0], dtype=np.float32))
    assert out32.dtype == np.float32
    np.testing.assert_array_equal(out32, np.array([4.5, -6.0], dtype=np.float32))


def test_signal_apply_rule_reaches_apply_chunk():
    """The rule given to the decorator is the rule of ``apply_chunk`` too: a realisation
    declared ``complex_ok=False`` refuses a complex chunk with the input rule's TypeError
    (kills ``signal_apply`` 3: no rule recorded, ``apply_chunk`` cannot unpack it)."""

    class Real(_Taps):
        @base.signal_apply(complex_ok=False, keep_float32=False)
        def apply(self, y, axis=-1, *, nan_policy="raise"):
            return np.asarray(y, dtype=np.float64)

    f = Real([1.0])
    with pytest.raises(TypeError, match=r"^y has dtype complex128"):
        f.apply_chunk(np.array([1.0 + 1.0j, 2.0]))
    out, _ = f.apply_chunk(np.array([1.0, 2.0], dtype=np.float32))
    assert out.dtype == np.float64  # keep_float32=False
    np.testing.assert_array_equal(out, [1.0, 2.0])


def test_copy_on_read_gives_fresh_writable_copies():
    """``copy_on_read`` applied here to a small frozen dataclass: kills ``copy_on_read`` 1-7,
    ``_CopyOnRead.__init__`` 1 and the ``__get__``/``__set__`` mutants (the stored array
    stays read-only and unchanged; a tuple is copied element-wise; None stays None; the
    class attribute is the descriptor)."""

    @base.copy_on_read("a", "pair", "maybe")
    @dataclass(frozen=True)
    class Holder:
        a: np.ndarray
        pair: tuple
        maybe: np.ndarray | None = None

    a = np.array([1.0, 2.0, 3.0])
    a.setflags(write=False)
    p = (np.array([1.0]), np.array([2.0, 4.0]))
    h = Holder(a, p)
    assert isinstance(Holder.a, base._CopyOnRead)
    got = h.a
    assert got is not a and got.flags.writeable and got.tolist() == [1.0, 2.0, 3.0]
    got[0] = 99.0
    assert h.a.tolist() == [1.0, 2.0, 3.0]
    assert base.stored(h, "a") is a and not base.stored(h, "a").flags.writeable
    pair = h.pair
    assert isinstance(pair, tuple) and len(pair) == 2
    assert pair[0] is not p[0] and pair[1].tolist() == [2.0, 4.0]
    assert h.maybe is None
    with pytest.raises(AttributeError):
        h.a = np.zeros(3)  # frozen


def test_cost_to_dict_is_the_counts_and_their_sums():
    """Kills ``Cost.to_dict`` 1-8 (the Table 3.4 counts and their two sums)."""
    d = Cost(multiplications=10, additions=9, coefficients=11, past_inputs=7,
             past_outputs=2).to_dict()
    assert d == {"multiplications": 10, "additions": 9, "coefficients": 11, "past_inputs": 7,
                 "past_outputs": 2, "operations": 19, "storage": 20}


# ------------------------------------------------------------------ l1 gain of the messages
def _laguerre_impulse(k, alpha, T, ts, n):
    """The first n samples of the impulse response of the bilinear image of
    ``s^k (1 + s T)^-(alpha+1)`` (lfilter)."""
    den = np.poly1d([T, 1.0]) ** (alpha + 1)
    num = np.zeros(k + 1)
    num[0] = 1.0
    b, a = signal.bilinear(num, den.coeffs, fs=1.0 / ts)
    imp = np.zeros(n)
    imp[0] = 1.0
    return signal.sosfilt(signal.tf2sos(b, a), imp)


def _laguerre_l1(k, alpha, T, ts, n):
    """sum |h| over the first n samples."""
    return float(np.abs(_laguerre_impulse(k, alpha, T, ts, n)).sum())


def _worst_input(h, peak, dtype=np.float64):
    """The input of magnitude ``peak`` whose last output is ``peak * sum |h|``."""
    return (peak * np.where(h[::-1] < 0, -1.0, 1.0)).astype(dtype)


def _overflow_message(peak, gain, dtype="float64"):
    limit = float(np.finfo(dtype).max) / gain
    extra = "" if dtype == "float64" else " (or pass y.astype(np.float64))"
    return (f"y has samples up to {peak:.6g} in magnitude and the filter outputs overflow "
            f"{dtype}: the filter amplifies by up to {gain:.6g} (the l1 norm of its impulse "
            f"response), so |y| below {limit:.3g} keeps every output finite; rescale y "
            f"(e.g. change its units){extra}")


def test_overflow_message_gain_of_a_slow_iir_filter():
    """A Laguerre IIR filter whose impulse response lasts beyond 4096 samples (settling
    10896): the gain in the message is its full l1 norm (lfilter over 10^5 samples), not
    that of the first 4096 samples.  Kills ``_l1_gain`` 12, 13, 18, 19, 27, 29."""
    alpha, T, ts = 2, 0.3, 1e-3
    f = od.Laguerre(alpha=alpha, N=0, T=T).to_iir(ts, order=1)
    gain = _laguerre_l1(1, alpha, T, ts, 100_000)
    assert _laguerre_l1(1, alpha, T, ts, 4097) < gain * (1 - 1e-5)  # the oracle's premise
    y = _worst_input(_laguerre_impulse(1, alpha, T, ts, 3000), 1e308)
    with pytest.raises(ValueError, match=re.escape(_overflow_message(1e308, gain))):
        f.apply(y)


def test_overflow_message_gain_of_a_state_variable_filter_is_the_largest_output():
    """The state-variable filter's outputs (orders 0..2): the gain is the largest l1 norm
    over them, not their sum.  Kills ``_l1_gain`` 57, 69 (float32 path of the message)."""
    alpha, T, ts = 2, 0.05, 1e-3
    f = od.Laguerre(alpha=alpha, N=0, T=T).state_variable_filter(ts, order=2)
    gains = [_laguerre_l1(k, alpha, T, ts, 20_000) for k in range(3)]
    y = _worst_input(_laguerre_impulse(2, alpha, T, ts, 2000), 3e38, np.float32)
    with pytest.raises(ValueError, match=re.escape(
            _overflow_message(float(np.float32(3e38)), max(gains), "float32"))):
        f.apply(y)
    with pytest.raises(ValueError, match=re.escape(  # apply_chunk 154, 156
            _overflow_message(float(np.float32(3e38)), max(gains), "float32"))):
        f.apply_chunk(y)


def test_overflow_message_gain_of_a_slow_state_variable_filter():
    """Bug B1: a state-variable filter (no ``settling_samples``) whose impulse response
    outlasts 4096 samples (T = 0.4 s = 400 samples, order 2): the gain named is its l1 norm
    over the whole response (sosfilt over 4 10^5 samples), no longer the sum of its first
    4096 samples (3.90 instead of 3.93 here, and 0.158 instead of 1 for T = 3 s)."""
    alpha, T, ts = 2, 0.4, 1e-3
    f = od.Laguerre(alpha=alpha, N=0, T=T).state_variable_filter(ts, order=2)
    gains = [_laguerre_l1(k, alpha, T, ts, 400_000) for k in range(3)]
    k = int(np.argmax(gains))
    assert _laguerre_l1(k, alpha, T, ts, 4097) < max(gains) * (1 - 1e-4)  # the premise
    y = _worst_input(_laguerre_impulse(k, alpha, T, ts, 12_000), 3e38, np.float32)
    msg = _overflow_message(float(np.float32(3e38)), max(gains), "float32")
    with pytest.raises(ValueError, match=re.escape(msg)):
        f.apply(y)
    with pytest.raises(ValueError, match=re.escape(msg)):
        f.apply_chunk(y)


def test_float32_overflow_of_both_signs_is_the_error_without_a_warning():
    """Bug B2: float32 outputs overflowing to +inf and to -inf made the sum of the overflow
    check ``inf - inf`` outside ``np.errstate``: a RuntimeWarning ("invalid value encountered
    in reduce") came before the ValueError (an error itself under ``-W error``)."""
    alpha, T, ts = 2, 0.05, 1e-3
    f = od.Laguerre(alpha=alpha, N=0, T=T).state_variable_filter(ts, order=2)
    gains = [_laguerre_l1(k, alpha, T, ts, 20_000) for k in range(3)]
    up = _worst_input(_laguerre_impulse(int(np.argmax(gains)), alpha, T, ts, 2000), 3e38,
                      np.float32)
    y = np.concatenate([up, -up])
    gain = max(gains)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        with pytest.raises(ValueError, match=re.escape(
                _overflow_message(float(np.float32(3e38)), gain, "float32"))):
            f.apply(y)


# ------------------------------------------------------------------ error_norm
def test_error_norm_passes_omega_and_db_on():
    """``f.error_norm(db=False, omega=W)`` is J of (3.12) on [0, W]: the two integrals by
    quad of the aligned responses; and the dB value is 10 log10 J.  Kills ``error_norm``
    3, 6 (omega dropped: Nyquist used), 7 (db dropped)."""
    from orthodiff.discrete.analysis import error_spectrum

    f = od.Jacobi(alpha=3, beta=3, N=0, T=2e-2).discretize(1e-3, order=1)
    W = 500.0

    def err(w):
        hd, hc = error_spectrum(f, np.array([w]))
        return float(abs(hd[0] - hc[0]) ** 2)

    def ref(w):
        return float(abs(error_spectrum(f, np.array([w]))[1][0]) ** 2)

    J = integrate.quad(err, 0, W, limit=200, epsabs=0, epsrel=1e-10)[0] / integrate.quad(
        ref, 0, W, limit=200, epsabs=0, epsrel=1e-10)[0]
    assert f.error_norm(db=False, omega=W) == pytest.approx(J, rel=1e-5)
    assert f.error_norm(omega=W) == pytest.approx(10 * math.log10(J), abs=1e-4)


# ------------------------------------------------------------------ the apply preamble
def test_signal_along_axis_messages_and_default_window():
    """Kills ``signal_along_axis`` 1 (default window 2: one sample refused), 3, 7, 8 (the
    input's name in the dtype error), 13, 16, 17 (window and seconds in the length error),
    ``check_signal_shape`` 1 (default window 2) and its messages."""
    x, ax = base.signal_along_axis([5.0])
    assert x.tolist() == [5.0] and x.dtype == np.float64 and ax == 0
    x, ax = base.signal_along_axis(np.arange(6, dtype=np.int16).reshape(2, 3), axis=0)
    assert x.dtype == np.float64 and ax == 0
    np.testing.assert_array_equal(x, [[0.0, 3.0], [1.0, 4.0], [2.0, 5.0]])
    with pytest.raises(ValueError, match=re.escape(
            "y has 2 samples along axis=-1, fewer than the filter window of 3 samples "
            "(1.5 s)")):
        base.signal_along_axis([1.0, 2.0], window=3, ts=0.5)
    with pytest.raises(ValueError, match=re.escape(
            "y has 4 samples along axis=0, fewer than the filter window of 5 samples") + "$"):
        base.signal_along_axis(np.zeros((4, 9)), axis=0, window=5)
    with pytest.raises(TypeError, match=r"^y has dtype bool"):
        base.signal_along_axis(np.array([True, False]))
    with pytest.raises(ValueError, match=re.escape(
            "y is empty along axis=1; the filter window is 7 samples") + "$"):
        base.check_signal_shape((3, 0), axis=1, window=7)
    with pytest.raises(ValueError, match=re.escape(
            "y must be an array with at least one dimension") + "$"):
        base.check_signal_shape(())
    assert base.check_signal_shape((4, 10), axis=-1, window=10) == 1
    assert base.check_signal_shape((4, 10), axis=-2, window=4) == 0
    assert base.check_signal_shape((1,)) == 0  # the default window: one sample


@pytest.mark.parametrize("n", [5, 300])
def test_check_output_finite_names_peak_and_gain(n):
    """``check_output_finite`` on the direct (<= 256) and the summed path: silent for finite
    outputs (also when their sum overflows), else the overflow message with the largest
    finite input and sum |taps| of an FIR filter; never a RuntimeWarning (the function is
    public: a direct caller is not inside ``apply``'s errstate).  Kills
    ``check_output_finite`` 6-8."""
    warnings.simplefilter("error", RuntimeWarning)  # (reset by pytest after the test)
    f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
    gain = float(np.abs(f.taps).sum())
    x = np.linspace(-3.0, 2.0, n)
    x[1] = np.nan  # non-finite inputs are not the peak
    base.check_output_finite(np.full(n, 1e308), x, f)  # finite, its sum is not
    raw = np.ones(n)
    raw[-1] = np.inf
    with pytest.raises(ValueError, match=re.escape(_overflow_message(3.0, gain))):
        base.check_output_finite(raw, x, f)
    raw[-1] = np.nan
    with pytest.raises(ValueError, match=re.escape(
            _overflow_message(3.0, gain).replace("y ", "chunk ", 1).replace(
                "|y|", "|chunk|").replace("rescale y", "rescale chunk"))):
        base.check_output_finite(raw, x, f, what="chunk")
    with pytest.raises(ValueError, match=r"^y has samples up to nan in magnitude"):
        base.check_output_finite(raw, np.full(n, np.inf), f)
    raw[0], raw[-1] = np.inf, -np.inf  # inf - inf in the sum: no warning either
    with pytest.raises(ValueError, match=re.escape(_overflow_message(3.0, gain))):
        base.check_output_finite(raw, x, f)


def test_apply_chunk_refuses_a_scalar_naming_the_axis():
    """Kills ``apply_chunk`` 26 and the other mutants of its 0-d message."""
    f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
    with pytest.raises(ValueError, match=re.escape(
            "y must be an array with at least one dimension (time along axis=-1)") + "$"):
        f.apply_chunk(np.float64(1.0))
    with pytest.raises(ValueError, match=re.escape(
            "y must be an array with at least one dimension (time along axis=0)") + "$"):
        _Taps([1.0]).apply_chunk(2.5, axis=0)


def test_complex_chunks_along_axis_0_keep_their_options():
    """A complex record in chunks along axis 0, ``nan_policy`` given to every chunk: the
    real and imaginary parts each the convolution of the whole record.  Kills
    ``apply_chunk`` 64 (the real part along the last axis), 65 (the options not passed to
    the real part: its state then holds another nan_policy than the next chunk's) and 49-51
    (the complex-after-real message)."""
    rng = np.random.default_rng(7)
    y = rng.standard_normal((9, 3)) + 1j * rng.standard_normal((9, 3))
    taps = np.array([0.5, -1.0, 2.0])
    f = _Taps(taps)
    a, s = f.apply_chunk(y[:4], None, 0, nan_policy="propagate")
    b, s = f.apply_chunk(y[4:], s, 0, nan_policy="propagate")
    ref = _convolve_lanes(y.real, taps, 0) + 1j * _convolve_lanes(y.imag, taps, 0)
    np.testing.assert_allclose(np.concatenate([a, b], axis=0), ref, rtol=1e-13, atol=1e-13)
    _, real_state = f.apply_chunk(y.real[:4], None, 0)
    with pytest.raises(ValueError, match=re.escape(
            "y is a complex chunk but state comes from real chunks: a record's chunks must "
            "all be complex or all real") + "$"):
        f.apply_chunk(y[4:], real_state, 0)


def test_complex_chunk_with_nan_in_the_real_part_propagates():
    """``nan_policy="propagate"`` reaches the real part of a complex chunk too: a NaN there
    gives NaN outputs, not the ``nan_policy="raise"`` error.  Kills ``apply_chunk`` 65."""
    f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
    y = np.linspace(0.0, 1.0, 40) + 1j * np.linspace(1.0, 0.0, 40)
    y[25] = complex(np.nan, 0.5)
    out, _ = f.apply_chunk(y, None, nan_policy="propagate")
    assert np.isnan(out.real[25]) and np.isfinite(out.real[f.window - 1:25]).all()
    with pytest.raises(ValueError, match=r"^y contains NaN or inf \(first at sample 25 of"):
        f.apply_chunk(y)


def test_real_chunk_after_complex_chunks_continues_both_parts():
    """A real chunk after complex ones (the state is tagged complex) goes on as a complex
    chunk with imaginary part 0: both parts the convolution of the whole record.  Kills
    ``apply_chunk`` 79 (``zeros_like(None)``) and, with the NaN below, 73 (the options not
    passed to the imaginary part)."""
    rng = np.random.default_rng(3)
    y = rng.standard_normal((2, 10)) + 1j * rng.standard_normal((2, 10))
    y[:, 6:] = y[:, 6:].real
    taps = np.array([1.0, 0.25, -2.0])
    f = _Taps(taps)
    a, s = f.apply_chunk(y[:, :6])
    b, s = f.apply_chunk(y[:, 6:].real.copy(), s)
    assert b.dtype == np.complex128
    ref = _convolve_lanes(y.real, taps, -1) + 1j * _convolve_lanes(y.imag, taps, -1)
    np.testing.assert_allclose(np.concatenate([a, b], axis=-1), ref, rtol=1e-13, atol=1e-13)
    g = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
    z = np.linspace(0.0, 1.0, 40) + 1j * np.linspace(1.0, 0.0, 40)
    z[25] = complex(0.5, np.nan)
    out, _ = g.apply_chunk(z, None, nan_policy="propagate")
    assert np.isnan(out.imag[25]) and np.isfinite(out.real[g.window - 1:]).all()


def test_complex64_chunk_and_lane_shape_along_axis_0():
    """complex64 in, complex64 out (float32 parts), as ``apply``; a chunk with other lanes
    than the record's, time along axis 0, is refused naming both shapes.  Kills
    ``apply_chunk`` 85 and 96."""
    f = _Taps([1.0, -1.0])
    y = (np.arange(8.0) + 1j * np.arange(8.0)[::-1]).astype(np.complex64)
    out, _ = f.apply_chunk(y)
    assert out.dtype == np.complex64
    np.testing.assert_array_equal(out, np.concatenate([[y[0]], np.diff(y)]))
    _, s = f.apply_chunk(np.zeros((5, 3)), None, 0)
    with pytest.raises(ValueError, match=re.escape(
            "the chunk has shape (4,) on the axes other than time, but state belongs to chunks "
            "of shape (3,): every chunk of a record must have the same shape apart from time")
            + "$"):
        f.apply_chunk(np.zeros((5, 4)), s, 0)


@pytest.mark.parametrize("kind", ["fir", "iir"])
def test_apply_chunk_overflow_is_the_error_without_a_warning(kind):
    """A chunk whose outputs overflow: the overflow ValueError, no RuntimeWarning from the
    arithmetic before it (FIR and IIR; their ``_chunk`` have their own errstate, so
    ``apply_chunk`` 132-135, the errstate around ``_chunk``, survive it)."""
    warnings.simplefilter("error", RuntimeWarning)  # (reset by pytest after the test)
    if kind == "fir":
        f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
        h = f.taps
    else:
        f = od.Laguerre(alpha=2, N=0, T=0.05).to_iir(1e-3, order=1)
        h = _laguerre_impulse(1, 2, 0.05, 1e-3, 3000)
    y = np.concatenate([_worst_input(h, 1e308), -_worst_input(h, 1e308)])
    with pytest.raises(ValueError, match=r"^y has samples up to 1e\+308 in magnitude and the "
                       r"filter outputs overflow float64: the filter amplifies by up to "):
        f.apply_chunk(y)


def test_apply_chunk_memory_error_names_the_chunk():
    """A MemoryError in ``_chunk`` is the ValueError naming the chunk's shape and the
    exception.  Kills ``apply_chunk`` 149, 150."""

    class _Hungry:
        def process(self, row):
            raise MemoryError("no room")

    f = _Taps([1.0])
    f.stream = lambda **options: _Hungry()
    with pytest.raises(ValueError, match=re.escape(
            "the chunk of shape (2, 5) is too large for this filter's work arrays "
            "(MemoryError: no room); use shorter chunks") + "$"):
        f.apply_chunk(np.zeros((2, 5)))
