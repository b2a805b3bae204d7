"""Readers: a CSV in the dialects real files have, an NPY array or a Parquet table -> Table.

The CSV rules (the same for every engine):

* The file is UTF-8 (a byte-order mark, as Excel's "CSV UTF-8" writes it, is skipped); lines
  end with ``\\n`` or ``\\r\\n``.
* Lines starting with ``#`` are comments; blank lines at the end of the file, and before a
  header, are ignored (in a headerless file, blank lines before the first number are
  missing samples, like blank lines inside the data).
* The separator is ``,``, ``;`` or a tab, sniffed from the first two lines; with ``;`` or a
  tab (or a single named column), a decimal comma (``1,5``) is read as a decimal point.
* The first line is a header unless all its fields are numbers; quoted names are unquoted,
  a first name left empty is pandas' unnamed index (``DataFrame.to_csv()``).  A headerless
  file right after a ``#`` line with as many names (``numpy.savetxt(..., header=...)``)
  takes its names from there; otherwise the columns are named ``"0"``, ``"1"``, ...
* Every data line has one field per column; a field is a number (``1.5``, ``-2e-3``,
  ``nan``, ``inf``; surrounding blanks and quotes are allowed) or blank.  A blank field, or a
  blank line inside the data, is a missing value: a :class:`MissingValueError` naming the
  line (the line of the file, counted from 1 with header and comments), or NaN with
  ``missing="nan"``.  No line is ever skipped or shifted.

The engines only make this fast: ``pyarrow`` (``pyarrow.csv``, multi-threaded; the
``parquet`` extra) or ``numpy`` (:func:`numpy.loadtxt`'s C reader).  A file a fast engine
cannot read with certainty (a blank or malformed field, a comment inside the data, a line
count that does not match) is read again by the exact, slower reader, which also words the
errors.

Examples
--------
>>> import os, tempfile
>>> path = os.path.join(tempfile.mkdtemp(), "excel.csv")
>>> with open(path, "wb") as fh:
...     _ = fh.write("\\ufefft;y\\r\\n0;1,5\\r\\n0,001;2,5\\r\\n".encode("utf-8"))
>>> tab = read_table(path)
>>> tab.names, tab.data.tolist()
(('t', 'y'), [[0.0, 1.5], [0.001, 2.5]])
"""

from __future__ import annotations

import codecs
import io as _stdio
import math
import os
import re
from dataclasses import dataclass

import numpy as np

from .._validation import check_choice
from .table import MissingValueError, Table

__all__ = ["CHUNK_ROWS", "ENGINES", "MISSING", "ChunkedTable", "detect_format", "open_table",
           "read_table"]

#: The values of ``engine``: ``"auto"`` is ``"pyarrow"`` when pyarrow is installed, else
#: ``"numpy"``.
ENGINES = ("auto", "pyarrow", "numpy")
#: The values of ``missing``: what a blank field becomes.
MISSING = ("raise", "nan")

_HEAD = 1 << 16
_CHUNK = 1 << 20
_ASCII_WS = b" \t\r\n\f\v"
_NUM = re.compile(r"[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|inf(?:inity)?|nan)",
                  re.IGNORECASE)
_PARQUET_HINT = "pip install pyarrow (or orthodiff[parquet])"


def have_pyarrow() -> bool:
    """True if ``pyarrow.csv`` can be imported (the fast CSV engine and Parquet).

    Examples
    --------
    >>> isinstance(have_pyarrow(), bool)
    True
    """
    try:
        import pyarrow.csv  # noqa: F401
    except ImportError:
        return False
    return True


def read_table(path, *, engine: str = "auto", missing: str = "raise") -> Table:
    """Read a CSV file, an NPY array or a Parquet table (told apart by their content).

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    engine : {"auto", "pyarrow", "numpy"}
        The fast CSV parser (see the module notes); every engine gives the same table.
    missing : {"raise", "nan"}
        A blank CSV field (or a null in Parquet): a :class:`MissingValueError` naming the
        line, or NaN.

    Returns
    -------
    Table
        Float64 columns.  An NPY array is one column per column of a
        2-d array (a 1-d array is one column) named ``"0"``, ``"1"``, ... (a structured array
        keeps its field names).

    Raises
    ------
    ValueError
        If the file does not exist, is a directory, an NPZ/ZIP archive or another binary
        file, is not UTF-8, has no data, a ragged or non-numeric line (the message names
        the line), or a blank field (:class:`MissingValueError`, with ``missing="raise"``).
    ImportError
        For a Parquet file, or ``engine="pyarrow"``, without pyarrow.

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "pandas.csv")
    >>> with open(path, "w") as fh:
    ...     _ = fh.write(",t,y\\n0,0.0,1.0\\n1,0.001,\\n")      # NaN written by pandas
    >>> read_table(path, missing="nan").data.tolist()
    [[0.0, 0.0, 1.0], [1.0, 0.001, nan]]
    >>> try:
    ...     read_table(path)
    ... except ValueError as exc:
    ...     print(str(exc).split(";")[0])
    '...pandas.csv' line 3: the field of column 'y' is blank (a missing value)
    """
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path={path!r} must be a file name (str or os.PathLike)")
    check_choice("engine", engine, ENGINES)
    check_choice("missing", missing, MISSING)
    name = os.fspath(path)
    kind, head = detect_format(name)
    if kind == "npy":
        return _read_npy(name)
    if kind == "parquet":
        return _read_parquet(name, missing)
    return _read_csv(name, head, engine, missing)


