"""``orthodiff design`` (print or export a discrete differentiator) and ``orthodiff response``
(frequency response of a design and of its discrete realisation)."""

from __future__ import annotations

import json
import math
import os
import sys

from ._common import (
    add_design_args,
    build,
    design_kwargs,
    print_summary,
    save_figure,
    summary,
    write_new,
)

__all__ = ["add_parsers", "cmd_design", "cmd_response"]


def cmd_design(a) -> int:
    """``orthodiff design``: print the filter (text or JSON) or export it (``--export json|c``).

    Parameters
    ----------
    a : argparse.Namespace
        The parsed options of ``orthodiff design``.

    Returns
    -------
    int
        The exit code (0).

    Examples
    --------
    >>> from orthodiff.cli import build_parser
    >>> a = build_parser().parse_args(["design", "--ts", "2e-4", "--cutoff", "2010.6"])
    >>> cmd_design(a)  # doctest: +ELLIPSIS
    jacobi differentiator (alpha=3.0, beta=3.0, N=1, ...), order 1, FIRFilter midpoint
    ...
    0
    """
    import numpy as np

    if a.ts is None:
        raise ValueError("design needs the sampling period --ts")
    d, f = build(a, a.ts, default_cutoff=None)
    if a.export == "json":
        text = f.to_json()
        if a.output:
            write_new(a.output, text, a.force)
            print(f"wrote {a.output}")
        else:
            print(text)
        return 0
    if a.export == "c":
        files = f.to_c(a.name)
        folder = a.output or "."
        if not os.path.isdir(folder):
            raise ValueError(f"-o {folder!r} must be an existing directory for --export c")
        paths = {os.path.join(folder, fname): text for fname, text in files.items()}
        taken = [p for p in paths if os.path.lexists(p)]
        if taken and not a.force:  # before writing any: never half an export
            raise ValueError(f"{taken[0]!r} exists; choose another output or pass --force")
        for p, text in paths.items():
            write_new(p, text, a.force)
        print("wrote " + ", ".join(os.path.join(folder, k) for k in files))
        return 0
    s = summary(d, f)
    taps = getattr(f, "taps", None)
    if taps is not None:
        s["taps"] = np.asarray(taps).tolist()
    if a.json:
        print(json.dumps(s))
        return 0
    print_summary(s, sys.stdout)
    if taps is not None:
        print("  taps            " + " ".join(f"{v:.6g}" for v in np.asarray(taps)))
    return 0


