"""Spectra against independent high-precision evaluations (mpmath) and quadrature."""

from __future__ import annotations

import math

import needs
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate, special

import orthodiff as od
from orthodiff import spectra

mp = needs.module("mpmath")

# ----------------------------------------------------------------------------- references


def jacobi_reference(d, z, dps=40):
    """G at w T = z: kernel polynomial from mpmath.jacobi, its Taylor coefficients in x = t/T by
    mpmath, each monomial x^(a+k) (1-x)^b transformed with mpmath.hyp1f1 (Kummer M)."""
    with mp.workdps(dps):
        a, b, th = mp.mpf(d.alpha), mp.mpf(d.beta), mp.mpf(d.theta)

        def h(m):
            if m == 0:
                return 2 ** (a + b + 1) * mp.beta(a + 1, b + 1)
            return (
                2 ** (a + b + 1)
                / (2 * m + a + b + 1)
                * mp.gamma(m + a + 1)
                * mp.gamma(m + b + 1)
                / (mp.gamma(m + a + b + 1) * mp.factorial(m))
            )

        cs = [mp.jacobi(m, a, b, th) / h(m) for m in range(d.N + 1)]

        def Q(x):
            return 2 ** (a + b + 1) * sum(
                c * mp.jacobi(m, a, b, 1 - 2 * x) for m, c in enumerate(cs)
            )

        coef = mp.taylor(Q, 0, d.N)
        out = []
        for zi in z:
            zz = mp.mpf(float(zi))
            g = sum(
                ck * mp.beta(a + k + 1, b + 1) * mp.hyp1f1(a + k + 1, a + b + k + 2, -1j * zz)
                for k, ck in enumerate(coef)
            )
            out.append(complex(g))
        return np.array(out)


def laguerre_reference(d, z, dps=30):
    """int u^a e^{-u} L(u) e^{-i z u} du on the rotated ray u = v / (1 + i z) (no oscillation)."""
    with mp.workdps(dps):
        a, th = mp.mpf(d.alpha), mp.mpf(d.theta)
        cs = [mp.laguerre(m, a, th) * mp.factorial(m) / mp.gamma(m + a + 1) for m in range(d.N + 1)]
        out = []
        for zi in z:
            s = 1 + 1j * mp.mpf(float(zi))

            def f(v, s=s):
                u = v / s
                return v**a * mp.exp(-v) * sum(c * mp.laguerre(m, a, u) for m, c in enumerate(cs))

            out.append(complex(mp.quad(f, [0, a + 1, mp.inf]) / s ** (a + 1)))
        return np.array(out)


def hermite_reference(d, w, dps=30):
    """e^{-i w mu} int e^{-u^2} H(u) e^{i y u} du on the shifted line u = v + i y / 2."""
    with mp.workdps(dps):
        th = mp.mpf(d.theta)
        cs = [mp.hermite(m, th) / (mp.sqrt(mp.pi) * 2**m * mp.factorial(m)) for m in range(d.N + 1)]
        out = []
        for wi in w:
            y = mp.mpf(float(wi)) * d.T

            def f(v, y=y):
                u = v + 0.5j * y
                return mp.exp(-(v**2)) * sum(c * mp.hermite(m, u) for m, c in enumerate(cs))

            val = mp.quad(f, [-mp.inf, 0, mp.inf]) * mp.exp(-(y**2) / 4)
            out.append(mp.exp(-1j * mp.mpf(float(wi)) * d.mu) * val)
        return out


JACOBI_CASES = [
    dict(alpha=3, beta=3, N=1),
    dict(alpha=2.5, beta=4.3, N=2),
    dict(alpha=35, beta=36, N=0),
    dict(alpha=36, beta=35, N=0),
    dict(alpha=0.3, beta=-0.4, N=1, theta="delay-free"),
    dict(alpha=-0.5, beta=-0.5, N=0),
    dict(alpha=7.7, beta=1.2, N=3, theta=0.3),
    dict(alpha=12.25, beta=20.5, N=2, theta="delay-free"),
    dict(alpha=60.5, beta=45.0, N=1),
]


