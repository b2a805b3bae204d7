"""Detection benchmarks (run by hand: python benchmarks/bench_detection.py).

1. Residual computation per sample for each realisation of the collision residual (batch
   apply and streamed sample by sample), with the operation counts of 4.1.3.
2. H_min and detection times (Fig. 4.9 data) of both collision designs.
3. Synthetic bearing faults: the model-based residual (4.9) against the classical
   envelope-spectrum detector (scipy Hilbert transform), side by side.
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from orthodiff.detection import (
    FAULT_TYPES,
    BearingSimulator,
    CollisionDetector,
    PlateSimulator,
    collision_cost_table,
    envelope_spectrum,
    fit_bearing_model,
    severity_for_diameter,
)

warnings.simplefilter("ignore")


def bench_collision():
    sim = PlateSimulator()
    free = sim.simulate(10.0, seed=0)
    print("== collision residual: cost and time per sample (10 s at 10 kHz) ==")
    print(f"{'design':16} {'realization':10} {'ops':>5} {'thesis':>6} {'storage':>7} "
          f"{'apply us/sample':>15} {'step us/sample':>14} {'H_min cm':>8}")
    thesis = {r["realization"] + r["design"]: r for r in collision_cost_table()}
    dets = {}
    for design, real in [("jacobi", "fir"), ("jacobi", "recursive"),
                         ("laguerre-notch", "iir"), ("laguerre-notch", "fir")]:
        det = CollisionDetector.design_named(design, realization=real)
        t0 = time.perf_counter()
        det = det.calibrate(free.y, free.F)
        ta = (time.perf_counter() - t0) / free.y.size * 1e6
        s = det.residual.stream()
        n = 3000
        t0 = time.perf_counter()
        for k in range(n):
            s.step(free.y[k], free.F[k])
        tst = (time.perf_counter() - t0) / n * 1e6
        c = det.cost()
        th = thesis[real + design]["thesis_operations"]
        print(f"{design:16} {real:10} {c.operations:5d} {th if th else '-':>6} {c.storage:7d} "
              f"{ta:15.2f} {tst:14.1f} {100 * det.hmin_formula():8.3f}")
        dets[(design, real)] = det
    print("\n== detection time t_d - t_c (ms) of the nominal residual vs height (Fig. 4.9) ==")
    heights = np.array([0.0085, 0.0095, 0.0125, 0.02, 0.03, 0.05, 0.1, 0.15, 0.3])
    print("height cm   " + " ".join(f"{100 * h:6.2f}" for h in heights))
    for key, det in dets.items():
        td = det.detection_times(heights)
        print(f"{key[0][:8]:8}/{key[1]:4} " + " ".join(
            "   -  " if np.isnan(v) else f"{1e3 * v:6.2f}" for v in td))
    print("\n== collision-time estimate at 15 cm (10 seeds): mean and std of error (ms) ==")
    for key, det in dets.items():
        errs = []
        for seed in range(10):
            rec = sim.simulate(0.8, height=0.15, seed=100 + seed)
            errs.append(det.detect(rec.y, rec.F).t_collision_estimate - rec.t_collision)
        errs = 1e3 * np.array(errs)
        print(f"{key[0]:16} {key[1]:10} {errs.mean():+.3f} +- {errs.std():.3f}")


def bench_bearing():
    sim = BearingSimulator()
    m = fit_bearing_model(sim.simulate(0.25, seed=0).channel(), sim.ts, rpm=sim.rpm)
    cal = sim.simulate(4.0, seed=1).channel()
    m = m.calibrate(cal)
    fr = sim.rpm / 60
    # envelope detector: amplitude of the envelope spectrum at the fault frequency (+-2 Hz,
    # 3 harmonics) relative to the healthy record's, threshold mean + 4 std over 1-s chunks
    band = (2000.0, 4000.0)

    def env_stat(y, ratio):
        f, a = envelope_spectrum(y, ts=sim.ts, band=band)
        tot = 0.0
        for h in (1, 2, 3):
            sel = np.abs(f - h * ratio * fr) < 2.0
            tot += a[sel].max()
        return tot

    chunks = [cal[i:i + 12000] for i in range(0, cal.size - 11999, 12000)]
    print("\n== synthetic bearing faults: model-based residual vs envelope spectrum ==")
    print(f"{'fault':11} {'severity Ns':>11} {'res/thr':>8} {'verdict':>8} {'env z':>7} "
          f"{'env verdict':>11} {'RMS change':>10}")
    rms0 = np.sqrt(np.mean(sim.simulate(2.0, seed=50).channel() ** 2))
    for fault in (None,) + FAULT_TYPES:
        for mil in (7, 14, 21) if fault else (0,):
            sev = severity_for_diameter(mil) if fault else None
            rec = sim.simulate(2.0, fault=fault, severity=sev, seed=60 + mil)
            y = rec.channel()
            res = m.monitor(y)
            ratio = sim.geometry.impact_ratio(fault or "outer-race")
            base = np.array([env_stat(c, ratio) for c in chunks])
            z = (env_stat(y[:12000], ratio) - base.mean()) / base.std(ddof=1)
            rms = np.sqrt(np.mean(y**2))
            print(f"{str(fault):11} {sev or 0:11.2e} {res.maximum / res.threshold:8.3f} "
                  f"{res.verdict:>8} {z:7.1f} {'fault' if z > 4 else 'healthy':>11} "
                  f"{100 * (rms / rms0 - 1):9.2f}%")
    n = 120000
    y = sim.simulate(n * sim.ts, seed=70).channel()
    t0 = time.perf_counter()
    m.residual(y)
    tb = (time.perf_counter() - t0) / n * 1e6
    f = m.rbar_filter
    print(f"\nbearing residual (4.9): {tb:.2f} us/sample batch; rbar FIR of {f.window} taps "
          f"({f.cost().operations} ops) + |.| + running mean")


if __name__ == "__main__":
    bench_collision()
    bench_bearing()
