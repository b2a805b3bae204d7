"""Recursive (exact integer) Jacobi realisation against FIR application, 1e7 samples.

Run by hand:  /tmp/venv/bin/python benchmarks/bench_recursive.py [n_samples]

Prints, per design: the bits (taps, required state), the quantisation (relative l2 tap error,
error norm J of the float FIR and of the quantised filter), the operation counts (ours, the
thesis' formula of section 3.2.3, the FIR), batch wall time of the recursion against the integer
and float FIR on n samples, the zero-drift check on all n samples (recursion == direct integer
convolution, sample by sample), and the per-sample step cost in Python and in C (gcc -O2).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
import warnings

import numpy as np

import orthodiff as od
from orthodiff.discrete.recursive import QuantizationWarning

CASES = [
    # label, alpha, beta, N, order, L, ts, kwargs
    ("Ex. 3.7  a=b=1 N=0 n=1", 1, 1, 0, 1, 20, 1e-3, {}),
    ("Tab. 3.4 a=b=3 N=1 n=1", 3, 3, 1, 1, 17, 2e-4, {}),
    ("3.2.3    a=b=4 N=0 n=3", 4, 4, 0, 3, 200, 1e-4, {}),
    ("4.1.3    a=b=5 N=0 n=3", 5, 5, 0, 3, 274, 1e-4, {}),
    ("4.1.3    a=b=5 N=0 n=1", 5, 5, 0, 1, 274, 1e-4, {}),
    ("4.1.3    n=1, 12-bit ADC", 5, 5, 0, 1, 274, 1e-4, {"input_bits": 12}),
]


def timed(fn, *a, repeat=1):
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn(*a)
        best = min(best, time.perf_counter() - t)
    return out, best


C_MAIN = r"""
#include <stdio.h>
#include <stdint.h>
#include <time.h>
#include "{name}.h"
int main(void) {{
    {name}_state s;
    uint64_t lcg = 12345u;
    double acc = 0.0;
    long i, n = {n};
    clock_t t0;
    {name}_init(&s);
    t0 = clock();
    for (i = 0; i < n; ++i) {{
        lcg = lcg * 6364136223846793005u + 1442695040888963407u;
        {xexpr}
        double y = {name}_step(&s, x);
        if (y == y) acc += y;
    }}
    printf("%.6e %.17g\n", (double)(clock() - t0) / CLOCKS_PER_SEC / n, acc);
    return 0;
}}
"""


def c_step_cost(src: dict, name: str, n: int, integer: bool, bits: int):
    if shutil.which("gcc") is None:
        return None
    with tempfile.TemporaryDirectory() as tmp:
        for k, v in src.items():
            with open(os.path.join(tmp, k), "w") as fh:
                fh.write(v)
        if integer:
            in_t = "int32_t" if bits <= 32 else "int64_t"
            xexpr = f"{in_t} x = ({in_t})((int64_t)(lcg >> 33) % {2 ** (bits - 1)});"
        else:
            xexpr = f"double x = (double)((int64_t)(lcg >> 33) % {2 ** (bits - 1)});"
        with open(os.path.join(tmp, "main.c"), "w") as fh:
            fh.write(C_MAIN.format(name=name, n=n, xexpr=xexpr))
        exe = os.path.join(tmp, "bench")
        subprocess.run(["gcc", "-std=c99", "-O2", "-o", exe, os.path.join(tmp, "main.c"),
                        os.path.join(tmp, f"{name}.c"), "-lm"], check=True)
        out = subprocess.run([exe], capture_output=True, text=True, check=True).stdout.split()
        return float(out[0])


def main(n: int = 10_000_000) -> None:
    rng = np.random.default_rng(1)
    print(f"orthodiff recursive Jacobi benchmark, n = {n:.3g} samples, numpy {np.__version__}\n")
    rows = []
    for label, a, b, N, order, L, ts, kw in CASES:
        d = od.Jacobi(alpha=a, beta=b, N=N, T=L * ts)
        fir = d.discretize(ts, order=order)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", QuantizationWarning)
            f = d.to_recursive(ts, order=order, **kw)
        ib = f.input_bits
        x = rng.integers(-(2 ** (ib - 1)), 2 ** (ib - 1), n)
        Y, t_rec = timed(f.apply_counts, x)
        Z, t_ifir = timed(f.fir_counts, x)
        _, t_ffir = timed(fir.apply, x.astype(np.float64))
        drift = int(np.max(np.abs(Y - Z)))
        k = n - 1
        q = f.integer_taps
        direct = sum(q[i] * int(x[k - i]) for i in range(len(q)))  # Python integers
        assert drift == 0 and int(Y[k]) == direct
        s = f.stream()
        m = 50_000
        t0 = time.perf_counter()
        for v in x[:m].tolist():
            s.step(v)
        t_step = (time.perf_counter() - t0) / m
        fs = fir.stream()
        xf = x[:m].astype(float).tolist()
        t0 = time.perf_counter()
        for v in xf:
            fs.step(v)
        t_fstep = (time.perf_counter() - t0) / m
        c_rec = c_step_cost(f.to_c("rjac"), "rjac", min(n, 10_000_000), True, ib)
        c_fir = c_step_cost(fir.to_c("fjac"), "fjac", min(n, 10_000_000), False, ib)
        J_fir = fir.error_norm()
        J_q = f.error_norm()
        c, th, cf = f.cost(), f.thesis_cost(), fir.cost()
        rows.append((label, f, fir, t_rec, t_ifir, t_ffir, drift, t_step, t_fstep, c_rec, c_fir,
                     J_fir, J_q, c, th, cf))

    print("Bits and quantisation (input: signed counts of input_bits; states: int64)")
    print(f"{'design':26s} {'L':>4s} {'r':>3s} {'in':>3s} {'bits':>4s} {'state':>5s} "
          f"{'rel tap err':>11s} {'J FIR dB':>9s} {'J quant dB':>10s}")
    for (label, f, _fir, *_r) in rows:
        J_fir, J_q = _r[8], _r[9]
        print(f"{label:26s} {f.window:4d} {f.degree:3d} {f.input_bits:3d} {f.bits:4d} "
              f"{f.required_state_bits:5d} {f.tap_error()['relative_l2']:11.2e} "
              f"{J_fir:9.1f} {J_q:10.1f}")
    print("\nOperations per sample (mult + add) and storage")
    print(f"{'design':26s} {'ours':>10s} {'thesis(3.2.3)':>14s} {'FIR':>6s} {'coef o/t/F':>12s} "
          f"{'past in o/t':>12s} {'past out':>8s}")
    for (label, _f, _fir, *_r) in rows:
        c, th, cf = _r[10], _r[11], _r[12]
        print(f"{label:26s} {c.multiplications:3d}+{c.additions:<3d}={c.operations:<3d}"
              f"{th.operations:14d} {cf.operations:6d} "
              f"{c.coefficients:4d}/{th.coefficients}/{cf.coefficients:<4d} "
              f"{c.past_inputs:5d}/{th.past_inputs:<6d} {c.past_outputs:8d}")
    print(f"\nWall time on {n:.3g} samples (s) and per-sample step cost (us)")
    print(f"{'design':26s} {'recursive':>9s} {'int FIR':>8s} {'float FIR':>9s} {'drift':>5s} "
          f"{'py step':>8s} {'py FIR':>7s} {'C rec':>7s} {'C FIR':>7s}")
    for (label, _f, _fir, t_rec, t_ifir, t_ffir, drift, t_step, t_fstep, c_rec, c_fir,
         *_r) in rows:
        cr = f"{c_rec * 1e6:7.4f}" if c_rec is not None else "    n/a"
        cf_ = f"{c_fir * 1e6:7.4f}" if c_fir is not None else "    n/a"
        print(f"{label:26s} {t_rec:9.3f} {t_ifir:8.3f} {t_ffir:9.3f} {drift:5d} "
              f"{t_step * 1e6:8.2f} {t_fstep * 1e6:7.2f} {cr} {cf_}")
    print("\ndrift = max |recursion - direct integer convolution| over all samples (0: none);"
          "\nthe last output is also checked against a Python-integer convolution.")


if __name__ == "__main__":
    main(int(float(sys.argv[1])) if len(sys.argv) > 1 else 10_000_000)
