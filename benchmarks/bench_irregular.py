"""Irregularly sampled signals (issue 13): ``d.estimate`` on the real time stamps against
resampling to a grid and the ``derivative`` package, side by side; and a 1e6-sample speed run.

Run by hand:  python benchmarks/bench_irregular.py [--quick] [--no-speed]
              (needs the bench extra for the peers: pip install ".[bench]"; about a minute)

Problems (fixed seeds; stamps ``t_k = (k + u_k) h`` with ``u_k`` uniform in [-0.4, 0.4], then
10 % of the samples dropped at random; white Gaussian noise at 27 dB SNR over the record):

(a) two tones, thesis Example 3.8: 2.15 sin(2 pi 10 t) + 0.4 sin(2 pi 80 t), nominal step
    h = 0.2 ms, 0.4 s (2000 stamps before dropping).
(b) the step response of a damped second-order plant (natural frequency 2 pi 5 rad/s, damping
    0.2, unit step at 0.25 s, zero before), nominal step 1 ms, 1.2 s; truth in closed form
    (its second derivative jumps at the step).  Again with a 30 ms outage (no samples in
    [600, 630] ms; Kalman and trend filter left out): RMSE and NaN counts around it.

Truth: the exact first and second derivatives.  Every method is scored against the truth at
the instant it estimates: ours (``d.estimate``) at ``t_k - delay``; the resampled uniform FIR
at ``g_j - delay`` on its grid ``g``; the ``derivative`` package's methods (all non-causal) at
``t_k``.  Scored, per problem and order: the finite outputs whose instant lies between the
latest first finite instant of all methods (at least 5 % of the record from its start: the
filling of the causal windows) and 5 % of the record before its end (edges of the non-causal
methods).  NaN counts the outputs in that range a method declines to give (gaps).  The
outage run also scores the instants from the outage's start to one window after its end.

Parameters, chosen without the truth:

- ours: a Jacobi design per order from the data alone, ``od.autotune(..., family="jacobi",
  kappa=0.99, center=True)`` (the default kappa; ``"risk"`` assumes white noise, which the
  resampling colours) on the signal linearly resampled at the median step (the tuner
  needs a grid), then ``d.estimate(t, y, order)`` with its defaults (``normalize="poly"``,
  ``max_gap`` 4 median steps).  A second table repeats (a) with the thesis' fixed design
  (Table 3.1: wc = 8 pi 80 rad/s, alpha = beta = 3, N = 1, about 18 median steps), short
  windows where the handling of the stamps matters most.
- resampling: a uniform grid at the median step from the first to the last stamp, the signal
  interpolated linearly (``numpy.interp``) or by a cubic spline (``scipy.interpolate
  .CubicSpline``, not-a-knot), then the FIR of the same design with the same quadrature
  (``d.discretize(h, order=n, method="foh")``).
- ``derivative.dxdt(y, t, kind=...)`` (first derivative only; order 2 is ``dxdt`` applied to
  its own output, except the spline's, whose second derivative is evaluated on the fitted
  spline, ``splev(der=2)`` of the same ``splrep``).  Noise level sigma estimated from the
  data: MAD of the second differences / (0.6745 sqrt 6).

  * finite_difference k=1 (central differences): divides by ``t[1] - t[0]``, assumes a grid.
  * savitzky_golay: polynomial degree 3, centred window of ours' length T (left = right =
    T / 2, in seconds), fitted on the real stamps.
  * spline: cubic ``splrep`` on the stamps with s = m sigma^2 (the discrepancy principle;
    scipy's recommended s for unit weights).
  * kalman: on the real steps; alpha by the discrepancy principle (residual RMS of the
    smoothed signal = sigma, bisection in log alpha on a sparse solve of the package's own
    objective; the package is then run once with that alpha).
  * trend_filtered (order 0, total-variation derivative): assumes a grid (``t[1] - t[0]``);
    alpha from {1e-6, 1e-5, 1e-4} by the same discrepancy principle (the package's own runs;
    on these problems the residual is smallest there and never reaches sigma).

Time per sample: the wall time of the call (ours: ``estimate``; resampling: interpolation,
design of the taps and the FIR; peers: ``dxdt``; the parameter search is not counted) over
the number of stamps, best of a few runs for the fast ones.  The machine is shared.
"""

from __future__ import annotations

import math
import sys
import time
import tracemalloc
import warnings

import numpy as np

import orthodiff as od

