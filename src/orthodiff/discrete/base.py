"""The interface every discrete realisation shares (FIR, IIR Laguerre, state-variable,
recursive Jacobi, notch): :class:`DiscreteFilter`, its :class:`Cost` and :class:`Stream`, and
the apply preamble (:func:`signal_apply`, :func:`signal_along_axis`, :func:`nonfinite_error`,
:func:`check_output_finite`) they all use.

Long records go through :meth:`DiscreteFilter.apply_chunk` (any split of a record into chunks
gives the outputs of ``apply``, the state carried from chunk to chunk), and Dask, pandas and
xarray inputs through :mod:`orthodiff.discrete.containers`.

The input rule of every realisation (batch and streams alike): a sample is a real number.
``apply`` takes any array of an integer or floating dtype (and, for the linear float
realisations FIR, IIR, state-variable and notch, a complex one: the real and imaginary parts
are filtered separately); bool, datetime64, timedelta64, str, bytes, object and masked arrays
are a ``TypeError`` naming the dtype.  float32 input gives float32 output (computed in float64
and rounded once; the recursive integer realisation returns float64, its integer outputs carry
up to 64 bits); every other real dtype gives float64.  Finite input whose outputs overflow is a
``ValueError`` naming the magnitude and the limit.  A stream's ``step`` and ``process`` follow
:func:`orthodiff._validation.check_sample` and :func:`orthodiff._validation.check_chunk`.

A realisation is immutable.  ``out[k]`` of ``apply`` estimates ``y^(order)(t_k - delay)``
(``delay`` in seconds).

Examples
--------
>>> import orthodiff as od
>>> f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
>>> isinstance(f, DiscreteFilter), f.cost().operations
(True, 19)
"""

from __future__ import annotations

import copy
import functools
import inspect
import math
from abc import ABC, abstractmethod
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np

from .._format import dumps, loads
from .._validation import NAN_POLICIES, as_signal, check_axis, check_choice, overflow_error

if TYPE_CHECKING:  # pragma: no cover
    from ..families.base import Differentiator


@dataclass(frozen=True)
class Cost:
    """Per-sample arithmetic and storage of a realisation (as counted in Table 3.4).

    Returned by every realisation's ``cost()``; each realisation's docstring says how it
    counts (e.g. an L-tap FIR filter: L multiplications, L - 1 additions).

    Attributes
    ----------
    multiplications : int
        Multiplications per output sample.
    additions : int
        Additions (and subtractions) per output sample.
    coefficients : int
        Constants stored.
    past_inputs : int
        Input samples kept (the current one included where the realisation says so).
    past_outputs : int
        Past outputs or state variables kept.

    Examples
    --------
    >>> import orthodiff as od
    >>> c = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1).cost()
    >>> c.multiplications, c.additions, c.operations, c.storage
    (10, 9, 19, 20)
    >>> c.to_dict()["operations"]
    19
    """

    multiplications: int
    additions: int
    coefficients: int
    past_inputs: int
    past_outputs: int

    @property
    def operations(self) -> int:
        """``multiplications + additions`` (the thesis' operation count)."""
        return self.multiplications + self.additions

    @property
    def storage(self) -> int:
        """``coefficients + past_inputs + past_outputs`` (values kept in memory)."""
        return self.coefficients + self.past_inputs + self.past_outputs

    def to_dict(self) -> dict:
        """The five counts and the derived ``operations`` and ``storage``, as a dict."""
        d = asdict(self)
        d["operations"] = self.operations
        d["storage"] = self.storage
        return d


