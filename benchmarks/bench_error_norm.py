"""Error norm J (3.12): orthodiff against AlgDiff's get_discretizationError, side by side.

Run by hand:  python benchmarks/bench_error_norm.py   (needs `pip install algdiff`)

For each filter the table lists J in dB and the wall time of one evaluation (best of a few
repeats) for orthodiff.discrete.analysis.error_norm (converged Gauss-Legendre quadrature) and
for the toolbox (trapezoidal rule on 1000 points, 150-digit mpmath spectra).  Both use the
mid-point rule, Omega = Nyquist; the toolbox floors T/ts to whole samples, so the orthodiff
filters are designed on that same number of samples.

`scaling()` times error_norm on long windows (100 to 100,000 taps) against the former
algorithm (one global Gauss-Legendre rule from scipy's O(M^2) roots_legendre and the full
frequencies-x-taps phase matrix, O(L^2) time and memory; skipped where it would exceed a
minute or 2 GB): `python benchmarks/bench_error_norm.py scaling`.
"""

from __future__ import annotations

import contextlib
import io
import math
import time

import numpy as np

import orthodiff as od
from orthodiff.discrete.analysis import error_norm

CASES = [
    # alpha, beta, N, T (s), ts (s), order
    (35, 36, 0, 22 * 5e-3, 5e-3, 0),  # Table 5.1, 22-sample window
    (35, 36, 0, 21 * 5e-3, 5e-3, 0),  # the 21 samples the toolbox's flooring gives
    (3, 3, 1, 18 * 2e-4, 2e-4, 1),
    (3, 3, 1, 100 * 1e-3, 1e-3, 1),  # 100 taps
    (2, 5, 2, 100 * 1e-3, 1e-3, 1),
]


def best(fn, repeat):
    t = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        val = fn()
        t.append(time.perf_counter() - t0)
    return val, min(t)


def main() -> None:
    try:
        if not hasattr(np, "trapz"):  # the toolbox still calls np.trapz (removed in numpy 2.4)
            np.trapz = np.trapezoid  # type: ignore[attr-defined]
        from AlgDiff import AlgebraicDifferentiator
    except ImportError:
        AlgebraicDifferentiator = None
    head = (
        f"{'alpha':>5} {'beta':>5} {'N':>2} {'n':>2} {'taps':>5} | {'orthodiff dB':>12} "
        f"{'ms':>8} | {'AlgDiff dB':>10} {'ms':>9} | speed-up"
    )
    print(head)
    print("-" * len(head))
    for a, b, N, T, ts, n in CASES:
        d = od.Jacobi(alpha=a, beta=b, N=N, T=T)
        f = d.discretize(ts, order=n, normalize="moment")  # toolbox-like (3.11) scaling
        J, t_od = best(lambda f=f: error_norm(f), 20)
        if AlgebraicDifferentiator is not None:
            with contextlib.redirect_stdout(io.StringIO()):  # the toolbox prints
                alg = AlgebraicDifferentiator(ts=ts, alpha=a, beta=b, N=N, T=T, display=False)
                e, t_ad = best(
                    lambda alg=alg, n=n, ts=ts: alg.get_discretizationError(
                        n, math.pi / ts, method="mid-point"
                    ),
                    1,
                )
            jad = 10 * math.log10(e)
            print(
                f"{a:>5} {b:>5} {N:>2} {n:>2} {f.window:>5} | {J:>12.2f} {t_od * 1e3:>8.2f} | "
                f"{jad:>10.2f} {t_ad * 1e3:>9.0f} | {t_ad / t_od:>7.0f}x"
            )
        else:
            print(
                f"{a:>5} {b:>5} {N:>2} {n:>2} {f.window:>5} | {J:>12.2f} {t_od * 1e3:>8.2f} | "
                "(algdiff not installed)"
            )


def frequency_responses() -> None:
    """Time of 1000 continuous-frequency evaluations (w T in [0, zmax])."""
    print()
    print(f"{'design':<44} {'w T max':>8} {'ms / 1000 freqs':>16}")
    designs = [
        od.Jacobi(alpha=3, beta=3, N=1, T=1.0),
        od.Jacobi(alpha=2.5, beta=4.3, N=2, T=1.0),
        od.Jacobi(alpha=35, beta=36, N=0, T=1.0),
        od.Laguerre(alpha=3, N=1, T=1.0),
        od.Hermite(N=1, T=1.0, mu=10.0),
    ]
    for d in designs:
        for zmax in (100.0, 2000.0):
            w = np.linspace(0.0, zmax, 1000)
            _, t = best(lambda d=d, w=w: d.frequency_response(w), 20)
            print(f"{d!r:<44.44} {zmax:>8.0f} {t * 1e3:>16.2f}")


def _former_error_norm(f, budget_s: float = 60.0):
    """J as error_norm computed it before issue 10 (global rule, direct response)."""
    from scipy.special import roots_legendre

    parent = f.differentiator
    omega = math.pi / f.ts
    shift = parent.delay - f.delay
    M = int(min(max(32, 0.6 * f.window * f.ts * omega + 24), 1 << 16))
    M_max = min(64 * M, 1 << 16)
    lag = np.arange(f.window) * f.ts + shift
    taps = f.taps
    prev = None
    t0 = time.perf_counter()
    while True:
        x, wq = roots_legendre(M)
        w = 0.5 * omega * (x + 1.0)
        hd = np.empty(w.size, dtype=complex)
        step = max(1, (1 << 24) // f.window)  # in blocks: same arithmetic, bounded memory
        for i in range(0, w.size, step):
            ph = np.multiply.outer(w[i:i + step], lag)
            hd[i:i + step] = np.cos(ph) @ taps - 1j * (np.sin(ph) @ taps)
        hc = parent.frequency_response(w, f.order)
        J = (np.abs(hd - hc) ** 2 @ wq) / (np.abs(hc) ** 2 @ wq)
        if (prev is not None and abs(J - prev) <= 1e-7 * J) or M >= M_max:
            return 10 * math.log10(J)
        if time.perf_counter() - t0 > budget_s:
            return None
        prev, M = J, 2 * M


def scaling() -> None:
    """error_norm at 100 .. 100,000 taps, now and with the former O(L^2) evaluation (one
    call each, Gauss-Legendre caches cleared: what a first call costs)."""
    from orthodiff.discrete import analysis

    print(f"{'taps':>7} | {'J now (dB)':>12} {'s now':>8} | {'J before (dB)':>13} "
          f"{'s before':>9}")
    for L in (100, 1000, 10_000, 100_000):
        f = od.Jacobi(alpha=3, beta=3, N=1, T=L * 1e-3).discretize(1e-3, order=1)
        analysis._leggauss_cached.cache_clear()
        J, t_now = best(lambda f=f: error_norm(f), 1)
        if L <= 10_000:
            t0 = time.perf_counter()
            Jb = _former_error_norm(f, budget_s=300.0)
            t_before = time.perf_counter() - t0
            before = (f"{Jb:>13.6f} {t_before:>9.2f}" if Jb is not None
                      else f"{'(> 300 s)':>13} {'':>9}")
        else:
            before = f"{'(O(L^2): hours)':>23}"
        print(f"{L:>7} | {J:>12.6f} {t_now:>8.3f} | {before}", flush=True)


if __name__ == "__main__":
    import sys

    if sys.argv[1:] == ["scaling"]:
        scaling()
    else:
        main()
        frequency_responses()
        scaling()
