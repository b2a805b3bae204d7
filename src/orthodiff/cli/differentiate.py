"""``orthodiff differentiate``: the derivative of a recorded signal (or the shipped example)."""

from __future__ import annotations

import argparse
import json
import os
import sys

from ._common import (
    EXAMPLE_CUTOFF,
    EXAMPLE_INPUT,
    add_design_args,
    build,
    check_not_input,
    design_of,
    print_summary,
    read_signal,
    summary,
)

__all__ = ["HEADER", "STREAM_BYTES", "TABLE_COLUMNS", "ProgressBar", "add_parser",
           "cmd_differentiate", "differentiate_record", "format_rows", "progress_bar",
           "run_streamed", "want_progress"]


#: Input files larger than this (bytes) are read and filtered in pieces unless --in-memory.
STREAM_BYTES = 64 << 20
#: Exit status of a run over several inputs when some failed (the others are complete).
EXIT_FAILED = 1
#: Seconds of work before the progress bar appears.
PROGRESS_AFTER = 2.0


def cmd_differentiate(a) -> int:
    """``orthodiff differentiate``: estimate the derivative; the table goes to ``-o`` (CSV,
    NPY or Parquet by the extension; ``-`` or no ``-o`` with an INPUT: CSV on stdout), the
    summary to stdout (or stderr when the CSV takes stdout).  With ``--json`` stdout holds the
    JSON summary only.  Several inputs (or ``--output-dir``/``--table``/``--workers``): one
    output per input in ``--output-dir``, one summary row per input.

    Parameters
    ----------
    a : argparse.Namespace
        The parsed options of ``orthodiff differentiate``.

    Returns
    -------
    int
        The exit code (0; with several inputs 1 if any failed).

    Examples
    --------
    >>> from orthodiff.cli import build_parser
    >>> cmd_differentiate(build_parser().parse_args(["differentiate"]))  # doctest: +ELLIPSIS
    jacobi differentiator (...), order 1, FIRFilter midpoint
    ...
      error vs truth  RMSE ... (at the stated delay), SNRout ... dB, SBR 44.13 dB
    0
    """
    inputs = list(getattr(a, "inputs", None) or [])
    if not inputs and getattr(a, "input", None) is not None:
        inputs = [a.input]
    if getattr(a, "chunk_rows", None) is not None and a.chunk_rows < 1:
        raise ValueError(f"--chunk-rows {a.chunk_rows} must be a positive number of rows")
    if (len(inputs) > 1 or getattr(a, "output_dir", None) or getattr(a, "table", None)
            or getattr(a, "workers", None)):
        return _many(a, inputs)
    for k in ("output_format",):
        if getattr(a, k, None) is not None:
            raise ValueError("--output-format names the outputs of --output-dir: give "
                             "--output-dir DIR, or -o FILE with the extension of the format")
    a.input = inputs[0] if inputs else None
    return _single(a)


def _single(a) -> int:
    s, info, to_file = _one(a)
    return _report(a, s, info, to_file)


