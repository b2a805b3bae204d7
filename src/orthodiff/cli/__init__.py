"""The command line ``orthodiff``: one module per command group.

==========================  ==============================================================
:mod:`.differentiate`       ``orthodiff differentiate``: the derivative of a recorded signal
:mod:`.design`              ``orthodiff design`` (print / export) and ``orthodiff response``
:mod:`.identify`            ``orthodiff identify``: linear-model parameters from signals
:mod:`.tune`                ``orthodiff tune``: automatic tuning from the signal alone
:mod:`.detection`           ``orthodiff bearing fit|monitor`` and ``orthodiff collision``
:mod:`.designer`            ``orthodiff designer``: the browser designer (Bokeh server)
:mod:`._common`             reading input, the design options, summaries, writing files
==========================  ==============================================================

Errors are one line on stderr with exit code 1 (2 for usage errors); never a traceback.
Importing this package loads no command module; building the parser loads them but no
numerical code (``orthodiff --help`` costs no more than ``import orthodiff``); each command
imports what it needs when it runs.
"""

from __future__ import annotations

import argparse
import re
import sys
import warnings

__all__ = ["build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    """The ``orthodiff`` argument parser (each subcommand sets ``func``).

    Examples
    --------
    >>> a = build_parser().parse_args(["design", "--ts", "2e-4", "--cutoff", "2010.6"])
    >>> a.func.__name__, a.realization, a.family
    ('cmd_design', 'fir', 'jacobi')
    """
    from . import design, designer, detection, differentiate, identify, tune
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
    designer.add_parser(sub)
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

    Notes
    -----
    Warnings of the library during the command are shown once each, as one line
    ``orthodiff: warning: <message> (<Category>)`` on stderr (never on stdout, so ``--json``
    output stays JSON); the warning filters and ``warnings.showwarning`` of the caller are
    restored when ``main`` returns.

    Examples
    --------
    >>> main(["design", "--ts", "2e-4", "--cutoff", "2010.6", "--export", "json"])
    ... # doctest: +ELLIPSIS
    {"type": "fir", ...}
    0
    >>> main(["design", "--cutoff", "3"])
    1
    """
    with warnings.catch_warnings():  # restores the caller's filters and showwarning on exit
        warnings.showwarning = _one_line_warnings()
        return _run(argv)


def _one_line_warnings():
    """A ``warnings.showwarning`` that writes each warning once, as one line on stderr:
    ``orthodiff: warning: <message> (<Category>)`` (the message's line breaks become
    spaces; no file name or line number, which name library code, not the user's input).
    The filters stay the caller's (``-W``, ``PYTHONWARNINGS``); a warning repeated with the
    same category and text is shown only the first time."""
    seen: set = set()

    def show(message, category, filename, lineno, file=None, line=None):
        text = re.sub(r"\s*\n\s*", " ", str(message).strip())
        if (category, text) in seen:
            return
        seen.add((category, text))
        try:
            print(f"orthodiff: warning: {text} ({category.__name__})", file=sys.stderr)
        except OSError:  # pragma: no cover - stderr closed: a warning must not end the run
            pass

    return show


def _run(argv) -> int:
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
