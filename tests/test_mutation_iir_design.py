"""Mutation-testing holes of the design half of ``discrete/iir.py`` (issue 15).

Each test asserts a fact against an independent source: the Laguerre transfer function in its
closed form (2.59) evaluated with mpmath, the exact substitution of each discretisation
(bilinear ``s = K (1 - x)/(1 + x)``, Euler ``s = (z - 1)/ts``, backward ``s = (1 - x)/ts``),
:func:`scipy.signal.cont2discrete` of a state space built from the closed form, the zero-input
response of the filter, :func:`scipy.signal.freqz`, or the documented message and threshold.
The survivors and their classification: ``docs/mutation/iir_design.md``.
"""

import math
import re
import warnings

import mpmath as mp
import numpy as np
import pytest
from numpy.polynomial import Polynomial
from scipy import signal

import orthodiff as od
from orthodiff.discrete.iir import (
    AliasingWarning,
    IIRFilter,
    UnstableIIRWarning,
    design_iir,
    error_norm_quadrature,
    laguerre_h,
    laguerre_numerator,
    laguerre_tf,
    method_delay,
)


def hc(d, order, s):
    """``s^order G(s)``, ``G(s) = sum_m L_m^(alpha)(theta) (sT)^m / (1 + sT)^(m+alpha+1)``
    (the thesis' (2.59), not the ``h_m`` form the library uses), in 40 digits."""
    with mp.workdps(40):
        s = mp.mpc(complex(s))
        sT = s * mp.mpf(d.T)
        g = mp.fsum(mp.laguerre(m, d.alpha, d.theta) * sT**m / (1 + sT) ** (m + d.alpha + 1)
                    for m in range(d.N + 1))
        return complex(s**order * g)


def assert_substitution(f, d, order, s_of_z, ws, rtol):
    """The discrete response at ``w`` is the continuous one at ``s_of_z(exp(i w ts))``."""
    h = f.frequency_response(np.asarray(ws, dtype=float))
    ref = np.array([hc(d, order, s_of_z(np.exp(1j * w * f.ts))) for w in ws])
    np.testing.assert_allclose(h, ref, rtol=rtol, atol=0)


def bilinear_s(ts, prewarp=None):
    K = 2.0 / ts if prewarp is None else prewarp / math.tan(prewarp * ts / 2)
    return lambda z: K * (z - 1) / (z + 1)


def quiet_design(d, ts, order, method="bilinear", prewarp=None):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", od.OrthodiffWarning)
        return design_iir(d, ts, order=order, method=method, prewarp=prewarp)


# ---------------------------------------------------------------- continuous model


@pytest.mark.parametrize("alpha, N, theta", [(0, 0, None), (1, 1, 0.5), (2, 3, None),
                                             (3, 4, 2.5), (0, 6, 7.0)])
def test_h_and_the_numerator_follow_3_18(alpha, N, theta):
    d = od.Laguerre(alpha=alpha, N=N, T=1e-2, **({} if theta is None else {"theta": theta}))
    with mp.workdps(30):
        ref = [float(mp.fsum(mp.binomial(N - k, m) * mp.laguerre(k, alpha, d.theta)
                             for k in range(N - m + 1))) for m in range(N + 1)]
    h = laguerre_h(d)
    assert h.shape == (N + 1,)
    np.testing.assert_allclose(h, ref, rtol=1e-12, atol=1e-12)
    c = laguerre_numerator(d)
    assert c.shape == (N + 1,)
    np.testing.assert_allclose(c, ref[::-1], rtol=1e-12, atol=1e-12)


def test_laguerre_tf_is_the_smoother_by_default_with_the_binomial_denominator():
    d = od.Laguerre(alpha=3, N=2, T=0.5, theta=1.5)
    num, den = laguerre_tf(d)                       # order 0 by default
    abar = 3 + 2 + 1
    np.testing.assert_allclose(den, (Polynomial([1.0, 0.5]) ** abar).coef[::-1], rtol=1e-15)
    assert den.shape == (abar + 1,)
    for s in (0.3j, 2.0 + 1.0j, 7.0j):
        np.testing.assert_allclose(np.polyval(num, s) / np.polyval(den, s), hc(d, 0, s),
                                   rtol=1e-12)
    assert np.polyval(num, 0.0) / np.polyval(den, 0.0) == pytest.approx(1.0, rel=1e-14)


