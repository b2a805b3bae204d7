"""FIR realisation (thesis 3.2.1): design, filter, stream, dict and C form.

:func:`design_fir` samples a continuous design on its window (:meth:`fir_window` of the
family) with one of the quadrature rules :data:`METHODS` and corrects the taps
(:data:`NORMALIZATIONS`); :class:`FIRFilter` applies them in batch, :class:`FIRStream` sample by
sample, and both forms serialise to JSON and C99.

Examples
--------
>>> import numpy as np, orthodiff as od
>>> from orthodiff.discrete.fir import design_fir
>>> f = design_fir(od.Jacobi(alpha=2, beta=2, N=0, T=1e-2), 1e-3, order=1)
>>> y = 3 * np.arange(40) * 1e-3
>>> s = f.stream()
>>> out = np.concatenate([s.process(y[:7]), [s.step(y[7])], s.process(y[8:])])
>>> bool(np.allclose(out, f.apply(y), equal_nan=True))
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.polynomial import legendre as npleg

from .._format import FORMAT_VERSION, check_type, register
from .._validation import (
    MAX_TAPS,
    NAN_POLICIES,
    ORDER_NOT_GIVEN,
    DesignWarning,
    as_float_array,
    as_signal,
    check_choice,
    check_chunk,
    check_cutoff_below_nyquist,
    check_design_below_nyquist,
    check_order,
    check_positive,
    check_sample,
    check_window_cells,
    order_or_default,
    warn,
)
from .base import (
    Cost,
    DiscreteFilter,
    check_output_finite,
    chunk_nonfinite_error,
    copy_on_read,
    nonfinite_error,
    signal_along_axis,
    signal_apply,
    stored,
)

if TYPE_CHECKING:  # pragma: no cover
    from ..families.base import Differentiator

__all__ = [
    "MAX_TAPS",
    "METHODS",
    "NORMALIZATIONS",
    "FIRFilter",
    "FIRStream",
    "correct_taps",
    "design_fir",
    "raw_taps",
    "taps_of_cells",
]

#: Quadrature rules of section 3.2.1.
METHODS = ("midpoint", "trapezoidal", "zoh", "foh")
#: Tap corrections (see :func:`design_fir`).
NORMALIZATIONS = ("poly", "doe", "moment", None)

# From this many taps on, apply uses an overlap-add FFT convolution instead of numpy's direct
# loop (the crossover was timed on a two-core x86_64 machine; benchmarks/bench_fir.py does not
# locate it, it times one filter on each side: 19 and 274 taps).
_FFT_MIN_TAPS = 128


@register("fir")
@copy_on_read("taps")
@dataclass(frozen=True, eq=False)
class FIRFilter(DiscreteFilter):
    """A discrete FIR differentiator: ``out[k] = sum_i taps[i] * y[k - i]``.

    ``out[k]`` estimates ``y^(order)(t_k - delay)``.  Immutable; use :meth:`apply` for batch
    data.

    Attributes
    ----------
    taps : ndarray
        Filter coefficients, newest sample first: each read gives a fresh writable copy
        (``scipy.signal.lfilter(f.taps, 1, x)`` works as it is; the filter's own taps are
        read-only and cannot be changed through it).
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

    Raises
    ------
    ValueError
        If ``taps`` is empty or not finite, ``ts`` is not positive or ``order`` is not an
        integer >= 0.

    Examples
    --------
    Built from a design with :func:`design_fir` (``d.discretize(ts, order)``), or from any
    taps: the two-tap backward difference estimates ``y'`` half a sample back.

    >>> import numpy as np
    >>> f = FIRFilter(taps=[1000.0, -1000.0], ts=1e-3, order=1, delay=5e-4)
    >>> f.window, f.window_seconds, f.delay_samples
    (2, 0.002, 0.5)
    >>> f.apply(3 * np.arange(4) * 1e-3)          # y = 3 t: one warm-up NaN, then y' = 3
    array([nan,  3.,  3.,  3.])
    >>> [round(float(m), 12) for m in f.moments(2)]   # exact up to quadratics at t_k - delay
    [0.0, 1.0, 0.0]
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
        return int(stored(self, "taps").size)

    @property
    def window_seconds(self) -> float:
        """Length of the window in seconds, ``window * ts``."""
        return self.window * self.ts

    def moments(self, degree: int) -> np.ndarray:
        """``sum_i taps[i] (delay - i ts)^j / j!``, j = 0..degree (exact: ``delta_{j,order}``).

        The filter is exact, at its delay, for every polynomial of degree <= ``degree`` iff
        the moments are 1 for ``j = order`` and 0 otherwise.
        """
        lag = self.delay - np.arange(self.window) * self.ts
        return np.array(
            [np.dot(stored(self, "taps"), lag**j) / math.factorial(j)
             for j in range(degree + 1)]
        )

    @signal_apply(complex_ok=True, keep_float32=True)
    def apply(self, y, axis: int = -1, *, nan_policy: str = "raise") -> np.ndarray:
        """Filter ``y`` along ``axis``; same shape out: float32 for float32 ``y`` (computed in
        float64, rounded once), complex for complex ``y`` (the parts filtered separately),
        float64 otherwise.

        The first ``window - 1`` outputs along ``axis`` are NaN (warm-up: the window is not yet
        full).  ``nan_policy="raise"`` (default) refuses NaN or inf in ``y``;
        ``"propagate"`` makes exactly the outputs whose window contains a non-finite sample
        NaN and computes the others.  bool, datetime, text, object and masked arrays are a
        ``TypeError``; finite ``y`` whose outputs overflow is a ``ValueError``
        (:func:`orthodiff.discrete.base.signal_apply`).

        >>> import numpy as np, orthodiff as od
        >>> f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
        >>> t = np.arange(100) * 1e-3
        >>> out = f.apply(3 * t + 100)             # y' = 3; the 10-tap window warms up
        >>> int(np.isnan(out).sum()), round(float(out[-1]), 9)
        (9, 3.0)
        """
        check_choice("nan_policy", nan_policy, NAN_POLICIES)
        L = self.window
        taps = stored(self, "taps")
        x, ax = signal_along_axis(y, axis, window=L, ts=self.ts)
        out = np.empty(x.shape)
        out[..., : L - 1] = np.nan
        valid = out[..., L - 1 :]
        if nan_policy == "raise":
            # Every sample reaches at least one valid output and NaN * 0 = NaN, so a
            # non-finite input always shows in the outputs: check the cheap sum first and
            # the input only when something is off.
            _convolve_valid(x, taps, out=valid)
            with np.errstate(over="ignore", invalid="ignore"):
                total = np.add.reduce(valid, axis=None)
            if not np.isfinite(total):
                bad = ~np.isfinite(x)
                if bad.any():
                    raise nonfinite_error(bad)
                check_output_finite(valid, x, self)
        else:
            bad = ~np.isfinite(x)
            if bad.any():
                x = np.where(bad, 0.0, x)
                _convolve_valid(x, taps, out=valid)
                check_output_finite(valid, x, self)
                hit = _convolve_valid(bad.astype(np.float64), np.ones(L)) > 0.5
                valid[hit] = np.nan
            else:
                _convolve_valid(x, taps, out=valid)
                check_output_finite(valid, x, self)
        return np.moveaxis(out, -1, ax)

    def _chunk(self, x, data, options, offset):
        """:meth:`apply_chunk` for every lane at once: the state is the last ``window - 1``
        samples (non-finite ones stored as 0) and, per lane, the number of outputs still NaN
        (warm-up, or a non-finite sample within the window); one convolution per chunk."""
        nan_policy = options["nan_policy"]
        L = self.window
        lanes, n = x.shape[:-1], x.shape[-1]
        if data is None:
            hist = np.zeros(lanes + (L - 1,))
            nan_left = np.full(lanes, L - 1, dtype=np.int64)
        else:
            hist, nan_left = data
        x = np.asarray(x, dtype=np.float64)
        bad = ~np.isfinite(x)
        anybad = bool(bad.any())
        if anybad:
            if nan_policy == "raise":
                raise chunk_nonfinite_error(bad, offset)
            x = np.where(bad, 0.0, x)
        ext = np.concatenate([hist, x], axis=-1)
        out = _convolve_valid(ext, stored(self, "taps"))
        check_output_finite(out, x, self)
        idx = np.arange(n)
        mask = idx < nan_left[..., None]
        left = np.maximum(nan_left - n, 0)
        if anybad:
            last = np.maximum.accumulate(np.where(bad, idx, -L - 1), axis=-1)
            mask |= idx - last < L
            lb = last[..., -1]
            left = np.where(lb >= 0, np.maximum(left, L - (n - lb)), left)
        out[mask] = np.nan
        return out, (ext[..., ext.shape[-1] - (L - 1):].copy(), left)

    def frequency_response(self, w) -> np.ndarray:
        """Discrete-time response ``sum_i taps[i] e^{-i w i ts}`` at w in rad/s.

        Multiplying by ``exp(i w delay)`` aligns its phase with the continuous response.
        """
        from .analysis import fir_response

        # O(L log L) for long windows, bounded memory (orthodiff.discrete.analysis)
        return fir_response(stored(self, "taps"), self.ts, as_float_array("w", w))

    def cost(self) -> Cost:
        """Direct-form convolution: L multiplications, L - 1 additions, L coefficients and L
        past inputs (the current sample included)."""
        L = self.window
        return Cost(multiplications=L, additions=L - 1, coefficients=L, past_inputs=L,
                    past_outputs=0)

    def stream(self, *, nan_policy: str = "raise") -> FIRStream:
        """A sample-by-sample runner (:class:`FIRStream`); any chunking of
        ``process``/``step`` reproduces :meth:`apply`, warm-up NaNs included."""
        return FIRStream(self, nan_policy=nan_policy)

    def to_dict(self) -> dict:
        """JSON-ready description (``type="fir"``), parent design included.

        >>> import orthodiff as od
        >>> f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
        >>> sorted(f.to_dict())[:4]
        ['delay', 'differentiator', 'format_version', 'method']
        """
        parent = self.differentiator
        return {
            "type": "fir",
            "format_version": FORMAT_VERSION,
            "taps": [float(v) for v in self.taps],
            "ts": float(self.ts),
            "order": int(self.order),
            "delay": float(self.delay),
            "method": self.method,
            "normalize": self.normalize,
            "differentiator": None if parent is None else parent.to_dict(),
        }

    @classmethod
    def from_dict(cls, d: dict) -> FIRFilter:
        """Rebuild from :meth:`to_dict` output (taps bit for bit).

        Every entry is checked before anything is allocated: ``taps`` a list of at most
        ``orthodiff._format.LIMITS["taps"]`` finite numbers, ``order`` an integer up to
        ``LIMITS["order"]``, ``ts`` and ``delay`` finite numbers, ``method`` one of
        :data:`METHODS` or ``"custom"``, ``normalize`` one of :data:`NORMALIZATIONS`.  When
        the document holds a design and a method other than ``"custom"``, the taps and delay
        are recomputed from it (:func:`design_fir` on the stored number of cells) and must
        agree to ``MISMATCH_RTOL`` (1e-6) of the largest tap (of ``ts`` for the delay), else
        ValueError; beyond ``REALISED_RTOL`` (1e-9) an ``ExportMismatchWarning``.

        Raises
        ------
        ValueError
            If an entry is missing, of the wrong type or out of bounds, or the taps or delay
            are not those of the stored design.

        Examples
        --------
        >>> import orthodiff as od
        >>> d = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1).to_dict()
        >>> d["delay"] = 0.123
        >>> FIRFilter.from_dict(d)
        Traceback (most recent call last):
        ...
        ValueError: fir: the stored delay=0.123 is not what the stored design realises ...
        """
        from .._format import (
            LIMITS,
            check_realised_arrays,
            get_int,
            get_number,
            get_str,
            get_vector,
        )
        from ..families.base import Differentiator

        check_type(d, "fir")
        taps = get_vector(d, "taps", "fir", LIMITS["taps"])
        ts = get_number(d, "ts", "fir")
        order = get_int(d, "order", "fir", 0, LIMITS["order"])
        delay = get_number(d, "delay", "fir")
        method = get_str(d, "method", "fir", (*METHODS, "custom"), "custom")
        normalize = get_str(d, "normalize", "fir", NORMALIZATIONS, None)
        parent = d.get("differentiator")
        design = None if parent is None else Differentiator.from_dict(parent)
        if design is not None and "method" not in d:
            raise ValueError('fir: a document with a differentiator needs its "method" (the '
                             'realisation is checked against the design; "custom" for data '
                             'that do not come from it)')
        f = cls(taps=taps, ts=ts, order=order, delay=delay, method=method,
                normalize=normalize, differentiator=design)
        if design is not None and method != "custom":
            cells = taps.size - 1 if method in ("trapezoidal", "foh") else taps.size
            hint = ('set "method": "custom" to load taps that do not come from the design, or '
                    "discretise the design again")
            if cells < 1:
                raise ValueError(f"fir: {taps.size} tap(s) cannot be a {method} window; {hint}")
            # a realised Jacobi window is a whole number of samples; a Laguerre window is at
            # most the one of the smallest tolerance: compare before designing
            ratio = design.T / f.ts if design.family == "jacobi" else cells
            if design.family == "laguerre":
                most = design.fir_window(f.ts, order, 1e-300)[1]
                if cells > most:
                    raise ValueError(f"fir: the stored design's window has at most {most} cells "
                                     f"of ts={f.ts!r} s (any tol), the stored taps make "
                                     f"{cells}; {hint}")
            if not (math.isfinite(ratio) and round(ratio) == cells):
                raise ValueError(f"fir: the stored design's window has {ratio:.6g} cells of "
                                 f"ts={f.ts!r} s, the stored taps make {cells}; {hint}")
            import warnings

            # the delay raw_taps gives (midpoint and zoh: half a sample less): compared
            # before designing, it refuses a tampered delay or design at no cost
            shift = f.ts / 2 if method in ("midpoint", "zoh") else 0.0
            check_realised_arrays("fir", [("delay", f.delay, design.delay - shift, f.ts)],
                                  custom_hint=hint)
            try:
                with warnings.catch_warnings():  # the design's warnings were given at design
                    warnings.simplefilter("ignore")
                    g = design_fir(design, f.ts, order, method, normalize=normalize,
                                   cells=cells)
            except (ValueError, ArithmeticError) as exc:  # OverflowError included
                raise ValueError(f"fir: the stored design cannot be realised: {exc}; "
                                 f"{hint}") from None
            check_realised_arrays("fir", [("taps", f.taps, g.taps, None)], custom_hint=hint)
        return f

    def to_c(self, name: str) -> dict[str, str]:
        """C99 source of a streaming FIR filter: ``{"name.h": ..., "name.c": ...}``.

        The header declares ``name_state`` (a doubled ring buffer of the last ``NAME_TAPS``
        samples, ``2 * NAME_TAPS`` doubles, and two counters), ``void name_init(name_state
        *s)`` and ``double name_step(name_state *s, double x)``.  The taps are a ``static
        const double`` array printed with ``%.17g`` (they read back to the same float64).

        Semantics match :meth:`FIRStream.step` with ``nan_policy="propagate"``: the first
        ``NAME_TAPS - 1`` outputs after ``name_init`` are ``NAN`` (warm-up, as in
        :meth:`apply`); a non-finite input is stored as 0 and makes exactly the outputs whose
        window contains it ``NAN``.  Each step costs ``NAME_TAPS`` multiplications and
        additions.  Link with ``-lm`` on platforms where ``isfinite`` needs it.

        >>> import orthodiff as od
        >>> f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
        >>> src = f.to_c("djac")
        >>> sorted(src), "double djac_step(djac_state *s, double x);" in src["djac.h"]
        (['djac.c', 'djac.h'], True)
        """
        from .._c99 import check_c_name

        return _fir_c(self, check_c_name(name))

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
    out = np.empty(edges.size - 1)
    block = 1 << 15  # cells per block: the (cells, nodes) temporaries stay a few MB
    for i in range(0, out.size, block):
        e = edges[i:i + block + 1]
        a = e[:-1, None]
        h = (e[1:] - e[:-1])[:, None]
        vals = d.kernel_derivative(a + h * s[None, :], order)
        if weight is not None:
            vals = vals * weight(s)[None, :]
        out[i:i + block] = (vals * wg[None, :]).sum(axis=1) * h[:, 0]
    return out


