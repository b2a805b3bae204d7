"""Shared input checks, the warning base classes and :func:`warn`.

Every check failure is a ``ValueError`` naming the value and the rule, so callers pass the
argument's name along with its value.

Examples
--------
>>> from orthodiff._validation import check_positive
>>> check_positive("ts", 1e-3)
0.001
>>> check_positive("ts", -1e-3)
Traceback (most recent call last):
...
ValueError: ts=-0.001 must be > 0
"""

from __future__ import annotations

import math
import numbers

import numpy as np

__all__ = [
    "NAN_POLICIES",
    "OrthodiffWarning",
    "WindowRoundingWarning",
    "TruncationWarning",
    "DesignWarning",
    "check_real",
    "check_positive",
    "check_order",
    "check_int",
    "check_axis",
    "check_choice",
    "warn",
    "ORDER_NOT_GIVEN",
    "order_or_default",
    "MAX_TAPS",
    "WindowTooLongError",
    "check_window_cells",
    "CutoffAboveNyquistError",
    "check_cutoff_below_nyquist",
]


#: The NaN policies of every filter's ``apply`` and ``stream``: ``"raise"`` refuses non-finite
#: input, ``"propagate"`` makes NaN exactly the outputs that depend on a non-finite sample (its
#: window for the FIR and recursive Jacobi filters, every later output for the IIR and
#: state-variable filters, whose memory is infinite).
#: Estimators, which may drop samples, have their own pair ``("raise", "omit")``
#: (:data:`orthodiff.estimation.estimators.NAN_POLICIES`).
NAN_POLICIES = ("raise", "propagate")


class OrthodiffWarning(UserWarning):
    """Base class of the warnings emitted by orthodiff.

    Filter on it to silence (or turn into errors) every orthodiff warning at once.

    Examples
    --------
    >>> import warnings, orthodiff as od
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("error", OrthodiffWarning)
    ...     od.Jacobi(alpha=2, beta=2, N=0, T=1.05e-2).discretize(1e-3, order=0)
    Traceback (most recent call last):
    ...
    orthodiff._validation.WindowRoundingWarning: T=0.0105 is not a whole number of samples ...
    """


class WindowRoundingWarning(OrthodiffWarning):
    """A window was rounded to whole samples; the realised values differ from the request.

    Issued when a Jacobi window ``T`` (s) is not a whole number of sampling periods ``ts``:
    the FIR filter realises the rounded window, recorded in ``f.differentiator``.

    Examples
    --------
    >>> import warnings, orthodiff as od
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     f = od.Jacobi(alpha=2, beta=2, N=0, T=1.05e-2).discretize(1e-3, order=0)
    >>> caught[0].category.__name__, f.window, f.differentiator.T
    ('WindowRoundingWarning', 10, 0.01)
    """


class TruncationWarning(OrthodiffWarning):
    """An infinite kernel was truncated in a way that deserves attention.

    Issued by the Hermite family when the window of a delay-free design does not settle at
    lag 0 while its centre ``mu`` is shifted (the filter keeps the last ``mu``; see
    ``FIRFilter.delay``).  Like every orthodiff warning it can be made an error.

    Examples
    --------
    >>> import warnings
    >>> issubclass(TruncationWarning, OrthodiffWarning)
    True
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("error", TruncationWarning)
    ...     warnings.warn("window did not settle", TruncationWarning)
    Traceback (most recent call last):
    ...
    orthodiff._validation.TruncationWarning: window did not settle
    """


class DesignWarning(OrthodiffWarning):
    """A realisation does not do what its continuous design says.

    Issued by :func:`orthodiff.discrete.fir.design_fir` (``discretize``, ``to_recursive``)
    from measured facts of the realised filter: its frequency response differs from the
    continuous design's by more than 10 % of the peak in the pass band (a kernel under-sampled
    by the window: alpha or beta far above the window's resolution, N not small against the
    number of taps), or the tap correction leaves its moment conditions violated (an
    ill-conditioned correction: a high derivative order).  The message says what to change.

    Examples
    --------
    >>> import warnings, orthodiff as od
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     f = od.Jacobi(alpha=30, beta=3, N=1, T=19 * 2e-4).discretize(2e-4, order=1)
    >>> caught[0].category.__name__
    'DesignWarning'
    """


