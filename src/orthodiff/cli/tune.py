"""``orthodiff tune``: tune a differentiator from the measured signal alone (kappa_P, thesis
3.4) with :func:`orthodiff.tuning.autotune`."""

from __future__ import annotations

import argparse
import json
import sys

from ._common import EXAMPLE_INPUT, read_signal

__all__ = ["add_parser", "add_tune_arguments", "cli_tune", "cmd_tune"]

#: ``--family`` (the tuner's families and ``all``; spelled out so that the parser imports no
#: tuning code) and ``--prefer``.
FAMILY_CHOICES = ("jacobi", "laguerre", "hermite", "all")
PREFER_CHOICES = ("delay", "noise")
#: Seconds of silence before the progress bar appears (and after which, without tqdm, one line
#: says how to get it).
PROGRESS_DELAY = 2.0
#: How to get the progress bar.
PROGRESS_HINT = 'pip install "orthodiff[progress]"'


def add_tune_arguments(p) -> None:
    """The arguments of ``orthodiff tune`` (call on the subparser).

    Examples
    --------
    >>> import argparse
    >>> p = argparse.ArgumentParser()
    >>> add_tune_arguments(p)
    >>> a = p.parse_args(["--family", "laguerre", "--j-max", "-70"])
    >>> a.family, a.j_max, a.kappa
    ('laguerre', -70.0, '0.99')
    """
    p.add_argument("input", nargs="?", help="CSV (with header) or NPY; omitted: shipped example")
    p.add_argument("--column", help="signal column (name or index)")
    p.add_argument("--time-column", help="uniformly sampled time column (default 't'/'time')")
    p.add_argument("--ts", type=float, help="sampling period in seconds (instead of a time column)")
    p.add_argument("--order", type=int, default=1, help="derivative order n")
    p.add_argument("--family", default="all", choices=FAMILY_CHOICES,
                   help="family to tune; 'all' tunes the three and marks the best")
    p.add_argument("--kappa", default="0.99",
                   help="target power ratio kappa_P in (0, 1], 'auto' (one minus the "
                   "estimated noise share) or 'risk' (the smallest estimated derivative RMSE)")
    p.add_argument("--N", type=int, default=1, help="polynomial degree N")
    p.add_argument("--max-delay", type=float, help="largest tolerable delay in seconds")
    p.add_argument("--j-max", type=float, default=-60.0, help="bound on J (3.12) in dB")
    p.add_argument("--kn-max", type=float, default=-50.0,
                   help="bound on the realised filter's relative attenuation at Nyquist "
                   "(3.30c) in dB")
    p.add_argument("--prefer", default="delay", choices=PREFER_CHOICES,
                   help="what to minimise among the designs reaching kappa: the delay or the "
                   "white-noise gain")
    p.add_argument("--integer-alpha", action="store_true",
                   help="Laguerre: integer alpha (IIR-realisable)")
    p.add_argument("--center", action=argparse.BooleanOptionalAction, default=None,
                   help="take the powers of kappa_P about the signal's mean (default: yes for "
                   "--order >= 1, where an offset has no derivative; no for --order 0, the "
                   "thesis' raw powers)")
    p.add_argument("--seed", type=int, default=0, help="seed of the global search")
    p.add_argument("--strict", action="store_true",
                   help="fail (exit 1) when the constraints cannot all be met, instead of "
                   "answering with the design of the least relaxation (said on stderr and in "
                   "the table's RELAXED rows)")
    p.add_argument("--front", action="store_true",
                   help="print the delay/accuracy front instead: the Pareto-optimal designs "
                   "(delay up, estimated RMSE of the derivative down) over the families tuned, "
                   "N in {0, 1, 2}, theta and a grid of shapes and scales; * marks the tuned "
                   "design (with --json: a list of points)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")


