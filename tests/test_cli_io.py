"""The command line's files: outputs follow -o (CSV/NPY/Parquet/stdout), never overwrite an
input (also through links, whatever --force says), blank fields and logger time stamps."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

import orthodiff as od
from orthodiff.cli import main
from orthodiff.io import read_table


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def signal_csv(path, n=400, ts=1e-3, decimals=None, blank=None):
    t = np.arange(n) * ts
    if decimals is not None:
        t = np.round(t, decimals)
    y = 3 * t**2 + 1
    lines = ["t,y"] + [f"{a!r},{b!r}" for a, b in zip(t.tolist(), y.tolist())]
    if blank is not None:
        lines[1 + blank] = lines[1 + blank].split(",")[0] + ","
    path.write_text("\n".join(lines) + "\n")
    return t, y


ARGS = ["--cutoff", "300", "--normalize", "doe"]


# ------------------------------------------------------------------- never onto an input


@pytest.mark.parametrize("link", ["symlink", "hardlink", "relative"])
def test_differentiate_refuses_to_write_onto_its_input_even_with_force(tmp_path, capsys,
                                                                       monkeypatch, link):
    src = tmp_path / "sig.csv"
    signal_csv(src)
    before = src.read_bytes()
    if link == "symlink":
        out = tmp_path / "out.csv"
        out.symlink_to(src)
    elif link == "hardlink":
        out = tmp_path / "out.csv"
        os.link(src, out)
    else:
        monkeypatch.chdir(tmp_path)
        out = "./sub/../sig.csv"
        (tmp_path / "sub").mkdir()
    code, _, err = run(capsys, "differentiate", src, *ARGS, "-o", out, "--force")
    assert code == 1 and "is the input file" in err and "--force never" in err
    assert src.read_bytes() == before


def test_bearing_fit_and_monitor_refuse_to_write_onto_an_input(tmp_path, capsys):
    rec = tmp_path / "rec.csv"
    rec.write_text("1,2\n")
    link = tmp_path / "model.json"
    link.symlink_to(rec)
    code, _, err = run(capsys, "bearing", "fit", rec, "-o", link, "--force")
    assert code == 1 and "is the input file" in err and rec.read_text() == "1,2\n"
    model = tmp_path / "m.json"
    model.write_text("{}")
    plot = tmp_path / "p.png"
    os.link(model, plot)
    code, _, err = run(capsys, "bearing", "monitor", "--model", model, "--plot", plot,
                       "--force")
    assert code == 1 and "is the input file" in err and model.read_text() == "{}"


def test_bearing_fit_writes_the_model_and_refuses_an_existing_one(tmp_path, capsys):
    out = tmp_path / "m.json"
    code, stdout, err = run(capsys, "bearing", "fit", "-o", out, "--json")
    assert code == 0, err
    assert json.loads(stdout)["model"] == str(out)
    assert json.loads(out.read_text())["type"]
    code, _, err = run(capsys, "bearing", "fit", "-o", out)
    assert code == 1 and "exists" in err and "--force" in err
    assert os.listdir(tmp_path) == ["m.json"]  # no temporary file left behind


def test_design_c_export_writes_nothing_when_one_file_exists(tmp_path, capsys):
    (tmp_path / "d.h").write_text("keep")
    code, _, err = run(capsys, "design", "--ts", "2e-4", "--cutoff", "2010.6", "--export", "c",
                       "--name", "d", "-o", tmp_path)
    assert code == 1 and "exists" in err
    assert sorted(os.listdir(tmp_path)) == ["d.h"] and (tmp_path / "d.h").read_text() == "keep"


def test_library_refusal_is_translated_to_the_force_option(tmp_path, capsys):
    src = tmp_path / "sig.csv"
    signal_csv(src)
    out = tmp_path / "o.csv"
    out.write_text("old")
    code, _, err = run(capsys, "differentiate", src, *ARGS, "-o", out)
    assert code == 1 and "pass --force" in err and "overwrite=True" not in err
    assert out.read_text() == "old"
    assert run(capsys, "differentiate", src, *ARGS, "-o", out, "--force")[0] == 0
    assert read_table(str(out)).names == ("time", "signal", "estimate")


# ------------------------------------------------------------------- output follows -o


def _expected(t, y):
    f = od.design("jacobi", cutoff=300, ts=1e-3).discretize(1e-3, order=1, normalize="doe")
    return f.apply(y)


@pytest.mark.parametrize("ext, magic", [(".csv", b"time,signal,estimate\n"),
                                        (".npy", b"\x93NUMPY"), (".parquet", b"PAR1")])
def test_output_format_follows_the_extension(tmp_path, capsys, ext, magic):
    src = tmp_path / "sig.csv"
    t, y = signal_csv(src)
    out = tmp_path / f"o{ext}"
    code, _, err = run(capsys, "differentiate", src, *ARGS, "-o", out)
    assert code == 0, err
    assert out.read_bytes().startswith(magic)
    tab = read_table(str(out), missing="nan")
    np.testing.assert_array_equal(tab.data[:, 0], t)
    np.testing.assert_array_equal(tab.data[:, 1], y)
    np.testing.assert_allclose(tab.data[:, 2], _expected(t, y), rtol=1e-12, equal_nan=True)
    if ext == ".csv":
        assert b"\r" not in out.read_bytes()


def test_unknown_output_extension_is_refused_before_the_work(tmp_path, capsys):
    src = tmp_path / "sig.csv"
    signal_csv(src)
    code, _, err = run(capsys, "differentiate", src, *ARGS, "-o", tmp_path / "o.xlsx")
    assert code == 1 and "'.xlsx'" in err and ".csv, .npy, .parquet" in err
    assert not (tmp_path / "o.xlsx").exists()


def test_parquet_output_without_pyarrow_says_how_to_install(tmp_path, capsys, monkeypatch):
    import sys

    src = tmp_path / "sig.csv"
    signal_csv(src)
    monkeypatch.setitem(sys.modules, "pyarrow", None)  # import pyarrow fails
    monkeypatch.setitem(sys.modules, "pyarrow.csv", None)
    monkeypatch.setitem(sys.modules, "pyarrow.parquet", None)
    code, _, err = run(capsys, "differentiate", src, *ARGS, "-o", tmp_path / "o.parquet")
    assert code == 1 and "pip install pyarrow" in err and "orthodiff[parquet]" in err
    assert os.listdir(tmp_path) == ["sig.csv"]
    # CSV still reads and writes without pyarrow (numpy's reader and the plain writer)
    code, _, err = run(capsys, "differentiate", src, *ARGS, "-o", tmp_path / "o.csv")
    assert code == 0, err


def test_dash_writes_csv_to_stdout_with_newlines_and_the_summary_to_stderr(tmp_path, capsys):
    src = tmp_path / "sig.csv"
    t, y = signal_csv(src)
    code, out, err = run(capsys, "differentiate", src, *ARGS, "-o", "-")
    assert code == 0 and "jacobi differentiator" in err
    assert "\r" not in out and out.startswith("time,signal,estimate\n")
    assert len(out.splitlines()) == t.size + 1
    assert not os.path.exists("-")


def test_json_alone_on_stdout(tmp_path, capsys):
    src = tmp_path / "sig.csv"
    signal_csv(src)
    for extra in ([], ["-o", tmp_path / "o.npy"]):
        code, out, err = run(capsys, "differentiate", src, *ARGS, "--json", *extra)
        assert code == 0, err
        s = json.loads(out)  # the whole of stdout is one JSON document
        assert s["samples"] == 400 and err == ""
    code, _, err = run(capsys, "differentiate", src, *ARGS, "--json", "-o", "-")
    assert code == 1 and "both write to stdout" in err


# ------------------------------------------------------------------- blank fields, clocks


def test_blank_field_is_an_error_naming_the_line_and_the_option(tmp_path, capsys):
    src = tmp_path / "sig.csv"
    signal_csv(src, blank=57)  # data row 57 is line 59 of the file (header is line 1)
    code, _, err = run(capsys, "differentiate", src, *ARGS, "-o", tmp_path / "o.csv")
    assert code == 1 and "line 59" in err and "--nan-policy propagate" in err
    assert len(err.strip().splitlines()) == 1


def test_blank_field_propagates_as_nan_without_shifting_a_sample(tmp_path, capsys):
    src = tmp_path / "sig.csv"
    t, y = signal_csv(src, blank=57)
    out = tmp_path / "o.csv"
    code, _, err = run(capsys, "differentiate", src, *ARGS, "--nan-policy", "propagate",
                       "-o", out)
    assert code == 0, err
    tab = read_table(str(out), missing="nan")
    assert tab.data.shape == (400, 3)
    np.testing.assert_array_equal(tab.data[:, 0], t)
    sig = tab.data[:, 1]
    assert np.isnan(sig[57]) and np.array_equal(np.delete(sig, 57), np.delete(y, 57))
    f = od.design("jacobi", cutoff=300, ts=1e-3).discretize(1e-3, order=1, normalize="doe")
    est = tab.data[:, 2]
    hit = np.isnan(est)
    assert hit[57:57 + f.window].all() and not hit[57 + f.window:].any()
    # the estimate after the gap is exact where its window holds no gap: no shifted sample
    k = np.arange(57 + f.window, 400)
    np.testing.assert_allclose(est[k], 6 * (t[k] - f.delay), rtol=1e-9)


def test_commands_without_nan_policy_do_not_suggest_it(tmp_path, capsys):
    src = tmp_path / "s.csv"
    signal_csv(src, blank=3)
    code, _, err = run(capsys, "identify", src, "--model", "d1(y) = y")
    assert code == 1 and "line 5" in err and "--nan-policy" not in err


def test_logger_rounded_time_column_is_accepted(tmp_path, capsys):
    src = tmp_path / "log.csv"
    t = np.round(np.arange(3000) / 3000, 6)  # 3 kHz, microseconds: steps 333/334 us
    y = np.sin(40 * t)
    src.write_text("t,y\n" + "".join(f"{a:.6f},{b!r}\n" for a, b in zip(t.tolist(), y.tolist())))
    code, out, err = run(capsys, "differentiate", src, "--cutoff", "400", "--json")
    assert code == 0, err
    assert json.loads(out)["ts"] == pytest.approx(1 / 3000, rel=1e-9)


def test_rejected_time_column_shows_numbers_and_suggests_ts(tmp_path, capsys):
    # (differentiate uses such stamps, tests/test_cli_irregular.py; tune needs a grid)
    src = tmp_path / "gap.csv"
    t = np.delete(np.arange(500) * 1e-3, 200)
    src.write_text("t,y\n" + "".join(f"{a!r},1.0\n" for a in t.tolist()))
    code, _, err = run(capsys, "tune", src)
    assert code == 1 and "not uniformly sampled" in err and "--ts" in err
    assert "np.float64(" not in err and "up to sample 200" in err


def test_excel_and_pandas_files_through_the_cli(tmp_path, capsys):
    import pandas as pd

    t = np.arange(400) * 1e-3
    y = 3 * t**2 + 1
    excel = tmp_path / "excel.csv"
    excel.write_bytes(("\ufefft;y\r\n" + "".join(
        f"{a!r};{b!r}\r\n".replace(".", ",") for a, b in zip(t.tolist(), y.tolist()))
                      ).encode("utf-8"))
    pandas_file = tmp_path / "pandas.csv"
    pd.DataFrame({"t": t, "y": y}).to_csv(pandas_file)
    for src in (excel, pandas_file):
        code, out, err = run(capsys, "differentiate", src, *ARGS, "--json")
        assert code == 0, (src, err)
        assert json.loads(out)["column"] == "y" and json.loads(out)["samples"] == 400


def test_directory_and_npz_inputs_are_one_line_errors(tmp_path, capsys):
    np.savez(tmp_path / "a.npz", y=np.ones(3))
    for src, msg in ((tmp_path, "is a directory"), (tmp_path / "a.npz", "ZIP archive")):
        code, _, err = run(capsys, "differentiate", src, *ARGS)
        assert code == 1 and msg in err and str(src) in err
        assert len(err.strip().splitlines()) == 1
