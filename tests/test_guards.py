"""Guards against absurd or dangerous designs (issue 10, items 1, 5, 6, 18)."""

from __future__ import annotations

import warnings

import pytest

import orthodiff as od
from orthodiff.discrete.fir import design_fir
from orthodiff.discrete.iir import design_iir
from orthodiff.discrete.recursive import design_recursive

# ----------------------------------------------------------------- item 5: order must be explicit
JAC = od.Jacobi(alpha=3, beta=3, N=1, T=2e-3)
LAG = od.Laguerre(alpha=3, N=1, T=1e-3)
TS = 1e-4

OMITTED = {
    "discretize": (lambda: JAC.discretize(TS), lambda: JAC.discretize(TS, order=0)),
    "fir_window": (lambda: JAC.fir_window(TS), lambda: JAC.fir_window(TS, order=0)),
    "to_iir": (lambda: LAG.to_iir(TS), lambda: LAG.to_iir(TS, order=0)),
    "to_recursive": (lambda: JAC.to_recursive(TS), lambda: JAC.to_recursive(TS, order=0)),
    "design_fir": (lambda: design_fir(JAC, TS), lambda: design_fir(JAC, TS, order=0)),
    "design_iir": (lambda: design_iir(LAG, TS), lambda: design_iir(LAG, TS, order=0)),
    "design_recursive": (lambda: design_recursive(JAC, TS),
                         lambda: design_recursive(JAC, TS, order=0)),
}


def _same(a, b) -> bool:
    if isinstance(a, tuple):
        return a[1] == b[1] and a[0] == b[0]
    return a.to_dict() == b.to_dict()


@pytest.mark.parametrize("name", sorted(OMITTED))
def test_omitting_order_is_deprecated_and_keeps_the_smoother(name):
    omitted, explicit = OMITTED[name]
    with pytest.warns(DeprecationWarning, match=r"pass order= explicitly: order=0 is the "
                      r"smoother, order=1 the first derivative") as rec:
        got = omitted()
    assert len([w for w in rec if w.category is DeprecationWarning]) == 1
    assert rec[0].filename == __file__  # attributed to the caller's line, not the library
    assert str(rec[0].message).startswith(f"{name}():")
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        want = explicit()
    assert _same(got, want)
