"""The chunk-state protocol, for every realisation of the contract (FIR with each rule, IIR in
both forms and every method, state-variable filters, recursive Jacobi, notch):
``f.apply_chunk(y, state=None, axis=-1, **options) -> (out, state)``.

- concatenating the outputs over any split of a record equals ``apply`` on the record (bit
  for bit for the recursive integer realisation, to 1e-12 of the largest output otherwise),
  warm-up NaNs and ``nan_policy="propagate"`` marks included, for N-D input along any axis,
  with empty chunks, and with the state pickled between chunks (as Dask ships it);
- a state is never changed in place: a chunk re-run from the same state gives the same
  outputs, and the state's pickle is unchanged;
- the state does not grow with the record (bounded memory);
- float32 and complex chunks follow the dtype rule of ``apply``;
- a state from another filter or other chunk shape, an option that differs from the record's
  start or that ``apply`` does not take, and a NaN under ``nan_policy="raise"`` are clear
  errors (the NaN named by its sample number in the record).
"""

from __future__ import annotations

import copy
import math
import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_contract import REALISATIONS, _length, _signal

import orthodiff as od
import orthodiff.detection  # noqa: F401  (defines the notch filter's class)
from orthodiff.discrete.base import DiscreteFilter

NAMES = sorted(REALISATIONS)
LINEAR = [n for n in NAMES if not isinstance(REALISATIONS[n], od.RecursiveJacobi)]


def _subclasses(cls):
    for sub in cls.__subclasses__():
        yield sub
        yield from _subclasses(sub)


def _options(f) -> set:
    import inspect

    sig = inspect.signature(inspect.unwrap(type(f).apply))
    return {p.name for p in sig.parameters.values() if p.kind is p.KEYWORD_ONLY}


def _record(f, lanes: tuple, seed: int = 0) -> np.ndarray:
    n = _length(f)
    rows = [_signal(f, n, seed=seed + i) for i in range(math.prod(lanes))]
    return np.stack(rows).reshape(lanes + (n,)) if lanes else rows[0]


def _time_out(f, ax: int) -> int:
    """The time axis of the outputs (a state-variable filter adds a leading axis)."""
    return ax + 1 if hasattr(f, "orders") else ax


def _chunked(f, y, ax, cuts, options, pickled=True):
    n = y.shape[ax]
    state, outs, pos = None, [], 0
    for c in list(cuts) + [n]:
        c = max(c, pos)
        o, state = f.apply_chunk(np.take(y, np.arange(pos, c), axis=ax), state, axis=ax,
                                 **options)
        if pickled:
            state = pickle.loads(pickle.dumps(state))
        outs.append(o)
        pos = c
    return np.concatenate(outs, axis=_time_out(f, ax)), state


def _assert_equal(f, out, ref):
    assert out.shape == ref.shape and out.dtype == ref.dtype
    np.testing.assert_array_equal(np.isnan(out), np.isnan(ref))
    ok = np.isfinite(ref)  # (an inf sample gives inf outputs in the notch filter, as in apply)
    np.testing.assert_array_equal(out[~ok], ref[~ok])
    if isinstance(f, od.RecursiveJacobi):
        np.testing.assert_array_equal(out[ok], ref[ok])
    else:
        scale = float(np.max(np.abs(ref[ok]), initial=0.0)) or 1.0
        assert float(np.max(np.abs(out[ok] - ref[ok]), initial=0.0)) <= 1e-12 * scale


def test_every_realisation_is_covered():
    kinds = {cls.__name__ for cls in _subclasses(DiscreteFilter)}
    assert kinds == {type(f).__name__ for f in REALISATIONS.values()}
    forms = {(f.method, f.form) for f in REALISATIONS.values() if isinstance(f, od.IIRFilter)}
    assert {m for m, _ in forms} == {"bilinear", "zoh"} and {"sos", "direct"} <= \
        {fm for _, fm in forms}


@pytest.mark.parametrize("name", NAMES)
@settings(max_examples=30, deadline=None)
@given(data=st.data())
def test_chunks_concatenate_to_apply(name, data):
    f = REALISATIONS[name]
    lanes = data.draw(st.sampled_from([(), (2,), (2, 3)]), label="other axes")
    y = _record(f, lanes, seed=data.draw(st.integers(0, 50), label="seed"))
    n = y.shape[-1]
    ax = data.draw(st.integers(0, len(lanes)), label="time axis")
    options = {"nan_policy": data.draw(st.sampled_from(["raise", "propagate"]), label="policy")}
    if "initial" in _options(f):
        options["initial"] = data.draw(st.sampled_from(["zero", "steady"]), label="initial")
    if options["nan_policy"] == "propagate":
        for k in data.draw(st.lists(st.integers(0, y.size - 1), max_size=3), label="NaNs"):
            y.flat[k] = data.draw(st.sampled_from([np.nan, np.inf]), label="bad value")
    y = np.moveaxis(y, -1, ax)
    ref = f.apply(y, axis=ax, **options)
    cuts = sorted(data.draw(st.lists(st.integers(0, n), max_size=7), label="cuts"))
    out, state = _chunked(f, y, ax, cuts, options)
    _assert_equal(f, out, ref)
    assert state["samples"] == n


