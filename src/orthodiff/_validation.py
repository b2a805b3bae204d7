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
    "SampleTypeError",
    "DesignWarning",
    "check_real",
    "check_positive",
    "check_order",
    "check_int",
    "check_axis",
    "check_choice",
    "check_sample",
    "check_chunk",
    "as_signal",
    "signal_dtype",
    "overflow_error",
    "warn",
    "ORDER_NOT_GIVEN",
    "order_or_default",
    "MAX_TAPS",
    "WindowTooLongError",
    "check_window_cells",
    "CutoffAboveNyquistError",
    "check_cutoff_below_nyquist",
    "check_design_below_nyquist",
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


def check_design_below_nyquist(d, ts: float) -> float | None:
    """Refuse a continuous design ``d`` whose cutoff ``d.cutoff`` (rad/s) is above the Nyquist
    frequency ``pi / ts``: no realisation on this sampling grid (FIR, IIR with or without
    prewarping, state-variable, recursive) reproduces it.  Every realisation calls it before
    computing anything.

    Parameters
    ----------
    d : Differentiator
        The design (any object with a ``cutoff`` property in rad/s).
    ts : float
        The sampling period in seconds (> 0).

    Returns
    -------
    float or None
        The design's cutoff, or None if it has none (e.g. ``sum_m L_m(theta) = 0`` for a
        custom Laguerre theta): such a design is not refused here.

    Raises
    ------
    CutoffAboveNyquistError
        If ``d.cutoff > pi / ts``; the message names the cutoff, the design and ``pi/ts``.

    Examples
    --------
    >>> import orthodiff as od
    >>> round(check_design_below_nyquist(od.Laguerre(alpha=3, N=1, T=1e-3), 1e-3), 2)
    1222.84
    >>> check_design_below_nyquist(od.Laguerre(alpha=3, N=1, T=1e-4), 1e-3)
    Traceback (most recent call last):
    ...
    orthodiff._validation.CutoffAboveNyquistError: the design's cutoff 12228.4 rad/s ...
    """
    try:
        wc = float(d.cutoff)
    except (ValueError, OverflowError, ZeroDivisionError):
        return None
    if wc > math.pi / ts:
        check_cutoff_below_nyquist(wc, ts, given=f"the design's cutoff {wc:.6g} rad/s ({d!r})")
    return wc


