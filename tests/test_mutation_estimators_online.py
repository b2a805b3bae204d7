"""Online-estimator facts the mutation run of ``estimation/estimators.py`` found untested
(docs/mutation/estimators_online.md: ``Estimator``, ``Gradient``, the DREM family, ``GDREM``,
``AlgebraicLS``, ``EstimatorResult`` and the two-parameter fast path of ``update``).

The references are independent of the package's internals: the backward-Euler laws are
checked by their defining implicit equation (``theta_k - theta_{k-1} = ts L_k (Y_k - Phi_k
theta_k)``) or by the documented decoupled error dynamics ``e_{i,k} = e_{i,k-1} / (1 + ts
gamma_i rate_k)`` with the true solution, ``|det|`` and the singular values from numpy's
``det``, ``svd`` and ``lstsq``; the rank thresholds at exact binary boundaries (where the
SVD of a diagonal matrix is exact); messages and reprs as the documented text.
"""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from orthodiff import estimation as est

TS = 0.1
# short runs adapt too little for the warning's 1 % rule; the tests that are about the
# warning catch it with pytest.warns
pytestmark = pytest.mark.filterwarnings("ignore::orthodiff.estimation.NotAdaptedWarning")


# ---------------------------------------------------------------------------- references


def _gradient_residual(prev, new, Y, Phi, G, ts):
    """The implicit backward-Euler equation of (5.2): zero for the right ``new``."""
    G = np.diag(G) if np.ndim(G) == 1 else np.asarray(G)
    return new - prev - ts * G @ Phi.T @ (Y - Phi @ new)


def _decoupled_next(prev, star, gain, rate, ts):
    """``theta* + e / (1 + ts gamma rate)``: the DREM-family error dynamics."""
    return star + (prev - star) / (1.0 + ts * np.asarray(gain) * rate)


def _steps(e, samples, ts=TS, lists=False):
    """Feed the samples to ``update``; yield (before, after) per sample."""
    for Y, Phi in samples:
        before = e.theta.copy()
        if lists:
            got = e.update(np.asarray(Y).tolist(), np.asarray(Phi).tolist(), ts)
        else:
            got = e.update(Y, Phi, ts)
        assert got is not e.theta and np.array_equal(got, e.theta)
        yield before, got


def _full(text):
    """The whole message, nothing before or after."""
    return "^" + re.escape(text) + "$"


def _random_samples(rng, m, p, n=6, scale=1.0):
    return [(rng.standard_normal(m) * scale, rng.standard_normal((m, p)) * scale)
            for _ in range(n)]


# ---------------------------------------------------------------------------- the laws


@given(seed=st.integers(0, 2**32 - 1), p=st.sampled_from([1, 2, 3]),
       m=st.sampled_from([1, 2, 3]), matrix=st.booleans(), lists=st.booleans())
def test_gradient_update_solves_the_backward_euler_equation(seed, p, m, matrix, lists):
    rng = np.random.default_rng(seed)
    if matrix:
        A = rng.standard_normal((p, p))
        G = A @ A.T + p * np.eye(p)
    else:
        G = rng.uniform(0.5, 5.0, p)
    e = est.Gradient(G)
    e.reset(rng.standard_normal(p))
    samples = _random_samples(rng, m, p)
    # after the first sample (which validates ts) arrays take the fast path, lists never
    for (Y, Phi), (prev, new) in zip(samples, _steps(e, samples, lists=lists)):
        r = _gradient_residual(prev, new, Y, Phi, G, TS)
        scale = np.abs(prev).max() + TS * np.abs(G).max() * np.abs(Phi).max() * (
            np.abs(Y).max() + np.abs(Phi).max() * np.abs(new).max()) + 1.0
        assert np.abs(r).max() <= 1e-12 * scale


def test_gradient_scalar_regressor_error_decays_geometrically():
    """phi = c, y = c theta*: e_k = e_0 / (1 + ts gamma c^2)^k (closed form)."""
    for p, c, gamma in [(1, 2.0, 3.0), (2, 0.5, 4.0)]:
        star = np.arange(1.0, p + 1.0)
        phi = np.full(p, c) if p == 1 else np.eye(2) * c  # Phi = c I: decoupled
        e = est.Gradient(gamma)
        e.reset(np.zeros(p))
        for k in range(1, 6):
            got = e.update(phi @ star if p > 1 else c * star[0],
                           phi if p > 1 else np.array([c]), TS)
            np.testing.assert_allclose(got - star, -star / (1 + TS * gamma * c * c) ** k,
                                       rtol=1e-13)
    # the run gives the same trajectory, and the documented "remaining" fraction
    n, c, gamma = 40, 1.5, 2.0
    phi = np.full((n, 1), c)
    res = est.Gradient(gamma).run(c * 3.0 * np.ones(n), phi, TS, initial=[1.0])
    k = np.arange(1, n + 1)
    np.testing.assert_allclose(res.theta[:, 0], 3.0 - 2.0 / (1 + TS * gamma * c * c) ** k,
                               rtol=1e-13)
    np.testing.assert_allclose(res.report.remaining, [(1 + TS * gamma * c * c) ** -n],
                               rtol=1e-12)
    assert np.isnan(res.report.rate).all()


def test_gradient_adapted_flags_follow_the_rows_of_gamma_phi_t_phi():
    e = est.Gradient([2.0, 3.0])
    e.reset([1.0, 1.0])
    e.update(0.5, np.array([1.0, 0.0]), TS)  # general path (validates ts)
    got = e.update(0.5, np.array([1.0, 0.0]), TS)  # fast path
    assert e.last_adapted.tolist() == [True, False] and got[1] == 1.0
    got = e.update(0.5, np.array([0.0, 2.0]), TS)
    assert e.last_adapted.tolist() == [False, True] and got[0] == e.theta[0]
    e.update(0.0, np.array([0.0, 0.0]), TS)
    assert e.last_adapted.tolist() == [False, False]
    # a full gain matrix couples the parameters: a regressor on the first moves both
    m = est.Gradient([[2.0, 0.5], [0.5, 1.0]])
    m.reset([0.0, 0.0])
    for _ in range(2):
        got = m.update(1.0, np.array([1.0, 0.0]), TS)
        assert m.last_adapted.tolist() == [True, True]
    # by hand: theta = (I + ts G [[1,0],[0,0]])^-1 (theta0 + ts G [1, 0])
    G = np.array([[2.0, 0.5], [0.5, 1.0]])
    th = np.zeros(2)
    for _ in range(2):
        th = np.linalg.solve(np.eye(2) + TS * G @ np.diag([1.0, 0.0]), th + TS * G @ [1.0, 0.0])
    np.testing.assert_allclose(got, th, rtol=1e-14)


def test_gradient_remaining_is_the_row_norm_of_the_error_propagator():
    """remaining_i = |row i of prod (I + ts G Phi^T Phi)^-1|: build the product from runs
    started at theta* + each unit error (exact data, so the error map is that product)."""
    rng = np.random.default_rng(7)
    p = 3
    for n in (1, 2, 9, 10):  # odd and even lengths of the pairwise product
        Phi = rng.standard_normal((n, 3, p))
        star = rng.standard_normal(p)
        Y = Phi @ star
        G = np.array([[2.0, 0.3, 0.0], [0.3, 1.0, 0.1], [0.0, 0.1, 0.5]])
        B = np.empty((p, p))
        for j in range(p):
            res = est.Gradient(G).run(Y, Phi, 0.3, initial=star + np.eye(p)[j])
            B[:, j] = res.final - star
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", est.NotAdaptedWarning)
            res = est.Gradient(G).run(Y, Phi, 0.3)
        np.testing.assert_allclose(res.report.remaining, np.linalg.norm(B, axis=1),
                                   rtol=1e-9)


def test_gradient_remaining_with_omitted_samples_and_diagonal_gains():
    Phi = np.array([[[1.0, 0.0]], [[np.nan, 0.0]], [[0.0, 2.0]], [[1.0, 1.0]]])
    Y = np.array([[1.0], [np.nan], [2.0], [2.0]])
    g = np.array([3.0, 0.5])
    B = np.eye(2)
    for k in (0, 2, 3):
        B = np.linalg.inv(np.eye(2) + 0.2 * np.diag(g) @ Phi[k].T @ Phi[k]) @ B
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", est.NotAdaptedWarning)
        res = est.Gradient(g).run(Y, Phi, 0.2, nan_policy="omit")
    np.testing.assert_allclose(res.report.remaining, np.linalg.norm(B, axis=1), rtol=1e-12)
    assert np.array_equal(res.theta[1], res.theta[0])
    assert res.report.adapted[1].tolist() == [False, False]


