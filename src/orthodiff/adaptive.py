"""Adaptive differentiation: re-tuning from kappa_P over a sliding window (thesis 3.4.3, q. 4).

The thesis asks how the automatic tuning of section 3.4 can design adaptive differentiators,
"the computation of new parameters can then be automatically triggered, if the quantity (3.29)
exceeds a given threshold" (chapter 6).  :class:`AdaptiveDifferentiator` does exactly that:

* it keeps the last ``window`` samples;
* once the window is full it tunes a filter on it (:func:`orthodiff.tuning.autotune`);
* every ``check_every`` samples it measures kappa_P (3.29) of the current filter's order-0
  companion over the window; when it leaves ``[kappa - band, kappa + band]`` it re-tunes on the
  window (``retune="scale"``: keep the shape, solve the scale again, falling back to a full
  search if the constraints break; ``retune="full"``: a full search);
* the switch is bumpless: the new FIR filter starts warm on the stored history and the output
  cross-fades linearly from the old to the new estimate over ``crossfade`` samples.

The outputs before the first tuning are NaN.  Processing is sample-exact for any chunking
(``process`` runs the same per-sample logic as ``step``).
"""

from __future__ import annotations

import math
import warnings
from collections import deque
from dataclasses import dataclass, replace

import numpy as np

from ._validation import (
    OrthodiffWarning,
    check_choice,
    check_chunk,
    check_int,
    check_order,
    check_positive,
    check_sample,
)

__all__ = ["AdaptiveDifferentiator", "SwitchEvent"]

_FINITE_HINT = "the adaptive differentiator needs finite samples (it has no nan_policy)"

#: autotune's keywords (other than the ones the differentiator sets itself).
_TUNE_KEYWORDS = ("N", "theta", "center", "constraints", "search", "realization", "progress")


@dataclass(frozen=True)
class SwitchEvent:
    """One (re-)tuning: at sample ``index`` (0-based, counted from the first ``step``).

    Attributes
    ----------
    index : int
        The sample at which the new filter took over.
    kappa_p_before, kappa_p_after : float
        kappa_P (3.29) of the old filter on the window (NaN at the first tuning) and of the
        new one.
    params : dict
        The new design's parameters.
    delay : float
        The new filter's delay (s).
    window : int
        The new filter's window (samples).
    mode : {"initial", "scale", "full"}
        The first tuning, a re-solve of the scale only, or a full search.

    Examples
    --------
    >>> e = SwitchEvent(index=999, kappa_p_before=float("nan"), kappa_p_after=0.99,
    ...                 params={"alpha": 3.0}, delay=2e-3, window=40, mode="initial")
    >>> e.mode, e.window
    ('initial', 40)
    """

    index: int
    kappa_p_before: float
    kappa_p_after: float
    params: dict
    delay: float
    window: int
    mode: str  # "initial", "scale" or "full"