def as_float_array(name: str, value) -> np.ndarray:
    """``np.asarray(value, dtype=float64)``, or a ``ValueError`` naming ``name``."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be an array of real numbers ({exc})") from None
    return arr


# ---------------------------------------------------------------------- signals and samples
#
# One rule for every signal orthodiff filters (batch ``apply`` and every stream's ``step`` and
# ``process``): a sample is a real number.  Python int and float, numpy integer and floating
# scalars, and arrays of those dtypes are accepted; bool, str, bytes, None, complex, datetime,
# timedelta, object and masked arrays are a ``TypeError`` naming the value (or dtype) and the
# rule.  Batch ``apply`` of the linear float realisations also takes complex arrays (it filters
# the real and the imaginary part).  Non-finite samples follow the caller's ``nan_policy``:
# under ``"raise"`` a ``ValueError`` names the sample number, counted from the start of the
# stream (or its last ``reset``), and the value.

_REAL_RULE = ("a sample must be a real number (int, float or a numpy integer/floating scalar; "
              "not bool, str, bytes, None or complex)")
_NAN_HINT = "clean the data or create the stream with nan_policy='propagate'"


class SampleTypeError(TypeError, ValueError):
    """A signal or sample that is not a real number (str, bool, None, complex, datetime64,
    object or masked input): a ``TypeError``.

    It is also a ``ValueError`` because earlier versions raised ``ValueError`` for such input;
    code that catches either keeps working.

    Examples
    --------
    >>> import orthodiff as od
    >>> f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
    >>> try:
    ...     f.stream().step("1.0")
    ... except TypeError as exc:
    ...     print(type(exc).__name__, isinstance(exc, ValueError))
    SampleTypeError True
    """


def _dtype_advice(dtype: np.dtype, name: str = "y") -> str:
    """What to do with a signal ``name`` of this refused dtype (the hint names the input)."""
    v = name if name.isidentifier() else "y"  # "Y[3]" or "y[:, 0]" is no variable name
    kind = dtype.kind
    if kind == "b":
        return f"booleans are not samples: pass {v}.astype(float) if 0/1 values are meant"
    if kind == "M":
        return ("datetime64 values are time stamps, not samples: pass the measured values "
                "(and their spacing as ts)")
    if kind == "m":
        return f"convert durations to seconds first, e.g. {v} / np.timedelta64(1, 's')"
    if kind in "US":
        return f"parse the text first, e.g. np.asarray({v}, dtype=float)"
    if kind == "O":
        return (f"convert with np.asarray({v}, dtype=float) (pandas: "
                ".to_numpy(dtype=float, na_value=np.nan))")
    if kind == "c":
        return f"filter {v}.real and {v}.imag separately"
    return "pass an array of real numbers"


def _masked_error(name: str, value) -> SampleTypeError:
    n = int(np.ma.count_masked(value))
    return SampleTypeError(
        f"{name} is a numpy masked array ({n} masked samples): masks are not read; pass "
        f"{name}.filled(np.nan) with nan_policy='propagate' to treat masked samples as "
        f"missing, or {name}.filled(value) to replace them"
    )


def signal_dtype(name: str, dtype, *, complex_ok: bool = False) -> np.dtype:
    """Check the dtype of a signal: real (integer or floating), or complex if ``complex_ok``.

    Parameters
    ----------
    name : str
        The signal's name, for the message.
    dtype : numpy dtype
        The dtype of the array the caller built.
    complex_ok : bool
        Accept complex dtypes (the linear float realisations filter both parts).

    Returns
    -------
    numpy.dtype

    Raises
    ------
    TypeError
        For bool, datetime64, timedelta64, str, bytes, object, structured dtypes (and complex
        unless ``complex_ok``), naming the dtype and what to pass instead.

    Examples
    --------
    >>> import numpy as np
    >>> signal_dtype("y", np.float32)
    dtype('float32')
    >>> signal_dtype("y", np.dtype("datetime64[s]"))
    Traceback (most recent call last):
    ...
    orthodiff._validation.SampleTypeError: y has dtype datetime64[s]; a signal must hold real
    numbers ...: datetime64 values are time stamps, not samples: pass the measured values (and
    their spacing as ts)
    """
    dtype = np.dtype(dtype)
    if dtype.kind in "iuf" or (complex_ok and dtype.kind == "c"):
        return dtype
    rule = ("real or complex numbers (integer, floating or complex dtypes)" if complex_ok
            else "real numbers (integer or floating dtypes)")
    raise SampleTypeError(
        f"{name} has dtype {dtype}; a signal must hold {rule}: {_dtype_advice(dtype, name)}")


def as_signal(name: str, value, *, complex_ok: bool = False) -> np.ndarray:
    """``value`` as a numpy array of a real (or, with ``complex_ok``, complex) dtype, without
    converting it: the batch half of the sample rule (see :func:`check_sample`).

    Parameters
    ----------
    name : str
        The signal's name, for the message.
    value : array_like
        The signal (numpy array, list, pandas or xarray object ...).
    complex_ok : bool
        Accept complex input.

    Returns
    -------
    ndarray
        ``np.asarray(value)`` (a view where numpy allows it).

    Raises
    ------
    TypeError
        For a masked array (the message suggests ``.filled(np.nan)`` and
        ``nan_policy='propagate'``) and for every dtype :func:`signal_dtype` refuses, e.g. a
        list of strings or of ``None``.
    ValueError
        For a ragged nested sequence.

    Examples
    --------
    >>> as_signal("y", [1, 2, 3]).dtype
    dtype('int64')
    >>> as_signal("y", ["1.0", "2.0"])
    Traceback (most recent call last):
    ...
    orthodiff._validation.SampleTypeError: y has dtype <U3; a signal must hold real numbers ...:
    parse the text first, ...
    """
    if isinstance(value, np.ma.MaskedArray):
        raise _masked_error(name, value)
    if isinstance(value, (str, bytes)):
        raise SampleTypeError(f"{name}={value!r} is text; {_REAL_RULE}: "
                        f"{_dtype_advice(np.dtype('U'), name)}")
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a rectangular array of numbers ({exc})") from None
    signal_dtype(name, arr.dtype, complex_ok=complex_ok)
    return arr


def check_sample(x, index: int, *, nan_policy: str = "raise", hint: str = _NAN_HINT,
                 keep_int: bool = False):
    """One stream sample under the sample rule: a real number, finite unless ``nan_policy``
    is ``"propagate"``.

    Parameters
    ----------
    x : object
        The sample handed to ``step``.
    index : int
        Its number in the stream, counted from 0 at the stream's start (or last ``reset``).
    nan_policy : {"raise", "propagate"}
        ``"raise"``: NaN or inf is a ``ValueError``; ``"propagate"``: returned as is.
    hint : str
        What to do about a non-finite sample (ends the message).
    keep_int : bool
        Return integers as Python ``int`` (exact, for integer realisations).

    Returns
    -------
    float or int

    Raises
    ------
    TypeError
        If ``x`` is not a real number (bool, str, bytes, None, complex, a list, an array of
        more than one element ...): the message names the value, its type and the rule.
    ValueError
        If ``x`` is NaN or inf under ``nan_policy="raise"`` (naming the sample number and the
        value), or an integer too large for a float.

    Examples
    --------
    >>> check_sample(3, 0), check_sample(2.5, 1)
    (3.0, 2.5)
    >>> check_sample("1.0", 7)
    Traceback (most recent call last):
    ...
    orthodiff._validation.SampleTypeError: sample 7 of the stream is '1.0' (str); a sample must
    be a real number (int, float or a numpy integer/floating scalar; not bool, str, bytes, None
    or complex): convert it with float(...) first
    >>> check_sample(float("nan"), 12)
    Traceback (most recent call last):
    ...
    ValueError: sample 12 of the stream is nan; clean the data or create the stream with
    nan_policy='propagate'
    """
    t = type(x)
    if t is float or t is np.float64 or (t is int and not keep_int):  # the fast path
        try:
            v = float(x)
        except OverflowError:
            v = None  # reported below
        if v is not None and (nan_policy != "raise" or v - v == 0.0):
            return v
    if isinstance(x, np.ndarray) and x.ndim == 0 and not isinstance(x, np.ma.MaskedArray) \
            and x.dtype.kind in "iuf":
        x = x[()]
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, numbers.Real):
        if isinstance(x, (bool, np.bool_)):
            advice = "booleans are not samples: pass float(x) if 0/1 is meant"
        elif isinstance(x, (str, bytes)):
            advice = "convert it with float(...) first"
        elif isinstance(x, numbers.Complex) and not isinstance(x, (bool, np.bool_)):
            advice = "streams take real samples: run one stream on x.real and one on x.imag"
        elif isinstance(x, np.ma.MaskedArray) or x is np.ma.masked:
            advice = "pass np.nan for a missing sample (with nan_policy='propagate')"
        elif isinstance(x, (list, tuple, np.ndarray)):
            advice = "pass one number to step(), or the whole chunk to process()"
        elif x is None or type(x).__name__ == "NAType":  # None, pandas.NA
            advice = "pass np.nan for a missing sample (with nan_policy='propagate')"
        else:
            advice = "pass a float"
        raise SampleTypeError(f"sample {index} of the stream is {x!r} ({type(x).__name__}); "
                        f"{_REAL_RULE}: {advice}")
    if keep_int and isinstance(x, numbers.Integral):
        return int(x)
    try:
        v = float(x)
    except OverflowError:
        raise ValueError(f"sample {index} of the stream is an integer of {len(str(abs(x)))} "
                         f"digits, too large for a float (largest "
                         f"{np.finfo(np.float64).max:.6g})") from None
    if nan_policy == "raise" and not math.isfinite(v):
        raise ValueError(f"sample {index} of the stream is {v!r}; {hint}")
    return v


def check_chunk(chunk, start: int, *, nan_policy: str = "raise", hint: str = _NAN_HINT,
                keep_int: bool = False) -> np.ndarray:
    """A chunk of stream samples under the sample rule (see :func:`check_sample`): a 1-D array
    of real numbers, finite unless ``nan_policy`` is ``"propagate"``.

    Parameters
    ----------
    chunk : array_like
        The samples handed to ``process``.
    start : int
        The stream number of ``chunk[0]`` (samples consumed since the start or last reset).
    nan_policy : {"raise", "propagate"}
        As for :func:`check_sample`.
    hint : str
        What to do about a non-finite sample.
    keep_int : bool
        Return integer input unconverted (else float64).

    Returns
    -------
    ndarray
        1-D, float64 (or the integer dtype with ``keep_int``).

    Raises
    ------
    TypeError
        For a masked array or a dtype that is not real (strings, None, bool, complex,
        datetime64, object ...), naming the dtype.
    ValueError
        For a chunk that is not 1-D, or a non-finite sample under ``nan_policy="raise"``
        (naming its stream number, its index in the chunk and its value).

    Examples
    --------
    >>> check_chunk([1, 2, 3], 0)
    array([1., 2., 3.])
    >>> check_chunk([1.0, float("inf")], 40)
    Traceback (most recent call last):
    ...
    ValueError: sample 41 of the stream (chunk[1]) is inf; clean the data or create the stream
    with nan_policy='propagate'
    """
    x = as_signal("chunk", chunk)
    if x.ndim == 0:
        raise ValueError("chunk must be 1-D; use step() for a single sample")
    if x.ndim > 1:
        raise ValueError(f"chunk must be 1-D, got shape {x.shape}")
    if not (keep_int and x.dtype.kind in "iu"):
        x = np.asarray(x, dtype=np.float64)
        if nan_policy == "raise":
            bad = ~np.isfinite(x)
            if bad.any():
                i = int(np.argmax(bad))
                raise ValueError(f"sample {start + i} of the stream (chunk[{i}]) is "
                                 f"{float(x[i])!r}; {hint}")
    return x


def overflow_error(peak: float, gain: float, dtype=np.float64, what: str = "y") -> ValueError:
    """The error for finite input whose filter outputs overflow ``dtype``.

    Returned, not raised, so that the caller's ``raise`` shows in the traceback.

    Parameters
    ----------
    peak : float
        ``max |y|`` over the finite samples.
    gain : float
        The filter's worst-case amplification (the l1 norm of its impulse response).
    dtype : numpy dtype
        The output dtype (float64, or float32 for float32 input).
    what : str
        The input's name.

    Returns
    -------
    ValueError
        Naming the magnitude, the gain and the limit ``finfo(dtype).max / gain``.

    Examples
    --------
    >>> print(overflow_error(1e308, 20.0))
    y has samples up to 1e+308 in magnitude and the filter outputs overflow float64: the filter
    amplifies by up to 20 (the l1 norm of its impulse response), so |y| below 8.99e+306 keeps
    every output finite; rescale y (e.g. change its units)
    """
    dt = np.dtype(dtype)
    limit = float(np.finfo(dt).max) / gain if gain > 0 else math.inf
    extra = "" if dt == np.float64 else f" (or pass {what}.astype(np.float64))"
    return ValueError(
        f"{what} has samples up to {peak:.6g} in magnitude and the filter outputs overflow "
        f"{dt}: the filter amplifies by up to {gain:.6g} (the l1 norm of its impulse "
        f"response), so |{what}| below {limit:.3g} keeps every output finite; rescale {what} "
        f"(e.g. change its units){extra}"
    )