def signal_along_axis(y, axis: int = -1, *, window: int = 1, ts: float | None = None):
    """The apply preamble every realisation shares: ``y`` as float64 with ``axis`` moved last.

    Parameters
    ----------
    y : array_like
        The signal (at least one dimension).
    axis : int
        The time axis.
    window : int
        The filter's memory in samples: ``y`` must have at least this many along ``axis``.
    ts : float, optional
        Sampling period, to state the window in seconds in the error.

    Returns
    -------
    x : ndarray
        float64 view or copy of ``y`` with the time axis last.
    ax : int
        The non-negative index of ``axis``.

    Raises
    ------
    TypeError
        If ``y`` is not an array of real numbers (see
        :func:`orthodiff._validation.as_signal`): complex input is filtered part by part by
        :func:`signal_apply`, never reduced to its real part here.
    ValueError
        If ``y`` is shorter than ``window`` along ``axis``.

    Examples
    --------
    >>> import numpy as np
    >>> x, ax = signal_along_axis(np.zeros((5, 3)), axis=0, window=4)
    >>> x.shape, ax
    ((3, 5), 0)
    >>> signal_along_axis([1.0, 2.0], window=3, ts=0.5)
    Traceback (most recent call last):
    ...
    ValueError: y has 2 samples along axis=-1, fewer than the filter window of 3 samples (1.5 s)
    """
    y = as_signal("y", y)
    ax = check_signal_shape(y.shape, axis, window=window, ts=ts)
    return np.moveaxis(np.asarray(y, dtype=np.float64), ax, -1), ax


def signal_apply(*, complex_ok: bool = True, keep_float32: bool = True):
    """Decorator of a realisation's ``apply(self, y, axis=-1, **options)``: the input rule
    shared by every realisation, in one place.

    The wrapped ``apply`` receives ``y`` as a real ndarray (integer or floating dtype).  The
    wrapper

    - refuses bool, datetime64, timedelta64, str, bytes, object and masked arrays with a
      ``TypeError`` naming the dtype (:func:`orthodiff._validation.as_signal`);
    - filters complex input as ``apply(y.real) + 1j * apply(y.imag)`` when ``complex_ok``
      (exact for a linear filter), else refuses it with a ``TypeError``;
    - returns float32 for float32 input when ``keep_float32`` (computed in float64, rounded
      once; an output beyond the float32 range is a ``ValueError``), complex64 for complex64;
    - turns a ``MemoryError`` or ``OverflowError`` raised inside numpy into a ``ValueError``
      naming the shape of ``y``;
    - hands a Dask array, a pandas Series/DataFrame or an xarray DataArray (recognised by the
      module of its type, so that numpy callers never import these libraries) to
      :func:`orthodiff.discrete.containers.apply_container`, which returns the same kind
      (``dim=`` names the time dimension of a DataArray, ``"time"`` by default).

    Parameters
    ----------
    complex_ok : bool
        The realisation is linear with real coefficients (FIR, IIR, state-variable, notch).
    keep_float32 : bool
        Round the output to float32 for float32 input (False: always float64, e.g. for the
        recursive integer realisation).

    Returns
    -------
    callable
        The decorator.

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
    >>> y = np.arange(30.0) * 1e-3
    >>> f.apply(y.astype(np.float32)).dtype, f.apply(y + 1j * y).dtype
    (dtype('float32'), dtype('complex128'))
    >>> f.apply(y > 0.01)
    Traceback (most recent call last):
    ...
    orthodiff._validation.SampleTypeError: y has dtype bool; a signal must hold real or complex
    numbers ...: booleans are not samples: pass y.astype(float) if 0/1 values are meant
    """

    def decorate(apply):
        @functools.wraps(apply)
        def wrapper(self, y, *args, **kwargs):
            if type(y).__module__.partition(".")[0] in CONTAINER_MODULES or "dim" in kwargs:
                from .containers import apply_container  # dask, pandas, xarray (lazily)

                return apply_container(self, wrapper, y, args, kwargs)
            arr = as_signal("y", y, complex_ok=complex_ok)
            if arr.dtype.kind == "c":
                re = wrapper(self, arr.real, *args, **kwargs)
                im = wrapper(self, arr.imag, *args, **kwargs)
                out = np.empty(re.shape, dtype=np.result_type(re.dtype, np.complex64))
                out.real = re
                out.imag = im
                return out
            try:
                # overflow is detected on the outputs (check_output_finite), not warned about
                with np.errstate(over="ignore", invalid="ignore"):
                    out = apply(self, arr, *args, **kwargs)
            except (MemoryError, OverflowError) as exc:
                gib = arr.size * 8 / 2**30
                raise ValueError(
                    f"y of shape {arr.shape} ({arr.size} samples, {gib:,.1f} GiB as float64) "
                    f"is too large for this filter's output and work arrays ({type(exc).__name__}:"
                    f" {exc}); filter it in pieces: f.stream().process(chunk) along time, or "
                    "slices along the other axes"
                ) from None
            if keep_float32 and arr.dtype == np.float32:
                out = _to_float32(self, out, arr)
            return out

        wrapper.signal_rule = (complex_ok, keep_float32)
        return wrapper

    return decorate


