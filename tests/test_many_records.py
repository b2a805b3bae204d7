"""Many records: ``orthodiff bearing monitor PATHS...`` and ``orthodiff differentiate`` over
several inputs, one row per record (and channel) in a CSV or Parquet table, a broken record
reported in its row while the others complete; the same on a Dask cluster, where a worker
that dies is reported in its record's row."""

from __future__ import annotations

import csv
import json
import os

import numpy as np
import pytest
from needs import module

from orthodiff.batch import run_tasks
from orthodiff.cli import main
from orthodiff.detection import BearingSimulator, fit_bearing_model
from orthodiff.detection.bearing import MONITOR_COLUMNS, monitor_files
from orthodiff.detection.readers import write_parquet
from orthodiff.io import read_table, write_table


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture(scope="module")
def fleet(tmp_path_factory):
    """A model and five records: healthy, outer-race fault, two channels (one dead) in an
    NPY file, a truncated Parquet file and one that does not exist."""
    d = tmp_path_factory.mktemp("fleet")
    sim = BearingSimulator()
    m = fit_bearing_model(sim.simulate(0.25, seed=0).channel(), sim.ts, rpm=sim.rpm)
    m = m.calibrate(sim.simulate(1.0, seed=1).channel())
    (d / "model.json").write_text(m.to_json())
    write_parquet(d / "healthy.parquet", sim.simulate(0.5, seed=2))
    write_parquet(d / "outer.parquet", sim.simulate(0.5, fault="outer-race", seed=3))
    np.save(d / "two.npy", np.column_stack([sim.simulate(0.5, fault="ball", seed=4).channel(),
                                            np.zeros(6000)]))
    (d / "broken.parquet").write_bytes(b"PAR1" + b"\x00" * 64)
    paths = [d / "healthy.parquet", d / "outer.parquet", d / "two.npy", d / "broken.parquet",
             d / "missing.parquet"]
    return d, m, [str(p) for p in paths]


EXPECTED = [("healthy.parquet", "acc", "ok", "healthy"), ("outer.parquet", "acc", "ok", "fault"),
            ("two.npy", "0", "ok", "fault"), ("two.npy", "1", "ok", "invalid"),
            ("broken.parquet", None, "error", None), ("missing.parquet", None, "error", None)]


def summary(rows):
    return [(os.path.basename(r["record"]), r["channel"], r["status"], r["verdict"])
            for r in rows]


def test_monitor_files_gives_one_row_per_record_and_channel(fleet):
    d, m, paths = fleet
    table = monitor_files(paths, m, chunk_rows=1000)
    rows = table.to_dicts()
    assert summary(rows) == EXPECTED
    assert table.failed == 2
    assert "cannot read" in rows[4]["reason"] and "does not exist" in rows[5]["reason"]
    assert rows[3]["reason"].startswith("all 6000 samples are 0")
    ok = [r for r in rows if r["verdict"] in ("healthy", "fault")]
    assert all((r["ratio_max"] > 1) == (r["verdict"] == "fault") for r in ok)
    assert rows[1]["first_alarm"] is not None and rows[0]["first_alarm"] is None
    frame = table.to_frame()
    assert list(frame.columns) == list(MONITOR_COLUMNS) and len(frame) == 6


@pytest.mark.parametrize("ext", ["csv", "parquet"])
def test_bearing_monitor_of_several_records_writes_the_table(fleet, capsys, tmp_path, ext):
    d, m, paths = fleet
    out = tmp_path / f"table.{ext}"
    code, stdout, err = run(capsys, "bearing", "monitor", *paths, "--model",
                            d / "model.json", "--table", out)
    assert code == 1  # a record failed (the others are in the table)
    assert stdout.splitlines()[0].split()[:4] == ["record", "channel", "status", "verdict"]
    assert len(stdout.splitlines()) == 7
    if ext == "csv":
        with open(out, newline="") as fh:
            rows = list(csv.DictReader(fh))
        for r in rows:
            for k, v in r.items():
                r[k] = v or None
    else:
        import pyarrow.parquet as pq

        rows = pq.read_table(out).to_pylist()
    assert summary(rows) == EXPECTED
    code, _, err = run(capsys, "bearing", "monitor", *paths, "--model", d / "model.json",
                       "--table", out)
    assert code == 1 and "exists" in err and "--force" in err
    code, stdout, _ = run(capsys, "bearing", "monitor", *paths[:3], "--model",
                          d / "model.json", "--json")
    assert code == 3  # no failure, one invalid channel
    assert summary(json.loads(stdout)) == EXPECTED[:4]


