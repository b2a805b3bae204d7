"""Streaming cost of FIR differentiators: per-sample ``step``, chunked ``process``, batch
``apply``, a per-sample ``scipy.signal.lfilter`` with ``zi`` (the obvious alternative) and the
generated C ``name_step`` (if gcc is available).

Run by hand: ``python benchmarks/bench_stream.py [--samples N]``; prints a table.
Filters: Jacobi alpha = beta = 3, N = 1, T = 3.6 ms at ts = 0.2 ms (18 taps, thesis Table 3.1)
and Jacobi alpha = beta = 5, N = 0, T = 27.4 ms at ts = 0.1 ms (274 taps, section 4.1.3).
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy import signal

import orthodiff as od

C_MAIN = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "NAME.h"
int main(int argc, char **argv) {
    long n = atol(argv[1]), k;
    NAME_state s;
    double acc = 0.0, x = 0.0, y;
    struct timespec t0, t1;
    (void)argc;
    NAME_init(&s);
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (k = 0; k < n; ++k) {
        x = 0.999 * x + 0.001 * (double)(k % 97);
        y = NAME_step(&s, x);
        if (y == y) acc += y;
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    printf("%.9g %.17g\n", ((t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec)) / n, acc);
    return 0;
}
"""


def best_of(fn, repeat=3):
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def c_step_seconds(f, n):
    gcc = shutil.which("gcc")
    if gcc is None:
        return None
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for fn, text in f.to_c("bench").items():
            (tmp / fn).write_text(text)
        (tmp / "main.c").write_text(C_MAIN.replace("NAME", "bench"))
        exe = tmp / "run"
        subprocess.run([gcc, "-std=c99", "-O2", "-o", str(exe), str(tmp / "main.c"),
                        str(tmp / "bench.c"), "-lm"], check=True)
        out = subprocess.run([str(exe), str(n)], check=True, capture_output=True, text=True)
        return float(out.stdout.split()[0])


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--samples", type=int, default=200_000, help="samples for process/apply")
    ap.add_argument("--steps", type=int, default=50_000, help="samples for the per-step loops")
    args = ap.parse_args()

    filters = {
        18: od.Jacobi(alpha=3, beta=3, N=1, T=3.6e-3).discretize(2e-4, order=1),
        274: od.Jacobi(alpha=5, beta=5, N=0, T=27.4e-3).discretize(1e-4, order=1),
    }
    rng = np.random.default_rng(0)
    y = np.cumsum(rng.normal(size=args.samples))
    ys = y[: args.steps]
    ys_list = ys.tolist()

    rows = []
    for L, f in filters.items():
        assert f.window == L, (L, f.window)
        s = f.stream()

        def run_step(s=s):
            s.reset()
            step = s.step
            for v in ys_list:
                step(v)

        t_step = best_of(run_step) / ys.size

        b, a = f.taps, [1.0]

        def run_lfilter(b=b, a=a, L=L):
            zi = np.zeros(L - 1)
            for v in ys_list:
                _, zi = signal.lfilter(b, a, [v], zi=zi)

        t_lf = best_of(run_lfilter, repeat=1) / ys.size

        rows.append((L, "step (Python)", t_step))
        rows.append((L, "lfilter per sample with zi", t_lf))
        for chunk in (64, 1024, 16384):
            def run_process(s=s, chunk=chunk):
                s.reset()
                for i in range(0, y.size, chunk):
                    s.process(y[i : i + chunk])

            rows.append((L, f"process, chunk {chunk}", best_of(run_process) / y.size))
        rows.append((L, "apply (batch)", best_of(lambda f=f: f.apply(y)) / y.size))
        tc = c_step_seconds(f, 10_000_000)
        if tc is not None:
            rows.append((L, "C name_step (gcc -O2, 1e7 samples)", tc))

    print(f"{'taps':>5}  {'method':<38} {'us/sample':>10} {'Msamples/s':>11}")
    for L, name, t in rows:
        print(f"{L:>5}  {name:<38} {t * 1e6:>10.4f} {1e-6 / t:>11.3f}")


if __name__ == "__main__":
    main()
