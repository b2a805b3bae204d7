"""The delay/accuracy front of autotune (issue 11, items 2 and 4): ``res.front``, ``res.pick``,
``res.plot_front``, ``orthodiff tune --front``.

The fronts are computed once per module on problems with known truth (h11-relax's generators
and the shipped example at two noise levels), first and second derivatives, one family and
all three, with and without a tuned result among the candidates.
"""

from __future__ import annotations

import dataclasses
import json
import math
import warnings

import needs
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import orthodiff as od
from orthodiff.cli import main
from orthodiff.discrete.fir import FIRFilter, design_fir
from orthodiff.tuning import derivative_rmse, derivative_rmse_interval
from orthodiff.tuning.front import (
    AGREEMENT,
    MIN_GAIN,
    ErrorEstimate,
    Front,
    FrontPoint,
    compute_front,
    front_shapes,
    pareto,
)

E = od.examples


def _case(name):
    """(signal, order, result or None, front) of one named case."""
    if name == "two_tones/all/1":  # a non-periodic two-tone record, all families
        s = E.two_tones()
        r = od.autotune(s.y, s.ts, order=1, family="all")
        return s, 1, r, r.front
    if name == "damped_step/jacobi/2":  # second derivative of a ringing step response
        s = E.damped_step()
        r = od.autotune(s.y, s.ts, order=2, family="jacobi")
        return s, 2, r, r.front
    if name == "two_sines/laguerre/2":  # the shipped example, second derivative
        s = E.two_sines()
        r = od.autotune(s.y, s.ts, order=2, family="laguerre")
        return s, 2, r, r.front
    if name == "two_sines_10dB/front/1":  # low SNR, the front alone (no tuned result)
        s = E.two_sines(snr_db=10)
        return s, 1, None, compute_front(s.y, s.ts, 1, ("laguerre", "hermite"))
    raise KeyError(name)  # pragma: no cover


CASES = ["two_tones/all/1", "damped_step/jacobi/2", "two_sines/laguerre/2",
         "two_sines_10dB/front/1"]
_CACHE: dict = {}


@pytest.fixture(scope="module", params=CASES)
def case(request):
    if request.param not in _CACHE:
        _CACHE[request.param] = _case(request.param)
    return _CACHE[request.param]


def _get(name):
    if name not in _CACHE:
        _CACHE[name] = _case(name)
    return _CACHE[name]


def _true_rmse(s, f, order, jumps="keep"):
    est = f.apply(s.y)
    if hasattr(s, "true_rmse"):
        return s.true_rmse(est, order, f.delay, f.window, jumps=jumps)
    e = (est - s.derivative(order, f.delay))[f.window:]
    return float(np.sqrt(np.mean(e * e)))


# ------------------------------------------------------------------------------ the front
def test_front_is_monotone(case):
    _, _, _, front = case
    assert isinstance(front, Front) and len(front) >= 3
    d, r = front.delays, front.rmses
    assert np.all(np.diff(d) > 0), d          # delay strictly up
    assert np.all(np.diff(r) < 0), r          # estimated error strictly down
    tuned = np.array([p.source == "autotune" for p in front])
    steps = ~(tuned[1:] | tuned[:-1])        # steps next to the tuned design may be finer
    assert np.all((r[1:] < (1 - MIN_GAIN) * r[:-1])[steps])
    assert np.all(np.isfinite(r)) and np.all(r > 0)


def test_each_point_states_its_filter(case):
    s, order, _, front = case
    for p in front:
        f = p.filter
        assert isinstance(p, FrontPoint) and isinstance(f, FIRFilter)
        assert p.delay == f.delay and p.window == f.window
        assert p.delay_samples == pytest.approx(f.delay_samples, rel=0, abs=1e-9)
        d = f.differentiator
        assert (p.family, p.N, p.theta, p.T) == (d.family, d.N, d.theta, d.T)
        assert p.theta_mode == d.theta_mode
        assert p.noise_gain == pytest.approx(float(np.sum(f.taps ** 2)), rel=1e-12)
        assert p.differentiator is d and p.params == d.params()


