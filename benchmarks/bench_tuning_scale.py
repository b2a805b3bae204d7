"""Tuning cost against record length (issue 12, item 4): ``od.autotune`` on the spectral path
(:class:`orthodiff.tuning.measures.SignalSpectrum`, the default for long records) and on the
time-domain path (every kappa_P by convolution, every risk from its own periodogram: the
tuner before the change, forced here by raising ``SPECTRAL_MIN_SAMPLES``), side by side in
one run; the agreement of the spectral and time-domain kappa_P over record lengths; and the
delay/accuracy front (``compute_front``) on both paths.

Usage::

    PYTHONPATH=src python benchmarks/bench_tuning_scale.py            # 2e3 .. 1e6 samples
    PYTHONPATH=src python benchmarks/bench_tuning_scale.py --quick    # up to 1e5, fewer runs
    PYTHONPATH=src python benchmarks/bench_tuning_scale.py --no-time-domain   # spectral only

The record is the shipped example (two sines at 10 and 80 Hz, 27 dB SNR, 5 kHz), generated
for the requested length.  Times are wall seconds of one ``autotune`` call in a process whose
imports are warm (a first call on 2,000 samples is made and not counted: the first call of a
fresh process also pays about 1 s of scipy imports); the CPU seconds beside them are the
process's own (the wall time grows with the machine's load, the CPU time much less).
Cases: ``family="jacobi", kappa=0.99`` (order 1) and ``family="all", kappa="risk"`` (order 1).
"""

from __future__ import annotations

import argparse
import math
import os
import time
import warnings

import numpy as np

import orthodiff as od
from orthodiff.tuning import measures
from orthodiff.tuning.measures import SignalSpectrum, kappa_p

CASES = {
    "jacobi, kappa=0.99": dict(family="jacobi", kappa=0.99),
    "all, kappa='risk'": dict(family="all", kappa="risk"),
}


def _record(n: int):
    return od.examples.two_sines(duration=n * 2e-4)


def _tune(y, ts, kw, time_domain: bool):
    saved = measures.SPECTRAL_MIN_SAMPLES
    if time_domain:
        measures.SPECTRAL_MIN_SAMPLES = 10 ** 15
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", od.OrthodiffWarning)
            t0, c0 = time.perf_counter(), time.process_time()
            r = od.autotune(y, ts, order=1, **kw)
            return (time.perf_counter() - t0, time.process_time() - c0), r
    finally:
        measures.SPECTRAL_MIN_SAMPLES = saved


def tuning_times(sizes, time_domain=True, time_domain_max=10 ** 6, repeat=1):
    rows = []
    s0 = _record(2000)
    _tune(s0.y, s0.ts, CASES["jacobi, kappa=0.99"], False)  # warm the imports
    for n in sizes:
        s = _record(n)
        for case, kw in CASES.items():
            paths = ["spectral"] + (["time-domain"] if time_domain and n <= time_domain_max
                                    else [])
            for path in paths:
                best, cpu, res = math.inf, math.inf, None
                for _ in range(repeat):
                    (t, c), r = _tune(s.y, s.ts, kw, path == "time-domain")
                    if t < best:
                        best, cpu, res = t, c, r
                b = getattr(res, "best", res)
                used = measures.use_spectrum(n) if path == "spectral" else False
                rows.append(dict(table="times", n=n, case=case, path=path, seconds=best,
                                 cpu_seconds=cpu, load=os.getloadavg()[0],
                                 spectral_used=used, family=b.family, kappa=b.kappa,
                                 kappa_p=b.kappa_p, kappa_cost=b.kappa_cost, window=b.window,
                                 rmse=b.rmse))
    return rows


def front_times(sizes, time_domain=True, time_domain_max=100_000):
    """``compute_front`` (the front behind ``res.front``, three families) per size: the
    spectral path and, up to ``time_domain_max`` samples, the time-domain one."""
    from orthodiff.tuning.front import compute_front

    rows = []
    s0 = _record(2000)
    compute_front(s0.y, s0.ts, 1)  # warm
    for n in sizes:
        s = _record(n)
        for path in ["spectral"] + (["time-domain"] if time_domain and n <= time_domain_max
                                    else []):
            saved = measures.SPECTRAL_MIN_SAMPLES
            if path == "time-domain":
                measures.SPECTRAL_MIN_SAMPLES = 10 ** 15
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", od.OrthodiffWarning)
                    t0, c0 = time.perf_counter(), time.process_time()
                    fr = compute_front(s.y, s.ts, 1)
                    t, c = time.perf_counter() - t0, time.process_time() - c0
            finally:
                measures.SPECTRAL_MIN_SAMPLES = saved
            rows.append(dict(table="front", n=n, path=path, seconds=t, cpu_seconds=c,
                             points=len(fr), evaluations=fr.evaluations,
                             best_rmse=float(min(fr.rmses))))
    return rows


