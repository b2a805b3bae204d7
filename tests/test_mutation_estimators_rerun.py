"""Holes of the session-6 partial re-run of estimation/estimators.py (the functions changed
after the session-5 runs; docs/mutation/estimators_rerun.md)."""

import warnings

import numpy as np
import pytest

from orthodiff import estimation as est

MAKERS = [
    lambda: est.Gradient(5.0),
    lambda: est.DREM(5.0),
    lambda: est.ModifiedDREM(5.0, p=1.0),
    lambda: est.GDREM(5.0, p=1.0),
    lambda: est.AlgebraicLS(),
]


@pytest.mark.parametrize("make", MAKERS)
@pytest.mark.parametrize("big", [(0, 0), (0, 1), (1, 0)])
def test_one_huge_entry_anywhere_takes_the_general_path(make, big):
    # _fast_update 76 (the size of the last row only) and 80 (r[1] counted twice): a 1e100
    # entry outside what the mutants measure let the Python-float law square it to inf
    Phi = np.array([[1.0, 0.5], [0.25, 2.0]])
    Phi[big] = 1e100
    theta = np.array([0.75, -1.5])
    Y = Phi @ theta
    e, ref = make(), make()
    for x in (e, ref):  # a first update validates ts: the fast path is open from the second
        x.reset(n_params=2)
        x.update(np.zeros(2), np.eye(2), 0.01)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = e.update(Y, Phi, 0.01)                    # float64 arrays: the fast path's input
        want = ref.update(Y.tolist(), Phi.tolist(), 0.01)  # lists: the general path
    assert np.all(np.isfinite(got))
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=0.0)
    np.testing.assert_array_equal(e.last_adapted, ref.last_adapted)


def test_gradient_flags_a_parameter_whose_row_of_gamma_phi_t_phi_has_one_nonzero_entry():
    # Gradient._step2 131, 136 ("and" for "or"): with orthogonal columns Phi^T Phi is diagonal,
    # so each parameter's row has one nonzero entry and both parameters are adapted
    e = est.Gradient(2.0)
    e.reset(n_params=2)
    e.update(np.array([0.0, 0.0]), np.array([[1.0, 1.0], [1.0, 2.0]]), 0.1)  # validates ts:
    # the next updates take the two-parameter fast path (the one the mutants change)
    e.update(np.array([1.0, 2.0]), np.array([[1.0, 0.0], [0.0, 3.0]]), 0.1)
    assert e.last_adapted.tolist() == [True, True]
    e.update(np.array([1.0, 0.0]), np.array([[1.0, 0.0], [0.0, 0.0]]), 0.1)
    assert e.last_adapted.tolist() == [True, False]
    e.update(np.array([0.0, 1.0]), np.array([[0.0, 0.0], [0.0, 3.0]]), 0.1)
    assert e.last_adapted.tolist() == [False, True]