def warn(message: str, category: type[Warning]) -> None:
    """``warnings.warn`` attributed to the first caller outside orthodiff, however deep in the
    library the warning arises.

    The stack is walked from the caller of ``warn`` outwards past every frame of a file of
    the orthodiff package; the warning names the first frame beyond them (the user's line),
    so filters by module and the default "once per location" rule apply to user code.

    Parameters
    ----------
    message : str
        The warning text.
    category : type of Warning
        Usually a subclass of :class:`OrthodiffWarning`.

    Examples
    --------
    >>> import warnings
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     warn("T was rounded", WindowRoundingWarning)
    >>> caught[0].category.__name__, str(caught[0].message), caught[0].filename
    ('WindowRoundingWarning', 'T was rounded', '<doctest ...>')

    From deep inside a design call, the warning still names the caller's line:

    >>> import orthodiff as od
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     f = od.Jacobi(alpha=2, beta=2, N=0, T=1.05e-2).discretize(1e-3, order=0)
    >>> caught[0].filename
    '<doctest ...>'
    """
    import os
    import sys
    import warnings

    pkg = os.path.dirname(os.path.abspath(__file__))
    level = 2  # 1 would be this function, 2 its caller
    frame = sys._getframe(1)
    while frame is not None and os.path.abspath(frame.f_code.co_filename).startswith(pkg):
        frame = frame.f_back
        level += 1
    warnings.warn(message, category, stacklevel=level)


def check_real(name: str, value) -> float:
    """Return ``value`` as a finite float or raise ``ValueError`` naming it.

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    value : numbers.Real
        Any real number (numpy scalars included); bools are refused.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        If ``value`` is not a real number (a bool, a string, a complex) or is NaN or inf.

    Examples
    --------
    >>> check_real("theta", 1)
    1.0
    >>> check_real("theta", float("inf"))
    Traceback (most recent call last):
    ...
    ValueError: theta=inf must be finite
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name}={value!r} must be a real number")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name}={value!r} must be finite")
    return v


def check_positive(name: str, value) -> float:
    """Return ``value`` as a finite float > 0 (a period in s, a frequency in rad/s).

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    value : numbers.Real
        The value to check (as in :func:`check_real`).

    Returns
    -------
    float

    Raises
    ------
    ValueError
        If ``value`` fails :func:`check_real` or is <= 0.

    Examples
    --------
    >>> check_positive("ts", 1e-3)
    0.001
    >>> check_positive("ts", 0)
    Traceback (most recent call last):
    ...
    ValueError: ts=0 must be > 0
    """
    v = check_real(name, value)
    if v <= 0:
        raise ValueError(f"{name}={value!r} must be > 0")
    return v


def check_int(name: str, value, minimum: int = 0) -> int:
    """Return ``value`` as an int >= ``minimum``.

    Only integers are accepted (numpy integers included): integral floats such as ``2.0``
    and bools are refused, since an order or a count is an int.

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    value : numbers.Integral
        The value to check.
    minimum : int
        Smallest admissible value.

    Returns
    -------
    int

    Raises
    ------
    ValueError
        If ``value`` is not an integer or is below ``minimum``.

    Examples
    --------
    >>> check_int("N", 3, 1)
    3
    >>> check_int("order", 2.0)
    Traceback (most recent call last):
    ...
    ValueError: order=2.0 must be an integer >= 0
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name}={value!r} must be an integer >= {minimum}")
    v = int(value)
    if v < minimum:
        raise ValueError(f"{name}={value!r} must be an integer >= {minimum}")
    return v


def check_order(order) -> int:
    """A derivative order: an int >= 0 (``check_int("order", order, 0)``).

    Examples
    --------
    >>> check_order(2)
    2
    >>> check_order(-1)
    Traceback (most recent call last):
    ...
    ValueError: order=-1 must be an integer >= 0
    """
    return check_int("order", order, 0)


def check_axis(axis, ndim: int) -> int:
    """The non-negative index of ``axis`` in an array of ``ndim`` dimensions (like numpy's
    ``normalize_axis_index``, but a ``ValueError`` naming the value).

    Parameters
    ----------
    axis : int
        The time axis; negative values count from the end.
    ndim : int
        Number of dimensions of the signal ``y``.

    Returns
    -------
    int
        ``axis`` in ``0..ndim-1``.

    Raises
    ------
    ValueError
        If ``axis`` is not an integer or not in ``-ndim..ndim-1``.

    Examples
    --------
    >>> check_axis(-1, 3)
    2
    >>> check_axis(3, 2)
    Traceback (most recent call last):
    ...
    ValueError: axis=3 is out of range for y with 2 dimensions
    """
    if isinstance(axis, bool) or not isinstance(axis, (int, np.integer)):
        raise ValueError(f"axis={axis!r} must be an integer")
    if not -ndim <= axis < ndim:
        raise ValueError(f"axis={axis!r} is out of range for y with {ndim} dimensions")
    return int(axis) % ndim


