"""Issue 11 items 1 and 3: the test problems with known truth (orthodiff.examples), tuning that
always answers (relaxation of unreachable constraints) and the estimated RMSE against truth."""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import orthodiff as od

GENERATORS = {
    "swept_sine": od.examples.swept_sine,
    "triangle_wave": od.examples.triangle_wave,
    "damped_step": od.examples.damped_step,
    "two_tones": od.examples.two_tones,
}


# --- the generators --------------------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(GENERATORS))
def test_generator_snr_seed_and_order0(name):
    s = GENERATORS[name](snr_db=17.0, seed=5)
    assert s.name == name
    snr = 10 * np.log10(np.sum(s.y ** 2) / np.sum((s.y - s.x) ** 2))
    assert abs(snr - 17.0) < 1e-9
    assert np.allclose(np.std(s.y - s.x), s.noise_std, rtol=0.1)
    np.testing.assert_allclose(s.derivative(0), s.x, rtol=0, atol=1e-12)
    again = GENERATORS[name](snr_db=17.0, seed=5)
    np.testing.assert_array_equal(again.y, s.y)
    other = GENERATORS[name](snr_db=17.0, seed=6)
    assert not np.array_equal(other.y, s.y)
    np.testing.assert_array_equal(other.x, s.x)


@pytest.mark.parametrize("name", sorted(GENERATORS))
@pytest.mark.parametrize("order", [1, 2, 3])
def test_generator_derivatives_are_consistent(name, order):
    """x^(n) is the central difference of x^(n-1) (4th-order stencil over delays +-h, +-2h)
    away from the jumps of the truth: the closed forms agree with each other."""
    s = GENERATORS[name]()
    h = 1e-4 * s.ts
    f = [s.derivative(order - 1, delay=-k * h) for k in (2, 1, -1, -2)]
    num = (-f[0] + 8 * f[1] - 8 * f[2] + f[3]) / (12 * h)
    exact = s.derivative(order)
    m = np.ones(s.t.size, dtype=bool)
    for c in s.discontinuities(order - 1) + s.discontinuities(order):
        m &= np.abs(s.t - c) > 3 * h
    scale = np.max(np.abs(exact)) + 1.0
    np.testing.assert_allclose(num[m], exact[m], rtol=0, atol=1e-5 * scale)


@settings(max_examples=15, deadline=None)
@given(delay_samples=st.floats(0.0, 40.0), fs=st.sampled_from([200.0, 1000.0, 8000.0]))
def test_generator_delay_shifts_the_truth(delay_samples, fs):
    """derivative(order, delay) is derivative(order) of the time t - delay, at any rate."""
    s = od.examples.two_tones(fs=fs, duration=400 / fs * 2)
    d = delay_samples / fs
    w = [2 * math.pi * f for f in s.frequencies_hz]
    expect = sum(a * wi * np.cos(wi * (s.t - d) + p)
                 for a, wi, p in zip(s.amplitudes, w, s.phases))
    np.testing.assert_allclose(s.derivative(1, d), expect, rtol=1e-12, atol=1e-9)


def test_swept_sine_frequency_and_peak_derivative():
    s = od.examples.swept_sine()
    assert (s.t.size, s.ts, s.f0_hz, s.f1_hz) == (1000, 1e-3, 2.0, 62.0)
    fi = s.instantaneous_frequency_hz()
    assert fi[0] == 2.0 and abs(fi[-1] - (62.0 - 0.06)) < 1e-9
    # the envelope of x' is a * phi'(t): its last local maximum nears 2 pi 62
    assert 0.95 * 2 * math.pi * 62 < np.max(np.abs(s.derivative(1))) <= 2 * math.pi * 62


