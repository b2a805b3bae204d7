"""Issue 11 items 1 and 3: the test problems with known truth (orthodiff.examples), tuning that
always answers (relaxation of unreachable constraints) and the estimated RMSE against truth."""

from __future__ import annotations

import math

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
