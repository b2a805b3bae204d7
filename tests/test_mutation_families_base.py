"""Tests for the holes the mutation run of ``families/base.py`` found (issue 15).

Each test states a fact of the documented behaviour of :class:`orthodiff.Differentiator`
against an independent source: closed forms of simple kernels and spectra (Laguerre
``alpha = 1, N = 0``: ``g = t e^{-t/T} / T^2``, ``G = 1 / (1 + i w T)^2``; Jacobi
``alpha = beta = 0, N = 0``: the uniform density on ``[0, T]``, and for any exponents the
Beta density of ``scipy.stats``), ``scipy.integrate.quad``, the zeros of
``L_2^(3)`` in closed form, the JSON layout documented in :meth:`Differentiator.to_dict`, and
the full error and warning messages.
"""

from __future__ import annotations

import json
import math
import re
import warnings

import numpy as np
import pytest
from scipy import integrate, special, stats

import orthodiff as od
from orthodiff._format import FORMAT_VERSION
from orthodiff.discrete import irregular
from orthodiff.families.base import truncation_lags

FAMILIES = [
    od.Jacobi(alpha=2, beta=3, N=1, T=1e-2),
    od.Laguerre(alpha=2, N=1, T=1e-3),
    od.Hermite(N=1, T=1e-3, mu=5e-3),
]


def _laguerre1(T=1.0):
    """Laguerre alpha = 1, N = 0: g(t) = t exp(-t/T) / T^2, G(w) = 1 / (1 + i w T)^2."""
    return od.Laguerre(alpha=1, N=0, T=T)


def _full(text):
    return "^" + re.escape(text) + "$"


# ---------------------------------------------------------------------- fir_window, discretize
@pytest.mark.parametrize("d", FAMILIES, ids=lambda d: d.family)
def test_fir_window_argument_messages(d):
    with pytest.raises(ValueError, match=_full("ts=0.0 must be > 0")):
        d.fir_window(0.0, order=0)
    with pytest.raises(ValueError, match=_full("tol=-1.0 must be > 0")):
        d.fir_window(1e-4, order=0, tol=-1.0)
    # tol must be < 0.5: the bound itself and a value between 0.5 and 1 are refused
    for tol in (0.5, 0.7):
        with pytest.raises(ValueError, match=_full(f"tol={tol!r} must be < 0.5")):
            d.fir_window(1e-4, order=0, tol=tol)


@pytest.mark.parametrize("where", ["fir_window", "discretize"])
def test_omitted_order_warning_names_the_method(where):
    d = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2)
    text = (f"{where}(): pass order= explicitly: order=0 is the smoother, order=1 the first "
            "derivative; the default will be removed")
    with pytest.warns(DeprecationWarning, match=_full(text)):
        getattr(d, where)(1e-3)


def test_window_rounding_warning_text():
    # 10.3 samples of 1 ms: rounded to 10 samples, T = 0.01
    d = od.Jacobi(alpha=2, beta=2, N=0, T=1.03e-2)
    text = ("T=0.0103 is not a whole number of samples of ts=0.001; the window was rounded "
            "to T=0.01 (10 samples). Pass ts to from_cutoff (or a T that is a multiple of ts) "
            "to design on the sample grid.")
    with pytest.warns(od.WindowRoundingWarning, match=_full(text)) as caught:
        realised, cells = d.fir_window(1e-3, order=0)
    assert len(caught) == 1
    assert cells == 10 and math.isclose(realised.T, 0.01, rel_tol=1e-12)


def test_whole_window_does_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        realised, cells = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).fir_window(1e-3, order=0)
    assert cells == 10


# ---------------------------------------------------------------------- kernel and its order
def test_degree_of_exactness_default_is_the_smoother():
    # Jacobi(2, 2), N = 1, min-delay: the smoother reproduces (-t)^k at the delay for k <= 2
    # (a quadrature fact), not for k = 3; the default n is 0.
    d = od.Jacobi(alpha=2, beta=2, N=1, T=1.0)

    def err(k):
        est = integrate.quad(lambda t: d.kernel(t) * (-t) ** k, 0.0, d.T)[0]
        return abs(est - (-d.delay) ** k)

    assert max(err(k) for k in range(3)) < 1e-12
    assert err(3) > 1e-4
    assert d.degree_of_exactness() == 2


