"""Error norm J (3.12): converged quadrature, alignment, thesis / toolbox numbers."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy import integrate

import orthodiff as od
from orthodiff.discrete.analysis import error_norm, error_spectrum
from orthodiff.discrete.fir import FIRFilter


def reference_J(filt, omega=None):
    """Independent evaluation of (3.12): adaptive scipy quad on sub-intervals of the band,
    the discrete response written out tap by tap."""
    parent = filt.differentiator
    ts = filt.ts
    omega = math.pi / ts if omega is None else omega
    taps = np.asarray(filt.taps)
    lags = np.arange(taps.size) * ts + (parent.delay - filt.delay)

    def hd(w):
        return np.sum(taps * np.exp(-1j * w * lags))

    def hc(w):
        return parent.frequency_response(np.array([w]), filt.order)[0]

    edges = np.linspace(0.0, omega, 17)
    den = sum(
        integrate.quad(lambda w: abs(hc(w)) ** 2, a, b, limit=100, epsabs=0, epsrel=1e-10)[0]
        for a, b in zip(edges[:-1], edges[1:])
    )
    # the error integrand is ~1e-10 of the signal one: an absolute tolerance of 1e-19 den
    num = sum(
        integrate.quad(
            lambda w: abs(hd(w) - hc(w)) ** 2, a, b, limit=100, epsabs=1e-19 * den, epsrel=1e-9
        )[0]
        for a, b in zip(edges[:-1], edges[1:])
    )
    return num / den


FILTERS = [
    lambda: od.Jacobi(alpha=35, beta=36, N=0, T=22 * 5e-3).discretize(5e-3, order=0),
    lambda: od.Jacobi(alpha=3, beta=3, N=1, T=3.6e-3).discretize(2e-4, order=1),
    lambda: od.Jacobi(alpha=2, beta=2, N=1, T=20e-3).discretize(1e-3, order=2, normalize="moment"),
    lambda: od.Laguerre(alpha=3, N=1, T=0.6e-3).discretize(2e-4, order=1),
    lambda: od.Hermite(N=1, T=0.9e-3, mu=20e-3).discretize(2e-4, order=1, method="trapezoidal"),
]


@pytest.mark.parametrize("make", FILTERS)
def test_error_norm_agrees_with_adaptive_quadrature(make):
    f = make()
    J = error_norm(f, db=False)
    ref = reference_J(f)
    assert J == pytest.approx(ref, rel=1e-6)
    assert error_norm(f) == pytest.approx(10 * math.log10(ref), abs=1e-5)


def test_error_norm_quadrature_converged_under_refinement():
    f = od.Jacobi(alpha=3, beta=3, N=1, T=0.1).discretize(1e-3, order=1)  # 100 taps
    assert f.window == 100
    a = error_norm(f, db=False)
    b = error_norm(f, db=False, rtol=1e-11)
    assert a == pytest.approx(b, rel=1e-7)


@pytest.mark.thesis
def test_table_5_1_and_reference_toolbox_values():
    # alpha=35, beta=36, N=0, wc=500 rad/s, ts=5 ms, mid-point. The toolbox's
    # get_discretizationError gives -91.2 dB with a 22-sample window and -82.3 dB with the
    # 21 samples its flooring produces; (3.12) as defined gives the same numbers.
    ts = 5e-3
    d = od.Jacobi.from_cutoff(500.0, alpha=35, beta=36, N=0)
    assert d.T / ts == pytest.approx(21.394, abs=1e-3)
    j22 = error_norm(d.with_params(T=22 * ts).discretize(ts, order=0))
    j21 = error_norm(d.with_params(T=21 * ts).discretize(ts, order=0))
    assert j22 == pytest.approx(-91.2, abs=0.1)
    assert j21 == pytest.approx(-82.3, abs=0.1)
    # the thesis' -99.3 dB is not reproduced by (3.12): it is 8 dB lower
    assert j22 > -99.3 + 5
    # mirrored parameters give the same norm (Table 5.1 lists equal values)
    j22m = error_norm(od.Jacobi(alpha=36, beta=35, N=0, T=22 * ts).discretize(ts, order=0))
    assert j22m == pytest.approx(j22, abs=1e-6)


@pytest.mark.parametrize("normalize", ["poly", "moment", None])
def test_normalisations_all_evaluate(normalize):
    d = od.Jacobi(alpha=3, beta=3, N=1, T=20e-3)
    f = d.discretize(1e-3, order=1, normalize=normalize)
    J = error_norm(f)
    assert -80 < J < -20
    assert J == pytest.approx(10 * math.log10(reference_J(f)), abs=1e-4)


def test_half_sample_alignment_is_what_makes_the_midpoint_rule_accurate():
    d = od.Jacobi(alpha=4, beta=4, N=0, T=40e-3)
    f = d.discretize(1e-3, order=0)
    hd, hc = error_spectrum(f, np.array([5.0, 20.0]))
    np.testing.assert_allclose(hd, hc, rtol=1e-5)
    # dropping the half-sample shift leaves a phase error ~ w ts / 2
    raw = f.frequency_response(np.array([20.0]))
    assert abs(raw[0] - hc[1]) / abs(hc[1]) == pytest.approx(20.0 * 1e-3 / 2, rel=0.05)
    # the filter's method delegates to the same function
    assert f.error_norm() == error_norm(f)


def test_omega_and_db_options():
    f = od.Laguerre(alpha=3, N=1, T=0.6e-3).discretize(2e-4, order=1)
    Jn = error_norm(f, db=False)
    J_half = error_norm(f, omega=math.pi / 2e-4 / 2, db=False)
    assert 0 < J_half < Jn  # aliasing error concentrates near Nyquist
    assert J_half == pytest.approx(reference_J(f, omega=math.pi / 2e-4 / 2), rel=1e-6)


def test_error_norm_bad_inputs():
    f = FIRFilter(taps=[0.5, 0.5], ts=1e-3, order=0, delay=0.5e-3)
    with pytest.raises(ValueError, match="no continuous parent"):
        error_norm(f)
    g = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=0)
    with pytest.raises(ValueError, match="omega"):
        error_norm(g, omega=-1.0)


def test_error_norm_decreases_with_finer_sampling():
    d = od.Jacobi(alpha=3, beta=3, N=1, T=10e-3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        js = [error_norm(d.discretize(10e-3 / L, order=1)) for L in (10, 20, 40)]
    assert js[0] > js[1] > js[2]
