"""detection/residual.py: tests written against the survivors of its mutation run (issue 15).

Every value is checked against an independent source: the residual recomputed from its
definition ``post(sum_j gain_j * filter_j(input_j))`` with ``np.convolve`` of each FIR term's
taps and ``scipy.signal.sosfilt`` of each recursive term's sections (``lfilter`` of the notch), the
documented cost rule added up by hand from the parts' costs, and the full text of every error
message.  See docs/mutation/residual.md for the mutants each test kills.
"""

from __future__ import annotations

import re
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import signal

import orthodiff as od
from orthodiff.detection import LinearResidual, NotchFilter, ResidualTerm
from orthodiff.discrete.fir import FIRFilter

TS = 1e-4
JAC = od.Jacobi(alpha=3, beta=3, N=0, T=5e-3)
F0, F1, F2 = (JAC.discretize(TS, order=n) for n in range(3))  # 50 taps, one delay
LAG = od.Laguerre(alpha=5, N=0, T=2.8e-3)
I0, I1, I2 = (LAG.to_iir(TS, order=n) for n in range(3))  # recursive, one delay
NOTCH = NotchFilter(946.1, 30.0, TS)


def _fir(f, x):
    """The FIR term by its definition: ``out[k] = sum_i taps[i] x[k - i]``, NaN warm-up."""
    out = np.convolve(x, f.taps)[: x.size]
    out[: f.window - 1] = np.nan
    return out


def _iir(f, x):
    """The recursive term from rest: its second-order sections run by scipy (the direct
    form (3.19) of a sixth-order filter is too ill-conditioned for a tight comparison)."""
    return signal.sosfilt(f.sos, x)


def _post(x):
    """The notch applied to a sum whose first samples may be NaN (the FIR warm-up)."""
    out = np.full_like(x, np.nan)
    ok = np.flatnonzero(np.isfinite(x))
    if ok.size:
        out[ok[0]:] = signal.lfilter(NOTCH.b, NOTCH.a, x[ok[0]:])
    return out


def _chunks(s, cuts, *signals):
    """Run a stream over the signals cut at ``cuts``."""
    n = signals[0].size
    parts, prev = [], 0
    for c in sorted(cuts) + [n]:
        parts.append(s.process(*(x[prev:c] for x in signals)))
        prev = c
    return np.concatenate(parts)


def _signals(n=300, seed=1):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * TS
    y = 4.0 + np.sin(300 * t) + 0.1 * rng.normal(size=n)
    F = -30.0 + np.cos(170 * t) + 0.1 * rng.normal(size=n)
    return y, F


# ------------------------------------------------------------------ values of FIR residuals
gains = st.sampled_from([1.0, -1.0, 2.0, -2.0, 0.5, 2.5, -3.25])


@given(g=st.tuples(gains, gains, gains), fold=st.booleans(), combine=st.booleans(),
       cuts=st.lists(st.integers(0, 300), max_size=4))
def test_fir_residual_is_the_sum_of_the_convolutions_of_its_terms(g, fold, combine, cuts):
    """_fold 20 (taps / gain), apply 21-24 and process 32-35 (the per-sample gain),
    _combine 19-22 and 51 (groups of one and two; the merged term's input), stream == batch."""
    y, F = _signals()
    terms = [ResidualTerm(F2, g[0], "y"), ResidualTerm(F1, g[1], "F"),
             ResidualTerm(F0, g[2], "F")]
    res = LinearResidual(terms, fold_gains=fold, combine=combine)
    ref = g[0] * _fir(F2, y) + g[1] * _fir(F1, F) + g[2] * _fir(F0, F)
    assert res.inputs == ("y", "F")
    scale = np.nanmax(np.abs(ref))
    np.testing.assert_allclose(res.apply(y, F), ref, rtol=0, atol=1e-11 * scale,
                               equal_nan=True)
    np.testing.assert_allclose(_chunks(res.stream(), cuts, y, F), ref, rtol=0,
                               atol=1e-11 * scale, equal_nan=True)
    if combine:  # one FIR per input: F1 and F0 on "F" share the window and the delay
        assert len(res.terms) == 2 and [t.input for t in res.terms] == ["y", "F"]