def detect_format(name: str) -> tuple[str, bytes]:
    """``("npy" | "parquet" | "csv", the first 64 KiB)`` of the file ``name``, told apart by
    its content; a ValueError for what is none of them (the rules of :func:`read_table`).

    Parameters
    ----------
    name : str
        The file.

    Returns
    -------
    tuple of (str, bytes)

    Raises
    ------
    ValueError
        If the file does not exist, is a directory, an NPZ/ZIP archive or another binary
        file, UTF-16 text, or its extension (.npy, .parquet) says what its content is not.

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "text.npy")
    >>> with open(path, "w") as fh:
    ...     _ = fh.write("t,y\\n0,1\\n")
    >>> try:
    ...     detect_format(path)
    ... except ValueError as exc:
    ...     print(str(exc).split("' ")[-1])
    is not an NPY file (it has no NPY header)
    """
    if not os.path.exists(name):
        raise ValueError(f"input file {name!r} does not exist")
    if os.path.isdir(name):
        raise ValueError(f"input {name!r} is a directory; give a CSV, NPY or Parquet file")
    try:
        with open(name, "rb") as fh:
            head = fh.read(_HEAD)
    except OSError as exc:
        raise ValueError(f"cannot read {name!r}: {exc.strerror or exc}") from None
    low = name.lower()
    if head.startswith(b"\x93NUMPY"):
        return "npy", head
    if head.startswith((b"PK\x03\x04", b"PK\x05\x06")):
        raise ValueError(f"{name!r} is a ZIP archive (an .npz holds several arrays), not a "
                         "table; save the one array with numpy.save (.npy) or as CSV")
    if head.startswith(b"PAR1"):
        return "parquet", head
    if low.endswith(".npy"):
        raise ValueError(f"{name!r} is not an NPY file (it has no NPY header)")
    if low.endswith(".parquet"):
        raise ValueError(f"{name!r} is not a Parquet file (it has no PAR1 header)")
    if head.startswith((codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE)):
        raise ValueError(f"{name!r} is UTF-16 text; save it as UTF-8 CSV (Excel: CSV UTF-8)")
    if b"\x00" in head:
        raise ValueError(f"{name!r} is a binary file, not CSV text (it holds NUL bytes); "
                         "give a CSV, NPY or Parquet file")
    return "csv", head


# ----------------------------------------------------------------------------------- NPY


def _read_npy(path: str) -> Table:
    try:
        arr = np.load(path, allow_pickle=False)
    except Exception as exc:  # a corrupt or object array: numpy's own words
        raise ValueError(f"cannot read {path!r} as NPY: {exc}") from None
    if arr.dtype.names:
        names = tuple(arr.dtype.names)
        try:
            cols = [np.asarray(arr[n], dtype=np.float64).ravel() for n in names]
        except (TypeError, ValueError):
            raise ValueError(f"{path!r} holds fields that are not real numbers") from None
        return Table(names, _stack(cols), path)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2:
        raise ValueError(f"{path!r} holds a {arr.ndim}-d array; expected 1-d or 2-d")
    if arr.dtype.kind not in "biuf":
        raise ValueError(f"{path!r} holds {arr.dtype} values, not real numbers")
    data = arr.astype(np.float64, copy=False)  # float64 files are not copied
    return Table(tuple(str(i) for i in range(data.shape[1])), data, path)


def _stack(cols) -> np.ndarray:
    n = cols[0].size if cols else 0
    data = np.empty((n, len(cols)), order="F")
    for i, c in enumerate(cols):
        data[:, i] = c
    return data


# ------------------------------------------------------------------------------- Parquet


