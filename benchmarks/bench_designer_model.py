"""The designer's model: time of one redraw (``build`` + ``views`` with the signal panel) per
realisation and window size (issue 14: well under 0.5 s for windows up to a few thousand taps).

Run by hand:

    python benchmarks/bench_designer_model.py            # the table
    python benchmarks/bench_designer_model.py --repeat 5

Each row: the design (family, realisation, the window in taps), the best of ``--repeat`` runs
of ``build(state)`` and of ``views(design, signal)`` (the default 400-point frequency grid,
400-point kernel grid, the signal of ``--samples`` samples), their sum, and the first call of
the row (cold caches).  The window is set through the cutoff at ts = 0.2 ms; the signal is
the shipped example's two sines, extended to ``--samples`` samples.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from orthodiff.designer import DesignState, Signal, build, views

TS = 2e-4


def _signal(n: int) -> Signal:
    t = np.arange(n) * TS
    x = 2.15 * np.sin(2 * math.pi * 10 * t) + 0.4 * np.sin(2 * math.pi * 80 * t)
    y = x + 0.05 * np.random.default_rng(0).standard_normal(n)
    return Signal(t=t, y=y, ts=TS, name="bench")


def _cases():
    # (label, state maker by target window): the cutoff sets the window
    def jac(L, **kw):
        # Jacobi alpha=beta=3, N=1: T = 7.6 / cutoff, window T/ts samples
        T = L * TS
        return DesignState(spec="T", T=T, ts=TS, **kw)

    def lag(L, **kw):
        # Laguerre alpha=3, N=1: the FIR truncation is ~ 17.6 T at tol 1e-4
        return DesignState(family="laguerre", spec="T", T=L * TS / 17.6, ts=TS, **kw)

    def her(L, **kw):
        return DesignState(family="hermite", spec="T", T=L * TS / 23.0, ts=TS, **kw)

    return [
        ("jacobi fir", jac, {}),
        ("jacobi recursive", jac, {"realisation": "recursive"}),
        ("laguerre fir", lag, {}),
        ("laguerre iir", lag, {"realisation": "iir"}),
        ("laguerre svf", lag, {"realisation": "svf"}),
        ("hermite fir", her, {}),
    ]


def _best(fn, repeat):
    best = math.inf
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--samples", type=int, default=20000)
    p.add_argument("--windows", default="20,200,1000,3000,8000")
    a = p.parse_args(argv)
    sig = _signal(a.samples)
    print(f"signal {a.samples} samples, ts = {TS} s; best of {a.repeat} (first call in "
          "brackets), seconds")
    print(f"{'design':18s} {'taps':>6s} {'build':>8s} {'views':>8s} {'total':>8s} "
          f"{'(first)':>9s}")
    for label, make, kw in _cases():
        for L in (int(v) for v in a.windows.split(",")):
            st = make(L, **kw)
            t0 = time.perf_counter()
            try:
                d = build(st)
                views(d, sig)
            except ValueError as exc:
                print(f"{label:18s} {L:6d}   refused: {str(exc)[:70]}")
                continue
            first = time.perf_counter() - t0
            tb, d = _best(lambda st=st: build(st), a.repeat)
            tv, _ = _best(lambda d=d: views(d, sig), a.repeat)
            taps = d.figures["window"]
            taps = "inf" if taps is None else str(taps)
            print(f"{label:18s} {taps:>6s} {tb:8.4f} {tv:8.4f} {tb + tv:8.4f} ({first:7.4f})")


if __name__ == "__main__":
    main()
