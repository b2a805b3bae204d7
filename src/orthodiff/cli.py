"""Command line: ``orthodiff differentiate`` and ``orthodiff design``.

Errors are one line on stderr with exit code 1 (2 for usage errors); never a traceback.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys

EXAMPLE_CUTOFF = 8 * math.pi * 80  # the thesis' omega_0 = 2010.6 rad/s


def _theta(s: str):
    if s in ("min-delay", "delay-free"):
        return s
    try:
        return float(s)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"theta={s!r} must be a number, 'min-delay' or 'delay-free'"
        ) from None


def _add_design_args(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("design")
    g.add_argument("--family", default="jacobi", choices=("jacobi", "laguerre", "hermite"))
    g.add_argument("--order", type=int, default=1, help="derivative order n (default 1)")
    c = g.add_mutually_exclusive_group()
    c.add_argument("--cutoff", type=float, help="cutoff frequency in rad/s")
    c.add_argument("--cutoff-hz", type=float, help="cutoff frequency in Hz")
    c.add_argument("--T", type=float, help="window / scale parameter T in seconds")
    g.add_argument("--alpha", type=float, help="Jacobi/Laguerre alpha (default max(3, order))")
    g.add_argument("--beta", type=float, help="Jacobi beta (default max(3, order))")
    g.add_argument("--N", type=int, help="polynomial degree N (default 1)")
    g.add_argument("--theta", type=_theta, help="'min-delay' (default), 'delay-free' or a float")
    g.add_argument("--mu", type=float, help="Hermite centre mu in seconds (default: automatic)")
    g.add_argument("--method", default="midpoint",
                   choices=("midpoint", "trapezoidal", "zoh", "foh"), help="quadrature rule")
    g.add_argument("--normalize", default="poly", choices=("poly", "doe", "moment", "none"),
                   help="tap correction (default poly: exact for polynomials of degree <= n)")
    g.add_argument("--tol", type=float, default=1e-4,
                   help="truncation tolerance of infinite kernels (default 1e-4)")


def _design_kwargs(a) -> dict:
    kw = {}
    for k in ("alpha", "beta", "N", "theta", "mu"):
        v = getattr(a, k)
        if v is not None:
            kw[k] = v
    return kw


def _build(a, ts: float, default_cutoff: float | None = None):
    from .api import design

    cutoff = a.cutoff
    if cutoff is None and a.cutoff_hz is None and a.T is None:
        if default_cutoff is None:
            raise ValueError("give the bandwidth: --cutoff (rad/s), --cutoff-hz or --T")
        cutoff = default_cutoff
    d = design(a.family, cutoff=cutoff, cutoff_hz=a.cutoff_hz, T=a.T, ts=ts, order=a.order,
               **_design_kwargs(a))
    f = d.discretize(ts, order=a.order, method=a.method, tol=a.tol,
                     normalize=None if a.normalize == "none" else a.normalize)
    return d, f


def _summary(d, f) -> dict:
    r = f.differentiator
    params = r.params()
    return {
        "family": r.family,
        "parameters": params,
        "T": r.T,
        "theta": r.theta,
        "theta_mode": r.theta_mode,
        "cutoff": r.cutoff,
        "cutoff_hz": r.cutoff_hz,
        "order": f.order,
        "method": f.method,
        "normalize": f.normalize,
        "ts": f.ts,
        "delay": f.delay,
        "delay_samples": f.delay_samples,
        "window": f.window,
        "degree_of_exactness": r.degree_of_exactness(f.order),
    }


def _print_summary(s: dict, out) -> None:
    p = ", ".join(f"{k}={v}" for k, v in s["parameters"].items())
    print(f"{s['family']} differentiator ({p}), order {s['order']}, {s['method']} rule", file=out)
    print(f"  realised T      {s['T']:.6g} s   theta {s['theta']:.6g} ({s['theta_mode']})",
          file=out)
    print(f"  cutoff          {s['cutoff']:.6g} rad/s ({s['cutoff_hz']:.6g} Hz)", file=out)
    print(f"  delay           {s['delay']:.6g} s = {s['delay_samples']:.4g} samples", file=out)
    print(f"  window          {s['window']} samples   degree of exactness "
          f"{s['degree_of_exactness']}", file=out)


def cmd_differentiate(a) -> int:
    from . import metrics
    from .examples import two_sines
    from .io import read_table, select_signal, write_csv

    if a.input is None:
        if a.column or a.time_column:
            raise ValueError("--column/--time-column need an INPUT file")
        sig = two_sines()
        t, y, ts, column = sig.t, sig.y, sig.ts, "y"
        if a.ts is not None and a.ts != ts:
            raise ValueError(f"the shipped example is sampled at ts={ts}; drop --ts")
        d, f = _build(a, ts, default_cutoff=EXAMPLE_CUTOFF)
    else:
        table = read_table(a.input)
        t, y, ts, column = select_signal(table, a.column, a.time_column, a.ts)
        d, f = _build(a, ts)
    est = f.apply(y, nan_policy=a.nan_policy)
    s = _summary(d, f)
    s["input"] = a.input or "shipped example (thesis Example 3.8, synthetic)"
    s["column"] = column
    s["samples"] = int(y.size)
    if a.input is None:
        truth = sig.derivative(f.order, f.delay)
        clean = f.apply(sig.x)
        L = f.window
        s["error"] = {
            "rmse_delay_compensated": metrics.rmse(truth, est, L),
            "snr_out_db": metrics.snr_out_db(clean, est, L),
            "sbr_db": metrics.sbr_db(truth, clean, L),
        }
    if a.output:
        if a.input and os.path.abspath(a.output) == os.path.abspath(a.input):
            raise ValueError(f"-o {a.output!r} is the input file; refusing to overwrite it")
        write_csv(a.output, ["time", "signal", "estimate"], [t, y, est], overwrite=a.force)
        s["output"] = a.output
        info = sys.stdout
    elif a.input is not None:
        write_csv(sys.stdout, ["time", "signal", "estimate"], [t, y, est])
        info = sys.stderr
    else:
        info = sys.stdout
    if a.json:
        print(json.dumps(s), file=info)
        return 0
    _print_summary(s, info)
    if "error" in s:
        e = s["error"]
        print(f"  error vs truth  RMSE {e['rmse_delay_compensated']:.4g} (at the stated delay), "
              f"SNRout {e['snr_out_db']:.2f} dB, SBR {e['sbr_db']:.2f} dB", file=info)
    if a.output:
        print(f"  wrote {a.output}", file=info)
    return 0


def cmd_design(a) -> int:
    if a.ts is None:
        raise ValueError("design needs the sampling period --ts")
    d, f = _build(a, a.ts, default_cutoff=None)
    s = _summary(d, f)
    s["taps"] = f.taps.tolist()
    if a.json:
        print(json.dumps(s))
        return 0
    _print_summary(s, sys.stdout)
    print("  taps            " + " ".join(f"{v:.6g}" for v in f.taps))
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="orthodiff",
        description="Derivatives of noisy sampled signals with orthogonal-polynomial "
        "differentiators (Jacobi, Laguerre, Hermite).",
    )
    sub = p.add_subparsers(dest="command", required=True)
    d = sub.add_parser("differentiate", help="estimate a derivative of a recorded signal")
    d.add_argument("input", nargs="?", help="CSV (with header) or NPY; omitted: shipped example")
    d.add_argument("--column", help="signal column (name or index; default 'y' or the only one)")
    d.add_argument("--time-column", help="uniformly sampled time column (default 't'/'time')")
    d.add_argument("--ts", type=float, help="sampling period in seconds (instead of a time column)")
    d.add_argument("-o", "--output", help="write time, signal, estimate as CSV here")
    d.add_argument("--force", action="store_true", help="allow replacing an existing OUTPUT")
    d.add_argument("--nan-policy", default="raise", choices=("raise", "propagate"))
    d.add_argument("--json", action="store_true", help="print the summary as JSON")
    _add_design_args(d)
    d.set_defaults(func=cmd_differentiate)
    g = sub.add_parser("design", help="design a discrete differentiator and print it")
    g.add_argument("--ts", type=float, help="sampling period in seconds")
    g.add_argument("--json", action="store_true", help="print the design as JSON")
    _add_design_args(g)
    g.set_defaults(func=cmd_design)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        a = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: usage errors exit 2, --help exits 0
        return int(exc.code or 0)
    try:
        return a.func(a)
    except (ValueError, OSError) as exc:
        if isinstance(exc, BrokenPipeError):  # pragma: no cover - output piped into head
            return 0
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"orthodiff: error: {msg}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # pragma: no cover
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
