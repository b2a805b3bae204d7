"""``orthodiff bearing fit|monitor`` and ``orthodiff collision``: the commands and the
functions behind them.

Each function returns a JSON-ready dict (and :func:`format_report` turns one into text), so
the command only parses arguments.  With no file, the shipped simulators provide the data.
Sampling rates are given in Hz on the command line (``--fs``, as the data sheets state them)
and passed to the library as periods ``ts = 1 / fs``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from .._validation import check_choice, warn
from ._common import DeprecatedAlias

__all__ = ["EXIT_INVALID", "SIMULATE_CHOICES", "bearing_fit", "bearing_monitor",
           "bearing_monitor_streamed", "collision", "format_report"]

#: Exit code of ``bearing monitor`` for an invalid record (dead, constant, stuck, clipped or
#: non-finite): no healthy/fault verdict is possible.
EXIT_INVALID = 3

#: The records ``bearing monitor --simulate`` can make: healthy and the bearing's
#: ``FAULT_TYPES`` (spelled out so that building the parser imports no detection code).
SIMULATE_CHOICES = ("healthy", "outer-race", "inner-race", "ball")


def _period(fs):
    return None if fs is None else 1.0 / float(fs)


def _load(path, fs, rpm, channel):
    from ..detection.readers import read_record

    rec = read_record(path, ts=_period(fs), rpm=rpm)
    return rec, rec.channel(channel)


def _csv_line(path, k: int) -> int | None:
    """The 1-based line of the file holding data row ``k`` of a header-less CSV read with
    numpy's rules (blank and ``#`` lines skipped), or None."""
    try:
        with open(path) as fh:
            row = -1
            for number, line in enumerate(fh, 1):
                text = line.strip()
                if text and not text.startswith("#"):
                    row += 1
                    if row == k:
                        return number
    except (OSError, UnicodeDecodeError):
        return None
    return None


def _nonfinite(rec, y, path):
    """``(first, count, where)`` of the non-finite samples of ``y`` read from ``path``
    (None if all are finite): ``where`` counts from the file's first sample and names the
    CSV line when the record is a FEMTO CSV."""
    import numpy as np

    bad = ~np.isfinite(y)
    if not bad.any():
        return None
    k = int(np.argmax(bad))
    where = f"sample {k} (counted from 0 at the first sample of {path}"
    line = _csv_line(path, k) if rec.meta.get("source") == "femto" else None
    where += f", line {line})" if line is not None else ")"
    return k, int(bad.sum()), where


def bearing_fit(path=None, *, fs: float | None = None, rpm: float | None = None,
                channel: str | None = None, out=None, identify_seconds: float = 0.25,
                k: float = 4.0, seed: int = 0, overwrite: bool = True) -> dict:
    """``orthodiff bearing fit``: identify p0..p3 of a fault-free record and fit the threshold.

    The model (4.7) is identified on the first ``identify_seconds`` of the record and the
    threshold (``k`` standard deviations, one-sided) fitted on the rest (at least one second);
    ``path=None`` uses 6.25 s of the healthy simulator.

    Parameters
    ----------
    path : str or Path, optional
        CWRU ``.mat``, PRONOSTIA CSV or Parquet record.
    fs : float, optional
        Sampling rate in Hz (overrides the file's).
    rpm : float, optional
        Shaft speed (required if the file does not state it).
    channel : str, optional
        Channel name (e.g. ``"DE"``).
    out : str or Path, optional
        Write the model JSON here (atomically: a temporary file renamed at the end).
    identify_seconds, k, seed
        Identification length, threshold factor and the simulator's seed.
    overwrite : bool
        Replace an existing ``out`` (else an ``OutputExistsError``, a ValueError).

    Returns
    -------
    dict
        ``source``, ``fs``, ``rpm``, ``p``, ``threshold``, ``diagnostics``, ``model`` (the path
        written, or None).

    Examples
    --------
    >>> info = bearing_fit(identify_seconds=0.25)
    >>> info["source"], len(info["p"]), info["model"]
    ('simulator (healthy)', 4, None)
    """
    model, info = _fit(path, fs=fs, rpm=rpm, channel=channel, identify_seconds=identify_seconds,
                       k=k, seed=seed)
    if out is not None:
        from ..io import write_atomic

        text = model.to_json(indent=2)
        write_atomic(out, lambda fh: fh.write(text), overwrite=overwrite)
    info["model"] = None if out is None else str(out)
    return info


