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
    design_of,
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
        est = f.apply(y, nan_policy=a.nan_policy)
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
        "than --max-gap or is not yet filled; stderr says so); --ts forces a uniform grid.")
    d.add_argument("input", nargs="?", help="CSV (with header) or NPY; omitted: shipped example")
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
    add_design_args(d)
    d.set_defaults(func=cmd_differentiate)
