"""Automatic tuning (thesis 3.4): Tables 3.8-3.10 side by side, speed, and PyNumDiff.

Run by hand:  /tmp/venv/bin/python benchmarks/bench_autotune.py [--quick]

1. The tuned first- and second-derivative filters of the three families on the shipped example
   (0.4 s, 2000 samples) and its 10 s version, with the thesis' numbers (lab data) beside ours
   (synthetic replica): delay and window in samples, cutoff in rad/s, SNRout and SBR in dB
   (section 3.3.1 definitions), tuning time.
2. Our tuner against ``pynumdiff.optimize`` (no truth for either; PyNumDiff with its
   recommended ``bandlimit``-based tvgamma) on the shipped example and two PyNumDiff simulated
   problems: derivative RMSE against the truth and wall time.  Ours is causal and compared at
   its reported delay (truth shifted by the delay); PyNumDiff's methods here are non-causal
   smoothers (``optimize`` offers no causal method), compared without shift.
"""

from __future__ import annotations

import sys
import time
import warnings

import numpy as np

import orthodiff as od
from orthodiff import metrics
from orthodiff.autotuning import AutotuneWarning, autotune

warnings.simplefilter("ignore", od.OrthodiffWarning)

THESIS = {  # Table 3.8 (n=1, 0.99), 3.9 (n=2, 0.99), 3.10 (n=2, 0.98): delay, window, wc, SNR, SBR
    (1, 0.99): {"hermite": (18, 34, 1215.18, 20.68, 26.04), "laguerre": (11, 67, 1816.02, 22.82,
                24.86), "jacobi": (11, 35, 476.23, 25.05, 23.76)},
    (2, 0.99): {"hermite": (20, 49, 1220.2, 10.17, 26.79), "laguerre": (15, 69, 2728.91, 12.29,
                24.48), "jacobi": (18, 56, 1322.14, 12.96, 32.90)},
    (2, 0.98): {"hermite": (25, 59, 993.15, 14.33, 21.76), "laguerre": (22, 97, 1939.57, 19.31,
                18.72), "jacobi": (34, 94, 1046.61, 21.24, 17.78)},
}


def quality(sig, r):
    f = r.filter
    L = f.window
    est, clean = f.apply(sig.y), f.apply(sig.x)
    truth = sig.derivative(r.order, f.delay)
    return (metrics.snr_out_db(clean, est, L), metrics.sbr_db(truth, clean, L),
            metrics.rmse(truth, est, L))


def tables(quick: bool):
    durations = [0.4] if quick else [0.4, 10.0]
    print("== Tables 3.8-3.10: ours (synthetic replica) | thesis (lab data) ==")
    for dur in durations:
        sig = od.examples.two_sines(duration=dur)
        for (n, kap), th in THESIS.items():
            print(f"\n-- {dur:g} s ({sig.y.size} samples), order {n}, kappa {kap} --")
            print(f"{'family':9s} {'params':34s} {'delay':>11s} {'window':>9s} "
                  f"{'cutoff':>15s} {'SNRout':>13s} {'SBR':>13s} {'cost':>8s} {'s':>6s}")
            for fam in ("hermite", "laguerre", "jacobi"):
                t0 = time.perf_counter()
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", AutotuneWarning)
                    r = autotune(sig.y, sig.ts, order=n, family=fam, kappa=kap)
                sec = time.perf_counter() - t0
                snr, sbr, _ = quality(sig, r)
                p = r.differentiator.params()
                ps = ", ".join(f"{k}={v:.4g}" for k, v in p.items()
                               if k in ("alpha", "beta", "T", "mu"))
                d, w, wc, s1, s2 = th[fam]
                print(f"{fam:9s} {ps:34s} {r.delay_samples:5.1f}|{d:<5d} {r.window:4d}|{w:<4d} "
                      f"{r.cutoff:7.1f}|{wc:<7.1f} {snr:6.2f}|{s1:<6.2f} {sbr:6.2f}|{s2:<6.2f} "
                      f"{r.cost:8.1e} {sec:6.2f}")


def _pynumdiff_problems():
    from pynumdiff.utils import simulate

    out = []
    sig = od.examples.two_sines()
    out.append(("shipped example", sig.y, sig.ts, lambda delay: sig.derivative(1, delay), 80.0))
    for name, fn, band in (("pynumdiff sine", simulate.sine, 1.7),
                           ("pynumdiff lorenz_x", simulate.lorenz_x, 2.0)):
        y, x, dx = fn(duration=4, dt=0.01, noise_parameters=(0, 0.1), random_seed=1)
        t = np.arange(y.size) * 0.01

        def truth(delay, t=t, dx=dx):
            return np.interp(t - delay, t, dx, left=np.nan)

        out.append((name, y, 0.01, truth, band))
    return out


def versus_pynumdiff():
    try:
        import pynumdiff
        from pynumdiff.optimize import optimize
    except ImportError:  # pragma: no cover
        print("pynumdiff not installed; skipping the comparison")
        return
    print("\n== against pynumdiff.optimize (no truth for either) ==")
    print("RMSE of the first derivative; ours causal at its reported delay, PyNumDiff "
          "non-causal (smoothers) without shift; pad: first window / 2.5 % at each end")
    print(f"{'problem':20s} {'method':34s} {'RMSE':>10s} {'wall s':>8s}")
    for name, y, ts, truth, band in _pynumdiff_problems():
        for fam, kap in (("laguerre", "auto"), ("jacobi", "auto"), ("all", 0.99)):
            if name == "shipped example" and kap == "auto":
                kap = 0.99
            t0 = time.perf_counter()
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", AutotuneWarning)
                    r = autotune(y, ts, order=1, family=fam, kappa=kap, center=True)
            except ValueError as exc:
                print(f"{name:20s} orthodiff {fam} kappa={kap}: {exc}")
                continue
            sec = time.perf_counter() - t0
            r = r.best if hasattr(r, "best") else r
            est = r.filter.apply(y)
            tr = truth(r.delay)
            pad = max(r.window, int(0.025 * y.size))
            ok = slice(pad, y.size - int(0.025 * y.size))
            e = est[ok] - tr[ok]
            e = e[np.isfinite(e)]
            label = f"orthodiff {r.family} k={r.kappa:.4g}"
            print(f"{name:20s} {label:34s} {np.sqrt(np.mean(e**2)):10.4g} {sec:8.2f}")
        for meth in (pynumdiff.rtsdiff, pynumdiff.butterdiff):
            t0 = time.perf_counter()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                params, _ = optimize(meth, y, ts, bandlimit=band, parallel=False)
                _, dxhat = meth(y, ts, **params)
            sec = time.perf_counter() - t0
            tr = truth(0.0)
            pad = int(0.025 * y.size)
            e = (dxhat - tr)[pad:y.size - pad]
            print(f"{name:20s} {'pynumdiff ' + meth.__name__:34s} "
                  f"{np.sqrt(np.mean(e**2)):10.4g} {sec:8.2f}")


def speed():
    print("\n== speed: 2000-sample signal (target < 2 s per family) ==")
    sig = od.examples.two_sines()
    for fam in ("hermite", "laguerre", "jacobi", "all"):
        for n in (1, 2):
            t0 = time.perf_counter()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", AutotuneWarning)
                autotune(sig.y, sig.ts, order=n, family=fam)
            print(f"  {fam:9s} order {n}: {time.perf_counter() - t0:6.2f} s")


if __name__ == "__main__":
    quick = "--quick" in sys.argv
    speed()
    tables(quick)
    versus_pynumdiff()