def _fit(path, *, fs, rpm, channel, identify_seconds, k, seed):
    from ..detection.bearing import BearingSimulator, fit_bearing_model

    if path is None:
        sim = BearingSimulator() if fs is None else BearingSimulator(ts=_period(fs))
        if rpm is not None:
            from dataclasses import replace

            sim = replace(sim, rpm=rpm)
        rec = sim.simulate(identify_seconds + 6.0, seed=seed)
        y, source = rec.channel(), "simulator (healthy)"
    else:
        from ..detection.bearing import check_record

        rec, y = _load(path, fs, rpm, channel)
        source = str(path)
        bad = _nonfinite(rec, y, path)
        if bad is not None:
            raise ValueError(f"the fault-free record contains NaN or inf at {bad[2]}; "
                             f"{bad[1]} of {y.size} samples are not finite; bearing fit needs "
                             "finite data: clean the file or cut the gap")
        reason = check_record(y)
        if reason is not None:
            raise ValueError(f"{path} is not a usable fault-free record: {reason}")
    if rec.rpm is None:
        raise ValueError("the shaft speed is unknown: pass --rpm")
    n_id = int(round(identify_seconds * rec.fs))
    if y.size < n_id + int(rec.fs):
        raise ValueError(f"the fault-free record has {y.size} samples; identification on "
                         f"{identify_seconds} s plus one second for the threshold needs "
                         f"{n_id + int(rec.fs)}")
    model = fit_bearing_model(y[:n_id], rec.ts, rpm=rec.rpm).calibrate(y[n_id:], k=k)
    return model, {"source": source, "fs": rec.fs, "rpm": rec.rpm, "p": list(model.p),
                   "threshold": model.threshold.to_dict(), "diagnostics": model.diagnostics}


def bearing_monitor(path=None, *, model=None, simulate: str | None = None,
                    channel: str | None = None, fs: float | None = None, plot=None,
                    duration: float = 2.0, seed: int = 1, overwrite: bool = True) -> dict:
    """``orthodiff bearing monitor``: residual statistics, threshold and verdict of one record.

    Parameters
    ----------
    path : str or Path, optional
        A record file; None: the simulator with ``simulate`` in :data:`SIMULATE_CHOICES`.
    model : str, Path or BearingModel, optional
        A model JSON from :func:`bearing_fit` or a model; None fits one on the simulator.
    simulate : str, optional
        Kind of simulated record (default ``"healthy"``); not with ``path``.
    channel, fs
        Channel of the file and sampling rate in Hz (overrides).
    plot : str or Path, optional
        Write the residual against the threshold to this PNG (needs matplotlib).
    duration, seed
        Length (s) and seed of the simulated record.
    overwrite : bool
        Replace an existing ``plot`` file (else an ``OutputExistsError``, a ValueError).

    Returns
    -------
    dict
        ``source`` and the fields of the monitor result (``verdict``, ``ratio_max``, ...,
        ``reason``).  The verdict ``"invalid"`` (with ``reason``, no statistics and no plot)
        for a dead, constant, stuck, clipped or non-finite record.

    Examples
    --------
    >>> out = bearing_monitor(simulate="outer-race", duration=0.5)
    >>> out["source"], out["verdict"]
    ('simulator (outer-race)', 'fault')
    """
    from ..detection.bearing import BearingSimulator

    mdl = _model_of(model, fs)
    if path is None:
        kind = simulate or "healthy"
        if kind not in SIMULATE_CHOICES:
            raise ValueError(f"simulate={kind!r} must be one of {SIMULATE_CHOICES}")
        sim = BearingSimulator(ts=mdl.ts, rpm=mdl.rpm or 1797.0)
        rec = sim.simulate(duration, fault=None if kind == "healthy" else kind, seed=seed)
        y, source = rec.channel(), f"simulator ({kind})"
    else:
        if simulate is not None:
            raise ValueError("give a file or --simulate, not both")
        rec, y = _load(path, fs, mdl.rpm, channel)
        source = str(path)
    res = mdl.monitor(y, ts=rec.ts)
    out = {"source": source, **res.to_dict()}
    bad = None if path is None else _nonfinite(rec, y, path)
    if bad is not None:  # the sample counted from the file, and its line
        out["reason"] = f"{bad[1]} of {y.size} samples are NaN or inf (first at {bad[2]})"
    if plot is not None and res.valid:
        _plot(res, mdl, plot, overwrite)
        out["plot"] = str(plot)
    return out


