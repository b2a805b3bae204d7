"""What every command's ``--help`` shares: the formatter that states the defaults, the version
string of ``orthodiff --version`` and the install hint of the optional extras.

Nothing here imports numerical code: building the parser stays cheap.
"""

from __future__ import annotations

import argparse

__all__ = ["PLOT_HINT", "HelpFormatter", "matplotlib_missing", "version"]

#: How to get ``--plot`` working (the ``plot`` extra installs matplotlib).
PLOT_HINT = 'pip install "orthodiff[plot]"'


class HelpFormatter(argparse.HelpFormatter):
    """Appends ``(default: X)`` to every option whose
    default is a value (not None, not a flag's False) and whose help does not state it.

    Examples
    --------
    >>> p = argparse.ArgumentParser(prog="x", formatter_class=HelpFormatter)
    >>> _ = p.add_argument("--n", type=int, default=3, help="how many")
    >>> _ = p.add_argument("--flag", action="store_true", help="a switch")
    >>> " ".join(p.format_help().split()).count("(default: 3)")
    1
    >>> "default: False" in p.format_help()
    False
    """

    def _get_help_string(self, action):
        text = action.help or ""
        d = action.default
        shown = d is not None and d is not argparse.SUPPRESS and not isinstance(d, bool)
        if shown and "%(default)" not in text and (
                action.option_strings or action.nargs in (argparse.OPTIONAL,
                                                          argparse.ZERO_OR_MORE)):
            text += " (default: %(default)s)"
        return text


def version() -> str:
    """The installed distribution's version (``importlib.metadata``), else
    ``orthodiff.__version__`` (a source checkout on ``sys.path``).

    Examples
    --------
    >>> import orthodiff
    >>> version() == orthodiff.__version__
    True
    """
    from importlib import metadata

    try:
        return metadata.version("orthodiff")
    except metadata.PackageNotFoundError:  # pragma: no cover - depends on the installation
        from .. import __version__

        return __version__


def matplotlib_missing() -> str | None:
    """None if matplotlib can be imported, else the one-line message with the install hint.

    Examples
    --------
    >>> matplotlib_missing() is None   # the test environment has matplotlib
    True
    """
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return f"--plot needs matplotlib, which is not installed: {PLOT_HINT}"
    return None