def _read_parquet(path: str, missing: str) -> Table:
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError as exc:
        raise ImportError(f"reading the Parquet file {path!r} needs pyarrow: "
                          f"{_PARQUET_HINT}") from exc
    try:
        with pq.ParquetFile(path) as pf:  # (pq.read_table would import pandas)
            names = tuple(pf.schema_arrow.names)
            n = pf.metadata.num_rows
            if not names or n == 0:
                raise ValueError(f"{path!r} holds no rows")
            data, first, at = np.empty((n, len(names)), order="F"), None, 0
            # row group by row group into the table's array: no second copy in memory
            for batch in pf.iter_batches(batch_size=1 << 20):
                m = batch.num_rows
                for i, name in enumerate(names):
                    col = batch.column(i)
                    try:
                        col = col.cast(pa.float64())
                    except (pa.ArrowException, TypeError):
                        raise ValueError(f"column {name!r} of {path!r} holds {col.type}, not "
                                         "real numbers") from None
                    row = _arrow_into(col, data[at:at + m, i])
                    if row is not None and (first is None or at + row < first[0]):
                        first = (at + row, name)
                at += m
    except (pa.ArrowException, OSError) as exc:
        raise ValueError(f"cannot read {path!r} as Parquet: {exc}") from None
    if first is not None and missing == "raise":
        raise MissingValueError(path, first[0] + 1, first[1], where="row")
    return Table(names, data, path)


# ----------------------------------------------------------------------------------- CSV


@dataclass(frozen=True)
class _Dialect:
    delimiter: str
    decimal: str
    names: tuple
    offset: int  # byte offset of the first data line
    first_line: int  # its 1-based line number in the file


def _decode(raw: bytes, path: str, lineno: int) -> str:
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path!r} line {lineno} is not UTF-8 text (byte "
                         f"0x{raw[exc.start]:02x}); save the file as UTF-8") from None


def _outside_quotes(text: str, ch: str) -> int:
    n, quoted = 0, False
    for c in text:
        if c == '"':
            quoted = not quoted
        elif c == ch and not quoted:
            n += 1
    return n


def _field(f: str) -> str:
    f = f.strip()
    if len(f) >= 2 and f[0] == f[-1] == '"':
        f = f[1:-1].strip()
    return f


def _is_number(f: str, decimal: str) -> bool:
    return _NUM.fullmatch(f.replace(",", ".") if decimal == "," else f) is not None


def _split_header(text: str, delimiter: str) -> list[str]:
    import csv

    try:
        return [c.strip() for c in next(csv.reader([text], delimiter=delimiter,
                                                   quotechar='"'))]
    except csv.Error:  # e.g. a carriage return inside: the plain rule
        return [_field(c) for c in text.split(delimiter)]


def _sniff(path: str, head: bytes, whole: bool) -> _Dialect:
    start = len(codecs.BOM_UTF8) if head.startswith(codecs.BOM_UTF8) else 0
    pieces = head[start:].split(b"\n")
    if not whole:
        pieces.pop()  # a partial line
    pos, comment, found = start, None, []  # found: (lineno, offset, text)
    blank = None  # the first of the blank lines right before the first data line
    for i, raw in enumerate(pieces):
        text = _decode(raw, path, i + 1)
        if text.endswith("\r"):
            text = text[:-1]
        s = text.strip()
        if s and not s.startswith("#"):
            found.append((i + 1, pos, text, len(raw) + 1))
            if len(found) == 50:
                break
        elif not found and s.startswith("#"):
            comment, blank = s[1:], None
        elif not found and blank is None:
            blank = (i + 1, pos)
        pos += len(raw) + 1
    if not found:
        if not head.strip(_ASCII_WS):
            raise ValueError(f"{path!r} is empty")
        if whole:
            raise ValueError(f"{path!r} holds no data (only blank or comment lines)")
        raise ValueError(f"the first {_HEAD // 1024} KiB of {path!r} hold no complete data "
                         "line")
    first = found[0][2]
    second = found[1][2] if len(found) > 1 else None
    delimiter = ","
    counts = {d: _outside_quotes(first, d) for d in (";", "\t", ",")}
    consistent = [d for d in counts if counts[d] and (
        second is None or _outside_quotes(second, d) == counts[d])]
    if consistent:
        delimiter = consistent[0]
    elif any(counts.values()):
        delimiter = max(counts, key=counts.get)
    fields = [_field(f) for f in first.split(delimiter)]
    header = any(f and not _is_number(f, "," if delimiter != "," else ".") for f in fields)
    data_lines = [x[2] for x in found[1 if header else 0:]]
    if header and not any(counts.values()) and any("," in x for x in data_lines):
        delimiter = ";"  # one named column of decimal commas: "y", "1,5", ...
    decimal = "," if delimiter != "," and any("," in x for x in data_lines) else "."
    if header:
        names = tuple(_split_header(first, delimiter))
        lineno, offset = found[0][0] + 1, found[0][1] + found[0][3]
    else:
        names = tuple(str(i) for i in range(len(fields)))
        if comment is not None:
            guess = _split_header(comment, delimiter)
            if (len(guess) == len(fields) and all(guess)
                    and not any(_is_number(g, decimal) for g in guess)):
                names = tuple(guess)
        lineno, offset = found[0][0], found[0][1]
        if blank is not None:  # headerless: blank lines before the data are missing samples
            lineno, offset = blank
    return _Dialect(delimiter, decimal, names, offset, lineno)


