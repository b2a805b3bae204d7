"""Holes found by mutation testing of orthodiff.discrete.containers (issue 15,
docs/mutation/containers.md): every test asserts a fact against an independent source --
scipy.signal.lfilter with the filter's own taps / (b, a) on the plain numpy values, pandas'
and xarray's own index and coordinate objects, the definition of the sampling period
(span / (n - 1)) -- or the full text of a message.

- pandas: nullable dtypes mixed with numpy ones in one DataFrame, nullable booleans refused,
  every axis spelling of the index accepted and every other refused with its message, the
  wrong-step and non-uniform messages in full, a state-variable DataFrame keeps its index;
- sample_period: its default name in the messages, two-sample indexes, NaT / non-finite
  positions, a float index with a 2-tick rounding, a constant index;
- xarray: the "order" dimension of the state-variable filter with its coordinate, attrs and
  the time coordinate kept, also when the time axis is not the last one;
- Dask: chunks shorter than the window (FIR) and chains across many chunks (IIR) computed
  with the synchronous scheduler equal lfilter on the whole record.
"""

from __future__ import annotations

import re
import warnings

import needs
import numpy as np
import pytest
import scipy.signal as ss
from hypothesis import Phase, given, settings
from hypothesis import strategies as st
from test_contract import REALISATIONS

import orthodiff as od
from orthodiff.discrete.containers import sample_period

pd = needs.module("pandas")
xr = needs.module("xarray")
da = needs.module("dask.array")

FIR = REALISATIONS["fir_midpoint"]  # FIRFilter: apply == lfilter(taps, 1, y), NaN warm-up
IIR = REALISATIONS["iir_bilinear"]  # IIRFilter: apply == lfilter(b, a, y) from rest
SVF = REALISATIONS["svf"]  # StateVariableFilter with orders (0, 1, 2)
F1 = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)  # ts = 1 ms, window 10


def _fir_ref(f, y, axis=0):
    """FIR output by its definition: lfilter with the taps, the first window - 1 samples NaN."""
    out = ss.lfilter(f.taps, 1.0, np.asarray(y, dtype=float), axis=axis)
    idx = [slice(None)] * out.ndim
    idx[axis] = slice(0, f.window - 1)
    out[tuple(idx)] = np.nan
    return out


def _signal(n, seed=0):
    rng = np.random.default_rng(seed)
    k = np.arange(n)
    return 3.0 + np.sin(0.02 * k) + 0.05 * rng.normal(size=n)


# ---------------------------------------------------------------------- pandas values


def test_a_dataframe_mixing_nullable_and_numpy_columns_is_filtered_as_floats():
    n = 120
    ints = np.arange(n) % 17
    floats = _signal(n)
    df = pd.DataFrame({"counts": pd.array(ints, dtype="Int64"), "level": floats,
                       "small": pd.array(ints, dtype="UInt8")})
    out = F1.apply(df)
    assert isinstance(out, pd.DataFrame) and list(out.columns) == ["counts", "level", "small"]
    ref = _fir_ref(F1, np.column_stack([ints.astype(float), floats, ints.astype(float)]))
    np.testing.assert_allclose(out.to_numpy(dtype=float), ref, rtol=1e-12, atol=1e-12)
    assert out.to_numpy().dtype == np.float64
    # a missing value in the nullable column is a NaN: an error, or propagated on request
    df.loc[40, "counts"] = pd.NA
    with pytest.raises(ValueError, match="NaN"):
        F1.apply(df)
    got = F1.apply(df, nan_policy="propagate").to_numpy()
    assert np.isnan(got[40:40 + F1.window, 0]).all()
    np.testing.assert_allclose(got[:, 1], ref[:, 1], rtol=1e-12, atol=1e-12)


