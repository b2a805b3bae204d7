"""Optional requirements of the tests: gcc and the modules of the ``test`` extra.

Outside CI a missing requirement skips the test that needs it (a contributor without gcc can
still run the rest).  In CI (``ORTHODIFF_CI`` set to anything but ``""``/``"0"``; ``.ci/run``
exports it) every test must run, so a missing requirement fails the test instead of hiding it.
Mark gcc tests with ``@pytest.mark.needs_gcc`` (tests/conftest.py checks it); import optional
modules with :func:`module`; the browser tests take chromium and chromedriver from
:func:`browser`.
"""

from __future__ import annotations

import importlib
import os
import shutil

import pytest

IN_CI = os.environ.get("ORTHODIFF_CI", "") not in ("", "0")
GCC = shutil.which("gcc")


def missing(what: str, how: str):
    """Skip (locally) or fail (in CI) because ``what`` is not available."""
    msg = f"{what} is not available ({how})"
    if IN_CI:
        pytest.fail(f"{msg}; ORTHODIFF_CI is set, so every test must run", pytrace=False)
    pytest.skip(msg, allow_module_level=True)


def module(name: str):
    """Import ``name`` (an optional module of the ``test`` extra) or skip/fail."""
    try:
        return importlib.import_module(name)
    except ModuleNotFoundError:
        missing(f"module {name!r}", "pip install '.[test]'")


def gcc() -> str:
    """The path of gcc, or skip/fail."""
    if GCC is None:
        missing("gcc", "install a C99 compiler named gcc")
    return GCC


#: Executable names of the browser the browser tests drive (Debian's ``chromium`` first).
CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "chrome")


def browser() -> tuple[str, str]:
    """``(chromium, chromedriver)``: the paths of a Chromium and its WebDriver, or skip/fail.

    Selenium (a module of the ``test`` extra) is required too.  The browser cannot be pip
    installed; ``.ci/run`` installs Debian's packages when they are missing.
    """
    module("selenium")
    chrome = next((p for p in map(shutil.which, CHROMIUM_NAMES) if p), None)
    driver = shutil.which("chromedriver")
    if chrome is None or driver is None:
        absent = " and ".join(n for n, p in (("chromium", chrome), ("chromedriver", driver))
                              if p is None)
        missing(absent, "apt-get install chromium chromium-driver")
    return chrome, driver


def default_sigint() -> None:
    """``preexec_fn`` of a child that a test stops with Ctrl-C (SIGINT): the default handler.

    A pytest started in the background (``cmd &`` in a shell without job control, as a CI
    script may do) ignores SIGINT, and an ignored SIGINT is inherited through exec: Python
    then installs no KeyboardInterrupt handler in the child, which never stops."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)
