"""Scale (issue 12): every measurement of long records, many channels, files larger than
memory, the distributed engine, the tuner's cost and the vectorised batch paths, in one run.

Run by hand (minutes; the dask extra is needed for the distributed rows):

    python benchmarks/bench_scale.py            # everything, up to 1e8 samples
    python benchmarks/bench_scale.py --quick    # small sizes only (a smoke run)
    python benchmarks/bench_scale.py --only apply,tuning

Sections, each a script of its own that can also be run alone:

- ``apply``    (bench_scale_apply.py): throughput and peak memory of ``f.apply`` for 1e5-1e8
  samples and 1-1000 channels, numpy against dask (threaded and a 2-worker LocalCluster);
- ``files``    (bench_out_of_core.py): ``orthodiff differentiate`` out of core on NPY, Parquet
  and CSV files (peak RSS of the process), and many records with 1 and 2 workers;
- ``tuning``   (bench_tuning_scale.py): ``od.autotune`` on 2e3-1e6 samples with the spectral
  evaluation against the time-domain tuner, and their kappa_P agreement;
- ``fast``     (bench_fast_paths.py): the recursive, state-variable and estimator-update paths
  before and after vectorisation.

Every section returns rows (dicts); this script prints each as a table.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import time
from pathlib import Path

SECTIONS = {
    "apply": "bench_scale_apply",
    "files": "bench_out_of_core",
    "tuning": "bench_tuning_scale",
    "fast": "bench_fast_paths",
}


def table(rows: list[dict]) -> str:
    """The rows as a plain-text table (columns in order of first appearance)."""
    cols: list[str] = []
    for r in rows:
        cols += [k for k in r if k not in cols]

    def fmt(v):
        if isinstance(v, float):
            return f"{v:.4g}"
        return "" if v is None else str(v)

    cells = [[fmt(r.get(c)) for c in cols] for r in rows]
    widths = [max([len(c)] + [len(row[i]) for row in cells]) for i, c in enumerate(cols)]
    lines = ["  ".join(c.ljust(w) for c, w in zip(cols, widths))]
    lines.append("  ".join("-" * w for w in widths))
    lines += ["  ".join(v.ljust(w) for v, w in zip(row, widths)) for row in cells]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small sizes only")
    ap.add_argument("--only", default=",".join(SECTIONS),
                    help=f"comma-separated sections of {', '.join(SECTIONS)}")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    wanted = [s.strip() for s in args.only.split(",") if s.strip()]
    unknown = [s for s in wanted if s not in SECTIONS]
    if unknown:
        ap.error(f"unknown section(s) {unknown}; choose from {sorted(SECTIONS)}")
    for name in wanted:
        mod = importlib.import_module(SECTIONS[name])
        t0 = time.perf_counter()
        rows = mod.run(quick=args.quick)
        print(f"\n## {name} ({SECTIONS[name]}.py, {time.perf_counter() - t0:.0f} s)\n")
        print(table(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
