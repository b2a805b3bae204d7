"""The vectorised batch paths (issue 12, item 5) against the slow paths they replaced.

- recursive Jacobi: the int64 kernel (float64 block products of limbs for the numerator,
  transposed prefix sums for the accumulators) equals, bit for bit, the recursion as first
  written (``_reference_counts``) and exact Python-integer convolution, on random designs,
  input extremes, NaN marks, N-D input and random chunkings (``apply_chunk``, streams);
- state-variable filter: the grouped block states equal the block-by-block run to 1e-12,
  on designs up to alpha = 20 and windows of 500 samples;
- estimators: the two-parameter fast path of ``update`` equals the general path to rounding
  and leaves bad input to the general path's errors.

The kernels' long-row thresholds are lowered here (monkeypatch) so that short signals take
every branch: the arithmetic does not depend on the length.
"""

from __future__ import annotations

import contextlib
import math
import pickle
import warnings

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import orthodiff as od
from orthodiff import estimation as est
from orthodiff.discrete import recursive as rec
from orthodiff.discrete import svf as svfmod
from orthodiff.discrete.recursive import QuantizationWarning


@contextlib.contextmanager
def short_long_rows():
    """Rows of 64 samples and more take the long-row kernel, in chunks of 96 samples."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(rec, "_LONG", 64)
        mp.setattr(rec, "_CHUNK", 96)
        mp.setattr(rec, "_GEMM_WORK", 2 * 8 * 8 * 3)  # products of 3 block rows
        yield


def _design(a, b, N, n, L, ib, normalize="poly", method="midpoint", state_bits=64):
    n = min(n, a, b)
    if method == "zoh" and n == 0:
        method = "midpoint"
    d = od.Jacobi(alpha=a, beta=b, N=N, T=L * 1e-3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", QuantizationWarning)
        warnings.simplefilter("ignore", od.DesignWarning)
        return d.to_recursive(1e-3, order=n, input_bits=ib, normalize=normalize,
                              method=method, state_bits=state_bits)


def _counts(rng, shape, ib):
    x = rng.integers(-(2 ** (ib - 1)), 2 ** (ib - 1), shape)
    # runs at both ends of the range: the largest states
    x[..., : shape[-1] // 4] = np.where(np.arange(shape[-1] // 4) % 2, 2 ** (ib - 1) - 1,
                                        -(2 ** (ib - 1)))
    return x


def _python_fir(q, row):
    """Exact integer convolution (Python integers), zero history."""
    return [sum(q[i] * int(row[k - i]) for i in range(len(q)) if k - i >= 0)
            for k in range(len(row))]


@settings(max_examples=30, deadline=None)
@given(a=st.integers(1, 5), b=st.integers(1, 5), N=st.integers(0, 2), n=st.integers(0, 2),
       L=st.integers(5, 60), ib=st.sampled_from([8, 12, 16, 20, 28]),
       normalize=st.sampled_from(["poly", "doe", "moment"]),
       method=st.sampled_from(["midpoint", "zoh"]), length=st.integers(1, 400),
       rows=st.integers(1, 3), seed=st.integers(0, 2**31))
def test_recursive_kernel_is_the_reference_bit_for_bit(a, b, N, n, L, ib,
                                                       normalize, method, length, rows, seed):
    if normalize == "doe":  # the window must hold the degree of exactness + 1 taps
        nn = min(n, a, b)
        assume(L >= od.Jacobi(alpha=a, beta=b, N=N, T=L * 1e-3).degree_of_exactness(nn) + 1)
    with short_long_rows():
        try:
            f = _design(a, b, N, n, L, ib, normalize, method)
        except rec.StateOverflowError:
            return  # no 64-bit design for this input word: nothing to run
        rng = np.random.default_rng(seed)
        X = _counts(rng, (rows, length), ib)
        Y = f.apply_counts(X)
        assert Y.dtype == np.int64
        assert np.array_equal(Y, f._reference_counts(X))
        assert Y[-1].tolist() == _python_fir(f.integer_taps, X[-1])
        # the stream's process runs the same kernel with the history and states carried
        s = f.stream()
        cut = int(rng.integers(0, length + 1))
        got = np.concatenate([s.process(X[0, :cut]), s.process(X[0, cut:])])
        assert np.array_equal(got[f.window - 1:], f.apply_counts(X[0])[f.window - 1:] * f._out)


@settings(max_examples=15, deadline=None)
@given(L=st.integers(8, 40), ib=st.sampled_from([12, 16, 24]), length=st.integers(100, 300),
       seed=st.integers(0, 2**31))
def test_unbounded_designs_run_in_int64_when_the_output_fits(L, ib, length,
                                                             seed):
    """state_bits=None: the states may exceed 64 bits, but int64 arithmetic is exact modulo
    2^64 and the output fits, so the kernel's output is exact (the CIC principle)."""
    with short_long_rows():
        f = _design(4, 4, 1, 1, L, ib, state_bits=None)
        X = _counts(np.random.default_rng(seed), (2, length), ib)
        Y = f.apply_counts(X)
        assert Y.dtype == object
        ref = f._reference_counts(X)  # Python integers all along
        assert Y.tolist() == ref.tolist()
        assert f._wraps_exactly == (f.state_bound_by_stage[-1] < 2**63)


