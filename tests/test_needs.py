"""Optional requirements skip locally and fail in CI (tests/needs.py, .ci/run)."""

from __future__ import annotations

import re
from pathlib import Path

import needs
import pytest

HERE = Path(__file__).parent


@pytest.mark.parametrize("in_ci, outcome", [(True, pytest.fail.Exception),
                                             (False, pytest.skip.Exception)])
def test_a_missing_module_fails_in_ci_and_skips_elsewhere(monkeypatch, in_ci, outcome):
    monkeypatch.setattr(needs, "IN_CI", in_ci)
    with pytest.raises(outcome, match="module 'no_such_module_od15'"):
        needs.module("no_such_module_od15")


@pytest.mark.parametrize("in_ci, outcome", [(True, pytest.fail.Exception),
                                             (False, pytest.skip.Exception)])
def test_a_missing_gcc_fails_in_ci_and_skips_elsewhere(monkeypatch, in_ci, outcome):
    monkeypatch.setattr(needs, "IN_CI", in_ci)
    monkeypatch.setattr(needs, "GCC", None)
    with pytest.raises(outcome, match="gcc is not available"):
        needs.gcc()


@pytest.mark.parametrize("in_ci, outcome", [(True, pytest.fail.Exception),
                                             (False, pytest.skip.Exception)])
def test_a_missing_browser_fails_in_ci_and_skips_elsewhere(monkeypatch, in_ci, outcome):
    monkeypatch.setattr(needs, "IN_CI", in_ci)
    monkeypatch.setattr(needs.shutil, "which", lambda name: None)
    with pytest.raises(outcome, match="chromium and chromedriver is not available"):
        needs.browser()


def test_present_requirements_pass_through():
    assert needs.module("math").sqrt(4.0) == 2.0


def test_ci_script_sets_the_variable_before_the_tests():
    lines = (HERE.parent / ".ci" / "run").read_text().splitlines()
    exported = lines.index("export ORTHODIFF_CI=1")
    assert any(ln.strip() == "python -m pytest" for ln in lines[exported:])


def test_no_test_skips_on_a_requirement_behind_needs_back():
    """Every gcc / optional-module gate goes through tests/needs.py (so CI can fail it)."""
    bad = []
    for path in sorted(HERE.glob("test_*.py")):
        text = path.read_text()
        for pattern in (r"importorskip\(", r"skipif\([^)]*gcc", r"which\(\"gcc\"\)"):
            if re.search(pattern, text):
                bad.append(f"{path.name}: {pattern}")
    assert bad == []