def _model_of(model, fs):
    """The model of ``--model`` (a path or a BearingModel), or one fitted on the simulator."""
    from ..detection.bearing import BearingModel

    if model is None:
        mdl, _ = _fit(None, fs=fs, rpm=None, channel=None, identify_seconds=0.25, k=4.0,
                      seed=0)
        return mdl
    if isinstance(model, BearingModel):
        return model
    return BearingModel.from_json(Path(model).read_text())


#: Input files larger than this (bytes) are monitored in pieces.
STREAM_BYTES = 64 << 20


def _streamed(a, path) -> bool:
    if getattr(a, "plot", None):
        return False  # the plot needs the whole residual
    low = str(path).lower()
    if getattr(a, "chunk_rows", None) is not None or low.endswith(".npy"):
        return True
    if low.endswith(".csv"):  # a CSV with a header (not a FEMTO snapshot): channels by name
        from ..io import open_table

        try:
            names = open_table(path).names
        except (ValueError, OSError, ImportError):
            return False  # (the FEMTO reader words the error)
        return names != tuple(map(str, range(len(names))))
    try:
        return os.path.getsize(path) > STREAM_BYTES
    except OSError:
        return False


def bearing_monitor_streamed(path, *, model=None, channel: str | None = None,
                             fs: float | None = None, chunk_rows: int | None = None,
                             progress: bool = False) -> dict:
    """:func:`bearing_monitor` of a record file read in pieces (bounded memory; Parquet,
    NPY, CSV, CWRU, FEMTO: :func:`orthodiff.detection.bearing.open_record`): the same
    fields (the mean to rounding).

    Parameters
    ----------
    path : str or Path
        The record.
    model : str, Path or BearingModel, optional
        As :func:`bearing_monitor`.
    channel : str, optional
        The channel (default the first).
    fs : float, optional
        Sampling rate in Hz (required for NPY and CSV-with-header records).
    chunk_rows : int, optional
        Rows per piece (default 2**18).
    progress : bool
        A progress bar on stderr for work over two seconds (needs tqdm).

    Returns
    -------
    dict

    Raises
    ------
    ValueError
        If the record cannot be read or monitored (the message of its row).

    Examples
    --------
    >>> import os, tempfile, numpy as np
    >>> from orthodiff.detection import BearingSimulator
    >>> path = os.path.join(tempfile.mkdtemp(), "r.npy")
    >>> np.save(path, BearingSimulator().simulate(0.5, fault="ball", seed=3).channel())
    >>> bearing_monitor_streamed(path, fs=12000.0)["verdict"]
    'fault'
    """
    from ..detection.bearing import CHUNK_ROWS, monitor_record, open_record
    from .differentiate import progress_bar

    mdl = _model_of(model, fs)
    if channel is None:
        channel = open_record(path, ts=_period(fs) or mdl.ts).names[0]
    bar = progress_bar(progress, None, "monitor")
    try:
        rows = monitor_record(path, mdl, channel=channel, ts=_period(fs),
                              chunk_rows=chunk_rows or CHUNK_ROWS, progress=bar.update)
    finally:
        bar.close()
    row = rows[0]
    if row.status != "ok":
        raise ValueError(row.reason)
    d = row.to_dict()
    return {"source": str(path), **{k: d[k] for k in ("verdict", "threshold", "mean", "max",
                                                       "fraction_above", "first_alarm",
                                                       "ratio_max", "reason")}}


def _plot(res, model, path, overwrite=True) -> None:
    import numpy as np

    from ._common import new_figure

    fig = new_figure(figsize=(8, 3))
    ax = fig.subplots()
    t = np.arange(res.residual.size) * model.ts
    ax.plot(t, res.residual, label="residual (4.9)")
    ax.axhline(res.threshold, color="r", ls="--", label="threshold")
    ax.set_xlabel("time (s)")
    ax.legend()
    fig.tight_layout()
    from ..io import write_atomic

    fmt = os.path.splitext(str(path))[1][1:].lower() or "png"
    write_atomic(path, lambda fh: fig.savefig(fh, format=fmt), overwrite=overwrite, binary=True)


