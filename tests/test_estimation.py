"""orthodiff.estimation: linear algebra, estimators, extensions, reports, bad inputs."""

from __future__ import annotations

import contextlib
import itertools
import warnings

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy import linalg

import orthodiff as od
from orthodiff import estimation as est
from orthodiff.estimation import adjugate


def cofactor_adjugate(M):
    """Oracle: the definition (n^2 minors)."""
    n = M.shape[0]
    C = np.empty((n, n))
    for i, j in itertools.product(range(n), range(n)):
        minor = np.delete(np.delete(M, i, 0), j, 1)
        C[i, j] = (-1) ** (i + j) * (np.linalg.det(minor) if n > 1 else 1.0)
    return C.T


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 5), st.integers(0, 3), st.integers(0, 10**6))
def test_adjugate_matches_cofactors_also_when_singular(n, drop, seed):
    rng = np.random.default_rng(seed)
    M = rng.normal(size=(n, n))
    r = max(n - drop, 0)
    if r < n:  # force rank r
        U, s, Vt = np.linalg.svd(M)
        s[r:] = 0.0
        M = (U * s) @ Vt
    A, d = adjugate(M)
    np.testing.assert_allclose(A, cofactor_adjugate(M), atol=1e-10 * max(1, np.abs(M).max()) ** n)
    np.testing.assert_allclose(A @ M, d * np.eye(n), atol=1e-10)
    assert d == pytest.approx(np.linalg.det(M), abs=1e-12)


def test_adjugate_batched_and_rank_deficient_limits():
    M = np.stack([np.eye(3), np.diag([1.0, 2.0, 0.0]), np.diag([1.0, 0.0, 0.0])])
    A, d = adjugate(M)
    np.testing.assert_allclose(d, [1, 0, 0])
    np.testing.assert_allclose(A[1], np.diag([0, 0, 2.0]), atol=1e-15)  # rank n-1: rank one
    np.testing.assert_allclose(A[2], 0, atol=1e-15)  # rank n-2: zero


@settings(max_examples=30, deadline=None)
@given(st.integers(1, 5), st.integers(0, 3), st.integers(0, 10**6))
def test_gdrem_step_on_a_full_rank_sample_matches_a_pivoted_qr_oracle(n, extra, seed):
    """One gDREM step from zero on a tall full-rank sample: every parameter moves towards the
    least-squares solution x by ts g r / (1 + ts g r) with r = |det R_1| = prod |R_ii| of
    scipy's pivoted QR (the oracle for the LAPACK kernel inside GDREM)."""
    rng = np.random.default_rng(seed)
    m = n + extra
    A = rng.normal(size=(m, n))
    y = rng.normal(size=m)
    ts, g = 0.1, 3.0
    res, warned = run_recording(est.GDREM(g, p=1, rtol=1e-12), y[None, :], A[None, :, :], ts)
    _, R, _ = linalg.qr(A, mode="economic", pivoting=True)
    r = float(np.prod(np.abs(np.diag(R))))
    # one step leaves 1 / (1 + ts g r) of every initial error: the run says so above 1 %
    assert bool(warned) == (1 / (1 + ts * g * r) > LEFT_WARNS), warned
    assert all("adapted too little" in m for m in warned)
    # a gain with ts g r = 1000 leaves 0.1 %: no warning
    _, warned = run_recording(est.GDREM(1e3 / (ts * r), p=1, rtol=1e-12), y[None, :],
                              A[None, :, :], ts)
    assert warned == []
    x = np.linalg.lstsq(A, y, rcond=None)[0]
    np.testing.assert_allclose(res.report.rate[0], np.full(n, r), rtol=1e-12)
    assert res.report.adapted[0].all() and res.report.rank[0] == n
    np.testing.assert_allclose(res.final, x * ts * g * r / (1 + ts * g * r), rtol=1e-8,
                               atol=1e-10)


# ------------------------------------------------------------------------------- data


#: The documented rule of NotAdaptedWarning: a run that leaves more than 1 % of an initial
#: error warns (est.estimators.CONVERGED_FRACTION; a literal here, so a changed rule shows).
LEFT_WARNS = 0.01


