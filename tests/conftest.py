import os
import sys

from hypothesis import settings

# Matplotlib (plotting doctests, README blocks, plotting tests) never opens a window.
os.environ["MPLBACKEND"] = "Agg"
if "matplotlib" in sys.modules:  # imported before this file (by a plugin): switch it too
    sys.modules["matplotlib"].use("Agg")

# Random examples on every run (no derandomize): a failure prints the seed and the
# @reproduce_failure blob (print_blob) to replay it; the example database keeps it locally.
settings.register_profile("ci", max_examples=25, deadline=None, print_blob=True)
settings.register_profile("dev", max_examples=10, deadline=None, print_blob=True)
# by hand, before a release: HYPOTHESIS_PROFILE=thorough python -m pytest
settings.register_profile("thorough", max_examples=300, deadline=None, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


def pytest_configure(config):
    config.addinivalue_line("markers", "needs_gcc: compiles C with gcc (skipped without gcc, "
                            "a failure when ORTHODIFF_CI is set)")


def pytest_runtest_setup(item):
    if item.get_closest_marker("needs_gcc") is not None:
        from needs import gcc

        gcc()