def test_a_nullable_integer_series_gives_float64_outputs():
    s = pd.Series(pd.array(np.arange(50) * 3, dtype="Int64"))
    out = F1.apply(s).to_numpy()
    assert out.dtype == np.float64
    np.testing.assert_allclose(out, _fir_ref(F1, np.arange(50) * 3.0), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("values", [pd.array([True, False] * 30, dtype="boolean"),
                                    np.array([True, False] * 30)])
def test_booleans_are_refused_nullable_or_not(values):
    # (booleans are not samples: a Series has dtype bool, a frame of them dtype object)
    with pytest.raises(TypeError, match="y has dtype bool; a signal must hold real"):
        F1.apply(pd.Series(values))
    with pytest.raises(TypeError, match="y has dtype (bool|object); a signal must hold real"):
        F1.apply(pd.DataFrame({"a": values, "b": values}))


# ---------------------------------------------------------------------- pandas axis


@pytest.mark.parametrize("axis", [0, "index", "rows"])
def test_every_spelling_of_the_index_axis_is_accepted(axis):
    y = np.column_stack([_signal(80, 1), _signal(80, 2)])
    df = pd.DataFrame(y, columns=["a", "b"])
    out = F1.apply(df, axis=axis)
    np.testing.assert_allclose(out.to_numpy(), _fir_ref(F1, y), rtol=1e-12, atol=1e-12)
    s = F1.apply(df["a"], axis=axis)
    np.testing.assert_allclose(s.to_numpy(), _fir_ref(F1, y[:, 0]), rtol=1e-12, atol=1e-12)


def test_a_series_takes_axis_minus_one_and_its_only_axis():
    y = _signal(80, 3)
    s = pd.Series(y, name="v")
    for axis in (-1, 0):
        out = F1.apply(s, axis=axis)
        assert isinstance(out, pd.Series) and out.name == "v"
        np.testing.assert_allclose(out.to_numpy(), _fir_ref(F1, y), rtol=1e-12, atol=1e-12)
        out = F1.apply(s, axis)  # positionally
        np.testing.assert_allclose(out.to_numpy(), _fir_ref(F1, y), rtol=1e-12, atol=1e-12)


def _axis_message(axis, kind):
    return (f"axis={axis!r}: a pandas {kind}'s time runs along its index (rows are samples, "
            "columns channels); leave axis out, or transpose the frame (df.T) if time runs "
            "along its columns")


@pytest.mark.parametrize("axis", [1, -1, -2, "columns", 2])
def test_a_dataframe_refuses_every_axis_but_the_index_with_the_full_message(axis):
    df = pd.DataFrame({"a": np.arange(80.0), "b": np.arange(80.0)})
    with pytest.raises(ValueError, match=re.escape(_axis_message(axis, "DataFrame"))):
        F1.apply(df, axis=axis)


@pytest.mark.parametrize("axis", [1, -2, "columns"])
def test_a_series_refuses_other_axes_with_the_full_message(axis):
    with pytest.raises(ValueError, match=re.escape(_axis_message(axis, "Series"))):
        F1.apply(pd.Series(np.arange(80.0)), axis=axis)


def test_a_pandas_index_is_refused_with_the_full_message():
    msg = ("y is a pandas.Index; apply takes a Series or a DataFrame (time along the index)")
    with pytest.raises(TypeError, match=re.escape(msg)):
        F1.apply(pd.Index(np.arange(80.0)))


# ---------------------------------------------------------------------- pandas index


def test_a_wrong_step_names_the_index_and_both_steps_in_full():
    t = np.arange(200) * 2e-3  # 2 ms, the filter's ts is 1 ms
    step = float((t[-1] - t[0]) / (t.size - 1))  # the definition of the uniform step
    msg = (f"the index steps by {step!r} s but the filter was designed for ts=0.001 s; design "
           f"it for the data's sampling period (e.g. d.discretize({step:.6g}, order=...)) or "
           "resample the data")
    with pytest.raises(ValueError, match=re.escape(msg)):
        F1.apply(pd.Series(np.arange(200.0), index=t))
    with pytest.raises(ValueError, match=re.escape(msg)):
        F1.apply(pd.DataFrame({"a": np.arange(200.0)}, index=t))


def test_a_non_uniform_index_message_in_full():
    t = np.arange(200) * 1e-3
    t[50] += 3e-4  # steps: 1 ms, then 1.3 ms (after position 49) and 0.7 ms
    msg = ("the index is not uniform: its steps range from 0.0007 to 0.0013 s (the first "
           "irregular step after position 49); these filters need uniform samples: resample, "
           "or use d.estimate(t, y) / od.differentiate(y, t=...) for irregular time stamps")
    with pytest.raises(ValueError, match=re.escape(msg)):
        F1.apply(pd.Series(np.arange(200.0), index=t))


def test_a_whole_tick_step_is_within_a_tick_of_ts():
    ts = 1 / 12000  # 83.33 us
    f = od.Jacobi(alpha=2, beta=2, N=0, T=2e-3).discretize(ts, order=1)
    y = np.arange(400) * ts  # a ramp: derivative 1
    for unit, step in (("us", 83), ("us", 84), ("ns", 83333), ("ns", 83334)):
        idx = pd.DatetimeIndex((np.arange(400) * step).astype(f"datetime64[{unit}]"))
        assert idx.unit == unit
        out = f.apply(pd.Series(y, index=idx)).to_numpy()
        np.testing.assert_allclose(out[f.window:], 1.0, rtol=1e-9)
    # 85 us is 1.67 us (ticks) from ts: not a rounding of it
    idx = pd.DatetimeIndex((np.arange(400) * 85).astype("datetime64[us]"))
    msg = r"the index steps by 8\.(5|49+\d*)e-05 s but the filter was designed for ts=8\.3333"
    with pytest.raises(ValueError, match=msg):
        f.apply(pd.Series(y, index=idx))


def test_a_coordinate_is_named_in_the_index_messages():
    t = np.arange(100) * 1e-3
    t[30] += 4e-4
    a = xr.DataArray(np.arange(100.0), dims=("t",), coords={"t": t})
    msg = ("the coordinate 't' is not uniform: its steps range from 0.0006 to 0.0014 s (the "
           "first irregular step after position 29)")
    with pytest.raises(ValueError, match=re.escape(msg)):
        F1.apply(a, dim="t")


def test_a_state_variable_dataframe_keeps_its_index():
    n = 400
    idx = pd.Index(5.0 + np.arange(n) * SVF.ts, name="t")
    y = np.column_stack([_signal(n, 4), _signal(n, 5)])
    df = pd.DataFrame(y, index=idx, columns=pd.Index(["a", "b"], name="sensor"))
    out = SVF.apply(df)
    assert out.index.equals(idx) and out.index.name == "t"
    assert out.columns.names == ["order", "sensor"]
    ref = SVF.apply(y, axis=0)  # numpy: (orders, samples, channels)
    for r, o in enumerate(SVF.orders):
        for c, name in enumerate(["a", "b"]):
            np.testing.assert_array_equal(out[(o, name)].to_numpy(), ref[r, :, c])


# ---------------------------------------------------------------------- sample_period


def _ns_index(shifts: dict, n: int = 200, step_ns: int = 1_000_000):
    """A DatetimeIndex in ns stepping by ``step_ns``, stamp k moved by ``shifts[k]`` ns."""
    ticks = 1_700_000_000_000_000_000 + np.arange(n, dtype=np.int64) * step_ns
    for k, d in shifts.items():
        ticks[k] += d
    idx = pd.DatetimeIndex(ticks.view("datetime64[ns]"))
    assert idx.unit == "ns"
    return idx


def test_sample_period_of_two_stamps_is_their_difference():
    assert sample_period(pd.Index([3.0, 3.25])) == 0.25
    two = pd.DatetimeIndex(["2024-01-01 00:00:00", "2024-01-01 00:00:00.004"]).as_unit("ns")
    assert sample_period(two) == pytest.approx(0.004, rel=1e-15)
    assert sample_period(pd.to_timedelta([0, 2_000_000], unit="ns")) == pytest.approx(2e-3)
    assert sample_period(pd.Index([7.0])) is None  # one stamp: no step
    assert sample_period(pd.RangeIndex(5, 6)) is None


def test_a_stamp_off_by_two_ticks_passes_and_by_three_fails():
    # 1 ms in ns: the tolerance is max(1e-6 of the step = 1 ns, two ticks = 2 ns)
    assert sample_period(_ns_index({100: 2})) == pytest.approx(1e-3, rel=1e-15)
    assert sample_period(_ns_index({100: -2})) == pytest.approx(1e-3, rel=1e-15)
    with pytest.raises(ValueError, match="not uniform"):
        sample_period(_ns_index({100: 3}))


def test_the_first_irregular_step_and_the_range_in_seconds_of_a_datetime_index():
    # steps[10] = +2 ns (within the two ticks), steps[50] = +5 ns, steps[51] = -5 ns
    idx = _ns_index({11: 2, 51: 5})
    msg = ("the index is not uniform: its steps range from 0.000999995 to 0.001 s (the first "
           "irregular step after position 50); these filters need uniform samples: resample, "
           "or use d.estimate(t, y) / od.differentiate(y, t=...) for irregular time stamps")
    with pytest.raises(ValueError, match=re.escape(msg)):
        sample_period(idx)
    with pytest.raises(ValueError, match=re.escape(msg.replace("the index", "the stamps"))):
        sample_period(idx, "the stamps")
    with pytest.raises(ValueError, match=re.escape(msg)):  # the same through apply
        F1.apply(pd.Series(np.arange(200.0), index=idx))


def test_a_float_index_allows_the_rounding_of_large_stamps():
    # t = 2**30 + k/8 s is exact; the slack is 8 eps max|t|, 8 units in the last place of t
    t = 2.0**30 + 0.125 * np.arange(200)
    ulp = np.spacing(2.0**30)
    seven, nine = t.copy(), t.copy()
    seven[100] += 7 * ulp
    nine[100] += 9 * ulp
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # (no DeprecationWarning either)
        assert sample_period(pd.Index(t)) == 0.125
        assert sample_period(pd.Index(seven)) == 0.125
    with pytest.raises(ValueError, match="not uniform"):
        sample_period(pd.Index(nine))
    # epoch seconds at 10 Hz: the steps vary by a unit in the last place (2.4e-7 s), more
    # than 1e-6 of the step, and the index is still uniform
    epoch = pd.Index(1.7e9 + 0.1 * np.arange(100))
    assert np.ptp(np.diff(epoch.to_numpy())) > 1e-7
    e = epoch.to_numpy()
    assert sample_period(epoch) == (e[-1] - e[0]) / (e.size - 1)


@pytest.mark.parametrize("index", [pd.Index([5.0] * 10),
                                   pd.DatetimeIndex(["2024-01-01"] * 10).as_unit("ns")])
def test_a_constant_index_is_not_uniform(index):
    msg = ("the index is not uniform: its steps range from 0 to 0 s (the first irregular step "
           "after position 0); these filters need uniform samples")
    with pytest.raises(ValueError, match=re.escape(msg)):
        sample_period(index)


def test_a_non_finite_float_stamp_is_named_by_its_position():
    t = np.arange(50) * 1e-3
    for bad in (np.nan, np.inf):
        u = t.copy()
        u[7] = bad
        msg = "the index holds a non-finite time stamp at position 7; drop or fix it first"
        with pytest.raises(ValueError, match=re.escape(msg)):
            sample_period(pd.Index(u))
        with pytest.raises(ValueError, match=re.escape(msg.replace("the index", "the t"))):
            sample_period(pd.Index(u), "the t")


def test_the_multiindex_and_no_time_messages_in_full():
    mi = pd.MultiIndex.from_arrays([np.arange(5.0), np.arange(5.0)])
    msg = ("the index is a MultiIndex; time must be one level: reset the others into columns "
           "or select one record first")
    with pytest.raises(ValueError, match=re.escape(msg)):
        sample_period(mi)
    msg = ("the index has dtype object and carries no time; give a DatetimeIndex, "
           "TimedeltaIndex, float index (seconds) or integer sample numbers, or pass the numpy "
           "values (.to_numpy())")
    with pytest.raises(ValueError, match=re.escape(msg)):
        sample_period(pd.Index(["a", "b", "c"], dtype=object))


def _gap_message(where, what="the index"):
    return (f"{what} is an integer index, read as sample numbers, but it does not step by 1 "
            f"(at position {where}); a gap means missing samples (e.g. after dropna()): fill "
            "them, or use d.estimate(t, y) / od.differentiate(y, t=...) for irregular samples")


def test_integer_indexes_step_by_one():
    assert sample_period(pd.Index(np.arange(3, 40))) is None  # not a RangeIndex
    assert sample_period(pd.Index(np.arange(3, 40, dtype=np.uint16))) is None
    assert sample_period(pd.RangeIndex(3, 40)) is None
    out = F1.apply(pd.Series(np.arange(60.0), index=pd.Index(np.arange(100, 160))))
    np.testing.assert_allclose(out.to_numpy(), _fir_ref(F1, np.arange(60.0)), rtol=1e-12,
                               atol=1e-12)
    with pytest.raises(ValueError, match=re.escape(_gap_message(0))):
        sample_period(pd.RangeIndex(0, 4, 2))  # two samples, step 2
    with pytest.raises(ValueError, match=re.escape(_gap_message(0))):
        sample_period(pd.RangeIndex(0, 40, 2))
    with pytest.raises(ValueError, match=re.escape(_gap_message(3, "the n"))):
        sample_period(pd.Index([0, 1, 2, 3, 5, 6]), "the n")


# ---------------------------------------------------------------------- xarray


def test_a_dataarray_without_coordinates_keeps_its_dims():
    y = np.stack([_signal(90, 6), _signal(90, 7)])
    for a, ax in ((xr.DataArray(y, dims=("ch", "time")), 1),
                  (xr.DataArray(y.T, dims=("time", "ch")), 0),
                  (xr.DataArray(y[0], dims=("time",)), 0)):
        out = F1.apply(a)
        assert out.dims == a.dims and not out.coords
        np.testing.assert_allclose(out.values, _fir_ref(F1, a.values, axis=ax), rtol=1e-12,
                                   atol=1e-12)
        lazy = F1.apply(a.chunk({"time": 30}))
        assert lazy.dims == a.dims
        np.testing.assert_allclose(lazy.values, out.values, rtol=1e-12, atol=1e-12)


def test_a_dataarray_passes_the_options_on():
    y = _signal(90, 8)
    y[40] = np.nan
    a = xr.DataArray(y, dims=("time",), coords={"time": np.arange(90) * 1e-3})
    with pytest.raises(ValueError, match="NaN"):
        F1.apply(a)
    out = F1.apply(a, nan_policy="propagate").values
    ref = _fir_ref(F1, y)  # lfilter spreads the NaN over the next window - 1 samples
    np.testing.assert_array_equal(np.isnan(out), np.isnan(ref))
    np.testing.assert_allclose(out[~np.isnan(ref)], ref[~np.isnan(ref)], rtol=1e-12, atol=1e-12)


def test_an_axis_that_is_not_the_dim_has_the_full_message():
    a = xr.DataArray(np.zeros((2, 50)), dims=("ch", "t"))
    for axis in (0, -2):
        msg = (f"axis={axis!r} is not the position 1 of dim='t'; give one of them (dim= for a "
               "DataArray)")
        with pytest.raises(ValueError, match=re.escape(msg)):
            F1.apply(a, dim="t", axis=axis)
    ramp = xr.DataArray(np.outer([1.0, -2.0], np.arange(50) * 1e-3), dims=("ch", "t"))
    for axis in (1, -1):  # the position of the dim, counted either way
        np.testing.assert_allclose(F1.apply(ramp, dim="t", axis=axis).values,
                                   _fir_ref(F1, ramp.values, axis=1), rtol=1e-12, atol=1e-12)


# ---------------------------------------------------------------------- dask


def _sync(x):
    return x.compute(scheduler="sync")


@pytest.mark.parametrize("chunks", [(157, 3), (18, 1, 141), (17, 1, 142), (30, 5, 5, 7, 113),
                                    (17, 143), (160,)])
def test_dask_fir_chunkings_equal_lfilter(chunks):
    y = _signal(160, 11)
    out = FIR.apply(da.from_array(y, chunks=(chunks,)))
    assert out.chunks == (chunks,)
    np.testing.assert_allclose(_sync(out), _fir_ref(FIR, y), rtol=1e-12, atol=1e-12)


# no shrinking: a failing example is printed as drawn (shrinking dask graphs takes a minute)
@settings(max_examples=10, deadline=None, phases=(Phase.explicit, Phase.reuse, Phase.generate))
@given(data=st.data())
def test_dask_fir_with_chunks_around_the_window_equals_lfilter(data):
    W = FIR.window  # the blocks overlap by W - 1 samples
    y = np.stack([_signal(160, 9), _signal(160, 10)])
    sizes = st.sampled_from([1, 2, W - 2, W - 1, W, W + 1, 30])
    chunks = []
    while sum(chunks) < 160:
        chunks.append(min(data.draw(sizes, label="chunk"), 160 - sum(chunks)))
    x = da.from_array(y, chunks=((1, 1), tuple(chunks)))
    out = FIR.apply(x)
    assert out.chunks == x.chunks
    np.testing.assert_allclose(_sync(out), _fir_ref(FIR, y, axis=1), rtol=1e-12, atol=1e-12)


def test_dask_fir_keeps_float32_when_a_block_is_all_warm_up():
    W = FIR.window
    y = _signal(160, 12).astype(np.float32)
    for chunks in ((W - 1, 161 - W), (W - 1, 1, 160 - W), (5, 155)):
        got = _sync(FIR.apply(da.from_array(y, chunks=(chunks,))))
        assert got.dtype == np.float32  # as numpy's apply: the dtype rule
        assert FIR.apply(y).dtype == np.float32
        np.testing.assert_allclose(got, _fir_ref(FIR, y), rtol=1e-5, atol=1e-5)


def test_dask_one_tap_fir_is_a_gain():
    g = od.FIRFilter(taps=[2.5], ts=1e-3, order=0, delay=0.0)
    y = np.stack([_signal(50, 13), _signal(50, 14)])
    x = da.from_array(y, chunks=(1, (7, 1, 42)))
    out = g.apply(x)
    assert out.chunks == x.chunks
    np.testing.assert_allclose(_sync(out), 2.5 * y, rtol=1e-15)


def _block_message(start, stop, ax):
    return re.escape(f"[in the dask block of samples {start}..{stop} along axis {ax}]") + "$"


def test_dask_fir_names_the_block_of_a_bad_sample_with_its_history():
    W = FIR.window  # a block after the first holds W - 1 samples of the previous one
    y = _signal(256, 15)
    for bad, block in ((10, (0, 63)), (70, (64 - (W - 1), 127)), (200, (192 - (W - 1), 255))):
        z = y.copy()
        z[bad] = np.nan
        with pytest.raises(ValueError, match=_block_message(*block, 0)):
            _sync(FIR.apply(da.from_array(z, chunks=64)))
    z = np.stack([y, y])
    z[1, 130] = np.nan
    with pytest.raises(ValueError, match=_block_message(128 - (W - 1), 191, 1)):
        _sync(FIR.apply(da.from_array(z, chunks=(1, 64))))
    with pytest.raises(ValueError, match=_block_message(128 - (W - 1), 191, 0)):
        _sync(FIR.apply(da.from_array(z.T, chunks=(64, 1)), axis=0))


def _iir_ref(f, y, initial="zero", axis=-1):
    """IIR output by its definition: scipy's sosfilt with the sections, from rest or from
    the steady state of a constant input equal to the first sample (sosfilt_zi)."""
    y = np.moveaxis(np.asarray(y, dtype=float), axis, -1)
    if initial == "zero":
        out = ss.sosfilt(f.sos, y, axis=-1)
    else:
        zi = ss.sosfilt_zi(f.sos)[:, None, :] * y[..., :1][None, ...] if y.ndim > 1 else \
            ss.sosfilt_zi(f.sos) * y[0]
        out = ss.sosfilt(f.sos, y, axis=-1, zi=zi)[0]
    return np.moveaxis(out, -1, axis)


def _close(got, ref):
    np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-9 * float(np.max(np.abs(ref))))


