"""Command line: ``orthodiff differentiate`` and ``orthodiff design``.

Errors are one line on stderr with exit code 1 (2 for usage errors); never a traceback.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys

import numpy as np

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
    g.add_argument("--implementation", default="fir", choices=("fir", "iir", "recursive", "svf"),
                   help="realisation: FIR (any design), IIR or state-variable filter (Laguerre, "
                   "integer alpha), recursive (Jacobi, integer alpha and beta)")
    g.add_argument("--iir-method", default="bilinear",
                   choices=("bilinear", "euler", "backward_diff", "zoh", "foh"),
                   help="discretisation of the IIR / state-variable realisation")
    g.add_argument("--prewarp", type=float, help="bilinear prewarping frequency in rad/s")
    g.add_argument("--bits", type=int, help="fractional bits of the recursive coefficients")
    g.add_argument("--lsb", type=float, help="input quantisation step of the recursive filter")
    g.add_argument("--input-bits", type=int, default=16,
                   help="ADC width of the recursive filter's integer input (default 16)")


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
    normalize = None if a.normalize == "none" else a.normalize
    impl = getattr(a, "implementation", "fir")
    if impl == "fir":
        f = d.discretize(ts, order=a.order, method=a.method, tol=a.tol, normalize=normalize)
    elif impl in ("iir", "svf"):
        if d.family != "laguerre":
            raise ValueError(f"--implementation {impl} needs --family laguerre (got {d.family})")
        if impl == "iir":
            f = d.to_iir(ts, order=a.order, method=a.iir_method, prewarp=a.prewarp)
        else:
            f = d.state_variable_filter(ts, max_order=a.order, method=a.iir_method,
                                        prewarp=a.prewarp)
    else:
        if d.family != "jacobi":
            raise ValueError(f"--implementation recursive needs --family jacobi (got {d.family})")
        kw = {"bits": a.bits} if a.bits is not None else {}
        kw["input_bits"] = a.input_bits
        if a.lsb is not None:
            kw["lsb"] = a.lsb
        f = d.to_recursive(ts, order=a.order, method=a.method, normalize=normalize, **kw)
    return d, f


def _summary(d, f) -> dict:
    r = getattr(f, "differentiator", None) or d
    order = getattr(f, "order", None)
    if order is None:  # a state-variable filter returns orders 0..max_order
        order = getattr(f, "max_order", None)
    s = {
        "family": r.family,
        "parameters": r.params(),
        "T": r.T,
        "theta": r.theta,
        "theta_mode": r.theta_mode,
        "cutoff": r.cutoff,
        "cutoff_hz": r.cutoff_hz,
        "order": order,
        "implementation": type(f).__name__,
        "method": getattr(f, "method", None),
        "normalize": getattr(f, "normalize", None),
        "ts": f.ts,
        "delay": f.delay,
        "delay_samples": f.delay_samples,
        "window": getattr(f, "window", None),
        "degree_of_exactness": r.degree_of_exactness(order),
    }
    try:
        s["cost"] = f.cost().to_dict()
    except (AttributeError, NotImplementedError):  # pragma: no cover
        pass
    return s


def _print_summary(s: dict, out) -> None:
    p = ", ".join(f"{k}={v}" for k, v in s["parameters"].items())
    how = s["method"] or ""
    print(f"{s['family']} differentiator ({p}), order {s['order']}, {s['implementation']} "
          f"{how}", file=out)
    print(f"  realised T      {s['T']:.6g} s   theta {s['theta']:.6g} ({s['theta_mode']})",
          file=out)
    print(f"  cutoff          {s['cutoff']:.6g} rad/s ({s['cutoff_hz']:.6g} Hz)", file=out)
    print(f"  delay           {s['delay']:.6g} s = {s['delay_samples']:.4g} samples", file=out)
    win = f"{s['window']} samples" if s.get("window") is not None else "infinite (recursive)"
    print(f"  window          {win}   degree of exactness {s['degree_of_exactness']}", file=out)
    if "cost" in s:
        c = s["cost"]
        print(f"  cost per sample {c['multiplications']} mult + {c['additions']} add, storage "
              f"{c['coefficients']} coefficients, {c['past_inputs']} inputs, "
              f"{c['past_outputs']} outputs", file=out)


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
    if a.export == "json":
        text = f.to_json()
        if a.output:
            _write_new(a.output, text, a.force)
            print(f"wrote {a.output}")
        else:
            print(text)
        return 0
    if a.export == "c":
        files = f.to_c(a.name)
        folder = a.output or "."
        if not os.path.isdir(folder):
            raise ValueError(f"-o {folder!r} must be an existing directory for --export c")
        for fname, text in files.items():
            _write_new(os.path.join(folder, fname), text, a.force)
        print("wrote " + ", ".join(os.path.join(folder, k) for k in files))
        return 0
    s = _summary(d, f)
    taps = getattr(f, "taps", None)
    if taps is not None:
        s["taps"] = np.asarray(taps).tolist()
    if a.json:
        print(json.dumps(s))
        return 0
    _print_summary(s, sys.stdout)
    if taps is not None:
        print("  taps            " + " ".join(f"{v:.6g}" for v in np.asarray(taps)))
    return 0


def _write_new(path: str, text: str, force: bool) -> None:
    try:
        with open(path, "w" if force else "x") as fh:
            fh.write(text)
    except FileExistsError:
        raise ValueError(f"{path!r} exists; choose another output or pass --force") from None


def cmd_response(a) -> int:
    from . import spectra
    from .api import design

    cutoff = a.cutoff
    if cutoff is None and a.cutoff_hz is None and a.T is None:
        raise ValueError("give the bandwidth: --cutoff (rad/s), --cutoff-hz or --T")
    d = design(a.family, cutoff=cutoff, cutoff_hz=a.cutoff_hz, T=a.T, ts=a.ts, order=a.order,
               **_design_kwargs(a))
    f = None
    if a.ts is not None:
        d, f = _build(a, a.ts)
        d = getattr(f, "differentiator", None) or d
    wc = d.cutoff
    wmax = a.wmax if a.wmax is not None else (math.pi / a.ts if a.ts else 100 * wc)
    wmin = a.wmin if a.wmin is not None else wc / 100
    if not (0 < wmin < wmax):
        raise ValueError(f"need 0 < wmin={wmin!r} < wmax={wmax!r}")
    if a.points < 2:
        raise ValueError(f"points={a.points!r} must be >= 2")
    w = np.geomspace(wmin, wmax, a.points)
    n = a.order
    h = spectra.frequency_response(d, w, n)
    out = {
        "design": _summary(d, f) if f is not None else {"family": d.family,
                                                          "parameters": d.params(),
                                                          "T": d.T, "cutoff": wc,
                                                          "delay": d.delay},
        "w": w.tolist(),
        "amplitude_db": (20 * np.log10(np.maximum(np.abs(h), 1e-300))).tolist(),
        "phase": spectra.phase(d, w, n).tolist(),
        "group_delay": spectra.group_delay(d, w).tolist(),
    }
    if f is not None:
        hd = f.frequency_response(w)
        if np.ndim(hd) == 2:  # state-variable filter: one row per order
            hd = hd[-1]
        hd = hd * np.exp(1j * w * f.delay - 1j * w * d.delay)
        out["discrete_amplitude_db"] = (20 * np.log10(np.maximum(np.abs(hd), 1e-300))).tolist()
        J = f.error_norm()
        out["error_norm_db"] = float(np.max(J)) if np.ndim(J) else float(J)
    if a.plot:
        from . import plotting

        plt = plotting._plt()
        fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
        plotting.plot_amplitude(f if f is not None else d, w, order=n, ax=axes[0])
        plotting.plot_phase(f if f is not None else d, w, order=n, ax=axes[1])
        fig.tight_layout()
        if os.path.exists(a.plot) and not a.force:
            raise ValueError(f"{a.plot!r} exists; choose another output or pass --force")
        fig.savefig(a.plot, dpi=120)
        plt.close(fig)
        out["plot"] = a.plot
    if a.json:
        print(json.dumps(out))
        return 0
    print(f"{d.family} differentiator {d.params()}: cutoff {wc:.6g} rad/s, delay {d.delay:.6g} s")
    if "error_norm_db" in out:
        print(f"  error norm J of the discrete filter: {out['error_norm_db']:.2f} dB")
    print(f"  {'w [rad/s]':>12s} {'|G| [dB]':>10s} {'phase [rad]':>12s} {'group delay [s]':>16s}")
    step = max(1, a.points // 12)
    for i in range(0, a.points, step):
        print(f"  {w[i]:12.5g} {out['amplitude_db'][i]:10.2f} {out['phase'][i]:12.4f} "
              f"{out['group_delay'][i]:16.6g}")
    if a.plot:
        print(f"  wrote {a.plot}")
    return 0


def cmd_identify(a) -> int:
    from .estimation import identify
    from .families import Jacobi
    from .io import read_table, sampling_period

    table = read_table(a.input)
    if a.ts is not None:
        ts = a.ts
    elif "t" in table.names or "time" in table.names:
        ts = sampling_period(table.column("t" if "t" in table.names else "time"))
    else:
        raise ValueError(f"{a.input!r} has no time column 't'/'time': give --ts")
    if not a.model:
        raise ValueError("give at least one --model 'lhs = rhs', e.g. 'd1(x) = x + u'")
    signals = {n: table.column(n) for n in table.names if n not in ("t", "time")}
    d = Jacobi.from_cutoff(a.cutoff, alpha=a.alpha, beta=a.beta, N=0, ts=ts)
    results = []
    for m in a.model:
        res = identify(signals, m, ts, d, method=a.method, gain=a.gain, p=a.p)
        results.append(res)
    if a.json:
        print(json.dumps({
            "differentiator": d.params(), "ts": ts,
            "models": [{"model": m, "method": r.method, "parameters": dict(zip(r.names,
                        map(float, r.theta))), "residual_rms": r.residual_rms}
                       for m, r in zip(a.model, results)],
        }))
        return 0
    print(f"{a.input}: {table.data.shape[0]} samples, ts={ts:g} s; modulating function {d!r}")
    for m, r in zip(a.model, results):
        print(f"model {m}")
        print(r.table())
    return 0


def _emit(d: dict, as_json: bool) -> int:
    from .detection.commands import format_report

    print(json.dumps(d) if as_json else format_report(d))
    return 0


def cmd_bearing(a) -> int:
    from .detection import commands

    if a.bearing_command == "fit":
        if a.output and os.path.exists(a.output) and not a.force:
            raise ValueError(f"{a.output!r} exists; choose another output or pass --force")
        if a.input and a.output and os.path.abspath(a.input) == os.path.abspath(a.output):
            raise ValueError(f"-o {a.output!r} is the input file; refusing to overwrite it")
        d = commands.bearing_fit(a.input, fs=a.fs, rpm=a.rpm, channel=a.channel, out=a.output)
        return _emit(d, a.json)
    if a.plot and os.path.exists(a.plot) and not a.force:
        raise ValueError(f"{a.plot!r} exists; choose another output or pass --force")
    d = commands.bearing_monitor(a.input, model=a.model, simulate=a.simulate, channel=a.channel,
                                 fs=a.fs, plot=a.plot)
    return _emit(d, a.json)


def cmd_collision(a) -> int:
    from .detection import commands

    d = commands.collision(a.height, a.design, realisation=a.realisation, seed=a.seed)
    return _emit(d, a.json)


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
    g.add_argument("--export", choices=("json", "c"),
                   help="export the filter: JSON (to stdout or -o FILE) or C99 (into -o DIR)")
    g.add_argument("--name", default="orthodiff_filter", help="C identifier for --export c")
    g.add_argument("-o", "--output", help="file (json) or existing directory (c)")
    g.add_argument("--force", action="store_true", help="allow replacing existing files")
    _add_design_args(g)
    g.set_defaults(func=cmd_design)
    r = sub.add_parser("response", help="frequency response of a design (and its discrete "
                       "realisation when --ts is given)")
    r.add_argument("--ts", type=float, help="sampling period: also analyse the discrete filter")
    r.add_argument("--wmin", type=float, help="lowest frequency in rad/s (default cutoff/100)")
    r.add_argument("--wmax", type=float, help="highest frequency in rad/s (default Nyquist or "
                   "100 cutoff)")
    r.add_argument("--points", type=int, default=400, help="number of frequencies (log grid)")
    r.add_argument("--plot", help="write amplitude and phase to this PNG (needs matplotlib)")
    r.add_argument("--force", action="store_true", help="allow replacing an existing plot")
    r.add_argument("--json", action="store_true", help="print the numbers as JSON")
    _add_design_args(r)
    r.set_defaults(func=cmd_response)
    i = sub.add_parser("identify", help="identify a linear model's parameters from a CSV of "
                       "signals (differentiators as modulating functions)")
    i.add_argument("input", help="CSV with a header naming the signals (and 't' or 'time')")
    i.add_argument("--model", action="append",
                   help="'lhs = rhs', terms dK(name) for the K-th derivative; repeatable")
    i.add_argument("--ts", type=float, help="sampling period (default: from the time column)")
    i.add_argument("--cutoff", type=float, default=250.0, help="Jacobi cutoff in rad/s")
    i.add_argument("--alpha", type=float, default=40.0, help="Jacobi alpha (N = 0)")
    i.add_argument("--beta", type=float, default=40.0, help="Jacobi beta")
    i.add_argument("--method", default="ls",
                   choices=("ls", "gdrem", "drem", "modified-drem", "gradient", "algebraic"))
    i.add_argument("--gain", type=float, default=1.0, help="adaptation gain (online methods)")
    i.add_argument("--p", type=float, default=1.0, help="exponent p of gDREM / modified DREM")
    i.add_argument("--json", action="store_true", help="print the estimates as JSON")
    i.set_defaults(func=cmd_identify)
    b = sub.add_parser("bearing", help="rolling-element-bearing monitoring (thesis 4.2)")
    bsub = b.add_subparsers(dest="bearing_command", required=True)
    bf = bsub.add_parser("fit", help="identify the healthy model on 0.25 s and fit a threshold")
    bm = bsub.add_parser("monitor", help="residual, threshold and verdict for a record")
    for q in (bf, bm):
        q.add_argument("input", nargs="?", help="CWRU .mat, PRONOSTIA CSV or Parquet record; "
                       "omitted: the bearing simulator")
        q.add_argument("--fs", type=float, help="sampling frequency in Hz")
        q.add_argument("--rpm", type=float, help="shaft speed in rpm")
        q.add_argument("--channel", help="channel name (e.g. DE, FE, BA)")
        q.add_argument("--json", action="store_true", help="print JSON")
        q.add_argument("--force", action="store_true", help="allow replacing output files")
    bf.add_argument("-o", "--output", help="write the model JSON here")
    bm.add_argument("--model", help="model JSON from 'bearing fit' (default: fit on simulator)")
    bm.add_argument("--simulate", choices=("healthy", "outer-race", "inner-race", "ball"),
                    help="monitor a simulated record of this kind")
    bm.add_argument("--plot", help="write the residual against the threshold to this PNG")
    b.set_defaults(func=cmd_bearing)
    co = sub.add_parser("collision", help="collision detection on the simulated levitated plate "
                        "(thesis 4.1)")
    co.add_argument("--height", type=float, default=0.03, help="falling height in m")
    co.add_argument("--design", default="jacobi", help="jacobi or laguerre-notch")
    co.add_argument("--realisation", help="fir, recursive or iir (default per design)")
    co.add_argument("--seed", type=int, default=1)
    co.add_argument("--json", action="store_true", help="print JSON")
    co.set_defaults(func=cmd_collision)
    from .autotuning import add_tune_arguments, cmd_tune

    t = sub.add_parser("tune", help="tune a differentiator from the measured signal alone "
                       "(power ratio kappa_P, thesis 3.4)")
    add_tune_arguments(t)
    t.set_defaults(func=cmd_tune)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        a = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: usage errors exit 2, --help exits 0
        return int(exc.code or 0)
    try:
        return a.func(a)
    except (ValueError, OSError, ImportError) as exc:
        if isinstance(exc, BrokenPipeError):  # pragma: no cover - output piped into head
            return 0
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"orthodiff: error: {msg}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # pragma: no cover
        return 130
    except Exception as exc:  # pragma: no cover - a bug: still one line, never a traceback
        print(f"orthodiff: internal error: {type(exc).__name__}: {exc} (please report)",
              file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