def _scan(path: str, offset: int, with_end: bool = False, delimiter: str = ","):
    """(lines from ``offset`` to the last one with non-blank bytes, any lone CR in them) and,
    ``with_end``, the offset just after that last non-blank byte.  A whitespace delimiter
    (tab) is not blank: a trailing one separates a last, empty field."""
    size = os.path.getsize(path)
    blank = _ASCII_WS.replace(delimiter.encode(), b"") if len(delimiter) == 1 else _ASCII_WS
    with open(path, "rb") as fh:
        end, last = size, None
        while end > offset:  # the last non-blank byte, from the end
            start = max(offset, end - _HEAD)
            fh.seek(start)
            body = fh.read(end - start).rstrip(blank)
            if body:
                last = start + len(body)
                break
            end = start
        if last is None:
            return (0, False, offset) if with_end else (0, False)
        fh.seek(offset)
        left, newlines, crs, crlfs, prev_cr = last - offset, 0, 0, 0, False
        while left > 0:
            chunk = fh.read(min(_CHUNK, left))
            if not chunk:  # pragma: no cover - the file shrank meanwhile
                break
            left -= len(chunk)
            newlines += chunk.count(b"\n")
            if prev_cr and chunk.startswith(b"\n"):
                crlfs += 1
            c = chunk.count(b"\r")
            if c:
                crs += c
                crlfs += chunk.count(b"\r\n")
            prev_cr = chunk.endswith(b"\r")
    if with_end:
        return newlines + 1, crs != crlfs, last
    return newlines + 1, crs != crlfs


def _read_csv(path: str, head: bytes, engine: str, missing: str) -> Table:
    size = os.path.getsize(path)
    d = _sniff(path, head, whole=len(head) >= size)
    expected, lone_cr = _scan(path, d.offset, delimiter=d.delimiter)
    if expected == 0:
        raise ValueError(f"{path!r} has a header but no data lines")
    if engine == "auto":
        engine = "pyarrow" if have_pyarrow() else "numpy"
    data = None
    if not lone_cr:
        if engine == "pyarrow":
            data = _fast_arrow(path, d, expected, missing)
        else:
            data = _fast_numpy(path, d, expected)
    if data is None:
        data = _read_exact(path, d, missing, expected)
    return Table(d.names, data, path)


def _fast_arrow(path: str, d: _Dialect, expected: int, missing: str):
    try:
        import pyarrow as pa
        import pyarrow.csv as pc
    except ImportError as exc:
        raise ImportError(f"engine='pyarrow' needs pyarrow: {_PARQUET_HINT}") from exc
    cols = [f"c{i}" for i in range(len(d.names))]
    # streamed in blocks into the table's own array: no second copy of the data in memory
    data = np.empty((expected, len(cols)), order="F")
    first, at = None, 0
    try:
        with pa.OSFile(path, "r") as fh:
            fh.seek(d.offset)
            reader = pc.open_csv(
                fh,
                # 1 MiB blocks: the reader's read-ahead stays ~40 MB (4 MiB: ~150 MB)
                read_options=pc.ReadOptions(column_names=cols, block_size=1 << 20),
                # no quoting: a quoted or half-quoted number is left to the exact reader
                parse_options=pc.ParseOptions(delimiter=d.delimiter, quote_char=False,
                                              ignore_empty_lines=True),
                convert_options=pc.ConvertOptions(
                    column_types={c: pa.float64() for c in cols}, null_values=[""],
                    strings_can_be_null=False, quoted_strings_can_be_null=True,
                    decimal_point=d.decimal),
            )
            for batch in reader:
                n = batch.num_rows
                if at + n > expected:
                    return None
                for i in range(len(cols)):
                    row = _arrow_into(batch.column(i), data[at:at + n, i])
                    if row is not None and (first is None or at + row < first[0]):
                        first = (at + row, d.names[i])
                at += n
    except (pa.ArrowException, OSError, ValueError):
        return None
    if at != expected:  # a skipped blank line or a merged quoted line
        return None
    if first is not None and missing == "raise":
        # the rows are the file's lines one to one (the count matched, no comment inside)
        raise MissingValueError(path, d.first_line + first[0], first[1])
    return data


def _arrow_into(col, out: np.ndarray):
    """Copy the float64 ChunkedArray ``col`` into ``out`` (nulls as NaN) straight from its
    buffers (``to_numpy`` would import pandas); the index of its first null, or None."""
    at, first = 0, None
    for ch in getattr(col, "chunks", [col]):
        n = len(ch)
        valid, values = ch.buffers()[:2]
        out[at:at + n] = np.frombuffer(values, dtype=np.float64, count=n, offset=8 * ch.offset)
        if ch.null_count:
            bits = np.unpackbits(np.frombuffer(valid, dtype=np.uint8), bitorder="little")
            null = np.flatnonzero(bits[ch.offset:ch.offset + n] == 0)
            out[at + null] = np.nan
            if first is None:
                first = at + int(null[0])
        at += n
    return first