JITTER, DROP, SNR_DB = 0.4, 0.10, 27.0


# ----------------------------------------------------------------------------- problems


def _stamps(rng, n, h):
    t = (np.arange(n) + rng.uniform(-JITTER, JITTER, n)) * h
    keep = rng.random(n) >= DROP
    keep[[0, -1]] = True
    return t[keep]


def _noisy(rng, x):
    sigma = math.sqrt(float(np.mean(x**2)) / 10 ** (SNR_DB / 10))
    return x + sigma * rng.standard_normal(x.size), sigma


def two_tone(seed=1):
    """(a): the two tones of thesis Example 3.8 on jittered stamps with drops."""
    rng = np.random.default_rng(seed)
    t = _stamps(rng, 2000, 2e-4)
    amp, freq = (2.15, 0.4), (10.0, 80.0)

    def truth(n, s):
        s = np.asarray(s, float)
        return sum(a * (2 * np.pi * f) ** n * np.sin(2 * np.pi * f * s + n * np.pi / 2)
                   for a, f in zip(amp, freq))

    x = truth(0, t)
    y, sigma = _noisy(rng, x)
    return dict(name="(a) two tones 10 + 80 Hz, h = 0.2 ms", t=t, x=x, y=y, truth=truth,
                sigma=sigma)


def step_response(seed=2, outage=None):
    """(b): the unit-step response of a damped second-order plant, closed form; optionally
    without the stamps of the interval ``outage`` (seconds)."""
    rng = np.random.default_rng(seed)
    t = _stamps(rng, 1200, 1e-3)
    if outage is not None:
        t = t[(t < outage[0]) | (t > outage[1])]
    wn, zeta, t_step = 2 * np.pi * 5, 0.2, 0.25
    a, wd = zeta * wn, wn * math.sqrt(1 - zeta**2)

    def truth(n, s):
        tau = np.asarray(s, float) - t_step
        on = tau >= 0
        tau = np.where(on, tau, 0.0)
        e = np.exp(-a * tau)
        if n == 0:
            v = 1 - e * (np.cos(wd * tau) + a / wd * np.sin(wd * tau))
        elif n == 1:
            v = wn**2 / wd * e * np.sin(wd * tau)
        elif n == 2:
            v = wn**2 / wd * e * (wd * np.cos(wd * tau) - a * np.sin(wd * tau))
        else:  # pragma: no cover
            raise ValueError(n)
        return np.where(on, v, 0.0)

    x = truth(0, t)
    y, sigma = _noisy(rng, x)
    name = "(b) step response, wn = 2 pi 5 rad/s, zeta = 0.2, h = 1 ms"
    if outage is not None:
        name += f", no samples in [{outage[0] * 1e3:g}, {outage[1] * 1e3:g}] ms"
    return dict(name=name, t=t, x=x, y=y, truth=truth, sigma=sigma, outage=outage)


# ------------------------------------------------------------------------------ methods
# each returns (instants, values, delay): values[k] estimates y^(n)(instants[k])


def ours(d, t, y, n):
    r = d.estimate(t, y, n)
    return np.asarray(r.time, float), np.asarray(r.values, float), float(r.delay)


def _grid(t):
    h = float(np.median(np.diff(t)))
    return t[0] + h * np.arange(int(math.floor((t[-1] - t[0]) / h + 1e-9)) + 1), h


def resampled(kind):
    def run(d, t, y, n):
        g, h = _grid(t)
        if kind == "linear":
            yg = np.interp(g, t, y)
        else:
            from scipy.interpolate import CubicSpline

            yg = CubicSpline(t, y)(g)
        f = d.discretize(h, order=n, method="foh")
        return g - f.delay, f.apply(yg), f.delay

    return run


def sigma_hat(y):
    """The noise level from the data alone: MAD of the second differences."""
    d2 = np.diff(y, 2)
    return float(np.median(np.abs(d2 - np.median(d2))) / 0.6745 / math.sqrt(6))


def _dxdt(t, y, n, kind, **kw):
    import derivative

    # the package memoizes Kalman/TrendFiltered's global solve on the data, across instances:
    # a second call with the same data returns the cached result (timed as 0); start clean
    for cls in (derivative.Kalman, derivative.TrendFiltered):
        cls._global.cache_clear()
    v = y
    for _ in range(n):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            v = derivative.dxdt(v, t, kind=kind, axis=0, **kw)
    return t, np.asarray(v, float), 0.0