def run_recording(estimator, *args, **kwargs):
    """``estimator.run(*args, **kwargs)`` and the messages of the NotAdaptedWarnings it
    emitted, for tests whose runs may or may not converge (over a hypothesis range): they
    compare the warning with the numbers.  Any other warning is an error."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("error")
        warnings.simplefilter("always", est.NotAdaptedWarning)
        res = estimator.run(*args, **kwargs)
    return res, [str(w.message) for w in caught]


def pe_regression(n_params, seed, t_end=30.0, ts=1e-2):
    """Persistently exciting regressor (distinct frequencies) and exact y."""
    rng = np.random.default_rng(seed)
    t = np.arange(0, t_end, ts)
    freqs = 1.0 + np.arange(n_params) * 2.0 + rng.uniform(0, 0.5, n_params)
    ph = rng.uniform(0, 2 * np.pi, n_params)
    phi = np.sin(np.outer(t, freqs) + ph)
    theta = rng.uniform(-2, 2, n_params)
    return t, phi @ theta, phi, theta


ESTIMATORS = [  # gains that converge (to < 1 %) on pe_regression(3, ..., t_end=10)
    lambda: est.Gradient(5.0),
    lambda: est.DREM(500.0),
    lambda: est.ModifiedDREM(20.0, p=1),
    lambda: est.GDREM(20.0, p=1),
    lambda: est.AlgebraicLS(),
]


def extended(y, phi, n_params):
    if n_params == 1:
        return est.extend_delay(y, phi, delays=[7])[0][:, :1], phi[:, None, :]
    return est.extend_delay(y, phi, delays=[25 * j for j in range(1, n_params)])


@settings(max_examples=6, deadline=None)
@given(st.integers(1, 3), st.integers(0, 10**6))
def test_noise_free_convergence_of_every_estimator(n_params, seed):
    """Noise-free data, convergence conditions met (phi PE, det Phi PE): every estimator
    reaches theta.  The DREM gains are set from the excitation actually present, so that
    gamma * int rate = 40 over the horizon (the theory's rate; exp(-40) ~ 4e-18)."""
    ts = 1e-2
    t, y, phi, theta = pe_regression(n_params, seed, t_end=20.0, ts=ts)
    Y, Phi = extended(y, phi, n_params)
    absdet = est.excitation(Phi, ts).abs_det
    I1, I2 = ts * absdet.sum(), ts * (absdet**2).sum()
    for e in (est.Gradient(5.0), est.DREM(40 / I2), est.ModifiedDREM(40 / I1, p=1),
              est.GDREM(40 / I1, p=1), est.AlgebraicLS()):
        res = e.run(y, phi, ts) if isinstance(e, est.Gradient) else e.run(Y, Phi, ts)
        # the gradient's rate follows the time-varying excitation, not only the Gram matrix: its
        # final error over 40 random seeds reached 1.7e-5 for three parameters (1e-6 was a
        # flaky bound; larger gains are worse, the discrete law loses accuracy)
        atol = 1e-4 if isinstance(e, est.Gradient) else 1e-6
        np.testing.assert_allclose(res.final, theta, atol=atol, err_msg=repr(e))


@settings(max_examples=40, deadline=None)
@given(st.integers(2, 4), st.integers(0, 10**6))
def test_algebraic_exact_after_one_window(n_params, seed):
    ts = 1e-2
    t, y, phi, theta = pe_regression(n_params, seed, t_end=2.0, ts=ts)
    delays = [3 * j for j in range(1, n_params)]
    Y, Phi = est.extend_delay(y, phi, delays=delays)
    traj = est.AlgebraicLS().run(Y, Phi, ts).theta
    k = max(delays)
    np.testing.assert_array_equal(traj[:k], 0.0)  # zero history: rank deficient, held
    # exact up to rounding: eps times the condition of the extended regressor at each sample
    # (delays of 3 samples on slow sines reach 1e9: seed 128 with 4 parameters erred 2e-8)
    cond = np.linalg.cond(Phi[k:])
    bound = 10 * np.finfo(float).eps * cond * np.max(np.abs(theta)) + 1e-12
    assert np.all(np.abs(traj[k:] - theta).max(axis=1) <= bound)
    assert traj.shape == (t.size, n_params)


def test_algebraic_exact_after_one_window_on_filtered_model():
    """x' = -a x + b u from samples; a bank of Jacobi differentiators as modulating functions:
    the estimate is exact (to the quadrature error) as soon as the longest window is full."""
    ts = 1e-3
    t = np.arange(0, 1.5, ts)
    a, b = 2.0, 3.0
    # x' = -a x + b u with u = sin(5t) + cos(13t): closed-form steady state plus transient
    def resp(w, phase):
        g = b / (a * a + w * w)
        return g * (a * np.sin(w * t + phase) - w * np.cos(w * t + phase))
    x = resp(5.0, 0.0) + resp(13.0, np.pi / 2) + 0.7 * np.exp(-a * t)
    u = np.sin(5 * t) + np.cos(13 * t)
    # different windows: the equations of similar differentiators are nearly collinear
    bank = [od.Jacobi.from_cutoff(wc, alpha=6, beta=6, N=0, ts=ts) for wc in (100, 200, 300)]
    reg = est.model_regression({"x": x, "u": u}, "d1(x) = x + u", ts, bank)
    traj = est.AlgebraicLS().run(reg.Y, reg.Phi, ts, nan_policy="omit").theta
    assert np.all(traj[: reg.start] == 0.0)
    np.testing.assert_allclose(traj[reg.start:], np.broadcast_to([-a, b], traj[reg.start:].shape),
                               rtol=1e-6)
    assert reg.names == ("x", "u") and reg.n_eq == 3


def test_run_equals_repeated_update():
    ts = 1e-2
    t, y, phi, theta = pe_regression(3, 7, t_end=10.0, ts=ts)
    Y, Phi = est.extend_delay(y, phi, delays=[11, 23])
    for make in ESTIMATORS + [lambda: est.Gradient(np.diag([1.0, 2.0, 3.0]))]:
        a, b = make(), make()
        if isinstance(a, est.Gradient):
            traj = a.run(y, phi, ts, initial=[1.0, 1.0, 1.0]).theta
            b.reset([1.0, 1.0, 1.0])
            steps = [b.update(y[k], phi[k], ts) for k in range(t.size)]
        else:
            traj = a.run(Y, Phi, ts, initial=[1.0, 1.0, 1.0]).theta
            b.reset([1.0, 1.0, 1.0])
            steps = [b.update(Y[k], Phi[k], ts) for k in range(t.size)]
        np.testing.assert_allclose(traj, np.array(steps), rtol=1e-12, atol=1e-13,
                                   err_msg=repr(a))


def test_drem_is_modified_drem_with_p2():
    ts = 1e-2
    t, y, phi, theta = pe_regression(2, 3, t_end=5.0, ts=ts)
    Y, Phi = est.extend_delay(y, phi, delays=[17])
    a = est.DREM(20.0).run(Y, Phi, ts).theta
    b = est.ModifiedDREM(20.0, p=2, rtol=0.0).run(Y, Phi, ts).theta
    np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-14)


