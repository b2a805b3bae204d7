"""What the commands share: reading the input signal, the design options and the filter they
build, the summary of a filter, writing new files (atomically, never onto an input) and the
deprecated option spellings.

Nothing here imports numpy-heavy modules at import time: building the parser stays cheap.
"""

from __future__ import annotations

import argparse
import math
import sys

__all__ = [
    "EXAMPLE_CUTOFF",
    "EXAMPLE_INPUT",
    "REALIZATIONS",
    "DeprecatedAlias",
    "add_design_args",
    "build",
    "design_kwargs",
    "design_of",
    "new_figure",
    "check_not_input",
    "print_summary",
    "read_input",
    "read_signal",
    "save_figure",
    "summary",
    "theta",
    "write_new",
    "write_output",
]

EXAMPLE_CUTOFF = 8 * math.pi * 80  # the thesis' omega_0 = 2010.6 rad/s
#: How the JSON outputs name the shipped example when no INPUT is given.
EXAMPLE_INPUT = "shipped example (thesis Example 3.8, synthetic)"
#: The values of ``--realization``.
REALIZATIONS = ("fir", "iir", "recursive", "svf")


class DeprecatedAlias(argparse.Action):
    """An option spelling kept for one release: stores like the new option and prints one
    deprecation line on stderr naming the new spelling (the first option string of the
    destination's visible option)."""

    def __init__(self, option_strings, dest, new=None, **kw):
        self.new = new or "--" + dest.replace("_", "-")
        super().__init__(option_strings, dest, **kw)

    def __call__(self, parser, namespace, values, option_string=None):
        print(f"orthodiff: warning: {option_string} is deprecated; use {self.new}",
              file=sys.stderr)
        setattr(namespace, self.dest, values)


def theta(s: str):
    """``--theta``: 'min-delay', 'delay-free' or a number."""
    if s in ("min-delay", "delay-free"):
        return s
    try:
        return float(s)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"theta={s!r} must be a number, 'min-delay' or 'delay-free'"
        ) from None


def add_design_args(p: argparse.ArgumentParser) -> None:
    """The design and realisation options of ``differentiate``, ``design`` and ``response``."""
    g = p.add_argument_group(
        "bandwidth", "One of --cutoff, --cutoff-hz, --T is required (only 'differentiate' "
        "without INPUT has a default: the shipped example's 2010.6 rad/s).")
    c = g.add_mutually_exclusive_group()
    c.add_argument("--cutoff", type=float,
                   help="cutoff frequency in rad/s (required unless --cutoff-hz or --T)")
    c.add_argument("--cutoff-hz", type=float, help="cutoff frequency in Hz")
    c.add_argument("--T", type=float, help="window / scale parameter T in seconds")
    g = p.add_argument_group("design")
    g.add_argument("--family", default="jacobi", choices=("jacobi", "laguerre", "hermite"),
                   help="differentiator family")
    g.add_argument("--order", type=int, default=1, help="derivative order n")
    g.add_argument("--alpha", type=float, help="Jacobi/Laguerre alpha (default max(3, order))")
    g.add_argument("--beta", type=float, help="Jacobi beta (default max(3, order))")
    g.add_argument("--N", type=int, help="polynomial degree N (default: 1)")
    g.add_argument("--theta", type=theta, help="'min-delay' (default), 'delay-free' or a float")
    g.add_argument("--mu", type=float, help="Hermite centre mu in seconds (default: automatic)")
    g.add_argument("--method", default="midpoint",
                   choices=("midpoint", "trapezoidal", "zoh", "foh"),
                   help="quadrature rule of the FIR discretisation")
    g.add_argument("--normalize", default="poly", choices=("poly", "doe", "moment", "none"),
                   help="tap correction (poly: exact for polynomials of degree <= n)")
    g.add_argument("--tol", type=float, default=1e-4,
                   help="truncation tolerance of infinite kernels")
    g.add_argument("--realization", default="fir", choices=REALIZATIONS,
                   help="realization: FIR (any design), IIR or state-variable filter (Laguerre, "
                   "integer alpha), recursive (Jacobi, integer alpha and beta)")
    g.add_argument("--implementation", "--realisation", dest="realization", choices=REALIZATIONS,
                   action=DeprecatedAlias, help=argparse.SUPPRESS)
    g.add_argument("--iir-method", default="bilinear",
                   choices=("bilinear", "euler", "backward_diff", "zoh", "foh"),
                   help="discretisation of the IIR / state-variable realisation")
    g.add_argument("--prewarp", type=float, help="bilinear prewarping frequency in rad/s")
    g.add_argument("--bits", type=int, help="fractional bits of the recursive coefficients")
    g.add_argument("--lsb", type=float, help="input quantisation step of the recursive filter")
    g.add_argument("--input-bits", type=int, default=16,
                   help="ADC width of the recursive filter's integer input")


