"""The command line end to end, through ``main`` with temporary files."""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import warnings

import numpy as np
import pytest

import orthodiff as od
from orthodiff.cli import main
from orthodiff.cli.detection import SIMULATE_CHOICES
from orthodiff.cli.identify import ESTIMATOR_CHOICES
from orthodiff.cli.tune import add_tune_arguments, cli_tune


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_example_run_prints_summary_and_error(capsys):
    code, out, err = run(capsys, "differentiate")
    assert code == 0 and err == ""
    # the default job is Table 3.1's Jacobi differentiator (alpha = beta = 3, N = 1,
    # w0 = 8 pi 80 rad/s, ts = 0.2 ms): (3.6) gives T = 3360^(1/4) / w0 = 18.93 samples,
    # rounded to 19 (tests/test_families.py checks q / Gamma(mu) = 3360)
    window = round(3360**0.25 / (8 * math.pi * 80) / 2e-4)
    assert window == 19
    assert "jacobi differentiator" in out and f"window          {window} samples" in out
    # SBR 44.13 dB: docs/thesis_tables.md, Table 3.1 "Jacobi ours" (thesis: 44.08 dB), pinned
    # in tests/test_tables.py::test_sbr_matches_thesis; the CLI must print the same number
    sig = od.examples.two_sines()
    f = od.Jacobi.from_cutoff(8 * math.pi * 80, alpha=3, beta=3, N=1, ts=2e-4).discretize(
        2e-4, order=1)
    s = od.metrics.sbr_db(sig.derivative(1, f.delay), f.apply(sig.x), f.window)
    assert f"{s:.2f}" == "44.13"
    assert "SNRout" in out and "SBR 44.13 dB" in out


def test_example_json_summary(capsys):
    code, out, _ = run(capsys, "differentiate", "--json", "--family", "laguerre")
    s = json.loads(out)
    assert s["family"] == "laguerre" and s["order"] == 1
    assert s["delay_samples"] == pytest.approx(s["delay"] / 2e-4)
    assert s["cutoff"] == pytest.approx(2010.6, rel=1e-4)
    assert set(s["error"]) == {"rmse_delay_compensated", "snr_out_db", "sbr_db"}


def write_signal(path, n=500, ts=1e-3, jitter=0.0, header=("t", "y")):
    t = np.arange(n) * ts
    t = t + jitter * np.sin(np.arange(n)) * ts
    y = 3 * t**2 + 1
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        if header:
            w.writerow(header)
        for a, b in zip(t, y):
            w.writerow([repr(float(a)), repr(float(b))])
    return t, y


def test_csv_round_trip(tmp_path, capsys):
    src = tmp_path / "sig.csv"
    t, y = write_signal(src)
    dst = tmp_path / "out.csv"
    code, out, err = run(capsys, "differentiate", str(src), "--cutoff", "300", "-o", str(dst),
                         "--normalize", "doe")
    assert code == 0, err
    assert "delay" in out and "wrote" in out
    rows = list(csv.reader(open(dst)))
    assert rows[0] == ["time", "signal", "estimate"]
    data = np.array([[float(v) for v in r] for r in rows[1:]])
    assert np.allclose(data[:, 0], t) and np.allclose(data[:, 1], y)
    f = od.design("jacobi", cutoff=300, ts=1e-3).discretize(1e-3, 1, normalize="doe")
    est = data[:, 2]
    assert np.all(np.isnan(est[: f.window - 1]))
    # d/dt (3 t^2 + 1) = 6 t, exact at the delay (degree 2 <= degree of exactness 3)
    assert np.allclose(est[f.window - 1 :], 6 * (t[f.window - 1 :] - f.delay), rtol=1e-9)
    # the output exists now: refused without --force, never the input file
    code, _, err = run(capsys, "differentiate", str(src), "--cutoff", "300", "-o", str(dst))
    assert code == 1 and "exists" in err and "--force" in err
    code, _, err = run(capsys, "differentiate", str(src), "--cutoff", "300", "-o", str(src))
    assert code == 1 and "input file" in err
    assert np.allclose(np.loadtxt(src, delimiter=",", skiprows=1)[:, 1], y)


def test_csv_to_stdout_keeps_summary_on_stderr(tmp_path, capsys):
    src = tmp_path / "sig.csv"
    write_signal(src, header=("time", "v"))
    code, out, err = run(capsys, "differentiate", str(src), "--T", "0.02", "--family",
                         "jacobi", "--alpha", "2", "--beta", "2", "--N", "0")
    assert code == 0
    assert out.splitlines()[0] == "time,signal,estimate" and len(out.splitlines()) == 501
    assert "jacobi differentiator" in err