def _one(a):
    """Differentiate ``a.input`` (or the shipped example), write the table: ``(summary,
    the stream for the text report, whether the table went to a file)``."""
    from .. import metrics
    from ..io import OutputExistsError, output_format, write_csv, write_table

    to_file = a.output is not None and a.output != "-"
    if a.output == "-" and a.json:
        raise ValueError("-o - and --json both write to stdout: give -o FILE with --json")
    if to_file:  # refuse before the work: an unknown format, an input, an existing file
        output_format(a.output)
        check_not_input(a.output, [a.input])
        if os.path.lexists(a.output) and not a.force:
            raise ValueError(f"{a.output!r} exists; choose another output or pass --force")
    to_stdout = not to_file and (a.output == "-" or (a.input is not None and not a.json))
    if a.input is not None and _streamed(a, a.input):
        out = a.output if to_file else (_stdout_bytes() if to_stdout else None)
        s = _run_streamed_or_whole(a, out)
        if s is not None:
            return s, (sys.stderr if to_stdout else sys.stdout), to_file
    sig, t, y, ts, column = read_signal(a, stamps=True)
    if a.max_gap is not None:
        _check_max_gap(a, t, ts)
    if ts is None:  # a valid time column that is not uniform: the weights of its stamps
        _check_stamp_options(a)
        d = design_of(a, _median_step(t), grid=False)
        _check_nan(y, column, a.nan_policy)
        s, est = _on_stamps(a, d, t, y)
    else:
        d, f = build(a, ts, default_cutoff=EXAMPLE_CUTOFF if sig is not None else None)
        _check_nan(y, column, a.nan_policy)
        est = _pick(f, f.apply(y, nan_policy=a.nan_policy))
        s = summary(d, f)
        s["mode"] = "uniform"
    s["input"] = a.input or EXAMPLE_INPUT
    s["column"] = column
    s["samples"] = int(y.size)
    if sig is not None:
        truth = sig.derivative(f.order, f.delay)
        clean = f.apply(sig.x)
        L = f.window
        s["error"] = {
            "rmse_delay_compensated": metrics.rmse(truth, est, L),
            "snr_out_db": metrics.snr_out_db(clean, est, L),
            "sbr_db": metrics.sbr_db(truth, clean, L),
        }
    header, cols = list(HEADER), [t, y, est]
    info = sys.stdout
    if to_file:
        check_not_input(a.output, [a.input])
        try:
            write_table(a.output, header, cols, overwrite=a.force)
        except OutputExistsError:
            raise ValueError(f"{a.output!r} exists; choose another output or pass "
                             "--force") from None
        s["output"] = a.output
    elif to_stdout:
        sys.stdout.flush()  # the CSV goes to the bytes below the text layer: "\n" endings
        write_csv(_stdout_bytes(), header, cols)
        sys.stdout.flush()
        info = sys.stderr
    return s, info, to_file


#: The columns of the summary table of several inputs.
TABLE_COLUMNS = ("record", "channel", "status", "samples", "ts", "window", "delay",
                 "delay_samples", "mode", "output", "reason")


def _many(a, inputs) -> int:
    """Several inputs: one task per input (here, or on ``--workers`` processes), one output
    per input in ``--output-dir``, one summary row per input (printed, and written to
    ``--table``); exit status 1 if any input failed."""
    import functools

    from ..batch import run_tasks
    from ..io import output_format

    if not inputs:
        raise ValueError("--output-dir, --table and --workers work on INPUT files; give them "
                         "(the shipped example is one record: drop these options)")
    if a.output is not None:
        raise ValueError("-o names the output of one input; for several inputs give "
                         "--output-dir DIR (one output per input, named after it)")
    fmt = a.output_format
    outputs, seen = [], {}
    if a.output_dir is not None:
        if os.path.exists(a.output_dir) and not os.path.isdir(a.output_dir):
            raise ValueError(f"--output-dir {a.output_dir!r} is a file; give a directory")
        for path in inputs:
            stem, ext = os.path.splitext(os.path.basename(path))
            ext = ext.lower()[1:]
            kind = fmt or (ext if ext in ("csv", "npy", "parquet") else "csv")
            out = os.path.join(a.output_dir, f"{stem}.{kind}")
            if out in seen:
                raise ValueError(f"the inputs {seen[out]!r} and {path!r} would both be written "
                                 f"to {out!r}; rename one, or run them separately")
            seen[out] = path
            check_not_input(out, inputs)
            if os.path.lexists(out) and not a.force:
                raise ValueError(f"{out!r} exists; choose another --output-dir or pass --force")
            outputs.append(out)
    else:
        outputs = [None] * len(inputs)
    if a.table is not None:
        output_format(a.table)
        check_not_input(a.table, inputs)
        if os.path.lexists(a.table) and not a.force:
            raise ValueError(f"{a.table!r} exists; choose another --table or pass --force")
    if a.output_dir is not None:
        os.makedirs(a.output_dir, exist_ok=True)
    func = functools.partial(differentiate_record, a)
    results = run_tasks(func, list(zip(inputs, outputs)), workers=a.workers)
    rows = []
    for r in results:
        if r.ok:
            rows.append(r.value)
        else:
            rows.append({**dict.fromkeys(TABLE_COLUMNS), "record": r.item[0],
                         "status": "error", "reason": r.error})
    _emit_rows(a, rows, TABLE_COLUMNS)
    return EXIT_FAILED if any(r["status"] != "ok" for r in rows) else 0


