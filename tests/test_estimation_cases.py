"""Thesis chapter 5 cases reproduced: Examples 5.9-5.11, simulation (5.17), case studies
5.3.2 (frequency estimation) and 5.3.3 (flexible joint).  The oracles are closed forms and
quadrature, independent of the estimators."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import integrate

import orthodiff as od
from orthodiff import estimation as est
from orthodiff.estimation import cases

# ------------------------------------------------------------------------ Example 5.9


@pytest.mark.thesis
def test_example_5_9_det_is_minus_sinc_of_t_plus_1_and_p1_converges_where_drem_stalls():
    ts, T = 1e-2, 200.0
    t = np.arange(0, T + ts / 2, ts)
    Y, Phi, det = cases.example_5_9(t)
    _, d = est.adjugate(Phi)
    np.testing.assert_allclose(d, det, atol=1e-12)  # thesis prints sinc(t): a typo
    np.testing.assert_allclose(det, -np.sinc((t + 1) / np.pi), atol=1e-15)
    gamma = 1.0
    with pytest.warns(est.NotAdaptedWarning, match=r"^DREM adapted too little: 'column 0' "
                      r"keeps up to 51 %"):
        e2 = 1.0 - est.DREM(gamma).run(Y, Phi, ts).theta[:, 0]
    # p = 1 converges, but only like T^(-2/pi): 2.9 % is left at T = 200, and the run says so
    with pytest.warns(est.NotAdaptedWarning, match=r"^ModifiedDREM adapted too little: "
                      r"'column 0' keeps up to 2.89 %"):
        e1 = 1.0 - est.ModifiedDREM(gamma, p=1).run(Y, Phi, ts).theta[:, 0]
    # DREM: e(inf) = exp(-gamma int_1^inf sinc^2) = exp(-gamma (pi/2 - int_0^1 sinc^2)) > 0
    I01 = integrate.quad(lambda s: np.sinc(s / np.pi) ** 2, 0, 1)[0]
    e_inf = np.exp(-gamma * (np.pi / 2 - I01))
    IT = integrate.quad(lambda s: np.sinc(s / np.pi) ** 2, 1, T + 1, limit=2000)[0]
    assert e2[-1] == pytest.approx(np.exp(-gamma * IT), rel=1e-2)
    assert e2[-1] > e_inf > 0.5  # stalls above its positive limit
    assert e2[-1] / e2[int(100 / ts)] > 0.99
    # p = 1: e(T) = exp(-gamma int |sinc|), int |sinc| ~ (2/pi) ln T -> 0 like T^(-2/pi)
    s = np.linspace(1, T + 1, 2_000_001)
    I_abs = integrate.trapezoid(np.abs(np.sinc(s / np.pi)), s)
    assert e1[-1] == pytest.approx(np.exp(-gamma * I_abs), rel=2e-2)
    assert e1[-1] < 0.05 and e1[-1] < 0.7 * e1[int(100 / ts)]


# ------------------------------------------------------------------------ Example 5.10


@pytest.mark.thesis
@pytest.mark.parametrize("h", [None, 0.3])
def test_example_5_10_determinants_in_L1_so_no_drem_variant_converges(h):
    d_, w = 0.5, 3.0
    ts = 1e-3
    t = np.arange(0, 20, ts)
    Y, Phi, theta = cases.example_5_10(t, d_, w, h)
    if h is None:  # Phi = [phi; phi']: thesis' closed forms
        I2, I1 = w**4 / d_, w**2 / d_
    else:
        I2 = w**2 * np.sin(h * w) ** 2 * np.exp(2 * d_ * h) / d_
        I1 = w * abs(np.sin(h * w)) * np.exp(d_ * h) / d_
    g2, g1 = 1.0 / I2, 1.0 / I1  # gamma * integral = 1 at t = inf
    with pytest.warns(est.NotAdaptedWarning, match=r"^DREM adapted too little: 'column 0' "
                      r"keeps up to 36.8 %, 'column 1' keeps up to 36.8 %"):  # 1/e
        drem = est.DREM(g2).run(Y, Phi, ts)
    with pytest.warns(est.NotAdaptedWarning, match=r"^ModifiedDREM adapted too little: "
                      r"'column 0' keeps up to 36.8 %, 'column 1' keeps up to 36.8 %"):
        mod = est.ModifiedDREM(g1, p=1).run(Y, Phi, ts)
    e_drem = theta - drem.theta
    e_mod = theta - mod.theta
    assert drem.report.integral[-1, 0] == pytest.approx(I2, rel=2e-3)
    assert mod.report.integral[-1, 0] == pytest.approx(I1, rel=2e-3)
    for e in (e_drem, e_mod):
        np.testing.assert_allclose(e[-1] / theta, np.exp(-1.0), rtol=5e-3)  # stalls at 1/e


@pytest.mark.thesis
def test_example_5_10_algebraic_approach_from_samples():
    d_, w = 0.5, 3.0
    ts = 1e-3
    t = np.arange(0, 8, ts)
    y = np.exp(-d_ * t) * np.sin(w * t)
    bank = [od.Jacobi.from_cutoff(wc, alpha=6, beta=6, N=0, ts=ts) for wc in (15.0, 25.0, 40.0)]
    reg = est.model_regression({"y": y}, "d2(y) = -2*d1(y) - y", ts, bank)
    traj = est.AlgebraicLS().run(reg.Y, reg.Phi, ts, nan_policy="omit").theta
    ok = traj[reg.start:]
    np.testing.assert_allclose(ok, np.broadcast_to([d_, w * w + d_ * d_], ok.shape), rtol=2e-5)
    w_hat = np.sqrt(ok[:, 1] - ok[:, 0] ** 2)
    np.testing.assert_allclose(w_hat, w, rtol=2e-5)


# ------------------------------------------------------------------------ Example 5.11


def _rates_5_11(t, h):
    """gDREM rates (p = 1) of Example 5.11 written out: |det Phi| = |1/(t+1) - 1/(t+1-h)| for
    t <= 1/2, 1/(t+1) up to 1/2 + h (both parameters); then rank one, R_1 = the norm of the
    first column, sqrt((t+1)^-2 + (t+1-h)^-2), for parameter 1 only."""
    eps = 1e-9
    full = np.where(t <= 0.5 + eps, np.abs(1 / (t + 1) - 1 / (t + 1 - h)), 1 / (t + 1))
    rank1 = np.sqrt((t + 1) ** -2.0 + (t + 1 - h) ** -2.0)
    early = t <= 0.5 + h + eps
    return np.stack([np.where(early, full, rank1), np.where(early, full, 0.0)], axis=1)


@pytest.mark.thesis
def test_example_5_11_gdrem_adapts_e1_and_freezes_e2_after_t_1():
    ts, h = 1e-3, 0.5
    t = np.arange(0, 4, ts)
    Y, Phi = cases.example_5_11(t, h)
    # e1 converges (1.8 % left at t = 4), e2 freezes at 17.8 %: the run says both
    with pytest.warns(est.NotAdaptedWarning, match=r"^GDREM adapted too little: 'column 0' "
                      r"keeps up to 1.81 %, 'column 1' keeps up to 17.8 %"):
        g = est.GDREM([2.0, 3.0], p=1).run(Y, Phi, ts)
    e = 1.0 - g.theta
    np.testing.assert_allclose(g.report.rate, cases.example_5_11_rates(t, h), rtol=1e-12,
                               atol=1e-15)
    after = t > 0.5 + h + 1e-9
    assert np.all(e[after, 1] == e[np.argmax(after) - 1, 1])  # constant for t > 1
    assert np.all(np.diff(e[:, 0]) < 0)  # e1 keeps decreasing
    # continuous-time prediction from the closed-form rates (quadrature, not the report), and
    # the discrete trajectory from the same rates
    r = _rates_5_11(t, h)
    np.testing.assert_allclose(r, cases.example_5_11_rates(t, h), rtol=1e-12, atol=1e-15)
    pred = np.stack([_backward_euler_error(t, r[:, i], gam, ts)
                     for i, gam in enumerate((2.0, 3.0))], axis=1)
    np.testing.assert_allclose(e, pred, atol=1e-12)
    np.testing.assert_allclose(e, g.report.predicted_error([1.0, 1.0]), atol=1e-12)
    I = integrate.cumulative_trapezoid(r, t, axis=0, initial=0)
    np.testing.assert_allclose(e[-1], np.exp(-np.array([2.0, 3.0]) * I[-1]), rtol=5e-3)
    with pytest.warns(est.NotAdaptedWarning, match=r"^DREM adapted too little"):
        d = est.DREM([2.0, 3.0]).run(Y, Phi, ts)
    assert not d.report.adapted[after].any()  # det Phi = 0: standard DREM stops entirely


# ------------------------------------------------------------------------ simulation (5.17)


@pytest.fixture(scope="module")
def sim_5_17():
    ts = 2e-3
    t, y, phi = cases.simulation_5_17(ts, 20.0)
    Y, Phi = est.extend_delay(y, phi, delays=[round(0.5 / ts)])
    runs = {}
    # what each run leaves of the initial error (its NotAdaptedWarning); DREM 200 converges
    for name, e, args, left in (
        ("gDREM 5", est.GDREM(5.0, p=1), (Y, Phi), r"'column 1' keeps up to 18 %"),
        ("DREM 5", est.DREM(5.0), (Y, Phi), r"'column 0' keeps up to 65.8 %"),
        ("DREM 200", est.DREM(200.0), (Y, Phi), None),
        ("Grad 5", est.Gradient(5.0), (y, phi), r"'column 0' keeps up to 32.5 %"),
        ("Grad 200", est.Gradient(200.0), (y, phi), r"'column 0' keeps up to 34.1 %"),
    ):
        if left is None:
            res = e.run(*args, ts)
        else:
            with pytest.warns(est.NotAdaptedWarning, match=f"^{e.name} adapted too little: "
                              f"{left}"):
                res = e.run(*args, ts)
        runs[name] = (1.0 - res.theta, res.report)
    return t, runs


def _abs_det_5_17(t):
    """|det Phi| of (5.17) with the 0.5 s delay, in closed form (the comment of the gDREM
    test): 0 up to 1.75 s, 1/(t + 0.5) up to 2.25 s, then 0.5 / ((t + 1)(t + 0.5))."""
    eps = 1e-9
    return np.where(t <= 1.75 + eps, 0.0, np.where(t <= 2.25 + eps, 1 / (t + 0.5),
                                                   0.5 / ((t + 1) * (t + 0.5))))


def _backward_euler_error(t, rate, gain, ts):
    """e_k / e_0 = prod_j 1 / (1 + ts gamma rate_j): the discretised decoupled law (5.8)."""
    return np.cumprod(1 / (1 + ts * gain * rate))


def _int_det2(t_end):
    a = integrate.quad(lambda s: 1 / (s + 0.5) ** 2, 1.75, 2.25)[0]
    b = integrate.quad(lambda s: (0.5 / ((s + 1) * (s + 0.5))) ** 2, 2.25, t_end)[0]
    return a + b


@pytest.mark.thesis
def test_simulation_5_17_gdrem_adapts_theta2_only_after_1_75(sim_5_17):
    t, runs = sim_5_17
    e, rep = runs["gDREM 5"]
    first = rep.first_adapted()
    assert first[0] == 0.0
    assert 1.75 < first[1] <= 1.75 + 2.5e-3
    pre = t <= 1.75
    assert np.all(e[pre, 1] == 1.0)
    assert abs(e[np.flatnonzero(pre)[-1], 0]) < 2e-3
    # theta_2: e2(t) = exp(-5 int_{1.75}^t |det|), |det| = 1/(t+.5) then .5/((t+1)(t+.5)):
    # int_{1.75}^{20} = ln(3.25 * 20.5 / (2.25 * 21)); the limit is (2.25/3.25)^5 = 0.159
    pred20 = np.exp(-5 * np.log(3.25 * 20.5 / (2.25 * 21)))
    assert e[-1, 1] == pytest.approx(pred20, rel=1e-2)
    assert e[-1, 1] > (2.25 / 3.25) ** 5 > 0.15  # only partial convergence: det is in L1
    # the whole trajectory of e2 from the closed-form |det| (not the report's rate)
    ts = t[1] - t[0]
    np.testing.assert_allclose(e[:, 1], _backward_euler_error(t, _abs_det_5_17(t), 5.0, ts),
                               atol=1e-12)
    np.testing.assert_allclose(e, rep.predicted_error([1.0, 1.0]), atol=1e-12)


@pytest.mark.thesis
def test_simulation_5_17_drem_and_gradient(sim_5_17):
    t, runs = sim_5_17
    e, rep = runs["DREM 5"]
    pre = t <= 1.75
    assert np.all(e[pre] == 1.0)  # det Phi = 0 until 1.75: standard DREM does nothing
    assert e[-1, 0] == pytest.approx(np.exp(-5 * _int_det2(20.0)), rel=1e-2)
    assert e[-1, 0] > 0.6  # stalls
    # with Gamma = 200 the same theory gives exp(-200 * 0.0838) ~ 5e-8: it converges, unlike
    # what the text says about Fig. 5.2
    e200, rep200 = runs["DREM 200"]
    assert np.exp(-200 * _int_det2(20.0)) < np.abs(e200[-1]).max() < 1e-6  # 8.7e-8 vs 5.1e-8:
    ts = t[1] - t[0]
    for gain, err in ((5.0, e), (200.0, e200)):  # DREM's rate is Delta^2, closed form
        pred = _backward_euler_error(t, _abs_det_5_17(t) ** 2, gain, ts)
        np.testing.assert_allclose(err, np.stack([pred, pred], axis=1), rtol=1e-6, atol=1e-13)
    np.testing.assert_allclose(e200, rep200.predicted_error([1.0, 1.0]), rtol=1e-9, atol=1e-13)
    # (backward Euler's prod 1/(1 + x) decays a little slower than exp(-sum x) at ts*x = 0.08)
    eg, _ = runs["Grad 5"]
    assert abs(eg[-1, 0]) > 0.2 and 0 < eg[-1, 1] < 0.05  # theta_1 pushed off and stuck
    assert np.all(np.diff(np.linalg.norm(eg, axis=1)) <= 1e-12)
    eg200, _ = runs["Grad 200"]  # a larger gain does not help the gradient (Fig. 5.2)
    assert abs(eg200[-1, 0]) > 0.3 and 0 < eg200[-1, 1] < 0.05


# ------------------------------------------------------------------------ case study 5.3.2


@pytest.mark.thesis
def test_frequency_estimation_noise_free_is_exact():
    out = cases.frequency_case(noise=0.0, gains=(1500.0,))
    w = out["_meta"]["w"]
    k0 = out["_meta"]["k0"]
    for label, v in out.items():
        if label.startswith("_"):
            continue
        np.testing.assert_allclose(v["w"][k0:], np.broadcast_to(w, v["w"][k0:].shape),
                                   rtol=2e-6, err_msg=label)
    # windows of Table 5.1 (ours: round(T/ts); the thesis lists 22 for the first pair)
    assert out["Alg. Neq=2"]["windows"] == [21, 21]
    assert out["Alg. Neq=3"]["windows"] == [22, 22, 22]
    assert out["Alg. Neq=6"]["windows"] == [23] * 6


@pytest.mark.thesis
def test_frequency_estimation_nrms_table_ordering():
    acc = {}
    for seed in range(5):
        out = cases.frequency_case(noise=0.01, seed=seed, gains=(1500.0, 1e-4))
        for k, v in out.items():
            if not k.startswith("_"):
                acc.setdefault(k, []).append([v["nrms"][0][0], v["nrms"][1][0]])
    m = {k: np.mean(v, axis=0) for k, v in acc.items()}
    # Table 5.2: increasing N_eq decreases the error
    assert np.all(m["Alg. Neq=6"] < m["Alg. Neq=3"]) and np.all(m["Alg. Neq=3"] < m["Alg. Neq=2"])
    # with Gamma = 1500 and unit amplitudes ts*Gamma*det^2 >> 1: gDREM is the instantaneous
    # solution, i.e. the algebraic approach with the same two equations
    np.testing.assert_allclose(m["gDREM G=1500"], m["Alg. Neq=2"], rtol=1e-3)
    # in the averaging regime (ts*Gamma*det^2 ~ 1) gDREM beats all algebraic variants
    assert np.all(m["gDREM G=0.0001"] < m["Alg. Neq=6"])


# ------------------------------------------------------------------------ case study 5.3.3


@pytest.mark.thesis
def test_flexible_joint_identification_and_validation():
    # the gradient never settles here (Fig. 5.8); gDREM leaves 2 % of theta_2's initial error
    with pytest.warns(est.NotAdaptedWarning, match=r"^Gradient adapted too little: 'column 0' "
                      r"keeps up to 87.5 %"), \
            pytest.warns(est.NotAdaptedWarning, match=r"^GDREM adapted too little: 'column 1' "
                         r"keeps up to 2.02 %"):
        r = cases.flexible_joint_case()
    assert r["window"] == 24  # thesis: 25 coefficients
    for i in range(2):
        true = r["true"][i]
        ls = r["estimates"]["LS"][i]
        gd = r["estimates"]["gDREM"][i]
        gr = r["estimates"]["gradient"][i]
        np.testing.assert_allclose(ls, true, rtol=0.03)
        np.testing.assert_allclose(gd, true, rtol=0.05)  # gDREM settles near LS and truth
        np.testing.assert_allclose(gd, ls, rtol=0.06)
        assert np.max(np.abs(gr - ls) / np.abs(ls)) > 0.5  # the gradient does not (Fig. 5.8)
    for k in ("phiJ", "phiB"):
        assert r["fits"]["gDREM"][k] > 95.0
        assert r["fits"]["LS"][k] > 95.0
    assert r["fits"]["gradient"]["phiJ"] < 50.0