def reference_envelope(d, z):
    """Local envelope of the reference spectrum, independent of orthodiff.spectra: at high
    frequency the two window ends contribute e^(-i w t_end) terms that interfere with period
    2 pi / T, so |G(z)|^2 + |G(z + pi)|^2 (T = 1, half a period apart) is the squared
    envelope (cos^2 + sin^2 of the beat) where the spectrum itself passes through zeros."""
    z = np.asarray(z, dtype=float)
    return np.sqrt(np.abs(jacobi_reference(d, z)) ** 2 + np.abs(jacobi_reference(d, z + np.pi))
                   ** 2)


@pytest.mark.parametrize("kw", JACOBI_CASES)
def test_jacobi_response_matches_mpmath_relative(kw):
    d = od.Jacobi(T=1.0, **kw)
    z = np.concatenate([[0.0, 0.7, 3.0, 11.0], np.geomspace(20, 2000, 18), [2500.0]])
    ref = jacobi_reference(d, z)
    got = d.frequency_response(z)  # T = 1: w = z
    scale = np.abs(ref)
    if d.alpha == d.beta:
        # the spectrum has zeros: measure against the local envelope there (from mpmath,
        # not from the library's envelopes)
        up = reference_envelope(d, z)
        scale = np.maximum(scale, 1e-4 * np.where(z > 30, up, 0.0))
    rel = np.abs(got - ref) / scale
    assert rel.max() < 1e-8, (rel.max(), z[np.argmax(rel)])


def test_jacobi_response_tiny_stopband_values_exact():
    # |G| ~ 1e-35 .. 1e-57 far in the stop band: a direct quadrature returns rounding noise
    d = od.Jacobi(alpha=35, beta=36, N=0, T=1.0)
    z = np.array([500.0, 2000.0])
    ref = jacobi_reference(d, z, dps=60)
    assert np.all(np.abs(ref) < 1e-30)
    np.testing.assert_allclose(d.frequency_response(z), ref, rtol=1e-10)


def test_jacobi_response_symmetry_and_scaling():
    d = od.Jacobi(alpha=2.5, beta=1.5, N=2, T=0.02)
    w = np.linspace(-5e4, 5e4, 101)
    g = d.frequency_response(w)
    np.testing.assert_allclose(g[::-1], np.conj(g), rtol=1e-13, atol=0)
    d2 = d.with_params(T=0.04)
    np.testing.assert_allclose(d2.frequency_response(w / 2), g, rtol=1e-12)
    assert d.frequency_response([0.0])[0] == pytest.approx(1.0, abs=1e-14)


@settings(max_examples=40, deadline=None)
@given(
    a=st.floats(-0.9, 40).map(lambda v: round(v, 3)),
    b=st.floats(-0.9, 40).map(lambda v: round(v, 3)),
    N=st.integers(0, 2),
    z=st.floats(0.0, 2000.0),
)
def test_jacobi_response_hypothesis(a, b, N, z):
    d = od.Jacobi(alpha=a, beta=b, N=N, T=1.0)
    ref = jacobi_reference(d, [z])[0]
    got = d.frequency_response([z])[0]
    up = reference_envelope(d, [max(z, 1.0)]) if z > 30 and abs(a - b) < 1 else [0.0]
    scale = max(abs(ref), 1e-4 * up[0])
    assert abs(got - ref) <= 1e-8 * scale


@pytest.mark.parametrize(
    "kw", [dict(alpha=3, N=1), dict(alpha=0.5, N=2, theta="delay-free"), dict(alpha=7.3, N=0)]
)
def test_laguerre_closed_form_matches_mpmath(kw):
    d = od.Laguerre(T=1.0, **kw)
    z = np.array([0.0, 0.4, 3.0, 40.0, 700.0, 2000.0])
    ref = laguerre_reference(d, z)
    np.testing.assert_allclose(d.frequency_response(z), ref, rtol=1e-10)


@pytest.mark.parametrize("kw", [dict(N=1, mu=6.0), dict(N=2, mu=8.0, theta=0.4)])
def test_hermite_closed_form_matches_mpmath(kw):
    d = od.Hermite(T=1.0, **kw)
    w = [0.0, 0.5, 3.0, 12.0, 40.0, 2000.0]
    ref = hermite_reference(d, w)
    got = d.frequency_response(w)
    for g, r in zip(got, ref):
        if abs(r) > mp.mpf("1e-290"):
            assert abs(complex(r) - g) <= 1e-10 * float(abs(r))
        else:  # below the double range: the response underflows to zero
            assert abs(g) < 1e-300


