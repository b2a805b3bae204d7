"""Reading and writing sampled signals (CSV with a header, or NPY), as used by the CLI.

Examples
--------
>>> import io, numpy as np
>>> from orthodiff.io import write_csv
>>> buf = io.StringIO()
>>> write_csv(buf, ["t", "y"], [np.array([0.0, 0.001]), np.array([1.0, 2.5])])
>>> buf.getvalue().splitlines()
['t,y', '0.0,1.0', '0.001,2.5']
"""

from __future__ import annotations

import csv
import os
from dataclasses import dataclass

import numpy as np

from ._validation import check_positive

__all__ = ["Table", "read_table", "select_signal", "write_csv", "UNIFORM_RTOL"]

#: a time column counts as uniformly sampled when every step is within this fraction of the
#: mean step (0.1 % of a sample: room for timestamps printed with few digits)
UNIFORM_RTOL = 1e-3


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


def read_table(path: str) -> Table:
    """Read a CSV file (first line a header if it is not numeric) or a ``.npy`` array.

    Blank lines of a CSV are skipped; every other line must have as many numeric fields as
    the header.  An NPY file holds a 1-d or 2-d real array (a 1-d array is one column).

    Parameters
    ----------
    path : str
        File name; ``.npy`` (any case) is read with :func:`numpy.load`, anything else as CSV.

    Returns
    -------
    Table

    Raises
    ------
    ValueError
        If the file does not exist, is empty, has a ragged or non-numeric row, or holds an
        array that is not 1-d or 2-d real.

    Examples
    --------
    >>> import os, tempfile, numpy as np
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = os.path.join(tmp, "signal.csv")
    ...     write_csv(path, ["t", "y"], [np.arange(3) * 1e-3, np.array([1.0, 2.0, 4.0])])
    ...     tab = read_table(path)
    >>> tab.names, tab.data.shape
    (('t', 'y'), (3, 2))
    """
    if not os.path.exists(path):
        raise ValueError(f"input file {path!r} does not exist")
    if path.lower().endswith(".npy"):
        try:
            arr = np.load(path, allow_pickle=False)
        except Exception as exc:  # corrupt file
            raise ValueError(f"cannot read {path!r} as NPY: {exc}") from None
        if arr.ndim == 1:
            arr = arr[:, None]
        if arr.ndim != 2:
            raise ValueError(f"{path!r} holds a {arr.ndim}-d array; expected 1-d or 2-d")
        try:
            arr = arr.astype(np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"{path!r} does not hold real numbers") from None
        return Table(tuple(str(i) for i in range(arr.shape[1])), arr, path)
    with open(path, newline="") as fh:
        rows = [r for r in csv.reader(fh) if r and any(c.strip() for c in r)]
    if not rows:
        raise ValueError(f"{path!r} is empty")

    def numeric(row):
        try:
            [float(c) for c in row]
            return True
        except ValueError:
            return False

    if numeric(rows[0]):
        names = tuple(str(i) for i in range(len(rows[0])))
        body = rows
    else:
        names = tuple(c.strip() for c in rows[0])
        body = rows[1:]
    if not body:
        raise ValueError(f"{path!r} has a header but no data rows")
    data = np.empty((len(body), len(names)))
    for i, r in enumerate(body):
        if len(r) != len(names):
            raise ValueError(
                f"{path!r} line {i + 1 + (len(rows) - len(body))} has {len(r)} fields, "
                f"expected {len(names)}"
            )
        try:
            data[i] = [float(c) for c in r]
        except ValueError:
            raise ValueError(
                f"{path!r} line {i + 1 + (len(rows) - len(body))} is not numeric: {r}"
            ) from None
    return Table(names, data, path)


