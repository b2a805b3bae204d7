"""Issue 10, items 4, 8, 9: the applications refuse data that cannot answer.

* 4: a rank-deficient regression is an IdentifiabilityError for every estimator; an online
  estimator that never adapted says so (NotAdaptedWarning, result flags, CLI exit 3).
* 8: a dead, constant, stuck, clipped or non-finite bearing record is "invalid", not healthy.
* 9: NaN messages suggest only options that exist at the call site; bearing fit counts the
  sample from the file's start.
"""

from __future__ import annotations

import json
import re
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import orthodiff as od
from orthodiff import estimation as est
from orthodiff.cli import main
from orthodiff.cli.detection import EXIT_INVALID
from orthodiff.cli.identify import EXIT_NOT_ADAPTED
from orthodiff.detection import LinearResidual, MultiAxisModel, ResidualTerm
from orthodiff.detection.bearing import (
    BearingSimulator,
    VibrationRecord,
    check_record,
    fit_bearing_model,
)
from orthodiff.detection.readers import write_parquet

TS = 1e-3
T = np.arange(0, 3, TS)
U = np.sin(3 * T) + np.sin(11 * T)
# x' = -x + u in steady state
X = (np.sin(3 * T) - 3 * np.cos(3 * T)) / 10 + (np.sin(11 * T) - 11 * np.cos(11 * T)) / 122
D = od.Jacobi.from_cutoff(100.0, alpha=3, beta=3, N=0, ts=TS)
SIM = BearingSimulator()


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def write_csv(path, columns: dict):
    names = list(columns)
    np.savetxt(path, np.column_stack([columns[n] for n in names]), delimiter=",",
               header=",".join(names), comments="")
    return path


# ================================================================ item 4: identifiability


@pytest.mark.parametrize("estimator", est.ESTIMATORS)
def test_duplicated_regressor_is_an_identifiability_error_for_every_estimator(estimator):
    with pytest.raises(est.IdentifiabilityError) as info:
        est.identify({"x": X, "w": X, "u": U}, "d1(x) = x + w + u", TS, D,
                     estimator=estimator, gain=1e3)
    msg = str(info.value)
    assert isinstance(info.value, ValueError)
    assert "'x', 'w'" in msg and "x - w = 0" in msg and "collinear" in msg
    assert "singular values" in msg and "max(M, N) * eps * s_max" in msg
    assert "remove one" in msg and "excite" in msg


def test_least_squares_no_longer_splits_a_duplicated_regressor_into_huge_values():
    reg = est.model_regression({"x": X, "w": X, "u": U}, "d1(x) = x + w + u", TS, D)
    Y, Phi = reg.valid()
    # the former rank tolerance (machine epsilon) accepted the matrix: +-1.7e5
    A = Phi[:, 0, :] / np.linalg.norm(Phi[:, 0, :], axis=0)
    s = np.linalg.svd(A, compute_uv=False)
    assert s[-1] > np.finfo(float).eps * s[0]          # what eps alone let through
    assert s[-1] < max(A.shape) * np.finfo(float).eps * s[0]
    with pytest.raises(est.IdentifiabilityError, match="column 0 - column 1 = 0"):
        est.least_squares(Y, Phi)


@pytest.mark.parametrize("estimator", est.ESTIMATORS)
def test_well_posed_identification_still_works_without_warnings(estimator):
    with warnings.catch_warnings():
        warnings.simplefilter("error", est.NotAdaptedWarning)
        res = est.identify({"x": X, "u": U}, "d1(x) = x + u", TS, D, estimator=estimator,
                           gain=1e3)
    np.testing.assert_allclose(res.theta, [-1.0, 1.0], atol=1e-3)
    assert res.not_adapted == ()
    assert "not adapted" not in res.table()


@settings(max_examples=30, deadline=None)
@given(a=st.floats(-1e3, 1e3).filter(lambda v: abs(v) > 1e-3),
       b=st.floats(-1e3, 1e3),
       scale=st.sampled_from([1e-8, 1e-3, 1.0, 1e4, 1e9]),
       seed=st.integers(0, 2**16))