def _fast_numpy(path: str, d: _Dialect, expected: int):
    with open(path, "rb") as fh:
        fh.seek(d.offset)
        src = fh
        if d.decimal == ",":
            src = _stdio.BytesIO(fh.read().replace(b",", b"."))
        try:
            arr = np.loadtxt(src, delimiter=d.delimiter, comments=None, quotechar=None,
                             ndmin=2, dtype=np.float64, encoding="utf-8")
        except (ValueError, UnicodeDecodeError):  # a blank or malformed field
            return None
    if arr.shape != (expected, len(d.names)):
        return None
    return arr  # row-major as loadtxt made it: a column-major copy would double the memory


def _read_exact(path: str, d: _Dialect, missing: str, expected: int) -> np.ndarray:
    """The reference reader of the rules above, line by line into one array (at most
    ``expected`` rows: the lines up to the last non-blank byte)."""
    ncol, delim, names = len(d.names), d.delimiter, d.names
    comma = delim != ","  # a decimal comma is welcome wherever it cannot be the separator
    data = np.empty((expected, ncol), order="F")
    nan = math.nan
    r, blanks = 0, []  # blank lines wait until a later line shows they are not trailing
    with open(path, "rb") as fh:
        fh.seek(d.offset)
        for i, raw in enumerate(fh):
            if i >= expected:
                break
            lineno = d.first_line + i
            try:
                line = raw.decode("utf-8")
            except UnicodeDecodeError as exc:
                raise ValueError(f"{path!r} line {lineno} is not UTF-8 text (byte "
                                 f"0x{raw[exc.start]:02x}); save the file as UTF-8") from None
            if line.endswith("\n"):
                line = line[:-1]
            if line.endswith("\r"):
                line = line[:-1]
            s = line.strip()
            if not s:
                blanks.append(lineno)
                continue
            if s.startswith("#"):
                continue
            for b in blanks:  # not trailing: each is a row of missing values
                if missing == "raise":
                    raise MissingValueError(path, b, None if ncol > 1 else names[0])
                data[r] = nan
                r += 1
            blanks = []
            fields = line.split(delim)
            cr = " (it holds a carriage return \\r that ends no line)" if "\r" in line else ""
            if len(fields) != ncol:
                raise ValueError(f"{path!r} line {lineno} has {len(fields)} fields, expected "
                                 f"{ncol} (columns: {list(names)}, separator {delim!r}){cr}")
            for j, f in enumerate(fields):
                f = _field(f)
                if not f:
                    if missing == "raise":
                        raise MissingValueError(path, lineno, names[j])
                    data[r, j] = nan
                    continue
                g = f.replace(",", ".") if comma else f
                if _NUM.fullmatch(g) is None:
                    raise ValueError(f"{path!r} line {lineno}, column {names[j]!r}: "
                                     f"{f[:40]!r} is not a number{cr}")
                data[r, j] = float(g)
            r += 1
    if r == 0:
        raise ValueError(f"{path!r} has a header but no data lines")
    return data[:r] if r < expected else data


# ------------------------------------------------------------------------ in pieces

#: Rows per piece of :meth:`ChunkedTable.chunks` unless told otherwise (2**18: 2 MiB a
#: column; the buffers of a piece stay a few tens of MB).
CHUNK_ROWS = 1 << 18


