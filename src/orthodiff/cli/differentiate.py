"""``orthodiff differentiate``: the derivative of a recorded signal (or the shipped example)."""

from __future__ import annotations

import json
import os
import sys

from ._common import (
    EXAMPLE_CUTOFF,
    EXAMPLE_INPUT,
    add_design_args,
    build,
    check_not_input,
    print_summary,
    read_signal,
    summary,
)

__all__ = ["add_parser", "cmd_differentiate"]


def cmd_differentiate(a) -> int:
    """``orthodiff differentiate``: estimate the derivative; the table goes to ``-o`` (CSV,
    NPY or Parquet by the extension; ``-`` or no ``-o`` with an INPUT: CSV on stdout), the
    summary to stdout (or stderr when the CSV takes stdout).  With ``--json`` stdout holds the
    JSON summary only.

    Parameters
    ----------
    a : argparse.Namespace
        The parsed options of ``orthodiff differentiate``.

    Returns
    -------
    int
        The exit code (0).

    Examples
    --------
    >>> from orthodiff.cli import build_parser
    >>> cmd_differentiate(build_parser().parse_args(["differentiate"]))  # doctest: +ELLIPSIS
    jacobi differentiator (...), order 1, FIRFilter midpoint
    ...
      error vs truth  RMSE ... (at the stated delay), SNRout ... dB, SBR 44.13 dB
    0
    """
    import numpy as np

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
    sig, t, y, ts, column = read_signal(a)
    d, f = build(a, ts, default_cutoff=EXAMPLE_CUTOFF if sig is not None else None)
    bad = ~np.isfinite(y) if a.nan_policy == "raise" else None
    if bad is not None and bad.any():  # the command's flag, not the library's keyword
        raise ValueError(f"column {column!r} contains NaN or inf at sample {int(np.argmax(bad))} "
                         f"(counted from 0 at the first sample; {int(bad.sum())} of {bad.size} "
                         "are not finite); clean the data or pass --nan-policy propagate")
    est = f.apply(y, nan_policy=a.nan_policy)
    s = summary(d, f)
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
    header, cols = ["time", "signal", "estimate"], [t, y, est]
    info = sys.stdout
    if to_file:
        check_not_input(a.output, [a.input])
        try:
            write_table(a.output, header, cols, overwrite=a.force)
        except OutputExistsError:
            raise ValueError(f"{a.output!r} exists; choose another output or pass "
                             "--force") from None
        s["output"] = a.output
    elif a.output == "-" or (a.input is not None and not a.json):
        sys.stdout.flush()  # the CSV goes to the bytes below the text layer: "\n" endings
        write_csv(getattr(sys.stdout, "buffer", sys.stdout), header, cols)
        sys.stdout.flush()
        info = sys.stderr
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
        "(--cutoff, --cutoff-hz or --T) is required with an INPUT file.")
    d.add_argument("input", nargs="?", help="CSV (with header) or NPY; omitted: shipped example")
    d.add_argument("--column", help="signal column (name or index; default 'y' or the only one)")
    d.add_argument("--time-column", help="uniformly sampled time column (default 't'/'time')")
    d.add_argument("--ts", type=float, help="sampling period in seconds (instead of a time column)")
    d.add_argument("-o", "--output", help="write time, signal, estimate here: .csv, .npy or "
                   ".parquet by the extension, '-' for CSV on stdout (the default with an "
                   "INPUT, unless --json)")
    d.add_argument("--force", action="store_true",
                   help="allow replacing an existing OUTPUT (never an input file)")
    d.add_argument("--nan-policy", default="raise", choices=("raise", "propagate"),
                   help="NaN in the signal: refuse (raise) or mark the outputs it reaches NaN")
    d.add_argument("--json", action="store_true",
                   help="print the summary as JSON on stdout (and nothing else there)")
    add_design_args(d)
    d.set_defaults(func=cmd_differentiate)
