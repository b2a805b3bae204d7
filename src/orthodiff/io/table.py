"""The table a reader returns, the choice of signal and time base from it, and the sampling
period of a time column.

Examples
--------
>>> import numpy as np
>>> tab = Table(("t", "y"), np.array([[0.0, 1.0], [0.001, 2.0]]), "<memory>")
>>> t, y, ts, column = select_signal(tab, None, None, None)
>>> ts, column
(0.001, 'y')
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validation import check_positive

__all__ = ["UNIFORM_RTOL", "MissingValueError", "NotUniformError", "PeriodCheck", "Table",
           "resolve_columns", "sampling_period", "select_signal", "time_resolution"]

#: a time column counts as uniformly sampled when no time stamp is further than this fraction
#: of a step from the least-squares grid ``t0 + k ts`` (or than the printed resolution of the
#: time stamps, whichever is larger: loggers round their clocks)
UNIFORM_RTOL = 1e-3
_BLOCK = 1 << 16


class NotUniformError(ValueError):
    """A valid time column (finite, strictly increasing) that is not uniformly sampled.

    Raised by :func:`sampling_period`; a caller that can use the time stamps themselves
    (``orthodiff differentiate``, :meth:`Differentiator.estimate`) catches it, every other
    caller sees a ``ValueError`` whose message names the sample and suggests ``ts``.

    Parameters
    ----------
    message : str
        The message.
    sample : int
        The time stamp furthest from the least-squares grid (counted from 0).
    distance : float
        Its distance from the grid in seconds.
    largest_step : float
        The largest step of the column in seconds.

    Examples
    --------
    >>> try:
    ...     sampling_period([0.0, 1.0, 3.0, 4.0])
    ... except NotUniformError as exc:
    ...     exc.largest_step
    2.0
    """

    def __init__(self, message: str, sample: int, distance: float, largest_step: float):
        super().__init__(message)
        self.sample, self.distance, self.largest_step = sample, distance, largest_step


class MissingValueError(ValueError):
    """A blank field (a missing value) where a number was expected.

    The attributes (the parameters) let a caller word its own advice.

    Parameters
    ----------
    path : str
        The file.
    line : int
        The 1-based line of the file (header and comments counted); for Parquet the row.
    column : str or None
        The column's name; None for a blank line (every field missing).
    where : {"line", "row"}
        What ``line`` counts.

    Examples
    --------
    >>> err = MissingValueError("s.csv", 7, "y")
    >>> err.line, str(err).split(":")[0]
    (7, "'s.csv' line 7")
    """

    def __init__(self, path: str, line: int, column: str | None, where: str = "line"):
        self.path, self.line, self.column, self.where = path, line, column, where
        super().__init__(f"{self.what}; fill it in, or read blank fields as NaN with "
                         "missing='nan'")

    @property
    def what(self) -> str:
        """The finding without the advice, e.g. ``"'s.csv' line 7 is blank (a missing
        sample)"``."""
        if self.column is None:
            return f"{self.path!r} {self.where} {self.line} is blank (a missing sample)"
        return (f"{self.path!r} {self.where} {self.line}: the field of column "
                f"{self.column!r} is blank (a missing value)")


@dataclass(frozen=True)
class Table:
    """A table of float columns read by :func:`read_table`.

    Attributes
    ----------
    names : tuple of str
        Column names: the CSV header, or ``"0"``, ``"1"``, ... for a headerless CSV or an
        NPY array.
    data : numpy.ndarray
        ``(n_rows, n_cols)`` float64 values.
    path : str
        The file the table came from (used in error messages).

    Examples
    --------
    >>> import numpy as np
    >>> tab = Table(("t", "y"), np.array([[0.0, 1.0], [0.001, 2.0]]), "<memory>")
    >>> [float(v) for v in tab.column("y")]
    [1.0, 2.0]
    """

    names: tuple[str, ...]
    data: np.ndarray  # (n_rows, n_cols) float64
    path: str

    def column(self, key: str) -> np.ndarray:
        """The column named ``key``, or at the integer position ``key`` (a string such as
        ``"0"`` or ``"-1"``) if no column has that name.

        Parameters
        ----------
        key : str
            Column name or position.

        Returns
        -------
        numpy.ndarray
            The column (a view of :attr:`data`).

        Raises
        ------
        ValueError
            If there is no such column.

        Examples
        --------
        >>> import numpy as np
        >>> tab = Table(("t", "y"), np.array([[0.0, 1.0], [0.001, 2.0]]), "<memory>")
        >>> [float(v) for v in tab.column("-1")]
        [1.0, 2.0]
        """
        if key in self.names:
            return self.data[:, self.names.index(key)]
        if key.lstrip("-").isdigit() and -len(self.names) <= int(key) < len(self.names):
            return self.data[:, int(key)]
        raise ValueError(f"column {key!r} is not in {self.path} (columns: {list(self.names)})")


