"""Case study 5.3.3: identification of a rotary flexible joint (5.23) from simulated,
noisy 100 Hz measurements (4096-count encoders, 0.02 V voltage noise), with one Jacobi
differentiator (N = 0, alpha = beta = 40, cutoff 250 rad/s), delay extension (20 samples),
gDREM (p = 1, Gamma = diag(1, 0.2, 1, 1)), the gradient estimator with the gains (5.26)
and offline least squares; validation on a second input (Fig. 5.9).

Run: python examples/estimation_flexible_joint.py
"""


from orthodiff.estimation import cases


def main():
    r = cases.flexible_joint_case()
    fj = r["joint"]
    print(f"simulated joint: {fj}")
    print(f"differentiator window: {r['window']} taps (thesis: 25 coefficients)")
    names = ["phiJ", "d1(phiJ)", "d1(phiB)", "u"]
    for i, lhs in enumerate(("d2(phiJ)", "d2(phiB)")):
        print(f"\n{lhs} = theta_{i + 1}^T [phiJ, d1(phiJ), d1(phiB), u]")
        print(f"{'':<10}{'true':>12}{'LS':>12}{'gDREM':>12}{'gradient':>12}")
        for j, n in enumerate(names):
            vals = [r["true"][i][j]]
            vals += [r["estimates"][k][i][j] for k in ("LS", "gDREM", "gradient")]
            print(f"{n:<10}" + "".join(f"{v:>12.4g}" for v in vals))
    print("\nvalidation fit (%) = 100 (1 - |y - y_sim| / |y - mean y|) on a second input")
    for k, v in r["fits"].items():
        print(f"  {k:<9} phiJ {v['phiJ']:7.2f}   phiB {v['phiB']:7.2f}")


if __name__ == "__main__":
    main()