#: Top-level modules whose arrays ``apply`` hands to :mod:`orthodiff.discrete.containers`
#: (checked by ``type(y).__module__``, so numpy users never import them).
CONTAINER_MODULES = ("dask", "pandas", "xarray")


def _to_float32(f, out: np.ndarray, y: np.ndarray) -> np.ndarray:
    with np.errstate(over="ignore", invalid="ignore"):  # +inf + -inf in the sum: no warning
        o32 = out.astype(np.float32)
        total = np.add.reduce(o32, axis=None, dtype=np.float64)
    if not np.isfinite(total):
        lost = np.isfinite(out) & ~np.isfinite(o32)
        if lost.any():
            fin = y[np.isfinite(y)]
            peak = float(np.max(np.abs(fin))) if fin.size else math.nan
            raise overflow_error(peak, f._l1_gain(), np.float32)
    return o32


def check_output_finite(raw: np.ndarray, x: np.ndarray, f, what: str = "y") -> None:
    """Raise the overflow error if ``raw``, the outputs a filter computed from finite input
    ``x`` (non-finite samples already replaced), are not all finite.

    Parameters
    ----------
    raw : ndarray
        Outputs (warm-up excluded), before any NaN marking.
    x : ndarray
        The input they came from.
    f : DiscreteFilter
        The filter (its gain goes into the message).
    what : str
        The input's name.

    Raises
    ------
    ValueError
        Naming ``max |x|``, the filter's gain and the largest safe magnitude
        (:func:`orthodiff._validation.overflow_error`).

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
    >>> check_output_finite(np.array([1.0, 2.0]), np.array([0.0, 1.0]), f)  # passes
    >>> f.apply(np.full(20, 1e308))
    Traceback (most recent call last):
    ...
    ValueError: y has samples up to 1e+308 in magnitude and the filter outputs overflow ...
    """
    if raw.size <= 256:  # a step or a short chunk: the direct test is the cheapest
        if np.isfinite(raw).all():
            return
    else:  # a sum is cheaper than a mask; the mask only when the sum is not finite
        with np.errstate(over="ignore", invalid="ignore"):
            total = np.add.reduce(raw, axis=None)
        if np.isfinite(total) or np.isfinite(raw).all():
            return
    fin = x[np.isfinite(x)]
    peak = float(np.max(np.abs(fin))) if fin.size else math.nan
    raise overflow_error(peak, f._l1_gain(), what=what)


def check_signal_shape(shape: tuple, axis: int = -1, *, window: int = 1,
                       ts: float | None = None) -> int:
    """The checks of :func:`signal_along_axis` on a shape alone (for inputs that are not
    converted to float, such as integer counts).

    Parameters
    ----------
    shape : tuple of int
        The input's shape.
    axis : int
        The time axis.
    window : int
        The filter's memory in samples.
    ts : float, optional
        Sampling period, to state the window in seconds in the error.

    Returns
    -------
    int
        The non-negative index of ``axis``.

    Examples
    --------
    >>> check_signal_shape((4, 10), axis=-1, window=10)
    1
    """
    if len(shape) == 0:
        raise ValueError("y must be an array with at least one dimension")
    ax = check_axis(axis, len(shape))
    n = shape[ax]
    if n == 0:
        raise ValueError(f"y is empty along axis={axis}; the filter window is {window} samples")
    if n < window:
        secs = "" if ts is None else f" ({window * ts!r} s)"
        raise ValueError(
            f"y has {n} samples along axis={axis}, fewer than the filter window of {window} "
            f"samples{secs}"
        )
    return ax


