"""Tests for the mutation holes in the checks of ``estimation/estimators.py`` (issue 15).

The module-level functions (input checks, identifiability, excitation, batch least squares)
and the methods of :class:`ExcitationReport`; docs/mutation/estimators_checks.md classifies
the survivors.  The facts asserted are independent of the library: ``numpy.linalg.lstsq``,
``svd`` and ``matrix_rank`` on the column-normalised stacked regressor, the documented rank
tolerance ``max(M, N) eps s_max`` (or ``rcond s_max``), relations between regressors built by
hand (so their coefficients are known), determinants by ``numpy.linalg.det``, excitation
intervals and first times from their definitions (a plain Python loop), and the documented
messages written out in full with the values they must name.
"""

from __future__ import annotations

import math
import re
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from orthodiff import estimation as est
from orthodiff.estimation import ExcitationReport, IdentifiabilityError

EPS = np.finfo(np.float64).eps
T = np.arange(60) * 0.1
X, U = np.sin(T), np.cos(1.7 * T)


def _full(text):
    """``match=`` for a message compared in full."""
    return "^" + re.escape(text) + "$"


def _normalised(A):
    return A / np.linalg.norm(A, axis=0)


def _svals(A):
    """Singular values of the column-normalised stacked regressor (numpy, the reference)."""
    return np.linalg.svd(_normalised(A), compute_uv=False)


def _id_message(what, A, rank, rcond=None):
    """The documented identifiability message as a regex: singular values below the
    tolerance are rounding noise (any number), the others are compared at 3 digits."""
    M, p = A.shape
    s = _svals(A)
    tol = (max(M, p) * EPS if rcond is None else rcond) * s[0]
    rule = "max(M, N) * eps * s_max" if rcond is None else f"rcond * s_max, rcond={rcond:g}"
    svals = r", ".join(re.escape(f"{v:.3g}") if v > 1e3 * M * EPS * s[0] else r"[-+.e0-9]+"
                       for v in s)
    return ("^" + re.escape(
        f"{what} over the whole record, so the parameters are not identifiable: the "
        f"column-normalised regressor has rank {rank} < n_params={p} (singular values ")
        + svals + re.escape(
        f"; tolerance {rule} = {tol:.3g}); remove one of them from the model, or excite the "
        "system so that they differ") + "$")


# ------------------------------------------------------------------ gains, rtol, p, ts


@pytest.mark.parametrize("cls", [est.GDREM, est.ModifiedDREM, est.DREM])
def test_vector_estimators_refuse_a_gain_matrix_naming_its_shape(cls):
    with pytest.raises(ValueError, match=_full(
            "gain has shape (2, 2); give a scalar, one positive gain per parameter")):
        cls(np.eye(2))


def test_gradient_accepts_a_positive_definite_matrix_and_refuses_three_dimensions():
    g = np.array([[2.0, -0.5], [-0.5, 3.0]])  # negative entries, positive definite
    e = est.Gradient(g)
    e.reset(n_params=2)
    assert e.gain_diagonal.tolist() == [2.0, 3.0]
    assert np.array_equal(e.gamma, g)
    with pytest.raises(ValueError, match=_full(
            "gain has shape (2, 2, 2); give a scalar, one positive gain per parameter, or a "
            "positive-definite matrix")):
        est.Gradient(np.ones((2, 2, 2)))


@pytest.mark.parametrize("gain, text", [
    (math.inf, "gain=inf must be finite"),
    ([1.0, math.nan], "gain=[1.0, nan] must be finite"),
    (0.0, "gain=0.0 must be > 0 (every adaptation gain gamma_i > 0)"),
    ([1.0, -2.0], "gain=[1.0, -2.0] must be > 0 (every adaptation gain gamma_i > 0)"),
    ("abc", "gain must be an array of real numbers (could not convert string to float: "
            "'abc')"),
])
def test_invalid_gains_are_named_in_full(gain, text):
    with pytest.raises(ValueError, match=_full(text)):
        est.GDREM(gain)


@pytest.mark.parametrize("gain, text", [
    (np.ones((2, 3)), "gain matrix of shape (2, 3) must be square and symmetric"),
    ([[1.0, 0.5], [0.6, 1.0]], "gain matrix of shape (2, 2) must be square and symmetric"),
    ([[1.0, 2.0], [2.0, 1.0]], "gain matrix must be positive definite"),  # eigenvalue -1
    ([[1.0, math.inf], [math.inf, 1.0]], "gain=[[1.0, inf], [inf, 1.0]] must be finite"),
])
def test_invalid_gain_matrices_are_named_in_full(gain, text):
    with pytest.raises(ValueError, match=_full(text)):
        est.Gradient(gain)


def test_gain_matrix_symmetry_is_to_rounding_only():
    # asymmetric by 1e-13 relative: beyond rtol=1e-12 of np.allclose -> refused ...
    with pytest.raises(ValueError, match="must be square and symmetric"):
        est.Gradient([[1.0, 0.5], [0.5 + 1e-9, 1.0]])
    # ... and symmetric to the last bit: accepted
    est.Gradient([[1.0, 0.5], [0.5, 1.0]])


def test_scalar_and_vector_gains_give_one_gain_per_parameter():
    e = est.GDREM(2.5)
    e.reset(n_params=3)
    assert e.gain_diagonal.tolist() == [2.5, 2.5, 2.5]
    user = np.array([1.0, 4.0])
    e = est.ModifiedDREM(user)
    e.reset(n_params=2)
    user[0] = 100.0  # the estimator's gains are its own copy from the reset on
    assert e.gain_diagonal.tolist() == [1.0, 4.0]
    with pytest.raises(ValueError, match=_full(
            "gain has 3 entries but the regressor has n_params=2 parameters (one gain per "
            "parameter)")):
        est.GDREM([1.0, 2.0, 3.0]).reset(n_params=2)