# ------------------------------------------------------------------ recursive terms
@given(g=st.tuples(gains, gains), settle=st.integers(0, 120), offset=st.booleans(),
       combine=st.booleans(), cuts=st.lists(st.integers(0, 400), max_size=4))
def test_recursive_residual_with_gains_offset_and_settle_follows_lfilter(g, settle, offset,
                                                                          combine, cuts):
    """_fold 2 (an IIR term folded), _combine 16 (non-FIR terms dropped), apply 7, 14,
    40-58 on 1-D input, 21-24; process 12, 15, 17, 20, 32-35, 47, 49; reset 5."""
    y, F = _signals(400, seed=2)
    res = LinearResidual([ResidualTerm(I2, g[0], "y"), ResidualTerm(I1, g[1], "F")],
                         remove_offset=offset, settle=settle, combine=combine)
    y0, F0_ = (y - y[0], F - F[0]) if offset else (y, F)
    ref = g[0] * _iir(I2, y0) + g[1] * _iir(I1, F0_)
    ref[:settle] = np.nan
    scale = np.nanmax(np.abs(ref))
    assert res.warmup == settle  # a recursive term has no NaN outputs of its own
    np.testing.assert_allclose(res.apply(y, F), ref, rtol=0, atol=1e-9 * scale,
                               equal_nan=True)
    s = res.stream()
    assert s.samples_seen == 0
    np.testing.assert_allclose(_chunks(s, cuts, y, F), ref, rtol=0, atol=1e-9 * scale,
                               equal_nan=True)
    assert s.samples_seen == 400
    s.reset()
    assert s.samples_seen == 0
    np.testing.assert_allclose(s.process(F=F[:50], y=y[:50]), ref[:50], rtol=0,
                               atol=1e-9 * scale, equal_nan=True)


def test_stream_step_by_position_and_by_name_is_the_batch_residual():
    """ResidualStream.step (the 22 "no tests" mutants) and process by name (process 3)."""
    y, F = _signals(120, seed=3)
    res = LinearResidual([ResidualTerm(I2, 2.0, "y"), ResidualTerm(I1, -1.5, "F")],
                         remove_offset=True, settle=5)
    ref = 2.0 * _iir(I2, y - y[0]) - 1.5 * _iir(I1, F - F[0])
    ref[:5] = np.nan
    s = res.stream()
    pos = [s.step(a, b) for a, b in zip(y[:60], F[:60])]
    named = [s.step(F=b, y=a) for a, b in zip(y[60:], F[60:])]
    out = np.array(pos + named)
    assert all(type(v) is float for v in pos + named) and s.samples_seen == 120
    np.testing.assert_allclose(out, ref, rtol=0, atol=1e-9 * np.nanmax(np.abs(ref)),
                               equal_nan=True)
    # the sample rule of step names the sample number, counted from the stream's start
    msg = ("sample 120 of the stream is 'a' (str); a sample must be a real number (int, "
           "float or a numpy integer/floating scalar; not bool, str, bytes, None or "
           "complex): convert it with float(...) first")
    with pytest.raises(TypeError, match="^" + re.escape(msg) + "$"):
        s.step("a", 1.0)
    with pytest.raises(TypeError, match="^" + re.escape(msg) + "$"):
        s.step(y="a", F=1.0)
    # NaN is passed on by the sample rule and refused by the residual, naming the sample
    msg = ("input 'F' contains NaN or inf (first at sample 120 of the stream, counted from 0; "
           "1 of 1 values are not finite); a residual needs finite signals: clean the data "
           "(interpolate the gap, or reset() the stream after it)")
    with pytest.raises(ValueError, match="^" + re.escape(msg) + "$"):
        s.step(1.0, np.nan)
    with pytest.raises(ValueError, match="^" + re.escape(msg) + "$"):
        s.step(y=1.0, F=np.inf)
    assert s.samples_seen == 120
    s.reset()
    assert s.samples_seen == 0 and np.isnan(s.step(y[0], F[0]))