def nonfinite_error(bad: np.ndarray, what: str = "y") -> ValueError:
    """The error for NaN or inf in an input whose time axis is last (``bad`` its mask).

    Returned, not raised, so that the caller's ``raise`` shows in the traceback.

    Parameters
    ----------
    bad : ndarray of bool
        Mask of the non-finite samples (at least one True), time axis last.
    what : str
        The name of the input in the message.

    Returns
    -------
    ValueError
        Naming the first non-finite index and the ``nan_policy`` to pass instead.

    Examples
    --------
    >>> import numpy as np
    >>> y = np.array([[0.0, 1.0, 2.0], [3.0, np.nan, 5.0]])
    >>> print(nonfinite_error(~np.isfinite(y)))
    y contains NaN or inf (first at index (1, 1) of the signal moved to the last axis); clean
    the data or pass nan_policy='propagate'
    """
    idx = np.argwhere(bad)[0]
    return ValueError(
        f"{what} contains NaN or inf (first at index {tuple(int(i) for i in idx)} of the "
        "signal moved to the last axis); clean the data or pass nan_policy='propagate'"
    )


class Stream(Protocol):
    """Sample-by-sample runner of a realisation (``f.stream()``): the state a filter needs
    between samples; every realisation's stream lives next to its filter.

    Feeding a signal through :meth:`step` and :meth:`process` in any chunking gives the same
    outputs as ``f.apply`` on the whole signal (``tests/test_contract.py`` checks it).

    Every stream takes samples by one rule (:func:`orthodiff._validation.check_sample`,
    :func:`orthodiff._validation.check_chunk`): a sample is a real number (int, float, a numpy
    integer or floating scalar or 0-d array; a chunk a 1-D array of those dtypes).  bool, str,
    bytes, None, complex, lists given to ``step``, datetime, object and masked values are a
    ``TypeError`` naming the sample number and the value (or the dtype); NaN or inf under
    ``nan_policy="raise"`` is a ``ValueError`` naming the sample number, counted from the start
    of the stream or its last ``reset``, and the value.  After any error the state is as before
    the call, so the stream can go on.  Outputs are float64 whatever the input dtype.

    Attributes
    ----------
    filter : DiscreteFilter
        The realisation being run (every stream of orthodiff has it).
    nan_policy : {"raise", "propagate"}
        As for ``f.apply``.
    samples_seen : int
        Samples consumed since the start or the last ``reset`` (a history given to ``reset``
        included); the sample numbers of the error messages count from there.

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> f = od.Laguerre(alpha=2, N=0, T=1e-2).to_iir(1e-3, order=1)
    >>> y = np.cos(np.arange(30) * 0.1)
    >>> s = f.stream()
    >>> out = np.concatenate([s.process(y[:11]), [s.step(y[11])], s.process(y[12:])])
    >>> bool(np.allclose(out, f.apply(y), rtol=0, atol=1e-12)), s.filter is f
    (True, True)
    >>> s.step("1.0")
    Traceback (most recent call last):
    ...
    orthodiff._validation.SampleTypeError: sample 30 of the stream is '1.0' (str); a sample must
    be a real number ...: convert it with float(...) first
    >>> s.process([1.0, float("nan")])
    Traceback (most recent call last):
    ...
    ValueError: sample 31 of the stream (chunk[1]) is nan; clean the data or create the stream
    with nan_policy='propagate'
    """

    samples_seen: int

    def step(self, x: float) -> float:
        """Consume one sample and return its output (a vector for a state-variable filter)."""
        ...

    def process(self, chunk) -> np.ndarray:
        """Consume a 1-D chunk and return as many outputs."""
        ...

    def reset(self, *args, **kwargs) -> None:
        """Return to the state of a fresh stream (some streams accept a history or ``x0``)."""
        ...