def test_bessel_closed_form_of_symmetric_minimal_jacobi():
    # section 3.1.3: G = e^{-iz/2} Gamma(a+3/2) (4/z)^(a+1/2) J_{a+1/2}(z/2)
    for a in (0.0, 2.0, 5.0, 3.7):
        d = od.Jacobi(alpha=a, beta=a, N=0, T=1.0)
        z = np.linspace(0.5, 80, 40)
        closed = (
            np.exp(-0.5j * z)
            * special.gamma(a + 1.5)
            * (4 / z) ** (a + 0.5)
            * special.jv(a + 0.5, z / 2)
        )
        np.testing.assert_allclose(d.frequency_response(z), closed, rtol=1e-9, atol=1e-15)


# ----------------------------------------------------------------------------- group delay, slope

DESIGNS = [
    od.Jacobi(alpha=3, beta=2.5, N=2, T=1.0),
    od.Jacobi(alpha=4, beta=4, N=1, T=0.5, theta="delay-free"),
    od.Laguerre(alpha=2.5, N=2, T=1.0),
    od.Laguerre(alpha=1, N=1, T=0.3, theta="delay-free"),
    od.Hermite(N=2, T=1.0, mu=8.0),
]


@pytest.mark.parametrize("d", DESIGNS, ids=lambda d: repr(d))
def test_group_delay_is_phase_derivative(d):
    w = np.array([0.05, 0.3, 1.7, 4.0, 9.0]) / d.T
    h = 1e-6 / d.T
    ratio = d.frequency_response(w + h) / d.frequency_response(w - h)
    numeric = -np.angle(ratio) / (2 * h)
    np.testing.assert_allclose(d.group_delay(w), numeric, rtol=1e-6, atol=1e-9 * d.T)


