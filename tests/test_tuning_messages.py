"""What the tuner tells its user (issue 10, items 10 and 11): a DC offset (centred powers for
derivatives by default, the fix named when raw powers fail), the ``family="all"`` comparison
used like a single result, and the ``kappa="risk"`` table (an RMSE, the criterion used, each
family's own time, the realised filter's attenuation at Nyquist)."""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import orthodiff as od
from orthodiff.cli import main
from orthodiff.tuning import (
    AutotuneComparison,
    AutotuneWarning,
    SearchOptions,
    autotune,
    derivative_power,
    derivative_risk,
    derivative_rmse,
)

FAST = SearchOptions(n_starts=3, n_local=1, maxiter=15)
TINY = SearchOptions(n_starts=0, n_local=1, maxiter=5)


@pytest.fixture(scope="module")
def sig():
    return od.examples.two_sines()


@pytest.fixture(scope="module")
def risk_all(sig):
    return autotune(sig.y, sig.ts, order=1, family="all", kappa="risk", search=TINY)


def _true_rmse(r, sig):
    est = r.filter.apply(sig.y)
    return float(np.sqrt(np.mean((est - sig.derivative(r.order, r.delay))[r.window:] ** 2)))


def _same_design(a, b, rel=1e-7):
    pa, pb = a.params, b.params
    assert pa.keys() == pb.keys()
    for k in pa:
        if isinstance(pa[k], float):
            assert pb[k] == pytest.approx(pa[k], rel=rel), k
        else:
            assert pb[k] == pa[k], k


# ----------------------------------------------------------------------------- item 10: offset


def test_a_large_offset_does_not_change_a_derivative_tuning(sig):
    # sine + 1e3: on raw powers the mean holds 99.9998 % of the power and kappa=0.99 is out
    # of reach; a derivative's tuning takes the powers about the mean by default
    for family in ("hermite", "laguerre"):
        plain = autotune(sig.y, sig.ts, order=1, family=family, search=TINY)
        moved = autotune(sig.y + 1e3, sig.ts, order=1, family=family, search=TINY)
        assert plain.centered and moved.centered
        _same_design(plain, moved)
        assert moved.kappa_cost < 1e-5 and moved.feasible
    assert "about the mean (centred)" in str(moved)
    assert json.loads(moved.to_json())["centered"] is True


@settings(max_examples=12, deadline=None)
@given(offset=st.sampled_from([2.5, -2.5, 293.15, 101325.0, -4096.0, 1e6]),
       scale=st.sampled_from([1e-3, 0.1, 1.0]), order=st.sampled_from([1, 2]))
def test_realistic_offsets_leave_the_derivative_filter_unchanged(sig, offset, scale, order):
    # a sensor bias (2.5 V), a temperature in kelvin, a pressure in pascal, a 12-bit ADC's
    # midscale, each with a small variation on top: the tuned derivative filter is the one
    # of the variation alone
    y = scale * sig.y
    plain = autotune(y, sig.ts, order=order, family="hermite")
    moved = autotune(y + offset, sig.ts, order=order, family="hermite")
    _same_design(plain, moved, rel=1e-6)
    assert moved.centered and moved.kappa_cost < 1e-5


def test_raw_powers_with_an_offset_name_it_and_the_fix(sig):
    with pytest.raises(ValueError) as exc:
        autotune(sig.y + 1e3, sig.ts, order=1, family="laguerre", center=False, search=FAST,
                 strict=True)
    msg = str(exc.value)
    assert "mean (1000" in msg and "99.9998%" in msg
    assert "center=True" in msg and "--center" in msg
    assert "raise kappa" not in msg  # the offset is the cause, not kappa or the record
    with pytest.raises(ValueError, match=r"center=True \(orthodiff tune: --center\)"):
        autotune(sig.y + 1e3, sig.ts, order=1, family="all", center=False, search=TINY,
                 strict=True)


def test_a_moderate_offset_is_named_when_raw_powers_fail(sig):
    # the mean holds ~2/3 of the power: kappa=0.5 is below that share
    rng = np.random.default_rng(0)
    t = np.arange(2000) * 1e-3
    y = 1.0 + np.sin(2 * np.pi * 2 * t) + 0.05 * rng.standard_normal(t.size)
    with pytest.raises(ValueError, match="holds 66.*center=True"):
        autotune(y, 1e-3, order=1, family="laguerre", kappa=0.5, center=False, search=FAST,
                 strict=True)
    # an offset that holds little of the power is not blamed
    with pytest.raises(ValueError) as exc:
        autotune(sig.y + 0.1, sig.ts, order=1, family="laguerre", kappa=0.05, center=False,
                 search=FAST, strict=True)
    assert "center" not in str(exc.value) and "max_window" in str(exc.value)


