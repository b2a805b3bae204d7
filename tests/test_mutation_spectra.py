"""Tests for the mutation holes of ``orthodiff.spectra``'s module-level functions (issue 15).

The mutants are classified in docs/mutation/spectra.md; each test names the mutants it kills.
The facts asserted come from sources independent of the library:

* the Laguerre design with ``N = 0`` has the gamma kernel
  ``g(t) = t^a exp(-t / T) / (Gamma(a + 1) T^(a + 1))``, whose transform is
  ``G(w) = (1 + i w T)^-(a + 1)`` (checked here against ``scipy.integrate.quad`` of the kernel),
  its step response ``1 - (1 + t / T) exp(-t / T)`` for ``a = 1``, its asymptote
  ``(w T)^-(a + 1)`` and cutoff ``1 / T``;
* the Jacobi design with ``alpha = beta = a``, ``N = 0`` has the kernel proportional to
  ``(t (T - t))^a`` on ``[0, T]``, whose spectrum vanishes at ``2 j_{a + 1/2, k} / T``
  (Bessel zeros from scipy ``jn_zeros`` and ``mpmath.besseljzero``; the zero itself checked by
  quadrature of the kernel);
* numpy's definitions of ``abs``, ``angle`` and ``unwrap``, the dB definition ``20 log10``, and
  the documented messages, written out in full.
"""

from __future__ import annotations

import math
import re
import warnings

import needs
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import integrate, special

import orthodiff as od
from orthodiff import spectra

mp = needs.module("mpmath")

alphas = st.floats(min_value=0.0, max_value=4.0)
alphas_n2 = st.floats(min_value=1.5, max_value=4.0)  # order n <= 2 needs alpha > n - 1
windows = st.floats(min_value=1e-3, max_value=10.0)


def gamma_G(alpha, T, w):
    """Transform of the gamma kernel (Laguerre, N = 0): ``(1 + i w T)^-(alpha + 1)``."""
    return (1 + 1j * np.asarray(w, dtype=float) * T) ** (-(alpha + 1))


def test_gamma_kernel_transform_by_quadrature():
    """The oracle itself: quad of the gamma kernel against cos and sin gives gamma_G."""
    alpha, T = 1.5, 0.2
    norm = math.gamma(alpha + 1) * T ** (alpha + 1)

    def g(t):
        return t**alpha * math.exp(-t / T) / norm

    for w in (3.0, 7.0, 40.0):
        re_ = integrate.quad(g, 0, np.inf, weight="cos", wvar=w)[0]
        im_ = -integrate.quad(g, 0, np.inf, weight="sin", wvar=w)[0]
        assert complex(re_, im_) == pytest.approx(complex(gamma_G(alpha, T, w)), abs=1e-9)


def _grid(T):
    return np.geomspace(1e-2 / T, 1e3 / T, 41)


# ------------------------------------------------------------ frequency_response, amplitude


@given(alpha=alphas_n2, T=windows)
def test_frequency_response_defaults_to_order_zero(alpha, T):
    """frequency_response 1 (default n = 1)."""
    d = od.Laguerre(alpha=alpha, N=0, T=T)
    w = _grid(T)
    G = gamma_G(alpha, T, w)
    np.testing.assert_allclose(spectra.frequency_response(d, w), G, rtol=1e-10, atol=1e-300)
    np.testing.assert_allclose(spectra.frequency_response(d, w, 2), (1j * w) ** 2 * G,
                               rtol=1e-10, atol=1e-300)