def test_kernel_derivative_default_order_is_the_kernel():
    # Hermite N = 0: g(t) = exp(-((mu - t) / T)^2) / (sqrt(pi) T)
    d = od.Hermite(N=0, T=2e-3, mu=5e-3)
    t = np.linspace(-2e-3, 12e-3, 29)
    ref = np.exp(-(((d.mu - t) / d.T) ** 2)) / (math.sqrt(math.pi) * d.T)
    np.testing.assert_allclose(d.kernel_derivative(t), ref, rtol=1e-12, atol=0)


def test_kernel_term_with_unit_coefficient_is_kept():
    # For these exponents ||P_0||^2 = 2^(a+b+1) B(a+1, b+1) rounds to 1, so the coefficient of
    # the m = 0 term is exactly 1.0. The N = 0 kernel is the Beta(a+1, b+1) density in t / T
    # (u = 1 - 2 t / T, weight (1-u)^a (1+u)^b).
    a, b = 3.731990572030515, 2.5
    d = od.Jacobi(alpha=a, beta=b, N=0, T=2.0)
    t = np.linspace(0.05, 1.95, 20)
    np.testing.assert_allclose(d.kernel(t), stats.beta.pdf(t / 2.0, a + 1, b + 1) / 2.0,
                               rtol=1e-10)


@pytest.mark.parametrize("d", FAMILIES, ids=lambda d: d.family)
def test_array_argument_messages(d):
    bad = "could not convert string to float: 'abc'"
    with pytest.raises(ValueError, match=_full(f"t must be an array of real numbers ({bad})")):
        d.kernel_derivative("abc", 0)
    with pytest.raises(ValueError, match=_full(f"t must be an array of real numbers ({bad})")):
        d.step_response("abc")
    with pytest.raises(ValueError, match=_full(f"t must be an array of real numbers ({bad})")):
        d.kernel_primitive("abc")
    with pytest.raises(ValueError, match=_full(f"w must be an array of real numbers ({bad})")):
        d.frequency_response("abc")
    with pytest.raises(ValueError, match=_full("t must contain finite times only (seconds)")):
        d.step_response([0.0, np.inf])
    with pytest.raises(ValueError, match=_full("t must contain finite lags only (seconds)")):
        d.kernel_primitive([np.nan])
    with pytest.raises(ValueError,
                       match=_full("w must contain finite frequencies only (rad/s)")):
        d.group_delay([1.0, -np.inf])


# ---------------------------------------------------------------------- primitives
def test_kernel_primitive_default_is_the_step_response():
    # Laguerre alpha = 1, N = 0: G_1(t) = 1 - (1 + t/T) exp(-t/T)
    d = _laguerre1(T=2.0)
    t = np.array([0.0, 0.5, 2.0, 7.0])
    ref = 1.0 - (1.0 + t / d.T) * np.exp(-t / d.T)
    np.testing.assert_allclose(d.kernel_primitive(t), ref, rtol=1e-13, atol=1e-16)


def test_primitives_vanish_before_lag_zero():
    # A Hermite kernel with mass at negative lags: the primitives count from lag 0 only,
    # G_k(t) = 0 for t < 0, and G_1(t) = int_0^t g for t > 0 (quadrature).
    d = od.Hermite(N=0, T=1.0, mu=0.5)
    neg = np.array([-2.0, -0.5, -1e-9])
    for k in (1, 2):
        np.testing.assert_array_equal(d.kernel_primitive(neg, k=k), 0.0)
    np.testing.assert_array_equal(d.step_response(neg), 0.0)
    ref = integrate.quad(d.kernel, 0.0, 1.5)[0]
    assert float(d.kernel_primitive([1.5], k=1)[0]) == pytest.approx(ref, rel=1e-12)


