"""Automatic tuning: delay against error over hard problems (issue 11), and the earlier
sections (Tables 3.8-3.10, speed, PyNumDiff's causal methods).

Run by hand (a few minutes; pynumdiff is a ``bench`` extra):

    python benchmarks/bench_autotune.py                         # every problem
    python benchmarks/bench_autotune.py --list                  # the problems
    python benchmarks/bench_autotune.py --problems swept_sine,two_tones_d2 [--no-pynumdiff]
    python benchmarks/bench_autotune.py --summary-only          # only the summary table
    python benchmarks/bench_autotune.py --legacy [--quick]      # the earlier sections
    python benchmarks/bench_autotune.py --pynumdiff-only [--causal-only]

The issue-11 table (markdown), one per problem and a summary.  Problems: ``od.examples``'
swept_sine, triangle_wave, damped_step, two_tones (first derivative), the low-SNR (10 dB)
two_tones and swept_sine, second derivatives of two_tones and damped_step, the shipped
two_sines (orders 1 and 2) and PyNumDiff's simulated sine and lorenz_x (4 s at 100 Hz,
noise 0.1).  Each row is a method's RMSE against the truth AT ITS OWN DELAY
(``sig.derivative(order, delay)``), on the samples after the longest warm-up of the causal
methods less 2.5 % at each end, with its delay and window in samples:

- ours: ``autotune(family="all")`` by default and with ``kappa="risk"``, and the front's best
  within 1x, 2x and 3x the default's delay (``res.pick(max_delay=k * res.delay)``); the
  tuning time is the autotune call plus the first access of ``res.front``;
- causal Savitzky-Golay: ``savgol_coeffs(w, p, deriv=n, pos=w-1-d)`` on the last w samples
  (delay d samples), w, p and d chosen WITHOUT the truth by our estimate
  ``od.tuning.derivative_rmse`` over a grid, without a delay bound and within each budget;
- a forward (causal) steady-state Kalman filter (constant velocity/acceleration/jerk), r from
  the periodogram's noise floor, the model, q and the effective delay (the shift of smallest
  estimated error) chosen by the same estimate, without the truth;
- PyNumDiff's acausal methods optimised by ``pynumdiff.optimize`` with its tvgamma rule from a
  bandlimit (the highest frequency the generator puts in), effort bounded (``PND_SPACES``:
  few starting points, maxiter 10), at delay 0; first derivatives only;
- the oracle: the best design of our families on a grid (family, N, theta, shape, scale) found
  WITH the truth at a delay <= our default's (our own designs within that delay included).

Targets, printed with their verdicts: (1) our default within 15 % of the oracle's RMSE;
(2) below every causal peer at equal or larger delay; (2b) the front not dominated: at each
budget, the front's pick below every causal peer within the budget.

The earlier sections (``--legacy``):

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

import math
import time
import warnings
from dataclasses import dataclass
from functools import partial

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


# ================================================================ issue 11: delay against error
#
# One table per problem, and a summary over all problems.  Every RMSE is against the truth at
# the method's OWN delay (``sig.derivative(order, delay)``), over one common set of samples per
# problem: after the longest warm-up of the causal methods (their windows; a Kalman filter's
# 1e-4 settling time), less 2.5 % at each end (the edges of the acausal methods).  Jumps of the
# truth (the triangle's corners, the step's x'') count: following them is part of the trade of
# delay against error.  Nothing but the oracle uses the truth.


@dataclass
class Problem:
    key: str  # the command-line name
    label: str
    sig: object  # t, y, x, ts, derivative(order, delay)
    order: int
    band_hz: float  # PyNumDiff's bandlimit (its tvgamma rule): the highest frequency of interest


class _Sampled:
    """A PyNumDiff simulated problem with the interface of ``od.examples``' signals: the truth
    between samples is the cubic spline through PyNumDiff's sampled derivative."""

    def __init__(self, y, x, dx, ts):
        from scipy.interpolate import CubicSpline

        self.y, self.x, self.ts = np.asarray(y, float), np.asarray(x, float), float(ts)
        self.t = np.arange(self.y.size) * self.ts
        self._spline = CubicSpline(self.t, dx)

    def derivative(self, order, delay=0.0):
        if order != 1:
            raise ValueError(f"order={order}: PyNumDiff's problems give the first derivative only")
        return self._spline(self.t - delay)


def _pnd(fn, **kw):
    from pynumdiff.utils import simulate

    y, x, dx = getattr(simulate, fn)(duration=4, dt=0.01, noise_parameters=(0, 0.1),
                                     random_seed=1, **kw)
    return _Sampled(y, x, dx, 0.01)


def _problem_makers():
    ex = od.examples
    tri = ex.triangle_wave()
    f_tri = tri.chirp * tri.duration / math.pi  # instantaneous frequency of sin(c t^2) at the end
    return {
        "swept_sine": lambda: Problem("swept_sine", "swept sine 2-62 Hz, 40 dB", ex.swept_sine(),
                                      1, 62.0),
        "triangle_wave": lambda: Problem("triangle_wave", "triangle wave, 20 dB", tri, 1,
                                         round(f_tri, 2)),
        "damped_step": lambda: Problem("damped_step", "damped 2nd-order step, 30 dB",
                                       ex.damped_step(), 1, 12.0),
        "two_tones": lambda: Problem("two_tones", "two tones (non-periodic), 30 dB",
                                     ex.two_tones(), 1, 40.84),
        "two_tones_10db": lambda: Problem("two_tones_10db", "two tones, low SNR 10 dB",
                                          ex.two_tones(snr_db=10.0), 1, 40.84),
        "swept_sine_10db": lambda: Problem("swept_sine_10db", "swept sine, low SNR 10 dB",
                                           ex.swept_sine(snr_db=10.0), 1, 62.0),
        "two_tones_d2": lambda: Problem("two_tones_d2", "two tones, 2nd derivative, 30 dB",
                                        ex.two_tones(), 2, 40.84),
        "damped_step_d2": lambda: Problem("damped_step_d2", "damped step, 2nd derivative",
                                          ex.damped_step(), 2, 12.0),
        "two_sines": lambda: Problem("two_sines", "shipped example two_sines, 27 dB",
                                     ex.two_sines(), 1, 80.0),
        "two_sines_d2": lambda: Problem("two_sines_d2", "two_sines, 2nd derivative",
                                        ex.two_sines(), 2, 80.0),
        "pynumdiff_sine": lambda: Problem("pynumdiff_sine", "PyNumDiff sine (4 s, 100 Hz)",
                                          _pnd("sine"), 1, 1.7),
        "pynumdiff_lorenz_x": lambda: Problem("pynumdiff_lorenz_x", "PyNumDiff lorenz_x",
                                              _pnd("lorenz_x"), 1, 2.0),
    }