def check_choice(name: str, value, choices) -> None:
    """``value`` must be one of ``choices`` (e.g. a nan_policy), else ``ValueError``.

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    value : object
        The value to check.
    choices : tuple
        The admissible values (shown in the message).

    Raises
    ------
    ValueError
        If ``value not in choices``.

    Examples
    --------
    >>> check_choice("nan_policy", "raise", NAN_POLICIES)   # passes silently
    >>> check_choice("nan_policy", "skip", NAN_POLICIES)
    Traceback (most recent call last):
    ...
    ValueError: nan_policy='skip' must be one of ('raise', 'propagate')
    """
    if value not in choices:
        raise ValueError(f"{name}={value!r} must be one of {choices}")


class _OrderNotGiven:
    """The type of :data:`ORDER_NOT_GIVEN` (one instance, falsy, shown as its name)."""

    _instance = None

    def __new__(cls):
        if cls._instance is None:
            cls._instance = super().__new__(cls)
        return cls._instance

    def __repr__(self) -> str:
        return "ORDER_NOT_GIVEN"

    def __reduce__(self):
        return (_OrderNotGiven, ())


#: Default of ``order`` in the designers whose historical default was 0 (``discretize``,
#: ``to_iir``, ``to_recursive``, ``fir_window`` and the ``design_*`` functions behind them):
#: omitting ``order`` is deprecated, see :func:`order_or_default`.
ORDER_NOT_GIVEN = _OrderNotGiven()


def order_or_default(order, where: str):
    """``order`` itself, or 0 with a ``DeprecationWarning`` when it was omitted.

    ``discretize``, ``to_iir`` and ``to_recursive`` used to default to ``order=0`` (the
    smoother) while :func:`orthodiff.differentiate` defaults to 1 (the first derivative); the
    default is deprecated so that the order is always stated.

    Parameters
    ----------
    order : int or ORDER_NOT_GIVEN
        The caller's argument (validated later by :func:`check_order`).
    where : str
        The function's name, for the message.

    Returns
    -------
    object
        ``order`` unchanged, or 0 if it is :data:`ORDER_NOT_GIVEN`.

    Warns
    -----
    DeprecationWarning
        If ``order`` is :data:`ORDER_NOT_GIVEN`.

    Examples
    --------
    >>> order_or_default(1, "discretize")
    1
    >>> import warnings
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     order_or_default(ORDER_NOT_GIVEN, "discretize")
    0
    >>> print(caught[0].message)  # doctest: +ELLIPSIS
    discretize(): pass order= explicitly: order=0 is the smoother, order=1 the first ...
    """
    if order is ORDER_NOT_GIVEN:
        warn(
            f"{where}(): pass order= explicitly: order=0 is the smoother, order=1 the first "
            "derivative; the default will be removed",
            DeprecationWarning,
        )
        return 0
    return order


#: Largest FIR window, in sampling cells, that a design may have (2**20 = 1,048,576; the
#: trapezoidal and foh rules have one tap more than cells).  Designing such a window takes
#: about 0.8 s and 150 MB (midpoint), applying it costs a million multiply-adds per output
#: sample; a longer window means a cutoff below 1e-6 of the Nyquist frequency, which is
#: better served by decimating the signal first.  Checked before anything is allocated.
MAX_TAPS = 2**20


class WindowTooLongError(ValueError):
    """An FIR window longer than :data:`MAX_TAPS` sampling cells (refused before allocation).

    A ``ValueError``; ``cells`` (float), ``T`` and ``ts`` (seconds) say what was asked.

    Examples
    --------
    >>> import orthodiff as od
    >>> try:
    ...     od.Jacobi(alpha=3, beta=3, N=1, T=6.0).discretize(1e-6, order=1)
    ... except WindowTooLongError as exc:
    ...     print(exc.cells, exc.T, exc.ts, isinstance(exc, ValueError))
    6000000.0 6.0 1e-06 True
    """

    def __init__(self, message: str, *, cells: float, T: float, ts: float):
        super().__init__(message)
        self.cells, self.T, self.ts = cells, T, ts


