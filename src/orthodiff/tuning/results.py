"""What :func:`orthodiff.tuning.autotune` returns: :class:`AutotuneResult` for one family,
:class:`AutotuneComparison` for ``family="all"`` (side by side like Tables 3.8-3.10), their
text tables and JSON form, and :class:`AutotuneWarning`.
"""

from __future__ import annotations

import functools
import json
import math
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from .._validation import OrthodiffWarning

__all__ = [
    "AutotuneComparison",
    "AutotuneResult",
    "AutotuneWarning",
    "RelaxedConstraintWarning",
    "relaxation_db",
]


class AutotuneWarning(OrthodiffWarning):
    """The tuner reached its target only approximately (e.g. a whole-sample Jacobi window).

    Examples
    --------
    >>> import orthodiff as od
    >>> issubclass(AutotuneWarning, od.OrthodiffWarning)
    True
    """


class RelaxedConstraintWarning(AutotuneWarning):
    """No design met every constraint (3.30b,c), ``max_delay``, ``max_window``, or kappa
    (3.30a) was unreachable: the tuner returned the design of the least relaxation instead
    (the result's ``relaxed`` says which bound moved, from what to what); ``strict=True``
    raises a ValueError instead.

    Examples
    --------
    >>> import orthodiff as od
    >>> issubclass(RelaxedConstraintWarning, od.tuning.AutotuneWarning)
    True
    """


#: Units of the entries of ``AutotuneResult.relaxed`` by constraint name.
RELAX_UNITS = {"j_max": "dB", "kn_max": "dB", "max_delay": "s", "max_window": "samples",
               "kappa": ""}


def relaxation_db(relaxed: dict) -> float:
    """The size of a relaxation in dB, the measure the tuner minimises and
    ``family="all"`` compares: the sum over the relaxed bounds of

    - ``reached - requested`` for bounds in dB (``j_max``, ``kn_max``, disturbances),
    - ``20 log10(reached / requested)`` for ``max_delay`` and ``max_window`` (twice the
      delay: 6 dB),
    - ``|10 log10((1 - reached) / (1 - requested))|`` for ``kappa`` (the change of the share
      of the power the smoothing removes; 1e-12 is added to both shares).

    Parameters
    ----------
    relaxed : dict
        name -> {"requested", "reached", "unit"} (``AutotuneResult.relaxed``).

    Returns
    -------
    float
        0.0 for an empty dict.

    Examples
    --------
    >>> relaxation_db({"kn_max": {"requested": -50.0, "reached": -44.0, "unit": "dB"},
    ...                "max_delay": {"requested": 0.01, "reached": 0.02, "unit": "s"}})
    12.020599913279625
    """
    total = 0.0
    for name, e in relaxed.items():
        a, b = float(e["requested"]), float(e["reached"])
        if name == "kappa":
            total += abs(10.0 * math.log10((1.0 - b + 1e-12) / (1.0 - a + 1e-12)))
        elif e.get("unit") in ("s", "samples"):
            total += max(20.0 * math.log10(b / a), 0.0) if a > 0 and b > 0 else math.inf
        else:
            total += max(b - a, 0.0)
    return total


def _fmt(v, spec=".4g"):
    if v is None:
        return "-"
    if isinstance(v, float) and math.isnan(v):
        return "-"
    return format(v, spec) if isinstance(v, (int, float)) else str(v)