class DiscreteFilter(ABC):
    """The interface every discrete realisation honours (FIR, IIR, state-variable, recursive,
    notch): ``out[k]`` of :meth:`apply` estimates ``y^(order)(t_k - delay)``.

    Every realisation is immutable and provides :meth:`apply` (batch, any axis),
    :meth:`stream` (sample by sample; any chunking equals :meth:`apply`),
    :meth:`frequency_response`, :meth:`cost`, :meth:`error_norm` (a float),
    :meth:`to_dict`/:meth:`from_dict`, :meth:`to_json`/:meth:`from_json` (bit-exact round trip)
    and :meth:`to_c` (C99 with ``name_state``, ``name_init``, ``name_step``).
    ``tests/test_contract.py`` checks all of it for every realisation.

    Examples
    --------
    >>> import orthodiff as od
    >>> f = od.Laguerre(alpha=3, N=1, T=1e-2).to_iir(1e-3, order=1)
    >>> g = type(f).from_json(f.to_json())
    >>> g.to_json() == f.to_json(), isinstance(f.error_norm(), float)
    (True, True)
    """

    ts: float
    order: int
    delay: float
    differentiator: Differentiator | None

    @property
    def delay_samples(self) -> float:
        """Delay in samples (may be fractional)."""
        return self.delay / self.ts

    def _l1_gain(self) -> float:
        """``sum |h_k|`` of the impulse response (the largest output per unit input), for the
        overflow messages; the largest over the outputs of a multi-output filter."""
        W = int(getattr(self, "window", 1))
        settle = getattr(self, "settling_samples", None)
        n = W + int(min(settle() if callable(settle) else 4096, 100_000))  # inf if unstable
        x = np.zeros(W - 1 + n)
        x[W - 1] = 1.0
        total, state, seen = 0.0, None, 0
        with np.errstate(all="ignore"):
            # without settling_samples (state-variable, notch) the response may outlast n
            # samples: go on block by block until a block adds nothing the sum would show
            while True:
                out, state = self.apply_chunk(x, state)
                h = np.abs(np.asarray(out, dtype=np.float64))
                h = np.nan_to_num(h, nan=0.0).reshape(-1, h.shape[-1])
                part = h[:, W - 1:].sum(axis=-1) if seen == 0 else h.sum(axis=-1)
                total = total + part
                seen += x.size
                if callable(settle) or seen >= _L1_HORIZON or \
                        np.max(part) <= 1e-12 * np.max(total):
                    break
                x = np.zeros(n)
        return float(np.max(total))

    @abstractmethod
    def apply(self, y, axis: int = -1, *, nan_policy: str = "raise") -> np.ndarray:
        """Batch application along ``axis``; same shape out (a state-variable filter adds a
        leading axis, one entry per output order).  ``y`` may also be a Dask array, a pandas
        Series/DataFrame (time along the index) or an xarray DataArray (``dim="time"``): the
        same kind comes back (:mod:`orthodiff.discrete.containers`)."""

    @abstractmethod
    def frequency_response(self, w) -> np.ndarray:
        """Discrete-time frequency response at ``w`` (rad/s), phase referred to the sample
        instant (multiply by ``exp(1j * w * delay)`` to remove the filter's delay)."""

    @abstractmethod
    def cost(self) -> Cost:
        """Operations and storage per sample."""

    @abstractmethod
    def stream(self) -> Stream:
        """A fresh sample-by-sample runner; any chunking reproduces :meth:`apply`."""

    def apply_chunk(self, y, state=None, axis: int = -1, **kwargs) -> tuple[np.ndarray, object]:
        """Filter one chunk of a record and return its outputs and the state after it.

        Concatenating the outputs of successive calls over any split of a record along
        ``axis`` equals :meth:`apply` on the whole record, warm-up NaNs and ``nan_policy``
        marks included (bit for bit for the recursive integer realisation, to rounding for
        the others).  This is how long records are filtered in pieces (files, Dask arrays).

        Parameters
        ----------
        y : array_like
            One chunk of the record, time along ``axis`` (any length, 0 included); the same
            input rule as :meth:`apply` (real numbers; complex for the linear float
            realisations; float32 in, float32 out).
        state : object, optional
            ``None`` at the start of a record (the start :meth:`apply` uses), else the state
            returned by the previous call.  It is never changed in place: a chunk can be run
            again from the same state (e.g. by Dask on a retry).
        axis : int
            The time axis of ``y``.
        **kwargs
            The options of :meth:`apply` (``nan_policy=``, and ``initial=`` for the IIR and
            state-variable filters), given at the start of the record; they are kept in the
            state, and a later call that passes one must pass the same value.

        Returns
        -------
        out : ndarray
            The outputs of the chunk, shaped as :meth:`apply` shapes them.
        state : object
            The state after the chunk: an opaque picklable object, valid for chunks with the
            same shape on the other axes.

        Raises
        ------
        ValueError
            If ``state`` comes from another kind of filter or from chunks of another shape,
            or an option differs from the one the record started with; and as :meth:`apply`
            for the samples (a non-finite sample under ``nan_policy="raise"`` is named by its
            number in the record).
        TypeError
            For an option :meth:`apply` does not take, and as :meth:`apply` for the dtype.

        Notes
        -----
        The base class runs one :meth:`stream` per lane (a copy of the streams in ``state``);
        realisations override ``_chunk`` with a vectorised version.  ``_chunk(x, data,
        options, offset)`` receives the chunk as an array of a real dtype with time last
        (never empty), ``data`` (None at the start, else what the previous call returned:
        never to be mutated), the full ``options`` dict and the number of samples before the
        chunk; it returns the float64 outputs with time last and the new ``data``.

        Examples
        --------
        >>> import numpy as np, orthodiff as od
        >>> f = od.Laguerre(alpha=2, N=0, T=1e-2).to_iir(1e-3, order=1)
        >>> y = np.cos(np.arange(200) * 0.05).reshape(2, 100)
        >>> a, s = f.apply_chunk(y[:, :37])
        >>> b, s = f.apply_chunk(y[:, 37:], s)
        >>> bool(np.allclose(np.concatenate([a, b], axis=1), f.apply(y), rtol=1e-12, atol=0))
        True
        """
        complex_ok, keep_float32 = getattr(type(self).apply, "signal_rule", (True, True))
        arr = as_signal("y", y, complex_ok=complex_ok)
        if arr.ndim == 0:
            raise ValueError("y must be an array with at least one dimension (time along "
                             f"axis={axis})")
        ax = check_axis(axis, arr.ndim)
        tagged = isinstance(state, tuple) and len(state) == 3 and state[0] == "complex"
        if arr.dtype.kind == "c" or tagged:
            if state is not None and not tagged:
                raise ValueError("y is a complex chunk but state comes from real chunks: a "
                                 "record's chunks must all be complex or all real")
            s_re, s_im = (None, None) if state is None else state[1:]
            re, s_re = self.apply_chunk(arr.real, s_re, ax, **kwargs)
            im, s_im = self.apply_chunk(arr.imag if arr.dtype.kind == "c"
                                        else np.zeros_like(arr), s_im, ax, **kwargs)
            out = np.empty(re.shape, dtype=np.result_type(re.dtype, np.complex64))
            out.real = re
            out.imag = im
            return out, ("complex", s_re, s_im)
        lanes = arr.shape[:ax] + arr.shape[ax + 1:]
        options, data, offset = self._chunk_state(state, lanes, kwargs)
        x = np.moveaxis(arr, ax, -1)
        n = x.shape[-1]
        if n == 0:
            nout = getattr(self, "n_outputs", None)
            out = np.empty(((nout,) if nout is not None else ()) + x.shape)
        else:
            try:
                with np.errstate(over="ignore", invalid="ignore"):
                    out, data = self._chunk(x, data, options, offset)
            except (MemoryError, OverflowError) as exc:
                raise ValueError(
                    f"the chunk of shape {arr.shape} is too large for this filter's work "
                    f"arrays ({type(exc).__name__}: {exc}); use shorter chunks") from None
        if keep_float32 and arr.dtype == np.float32:
            out = _to_float32(self, out, x)
        out = np.moveaxis(out, -1, ax + 1 if out.ndim > x.ndim else ax)
        new = {"filter": type(self).__name__, "lanes": lanes, "options": options,
               "samples": offset + n, "data": data}
        return out, new

    def _chunk_state(self, state, lanes: tuple, kwargs: dict):
        """Check ``state`` against this filter and the chunk; ``(options, data, offset)``."""
        names = _apply_options(type(self))
        unknown = sorted(set(kwargs) - set(names))
        if unknown:
            raise TypeError(f"apply_chunk got the option(s) {unknown}, which "
                            f"{type(self).__name__}.apply does not take (it takes "
                            f"{sorted(names)})")
        if state is None:
            options = {**names, **kwargs}
            if "nan_policy" in options:
                check_choice("nan_policy", options["nan_policy"], NAN_POLICIES)
            return options, None, 0
        if not (isinstance(state, dict) and state.get("filter") == type(self).__name__):
            what = state.get("filter") if isinstance(state, dict) else type(state).__name__
            raise ValueError(f"state comes from {what!r}, not from this "
                             f"{type(self).__name__}.apply_chunk; pass state=None to start a "
                             "record")
        if tuple(state["lanes"]) != lanes:
            raise ValueError(f"the chunk has shape {lanes} on the axes other than time, but "
                             f"state belongs to chunks of shape {tuple(state['lanes'])}: every "
                             "chunk of a record must have the same shape apart from time")
        options = state["options"]
        for k, v in kwargs.items():
            if v != options[k]:
                raise ValueError(f"{k}={v!r} differs from {k}={options[k]!r} the record "
                                 "started with (the options are kept in the state)")
        return options, state["data"], int(state["samples"])

    def _chunk(self, x: np.ndarray, data, options: dict, offset: int):
        """Default chunk runner: one :meth:`stream` per lane, copied from ``data``."""
        lanes = x.shape[:-1]
        flat = x.reshape(-1, x.shape[-1])
        if data is None:
            streams = [self.stream(**options) for _ in range(flat.shape[0])]
        else:  # a copy: the caller's state stays as it was; the filter itself is shared
            streams = copy.deepcopy(list(data), memo={id(self): self})
        outs = [np.asarray(s.process(row), dtype=np.float64)
                for s, row in zip(streams, flat, strict=True)]
        nout = getattr(self, "n_outputs", None)
        if not outs:
            out = np.empty(((nout,) if nout is not None else ()) + x.shape)
        else:
            out = np.stack(outs, axis=-2)
            out = out.reshape(out.shape[:-2] + lanes + (x.shape[-1],))
        return out, tuple(streams)

    @abstractmethod
    def to_dict(self) -> dict:
        """JSON-ready description with a ``"type"`` key (see :func:`orthodiff.export.from_dict`)."""

    @classmethod
    @abstractmethod
    def from_dict(cls, d: dict) -> DiscreteFilter:
        """Inverse of :meth:`to_dict` (coefficients bit for bit)."""

    def to_json(self, **kwargs) -> str:
        """JSON text of :meth:`to_dict` (``kwargs`` go to :func:`json.dumps`); floats are
        written as their shortest repr, so :meth:`from_json` rebuilds the filter exactly."""
        return dumps(self.to_dict(), **kwargs)

    @classmethod
    def from_json(cls, s: str | bytes) -> DiscreteFilter:
        """Inverse of :meth:`to_json`; the JSON must describe this class."""
        return cls.from_dict(loads(s))

    @abstractmethod
    def to_c(self, name: str) -> dict[str, str]:
        """C99 sources ``{"name.h": ..., "name.c": ...}`` with ``name_state``, ``name_init`` and
        ``name_step``."""

    def error_norm(self, db: bool = True, omega: float | None = None) -> float:
        """The error norm J of (3.12) against the continuous parent ``differentiator``
        (``omega`` defaults to the Nyquist frequency pi / ts); a float (in dB by default)."""
        from .analysis import error_norm

        return error_norm(self, omega=omega, db=db)


