"""The command line ``orthodiff``: one module per command group.

==========================  ==============================================================
:mod:`.differentiate`       ``orthodiff differentiate``: the derivative of a recorded signal
:mod:`.design`              ``orthodiff design`` (print / export) and ``orthodiff response``
:mod:`.identify`            ``orthodiff identify``: linear-model parameters from signals
:mod:`.tune`                ``orthodiff tune``: automatic tuning from the signal alone
:mod:`.detection`           ``orthodiff bearing fit|monitor`` and ``orthodiff collision``
:mod:`._common`             reading input, the design options, summaries, writing files
==========================  ==============================================================

Errors are one line on stderr with exit code 1 (2 for usage errors); never a traceback.
Importing this package loads no command module; building the parser loads them but no
numerical code (``orthodiff --help`` costs no more than ``import orthodiff``); each command
imports what it needs when it runs.
"""

from __future__ import annotations

import argparse
import sys

__all__ = ["build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    """The ``orthodiff`` argument parser (each subcommand sets ``func``).

    Examples
    --------
    >>> a = build_parser().parse_args(["design", "--ts", "2e-4", "--cutoff", "2010.6"])
    >>> a.func.__name__, a.realization, a.family
    ('cmd_design', 'fir', 'jacobi')
    """
    from . import design, detection, differentiate, identify, tune
    from ._help import HelpFormatter, version

    p = argparse.ArgumentParser(
        prog="orthodiff",
        description="Derivatives of noisy sampled signals with orthogonal-polynomial "
        "differentiators (Jacobi, Laguerre, Hermite). Run 'orthodiff COMMAND --help' for the "
        "options of a command.",
        formatter_class=HelpFormatter,
    )
    p.add_argument("--version", action="version", version=f"%(prog)s {version()}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    differentiate.add_parser(sub)
    design.add_parsers(sub)
    identify.add_parser(sub)
    detection.add_parsers(sub)
    tune.add_parser(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    """Run ``orthodiff`` with the arguments ``argv`` (default ``sys.argv[1:]``).

    Parameters
    ----------
    argv : list of str, optional
        The command line without the program name.

    Returns
    -------
    int
        The exit code: 0 on success, 1 for an error (one line ``orthodiff: error: ...`` on
        stderr), 2 for a usage error (argparse's message).

    Examples
    --------
    >>> main(["design", "--ts", "2e-4", "--cutoff", "2010.6", "--export", "json"])
    ... # doctest: +ELLIPSIS
    {"type": "fir", ...}
    0
    >>> main(["design", "--cutoff", "3"])
    1
    """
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
