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
