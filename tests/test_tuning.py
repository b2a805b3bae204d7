"""Automatic tuning (thesis section 3.4, orthodiff.tuning): problem (3.30), its option
objects and deprecated flat keywords, results, progress."""

from __future__ import annotations

import importlib
import io
import json
import warnings
from dataclasses import replace

import numpy as np
import pytest

import orthodiff as od
from orthodiff.discrete.analysis import error_norm
from orthodiff.discrete.fir import FIRFilter
from orthodiff.tuning import (
    KAPPA_RISK_FACTORS,
    AutotuneComparison,
    AutotuneResult,
    AutotuneWarning,
    Constraints,
    Realization,
    SearchOptions,
    TerminalProgress,
    autotune,
    derivative_risk,
    kappa_p,
    suggest_kappa,
)
from orthodiff.tuning.measures import power_cutoff
from orthodiff.tuning.problem import TuningProblem

FAST = SearchOptions(n_starts=3, n_local=1, maxiter=15)
TINY = SearchOptions(n_starts=0, n_local=1, maxiter=5)


@pytest.fixture(scope="module")
def sig():
    return od.examples.two_sines()


@pytest.fixture(scope="module")
def lag(sig):
    return autotune(sig.y, sig.ts, order=1, family="laguerre", kappa=0.99, search=FAST)


def _independent_kappa(res, y):
    """kappa_P from the result's design through the public discretize/apply path."""
    if res.centered:  # the powers about the mean, as the result says it took them
        y = y - np.mean(y)
    d = res.differentiator
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", od.OrthodiffWarning)
        f0 = d.discretize(res.ts, 0) if d.family != "hermite" else None
    if f0 is None:  # the realised Hermite design starts at lag 0; rebuild from the filter
        f0 = od.Hermite(N=d.N, T=d.T, mu=d.mu + 1e-9, theta=d.theta_mode).discretize(res.ts, 0)
    out = f0.apply(y)[f0.window - 1:]
    # the outputs refer to t_k - delay: compare with the same stretch of y (integer part +
    # linear interpolation of the cumulative power)
    c = np.concatenate([[0.0], np.cumsum(y * y)])
    dly = f0.delay_samples
    a, b = f0.window - 1 - dly, y.size - dly
    pa, pb = np.interp([a, b], np.arange(y.size + 1), c)
    return float(np.mean(out**2) / ((pb - pa) / (b - a)))


def _dtft(taps, ts, w):
    k = np.arange(taps.size)
    return np.exp(-1j * np.outer(w, k * ts)) @ taps


