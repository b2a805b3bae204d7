"""``orthodiff designer``: the browser designer, a local Bokeh server (``orthodiff.designer``).

Bokeh is an optional extra: without it the command fails with one line naming
:data:`DESIGNER_HINT`; building the parser imports nothing of it.
"""

from __future__ import annotations

import sys

__all__ = ["DESIGNER_HINT", "add_parser", "cmd_designer", "designer_missing"]

#: How to get the designer (the ``designer`` extra installs Bokeh).
DESIGNER_HINT = 'pip install "orthodiff[designer]"'


def designer_missing() -> str | None:
    """None if Bokeh can be imported, else the one-line message with the install hint.

    Examples
    --------
    >>> msg = designer_missing()      # None where bokeh is installed
    >>> msg is None or 'pip install "orthodiff[designer]"' in msg
    True
    """
    try:
        import bokeh  # noqa: F401
    except ImportError:
        return f"the designer needs bokeh, which is not installed: {DESIGNER_HINT}"
    return None


def _port(text: str) -> int:
    import argparse

    try:
        p = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--port={text!r} must be a whole number") from None
    if not 0 <= p <= 65535:
        raise argparse.ArgumentTypeError(f"--port={p} must be in 0..65535 (0: a free port)")
    return p


def cmd_designer(a, stdout=None) -> int:
    """``orthodiff designer``: start the server, print its URL, serve until Ctrl-C.

    Parameters
    ----------
    a : argparse.Namespace
        The parsed options of ``orthodiff designer``.
    stdout : file-like, optional
        Where the URL line goes (default ``sys.stdout``).

    Returns
    -------
    int
        0 once the server has stopped (Ctrl-C).

    Raises
    ------
    ImportError
        Bokeh is not installed (the message names :data:`DESIGNER_HINT`).
    ValueError
        The INPUT file cannot be read as a signal.
    OSError
        The port is taken (the message says to choose another or omit ``--port``).

    Examples
    --------
    >>> from orthodiff.cli import build_parser
    >>> a = build_parser().parse_args(["designer", "--no-browser", "--port", "8123"])
    >>> a.func is cmd_designer, a.port, a.no_browser, a.input
    (True, 8123, True, None)
    """
    msg = designer_missing()
    if msg:
        raise ImportError(msg)
    from ..designer.server import serve

    out = stdout if stdout is not None else sys.stdout

    def ready(url: str) -> None:
        print(f"orthodiff designer: serving {url} (only this computer can connect; "
              "Ctrl-C stops it)", file=out, flush=True)

    serve(port=a.port or None, open_browser=not a.no_browser, input=a.input, on_ready=ready)
    return 0


def add_parser(sub) -> None:
    """Add ``designer`` to the subparsers ``sub``.

    Examples
    --------
    >>> import argparse
    >>> p = argparse.ArgumentParser()
    >>> add_parser(p.add_subparsers())
    >>> p.parse_args(["designer", "x.csv"]).input
    'x.csv'
    """
    from ._help import HelpFormatter

    d = sub.add_parser(
        "designer", help="design a differentiator interactively in the browser",
        formatter_class=HelpFormatter,
        description="Start the interactive designer: a local web page (a Bokeh server bound "
        "to 127.0.0.1, refusing other hosts) whose controls set the family, shape, cutoff "
        "and realisation while the amplitude, phase, impulse and step responses, the figures "
        "and the estimate on a signal redraw; it tunes automatically and exports JSON, C "
        "and Python. Prints the URL and opens the browser; Ctrl-C stops it. Needs the "
        f"designer extra ({DESIGNER_HINT}).")
    d.add_argument("input", nargs="?",
                   help="CSV (with header) or NPY shown as the uploaded signal; omitted: the "
                   "shipped example")
    d.add_argument("--port", type=_port, default=None,
                   help="port to listen on (default: a free port)")
    d.add_argument("--no-browser", action="store_true", help="do not open the browser")
    d.set_defaults(func=cmd_designer)
