"""The interface every discrete realisation shares (FIR, IIR Laguerre, state-variable,
recursive Jacobi, notch): :class:`DiscreteFilter`, its :class:`Cost` and :class:`Stream`, and
the apply preamble (:func:`signal_along_axis`, :func:`nonfinite_error`) they all use.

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

from abc import ABC, abstractmethod
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np

from .._format import dumps, loads
from .._validation import as_float_array, check_axis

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
    y = as_float_array("y", y)
    ax = check_signal_shape(y.shape, axis, window=window, ts=ts)
    return np.moveaxis(y, ax, -1), ax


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

    Attributes
    ----------
    filter : DiscreteFilter
        The realisation being run (every stream of orthodiff has it).
    nan_policy : {"raise", "propagate"}
        As for ``f.apply``.

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> f = od.Laguerre(alpha=2, N=0, T=1e-2).to_iir(1e-3, order=1)
    >>> y = np.cos(np.arange(30) * 0.1)
    >>> s = f.stream()
    >>> out = np.concatenate([s.process(y[:11]), [s.step(y[11])], s.process(y[12:])])
    >>> bool(np.allclose(out, f.apply(y), rtol=0, atol=1e-12)), s.filter is f
    (True, True)
    """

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

    @abstractmethod
    def apply(self, y, axis: int = -1, *, nan_policy: str = "raise") -> np.ndarray:
        """Batch application along ``axis``; same shape out (a state-variable filter adds a
        leading axis, one entry per output order)."""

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
