"""State-variable filter facts the mutation run of ``discrete/svf.py`` found untested
(docs/mutation/svf_filter.md: the survivors in the methods of ``StateVariableFilter`` and
``SVFStream``).

Every reference is independent of the package's block kernel: outputs by ``scipy.signal.dlsim``
or a plain numpy loop over the state equations, steady states as the limit of that loop
under a constant input, discrete responses by ``scipy.signal.ss2tf`` + ``freqz``, continuous
ones by ``ss2tf`` + ``freqs`` or the closed form ``(i w)^l / (1 + i w T)^3`` of the Laguerre
design ``alpha = 2, N = 0`` (whose continuous system ``(3.21)`` is written out below), J (3.12)
by ``scipy.integrate.quad``, the cost by counting entries, and documents written by hand.
"""

from __future__ import annotations

import copy
import math
import re
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import integrate, signal

import orthodiff as od
from orthodiff.discrete.iir import UnstableIIRWarning
from orthodiff.discrete.svf import StateVariableFilter, SVFStream

HINT = ('set "method": "custom" to load matrices that do not come from the design, or design '
        "the filter again")


def full(msg: str) -> str:
    return "^" + re.escape(msg) + "$"


def _small(**kw) -> StateVariableFilter:
    """One state, one output: h = [4, 1, 0.5, 0.25, ...], l1 gain 6 (a hand filter)."""
    args = {"A": [[0.5]], "B": [1.0], "C": [[1.0]], "D": [4.0], "ts": 0.1, "orders": (0,),
            "delays": (0.0,)}
    args.update(kw)
    return StateVariableFilter(**args)


def _two() -> StateVariableFilter:
    """Two states, two outputs, a hand filter with zeros in known places."""
    return StateVariableFilter(A=[[0.5, 0.0], [0.1, 0.25]], B=[1.0, 0.0],
                               C=[[1.0, 0.0], [0.0, 2.0]], D=[0.0, 0.1], ts=0.1,
                               orders=(0, 1), delays=(0.1, 0.1))


def _hand_doc(**kw) -> dict:
    d = {"type": "svf", "A": [[0.5, 0.0], [0.1, 0.25]], "B": [1.0, 0.0],
         "C": [[1.0, 0.0], [0.0, 2.0]], "D": [0.0, 0.1], "ts": 0.1, "orders": [0, 1],
         "delays": [0.1, 0.1]}
    d.update(kw)
    return d


T = 1e-2
#: the continuous system (3.21) of Laguerre(alpha=2, N=0, T=1e-2), state scaled by T:
#: x1 = y filtered by 1/(1 + sT)^3, x2 = T x1', x3 = T^2 x1''
AC = np.array([[0.0, 1 / T, 0.0], [0.0, 0.0, 1 / T], [-1 / T, -3 / T, -3 / T]])
BC = np.array([0.0, 0.0, 1 / T])


def _laguerre(ts=1e-3, method="bilinear", prewarp=None) -> StateVariableFilter:
    return od.Laguerre(alpha=2, N=0, T=T).state_variable_filter(ts, order=1, method=method,
                                                               prewarp=prewarp)


def _hc(w, order):
    """Closed form of the continuous order-``order`` output: (i w)^l / (1 + i w T)^3."""
    w = np.asarray(w, dtype=float)
    return (1j * w) ** order / (1.0 + 1j * w * T) ** 3


def _dlsim(f, x, z0=None):
    """Outputs (n_outputs, n) by scipy.signal.dlsim of (A, B, C, D)."""
    sys = (f.A, f.B[:, None], f.C, f.D[:, None], f.ts)
    _, y, _ = signal.dlsim(sys, np.asarray(x, dtype=float)[:, None],
                           x0=None if z0 is None else np.asarray(z0))
    return y.T


def _limit(A, B, x0, steps=1500):
    """The state a constant input x0 drives the loop z <- A z + B x0 to."""
    z = np.zeros(len(B))
    for _ in range(steps):
        z = A @ z + B * x0
    return z


def _freqz(f, w, row):
    num, den = signal.ss2tf(f.A, f.B[:, None], f.C[row:row + 1], f.D[row:row + 1])
    return signal.freqz(num[0], den, worN=np.asarray(w, dtype=float) * f.ts)[1]


# ------------------------------------------------------------------ steady state, streams


