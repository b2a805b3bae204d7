"""``orthodiff identify``: the parameters of linear models from a CSV of signals, with Jacobi
differentiators as modulating functions."""

from __future__ import annotations

import argparse
import json
import sys

__all__ = ["ESTIMATOR_CHOICES", "EXIT_NOT_ADAPTED", "add_parser", "cmd_identify"]

#: Exit code when an online estimator did not adapt every parameter: the printed values of
#: those parameters are at or near their initial values, not estimates (a script must not
#: take them).
EXIT_NOT_ADAPTED = 3

#: The values of ``--estimator`` (spelled out so the parser imports no estimation code).
ESTIMATOR_CHOICES = ("ls", "gdrem", "drem", "modified-drem", "gradient", "algebraic")


def cmd_identify(a) -> int:
    """``orthodiff identify``: identify every ``--model``; prints one table per model (or
    JSON).

    Parameters
    ----------
    a : argparse.Namespace
        The parsed options of ``orthodiff identify``.

    Returns
    -------
    int
        The exit code: 0, or :data:`EXIT_NOT_ADAPTED` (3) when an online estimator left
        parameters at or near their initial value (the table marks them, stderr says why).

    Examples
    --------
    >>> import json, os, tempfile, contextlib, io
    >>> import numpy as np
    >>> from orthodiff.cli import build_parser
    >>> t = np.arange(0, 3, 1e-3)
    >>> u = np.sin(3 * t) + np.sin(11 * t)       # x' = -x + u in steady state
    >>> x = ((np.sin(3 * t) - 3 * np.cos(3 * t)) / 10
    ...      + (np.sin(11 * t) - 11 * np.cos(11 * t)) / 122)
    >>> path = os.path.join(tempfile.mkdtemp(), "s.csv")
    >>> np.savetxt(path, np.column_stack([t, x, u]), delimiter=",", header="t,x,u", comments="")
    >>> a = build_parser().parse_args(["identify", path, "--model", "d1(x) = x + u",
    ...                                "--cutoff", "100", "--alpha", "3", "--beta", "3", "--json"])
    >>> out = io.StringIO()
    >>> with contextlib.redirect_stdout(out):
    ...     code = cmd_identify(a)
    >>> est = json.loads(out.getvalue())["models"][0]["parameters"]
    >>> code, [round(v, 3) for v in est.values()]
    (0, [-1.0, 1.0])
    """
    import warnings

    import numpy as np

    from ..estimation import NotAdaptedWarning, identify, parse_model
    from ..families import Jacobi
    from ..io import sampling_period
    from ._common import read_input

    table = read_input(a.input)
    if a.ts is not None:
        ts = a.ts
    elif "t" in table.names or "time" in table.names:
        ts = sampling_period(table.column("t" if "t" in table.names else "time"))
    else:
        raise ValueError(f"{a.input!r} has no time column 't'/'time': give --ts")
    if not a.model:
        raise ValueError("give at least one --model 'lhs = rhs', e.g. 'd1(x) = x + u'")
    signals = {n: table.column(n) for n in table.names if n not in ("t", "time")}
    if a.nan_policy == "raise":
        for m in a.model:
            lhs, cols = parse_model(m)
            for name in sorted({t.signal for t in lhs + [t for c in cols for t in c]}):
                bad = ~np.isfinite(signals[name]) if name in signals else np.zeros(0, bool)
                if bad.any():
                    raise ValueError(
                        f"column {name!r} of {a.input} contains NaN or inf at sample "
                        f"{int(np.argmax(bad))} (counted from 0 at the file's first sample; "
                        f"{int(bad.sum())} of {bad.size} are not finite); clean the data or "
                        "pass --nan-policy omit"
                    )
    d = Jacobi.from_cutoff(a.cutoff, alpha=a.alpha, beta=a.beta, N=0, ts=ts)
    with warnings.catch_warnings():  # said once below, with the command's words
        warnings.simplefilter("ignore", NotAdaptedWarning)
        results = [identify(signals, m, ts, d, estimator=a.estimator, gain=a.gain, p=a.p,
                            nan_policy=a.nan_policy) for m in a.model]
    code = 0
    for m, r in zip(a.model, results):
        if r.not_adapted:
            code = EXIT_NOT_ADAPTED
            print(f"orthodiff: warning: model {m!r}: {r.report.diagnostic(r.names)}; the "
                  f"values printed for {', '.join(r.not_adapted)} are not estimates (at or "
                  f"near their initial values; exit code {EXIT_NOT_ADAPTED}; --estimator ls "
                  "solves over the whole record at once)", file=sys.stderr)
    if a.json:
        print(json.dumps({
            "differentiator": d.params(), "ts": ts,
            "models": [{"model": m, "method": r.estimator, "parameters": dict(zip(r.names,
                        map(float, r.theta))), "residual_rms": r.residual_rms,
                        "not_adapted": list(r.not_adapted)}
                       for m, r in zip(a.model, results)],
        }))
        return code
    print(f"{a.input}: {table.data.shape[0]} samples, ts={ts:g} s; modulating function {d!r}")
    for m, r in zip(a.model, results):
        print(f"model {m}")
        print(r.table())
    return code