def test_the_gains_drive_the_backward_euler_step():
    """One sample Phi = I, Y = (1, 1), ts = 0.5 from 0: theta_i = ts g_i / (1 + ts g_i)."""
    with pytest.warns(est.NotAdaptedWarning, match="adapted too little"):
        res = est.GDREM([1.0, 3.0]).run(np.ones((1, 2)), np.eye(2)[None], 0.5)
    assert np.allclose(res.theta[0], [0.5 / 1.5, 1.5 / 2.5], rtol=1e-14)
    assert res.report.gain.tolist() == [1.0, 3.0]


@pytest.mark.parametrize("rtol, text", [
    (-0.1, "rtol=-0.1 must satisfy 0 <= rtol < 1 (a relative rank tolerance)"),
    (1.0, "rtol=1.0 must satisfy 0 <= rtol < 1 (a relative rank tolerance)"),
    ("x", "rtol='x' must be a real number"),
])
def test_invalid_rtol_is_named_in_full(rtol, text):
    with pytest.raises(ValueError, match=_full(text)):
        est.GDREM(1.0, rtol=rtol)


def test_rtol_bounds_are_inclusive_at_zero():
    assert est.GDREM(1.0, rtol=0.0).rtol == 0.0
    e = est.GDREM(1.0, rtol=0.999)
    assert e.rtol == 0.999 and type(e.rtol) is float


@pytest.mark.parametrize("p, text", [
    (0, "p=0 must be > 0 (the exponent of |det Phi|^p, p in (0, inf))"),
    (-1.5, "p=-1.5 must be > 0 (the exponent of |det Phi|^p, p in (0, inf))"),
    ("2", "p='2' must be a real number"),
])
@pytest.mark.parametrize("cls", [est.GDREM, est.ModifiedDREM])
def test_invalid_p_is_named_in_full(cls, p, text):
    with pytest.raises(ValueError, match=_full(text)):
        cls(1.0, p=p)


def test_a_small_p_is_the_exponent_of_the_determinant():
    # Phi = diag(2, 3): |det| = 6; rate = 6^p (unit gains)
    Phi = np.diag([2.0, 3.0])[None].repeat(2, axis=0)
    assert np.allclose(est.excitation(Phi, 0.1).rate, 6.0, rtol=1e-13)  # default p = 1
    for p in (0.5, 1e-3, 2):
        rep = est.excitation(Phi, 0.1, p=p)
        assert np.allclose(rep.rate, 6.0 ** p, rtol=1e-13)
        assert est.GDREM(1.0, p=p).p == p


@pytest.mark.parametrize("ts, text", [(0, "ts=0 must be > 0"), (-1e-3, "ts=-0.001 must be > 0"),
                                      ("a", "ts='a' must be a real number")])
def test_invalid_sampling_period_is_named_in_full(ts, text):
    with pytest.raises(ValueError, match=_full(text)):
        est.GDREM(1.0).run(np.ones(3), np.ones((3, 1)), ts)
    with pytest.raises(ValueError, match=_full(text)):
        est.GDREM(1.0).update(np.ones(1), np.ones((1, 1)), ts)


# ------------------------------------------------------------------ nan policies


def _with_gap():
    Y, Phi = np.ones((4, 1)), np.ones((4, 1, 1))
    Y[2, 0] = np.nan
    return Y, Phi


def test_nan_policy_raise_names_the_first_bad_sample():
    Y, Phi = _with_gap()
    msg = ("Y or Phi contains NaN or inf at sample 2 (e.g. the warm-up of a FIR filter): slice "
           "the data from Regression.start, or pass nan_policy='omit' to hold the estimate "
           "there")
    with pytest.raises(ValueError, match=_full(msg)):
        est.GDREM(1.0).run(Y, Phi, 0.1, nan_policy="raise")
    with pytest.raises(ValueError, match=_full(msg)):
        est.least_squares(Y, Phi, nan_policy="raise")


def test_nan_policy_skip_is_deprecated_and_omits():
    Y, Phi = _with_gap()
    with pytest.warns(DeprecationWarning, match=_full(
            "nan_policy='skip' is deprecated; use nan_policy='omit' (the same: the sample is "
            "omitted from the update and the estimate held)")):
        res = est.GDREM(100.0).run(Y, Phi, 0.5, nan_policy="skip")
    assert res.theta[2, 0] == res.theta[1, 0]
    assert res.report.adapted[:, 0].tolist() == [True, True, False, True]


@pytest.mark.parametrize("policy", ["bogus", None, 3])
def test_unknown_nan_policy_is_named_in_full(policy):
    text = f"nan_policy={policy!r} must be one of ('raise', 'omit')"
    with pytest.raises(ValueError, match=_full(text)):
        est.GDREM(1.0).run(np.ones(3), np.ones((3, 1)), 0.1, nan_policy=policy)
    with pytest.raises(ValueError, match=_full(text)):
        est.least_squares(np.ones(3), np.ones((3, 1)), nan_policy=policy)


def test_least_squares_does_not_know_the_deprecated_skip():
    with pytest.raises(ValueError, match=_full(
            "nan_policy='skip' must be one of ('raise', 'omit')")):
        est.least_squares(np.ones(3), np.ones((3, 1)), nan_policy="skip")


