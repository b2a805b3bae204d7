"""Approximate inversion of analogue anti-aliasing filters (thesis 3.3.2).

An analogue filter ``sum_i a_i y^(i) = u`` is inverted from samples of its output ``y`` by a
bank of differentiators: ``u_hat^(m) = sum_i a_i g^(i+m) * y``.  All the filters come from one
differentiator, so they share one delay and ``u_hat^(m)(t_k)`` estimates ``u^(m)(t_k - delay)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._validation import as_float_array, check_int, check_positive, check_real
from ..families.base import Differentiator
from ..families.jacobi import Jacobi
from ..families.laguerre import Laguerre
from .residual import LinearResidual, ResidualTerm

__all__ = ["Reconstruction", "invert_filter", "rc_case_study", "RC_TABLE_3_7"]

#: Table 3.7: window (samples), delay (samples) and cutoff (rad/s) of the two designs.
RC_TABLE_3_7 = {"laguerre": {"window": 19, "delay": 2, "cutoff": 2356.19},
                "jacobi": {"window": 11, "delay": 3, "cutoff": 1220.09}}


@dataclass(frozen=True, eq=False)
class Reconstruction:
    """Result of :func:`invert_filter`.

    Attributes
    ----------
    u : ndarray
        ``u_hat^(m)`` at the sample times (NaN during the warm-up); estimates
        ``u^(m)(t_k - delay)``.
    delay : float
        Delay in seconds (``delay_samples`` in samples).
    window : int
        Longest FIR window in samples.
    ts : float
        Sampling period (s).
    m : int
        Derivative order of the reconstructed input.
    residual : LinearResidual
        The filter bank (batch and streaming).

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> from orthodiff.detection import invert_filter
    >>> d = od.Jacobi.from_cutoff(1220.09, alpha=5, beta=5, N=1, ts=8e-4)
    >>> rec = invert_filter([1.0, 8.2e-3], np.ones(100), 8e-4, d)
    >>> rec.window, round(rec.delay_samples, 2), rec.m
    (11, 3.47, 0)
    """

    u: np.ndarray
    delay: float
    ts: float
    window: int
    m: int
    residual: LinearResidual = field(repr=False)

    @property
    def delay_samples(self) -> float:
        """The delay in samples."""
        return self.delay / self.ts


def invert_filter(a, y, ts: float, differentiator: Differentiator, *, m: int = 0,
                  method: str = "midpoint", normalize: str | None = "poly") -> Reconstruction:
    """Reconstruct ``u^(m)`` of ``sum_i a_i y^(i) = u`` from samples ``y``.

    Parameters
    ----------
    a : sequence of float
        ``a_0, ..., a_n`` (``a_0`` multiplies ``y``); e.g. an RC filter ``tau y' + y = u`` is
        ``[1, tau]``.
    y : array_like
        Samples of the filter output, period ``ts``.
    differentiator : Differentiator
        Admissible for the order ``n + m`` (e.g. Jacobi alpha, beta > n + m - 1).
    m : int
        Derivative order of the reconstructed input.
    method, normalize : str
        Passed to :meth:`Differentiator.discretize` (``normalize="doe"`` makes every filter
        exact up to its degree of exactness).

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> from orthodiff.detection import invert_filter
    >>> ts, tau = 8e-4, 8.2e-3
    >>> t = np.arange(2000) * ts
    >>> y = 1 - np.exp(-t / tau)                     # RC response to u = 1
    >>> d = od.Jacobi.from_cutoff(1220.09, alpha=5, beta=5, N=1, ts=ts)
    >>> rec = invert_filter([1.0, tau], y, ts, d)
    >>> bool(np.allclose(rec.u[200:], 1.0, atol=1e-6))
    True
    """
    coeffs = [check_real("a", v) for v in np.atleast_1d(np.asarray(a, dtype=float))]
    if not coeffs or all(c == 0 for c in coeffs):
        raise ValueError(f"a={a!r} must hold at least one non-zero coefficient")
    m = check_int("m", m, 0)
    ts = check_positive("ts", ts)
    y = as_float_array("y", y)
    if y.ndim != 1:
        raise ValueError(f"y must be 1-D, got shape {y.shape}")
    if not isinstance(differentiator, Differentiator):
        raise ValueError(f"differentiator={differentiator!r} must be a Differentiator")
    terms = []
    for i, c in enumerate(coeffs):
        if c == 0:
            continue
        f = differentiator.discretize(ts, order=i + m, method=method, normalize=normalize)
        terms.append(ResidualTerm(f, c, "y"))
    res = LinearResidual(tuple(terms), name="anti-aliasing inversion")
    u = res.apply(y)
    return Reconstruction(u=u, delay=res.delay, ts=ts, window=res.warmup + 1, m=m, residual=res)


def rc_case_study(family: str = "laguerre", *, tau: float = 8.2e-3, ts: float = 0.8e-3,
                  duration: float = 1.0, noise_std: float = 0.0, seed: int = 0,
                  cutoff: float | None = None) -> dict:
    """The RC example of 3.3.2 on a synthetic record.

    ``u = 2.5 sin(2 pi 10 t) + 1.75 sin(2 pi 80 t)`` through ``tau y' + y = u`` (steady state,
    exact), sampled every ``ts``, optional white noise ``noise_std`` (V) on ``y``; N = 1,
    alpha = beta = 5 and the cutoffs of Table 3.7.  Returns window, delay (samples and s),
    RMS and maximum error of ``u_hat(t_k)`` against ``u(t_k - delay)``, and the RMS error of
    ``y(t_k)`` itself against ``u(t_k)`` for comparison.

    Parameters
    ----------
    family : {"laguerre", "jacobi"}
        The design of Table 3.7.
    tau : float
        Time constant of the RC filter (s).
    ts : float
        Sampling period (s).
    duration : float
        Length of the record (s).
    noise_std : float
        Standard deviation of white noise added to ``y`` (V).
    seed : int
        Seed of the noise.
    cutoff : float, optional
        Cutoff (rad/s) instead of Table 3.7's.

    Returns
    -------
    dict
        ``family``, ``cutoff``, ``T``, ``window``, ``delay_samples``, ``delay``,
        ``rms_error``, ``max_error``, ``rms_error_raw_output``, ``thesis`` (Table 3.7's row),
        ``noise_std``.

    Examples
    --------
    >>> from orthodiff.detection import rc_case_study
    >>> r = rc_case_study("jacobi", duration=0.2)
    >>> r["window"], bool(r["rms_error"] < 0.1 * r["rms_error_raw_output"])
    (11, True)
    """
    if family not in RC_TABLE_3_7:
        raise ValueError(f"family={family!r} must be one of {tuple(RC_TABLE_3_7)}")
    wc = RC_TABLE_3_7[family]["cutoff"] if cutoff is None else check_positive("cutoff", cutoff)
    if family == "laguerre":
        d = Laguerre.from_cutoff(wc, alpha=5, N=1)
    else:
        d = Jacobi.from_cutoff(wc, alpha=5, beta=5, N=1, ts=ts)
    amps, freqs = (2.5, 1.75), (10.0, 80.0)
    n = int(round(duration / ts))
    t = np.arange(n) * ts

    def u_of(tt):
        return sum(A * np.sin(2 * math.pi * f * tt) for A, f in zip(amps, freqs))

    y = np.zeros(n)
    for A, f in zip(amps, freqs):
        w = 2 * math.pi * f
        y += A / math.hypot(1.0, w * tau) * np.sin(w * t - math.atan(w * tau))
    if noise_std:
        y = y + np.random.default_rng(seed).normal(0.0, noise_std, n)
    rec = invert_filter([1.0, tau], y, ts, d)
    ok = np.isfinite(rec.u)
    err = rec.u[ok] - u_of(t[ok] - rec.delay)
    raw = y - u_of(t)
    return {"family": family, "cutoff": wc, "T": d.T, "window": rec.window,
            "delay_samples": rec.delay_samples, "delay": rec.delay,
            "rms_error": float(np.sqrt(np.mean(err**2))), "max_error": float(np.max(np.abs(err))),
            "rms_error_raw_output": float(np.sqrt(np.mean(raw**2))),
            "thesis": RC_TABLE_3_7[family], "noise_std": noise_std}