def raw_taps(d: Differentiator, ts: float, order: int, method: str, L: int):
    """Quadrature taps over the lag window [0, L ts] and the delay they realise.

    The uncorrected taps of :func:`design_fir` (``normalize=None``): the kernel derivative
    ``g^(order)`` integrated over ``L`` cells of width ``ts`` by one of the rules of section
    3.2.1.

    Parameters
    ----------
    d : Differentiator
        The continuous design, used as it is (no window rounding: see ``d.fir_window``).
    ts : float
        Sampling period in seconds.
    order : int
        Derivative order n.
    method : {"midpoint", "trapezoidal", "zoh", "foh"}
        The quadrature rule (see :func:`design_fir`); not validated here.
    L : int
        Number of cells of the window.

    Returns
    -------
    taps : ndarray
        ``L`` taps (midpoint, zoh) or ``L + 1`` taps (trapezoidal, foh), newest sample first.
    delay : float
        Delay of the estimate in seconds: ``d.delay``, less half a sample for midpoint and
        zoh.

    Raises
    ------
    ValueError
        If the rule samples the kernel where its order-n derivative is infinite.

    Examples
    --------
    Ten mid-point samples of a first-order Jacobi kernel (window 10 ms, delay 5 ms): the
    taps sum to about 1 and the delay moves half a sample earlier.

    >>> import orthodiff as od
    >>> d = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2)
    >>> taps, delay = raw_taps(d, 1e-3, 0, "midpoint", 10)
    >>> len(taps), round(float(taps.sum()), 4), round(delay / 1e-3, 6)
    (10, 1.0001, 4.5)
    >>> taps, delay = raw_taps(d, 1e-3, 0, "trapezoidal", 10)
    >>> len(taps), round(float(taps.sum()), 4), round(delay / 1e-3, 6)
    (11, 0.9999, 5.0)
    """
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
        if order == 0:  # the step response: exact also where the kernel is singular
            prim = d.kernel_primitive(edges, 1)
            taps = prim[1:] - prim[:-1]
        elif _finite_edges(d, order - 1, edges):
            prim = d.kernel_derivative(edges, order - 1)
            taps = prim[1:] - prim[:-1]
        else:
            taps = _cell_gauss(d, order, edges)
        delay -= ts / 2
    elif method == "foh":
        edges = np.arange(L + 1) * ts
        falling, rising = _foh_cells(d, order, edges)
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