def test_omit_drops_a_sample_with_any_bad_entry_of_y_or_of_phi():
    rng = np.random.default_rng(3)
    Phi = rng.normal(size=(12, 2, 3))
    Y = rng.normal(size=(12, 2))
    Y[1, 1] = np.nan        # only the left-hand side of one equation
    Phi[4, 0, 2] = np.inf   # only one regressor entry
    Phi[7, 1, 0] = -np.inf
    keep = np.ones(12, dtype=bool)
    keep[[1, 4, 7]] = False
    ref, *_ = np.linalg.lstsq(Phi[keep].reshape(-1, 3), Y[keep].reshape(-1), rcond=None)
    assert np.allclose(est.least_squares(Y, Phi), ref, rtol=1e-12, atol=1e-14)
    assert np.allclose(est.least_squares(Y, Phi, nan_policy="omit"), ref, rtol=1e-12,
                       atol=1e-14)
    with pytest.raises(ValueError, match="at sample 1 "):
        est.least_squares(Y, Phi, nan_policy="raise")
    Y[1, 1] = 0.0
    with pytest.raises(ValueError, match="at sample 4 "):
        est.least_squares(Y, Phi, nan_policy="raise")


# ------------------------------------------------------------------ as_regression


def test_as_regression_shapes_a_plain_regression():
    Y, Phi = est.as_regression([1, 2, 3], [[1, 2], [3, 4], [5, 6]])
    assert Y.shape == (3, 1) and Phi.shape == (3, 1, 2)
    assert Y.dtype == Phi.dtype == np.float64
    assert Y[:, 0].tolist() == [1.0, 2.0, 3.0]
    assert Phi[:, 0, :].tolist() == [[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]]
    y0, phi0 = np.zeros((4, 2)), np.zeros((4, 2, 3))
    y1, phi1 = est.as_regression(y0, phi0)
    assert y1 is y0 and phi1 is phi0


@pytest.mark.parametrize("Y, Phi, text", [
    (np.zeros((5, 1)), np.zeros((5, 3)),
     "Y has shape (5, 1) and Phi has shape (5, 3); expected Y (n, n_eq) and Phi "
     "(n, n_eq, n_params) (or y (n,) with phi (n, n_params))"),
    (np.zeros(5), np.zeros((5, 1, 3)),
     "Y has shape (5,) and Phi has shape (5, 1, 3); expected Y (n, n_eq) and Phi "
     "(n, n_eq, n_params) (or y (n,) with phi (n, n_params))"),
    (np.zeros(5), np.zeros(5),
     "Y has shape (5,) and Phi has shape (5,); expected Y (n, n_eq) and Phi "
     "(n, n_eq, n_params) (or y (n,) with phi (n, n_params))"),
    (np.zeros((5, 2)), np.zeros((5, 1, 3)),
     "Phi has shape (5, 1, 3) but Y has shape (5, 2); Phi must be (n, n_eq, n_params) with "
     "(n, n_eq) == Y.shape"),
    (np.zeros((4, 1)), np.zeros((5, 1, 3)),
     "Phi has shape (5, 1, 3) but Y has shape (4, 1); Phi must be (n, n_eq, n_params) with "
     "(n, n_eq) == Y.shape"),
    (np.zeros(0), np.zeros((0, 3)), "Y and Phi are empty (n = 0 samples)"),
    (np.zeros((5, 0)), np.zeros((5, 0, 3)),
     "Phi has shape (5, 0, 3); need n_eq >= 1 and n_params >= 1"),
    (np.zeros(5), np.zeros((5, 0)), "Phi has shape (5, 1, 0); need n_eq >= 1 and n_params >= 1"),
    ("a", np.zeros((1, 1)), "Y must be an array of real numbers (could not convert string to "
                            "float: 'a')"),
    (np.zeros(1), "b", "Phi must be an array of real numbers (could not convert string to "
                       "float: 'b')"),
])
def test_as_regression_names_bad_shapes_in_full(Y, Phi, text):
    with pytest.raises(ValueError, match=_full(text)):
        est.as_regression(Y, Phi)
    with pytest.raises(ValueError, match=_full(text)):
        est.least_squares(Y, Phi)


# ------------------------------------------------------------------ least squares


def test_least_squares_equals_lstsq_whatever_the_column_scales():
    rng = np.random.default_rng(7)
    phi = rng.normal(size=(40, 3)) * [1e6, 1.0, 1e-6]
    theta = np.array([2e-6, -3.0, 4e5])
    y = phi @ theta + 1e-3 * rng.normal(size=40)
    ref, *_ = np.linalg.lstsq(phi, y, rcond=None)
    got = est.least_squares(y, phi)
    assert np.allclose(got, ref, rtol=1e-9, atol=0)


def test_least_squares_stacks_the_equations_of_every_sample():
    rng = np.random.default_rng(8)
    Phi = rng.normal(size=(5, 3, 2))
    Y = rng.normal(size=(5, 3))
    ref, *_ = np.linalg.lstsq(Phi.reshape(15, 2), Y.reshape(15), rcond=None)
    assert np.allclose(est.least_squares(Y, Phi), ref, rtol=1e-12, atol=1e-14)


def test_least_squares_square_system_is_solved_exactly():
    # as many equations as parameters: identifiable, the unique solution
    A = np.array([[2.0, 1.0], [1.0, 3.0]])
    assert np.allclose(est.least_squares(A @ [1.0, -1.0], A), [1.0, -1.0], rtol=1e-14)


def test_least_squares_rcond_refuses_a_badly_conditioned_regressor():
    phi = np.stack([X, X + 1e-3 * U], axis=1)
    A = phi
    s = _svals(A)
    assert 1e-4 < s[1] / s[0] < 1e-2
    est.least_squares(phi @ [1.0, 1.0], phi)  # fine by the default tolerance
    with pytest.raises(IdentifiabilityError, match=_id_message(
            "the regressors 'x', 'w' are (nearly) collinear: x - 1*w = 0", A, 1, rcond=0.05)
            .replace(re.escape("x - 1*w"), "x - w")):
        est.least_squares(phi @ [1.0, 1.0], phi, rcond=0.05, names=["x", "w"])


