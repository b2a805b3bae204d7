"""Collision detection on the levitated plate (thesis 4.1) with the shipped simulator."""

from __future__ import annotations

import math

import numpy as np
import pytest

import orthodiff as od
from orthodiff.detection import (
    CollisionDetector,
    PlateSimulator,
    collision_cost_table,
    height_of_impulse,
    impulse_weight,
)
from orthodiff.detection.collision import BALL_MASS, GRAVITY, RESTITUTION

SIM = PlateSimulator()

#: The thesis' recursive Jacobi realisation (64-bit state: 37-bit coefficients) keeps 3 % of
#: tap error on its 274 taps of degree 9, and says so; the tests below assert it.
QUANTIZATION_NOTE = r"bits=37 leaves a relative tap error of 0\.0295 \(l2\): the window of 274"


@pytest.fixture(scope="module")
def free():
    return SIM.simulate(8.0, seed=0)


@pytest.fixture(scope="module")
def detectors(free):
    out = {}
    for name, real in [("jacobi", "fir"), ("laguerre-notch", "fir"),
                       ("jacobi", "recursive"), ("laguerre-notch", "iir")]:
        if real == "recursive":
            with pytest.warns(od.QuantizationWarning, match=QUANTIZATION_NOTE):
                det = CollisionDetector.design_named(name, realization=real)
        else:
            det = CollisionDetector.design_named(name, realization=real)
        out[(name, real)] = det.calibrate(free.y, free.F)
    return out


@pytest.fixture(scope="module")
def units(detectors):
    return {k: d.unit_response() for k, d in detectors.items()}


def test_impulse_weight_formula():
    H = 0.15
    assert impulse_weight(H) == pytest.approx(BALL_MASS * (1 + RESTITUTION) * math.sqrt(
        2 * GRAVITY * H))
    assert height_of_impulse(impulse_weight(0.0123)) == pytest.approx(0.0123)
    with pytest.raises(ValueError):
        impulse_weight(-1.0)


def test_simulated_physics_is_model_4_1a():
    rec = SIM.simulate(0.2, height=0.1, seed=3, noise=False, nu=False)
    # momentum balance over the record: M dv = int (F - M G) dt - xi, with v from y_true
    ts = rec.ts
    v0 = (rec.y_true[1] - rec.y_true[0]) / ts
    v1 = (rec.y_true[-1] - rec.y_true[-2]) / ts
    # plate hovers at -4.5 mm and is pushed down by the ball
    assert np.all(np.abs(rec.y_true - SIM.hover) < 2e-4)
    k = int(rec.t_collision / ts)
    assert rec.y_true[k + 30] < rec.y_true[k] < rec.y_true[k - 30] + 1e-9
    assert abs(v0) < 1e-9 and abs(v1) < 0.05


@pytest.mark.thesis
def test_jacobi_design_is_the_thesis_one(detectors):
    det = detectors[("jacobi", "fir")]
    d = det.differentiator
    assert (d.alpha, d.beta, d.N) == (5.0, 5.0, 0)
    assert d.T == pytest.approx(27.4e-3)
    assert det.residual.terms[0].filter.window == 274
    assert det.zero_lag == pytest.approx(13.7e-3 - 0.5e-4)  # T/2 minus the mid-point shift
    # the second spectral zero sits on the eigenmode: |G| there is tiny
    g = abs(d.frequency_response(946.1))
    assert g < 2e-3 * abs(d.frequency_response(300.0))


def test_collision_free_residual_is_gaussian_and_zero_mean(detectors, free):
    for det in detectors.values():
        r = det.residual_of(free.y, free.F)
        cmp = det.threshold.cdf_comparison(r)
        assert cmp.ks_statistic < 0.05
        assert abs(det.threshold.mean) < 0.05 * det.threshold.std