def time_resolution(t) -> float:
    """The resolution the time stamps ``t`` were printed with: the largest ``10**-d``
    (``d = 0 .. 12``) of which every value is a whole multiple, to float rounding; 0.0 if
    there is none (the stamps carry full float precision).

    Parameters
    ----------
    t : array_like of float
        Finite time stamps.

    Returns
    -------
    float

    Examples
    --------
    >>> time_resolution([0.0, 0.000333, 0.000667, 0.001])   # a 3 kHz log in microseconds
    1e-06
    >>> time_resolution([0.0, 1 / 3])
    0.0
    """
    t = np.asarray(t, dtype=float).ravel()
    if t.size == 0 or not np.all(np.isfinite(t)):
        return 0.0
    big = max(abs(float(t.min())), abs(float(t.max())))
    probe = t[:: max(1, t.size // 1000)]
    for d in range(13):
        q = 10.0**d
        # a value printed with d decimals is an integer n / 10**d, stored to within an ulp
        tol = 1e-6 + 8 * np.finfo(float).eps * big * q
        if tol > 1e-2:
            break
        if np.max(np.abs(probe * q - np.rint(probe * q))) <= tol and all(
                np.max(np.abs(x - np.rint(x))) <= tol
                for x in (t[i:i + _BLOCK] * q for i in range(0, t.size, _BLOCK))):
            return 10.0**-d
    return 0.0


def sampling_period(t, rtol: float = UNIFORM_RTOL, resolution: float | None = None) -> float:
    """The step of a uniformly sampled, increasing time column, or a ValueError.

    The step is fitted by least squares (``t_k ~ t0 + k ts``).  The column counts as
    uniform when no time stamp is further from that grid than ``rtol`` of a step or than the
    printed ``resolution`` of the stamps (a 3 kHz logger writing microseconds has steps of
    333 and 334 us), whichever is larger; a resolution of half a step or more cannot tell
    a skipped sample and is not used.

    Parameters
    ----------
    t : array_like of float
        Sample times in seconds (at least two, finite, strictly increasing).
    rtol : float
        Largest accepted distance of a time stamp from the fitted grid, as a fraction of ts.
    resolution : float, optional
        The resolution (s) the stamps were printed with; default :func:`time_resolution`.

    Returns
    -------
    float
        The least-squares step in seconds.

    Raises
    ------
    ValueError
        If ``t`` has fewer than two samples, is not finite, or does not increase.
    NotUniformError
        (a ``ValueError``) If a time stamp is too far from the fitted grid (the message gives
        the sample, the distance and the tolerance).

    Examples
    --------
    >>> round(sampling_period([0.0, 0.001, 0.002]), 12)
    0.001
    >>> t = [round(k / 3000, 6) for k in range(100)]          # steps of 333 and 334 us
    >>> round(sampling_period(t) * 1e6, 3)
    333.333
    """
    t = np.asarray(t, dtype=float).ravel()
    if resolution is None and t.size >= 2 and np.all(np.isfinite(t)):
        resolution = time_resolution(t)  # (in one piece: the early exits of the whole column)
    check = PeriodCheck(rtol, resolution=resolution)
    check.add(t)
    check.add_residual(t)
    return check.result()


class PeriodCheck:
    """:func:`sampling_period` of a time column that arrives in pieces (a file read in
    chunks): two passes, each fed the column's pieces in order, reach the verdict, the
    message and the step of :func:`sampling_period` on the whole column, to the bit (the
    sums run over the same blocks of 65,536 stamps, whatever the pieces).

    Feed every piece to :meth:`add` (the first pass: finiteness, increase, the
    least-squares sums, the printed resolution), then every piece again to
    :meth:`add_residual` (the second pass: the distance from the fitted grid), then call
    :meth:`result`.  Memory: a block of stamps, whatever the length of the column.

    Parameters
    ----------
    rtol : float
        As :func:`sampling_period`.
    resolution : float, optional
        As :func:`sampling_period`; by default found from the stamps as
        :func:`time_resolution` finds it.

    Attributes
    ----------
    samples : int
        Stamps fed to the first pass.
    largest_step : float
        The largest step (once the second pass has begun).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(200_000) * 1e-4
    >>> check = PeriodCheck()
    >>> for a in range(0, t.size, 70_000):
    ...     check.add(t[a:a + 70_000])
    >>> for a in range(0, t.size, 30_000):
    ...     check.add_residual(t[a:a + 30_000])
    >>> check.result() == sampling_period(t)
    True
    """

    def __init__(self, rtol: float = UNIFORM_RTOL, *, resolution: float | None = None):
        self.rtol = rtol
        self._resolution = None if resolution is None else float(resolution)
        self.samples = 0
        self.largest_step, self._big_at = 0.0, 1
        self._t0 = self._last = None
        self._bad = None  # the first non-finite stamp: (index, value)
        self._down = None  # the first decrease: (k, t[k], t[k + 1])
        self._s1 = self._sk = 0.0
        self._done = 0  # stamps summed in whole blocks (first pass)
        self._pend = np.empty(0)  # stamps waiting to fill a block (first pass)
        self._lo = self._hi = None
        self._dev = np.zeros(13)  # max |t 10**d - rint(t 10**d)| for d = 0..12
        # the d whose deviation may still be accepted (none to track with a resolution given)
        self._live = list(range(13)) if self._resolution is None else []
        self._fit = None  # (ts, c, ts * arange(block))
        self._pos = 0  # stamps of the second pass done
        self._pend2 = np.empty(0)
        self._worst, self._off, self._worst_t = 0, -1.0, math.nan

    @staticmethod
    def _blocks(pend: np.ndarray, t: np.ndarray, run, final: bool) -> np.ndarray:
        """Run ``run(block)`` on the whole blocks of ``pend`` + ``t`` (and on the rest if
        ``final``); the stamps left over."""
        a = 0
        if pend.size:
            a = min(t.size, _BLOCK - pend.size)
            pend = np.concatenate([pend, t[:a]])
            if pend.size < _BLOCK and not final:
                return pend
            run(pend)
            pend = np.empty(0)
        while t.size - a >= _BLOCK or (final and t.size > a):
            run(t[a:a + _BLOCK])
            a += _BLOCK
        return t[a:].copy() if a < t.size else np.empty(0)

    # -------------------------------------------------------------- first pass
    def add(self, t) -> None:
        """Feed the next piece of the column to the first pass.

        Parameters
        ----------
        t : array_like of float
            The next stamps, in order.

        Examples
        --------
        >>> check = PeriodCheck()
        >>> check.add([0.0, 0.5]); check.add([1.0])
        >>> check.samples
        3
        """
        if self._fit is not None:
            raise ValueError("add() after add_residual(): the first pass is over")
        t = np.asarray(t, dtype=float).ravel()
        if t.size == 0:
            return
        if self._t0 is None:
            self._t0 = float(t[0])
        self._pend = self._blocks(self._pend, t, self._block, final=False)
        self.samples += t.size

    def _block(self, b: np.ndarray) -> None:
        i = self._done
        self._done += b.size
        if self._bad is not None:
            return
        bad = ~np.isfinite(b)
        if bad.any():
            k = int(np.argmax(bad))
            self._bad = (i + k, float(b[k]))
            return
        prev = b if self._last is None else np.concatenate([[self._last], b])
        base = i - (0 if self._last is None else 1)  # the index of prev[0]
        self._last = float(b[-1])
        steps = np.diff(prev)
        if steps.size:
            if self._down is None and steps.min() <= 0:
                k = base + int(np.flatnonzero(steps <= 0)[0])
                self._down = (k, float(prev[k - base]), float(prev[k - base + 1]))
            j = int(np.argmax(steps))
            if steps[j] > self.largest_step:
                self.largest_step, self._big_at = float(steps[j]), base + j + 1
        lo, hi = float(b.min()), float(b.max())
        self._lo = lo if self._lo is None else min(self._lo, lo)
        self._hi = hi if self._hi is None else max(self._hi, hi)
        live = []
        for d in self._live:
            x = b * 10.0**d
            self._dev[d] = max(self._dev[d], float(np.max(np.abs(x - np.rint(x)))))
            if self._dev[d] <= 1e-2:  # (no resolution is accepted with a larger tolerance)
                live.append(d)
        self._live = live
        d = b - self._t0
        sb = float(d.sum())
        self._s1 += sb
        d *= np.arange(d.size, dtype=float)  # (not np.dot: BLAS per block costs more)
        self._sk += float(d.sum()) + i * sb  # sum of k (t_k - t0)

    def _first_pass_done(self) -> None:
        if self._fit is not None:
            return
        self._pend = self._blocks(self._pend, np.empty(0), self._block, final=True)
        n = self.samples
        if n < 2:
            raise ValueError(f"the time column needs at least two samples (it has {n})")
        if self._bad is not None:
            k, v = self._bad
            raise ValueError(f"the time column is not finite at sample {k} ({v}); every time "
                             "stamp must be a number")
        if self._down is not None:
            k, a, b = self._down
            raise ValueError(f"the time column must increase: sample {k + 1} ({b:.9g} s) does "
                             f"not come after sample {k} ({a:.9g} s)")
        kbar = (n - 1) / 2
        ts = (self._sk - kbar * self._s1) / (n * (n * n - 1) / 12)  # sum of (k - kbar)**2
        c = self._t0 + self._s1 / n - ts * kbar  # the grid: c + ts k
        self._fit = (ts, c, ts * np.arange(min(n, _BLOCK), dtype=float))

    # ------------------------------------------------------------- second pass
    def add_residual(self, t) -> None:
        """Feed the next piece of the column to the second pass (after the whole first).

        Parameters
        ----------
        t : array_like of float
            The next stamps, in order (the pieces need not be those of the first pass).

        Raises
        ------
        ValueError
            As :func:`sampling_period`, for a column that is too short, not finite or does
            not increase (found by the first pass).

        Examples
        --------
        >>> check = PeriodCheck()
        >>> check.add([0.0, 1.0, 3.0])
        >>> check.add_residual([0.0, 1.0, 3.0])
        >>> round(check.largest_step, 3)
        2.0
        """
        self._first_pass_done()
        t = np.asarray(t, dtype=float).ravel()
        if self._pos + self._pend2.size + t.size > self.samples:
            raise ValueError(f"add_residual() got more than the {self.samples} stamps of the "
                             "first pass")
        final = self._pos + self._pend2.size + t.size == self.samples
        self._pend2 = self._blocks(self._pend2, t, self._residual, final=final)

    def _residual(self, b: np.ndarray) -> None:
        ts, c, g = self._fit
        i = self._pos
        self._pos += b.size
        r = b - (c + ts * i)
        r -= g[:r.size]
        hi, lo = float(r.max()), float(r.min())
        if max(hi, -lo) > self._off:
            j = int(np.argmax(r)) if hi >= -lo else int(np.argmin(r))
            self._worst, self._off, self._worst_t = i + j, max(hi, -lo), float(b[j])

    def resolution(self) -> float:
        """:func:`time_resolution` of the column (after the first pass), or the resolution
        given.

        Returns
        -------
        float

        Examples
        --------
        >>> check = PeriodCheck()
        >>> check.add([0.0, 0.000333, 0.000667, 0.001])
        >>> check.resolution()
        1e-06
        """
        self._first_pass_done()
        if self._resolution is not None:
            return self._resolution
        big = max(abs(self._lo), abs(self._hi))
        for d in range(13):
            q = 10.0**d
            tol = 1e-6 + 8 * np.finfo(float).eps * big * q
            if tol > 1e-2:
                break
            if d in self._live and self._dev[d] <= tol:
                return 10.0**-d
        return 0.0

    def result(self) -> float:
        """The step of :func:`sampling_period` on the whole column, or its error.

        Returns
        -------
        float

        Raises
        ------
        ValueError
            As :func:`sampling_period` (:class:`NotUniformError` for a column that is not
            uniformly sampled).

        Examples
        --------
        >>> check = PeriodCheck()
        >>> check.add([0.0, 0.001, 0.002]); check.add_residual([0.0, 0.001, 0.002])
        >>> check.result()
        0.001
        """
        self._first_pass_done()
        if self._pos < self.samples:
            raise ValueError(f"the second pass saw {self._pos} of {self.samples} stamps; feed "
                             "the whole column to add_residual() first")
        n, t0 = self.samples, self._t0
        ts, c, g = self._fit
        off, worst, big_step, big_at = self._off, self._worst, self.largest_step, self._big_at
        rtol = self.rtol
        res = self.resolution()
        slack = 8 * np.finfo(float).eps * max(abs(t0), abs(self._last))
        tol = rtol * ts
        what = f"{rtol:g} of a step"
        if 0 < res < ts / 2 and res > tol:
            tol, what = res, f"the printed resolution {res:g} s"
        if off > tol + slack:
            coarse = ""
            if res >= ts / 2:
                coarse = (f" (the stamps are printed to {res:g} s, too coarse for a step of "
                          f"{ts:.6g} s)")
            raise NotUniformError(
                f"the time column is not uniformly sampled: sample {worst} "
                f"({self._worst_t:.9g} s) is {off:.3g} s off the least-squares grid t0 + k*ts "
                f"with ts = {ts:.6g} s, more than {what}{coarse}; the largest step is "
                f"{big_step:.6g} s, up to sample {big_at}; resample the signal, or give the "
                f"sampling period instead (ts=..., --ts on the command line)", worst, off,
                big_step)
        if not math.isfinite(ts) or ts <= 0:  # pragma: no cover - excluded by the checks above
            raise ValueError("the time column must increase")
        # The shortest decimal step whose grid is the fitted one to within the rounding of
        # the stamps (or 1 % of the largest residual) at the last sample: 2e-4, not the
        # least-squares 2.0000000000000006e-4 of a column written from k * 2e-4.
        room = max(0.01 * off, slack) / max(n - 1, 1)
        for digits in range(1, 18):
            short = float(f"{ts:.{digits}g}")
            if abs(short - ts) <= room:
                return short
        return ts


def _period_or_none(t, stamps: bool) -> float | None:
    """:func:`sampling_period` of ``t``; None instead of a :class:`NotUniformError` when
    ``stamps`` (any other refusal stands)."""
    try:
        return sampling_period(t)
    except NotUniformError:
        if not stamps:
            raise
        return None


def select_signal(table: Table, column: str | None, time_column: str | None, ts: float | None,
                  *, stamps: bool = False):
    """``(t, y, ts, column)`` from a table and the user's column choices (CLI semantics).

    The time base is, in this order: ``time_column``, ``ts``, or a column named ``t`` or
    ``time``.  The signal is ``column``, else a column named ``y``, else the only column
    left besides the time column.  A time column that is not uniformly sampled is an error,
    or with ``stamps=True`` returned as it is, with ``ts=None`` (the caller differentiates on
    the stamps); a time column that is not finite or does not increase is an error either way.

    Parameters
    ----------
    table : Table
        The table read by :func:`read_table`.
    column : str or None
        Name or position of the signal column.
    time_column : str or None
        Name or position of a time column (seconds, uniformly sampled).
    ts : float or None
        Sampling period in seconds (a positive float) when there is no time column.
    stamps : bool
        Accept a time column that is not uniformly sampled (returned with ``ts=None``).

    Returns
    -------
    t : numpy.ndarray
        Sample times in seconds (``k ts`` if the table has no time column).
    y : numpy.ndarray
        The signal.
    ts : float or None
        The sampling period in seconds; None for a time column that is not uniformly
        sampled (only with ``stamps=True``).
    column : str
        The name of the signal column used.

    Raises
    ------
    ValueError
        If both ``time_column`` and ``ts`` are given, the time base or the signal column
        cannot be found, the time column is not finite or does not increase, or (without
        ``stamps``) is not uniformly sampled (:class:`NotUniformError`).

    Examples
    --------
    >>> import numpy as np
    >>> tab = Table(("time", "y", "u"), np.array([[0.0, 1.0, 5.0], [0.01, 2.0, 6.0]]), "<memory>")
    >>> t, y, ts, column = select_signal(tab, None, None, None)
    >>> ts, column, [float(v) for v in y]
    (0.01, 'y', [1.0, 2.0])
    >>> tab = Table(("t", "y"), np.array([[0.0, 1.0], [0.01, 2.0], [0.03, 4.0]]), "<memory>")
    >>> select_signal(tab, None, None, None, stamps=True)[2] is None   # not uniform
    True
    """
    if time_column is not None and ts is not None:
        raise ValueError("give either a time column or ts, not both")
    if time_column is not None:
        t = table.column(time_column)
        ts_found = _period_or_none(t, stamps)
    elif ts is not None:
        ts = check_positive("ts", ts)
        ts_found = ts
        t = None
    elif "t" in table.names or "time" in table.names:
        time_column = "t" if "t" in table.names else "time"
        t = table.column(time_column)
        ts_found = _period_or_none(t, stamps)
    else:
        raise ValueError(
            f"{table.path!r} has no time column named 't' or 'time': give --time-column or --ts"
        )
    if column is None:
        tname = time_column
        if tname is not None and tname not in table.names:  # given by position
            tname = table.names[int(tname)]
        # a column without a name is pandas' unnamed index (DataFrame.to_csv())
        rest = [n for n in table.names if n != tname and n != ""]
        if "y" in rest:
            column = "y"
        elif len(rest) == 1:
            column = rest[0]
        else:
            raise ValueError(f"choose the signal with --column (columns: {list(rest)})")
    y = table.column(column)
    if t is None:
        t = np.arange(y.size) * ts_found
    return t, y, ts_found, column


def _index(names, key: str, path: str) -> int:
    if key in names:
        return names.index(key)
    if key.lstrip("-").isdigit() and -len(names) <= int(key) < len(names):
        return int(key) % len(names)
    raise ValueError(f"column {key!r} is not in {path} (columns: {list(names)})")


def resolve_columns(names, path: str, column: str | None, time_column: str | None,
                    ts: float | None):
    """The columns :func:`select_signal` would take, from the column names alone (for a
    file read in pieces): ``(time_index, signal_index, column)``.

    Parameters
    ----------
    names : sequence of str
        The column names of the table.
    path : str
        The file (for the messages).
    column, time_column, ts
        As :func:`select_signal`.

    Returns
    -------
    time_index : int or None
        The position of the time column; None when ``ts`` gives the grid.
    signal_index : int
        The position of the signal column.
    column : str
        The name of the signal column (as :func:`select_signal` returns it).

    Raises
    ------
    ValueError
        As :func:`select_signal`, for every rule that does not need the values.

    Examples
    --------
    >>> resolve_columns(("time", "u", "y"), "<memory>", None, None, None)
    (0, 2, 'y')
    >>> resolve_columns(("a", "b"), "<memory>", "-1", None, 1e-3)
    (None, 1, '-1')
    """
    names = tuple(names)
    if time_column is not None and ts is not None:
        raise ValueError("give either a time column or ts, not both")
    ti = None
    if time_column is not None:
        ti = _index(names, time_column, path)
    elif ts is not None:
        check_positive("ts", ts)
    elif "t" in names or "time" in names:
        time_column = "t" if "t" in names else "time"
        ti = names.index(time_column)
    else:
        raise ValueError(
            f"{path!r} has no time column named 't' or 'time': give --time-column or --ts")
    if column is None:
        tname = None if ti is None else names[ti]
        rest = [n for n in names if n != tname and n != ""]
        if "y" in rest:
            column = "y"
        elif len(rest) == 1:
            column = rest[0]
        else:
            raise ValueError(f"choose the signal with --column (columns: {list(rest)})")
    return ti, _index(names, column, path), column
