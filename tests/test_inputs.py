"""Input types of batch ``apply`` (issue 10, item 20), for every realisation of the contract.

The rule (``orthodiff.discrete.base.signal_apply``):

- integer and floating dtypes are samples; float32 in gives float32 out (computed in float64
  and rounded once), every other real dtype float64; the recursive integer realisation always
  returns float64 (its exact integer outputs carry up to 64 bits);
- complex input is filtered part by part by the linear float realisations (FIR, IIR,
  state-variable, notch) and refused (TypeError) by the recursive integer one; never the real
  part alone;
- bool, datetime64, timedelta64, text, bytes, object, structured and masked arrays are a
  TypeError naming the dtype (also a ValueError, for callers of older versions);
- finite input whose outputs overflow is a ValueError naming the magnitude and the limit;
- a MemoryError from numpy is a ValueError naming the shape of ``y``.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_contract import REALISATIONS, _length, _signal

import orthodiff as od
from orthodiff.adaptive import AdaptiveDifferentiator

NAMES = sorted(REALISATIONS)
LINEAR = [n for n in NAMES if not isinstance(REALISATIONS[n], od.RecursiveJacobi)]
RECURSIVE = [n for n in NAMES if isinstance(REALISATIONS[n], od.RecursiveJacobi)]


def _counts(f, n: int, seed: int = 0) -> np.ndarray:
    """Integer-valued samples every realisation takes (counts for an lsb-less recursion)."""
    if isinstance(f, od.RecursiveJacobi):  # _signal gives counts; with an lsb keep y small
        return np.rint(_signal(f, n, seed))
    return np.rint(100.0 * _signal(f, n, seed))


def _same(a, b):
    np.testing.assert_array_equal(np.isnan(a), np.isnan(b))
    ok = ~np.isnan(b)
    np.testing.assert_array_equal(a[ok], b[ok])


# ---------------------------------------------------------------------- real dtypes

REAL_DTYPES = ["int8", "int16", "int32", "int64", "uint8", "uint16", "uint32", "float16",
               "float32", "float64"]


@pytest.mark.parametrize("name", NAMES)
def test_float32_in_float32_out_equal_to_the_float64_result_rounded(name):
    f = REALISATIONS[name]
    y = _signal(f, _length(f)).astype(np.float32)
    if isinstance(f, od.RecursiveJacobi) and f.lsb is None:
        y = np.rint(y)
    out = f.apply(y)
    ref = f.apply(y.astype(np.float64))
    if isinstance(f, od.RecursiveJacobi):
        assert out.dtype == np.float64  # the exact integer outputs need float64
        _same(out, ref)
    else:
        assert out.dtype == np.float32
        _same(out, ref.astype(np.float32))


@pytest.mark.parametrize("name", NAMES)
@settings(max_examples=15, deadline=None)
@given(data=st.data())
def test_every_real_dtype_and_shape_is_filtered_as_its_float64_values(name, data):
    f = REALISATIONS[name]
    dtype = np.dtype(data.draw(st.sampled_from(REAL_DTYPES), label="dtype"))
    n = _length(f)
    lead = data.draw(st.lists(st.integers(1, 3), max_size=2), label="leading shape")
    axis = data.draw(st.integers(0, len(lead)), label="time axis")
    base = np.abs(_counts(f, n)) if dtype.kind == "u" else _counts(f, n)
    base = np.clip(base, np.iinfo(dtype).min, np.iinfo(dtype).max) if dtype.kind in "iu" \
        else base
    y = np.moveaxis(np.broadcast_to(base, tuple(lead) + (n,)), -1, axis).astype(dtype)
    out = f.apply(y, axis=axis)
    ref = f.apply(y.astype(np.float64), axis=axis)
    assert out.shape == ref.shape
    want = np.float32 if dtype == np.float32 and not isinstance(f, od.RecursiveJacobi) \
        else np.float64
    assert out.dtype == want
    _same(out, ref.astype(want))


def test_differentiate_keeps_float32():
    t = np.arange(200) * 1e-3
    y = np.sin(2 * np.pi * 5 * t)
    out = od.differentiate(y.astype(np.float32), 1e-3, T=2e-2)
    assert out.dtype == np.float32
    ref = od.differentiate(y.astype(np.float32).astype(np.float64), 1e-3, T=2e-2)
    _same(out, ref.astype(np.float32))


# ---------------------------------------------------------------------- complex


@pytest.mark.parametrize("name", LINEAR)
def test_complex_input_is_the_real_and_imaginary_parts_filtered_separately(name):
    f = REALISATIONS[name]
    n = _length(f)
    re, im = _signal(f, n, seed=1), _signal(f, n, seed=2)
    out = f.apply(re + 1j * im)
    assert out.dtype == np.complex128
    _same(out.real, f.apply(re))
    _same(out.imag, f.apply(im))
    out64 = f.apply((re + 1j * im).astype(np.complex64))
    assert out64.dtype == np.complex64
    _same(out64.real, f.apply(re.astype(np.float32)))


@pytest.mark.parametrize("name", RECURSIVE)
def test_the_recursive_integer_realisation_refuses_complex_input(name):
    f = REALISATIONS[name]
    y = _counts(f, _length(f))
    with pytest.raises(TypeError, match="complex128.*real numbers.*y.real and y.imag"):
        f.apply(y + 1j * y)


def test_differentiate_of_a_complex_signal_is_that_of_its_parts():
    t = np.arange(300) * 1e-3
    z = np.exp(1j * 2 * np.pi * 3 * t)
    dz = od.differentiate(z, 1e-3, T=3e-2)
    _same(dz.real, od.differentiate(z.real, 1e-3, T=3e-2))
    _same(dz.imag, od.differentiate(z.imag, 1e-3, T=3e-2))


# ---------------------------------------------------------------------- refused dtypes

REFUSED = {
    "bool": (lambda n: np.arange(n) % 2 == 0, "dtype bool"),
    "datetime64": (lambda n: np.arange(n).astype("datetime64[s]"), "dtype datetime64"),
    "timedelta64": (lambda n: np.arange(n).astype("timedelta64[ms]"), "dtype timedelta64"),
    "list of str": (lambda n: [f"{k}.5" for k in range(n)], "dtype <U"),
    "bytes": (lambda n: np.array([b"1.0"] * n), "dtype \\|S3"),
    "object": (lambda n: np.arange(n, dtype=float).astype(object), "dtype object"),
    "list with None": (lambda n: [1.0] * (n - 1) + [None], "dtype object"),
    "structured": (lambda n: np.zeros(n, dtype=[("t", "f8"), ("y", "f8")]), "dtype"),
}


@pytest.mark.parametrize("kind", sorted(REFUSED))
@pytest.mark.parametrize("name", NAMES)
def test_non_numeric_input_is_a_type_error_naming_the_dtype(name, kind):
    f = REALISATIONS[name]
    make, pattern = REFUSED[kind]
    with pytest.raises(TypeError, match=pattern) as info:
        f.apply(make(_length(f)))
    assert isinstance(info.value, ValueError)  # callers of versions that raised ValueError


@pytest.mark.parametrize("kind", sorted(REFUSED))
def test_differentiate_refuses_non_numeric_input_before_designing(kind):
    make, pattern = REFUSED[kind]
    with pytest.raises(TypeError, match=pattern):
        od.differentiate(make(50), 1e-3, T=1e-2)


@pytest.mark.parametrize("name", NAMES)
def test_a_masked_array_is_refused_with_the_recipe_and_the_recipe_works(name):
    f = REALISATIONS[name]
    y = _counts(f, _length(f))
    m = np.ma.masked_array(y, mask=np.arange(y.size) == y.size // 2)
    with pytest.raises(TypeError, match=r"masked array \(1 masked.*filled\(np.nan\).*"
                                        "nan_policy='propagate'"):
        f.apply(m)
    out = f.apply(m.filled(np.nan), nan_policy="propagate")
    ref = f.apply(np.where(m.mask, np.nan, y), nan_policy="propagate")
    _same(out, ref)
    assert np.isnan(out[..., y.size // 2]).all()


def test_a_ragged_list_is_a_value_error():
    f = REALISATIONS["fir_custom"]
    with pytest.raises(ValueError, match="rectangular"):
        f.apply([[1.0, 2.0, 3.0, 4.0], [1.0]])


# ---------------------------------------------------------------------- overflow


@pytest.mark.parametrize("name", LINEAR)
@pytest.mark.parametrize("nan_policy", ["raise", "propagate"])
def test_finite_input_that_overflows_is_a_value_error_naming_magnitude_and_limit(name,
                                                                                 nan_policy):
    f = REALISATIONS[name]
    y = 1e308 * np.sign(_signal(f, _length(f)) - 3.0)
    with pytest.raises(ValueError, match=r"up to 1e\+308 in magnitude.*overflow float64.*"
                                         r"amplifies by up to .*below [0-9.e+]+ keeps every"):
        f.apply(y, nan_policy=nan_policy)


def test_the_stated_limit_is_the_exact_bound_for_the_fir_filter():
    f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
    gain = float(np.sum(np.abs(f.taps)))
    with pytest.raises(ValueError) as info:
        f.apply(np.full(50, 1e308) * np.r_[1, -1] .repeat(25))
    limit = float(info.value.args[0].split("below ")[1].split(" ")[0])
    assert limit == pytest.approx(np.finfo(np.float64).max / gain, rel=1e-2)
    # the worst-case signal (the signs of the time-reversed taps) just below the limit is fine
    worst = 0.99 * limit * np.sign(f.taps[::-1])
    out = f.apply(np.tile(worst, 3))
    assert np.isfinite(out[f.window - 1:]).all()
    assert np.max(np.abs(out[f.window - 1:])) > 0.9 * np.finfo(np.float64).max


@pytest.mark.parametrize("name", RECURSIVE)
def test_the_recursive_realisation_refuses_huge_input_by_its_input_range(name):
    f = REALISATIONS[name]
    with pytest.raises(ValueError, match="outside the input_bits"):
        f.apply(np.full(_length(f), 1e308))


def test_float32_outputs_beyond_the_float32_range_are_an_error():
    f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)  # gain ~ 2000
    y = (3e38 * np.sign(np.sin(np.arange(60)))).astype(np.float32)
    with pytest.raises(ValueError, match=r"overflow float32.*astype\(np.float64\)"):
        f.apply(y)
    assert np.isfinite(f.apply(y.astype(np.float64))[f.window - 1:]).all()


@pytest.mark.parametrize("name", LINEAR)
def test_an_overflowing_chunk_leaves_the_stream_unchanged(name):
    f = REALISATIONS[name]
    y = _signal(f, _length(f))
    ref = np.asarray(f.apply(y))
    s = f.stream()
    head = np.asarray(s.process(y[:50]))
    with pytest.raises(ValueError, match="overflow"):
        s.process(np.full(40, 1e308) * np.sign(y[50:90] - 3.0))
    seen = s.samples_seen
    rest = np.asarray(s.process(y[50:]))
    assert seen == 50
    out = np.concatenate([head, rest], axis=-1)
    np.testing.assert_array_equal(np.isnan(out), np.isnan(ref))
    ok = ~np.isnan(ref)
    np.testing.assert_allclose(out[ok], ref[ok], rtol=1e-9, atol=1e-9 * np.abs(ref[ok]).max())


# ---------------------------------------------------------------------- memory


@pytest.mark.parametrize("name", NAMES)
def test_a_shape_too_big_for_memory_is_a_value_error_naming_it(name):
    f = REALISATIONS[name]
    y = np.broadcast_to(np.float64(0.0), (2**21, 2**21))  # 32 TiB as a zero-stride view
    with pytest.raises(ValueError, match=r"shape \(2097152, 2097152\).*too large.*in pieces"):
        f.apply(y)


# ---------------------------------------------------------------------- adaptive stream


def test_the_adaptive_differentiator_takes_samples_by_the_stream_rule():
    ad = AdaptiveDifferentiator(1e-3, window=100)
    assert math.isnan(ad.step(1))
    for bad in ("1.0", None, True, 1 + 1j):
        with pytest.raises(TypeError, match="sample 1 of the stream"):
            ad.step(bad)
    with pytest.raises(ValueError, match="sample 1 of the stream is nan.*needs finite"):
        ad.step(np.nan)
    with pytest.raises(ValueError, match=r"sample 3 of the stream \(chunk\[2\]\) is inf"):
        ad.process([0.0, 1.0, np.inf])
    with pytest.raises(TypeError, match="dtype <U"):
        ad.process(["1.0"])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.isnan(ad.process([2.0, 3.0])).all()


# ---------------------------------------------------------------------- application streams


def test_residual_streams_and_apply_take_samples_by_the_same_rule():
    from orthodiff.detection import LinearResidual, ResidualTerm

    f = od.Jacobi(alpha=3, beta=3, N=0, T=5e-4).discretize(1e-4, order=1)
    r = LinearResidual([ResidualTerm(f, 1.0, "y"), ResidualTerm(f, -1.0, "F")])
    s = r.stream()
    s.step(y=1.0, F=1.0)
    for bad in ("1.0", None, True, 1j):
        with pytest.raises(TypeError, match="sample 1 of the stream"):
            s.step(y=bad, F=1.0)
    with pytest.raises(TypeError, match="y has dtype <U3"):
        r.apply(y=["1.0"] * 20, F=np.ones(20))
    with pytest.raises(TypeError, match="F has dtype complex128"):
        r.apply(y=np.ones(20), F=np.ones(20) * 1j)
    assert s.samples_seen == 1


def test_the_bearing_residual_stream_takes_samples_by_the_stream_rule():
    from orthodiff.detection import BearingSimulator, fit_bearing_model

    sim = BearingSimulator()
    m = fit_bearing_model(sim.simulate(0.1, seed=0).channel(), sim.ts, rpm=sim.rpm)
    s = m.stream()
    s.process(np.zeros(5))
    with pytest.raises(TypeError, match="sample 5 of the stream is '0.5'"):
        s.step("0.5")
    with pytest.raises(TypeError, match="dtype complex128"):
        s.process(np.zeros(3, complex))
    assert s.samples_seen == 5