def test_dask_chains_of_two_inputs_two_filters_and_two_options_do_not_collide():
    y = np.stack([_signal(300, 16), _signal(300, 17)])
    x = da.from_array(y, chunks=(1, (1, 7, 92, 200)))
    other = REALISATIONS["iir_zoh"]
    assert type(other) is type(IIR) and other.to_json() != IIR.to_json()
    a = IIR.apply(x)
    b = IIR.apply(2.0 * x + 1.0)  # same filter, other input
    c = other.apply(x)  # same input, other filter
    d = IIR.apply(x, initial="steady")  # same filter and input, other options
    got = _sync(da.stack([a, b, c, d]))
    _close(got[0], _iir_ref(IIR, y))
    _close(got[1], _iir_ref(IIR, 2.0 * y + 1.0))
    _close(got[2], _iir_ref(other, y))
    _close(got[3], _iir_ref(IIR, y, initial="steady"))
    # computed together, as one graph
    ga, gd = da.compute(a, d, scheduler="sync")
    _close(gd - ga, _iir_ref(IIR, y, initial="steady") - _iir_ref(IIR, y))


def test_dask_chain_along_the_first_axis_equals_lfilter():
    y = np.stack([_signal(200, 18), _signal(200, 19), _signal(200, 20)], axis=1)
    x = da.from_array(y, chunks=((3, 1, 196), (2, 1)))
    out = IIR.apply(x, axis=0)
    assert out.chunks == x.chunks
    _close(_sync(out), _iir_ref(IIR, y, axis=0))