def differentiate_record(a, item) -> dict:
    """One input of a run over several: ``item = (path, output or None)``; the summary row
    (``status`` ``"ok"``, or ``"error"`` with the one-line ``reason``: a record that fails
    is reported, not raised).

    Parameters
    ----------
    a : argparse.Namespace
        The parsed options of ``orthodiff differentiate``.
    item : tuple
        ``(input path, output path or None)``.

    Returns
    -------
    dict
        The keys of :data:`TABLE_COLUMNS`.

    Examples
    --------
    >>> from orthodiff.cli import build_parser
    >>> a = build_parser().parse_args(["differentiate", "--cutoff", "300"])
    >>> row = differentiate_record(a, ("missing.csv", None))
    >>> row["status"], row["reason"]
    ('error', "input file 'missing.csv' does not exist")
    """
    import copy
    import warnings

    path, out = item
    b = copy.copy(a)
    b.input, b.output, b.json, b.inputs = path, out, True, [path]
    b.progress = False
    row = dict.fromkeys(TABLE_COLUMNS)
    row["record"] = path
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            s, _, _ = _one(b) if out is not None else _one_quiet(b)
    except (ValueError, OSError, ImportError) as exc:
        text = str(exc).splitlines()
        row.update(status="error", reason=text[0] if text else type(exc).__name__)
        return row
    row.update(channel=s.get("column"), status="ok", samples=s.get("samples"),
               ts=s.get("ts"), window=s.get("window") if s.get("window") is not None
               else s.get("window_seconds"), delay=s.get("delay"),
               delay_samples=s.get("delay_samples"), mode=s.get("mode"),
               output=s.get("output"), reason=None)
    return row


def _one_quiet(b):
    """:func:`_one` with no table written (the summary only)."""
    if _streamed(b, b.input):
        s = _run_streamed_or_whole(b, None)
        if s is not None:
            return s, None, False
    b.output, b.json = None, True
    return _one(b)


def _emit_rows(a, rows, columns) -> None:
    from ..io import write_rows

    if a.table is not None:
        write_rows(a.table, rows, columns, overwrite=a.force)
    if a.json:
        print(json.dumps(rows))
        return
    print(format_rows(rows, columns))
    if a.table is not None:
        print(f"wrote {a.table}", file=sys.stderr)


def format_rows(rows, columns) -> str:
    """A plain text table: a header line and one line per row (numbers to 6 significant
    digits, None as ``-``), columns padded to their widest cell.

    Parameters
    ----------
    rows : list of dict
        The rows.
    columns : sequence of str
        The keys, in order.

    Returns
    -------
    str

    Examples
    --------
    >>> print(format_rows([{"a": "x.npy", "b": 0.123456789}, {"a": "y.npy"}], ["a", "b"]))
    a      b
    x.npy  0.123457
    y.npy  -
    """
    def cell(v):
        if v is None:
            return "-"
        if isinstance(v, float):
            return f"{v:.6g}"
        return str(v)

    cols = [c for c in columns if any(r.get(c) is not None for r in rows)] or list(columns)
    table = [cols] + [[cell(r.get(c)) for c in cols] for r in rows]
    width = [max(len(row[j]) for row in table) for j in range(len(cols))]
    return "\n".join("  ".join(v.ljust(w) for v, w in zip(row, width)).rstrip()
                     for row in table)


def _report(a, s: dict, info, to_file: bool) -> int:
    if a.json:
        print(json.dumps(s), file=info)
        return 0
    print_summary(s, info)
    if "error" in s:
        e = s["error"]
        print(f"  error vs truth  RMSE {e['rmse_delay_compensated']:.4g} (at the stated delay), "
              f"SNRout {e['snr_out_db']:.2f} dB, SBR {e['sbr_db']:.2f} dB", file=info)
    if to_file:
        print(f"  wrote {a.output}", file=info)
    return 0


#: The columns of the output table.
HEADER = ("time", "signal", "estimate")


def _stdout_bytes():
    sys.stdout.flush()
    return getattr(sys.stdout, "buffer", sys.stdout)


