"""Sample-by-sample and chunk-by-chunk application of discrete differentiators.

This is the only module in orthodiff with mutable state.  A stream is created from a filter
(``f.stream()``) and consumes a signal one sample (:meth:`FIRStream.step`) or one chunk
(:meth:`FIRStream.process`) at a time.  For every chunking the outputs equal the batch result
``f.apply(y)`` (to rounding), including the warm-up: the first ``window - 1`` outputs are NaN
because the window is not yet full.

Examples
--------
>>> import numpy as np, orthodiff as od
>>> f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
>>> y = 3 * np.arange(40) * 1e-3
>>> s = f.stream()
>>> out = np.concatenate([s.process(y[:7]), [s.step(y[7])], s.process(y[8:])])
>>> bool(np.allclose(out, f.apply(y), equal_nan=True))
True
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ._validation import as_float_array, check_choice

if TYPE_CHECKING:  # pragma: no cover
    from .discrete.fir import FIRFilter

__all__ = ["FIRStream"]

NAN_POLICIES = ("raise", "propagate")


class FIRStream:
    """Streaming runner of an :class:`~orthodiff.discrete.fir.FIRFilter`.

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
        h = as_float_array("history", history)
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
        """Consume one sample and return the filter output for it (NaN during warm-up)."""
        try:
            v = float(x)
        except (TypeError, ValueError):
            raise ValueError(f"x={x!r} must be a real scalar sample") from None
        if not math.isfinite(v):
            if self.nan_policy == "raise":
                raise ValueError(
                    f"x={v!r} (sample {self.samples_seen} of the stream) is NaN or inf; clean "
                    "the data or create the stream with nan_policy='propagate'"
                )
            v = 0.0
            self._nan_left = self._L
        L = self._L
        p = self._pos + 1
        if p == L:
            p = 0
        self._pos = p
        buf = self._buf
        buf[p] = v
        buf[p + L] = v
        self.samples_seen += 1
        if self._nan_left:
            self._nan_left -= 1
            return math.nan
        return float(np.dot(self._rtaps, buf[p + 1 : p + 1 + L]))

    def process(self, chunk) -> np.ndarray:
        """Consume a 1-D chunk of samples; returns as many outputs (float64).

        Equal to calling :meth:`step` on each sample, computed as one convolution.
        """
        from .discrete.fir import _convolve_valid

        x = as_float_array("chunk", chunk)
        if x.ndim == 0:
            raise ValueError("chunk must be 1-D; use step() for a single sample")
        if x.ndim > 1:
            raise ValueError(f"chunk must be 1-D, got shape {x.shape}")
        n = x.size
        if n == 0:
            return np.empty(0)
        L = self._L
        bad = ~np.isfinite(x)
        anybad = bool(bad.any())
        if anybad:
            if self.nan_policy == "raise":
                i = int(np.argmax(bad))
                raise ValueError(
                    f"chunk contains NaN or inf (first at index {i}, sample "
                    f"{self.samples_seen + i} of the stream); clean the data or create the "
                    "stream with nan_policy='propagate'"
                )
            x = np.where(bad, 0.0, x)
        ext = np.concatenate([self.history, x])
        out = _convolve_valid(ext, self._taps)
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