def test_dask_graph_time_messages_in_full():
    with pytest.raises(ValueError, match="^" + re.escape(
            "y must be an array with at least one dimension") + "$"):
        FIR.apply(da.from_array(np.float64(3.0)))
    x = da.from_array(np.arange(400.0), chunks=50)
    msg = ("y is a dask array with unknown chunk sizes along axis 0 (e.g. after boolean "
           "indexing); call y.compute_chunk_sizes() first (or y = y.compute_chunk_sizes())")
    for f in (FIR, IIR):
        with pytest.raises(ValueError, match=re.escape(msg)):
            f.apply(x[x > 3])
    z = da.from_array(np.ones((3, 400)), chunks=(1, 50))
    with pytest.raises(ValueError, match=re.escape(msg.replace("axis 0", "axis 1"))):
        FIR.apply(z[:, z[0] > 0])


def test_dask_dtype_and_length_messages_in_full():
    y = np.arange(100.0)
    msg = ("y has dtype bool; a signal must hold real or complex numbers (integer, floating or "
           "complex dtypes)")
    with pytest.raises(TypeError, match=re.escape(msg)):
        FIR.apply(da.from_array(y > 3, chunks=50))
    W = FIR.window
    msg = (f"y has {W - 1} samples along axis=0, fewer than the filter window of {W} samples "
           f"({W * FIR.ts!r} s)")
    with pytest.raises(ValueError, match=re.escape(msg)):
        FIR.apply(da.from_array(y[: W - 1], chunks=5))


