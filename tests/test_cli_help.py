"""The command line's own surface (issue 10, items 14 and 21): ``--version``, ``python -m
orthodiff``, every command's help (a description, the defaults, when ``--cutoff`` is required),
``--plot`` without matplotlib, and the progress bar of long work (only on a terminal's stderr,
never on stdout or in ``--json`` output)."""

from __future__ import annotations

import argparse
import io
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import orthodiff
from orthodiff.cli import build_parser, main

SRC = str(Path(orthodiff.__file__).resolve().parents[1])


def _env(**extra):
    env = dict(os.environ)
    env["PYTHONPATH"] = SRC + os.pathsep + env.get("PYTHONPATH", "")
    env.update(extra)
    return env


def _run(*args, code=None, **kw):
    """Run ``python -m orthodiff ARGS`` (or ``python -c CODE ARGS``) with this checkout."""
    cmd = [sys.executable] + (["-c", code] if code else ["-m", "orthodiff"]) + list(args)
    return subprocess.run(cmd, capture_output=True, text=True, env=_env(), timeout=120, **kw)


def _parsers(parser=None, prefix=()):
    """(command path, parser) of every subcommand, nested ones (``bearing fit``) included."""
    parser = parser or build_parser()
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield prefix + (name,), sub
                yield from _parsers(sub, prefix + (name,))


COMMANDS = [" ".join(path) for path, _ in _parsers()]


# ----------------------------------------------------------------------------- version, -m