#: Relative RMSE of our default choice to the oracle's that counts as "within target".
ORACLE_TARGET = 1.15
#: The delay budgets of the front, in multiples of the default choice's delay.
BUDGETS = (1, 2, 3)


@dataclass
class Row:
    label: str
    kind: str  # "ours", "front", "causal", "acausal", "oracle"
    est: np.ndarray | None
    delay: float = 0.0  # seconds
    window: int | None = None  # samples (an IIR filter: its settling length)
    seconds: float | None = None
    note: str = ""
    filt: object = None
    rmse: float = math.nan


def _geomints(lo, hi, ratio):
    """Whole numbers from lo to hi (both kept), about ``ratio`` apart."""
    if hi < lo:
        return []
    out, v = [], float(lo)
    while v < hi:
        out.append(int(round(v)))
        v = max(v * ratio, v + 1)
    out.append(int(hi))
    return sorted(set(out))


def _front_filter(p):
    """The filter of a point of ``res.front`` / of ``res.pick`` (or the object itself)."""
    return getattr(p, "filter", p)


def _ours(prob):
    """autotune (family="all") by default and with kappa="risk", and the front's picks."""
    y, ts, n = prob.sig.y, prob.sig.ts, prob.order
    rows, default = [], None
    for label, kw in (("ours: default", {}), ("ours: kappa='risk'", {"kappa": "risk"})):
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", od.OrthodiffWarning)
                res = od.autotune(y, ts, order=n, family="all", **kw)
        except ValueError as exc:
            rows.append(Row(label, "ours", None, seconds=time.perf_counter() - t0,
                            note=f"NO ANSWER: {str(exc)[:90]}..."))
            continue
        sec = time.perf_counter() - t0
        f = res.filter
        bits = [f"{res.family}", f"kappa={res.kappa:.5g}"]
        rm = getattr(res, "rmse", None)
        if rm is not None:
            iv = getattr(res, "rmse_interval", None)
            bits.append(f"est. RMSE {rm:.4g}" + (f" [{iv[0]:.3g}, {iv[1]:.3g}]" if iv else ""))
        relaxed = getattr(res, "relaxed", None)
        if relaxed:
            bits.append("relaxed " + ", ".join(
                f"{k} {_f(v.get('requested'), '.3g')} -> {_f(v.get('reached'), '.3g')} "
                f"{v.get('unit', '')}".rstrip() for k, v in relaxed.items()))
        if caught:
            bits.append(f"{len(caught)} warning(s)")
        rows.append(Row(label, "ours", f.apply(y), f.delay, f.window, sec, "; ".join(bits), f))
        if default is None:
            default = res
    if default is None:
        return rows, None
    D = default.filter.delay
    wired = hasattr(default, "pick")
    t0 = time.perf_counter()
    if wired:
        front = default.front  # computed lazily on first access: timed here
    else:
        try:
            from orthodiff.tuning.front import compute_front
        except ImportError:
            for k in BUDGETS:
                rows.append(Row(f"ours: front best <= {k}x", "front", None,
                                note="n/a: the front (h11-front) not merged"))
            return rows, default
        front = compute_front(y, ts, n, results=tuple(default))
    how = time.perf_counter() - t0
    pick = default.pick if wired else front.pick
    for k in BUDGETS:
        p = pick(max_delay=k * D)
        f = _front_filter(p)
        note = _front_note(p)
        if not wired:
            note += "; res.pick not wired yet: compute_front(results=res)"
        rows.append(Row(f"ours: front best <= {k}x", "front", f.apply(y), f.delay, f.window,
                        how, note, f))
    return rows, default


def _front_note(p):
    bits = []
    fam = getattr(p, "family", None)
    if fam is not None:
        bits.append(str(fam))
    if getattr(p, "N", None) is not None:
        bits.append(f"N={p.N}, theta {getattr(p, 'theta_mode', '')}".rstrip())
    txt = getattr(p, "shape_text", None)
    if txt is not None:
        bits.append(txt() if callable(txt) else str(txt))
    rm = getattr(p, "rmse", None)
    if rm is not None:
        bits.append(f"est. RMSE {rm:.4g}")
    return "; ".join(bits)


def _rmse_est(filt, y):
    return od.tuning.derivative_rmse(filt, y)


