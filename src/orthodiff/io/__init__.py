"""Reading and writing sampled signals: CSV in the dialects real files have, NPY and Parquet
(:mod:`.readers`, :mod:`.writers`), and the choice of signal and time base from a table
(:mod:`.table`).

CSV is parsed by pyarrow when it is installed (the ``parquet`` extra) and by numpy's C
reader otherwise; both give the same table (see :mod:`orthodiff.io.readers`).

Examples
--------
>>> import os, tempfile, numpy as np
>>> from orthodiff.io import read_table, write_table
>>> path = os.path.join(tempfile.mkdtemp(), "signal.csv")
>>> write_table(path, ["t", "y"], [np.array([0.0, 0.001]), np.array([1.0, 2.5])])
>>> tab = read_table(path)
>>> tab.names, tab.data.tolist()
(('t', 'y'), [[0.0, 1.0], [0.001, 2.5]])
"""

from __future__ import annotations

from .readers import (
    CHUNK_ROWS,
    ENGINES,
    MISSING,
    ChunkedTable,
    detect_format,
    have_pyarrow,
    open_table,
    read_table,
)
from .table import (
    UNIFORM_RTOL,
    MissingValueError,
    NotUniformError,
    PeriodCheck,
    Table,
    resolve_columns,
    sampling_period,
    select_signal,
    time_resolution,
)
from .writers import (
    OUTPUT_FORMATS,
    AtomicFile,
    OutputExistsError,
    TableWriter,
    output_format,
    write_atomic,
    write_csv,
    write_rows,
    write_table,
)

__all__ = [
    "CHUNK_ROWS",
    "ENGINES",
    "MISSING",
    "OUTPUT_FORMATS",
    "AtomicFile",
    "UNIFORM_RTOL",
    "ChunkedTable",
    "MissingValueError",
    "NotUniformError",
    "OutputExistsError",
    "PeriodCheck",
    "Table",
    "TableWriter",
    "detect_format",
    "have_pyarrow",
    "open_table",
    "output_format",
    "read_table",
    "resolve_columns",
    "sampling_period",
    "select_signal",
    "time_resolution",
    "write_atomic",
    "write_csv",
    "write_rows",
    "write_table",
]
