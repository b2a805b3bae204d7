"""``orthodiff differentiate`` on a time column that is not uniformly sampled: the stamps are
used (``d.estimate``), stderr says so and counts the dropped outputs, NaN rows where a window
holds a gap; ``--ts`` still forces a grid; bad time columns are one-line errors."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import orthodiff as od
from orthodiff.cli import main
from orthodiff.io import read_table

CUTOFF = "300"


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def jittered(n=600, h=1e-3, gap=(300, 320), seed=0, signal=None):
    """Stamps jittered by +-40 % of h, 10 % of the samples dropped at random and the samples
    gap[0]:gap[1] dropped (a stretch of about 20 steps)."""
    rng = np.random.default_rng(seed)
    t = (np.arange(n) + rng.uniform(-0.4, 0.4, n)) * h
    keep = rng.random(n) >= 0.1
    keep[:2] = True
    if gap is not None:
        keep[gap[0]:gap[1]] = False
    t = t[keep]
    y = (np.sin(2 * np.pi * 3 * t) + 0.01 * rng.standard_normal(t.size) if signal is None
         else signal(t))
    return t, y


def write_csv(path, t, y, t_text=None):
    rows = [f"{a!r},{b!r}" for a, b in zip(t.tolist(), y.tolist())]
    if t_text is not None:
        for i, text in t_text.items():
            rows[i] = f"{text},{y[i]!r}"
    path.write_text("t,y\n" + "\n".join(rows) + "\n")
    return path


def cli_design(order=1, family="jacobi", cutoff=float(CUTOFF)):
    """The design the command makes on stamps: no grid, so no window rounding."""
    return od.design(family, cutoff=cutoff, order=order)


def out_table(path):
    tab = read_table(str(path), missing="nan")
    assert tab.names == ("time", "signal", "estimate")
    return tab.column("time"), tab.column("signal"), tab.column("estimate")


def test_stamps_estimate_equals_d_estimate_with_nan_rows_in_the_gap(tmp_path, capsys):
    t, y = jittered()
    src = write_csv(tmp_path / "jit.csv", t, y)
    dst = tmp_path / "out.csv"
    code, out, err = run(capsys, "differentiate", src, "--cutoff", CUTOFF, "-o", dst)
    assert code == 0, err
    with pytest.warns(od.GapWarning):  # the library warns; the command counts on stderr
        ref = cli_design().estimate(t, y, 1)
    with pytest.warns(od.GapWarning):
        one_call = od.differentiate(y, t=t, cutoff=float(CUTOFF))
    assert "GapWarning" not in err
    tt, yy, est = out_table(dst)
    assert np.array_equal(tt, t) and np.array_equal(yy, y)  # the table of the stamps, bit for bit
    for want in (np.asarray(ref.values, float), one_call):
        assert np.array_equal(np.isnan(est), np.isnan(want))
        assert np.allclose(est[~np.isnan(est)], want[~np.isnan(want)], rtol=1e-12, atol=0)
    # NaN right after the dropped stretch (a window of T = 25 ms holds its 21 ms step), and
    # given far from the start and from the stretch
    j = int(np.argmax(np.diff(t)))
    W = cli_design().T
    assert np.diff(t)[j] > 15e-3 and W > 20e-3
    assert np.isnan(est[(t >= t[j + 1]) & (t < t[j + 1] + W - 1e-9)]).all()
    far = (t > t[0] + W + 1e-9) & ((t <= t[j]) | (t > t[j + 1] + W + 1e-9))
    assert np.isfinite(est[far]).all()
    # stderr: the one-line note (median step, max gap) and the dropped counts
    lines = err.strip().splitlines()
    note = [ln for ln in lines if "non-uniform time column" in ln]
    assert len(note) == 1
    assert "differentiating on the stamps (median step" in note[0] and "max gap" in note[0]
    assert f"{np.median(np.diff(t)):.6g} s" in note[0]
    n_nan = int(np.isnan(est).sum())
    counted = [ln for ln in lines if f"{n_nan} of {t.size} outputs are NaN" in ln]
    assert len(counted) == 1
    assert f"gap: {ref.dropped['gap']}" in counted[0]
    assert f"not filled: {ref.dropped['not filled']}" in counted[0]
    assert "wrote" in out and "Traceback" not in err


def test_json_summary_names_the_mode(tmp_path, capsys):
    t, y = jittered()
    src = write_csv(tmp_path / "jit.csv", t, y)
    code, out, err = run(capsys, "differentiate", src, "--cutoff", CUTOFF, "--json", "-o",
                         tmp_path / "o.npy")
    assert code == 0, err
    s = json.loads(out)
    with pytest.warns(od.GapWarning):
        ref = cli_design().estimate(t, y, 1)
    assert s["mode"] == "stamps" and s["ts"] is None and s["method"] == "foh"
    assert s["median_step"] == pytest.approx(float(np.median(np.diff(t))), rel=1e-15)
    assert s["max_gap"] == pytest.approx(float(ref.max_gap), rel=1e-15)
    assert s["delay"] == pytest.approx(float(ref.delay), rel=1e-15)
    est = np.load(tmp_path / "o.npy")[:, 2] if np.load(tmp_path / "o.npy").ndim == 2 else None
    dropped = {str(k): int(v) for k, v in dict(ref.dropped).items()}
    assert s["dropped"] == dropped and sum(dropped.values()) == t.size - s["valid"]
    if est is not None:
        assert int(np.isnan(est).sum()) == t.size - s["valid"]
    # a uniform time column: the grid as before, and the summary says so
    write_csv(tmp_path / "u.csv", np.arange(400) * 1e-3, np.arange(400) * 1e-3)
    code, out, err = run(capsys, "differentiate", tmp_path / "u.csv", "--cutoff", CUTOFF,
                         "--json", "-o", tmp_path / "u.npy")
    assert code == 0 and "non-uniform" not in err
    s = json.loads(out)
    assert s["mode"] == "uniform" and s["ts"] == 1e-3 and "dropped" not in s


@pytest.mark.parametrize("family", ["jacobi", "laguerre", "hermite"])
def test_a_ramp_on_jittered_stamps_is_differentiated_exactly(tmp_path, capsys, family):
    # a fact, not a copy of the library: normalize="poly" makes every window exact for
    # degree <= order, whatever the stamps; the CSV keeps every digit
    t, y = jittered(gap=None, seed=3, signal=lambda t: 2.5 - 40.0 * t)
    src = write_csv(tmp_path / "ramp.csv", t, y)
    dst = tmp_path / "out.csv"
    code, _, err = run(capsys, "differentiate", src, "--cutoff", CUTOFF, "--family", family,
                       "-o", dst)
    assert code == 0, err
    _, _, est = out_table(dst)
    ok = np.isfinite(est)
    assert ok.sum() > t.size / 2
    assert np.allclose(est[ok], -40.0, rtol=1e-8, atol=0)


@pytest.mark.parametrize("max_gap", [0.01, 0.03])
def test_max_gap_decides_the_nan_rows(tmp_path, capsys, max_gap):
    # predicted from the stamps alone: an output at s is NaN when its window [s - T, s]
    # starts before the first stamp or holds a step longer than max_gap
    t, y = jittered()
    src = write_csv(tmp_path / "jit.csv", t, y)
    dst = tmp_path / "out.csv"
    code, _, err = run(capsys, "differentiate", src, "--cutoff", CUTOFF, "--max-gap",
                       repr(max_gap), "-o", dst)
    assert code == 0, err
    _, _, est = out_table(dst)
    W = cli_design().T
    nan = t < t[0] + W
    edge = np.abs(t - (t[0] + W)) < 1e-9
    steps = np.diff(t)
    assert steps.max() > 0.015 and np.sort(steps)[-2] < 0.01  # one stretch, short drops
    for k in np.flatnonzero(steps > max_gap):
        nan |= (t >= t[k + 1]) & (t < t[k + 1] + W)
        edge |= np.abs(t - (t[k + 1] + W)) < 1e-9
    assert np.array_equal(np.isnan(est)[~edge], nan[~edge])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", od.GapWarning)
        ref = cli_design().estimate(t, y, 1, max_gap=max_gap)
    want = np.asarray(ref.values, float)
    assert np.array_equal(np.isnan(est), np.isnan(want))
    assert np.allclose(est[~np.isnan(est)], want[~np.isnan(want)], rtol=1e-12, atol=0)
    assert f"max gap {max_gap:.6g} s" in err


def test_ts_still_forces_the_uniform_grid(tmp_path, capsys):
    t, y = jittered()
    src = write_csv(tmp_path / "jit.csv", t, y)
    dst = tmp_path / "out.csv"
    code, _, err = run(capsys, "differentiate", src, "--cutoff", CUTOFF, "--ts", "1e-3", "-o",
                       dst)
    assert code == 0, err
    assert "non-uniform" not in err and "stamps" not in err
    tt, _, est = out_table(dst)
    assert np.array_equal(tt, np.arange(t.size) * 1e-3)
    f = od.design("jacobi", cutoff=float(CUTOFF), ts=1e-3, order=1).discretize(
        1e-3, order=1, method="midpoint")
    assert np.allclose(est, f.apply(y), rtol=1e-12, atol=0, equal_nan=True)


def _csv_lines(tmp_path, name, edit):
    t = np.arange(300) * 1e-3
    lines = ["t,y"] + [f"{a!r},{a!r}" for a in t.tolist()]
    edit(lines)
    p = tmp_path / name
    p.write_text("\n".join(lines) + "\n")
    return p


def _swap(lines):
    lines[101], lines[102] = lines[102], lines[101]


def _repeat(lines):
    lines[102] = lines[101]


def _nan(lines):
    lines[51] = "nan," + lines[51].split(",")[1]


def _blank(lines):
    lines[51] = "," + lines[51].split(",")[1]


@pytest.mark.parametrize("edit, msg", [
    (_swap, "must increase: sample 101"),
    (_repeat, "must increase: sample 101"),
    (_nan, "not finite at sample 50"),
    (_blank, "line 52"),
])
def test_bad_time_columns_are_one_line_errors(tmp_path, capsys, edit, msg):
    src = _csv_lines(tmp_path, "bad.csv", edit)
    for extra in ([], ["--nan-policy", "propagate"]):
        code, out, err = run(capsys, "differentiate", src, "--cutoff", CUTOFF, *extra)
        if edit is _blank and extra:  # a blank time field read as NaN: still refused
            msg = "not finite at sample 50"
        assert code == 1, (extra, err)
        assert err.startswith("orthodiff: error:") and msg in err, err
        assert len(err.strip().splitlines()) == 1 and out == ""


@pytest.mark.parametrize("args, msg", [
    (["--realization", "iir", "--family", "laguerre"], "--realization iir needs a uniform grid"),
    (["--method", "zoh"], "first-order hold"),
    (["--max-gap", "-1"], "--max-gap -1.0 must be a positive"),
    (["--max-gap", "0"], "must be a positive"),
    (["--max-gap", "nan"], "must be a positive"),
    (["--normalize", "moment"], "use poly, doe or none"),
    (["--cutoff", "4000"], "the median step of the time stamps; is the time column in seconds?"),
])
def test_options_that_do_not_apply_on_stamps(tmp_path, capsys, args, msg):
    t, y = jittered()
    src = write_csv(tmp_path / "jit.csv", t, y)
    if "--cutoff" not in args:
        args = ["--cutoff", CUTOFF, *args]
    code, _, err = run(capsys, "differentiate", src, *args)
    assert code == 1 and msg in err and len(err.strip().splitlines()) == 1, err


def test_max_gap_on_a_grid(tmp_path, capsys):
    write_csv(tmp_path / "u.csv", np.arange(400) * 1e-3, np.zeros(400))
    code, _, err = run(capsys, "differentiate", tmp_path / "u.csv", "--cutoff", CUTOFF,
                       "--ts", "1e-3", "--max-gap", "0.01")
    assert code == 1 and "drop --max-gap" in err
    code, _, err = run(capsys, "differentiate", tmp_path / "u.csv", "--cutoff", CUTOFF,
                       "--max-gap", "5e-4")
    assert code == 1 and "smaller than the step" in err
    code, _, err = run(capsys, "differentiate", tmp_path / "u.csv", "--cutoff", CUTOFF,
                       "--max-gap", "0.01", "--json", "-o", tmp_path / "o.csv")
    assert code == 0 and json.loads(_)["mode"] == "uniform"


def test_every_window_dropped_is_an_error(tmp_path, capsys):
    t, y = jittered(n=40, gap=None)  # 40 ms of data, a window of about 25 ms... too short
    src = write_csv(tmp_path / "short.csv", t, y)
    code, _, err = run(capsys, "differentiate", src, "--T", "0.05")
    assert code == 1 and "no output" in err.splitlines()[-1]


def test_nan_in_the_signal_on_stamps(tmp_path, capsys):
    t, y = jittered(gap=None)
    y = y.copy()
    y[200] = np.nan
    src = write_csv(tmp_path / "nan.csv", t, y)
    code, out, err = run(capsys, "differentiate", src, "--cutoff", CUTOFF)
    assert code == 1 and "sample 200" in err and "--nan-policy propagate" in err
    code, out, err = run(capsys, "differentiate", src, "--cutoff", CUTOFF, "--nan-policy",
                         "propagate")  # CSV on stdout, the notes on stderr
    assert code == 0, err
    rows = out.splitlines()
    assert rows[0] == "time,signal,estimate" and len(rows) == t.size + 1
    est = np.array([float(r.split(",")[2]) for r in rows[1:]])
    W = cli_design().T
    hit = (t >= t[200]) & (t < t[200] + W)  # the windows that hold sample 200 (and its cells)
    assert np.isnan(est[hit]).all() and np.isfinite(est[t > t[201] + W + 1e-9]).all()
    assert "non-finite y:" in err and "non-uniform time column" in err


def test_max_gap_inf_bridges_every_gap(tmp_path, capsys):
    t, y = jittered()
    src = write_csv(tmp_path / "jit.csv", t, y)
    code, out, err = run(capsys, "differentiate", src, "--cutoff", CUTOFF, "--max-gap", "inf",
                         "--json", "-o", tmp_path / "o.csv")
    assert code == 0, err
    s = json.loads(out)  # strict JSON: no Infinity
    assert s["max_gap"] is None and s["dropped"]["gap"] == 0
    assert s["valid"] == int((t >= t[0] + cli_design().T - 1e-12).sum())


@settings(max_examples=8, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(h=st.floats(1e-6, 10.0), jitter=st.one_of(st.just(0.0), st.floats(0.05, 0.45)),
       drop=st.one_of(st.just(0.0), st.floats(0.05, 0.3)),
       band=st.floats(0.2, 0.5), family=st.sampled_from(["jacobi", "laguerre", "hermite"]),
       seed=st.integers(0, 2**16))
def test_any_scale_and_stamp_pattern_matches_the_library(tmp_path, capsys, h, jitter, drop,
                                                          band, family, seed):
    # steps from microseconds to seconds, cutoff band / h rad/s (below pi / h): the command
    # equals d.estimate on the same stamps, and a ramp comes out exact wherever given
    rng = np.random.default_rng(seed)
    n = 400  # longer than the longest window drawn (Laguerre at band 0.2: about 110 steps)
    t = 3.0 * h + (np.arange(n) + rng.uniform(-jitter, jitter, n)) * h
    keep = rng.random(n) >= drop
    keep[:2] = True
    t = t[keep]
    slope = 7.0 / h  # a rise of 7 per step: far from 0 and 1 whatever the scale
    y = -3.0 + slope * t
    src = write_csv(tmp_path / f"s{seed}.csv", t, y)
    dst = tmp_path / f"o{seed}.csv"
    cutoff = band / h
    code, out, err = run(capsys, "differentiate", src, "--cutoff", repr(cutoff), "--family",
                         family, "--max-gap", "inf", "-o", dst, "--force", "--json")
    uniform = json.loads(out)["mode"] == "uniform" if code == 0 else None
    assert code == 0, err
    _, _, est = out_table(dst)
    assert uniform == (jitter == 0 and bool(keep.all()))
    if uniform:  # no jitter, no drop drawn: the grid path (exact on a ramp as well)
        assert "non-uniform" not in err
    else:
        ref = od.design(family, cutoff=cutoff, order=1).estimate(t, y, 1, max_gap=np.inf)
        want = np.asarray(ref.values, float)
        assert np.array_equal(np.isnan(est), np.isnan(want))
        assert np.allclose(est[~np.isnan(est)], want[~np.isnan(want)], rtol=1e-12, atol=0)
    ok = np.isfinite(est)
    assert ok.any()
    assert np.allclose(est[ok], slope, rtol=1e-7, atol=0)