def test_dask_iir_takes_a_single_sample():
    x = da.from_array(np.array([[2.0], [-1.0]]), chunks=1)
    got = _sync(IIR.apply(x))
    _close(got, _iir_ref(IIR, np.array([[2.0], [-1.0]])))


# ---------------------------------------------------------------------- apply_container


def test_three_positional_arguments_are_refused_for_every_container():
    msg = ("apply takes y and axis positionally, got 3 positional arguments; pass the options "
           "by keyword (nan_policy=...)")
    y = np.arange(60.0)
    for obj in (pd.Series(y), da.from_array(y, chunks=30), xr.DataArray(y, dims=("time",))):
        with pytest.raises(TypeError, match=re.escape(msg)):
            F1.apply(obj, 0, "propagate")


def test_a_positional_axis_counts_as_given():
    df = pd.DataFrame({"a": np.arange(60.0), "b": np.arange(60.0)})
    with pytest.raises(ValueError, match=re.escape(_axis_message(1, "DataFrame"))):
        F1.apply(df, 1)
    a = xr.DataArray(np.zeros((2, 50)), dims=("ch", "t"))
    with pytest.raises(ValueError, match=re.escape("axis=0 is not the position 1 of dim='t'")):
        F1.apply(a, 0, dim="t")


def test_dim_and_dataset_messages_in_full():
    ds = xr.Dataset({"v": xr.DataArray(np.arange(60.0), dims=("time",))})
    msg = ("dim='time' names a dimension of an xarray.DataArray, but y is a xarray.Dataset: "
           "pass axis= for the time axis instead")
    with pytest.raises(TypeError, match=re.escape(msg)):
        F1.apply(ds, dim="time")
    msg = "y is an xarray.Dataset; apply takes one xarray.DataArray (e.g. ds['name'] of a Dataset)"
    with pytest.raises(TypeError, match=re.escape(msg)):
        F1.apply(ds)
    dd = needs.module("dask.dataframe")
    ddf = dd.from_pandas(pd.DataFrame({"a": np.arange(60.0)}), npartitions=2)
    msg = (f"y is a {type(ddf).__module__}.{type(ddf).__name__}; apply takes a dask.array.Array"
           " (e.g. ddf.to_dask_array(lengths=True) of a Dask DataFrame)")
    with pytest.raises(TypeError, match=re.escape(msg)):
        F1.apply(ddf)