# ------------------------------------------------------------------ n-D input, axis
@pytest.mark.parametrize("axis", [0, 1, -1])
def test_residual_of_3d_input_along_any_axis_is_the_residual_of_each_lane(axis):
    """apply 10, 13 (the offset of the whole array, not of each lane), 20, 36 (the axis not
    passed to a term / to post), 40-58 (settle on the time axis of 3-D input)."""
    rng = np.random.default_rng(4)
    t = np.arange(260) * TS
    lanes_last = (np.sin(200 * t) + 0.05 * rng.normal(size=(2, 3, 260))
                  + rng.uniform(-50, 50, size=(2, 3, 1)))
    y = np.moveaxis(lanes_last, -1, axis)
    res = LinearResidual([ResidualTerm(F0, 2.0, "y"), ResidualTerm(F1, -0.5, "y")],
                         post=NOTCH, remove_offset=True, settle=70)
    out = res.apply(y, axis=axis)
    assert out.shape == y.shape
    ref = []
    for x in lanes_last.reshape(-1, 260):
        x = x - x[0]
        r = _post(2.0 * _fir(F0, x) - 0.5 * _fir(F1, x))
        r[:70] = np.nan
        ref.append(r)
    ref = np.moveaxis(np.array(ref).reshape(2, 3, 260), -1, axis)
    np.testing.assert_allclose(out, ref, rtol=0, atol=1e-10 * np.nanmax(np.abs(ref)),
                               equal_nan=True)


def test_float32_signals_give_the_float64_residual_of_their_values():
    """_signals 21, 23: float32 input kept as float32, each term rounded to float32 before
    the terms cancel.  The residual of ``t^2`` and ``2 t`` (y'' - v' = 0) stays at rounding
    of float64, not of float32."""
    t = (np.arange(400) * TS).astype(np.float32)
    y, v = (1e3 * t**2).astype(np.float32), (2e3 * t).astype(np.float32)
    res = LinearResidual([ResidualTerm(F2, 1.0, "y"), ResidualTerm(F1, -1.0, "v")])
    y64, v64 = y.astype(np.float64), v.astype(np.float64)
    ref = _fir(F2, y64) - _fir(F1, v64)
    out = res.apply(y, v)
    assert out.dtype == np.float64
    np.testing.assert_allclose(out, ref, rtol=0, atol=1e-9, equal_nan=True)


# ------------------------------------------------------------------ fold and combine
def test_folded_gains_are_in_the_taps_and_keep_the_filter_metadata():
    """_fold 1, 3, 4 (not folded), 10-12, 17-19 (method, normalize, differentiator lost),
    20 (taps / gain)."""
    for g in (2.0, -1.0, 2.5):
        res = LinearResidual([ResidualTerm(F1, g, "y")])
        (t,) = res.terms
        f = t.filter
        assert t.gain == 1.0 and t.input == "y"
        np.testing.assert_array_equal(f.taps, g * F1.taps)
        assert (f.ts, f.order, f.delay) == (F1.ts, F1.order, F1.delay)
        assert (f.method, f.normalize) == ("midpoint", "poly") == (F1.method, F1.normalize)
        assert f.differentiator is JAC
        assert res.cost() == F1.cost()  # no per-sample multiplication
    # a gain of 1 is left alone; fold_gains=False keeps the gain
    assert LinearResidual([ResidualTerm(F1, 1.0)]).terms[0].filter is F1
    t = LinearResidual([ResidualTerm(F1, 2.5)], fold_gains=False).terms[0]
    assert t.filter is F1 and t.gain == 2.5


