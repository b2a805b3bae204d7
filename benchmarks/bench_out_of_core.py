"""Throughput and peak memory of ``orthodiff differentiate`` on files read in pieces (NPY,
Parquet, CSV, 1e5..1e8 samples), and of ``orthodiff bearing monitor`` over many records with
1 and 2 worker processes.

Each measurement runs the command line in a fresh process (``python -m orthodiff ...``) under
a small wrapper that reports the child's peak resident memory
(``resource.getrusage(RUSAGE_CHILDREN).ru_maxrss``); the input is one float64 signal column
with ``--ts`` (a file of n samples holds 8 n bytes of data), the output an NPY file of time,
signal and estimate (24 n bytes).  The files are generated in a temporary directory, in
pieces, and removed.

    PYTHONPATH=src python benchmarks/bench_out_of_core.py           # up to 1e8 samples
    PYTHONPATH=src python benchmarks/bench_out_of_core.py --quick   # up to 1e6

``run(quick)`` returns the rows (dicts) for ``benchmarks/bench_scale.py``.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

PIECE = 1 << 20
CHUNK = 1 << 18  # the default --chunk-rows
WRAPPER = ("import resource, subprocess, sys; r = subprocess.run(sys.argv[1:]); "
           "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss); sys.exit(r.returncode)")
DESIGN = ["--cutoff", "300", "--ts", "1e-4"]


def _signal(a: int, b: int) -> np.ndarray:
    k = np.arange(a, b)
    return np.sin(2e-3 * k) + 1e-3 * np.cos(0.7 * k)


def make_file(path: str, n: int, kind: str) -> None:
    """A one-column file of ``n`` samples, written in pieces (bounded memory)."""
    if kind == "npy":
        out = np.lib.format.open_memmap(path, mode="w+", dtype=np.float64, shape=(n,))
        for a in range(0, n, PIECE):
            out[a:a + PIECE] = _signal(a, min(n, a + PIECE))
        out.flush()
        del out
    elif kind == "parquet":
        import pyarrow as pa
        import pyarrow.parquet as pq

        with pq.ParquetWriter(path, pa.schema([("y", pa.float64())])) as w:
            for a in range(0, n, PIECE):
                w.write_table(pa.table({"y": _signal(a, min(n, a + PIECE))}))
    else:
        with open(path, "w") as fh:
            fh.write("y\n")
            for a in range(0, n, PIECE):
                fh.write("\n".join(map(repr, _signal(a, min(n, a + PIECE)).tolist())) + "\n")


def measure(argv: list[str]) -> tuple[float, float]:
    """(seconds, peak RSS in MB) of ``python -m orthodiff argv`` in a fresh process."""
    env = dict(os.environ)
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-c", WRAPPER, sys.executable, "-m", "orthodiff",
                        *argv], capture_output=True, text=True, env=env)
    dt = time.perf_counter() - t0
    if r.returncode not in (0, 3):
        raise RuntimeError(f"orthodiff {' '.join(argv)} failed: {r.stderr.strip()[-500:]}")
    kb = int(r.stdout.strip().splitlines()[-1])
    return dt, kb / 1024


def bench_files(tmp: str, quick: bool) -> list[dict]:
    sizes = {"npy": [10**5, 10**6, 10**7, 10**8], "parquet": [10**5, 10**6, 10**7, 10**8],
             "csv": [10**5, 10**6, 10**7]}
    if quick:
        sizes = {k: [10**5, 10**6] for k in sizes}
    rows = []
    for kind, ns in sizes.items():
        for n in ns:
            src = os.path.join(tmp, f"in.{kind}")
            out = os.path.join(tmp, "out.npy")
            make_file(src, n, kind)
            mb = os.path.getsize(src) / 2**20
            for mode in (["--chunk-rows", str(CHUNK)], ["--in-memory"]):
                if mode[0] == "--in-memory" and n > 10**7:
                    continue  # 1e8 in memory: > 2.4 GB, the case streaming is for
                dt, rss = measure(["differentiate", src, *DESIGN, "-o", out, "--force",
                                   "--no-progress", *mode])
                rows.append({"section": "files", "format": kind, "samples": n,
                             "file_mb": round(mb, 1),
                             "mode": "streamed" if mode[0] == "--chunk-rows" else "in memory",
                             "seconds": round(dt, 2), "msamples_per_s": round(n / dt / 1e6, 2),
                             "peak_rss_mb": round(rss, 1)})
                print(_line(rows[-1]), file=sys.stderr, flush=True)
            os.remove(src)
            if os.path.exists(out):
                os.remove(out)
    return rows


def bench_records(tmp: str, quick: bool) -> list[dict]:
    from orthodiff.detection import BearingSimulator, fit_bearing_model
    from orthodiff.detection.readers import write_parquet

    sim = BearingSimulator()
    m = fit_bearing_model(sim.simulate(0.25, seed=0).channel(), sim.ts, rpm=sim.rpm)
    m = m.calibrate(sim.simulate(1.0, seed=1).channel())
    model = os.path.join(tmp, "model.json")
    with open(model, "w") as fh:
        fh.write(m.to_json())
    count, seconds = (4, 5.0) if quick else (16, 20.0)
    paths = []
    for i in range(count):
        p = os.path.join(tmp, f"rec{i}.parquet")
        write_parquet(p, sim.simulate(seconds, fault=None if i % 2 else "ball", seed=10 + i))
        paths.append(p)
    rows = []
    for workers in (None, 1, 2):
        argv = ["bearing", "monitor", *paths, "--model", model, "--table",
                os.path.join(tmp, "t.csv"), "--force"]
        if workers is not None:
            argv += ["--workers", str(workers)]
        dt, rss = measure(argv)
        samples = count * int(round(seconds / sim.ts))
        rows.append({"section": "records", "records": count, "samples": samples,
                     "workers": "none (sequential)" if workers is None else workers,
                     "seconds": round(dt, 2), "msamples_per_s": round(samples / dt / 1e6, 2),
                     "peak_rss_mb": round(rss, 1)})
        print(_line(rows[-1]), file=sys.stderr, flush=True)
    return rows


def _line(row: dict) -> str:
    return "  ".join(f"{k}={v}" for k, v in row.items())


def run(quick: bool) -> list[dict]:
    """The measurements as rows (dicts): ``section`` "files" (format, samples, mode,
    seconds, Msamples/s, peak RSS) and "records" (records, workers, seconds, peak RSS)."""
    tmp = tempfile.mkdtemp(prefix="orthodiff-bench-ooc-")
    try:
        return bench_files(tmp, quick) + bench_records(tmp, quick)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="up to 1e6 samples, 4 records")
    rows = run(p.parse_args().quick)
    print("\nfiles: orthodiff differentiate FILE --ts 1e-4 --cutoff 300 -o out.npy")
    print(f"{'format':8} {'samples':>10} {'file MB':>8} {'mode':>10} {'s':>8} "
          f"{'Msamples/s':>11} {'peak RSS MB':>12}")
    for r in rows:
        if r["section"] == "files":
            print(f"{r['format']:8} {r['samples']:>10.0e} {r['file_mb']:>8} {r['mode']:>10} "
                  f"{r['seconds']:>8} {r['msamples_per_s']:>11} {r['peak_rss_mb']:>12}")
    print("\nrecords: orthodiff bearing monitor REC... --table t.csv [--workers N]")
    print(f"{'records':>8} {'samples':>10} {'workers':>18} {'s':>8} {'Msamples/s':>11} "
          f"{'peak RSS MB':>12}")
    for r in rows:
        if r["section"] == "records":
            print(f"{r['records']:>8} {r['samples']:>10.0e} {r['workers']!s:>18} "
                  f"{r['seconds']:>8} {r['msamples_per_s']:>11} {r['peak_rss_mb']:>12}")


if __name__ == "__main__":
    main()
