"""Arrays of any kind through one entry point: ``f.apply`` on a Dask array, a pandas Series or
DataFrame and an xarray DataArray, returning the same kind with the same index, coordinates
and (for Dask) laziness.  Every realisation's ``apply`` reaches :func:`apply_container`
through :func:`orthodiff.discrete.base.signal_apply`, which recognises these inputs by the
module of their type, so that numpy users never import Dask, pandas or xarray.

The rules:

- **pandas**: time runs along the index (a DataFrame's rows are samples, its columns
  channels; ``axis`` may only name the index: 0 or ``"index"``).  The index says when the
  samples were taken, and is checked against the filter:

  * a ``DatetimeIndex``, ``TimedeltaIndex`` or ``PeriodIndex``, or a float index (seconds):
    the steps must be uniform (to 1e-6 of the step, or two ticks of the index's unit: a 12 kHz
    DatetimeIndex rounded to nanoseconds steps by 83332 to 83335 ns) and their mean must
    equal the filter's ``ts`` (to 1e-6 relative, or less than one tick: a step a whole tick
    off, 2 s in a seconds index for ``ts = 1`` s, is another rate); otherwise a ``ValueError``
    naming both steps (a non-uniform index points to ``d.estimate`` /
    ``od.differentiate(y, t=...)`` for irregular stamps);
  * an integer index (a ``RangeIndex`` included) counts samples: it must step by exactly 1
    (a gap, e.g. after ``dropna()``, is an error), and there is no time to check;
  * any other index (text, categories, a MultiIndex) carries no time: a ``ValueError``.

  A Series gives a Series (name and attrs kept), a DataFrame a DataFrame (columns kept).  The
  state-variable filter has one output per derivative order: a Series gives a DataFrame with
  one column per order (the column index named ``"order"``), a DataFrame gives a DataFrame
  whose columns are the pairs ``(order, column)`` (a MultiIndex whose first level is
  ``"order"``).
- **xarray**: ``dim="time"`` (by default) names the time dimension; a DataArray without it is
  a ``ValueError`` listing its dimensions; a coordinate along it is checked as a pandas index
  is.  Dimensions, coordinates, name and attrs are kept; the state-variable filter adds a
  leading dimension ``"order"`` with the orders as its coordinate.  A Dask-backed DataArray
  stays lazy.
- **Dask**: the result is a lazy Dask array with the input's chunks (and, for the
  state-variable filter, one more leading chunk of all the orders).

  * FIR filters run through :func:`dask.array.map_overlap`: each block is extended by the
    ``window - 1`` samples before it (depth ``(window - 1, 0)`` along time, no boundary), so
    the warm-up NaNs stay exactly where numpy puts them and every block runs in parallel.
    Time chunks shorter than ``window - 1`` are merged (rechunked) first, and the result is
    rechunked back to the input's chunks.
  * IIR, state-variable, notch and recursive realisations carry their state exactly from
    chunk to chunk with :meth:`~orthodiff.discrete.base.DiscreteFilter.apply_chunk`: one
    chain of tasks along time per block-row of the other axes, the block-rows in parallel
    (never an approximate overlap).  Chunks of any length work.  A chain is sequential: as
    with Dask's own cumulative functions, a scheduler with more threads than chains computes
    input blocks ahead of it (one channel: up to the whole input, e.g. 160 MB of a 160 MB
    input on a two-worker cluster for the recursive realisation), so give a long record of
    few channels long time chunks, or stream it from a file.

  Unknown chunk sizes (NaN in ``x.chunks``) are a ``ValueError`` telling to call
  ``x.compute_chunk_sizes()``.  The dtype and shape are checked when the graph is built; the
  samples themselves (NaN under ``nan_policy="raise"``, integer counts for the recursive
  realisation) when it is computed.

Examples
--------
>>> import numpy as np, pandas as pd, orthodiff as od
>>> f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
>>> t = np.arange(50) * 1e-3
>>> s = pd.Series(3 * t, index=pd.Index(t, name="t"), name="position")
>>> d = f.apply(s)
>>> type(d).__name__, d.name, d.index.name, round(float(d.iloc[-1]), 9)
('Series', 'position', 't', 3.0)
"""

from __future__ import annotations

import math
import operator
from functools import partial

import numpy as np