# ---------------------------------------------------------------------- spectra
def test_amplitude_closed_form():
    d = _laguerre1(T=1e-3)
    w = np.array([0.0, 300.0, 1e3, 5e4])
    x = w * d.T
    np.testing.assert_allclose(d.amplitude(w), 1.0 / (1.0 + x**2), rtol=1e-13)
    np.testing.assert_allclose(d.amplitude(w, n=1), w / (1.0 + x**2), rtol=1e-13)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning for the zero at w = 0
        db = d.amplitude(w, n=1, db=True)
    assert db[0] == -np.inf
    np.testing.assert_allclose(db[1:], 20 * np.log10(w[1:] / (1.0 + x[1:] ** 2)), rtol=1e-13)


def test_phase_unwrapped_by_default_and_derivative_quarter_turn():
    # Laguerre alpha = 2, N = 0: G = 1 / (1 + i w)^3, arg G = -3 arctan(w), which passes -pi
    # at w = tan(pi / 3)
    d = od.Laguerre(alpha=2, N=0, T=1.0)
    w = np.linspace(0.01, 20.0, 400)
    np.testing.assert_allclose(d.phase(w), -3.0 * np.arctan(w), rtol=0, atol=1e-12)
    np.testing.assert_allclose(d.phase(w, n=1), np.pi / 2 - 3.0 * np.arctan(w),
                               rtol=0, atol=1e-12)
    wrapped = np.angle(np.exp(-3j * np.arctan(w)))
    np.testing.assert_allclose(d.phase(w, unwrap=False), wrapped, rtol=0, atol=1e-12)
    assert np.min(d.phase(w, unwrap=False)) > -np.pi - 1e-12


def test_local_slope_default_order_is_the_smoother():
    # |G| = 1 / (1 + w^2): d ln|G| / d ln w = -2 w^2 / (1 + w^2), -1 at w = 1
    d = _laguerre1(T=1.0)
    assert float(d.local_slope([1.0])[0]) == pytest.approx(-20.0, rel=1e-12)


@pytest.mark.parametrize("d", [od.Laguerre(alpha=1, N=1, T=1.0), od.Hermite(N=2, T=1.0, mu=5.0)],
                         ids=["laguerre", "hermite"])
def test_spectra_shapes_silent_under_raising_numpy_errors(d):
    # Far in the stop band the closed forms overflow, underflow and divide inf by inf; the
    # documented results (NaN where G vanishes in floating point) come without a
    # FloatingPointError even when numpy is set to raise.
    w = np.array([0.0, 1e3, 1e200, -1e300])
    with np.errstate(all="raise"):
        gd = d.group_delay(w)
        sl = d.local_slope(w)
        sl1 = d.local_slope(w, n=1)
    assert gd[0] == pytest.approx(d.delay, rel=1e-12)  # first moment = delay (DOE >= 1)
    assert sl[0] == 0.0 and sl1[0] == 20.0
    assert gd.shape == sl.shape == w.shape


def test_attenuation_reference_messages_and_scalars():
    d = _laguerre1(T=1.0)  # |G| = 1 / (1 + w^2)
    assert float(d.attenuation(10.0, reference=1.0)) == pytest.approx(2.0 / 101.0, rel=1e-13)
    r = d.attenuation(np.array([2.0, 10.0]), n=1, reference=1.0)
    np.testing.assert_allclose(r, np.array([2.0, 10.0]) * 2.0 / (1 + np.array([4.0, 100.0])),
                               rtol=1e-13)
    with pytest.raises(ValueError, match=_full("reference=-1.0 must be > 0")):
        d.attenuation(10.0, reference=-1.0)
    # a scalar w gives a scalar (not a 0-d array)
    s = d.attenuation(3.0)
    assert not isinstance(s, np.ndarray) and float(s) == pytest.approx(2.0 / 10.0, rel=1e-13)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # -inf dB at the zero of i w G, no RuntimeWarning
        assert d.attenuation(0.0, n=1, db=True) == -np.inf


# ---------------------------------------------------------------------- truncation_lags
def test_truncation_lags_of_the_uniform_kernel():
    # Jacobi(0, 0), N = 0: g = 1/T on [0, T], the distribution function is t / T, exactly
    # linear on any grid; the last cell holds a tenth of the mass.
    d = od.Jacobi(alpha=0, beta=0, N=0, T=1.0)
    for grid in (np.linspace(0.0, 1.0, 11), np.array([0.0, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0])):
        start, end = truncation_lags(d, 0, grid, 0.1)
        assert start == pytest.approx(0.1, rel=1e-12)
        assert end == pytest.approx(0.9, rel=1e-12)


