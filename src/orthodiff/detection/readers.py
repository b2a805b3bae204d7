"""Readers for public bearing data sets (the data are not shipped: a user who has them can run
the whole pipeline).

* CWRU (Case Western Reserve University) ``.mat`` files: variables ``X<nnn>_DE_time``,
  ``X<nnn>_FE_time``, ``X<nnn>_BA_time`` (drive end, fan end, base accelerometers) and
  ``X<nnn>RPM``; the sampling rate (12 kHz or 48 kHz) is not stored in the file and must be
  given.
* PRONOSTIA / FEMTO (IEEE PHM 2012) ``acc_XXXXX.csv`` snapshots: columns hour, minute, second,
  microsecond, horizontal and vertical acceleration, 25.6 kHz, 2560 samples per snapshot,
  separated by ``,`` (some files use ``;``).
* Parquet files with one column per channel (pyarrow, an optional dependency imported only
  here); the schema metadata may carry ``fs`` and ``rpm``.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from .._validation import check_positive
from .bearing import VibrationRecord

__all__ = ["read_cwru", "read_femto_csv", "read_femto_directory", "read_parquet",
           "write_parquet", "read_record"]

_CWRU_CH = re.compile(r"^X(\d+)_(DE|FE|BA)_time$")
_CWRU_RPM = re.compile(r"^X(\d+)RPM$")
FEMTO_FS = 25600.0


def read_cwru(path, *, fs: float = 12000.0, record: str | None = None) -> VibrationRecord:
    """Read a CWRU ``.mat`` file.

    Parameters
    ----------
    path : path-like
        The ``.mat`` file.
    fs : float
        Sampling frequency in Hz (12000 or 48000 for the CWRU files; not stored in them).
    record : str, optional
        Record number (``"097"``) when a file holds several (some CWRU files do); default:
        the one with most channels.

    Returns
    -------
    VibrationRecord
        Channels ``"DE"``, ``"FE"``, ``"BA"`` (those present), ``rpm`` if stored.
    """
    from scipy.io import loadmat

    fs = check_positive("fs", fs)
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
    return VibrationRecord(channels=ch, fs=fs, rpm=rpm if rpm and rpm > 0 else None,
                           meta={"source": "cwru", "path": os.fspath(path), "record": record})


def read_femto_csv(path) -> VibrationRecord:
    """Read one PRONOSTIA/FEMTO ``acc_*.csv`` snapshot (channels ``"horizontal"`` and
    ``"vertical"``, 25.6 kHz); ``meta["time"]`` is the snapshot's clock time in seconds."""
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
                           fs=FEMTO_FS, rpm=None,
                           meta={"source": "femto", "path": str(p),
                                 "time": float(h * 3600 + mnt * 60 + s + us * 1e-6)})


def read_femto_directory(path, *, pattern: str = "acc_*.csv") -> list[VibrationRecord]:
    """All snapshots of a FEMTO bearing directory, in file-name order."""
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


def read_parquet(path, *, fs: float | None = None, rpm: float | None = None,
                 columns: list | None = None) -> VibrationRecord:
    """Read a Parquet file with one numeric column per channel.

    ``fs`` and ``rpm`` default to the schema metadata keys ``fs`` and ``rpm`` (as written by
    :func:`write_parquet`); ``fs`` must be known one way or the other.
    """
    pq = _pyarrow()
    try:
        table = pq.read_table(os.fspath(path), columns=columns)
    except Exception as exc:  # pyarrow raises its own error classes
        raise ValueError(f"cannot read {path!s} as Parquet: {exc}") from None
    meta = {k.decode(): v.decode() for k, v in (table.schema.metadata or {}).items()}
    if fs is None:
        if "fs" not in meta:
            raise ValueError(f"{path!s} stores no 'fs' metadata; pass fs=... (Hz)")
        fs = float(meta["fs"])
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
    return VibrationRecord(channels=ch, fs=fs, rpm=rpm,
                           meta={"source": "parquet", "path": os.fspath(path)})


def write_parquet(path, record: VibrationRecord) -> None:
    """Write a record as Parquet, one column per channel, ``fs``/``rpm`` in the metadata."""
    pq = _pyarrow()
    import pyarrow as pa

    meta = {"fs": repr(record.fs)}
    if record.rpm is not None:
        meta["rpm"] = repr(record.rpm)
    table = pa.table({k: np.asarray(v, dtype=float) for k, v in record.channels.items()})
    table = table.replace_schema_metadata(meta)
    pq.write_table(table, os.fspath(path))


def read_record(path, *, fs: float | None = None, rpm: float | None = None) -> VibrationRecord:
    """Dispatch on the file extension: ``.mat`` (CWRU), ``.csv`` (FEMTO), ``.parquet``."""
    suffix = Path(path).suffix.lower()
    if suffix == ".mat":
        rec = read_cwru(path, fs=12000.0 if fs is None else fs)
    elif suffix == ".csv":
        rec = read_femto_csv(path)
    elif suffix in (".parquet", ".pq"):
        rec = read_parquet(path, fs=fs, rpm=rpm)
    else:
        raise ValueError(f"{path!s}: unknown extension {suffix!r}; expected .mat (CWRU), .csv "
                         "(PRONOSTIA/FEMTO) or .parquet")
    if fs is not None and suffix != ".mat" and not np.isclose(rec.fs, fs):
        raise ValueError(f"fs={fs!r} does not match the file's sampling rate {rec.fs!r} Hz")
    if rpm is not None:
        from dataclasses import replace

        rec = replace(rec, rpm=rpm)
    return rec
