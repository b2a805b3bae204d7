"""``f.apply`` on Dask arrays, pandas Series/DataFrames and xarray DataArrays, for every
realisation of the contract (orthodiff.discrete.containers):

- the same kind comes back, with the same index/columns/name (pandas), dims/coords/attrs/name
  (xarray) and chunks (Dask, lazily);
- the numbers equal the numpy result (bit for bit for the recursive integer realisation, to
  1e-12 of the largest output otherwise), warm-up NaNs in place, for odd chunk sizes, chunks
  shorter than the window, and 2-D input chunked along both axes (hypothesis over the chunk
  boundaries);
- a time index or coordinate is checked against the filter's ``ts``; the error cases (a wrong
  step, a non-uniform index, a gap in sample numbers, a missing dim, unknown Dask chunk sizes,
  a container apply does not take) are one clear error each;
- numpy users never import Dask, pandas or xarray.
"""

from __future__ import annotations

import subprocess
import sys

import needs
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_chunks import _assert_equal, _record
from test_contract import REALISATIONS

import orthodiff as od

da = needs.module("dask.array")
pd = needs.module("pandas")
xr = needs.module("xarray")

NAMES = sorted(REALISATIONS)
FIR = REALISATIONS["fir_midpoint"]
F1 = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)  # ts = 1 ms


def _n_out(f):
    return len(f.orders) if hasattr(f, "orders") else None


def _split(draw, n: int, max_parts: int, label: str) -> tuple:
    cuts = sorted(set(draw(st.lists(st.integers(1, n - 1), max_size=max_parts - 1),
                           label=label)))
    edges = [0, *cuts, n]
    return tuple(b - a for a, b in zip(edges[:-1], edges[1:], strict=True))


# ---------------------------------------------------------------------- dask


@pytest.mark.parametrize("name", NAMES)
@settings(max_examples=12, deadline=None)
@given(data=st.data())
def test_dask_equals_numpy_for_any_chunking(name, data):
    f = REALISATIONS[name]
    y = _record(f, (3,), seed=data.draw(st.integers(0, 20), label="seed"))
    n = y.shape[-1]
    options = {}
    if data.draw(st.booleans(), label="NaNs"):
        options["nan_policy"] = "propagate"
        y[data.draw(st.integers(0, 2)), data.draw(st.integers(0, n - 1))] = np.nan
    tchunks = _split(data.draw, n, 12, "time chunks")
    lchunks = _split(data.draw, 3, 3, "channel chunks")
    time_first = data.draw(st.booleans(), label="time first")
    x = da.from_array(y, chunks=(lchunks, tchunks))
    ref = f.apply(y, **options)
    if time_first:
        x, ax = x.T, 0
        ref = np.moveaxis(ref, -1, -2)
    else:
        ax = -1
    out = f.apply(x, axis=ax, **options)
    assert isinstance(out, da.Array)
    assert out.chunks[-2:] == x.chunks if _n_out(f) else out.chunks == x.chunks
    _assert_equal(f, out.compute(scheduler="sync"), ref)