def test_triangle_corners_slopes_and_valid():
    s = od.examples.triangle_wave()
    assert s.corners == tuple(math.sqrt(math.pi / 2 + k * math.pi) for k in range(5))
    # the line through the corners: values alternate +-1
    v = np.interp(s.corners, s.t, s.x)
    np.testing.assert_allclose(np.abs(v), 1.0, atol=0.05)
    d1 = s.derivative(1)
    assert np.allclose(d1[(s.t > 0.01) & (s.t < s.corners[0])], 1 / s.corners[0])
    assert np.all(s.derivative(2) == 0)
    # an L-tap window holding samples on both sides of a corner (off the grid) is excluded:
    # L - 1 estimates per corner, and the L - 1 of the warm-up
    for L in (1, 7, 20):
        assert int((~s.valid(2, window=L)).sum()) == (L - 1) * 6
        assert int((~s.valid(1, window=L, jumps="exclude")).sum()) == (L - 1) * 6
        assert int((~s.valid(1, window=L)).sum()) == L - 1  # x' is a function: only warm-up
    m = s.valid(2, window=7)
    k = math.ceil(s.corners[0] / s.ts)
    assert m[k - 1] and not m[k] and not m[k + 5] and m[k + 6]
    assert s.valid(0, window=7).sum() == s.t.size - 6


def test_damped_step_closed_form():
    s = od.examples.damped_step(zeta=0.5, f_n_hz=5.0, t_step=0.1, offset=2.0, amplitude=-3.0)
    u = s.t - 0.1
    wn, z = 2 * math.pi * 5.0, 0.5
    wd = wn * math.sqrt(1 - z * z)
    x = 2.0 - 3.0 * (1 - np.exp(-z * wn * u) * (np.cos(wd * u) + z * wn / wd * np.sin(wd * u)))
    after = u >= 0
    np.testing.assert_allclose(s.x[after], x[after], atol=1e-12)
    assert np.all(s.x[~after] == 2.0)
    # x' = a wn / sqrt(1 - z^2) e^{-z wn u} sin(wd u) (the impulse response)
    x1 = -3.0 * wn / math.sqrt(1 - z * z) * np.exp(-z * wn * u) * np.sin(wd * u)
    np.testing.assert_allclose(s.derivative(1)[after], x1[after], atol=1e-9)
    assert s.discontinuities(1) == () and s.discontinuities(2) == (0.1,)


@pytest.mark.parametrize("call, match", [
    (lambda: od.examples.swept_sine(f1_hz=600.0), "f1_hz=600.0 must lie in"),
    (lambda: od.examples.swept_sine(snr_db=0.0), "snr_db=0.0 must be > 0"),
    (lambda: od.examples.damped_step(zeta=1.0), r"zeta=1.0 must lie in \(0, 1\)"),
    (lambda: od.examples.damped_step(t_step=0.6), "t_step=0.6 must lie in"),
    (lambda: od.examples.two_tones(phases=(0.0,)), "same non-zero length"),
    (lambda: od.examples.triangle_wave(duration=0.001), "gives 0 samples"),
    (lambda: od.examples.triangle_wave(seed=-1), "seed=-1 must be an integer >= 0"),
])
def test_generator_bad_input(call, match):
    with pytest.raises(ValueError, match=match):
        call()


# --- item 1: always an answer ------------------------------------------------------------------

from orthodiff.discrete.analysis import error_norm  # noqa: E402
from orthodiff.tuning import (  # noqa: E402
    Constraints,
    RelaxedConstraintWarning,
    SearchOptions,
    autotune,
    derivative_rmse_interval,
    relaxation_db,
    suggest_kappa,
)
from orthodiff.tuning.problem import (  # noqa: E402
    TuningProblem,
    initial_shape,
    realised_attenuation_db,
    shape_bounds,
)

TINY = SearchOptions(n_starts=0, n_local=1, maxiter=5)
FAST = SearchOptions(n_starts=2, n_local=1, maxiter=10)

#: The problems of issue 11 (the second-derivative case is every problem at order 2).
PROBLEMS = {
    "swept_sine": lambda seed=11: od.examples.swept_sine(seed=seed),
    "triangle_wave": lambda seed=11: od.examples.triangle_wave(seed=seed),
    "damped_step": lambda seed=11: od.examples.damped_step(seed=seed),
    "two_tones": lambda seed=11: od.examples.two_tones(seed=seed),
    "two_tones_10dB": lambda seed=11: od.examples.two_tones(snr_db=10.0, seed=seed),
}
UNITS = {"j_max": "dB", "kn_max": "dB", "max_delay": "s", "max_window": "samples", "kappa": ""}