#: Above this many cells per window the interior FOH cells are integrated by Gauss-Legendre:
#: the exact form takes second differences of the twice-integrated kernel, whose rounding
#: grows like eps L^2 (the cell at lag 0, and the far-end cell of a kernel infinite there,
#: stay exact).
FOH_EXACT_CELLS = 256


def _foh_cells(d: Differentiator, order: int, edges: np.ndarray):
    """``(falling, rising)``: the integrals of ``g^(order)`` against the two halves of the hat
    functions (``1 - s`` and ``s`` of the local cell coordinate) over the cells between
    ``edges`` (lags from 0), by parts from the once and twice integrated ``g^(order)``:
    ``rising = G1(b) - (G2(b) - G2(a)) / h``, ``falling = (G2(b) - G2(a)) / h - G1(a)``.
    Exact for any shape (also where the kernel is singular at a window end); for windows of
    more than :data:`FOH_EXACT_CELLS` cells the interior cells, and the far-end cell unless
    the kernel is infinite there, use 16-node Gauss-Legendre."""

    def exact(e):
        if order == 0:
            g1 = d.kernel_primitive(e, 1)
        else:
            g1 = d.kernel_derivative(e, order - 1)
        g2 = d.kernel_primitive(e, 2 - order) if order <= 1 else d.kernel_derivative(e, order - 2)
        mean = np.diff(g2) / np.diff(e)
        return mean - g1[:-1], g1[1:] - mean

    cells = edges.size - 1
    if cells <= FOH_EXACT_CELLS:
        return exact(edges)
    rising = _cell_gauss(d, order, edges, weight=lambda s: s)  # hat of the later sample
    falling = _cell_gauss(d, order, edges, weight=lambda s: 1.0 - s)
    ends = [slice(0, 2)]  # lag 0: the primitives start at 0 there, no cancellation
    # the far end: primitives from lag 0 are of size 1 there and their differences over one
    # of L cells lose eps L^2; only a kernel infinite at that end (where a Gauss rule is far
    # worse) takes them
    with np.errstate(all="ignore"):
        far = d.kernel_derivative(edges[-1:], order)
    if not np.all(np.isfinite(far)):
        ends.append(slice(cells - 1, cells + 1))
    for sl in ends:
        f, r = exact(edges[sl])
        falling[sl.start] = f[0]
        rising[sl.start] = r[0]
    return falling, rising


