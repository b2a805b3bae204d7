"""The DREM family at any regressor scale float64 holds.

The laws are backward-Euler steps ``(theta + cf sol) / (1 + cf)`` with ``cf = ts gamma rate``
and ``rate = |det Phi|^p`` (or ``|det R_1|^p``).  For regressors of size 1e80 the rate
overflows float64 although ``det`` and the solution ``sol = Phi^{-1} Y`` do not; the step is
then ``sol``.  The oracle here is the step evaluated with 60 digits (mpmath), and the exact
solution ``theta`` the data were made from.
"""

import warnings

import mpmath
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from orthodiff import estimation as est

mpmath.mp.dps = 60

ESTIMATORS = [
    lambda: est.DREM(10.0),
    lambda: est.ModifiedDREM(10.0, p=1.0),
    lambda: est.ModifiedDREM(10.0, p=2.5),
    lambda: est.GDREM(10.0, p=1.0),
    lambda: est.GDREM(10.0, p=3.0),
]


def _exact_step(theta, Phi, Y, ts, gamma, name, p):
    """One step of the law in 60 digits: rate from det (square) or the QR's R_1 (tall)."""
    A = mpmath.matrix(Phi.tolist())
    b = mpmath.matrix(Y.tolist())
    sol = mpmath.lu_solve(A, b) if A.rows == A.cols else mpmath.qr_solve(A, b)[0]
    if A.rows == A.cols:
        det = mpmath.det(A)
    else:
        det = mpmath.sqrt(mpmath.det(A.T * A))  # |det R_1| at full rank
    rate = det**2 if name == "DREM" else abs(det) ** p
    cf = mpmath.mpf(ts) * gamma * rate
    return [float((mpmath.mpf(t) + cf * s) / (1 + cf)) for t, s in zip(theta, sol)]


@pytest.mark.parametrize("make", ESTIMATORS)
@given(log_scale=st.floats(-2.0, 150.0), n=st.sampled_from([2, 3]),
       seed=st.integers(0, 2**32 - 1))
def test_one_step_equals_the_law_in_60_digits_at_any_scale(make, log_scale, n, seed):
    rng = np.random.default_rng(seed)
    m = n if make().name != "GDREM" else n + 1
    Phi = rng.normal(size=(m, n)) * 10.0 ** (log_scale / n)  # det ~ 10**log_scale
    theta_true = rng.normal(size=n)
    Y = Phi @ theta_true
    theta0 = rng.normal(size=n)
    s = np.linalg.svd(Phi, compute_uv=False)
    if s[-1] < 1e-6 * s[0]:
        return  # ill-conditioned draw: the 60-digit oracle and float64 solve differ
    e = make()
    p = getattr(e, "p", 2.0)
    want = _exact_step(theta0, Phi, Y, 1e-3, 10.0, e.name, p)
    for path in ("run", "update"):
        e = make()
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # no overflow RuntimeWarning, no NaN
            warnings.simplefilter("ignore", est.NotAdaptedWarning)  # one step: little gain
            if path == "run":
                e.reset(theta0)
                got = e.run(Y[None], Phi[None], 1e-3, initial=theta0).final
            else:
                e.reset(theta0)
                got = e.update(Y, Phi, 1e-3)
        assert np.all(np.isfinite(got)), (path, got)
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9 * np.abs(want).max(),
                                   err_msg=path)


@pytest.mark.parametrize("make", ESTIMATORS)
def test_regressors_of_size_1e100_give_the_solution(make):
    # |det Phi|^p is beyond float64 (det ~ 1e200 for 2 x 2); the estimate is Phi^{-1} Y
    rng = np.random.default_rng(7)
    e = make()
    m = 2 if e.name != "GDREM" else 3
    Phi = rng.normal(size=(40, m, 2)) * 1e100
    theta = np.array([1.5, -0.25])
    Y = Phi @ theta
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = e.run(Y, Phi, 1e-2)
        e.reset(n_params=2)
        online = [e.update(Y[k], Phi[k], 1e-2) for k in range(3)]
    np.testing.assert_allclose(res.theta, np.broadcast_to(theta, res.theta.shape), rtol=1e-12)
    np.testing.assert_allclose(online, [theta] * 3, rtol=1e-12)
    np.testing.assert_array_equal(res.report.remaining, [0.0, 0.0])


@pytest.mark.parametrize("make", ESTIMATORS[:3])
def test_a_singular_square_sample_holds_the_estimate_without_a_floating_point_warning(make):
    # det Phi = 0 with adj(Phi) Y != 0 (rank 1): the step's limit adj(Phi) Y / det is not
    # used (rate 0), and computing it must not warn "divide by zero" (ModifiedDREM._combine)
    Phi = np.array([[[1.0, 1.0], [0.0, 0.0]], [[1.0, 0.0], [0.0, 1.0]]])  # det exactly 0
    Y = np.array([[1.0, 2.0], [1.0, 2.0]])
    e = make()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.simplefilter("ignore", est.NotAdaptedWarning)
        theta = e.run(Y, Phi, 0.1).theta
        e.reset(n_params=2)
        first = e.update(Y[0], Phi[0], 0.1)
        e.reset(n_params=2)
        first_general = e.update(Y[0].tolist(), Phi[0].tolist(), 0.1)  # not the fast path
    np.testing.assert_array_equal(theta[0], [0.0, 0.0])
    np.testing.assert_array_equal(first, [0.0, 0.0])
    np.testing.assert_array_equal(first_general, [0.0, 0.0])
    assert np.all(theta[1] > 0)  # the regular sample adapts toward (1, 2)