def test_any_exact_linear_dependence_is_refused_whatever_the_units(a, b, scale, seed):
    rng = np.random.default_rng(seed)
    x, u = rng.normal(size=(2, 400))
    phi = np.stack([scale * x, u, a * scale * x + b * u], axis=1)
    with pytest.raises(est.IdentifiabilityError, match="rank 2 < n_params=3"):
        est.least_squares(phi @ [1.0, 2.0, 3.0], phi, names=["x", "u", "w"])
    # an independent third column of the same units is accepted and solved exactly
    phi[:, 2] = a * scale * rng.normal(size=400)
    y = phi @ [1.0, 2.0, 3.0]
    theta = est.least_squares(y, phi)
    np.testing.assert_allclose(phi @ theta, y, rtol=0, atol=1e-12 * np.linalg.norm(y))
    # each parameter to the precision its column carries in y (columns of 1e9 against 1)
    err = np.abs(theta - [1.0, 2.0, 3.0]) * np.linalg.norm(phi, axis=0)
    assert np.all(err <= 1e-10 * np.linalg.norm(y))


def test_zero_column_and_too_few_equations_are_identifiability_errors():
    x = np.sin(np.arange(50.0))
    with pytest.raises(est.IdentifiabilityError, match=r"\('w'\) are identically zero"):
        est.least_squares(x, np.stack([x, 0 * x], axis=1), names=["x", "w"])
    with pytest.raises(est.IdentifiabilityError, match="only 1 finite equations"):
        est.least_squares([1.0], [[1.0, 2.0]])
    with pytest.raises(ValueError, match="names has 1 entries"):
        est.least_squares(x, np.stack([x, x**2], axis=1), names=["x"])


def _duplicated_extended():
    phi = np.stack([X, X, U], axis=1)
    return est.extend_delay(phi @ [1.0, 1.0, 2.0], phi, delays=[40, 80])


@pytest.mark.parametrize("cls", [est.GDREM, est.Gradient])
def test_online_estimators_flag_and_warn_what_they_never_adapted(cls):
    Y, Phi = _duplicated_extended()
    with pytest.warns(est.NotAdaptedWarning, match=r"'x', 'w'") as rec:
        res = cls(10.0).run(Y, Phi, TS, names=["x", "w", "u"])
    msg = str(rec[0].message)
    assert "x - w = 0" in msg or "never adapted" in msg
    assert res.not_adapted[:2].tolist() == [True, True]
    assert res.report.diagnostic(["x", "w", "u"]) == msg
    if cls is est.GDREM:      # R_2 != 0 at every sample: nothing moved from the initial value
        assert res.not_adapted.tolist() == [True, True, True]
        assert np.all(res.theta == 0.0)
    else:                     # the combination theta_x + theta_w moved, the split did not
        assert not res.report.never_adapted.any()
        assert res.theta[-1, 0] == pytest.approx(res.theta[-1, 1], rel=1e-9)


@pytest.mark.parametrize("cls", [est.DREM, est.ModifiedDREM, est.AlgebraicLS])
def test_square_law_estimators_refuse_a_regressor_singular_at_every_sample(cls):
    Y, Phi = _duplicated_extended()
    with pytest.raises(est.IdentifiabilityError, match="at every sample"):
        cls(10.0).run(Y, Phi, TS) if cls is not est.AlgebraicLS else cls().run(Y, Phi, TS)


def test_excitation_report_does_not_warn():
    Y, Phi = _duplicated_extended()
    with warnings.catch_warnings():
        warnings.simplefilter("error", est.NotAdaptedWarning)
        rep = est.excitation(Phi, TS)
    assert rep.not_adapted.tolist() == [True, True, True]


def _periodic_signals():
    """Regressors whose period is the filter window: the default delays (multiples of the
    window) repeat the same equation, so gDREM's extended Phi has rank 1 at every sample while
    the record as a whole identifies both parameters."""
    L = D.discretize(TS, order=1).window
    w = 2 * np.pi / (L * TS)
    u = np.sin(w * T)
    return {"x": (np.sin(w * T) - w * np.cos(w * T)) / (1 + w**2), "u": u}