class ChunkedTable:
    """A CSV, NPY or Parquet file read in pieces of rows (:func:`open_table`), under the
    rules of :func:`read_table`: the pieces, stacked, are ``read_table(path).data``, and the
    errors (a blank field named by its line, a malformed line) are the same.

    NPY files are read by offset piece by piece (their header read through a memory map;
    the pages of a map would stay resident once read), Parquet files batch by batch, CSV
    files block by block (a block the fast engine cannot read with certainty is read again
    by the exact reader); memory stays a few pieces whatever the length of the file.

    Attributes
    ----------
    names : tuple of str
        The column names (as :class:`Table`).
    path : str
        The file.
    kind : {"csv", "npy", "parquet"}
        Its format.
    rows : int or None
        The number of rows, when the file states it (NPY, Parquet); None for CSV.

    Examples
    --------
    >>> import os, tempfile, numpy as np
    >>> path = os.path.join(tempfile.mkdtemp(), "s.csv")
    >>> with open(path, "w") as fh:
    ...     _ = fh.write("t,y\\n" + "".join(f"{k},{k * k}\\n" for k in range(5)))
    >>> tab = open_table(path)
    >>> sum(c.shape[0] for c in tab.chunks(2)), tab.names     # CSV pieces: about 2 rows
    (5, ('t', 'y'))
    """

    def __init__(self, path: str, kind: str, names, rows, source, engine: str, missing: str):
        self.path, self.kind, self.names, self.rows = path, kind, tuple(names), rows
        self._source, self._engine, self._missing = source, engine, missing

    def chunks(self, rows: int = CHUNK_ROWS, columns=None):
        """The rows of the file in order, as float64 arrays ``(m, k)`` of about ``rows`` rows.

        Parameters
        ----------
        rows : int
            Rows per piece (CSV pieces are blocks of about as many rows).
        columns : sequence of int, optional
            The positions of the columns to return (default all); every column is still
            checked for blank fields.

        Yields
        ------
        numpy.ndarray

        Raises
        ------
        ValueError
            As :func:`read_table`, when the piece that holds the fault is read.

        Examples
        --------
        >>> import os, tempfile, numpy as np
        >>> path = os.path.join(tempfile.mkdtemp(), "a.npy")
        >>> np.save(path, np.arange(10.0).reshape(5, 2))
        >>> [c.ravel().tolist() for c in open_table(path).chunks(3, columns=[1])]
        [[1.0, 3.0, 5.0], [7.0, 9.0]]
        """
        if not (isinstance(rows, int) and rows >= 1):
            raise ValueError(f"rows={rows!r} must be a positive whole number of rows")
        cols = list(range(len(self.names))) if columns is None else [int(c) for c in columns]
        if self.kind == "npy":
            yield from self._npy(rows, cols)
        elif self.kind == "parquet":
            yield from self._parquet(rows, cols)
        else:
            yield from self._csv(rows, cols)

    # ------------------------------------------------------------------ NPY
    def _npy(self, rows, cols):
        # Read by offset, piece by piece: the pages of a memory map stay resident (and count
        # in the process's memory) once read; a read into a fresh buffer does not.
        arr = self._source
        n = arr.shape[0]
        dtype = arr.dtype
        ncol = 1 if arr.ndim == 1 else arr.shape[1]
        fortran = arr.ndim == 2 and bool(arr.flags.f_contiguous) and not arr.flags.c_contiguous
        offset = arr.offset
        size = dtype.itemsize
        with open(self.path, "rb") as fh:
            for a in range(0, n, rows):
                m = min(rows, n - a)
                if dtype.names:
                    fh.seek(offset + a * size)
                    piece = np.fromfile(fh, dtype=dtype, count=m)
                    out = np.empty((m, len(cols)))
                    for j, c in enumerate(cols):
                        out[:, j] = np.asarray(piece[self.names[c]], dtype=np.float64).ravel()
                elif fortran:
                    out = np.empty((m, len(cols)))
                    for j, c in enumerate(cols):
                        fh.seek(offset + (c * n + a) * size)
                        out[:, j] = np.fromfile(fh, dtype=dtype, count=m)
                else:
                    fh.seek(offset + a * ncol * size)
                    piece = np.fromfile(fh, dtype=dtype, count=m * ncol).reshape(m, ncol)
                    out = np.asarray(piece[:, cols], dtype=np.float64)
                if out.shape[0] != m:  # pragma: no cover - the file shrank meanwhile
                    raise ValueError(f"{self.path!r} ended before its {n} rows")
                yield out

    # -------------------------------------------------------------- Parquet
    def _parquet(self, rows, cols):
        import pyarrow as pa
        import pyarrow.parquet as pq

        path, at = self.path, 0
        try:
            with pq.ParquetFile(path, pre_buffer=False, buffer_size=1 << 20) as pf:
                for batch in pf.iter_batches(batch_size=rows):
                    m = batch.num_rows
                    data = np.empty((m, len(self.names)), order="F")
                    first = None
                    for i, name in enumerate(self.names):
                        col = batch.column(i)
                        try:
                            col = col.cast(pa.float64())
                        except (pa.ArrowException, TypeError):
                            raise ValueError(f"column {name!r} of {path!r} holds {col.type}, "
                                             "not real numbers") from None
                        row = _arrow_into(col, data[:, i])
                        if row is not None and (first is None or row < first[0]):
                            first = (row, name)
                    if first is not None and self._missing == "raise":
                        raise MissingValueError(path, at + first[0] + 1, first[1], where="row")
                    at += m
                    yield data[:, cols]
        except (pa.ArrowException, OSError) as exc:
            raise ValueError(f"cannot read {path!r} as Parquet: {exc}") from None

    # ------------------------------------------------------------------ CSV
    def _csv(self, rows, cols):
        d, expected, end, per_line = self._source
        path = self.path
        engine = self._engine
        if engine == "auto":
            engine = "pyarrow" if have_pyarrow() else "numpy"
        block = max(16, int(rows * per_line))
        pending = [None, 0]  # blank lines waiting for a later data line: (first line, count)
        lineno, done = d.first_line, 0
        with open(path, "rb") as fh:
            fh.seek(d.offset)
            left, rest = end - d.offset, b""
            while left > 0 or rest:
                buf = fh.read(min(block, left)) if left > 0 else b""
                left -= len(buf)
                buf = rest + buf
                if left > 0:
                    cut = buf.rfind(b"\n") + 1
                    if cut == 0:  # a line longer than the block: read on
                        rest = buf
                        continue
                    buf, rest = buf[:cut], buf[cut:]
                else:
                    rest = b""
                nlines = buf.count(b"\n") + (0 if buf.endswith(b"\n") else 1)
                out = self._csv_block(buf, d, nlines, lineno, engine, pending)
                lineno += nlines
                done += out.shape[0]
                if out.shape[0]:
                    yield out[:, cols]
        if done == 0:
            raise ValueError(f"{path!r} has a header but no data lines")

    def _csv_block(self, buf: bytes, d, nlines: int, lineno: int, engine: str, pending):
        data = None
        if buf.count(b"\r") == buf.count(b"\r\n"):  # no lone CR
            data = (_block_arrow(buf, d, nlines) if engine == "pyarrow" else
                    _block_numpy(buf, d, nlines))
        if data is None:
            return _block_exact(self.path, d, buf, lineno, self._missing, pending)
        values, first = data
        if pending[0] is not None:  # the blank lines before were not trailing
            if self._missing == "raise":
                raise MissingValueError(self.path, pending[0],
                                        None if len(d.names) > 1 else d.names[0])
            values = np.concatenate([np.full((pending[1], len(d.names)), np.nan), values])
            pending[0], pending[1] = None, 0
        if first is not None and self._missing == "raise":
            raise MissingValueError(self.path, lineno + first[0], d.names[first[1]])
        return values


