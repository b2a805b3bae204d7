"""Automatic tuning from the measured signal alone (thesis section 3.4, outlook of chapter 6).

The power ratio (3.29) between the smoothed signal ``f_hat`` (the order-0 filter of a design
applied to the measurement) and the measurement itself,

    kappa_P(p) = P(f_hat) / P(f),     P(f) = mean of f^2,

is driven to a requested value ``kappa`` (problem (3.30)) under the discretisation constraint
``J(n, p) <= j_max`` (3.30b, the error norm (3.12) of the n-th derivative FIR filter) and the
aliasing constraint (3.30c) ``w_N^n |G(w_N)| / (w_c^n |G(w_c)|) <= kn_max``.

Modules
-------
:mod:`.measures`
    kappa_P, :func:`suggest_kappa`, :func:`derivative_risk`, :func:`derivative_rmse`,
    :func:`derivative_power`, :func:`derivative_rmse_interval`, the noise floor, the power
    cutoff.
:mod:`.options`
    The option groups :class:`Constraints`, :class:`SearchOptions`, :class:`Realization`.
:mod:`.problem`
    One problem: the candidate designs, their windows, kappa_P and constraints.
:mod:`.search`
    The global and local search over the shape, polishing, the ``kappa="risk"`` scan.
:mod:`.results`
    :class:`AutotuneResult`, :class:`AutotuneComparison` and their tables.
:mod:`.front`
    The delay/accuracy front (``res.front``, ``res.pick``): :class:`~.front.FrontPoint`,
    :class:`~.front.Front`.
:mod:`.progress`
    :class:`TerminalProgress`.
"""

from __future__ import annotations

import time

import numpy as np

from .measures import (
    KAPPA_RISK_FACTORS,
    RMSEEstimate,
    derivative_power,
    derivative_risk,
    derivative_rmse,
    derivative_rmse_interval,
    kappa_p,
    suggest_kappa,
)
from .options import Constraints, Realization, SearchOptions, resolve_options
from .progress import TerminalProgress
from .results import (
    AutotuneComparison,
    AutotuneResult,
    AutotuneWarning,
    RelaxedConstraintWarning,
    relaxation_db,
)

__all__ = [
    "KAPPA_RISK_FACTORS",
    "AutotuneComparison",
    "AutotuneResult",
    "AutotuneWarning",
    "Constraints",
    "RMSEEstimate",
    "Realization",
    "RelaxedConstraintWarning",
    "SearchOptions",
    "TerminalProgress",
    "autotune",
    "derivative_power",
    "derivative_risk",
    "derivative_rmse",
    "derivative_rmse_interval",
    "kappa_p",
    "relaxation_db",
    "suggest_kappa",
]