@given(alpha=alphas_n2, T=windows)
def test_amplitude_defaults_order_zero_linear(alpha, T):
    """amplitude 1 (n = 1), 2 (db = True), 3 (_family(None)), 4-9 (arguments dropped or None)."""
    d = od.Laguerre(alpha=alpha, N=0, T=T)
    w = _grid(T)
    amp = np.abs(gamma_G(alpha, T, w))
    np.testing.assert_allclose(spectra.amplitude(d, w), amp, rtol=1e-10)
    np.testing.assert_allclose(spectra.amplitude(d, w, 1), w * amp, rtol=1e-10)
    np.testing.assert_allclose(spectra.amplitude(d, w, 1, True), 20 * np.log10(w * amp),
                               rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(spectra.amplitude(d, w, db=True), 20 * np.log10(amp),
                               rtol=1e-10, atol=1e-9)


# --------------------------------------------------------------------------------- phase


def test_phase_defaults_order_zero_unwrapped():
    """phase 1 (n = 1), 2 (unwrap = False), 6 and 9 (unwrap None or dropped).

    Four poles at ``-1 / T``: the phase ``-4 atan(w T)`` falls past ``-pi`` (towards
    ``-2 pi``), so the unwrapped and the wrapped (numpy ``angle``) phases differ there."""
    T = 0.05
    d = od.Laguerre(alpha=3, N=0, T=T)
    w = np.linspace(0.0, 60.0 / T, 4001)  # steps of 0.015 / T: well below pi / (4 T)
    exact = -4 * np.arctan(w * T)
    assert exact[-1] < -1.9 * math.pi
    np.testing.assert_allclose(spectra.phase(d, w), exact, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(spectra.phase(d, w, unwrap=False),
                               np.angle(gamma_G(3, T, w)), rtol=1e-10, atol=1e-10)
    wp = w[1:]
    np.testing.assert_allclose(spectra.phase(d, wp, 1), exact[1:] + math.pi / 2,
                               rtol=1e-10, atol=1e-10)


# --------------------------------------------------------------------------- attenuation


@given(alpha=alphas_n2, T=windows, ref=st.floats(min_value=0.1, max_value=10.0))
def test_attenuation_defaults_and_reference(alpha, T, ref):
    """attenuation 1 (n = 1), 2 (db = True), 7 and 11 (reference None or dropped).

    Default reference: the cutoff ``w_c = 1 / T`` of the Laguerre design (its asymptote
    ``(w T)^-(alpha + 1)`` is 1 there)."""
    d = od.Laguerre(alpha=alpha, N=0, T=T)
    w = _grid(T)
    amp = np.abs(gamma_G(alpha, T, w))
    wc, wr = 1.0 / T, ref / T
    at_c, at_r = abs(gamma_G(alpha, T, wc)), abs(gamma_G(alpha, T, wr))
    np.testing.assert_allclose(spectra.attenuation(d, w), amp / at_c, rtol=1e-9)
    np.testing.assert_allclose(spectra.attenuation(d, w, db=True), 20 * np.log10(amp / at_c),
                               rtol=1e-9, atol=1e-8)
    np.testing.assert_allclose(spectra.attenuation(d, w, reference=wr), amp / at_r, rtol=1e-9)
    np.testing.assert_allclose(spectra.attenuation(d, w, 1, False, wr),
                               w * amp / (wr * at_r), rtol=1e-9)
    scalar = spectra.attenuation(d, 3.0 / T)
    assert np.ndim(scalar) == 0
    assert float(scalar) == pytest.approx(abs(gamma_G(alpha, T, 3.0 / T)) / at_c, rel=1e-9)


# ------------------------------------------------------------------------- step_response


@given(T=windows)
def test_step_response_of_the_gamma_kernel(T):
    """step_response 1 (_family(None)), 2 (t None): h(t) = 1 - (1 + t / T) exp(-t / T)."""
    d = od.Laguerre(alpha=1, N=0, T=T)
    x = np.array([-1.0, 0.0, 0.1, 0.5, 1.0, 2.0, 5.0, 20.0])
    expected = np.where(x < 0, 0.0, 1 - (1 + x) * np.exp(-x))
    np.testing.assert_allclose(spectra.step_response(d, x * T), expected, rtol=1e-10,
                               atol=1e-14)


# ------------------------------------------------------------------------ spectral zeros


def _jacobi_G_by_quad(a, T, w):
    """|G(w)| of the kernel proportional to (t (T - t))^a on [0, T], by quadrature (symmetric
    about T / 2, so G = exp(-i w T / 2) times a real integral)."""
    def kern(t):
        return (t * (T - t)) ** a

    num = integrate.quad(lambda t: kern(t) * math.cos(w * (t - T / 2)), 0, T, limit=400)[0]
    return abs(num) / integrate.quad(kern, 0, T)[0]


def test_spectral_zeros_are_bessel_zeros():
    """spectral_zeros 1 (k = 4), 3 (== "jacobi"), 4, 5 (family misspelt), 10 (k None):
    alpha = beta = 1/2 gives J_1, whose zeros scipy tabulates."""
    T = 0.3
    d = od.Jacobi(alpha=0.5, beta=0.5, N=0, T=T)
    expected = 2 * special.jn_zeros(1, 4) / T
    z = spectra.spectral_zeros(d)
    assert z.shape == (3,)
    np.testing.assert_allclose(z, expected[:3], rtol=1e-12)
    np.testing.assert_allclose(spectra.spectral_zeros(d, 4), expected, rtol=1e-12)
    np.testing.assert_allclose(spectra.spectral_zeros(d, k=1), expected[:1], rtol=1e-12)
    for wz in expected:  # and |G| really vanishes there (against 1 at w = 0)
        assert _jacobi_G_by_quad(0.5, T, wz) < 1e-9
    d0 = od.Jacobi(alpha=0, beta=0, N=0, T=2.0)  # the sinc: zeros at 2 pi k / T
    np.testing.assert_allclose(spectra.spectral_zeros(d0), np.pi * np.arange(1, 4), rtol=1e-12)


@pytest.mark.parametrize("d", [od.Laguerre(alpha=2, N=0, T=1.0),
                               od.Hermite(N=0, T=1.0, mu=5.0)])
def test_spectral_zeros_refuses_other_families_with_the_full_message(d):
    """spectral_zeros 6 (message None), 7, 8, 9 (message altered)."""
    msg = (f"{d!r}: spectral zeros exist in closed form for Jacobi differentiators with "
           "alpha = beta and N = 0 only (section 3.1.3)")
    with pytest.raises(ValueError, match="^" + re.escape(msg) + "$"):
        spectra.spectral_zeros(d)


def test_spectral_zeros_refuses_a_non_design():
    """spectral_zeros 2 (_family(None)) is killed by the values above; a non-design is
    refused by the family check before the Jacobi test."""
    d = object()
    with pytest.raises(ValueError, match="^" + re.escape(
            f"d={d!r} must be a Jacobi, Laguerre or Hermite differentiator") + "$"):
        spectra.spectral_zeros(d)


def test_window_for_spectral_zero_defaults_k2_alpha5():
    """window_for_spectral_zero 1 (k = 3), 2 (alpha = 6), 3-8 (arguments None or dropped):
    T = 2 j_{alpha + 1/2, k} / w_zero with mpmath's Bessel zeros."""
    w0 = 946.1
    T = spectra.window_for_spectral_zero(w0)
    assert T == pytest.approx(2 * float(mp.besseljzero(5.5, 2)) / w0, rel=1e-12)
    assert T * 1e3 == pytest.approx(27.41, abs=0.005)  # section 4.1.2
    assert _jacobi_G_by_quad(5.0, T, w0) < 1e-9  # the design's second zero is at w0
    T1 = spectra.window_for_spectral_zero(300.0, 1, 2.0)
    assert T1 == pytest.approx(2 * float(mp.besseljzero(2.5, 1)) / 300.0, rel=1e-12)
    T3 = spectra.window_for_spectral_zero(50.0, k=3)
    assert T3 == pytest.approx(2 * float(mp.besseljzero(5.5, 3)) / 50.0, rel=1e-12)
    Ta = spectra.window_for_spectral_zero(50.0, alpha=0.5)
    assert Ta == pytest.approx(2 * special.jn_zeros(1, 2)[1] / 50.0, rel=1e-12)


# ------------------------------------------------------------ asymptote, low-pass, _freqs


@given(alpha=alphas, T=windows)
def test_asymptote_is_the_power_law_of_the_gamma_kernel(alpha, T):
    """asymptote 16 ((w / T)^mu): the asymptote is (w T)^-(alpha + 1), 1 at w = 1 / T, and
    |G| approaches it far above the cutoff."""
    d = od.Laguerre(alpha=alpha, N=0, T=T)
    w = np.geomspace(0.1 / T, 1e4 / T, 13)
    np.testing.assert_allclose(spectra.asymptote(d, w), (w * T) ** -(alpha + 1), rtol=1e-10)
    np.testing.assert_allclose(spectra.asymptote(d, w, 1), w * (w * T) ** -(alpha + 1),
                               rtol=1e-10)
    far = np.array([1e6 / T])
    assert spectra.asymptote(d, far)[0] == pytest.approx(abs(gamma_G(alpha, T, far[0])),
                                                         rel=1e-6)


def test_asymptote_at_zero_frequency_is_inf_without_a_warning():
    """asymptote 9 (errstate divide=None): the documented ``inf`` at ``w = 0`` comes without
    a RuntimeWarning (division by zero)."""
    d = od.Laguerre(alpha=2, N=0, T=0.5)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert spectra.asymptote(d, [0.0])[0] == math.inf


@given(alpha=alphas, T=st.floats(min_value=1.5, max_value=100.0))
def test_lowpass_approximation_below_one_rad_per_second(alpha, T):
    """lowpass_approximation 32 (w > 1 in the guard): a cutoff 1 / T below 1 rad/s, the stop
    band between w_c and 1 rad/s is (w_c / w)^mu, mu = alpha + 1 (3.2)."""
    d = od.Laguerre(alpha=alpha, N=0, T=T)
    wc = 1.0 / T
    w = np.array([0.0, 0.5 * wc, wc, 1.2 * wc, 0.5 * (wc + 1.0), 0.99, 1.0, 3.0])
    expected = np.where(w <= wc, 1.0, (wc / np.where(w > 0, w, 1.0)) ** (alpha + 1))
    np.testing.assert_allclose(spectra.lowpass_approximation(d, w), expected, rtol=1e-12)
    np.testing.assert_allclose(spectra.lowpass_approximation(d, w, 1), w * expected,
                               rtol=1e-12)
    np.testing.assert_allclose(spectra.lowpass_approximation(d, -w), expected, rtol=1e-12)


@pytest.mark.parametrize("func", [spectra.asymptote, spectra.lowpass_approximation])
def test_frequencies_are_checked_with_the_full_messages(func):
    """_freqs 2, 6, 7 (the name given to as_float_array), 11, 12, 13 (the message)."""
    d = od.Laguerre(alpha=2, N=0, T=1.0)
    with pytest.raises(ValueError, match=r"^w must be an array of real numbers \(.+\)$"):
        func(d, ["not a number"])
    for bad in ([1.0, math.inf], [math.nan], [-math.inf]):
        with pytest.raises(ValueError, match="^" + re.escape(
                "w must contain finite frequencies only (rad/s)") + "$"):
            func(d, bad)


@pytest.mark.parametrize("T", [0.5, 2.0])
def test_asymptote_of_a_derivative_at_zero_frequency_is_its_limit(T):
    """Bug found by the mutation run (asymptote 9's neighbourhood): ``w^n q / (w T)^mu`` at
    ``w = 0`` is the limit ``q w^(n - mu) / T^mu``: ``inf`` for ``n < mu`` (as documented),
    ``q / T^mu`` for ``n = mu``, not ``0 / 0 = nan`` with an "invalid value" RuntimeWarning.
    Laguerre, N = 0: q = 1, mu = alpha + 1."""
    d = od.Laguerre(alpha=2, N=0, T=T)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert spectra.asymptote(d, [0.0], 1)[0] == math.inf
        assert spectra.asymptote(d, [0.0], 2)[0] == math.inf
        assert spectra.asymptote(d, [0.0], 3)[0] == pytest.approx(T**-3, rel=1e-14)
        w = np.array([0.0, 1e-300, 1.0 / T, 10.0 / T])
        np.testing.assert_allclose(spectra.asymptote(d, w, 3), np.full(4, T**-3), rtol=1e-14)


# ------------------------------------------------------------------ group delay, envelopes


@given(alpha=alphas, T=windows)
def test_group_delay_of_the_gamma_kernel(alpha, T):
    """group_delay 1 (_family(None)), 2 (w None): arg G = -(alpha + 1) atan(w T), so the
    group delay is (alpha + 1) T / (1 + (w T)^2); at w = 0 the kernel's mean (alpha + 1) T."""
    d = od.Laguerre(alpha=alpha, N=0, T=T)
    w = np.concatenate([[0.0], _grid(T)])
    np.testing.assert_allclose(spectra.group_delay(d, w), (alpha + 1) * T / (1 + (w * T) ** 2),
                               rtol=1e-9)


def _symmetric_jacobi_amplitude(a, T, w):
    """|G| of the kernel proportional to (t (T - t))^a on [0, T] (Jacobi alpha = beta = a,
    N = 0): Gamma(a + 3/2) (x / 2)^-(a + 1/2) |J_{a + 1/2}(x)| with x = w T / 2 (a sinc for
    a = 0)."""
    x = np.asarray(w, dtype=float) * T / 2
    return math.gamma(a + 1.5) * (x / 2) ** -(a + 0.5) * np.abs(special.jv(a + 0.5, x))


@pytest.mark.parametrize("n", [1, 2])
def test_envelopes_of_a_derivative_bracket_and_touch_it(n):
    """envelopes 14 (n dropped: the envelopes of |G| instead of |(i w)^n G|): the envelopes
    of order n bracket w^n |G| and the upper one touches its oscillation."""
    a, T = 2.0, 0.5
    d = od.Jacobi(alpha=a, beta=a, N=0, T=T)
    assert _symmetric_jacobi_amplitude(a, T, 37.0) == pytest.approx(
        _jacobi_G_by_quad(a, T, 37.0), rel=1e-9)  # the closed form, by quadrature
    w = np.linspace(4000.0, 4400.0, 2001)  # about 64 half-periods of J (period 4 pi / T)
    amp = w**n * _symmetric_jacobi_amplitude(a, T, w)
    lo, up = spectra.envelopes(d, w, n)
    assert np.all(lo <= amp * (1 + 1e-2)) and np.all(amp <= up * (1 + 1e-2))
    assert amp.max() == pytest.approx(up.max(), rel=1e-2)
