"""Writers: columns to CSV, NPY or Parquet, chosen by the file's extension, written to a
temporary file next to the target and renamed at the end (an error leaves no partial file,
an existing file is replaced only when asked).

Examples
--------
>>> import os, tempfile, numpy as np
>>> from orthodiff.io import read_table
>>> path = os.path.join(tempfile.mkdtemp(), "out.npy")
>>> write_table(path, ["t", "y"], [np.array([0.0, 0.001]), np.array([1.0, 2.5])])
>>> read_table(path).data.tolist()
[[0.0, 1.0], [0.001, 2.5]]
"""

from __future__ import annotations

import io as _stdio
import os
import tempfile

import numpy as np

from .._validation import check_choice

__all__ = ["OUTPUT_FORMATS", "AtomicFile", "OutputExistsError", "TableWriter", "output_format",
           "write_atomic", "write_csv", "write_rows", "write_table"]

#: The extensions :func:`write_table` understands and the format each one writes.
OUTPUT_FORMATS = {".csv": "csv", ".npy": "npy", ".parquet": "parquet"}
_ROWS = 1 << 16  # rows per chunk of the numpy CSV writer
_ARROW_ROWS = 1 << 19  # rows per block of the pyarrow CSV writer


class OutputExistsError(FileExistsError, ValueError):
    """The output file exists and replacing it was not asked for (``overwrite=False``).

    Both a :class:`FileExistsError` and a :class:`ValueError` (what :func:`write_csv`
    raised before).

    Examples
    --------
    >>> issubclass(OutputExistsError, ValueError), issubclass(OutputExistsError, OSError)
    (True, True)
    """


def output_format(path) -> str:
    """The format :func:`write_table` writes to ``path``: ``"csv"``, ``"npy"`` or
    ``"parquet"``, from its extension (any case).

    Parameters
    ----------
    path : str or os.PathLike
        The output file.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        For another extension (the message names it and the supported ones).

    Examples
    --------
    >>> output_format("result.PARQUET")
    'parquet'
    """
    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext not in OUTPUT_FORMATS:
        raise ValueError(f"cannot write {os.fspath(path)!r}: the extension {ext or '(none)'!r} "
                         f"is not one of {', '.join(OUTPUT_FORMATS)}")
    return OUTPUT_FORMATS[ext]


def write_atomic(path, write, *, overwrite: bool = False, binary: bool = False) -> None:
    """Call ``write(fh)`` on a temporary file in the directory of ``path``, then rename it
    to ``path``: an exception leaves no partial file and ``path`` unchanged.

    Parameters
    ----------
    path : str or os.PathLike
        The target file.
    write : callable
        Called with the open temporary file (text with ``"\\n"`` line endings, or binary).
    overwrite : bool
        Replace an existing ``path`` (else :class:`OutputExistsError`; the check and the
        rename are one step, so a file created meanwhile is not replaced either).
    binary : bool
        Open the temporary file in binary mode.

    Raises
    ------
    OutputExistsError
        If ``path`` exists and ``overwrite`` is false.
    ValueError
        If ``path`` is a directory or its directory does not exist.

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "note.txt")
    >>> write_atomic(path, lambda fh: fh.write("hello\\n"))
    >>> open(path).read(), sorted(os.listdir(os.path.dirname(path)))
    ('hello\\n', ['note.txt'])
    """
    f = AtomicFile(path, overwrite=overwrite, binary=binary)
    try:
        write(f.file)
    except BaseException:
        f.abort()
        raise
    f.commit()


