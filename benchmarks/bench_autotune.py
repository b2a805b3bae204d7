"""Automatic tuning (thesis 3.4): Tables 3.8-3.10 side by side, speed, and PyNumDiff.

Run by hand:  /tmp/venv/bin/python benchmarks/bench_autotune.py [--quick] [--pynumdiff-only]
              [--causal-only]   (the non-causal rtsdiff reference alone takes ~2 min)

1. The tuned first- and second-derivative filters of the three families on the shipped example
   (0.4 s, 2000 samples) and its 10 s version, with the thesis' numbers (lab data) beside ours
   (synthetic replica): delay and window in samples, cutoff in rad/s, SNRout and SBR in dB
   (section 3.3.1 definitions), tuning time.
2. Our tuner against ``pynumdiff.optimize`` (no truth for either; PyNumDiff with its
   recommended ``bandlimit``-based tvgamma) on the shipped example and two PyNumDiff simulated
   problems: derivative RMSE against the truth and wall time.  Ours is causal and compared at
   its reported delay (truth shifted by the delay).  PyNumDiff's causal methods (forward
   Kalman filter, backward difference, kerneldiff/savgoldiff run causally with their known
   delay) are the targets; its smoothers (rtsdiff, butterdiff) are shown for reference.  Every
   causal method is also scored at zero delay and at the best constant shift (uses the truth,
   marked).  One line per problem says whether "RMSE no worse than the best causal PyNumDiff
   method" holds.
"""

from __future__ import annotations

import sys
import time
import warnings

import numpy as np

import orthodiff as od
from orthodiff import metrics
from orthodiff.tuning import AutotuneWarning, autotune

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
                      f"{r.kappa_cost:8.1e} {sec:6.2f}")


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


# --------------------------------------------------------------------- PyNumDiff, causal ones
#
# PyNumDiff 0.3, read method by method:
#   causal as is   kalman_filter (the forward pass): rtsdiff's constant-derivative model run
#                  forward only (rtsdiff itself always adds the RTS backward pass, also with
#                  forwardbackward=False, so it is a smoother); finitediff order 1 read one
#                  sample late (the backward difference, no parameter: its iterations
#                  integrate over the whole record)
#   causal with    kerneldiff (uniform/gaussian/friedrichs/median kernel, num_iterations
#   a known delay  passes, then the central difference) and savgoldiff (savgol_filter, then a
#                  gaussian smoothing) are finite centred windows: run causally their output
#                  is the centred one D samples late, D = half the total support, known from
#                  the parameters (no truth): D = iters*(w-1)/2 + 1, resp. (w-1)/2 + (s-1)/2
#   not causal     rtsdiff (RTS pass), butterdiff (sosfiltfilt; no filtfilt=False option in
#                  0.3), polydiff, splinediff, spectraldiff, rbfdiff, waveletdiff,
#                  tvrdiff/robustdiff/lineardiff/smooth_acceleration (need cvxpy),
#                  iterative_velocity


def kalman_forward(x, dt, order, log_qr_ratio, axis=0):
    """rtsdiff's model and parameters (pynumdiff 0.3), forward Kalman pass only: causal."""
    from pynumdiff.kalman_smooth import kalman_filter
    from scipy.linalg import expm

    q = 10 ** int(log_qr_ratio / 2)  # the split rtsdiff uses
    r = q / 10**log_qr_ratio
    A_c = np.diag(np.ones(order), 1)
    Q_c = np.zeros(A_c.shape)
    Q_c[-1, -1] = q
    C = np.zeros((1, order + 1))
    C[0, 0] = 1
    M = np.block([[A_c, Q_c], [np.zeros(A_c.shape), -A_c.T]])
    eM = expm(M * dt)
    A_d = eM[:order + 1, :order + 1]
    Q_d = eM[:order + 1, order + 1:] @ A_d.T
    x0 = np.zeros(order + 1)
    x0[0] = x[0]
    post = kalman_filter(np.asarray(x, float), x0, 100 * np.eye(order + 1), A_d, Q_d, C,
                         np.array([[r]]), save_P=False)
    return post[:, 0], post[:, 1]


def backward_difference(x, dt):
    """pynumdiff.finitediff(order=1) read one sample late: (x[k] - x[k-1]) / dt."""
    import pynumdiff

    _, dx = pynumdiff.finitediff(x, dt, order=1)
    return x, np.r_[np.nan, dx[:-1]]


