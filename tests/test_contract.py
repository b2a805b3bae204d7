"""One contract, checked for every realisation (FIR with each rule, IIR, state-variable filter,
recursive Jacobi, notch): the interface of :class:`orthodiff.discrete.base.DiscreteFilter`.

- ``apply`` keeps the shape (a state-variable filter adds one leading axis, one entry per order);
- a stream over any chunking (``process`` pieces and single ``step`` calls) equals ``apply``,
  warm-up NaNs included (exactly for the integer recursion, to rounding otherwise);
- the JSON round trip is bit-exact, through the front door and through the class itself;
- the C99 source compiles with ``gcc -std=c99 -Wall -Werror -pedantic`` and its ``name_step``
  equals ``apply`` sample by sample;
- ``cost()`` is a :class:`Cost`, ``error_norm()`` one float;
- every stream takes samples by one rule (a real number; TypeError otherwise, ValueError naming
  the sample number for NaN/inf under ``nan_policy="raise"``), its state unchanged on an error.
"""

from __future__ import annotations

import inspect
import math
import subprocess
from decimal import Decimal
from fractions import Fraction

import needs
import numpy as np
import pytest
from golden_cases import cases
from hypothesis import given, settings
from hypothesis import strategies as st

import orthodiff as od
from orthodiff.discrete.base import Cost, DiscreteFilter


def _variants():
    """Realisations beyond the golden cases: the other forms and options of each slice."""
    import warnings

    from orthodiff.detection import NotchFilter
    from orthodiff.discrete.svf import HighGainDifferentiator

    lag = od.Laguerre(alpha=3, N=2, T=7e-3, theta=0.4)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return {
            "iir_direct_zoh": lag.to_iir(1e-3, order=1, method="zoh").with_form("direct"),
            "iir_prewarp": lag.to_iir(1e-3, order=2, prewarp=200.0),
            "svf_zoh": od.Laguerre(alpha=3, N=1, T=1e-2, theta=0.5).state_variable_filter(
                1e-3, order=2, method="zoh"),
            "svf_high_gain": HighGainDifferentiator(n=3, T=1e-2).discretize(1e-3),
            "fir_custom": od.FIRFilter(taps=[0.1, 1 / 3, -2e-300, 7.0], ts=1e-3, order=0,
                                       delay=1.5e-3),
            "notch_plain": NotchFilter(w0=300.0, Q=5.0, ts=1e-3, prewarp=None),
        }


REALISATIONS = {k: v for k, v in cases().items() if not k.startswith("design_")}
REALISATIONS.update(_variants())
GCC = needs.GCC


def _signal(f, n: int, seed: int = 0) -> np.ndarray:
    """A smooth signal with noise; integer counts for an integer recursion without lsb."""
    rng = np.random.default_rng(seed)
    k = np.arange(n)
    y = 3.0 + np.sin(0.02 * k) + 0.4 * np.cos(0.13 * k) + 0.05 * rng.normal(size=n)
    if getattr(f, "input_bits", None) is not None and getattr(f, "lsb", "x") is None:
        return np.rint(1000.0 * y)
    return y


def _length(f) -> int:
    return 2 * getattr(f, "window", 1) + 300


def _tol(f, ref) -> float:
    if isinstance(f, od.RecursiveJacobi):
        return 0.0  # exact integer arithmetic: the stream repeats the batch bit for bit
    fin = ref[np.isfinite(ref)]
    return 1e-11 * (float(np.max(np.abs(fin))) if fin.size else 1.0)


def test_every_realisation_is_in_the_contract():
    kinds = {type(f).__name__ for f in REALISATIONS.values()}
    assert kinds == {"FIRFilter", "IIRFilter", "StateVariableFilter", "RecursiveJacobi",
                     "NotchFilter"}
    methods = {f.method for f in REALISATIONS.values() if isinstance(f, od.FIRFilter)}
    assert methods == {"midpoint", "trapezoidal", "zoh", "foh", "custom"}


@pytest.mark.parametrize("name", sorted(REALISATIONS))
def test_interface(name):
    f = REALISATIONS[name]
    assert isinstance(f, DiscreteFilter)
    c = f.cost()
    assert isinstance(c, Cost) and c.operations > 0 and c.storage > 0
    if f.differentiator is None and not hasattr(f, "continuous_delays") and \
            not hasattr(f, "continuous_delay"):
        with pytest.raises(ValueError, match="parent"):  # custom taps: nothing to compare with
            f.error_norm()
    else:
        J = f.error_norm()
        assert isinstance(J, float) and not math.isnan(J) and J < 0
    assert f.delay_samples == pytest.approx(f.delay / f.ts)
    y = _signal(f, _length(f))
    out = f.apply(y)
    n_out = len(getattr(f, "orders", [0]))
    expected = y.shape if n_out == 1 and not hasattr(f, "orders") else (n_out,) + y.shape
    assert out.shape == expected
    # any axis: the same numbers along axis 0 of a 2-D input
    out2 = f.apply(np.stack([y, 2 * y], axis=-1), axis=0)
    first = out2[..., 0]
    np.testing.assert_allclose(first, out, rtol=0, atol=_tol(f, out) + 1e-300, equal_nan=True)