def _savgol(prob, budgets_s, max_window):
    """Causal Savitzky-Golay: ``savgol_coeffs(w, p, deriv=n, pos=w-1-d)`` applied to the last w
    samples (the polynomial fit evaluated d samples back, d = 0 the newest sample); window w,
    polyorder p and d chosen by our truth-free estimate ``derivative_rmse`` over a grid (w
    geometric, p = n..n+4, d/(w-1) in {0, 1/8, 1/4, 3/8, 1/2}), for each delay budget."""
    from scipy.signal import savgol_coeffs

    y, ts, n = prob.sig.y, prob.sig.ts, prob.order
    t0 = time.perf_counter()
    cands = []
    for p in range(n, n + 5):
        for w in _geomints(p + 2, max_window, 1.12):
            for d in sorted({round(fr * (w - 1)) for fr in (0, 1 / 8, 1 / 4, 3 / 8, 1 / 2)}):
                c = savgol_coeffs(w, p, deriv=n, delta=ts, pos=w - 1 - d, use="dot")
                f = od.FIRFilter(taps=c[::-1].copy(), ts=ts, order=n, delay=d * ts)
                cands.append((_rmse_est(f, y), f, p))
    sec = time.perf_counter() - t0
    picks = []
    for label, budget in budgets_s:
        ok = [c for c in cands if budget is None or c[1].delay <= budget * (1 + 1e-9)]
        if ok:
            picks.append((label, min(ok, key=lambda c: c[0])))
    rows = []
    for label, (r, f, p) in _distinct(picks):
        rows.append(Row(f"savgol causal{label}", "causal", f.apply(y), f.delay, f.window, sec,
                        f"w={f.window} p={p}; est. RMSE {r:.4g}", f))
    return rows, cands


def _savgol_truth(prob, cands, budgets_s, mask):
    """Reference only: the causal Savitzky-Golay candidates of the same grid chosen WITH the
    truth within each budget (how much the truth-free choice of the peer loses)."""
    sig, y, n = prob.sig, prob.sig.y, prob.order
    L0 = int(np.argmax(mask)) + 1
    scored = []
    for _, f, p in cands:
        if f.window <= L0:
            e = (f.apply(y) - sig.derivative(n, f.delay))[mask]
            scored.append((float(np.sqrt(np.mean(e * e))), f, p))
    picks = []
    for label, budget in budgets_s:
        ok = [c for c in scored if c[1].delay <= budget * (1 + 1e-9)]
        if ok:
            picks.append((label, min(ok, key=lambda c: c[0])))
    return [Row(f"savgol causal, truth-tuned{label}", "reference", f.apply(y), f.delay, f.window,
                None, f"w={f.window} p={p}; chosen WITH the truth (reference, not a target)", f)
            for label, (r, f, p) in _distinct(picks)]


# ------------------------------------------------------------------ forward Kalman filter
class SteadyKalman:
    """Forward (causal) steady-state Kalman filter of the n-th integrator chain: states
    ``(x, x', ..., x^(m))``, ``x^(m)`` a Wiener process of intensity q (m = 1: constant
    velocity, 2: constant acceleration, 3: constant jerk), measurement noise variance r.
    Discretised exactly (Van Loan); the gain is the steady-state one (discrete Riccati
    equation), so the filter is LTI: ``x_k|k = F x_k-1|k-1 + K y_k``, ``F = (I - K C) A``.
    Estimates the ``order``-th state; the estimate is taken as the derivative at
    ``t_k - delay`` (``delay`` chosen by the caller).  Duck-types what derivative_rmse needs
    (``frequency_response``, ``order``, ``ts``, ``delay``)."""

    def __init__(self, m, q, r, ts, order, delay=0.0):
        from scipy.linalg import expm, solve_discrete_are

        self.m, self.q, self.r, self.ts, self.order, self.delay = m, q, r, ts, order, delay
        Ac = np.diag(np.ones(m), 1)
        Qc = np.zeros((m + 1, m + 1))
        Qc[-1, -1] = q
        M = np.block([[-Ac, Qc], [np.zeros_like(Ac), Ac.T]]) * ts
        eM = expm(M)
        A = eM[m + 1:, m + 1:].T
        Q = A @ eM[:m + 1, m + 1:]
        Q = (Q + Q.T) / 2
        C = np.zeros((1, m + 1))
        C[0, 0] = 1.0
        P = solve_discrete_are(A.T, C.T, Q, np.array([[r]]))
        K = P @ C.T / (C @ P @ C.T + r)[0, 0]
        self.K = K[:, 0]
        self.F = (np.eye(m + 1) - K @ C) @ A
        rho = max(abs(np.linalg.eigvals(self.F)))
        self.settle = int(math.ceil(math.log(1e-4) / math.log(rho))) if rho < 1 else 10**9

    def with_delay(self, delay):
        new = object.__new__(SteadyKalman)
        new.__dict__.update(self.__dict__)
        new.delay = delay
        return new

    def frequency_response(self, w):
        w = np.asarray(w, float)
        zinv = np.exp(-1j * w * self.ts)
        eye = np.eye(self.m + 1)
        M = eye[None] - self.F[None] * zinv[:, None, None]
        X = np.linalg.solve(M, np.broadcast_to(self.K, (w.size, self.m + 1))[..., None])
        return X[:, self.order, 0]

    def low_frequency_delay(self):
        """Group delay of the n-th state's response at 1e-3 of Nyquist (seconds)."""
        w = np.array([1e-3, 1.001e-3]) * math.pi / self.ts
        ph = np.unwrap(np.angle(self.frequency_response(w)))
        return float(-(ph[1] - ph[0]) / (w[1] - w[0]))

    def apply(self, y):
        x = np.zeros(self.m + 1)
        x[0] = y[0]
        out = np.empty(y.size)
        F, K, i = self.F, self.K, self.order
        for k, v in enumerate(y):
            x = F @ x + K * v
            out[k] = x[i]
        return out