def test_gdrem_that_never_adapts_warns_and_flags_but_least_squares_identifies():
    sig = _periodic_signals()
    np.testing.assert_allclose(est.identify(sig, "d1(x) = x + u", TS, D).theta, [-1, 1],
                               atol=1e-4)
    with pytest.warns(est.NotAdaptedWarning, match="GDREM never adapted 'x', 'u'"):
        res = est.identify(sig, "d1(x) = x + u", TS, D, estimator="gdrem", gain=1e3)
    assert res.not_adapted == ("x", "u")
    assert np.all(res.theta == 0.0)
    assert res.table().count("(not adapted)") == 2


def test_cli_identify_duplicated_regressor_exits_1_naming_the_regressors(tmp_path, capsys):
    src = write_csv(tmp_path / "s.csv", {"t": T, "x": X, "w": X, "u": U})
    for e in ("ls", "gdrem"):
        code, out, err = run(capsys, "identify", src, "--model", "d1(x) = x + w + u",
                             "--cutoff", 100, "--alpha", 3, "--beta", 3, "--estimator", e)
        assert code == 1 and out == ""
        assert "'x', 'w' are (nearly) collinear" in err and len(err.splitlines()) == 1


def test_cli_identify_not_adapted_exits_3_with_a_warning(tmp_path, capsys):
    src = write_csv(tmp_path / "p.csv", {"t": T, **_periodic_signals()})
    args = ["identify", src, "--model", "d1(x) = x + u", "--cutoff", 100, "--alpha", 3,
            "--beta", 3]
    code, out, err = run(capsys, *args)
    assert code == 0 and err == ""
    code, out, err = run(capsys, *args, "--estimator", "gdrem", "--json")
    assert code == EXIT_NOT_ADAPTED == 3
    assert json.loads(out)["models"][0]["not_adapted"] == ["x", "u"]
    assert "warning" in err and "are not estimates" in err
    code, out, err = run(capsys, *args, "--estimator", "gdrem")
    assert code == 3 and out.count("not adapted") == 2


@pytest.mark.parametrize("estimator", ["gdrem", "drem", "modified-drem", "gradient"])
def test_an_estimator_that_adapted_too_little_says_so(estimator):
    """The CLI's default gain 1 leaves most of the initial error: flagged, not printed as an
    estimate (it gave -0.27, 0.27 for -1, 1 with exit status 0)."""
    with pytest.warns(est.NotAdaptedWarning, match="adapted too little") as rec:
        res = est.identify({"x": X, "u": U}, "d1(x) = x + u", TS, D, estimator=estimator,
                           gain=1.0)
    assert res.not_adapted == ("x", "u")
    assert "raise the gain" in str(rec[0].message)
    err = np.abs(res.trajectory[-1] - [-1.0, 1.0])
    assert np.all(err > 0.01)  # the flag is true: the estimate is still far off


@settings(max_examples=20, deadline=None)
@given(gain=st.floats(0.1, 1e4), cls=st.sampled_from([est.DREM, est.ModifiedDREM, est.GDREM,
                                                     est.Gradient]))
def test_remaining_error_is_what_the_run_leaves(gain, cls):
    """For the DREM family the predicted remaining error is exact on exact data; for the
    gradient law it bounds each parameter's error by |e_0|."""
    t = np.arange(0, 4, 1e-2)
    phi = np.stack([np.sin(t), np.cos(2 * t)], axis=1)
    theta = np.array([1.5, -0.5])
    y = phi @ theta
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", est.NotAdaptedWarning)
        if cls is est.Gradient:
            res = cls(gain).run(y, phi, 1e-2)
        else:
            res = cls(gain).run(*est.extend_delay(y, phi, delays=[50]), 1e-2)
    # the run warns exactly when it leaves a parameter not adapted
    assert [w.category for w in caught] == [est.NotAdaptedWarning] * bool(res.not_adapted.any())
    err = np.abs(theta - res.final)
    rem = res.report.remaining
    if cls is est.Gradient:
        assert np.all(err <= rem * np.linalg.norm(theta) * (1 + 1e-9) + 1e-12)
    else:
        np.testing.assert_allclose(err, rem * np.abs(theta), rtol=1e-6, atol=1e-12)
    assert res.not_adapted.tolist() == (rem > 0.01).tolist()