@given(seed=st.integers(0, 2**32 - 1), p=st.sampled_from([1, 2, 3]),
       power=st.sampled_from([0.5, 1.0, 1.5, 2.0, 3.0]), drem=st.booleans(),
       lists=st.booleans(), log_scale=st.floats(-2, 2))
def test_drem_family_update_is_the_decoupled_error_dynamics(seed, p, power, drem, lists,
                                                            log_scale):
    rng = np.random.default_rng(seed)
    gain = rng.uniform(0.5, 8.0, p)
    e = est.DREM(gain) if drem else est.ModifiedDREM(gain, p=power)
    rate_p = 2.0 if drem else power
    e.reset(rng.standard_normal(p))
    samples = _random_samples(rng, p, p, scale=10.0**log_scale)
    for (Y, Phi), (before, got) in zip(samples, _steps(e, samples, lists=lists)):
        star = np.linalg.solve(Phi, Y)
        det = abs(np.linalg.det(Phi))
        want = _decoupled_next(before, star, gain, det**rate_p, TS)
        cond = np.linalg.cond(Phi)
        np.testing.assert_allclose(got, want, rtol=1e-13 * cond,
                                   atol=1e-13 * cond * (np.abs(star).max() + 1))
        assert e.last_adapted.tolist() == [True] * p
    # run: the same steps, rate |det|^p, and remaining = prod 1 / (1 + ts gamma rate)
    Y = np.array([s[0] for s in samples])
    Phi = np.array([s[1] for s in samples])
    res = (est.DREM(gain) if drem else est.ModifiedDREM(gain, p=power)).run(Y, Phi, TS)
    rate = np.abs(np.linalg.det(Phi)) ** rate_p
    np.testing.assert_allclose(res.report.rate, np.repeat(rate[:, None], p, axis=1),
                               rtol=1e-10)
    np.testing.assert_allclose(res.report.remaining,
                               np.prod(1.0 / (1.0 + TS * gain[None] * rate[:, None]), axis=0),
                               rtol=1e-10)


def test_modified_drem_threshold_is_s_min_at_most_rtol_s_max_and_drem_has_none():
    """diag(1, 2^-10) with rtol = 2^-10 is singular by the documented rule (s_min <= rtol
    s_max, exact here); 2^-9 on the diagonal is not.  DREM (5.7) has no rank decision."""
    tiny, rtol = 2.0**-10, 2.0**-10
    for d, singular in [(tiny, True), (2 * tiny, False), (0.0, True)]:
        for lists in (False, True):
            e = est.ModifiedDREM(4.0, p=1.0, rtol=rtol)
            e.reset([0.5, 0.5])
            Phi = np.diag([1.0, d])
            Y = np.array([1.0, d * 2.0])  # theta* = (1, 2) where d > 0
            for before, got in _steps(e, [(Y, Phi)] * 3, lists=lists):
                if singular:
                    assert np.array_equal(got, before) and not e.last_adapted.any()
                else:
                    want = _decoupled_next(before, np.array([1.0, 2.0]), 4.0, d, TS)
                    np.testing.assert_allclose(got, want, rtol=1e-14)
                    assert e.last_adapted.all()
    e = est.DREM(4.0, rtol=0.5)
    e.reset([0.5, 0.5])
    for before, got in _steps(e, [(np.array([1.0, 2 * tiny]), np.diag([1.0, tiny]))] * 3):
        want = _decoupled_next(before, np.array([1.0, 2.0]), 4.0, tiny**2, TS)
        np.testing.assert_allclose(got, want, rtol=1e-14)
        assert e.last_adapted.all()
    # and in a run: the report's rate is 0 where singular, |det|^p elsewhere
    Phi = np.array([np.diag([1.0, tiny]), np.diag([1.0, 4 * tiny]), np.diag([-3.0, 1.0])])
    Y = Phi @ np.array([1.0, 2.0])
    res = est.ModifiedDREM(4.0, p=1.5, rtol=rtol).run(Y, Phi, TS, initial=[0.5, 0.5])
    np.testing.assert_allclose(res.report.rate[:, 0], [0.0, (4 * tiny) ** 1.5, 3.0**1.5],
                               rtol=1e-12)
    assert res.report.adapted[:, 0].tolist() == [False, True, True]
    assert np.array_equal(res.theta[0], [0.5, 0.5])


def test_modified_drem_negative_determinant_and_fractional_power():
    """sign(det) |det|^(p-1) adj(Phi) Y = |det|^p Phi^-1 Y: a negative determinant must
    still pull theta to Phi^-1 Y."""
    Phi = np.array([[0.0, 2.0], [3.0, 0.0]])  # det = -6
    Y = Phi @ np.array([-1.0, 4.0])
    for power in (0.5, 1.0, 2.5):
        for lists in (False, True):
            e = est.ModifiedDREM([1.0, 2.0], p=power)
            e.reset([0.0, 0.0])
            for before, got in _steps(e, [(Y, Phi)] * 3, lists=lists):
                want = _decoupled_next(before, np.array([-1.0, 4.0]), [1.0, 2.0],
                                       6.0**power, TS)
                np.testing.assert_allclose(got, want, rtol=1e-14)


@given(seed=st.integers(0, 2**32 - 1), m=st.sampled_from([2, 3, 4]),
       power=st.sampled_from([0.5, 1.0, 2.0]), lists=st.booleans())
def test_gdrem_full_rank_update_is_the_decoupled_dynamics_with_det_r1(seed, m, power, lists):
    """Full rank: |det R_1| = sqrt(det(Phi^T Phi)), pulled to the least-squares solution."""
    rng = np.random.default_rng(seed)
    gain = rng.uniform(0.5, 8.0, 2)
    e = est.GDREM(gain, p=power)
    e.reset(rng.standard_normal(2))
    samples = _random_samples(rng, m, 2)
    for (Y, Phi), (before, got) in zip(samples, _steps(e, samples, lists=lists)):
        star = np.linalg.lstsq(Phi, Y, rcond=None)[0]
        r1 = np.sqrt(np.linalg.det(Phi.T @ Phi)) ** power
        want = _decoupled_next(before, star, gain, r1, TS)
        cond = np.linalg.cond(Phi)
        np.testing.assert_allclose(got, want, rtol=1e-12 * cond**2,
                                   atol=1e-12 * cond**2 * (np.abs(star).max() + 1))
        assert e.last_adapted.tolist() == [True, True]


@pytest.mark.parametrize("lists", [False, True])
@pytest.mark.parametrize("zero", [0, 1])
def test_gdrem_adapts_only_the_excited_column_when_r2_is_zero(zero, lists):
    """A zero column: kappa = 1, R_2 = 0; the other parameter follows its one-column least
    squares with rate |c|^p, the zero column's parameter is held."""
    c = np.array([3.0, -4.0, 12.0])  # |c| = 13
    Phi = np.zeros((3, 2))
    Phi[:, 1 - zero] = c
    Y = 2.5 * c + np.array([0.1, 0.0, 0.0])
    star = c @ Y / (c @ c)
    for power in (1.0, 2.0):
        e = est.GDREM([2.0, 3.0], p=power)
        e.reset([1.0, -1.0])
        for before, got in _steps(e, [(Y, Phi)] * 3, lists=lists):
            i = 1 - zero
            assert got[zero] == before[zero]
            want = star + (before[i] - star) / (1 + TS * [2.0, 3.0][i] * 13.0**power)
            np.testing.assert_allclose(got[i], want, rtol=1e-13)
            assert e.last_adapted.tolist() == [i == 0, i == 1]


@pytest.mark.parametrize("lists", [False, True])
def test_gdrem_holds_everything_when_r2_is_not_zero_and_at_a_zero_regressor(lists):
    Phi = np.array([[1.0, 2.0], [2.0, 4.0], [-1.0, -2.0]])  # rank one, columns collinear
    e = est.GDREM(5.0)
    e.reset([0.3, 0.4])
    for Y, P in [(np.array([1.0, 2.0, 0.0]), Phi), (np.ones(2), np.zeros((2, 2)))]:
        for before, got in _steps(e, [(Y, P)] * 2, lists=lists):
            assert np.array_equal(got, before) and not e.last_adapted.any()


def test_gdrem_rank_threshold_is_r11_greater_than_rtol_r00():
    """diag(1, 2^-10): kappa = 2 for rtol < 2^-10, kappa = 1 (R_2 = 0: adapt the first
    column only) at rtol = 2^-10 exactly."""
    tiny = 2.0**-10
    Phi = np.diag([1.0, tiny])
    Y = np.array([1.0, 2 * tiny])
    for rtol, both in [(tiny, False), (tiny / 2, True)]:
        for lists in (False, True):
            e = est.GDREM(4.0, p=1.0, rtol=rtol)
            e.reset([0.0, 0.0])
            for before, got in _steps(e, [(Y, Phi)] * 3, lists=lists):
                rate = tiny if both else 1.0
                want0 = _decoupled_next(before[0], 1.0, 4.0, rate, TS)
                np.testing.assert_allclose(got[0], want0, rtol=1e-12)
                if both:
                    want1 = _decoupled_next(before[1], 2.0, 4.0, rate, TS)
                    np.testing.assert_allclose(got[1], want1, rtol=1e-12)
                else:
                    assert got[1] == before[1]
                assert e.last_adapted.tolist() == [True, both]


