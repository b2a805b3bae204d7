"""orthodiff.detection.residual: linear residuals of several signals (annihilation, streams,
one combined FIR)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import orthodiff as od
from orthodiff.detection import (
    LinearResidual,
    NotchFilter,
    ResidualTerm,
)


def _pair(T=5e-3, ts=1e-4):
    d = od.Jacobi(alpha=3, beta=3, N=0, T=T)
    return d.discretize(ts, order=1), d.discretize(ts, order=2)

W0, Q = 946.1, 30.0  # the thesis notch of 4.1.3 (as in test_detection_notch.py)


def test_residual_annihilates_consistent_signals():
    f1, f2 = _pair()
    res = LinearResidual([ResidualTerm(f2, 2.0, "y"), ResidualTerm(f1, -2.0, "v")])
    t = np.arange(500) * 1e-4
    y = 3 * t**2 - t + 7
    r = res.apply(y=y, v=6 * t - 1)
    assert np.all(np.isnan(r[: res.warmup]))
    np.testing.assert_allclose(r[res.warmup :], 0.0, atol=1e-8)
    assert res.inputs == ("y", "v")


@settings(max_examples=15, deadline=None)
@given(cuts=st.lists(st.integers(0, 400), max_size=5))
def test_residual_stream_equals_batch_with_notch_and_offset(cuts):
    f1, f2 = _pair()
    res = LinearResidual([ResidualTerm(f2, 4.0, "y"), ResidualTerm(f1, -1.0, "F")],
                         post=NotchFilter(W0, Q, 1e-4), remove_offset=True)
    rng = np.random.default_rng(7)
    y, F = rng.normal(size=400) + 3.0, rng.normal(size=400) - 40.0
    ref = res.apply(y, F)
    s = res.stream()
    parts, prev = [], 0
    for c in sorted(cuts) + [400]:
        parts.append(s.process(y[prev:c], F[prev:c]))
        prev = c
    np.testing.assert_allclose(np.concatenate(parts), ref, rtol=1e-10, atol=1e-9,
                               equal_nan=True)


def test_residual_combine_gives_one_fir_equal_to_sum():
    d = od.Jacobi(alpha=5, beta=5, N=0, T=2e-3)
    fl = [d.discretize(1e-4, order=i) for i in range(3)]
    terms = [ResidualTerm(f, g, "y") for f, g in zip(fl, (2.0, -1.0, 0.5))]
    sep = LinearResidual(terms)
    comb = LinearResidual(terms, combine=True)
    assert len(comb.terms) == 1 and comb.cost().operations < sep.cost().operations
    y = np.random.default_rng(8).normal(size=300)
    np.testing.assert_allclose(comb.apply(y), sep.apply(y), rtol=1e-10, equal_nan=True)


def test_residual_errors():
    f1, f2 = _pair()
    g = od.Jacobi(alpha=3, beta=3, N=0, T=8e-3).discretize(1e-4, order=1)
    with pytest.raises(ValueError, match="delay"):
        LinearResidual([ResidualTerm(f2, 1.0, "y"), ResidualTerm(g, 1.0, "F")])
    h = od.Jacobi(alpha=3, beta=3, N=0, T=5e-3).discretize(2e-4, order=1)
    with pytest.raises(ValueError, match="sampling period"):
        LinearResidual([ResidualTerm(f1, 1.0, "y"), ResidualTerm(h, 1.0, "F")])
    res = LinearResidual([ResidualTerm(f2, 1.0, "y"), ResidualTerm(f1, -1.0, "F")])
    with pytest.raises(ValueError, match="same shape"):
        res.apply(np.zeros(100), np.zeros(99))
    with pytest.raises(ValueError, match="expected 2"):
        res.apply(np.zeros(100))
    with pytest.raises(ValueError, match="DiscreteFilter"):
        ResidualTerm("not a filter")


def test_linear_residual_is_a_residual_generator_not_a_filter():
    """LinearResidual has several named inputs: it is documented as a residual generator
    with its own small interface, and refuses to be used where a filter is expected."""
    from orthodiff.discrete.base import DiscreteFilter

    f1, f2 = _pair()
    res = LinearResidual([ResidualTerm(f2, 1.0, "y"), ResidualTerm(f1, -1.0, "F")])
    assert not isinstance(res, DiscreteFilter)
    for attr in ("frequency_response", "error_norm", "to_c", "to_dict", "order",
                 "differentiator"):
        assert not hasattr(res, attr), attr
    # its own interface
    assert res.inputs == ("y", "F") and res.ts == f1.ts and res.delay == f1.delay
    assert res.cost().operations == f1.cost().operations + f2.cost().operations + 1
    y = np.random.default_rng(9).normal(size=300)
    np.testing.assert_array_equal(res(y, y), res.apply(F=y, y=y))
    with pytest.raises(ValueError, match="DiscreteFilter"):
        ResidualTerm(res)
    with pytest.raises(ValueError, match="DiscreteFilter"):
        LinearResidual([ResidualTerm(f1)], post=res)