def fd(d, t, y, n):
    return _dxdt(t, y, n, "finite_difference", k=1)


def savgol(d, t, y, n):
    return _dxdt(t, y, n, "savitzky_golay", order=3, left=d.T / 2, right=d.T / 2)


def spline(d, t, y, n):
    if n == 1:
        return _dxdt(t, y, 1, "spline", s=y.size * sigma_hat(y) ** 2)
    from scipy.interpolate import splev, splrep  # the package's Spline: splrep(k=3, s)

    return t, splev(t, splrep(t, y, k=3, s=y.size * sigma_hat(y) ** 2), der=n), 0.0


def _kalman_x(t, z, alpha):
    """The smoothed signal of derivative.Kalman's objective (its matrices), sparse solve."""
    from scipy import sparse
    from scipy.sparse.linalg import spsolve

    dts = np.diff(t)
    n = t.size
    qinv = [np.linalg.inv(np.array([[h, h**2 / 2], [h**2 / 2, h**3 / 3]])) for h in dts]
    Qinv = alpha * sparse.block_diag(qinv)
    Qinv = (Qinv + Qinv.T) / 2
    G_left = sparse.block_diag([-np.array([[1, 0], [h, 1]]) for h in dts])
    G_right = sparse.eye(2 * (n - 1))
    pad = sparse.csc_matrix((2 * (n - 1), 2))
    G = sparse.hstack((G_left, pad)) + sparse.hstack((pad, G_right))
    H = sparse.lil_matrix((n, 2 * n))
    H[:, 1::2] = sparse.eye(n)
    H = H.tocsr()
    sol = spsolve((H.T @ H + G.T @ Qinv @ G).tocsc(), H.T @ z)
    return H @ sol


def _discrepancy(residual_rms, sigma, lo, hi, steps):
    """log10 alpha in [lo, hi] whose residual RMS is sigma (bisection; residual grows with
    alpha)."""
    for _ in range(steps):
        mid = (lo + hi) / 2
        if residual_rms(10**mid) > sigma:
            hi = mid
        else:
            lo = mid
    return 10 ** ((lo + hi) / 2)


def kalman_alpha(t, y):
    s = sigma_hat(y)
    return _discrepancy(lambda a: float(np.sqrt(np.mean((_kalman_x(t, y, a) - y) ** 2))),
                        s, -16.0, 4.0, 22)


def kalman(d, t, y, n, alpha):
    return _dxdt(t, y, n, "kalman", alpha=alpha)


def trend_alpha(t, y):
    import derivative

    s = sigma_hat(y)
    best, best_gap = None, np.inf
    for a in (1e-6, 1e-5, 1e-4):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            x = derivative.smooth_x(y, t, kind="trend_filtered", order=0, alpha=a, axis=0,
                                    max_iter=2000)
        gap = abs(math.log(float(np.sqrt(np.mean((x - y) ** 2))) / s))
        if gap < best_gap:
            best, best_gap = a, gap
    return best


def trend(d, t, y, n, alpha):
    return _dxdt(t, y, n, "trend_filtered", order=0, alpha=alpha, max_iter=2000)


# ------------------------------------------------------------------------------ scoring


def timed(fn, repeat):
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def score(p, instants, values, n, lo, hi):
    """RMSE, relative RMSE and the NaN count of ``values`` at ``instants`` in [lo, hi]."""
    inside = (instants >= lo) & (instants <= hi)
    ok = inside & np.isfinite(values)
    truth = p["truth"](n, instants[ok])
    rmse = float(np.sqrt(np.mean((values[ok] - truth) ** 2)))
    return rmse, rmse / float(np.sqrt(np.mean(truth**2))), int(np.count_nonzero(inside & ~ok))


def tuned(t, y, n):
    """Our design for order ``n`` from the data alone: ``autotune`` (Jacobi, its default
    kappa 0.99) on the signal linearly resampled at the median step (autotune needs a grid).
    Not ``kappa="risk"``: its estimate assumes white noise, and linear resampling colours the
    noise (it averages neighbours), so it picks windows 2-4 times too short here."""
    from orthodiff.tuning import autotune

    g, h = _grid(t)
    return autotune(np.interp(g, t, y), h, order=n, family="jacobi", kappa=0.99,
                    center=True).differentiator