def _block_arrow(buf: bytes, d, nlines: int):
    """``(values, first null (row, column) or None)`` of a block of whole lines parsed by
    pyarrow, or None when a line does not map to one row of numbers."""
    import pyarrow as pa
    import pyarrow.csv as pc

    cols = [f"c{i}" for i in range(len(d.names))]
    try:
        tab = pc.read_csv(
            pa.py_buffer(buf),
            read_options=pc.ReadOptions(column_names=cols, use_threads=True),
            parse_options=pc.ParseOptions(delimiter=d.delimiter, quote_char=False,
                                          ignore_empty_lines=True),
            convert_options=pc.ConvertOptions(
                column_types={c: pa.float64() for c in cols}, null_values=[""],
                strings_can_be_null=False, quoted_strings_can_be_null=True,
                decimal_point=d.decimal))
    except (pa.ArrowException, OSError, ValueError):
        return None
    if tab.num_rows != nlines or tab.num_columns != len(cols):
        return None
    out = np.empty((nlines, len(cols)), order="F")
    first = None
    for i in range(len(cols)):
        row = _arrow_into(tab.column(i), out[:, i])
        if row is not None and (first is None or row < first[0]):
            first = (row, i)
    return out, first


def _block_numpy(buf: bytes, d, nlines: int):
    if not buf.strip(_ASCII_WS):  # blank lines only (loadtxt would warn): the exact reader
        return None
    if d.decimal == ",":
        buf = buf.replace(b",", b".")
    try:
        arr = np.loadtxt(_stdio.BytesIO(buf), delimiter=d.delimiter, comments=None,
                         quotechar=None, ndmin=2, dtype=np.float64, encoding="utf-8")
    except (ValueError, UnicodeDecodeError):
        return None
    if arr.shape != (nlines, len(d.names)):
        return None
    return arr, None


def _block_exact(path: str, d, buf: bytes, lineno0: int, missing: str, pending) -> np.ndarray:
    """The exact reader of the rules (see :func:`_read_exact`) on a block of whole lines;
    ``pending`` carries the blank lines not yet known to be inside the data."""
    ncol, delim, names = len(d.names), d.delimiter, d.names
    comma = delim != ","
    nan = math.nan
    rows = []
    lines = buf.split(b"\n")
    if buf.endswith(b"\n"):
        lines.pop()
    for i, raw in enumerate(lines):
        lineno = lineno0 + i
        try:
            line = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise ValueError(f"{path!r} line {lineno} is not UTF-8 text (byte "
                             f"0x{raw[exc.start]:02x}); save the file as UTF-8") from None
        if line.endswith("\r"):
            line = line[:-1]
        s = line.strip()
        if not s:
            if pending[0] is None:
                pending[0] = lineno
            pending[1] += 1
            continue
        if s.startswith("#"):
            continue
        if pending[0] is not None:  # not trailing: each is a row of missing values
            if missing == "raise":
                raise MissingValueError(path, pending[0], None if ncol > 1 else names[0])
            rows.extend([[nan] * ncol] * pending[1])
            pending[0], pending[1] = None, 0
        fields = line.split(delim)
        cr = " (it holds a carriage return \\r that ends no line)" if "\r" in line else ""
        if len(fields) != ncol:
            raise ValueError(f"{path!r} line {lineno} has {len(fields)} fields, expected "
                             f"{ncol} (columns: {list(names)}, separator {delim!r}){cr}")
        row = []
        for j, f in enumerate(fields):
            f = _field(f)
            if not f:
                if missing == "raise":
                    raise MissingValueError(path, lineno, names[j])
                row.append(nan)
                continue
            g = f.replace(",", ".") if comma else f
            if _NUM.fullmatch(g) is None:
                raise ValueError(f"{path!r} line {lineno}, column {names[j]!r}: "
                                 f"{f[:40]!r} is not a number{cr}")
            row.append(float(g))
        rows.append(row)
    return np.array(rows, dtype=np.float64).reshape(len(rows), ncol)