@pytest.mark.filterwarnings("ignore:kappa_P reaches")  # a whole-sample jump, not the point
def test_order_zero_keeps_raw_powers_and_says_when_the_mean_dominates(sig):
    # smoothing: the offset is part of the estimate, the thesis' raw powers are the default
    with pytest.raises(ValueError, match="center=True"):
        autotune(sig.y + 1e3, sig.ts, order=0, family="hermite", strict=True)
    with pytest.warns(AutotuneWarning, match=r"holds 62\.\d% .*center=True"):
        r = autotune(sig.y + 2.0, sig.ts, order=0, family="laguerre", search=TINY)
    assert not r.centered
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")  # an explicit choice is not warned about the mean
        autotune(sig.y + 2.0, sig.ts, order=0, family="hermite", center=False)
        c = autotune(sig.y + 2.0, sig.ts, order=0, family="hermite", center=True)
    assert c.centered and not [w for w in seen if "mean" in str(w.message)]


def test_center_must_be_a_bool_or_none(sig):
    with pytest.raises(TypeError, match="center='yes' must be True, False or None"):
        autotune(sig.y, sig.ts, order=1, family="hermite", center="yes")


def test_the_adaptive_differentiator_measures_the_powers_as_it_tuned(sig):
    # it re-tunes when the measured kappa_P leaves its band: measured on raw powers against a
    # centred tuning, an offset would make it re-tune at every check
    from orthodiff.adaptive import AdaptiveDifferentiator

    counts = []
    for off in (0.0, 1e3):
        ad = AdaptiveDifferentiator(sig.ts, order=1, family="laguerre", kappa=0.99,
                                    window=1000, search=TINY)
        ad.process(sig.y[:1600] + off)
        counts.append(len(ad.events))
        assert ad.result.centered
    assert counts == [1, 1]


