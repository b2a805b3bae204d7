"""orthodiff.io: the CSV dialects with both engines, blank fields, bad inputs, the sampling
period of rounded time stamps, the writers, and a fuzz test of the CSV reader."""

from __future__ import annotations

import math
import os
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from orthodiff.io import (
    OUTPUT_FORMATS,
    MissingValueError,
    OutputExistsError,
    Table,
    read_table,
    sampling_period,
    select_signal,
    time_resolution,
    write_atomic,
    write_csv,
    write_table,
)

ENGINES = ["pyarrow", "numpy"]


def put(tmp_path, name, data: bytes | str):
    p = tmp_path / name
    p.write_bytes(data.encode("utf-8") if isinstance(data, str) else data)
    return str(p)


# ------------------------------------------------------------------------------ dialects

DIALECTS = {
    "comma": ("t,y\n0,1.5\n0.001,-2e-3\n", ("t", "y"), [[0, 1.5], [0.001, -2e-3]]),
    "semicolon": ("t;y\n0;1.5\n0.001;2\n", ("t", "y"), [[0, 1.5], [0.001, 2]]),
    "tab": ("t\ty\n0\t1.5\n0.001\t2\n", ("t", "y"), [[0, 1.5], [0.001, 2]]),
    "decimal_comma": ("t;y\n0;1,5\n0,001;-2,25\n", ("t", "y"), [[0, 1.5], [0.001, -2.25]]),
    "decimal_comma_tab": ("t\ty\n0\t1,5\n0,001\t2\n", ("t", "y"), [[0, 1.5], [0.001, 2]]),
    "one_column_decimal_comma": ("y\n1,5\n2,5\n", ("y",), [[1.5], [2.5]]),
    "comments": ("# logger 7\n# rate 1 kHz\n\nt,y\n0,1\n# a note\n0.001,2\n\n\n",
                 ("t", "y"), [[0, 1], [0.001, 2]]),
    "bom_crlf_excel": ("\ufefft;y\r\n0;1,5\r\n0,001;2,5\r\n", ("t", "y"),
                       [[0, 1.5], [0.001, 2.5]]),
    "bom_headerless": ("\ufeff1,2\n3,4\n", ("0", "1"), [[1, 2], [3, 4]]),
    "pandas_index": (",t,y\n0,0.0,1.0\n1,0.001,2.0\n", ("", "t", "y"),
                     [[0, 0, 1], [1, 0.001, 2]]),
    "quoted": ('"t","y [m]"\n"0","1"\n0.001, "2" \n', ("t", "y [m]"), [[0, 1], [0.001, 2]]),
    "quoted_separator_in_name": ('"a;b",c\n1,2\n', ("a;b", "c"), [[1, 2]]),
    "crlf": ("t,y\r\n0,1\r\n0.001,2\r\n", ("t", "y"), [[0, 1], [0.001, 2]]),
    "headerless": ("1,2\n3,4\n", ("0", "1"), [[1, 2], [3, 4]]),
    "savetxt_header": ("# t,y\n1,2\n3,4\n", ("t", "y"), [[1, 2], [3, 4]]),
    "special_values": ("y\nnan\n-inf\n+1.\n.5\n1E3\n", ("y",),
                       [[math.nan], [-math.inf], [1.0], [0.5], [1000.0]]),
    "no_final_newline": ("t,y\n0,1\n0.001,2", ("t", "y"), [[0, 1], [0.001, 2]]),
    "spaces": ("t , y\n 0 , 1 \n0.001,2\n", ("t", "y"), [[0, 1], [0.001, 2]]),
}


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("name", list(DIALECTS))
def test_each_dialect_reads_the_same_with_each_engine(tmp_path, name, engine):
    text, names, rows = DIALECTS[name]
    tab = read_table(put(tmp_path, "f.csv", text), engine=engine)
    assert tab.names == names
    np.testing.assert_array_equal(tab.data, np.array(rows, dtype=float))
    assert tab.data.dtype == np.float64