def collision(height: float = 0.03, design: str = "jacobi", *, realization: str | None = None,
              seed: int = 1, calibration_seconds: float = 5.0,
              realisation: str | None = None) -> dict:
    """``orthodiff collision``: simulate a ball falling from ``height`` (m) on the levitated
    plate and detect it with ``design`` (thesis 4.1).

    Parameters
    ----------
    height : float
        Falling height in m.
    design : {"jacobi", "laguerre-notch"}
        The detector (see :meth:`CollisionDetector.design_named`).
    realization : {"fir", "recursive", "iir"}, optional
        Realisation of the differentiators (default per design).
    seed : int
        Seed of the simulated record (the calibration record uses ``seed + 1000``).
    calibration_seconds : float
        Length of the collision-free record the threshold is fitted on.
    realisation : str, optional
        Deprecated spelling of ``realization``.

    Returns
    -------
    dict
        ``detected``, ``t_collision``, ``t_detection``, ``detection_delay``, ``threshold``,
        ... (the key ``"realisation"`` names the realisation used).

    Examples
    --------
    >>> out = collision(0.05, calibration_seconds=1.0)
    >>> out["detected"], 0 < out["detection_delay"] < 0.02
    (True, True)
    """
    from ..detection.collision import DESIGNS, CollisionDetector, PlateSimulator

    if realisation is not None:
        warn("collision(realisation=...) is deprecated: use realization=", DeprecationWarning)
        if realization is None:
            realization = realisation
    check_choice("design", design, DESIGNS)
    sim = PlateSimulator()
    det = CollisionDetector.design_named(design, sim.ts, realization=realization)
    free = sim.simulate(calibration_seconds, seed=seed + 1000)
    det = det.calibrate(free.y, free.F)
    rec = sim.simulate(0.8, height=height, seed=seed)  # collision at 0.48 s, after settling
    res = det.detect(rec.y, rec.F)
    # the key keeps its former spelling: the command's JSON output is unchanged
    return {"design": design, "realisation": det.realization, "height": height,
            "detected": res.detected, "t_collision": rec.t_collision,
            "t_detection": res.t_detection, "t_collision_estimate": res.t_collision_estimate,
            "detection_delay": None if res.t_detection is None
            else res.t_detection - rec.t_collision,
            "threshold": det.threshold.level, "hmin_formula": det.hmin_formula()}


def format_report(d: dict) -> str:
    """Plain ``key: value`` lines (nested dicts flattened with dots).

    Examples
    --------
    >>> print(format_report({"a": 0.5, "b": {"c": [1, 2]}, "d": "x"}))
    a: 0.5
    b.c: [1, 2]
    d: x
    """
    lines = []

    def walk(prefix, v):
        if isinstance(v, dict):
            for k, w in v.items():
                walk(f"{prefix}{k}.", w)
        else:
            val = f"{v:.6g}" if isinstance(v, float) else json.dumps(v) if isinstance(
                v, (list, tuple)) else str(v)
            lines.append(f"{prefix[:-1]}: {val}")

    walk("", d)
    return "\n".join(lines)


# ----------------------------------------------------------------------------- commands


def _emit(d: dict, as_json: bool) -> int:
    print(json.dumps(d) if as_json else format_report(d))
    return 0


def cmd_bearing(a) -> int:
    """``orthodiff bearing fit|monitor``: prints the report (or JSON); returns the exit code.

    Parameters
    ----------
    a : argparse.Namespace
        The parsed options of ``orthodiff bearing fit`` or ``monitor``.

    Returns
    -------
    int

    Examples
    --------
    >>> from orthodiff.cli import build_parser
    >>> a = build_parser().parse_args(["bearing", "monitor", "--simulate", "ball"])
    >>> a.func is cmd_bearing, a.simulate
    (True, 'ball')
    """
    if a.bearing_command == "fit":
        if a.output:  # before the work; never an input, even through a link
            _check_output(a.output, a.force, [a.input])
        d = bearing_fit(a.input, fs=a.fs, rpm=a.rpm, channel=a.channel, out=a.output,
                        overwrite=a.force)
        return _emit(d, a.json)
    inputs = list(getattr(a, "inputs", None) or [])
    if getattr(a, "chunk_rows", None) is not None and a.chunk_rows < 1:
        raise ValueError(f"--chunk-rows {a.chunk_rows} must be a positive number of rows")
    if len(inputs) > 1 or getattr(a, "table", None) or getattr(a, "workers", None):
        return _monitor_many(a, inputs)
    a.input = inputs[0] if inputs else None
    if a.plot:  # before the work; never an input, even through a link
        _check_output(a.plot, a.force, [a.input, a.model])
    from ._help import matplotlib_missing

    plot_error = matplotlib_missing() if a.plot else None
    if a.input is not None and a.simulate is None and _streamed(a, a.input):
        from .differentiate import want_progress

        d = bearing_monitor_streamed(a.input, model=a.model, channel=a.channel, fs=a.fs,
                                     chunk_rows=getattr(a, "chunk_rows", None),
                                     progress=want_progress(a))
    else:
        d = bearing_monitor(a.input, model=a.model, simulate=a.simulate, channel=a.channel,
                            fs=a.fs, plot=a.plot if plot_error is None else None,
                            overwrite=a.force)
    if d["verdict"] != "invalid":
        if not a.json:  # the text report of a verdict has no reason line
            d = {k: v for k, v in d.items() if k != "reason"}
        _emit(d, a.json)
        if plot_error is not None:  # the verdict is printed all the same
            print(f"orthodiff: error: {plot_error} ({a.plot!r} was not written; the verdict "
                  "above is complete)", file=sys.stderr)
            return 1
        return 0
    if a.json:
        print(json.dumps(d))
    else:
        print(f"invalid: {d['reason']}")
        print(f"source: {d['source']}")
    if a.plot:
        print(f"orthodiff: note: no plot for an invalid record ({a.plot} not written)",
              file=sys.stderr)
    return EXIT_INVALID