def _finite_edges(d, order, edges) -> bool:
    with np.errstate(all="ignore"):
        v = d.kernel_derivative(edges[[0, -1]], order)
    return bool(np.all(np.isfinite(v)))


def _moment_conditions(L: int, ts: float, order: int, delay: float, degree: int):
    """``(V, b)``: the filter is exact for polynomials of degree <= ``degree`` at ``delay``
    iff ``V.T @ taps = b`` (Legendre basis of the lag scaled to the window)."""
    c = 1.0 / (L * ts)
    x = c * (delay - np.arange(L) * ts)
    V = npleg.legvander(x, degree)  # (L, degree+1)
    b = np.empty(degree + 1)
    for j in range(degree + 1):
        e = np.zeros(j + 1)
        e[j] = 1.0
        b[j] = c**order * npleg.legval(0.0, npleg.legder(e, order)) if order <= j else 0.0
    return V, b


def correct_taps(taps: np.ndarray, ts: float, order: int, delay: float, degree: int) -> np.ndarray:
    """Smallest (Euclidean) change of ``taps`` that makes the filter exact, at ``delay``, for
    every polynomial of degree <= ``degree``.

    Conditions, in a Legendre basis of the scaled lag for conditioning: for
    ``f_j(t) = P_j(c (t - t_e))`` with ``t_e = t_k - delay``, ``sum_i taps[i] f_j(t_k - i ts)``
    must equal ``f_j^(order)(t_e) = c^order P_j^(order)(0)``.  This is the ``"poly"``
    (``degree = order``) and ``"doe"`` (degree of exactness) normalisation of
    :func:`design_fir`.

    The ``degree + 1`` conditions ``V.T @ taps = b`` on the ``L`` taps are solved for the
    least-norm correction through the QR factorisation of the tall ``(L, degree + 1)``
    Legendre matrix ``V``: memory ``O(L degree)``, no factorisation of the wide system.

    Parameters
    ----------
    taps : ndarray
        Taps to correct, newest sample first.
    ts : float
        Sampling period in seconds.
    order : int
        Derivative order n the filter estimates.
    delay : float
        Delay of the estimate in seconds (the exactness conditions hold at ``t_k - delay``).
    degree : int
        Highest polynomial degree to be differentiated exactly.

    Returns
    -------
    ndarray
        The corrected taps (a new array).

    Raises
    ------
    ValueError
        If there are fewer than ``degree + 1`` taps.

    Examples
    --------
    Raw mid-point taps of a first derivative have a first moment of 1.025 (a 2.5 % gain
    error on a ramp); corrected, the filter is exact on constants and ramps:

    >>> import orthodiff as od
    >>> from orthodiff.discrete.fir import FIRFilter
    >>> taps, delay = raw_taps(od.Jacobi(alpha=2, beta=2, N=0, T=1e-2), 1e-3, 1, "midpoint", 10)
    >>> [round(float(m), 5) for m in FIRFilter(taps, 1e-3, 1, delay).moments(1)]
    [0.0, 1.02465]
    >>> fixed = correct_taps(taps, 1e-3, 1, delay, 1)
    >>> [round(float(m), 12) + 0.0 for m in FIRFilter(fixed, 1e-3, 1, delay).moments(1)]
    [0.0, 1.0]
    >>> correct_taps(taps[:1], 1e-3, 1, delay, 1)
    Traceback (most recent call last):
    ...
    ValueError: the filter window of 1 taps cannot be exact for polynomials of degree 1; ...
    """
    L = taps.size
    if L < degree + 1:
        raise ValueError(
            f"the filter window of {L} taps cannot be exact for polynomials of degree "
            f"{degree}; it needs at least {degree + 1} taps (lengthen the window or lower "
            "the normalisation degree)"
        )
    V, b = _moment_conditions(L, ts, order, delay, degree)
    resid = b - V.T @ taps
    # least-norm solution of V.T @ corr = resid through the QR factorisation of the tall V
    # (V = Q R): corr = Q R^-T resid, only (degree+1)-sized triangular work besides Q
    Q, R = np.linalg.qr(V)
    y = np.linalg.solve(R.T, resid)
    return taps + Q @ y