@pytest.mark.parametrize("name", NAMES)
def test_dask_chunks_shorter_than_the_window_and_a_threaded_run(name):
    f = REALISATIONS[name]
    y = _record(f, (2, 2), seed=1)
    W = getattr(f, "window", 1)
    x = da.from_array(y, chunks=(1, 2, W // 3 if W > 20 else 23))
    out = f.apply(x)
    assert out.chunks[-3:] == x.chunks
    _assert_equal(f, out.compute(scheduler="threads"), f.apply(y))


def test_dask_keeps_the_dtype_rule():
    y = _record(FIR, (2,), seed=2)
    for dtype in (np.float32, np.complex128, np.int16):
        x = da.from_array((y * 10).astype(dtype), chunks=(1, 50))
        for f in (FIR, REALISATIONS["iir_bilinear"]):
            out = f.apply(x)
            ref = f.apply((y * 10).astype(dtype))
            assert out.dtype == ref.dtype
            got = out.compute()
            assert got.dtype == ref.dtype
            np.testing.assert_allclose(got, ref, rtol=1e-6, atol=1e-9 * np.nanmax(abs(ref)))
    with pytest.raises(TypeError, match="dtype bool"):
        FIR.apply(da.from_array(y > 0, chunks=50))
    with pytest.raises(TypeError, match="complex"):
        REALISATIONS["recursive"].apply(da.from_array(y + 1j, chunks=50))


def test_dask_stays_lazy_and_names_the_block_of_a_bad_sample():
    y = _record(FIR, (), seed=3)
    y[200] = np.nan
    x = da.from_array(y, chunks=64)
    out = FIR.apply(x)  # nothing is computed here
    with pytest.raises(ValueError, match="NaN.*dask block of samples"):
        out.compute(scheduler="sync")
    iir = REALISATIONS["iir_bilinear"].apply(x)
    with pytest.raises(ValueError, match="sample 200 of the record"):
        iir.compute(scheduler="sync")
    kept = FIR.apply(x, nan_policy="propagate").compute()
    np.testing.assert_array_equal(np.isnan(kept), np.isnan(FIR.apply(y, nan_policy="propagate")))


def test_dask_errors_when_the_graph_is_built():
    x = da.from_array(np.arange(400.0), chunks=50)
    unknown = x[x > 3]
    with pytest.raises(ValueError, match=r"unknown chunk sizes.*compute_chunk_sizes\(\)"):
        FIR.apply(unknown)
    np.testing.assert_array_equal(FIR.apply(unknown.compute_chunk_sizes()).compute(),
                                  FIR.apply(np.arange(4.0, 400.0)))
    with pytest.raises(ValueError, match="fewer than the filter window"):
        FIR.apply(x[: FIR.window - 1])
    with pytest.raises(TypeError, match="unexpected keyword argument 'window'"):
        REALISATIONS["iir_bilinear"].apply(x, window=3)
    with pytest.raises(ValueError, match="initial"):
        REALISATIONS["iir_bilinear"].apply(x, initial="warm")
    dd = needs.module("dask.dataframe")
    with pytest.raises(TypeError, match="to_dask_array"):
        FIR.apply(dd.from_pandas(pd.Series(np.arange(100.0)), npartitions=2))


# ---------------------------------------------------------------------- pandas


def _index(kind: str, n: int, ts: float):
    if kind == "datetime":
        return pd.Timestamp("2024-05-01 12:00") + pd.to_timedelta(np.arange(n) * ts, unit="s")
    if kind == "timedelta":
        return pd.to_timedelta(np.arange(n) * ts, unit="s")
    if kind == "float":
        return pd.Index(100.0 + np.arange(n) * ts, name="t")
    if kind == "range":
        return pd.RangeIndex(7, 7 + n, name="sample")
    return pd.period_range("2024-01-01", periods=n, freq=pd.tseries.offsets.Milli())


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("kind", ["datetime", "timedelta", "float", "range"])
def test_pandas_keeps_the_index_and_equals_numpy(name, kind):
    f = REALISATIONS[name]
    y = _record(f, (2,), seed=4)
    idx = _index(kind, y.shape[-1], f.ts)
    s = pd.Series(y[0], index=idx, name="x")
    out = f.apply(s)
    ref = f.apply(y[0])
    df = pd.DataFrame(y.T, index=idx, columns=pd.Index(["a", "b"], name="sensor"))
    dout = f.apply(df)
    dref = f.apply(y.T, axis=0)
    if _n_out(f) is None:
        assert isinstance(out, pd.Series) and out.name == "x" and out.index.equals(idx)
        _assert_equal(f, out.to_numpy(), ref)
        assert isinstance(dout, pd.DataFrame) and dout.columns.equals(df.columns)
        assert dout.index.equals(idx)
        _assert_equal(f, dout.to_numpy(), dref)
    else:  # one column per derivative order
        assert list(out.columns) == list(f.orders) and out.columns.name == "order"
        assert out.index.equals(idx)
        _assert_equal(f, out.to_numpy().T, ref)
        assert dout.columns.names == ["order", "sensor"]
        for r, o in enumerate(f.orders):
            _assert_equal(f, dout[o].to_numpy(), dref[r])


def test_pandas_period_index_and_nullable_dtypes():
    f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
    t = np.arange(60) * 1e-3
    s = pd.Series(3 * t, index=_index("period", 60, 1e-3))
    np.testing.assert_allclose(f.apply(s).to_numpy()[9:], 3.0, rtol=1e-9)
    nullable = pd.Series(pd.array(np.arange(60), dtype="Int64"))
    np.testing.assert_array_equal(f.apply(nullable).to_numpy(), f.apply(np.arange(60.0)),
                                  strict=False)
    nullable[10] = pd.NA
    with pytest.raises(ValueError, match="NaN"):
        f.apply(nullable)
    assert np.isnan(f.apply(nullable, nan_policy="propagate").to_numpy()[10])


def test_pandas_a_12_khz_datetime_index_rounded_to_nanoseconds_passes():
    ts = 1 / 12000
    f = od.Jacobi(alpha=2, beta=2, N=0, T=2e-3).discretize(ts, order=1)
    n = 500
    for idx in (pd.Timestamp("2024") + pd.to_timedelta(np.arange(n) * ts, unit="s"),
                pd.date_range("2024", periods=n, freq="83333ns")):
        np.testing.assert_array_equal(np.diff(idx.asi8)[:3] // 1000, [83, 83, 83])
        out = f.apply(pd.Series(np.arange(n) * ts, index=idx))
        np.testing.assert_allclose(out.to_numpy()[f.window:], 1.0, rtol=1e-9)


def test_pandas_time_index_errors():
    y = np.arange(200.0)
    t = np.arange(200) * 1e-3
    with pytest.raises(ValueError, match=r"steps by 0\.002 s but the filter was designed for "
                                         r"ts=0\.001 s"):
        F1.apply(pd.Series(y, index=2 * t))
    with pytest.raises(ValueError, match=r"steps by 0\.0005 s .* ts=0\.001"):
        F1.apply(pd.Series(y, index=pd.date_range("2024", periods=200, freq="500us")))
    jitter = t.copy()
    jitter[50] += 3e-4
    with pytest.raises(ValueError, match=r"not uniform.*position 49.*d\.estimate.*"
                                         r"od\.differentiate\(y, t=\.\.\.\)"):
        F1.apply(pd.Series(y, index=jitter))
    with pytest.raises(ValueError, match="not uniform"):
        F1.apply(pd.Series(y, index=t[::-1]))
    with pytest.raises(ValueError, match=r"sample numbers.*step by 1 \(at position 4\).*dropna"):
        F1.apply(pd.Series(y).drop(5))
    with pytest.raises(ValueError, match="carries no time"):
        F1.apply(pd.Series(y, index=[f"s{i}" for i in range(200)]))
    stamps = pd.Timestamp("2024") + pd.to_timedelta(t, unit="s")
    with pytest.raises(ValueError, match="NaT at position 3"):
        F1.apply(pd.Series(y, index=stamps.where(np.arange(200) != 3)))
    with pytest.raises(ValueError, match="MultiIndex"):
        F1.apply(pd.Series(y, index=pd.MultiIndex.from_arrays([t, t])))
    with pytest.raises(ValueError, match="time runs along its index"):
        F1.apply(pd.DataFrame({"a": y, "b": y}), axis=1)
    with pytest.raises(TypeError, match="Series or a DataFrame"):
        F1.apply(pd.Index(y))
    with pytest.raises(TypeError, match="dtype object"):
        F1.apply(pd.DataFrame({"a": y, "b": ["x"] * 200}))


# ---------------------------------------------------------------------- xarray


@pytest.mark.parametrize("name", NAMES)
def test_xarray_keeps_dims_coords_attrs_and_equals_numpy(name):
    f = REALISATIONS[name]
    y = _record(f, (3,), seed=5)
    n = y.shape[-1]
    coords = {"time": pd.Timestamp("2024") + pd.to_timedelta(np.arange(n) * f.ts, unit="s"),
              "sensor": ["a", "b", "c"], "gain": ("sensor", [1.0, 2.0, 3.0])}
    a = xr.DataArray(y.T, dims=("time", "sensor"), coords=coords, name="v",
                     attrs={"units": "m"})
    ref = f.apply(y.T, axis=0)
    lazy = a.chunk({"time": max(1, n // 5), "sensor": 2})
    for arr in (a, lazy):
        out = f.apply(arr)
        assert isinstance(out, xr.DataArray) and out.name == "v" and out.attrs == a.attrs
        assert isinstance(out.data, da.Array) == (arr is lazy)  # a Dask DataArray stays lazy
        if _n_out(f) is None:
            assert out.dims == a.dims
        else:
            assert out.dims == ("order",) + a.dims and list(out["order"]) == list(f.orders)
        for c in coords:
            assert out[c].equals(a[c])
        _assert_equal(f, np.asarray(out.values), ref)


def test_xarray_dim_by_name_and_its_errors():
    y = np.sin(np.arange(300) * 0.01)
    a = xr.DataArray(np.stack([y, y]), dims=("ch", "t"), coords={"t": np.arange(300) * 1e-3})
    np.testing.assert_array_equal(F1.apply(a, dim="t").values, F1.apply(a.values))
    np.testing.assert_array_equal(F1.apply(a, dim="t", axis=1).values, F1.apply(a.values))
    with pytest.raises(ValueError, match=r"dim='time' is not a dimension.*\('ch', 't'\)"):
        F1.apply(a)
    with pytest.raises(ValueError, match="axis=0 is not the position 1"):
        F1.apply(a, dim="t", axis=0)
    with pytest.raises(ValueError, match="coordinate 't' steps by 0.002 s"):
        F1.apply(a.assign_coords(t=a.t * 2), dim="t")
    nocoord = xr.DataArray(y, dims=("time",))
    np.testing.assert_array_equal(F1.apply(nocoord).values, F1.apply(y))
    with pytest.raises(TypeError, match="Dataset"):
        F1.apply(xr.Dataset({"v": nocoord}))
    with pytest.raises(TypeError, match="dim='time' names a dimension of an xarray.DataArray"):
        F1.apply(y, dim="time")


# ---------------------------------------------------------------------- imports


def test_numpy_users_never_import_dask_pandas_or_xarray():
    code = (
        "import sys, numpy as np, orthodiff as od\n"
        "f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)\n"
        "g = od.Laguerre(alpha=2, N=0, T=1e-2).to_iir(1e-3, order=1)\n"
        "for h in (f, g):\n"
        "    h.apply(np.ones(100)); h.apply([1.0] * 20); h.apply_chunk(np.ones(5))\n"
        "print(sorted(m for m in ('dask', 'pandas', 'xarray') if m in sys.modules))\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=120, check=True)
    assert r.stdout.strip() == "[]"