def test_least_squares_names_the_columns_given():
    x = np.stack([X, 0 * X, U, 0 * U], axis=1)
    with pytest.raises(IdentifiabilityError, match=_full(
            "regressor column(s) [1, 3] ('b', 'd') are identically zero: those parameters are "
            "not identifiable; remove them from the model or excite them")):
        est.least_squares(X, x, names=["a", "b", "c", "d"])
    with pytest.raises(IdentifiabilityError, match=_full(
            "regressor column(s) [1] ('column 1') are identically zero: those parameters are "
            "not identifiable; remove them from the model or excite them")):
        est.least_squares(X, x[:, :2])
    with pytest.raises(ValueError, match=_full(
            "names has 3 entries for n_params=4 regressor columns")):
        est.least_squares(X, x, names=["a", "b", "c"])
    with pytest.raises(IdentifiabilityError, match=r"^regressor column\(s\) \[1\] \('2'\) "):
        est.least_squares(X, x[:, :2], names=[1, 2])  # labels are str(name)


def test_too_few_equations_are_counted_after_dropping_bad_samples():
    Y, Phi = np.ones((3, 1)), np.array([[[1.0, 2.0]], [[np.nan, 1.0]], [[3.0, 1.0]]])
    with pytest.raises(IdentifiabilityError, match=_full(
            "only 1 finite equations for n_params=2 parameters; need at least 2 (a longer "
            "record, or fewer regressors)")):
        est.least_squares(Y[:2], Phi[:2])
    assert np.allclose(est.least_squares(Y, Phi), np.linalg.solve(Phi[[0, 2], 0], [1.0, 1.0]),
                       rtol=1e-13)


# ------------------------------------------------------------------ identifiability


def test_check_identifiable_returns_the_normalised_singular_values():
    for n in (3, 4, 60):  # short (no QR) and tall (QR first) stacks
        A = np.stack([X[:n], 1e3 * U[:n], np.ones(n)], axis=1)
        s = est.check_identifiable(A)
        assert np.allclose(s, _svals(A), rtol=1e-12)
        Y, Phi = A[:, :2].reshape(n, 1, 2), A.reshape(n, 1, 3)
        assert np.allclose(est.check_identifiable(Phi), _svals(A), rtol=1e-12)
        assert Y.shape[0] == n


def test_check_identifiable_leaves_out_whole_bad_samples():
    rng = np.random.default_rng(2)
    Phi = rng.normal(size=(6, 2, 3))
    Phi[3, 1, 0] = np.nan  # the whole sample 3 (both equations) is left out
    keep = [0, 1, 2, 4, 5]
    assert np.allclose(est.check_identifiable(Phi), _svals(Phi[keep].reshape(-1, 3)),
                       rtol=1e-12)


@pytest.mark.parametrize("Phi, text", [
    (np.zeros(5), "Phi has shape (5,); expected (n, n_eq, n_params)"),
    (np.zeros((5, 1, 1, 1)), "Phi has shape (5, 1, 1, 1); expected (n, n_eq, n_params)"),
    (np.zeros((5, 0)), "Phi has shape (5, 1, 0); expected (n, n_eq, n_params)"),
    ("z", "Phi must be an array of real numbers (could not convert string to float: 'z')"),
])
def test_check_identifiable_names_bad_shapes_in_full(Phi, text):
    with pytest.raises(ValueError, match=_full(text)):
        est.check_identifiable(Phi)


def test_check_identifiable_counts_names_and_equations():
    with pytest.raises(ValueError, match=_full(
            "names has 1 entries for n_params=2 regressor columns")):
        est.check_identifiable(np.stack([X, U], axis=1), names=["x"])
    with pytest.raises(IdentifiabilityError, match=_full(
            "only 1 finite equations for n_params=2 parameters; need at least 2 (a longer "
            "record, or fewer regressors)")):
        est.check_identifiable([[1.0, 2.0], [np.inf, 1.0]])
    s = est.check_identifiable([[1.0, 0.0], [0.0, 2.0]])
    assert np.allclose(s, [1.0, 1.0], rtol=1e-15)


def test_a_proportional_pair_is_named_with_its_relation():
    """w = 3 x: the relation x - w / 3 = 0, by hand."""
    A = np.stack([X, 3 * X], axis=1)
    msg = _id_message("the regressors 'x', 'w' are (nearly) collinear: x - 0.3333*w = 0", A, 1)
    with pytest.raises(IdentifiabilityError, match=msg):
        est.check_identifiable(A, names=["x", "w"])
    with pytest.raises(IdentifiabilityError, match=msg):
        est.least_squares(X, A, names=["x", "w"])


@pytest.mark.parametrize("c, shown", [(2.5, "2.5*"), (1.0, ""), (1.0003, ""), (1.001, "1.001*"),
                                      (0.4, "0.4*"), (-2.0, "2*")])
def test_a_three_term_relation_is_written_with_its_coefficients(c, shown):
    """z = x + c u: the relation x + c u - z = 0, with ``|c|`` shown unless it is 1 to 5e-4."""
    A = np.stack([X, U, X + c * U], axis=1)
    sign = "+" if c > 0 else "-"
    rel = f"x {sign} {shown}u - z"
    with pytest.raises(IdentifiabilityError, match=_id_message(
            f"the regressors 'x', 'u', 'z' are (nearly) collinear: {rel} = 0", A, 2)):
        est.check_identifiable(A, names=["x", "u", "z"])


