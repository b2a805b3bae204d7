"""Laguerre FIR window rule: the exact rule of ``fir_window`` against the former grid rule.

Run by hand (a few seconds):

    python benchmarks/bench_laguerre_window.py

``Laguerre.fir_window`` (called often by the tuner) now finds the end of the window exactly:
the distribution function (3.9) of ``|g^(order)|`` from the sign changes of ``g^(order)``
(the eigenvalues of a comrade matrix) and the closed-form primitive, the end by brentq.  The
former rule, side by side in the same run: ``truncation_lags`` (a cumulative trapezoid) on
8000 grid points starting one step after lag 0, which leaves the first step's mass out.
Per design: the time per call (best of 5 x 100 calls) and the counts of both rules at
``T = 1 ms``, ``ts = 10 us``, ``tol = 1e-4``.
"""

from __future__ import annotations

import math
import timeit

import numpy as np

import orthodiff as od
from orthodiff.families.base import truncation_lags

DESIGNS = [(3, 1, "min-delay", 1), (0.5, 1, "min-delay", 1), (5, 0, "min-delay", 0),
           (2.5, 2, "delay-free", 2), (3, 3, "min-delay", 1), (60, 0, "min-delay", 0),
           (1.5, 3, "min-delay", 0)]


def grid_rule(d, ts, order, tol):
    """The former ``Laguerre._fir_window``: cells of the trapezoid on the 8000-step grid."""
    n_eff = d.alpha + d.N + order + 1
    umax = n_eff + 14.0 * math.sqrt(n_eff) + 60.0
    grid = np.linspace(0.0, umax * d.T, 8001)[1:]
    _, end = truncation_lags(d, order, grid, tol)
    return max(1, math.ceil(end / ts - 1e-9))


def main():
    ts, tol = 1e-5, 1e-4
    print("| alpha | N | theta | order | exact (ms) | grid (ms) | exact cells | grid cells |")
    print("|---:|---:|---|---:|---:|---:|---:|---:|")
    tot = [0.0, 0.0]
    for a, N, th, o in DESIGNS:
        d = od.Laguerre(alpha=a, N=N, T=1e-3, theta=th)
        runs = [lambda d=d, o=o: d.fir_window(ts, order=o, tol=tol),
                lambda d=d, o=o: grid_rule(d, ts, o, tol)]
        t = [min(timeit.repeat(f, number=100, repeat=5)) / 100 for f in runs]
        tot = [tot[0] + t[0], tot[1] + t[1]]
        print(f"| {a} | {N} | {th} | {o} | {t[0] * 1e3:.3f} | {t[1] * 1e3:.3f} | "
              f"{d.fir_window(ts, order=o, tol=tol)[1]} | {grid_rule(d, ts, o, tol)} |")
    print(f"| total | | | | {tot[0] * 1e3:.3f} | {tot[1] * 1e3:.3f} | | |")


if __name__ == "__main__":
    main()