class AdaptiveDifferentiator:
    """Streaming n-th derivative estimator that re-tunes itself from kappa_P.

    Parameters
    ----------
    ts : float
        Sampling period (s).
    order : int
        Derivative order.
    family : {"jacobi", "laguerre", "hermite"}
    kappa : float
        Target power ratio (3.29).
    band : float
        Re-tune when the measured kappa_P leaves ``[kappa - band, kappa + band]``.
    window : int
        Length of the sliding window of past samples (tuning and kappa_P measurement).
    check_every : int, optional
        Samples between kappa_P checks (default ``window // 8``).
    crossfade : int, optional
        Samples of the linear cross-fade at a switch (default 64; 0 switches hard).
    retune : {"scale", "full"}
        What a re-tuning solves: the scale at the current shape (falling back to a full search
        if that breaks a constraint) or a full search.
    **tune_kwargs
        Passed to :func:`orthodiff.tuning.autotune`: ``N``, ``theta``, ``center``,
        ``constraints``, ``search``, ``realization`` (FIR only) and ``progress``; the former
        flat keywords (``j_max=``, ``n_starts=``, ...) are accepted with a DeprecationWarning.

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff.adaptive import AdaptiveDifferentiator
    >>> from orthodiff.tuning import SearchOptions
    >>> ts = 2e-4
    >>> t = np.arange(3000) * ts
    >>> y = np.sin(2 * np.pi * 10 * t) + 0.2 * np.sin(2 * np.pi * 80 * t)
    >>> ad = AdaptiveDifferentiator(ts, order=1, family="laguerre", kappa=0.995, window=1000,
    ...                             search=SearchOptions(n_starts=2, n_local=1, maxiter=15))
    >>> out = ad.process(y)
    >>> bool(np.isnan(out[:999]).all() and np.isfinite(out[1000:]).all())
    True
    """

    def __init__(self, ts: float, order: int = 1, family: str = "laguerre", kappa: float = 0.99,
                 *, band: float = 0.003, window: int = 2000, check_every: int | None = None,
                 crossfade: int = 64, retune: str = "scale", **tune_kwargs):
        from .tuning.options import resolve_options
        from .tuning.problem import FAMILIES, check_kappa

        self.ts = check_positive("ts", ts)
        self.order = check_order(order)
        check_choice("family", family, FAMILIES)
        self.family = family
        self.kappa = check_kappa(kappa)
        band = float(band)
        if not (0 < band < 1):
            raise ValueError(f"band={band!r} must lie in (0, 1)")
        self.band = band
        self.window = check_int("window", window, 2 * (self.order + 2) + 1)
        self.check_every = check_int(
            "check_every", check_every if check_every is not None else max(1, window // 8), 1)
        self.crossfade = check_int("crossfade", crossfade, 0)
        if retune not in ("scale", "full"):
            raise ValueError(f"retune={retune!r} must be 'scale' or 'full'")
        self.retune = retune
        passed = {k: tune_kwargs.pop(k) for k in _TUNE_KEYWORDS if k in tune_kwargs}
        constraints, search, realization = resolve_options(
            passed.pop("constraints", None), passed.pop("search", None),
            passed.pop("realization", "fir"), tune_kwargs, caller="AdaptiveDifferentiator")
        if realization.kind != "fir":
            raise ValueError("the adaptive differentiator switches FIR filters "
                             "(realization='fir')")
        #: The keyword arguments of every :func:`orthodiff.tuning.autotune` call.
        self.tune_kwargs = {**passed, "constraints": constraints, "search": search,
                            "realization": realization}
        self.reset()

    # ------------------------------------------------------------------ state
    def reset(self) -> None:
        """Forget the history, the filter and the events."""
        self._hist: deque = deque(maxlen=self.window)
        self._k = 0
        self._since_check = 0
        self._filt = None  # order-n FIR
        self._filt0 = None  # order-0 FIR of the same design
        self._old = None  # filter faded out
        self._fade_left = 0
        self.result = None
        self.events: list[SwitchEvent] = []

    @property
    def filter(self):
        """The current n-th derivative FIR filter (None before the first tuning)."""
        return self._filt

    @property
    def delay(self) -> float:
        """Delay (s) of the current filter (NaN before the first tuning)."""
        return math.nan if self._filt is None else self._filt.delay

    # ------------------------------------------------------------------ running
    def step(self, x: float) -> float:
        """Take one sample; return the derivative estimate (NaN before the first tuning).

        Examples
        --------
        >>> ad = AdaptiveDifferentiator(1e-3, window=100)
        >>> ad.step(0.5)
        nan
        """
        x = check_sample(x, self._k, hint=_FINITE_HINT)
        self._hist.append(x)
        self._k += 1
        if self._filt is None:
            if len(self._hist) < self.window:
                return math.nan
            self._tune("initial", math.nan)
        else:
            self._since_check += 1
            if self._since_check >= self.check_every:
                self._since_check = 0
                kp = self._measure()
                if abs(kp - self.kappa) > self.band:
                    self._tune(self.retune, kp)
        out = self._apply(self._filt)
        if self._fade_left > 0:
            lam = 1.0 - self._fade_left / (self.crossfade + 1)
            out = lam * out + (1.0 - lam) * self._apply(self._old)
            self._fade_left -= 1
            if self._fade_left == 0:
                self._old = None
        return out

    def process(self, chunk) -> np.ndarray:
        """Run :meth:`step` over a chunk (the same per-sample logic: chunking never matters)."""
        arr = check_chunk(chunk, self._k, hint=_FINITE_HINT)
        return np.array([self.step(v) for v in arr])

    # ------------------------------------------------------------------ internals
    def _apply(self, f) -> float:
        taps = f.taps
        L = taps.size
        h = self._hist
        # newest sample first: sum taps[i] y[k - i]
        recent = np.fromiter((h[-1 - i] for i in range(L)), dtype=np.float64, count=L)
        return float(np.dot(taps, recent))

    def _measure(self) -> float:
        from .tuning import kappa_p

        # the powers as the tuner took them (about the mean for derivatives by default)
        return kappa_p(self._filt0, np.asarray(self._hist), center=self.result.centered)

    def _tune(self, mode: str, kp_before: float) -> None:
        from .tuning import autotune

        y = np.asarray(self._hist)
        res = None
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", OrthodiffWarning)
            if mode == "scale" and self.result is not None:
                res = self._rescale(y)
            if res is None:
                try:
                    # strict: a window without an admissible design keeps the current
                    # filter rather than taking a relaxed one
                    res = autotune(y, self.ts, order=self.order, family=self.family,
                                   kappa=self.kappa, strict=True, **self.tune_kwargs)
                except ValueError:
                    if self._filt is None:
                        raise
                    return  # keep the current filter: nothing admissible on this window
                mode = "full" if mode != "initial" else "initial"
        new = res.fir_filter
        if self._filt is not None and self.crossfade > 0:
            self._old = self._filt
            self._fade_left = self.crossfade
        self._filt = new
        d = res.differentiator
        self._filt0 = d.discretize(self.ts, 0, res.fir_filter.method,
                                   normalize=res.fir_filter.normalize,
                                   tol=self.tune_kwargs["realization"].tol)
        self.result = res
        self.events.append(SwitchEvent(index=self._k - 1, kappa_p_before=kp_before,
                                       kappa_p_after=res.kappa_p, params=d.params(),
                                       delay=new.delay, window=new.window, mode=mode))

    def _rescale(self, y):
        """Same shape, new scale; None if it fails or breaks a constraint."""
        from .tuning import autotune

        p = self.result.differentiator.params()
        kw = dict(self.tune_kwargs)
        search = kw["search"]
        if self.family == "jacobi":
            search = replace(search, bounds={"alpha": (p["alpha"] - 1e-9, p["alpha"] + 1e-9),
                                             "beta": (p["beta"] - 1e-9, p["beta"] + 1e-9)})
        elif self.family == "laguerre":
            search = replace(search, bounds={"alpha": (p["alpha"] - 1e-9, p["alpha"] + 1e-9)})
        kw["search"] = replace(search, n_starts=0, n_local=1, maxiter=2)
        try:
            res = autotune(y, self.ts, order=self.order, family=self.family, kappa=self.kappa,
                           strict=True, **kw)
        except ValueError:
            return None
        return res if res.feasible else None