@dataclass(frozen=True, eq=False, repr=False)
class AutotuneResult:
    """Outcome of :func:`orthodiff.tuning.autotune` for one family.

    Attributes
    ----------
    differentiator : Differentiator
        The realised continuous design (window rounded, Hermite mu shifted).
    filter : DiscreteFilter
        The n-th derivative filter (FIR; IIR for ``realization="iir"``).
    kappa, kappa_p, kappa_cost
        Requested ratio, reached ratio (3.29) of the realised order-0 filter, and the cost
        (3.30a) ``|kappa_P - kappa| / kappa`` (a scalar; ``filter.cost()`` is the filter's
        operation count).
    error_norm_db, nyquist_attenuation_db
        J (3.12) of the n-th derivative FIR filter, and the aliasing measure (3.30c) of the
        realised filter ``|H(pi/ts)| / |H(w_c)|``, in dB (the filter returned, not the
        continuous design: a Gaussian Hermite kernel has thousands of dB at Nyquist, its
        truncated, sampled realisation some tens).
    delay, delay_samples, window, cutoff
        Delay (s and samples), FIR window (samples), cutoff (rad/s, family definition).
    evaluations, seconds
        kappa_P evaluations and wall time of this family's search.
    local_solutions : tuple of dict
        The distinct local solutions of the shape search, best first (the chosen one first).
    constraints : dict
        name -> {"value", "bound", "ok"} at the solution.
    integer : dict or None
        For integer Laguerre alpha: the continuous optimum, the closest-integer design with the
        same cutoff (the thesis' hand procedure of section 3.4.2) and the integer optimum.
    rmse : float or None
        The estimated root-mean-square error of the derivative estimate at the filter's delay,
        from the signal alone (:func:`~orthodiff.tuning.derivative_rmse`, units of y / s^n),
        for every kappa mode; for ``kappa="risk"`` what ``kappa`` and (with ``family="all"``)
        the family were chosen by.  None only for results built by hand.
    rmse_interval : (float, float) or None
        An uncertainty interval ``(low, high)`` of ``rmse``
        (:func:`~orthodiff.tuning.derivative_rmse_interval`: what it covers and how often is
        stated there).
    risk, kappa_scan
        For ``kappa="risk"``: the ranking score :func:`~orthodiff.tuning.derivative_risk` of
        the result (the estimated mean-square error minus a filter-independent term; it ranks
        like ``rmse`` but may be negative, so it is kept for compatibility and not shown) and
        the scanned ``(kappa, risk)`` pairs.
    relaxed : dict
        The bounds the tuner had to relax to return a design (empty when none was):
        name (``"j_max"``, ``"kn_max"``, ``"max_delay"``, ``"max_window"``,
        ``"disturbance@w"``, ``"kappa"``) -> ``{"requested", "reached", "unit"}``.  Which
        design is returned then (the least relaxation, :func:`relaxation_db`) is described
        in :func:`~orthodiff.tuning.autotune`.
    centered : bool
        Whether the powers of kappa_P were taken after removing the signal's mean (``center``
        of :func:`~orthodiff.tuning.autotune`).
    front_spec : FrontSpec or None
        What :attr:`front` is computed from (the signal and the discretisation options).
    front : Front
        The delay/accuracy front of this family (computed on first access, see
        :mod:`orthodiff.tuning.front`); :meth:`pick` and :meth:`plot_front` use it.

    Examples
    --------
    >>> import orthodiff as od
    >>> s = od.examples.two_sines()
    >>> r = od.autotune(s.y, s.ts, order=1, family="hermite")
    >>> r.feasible, r.family, r.window == r.filter.window
    (True, 'hermite', True)
    >>> print(r)  # doctest: +ELLIPSIS
    autotune: hermite differentiator, order 1, kappa=0.99, prefer=delay
      parameters                  N=1, T=..., mu=...
    ...
    """

    family: str
    order: int
    kappa: float
    kappa_p: float
    kappa_cost: float
    differentiator: Any
    filter: Any
    error_norm_db: float
    nyquist_attenuation_db: float
    delay: float
    delay_samples: float
    window: int | None
    cutoff: float
    evaluations: int
    seconds: float
    local_solutions: tuple = ()
    constraints: dict = field(default_factory=dict)
    objective: float = math.nan
    prefer: str = "delay"
    strategy: str = "multistart"
    seed: int = 0
    integer: dict | None = None
    fir_filter: Any = None
    ts: float = math.nan
    risk: float | None = None
    kappa_scan: tuple = ()
    rmse: float | None = None
    centered: bool = False
    relaxed: dict = field(default_factory=dict)
    rmse_interval: tuple | None = None
    front_spec: Any = field(default=None, repr=False)

    @property
    def params(self) -> dict:
        """The parameters of the realised design (``differentiator.params()``)."""
        return self.differentiator.params()

    @property
    def cost(self) -> float:
        """Deprecated name of :attr:`kappa_cost` (``cost`` is an operation count on filters)."""
        import warnings

        warnings.warn("AutotuneResult.cost is deprecated; use kappa_cost", DeprecationWarning,
                      stacklevel=2)
        return self.kappa_cost

    @property
    def feasible(self) -> bool:
        """True if every constraint holds at the solution and nothing was relaxed (False for
        a result that reports :attr:`relaxed` bounds, whichever they are)."""
        return not self.relaxed and all(c["ok"] for c in self.constraints.values())

    @property
    def relaxation_db(self) -> float:
        """The size of :attr:`relaxed` in dB (:func:`relaxation_db`; 0.0 when nothing was).

        Examples
        --------
        >>> import orthodiff as od
        >>> s = od.examples.two_sines()
        >>> od.autotune(s.y, s.ts, order=1, family="hermite").relaxation_db
        0.0
        """
        return relaxation_db(self.relaxed)

    def apply(self, y, *args, **kwargs):
        """The derivative estimate of ``y``: ``self.filter.apply(y, ...)``.

        Examples
        --------
        >>> import orthodiff as od
        >>> s = od.examples.two_sines()
        >>> r = od.autotune(s.y, s.ts, order=1, family="hermite")
        >>> import numpy as np
        >>> bool(np.array_equal(r.apply(s.y), r.filter.apply(s.y), equal_nan=True))
        True
        """
        return self.filter.apply(y, *args, **kwargs)

    @property
    def criterion(self) -> str:
        """How the result was chosen, in words (the header of its table)."""
        among = ("the smallest delay" if self.prefer == "delay"
                 else "the smallest white-noise gain")
        if self.risk is not None:
            return (f"kappa chosen by the smallest estimated derivative RMSE of "
                    f"{len(self.kappa_scan)} kappas; among the designs reaching it, {among}")
        return f"prefer={self.prefer} ({among} among the designs reaching kappa)"

    def to_dict(self) -> dict:
        """The result as a JSON-ready dict (non-finite numbers as strings or None)."""
        d = {
            "type": "autotune",
            "family": self.family,
            "order": self.order,
            "kappa": self.kappa,
            "kappa_p": self.kappa_p,
            "kappa_cost": self.kappa_cost,
            "differentiator": self.differentiator.to_dict(),
            "filter": self.filter.to_dict(),
            "error_norm_db": self.error_norm_db,
            "nyquist_attenuation_db": self.nyquist_attenuation_db,
            "delay": self.delay,
            "delay_samples": self.delay_samples,
            "window": self.window,
            "cutoff": self.cutoff,
            "evaluations": self.evaluations,
            "seconds": self.seconds,
            "objective": self.objective,
            "prefer": self.prefer,
            "strategy": self.strategy,
            "seed": self.seed,
            "constraints": self.constraints,
            "local_solutions": list(self.local_solutions),
            "integer": self.integer,
            "ts": self.ts,
            "risk": self.risk,
            "kappa_scan": [list(v) for v in self.kappa_scan],
            "rmse": self.rmse,
            "centered": self.centered,
            "relaxed": self.relaxed,
            "rmse_interval": None if self.rmse_interval is None else list(self.rmse_interval),
        }
        return _jsonable(d)

    def to_json(self, **kw) -> str:
        """:meth:`to_dict` as JSON (``kw`` passed to ``json.dumps``)."""
        return json.dumps(self.to_dict(), **kw)

    def _rows(self) -> list[tuple[str, str]]:
        p = self.differentiator.params()
        par = ", ".join(f"{k}={_fmt(v, '.4g') if isinstance(v, float) else v}"
                        for k, v in p.items() if k != "theta")
        rows = [
            ("parameters", par),
            ("cutoff freq. in rad/s", _fmt(self.cutoff, ".2f")),
            ("delay in samples", _fmt(self.delay_samples, ".2f")),
            ("window length (samples)", _fmt(self.window, "d") if self.window else "IIR"),
            ("kappa_P reached", _fmt(self.kappa_p, ".6f")),
            ("cost (3.30a)", _fmt(self.kappa_cost, ".2e")),
            ("J (3.12) in dB", _fmt(self.error_norm_db, ".1f")),
            ("Nyquist att. (realised) in dB", _fmt(self.nyquist_attenuation_db, ".1f")),
            ("local solutions", str(len(self.local_solutions))),
            ("evaluations / seconds", f"{self.evaluations} / {self.seconds:.2f}"),
        ]
        if self.risk is not None:
            rows.insert(0, ("kappa (chosen)", _fmt(self.kappa, ".6g")))
        if self.rmse is not None:
            rows.append((f"est. RMSE of d{self.order}y/dt{self.order}", _fmt(self.rmse, ".4g")))
            if self.rmse_interval is not None:
                lo, hi = self.rmse_interval
                rows.append(("est. RMSE interval", f"{_fmt(lo, '.3g')} to {_fmt(hi, '.3g')}"))
        for name, e in self.relaxed.items():
            unit = f" {e['unit']}" if e.get("unit") else ""
            rows.append((f"RELAXED {name}", f"{_fmt(e['requested'], '.6g')}{unit} -> "
                         f"{_fmt(e['reached'], '.6g')}{unit}"))
        if self.centered:
            rows.append(("powers taken", "about the mean (centred)"))
        return rows

    def __repr__(self) -> str:
        if self.risk is not None:
            head = (f"autotune: {self.family} differentiator, order {self.order}, "
                    f"kappa={self.kappa:g} (kappa='risk')\n  {self.criterion}")
        else:
            head = (f"autotune: {self.family} differentiator, order {self.order}, "
                    f"kappa={self.kappa:g}, prefer={self.prefer}")
        rows = self._rows()
        w = max(len(r[0]) for r in rows)
        lines = [head] + [f"  {k:<{w}}  {v}" for k, v in rows]
        bad = [k for k, c in self.constraints.items() if not c["ok"] and k not in self.relaxed]
        if bad:
            lines.append(f"  VIOLATED: {', '.join(bad)}")
        return "\n".join(lines)

    __str__ = __repr__

    # -- the delay/accuracy front (orthodiff.tuning.front) -----------------------------------
    @functools.cached_property
    def front(self):
        """The delay/accuracy front of this family: the Pareto-optimal designs (delay up,
        estimated RMSE down) over N in {0, 1, 2}, the evaluation points and a coarse grid of
        shapes and scales, with this result's design as a candidate (``front.chosen``).

        Computed on first access (autotune's own time is unchanged) and kept.

        Examples
        --------
        >>> import orthodiff as od
        >>> s = od.examples.two_sines()
        >>> r = od.autotune(s.y, s.ts, family="laguerre")
        >>> fr = r.front
        >>> fr.families, fr.chosen.filter is r.filter
        (('laguerre',), True)
        """
        return _front_of(self, (self.family,), (self,))

    def pick(self, max_delay: float | None = None, *, max_delay_samples: float | None = None):
        """The design of smallest estimated error within a delay budget, from :attr:`front`
        (no re-tuning): ``front.pick(...)``.

        Parameters
        ----------
        max_delay : float, optional
            Budget in seconds.
        max_delay_samples : float, optional
            Budget in samples instead.  Neither: the smallest estimated error of the front.

        Returns
        -------
        FrontPoint
            With ``filter``, ``apply``, ``delay``, ``rmse``, ...

        Raises
        ------
        ValueError
            If the budget is below the smallest delay on the front (named in the message).

        Examples
        --------
        >>> import orthodiff as od
        >>> s = od.examples.two_sines()
        >>> r = od.autotune(s.y, s.ts, family="jacobi")
        >>> p = r.pick(max_delay=2 * r.delay)
        >>> p.delay <= 2 * r.delay and p.rmse <= r.front.pick(max_delay=r.delay).rmse
        True
        """
        return self.front.pick(max_delay, max_delay_samples=max_delay_samples)

    def plot_front(self, ax=None, **kwargs):
        """Draw :attr:`front` (delay against estimated RMSE, the tuned design marked) with
        matplotlib; returns the axes (see :func:`orthodiff.plotting.plot_front`).

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> import matplotlib.pyplot as plt, orthodiff as od
        >>> s = od.examples.two_sines()
        >>> ax = od.autotune(s.y, s.ts, family="hermite").plot_front()
        >>> plt.close(ax.figure)
        """
        return self.front.plot(ax=ax, **kwargs)


