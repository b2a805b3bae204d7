"""Thesis Examples 5.9, 5.10, 5.11 and the simulation (5.17): estimation errors over time
against what the integral of |det Phi|^p predicts.

Run: python examples/estimation_drem_examples.py
"""

import numpy as np

from orthodiff import estimation as est
from orthodiff.estimation import cases


def row(label, t, e, times):
    idx = [int(round(x / (t[1] - t[0]))) for x in times]
    return f"{label:<22}" + "".join(f"{np.abs(e[i]).max():>11.3e}" for i in idx)


def main():
    print("Example 5.9: det Phi = -sinc(t+1) (thesis prints sinc(t)); gamma = 1")
    ts = 1e-2
    t = np.arange(0, 200 + ts / 2, ts)
    Y, Phi, _ = cases.example_5_9(t)
    times = (10, 50, 100, 200)
    print(f"{'max |e_i| at t =':<22}" + "".join(f"{x:>11}" for x in times))
    for e in (est.DREM(1.0), est.ModifiedDREM(1.0, p=1)):
        res = e.run(Y, Phi, ts)
        err = 1 - res.theta
        pred = res.report.predicted_error([1, 1], continuous=True)
        print(row(repr(e), t, err, times))
        print(row("  exp(-g int|det|^p)", t, pred, times))

    print("\nExample 5.10: d = 0.5, w = 3 (gains with gamma * closed-form integral = 1)")
    ts = 1e-3
    t = np.arange(0, 20, ts)
    for h in (None, 0.3):
        Y, Phi, theta = cases.example_5_10(t, 0.5, 3.0, h)
        I2 = 3**4 / 0.5 if h is None else 9 * np.sin(0.9) ** 2 * np.exp(0.3) / 0.5
        I1 = 9 / 0.5 if h is None else 3 * abs(np.sin(0.9)) * np.exp(0.15) / 0.5
        for e, I in ((est.DREM(1 / I2), I2), (est.ModifiedDREM(1 / I1, p=1), I1)):
            res = e.run(Y, Phi, ts)
            err = (theta - res.final) / theta
            print(f"  {'derivative' if h is None else 'delay h=0.3':<12} {e.name:<13} "
                  f"int rate {res.report.integral[-1, 0]:9.4f} (closed form {I:9.4f})  "
                  f"e(20)/e(0) = {err[0]:.4f} (exp(-1) = {np.exp(-1):.4f})")

    print("\nExample 5.11: h = 1/2, gDREM gamma = [2, 3], p = 1")
    ts = 1e-3
    t = np.arange(0, 4, ts)
    Y, Phi = cases.example_5_11(t)
    e = 1 - est.GDREM([2.0, 3.0], p=1).run(Y, Phi, ts).theta
    for x in (0.5, 1.0, 2.0, 3.99):
        k = int(round(x / ts))
        print(f"  t = {x:4.2f}: e1 = {e[k, 0]:.5f}, e2 = {e[k, 1]:.5f}")

    print("\nSimulation (5.17): h = 1/2, theta = [1, 1], p = 1; errors e_i = 1 - theta_hat_i")
    ts = 1e-3
    t, y, phi = cases.simulation_5_17(ts, 20.0)
    Y, Phi = est.extend_delay(y, phi, delays=[500])
    times = (1.0, 1.75, 2.5, 5.0, 10.0, 20.0)
    print(f"{'':<18}" + "".join(f"{'t=' + str(x):>15}" for x in times))
    for name, e, args in (
        ("gDREM G=5", est.GDREM(5.0, p=1), (Y, Phi)),
        ("DREM G=5", est.DREM(5.0), (Y, Phi)),
        ("DREM G=200", est.DREM(200.0), (Y, Phi)),
        ("Grad G=5", est.Gradient(5.0), (y, phi)),
        ("Grad G=200", est.Gradient(200.0), (y, phi)),
    ):
        res = e.run(*args, ts)
        err = 1 - res.theta
        cells = "".join(f"{err[int(round(x / ts)), 0]:>7.3f},{err[int(round(x / ts)), 1]:<7.3f}"
                        for x in times)
        print(f"{name:<18}{cells}")
        if e.name in ("GDREM", "DREM"):
            p = res.report.predicted_error([1, 1], continuous=True)[-1]
            print(f"{'':<18}continuous-time prediction at t=20: e = {p[0]:.3e}, {p[1]:.3e}")
    print("gDREM theta_2 limit (t -> inf): (2.25/3.25)^5 =", round((2.25 / 3.25) ** 5, 4),
          "-> det Phi is in L1 after t = 1.75: only partial convergence of theta_2.")


if __name__ == "__main__":
    main()