@settings(max_examples=10, deadline=None)
@given(st.integers(2, 3), st.integers(0, 10**6), st.sampled_from([0.5, 1.0, 2.0, 3.0]),
       st.floats(1e-2, 1e8))
@example(2, 0, 1.0, 1e-2)  # stalls: warns
@example(2, 0, 1.0, 1e4)  # converges: silent
def test_drem_family_errors_decoupled_monotone_and_as_predicted(n_params, seed, p, gain):
    """(5.8): each |e_i| is non-increasing; e_i follows prod 1/(1 + ts gamma_i rate) exactly,
    for any gain (backward Euler is unconditionally stable); the run warns exactly when an
    error is left above 1 % of its initial value (small gains).  The rate is recomputed from
    its definition, not taken from the report: Delta^2 (DREM) and |det Phi|^p (modified DREM;
    gDREM, whose R_1 is Phi for a square regressor of full rank), with Delta = det Phi from
    numpy; 0 where Phi is numerically singular (smallest singular value <= 1e-9 largest)."""
    ts = 1e-2
    t, y, phi, theta = pe_regression(n_params, seed, t_end=3.0, ts=ts)
    Y, Phi = est.extend_delay(y, phi, delays=[9 * j for j in range(1, n_params)])
    gains = gain * np.arange(1, n_params + 1)
    delta = np.linalg.det(Phi)
    sv = np.linalg.svd(Phi, compute_uv=False)
    regular = sv[:, -1] > 1e-9 * sv[:, 0]
    for e in (est.ModifiedDREM(gains, p=p), est.GDREM(gains, p=p), est.DREM(gains)):
        res, warned = run_recording(e, Y, Phi, ts)
        err = theta - res.theta
        assert np.all(np.diff(np.abs(err), axis=0) <= 1e-9 * (1 + np.abs(theta))), repr(e)
        rate = np.where(regular, np.abs(delta) ** (2.0 if isinstance(e, est.DREM) else p), 0.0)
        pred = theta * np.cumprod(1 / (1 + ts * np.outer(rate, gains)), axis=0)  # e_0 = theta
        np.testing.assert_allclose(err, pred, atol=1e-9 * (1 + np.abs(theta).max()))
        np.testing.assert_allclose(res.report.predicted_error(theta), pred,
                                   atol=1e-9 * (1 + np.abs(theta).max()))
        left = np.max(np.abs(err[-1] / theta))  # initial estimate 0: initial error theta
        assert bool(warned) == (left > LEFT_WARNS), (repr(e), left, warned)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10**6))
