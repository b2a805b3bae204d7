"""Case study 5.3.2: frequency estimation of two sines (20 pi and 80 pi rad/s) sampled
every 5 ms, with Jacobi differentiators (N = 0, cutoff 500 rad/s, (alpha, beta) of Table
5.1), gDREM (p = 2) and the algebraic approach; a Table 5.2-like NRMS table.

The lab signal of the thesis is not available: we synthesize a0 = 1 V, a1 = 0.5 V and white
noise of 0.01 V (five seeds averaged).  Run: python examples/estimation_frequency.py
"""

import numpy as np

import orthodiff as od
from orthodiff.estimation import cases

TS = 5e-3


def table_5_1():
    print("Table 5.1 (realized): window in samples, delay in samples")
    for neq, ab in cases.TABLE_5_1.items():
        for a, b in ab:
            d = od.Jacobi.from_cutoff(500.0, alpha=a, beta=b, N=0, ts=TS)
            f = d.discretize(TS, order=4)
            print(f"  Neq={neq}  g^({a},{b})  window {f.window:3d}  delay "
                  f"{f.delay_samples:6.3f}  error norm {f.error_norm():8.3f} dB")


def main():
    table_5_1()
    gains = (1500.0, 1e-3, 1e-4)
    acc: dict = {}
    for seed in range(5):
        out = cases.frequency_case(noise=0.01, seed=seed, gains=gains)
        for k, v in out.items():
            if not k.startswith("_"):
                acc.setdefault(k, []).append([v["nrms"][i][j] for i in range(2) for j in range(2)])
    labels = list(acc)
    print("\nNRMS errors from t = 0.15 s (mean of 5 noise seeds)")
    print(f"{'':<26}" + "".join(f"{k:>15}" for k in labels))
    m = {k: np.mean(v, axis=0) for k, v in acc.items()}
    print(f"{'w1 rms/w (dimensionless)':<26}" + "".join(f"{m[k][0]:>15.4f}" for k in labels))
    print(f"{'w2 rms/w (dimensionless)':<26}" + "".join(f"{m[k][2]:>15.4f}" for k in labels))
    print(f"{'w1 (5.22) as printed':<26}" + "".join(f"{m[k][1]:>15.3f}" for k in labels))
    print(f"{'w2 (5.22) as printed':<26}" + "".join(f"{m[k][3]:>15.3f}" for k in labels))
    print("thesis Table 5.2 (lab data): gDREM 0.0170/0.0282, Alg2 0.214/0.444, "
          "Alg3 0.129/0.154, Alg6 0.097/0.062")
    print("Gamma = 1500 (the thesis' value) gives ts*Gamma*det^2 >> 1 for unit amplitudes: gDREM "
          "then equals the\ninstantaneous solution (Alg. Neq=2). The smaller gains are ours, "
          "chosen for ts*Gamma*det^2 ~ 1.")


if __name__ == "__main__":
    main()