def test_a_relation_leaves_out_a_share_below_one_percent_of_the_largest():
    """z = x + c u with a small c: u is named only when its share exceeds the cut-offs,
    1 % of the unit relation (involved) and 1 % of its largest entry (written)."""
    for c, named in [(0.05, True), (0.005, False)]:
        A = np.stack([X, U, X + c * U], axis=1)
        v = np.array([1.0, c, -1.0]) / math.sqrt(2 + c * c)
        assert (abs(v[1]) > 1e-2) == named and (abs(v[1]) > 1e-2 * abs(v).max()) == named
        what = ("the regressors 'x', 'u', 'z' are (nearly) collinear: x + 0.05*u - z = 0"
                if named else "the regressors 'x', 'z' are (nearly) collinear: x - z = 0")
        with pytest.raises(IdentifiabilityError, match=_id_message(what, A, 2)):
            est.check_identifiable(A, names=["x", "u", "z"])


def test_a_tiny_combination_of_the_others_is_named_alone():
    """z = 1e-6 (x + u): the unit relation is ~ -e_z (x and u share 1e-6 each)."""
    A = np.stack([X, U, 1e-6 * (X + U)], axis=1)
    with pytest.raises(IdentifiabilityError, match=_id_message(
            "the regressor 'z' is (nearly) zero or a combination of the others", A, 2)):
        est.check_identifiable(A, names=["x", "u", "z"])


def test_two_relations_are_named_as_a_linear_dependence():
    A = np.stack([X, 2 * X, -3 * X, U], axis=1)
    with pytest.raises(IdentifiabilityError, match=_id_message(
            "the regressors 'column 0', 'column 1', 'column 2' are (nearly) linearly "
            "dependent", A, 2)):
        est.check_identifiable(A)


def test_the_rank_tolerance_is_numpys_matrix_rank_rule():
    """w = x + d u: identifiable iff numpy's matrix_rank of the normalised stack is 2,
    i.e. s_min > max(M, N) eps s_max; checked on both sides of the cut-off."""
    for d in (1e-15, 5e-15, 1e-13, 1e-12):
        A = np.stack([X, X + d * U], axis=1)
        s = _svals(A)
        tol = max(A.shape) * EPS * s[0]
        assert not 0.5 < s[1] / tol < 2  # clear of the cut-off
        full = np.linalg.matrix_rank(_normalised(A)) == 2
        assert full == (s[1] > tol)
        if full:
            assert np.allclose(est.check_identifiable(A), s, rtol=1e-6)
        else:
            with pytest.raises(IdentifiabilityError, match="rank 1 < n_params=2"):
                est.check_identifiable(A)


def test_rcond_replaces_the_default_tolerance_in_the_rank_and_the_message():
    A = np.stack([X, X + 1e-2 * U, np.ones_like(X)], axis=1)
    s = _svals(A)
    assert 2e-3 < s[2] / s[0] < 8e-3
    assert np.allclose(est.check_identifiable(A, rcond=1e-3), s, rtol=1e-10)
    # the smallest singular value is below rcond s_max: rank 2; the relation is numpy's last
    # right singular vector in the original units, with the constant's share below 1 %
    v = np.linalg.svd(_normalised(A))[2][-1] / np.linalg.norm(A, axis=0)
    v = v / v[0]
    assert abs(v[2]) < 1e-2 * abs(v[:2]).max() and -1.01 < v[1] < -1.0
    with pytest.raises(IdentifiabilityError, match=_id_message(
            "the regressors 'column 0', 'column 1' are (nearly) collinear: "
            f"column 0 - {-v[1]:.4g}*column 1 = 0", A, 2, rcond=1e-2)):
        est.check_identifiable(A, rcond=1e-2)


def _two_equations(phi):
    """(n, p) -> (n - 1, 2, p): each sample stacks rows k and k + 1 (a tall regressor)."""
    return np.stack([phi[:-1], phi[1:]], axis=1)


def test_the_null_space_of_a_run_is_the_unit_relation_of_the_columns():
    """excitation reports the relations sum_i c_i Phi_i = 0 with |c| = 1: for w = 3 x,
    c = +-(3, -1) / sqrt(10); none for independent regressors."""
    Phi = _two_equations(np.stack([X, 3 * X], axis=1))
    rep = est.excitation(Phi, 0.1)
    assert rep.null_space.shape == (1, 2)
    c = rep.null_space[0] * np.sign(rep.null_space[0, 0])
    assert np.allclose(c, np.array([3.0, -1.0]) / math.sqrt(10), rtol=1e-10)
    assert np.allclose(rep.singular_values, _svals(Phi.reshape(-1, 2)), rtol=1e-10, atol=1e-15)
    rep = est.excitation(_two_equations(np.stack([X, U], axis=1)), 0.1)
    assert rep.null_space.shape == (0, 2)
    assert np.allclose(rep.singular_values, _svals(rep_stack := np.vstack(
        [np.stack([X, U], axis=1)[:-1], np.stack([X, U], axis=1)[1:]])), rtol=1e-10)
    assert rep_stack.shape == (118, 2)


def test_a_short_run_completes_the_null_space_with_zero_rows():
    """One equation for three parameters: a two-dimensional null space, orthogonal to the
    regressor row (1, 2, 2): unit vectors c with c . (1, 2, 2) = 0, spanning a plane."""
    with pytest.warns(est.NotAdaptedWarning):
        rep = est.Gradient(1.0).run(np.ones(1), np.array([[1.0, 2.0, 2.0]]), 0.1).report
    N = rep.null_space
    assert N.shape == (2, 3)
    assert np.allclose(N @ [1.0, 2.0, 2.0], 0.0, atol=1e-14)
    assert np.allclose(np.linalg.norm(N, axis=1), 1.0, rtol=1e-14)
    assert np.linalg.matrix_rank(N) == 2
    assert rep.singular_values.shape == (3,)
    assert np.allclose(rep.singular_values, [math.sqrt(3), 0.0, 0.0], atol=1e-14)


