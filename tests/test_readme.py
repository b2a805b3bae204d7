"""Every Python block of README.md runs, on its own, and shows no deprecated usage.

The rules, which make the README honest for a reader who copies one block:

- every fenced block opened by a line that is exactly ```` ```python ```` is extracted and run;
  the other blocks (``sh``, the architecture drawing) are not Python and are left alone;
- each block runs on its own, in a fresh namespace, so it must import and define everything it
  uses (no names left over from an earlier block);
- it runs in a temporary working directory (nothing is written into the checkout) with
  matplotlib's non-interactive Agg backend (``tests/conftest.py``);
- a DeprecationWarning, PendingDeprecationWarning or FutureWarning fails the block (the README
  never shows deprecated usage), and so does any other warning whose class name the block does
  not mention in its text (a block warns only where it says so);
- a failure names the block's line in README.md, and the traceback's line numbers are README
  line numbers;
- a block may be skipped only when the line before its opening fence is an HTML comment
  ``<!-- not-run: reason -->`` with a reason (none is, today).
"""

import re
import traceback
import warnings
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
NOT_RUN = re.compile(r"<!--\s*not-run:\s*(?P<reason>.*?)\s*-->")
FORBIDDEN = (DeprecationWarning, PendingDeprecationWarning, FutureWarning)


def python_blocks(text):
    """``(line, source, not_run_reason)`` of every ```python block; ``line`` is the 1-based
    README line of the block's first code line."""
    lines = text.splitlines()
    blocks = []
    i = 0
    while i < len(lines):
        if lines[i].strip() == "```python":
            start = i + 1
            end = start
            while end < len(lines) and lines[end].strip() != "```":
                end += 1
            if end == len(lines):
                raise ValueError(f"README.md line {i + 1}: ```python block is never closed")
            before = next((ln for ln in reversed(lines[:i]) if ln.strip()), "")
            m = NOT_RUN.fullmatch(before.strip())
            blocks.append((start + 1, "\n".join(lines[start:end]) + "\n",
                           m.group("reason") if m else None))
            i = end
        i += 1
    return blocks


BLOCKS = python_blocks(README.read_text(encoding="utf-8"))


def test_the_readme_has_python_blocks():
    # The three sections with Python today: "In Python", "Spectra, ...", "Automatic tuning".
    assert len(BLOCKS) >= 3
    for line, source, reason in BLOCKS:
        assert source.strip(), f"README.md line {line}: empty ```python block"
        assert reason is None or reason, f"README.md line {line}: not-run needs a reason"


def test_the_extraction_keeps_line_numbers():
    text = "x\n<!-- not-run: slow -->\n```python\na = 1\nb = 2\n```\n```sh\nls\n```\n" \
           "```python\nc = 3\n```\n"
    assert python_blocks(text) == [(4, "a = 1\nb = 2\n", "slow"), (11, "c = 3\n", None)]


def _run(line, source):
    # Pad so that the compiled code's line numbers are README line numbers.
    code = compile("\n" * (line - 1) + source, str(README), "exec")
    namespace = {"__name__": "__readme__"}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            exec(code, namespace)
        except Exception:
            pytest.fail(f"README.md block at line {line} failed:\n{traceback.format_exc()}",
                        pytrace=False)
        finally:
            try:
                import matplotlib.pyplot as plt
            except ModuleNotFoundError:
                pass
            else:
                plt.close("all")
    bad = [w for w in caught
           if issubclass(w.category, FORBIDDEN) or w.category.__name__ not in source]
    if bad:
        shown = "\n".join(f"  {w.filename}:{w.lineno}: {w.category.__name__}: {w.message}"
                          for w in bad)
        pytest.fail(f"README.md block at line {line} warns (deprecated usage, or a warning "
                    f"the block does not mention):\n{shown}", pytrace=False)


@pytest.mark.parametrize(("line", "source", "reason"), BLOCKS,
                         ids=[f"README.md:{b[0]}" for b in BLOCKS])
def test_readme_block_runs_on_its_own(line, source, reason, tmp_path, monkeypatch):
    if reason is not None:
        pytest.skip(f"README.md line {line}: not-run: {reason}")
    monkeypatch.chdir(tmp_path)
    _run(line, source)


def test_a_failing_block_names_its_readme_line():
    with pytest.raises(pytest.fail.Exception, match=r"(?s)line 7 failed.*line 8.*NameError"):
        _run(7, "a = 1\nb = undefined_name\n")


def test_deprecated_usage_fails_a_block():
    src = "import warnings\nwarnings.warn('old', DeprecationWarning)\n"
    with pytest.raises(pytest.fail.Exception, match=r"(?s)line 3 warns.*:4: DeprecationWarning"):
        _run(3, src)


def test_an_unmentioned_warning_fails_a_block():
    with pytest.raises(pytest.fail.Exception, match="RuntimeWarning: divide by zero"):
        _run(1, "import numpy as np\nnp.log(np.zeros(1))\n")
    _run(1, "import warnings\nwarnings.warn('x', UserWarning)  # a UserWarning, as said\n")