def test_each_point_is_a_valid_realised_filter_with_its_estimate(case):
    s, order, _, front = case
    y = s.y
    for p in front:
        f = p.filter
        assert f.order == order and f.ts == s.ts and np.all(np.isfinite(f.taps))
        # the realised design gives these taps again (the filter is what it says it is)
        again = design_fir(f.differentiator, s.ts, order, f.method, normalize=f.normalize,
                           cells=f.window)
        np.testing.assert_allclose(again.taps, f.taps, rtol=1e-12,
                                   atol=1e-12 * np.abs(f.taps).max())
        assert again.delay == pytest.approx(f.delay, abs=1e-15)
        # exact for polynomials up to degree `order` at the stated delay
        t = np.arange(3 * f.window) * s.ts
        poly = 3.0 * t ** order / math.factorial(order) + 2.0 * t + 1.0
        out = f.apply(poly)[f.window:]
        exact = 3.0 + (2.0 if order == 1 else 0.0)
        np.testing.assert_allclose(out, exact, rtol=1e-6,
                                   atol=1e-9 * np.abs(f.taps).sum() * (t[-1] + 1) ** order)
        # its stated estimate is derivative_rmse's, recomputed independently of the front,
        # with derivative_rmse_interval's uncertainty
        assert p.rmse == pytest.approx(derivative_rmse(f, y), rel=1e-9)
        e = derivative_rmse_interval(f, y)
        assert p.rmse_interval == pytest.approx((e.low, e.high), rel=1e-9)
        assert e.low <= p.rmse * (1 + 1e-12) and p.rmse <= e.high * (1 + 1e-12)
        assert max(p.rmse / p.plugin_rmse, p.plugin_rmse / p.rmse) <= AGREEMENT


def test_front_contains_or_dominates_the_tuned_design(case):
    s, order, r, front = case
    if r is None:
        assert front.chosen is None
        return
    c = front.chosen
    assert c.filter is r.filter and c.source == "autotune"
    assert c.rmse == pytest.approx(derivative_rmse(r.filter, s.y), rel=1e-9)
    if max(c.rmse / c.plugin_rmse, c.plugin_rmse / c.rmse) > AGREEMENT:
        # its estimate is not trusted (the two estimates part): not a candidate
        assert front.chosen_index() is None
        return
    dom = front.dominating(c)
    assert dom, "the tuned design is neither on the front nor dominated by a point of it"
    assert all(q.delay <= c.delay and q.rmse <= c.rmse for q in dom)
    # within the tuned design's own delay the front offers at least its accuracy
    assert r.pick(max_delay=r.delay).rmse <= c.rmse


def test_the_tuned_designs_here_are_trusted_candidates():
    # so that the test above checks the domination, not only its exception
    for name in CASES[:3]:
        c = _get(name)[3].chosen
        assert max(c.rmse / c.plugin_rmse, c.plugin_rmse / c.rmse) <= AGREEMENT, name


def test_front_pick_tracks_the_truth(case):
    # the point of smallest estimated error: its estimate within a factor 1.6 of its true RMSE
    # (measured on these problems: 0.75 to 1.08), and it is truly better than the front's
    # first (smallest-delay) point.  The estimate is spectral: the error of the windows that
    # span a jump of the truth (the damped step's x'' at the step) is not in it (there it is
    # 2.5 times the estimate), so those windows are left out of the truth here.
    s, order, _, front = case
    p = front.pick()
    true = _true_rmse(s, p.filter, order, jumps="exclude")
    assert 1 / 1.6 < p.rmse / true < 1.6, (p.rmse, true)
    assert true < _true_rmse(s, front[0].filter, order, jumps="exclude")


def test_second_derivative_front_uses_long_windows_and_raised_degrees():
    # item 4: a second-derivative front reaches beyond the short minimal filters
    s, order, r, front = _get("damped_step/jacobi/2")
    best = front.pick()
    assert best.N >= 1 or best.window >= 40
    assert max(p.window for p in front) >= 3 * min(p.window for p in front)
    assert _true_rmse(s, best.filter, 2) < _true_rmse(s, r.filter, 2)


# ------------------------------------------------------------------------------ pick
@settings(max_examples=30, deadline=None)
@given(case_name=st.sampled_from(CASES), u=st.floats(0.0, 1.2), in_samples=st.booleans())
def test_pick_honours_its_budget_and_returns_the_best_within_it(case_name, u, in_samples):
    s, _, _, front = _get(case_name)
    d0, d1 = front[0].delay, front[-1].delay
    budget = d0 + u * (d1 - d0)
    p = (front.pick(max_delay_samples=budget / s.ts) if in_samples
         else front.pick(max_delay=budget))
    assert p.delay <= budget + 1e-9 * s.ts
    within = [q for q in front if q.delay <= budget + 1e-9 * s.ts]
    assert p in within and p.rmse == min(q.rmse for q in within)


def test_pick_without_budget_is_the_smallest_estimate(case):
    _, _, r, front = case
    p = front.pick()
    assert p is front[-1] and p.rmse == front.rmses.min()
    if r is not None:
        assert r.pick() is p