class DelayScan:
    """``derivative_rmse(filt, y)`` of one filter response at many delays at once (the
    periodogram, noise level and derivative power computed once, the delay entering only the
    phase of the ideal response ``(i w)^n e^(-i w d)``); :meth:`check` compares it with
    ``od.tuning.derivative_rmse`` (the benchmark stops if they differ)."""

    def __init__(self, y, ts, order):
        from orthodiff.tuning.measures import noise_floor

        y = np.asarray(y, float)
        n = y.size
        Y, floor, w = noise_floor(y - y.mean())
        sw2 = float(np.sum(w * w))
        self.P, self.s2, self.n, self.order = Y / sw2, floor / sw2, n, order
        self.wt = np.full(Y.size, 2.0)
        self.wt[0] = 1.0
        if n % 2 == 0:
            self.wt[-1] = 1.0
        self.om = 2 * math.pi * np.fft.rfftfreq(n, ts)
        self.power = od.tuning.derivative_power(y, ts, order)
        self.y = y

    def __call__(self, H, delays):
        """Estimated RMSE of the response H (at ``self.om``) for each delay (seconds)."""
        H2 = np.abs(H) ** 2
        Dm = (1j * self.om) ** self.order
        base = np.dot(self.wt, H2 * (self.P - self.s2) + self.s2 * H2) / self.n
        ph = np.exp(1j * np.outer(np.asarray(delays, float), self.om))  # conj(e^{-i w d})
        cross = (ph * (H * np.conj(Dm) * (self.P - self.s2) * self.wt)).real.sum(1) / self.n
        R = base - 2 * cross
        noise = self.s2 * np.dot(self.wt, H2) / self.n
        return np.sqrt(np.maximum(np.maximum(R + self.power, noise), 0.0))

    def check(self, filt):
        a = float(self(filt.frequency_response(self.om), [filt.delay])[0])
        b = od.tuning.derivative_rmse(filt, self.y)
        if not abs(a - b) <= 1e-6 * abs(b):
            raise SystemExit(f"DelayScan {a!r} != derivative_rmse {b!r}: update the benchmark")
        return b


def _kalman(prob, budgets_s, dmax):
    """Forward Kalman filters (constant velocity / acceleration / jerk models, m = n..n+1
    integrators beyond the derivative wanted, at least 1), tuned without the truth: r = the
    white-noise variance estimated from the periodogram's upper half (noise_floor), q on a
    half-decade grid over 12 decades and the model by the smallest estimated RMSE
    (derivative_rmse) at the delay of smallest estimated RMSE (the effective delay, scanned
    in [0, dmax] on a 0.1-sample grid); the low-frequency group delay is shown in the note."""
    y, ts, n = prob.sig.y, prob.sig.ts, prob.order
    t0 = time.perf_counter()
    scan = DelayScan(y, ts, n)
    r = scan.s2  # the white-noise variance per sample
    delays = np.arange(0.0, dmax / ts + 1e-9, 0.1) * ts
    best = {label: None for label, _ in budgets_s}
    for m in sorted({max(n, 1), n + 1}):
        qref = od.tuning.derivative_power(y, ts, m + 1) * ts + 1e-300
        for e in np.arange(-6.0, 6.01, 0.5):
            try:
                kf = SteadyKalman(m, qref * 10**e, r, ts, n)
            except (np.linalg.LinAlgError, ValueError):
                continue
            if kf.settle > y.size // 4:
                continue
            vals = scan(kf.frequency_response(scan.om), delays)
            for label, budget in budgets_s:
                ok = delays <= (dmax if budget is None else budget) * (1 + 1e-9)
                i = int(np.argmin(np.where(ok, vals, np.inf)))
                if best[label] is None or vals[i] < best[label][0]:
                    best[label] = (float(vals[i]), kf.with_delay(float(delays[i])), m, e)
    sec = time.perf_counter() - t0
    names = {1: "const. velocity", 2: "const. acceleration", 3: "const. jerk"}
    picks = [(label, best[label]) for label, _ in budgets_s if best[label] is not None]
    rows = []
    for label, (v, kf, m, e) in _distinct(picks):
        v = scan.check(kf)
        rows.append(Row(f"kalman forward{label}", "causal", kf.apply(y), kf.delay, kf.settle,
                        sec, f"{names[m]}, q=qref*10^{e:g}, r={r:.3g}; est. RMSE {v:.4g}; "
                        f"low-freq. group delay {kf.low_frequency_delay() / ts:.2f} samples",
                        kf))
    return rows


def _distinct(picks):
    """(label, pick) with picks equal to an earlier one merged into its label."""
    out = []
    for label, p in picks:
        f = p[1]
        for i, (lab0, p0) in enumerate(out):
            if p0[1].delay == f.delay and getattr(p0[1], "window", 0) == getattr(f, "window", 0) \
                    and p0[0] == p[0]:
                out[i] = (lab0 + " = " + label.strip(), p0)
                break
        else:
            out.append((label, p))
    return out


# ------------------------------------------------------------------ PyNumDiff, acausal
#: Bounded search spaces of pynumdiff.optimize (maxiter 10, PyNumDiff's default): the number of
#: starting points is the product of the list lengths times the set sizes.
PND_SPACES = {
    "savgoldiff": {"degree": [2, 3, 5], "window_size": [11, 31, 91],
                   "smoothing_win": [3, 11, 31]},
    "butterdiff": {"filter_order": {2, 4, 8}, "cutoff_freq": [0.01, 0.1, 0.5],
                   "num_iterations": [1]},
    "spectraldiff": {},  # PyNumDiff's default: 32 starts
    "kerneldiff": {"kernel": {"gaussian", "friedrichs"}, "window_size": [5, 15, 51],
                   "num_iterations": [1, 5]},
    "rtsdiff": {"forwardbackward": {True}, "order": {2, 3}, "log_qr_ratio": [3.0, 11.0]},
}