def _residual_std_from_the_disturbance_spectra(det, sim=SIM):
    """sigma of the collision-free residual without simulating: sensor noise (white,
    noise_std) and the eigenmode (AR(2) poles at eigen_w with eigen_damping, std eigen_std)
    through the y path of the residual (FIR taps by FFT, times the notch if any)."""
    ts, M = sim.ts, 2**20
    term = det.residual.terms[0]
    assert term.input == "y"
    w = np.arange(M // 2 + 1) * (2 * np.pi / (M * ts))
    H = term.gain * np.fft.rfft(term.filter.taps, M)
    if det.residual.post is not None:
        H = H * det.residual.post.frequency_response(w)
    rr = math.exp(-sim.eigen_damping * sim.eigen_w * ts)
    A = 1 - 2 * rr * math.cos(sim.eigen_w * ts) * np.exp(-1j * w * ts) + rr**2 * np.exp(
        -2j * w * ts)
    Se = 1 / np.abs(A) ** 2
    H2 = np.abs(H) ** 2
    var = sim.noise_std**2 * np.trapezoid(H2, w) / w[-1] + sim.eigen_std**2 * np.trapezoid(
        H2 * Se, w) / np.trapezoid(Se, w)
    return math.sqrt(var)


@pytest.mark.thesis
def test_hmin_of_the_disturbance_model_is_the_thesis_value(detectors):
    """PlateSimulator's calibration claim, derived: the residual sigma of its two disturbance
    spectra, in the formula of 4.1.2 (k = 5), gives the thesis' 0.94 cm (Jacobi) and 0.83 cm
    (Laguerre + notch)."""
    for key, nominal in ((("jacobi", "fir"), 0.0094), (("laguerre-notch", "fir"), 0.0083)):
        det = detectors[key]
        sigma = _residual_std_from_the_disturbance_spectra(det)
        assert det.hmin_formula(sigma=sigma, k=5.0) == pytest.approx(nominal, rel=2e-3)


@pytest.mark.thesis
def test_hmin_calibration_and_laguerre_beats_jacobi(detectors, units):
    """Calibration stated in PlateSimulator: H_min near 0.94 cm (Jacobi) and 0.83 cm
    (Laguerre + notch); the Laguerre design detects smaller heights (thesis 4.1.2)."""
    hj = detectors[("jacobi", "fir")].hmin_formula()
    hl = detectors[("laguerre-notch", "fir")].hmin_formula()
    # estimated from one 8 s record: over seeds 0..11 H_min has mean 0.919 cm, sd 0.038 cm
    # (Jacobi) and mean 0.805 cm, sd 0.023 cm (Laguerre); the bands are mean +- 3 sd (the
    # population values 0.94 / 0.83 cm: test_hmin_of_the_disturbance_model_is_the_thesis_value)
    assert 0.0080 < hj < 0.0104
    assert 0.0073 < hl < 0.0088
    assert hl < hj
    for key, det in detectors.items():
        # the nominal residual of the realisation reproduces the formula
        assert det.hmin_simulated(units[key][0]) == pytest.approx(det.hmin_formula(), rel=0.03)


@pytest.mark.thesis
def test_detection_times_fig_4_9(detectors, units):
    heights = np.array([0.01, 0.03, 0.15])
    tj = detectors[("jacobi", "fir")].detection_times(heights, unit=units[("jacobi", "fir")])
    tl = detectors[("laguerre-notch", "fir")].detection_times(
        heights, unit=units[("laguerre-notch", "fir")])
    assert np.all(np.isfinite(tj)) and np.all(np.isfinite(tl))
    assert np.all(np.diff(tj) < 0) and np.all(np.diff(tl) < 0)  # higher falls: faster
    assert np.all(tl < tj)  # the Laguerre design detects earlier
    # just above H_min the Jacobi detection happens at the peak of g' (thesis: 9.1 ms)
    det = detectors[("jacobi", "fir")]
    td = det.detection_times([det.hmin_simulated(units[("jacobi", "fir")][0]) * 1.0001],
                             unit=units[("jacobi", "fir")])[0]
    assert td == pytest.approx(9.1e-3, abs=4e-4)
    below = det.detection_times([0.5 * det.hmin_formula()], unit=units[("jacobi", "fir")])
    assert np.isnan(below[0])


def test_both_designs_estimate_the_same_collision_time(detectors):
    rec = SIM.simulate(0.8, height=0.15, seed=11)
    est = {}
    for key, det in detectors.items():
        res = det.detect(rec.y, rec.F)
        assert res.detected
        assert res.t_detection > rec.t_collision
        est[key] = res.t_collision_estimate
        assert abs(res.t_collision_estimate - rec.t_collision) < 4e-4
    vals = np.array(list(est.values()))
    assert np.ptp(vals) < 4e-4


def test_monte_carlo_detection_probability_brackets_hmin(detectors):
    det = detectors[("laguerre-notch", "fir")]
    h = det.hmin_formula()
    # 12 runs (0.06 s each): all detected at 2.5 H_min puts the detection probability above
    # 0.78 (one-sided 95 %, 0.05^(1/12)); at most 2 of 12 at 0.1 H_min puts it below 0.44
    # (Clopper-Pearson)
    p = det.detection_probability([0.1 * h, 2.5 * h], n_runs=12, seed=2)
    assert p[0] <= 2 / 12 and p[1] == 1.0


def test_false_alarm_rate_within_factor_two(free):
    det = CollisionDetector.design_named("laguerre-notch", realization="fir")
    det = det.calibrate(free.y, free.F, false_alarm=0.02)
    other = SIM.simulate(8.0, seed=99)
    rate = det.threshold.false_alarm_rate(det.residual_of(other.y, other.F))
    assert 0.01 < rate < 0.04


def test_no_false_alarm_without_collision(detectors):
    rec = SIM.simulate(1.0, seed=5)
    for det in detectors.values():
        assert not det.detect(rec.y, rec.F).detected


def test_reproducible_for_fixed_seed(free):
    a = CollisionDetector.jacobi().calibrate(free.y, free.F)
    again = SIM.simulate(8.0, seed=0)
    b = CollisionDetector.jacobi().calibrate(again.y, again.F)
    assert a.threshold == b.threshold


def test_streaming_residual_equals_batch(detectors):
    rec = SIM.simulate(0.45, height=0.05, seed=4)
    for det in detectors.values():
        ref = det.residual_of(rec.y, rec.F)
        s = det.residual.stream()
        cuts = [0, 1, 37, 300, 301, 3600, 3601, rec.y.size]
        out = np.concatenate([s.process(rec.y[a:b], rec.F[a:b])
                              for a, b in zip(cuts[:-1], cuts[1:])])
        scale = np.nanmax(np.abs(ref))
        np.testing.assert_allclose(out, ref, rtol=0, atol=1e-9 * scale, equal_nan=True)


@pytest.mark.thesis
def test_costs_against_section_4_1_3(detectors):
    fir = detectors[("jacobi", "fir")]
    assert sum(t.filter.cost().operations for t in fir.residual.terms) == 1094
    assert fir.cost().operations == 1095  # + the subtraction forming r
    assert sum(t.filter.cost().coefficients for t in fir.residual.terms) == 548
    with pytest.warns(od.QuantizationWarning, match=QUANTIZATION_NOTE):
        table = collision_cost_table()
    rows = {(r["design"], r["realization"]): r for r in table}
    assert set(rows) == set(detectors)
    for key in [("jacobi", "recursive"), ("laguerre-notch", "iir")]:
        assert rows[key]["operations"] < 0.15 * 1094
        assert rows[key]["operations"] == detectors[key].cost().operations
    assert rows[("laguerre-notch", "iir")]["post_operations"] == 9
    assert rows[("jacobi", "fir")]["post_operations"] == 0


def test_bad_inputs(detectors, free):
    det = detectors[("jacobi", "fir")]
    with pytest.raises(ValueError, match="must match"):
        det.residual_of(free.y[:1000], free.F[:999])
    with pytest.raises(ValueError, match="calibrate"):
        CollisionDetector.jacobi().detect(free.y[:1000], free.F[:1000])
    with pytest.raises(ValueError, match="design"):
        CollisionDetector.design_named("hermite")
    with pytest.raises(ValueError, match="realization"):
        CollisionDetector.jacobi(realization="iir")
    with pytest.raises(ValueError, match="realization"):
        CollisionDetector.laguerre_notch(realization="recursive")
    with pytest.raises(ValueError, match="t_collision"):
        SIM.simulate(0.1, height=0.1, t_collision=1.0)
    with pytest.raises(ValueError, match="ts"):
        det.unit_response(simulator=PlateSimulator(ts=2e-4))


def test_realization_keyword_and_deprecated_realisation_alias(detectors):
    det = CollisionDetector.design_named("jacobi")
    assert det.realization == "fir"
    assert CollisionDetector.design_named("laguerre-notch").realization == "iir"
    assert det.to_summary()["realization"] == "fir"
    y = SIM.simulate(0.4, seed=7)
    for make in (lambda **k: CollisionDetector.jacobi(**k),
                 lambda **k: CollisionDetector.laguerre_notch(**k),
                 lambda **k: CollisionDetector.design_named("laguerre-notch", **k)):
        new = make(realization="fir")
        with pytest.warns(DeprecationWarning, match="realization="):
            old = make(realisation="fir")
        assert old.realization == "fir" == new.realization
        np.testing.assert_array_equal(old.residual_of(y.y, y.F), new.residual_of(y.y, y.F))
    with pytest.warns(DeprecationWarning, match=r"\.realization"):
        assert det.realisation == "fir"


def test_laguerre_notch_is_prewarped_at_the_eigenmode():
    det = CollisionDetector.laguerre_notch(realization="fir")
    notch = det.residual.post
    assert notch.prewarp == notch.w0 == 946.1
    assert abs(notch.frequency_response(946.1)) < 1e-9
