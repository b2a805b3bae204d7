"""High-gain differentiator and ``design_svf`` facts the mutation run of ``discrete/svf.py``
found untested (docs/mutation/svf_design.md: the survivors of ``HighGainDifferentiator``,
``design_svf``, ``_c2d``, ``_pole_probe`` and the block kernel's group levels).

The references do not use the package's internals: the observer's matrices (3.24) are built
here from their definition (first column ``-a_k / T^k``, ones on the superdiagonal,
``b_k = a_k / T^k``) and its continuous responses are ``(sI - A)^-1 b`` by a dense solve; the
discrete responses are ``C (zI - A_d)^-1 B + D`` of the filter's matrices at
``z = exp(j w ts)``, and a state's delay is the low-frequency phase delay of that response;
the prewarped bilinear map is exact at ``w0`` (``s = j w0`` there); forward Euler maps the
pole ``-1/T`` to ``1 - ts/T``; the continuous solution of a constant input is
``expm(A t) x0 + A^-1 (expm(A t) - I) b`` (``scipy.linalg.expm``); the Hurwitz test is the
Routh-Hurwitz condition of a cubic; a Laguerre differentiator of ``N >= 1`` passes a ramp
exactly (its order-0 output is the ramp delayed by ``T theta``, order 1 its slope).
"""

from __future__ import annotations

import math
import re
import warnings

import numpy as np
import pytest
from scipy import linalg

import orthodiff as od
from orthodiff.discrete.svf import HighGainDifferentiator, design_svf

# ---------------------------------------------------------------------------- references


def _observer(n, T, a):
    """(3.24) from its definition: A, b (1-D)."""
    A = np.zeros((n, n))
    b = np.zeros(n)
    for k in range(n):
        A[k, 0] = -a[k] / T ** (k + 1)
        b[k] = a[k] / T ** (k + 1)
        if k + 1 < n:
            A[k, k + 1] = 1.0
    return A, b


def _continuous(A, b, w):
    """(jw I - A)^-1 b for every w: shape (n, len(w))."""
    n = A.shape[0]
    return np.stack([np.linalg.solve(1j * wk * np.eye(n) - A, b) for wk in w], axis=1)


def _discrete(s, w):
    """C (zI - A)^-1 B + D of the filter's matrices at z = exp(j w ts): (n_out, len(w))."""
    A, B, C, D = s.A, s.B, s.C, s.D
    n = A.shape[0]
    cols = []
    for wk in w:
        z = np.exp(1j * wk * s.ts)
        cols.append(C @ np.linalg.solve(z * np.eye(n) - A, B) + D)
    return np.stack(cols, axis=1)


def _phase_delays(s, w=0.01):
    """Low-frequency phase delay (s) of each output of order l: -angle(H / (jw)^l) / w."""
    H = _discrete(s, [w])[:, 0]
    return [float(-np.angle(H[r] / (1j * w) ** l) / w) for r, l in enumerate(s.orders)]


def _msg(text):
    return "^" + re.escape(text) + "$"


# ---------------------------------------------------------------------------- constructor


def test_high_gain_refusals_name_n_and_T():
    with pytest.raises(ValueError, match=_msg("n=0 must be an integer >= 1")):
        HighGainDifferentiator(n=0, T=1e-2)
    with pytest.raises(ValueError, match=_msg("T=0 must be > 0")):
        HighGainDifferentiator(n=2, T=0)
    with pytest.raises(ValueError, match=_msg("T=-1.0 must be > 0")):
        HighGainDifferentiator(n=2, T=-1.0)


def test_high_gain_stores_validated_python_numbers_and_n_binomials():
    hg = HighGainDifferentiator(n=np.int64(4), T=1)
    assert type(hg.n) is int and hg.n == 4
    assert type(hg.T) is float and hg.T == 1.0
    # the default polynomial (lambda + 1)^4: a_k = binom(4, k), exactly n of them
    assert hg.coefficients == (4.0, 6.0, 4.0, 1.0)
    assert all(type(a) is float for a in hg.coefficients)
    assert hg.binomial
    g = HighGainDifferentiator(n=2, T=1e-2, coefficients=[3, 2])
    assert g.coefficients == (3.0, 2.0) and all(type(a) is float for a in g.coefficients)