def test_cli_identify_default_gain_too_small_exits_3(tmp_path, capsys):
    src = write_csv(tmp_path / "s.csv", {"t": T, "x": X, "u": U})
    code, out, err = run(capsys, "identify", src, "--model", "d1(x) = x + u", "--cutoff", 100,
                         "--alpha", 3, "--beta", 3, "--estimator", "gdrem")
    assert code == 3 and "adapted too little" in err and "raise the gain" in err
    assert out.count("(not adapted)") == 2


# ================================================================ item 8: invalid records


@pytest.fixture(scope="module")
def model():
    m = fit_bearing_model(SIM.simulate(0.25, seed=0).channel(), SIM.ts, rpm=SIM.rpm)
    return m.calibrate(SIM.simulate(1.0, seed=1).channel())


def _clipped(y, fraction):
    hi = np.quantile(y, 1 - fraction)
    return np.minimum(y, hi)


@pytest.mark.parametrize("kind, match", [
    ("dead", "all 12000 samples are 0"),
    ("offset", "constant record: all 12000 samples equal 2.5"),
    ("stuck", "only 2 distinct values"),
    ("clipped", r"clipped: 5 % of the samples sit at the maximum"),
    ("nan", "1 of 12000 samples are NaN or inf .first at sample 7000"),
])
def test_degenerate_records_are_invalid_not_healthy(model, kind, match):
    y = SIM.simulate(1.0, seed=5).channel()
    y = {"dead": np.zeros_like(y), "offset": np.full_like(y, 2.5),
         "stuck": np.where(np.arange(y.size) % 7, 0.1, 0.1 + 2**-15),
         "clipped": _clipped(y, 0.05), "nan": np.where(np.arange(y.size) == 7000, np.nan, y),
         }[kind]
    res = model.monitor(y)
    assert res.verdict == "invalid" and not res.valid
    assert re.search(match, res.reason), res.reason
    assert np.all(np.isnan(res.residual)) and res.first_alarm is None
    d = res.to_dict()
    assert d["reason"] == res.reason and d["mean"] is None and d["ratio_max"] is None
    json.loads(json.dumps(d, allow_nan=False))


@settings(max_examples=25, deadline=None)
@given(amplitude=st.floats(1e-4, 1e4), noise=st.floats(0.0, 0.5), seed=st.integers(0, 999),
       bits=st.sampled_from([None, 16, 24]))
def test_healthy_records_are_never_flagged(amplitude, noise, seed, bits):
    y = SIM.simulate(0.3, seed=seed).channel()
    rng = np.random.default_rng(seed)
    y = amplitude * (y + noise * y.std() * rng.normal(size=y.size))
    if bits is not None:  # an ADC whose range is 4x the peak
        lsb = 8 * np.max(np.abs(y)) / 2**bits
        y = np.round(y / lsb) * lsb
    assert check_record(y) is None


def test_healthy_and_faulty_records_keep_their_verdicts(model):
    assert model.monitor(SIM.simulate(0.5, seed=2).channel()).verdict == "healthy"
    r = model.monitor(SIM.simulate(0.5, fault="outer-race", seed=2).channel())
    assert r.verdict == "fault" and r.reason is None and r.valid


def test_clipping_criterion_needs_the_fraction_and_the_run():
    y = SIM.simulate(1.0, seed=3).channel()
    assert "clipped" in check_record(_clipped(y, 0.011))
    assert check_record(_clipped(y, 0.009)) is None            # below 1 %
    # 2 % of the samples at the maximum, but isolated: no run of 2
    z = np.linspace(-1, 1, 1000) * np.sin(np.arange(1000))
    z[::50] = 5.0
    assert check_record(z) is None
    assert "clipped" in check_record(z, clip_run=1)
    with pytest.raises(ValueError, match="clip_fraction"):
        check_record(y, clip_fraction=0.0)


def test_fit_and_calibrate_refuse_invalid_records(model):
    y = SIM.simulate(1.0, seed=4).channel()
    with pytest.raises(ValueError, match="not a usable fault-free record: clipped"):
        fit_bearing_model(_clipped(y, 0.05), SIM.ts, rpm=SIM.rpm)
    with pytest.raises(ValueError, match="fault_free is not a usable.*all 12000 samples are 0"):
        model.calibrate(np.zeros(12000))


