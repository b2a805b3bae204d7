"""Convenience layer: design a differentiator by family name, and differentiate in one call.

Examples
--------
>>> import orthodiff as od
>>> sorted(od.FAMILIES)
['hermite', 'jacobi', 'laguerre']
"""

from __future__ import annotations

import math

import numpy as np

from ._validation import as_signal, check_cutoff_below_nyquist, check_order, check_positive
from .families import Hermite, Jacobi, Laguerre
from .families.base import Differentiator

#: The family classes by the name :func:`design` and :func:`differentiate` accept.
FAMILIES = {"jacobi": Jacobi, "laguerre": Laguerre, "hermite": Hermite}
_PARAMS = {
    "jacobi": ("alpha", "beta", "N", "theta"),
    "laguerre": ("alpha", "N", "theta"),
    "hermite": ("N", "mu", "theta"),
}


def design(
    family: str = "jacobi",
    *,
    cutoff: float | None = None,
    cutoff_hz: float | None = None,
    T: float | None = None,
    ts: float | None = None,
    order: int = 1,
    **params,
) -> Differentiator:
    """A continuous differentiator of ``family`` from a cutoff (rad/s or Hz) or a scale T.

    Defaults (the thesis' Table 3.1 designs): Jacobi ``alpha = beta = max(3, order)``,
    Laguerre ``alpha = max(3, order)``, ``N = 1`` and ``theta = "min-delay"``.  A Hermite
    ``mu`` left out is :meth:`Hermite.default_mu` (``(sqrt(2 (N + order) + 1) + 9) T``),
    far enough from lag 0 that the non-causal part of the kernel is below 1e-12 of its mass.
    With ``ts``, a Jacobi window is rounded to whole samples (the returned object holds the
    realised values).

    Parameters
    ----------
    family : {"jacobi", "laguerre", "hermite"}
        The family (case-insensitive); see :data:`FAMILIES`.
    cutoff : float, optional
        Cutoff frequency in rad/s (the family's definition, section 3.1).
    cutoff_hz : float, optional
        Cutoff frequency in Hz.
    T : float, optional
        Time scale in seconds (the window length for Jacobi).  Give exactly one of
        ``cutoff``, ``cutoff_hz`` and ``T``.
    ts : float, optional
        Sampling period in seconds; rounds a Jacobi window to whole samples (ignored, apart
        from its check, by the other families).
    order : int
        Derivative order the design is for (>= 0): it sets the default alpha, beta and the
        default Hermite ``mu``.
    **params
        Family parameters: Jacobi ``alpha, beta, N, theta``; Laguerre ``alpha, N, theta``;
        Hermite ``N, mu, theta``.

    Returns
    -------
    Differentiator
        The continuous design.

    Raises
    ------
    ValueError
        If ``family`` is unknown, a parameter does not belong to the family, not exactly one
        of ``cutoff``, ``cutoff_hz``, ``T`` is given, or a value breaks its rule.

    Examples
    --------
    >>> import orthodiff as od
    >>> d = od.design("laguerre", cutoff=2010.6, alpha=3, N=1)
    >>> d.family, round(d.cutoff, 6)
    ('laguerre', 2010.6)
    >>> od.design("jacobi", T=1.05e-2, ts=1e-3)  # window rounded to 10 samples
    Jacobi(alpha=3.0, beta=3.0, N=1, T=0.01, theta='min-delay')
    """
    fam = str(family).lower()
    if fam not in FAMILIES:
        raise ValueError(f"family={family!r} must be one of {tuple(FAMILIES)}")
    unknown = sorted(set(params) - set(_PARAMS[fam]))
    if unknown:
        raise ValueError(
            f"parameters {unknown} do not apply to family={fam!r} (it takes {_PARAMS[fam]})"
        )
    order = check_order(order)
    given = [x is not None for x in (cutoff, cutoff_hz, T)]
    if sum(given) != 1:
        raise ValueError("give exactly one of cutoff (rad/s), cutoff_hz (Hz) or T (s)")
    if cutoff_hz is not None:
        cutoff = 2 * math.pi * check_positive("cutoff_hz", cutoff_hz)
    if cutoff is not None and ts is not None:
        given = (f"cutoff_hz={cutoff_hz!r} Hz ({cutoff:.6g} rad/s)" if cutoff_hz is not None
                 else None)
        check_cutoff_below_nyquist(check_positive("cutoff", cutoff),
                                   check_positive("ts", ts), given=given)
    p = dict(params)
    p.setdefault("N", 1)
    p.setdefault("theta", "min-delay")
    if fam in ("jacobi", "laguerre"):
        p.setdefault("alpha", max(3.0, float(order)))
    if fam == "jacobi":
        p.setdefault("beta", max(3.0, float(order)))
    cls = FAMILIES[fam]
    if fam == "hermite" and p.get("mu") is None:
        p.pop("mu", None)
        if T is None:
            # mu = default_mu(T) = h T keeps the kernel's shape (also theta = mu / T of a
            # delay-free design), so the cutoff scales as 1 / T: probe at T = 1
            probe = Hermite(N=p["N"], T=1.0, mu=Hermite.default_mu(1.0, p["N"], order),
                            theta=p["theta"])
            T = probe.cutoff / check_positive("cutoff", cutoff)
        p["mu"] = Hermite.default_mu(T, p["N"], order)
    if T is not None:
        T = check_positive("T", T)
        d = cls(T=T, **p)
        if fam == "jacobi" and ts is not None:
            L = max(1, round(T / check_positive("ts", ts)))
            d = d.with_params(T=L * ts)
        return d
    return cls.from_cutoff(cutoff, ts=ts, **p)


