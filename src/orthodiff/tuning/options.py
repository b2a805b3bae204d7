"""The option groups of :func:`orthodiff.tuning.autotune`: what the filter must satisfy
(:class:`Constraints`), how the shape is searched (:class:`SearchOptions`) and how the design
is realised (:class:`Realization`).

Every group is a frozen dataclass checked on construction (a ValueError names the value and the
rule); checks that need the sampling period, the family or the record length are made by the
tuner.  ``dataclasses.replace`` derives a variant: ``replace(SearchOptions(), seed=3)``.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

from .._validation import check_choice, check_int, check_positive, check_real, warn

__all__ = [
    "PREFER",
    "REALIZATIONS",
    "STRATEGIES",
    "Constraints",
    "Realization",
    "SearchOptions",
    "FLAT_KEYWORDS",
    "resolve_options",
]

PREFER = ("delay", "noise")
STRATEGIES = ("multistart", "differential_evolution")
REALIZATIONS = ("fir", "iir")


@dataclass(frozen=True)
class Constraints:
    """What the tuned filter must satisfy (problem (3.30) and the outlook of chapter 6).

    Parameters
    ----------
    j_max : float
        Bound in dB on the error norm J (3.12) of the n-th derivative FIR filter (3.30b).
    kn_max : float
        Bound in dB on the relative Nyquist attenuation
        ``w_N^n |G(w_N)| / (w_c^n |G(w_c)|)`` (3.30c).
    max_delay : float, optional
        Largest tolerable delay in seconds (Remark 3.1).
    disturbances : sequence of (w, max_db)
        Known disturbance frequencies (rad/s, below Nyquist) and the largest relative
        attenuation ``w^n |G(w)| / (w_c^n |G(w_c)|)`` in dB allowed there (the eigenmode of
        section 4.1).
    group_delay_band : (w1, w2), optional
        A band in rad/s (``0 <= w1 < w2 <= pi/ts``) on which
        ``group_delay_weights[0] * mean + group_delay_weights[1] * variance`` of the group
        delay is added to the objective: a penalty rather than a bound (chapter 6).
    group_delay_weights : (float, float)
        The two weights (>= 0) of the group-delay penalty.
    integer_alpha : bool
        Laguerre only: restrict alpha to integers (realisable as an IIR filter).

    Examples
    --------
    >>> from orthodiff.tuning import Constraints
    >>> c = Constraints(j_max=-70, disturbances=[(5000, -40)])
    >>> c.j_max, c.disturbances
    (-70.0, ((5000.0, -40.0),))
    >>> Constraints(j_max=float("inf"))
    Traceback (most recent call last):
    ...
    ValueError: j_max=inf must be finite
    """

    j_max: float = -60.0
    kn_max: float = -50.0
    max_delay: float | None = None
    disturbances: tuple = ()
    group_delay_band: tuple[float, float] | None = None
    group_delay_weights: tuple[float, float] = (1.0, 1.0)
    integer_alpha: bool = False

    def __post_init__(self):
        j_max, kn_max = check_real("j_max", self.j_max), check_real("kn_max", self.kn_max)
        max_delay = self.max_delay
        if max_delay is not None:
            max_delay = check_positive("max_delay", max_delay)
        dist = []
        for item in self.disturbances or ():
            try:
                w, a = item
            except (TypeError, ValueError):
                raise ValueError(
                    f"disturbances entry {item!r} must be a pair (w in rad/s, max_db)") from None
            dist.append((check_positive("disturbance frequency", w),
                         check_real("disturbance max_db", a)))
        band = self.group_delay_band
        if band is not None:
            try:
                w1, w2 = band
            except (TypeError, ValueError):
                raise ValueError(f"group_delay_band={band!r} must be a pair (w1, w2) in rad/s") \
                    from None
            w1, w2 = check_real("group_delay_band w1", w1), check_real("group_delay_band w2", w2)
            if not (0 <= w1 < w2):
                raise ValueError(f"group_delay_band={band!r} must satisfy 0 <= w1 < w2")
            band = (w1, w2)
        gdw = tuple(check_real("group_delay_weights", v) for v in self.group_delay_weights)
        if len(gdw) != 2 or min(gdw) < 0:
            raise ValueError(f"group_delay_weights={self.group_delay_weights!r} must be two "
                             "numbers >= 0")
        for name, value in (("j_max", j_max), ("kn_max", kn_max), ("max_delay", max_delay),
                            ("disturbances", tuple(dist)), ("group_delay_band", band),
                            ("group_delay_weights", gdw),
                            ("integer_alpha", bool(self.integer_alpha))):
            object.__setattr__(self, name, value)


@dataclass(frozen=True)
class SearchOptions:
    """Which point of the level set ``kappa_P = kappa`` to take and how to search for it.

    Parameters
    ----------
    prefer : {"delay", "noise"}
        The secondary objective: the smallest delay, or the smallest white-noise gain of the
        derivative filter.
    strategy : {"multistart", "differential_evolution"}
        Global search over the shape; both are deterministic for a given ``seed``.
    seed : int
        Seed of the Sobol starts / of differential evolution.
    n_starts : int, optional
        Sobol starts (default 8 for Jacobi, 6 for Laguerre; 0: only the systematic shape).
    n_local : int
        Local solves from the best distinct starts.
    maxiter : int
        Iterations per local solve (generations of differential evolution).
    popsize : int
        Population multiplier of differential evolution.
    bounds : dict, optional
        ``{"alpha": (lo, hi), "beta": (lo, hi)}``; default ``(order - 1 + 0.05, 16)``.
    max_window : int, optional
        Longest FIR window in samples (default half the record: kappa_P needs valid outputs).

    Examples
    --------
    >>> from dataclasses import replace
    >>> from orthodiff.tuning import SearchOptions
    >>> fast = SearchOptions(n_starts=3, n_local=1, maxiter=15)
    >>> replace(fast, prefer="noise").prefer
    'noise'
    >>> SearchOptions(strategy="random")
    Traceback (most recent call last):
    ...
    ValueError: strategy='random' must be one of ('multistart', 'differential_evolution')
    """

    prefer: str = "delay"
    strategy: str = "multistart"
    seed: int = 0
    n_starts: int | None = None
    n_local: int = 3
    maxiter: int = 40
    popsize: int = 8
    bounds: dict | None = None
    max_window: int | None = None

    def __post_init__(self):
        check_choice("prefer", self.prefer, PREFER)
        check_choice("strategy", self.strategy, STRATEGIES)
        values = {"seed": check_int("seed", self.seed, 0),
                  "n_local": check_int("n_local", self.n_local, 1),
                  "maxiter": check_int("maxiter", self.maxiter, 1),
                  "popsize": check_int("popsize", self.popsize, 1)}
        if self.n_starts is not None:
            values["n_starts"] = check_int("n_starts", self.n_starts, 0)
        if self.max_window is not None:
            values["max_window"] = check_int("max_window", self.max_window, 1)
        if self.bounds is not None:
            if not isinstance(self.bounds, dict):
                raise ValueError(f"bounds={self.bounds!r} must be a dict of shape bounds, e.g. "
                                 "{'alpha': (1.0, 10.0)}")
            values["bounds"] = dict(self.bounds)
        for name, value in values.items():
            object.__setattr__(self, name, value)


@dataclass(frozen=True)
class Realization:
    """How the tuned design is discretised and which filter is returned.

    Parameters
    ----------
    kind : {"fir", "iir"}
        ``"iir"`` (Laguerre, implies integer alpha) returns ``Laguerre.to_iir`` as the result's
        ``filter``; the constraints are checked on the FIR discretisation, as in section 3.4.2.
    method, normalize, tol
        FIR discretisation options (see :meth:`Differentiator.discretize`).
    iir_method : str
        Discretisation of the IIR realisation (see :meth:`Laguerre.to_iir`).

    Examples
    --------
    >>> from orthodiff.tuning import Realization
    >>> Realization("iir").kind, Realization().method
    ('iir', 'midpoint')
    """

    kind: str = "fir"
    method: str = "midpoint"
    normalize: str | None = "poly"
    tol: float = 1e-4
    iir_method: str = "bilinear"

    def __post_init__(self):
        from ..discrete import iir
        from ..discrete.fir import METHODS, NORMALIZATIONS

        check_choice("realization", self.kind, REALIZATIONS)
        check_choice("method", self.method, METHODS)
        check_choice("normalize", self.normalize, NORMALIZATIONS)
        check_choice("iir_method", self.iir_method, iir.METHODS)
        tol = check_positive("tol", self.tol)
        if tol >= 0.5:
            raise ValueError(f"tol={self.tol!r} must be < 0.5")
        object.__setattr__(self, "tol", tol)


#: The flat keywords of the former ``autotune`` signature and the option group they moved to
#: (accepted with a DeprecationWarning for one release).
FLAT_KEYWORDS = {
    **{f.name: "constraints" for f in fields(Constraints)},
    **{f.name: "search" for f in fields(SearchOptions)},
    **{f.name: "realization" for f in fields(Realization) if f.name != "kind"},
}

_GROUPS = {"constraints": Constraints, "search": SearchOptions, "realization": Realization}


def resolve_options(constraints=None, search=None, realization="fir", flat=None, *,
                    caller: str = "autotune"):
    """The three option groups from ``autotune``'s arguments, the deprecated flat keywords
    ``flat`` mapped onto them (with one DeprecationWarning naming the new places).

    Parameters
    ----------
    constraints : Constraints, optional
    search : SearchOptions, optional
    realization : {"fir", "iir"} or Realization
        A string is short for ``Realization(kind=realization)``.
    flat : dict, optional
        Former keywords (``j_max=``, ``seed=``, ``method=``, ...; see :data:`FLAT_KEYWORDS`).
        A flat keyword of a group also given as an object is refused, as is an unknown name.
    caller : str
        The function named in the messages.

    Returns
    -------
    (Constraints, SearchOptions, Realization)

    Examples
    --------
    >>> import warnings
    >>> from orthodiff.tuning.options import resolve_options
    >>> with warnings.catch_warnings(record=True) as w:
    ...     warnings.simplefilter("always")
    ...     c, s, r = resolve_options(flat={"j_max": -70, "seed": 3})
    >>> c.j_max, s.seed, r.kind
    (-70.0, 3, 'fir')
    >>> str(w[0].message).startswith("autotune(j_max=..., seed=...) is deprecated: pass "
    ...                              "constraints=Constraints(j_max=...), search=")
    True
    """
    groups = {"constraints": constraints, "search": search,
              "realization": Realization(kind=realization) if isinstance(realization, str)
              else realization}
    for name, value in groups.items():
        if value is not None and not isinstance(value, _GROUPS[name]):
            raise ValueError(f"{name}={value!r} must be a {_GROUPS[name].__name__} (or None)")
    flat = dict(flat or {})
    unknown = sorted(set(flat) - set(FLAT_KEYWORDS))
    if unknown:
        raise ValueError(f"{caller}() got unknown keyword(s) {unknown}; its options are "
                         "constraints=Constraints(...), search=SearchOptions(...) and "
                         "realization=Realization(...)")
    moved: dict = {}
    for k, v in flat.items():
        moved.setdefault(FLAT_KEYWORDS[k], {})[k] = v
    if moved:
        given = {"constraints": constraints is not None, "search": search is not None,
                 "realization": not isinstance(realization, str)}
        for g, kw in moved.items():
            if given[g]:
                raise ValueError(f"{caller}() got {g}= and the keyword(s) {sorted(kw)} of the "
                                 f"same group: put them into {g}")
        places = ", ".join(f"{g}={_GROUPS[g].__name__}(" + ", ".join(f"{k}=..." for k in kw)
                           + ")" for g, kw in moved.items())
        warn(f"{caller}(" + ", ".join(f"{k}=..." for k in flat) + ") is deprecated: pass "
             + places, DeprecationWarning)
        for g, kw in moved.items():
            groups[g] = replace(groups[g] or _GROUPS[g](), **kw)
    return (groups["constraints"] or Constraints(), groups["search"] or SearchOptions(),
            groups["realization"])

