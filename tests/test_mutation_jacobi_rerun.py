"""Holes of the session-6 re-run of families/jacobi.py (docs/mutation/jacobi_rerun.md).

The Jacobi kernel at a singular window end (an exponent alpha - n or beta - n below 0) is
infinite; with terms of mixed signs their sum is inf - inf, and the library gives the signed
infinity of the leading factor.  The sign is checked against the kernel just inside the
window (the ordinary interior formula), at each end on its own."""

import numpy as np
import pytest

import orthodiff as od


@pytest.mark.parametrize(("alpha", "beta", "N", "theta", "t"), [
    (2.0, -0.5, 1, -0.6, 1.0),   # only t = T is singular: the t = 0 end is skipped first
    (0.5, -0.9, 1, -0.6, 1.0),
    (-0.3, -0.5, 2, 0.3, 0.0),
    (-0.3, -0.9, 2, -0.6, 1.0),
    (-0.3, 2.0, 1, 0.3, 0.0),
    (-0.5, -0.5, 1, 0.3, 1.0),
])
def test_singular_end_alone_is_the_infinity_of_the_sign_just_inside(alpha, beta, N, theta, t):
    # _singular_limit 20 (break instead of continue: the second end never reached) and
    # _edge_factor 11 (the factor divided by P_m(edge): the leading sum changes sign for
    # these designs)
    T = 0.25
    d = od.Jacobi(alpha=alpha, beta=beta, N=N, T=T, theta=theta)
    terms = [c * d._edge_factor(m, 0, 1.0 if t == 0 else -1.0)
             for m, c in enumerate(d._coeffs) if c != 0.0]
    assert min(terms) < 0 < max(terms)  # mixed signs: the NaN path is the one tested
    inside = d.kernel([T * (1e-9 if t == 0 else 1 - 1e-9)])[0]
    got = d.kernel([t * T])[0]
    assert np.isinf(got) and np.sign(got) == np.sign(inside), (got, inside)
