"""Readers for public bearing data sets (the data are not shipped: a user who has them can run
the whole pipeline).

* CWRU (Case Western Reserve University) ``.mat`` files: variables ``X<nnn>_DE_time``,
  ``X<nnn>_FE_time``, ``X<nnn>_BA_time`` (drive end, fan end, base accelerometers) and
  ``X<nnn>RPM``; the sampling rate (12 kHz or 48 kHz) is not stored in the file and must be
  given (as the period ``ts = 1/12000`` or ``1/48000`` s).
* PRONOSTIA / FEMTO (IEEE PHM 2012) ``acc_XXXXX.csv`` snapshots: columns hour, minute, second,
  microsecond, horizontal and vertical acceleration, 25.6 kHz, 2560 samples per snapshot,
  separated by ``,`` (some files use ``;``).
* Parquet files with one column per channel (pyarrow, an optional dependency imported only
  here); the schema metadata may carry ``ts`` (s), ``fs`` (Hz, as written by earlier versions
  and for other tools) and ``rpm``.

The data sets state their rates in Hz; the readers convert them to the sampling period ``ts``
(seconds) of :class:`~orthodiff.detection.VibrationRecord`.  The keyword ``fs=`` (Hz) of the
readers is deprecated (a :class:`DeprecationWarning`; pass ``ts=``).
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

import numpy as np

from .._validation import check_positive
from .bearing import VibrationRecord
from .bearing.units import sampling_period

__all__ = ["read_cwru", "read_femto_csv", "read_femto_directory", "read_parquet",
           "write_parquet", "read_record"]

_CWRU_CH = re.compile(r"^X(\d+)_(DE|FE|BA)_time$")
_CWRU_RPM = re.compile(r"^X(\d+)RPM$")
#: Sampling rate of the PRONOSTIA/FEMTO accelerometers (Hz, as the data set states it).
FEMTO_FS = 25600.0
#: Default sampling period of the CWRU files (12 kHz; the 48 kHz files need ``ts=1/48000``).
CWRU_TS = 1.0 / 12000.0


def read_cwru(path, *, ts: float = CWRU_TS, record: str | None = None,
              fs: float | None = None) -> VibrationRecord:
    """Read a CWRU ``.mat`` file.

    Parameters
    ----------
    path : path-like
        The ``.mat`` file.
    ts : float
        Sampling period in seconds (1/12000 or 1/48000 for the CWRU files; the rate is not
        stored in them).
    record : str, optional
        Record number (``"097"``) when a file holds several (some CWRU files do); default:
        the one with most channels.
    fs : float, optional
        Deprecated: the sampling rate in Hz instead of ``ts``.

    Returns
    -------
    VibrationRecord
        Channels ``"DE"``, ``"FE"``, ``"BA"`` (those present), ``rpm`` if stored.

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> from scipy.io import savemat
    >>> from orthodiff.detection.readers import read_cwru
    >>> path = os.path.join(tempfile.mkdtemp(), "97.mat")
    >>> savemat(path, {"X097_DE_time": np.zeros((100, 1)), "X097RPM": np.array([[1797]])})
    >>> rec = read_cwru(path)
    >>> rec.names, rec.rpm, rec.fs
    (('DE',), 1797.0, 12000.0)
    """
    from scipy.io import loadmat

    ts = sampling_period(fs=fs, where="read_cwru") if fs is not None else check_positive(
        "ts", ts)
    try:
        mat = loadmat(os.fspath(path), squeeze_me=True)
    except Exception as exc:  # scipy raises MatReadError, OSError, ValueError, ...
        raise ValueError(f"cannot read {path!s} as a MATLAB file: {exc}") from None
    recs: dict[str, dict] = {}
    rpms: dict[str, float] = {}
    for key, val in mat.items():
        m = _CWRU_CH.match(key)
        if m:
            recs.setdefault(m.group(1), {})[m.group(2)] = np.asarray(val, dtype=float).ravel()
            continue
        m = _CWRU_RPM.match(key)
        if m:
            rpms[m.group(1)] = float(np.asarray(val, dtype=float).ravel()[0])
    if not recs:
        keys = [k for k in mat if not k.startswith("__")]
        raise ValueError(f"{path!s} has no CWRU channels (X<nnn>_DE_time, _FE_time, _BA_time); "
                         f"its variables are {keys}")
    if record is None:
        record = max(recs, key=lambda r: (len(recs[r]), r))
    elif record not in recs:
        raise ValueError(f"record={record!r} is not in {path!s}; it holds {sorted(recs)}")
    ch = {k: recs[record][k] for k in ("DE", "FE", "BA") if k in recs[record]}
    rpm = rpms.get(record)
    return VibrationRecord(channels=ch, ts=ts, rpm=rpm if rpm and rpm > 0 else None,
                           meta={"source": "cwru", "path": os.fspath(path), "record": record})


def read_femto_csv(path) -> VibrationRecord:
    """Read one PRONOSTIA/FEMTO ``acc_*.csv`` snapshot.

    Parameters
    ----------
    path : path-like
        An ``acc_*.csv`` file (6 columns: hour, minute, second, microsecond, horizontal and
        vertical acceleration; ``,`` or ``;`` separated).

    Returns
    -------
    VibrationRecord
        Channels ``"horizontal"`` and ``"vertical"``, ``ts = 1/25600`` s; ``meta["time"]`` is
        the snapshot's clock time in seconds.

    Examples
    --------
    >>> import tempfile, os
    >>> from orthodiff.detection.readers import read_femto_csv
    >>> path = os.path.join(tempfile.mkdtemp(), "acc_00001.csv")
    >>> with open(path, "w") as f:
    ...     _ = f.write("9,39,39,0.0,0.1,-0.2\\n9,39,39,39.1,0.3,0.4\\n")
    >>> rec = read_femto_csv(path)
    >>> rec.n_samples, rec.fs, rec.meta["time"]
    (2, 25600.0, 34779.0)
    """
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as exc:
        raise ValueError(f"cannot read {p}: {exc}") from None
    delim = ";" if text.count(";") > text.count(",") else ","
    try:
        data = np.loadtxt(text.splitlines(), delimiter=delim, ndmin=2)
    except ValueError as exc:
        raise ValueError(f"{p} is not a FEMTO acceleration CSV: {exc}") from None
    if data.shape[1] != 6:
        raise ValueError(f"{p} has {data.shape[1]} columns; a FEMTO acceleration file has 6 "
                         "(hour, minute, second, microsecond, horizontal, vertical)")
    h, mnt, s, us = data[0, :4]
    return VibrationRecord(channels={"horizontal": data[:, 4].copy(),
                                     "vertical": data[:, 5].copy()},
                           ts=1.0 / FEMTO_FS, rpm=None,
                           meta={"source": "femto", "path": str(p),
                                 "time": float(h * 3600 + mnt * 60 + s + us * 1e-6)})


def read_femto_directory(path, *, pattern: str = "acc_*.csv") -> list[VibrationRecord]:
    """All snapshots of a FEMTO bearing directory, in file-name order.

    Parameters
    ----------
    path : path-like
        The directory.
    pattern : str
        Glob of the snapshot files.

    Returns
    -------
    list of VibrationRecord

    Examples
    --------
    >>> import tempfile, os
    >>> from orthodiff.detection.readers import read_femto_directory
    >>> d = tempfile.mkdtemp()
    >>> for k in (1, 2):
    ...     with open(os.path.join(d, f"acc_{k:05d}.csv"), "w") as f:
    ...         _ = f.write(f"9,39,{k},0.0,0.1,-0.2\\n9,39,{k},39.1,0.3,0.4\\n")
    >>> [r.meta["time"] for r in read_femto_directory(d)]
    [34741.0, 34742.0]
    """
    files = sorted(Path(path).glob(pattern))
    if not files:
        raise ValueError(f"no files matching {pattern!r} in {path!s}")
    return [read_femto_csv(f) for f in files]


def _pyarrow():
    try:
        import pyarrow.parquet as pq
    except ImportError as exc:
        raise ImportError("Parquet support needs pyarrow (pip install pyarrow)") from exc
    return pq


def _stored_period(meta: dict) -> float | None:
    if "ts" in meta:
        return check_positive("ts", float(meta["ts"]))
    if "fs" in meta:  # Hz: files of earlier versions and of other tools
        return 1.0 / check_positive("fs", float(meta["fs"]))
    return None


def read_parquet(path, *, ts: float | None = None, rpm: float | None = None,
                 columns: list | None = None, fs: float | None = None) -> VibrationRecord:
    """Read a Parquet file with one numeric column per channel.

    Parameters
    ----------
    path : path-like
        The Parquet file (needs pyarrow).
    ts : float, optional
        Sampling period in seconds; default: the schema metadata ``ts`` (s), else ``fs``
        (Hz, converted; files of earlier versions and other tools).  It must be known one way
        or the other.
    rpm : float, optional
        Shaft speed; default: the metadata ``rpm``.
    columns : list, optional
        Columns to read (default all numeric columns).
    fs : float, optional
        Deprecated: the sampling rate in Hz instead of ``ts``.

    Returns
    -------
    VibrationRecord

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> from orthodiff.detection import VibrationRecord
    >>> from orthodiff.detection.readers import read_parquet, write_parquet
    >>> path = os.path.join(tempfile.mkdtemp(), "rec.parquet")
    >>> write_parquet(path, VibrationRecord({"acc": np.arange(4.0)}, ts=1e-4, rpm=1800.0))
    >>> rec = read_parquet(path)
    >>> rec.ts, rec.rpm, rec.channel().tolist()
    (0.0001, 1800.0, [0.0, 1.0, 2.0, 3.0])
    """
    if fs is not None:
        ts = sampling_period(ts, fs, where="read_parquet")
    pq = _pyarrow()
    try:
        table = pq.read_table(os.fspath(path), columns=columns)
    except Exception as exc:  # pyarrow raises its own error classes
        raise ValueError(f"cannot read {path!s} as Parquet: {exc}") from None
    meta = {k.decode(): v.decode() for k, v in (table.schema.metadata or {}).items()}
    if ts is None:
        ts = _stored_period(meta)
        if ts is None:
            raise ValueError(f"{path!s} stores no 'ts' (or 'fs') metadata; pass ts=... (s)")
    if rpm is None and "rpm" in meta:
        rpm = float(meta["rpm"])
    ch = {}
    for name in table.column_names:
        col = table.column(name).to_numpy()
        if col.dtype.kind not in "fiu":
            continue
        ch[name] = np.asarray(col, dtype=float)
    if not ch:
        raise ValueError(f"{path!s} has no numeric column")
    return VibrationRecord(channels=ch, ts=ts, rpm=rpm,
                           meta={"source": "parquet", "path": os.fspath(path)})


def _parquet_period(path) -> float | None:
    """The sampling period stored in a Parquet file's metadata, or None."""
    pq = _pyarrow()
    try:
        schema = pq.read_schema(os.fspath(path))
    except Exception as exc:  # pyarrow raises its own error classes
        raise ValueError(f"cannot read {path!s} as Parquet: {exc}") from None
    return _stored_period({k.decode(): v.decode() for k, v in (schema.metadata or {}).items()})