def test_excel_bom_file_finds_the_time_column(tmp_path):
    # the issue: "no time column 't'" while it is visibly there
    path = put(tmp_path, "x.csv", "\ufefft;y\r\n0;1\r\n0,001;2\r\n0,002;4\r\n")
    t, y, ts, column = select_signal(read_table(path), None, None, None)
    assert column == "y" and ts == pytest.approx(1e-3)


def test_pandas_index_column_is_not_taken_for_the_signal(tmp_path):
    import pandas as pd

    df = pd.DataFrame({"t": np.arange(5) * 1e-3, "y": np.arange(5.0) ** 2})
    path = str(tmp_path / "p.csv")
    df.to_csv(path)  # writes ",t,y" and the index
    t, y, ts, column = select_signal(read_table(path), None, None, None)
    assert column == "y" and y.tolist() == [0, 1, 4, 9, 16]


# ------------------------------------------------------------------------ missing values


@pytest.mark.parametrize("engine", ENGINES)
def test_blank_field_is_an_error_naming_the_file_line(tmp_path, engine):
    text = "# exported\nt,y\n0,1\n0.001,\n0.002,3\n"  # the blank is on line 4 of the file
    path = put(tmp_path, "b.csv", text)
    with pytest.raises(MissingValueError) as exc:
        read_table(path, engine=engine)
    assert exc.value.line == 4 and exc.value.column == "y"
    assert "line 4" in str(exc.value) and "b.csv" in str(exc.value)
    assert "--" not in str(exc.value)  # library words, not the CLI's


@pytest.mark.parametrize("engine", ENGINES)
def test_blank_field_is_nan_on_request_and_no_row_moves(tmp_path, engine):
    import pandas as pd

    y = np.array([1.0, np.nan, 3.0, np.nan, 5.0])
    path = str(tmp_path / "p.csv")
    pd.DataFrame({"t": np.arange(5) * 1e-3, "y": y}).to_csv(path, index=False)
    tab = read_table(path, engine=engine, missing="nan")
    np.testing.assert_array_equal(tab.column("y"), y)
    np.testing.assert_array_equal(tab.column("t"), np.arange(5) * 1e-3)


@pytest.mark.parametrize("engine", ENGINES)
def test_blank_line_of_a_one_column_file_is_a_missing_sample(tmp_path, engine):
    # pandas writes a NaN of a single column as an empty line: the old reader dropped it
    path = put(tmp_path, "one.csv", "y\n1\n\n3\n4\n")
    np.testing.assert_array_equal(read_table(path, engine=engine, missing="nan").data[:, 0],
                                  [1, np.nan, 3, 4])
    with pytest.raises(MissingValueError, match="line 3"):
        read_table(path, engine=engine)


@pytest.mark.parametrize("engine", ENGINES)
def test_blank_line_inside_a_multi_column_file_is_a_row_of_missing_values(tmp_path, engine):
    path = put(tmp_path, "m.csv", "t,y\n0,1\n   \n0.002,3\n")
    assert read_table(path, engine=engine, missing="nan").data.shape == (3, 2)
    with pytest.raises(MissingValueError, match="line 3 is blank") as exc:
        read_table(path, engine=engine)
    assert exc.value.column is None


# ------------------------------------------------------------------------------ bad input


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("text, msg", [
    ("t,y\n0,1\n0.001,2,3\n", "line 3 has 3 fields, expected 2"),
    ("t,y\n0,1\n0.001,abc\n", "line 3, column 'y': 'abc' is not a number"),
    ("t,y\n0,1\n0.001,1_0\n", "'1_0' is not a number"),
    ("t,y\n0,1\n0.5\r0.7,1\n", "carriage return"),
    ("t,y\n", "header but no data"),
    ("", "is empty"),
    ("# only a comment\n\n", "no data"),
])
def test_malformed_csv_is_a_value_error_naming_the_file(tmp_path, engine, text, msg):
    path = put(tmp_path, "bad.csv", text)
    with pytest.raises(ValueError, match=re.escape(msg)) as exc:
        read_table(path, engine=engine)
    assert "bad.csv" in str(exc.value)