from .._validation import check_axis, signal_dtype
from .base import check_signal_shape

__all__ = ["apply_container", "sample_period"]

#: relative tolerance of the index checks (uniform steps, step == ts)
INDEX_RTOL = 1e-6


def apply_container(f, apply, y, args: tuple, kwargs: dict):
    """Run ``apply`` (a realisation's numpy ``apply``) on a Dask, pandas or xarray ``y`` and
    return the same kind (see the module docstring for the rules).

    Parameters
    ----------
    f : DiscreteFilter
        The realisation.
    apply : callable
        Its ``apply`` (as wrapped by :func:`orthodiff.discrete.base.signal_apply`), called as
        ``apply(f, ndarray, axis, **options)`` on the numpy data.
    y : object
        The input.
    args : tuple
        Positional arguments after ``y`` (at most ``axis``).
    kwargs : dict
        Keyword arguments: ``axis``, ``dim`` (xarray only) and the options of ``apply``.

    Returns
    -------
    object
        The outputs, of the kind of ``y``.

    Raises
    ------
    TypeError
        For a container this module does not take (a pandas Index, a Dask DataFrame, an
        xarray Dataset), or ``dim=`` with anything but a DataArray.
    ValueError
        For a time index or coordinate that is not uniform or does not match ``f.ts``, a
        missing ``dim``, an ``axis`` that is not the time axis of a pandas object, unknown
        Dask chunk sizes.

    Examples
    --------
    >>> import numpy as np, xarray as xr, orthodiff as od
    >>> f = od.Laguerre(alpha=2, N=0, T=1e-2).to_iir(1e-3, order=1)
    >>> y = xr.DataArray(np.ones((2, 30)), dims=("sensor", "time"),
    ...                  coords={"time": np.arange(30) * 1e-3}, attrs={"units": "m"})
    >>> d = f.apply(y)
    >>> d.dims, d.attrs
    (('sensor', 'time'), {'units': 'm'})
    """
    kwargs = dict(kwargs)
    dim = kwargs.pop("dim", None)
    if len(args) > 1:
        raise TypeError(f"apply takes y and axis positionally, got {len(args) + 1} positional "
                        "arguments; pass the options by keyword (nan_policy=...)")
    axis_given = bool(args) or "axis" in kwargs
    axis = args[0] if args else kwargs.pop("axis", -1)
    top = type(y).__module__.partition(".")[0]
    name = type(y).__name__
    if dim is not None and not (top == "xarray" and name == "DataArray"):
        raise TypeError(f"dim={dim!r} names a dimension of an xarray.DataArray, but y is a "
                        f"{top}.{name}: pass axis= for the time axis instead")
    if top == "xarray":
        if name != "DataArray":
            raise TypeError(f"y is an xarray.{name}; apply takes one xarray.DataArray (e.g. "
                            "ds['name'] of a Dataset)")
        return _xarray(f, apply, y, "time" if dim is None else dim, axis, axis_given, kwargs)
    if top == "pandas":
        return _pandas(f, apply, y, axis, axis_given, kwargs)
    if top == "dask":
        import dask.array as da

        if not isinstance(y, da.Array):
            raise TypeError(f"y is a {type(y).__module__}.{name}; apply takes a dask.array.Array"
                            " (e.g. ddf.to_dask_array(lengths=True) of a Dask DataFrame)")
        return _dask(f, apply, y, axis, kwargs)
    return apply(f, y, axis, **kwargs)  # another array-like: the numpy rule decides


# ---------------------------------------------------------------------- time stamps