def cli_tune(a, stderr=None):
    """Run ``orthodiff tune`` for parsed arguments ``a``: the JSON dict (``--json``) or the
    text to print.

    Parameters
    ----------
    a : argparse.Namespace
        The options of :func:`add_tune_arguments`.
    stderr : file-like, optional
        Where the progress bar goes (default ``sys.stderr``): only if it is a terminal, only
        for searches longer than :data:`PROGRESS_DELAY` seconds and erased when they end, so
        it never mixes with the result on stdout (``--json`` included).  Without tqdm the
        search runs silently; if it lasted that long, one line on the terminal says how to
        get the bar (:data:`PROGRESS_HINT`).

    Returns
    -------
    dict, list or str
        With ``--front``: the front's table, or with ``--json`` the list of its points.

    Examples
    --------
    >>> import argparse
    >>> p = argparse.ArgumentParser()
    >>> add_tune_arguments(p)
    >>> d = cli_tune(p.parse_args(["--family", "hermite", "--json"]))
    >>> d["family"], d["kappa_cost"] < 1e-5, d["input"]
    ('hermite', True, 'shipped example (thesis Example 3.8, synthetic)')
    >>> pts = cli_tune(p.parse_args(["--family", "hermite", "--front", "--json"]))
    >>> pts[0]["family"], pts[0]["delay"] < pts[-1]["delay"]
    ('hermite', True)
    """
    from ..tuning import Constraints, SearchOptions, TerminalProgress, autotune

    _, _, y, ts, _ = read_signal(a)
    kappa = a.kappa
    if kappa not in ("auto", "risk"):
        try:
            kappa = float(kappa)
        except ValueError:
            raise ValueError(f"--kappa={a.kappa!r} must be a number in (0, 1], 'auto' or "
                             "'risk'") from None
    import time

    err = stderr if stderr is not None else sys.stderr
    bar = TerminalProgress(err, after=PROGRESS_DELAY)
    t0 = time.perf_counter()
    fam = a.family
    if a.integer_alpha and fam == "all":
        fam = "laguerre"
    try:
        res = autotune(y, ts, order=a.order, family=fam, kappa=kappa, N=a.N, center=a.center,
                       constraints=Constraints(j_max=a.j_max, kn_max=a.kn_max,
                                               max_delay=a.max_delay,
                                               integer_alpha=a.integer_alpha),
                       search=SearchOptions(prefer=a.prefer, seed=a.seed),
                       progress=bar if bar.enabled else None,
                       strict=bool(getattr(a, "strict", False)))
    finally:
        bar.close()
    if not bar.available and time.perf_counter() - t0 >= PROGRESS_DELAY:
        print(f"orthodiff: note: {PROGRESS_HINT} shows a progress bar during long searches",
              file=err)
    if getattr(a, "front", False):
        front = res.front
        return front.to_list() if a.json else str(front)
    if a.json:
        d = res.to_dict()
        d["input"] = a.input or EXAMPLE_INPUT
        return d
    return str(res)


def cmd_tune(a) -> int:
    """``orthodiff tune``: prints the table (or JSON) on stdout; returns the exit code.

    Parameters
    ----------
    a : argparse.Namespace
        The parsed options of ``orthodiff tune``.

    Returns
    -------
    int

    Examples
    --------
    >>> from orthodiff.cli import build_parser
    >>> cmd_tune(build_parser().parse_args(["tune", "--family", "hermite"]))
    ... # doctest: +ELLIPSIS
    autotune: hermite differentiator, order 1, kappa=0.99, prefer=delay
    ...
    0
    """
    out = cli_tune(a)
    print(json.dumps(out) if isinstance(out, (dict, list)) else out)
    return 0


def add_parser(sub) -> None:
    """Add ``tune`` to the subparsers ``sub``.

    Examples
    --------
    >>> import argparse
    >>> p = argparse.ArgumentParser()
    >>> add_parser(p.add_subparsers())
    >>> p.parse_args(["tune"]).family
    'all'
    """
    from ._help import HelpFormatter

    t = sub.add_parser(
        "tune", help="tune a differentiator from the measured signal alone (power ratio "
        "kappa_P, thesis 3.4)", formatter_class=HelpFormatter,
        description="Tune a differentiator from the measured signal alone: the design whose "
        "smoothed signal keeps the fraction --kappa of the signal's power (kappa_P, thesis "
        "(3.29)-(3.30)) with the smallest delay (or noise gain, --prefer) under the bounds on "
        "J and the Nyquist attenuation. No cutoff is needed. Prints the table (or JSON); "
        "--front prints the delay/accuracy front (the best design for each delay budget). "
        "Long searches show a progress bar on stderr when it is a terminal.")
    add_tune_arguments(t)
    t.set_defaults(func=cmd_tune)