def sampling_period(t: np.ndarray, rtol: float = UNIFORM_RTOL) -> float:
    """The step of a uniformly sampled, increasing time column, or a ValueError.

    Parameters
    ----------
    t : array_like of float
        Sample times in seconds (at least two, finite, increasing).
    rtol : float
        Largest accepted deviation of a step from the mean step, as a fraction of it.

    Returns
    -------
    float
        The mean step ``(t[-1] - t[0]) / (len(t) - 1)`` in seconds.

    Raises
    ------
    ValueError
        If ``t`` has fewer than two samples, is not finite, does not increase, or a step
        differs from the mean by more than ``rtol``.

    Examples
    --------
    >>> sampling_period([0.0, 0.001, 0.002])
    0.001
    """
    t = np.asarray(t, dtype=float)
    if t.size < 2:
        raise ValueError("the time column needs at least two samples")
    if not np.all(np.isfinite(t)):
        raise ValueError("the time column contains NaN or inf")
    dt = np.diff(t)
    ts = float((t[-1] - t[0]) / (t.size - 1))
    if not ts > 0:
        raise ValueError("the time column must increase")
    worst = int(np.argmax(np.abs(dt - ts)))
    if abs(dt[worst] - ts) > rtol * ts:
        raise ValueError(
            f"the time column is not uniformly sampled: step {dt[worst]!r} at row {worst + 1} "
            f"differs from the mean step {ts!r} by more than {rtol:g} of a step; resample first"
        )
    return ts


def select_signal(table: Table, column: str | None, time_column: str | None, ts: float | None):
    """``(t, y, ts, column)`` from a table and the user's column choices (CLI semantics).

    The time base is, in this order: ``time_column``, ``ts``, or a column named ``t`` or
    ``time``.  The signal is ``column``, else a column named ``y``, else the only column
    left besides the time column.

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

    Returns
    -------
    t : numpy.ndarray
        Sample times in seconds (``k ts`` if the table has no time column).
    y : numpy.ndarray
        The signal.
    ts : float
        The sampling period in seconds.
    column : str
        The name of the signal column used.

    Raises
    ------
    ValueError
        If both ``time_column`` and ``ts`` are given, the time base or the signal column
        cannot be found, or the time column is not uniformly sampled.

    Examples
    --------
    >>> import numpy as np
    >>> tab = Table(("time", "y", "u"), np.array([[0.0, 1.0, 5.0], [0.01, 2.0, 6.0]]), "<memory>")
    >>> t, y, ts, column = select_signal(tab, None, None, None)
    >>> ts, column, [float(v) for v in y]
    (0.01, 'y', [1.0, 2.0])
    """
    if time_column is not None and ts is not None:
        raise ValueError("give either a time column or ts, not both")
    if time_column is not None:
        t = table.column(time_column)
        ts_found = sampling_period(t)
    elif ts is not None:
        ts = check_positive("ts", ts)
        ts_found = ts
        t = None
    elif "t" in table.names or "time" in table.names:
        time_column = "t" if "t" in table.names else "time"
        t = table.column(time_column)
        ts_found = sampling_period(t)
    else:
        raise ValueError(
            f"{table.path!r} has no time column named 't' or 'time': give --time-column or --ts"
        )
    if column is None:
        rest = [n for n in table.names if n != time_column]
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


def write_csv(path, header: list[str], columns: list[np.ndarray], *, overwrite=False) -> None:
    """Write columns as CSV with a header; refuses to replace an existing file unless
    ``overwrite``.

    Values are written with ``repr(float(v))``, so :func:`read_table` reads them back
    exactly.

    Parameters
    ----------
    path : str or file-like
        File name, or an open text file (anything with ``write``; then ``overwrite`` is
        not used).
    header : list of str
        Column names (the first line).
    columns : list of array_like
        The columns, of equal length (rows stop at the shortest).
    overwrite : bool
        Replace an existing file.

    Raises
    ------
    ValueError
        If ``path`` exists and ``overwrite`` is false.

    Examples
    --------
    >>> import io, numpy as np
    >>> buf = io.StringIO()
    >>> write_csv(buf, ["t", "y"], [np.array([0.0, 0.001]), np.array([1.0, 2.5])])
    >>> buf.getvalue().splitlines()
    ['t,y', '0.0,1.0', '0.001,2.5']
    """
    if hasattr(path, "write"):
        fh = path
        _write_rows(fh, header, columns)
        return
    try:
        fh = open(path, "w" if overwrite else "x", newline="")
    except FileExistsError:
        raise ValueError(f"{path!r} exists; choose another output or pass --force") from None
    with fh:
        _write_rows(fh, header, columns)


def _write_rows(fh, header, columns):
    w = csv.writer(fh)
    w.writerow(header)
    for row in zip(*columns):
        w.writerow([repr(float(v)) for v in row])