def _pynumdiff_acausal(prob):
    if prob.order != 1:
        return [Row("pynumdiff (all methods)", "acausal", None,
                    note="n/a: PyNumDiff estimates first derivatives only")]
    try:
        import pynumdiff
        from pynumdiff.optimize import optimize
    except ImportError:  # pragma: no cover
        return [Row("pynumdiff", "acausal", None, note="n/a: pynumdiff not installed")]
    y, ts = prob.sig.y, prob.sig.ts
    rows = []
    for name, space in PND_SPACES.items():
        fn = getattr(pynumdiff, name)
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            p, _ = optimize(fn, y, ts, bandlimit=prob.band_hz, parallel=False, maxiter=10,
                            search_space_updates=space)
            _, dx = fn(y, ts, **p)
        sec = time.perf_counter() - t0
        ps = ", ".join(f"{k}={float(v):.3g}" if isinstance(v, (float, np.floating))
                       else f"{k}={v}" for k, v in p.items())
        rows.append(Row(f"pynumdiff {name}", "acausal", np.asarray(dx, float), 0.0, None, sec,
                        ps))
    rows.append(Row("pynumdiff tvrdiff", "acausal", None,
                    note="n/a: needs cvxpy (not installed); splinediff left out: ~100 s"))
    return rows


# ------------------------------------------------------------------ the oracle
def _oracle_designs(order, ts, D, max_window):
    """Our families on a grid: Jacobi alpha, beta in n - 1 + {0.2, 0.5, 1, 2, 3, 5, 8},
    Laguerre alpha in n - 1 + {0.2, 0.5, 1, 2, 3, 5}, Hermite (its default mu); N in {0, 1, 2};
    theta min-delay, and for N >= 1 also two points of more delay (Jacobi theta_min / 2 and 0,
    Laguerre 1.5 and 2 theta_min), 1/3 and 2/3 of the way to delay-free and delay-free; scales
    on a geometric grid up to the delay D."""
    grid = [order - 1 + v for v in (0.2, 0.5, 1, 2, 3, 5, 8)]

    def thetas(make, N, free):
        if N == 0:
            return ["min-delay"]
        t0 = make(theta="min-delay").theta
        # more delay than min-delay (towards the weight's centre), then towards delay-free
        more = [t0 / 2, 0.0] if free == 1.0 else [1.5 * t0, 2 * t0]
        return more + ["min-delay", t0 + (free - t0) / 3, t0 + 2 * (free - t0) / 3,
                       "delay-free"]

    for N in (0, 1, 2):
        for a in grid:
            for b in grid:
                try:
                    ths = thetas(partial(od.Jacobi, alpha=a, beta=b, N=N, T=1.0), N, 1.0)
                except ValueError:
                    continue
                for th in ths:
                    c = od.Jacobi(alpha=a, beta=b, N=N, T=1.0, theta=th).delay
                    hi = max_window if c <= 0 else min(max_window, int(D / c / ts) + 1)
                    for L in _geomints(order + 2, hi, 1.2):
                        yield "jacobi", (a, b, N, th), L * ts
        for a in grid[:6]:
            try:
                ths = thetas(partial(od.Laguerre, alpha=a, N=N, T=1.0), N, 0.0)
            except ValueError:
                continue
            for th in ths:
                c = od.Laguerre(alpha=a, N=N, T=1.0, theta=th).delay
                tmax = D / c if c > 0 else max_window * ts
                for fr in np.geomspace(0.02, 1.0, 18):
                    yield "laguerre", (a, N, th), fr * tmax
        c = od.Hermite(N=N, T=1.0, mu=od.Hermite.default_mu(1.0, N, order)).delay
        for fr in np.geomspace(0.05, 1.0, 18):
            yield "hermite", (N,), fr * D / c


def _polish_jacobi(cands, within, score, order, ts, per_N=2, starts=7, maxfev=120):
    """Nelder-Mead on the TRUE RMSE over (alpha, beta, T, theta) of Jacobi designs (N kept),
    from the ``per_N`` best Jacobi candidates (grid points or our own filters) of each N and
    the next best (``starts`` in all), the delay budget as a wall."""
    from scipy.optimize import minimize

    jac = [c for c in sorted(cands, key=lambda c: c[0]) if math.isfinite(c[0])
           and type(getattr(c[4], "differentiator", None)).__name__ == "Jacobi"]
    # the best starts of each N (N is kept by the polish), then the next best overall
    chosen = [c for N in (0, 1, 2) for c in [c for c in jac
                                              if c[4].differentiator.N == N][:per_N]]
    chosen += [c for c in jac if all(c is not x for x in chosen)][:max(0, starts - len(chosen))]
    out = []
    for c in chosen:
        d = c[4].differentiator
        N, lo = d.N, order - 1
        def make(u, N=N, lo=lo):
            a, b = lo + math.exp(u[0]), lo + math.exp(u[1])
            th = min(max(u[3], 0.0), 1.0) if N >= 1 else "min-delay"
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                return od.Jacobi(alpha=a, beta=b, N=N, T=math.exp(u[2]), theta=th).discretize(
                    ts, order=order)

        def obj(u, make=make):
            try:
                f = make(u)
            except ValueError:
                return math.inf
            return score(f) if within(f) else math.inf

        u0 = [math.log(max(d.alpha - lo, 1e-3)), math.log(max(d.beta - lo, 1e-3)),
              math.log(d.T), float(d.theta)]
        r = minimize(obj, u0, method="Nelder-Mead", options={"maxfev": maxfev, "xatol": 1e-3})
        if math.isfinite(r.fun):
            f = make(r.x)
            out.append((r.fun, "jacobi", ("polished", round(f.differentiator.alpha, 3),
                                          round(f.differentiator.beta, 3), N,
                                          round(f.differentiator.theta, 3)), None, f))
    return out


def _make(fam, shape, T, order):
    if fam == "jacobi":
        a, b, N, th = shape
        return od.Jacobi(alpha=a, beta=b, N=N, T=T, theta=th)
    if fam == "laguerre":
        a, N, th = shape
        return od.Laguerre(alpha=a, N=N, T=T, theta=th)
    (N,) = shape
    return od.Hermite(N=N, T=T, mu=od.Hermite.default_mu(T, N, order))


