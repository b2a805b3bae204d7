"""The delay/accuracy front (issue 11, items 2 and 4): its cost, and its picks against a causal
Savitzky-Golay filter chosen the same way, at equal delay.

Run by hand:  /tmp/venv/bin/python benchmarks/bench_front.py [--quick]

1. Cost: ``autotune(family="all")`` on the shipped example (2,000 samples) and the time of its
   front (computed lazily on first access of ``res.front``), orders 1 and 2.
2. Accuracy at equal delay, no truth used by either side: for each problem and order, the
   delay ``d0`` of autotune's default choice (``kappa=0.99``, ``family="all"``), then at the
   budgets d0, 2 d0 and 3 d0 the front's ``pick(max_delay=...)`` against the causal
   Savitzky-Golay filter of smallest estimated RMSE within the same budget.  The
   Savitzky-Golay filters are ``scipy.signal.savgol_coeffs(W, p, deriv=n, pos=W-1-k)``
   (the fit over the last W samples evaluated k samples back: delay k samples, k = 0 the
   window end) over a grid of windows W, orders p in n..n+3 and delays k, each scored by
   :func:`orthodiff.tuning.derivative_rmse` with the same agreement rule as the front
   (:class:`orthodiff.tuning.front.ErrorEstimate`).  Columns: relative RMSE against the truth
   (RMSE over the samples valid for both filters compared, i.e. after the longer warm-up, and
   without windows spanning an impulse of the truth, divided by the RMS of the true derivative
   over the record), the delay in samples actually used (<= budget).  Columns ours*, SG*: the
   best of each side's candidates chosen WITH the truth (reference only, each over its own
   valid samples).
"""

from __future__ import annotations

import math
import sys
import time
import warnings

import numpy as np
from scipy.signal import savgol_coeffs

import orthodiff as od
from orthodiff.discrete.fir import FIRFilter
from orthodiff.tuning.front import AGREEMENT, ErrorEstimate, compute_front

warnings.simplefilter("ignore", od.OrthodiffWarning)


def problems(quick: bool):
    E = od.examples
    out = [("two_sines", E.two_sines()), ("two_sines 10 dB", E.two_sines(snr_db=10)),
           ("damped_step", E.damped_step()), ("two_tones", E.two_tones())]
    if not quick:
        out += [("swept_sine", E.swept_sine()), ("two_tones 10 dB", E.two_tones(snr_db=10)),
                ("damped_step 10 dB", E.damped_step(snr_db=10))]
    return out


def _mask(sig, f, order):
    if hasattr(sig, "valid"):
        return sig.valid(order, f.delay, f.window)
    m = np.zeros(sig.y.size, dtype=bool)
    m[f.window - 1:] = True
    return m


def true_rel(sig, f, order, other=None):
    """RMSE of filter f's estimate at its delay over the samples valid for f (and for the
    filter ``other`` it is compared with: the same samples for both), relative to the RMS of
    the true derivative over the whole record (one reference per problem)."""
    m = _mask(sig, f, order)
    if other is not None:
        m &= _mask(sig, other, order)
    est = f.apply(sig.y)
    tr = sig.derivative(order, f.delay)
    ref = float(np.sqrt(np.mean(sig.derivative(order) ** 2)))
    return float(np.sqrt(np.mean((est[m] - tr[m]) ** 2)) / ref)


