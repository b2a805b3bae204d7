"""Rolling-element-bearing fault detection (thesis 4.2) on the shipped simulator."""

from __future__ import annotations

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
    envelope_spectrum,
    identify,
    run_to_failure,
    severity_for_diameter,
)

SIM = BearingSimulator()


@pytest.fixture(scope="module")
def model():
    """Identified on 0.25 s (3000 samples) of fault-free data, threshold on 3 s more."""
    m = identify(SIM.simulate(0.25, seed=0).channel(), SIM.fs, rpm=SIM.rpm)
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


def test_simulated_impacts_follow_the_geometry():
    for fault in FAULT_TYPES:
        rec = SIM.simulate(1.0, fault=fault, seed=3)
        times = np.array(rec.meta["impact_times"])
        rate = (times.size - 1) / (times[-1] - times[0])
        assert rate == pytest.approx(SIM.geometry.impact_ratio(fault) * SIM.rpm / 60, rel=0.01)


def test_identification_is_exact_on_model_consistent_data():
    # no broadband force, no noise: the record is the harmonic response plus the free
    # transient of the start, which satisfies (4.7) exactly
    sim = BearingSimulator(natural_frequency=500, damping_ratio=0.05, broadband_rms=0,
                           noise_rms=0, h_amplitude=0, oversample=16)
    rec = sim.simulate(0.25, burn_in=0.0, seed=0)
    m = identify(rec.channel(), sim.fs, rpm=sim.rpm, cutoff_hz=1000)
    np.testing.assert_allclose(m.p, sim.true_parameters, rtol=1e-3)
    assert m.diagnostics["relative_fit_error"] < 1e-9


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
    m = identify(SIM.simulate(0.25, seed=0).channel(), SIM.fs, rpm=SIM.rpm)
    m = m.calibrate(SIM.simulate(12.0, seed=21).channel(), false_alarm=0.05)
    rate = m.threshold.false_alarm_rate(m.residual(SIM.simulate(12.0, seed=22).channel()))
    assert 0.025 < rate < 0.1


def test_thresholds_and_verdicts_reproducible(model):
    again = identify(SIM.simulate(0.25, seed=0).channel(), SIM.fs, rpm=SIM.rpm).calibrate(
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
    m = identify(sim.simulate(0.25, burn_in=0.0, seed=0).channel(), sim.fs, rpm=sim.rpm,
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
    m = identify(rec.channel()[:3000], sim.fs, rpm=sim.rpm)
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
    m = identify(sim.simulate(0.25, seed=0).channel(), sim.fs, rpm=sim.rpm)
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
    mm = MultiAxisModel.identify(axes0, 12000.0, rpm=1797.0)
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
    f, a = envelope_spectrum(rec.channel(), SIM.fs, band=(2000, 4000))
    band = (f > 20) & (f < 300)
    peak = f[band][np.argmax(a[band])]
    assert peak == pytest.approx(SIM.geometry.bpfo * SIM.rpm / 60, abs=2.0)


def test_bad_inputs(model):
    y = SIM.simulate(0.3, seed=9).channel()
    with pytest.raises(ValueError, match="does not match"):
        model.monitor(y, fs=48000.0)
    with pytest.raises(ValueError, match="too little"):
        identify(y[:100], SIM.fs, rpm=SIM.rpm)
    t = np.arange(3000) / SIM.fs
    with pytest.raises(ValueError, match="unidentifiable"):
        identify(np.sin(2 * math.pi * 30 * t), SIM.fs, rpm=SIM.rpm)
    with pytest.raises(ValueError, match="unidentifiable"):
        identify(np.zeros(3000), SIM.fs, rpm=SIM.rpm)
    from orthodiff import Jacobi

    with pytest.raises(ValueError, match="exceed 3"):
        identify(y, SIM.fs, differentiator=Jacobi(alpha=3, beta=3, N=0, T=2e-3))
    with pytest.raises(ValueError, match="fault"):
        SIM.simulate(0.1, fault="cage")
    with pytest.raises(ValueError, match="threshold"):
        identify(y, SIM.fs, rpm=SIM.rpm).monitor(y)
    with pytest.raises(ValueError, match="rpm"):
        identify(y, SIM.fs).residual(y)
    with pytest.raises(ValueError, match="Nyquist"):
        BearingSimulator(fs=4000.0)