def _oracle(prob, budgets, mask, own):
    """For each (label, delay budget): the best of our families on the grid of
    _oracle_designs with delay <= the budget, scored by the TRUE RMSE on the common samples
    (our own designs within the budget are candidates too), refined around the five best
    (window +- 1..3 samples, scale +- 2..10 %)."""
    sig, y, ts, n = prob.sig, prob.sig.y, prob.sig.ts, prob.order
    k0 = int(np.argmax(mask))
    max_window = k0 + 1
    Dmax = max(b for _, b in budgets)
    t0 = time.perf_counter()

    def score(f):
        if f.delay > Dmax * (1 + 1e-9) or f.window > max_window:
            return math.inf
        e = (f.apply(y) - sig.derivative(n, f.delay))[mask]
        return float(np.sqrt(np.mean(e * e)))

    def disc(fam, shape, T):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                return _make(fam, shape, T, n).discretize(ts, order=n)
        except ValueError:
            return None

    grid = []
    for fam, shape, T in _oracle_designs(n, ts, Dmax, max_window):
        f = disc(fam, shape, T)
        if f is not None:
            grid.append((score(f), fam, shape, T, f))
    grid += [(score(r.filt), "ours", r.label, None, r.filt) for r in own
             if r.filt is not None and isinstance(r.filt, od.FIRFilter)]
    rows = []
    for label, D in budgets:
        def within(f, D=D):
            return f.delay <= D * (1 + 1e-9)

        res = sorted((r for r in grid if within(r[4])), key=lambda r: r[0])
        seen, refined = set(), []
        for _, fam, shape, T, _f0 in res:
            if T is None or (fam, shape) in seen:  # our own and polished designs
                continue
            seen.add((fam, shape))
            scales = ([T + k * ts for k in (-3, -2, -1, 1, 2, 3)] if fam == "jacobi"
                      else [T * (1 + k) for k in (-0.1, -0.05, -0.02, 0.02, 0.05, 0.1)])
            for T2 in scales:
                f2 = disc(fam, shape, T2) if T2 > 0 else None
                if f2 is not None and within(f2):
                    refined.append((score(f2), fam, shape, T2, f2))
            if len(seen) >= 5:
                break
        refined += _polish_jacobi(res + refined, within, score, n, ts)
        grid += refined
        if not res and not refined:
            rows.append(Row(f"oracle (truth) <= {label}", "oracle", None,
                            note="no design of the grid within the budget"))
            continue
        s_, fam, shape, T, f = min(res + refined, key=lambda r: r[0])
        if fam == "ours":
            note = f"= {shape}"
        else:
            note = f"{fam} " + ", ".join(str(round(v, 3)) if isinstance(v, float) else str(v)
                                         for v in shape) + f", L={f.window}"
        rows.append(Row(f"oracle (truth) <= {label}", "oracle", f.apply(y), f.delay, f.window,
                        None, note, f))
    sec = time.perf_counter() - t0
    for r in rows:
        r.seconds = sec
    rows[0].note += f"; {len(grid)} designs scored with the truth"
    return rows


# ------------------------------------------------------------------ one problem
def _score(prob, row, mask):
    if row.est is None:
        return math.nan
    e = (row.est - prob.sig.derivative(prob.order, row.delay))[mask]
    return float(np.sqrt(np.mean(e * e)))