def _monitor_many(a, inputs) -> int:
    """Several records (or ``--table``/``--workers``): one task per record, one row per
    record and channel, printed and written to ``--table``; exit status 1 if a record
    failed, else 3 if one was invalid, else 0."""
    from ..detection.bearing import CHUNK_ROWS, MONITOR_COLUMNS, monitor_files
    from ..io import output_format, write_rows
    from .differentiate import format_rows

    if not inputs:
        raise ValueError("--table and --workers monitor record files: give them (the "
                         "simulator makes one record: drop these options)")
    if a.simulate is not None:
        raise ValueError("give record files or --simulate, not both")
    if a.plot:
        raise ValueError("--plot draws one record: drop it to monitor several")
    if a.table is not None:
        output_format(a.table)
        _check_output(a.table, a.force, inputs + [a.model])
    mdl = _model_of(a.model, a.fs)
    table = monitor_files(inputs, mdl, channel=a.channel, ts=_period(a.fs),
                          workers=a.workers, chunk_rows=a.chunk_rows or CHUNK_ROWS)
    rows = table.to_dicts()
    if a.table is not None:
        write_rows(a.table, rows, MONITOR_COLUMNS, overwrite=a.force)
    if a.json:
        print(json.dumps(rows))
    else:
        print(format_rows(rows, MONITOR_COLUMNS))
        if a.table is not None:
            print(f"wrote {a.table}", file=sys.stderr)
    if table.failed:
        return 1
    return EXIT_INVALID if any(r.verdict == "invalid" for r in table) else 0


def _check_output(path, force, inputs) -> None:
    from ._common import check_not_input

    check_not_input(path, inputs)
    if os.path.lexists(path) and not force:
        raise ValueError(f"{path!r} exists; choose another output or pass --force")


def cmd_collision(a) -> int:
    """``orthodiff collision``: prints the report (or JSON); returns the exit code.

    Parameters
    ----------
    a : argparse.Namespace
        The parsed options of ``orthodiff collision``.

    Returns
    -------
    int

    Examples
    --------
    >>> from orthodiff.cli import build_parser
    >>> a = build_parser().parse_args(["collision", "--realization", "fir"])
    >>> a.func is cmd_collision, a.realization, a.height
    (True, 'fir', 0.03)
    """
    d = collision(a.height, a.design, realization=a.realization, seed=a.seed)
    return _emit(d, a.json)