def test_npy_with_ts(tmp_path, capsys):
    y = np.sin(np.arange(1000) * 1e-3 * 2 * np.pi * 5)
    src = tmp_path / "y.npy"
    np.save(src, y)
    code, out, err = run(capsys, "differentiate", str(src), "--ts", "1e-3", "--cutoff-hz",
                         "50", "--json", "-o", str(tmp_path / "o.csv"))
    assert code == 0, err
    s = json.loads(out)
    assert s["ts"] == 1e-3 and s["samples"] == 1000


@pytest.mark.parametrize(
    "args, msg",
    [
        (["missing.csv", "--cutoff", "3"], "does not exist"),
        (["{src}"], "give the bandwidth"),
        (["{unsorted}", "--cutoff", "300"], "must increase"),
        (["{src}", "--cutoff", "300", "--column", "z"], "column 'z'"),
        (["{src}", "--cutoff", "300", "--ts", "1e-3", "--time-column", "t"], "not both"),
        (["{src}", "--cutoff", "300", "--alpha", "0.5", "--order", "2"], "n-1=1"),
        (["{short}", "--cutoff", "300"], "fewer than the filter window"),
        (["{nan}", "--cutoff", "300"], "NaN"),
        (["{src}", "--cutoff", "-300"], "cutoff=-300"),
    ],
)
def test_errors_are_one_line_exit_1(tmp_path, capsys, args, msg):
    files = {}
    files["src"] = tmp_path / "s.csv"
    write_signal(files["src"])
    files["unsorted"] = tmp_path / "u.csv"
    lines = open(files["src"]).read().splitlines()
    lines[50], lines[51] = lines[51], lines[50]
    files["unsorted"].write_text("\n".join(lines) + "\n")
    files["short"] = tmp_path / "short.csv"
    write_signal(files["short"], n=5)
    files["nan"] = tmp_path / "nan.csv"
    write_signal(files["nan"])
    lines = open(files["nan"]).read().splitlines()
    lines[100] = lines[100].split(",")[0] + ",nan"
    open(files["nan"], "w").write("\n".join(lines) + "\n")
    argv = ["differentiate"] + [a.format(**files) for a in args]
    code, out, err = run(capsys, *argv)
    assert code == 1
    assert err.startswith("orthodiff: error:") and msg in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_usage_errors_exit_2(capsys):
    assert run(capsys, "differentiate", "--order", "x")[0] == 2
    assert run(capsys, "frobnicate")[0] == 2
    assert run(capsys, "differentiate", "--family", "bessel")[0] == 2


def test_design_json(capsys):
    code, out, _ = run(capsys, "design", "--family", "jacobi", "--cutoff", "2010.6", "--alpha",
                       "3", "--beta", "3", "--N", "1", "--ts", "2e-4", "--json")
    assert code == 0
    s = json.loads(out)
    f = od.Jacobi.from_cutoff(2010.6, alpha=3, beta=3, N=1, ts=2e-4).discretize(2e-4, 1)
    assert s["window"] == f.window == len(s["taps"])
    assert np.array_equal(s["taps"], f.taps)
    assert s["degree_of_exactness"] == 3 and s["theta"] == pytest.approx(1 / 3)
    for key in ("family", "parameters", "T", "theta", "delay", "delay_samples", "cutoff"):
        assert key in s
    code, out, _ = run(capsys, "design", "--family", "hermite", "--cutoff", "2010.6", "--ts",
                       "2e-4")
    assert code == 0 and "taps" in out
    code, _, err = run(capsys, "design", "--cutoff", "3")
    assert code == 1 and "--ts" in err


@pytest.mark.parametrize(
    "impl, extra, cls",
    [
        ("iir", ["--family", "laguerre", "--alpha", "5", "--N", "0", "--T", "2.8e-3"], "IIRFilter"),
        ("svf", ["--family", "laguerre", "--alpha", "3", "--cutoff", "2010.6"],
         "StateVariableFilter"),
        ("recursive", ["--family", "jacobi", "--alpha", "3", "--beta", "3", "--cutoff", "2010.6"],
         "RecursiveJacobi"),
    ],
)
def test_design_implementations_and_json_export(tmp_path, capsys, impl, extra, cls):
    ts = "1e-4" if impl == "iir" else "2e-4"
    code, out, err = run(capsys, "design", "--ts", ts, "--implementation", impl, *extra, "--json")
    assert code == 0, err
    s = json.loads(out)
    assert s["implementation"] == cls and "cost" in s
    path = tmp_path / "f.json"
    code, out, err = run(capsys, "design", "--ts", ts, "--implementation", impl, *extra,
                         "--export", "json", "-o", str(path))
    assert code == 0, err
    f = od.from_json(path.read_text())
    assert type(f).__name__ == cls and f.ts == float(ts)