def test_pick_below_the_smallest_delay_raises_naming_it(case):
    s, _, _, front = case
    d0 = front[0].delay
    with pytest.raises(ValueError, match=r"below the smallest delay on the front, "
                       + f"{d0:.6g}".replace("+", r"\+").replace(".", r"\.")):
        front.pick(max_delay=d0 - 0.5 * s.ts)
    with pytest.raises(ValueError, match="max_delay_samples=-3 is below"):
        front.pick(max_delay_samples=-3)


def test_pick_rejects_bad_budgets():
    _, _, r, front = _get("two_tones/all/1")
    with pytest.raises(ValueError, match="not both"):
        r.pick(max_delay=1.0, max_delay_samples=3)
    for bad in ("soon", float("nan"), True):
        with pytest.raises(ValueError, match="max_delay"):
            front.pick(max_delay=bad)


# ------------------------------------------------------------------------------ results
def test_front_is_lazy_cached_and_leaves_the_choice_alone():
    s = E.two_tones()
    r = od.autotune(s.y, s.ts, order=1, family="hermite")
    assert "front" not in vars(r)             # autotune computes nothing for it
    f1 = r.front
    assert r.front is f1 and f1.families == ("hermite",)
    assert all(p.family == "hermite" for p in f1)
    c = _get("two_tones/all/1")[2]
    assert c.front.families == ("jacobi", "laguerre", "hermite")
    assert c.front.chosen.filter is c.best.filter
    # the default choice is unchanged by the front
    assert c.filter is c.best.filter and c.best is min(c, key=lambda x: x.objective)


def test_a_result_without_signal_has_no_front():
    r = _get("two_tones/all/1")[2].best
    bare = dataclasses.replace(r, front_spec=None)
    with pytest.raises(ValueError, match="front_spec is None"):
        bare.pick()


def test_compute_front_rejects_bad_options():
    s = E.damped_step()
    with pytest.raises(ValueError, match="family 'chebyshev'"):
        compute_front(s.y, s.ts, 1, ["chebyshev"])
    with pytest.raises(ValueError, match="theta_fractions"):
        compute_front(s.y, s.ts, 1, ["hermite"], theta_fractions=[2.0])
    with pytest.raises(ValueError, match="max_window=600 must be smaller"):
        compute_front(s.y, s.ts, 1, ["hermite"], max_window=600)
    with pytest.raises(ValueError, match="family='x'"):
        front_shapes("x", 1)


def test_pareto_keeps_only_undominated_points():
    from types import SimpleNamespace as P

    pts = [P(delay=d, rmse=r) for d, r in [(3, 1), (1, 5), (2, 5), (2, 4), (4, 1), (0, 9)]]
    assert [(p.delay, p.rmse) for p in pareto(pts)] == [(0, 9), (1, 5), (2, 4), (3, 1)]
    assert [(p.delay, p.rmse) for p in pareto(pts, 0.2)] == [(0, 9), (2, 4), (3, 1)]
    assert [(p.delay, p.rmse) for p in pareto(pts, 0.6)] == [(0, 9), (3, 1)]


@settings(max_examples=15, deadline=None)
@given(fam=st.sampled_from(["jacobi", "laguerre", "hermite"]), order=st.integers(1, 2),
       cells=st.integers(24, 160), ts=st.sampled_from([1e-4, 1e-3, 0.05]))
def test_error_estimate_equals_derivative_rmse(fam, order, cells, ts):
    # the front's batch estimate is derivative_rmse, for any family, scale and sampling period
    rng = np.random.default_rng(cells)
    t = np.arange(1024) * ts
    y = np.sin(2 * np.pi * t / (200 * ts)) + 0.05 * rng.standard_normal(t.size)
    T = cells * ts
    d = {"jacobi": od.Jacobi(alpha=2, beta=3, N=1, T=T),
         "laguerre": od.Laguerre(alpha=3, N=1, T=T / 8),
         "hermite": od.Hermite(N=1, T=T / 12, mu=od.Hermite.default_mu(T / 12, 1, order))}[fam]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", od.OrthodiffWarning)  # coarse kernels are allowed here
        f = d.discretize(ts, order=order)
    est = ErrorEstimate(y, ts, order)
    assert est.rmse(f) == pytest.approx(derivative_rmse(f, y), rel=1e-9)
    with pytest.raises(ValueError, match="this estimate is for order"):
        ErrorEstimate(y, ts, order + 1).rmse(f)


