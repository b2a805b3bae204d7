"""The vectorised batch paths of issue 12 (item 5), before and after, side by side in one run.

Run by hand:  PYTHONPATH=src python benchmarks/bench_fast_paths.py [--quick] [--before REF]

"Before" is the library as it was before the change: a ``git worktree`` of ``REF`` (default
``0ec3fee``, the last commit before the fast paths; any commit or branch works) is checked out
in a temporary directory and the same timing code runs there in a subprocess (its ``src`` on
``PYTHONPATH``); "after" runs in this process.  Both time the same inputs, best of a few
repeats of the process's CPU time (``time.process_time``: on a shared machine the wall
clock mostly measures the other processes; all threads of the process count, so a BLAS
thread that spins is charged).

Rows:

- ``recursive``: the exact integer recursion (``apply_counts`` and ``apply``) of Jacobi
  alpha = beta = 5, N = 0, first derivative, 274 taps (8 accumulators), per 1e6 samples of
  16-bit counts, against the float FIR of the same window (``discretize(...).apply``); and
  ``apply`` of alpha = beta = 1, 2, 3 on the same window (2, 4, 6 accumulators);
- ``svf``: ``StateVariableFilter.apply`` (orders 0..2) of Laguerre designs per 1e6 samples,
  against the IIR of the same order (``to_iir(..., order=2).apply``);
- ``update``: microseconds per ``Estimator.update`` for 2 and 4 parameters.

``run(quick)`` returns the rows as dicts; ``__main__`` prints them as a table.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BEFORE_REF = "0ec3fee"

TIMING = r'''
import json, sys, time, warnings
import numpy as np
import orthodiff as od
from orthodiff import estimation as est

quick = bool(int(sys.argv[1]))
n = 200_000 if quick else 1_000_000
reps = 3 if quick else 5
warnings.simplefilter("ignore")


def best(fn, *a):
    t = np.inf
    for _ in range(reps):
        t0 = time.process_time()
        fn(*a)
        t = min(t, time.process_time() - t0)
    return t


out = {}
rng = np.random.default_rng(1)
d = od.Jacobi(alpha=5, beta=5, N=0, T=274e-4)
rec = d.to_recursive(1e-4, order=1)
fir = d.discretize(1e-4, order=1)
x = rng.integers(-2**15, 2**15, n)
out["recursive apply_counts"] = best(rec.apply_counts, x) * 1e6 / n
out["recursive apply"] = best(rec.apply, x) * 1e6 / n
out["fir 274 taps"] = best(fir.apply, x.astype(float)) * 1e6 / n
for ab in (1, 2, 3):  # fewer accumulators, the same window
    dj = od.Jacobi(alpha=ab, beta=ab, N=0, T=274e-4)
    r = dj.to_recursive(1e-4, order=1)
    out[f"recursive apply a=b={ab} p={r.integrators}"] = best(r.apply, x) * 1e6 / n
    out[f"fir a=b={ab} p={r.integrators}"] = best(dj.discretize(1e-4, order=1).apply,
                                                  x.astype(float)) * 1e6 / n
y = np.cumsum(rng.standard_normal(n)) * 1e-2
for a, N, cells in ((3, 1, 10), (5, 2, 100), (8, 0, 50)):
    lag = od.Laguerre(alpha=a, N=N, T=cells * 1e-3)
    s = lag.state_variable_filter(1e-3, order=2)
    iir = lag.to_iir(1e-3, order=2)
    key = f"alpha={a} N={N} T={cells}ts"
    out["svf " + key] = best(s.apply, y) * 1e6 / n
    out["iir " + key] = best(iir.apply, y) * 1e6 / n
m = 500 if quick else 3000
for p in (2, 4):
    Y = rng.standard_normal((m, p))
    Phi = rng.standard_normal((m, p, p))
    for name, make, rows in (("Gradient", lambda: est.Gradient(2.0), 1),
                             ("DREM", lambda: est.DREM(2.0), p),
                             ("ModifiedDREM", lambda: est.ModifiedDREM(2.0), p),
                             ("GDREM", lambda: est.GDREM(2.0), p),
                             ("AlgebraicLS", lambda: est.AlgebraicLS(), p)):
        e = make()
        e.reset(n_params=p)
        Ys, Ps = (Y[:, 0], Phi[:, 0, :]) if rows == 1 else (Y, Phi)
        def loop():
            for k in range(m):
                e.update(Ys[k], Ps[k], 1e-3)
        out[f"update {name} p={p}"] = best(loop) * 1e6 / m
print(json.dumps(out))
'''


def _time(src: Path, quick: bool) -> dict:
    env = dict(os.environ, PYTHONPATH=str(src))
    res = subprocess.run([sys.executable, "-c", TIMING, str(int(quick))], env=env,
                         capture_output=True, text=True, check=True)
    return json.loads(res.stdout.strip().splitlines()[-1])


def _both(ref: str, quick: bool, rounds: int) -> tuple[dict, dict]:
    """Best per case over ``rounds`` alternating runs of before and after (the load of a
    shared machine changes between runs; alternating spreads it over both)."""
    old: dict = {}
    new: dict = {}
    with tempfile.TemporaryDirectory() as tmp:
        wt = Path(tmp) / "before"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(wt), ref],
                       check=True, capture_output=True)
        try:
            for _ in range(rounds):
                for src, acc in ((wt / "src", old), (ROOT / "src", new)):
                    for k, v in _time(src, quick).items():
                        acc[k] = min(v, acc.get(k, float("inf")))
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(wt)],
                           check=False, capture_output=True)
    return old, new


def run(quick: bool = True, before: str = BEFORE_REF) -> list[dict]:
    """Time the paths before (``git worktree`` of ``before``) and after (this source tree),
    alternating (1 round with ``quick``, 3 without).

    Returns one dict per case: ``case``, ``unit`` (ms per 1e6 samples, or us per update),
    ``before``, ``after``, ``speedup`` = before / after, and for the filters ``peer`` (the
    FIR or IIR of the same design, timed with the new code) and ``after/peer``.
    """
    old, new = _both(before, quick, 1 if quick else 3)
    rows = []
    for case in new:
        if case.startswith(("fir", "iir")):
            continue
        peer = None
        if case.startswith("recursive apply a=b"):
            peer = new["fir" + case[len("recursive apply"):]]
        elif case.startswith("recursive"):
            peer = new["fir 274 taps"]
        elif case.startswith("svf"):
            peer = new["iir" + case[3:]]
        unit = "us/update" if case.startswith("update") else "ms per 1e6 samples"
        scale = 1.0 if case.startswith("update") else 1e3  # us/sample -> ms per 1e6
        row = {"case": case, "unit": unit, "before": old.get(case, float("nan")) * scale,
               "after": new[case] * scale}
        row["speedup"] = row["before"] / row["after"]
        if peer is not None:
            row["peer"] = peer * scale
            row["after/peer"] = row["after"] / row["peer"]
        rows.append(row)
    return rows


def _table(rows: list[dict]) -> str:
    head = f"{'case':34s} {'unit':20s} {'before':>9s} {'after':>9s} {'speedup':>8s} " \
           f"{'peer':>9s} {'after/peer':>10s}"
    lines = [head, "-" * len(head)]
    for r in rows:
        peer = f"{r['peer']:9.2f} {r['after/peer']:10.2f}" if "peer" in r else ""
        lines.append(f"{r['case']:34s} {r['unit']:20s} {r['before']:9.2f} {r['after']:9.2f} "
                     f"{r['speedup']:8.2f} {peer}")
    return "\n".join(lines)


if __name__ == "__main__":
    args = sys.argv[1:]
    ref = args[args.index("--before") + 1] if "--before" in args else BEFORE_REF
    print(f"orthodiff fast batch paths, before = {ref}, after = {ROOT / 'src'}")
    print("peer: the FIR of the same 274-tap window (recursive), the IIR of the same order "
          "(svf)\n")
    print(_table(run(quick="--quick" in args, before=ref)))
