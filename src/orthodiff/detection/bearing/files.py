"""Monitoring records in files: one record read in pieces (bounded memory, the verdict of
:meth:`BearingModel.monitor`), and many records, one task each, here or on a Dask cluster,
with one row per record and channel.

Formats: Parquet (one numeric column per channel; ``ts``/``fs``/``rpm`` in the schema
metadata, read batch by batch), NPY (a 1-d array is one channel, a 2-d array one channel per
column named ``"0"``, ``"1"``, ...; memory-mapped; the sampling period must be given), CSV
with a header (one channel per column, a column ``t``/``time`` is skipped; the sampling
period must be given; block by block), and, read whole as :func:`read_record` reads them,
CWRU ``.mat`` files and PRONOSTIA/FEMTO ``acc_*.csv`` snapshots (a header-less CSV of six
columns).

Examples
--------
>>> import os, tempfile
>>> from orthodiff.detection import BearingSimulator, fit_bearing_model
>>> from orthodiff.detection.readers import write_parquet
>>> sim = BearingSimulator()
>>> m = fit_bearing_model(sim.simulate(0.25, seed=0).channel(), sim.ts, rpm=sim.rpm)
>>> m = m.calibrate(sim.simulate(1.0, seed=1).channel())
>>> d = tempfile.mkdtemp()
>>> paths = [os.path.join(d, f"{k}.parquet") for k in ("healthy", "ball")]
>>> write_parquet(paths[0], sim.simulate(0.5, seed=2))
>>> write_parquet(paths[1], sim.simulate(0.5, fault="ball", seed=3))
>>> table = monitor_files(paths + [os.path.join(d, "missing.parquet")], m)
>>> for r in table:
...     print(os.path.basename(r.record), r.status, r.verdict)
healthy.parquet ok healthy
ball.parquet ok fault
missing.parquet error None
"""

from __future__ import annotations

import functools
import math
import os
from dataclasses import asdict, dataclass, fields

import numpy as np

from .validity import RecordCheck

__all__ = ["CHUNK_ROWS", "MONITOR_COLUMNS", "MonitorRow", "MonitorTable", "RecordSource",
           "monitor_chunks", "monitor_files", "monitor_record", "open_record"]

#: Rows per piece when a record is read in pieces (2**18).
CHUNK_ROWS = 1 << 18


@dataclass(frozen=True)
class MonitorRow:
    """One record and channel of :func:`monitor_files`.

    Attributes
    ----------
    record : str
        The file.
    channel : str or None
        The channel (None when the record could not be read at all).
    status : str
        ``"ok"`` (a verdict, possibly ``"invalid"``) or ``"error"`` (see ``reason``).
    verdict : str or None
        ``"healthy"``, ``"fault"`` or ``"invalid"`` (an unusable record: ``reason`` says why).
    ratio_max : float or None
        Peak residual / threshold (> 1: an alarm).
    max, threshold, mean, fraction_above : float or None
        The statistics of :meth:`MonitorResult.to_dict`.
    first_alarm : float or None
        Time of the first alarm (s from the first sample).
    samples : int or None
        Samples of the channel.
    reason : str or None
        Why the record is invalid or failed.

    Examples
    --------
    >>> MonitorRow("a.npy", "0", "error", reason="cannot read").to_dict()["reason"]
    'cannot read'
    """

    record: str
    channel: str | None
    status: str
    verdict: str | None = None
    ratio_max: float | None = None
    max: float | None = None
    threshold: float | None = None
    first_alarm: float | None = None
    fraction_above: float | None = None
    mean: float | None = None
    samples: int | None = None
    reason: str | None = None

    def to_dict(self) -> dict:
        """The row as a dict (the keys of :data:`MONITOR_COLUMNS`).

        Examples
        --------
        >>> list(MonitorRow("a.npy", "0", "ok").to_dict())[:3]
        ['record', 'channel', 'status']
        """
        return asdict(self)


#: The columns of a monitoring table, in order.
MONITOR_COLUMNS = tuple(f.name for f in fields(MonitorRow))