def _tune(s, **kw):
    """autotune, with the relaxation warning recorded (it must come exactly when relaxed)."""
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        r = autotune(s.y, s.ts, **kw)
    relax = [w for w in seen if issubclass(w.category, RelaxedConstraintWarning)]
    jump = [w for w in seen if "kappa_P reaches" in str(w.message)]  # whole-sample windows
    others = [w for w in seen if issubclass(w.category, od.OrthodiffWarning)
              and w not in relax and w not in jump]
    assert not others, [str(w.message) for w in others]
    # the kappa_P mismatch of a whole-sample window is said, never silent
    results = list(r) if isinstance(r, od.AutotuneComparison) else [r]
    assert bool(jump) == any(x.kappa_cost > 1e-6 for x in results)
    return r, relax


def _check_result(r, s, order, relax_warnings):
    """The facts every result states about itself, checked independently."""
    f = r.filter
    # the stated delay and window are the filter's ...
    assert r.delay == f.delay and r.window == f.window
    assert r.delay_samples == pytest.approx(f.delay / s.ts, rel=1e-12)
    # ... and the filter differentiates t^(n+1) exactly at that delay (degree of exactness),
    # where its taps realise the design (a relaxed J far above -60 dB means they do not: the
    # design's delay then describes the design, not the taps; see the report of issue 11)
    if r.error_norm_db <= -30.0:
        p = s.t ** (order + 1)
        out = f.apply(p)[f.window - 1:]
        exact = math.factorial(order + 1) * (s.t - f.delay)[f.window - 1:]
        np.testing.assert_allclose(out, exact, rtol=0, atol=1e-4 * np.max(np.abs(exact)))
    # the constraints reported are those of the filter, recomputed here
    J = float(error_norm(r.fir_filter, db=True))
    assert J == pytest.approx(r.error_norm_db, abs=0.05)
    kN = realised_attenuation_db(f, math.pi / s.ts, r.differentiator.cutoff)
    assert kN == pytest.approx(r.nyquist_attenuation_db, abs=1e-9)
    assert r.constraints["j_max"]["ok"] == (r.error_norm_db <= r.constraints["j_max"]["bound"])
    assert r.constraints["kn_max"]["ok"] == (kN <= r.constraints["kn_max"]["bound"])
    # relaxed names exactly the bounds that do not hold (and kappa if it moved)
    broken = {k for k, c in r.constraints.items() if not c["ok"] and c["bound"] is not None}
    assert set(r.relaxed) - {"kappa"} == broken
    for name, e in r.relaxed.items():
        assert e["unit"] == UNITS.get(name, "dB")
        if name != "kappa":
            assert e["requested"] == r.constraints[name]["bound"]
            assert e["reached"] == r.constraints[name]["value"]
    if "kappa" in r.relaxed:
        assert r.relaxed["kappa"]["reached"] == r.kappa != r.relaxed["kappa"]["requested"]
    assert r.kappa_cost < 0.05  # on the (possibly relaxed) level set, up to a window's jump
    assert r.feasible == (not r.relaxed)
    assert (r.relaxation_db > 0) == bool(r.relaxed)
    assert len(relax_warnings) == (1 if r.relaxed else 0)
    if r.relaxed:
        msg = str(relax_warnings[0].message)
        assert all(name in msg for name in r.relaxed) and "strict=True" in msg
        assert "RELAXED" in repr(r)
    else:
        assert "RELAXED" not in repr(r)
    # an RMSE a user can read, with its interval, for every kappa mode
    lo, hi = r.rmse_interval
    assert 0 < lo <= r.rmse <= hi < math.inf
    assert "est. RMSE" in repr(r) and "risk" not in repr(r).split("\n", 2)[-1]


@pytest.mark.parametrize(("name", "order"), [
    (name, order) for name in sorted(PROBLEMS) for order in (1, 2)
    if not (name == "triangle_wave" and order == 2)  # its x'' is a train of impulses
])
def test_every_problem_and_kappa_mode_answers(name, order):
    s = PROBLEMS[name]()
    fams = ["jacobi", "laguerre", "hermite"]
    modes = [0.99, "auto", "risk"]
    for i, kappa in enumerate(modes):
        fam = fams[(i + order + len(name)) % 3]  # each family meets each mode over the grid
        r, relax = _tune(s, order=order, family=fam, kappa=kappa, search=TINY)
        assert r.family == fam and r.order == order
        _check_result(r, s, order, relax)
        if kappa == "risk":
            assert not r.relaxed  # kappa is the tuner's choice: the scan goes on instead