class AtomicFile:
    """A new file written under a temporary name in its directory and renamed at
    :meth:`commit` (:func:`write_atomic` for a file written piece by piece): until then
    ``path`` is untouched, and :meth:`abort` (or an exception in a ``with`` block) removes
    the temporary file.

    Parameters
    ----------
    path : str or os.PathLike
        The target file.
    overwrite : bool
        Replace an existing ``path`` (else :class:`OutputExistsError`, at once and again at
        the rename).
    binary : bool
        Open the temporary file in binary mode (else text, ``"\\n"`` line endings).

    Attributes
    ----------
    file : file object
        The open temporary file.

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "log.txt")
    >>> with AtomicFile(path) as f:
    ...     _ = f.file.write("one\\n")
    ...     _ = f.file.write("two\\n")
    >>> open(path).read()
    'one\\ntwo\\n'
    """

    def __init__(self, path, *, overwrite: bool = False, binary: bool = False):
        path = os.fspath(path)
        if os.path.isdir(path):
            raise ValueError(f"{path!r} is a directory; give a file name")
        folder = os.path.dirname(os.path.abspath(path))
        if not os.path.isdir(folder):
            raise ValueError(f"cannot write {path!r}: the directory {folder!r} does not exist")
        if os.path.lexists(path) and not overwrite:
            raise OutputExistsError(f"{path!r} exists; choose another output or pass "
                                    "overwrite=True")
        self.path, self.overwrite = path, overwrite
        fd, self.tmp = tempfile.mkstemp(dir=folder, prefix="." + os.path.basename(path) + ".",
                                        suffix=".part")
        try:
            mask = os.umask(0)
            os.umask(mask)
            os.chmod(self.tmp, 0o666 & ~mask)
            self.file = (os.fdopen(fd, "w+b") if binary else
                         os.fdopen(fd, "w", encoding="utf-8", newline="\n"))
        except BaseException:
            os.close(fd)
            os.unlink(self.tmp)
            raise

    def commit(self) -> None:
        """Close the temporary file and rename it to ``path``."""
        path, tmp = self.path, self.tmp
        try:
            self.file.close()
            if self.overwrite:
                os.replace(tmp, path)
            else:
                try:
                    os.link(tmp, path)  # fails if path appeared meanwhile
                except FileExistsError:
                    raise OutputExistsError(f"{path!r} exists; choose another output or "
                                            "pass overwrite=True") from None
                except OSError:  # no hard links on this file system
                    if os.path.lexists(path):
                        raise OutputExistsError(f"{path!r} exists; choose another output or "
                                                "pass overwrite=True") from None
                    os.replace(tmp, path)
                else:
                    os.unlink(tmp)
        except BaseException:
            self.abort()
            raise

    def abort(self) -> None:
        """Close and remove the temporary file (``path`` is left as it was)."""
        try:
            self.file.close()
        finally:
            if os.path.lexists(self.tmp):
                os.unlink(self.tmp)

    def __enter__(self):
        return self

    def __exit__(self, kind, value, tb):
        if kind is None:
            self.commit()
        else:
            self.abort()
        return False


def _columns(header, columns) -> list[np.ndarray]:
    header = [str(h) for h in header]
    cols = [np.asarray(c, dtype=np.float64).ravel() for c in columns]
    if len(header) != len(cols):
        raise ValueError(f"{len(header)} names for {len(cols)} columns")
    if cols and any(c.size != cols[0].size for c in cols):
        raise ValueError(f"the columns differ in length: {[c.size for c in cols]}")
    return cols


def _arrow_table(names, cols):
    """A pyarrow Table viewing the float64 columns (``pa.array`` would import pandas)."""
    import pyarrow as pa

    cols = [np.ascontiguousarray(c, dtype=np.float64) for c in cols]
    arrays = [pa.Array.from_buffers(pa.float64(), c.size, [None, pa.py_buffer(c)])
              for c in cols]
    return pa.Table.from_arrays(arrays, names=list(names))


def _write_csv_binary(fh, header, cols, engine) -> None:
    """The CSV to the binary file ``fh``: a header line, then one line per row, ``\\n``."""
    import csv

    buf = _stdio.StringIO()
    csv.writer(buf, lineterminator="\n").writerow(header)
    fh.write(buf.getvalue().encode("utf-8"))
    _write_csv_rows(fh, cols, engine)


def _write_csv_rows(fh, cols, engine) -> None:
    """The rows of the columns ``cols`` to the binary file ``fh``, ``\\n`` line endings."""
    if not cols or cols[0].size == 0:
        return
    if engine == "auto":
        from .readers import have_pyarrow

        engine = "pyarrow" if have_pyarrow() else "numpy"
    if engine == "pyarrow":
        from collections import deque
        from concurrent.futures import ThreadPoolExecutor

        import pyarrow as pa
        import pyarrow.csv as pc

        tab = _arrow_table([f"c{i}" for i in range(len(cols))], cols)
        opts = pc.WriteOptions(include_header=False, quoting_style="none")

        def text(a):  # pyarrow formats without the GIL: blocks in parallel, written in order
            out = pa.BufferOutputStream()
            pc.write_csv(tab.slice(a, _ARROW_ROWS), out, opts)
            return out.getvalue()

        workers = max(1, min(4, os.cpu_count() or 1))
        with ThreadPoolExecutor(workers) as ex:
            pending = deque()
            for a in range(0, tab.num_rows, _ARROW_ROWS):
                pending.append(ex.submit(text, a))
                if len(pending) > workers:
                    fh.write(pending.popleft().result())
            while pending:
                fh.write(pending.popleft().result())
        return
    n = cols[0].size
    for a in range(0, n, _ROWS):
        parts = [map(repr, c[a:a + _ROWS].tolist()) for c in cols]
        fh.write(("\n".join(map(",".join, zip(*parts))) + "\n").encode("ascii"))