def write_parquet(path, record: VibrationRecord) -> None:
    """Write a record as Parquet, one column per channel.

    The schema metadata holds ``ts`` (s), ``fs`` (Hz, for earlier versions and other tools)
    and ``rpm`` when known.

    Parameters
    ----------
    path : path-like
        The file to write (needs pyarrow).
    record : VibrationRecord

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> from orthodiff.detection import VibrationRecord
    >>> from orthodiff.detection.readers import read_record, write_parquet
    >>> path = os.path.join(tempfile.mkdtemp(), "rec.parquet")
    >>> write_parquet(path, VibrationRecord({"x": np.zeros(3), "y": np.ones(3)}, ts=2e-5))
    >>> read_record(path).names
    ('x', 'y')
    """
    pq = _pyarrow()
    import pyarrow as pa

    meta = {"ts": repr(record.ts), "fs": repr(record.fs)}
    if record.rpm is not None:
        meta["rpm"] = repr(record.rpm)
    table = pa.table({k: np.asarray(v, dtype=float) for k, v in record.channels.items()})
    table = table.replace_schema_metadata(meta)
    pq.write_table(table, os.fspath(path))


def read_record(path, *, ts: float | None = None, rpm: float | None = None,
                fs: float | None = None) -> VibrationRecord:
    """Read a record, dispatching on the file extension: ``.mat`` (CWRU), ``.csv`` (FEMTO),
    ``.parquet``.

    Parameters
    ----------
    path : path-like
        The file.
    ts : float, optional
        Sampling period in seconds: for CWRU files the rate (default 1/12000 s); for the
        others a check against the file's rate.
    rpm : float, optional
        Shaft speed, replacing the file's.
    fs : float, optional
        Deprecated: the sampling rate in Hz instead of ``ts``.

    Returns
    -------
    VibrationRecord

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> from orthodiff.detection import VibrationRecord
    >>> from orthodiff.detection.readers import read_record, write_parquet
    >>> path = os.path.join(tempfile.mkdtemp(), "rec.parquet")
    >>> write_parquet(path, VibrationRecord({"acc": np.zeros(3)}, ts=1e-4))
    >>> read_record(path, rpm=1500.0).rpm
    1500.0
    >>> read_record(path, ts=2e-4)
    Traceback (most recent call last):
        ...
    ValueError: ts=0.0002 s does not match the file's sampling period 0.0001 s (10000.0 Hz)
    """
    if fs is not None:
        ts = sampling_period(ts, fs, where="read_record")
    elif ts is not None:
        ts = check_positive("ts", ts)
    suffix = Path(path).suffix.lower()
    if suffix == ".mat":
        rec = read_cwru(path, ts=CWRU_TS if ts is None else ts)
    elif suffix == ".csv":
        rec = read_femto_csv(path)
    elif suffix in (".parquet", ".pq"):
        rec = read_parquet(path, rpm=rpm, ts=ts if _parquet_period(path) is None else None)
    else:
        raise ValueError(f"{path!s}: unknown extension {suffix!r}; expected .mat (CWRU), .csv "
                         "(PRONOSTIA/FEMTO) or .parquet")
    if ts is not None and suffix != ".mat" and not math.isclose(rec.ts, ts, rel_tol=1e-5):
        raise ValueError(f"ts={ts!r} s does not match the file's sampling period {rec.ts!r} s "
                         f"({rec.fs!r} Hz)")
    if rpm is not None:
        from dataclasses import replace

        rec = replace(rec, rpm=rpm)
    return rec