def test_the_null_space_relation_is_in_the_original_units():
    """Columns of norms 1e3 and 1e-3 with w = 1e-6 x: the relation is 1e-6 x - w = 0,
    normalised: c ~ +-(1e-6, -1) (not the (1, -1) / sqrt(2) of the scaled columns)."""
    Phi = _two_equations(np.stack([1e3 * X, 1e-3 * X], axis=1))
    c = est.excitation(Phi, 0.1).null_space[0]
    c = c * np.sign(c[1])
    assert np.allclose(c, np.array([-1e-6, 1.0]) / math.sqrt(1 + 1e-12), rtol=1e-9)


# ------------------------------------------------------------------ excitation


def test_excitation_rank_and_determinant_per_sample():
    rng = np.random.default_rng(5)
    sq = rng.normal(size=(4, 2, 2))
    sq[2] = [[1.0, 0.0], [0.0, 1e-10]]  # rank 1 at rtol 1e-9, rank 2 at rtol 1e-11
    sq[3, 0, 1] = np.nan                # omitted: rank 0, |det| 0
    rep = est.excitation(sq, 0.25)
    assert rep.rank.tolist() == [2, 2, 1, 0]
    assert np.allclose(rep.abs_det[:3], np.abs(np.linalg.det(sq[:3])), rtol=1e-12)
    assert rep.abs_det[3] == 0.0
    assert est.excitation(sq, 0.25, rtol=1e-11).rank.tolist() == [2, 2, 2, 0]
    assert np.allclose(rep.t, [0.0, 0.25, 0.5, 0.75]) and rep.ts == 0.25
    assert rep.rtol == 1e-9 and rep.estimator == "GDREM"
    assert rep.gain.tolist() == [1.0, 1.0]
    assert rep.adapted[3].tolist() == [False, False] and rep.rate[3].tolist() == [0.0, 0.0]
    tall = rng.normal(size=(3, 3, 2))
    rep = est.excitation(tall, 0.1)
    assert np.allclose(rep.abs_det, np.sqrt(np.linalg.det(np.swapaxes(tall, 1, 2) @ tall)),
                       rtol=1e-12)
    wide = rng.normal(size=(3, 1, 2))  # fewer equations than parameters: |det| 0
    with pytest.warns(est.NotAdaptedWarning):
        rep = est.Gradient(1.0).run(np.zeros((3, 1)), wide, 0.1).report
    assert rep.abs_det.tolist() == [0.0, 0.0, 0.0] and rep.rank.tolist() == [1, 1, 1]


def test_excitation_does_not_warn_for_a_regressor_that_adapts_nothing_new():
    Phi = np.zeros((3, 2, 2))
    Phi[:, 0, 0] = 1.0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rep = est.excitation(Phi, 0.1)
    assert rep.never_adapted.tolist() == [False, True]


def test_excitation_refuses_other_shapes():
    with pytest.raises(ValueError, match=_full(
            "Phi has shape (4, 2); expected (n, n_eq, n_params)")):
        est.excitation(np.ones((4, 2)), 0.1)
    with pytest.raises(ValueError, match=_full(
            "Phi must be an array of real numbers (could not convert string to float: 'q')")):
        est.excitation("q", 0.1)


# ------------------------------------------------------------------ report methods


def _report(adapted, *, rate=None, t=None, abs_det=None, rank=None, null=None,
            remaining=None, estimator="GDREM", ts=0.5, gain=None, rtol=1e-9):
    adapted = np.asarray(adapted, dtype=bool)
    n, p = adapted.shape
    return ExcitationReport(
        t=np.arange(n) * ts if t is None else np.asarray(t, dtype=float),
        rank=np.full(n, p) if rank is None else np.asarray(rank),
        abs_det=np.ones(n) if abs_det is None else np.asarray(abs_det, dtype=float),
        adapted=adapted, rate=np.zeros((n, p)) if rate is None else np.asarray(rate, float),
        gain=np.ones(p) if gain is None else np.asarray(gain, float), ts=ts, rtol=rtol,
        estimator=estimator, null_space=null, remaining=remaining)


def _runs(flags, t):
    """The runs of True as (first time, last time), by a plain loop."""
    out, start = [], None
    for k, f in enumerate(flags):
        if f and start is None:
            start = k
        if not f and start is not None:
            out.append((t[start], t[k - 1]))
            start = None
    if start is not None:
        out.append((t[start], t[len(flags) - 1]))
    return out


@given(st.lists(st.lists(st.booleans(), min_size=2, max_size=2), min_size=1, max_size=30),
       st.floats(0.01, 10.0), st.floats(-5.0, 5.0))
def test_intervals_and_first_times_are_the_runs_of_adapted_samples(rows, ts, t0):
    a = np.array(rows, dtype=bool)
    t = t0 + ts * np.arange(len(rows)) ** 1.5  # not uniform: times, not indices
    rep = _report(a, t=t)
    first = rep.first_adapted()
    for i in range(2):
        assert rep.intervals(i) == _runs(a[:, i].tolist(), t.tolist())
        hits = [t[k] for k in range(len(rows)) if a[k, i]]
        if hits:
            assert first[i] == hits[0]
        else:
            assert math.isnan(first[i])