def test_binary_npz_directory_and_utf16_inputs_are_value_errors_naming_them(tmp_path):
    np.savez(tmp_path / "a.npz", x=np.ones(3), y=np.zeros(3))
    cases = {
        str(tmp_path / "a.npz"): "ZIP archive",
        put(tmp_path, "blob.csv", bytes(range(256))): "binary file",
        put(tmp_path, "u16.csv", "t,y\n0,1\n".encode("utf-16")): "UTF-16",
        put(tmp_path, "latin.csv", "t,y\n0,1\n0.001,\xb5\n".encode("latin-1")): "not UTF-8",
        put(tmp_path, "fake.npy", "t,y\n0,1\n"): "not an NPY file",
        put(tmp_path, "fake.parquet", "t,y\n0,1\n"): "not a Parquet file",
        str(tmp_path): "is a directory",
        str(tmp_path / "missing.csv"): "does not exist",
    }
    for path, msg in cases.items():
        with pytest.raises(ValueError, match=msg) as exc:
            read_table(path)
        assert os.path.basename(path) in str(exc.value)


def test_read_table_checks_its_options(tmp_path):
    path = put(tmp_path, "f.csv", "y\n1\n")
    with pytest.raises(ValueError, match="engine"):
        read_table(path, engine="pandas")
    with pytest.raises(ValueError, match="missing"):
        read_table(path, missing="drop")
    with pytest.raises(TypeError, match="path"):
        read_table(3)


def test_npy_and_parquet_inputs(tmp_path):
    np.save(tmp_path / "a.npy", np.arange(6.0).reshape(3, 2))
    assert read_table(str(tmp_path / "a.npy")).data.tolist() == [[0, 1], [2, 3], [4, 5]]
    rec = np.zeros(2, dtype=[("t", float), ("y", np.float32)])
    rec["y"] = [1.5, 2.5]
    np.save(tmp_path / "r.npy", rec)
    tab = read_table(str(tmp_path / "r.npy"))
    assert tab.names == ("t", "y") and tab.column("y").tolist() == [1.5, 2.5]
    np.save(tmp_path / "c.npy", np.array(["a", "b"]))
    with pytest.raises(ValueError, match="not real numbers"):
        read_table(str(tmp_path / "c.npy"))
    import pyarrow as pa
    import pyarrow.parquet as pq

    pq.write_table(pa.table({"t": [0.0, 1.0], "y": [1.0, None]}), tmp_path / "n.parquet")
    with pytest.raises(MissingValueError, match="row 2"):
        read_table(str(tmp_path / "n.parquet"))
    assert np.isnan(read_table(str(tmp_path / "n.parquet"), missing="nan").data[1, 1])
    pq.write_table(pa.table({"s": ["a"]}), tmp_path / "s.parquet")
    with pytest.raises(ValueError, match="column 's'"):
        read_table(str(tmp_path / "s.parquet"))


# ----------------------------------------------------------------------- sampling period


def test_logger_rounding_to_microseconds_is_accepted():
    # the issue: a 3 kHz log written to microseconds (steps of 333 and 334 us) was refused
    t = np.round(np.arange(30000) / 3000, 6)
    assert set(np.round(np.diff(t) * 1e6).astype(int)) == {333, 334}
    assert time_resolution(t) == pytest.approx(1e-6)
    assert sampling_period(t) == pytest.approx(1 / 3000, rel=1e-9)


@settings(max_examples=40, deadline=None)
@given(fs=st.floats(50, 50_000), decimals=st.integers(3, 9), n=st.integers(3, 3000),
       t0=st.floats(0, 1e4))