def sample_period(index, what: str = "the index") -> float | None:
    """The sampling period (s) a pandas index states, after checking that it is uniform;
    ``None`` for an integer index (sample numbers, which must step by 1).

    Parameters
    ----------
    index : pandas.Index
        A ``DatetimeIndex``, ``TimedeltaIndex``, ``PeriodIndex``, float index (seconds) or
        integer index (sample numbers).
    what : str
        Its name in the messages.

    Returns
    -------
    float or None
        The step in seconds (``None`` for sample numbers or fewer than two samples).

    Raises
    ------
    ValueError
        A non-uniform, decreasing or NaN/NaT-holding index, an integer index whose step is not
        1, or an index that carries no time (text, categories, a MultiIndex).

    Examples
    --------
    >>> import pandas as pd
    >>> sample_period(pd.date_range("2024-01-01", periods=5, freq="250us"))
    0.00025
    >>> sample_period(pd.RangeIndex(10)) is None
    True
    >>> sample_period(pd.Index([0.0, 0.1, 0.3]))
    Traceback (most recent call last):
    ...
    ValueError: the index is not uniform: its steps range from 0.1 to 0.2 s (the first ...
    """
    import pandas as pd

    if isinstance(index, pd.MultiIndex):
        raise ValueError(f"{what} is a MultiIndex; time must be one level: reset the others "
                         "into columns or select one record first")
    if isinstance(index, pd.PeriodIndex):
        index = index.to_timestamp()
    n = len(index)
    kind = index.dtype.kind
    if isinstance(index, (pd.DatetimeIndex, pd.TimedeltaIndex)):
        if index.hasnans:
            raise ValueError(f"{what} holds NaT at position "
                             f"{int(np.flatnonzero(index.isna())[0])}; drop or fill it first")
        if n < 2:
            return None
        unit = index.unit
        ticks = index.asi8
        tick = float(pd.Timedelta(1, unit=unit).total_seconds())
        # two ticks of slack: each stamp may be rounded (or truncated) to its unit
        return _uniform(np.diff(ticks), ticks[-1] - ticks[0], n, tick, 2.0, what)
    if kind == "f":
        t = index.to_numpy()
        if not np.isfinite(t).all():
            raise ValueError(f"{what} holds a non-finite time stamp at position "
                             f"{int(np.flatnonzero(~np.isfinite(t))[0])}; drop or fix it first")
        if n < 2:
            return None
        slack = 8 * np.finfo(float).eps * float(np.max(np.abs(t)))
        return _uniform(np.diff(t), t[-1] - t[0], n, 1.0, slack, what)
    if kind in "iu":
        if isinstance(index, pd.RangeIndex):
            ok, where = index.step == 1 or n < 2, 0
        else:
            steps = np.diff(index.to_numpy())
            bad = np.flatnonzero(steps != 1)
            ok, where = bad.size == 0, int(bad[0]) if bad.size else 0
        if not ok:
            raise ValueError(
                f"{what} is an integer index, read as sample numbers, but it does not step by 1 "
                f"(at position {where}); a gap means missing samples (e.g. after dropna()): "
                "fill them, or use d.estimate(t, y) / od.differentiate(y, t=...) for "
                "irregular samples")
        return None
    raise ValueError(
        f"{what} has dtype {index.dtype} and carries no time; give a DatetimeIndex, "
        "TimedeltaIndex, float index (seconds) or integer sample numbers, or pass the numpy "
        "values (.to_numpy())")


def _uniform(steps, span, n, unit_s, slack, what):
    """The uniform step in seconds of ``steps`` (in units of ``unit_s`` s), else ValueError."""
    step = span / (n - 1)
    tol = max(INDEX_RTOL * abs(step), slack)
    dev = np.abs(steps - step)
    if step <= 0 or float(dev.max()) > tol:
        ref = float(np.median(steps))  # the usual step, to point at the first odd one
        odd = np.flatnonzero(np.abs(steps - ref) > max(INDEX_RTOL * abs(ref), slack))
        first = int(odd[0]) if odd.size else 0
        lo, hi = float(steps.min()) * unit_s, float(steps.max()) * unit_s
        raise ValueError(
            f"{what} is not uniform: its steps range from {lo:.6g} to {hi:.6g} s (the first "
            f"irregular step after position {first}); these filters need uniform samples: "
            "resample, or use d.estimate(t, y) / od.differentiate(y, t=...) for irregular "
            "time stamps")
    return float(step) * unit_s


def _check_ts(f, index, what: str) -> None:
    import pandas as pd

    step = sample_period(index, what)
    if step is None:
        return
    err, tick = abs(step - f.ts), 0.0
    if isinstance(index, (pd.DatetimeIndex, pd.TimedeltaIndex)):
        # a step stamped in whole ticks (83333 ns for 12 kHz) is less than a tick from the
        # truth; a whole tick off (2 s in a seconds index for ts = 1 s) is another rate
        tick = float(pd.Timedelta(1, unit=index.unit).total_seconds())
    if err > INDEX_RTOL * f.ts and err > tick * (1.0 - 1e-9):
        raise ValueError(
            f"{what} steps by {step!r} s but the filter was designed for ts={f.ts!r} s; design "
            f"it for the data's sampling period (e.g. d.discretize({step:.6g}, order=...)) or "
            "resample the data")


