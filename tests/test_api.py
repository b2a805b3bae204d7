"""orthodiff.api: design(...) and differentiate(...)."""

import math

import numpy as np
import pytest

import orthodiff as od


@pytest.mark.parametrize("N, theta", [(0, "min-delay")] + [
    (N, theta) for N in (1, 2) for theta in ("min-delay", "delay-free", 0.3)])
def test_hermite_design_meets_the_requested_cutoff(N, theta):
    """With the default centre mu = Hermite.default_mu(T), the realised -3 dB cutoff is the one
    asked for, whatever theta (a delay-free theta = mu / T moves with mu; N = 0 has only the
    min-delay evaluation point)."""
    d = od.design("hermite", cutoff=1000.0, N=N, theta=theta, order=1)
    assert d.cutoff == pytest.approx(1000.0, rel=1e-9)
    assert d.mu == pytest.approx(od.Hermite.default_mu(d.T, N, 1), rel=1e-12)
    assert abs(d.amplitude([1000.0])[0]) == pytest.approx(10 ** (-3 / 20), rel=1e-6)


def test_design_from_cutoff_hz_equals_rad_per_s():
    a = od.design("jacobi", cutoff_hz=100.0, alpha=3, beta=3, N=1)
    b = od.design("jacobi", cutoff=2 * math.pi * 100.0, alpha=3, beta=3, N=1)
    assert a == b


def test_differentiate_is_exact_on_a_ramp_with_an_offset():
    ts = 1e-3
    t = np.arange(200) * ts
    for family in ("jacobi", "laguerre", "hermite"):
        out = od.differentiate(5.0 * t + 100.0, ts, order=1, family=family, cutoff=300.0)
        fin = out[np.isfinite(out)]
        assert fin.size > 50
        np.testing.assert_allclose(fin, 5.0, rtol=1e-9)
