"""Every runnable example in the package's docstrings is kept true.

The modules are not listed by hand: :func:`pkgutil.walk_packages` walks the installed package
``orthodiff`` and every module it finds gets one test that runs all the examples of its
docstrings (``ELLIPSIS | NORMALIZE_WHITESPACE``).  A new module is therefore tested the moment
it exists.

The only reason to skip a module is an optional extra that is not installed (matplotlib for
``orthodiff.plotting``, pyarrow for the Parquet reader): the test is skipped, with the missing
module as reason, when importing the module or running one of its examples raises
:class:`ModuleNotFoundError` for one of :data:`OPTIONAL_EXTRAS` (directly or as the cause of
the library's ImportError with an install hint).  Any other error, and every
other failing example, fails the test.  The test extras install all of them, so in CI nothing
is skipped.  Matplotlib runs on its non-interactive Agg backend (``tests/conftest.py``).
"""

import doctest
import importlib
import pkgutil
import sys
import warnings

import needs
import pytest

import orthodiff

OPTIONFLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE

#: Top-level modules of the optional extras, and the extra that installs each.
OPTIONAL_EXTRAS = {"matplotlib": "plot", "pyarrow": "parquet", "bokeh": "designer"}

#: Modules that exist and hold examples today: the walk must find them, and their examples
#: must run, so an empty walk or a finder that sees nothing cannot pass.
KNOWN_WITH_EXAMPLES = [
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
    "orthodiff.export",
    "orthodiff.adaptive",
    "orthodiff.plotting",
    "orthodiff.detection.collision",
    "orthodiff.detection.notch",
    "orthodiff.estimation.estimators",
    "orthodiff.estimation.regression",
]

_WALK_ERRORS = []


def discover():
    """Names of the package and of every module below it, in walk order.

    A subpackage whose import fails is still listed (``onerror`` records it instead of the
    walk silently dropping it), so its test fails or is skipped with the real reason.
    """
    names = ["orthodiff"]
    for info in pkgutil.walk_packages(orthodiff.__path__, "orthodiff.",
                                      onerror=_WALK_ERRORS.append):
        names.append(info.name)
    return list(dict.fromkeys(names + _WALK_ERRORS))


MODULES = discover()


def _missing_extra(exc):
    """The optional extra whose absence raised ``exc``, or None for any other error.

    The library re-raises a missing extra as an ImportError with an install hint ``from`` the
    original :class:`ModuleNotFoundError`, so the cause chain is followed.
    """
    while exc is not None:
        if isinstance(exc, ModuleNotFoundError) and exc.name:
            top = exc.name.partition(".")[0]
            if top in OPTIONAL_EXTRAS:
                return top
        exc = exc.__cause__
    return None


def _skip_for(top, where):
    needs.missing(f"module {top!r} (for {where})",
                  f"pip install 'orthodiff[{OPTIONAL_EXTRAS[top]}]'")


class _Runner(doctest.DocTestRunner):
    """A doctest runner that remembers which optional extras the examples missed."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.missing = set()
        self.other_failures = 0
        self._missed_here = False  # an earlier example of this docstring missed an extra

    def run(self, test, *args, **kwargs):
        self._missed_here = False
        return super().run(test, *args, **kwargs)

    def report_failure(self, out, test, example, got):
        if not self._missed_here:  # else a consequence of the missing extra
            self.other_failures += 1
        super().report_failure(out, test, example, got)

    def report_unexpected_exception(self, out, test, example, exc_info):
        top = _missing_extra(exc_info[1])
        if top is not None:
            self.missing.add(top)
            self._missed_here = True
        elif not self._missed_here:  # else a consequence (a name never defined, ...)
            self.other_failures += 1
        super().report_unexpected_exception(out, test, example, exc_info)


def run_doctests(name):
    """Import module ``name`` and run its examples; returns (examples found, runner, report)."""
    try:
        mod = importlib.import_module(name)
    except ModuleNotFoundError as exc:
        top = _missing_extra(exc)
        if top is None:
            raise
        _skip_for(top, f"importing {name}")
    tests = doctest.DocTestFinder().find(mod)
    runner = _Runner(optionflags=OPTIONFLAGS)
    report = []
    for test in tests:
        runner.run(test, out=report.append)
    if "matplotlib.pyplot" in sys.modules:
        sys.modules["matplotlib.pyplot"].close("all")
    return sum(len(t.examples) for t in tests), runner, "".join(report)


#: Deprecated modules whose import warns by design.
DEPRECATED_MODULES = {"orthodiff.autotuning"}


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    """Every example passes, and none uses a deprecated name without saying so (an example
    that shows a deprecated alias records its warning with ``warnings.catch_warnings``)."""
    if name in DEPRECATED_MODULES:  # its import warns (also when another test imported it)
        with pytest.warns(DeprecationWarning, match=f"{name} is deprecated"):
            importlib.reload(importlib.import_module(name))
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        found, runner, report = run_doctests(name)
    if runner.missing and runner.other_failures == 0:
        _skip_for(sorted(runner.missing)[0], f"an example of {name}")
    assert runner.failures == 0, f"{runner.failures} failing example(s) in {name}:\n{report}"
    if found:
        assert runner.tries > 0, f"{name} has {found} examples but none ran"


def test_discovery_finds_the_core_modules():
    assert len(MODULES) == len(set(MODULES))
    missing = [m for m in KNOWN_WITH_EXAMPLES if m not in MODULES]
    assert not missing, f"the walk did not find {missing}"
    # Subpackages are walked into, not only listed.
    assert {"orthodiff.detection.threshold", "orthodiff.estimation.extensions",
            "orthodiff.discrete.base", "orthodiff.cli"} <= set(MODULES)


@pytest.mark.parametrize("name", KNOWN_WITH_EXAMPLES)
def test_known_modules_keep_their_examples(name):
    """The finder sees examples where there are some (their run is tested above)."""
    tests = doctest.DocTestFinder().find(importlib.import_module(name))
    assert sum(len(t.examples) for t in tests) > 0, f"{name} lost its examples"