#: Samples of the impulse response summed at most by ``DiscreteFilter._l1_gain`` (for a
#: realisation without ``settling_samples``).
_L1_HORIZON = 2_000_000


@functools.cache
def _apply_options(cls) -> dict:
    """The keyword-only options of ``cls.apply`` with their defaults (``nan_policy`` ...)."""
    sig = inspect.signature(inspect.unwrap(cls.apply))
    return {p.name: p.default for p in sig.parameters.values()
            if p.kind is inspect.Parameter.KEYWORD_ONLY}


def chunk_nonfinite_error(bad: np.ndarray, offset: int, what: str = "y") -> ValueError:
    """The error for NaN or inf in a chunk (``bad`` its mask, time last) under
    ``nan_policy="raise"``, naming the sample's number in the record.

    Parameters
    ----------
    bad : ndarray of bool
        Mask of the non-finite samples of the chunk (at least one True), time axis last.
    offset : int
        Samples of the record before the chunk.
    what : str
        The input's name.

    Returns
    -------
    ValueError

    Examples
    --------
    >>> import numpy as np
    >>> print(chunk_nonfinite_error(np.array([False, True]), 100))
    y contains NaN or inf (first at sample 101 of the record, ...); clean the data or pass ...
    """
    idx = tuple(int(i) for i in np.argwhere(bad)[0])
    return ValueError(
        f"{what} contains NaN or inf (first at sample {offset + idx[-1]} of the record, index "
        f"{idx} of the chunk with time last); clean the data or pass nan_policy='propagate'"
    )