@example(8)  # gain 31.9: the one range of gains where the transient excitation suffices
@example(0)
def test_gradient_error_norm_non_increasing(seed):
    """(5.4) for Gamma = gamma I, even without persistent excitation.  The regressor is
    excited for a while only, so most gains leave errors above 1 %: the run warns exactly
    when some parameter's worst-case error (a row of the error transition matrix, measured
    by runs from unit initial errors) is left above 1 %."""
    rng = np.random.default_rng(seed)
    ts = 1e-2
    t = np.arange(0, 5, ts)
    phi = np.stack([np.exp(-t), np.sin(3 * t) * (t < 2)], axis=1)
    theta = rng.uniform(-3, 3, 2)
    gain = float(rng.uniform(0.1, 100))
    res, warned = run_recording(est.Gradient(gain), phi @ theta, phi, ts)
    norm = np.linalg.norm(theta - res.theta, axis=1)
    assert np.all(np.diff(norm) <= 1e-12)
    transition = np.stack([theta - run_recording(est.Gradient(gain), phi @ theta, phi, ts,
                                                 initial=theta - unit)[0].final
                           for unit in np.eye(2)], axis=1)
    worst = np.linalg.norm(transition, axis=1).max()
    assert bool(warned) == (worst > LEFT_WARNS), (gain, worst, warned)


def test_per_parameter_gains_set_per_parameter_rates():
    ts = 1e-2
    t, y, phi, theta = pe_regression(2, 11, t_end=0.5, ts=ts)
    Y, Phi = est.extend_delay(y, phi, delays=[5])
    # a short run, so that both errors are still large enough to compare: it says so
    with pytest.warns(est.NotAdaptedWarning, match=r"ModifiedDREM adapted too little: "
                      r"'column 0' keeps up to 98 %, 'column 1' keeps up to 81.5 %"):
        res = est.ModifiedDREM([1.0, 10.0], p=1).run(Y, Phi, ts)
    err = np.abs(theta - res.final) / np.abs(theta)
    I = res.report.integral[-1, 0]
    np.testing.assert_allclose(err, np.exp(-np.cumsum(np.log1p(ts * np.outer(
        res.report.rate[:, 0], [1.0, 10.0])), axis=0))[-1], rtol=1e-9)
    assert err[1] < err[0] and I > 0


def test_excitation_report_on_regressor_losing_rank_for_an_interval():
    ts = 1e-2
    t = np.arange(0, 8, ts)
    gate = ~((t >= 3) & (t < 5))
    phi = np.stack([np.sin(2 * t) + 2, np.cos(3 * t) * gate], axis=1)
    Y, Phi = est.extend_delay(phi @ [1.0, -1.0], phi, delays=[10])
    rep = est.excitation(Phi, ts)
    # the second column of both rows vanishes for samples in [3 + 10 ts, 5)
    lost = (t >= 3 + 10 * ts - 1e-9) & (t < 5 - 1e-9)
    assert np.all(rep.rank[lost] == 1)
    assert np.all(rep.abs_det[lost] == 0.0)
    assert np.all(rep.adapted[lost, 0]) and not np.any(rep.adapted[lost, 1])
    assert np.all(rep.rank[10:][~lost[10:]] == 2)
    g = est.GDREM(5.0).run(Y, Phi, ts)
    traj = g.theta
    assert np.all(np.diff(traj[lost, 1]) == 0.0) and np.any(np.diff(traj[lost, 0]) != 0)
    np.testing.assert_array_equal(g.report.adapted, rep.adapted)
    d = est.DREM(5.0).run(Y, Phi, ts)
    assert not np.any(d.report.adapted[lost])
    assert g.report.intervals(1)[1][0] == pytest.approx(5.0)
    assert "adapted" in g.report.summary()


# ------------------------------------------------------------------------------- extensions