def write_csv(path, header, columns, *, overwrite: bool = False, engine: str = "auto") -> None:
    """Write columns as CSV: a header line, then one line per row, ``\\n`` line endings.

    Numbers are written in their shortest form that reads back to the same float (NaN as
    ``nan``), so :func:`~orthodiff.io.read_table` restores the columns bit for bit.

    Parameters
    ----------
    path : str, os.PathLike or file-like
        File name (written atomically, see :func:`write_atomic`), or an open file (text or
        binary; ``overwrite`` is then not used).
    header : list of str
        Column names.
    columns : list of array_like
        The columns, of equal length.
    overwrite : bool
        Replace an existing file.
    engine : {"auto", "pyarrow", "numpy"}
        Who formats the numbers (``"auto"``: pyarrow when installed); the values read back
        the same either way.

    Raises
    ------
    OutputExistsError
        If ``path`` exists and ``overwrite`` is false (a ``ValueError`` too).
    ValueError
        If the columns differ in length or there are not as many names as columns.

    Examples
    --------
    >>> import io, numpy as np
    >>> buf = io.StringIO()
    >>> write_csv(buf, ["t", "y"], [np.array([0.0, 0.001]), np.array([1.0, np.nan])],
    ...           engine="numpy")
    >>> buf.getvalue().splitlines()
    ['t,y', '0.0,1.0', '0.001,nan']
    """
    check_choice("engine", engine, ("auto", "pyarrow", "numpy"))
    cols = _columns(header, columns)
    header = [str(h) for h in header]
    if hasattr(path, "write"):
        mode = getattr(path, "mode", "")
        if isinstance(path, (_stdio.RawIOBase, _stdio.BufferedIOBase)) or (
                isinstance(mode, str) and "b" in mode):
            _write_csv_binary(path, header, cols, engine)
        else:  # a text stream: the same text, decoded
            buf = _stdio.BytesIO()
            _write_csv_binary(buf, header, cols, engine)
            path.write(buf.getvalue().decode("utf-8"))
        return
    write_atomic(path, lambda fh: _write_csv_binary(fh, header, cols, engine),
                 overwrite=overwrite, binary=True)


def write_table(path, header, columns, *, overwrite: bool = False,
                engine: str = "auto") -> None:
    """Write columns to ``path`` in the format of its extension (:data:`OUTPUT_FORMATS`):
    CSV (:func:`write_csv`), NPY (one float64 ``(rows, columns)`` array; the names are not
    stored) or Parquet (float64 columns with the names; needs pyarrow).

    Parameters
    ----------
    path : str or os.PathLike
        The file (written atomically).
    header : list of str
        Column names.
    columns : list of array_like
        The columns, of equal length.
    overwrite : bool
        Replace an existing file.
    engine : {"auto", "pyarrow", "numpy"}
        The CSV writer (see :func:`write_csv`).

    Raises
    ------
    ValueError
        For an unknown extension, an existing file without ``overwrite``
        (:class:`OutputExistsError`), or columns of different lengths.
    ImportError
        For Parquet without pyarrow (the message says how to install it).

    Examples
    --------
    >>> import os, tempfile, numpy as np
    >>> path = os.path.join(tempfile.mkdtemp(), "out.txt")
    >>> try:
    ...     write_table(path, ["y"], [np.ones(3)])
    ... except ValueError as exc:
    ...     print(exc)                                        # doctest: +ELLIPSIS
    cannot write '...out.txt': the extension '.txt' is not one of .csv, .npy, .parquet
    """
    fmt = output_format(path)
    if fmt == "csv":
        write_csv(path, header, columns, overwrite=overwrite, engine=engine)
        return
    cols = _columns(header, columns)
    if fmt == "npy":
        data = np.empty((cols[0].size if cols else 0, len(cols)))
        for i, c in enumerate(cols):
            data[:, i] = c
        write_atomic(path, lambda fh: np.save(fh, data, allow_pickle=False),
                     overwrite=overwrite, binary=True)
        return
    try:
        import pyarrow.parquet as pq
    except ImportError as exc:
        raise ImportError(f"writing Parquet ({os.fspath(path)!r}) needs pyarrow: pip install "
                          "pyarrow (or orthodiff[parquet])") from exc
    names = [str(h) for h in header]
    if len(set(names)) != len(names):
        raise ValueError(f"the column names must differ for Parquet: {names}")
    tab = _arrow_table(names, cols)
    write_atomic(path, lambda fh: pq.write_table(tab, fh), overwrite=overwrite, binary=True)


