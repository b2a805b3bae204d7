"""Files larger than memory: the readers in pieces equal the whole-file readers (values and
errors), the streamed ``orthodiff differentiate`` / ``bearing monitor`` equal the in-memory
runs (numbers, warm-up NaNs, summaries), memory does not grow with the file, and an error or
Ctrl-C leaves no output behind."""

from __future__ import annotations

import json
import os
import tracemalloc

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

import orthodiff as od
from orthodiff.cli import build_parser, main
from orthodiff.cli.differentiate import run_streamed
from orthodiff.detection import BearingSimulator, fit_bearing_model
from orthodiff.detection.bearing import RecordCheck, check_record, monitor_chunks
from orthodiff.detection.readers import write_parquet
from orthodiff.io import (
    PeriodCheck,
    open_table,
    read_table,
    sampling_period,
    write_table,
)

SETTINGS = settings(max_examples=25, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def outcome(fn):
    """The value of ``fn()`` or its error message."""
    try:
        return ("ok", fn())
    except ValueError as exc:
        return ("error", str(exc))


def splits(draw, n, max_pieces=6):
    cuts = sorted(draw(st.lists(st.integers(0, n), max_size=max_pieces)))
    return [0, *cuts, n]


# ------------------------------------------------------------------ the time column


@st.composite
def time_columns(draw):
    n = draw(st.sampled_from([2, 3, 50, 65_535, 65_536, 65_537, 150_001]))
    ts = draw(st.sampled_from([1e-4, 2e-4, 1 / 3000, 0.5, 7.0]))
    t0 = draw(st.sampled_from([0.0, 12.5, 1e6]))
    t = t0 + np.arange(n) * ts
    kind = draw(st.sampled_from(["exact", "printed", "jitter", "gap", "down", "nan"]))
    if kind == "printed":
        t = np.round(t, 6)
    elif kind == "jitter":
        rng = np.random.default_rng(draw(st.integers(0, 99)))
        t = t + rng.uniform(-1, 1, n) * ts * draw(st.sampled_from([1e-5, 1e-2]))
    elif n > 2:
        k = draw(st.integers(1, n - 1))
        if kind == "gap":
            t[k:] += ts * draw(st.sampled_from([0.5, 3.0]))
        elif kind == "down":
            t[k] = t[k - 1]
        else:
            t[k] = np.nan
    return t, splits(draw, n), splits(draw, n)


@SETTINGS
@given(time_columns())
def test_period_check_in_pieces_reaches_the_verdict_of_sampling_period(case):
    t, first, second = case

    def pieces():
        check = PeriodCheck()
        for a, b in zip(first, first[1:]):
            check.add(t[a:b])
        for a, b in zip(second, second[1:]):
            check.add_residual(t[a:b])
        return check.result()

    whole = outcome(lambda: sampling_period(t))
    assert outcome(pieces) == whole  # the same step to the bit, or the same message


# --------------------------------------------------------------------- the readers


@st.composite
def csv_files(draw):
    n = draw(st.integers(1, 40))
    sep = draw(st.sampled_from([",", ";", "\t"]))
    comma = sep != "," and draw(st.booleans())
    header = draw(st.booleans())
    rng = np.random.default_rng(draw(st.integers(0, 999)))
    rows = [[f"{v:.6g}".replace(".", ",") if comma else repr(float(v)) for v in r]
            for r in rng.normal(size=(n, 2))]
    lines = [sep.join(r) for r in rows]
    for _ in range(draw(st.integers(0, 3))):  # blanks, comments, blank fields, junk
        k = draw(st.integers(0, len(lines)))
        what = draw(st.sampled_from(["blank", "comment", "field", "junk", "quoted"]))
        if what == "blank":
            lines.insert(k, "")
        elif what == "comment":
            lines.insert(k, "# note")
        elif k < len(lines) and len(lines[k].split(sep)) == 2:
            f = lines[k].split(sep)
            f[draw(st.integers(0, 1))] = {"field": "", "junk": "abc",
                                          "quoted": f'"{f[0]}"'}[what]
            lines[k] = sep.join(f)
    if header:
        lines.insert(0, sep.join(["t", "y"]))
    if draw(st.booleans()):
        lines.insert(0, "# a comment line")
    end = draw(st.sampled_from(["\n", "\r\n"]))
    tail = draw(st.sampled_from(["", end, end + end]))
    return end.join(lines) + tail


@SETTINGS
@given(text=csv_files(), rows=st.integers(1, 50), missing=st.sampled_from(["raise", "nan"]),
       engine=st.sampled_from(["pyarrow", "numpy"]))
def test_csv_read_in_pieces_equals_the_whole_file(tmp_path, text, rows, missing, engine):
    path = tmp_path / "s.csv"
    path.write_bytes(text.encode())
    whole = outcome(lambda: read_table(path, missing=missing).data)
    part = outcome(lambda: np.concatenate(
        list(open_table(path, missing=missing, engine=engine).chunks(rows))))
    assert part[0] == whole[0], (part, whole)
    if whole[0] == "ok":
        assert np.array_equal(part[1], whole[1], equal_nan=True)
    else:
        assert part[1] == whole[1]


@SETTINGS
@given(n=st.integers(1, 300), rows=st.integers(1, 400), ncol=st.integers(1, 3),
       null=st.booleans())
def test_npy_and_parquet_read_in_pieces_equal_the_whole_file(tmp_path, n, rows, ncol, null):
    data = np.random.default_rng(n).normal(size=(n, ncol))
    np.save(tmp_path / "a.npy", data)
    write_table(tmp_path / "a.parquet", [f"c{i}" for i in range(ncol)], list(data.T),
                overwrite=True)
    for name in ("a.npy", "a.parquet"):
        got = np.concatenate(list(open_table(tmp_path / name).chunks(rows)))
        assert np.array_equal(got, read_table(tmp_path / name).data)
    if null:  # a Parquet null: the same row in the same words
        import pyarrow as pa
        import pyarrow.parquet as pq

        k = n // 2
        col = pa.array([None if i == k else float(v) for i, v in enumerate(data[:, 0])])
        pq.write_table(pa.table({"y": col}), tmp_path / "n.parquet")
        whole = outcome(lambda: read_table(tmp_path / "n.parquet").data)
        part = outcome(lambda: list(open_table(tmp_path / "n.parquet").chunks(rows)))
        assert whole[0] == part[0] == "error" and whole[1] == part[1]


def npy_layouts():
    rng = np.random.default_rng(3)
    rec = np.zeros(500, dtype=[("t", "<f8"), ("y", "<i4")])
    rec["t"], rec["y"] = np.arange(500) * 1e-3, np.arange(500) * 3
    return {"c": rng.normal(size=(500, 3)), "fortran": np.asfortranarray(rng.normal(size=(500, 3))),
            "1d": rng.normal(size=500), "int16": np.arange(1500, dtype=np.int16).reshape(500, 3),
            "big-endian": rng.normal(size=(500, 2)).astype(">f8"), "structured": rec}


@pytest.mark.parametrize("layout", sorted(npy_layouts()))
def test_every_npy_layout_read_in_pieces_equals_the_whole_file(tmp_path, layout):
    np.save(tmp_path / "a.npy", npy_layouts()[layout])
    whole = read_table(tmp_path / "a.npy").data
    tab = open_table(tmp_path / "a.npy")
    for rows in (1, 7, 500, 800):
        assert np.array_equal(np.concatenate(list(tab.chunks(rows))), whole)
        last = np.concatenate(list(tab.chunks(rows, columns=[len(tab.names) - 1])))
        assert np.array_equal(last[:, 0], whole[:, -1])


def test_chunks_select_columns_and_refuse_a_bad_size(tmp_path):
    np.save(tmp_path / "a.npy", np.arange(12.0).reshape(4, 3))
    tab = open_table(tmp_path / "a.npy")
    assert [c.tolist() for c in tab.chunks(3, columns=[2, 0])] == [[[2, 0], [5, 3], [8, 6]],
                                                                 [[11, 9]]]
    with pytest.raises(ValueError, match="rows=0 must be a positive"):
        next(tab.chunks(0))


# ----------------------------------------------------- differentiate: streamed == whole


def tables(tmp_path, n, kind, seed=0, ts=1e-3, nans=()):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * ts
    y = np.sin(40 * t) + 0.01 * rng.normal(size=n)
    y[list(nans)] = np.nan
    path = tmp_path / f"in.{kind}"
    if kind == "npy":
        np.save(path, np.column_stack([t, y]))
    else:
        write_table(path, ["t", "y"], [t, y], overwrite=True)
    return path


REALISATIONS = {
    "fir": ["--family", "jacobi", "--alpha", "3", "--beta", "3"],
    "iir": ["--family", "laguerre", "--alpha", "3", "--realization", "iir"],
    "svf": ["--family", "laguerre", "--alpha", "3", "--realization", "svf"],
    "recursive": ["--family", "jacobi", "--alpha", "3", "--beta", "3", "--realization",
                  "recursive", "--lsb", "1e-4"],
}


def same_table(a, b):
    assert a.shape == b.shape
    assert np.array_equal(np.isnan(a), np.isnan(b))  # the warm-up NaNs where they were
    ok = ~np.isnan(a)
    scale = max(1.0, float(np.max(np.abs(a[ok])))) if ok.any() else 1.0
    assert np.max(np.abs(a[ok] - b[ok]), initial=0.0) <= 1e-12 * scale


@settings(max_examples=25, deadline=None, phases=[Phase.explicit, Phase.reuse, Phase.generate],
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(n=st.integers(40, 2000), rows=st.integers(16, 2500),
       kind=st.sampled_from(["csv", "npy", "parquet"]),
       out=st.sampled_from(["csv", "npy", "parquet"]),
       real=st.sampled_from(sorted(REALISATIONS)), by_ts=st.booleans(),
       nans=st.lists(st.integers(0, 1999), max_size=3))
def test_streamed_differentiate_equals_the_in_memory_run(tmp_path, capsys, n, rows, kind, out,
                                                         real, by_ts, nans):
    src = tables(tmp_path, n, kind, seed=n, nans=[k for k in nans if k < n])
    cols = ["--column", "1" if kind == "npy" else "y"]
    if nans:
        cols += ["--nan-policy", "propagate"]
    cols += ["--ts", "1e-3"] if by_ts else ["--time-column", "0" if kind == "npy" else "t"]
    args = ["differentiate", src, "--cutoff", "300", *REALISATIONS[real], *cols, "--json",
            "--force"]
    for name in (f"m.{out}", f"s.{out}"):  # (tmp_path is shared by the examples)
        if (tmp_path / name).exists():
            os.remove(tmp_path / name)
    whole = run(capsys, *args, "-o", tmp_path / f"m.{out}", "--in-memory")
    part = run(capsys, *args, "-o", tmp_path / f"s.{out}", "--chunk-rows", rows)
    assert part[0] == whole[0]
    if whole[0] != 0:  # e.g. a window longer than the record: the same message
        assert part[2] == whole[2]
        assert not (tmp_path / f"s.{out}").exists()
        return
    s_whole, s_part = json.loads(whole[1]), json.loads(part[1])
    s_part.pop("streamed")
    s_whole.pop("output"), s_part.pop("output")
    assert s_part == s_whole
    same_table(read_table(tmp_path / f"m.{out}").data, read_table(tmp_path / f"s.{out}").data)


def test_streamed_csv_on_stdout_equals_the_in_memory_csv(tmp_path, capsys):
    src = tables(tmp_path, 2000, "parquet")
    args = ["differentiate", src, "--cutoff", "300", "--normalize", "doe"]
    code1, out1, _ = run(capsys, *args, "--in-memory")
    code2, out2, _ = run(capsys, *args, "--chunk-rows", "333")
    assert code1 == code2 == 0
    assert out1 == out2  # byte for byte


def test_streamed_nan_and_blank_field_errors_name_the_same_sample(tmp_path, capsys):
    t = np.arange(500) * 1e-3
    y = np.sin(t)
    y[[300, 420]] = np.nan
    write_table(tmp_path / "nan.csv", ["t", "y"], [t, y])
    args = ["differentiate", tmp_path / "nan.csv", "--cutoff", "300", "-o",
            tmp_path / "out.npy"]
    whole = run(capsys, *args, "--in-memory")
    part = run(capsys, *args, "--chunk-rows", "64")
    assert whole[0] == part[0] == 1 and whole[2] == part[2]
    assert "at sample 300" in part[2] and "2 of 500" in part[2]
    lines = (tmp_path / "nan.csv").read_text().splitlines()
    lines[450] = lines[450].split(",")[0] + ","
    (tmp_path / "blank.csv").write_text("\n".join(lines) + "\n")
    args[1] = tmp_path / "blank.csv"
    whole = run(capsys, *args, "--in-memory")
    part = run(capsys, *args, "--chunk-rows", "64")
    assert whole[0] == part[0] == 1 and whole[2] == part[2]
    assert "line 451" in part[2]
    assert os.listdir(tmp_path) == [] or sorted(os.listdir(tmp_path)) == ["blank.csv",
                                                                        "nan.csv"]


BIG = 10_000_000  # 80 MB of float64: over the 64 MiB limit, streamed by default


def big_case(tmp_path, kind):
    y = np.sin(np.arange(BIG) * 1e-4)
    if kind == "npy":
        np.save(tmp_path / "big.npy", y)
    else:
        import pyarrow as pa
        import pyarrow.parquet as pq

        pq.write_table(pa.table({"y": y}), tmp_path / "big.parquet", row_group_size=1 << 20)
    d = od.design("jacobi", cutoff=300.0, ts=1e-4, order=1, alpha=3, beta=3)
    f = d.discretize(1e-4, order=1, method="midpoint", tol=1e-4, normalize="poly")
    return f, f.apply(y)


@pytest.mark.parametrize("kind", ["npy", "parquet"])
def test_a_1e7_sample_file_streams_to_the_numpy_result(tmp_path, capsys, kind):
    f, expected = big_case(tmp_path, kind)
    code, out, _ = run(capsys, "differentiate", tmp_path / f"big.{kind}", "--ts", "1e-4",
                       "--cutoff", "300", "--alpha", "3", "--beta", "3", "-o",
                       tmp_path / "d.npy", "--json")
    s = json.loads(out)
    assert code == 0 and s["streamed"] and s["samples"] == BIG and s["window"] == f.window
    got = np.load(tmp_path / "d.npy", mmap_mode="r")
    assert got.shape == (BIG, 3)
    same_table(np.asarray(got[:, 2]), expected)


def streamed_peak(tmp_path, n) -> int:
    path = tmp_path / f"y{n}.npy"
    np.save(path, np.sin(np.arange(n) * 1e-3))
    a = build_parser().parse_args(["differentiate", "--ts", "1e-3", "--cutoff", "300",
                                   "--chunk-rows", str(1 << 17)])
    tracemalloc.start()
    try:
        run_streamed(a, str(path), str(tmp_path / f"d{n}.npy"))
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_memory_of_the_streamed_run_does_not_grow_with_the_file(tmp_path):
    small = streamed_peak(tmp_path, 1_000_000)
    large = streamed_peak(tmp_path, 4_000_000)
    # a run in memory would hold >= 3 x 8 bytes per sample (96 MB for the large file);
    # the streamed run holds a few pieces of 2**17 rows, whatever the length
    assert large < 1.25 * small + (1 << 20)
    assert large < 40 << 20


# ------------------------------------------------ refusals, and nothing left behind


def test_an_error_or_ctrl_c_in_the_stream_leaves_no_output(tmp_path, monkeypatch):
    src = tables(tmp_path, 5000, "npy")
    a = build_parser().parse_args(["differentiate", "--cutoff", "300", "--chunk-rows",
                                   "1000", "--time-column", "0", "--column", "1"])
    from orthodiff.discrete.fir import FIRStream

    calls = {"n": 0}
    real = FIRStream.process

    def interrupted(self, chunk):
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt
        return real(self, chunk)

    monkeypatch.setattr(FIRStream, "process", interrupted)
    for out in ("out.csv", "out.npy", "out.parquet"):
        calls["n"] = 0
        with pytest.raises(KeyboardInterrupt):
            run_streamed(a, str(src), str(tmp_path / out))
        assert sorted(os.listdir(tmp_path)) == ["in.npy"]  # no output, no temporary file


def test_an_existing_output_is_refused_without_force(tmp_path, capsys):
    src = tables(tmp_path, 3000, "parquet")
    out = tmp_path / "out.parquet"
    out.write_bytes(b"keep")
    args = ["differentiate", src, "--cutoff", "300", "--chunk-rows", "500", "-o", out]
    code, _, err = run(capsys, *args)
    assert code == 1 and "exists" in err and "--force" in err and out.read_bytes() == b"keep"
    code, _, err = run(capsys, *args, "--force")
    assert code == 0 and read_table(out).data.shape == (3000, 3)
    code, _, err = run(capsys, "differentiate", src, "--cutoff", "300", "--chunk-rows", "500",
                       "-o", src, "--force")
    assert code == 1 and "is the input file" in err


@pytest.mark.parametrize("name, content, words", [
    ("text.npy", b"t,y\n0,1\n", "is not an NPY file"),
    ("junk.parquet", b"\x00garbage\x00", "is not a Parquet file"),
    ("trunc.parquet", b"PAR1" + b"\x00" * 20, "cannot read"),
])
def test_a_file_that_is_not_what_its_extension_says_is_one_line(tmp_path, capsys, name,
                                                               content, words):
    (tmp_path / name).write_bytes(content)
    code, out, err = run(capsys, "differentiate", tmp_path / name, "--cutoff", "300",
                         "--chunk-rows", "100", "-o", tmp_path / "out.npy")
    assert code == 1 and words in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out.npy").exists()


def test_a_missing_column_and_a_non_uniform_time_column_are_refused(tmp_path, capsys):
    src = tables(tmp_path, 1000, "csv")
    code, _, err = run(capsys, "differentiate", src, "--cutoff", "300", "--chunk-rows", "100",
                       "--column", "z", "-o", tmp_path / "o.npy")
    assert code == 1 and "column 'z' is not in" in err
    t = np.arange(1000) * 1e-3
    t[500:] += 0.01
    write_table(tmp_path / "gap.csv", ["t", "y"], [t, np.sin(t)])
    code, _, err = run(capsys, "differentiate", tmp_path / "gap.csv", "--cutoff", "300",
                       "--chunk-rows", "100", "-o", tmp_path / "o.npy")
    assert code == 1 and "not uniformly sampled" in err and "--in-memory" in err
    assert not (tmp_path / "o.npy").exists()
    code, _, err = run(capsys, "differentiate", tmp_path / "gap.csv", "--cutoff", "300",
                       "--in-memory", "-o", tmp_path / "o.npy")  # the stamps, in memory
    assert code == 0 and "on the stamps" in err


def test_a_non_uniform_file_streamed_for_its_size_is_read_whole_on_its_stamps(
        tmp_path, capsys, monkeypatch):
    # a file over the streaming size with a non-uniform time column: the stamps need the whole
    # record, so it is read whole (said on stderr), with the result of --in-memory
    import orthodiff.cli.differentiate as cd

    t = np.arange(1000) * 1e-3
    t[500:] += 0.01
    write_table(tmp_path / "gap.csv", ["t", "y"], [t, np.sin(t)])
    monkeypatch.setattr(cd, "STREAM_BYTES", 100)
    code, _, err = run(capsys, "differentiate", tmp_path / "gap.csv", "--cutoff", "300",
                       "-o", tmp_path / "a.npy")
    assert code == 0 and "reading the whole record" in err and "on the stamps" in err
    code, _, err = run(capsys, "differentiate", tmp_path / "gap.csv", "--cutoff", "300",
                       "--in-memory", "-o", tmp_path / "b.npy")
    assert code == 0 and "reading the whole record" not in err
    a, b = np.load(tmp_path / "a.npy"), np.load(tmp_path / "b.npy")
    assert a.shape == (1000, 3) and np.array_equal(a, b, equal_nan=True)


def test_progress_options_parse_and_a_short_run_draws_nothing(tmp_path, capsys):
    src = tables(tmp_path, 2000, "npy")
    for flag in ("--progress", "--no-progress"):
        code, _, err = run(capsys, "differentiate", src, "--cutoff", "300", "--time-column",
                           "0", "--column", "1", "--chunk-rows", "100", flag, "-o",
                           tmp_path / "o.npy", "--force")
        assert code == 0 and "differentiate" not in err  # the bar waits two seconds


# ------------------------------------------------------------------ bearing monitor


@pytest.fixture(scope="module")
def bearing_model():
    sim = BearingSimulator()
    m = fit_bearing_model(sim.simulate(0.25, seed=0).channel(), sim.ts, rpm=sim.rpm)
    return sim, m.calibrate(sim.simulate(1.0, seed=1).channel())


@st.composite
def vibration(draw):
    rng = np.random.default_rng(draw(st.integers(0, 99)))
    n = draw(st.integers(1, 3000))
    y = rng.normal(size=n) * draw(st.sampled_from([1e-3, 1.0, 1e4]))
    kind = draw(st.sampled_from(["live", "zero", "const", "stuck", "clip", "nan", "flat"]))
    if kind == "zero":
        y[:] = 0
    elif kind == "const":
        y[:] = 2.5
    elif kind == "stuck":
        y = rng.choice([0.0, 1.0, 3.0], size=n)
    elif kind == "clip":
        y = np.clip(y, -np.std(y), np.std(y))
    elif kind == "nan":
        y[draw(st.integers(0, n - 1))] = np.nan
    elif kind == "flat":
        y = 1e6 + y * 1e-12
    return y, splits(draw, n, 8)


@SETTINGS
@given(vibration())
def test_record_check_in_pieces_gives_the_reason_of_check_record(case):
    y, cuts = case
    check = RecordCheck()
    for a, b in zip(cuts, cuts[1:]):
        check.add(y[a:b])
    assert check.reason() == check_record(y)


@settings(max_examples=10, deadline=None)
@given(fault=st.sampled_from([None, "outer-race", "ball"]), pieces=st.integers(1, 9),
       seed=st.integers(0, 50))
def test_monitor_in_pieces_gives_the_verdict_of_monitor(bearing_model, fault, pieces, seed):
    sim, m = bearing_model
    y = sim.simulate(0.3, fault=fault, seed=seed).channel()
    whole = m.monitor(y).to_dict()
    part = monitor_chunks(m, np.array_split(y, pieces), ts=sim.ts)
    assert part.pop("samples") == y.size
    mean_w, mean_p = whole.pop("mean"), part.pop("mean")
    assert part == whole
    assert abs(mean_p - mean_w) <= 1e-12 * abs(mean_w)


def test_bearing_monitor_of_a_file_in_pieces_equals_the_whole_record(tmp_path, capsys,
                                                                    bearing_model):
    sim, m = bearing_model
    (tmp_path / "m.json").write_text(m.to_json())
    write_parquet(tmp_path / "r.parquet", sim.simulate(0.5, fault="inner-race", seed=5))
    args = ["bearing", "monitor", tmp_path / "r.parquet", "--model", tmp_path / "m.json",
            "--json"]
    c1, o1, _ = run(capsys, *args)
    c2, o2, _ = run(capsys, *args, "--chunk-rows", "777", "--progress")
    assert c1 == c2 == 0
    d1, d2 = json.loads(o1), json.loads(o2)
    assert d1.pop("mean") == pytest.approx(d2.pop("mean"), rel=1e-12) and d1 == d2
    y = sim.simulate(0.5, seed=6).channel()
    y[1000] = np.inf
    np.save(tmp_path / "r.npy", y)  # NPY: new for monitor, read in pieces, at the model's ts
    code, out, err = run(capsys, "bearing", "monitor", tmp_path / "r.npy", "--model",
                         tmp_path / "m.json", "--fs", "10000")
    assert code == 1 and "does not match the model's" in err
    code, out, _ = run(capsys, "bearing", "monitor", tmp_path / "r.npy", "--model",
                       tmp_path / "m.json", "--json")
    d = json.loads(out)
    assert code == 3 and d["verdict"] == "invalid"
    assert d["reason"].startswith("1 of 6000 samples are NaN or inf (first at sample 1000")


def test_bearing_monitor_reads_a_csv_with_a_header_by_channel(tmp_path, capsys, bearing_model):
    sim, m = bearing_model
    (tmp_path / "m.json").write_text(m.to_json())
    y = sim.simulate(0.5, fault="ball", seed=8).channel()
    write_table(tmp_path / "r.csv", ["t", "DE"], [np.arange(y.size) * sim.ts, y])
    code, out, _ = run(capsys, "bearing", "monitor", tmp_path / "r.csv", "--model",
                       tmp_path / "m.json", "--json")
    d = json.loads(out)
    whole = m.monitor(y).to_dict()
    assert code == 0 and d["verdict"] == whole["verdict"] == "fault"
    assert d["first_alarm"] == whole["first_alarm"] and d["max"] == whole["max"]
