"""Laguerre differentiator facts the mutation audit of ``families/laguerre.py`` found untested
(docs/mutation.md, holes LH1-LH8 and the ``_fir_window``, ``to_iir`` and
``state_variable_filter`` paths).

Every reference here is computed independently of the package's internals: the kernel and its
derivatives by the Leibniz rule on ``u^alpha * exp(-u) * P(u)`` with ``P`` built from
``scipy.special.genlaguerre`` polynomial coefficients (the package uses DLMF 18.9.24 and
``eval_genlaguerre``), the asymptote by the identity ``sum_{m<=N} L_m^(a) = L_N^(a+1)``
(the generating function ``(1-z)^(-a-1) exp(-xz/(1-z))`` times ``1/(1-z)``), the window by the
distribution function (3.9) integrated with ``scipy.integrate.quad``, and the IIR and
state-variable realisations by ``scipy.signal.cont2discrete`` of the closed-form transfer
function ``s^n sum_m L_m(theta) (sT)^m / (1 + sT)^(m + alpha + 1)``.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate, optimize, signal, special

import orthodiff as od
from orthodiff._validation import CutoffAboveNyquistError

# ---------------------------------------------------------------------------- references


def _theta_value(alpha, N, theta):
    if N == 0 or theta == "min-delay":
        return float(np.min(special.roots_genlaguerre(N + 1, alpha)[0]))
    if theta == "delay-free":
        return 0.0
    return float(theta)


def _P(alpha, N, theta):
    """``P(u) = sum_m c_m L_m^(alpha)(u)``, ``c_m = L_m(theta) m! / Gamma(m + alpha + 1)``,
    as a numpy poly1d (so that ``g(t) = u^alpha e^-u P(u) / T``)."""
    th = _theta_value(alpha, N, theta)
    P = np.poly1d([0.0])
    for m in range(N + 1):
        Lm = np.poly1d(special.genlaguerre(m, alpha).coeffs)
        cm = Lm(th) * math.factorial(m) / math.gamma(m + alpha + 1)
        P = P + cm * Lm
    return P


def _falling(a, k):
    out = 1.0
    for i in range(k):
        out *= a - i
    return out


def kernel_ref_fn(alpha, N, theta, T, n):
    """``t -> d^n/dt^n`` of ``u^alpha e^-u P(u) / T`` (u = t / T) by the Leibniz rule, t > 0:
    ``d^j [e^-u P(u)] = e^-u sum_i C(j, i) (-1)^(j-i) P^(i)(u)``."""
    P = _P(alpha, N, theta)
    parts = []
    for k in range(n + 1):
        j = n - k
        Q = np.poly1d([0.0])
        for i in range(j + 1):
            Q = Q + math.comb(j, i) * (-1) ** (j - i) * (P.deriv(i) if i else P)
        parts.append((math.comb(n, k) * _falling(alpha, k), alpha - k, Q))

    def f(t):
        u = np.asarray(t, dtype=float) / T
        total = sum(c * u ** e * Q(u) for c, e, Q in parts)
        return total * np.exp(-u) / T ** (n + 1)

    return f


def kernel_ref(alpha, N, theta, T, t, n):
    return kernel_ref_fn(alpha, N, theta, T, n)(t)


def kernel_ref_at0(alpha, N, theta, T, n):
    """Right-hand limit at t = 0: 0 if alpha > n, n! P(0) / T^(n+1) if alpha = n, else the
    infinity of the sign of P(0) (the Leibniz term k = n dominates, falling(alpha, n) > 0)."""
    P0 = _P(alpha, N, theta)(0.0)
    if alpha > n:
        return 0.0
    if alpha == n:
        return math.factorial(n) * P0 / T ** (n + 1)
    return math.copysign(math.inf, P0)


def transfer_function(alpha, N, theta, T, n):
    """Numerator and denominator (descending powers of s) of ``s^n G(s)``, integer alpha."""
    th = _theta_value(alpha, N, theta)
    one_plus = np.poly1d([T, 1.0])
    num = np.poly1d([0.0])
    for m in range(N + 1):
        num = num + special.eval_genlaguerre(m, alpha, th) * np.poly1d([T, 0.0]) ** m \
            * one_plus ** (N - m)
    num = num * np.poly1d([1.0, 0.0]) ** n
    den = one_plus ** (N + int(alpha) + 1)
    return num.coeffs, den.coeffs


def discrete_reference(alpha, N, theta, T, n, ts, w, method="bilinear", prewarp=None):
    """``H(e^{i w ts})`` of ``cont2discrete`` of the closed-form transfer function; a
    prewarped bilinear map is Tustin with the effective period ``2 tan(w0 ts / 2) / w0``."""
    num, den = transfer_function(alpha, N, theta, T, n)
    dt = ts if prewarp is None else 2.0 * math.tan(prewarp * ts / 2.0) / prewarp
    bd, ad, _ = signal.cont2discrete((num, den), dt, method=method)
    _, h = signal.freqz(np.ravel(bd), ad, worN=np.asarray(w) * ts)
    return h


CASES_AT0 = [  # (alpha, N, theta, n): alpha - n > 0, = 0 and < 0
    (3.0, 1, "min-delay", 1),
    (2.5, 2, "delay-free", 2),
    (1.0, 0, "min-delay", 1),
    (2.0, 2, "delay-free", 2),
    (0.0, 1, 0.5, 0),
    (1.5, 0, "min-delay", 2),
    (0.5, 1, "min-delay", 1),
    (-0.5, 1, "delay-free", 0),
    (1.5, 1, 5.0, 2),  # c_0 > 0 > c_1: the singularity is -inf (was NaN, inf - inf)
    (1.5, 1, 3.3, 2),  # mixed signs, P(0) = c_0 (1 - 0.8) > 0: +inf
    (1.5, 1, 3.75, 2),  # mixed signs, P(0) = c_0 (1 - 1.25) < 0: -inf
]


# ------------------------------------------------------------------ kernel at the window ends


@pytest.mark.parametrize(("alpha", "N", "theta", "n"), CASES_AT0)
def test_kernel_derivative_at_lag_zero_is_the_right_hand_limit(alpha, N, theta, n):
    T = 2e-3
    d = od.Laguerre(alpha=alpha, N=N, T=T, theta=theta)
    t = np.array([0.0, 0.3 * T, -T, 0.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        full = d.kernel_derivative(t, n)
        scalar = d.kernel_derivative(0.0, n)
    got = full[0]
    assert full[3] == got and full[2] == 0.0
    assert full[1] == pytest.approx(float(kernel_ref(alpha, N, theta, T, [0.3 * T], n)[0]),
                                    rel=1e-10)
    ref = kernel_ref_at0(alpha, N, theta, T, n)
    assert np.ndim(scalar) == 0 and float(scalar) == got
    if math.isinf(ref):
        assert got == ref
    else:
        assert got == pytest.approx(ref, rel=1e-12, abs=0.0)
        # and it is the limit of the closed form from the right
        near = float(kernel_ref(alpha, N, theta, T, [1e-12 * T], n)[0])
        assert ref == pytest.approx(near, rel=1e-6, abs=1e-4 / T ** (n + 1))


def _theta_with_P0_zero(alpha, N, j):
    """A theta with ``P(0) = 0``: ``P(0) = sum_m L_m^(alpha)(theta) / Gamma(alpha + 1)
    = L_N^(alpha+1)(theta) / Gamma(alpha + 1)`` (the partial sum identity), so theta is
    the j-th zero of ``L_N^(alpha+1)``."""
    return float(np.sort(special.roots_genlaguerre(N, alpha + 1)[0])[j])


@settings(max_examples=40, deadline=None)
@given(n=st.integers(1, 3), frac=st.floats(0.05, 0.95), N=st.integers(1, 4),
       j=st.integers(0, 3), T=st.floats(1e-4, 1e2))
def test_kernel_derivative_at_lag_zero_is_zero_when_P0_vanishes(n, frac, N, j, T):
    # n - 1 < alpha < n: g^(n) = T^-(n+1) sum_j e_j (alpha+j)_(n falling) u^(alpha+j-n) with
    # e_0 = P(0); P(0) = 0 leaves exponents > 0 only, so the right-hand limit is 0 (it was NaN
    # for an exact zero and +-inf for a zero to rounding)
    alpha = n - 1 + frac
    theta = _theta_with_P0_zero(alpha, N, j % N)
    d = od.Laguerre(alpha=alpha, N=N, T=T, theta=theta)
    assert float(d.kernel_derivative(0.0, n)) == 0.0
    assert d.kernel_derivative([0.0, -T], n).tolist() == [0.0, 0.0]
    # the Leibniz reference along t -> 0+: equal to ours, and ~ u^(alpha - n + 1) -> 0
    ref = kernel_ref_fn(alpha, N, theta, T, n)
    u = 10.0 ** -np.arange(2.0, 8.0)  # below, both sums cancel to ~ 1e-16 / u relative
    r = ref(u * T)
    np.testing.assert_allclose(d.kernel_derivative(u * T, n), r, rtol=1e-6)
    slope = np.diff(np.log(np.abs(r))) / np.diff(np.log(u))
    np.testing.assert_allclose(slope[-2:], alpha - n + 1, rtol=1e-3)


@pytest.mark.parametrize(("alpha", "N", "theta", "n", "ref"), [
    (1.25, 1, 3.25, 2, 0.0),  # theta = alpha + 2: L_1 = -1, P(0) = 0 exactly (was NaN)
    (1.5, 1, 3.5, 2, 0.0),  # P(0) = 0 in exact arithmetic, ~1e-17 by rounding (was +inf)
    (2.0, 1, 4.0, 2, 0.0),  # alpha = n: n! P(0) = 0
    (1.25, 1, 3.25 * (1 + 1e-9), 2, -math.inf),  # off the zero: P(0) < 0, the singularity
    (1.25, 1, 3.25 * (1 - 1e-9), 2, math.inf),
])
def test_kernel_derivative_at_lag_zero_on_both_sides_of_a_vanishing_P0(alpha, N, theta, n, ref):
    d = od.Laguerre(alpha=alpha, N=N, T=1.0, theta=theta)
    assert float(d.kernel_derivative([0.0], n)[0]) == ref
    if math.isinf(ref):  # the reference's P(0) decides the sign
        assert kernel_ref_at0(alpha, N, theta, 1.0, n) == ref


@pytest.mark.parametrize(("alpha", "N", "n"), [(0.5, 4, 1), (1.5, 6, 2), (2.5, 6, 3)])
def test_vanishing_P0_is_judged_relative_to_the_scale_of_its_terms(alpha, N, n):
    # theta the largest zero of L_N^(alpha+1): the magnitudes |L_m(theta)| sum to ~200 to
    # 7000 and the sum leaves a residue of 7e-15 to 2e-12 (measured with scipy 1.x on
    # x86-64, above 1e-12 / scale): zero to rounding relative to that scale, not to 1
    theta = _theta_with_P0_zero(alpha, N, N - 1)
    lm = [special.eval_genlaguerre(m, alpha, theta) for m in range(N + 1)]
    scale, residue = sum(abs(v) for v in lm), abs(sum(lm))
    assert residue <= 1e-12 * scale
    d = od.Laguerre(alpha=alpha, N=N, T=1.0, theta=theta)
    assert float(d.kernel_derivative(0.0, n)) == 0.0


@pytest.mark.parametrize(("alpha", "N", "theta", "n"), CASES_AT0)
def test_kernel_derivative_is_zero_at_negative_lags(alpha, N, theta, n):
    T = 2e-3
    d = od.Laguerre(alpha=alpha, N=N, T=T, theta=theta)
    t = np.array([-0.5 * T, -T, -1e-12 * T, -1e3 * T])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = d.kernel_derivative(t, n)
    assert np.array_equal(got, np.zeros(4))


@pytest.mark.parametrize(("alpha", "N", "theta", "n"), CASES_AT0)
def test_kernel_derivative_at_lag_T_and_inside_matches_leibniz(alpha, N, theta, n):
    T = 2e-3
    d = od.Laguerre(alpha=alpha, N=N, T=T, theta=theta)
    t = np.array([T, 0.3 * T, 2.7 * T, 11.0 * T])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = d.kernel_derivative(t, n)
    ref = kernel_ref(alpha, N, theta, T, t, n)
    scale = np.max(np.abs(ref))
    np.testing.assert_allclose(got, ref, rtol=1e-10, atol=1e-12 * scale)


def test_kernel_derivative_defaults_to_the_kernel():
    d = od.Laguerre(alpha=2.5, N=2, T=1e-3, theta="delay-free")
    t = np.array([0.0, 4e-4, 3e-3])
    np.testing.assert_allclose(d.kernel_derivative(t), kernel_ref(2.5, 2, "delay-free", 1e-3, t, 0),
                               rtol=1e-12, atol=0)


def test_kernel_of_laguerre_zero_is_the_exponential_at_both_sides_of_zero():
    # alpha = 0, N = 0: g(t) = exp(-t/T) / T for t >= 0, 0 before; g' = -g.
    T = 0.5
    d = od.Laguerre(alpha=0, N=0, T=T)
    t = np.array([-1.0, 0.0, T, 3.0])
    g = np.where(t >= 0, np.exp(-t / T) / T, 0.0)
    np.testing.assert_allclose(d.kernel(t), g, rtol=1e-14, atol=0)
    # alpha = 1, N = 0: g(t) = u e^-u / T, g'(0+) = 1 / T^2, g'(T) = 0
    d1 = od.Laguerre(alpha=1, N=0, T=T)
    np.testing.assert_allclose(d1.kernel_derivative([0.0, T], 1), [1 / T**2, 0.0], atol=1e-15)


# ------------------------------------------------------------------ parameter rules


@pytest.mark.parametrize("alpha", [-1, -1.0, -1.5, -2, -1e9])
def test_alpha_at_or_below_minus_one_is_refused_naming_alpha(alpha):
    with pytest.raises(ValueError, match=rf"^alpha={alpha!r} must be > -1$"):
        od.Laguerre(alpha=alpha, N=0, T=1.0)


def test_alpha_just_above_minus_one_is_accepted():
    d = od.Laguerre(alpha=-0.999, N=0, T=1.0)
    assert d.alpha == -0.999
    assert d.delay == pytest.approx(0.001)  # the zero alpha + 1 of L_1


@pytest.mark.parametrize("alpha", ["x", float("nan"), float("inf"), True, 1j])
def test_alpha_not_a_finite_real_is_refused_naming_alpha(alpha):
    with pytest.raises(ValueError, match=r"^alpha=.* must be (a real number|finite)$"):
        od.Laguerre(alpha=alpha, N=0, T=1.0)


@pytest.mark.parametrize("N", [-1, 1.0, "1", None])
def test_N_not_a_non_negative_integer_is_refused_naming_N(N):
    with pytest.raises(ValueError, match=r"^N="):
        od.Laguerre(alpha=1, N=N, T=1.0)


@pytest.mark.parametrize("T", [0, -1e-3, float("inf"), "1"])
def test_T_not_positive_is_refused_naming_T(T):
    with pytest.raises(ValueError, match=r"^T="):
        od.Laguerre(alpha=1, N=0, T=T)


@pytest.mark.parametrize("theta", ["min_delay", "delay free", float("nan")])
def test_theta_not_admissible_is_refused_naming_theta(theta):
    with pytest.raises(ValueError, match=r"^theta="):
        od.Laguerre(alpha=1, N=1, T=1.0, theta=theta)


@pytest.mark.parametrize(("alpha", "n"), [(0.0, 1), (1.0, 2), (2.0, 3), (0.5, 2)])
def test_order_rule_alpha_must_exceed_n_minus_one(alpha, n):
    d = od.Laguerre(alpha=alpha, N=0, T=1.0)
    with pytest.raises(ValueError, match=rf"order n={n} needs alpha > n-1={n - 1}"):
        d.kernel_derivative([0.3], n)
    with pytest.raises(ValueError, match=rf"alpha > n-1={n - 1}"):
        d.check_order(n)
    # just above the bound the order is admissible
    ok = od.Laguerre(alpha=n - 1 + 1e-3, N=0, T=1.0)
    assert ok.check_order(n) == n
    assert np.isfinite(ok.kernel_derivative([0.3], n)[0])


def test_order_zero_is_admissible_for_every_alpha():
    assert od.Laguerre(alpha=-0.5, N=0, T=1.0).check_order(0) == 0


# ------------------------------------------------------------------ stored types, params


def test_parameters_are_stored_as_python_float_and_int():
    d = od.Laguerre(alpha=np.int64(3), N=np.int64(1), T=np.float32(1e-3))
    assert type(d.alpha) is float and d.alpha == 3.0
    assert type(d.N) is int and d.N == 1
    assert type(d.T) is float and d.T == float(np.float32(1e-3))
    p = d.params()
    assert (type(p["alpha"]), type(p["N"]), type(p["T"])) == (float, int, float)


@pytest.mark.parametrize(("theta", "mode"), [(0.5, "custom"), ("min-delay", "min-delay"),
                                             ("delay-free", "delay-free")])
def test_params_round_trip_keeps_theta_as_requested(theta, mode):
    d = od.Laguerre(alpha=2.5, N=2, T=3e-3, theta=theta)
    p = d.params()
    assert p == {"alpha": 2.5, "N": 2, "T": 3e-3, "theta": theta}
    assert d.theta_mode == mode
    again = od.Laguerre(**p)
    assert again == d and again.theta_mode == mode


# ------------------------------------------------------------------ from_cutoff


def test_from_cutoff_defaults_are_N0_and_min_delay():
    d = od.Laguerre.from_cutoff(2010.6, alpha=3)
    assert d.N == 0 and d.theta_mode == "min-delay"
    # N = 0: q = |L_0| = 1, so T = 1 / cutoff (3.2b), and the delay is (alpha + 1) T
    assert d.T == pytest.approx(1.0 / 2010.6, rel=1e-14)
    assert d.delay == pytest.approx(4.0 / 2010.6, rel=1e-14)


@pytest.mark.parametrize("theta", ["delay-free", "min-delay", 0.7])
def test_from_cutoff_passes_N_and_theta_through(theta):
    alpha, N, wc = 3.0, 2, 2010.6
    d = od.Laguerre.from_cutoff(wc, alpha=alpha, N=N, theta=theta)
    assert d.N == N
    assert d.theta_mode == ("custom" if isinstance(theta, float) else theta)
    th = _theta_value(alpha, N, theta)
    q = abs(sum(special.eval_genlaguerre(m, alpha, th) for m in range(N + 1)))
    assert d.T == pytest.approx(q ** (1.0 / (alpha + 1.0)) / wc, rel=1e-12)


def test_from_cutoff_checks_ts_against_nyquist():
    # pi / 1e-3 = 3141.59 rad/s
    ok = od.Laguerre.from_cutoff(3000.0, alpha=3, N=1, ts=1e-3)
    assert ok == od.Laguerre.from_cutoff(3000.0, alpha=3, N=1)  # ts does not round T
    with pytest.raises(CutoffAboveNyquistError, match=r"^cutoff 4000 rad/s is above pi/ts"):
        od.Laguerre.from_cutoff(4000.0, alpha=3, ts=1e-3)


@pytest.mark.parametrize(("kwargs", "pattern"), [
    ({"cutoff": -1.0}, r"^cutoff=-1.0 must be > 0$"),
    ({"cutoff": 0}, r"^cutoff=0 must be > 0$"),
    ({"cutoff": 100.0, "ts": -1.0}, r"^ts=-1.0 must be > 0$"),
    ({"cutoff": 100.0, "ts": "1ms"}, r"^ts='1ms' must be a real number$"),
    ({"cutoff": 100.0, "alpha": -1}, r"^alpha=-1 must be > -1$"),
])
def test_from_cutoff_bad_input_names_the_parameter(kwargs, pattern):
    kwargs = {"alpha": 3, **kwargs}
    cutoff = kwargs.pop("cutoff")
    with pytest.raises(ValueError, match=pattern):
        od.Laguerre.from_cutoff(cutoff, **kwargs)


# ------------------------------------------------------------------ asymptote, step response


@pytest.mark.parametrize(("alpha", "N", "theta"), [
    (1.0, 1, "delay-free"), (3.0, 2, "delay-free"), (2.5, 3, 0.7), (0.5, 1, 2.0),
    (3.0, 2, "min-delay"),
])
def test_asymptote_coefficient_is_the_partial_sum_identity(alpha, N, theta):
    # sum_{m=0}^N L_m^(a)(x) = L_N^(a+1)(x): multiply the generating function
    # sum_m L_m^(a)(x) z^m = (1-z)^(-a-1) exp(-xz/(1-z)) by 1/(1-z), the partial-sum operator;
    # G(s) ~ sum_m L_m(theta) / (sT)^(alpha+1) as s -> inf.
    d = od.Laguerre(alpha=alpha, N=N, T=1e-3, theta=theta)
    th = _theta_value(alpha, N, theta)
    q = abs(special.eval_genlaguerre(N, alpha + 1, th))
    assert d.asymptote_coefficient() == pytest.approx(q, rel=1e-12)
    assert d.cutoff == pytest.approx(q ** (1 / (alpha + 1)) / 1e-3, rel=1e-12)
    wT = 1e7
    amp = float(d.amplitude([wT / d.T])[0])
    assert amp * wT ** (alpha + 1) == pytest.approx(q, rel=1e-5)


def test_asymptote_coefficient_delay_free_alpha1_N1_is_three():
    # L_0 + L_1^(1)(0) = 1 + 2 = 3 (the min-delay theta would hide L_2, which vanishes there)
    assert od.Laguerre(alpha=1, N=1, T=1.0, theta="delay-free").asymptote_coefficient() == 3.0


@pytest.mark.parametrize(("alpha", "N", "theta"), [(2.0, 1, "min-delay"), (0.5, 2, "delay-free"),
                                                   (3.0, 3, 1.0), (1.0, 0, "min-delay")])
def test_step_response_is_zero_at_zero_and_the_integral_of_the_kernel(alpha, N, theta):
    T = 1e-2
    d = od.Laguerre(alpha=alpha, N=N, T=T, theta=theta)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.array_equal(d.step_response([-T, 0.0]), [0.0, 0.0])
        t = np.array([0.2 * T, T, 3.3 * T, 9.0 * T])
        got = d.step_response(t)
    g = kernel_ref_fn(alpha, N, theta, T, 0)
    ref = [integrate.quad(lambda s: float(g(s)), 0.0, ti,
                          epsabs=1e-13, epsrel=1e-12, limit=200)[0] for ti in t]
    np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("N", [0, 1, 2, 3])
def test_kernel_primitives_are_the_integrals_of_the_kernel_from_lag_zero(N):
    # G_1(t) = int_0^t g, G_2(t) = int_0^t (t - s) g(s) ds, by quad of the Leibniz reference;
    # both are 0 at lag 0 and below it
    alpha, T = 1.5, 2e-3
    d = od.Laguerre(alpha=alpha, N=N, T=T)
    g = kernel_ref_fn(alpha, N, "min-delay", T, 0)
    t = np.array([0.0, 0.2 * T, 0.7 * T, 1.5 * T, 6.0 * T])
    with warnings.catch_warnings():  # no numpy warning at lag 0 (log of 0)
        warnings.simplefilter("error")
        for k in (1, 2):
            assert d.kernel_primitive([0.0], k=k).tolist() == [0.0]
    for k in (1, 2):
        ref = [integrate.quad(lambda s, x=x, k=k: (x - s) ** (k - 1) * float(g(s)), 0.0, x,
                              epsabs=0.0, epsrel=1e-12, limit=200)[0] for x in t]
        np.testing.assert_allclose(d.kernel_primitive(t, k=k), ref, rtol=1e-10, atol=0.0)
        assert d.kernel_primitive([-T], k=k).tolist() == [0.0]


def test_a_vanishing_coefficient_is_the_lower_degree_design_without_warnings():
    # theta = alpha + 1 makes L_1(theta) = 0: c_1 = 0 (log|c_1| = -inf), the N = 1 kernel is
    # the N = 0 one, and so are its window and its derivatives
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        d1 = od.Laguerre(alpha=2.0, N=1, T=1e-3, theta=3.0)
        d0 = od.Laguerre(alpha=2.0, N=0, T=1e-3)
        t = np.linspace(0.0, 2e-2, 41)
        for n in (0, 1, 2):
            np.testing.assert_allclose(d1.kernel_derivative(t, n), d0.kernel_derivative(t, n),
                                       rtol=1e-13, atol=0.0)
            assert d1.fir_window(1.3e-5, order=n)[1] == d0.fir_window(1.3e-5, order=n)[1]


@pytest.mark.parametrize("t", ["x", [1 + 2j]])
def test_kernel_derivative_of_non_real_lags_is_refused_naming_t(t):
    d = od.Laguerre(alpha=2.5, N=1, T=1.0)
    with pytest.raises(ValueError, match=r"^t must be an array of real numbers"):
        d.kernel_derivative(t, 1)


# ------------------------------------------------------------------ large alpha


def _mp_kernel(d, n):
    """``u -> d^n g / dt^n`` by mpmath (call it under ``mpmath.workdps``): the weight
    ``u^alpha e^-u`` and ``c_m = L_m(theta) m! / Gamma(m + alpha + 1)`` in arbitrary
    precision, the derivative by ``mpmath.diff``; and ``u -> g(u T) T``."""
    import mpmath as mp

    A, th, T = mp.mpf(d.alpha), mp.mpf(d.theta), mp.mpf(d.T)
    cs = [mp.laguerre(m, A, th) * mp.factorial(m) / mp.gamma(m + A + 1) for m in range(d.N + 1)]

    def f(x):
        return x**A * mp.exp(-x) * sum(c * mp.laguerre(m, A, x) for m, c in enumerate(cs))

    return lambda u: float(mp.diff(f, mp.mpf(u), n) / T ** (n + 1)), f


@pytest.mark.parametrize("alpha", [170.0, 171.0, 171.5, 400.25, 1e4, 1e6])
@pytest.mark.parametrize("N", [1, 2])
def test_large_alpha_kernel_and_derivatives_match_mpmath(alpha, N):
    # 1 / Gamma(alpha + 1) underflows for alpha >= 171 (the kernel was identically 0); the
    # log-space rounding grows like 1e-16 alpha ln(alpha): 3e-9 relative at alpha = 1e6
    import mpmath as mp

    d = od.Laguerre(alpha=alpha, N=N, T=2.0)
    rtol = max(1e-10, 3e-16 * alpha * math.log(alpha))
    u = alpha + np.sqrt(alpha) * np.array([-2.0, 0.5, 3.0])
    for n in (0, 1, 2):
        with mp.workdps(40):
            ref = [_mp_kernel(d, n)[0](x) for x in u]
        np.testing.assert_allclose(d.kernel_derivative(u * d.T, n), ref, rtol=rtol)


@pytest.mark.parametrize("alpha", [171.0, 300.5])
def test_large_alpha_primitives_match_mpmath_quadrature(alpha):
    import mpmath as mp

    d = od.Laguerre(alpha=alpha, N=3, T=0.5)
    s = math.sqrt(alpha)
    u = np.array([alpha - s, alpha + 2 * s, alpha + 40 * s])
    cut = [0, alpha - 12 * s, alpha - 3 * s, alpha, alpha + 3 * s, alpha + 12 * s]
    for k in (1, 2):
        with mp.workdps(20):  # enough for rtol 1e-10, and fast
            _, f = _mp_kernel(d, 0)
            ref = [float(mp.quad(lambda v, x=x, k=k, f=f: (x - v) ** (k - 1) * f(v),
                                 [c for c in cut if c < x] + [x])) * d.T ** (k - 1) for x in u]
        np.testing.assert_allclose(d.kernel_primitive(u * d.T, k=k), ref, rtol=1e-10)
    assert float(d.step_response(u[-1:] * d.T)[0]) == pytest.approx(1.0, abs=1e-13)


@pytest.mark.parametrize(("alpha", "ts"), [(171.0, 1e-3 / 7), (250.0, 1e-4), (1e4, 1e-3 / 3),
                                           (1e6, 1e-2 / 3)])
def test_large_alpha_fir_window_is_the_gamma_quantile(alpha, ts):
    # (it raised "kernel has no mass on the truncation grid" for alpha >= 171)
    T, tol = 1e-3, 1e-4
    end = T * special.gammainccinv(alpha + 1, tol)
    assert 0.05 < end / ts % 1 < 0.95
    d = od.Laguerre(alpha=alpha, N=0, T=T)
    assert d.fir_window(ts, order=0, tol=tol)[1] == math.ceil(end / ts)


def test_alpha_above_the_bound_is_refused_naming_alpha_and_the_bound():
    from orthodiff.families.laguerre import ALPHA_MAX

    assert ALPHA_MAX == 1e6
    od.Laguerre(alpha=ALPHA_MAX, N=1, T=1.0)  # accepted: the kernel is checked above
    for alpha in (math.nextafter(ALPHA_MAX, math.inf), 1e7):
        with pytest.raises(ValueError) as info:
            od.Laguerre(alpha=alpha, N=0, T=1.0)
        assert str(info.value) == (
            f"alpha={alpha!r} must be <= 1e+06: the kernel u^alpha e^-u / Gamma(alpha + 1) is "
            "evaluated in log space, whose rounding grows like 1e-16 alpha ln(alpha) relative "
            "(3e-9 at alpha = 1e6); such a kernel is a Gaussian of width sqrt(alpha) T delayed "
            "by alpha T: use a smaller alpha or a Hermite design")


# ------------------------------------------------------------------ FIR window


def _window_end(alpha, N, theta, T, order, tol):
    """The lag where the distribution function (3.9) of |g^(order)| reaches 1 - tol, by quad
    of the Leibniz reference (the package uses a cumulative trapezoid on a grid)."""
    g = kernel_ref_fn(alpha, N, theta, T, order)
    f = lambda s: abs(float(g(s)))  # noqa: E731
    kw = dict(limit=400, epsabs=0.0, epsrel=1e-10)
    total = integrate.quad(f, 0.0, 200 * T, **kw)[0]
    tail = lambda x: integrate.quad(f, x, 200 * T, **kw)[0] / total - tol  # noqa: E731
    return optimize.brentq(tail, 1e-6 * T, 100 * T, xtol=1e-10 * T)


def test_fir_window_of_the_exponential_kernel_is_minus_log_tol():
    # alpha = 0, N = 0, order 0: mass after t is exp(-t / T), so the end is -T ln(tol)
    d = od.Laguerre(alpha=0, N=0, T=1e-3)
    realised, cells = d.fir_window(1e-4, order=0, tol=1e-4)
    assert realised is d
    assert cells == math.ceil(-1e-3 * math.log(1e-4) / 1e-4)  # 92.1 -> 93
    _, cells3 = d.fir_window(1e-4, order=0, tol=1e-3)
    assert cells3 == math.ceil(-1e-3 * math.log(1e-3) / 1e-4)  # 69.1 -> 70


def test_fir_window_of_the_first_derivative_alpha1_closed_form():
    # alpha = 1, N = 0: |g'| = |1 - u| e^-u / T^2, total mass 2/e, tail after x > 1 is x e^-x
    T, ts, tol = 1e-3, 1.1e-4, 1e-4
    x = optimize.brentq(lambda x: x * math.exp(-x) - tol * 2 / math.e, 2.0, 60.0, xtol=1e-15)
    _, cells = od.Laguerre(alpha=1, N=0, T=T).fir_window(ts, order=1, tol=tol)
    assert 0.05 < x * T / ts % 1 < 0.95  # not at a rounding boundary (109.1 cells)
    assert cells == math.ceil(x * T / ts)


@pytest.mark.parametrize(("alpha", "N", "theta", "order", "ts"), [
    (3.0, 1, "min-delay", 1, 1.1e-4),
    (2.5, 2, "delay-free", 2, 2.1e-4),
    (5.0, 0, "min-delay", 0, 3.7e-4),
    (1.5, 3, "min-delay", 0, 1.3e-4),
])
def test_fir_window_counts_match_the_distribution_function(alpha, N, theta, order, ts):
    T, tol = 1e-3, 1e-4
    end = _window_end(alpha, N, theta, T, order, tol)
    frac = end / ts % 1
    assert 0.02 < frac < 0.98, frac  # the count is decided, whatever the grid
    _, cells = od.Laguerre(alpha=alpha, N=N, T=T, theta=theta).fir_window(ts, order=order,
                                                                           tol=tol)
    assert cells == math.ceil(end / ts)


@pytest.mark.parametrize(("alpha", "ts"), [(60.0, 1e-3 / 7), (150.0, 1e-4)])
def test_fir_window_of_a_high_alpha_kernel_is_the_gamma_quantile(alpha, ts):
    # N = 0, order 0: g = u^alpha e^-u / Gamma(alpha + 1), its distribution function the
    # regularised incomplete gamma P(alpha + 1, u): the end is Q^-1(alpha + 1, tol) T.  The
    # mass sits far from u = 0 (around alpha + 1), so a truncation grid that is too short
    # or too narrow for large alpha misses it.
    T, tol = 1e-3, 1e-4
    end = T * special.gammainccinv(alpha + 1, tol)
    assert 0.05 < end / ts % 1 < 0.95
    _, cells = od.Laguerre(alpha=alpha, N=0, T=T).fir_window(ts, order=0, tol=tol)
    assert cells == math.ceil(end / ts)


def test_fir_window_of_a_singular_derivative_kernel_matches_the_distribution_function():
    # g' ~ u^(alpha - 1) is singular at lag 0: the former cumulative trapezoid, whose grid
    # started one step after 0, left that mass out and gave 1142 cells (11.416 T)
    alpha, N, theta, order, T, ts, tol = 0.5, 1, "min-delay", 1, 1e-3, 1e-5, 1e-4
    end = _window_end(alpha, N, theta, T, order, tol)  # 11.2414 T
    assert 0.05 < end / ts % 1 < 0.95
    _, cells = od.Laguerre(alpha=alpha, N=N, T=T, theta=theta).fir_window(ts, order=order,
                                                                           tol=tol)
    assert cells == math.ceil(end / ts) == 1125


@settings(max_examples=25, deadline=None)
@given(order=st.integers(0, 2), dalpha=st.floats(0.05, 4.0), N=st.integers(0, 3),
       theta=st.one_of(st.sampled_from(["min-delay", "delay-free"]), st.floats(0.0, 6.0)),
       logT=st.floats(-5.0, 3.0), tol=st.sampled_from([1e-3, 1e-4, 1e-6, 0.1, 0.3, 0.45]),
       k=st.integers(20, 3000))
def test_fir_window_count_is_exact_against_quad_of_the_distribution_function(
        order, dalpha, N, theta, logT, tol, k):
    # ts = end / (k + 1/4) leaves a margin of 1 / (4 k) >= 8e-5 relative around the count
    # k + 1; the former cumulative trapezoid was off by 1e-4 to 1.5 % (its first step missing).
    # Large tol puts the end between sign changes of g^(order), not beyond the last one.
    alpha = order - 1 + dalpha
    if N == 0:
        theta = "min-delay"
    T = 10.0**logT
    with warnings.catch_warnings():  # quad's roundoff notice on the far tail (it converged
        warnings.simplefilter("ignore", integrate.IntegrationWarning)  # to rounding there)
        end = _window_end(alpha, N, theta, T, order, tol)
    ts = end / (k + 0.25)
    d = od.Laguerre(alpha=alpha, N=N, T=T, theta=theta)
    assert d.fir_window(ts, order=order, tol=tol)[1] == k + 1


@pytest.mark.parametrize(("alpha", "N", "theta", "order", "tol", "ts", "cells"), [
    # designs where the cumulative trapezoid was off (its count in the comment)
    (0.0, 0, "min-delay", 0, 1e-4, 2e-7, 92104),  # 92198
    (0.25, 2, "delay-free", 1, 1e-4, 2e-5, 1216),  # 1266: g' ~ u^-0.75 at lag 0
    (1.2, 1, 2.0, 2, 1e-3, 2.1e-5, 773),  # 809: g'' ~ u^-0.8
    (0.6, 3, "min-delay", 1, 1e-6, 2e-5, 1887),  # 1904
])
def test_fir_window_counts_where_the_trapezoid_was_off(alpha, N, theta, order, tol, ts, cells):
    T = 2e-3
    end = _window_end(alpha, N, theta, T, order, tol)
    assert math.ceil(end / ts) == cells and 0.05 < end / ts % 1 < 0.95
    d = od.Laguerre(alpha=alpha, N=N, T=T, theta=theta)
    assert d.fir_window(ts, order=order, tol=tol)[1] == cells


@pytest.mark.parametrize(("alpha", "N", "theta", "order", "tol", "ts"), [
    (0.5, 1, "min-delay", 1, 0.3, 1.3e-5),  # end 1.24 T between the sign changes 0.39, 5.19 T
    (2.5, 2, "delay-free", 2, 0.3, 1.3e-5),  # 1.92 T between 0.59 T and 2.43 T
])
def test_fir_window_end_between_sign_changes_of_the_kernel(alpha, N, theta, order, tol, ts):
    T = 1e-3
    end = _window_end(alpha, N, theta, T, order, tol)
    assert 0.05 < end / ts % 1 < 0.95
    d = od.Laguerre(alpha=alpha, N=N, T=T, theta=theta)
    assert d.fir_window(ts, order=order, tol=tol)[1] == math.ceil(end / ts)


def test_fir_window_tolerance_below_the_floor_is_the_floor_and_finite():
    # fir.from_dict asks for tol = 1e-300 (the longest window); the tail mass is resolved
    # down to 1e-280 of the total, the mass of |g| beyond u: Q(alpha + 1, u) for N = 0
    d = od.Laguerre(alpha=3, N=0, T=1.0)
    cells = d.fir_window(1e-2, order=0, tol=1e-300)[1]
    assert cells == d.fir_window(1e-2, order=0, tol=1e-280)[1]
    u = optimize.brentq(lambda x: special.gammaincc(4.0, x) / 1e-280 - 1.0, 500.0, 800.0,
                        xtol=1e-12)
    assert cells == math.ceil(u / 1e-2)


def test_fir_window_may_exceed_max_taps():
    # fir_window only counts (MAX_TAPS is enforced by the FIR design): 9.2e6 cells here
    from orthodiff._validation import MAX_TAPS

    _, cells = od.Laguerre(alpha=0, N=0, T=1.0).fir_window(1e-6, order=0, tol=1e-4)
    assert cells > MAX_TAPS
    # exactly ceil(-ln(tol) T / ts) = ceil(9210340.37): the former cumulative trapezoid left
    # its first grid step out of the distribution function and gave 9219727
    assert cells == math.ceil(-math.log(1e-4) / 1e-6) == 9210341


def test_fir_window_shorter_than_a_sample_has_one_cell():
    _, cells = od.Laguerre(alpha=0, N=0, T=1e-3).fir_window(1.0, order=0)
    assert cells == 1


def test_fir_window_too_long_is_refused():
    msg = (r"^the FIR window of Laguerre\(alpha=0.0, N=0, T=1e\+300, theta='min-delay'\) "
           r"\(T=1e\+300 s\) at ts=1e-300 s spans .* not a finite count")
    with pytest.raises(ValueError, match=msg):
        od.Laguerre(alpha=0, N=0, T=1e300).fir_window(1e-300, order=0)


# ------------------------------------------------------------------ IIR and state-variable filter

W_TEST = np.array([0.0, 3.0, 30.0, 150.0, 700.0, 2500.0])  # rad/s, below pi / 1e-3


@pytest.mark.parametrize(("method", "prewarp"), [(None, None), ("bilinear", 200.0),
                                                  ("zoh", None), ("backward_diff", None)])
@pytest.mark.parametrize("order", [0, 1, 2])
def test_to_iir_is_cont2discrete_of_the_closed_form_transfer_function(method, prewarp, order):
    alpha, N, theta, T, ts = 2, 1, "min-delay", 1e-2, 1e-3
    d = od.Laguerre(alpha=alpha, N=N, T=T, theta=theta)
    kw = {} if method is None else {"method": method}
    if prewarp is not None:
        kw["prewarp"] = prewarp
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # InexactHoldWarning for zoh (the hold is stated)
        f = d.to_iir(ts, order=order, **kw)
    assert f.order == order and f.method == (method or "bilinear") and f.prewarp == prewarp
    ref = discrete_reference(alpha, N, theta, T, order, ts, W_TEST, method or "bilinear", prewarp)
    got = f.frequency_response(W_TEST)
    np.testing.assert_allclose(got, ref, rtol=1e-8, atol=1e-10 * np.max(np.abs(ref)))


def test_to_iir_without_order_warns_naming_to_iir_and_smooths():
    d = od.Laguerre(alpha=2, N=0, T=1e-2)
    with pytest.warns(DeprecationWarning, match=r"^to_iir\(\): pass order= explicitly"):
        f = d.to_iir(1e-3)
    assert f.order == 0
    ref = discrete_reference(2, 0, "min-delay", 1e-2, 0, 1e-3, W_TEST)
    np.testing.assert_allclose(f.frequency_response(W_TEST), ref, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize(("kwargs", "orders", "method", "prewarp"), [
    ({}, (0, 1), "bilinear", None),
    ({"order": 2, "method": "zoh"}, (0, 1, 2), "zoh", None),
    ({"order": 3, "prewarp": 200.0}, (0, 1, 2, 3), "bilinear", 200.0),
    ({"order": 0, "method": "backward_diff"}, (0,), "backward_diff", None),
])
def test_state_variable_filter_outputs_are_cont2discrete_of_each_order(kwargs, orders, method,
                                                                        prewarp):
    alpha, N, theta, T, ts = 3, 1, "delay-free", 1e-2, 1e-3
    d = od.Laguerre(alpha=alpha, N=N, T=T, theta=theta)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = d.state_variable_filter(ts, **kwargs)
    assert s.orders == orders and s.method == method
    h = s.frequency_response(W_TEST)
    for row, k in enumerate(orders):
        ref = discrete_reference(alpha, N, theta, T, k, ts, W_TEST, method, prewarp)
        np.testing.assert_allclose(h[row], ref, rtol=1e-8, atol=1e-10 * np.max(np.abs(ref)),
                                   err_msg=f"order {k}")


def test_state_variable_filter_max_order_is_a_deprecated_spelling_of_order():
    d = od.Laguerre(alpha=3, N=1, T=1e-2)
    with pytest.warns(DeprecationWarning, match=r"max_order"):
        s = d.state_variable_filter(1e-3, max_order=2)
    assert s.orders == (0, 1, 2)
    np.testing.assert_allclose(s.frequency_response(W_TEST),
                               d.state_variable_filter(1e-3, order=2).frequency_response(W_TEST),
                               rtol=0, atol=0)