_NPY_HEADER = 118  # bytes of the NPY header text: 10 + 118 = 128, room for any row count


def _npy_header(rows: int, ncol: int) -> bytes:
    text = f"{{'descr': '<f8', 'fortran_order': False, 'shape': ({rows}, {ncol}), }}"
    text = text.ljust(_NPY_HEADER - 1) + "\n"
    return b"\x93NUMPY\x01\x00" + len(text).to_bytes(2, "little") + text.encode("latin1")


class TableWriter:
    """Columns written piece by piece to CSV, NPY or Parquet (by the extension, as
    :func:`write_table`) under a temporary name, renamed at :meth:`close`: the file holds
    exactly what :func:`write_table` writes for the stacked pieces, and an error (or
    Ctrl-C) before :meth:`close` leaves no file (:class:`AtomicFile`).

    Parameters
    ----------
    path : str, os.PathLike or binary file
        The output file, or an open binary stream (CSV only; written as it comes, e.g. the
        bytes of stdout).
    header : list of str
        Column names.
    overwrite : bool
        Replace an existing file.
    engine : {"auto", "pyarrow", "numpy"}
        The CSV writer (see :func:`write_csv`).

    Attributes
    ----------
    rows : int
        Rows written so far.

    Examples
    --------
    >>> import os, tempfile, numpy as np
    >>> from orthodiff.io import read_table
    >>> path = os.path.join(tempfile.mkdtemp(), "out.npy")
    >>> with TableWriter(path, ["t", "y"]) as w:
    ...     w.write([np.array([0.0, 1.0]), np.array([5.0, 6.0])])
    ...     w.write([np.array([2.0]), np.array([7.0])])
    >>> read_table(path).data.tolist()
    [[0.0, 5.0], [1.0, 6.0], [2.0, 7.0]]
    """

    def __init__(self, path, header, *, overwrite: bool = False, engine: str = "auto"):
        check_choice("engine", engine, ("auto", "pyarrow", "numpy"))
        self.header = [str(h) for h in header]
        self.engine = engine
        self.rows = 0
        self._atomic = None
        self._pq = None
        if hasattr(path, "write"):
            self.format, self._fh = "csv", path
        else:
            self.format = output_format(path)
            if self.format == "parquet":
                try:
                    import pyarrow.parquet  # noqa: F401
                except ImportError as exc:
                    raise ImportError(f"writing Parquet ({os.fspath(path)!r}) needs pyarrow: "
                                      "pip install pyarrow (or orthodiff[parquet])") from exc
                if len(set(self.header)) != len(self.header):
                    raise ValueError(f"the column names must differ for Parquet: "
                                     f"{self.header}")
            self._atomic = AtomicFile(path, overwrite=overwrite, binary=True)
            self._fh = self._atomic.file
        try:
            if self.format == "csv":
                _write_csv_binary(self._fh, self.header, [], engine)
            elif self.format == "npy":
                self._fh.write(_npy_header(0, len(self.header)))
        except BaseException:
            self.abort()
            raise

    def write(self, columns) -> None:
        """Append rows: one array per column, of equal length.

        Parameters
        ----------
        columns : list of array_like
            The next rows of each column.
        """
        try:
            cols = _columns(self.header, columns)
            if not cols or cols[0].size == 0:
                return
            if self.format == "csv":
                _write_csv_rows(self._fh, cols, self.engine)
            elif self.format == "npy":
                data = np.empty((cols[0].size, len(cols)))
                for i, c in enumerate(cols):
                    data[:, i] = c
                self._fh.write(memoryview(data.astype("<f8", copy=False)).cast("B"))
            else:
                import pyarrow.parquet as pq

                tab = _arrow_table(self.header, cols)
                if self._pq is None:
                    self._pq = pq.ParquetWriter(self._fh, tab.schema)
                self._pq.write_table(tab)
            self.rows += cols[0].size
        except BaseException:
            self.abort()
            raise

    def close(self) -> None:
        """Finish the file (the NPY header, the Parquet footer) and rename it to its name."""
        try:
            if self.format == "npy":
                self._fh.seek(0)
                self._fh.write(_npy_header(self.rows, len(self.header)))
            elif self.format == "parquet":
                if self._pq is None:  # no rows: the schema alone
                    import pyarrow.parquet as pq

                    tab = _arrow_table(self.header, [np.empty(0)] * len(self.header))
                    self._pq = pq.ParquetWriter(self._fh, tab.schema)
                self._pq.close()
            if self._atomic is not None:
                self._atomic.commit()
            else:
                self._fh.flush()
        except BaseException:
            self.abort()
            raise

    def abort(self) -> None:
        """Stop: the temporary file is removed (nothing is written under the name)."""
        if self._pq is not None:
            try:
                self._pq.close()
            except Exception:  # pragma: no cover - the file is discarded anyway
                pass
            self._pq = None
        if self._atomic is not None:
            self._atomic.abort()

    def __enter__(self):
        return self

    def __exit__(self, kind, value, tb):
        if kind is None:
            self.close()
        else:
            self.abort()
        return False