def test_truncation_lags_with_a_singular_kernel_end():
    # Laguerre alpha = -1/2, N = 0: g = (t/T)^(-1/2) e^{-t/T} / (sqrt(pi) T), infinite at lag 0;
    # the distribution function is erf(sqrt(t/T)). The point at the singularity carries no mass.
    T = 1e12
    d = od.Laguerre(alpha=-0.5, N=0, T=T)
    grid = np.concatenate([[0.0], T * np.geomspace(1e-12, 60.0, 20000)])
    _, end = truncation_lags(d, 0, grid, 0.01)
    assert end == pytest.approx(T * special.erfinv(0.99) ** 2, rel=1e-4)


# ---------------------------------------------------------------------- serialisation
def test_to_dict_layout_and_values():
    # Laguerre(3), N = 1: min-delay theta is the smaller zero of L_2^(3)(x) = x^2/2 - 5x + 10,
    # 5 - sqrt(5); q = |L_0 + L_1^(3)(theta)| = sqrt(5), cutoff q^(1/4) / T (3.2b).
    T = 6e-4
    d = od.Laguerre(alpha=3, N=1, T=T)
    out = d.to_dict()
    assert list(out) == ["type", "format_version", "params", "realised"]
    assert out["type"] == "laguerre" and out["format_version"] == FORMAT_VERSION == 1
    assert out["params"] == {"alpha": 3.0, "N": 1, "T": T, "theta": "min-delay"}
    real = out["realised"]
    assert list(real) == ["theta", "theta_mode", "delay", "cutoff"]
    theta = 5.0 - math.sqrt(5.0)
    assert real["theta"] == pytest.approx(theta, rel=1e-12)
    assert real["theta_mode"] == "min-delay"
    assert real["delay"] == pytest.approx(theta * T, rel=1e-12)
    assert real["cutoff"] == pytest.approx(5.0 ** (1 / 8) / T, rel=1e-12)
    assert json.loads(d.to_json()) == json.loads(json.dumps(out))


def test_to_dict_cutoff_null_when_undefined():
    # theta = alpha + 2 = 3 makes L_0 + L_1^(1)(theta) = 1 + (2 - 3) = 0: no cutoff
    d = od.Laguerre(alpha=1, N=1, T=1.0, theta=3.0)
    real = d.to_dict()["realised"]
    assert real["cutoff"] is None and real["theta_mode"] == "custom"
    assert json.loads(d.to_json())["realised"]["cutoff"] is None


def test_to_json_passes_keywords_to_json_dumps():
    d = od.Jacobi(alpha=2, beta=3, N=1, T=1e-2)
    text = d.to_json(indent=2, sort_keys=True)
    assert text.startswith('{\n  "format_version": 1,\n  "params": {\n    "N": 1,')
    assert json.loads(text)["params"] == {"alpha": 2.0, "beta": 3.0, "N": 1, "T": 0.01,
                                          "theta": "min-delay"}


def test_from_json_reads_back():
    s = json.dumps({"type": "jacobi", "format_version": 1,
                    "params": {"alpha": 2.0, "beta": 3.0, "N": 1, "T": 0.01,
                               "theta": "min-delay"}})
    assert od.Differentiator.from_json(s) == od.Jacobi(alpha=2, beta=3, N=1, T=1e-2)
    assert od.Jacobi.from_json(s) == od.Jacobi(alpha=2, beta=3, N=1, T=1e-2)


def _jacobi_dict():
    return od.Jacobi(alpha=2, beta=3, N=1, T=1e-2).to_dict()