def test_any_rounded_uniform_clock_is_accepted_and_its_step_found(fs, decimals, n, t0):
    ts = 1 / fs
    if 10.0**-decimals >= ts / 2:  # printed coarser than half a step: not a clock to accept
        return
    t = np.round(t0 + np.arange(n) * ts, decimals)
    est = sampling_period(t)
    assert abs(est - ts) <= 2 * 10.0**-decimals / (n - 1) + 1e-12 * t0 / n + 1e-15


@settings(max_examples=25, deadline=None)
@given(fs=st.floats(100, 10_000), n=st.integers(20, 2000), data=st.data())
def test_a_missing_sample_is_rejected_with_numbers_and_the_ts_hint(fs, n, data):
    t = np.round(np.arange(n) / fs, 6)
    gap = data.draw(st.integers(1, n - 2))
    t = np.delete(t, gap)
    with pytest.raises(ValueError) as exc:
        sampling_period(t)
    msg = str(exc.value)
    assert "not uniformly sampled" in msg and "--ts" in msg and "np.float64(" not in msg
    assert f"up to sample {gap}" in msg  # the largest step ends where the sample is missing


def test_sampling_period_rejections_show_numbers():
    for t, msg in [([0.0, 0.1, 0.1, 0.3], "must increase: sample 2"),
                   ([0.0, np.nan, 0.2], "not finite at sample 1"),
                   ([0.0], "at least two samples")]:
        with pytest.raises(ValueError, match=re.escape(msg)) as exc:
            sampling_period(np.array(t))
        assert "np.float64(" not in str(exc.value)
    jitter = np.arange(500) * 1e-3 + 1e-5 * np.sin(np.arange(500))
    with pytest.raises(ValueError, match="more than 0.001 of a step") as exc:
        sampling_period(jitter)
    assert "np.float64(" not in str(exc.value)


def test_too_coarse_time_stamps_say_so():
    t = np.round(np.arange(100) * 1.5e-3, 3)  # 1.5 ms steps printed in ms: 1, 2, 1, 2 ...
    with pytest.raises(ValueError, match="too coarse"):
        sampling_period(t)
    with pytest.raises(ValueError):
        sampling_period(t, resolution=0.0)


# --------------------------------------------------------------------------------- writers


floats64 = st.floats(allow_nan=True, allow_infinity=True, width=64)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.function_scoped_fixture])
@given(values=st.lists(st.tuples(floats64, floats64), min_size=1, max_size=50))
def test_csv_round_trip_is_bit_exact_with_every_engine(tmp_path_factory, values):
    a = np.array(values, dtype=float)
    folder = tmp_path_factory.mktemp("rt")
    for w in ENGINES:
        path = str(folder / f"{w}.csv")
        write_csv(path, ["a", "b"], [a[:, 0], a[:, 1]], engine=w, overwrite=True)
        raw = open(path, "rb").read()
        assert b"\r" not in raw and raw.endswith(b"\n") and raw.startswith(b"a,b\n")
        for r in ENGINES:
            back = read_table(path, engine=r).data
            np.testing.assert_array_equal(back, a)
            num = ~np.isnan(a)
            assert np.array_equal(np.signbit(back[num]), np.signbit(a[num]))  # -0.0 too


def test_write_table_follows_the_extension(tmp_path):
    cols = [np.arange(4) * 1e-3, np.array([1.0, np.nan, 3.0, 4.0])]
    for ext in OUTPUT_FORMATS:
        path = str(tmp_path / f"out{ext.upper()}")
        write_table(path, ["t", "y"], cols)
        tab = read_table(path, missing="nan")
        np.testing.assert_array_equal(tab.data, np.column_stack(cols))
    assert open(tmp_path / "out.NPY", "rb").read(6) == b"\x93NUMPY"
    assert open(tmp_path / "out.PARQUET", "rb").read(4) == b"PAR1"
    with pytest.raises(ValueError, match=r"'\.json' is not one of \.csv, \.npy, \.parquet"):
        write_table(str(tmp_path / "o.json"), ["y"], [np.ones(2)])
    with pytest.raises(ValueError, match="differ in length"):
        write_table(str(tmp_path / "o.csv"), ["a", "b"], [np.ones(2), np.ones(3)])