def test_extensions_keep_the_regression_exact():
    ts = 1e-2
    t, y, phi, theta = pe_regression(3, 5, t_end=4.0, ts=ts)
    for Y, Phi in (
        est.extend_delay(y, phi, delays=[4, 9]),
        est.extend_lti(y, phi, poles=[1.0, 5.0], ts=ts),
        est.extend_kreisselmeier(y, phi, ts, a=2.0),
    ):
        np.testing.assert_allclose(np.einsum("kjp,p->kj", Phi, theta), Y, atol=1e-12)
    f = od.Jacobi(alpha=2, beta=2, N=0, T=0.2).discretize(ts, order=1)
    Y, Phi = est.extend_filters(y, phi, [f])
    ok = np.isfinite(Y).all(axis=1)
    assert ok.sum() == t.size - f.window + 1
    np.testing.assert_allclose(np.einsum("kjp,p->kj", Phi[ok], theta), Y[ok], atol=1e-10)


def test_lti_extension_is_backward_euler_of_first_order_filter():
    ts, lam = 0.1, 3.0
    u = np.random.default_rng(0).normal(size=50)
    Y, _ = est.extend_lti(u, u[:, None], poles=[lam], ts=ts)
    x, ref = 0.0, []
    for uk in u:
        x = (x + ts * lam * uk) / (1 + ts * lam)
        ref.append(x)
    np.testing.assert_allclose(Y[:, 1], ref, rtol=1e-12)


def test_kreisselmeier_is_symmetric_psd():
    ts = 1e-2
    t, y, phi, theta = pe_regression(3, 2, t_end=3.0, ts=ts)
    _, Phi = est.extend_kreisselmeier(y, phi, ts)
    np.testing.assert_allclose(Phi, np.swapaxes(Phi, 1, 2), atol=1e-15)
    assert np.all(np.linalg.eigvalsh(Phi) > -1e-12)


def test_least_squares_and_model_strings():
    rng = np.random.default_rng(4)
    phi = rng.normal(size=(200, 3)) * [1e-3, 1.0, 1e3]  # badly scaled columns
    theta = np.array([5e2, -1.0, 2e-3])
    np.testing.assert_allclose(est.least_squares(phi @ theta, phi), theta, rtol=1e-10)
    lhs, rhs = est.parse_model("d2(a) - 0.5*a = 1e-3*b + -d1(a) - c")
    assert lhs == [est.Term("a", 2, 1.0), est.Term("a", 0, -0.5)]
    assert [r[0] for r in rhs] == [est.Term("b", 0, 1e-3), est.Term("a", 1, -1.0),
                                   est.Term("c", 0, -1.0)]


def test_identify_offline_and_online():
    ts = 1e-3
    t = np.arange(0, 4, ts)
    u = np.sin(3 * t) + np.sin(11 * t)
    x = (np.sin(3 * t) - 3 * np.cos(3 * t)) / 10 + (np.sin(11 * t) - 11 * np.cos(11 * t)) / 122
    d = od.Jacobi.from_cutoff(100.0, alpha=3, beta=3, N=0, ts=ts)
    sig = {"x": x, "u": u}
    r_ls = est.identify(sig, "d1(x) = x + u", ts, d)
    np.testing.assert_allclose(r_ls.theta, [-1, 1], rtol=1e-5)
    r_g = est.identify(sig, "d1(x) = x + u", ts, d, estimator="gdrem", gain=1e3)
    np.testing.assert_allclose(r_g.theta, [-1, 1], rtol=1e-4)
    assert "d1(x)" in r_ls.table() and r_g.report is not None
    assert r_ls.estimator == "ls" and r_g.estimator == "gdrem" and "(gdrem)" in r_g.table()
    assert r_ls.trajectory is None and r_g.trajectory.shape[1] == 2


# ------------------------------------------------------------------------------- bad input