@pytest.mark.parametrize("name", NAMES)
def test_a_chunk_rerun_from_the_same_state_gives_the_same_outputs(name):
    f = REALISATIONS[name]
    y = _record(f, (3,), seed=3)
    a, s1 = f.apply_chunk(y[:, :57])
    before = pickle.dumps(s1)
    b1, s2 = f.apply_chunk(y[:, 57:140], s1)
    assert pickle.dumps(s1) == before  # the state handed in is not changed in place
    b2, _ = f.apply_chunk(y[:, 57:140], s1)  # a retry
    b3, _ = f.apply_chunk(y[:, 57:140], copy.deepcopy(s1))
    np.testing.assert_array_equal(b1, b2)
    np.testing.assert_array_equal(b1, b3)
    c, _ = f.apply_chunk(y[:, 140:], s2)
    _assert_equal(f, np.concatenate([a, b1, c], axis=-1), f.apply(y))


@pytest.mark.parametrize("name", NAMES)
def test_the_state_does_not_grow_with_the_record(name):
    f = REALISATIONS[name]
    y = _record(f, (2,), seed=4)
    sizes = []
    state = None
    for k in range(40):
        _, state = f.apply_chunk(y[:, k % 7: k % 7 + 50], state)
        sizes.append(len(pickle.dumps(state)))
    assert sizes[-1] <= sizes[9] + 64  # a few more digits of a counter at most


@pytest.mark.parametrize("name", LINEAR)
def test_float32_and_complex_chunks_follow_the_dtype_rule_of_apply(name):
    f = REALISATIONS[name]
    y = _record(f, (2,), seed=5)
    n = y.shape[-1]
    cuts = [n // 3, n // 3 + 1, n - 5]
    y32 = y.astype(np.float32)
    out, _ = _chunked(f, y32, 1, cuts, {})
    ref = f.apply(y32)
    assert out.dtype == np.float32
    ok = ~np.isnan(ref)
    np.testing.assert_array_equal(np.isnan(out), np.isnan(ref))
    np.testing.assert_allclose(out[ok], ref[ok], rtol=2e-7, atol=1e-6 * np.abs(ref[ok]).max())
    z = y + 1j * _record(f, (2,), seed=9)
    out, state = _chunked(f, z, 1, cuts, {})
    assert out.dtype == np.complex128 and state[0] == "complex"
    ref = f.apply(z)
    _assert_equal(f, out.real, ref.real)
    _assert_equal(f, out.imag, ref.imag)
    with pytest.raises(ValueError, match="all be complex or all real"):
        f.apply_chunk(z[:, :5], f.apply_chunk(y[:, :5])[1])


def test_the_recursive_realisation_refuses_complex_chunks():
    f = REALISATIONS["recursive"]
    with pytest.raises(TypeError, match="complex"):
        f.apply_chunk(np.ones(4) * (1 + 1j))


@pytest.mark.parametrize("name", NAMES)
def test_a_state_that_does_not_fit_is_a_clear_error(name):
    f = REALISATIONS[name]
    y = _record(f, (2,), seed=6)
    _, state = f.apply_chunk(y[:, :30], nan_policy="propagate")
    with pytest.raises(ValueError, match=r"shape \(3,\) on the axes other than time.*\(2,\)"):
        f.apply_chunk(np.ones((3, 5)), state)
    with pytest.raises(ValueError, match="nan_policy='raise' differs from "
                                         "nan_policy='propagate' the record started with"):
        f.apply_chunk(y[:, 30:40], state, nan_policy="raise")
    f.apply_chunk(y[:, 30:40], state, nan_policy="propagate")  # the same value is fine
    other = REALISATIONS["fir_midpoint" if type(f).__name__ == "NotchFilter" else "notch"]
    with pytest.raises(ValueError, match=f"not from this {type(other).__name__}.apply_chunk"):
        other.apply_chunk(y[:, 30:40], state)
    with pytest.raises(ValueError, match="not from this"):
        f.apply_chunk(y[:, 30:40], (1, 2))
    with pytest.raises(TypeError, match=r"option\(s\) \['window'\]"):
        f.apply_chunk(y[:, :5], window=3)
    with pytest.raises(ValueError, match="nan_policy"):
        f.apply_chunk(y[:, :5], nan_policy="skip")


@pytest.mark.parametrize("name", NAMES)
def test_a_nan_under_raise_is_named_by_its_sample_number_in_the_record(name):
    f = REALISATIONS[name]
    y = _record(f, (), seed=7)
    _, state = f.apply_chunk(y[:40])
    chunk = y[40:60].copy()
    chunk[7] = np.nan
    with pytest.raises(ValueError, match=r"sample 47 of the (record|stream)"):
        f.apply_chunk(chunk, state)
    out, _ = f.apply_chunk(y[40:60], state)  # the state is as before the error
    _assert_equal(f, out, f.apply(y)[..., 40:60])


@pytest.mark.parametrize("name", NAMES)
def test_empty_chunks_anywhere(name):
    f = REALISATIONS[name]
    y = _record(f, (2,), seed=8)
    out, state = _chunked(f, y, 1, [0, 0, 10, 10, 10, y.shape[-1]], {})
    _assert_equal(f, out, f.apply(y))
    empty, after = f.apply_chunk(y[:, :0], state)
    assert empty.shape[-1] == 0 and after["samples"] == state["samples"]