# ------------------------------------------------------------------------------ CLI
def test_cli_front_table_and_json(capsys):
    s = od.examples.two_sines()
    front = od.autotune(s.y, s.ts, family="hermite").front
    code = main(["tune", "--family", "hermite", "--front"])
    out = capsys.readouterr().out
    assert code == 0
    lines = out.strip().splitlines()
    assert lines[0].startswith("delay/accuracy front: order 1")
    assert "delay (samples)" in lines[1] and "est. RMSE" in lines[1]
    rows = [ln for ln in lines[2:] if ln.strip().split()[0] in ("*", "hermite")]
    assert len(rows) == len(front)
    for ln, p in zip(rows, front):
        assert f"{p.delay_samples:.2f}" in ln and f"{p.rmse:.4g}" in ln and str(p.window) in ln
    code = main(["tune", "--family", "hermite", "--front", "--json"])
    pts = json.loads(capsys.readouterr().out)
    assert code == 0 and isinstance(pts, list) and len(pts) == len(front)
    for d, p in zip(pts, front):
        assert d["delay"] == p.delay and d["window"] == p.window and d["rmse"] == p.rmse
        assert od.Hermite.from_dict(d["differentiator"]) == p.differentiator


# ------------------------------------------------------------------------------ plot
def test_plot_front_draws_the_points_and_marks_the_choice():
    needs.module("matplotlib").use("Agg")
    plt = needs.module("matplotlib.pyplot")
    s, _, r, front = _get("two_tones/all/1")
    ax = r.plot_front()
    try:
        xy = ax.lines[0].get_xydata()
        np.testing.assert_allclose(xy[:, 0], [p.delay_samples for p in front])
        np.testing.assert_allclose(xy[:, 1], front.rmses)
        star = ax.lines[1].get_xydata()
        np.testing.assert_allclose(star, [[front.chosen.delay_samples, front.chosen.rmse]])
        dots = ax.collections[0].get_offsets()
        assert len(dots) > len(front)            # the dominated designs behind the front
        assert np.all(dots[:, 1] >= front.rmses.min() * (1 - 1e-12))
        assert ax.get_yscale() == "log" and ax.get_xlabel() == "delay (samples)"
    finally:
        plt.close(ax.figure)
    fig, ax0 = plt.subplots()
    ax = front.plot(ax=ax0, unit="s", candidates=False)
    assert ax is ax0 and not ax.collections
    np.testing.assert_allclose(ax.lines[0].get_xdata(), front.delays)
    plt.close(fig)
    with pytest.raises(ValueError, match="unit='ms'"):
        front.plot(unit="ms")


def test_pick_is_kappa_risk_or_better():
    # kappa="risk" minimises the same estimate on a subset of designs: the front's best is its
    # result or a design of smaller estimated error
    s = E.two_sines()
    r = od.autotune(s.y, s.ts, order=2, family="jacobi", kappa="risk")
    c = r.front.chosen
    assert c.filter is r.filter and c.rmse == pytest.approx(r.rmse, rel=1e-9)
    assert max(c.rmse / c.plugin_rmse, c.plugin_rmse / c.rmse) <= AGREEMENT
    assert r.pick().rmse <= r.rmse
    assert r.pick(max_delay=r.delay).rmse <= r.rmse


@settings(max_examples=6, deadline=None)
@given(ts=st.sampled_from([1e-4, 2e-3, 0.5]), f1=st.floats(0.002, 0.02),
       snr=st.floats(15.0, 40.0), order=st.integers(1, 2), seed=st.integers(0, 99))
def test_front_properties_hold_at_any_sampling_period(ts, f1, snr, order, seed):
    # the same record (in samples) at different sampling periods: the front keeps its
    # properties, and its best estimate scales with ts^-order (up to threshold decisions that
    # rounding may flip, hence the 2 %)
    n = 500
    k = np.arange(n)
    rng = np.random.default_rng(seed)
    x = np.sin(2 * np.pi * f1 * k) + 0.3 * np.sin(2 * np.pi * 3.1 * f1 * k + 1.0)
    e = rng.standard_normal(n)
    y = x + e * np.sqrt(np.sum(x * x) / np.sum(e * e)) * 10 ** (-snr / 20)
    opts = dict(families=("laguerre", "hermite"), shapes={"laguerre": [(float(order + 1),)]})
    front = compute_front(y, ts, order, **opts)
    ref = compute_front(y, 1.0, order, **opts)
    assert len(front) >= 2
    d, r = front.delays, front.rmses
    assert np.all(np.diff(d) > 0) and np.all(np.diff(r) < 0)
    for p in front:
        assert p.window == p.filter.window and p.delay == p.filter.delay
        assert p.rmse == pytest.approx(derivative_rmse(p.filter, y), rel=1e-9)
    assert front.pick().rmse * ts ** order == pytest.approx(ref.pick().rmse, rel=0.02)