@given(seed=st.integers(0, 2**32 - 1), m=st.sampled_from([2, 3, 5]), p=st.sampled_from([1, 2, 3]),
       lists=st.booleans())
def test_algebraic_update_is_the_least_squares_solution(seed, m, p, lists):
    if m < p:
        m = p
    rng = np.random.default_rng(seed)
    e = est.AlgebraicLS()
    e.reset(rng.standard_normal(p))
    samples = _random_samples(rng, m, p)
    for (Y, Phi), (_, got) in zip(samples, _steps(e, samples, lists=lists)):
        want = np.linalg.lstsq(Phi, Y, rcond=None)[0]
        np.testing.assert_allclose(got, want, rtol=1e-10 * np.linalg.cond(Phi),
                                   atol=1e-12 * np.linalg.cond(Phi) * np.abs(want).max())
        assert e.last_adapted.tolist() == [True] * p


def test_algebraic_threshold_is_s_min_greater_than_rtol_s_max():
    tiny = 2.0**-10
    for d, ok in [(tiny, False), (2 * tiny, True), (0.0, False)]:
        for lists in (False, True):
            e = est.AlgebraicLS(rtol=tiny)
            e.reset([7.0, 8.0])
            Phi = np.diag([1.0, d])
            for before, got in _steps(e, [(np.array([1.0, 2 * d]), Phi)] * 2, lists=lists):
                if ok:
                    np.testing.assert_allclose(got, [1.0, 2.0], rtol=1e-14)
                else:
                    assert np.array_equal(got, before)
                assert e.last_adapted.tolist() == [ok, ok]
    # in a run, the hold starts from `initial` and the report says 0 or 1 left
    Phi = np.array([np.diag([1.0, tiny]), np.diag([1.0, 4 * tiny]), np.diag([1.0, tiny])])
    Y = Phi @ np.array([1.0, 2.0])
    res = est.AlgebraicLS(rtol=tiny).run(Y, Phi, TS, initial=[7.0, 8.0])
    np.testing.assert_allclose(res.theta, [[7.0, 8.0], [1.0, 2.0], [1.0, 2.0]], rtol=1e-14)
    assert res.report.remaining.tolist() == [0.0, 0.0]
    assert res.report.adapted[:, 1].tolist() == [False, True, False]
    assert np.isnan(res.report.rate).all()
    assert res.report.gain.tolist() == [1.0, 1.0]


def test_algebraic_holds_its_initial_value_until_the_first_full_rank_sample():
    Phi = np.array([[[1.0, 1.0], [1.0, 1.0]], [[1.0, 1.0], [1.0, -1.0]],
                    [[np.nan, 0.0], [0.0, 1.0]], [[2.0, 0.0], [0.0, 1.0]]])
    Y = np.array([[2.0, 2.0], [3.0, 1.0], [0.0, 0.0], [2.0, 5.0]])
    res = est.AlgebraicLS().run(Y, Phi, TS, initial=[9.0, 9.0], nan_policy="omit")
    np.testing.assert_allclose(res.theta, [[9, 9], [2, 1], [2, 1], [1, 5]], rtol=1e-14)
    assert res.report.remaining.tolist() == [0.0, 0.0]
    # rtol = 0.5: the first sample (singular values 2, 0) is rank one, the second (sqrt 2,
    # sqrt 2) full rank; a regressor that never is (s = 2.05, 0.05 > 0.5 s_max? no) is refused
    r2 = est.AlgebraicLS(rtol=0.5).run(Y[:2], Phi[:2], TS, initial=[9.0, 9.0])
    np.testing.assert_allclose(r2.theta, [[9, 9], [2, 1]], rtol=1e-14)
    with pytest.raises(est.IdentifiabilityError, match=re.escape(
            "Phi is rank deficient at every sample (largest numerical rank 1 < n_params=2): "
            "the equations never determine theta")):
        est.AlgebraicLS(rtol=0.5).run(Y[:1], Phi[:1] + [[0, 0], [0, 0.1]], TS)


# ---------------------------------------------------------------------------- run


def test_run_equals_repeated_update_and_holds_at_omitted_samples():
    """run == update sample by sample, skipping the non-finite ones (the NaN policy
    'omit'), for every estimator, on the fast (two-parameter) and the array path."""
    rng = np.random.default_rng(11)
    makers = [lambda: est.Gradient([2.0, 1.0]), lambda: est.DREM(3.0),
              lambda: est.ModifiedDREM(3.0, p=1.5), lambda: est.GDREM(3.0, p=0.5),
              lambda: est.AlgebraicLS()]
    for make in makers:
        for p in (2, 3):
            e = make()
            if isinstance(e, est.Gradient):
                e = est.Gradient(np.arange(1.0, p + 1))
            m = 1 if isinstance(e, est.Gradient) else p
            n = 12
            Phi = rng.standard_normal((n, m, p))
            Y = rng.standard_normal((n, m))
            Y[3, 0] = np.nan
            Phi[7, -1, 0] = np.inf
            initial = rng.standard_normal(p)
            res = e.run(Y, Phi, TS, initial=initial, nan_policy="omit")
            u = type(e)(np.arange(1.0, p + 1)) if isinstance(e, est.Gradient) else make()
            u.reset(initial)
            for k in range(n):
                if k in (3, 7):
                    with pytest.raises(ValueError, match=re.escape(
                            "Y or Phi contains NaN or inf; skip the sample instead of "
                            "updating")):
                        u.update(Y[k], Phi[k], TS)
                else:
                    u.update(Y[k], Phi[k], TS)
                np.testing.assert_allclose(res.theta[k], u.theta, rtol=1e-10, atol=1e-12)
            assert np.array_equal(res.theta[3], res.theta[2])
            assert np.array_equal(e.theta, res.final)
            assert not res.report.adapted[3].any() and not res.report.adapted[7].any()
            assert np.array_equal(e.last_adapted, res.report.adapted[-1])
            if type(e).__name__ in ("DREM", "ModifiedDREM", "GDREM"):
                assert (res.report.rate[3] == 0).all() and (res.report.rate[7] == 0).all()


def test_run_report_fields_are_the_documented_ones():
    Phi = np.array([[[1.0, 0.0], [0.0, 2.0]]] * 5)
    Y = Phi @ np.array([1.0, -1.0])
    e = est.ModifiedDREM([1.0, 4.0], p=1.0, rtol=1e-6)
    res = e.run(Y, Phi, 0.25)
    rep = res.report
    np.testing.assert_array_equal(rep.t, np.arange(5) * 0.25)
    assert rep.ts == 0.25 and res.ts == 0.25 and rep.rtol == 1e-6
    assert rep.estimator == "ModifiedDREM" and res.estimator == "ModifiedDREM"
    assert rep.gain.tolist() == [1.0, 4.0]
    assert rep.rank.tolist() == [2] * 5
    np.testing.assert_allclose(rep.abs_det, 2.0, rtol=1e-14)
    np.testing.assert_allclose(rep.rate, 2.0, rtol=1e-14)
    # the stacked regressor: columns (1, 0, 1, 0, ...) and (0, 2, 0, 2, ...), unit-scaled
    np.testing.assert_allclose(rep.singular_values, [1.0, 1.0], rtol=1e-12)
    assert rep.null_space.shape == (0, 2)
    np.testing.assert_allclose(rep.remaining, [(1 + 0.25 * 2.0) ** -5, (1 + 0.25 * 8.0) ** -5],
                               rtol=1e-12)
    with pytest.warns(DeprecationWarning, match=re.escape(
            "ModifiedDREM.report is deprecated; use the result of run: "
            "result = est.run(...); result.report")):
        assert e.report is rep
    with pytest.warns(DeprecationWarning):
        assert est.GDREM(1.0).report is None