@pytest.mark.parametrize("d", DESIGNS, ids=lambda d: repr(d))
def test_group_delay_at_zero_is_first_moment(d):
    lo, hi = d.support
    lo, hi = max(lo, d.mu - 12 * d.T) if d.family == "hermite" else lo, hi
    if not math.isfinite(hi):
        hi = (d.mu + 12 * d.T) if d.family == "hermite" else 200 * d.T
    m1 = integrate.quad(lambda t: t * d.kernel(np.array([t]))[0], lo, hi, limit=400)[0]
    assert d.group_delay([0.0])[0] == pytest.approx(m1, rel=1e-9, abs=1e-12)
    # degree of exactness >= 1: the first moment is the estimation delay
    assert d.group_delay([0.0])[0] == pytest.approx(d.delay, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("d", DESIGNS, ids=lambda d: repr(d))
def test_local_slope_is_log_derivative(d):
    w = np.array([0.7, 3.0, 20.0]) / d.T
    f = 1.0 + 1e-6
    amp = lambda x: np.abs(d.frequency_response(x, 1))  # noqa: E731
    numeric = 20 * (np.log10(amp(w * f)) - np.log10(amp(w / f))) / (2 * np.log10(f))
    np.testing.assert_allclose(spectra.local_slope(d, w, n=1), numeric, rtol=1e-5, atol=1e-6)


def test_local_slope_tends_to_stopband_slope():
    d = od.Jacobi(alpha=2, beta=5, N=1, T=1.0)
    assert spectra.local_slope(d, [1e5])[0] == pytest.approx(d.stopband_slope, abs=0.1)
    assert spectra.stopband_slope(d) == -60.0
    assert spectra.stopband_slope(d, n=2) == -20.0
    lag = od.Laguerre(alpha=3.5, N=2, T=1.0)
    assert spectra.local_slope(lag, [1e6])[0] == pytest.approx(-90.0, abs=0.01)
    assert spectra.stopband_slope(od.Hermite(N=0, T=1.0, mu=5.0)) == -math.inf


# ----------------------------------------------------------------------------- step responses

STEP_DESIGNS = [
    od.Jacobi(alpha=2, beta=3, N=0, T=1.0),
    od.Jacobi(alpha=2.5, beta=1.3, N=2, T=2.0),
    od.Jacobi(alpha=3, beta=3, N=1, T=1.0, theta="delay-free"),
    od.Laguerre(alpha=2.5, N=2, T=1.0),
    od.Laguerre(alpha=0.4, N=1, T=0.5, theta="delay-free"),
    od.Hermite(N=2, T=1.0, mu=6.0),
    od.Hermite(N=1, T=0.5, mu=2.0, theta="delay-free"),
]


@pytest.mark.parametrize("d", STEP_DESIGNS, ids=lambda d: repr(d))
def test_step_response_equals_cumulative_quadrature(d):
    hi = d.support[1] if math.isfinite(d.support[1]) else None
    if hi is None:
        hi = (d.mu + 8 * d.T) if d.family == "hermite" else 40 * d.T
    t = np.linspace(-0.1 * hi, 1.1 * hi, 23)
    got = d.step_response(t)
    g = lambda s: d.kernel(np.array([s]))[0]  # noqa: E731
    ref = np.array(
        [
            integrate.quad(g, 0.0, min(ti, hi), limit=400, epsabs=1e-13)[0] if ti > 0 else 0.0
            for ti in t
        ]
    )
    np.testing.assert_allclose(got, ref, atol=2e-10)


def test_step_response_limits():
    d = od.Jacobi(alpha=2.5, beta=1.3, N=2, T=2.0)
    assert d.step_response([-1.0, 0.0, 2.0, 5.0]).tolist() == [0.0, 0.0, 1.0, 1.0]
    lag = od.Laguerre(alpha=2, N=1, T=1e-3)
    assert lag.step_response([1.0])[0] == pytest.approx(1.0, abs=1e-12)


# ----------------------------------------------------------------------------- low-pass


def test_jacobi_asymptote_and_envelopes_bracket_spectrum():
    d = od.Jacobi(alpha=3, beta=5, N=1, T=1.0)
    w = np.geomspace(50 * d.cutoff, 1e4 * d.cutoff, 30)
    amp = np.abs(d.frequency_response(w))
    lo, up = spectra.envelopes(d, w)
    assert np.all(lo <= amp * (1 + 1e-2)) and np.all(amp <= up * (1 + 1e-2))
    np.testing.assert_allclose(spectra.asymptote(d, w), amp, rtol=0.05)
    # (3.7) equals the asymptote above the cutoff, 1 below; it is (wc / w)^mu
    np.testing.assert_allclose(
        spectra.lowpass_approximation(d, w), spectra.asymptote(d, w), rtol=1e-12
    )
    assert spectra.lowpass_approximation(d, [0.5 * d.cutoff])[0] == 1.0
    assert spectra.asymptote(d, [d.cutoff])[0] == pytest.approx(1.0, rel=1e-12)


def test_symmetric_jacobi_envelopes_touch_the_oscillation():
    d = od.Jacobi(alpha=2, beta=2, N=1, T=1.0)
    w = np.linspace(2000, 2200, 4001)
    amp = np.abs(d.frequency_response(w))
    lo, up = spectra.envelopes(d, w)
    assert np.all(amp <= up * (1 + 1e-2))
    assert amp.max() == pytest.approx(up.max(), rel=2e-2)


def test_laguerre_lowpass_approximation_3_2():
    d = od.Laguerre(alpha=4, N=1, T=1.0)
    w = np.geomspace(100 * d.cutoff, 1e5 * d.cutoff, 10)
    np.testing.assert_allclose(
        spectra.lowpass_approximation(d, w), np.abs(d.frequency_response(w)), rtol=0.05
    )
    np.testing.assert_allclose(spectra.lowpass_approximation(d, w), (d.cutoff / w) ** 5, rtol=1e-12)
    assert spectra.lowpass_approximation(d, [0.1], n=1)[0] == pytest.approx(0.1)


def test_attenuation_relative_to_cutoff():
    d = od.Jacobi.from_cutoff(500.0, alpha=35, beta=36, N=0)
    assert d.attenuation(500.0) == pytest.approx(1.0)
    wN = math.pi / 5e-3
    direct = abs(d.frequency_response([wN])[0]) / abs(d.frequency_response([500.0])[0])
    assert d.attenuation(wN) == pytest.approx(direct, rel=1e-12)
    assert d.attenuation(wN, n=1, db=True) == pytest.approx(
        20 * math.log10(direct * wN / 500), rel=1e-12
    )


def test_hermite_has_no_power_law_asymptote():
    h = od.Hermite(N=1, T=1.0, mu=5.0)
    with pytest.raises(ValueError, match="Gaussian"):
        spectra.lowpass_approximation(h, [1.0])
    with pytest.raises(ValueError, match="Jacobi"):
        spectra.envelopes(h, [1.0])


# ----------------------------------------------------------------------------- spectral zeros


def test_bessel_zeros_integer_and_half_integer_orders():
    np.testing.assert_allclose(spectra.bessel_zeros(3, 4), special.jn_zeros(3, 4))
    np.testing.assert_allclose(spectra.bessel_zeros(2.0, 3), special.jn_zeros(2, 3))
    # half-integer order: J_{l+1/2}(x) ~ spherical j_l(x)
    z = spectra.bessel_zeros(5.5, 3)
    assert np.all(np.abs(special.spherical_jn(5, z)) < 1e-14)
    assert np.all(np.diff(z) > 3.0)
    z = spectra.bessel_zeros(0.3, 2)
    assert np.all(np.abs(special.jv(0.3, z)) < 1e-14)
    with pytest.raises(ValueError, match="nu"):
        spectra.bessel_zeros(-1.5, 2)
    with pytest.raises(ValueError, match="k"):
        spectra.bessel_zeros(1.5, 0)


@pytest.mark.thesis
def test_with_spectral_zero_section_4_1_2():
    d = od.Jacobi.with_spectral_zero(946.1, k=2, alpha=5)
    assert (d.alpha, d.beta, d.N) == (5.0, 5.0, 0)
    assert d.T == pytest.approx(27.4e-3, abs=0.05e-3)  # thesis: T = 27.4 ms
    zeros = d.spectral_zeros(3)
    assert zeros[1] == pytest.approx(946.1, rel=1e-13)
    amp = np.abs(d.frequency_response(zeros))
    assert np.all(amp < 1e-12)
    near = np.abs(d.frequency_response(zeros * 1.05))
    assert np.all(near > 1e-4)


def test_spectral_zero_bad_inputs():
    with pytest.raises(ValueError, match="alpha = beta"):
        od.Jacobi(alpha=3, beta=4, N=0, T=1.0).spectral_zeros()
    with pytest.raises(ValueError, match="alpha = beta"):
        od.Jacobi(alpha=3, beta=3, N=1, T=1.0).spectral_zeros()
    with pytest.raises(ValueError, match="w_zero"):
        od.Jacobi.with_spectral_zero(-1.0)
    with pytest.raises(ValueError, match="k"):
        od.Jacobi.with_spectral_zero(100.0, k=0)


def test_bad_frequencies():
    d = od.Laguerre(alpha=2, N=0, T=1.0)
    with pytest.raises(ValueError, match="finite"):
        d.group_delay([np.nan])
    with pytest.raises(ValueError, match="finite"):
        d.step_response([np.inf])
    with pytest.raises(ValueError, match="must be a Jacobi"):
        spectra.group_delay(object(), [1.0])


def test_phase_of_symmetric_kernel_is_linear():
    d = od.Jacobi(alpha=2, beta=2, N=0, T=1.0)
    w = np.linspace(0, 5, 50)  # before the first zero at 2 j_{2.5,1} ~ 11.5
    np.testing.assert_allclose(d.phase(w), -w / 2, atol=1e-12)


def test_with_spectral_zero_on_the_sample_grid():
    """ts rounds the window to whole samples (no WindowRoundingWarning downstream); the realised
    zero moves by less than half a sample's share of the window."""
    import warnings

    exact = od.Jacobi.with_spectral_zero(946.1, k=2, alpha=5)
    d = od.Jacobi.with_spectral_zero(946.1, k=2, alpha=5, ts=1e-4)
    assert round(d.T / 1e-4) == 274 and d.T == 274 * 1e-4
    z = float(d.spectral_zeros(2)[-1])
    assert z == pytest.approx(946.1 * exact.T / d.T, rel=1e-12)
    assert abs(z - 946.1) / 946.1 < 0.5 / 274
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        d.to_recursive(1e-4, order=3)