def taps_of_cells(cells: int, method: str) -> int:
    """The number of taps a quadrature rule puts on a window of ``cells`` cells: one per cell
    for the mid-point and ZOH rules, one more (both window ends) for the trapezoidal and FOH
    rules.

    Parameters
    ----------
    cells : int
        Cells of the window (the count of :meth:`Differentiator.fir_window`).
    method : str
        One of :data:`METHODS`.

    Returns
    -------
    int

    Examples
    --------
    >>> taps_of_cells(18, "midpoint"), taps_of_cells(18, "trapezoidal")
    (18, 19)
    """
    return int(cells) + (method in ("trapezoidal", "foh"))

def design_fir(
    d: Differentiator,
    ts: float,
    order: int = ORDER_NOT_GIVEN,
    method: str = "midpoint",
    *,
    tol: float = 1e-4,
    normalize: str | None = "poly",
    cells: int | None = None,
    check: bool | None = None,
) -> FIRFilter:
    """FIR filter estimating the ``order``-th derivative from samples spaced ``ts``.

    Parameters
    ----------
    d : Differentiator
        The continuous design (Jacobi, Laguerre or Hermite).
    ts : float
        Sampling period in seconds.
    order : int
        Derivative order n (validity: Jacobi alpha, beta > n - 1; Laguerre alpha > n - 1).
        Always pass it: omitting it is deprecated (it falls back to 0, the smoother,
        with a ``DeprecationWarning``).
    method : {"midpoint", "trapezoidal", "zoh", "foh"}
        Quadrature rule of section 3.2.1.  ``midpoint`` samples the kernel at cell centres
        and reduces the delay by half a sample; ``trapezoidal`` samples cell edges; ``zoh``
        integrates the kernel exactly over each cell (signal held constant around each sample,
        half-sample shift like midpoint); ``foh`` integrates the kernel exactly against the
        piecewise-linear interpolant of the samples (no shift).
    tol : float
        Truncation tolerance of the distribution function (3.9) for the infinite Laguerre and
        Hermite kernels (mass left out at each truncated end).  Unused for Jacobi.
    normalize : {"poly", "doe", "moment", None}
        ``"poly"`` (default): the smallest change of the taps that makes the filter exact for
        every polynomial of degree <= order (no offset or ramp leaks into a derivative).
        ``"doe"``: exact, at the filter's stated delay, for every polynomial up to the degree
        of exactness.  ``"moment"``: the thesis' (3.11) scaling only (as the reference toolbox
        does).  ``None``: raw quadrature taps.
    cells : int or None
        Number of sampling cells of the window.  ``None`` (default): from
        ``d.fir_window(ts, order, tol)``, which also realises the design on the grid; given,
        ``d`` is used as it is over the lags ``[0, cells * ts]`` and ``tol`` is unused (for
        callers that already know the window, such as the tuner).
    check : bool or None
        Check the design against the grid and the realised filter against the design:
        refuse a design whose cutoff is above the Nyquist frequency ``pi / ts``, and warn
        (:class:`~orthodiff._validation.DesignWarning`) when the realised response differs
        from the continuous one by more than :data:`PASSBAND_TOLERANCE` of its peak in the
        pass band or the tap correction's moment conditions hold only to more than
        :data:`MOMENT_TOLERANCE`.  ``None`` (default): check unless ``cells`` is given (the
        tuner has its own criteria).

    Returns
    -------
    FIRFilter
        With ``taps``, ``ts``, ``order``, ``delay`` (seconds), ``delay_samples``, ``apply``.
        ``differentiator`` is the realised continuous design (window rounded to whole samples
        for Jacobi, shifted centre for Hermite).

    Raises
    ------
    ValueError
        If ``ts``, ``order``, ``method``, ``normalize`` or ``cells`` break their rules, the
        order is not admissible for the design, the window has too few taps for the
        normalisation, or more than :data:`MAX_TAPS` cells (``2**20``; refused before any
        tap is computed).

    Examples
    --------
    >>> import orthodiff as od
    >>> d = od.Jacobi.from_cutoff(2010.6, alpha=3, beta=3, N=1, ts=2e-4)
    >>> f = design_fir(d, 2e-4, order=1)
    >>> len(f.taps), round(f.delay_samples, 3)
    (19, 5.833)
    """
    order = order_or_default(order, "design_fir")
    ts = check_positive("ts", ts)
    order = check_order(order)
    check_choice("method", method, METHODS)
    check_choice("normalize", normalize, NORMALIZATIONS)
    given_cells = cells
    if cells is None:
        d, cells = d.fir_window(ts, order, tol)
    else:
        d.check_order(order)
        if isinstance(cells, bool) or not isinstance(cells, (int, np.integer)) or cells < 1:
            raise ValueError(f"cells={cells!r} must be an integer >= 1")
    # refused before any tap is computed (a window of millions of samples)
    cells = check_window_cells(int(cells), design=d, T=d.T, ts=ts, span=int(cells) * ts)
    check = (given_cells is None) if check is None else bool(check)
    if check:
        wc = _check_refused(d, ts)
    degree = {"poly": order, "doe": None}.get(normalize, 0)
    if degree is None:
        degree = d.degree_of_exactness(order)
    if taps_of_cells(cells, method) < degree + 1 and d.cutoff > math.pi / ts:
        # a window too short to be exact: say why when the design is beyond Nyquist
        check_cutoff_below_nyquist(d.cutoff, ts, given=f"the design's cutoff {d.cutoff:.6g} "
                                   f"rad/s ({d!r})")
    taps, delay = raw_taps(d, ts, order, method, cells)
    if normalize == "moment":
        # (3.11): scale so that the order-th moment equals that of the continuous kernel
        k = np.arange(taps.size)
        phi = ts**order / math.factorial(order) * np.dot(taps, (-k.astype(float)) ** order)
        if phi == 0:
            raise ValueError("the order-th moment of the taps vanishes; cannot normalise (3.11)")
        taps = taps / phi
    elif normalize in ("poly", "doe"):
        taps = correct_taps(taps, ts, order, delay, degree)
    f = FIRFilter(
        taps=taps, ts=ts, order=order, delay=delay, method=method, normalize=normalize,
        differentiator=d,
    )
    if check:
        _check_realised(f, degree if normalize in ("poly", "doe") else None, wc)
    return f


