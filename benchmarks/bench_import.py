"""Import time of ``import orthodiff`` and of ``orthodiff --help`` (run by hand, never in CI).

Each measurement starts a fresh interpreter; the runs of the trees compared are interleaved so
that the machine's load affects them alike, and the minimum and the median are reported.
Besides the wall time of the import, the sum of orthodiff's own modules in
``python -X importtime`` (self time, median per module) is given: it does not depend on how
long numpy and scipy take to load on the day.

    python benchmarks/bench_import.py                      # this checkout's src/
    python benchmarks/bench_import.py --against OLD/src    # side by side with another tree
"""

from __future__ import annotations

import argparse
import collections
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parents[1] / "src"

IMPORT = "import time; t = time.perf_counter(); import orthodiff; print(time.perf_counter() - t)"
HELP = "from orthodiff.cli import main; main(['--help'])"


def _env(src: Path) -> dict:
    return dict(os.environ, PYTHONPATH=str(src))


def _own_modules(src: Path) -> float:
    """Sum over orthodiff's modules of their self import time (s), from -X importtime."""
    err = subprocess.run([sys.executable, "-X", "importtime", "-c", "import orthodiff"],
                         env=_env(src), capture_output=True, text=True, check=True).stderr
    total = 0
    for line in err.splitlines():
        parts = line.split("|")
        if len(parts) == 3 and parts[2].strip().startswith("orthodiff"):
            total += int(parts[0].split(":")[1])
    return total * 1e-6


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--against", type=Path, help="another tree's src/ to compare with")
    p.add_argument("--runs", type=int, default=30)
    a = p.parse_args(argv)
    trees = {"this": HERE}
    if a.against is not None:
        trees = {"against": a.against.resolve(), **trees}
    res = {k: collections.defaultdict(list) for k in trees}
    for _ in range(a.runs):
        for name, src in trees.items():
            out = subprocess.run([sys.executable, "-c", IMPORT], env=_env(src),
                                 capture_output=True, text=True, check=True).stdout
            res[name]["import orthodiff"].append(float(out))
            t = time.perf_counter()
            subprocess.run([sys.executable, "-c", HELP], env=_env(src), capture_output=True,
                           check=True)
            res[name]["orthodiff --help"].append(time.perf_counter() - t)
            res[name]["own modules (importtime)"].append(_own_modules(src))
    print(f"{'tree':10s} {'what':28s} {'min ms':>8s} {'median ms':>10s}")
    for name, rows in res.items():
        for what, v in rows.items():
            print(f"{name:10s} {what:28s} {1e3 * min(v):8.1f} {1e3 * statistics.median(v):10.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