def test_multi_axis_monitor_names_the_invalid_axis():
    axes = [SIM.simulate(0.15, seed=i).channel() for i in range(2)]
    mm = MultiAxisModel.fit(axes, SIM.ts, rpm=SIM.rpm)
    mm = mm.calibrate([SIM.simulate(0.5, seed=10 + i).channel() for i in range(2)])
    res = mm.monitor([SIM.simulate(0.3, seed=20).channel(), np.zeros(3600)])
    assert res.verdict == "invalid" and res.reason.startswith("axis 1: all 3600 samples are 0")


def _parquet(path, y):
    write_parquet(path, VibrationRecord(channels={"DE": y}, ts=SIM.ts, rpm=SIM.rpm))
    return path


def test_cli_monitor_prints_invalid_and_exits_3(tmp_path, capsys):
    m = tmp_path / "m.json"
    assert run(capsys, "bearing", "fit", "-o", m)[0] == 0
    dead = _parquet(tmp_path / "dead.parquet", np.zeros(12000))
    code, out, err = run(capsys, "bearing", "monitor", dead, "--model", m)
    assert code == EXIT_INVALID == 3
    assert out.splitlines()[0] == ("invalid: all 12000 samples are 0 (a dead sensor or an "
                                   "unconnected channel)")
    code, out, err = run(capsys, "bearing", "monitor", dead, "--model", m, "--json")
    d = json.loads(out)
    assert code == 3 and d["verdict"] == "invalid" and "dead sensor" in d["reason"]
    ok = _parquet(tmp_path / "ok.parquet", SIM.simulate(1.0, seed=3).channel())
    code, out, err = run(capsys, "bearing", "monitor", ok, "--model", m)
    assert code == 0 and "verdict: healthy" in out and "reason" not in out
    code, out, _ = run(capsys, "bearing", "monitor", "--help")
    assert "exit status 3" in " ".join(out.split())


# ================================================================ item 9: NaN messages


def _suggested(msg: str) -> list[str]:
    return re.findall(r"nan_policy='(\w+)'", msg)


def test_every_suggested_nan_policy_exists_at_its_call_site():
    """Call each site with a NaN, read the option the message suggests and call again with it:
    it must be accepted (no TypeError, no 'must be one of')."""
    x = X.copy()
    x[1500] = np.nan
    sig = {"x": x, "u": U}
    y = SIM.simulate(0.3, seed=1).channel()
    y[2000] = np.nan
    f = D.discretize(TS, order=1)
    m = fit_bearing_model(SIM.simulate(0.25, seed=0).channel(), SIM.ts, rpm=SIM.rpm)
    res = LinearResidual([ResidualTerm(f, 1.0, "y")])
    sites = {
        "identify": lambda **kw: est.identify(sig, "d1(x) = x + u", TS, D, **kw),
        "model_regression": lambda **kw: est.model_regression(sig, "d1(x) = x + u", TS, D,
                                                              **kw),
        "FIRFilter.apply": lambda **kw: f.apply(x, **kw),
        "differentiate": lambda **kw: od.differentiate(x, TS, cutoff=100.0, **kw),
        "least_squares": lambda **kw: est.least_squares(
            np.r_[np.nan, U], np.c_[np.r_[1.0, U], np.r_[2.0, X]], nan_policy="raise"),
        "LinearResidual.apply": lambda **kw: res.apply(x, **kw),
        "BearingModel.residual": lambda **kw: m.residual(y, **kw),
    }
    for name, call in sites.items():
        with pytest.raises(ValueError) as info:
            call()
        msg = str(info.value)
        assert "NaN" in msg, (name, msg)
        for policy in _suggested(msg):
            if name == "least_squares":
                est.least_squares(np.r_[np.nan, U], np.c_[np.r_[1.0, U], np.r_[2.0, X]],
                                  nan_policy=policy)
            else:
                call(nan_policy=policy)
        if name in ("LinearResidual.apply", "BearingModel.residual"):
            assert _suggested(msg) == [] and "nan_policy" not in msg
        if name in ("identify", "model_regression"):
            assert "signal 'x'" in msg and "sample 1500" in msg


