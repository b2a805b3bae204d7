"""The runnable examples in the core docstrings are kept true."""

import doctest
import importlib

import pytest

MODULES = [
    "orthodiff",
    "orthodiff.api",
    "orthodiff.examples",
    "orthodiff.families.base",
    "orthodiff.families.jacobi",
    "orthodiff.families.laguerre",
    "orthodiff.families.hermite",
    "orthodiff.discrete.fir",
    "orthodiff.discrete.recursive",
    "orthodiff.discrete.iir",
    "orthodiff.discrete.svf",
    "orthodiff.discrete.analysis",
    "orthodiff.spectra",
    "orthodiff.streaming",
    "orthodiff.export",
    "orthodiff.autotuning",
    "orthodiff.adaptive",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    mod = importlib.import_module(name)
    res = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert res.failed == 0