#: :func:`design_fir` warns (:class:`DesignWarning`) when the realised response differs
#: from the continuous design's by more than this fraction of its peak in the pass band
#: ``[0, cutoff]`` (a sound design stays far below: 3e-4 for the thesis' 19-tap Jacobi filter).
PASSBAND_TOLERANCE = 0.1
#: ... or when the tap correction's moment conditions hold only to this relative residual.
MOMENT_TOLERANCE = 1e-6


def _check_refused(d, ts: float) -> float | None:
    """A design whose cutoff is above Nyquist cannot be realised on the grid: refuse it.
    Returns the cutoff (None if the design has none)."""
    return check_design_below_nyquist(d, ts)


def _check_realised(f: FIRFilter, degree: int | None, wc: float | None) -> None:
    """Warn when the FIR filter ``f`` does not realise its design (measured, see
    :data:`PASSBAND_TOLERANCE` and :data:`MOMENT_TOLERANCE`)."""
    from .analysis import error_spectrum

    d, L = f.differentiator, f.window
    taps = stored(f, "taps")
    where = f"the {L}-tap FIR realisation of {d!r} at ts={f.ts!r} s"
    if degree is not None:
        V, b = _moment_conditions(L, f.ts, f.order, f.delay, degree)
        with np.errstate(all="ignore"):
            scale = np.max(np.abs(b))  # (c^order: 1e163 for order 50) keep the norms finite
            res = float(np.linalg.norm((V.T @ taps - b) / scale) / np.linalg.norm(b / scale))
        if not res <= MOMENT_TOLERANCE:
            warn(
                f"{where}: the tap correction is ill-conditioned, its {degree + 1} moment "
                f"conditions (exactness for polynomials of degree <= {degree}) hold only to "
                f"{res:.1e} (relative); lower the derivative order (order={f.order}) or the "
                "normalisation degree (normalize='poly' rather than 'doe'), or lengthen the "
                "window",
                DesignWarning,
            )
            return
    wc = math.pi / f.ts if wc is None else min(wc, math.pi / f.ts)
    w = wc * np.arange(1, 13) / 12.0
    with np.errstate(all="ignore"):
        hd, hc = error_spectrum(f, w)
        err = float(np.max(np.abs(hd - hc)) / np.max(np.abs(hc)))
    if not math.isfinite(err):  # the taps are finite (FIRFilter checks): the design's spectrum
        warn(
            f"{where} could not be checked against the continuous design: the continuous "
            f"response is not finite in the pass band [0, {wc:.4g}] rad/s (it over- or "
            "underflows float64 for such extreme parameters); check the realisation by "
            "other means (its moments, a simulation) or use moderate parameters",
            DesignWarning,
        )
    elif not err <= PASSBAND_TOLERANCE:
        warn(
            f"{where} differs from the continuous design by {err:.0%} of its peak response in "
            f"the pass band [0, {wc:.4g}] rad/s: the kernel is under-sampled (the window "
            "holds too few samples for its shape). Use a longer window (more taps: a larger "
            "T or lower cutoff, or a smaller ts), or a kernel the grid resolves (moderate "
            "alpha, beta and N; method='zoh' integrates a kernel singular at a window end)",
            DesignWarning,
        )