def test_run_errors_name_the_first_bad_sample_and_the_empty_record():
    Y = np.ones((6, 1))
    Phi = np.ones((6, 1, 1))
    Y[4] = np.nan
    Phi[2, 0, 0] = -np.inf
    with pytest.raises(ValueError, match=re.escape(
            "Y or Phi contains NaN or inf at sample 2 (e.g. the warm-up of a FIR filter): "
            "slice the data from Regression.start, or pass nan_policy='omit' to hold the "
            "estimate there")):
        est.Gradient(1.0).run(Y, Phi, TS)
    with pytest.raises(ValueError, match=_full(
            "Y or Phi is not finite at any sample; nothing to estimate from")):
        est.Gradient(1.0).run(np.full((3, 1), np.nan), np.ones((3, 1, 1)), TS,
                              nan_policy="omit")
    with pytest.raises(ValueError, match=re.escape(
            "Phi is zero (rank 0) at every sample: nothing can be estimated from this "
            "regressor")):
        est.Gradient(1.0).run(np.zeros(4), np.zeros((4, 2)), TS)
    with pytest.raises(ValueError, match=re.escape("ts=0.0 must be > 0")):
        est.Gradient(1.0).run(np.ones(4), np.ones((4, 1)), 0.0)
    with pytest.raises(ValueError, match=re.escape(
            "nan_policy='drop' must be one of ('raise', 'omit')")):
        est.Gradient(1.0).run(np.ones(4), np.ones((4, 1)), TS, nan_policy="drop")
    with pytest.warns(DeprecationWarning, match="nan_policy='skip' is deprecated"):
        r = est.Gradient(1.0).run(Y, Phi, TS, nan_policy="skip")
    assert np.array_equal(r.theta[2], r.theta[1])


def test_run_warns_naming_the_parameters_it_did_not_adapt():
    Phi = np.zeros((5, 2, 2))
    Phi[:, 0, 0] = 1.0
    with pytest.warns(est.NotAdaptedWarning, match="'drift'") as rec:
        res = est.GDREM(100.0).run(np.ones((5, 2)), Phi, TS, names=["offset", "drift"])
    assert "offset" not in str(rec[0].message).split("'drift'")[0].split("'")[-1]
    assert res.not_adapted.tolist() == [False, True]
    with pytest.warns(est.NotAdaptedWarning, match="column 1"):
        est.GDREM(5.0).run(np.ones((5, 2)), Phi, TS)


def test_run_starts_from_initial_and_resets_between_runs():
    Phi = np.array([[[1.0]]] * 3)
    e = est.Gradient(1.0)
    a = e.run(np.full((3, 1), 2.0), Phi, TS, initial=[1.0])
    # by hand: theta = (theta + ts 2) / (1 + ts)
    th, want = 1.0, []
    for _ in range(3):
        th = (th + TS * 2.0) / (1 + TS)
        want.append(th)
    np.testing.assert_allclose(a.theta[:, 0], want, rtol=1e-14)
    b = e.run(np.full((3, 1), 2.0), Phi, TS)  # a new run starts again from zeros
    th, want = 0.0, []
    for _ in range(3):
        th = (th + TS * 2.0) / (1 + TS)
        want.append(th)
    np.testing.assert_allclose(b.theta[:, 0], want, rtol=1e-14)
    with pytest.raises(ValueError, match=re.escape(
            "initial has 2 entries but the regressor has n_params=1 parameters")):
        e.run(np.ones((3, 1)), Phi, TS, initial=[1.0, 2.0])


def test_run_checks_the_shape_rule_with_the_documented_messages():
    with pytest.raises(ValueError, match=re.escape(
            "ModifiedDREM needs a square extended regressor: Phi has n_eq=2 equations for "
            "n_params=3 parameters; extend the regression with 2 more equations "
            "(extend_delay, extend_lti, extend_kreisselmeier, a bank of differentiators)")):
        est.ModifiedDREM(1.0).run(np.ones((4, 2)), np.ones((4, 2, 3)), TS)
    with pytest.raises(ValueError, match=re.escape(
            "DREM needs a square extended regressor: Phi has n_eq=3 equations for "
            "n_params=2 parameters; extend the regression with 1 more equations")):
        est.DREM(1.0).run(np.ones((4, 3)), np.ones((4, 3, 2)), TS)
    with pytest.raises(ValueError, match=re.escape(
            "GDREM needs at least as many equations as parameters: Phi has n_eq=1 < "
            "n_params=2; extend the regression (extend_delay, ...)")):
        est.GDREM(1.0).run(np.ones(4), np.ones((4, 2)), TS)
    with pytest.raises(ValueError, match=re.escape(
            "AlgebraicLS needs at least as many equations as parameters: Phi has n_eq=2 < "
            "n_params=3")):
        est.AlgebraicLS().run(np.ones((4, 2)), np.ones((4, 2, 3)), TS)
    # the shapes allowed: square DREM, tall GDREM and AlgebraicLS, any Gradient
    rng = np.random.default_rng(0)
    for e, m, p in [(est.GDREM(1.0), 3, 2), (est.GDREM(1.0), 2, 2),
                    (est.AlgebraicLS(), 3, 2), (est.Gradient(1.0), 1, 3),
                    (est.Gradient(1.0), 4, 2), (est.DREM(1.0), 2, 2)]:
        e.run(rng.standard_normal((4, m)), rng.standard_normal((4, m, p)), TS)


# ---------------------------------------------------------------------------- update, reset


def test_update_messages_for_bad_samples():
    e = est.Gradient(1.0)
    with pytest.raises(ValueError, match=re.escape(
            "one sample needs Y (n_eq,) and Phi (n_eq, n_params); got Y (2,) and Phi (3, 2)")):
        e.update(np.ones(2), np.ones((3, 2)), TS)
    with pytest.raises(ValueError, match=re.escape(
            "one sample needs Y (n_eq,) and Phi (n_eq, n_params); got Y (1, 1) and "
            "Phi (1, 2)")):
        e.update(np.ones((1, 1)), np.ones((1, 2)), TS)
    with pytest.raises(ValueError, match=re.escape(
            "one sample needs Y (n_eq,) and Phi (n_eq, n_params); got Y (1,) and "
            "Phi (1, 1, 2)")):
        e.update(np.ones(1), np.ones((1, 1, 2)), TS)
    with pytest.raises(ValueError, match=r"^Y must be an array of real numbers \("):
        e.update("abc", np.ones(2), TS)
    with pytest.raises(ValueError, match=r"^Phi must be an array of real numbers \("):
        e.update(1.0, ["a", "b"], TS)
    assert e.theta is None  # nothing was consumed
    e.update(1.0, np.ones(2), TS)
    with pytest.raises(ValueError, match=re.escape(
            "Phi has 3 columns but the estimator tracks 2 parameters")):
        e.update(1.0, np.ones(3), TS)
    with pytest.raises(ValueError, match=re.escape(
            "Phi has 1 columns but the estimator tracks 2 parameters")):
        e.update(np.ones(2), np.ones((2, 1)), TS)
    for Y, Phi in [(np.nan, np.ones(2)), (1.0, np.array([1.0, np.inf])),
                   (np.array([1.0, np.nan]), np.ones((2, 2)))]:
        with pytest.raises(ValueError, match=_full(
                "Y or Phi contains NaN or inf; skip the sample instead of updating")):
            e.update(Y, Phi, TS)
    for ts in (0.0, -TS, np.nan):
        with pytest.raises(ValueError, match=r"^ts="):
            e.update(1.0, np.ones(2), ts)


def test_update_starts_from_zeros_and_keeps_its_state():
    e = est.GDREM(2.0)
    got = e.update(np.array([2.0, 4.0]), np.eye(2), 0.5)
    # from zeros: theta_i = ts g r1 sol_i / (1 + ts g r1), r1 = 1
    np.testing.assert_allclose(got, [2.0 * 1 / 2, 4.0 * 1 / 2], rtol=1e-14)
    assert e.gamma.tolist() == [2.0, 2.0] and e.last_adapted.tolist() == [True, True]
    got = e.update(np.array([2.0, 4.0]), np.eye(2), 0.5)
    np.testing.assert_allclose(got, [1.5, 3.0], rtol=1e-14)


def test_reset_messages_and_state():
    e = est.Gradient([1.0, 2.0])
    assert e.theta is None and e.gamma is None and e.last_adapted is None
    with pytest.raises(ValueError, match=_full("reset needs initial=... or n_params=...")):
        e.reset()
    with pytest.raises(ValueError, match=re.escape(
            "initial has 3 entries but the regressor has n_params=2 parameters")):
        e.reset([1.0, 2.0, 3.0], n_params=2)
    with pytest.raises(ValueError, match=re.escape("initial=[1.0, nan] must be finite")):
        e.reset([1.0, np.nan])
    with pytest.raises(ValueError, match=re.escape("initial=[inf, 0.0] must be finite")):
        e.reset([np.inf, 0.0], n_params=2)
    with pytest.raises(ValueError, match=_full("n_params must be >= 1")):
        e.reset(n_params=0)
    with pytest.raises(ValueError, match=_full("n_params must be >= 1")):
        e.reset([])
    with pytest.raises(ValueError, match=r"^initial must be an array of real numbers"):
        e.reset(["x"])
    with pytest.raises(ValueError, match=re.escape(
            "gain has 2 entries but the regressor has n_params=3 parameters (one gain per "
            "parameter)")):
        e.reset(n_params=3)
    e.reset(n_params=2)
    assert e.theta.tolist() == [0.0, 0.0] and e.theta.dtype == np.float64
    assert e.last_adapted.tolist() == [False, False] and e.last_adapted.dtype == bool
    assert e.gamma.tolist() == [1.0, 2.0]
    init = np.array([[3.0, 4.0]])
    e.reset(init, n_params=2)
    assert e.theta.tolist() == [3.0, 4.0]
    init[0, 0] = 99.0  # a copy was taken
    assert e.theta.tolist() == [3.0, 4.0]
    s = est.DREM(5.0)
    s.reset([1, 2, 3])
    assert s.gamma.tolist() == [5.0, 5.0, 5.0] and s.theta.dtype == np.float64
    s.reset(n_params=np.int64(1))
    assert s.theta.tolist() == [0.0] and s.gamma.tolist() == [5.0]