def test_method_delay_refuses_an_unknown_method_in_full():
    d = od.Laguerre(alpha=2, N=0, T=1e-2)
    msg = "method='tustin' must be one of ('bilinear', 'euler', 'backward_diff', 'zoh', 'foh')"
    with pytest.raises(ValueError, match=re.escape(msg) + "$"):
        method_delay(d, 1e-3, 1, "tustin")


def test_a_continuous_gain_beyond_float64_is_refused_in_full():
    T = math.exp(-710.0 / 6)                        # gain T^-6 = e^710 > 1.8e308
    d = od.Laguerre(alpha=5, N=0, T=T)
    msg = (f"the IIR realisation of {d!r} has alpha + N + 1 = 6 coincident poles at -1/T and "
           f"a continuous gain of about 10^{710 / math.log(10):.0f}, beyond the float64 range: "
           "use the FIR realisation (d.discretize(ts, order=...)), a smaller alpha + N or a T "
           "nearer 1 s")
    with pytest.raises(ValueError, match=re.escape(msg) + "$"):
        design_iir(d, T / 10, order=1)


# ---------------------------------------------------------------- design warnings


def test_a_pole_outside_the_unit_circle_warns_in_full_and_never_settles():
    d = od.Laguerre(alpha=5, N=0, T=0.5)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        f = design_iir(d, 1.05, order=1, method="euler")    # pole 1 - ts/T = -1.1
    unstable = [str(w.message) for w in caught if w.category is UnstableIIRWarning]
    assert unstable == [
        f"method='euler' with T/ts=0.4762 gives the pole {1 - 1.05 / 0.5!r} on or outside the "
        "unit circle: the discrete filter is unstable (forward Euler needs ts < 2 T); use "
        "method='bilinear' or a smaller ts"]
    # the zero-input response grows like 1.1^k: it never settles
    assert f.settling_samples() == math.inf


def _aliasing(d, ts, order):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        design_iir(d, ts, order=order)
    return [str(w.message) for w in caught if w.category is AliasingWarning]


@pytest.mark.parametrize("alpha, T, ts, order", [
    (1, 1e-3, 1e-3, 1), (1, 2.0, 2.0, 1), (0, 1.0, 1.0, 0),
    (3, 1e-3, 1e-3 / 0.6251, 1),    # ratio 0.25638: a coarser grid's peak would give 0.257
])
def test_aliasing_message_in_full_with_the_closed_form_ratio(alpha, T, ts, order):
    # N = 0: |H(iw)| = w^n / (1 + w^2 T^2)^((alpha+1)/2), peak at w T = sqrt(n / (alpha+1-n))
    d = od.Laguerre(alpha=alpha, N=0, T=T)
    wn = math.pi / ts

    def amp(w):
        return w**order / (1 + (w * T) ** 2) ** ((alpha + 1) / 2)

    ratio = amp(wn) / amp(math.sqrt(order / (alpha + 1 - order)) / T)
    assert _aliasing(d, ts, order) == [
        f"the order-{order} response of {d!r} is still at {ratio:.3g} of its peak at the Nyquist "
        f"frequency pi/ts={wn:.6g} rad/s (T/ts={T / ts:.4g}): the discrete filter aliases; "
        "increase T/ts"]


@pytest.mark.parametrize("offset, warned", [(-2e-5, False), (2e-5, True)])
def test_aliasing_warning_starts_at_the_documented_fraction(offset, warned):
    # alpha = 1, N = 0, order 1: ratio 2x / (1 + x^2) at x = T pi / ts; solve for the ratio
    r = od.discrete.iir.ALIASING_THRESHOLD + offset
    x = (1 + math.sqrt(1 - r * r)) / r
    T = 1e-3
    assert bool(_aliasing(od.Laguerre(alpha=1, N=0, T=T), math.pi * T / x, 1)) is warned


# ---------------------------------------------------------------- gains summed in logs