def poison_chunk(x: np.ndarray, poisoned: np.ndarray, nan_policy: str, offset: int):
    """The NaN rule of the recursive float realisations (IIR, state-variable) for a chunk:
    from a lane's first non-finite sample on, every output of that lane is NaN.

    Parameters
    ----------
    x : ndarray
        The chunk, float64, time last.
    poisoned : ndarray of bool
        Per lane (``x.shape[:-1]``): a non-finite sample was seen in an earlier chunk.
    nan_policy : str
        ``"raise"`` (a non-finite sample is :func:`chunk_nonfinite_error`) or ``"propagate"``.
    offset : int
        Samples of the record before the chunk.

    Returns
    -------
    x : ndarray
        The chunk with the poisoned samples set to 0 (``x`` itself when none is).
    poisoned : ndarray of bool
        The lanes poisoned after the chunk.
    mask : ndarray of bool or None
        Where the outputs are NaN (None when nowhere).

    Examples
    --------
    >>> import numpy as np
    >>> x, p, m = poison_chunk(np.array([[1.0, np.nan, 2.0]]), np.array([False]),
    ...                        "propagate", 0)
    >>> x.tolist(), p.tolist(), m.tolist()
    ([[1.0, 0.0, 0.0]], [True], [[False, True, True]])
    """
    bad = ~np.isfinite(x)
    if not (poisoned.any() or bad.any()):
        return x, poisoned, None
    if nan_policy == "raise":
        raise chunk_nonfinite_error(bad, offset)
    mask = poisoned[..., None] | (np.cumsum(bad, axis=-1) > 0)
    return np.where(mask, 0.0, x), mask[..., -1].copy(), mask