def add_parser(sub) -> None:
    """Add ``identify`` to the subparsers ``sub``.

    Examples
    --------
    >>> import argparse
    >>> p = argparse.ArgumentParser()
    >>> add_parser(p.add_subparsers())
    >>> p.parse_args(["identify", "s.csv", "--model", "d1(x) = x"]).estimator
    'ls'
    """
    from ._common import DeprecatedAlias
    from ._help import HelpFormatter

    i = sub.add_parser(
        "identify", help="identify a linear model's parameters from a CSV of signals "
        "(differentiators as modulating functions)", formatter_class=HelpFormatter,
        description="Identify the parameters of each --model (e.g. 'd1(x) = x + u') from a CSV "
        "of sampled signals, with a Jacobi differentiator (N = 0) of cutoff --cutoff as the "
        "modulating function; prints one table per model (or JSON).",
        epilog=f"exit status: 0 estimates printed, 1 error (e.g. regressors that are collinear "
        f"over the whole record), 2 usage error, {EXIT_NOT_ADAPTED} an online estimator left "
        "parameters at or near their initial value (marked in the table; e.g. too small a "
        "--gain)")
    i.add_argument("input", help="CSV with a header naming the signals (and 't' or 'time')")
    i.add_argument("--model", action="append",
                   help="'lhs = rhs', terms dK(name) for the K-th derivative; repeatable, "
                   "at least one is required")
    i.add_argument("--ts", type=float, help="sampling period (default: from the time column)")
    i.add_argument("--cutoff", type=float, default=250.0, help="Jacobi cutoff in rad/s")
    i.add_argument("--alpha", type=float, default=40.0, help="Jacobi alpha (N = 0)")
    i.add_argument("--beta", type=float, default=40.0, help="Jacobi beta")
    i.add_argument("--estimator", default="ls", choices=ESTIMATOR_CHOICES,
                   help="the estimator (orthodiff.estimation.ESTIMATORS)")
    i.add_argument("--method", dest="estimator", action=DeprecatedAlias, new="--estimator",
                   choices=ESTIMATOR_CHOICES, help=argparse.SUPPRESS)
    i.add_argument("--gain", type=float, default=1.0, help="adaptation gain (online methods)")
    i.add_argument("--p", type=float, default=1.0, help="exponent p of gDREM / modified DREM")
    i.add_argument("--nan-policy", default="raise", choices=("raise", "omit"),
                   help="NaN/inf in a signal: raise (default) refuses it, omit leaves out the "
                   "equations whose filter window holds it")
    i.add_argument("--json", action="store_true", help="print the estimates as JSON")
    i.set_defaults(func=cmd_identify)