def test_from_dict_refusals_name_the_problem():
    d = _jacobi_dict()
    with pytest.raises(ValueError, match=_full("type='jacobi' does not describe a Laguerre")):
        od.Laguerre.from_dict(d)
    no_params = {k: v for k, v in d.items() if k != "params"}
    with pytest.raises(ValueError, match=_full(
            "jacobi dict has no 'params' entry (keys: ['format_version', 'realised', 'type'])")):
        od.Differentiator.from_dict(no_params)
    with pytest.raises(ValueError,
                       match=_full("params=[1, 2] must be a dict of constructor arguments")):
        od.Differentiator.from_dict(dict(d, params=[1, 2]))
    with pytest.raises(ValueError, match=_full(
            "jacobi params: N=1001 must be an integer in [0, 1000]")):
        od.Differentiator.from_dict(dict(d, params=dict(d["params"], N=1001)))
    with pytest.raises(ValueError, match=_full(
            "params={'N': 1, 'T': 0.01, 'alpha': 2.0, 'beta': 3.0, ...} do not fit Jacobi: "
            "Jacobi.__init__() got an unexpected keyword argument 'gamma'")):
        od.Differentiator.from_dict(dict(d, params=dict(d["params"], gamma=1.0)))
    with pytest.raises(ValueError, match=_full(
            "realised=[1, 2] must be a dict (theta, delay, cutoff) or null")):
        od.Differentiator.from_dict(dict(d, realised=[1, 2]))


def test_from_dict_checks_the_realised_values_by_default():
    d = _jacobi_dict()
    stale = dict(d, realised=dict(d["realised"], delay=1.0))
    real_delay = d["realised"]["delay"]
    text = (f"the loaded Jacobi realises delay={real_delay!r}, the stored value is 1.0; the "
            "file was probably written by another version of orthodiff")
    with pytest.warns(od.export.ExportMismatchWarning, match=_full(text)):
        od.Differentiator.from_dict(stale)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert od.Differentiator.from_dict(stale, check=False) == od.Jacobi(
            alpha=2, beta=3, N=1, T=1e-2)
        # no realised entry, or null: nothing to compare
        for doc in (dict(d, realised=None), {k: v for k, v in d.items() if k != "realised"}):
            assert od.Differentiator.from_dict(doc) == od.Jacobi(alpha=2, beta=3, N=1, T=1e-2)


def test_repr_lists_the_constructor_arguments():
    assert repr(od.Jacobi(alpha=2, beta=3, N=1, T=1e-2)) == (
        "Jacobi(alpha=2.0, beta=3.0, N=1, T=0.01, theta='min-delay')")
    assert repr(od.Laguerre(alpha=1, N=1, T=1.0, theta=3.0)) == (
        "Laguerre(alpha=1.0, N=1, T=1.0, theta=3.0)")


# ---------------------------------------------------------------------- estimate
def test_estimate_passes_tol():
    # estimate() is documented as a shorthand for orthodiff.discrete.irregular.estimate; the
    # truncation tol of an infinite kernel changes the window W.
    d = od.Laguerre(alpha=2, N=1, T=2e-3)
    t = np.cumsum(np.random.default_rng(1).uniform(0.6, 1.4, 200)) * 1e-3
    y = np.sin(40 * t)
    r = d.estimate(t, y, order=1, tol=1e-2)
    ref = irregular.estimate(d, t, y, 1, tol=1e-2)
    default = irregular.estimate(d, t, y, 1)
    assert r.window == ref.window != default.window
    np.testing.assert_array_equal(r.values, ref.values)