class MonitorTable(tuple):
    """The rows of :func:`monitor_files` (a tuple of :class:`MonitorRow`), with
    :meth:`to_frame` (pandas, optional) and :meth:`to_dicts`.

    Examples
    --------
    >>> t = MonitorTable([MonitorRow("a.npy", "0", "ok", verdict="healthy"),
    ...                   MonitorRow("b.npy", None, "error", reason="no such file")])
    >>> len(t), t.failed
    (2, 1)
    """

    @property
    def failed(self) -> int:
        """Rows with ``status == "error"``."""
        return sum(r.status != "ok" for r in self)

    def to_dicts(self) -> list[dict]:
        """One dict per row.

        Examples
        --------
        >>> MonitorTable([MonitorRow("a.npy", "0", "ok")]).to_dicts()[0]["record"]
        'a.npy'
        """
        return [r.to_dict() for r in self]

    def to_frame(self):
        """A ``pandas.DataFrame`` with the columns :data:`MONITOR_COLUMNS` (needs pandas).

        Examples
        --------
        >>> MonitorTable([MonitorRow("a.npy", "0", "ok")]).to_frame().shape
        (1, 12)
        """
        try:
            import pandas as pd
        except ImportError as exc:
            raise ImportError("to_frame() needs pandas: pip install pandas (or use "
                              "to_dicts())") from exc
        return pd.DataFrame(self.to_dicts(), columns=list(MONITOR_COLUMNS))


# ------------------------------------------------------------------------ sources


class RecordSource:
    """The channels of a record file, read in pieces (:func:`open_record`).

    Attributes
    ----------
    path : str
        The file.
    names : tuple of str
        The channels.
    ts : float
        The sampling period (s).
    rpm : float or None
        The shaft speed stored in the file (or given).
    meta : dict
        ``source`` (``"parquet"``, ``"npy"``, ``"csv"``, ``"cwru"``, ``"femto"``).

    Examples
    --------
    >>> import os, tempfile, numpy as np
    >>> path = os.path.join(tempfile.mkdtemp(), "r.npy")
    >>> np.save(path, np.zeros((10, 2)))
    >>> src = open_record(path, ts=1e-4)
    >>> src.names, [c.shape for c in src.chunks(4, ["1"])]
    (('0', '1'), [(4, 1), (4, 1), (2, 1)])
    """

    def __init__(self, path, names, ts, rpm, meta, chunker):
        self.path, self.names, self.ts, self.rpm, self.meta = path, tuple(names), ts, rpm, meta
        self._chunker = chunker

    def chunks(self, rows: int = CHUNK_ROWS, channels=None):
        """The samples of ``channels`` (default all) in pieces ``(m, len(channels))``.

        Parameters
        ----------
        rows : int
            Rows per piece.
        channels : sequence of str, optional
            Channel names.

        Yields
        ------
        numpy.ndarray
        """
        channels = list(self.names) if channels is None else list(channels)
        for c in channels:
            if c not in self.names:
                raise ValueError(f"channel={c!r} is not in {self.path}; it has {self.names}")
        yield from self._chunker(rows, channels)


def _check_ts(ts, path, what):
    if ts is None:
        raise ValueError(f"{path}: {what} stores no sampling rate; pass ts=... (s) (--fs on "
                         "the command line)")
    ts = float(ts)
    if not (math.isfinite(ts) and ts > 0):
        raise ValueError(f"ts={ts!r} must be a positive number of seconds")
    return ts


def open_record(path, *, ts: float | None = None, rpm: float | None = None) -> RecordSource:
    """Open a record file to read its channels in pieces (the formats of the module notes).

    Parameters
    ----------
    path : str or os.PathLike
        The record.
    ts : float, optional
        Sampling period (s): required for NPY and CSV-with-header records; for the others
        a check against the file's (CWRU: the rate, default 1/12000 s).
    rpm : float, optional
        Shaft speed, replacing the file's.

    Returns
    -------
    RecordSource

    Raises
    ------
    ValueError
        If the file is missing or not what its extension says, or the sampling period is
        unknown or does not match.

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "r.npy")
    >>> with open(path, "w") as fh:
    ...     _ = fh.write("not an array")
    >>> try:
    ...     open_record(path, ts=1e-4)
    ... except ValueError as exc:
    ...     print(str(exc).split("' ")[-1])
    is not an NPY file (it has no NPY header)
    """
    from ...io import detect_format, open_table

    name = os.fspath(path)
    low = name.lower()
    if low.endswith(".mat"):
        return _in_memory(name, ts, rpm)
    kind, _ = detect_format(name)
    if kind == "parquet" or low.endswith((".parquet", ".pq")):
        return _parquet(name, ts, rpm)
    tab = open_table(name)
    if kind == "csv" and len(tab.names) == 6 and tab.names == tuple(map(str, range(6))):
        return _in_memory(name, ts, rpm)  # a header-less six-column CSV: a FEMTO snapshot
    what = "an NPY array" if kind == "npy" else "a CSV file"
    ts = _check_ts(ts, name, what)
    idx = [i for i, n in enumerate(tab.names) if n not in ("t", "time", "")]
    names = [tab.names[i] for i in idx]
    if not names:
        raise ValueError(f"{name} has no channel (only a time column)")

    def chunker(rows, channels):
        cols = [idx[names.index(c)] for c in channels]
        yield from tab.chunks(rows, columns=cols)

    return RecordSource(name, names, ts, rpm, {"source": kind}, chunker)