def _independent_nyquist_db(res):
    """(3.30c) of the realised filter from its taps: |H| at Nyquist from numpy's FFT (the bin
    M/2 of an even-length zero-padded transform), over |H| at the cutoff (a direct sum)."""
    taps, ts = res.filter.taps, res.ts
    M = 2 * taps.size
    h_nyq = abs(np.fft.rfft(taps, M)[M // 2])
    h_ref = abs(_dtft(taps, ts, np.array([res.differentiator.cutoff]))[0])
    return 20 * np.log10(h_nyq / h_ref)


def _continuous_response(d, n, w):
    """G^(n)(w) without the spectra module: Laguerre from the Laplace transform
    int e^-u u^a L_m(u) e^(-s u) du = Gamma(m+a+1)/m! s^m / (1+s)^(m+a+1); Jacobi by
    Gauss-Jacobi quadrature of the closed-form kernel derivative over the window."""
    from scipy import special

    if d.family == "laguerre":
        s = 1j * w * d.T
        g = sum(special.eval_genlaguerre(m, d.alpha, d.theta) * s**m
                * (1 + s) ** (-(m + d.alpha + 1)) for m in range(d.N + 1))
        return (1j * w) ** n * g
    assert d.family == "jacobi"
    a, b = d.alpha - n, d.beta - n
    u, wq = special.roots_jacobi(300, a, b)  # u = 1 - 2 t / T
    t = d.T * (1 - u) / 2
    smooth = d.kernel_derivative(t, n) / ((1 - u) ** a * (1 + u) ** b) * d.T / 2
    return np.exp(-1j * np.outer(w, t)) @ (wq * smooth)


def _independent_error_norm_db(res, points=4001):
    """J (3.12) of the realised FIR filter: its DTFT from the taps, aligned to the continuous
    design's delay, against G^(n) from _continuous_response; trapezoid rule on [0, pi/ts]."""
    f, d, ts = res.filter, res.differentiator, res.ts
    w = np.linspace(0.0, np.pi / ts, points)
    hd = _dtft(f.taps, ts, w) * np.exp(1j * w * (f.delay - d.delay))
    hc = _continuous_response(d, f.order, w)
    return 10 * np.log10(np.trapezoid(np.abs(hd - hc) ** 2, w) / np.trapezoid(np.abs(hc) ** 2, w))


# ----------------------------------------------------------------------------- kappa_P


def test_kappa_p_of_a_pure_delay_is_one(sig):
    # a pure integer delay keeps all the power: with the delay alignment the ratio is 1
    # exactly; reporting the wrong delay compares different stretches of the signal
    ramp = np.linspace(1.0, 2.0, 2000)
    for y in (sig.y, ramp):
        for D in (0, 3, 150):
            taps = np.zeros(D + 1)
            taps[D] = 1.0
            f = FIRFilter(taps=taps, ts=sig.ts, order=0, delay=D * sig.ts)
            assert kappa_p(f, y) == pytest.approx(1.0, abs=1e-12)
    f = FIRFilter(taps=taps, ts=sig.ts, order=0, delay=0.0)  # the 150-sample delay misreported
    assert kappa_p(f, ramp) < 0.95


def test_kappa_p_decreases_with_the_scale(sig):
    # Fig. 3.21: kappa_P falls monotonically as T grows (aligned ratio)
    ks = []
    for T in np.geomspace(1e-3, 6e-3, 12):
        d = od.Hermite(N=1, T=T, mu=12 * T)
        ks.append(kappa_p(d.discretize(sig.ts, 0), sig.y))
    assert np.all(np.diff(ks) < 0)


def test_fast_fir_path_equals_discretize(sig):
    for fam, shape, T in (("laguerre", (3.3,), 9.3e-4), ("hermite", (), 2.7e-3),
                          ("jacobi", (3.0, 5.0), 60 * sig.ts)):
        prob = TuningProblem(sig.y, sig.ts, 1, fam, 0.99, search=SearchOptions(max_window=1000))
        for order in (0, 1):
            fast = prob.fir(shape, T, order)
            ref = prob.make(shape, T).discretize(sig.ts, order)
            assert fast.window == ref.window
            np.testing.assert_allclose(fast.taps, ref.taps, rtol=0, atol=1e-12 * np.abs(
                ref.taps).max())
            assert fast.delay == pytest.approx(ref.delay, abs=1e-15)


def test_power_cutoff_of_an_ideal_split():
    # 10 Hz carries 25/26 of the power, 80 Hz 1/26: the 0.99 split lies at 80 Hz
    ts = 1e-3
    t = np.arange(1000) * ts
    y = 5 * np.sin(2 * np.pi * 10 * t) + np.sin(2 * np.pi * 80 * t)
    assert power_cutoff(y, ts, 0.95) == pytest.approx(2 * np.pi * 10, rel=1e-9)
    assert power_cutoff(y, ts, 0.99) == pytest.approx(2 * np.pi * 80, rel=1e-9)


# ----------------------------------------------------------------------------- (3.30)


@pytest.mark.thesis
def test_laguerre_solves_330(sig, lag):
    assert isinstance(lag, AutotuneResult)
    assert lag.kappa_cost < 1e-5  # the thesis' level: "always below 1e-5"
    assert lag.kappa_p == pytest.approx(_independent_kappa(lag, sig.y), abs=1e-12)
    # constraints at the solution, recomputed from the returned filter without the tuner:
    # J from the taps' DTFT against the closed-form Laplace transform, Nyquist by FFT
    J = _independent_error_norm_db(lag)
    assert J <= -60 + 1e-3 and J == pytest.approx(lag.error_norm_db, abs=1e-3)
    assert error_norm(lag.filter) <= -60 + 1e-6
    kn = _independent_nyquist_db(lag)
    assert kn <= -50 and kn == pytest.approx(lag.nyquist_attenuation_db, abs=1e-9)
    assert lag.differentiator.attenuation(np.pi / sig.ts, n=1, db=True) <= -50
    assert lag.feasible and all(c["ok"] for c in lag.constraints.values())
    assert lag.delay == lag.filter.delay and lag.window == lag.filter.window
    assert lag.cutoff == pytest.approx(lag.differentiator.cutoff)
    assert lag.evaluations > 0 and lag.seconds > 0
    # J binds: the delay-minimal point of the level set sits on the J boundary
    assert lag.error_norm_db == pytest.approx(-60, abs=0.5)


@pytest.mark.parametrize("family", ["jacobi", "hermite"])
def test_other_families_reach_kappa(sig, family):
    r = autotune(sig.y, sig.ts, order=1, family=family, kappa=0.99, search=FAST)
    assert r.kappa_cost < 1e-5
    assert r.feasible
    # the self-reported feasibility, recomputed: kappa_P from its definition, Nyquist
    # attenuation from the taps by FFT, J (Jacobi) by Gauss-Jacobi quadrature of the kernel
    assert abs(_independent_kappa(r, sig.y) - 0.99) / 0.99 < 1e-5
    assert _independent_nyquist_db(r) <= -50
    if family == "jacobi":
        J = _independent_error_norm_db(r)
        assert J <= -60 + 1e-3 and J == pytest.approx(r.error_norm_db, abs=1e-3)
    assert error_norm(r.filter) <= -60 + 1e-6
    if family == "jacobi":
        assert r.window == round(r.differentiator.T / sig.ts)
    else:
        assert r.local_solutions and len(r.local_solutions) == 1


def test_second_order_and_kappa_098(sig):
    r99 = autotune(sig.y, sig.ts, order=2, family="laguerre", kappa=0.99, search=FAST)
    r98 = autotune(sig.y, sig.ts, order=2, family="laguerre", kappa=0.98, search=FAST)
    assert r99.kappa_cost < 1e-5 and r98.kappa_cost < 1e-5
    assert r99.differentiator.alpha > 1  # order 2 needs alpha > 1
    # "reducing the cutoff frequencies is required to attenuate the signals more" (3.4.2)
    assert r98.cutoff < r99.cutoff and r98.delay > r99.delay


def test_tightening_j_max_moves_the_solution(sig, lag):
    tight = autotune(sig.y, sig.ts, order=1, family="laguerre", kappa=0.99,
                     constraints=Constraints(j_max=-70), search=FAST)
    assert tight.error_norm_db <= -70 + 1e-6
    assert tight.differentiator.alpha > lag.differentiator.alpha  # steeper stop band
    assert tight.delay > lag.delay  # the price


def test_max_delay_bound(sig):
    noise = replace(FAST, prefer="noise")
    free = autotune(sig.y, sig.ts, order=1, family="laguerre", search=noise)
    bound = 0.8 * free.delay
    lim = autotune(sig.y, sig.ts, order=1, family="laguerre", search=noise,
                   constraints=Constraints(max_delay=bound))
    assert lim.delay <= bound * (1 + 1e-9) < free.delay
    assert lim.constraints["max_delay"]["ok"]
    g = lambda r: float(np.sum(r.filter.taps ** 2))  # noqa: E731
    assert g(lim) >= g(free) * (1 - 1e-9)  # the noise-minimal point was cut off
    with pytest.raises(ValueError, match=r"relax .*max_delay=.*smallest delay of an admissible"):
        autotune(sig.y, sig.ts, order=1, family="laguerre",
                 constraints=Constraints(max_delay=4 * sig.ts), search=FAST, strict=True)


def test_disturbance_attenuation(sig):
    w = 5000.0  # rad/s, a disturbance in the stop band (the eigenmode of section 4.1)
    free = autotune(sig.y, sig.ts, order=1, family="laguerre", search=FAST)
    a_free = free.differentiator.attenuation(w, n=1, db=True)
    bound = a_free - 10.0
    r = autotune(sig.y, sig.ts, order=1, family="laguerre",
                 constraints=Constraints(disturbances=[(w, bound)]), search=FAST)
    assert r.differentiator.attenuation(w, n=1, db=True) <= bound + 1e-9
    assert r.constraints[f"disturbance@{w:g}"]["ok"]
    assert r.kappa_cost < 1e-5


def test_group_delay_penalty_reduces_the_variance(sig):
    band = (0.0, 600.0)
    w = np.linspace(*band, 33)
    kw = dict(order=1, family="jacobi", search=SearchOptions(n_starts=6, n_local=2, maxiter=30))
    base = autotune(sig.y, sig.ts, **kw, constraints=Constraints(group_delay_band=band,
                                                                 group_delay_weights=(0, 0)))
    pen = autotune(sig.y, sig.ts, **kw, constraints=Constraints(group_delay_band=band,
                                                                group_delay_weights=(0, 1e3)))
    v = lambda r: float(np.var(r.differentiator.group_delay(w)))  # noqa: E731
    assert v(pen) < v(base)
    assert pen.kappa_cost < 1e-5 and pen.delay >= base.delay  # the delay-minimal point had more


def test_integer_alpha_and_iir(sig, lag):
    r = autotune(sig.y, sig.ts, order=1, family="laguerre", realization="iir", search=FAST)
    from orthodiff.discrete.iir import IIRFilter

    assert isinstance(r.filter, IIRFilter)
    a = r.differentiator.alpha
    assert a == round(a)
    assert r.kappa_cost < 1e-5
    info = r.integer
    cont, rounded = info["continuous_optimum"], info["closest_integer_same_cutoff"]
    # the continuous problem is a relaxation of the integer one
    assert cont["objective"] <= info["integer_optimum"]["objective"] + 1e-9
    # the thesis' hand procedure (closest integer, same cutoff) misses kappa slightly
    assert rounded["shape"][0] == round(cont["shape"][0])
    assert 0 < rounded["kappa_cost"] < 1e-2
    assert "iir_error_norm_db" in r.constraints


def test_deterministic_for_a_seed(sig):
    opts = SearchOptions(seed=3, n_starts=2, n_local=1, maxiter=10)
    a = autotune(sig.y, sig.ts, order=1, family="jacobi", search=opts)
    b = autotune(sig.y, sig.ts, order=1, family="jacobi", search=opts)
    assert a.params == b.params and a.kappa_p == b.kappa_p
    de = SearchOptions(strategy="differential_evolution", seed=1, maxiter=3, popsize=3,
                       n_local=1)
    de1 = autotune(sig.y, sig.ts, order=1, family="laguerre", search=de)
    de2 = autotune(sig.y, sig.ts, order=1, family="laguerre", search=de)
    assert de1.params == de2.params and de1.kappa_cost < 1e-5


def test_local_solutions_are_reported(sig):
    r = autotune(sig.y, sig.ts, order=1, family="laguerre",
                 search=SearchOptions(n_starts=6, n_local=3, maxiter=15))
    sols = r.local_solutions
    assert sols[0]["shape"][0] == pytest.approx(r.differentiator.alpha)
    for s in sols[1:]:
        assert s["objective_vs_chosen"] >= -1e-9  # the chosen point is the best one found


@pytest.mark.thesis
def test_family_all_table_and_json(sig):
    r = autotune(sig.y, sig.ts, order=1, family="all", search=FAST)
    assert isinstance(r, AutotuneComparison)
    assert set(r.results) == {"jacobi", "laguerre", "hermite"}
    assert r.best is min(r, key=lambda x: x.objective)
    text = repr(r)
    for row in ("cutoff freq. in rad/s", "delay in samples", "window length", "kappa_P reached"):
        assert row in text
    d = json.loads(r.to_json())
    assert d["best"] == r.best.family
    one = json.loads(r["laguerre"].to_json())
    for key in ("kappa_p", "kappa_cost", "error_norm_db", "nyquist_attenuation_db", "delay",
                "window", "cutoff", "evaluations", "seconds", "differentiator", "filter"):
        assert key in one
    assert od.Laguerre.from_dict(one["differentiator"]) == r["laguerre"].differentiator
    assert "J (3.12) in dB" in str(r["laguerre"])


def test_suggest_kappa_estimates_the_noise_share_without_bias():
    """1 - suggest_kappa estimates the white-noise share of the power.  Over seeds 0..399
    (2000 samples, noise 0.05 on 1 + sin(2 pi 2 t)) the relative error of the share has mean
    +0.2 %, standard deviation 7.8 % and worst case 24 %: the mean of 400 runs is
    within 3 sigma / sqrt(400) = 1.2 % of zero, the spread within 10 %."""
    ts = 1e-3
    t = np.arange(2000) * ts
    x = 1.0 + np.sin(2 * np.pi * 2 * t)
    rel = []
    for seed in range(400):
        y = x + 0.05 * np.random.default_rng(seed).standard_normal(t.size)
        share = 0.05**2 / np.var(y)
        rel.append(((1 - suggest_kappa(y, ts)) - share) / share)
    rel = np.array(rel)
    assert abs(rel.mean()) < 0.012
    assert rel.std() < 0.10
    assert np.abs(rel).max() < 0.30


def test_kappa_auto_and_center():
    rng = np.random.default_rng(0)
    ts = 1e-3
    t = np.arange(2000) * ts
    x = 1.0 + np.sin(2 * np.pi * 2 * t)
    y = x + 0.05 * rng.standard_normal(t.size)
    k = suggest_kappa(y, ts)
    noise_share = 0.05**2 / np.var(y)
    # the worst relative error of the estimated share over seeds 0..399 is 24 % (the
    # statistics: test_suggest_kappa_estimates_the_noise_share_without_bias)
    assert k == pytest.approx(1 - noise_share, abs=0.25 * noise_share)
    with warnings.catch_warnings():
        # a slow signal: kappa_P(T) changes little between window lengths, the root may fall
        # on a jump (the tuner says so with an AutotuneWarning)
        warnings.simplefilter("ignore", AutotuneWarning)
        r = autotune(y, ts, order=1, family="laguerre", kappa="auto", center=True, search=FAST)
    assert r.kappa == pytest.approx(k)
    assert r.kappa_cost < 1e-4 and r.feasible
    assert abs(_independent_kappa(r, y) - k) / k < 1e-4
    assert _independent_nyquist_db(r) <= -50
    assert _independent_error_norm_db(r) <= -60 + 1e-3
    # the offset holds 2/3 of the power: kappa = 0.5 is out of reach unless centred (and the
    # message says so)
    with pytest.raises(ValueError, match=r"holds 66.*center=True"):
        autotune(y, ts, order=1, family="laguerre", kappa=0.5, center=False, search=FAST,
                 strict=True)
    half = autotune(y, ts, order=1, family="laguerre", kappa=0.5, center=True, search=FAST)
    assert half.kappa_cost < 1e-4


# ----------------------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    "y, kw, msg",
    [
        (np.zeros(500), {}, "all zero"),
        (np.full(500, 3.0), {}, "constant"),
        (np.r_[np.ones(10), np.nan, np.ones(10)], {}, "NaN"),
        (np.arange(5.0), {}, "shorter than any admissible window"),
        (None, {"kappa": 0.0}, r"kappa=0.0 must lie in \(0, 1\]"),
        (None, {"kappa": 1.5}, r"kappa=1.5 must lie in \(0, 1\]"),
        (None, {"kappa": "big"}, "kappa='big'"),
        (None, {"family": "chebyshev"}, "family='chebyshev'"),
        (None, {"family": "jacobi", "constraints": Constraints(integer_alpha=True)}, "Laguerre"),
        (None, {"search": replace(FAST, bounds={"alpha": (0.5, 3.0)}), "family": "laguerre",
                "order": 2}, "must exceed order-1"),
        (None, {"constraints": Constraints(disturbances=[(1e9, -40)])}, "Nyquist"),
        (None, {"constraints": Constraints(group_delay_band=(0, 1e9))}, "pi/ts"),
        (None, {"realization": "svf"}, "realization='svf'"),
        (None, {"jmax": -70}, r"unknown keyword\(s\) \['jmax'\]"),
        (None, {"search": FAST, "seed": 3}, "search= and the keyword"),
        (None, {"constraints": {"j_max": -70}}, "must be a Constraints"),
    ],
)
def test_bad_inputs(sig, y, kw, msg):
    y = sig.y if y is None else y
    with pytest.raises(ValueError, match=msg):
        autotune(y, sig.ts, **{"order": 1, "search": FAST, **kw})


def test_unreachable_kappa_names_the_window(sig):
    with pytest.raises(ValueError, match="max_window"):
        autotune(sig.y, sig.ts, order=1, family="laguerre", kappa=0.05, search=FAST,
                 strict=True)


# ----------------------------------------------------------------------------- progress


class _FakeTTY(io.StringIO):
    def isatty(self):
        return True


def test_progress_only_on_a_tty_after_a_second():
    # TerminalProgress is a tqdm bar (delay=after) drawn only on a terminal, erased at close
    import time

    s = io.StringIO()
    p = TerminalProgress(s, after=0.0)
    p(10, 5.0)
    p.close()
    assert s.getvalue() == "" and not p.enabled
    tty = _FakeTTY()
    p = TerminalProgress(tty, after=0.3)
    assert p.enabled and p.available
    p(10, 0.1)
    assert tty.getvalue() == ""  # not yet: short runs show nothing
    time.sleep(0.35)
    p(20, 0.4)
    assert "tuning: 20 evaluations" in tty.getvalue()
    p.close()
    last = tty.getvalue().rsplit("\r", 2)
    assert last[-1] == "" and last[-2].strip() == ""  # the line is blanked, the cursor home
    p.close()  # idempotent


def test_terminal_progress_without_tqdm_is_silent(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "tqdm", None)
    tty = _FakeTTY()
    with TerminalProgress(tty, after=0.0) as p:
        p(10, 5.0)
    assert tty.getvalue() == "" and not p.enabled and not p.available


def test_the_progress_count_keeps_running_through_the_risk_scan(sig):
    # kappa="risk" tunes several kappas: the callback sees one count rising by one per
    # kappa_P evaluation up to the result's total, not a restart per kappa (a Throttle
    # without interval passes every evaluation on)
    from orthodiff.tuning.progress import Throttle

    seen = []
    r = autotune(sig.y, sig.ts, order=1, family="jacobi", kappa="risk", search=TINY,
                 progress=Throttle(lambda n, t: seen.append((n, t)), interval=0.0))
    assert [n for n, _ in seen] == list(range(1, r.evaluations + 1))
    times = [t for _, t in seen]
    assert times == sorted(times)


# ----------------------------------------------------------------------------- derivative risk


def test_derivative_risk_of_white_noise_is_the_noise_gain():
    # pure white noise: E[R] = s2 * sum(taps^2) (Parseval), the signal terms vanish
    y = 0.5 * np.random.default_rng(3).standard_normal(2**14)
    f = od.Jacobi(alpha=2, beta=2, N=1, T=20e-3).discretize(1e-3, order=1)
    r = derivative_risk(f, y)
    assert r == pytest.approx(0.25 * np.sum(f.taps**2), rel=0.08)


def test_derivative_risk_plus_derivative_power_is_the_mse(sig):
    # R + mean |D S|^2 is an unbiased estimate of the error at the filter's delay; the
    # shipped example knows its clean derivative.  R is a small difference of terms of the
    # size of the derivative power P: it must match the true MSE to ~1 % of P, and rank the
    # windows like the true error does
    power = np.mean(sig.derivative(1, 0.0) ** 2)
    mse, risk = [], []
    for L in (20, 40, 60, 120, 200):
        f = od.Jacobi(alpha=2, beta=2, N=1, T=L * sig.ts).discretize(sig.ts, order=1)
        err = (f.apply(sig.y) - sig.derivative(1, f.delay))[L:]
        mse.append(np.mean(err**2))
        risk.append(derivative_risk(f, sig.y))
    mse, risk = np.array(mse), np.array(risk)
    assert np.all(np.abs(risk + power - mse) < 0.015 * power)
    assert np.argmin(risk) == np.argmin(mse) == 1
    assert np.all(np.diff(risk[1:]) > 0) and np.all(np.diff(mse[1:]) > 0)


def test_kappa_risk_picks_the_smallest_estimated_error(sig):
    r = autotune(sig.y, sig.ts, order=1, family="laguerre", kappa="risk", center=True,
                 search=FAST)
    share = 1 - suggest_kappa(sig.y, sig.ts)
    assert [k for k, _ in r.kappa_scan] == pytest.approx(
        [1 - c * share for c in KAPPA_RISK_FACTORS])
    assert r.risk == min(v for _, v in r.kappa_scan)
    assert (r.kappa, r.risk) in r.kappa_scan
    assert r.risk == pytest.approx(derivative_risk(r.filter, sig.y))
    assert "est. RMSE of d1y/dt1" in str(r) and json.loads(r.to_json())["kappa_scan"]
    auto = autotune(sig.y, sig.ts, order=1, family="laguerre", kappa="auto", center=True,
                    search=FAST)

    def rmse(res):
        return np.sqrt(np.mean((res.filter.apply(sig.y) - sig.derivative(1, res.delay))
                               [res.window:] ** 2))

    # kappa="auto" (= 1 - share) smooths too little for a derivative: 37 vs 18 here
    assert rmse(r) < 0.6 * rmse(auto)
    both = autotune(sig.y, sig.ts, order=1, family="all", kappa="risk", center=True,
                    search=FAST)
    assert both.best.risk == min(x.risk for x in both)


def test_kappa_risk_is_deterministic_and_refines_only_the_best_kappa(sig, monkeypatch):
    # the scan calls the internal tuner once per candidate kappa (and once to refine)
    from orthodiff.tuning import search as search_module

    calls = []
    orig = search_module.tune

    def spy(*a, **kw):
        if kw["kappa"] != "risk":
            calls.append((kw["kappa"], kw["search"].n_starts, kw["search"].n_local))
        return orig(*a, **kw)

    monkeypatch.setattr(search_module, "tune", spy)
    a = autotune(sig.y, sig.ts, order=1, family="jacobi", kappa="risk", center=True, search=FAST)
    n_first = len(calls)
    b = autotune(sig.y, sig.ts, order=1, family="jacobi", kappa="risk", center=True, search=FAST)
    assert a.kappa_scan == b.kappa_scan and np.array_equal(a.filter.taps, b.filter.taps)
    # one cheap tuning per candidate kappa, then one full tuning at the kappa of least risk
    first = calls[:n_first]
    assert len(first) == len(KAPPA_RISK_FACTORS) + 1
    assert all(c[1] == 0 for c in first[:-1]) and first[-1][1] == FAST.n_starts
    assert first[-1][0] == a.kappa == min(a.kappa_scan, key=lambda e: e[1])[0]


# ----------------------------------------------------------------------------- option objects


def _same(a, b):
    """Two results equal in everything but the wall time."""
    da, db = a.to_dict(), b.to_dict()
    da.pop("seconds"), db.pop("seconds")
    return da == db


def test_option_objects_check_their_values():
    assert Constraints().j_max == -60.0 and Constraints().kn_max == -50.0
    c = Constraints(disturbances=[[5000, -40]], group_delay_weights=[0, 1])
    assert c.disturbances == ((5000.0, -40.0),) and c.group_delay_weights == (0.0, 1.0)
    for kw, msg in (({"j_max": float("nan")}, "must be finite"),
                    ({"max_delay": -1.0}, "max_delay=-1.0 must be > 0"),
                    ({"disturbances": [5000]}, "must be a pair"),
                    ({"group_delay_band": (10, 5)}, "0 <= w1 < w2"),
                    ({"group_delay_weights": (1, -1)}, "two numbers >= 0")):
        with pytest.raises(ValueError, match=msg):
            Constraints(**kw)
    for kw, msg in (({"prefer": "speed"}, "prefer='speed'"),
                    ({"n_local": 0}, "n_local=0"),
                    ({"seed": 1.5}, "seed=1.5"),
                    ({"n_starts": -1}, "n_starts=-1"),
                    ({"max_window": 0}, "max_window=0")):
        with pytest.raises(ValueError, match=msg):
            SearchOptions(**kw)
    with pytest.raises(ValueError, match="realization='svf'"):
        Realization("svf")
    with pytest.raises(Exception, match="cannot assign"):
        FAST.seed = 4  # frozen


def test_deprecated_flat_keywords_give_the_same_result(sig):
    new = autotune(sig.y, sig.ts, order=1, family="laguerre",
                   constraints=Constraints(j_max=-62, kn_max=-55),
                   search=SearchOptions(prefer="noise", seed=2, n_starts=3, n_local=1,
                                        maxiter=15),
                   realization=Realization(normalize="doe", tol=2e-4))
    with pytest.warns(DeprecationWarning) as rec:
        old = autotune(sig.y, sig.ts, order=1, family="laguerre", j_max=-62, kn_max=-55,
                       prefer="noise", seed=2, n_starts=3, n_local=1, maxiter=15,
                       normalize="doe", tol=2e-4)
    assert _same(new, old)
    msg = str(rec[0].message)
    assert len(rec) == 1 and rec[0].filename == __file__  # the caller's line
    for part in ("constraints=Constraints(j_max=..., kn_max=...)",
                 "search=SearchOptions(prefer=..., seed=..., n_starts=...",
                 "realization=Realization(normalize=..., tol=...)"):
        assert part in msg
    # realization="iir" with the former iir_method keyword, and the risk scan
    with pytest.warns(DeprecationWarning, match="Realization\\(iir_method"):
        old = autotune(sig.y, sig.ts, family="laguerre", realization="iir",
                       iir_method="zoh", search=FAST)
    new = autotune(sig.y, sig.ts, family="laguerre", search=FAST,
                   realization=Realization("iir", iir_method="zoh"))
    assert _same(new, old) and new.filter.method == "zoh"
    with pytest.warns(DeprecationWarning, match="n_starts"):
        old = autotune(sig.y, sig.ts, family="hermite", kappa="risk", center=True, n_starts=3)
    new = autotune(sig.y, sig.ts, family="hermite", kappa="risk", center=True,
                   search=SearchOptions(n_starts=3))
    assert old.kappa_scan == new.kappa_scan and _same(new, old)


def test_public_names_and_the_deprecated_module():
    import orthodiff.tuning as tuning

    for name in ("autotune", "AutotuneResult", "AutotuneComparison", "AutotuneWarning",
                 "kappa_p", "derivative_risk"):
        assert getattr(od, name) is getattr(tuning, name)
    with pytest.warns(DeprecationWarning, match="orthodiff.tuning"):
        import orthodiff.autotuning as shim

        importlib.reload(shim)  # warns again (the first import may have been another test's)
    assert shim.autotune is autotune and shim.KAPPA_RISK_FACTORS is KAPPA_RISK_FACTORS
    with pytest.raises(AttributeError):
        shim._Problem  # noqa: B018


def test_search_error_norm_is_the_library_error_norm_or_inf(sig):
    from orthodiff.tuning.problem import search_error_norm_db

    f = od.Laguerre(alpha=3.3, N=1, T=9.3e-4).discretize(sig.ts, 1)
    assert search_error_norm_db(f) == error_norm(f, rtol=1e-3, max_nodes=1024)
    assert search_error_norm_db(f) == pytest.approx(error_norm(f), abs=1e-3)
    orphan = FIRFilter(taps=f.taps, ts=sig.ts, order=1, delay=f.delay)  # no continuous parent
    assert search_error_norm_db(orphan) == np.inf


def test_cost_is_a_deprecated_name_of_kappa_cost(sig):
    r = autotune(sig.y, sig.ts, order=1, family="laguerre", kappa=0.99)
    with pytest.warns(DeprecationWarning, match="kappa_cost"):
        assert r.cost == r.kappa_cost < 1e-5
    assert "cost" not in r.to_dict() and r.to_dict()["kappa_cost"] == r.kappa_cost


@pytest.mark.parametrize("kw, match", [
    (dict(j_max="x"), "j_max='x' must be a real number"),
    (dict(kn_max=float("nan")), "kn_max=nan must be finite"),
    (dict(group_delay_band=(1.0,)), "must be a pair"),
    (dict(group_delay_band=(5.0, 1.0)), "0 <= w1 < w2"),
    (dict(disturbances=[(100.0, "a")]), "max_db='a'"),
    (dict(group_delay_weights=("a", 1)), "group_delay_weights='a'"),
])
def test_constraints_name_the_bad_value(kw, match):
    from orthodiff.tuning import Constraints

    with pytest.raises(ValueError, match=match):
        Constraints(**kw)


@pytest.mark.parametrize("cls, kw, match", [
    ("Realization", dict(method="simpson"), "method='simpson'"),
    ("Realization", dict(normalize="x"), "normalize='x'"),
    ("Realization", dict(tol=2), "tol=2"),
    ("Realization", dict(iir_method="tustin"), "iir_method='tustin'"),
    ("SearchOptions", dict(bounds=5), "bounds=5"),
])
def test_option_objects_check_their_values_at_construction(cls, kw, match):
    import orthodiff.tuning as tuning

    with pytest.raises(ValueError, match=match):
        getattr(tuning, cls)(**kw)