def test_many_poles_prewarped_bilinear_follows_the_closed_form():
    # (K - p)^60 overflows: the gain is summed in logarithms, with the prewarped K
    d = od.Laguerre(alpha=59, N=0, T=1e-4)
    ts, w0 = 1e-6, 1e5
    f = quiet_design(d, ts, 1, prewarp=w0)
    assert_substitution(f, d, 1, bilinear_s(ts, w0), [1e2, 1e3, 1e4], rtol=1e-9)


@pytest.mark.parametrize("method, s_of_z", [
    ("euler", lambda ts: (lambda z: (z - 1) / ts)),          # ts^59 underflows
    ("backward_diff", lambda ts: (lambda z: (1 - 1 / z) / ts)),  # ((1 - p ts)/ts)^60 overflows
])
def test_many_poles_euler_and_backward_follow_the_closed_form(method, s_of_z):
    d = od.Laguerre(alpha=59, N=0, T=1e-4)
    ts = 1e-6
    f = quiet_design(d, ts, 1, method)
    assert_substitution(f, d, 1, s_of_z(ts), [1e2, 1e3, 1e4], rtol=1e-9)


def test_a_discrete_gain_below_float64_is_refused_in_full():
    d = od.Laguerre(alpha=49, N=0, T=1e-2)
    ts = 1e-9
    # bilinear gain T^-50 / (2/ts + 1/T)^50 = (2 T/ts + 1)^-50
    exponent = float(-50 * mp.log10(2 * mp.mpf(d.T) / ts + 1))
    msg = (f"the bilinear IIR realisation with 50 coincident poles at ts={ts!r} s has a gain of "
           f"about 10^{exponent:.0f}, beyond the float64 range: use the FIR realisation "
           "(d.discretize(ts, order=...)) or a smaller alpha + N")
    with pytest.raises(ValueError, match=re.escape(msg) + "$"):
        design_iir(d, ts, order=0)


# ---------------------------------------------------------------- sections


@pytest.mark.parametrize("alpha, N, theta, order", [
    (0, 1, 3.0, 0),     # negative gain, one section
    (1, 1, 8.0, 1),     # negative gain, two sections
    (3, 5, 3.0, 1),     # negative gain, five sections, two complex pairs
    (1, 6, None, 1),    # three complex pairs
    (0, 6, 8.0, 0),
])
def test_sections_and_direct_form_follow_the_closed_form(alpha, N, theta, order):
    d = od.Laguerre(alpha=alpha, N=N, T=1e-2, **({} if theta is None else {"theta": theta}))
    ts = 1e-3
    f = quiet_design(d, ts, order)
    ws = [1.0, 30.0, 300.0, 2000.0]
    assert_substitution(f, d, order, bilinear_s(ts), ws, rtol=1e-8)
    if alpha + N + 1 <= 4:  # the direct form loses digits for many poles (module docstring)
        assert_substitution(f.with_form("direct"), d, order, bilinear_s(ts), ws, rtol=1e-8)
    assert np.all(f.sos[:, 3] == 1.0)


# ---------------------------------------------------------------- zoh / foh


def _reference_zoh_foh(d, order, ts, method):
    """cont2discrete of a state space of the closed-form transfer function."""
    T = d.T
    num = Polynomial([0.0])
    for m in range(d.N + 1):
        Lm = float(mp.laguerre(m, d.alpha, d.theta))
        num = num + Lm * Polynomial([0.0, T]) ** m * Polynomial([1.0, T]) ** (d.N - m)
    num = num * Polynomial([0.0, 1.0]) ** order
    den = Polynomial([1.0, T]) ** (int(d.alpha) + d.N + 1)
    A, B, C, D, _ = signal.cont2discrete(signal.tf2ss(num.coef[::-1], den.coef[::-1]), ts,
                                         method=method)

    def h(w):
        z = np.exp(1j * w * ts)
        return (C @ np.linalg.solve(z * np.eye(A.shape[0]) - A, B) + D)[0, 0]
    return h