# ---------------------------------------------------------------------- pandas


def _pandas_values(y):
    import pandas as pd

    dtypes = [y.dtype] if isinstance(y, pd.Series) else list(y.dtypes)
    if all(isinstance(dt, np.dtype) for dt in dtypes):
        return y.to_numpy()
    if all(pd.api.types.is_numeric_dtype(dt) and not pd.api.types.is_bool_dtype(dt)
           for dt in dtypes):  # nullable Int64/Float64: pd.NA becomes NaN (see nan_policy)
        return y.to_numpy(dtype=np.float64, na_value=np.nan)
    return y.to_numpy()  # refused by the dtype rule with its own message


def _pandas(f, apply, y, axis, axis_given, kwargs):
    import pandas as pd

    if not isinstance(y, (pd.Series, pd.DataFrame)):
        raise TypeError(f"y is a pandas.{type(y).__name__}; apply takes a Series or a "
                        "DataFrame (time along the index)")
    if axis_given and axis not in (0, "index", "rows") and not (
            isinstance(y, pd.Series) and axis == -1):
        raise ValueError(
            f"axis={axis!r}: a pandas {type(y).__name__}'s time runs along its index (rows are "
            "samples, columns channels); leave axis out, or transpose the frame (df.T) if "
            "time runs along its columns")
    _check_ts(f, y.index, "the index")
    out = apply(f, _pandas_values(y), 0, **kwargs)
    orders = getattr(f, "orders", None)
    if isinstance(y, pd.Series):
        if out.ndim == 1:
            res = pd.Series(out, index=y.index, name=y.name)
        else:
            res = pd.DataFrame(out.T, index=y.index,
                               columns=pd.Index(list(orders), name="order"))
    elif out.ndim == 2:
        res = pd.DataFrame(out, index=y.index, columns=y.columns)
    else:
        nout, n, ch = out.shape
        cols = pd.MultiIndex.from_product([list(orders), y.columns],
                                          names=["order", y.columns.name])
        res = pd.DataFrame(out.transpose(1, 0, 2).reshape(n, nout * ch), index=y.index,
                           columns=cols)
    res.attrs = dict(y.attrs)
    return res


# ---------------------------------------------------------------------- xarray


def _xarray(f, apply, y, dim, axis, axis_given, kwargs):
    import xarray as xr

    if dim not in y.dims:
        raise ValueError(f"dim={dim!r} is not a dimension of the DataArray (its dimensions are "
                         f"{tuple(y.dims)}); pass dim= naming the time dimension")
    ax = y.get_axis_num(dim)
    if axis_given and check_axis(axis, y.ndim) != ax:
        raise ValueError(f"axis={axis!r} is not the position {ax} of dim={dim!r}; give one "
                         "of them (dim= for a DataArray)")
    if dim in y.indexes:
        _check_ts(f, y.indexes[dim], f"the coordinate {dim!r}")
    out = apply(f, y.data, ax, **kwargs)
    if out.ndim == y.ndim:
        res = xr.DataArray(out, dims=y.dims, coords=y.coords, attrs=dict(y.attrs))
    else:
        res = xr.DataArray(out, dims=("order",) + tuple(y.dims), coords=y.coords,
                           attrs=dict(y.attrs)).assign_coords(order=list(f.orders))
    res.name = y.name  # (xarray would name it after a Dask array's graph key)
    return res


# ---------------------------------------------------------------------- dask


def _dask(f, apply, x, axis, kwargs):
    if x.ndim == 0:
        raise ValueError("y must be an array with at least one dimension")
    ax = check_axis(axis, x.ndim)
    for i, c in enumerate(x.chunks):
        if any(math.isnan(v) for v in c):
            raise ValueError(
                f"y is a dask array with unknown chunk sizes along axis {i} (e.g. after boolean "
                "indexing); call y.compute_chunk_sizes() first (or y = "
                "y.compute_chunk_sizes())")
    complex_ok, _ = getattr(apply, "signal_rule", (True, True))
    signal_dtype("y", x.dtype, complex_ok=complex_ok)
    W = int(getattr(f, "window", 1))
    check_signal_shape(x.shape, ax, window=W, ts=f.ts)
    # the options and the output dtype, checked once on a window of zeros
    meta = np.asarray(apply(f, np.zeros(W, dtype=x.dtype), 0, **kwargs))
    from .fir import FIRFilter

    if isinstance(f, FIRFilter):
        return _dask_fir(f, apply, x, ax, kwargs, meta.dtype)
    return _dask_chain(f, x, ax, kwargs, meta)


