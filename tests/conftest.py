import os
import sys

from hypothesis import settings

# Matplotlib (plotting doctests, README blocks, plotting tests) never opens a window.
os.environ["MPLBACKEND"] = "Agg"
if "matplotlib" in sys.modules:  # imported before this file (by a plugin): switch it too
    sys.modules["matplotlib"].use("Agg")

settings.register_profile("ci", max_examples=25, deadline=None, derandomize=True)
settings.register_profile("dev", max_examples=10, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


def pytest_configure(config):
    config.addinivalue_line("markers", "needs_gcc: compiles C with gcc (skipped without gcc, "
                            "a failure when ORTHODIFF_CI is set)")


def pytest_runtest_setup(item):
    if item.get_closest_marker("needs_gcc") is not None:
        from needs import gcc

        gcc()
