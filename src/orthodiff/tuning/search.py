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
    SignalSpectrum,
    _risk_terms,
    check_signal,
    derivative_power,
    derivative_rmse_interval,
    kappa_p,
    suggest_kappa,
    use_spectrum,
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
from .results import (
    AutotuneComparison,
    AutotuneResult,
    AutotuneWarning,
    RelaxedConstraintWarning,
    relaxation_db,
)

__all__ = ["tune"]


def tune(y, ts, order=1, family="jacobi", kappa=0.99, N=1, theta="min-delay", center=None,
         constraints: Constraints | None = None, search: SearchOptions | None = None,
         realization: Realization | None = None, progress=None, *, warm=(), kp_cache=None,
         t_start=None, strict=False, spectrum=None, deferred=False):
    """The tuner behind :func:`orthodiff.tuning.autotune`, with the option groups resolved and
    the internal arguments of the ``kappa="risk"`` scan.

    Parameters
    ----------
    y, ts, order, family, kappa, N, theta, center, progress, strict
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
    spectrum : SignalSpectrum, optional
        The spectral quantities of the checked signal, shared between runs on it (the
        ``kappa="risk"`` scan computes them once).
    deferred : bool
        True: leave the results' ``rmse`` and ``rmse_interval`` NaN and, on the spectral path,
        kappa_P unchecked by convolution (the scan finishes the results it keeps).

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
        res = _tune_by_risk(y, ts, order, fam, N, theta, center, constraints, search,
                            realization, progress, t_start, center_given, strict)
        _warn_relaxed(res, _offset(y) if not center else None, order)
        return res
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
    if spectrum is None or spectrum.n != y.size:
        spectrum = SignalSpectrum(y, ts)  # once per call: shared by every family's problems
    common = dict(y=y, ts=ts, order=order, kappa=kappa, N=N, theta=theta, center=center,
                  constraints=constraints, progress=prog, kp_cache=kp_cache,
                  spectrum=spectrum, deferred=deferred)
    opts = dict(search=search, realization=realization, integer_alpha=integer_alpha,
                warm=tuple(warm), strict=strict)
    # a number and "auto" alike: where the level set misses the bounds, the least relaxation
    # of relaxing the bounds at kappa and moving kappa to the nearest one that meets them
    one = _tune_auto
    if fam == "all":
        results, errors = {}, {}
        for f in FAMILIES:
            try:
                results[f] = one(f, bounds=None, t0=time.perf_counter(), common=common, **opts)
            except ValueError as exc:
                errors[f] = str(exc)
        if not results:
            raise ValueError(_offset_hint("no family admits a solution: " + "; ".join(
                f"{k}: {v}" for k, v in errors.items()), offset, kappa, order))
        _warn_offset(offset, kappa, order, center_given)
        best = min(results.values(), key=lambda r: (r.relaxation_db > 0, r.relaxation_db,
                                                    r.objective))
        res = AutotuneComparison(results=results, best=best,
                                 seconds=time.perf_counter() - t_start)
        _warn_relaxed(res, offset, order)
        return attach_front(res, y, ts, order, N, search, realization)  # res.front, lazily
    try:
        res = one(fam, bounds=search.bounds, t0=t_start, common=common, **opts)
    except ValueError as exc:
        msg = _offset_hint(str(exc), offset, kappa, order)
        if msg == str(exc):
            raise
        raise ValueError(msg) from None
    _warn_offset(offset, kappa, order, center_given)
    _warn_relaxed(res, offset, order)
    return attach_front(res, y, ts, order, N, search, realization)  # res.front, lazily


def _warn_relaxed(res, offset, order) -> None:
    """One :class:`RelaxedConstraintWarning` per user call naming every relaxed bound."""
    results = list(res.results.values()) if isinstance(res, AutotuneComparison) else [res]
    chosen = res.best if isinstance(res, AutotuneComparison) else res
    if not chosen.relaxed:
        return
    parts = []
    for name, e in chosen.relaxed.items():
        unit = f" {e['unit']}" if e.get("unit") else ""
        parts.append(f"{name} {e['requested']:.6g}{unit} -> {e['reached']:.6g}{unit}")
    msg = (f"no {chosen.family} differentiator meets every constraint of (3.30): returned the "
           f"design of the least relaxation ({relaxation_db(chosen.relaxed):.3g} dB in all): "
           + "; ".join(parts) + ".  The result's 'relaxed' says so and its 'feasible' is "
           "False; pass strict=True to get a ValueError instead")
    if len(results) > 1:
        msg = "family='all': every family needed a relaxation; " + msg
    kappa = chosen.relaxed.get("kappa", {}).get("requested", chosen.kappa)
    hint = _offset_hint(msg, offset, kappa, order)
    # the hint extends the message, or (the offset alone explains it) stands on its own
    msg = hint if hint.startswith(msg) else msg + ". " + hint
    warn(msg, RelaxedConstraintWarning)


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
                  progress, t_start, center_given=True, strict=False):
    """``kappa="risk"``: tune on a grid of kappas, keep the smallest estimated derivative RMSE
    (:func:`~orthodiff.tuning.derivative_rmse`; it ranks like ``derivative_risk``).

    The scan is cheap: each kappa is tuned with :data:`_RISK_SCAN_EFFORT` (few starts, one
    short local solve), the search warm-started from the shape found for the previous (larger)
    kappa, whose level set lies close by; the kappa of smallest risk is then tuned again with
    the caller's full settings (warm-started from its scan shape) and the better of the two
    kept.  Families without a shape parameter (Hermite) need no search, hence no refinement.

    Where no kappa of the scan meets the constraints for a family, the scan goes on (kappa is
    the tuner's choice here, so this relaxes nothing): downwards, ``c`` doubling up to
    :data:`_RISK_EXTEND_STEPS` times (longer windows: J and the Nyquist attenuation improve),
    then upwards (shorter windows: for ``max_delay``), until a kappa meets them (a probe of a
    few shapes decides whether a kappa is worth its cheap search); two factors beyond the
    first success (times 1.4 and 2) are added, and the shape found is carried back towards
    the scan in steps of sqrt 2 while it still meets the bounds, so the RMSE chooses among
    several kappas, the nearest to the scan included.  Only if no
    kappa meets the constraints (and ``strict`` is False) is the least relaxation over the
    first scan returned.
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
    # the record's spectra, once for the whole scan (kappa_P of long records, the risks)
    spectrum = SignalSpectrum(y, ts)
    spectral = use_spectrum(y.size)
    integer_alpha = constraints.integer_alpha or realization.kind == "iir"
    probe_common = dict(y=y, ts=ts, order=order, N=N, theta=theta, center=center,
                        constraints=constraints, progress=progress, kp_cache=kp_cache,
                        spectrum=spectrum)

    def probe(f, k, shapes=()):
        t0, n0 = time.perf_counter(), progress.count
        try:
            return _probe(f, k, shapes, probe_common, search, realization,
                          search.bounds if fam != "all" else None)
        except ValueError:
            return None
        finally:
            secs[f] += time.perf_counter() - t0
            evals[f] += progress.count - n0

    def one(f, k, warm, effort, strict_one=True, deferred=None):
        t0, n0 = time.perf_counter(), progress.count
        try:
            return _one(f, k, warm, effort, strict_one, deferred)
        finally:
            secs[f] += time.perf_counter() - t0
            evals[f] += progress.count - n0

    def _one(f, k, warm, effort, strict_one=True, deferred=None):
        with warnings.catch_warnings():
            # the scan's whole-sample mismatches are not the caller's concern; the final
            # result is re-checked below
            warnings.simplefilter("ignore", AutotuneWarning)
            r = tune(y_raw, ts, order=order, family=f, kappa=k, N=N, theta=theta,
                     center=center, constraints=constraints, search=effort,
                     realization=realization, progress=progress, warm=warm,
                     kp_cache=kp_cache, strict=strict_one, spectrum=spectrum,
                     deferred=True if deferred is None else deferred)
        if spectral:  # the same estimate from the cached periodogram, O(window) per filter
            risk, noise = spectrum.risk_terms(r.filter)
        else:
            risk, noise, _ = _risk_terms(r.filter, y, True)
        # derivative_rmse: sqrt(risk + the derivative's power), at least the noise part
        rmse = math.sqrt(max(risk + power, noise, 0.0))
        # the least relaxation first (0 for every design meeting the constraints)
        return r, (r.relaxation_db, rmse, risk)

    def scan_one(f, k, warm):
        try:
            r, rk = one(f, k, warm, cheap)
        except ValueError as exc:
            errors.append(f"{f}, kappa={k:.6g}: {exc}")
            return None, warm, str(exc)
        sh = _risk_shape(r)
        scan[f].append([k, rk[2]])
        if f not in best or rk < best[f][0]:  # the smallest RMSE (ties: risk)
            best[f] = (rk, r, sh)
        return r, ((sh,) if sh else ()), ""

    for f in fams:
        warm: tuple = ()
        for k in kappas:
            _, warm, _ = scan_one(f, k, warm)
        if f not in best:
            _extend_scan(f, share, scan_one, None if integer_alpha else probe)
        if f not in best and not strict:
            # nothing meets the constraints at any kappa: the least relaxation of the scan
            warm = ()
            for k in kappas:
                try:
                    r, rk = one(f, k, warm, cheap, strict_one=False)
                except ValueError as exc:
                    errors.append(f"{f}, kappa={k:.6g} (relaxed): {exc}")
                    continue
                sh = _risk_shape(r)
                warm = (sh,) if sh else ()
                scan[f].append([k, rk[2]])
                if f not in best or rk < best[f][0]:
                    best[f] = (rk, r, sh)
        if f not in best or not best[f][2]:
            continue  # no solution, or nothing to refine (no shape parameters)
        rk0, r0, sh = best[f]
        try:
            r, rk = one(f, r0.kappa, (sh,), refine, strict_one=not r0.relaxed)
        except ValueError:  # pragma: no cover - the scan found a feasible point here
            continue
        if rk < rk0:
            best[f] = (rk, r, _risk_shape(r))
            for entry in scan[f]:
                if entry[0] == r0.kappa:
                    entry[1] = rk[2]
    if not best:
        raise ValueError("kappa='risk': no kappa of the scan " + ", ".join(f"{k:.6g}" for k in
                         kappas) + " admits a solution: " + "; ".join(errors))
    for f, (rk, r, sh) in list(best.items()):  # finish the kept results (the scan deferred)
        t0 = time.perf_counter()
        if spectral:
            # kappa_P by convolution (the time-domain (3.29)); where it differs from the
            # spectral value, this kappa is tuned again with the whole finish
            f0 = r.differentiator.discretize(ts, 0, realization.method, tol=realization.tol,
                                             normalize=realization.normalize)
            kp = kappa_p(f0, y)
            if abs(kp - r.kappa_p) > EXACT_AGREEMENT * r.kappa:
                r2, rk2 = one(f, r.kappa, (sh,) if sh else (), refine,
                              strict_one=not r.relaxed, deferred=False)
                r, rk = r2, rk2
                for entry in scan[f]:
                    if entry[0] == r.kappa:
                        entry[1] = rk[2]
            else:
                r = dataclasses.replace(r, kappa_p=kp, kappa_cost=abs(kp - r.kappa) / r.kappa)
        est = spectrum.rmse_interval(r.filter) if spectral else derivative_rmse_interval(
            r.filter, y)
        best[f] = (rk, dataclasses.replace(r, rmse=est.rmse, rmse_interval=(est.low, est.high)),
                   sh)
        secs[f] += time.perf_counter() - t0
    out = {f: dataclasses.replace(r, risk=rk[2], seconds=secs[f],
                                  kappa_scan=tuple(sorted((tuple(e) for e in scan[f]),
                                                          reverse=True)),
                                  evaluations=evals[f])
           for f, (rk, r, _) in best.items()}
    sec = time.perf_counter() - t_start
    for r in out.values():
        if r.kappa_cost > 1e-6:
            warn(f"{r.family}: kappa_P reaches {r.kappa_p:.7g} instead of {r.kappa:g} (cost "
                 f"(3.30a) {r.kappa_cost:.2e}): the window is a whole number of samples "
                 f"({r.window}) and kappa_P jumps where it grows; "
                 + ("the constraints hold" if not r.relaxed else "see its 'relaxed'"),
                 AutotuneWarning)
    _warn_offset(_offset(y_raw) if not center else None, min(kappas), order, center_given)
    if fam != "all":
        # one family: its time is the user's call (the scan's set-up included)
        return dataclasses.replace(out[fam], seconds=sec)
    chosen = min(out.values(), key=lambda r: (r.relaxation_db > 0, r.relaxation_db, r.rmse,
                                              r.risk))
    return AutotuneComparison(results=out, best=chosen, seconds=sec)


#: How often ``kappa="risk"`` doubles the factor c beyond its scan (then halves it below 1)
#: looking for a kappa whose level set meets the constraints.
_RISK_EXTEND_STEPS = 12


def _extend_scan(f, share, scan_one, probe=None) -> None:
    """The scan of ``kappa="risk"`` beyond :data:`KAPPA_RISK_FACTORS` for family ``f`` (see
    :func:`_tune_by_risk`); ``scan_one(f, kappa, warm)`` tunes one kappa and records it,
    ``probe(f, kappa)`` (optional) says cheaply whether a kappa is worth tuning."""
    for direction, c_start in ((2.0, KAPPA_RISK_FACTORS[-1]), (0.5, KAPPA_RISK_FACTORS[0])):
        c, warm = c_start, ()
        for _ in range(_RISK_EXTEND_STEPS):
            c *= direction
            k = 1.0 - c * share
            if not 0.0 < k < 1.0:
                break
            if probe is not None and probe(f, k) is None:
                continue
            r, warm, err = scan_one(f, k, warm)
            if r is not None:
                up = 1.0 if direction > 1 else -1.0
                for m in (c * 1.4 ** up, c * 2.0 ** up):
                    k = 1.0 - m * share
                    if 0.0 < k < 1.0:
                        scan_one(f, k, warm)
                # back towards the scan: the shape found may meet the bounds where the cheap
                # search from the systematic shape did not (steps of sqrt 2, while it does)
                m, sh = c, warm
                while probe is not None and sh:
                    m /= math.sqrt(2.0) ** up
                    k = 1.0 - m * share
                    if not 0.0 < k < 1.0 or (m - c_start) * up <= 0:
                        break
                    found = probe(f, k, sh)
                    if found is None:
                        break
                    _, sh, _ = scan_one(f, k, (found,))
                return
            if "max_window" in err and direction > 1:
                break  # longer windows are not admissible: lowering kappa cannot help


#: Sobol shapes a feasibility probe tries besides the systematic shape and the warm starts.
_PROBE_STARTS = 4


def _probe(fam, kappa, shapes, common, search, realization, bounds=None):
    """A shape whose design on the level set ``kappa_P = kappa`` meets every bound, among the
    systematic shape, ``shapes`` and :data:`_PROBE_STARTS` Sobol shapes (None if none does):
    a cheap test of a kappa before a search is spent on it."""
    box = shape_bounds(fam, common["order"], bounds)
    prob = TuningProblem(family=fam, box=box, search=search, realization=realization,
                         **dict(common, kappa=kappa))
    pts = [initial_shape(fam, prob.order, box)] + [tuple(v) for v in shapes if len(v) == len(box)]
    if box:
        from scipy.stats import qmc

        lo = [b[0] for b in box]
        hi = [b[1] for b in box]
        sob = qmc.Sobol(len(box), scramble=True, seed=search.seed).random(_PROBE_STARTS)
        pts += [tuple(p) for p in qmc.scale(sob, lo, hi)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OrthodiffWarning)
        for sh in pts:
            c = prob.evaluate(sh)
            if c.design is not None and prob.relaxation(c)[0] == 0.0 and c.feasible:
                return tuple(c.shape)
    return None


def _warn_kappa_jump(kp, kappa, cost, window, relaxed) -> None:
    """The whole-sample mismatch of kappa_P (cost (3.30a) above 1e-6), said once."""
    warn(f"kappa_P reaches {kp:.7g} instead of {kappa:g} (cost (3.30a) {cost:.2e}): "
         f"the window is a whole number of samples ({window}) and "
         "kappa_P jumps where it grows; "
         + ("the constraints hold" if not relaxed else "see the result's 'relaxed'"),
         AutotuneWarning)


def _tune_auto(fam, **kw):
    """``kappa="auto"`` for one family: the suggested kappa, and where its level set does not
    meet the constraints, the least relaxation of two: the constraints relaxed at the
    suggested kappa (as for a number), or kappa moved to the nearest one whose level set meets
    them (the suggestion is the tuner's, not the user's), whichever is smaller in
    :func:`~orthodiff.tuning.results.relaxation_db`.  The designs tried and dropped say
    nothing; the one returned says its whole-sample mismatch of kappa_P."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AutotuneWarning)
        r = _tune_auto_inner(fam, **kw)
    if r.kappa_cost > 1e-6:
        _warn_kappa_jump(r.kappa_p, r.kappa, r.kappa_cost, r.window, r.relaxed)
    return r


def _tune_auto_inner(fam, *, bounds, t0, common, search, realization, integer_alpha, warm=(),
                     strict=False):
    import dataclasses

    kw = dict(bounds=bounds, t0=t0, realization=realization, integer_alpha=integer_alpha)
    # the bounds relaxed at the suggestion, ranked over the searched shapes only (the local
    # search of the least relaxation is spent only if this is what is returned)
    r0 = _tune_family(fam, common=common, warm=warm, strict=strict, search=search,
                      relax_local=False, **kw)
    if not r0.relaxed or "kappa" in r0.relaxed:
        return r0

    def at_suggestion():
        return _tune_family(fam, common=common, warm=warm, search=search, **kw)

    keys = set(r0.relaxed)
    if keys <= {"max_delay", "max_window"}:
        direction = 0.25  # shorter windows: a larger kappa
    elif not keys & {"max_delay", "max_window"}:
        direction = 4.0  # longer windows: J and the attenuations improve
    else:
        return r0  # the bounds pull the window both ways: no kappa helps
    k0 = common["kappa"]
    share = max(1.0 - k0, 1e-9)
    common = dict(common, kp_cache=common.get("kp_cache") if common.get("kp_cache") is not None
                  else {})  # kappa_P of whole-sample windows does not depend on kappa
    cheap = replace(search, n_starts=0, n_local=1, maxiter=min(10, search.maxiter))
    sh0 = _risk_shape(r0)

    def attempt(c, warm_, effort):
        k = 1.0 - c * share
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", AutotuneWarning)
            return _tune_family(fam, common=dict(common, kappa=k), warm=warm_, strict=True,
                                search=effort, **kw)

    def ok(c, shapes):
        """A shape meeting every bound at kappa = 1 - c share (None: none found)."""
        if integer_alpha:  # a few integers: the search itself is cheap
            try:
                return _risk_shape(attempt(c, tuple(shapes), cheap)) or ()
            except ValueError:
                return None
        return _probe(fam, 1.0 - c * share, shapes, common, search, realization, bounds)

    c_prev, c, found = 1.0, 1.0, None
    for _ in range(_RISK_EXTEND_STEPS):
        c *= direction
        if not 0.0 < 1.0 - c * share < 1.0:
            break
        if abs(10 * math.log10(c_prev)) >= r0.relaxation_db:
            break  # the move would cost more than relaxing the constraints
        found = ok(c, (sh0,) if sh0 else ())
        if found is not None:
            break
        c_prev = c
    if found is None:
        return at_suggestion()
    lo, hi = c_prev, c  # lo fails, hi meets the constraints
    for _ in range(3):
        m = math.sqrt(lo * hi)
        sh = ok(m, (found,) + ((sh0,) if sh0 else ()))
        if sh is None:
            lo = m
        else:
            found, hi = sh, m
    try:
        res = attempt(hi, (found,) if found else (), search)
    except ValueError:  # pragma: no cover - the probe found a design meeting the bounds
        return at_suggestion()
    moved = {"kappa": {"requested": k0, "reached": res.kappa, "unit": ""}}
    found = res
    if relaxation_db(moved) >= r0.relaxation_db:
        r1 = at_suggestion()
        return r1 if r1.relaxation_db <= r0.relaxation_db else r0
    return dataclasses.replace(found, relaxed=moved, seconds=time.perf_counter() - t0)


def _tune_family(fam, *, bounds, t0, common, search, realization, integer_alpha, warm=(),
                 strict=False, requested_kappa=None, relax_local=True, retried=False):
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
    accept = None
    if not best.feasible:
        if strict:
            raise ValueError(_infeasible_message(prob, sols))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", OrthodiffWarning)
            relaxed = _least_relaxed(prob, box, maxiter if relax_local else 0, integer_alpha)
        if relaxed is None:  # the level set kappa_P = kappa is empty: relax kappa
            if requested_kappa is not None:  # pragma: no cover - the nearest kappa failed
                raise ValueError(_infeasible_message(prob, sols))
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", OrthodiffWarning)
                k2, shape = _nearest_kappa(prob, sols, box)
            if k2 == prob.kappa:  # the search missed the level set; this shape reaches it
                if retried:  # pragma: no cover - the shape found reaches kappa
                    raise ValueError(_infeasible_message(prob, sols))
                return _tune_family(fam, bounds=bounds, t0=t0, common=common, search=search,
                                    realization=realization, integer_alpha=integer_alpha,
                                    warm=tuple(warm) + ((shape,) if shape else ()),
                                    relax_local=relax_local, retried=True)
            return _tune_family(fam, bounds=bounds, t0=t0, common=dict(common, kappa=k2),
                                search=search, realization=realization,
                                integer_alpha=integer_alpha,
                                warm=tuple(warm) + ((shape,) if shape else ()),
                                requested_kappa=prob.kappa, retried=True)
        best = relaxed
        if not best.feasible:
            v0 = prob.relaxation(best)[0]

            def accept(c):
                return c.design is not None and prob.relaxation(c)[0] <= v0 + 1e-9
    sols = [c for c in sols if c is not best]
    # Jacobi: remove the whole-sample mismatch with a one-dimensional solve in the shape
    if fam == "jacobi":
        best = _polish_jacobi(prob, best, box, accept)
    elif fam == "laguerre" and not integer_alpha:
        best = _polish_laguerre(prob, best, box, accept)
    best = _refine_exact(prob, fam, best, box, accept, integer_alpha)
    integer_info = None
    if integer_alpha:
        integer_info = _integer_report(prob, best, box, strategy, seed, n_starts, n_local,
                                       maxiter, popsize)
    return _finish(prob, fam, best, sols, t0, strategy, seed, realization, integer_info,
                   requested_kappa)


#: Sobol shapes :func:`_least_relaxed` adds to the searched ones before its local search.
_RELAX_STARTS = 16


def _least_relaxed(prob, box, maxiter, integer_alpha):
    """The design on the level set ``kappa_P = kappa`` of the least relaxation
    (:meth:`TuningProblem.relaxation`, ties: the secondary objective), None if no evaluated
    shape has a design on it.

    The evaluated shapes and :data:`_RELAX_STARTS` more (Sobol; geometric in one dimension)
    are ranked (J computed only
    where it can still decide), then a bounded local search over the shape minimises
    ``relaxation + 1e-3 * secondary`` (the secondary objective in samples or dB: a tie-break)
    from the best of them.  ``maxiter=0``: the searched shapes are ranked, nothing more."""
    if box and not integer_alpha and maxiter > 0:
        # a global sample first (the violation is rugged: the attenuation at Nyquist passes
        # through zeros of the response): the local search starts from the best shape seen
        if len(box) == 1:  # geometric: small shape parameters change the kernel fastest
            lo0, hi0 = box[0]
            off = 1.0 - lo0 if lo0 < 1.0 else 0.0
            pts = np.geomspace(lo0 + off, hi0 + off, _RELAX_STARTS) - off
            pts = [(float(min(max(v, lo0), hi0)),) for v in pts]
        else:
            from scipy.stats import qmc

            sob = qmc.Sobol(len(box), scramble=True, seed=0).random(_RELAX_STARTS)
            pts = [tuple(p) for p in qmc.scale(sob, [b[0] for b in box], [b[1] for b in box])]
        for p in pts:
            prob.evaluate(p)
    pool = [c for c in prob.cache.values() if c.design is not None]
    if not pool:
        return None

    def partial(c):  # the relaxation without J (a lower bound of it)
        total = max(c.nyquist_db - prob.kn_max, 0.0)
        if prob.max_delay is not None and c.delay > prob.max_delay:
            total += 20.0 * math.log10(c.delay / prob.max_delay)
        if c.window > prob.max_window:
            total += 20.0 * math.log10(c.window / prob.max_window)
        for (_, amax), a in zip(prob.disturbances, c.disturbance_db):
            total += max(a - amax, 0.0)
        return total

    best, best_key = None, (math.inf, math.inf)
    for c in sorted(pool, key=lambda c: (partial(c), c.secondary)):
        if partial(c) > best_key[0]:
            break
        key = (prob.relaxation(c)[0], c.secondary)
        if math.isfinite(key[0]) and key < best_key:
            best, best_key = c, key
    if best is None:  # no design on the level set is realisable (cutoffs above Nyquist)
        return None
    if box and not integer_alpha and best_key[0] > 0 and maxiter > 0:
        from scipy import optimize

        lo = np.array([b[0] for b in box])
        hi = np.array([b[1] for b in box])

        def F(x):
            c = prob.evaluate(tuple(np.clip(np.asarray(x, dtype=float), lo, hi)))
            v = prob.relaxation(c)[0]
            return 1e9 if not math.isfinite(v) else v + 1e-3 * c.secondary

        x0 = np.array(best.shape)
        if len(box) == 1:
            span = hi[0] - lo[0]
            a, b = max(lo[0], x0[0] - 0.35 * span), min(hi[0], x0[0] + 0.35 * span)
            optimize.minimize_scalar(lambda v: F([v]), bounds=(a, b), method="bounded",
                                     options={"xatol": 1e-3, "maxiter": maxiter})
        else:
            optimize.minimize(F, x0, method="Nelder-Mead", bounds=list(zip(lo, hi)),
                              options={"maxfev": maxiter, "xatol": 1e-3, "fatol": 1e-4,
                                       "initial_simplex": _simplex(x0, lo, hi)})
        for c in list(prob.cache.values()):  # every shape the local search evaluated
            if c.design is None:
                continue
            key = (prob.relaxation(c)[0], c.secondary)
            if math.isfinite(key[0]) and key < best_key:
                best, best_key = c, key
    return best


def _nearest_kappa(prob, sols, box):
    """``(kappa, shape)``: the reachable kappa nearest to ``prob.kappa`` (whose level set is
    empty) and a shape reaching it: the largest kappa_P of the shortest admissible windows
    (kappa too close to 1) or the smallest of the longest (kappa too small), over the shapes,
    searched locally from the best evaluated one.  A ValueError (today's message) if no shape
    failed for either reason (the core refused the designs)."""
    from scipy import optimize

    kinds = {c.reason for c in prob.cache.values() if c.design is None}
    if any(c.design is not None for c in prob.cache.values()):
        # designs exist but none is realisable (cutoff above Nyquist: kappa too close to 1)
        kinds = {"nyquist"}
    if not kinds or not kinds <= {"short", "long", "nyquist"}:
        raise ValueError(_infeasible_message(prob, sols))
    if kinds == {"nyquist"}:
        return _realisable_kappa(prob, box)
    shapes = list(dict.fromkeys(c.shape for c in prob.cache.values()))
    out = []
    for kind in sorted(kinds):
        sgn = -1.0 if kind == "short" else 1.0  # maximise at the short end, minimise at long

        def g(x, kind=kind, sgn=sgn):
            try:
                return sgn * prob.edge_kappa(tuple(float(v) for v in x), kind)
            except ValueError:
                return math.inf

        v, sh = min(((g(s), s) for s in shapes), key=lambda t: t[0])
        if box and math.isfinite(v):
            lo = np.array([b[0] for b in box])
            hi = np.array([b[1] for b in box])
            x0 = np.array(sh, dtype=float)
            opts = {"maxfev": 30, "xatol": 1e-3, "fatol": 1e-9}
            if len(box) > 1:
                opts["initial_simplex"] = _simplex(x0, lo, hi)
            r = optimize.minimize(lambda x, lo=lo, hi=hi: g(np.clip(x, lo, hi)), x0,
                                  method="Nelder-Mead",
                                  bounds=list(zip(lo, hi)), options=opts)
            if r.fun < v:
                v, sh = float(r.fun), tuple(float(t) for t in np.clip(r.x, lo, hi))
        if math.isfinite(v):
            k = sgn * v
            if (k >= prob.kappa) if kind == "short" else (k <= prob.kappa):
                return prob.kappa, sh  # this shape's level set holds kappa: nothing to relax
            # just inside the reachable range, so that the scale solve brackets a root
            k += 1e-7 * max(1.0 - k, 1e-9) * (1.0 if kind == "long" else -1.0)
            out.append((k, sh))
    if not out:
        raise ValueError(_infeasible_message(prob, sols))
    share0 = 1.0 - prob.kappa + 1e-12
    return min(out, key=lambda t: abs(math.log10((1.0 - t[0] + 1e-12) / share0)))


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


def _realisable_kappa(prob, box):
    """``(kappa, shape)`` nearest below ``prob.kappa`` whose level set holds a design with a
    cutoff below Nyquist: ``1 - kappa`` doubled until one of the evaluated shapes has one,
    then bisected three times (its logarithm); a ValueError if none is found."""
    shapes = list(dict.fromkeys(c.shape for c in prob.cache.values()))[:8]
    share = max(1.0 - prob.kappa, 1e-12)

    def ok(c):
        k = 1.0 - c * share
        if not 0.0 < k < 1.0:
            return None
        p2 = TuningProblem(prob.y, prob.ts, prob.order, prob.family, k, N=prob.N,
                           theta=prob.theta, center=prob.center, box=box,
                           constraints=Constraints(j_max=prob.j_max, kn_max=prob.kn_max),
                           search=SearchOptions(max_window=prob.max_window),
                           realization=Realization(method=prob.method,
                                                   normalize=prob.normalize, tol=prob.tol),
                           progress=prob.progress, kp_cache=prob.kp_cache,
                           spectrum=prob.spectrum)
        for sh in shapes:
            cand = p2.evaluate(sh)
            if cand.design is not None and math.isfinite(p2.relaxation(cand)[0]):
                return sh
        return None

    c_prev, c, found = 1.0, 1.0, None
    for _ in range(40):
        c *= 2.0
        found = ok(c)
        if found is not None or 1.0 - c * share <= 0.0:
            break
        c_prev = c
    if found is None:
        raise ValueError(f"kappa={prob.kappa:g}: no {prob.family} design on its level set has "
                         f"a cutoff below the Nyquist frequency pi/ts={math.pi / prob.ts:.6g} "
                         "rad/s; lower kappa")
    lo, hi = c_prev, c
    for _ in range(3):
        m = math.sqrt(lo * hi)
        sh = ok(m)
        if sh is None:
            lo = m
        else:
            found, hi = sh, m
    return 1.0 - hi * share, found


def _polish_jacobi(prob, best, box, accept=None):
    """At a fixed whole-sample window, move beta (then alpha) so that kappa_P = kappa
    (keeping only designs ``accept`` takes; default the feasible ones)."""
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
                    if cand.feasible if accept is None else accept(cand):
                        tried.append(cand)
                    break
                x0, gx0 = x1, gx1
                step *= 1.5
        if tried:
            break
    if not tried:
        return best
    return min(tried, key=lambda c: (c.kappa_cost > 1e-6, c.objective))


def _polish_laguerre(prob, best, box, accept=None):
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
            if (c.feasible if accept is None else accept(c)) and c.kappa_cost < 1e-9:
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
        elif k == "cutoff_above_nyquist":
            parts.append(f"kappa (the design's cutoff lies {v[k]:.3g} dB above the Nyquist "
                         f"frequency pi/ts={math.pi / prob.ts:.6g} rad/s: no filter on this grid "
                         "reaches it)")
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


def _finish(prob, fam, best, sols, t0, strategy, seed, realization, integer_info,
            requested_kappa=None):
    ts, order = prob.ts, prob.order
    d = prob.make(best.shape, best.design.T)  # Hermite: the unshifted mu
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OrthodiffWarning)
        fir_n = d.discretize(ts, order, prob.method, tol=prob.tol, normalize=prob.normalize)
        fir_0 = d.discretize(ts, 0, prob.method, tol=prob.tol, normalize=prob.normalize)
    realised = fir_n.differentiator
    known = prob.exact_kappa
    if prob.deferred and prob.spectral_evaluations:
        kp = best.kappa_p  # checked by the caller if kept (the kappa="risk" scan)
    elif (known is not None and float(fir_0.delay) == known[1]
            and np.array_equal(fir_0.taps, known[0])):
        kp = known[2]  # the same filter's convolution, made by _refine_exact
    else:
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
    window = getattr(filt, "window", None)
    if window is not None and window > prob.max_window:
        cons["max_window"] = {"value": window, "bound": prob.max_window, "ok": False}
    if realization.kind == "iir":
        cons["iir_error_norm_db"] = {"value": float(filt.error_norm()), "bound": None, "ok": True}
    locs = [best.summary(ts)] + [c.summary(ts) for c in sols if c.shape != best.shape]
    for c in locs[1:]:
        if "delay" in c and "delay" in locs[0]:
            c["delay_vs_chosen_samples"] = (c["delay"] - locs[0]["delay"]) / ts
        c["objective_vs_chosen"] = c["objective"] - locs[0]["objective"]
    cost = abs(kp - prob.kappa) / prob.kappa
    units = {"j_max": "dB", "kn_max": "dB", "max_delay": "s", "max_window": "samples"}
    relaxed = {}
    if requested_kappa is not None:
        relaxed["kappa"] = {"requested": requested_kappa, "reached": prob.kappa, "unit": ""}
    for name, c in cons.items():
        if not c["ok"] and c["bound"] is not None:
            relaxed[name] = {"requested": c["bound"], "reached": c["value"],
                             "unit": units.get(name, "dB")}
    if cost > 1e-6:
        _warn_kappa_jump(kp, prob.kappa, cost, getattr(fir_n, "window", "?"), relaxed)
    rmse, interval = _rmse_of(prob, filt) if not prob.deferred else (math.nan,
                                                                     (math.nan, math.nan))
    return AutotuneResult(
        family=fam, order=order, kappa=prob.kappa, kappa_p=kp,
        kappa_cost=cost, differentiator=realised, filter=filt,
        error_norm_db=J, nyquist_attenuation_db=kN, delay=filt.delay,
        delay_samples=filt.delay / ts, window=getattr(filt, "window", None),
        cutoff=realised.cutoff, evaluations=prob.evaluations,
        seconds=time.perf_counter() - t0, local_solutions=tuple(locs), constraints=cons,
        objective=best.objective, prefer=prob.prefer, strategy=strategy, seed=seed,
        integer=integer_info, fir_filter=fir_n, ts=ts, centered=bool(prob.center),
        relaxed=relaxed, rmse=rmse, rmse_interval=interval,
    )


def _rmse_of(prob, filt):
    """(estimated RMSE, its interval) of ``filt`` on the problem's signal."""
    if use_spectrum(prob.n):  # the same estimate from the record's cached periodograms
        est = prob.spectrum.rmse_interval(filt)
    else:
        est = derivative_rmse_interval(filt, prob.y)
    return est.rmse, (est.low, est.high)


#: Largest relative difference between kappa_P from the spectrum and by convolution at the
#: solution before :func:`_refine_exact` solves again on the convolution alone (the two
#: agree to rounding, about 1e-13; the bound leaves room for long windows' FFT rounding).
EXACT_AGREEMENT = 1e-10


def _refine_exact(prob, fam, best, box, accept, integer_alpha):
    """The finish of a search that evaluated kappa_P from the record's spectrum: kappa_P of
    the solution by convolution (the time-domain measure (3.29) itself); where it differs
    from the spectral value by more than :data:`EXACT_AGREEMENT` (relative), the scale (and
    the Jacobi/Laguerre polish) is solved again at the solution's shape with every kappa_P
    by convolution, so the result hits kappa on the exact measure."""
    if best.design is None or not prob.spectral_evaluations or prob.exact or prob.deferred:
        return best
    f0 = prob.fir(best.shape, best.design.T, 0)
    prob.exact = True
    try:
        kp = prob.kappa_of(f0)
        prob.exact_kappa = (f0.taps, float(f0.delay), kp)  # _finish's check needs no second
        if abs(kp - best.kappa_p) <= EXACT_AGREEMENT * prob.kappa:
            return best
        prob.cache.pop(best.shape, None)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", OrthodiffWarning)
            c = prob.evaluate(best.shape)
            if c.design is None:
                return best
            if math.isnan(c.error_norm_db):
                prob.fill(c, c.design.T, c.kappa_p)
            if fam == "jacobi":
                c = _polish_jacobi(prob, c, box, accept)
            elif fam == "laguerre" and not integer_alpha:
                c = _polish_laguerre(prob, c, box, accept)
        ok = c.feasible if accept is None else accept(c)
        return c if ok or not best.feasible else best
    finally:
        prob.exact = False