@pytest.mark.parametrize("name", sorted(REALISATIONS))
@settings(max_examples=15, deadline=None)
@given(data=st.data())
def test_stream_equals_batch_for_any_chunking(name, data):
    f = REALISATIONS[name]
    y = _signal(f, _length(f), seed=1)
    ref = f.apply(y)
    cuts = sorted(data.draw(st.lists(st.integers(0, y.size), max_size=6), label="cuts"))
    singles = data.draw(st.integers(0, 3), label="single steps after each cut")
    s = f.stream()
    pieces, pos = [], 0
    for c in cuts + [y.size]:
        if c > pos:
            pieces.append(np.asarray(s.process(y[pos:c])))
            pos = c
        for _ in range(singles):
            if pos < y.size:
                pieces.append(np.asarray(s.step(y[pos]))[..., None])
                pos += 1
    out = np.concatenate(pieces, axis=-1)
    assert out.shape == ref.shape
    np.testing.assert_array_equal(np.isnan(out), np.isnan(ref))
    ok = ~np.isnan(ref)
    assert np.max(np.abs(out[ok] - ref[ok]), initial=0.0) <= _tol(f, ref)


@pytest.mark.parametrize("name", sorted(REALISATIONS))
def test_json_round_trip_is_bit_exact(name):
    f = REALISATIONS[name]
    text = f.to_json()
    for g in (od.from_json(text), type(f).from_json(text), type(f).from_dict(f.to_dict())):
        assert type(g) is type(f)
        assert g.to_json() == text
        y = _signal(f, _length(f), seed=2)
        np.testing.assert_array_equal(g.apply(y), f.apply(y))
    other = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).to_json()
    with pytest.raises(ValueError, match="type"):
        type(f).from_json(other)


MAIN_C = r"""
#include <stdio.h>
#include <stdint.h>
#include <math.h>
#include "NAME.h"
int main(int argc, char **argv) {
    FILE *in = fopen(argv[1], "r");
    FILE *out = fopen(argv[2], "w");
    NAME_state s;
    double x, y;
    (void)argc;
    if (!in || !out) return 2;
    NAME_init(&s);
    while (fscanf(in, "%lf", &x) == 1) {
        y = NAME_step(&s, (INPUT_T)x);
        if (isnan(y)) fprintf(out, "nan\n"); else fprintf(out, "%.17g\n", y);
    }
    fclose(in);
    fclose(out);
    return 0;
}
"""


@pytest.mark.needs_gcc
@pytest.mark.parametrize("name", sorted(REALISATIONS))
def test_c_source_compiles_and_equals_apply(tmp_path, name):
    f = REALISATIONS[name]
    src = f.to_c(name)
    assert set(src) == {f"{name}.h", f"{name}.c"}
    for fn, text in src.items():
        (tmp_path / fn).write_text(text)
    counts = f"{name}_step({name}_state *s, int32_t x)" in src[f"{name}.h"]
    main = MAIN_C.replace("NAME", name).replace("INPUT_T", "int32_t" if counts else "double")
    (tmp_path / "main.c").write_text(main)
    exe = tmp_path / "run"
    subprocess.run(
        [GCC, "-std=c99", "-O2", "-Wall", "-Werror", "-pedantic", "-o", str(exe),
         str(tmp_path / "main.c"), str(tmp_path / f"{name}.c"), "-lm"],
        check=True, capture_output=True, text=True,
    )
    y = _signal(f, _length(f), seed=3)
    ref = f.apply(y)
    if getattr(ref, "ndim", 1) > 1:  # state-variable filter: name_step gives the highest order
        ref = ref[-1]
    x = f.quantize(y)[0] if counts else y
    (tmp_path / "in.txt").write_text("\n".join(f"{float(v):.17g}" for v in x) + "\n")
    subprocess.run([str(exe), str(tmp_path / "in.txt"), str(tmp_path / "out.txt")], check=True)
    out = np.array([float(t) for t in (tmp_path / "out.txt").read_text().split()])
    assert out.shape == ref.shape
    np.testing.assert_array_equal(np.isnan(out), np.isnan(ref))
    ok = ~np.isnan(ref)
    assert np.max(np.abs(out[ok] - ref[ok])) <= 1e-9 * np.max(np.abs(ref[ok]))