def design_kwargs(a) -> dict:
    """The shape options given on the command line (``alpha``, ``beta``, ``N``, ...)."""
    return {k: getattr(a, k) for k in ("alpha", "beta", "N", "theta", "mu")
            if getattr(a, k) is not None}


def build(a, ts: float, default_cutoff: float | None = None):
    """The design of the parsed options ``a`` and its ``--realization`` at ``ts``: (d, f)."""
    return design_of(a, ts, default_cutoff, realise=True)


def design_of(a, ts: float, default_cutoff: float | None = None, realise: bool = False,
              grid: bool = True):
    """The design of the parsed options ``a`` at the step ``ts`` (the Nyquist check, a Jacobi
    window in whole steps); with ``realise``, ``(d, f)`` with its ``--realization``.  With
    ``grid=False`` (time stamps, ``ts`` their median step) the window is not rounded, and the
    cutoff is checked against ``pi / ts``."""
    from .._validation import check_cutoff_below_nyquist
    from ..api import design

    cutoff = a.cutoff
    if cutoff is None and a.cutoff_hz is None and a.T is None:
        if default_cutoff is None:
            cmd = getattr(a, "command", None) or "this command"
            raise ValueError(f"give the bandwidth: one of --cutoff (rad/s), --cutoff-hz or --T is "
                             f"required by {cmd}" + (" with an INPUT file (only the shipped "
                             "example has a default)" if cmd == "differentiate" else ""))
        cutoff = default_cutoff
    from .._validation import CutoffAboveNyquistError

    try:
        d = design(a.family, cutoff=cutoff, cutoff_hz=a.cutoff_hz, T=a.T,
                   ts=ts if grid else None, order=a.order, **design_kwargs(a))
        if not grid:  # no grid to round to; the band must still fit the median step
            check_cutoff_below_nyquist(d.cutoff, ts)
        if not realise:
            return d
        # a design given by --T is checked against pi/ts by its realisation: the same hint
        f = _realise(a, d, ts)
    except CutoffAboveNyquistError as exc:  # most often a time column in milliseconds
        hint = ("is the time column in seconds?" if getattr(a, "input", None) is not None
                and getattr(a, "ts", None) is None else "is --ts in seconds?")
        if not grid:
            hint = f"ts is the median step of the time stamps; {hint}"
        raise ValueError(f"{exc} ({hint})") from None
    return d, f


def _realise(a, d, ts: float):
    """The ``--realization`` of the design ``d`` at ``ts``."""
    normalize = None if a.normalize == "none" else a.normalize
    kind = a.realization
    if kind == "fir":
        f = d.discretize(ts, order=a.order, method=a.method, tol=a.tol, normalize=normalize)
    elif kind in ("iir", "svf"):
        if d.family != "laguerre":
            raise ValueError(f"--realization {kind} needs --family laguerre (got {d.family})")
        if kind == "iir":
            f = d.to_iir(ts, order=a.order, method=a.iir_method, prewarp=a.prewarp)
        else:
            f = d.state_variable_filter(ts, order=a.order, method=a.iir_method,
                                        prewarp=a.prewarp)
    else:
        if d.family != "jacobi":
            raise ValueError(f"--realization recursive needs --family jacobi (got {d.family})")
        kw = {"bits": a.bits} if a.bits is not None else {}
        kw["input_bits"] = a.input_bits
        if a.lsb is not None:
            kw["lsb"] = a.lsb
        f = d.to_recursive(ts, order=a.order, method=a.method, normalize=normalize, **kw)
    return f


def summary(d, f) -> dict:
    """The JSON-ready description of the filter ``f`` realising the design ``d``."""
    r = f.differentiator or d
    return {
        "family": r.family,
        "parameters": r.params(),
        "T": r.T,
        "theta": r.theta,
        "theta_mode": r.theta_mode,
        "cutoff": r.cutoff,
        "cutoff_hz": r.cutoff_hz,
        "order": f.order,
        "implementation": type(f).__name__,
        "method": getattr(f, "method", None),
        "normalize": getattr(f, "normalize", None),
        "ts": f.ts,
        "delay": f.delay,
        "delay_samples": f.delay_samples,
        "window": getattr(f, "window", None),
        "degree_of_exactness": r.degree_of_exactness(f.order),
        "cost": f.cost().to_dict(),
    }