def test_constructor_validation_and_defaults():
    assert est.Gradient(1.0).rtol == 1e-9
    assert est.GDREM(1.0, rtol=0.0).rtol == 0.0
    assert est.DREM(1.0, rtol=1e-3).rtol == 1e-3
    assert est.AlgebraicLS(rtol=1e-4).rtol == 1e-4
    assert est.ModifiedDREM(1.0, rtol=1e-5).rtol == 1e-5
    assert est.ModifiedDREM(1.0).p == 1.0 and est.DREM(1.0).p == 2.0
    assert est.GDREM(1.0).p == 1.0 and est.GDREM(1.0, p=3).p == 3.0
    with pytest.raises(ValueError, match=re.escape(
            "rtol=1.0 must satisfy 0 <= rtol < 1 (a relative rank tolerance)")):
        est.Gradient(1.0, rtol=1.0)
    with pytest.raises(ValueError, match=re.escape(
            "p=0 must be > 0 (the exponent of |det Phi|^p, p in (0, inf))")):
        est.ModifiedDREM(1.0, p=0)
    with pytest.raises(ValueError, match=re.escape("gain=-1.0 must be > 0")):
        est.DREM(-1.0)
    with pytest.raises(ValueError, match=re.escape(
            "gain has shape (2, 2); give a scalar, one positive gain per parameter")) as info:
        est.DREM(np.eye(2))
    assert "matrix" not in str(info.value)
    est.Gradient(np.eye(2))  # a matrix gain is for Gradient only
    # DREM's rtol enters only the report; the law is (5.7) with Delta^2
    res = est.DREM(1.0, rtol=0.6).run(np.ones((2, 2)),
                                      np.array([np.diag([1.0, 0.5]), np.eye(2)]), TS)
    assert res.report.rtol == 0.6 and res.report.rank.tolist() == [1, 2]
    np.testing.assert_allclose(res.report.rate[:, 0], [0.25, 1.0], rtol=1e-14)


def test_gain_diagonal_before_and_after_reset():
    e = est.Gradient([[2.0, 0.5], [0.5, 3.0]])
    with pytest.raises(ValueError, match=re.escape(
            "the gains are set by reset() or the first sample")):
        e.gain_diagonal  # noqa: B018
    e.reset(n_params=2)
    d = e.gain_diagonal
    d[0] = 9.0
    assert e.gain_diagonal.tolist() == [2.0, 3.0]


# ---------------------------------------------------------------------------- repr


def test_estimator_reprs_show_the_gain_and_the_options():
    assert repr(est.Gradient(2)) == "Gradient(gain=2.0)"
    assert repr(est.Gradient([1.234567, 2.0])) == "Gradient(gain=[1.2346 2.    ])"
    assert repr(est.Gradient([[2.0, 0.5], [0.5, 1.0]])) == \
        "Gradient(gain=[[2.  0.5]\n [0.5 1. ]])"
    assert repr(est.DREM(3.0)) == "DREM(gain=3.0)"
    assert repr(est.DREM([1.0, 2.5])) == "DREM(gain=[1.  2.5])"
    assert repr(est.ModifiedDREM(4.0)) == "ModifiedDREM(gain=4.0, p=1.0)"
    assert repr(est.ModifiedDREM(4.0, p=0.5)) == "ModifiedDREM(gain=4.0, p=0.5)"
    assert repr(est.GDREM([1.0, 0.123456789], p=2, rtol=1e-6)) == \
        "GDREM(gain=[1.     0.1235], p=2.0, rtol=1e-06)"
    assert repr(est.GDREM(1.5)) == "GDREM(gain=1.5, p=1.0, rtol=1e-09)"
    assert repr(est.AlgebraicLS()) == "AlgebraicLS(rtol=1e-09)"
    assert repr(est.AlgebraicLS(rtol=0.01)) == "AlgebraicLS(rtol=0.01)"

    class MyGradient(est.Gradient):
        pass

    assert repr(MyGradient(1.0)) == "MyGradient(gain=1.0)"


def test_result_repr_names_the_estimator_shape_and_final_estimate():
    Phi = np.array([[[1.0, 0.0], [0.0, 1.0]]] * 3)
    Y = np.array([[1.0, 2.0], [3.0, 4.0], [1.23456789, -9.87654321]])
    res = est.AlgebraicLS().run(Y, Phi, TS)
    assert repr(res) == ("EstimatorResult(estimator='AlgebraicLS', n=3, n_params=2, "
                         "final=[ 1.234568 -9.876543])")


# ---------------------------------------------------------------------------- result


def _result():
    Phi = np.array([[[1.0]]] * 150)
    Y = np.arange(150.0)[:, None]
    return est.AlgebraicLS().run(Y, Phi, TS)  # theta[k] = k


def test_tail_mean_default_and_bounds():
    res = _result()
    assert res.tail_mean().tolist() == [np.arange(50.0, 150.0).mean()]
    assert res.tail_mean(1).tolist() == [149.0]
    assert res.tail_mean(1000).tolist() == [74.5]
    with pytest.raises(ValueError, match=re.escape("tail=0 must be an integer >= 1")):
        res.tail_mean(0)
    with pytest.raises(ValueError, match=re.escape("tail=2.0 must be an integer >= 1")):
        res.tail_mean(2.0)


def test_final_is_a_copy_of_the_last_estimate():
    res = _result()
    f = res.final
    assert f.tolist() == [149.0]
    f[0] = -1.0
    assert res.theta[-1, 0] == 149.0


def test_result_array_protocol_dtype_and_copy():
    res = _result()
    a = res.__array__(np.float32)
    assert a.dtype == np.float32 and a[5, 0] == 5.0
    assert np.asarray(res, dtype=np.float32).dtype == np.float32
    c = res.__array__(np.float32, copy=True)
    assert c.dtype == np.float32 and c[7, 0] == 7.0
    c2 = np.array(res, dtype=np.float32, copy=True)
    assert c2.dtype == np.float32
    c3 = res.__array__(copy=True)
    assert c3.dtype == np.float64 and c3 is not res.theta and np.array_equal(c3, res.theta)
    c3[0, 0] = 5.0
    assert res.theta[0, 0] == 0.0
    assert res.__array__() is res.theta
    assert res.__array__(copy=False) is res.theta
    assert res.__array__(np.float64, copy=False) is res.theta
    with pytest.raises(ValueError, match=re.escape(
            "the trajectory is float64: dtype=<class 'numpy.float32'> needs a copy")):
        res.__array__(np.float32, copy=False)
    with pytest.raises(ValueError, match=re.escape(
            "the trajectory is float64: dtype=dtype('float32') needs a copy")):
        np.asarray(res, dtype="float32", copy=False)
    assert bool(res) is True


DEPRECATED = ("{} on the result of Estimator.run is deprecated (run returns an "
              "EstimatorResult, no longer the trajectory array); use result.theta")


def test_deprecated_array_behaviour_messages():
    res = _result()
    for what, use in [("indexing", lambda r: r[3]), ("len()", len),
                      ("iteration", lambda r: next(iter(r))), (".shape", lambda r: r.shape),
                      (".ndim", lambda r: r.ndim)]:
        with pytest.warns(DeprecationWarning, match="^" + re.escape(DEPRECATED.format(what))
                          + "$"):
            use(res)
    with pytest.warns(DeprecationWarning):
        assert res[3].tolist() == [3.0] and len(res) == 150 and res.shape == (150, 1)
    with pytest.warns(DeprecationWarning):
        assert [row.tolist() for row in res][:2] == [[0.0], [1.0]] and res.ndim == 2