def test_predicted_error_is_the_product_of_the_backward_euler_factors():
    rate = np.array([[1.0, 0.0], [4.0, 2.0], [0.0, 0.5]])
    rep = _report(rate > 0, rate=rate, ts=0.5, gain=[2.0, 3.0])
    e0 = np.array([1.0, -2.0])
    ref, e = [], e0.copy()
    for r in rate:
        e = e / (1 + 0.5 * np.array([2.0, 3.0]) * r)
        ref.append(e.copy())
    assert np.allclose(rep.predicted_error(e0), ref, rtol=1e-14)
    assert np.allclose(rep.predicted_error([1, -2]), ref, rtol=1e-14)
    cont = e0 * np.exp(-np.array([2.0, 3.0]) * np.cumsum(rate, axis=0) * 0.5)
    assert np.allclose(rep.predicted_error(e0, continuous=True), cont, rtol=1e-14)


@pytest.mark.parametrize("name, who", [("Gradient", "Gradient"), ("", "this estimator")])
def test_predicted_error_without_decoupled_dynamics_is_refused_in_full(name, who):
    rep = _report([[True]], rate=[[np.nan]], estimator=name)
    with pytest.raises(ValueError, match=_full(
            f"{who} has no decoupled error dynamics (rate is NaN); predicted_error applies to "
            "DREM, ModifiedDREM and GDREM")):
        rep.predicted_error([1.0])


def test_summary_is_the_documented_table():
    adapted = [[True, False], [True, True], [False, True], [True, False]]
    rate = [[2.0, 0.0], [1.0, 3.0], [0.0, 0.25], [1.0, 0.0]]
    rep = _report(adapted, rate=rate, ts=0.5, rank=[1, 2, 1, 0],
                  abs_det=[0.0, 12.5, np.nan, 0.0])
    # adapted %: 75, 50; first: 0, 0.5 s; int rate: 0.5 (2+1+0+1) = 2, 0.5 (3 + 0.25) = 1.625
    assert rep.summary() == (
        "param adapted % first (s)   int rate\n"
        "    0      75.0         0          2\n"
        "    1      50.0       0.5      1.625\n"
        "rank: min 0, max 2; |det Phi|: max 12.5")
    rep = _report([[False], [False]], rate=[[np.nan], [np.nan]], rank=[0, 3])
    assert rep.summary().splitlines()[1:] == ["    0       0.0       nan        nan",
                                              "rank: min 0, max 3; |det Phi|: max 1"]


def test_diagnostic_is_none_when_everything_adapted():
    rep = _report([[True, True]], null=np.zeros((0, 2)), remaining=np.array([0.01, 0.0]))
    assert rep.diagnostic() is None
    assert rep.diagnostic(["a", "b"]) is None


def test_diagnostic_names_the_parameters_never_adapted():
    rep = _report([[True, False, False], [True, False, False]], rank=[1, 2],
                  abs_det=[0.0, 0.00123456], rtol=1e-6, estimator="")
    assert rep.diagnostic(["a", "b", "c"]) == (
        "the estimator never adapted 'b', 'c': no sample excited them enough (largest "
        "numerical rank of Phi_k 2 of n_params=3, largest |det Phi_k| 0.00123, rtol=1e-06), "
        "so they stay at their initial value; remove a regressor, excite the system more, or "
        "extend the regression differently (other delays or filters)")
    assert rep.diagnostic().startswith("the estimator never adapted 'column 1', 'column 2':")
    with pytest.raises(ValueError, match=_full(
            "names has 2 entries for n_params=3 regressor columns")):
        rep.diagnostic(["a", "b"])


def test_diagnostic_names_a_relation_between_adapted_parameters():
    c = np.array([[3.0, -1.0, 0.0]]) / math.sqrt(10)  # 3 x - w = 0
    rep = _report([[True, True, False]], null=c, remaining=np.array([0.0, 0.0, 1.0]),
                  estimator="Gradient")
    assert rep.diagnostic(["x", "w", "u"]) == (
        "Gradient never adapted 'u': no sample excited them enough (largest numerical rank of "
        "Phi_k 3 of n_params=3, largest |det Phi_k| 1, rtol=1e-09), so they stay at their "
        "initial value; Gradient adapted 'x', 'w' only in combination: the regressors satisfy "
        "x - 0.3333*w = 0 over the whole run, so their estimates depend on the initial value; "
        "remove a regressor, excite the system more, or extend the regression differently "
        "(other delays or filters)")


def test_diagnostic_leaves_never_adapted_parameters_out_of_the_combination():
    c = np.array([[1.0, -1.0]]) / math.sqrt(2)
    rep = _report([[True, False]], null=c)
    assert rep.diagnostic() == (
        "GDREM never adapted 'column 1': no sample excited them enough (largest numerical "
        "rank of Phi_k 2 of n_params=2, largest |det Phi_k| 1, rtol=1e-09), so they stay at "
        "their initial value; GDREM adapted 'column 0' only in combination: the regressors "
        "satisfy column 0 - column 1 = 0 over the whole run, so their estimates depend on the "
        "initial value; remove a regressor, excite the system more, or extend the regression "
        "differently (other delays or filters)")
    both = _report([[False, False]], null=c)
    assert "only in combination" not in both.diagnostic()