def savgol_candidates(sig, order, max_delay_samples, est):
    """(delay_samples, rmse, filter) of causal SG filters with delay <= max_delay_samples."""
    n = sig.y.size
    out = []
    Ws = sorted({int(round(v)) for v in np.geomspace(order + 2, n // 4, 40)})
    kmax = int(math.ceil(max_delay_samples))
    for W in Ws:
        for p in range(order, order + 4):
            if p >= W:
                continue
            for k in range(0, min(W - 1, kmax) + 1):
                c = savgol_coeffs(W, p, deriv=order, delta=sig.ts, pos=W - 1 - k, use="dot")
                f = FIRFilter(taps=c[::-1], ts=sig.ts, order=order, delay=k * sig.ts)
                r, q = est.estimates(est.response(f), f.delay)
                if max(r / q, q / r) <= AGREEMENT:
                    out.append((k, r, f, p))
    return out


def cost():
    print("== cost: autotune(family='all') and its front, shipped example (2000 samples); "
          "wall and CPU seconds ==")
    s = od.examples.two_sines()
    od.autotune(s.y, s.ts, family="hermite").pick()  # imports
    for order in (1, 2):
        t0, c0 = time.perf_counter(), time.process_time()
        r = od.autotune(s.y, s.ts, order=order, family="all")
        t1, c1 = time.perf_counter(), time.process_time()
        fr = r.front
        t2, c2 = time.perf_counter(), time.process_time()
        print(f"order {order}: autotune {t1 - t0:.2f} s (CPU {c1 - c0:.2f}), front "
              f"{t2 - t1:.2f} s (CPU {c2 - c1:.2f}; {fr.evaluations} designs, {len(fr)} on the "
              f"front), total {t2 - t0:.2f} s (CPU {c2 - c0:.2f})")


def versus_savgol(quick: bool):
    print("\n== front pick vs causal Savitzky-Golay at equal delay (relative RMSE vs truth; "
          "no truth used in the choices) ==")
    print(f"{'problem':18s} {'n':>2s} {'budget':>7s} | {'ours':>7s} {'d':>6s} {'fam':>8s} | "
          f"{'SG':>7s} {'d':>4s} {'W,p':>7s} | {'ours*':>6s} {'SG*':>6s}")
    for name, sig in problems(quick):
        for order in (1, 2):
            try:
                r = od.autotune(sig.y, sig.ts, order=order, family="all")
                front = r.front
                d0 = max(r.delay_samples, 1.0)
            except ValueError as exc:  # no design meets (3.30b,c): the front alone
                r = None
                front = compute_front(sig.y, sig.ts, order)
                d0 = max(front.pick().delay_samples, 1.0)
                print(f"{name:18s} {order:2d} autotune refused ({str(exc)[:60]}...); budgets "
                      "from the front's smallest estimate")
            est = ErrorEstimate(sig.y, sig.ts, order)
            sg = savgol_candidates(sig, order, 3 * d0, est)
            fr_true = [(p.delay_samples, true_rel(sig, p.filter, order)) for p in front]
            for mult in (1, 2, 3):
                b = mult * d0
                try:
                    p = front.pick(max_delay_samples=b)
                except ValueError:
                    p = None
                within = [c for c in sg if c[0] <= b + 1e-9]
                f = min(within, key=lambda c: c[1])[2] if within else None
                if p is not None:
                    ours = true_rel(sig, p.filter, order, f)
                    dp, fam = p.delay_samples, p.family
                else:
                    ours, dp, fam = math.nan, math.nan, "-"
                if within:
                    k, _, f, pp = min(within, key=lambda c: c[1])
                    sgv, W = true_rel(sig, f, order, p.filter if p is not None else None), f.window
                    sg_txt = f"{sgv:7.3f} {k:4d} {W:4d},{pp}"
                    sg_star = min(true_rel(sig, c[2], order) for c in within[:: max(1, len(
                        within) // 400)])
                else:
                    sg_txt, sg_star = f"{'-':>7s} {'-':>4s} {'-':>4s}", math.nan
                ours_star = min((t for d, t in fr_true if d <= b + 1e-9), default=math.nan)
                tag = " (default)" if mult == 1 else ""
                print(f"{name:18s} {order:2d} {b:7.1f} | {ours:7.3f} {dp:6.1f} {fam:>8s} | "
                      f"{sg_txt}    | {ours_star:6.3f} {sg_star:6.3f}{tag}")
            if r is not None:
                dflt = true_rel(sig, r.filter, order)
                print(f"{'':18s} {'':2s} autotune default: {dflt:.3f} at {r.delay_samples:.1f} "
                      f"samples ({r.family})")


if __name__ == "__main__":
    quick = "--quick" in sys.argv
    cost()
    versus_savgol(quick)