# ---------------------------------------------------------------------- C form


def _fir_c(fir: FIRFilter, name: str) -> dict[str, str]:
    from .._c99 import c_comment, c_double_rows

    taps = fir.taps
    L = int(taps.size)
    M = name.upper()
    guard = f"{M}_H"
    desc = repr(fir.differentiator) if fir.differentiator is not None else "custom taps"
    info = c_comment(
        f"FIR differentiator of order {fir.order}: {L} taps, ts = {fir.ts!r} s,\n"
        f" * delay = {fir.delay!r} s ({fir.delay / fir.ts:.17g} samples), "
        f"method = {fir.method}, normalize = {fir.normalize}.\n"
        f" * Design: {desc}"
    )
    h = f"""/* {name}.h - generated by orthodiff.
 * {info}
 *
 * y_hat[k] = sum_{{i=0}}^{{{M}_TAPS-1}} taps[i] * x[k-i] estimates the order-{fir.order}
 * derivative at t_k - {M}_DELAY.
 * name_step returns NAN (math.h) during the warm-up: the first {M}_TAPS - 1 outputs after
 * {name}_init, exactly like orthodiff's FIRFilter.apply.  A non-finite input is stored as 0
 * and the {M}_TAPS outputs whose window contains it are NAN.
 * Per step: {M}_TAPS multiplications and additions; state: 2*{M}_TAPS doubles + 2 counters.
 */
#ifndef {guard}
#define {guard}

#ifdef __cplusplus
extern "C" {{
#endif

#define {M}_TAPS {L}u
#define {M}_TS {fir.ts:.17g}
#define {M}_DELAY {fir.delay:.17g}
#define {M}_ORDER {fir.order}

typedef struct {{
    double buf[2u * {M}_TAPS]; /* ring buffer, each sample stored twice */
    unsigned int pos;         /* slot of the newest sample, 0 .. {M}_TAPS-1 */
    unsigned int nan_left;    /* outputs still to be returned as NAN */
}} {name}_state;

void {name}_init({name}_state *s);
double {name}_step({name}_state *s, double x);

#ifdef __cplusplus
}}
#endif

#endif /* {guard} */
"""
    coeff = c_double_rows(taps, per_line=3)
    c = f"""/* {name}.c - generated by orthodiff; see {name}.h. C99. */
#include <math.h>
#include "{name}.h"

/* taps[i] multiplies the sample of age i (taps[0]: the newest) */
static const double {name}_taps[{M}_TAPS] = {{
{coeff}
}};

void {name}_init({name}_state *s)
{{
    unsigned int i;
    for (i = 0u; i < 2u * {M}_TAPS; ++i) {{
        s->buf[i] = 0.0;
    }}
    s->pos = {M}_TAPS - 1u;
    s->nan_left = {M}_TAPS - 1u;
}}

double {name}_step({name}_state *s, double x)
{{
    unsigned int i;
    const double *w;
    double acc = 0.0;
    if (!isfinite(x)) {{
        x = 0.0;
        s->nan_left = {M}_TAPS;
    }}
    s->pos = (s->pos + 1u == {M}_TAPS) ? 0u : s->pos + 1u;
    s->buf[s->pos] = x;
    s->buf[s->pos + {M}_TAPS] = x;
    if (s->nan_left > 0u) {{
        s->nan_left -= 1u;
        return NAN;
    }}
    w = s->buf + s->pos + {M}_TAPS; /* w[0] newest, w[-i] age i */
    for (i = 0u; i < {M}_TAPS; ++i) {{
        acc += {name}_taps[i] * w[-(long)i];
    }}
    return acc;
}}
"""
    return {f"{name}.h": h, f"{name}.c": c}


# ---------------------------------------------------------------------- streaming