def test_bad_inputs_give_clear_errors():
    ts = 1e-2
    t, y, phi, theta = pe_regression(2, 1, t_end=1.0, ts=ts)
    Y, Phi = est.extend_delay(y, phi, delays=[5])
    with pytest.raises(ValueError, match="Phi has shape"):
        est.GDREM(1.0).run(Y, Phi[:, :, :1].repeat(3, axis=2)[:, :1], ts)
    with pytest.raises(ValueError, match=r"Y \(n, n_eq\)"):
        est.DREM(1.0).run(Y[:, :, None], Phi, ts)
    with pytest.raises(ValueError, match="square"):
        est.DREM(1.0).run(*est.extend_delay(y, phi, delays=[5, 6]), ts)
    with pytest.raises(ValueError, match="at least as many equations"):
        est.GDREM(1.0).run(y, phi, ts)
    with pytest.raises(ValueError, match="delay 0"):
        est.extend_delay(y, phi, delays=[0])
    with pytest.raises(ValueError, match="repeated"):
        est.extend_delay(y, phi, delays=[3, 3])
    with pytest.raises(ValueError, match="repeated"):
        est.extend_lti(y, phi, poles=[2.0, 2.0], ts=ts)
    with pytest.raises(ValueError, match="shorter than the signal"):
        est.extend_delay(y, phi, delays=[10**6])
    for r in (-0.1, 1.0, float("nan")):
        with pytest.raises(ValueError, match="rtol"):
            est.GDREM(1.0, rtol=r)
    with pytest.raises(ValueError, match="p=0"):
        est.ModifiedDREM(1.0, p=0)
    with pytest.raises(ValueError, match="gain"):
        est.DREM(-1.0)
    with pytest.raises(ValueError, match="n_params=2"):
        est.DREM([1.0, 2.0, 3.0]).run(Y, Phi, ts)
    with pytest.raises(ValueError, match="positive definite"):
        est.Gradient([[1.0, 2.0], [2.0, 1.0]])
    with pytest.raises(ValueError, match="ts"):
        est.DREM(1.0).run(Y, Phi, 0.0)
    # singular extension: identical rows at every sample
    Ys = np.stack([y, y], 1)
    Phis = np.stack([phi, phi], 1)
    with pytest.raises(ValueError, match="singular at every sample"):
        est.DREM(1.0).run(Ys, Phis, ts)
    with pytest.raises(ValueError, match="rank deficient at every sample"):
        est.AlgebraicLS().run(Ys, Phis, ts)
    with pytest.raises(ValueError, match="rank 0"):
        est.GDREM(1.0).run(Ys, 0 * Phis, ts)
    # NaN in the data
    Yn = Y.copy()
    Yn[17, 1] = np.nan
    with pytest.raises(ValueError, match="sample 17"):
        est.GDREM(1.0).run(Yn, Phi, ts)
    traj = est.GDREM(100.0).run(Yn, Phi, ts, nan_policy="omit").theta
    np.testing.assert_array_equal(traj[17], traj[16])
    assert np.all(traj[18] != traj[17]) and np.all(traj[16] != traj[15])  # it moves elsewhere
    with pytest.raises(ValueError, match="NaN"):
        est.GDREM(1.0).update(Yn[17], Phi[17], ts)
    with pytest.raises(ValueError, match="nan_policy"):
        est.GDREM(1.0).run(Y, Phi, ts, nan_policy="ignore")
    with pytest.raises(ValueError, match="identically zero"):
        est.least_squares(y, np.stack([phi[:, 0], 0 * y], 1))
    with pytest.raises(ValueError, match="signal 'z'"):
        est.model_regression({"x": y}, "d1(x) = z", ts, od.Jacobi(alpha=2, beta=2, T=0.1))
    with pytest.raises(ValueError, match="cannot read"):
        est.parse_model("d1(x) = 2 x")
    with pytest.raises(ValueError, match="one '='"):
        est.parse_model("d1(x) + x")
    with pytest.raises(ValueError, match="NaN"):
        est.model_regression({"x": np.where(t > 0.5, np.nan, y)}, "d1(x) = x", ts,
                             od.Jacobi(alpha=2, beta=2, T=0.1))


# ------------------------------------------------------------------------------- result object