def run_problem(prob, pynumdiff_on=True):
    sig, ts, n = prob.sig, prob.sig.ts, prob.order
    N = sig.y.size
    rows, default = _ours(prob)
    if default is None:
        return rows, None, {}
    D = default.filter.delay
    Ds = D / ts
    budgets = [(" (any delay)", None)] + [(f" <= {k}x", k * D) for k in BUDGETS]
    max_w = max(4 * max(Ds, 1.0) + 8, 3 * default.filter.window)
    max_w = int(min(max_w, N // 4))
    sg_rows, sg_cands = _savgol(prob, budgets, max_w)
    rows += sg_rows
    rows += _kalman(prob, budgets, dmax=max(4 * D, 10 * ts))
    if pynumdiff_on:
        rows += _pynumdiff_acausal(prob)
    e = int(0.025 * N)
    mask = np.zeros(N, bool)
    mask[e:N - e] = True
    for r in rows:
        if r.est is not None and r.kind != "acausal":
            mask[:min(r.window, N) - 1] = False  # the warm-up (jumps of the truth count)
            mask &= np.isfinite(r.est)
    obud = [("our choice's delay", D)]
    risk = next((r for r in rows if r.label == "ours: kappa='risk'" and r.est is not None), None)
    if risk is not None and rows[0].est is not None:
        obud.append(("kappa='risk' delay", risk.delay))
    obud += [(f"{k}x", k * D) for k in BUDGETS[1:]]
    rows += _oracle(prob, obud, mask, [r for r in rows if r.kind in ("ours", "front")])
    rows += _savgol_truth(prob, sg_cands, [(f" <= {k}x", k * D) for k in BUDGETS], mask)
    for r in rows:
        r.rmse = _score(prob, r, mask)
    truth_rms = float(np.sqrt(np.mean(sig.derivative(n, 0.0)[mask] ** 2)))
    info = {"D": D, "mask": int(mask.sum()), "truth_rms": truth_rms}
    return rows, default, info


def _why1(prob, rows):
    """Why our choice is far from the oracle: does the truth-free estimate see the oracle's
    design as better (the choice missed it) or as worse (the estimate misranks)?"""
    head = _headline(rows)
    orc = next(r for r in rows if r.kind == "oracle")
    y = prob.sig.y
    e_h, e_o = _rmse_est(head.filt, y), _rmse_est(orc.filt, y)
    if e_o < e_h:
        return (f"the estimate also ranks the oracle's design better (est. {e_o:.4g} < "
                f"{e_h:.4g}): the choice is not the estimate's best at this delay")
    return (f"the estimate ranks the oracle's design worse (est. {e_o:.4g} >= {e_h:.4g}; true "
            f"{orc.rmse:.4g} < {head.rmse:.4g}): the estimate misleads here (est./true: ours "
            f"{e_h / head.rmse:.2f}, oracle's {e_o / orc.rmse:.2f})")


def _headline(rows):
    """Our default choice, or (when the default call gave no answer) kappa='risk'."""
    return next(r for r in rows if r.kind == "ours" and r.est is not None)


def verdicts(prob, rows, info):
    """(target 1 met, ratio, target 2 met, the causal peers that beat us at >= our delay)."""
    D = info["D"]
    ours = _headline(rows)
    oracle = next(r for r in rows if r.kind == "oracle")
    ratio = ours.rmse / oracle.rmse
    beaten = [r for r in rows if r.kind == "causal" and r.delay >= D * (1 - 1e-9)
              and r.rmse <= ours.rmse]
    return ratio <= ORACLE_TARGET, ratio, not beaten, beaten


def _md_table(head, lines):
    out = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    out += ["| " + " | ".join(str(c) for c in line) + " |" for line in lines]
    return "\n".join(out)


def _f(v, spec=".4g"):
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, spec)


def front_table(keys=None, pynumdiff_on=True, details=True):
    makers = _problem_makers()
    keys = list(makers) if not keys else keys
    bad = [k for k in keys if k not in makers]
    if bad:
        raise SystemExit(f"unknown problem(s) {bad}; choose from {list(makers)}")
    print("== issue 11: delay against error (RMSE vs the truth at each method's own delay; "
          "delays and windows in samples) ==")
    print(f"targets: (1) our default within {ORACLE_TARGET - 1:.0%} of the oracle's RMSE (the "
          "best of our families found with the truth at <= our delay); (2) below every causal "
          "peer at equal or larger delay; (2b) at each budget 1x/2x/3x our delay, the front's "
          "pick below every causal peer within the budget")
    summary, front_summary = [], []
    for key in keys:
        prob = makers[key]()
        t0 = time.perf_counter()
        rows, default, info = run_problem(prob, pynumdiff_on)
        wall = time.perf_counter() - t0
        ts, N = prob.sig.ts, prob.sig.y.size
        if default is None:
            print(f"\n### {prob.label}: autotune gave no answer\n")
            for r in rows:
                print(f"  {r.label}: {r.note}")
            summary.append([prob.label, N, prob.order] + ["-"] * 8 + ["NO ANSWER"])
            front_summary.append([prob.label, "-", "-", "-", "-"])
            continue
        ok1, ratio, ok2, beaten = verdicts(prob, rows, info)
        if details:
            print(f"\n### {prob.label} ({N} samples, ts={ts:g} s, order {prob.order}; scored on "
                  f"{info['mask']} samples; rms of the true derivative {info['truth_rms']:.4g}; "
                  f"PyNumDiff bandlimit {prob.band_hz:g} Hz; {wall:.0f} s)\n")
            lines = []
            for r in rows:
                rel = r.rmse / info["truth_rms"] * 100 if math.isfinite(r.rmse) else math.nan
                lines.append([r.label, r.kind, _f(r.delay / ts, ".1f") if r.est is not None
                              else "-", r.window if r.window is not None else "-", _f(r.rmse),
                              _f(rel, ".1f"), _f(r.seconds, ".2f"), r.note])
            print(_md_table(["method", "kind", "delay", "window", "RMSE", "% of rms",
                             "tuning s", "notes"], lines))
            head = _headline(rows)
            print(f"\ntargets for '{head.label}':")
            print(f"target 1 (within {ORACLE_TARGET - 1:.0%} of the oracle): "
                  f"{'MET' if ok1 else 'MISSED'} (ours / oracle = {ratio:.3f})"
                  + ("" if ok1 else f"; why: {_why1(prob, rows)}"))
            print("target 2 (below every causal peer at >= our delay): " + (
                "MET" if ok2 else "MISSED: " + ", ".join(
                    f"{r.label} {r.rmse:.4g} at {r.delay / ts:.1f} ({r.delay / info['D']:.1f}x "
                    "our delay)" for r in beaten)))
        cells, dominated = _front_cells(rows, info["D"], ts, prob.sig.y)
        if details:
            print("target 2b (the front is not dominated: at each budget 1x/2x/3x our delay, the "
                  "front's pick below every causal peer within the budget): " + (
                      "MET" if not dominated else "MISSED: " + ", ".join(dominated)))
        oracle = next(r for r in rows if r.kind == "oracle")
        above = [r for r in rows if r.kind == "causal" and r.delay >= info["D"] * (1 - 1e-9)]
        bpa = min(above, key=lambda r: r.rmse) if above else None
        no_front = all(c == "n/a" for c in cells)
        risk = next((r for r in rows if r.label == "ours: kappa='risk'"), None)
        orisk = next((r for r in rows if r.label == "oracle (truth) <= kappa='risk' delay"),
                     None)
        if risk is None or risk.est is None:
            risk_cells = ["no answer", "-"]
        elif orisk is None:  # the headline is kappa='risk' itself
            risk_cells = [f"{_at(risk, ts)} (headline)", "-"]
        else:
            risk_cells = [_at(risk, ts), f"{risk.rmse / orisk.rmse:.2f}"]
        summary.append([
            prob.label + ("" if rows[0].est is not None else " (default: NO ANSWER; "
                          "kappa='risk' is the headline)"),
            N, prob.order, _at(_headline(rows), ts), _at(oracle, ts),
            f"{ratio:.2f} " + ("met" if ok1 else "MISSED"), _at(bpa, ts),
            "met" if ok2 else "MISSED", *risk_cells, _best_acausal(rows, ts), _tuning_s(rows)])
        front_summary.append([prob.label, *cells,
                              "n/a" if no_front else ("met" if not dominated else "MISSED")])
    print("\n### summary: our choice (RMSE @delay in samples)\n")
    print(_md_table(["problem", "n", "order", "ours (default)", "oracle <= its delay",
                     "ours/oracle (1: <= 1.15)", "best causal peer at >= our delay",
                     "2: below it", "kappa='risk'", "risk/oracle <= its delay",
                     "best PyNumDiff (acausal)", "tuning s (default)"], summary))
    print("\n### summary: the front's picks within 1x/2x/3x our default's delay: "
          "front / best causal peer / oracle / Savitzky-Golay tuned with the truth "
          "(RMSE @delay in samples)\n")
    print(_md_table(["problem", "<= 1x", "<= 2x", "<= 3x", "2b: front below the peers"],
                    front_summary))
    return summary


def _best_acausal(rows, ts):
    ok = [r for r in rows if r.kind == "acausal" and r.est is not None]
    if not ok:
        return "n/a"
    r = min(ok, key=lambda r: r.rmse)
    return f"{r.rmse:.4g} {r.label.replace('pynumdiff ', '')}"


def _at(r, ts):
    return "-" if r is None or r.est is None else f"{r.rmse:.4g} @{r.delay / ts:.1f}"


def _front_cells(rows, D, ts, y):
    """'front RMSE @delay / best causal RMSE @delay' within each budget, and the budgets at
    which a causal peer beats the front's pick."""
    peers = [r for r in rows if r.kind == "causal"]
    cells, dominated = [], []
    for k in BUDGETS:
        fr = next((r for r in rows if r.label == f"ours: front best <= {k}x"), None)
        ok = [r for r in peers if r.delay <= k * D * (1 + 1e-9)]
        bp = min(ok, key=lambda r: r.rmse) if ok else None
        if fr is None or fr.est is None:
            cells.append("n/a")
            continue
        olab = "our choice's delay" if k == 1 else f"{k}x"
        orc = next((r for r in rows if r.label == f"oracle (truth) <= {olab}"), None)
        ref = [r for r in rows if r.kind == "reference" and r.delay <= k * D * (1 + 1e-9)]
        sgt = min(ref, key=lambda r: r.rmse) if ref else None
        cells.append(f"{_at(fr, ts)} / {_at(bp, ts)} / {_at(orc, ts)} / {_at(sgt, ts)}")
        if bp is not None and bp.rmse <= fr.rmse:
            e_f, e_p = _rmse_est(fr.filt, y), _rmse_est(bp.filt, y)
            why = ("the estimate rates the peer better too: the front holds no design it rates "
                   "as well (the oracle column says whether our families have one)" if e_p < e_f
                   else "the estimate rates the peer worse: it misleads")
            dominated.append(f"{k}x: {bp.label} {bp.rmse:.4g} @{bp.delay / ts:.1f} vs "
                             f"{fr.rmse:.4g} @{fr.delay / ts:.1f} (est. {e_p:.4g} vs "
                             f"{e_f:.4g}: {why})")
    return cells, dominated


def _tuning_s(rows):
    """The default call's seconds, plus the front's (computed on first access of res.front)."""
    sec = _headline(rows).seconds
    extra = next((r.seconds for r in rows if r.kind == "front" and r.seconds is not None), None)
    return f"{sec:.2f}" if extra is None else f"{sec:.2f} + {extra:.2f} front"


def speed_front(repeats=3):
    """autotune(family="all") + the first access of res.front on the 2,000-sample example,
    the best of ``repeats`` runs (the machine's load inflates single runs)."""
    sig = od.examples.two_sines()
    print(f"\n== speed: autotune(family='all') + res.front, {sig.y.size} samples, best of "
          f"{repeats} (target about 2 s; CPU time is the process's, which a loaded machine "
          "inflates less than the wall time) ==")
    for n in (1, 2):
        for kw in ({}, {"kappa": "risk"}):
            best = (math.inf, 0.0, 0.0, 0.0)
            for _ in range(repeats):
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", od.OrthodiffWarning)
                    c0, t0 = time.process_time(), time.perf_counter()
                    res = od.autotune(sig.y, sig.ts, order=n, family="all", **kw)
                    t1 = time.perf_counter()
                    if hasattr(res, "front"):
                        res.front  # noqa: B018 - computed on first access
                    t2, c2 = time.perf_counter(), time.process_time()
                best = min(best, (t2 - t0, t1 - t0, t2 - t1, c2 - c0))
            print(f"  order {n} {str(kw or 'default'):18s} {best[0]:5.2f} s wall (autotune "
                  f"{best[1]:.2f} + front {best[2]:.2f}), {best[3]:.2f} s CPU")


def main(argv=None):
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--problems", help="comma-separated problem names (default: all); "
                    "--list shows them")
    ap.add_argument("--list", action="store_true", help="list the problems and exit")
    ap.add_argument("--no-pynumdiff", action="store_true",
                    help="leave out PyNumDiff's acausal methods (about a third of the time)")
    ap.add_argument("--summary-only", action="store_true", help="only the summary table")
    ap.add_argument("--no-speed", action="store_true",
                    help="leave out the timing of autotune + front on 2,000 samples")
    ap.add_argument("--legacy", action="store_true",
                    help="the earlier sections instead: speed, Tables 3.8-3.10, PyNumDiff "
                    "causal comparison (with --quick, --pynumdiff-only, --causal-only)")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--pynumdiff-only", action="store_true")
    ap.add_argument("--causal-only", action="store_true")
    a = ap.parse_args(argv)
    if a.list:
        for k, mk in _problem_makers().items():
            p = mk()
            print(f"  {k:20s} {p.label} (order {p.order}, {p.sig.y.size} samples)")
        return
    if a.legacy or a.pynumdiff_only or a.causal_only:
        if not a.pynumdiff_only:
            speed()
            tables(a.quick)
        versus_pynumdiff(noncausal=not a.causal_only)
        return
    keys = [k.strip() for k in a.problems.split(",")] if a.problems else None
    front_table(keys, pynumdiff_on=not a.no_pynumdiff, details=not a.summary_only)
    if not a.no_speed:
        speed_front()


if __name__ == "__main__":
    main()
