"""Identify a linear model from a CSV of sampled signals.

Usage::

    python examples/estimation_from_csv.py data.csv --ts 0.01 \\
        --model "d2(phiJ) = phiJ + d1(phiJ) + d1(phiB) + u" --cutoff 250 --alpha 40 --beta 40

The CSV needs a header row naming the columns used in the model (a column ``t`` is
ignored).  Each right-hand term of the model is one regressor column, i.e. one unknown
parameter; ``dK(name)`` is the K-th derivative of a signal.  All terms are filtered by one
Jacobi differentiator (a modulating function), so no derivative of a measured signal is
ever computed on its own.  Without a file, the script writes a demo CSV from the flexible
joint simulator to a temporary directory and identifies both equations of (5.25).
"""

import argparse
import os
import tempfile

import numpy as np

import orthodiff as od
from orthodiff import estimation as est
from orthodiff.estimation import cases


def read_csv(path):
    data = np.genfromtxt(path, delimiter=",", names=True)
    return {name: np.asarray(data[name], dtype=float) for name in data.dtype.names}


def demo_csv() -> str:
    fj = cases.FlexibleJoint.quanser_like()
    sim = fj.simulate(lambda t: cases.multisine(t, [0.4, 0.9, 1.7, 2.6, 3.9, 5.3, 7.1],
                                                amplitude=3.0, seed=3), 30.0, 0.01)
    meas = cases.FlexibleJoint.measure(sim, seed=1)
    path = os.path.join(tempfile.mkdtemp(), "flexible_joint.csv")
    cols = np.column_stack([meas["t"], meas["u"], meas["phiJ"], meas["phiB"]])
    np.savetxt(path, cols, delimiter=",", header="t,u,phiJ,phiB", comments="", fmt="%.10g")
    return path


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[1])
    ap.add_argument("csv", nargs="?")
    ap.add_argument("--ts", type=float, default=0.01, help="sampling period (s)")
    ap.add_argument("--model", action="append",
                    help="model 'lhs = rhs' (repeat for several equations)")
    ap.add_argument("--cutoff", type=float, default=250.0, help="rad/s")
    ap.add_argument("--alpha", type=float, default=40.0)
    ap.add_argument("--beta", type=float, default=40.0)
    ap.add_argument("--estimator", "--method", dest="estimator", default="ls",
                    choices=est.ESTIMATORS, help="estimator (--method: its former name)")
    ap.add_argument("--gain", type=float, default=1.0)
    args = ap.parse_args(argv)
    path = args.csv or demo_csv()
    models = args.model or ["d2(phiJ) = phiJ + d1(phiJ) + d1(phiB) + u",
                            "d2(phiB) = phiJ + d1(phiJ) + d1(phiB) + u"]
    signals = read_csv(path)
    d = od.Jacobi.from_cutoff(args.cutoff, alpha=args.alpha, beta=args.beta, N=0, ts=args.ts)
    print(f"{path}: {len(next(iter(signals.values())))} samples; {d}")
    for m in models:
        res = est.identify(signals, m, args.ts, d, estimator=args.estimator, gain=args.gain)
        print(res.table())


if __name__ == "__main__":
    main()