def open_table(path, *, engine: str = "auto", missing: str = "raise") -> ChunkedTable:
    """Open a CSV, NPY or Parquet file to read it in pieces (:class:`ChunkedTable`).

    The format and the refusals are those of :func:`read_table` (a text file named
    ``.npy``, a Parquet file that is not one, ...); the header, the dialect and the shape
    are read here, the values by :meth:`ChunkedTable.chunks`.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    engine : {"auto", "pyarrow", "numpy"}
        The fast CSV parser (as :func:`read_table`).
    missing : {"raise", "nan"}
        A blank field: a :class:`MissingValueError` naming the line, or NaN.

    Returns
    -------
    ChunkedTable

    Raises
    ------
    ValueError
        As :func:`read_table`, for what can be told without reading the values.
    ImportError
        For a Parquet file without pyarrow.

    Examples
    --------
    >>> import os, tempfile, numpy as np
    >>> path = os.path.join(tempfile.mkdtemp(), "a.npy")
    >>> np.save(path, np.zeros((7, 3)))
    >>> tab = open_table(path)
    >>> tab.kind, tab.names, tab.rows
    ('npy', ('0', '1', '2'), 7)
    """
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path={path!r} must be a file name (str or os.PathLike)")
    check_choice("engine", engine, ENGINES)
    check_choice("missing", missing, MISSING)
    name = os.fspath(path)
    kind, head = detect_format(name)
    if kind == "npy":
        try:
            arr = np.load(name, mmap_mode="r", allow_pickle=False)
        except Exception as exc:  # a corrupt or object array: numpy's own words
            raise ValueError(f"cannot read {name!r} as NPY: {exc}") from None
        if arr.dtype.names:
            names = tuple(arr.dtype.names)
            for n in names:
                if arr.dtype[n].kind not in "biuf" or arr.dtype[n].shape:
                    raise ValueError(f"{name!r} holds fields that are not real numbers")
            rows = int(arr.shape[0]) if arr.ndim else 1
            if arr.ndim != 1:
                raise ValueError(f"{name!r} holds a {arr.ndim}-d structured array; expected 1-d")
        else:
            if arr.ndim not in (1, 2):
                raise ValueError(f"{name!r} holds a {arr.ndim}-d array; expected 1-d or 2-d")
            if arr.dtype.kind not in "biuf":
                raise ValueError(f"{name!r} holds {arr.dtype} values, not real numbers")
            names = tuple(str(i) for i in range(1 if arr.ndim == 1 else arr.shape[1]))
            rows = int(arr.shape[0])
        return ChunkedTable(name, "npy", names, rows, arr, engine, missing)
    if kind == "parquet":
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError as exc:
            raise ImportError(f"reading the Parquet file {name!r} needs pyarrow: "
                              f"{_PARQUET_HINT}") from exc
        try:
            with pq.ParquetFile(name) as pf:
                names = tuple(pf.schema_arrow.names)
                rows = pf.metadata.num_rows
        except (pa.ArrowException, OSError) as exc:
            raise ValueError(f"cannot read {name!r} as Parquet: {exc}") from None
        if not names or rows == 0:
            raise ValueError(f"{name!r} holds no rows")
        return ChunkedTable(name, "parquet", names, rows, None, engine, missing)
    size = os.path.getsize(name)
    d = _sniff(name, head, whole=len(head) >= size)
    expected, _, end = _scan(name, d.offset, with_end=True, delimiter=d.delimiter)
    if expected == 0:
        raise ValueError(f"{name!r} has a header but no data lines")
    if engine == "pyarrow" and not have_pyarrow():
        raise ImportError(f"engine='pyarrow' needs pyarrow: {_PARQUET_HINT}")
    sample = head[d.offset:] if d.offset < len(head) else b""
    per_line = max(4.0, len(sample) / max(1, sample.count(b"\n"))) if sample else 32.0
    return ChunkedTable(name, "csv", d.names, None, (d, expected, end, per_line), engine,
                        missing)