def check_window_cells(cells: float, *, design, T: float, ts: float, span: float,
                       limit: int | None = MAX_TAPS) -> int:
    """The number of sampling cells of an FIR window as an int, if it is at most ``limit``
    (:data:`MAX_TAPS`); else a ``ValueError`` naming the design, ``T``, ``ts`` and the window.

    :func:`orthodiff.discrete.fir.design_fir` calls it before the taps are computed, so that
    a window of millions of samples is refused without allocating it; ``fir_window``, which
    only counts the cells, calls it with ``limit=None`` (finite counts only).

    Parameters
    ----------
    cells : float
        The window length in sampling periods (``span / ts``, possibly not yet rounded).
    design : object
        The continuous design (its repr is shown).
    T : float
        Its time scale in seconds.
    ts : float
        The sampling period in seconds.
    span : float
        The lags the window covers, in seconds.
    limit : int or None
        Largest admissible count; ``None``: any finite count.

    Returns
    -------
    int
        ``cells`` rounded to the nearest integer.

    Raises
    ------
    WindowTooLongError
        (a ``ValueError``) if ``cells`` exceeds ``limit`` or is not finite.

    Examples
    --------
    >>> check_window_cells(19.0, design="Jacobi(...)", T=3.8e-3, ts=2e-4, span=3.8e-3)
    19
    >>> check_window_cells(6e6, design="Jacobi(...)", T=6.0, ts=1e-6, span=6.0)
    Traceback (most recent call last):
    ...
    orthodiff._validation.WindowTooLongError: the FIR window of Jacobi(...) (T=6.0 s) ...
    """
    if not (math.isfinite(cells) and (limit is None or cells <= limit + 0.5)):
        rule = "not a finite count" if limit is None else f"more than MAX_TAPS={limit}"
        raise WindowTooLongError(
            f"the FIR window of {design} (T={T!r} s) at ts={ts!r} s spans {span:.6g} s = "
            f"{cells:.6g} samples, {rule}: shorten the window (a smaller T, i.e. a higher "
            "cutoff) or sample more slowly (decimate to a larger ts)",
            cells=float(cells), T=T, ts=ts,
        )
    return round(cells)


class CutoffAboveNyquistError(ValueError):
    """A cutoff above the Nyquist frequency ``pi / ts`` of the sampling period (a
    ``ValueError``); the CLI adds a hint about the units of the time column.

    Examples
    --------
    >>> issubclass(CutoffAboveNyquistError, ValueError)
    True
    """


def check_cutoff_below_nyquist(cutoff: float, ts: float, *, given: str | None = None) -> None:
    """Refuse a cutoff (rad/s) above the Nyquist frequency ``pi / ts`` of ``ts`` (s).

    Parameters
    ----------
    cutoff : float
        The cutoff in rad/s.
    ts : float
        The sampling period in seconds.
    given : str, optional
        How the user gave it, for the message (e.g. ``"cutoff_hz=2000 Hz"``); default
        ``"cutoff X rad/s"``.

    Raises
    ------
    CutoffAboveNyquistError
        If ``cutoff > pi / ts``.

    Examples
    --------
    >>> check_cutoff_below_nyquist(2000.0, 1e-3)     # below pi / ts = 3141.6 rad/s
    >>> check_cutoff_below_nyquist(5000.0, 1e-3)
    Traceback (most recent call last):
    ...
    orthodiff._validation.CutoffAboveNyquistError: cutoff 5000 rad/s is above pi/ts = 3141.59 ...
    """
    nyq = math.pi / ts
    if cutoff > nyq:
        what = given if given is not None else f"cutoff {cutoff:.6g} rad/s"
        raise CutoffAboveNyquistError(
            f"{what} is above pi/ts = {nyq:.6g} rad/s, the Nyquist frequency of ts={ts!r} s: "
            "no filter on this sampling grid reaches it; lower the cutoff (a longer window T) "
            "or sample faster (a smaller ts)"
        )


def as_float_array(name: str, value) -> np.ndarray:
    """``np.asarray(value, dtype=float64)``, or a ``ValueError`` naming ``name``."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be an array of real numbers ({exc})") from None
    return arr