def test_existing_output_is_refused_in_library_words(tmp_path):
    path = str(tmp_path / "o.csv")
    write_csv(path, ["y"], [np.ones(2)])
    with pytest.raises(OutputExistsError) as exc:
        write_csv(path, ["y"], [np.zeros(2)])
    assert isinstance(exc.value, ValueError) and isinstance(exc.value, FileExistsError)
    assert "overwrite=True" in str(exc.value) and "--force" not in str(exc.value)
    assert read_table(path).data[:, 0].tolist() == [1, 1]
    write_csv(path, ["y"], [np.zeros(2)], overwrite=True)
    assert read_table(path).data[:, 0].tolist() == [0, 0]


def test_a_failed_write_leaves_no_partial_file(tmp_path):
    def boom(fh):
        fh.write("half a file")
        raise RuntimeError("disk full")

    target = tmp_path / "o.csv"
    with pytest.raises(RuntimeError):
        write_atomic(str(target), boom)
    assert os.listdir(tmp_path) == []
    target.write_text("old")
    with pytest.raises(RuntimeError):
        write_atomic(str(target), boom, overwrite=True)
    assert target.read_text() == "old" and os.listdir(tmp_path) == ["o.csv"]
    with pytest.raises(ValueError, match="directory"):
        write_atomic(str(tmp_path / "nope" / "o.csv"), boom)