def test_high_gain_coefficient_refusals():
    with pytest.raises(ValueError, match=_msg("coefficients=(1.0,) must have n=2 entries")):
        HighGainDifferentiator(n=2, T=1e-2, coefficients=(1.0,))
    hurwitz = ("lambda^n + a_1 lambda^(n-1) + ... + a_n must be Hurwitz (all roots with "
               "negative real part)")
    # lambda^2 + 1: roots +-i on the imaginary axis, not Hurwitz
    with pytest.raises(ValueError, match=_msg(f"coefficients=(0.0, 1.0): {hurwitz}")):
        HighGainDifferentiator(n=2, T=1e-2, coefficients=(0.0, 1.0))


@pytest.mark.parametrize("a", [(1.0, 1.0, 0.9), (1.0, 1.0, 1.1), (2.0, 3.0, 5.5), (2.0, 3.0, 6.5)])
def test_high_gain_hurwitz_test_of_a_cubic_is_routh_hurwitz(a):
    # lambda^3 + a1 lambda^2 + a2 lambda + a3 is Hurwitz iff a1, a2, a3 > 0 and a1 a2 > a3
    hurwitz = all(v > 0 for v in a) and a[0] * a[1] > a[2]
    if hurwitz:
        assert HighGainDifferentiator(n=3, T=1e-2, coefficients=a).coefficients == a
    else:
        with pytest.raises(ValueError, match="must be Hurwitz"):
            HighGainDifferentiator(n=3, T=1e-2, coefficients=a)


def test_laguerre_equivalents_refusal_message():
    with pytest.raises(ValueError, match=_msg(
            "coefficients=(3.0, 2.0): Corollary 3.2 needs the characteristic polynomial "
            "(lambda + 1)^n, i.e. a_k = binom(n, k)")):
        HighGainDifferentiator(n=2, T=1e-2, coefficients=(3.0, 2.0)).laguerre_equivalents()


# ---------------------------------------------------------------------------- responses


def test_high_gain_frequency_response_shapes_values_and_zero_frequency():
    n, T = 3, 1e-2
    hg = HighGainDifferentiator(n=n, T=T)
    A, b = _observer(n, T, (3.0, 3.0, 1.0))
    w = np.array([[0.5, 20.0, 150.0], [400.0, 1e3, 3e3]])
    H = hg.frequency_response(w)
    assert H.shape == (n, 2, 3)
    np.testing.assert_allclose(H.reshape(n, -1), _continuous(A, b, w.ravel()), rtol=1e-8)
    assert hg.frequency_response(20.0).shape == (n,)
    # at w = 0 the first state passes f, the others (derivatives) are 0; no 1/s warning
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        H0 = hg.frequency_response([0.0])
    np.testing.assert_array_equal(H0[:, 0], [1.0, 0.0, 0.0])


def test_high_gain_frequency_response_names_w():
    try:
        np.asarray("abc", dtype=np.float64)
    except ValueError as exc:
        why = str(exc)
    with pytest.raises(ValueError, match=_msg(f"w must be an array of real numbers ({why})")):
        HighGainDifferentiator(n=2, T=1e-2).frequency_response("abc")


@pytest.mark.parametrize("a1", [1.0, 2.0, 0.5])
def test_high_gain_delay_of_one_state(a1):
    # n = 1: x' = (a1/T)(f - x), a first-order lag of delay T / a1 at low frequency
    T = 1e-2
    hg = HighGainDifferentiator(n=1, T=T, coefficients=(a1,))
    (tau,) = hg.delays()
    assert math.isclose(tau, T / a1, rel_tol=1e-12)
    wl = 1e-3
    A, b = _observer(1, T, (a1,))
    assert abs(-np.angle(_continuous(A, b, [wl])[0, 0]) / wl - tau) < 1e-9


# ---------------------------------------------------------------------------- simulate


@pytest.mark.parametrize("n", [1, 2, 3])
def test_high_gain_simulate_a_constant_input_closed_form(n):
    T = 0.1
    a = tuple(float(math.comb(n, k)) for k in range(1, n + 1))
    hg = HighGainDifferentiator(n=n, T=T)
    A, b = _observer(n, T, a)
    t = np.linspace(0.0, 1.0, 101)
    x0 = np.arange(1.0, n + 1.0)
    X = hg.simulate(t, np.full(t.size, 2.0), x0=x0)
    assert X.shape == (n, t.size)
    Ainv_b = np.linalg.solve(A, b)
    for k in (0, 7, 40, 100):
        E = linalg.expm(A * t[k])
        ref = E @ x0 + (E - np.eye(n)) @ Ainv_b * 2.0
        np.testing.assert_allclose(X[:, k], ref, rtol=1e-6, atol=1e-8)