def test_design_export_c_writes_both_files_and_never_overwrites(tmp_path, capsys):
    args = ["design", "--cutoff", "2010.6", "--ts", "2e-4", "--export", "c", "--name", "jd",
            "-o", str(tmp_path)]
    code, out, err = run(capsys, *args)
    assert code == 0, err
    assert (tmp_path / "jd.h").read_text().count("jd_step") >= 1
    assert "jd_init" in (tmp_path / "jd.c").read_text()
    code, _, err = run(capsys, *args)
    assert code == 1 and "exists" in err
    code, _, err = run(capsys, *args[:-1], str(tmp_path / "missing"))
    assert code == 1 and "existing directory" in err


def test_wrong_family_for_implementation(capsys):
    code, _, err = run(capsys, "design", "--ts", "1e-4", "--cutoff", "300", "--implementation",
                       "iir")
    assert code == 1 and "--family laguerre" in err
    code, _, err = run(capsys, "design", "--ts", "1e-4", "--cutoff", "300", "--implementation",
                       "iir", "--family", "laguerre", "--alpha", "2.5")
    assert code == 1 and "alpha" in err


def test_response_json_and_plot(tmp_path, capsys):
    code, out, err = run(capsys, "response", "--family", "jacobi", "--cutoff", "2010.6",
                         "--points", "50", "--json")
    assert code == 0, err
    s = json.loads(out)
    d = od.Jacobi.from_cutoff(2010.6, alpha=3, beta=3, N=1)
    w = np.array(s["w"])
    assert len(w) == 50 and w[0] == pytest.approx(d.cutoff / 100)
    assert np.allclose(s["amplitude_db"], 20 * np.log10(np.abs(d.frequency_response(w, 1))))
    assert s["group_delay"][0] == pytest.approx(d.delay, rel=1e-3)
    png = tmp_path / "r.png"
    code, out, err = run(capsys, "response", "--family", "laguerre", "--alpha", "5", "--N", "0",
                         "--cutoff", "300", "--ts", "1e-4", "--implementation", "iir", "--plot",
                         str(png))
    assert code == 0, err
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "error norm J" in out


def test_identify_first_order_model_from_csv(tmp_path, capsys):
    ts = 1e-3
    t = np.arange(0, 3, ts)
    u = np.sin(3 * t) + np.sin(11 * t)
    # x' = -x + u/... : x solves x' = -x + u in steady state (sum of two sines)
    x = (np.sin(3 * t) - 3 * np.cos(3 * t)) / 10 + (np.sin(11 * t) - 11 * np.cos(11 * t)) / 122
    path = tmp_path / "s.csv"
    np.savetxt(path, np.column_stack([t, x, u]), delimiter=",", header="t,x,u", comments="",
               fmt="%.17g")
    code, out, err = run(capsys, "identify", str(path), "--model", "d1(x) = x + u", "--cutoff",
                         "100", "--alpha", "3", "--beta", "3", "--json")
    assert code == 0, err
    s = json.loads(out)
    est = s["models"][0]["parameters"]
    assert list(est.values()) == pytest.approx([-1.0, 1.0], abs=1e-4)
    code, _, err = run(capsys, "identify", str(path))
    assert code == 1 and "--model" in err
    args = ("identify", str(path), "--model", "d1(x) = x + u", "--cutoff", "100", "--alpha", "3",
            "--beta", "3", "--json", "--gain", "1e3")  # gain 1 adapts too little: exit 3
    code, new, err = run(capsys, *args, "--estimator", "gdrem")
    assert code == 0 and err == ""
    code, old, err = run(capsys, *args, "--method", "gdrem")
    assert code == 0 and old == new and "--method is deprecated; use --estimator" in err


def test_collision_and_bearing_commands(tmp_path, capsys):
    code, out, err = run(capsys, "collision", "--height", "0.05", "--json")
    assert code == 0, err
    s = json.loads(out)
    assert s["detected"] and 0 < s["detection_delay"] < 0.02
    code, _, err = run(capsys, "collision", "--design", "kalman")
    assert code == 1 and "design='kalman'" in err
    model = tmp_path / "m.json"
    code, out, err = run(capsys, "bearing", "fit", "-o", str(model), "--json")
    assert code == 0, err
    info = json.loads(out)
    assert info["model"] == str(model)
    saved = json.loads(model.read_text())  # the model file was written, and is the fitted one
    assert saved["type"] == "bearing-model"
    assert saved["p"] == info["p"] and saved["threshold"] == info["threshold"]
    code, _, err = run(capsys, "bearing", "fit", "-o", str(model))
    assert code == 1 and "exists" in err
    code, out, err = run(capsys, "bearing", "monitor", "--model", str(model), "--simulate",
                         "outer-race", "--json")
    assert code == 0, err
    assert json.loads(out)["ratio_max"] > 1