def test_written_file_has_ordinary_permissions(tmp_path):
    path = tmp_path / "o.npy"
    write_table(str(path), ["y"], [np.ones(2)])
    mask = os.umask(0)
    os.umask(mask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~mask


def test_write_csv_to_text_and_binary_streams():
    import io

    for eng in ENGINES:
        t, b = io.StringIO(), io.BytesIO()
        write_csv(t, ["t", "y"], [np.array([0.0, 0.5]), np.array([1.0, np.nan])], engine=eng)
        write_csv(b, ["t", "y"], [np.array([0.0, 0.5]), np.array([1.0, np.nan])], engine=eng)
        assert t.getvalue().encode() == b.getvalue()
        lines = t.getvalue().split("\n")
        assert lines[0] == "t,y" and lines[-1] == "" and len(lines) == 4
        assert [float(v) for v in lines[2].split(",")][0] == 0.5


def test_table_column_by_position_and_select_by_position(tmp_path):
    tab = Table(("t", "a", "b"), np.array([[0.0, 1.0, 2.0], [0.5, 3.0, 4.0]]), "<m>")
    t, y, ts, column = select_signal(tab, "b", "0", None)
    assert ts == 0.5 and column == "b" and y.tolist() == [2, 4]


# ------------------------------------------------------------------------------ fuzz test

_NUM = re.compile(r"\s*[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?\s*|\s*[+-]?(inf|infinity|nan)\s*",
                  re.I)


def _reference_rows(raw: bytes, ncol: int):
    """The data rows of a file that the reader accepted, derived independently: every line
    after the header that is not a comment, up to the last non-blank one, is one row; a row's
    numbers are its fields under one of the separators/decimal marks (the first consistent
    one).  Returns the candidate row lists (one per separator choice)."""
    text = raw.decode("utf-8")
    if text.startswith("\ufeff"):
        text = text[1:]
    lines = [ln[:-1] if ln.endswith("\r") else ln for ln in text.split("\n")]
    while lines and not lines[-1].strip():
        lines.pop()
    content = [i for i, ln in enumerate(lines) if ln.strip() and not ln.strip().startswith("#")]
    if not content:
        return []
    c0 = content[0]
    comments = [i for i in range(c0) if lines[i].strip().startswith("#")]
    keep = comments[-1] + 1 if comments else 0  # blank lines after the last comment
    bodies = {  # headerless: those blank lines are missing samples; with a header: not
        0: [ln for ln in lines[keep:] if not ln.strip().startswith("#")],
        1: [ln for ln in lines[c0 + 1:] if not ln.strip().startswith("#")],
    }
    out = []
    for sep, dec in ((",", "."), (";", "."), ("\t", "."), (";", ","), ("\t", ",")):
        for body in bodies.values():  # headerless or with a header
            rows, ok = [], True
            for ln in body:
                fields = ln.split(sep) if ln.strip() else [""] * ncol
                if len(fields) != ncol:
                    ok = False
                    break
                row = []
                for f in fields:
                    f = f.strip()
                    if len(f) >= 2 and f[0] == f[-1] == '"':
                        f = f[1:-1].strip()
                    if not f:
                        row.append(math.nan)
                    elif _NUM.fullmatch(f.replace(",", ".") if dec == "," else f):
                        row.append(float(f.replace(",", ".") if dec == "," else f))
                    else:
                        ok = False
                        break
                if not ok:
                    break
                rows.append(row)
            if ok:
                out.append(rows)
    return out


def _check_reader(path, raw):
    for engine in ENGINES:
        try:
            tab = read_table(path, engine=engine, missing="nan")
        except ValueError:
            continue
        assert tab.data.ndim == 2 and tab.data.shape[1] == len(tab.names)
        cands = _reference_rows(raw, len(tab.names))
        got = tab.data
        assert any(len(c) == got.shape[0] and np.array_equal(np.array(c).reshape(got.shape),
                                                             got, equal_nan=True)
                   for c in cands), (engine, raw[:200], got[:5])


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(raw=st.binary(max_size=300) | st.text(
    alphabet=st.sampled_from(list("0123456789.,;\t\n\r #\"e+-naifty ") + ["\ufeff"]),
    max_size=200).map(lambda s: s.encode("utf-8")))
def test_fuzz_random_bytes_give_a_value_error_or_exactly_the_rows(tmp_path, raw):
    path = put(tmp_path, "fuzz.csv", raw)
    _check_reader(path, raw)


@st.composite
def csv_files(draw):
    ncol = draw(st.integers(1, 3))
    nrow = draw(st.integers(1, 8))
    data = np.array(draw(st.lists(st.lists(st.floats(-1e6, 1e6, allow_nan=False), min_size=ncol,
                                           max_size=ncol), min_size=nrow, max_size=nrow)))
    sep, dec = draw(st.sampled_from([(",", "."), (";", "."), ("\t", "."), (";", ",")]))
    header = draw(st.booleans()) or dec == ","
    names = [f"c{i}" for i in range(ncol)]
    eol = draw(st.sampled_from(["\n", "\r\n"]))
    cells = [[repr(float(v)).replace(".", dec) for v in row] for row in data]
    return dict(ncol=ncol, data=data, sep=sep, dec=dec, header=header, names=names, eol=eol,
                cells=cells, comment=draw(st.booleans()), bom=draw(st.booleans()))


def _render(f, cells=None, sep=None):
    cells = f["cells"] if cells is None else cells
    sep = f["sep"] if sep is None else sep
    lines = ["# a logger's note"] if f["comment"] else []
    if f["header"]:
        lines.append(sep.join(f["names"]))
    lines += [sep.join(r) for r in cells]
    text = f["eol"].join(lines) + f["eol"]
    return ("\ufeff" if f["bom"] else "") + text


@settings(max_examples=80, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(f=csv_files(), data=st.data())
def test_fuzz_mutated_files_never_shift_or_drop_a_sample(tmp_path, f, data):
    n, k = f["data"].shape
    first = (1 if f["comment"] else 0) + (1 if f["header"] else 0) + 1  # line of row 0
    i = data.draw(st.integers(0, n - 1))
    j = data.draw(st.integers(0, k - 1))
    kind = data.draw(st.sampled_from(["none", "blank", "delete", "duplicate", "junk",
                                      "separators", "one_separator"]))
    cells = [list(r) for r in f["cells"]]
    sep, junk = f["sep"], ""
    expect = f["data"].copy()
    if kind == "blank":
        cells[i][j] = ""
        expect[i, j] = np.nan
    elif kind == "delete":
        del cells[i][j]
    elif kind == "duplicate":
        cells[i].insert(j, cells[i][j])
    elif kind == "junk":
        junk = data.draw(st.text(alphabet=list("0123456789.,;\t #\"ex-"), min_size=1,
                                 max_size=4))
        pos = data.draw(st.integers(0, len(cells[i][j])))
        cells[i][j] = cells[i][j][:pos] + junk + cells[i][j][pos:]
    elif kind == "separators" and f["dec"] == ".":
        sep = data.draw(st.sampled_from([",", ";", "\t"]))
    text = _render(f, cells, sep)
    if kind == "one_separator" and k > 1:
        lines = text.split(f["eol"])
        row_line = first - 1
        other = {",": ";", ";": "\t", "\t": ","}[sep]
        lines[row_line + i] = lines[row_line + i].replace(sep, other, 1)
        text = f["eol"].join(lines)
    raw = text.encode("utf-8")
    path = put(tmp_path, "m.csv", raw)
    for engine in ENGINES:
        try:
            got = read_table(path, engine=engine, missing="nan").data
        except ValueError:
            assert kind not in ("none", "blank", "separators") or (
                kind == "blank" and n == 1 and k == 1), (engine, kind, text)
            continue
        if (kind in ("delete", "duplicate", "one_separator") and not (f["header"] or n > 1)
                or kind == "junk" and (set(junk) & set(",;\t#\"") or (
                    not f["header"] and i == 0))):  # (junk may make the first line a header)
            # a single headerless line is a table of its own; junk with a separator, a
            # comment mark or a quote may make another valid table: then it must be exactly
            # the one the rules read
            _check_reader(path, raw)
            continue
        if kind in ("none", "separators", "blank"):
            if kind == "blank" and k == 1 and i == n - 1:  # a trailing blank line is no row
                expect_ = expect[:-1]
            else:
                expect_ = expect
            np.testing.assert_array_equal(got, expect_)
        elif kind in ("delete", "duplicate", "one_separator") and k > 1:
            pytest.fail(f"a ragged line was accepted ({engine}, {kind}): {text!r}")
        else:
            # whatever the mutated field became, every other sample is where it was
            assert got.shape == expect.shape or (kind == "delete" and k == 1 and i == n - 1
                                                 and got.shape[0] == n - 1), (engine, text)
            keep = np.ones(got.shape[0], bool)
            if i < got.shape[0]:
                keep[i] = False
            np.testing.assert_array_equal(got[keep], expect[: got.shape[0]][keep])
        with pytest.raises(MissingValueError) if np.isnan(got).any() else _nothing():
            try:
                read_table(path, engine=engine)
            except MissingValueError as exc:
                bad = int(np.flatnonzero(np.isnan(got).any(axis=1))[0])
                assert exc.line == first + bad
                raise


class _nothing:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


@pytest.mark.parametrize("ts", [2e-4, 1e-3, 0.1, 1 / 3000, 1 / 48000])
@pytest.mark.parametrize("t0", [0.0, 12.5, 1e6])
def test_the_step_of_an_exact_grid_is_the_step_it_was_written_with(ts, t0):
    # the least-squares step of t0 + k*ts carries rounding in its last bits; what is returned
    # (and shown in messages) is the grid's own step to within the rounding of the stamps
    t = t0 + np.arange(2000) * ts
    got = sampling_period(t)
    assert abs(got - ts) <= 8 * np.finfo(float).eps * abs(t[-1]) / 1999
    if ts in (2e-4, 1e-3, 0.1):
        assert got == ts
