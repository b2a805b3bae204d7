"""Time per `update` of each estimator for n = 2, 4, 8 parameters, and the algebraic
approach (batched SVD over all samples) against a per-sample `numpy.linalg.lstsq` loop on
the same regression.  Run by hand: python benchmarks/bench_estimation.py
"""

import time

import numpy as np

from orthodiff import estimation as est


def regression(n_params, n_samples, seed=0, ts=1e-2):
    rng = np.random.default_rng(seed)
    t = np.arange(n_samples) * ts
    freqs = 1 + 2 * np.arange(n_params) + rng.uniform(0, 0.5, n_params)
    phi = np.sin(np.outer(t, freqs) + rng.uniform(0, 6, n_params))
    theta = rng.normal(size=n_params)
    y = phi @ theta
    Y, Phi = est.extend_delay(y, phi, delays=[7 * j for j in range(1, n_params)])
    return y, phi, Y, Phi


def per_update(make, Yk, Phik, ts, repeat):
    e = make()
    e.reset(n_params=Phik[0].shape[-1])
    t0 = time.perf_counter()
    for k in range(repeat):
        e.update(Yk[k], Phik[k], ts)
    return (time.perf_counter() - t0) / repeat * 1e6


def main():
    ts = 1e-2
    n_samples = 2000
    print(f"time per update (us), {n_samples} samples")
    names = ["Gradient", "DREM", "ModifiedDREM", "GDREM", "AlgebraicLS"]
    print(f"{'n':>3}" + "".join(f"{n:>14}" for n in names))
    for n in (2, 4, 8):
        y, phi, Y, Phi = regression(n, n_samples)
        makers = [lambda: est.Gradient(1.0), lambda: est.DREM(1.0),
                  lambda: est.ModifiedDREM(1.0, p=1), lambda: est.GDREM(1.0, p=1),
                  lambda: est.AlgebraicLS()]
        cells = []
        for name, mk in zip(names, makers):
            if name == "Gradient":
                cells.append(per_update(mk, y, phi, ts, n_samples))
            else:
                cells.append(per_update(mk, Y, Phi, ts, n_samples))
        print(f"{n:>3}" + "".join(f"{c:>14.1f}" for c in cells))

    print("\nrun() over the whole array, time per sample (us)")
    print(f"{'n':>3}" + "".join(f"{n:>14}" for n in names))
    for n in (2, 4, 8):
        y, phi, Y, Phi = regression(n, n_samples)
        cells = []
        for name, e in zip(names, [est.Gradient(1.0), est.DREM(1.0), est.ModifiedDREM(1.0),
                                   est.GDREM(1.0), est.AlgebraicLS()]):
            t0 = time.perf_counter()
            e.run(y, phi, ts) if name == "Gradient" else e.run(Y, Phi, ts)
            cells.append((time.perf_counter() - t0) / n_samples * 1e6)
        print(f"{n:>3}" + "".join(f"{c:>14.1f}" for c in cells))

    print("\nalgebraic approach vs numpy.linalg.lstsq per sample (N_eq = 2 n equations)")
    hdr = f"{'n':>3}{'AlgebraicLS.run us/sample':>28}{'lstsq loop us/sample':>24}"
    print(hdr + f"{'max |diff|':>14}")
    for n in (2, 4, 8):
        rng = np.random.default_rng(n)
        Phi = rng.normal(size=(n_samples, 2 * n, n))
        theta = rng.normal(size=n)
        Y = Phi @ theta + 1e-3 * rng.normal(size=(n_samples, 2 * n))
        t0 = time.perf_counter()
        a = est.AlgebraicLS().run(Y, Phi, ts).theta
        ta = (time.perf_counter() - t0) / n_samples * 1e6
        t0 = time.perf_counter()
        b = np.array([np.linalg.lstsq(Phi[k], Y[k], rcond=None)[0] for k in range(n_samples)])
        tb = (time.perf_counter() - t0) / n_samples * 1e6
        print(f"{n:>3}{ta:>28.2f}{tb:>24.2f}{np.abs(a - b).max():>14.2e}")


if __name__ == "__main__":
    main()