def test_high_gain_simulate_names_t_and_f():
    try:
        np.asarray("x", dtype=np.float64)
    except ValueError as exc:
        why = str(exc)
    hg = HighGainDifferentiator(n=2, T=1e-2)
    with pytest.raises(ValueError, match=_msg(f"t must be an array of real numbers ({why})")):
        hg.simulate("x", [1.0, 2.0])
    with pytest.raises(ValueError, match=_msg(f"f must be an array of real numbers ({why})")):
        hg.simulate([0.0, 1.0], "x")


# ---------------------------------------------------------------------------- discretize


@pytest.mark.parametrize("method,prewarp", [("bilinear", None), ("bilinear", 300.0),
                                            ("euler", None), ("backward_diff", None),
                                            ("zoh", None), ("foh", None)])
def test_high_gain_discretize_records_and_delays(method, prewarp):
    n, T, ts = 3, 1e-2, 1e-3
    hg = HighGainDifferentiator(n=n, T=T)
    if method == "zoh":  # n = 3 states: zoh is exact up to order 1 only
        with pytest.warns(od.OrthodiffWarning, match="order=2 > 1"):
            s = hg.discretize(ts, method=method, prewarp=prewarp)
    else:
        s = hg.discretize(ts, method=method, prewarp=prewarp)
    assert s.method == method and s.prewarp == prewarp and s.orders == (0, 1, 2)
    assert s.differentiator is None
    A, b = _observer(n, T, (3.0, 3.0, 1.0))
    Ac, Bc, Cc, Dc = s.continuous
    np.testing.assert_array_equal(Ac, A)
    np.testing.assert_array_equal(Bc, b)
    np.testing.assert_array_equal(Cc, np.eye(n))
    np.testing.assert_array_equal(Dc, np.zeros(n))
    # Corollary 3.2: delay-free states 1..n-1, the last one delayed by n T
    np.testing.assert_allclose(s.continuous_delays, [0.0, 0.0, n * T], rtol=0, atol=1e-15)
    # each state's delay is the low-frequency phase delay of the discrete filter (to the
    # rounding of the derivative states' small responses); the hold of zoh shifts by ts/2
    # only to first order in ts, and its order-2 state leaks at low frequency (no delay)
    if method == "zoh":
        np.testing.assert_allclose(s.delays[:2], _phase_delays(s)[:2], rtol=0, atol=5e-5)
        assert math.isclose(s.delays[2], n * T + ts / 2, rel_tol=1e-12)
    else:
        np.testing.assert_allclose(s.delays, _phase_delays(s), rtol=0, atol=1e-7)


@pytest.mark.parametrize("method,n,leaks", [("zoh", 3, True), ("zoh", 2, False),
                                             ("foh", 4, True), ("foh", 3, False)])
def test_high_gain_hold_warning_when_the_hold_leaks(method, n, leaks):
    """zoh reproduces ramps, foh parabolas (as design_svf warns); the state of order n-1 of
    t^(n-1) is then off (n-1)! by far more than the bilinear filter's error (no warning
    before session 6)."""
    hg = HighGainDifferentiator(n=n, T=1e-2)
    ts = 1e-3
    if not leaks:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            hg.discretize(ts, method=method)
        return
    limit = {"zoh": 1, "foh": 2}[method]
    with pytest.warns(od.OrthodiffWarning) as rec:
        s = hg.discretize(ts, method=method)
    assert [str(r.message) for r in rec] == [
        f"method={method!r} with order={n - 1} > {limit} is not exact on polynomials of "
        f"degree {n - 1} (the hold does not reproduce them): the order-{n - 1} estimate "
        "leaks at low frequencies. Use method='bilinear'"]
    assert not rec[0].filename.endswith("iir.py")
    t = np.arange(6000) * ts
    exact = float(math.factorial(n - 1))  # the (n-1)-th derivative of t^(n-1)
    err = abs(s.apply(t ** (n - 1))[n - 1, -1] - exact)
    err_bilinear = abs(hg.discretize(ts).apply(t ** (n - 1))[n - 1, -1] - exact)
    assert err > 1e-4 * exact and err > 1e3 * err_bilinear