def write_rows(path, rows, columns, *, overwrite: bool = False) -> None:
    """Write a table of records (one dict per row: text, numbers, None) as CSV or Parquet,
    by the extension of ``path`` (atomically, see :func:`write_atomic`).

    CSV: a header line, values as they print (floats in their shortest round-trip form,
    None as an empty field).  Parquet: one typed column per key (needs pyarrow).

    Parameters
    ----------
    path : str or os.PathLike
        A ``.csv`` or ``.parquet`` file.
    rows : list of dict
        The records.
    columns : list of str
        The keys to write, in order (a missing key is None).
    overwrite : bool
        Replace an existing file.

    Raises
    ------
    ValueError
        For another extension, or an existing file without ``overwrite``.

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "rows.csv")
    >>> write_rows(path, [{"record": "a.npy", "ratio": 0.5}, {"record": "b.npy"}],
    ...            ["record", "ratio"])
    >>> open(path).read().splitlines()
    ['record,ratio', 'a.npy,0.5', 'b.npy,']
    """
    fmt = output_format(path)
    if fmt not in ("csv", "parquet"):
        raise ValueError(f"cannot write the table {os.fspath(path)!r}: a table of records is "
                         "written as .csv or .parquet")
    cols = [str(c) for c in columns]
    data = [[r.get(c) for c in cols] for r in rows]
    if fmt == "csv":
        import csv

        def write(fh):
            w = csv.writer(fh, lineterminator="\n")
            w.writerow(cols)
            for row in data:
                w.writerow(["" if v is None else repr(v) if isinstance(v, float) else v
                            for v in row])

        write_atomic(path, write, overwrite=overwrite)
        return
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError as exc:
        raise ImportError(f"writing Parquet ({os.fspath(path)!r}) needs pyarrow: pip install "
                          "pyarrow (or orthodiff[parquet])") from exc
    arrays = []
    for j in range(len(cols)):
        values = [row[j] for row in data]
        kinds = {type(v) for v in values if v is not None}
        if kinds and kinds <= {int, float, bool} and kinds - {bool}:
            arrays.append(pa.array([None if v is None else float(v) for v in values],
                                   type=pa.float64()) if float in kinds
                          else pa.array(values, type=pa.int64()))
        elif kinds and kinds <= {bool}:
            arrays.append(pa.array(values, type=pa.bool_()))
        else:
            arrays.append(pa.array([None if v is None else str(v) for v in values],
                                   type=pa.string()))
    tab = pa.Table.from_arrays(arrays, names=cols)
    write_atomic(path, lambda fh: pq.write_table(tab, fh), overwrite=overwrite, binary=True)