def _history_chunks(chunks: tuple, depth: int) -> tuple:
    """``chunks`` merged so that every chunk holds at least ``depth`` samples."""
    out, acc = [], 0
    for c in chunks:
        acc += c
        if acc >= depth:
            out.append(acc)
            acc = 0
    if acc:
        if out:
            out[-1] += acc
        else:
            out.append(acc)
    return tuple(out)


def _fir_block(block, f=None, apply=None, ax=0, depth=0, starts=(), kwargs=None, dtype=None,
               block_id=None):
    j = block_id[ax]
    first = j == 0
    try:
        if block.shape[ax] >= f.window:
            out = apply(f, block, ax, **kwargs)
        else:  # the first block holds window - 1 samples: all warm-up
            out = np.full(block.shape, np.nan, dtype=dtype)
    except ValueError as exc:
        s = starts[j] - (0 if first else depth)
        raise ValueError(f"{exc} [in the dask block of samples {s}..{starts[j + 1] - 1} along "
                         f"axis {ax}]") from None
    if not first and depth:
        out = out[(slice(None),) * ax + (slice(depth, None),)]
    return out


def _dask_fir(f, apply, x, ax, kwargs, dtype):
    import dask.array as da

    depth = f.window - 1
    tchunks = x.chunks[ax]
    y = x
    if depth and min(tchunks) < depth:
        y = x.rechunk({ax: _history_chunks(tchunks, depth)})
    starts = tuple(int(v) for v in np.concatenate([[0], np.cumsum(y.chunks[ax])]))
    fn = partial(_fir_block, f=f, apply=apply, ax=ax, depth=depth, starts=starts,
                 kwargs=kwargs, dtype=dtype)
    if depth:
        out = da.map_overlap(fn, y, depth={ax: (depth, 0)}, boundary="none", trim=False,
                             dtype=dtype, meta=np.empty((0,) * y.ndim, dtype=dtype),
                             chunks=y.chunks)
    else:  # one tap: no history needed
        out = da.map_blocks(fn, y, dtype=dtype, meta=np.empty((0,) * y.ndim, dtype=dtype))
    if out.chunks != x.chunks:
        out = out.rechunk(x.chunks)
    return out


def _run_chunk(f, block, state, options):
    return f.apply_chunk(block, state, -1, **options)


def _dask_chain(f, x, ax, kwargs, meta):
    import dask.array as da
    from dask.base import tokenize
    from dask.highlevelgraph import HighLevelGraph

    xt = da.moveaxis(x, ax, -1)
    lead = meta.shape[:-1]  # (n_orders,) for a state-variable filter, else ()
    token = tokenize(f.to_json(), xt.name, sorted(kwargs.items()))
    kind = type(f).__name__.lower()
    name, run, fkey = f"{kind}-apply-{token}", f"{kind}-chunk-{token}", f"{kind}-filter-{token}"
    step = partial(_run_chunk, options=dict(kwargs))
    dsk = {fkey: f}
    zeros = (0,) * len(lead)
    nt = xt.numblocks[-1]
    for idx in np.ndindex(*xt.numblocks[:-1]):
        state = None
        for j in range(nt):
            key = (run, *idx, j)
            dsk[key] = (step, fkey, (xt.name, *idx, j), state)
            dsk[(name, *zeros, *idx, j)] = (operator.getitem, key, 0)
            state = (operator.getitem, key, 1)
    graph = HighLevelGraph.from_collections(name, dsk, dependencies=[xt])
    chunks = tuple((n,) for n in lead) + xt.chunks
    out = da.Array(graph, name, chunks=chunks, dtype=meta.dtype,
                   meta=np.empty((0,) * len(chunks), dtype=meta.dtype))
    return da.moveaxis(out, -1, ax + len(lead))