def test_combined_fir_keeps_the_metadata_and_the_highest_order():
    """_combine 34-36, 41-43: method, normalize, differentiator of the merged FIR."""
    res = LinearResidual([ResidualTerm(F0, 0.5, "F"), ResidualTerm(F2, 2.0, "F"),
                          ResidualTerm(F1, -1.0, "F")], combine=True)
    (t,) = res.terms
    f = t.filter
    assert t.gain == 1.0 and t.input == "F" and res.inputs == ("F",)
    np.testing.assert_allclose(f.taps, 0.5 * F0.taps + 2.0 * F2.taps - F1.taps, rtol=1e-15,
                               atol=1e-15 * np.abs(F2.taps).max())
    assert (f.ts, f.order, f.delay, f.window) == (TS, 2, F1.delay, 50)
    assert (f.method, f.normalize) == ("midpoint", "poly")
    assert f.differentiator is JAC


def _shifted(f, samples):
    return FIRFilter(taps=f.taps, ts=f.ts, order=f.order, delay=f.delay + samples * f.ts,
                     method=f.method, normalize=f.normalize, differentiator=f.differentiator)


def _delay_msg(a, b):
    return ("all terms must share one delay (they estimate derivatives at the same instant); "
            f"got delay={a!r} s and delay={b!r} s")


@pytest.mark.parametrize("samples", [0.25, 1e-3, 2e-9])
@pytest.mark.parametrize("combine", [False, True])
def test_terms_whose_delays_differ_by_a_fraction_of_a_sample_are_refused(samples, combine):
    """__post_init__ 31, 32 (the tolerance 1e-9 / ts or one sample), _combine 7-10 (FIR terms
    of the same window but other delays merged into one, which hides the mismatch)."""
    g = _shifted(F1, samples)
    with pytest.raises(ValueError, match="^" + re.escape(_delay_msg(g.delay, F2.delay)) + "$"):
        LinearResidual([ResidualTerm(F2, 1.0, "y"), ResidualTerm(g, -1.0, "y")],
                       combine=combine)
    # rounding of the delay is not a mismatch
    ok = LinearResidual([ResidualTerm(F2, 1.0, "y"), ResidualTerm(_shifted(F1, 1e-12), -1.0)],
                        combine=combine)
    assert len(ok.terms) == (1 if combine else 2)


def test_sampling_periods_must_agree_to_rounding():
    """__post_init__ 25, 49, 50 (the ts tolerance of the terms and of post), 51 (its
    message)."""
    h = JAC.discretize(TS * (1 + 1e-10), order=1)
    msg = (f"all terms must share one sampling period; got ts={h.ts!r} and ts={TS!r}")
    with pytest.raises(ValueError, match="^" + re.escape(msg) + "$"):
        LinearResidual([ResidualTerm(F1), ResidualTerm(h, 1.0, "F")])
    for ts in (2 * TS, TS * (1 + 1e-10)):
        n = NotchFilter(946.1, 30.0, ts)
        msg = f"post.ts={n.ts!r} must equal the terms' ts={TS!r}"
        with pytest.raises(ValueError, match="^" + re.escape(msg) + "$"):
            LinearResidual([ResidualTerm(F1)], post=n)
    LinearResidual([ResidualTerm(F1)], post=NotchFilter(946.1, 30.0, TS * (1 + 1e-15)))


# ------------------------------------------------------------------ cost
def _sum(*costs):
    return [sum(getattr(c, k) for c in costs) for k in
            ("multiplications", "additions", "coefficients", "past_inputs", "past_outputs")]


def _fields(c):
    return [c.multiplications, c.additions, c.coefficients, c.past_inputs, c.past_outputs]


