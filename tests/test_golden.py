"""The JSON and C output of every realisation and a few designs is byte-identical to the frozen
files in ``tests/golden/`` (regenerate with ``python tests/golden_cases.py`` only for a
deliberate change, explained in the commit)."""

import pytest
from golden_cases import GOLDEN, cases, render

CASES = cases()


@pytest.mark.parametrize("name", sorted(CASES))
def test_output_is_byte_identical(name):
    files = render(name, CASES[name])
    assert files, name
    for fname, text in files.items():
        assert (GOLDEN / fname).read_text() == text, fname


@pytest.mark.parametrize("name", sorted(CASES))
def test_json_reads_back_to_the_same_text(name):
    import orthodiff as od

    text = CASES[name].to_json()
    assert od.from_json(text).to_json() == text