class FIRStream:
    """Streaming runner of an :class:`FIRFilter`.

    ``out[k] = sum_i taps[i] * y[k - i]``, NaN while fewer than ``window`` samples have been
    seen.  The state is a doubled ring buffer of the last ``window`` samples, so that
    :meth:`step` costs one buffer write and one dot product on a contiguous view, and
    :meth:`process` is one vectorised convolution of the chunk prefixed with the last
    ``window - 1`` samples (the same routine :meth:`FIRFilter.apply` uses).

    Parameters
    ----------
    fir : FIRFilter
        The filter to run.
    nan_policy : {"raise", "propagate"}
        ``"raise"`` (default): a NaN or inf input raises ``ValueError`` and leaves the state
        unchanged.  ``"propagate"``: the sample is stored as 0 and exactly the outputs whose
        window contains it are NaN (the ``window`` outputs starting at that sample), as
        ``apply(..., nan_policy="propagate")`` does.

    Attributes
    ----------
    filter : FIRFilter
        The filter being run (immutable).
    samples_seen : int
        Number of samples consumed since the last :meth:`reset` (history included).

    Examples
    --------
    >>> import orthodiff as od
    >>> f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
    >>> s = f.stream()
    >>> s.reset(history=[0.0] * (f.window - 1))   # start as if the past were all zeros
    >>> round(s.step(0.0), 12)
    0.0
    """

    __slots__ = (
        "_L",
        "_buf",
        "_nan_left",
        "_pos",
        "_rtaps",
        "_taps",
        "filter",
        "nan_policy",
        "samples_seen",
    )

    def __init__(self, fir: FIRFilter, *, nan_policy: str = "raise"):
        check_choice("nan_policy", nan_policy, NAN_POLICIES)
        taps = getattr(fir, "taps", None)
        if taps is None:
            raise ValueError(f"fir={fir!r} must be an FIRFilter (an object with taps)")
        self.filter = fir
        self.nan_policy = nan_policy
        self._L = int(np.size(taps))
        self._taps = np.asarray(taps, dtype=np.float64)
        # chronological order (oldest first) for the dot product with the ring buffer view
        self._rtaps = np.ascontiguousarray(self._taps[::-1])
        self._buf = np.zeros(2 * self._L)
        self.reset()

    # ------------------------------------------------------------------ state
    @property
    def window(self) -> int:
        """Number of taps of the filter."""
        return self._L

    @property
    def ready(self) -> bool:
        """True once the window is full (the next output is not a warm-up NaN)."""
        return self.samples_seen >= self._L - 1

    @property
    def history(self) -> np.ndarray:
        """The last ``window - 1`` samples, oldest first (zeros stand for samples not yet seen
        and for non-finite samples under ``nan_policy="propagate"``).  A copy."""
        p = self._pos
        return self._buf[p + 2 : p + 1 + self._L].copy()

    def reset(self, history=None) -> None:
        """Forget everything, optionally pre-loading past samples.

        Parameters
        ----------
        history : None, float or array_like
            ``None``: empty window, so the next ``window - 1`` outputs are NaN (as in
            :meth:`FIRFilter.apply`).  A 1-D array: samples that came before the next one,
            oldest first; they are consumed as if streamed (their outputs discarded), so with
            ``len(history) >= window - 1`` the next output is already valid.  A scalar: the
            signal has been constant at that value forever (steady-state start, no warm-up).
            History must be finite.
        """
        L = self._L
        self._buf[:] = 0.0
        self._pos = L - 1
        self._nan_left = L - 1
        self.samples_seen = 0
        if history is None:
            return
        h = np.asarray(as_signal("history", history), dtype=np.float64)
        if h.ndim > 1:
            raise ValueError(f"history must be a scalar or 1-D, got shape {h.shape}")
        if not np.all(np.isfinite(h)):
            raise ValueError("history must contain finite samples only")
        if h.ndim == 0:
            self._buf[:] = float(h)
            self._nan_left = 0
            self.samples_seen = L - 1
            return
        self._load(h)
        self.samples_seen = int(h.size)
        self._nan_left = max(0, L - 1 - int(h.size))

    def _load(self, ext: np.ndarray) -> None:
        """Write the last L samples of ``ext`` (a continuation of the stored history) into the
        ring so that the newest is at ``pos = L - 1``."""
        L = self._L
        if ext.size >= L - 1:
            tail = ext[ext.size - (L - 1) :]
        else:
            tail = np.concatenate([self.history[ext.size :], ext])
        last = np.concatenate([[0.0], tail])  # the oldest slot is overwritten by the next step
        self._buf[:L] = last
        self._buf[L:] = last
        self._pos = L - 1

    # ------------------------------------------------------------------ running
    def step(self, x) -> float:
        """Consume one sample and return the filter output for it (NaN during warm-up).

        ``x`` must be a real number (:func:`orthodiff._validation.check_sample`: str, bool,
        None, complex are a ``TypeError``); a non-finite one is a ``ValueError`` naming its
        sample number under ``nan_policy="raise"``.  On any error the state is unchanged.
        """
        v = check_sample(x, self.samples_seen, nan_policy=self.nan_policy)
        nan_left = self._nan_left
        if not math.isfinite(v):
            v = 0.0
            nan_left = self._L
        L = self._L
        p = self._pos + 1
        if p == L:
            p = 0
        buf = self._buf
        old = buf[p], buf[p + L]
        buf[p] = v
        buf[p + L] = v
        if nan_left:
            out = math.nan
            nan_left -= 1
        else:
            out = float(np.dot(self._rtaps, buf[p + 1 : p + 1 + L]))
            if not math.isfinite(out):  # finite samples, overflowing output: undo the write
                buf[p], buf[p + L] = old
                check_output_finite(np.array([out]), np.array([v]), self.filter, what="x")
        self._pos = p
        self._nan_left = nan_left
        self.samples_seen += 1
        return out

    def process(self, chunk) -> np.ndarray:
        """Consume a 1-D chunk of samples; returns as many outputs (float64).

        Equal to calling :meth:`step` on each sample, computed as one convolution.
        """
        x = check_chunk(chunk, self.samples_seen, nan_policy=self.nan_policy)
        n = x.size
        if n == 0:
            return np.empty(0)
        L = self._L
        bad = ~np.isfinite(x)
        anybad = bool(bad.any())
        if anybad:
            x = np.where(bad, 0.0, x)
        ext = np.concatenate([self.history, x])
        out = _convolve_valid(ext, self._taps)
        check_output_finite(out, x, self.filter, what="chunk")
        # NaN bookkeeping: output j is NaN if j < nan_left (warm-up or an earlier bad sample)
        # or if a bad sample lies within the last L samples up to j.
        nan_left = self._nan_left
        if nan_left:
            out[: min(nan_left, n)] = np.nan
        remaining = max(0, nan_left - n)
        if anybad:
            idx = np.arange(n)
            last_bad = np.maximum.accumulate(np.where(bad, idx, -L - 1))
            out[idx - last_bad < L] = np.nan
            lb = int(last_bad[-1])
            if lb >= 0:
                remaining = max(remaining, L - (n - lb))
        self._load(x)
        self._nan_left = remaining
        self.samples_seen += n
        return out

    def __repr__(self) -> str:
        return (f"FIRStream(window={self._L}, samples_seen={self.samples_seen}, "
                f"nan_policy={self.nan_policy!r})")