def test_prewarped_discretisations_are_exact_at_w0():
    n, T, ts, w0 = 3, 1e-2, 1e-3, 700.0
    hg = HighGainDifferentiator(n=n, T=T)
    A, b = _observer(n, T, (3.0, 3.0, 1.0))
    s = hg.discretize(ts, prewarp=w0)
    np.testing.assert_allclose(_discrete(s, [w0]), _continuous(A, b, [w0]), rtol=1e-9)
    # without prewarp the bilinear map is off there (the test can fail)
    u = hg.discretize(ts)
    assert np.max(np.abs(_discrete(u, [w0]) - _continuous(A, b, [w0]))) > 1e-3
    # the Laguerre state-variable filter, the same map
    d = od.Laguerre(alpha=2, N=1, T=1e-2)
    f = design_svf(d, ts, order=2, prewarp=w0)
    Ac, Bc, Cc, Dc = f.continuous
    ref = Cc @ np.linalg.solve(1j * w0 * np.eye(Ac.shape[0]) - Ac, Bc) + Dc
    np.testing.assert_allclose(_discrete(f, [w0])[:, 0], ref, rtol=1e-9)
    np.testing.assert_allclose(f.delays, _phase_delays(f), rtol=0, atol=1e-7)


def test_high_gain_discretize_refusals():
    hg = HighGainDifferentiator(n=2, T=1e-2)
    with pytest.raises(ValueError, match=_msg("ts=0 must be > 0")):
        hg.discretize(0)
    with pytest.raises(ValueError, match=_msg(
            f"prewarp=4000.0 rad/s must be below the Nyquist frequency pi/ts={math.pi / 1e-3!r}"
            " rad/s")):
        hg.discretize(1e-3, prewarp=4000.0)


# ---------------------------------------------------------------------------- design_svf


def test_design_svf_defaults_to_order_1_bilinear():
    d = od.Laguerre(alpha=3, N=1, T=1e-2)
    s = design_svf(d, 1e-3)
    assert s.orders == (0, 1) and s.method == "bilinear" and s.prewarp is None
    np.testing.assert_allclose(s.delays, [d.T * d.theta] * 2, rtol=1e-12)


def test_design_svf_max_order_deprecation_message_and_caller():
    d = od.Laguerre(alpha=3, N=1, T=1e-2)
    with pytest.warns(DeprecationWarning) as rec:
        s = d.state_variable_filter(1e-3, max_order=1)
    assert s.orders == (0, 1)
    (w,) = [r for r in rec if r.category is DeprecationWarning]
    assert str(w.message) == "design_svf(max_order=...) is deprecated; use order=..."
    # attributed to a caller, never to the library's own warn line (the exact frame depends
    # on mutmut's trampoline, which adds one)
    assert not w.filename.endswith("svf.py")


def test_design_svf_forward_euler_pole_in_the_instability_warning():
    # forward Euler maps the pole -1/T to 1 - ts/T: -1.5 for ts = 2.5 T
    d = od.Laguerre(alpha=3, N=1, T=1e-2)
    with pytest.warns(od.OrthodiffWarning) as rec:
        design_svf(d, 2.5e-2, order=1, method="euler")
    msgs = [str(r.message) for r in rec if r.category.__name__ == "UnstableIIRWarning"]
    assert msgs == ["method='euler' with T/ts=0.4 gives the pole -1.5 on or outside the unit "
                    "circle: the discrete filter is unstable (forward Euler needs ts < 2 T); "
                    "use method='bilinear' or a smaller ts"]
    # ts = 1.5 T: pole -0.5, stable, no instability warning (aliasing only)
    with pytest.warns(od.OrthodiffWarning) as rec:
        design_svf(d, 1.5e-2, order=1, method="euler")
    assert [r.category.__name__ for r in rec] == ["AliasingWarning"]


def test_design_svf_refusals_name_ts_and_the_order_rule():
    d = od.Laguerre(alpha=1, N=1, T=1e-2)
    with pytest.raises(ValueError, match=_msg("ts=0 must be > 0")):
        design_svf(d, 0, order=1)
    with pytest.raises(ValueError, match=_msg(
            "order=2 must not exceed alpha=1.0: the state-variable filter (3.21)-(3.22a) of a "
            "Laguerre differentiator gives the orders 0..alpha (alpha > n-1)")):
        design_svf(d, 1e-3, order=2)