def print_summary(s: dict, out) -> None:
    """The text form of :func:`summary` on ``out``."""
    p = ", ".join(f"{k}={v}" for k, v in s["parameters"].items())
    how = s["method"] or ""
    print(f"{s['family']} differentiator ({p}), order {s['order']}, {s['implementation']} "
          f"{how}", file=out)
    print(f"  realised T      {s['T']:.6g} s   theta {s['theta']:.6g} ({s['theta_mode']})",
          file=out)
    print(f"  cutoff          {s['cutoff']:.6g} rad/s ({s['cutoff_hz']:.6g} Hz)", file=out)
    if s.get("mode") == "stamps":  # no grid, no fixed filter: weights per window of stamps
        print(f"  delay           {s['delay']:.6g} s = {s['delay_samples']:.4g} median steps",
              file=out)
        print(f"  window          {s['window_seconds']:.6g} s = "
              f"{s['window_median_steps']:.4g} median steps of {s['median_step']:.6g} s   "
              f"degree of exactness {s['degree_of_exactness']}", file=out)
        gap = "none" if s["max_gap"] is None else f"{s['max_gap']:.6g} s"
        print(f"  on the stamps   first-order hold, {s['valid']} of {s['samples']} outputs "
              f"given, max gap {gap}", file=out)
        return
    print(f"  delay           {s['delay']:.6g} s = {s['delay_samples']:.4g} samples", file=out)
    win = f"{s['window']} samples" if s.get("window") is not None else "infinite (recursive)"
    print(f"  window          {win}   degree of exactness {s['degree_of_exactness']}", file=out)
    c = s["cost"]
    print(f"  cost per sample {c['multiplications']} mult + {c['additions']} add, storage "
          f"{c['coefficients']} coefficients, {c['past_inputs']} inputs, "
          f"{c['past_outputs']} outputs", file=out)


def new_figure(**kw):
    """A matplotlib Figure drawn off screen (no pyplot state, no backend switch), for the
    ``--plot`` options; an ImportError with the install hint if matplotlib is missing."""
    try:
        from matplotlib.figure import Figure
    except ImportError as exc:
        raise ImportError('--plot needs matplotlib, which is not installed: pip install '
                          '"orthodiff[plot]"') from exc
    return Figure(**kw)


def read_signal(a, stamps: bool = False):
    """The signal of ``a.input`` (CSV/NPY, ``--column``, ``--time-column``, ``--ts``) or, with
    no INPUT, the shipped example: ``(example or None, t, y, ts, column)``.  A time column
    that is not uniformly sampled is an error, or with ``stamps`` returned with ``ts=None``
    (:func:`orthodiff.io.select_signal`)."""
    if a.input is None:
        from ..examples import two_sines

        if a.column or a.time_column:
            raise ValueError("--column/--time-column need an INPUT file")
        sig = two_sines()
        if a.ts is not None and a.ts != sig.ts:
            raise ValueError(f"the shipped example is sampled at ts={sig.ts}; drop --ts")
        return sig, sig.t, sig.y, sig.ts, "y"
    from ..io import select_signal

    table = read_input(a.input, nan_policy=getattr(a, "nan_policy", None))
    t, y, ts, column = select_signal(table, a.column, a.time_column, a.ts, stamps=stamps)
    return None, t, y, ts, column


def read_input(path: str, nan_policy: str | None = None):
    """:func:`orthodiff.io.read_table` of ``path``; blank fields are NaN with ``--nan-policy
    propagate``, else an error naming the line (and the option, where the command has it)."""
    from ..io import MissingValueError, read_table

    try:
        return read_table(path, missing="nan" if nan_policy == "propagate" else "raise")
    except MissingValueError as exc:
        hint = ("fill it in, or pass --nan-policy propagate to read blank fields as NaN"
                if nan_policy is not None else "fill it in (this command needs every value)")
        raise ValueError(f"{exc.what}; {hint}") from None


def check_not_input(path: str, inputs) -> None:
    """Refuse an output ``path`` that is one of the ``inputs`` (the same file also through a
    symbolic or hard link, whatever ``--force`` says)."""
    import os

    if not os.path.exists(path):
        return
    for inp in inputs:
        if inp is not None and os.path.exists(inp) and os.path.samefile(path, inp):
            same = "" if os.path.abspath(path) == os.path.abspath(inp) else (
                f" (the same file as the input {inp!r}, through a link)")
            raise ValueError(f"-o {path!r} is the input file{same}; refusing to overwrite it "
                             "(--force never replaces an input)")


def write_output(path: str, write, force: bool, inputs=(), binary: bool = False) -> None:
    """Write a new file with ``write(fh)`` atomically (a temporary file renamed at the end),
    never onto an input, replacing an existing file only with ``force``."""
    from ..io import OutputExistsError, write_atomic

    check_not_input(path, inputs)
    try:
        write_atomic(path, write, overwrite=force, binary=binary)
    except OutputExistsError:
        raise ValueError(f"{path!r} exists; choose another output or pass --force") from None


def write_new(path: str, text: str, force: bool, inputs=()) -> None:
    """Write ``text`` to ``path`` (:func:`write_output`)."""
    write_output(path, lambda fh: fh.write(text), force, inputs)


def save_figure(fig, path: str, force: bool, inputs=(), **kw) -> None:
    """``fig.savefig`` to ``path`` (:func:`write_output`; the format from the extension)."""
    import os

    fmt = os.path.splitext(path)[1][1:].lower() or "png"
    write_output(path, lambda fh: fig.savefig(fh, format=fmt, **kw), force, inputs, binary=True)