def test_differentiate_over_several_inputs(tmp_path, capsys):
    t = np.arange(3000) * 1e-3
    paths = []
    for k, ext in enumerate(["csv", "npy", "parquet"]):
        p = tmp_path / f"s{k}.{ext}"
        if ext == "npy":
            np.save(p, np.column_stack([t, np.sin((k + 1) * t)]))
        else:
            write_table(p, ["t", "y"], [t, np.sin((k + 1) * t)])
        paths.append(p)
    (tmp_path / "bad.csv").write_text("t,y\n0,1\n0.001,oops\n")
    paths.append(tmp_path / "bad.csv")
    out = tmp_path / "out"
    code, stdout, err = run(capsys, "differentiate", *paths, "--cutoff", "300",
                            "--time-column", "0", "--column", "1", "--output-dir", out,
                            "--output-format", "npy", "--table", tmp_path / "t.csv")
    assert code == 1
    with open(tmp_path / "t.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["status"] for r in rows] == ["ok", "ok", "ok", "error"]
    assert "line 3" in rows[3]["reason"] and "'oops' is not a number" in rows[3]["reason"]
    assert {r["samples"] for r in rows[:3]} == {"3000"} and rows[0]["window"]
    assert sorted(os.listdir(out)) == ["s0.npy", "s1.npy", "s2.npy"]
    for k, p in enumerate(paths[:3]):  # each output equals the run on the input alone
        code, _, _ = run(capsys, "differentiate", p, "--cutoff", "300", "--time-column", "0",
                         "--column", "1", "-o", tmp_path / f"one{k}.npy")
        one = read_table(tmp_path / f"one{k}.npy").data
        assert np.array_equal(one, read_table(out / f"s{k}.npy").data, equal_nan=True)
    code, _, err = run(capsys, "differentiate", *paths[:2], "--cutoff", "300", "--output-dir",
                       out, "--output-format", "npy")
    assert code == 1 and "exists" in err  # refused before any work
    code, _, err = run(capsys, "differentiate", *paths[:2], "--cutoff", "300", "-o",
                       tmp_path / "x.npy")
    assert code == 1 and "--output-dir" in err


# ------------------------------------------------------------------- on a cluster


@pytest.fixture(scope="module")
def client():
    distributed = module("dask.distributed")
    import dask

    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                           dashboard_address=None)
        c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_monitor_files_on_a_cluster_equals_the_sequential_run(fleet, client):
    d, m, paths = fleet
    here = monitor_files(paths, m).to_dicts()
    there = monitor_files(paths, m, client=client).to_dicts()
    assert there == here


def test_a_worker_that_dies_is_reported_and_the_others_complete(client):
    def crash_on_two(x):
        if x == 2:
            import time

            time.sleep(0.5)  # (the quick tasks are done: none shares the dying worker)
            os._exit(1)  # the worker process dies mid-task
        return x * x

    results = run_tasks(crash_on_two, [1, 3, 4, 2], client=client)
    assert [r.value for r in results] == [1, 9, 16, None]
    assert results[3].error.startswith("KilledWorker")
    assert [r.value for r in run_tasks(abs, [-5], client=client)] == [5]  # still usable


class _Borrowed:
    """The module's client lent to a run that closes what it starts."""

    def __init__(self, client):
        self.client, self.cluster = client, self

    def submit(self, *a, **kw):
        return self.client.submit(*a, **kw)

    def close(self):
        pass


def test_cli_workers_run_on_a_cluster(fleet, client, capsys, tmp_path, monkeypatch):
    import orthodiff.batch

    d, m, paths = fleet
    monkeypatch.setattr(orthodiff.batch, "local_client", lambda n: _Borrowed(client))
    code, stdout, _ = run(capsys, "bearing", "monitor", *paths, "--model", d / "model.json",
                          "--workers", "2", "--json")
    assert code == 1 and summary(json.loads(stdout)) == EXPECTED


def test_cli_differentiate_workers_run_on_a_cluster(client, capsys, tmp_path, monkeypatch):
    import orthodiff.batch

    t = np.arange(2000) * 1e-3
    paths = []
    for k in range(3):
        paths.append(tmp_path / f"s{k}.npy")
        np.save(paths[-1], np.column_stack([t, np.cos((k + 1) * t)]))
    paths.append(tmp_path / "none.npy")
    monkeypatch.setattr(orthodiff.batch, "local_client", lambda n: _Borrowed(client))
    args = ["differentiate", *paths, "--cutoff", "300", "--time-column", "0", "--column", "1",
            "--json"]
    code, stdout, _ = run(capsys, *args, "--workers", "2", "--output-dir", tmp_path / "o")
    rows = json.loads(stdout)
    assert code == 1 and [r["status"] for r in rows] == ["ok", "ok", "ok", "error"]
    code, stdout, _ = run(capsys, *args)  # the same rows, here (no outputs written)
    here = json.loads(stdout)
    for r in rows:
        r["output"] = None
    assert here == rows
    assert sorted(os.listdir(tmp_path / "o")) == ["s0.npy", "s1.npy", "s2.npy"]


def test_a_csv_record_with_a_header_is_monitored_by_channel(fleet, tmp_path):
    d, m, _ = fleet
    sim = BearingSimulator()
    y = sim.simulate(0.5, fault="inner-race", seed=9).channel()
    t = np.arange(y.size) * sim.ts
    write_table(tmp_path / "rec.csv", ["time", "acc", "dead"], [t, y, np.zeros(y.size)])
    rows = monitor_files([tmp_path / "rec.csv"], m, chunk_rows=2000).to_dicts()
    assert [(r["channel"], r["verdict"]) for r in rows] == [("acc", "fault"),
                                                             ("dead", "invalid")]
    whole = m.monitor(y).to_dict()
    assert rows[0]["first_alarm"] == whole["first_alarm"]
    assert rows[0]["max"] == whole["max"]


def test_workers_must_be_a_positive_number():
    from orthodiff.batch import local_client

    with pytest.raises(ValueError, match="workers=0 must be a positive"):
        local_client(0)