def agreement(sizes):
    """kappa_P of three order-0 filters (window 60 samples) by convolution, from the spectrum
    with the edge terms (what the tuner uses) and from the plain periodogram (no edges)."""
    ts = 2e-4
    filters = {
        "jacobi(3,3) L=60": od.Jacobi(alpha=3, beta=3, N=1, T=60 * ts),
        "laguerre(3)": od.Laguerre(alpha=3, N=1, T=4 * ts),
        "hermite": od.Hermite(N=1, T=8 * ts, mu=od.Hermite.default_mu(8 * ts, 1, 0)),
    }
    rows = []
    for n in sizes:
        s = _record(n)
        spec = SignalSpectrum(s.y, s.ts)
        t0 = time.perf_counter()
        spec.autocorrelation()
        t_once = time.perf_counter() - t0
        for name, d in filters.items():
            f = d.discretize(ts, order=0)
            t0 = time.perf_counter()
            k_time = kappa_p(f, s.y)
            t_time = time.perf_counter() - t0
            t0 = time.perf_counter()
            k_spec = spec.kappa_p(f)
            t_spec = time.perf_counter() - t0
            k_per = spec.kappa_p_periodogram(f)
            rows.append(dict(table="agreement", n=n, filter=name, window=f.window,
                             kappa_time=k_time, rel_spectral=k_spec / k_time - 1,
                             rel_periodogram=k_per / k_time - 1, ms_time=1e3 * t_time,
                             ms_spectral=1e3 * t_spec, ms_once=1e3 * t_once))
    return rows


def run(quick: bool = False) -> list[dict]:
    """The benchmark's rows: ``table="times"`` (autotune per size, case and path) and
    ``table="agreement"`` (kappa_P spectral vs time domain per size and filter)."""
    sizes = (2_000, 10_000, 100_000) if quick else (2_000, 10_000, 100_000, 1_000_000)
    return (tuning_times(sizes, repeat=1 if quick else 2) + agreement(sizes)
            + front_times(sizes))


def _print(rows):
    times = [r for r in rows if r["table"] == "times"]
    print("autotune seconds (warm process), order 1, two sines at 5 kHz: wall (CPU); "
          f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"{'samples':>9} {'case':20} {'spectral':>14} {'time-dom.':>14} {'speed-up':>8} "
          f"{'used':>5} {'family':9} {'kappa':>8} {'cost (3.30a)':>12} {'window':>6}")
    for n in sorted({r["n"] for r in times}):
        for case in CASES:
            sp = next((r for r in times if r["n"] == n and r["case"] == case
                       and r["path"] == "spectral"), None)
            td = next((r for r in times if r["n"] == n and r["case"] == case
                       and r["path"] == "time-domain"), None)
            tds = (f"{td['seconds']:6.2f} ({td['cpu_seconds']:5.2f})" if td
                   else f"{'-':>14}")
            up = f"{td['seconds'] / sp['seconds']:7.1f}x" if td else f"{'-':>8}"
            same = ""
            if td and (td["family"], td["window"]) != (sp["family"], sp["window"]):
                same = f"  (time domain: {td['family']} window {td['window']})"
            print(f"{n:9d} {case:20} {sp['seconds']:6.2f} ({sp['cpu_seconds']:5.2f}) {tds} {up} "
                  f"{'yes' if sp['spectral_used'] else 'no':>5} {sp['family']:9} "
                  f"{sp['kappa']:8.5f} {sp['kappa_cost']:12.2e} {sp['window']:6d}{same}")
    agr = [r for r in rows if r["table"] == "agreement"]
    print("\nkappa_P: spectral (autocorrelation + edge terms) and plain periodogram vs "
          "convolution")
    print(f"{'samples':>9} {'filter':18} {'L':>4} {'kappa_P':>10} {'spectral':>10} "
          f"{'periodogram':>11} {'(L-1)/n':>9} {'ms conv':>8} {'ms spec':>8} {'ms once':>8}")
    for r in agr:
        print(f"{r['n']:9d} {r['filter']:18} {r['window']:4d} {r['kappa_time']:10.6f} "
              f"{r['rel_spectral']:10.1e} {r['rel_periodogram']:11.1e} "
              f"{(r['window'] - 1) / r['n']:9.1e} {r['ms_time']:8.3f} {r['ms_spectral']:8.3f} "
              f"{r['ms_once']:8.1f}")
    fr = [r for r in rows if r["table"] == "front"]
    if fr:
        print("\ncompute_front (three families, order 1): seconds wall (CPU)")
        print(f"{'samples':>9} {'path':12} {'seconds':>15} {'points':>6} {'designs':>7} "
              f"{'best rmse':>10}")
        for r in fr:
            print(f"{r['n']:9d} {r['path']:12} {r['seconds']:7.2f} ({r['cpu_seconds']:5.2f}) "
                  f"{r['points']:6d} {r['evaluations']:7d} {r['best_rmse']:10.5g}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="up to 1e5 samples, one run each")
    ap.add_argument("--no-time-domain", action="store_true",
                    help="only the spectral path (the time-domain one takes minutes at 1e6)")
    args = ap.parse_args(argv)
    sizes = (2_000, 10_000, 100_000) if args.quick else (2_000, 10_000, 100_000, 1_000_000)
    rows = (tuning_times(sizes, time_domain=not args.no_time_domain,
                         repeat=1 if args.quick else 2) + agreement(sizes)
            + front_times(sizes, time_domain=not args.no_time_domain))
    np.set_printoptions(precision=3)
    _print(rows)


if __name__ == "__main__":
    main()