def add_parsers(sub) -> None:
    """Add ``bearing`` and ``collision`` to the subparsers ``sub``.

    Examples
    --------
    >>> import argparse
    >>> p = argparse.ArgumentParser()
    >>> add_parsers(p.add_subparsers())
    >>> p.parse_args(["bearing", "fit", "-o", "m.json"]).output
    'm.json'
    """
    from ._help import HelpFormatter

    b = sub.add_parser("bearing", help="rolling-element-bearing monitoring (thesis 4.2)",
                       formatter_class=HelpFormatter,
                       description="Model-based monitoring of rolling-element bearings (thesis "
                       "4.2): 'fit' identifies the healthy model and its threshold, 'monitor' "
                       "gives the verdict for a record.")
    bsub = b.add_subparsers(dest="bearing_command", required=True, metavar="SUBCOMMAND")
    bf = bsub.add_parser("fit", help="identify the healthy model on 0.25 s and fit a threshold",
                         formatter_class=HelpFormatter,
                         description="Identify the healthy bearing model (4.7) on the first "
                         "0.25 s of a fault-free record and fit the residual threshold on the "
                         "rest (at least one second); without an input record the bearing "
                         "simulator provides one. Writes the model JSON to -o.")
    bm = bsub.add_parser("monitor", help="residual, threshold and verdict for a record",
                         formatter_class=HelpFormatter,
                         description="Residual statistics, threshold and verdict (healthy or "
                         "fault) for a record, with a model from 'bearing fit' (default: one "
                         "fitted on the simulator); without an input record a simulated one "
                         "(--simulate). "
                         "--plot needs matplotlib (pip install \"orthodiff[plot]\").",
                         epilog="verdicts: healthy, fault (exit status 0) or, for a record "
                         f"that cannot be judged, 'invalid: <reason>' (exit status "
                         f"{EXIT_INVALID}): all zero (dead sensor), constant, fewer than 4 "
                         "distinct values, clipped (>= 1 % of the samples at the minimum or the "
                         "maximum, with a run of >= 2 there) or NaN/inf; 1 is an error, 2 a "
                         "usage error")
    bf.add_argument("input", nargs="?", help="CWRU .mat, PRONOSTIA CSV or Parquet record; "
                    "omitted: the bearing simulator")
    bm.add_argument("inputs", nargs="*", metavar="INPUT",
                    help="CWRU .mat, PRONOSTIA CSV, Parquet, NPY or CSV-with-header record "
                    "(NPY and CSV need --fs); several: one row per record and channel; "
                    "omitted: the bearing simulator")
    for q in (bf, bm):
        q.add_argument("--fs", type=float, help="sampling frequency in Hz")
        q.add_argument("--rpm", type=float, help="shaft speed in rpm")
        q.add_argument("--channel", help="channel name (e.g. DE, FE, BA)")
        q.add_argument("--json", action="store_true", help="print JSON")
        q.add_argument("--force", action="store_true", help="allow replacing output files")
    bf.add_argument("-o", "--output", help="write the model JSON here")
    bm.add_argument("--model", help="model JSON from 'bearing fit' (default: fit on simulator)")
    bm.add_argument("--simulate", choices=SIMULATE_CHOICES,
                    help="monitor a simulated record of this kind")
    bm.add_argument("--plot", help="write the residual against the threshold to this PNG")
    bm.add_argument("--table", metavar="FILE",
                    help="write one row per record and channel (record, channel, status, "
                    "verdict, ratio_max, max, threshold, first_alarm, ...) to FILE (.csv or "
                    ".parquet); exit status 1 if a record failed, else 3 if one was invalid")
    bm.add_argument("--workers", type=int, metavar="N",
                    help="monitor the records on a local Dask cluster of N worker processes "
                    "(needs the extra dask)")
    bm.add_argument("--chunk-rows", type=int, metavar="ROWS",
                    help="read each record in pieces of ROWS rows (default: NPY records and "
                    "files over 64 MiB in pieces of 262144 rows; --plot reads it whole)")
    bm.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                    help="progress bar on stderr for a record read in pieces, for work over "
                    "two seconds (needs tqdm; default: when stderr is a terminal)")
    b.set_defaults(func=cmd_bearing)
    co = sub.add_parser("collision", help="collision detection on the simulated levitated plate "
                        "(thesis 4.1)", formatter_class=HelpFormatter,
                        description="Simulate a ball falling on the levitated plate and detect "
                        "the collision with a Jacobi design or a Laguerre IIR filter with a "
                        "notch (thesis 4.1); prints the detection time and delay.")
    co.add_argument("--height", type=float, default=0.03, help="falling height in m")
    co.add_argument("--design", default="jacobi", help="jacobi or laguerre-notch")
    co.add_argument("--realization", help="fir, recursive or iir (default per design)")
    co.add_argument("--realisation", dest="realization", action=DeprecatedAlias,
                    help=argparse.SUPPRESS)
    co.add_argument("--seed", type=int, default=1, help="seed of the simulated record")
    co.add_argument("--json", action="store_true", help="print JSON")
    co.set_defaults(func=cmd_collision)