# ---------------------------------------------------------------------- array attributes
class _CopyOnRead:
    """Data descriptor of an array attribute of a frozen realisation (see
    :func:`copy_on_read`)."""

    def __init__(self, name: str):
        self.name = name

    def __get__(self, obj, objtype=None):
        if obj is None:
            return self
        v = obj.__dict__[self.name]
        if v is None:
            return None
        if isinstance(v, tuple):
            return tuple(np.array(a) for a in v)
        return np.array(v)

    def __set__(self, obj, value):
        # reached only through object.__setattr__ (the frozen dataclass refuses f.x = ...)
        obj.__dict__[self.name] = value


def copy_on_read(*names: str):
    """Class decorator for frozen dataclass realisations: reading one of the array attributes
    ``names`` gives a fresh writable copy of the stored read-only array.

    The filter keeps its coefficients read-only (what it computes with cannot change), while
    ``scipy.signal.sosfilt(f.sos, x)`` and every other function that wants a writable buffer
    take the attribute as it is.  A tuple of arrays is copied element-wise.  The realisation's
    own code reads the stored array with :func:`stored` (no copy).  Apply it on top of
    ``@dataclass``.

    Parameters
    ----------
    *names : str
        The dataclass fields holding arrays (or tuples of arrays).

    Returns
    -------
    callable
        The class decorator.

    Examples
    --------
    >>> import scipy.signal, numpy as np, orthodiff as od
    >>> f = od.Laguerre(alpha=5, N=0, T=2.8e-3).to_iir(1e-4, order=1)
    >>> f.sos.flags.writeable, stored(f, "sos").flags.writeable
    (True, False)
    >>> y = scipy.signal.sosfilt(f.sos, np.ones(5))
    >>> f.sos is f.sos                         # a fresh copy each time
    False
    """

    def decorate(cls):
        for name in names:
            setattr(cls, name, _CopyOnRead(name))
        return cls

    return decorate


def stored(obj, name: str):
    """The stored (read-only, not copied) array attribute ``name`` of ``obj``: for the
    realisations' own code, where :func:`copy_on_read` would copy on every read.

    Parameters
    ----------
    obj : object
        A realisation.
    name : str
        The attribute.

    Returns
    -------
    ndarray or tuple of ndarray
        The array (or arrays) itself.

    Examples
    --------
    >>> import orthodiff as od
    >>> f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
    >>> t = stored(f, "taps")
    >>> t.flags.writeable, bool((t == f.taps).all())
    (False, True)
    """
    return obj.__dict__[name]