def test_version_is_the_package_version(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"orthodiff {orthodiff.__version__}"


def test_python_m_orthodiff_is_the_command():
    r = _run("--version")
    assert r.returncode == 0 and r.stdout.strip() == f"orthodiff {orthodiff.__version__}"
    r = _run("design", "--ts", "2e-4", "--cutoff", "2010.6", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["window"] == 19


# ----------------------------------------------------------------------------- help texts


def test_the_commands_are_all_found():
    assert {"differentiate", "design", "response", "identify", "tune", "collision",
            "bearing fit", "bearing monitor"} <= set(COMMANDS)


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_has_a_description(command):
    parser = dict((" ".join(p), s) for p, s in _parsers())[command]
    assert parser.description and len(parser.description.split()) >= 8
    # the description is shown by --help, not only stored
    assert " ".join(parser.description.split()[:5]) in " ".join(parser.format_help().split())


@pytest.mark.parametrize("command", COMMANDS)
def test_every_default_value_is_shown_in_the_help(command):
    parser = dict((" ".join(p), s) for p, s in _parsers())[command]
    text = " ".join(parser.format_help().split())
    shown = 0
    for action in parser._actions:
        d = action.default
        if (not action.option_strings or action.help == argparse.SUPPRESS or d is None
                or d is argparse.SUPPRESS or isinstance(d, bool)):
            continue
        assert f"(default: {d})" in text, f"{command} {action.option_strings[0]}: default {d!r}"
        shown += 1
    if command in ("tune", "design", "identify", "collision"):
        assert shown >= 2  # these commands have defaults: the test looked at them


@pytest.mark.parametrize("command", ["differentiate", "design", "response"])
def test_the_help_says_when_the_bandwidth_is_required(command):
    parser = dict((" ".join(p), s) for p, s in _parsers())[command]
    text = " ".join(parser.format_help().split())
    assert "One of --cutoff, --cutoff-hz, --T is required" in text
    assert "(required unless --cutoff-hz or --T)" in text


@pytest.mark.parametrize(
    "args, rule",
    [
        (["design", "--ts", "2e-4"], "required by design"),
        (["response"], "required by response"),
        (["differentiate", "{csv}"], "required by differentiate with an INPUT file"),
    ],
)
def test_a_missing_bandwidth_says_it_is_required(tmp_path, capsys, args, rule):
    import numpy as np

    csv = tmp_path / "s.csv"
    t = np.arange(200) * 1e-3
    np.savetxt(csv, np.column_stack([t, np.sin(t)]), delimiter=",", header="t,y", comments="")
    code = main([a.format(csv=csv) for a in args])
    err = capsys.readouterr().err
    assert code == 1 and err.count("\n") == 1
    assert "--cutoff (rad/s), --cutoff-hz or --T" in err and rule in err


# ----------------------------------------------------------------------------- --plot


BLOCK_MATPLOTLIB = (
    "import sys; sys.modules['matplotlib'] = None; "  # 'import matplotlib' raises ImportError
    "from orthodiff.cli import main; sys.exit(main(sys.argv[1:]))"
)


def test_response_plot_without_matplotlib_prints_the_result_and_the_hint(tmp_path):
    png = tmp_path / "r.png"
    r = _run("response", "--cutoff", "300", "--points", "4", "--plot", str(png),
             code=BLOCK_MATPLOTLIB)
    assert r.returncode == 1
    assert "jacobi differentiator" in r.stdout and "group delay" in r.stdout  # the result
    assert r.stderr.count("\n") == 1 and 'pip install "orthodiff[plot]"' in r.stderr
    assert "not written" in r.stderr and not png.exists()
    # --json: the JSON is complete and names no plot
    r = _run("response", "--cutoff", "300", "--points", "4", "--plot", str(png), "--json",
             code=BLOCK_MATPLOTLIB)
    assert r.returncode == 1 and "plot" not in json.loads(r.stdout)
    assert 'pip install "orthodiff[plot]"' in r.stderr and not png.exists()


def test_bearing_monitor_plot_without_matplotlib_still_gives_the_verdict(tmp_path):
    png = tmp_path / "b.png"
    r = _run("bearing", "monitor", "--simulate", "outer-race", "--plot", str(png), "--json",
             code=BLOCK_MATPLOTLIB)
    assert r.returncode == 1
    assert json.loads(r.stdout)["verdict"] == "fault"
    assert 'pip install "orthodiff[plot]"' in r.stderr and not png.exists()


def test_the_blocker_really_blocks_matplotlib():
    # the two tests above are only meaningful if the wrapper hides an installed matplotlib
    r = _run(code="import sys; sys.modules['matplotlib'] = None\n"
                  "try:\n    import matplotlib.figure\nexcept ImportError:\n    sys.exit(3)")
    assert r.returncode == 3


# ----------------------------------------------------------------------------- progress bar


def _with_delay(delay, block=""):
    """A ``python -c`` wrapper running ``orthodiff`` with the progress bar's delay set (the
    real one, 2 s, would make the test slow) and optionally a module made unimportable."""
    hide = f"sys.modules[{block!r}] = None; " if block else ""
    return (f"import sys; {hide}import orthodiff.cli.tune as t; t.PROGRESS_DELAY = {delay}; "
            "from orthodiff.cli import main; sys.exit(main(sys.argv[1:]))")


def _run_with_terminal_stderr(args, code):
    """Run with stderr on a pseudo-terminal and stdout on a pipe: (exit code, stdout, what
    the terminal received)."""
    import fcntl
    import pty
    import struct
    import termios

    master, slave = pty.openpty()
    # a new pseudo-terminal is 0 x 0; tqdm fits its line to the width: give it 24 x 100
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    proc = subprocess.Popen([sys.executable, "-c", code, *args], stdout=subprocess.PIPE,
                            stderr=slave, env=_env())
    os.close(slave)
    chunks = []
    while True:
        try:
            data = os.read(master, 4096)
        except OSError:  # EIO: the child closed the terminal
            break
        if not data:
            break
        chunks.append(data)
    os.close(master)
    out = proc.stdout.read().decode()
    proc.stdout.close()
    return proc.wait(timeout=120), out, b"".join(chunks).decode(errors="replace")


def test_tune_draws_a_progress_bar_on_a_terminal_stderr_only():
    code, out, tty = _run_with_terminal_stderr(["tune", "--family", "hermite"], _with_delay(0))
    assert code == 0
    assert "tuning:" in tty and "evaluations" in tty  # the tqdm bar
    assert out.startswith("autotune: hermite differentiator")
    assert "\r" not in out and "evaluations/s" not in out and "tuning:" not in out


def test_tune_json_stays_pure_json_with_a_terminal_stderr():
    code, out, tty = _run_with_terminal_stderr(["tune", "--family", "hermite", "--json"],
                                               _with_delay(0))
    assert code == 0
    assert json.loads(out)["family"] == "hermite"  # nothing but the JSON on stdout
    assert "\r" not in out and "evaluations" not in out.replace('"evaluations"', "")


class _FakeTerminal(io.StringIO):
    def isatty(self):
        return True


@pytest.fixture
def no_delay(monkeypatch):
    import orthodiff.cli.tune as tune_cli

    monkeypatch.setattr(tune_cli, "PROGRESS_DELAY", 0.0)


def test_tune_shows_no_progress_when_stderr_is_not_a_terminal(capsys, no_delay):
    assert main(["tune", "--family", "hermite"]) == 0
    out, err = capsys.readouterr()
    assert err == "" and out.startswith("autotune: hermite differentiator")


def test_the_real_delay_keeps_short_searches_silent(monkeypatch, capsys):
    # with the shipped 2 s delay a search of a fraction of a second draws nothing
    term = _FakeTerminal()
    monkeypatch.setattr(sys, "stderr", term)
    assert main(["tune", "--family", "hermite"]) == 0
    assert term.getvalue() == "" and capsys.readouterr().out.startswith("autotune:")


def test_tune_without_tqdm_runs_and_says_once_how_to_get_the_bar(monkeypatch, capsys,
                                                                 no_delay):
    monkeypatch.setitem(sys.modules, "tqdm", None)
    term = _FakeTerminal()
    monkeypatch.setattr(sys, "stderr", term)
    assert main(["tune", "--family", "hermite", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["family"] == "hermite"
    text = term.getvalue()
    assert "evaluations" not in text
    assert text.count('pip install "orthodiff[progress]"') == 1 and text.count("\n") == 1


# ----------------------------------------------------------------- library warnings on stderr
#: a design whose 19-tap FIR filter is 23 % off in the pass band: a DesignWarning
UNDER_SAMPLED = ["design", "--ts", "2e-4", "--T", "3.8e-3", "--alpha", "30", "--beta", "3",
                 "--N", "1"]
DESIGN_WARNING = ("orthodiff: warning: the 19-tap FIR realisation of Jacobi(alpha=30.0, "
                  "beta=3.0, N=1, T=0.0038, theta='min-delay') at ts=0.0002 s differs from the "
                  "continuous design by 23% of its peak response in the pass band")


def _warning_lines(err):
    return [line for line in err.splitlines() if line.startswith("orthodiff: warning:")]


# the suite makes orthodiff warnings errors (pyproject); here the CLI must show one
@pytest.mark.filterwarnings("default::orthodiff.OrthodiffWarning")
@pytest.mark.parametrize("json_flag", [[], ["--json"]])
def test_a_library_warning_is_one_line_on_stderr_and_nothing_on_stdout(json_flag, capsys):
    assert main(UNDER_SAMPLED + json_flag) == 0
    out, err = capsys.readouterr()
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(DESIGN_WARNING)
    assert lines[0].endswith("(DesignWarning)")
    assert "Warning" not in out and "orthodiff: warning" not in out
    if json_flag:
        assert json.loads(out)["parameters"]["alpha"] == 30.0  # stdout is the JSON only
    else:
        assert out.startswith("jacobi differentiator (alpha=30.0")


def test_python_m_orthodiff_shows_the_warning_without_file_and_line():
    r = _run(*UNDER_SAMPLED, "--json")
    assert r.returncode == 0, r.stderr
    assert r.stderr.startswith(DESIGN_WARNING) and r.stderr.count("\n") == 1
    assert "runpy" not in r.stderr and ".py:" not in r.stderr
    assert json.loads(r.stdout)["order"] == 1


def test_each_warning_is_shown_once_per_call(tmp_path, capsys):
    import warnings

    import numpy as np

    t = np.arange(2000) * 2e-4
    p = tmp_path / "s.csv"
    np.savetxt(p, np.c_[t, np.sin(50 * t), np.cos(50 * t)], delimiter=",", header="t,x,u",
               comments="")
    # two models: the same under-sampled differentiator warns twice in the library
    argv = ["identify", str(p), "--model", "d1(x) = x + u", "--model", "d1(x) = x + u",
            "--cutoff", "9000", "--alpha", "30", "--beta", "3", "--json"]
    with warnings.catch_warnings():
        warnings.simplefilter("always")  # the caller's filter shows every repetition
        for _ in range(2):  # and a second call shows it again: once per call
            assert main(argv) == 0
            out, err = capsys.readouterr()
            assert len(json.loads(out)["models"]) == 2
            (line,) = _warning_lines(err)
            assert line.startswith("orthodiff: warning: the 18-tap FIR realisation of Jacobi(")
            assert line.endswith("(DesignWarning)")


def test_main_restores_the_callers_warning_state(capsys):
    import warnings

    def mine(*args, **kwargs):  # pragma: no cover - never called
        raise AssertionError

    with warnings.catch_warnings():
        warnings.showwarning = mine
        warnings.simplefilter("error", DeprecationWarning)
        filters = list(warnings.filters)
        for argv in (UNDER_SAMPLED, ["design", "--cutoff", "3"]):  # success and an error
            main(argv)
            assert warnings.showwarning is mine and warnings.filters == filters
        capsys.readouterr()
    # the caller's filters still decide: an ignored category is not shown
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert main(UNDER_SAMPLED) == 0
        assert capsys.readouterr().err == ""