def test_deprecated_arithmetic_acts_on_the_trajectory_in_the_right_order():
    res = _result()
    th = res.theta
    msg = "^" + re.escape(DEPRECATED.format("arithmetic")) + "$"
    cases = [
        (lambda r: r + 2.0, th + 2.0), (lambda r: 2.0 + r, 2.0 + th),
        (lambda r: r - 2.0, th - 2.0), (lambda r: 2.0 - r, 2.0 - th),
        (lambda r: r * 3.0, th * 3.0), (lambda r: 3.0 * r, 3.0 * th),
        (lambda r: r / 4.0, th / 4.0),
        (lambda r: r**2.0, th**2.0), (lambda r: 2.0**r, 2.0**th),
        (lambda r: -r, -th), (lambda r: +r, th), (lambda r: abs(r - 5.0), np.abs(th - 5.0)),
        (lambda r: r - r, np.zeros_like(th)), (lambda r: r + r, 2 * th),
    ]
    for op, want in cases:
        with pytest.warns(DeprecationWarning, match=msg):
            got = op(res)
        assert isinstance(got, np.ndarray) and np.array_equal(got, want)
    with pytest.warns(DeprecationWarning, match=msg):
        got = 300.0 / (res + 1.0)
    np.testing.assert_allclose(got, 300.0 / (th + 1.0), rtol=1e-15)
    # an EstimatorResult on either side: the trajectories combine (not an object array)
    other = est.AlgebraicLS().run(np.ones((150, 1)), np.ones((150, 1, 1)), TS)
    with pytest.warns(DeprecationWarning, match=msg):
        got = res.__sub__(other)
    assert np.array_equal(got, th - 1.0)
    with pytest.warns(DeprecationWarning, match=msg):
        got = res.__rsub__(other)
    assert np.array_equal(got, 1.0 - th)
    with pytest.warns(DeprecationWarning, match=msg), np.errstate(divide="ignore"):
        got = res.__rtruediv__(other)
    np.testing.assert_allclose(got[1:], 1.0 / th[1:], rtol=1e-15)
    # numpy arrays take the result as its trajectory without any warning
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.array_equal(np.ones_like(th) - np.asarray(res), 1.0 - th)


# ---------------------------------------------------------------------------- the fast path


def _validated(e, p, m):
    """An estimator with state and a validated ts (one general-path update)."""
    e.reset(np.arange(1.0, p + 1.0))
    e.update(np.ones(m), np.eye(m, p) + 0.5, TS)
    return e


FAST = [("Gradient", lambda: est.Gradient(2.0), 1), ("Gradient3", lambda: est.Gradient(2.0), 3),
        ("DREM", lambda: est.DREM(2.0), 2), ("ModifiedDREM", lambda: est.ModifiedDREM(2.0), 2),
        ("GDREM", lambda: est.GDREM(2.0), 2), ("GDREM3", lambda: est.GDREM(2.0), 3),
        ("AlgebraicLS", lambda: est.AlgebraicLS(), 2)]


@pytest.mark.parametrize("name, make, m", FAST, ids=[f[0] for f in FAST])
def test_fast_path_is_taken_for_the_documented_common_case(name, make, m):
    """Two parameters, a float64 regressor of the right shape, finite values and the
    validated ts: the fast path answers (not None) and agrees with the law."""
    rng = np.random.default_rng(3)
    e = _validated(make(), 2, m)
    Phi = rng.standard_normal((m, 2))
    Y = rng.standard_normal(m)
    inputs = [(Y, Phi)]
    if m == 1:
        inputs += [(float(Y[0]), Phi[0]), (np.float64(Y[0]), Phi[0]), (Y, Phi[0]),
                   (np.array(Y[0]), Phi[0]), (float(Y[0]), Phi)]
    for Yk, Phik in inputs:
        theta = e.theta.copy()
        got = e._fast_update(Yk, Phik, TS)
        assert got is not None, (Yk, Phik)
        ref = make()
        ref.reset(theta)
        ref._fast_update = lambda *a: None
        want = ref.update(np.atleast_1d(Yk).tolist(), np.atleast_2d(Phik).tolist(), TS)
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-14)
        assert np.array_equal(e.theta, got) and e.theta is not got
        assert e.last_adapted.dtype == bool
        assert np.array_equal(e.last_adapted, ref.last_adapted)


@pytest.mark.parametrize("p", [1, 3])
def test_array_fast_path_is_taken_for_other_parameter_counts(p):
    rng = np.random.default_rng(p)
    for make, m in [(lambda: est.Gradient(2.0), 1), (lambda: est.GDREM(2.0), p + 1),
                    (lambda: est.DREM(2.0), p), (lambda: est.AlgebraicLS(), p)]:
        e = _validated(make(), p, m)
        Phi = rng.standard_normal((m, p))
        Y = rng.standard_normal(m)
        inputs = [(Y, Phi)]
        if m == 1:
            inputs += [(float(Y[0]), Phi[0]), (np.float64(Y[0]), Phi), (Y, Phi[0])]
        for Yk, Phik in inputs:
            theta = e.theta.copy()
            got = e._fast_update(Yk, Phik, TS)
            assert got is not None
            ref = make()
            ref.reset(theta)
            ref._fast_update = lambda *a: None
            want = ref.update(np.atleast_1d(Yk).tolist(), np.atleast_2d(Phik).tolist(), TS)
            assert np.array_equal(got, want) and np.array_equal(e.theta, got)
            assert e.theta is not got
            assert np.array_equal(e.last_adapted, ref.last_adapted)
        # not for these: the general path validates (and explains)
        for Yk, Phik in [(Y.tolist(), Phi), (Y.astype(np.float32), Phi),
                         (Y[:, None], Phi), (Y, Phi.astype(np.float32)),
                         (np.append(Y, 1.0), Phi), (Y, Phi[:, :-1] if p > 1 else Phi[:0]),
                         (np.full(m, np.nan), Phi), (Y, np.full((m, p), np.inf))]:
            before = e.theta.copy()
            assert e._fast_update(Yk, Phik, TS) is None
            assert np.array_equal(e.theta, before)
        assert e._fast_update(Y, Phi, 0.2) is None  # not validated
        assert e._fast_update(Y, Phi, np.float64(TS)) is None  # not a float
        assert e._fast_update(Y, Phi.tolist(), TS) is None
        fresh = make()
        assert fresh._fast_update(Y, Phi, TS) is None  # no state yet


def test_array_fast_path_shape_rules():
    rng = np.random.default_rng(5)
    e = _validated(est.DREM(1.0), 3, 3)
    assert e._fast_update(rng.standard_normal(4), rng.standard_normal((4, 3)), TS) is None
    g = _validated(est.GDREM(1.0), 3, 3)
    assert g._fast_update(rng.standard_normal(2), rng.standard_normal((2, 3)), TS) is None
    assert g._fast_update(rng.standard_normal(3), rng.standard_normal((3, 3)), TS) is not None
    a = _validated(est.Gradient(1.0), 3, 1)
    assert a._fast_update(rng.standard_normal(5), rng.standard_normal((5, 3)), TS) is not None
    assert a._fast_update(rng.standard_normal(5), rng.standard_normal((5, 4)), TS) is None
    assert a._fast_update(np.ones(5), rng.standard_normal((5, 3, 1)), TS) is None
    # a finite sample whose sum overflows is not finite for the check: the general path
    big = np.full((1, 3), 1e308)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        assert a._fast_update(np.ones(1), big, TS) is None


@pytest.mark.parametrize("name, make, m", FAST[:1] + FAST[2:5] + FAST[6:],
                         ids=[f[0] for f in FAST[:1] + FAST[2:5] + FAST[6:]])
def test_two_parameter_fast_path_refuses_what_it_does_not_handle(name, make, m):
    rng = np.random.default_rng(9)
    e = _validated(make(), 2, m)
    Phi = rng.standard_normal((m, 2))
    Y = rng.standard_normal(m)
    bad = [(Y.tolist(), Phi), (Y.astype(np.float32), Phi), (Y[:, None], Phi),
           (np.append(Y, 1.0), Phi), (Y, Phi.astype(np.float32)), (Y, Phi[:, :1]),
           (Y, np.ones((m, 3))), (Y, Phi[None]), (np.full(m, np.nan), Phi),
           (Y, np.full((m, 2), -np.inf)), (np.full(m, 1e308), np.full((m, 2), 1e308)),
           (Y, Phi.tolist()), (Y, np.ones(3)), (1, Phi[0] if m == 1 else Phi)]
    if m == 1:
        bad += [(np.ones(2), Phi[0]), (np.ones(2), np.ones((1, 2))), (np.ones(0), Phi),
                (np.ones((1, 1)), Phi[0])]
    else:
        bad += [(float(Y[0]), Phi[0]), (np.ones(1), Phi[:1]), (np.ones(3), np.ones((3, 2)))
                if name in ("DREM", "ModifiedDREM") else (np.ones(1), Phi[:1])]
    for Yk, Phik in bad:
        before = e.theta.copy()
        assert e._fast_update(Yk, Phik, TS) is None, (Yk, Phik)
        assert np.array_equal(e.theta, before)
    assert e._fast_update(Y, Phi, 0.2) is None and e._fast_update(Y, Phi, 1) is None
    assert e._fast_update(Y, Phi, np.float64(TS)) is None


