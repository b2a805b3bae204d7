"""orthodiff.detection.antialias: approximate inversion of anti-aliasing filters (3.3.2)."""

from __future__ import annotations

import numpy as np
import pytest

import orthodiff as od
from orthodiff.detection import (
    BearingSimulator,
    invert_filter,
    rc_case_study,
)

SIM = BearingSimulator()




def test_inversion_is_exact_on_polynomial_input():
    # u = quadratic through tau y' + y = u has the quadratic particular solution
    ts, tau = 8e-4, 8.2e-3
    t = np.arange(400) * ts
    c = (1.0, -2.0, 3.0)
    u = c[0] + c[1] * t + c[2] * t**2
    y = u - tau * (c[1] + 2 * c[2] * t) + 2 * tau**2 * c[2]  # tau y' + y = u exactly
    d = od.Jacobi(alpha=5, beta=5, N=1, T=8.8e-3)
    rec = invert_filter([1.0, tau], y, ts, d, normalize="doe")
    ok = np.isfinite(rec.u)
    tt = t[ok] - rec.delay
    np.testing.assert_allclose(rec.u[ok], c[0] + c[1] * tt + c[2] * tt**2, atol=1e-7)
    du = invert_filter([1.0, tau], y, ts, d, m=1, normalize="doe")
    np.testing.assert_allclose(du.u[ok][5:], c[1] + 2 * c[2] * tt[5:], atol=1e-4)


@pytest.mark.thesis
def test_rc_case_study_table_3_7():
    lag = rc_case_study("laguerre")
    jac = rc_case_study("jacobi", noise_std=0.01)
    assert jac["window"] == 11  # Table 3.7
    assert round(jac["delay_samples"]) == 3 and round(lag["delay_samples"]) == 2
    assert lag["delay_samples"] < jac["delay_samples"]  # the Laguerre design is faster
    for r in (lag, jac):
        assert r["rms_error"] < 0.1 * r["rms_error_raw_output"]


def test_inversion_errors():
    d = od.Jacobi(alpha=5, beta=5, N=1, T=8.8e-3)
    with pytest.raises(ValueError, match="non-zero"):
        invert_filter([0.0, 0.0], np.zeros(100), 8e-4, d)
    with pytest.raises(ValueError, match="family"):
        rc_case_study("hermite")
    # order 6 is not admissible for alpha = beta = 5 (zero coefficients skip the lower orders,
    # so no filter is built before the error)
    with pytest.raises(ValueError, match=r"order n=6 needs alpha > n-1=5"):
        invert_filter([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0], np.zeros(100), 8e-4, d)