def test_design_svf_hold_warning_of_zoh_above_order_1():
    d = od.Laguerre(alpha=3, N=1, T=1e-2)
    with pytest.warns(od.OrthodiffWarning) as rec:
        s = design_svf(d, 1e-3, order=2, method="zoh")
    assert [str(r.message) for r in rec] == [
        "method='zoh' with order=2 > 1 is not exact on polynomials of degree 2 (the hold does "
        "not reproduce them): the order-2 estimate leaks at low frequencies. Use "
        "method='bilinear'"]
    # the leak it warns of: the order-2 output of t^2 is off 2 (bilinear: exact)
    t = np.arange(4000) * 1e-3
    assert abs(s.apply(t**2)[2, -1] - 2.0) > 5e-4
    assert abs(design_svf(d, 1e-3, order=2).apply(t**2)[2, -1] - 2.0) < 1e-6
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        design_svf(d, 1e-3, order=1, method="zoh")


# ---------------------------------------------------------------------------- block kernel


def test_ramp_through_three_group_levels_is_exact():
    """More than 32^4 samples: the block states pass through the deepest group level (blocks
    of 32 samples, groups of 32 blocks, groups of those, and of those)."""
    d = od.Laguerre(alpha=1, N=1, T=2e-2)
    ts = 1e-3
    s = design_svf(d, ts, order=1)
    n = 32**4 + 5000
    t = np.arange(n) * ts
    y = 3.0 + 0.25 * t
    out = s.apply(y)
    tau = d.T * d.theta
    k = np.r_[np.arange(2000, n, 97_001), n - 1]
    np.testing.assert_allclose(out[0, k], 3.0 + 0.25 * (t[k] - tau), rtol=1e-10)
    np.testing.assert_allclose(out[1, k], 0.25, rtol=1e-8)


def _direct(A, B, C, D, x):
    """z[k+1] = A z[k] + B x[k], out[k] = C z[k] + D x[k], sample by sample."""
    z = np.zeros(A.shape[0])
    out = np.empty((C.shape[0], x.size))
    for k, v in enumerate(x):
        out[:, k] = C @ z + D * v
        z = A @ z + B * v
    return out


def test_filter_whose_far_powers_grow_has_one_group_level():
    """A Jordan block ``[[r, c], [0, r]]``, r just below 1: ``||A^k|| ~ k c`` stays below 1e2
    over a block (groups of 32 blocks) but passes 1e3 over 32 groups, so the block states
    take one group level and then go group by group; the output is the direct recursion's."""
    r, c = 1.0 - 1e-9, 3.0
    A = np.array([[r, c], [0.0, r]])
    B = np.array([0.5, 1.0])
    C = np.array([[1.0, 0.0], [0.0, 1.0]])
    D = np.array([0.0, 0.25])
    s = od.StateVariableFilter(A=A, B=B, C=C, D=D, ts=1.0, orders=(0, 1), delays=(0.0, 0.0))
    x = np.sin(0.01 * np.arange(3000)) + 0.1
    ref = _direct(A, B, C, D, x)
    out = s.apply(x)
    scale = np.max(np.abs(ref), axis=1, keepdims=True)
    assert np.max(np.abs(out - ref) / scale) < 1e-10


def test_group_size_of_a_transition_whose_powers_overflow_is_0_silently():
    # ||T^k|| passes 1e308 at k = 4 (inf, then inf - inf = nan): no overflow warning, no groups
    T = 1e90 * np.array([[1.0, 1.0], [1.0, -1.0]])
    from orthodiff.discrete.svf import _group_size

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert _group_size(T) == 0


def test_svf_warnings_point_at_the_callers_line():
    """Caller attribution (mutmut's trampoline adds frames: to be deselected under mutmut,
    CALLER_ATTRIBUTION_TESTS of tools/mutation.py)."""
    with pytest.warns(od.OrthodiffWarning) as rec:
        HighGainDifferentiator(n=3, T=1e-2).discretize(1e-3, method="zoh")
    assert [r.filename for r in rec] == [__file__]
    d = od.Laguerre(alpha=3, N=1, T=1e-2)
    with pytest.warns(DeprecationWarning) as rec:
        d.state_variable_filter(1e-3, max_order=1)
    assert [r.filename for r in rec] == [__file__]
    with pytest.warns(od.OrthodiffWarning) as rec:
        d.state_variable_filter(2.5e-2, order=1, method="euler")
    assert {r.filename for r in rec} == {__file__}