def test_cli_tune_centres_by_default_and_no_center_names_the_fix(tmp_path, capsys, sig):
    csv = tmp_path / "offset.csv"
    np.savetxt(csv, np.column_stack([sig.t, sig.y + 1e3]), delimiter=",", header="t,y",
               comments="")
    assert main(["tune", str(csv), "--family", "hermite", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["centered"] is True and d["kappa_cost"] < 1e-5
    assert main(["tune", str(csv), "--family", "hermite", "--no-center"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--center" in err and "mean (1000" in err


# ----------------------------------------------------------------------------- item 11: "all"


def test_family_all_is_usable_like_its_best_result(sig):
    c = autotune(sig.y, sig.ts, order=1, family="all", search=TINY)
    assert isinstance(c, AutotuneComparison)
    b = c.best
    assert c.differentiator is b.differentiator and c.filter is b.filter
    assert c.family == b.family and c.delay == b.delay and c.params == b.params
    assert c.kappa_p == b.kappa_p and c.feasible == b.feasible
    np.testing.assert_array_equal(c.apply(sig.y), b.filter.apply(sig.y))
    assert "differentiator" in dir(c) and "filter" in dir(c)
    # what the comparison defines itself stays its own: the totals
    assert c.evaluations == sum(r.evaluations for r in c) > b.evaluations
    with pytest.raises(AttributeError, match="no attribute 'nonsense'"):
        c.nonsense  # noqa: B018


def test_the_readme_autotune_block_uses_the_result_as_written():
    # tests/test_readme.py runs the block (as every README block); here: it is among them and
    # shows the comparison used like its best result
    import test_readme

    blocks = [src for _, src, _ in test_readme.BLOCKS
              if "od.autotune(" in src and 'family="all"' in src]
    assert len(blocks) == 1 and all(reason is None for *_, reason in test_readme.BLOCKS)
    block = blocks[0]
    assert 'family="all"' in block and "res.differentiator" in block and "res.apply(y)" in block
    assert "res.rmse" in block


# ----------------------------------------------------------------------------- item 11: risk


def test_the_risk_table_shows_an_rmse_close_to_the_truth(sig, risk_all):
    for r in risk_all:
        assert r.rmse > 0 and math.isfinite(r.rmse)
        assert r.rmse == pytest.approx(_true_rmse(r, sig), rel=0.15)  # 14.9 vs 15.7 (jacobi)
        assert r.rmse == pytest.approx(derivative_rmse(r.filter, sig.y), rel=1e-12)
        assert r.risk < 0  # the ranking score is no error: it is not what the table shows
    text = str(risk_all)
    row = next(ln for ln in text.splitlines() if "est. RMSE of d1y/dt1" in ln)
    values = [float(v) for v in row.split()[-3:]]
    assert all(v > 0 for v in values)
    assert "risk" not in text.replace("kappa='risk'", "")
    assert json.loads(risk_all.to_json())["results"]["jacobi"]["rmse"] == risk_all["jacobi"].rmse


def test_the_risk_table_states_the_criterion_it_uses(risk_all):
    head = str(risk_all).splitlines()[:2]
    assert "kappa='risk'" in head[0] and "prefer=" not in head[0]
    assert "smallest estimated derivative RMSE" in head[1] and "smallest delay" in head[1]
    # ... and uses it: the family of the smallest RMSE, each at its scan's best kappa
    assert risk_all.best.rmse == min(r.rmse for r in risk_all)
    for r in risk_all:
        assert r.risk == min(v for _, v in r.kappa_scan)
    one = risk_all["laguerre"]
    head = str(one).splitlines()
    assert "kappa='risk'" in head[0] and "prefer=" not in head[0]
    assert "kappa chosen by the smallest estimated derivative RMSE" in head[1]


def test_each_family_reports_its_own_time(sig, risk_all):
    secs = [r.seconds for r in risk_all]
    assert len(set(secs)) == 3 and all(s > 0 for s in secs)
    assert sum(secs) <= risk_all.seconds
    assert f"{risk_all.seconds:.2f} s in all" in str(risk_all).splitlines()[0]
    c = autotune(sig.y, sig.ts, order=1, family="all", search=TINY)
    assert sum(r.seconds for r in c) <= c.seconds and len({r.seconds for r in c}) == 3


def test_derivative_rmse_of_white_noise_is_the_noise_gain():
    # no signal: no bin passes the threshold, the error is the noise the filter passes
    y = 0.5 * np.random.default_rng(3).standard_normal(2**14)
    f = od.Jacobi(alpha=2, beta=2, N=1, T=20e-3).discretize(1e-3, order=1)
    assert derivative_power(y, 1e-3, 1) == 0.0
    assert derivative_rmse(f, y) == pytest.approx(0.5 * np.sqrt(np.sum(f.taps**2)), rel=0.05)


@settings(max_examples=15, deadline=None)
@given(sigma=st.sampled_from([0.01, 0.05, 0.2]), L=st.sampled_from([20, 40, 80]),
       seed=st.integers(0, 2**16))
def test_derivative_rmse_tracks_the_true_error(sigma, L, seed):
    # sines in white noise (their derivative known), windows around the optimum
    ts = 1e-3
    t = np.arange(8192) * ts
    w1, w2 = 2 * np.pi * 3, 2 * np.pi * 11
    y = np.sin(w1 * t) + 0.3 * np.sin(w2 * t)
    y = y + sigma * np.random.default_rng(seed).standard_normal(t.size)
    f = od.Jacobi(alpha=3, beta=3, N=1, T=L * ts).discretize(ts, order=1)
    tt = t - f.delay
    truth = w1 * np.cos(w1 * tt) + 0.3 * w2 * np.cos(w2 * tt)
    true = np.sqrt(np.mean((f.apply(y) - truth)[L:] ** 2))
    est = derivative_rmse(f, y)
    assert 0.6 * true < est < 1.5 * true  # 0.76 .. 1.20 over 540 records of this grid
    # the risk plus the derivative's power (a constant of the signal), raised where that falls
    # below the noise the filter passes
    R, power = derivative_risk(f, y), derivative_power(y, ts, 1)
    assert est**2 >= R + power - 1e-12 * (abs(R) + power)  # rounding of the cancelling sum


def test_the_nyquist_attenuation_is_the_realised_filters(sig):
    r = autotune(sig.y, sig.ts, order=1, family="hermite")
    taps = r.filter.taps
    k = np.arange(taps.size)
    h_nyq = abs(np.sum(taps * (-1.0) ** k))
    h_c = abs(np.sum(taps * np.exp(-1j * r.cutoff * sig.ts * k)))
    assert r.nyquist_attenuation_db == pytest.approx(20 * np.log10(h_nyq / h_c), abs=1e-9)
    assert -200 < r.nyquist_attenuation_db < -50  # the 85 taps, not the Gaussian's thousands
    kn = r.constraints["kn_max"]
    assert kn["value"] == r.nyquist_attenuation_db and kn["continuous"] < -1000
    assert "Nyquist att. (realised) in dB" in str(r)
    # the IIR realisation reports its own response
    iir = autotune(sig.y, sig.ts, order=1, family="laguerre", realization="iir", search=TINY)
    w = np.array([np.pi / sig.ts, iir.cutoff])
    h = np.abs(iir.filter.frequency_response(w))
    assert iir.nyquist_attenuation_db == pytest.approx(20 * np.log10(h[0] / h[1]), abs=1e-9)


def test_cli_risk_table_has_no_negative_numbers(capsys):
    assert main(["tune", "--family", "hermite", "--kappa", "risk"]) == 0
    out = capsys.readouterr().out
    assert "kappa chosen by the smallest estimated derivative RMSE" in out
    row = next(ln for ln in out.splitlines() if "est. RMSE" in ln)
    assert float(row.split()[-1]) > 0