@pytest.mark.parametrize("name", sorted(REALISATIONS))
def test_the_error_norm_function_and_method_agree(name):
    """od.error_norm(f) is f.error_norm() for every realisation (the notch and the
    state-variable filter define J their own way; the others against their parent design)."""
    f = REALISATIONS[name]
    if name == "fir_custom":  # custom taps have no continuous parent: both refuse alike
        for fn in (od.error_norm, type(f).error_norm):
            with pytest.raises(ValueError, match="no continuous parent"):
                fn(f)
        return
    assert od.error_norm(f) == f.error_norm()
    assert od.error_norm(f, db=False) == pytest.approx(10 ** (f.error_norm() / 10), rel=1e-12)


@pytest.mark.parametrize("name", sorted(REALISATIONS))
@settings(max_examples=10, deadline=None)
@given(data=st.data())
def test_nan_policies_agree_between_stream_and_batch(name, data):
    """A NaN sample: "raise" refuses it in apply and in the stream; "propagate" marks the same
    outputs NaN in both, for any chunking; reset() gives a fresh stream."""
    f = REALISATIONS[name]
    y = _signal(f, _length(f), seed=4)
    y[data.draw(st.integers(0, y.size - 1), label="NaN position")] = np.nan
    with pytest.raises(ValueError, match="NaN|nan|finite"):
        f.apply(y)
    with pytest.raises(ValueError, match="NaN|nan|finite"):
        f.stream().process(y)
    ref = f.apply(y, nan_policy="propagate")
    cut = data.draw(st.integers(0, y.size - 1), label="cut")
    s = f.stream(nan_policy="propagate")
    out = np.concatenate([np.asarray(s.process(y[:cut])), np.asarray(s.step(y[cut]))[..., None],
                          np.asarray(s.process(y[cut + 1:]))], axis=-1)
    np.testing.assert_array_equal(np.isnan(out), np.isnan(ref))
    ok = ~np.isnan(ref)
    assert np.max(np.abs(out[ok] - ref[ok]), initial=0.0) <= _tol(f, ref)
    s.reset()
    again = np.asarray(s.process(y))
    np.testing.assert_array_equal(np.isnan(again), np.isnan(ref))
    assert np.max(np.abs(again[ok] - ref[ok]), initial=0.0) <= _tol(f, ref)


# ---------------------------------------------------------------------- the sample rule
#
# One rule for every stream (orthodiff._validation.check_sample / check_chunk): a sample is a
# real number (int, float, numpy integer or floating scalar, 0-d real array); bool, str, bytes,
# None, complex, lists, datetime, masked values are a TypeError naming the sample number and the
# value; NaN/inf under nan_policy="raise" a ValueError naming the sample number (counted from
# the start of the stream or its last reset) and the value.  The state is unchanged on an error.

BAD_SAMPLES = ["1.0", b"1", None, True, np.bool_(False), 1 + 2j, np.complex64(1.0), [1.0],
               (1.0,), np.array([1.0, 2.0]), object(), Decimal("1.5"),
               np.datetime64("2020-01-01"), np.ma.masked]
BAD_CHUNKS = {
    "list of str": (["1.0", "2.0"], "dtype <U3"),
    "object": (np.array([1.0, None]), "dtype object"),
    "bool": (np.array([True, False]), "dtype bool"),
    "complex": (np.array([1 + 1j, 2.0]), "dtype complex128"),
    "datetime64": (np.arange(2).astype("datetime64[s]"), "dtype datetime64"),
    "masked": (np.ma.masked_array([1.0, 2.0], mask=[0, 1]), r"masked array.*filled\(np.nan\)"),
}


def _fed(f, s, y, k):
    """Feed y[:k] into s: half as a chunk, the rest sample by sample; return the outputs."""
    h = k // 2
    parts = [np.asarray(s.process(y[:h]))]
    parts += [np.asarray(s.step(v))[..., None] for v in y[h:k]]
    return np.concatenate(parts, axis=-1)


def _assert_stream_equals(out, ref, f):
    np.testing.assert_array_equal(np.isnan(out), np.isnan(ref))
    ok = ~np.isnan(ref)
    assert np.max(np.abs(out[ok] - ref[ok]), initial=0.0) <= _tol(f, ref)