def test_diagnostic_names_the_parameters_adapted_too_little():
    rep = _report([[True, True, True]], remaining=np.array([0.5, 0.01, 0.0123456]),
                  estimator="DREM")
    assert rep.diagnostic(["a", "b", "c"]) == (
        "DREM adapted too little: 'a' keeps up to 50 %, 'c' keeps up to 1.23 % of its initial "
        "error at the end (more than 1 %), so the estimates are still near the initial value; "
        "raise the gain or record longer")
    # a parameter in a relation is reported there, not as slow; a never adapted one neither
    c = np.array([[1.0, 0.0, -1.0]]) / math.sqrt(2)
    rep = _report([[True, False, True]], null=c, remaining=np.array([0.5, 1.0, 0.5]))
    assert rep.diagnostic(["a", "b", "c"]) == (
        "GDREM never adapted 'b': no sample excited them enough (largest numerical rank of "
        "Phi_k 3 of n_params=3, largest |det Phi_k| 1, rtol=1e-09), so they stay at their "
        "initial value; GDREM adapted 'a', 'c' only in combination: the regressors satisfy "
        "a - c = 0 over the whole run, so their estimates depend on the initial value; remove "
        "a regressor, excite the system more, or extend the regression differently (other "
        "delays or filters)")
    rep = _report([[True, True]], remaining=np.array([0.02, 0.5]))
    assert rep.diagnostic().startswith(
        "GDREM adapted too little: 'column 0' keeps up to 2 %, 'column 1' keeps up to 50 % ")


def test_a_share_of_exactly_one_percent_is_not_involved():
    """The documented cut-off is a share > 1 %: a null direction (0.01, sqrt(1 - 1e-4))
    involves only the second parameter."""
    rep = _report([[True, True]], null=np.array([[0.01, math.sqrt(1 - 1e-4)]]))
    assert rep.not_adapted.tolist() == [False, True]
    # the relation divided by its first coefficient: sqrt(1 - 1e-4) / 0.01 = 99.995 (- 5e-7)
    assert rep.diagnostic().startswith(
        "GDREM adapted 'column 1' only in combination: the regressors satisfy column 0 + "
        "99.99*column 1 = 0 over the whole run")


def test_least_squares_scales_each_column_before_the_solve():
    """Columns of norms ~1e9 and ~1e-9 (a condition number ~1e18 unscaled, beyond lstsq's
    cut-off): the exact data y = phi theta give theta back only with per-column scaling."""
    rng = np.random.default_rng(1)
    phi = rng.normal(size=(30, 2)) * [1e9, 1e-9]
    theta = np.array([3e-9, -2e9])
    assert np.allclose(est.least_squares(phi @ theta, phi), theta, rtol=1e-9)


def test_a_zero_column_is_its_own_null_direction():
    """A regressor column that is zero over the run: the relation 0 x + 1 w = 0, c = +-e_1
    (the zero norm of the column is not divided by)."""
    Phi = _two_equations(np.stack([X, 0 * X], axis=1))
    rep = est.excitation(Phi, 0.1)
    assert np.array_equal(np.abs(rep.null_space), [[0.0, 1.0]])
    assert rep.never_adapted.tolist() == [False, True]
    assert np.allclose(rep.singular_values, [1.0, 0.0], rtol=1e-14, atol=0)


def test_diagnostic_joins_several_relations_and_reasons():
    null = np.array([[1.0, -1.0, 0.0, 0.0], [0.0, 0.0, 1.0, -1.0]]) / math.sqrt(2)
    rep = _report([[True] * 4], null=null)
    assert rep.diagnostic(["a", "b", "c", "d"]) == (
        "GDREM adapted 'a', 'b', 'c', 'd' only in combination: the regressors satisfy "
        "a - b = 0; c - d = 0 over the whole run, so their estimates depend on the initial "
        "value; remove a regressor, excite the system more, or extend the regression "
        "differently (other delays or filters)")
    rep = _report([[True, False]], remaining=np.array([0.5, 1.0]))
    assert rep.diagnostic() == (
        "GDREM never adapted 'column 1': no sample excited them enough (largest numerical "
        "rank of Phi_k 2 of n_params=2, largest |det Phi_k| 1, rtol=1e-09), so they stay at "
        "their initial value; GDREM adapted too little: 'column 0' keeps up to 50 % of its "
        "initial error at the end (more than 1 %), so the estimates are still near the "
        "initial value; raise the gain or record longer")


def test_the_rank_per_sample_is_an_integer_array():
    rep = est.excitation(np.eye(2)[None].repeat(3, axis=0), 0.1)
    assert rep.rank.dtype.kind == "i" and rep.rank.tolist() == [2, 2, 2]


def test_a_short_stack_has_the_tolerance_of_its_square_completion():
    """Two equations for three parameters with nearly parallel normalised rows (s_min about
    5 eps s_max): numpy's matrix_rank (cut-off max(2, 3) eps s_max) counts rank 2, so the
    run leaves one relation, not two."""
    d = 21 * EPS
    A = np.array([[1.0, 1.0, 1.0], [1.0, 1.0, 1.0 + d]])
    s = _svals(A)
    assert 3.5 < s[1] / s[0] / EPS < 6.5  # clear of 3 eps (and of 7 eps)
    assert np.linalg.matrix_rank(_normalised(A)) == 2
    with pytest.warns(est.NotAdaptedWarning):
        rep = est.Gradient(1.0).run(np.zeros(2), A, 0.1).report
    assert rep.null_space.shape == (1, 3)
    assert np.allclose(_normalised(A) @ (rep.null_space[0] * np.linalg.norm(A, axis=0)), 0.0,
                       atol=1e-14)


def test_the_gain_array_is_copied_not_shared_with_the_caller():
    # found by the estimators audit: a float64 gain array was kept by reference, so changing
    # it after construction changed the gains of the next run
    gain = np.array([2.0, 3.0])
    e = est.Gradient(gain)
    gain[:] = 1e6
    Phi = np.array([[1.0, 0.5]])
    got = e.update(1.0, Phi[0], 0.1)
    g = np.array([2.0, 3.0])
    ref = 0.1 * g * Phi[0] * 1.0 / (1.0 + 0.1 * (Phi[0] * g) @ Phi[0])
    np.testing.assert_allclose(got, ref, rtol=1e-12)