def _in_memory(name, ts, rpm):
    from ..readers import read_record

    rec = read_record(name, ts=ts, rpm=rpm)

    def chunker(rows, channels):
        n = rec.n_samples
        for a in range(0, n, rows):
            yield np.column_stack([np.asarray(rec.channels[c][a:a + rows], dtype=float)
                                   for c in channels])

    return RecordSource(name, rec.names, rec.ts, rec.rpm, dict(rec.meta), chunker)


def _parquet(name, ts, rpm):
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError as exc:
        raise ImportError("Parquet support needs pyarrow (pip install pyarrow)") from exc
    try:
        with pq.ParquetFile(name) as pf:
            schema = pf.schema_arrow
    except (pa.ArrowException, OSError) as exc:
        raise ValueError(f"cannot read {name} as Parquet: {exc}") from None
    meta = {k.decode(): v.decode() for k, v in (schema.metadata or {}).items()}
    stored = None
    if "ts" in meta:
        stored = float(meta["ts"])
    elif "fs" in meta:
        stored = 1.0 / float(meta["fs"])
    if stored is not None:
        if ts is not None and not math.isclose(stored, ts, rel_tol=1e-5):
            raise ValueError(f"ts={ts!r} s does not match the file's sampling period "
                             f"{stored!r} s ({1 / stored!r} Hz)")
        ts = stored
    ts = _check_ts(ts, name, "the Parquet file")
    if rpm is None and "rpm" in meta:
        rpm = float(meta["rpm"])
    names = [f.name for f in schema if pa.types.is_integer(f.type)
             or pa.types.is_floating(f.type)]
    if not names:
        raise ValueError(f"{name} has no numeric column")

    def chunker(rows, channels):
        try:
            with pq.ParquetFile(name, pre_buffer=False, buffer_size=1 << 20) as pf:
                for batch in pf.iter_batches(batch_size=rows, columns=list(channels)):
                    out = np.empty((batch.num_rows, len(channels)))
                    for j in range(len(channels)):
                        col = batch.column(j).cast(pa.float64())
                        out[:, j] = col.to_numpy(zero_copy_only=False)
                    yield out
        except (pa.ArrowException, OSError) as exc:
            raise ValueError(f"cannot read {name} as Parquet: {exc}") from None

    return RecordSource(name, names, ts, rpm, {"source": "parquet"}, chunker)


# ----------------------------------------------------------------------- monitoring


class _Channel:
    """The monitoring of one channel fed in pieces."""

    def __init__(self, model):
        self.model = model
        self.check = RecordCheck()
        self.stream = model.stream()
        self.th = model.threshold
        self.n = self.n_fin = self.alarms = 0
        self.total, self.peak, self.first = 0.0, -math.inf, None
        self.broken = False

    def add(self, y: np.ndarray) -> None:
        self.check.add(y)
        if not self.broken:
            if not np.all(np.isfinite(y)):
                self.broken = True  # invalid (non-finite); the check counts on
            else:
                r = self.stream.process(y)
                fin = r[np.isfinite(r)]
                if fin.size:
                    self.n_fin += fin.size
                    self.total += float(fin.sum())
                    self.peak = max(self.peak, float(fin.max()))
                    a = self.th.exceeds(r)
                    k = int(np.count_nonzero(a))
                    if k and self.first is None:
                        self.first = self.n + int(np.argmax(a))
                    self.alarms += k
        self.n += y.size

    def result(self) -> dict:
        th, m = self.th, self.model
        reason = self.check.reason()
        if reason is not None:
            return {"verdict": "invalid", "threshold": th.upper, "mean": None, "max": None,
                    "fraction_above": None, "first_alarm": None, "ratio_max": None,
                    "reason": reason}
        need = m.filters[0].window
        if self.n < need:
            raise ValueError(f"y has {self.n} samples, fewer than the window of {need}")
        if self.n_fin == 0:
            raise ValueError("the record is too short: the residual has no valid sample (it "
                             "needs the filter window plus the moving average)")
        return {"verdict": "fault" if self.alarms else "healthy", "threshold": th.upper,
                "mean": self.total / self.n_fin, "max": self.peak,
                "fraction_above": self.alarms / self.n_fin,
                "first_alarm": None if self.first is None else self.first * m.ts,
                "ratio_max": self.peak / th.upper, "reason": None}