def _streamed(a, path: str) -> bool:
    """Read ``path`` in pieces? ``--in-memory``: no; ``--chunk-rows``: yes; else when the
    file is larger than :data:`STREAM_BYTES`."""
    if getattr(a, "in_memory", False):
        return False
    if getattr(a, "chunk_rows", None) is not None:
        return True
    try:
        return os.path.getsize(path) > STREAM_BYTES
    except OSError:
        return False  # (the reader words the error)


def want_progress(a) -> bool:
    """``--progress`` / ``--no-progress``; by default a bar when stderr is a terminal.

    Parameters
    ----------
    a : argparse.Namespace
        The parsed options (``a.progress``: True, False or None).

    Returns
    -------
    bool

    Examples
    --------
    >>> import argparse
    >>> want_progress(argparse.Namespace(progress=False))
    False
    """
    p = getattr(a, "progress", None)
    if p is None:
        isatty = getattr(sys.stderr, "isatty", None)
        return bool(isatty and isatty())
    return bool(p)


class ProgressBar:
    """A tqdm bar on stderr (lazily imported; silent without tqdm or when not wanted) that
    appears only after :data:`PROGRESS_AFTER` seconds of work.

    Parameters
    ----------
    enabled : bool
        Draw it at all.
    total : int or None
        Rows in all (None: a counter).
    desc : str
        The label.
    unit : str
        The unit of the counter.

    Examples
    --------
    >>> bar = ProgressBar(False, 10, "rows")
    >>> bar.update(5); bar.close()
    """

    def __init__(self, enabled: bool, total, desc: str, unit: str = " rows"):
        self._bar = None
        if not enabled:
            return
        try:
            from tqdm import tqdm
        except ImportError:
            return
        self._bar = tqdm(total=total, file=sys.stderr, delay=PROGRESS_AFTER, desc=desc,
                         unit=unit, unit_scale=True, leave=False, mininterval=0.2,
                         dynamic_ncols=True)

    def update(self, n: int) -> None:
        """Count ``n`` more rows."""
        if self._bar is not None:
            self._bar.update(n)

    def close(self) -> None:
        """Erase the bar."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def progress_bar(enabled: bool, total, desc: str) -> ProgressBar:
    """A :class:`ProgressBar` of rows (``update(n)``, ``close()``).

    Parameters
    ----------
    enabled : bool
        Draw it at all (tqdm installed).
    total : int or None
        Rows in all.
    desc : str
        The label.

    Returns
    -------
    ProgressBar

    Examples
    --------
    >>> progress_bar(False, None, "monitor").update(10)
    """
    return ProgressBar(enabled, total, desc)


def _pieces(src, rows: int, cols, bar: ProgressBar, nan_policy):
    """The pieces of ``src`` (a ChunkedTable), the progress counted, a blank field worded
    as :func:`read_input` words it."""
    from ..io import MissingValueError

    try:
        for c in src.chunks(rows, columns=cols):
            bar.update(c.shape[0])
            yield c
    except MissingValueError as exc:
        raise ValueError(f"{exc.what}; fill it in, or pass --nan-policy propagate to read "
                         "blank fields as NaN") from None
    finally:
        bar.close()


class StampsNeedWholeRecord(ValueError):
    """A streamed input whose time column is not uniform: its stamps are differentiated on
    the whole record (raised by :func:`run_streamed` before anything is written)."""


def _run_streamed_or_whole(a, out):
    """:func:`run_streamed`, or None when the file was streamed for its size alone and its
    time column is not uniform: the caller then reads it whole and differentiates on the
    stamps (as for a small file), said on stderr; with ``--chunk-rows`` that is an error."""
    try:
        return run_streamed(a, a.input, out, progress=want_progress(a))
    except StampsNeedWholeRecord as exc:
        if getattr(a, "chunk_rows", None) is not None:
            raise ValueError(str(exc)) from None
        print(f"orthodiff differentiate: {a.input}: the time column is not uniform; reading "
              "the whole record to differentiate on its stamps", file=sys.stderr)
        return None


def run_streamed(a, path: str, out, *, progress: bool = False) -> dict:
    """Differentiate the file ``path`` in pieces (``--chunk-rows`` rows, bounded memory)
    with the options ``a``: the summary of the in-memory run (the same numbers, warm-up
    NaNs and checks), the table streamed to ``out`` (a file name written atomically, a
    binary stream, or None).

    A time column is checked for a uniform grid in two passes over it before the filter
    runs (:class:`orthodiff.io.PeriodCheck`: the verdict of the in-memory check); a time
    column that is not uniform raises :class:`StampsNeedWholeRecord` before anything is
    written (the stamps need the whole record; ``orthodiff differentiate`` then reads it
    whole unless ``--chunk-rows`` was given).

    Parameters
    ----------
    a : argparse.Namespace
        The parsed options of ``orthodiff differentiate``.
    path : str
        The input file (CSV, NPY or Parquet).
    out : str, binary file or None
        Where the table goes.
    progress : bool
        Show a progress bar on stderr for work over two seconds (needs tqdm).

    Returns
    -------
    dict
        The JSON summary.

    Examples
    --------
    >>> import os, tempfile, numpy as np
    >>> from orthodiff.cli import build_parser
    >>> d = tempfile.mkdtemp()
    >>> np.save(os.path.join(d, "y.npy"), np.sin(np.arange(5000) * 1e-3))
    >>> a = build_parser().parse_args(["differentiate", "--ts", "1e-4", "--cutoff", "300"])
    >>> s = run_streamed(a, os.path.join(d, "y.npy"), os.path.join(d, "dy.npy"))
    >>> s["samples"], s["mode"], np.load(os.path.join(d, "dy.npy")).shape
    (5000, 'uniform', (5000, 3))
    """
    import numpy as np

    from ..io import (
        CHUNK_ROWS,
        NotUniformError,
        OutputExistsError,
        PeriodCheck,
        open_table,
        resolve_columns,
    )

    rows = getattr(a, "chunk_rows", None) or CHUNK_ROWS
    src = open_table(path, missing="nan" if a.nan_policy == "propagate" else "raise")
    ti, yi, column = resolve_columns(src.names, src.path, a.column, a.time_column, a.ts)
    ts, largest = a.ts, None
    total = src.rows
    if ti is not None:
        check = PeriodCheck()
        for c in _pieces(src, rows, [ti], ProgressBar(progress, total, "time column (1/2)"),
                         a.nan_policy):
            check.add(c[:, 0])
        for c in _pieces(src, rows, [ti], ProgressBar(progress, total, "time column (2/2)"),
                         a.nan_policy):
            check.add_residual(c[:, 0])
        try:
            ts = check.result()
        except NotUniformError as exc:
            raise StampsNeedWholeRecord(
                f"the time column of {path!r} is not uniformly sampled (sample {exc.sample} is "
                f"{exc.distance:.3g} s off the least-squares grid, the largest step is "
                f"{exc.largest_step:.6g} s); differentiating on its stamps needs the whole "
                "record in memory: pass --in-memory, or --ts to force a grid") from None
        largest = check.largest_step
    if a.max_gap is not None:
        _check_max_gap_of(a, ts, largest)
    d, f = build(a, ts)
    cols = [yi] if ti is None else [ti, yi]
    it = _pieces(src, rows, cols, ProgressBar(progress, total, "differentiate"), a.nan_policy)
    writer = None
    n = 0

    def split(c, start):
        y = np.ascontiguousarray(c[:, -1])
        t = c[:, 0] if ti is not None else np.arange(start, start + c.shape[0]) * ts
        return t, y

    try:
        first = next(it, None)
        second = next(it, None) if first is not None else None
        if second is None:  # one piece: the in-memory computation itself
            c = first if first is not None else np.empty((0, len(cols)))
            t, y = split(c, 0)
            _check_nan(y, column, a.nan_policy)
            est = _pick(f, f.apply(y, nan_policy=a.nan_policy))
            n = y.size
            if out is not None:
                writer = _writer(out, a)
                writer.write([t, y, est])
        else:
            stream = f.stream(nan_policy=a.nan_policy)
            for c in _chain(first, second, it):
                t, y = split(c, n)
                if a.nan_policy == "raise":
                    bad = ~np.isfinite(y)
                    if bad.any():
                        _raise_nan(src, rows, yi, column, n, bad)
                est = _pick(f, stream.process(y))
                n += y.size
                if out is not None:
                    if writer is None:
                        writer = _writer(out, a)
                    writer.write([t, y, est])
            L = getattr(f, "window", None)
            if L is not None and n < L:  # the error of f.apply on so short a signal
                from ..discrete.base import signal_along_axis

                signal_along_axis(np.empty(n), window=L, ts=f.ts)
        if writer is not None:
            writer.close()
    except OutputExistsError:
        if writer is not None:
            writer.abort()
        raise ValueError(f"{out!r} exists; choose another output or pass --force") from None
    except BaseException:
        if writer is not None:
            writer.abort()
        raise
    finally:
        it.close()
    s = summary(d, f)
    s["mode"] = "uniform"
    s["input"] = path
    s["column"] = column
    s["samples"] = int(n)
    s["streamed"] = True
    if isinstance(out, (str, os.PathLike)):
        s["output"] = os.fspath(out)
    return s


def _pick(f, out):
    """The estimate of order ``f.order`` (a state-variable filter gives one row per order of
    ``f.orders``)."""
    orders = getattr(f, "orders", None)
    if orders is not None and getattr(out, "ndim", 1) == 2:
        return out[list(orders).index(f.order)]
    return out


def _chain(*parts):
    *head, rest = parts
    yield from head
    yield from rest


def _writer(out, a):
    from ..io import TableWriter

    return TableWriter(out, list(HEADER), overwrite=a.force)


def _raise_nan(src, rows, yi, column, start, bad) -> None:
    """The error of :func:`_check_nan` for the whole column: the first non-finite sample is
    in this piece; the rest of the file is read to count them all."""
    import numpy as np

    k = start + int(np.argmax(bad))
    count, n = 0, 0
    for c in _pieces(src, rows, [yi], ProgressBar(False, None, ""), "raise"):
        count += int(np.count_nonzero(~np.isfinite(c[:, 0])))
        n += c.shape[0]
    raise ValueError(f"column {column!r} contains NaN or inf at sample {k} (counted from 0 at "
                     f"the first sample; {count} of {n} are not finite); clean the data or pass "
                     "--nan-policy propagate")


def _check_max_gap_of(a, ts, largest) -> None:
    """:func:`_check_max_gap` from the largest step found by the streamed time check."""
    if not a.max_gap > 0:
        raise ValueError(f"--max-gap {a.max_gap!r} must be a positive number of seconds "
                         "(inf: no limit)")
    if a.ts is not None:
        raise ValueError("--max-gap applies to a time column (differentiating on its stamps); "
                         "the grid of --ts or of the shipped example has no gaps: drop --max-gap")
    if largest is not None and largest > a.max_gap:
        raise ValueError(f"--max-gap {a.max_gap!r} s is smaller than the step {largest:.6g} s "
                         "of the uniform time column: every window would be dropped; give a "
                         "larger --max-gap or drop it")


def _check_nan(y, column, nan_policy) -> None:
    """NaN or inf in the signal is refused unless ``--nan-policy propagate`` (the command's
    flag, not the library's keyword: the message names the option)."""
    import numpy as np

    bad = ~np.isfinite(y) if nan_policy == "raise" else None
    if bad is not None and bad.any():
        raise ValueError(f"column {column!r} contains NaN or inf at sample {int(np.argmax(bad))} "
                         f"(counted from 0 at the first sample; {int(bad.sum())} of {bad.size} "
                         "are not finite); clean the data or pass --nan-policy propagate")


def _median_step(t) -> float:
    """The median step of increasing time stamps ``t`` (the design's step on the stamps)."""
    import numpy as np

    return float(np.median(np.diff(t)))


def _check_max_gap(a, t, ts) -> None:
    """``--max-gap`` is a rule of the stamps: positive and finite; pointless on a grid made by
    ``--ts`` or the shipped example; on a uniform time column no step may exceed it (every
    window would be dropped)."""
    import numpy as np

    if not a.max_gap > 0:  # (NaN fails too; inf is no limit, as in the library)
        raise ValueError(f"--max-gap {a.max_gap!r} must be a positive number of seconds "
                         "(inf: no limit)")
    if a.input is None or a.ts is not None:
        raise ValueError("--max-gap applies to a time column (differentiating on its stamps); "
                         "the grid of --ts or of the shipped example has no gaps: drop --max-gap")
    if ts is not None:
        big = float(np.max(np.diff(t)))
        if big > a.max_gap:
            raise ValueError(f"--max-gap {a.max_gap!r} s is smaller than the step {big:.6g} s of "
                             "the uniform time column: every window would be dropped; give a "
                             "larger --max-gap or drop it")


def _check_stamp_options(a) -> None:
    """Options that need a uniform grid are refused on the stamps, before any work."""
    if a.realization != "fir":
        raise ValueError(f"--realization {a.realization} needs a uniform grid and the time "
                         "column is not uniformly sampled: drop --realization to differentiate "
                         "on the stamps, or give --ts to force a grid")
    if a.method not in ("midpoint", "foh"):  # midpoint is the default: not a user's choice
        raise ValueError(f"--method {a.method} is a rule of the uniform grid; on the stamps of a "
                         "non-uniform time column the rule is the first-order hold: drop "
                         "--method, or give --ts to force a grid")
    if a.normalize == "moment":
        raise ValueError("--normalize moment scales the n-th moment of fixed taps, a rule of "
                         "the uniform grid; on the stamps of a non-uniform time column use "
                         "poly, doe or none, or give --ts to force a grid")


def _on_stamps(a, d, t, y):
    """``d.estimate`` on the stamps ``t`` (first-order hold on the real stamps, the poly
    correction per window): the JSON-ready summary and the estimate (NaN where dropped);
    the note on the mode and the dropped outputs go to stderr."""
    import math
    import warnings

    import numpy as np

    from ..discrete.irregular import GapWarning

    normalize = None if a.normalize == "none" else a.normalize
    med = _median_step(t)
    with warnings.catch_warnings():  # the dropped outputs are reported below, with the rest
        warnings.simplefilter("ignore", GapWarning)
        r = d.estimate(t, y, a.order, max_gap=a.max_gap, normalize=normalize, tol=a.tol,
                       nan_policy=a.nan_policy)
    est = np.asarray(r.values, dtype=float)
    print(f"orthodiff: non-uniform time column: differentiating on the stamps (median step "
          f"{med:.6g} s, max gap {r.max_gap:.6g} s)", file=sys.stderr)
    dropped = {str(k): int(v) for k, v in dict(r.dropped).items()}
    n_bad = int(np.count_nonzero(~np.isfinite(est)))
    if n_bad:
        why = ", ".join(f"{k}: {v}" for k, v in dropped.items() if v)
        print(f"orthodiff: {n_bad} of {est.size} outputs are NaN ({why})", file=sys.stderr)
    if n_bad == est.size:
        raise ValueError(f"no output: every one of the {est.size} windows was dropped "
                         f"({', '.join(f'{k}: {v}' for k, v in dropped.items() if v)}); record "
                         "a longer signal, shorten the window (a higher --cutoff or a smaller "
                         "--T) or allow longer gaps (--max-gap)")
    d = r.differentiator  # the realised design (Hermite: mu of the truncated window)
    s = {
        "mode": "stamps",
        "family": d.family,
        "parameters": d.params(),
        "T": d.T,
        "theta": d.theta,
        "theta_mode": d.theta_mode,
        "cutoff": d.cutoff,
        "cutoff_hz": d.cutoff_hz,
        "order": int(r.order),
        "implementation": "IrregularEstimate",
        "method": "foh",
        "normalize": normalize,
        "ts": None,
        "median_step": med,
        "max_gap": float(r.max_gap) if math.isfinite(r.max_gap) else None,  # None: no limit
        "delay": float(r.delay),
        "delay_samples": float(r.delay) / med,
        "window": None,
        "window_seconds": float(r.window),
        "window_median_steps": float(r.window) / med,
        "degree_of_exactness": d.degree_of_exactness(a.order),
        "dropped": dropped,
        "valid": int(est.size - n_bad),
    }
    return s, est


def add_parser(sub) -> None:
    """Add ``differentiate`` to the subparsers ``sub``.

    Examples
    --------
    >>> import argparse
    >>> p = argparse.ArgumentParser()
    >>> add_parser(p.add_subparsers())
    >>> p.parse_args(["differentiate", "--cutoff", "300"]).nan_policy
    'raise'
    """
    from ._help import HelpFormatter

    d = sub.add_parser(
        "differentiate", help="estimate a derivative of a recorded signal",
        formatter_class=HelpFormatter,
        description="Estimate the n-th derivative of a recorded signal (CSV with a header, or "
        "NPY) with a Jacobi, Laguerre or Hermite differentiator. Without -o the CSV (time, "
        "signal, estimate) goes to stdout and the summary to stderr. Without INPUT the shipped "
        "example is used and the error against its known derivative is printed. The bandwidth "
        "(--cutoff, --cutoff-hz or --T) is required with an INPUT file. A time column that is "
        "not uniformly sampled is differentiated on its stamps (first-order hold on the real "
        "stamps, exact for polynomials up to the order; NaN where a window holds a gap longer "
        "than --max-gap or is not yet filled; stderr says so); --ts forces a uniform grid. "
        f"Files over {STREAM_BYTES >> 20} MiB (or any, with --chunk-rows) are read, filtered "
        "and written in pieces with the same results; several INPUTs give one output each in "
        "--output-dir and one row each in the summary table (--table; exit status 1 if any "
        "failed).")
    d.add_argument("inputs", nargs="*", metavar="INPUT",
                   help="CSV (with header), NPY or Parquet; several: one output each in "
                   "--output-dir and a summary table; omitted: the shipped example")
    d.add_argument("--column", help="signal column (name or index; default 'y' or the only one)")
    d.add_argument("--time-column", help="time column in seconds (default 't'/'time'); if it is "
                   "not uniformly sampled the derivative is computed on its stamps")
    d.add_argument("--ts", type=float, help="sampling period in seconds (instead of a time "
                   "column: forces a uniform grid)")
    d.add_argument("--max-gap", type=float, metavar="SECONDS",
                   help="on a non-uniform time column: an output whose window holds a step "
                   "longer than this is NaN (default: a few median steps, see the summary)")
    d.add_argument("-o", "--output", help="write time, signal, estimate here: .csv, .npy or "
                   ".parquet by the extension, '-' for CSV on stdout (the default with an "
                   "INPUT, unless --json)")
    d.add_argument("--force", action="store_true",
                   help="allow replacing an existing OUTPUT (never an input file)")
    d.add_argument("--nan-policy", default="raise", choices=("raise", "propagate"),
                   help="NaN in the signal: refuse (raise) or mark the outputs it reaches NaN")
    d.add_argument("--json", action="store_true",
                   help="print the summary as JSON on stdout (and nothing else there)")
    g = d.add_argument_group("large and many files")
    m = g.add_mutually_exclusive_group()
    m.add_argument("--chunk-rows", type=int, metavar="ROWS",
                   help="read, filter and write the input in pieces of ROWS rows (memory "
                   "independent of the file's length; the same numbers); default: files "
                   f"over {STREAM_BYTES >> 20} MiB in pieces of 262144 rows, smaller ones "
                   "whole")
    m.add_argument("--in-memory", action="store_true",
                   help="read the input whole, whatever its size (needed for a non-uniform "
                   "time column of a large file)")
    g.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="progress bar on stderr for work over two seconds (needs tqdm; "
                   "default: when stderr is a terminal)")
    g.add_argument("--output-dir", metavar="DIR",
                   help="write the output of each INPUT to DIR/<input name>.<format> "
                   "(created if missing)")
    g.add_argument("--output-format", choices=("csv", "npy", "parquet"),
                   help="format of the outputs in --output-dir (default: that of each input)")
    g.add_argument("--table", metavar="FILE",
                   help="write the summary table (one row per input: record, channel, status, "
                   "samples, ts, window, delay, ...) to FILE (.csv or .parquet)")
    g.add_argument("--workers", type=int, metavar="N",
                   help="run the inputs on a local Dask cluster of N worker processes (needs "
                   "the extra dask)")
    add_design_args(d)
    d.set_defaults(func=cmd_differentiate)