def autotune(
    y,
    ts: float,
    order: int = 1,
    family: str = "jacobi",
    kappa: float | str = 0.99,
    N: int = 1,
    theta="min-delay",
    *,
    constraints: Constraints | None = None,
    search: SearchOptions | None = None,
    realization: str | Realization = "fir",
    center: bool | None = None,
    progress=None,
    strict: bool = False,
    **deprecated,
):
    """Tune a differentiator from the measured signal alone by solving (3.30).

    Parameters
    ----------
    y : array_like, 1-d
        The measured signal (finite, not constant).
    ts : float
        Sampling period in seconds.
    order : int
        Derivative order n the filter is for (constraints (3.30b,c) are those of the n-th
        derivative filter; kappa_P uses the order-0 filter of the same design).
    family : {"jacobi", "laguerre", "hermite", "all"}
        ``"all"`` tunes the three and returns an :class:`AutotuneComparison`.
    kappa : float in (0, 1], "auto" or "risk"
        Target power ratio (3.29); ``"auto"`` uses :func:`suggest_kappa` (one minus the
        estimated noise share s of the power).  ``"risk"`` tunes for each
        ``kappa = 1 - c s``, c in :data:`KAPPA_RISK_FACTORS`, and keeps the design (and, with
        ``family="all"``, the family) of the smallest :func:`derivative_rmse`, the estimated
        root-mean-square error of the derivative at the filter's delay (no truth needed); the
        result's ``rmse`` reports it, ``risk`` and ``kappa_scan`` the ranking score
        :func:`derivative_risk` (which ranks alike but may be negative).  The factors are
        scanned with a cheap, warm-started search; only the kappa of the smallest estimated
        error is tuned with the full settings.
    N, theta
        Polynomial degree and evaluation point (not optimised).
    constraints : Constraints, optional
        What the filter must satisfy: ``j_max`` (3.30b) and ``kn_max`` (3.30c, on the realised
        filter's response) in dB,
        ``max_delay``, ``disturbances``, the group-delay penalty, ``integer_alpha``
        (default ``Constraints()``: J <= -60 dB, Nyquist attenuation <= -50 dB).
    search : SearchOptions, optional
        ``prefer`` (the smallest delay or noise gain on the level set ``kappa_P = kappa``),
        the global ``strategy``, its ``seed`` and effort, the shape ``bounds`` and
        ``max_window`` (default ``SearchOptions()``).
    realization : {"fir", "iir"} or Realization
        ``"iir"`` (Laguerre, implies integer alpha) returns ``Laguerre.to_iir`` as ``filter``;
        the constraints are checked on the FIR discretisation, as in section 3.4.2.  A
        :class:`Realization` also sets the FIR ``method``, ``normalize``, ``tol`` and the
        ``iir_method``.
    center : bool or None
        Take the powers of kappa_P about the signal's mean.  None (default): yes for
        ``order >= 1`` and no for ``order = 0``.  A constant offset has no derivative (the
        n-th derivative filter annihilates it), so a derivative's tuning must not depend on
        it; on raw powers (the thesis' (3.29), ``center=False``) the offset passes the
        smoothing filter, every kappa below its share of the power is unreachable and the
        others smooth the variation less than they say.  For order 0 the offset is part of
        the estimate and the thesis' raw powers are kept; a mean holding more than half the
        power is then reported with an :class:`AutotuneWarning` suggesting ``center=True``.
        Failures on raw powers name the offset and suggest ``center=True`` when it holds a
        tenth of the power or more.  The result's ``centered`` says what was done.
    strict : bool
        False (default): always an answer.  When no design meets every bound (see "When the
        constraints cannot all be met" below), the design of the least relaxation is
        returned, its ``relaxed`` names each bound that moved (from what to what) and a
        :class:`RelaxedConstraintWarning` says so once.  True: a ValueError naming the bounds
        to relax instead (the behaviour before relaxation existed).
    progress : callable, optional
        ``progress(evaluations, elapsed_seconds)``, called at most every 0.1 s (e.g. a
        :class:`TerminalProgress`, a tqdm bar on a terminal); a
        :class:`~orthodiff.tuning.progress.Throttle` is used as given (its own interval).
        The count runs on through every family and every kappa of ``kappa="risk"``.
    **deprecated
        The former flat keywords (``j_max=``, ``seed=``, ``method=``, ...), accepted for one
        release with a DeprecationWarning naming their option group; the result is the same.
        Any other name is a ValueError.

    Returns
    -------
    AutotuneResult or AutotuneComparison
        With the estimated RMSE of the derivative (``rmse``, units of y / s^n, from the
        signal alone, for every kappa mode) and its interval ``rmse_interval``
        (:func:`derivative_rmse_interval`).

    Notes
    -----
    When the constraints cannot all be met.  The bounds are kappa_P = kappa (3.30a),
    ``j_max`` (3.30b), ``kn_max`` (3.30c), ``max_delay``, ``max_window`` and the
    disturbance bounds.  A relaxation is measured in dB (:func:`relaxation_db`): a dB bound
    by its excess, ``max_delay``/``max_window`` by ``20 log10(reached / requested)``, kappa
    by ``|10 log10((1 - reached) / (1 - requested))|``.  "The least relaxation" is:

    - a number ``kappa`` or ``kappa="auto"`` (the suggested kappa): the smaller in dB of two
      relaxations. (a) The bounds relaxed on the level set kappa_P = kappa: among its
      designs, the one of the smallest total violation in dB of the other bounds (ties: the
      ``prefer`` objective): the searched shapes and 16 more (Sobol, or geometric for one
      shape parameter) are ranked, then a bounded local search from the best minimises the
      violation (a local optimum of it, as the search's own result is of its objective).
      Where the level set is empty (kappa too close to 1 for the shortest admissible or
      realisable window, or too small for ``max_window``), kappa itself is relaxed to the
      nearest reachable value (the largest kappa_P of the shortest windows, or the smallest of
      the longest, over the shapes; below Nyquist: 1 - kappa doubled, then bisected), then
      the other bounds as above if they still cannot be met. (b) kappa moved to the nearest
      kappa whose level set meets every bound, found by multiplying ``1 - kappa`` by 4
      (dividing it by 4 for ``max_delay``) and three bisections of the factor's logarithm.
      (At low SNR, (a) relaxes J to about 0 dB: a filter whose taps no longer realise the
      design, with an error of twice the derivative's RMS on a 10 dB record; (b) lowers
      kappa, 0.99 -> 0.92 there, and keeps the bounds: a third to a quarter of that
      error.)  Designs whose cutoff lies above Nyquist are never returned;
    - ``kappa="risk"``: kappa is the tuner's choice, so the scan continues beyond its
      factors until kappas that meet the bounds appear (nothing is relaxed); only if none
      does is the least relaxation over the scanned kappas returned, the RMSE breaking ties;
    - ``family="all"``: the families that need no relaxation are compared as usual
      (objective, or RMSE for ``"risk"``); if every family needs one, the family of the
      least relaxation is chosen.

    ``feasible`` is False for every relaxed result.

    Examples
    --------
    >>> import orthodiff as od
    >>> from orthodiff.tuning import Constraints, SearchOptions, autotune
    >>> s = od.examples.two_sines()
    >>> r = autotune(s.y, s.ts, order=1, family="laguerre", kappa=0.99,
    ...              constraints=Constraints(j_max=-60),
    ...              search=SearchOptions(n_starts=0, n_local=1, maxiter=8))
    >>> abs(r.kappa_p - 0.99) < 1e-4 and r.error_norm_db <= -60
    True
    >>> r.relaxed, r.feasible, r.rmse_interval[0] <= r.rmse <= r.rmse_interval[1]
    ({}, True, True)

    A bound no design meets is relaxed, and said so (``strict=True`` raises instead):

    >>> import warnings
    >>> with warnings.catch_warnings(record=True) as w:
    ...     warnings.simplefilter("always")
    ...     r = autotune(s.y, s.ts, order=1, family="hermite",
    ...                  constraints=Constraints(kn_max=-150))
    >>> w[0].category.__name__, sorted(r.relaxed), r.feasible
    ('RelaxedConstraintWarning', ['kn_max'], False)
    >>> r.relaxed["kn_max"]["requested"], r.relaxed["kn_max"]["reached"] > -150
    (-150.0, True)
    """
    t_start = time.perf_counter()
    constraints, search, realization = resolve_options(constraints, search, realization,
                                                       deprecated)
    from .search import tune

    if not isinstance(strict, (bool, np.bool_)):
        raise TypeError(f"strict={strict!r} must be True or False")
    return tune(y, ts, order=order, family=family, kappa=kappa, N=N, theta=theta,
                center=center, constraints=constraints, search=search,
                realization=realization, progress=progress, t_start=t_start,
                strict=bool(strict))
