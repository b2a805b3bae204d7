"""FIR discretisation of a continuous differentiator (thesis 3.2.1) and its batch application."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.polynomial import legendre as npleg

from .._validation import as_float_array, check_axis, check_choice, check_order, check_positive
from .base import Cost, DiscreteFilter

if TYPE_CHECKING:  # pragma: no cover
    from ..families.base import Differentiator

NAN_POLICIES = ("raise", "propagate")

# Above this many taps an overlap-add FFT convolution beats numpy's direct loop (measured in
# benchmarks/bench_fir.py on a two-core x86_64 machine).
_FFT_MIN_TAPS = 128


@dataclass(frozen=True, eq=False)
class FIRFilter(DiscreteFilter):
    """A discrete FIR differentiator: ``out[k] = sum_i taps[i] * y[k - i]``.

    ``out[k]`` estimates ``y^(order)(t_k - delay)``.  Immutable; use :meth:`apply` for batch
    data.

    Attributes
    ----------
    taps : ndarray
        Filter coefficients (read-only), newest sample first.
    ts : float
        Sampling period in seconds.
    order : int
        Derivative order.
    delay : float
        Delay of the estimate in seconds (includes the half sample of the mid-point rule).
    method : str
        Quadrature rule used.
    normalize : str or None
        Tap correction applied.
    differentiator : Differentiator or None
        The realised continuous design the taps come from.
    """

    taps: np.ndarray
    ts: float
    order: int
    delay: float
    method: str = "custom"
    normalize: str | None = None
    differentiator: Differentiator | None = field(default=None, repr=False)

    def __post_init__(self):
        taps = np.array(self.taps, dtype=np.float64, copy=True).ravel()
        if taps.size == 0:
            raise ValueError("taps must not be empty")
        if not np.all(np.isfinite(taps)):
            raise ValueError("taps must be finite")
        taps.setflags(write=False)
        object.__setattr__(self, "taps", taps)
        object.__setattr__(self, "ts", check_positive("ts", self.ts))
        object.__setattr__(self, "order", check_order(self.order))
        object.__setattr__(self, "delay", float(self.delay))

    @property
    def delay_samples(self) -> float:
        """Delay in samples (may be fractional)."""
        return self.delay / self.ts

    @property
    def window(self) -> int:
        """Number of taps (the filter's memory in samples)."""
        return int(self.taps.size)

    @property
    def window_seconds(self) -> float:
        return self.window * self.ts

    def moments(self, degree: int) -> np.ndarray:
        """``sum_i taps[i] (delay - i ts)^j / j!``, j = 0..degree (exact: ``delta_{j,order}``)."""
        lag = self.delay - np.arange(self.window) * self.ts
        return np.array(
            [np.dot(self.taps, lag**j) / math.factorial(j) for j in range(degree + 1)]
        )

    def apply(self, y, axis: int = -1, *, nan_policy: str = "raise") -> np.ndarray:
        """Filter ``y`` along ``axis``; same shape out, float64.

        The first ``window - 1`` outputs along ``axis`` are NaN (warm-up: the window is not yet
        full).  ``nan_policy="raise"`` (default) refuses NaN or inf in ``y``;
        ``"propagate"`` makes exactly the outputs whose window contains a non-finite sample
        NaN and computes the others.

        >>> import numpy as np, orthodiff as od
        >>> f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
        >>> t = np.arange(100) * 1e-3
        >>> out = f.apply(3 * t + 100)
        >>> bool(np.allclose(out[f.window - 1:], 3))
        True
        """
        check_choice("nan_policy", nan_policy, NAN_POLICIES)
        y = as_float_array("y", y)
        if y.ndim == 0:
            raise ValueError("y must be an array with at least one dimension")
        ax = check_axis(axis, y.ndim)
        n = y.shape[ax]
        L = self.window
        if n == 0:
            raise ValueError(f"y is empty along axis={axis}; the filter window is {L} samples")
        if n < L:
            raise ValueError(
                f"y has {n} samples along axis={axis}, fewer than the filter window of {L} "
                f"samples ({L * self.ts!r} s)"
            )
        x = np.moveaxis(y, ax, -1)
        out = np.empty(x.shape)
        out[..., : L - 1] = np.nan
        valid = out[..., L - 1 :]
        if nan_policy == "raise":
            # Every sample reaches at least one valid output and NaN * 0 = NaN, so a
            # non-finite input always shows in the outputs: check the cheap sum first and
            # the input only when something is off.
            _convolve_valid(x, self.taps, out=valid)
            if not np.isfinite(np.add.reduce(valid, axis=None)):
                bad = ~np.isfinite(x)
                if bad.any():
                    idx = np.argwhere(bad)[0]
                    raise ValueError(
                        f"y contains NaN or inf (first at index {tuple(int(i) for i in idx)} of "
                        "the signal moved to the last axis); clean the data or pass "
                        "nan_policy='propagate'"
                    )
        else:
            bad = ~np.isfinite(x)
            if bad.any():
                _convolve_valid(np.where(bad, 0.0, x), self.taps, out=valid)
                hit = _convolve_valid(bad.astype(np.float64), np.ones(L)) > 0.5
                valid[hit] = np.nan
            else:
                _convolve_valid(x, self.taps, out=valid)
        return np.moveaxis(out, -1, ax)

    def frequency_response(self, w) -> np.ndarray:
        """Discrete-time response ``sum_i taps[i] e^{-i w i ts}`` at w in rad/s.

        Multiplying by ``exp(i w delay)`` aligns its phase with the continuous response.
        """
        w = as_float_array("w", w)
        ph = np.multiply.outer(w * self.ts, np.arange(self.window))
        # real cos/sin products are several times faster than a complex exponential matrix
        return np.cos(ph) @ self.taps - 1j * (np.sin(ph) @ self.taps)

    def cost(self) -> Cost:
        """Direct-form convolution: L multiplications, L - 1 additions, L coefficients and L
        past inputs (the current sample included)."""
        L = self.window
        return Cost(multiplications=L, additions=L - 1, coefficients=L, past_inputs=L,
                    past_outputs=0)

    def stream(self, *, nan_policy: str = "raise"):
        """A sample-by-sample runner (:class:`orthodiff.streaming.FIRStream`); any chunking
        of ``process``/``step`` reproduces :meth:`apply`, warm-up NaNs included."""
        from ..streaming import FIRStream

        return FIRStream(self, nan_policy=nan_policy)

    @classmethod
    def from_dict(cls, d: dict) -> FIRFilter:
        from ..export import fir_from_dict

        return fir_from_dict(d)

    @classmethod
    def from_json(cls, s: str) -> FIRFilter:
        import json

        return cls.from_dict(json.loads(s))

    def to_dict(self) -> dict:
        from ..export import filter_to_dict

        return filter_to_dict(self)

    def to_c(self, name: str) -> dict[str, str]:
        from ..export import fir_to_c

        return fir_to_c(self, name)

    def __repr__(self) -> str:
        return (
            f"FIRFilter(window={self.window}, ts={self.ts!r}, order={self.order}, "
            f"delay={self.delay!r} ({self.delay_samples:.4g} samples), method={self.method!r}, "
            f"normalize={self.normalize!r})"
        )


def _convolve_valid(x: np.ndarray, taps: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """'valid' convolution along the last axis of x (any leading shape), written into ``out``
    (shape ``x.shape[:-1] + (n - L + 1,)``) when given.

    Short filters use numpy's direct loop, long ones an overlap-add FFT; large jobs are split
    into contiguous output segments run on a thread pool (both numpy's convolution and
    scipy's FFT release the GIL), one segment per core.
    """
    L = taps.size
    n = x.shape[-1]
    m = n - L + 1
    rows = x.reshape(-1, n)
    if out is None:
        out = np.empty(x.shape[:-1] + (m,))
    res = out.reshape(-1, m)
    copy_back = not np.shares_memory(res, out)  # reshape of a strided view had to copy
    use_fft = L >= _FFT_MIN_TAPS
    cost = rows.shape[0] * m * (24 if use_fft else L)
    workers = _workers() if cost >= _PARALLEL_MIN_WORK else 1
    seg = max(1, -(-m // workers)) if rows.shape[0] < workers else m
    if use_fft:
        seg = max(seg, 8 * L)
    jobs = [(r, s, min(s + seg, m)) for r in range(rows.shape[0]) for s in range(0, m, seg)]

    # within a job, work in cache-sized pieces: numpy's convolution returns a new array that
    # is copied into ``res``, which is cheap while the piece stays in cache
    inner = max(1 << 18, 8 * L) if use_fft else 1 << 16

    def run(job):
        r, s0, e0 = job
        for s in range(s0, e0, inner):
            e = min(s + inner, e0)
            xs = rows[r, s : e + L - 1]
            if use_fft and xs.size >= 4 * L:
                from scipy import signal

                res[r, s:e] = signal.oaconvolve(xs, taps, mode="valid")
            else:
                res[r, s:e] = np.convolve(xs, taps, mode="valid")

    if len(jobs) == 1 or workers == 1:
        for j in jobs:
            run(j)
    else:
        list(_pool().map(run, jobs))
    if copy_back:
        out[...] = res.reshape(out.shape)
    return out


_PARALLEL_MIN_WORK = 500_000
_POOL = None


def _workers() -> int:
    import os

    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not on Linux
        return max(1, os.cpu_count() or 1)


def _pool():
    global _POOL
    if _POOL is None:
        from concurrent.futures import ThreadPoolExecutor

        _POOL = ThreadPoolExecutor(max_workers=_workers(), thread_name_prefix="orthodiff")
    return _POOL


# ---------------------------------------------------------------------- design


def _cell_gauss(d: Differentiator, order: int, edges: np.ndarray, weight=None, nodes: int = 16):
    """Integrals of g^(order) (times an optional weight of the local cell coordinate s in
    [0, 1]) over consecutive cells [edges[i], edges[i+1]] by Gauss-Legendre."""
    xg, wg = np.polynomial.legendre.leggauss(nodes)
    s = 0.5 * (xg + 1.0)
    wg = 0.5 * wg
    a = edges[:-1, None]
    h = (edges[1:] - edges[:-1])[:, None]
    vals = d.kernel_derivative(a + h * s[None, :], order)
    if weight is not None:
        vals = vals * weight(s)[None, :]
    return (vals * wg[None, :]).sum(axis=1) * h[:, 0]


def raw_taps(d: Differentiator, ts: float, order: int, method: str, L: int):
    """Quadrature taps over the lag window [0, L ts] and the delay they realise."""
    delay = d.delay
    k = np.arange(L)
    if method == "midpoint":
        taps = ts * d.kernel_derivative((k + 0.5) * ts, order)
        delay -= ts / 2
    elif method == "trapezoidal":
        taps = ts * d.kernel_derivative(np.arange(L + 1) * ts, order)
        taps[0] *= 0.5
        taps[-1] *= 0.5
    elif method == "zoh":
        edges = np.arange(L + 1) * ts
        if order >= 1 and _finite_edges(d, order - 1, edges):
            prim = d.kernel_derivative(edges, order - 1)
            taps = prim[1:] - prim[:-1]
        else:
            taps = _cell_gauss(d, order, edges)
        delay -= ts / 2
    elif method == "foh":
        edges = np.arange(L + 1) * ts
        rising = _cell_gauss(d, order, edges, weight=lambda s: s)  # hat of the later sample
        falling = _cell_gauss(d, order, edges, weight=lambda s: 1.0 - s)
        taps = np.zeros(L + 1)
        taps[:-1] += falling
        taps[1:] += rising
    else:  # pragma: no cover - validated by the caller
        raise ValueError(method)
    if not np.all(np.isfinite(taps)):
        raise ValueError(
            f"method={method!r} samples the kernel where its order-{order} derivative is "
            "infinite (alpha or beta below the order at a window end); use method='midpoint'"
        )
    return taps, delay


def _finite_edges(d, order, edges) -> bool:
    with np.errstate(all="ignore"):
        v = d.kernel_derivative(edges[[0, -1]], order)
    return bool(np.all(np.isfinite(v)))


def correct_taps(taps: np.ndarray, ts: float, order: int, delay: float, degree: int) -> np.ndarray:
    """Smallest (Euclidean) change of ``taps`` that makes the filter exact, at ``delay``, for
    every polynomial of degree <= ``degree``.

    Conditions, in a Legendre basis of the scaled lag for conditioning: for
    ``f_j(t) = P_j(c (t - t_e))`` with ``t_e = t_k - delay``, ``sum_i taps[i] f_j(t_k - i ts)``
    must equal ``f_j^(order)(t_e) = c^order P_j^(order)(0)``.
    """
    L = taps.size
    if L < degree + 1:
        raise ValueError(
            f"the filter window of {L} taps cannot be exact for polynomials of degree "
            f"{degree}; it needs at least {degree + 1} taps (lengthen the window or lower "
            "the normalisation degree)"
        )
    c = 1.0 / (L * ts)
    x = c * (delay - np.arange(L) * ts)
    A = npleg.legvander(x, degree).T  # (degree+1, L)
    b = np.empty(degree + 1)
    for j in range(degree + 1):
        e = np.zeros(j + 1)
        e[j] = 1.0
        b[j] = c**order * npleg.legval(0.0, npleg.legder(e, order)) if order <= j else 0.0
    resid = b - A @ taps
    corr, *_ = np.linalg.lstsq(A, resid, rcond=None)
    return taps + corr


def design_fir(d, ts, order, method, L, normalize, tol) -> FIRFilter:
    taps, delay = raw_taps(d, ts, order, method, L)
    if normalize == "moment":
        # (3.11): scale so that the order-th moment equals that of the continuous kernel
        k = np.arange(taps.size)
        phi = ts**order / math.factorial(order) * np.dot(taps, (-k.astype(float)) ** order)
        if phi == 0:
            raise ValueError("the order-th moment of the taps vanishes; cannot normalise (3.11)")
        taps = taps / phi
    elif normalize == "poly":
        taps = correct_taps(taps, ts, order, delay, order)
    elif normalize == "doe":
        taps = correct_taps(taps, ts, order, delay, d.degree_of_exactness(order))
    return FIRFilter(
        taps=taps, ts=ts, order=order, delay=delay, method=method, normalize=normalize,
        differentiator=d,
    )
