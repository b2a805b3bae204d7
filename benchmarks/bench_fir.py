"""Design and application speed against the reference toolbox (AlgDiff), side by side.

Run by hand:  python benchmarks/bench_fir.py  (needs the bench extra: pip install ".[bench]")

Cases (issue 2): short window alpha = beta = 3, N = 1, first derivative, wc = 2010.6 rad/s,
ts = 2e-4; long window alpha = beta = 5, N = 0, T = 27.4 ms, ts = 1e-4, third derivative.
Each timing is the best of ``REPEAT`` runs (the machine is shared); ratios > 1 mean orthodiff
is faster.
"""

from __future__ import annotations

import time

import numpy as np

import orthodiff as od

REPEAT = 5


def best(fn, repeat=REPEAT):
    t = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        t.append(time.perf_counter() - t0)
    return min(t)


def main():
    try:
        from AlgDiff import AlgebraicDifferentiator
    except ImportError:  # pragma: no cover
        raise SystemExit("install the bench extra: pip install '.[bench]'") from None

    cases = {
        "short (a=b=3, N=1, n=1, wc=2010.6, ts=2e-4)": dict(
            ours=lambda: od.Jacobi.from_cutoff(2010.6, alpha=3, beta=3, N=1, ts=2e-4).discretize(
                2e-4, order=1),
            ref=lambda: AlgebraicDifferentiator(ts=2e-4, alpha=3.0, beta=3.0, N=1, T=None,
                                                wc=2010.6, display=False),
            order=1,
        ),
        "long (a=b=5, N=0, n=3, T=27.4 ms, ts=1e-4)": dict(
            ours=lambda: od.Jacobi(alpha=5, beta=5, N=0, T=274e-4).discretize(1e-4, order=3),
            ref=lambda: AlgebraicDifferentiator(ts=1e-4, alpha=5.0, beta=5.0, N=0, T=274e-4,
                                                display=False),
            order=3,
        ),
    }
    rng = np.random.default_rng(0)
    print(f"{'case':46s} {'what':>14s} {'orthodiff':>12s} {'AlgDiff':>12s} {'ratio':>7s}")
    for name, c in cases.items():
        run_case(name, c["ours"], c["ref"], c["order"], rng)


def run_case(name, ours, make_ref, k, rng):
    f = ours()
    ref = make_ref()

    def ref_design():
        make_ref().discretize(k, "mid-point")

    # design: our design + taps against the toolbox's constructor + discretize
    t_ours = best(ours, 20)
    t_ref = best(ref_design, 20)
    print(f"{name:46s} {'design':>14s} {t_ours * 1e3:10.3f}ms {t_ref * 1e3:10.3f}ms "
          f"{t_ref / t_ours:7.2f}")
    ref.discretize(k, "mid-point")
    for n in (10**5, 10**6, 10**7):
        y = rng.normal(size=n)
        t_ours = best(lambda y=y: f.apply(y))
        t_ref = best(lambda y=y: ref.estimateDer(k, y, method="mid-point"))
        print(f"{'':46s} {f'apply 1e{int(np.log10(n))}':>14s} {t_ours * 1e3:10.2f}ms "
              f"{t_ref * 1e3:10.2f}ms {t_ref / t_ours:7.2f}")
    print(f"{'':46s} {'taps':>14s} {f.window:>12d} "
          f"{len(ref._AlgebraicDifferentiator__w[k]['mid-point']):>12d}")


if __name__ == "__main__":
    main()