def _pynumdiff_methods():
    """(label, function, causal, delay_samples(params, n) or None for run-as-is)."""
    import pynumdiff
    import pynumdiff.optimize as pno

    space, bnds = pno.method_params_and_bounds[pynumdiff.rtsdiff]
    pno.method_params_and_bounds[kalman_forward] = (
        {k: v for k, v in space.items() if k != "forwardbackward"}, bnds)

    def kern_delay(p, n):
        w = p["window_size"] + (p["window_size"] % 2 == 0)
        return p.get("num_iterations", 1) * (w - 1) // 2 + 1

    def savgol_delay(p, n):
        deg = p["degree"]
        w = int(np.clip(p["window_size"], deg + 1 + deg % 2, n - 1 + n % 2))
        w += w % 2 == 0
        s = min(p["smoothing_win"], n - 1 + n % 2)
        s += s % 2 == 0
        return (w - 1) // 2 + (s - 1) // 2

    return [("kalman_filter (forward)", kalman_forward, True, lambda p, n: 0),
            ("finitediff o1 backward", backward_difference, True, None),
            ("kerneldiff, D late", pynumdiff.kerneldiff, True, kern_delay),
            ("savgoldiff, D late", pynumdiff.savgoldiff, True, savgol_delay),
            ("rtsdiff", pynumdiff.rtsdiff, False, None),
            ("butterdiff (filtfilt)", pynumdiff.butterdiff, False, None)]


def _rmse(est, tr, mask):
    e = (est - tr)[mask]
    return float(np.sqrt(np.mean(e**2)))


def _shift_scan(est, truth, ts, mask, dmax):
    """Best constant shift d in [0, dmax] samples (0.1-sample grid): uses the truth."""
    ds = np.arange(0.0, dmax + 1e-9, 0.1)
    vals = [_rmse(est, truth(d * ts), mask) for d in ds]
    i = int(np.argmin(vals))
    return vals[i], float(ds[i])


OURS = (("all", "risk"), ("all", "auto"), ("all", 0.99))  # the first is the headline


