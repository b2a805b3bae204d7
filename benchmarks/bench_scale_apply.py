"""Throughput and peak memory of ``f.apply`` at scale: numpy against Dask (threaded scheduler,
two threads) against a Dask ``LocalCluster`` (two worker processes, one thread each), for an
FIR filter of 274 taps, an IIR filter (Laguerre, second-order sections) and the recursive
exact-integer realisation of the same 274-sample window, over 1e5 .. 1e8 samples (the total
over the channels) and 1, 10, 100, 1000 channels.

Run by hand:  PYTHONPATH=$PWD/src /tmp/venv/bin/python benchmarks/bench_scale_apply.py [--quick]

How it measures (so that the columns mean what they say):

- numpy: the input exists before the clock starts; the time is ``f.apply(x)`` (output
  materialised, best of 3 below 1e7 samples); the peak is what the call allocates
  (tracemalloc, in a run apart from the timed ones): the output and the work arrays.
- Dask: the input is generated inside the graph (a cheap ramp, 1-2 ns per sample) and the
  output reduced block by block (``da.nansum``), so nothing of record size is ever held: the
  peak shows the bounded memory (threads: tracemalloc as for numpy; cluster: the workers'
  summed RSS above their idle level, sampled every 50 ms by
  ``distributed.diagnostics.MemorySampler``, so it is coarse for short runs and includes
  memory the workers' allocator keeps).  Blocks are
  about 2**21 samples (16 MB): channels x time ``(min(C, ...), ...)``.  The FIR filter runs
  its blocks in parallel (``map_overlap``); the IIR and recursive filters carry their state
  along time, so they run one chain per block of channels (one channel: one chain, no
  parallelism in time).
- 1e8 samples only where the machine has the memory for the numpy run (input, output and
  work arrays: about 4 GB for the recursive realisation).

``run(quick)`` returns the rows as dicts (for benchmarks/bench_scale.py); ``__main__`` prints
the table.
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

import orthodiff as od

TS = 1e-4
L = 274


def filters() -> dict:
    d = od.Jacobi(alpha=5, beta=5, N=0, T=L * TS)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the quantisation report of the recursion
        rec = d.to_recursive(TS, order=1)
    return {
        "fir": d.discretize(TS, order=1),
        "iir": od.Laguerre(alpha=5, N=0, T=2.8e-3).to_iir(TS, order=1),
        "recursive": rec,
    }


def traced_peak_mb(fn) -> float:
    """Peak of the memory allocated while ``fn()`` runs (tracemalloc: numpy's buffers are
    traced), in MB above the level at the start; run apart from the timing."""
    import tracemalloc

    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        base = tracemalloc.get_traced_memory()[0]
        fn()
        return (tracemalloc.get_traced_memory()[1] - base) / 1e6
    finally:
        tracemalloc.stop()


def _numpy_input(name: str, C: int, n: int) -> np.ndarray:
    ramp = (np.arange(C * n, dtype=np.int64) % 2000 - 1000).reshape(C, n)
    return ramp if name == "recursive" else ramp * 1e-3


def _chunks(C: int, n: int) -> tuple[int, int]:
    block = 2**21
    cc = min(C, max(1, block // n))
    return cc, min(n, max(L, block // cc))


def _dask_input(name: str, C: int, n: int):
    import dask.array as da

    cc, tc = _chunks(C, n)
    ramp = (da.arange(C * n, chunks=cc * tc, dtype=np.int64) % 2000 - 1000).reshape(
        C, n).rechunk((cc, tc))
    return ramp if name == "recursive" else ramp * 1e-3


def _time_numpy(f, name, C, n, repeat):
    x = _numpy_input(name, C, n)
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        f.apply(x)
        best = min(best, time.perf_counter() - t0)
    return best, traced_peak_mb(lambda: f.apply(x))


def _time_dask(f, name, C, n, repeat, client=None):
    import dask.array as da

    def graph():
        return da.nansum(f.apply(_dask_input(name, C, n)))

    best = np.inf
    if client is None:
        for _ in range(repeat):
            total = graph()
            t0 = time.perf_counter()
            total.compute(scheduler="threads", num_workers=2)
            best = min(best, time.perf_counter() - t0)
        return best, traced_peak_mb(
            lambda: graph().compute(scheduler="threads", num_workers=2))
    from distributed.diagnostics import MemorySampler

    ms = MemorySampler()
    base = sum(w["metrics"]["memory"] for w in client.scheduler_info()["workers"].values())
    with ms.sample("run", client=client, interval=0.05):
        for _ in range(repeat):
            total = graph()
            t0 = time.perf_counter()
            client.compute(total, sync=True)
            best = min(best, time.perf_counter() - t0)
    series = ms.to_pandas()["run"]
    return best, (float(series.max()) - base) / 1e6 if len(series) else float("nan")


def _memory_allows(samples: float) -> bool:
    try:
        import psutil  # (installed with dask.distributed)
    except ImportError:  # pragma: no cover
        return False
    return psutil.virtual_memory().available > 60 * samples  # ~ 6 GB for 1e8


def run(quick: bool = False) -> list[dict]:
    """Measure and return one dict per (filter, engine, samples, channels)."""
    sizes = [1e5, 1e6] if quick else [1e5, 1e6, 1e7, 1e8]
    channels = [1, 100] if quick else [1, 10, 100, 1000]
    fs = filters()
    rows = []
    client = cluster = None
    try:
        from dask.distributed import Client, LocalCluster

        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
        engines = ["numpy", "dask-threads", "dask-cluster"]
    except ImportError:  # pragma: no cover - the dask extra is not installed
        engines = ["numpy"]
    try:
        for N in sizes:
            if N >= 1e8 and not _memory_allows(N):
                continue
            for C in channels:
                n = int(N) // C
                if n < 1000:
                    continue
                for name, f in fs.items():
                    for engine in engines:
                        repeat = 3 if N < 1e7 else 1
                        if engine == "numpy":
                            secs, mb = _time_numpy(f, name, C, n, repeat)
                        elif engine == "dask-threads":
                            secs, mb = _time_dask(f, name, C, n, repeat)
                        else:
                            secs, mb = _time_dask(f, name, C, n, repeat, client)
                        rows.append({"filter": name, "engine": engine, "samples": C * n,
                                     "channels": C, "length": n, "seconds": secs,
                                     "samples_per_s": C * n / secs, "peak_mb": mb})
    finally:
        if client is not None:
            client.close()
            cluster.close()
    return rows


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="1e5 and 1e6 samples, 1 and 100 "
                   "channels")
    args = p.parse_args(argv)
    rows = run(args.quick)
    print(f"{'filter':10s} {'engine':13s} {'samples':>9s} {'chan':>5s} {'seconds':>8s} "
          f"{'Msamples/s':>10s} {'peak MB':>8s}")
    for r in rows:
        print(f"{r['filter']:10s} {r['engine']:13s} {r['samples']:9.0e} {r['channels']:5d} "
              f"{r['seconds']:8.3f} {r['samples_per_s'] / 1e6:10.1f} {r['peak_mb']:8.1f}")


if __name__ == "__main__":
    main()