@pytest.mark.parametrize("alpha, N, order, method, ts, rtol", [
    (2, 0, 1, "zoh", 0.1, 1e-9),
    (3, 0, 2, "zoh", 1 / 3, 1e-9),     # the second zero 2.3e-5 from 1, resolved
    (4, 2, 2, "zoh", 1 / 3, 1e-9),
    (3, 2, 2, "foh", 0.1, 1e-9),
    (3, 0, 3, "foh", 1 / 3, 1e-8),     # the third zero 2.3e-5 from 1
])
def test_zoh_and_foh_follow_cont2discrete_with_exact_structural_zeros(alpha, N, order, method,
                                                                     ts, rtol):
    d = od.Laguerre(alpha=alpha, N=N, T=1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")                  # no RuntimeWarning from the pencil
        warnings.simplefilter("ignore", od.OrthodiffWarning)
        f = design_iir(d, ts, order=order, method=method)
    ref = _reference_zoh_foh(d, order, ts, method)
    ws = [0.05, 0.5, 2.0, 0.3 / ts]
    np.testing.assert_allclose(f.frequency_response(np.array(ws)), [ref(w) for w in ws],
                               rtol=rtol, atol=0)
    # the structural zeros at z = 1, set exactly (module docstring)
    n1 = min(order, 1 if method == "zoh" else 2)
    assert np.count_nonzero(f.zeros == 1.0) == n1
    assert f.zeros.size + f.delay_steps == alpha + N + 1


# ---------------------------------------------------------------- settling, delay, response


@pytest.mark.parametrize("T, ts", [(1e-2, 1e-3), (1e-2, 2e-3), (1e-3, 2e-3)])
def test_settling_of_a_single_pole_is_where_its_zero_input_response_falls_below_tol(T, ts):
    # alpha = N = 0: one pole (bilinear; ts = 2 T puts it at 0); the zero-input response of
    # a unit state is p^k, so the documented count is the first k with |y_k| < tol
    f = quiet_design(od.Laguerre(alpha=0, N=0, T=T), ts, 0)
    bare = IIRFilter(sos=f.sos, b=f.b, a=f.a, ts=f.ts, order=f.order, delay=f.delay)
    sos = np.array(f.sos)
    y = signal.sosfilt(sos, np.zeros(2000), zi=np.array([[1.0, 0.0]]))[0]
    for tol in (1e-8, 1e-3):
        expected = int(np.flatnonzero(np.abs(y) < tol)[0]) or 1
        assert f.settling_samples(tol) == expected
        assert bare.settling_samples(tol) == expected       # poles from the roots of a
    assert f.settling_samples() == int(np.flatnonzero(np.abs(y) < 1e-8)[0])  # default 1e-8


def test_settling_of_a_slow_pole_is_the_exact_count_without_a_cap():
    # T/ts = 1e5, one pole p (bilinear, 1 - p ~ 2e-5): p^k < tol first at ceil(ln tol / ln p),
    # about 1.8e6 samples at 1e-8 (the former search stopped at 199 999)
    f = quiet_design(od.Laguerre(alpha=0, N=0, T=1.0), 1e-5, 0)
    p = mp.mpf(float(np.max(np.abs(f.poles))))
    for tol in (1e-4, 1e-8, 1e-12):
        k = int(mp.ceil(mp.log(tol) / mp.log(p)))
        k += mp.power(p, k) >= tol          # strictly below tol
        assert f.settling_samples(tol) == k
    assert f.settling_samples() > 1_000_000


@pytest.mark.parametrize("alpha, N, ts", [(5, 0, 1e-4), (3, 2, 1e-3), (4, 3, 1e-2)])
def test_settling_of_a_repeated_pole_is_where_its_envelope_stays_below_tol(alpha, N, ts):
    # m = alpha + N + 1 coincident poles: the documented envelope p^k k^(m-1) / (m-1)!, from
    # its peak on decreasing, first falls below tol at the returned sample (mpmath)
    f = quiet_design(od.Laguerre(alpha=alpha, N=N, T=1.0), ts, 1)
    p, m = mp.mpf(float(np.max(np.abs(f.poles)))), f.filter_order
    env = lambda k: mp.power(p, k) * mp.power(k, m - 1) / mp.factorial(m - 1)  # noqa: E731
    for tol in (1e-4, 1e-8):
        k = f.settling_samples(tol)
        assert env(k) < tol <= env(k - 1)
        assert k - 1 > (m - 1) / -mp.log(p)   # on the decreasing side: stays below


@pytest.mark.parametrize("T, ts, order", [(5e-3, 1e-3, 1), (2.8e-3, 1e-4, 1), (1e-2, 1e-3, 2)])
def test_low_frequency_delay_default_is_the_phase_delay_at_the_documented_frequency(T, ts,
                                                                                    order):
    d = od.Laguerre(alpha=5, N=0, T=T)
    f = quiet_design(d, ts, order)
    w = 1e-3 / (T + ts)
    # bilinear: H_d(w) = H(i (2/ts) tan(w ts/2)); phase delay of H_d / (i w)^n at w
    ref = -np.angle(hc(d, order, 2j / ts * math.tan(w * ts / 2)) / (1j) ** order) / w
    assert f.low_frequency_delay() == pytest.approx(ref, rel=1e-8)
    # a filter without its design: default w = 1e-3 / ts
    bare = IIRFilter(sos=f.sos, b=f.b, a=f.a, ts=f.ts, order=f.order, delay=f.delay)
    wb = 1e-3 / ts
    ref = -np.angle(hc(d, order, 2j / ts * math.tan(wb * ts / 2)) / (1j) ** order) / wb
    assert bare.low_frequency_delay() == pytest.approx(ref, rel=1e-8)


def test_frequency_response_keeps_the_shape_of_w_and_names_it_in_errors():
    d = od.Laguerre(alpha=2, N=1, T=1e-2)
    f = quiet_design(d, 1e-3, 1)
    w = np.array([[1.0, 10.0, 100.0], [200.0, 500.0, 1000.0]])
    h = f.frequency_response(w)
    assert h.shape == (2, 3)
    sos = np.array(f.sos)
    x = np.exp(-1j * w * f.ts)[..., None]
    ref = np.prod((sos[:, 0] + sos[:, 1] * x + sos[:, 2] * x**2)
                  / (1 + sos[:, 4] * x + sos[:, 5] * x**2), axis=-1)
    np.testing.assert_allclose(h, ref, rtol=1e-12)
    assert np.ndim(f.frequency_response(10.0)) == 0
    with pytest.raises(ValueError, match=r"^w must be an array of real numbers \("):
        f.frequency_response("fast")


# ---------------------------------------------------------------- design_iir, error norm


def test_design_iir_messages_name_the_function_and_the_argument():
    d = od.Laguerre(alpha=2, N=0, T=1e-2)
    with pytest.warns(DeprecationWarning, match=re.escape(
            "design_iir(): pass order= explicitly: order=0 is the smoother, order=1 the first "
            "derivative; the default will be removed")):
        design_iir(d, 1e-3)
    with pytest.raises(ValueError, match=re.escape("ts=-0.001 must be > 0") + "$"):
        design_iir(d, -1e-3, order=1)


def test_error_norm_quadrature_deprecation_in_full_and_exact_responses_give_minus_infinity():
    msg = ("error_norm_quadrature is deprecated; use "
           "orthodiff.discrete.analysis.error_norm_of_responses")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        warnings.simplefilter("error", RuntimeWarning)   # log10(0) must not warn
        J = error_norm_quadrature(np.ones_like, np.ones_like, 2.0)
    assert J == -math.inf
    assert [(w.category, str(w.message)) for w in caught] == [(DeprecationWarning, msg)]
    with pytest.warns(DeprecationWarning), \
            pytest.raises(ValueError, match=re.escape("omega=-1.0 must be > 0") + "$"):
        error_norm_quadrature(np.ones_like, np.ones_like, -1.0)


# ---------------------------------------------------------------- caller attribution
# (trampolines add frames under mutmut: tools/mutation.py deselects this test there)


def test_design_warnings_point_at_the_callers_line():
    d = od.Laguerre(alpha=5, N=0, T=2.8e-3)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        d.to_iir(6e-3, order=1, method="euler")
        error_norm_quadrature(np.ones_like, np.ones_like, 1.0)
    assert {w.category for w in caught} >= {UnstableIIRWarning, AliasingWarning,
                                           DeprecationWarning}
    assert {w.filename for w in caught} == {__file__}


# ---------------------------------------------------------------- defects found (fixed)


@pytest.mark.parametrize("alpha, N, order, ts, rtol", [
    (2, 2, 1, 1e-4, 1e-6),     # two Laguerre zeros exp(u ts/T) within 1e-4 of z = 1
    (3, 0, 3, 1e-2, 1e-8),     # two hold zeros 2.9e-5 from 1
    (4, 2, 3, 1 / 30, 1e-8),
])
def test_zoh_keeps_the_zeros_near_one_that_are_not_structural(alpha, N, order, ts, rtol):
    # they used to be replaced by their mean: 15 % off at w = 0.1/T for the first design
    d = od.Laguerre(alpha=alpha, N=N, T=1.0)
    f = quiet_design(d, ts, order, "zoh")
    ref = _reference_zoh_foh(d, order, ts, "zoh")
    ws = [0.05, 0.1, 1.0, 3.0]
    np.testing.assert_allclose(f.frequency_response(np.array(ws)), [ref(w) for w in ws],
                               rtol=rtol, atol=0)
    assert np.count_nonzero(f.zeros == 1.0) == 1


def test_a_pole_on_the_unit_circle_is_designed_with_its_warning_and_never_settles():
    # forward Euler with ts = 2 T: the pole 1 - ts/T is -1 exactly (the sections' peak gain
    # at z = -1 is infinite; the design used to fail with "sos must be finite")
    d = od.Laguerre(alpha=5, N=0, T=0.5)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        f = design_iir(d, 1.0, order=1, method="euler")
    assert not [w for w in caught if issubclass(w.category, RuntimeWarning)]
    assert [str(w.message) for w in caught if w.category is UnstableIIRWarning] == [
        "method='euler' with T/ts=0.5 gives the pole -1.0 on or outside the unit circle: the "
        "discrete filter is unstable (forward Euler needs ts < 2 T); use method='bilinear' or "
        "a smaller ts"]
    assert_substitution(f, d, 1, lambda z: (z - 1) / 1.0, [0.01, 0.1, 1.0], rtol=1e-9)
    assert f.settling_samples() == math.inf


def test_foh_with_an_unresolved_triple_zero_at_one_takes_its_mean():
    # foh, order 3, T/ts = 100: QZ returns the two structural zeros and the hold's third
    # zero near them as a real zero 4e-12 from 1 and a complex pair 1.3e-9 from it; the two
    # nearest split the pair, so the rest of the cluster takes its (real) mean
    d = od.Laguerre(alpha=4, N=2, T=1.0)
    ts = 1e-2
    f = quiet_design(d, ts, 3, "foh")
    ref = _reference_zoh_foh(d, 3, ts, "foh")
    ws = [0.05, 0.5, 2.0, 30.0]
    np.testing.assert_allclose(f.frequency_response(np.array(ws)), [ref(w) for w in ws],
                               rtol=1e-7, atol=0)
    assert np.count_nonzero(f.zeros == 1.0) >= 2
    assert np.all(f.zeros.imag[np.abs(f.zeros - 1) < 1e-4] == 0)


@pytest.mark.parametrize("tol", [0.0, -1e-8, float("nan")])
def test_settling_tolerance_must_be_positive(tol):
    f = quiet_design(od.Laguerre(alpha=1, N=1, T=1.0), 1e-2, 1)
    with pytest.raises(ValueError, match=r"^tol=.* must be (> 0|finite)"):
        f.settling_samples(tol)


def test_an_all_pole_design_round_trips_through_its_document():
    # forward Euler at ts = T puts the one pole at 0 and leaves no zeros: to_dict writes
    # "zeros": [], which from_dict refused ("must be a non-empty list of rows"); found by the
    # designer's round-trip property after the session-5 merges
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", od.AliasingWarning)
        f = od.Laguerre(alpha=0, N=0, T=1e-4).to_iir(1e-4, order=0, method="euler")
    assert f.zeros.size == 0
    g = od.from_json(f.to_json())
    assert g.to_json() == f.to_json()
    assert g.zeros.size == 0 and g.zeros.dtype == complex
    x = np.random.default_rng(3).normal(size=50)
    np.testing.assert_array_equal(g.apply(x), f.apply(x))