# ----------------------------------------------------------------------------- tune


def _parse_tune(argv):
    p = argparse.ArgumentParser()
    add_tune_arguments(p)
    return p.parse_args(argv)


def test_cli_tune_json_and_text():
    a = _parse_tune(["--family", "hermite", "--json"])
    d = cli_tune(a)
    assert d["family"] == "hermite" and d["kappa_cost"] < 1e-5
    json.dumps(d)
    a = _parse_tune(["--family", "hermite", "--kappa", "0.98"])
    text = cli_tune(a, stderr=io.StringIO())
    assert "kappa=0.98" in text and "delay in samples" in text
    with pytest.raises(ValueError, match="--kappa"):
        cli_tune(_parse_tune(["--kappa", "x"]))


def test_tune_command_passes_the_option_groups(capsys):
    # the command builds the option objects: no DeprecationWarning, the bounds reach the tuner
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        code, out, err = run(capsys, "tune", "--family", "hermite", "--j-max", "-65",
                             "--kn-max", "-60", "--seed", "2", "--json")
    assert code == 0, err
    s = json.loads(out)
    assert s["constraints"]["j_max"]["bound"] == -65 and s["seed"] == 2
    assert s["constraints"]["kn_max"]["bound"] == -60
    assert s["input"].startswith("shipped example")


# ----------------------------------------------------------------------------- vocabulary


@pytest.mark.parametrize("old", ["--implementation", "--realisation"])
def test_realization_option_and_its_deprecated_spellings(capsys, old):
    args = ["design", "--ts", "2e-4", "--family", "jacobi", "--cutoff", "2010.6", "--json"]
    code, new_out, err = run(capsys, *args, "--realization", "recursive")
    assert code == 0 and err == ""
    assert json.loads(new_out)["implementation"] == "RecursiveJacobi"
    code, old_out, err = run(capsys, *args, old, "recursive")
    assert code == 0 and old_out == new_out
    assert err == f"orthodiff: warning: {old} is deprecated; use --realization\n"
    code, out, _ = run(capsys, "design", "--help")  # the aliases stay out of --help
    assert code == 0 and "--realization" in out and old not in out


def test_collision_realization_alias(capsys):
    code, new_out, err = run(capsys, "collision", "--realization", "fir", "--json")
    assert code == 0 and err == ""
    code, old_out, err = run(capsys, "collision", "--realisation", "fir", "--json")
    assert code == 0 and old_out == new_out and "--realisation is deprecated" in err
    assert json.loads(new_out)["realisation"] == "fir"


def test_response_of_a_state_variable_filter_reports_one_error_norm(capsys):
    code, out, err = run(capsys, "response", "--family", "laguerre", "--alpha", "3",
                         "--cutoff", "2010.6", "--ts", "2e-4", "--order", "1",
                         "--realization", "svf", "--points", "20", "--json")
    assert code == 0, err
    s = json.loads(out)
    f = od.Laguerre.from_cutoff(2010.6, alpha=3, N=1).state_variable_filter(2e-4, order=1)
    assert s["error_norm_db"] == pytest.approx(f.error_norm())  # the highest order's J
    assert s["design"]["implementation"] == "StateVariableFilter"


def test_simulate_choices_are_the_fault_types():
    from orthodiff.detection import FAULT_TYPES
    from orthodiff.estimation import ESTIMATORS

    assert SIMULATE_CHOICES == ("healthy",) + FAULT_TYPES
    assert set(ESTIMATOR_CHOICES) == set(ESTIMATORS)


def test_python_dash_m_runs_the_cli():
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-m", "orthodiff.cli", "design", "--cutoff", "3"],
                       capture_output=True, text=True)
    assert r.returncode == 1 and r.stderr == "orthodiff: error: design needs the sampling " \
        "period --ts\n"


@pytest.mark.filterwarnings("default::orthodiff.OrthodiffWarning")  # as a user runs it
def test_tune_answers_with_a_relaxation_unless_strict(capsys):
    """An unreachable Nyquist bound: the table says RELAXED and stderr warns (exit 0);
    --strict makes it an error naming the bound (exit 1)."""
    code, out, err = run(capsys, "tune", "--family", "hermite", "--kn-max", "-300")
    assert code == 0 and "RELAXED" in out and "kn_max" in out
    assert "least relaxation" in err and "strict=True" in err
    code, out, err = run(capsys, "tune", "--family", "hermite", "--kn-max", "-300", "--strict")
    assert code == 1 and out == "" and "relax kn_max" in err