def _front_of(res, families, results):
    spec = res.front_spec
    if spec is None:
        raise ValueError("this result has no signal to compute a front from (front_spec is "
                         "None): tune with orthodiff.tuning.autotune")
    return spec.compute(families, results=results)


@dataclass(frozen=True, eq=False, repr=False)
class AutotuneComparison:
    """The results of ``family="all"``, side by side (like Tables 3.8-3.10).

    It can be used like the :class:`AutotuneResult` of the chosen family: every attribute of
    a single result that the comparison does not define itself (``differentiator``,
    ``filter``, ``apply``, ``delay``, ``kappa_p``, ``params``, ...) is that of :attr:`best`.

    Attributes
    ----------
    results : dict
        family -> :class:`AutotuneResult` (families without an admissible design are left out).
    best : AutotuneResult
        The result of the smallest objective (the ``prefer`` criterion: the smallest delay or
        noise gain), or for ``kappa="risk"`` of the smallest estimated derivative RMSE, among
        the families that needed no relaxation; if every family needed one, the family of the
        least relaxation (:func:`relaxation_db`), ties broken by the same criterion.
    seconds : float
        Wall time of the three tunings together (each result's ``seconds`` is its own).
    evaluations : int
        kappa_P evaluations of the three together.

    Examples
    --------
    >>> import orthodiff as od
    >>> s = od.examples.two_sines()
    >>> fast = od.tuning.SearchOptions(n_starts=0, n_local=1, maxiter=5)
    >>> c = od.autotune(s.y, s.ts, family="all", search=fast)
    >>> sorted(c.results), c.best is min(c, key=lambda r: r.objective)
    (['hermite', 'jacobi', 'laguerre'], True)
    >>> c.differentiator is c.best.differentiator and c.filter is c.best.filter
    True
    """

    results: dict
    best: AutotuneResult
    seconds: float

    #: What the comparison hands on to :attr:`best` (the single result's interface).
    DELEGATED = frozenset(
        [f.name for f in fields(AutotuneResult)]
        + ["params", "feasible", "cost", "criterion", "apply", "relaxation_db"])

    def __getattr__(self, name: str):
        # called only for names the comparison does not have itself
        if name in AutotuneComparison.DELEGATED and "best" in self.__dict__:
            return getattr(self.best, name)
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def __dir__(self):
        return sorted(set(super().__dir__()) | AutotuneComparison.DELEGATED)

    def __getitem__(self, family: str) -> AutotuneResult:
        return self.results[family]

    def __iter__(self):
        return iter(self.results.values())

    @property
    def evaluations(self) -> int:
        """kappa_P evaluations of all families."""
        return sum(r.evaluations for r in self.results.values())

    def to_dict(self) -> dict:
        """The comparison as a JSON-ready dict (``best`` names the chosen family)."""
        return {"type": "autotune_comparison", "best": self.best.family, "seconds": self.seconds,
                "results": {k: r.to_dict() for k, r in self.results.items()}}

    def to_json(self, **kw) -> str:
        """:meth:`to_dict` as JSON."""
        return json.dumps(self.to_dict(), **kw)

    def __repr__(self) -> str:
        fams = list(self.results)
        cols = [self.results[f]._rows() for f in fams]
        names = [r[0] for r in cols[0]]
        heads = [f"{f} diff." + (" *" if self.results[f] is self.best else "") for f in fams]
        # the families' rows differ where one relaxed a bound the others did not: align by name
        names = list(dict.fromkeys(n for c in cols for n, _ in c))
        cols = [dict(c) for c in cols]
        table = [[c.get(n, "-") for c in cols] for n in names]
        w0 = max(len(n) for n in names)
        ws = [max(len(h), *(len(row[j]) for row in table)) for j, h in enumerate(heads)]
        r0 = self.best
        if r0.risk is not None:
            among = ("the smallest delay" if r0.prefer == "delay"
                     else "the smallest white-noise gain")
            lines = [f"autotune: order {r0.order}, kappa='risk' (* = chosen), "
                     f"{self.seconds:.2f} s in all",
                     "  each family at the kappa of its smallest estimated derivative RMSE, * "
                     f"the smallest of all; among the designs reaching a kappa, {among}"]
        else:
            lines = [f"autotune: order {r0.order}, kappa={r0.kappa:g}, prefer={r0.prefer} "
                     f"(* = chosen), {self.seconds:.2f} s in all"]
        lines.append("  " + " " * w0 + "  " + "  ".join(h.ljust(w) for h, w in zip(heads, ws)))
        for n_, row in zip(names, table):
            cells = "  ".join(v.ljust(w) for v, w in zip(row, ws))
            lines.append("  " + n_.ljust(w0) + "  " + cells)
        return "\n".join(lines)

    __str__ = __repr__

    # -- the delay/accuracy front over the three families ------------------------------------
    @functools.cached_property
    def front(self):
        """The delay/accuracy front over the three families (see
        :attr:`AutotuneResult.front`), every family's tuned design a candidate and
        :attr:`best` the one marked (``front.chosen``).  Computed on first access.

        Examples
        --------
        >>> import orthodiff as od
        >>> s = od.examples.two_sines()
        >>> fast = od.tuning.SearchOptions(n_starts=0, n_local=1, maxiter=5)
        >>> c = od.autotune(s.y, s.ts, family="all", search=fast)
        >>> c.front.families, c.front.chosen.filter is c.filter
        (('jacobi', 'laguerre', 'hermite'), True)
        """
        others = tuple(r for r in self.results.values() if r is not self.best)
        return _front_of(self.best, ("jacobi", "laguerre", "hermite"), (self.best,) + others)

    def pick(self, max_delay: float | None = None, *, max_delay_samples: float | None = None):
        """:meth:`AutotuneResult.pick` on the three families' :attr:`front`.

        Examples
        --------
        >>> import orthodiff as od
        >>> s = od.examples.two_sines()
        >>> fast = od.tuning.SearchOptions(n_starts=0, n_local=1, maxiter=5)
        >>> c = od.autotune(s.y, s.ts, family="all", search=fast)
        >>> c.pick() is c.front[-1]
        True
        """
        return self.front.pick(max_delay, max_delay_samples=max_delay_samples)

    def plot_front(self, ax=None, **kwargs):
        """:meth:`AutotuneResult.plot_front` of the three families' :attr:`front`.

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> import matplotlib.pyplot as plt, orthodiff as od
        >>> s = od.examples.two_sines()
        >>> fast = od.tuning.SearchOptions(n_starts=0, n_local=1, maxiter=5)
        >>> ax = od.autotune(s.y, s.ts, family="all", search=fast).plot_front()
        >>> plt.close(ax.figure)
        """
        return self.front.plot(ax=ax, **kwargs)


def _jsonable(v):
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, (np.floating, float)):
        f = float(v)
        return f if math.isfinite(f) else (None if math.isnan(f) else str(f))
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, np.bool_):
        return bool(v)
    return v