def test_update_validates_a_new_ts_and_then_takes_the_fast_path():
    e = est.Gradient(2.0)
    e.reset([0.0, 0.0])
    Phi = np.array([1.0, 0.5])
    assert e._fast_update(1.0, Phi, TS) is None  # no ts validated yet
    e.update(1.0, Phi, TS)
    assert e._fast_update(1.0, Phi, TS) is not None
    e.update(1.0, Phi, 0.3)
    assert e._fast_update(1.0, Phi, TS) is None and e._fast_update(1.0, Phi, 0.3) is not None
    with pytest.raises(ValueError, match=re.escape("ts=-0.3 must be > 0")):
        e.update(1.0, Phi, -0.3)
    assert e._fast_update(1.0, Phi, 0.3) is not None  # a refused ts leaves the last one


def test_fast_path_handles_overflow_and_zero_division_by_the_general_path():
    """Finite samples whose products overflow: the fast path gives way, the general path
    answers (with numpy's warnings)."""
    for make in (lambda: est.Gradient(1.0),):
        e = make()
        e.reset([1.0, 1.0])
        m = 1 if isinstance(e, est.Gradient) else 2
        e.update(np.ones(m), np.eye(m, 2) + 0.5, TS)
        Phi = np.full((m, 2), 1e200) * (np.eye(m, 2) + 0.5)
        assert e._fast_update(np.ones(m), Phi, TS) is None


@pytest.mark.parametrize("make, m", [(lambda: est.Gradient(2.0), 1), (lambda: est.DREM(2.0), 2),
                                     (lambda: est.GDREM(2.0), 3),
                                     (lambda: est.AlgebraicLS(), 2)])
def test_update_answers_the_common_case_by_the_fast_path(make, m):
    """Two parameters, float64 arrays, the validated ts: update does not go through the
    general path (its per-sample law ``_step`` is not called), and gives the law's value."""
    rng = np.random.default_rng(1)
    e = _validated(make(), 2, m)
    ref = make()
    ref.reset(e.theta.copy())

    def general(*args):
        raise AssertionError("the general path was taken")

    e._step = general
    for _ in range(3):
        Y, Phi = rng.standard_normal(m), rng.standard_normal((m, 2))
        got = e.update(Y, Phi, TS)
        want = ref.update(Y.tolist(), Phi.tolist(), TS)
        np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-14)
    with pytest.raises(AssertionError, match="general path"):
        e.update(Y.tolist(), Phi.tolist(), TS)


# ---------------------------------------------------------------------------- more edges


def test_modified_drem_threshold_scales_with_s_max_and_uses_the_smallest_value():
    """s_min <= rtol s_max with s_max = 4 (not 1), on 3 x 3 (s_min is the last of three),
    and a regressor with det exactly 1 adapts."""
    tiny = 2.0**-10
    cases = [(np.diag([4.0, 4.0 * tiny]), True), (np.diag([4.0, 8.0 * tiny]), False),
             (np.diag([1.0, 1.0, tiny]), True), (np.diag([1.0, 1.0, 2 * tiny]), False),
             (np.eye(2), False), (np.eye(3), False)]
    for Phi, singular in cases:
        p = Phi.shape[0]
        star = np.arange(1.0, p + 1.0)
        Y = Phi @ star
        for lists in (False, True):
            e = est.ModifiedDREM(2.0, p=1.0, rtol=tiny)
            e.reset(np.zeros(p))
            for before, got in _steps(e, [(Y, Phi)] * 2, lists=lists):
                if singular:
                    assert np.array_equal(got, before) and not e.last_adapted.any()
                else:
                    det = float(np.prod(np.diag(Phi)))
                    want = _decoupled_next(before, star, 2.0, det, TS)
                    np.testing.assert_allclose(got, want, rtol=1e-11)
                    assert e.last_adapted.all()


def test_adapted_flags_are_boolean_everywhere_and_last_adapted_is_the_last_sample():
    rng = np.random.default_rng(4)
    for make, m in [(lambda: est.Gradient([1.0, 2.0]), 1), (lambda: est.DREM(2.0), 2),
                    (lambda: est.ModifiedDREM(2.0, p=0.5), 2), (lambda: est.GDREM(2.0), 3),
                    (lambda: est.AlgebraicLS(), 2)]:
        Phi = rng.standard_normal((6, m, 2))
        Y = rng.standard_normal((6, m))
        Y[-1, 0] = np.nan  # the last sample is omitted: nothing adapted there
        e = make()
        res = e.run(Y, Phi, TS, nan_policy="omit")
        assert res.report.adapted.dtype == bool and e.last_adapted.dtype == bool
        assert e.last_adapted.tolist() == [False, False]
        assert res.report.adapted[:-1].all()
        assert np.array_equal(e.theta, res.theta[-2]) and np.array_equal(res.final,
                                                                          res.theta[-2])
        e.update(Y[0].tolist(), Phi[0].tolist(), TS)  # the general path
        assert e.last_adapted.dtype == bool and e.last_adapted.tolist() == [True, True]


def test_gradient_adapted_flags_in_run_and_on_the_general_path():
    Phi = np.array([[[1.0, 0.0]], [[0.0, 2.0]], [[0.0, 0.0]], [[1.0, 1.0]]])
    res = est.Gradient([2.0, 3.0]).run(np.ones((4, 1)), Phi, TS)
    assert res.report.adapted.tolist() == [[True, False], [False, True], [False, False],
                                           [True, True]]
    e = est.Gradient([2.0, 3.0])
    e.update([1.0], [[1.0, 0.0]], TS)
    assert e.last_adapted.tolist() == [True, False]
    e.update([1.0], [[0.0, 0.0, ]], TS)
    assert e.last_adapted.tolist() == [False, False]


def test_gdrem_r2_threshold_is_relative_to_r00_and_rtol_zero_adapts_a_lone_column():
    # rtol = 0.1, |R_00| = 10: |R_11| = 0.05 <= 1, so kappa = 1 and R_2 counts as 0
    Phi = np.diag([10.0, 0.05])
    Y = np.array([20.0, 1.0])
    for lists in (False, True):
        e = est.GDREM(2.0, p=1.0, rtol=0.1)
        e.reset([0.0, 0.0])
        for before, got in _steps(e, [(Y, Phi)] * 3, lists=lists):
            np.testing.assert_allclose(got[0], _decoupled_next(before[0], 2.0, 2.0, 10.0, TS),
                                       rtol=1e-13)
            assert got[1] == 0.0 and e.last_adapted.tolist() == [True, False]
    # rtol = 0: a zero column is still a lone excited column (R_2 = 0 exactly)
    Phi = np.array([[0.0, 3.0], [0.0, 4.0]])
    for lists in (False, True):
        e = est.GDREM(2.0, p=1.0, rtol=0.0)
        e.reset([1.0, 0.0])
        for before, got in _steps(e, [(np.array([3.0, 4.0]), Phi)] * 3, lists=lists):
            np.testing.assert_allclose(got[1], _decoupled_next(before[1], 1.0, 2.0, 5.0, TS),
                                       rtol=1e-13)
            assert got[0] == 1.0 and e.last_adapted.tolist() == [False, True]


def test_gdrem_rate_that_underflows_is_not_an_adaptation():
    """|det R_1|^p = 0 in floating point (1e-170 squared, squared; (1e-110)^3): nothing
    adapted."""
    Phi = np.array([np.eye(2) * 1e-170] * 2)
    res = est.GDREM(1.0, p=2.0).run(np.zeros((2, 2)), Phi, TS, initial=[1.0, 2.0])
    assert np.array_equal(res.theta, [[1.0, 2.0], [1.0, 2.0]])
    assert not res.report.adapted.any()
    for lists in (False, True):
        e = est.GDREM(1.0, p=3.0)
        e.reset([1.0, 2.0])
        for _, got in _steps(e, [(np.ones(2) * 1e-55, np.eye(2) * 1e-55)] * 3,
                                  lists=lists):
            assert np.array_equal(got, [1.0, 2.0]) and not e.last_adapted.any()


def test_gradient_matrix_gain_on_the_fast_path():
    rng = np.random.default_rng(8)
    G = np.array([[2.0, 0.7], [0.7, 1.0]])
    for m in (1, 2, 3):
        e = _validated(est.Gradient(G), 2, m)
        for _ in range(4):
            Y, Phi = rng.standard_normal(m), rng.standard_normal((m, 2))
            prev = e.theta.copy()
            new = e._fast_update(Y, Phi, TS)
            assert new is not None
            r = _gradient_residual(prev, new, Y, Phi, G, TS)
            assert np.abs(r).max() <= 1e-13 * (1 + np.abs(prev).max() + np.abs(new).max())