def test_identify_nan_policy_omit_leaves_out_the_windows_with_the_gap():
    x = X.copy()
    x[1500] = np.nan
    res = est.identify({"x": x, "u": U}, "d1(x) = x + u", TS, D, nan_policy="omit")
    np.testing.assert_allclose(res.theta, [-1.0, 1.0], atol=1e-4)
    with pytest.raises(ValueError, match="nan_policy='propagate' must be one of"):
        est.identify({"x": x, "u": U}, "d1(x) = x + u", TS, D, nan_policy="propagate")


def test_residual_stream_counts_the_sample_from_the_stream_start():
    f = D.discretize(TS, order=1)
    s = LinearResidual([ResidualTerm(f, 1.0, "y")]).stream()
    s.process(y=np.ones(300))
    with pytest.raises(ValueError, match=r"sample 310 of the stream") as info:
        s.process(y=np.r_[np.ones(10), np.nan])
    assert "nan_policy" not in str(info.value)


def test_cli_nan_messages_name_the_flag_that_exists(tmp_path, capsys):
    x = X.copy()
    x[1500] = np.nan
    src = write_csv(tmp_path / "s.csv", {"t": T, "x": x, "u": U})
    code, _, err = run(capsys, "identify", src, "--model", "d1(x) = x + u", "--cutoff", 100,
                       "--alpha", 3, "--beta", 3)
    assert code == 1 and "column 'x'" in err and "sample 1500" in err
    assert "--nan-policy omit" in err and "nan_policy=" not in err
    code, out, err = run(capsys, "identify", src, "--model", "d1(x) = x + u", "--cutoff", 100,
                         "--alpha", 3, "--beta", 3, "--nan-policy", "omit", "--json")
    assert code == 0, err
    assert list(json.loads(out)["models"][0]["parameters"].values()) == pytest.approx(
        [-1.0, 1.0], abs=1e-4)
    src = write_csv(tmp_path / "d.csv", {"t": T, "y": x})
    code, _, err = run(capsys, "differentiate", src, "--cutoff", 100)
    assert code == 1 and "--nan-policy propagate" in err and "nan_policy=" not in err
    assert "sample 1500" in err
    assert run(capsys, "differentiate", src, "--cutoff", 100, "--nan-policy", "propagate",
               "-o", tmp_path / "o.csv")[0] == 0


def test_bearing_fit_counts_the_nan_from_the_start_of_the_file(tmp_path, capsys):
    y = SIM.simulate(1.5, seed=0).channel()
    k = 9000  # in the calibration part (after the 0.25 s = 3000 samples of identification)
    y[k] = np.nan
    code, _, err = run(capsys, "bearing", "fit", _parquet(tmp_path / "r.parquet", y))
    assert code == 1 and f"sample {k} (counted from 0 at the first sample of" in err
    assert "nan_policy" not in err and "--nan-policy" not in err
    # a FEMTO CSV (no header): the line of the file too
    fs = 25600.0
    sim = BearingSimulator(ts=1 / fs, rpm=1800.0)
    v = sim.simulate(1.3, seed=1).channel()
    v[k] = np.nan
    rows = np.column_stack([np.zeros((v.size, 4)), v, v])
    path = tmp_path / "acc_00001.csv"
    with open(path, "w") as fh:
        fh.write("\n".join(",".join(repr(float(c)) for c in r) for r in rows) + "\n")
    code, _, err = run(capsys, "bearing", "fit", path, "--rpm", 1800, "--channel",
                       "horizontal")
    assert code == 1 and f"sample {k} " in err and f"line {k + 1})" in err


def test_bearing_residual_stream_counts_the_sample_and_suggests_no_missing_option():
    m = fit_bearing_model(SIM.simulate(0.25, seed=0).channel(), SIM.ts, rpm=SIM.rpm)
    s = m.stream()
    s.process(np.ones(100))
    with pytest.raises(ValueError, match=r"sample 105 of the stream") as info:
        s.process(np.r_[np.ones(5), np.inf])
    assert "nan_policy" not in str(info.value)
