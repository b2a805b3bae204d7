"""Speed of the irregular-stamp estimate (issue 13): 1e6 jittered samples, windows of ~20.

Run by hand:  PYTHONPATH=src python benchmarks/bench_irregular_core.py

Stamps: steps of 1 ms jittered by +-40 %, 10 % of the samples dropped (about 900 000 left);
first derivative, ``normalize="poly"``; one design per family with a window of about 20 ms
(about 18 samples).  Each timing is the best of ``REPEAT`` runs (the machine is shared).  For
comparison: the uniform FOH FIR of the same design on as many samples (a convolution), and
the stream (``IrregularStream.step`` per sample, on 20 000 samples).
"""

from __future__ import annotations

import time
import timeit

import numpy as np

import orthodiff as od

REPEAT = 3


def best(fn, repeat=REPEAT):
    """The shortest of ``repeat`` timed calls of ``fn`` (seconds)."""
    return min(timeit.repeat(fn, number=1, repeat=repeat))


def main():
    rng = np.random.default_rng(0)
    n, ts = 1_000_000, 1e-3
    t = np.cumsum(ts * rng.uniform(0.6, 1.4, n))
    t = t[rng.random(n) >= 0.1]
    y = np.sin(2 * np.pi * 3 * t) + rng.normal(0, 1e-3, t.size)
    designs = {
        "jacobi a=b=3 N=1": od.Jacobi(alpha=3, beta=3, N=1, T=20 * ts),
        "jacobi a=2.5 b=3.5 N=1": od.Jacobi(alpha=2.5, beta=3.5, N=1, T=20 * ts),
        "laguerre a=3 N=1": od.Laguerre(alpha=3, N=1, T=1.1e-3),
        "hermite N=1": od.design("hermite", T=3e-3, order=1),
    }
    print(f"{t.size} samples, median step {np.median(np.diff(t)):.3g} s")
    for name, d in designs.items():
        r = d.estimate(t, y, 1, max_gap=np.inf)
        dt = best(lambda d=d: d.estimate(t, y, 1, max_gap=np.inf))
        f = d.discretize(ts, order=1, method="foh")
        df = best(lambda f=f: f.apply(y))
        s = od.IrregularStream(d, 1, ts=float(np.median(np.diff(t))), max_gap=np.inf)
        m = 20_000
        t0 = time.perf_counter()
        for a, b in zip(t[:m].tolist(), y[:m].tolist()):
            s.step(a, b)
        ds = (time.perf_counter() - t0) / m
        print(f"{name:24s} window {r.window / ts:5.1f} ms  estimate {dt:6.2f} s   "
              f"uniform FIR {df:6.3f} s   stream step {ds * 1e6:6.1f} us/sample")


if __name__ == "__main__":
    main()