def test_steady_state_is_the_limit_of_a_constant_input():
    f = _laguerre()
    np.testing.assert_allclose(f.steady_state(3.0), _limit(f.A, f.B, 3.0), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(_two().steady_state(-2.0),
                               _limit(_two().A, _two().B, -2.0), rtol=1e-12)


def test_reset_to_x0_starts_from_the_steady_state_of_x0():
    f = _laguerre()
    s = f.stream()
    s.step(1.0)
    s.reset(3.0)
    assert s.samples_seen == 0
    np.testing.assert_allclose(s.state, _limit(f.A, f.B, 3.0), rtol=1e-9, atol=1e-12)
    # and the outputs continue from there: y = 3, y' = 0 (a constant in steady state)
    np.testing.assert_allclose(s.step(3.0), [3.0, 0.0], rtol=0, atol=1e-9)


def test_a_stream_built_directly_starts_at_rest_and_raises_on_nan():
    f = _small()
    s = SVFStream(f)  # the defaults: initial="zero", nan_policy="raise"
    assert s.initial == "zero" and s.nan_policy == "raise"
    np.testing.assert_array_equal(s.state, [0.0])
    assert s.step(2.0).tolist() == [8.0]          # D x with the state at rest
    with pytest.raises(ValueError, match=full(
            "sample 1 of the stream is nan; clean the data or create the stream with "
            "nan_policy='propagate'")):
        s.step(math.nan)


def test_stream_option_messages_name_the_option():
    with pytest.raises(ValueError, match=full("initial='hot' must be one of ('zero', 'steady')")):
        SVFStream(_small(), initial="hot")
    with pytest.raises(ValueError, match=full(
            "nan_policy='skip' must be one of ('raise', 'propagate')")):
        SVFStream(_small(), nan_policy="skip")


def _overflow(what):
    # l1 gain of h = [4, 1, 1/2, 1/4, ...] is 6; float64 max / 6 = 2.996e307
    return (f"{what} has samples up to 1e+308 in magnitude and the filter outputs overflow "
            f"float64: the filter amplifies by up to 6 (the l1 norm of its impulse response), "
            f"so |{what}| below 3e+307 keeps every output finite; rescale {what} (e.g. change "
            "its units)")


def test_an_overflowing_step_is_the_documented_error_and_keeps_the_state():
    s = _small().stream()
    s.step(1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # numpy's overflow in D * x
        with pytest.raises(ValueError, match=full(_overflow("x"))):
            s.step(1e308)
    assert s.state.tolist() == [1.0] and s.samples_seen == 1
    assert s.step(0.0).tolist() == [1.0]


def test_an_overflowing_chunk_is_the_documented_error_and_no_numpy_warning():
    s = _small().stream()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # over= and invalid= of numpy are silenced
        with pytest.raises(ValueError, match=full(_overflow("chunk"))):
            s.process(np.full(40, 1e308))
        with pytest.raises(ValueError, match=full(_overflow("y"))):
            _small().apply_chunk(np.full(40, 1e308))
    assert s.samples_seen == 0 and s.state.tolist() == [0.0]


def test_process_counts_samples_across_chunks_and_names_the_record_sample():
    f = _laguerre()
    s = f.stream()
    x = np.sin(0.01 * np.arange(15))
    out = np.concatenate([s.process(x[:10]), s.process(x[10:])], axis=1)
    assert s.samples_seen == 15
    np.testing.assert_allclose(out, _dlsim(f, x), rtol=1e-9, atol=1e-12)
    with pytest.raises(ValueError, match=full(
            "sample 17 of the stream (chunk[2]) is nan; clean the data or create the stream "
            "with nan_policy='propagate'")):
        s.process(np.array([1.0, 2.0, np.nan]))


def test_a_nan_inside_a_propagating_chunk_counts_every_sample():
    f = _laguerre()
    s = f.stream(nan_policy="propagate")
    x = np.cos(0.02 * np.arange(10))
    x[4] = np.nan
    out = s.process(x)
    assert s.samples_seen == 10
    np.testing.assert_allclose(out[:, :4], _dlsim(f, x[:4]), rtol=1e-9, atol=1e-12)
    assert np.isnan(out[:, 4:]).all()
    assert np.isnan(s.process(np.ones(3))).all() and s.samples_seen == 13


# ------------------------------------------------------------------ apply_chunk (_chunk)


@given(cut=st.integers(1, 69), steady=st.booleans())
def test_chunks_equal_dlsim_of_the_state_equations(cut, steady):
    f = _laguerre()
    y = np.stack([np.sin(0.03 * np.arange(70)), 1.0 + 0.01 * np.arange(70)])
    kw = {"initial": "steady"} if steady else {}
    a, s = f.apply_chunk(y[:, :cut], **kw)
    b, _ = f.apply_chunk(y[:, cut:], s)
    got = np.concatenate([a, b], axis=-1)
    assert got.shape == (2, 2, 70)
    for lane in range(2):
        z0 = _limit(f.A, f.B, y[lane, 0]) if steady else None
        np.testing.assert_allclose(got[:, lane], _dlsim(f, y[lane], z0), rtol=1e-9,
                                   atol=1e-9)


def test_chunks_of_3d_input_keep_the_lanes():
    f = _laguerre()
    y = np.cos(0.05 * np.arange(2 * 3 * 40)).reshape(2, 3, 40)
    a, s = f.apply_chunk(y[..., :25])
    b, _ = f.apply_chunk(y[..., 25:], s)
    assert a.shape == (2, 2, 3, 25) and b.shape == (2, 2, 3, 15)
    got = np.concatenate([a, b], axis=-1)
    for i in range(2):
        for j in range(3):
            np.testing.assert_allclose(got[:, i, j], _dlsim(f, y[i, j]), rtol=1e-9, atol=1e-12)


def test_apply_chunk_messages():
    f = _small()
    with pytest.raises(ValueError, match=full("initial='hot' must be one of ('zero', 'steady')")):
        f.apply_chunk(np.ones(5), initial="hot")
    out, s = f.apply_chunk(np.ones(10))
    assert out.shape == (1, 10)
    np.testing.assert_allclose(out, _dlsim(f, np.ones(10)), rtol=1e-12)
    with pytest.raises(ValueError, match=full(
            "y contains NaN or inf (first at sample 13 of the record, index (3,) of the chunk "
            "with time last); clean the data or pass nan_policy='propagate'")):
        f.apply_chunk(np.array([1.0, 1.0, 1.0, np.nan]), s)  # nan_policy="raise" by default


# ------------------------------------------------------------------ frequency responses


def test_frequency_response_is_that_of_the_transfer_functions_and_keeps_the_shape_of_w():
    f = _laguerre()
    w = np.array([[10.0, 200.0, 1500.0], [50.0, 700.0, 3000.0]])
    h = f.frequency_response(w)
    assert h.shape == (2, 2, 3)
    for r in range(2):
        np.testing.assert_allclose(h[r].ravel(), _freqz(f, w.ravel(), r), rtol=1e-8, atol=1e-12)
    h0 = f.frequency_response(200.0)
    assert h0.shape == (2,)
    np.testing.assert_allclose(h0, [_freqz(f, [200.0], r)[0] for r in range(2)], rtol=1e-8)
    with pytest.raises(ValueError, match=r"^w must be an array of real numbers \(.+\)$"):
        f.frequency_response("abc")


def test_continuous_frequency_response_with_a_feedthrough_is_that_of_scipy():
    Ac = np.array([[-2.0, 1.0], [0.0, -5.0]])
    Bc = np.array([0.0, 1.0])
    Cc = np.array([[3.0, 0.0], [0.0, 1.0]])
    Dc = np.array([0.5, -0.25])
    f = _small(C=[[1.0], [2.0]], D=[0.0, 0.0], orders=(0, 1), delays=(0.0, 0.0),
               continuous=(Ac, Bc, Cc, Dc))
    w = np.array([[0.0, 1.0], [7.0, 40.0]])
    h = f.continuous_frequency_response(w)
    assert h.shape == (2, 2, 2)
    for r in range(2):
        num, den = signal.ss2tf(Ac, Bc[:, None], Cc[r:r + 1], Dc[r:r + 1])
        np.testing.assert_allclose(h[r].ravel(), signal.freqs(num[0], den, worN=w.ravel())[1],
                                   rtol=1e-12)
    assert f.continuous_frequency_response(0.0).tolist() == [0.5 + 0.3 + 0j, -0.25 + 0.2 + 0j]
    with pytest.raises(ValueError, match=r"^w must be an array of real numbers \(.+\)$"):
        f.continuous_frequency_response("abc")
    with pytest.raises(ValueError, match=full("this filter carries no continuous parent system")):
        _small().continuous_frequency_response(1.0)


def test_the_continuous_parent_is_the_laguerre_closed_form():
    f = _laguerre()
    w = np.array([0.0, 30.0, 100.0, 900.0])
    h = f.continuous_frequency_response(w)
    d = od.Laguerre(alpha=2, N=0, T=T)
    for r in range(2):
        np.testing.assert_allclose(h[r], _hc(w, r), rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(h[r], d.frequency_response(w, r), rtol=1e-12, atol=1e-15)


# ------------------------------------------------------------------ J (3.12)


def _j_quad(f, r, omega, delay_shift):
    """J of output r on [0, omega] by quad: the discrete response (freqz) aligned by
    exp(i w shift) against the closed form of the continuous one."""
    def err(w):
        return abs(_freqz(f, [w], r)[0] * np.exp(1j * w * delay_shift) - _hc(w, r)) ** 2

    def ref(w):
        return abs(_hc(w, r)) ** 2

    num = integrate.quad(err, 0.0, omega, limit=400, epsabs=0, epsrel=1e-10)[0]
    den = integrate.quad(ref, 0.0, omega, limit=400, epsabs=0, epsrel=1e-10)[0]
    return num / den


@pytest.mark.parametrize("method", ["bilinear", "euler"])
def test_error_norms_with_omega_are_the_quadrature_of_the_definition(method):
    ts = 1e-3
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", od.OrthodiffWarning)
        f = _laguerre(ts, method)
    # the documented delays: one 3T for bilinear; forward Euler shifts order l by -l ts / 2
    shifts = [0.0, 0.0] if method == "bilinear" else [0.0, -ts / 2]
    np.testing.assert_allclose(np.array(f.delays) - 3 * T, shifts, rtol=0, atol=1e-15)
    omega = 1200.0
    ref = [_j_quad(f, r, omega, shifts[r]) for r in range(2)]
    np.testing.assert_allclose(f.error_norms(db=False, omega=omega), ref, rtol=1e-6)
    np.testing.assert_allclose(f.error_norms(omega=omega), 10 * np.log10(ref), rtol=1e-6)
    assert f.error_norm(db=False, omega=omega, order=1) == pytest.approx(ref[1], rel=1e-6)
    assert f.error_norm(omega=omega, order=0) == pytest.approx(10 * math.log10(ref[0]),
                                                               rel=1e-6)


def test_error_norm_messages():
    f = _laguerre()
    with pytest.raises(ValueError, match=full("omega=-1.0 must be > 0")):
        f.error_norm(omega=-1.0)
    with pytest.raises(ValueError, match=full("omega=0 must be > 0")):
        f.error_norms(omega=0)
    for fn in (_small().error_norm, _small().error_norms):
        with pytest.raises(ValueError, match=full(
                "this filter carries no continuous parent system")):
            fn()
    z = np.zeros((1, 1))
    dead = _small(continuous=(-np.ones((1, 1)), np.ones(1), z, np.zeros(1)),
                  continuous_delays=(0.0,))
    with pytest.raises(ValueError, match=full(
            "the continuous response of the state-variable filter vanishes or is not finite "
            "on [0, omega=31.41592653589793]; J (3.12) is undefined")):
        dead.error_norm()


def test_an_exact_realisation_has_j_zero_and_minus_inf_db_without_a_warning():
    # a pure gain of 1 in both: hd = hc = 1 at every frequency
    f = StateVariableFilter(A=[[0.0]], B=[0.0], C=[[0.0]], D=[1.0], ts=0.1, orders=(0,),
                            delays=(0.0,), continuous=([[-1.0]], [0.0], [[0.0]], [1.0]),
                            continuous_delays=(0.0,))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert f.error_norm(db=False) == 0.0
        assert f.error_norm() == -math.inf
        assert f.error_norms().tolist() == [-math.inf]


# ------------------------------------------------------------------ cost


def test_cost_counts_the_entries_by_hand():
    c = _two().cost()
    # [A B] rows [0.5 0 | 1], [0.1 0.25 | 0]; [C D] rows [1 0 | 0], [0 2 | 0.1]
    assert (c.multiplications, c.additions, c.coefficients, c.past_inputs,
            c.past_outputs) == (7, 3, 7, 0, 2)
    z = StateVariableFilter(A=[[0.0, 0.0], [0.0, 0.5]], B=[0.0, 0.0], C=[[0.0, 1.0]], D=[0.0],
                            ts=1.0, orders=(1,), delays=(0.0,)).cost()
    assert (z.multiplications, z.additions) == (2, 0)  # a zero row costs no addition


@given(st.lists(st.sampled_from([0.0, 0.0, 0.5, -1.0]), min_size=12, max_size=12))
def test_cost_is_one_multiplication_per_nonzero_and_one_addition_fewer_per_row(v):
    A, B, C, D = np.reshape(v[:9], (3, 3)), v[9:12], [[1.0, 0.0, 2.0]], [0.0]
    c = StateVariableFilter(A=A, B=B, C=C, D=D, ts=1.0, orders=(0,), delays=(0.0,)).cost()
    rows = [list(A[i]) + [B[i]] for i in range(3)] + [[1.0, 0.0, 2.0, 0.0]]
    nnz = [sum(1 for e in row if e != 0) for row in rows]
    assert c.multiplications == c.coefficients == sum(nnz)
    assert c.additions == sum(max(k - 1, 0) for k in nnz)
    assert c.past_inputs == 0 and c.past_outputs == 3


# ------------------------------------------------------------------ to_dict / from_dict


def test_to_dict_is_the_document_written_by_hand():
    f = StateVariableFilter(A=[[0.5, 0.0], [0.1, 0.25]], B=[1.0, 0.0],
                            C=[[1.0, 0.0], [0.0, 2.0]], D=[0.0, 0.1], ts=0.1, orders=(0, 1),
                            delays=(0.1, 0.1), prewarp=3)
    assert f.to_dict() == {
        "type": "svf", "format_version": 1,
        "A": [[0.5, 0.0], [0.1, 0.25]], "B": [1.0, 0.0], "C": [[1.0, 0.0], [0.0, 2.0]],
        "D": [0.0, 0.1], "ts": 0.1, "orders": [0, 1], "delays": [0.1, 0.1],
        "method": "custom", "prewarp": 3.0, "continuous": None, "continuous_delays": None,
        "differentiator": None}
    assert isinstance(f.to_dict()["prewarp"], float)
    g = _small(continuous=([[-1.0]], [2.0], [[3.0]], [0.0]), continuous_delays=(0.5,))
    d = g.to_dict()
    assert d["continuous"] == [[[-1.0]], [2.0], [[3.0]], [0.0]]
    assert d["continuous_delays"] == [0.5] and d["prewarp"] is None


def test_a_hand_written_custom_document_loads_with_its_defaults():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        f = StateVariableFilter.from_dict(_hand_doc())
        g = StateVariableFilter.from_dict(_hand_doc(method="custom", prewarp=None,
                                                    continuous=None, continuous_delays=None))
    for x in (f, g):
        assert x.method == "custom" and x.prewarp is None and x.continuous is None
        assert x.continuous_delays is None and x.differentiator is None
        assert x.A.tolist() == [[0.5, 0.0], [0.1, 0.25]] and x.B.tolist() == [1.0, 0.0]
        assert x.C.tolist() == [[1.0, 0.0], [0.0, 2.0]] and x.D.tolist() == [0.0, 0.1]
        assert x.ts == 0.1 and x.orders == (0, 1) and x.delays == (0.1, 0.1)
    h = StateVariableFilter.from_dict(_hand_doc(
        prewarp=2.5, continuous=[[[-1.0, 0.0], [0.0, -2.0]], [1.0, 1.0], [[1.0, 0.0], [0.0, 1.0]],
                                 [0.0, 0.5]], continuous_delays=[0.25, 0.5]))
    assert h.prewarp == 2.5 and h.continuous_delays == (0.25, 0.5)
    assert [m.tolist() for m in h.continuous] == [[[-1.0, 0.0], [0.0, -2.0]], [1.0, 1.0],
                                                  [[1.0, 0.0], [0.0, 1.0]], [0.0, 0.5]]


@pytest.mark.parametrize("change,msg", [
    ({"orders": "x"}, "svf: orders='x' must be a list of numbers"),
    ({"orders": [0, -1]}, "svf: orders[1]=-1 must be an integer in [0, 64]"),
    ({"method": "bogus"}, "svf: method='bogus' must be one of ('bilinear', 'euler', "
                          "'backward_diff', 'zoh', 'foh', 'custom')"),
    ({"A": "x"}, "svf: A='x' must be a non-empty list of rows"),
    ({"B": "x"}, "svf: B='x' must be a list of numbers"),
    ({"C": "x"}, "svf: C='x' must be a non-empty list of rows"),
    ({"D": "x"}, "svf: D='x' must be a list of numbers"),
    ({"ts": "x"}, "svf: ts='x' must be a finite number"),
    ({"delays": "x"}, "svf: delays='x' must be a list of numbers"),
    ({"continuous_delays": "x"}, "svf: continuous_delays='x' must be a list of numbers"),
    ({"prewarp": "x"}, "svf: prewarp='x' must be a finite number"),
    ({"continuous": [[[0.0]], [1.0], [[1.0]]]},
     "svf: continuous must be null or the list [A, B, C, D] of the continuous system"),
    ({"continuous": "ABCD"},
     "svf: continuous must be null or the list [A, B, C, D] of the continuous system"),
    ({"continuous": ["x", [1.0], [[1.0]], [0.0]]},
     "svf continuous: A='x' must be a non-empty list of rows"),
    ({"continuous": [[[0.0]], "x", [[1.0]], [0.0]]},
     "svf continuous: B='x' must be a list of numbers"),
    ({"continuous": [[[0.0]], [1.0], "x", [0.0]]},
     "svf continuous: C='x' must be a non-empty list of rows"),
    ({"continuous": [[[0.0]], [1.0], [[1.0]], "x"]},
     "svf continuous: D='x' must be a list of numbers"),
    ({"orders": list(range(65)) + [0]}, "svf: orders has 66 entries; it must have 1 to 65"),
])
def test_from_dict_messages_name_the_entry(change, msg):
    with pytest.raises(ValueError, match=full(msg)):
        StateVariableFilter.from_dict(_hand_doc(**change))


def test_the_largest_number_of_outputs_loads():
    # LIMITS["order"] = 64: the orders 0..64, 65 output rows
    f = StateVariableFilter.from_dict(_hand_doc(
        A=[[0.5]], B=[1.0], C=[[1.0]] * 65, D=[0.0] * 65, orders=list(range(65)),
        delays=[0.0] * 65))
    assert f.n_outputs == 65 and f.order == 64


@pytest.mark.parametrize("A,radius", [([[1.0]], "1"), ([[1.5]], "1.5"), ([[-1.0]], "1")])
def test_an_unstable_document_warns_naming_the_radius(A, radius):
    msg = (f"the loaded state-variable filter has an eigenvalue of A of magnitude {radius} on "
           "or outside the unit circle: it is unstable (its output grows without bound); "
           "design it again with method='bilinear' or a smaller ts")
    with pytest.warns(UnstableIIRWarning, match=full(msg)):
        StateVariableFilter.from_dict(_hand_doc(A=A, B=[1.0], C=[[1.0]], D=[0.0], orders=[0],
                                                delays=[0.0]))


def test_a_zero_a_matrix_loads_without_any_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        f = StateVariableFilter.from_dict(_hand_doc(A=[[0.0, 0.0], [0.0, 0.0]]))
    assert f.stable and f.A.tolist() == [[0.0, 0.0], [0.0, 0.0]]


# designed documents: the matrices must come from the stored design


def _designed_doc(**kw) -> dict:
    d = _laguerre().to_dict()
    d.update(kw)
    return d


def test_a_prewarped_design_round_trips_and_is_exact_at_the_prewarp_frequency():
    w0 = 800.0
    d = _laguerre(prewarp=w0).to_dict()
    assert d["prewarp"] == w0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        f = StateVariableFilter.from_dict(d)
    assert f.prewarp == w0 and f.A.tolist() == d["A"]
    # the bilinear map with prewarp is exact at w0: the discrete order-l response there is the
    # continuous (i w0)^l / (1 + i w0 T)^3, delay-free alignment apart
    for r in range(2):
        assert _freqz(f, [w0], r)[0] == pytest.approx(_hc(w0, r), rel=1e-9)


def test_a_design_with_alpha_zero_round_trips():
    d = od.Laguerre(alpha=0, N=0, T=T).state_variable_filter(1e-3, order=0).to_dict()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        f = StateVariableFilter.from_dict(d)
    assert f.n_states == 1 and f.A.tolist() == d["A"]
    # 1/(1 + sT) by the bilinear map: pole (1 - ts/2T) / (1 + ts/2T)
    assert f.A[0, 0] == pytest.approx((1 - 0.05) / (1 + 0.05), rel=1e-14)


def test_a_designed_document_without_its_continuous_parts_loads():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        f = StateVariableFilter.from_dict(_designed_doc(continuous=None, continuous_delays=None))
    assert f.continuous is None and f.continuous_delays is None and f.method == "bilinear"


def test_a_custom_document_keeps_matrices_that_differ_from_its_design():
    d = _designed_doc(method="custom")
    d["A"][0][0] += 1e-3
    f = StateVariableFilter.from_dict(d)
    assert f.method == "custom" and f.A[0, 0] == d["A"][0][0]
    assert f.differentiator == od.Laguerre(alpha=2, N=0, T=T)


def test_a_designed_document_needs_its_method():
    d = _designed_doc()
    del d["method"]
    with pytest.raises(ValueError, match=full(
            'svf: a document with a differentiator needs its "method" (the realisation is '
            'checked against the design; "custom" for data that do not come from it)')):
        StateVariableFilter.from_dict(d)


@pytest.mark.parametrize("design,shown", [
    (od.Jacobi(alpha=2, beta=2, N=0, T=T),
     "Jacobi(alpha=2.0, beta=2.0, N=0, T=0.01, theta='min-delay')"),
    (od.Hermite(N=0, T=T, mu=1.0), "Hermite(N=0, T=0.01, mu=1.0, theta='min-delay')"),
    (od.Laguerre(alpha=2.5, N=0, T=T), "Laguerre(alpha=2.5, N=0, T=0.01, theta='min-delay')"),
])
def test_a_design_without_a_state_variable_realisation_is_refused(design, shown):
    with pytest.raises(ValueError, match=full(
            f"svf: the stored design {shown} has no state-variable realisation (a Laguerre "
            f"design with integer alpha); {HINT}")):
        StateVariableFilter.from_dict(_designed_doc(differentiator=design.to_dict()))


def test_the_number_of_states_and_the_orders_must_fit_the_design():
    with pytest.raises(ValueError, match=full(
            f"svf: the stored design has 4 states (alpha + N + 1), the stored A has 3; {HINT}")):
        StateVariableFilter.from_dict(_designed_doc(
            differentiator=od.Laguerre(alpha=2, N=1, T=T).to_dict()))
    with pytest.raises(ValueError, match=full(
            f"svf: orders=[1, 2] must be 0..2 for a filter designed from a Laguerre design; "
            f"{HINT}")):
        StateVariableFilter.from_dict(_designed_doc(orders=[1, 2]))


def _mismatch(key):
    return (r"^svf: the stored " + re.escape(key) + r"=\[.+ is not what the stored design "
            r"realises \(\[.+, relative difference [0-9.e+-]+ > 1e-06\); "
            + re.escape(HINT) + "$")


@pytest.mark.parametrize("key,edit", [
    ("A", lambda d: d["A"][0].__setitem__(0, d["A"][0][0] + 1e-3)),
    ("B", lambda d: d["B"].__setitem__(0, d["B"][0] + 1e-3)),
    ("C", lambda d: d["C"][0].__setitem__(0, d["C"][0][0] + 1e-3)),
    ("D", lambda d: d["D"].__setitem__(1, d["D"][1] + 1e-3)),
    ("delays", lambda d: d.__setitem__("delays", [0.04, 0.04])),
    ("continuous A", lambda d: d["continuous"][0][2].__setitem__(0, -99.0)),
    ("continuous B", lambda d: d["continuous"][1].__setitem__(2, 99.0)),
    ("continuous C", lambda d: d["continuous"][2][0].__setitem__(0, 1.5)),
    ("continuous D", lambda d: d["continuous"][3].__setitem__(0, 1.0)),
    ("continuous_delays", lambda d: d.__setitem__("continuous_delays", [0.04, 0.04])),
])
def test_a_realisation_that_is_not_the_design_names_the_entry(key, edit):
    d = copy.deepcopy(_designed_doc())
    edit(d)
    with pytest.raises(ValueError, match=_mismatch(key)):
        StateVariableFilter.from_dict(d)


# ------------------------------------------------------------------ __post_init__

_NAN_B = [np.nan, 0.0]


@pytest.mark.parametrize("change,msg", [
    ({"A": [[1.0, 2.0, 3.0]]}, "A must be a non-empty square matrix, got shape (1, 3)"),
    ({"A": [1.0]}, "A must be a non-empty square matrix, got shape (1,)"),
    ({"A": 0.5}, "A must be a non-empty square matrix, got shape ()"),
    ({"A": np.zeros((0, 0))}, "A must be a non-empty square matrix, got shape (0, 0)"),
    ({"A": np.zeros((2, 2, 2))}, "A must be a non-empty square matrix, got shape (2, 2, 2)"),
    ({"B": [1.0, 2.0, 3.0]}, "inconsistent shapes A (2, 2), B (3,), C (2, 2), D (2,)"),
    ({"C": [[1.0, 0.0, 0.0]] * 2}, "inconsistent shapes A (2, 2), B (2,), C (2, 3), D (2,)"),
    ({"D": [0.0]}, "inconsistent shapes A (2, 2), B (2,), C (2, 2), D (1,)"),
    ({"D": [0.0, 0.0, 0.0]}, "inconsistent shapes A (2, 2), B (2,), C (2, 2), D (3,)"),
    ({"A": [[np.nan, 0.0], [0.0, 0.5]]}, "A must be finite"),
    ({"A": [[0.5, 0.0], [0.0, np.inf]]}, "A must be finite"),
    ({"B": [0.0, -np.inf]}, "B must be finite"),
    ({"C": [[1.0, 0.0], [np.nan, 2.0]]}, "C must be finite"),
    ({"D": [np.inf, 0.1]}, "D must be finite"),
    ({"orders": (0,)}, "orders=(0,) and delays=(0.1, 0.1) need one entry per output row of C (2)"),
    ({"delays": (0.1,)}, "orders=(0, 1) and delays=(0.1,) need one entry per output row of C (2)"),
    ({"orders": (0, 1, 2), "delays": (0.1, 0.1, 0.1)},
     "orders=(0, 1, 2) and delays=(0.1, 0.1, 0.1) need one entry per output row of C (2)"),
    ({"A": np.eye(3) / 2, "B": [1.0, 0.0, 0.0], "C": [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
      "orders": (0,)},
     "orders=(0,) and delays=(0.1, 0.1) need one entry per output row of C (2)"),
    ({"orders": (0, -1)}, "order=-1 must be an integer >= 0"),
    ({"ts": 0}, "ts=0 must be > 0"),
    ({"ts": "x"}, "ts='x' must be a real number"),
])
def test_construction_messages(change, msg):
    args = {"A": [[0.5, 0.0], [0.1, 0.25]], "B": [1.0, 0.0], "C": [[1.0, 0.0], [0.0, 2.0]],
            "D": [0.0, 0.1], "ts": 0.1, "orders": (0, 1), "delays": (0.1, 0.1)}
    args.update(change)
    with pytest.raises(ValueError, match=full(msg)):
        StateVariableFilter(**args)


def test_construction_converts_to_float_vectors_and_tuples():
    f = StateVariableFilter(A=[[0, 1], [0, 0]], B=[[1], [0]], C=[2, 1], D=np.array([[3]]),
                            ts=1, orders=[np.int64(1)], delays=[2],
                            continuous=([[-1]], [1], [[1]], [0]), continuous_delays=[1])
    assert f.A.tolist() == [[0.0, 1.0], [0.0, 0.0]] and f.A.dtype == np.float64
    assert f.B.tolist() == [1.0, 0.0] and f.C.tolist() == [[2.0, 1.0]] and f.D.tolist() == [3.0]
    assert f.B.dtype == f.C.dtype == f.D.dtype == np.float64
    assert f.ts == 1.0 and type(f.ts) is float
    assert f.orders == (1,) and type(f.orders[0]) is int
    assert f.delays == (2.0,) and type(f.delays[0]) is float
    assert f.continuous_delays == (1.0,) and type(f.continuous_delays[0]) is float
    assert [m.tolist() for m in f.continuous] == [[[-1.0]], [1.0], [[1.0]], [0.0]]
    assert all(m.dtype == np.float64 for m in f.continuous)
    # the outputs of this hand filter: out = 2 z1 + z2 + 3 x, z1' = z2 + x, z2' = 0
    assert f.stream().process([1.0, 0.0, 0.0]).tolist() == [[3.0, 2.0, 0.0]]
    assert f.n_states == 2 and f.n_outputs == 1


def test_the_stored_matrices_are_not_the_callers_and_cannot_be_written():
    A = np.array([[0.5]])
    cont = (np.array([[-1.0]]), np.array([1.0]), np.array([[1.0]]), np.array([0.0]))
    f = _small(A=A, continuous=cont)
    A[0, 0] = 0.9
    cont[0][0, 0] = -7.0
    assert f.A.tolist() == [[0.5]] and f.continuous[0].tolist() == [[-1.0]]
    for name in ("A", "B", "C", "D"):
        assert not f.__dict__[name].flags.writeable
    assert not any(m.flags.writeable for m in f.__dict__["continuous"])
