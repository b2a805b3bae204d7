"""One contract, checked for every realisation (FIR with each rule, IIR, state-variable filter,
recursive Jacobi, notch): the interface of :class:`orthodiff.discrete.base.DiscreteFilter`.

- ``apply`` keeps the shape (a state-variable filter adds one leading axis, one entry per order);
- a stream over any chunking (``process`` pieces and single ``step`` calls) equals ``apply``,
  warm-up NaNs included (exactly for the integer recursion, to rounding otherwise);
- the JSON round trip is bit-exact, through the front door and through the class itself;
- the C99 source compiles with ``gcc -std=c99 -Wall -Werror -pedantic`` and its ``name_step``
  equals ``apply`` sample by sample;
- ``cost()`` is a :class:`Cost`, ``error_norm()`` one float.
"""

from __future__ import annotations

import math
import shutil
import subprocess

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
GCC = shutil.which("gcc")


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
@settings(max_examples=8, deadline=None)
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


@pytest.mark.skipif(GCC is None, reason="gcc not available")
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
@settings(max_examples=5, deadline=None)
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