def versus_pynumdiff(noncausal: bool = True):
    try:
        import pynumdiff  # noqa: F401
        from pynumdiff.optimize import optimize
    except ImportError:  # pragma: no cover
        print("pynumdiff not installed; skipping the comparison")
        return
    print("\n== against pynumdiff.optimize (no truth for either; PyNumDiff tvgamma from its "
          "bandlimit guideline) ==")
    print("RMSE of the first derivative on samples [k0, n - 2.5 %) where every estimate is "
          "defined (k0 >= 2.5 %).\n"
          "  @own  : ours at its REPORTED delay; causal PyNumDiff at its own delay (Kalman "
          "filter 0, backward difference 0.5 sample, FIR methods run causally D samples late, "
          "D from their parameters); non-causal methods unshifted.  No truth used.\n"
          "  @0    : the estimate taken as the derivative at the current sample.\n"
          "  @best : at the best constant shift d (0.1-sample grid) -- USES THE TRUTH, for "
          "fairness only.\n"
          "  C = causal, NC = non-causal smoother (reference, not a target)")
    methods = _pynumdiff_methods()
    if not noncausal:
        methods = [m for m in methods if m[2]]
    verdicts = []
    for name, y, ts, truth, band in _pynumdiff_problems():
        n = y.size
        e = int(0.025 * n)
        rows = []  # (label, causal, est, own_delay_samples, seconds, note)
        for fam, kap in OURS:
            t0 = time.perf_counter()
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", AutotuneWarning)
                    r = autotune(y, ts, order=1, family=fam, kappa=kap, center=True)
            except ValueError as exc:
                rows.append((f"ours {fam} kappa={kap}", True, None, 0, 0.0,
                             f"no solution: {str(exc)[:60]}..."))
                continue
            sec = time.perf_counter() - t0
            r = r.best if hasattr(r, "best") else r
            est = r.filter.apply(y)
            rows.append((f"ours kappa={kap} -> {r.family}", True, est, r.delay_samples, sec,
                         f"k={r.kappa:.4g} L={r.window} D={r.delay_samples:.1f}"))
        for label, fn, causal, dly in methods:
            t0 = time.perf_counter()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                if fn is backward_difference:
                    p = {}
                else:
                    p, _ = optimize(fn, y, ts, bandlimit=band, parallel=False)
                _, dx = fn(y, ts, **p)
            sec = time.perf_counter() - t0
            ps = ", ".join(f"{k}={float(v):.3g}" if isinstance(v, (float, np.floating))
                           else f"{k}={v}" for k, v in p.items())
            if fn is backward_difference:
                rows.append((label, True, dx, 0.5, sec, "no parameter"))
            elif causal:
                D = dly(p, n)
                est = np.full(n, np.nan)
                est[D:] = dx[:n - D]  # the causal run: the centred output D samples late
                rows.append((label, True, est, float(D), sec, f"{ps} D={D}"))
            else:
                rows.append((label, False, dx, 0.0, sec, ps))
        k0 = e
        for _, _, est, _, _, _ in rows:
            if est is not None:
                bad = np.flatnonzero(~np.isfinite(est[:n - e]))
                if bad.size:
                    k0 = max(k0, int(bad[-1]) + 1)
        mask = np.zeros(n, bool)
        mask[k0:n - e] = True
        print(f"\n-- {name}: {n} samples, ts={ts:g} s, PyNumDiff bandlimit {band:g} Hz, "
              f"scored on samples [{k0}, {n - e}) --")
        print(f"{'method':28s} {'':2s} {'@own':>9s} {'@0':>9s} {'@best*':>9s} {'d*':>6s} "
              f"{'wall s':>7s}  notes")
        scores = []
        for label, causal, est, own, sec, note in rows:
            if est is None:
                print(f"{label:28s} {'C':2s} {'-':>9s} {'-':>9s} {'-':>9s} {'-':>6s} "
                      f"{sec:7.2f}  {note}")
                continue
            at_own = _rmse(est, truth(own * ts), mask)
            at0 = _rmse(est, truth(0.0), mask)
            if causal:
                best, dbest = _shift_scan(est, truth, ts, mask, min(k0, 3 * own + 30))
                bs, ds = f"{best:9.4g}", f"{dbest:6.1f}"
            else:
                best, bs, ds = np.nan, f"{'-':>9s}", f"{'-':>6s}"
            print(f"{label:28s} {'C' if causal else 'NC':2s} {at_own:9.4g} {at0:9.4g} {bs} {ds} "
                  f"{sec:7.2f}  {note}")
            scores.append((label, causal, at_own, best, sec))
        ours = [s for s in scores if s[0].startswith("ours")]
        theirs = [s for s in scores if s[1] and not s[0].startswith("ours")]
        if ours and theirs:
            head = ours[0] if ours[0][0].startswith(f"ours kappa={OURS[0][1]}") else None
            if head is None:
                verdicts.append((name, "headline configuration found no solution"))
                continue
            b_own = min(theirs, key=lambda s: s[2])
            b_best = min(theirs, key=lambda s: s[3])
            ok = head[2] <= b_own[2]
            line = (f"target 'RMSE no worse than the best causal PyNumDiff method' on {name}: "
                    f"{'HOLDS' if ok else 'FAILS'} -- ours ({head[0]}) {head[2]:.4g} at its "
                    f"reported delay vs {b_own[0]} {b_own[2]:.4g} at its own delay "
                    f"(with the truth, best shifts: ours {head[3]:.4g}, best causal "
                    f"{b_best[0]} {b_best[3]:.4g}); tuning {head[4]:.2f} s")
            print(line)
            verdicts.append((name, line))
    print("\n== verdicts ==")
    for _, v in verdicts:
        print(" ", v)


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
    print("  kappa='risk' (cheap warm-started scan of KAPPA_RISK_FACTORS + one full tuning at "
          "the kappa of least risk, order 1):")
    for fam in ("hermite", "laguerre", "jacobi", "all"):
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", AutotuneWarning)
            autotune(sig.y, sig.ts, order=1, family=fam, kappa="risk", center=True)
        print(f"  {fam:9s} order 1: {time.perf_counter() - t0:6.2f} s")


if __name__ == "__main__":
    quick = "--quick" in sys.argv
    if "--pynumdiff-only" not in sys.argv:
        speed()
        tables(quick)
    versus_pynumdiff(noncausal="--causal-only" not in sys.argv)