def test_default_path_swept_sine_auto_moves_kappa_not_the_bounds():
    """Issue 11: kappa='auto' raised on the swept sine (kn_max unreachable for the short
    windows of the suggested kappa).  Default search options, family='all'."""
    s = od.examples.swept_sine()
    with pytest.raises(ValueError, match=r"relax kn_max=-50.0 dB"):
        autotune(s.y, s.ts, order=1, family="hermite", kappa="auto", strict=True)
    r, relax = _tune(s, order=1, family="all", kappa="auto")
    k0 = suggest_kappa(s.y, s.ts)
    assert set(r.relaxed) == {"kappa"}
    assert r.relaxed["kappa"]["requested"] == pytest.approx(k0, rel=1e-12)
    assert r.relaxed["kappa"]["reached"] < k0  # longer windows: the aliasing bound holds
    assert all(c["ok"] for c in r.constraints.values())  # every bound holds ...
    assert not r.feasible  # ... yet the suggested kappa was not met: not "feasible"
    _check_result(r.best, s, 1, relax)
    # the chosen family needed the least relaxation of the three
    assert r.best.relaxation_db == min(x.relaxation_db for x in r)


def test_swept_sine_risk_scans_on_until_the_bounds_hold():
    s = od.examples.swept_sine()
    r, relax = _tune(s, order=1, family="all", kappa="risk", search=TINY, strict=True)
    assert not relax and not r.relaxed and r.feasible
    share = 1 - suggest_kappa(s.y, s.ts)
    # the scan went beyond its five factors (all of which violate kn_max here)
    assert min(k for k, _ in r.kappa_scan) < 1 - 4.0 * share
    assert r.kappa < 1 - 4.0 * share


@pytest.mark.parametrize("family", ["jacobi", "laguerre", "hermite"])
def test_triangle_kappa_099_relaxes_for_every_family(family):
    """Issue 11: kappa=0.99 raised for every family on PyNumDiff's triangle (noise of standard
    deviation 0.5, about 1 dB)."""
    s = od.examples.triangle_wave(snr_db=1.0)
    with pytest.raises(ValueError, match="satisfies the constraints; relax|so close to 1"):
        autotune(s.y, s.ts, order=1, family=family, kappa=0.99, search=FAST, strict=True)
    r, relax = _tune(s, order=1, family=family, kappa=0.99, search=FAST)
    assert r.relaxed
    if "kappa" in r.relaxed:  # moving kappa cost less than relaxing the bounds at 0.99
        assert set(r.relaxed) == {"kappa"} and r.relaxed["kappa"]["requested"] == 0.99
        assert r.kappa == r.relaxed["kappa"]["reached"] < 0.99 and r.feasible is False
        assert r.error_norm_db <= -60 and r.nyquist_attenuation_db <= -50
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", od.OrthodiffWarning)
            kept = autotune(s.y, s.ts, order=1, family=family, kappa=r.kappa, search=FAST)
        assert not kept.relaxed  # the kappa reached is one whose level set meets the bounds
    else:  # the level set kappa_P = 0.99 is kept
        assert r.kappa == 0.99 and abs(r.kappa_p - 0.99) < 0.05
    _check_result(r, s, 1, relax)
    json.loads(r.to_json())["relaxed"]  # noqa: B018 - in the JSON form


def test_least_relaxation_beats_the_systematic_and_sampled_shapes():
    """The returned design's relaxation is no larger than that of the systematic shape or of
    any shape of a coarse grid on the same level set (the definition of the least)."""
    s = od.examples.triangle_wave(snr_db=1.0)
    r, _ = _tune(s, order=1, family="laguerre", kappa=0.99, search=FAST)
    prob = TuningProblem(s.y - s.y.mean(), s.ts, 1, "laguerre", 0.99, center=True,
                         box=shape_bounds("laguerre", 1))
    shapes = [initial_shape("laguerre", 1, prob.bounds)] + [(a,) for a in (0.5, 2.0, 5.0, 9.0)]
    others = [prob.relaxation(prob.evaluate(sh))[0] for sh in shapes]
    assert r.relaxation_db <= min(others) + 0.5  # 0.5 dB: the realised vs the search's J