def run_problem(p, quick, designs=None, peers=True, slow=True):
    t, y, x = p["t"], p["y"], p["x"]
    h = float(np.median(np.diff(t)))
    how = "given"
    if designs is None:
        designs, how = {n: tuned(t, y, n) for n in (1, 2)}, "autotune on the resampled data"
    print(f"\n### {p['name']}" + ("" if peers else ", short windows") + "\n")
    print(f"{t.size} stamps, median step {h * 1e3:.4g} ms, largest step "
          f"{np.max(np.diff(t)) * 1e3:.4g} ms, noise sigma {p['sigma']:.3g} (estimated from "
          f"the data: {sigma_hat(y):.3g}).  Our designs ({how}):")
    for n, d in designs.items():
        print(f"order {n}: {d!r}, cutoff {d.cutoff:.5g} rad/s, window {d.T * 1e3:.4g} ms = "
              f"{d.T / h:.1f} median steps, delay {d.delay * 1e3:.4g} ms")
    methods = [
        ("ours: `d.estimate` on the stamps", "yes", ours, 3),
        ("linear resampling + uniform FIR", "yes+", resampled("linear"), 3),
        ("cubic resampling + uniform FIR", "no", resampled("cubic"), 3),
    ]
    try:
        if not peers:
            raise ImportError("not run here")
        import derivative  # noqa: F401
    except ImportError as exc:  # pragma: no cover
        if peers:
            print(f"\n(the derivative package cannot be imported, {exc}: pip install "
                  "'.[bench]')")
    else:
        methods += [
            ("derivative: finite_difference k=1", "no", fd, 3),
            ("derivative: savitzky_golay deg 3, width T", "no", savgol, 1),
            ("derivative: spline s = m sigma^2", "no", spline, 3),
        ]
        if slow:
            ka = kalman_alpha(t, y)
            methods.append((f"derivative: kalman alpha={ka:.2g}", "no",
                            lambda d, t, y, n, a=ka: kalman(d, t, y, n, a), 1))
        if slow and not quick:
            ta = trend_alpha(t, y)
            methods.append((f"derivative: trend_filtered order 0, alpha={ta:g}", "no",
                            lambda d, t, y, n, a=ta: trend(d, t, y, n, a), 1))
    runs = {}  # (label, n) -> (instants, noisy, clean, delay, seconds)
    for label, _, fn, rep in methods:
        for n in (1, 2):
            if n == 2 and ("kalman" in label or "trend_filtered" in label):
                continue  # first derivative only (their models are of y')
            d = designs[n]
            sec, (inst, val, delay) = timed(lambda fn=fn, n=n, d=d: fn(d, t, y, n), rep)
            # (trend_filtered: no noise-free run, its Lasso is slow and its dt is wrong anyway)
            clean = None if "trend_filtered" in label else fn(d, t, x, n)[1]
            runs[label, n] = (inst, val, clean, delay, sec)
    # scored: instants where every method has its output, less 5 % of the record at the end
    span = t[-1] - t[0]
    lo = {n: t[0] + 0.05 * span for n in (1, 2)}
    for (_, n), (inst, val, *_rest) in runs.items():
        fin = inst[np.isfinite(val)]
        lo[n] = max(lo[n], float(fin[0]))
    hi = t[-1] - 0.05 * span
    print(f"\nscored instants: y' in [{lo[1] * 1e3:.4g}, {hi * 1e3:.4g}] ms, y'' in "
          f"[{lo[2] * 1e3:.4g}, {hi * 1e3:.4g}] ms; NaN: outputs in that range a method "
          "declines to give (gaps); noise-free: the same method and parameters on the clean "
          "samples (the bias, for the linear methods)\n")
    print("causal: yes = only past samples; yes+ = the grid value at g needs the first stamp "
          "after g (up to one more step of latency than the delay); no = the whole record "
          "(the cubic spline through all samples, the derivative package)\n")
    print("| method | causal | delay ms y'/y'' | RMSE y' | rel. | noise-free | RMSE y'' | rel. "
          "| noise-free | NaN y'/y'' | us/sample y' |")
    print("|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|")
    table = []
    for label, causal, _, _ in methods:
        cells, nan, delays = [], [], []
        for n in (1, 2):
            if (label, n) not in runs:
                cells += ["n/a", "", ""]
                nan.append("-")
                continue
            inst, val, clean, delay, sec = runs[label, n]
            rmse, rel, bad = score(p, inst, val, n, lo[n], hi)
            bias = "-" if clean is None else f"{score(p, inst, clean, n, lo[n], hi)[0]:.3g}"
            cells += [f"{rmse:.4g}", f"{rel:.3g}", bias]
            nan.append(str(bad))
            delays.append(f"{delay * 1e3:.3g}")
        us = runs[label, 1][4] / t.size * 1e6
        print(f"| {label} | {causal} | {'/'.join(delays)} | {' | '.join(cells)} | "
              f"{'/'.join(nan)} | {us:.3g} |")
        table.append((label, cells, us))
    if p.get("outage") is not None:
        o0, o1 = p["outage"]
        reach = o1 + max(d.T for d in designs.values())
        print(f"\nAround the outage: instants in [{o0 * 1e3:g}, {reach * 1e3:.4g}] ms (the "
              "outage and one window after it)\n")
        print("| method | RMSE y' | NaN y' | RMSE y'' | NaN y'' |")
        print("|---|--:|--:|--:|--:|")
        for label, *_ in methods:
            cells = []
            for n in (1, 2):
                if (label, n) not in runs:
                    cells += ["n/a", "-"]
                    continue
                inst, val = runs[label, n][:2]
                rmse, _, bad = score(p, inst, val, n, o0, reach)
                cells += [f"{rmse:.4g}", str(bad)]
            print(f"| {label} | {' | '.join(cells)} |")
    return table