# ---------------------------------------------------------------------- theta setup
def test_theta_refusals_name_the_problem():
    with pytest.raises(ValueError, match=_full(
            "theta='fast' must be a float or one of ('min-delay', 'delay-free')")):
        od.Jacobi(alpha=2, beta=2, N=1, T=1.0, theta="fast")
    with pytest.raises(ValueError, match=_full("theta=inf must be finite")):
        od.Jacobi(alpha=2, beta=2, N=1, T=1.0, theta=math.inf)
    with pytest.raises(ValueError, match=_full("theta=[1.0] must be a real number")):
        od.Jacobi(alpha=2, beta=2, N=1, T=1.0, theta=[1.0])
    with pytest.raises(ValueError, match=_full(
            "theta='delay-free' is impossible for N=0: a minimal differentiator is always "
            "delayed (Corollary 2.3); use N >= 1 or theta='min-delay'")):
        od.Jacobi(alpha=2, beta=2, N=0, T=1.0, theta="delay-free")
    # N = 0: the evaluation point is the zero of p_1, 0 for Jacobi alpha = beta and Hermite
    for d, theta in ((lambda th: od.Jacobi(alpha=2, beta=2, N=0, T=1.0, theta=th), 0.3),
                     (lambda th: od.Hermite(N=0, T=1.0, mu=5.0, theta=th), 0.5),
                     (lambda th: od.Hermite(N=0, T=1.0, mu=5.0, theta=th), 2e-12)):
        with pytest.raises(ValueError, match=_full(
                f"theta={theta!r} has no effect for N=0: the evaluation point is the zero of "
                "p_1, 0.0 (Corollary 2.3); use theta='min-delay'")):
            d(theta)
    with pytest.raises(ValueError, match=_full(
            "theta=1e+100 gives non-finite kernel coefficients for N=5; choose an evaluation "
            "point nearer the orthogonality interval")):
        od.Hermite(N=5, T=1.0, mu=5.0, theta=1e100)


def test_theta_at_the_zero_of_p1_is_accepted_for_N0():
    # P_1^(a,b)(x) = (a + 1) + (a + b + 2)(x - 1)/2 vanishes at (b - a) / (a + b + 2); H_1 at 0
    d = od.Jacobi(alpha=2, beta=3, N=0, T=1.0, theta=1 / 7)
    assert d.theta == pytest.approx(1 / 7, rel=1e-12) and d.theta_mode == "min-delay"
    h = od.Hermite(N=0, T=1.0, mu=5.0, theta=1e-13)  # within the absolute tolerance 1e-12
    assert h.theta == 0.0 and h.theta_mode == "min-delay"


@pytest.mark.parametrize("order", [0, 1, 2])
def test_hermite_kernel_far_from_its_centre_is_zero_without_warnings(order):
    # B2 of docs/mutation/families_base.md: e^{-u^2} underflows to 0 while H_m(u) overflows,
    # and 0 * inf gave NaN; the limit of a Gaussian times a polynomial is 0
    d = od.Hermite(N=2, T=1.0, mu=5.0)
    t = np.array([-1e200, -1e154, -1e3, 1e3, 1e154, 1e200])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with np.errstate(all="raise"):
            np.testing.assert_array_equal(d.kernel_derivative(t, order), np.zeros(t.size))
    # and close in, the values are still the Gaussian times H_{N+order} terms (finite, nonzero)
    assert np.all(np.isfinite(d.kernel_derivative(np.array([4.0, 5.0, 6.0]), order)))


@pytest.mark.parametrize("alpha, beta, N, theta, n", [
    (-0.5, -0.5, 1, None, 0),      # the example of B1: both ends, mixed-sign terms
    (-0.7, 0.3, 2, None, 0),
    (0.5, 0.25, 2, None, 1),       # g' singular at both ends (alpha, beta < 1)
    (1.5, 1.2, 2, 0.3, 2),         # custom theta, second derivative
    (-0.25, 2.0, 1, -0.4, 0),
])
def test_jacobi_kernel_at_a_singular_window_end_is_the_signed_infinity(alpha, beta, N, theta,
                                                                       n):
    # B1 of docs/mutation/families_base.md: at an end where alpha - n (or beta - n) < 0 the
    # terms c_m w_d are infinities of mixed signs and their sum was NaN; the kernel is
    # (1 -+ u)^(negative) times a polynomial there, so the limit is the infinity of the sign
    # the kernel has just inside the window (evaluated at 1e-9 T and 1e-6 T from the end)
    kw = {} if theta is None else {"theta": theta}
    d = od.Jacobi(alpha=alpha, beta=beta, N=N, T=1.0, **kw)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ends = d.kernel_derivative(np.array([0.0, d.T]), n)
        inside = d.kernel_derivative(np.array([[1e-9, 1e-6], [d.T - 1e-9, d.T - 1e-6]]), n)
    for end, (a, b), expo in zip(ends, inside, (alpha - n, beta - n)):
        if expo < 0:
            assert np.sign(a) == np.sign(b) != 0
            assert end == math.copysign(math.inf, a)
        else:
            assert math.isfinite(end)