def test_numpy_with_dim_none_is_the_numpy_rule():
    y = np.stack([_signal(60, 21), _signal(60, 22)], axis=1)
    np.testing.assert_allclose(F1.apply(y, 0, dim=None), _fir_ref(F1, y), rtol=1e-12,
                               atol=1e-12)
    np.testing.assert_allclose(F1.apply(list(y[:, 0]), dim=None), _fir_ref(F1, y[:, 0]),
                               rtol=1e-12, atol=1e-12)
    y[30, 1] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        F1.apply(y, 0, dim=None)
    out = F1.apply(y, axis=0, dim=None, nan_policy="propagate")
    np.testing.assert_array_equal(np.isnan(out), np.isnan(_fir_ref(F1, y)))


def test_a_step_a_whole_tick_off_ts_is_another_rate():
    # bug B1 (found through mutant _check_ts 23): the step check allowed up to one tick of the
    # index's unit, so a seconds index stepping by 2 s passed a filter designed for ts = 1 s
    # and its derivative came out twice too large.
    f = od.Jacobi(alpha=2, beta=2, N=0, T=10.0).discretize(1.0, order=1)
    g = od.Jacobi(alpha=2, beta=2, N=0, T=10.0).discretize(2.0, order=1)
    h = od.Jacobi(alpha=2, beta=2, N=0, T=30e-3).discretize(3e-3, order=1)
    start = np.datetime64("2024-01-01T00:00:00", "s")
    for filt, unit, step in ((f, "s", 2), (g, "s", 1), (F1, "ms", 2), (h, "ms", 4),
                             (h, "ms", 2)):
        stamps = start.astype(f"datetime64[{unit}]") + np.arange(40) * step
        idx = pd.DatetimeIndex(stamps)
        assert idx.unit == unit
        secs = step * {"s": 1.0, "ms": 1e-3}[unit]
        msg = (f"the index steps by {secs!r} s but the filter was designed for "
               f"ts={filt.ts!r} s")
        with pytest.raises(ValueError, match="^" + re.escape(msg)):
            filt.apply(pd.Series(np.arange(40.0), index=idx))
    # the right step passes, and the derivative of 3 t is 3
    idx = pd.DatetimeIndex(start + np.arange(40))
    out = f.apply(pd.Series(3.0 * np.arange(40), index=idx)).to_numpy()
    np.testing.assert_allclose(out[f.window:], 3.0, rtol=1e-9)