def _check_model(model, ts) -> None:
    if model.threshold is None:
        raise ValueError("the model has no threshold; call calibrate(fault_free) first")
    if not math.isclose(ts, model.ts, rel_tol=1e-9):
        raise ValueError(f"ts={ts!r} s ({1 / ts!r} Hz) does not match the model's "
                         f"ts={model.ts!r} s ({model.fs!r} Hz); fit a model at this sampling "
                         "period")


def monitor_chunks(model, chunks, *, ts: float) -> dict:
    """The verdict of :meth:`BearingModel.monitor` on one channel given in pieces (bounded
    memory): the fields of :meth:`MonitorResult.to_dict` (the same verdict, alarm time and
    reason; the mean to rounding), plus ``samples``.

    Parameters
    ----------
    model : BearingModel
        A calibrated model.
    chunks : iterable of array_like
        The channel's samples, piece after piece.
    ts : float
        Their sampling period (s), checked against the model's.

    Returns
    -------
    dict

    Raises
    ------
    ValueError
        As :meth:`BearingModel.monitor` (no threshold, another sampling period, a record
        shorter than the window or with no valid residual sample).

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff.detection import BearingSimulator, fit_bearing_model
    >>> sim = BearingSimulator()
    >>> m = fit_bearing_model(sim.simulate(0.25, seed=0).channel(), sim.ts, rpm=sim.rpm)
    >>> m = m.calibrate(sim.simulate(1.0, seed=1).channel())
    >>> y = sim.simulate(0.5, fault="outer-race", seed=2).channel()
    >>> out = monitor_chunks(m, np.array_split(y, 5), ts=sim.ts)
    >>> out["verdict"], out["first_alarm"] == m.monitor(y).first_alarm
    ('fault', True)
    """
    _check_model(model, ts)
    ch = _Channel(model)
    for y in chunks:
        ch.add(np.asarray(y, dtype=float).ravel())
    return {**ch.result(), "samples": ch.n}