@pytest.mark.parametrize("post", [None, "notch", "iir"])
def test_cost_is_the_parts_plus_the_combining_additions_and_the_unfolded_gains(post):
    """cost 8-13 (coefficients and storage of the terms), 16-23 (a multiplication and a
    coefficient per gain other than +-1), 29-39 (post), 42-44 (fields)."""
    short = FIRFilter(taps=[1.0, -2.0, 1.0], ts=TS, order=1, delay=F1.delay)
    p = {None: None, "notch": NOTCH, "iir": I0}[post]
    fir_terms = [ResidualTerm(F1, 2.5, "y"), ResidualTerm(short, -1.0, "F"),
                 ResidualTerm(F2, -2.0, "F"), ResidualTerm(F0, -1.0, "y")]
    res = LinearResidual(fir_terms, post=p, fold_gains=False)
    parts = [t.filter.cost() for t in fir_terms] + ([] if p is None else [p.cost()])
    m, a, c, pin, pout = _sum(*parts)
    # gains 2.5 and -2.0 are multiplications; -1.0 a subtraction; 4 terms: 3 additions
    assert _fields(res.cost()) == [m + 2, a + 3, c + 2, pin, pout]
    assert res.cost().past_inputs == 50 + 3 + 50 + 50 + (0 if p is None else
                                                         p.cost().past_inputs)
    rec = LinearResidual([ResidualTerm(I1, -2.0, "y"), ResidualTerm(I2, -1.0, "F"),
                          ResidualTerm(I0, 1.0, "y")], post=p)
    parts = [I1.cost(), I2.cost(), I0.cost()] + ([] if p is None else [p.cost()])
    m, a, c, pin, pout = _sum(*parts)
    assert _fields(rec.cost()) == [m + 1, a + 2, c + 1, pin, pout]
    assert rec.cost().past_outputs == 18 + (0 if p is None else p.cost().past_outputs)


# ------------------------------------------------------------------ repr
def test_repr_lists_the_terms_post_and_delay():
    """__repr__ 1, 3-9."""
    res = LinearResidual([ResidualTerm(I2, 2.5, "y"), ResidualTerm(I1, -1.0, "F")],
                         name="collision")
    assert repr(res) == ("LinearResidual('collision': +2.5*IIRFilter(order=2)[y], "
                         f"-1*IIRFilter(order=1)[F], delay={I1.delay!r})")
    res = LinearResidual([ResidualTerm(F1, 3.0, "y")], post=NOTCH)
    assert repr(res) == ("LinearResidual('residual': +1*FIRFilter(order=1)[y], "
                         f"post={NOTCH!r}, delay={F1.delay + NOTCH.delay!r})")


# ------------------------------------------------------------------ messages
def _raises(exc, msg):
    return pytest.raises(exc, match="^" + re.escape(msg) + "$")


def test_term_validation_messages_and_the_gain_as_float():
    """ResidualTerm.__post_init__ 9, 10 (gain not stored as float), 11, 15, 16 (its name in
    the message), 17, 20 (the input name rule and message)."""
    t = ResidualTerm(F1, Fraction(1, 3), "y")
    assert type(t.gain) is float and t.gain == 1 / 3
    res = LinearResidual([t], fold_gains=False)
    y, _ = _signals(120)
    np.testing.assert_allclose(res.apply(y), _fir(F1, y) / 3, rtol=1e-13, equal_nan=True)
    assert type(ResidualTerm(F1, 2).gain) is float
    with _raises(ValueError, "gain=nan must be finite"):
        ResidualTerm(F1, float("nan"))
    with _raises(ValueError, "gain='2' must be a real number"):
        ResidualTerm(F1, "2")
    for bad in ("", 5, None):
        with _raises(ValueError, f"input={bad!r} must be a non-empty signal name"):
            ResidualTerm(F1, 1.0, bad)
    with _raises(ValueError, "filter='f' must be a DiscreteFilter"):
        ResidualTerm("f")


def test_residual_validation_messages():
    """LinearResidual.__post_init__ 4-7, 9, 34, 35, 39."""
    with _raises(ValueError, "terms must contain at least one ResidualTerm"):
        LinearResidual([])
    with _raises(ValueError, f"term {F1!r} must be a ResidualTerm"):
        LinearResidual([ResidualTerm(F2), F1])
    for bad in (-1, 2.5, True, 3.0):
        with _raises(ValueError, f"settle={bad!r} must be an integer >= 0"):
            LinearResidual([ResidualTerm(F1)], settle=bad)
    with _raises(ValueError, "post='notch' must be a DiscreteFilter or None"):
        LinearResidual([ResidualTerm(F1)], post="notch")