def test_singular_samples_raise_no_runtime_warnings():
    # (the second and third: Y outside the range of Phi, so U^T Y / s divides by zero)
    Phi = np.array([np.zeros((2, 2)), np.zeros((2, 2)), [[1.0, 2.0], [2.0, 4.0]], np.eye(2)])
    Y = np.array([[0.0, 0.0], [1.0, -3.0], [2.0, -1.0], [1.0, 2.0]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.simplefilter("ignore", est.NotAdaptedWarning)
        for e in (est.AlgebraicLS(), est.ModifiedDREM(1.0, p=0.5), est.DREM(1.0),
                  est.GDREM(1.0, p=0.5)):
            res = e.run(Y, Phi, TS)
            assert np.isfinite(res.theta).all()
            e.reset(n_params=2)
            for k in range(4):
                e.update(Y[k].tolist(), Phi[k].tolist(), TS)
            assert np.isfinite(e.theta).all()


def test_array_fast_path_checks_the_sum_of_both_arrays():
    """Y and Phi finite, their sums finite, the sum of the two overflows: the general path."""
    a = _validated(est.Gradient(1.0), 3, 1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        assert a._fast_update(np.array([1e308]), np.array([[1e308, 0.0, 0.0]]), TS) is None
        assert a._fast_update(np.array([-1e308]), np.array([[-1e308, 0.0, 0.0]]), TS) is None


def _rank_cases(seed):
    """Nearly singular and well conditioned 2 x 2 and 3 x 2 regressors, every entry
    nonzero."""
    rng = np.random.default_rng(seed)
    for m in (2, 3):
        Phi = rng.standard_normal((m, 2))
        Phi[:, 1] = Phi[:, 0] * rng.uniform(-3, 3) + 10.0 ** rng.uniform(-4, -1) * \
            rng.standard_normal(m)
        yield Phi, rng.standard_normal(m)
        yield rng.standard_normal((m, 2)) * 10.0 ** rng.uniform(-3, 3), rng.standard_normal(m)


@given(seed=st.integers(0, 2**32 - 1), side=st.sampled_from([0.98, 1.02]),
       lists=st.booleans())
def test_rank_decisions_just_either_side_of_rtol(seed, side, lists):
    """rtol 2 % either side of the regressor's own s_min / s_max (numpy's SVD) or |R_11| /
    |R_00| (scipy's pivoted QR): the documented rules decide, on the fast and the general
    path alike."""
    from scipy import linalg

    for Phi, Y in _rank_cases(seed):
        m = Phi.shape[0]
        s = np.linalg.svd(Phi, compute_uv=False)
        rtol = s[1] / s[0] * side
        full = side < 1  # s_min > rtol s_max
        if rtol >= 1.0:  # equal singular values: no admissible rtol (< 1) lies above
            continue
        if m == 2:
            e = est.ModifiedDREM(2.0, p=1.0, rtol=rtol)
            e.reset([0.5, -0.5])
            for before, got in _steps(e, [(Y, Phi)] * 2, lists=lists):
                if full:
                    want = _decoupled_next(before, np.linalg.solve(Phi, Y), 2.0,
                                           abs(np.linalg.det(Phi)), TS)
                    np.testing.assert_allclose(got, want, rtol=1e-8)
                else:
                    assert np.array_equal(got, before)
                assert e.last_adapted.tolist() == [full, full]
        a = est.AlgebraicLS(rtol=rtol)
        a.reset([0.5, -0.5])
        for before, got in _steps(a, [(Y, Phi)] * 2, lists=lists):
            if full:
                np.testing.assert_allclose(got, np.linalg.lstsq(Phi, Y, rcond=None)[0],
                                           rtol=1e-8)
            else:
                assert np.array_equal(got, before)
            assert a.last_adapted.tolist() == [full, full]
        # GDREM: kappa from |R_11| / |R_00|, then R_2 = (R_01, R_11) against rtol |R_00|
        _, R, piv = linalg.qr(Phi, pivoting=True)
        r00, r01, r11 = abs(R[0, 0]), abs(R[0, 1]), abs(R[1, 1])
        for rt, kappa in [(r11 / r00 * side, 2 if full else 1),
                          (min(r01 / r00 * side, 0.99), 1)]:
            if (kappa == 1 and rt <= r11 / r00) or rt >= 1.0:  # rtol < 1 (found by CI)
                continue
            hold = kappa == 1 and r01 > rt * r00
            g = est.GDREM(2.0, p=1.0, rtol=rt)
            g.reset([0.5, -0.5])
            for before, got in _steps(g, [(Y, Phi)] * 2, lists=lists):
                if kappa == 2:
                    assert g.last_adapted.tolist() == [True, True]
                elif hold:
                    assert np.array_equal(got, before) and not g.last_adapted.any()
                else:
                    i, o = piv[0], piv[1]
                    c = Phi[:, i]
                    want = _decoupled_next(before[i], c @ Y / (c @ c), 2.0, r00, TS)
                    np.testing.assert_allclose(got[i], want, rtol=1e-8)
                    assert got[o] == before[o]
                    assert g.last_adapted.tolist() == [i == 0, i == 1]


@pytest.mark.parametrize("scale", [1e-200, 1e-170, 1e-150, 1e-100, 1e-70, 1e-40, 1e40, 1e70,
                                   1e100, 1e150])
def test_fast_path_agrees_at_extreme_regressor_scales(scale):
    """The two-parameter laws in Python floats square the entries (AlgebraicLS squares the
    squares): at |Phi| ~ 1e100 or 1e-170 the fast path held AlgebraicLS's estimate where the
    least-squares solution exists (found by this test); now such regressors take the
    general path.  AlgebraicLS is scale invariant: the solution is numpy's lstsq."""
    rng = np.random.default_rng(int(np.log10(scale)) + 200)
    for _ in range(3):
        Phi = rng.standard_normal((3, 2)) * scale
        Y = rng.standard_normal(3) * scale
        e = _validated(est.AlgebraicLS(), 2, 3)
        got = e.update(Y, Phi, TS)
        np.testing.assert_allclose(got, np.linalg.lstsq(Phi, Y, rcond=None)[0], rtol=1e-10)
        assert e.last_adapted.tolist() == [True, True]
        # (Gradient only below 1: its general path solves I + ts Gamma Phi^T Phi, singular
        # in floating point once ts gamma |Phi|^2 > 1e16 -- see the report)
        for make, m in [(lambda: est.Gradient(2.0), 1 if scale < 1 else 0),
                        (lambda: est.DREM(2.0), 2),
                        (lambda: est.ModifiedDREM(2.0, p=0.5), 2),
                        (lambda: est.ModifiedDREM(2.0, p=1.0), 2),
                        (lambda: est.GDREM(2.0, p=0.5), 3)]:
            if m == 0:
                continue
            e = _validated(make(), 2, m)
            ref = make()
            ref.reset(e.theta.copy())
            ref._fast_update = lambda *a: None
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                want = ref.update(Y[:m], Phi[:m], TS)
                got = e.update(Y[:m], Phi[:m], TS)
            np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-300)
            assert np.array_equal(e.last_adapted, ref.last_adapted)


@pytest.mark.parametrize("scale", [1.0, 1e6, 1e9, 1e12, 1e30])
@pytest.mark.parametrize("n_params", [2, 3])
def test_gradient_with_one_equation_is_the_push_through_closed_form_at_any_scale(scale,
                                                                                n_params):
    # one equation y = phi^T theta: backward Euler gives theta + ts g phi e / (1 + ts g |phi|^2)
    # exactly (Sherman-Morrison); the component of theta orthogonal to phi is unchanged. The
    # direct (I + ts g phi phi^T)^-1 was singular (LinAlgError) from ts g |phi|^2 ~ 1e17 and the
    # 2 x 2 fast path cancelled to 0 (found by the estimators mutation audit)
    rng = np.random.default_rng(7)
    phi = rng.uniform(0.2, 1.0, n_params) * scale
    theta0 = rng.normal(size=n_params)
    y, ts, g = 3.0 * scale, 0.1, 2.0
    e = y - phi @ theta0
    ref = theta0 + ts * g * phi * e / (1.0 + ts * g * (phi @ phi))
    est_ = est.Gradient(g)
    est_.reset(theta0)
    got = est_.update(y, phi, ts)
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())
    # the part of theta the regressor does not see stays where it was
    orth = np.zeros(n_params)
    orth[0], orth[1] = phi[1], -phi[0]
    orth /= np.linalg.norm(orth)
    assert abs((got - theta0) @ orth) <= 1e-12 * np.linalg.norm(got - theta0)
