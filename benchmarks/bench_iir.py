"""IIR (second-order sections, direct form) against FIR application, and per-sample costs.

The design is the Laguerre differentiator of the thesis' section 4.1.3 (alpha = 5, N = 0,
T = 2.8 ms, ts = 0.1 ms, first and third derivatives).  Run by hand::

    /tmp/venv/bin/python benchmarks/bench_iir.py [n_samples]

Prints one table: batch application time on ``n_samples`` (default 1e7) samples, ns per sample,
the per-sample cost counts, and the per-sample ``step`` time of the Python streams (and of the
generated C code when gcc is available).
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

import orthodiff as od


def best(fn, repeat=2):
    t = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        t.append(time.perf_counter() - t0)
    return min(t)


def step_time(stream, x, n=20000):
    t0 = time.perf_counter()
    for v in x[:n]:
        stream.step(v)
    return (time.perf_counter() - t0) / n


def c_step_time(filt, n):
    gcc = shutil.which("gcc")
    if gcc is None:
        return None
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for k, v in filt.to_c("bf").items():
            (tmp / k).write_text(v)
        (tmp / "main.c").write_text(f"""
#include <stdio.h>
#include <time.h>
#include "bf.h"
int main(void) {{
    bf_state s; long i; double acc = 0.0, x = 0.0; clock_t t0, t1;
    bf_init(&s);
    t0 = clock();
    for (i = 0; i < {n}L; ++i) {{ x = (double)(i % 1000) * 1e-3; acc += bf_step(&s, x); }}
    t1 = clock();
    printf("%.9g %g\\n", (double)(t1 - t0) / CLOCKS_PER_SEC / {n}.0, acc);
    return 0;
}}
""")
        subprocess.run([gcc, "-std=c99", "-O2", "-o", str(tmp / "run"), "main.c", "bf.c"],
                       cwd=tmp, check=True, capture_output=True)
        out = subprocess.run([str(tmp / "run")], check=True, capture_output=True, text=True)
        return float(out.stdout.split()[0])


def main(n: int = 10_000_000) -> None:
    ts = 1e-4
    d = od.Laguerre(alpha=5, N=0, T=2.8e-3)
    rng = np.random.default_rng(0)
    y = np.cumsum(rng.normal(size=n)) * 1e-3
    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        jac = od.Jacobi(alpha=5, beta=5, N=0, T=27.4e-3)
    for order in (1, 3):
        sos = d.to_iir(ts, order=order)
        direct = sos.with_form("direct")
        svf = d.state_variable_filter(ts, order=order)
        fir = d.discretize(ts, order=order)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            firj = jac.discretize(ts, order=order)
        cands = [
            (f"IIR sos (n={order})", sos, sos.cost()),
            (f"IIR direct (n={order})", direct, direct.cost()),
            (f"SVF 0..{order}", svf, svf.cost()),
            (f"FIR Laguerre (n={order})", fir, fir.cost()),
            (f"FIR Jacobi 4.1.2 (n={order})", firj, firj.cost()),
        ]
        for label, f, c in cands:
            tb = best(lambda f=f: f.apply(y))
            st = step_time(f.stream(), y)
            tc = c_step_time(f, 2_000_000) if hasattr(f, "to_c") else None
            rows.append((label, getattr(f, "window", "-"), tb, tb / n * 1e9, c.multiplications,
                         c.additions, c.coefficients, c.past_inputs, c.past_outputs, st * 1e6,
                         None if tc is None else tc * 1e9))
    head = (f"{'realisation':28s} {'taps':>5s} {'apply s':>8s} {'ns/samp':>8s} {'mult':>5s} "
            f"{'add':>5s} {'coef':>5s} {'in':>4s} {'out':>4s} {'step us':>8s} {'C ns':>7s}")
    print(f"n = {n:.0e} samples, ts = {ts} s; Laguerre alpha=5 N=0 T=2.8 ms (section 4.1.3)")
    print(head)
    print("-" * len(head))
    for r in rows:
        c = "-" if r[10] is None else f"{r[10]:7.1f}"
        print(f"{r[0]:28s} {str(r[1]):>5s} {r[2]:8.3f} {r[3]:8.1f} {r[4]:5d} {r[5]:5d} "
              f"{r[6]:5d} {r[7]:4d} {r[8]:4d} {r[9]:8.2f} {c:>7s}")


if __name__ == "__main__":
    main(int(float(sys.argv[1])) if len(sys.argv) > 1 else 10_000_000)