def test_input_signal_messages():
    """_signals 2-4, 13, 15, 17, 18, 24, 30 and the shape message."""
    res = LinearResidual([ResidualTerm(F2, 1.0, "y"), ResidualTerm(F1, -1.0, "F")])
    x = np.zeros(100)
    with _raises(ValueError, "give the input signals either positionally or by name, not both"):
        res.apply(x, F=x)
    with _raises(ValueError, "inputs must be exactly ('y', 'F'); missing ['F'], unexpected []"):
        res.apply(y=x)
    with _raises(ValueError, "inputs must be exactly ('y', 'F'); missing [], unexpected ['G']"):
        res.apply(y=x, F=x, G=x)
    with _raises(ValueError,
                 "inputs must be exactly ('y', 'F'); missing ['F'], unexpected ['v']"):
        res.apply(y=x, v=x)
    with _raises(ValueError, "expected 2 input signals ('y', 'F'), got 1"):
        res.apply(x)
    with _raises(ValueError, "input y must be an array, got a scalar"):
        res.apply(1.0, x)
    with _raises(ValueError, "all input signals must have the same shape; got "
                             "{'y': (100,), 'F': (99,)}"):
        res.apply(x, x[:99])
    # (the hint names the input: np.asarray(F, ...) for the signal F, since session 6)
    with _raises(TypeError, "F has dtype <U1; a signal must hold real numbers (integer or "
                            "floating dtypes): parse the text first, e.g. np.asarray(F, "
                            "dtype=float)"):
        res.apply(x, ["a"] * 100)
    s = res.stream()
    with _raises(ValueError, "inputs must be exactly ('y', 'F'); missing ['y'], unexpected []"):
        s.process(F=x)
    with _raises(ValueError, "chunk y must be 1-D, got shape (2, 5)"):
        s.process(np.zeros((2, 5)), np.zeros((2, 5)))


def test_non_finite_input_messages_name_the_first_bad_sample():
    """_signals 38-66: where (index, index tuple, sample number of the stream), count, fix."""
    res = LinearResidual([ResidualTerm(F2, 1.0, "y"), ResidualTerm(F1, -1.0, "F")])
    y, F = np.zeros(300), np.zeros(300)
    F[[7, 40]] = [np.nan, np.inf]
    tail = "; a residual needs finite signals: clean the data"
    with _raises(ValueError, "input 'F' contains NaN or inf (first at index 7; 2 of 300 "
                             f"values are not finite){tail} (interpolate the gap, or cut the "
                             "record there)"):
        res.apply(y, F)
    y2, F2_ = np.zeros((3, 100)), np.zeros((3, 100))
    y2[1, 17] = y2[2, 3] = np.nan
    with _raises(ValueError, "input 'y' contains NaN or inf (first at index (1, 17); 2 of 300 "
                             f"values are not finite){tail} (interpolate the gap, or cut the "
                             "record there)"):
        res.apply(y2, F2_)
    s = res.stream()
    s.process(y[:100], np.zeros(100))
    s.process(y[:30], np.zeros(30))
    assert s.samples_seen == 130
    Fc = np.zeros(50)
    Fc[[5, 9, 20]] = np.nan
    with _raises(ValueError, "input 'F' contains NaN or inf (first at sample 135 of the "
                             f"stream, counted from 0; 3 of 50 values are not finite){tail} "
                             "(interpolate the gap, or reset() the stream after it)"):
        s.process(y[:50], Fc)
    with _raises(ValueError, "input 'y' contains NaN or inf (first at index (1, 17); 2 of 300 "
                             f"values are not finite){tail} (interpolate the gap, or cut the "
                             "record there)"):
        s.process(y2, F2_)