@contextlib.contextmanager
def no_warnings():
    """Any warning is an error: the new spellings must not warn, and the runs converge."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield


def test_run_returns_a_frozen_result_with_trajectory_final_and_report():
    import dataclasses

    ts = 1e-2
    t, y, phi, theta = pe_regression(2, 8, t_end=3.0, ts=ts)
    Y, Phi = est.extend_delay(y, phi, delays=[13])
    e = est.GDREM(300.0, p=1)  # converges also on the 50 samples of the second run
    with no_warnings():
        res = e.run(Y, Phi, ts)
        assert isinstance(res, est.EstimatorResult)
        assert res.theta.shape == (t.size, 2)
        np.testing.assert_array_equal(res.final, res.theta[-1])
        np.testing.assert_array_equal(e.theta, res.final)  # the state is left at the end
        res.final[0] = 1e9  # a copy: the trajectory is unchanged
        assert res.theta[-1, 0] != 1e9
        assert isinstance(res.report, est.ExcitationReport) and res.report.estimator == "GDREM"
        assert res.estimator == "GDREM" and res.ts == ts
        np.testing.assert_allclose(res.t, np.arange(t.size) * ts)
        np.testing.assert_array_equal(res.tail_mean(5), res.theta[-5:].mean(axis=0))
        np.testing.assert_array_equal(res.tail_mean(10**6), res.theta.mean(axis=0))
        assert np.asarray(res) is res.theta  # array protocol: the trajectory, no copy
        assert np.asarray(res, dtype=np.float32).dtype == np.float32
        copied = np.array(res)
        assert copied is not res.theta and np.array_equal(copied, res.theta)
        assert bool(res)
        np.testing.assert_allclose(res, res.theta)  # numpy functions take it as an array
        np.testing.assert_array_equal(theta - res, theta - res.theta)  # ndarray on the left
        assert "GDREM" in repr(res) and "n_params=2" in repr(res)
        with pytest.raises(dataclasses.FrozenInstanceError):
            res.theta = None
        with pytest.raises(ValueError, match="tail"):
            res.tail_mean(0)
        second = e.run(Y[:50], Phi[:50], ts)
        assert second.theta.shape == (50, 2) and res.theta.shape == (t.size, 2)


def test_deprecated_array_behaviour_of_the_result_and_estimator_report():
    ts = 1e-2
    t, y, phi, theta = pe_regression(2, 9, t_end=1.0, ts=ts)
    Y, Phi = est.extend_delay(y, phi, delays=[7])
    e = est.DREM(1000.0)
    with pytest.warns(DeprecationWarning, match="DREM.report is deprecated"):
        assert e.report is None  # before any run
    res = e.run(Y, Phi, ts)
    with pytest.warns(DeprecationWarning, match="result.report"):
        assert e.report is res.report  # the last run's report
    traj = res.theta
    checks = [
        ("indexing", lambda: res[-1], traj[-1]),
        ("indexing", lambda: res[:, 1], traj[:, 1]),
        (r"len\(\)", lambda: len(res), len(traj)),
        (r"\.shape", lambda: res.shape, traj.shape),
        (r"\.ndim", lambda: res.ndim, 2),
        ("iteration", lambda: next(iter(res)), traj[0]),
        ("arithmetic", lambda: 1.0 - res, 1.0 - traj),
        ("arithmetic", lambda: res - theta.tolist(), traj - theta),
        ("arithmetic", lambda: 2 * res, 2 * traj),
        ("arithmetic", lambda: res / 2, traj / 2),
        ("arithmetic", lambda: -res, -traj),
        ("arithmetic", lambda: abs(res), np.abs(traj)),
        ("arithmetic", lambda: res ** 2, traj**2),
    ]
    for what, use, expected in checks:
        with pytest.warns(DeprecationWarning, match=what):
            got = use()
        np.testing.assert_array_equal(got, expected)


def test_nan_policy_skip_is_a_deprecated_alias_of_omit_with_identical_numbers():
    ts = 1e-2
    t, y, phi, theta = pe_regression(2, 4, t_end=2.0, ts=ts)
    Y, Phi = est.extend_delay(y, phi, delays=[20], fill=np.nan)
    for make in (lambda: est.GDREM(200.0), lambda: est.DREM(200.0), lambda: est.AlgebraicLS(),
                 lambda: est.ModifiedDREM(200.0), lambda: est.Gradient(50.0)):
        with no_warnings():
            new = make().run(Y, Phi, ts, nan_policy="omit")
        with pytest.warns(DeprecationWarning, match="nan_policy='omit'"):
            old = make().run(Y, Phi, ts, nan_policy="skip")
        np.testing.assert_array_equal(old.theta, new.theta)
        np.testing.assert_array_equal(old.report.adapted, new.report.adapted)
        np.testing.assert_array_equal(old.report.rate, new.report.rate)
        np.testing.assert_array_equal(new.theta[:20], 0.0)  # omitted: held at the start
    assert est.NAN_POLICIES == ("raise", "omit")
    with pytest.raises(ValueError, match="nan_policy"):
        est.least_squares(y, phi, nan_policy="skip")  # least_squares never took "skip"


def test_omitted_samples_have_rate_zero_so_the_prediction_holds_through_them():
    """A held estimate is rate 0 of the decoupled dynamics; the report said NaN there, which
    made integral and predicted_error NaN for the rest of the run."""
    ts = 1e-2
    t, y, phi, theta = pe_regression(2, 6, t_end=3.0, ts=ts)
    Y, Phi = est.extend_delay(y, phi, delays=[15], fill=np.nan)
    Y[100:110, 0] = np.nan  # a gap in the middle as well
    for e in (est.GDREM(30.0), est.DREM(30.0), est.ModifiedDREM(30.0, p=1)):
        res = e.run(Y, Phi, ts, nan_policy="omit")
        gap = ~np.isfinite(Y).all(axis=1)
        assert np.all(res.report.rate[gap] == 0.0) and not res.report.adapted[gap].any()
        assert np.all(np.isfinite(res.report.integral))
        np.testing.assert_allclose(theta - res.theta, res.report.predicted_error(theta),
                                   atol=1e-9)
    assert np.all(np.isfinite(est.excitation(Phi, ts).integral))
    # estimators without decoupled dynamics keep NaN rates, also on omitted samples
    assert np.isnan(est.Gradient(50.0).run(Y, Phi, ts, nan_policy="omit").report.rate).all()


# ------------------------------------------------------------------------------- vocabulary


def _first_order_data(n_seconds=2.0):
    ts = 1e-3
    t = np.arange(0, n_seconds, ts)
    u = np.sin(3 * t) + np.sin(11 * t)
    x = (np.sin(3 * t) - 3 * np.cos(3 * t)) / 10 + (np.sin(11 * t) - 11 * np.cos(11 * t)) / 122
    d = od.Jacobi.from_cutoff(100.0, alpha=3, beta=3, N=0, ts=ts)
    return {"x": x, "u": u}, ts, d


def test_model_regression_takes_ts_before_the_differentiator_and_the_old_order_warns():
    import inspect

    sig, ts, d = _first_order_data()
    params = list(inspect.signature(est.model_regression).parameters)
    assert params[:4] == ["signals", "model", "ts", "differentiator"]
    assert params[:4] == list(inspect.signature(est.identify).parameters)[:4]
    with no_warnings():
        new = est.model_regression(sig, "d1(x) = x + u", ts, d)
        kw = est.model_regression(sig, "d1(x) = x + u", differentiator=d, ts=ts)
        bank = est.model_regression(sig, "d1(x) = x + u", ts, [d, d])
    for call in (lambda: est.model_regression(sig, "d1(x) = x + u", d, ts),
                 lambda: est.model_regression(sig, "d1(x) = x + u", d, ts=ts)):
        with pytest.warns(DeprecationWarning, match=r"model_regression\(signals, model, ts"):
            old = call()
        np.testing.assert_array_equal(old.Y, new.Y)
        np.testing.assert_array_equal(old.Phi, new.Phi)
    with pytest.warns(DeprecationWarning):
        old_bank = est.model_regression(sig, "d1(x) = x + u", [d, d], ts)
    np.testing.assert_array_equal(old_bank.Phi, bank.Phi)
    np.testing.assert_array_equal(kw.Phi, new.Phi)
    with pytest.raises(ValueError, match="ts="):  # two designs: nothing to swap
        est.model_regression(sig, "d1(x) = x + u", d, d)


def test_identify_estimator_keyword_and_deprecated_method_alias():
    sig, ts, d = _first_order_data()
    model = "d1(x) = x + u"
    for name in ("gdrem", "drem", "gradient", "ls"):
        with no_warnings():
            new = est.identify(sig, model, ts, d, estimator=name, gain=1e3)
        with pytest.warns(DeprecationWarning, match=f"estimator='{name}'"):
            old = est.identify(sig, model, ts, d, method=name, gain=1e3)
        np.testing.assert_array_equal(old.theta, new.theta)
        assert old.estimator == new.estimator == name
        with pytest.warns(DeprecationWarning, match="Identification.estimator"):
            assert new.method == name
    with pytest.raises(ValueError, match="contradicts"):
        est.identify(sig, model, ts, d, estimator="drem", method="gdrem")
    with pytest.raises(ValueError, match="estimator='lsq'"):
        est.identify(sig, model, ts, d, estimator="lsq")
    with pytest.raises(ValueError, match="method='simpson'"):
        est.identify(sig, model, ts, d, method="simpson")
    # method= is the FIR quadrature rule, as in discretize and model_regression
    trap = est.identify(sig, model, ts, d, method="trapezoidal")
    reg = est.model_regression(sig, model, ts, d, method="trapezoidal")
    np.testing.assert_array_equal(trap.theta, est.least_squares(*reg.valid()))
    mid = est.identify(sig, model, ts, d)
    assert not np.array_equal(trap.theta, mid.theta)


def test_estimators_tuple_and_deprecated_methods_constant():
    from orthodiff.estimation import regression

    assert est.ESTIMATORS == ("ls", "gdrem", "drem", "modified-drem", "gradient", "algebraic")
    with pytest.warns(DeprecationWarning, match="ESTIMATORS"):
        assert regression.METHODS is est.ESTIMATORS
    with pytest.raises(AttributeError):
        regression.NO_SUCH_NAME  # noqa: B018