def differentiate(
    y,
    ts: float | None = None,
    order: int = 1,
    family: str = "jacobi",
    *,
    cutoff: float | None = None,
    cutoff_hz: float | None = None,
    T: float | None = None,
    method: str | None = None,
    axis: int = -1,
    nan_policy: str = "raise",
    tol: float = 1e-4,
    normalize: str | None = "poly",
    t=None,
    max_gap: float | None = None,
    **params,
) -> np.ndarray:
    """Estimate the ``order``-th derivative of samples ``y`` (spacing ``ts``, or on the time
    stamps ``t``) in one call.

    With ``ts``: designs with :func:`design`, discretises with
    :meth:`Differentiator.discretize` and applies with :meth:`FIRFilter.apply`.  Output k
    estimates ``y^(order)(t_k - delay)``; the first ``window - 1`` outputs are NaN.  Use
    ``design(...).discretize(...)`` to get the filter (and its delay) explicitly.

    With ``t`` (irregular stamps, 1-D ``y``): designs with :func:`design` (no window
    rounding) and estimates with :meth:`Differentiator.estimate` at the stamps; output k
    estimates ``y^(order)(t[k] - delay)``, NaN where the window is not yet filled, holds a
    gap longer than ``max_gap`` or (``nan_policy="propagate"``) a non-finite sample.  Use
    ``design(...).estimate(t, y, order)`` for the delay and the counts of dropped outputs.

    Parameters
    ----------
    y : array_like of float
        The signal: uniformly sampled (``ts``), or one sample per stamp of ``t`` (1-D).
    ts : float, optional
        Sampling period in seconds, > 0.  Give exactly one of ``ts`` and ``t``.
    order : int
        Derivative order (>= 0).
    family : {"jacobi", "laguerre", "hermite"}
        The family, as for :func:`design`.
    cutoff, cutoff_hz, T : float, optional
        Exactly one: the cutoff in rad/s or Hz, or the time scale in seconds.
    method : {"midpoint", "trapezoidal", "zoh", "foh"}, optional
        FIR quadrature rule (:meth:`Differentiator.discretize`); default ``"midpoint"``.
        With ``t`` the rule is the first-order hold on the stamps (``None`` or ``"foh"``).
    axis : int
        Axis of ``y`` along which time runs (with ``t``: ``y`` is 1-D).
    nan_policy : {"raise", "propagate"}
        ``"raise"`` refuses NaN or inf in ``y``; ``"propagate"`` makes NaN exactly the
        outputs whose window holds a non-finite sample (:meth:`FIRFilter.apply`).
    tol : float
        Truncation tolerance for the infinite Laguerre and Hermite kernels.
    normalize : {"poly", "doe", "moment", None}
        Tap normalisation (:meth:`Differentiator.discretize`); with ``t`` one of
        ``"poly"``, ``"doe"``, ``None`` (:meth:`Differentiator.estimate`).
    t : array_like of float, optional
        Time stamps of ``y`` in seconds (strictly increasing, finite): differentiate on the
        actual stamps instead of a uniform grid.
    max_gap : float, optional
        With ``t``: the longest step (seconds) a window may hold, default 4 median steps
        (``np.inf``: no limit).
    **params
        Family parameters, as for :func:`design`.

    Returns
    -------
    numpy.ndarray
        The estimates, the shape of ``y``, in units of ``y`` per second^order: float32 for
        float32 ``y``, complex for complex ``y``, else float64 (:meth:`FIRFilter.apply`).

    Raises
    ------
    TypeError
        If ``y`` is not numeric (bool, datetime64, text, object or masked arrays).
    ValueError
        For a bad argument (see :func:`design` and :meth:`Differentiator.discretize`).

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> t = np.arange(2000) * 2e-4
    >>> dy = od.differentiate(np.sin(2 * np.pi * 10 * t), 2e-4, cutoff=2010.6)
    >>> dy.shape
    (2000,)

    Exact on a ramp after the first ``window - 1`` (here 9) outputs:

    >>> t = np.arange(20) * 1e-3
    >>> dy = od.differentiate(3 * t + 1, 1e-3, T=1e-2)
    >>> int(np.isnan(dy).sum()), round(float(dy[-1]), 9)
    (9, 3.0)

    On jittered stamps (``t`` instead of ``ts``):

    >>> st = np.cumsum(np.random.default_rng(0).uniform(0.6e-3, 1.4e-3, 40))
    >>> dy = od.differentiate(3 * st + 1, t=st, T=1e-2)
    >>> round(float(dy[-1]), 9)
    3.0
    """
    from .discrete.fir import design_fir, taps_of_cells

    if (ts is None) == (t is None):
        raise ValueError("give exactly one of ts (a uniform sampling period in seconds) and t "
                         "(the time stamps of y in seconds)")
    if t is not None:
        if method not in (None, "foh"):
            raise ValueError(f"method={method!r} does not apply with t: on irregular stamps "
                             "the rule is the first-order hold (method=None or 'foh')")
        yy = as_signal("y", y)
        if yy.ndim != 1:
            raise ValueError(f"with t, y must be 1-D (one sample per stamp), got shape "
                             f"{yy.shape}; differentiate each channel separately")
        d = design(family, cutoff=cutoff, cutoff_hz=cutoff_hz, T=T, order=order, **params)
        r = d.estimate(t, yy, order, max_gap=max_gap, normalize=normalize, tol=tol,
                       nan_policy=nan_policy)
        return np.asarray(r)
    if max_gap is not None:
        raise ValueError("max_gap applies to irregular stamps only (pass t instead of ts)")
    method = "midpoint" if method is None else method
    y = as_signal("y", y, complex_ok=True)  # the input rule of FIRFilter.apply, checked first
    ts = check_positive("ts", ts)
    d = design(family, cutoff=cutoff, cutoff_hz=cutoff_hz, T=T, ts=ts, order=order, **params)
    # the window (counted, not computed), checked against the signal before any tap exists
    realised, cells = d.fir_window(ts, order=order, tol=tol)
    n_taps = taps_of_cells(cells, method)
    if isinstance(axis, (int, np.integer)) and -y.ndim <= axis < y.ndim:
        n = y.shape[axis]
        if n_taps > n:
            raise ValueError(
                f"y has {n} samples along axis={axis}, fewer than the filter window of "
                f"{n_taps} samples (T={realised.T!r} s at ts={ts!r} s): record a longer "
                "signal, or shorten the window (a higher cutoff or a smaller T)"
            )
    f = design_fir(realised, ts, order, method, normalize=normalize, cells=cells, check=True)
    return f.apply(y, axis=axis, nan_policy=nan_policy)