def monitor_record(path, model, *, channel: str | None = None, ts: float | None = None,
                   chunk_rows: int = CHUNK_ROWS, progress=None) -> list[MonitorRow]:
    """The rows of one record file: one per channel (or the one ``channel``), its pieces read
    once for all channels; a record that cannot be read is one row with ``status="error"``,
    a channel that fails its own row.

    Parameters
    ----------
    path : str or os.PathLike
        The record (the formats of the module notes).
    model : BearingModel
        A calibrated model (its sampling period is the default ``ts``).
    channel : str, optional
        The one channel to monitor (default: every channel).
    ts : float, optional
        The sampling period (s) of a record that does not store it (default: the model's).
    chunk_rows : int
        Rows per piece.
    progress : callable, optional
        Called with the number of rows of each piece read (e.g. a progress bar's
        ``update``).

    Returns
    -------
    list of MonitorRow

    Examples
    --------
    >>> import os, tempfile, numpy as np
    >>> from orthodiff.detection import BearingSimulator, fit_bearing_model
    >>> sim = BearingSimulator()
    >>> m = fit_bearing_model(sim.simulate(0.25, seed=0).channel(), sim.ts, rpm=sim.rpm)
    >>> m = m.calibrate(sim.simulate(1.0, seed=1).channel())
    >>> path = os.path.join(tempfile.mkdtemp(), "two.npy")
    >>> np.save(path, np.column_stack([sim.simulate(0.5, seed=2).channel(), np.zeros(6000)]))
    >>> [(r.channel, r.verdict) for r in monitor_record(path, m, chunk_rows=1000)]
    [('0', 'healthy'), ('1', 'invalid')]
    """
    name = os.fspath(path)
    try:
        src = open_record(name, ts=model.ts if ts is None else ts)
        _check_model(model, src.ts)
        channels = list(src.names) if channel is None else [channel]
        for c in channels:
            if c not in src.names:
                raise ValueError(f"channel={c!r} is not in the record; it has {src.names}")
        mons = {c: _Channel(model) for c in channels}
        errors: dict = {}
        for piece in src.chunks(chunk_rows, channels):
            if progress is not None:
                progress(piece.shape[0])
            for j, c in enumerate(channels):
                if c in errors:
                    continue
                try:
                    mons[c].add(np.ascontiguousarray(piece[:, j]))
                except ValueError as exc:
                    errors[c] = _first_line(exc)
    except (ValueError, OSError, ImportError) as exc:
        return [MonitorRow(name, channel, "error", reason=_first_line(exc))]
    rows = []
    for c in channels:
        if c in errors:
            rows.append(MonitorRow(name, c, "error", samples=mons[c].n, reason=errors[c]))
            continue
        try:
            res = mons[c].result()
        except ValueError as exc:
            rows.append(MonitorRow(name, c, "error", samples=mons[c].n,
                                   reason=_first_line(exc)))
            continue
        if mons[c].check.nonfinite:
            ch = mons[c].check
            res["reason"] = (f"{ch.nonfinite} of {ch.samples} samples are NaN or inf (first at "
                             f"sample {ch.first_nonfinite}, counted from 0 at the first "
                             f"sample of {name})")
        rows.append(MonitorRow(name, c, "ok", samples=mons[c].n, **res))
    return rows


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__


def monitor_files(paths, model, *, channel: str | None = None, ts: float | None = None,
                  client=None, workers: int | None = None,
                  chunk_rows: int = CHUNK_ROWS) -> MonitorTable:
    """Monitor many record files: one task per file (:func:`monitor_record`), here, on the
    Dask ``client`` given, or on a local cluster of ``workers`` processes; one row per
    record and channel, in the order of ``paths``.

    A record that cannot be read is reported in its row (``status="error"``, ``reason``),
    and so is a worker process that died on it (Dask's ``KilledWorker``, after its
    ``distributed.scheduler.allowed-failures`` retries); the other records complete.

    Parameters
    ----------
    paths : sequence of str or os.PathLike
        The records.
    model : BearingModel
        A calibrated model.
    channel : str, optional
        The one channel to monitor in each record (default: every channel).
    ts : float, optional
        The sampling period of records that do not store it (default: the model's).
    client : dask.distributed.Client, optional
        Run on this cluster.
    workers : int, optional
        Without ``client``: start a ``LocalCluster`` of so many single-threaded processes
        for the run (needs the extra ``dask``).
    chunk_rows : int
        Rows per piece of each record.

    Returns
    -------
    MonitorTable
        The rows (``to_frame()`` for a pandas DataFrame).

    Examples
    --------
    >>> import os, tempfile, numpy as np
    >>> from orthodiff.detection import BearingSimulator, fit_bearing_model
    >>> sim = BearingSimulator()
    >>> m = fit_bearing_model(sim.simulate(0.25, seed=0).channel(), sim.ts, rpm=sim.rpm)
    >>> m = m.calibrate(sim.simulate(1.0, seed=1).channel())
    >>> path = os.path.join(tempfile.mkdtemp(), "r.npy")
    >>> np.save(path, sim.simulate(0.5, fault="inner-race", seed=4).channel())
    >>> row, = monitor_files([path], m)
    >>> row.verdict, row.ratio_max > 1
    ('fault', True)
    """
    from ...batch import run_tasks

    items = [os.fspath(p) for p in paths]
    func = functools.partial(monitor_record, model=model, channel=channel, ts=ts,
                             chunk_rows=chunk_rows)
    rows = []
    for r in run_tasks(func, items, client=client, workers=workers):
        if r.ok:
            rows.extend(r.value)
        else:
            rows.append(MonitorRow(r.item, channel, "error", reason=r.error))
    return MonitorTable(rows)
