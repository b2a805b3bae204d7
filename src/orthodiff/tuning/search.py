"""The search of :func:`orthodiff.tuning.autotune`: one family's global and local search over
the shape, the polishing of the whole-sample mismatch, the integer-alpha report, the messages of
infeasible problems and the ``kappa="risk"`` scan.

How the problem is solved
-------------------------
The thesis observes (Figs. 3.21, 3.22) that kappa_P decreases monotonically with the scale T
for a fixed shape, and that for Laguerre and Jacobi whole level sets ``kappa_P = kappa`` exist:
(3.30a) has a continuum of exact minimisers.  The parameters therefore split into the *scale*
T and the *shape* s (Jacobi ``(alpha, beta)``, Laguerre ``alpha``, Hermite none):

1. for a shape s, the scale solving ``kappa_P(s, T) = kappa`` is found by
   :meth:`TuningProblem.solve_scale <orthodiff.tuning.problem.TuningProblem.solve_scale>`
   (Jacobi: a whole number of samples; the last mismatch is removed by a one-dimensional solve
   in beta at the end);
2. among the shapes on the level set, the one minimising a secondary objective is chosen:
   the estimation delay (default, the quantity Remark 3.1 cares about) or the white-noise gain
   of the derivative filter, plus the optional group-delay penalty; constraints enter as
   penalties and are verified at the end;
3. the search over s is global and deterministic for a given ``seed``: a scrambled Sobol
   sample of the shape box plus the systematic initial shape, local bounded Nelder-Mead (or
   bounded Brent in one dimension) from the best distinct starts, or scipy's
   ``differential_evolution`` with the seed.  All local solutions found are reported.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import replace

import numpy as np

from .._validation import OrthodiffWarning, check_int, check_order, check_positive, warn
from .front import attach_front
from .measures import (
    KAPPA_RISK_FACTORS,
    _risk_terms,
    check_signal,
    derivative_power,
    kappa_p,
    suggest_kappa,
)
from .options import Constraints, Realization, SearchOptions
from .problem import (
    FAMILIES,
    Candidate,
    TuningProblem,
    check_kappa,
    initial_shape,
    realised_attenuation_db,
    search_error_norm_db,
    shape_bounds,
)
from .progress import Throttle
from .results import AutotuneComparison, AutotuneResult, AutotuneWarning

__all__ = ["tune"]


def tune(y, ts, order=1, family="jacobi", kappa=0.99, N=1, theta="min-delay", center=None,
         constraints: Constraints | None = None, search: SearchOptions | None = None,
         realization: Realization | None = None, progress=None, *, warm=(), kp_cache=None,
         t_start=None):
    """The tuner behind :func:`orthodiff.tuning.autotune`, with the option groups resolved and
    two internal arguments of the ``kappa="risk"`` scan.

    Parameters
    ----------
    y, ts, order, family, kappa, N, theta, center, progress
        As in :func:`orthodiff.tuning.autotune`.
    constraints, search, realization
        The option objects (None: the defaults).
    warm : tuple of shapes
        Extra starting shapes of the multistart search (the previous kappa's shape).
    kp_cache : dict, optional
        kappa_P of whole-sample windows, shared between runs on the same signal with the same
        discretisation options (kappa_P does not depend on kappa).
    t_start : float, optional
        ``time.perf_counter()`` at the user's call (the reported ``seconds`` count from it).

    Returns
    -------
    AutotuneResult or AutotuneComparison

    Examples
    --------
    >>> import orthodiff as od
    >>> s = od.examples.two_sines()
    >>> r = tune(s.y, s.ts, 1, "hermite", 0.99)
    >>> r.family, r.kappa_cost < 1e-5
    ('hermite', True)
    """
    t_start = time.perf_counter() if t_start is None else t_start
    constraints = constraints if constraints is not None else Constraints()
    search = search if search is not None else SearchOptions()
    realization = realization if realization is not None else Realization()
    ts = check_positive("ts", ts)
    fam = str(family).lower()
    if fam not in FAMILIES + ("all",):
        raise ValueError(f"family={family!r} must be one of {FAMILIES + ('all',)}")
    order = check_order(order)
    center_given = center is not None
    center = resolve_center(center, order)
    if isinstance(kappa, str) and kappa == "risk":
        return _tune_by_risk(y, ts, order, fam, N, theta, center, constraints, search,
                             realization, progress, t_start, center_given)
    N = check_int("N", N, 0)
    for w, _ in constraints.disturbances:
        if w >= math.pi / ts:
            raise ValueError(f"disturbance frequency w={w!r} rad/s must lie below the Nyquist "
                             f"frequency pi/ts={math.pi / ts!r}")
    band = constraints.group_delay_band
    if band is not None and band[1] > math.pi / ts:
        raise ValueError(f"group_delay_band={band!r} must satisfy 0 <= w1 < w2 <= "
                         f"pi/ts={math.pi / ts!r}")
    offset = _offset(y) if not center else None
    y = check_signal(y, center)
    if isinstance(kappa, str):
        if kappa != "auto":
            raise ValueError(f"kappa={kappa!r} must be a number in (0, 1], 'auto' or 'risk'")
        kappa = suggest_kappa(y, ts, center=False)
    kappa = check_kappa(kappa)
    min_len = 2 * (order + 2)
    if y.size < min_len:
        raise ValueError(f"y has {y.size} samples, shorter than any admissible window: a filter "
                         f"of order {order} needs at least {order + 2} taps and kappa_P as many "
                         f"valid outputs (>= {min_len} samples)")
    max_window = search.max_window if search.max_window is not None else y.size // 2
    max_window = check_int("max_window", max_window, order + 2)
    if max_window >= y.size:
        raise ValueError(f"max_window={max_window} must be smaller than the {y.size} samples")
    search = replace(search, max_window=max_window)
    integer_alpha = constraints.integer_alpha or realization.kind == "iir"
    if integer_alpha and fam != "laguerre":
        raise ValueError(f"integer_alpha/realization='iir' apply to the Laguerre family "
                         f"(IIR realisation of section 3.2.2), not family={family!r}")
    # one Throttle per user call: the kappa="risk" scan passes its own, so the count and the
    # clock the user's callback sees keep running from candidate to candidate
    prog = progress if isinstance(progress, Throttle) or progress is None else Throttle(progress)
    common = dict(y=y, ts=ts, order=order, kappa=kappa, N=N, theta=theta, center=center,
                  constraints=constraints, progress=prog, kp_cache=kp_cache)
    opts = dict(search=search, realization=realization, integer_alpha=integer_alpha,
                warm=tuple(warm))
    if fam == "all":
        results, errors = {}, {}
        for f in FAMILIES:
            try:
                results[f] = _tune_family(f, bounds=None, t0=time.perf_counter(),
                                          common=common, **opts)
            except ValueError as exc:
                errors[f] = str(exc)
        if not results:
            raise ValueError(_offset_hint("no family admits a solution: " + "; ".join(
                f"{k}: {v}" for k, v in errors.items()), offset, kappa, order))
        _warn_offset(offset, kappa, order, center_given)
        best = min(results.values(), key=lambda r: r.objective)
        return attach_front(AutotuneComparison(results=results, best=best,
                                               seconds=time.perf_counter() - t_start),
                            y, ts, order, N, search, realization)
    try:
        res = _tune_family(fam, bounds=search.bounds, t0=t_start, common=common, **opts)
    except ValueError as exc:
        msg = _offset_hint(str(exc), offset, kappa, order)
        if msg == str(exc):
            raise
        raise ValueError(msg) from None
    _warn_offset(offset, kappa, order, center_given)
    return attach_front(res, y, ts, order, N, search, realization)  # res.front, lazily


def resolve_center(center, order: int) -> bool:
    """``center`` of :func:`orthodiff.tuning.autotune`: None (the default) centres for
    derivatives (order >= 1) and not for smoothing (order 0).

    A constant offset has no derivative: the n-th derivative filter (n >= 1) annihilates it
    exactly, so its tuning should not depend on it, yet the offset's power enters both powers
    of kappa_P (3.29) and passes the order-0 filter unchanged (every kappa below the offset's
    share of the power is unreachable, and the others mean less smoothing of the variation
    than they say).  For order 0 the offset is part of what is estimated and the thesis' raw
    powers are kept.

    Parameters
    ----------
    center : bool or None
    order : int

    Returns
    -------
    bool

    Examples
    --------
    >>> resolve_center(None, 1), resolve_center(None, 0), resolve_center(False, 2)
    (True, False, False)
    """
    if center is None:
        return order >= 1
    if not isinstance(center, (bool, np.bool_)):
        raise TypeError(f"center={center!r} must be True, False or None (None: centre for "
                        "order >= 1)")
    return bool(center)


#: The offset's share of the power above which a tuning on raw powers says so.
OFFSET_SHARE_NOTE = 0.1


def _offset(y):
    """(mean, the mean's share of the power) of the raw signal, or None if not computable."""
    try:
        v = check_signal(y, False)
    except ValueError:
        return None
    m = float(np.mean(v))
    p = float(np.mean(v * v))
    return (m, m * m / p) if p > 0 else None


def _offset_hint(msg, offset, kappa, order) -> str:
    """The message of a failure on raw powers, told what the signal's mean does to kappa_P
    when it holds much of the power: every smoothing filter keeps the mean (its DC gain is
    1), so kappa_P stays above about the mean's share."""
    if offset is None or offset[1] < OFFSET_SHARE_NOTE:
        return msg
    m, share = offset
    fix = ("pass center=True (orthodiff tune: --center) to take the powers about the mean"
           + (" (a constant offset has no derivative)" if order >= 1 else ""))
    if share >= kappa:  # the offset alone explains the failure: say that, not "raise kappa"
        return (f"kappa={kappa:g} cannot be reached on the raw powers (center=False): the "
                f"signal's mean ({m:.6g}) holds {share:.4%} of its power and every smoothing "
                f"filter keeps it, so kappa_P stays above about {share:.6g}; {fix}")
    return (f"{msg}; the signal's mean ({m:.6g}) holds {share:.2%} of its power, which every "
            f"smoothing filter keeps (kappa_P stays above about {share:.4g}): {fix}")


def _warn_offset(offset, kappa, order, center_given) -> None:
    """Order 0 on raw powers by default: say when the mean dominates kappa_P."""
    if center_given or offset is None or offset[1] < 0.5:
        return
    m, share = offset
    warn(f"the signal's mean ({m:.6g}) holds {share:.1%} of its power and passes the smoothing "
         f"filter: kappa={kappa:g} removes {(1 - kappa) / (1 - share):.3g} of the power of the "
         f"variation about the mean, not {1 - kappa:.3g}; pass center=True (orthodiff tune: "
         "--center) to tune on the variation (center=False, --no-center, keeps the thesis' "
         "raw powers and this message away)",
         AutotuneWarning)


#: Effort of the kappa scan of ``kappa="risk"``: every candidate kappa is tuned with these
#: (capped by the caller's) settings, warm-started from the previous candidate's shape; only the
#: candidate of smallest risk is then re-tuned with the full settings.
_RISK_SCAN_EFFORT = dict(n_starts=0, n_local=1, maxiter=10)
#: Effort of the refinement at the kappa of smallest risk (capped by the caller's settings);
#: the search is warm-started from the scan's shape.
_RISK_REFINE_EFFORT = dict(n_local=2, maxiter=40)


def _no_progress(evaluations, seconds) -> None:
    """The callback of a Throttle that only counts."""


def _risk_shape(r) -> tuple:
    locs = r.local_solutions
    return tuple(locs[0]["shape"]) if locs and "shape" in locs[0] else ()


def _tune_by_risk(y, ts, order, family, N, theta, center, constraints, search, realization,
                  progress, t_start, center_given=True):
    """``kappa="risk"``: tune on a grid of kappas, keep the smallest estimated derivative RMSE
    (:func:`~orthodiff.tuning.derivative_rmse`; it ranks like ``derivative_risk``).

    The scan is cheap: each kappa is tuned with :data:`_RISK_SCAN_EFFORT` (few starts, one
    short local solve), the search warm-started from the shape found for the previous (larger)
    kappa, whose level set lies close by; the kappa of smallest risk is then tuned again with
    the caller's full settings (warm-started from its scan shape) and the better of the two
    kept.  Families without a shape parameter (Hermite) need no search, hence no refinement.
    """
    import dataclasses

    y_raw = y
    y = check_signal(y, center)
    # one Throttle for the whole scan: the user's callback sees one rising count, and the
    # count gives each family's evaluations, those of kappas without a solution included
    if not isinstance(progress, Throttle):
        progress = Throttle(progress if progress is not None else _no_progress)
    fam = family
    share = max(1.0 - suggest_kappa(y, ts, center=False), 1e-4)
    kappas = sorted({1.0 - c * share for c in KAPPA_RISK_FACTORS if 1.0 - c * share > 0.0},
                    reverse=True)
    fams = FAMILIES if fam == "all" else (fam,)
    full_starts = search.n_starts if search.n_starts is not None else 8
    cheap = replace(search, n_starts=min(_RISK_SCAN_EFFORT["n_starts"], full_starts),
                    n_local=min(_RISK_SCAN_EFFORT["n_local"], search.n_local),
                    maxiter=min(_RISK_SCAN_EFFORT["maxiter"], search.maxiter))
    refine = replace(search, n_local=min(_RISK_REFINE_EFFORT["n_local"], search.n_local),
                     maxiter=min(_RISK_REFINE_EFFORT["maxiter"], search.maxiter))
    best: dict = {}
    scan: dict = {f: [] for f in fams}
    evals: dict = {f: 0 for f in fams}
    secs: dict = {f: 0.0 for f in fams}  # each family's own time (scan, refinement, risks)
    errors = []
    kp_cache: dict = {}  # kappa_P of (shape, whole-sample window): shared by the candidates
    power = derivative_power(y, ts, order, center=True)  # filter-independent: estimated once

    def one(f, k, warm, effort):
        t0, n0 = time.perf_counter(), progress.count
        try:
            return _one(f, k, warm, effort)
        finally:
            secs[f] += time.perf_counter() - t0
            evals[f] += progress.count - n0

    def _one(f, k, warm, effort):
        with warnings.catch_warnings():
            # the scan's whole-sample mismatches are not the caller's concern; the final
            # result is re-checked below
            warnings.simplefilter("ignore", AutotuneWarning)
            r = tune(y_raw, ts, order=order, family=f, kappa=k, N=N, theta=theta,
                     center=center, constraints=constraints, search=effort,
                     realization=realization, progress=progress, warm=warm,
                     kp_cache=kp_cache)
        risk, noise, _ = _risk_terms(r.filter, y, True)
        # derivative_rmse: sqrt(risk + the derivative's power), at least the noise part
        rmse = math.sqrt(max(risk + power, noise, 0.0))
        return r, (rmse, risk)

    for f in fams:
        warm: tuple = ()
        for k in kappas:
            try:
                r, rk = one(f, k, warm, cheap)
            except ValueError as exc:
                errors.append(f"{f}, kappa={k:.6g}: {exc}")
                continue
            sh = _risk_shape(r)
            warm = (sh,) if sh else ()
            scan[f].append([k, rk[1]])
            if f not in best or rk < best[f][0]:  # the smallest RMSE (ties: risk)
                best[f] = (rk, r, sh)
        if f not in best or not best[f][2]:
            continue  # no solution, or nothing to refine (no shape parameters)
        rk0, r0, sh = best[f]
        try:
            r, rk = one(f, r0.kappa, (sh,), refine)
        except ValueError:  # pragma: no cover - the scan found a feasible point here
            continue
        if rk < rk0:
            best[f] = (rk, r, _risk_shape(r))
            for entry in scan[f]:
                if entry[0] == r0.kappa:
                    entry[1] = rk[1]
    if not best:
        raise ValueError("kappa='risk': no kappa of the scan " + ", ".join(f"{k:.6g}" for k in
                         kappas) + " admits a solution: " + "; ".join(errors))
    out = {f: dataclasses.replace(r, risk=rk[1], rmse=rk[0], seconds=secs[f],
                                  kappa_scan=tuple(tuple(e) for e in scan[f]),
                                  evaluations=evals[f])
           for f, (rk, r, _) in best.items()}
    sec = time.perf_counter() - t_start
    for r in out.values():
        if r.kappa_cost > 1e-6:
            warn(f"{r.family}: kappa_P reaches {r.kappa_p:.7g} instead of {r.kappa:g} (cost "
                 f"(3.30a) {r.kappa_cost:.2e}): the window is a whole number of samples "
                 f"({r.window}) and kappa_P jumps where it grows; the constraints hold",
                 AutotuneWarning)
    _warn_offset(_offset(y_raw) if not center else None, min(kappas), order, center_given)
    if fam != "all":
        # one family: its time is the user's call (the scan's set-up included)
        return dataclasses.replace(out[fam], seconds=sec)
    chosen = min(out.values(), key=lambda r: (r.rmse, r.risk))
    return AutotuneComparison(results=out, best=chosen, seconds=sec)


def _tune_family(fam, *, bounds, t0, common, search, realization, integer_alpha, warm=()):
    order = common["order"]
    box = shape_bounds(fam, order, bounds)
    prob = TuningProblem(family=fam, box=box, search=search, realization=realization, **common)
    strategy, seed, n_starts = search.strategy, search.seed, search.n_starts
    n_local, maxiter, popsize = search.n_local, search.maxiter, search.popsize
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OrthodiffWarning)
        if not box:
            sols = [prob.evaluate(())]
        elif integer_alpha:
            lo, hi = box[0]
            alphas = list(range(math.floor(lo) + 1 if math.floor(lo) + 1 > order - 1 else
                                math.ceil(lo), math.floor(hi) + 1))
            alphas = [a for a in alphas if lo <= a <= hi]
            if not alphas:
                raise ValueError(f"bounds {box[0]!r} contain no integer alpha")
            sols = sorted((prob.evaluate((float(a),)) for a in alphas),
                          key=lambda c: c.objective)
        else:
            sols = _search_shapes(prob, box, strategy, seed, n_starts, n_local, maxiter,
                                  popsize, warm=warm)
    best = sols[0]
    if not best.feasible:
        raise ValueError(_infeasible_message(prob, sols))
    sols = sols[1:]
    # Jacobi: remove the whole-sample mismatch with a one-dimensional solve in the shape
    if fam == "jacobi":
        best = _polish_jacobi(prob, best, box)
    elif fam == "laguerre" and not integer_alpha:
        best = _polish_laguerre(prob, best, box)
    integer_info = None
    if integer_alpha:
        integer_info = _integer_report(prob, best, box, strategy, seed, n_starts, n_local,
                                       maxiter, popsize)
    return _finish(prob, fam, best, sols, t0, strategy, seed, realization, integer_info)


def _search_shapes(prob, box, strategy, seed, n_starts, n_local, maxiter, popsize, warm=()):
    from scipy import optimize

    dim = len(box)
    lo = np.array([b[0] for b in box])
    hi = np.array([b[1] for b in box])
    best_feasible = [math.inf]

    def f(x):
        x = np.clip(np.asarray(x, dtype=float), lo, hi)
        c = prob.evaluate(tuple(x), lazy_best=best_feasible[0])
        if c.feasible:
            best_feasible[0] = min(best_feasible[0], c.objective)
        return c.objective

    starts = [np.array(initial_shape(prob.family, prob.order, box))]
    starts += [np.clip(np.asarray(w, dtype=float), lo, hi) for w in warm if len(w) == dim]
    if strategy == "multistart":
        m = n_starts if n_starts is not None else (8 if dim == 2 else 6)
        if m > 0:
            from scipy.stats import qmc  # imported only when needed (about 1 s cold)

            sob = qmc.Sobol(dim, scramble=True, seed=seed)
            pts = sob.random(max(1, 1 << max(0, math.ceil(math.log2(m)))))[:m]
            starts += list(qmc.scale(pts, lo, hi))
        vals = [f(s) for s in starts]
        order_idx = np.argsort(vals, kind="stable")
    else:
        res = optimize.differential_evolution(
            f, list(zip(lo, hi)), seed=seed, maxiter=maxiter, popsize=popsize, polish=False,
            init="sobol", tol=1e-3, x0=starts[0], updating="immediate")
        pop = [res.x] + [p for p in getattr(res, "population", [])]
        starts = [np.asarray(p) for p in pop]
        vals = [f(s) for s in starts]
        order_idx = np.argsort(vals, kind="stable")
    chosen = []
    span = hi - lo
    for i in order_idx:
        s = starts[i]
        if all(np.max(np.abs(s - c) / span) > 0.15 for c in chosen):
            chosen.append(s)
        if len(chosen) >= n_local:
            break
    locs = []
    for s in chosen:
        if dim == 1:
            a, b = max(lo[0], s[0] - 0.35 * span[0]), min(hi[0], s[0] + 0.35 * span[0])
            r = optimize.minimize_scalar(lambda v: f([v]), bounds=(a, b), method="bounded",
                                         options={"xatol": 1e-3, "maxiter": maxiter})
            x = np.array([r.x])
            # the bounded search never tries its end points: the best start may be better
            if f(s) < f(x):
                x = s
        else:
            r = optimize.minimize(f, s, method="Nelder-Mead", bounds=list(zip(lo, hi)),
                                  options={"maxfev": maxiter, "xatol": 1e-3, "fatol": 1e-7,
                                           "initial_simplex": _simplex(s, lo, hi)})
            x = r.x if r.fun <= f(s) else s
        c = prob.evaluate(tuple(np.clip(x, lo, hi)))
        if math.isnan(c.error_norm_db) and c.design is not None:
            prob.fill(c, c.design.T, c.kappa_p)
        locs.append(c)
    # distinct local solutions, best first
    locs.sort(key=lambda c: c.objective)
    out = []
    for c in locs:
        if all(max(abs(a - b) / s for a, b, s in zip(c.shape, o.shape, span)) > 1e-3
               for o in out):
            out.append(c)
    return out


def _simplex(s, lo, hi):
    dim = len(s)
    step = 0.15 * (hi - lo)
    pts = [np.array(s, dtype=float)]
    for i in range(dim):
        p = np.array(s, dtype=float)
        p[i] = p[i] + step[i] if p[i] + step[i] <= hi[i] else p[i] - step[i]
        pts.append(p)
    return np.array(pts)


def _polish_jacobi(prob, best, box):
    """At a fixed whole-sample window, move beta (then alpha) so that kappa_P = kappa."""
    from scipy import optimize

    if best.kappa_cost < 1e-9:
        return best
    a, b = best.shape
    L = round(best.design.T / prob.ts)
    T = L * prob.ts
    tried = []
    for idx in (1, 0):
        lo, hi = box[idx]
        cur = best.shape[idx]

        def g(v, idx=idx):
            shape = (v, b) if idx == 0 else (a, v)
            return prob.kappa_of(prob.fir(shape, T, 0)) - prob.kappa

        g0 = g(cur)
        # kappa_P grows with beta (weight moves to recent samples) and falls with alpha;
        # search for a sign change on either side
        for direction in (1, -1):
            step = 0.02 * (hi - lo)
            x0, gx0 = cur, g0
            for _ in range(12):
                x1 = min(max(x0 + direction * step, lo), hi)
                if x1 == x0:
                    break
                gx1 = g(x1)
                if gx0 * gx1 <= 0:
                    v = optimize.brentq(g, min(x0, x1), max(x0, x1), xtol=1e-12, rtol=1e-12)
                    shape = (v, b) if idx == 0 else (a, v)
                    cand = Candidate(shape=tuple(shape))
                    f0 = prob.fir(shape, T, 0)
                    prob.fill(cand, T, prob.kappa_of(f0))
                    if cand.feasible:
                        tried.append(cand)
                    break
                x0, gx0 = x1, gx1
                step *= 1.5
        if tried:
            break
    if not tried:
        return best
    return min(tried, key=lambda c: (c.kappa_cost > 1e-6, c.objective))


def _polish_laguerre(prob, best, box):
    """The window of an infinite kernel is a whole number of samples, so kappa_P(T) jumps
    (by about the truncated mass) where the window grows; if the root fell on a jump, a tiny
    change of alpha moves the jump away from the crossing."""
    if best.kappa_cost < 1e-9:
        return best
    lo, hi = box[0]
    a = best.shape[0]
    for rel in (1e-4, 3e-4, 1e-3, 3e-3, 1e-2):
        for sgn in (1, -1):
            v = min(max(a * (1 + sgn * rel), lo), hi)
            c = prob.evaluate((v,))
            if c.design is not None and math.isnan(c.error_norm_db):
                prob.fill(c, c.design.T, c.kappa_p)
            if c.feasible and c.kappa_cost < 1e-9:
                return c
    return best


def _integer_report(prob, best, box, strategy, seed, n_starts, n_local, maxiter, popsize):
    from ..families import Laguerre

    cont = _search_shapes(prob, box, strategy, seed, n_starts, n_local, maxiter,
                          popsize)[0]
    info = {"integer_optimum": best.summary(prob.ts), "continuous_optimum": cont.summary(prob.ts)}
    if cont.design is not None:
        ar = float(round(cont.shape[0]))
        if ar <= prob.order - 1:
            ar += 1.0
        d = Laguerre.from_cutoff(cont.design.cutoff, alpha=ar, N=prob.N, theta=prob.theta)
        c = Candidate(shape=(ar,))
        f0 = prob.fir((ar,), d.T, 0)
        prob.fill(c, d.T, prob.kappa_of(f0))
        info["closest_integer_same_cutoff"] = c.summary(prob.ts)
    return info


def _infeasible_message(prob, sols) -> str:
    kinds = [c.reason for c in sols]
    if kinds and all(k == "long" for k in kinds):
        return (f"kappa={prob.kappa:g} is not reached by any admissible filter: it needs a window "
                f"longer than max_window={prob.max_window} samples (the signal has {prob.n}); "
                "raise kappa or record a longer signal")
    if kinds and all(k == "short" for k in kinds):
        return (f"kappa={prob.kappa:g} is so close to 1 that even a {prob.min_window}-sample "
                "window attenuates more; lower kappa")
    feas = [c for c in sols if c.design is not None]
    if not feas:
        return f"no admissible design found for family={prob.family!r}: {sols[0].reason}"
    c = min(feas, key=lambda c: c.objective)
    v = c.violations
    bounds = {"j_max": ("j_max", prob.j_max, "dB", c.error_norm_db),
              "kn_max": ("kn_max", prob.kn_max, "dB", c.nyquist_db),
              "max_delay": ("max_delay", prob.max_delay, "s", c.delay),
              "max_window": ("max_window", prob.max_window, "samples", c.window)}
    parts = []
    if "max_delay" in v:
        reach = _smallest_admissible_delay(prob)
        bounds["max_delay"] = ("max_delay", prob.max_delay, "s", reach)
    for k in v:
        if k == "max_delay" and bounds[k][3] is None:
            parts.append(f"max_delay={prob.max_delay!r} s ({prob.max_delay / prob.ts:.3g} "
                         "samples), or j_max/kn_max: no evaluated design meets both")
        elif k == "max_delay":
            name, b, unit, val = bounds[k]
            parts.append(f"max_delay={b!r} s ({b / prob.ts:.3g} samples): the smallest delay of "
                         f"an admissible filter found is {val:.4g} s ({val / prob.ts:.4g} "
                         "samples)")
        elif k in bounds:
            name, b, unit, val = bounds[k]
            parts.append(f"{name}={b!r} {unit} (best reached {val:.4g} {unit})")
        else:
            parts.append(f"{k} (exceeded by {v[k]:.3g} dB)")
    if prob.n <= 2 * c.window and "j_max" in v:
        parts.append(f"the signal of {prob.n} samples may be shorter than any admissible window")
    return (f"no {prob.family} differentiator with kappa_P={prob.kappa:g} satisfies the "
            f"constraints; relax " + ", ".join(parts))


def _smallest_admissible_delay(prob):
    """Smallest delay among evaluated designs that break only the delay bound."""
    pool = [c for c in prob.cache.values() if c.design is not None
            and set(c.violations) <= {"max_delay"}]
    pool.sort(key=lambda c: c.delay)
    for c in pool:
        if math.isnan(c.error_norm_db):
            c.error_norm_db = search_error_norm_db(prob.fir(c.shape, c.design.T, prob.order))
        if c.error_norm_db <= prob.j_max:
            return c.delay
    return None


def _finish(prob, fam, best, sols, t0, strategy, seed, realization, integer_info):
    ts, order = prob.ts, prob.order
    d = prob.make(best.shape, best.design.T)  # Hermite: the unshifted mu
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OrthodiffWarning)
        fir_n = d.discretize(ts, order, prob.method, tol=prob.tol, normalize=prob.normalize)
        fir_0 = d.discretize(ts, 0, prob.method, tol=prob.tol, normalize=prob.normalize)
    realised = fir_n.differentiator
    kp = kappa_p(fir_0, prob.y)
    filt = fir_n
    if realization.kind == "iir":
        filt = realised.to_iir(ts, order, method=realization.iir_method)
    from ..discrete.analysis import error_norm
    from ..spectra import attenuation

    # error_norm's refinement targets a relative accuracy that round-off denies far below
    # -200 dB; a J far below the bound is reported from the capped rule (within ~1e-3 of J)
    J = search_error_norm_db(fir_n)
    if J > prob.j_max - 20.0:
        J = float(error_norm(fir_n, db=True))
    # (3.30c) of the filter returned (its aliasing), beside the continuous design's value
    kN = realised_attenuation_db(filt, math.pi / ts, realised.cutoff)
    cons = {
        "j_max": {"value": J, "bound": prob.j_max, "ok": J <= prob.j_max},
        "kn_max": {"value": kN, "bound": prob.kn_max, "ok": kN <= prob.kn_max,
                   "continuous": float(attenuation(realised, math.pi / ts, order, db=True))},
    }
    if prob.max_delay is not None:
        cons["max_delay"] = {"value": filt.delay, "bound": prob.max_delay,
                             "ok": filt.delay <= prob.max_delay * (1 + 1e-12)}
    for (w, amax) in prob.disturbances:
        a = float(attenuation(realised, w, order, db=True))
        cons[f"disturbance@{w:g}"] = {"value": a, "bound": amax, "ok": a <= amax}
    if realization.kind == "iir":
        cons["iir_error_norm_db"] = {"value": float(filt.error_norm()), "bound": None, "ok": True}
    locs = [best.summary(ts)] + [c.summary(ts) for c in sols if c.shape != best.shape]
    for c in locs[1:]:
        if "delay" in c and "delay" in locs[0]:
            c["delay_vs_chosen_samples"] = (c["delay"] - locs[0]["delay"]) / ts
        c["objective_vs_chosen"] = c["objective"] - locs[0]["objective"]
    cost = abs(kp - prob.kappa) / prob.kappa
    if cost > 1e-6:
        warn(f"kappa_P reaches {kp:.7g} instead of {prob.kappa:g} (cost (3.30a) {cost:.2e}): "
             f"the window is a whole number of samples ({getattr(fir_n, 'window', '?')}) and "
             "kappa_P jumps where it grows; the constraints hold", AutotuneWarning)
    return AutotuneResult(
        family=fam, order=order, kappa=prob.kappa, kappa_p=kp,
        kappa_cost=cost, differentiator=realised, filter=filt,
        error_norm_db=J, nyquist_attenuation_db=kN, delay=filt.delay,
        delay_samples=filt.delay / ts, window=getattr(filt, "window", None),
        cutoff=realised.cutoff, evaluations=prob.evaluations,
        seconds=time.perf_counter() - t0, local_solutions=tuple(locs), constraints=cons,
        objective=best.objective, prefer=prob.prefer, strategy=strategy, seed=seed,
        integer=integer_info, fir_filter=fir_n, ts=ts, centered=bool(prob.center),
    )