def cmd_response(a) -> int:
    """``orthodiff response``: amplitude, phase and group delay on a log grid; with ``--ts``
    also the discrete realisation's amplitude and its error norm J (3.12).

    Parameters
    ----------
    a : argparse.Namespace
        The parsed options of ``orthodiff response``.

    Returns
    -------
    int
        The exit code (0).

    Examples
    --------
    >>> from orthodiff.cli import build_parser
    >>> a = build_parser().parse_args(["response", "--cutoff", "300", "--points", "2"])
    >>> cmd_response(a)  # doctest: +ELLIPSIS
    jacobi differentiator {...}: cutoff 300 rad/s, delay ... s
         w [rad/s]   |G| [dB]  phase [rad]  group delay [s]
                 3      ...
    0
    """
    import numpy as np

    from .. import spectra
    from ..api import design

    if a.cutoff is None and a.cutoff_hz is None and a.T is None:
        raise ValueError("give the bandwidth: one of --cutoff (rad/s), --cutoff-hz or --T is "
                         "required by response")
    f = None
    if a.ts is None:
        d = design(a.family, cutoff=a.cutoff, cutoff_hz=a.cutoff_hz, T=a.T, ts=None,
                   order=a.order, **design_kwargs(a))
    else:
        d, f = build(a, a.ts)
        d = f.differentiator or d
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
        "design": summary(d, f) if f is not None else {"family": d.family,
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
        if np.ndim(hd) == 2:  # a state-variable filter answers for each of its orders
            hd = hd[-1]
        hd = hd * np.exp(1j * w * f.delay - 1j * w * d.delay)
        out["discrete_amplitude_db"] = (20 * np.log10(np.maximum(np.abs(hd), 1e-300))).tolist()
        out["error_norm_db"] = float(f.error_norm())
    from ._help import matplotlib_missing

    plot_error = matplotlib_missing() if a.plot else None
    if a.plot and plot_error is None:
        from .. import plotting
        from ._common import new_figure

        fig = new_figure(figsize=(7, 6))
        axes = fig.subplots(2, 1, sharex=True)
        plotting.plot_amplitude(f if f is not None else d, w, order=n, ax=axes[0])
        plotting.plot_phase(f if f is not None else d, w, order=n, ax=axes[1])
        fig.tight_layout()
        save_figure(fig, a.plot, a.force, dpi=120)
        out["plot"] = a.plot
    if a.json:
        print(json.dumps(out))
        return _plot_missing(a.plot, plot_error)
    print(f"{d.family} differentiator {d.params()}: cutoff {wc:.6g} rad/s, delay {d.delay:.6g} s")
    if "error_norm_db" in out:
        print(f"  error norm J of the discrete filter: {out['error_norm_db']:.2f} dB")
    print(f"  {'w [rad/s]':>12s} {'|G| [dB]':>10s} {'phase [rad]':>12s} {'group delay [s]':>16s}")
    step = max(1, a.points // 12)
    for i in range(0, a.points, step):
        print(f"  {w[i]:12.5g} {out['amplitude_db'][i]:10.2f} {out['phase'][i]:12.4f} "
              f"{out['group_delay'][i]:16.6g}")
    if a.plot and plot_error is None:
        print(f"  wrote {a.plot}")
    return _plot_missing(a.plot, plot_error)


def _plot_missing(path, error) -> int:
    """The exit code after the results are printed: 1 (and one line on stderr) if the plot
    asked for could not be drawn."""
    if error is None:
        return 0
    print(f"orthodiff: error: {error} ({path!r} was not written; the results above are "
          "complete)", file=sys.stderr)
    return 1


def add_parsers(sub) -> None:
    """Add ``design`` and ``response`` to the subparsers ``sub``.

    Examples
    --------
    >>> import argparse
    >>> p = argparse.ArgumentParser()
    >>> add_parsers(p.add_subparsers())
    >>> p.parse_args(["response", "--cutoff", "300"]).points
    400
    """
    from ._help import HelpFormatter

    g = sub.add_parser(
        "design", help="design a discrete differentiator and print it",
        formatter_class=HelpFormatter,
        description="Design a differentiator for the sampling period --ts and print its "
        "realisation (parameters, delay, window, cost, taps), as JSON with --json, or export "
        "it as JSON or C99 (--export). --ts and the bandwidth (--cutoff, --cutoff-hz or --T) "
        "are required.")
    g.add_argument("--ts", type=float, help="sampling period in seconds")
    g.add_argument("--json", action="store_true", help="print the design as JSON")
    g.add_argument("--export", choices=("json", "c"),
                   help="export the filter: JSON (to stdout or -o FILE) or C99 (into -o DIR)")
    g.add_argument("--name", default="orthodiff_filter", help="C identifier for --export c")
    g.add_argument("-o", "--output", help="file (json) or existing directory (c)")
    g.add_argument("--force", action="store_true", help="allow replacing existing files")
    add_design_args(g)
    g.set_defaults(func=cmd_design)
    r = sub.add_parser(
        "response", help="frequency response of a design (and its discrete realisation when "
        "--ts is given)", formatter_class=HelpFormatter,
        description="Amplitude, phase and group delay of a continuous design on a log grid of "
        "frequencies; with --ts also the discrete realisation's amplitude and its error norm J "
        "(3.12). The bandwidth (--cutoff, --cutoff-hz or --T) is required; --plot needs "
        "matplotlib (pip install \"orthodiff[plot]\").")
    r.add_argument("--ts", type=float, help="sampling period: also analyse the discrete filter")
    r.add_argument("--wmin", type=float, help="lowest frequency in rad/s (default: cutoff/100)")
    r.add_argument("--wmax", type=float, help="highest frequency in rad/s (default: Nyquist "
                   "pi/ts, or 100 cutoff without --ts)")
    r.add_argument("--points", type=int, default=400, help="number of frequencies (log grid)")
    r.add_argument("--plot", help="write amplitude and phase to this PNG (needs matplotlib)")
    r.add_argument("--force", action="store_true", help="allow replacing an existing plot")
    r.add_argument("--json", action="store_true", help="print the numbers as JSON")
    add_design_args(r)
    r.set_defaults(func=cmd_response)