# -------------------------------------------------------------------------------- speed


def speed(n=10**6, steps=20):
    print(f"\n### speed: `d.estimate` on {n:.0e} jittered stamps, window {steps} median steps\n")
    rng = np.random.default_rng(3)
    h = 1e-4
    t = _stamps(rng, int(n / (1 - DROP)), h)[:n]
    y = np.sin(2 * np.pi * 7 * t) + 0.01 * rng.standard_normal(t.size)
    hm = float(np.median(np.diff(t)))
    d = od.Jacobi(alpha=3, beta=3, N=1, T=steps * hm)
    print("| run | order | s | peak MB (tracemalloc) | peak / input (t, y) |")
    print("|---|--:|--:|--:|--:|")
    inp = (t.nbytes + y.nbytes) / 1e6
    for order in (1, 2):
        d.estimate(t[:1000], y[:1000], order)  # warm-up (imports, caches)
        sec, r = timed(lambda order=order: d.estimate(t, y, order), 1)
        tracemalloc.start()
        d.estimate(t, y, order)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        print(f"| `d.estimate(t, y, {order})`, {t.size} samples | {order} | {sec:.3f} | "
              f"{peak / 1e6:.1f} | {peak / 1e6 / inp:.2f} |")
        del r
    f = d.discretize(hm, order=1, method="foh")
    g = np.arange(n) * hm
    yg = np.sin(2 * np.pi * 7 * g)
    sec, _ = timed(lambda: f.apply(yg), 2)
    print(f"| for scale: the uniform FIR `f.apply` ({f.window} taps) on {n} samples | 1 | "
          f"{sec:.3f} | | |")
    import resource

    print(f"\nprocess peak RSS (getrusage, imports and all runs included): "
          f"{resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB; input "
          f"(t and y, float64) {inp:.0f} MB")


def main(argv):
    quick = "--quick" in argv
    warnings.simplefilter("ignore", od.OrthodiffWarning)
    print(f"stamps jittered by +-{JITTER:.0%} of the step, {DROP:.0%} dropped, white noise "
          f"{SNR_DB:g} dB SNR; RMSE against the exact derivative at each method's own instant "
          "(ours and the resampled FIR: t - delay; derivative's methods, non-causal: t)")
    a, b = two_tone(), step_response()
    run_problem(a, quick)
    # the thesis' design for (a) (Table 3.1: wc = 8 pi 80 rad/s, alpha = beta = 3, N = 1),
    # about 18 median steps: short windows, where the handling of the stamps matters most
    h = float(np.median(np.diff(a["t"])))
    run_problem(a, quick, designs={n: od.Jacobi.from_cutoff(8 * np.pi * 80, alpha=3, beta=3,
                                                            N=1, ts=h) for n in (1, 2)},
                peers=False)
    run_problem(b, quick)
    # the same record with a 30 ms outage (a dropped packet run): ours declines the outputs
    # whose window holds it, the others interpolate over it
    run_problem(step_response(outage=(0.6, 0.63)), quick, slow=False)
    if "--no-speed" not in argv:
        speed()


if __name__ == "__main__":
    main(sys.argv[1:])
