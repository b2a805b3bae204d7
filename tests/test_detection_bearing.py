"""Rolling-element-bearing fault detection (thesis 4.2) on the shipped simulator."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from orthodiff.detection import (
    FAULT_TYPES,
    SKF_6203_2RS,
    SKF_6205_2RS,
    BearingModel,
    BearingSimulator,
    MultiAxisModel,
    VibrationRecord,
    envelope_spectrum,
    fit_bearing_model,
    run_to_failure,
    severity_for_diameter,
)
from orthodiff.detection.bearing import identify

SIM = BearingSimulator()


@pytest.fixture(scope="module")
def model():
    """Identified on 0.25 s (3000 samples) of fault-free data, threshold on 3 s more."""
    m = fit_bearing_model(SIM.simulate(0.25, seed=0).channel(), SIM.ts, rpm=SIM.rpm)
    return m.calibrate(SIM.simulate(3.0, seed=1).channel())


def test_geometry_matches_cwru_defect_frequencies():
    # CWRU's table for the 6205-2RS JEM SKF (multiples of the running speed)
    g = SKF_6205_2RS
    assert g.bpfi == pytest.approx(5.4152, abs=1e-4)
    assert g.bpfo == pytest.approx(3.5848, abs=1e-4)
    assert g.ftf == pytest.approx(0.39828, abs=5e-5)
    assert 2 * g.bsf == pytest.approx(4.7135, abs=2e-4)
    f = SKF_6203_2RS  # fan end: 4.9469, 3.0530, 0.3817, 3.9874
    assert (f.bpfi, f.bpfo, f.ftf, 2 * f.bsf) == pytest.approx(
        (4.9469, 3.0530, 0.3817, 3.9874), abs=3e-4)
    assert g.frequencies(1797 / 60)["bpfo"] == pytest.approx(3.5848 * 29.95, rel=1e-4)


def test_simulated_impacts_follow_the_textbook_fault_frequencies():
    """Impact rates against the textbook formulas from the raw dimensions (not the geometry's
    own properties): with f_r the shaft frequency, n balls of diameter d on pitch diameter D
    and contact angle phi, BPFO = n/2 f_r (1 - d/D cos phi), BPFI = n/2 f_r (1 + d/D cos phi),
    BSF = D/(2 d) f_r (1 - (d/D cos phi)^2); a ball defect strikes both races, 2 BSF."""
    g = SIM.geometry
    assert SIM.speed_variation == 0  # constant speed: the rates are constant
    f_r = SIM.rpm / 60
    c = g.ball_diameter / g.pitch_diameter * math.cos(g.contact_angle)
    textbook = {"outer-race": g.n_elements / 2 * f_r * (1 - c),
                "inner-race": g.n_elements / 2 * f_r * (1 + c),
                "ball": 2 * g.pitch_diameter / (2 * g.ball_diameter) * f_r * (1 - c**2)}
    assert set(textbook) == set(FAULT_TYPES)
    for fault in FAULT_TYPES:
        rec = SIM.simulate(1.0, fault=fault, seed=3)
        times = np.array(rec.meta["impact_times"])
        # the slip jitters each impact by at most slip/2 of a period: fit the period
        period = np.polyfit(np.arange(times.size), times, 1)[0]
        assert 1 / period == pytest.approx(textbook[fault], rel=1e-3)
        assert np.abs(np.diff(times) * textbook[fault] - 1).max() <= SIM.slip + 1e-9


def test_identification_is_exact_on_model_consistent_data():
    # no broadband force, no noise: the record is the harmonic response plus the free
    # transient of the start, which satisfies (4.7) exactly
    sim = BearingSimulator(natural_frequency=500, damping_ratio=0.05, broadband_rms=0,
                           noise_rms=0, h_amplitude=0, oversample=16)
    rec = sim.simulate(0.25, burn_in=0.0, seed=0)
    m = fit_bearing_model(rec.channel(), sim.ts, rpm=sim.rpm, cutoff_hz=1000)
    np.testing.assert_allclose(m.p, sim.true_parameters, rtol=1e-3)
    assert m.diagnostics["relative_fit_error"] < 1e-9


@pytest.mark.thesis
def test_every_smallest_fault_detected_and_healthy_below(model):
    """The thesis' claim on the simulator: the 7-mil faults of every type are detected with
    parameters identified on 0.25 s, and fault-free runs stay below the threshold, while the
    raw RMS barely moves."""
    rms0 = []
    for seed in (10, 11):
        rec = SIM.simulate(1.5, seed=seed)
        res = model.monitor(rec.channel())
        assert res.verdict == "healthy", res
        rms0.append(rec.channel().std())
    for fault in FAULT_TYPES:
        rec = SIM.simulate(1.5, fault=fault, severity=severity_for_diameter(7), seed=12)
        res = model.monitor(rec.channel())
        assert res.verdict == "fault"
        assert res.mean > model.threshold.upper  # not a single excursion: the whole record
        assert rec.channel().std() < 1.03 * np.mean(rms0)


def test_false_alarm_rate_within_factor_two():
    m = fit_bearing_model(SIM.simulate(0.25, seed=0).channel(), SIM.ts, rpm=SIM.rpm)
    m = m.calibrate(SIM.simulate(12.0, seed=21).channel(), false_alarm=0.05)
    rate = m.threshold.false_alarm_rate(m.residual(SIM.simulate(12.0, seed=22).channel()))
    assert 0.025 < rate < 0.1


def test_thresholds_and_verdicts_reproducible(model):
    again = fit_bearing_model(SIM.simulate(0.25, seed=0).channel(), SIM.ts, rpm=SIM.rpm).calibrate(
        SIM.simulate(3.0, seed=1).channel())
    assert again.p == model.p and again.threshold == model.threshold


def test_stream_equals_batch(model):
    y = SIM.simulate(0.5, fault="ball", seed=5).channel()
    ref = model.residual(y)
    s = model.stream()
    cuts = [0, 1, 7, 1300, 1301, 4000, y.size]
    out = np.concatenate([s.process(y[a:b]) for a, b in zip(cuts[:-1], cuts[1:])])
    np.testing.assert_allclose(out, ref, rtol=1e-10, atol=1e-14, equal_nan=True)
    assert np.isnan(out[: model.average_samples + model.filters[0].window - 3]).all()


def test_residual_normalisation_kappa():
    """(4.9) normalised by kappa: with the exact model, impacts of strength gamma at a rate
    nu give r = nu gamma / m_b (the residual is the moving average of the impact strengths)."""
    kw = dict(natural_frequency=500, damping_ratio=0.05, broadband_rms=0, noise_rms=0,
              h_amplitude=0, oversample=16, pulse_duration=2.5e-4)
    sim = BearingSimulator(**kw)
    m = fit_bearing_model(sim.simulate(0.25, burn_in=0.0, seed=0).channel(), sim.ts, rpm=sim.rpm,
                 cutoff_hz=1000)
    np.testing.assert_allclose(m.p, sim.true_parameters, rtol=1e-3)
    rec = sim.simulate(0.5, fault="outer-race", severity=1e-4, seed=0)
    r = m.residual(rec.channel())
    rate = sim.geometry.bpfo * sim.rpm / 60
    # within the discretisation error of g^(4) at the pulse frequencies (a few per cent)
    assert np.nanmean(r) == pytest.approx(rate * 1e-4 / sim.mass, rel=0.1)


def test_angle_based_equals_time_based_at_constant_speed():
    sim = BearingSimulator(rpm=1800.0)  # 400 samples per revolution at 12 kHz
    rec = sim.simulate(1.0, seed=3)
    m = fit_bearing_model(rec.channel()[:3000], sim.ts, rpm=sim.rpm)
    r1 = m.residual(rec.channel())
    r2 = m.residual_angle(rec.channel(), angle=rec.angle)
    r3 = m.residual_angle(rec.channel(), speed=rec.speed)
    ok = np.isfinite(r1)
    assert np.array_equal(ok, np.isfinite(r2))
    np.testing.assert_allclose(r2[ok], r1[ok], rtol=1e-9)
    np.testing.assert_allclose(r3[ok], r1[ok], rtol=1e-6)


def test_speed_parameters_reproduce_identified_at_nominal(model):
    np.testing.assert_allclose(model.speed_parameters(model.shaft_rad_s), model.p, rtol=1e-12)


def test_angle_based_residual_with_varying_speed():
    sim = BearingSimulator(speed_variation=0.08, speed_variation_hz=0.5)
    m = fit_bearing_model(sim.simulate(0.25, seed=0).channel(), sim.ts, rpm=sim.rpm)
    cal = sim.simulate(3.0, seed=1)
    m = m.calibrate(cal.channel(), angle=cal.angle)
    healthy = sim.simulate(1.5, seed=10)
    assert m.monitor(healthy.channel(), angle=healthy.angle).verdict == "healthy"
    for fault in FAULT_TYPES:
        rec = sim.simulate(1.5, fault=fault, seed=10)
        assert m.monitor(rec.channel(), angle=rec.angle).verdict == "fault"


def test_multi_axis_sum():
    sims = [BearingSimulator(natural_frequency=2900), BearingSimulator(natural_frequency=3400,
                                                                        damping_ratio=0.04)]
    axes0 = [s.simulate(0.25, seed=i).channel() for i, s in enumerate(sims)]
    mm = MultiAxisModel.fit(axes0, 1 / 12000, rpm=1797.0)
    cal = [s.simulate(3.0, seed=10 + i).channel() for i, s in enumerate(sims)]
    mm = mm.calibrate(cal)
    ok = [s.simulate(1.0, seed=20 + i).channel() for i, s in enumerate(sims)]
    bad = [s.simulate(1.0, fault="inner-race", seed=30 + i).channel()
           for i, s in enumerate(sims)]
    assert mm.monitor(ok).verdict == "healthy"
    assert mm.monitor(bad).verdict == "fault"
    np.testing.assert_allclose(mm.residual(ok), mm.models[0].residual(ok[0])
                               + mm.models[1].residual(ok[1]), equal_nan=True)


def test_model_json_round_trip(model):
    m2 = BearingModel.from_json(model.to_json())
    y = SIM.simulate(0.3, seed=8).channel()
    np.testing.assert_array_equal(m2.residual(y), model.residual(y))
    assert m2.threshold == model.threshold


def test_run_to_failure_residual_warns_before_rms():
    res = run_to_failure(n_snapshots=80, onset=400.0, growth=0.02, initial_severity=4e-6,
                         healthy_snapshots=30, seed=1)
    assert res.first_residual_alarm is not None and res.first_residual_alarm >= 400.0
    assert res.first_rms_alarm is None or res.first_rms_alarm > res.first_residual_alarm
    healthy = res.residual[:40]
    assert np.all(healthy <= res.threshold.upper)


def test_envelope_spectrum_shows_bpfo():
    rec = SIM.simulate(1.0, fault="outer-race", severity=3e-4, seed=2)
    f, a = envelope_spectrum(rec.channel(), ts=SIM.ts, band=(2000, 4000))
    band = (f > 20) & (f < 300)
    peak = f[band][np.argmax(a[band])]
    assert peak == pytest.approx(SIM.geometry.bpfo * SIM.rpm / 60, abs=2.0)


def test_bad_inputs(model):
    y = SIM.simulate(0.3, seed=9).channel()
    with pytest.raises(ValueError, match="does not match"):
        model.monitor(y, ts=1 / 48000)
    with pytest.raises(ValueError, match="too little"):
        fit_bearing_model(y[:100], SIM.ts, rpm=SIM.rpm)
    t = np.arange(3000) * SIM.ts
    with pytest.raises(ValueError, match="unidentifiable"):
        fit_bearing_model(np.sin(2 * math.pi * 30 * t), SIM.ts, rpm=SIM.rpm)
    with pytest.raises(ValueError, match="unidentifiable"):
        fit_bearing_model(np.zeros(3000), SIM.ts, rpm=SIM.rpm)
    from orthodiff import Jacobi

    with pytest.raises(ValueError, match="exceed 3"):
        fit_bearing_model(y, SIM.ts, differentiator=Jacobi(alpha=3, beta=3, N=0, T=2e-3))
    with pytest.raises(ValueError, match="fault"):
        SIM.simulate(0.1, fault="cage")
    with pytest.raises(ValueError, match="threshold"):
        fit_bearing_model(y, SIM.ts, rpm=SIM.rpm).monitor(y)
    with pytest.raises(ValueError, match="rpm"):
        fit_bearing_model(y, SIM.ts).residual(y)
    with pytest.raises(ValueError, match="Nyquist"):
        BearingSimulator(ts=1 / 4000)


# ---------------------------------------------------------------------- seconds, not Hz


def test_sampling_in_seconds_reproduces_the_former_results_in_hz():
    """Numbers computed by the Hz version (identify(y, 20000.0), BearingSimulator(fs=...),
    envelope_spectrum(y, 20000.0)) before the move to ts: the ts pipeline gives them again."""
    sim = BearingSimulator(ts=1 / 20000, natural_frequency=3100.0)
    rec = sim.simulate(0.3, fault="inner-race", seed=7)
    y = rec.channel()
    assert rec.n_samples == 6000
    assert y[123] == pytest.approx(-0.3896196506053221, rel=1e-12)
    assert y.sum() == pytest.approx(-6.544556284556478, rel=1e-10)
    m = fit_bearing_model(y[:4000], 1 / 20000, rpm=sim.rpm)
    np.testing.assert_allclose(m.p, [3661988367697.368, 146957212.33968017, 98565820.5739413,
                                     -4.3759393715995225], rtol=1e-9)
    assert m.average_samples == 2003
    assert m.kappa() == pytest.approx(3907118640670418.5, rel=1e-12)
    assert np.nanmean(m.residual(y)) == pytest.approx(0.005090552140310492, rel=1e-9)
    f, a = envelope_spectrum(y, ts=1 / 20000, band=(2000, 5000))
    assert f[10] == pytest.approx(33.333333333333336, rel=1e-14)
    assert a[10] == pytest.approx(0.0022477865774995797, rel=1e-9)


def test_deprecated_fs_gives_exactly_the_ts_results():
    y = SIM.simulate(0.3, seed=4).channel()
    new = fit_bearing_model(y, SIM.ts, rpm=SIM.rpm)
    import orthodiff.detection as det

    assert det.identify is identify and "identify" not in det.__all__
    with pytest.warns(DeprecationWarning, match="fit_bearing_model"):
        old = det.identify(y, 12000.0, rpm=SIM.rpm)
    assert old.p == new.p and old.ts == new.ts == 1 / 12000
    np.testing.assert_array_equal(old.residual(y), new.residual(y))
    with pytest.warns(DeprecationWarning, match="ts="):
        sim = BearingSimulator(fs=12000.0)
    assert sim == SIM
    np.testing.assert_array_equal(sim.simulate(0.05, seed=1).channel(),
                                  SIM.simulate(0.05, seed=1).channel())
    with pytest.warns(DeprecationWarning, match="ts="):
        rec = VibrationRecord({"a": y}, fs=12000.0)
    assert rec.ts == 1 / 12000 and rec.fs == 12000.0 and rec.duration == pytest.approx(0.3)
    with pytest.warns(DeprecationWarning, match="ts="):
        m2 = BearingModel(new.p, fs=12000.0, rpm=new.rpm, differentiator=new.differentiator)
    np.testing.assert_array_equal(m2.residual(y), new.residual(y))
    for call in (lambda **k: new.residual(y, **k), lambda **k: new.residual_bar(y, **k)):
        with pytest.warns(DeprecationWarning, match="ts="):
            np.testing.assert_array_equal(call(fs=12000.0), call(ts=SIM.ts))
    cal = new.calibrate(SIM.simulate(1.0, seed=5).channel())
    with pytest.warns(DeprecationWarning, match="ts="):
        assert cal.monitor(y, fs=12000.0).to_dict() == cal.monitor(y, ts=SIM.ts).to_dict()
    with pytest.warns(DeprecationWarning, match="ts="), pytest.raises(ValueError,
                                                                      match="does not match"):
        cal.monitor(y, fs=48000.0)
    with pytest.warns(DeprecationWarning, match="ts="):
        f_old, a_old = envelope_spectrum(y, 12000.0, band=(2000, 4000))
    f_new, a_new = envelope_spectrum(y, ts=SIM.ts, band=(2000, 4000))
    np.testing.assert_array_equal(f_old, f_new)
    np.testing.assert_array_equal(a_old, a_new)
    from orthodiff.detection.bearing import default_differentiator

    with pytest.warns(DeprecationWarning, match="ts="):
        assert default_differentiator(12000.0).T == default_differentiator(ts=SIM.ts).T
    axes = [y, 0.5 * y]
    with pytest.warns(DeprecationWarning, match=r"MultiAxisModel\.fit"):
        mm_old = MultiAxisModel.identify(axes, 12000.0, rpm=SIM.rpm)
    mm_new = MultiAxisModel.fit(axes, SIM.ts, rpm=SIM.rpm)
    np.testing.assert_array_equal(mm_old.residual(axes), mm_new.residual(axes))
    kw = dict(n_snapshots=8, onset=60.0, growth=0.05, initial_severity=1e-4,
              healthy_snapshots=4, rpm=3600.0)
    with pytest.warns(DeprecationWarning, match="ts="):
        r_old = run_to_failure(fs=12000.0, **kw)
    np.testing.assert_array_equal(r_old.residual, run_to_failure(ts=1 / 12000, **kw).residual)


def test_fs_is_a_read_only_view_and_ts_fs_are_exclusive(model):
    assert SIM.fs == 12000.0 and model.fs == 12000.0 and model.ts == 1 / 12000
    with pytest.raises(AttributeError):
        SIM.fs = 48000.0
    with pytest.raises(AttributeError):
        model.fs = 48000.0
    with pytest.raises(ValueError, match="not both"):
        VibrationRecord({"a": np.zeros(3)}, ts=1e-4, fs=1e4)
    with pytest.raises(ValueError, match="ts"):
        VibrationRecord({"a": np.zeros(3)}, ts=-1.0)
    with pytest.raises(TypeError):  # the sampling period is a keyword: no silent Hz-as-s
        VibrationRecord({"a": np.zeros(3)}, 12000.0)


def test_model_json_writes_ts_and_reads_the_old_fs_format(model):
    d = json.loads(model.to_json())
    assert d["ts"] == model.ts and "fs" not in d
    old = dict(d)
    del old["ts"]
    old["fs"] = 12000.0  # what the Hz version wrote
    m_old = BearingModel.from_dict(old)
    assert m_old.ts == model.ts and m_old.p == model.p and m_old.threshold == model.threshold
    y = SIM.simulate(0.3, seed=8).channel()
    np.testing.assert_array_equal(m_old.residual(y), model.residual(y))
    assert BearingModel.from_json(json.dumps(old)).to_dict() == model.to_dict()
    del old["fs"]
    with pytest.raises(ValueError, match="'ts'"):
        BearingModel.from_dict(old)