@pytest.mark.parametrize("name", sorted(REALISATIONS))
def test_a_sample_that_is_not_a_real_number_is_a_type_error_naming_it(name):
    f = REALISATIONS[name]
    y = _signal(f, _length(f), seed=5)
    ref = f.apply(y)
    s = f.stream()
    k = 17
    head = _fed(f, s, y, k)
    for bad in BAD_SAMPLES:
        with pytest.raises(TypeError, match=rf"^sample {k} of the stream is .* \(\w+\); a "
                                            "sample must be a real number"):
            s.step(bad)
    for chunk, pattern in BAD_CHUNKS.values():
        with pytest.raises(TypeError, match=pattern):
            s.process(chunk)
    with pytest.raises(ValueError, match=r"chunk must be 1-D, got shape \(2, 3\)"):
        s.process(np.zeros((2, 3)))  # a shape is a value: ValueError for every stream kind
    with pytest.raises(ValueError, match=r"chunk must be 1-D; use step\(\)"):
        s.process(1.0)
    assert s.samples_seen == k  # nothing consumed, the state unchanged
    _assert_stream_equals(np.concatenate([head, np.asarray(s.process(y[k:]))], axis=-1), ref, f)


@pytest.mark.parametrize("name", sorted(REALISATIONS))
def test_every_real_number_kind_is_a_sample(name):
    f = REALISATIONS[name]
    y = _signal(f, _length(f), seed=6)
    v = float(np.rint(y[40]))
    goods = [int(v), v, np.float32(v), np.int16(v), np.float64(v), np.array(v),
             np.array(int(v), dtype=np.int32), Fraction(int(v))]
    outs = []
    for g in goods:
        s = f.stream()
        s.process(y[:40])
        outs.append(np.asarray(s.step(g)))
        assert s.samples_seen == 41
    for o in outs[1:]:
        np.testing.assert_array_equal(o, outs[0])


@pytest.mark.parametrize("name", sorted(REALISATIONS))
@settings(max_examples=15, deadline=None)
@given(data=st.data())
def test_a_non_finite_sample_is_named_by_its_number_from_the_start_or_reset(name, data):
    f = REALISATIONS[name]
    y = _signal(f, _length(f), seed=7)
    ref = f.apply(y)
    k = data.draw(st.integers(0, 60), label="samples before")
    j = data.draw(st.integers(0, 5), label="index in the chunk")
    bad = data.draw(st.sampled_from([math.nan, math.inf, -math.inf]), label="value")
    s = f.stream()
    head = _fed(f, s, y, k) if k else np.zeros(np.shape(ref)[:-1] + (0,))
    chunk = y[k:k + 6].copy()
    chunk[j] = bad
    with pytest.raises(ValueError, match=rf"^sample {k + j} of the stream \(chunk\[{j}\]\) is "
                                         rf"{bad!r}; .*nan_policy='propagate'"):
        s.process(chunk)
    with pytest.raises(ValueError, match=rf"^sample {k} of the stream is {bad!r}; "):
        s.step(bad)
    assert s.samples_seen == k
    _assert_stream_equals(np.concatenate([head, np.asarray(s.process(y[k:]))], axis=-1), ref, f)
    s.reset()
    assert s.samples_seen == 0
    with pytest.raises(ValueError, match=rf"^sample 0 of the stream is {bad!r}; "):
        s.step(bad)
    p = f.stream(nan_policy="propagate")
    yb = y.copy()
    yb[k + j] = bad
    _fed(f, p, yb, k + j + 1)
    p.process(yb[k + j + 1:])
    assert p.samples_seen == y.size  # non-finite samples are counted like the others


@pytest.mark.parametrize("name", sorted(REALISATIONS))
def test_reset_arguments_are_checked_like_samples(name):
    """A steady-state value or a history handed to reset() must be real numbers too."""
    f = REALISATIONS[name]
    s = f.stream()
    params = inspect.signature(s.reset).parameters
    if "x0" in params:
        for bad in ("1.0", True, 1j, math.nan):
            with pytest.raises(ValueError, match="x0="):
                s.reset(x0=bad)
    if "history" in params:
        for bad in (["1.0", "2.0"], np.array([True, False]), np.array([1j, 2.0])):
            with pytest.raises(TypeError, match="dtype"):
                s.reset(history=bad)
    assert s.samples_seen == 0


@pytest.mark.parametrize("name", sorted(REALISATIONS))
def test_an_integer_sample_beyond_the_float_range_is_a_value_error(name):
    f = REALISATIONS[name]
    s = f.stream()
    s.process(_signal(f, 3))
    with pytest.raises(ValueError, match="sample 3 of the stream.*(401 digits|outside the "
                                         "input_bits)"):
        s.step(10**400)
    assert s.samples_seen == 3
