"""Rounding of the irregular-stamp weights as the window grows (issue 13), run by hand:

    PYTHONPATH=src python benchmarks/bench_irregular_accuracy.py

On uniform stamps ``d.estimate`` must equal the first-order-hold FIR, whose 16-point Gauss
rule is exact to rounding for integer shapes.  The table gives the largest difference of the
outputs, relative to their scale (``max|tap| * taps``), for L samples per window, with the
weights from second differences of G2 everywhere ("primitives"), with Gauss-Legendre for
every inner cell ("gauss") and with the default rule (Gauss for cells narrower than
``W / GAUSS_RATIO``).
"""

from __future__ import annotations

import warnings

import numpy as np

import orthodiff as od
from orthodiff.discrete import irregular as ir

CASES = [("jacobi(3,3,N=1)", od.Jacobi(alpha=3, beta=3, N=1, T=1.0), 1),
         ("jacobi(3,3,N=1)", od.Jacobi(alpha=3, beta=3, N=1, T=1.0), 0),
         ("jacobi(4,4,N=2)", od.Jacobi(alpha=4, beta=4, N=2, T=1.0), 2),
         ("laguerre(3,N=1)", od.Laguerre(alpha=3, N=1, T=1.0), 1),
         ("hermite(N=1)", od.design("hermite", T=1.0, order=1), 1)]


def main():
    warnings.simplefilter("ignore")
    rng = np.random.default_rng(0)
    default = ir.GAUSS_RATIO
    for name, d, n in CASES:
        for L in [20, 100, 300, 1000, 3000, 10000]:
            ts = 1.0 / L if d.family == "jacobi" else d.fir_window(1.0, order=n)[1] / L
            f = d.discretize(ts, order=n, method="foh", normalize="poly")
            M = f.window + 200
            t = np.arange(M) * ts
            y = np.sin(2 * np.pi * t / (3 * f.window * ts)) + 0.1 * rng.standard_normal(M)
            ref = f.apply(y)
            scale = np.max(np.abs(f.taps)) * f.window
            res = {}
            try:
                for mode, R in (("primitives", 1e300), ("gauss", 1e-300), ("default", default)):
                    ir.GAUSS_RATIO = R
                    v = d.estimate(t, y, n, max_gap=np.inf).values
                    res[mode] = np.nanmax(np.abs(v - ref)) / scale
            finally:
                ir.GAUSS_RATIO = default
            print(f"{name:16s} n={n} L={f.window - 1:5d}  primitives {res['primitives']:.1e}  "
                  f"gauss {res['gauss']:.1e}  default {res['default']:.1e}", flush=True)


if __name__ == "__main__":
    main()