def test_the_cic_principle_on_a_design_whose_states_overflow_int64():
    """Many fractional bits: the numerator and the first accumulators need more than 64 bits
    (up to 68), the output does not (61); the int64 kernel, whose states wrap modulo 2^64,
    still gives the exact Python-integer result."""
    d = od.Jacobi(alpha=2, beta=5, N=2, T=10e-3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", od.DesignWarning)
        f = d.to_recursive(1e-3, order=1, bits=45, state_bits=None)
    assert f.required_state_bits > 64 and f._wraps_exactly
    X = _counts(np.random.default_rng(5), (1, 600), 16)
    assert f.apply_counts(X).tolist() == f._reference_counts(X).tolist()
    assert f.apply_counts(X)[0, -5:].tolist() == _python_fir(f.integer_taps, X[0])[-5:]


@settings(max_examples=25, deadline=None)
@given(L=st.integers(6, 30), shape=st.sampled_from([(150,), (2, 150), (3, 2, 150)]),
       cuts=st.lists(st.integers(0, 150), max_size=5), nan_at=st.lists(
           st.integers(0, 149), max_size=3), axis_last=st.booleans(), seed=st.integers(0, 99))
def test_recursive_apply_chunk_equals_apply_bit_for_bit(L, shape, cuts,
                                                        nan_at, axis_last, seed):
    with short_long_rows():
        f = _design(2, 3, 1, 1, L, 16, state_bits=64)
        rng = np.random.default_rng(seed)
        y = (_counts(rng, shape, 16) * 1.0)
        policy = "raise"
        for k in nan_at:
            y[..., k] = np.nan
            policy = "propagate"
        axis = -1 if axis_last else 0
        if not axis_last:
            y = np.moveaxis(y, -1, 0)
        ref = f.apply(y, axis=axis, nan_policy=policy)
        state, parts, start = None, [], 0
        for c in sorted(cuts) + [150]:
            sl = [slice(None)] * y.ndim
            sl[axis] = slice(start, max(start, c))
            out, state = f.apply_chunk(y[tuple(sl)], state, axis=axis, nan_policy=policy)
            state = pickle.loads(pickle.dumps(state))
            parts.append(out)
            start = max(start, c)
        got = np.concatenate(parts, axis=axis)
        assert np.array_equal(got, ref, equal_nan=True)


def test_recursive_fast_and_long_paths_agree_on_a_long_record():
    """Without lowered thresholds: 2e5 samples through the long kernel, several channels."""
    d = od.Jacobi(alpha=5, beta=5, N=0, T=274e-4)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", QuantizationWarning)
        f = d.to_recursive(1e-4, order=1)
    X = _counts(np.random.default_rng(1), (2, 200_003), 16)
    assert np.array_equal(f.apply_counts(X), f._reference_counts(X))
    assert np.array_equal(f.apply_counts(X[:, :5000]), f.fir_counts(X[:, :5000]))


# ---------------------------------------------------------------------- state-variable filter


def _svf_reference(s, x, z0):
    return svfmod._run_blocks(dict(s._blocks, groups=None), x, z0)


@settings(max_examples=25, deadline=None)
@given(alpha=st.integers(1, 20), N=st.integers(0, 4), cells=st.sampled_from([5, 20, 100, 500]),
       method=st.sampled_from(["bilinear", "zoh", "foh", "backward_diff"]),
       n=st.integers(1, 3000), seed=st.integers(0, 99))
def test_svf_grouped_blocks_equal_the_block_by_block_run(alpha, N, cells, method, n, seed):
    ts = 1e-3
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = od.Laguerre(alpha=alpha, N=N, T=cells * ts).state_variable_filter(
            ts, order=min(2, alpha), method=method)
    rng = np.random.default_rng(seed)
    x = np.cumsum(rng.standard_normal((2, n)), axis=1) * 0.1 + 3.0
    z0 = rng.standard_normal((2, s.n_states))
    out, zf = svfmod._run_blocks(s._blocks, x, z0)
    ref, zref = _svf_reference(s, x, z0)
    scale = np.max(np.abs(ref), axis=-1, keepdims=True) + 1e-300
    assert np.max(np.abs(out - ref) / scale) <= 1e-12
    # the final state of a non-normal A of order 18 carries ~1e-12 of rounding in either run
    # (both against a long-double run: 1e-13 .. 2e-12), so 1e-11 between them
    assert np.max(np.abs(zf - zref)) <= 1e-11 * (np.max(np.abs(zref)) + 1e-300)


@pytest.mark.parametrize("alpha, N, cells", [(3, 1, 10), (8, 3, 200), (5, 2, 500)])
def test_svf_groups_of_groups_on_a_long_record(alpha, N, cells):
    """70,000 samples: 2188 blocks, 69 groups, so the group starts come from the next level
    of groups."""
    s = od.Laguerre(alpha=alpha, N=N, T=cells * 1e-3).state_variable_filter(1e-3, order=2)
    grp = s._blocks["groups"]
    assert grp is not None and grp["next"] is not None
    rng = np.random.default_rng(alpha)
    x = np.cumsum(rng.standard_normal((1, 70_000)), axis=1) * 0.01 + 1.0
    z0 = rng.standard_normal((1, s.n_states))
    out, zf = svfmod._run_blocks(s._blocks, x, z0)
    ref, zref = _svf_reference(s, x, z0)
    scale = np.max(np.abs(ref), axis=-1, keepdims=True)
    assert np.max(np.abs(out - ref) / scale) <= 1e-12
    assert np.max(np.abs(zf - zref)) <= 1e-12 * np.max(np.abs(zref))


def test_svf_of_an_unstable_matrix_goes_block_by_block():
    A = np.array([[1.02, 0.1], [0.0, 0.99]])
    s = od.discrete.svf.StateVariableFilter(A=A, B=[1.0, 1.0], C=np.eye(2), D=[0.0, 0.0],
                                            ts=1.0, orders=(0, 1), delays=(0.0, 0.0))
    assert s._blocks["groups"] is None
    x = np.ones(200)
    z = np.zeros(2)
    ref = []
    for v in x:
        ref.append(s.C @ z + s.D * v)
        z = s.A @ z + s.B * v
    np.testing.assert_allclose(s.apply(x), np.array(ref).T, rtol=1e-12)


@settings(max_examples=15, deadline=None)
@given(cuts=st.lists(st.integers(0, 2500), max_size=4), shape=st.sampled_from(
    [(2500,), (2, 2500)]), initial=st.sampled_from(["zero", "steady"]),
    nan_at=st.integers(-1, 2499))
def test_svf_apply_chunk_equals_apply(cuts, shape, initial, nan_at):
    s = od.Laguerre(alpha=3, N=1, T=2e-2).state_variable_filter(1e-3, order=2)
    y = np.sin(np.arange(np.prod(shape)) * 0.003).reshape(shape) + 2.0
    policy = "raise"
    if nan_at >= 0:
        y[..., nan_at] = np.nan
        policy = "propagate"
    ref = s.apply(y, initial=initial, nan_policy=policy)
    state, parts, start = None, [], 0
    for c in sorted(cuts) + [shape[-1]]:
        out, state = s.apply_chunk(y[..., start:max(start, c)], state, initial=initial,
                                   nan_policy=policy)
        parts.append(out)
        start = max(start, c)
    got = np.concatenate(parts, axis=-1)
    assert got.shape == ref.shape
    assert np.array_equal(np.isnan(got), np.isnan(ref))
    ok = np.isfinite(ref)
    if ok.any():
        np.testing.assert_allclose(got[ok], ref[ok], rtol=1e-12,
                                   atol=1e-12 * np.abs(ref[ok]).max())


# ---------------------------------------------------------------------- estimators


def _general(e, Y, Phi, ts):
    """update by the general path only."""
    e._fast_update = lambda *a: None
    try:
        return e.update(Y, Phi, ts)
    finally:
        del e._fast_update


MAKERS = {
    "Gradient": lambda: est.Gradient(3.0),
    "Gradient-matrix": lambda: est.Gradient([[2.0, 0.5], [0.5, 1.0]]),
    "DREM": lambda: est.DREM([5.0, 2.0]),
    "ModifiedDREM": lambda: est.ModifiedDREM(4.0, p=1.5),
    "ModifiedDREM-p05": lambda: est.ModifiedDREM(4.0, p=0.5),
    "GDREM": lambda: est.GDREM([3.0, 7.0], p=1.0),
    "AlgebraicLS": lambda: est.AlgebraicLS(),
}
ROWS = {"Gradient": 1, "Gradient-matrix": 3, "DREM": 2, "ModifiedDREM": 2,
        "ModifiedDREM-p05": 2, "GDREM": 3, "AlgebraicLS": 2}


@settings(max_examples=40, deadline=None)
@given(name=st.sampled_from(sorted(MAKERS)), seed=st.integers(0, 2**31),
       kind=st.sampled_from(["random", "nearly singular", "rank one", "zero column", "zero"]),
       log_scale=st.floats(-6, 6), ts=st.sampled_from([1e-4, 1e-2, 0.5]))
def test_fast_update_equals_the_general_path(name, seed, kind, log_scale, ts):
    rng = np.random.default_rng(seed)
    m = ROWS[name]
    fast, slow = MAKERS[name](), MAKERS[name]()
    theta0 = rng.standard_normal(2)
    fast.reset(theta0)
    slow.reset(theta0)
    scale = 10.0**log_scale
    for k in range(6):
        Phi = rng.standard_normal((m, 2)) * scale
        if kind == "nearly singular":
            Phi[:, 1] = Phi[:, 0] * 2.0 + 1e-7 * scale * rng.standard_normal(m)
        elif kind == "rank one":
            Phi[:, 1] = Phi[:, 0] * 0.5
        elif kind == "zero column":
            Phi[:, k % 2] = 0.0
        elif kind == "zero":
            Phi[:] = 0.0
        Y = rng.standard_normal(m) * scale
        before = fast.theta.copy()
        slow.theta = before.copy()  # one step from the same state
        a = fast.update(Y if m > 1 else float(Y[0]), Phi if m > 1 else Phi[0], ts)
        b = _general(slow, Y, Phi, ts)
        if kind == "rank one" and "DREM" in name and "G" not in name and k > 0:
            # (from the second sample on: the first validates ts on the general path)
            # the 2 x 2 determinant of a column and its half is exactly 0: no adaptation
            # (the SVD's eps |Phi|^2 adapts a little, at the level of rounding)
            assert np.array_equal(a, before) and not fast.last_adapted.any()
            continue
        # a singular regressor: the exact 2 x 2 determinant of the fast path is 0 where the
        # SVD's is eps |Phi|^2, so the two differ at the level of that rounding
        tol = {"nearly singular": 1e-6, "rank one": 1e-9}.get(kind, 1e-12)
        # both paths are backward stable: they differ by eps times the condition of the
        # system solved (I + ts Gamma Phi^T Phi for Gradient, Phi for the others)
        G = np.atleast_1d(np.asarray(slow.gamma))
        sys_ = (np.eye(2) + ts * (G if G.ndim == 2 else np.diag(G)) @ Phi.T @ Phi
                if name.startswith("Gradient") else Phi)
        with np.errstate(divide="ignore"):
            cond = float(np.linalg.cond(sys_))
        if np.isfinite(cond):
            tol = max(tol, 1e-14 * cond)
        np.testing.assert_allclose(a, b, rtol=tol, atol=tol * (np.abs(b).max() + 1e-300),
                                   err_msg=f"{name} {kind} step {k}")
        if kind != "rank one":  # DREM adapts with a det of eps |Phi|^2 there, or not
            assert np.array_equal(fast.last_adapted, slow.last_adapted)
        assert a is not fast.theta and np.array_equal(a, fast.theta)


def test_fast_update_leaves_bad_input_to_the_general_path():
    e = est.DREM(1.0)
    e.update(np.ones(2), np.eye(2), 0.1)
    with pytest.raises(ValueError, match="NaN"):
        e.update(np.array([1.0, np.nan]), np.eye(2), 0.1)
    with pytest.raises(ValueError, match="NaN"):
        e.update(np.ones(2), np.array([[1.0, np.inf], [0.0, 1.0]]), 0.1)
    with pytest.raises(ValueError, match="ts"):
        e.update(np.ones(2), np.eye(2), -0.1)
    with pytest.raises(ValueError, match="square"):
        e.update(np.ones(3), np.ones((3, 2)), 0.1)
    with pytest.raises(ValueError, match="columns"):
        e.update(np.ones(2), np.ones((2, 3)), 0.1)
    # finite values whose sum overflows are still finite samples: the general path runs them
    big = np.array([[1e308, 1e308], [1e308, -1e308]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        e.update(np.ones(2), big, 0.1)


def test_fast_update_is_taken_for_two_parameters():
    e = est.GDREM(2.0)
    e.update(np.ones(2), np.eye(2), 0.1)  # validates ts
    assert e._fast_update(np.ones(2), np.eye(2), 0.1) is not None
    assert e._fast_update(np.ones(2), np.eye(2), 0.2) is None  # a new ts: validated first
    assert e._fast_update([1.0, 1.0], np.eye(2), 0.1) is None  # a list: the general path
    assert math.isfinite(float(e.update([1.0, 1.0], [[1.0, 0.0], [0.0, 1.0]], 0.1)[0]))


@pytest.mark.parametrize("p", [1, 3, 4])
@pytest.mark.parametrize("name", ["Gradient", "DREM", "ModifiedDREM", "GDREM", "AlgebraicLS"])
def test_more_parameters_skip_only_the_conversions(name, p):
    """Other than two parameters: the same law on the same arrays, bit for bit."""
    make = {"Gradient": lambda: est.Gradient(2.0), "DREM": lambda: est.DREM(3.0),
            "ModifiedDREM": lambda: est.ModifiedDREM(3.0, p=1.5),
            "GDREM": lambda: est.GDREM(3.0), "AlgebraicLS": lambda: est.AlgebraicLS()}[name]
    rng = np.random.default_rng(p)
    fast, slow = make(), make()
    fast.reset(n_params=p)
    slow.reset(n_params=p)
    m = 1 if name == "Gradient" else p
    for _ in range(5):
        Phi = rng.standard_normal((m, p))
        Y = rng.standard_normal(m)
        a = fast.update(Y, Phi, 0.01)
        b = _general(slow, Y, Phi, 0.01)
        assert np.array_equal(a, b) and np.array_equal(fast.last_adapted, slow.last_adapted)
    with pytest.raises(ValueError, match="NaN"):
        fast.update(np.full(m, np.nan), Phi, 0.01)


def test_apply_chunk_of_an_unbounded_design_with_wrapping_states():
    """state_bits=None, states beyond int64, output within: the chunk states are int64
    modulo 2^64, and the concatenated chunks still equal apply bit for bit."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", od.DesignWarning)
        f = od.Jacobi(alpha=2, beta=5, N=2, T=10e-3).to_recursive(1e-3, order=1, bits=45,
                                                                   state_bits=None)
    y = _counts(np.random.default_rng(3), (2, 300), 16).astype(float)
    ref = f.apply(y)
    a, s = f.apply_chunk(y[:, :123])
    b, s = f.apply_chunk(y[:, 123:], s)
    assert np.array_equal(np.concatenate([a, b], axis=1), ref, equal_nan=True)