def test_hermite_has_one_design_per_kappa_and_relaxes_exactly_its_violations():
    s = od.examples.two_sines()
    r, relax = _tune(s, order=1, family="hermite", constraints=Constraints(kn_max=-150.0))
    assert set(r.relaxed) == {"kn_max"}
    assert r.relaxation_db == pytest.approx(r.nyquist_attenuation_db + 150.0)
    free = autotune(s.y, s.ts, order=1, family="hermite")
    assert r.params == free.params  # the same (only) design on the level set
    _check_result(r, s, 1, relax)


@pytest.mark.parametrize("kappa, kind", [(1 - 1e-9, "short"), (0.05, "long")])
def test_empty_level_set_relaxes_kappa_to_the_nearest_reachable(kappa, kind):
    s = od.examples.two_sines()
    # (short windows of small alpha reach kappa_P = 1: the bounds keep alpha away from them)
    search = replace(TINY, bounds={"alpha": (10.0, 16.0)}) if kind == "short" else TINY
    with pytest.raises(ValueError, match="so close to 1" if kind == "short" else "max_window"):
        autotune(s.y, s.ts, order=1, family="laguerre", kappa=kappa, search=search,
                 strict=True)
    r, relax = _tune(s, order=1, family="laguerre", kappa=kappa, search=search)
    assert "kappa" in r.relaxed and r.relaxed["kappa"]["requested"] == kappa
    k = r.relaxed["kappa"]["reached"]
    assert (k < kappa) if kind == "short" else (k > kappa)
    if kind == "long":
        assert r.window >= 0.9 * (s.y.size // 2)  # the longest admissible window reaches it
        beyond = k - 0.02
    else:  # the shortest realisable windows (cutoff below Nyquist) reach it
        beyond = 1 - (1 - k) / 1.5  # beyond the bisection's precision (a factor 1.09)
    _check_result(r, s, 1, relax)
    # nearest: a kappa a little further towards the request is out of reach
    with pytest.raises(ValueError):
        autotune(s.y, s.ts, order=1, family="laguerre", kappa=beyond, search=search,
                 strict=True)


def test_max_delay_is_relaxed_in_seconds():
    s = od.examples.two_sines()
    bound = 4 * s.ts
    r, relax = _tune(s, order=1, family="laguerre", search=FAST,
                     constraints=Constraints(max_delay=bound))
    e = r.relaxed["max_delay"]
    assert e["requested"] == bound and e["reached"] == r.delay > bound and e["unit"] == "s"
    assert relaxation_db(r.relaxed) >= 20 * math.log10(r.delay / bound) - 1e-9
    _check_result(r, s, 1, relax)


def test_family_all_prefers_the_families_without_relaxation():
    s = od.examples.swept_sine()
    r, relax = _tune(s, order=1, family="all", kappa=0.99, search=TINY)
    assert any(x.relaxed for x in r) and not r.best.relaxed and not relax
    assert r.best.objective == min(x.objective for x in r if not x.relaxed)
    table = repr(r)
    assert "RELAXED " in table  # the relaxed family's column says so
    # every family relaxed: the least relaxation wins
    t = od.examples.triangle_wave(snr_db=1.0)
    c, relax = _tune(t, order=1, family="all", kappa=0.99, search=TINY)
    assert all(x.relaxed for x in c) and len(relax) == 1
    assert c.best.relaxation_db == min(x.relaxation_db for x in c)
    assert "family='all': every family needed a relaxation" in str(relax[0].message)


def test_strict_must_be_a_bool():
    s = od.examples.two_sines()
    with pytest.raises(TypeError, match="strict='yes' must be True or False"):
        autotune(s.y, s.ts, order=1, family="hermite", strict="yes")


def test_adaptive_retuning_does_not_accept_relaxed_designs():
    """AdaptiveDifferentiator tunes strictly: where no design meets its constraints (a
    Nyquist bound no Hermite filter reaches) its first tuning is the ValueError naming the
    bound, never a relaxed filter taken silently."""
    from orthodiff.adaptive import AdaptiveDifferentiator

    s = od.examples.two_sines()
    ad = AdaptiveDifferentiator(s.ts, order=1, family="hermite", kappa=0.99, window=1000,
                                constraints=Constraints(kn_max=-300.0))
    with pytest.raises(ValueError, match="relax kn_max"):
        ad.process(s.y)


# --- item 3: an RMSE with an interval, against the truth ----------------------------------


@pytest.fixture(scope="module")
def tuned_filters():
    """One filter per (problem, order, family), tuned with kappa='auto' on seed 4."""
    out = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", od.OrthodiffWarning)
        for name, g in PROBLEMS.items():
            for order in (1, 2):
                if name == "triangle_wave" and order == 2:
                    continue
                s = g(seed=4)
                for fam in ("jacobi", "laguerre", "hermite"):
                    r = autotune(s.y, s.ts, order=order, family=fam, kappa="auto", search=TINY)
                    out.append((name, order, fam, r.filter))
    return out


def test_rmse_estimate_within_the_stated_factor_of_the_truth(tuned_filters):
    """On seeds the tuning did not see (54 cases): within a factor 1.7 of the true RMSE in 90 %
    of the cases and 3 in all, the truth inside the interval in at least 90 % of them (the
    docstring of derivative_rmse_interval states what was measured: 1.62 / 2.57 / 98 %
    here, 1.37 / 2.93 / 98 % on 396 other filters)."""
    ratios, inside = [], []
    for name, order, _, f in tuned_filters:
        for seed in (5, 6):
            s = PROBLEMS[name](seed=seed)
            e = derivative_rmse_interval(f, s.y)
            true = s.true_rmse(f.apply(s.y), order, f.delay, f.window)
            ratios.append(e.rmse / true)
            inside.append(e.low <= true <= e.high)
    fac = np.maximum(np.array(ratios), 1 / np.array(ratios))
    assert np.quantile(fac, 0.9) <= 1.7, np.sort(fac)[-10:]
    assert np.max(fac) <= 3.0
    assert np.mean(inside) >= 0.9


@settings(max_examples=10, deadline=None)
@given(scale=st.floats(1e-3, 1e3), fs=st.sampled_from([250.0, 1000.0, 16000.0]),
       seed=st.integers(0, 50))
def test_rmse_interval_scales_with_the_signal_and_covers_sines(scale, fs, seed):
    """The estimate and its interval scale with the amplitude (units of y / s^n) and hold the
    truth for two tones at any sampling rate."""
    s = od.examples.two_tones(fs=fs, duration=1300 / fs * 2, seed=seed,
                              frequencies_hz=(7 * math.sqrt(2) * fs / 1000,
                                              13 * math.pi * fs / 1000))
    f = od.Jacobi(alpha=3, beta=3, N=1, T=30 / fs).discretize(1 / fs, order=1)
    e1 = derivative_rmse_interval(f, s.y)
    e2 = derivative_rmse_interval(f, scale * s.y)
    for a, b in zip(e1[:3], e2[:3]):
        assert b == pytest.approx(scale * a, rel=1e-9)
    true = s.true_rmse(f.apply(s.y), 1, f.delay, f.window)
    assert e1.low <= true <= e1.high


def test_rmse_interval_of_white_noise_is_the_noise_gain():
    y = 0.5 * np.random.default_rng(3).standard_normal(8192)
    f = od.Jacobi(alpha=2, beta=2, N=1, T=20e-3).discretize(1e-3, order=1)
    e = derivative_rmse_interval(f, y)
    true = 0.5 * np.sqrt(np.sum(f.taps ** 2))
    assert e.low <= true <= e.high and e.rmse == pytest.approx(true, rel=0.05)
    with pytest.raises(ValueError, match="z=0 must be > 0"):
        derivative_rmse_interval(f, y, z=0)


@settings(max_examples=12, deadline=None)
@given(margin=st.floats(-30.0, 30.0).filter(lambda m: abs(m) >= 1e-6),  # not a tie
       fs_scale=st.sampled_from([0.1, 1.0, 10.0]))
def test_hermite_relaxes_kn_max_exactly_when_it_is_out_of_reach(margin, fs_scale):
    """Hermite has one design on a level set: something is relaxed iff kn_max lies below that
    design's attenuation, whatever the time scale; either kn_max, to exactly that attenuation,
    or kappa, to one whose design meets the bound, whichever is the smaller relaxation."""
    s = od.examples.two_sines()
    ts = s.ts * fs_scale
    free = autotune(s.y, ts, order=1, family="hermite", constraints=Constraints(kn_max=100.0))
    bound = free.nyquist_attenuation_db + margin
    with warnings.catch_warnings():  # the relaxation, and a moved kappa's whole-sample jump
        warnings.simplefilter("ignore", od.tuning.AutotuneWarning)
        r = autotune(s.y, ts, order=1, family="hermite", constraints=Constraints(kn_max=bound))
    if margin < 0 and "kappa" in r.relaxed:
        # kappa moved to one whose design meets the bound, for less than the bound's excess
        assert set(r.relaxed) == {"kappa"} and not r.feasible
        assert r.nyquist_attenuation_db <= bound and r.relaxation_db <= -margin + 1e-9
    elif margin < 0:
        assert r.params == free.params
        assert r.relaxed == {"kn_max": {"requested": bound, "reached": r.nyquist_attenuation_db,
                                        "unit": "dB"}}
        assert r.relaxation_db == pytest.approx(-margin, abs=1e-9) and not r.feasible
    if margin < 0:
        with pytest.raises(ValueError, match="relax kn_max"):
            autotune(s.y, ts, order=1, family="hermite", constraints=Constraints(kn_max=bound),
                     strict=True)
    else:
        assert r.params == free.params and r.relaxed == {} and r.feasible


def test_signal_bins_rarely_counts_a_white_noise_band_as_signal():
    """Over 2,000 white-noise periodograms no band passes the band test (BAND_FALSE_ALARM =
    1e-4 per record); with the former Gaussian threshold about 2 in 1,000 records did."""
    from orthodiff.tuning.measures import BAND_FALSE_ALARM, signal_bins

    rng = np.random.default_rng(11)
    single = 2.0 * np.log(4097)
    false = 0
    for _ in range(2000):
        P = rng.exponential(1.0, 4097)
        false += bool(np.any(signal_bins(P, 1.0) & (P <= single)))
    assert BAND_FALSE_ALARM == 1e-4 and false <= 2


@pytest.mark.parametrize("seed", [1001, 3036, 3117, 3969])
def test_derivative_rmse_of_sines_in_weak_noise_is_not_inflated_by_a_noise_band(seed):
    """Records where a noise band at high frequency passed the former band test: the
    estimated RMSE was 1.9-2.6 times the true one; now within 15 %."""
    from orthodiff.tuning import derivative_rmse

    ts = 1e-3
    t = np.arange(8192) * ts
    w1, w2 = 2 * np.pi * 3, 2 * np.pi * 11
    y = np.sin(w1 * t) + 0.3 * np.sin(w2 * t) + 0.01 * np.random.default_rng(seed).standard_normal(
        t.size)
    f = od.Jacobi(alpha=3, beta=3, N=1, T=20 * ts).discretize(ts, order=1)
    tt = t - f.delay
    truth = w1 * np.cos(w1 * tt) + 0.3 * w2 * np.cos(w2 * tt)
    true = np.sqrt(np.mean((f.apply(y) - truth)[20:] ** 2))
    assert derivative_rmse(f, y) == pytest.approx(true, rel=0.15)


@pytest.mark.parametrize("order", [1, 2])
def test_low_snr_moves_kappa_rather_than_return_a_filter_worse_than_no_estimate(order):
    """10 dB SNR, kappa=0.99: the level set needs windows so short that J would be relaxed to
    about 0 dB; moving kappa costs fewer dB and keeps every bound.  Error / RMS of the true
    derivative, bounds relaxed at 0.99 (before): 2.45 (n=1), 21 (n=2); kappa moved: 1.57 and
    2.95 (10 dB leaves a hard problem: the truth-tuned best of our families reaches 0.64 at
    n=1)."""
    s = od.examples.two_tones(snr_db=10.0)
    r, relax = _tune(s, order=order, family="jacobi", kappa=0.99, search=FAST)
    assert set(r.relaxed) == {"kappa"} and len(relax) == 1
    assert r.error_norm_db <= -60 and r.nyquist_attenuation_db <= -50
    truth = s.derivative(order, r.delay)[s.valid(order, r.delay, r.window)]
    true = s.true_rmse(r.apply(s.y), order, r.delay, r.window)
    assert true < {1: 2.0, 2: 5.0}[order] * np.sqrt(np.mean(truth**2))
    assert r.rmse_interval[0] <= true <= r.rmse_interval[1]
