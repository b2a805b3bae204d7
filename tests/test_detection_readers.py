"""orthodiff.detection.readers: CWRU .mat, FEMTO/PRONOSTIA CSV and Parquet records."""

from __future__ import annotations

import json

import needs
import numpy as np
import pytest
from scipy.io import savemat

from orthodiff.cli.detection import bearing_fit, bearing_monitor
from orthodiff.detection import (
    BearingSimulator,
    VibrationRecord,
)
from orthodiff.detection.readers import (
    read_cwru,
    read_femto_csv,
    read_femto_directory,
    read_parquet,
    read_record,
    write_parquet,
)

SIM = BearingSimulator()


def _write_cwru(path, y, rpm=1797, num="097", extra=True):
    d = {f"X{num}_DE_time": y[:, None], f"X{num}RPM": np.array([[rpm]])}
    if extra:
        d[f"X{num}_FE_time"] = (0.5 * y)[:, None]
    savemat(str(path), d)


def test_cwru_reader_and_pipeline(tmp_path):
    y = SIM.simulate(3.25, seed=0).channel()
    p = tmp_path / "97.mat"
    _write_cwru(p, y)
    rec = read_cwru(p)
    assert rec.names == ("DE", "FE") and rec.rpm == 1797 and rec.ts == 1 / 12000
    assert rec.fs == 12000
    assert read_cwru(p, ts=1 / 48000).ts == 1 / 48000
    with pytest.warns(DeprecationWarning, match="ts="):
        assert read_cwru(p, fs=48000.0).ts == 1 / 48000
    with pytest.warns(DeprecationWarning, match="ts="):
        assert read_record(p, fs=48000.0).ts == 1 / 48000
    np.testing.assert_array_equal(rec.channel("DE"), y)
    info = bearing_fit(p, out=tmp_path / "model.json")
    assert json.loads((tmp_path / "model.json").read_text())["type"] == "bearing-model"
    fault = tmp_path / "130.mat"
    _write_cwru(fault, SIM.simulate(1.5, fault="outer-race", seed=4).channel(), num="130")
    out = bearing_monitor(fault, model=tmp_path / "model.json")
    assert out["verdict"] == "fault" and info["rpm"] == 1797


def test_cwru_reader_errors(tmp_path):
    p = tmp_path / "bad.mat"
    savemat(str(p), {"something": np.zeros(3)})
    with pytest.raises(ValueError, match="no CWRU channels"):
        read_cwru(p)
    q = tmp_path / "two.mat"
    savemat(str(q), {"X098_DE_time": np.zeros((5, 1)), "X099_DE_time": np.ones((5, 1))})
    assert read_cwru(q, record="099").channel()[0] == 1.0
    with pytest.raises(ValueError, match="record"):
        read_cwru(q, record="100")
    with pytest.raises(ValueError, match="cannot read"):
        (tmp_path / "x.mat").write_text("not matlab")
        read_cwru(tmp_path / "x.mat")


@pytest.mark.parametrize("delim", [",", ";"])
def test_femto_csv_reader(tmp_path, delim):
    rng = np.random.default_rng(0)
    h, v = rng.normal(size=2560), rng.normal(size=2560)
    us = np.arange(2560) * 39.0625
    rows = [f"9{delim}39{delim}39{delim}{u:.1f}{delim}{a:.6f}{delim}{b:.6f}"
            for u, a, b in zip(us, h, v)]
    for k in (1, 2):
        (tmp_path / f"acc_{k:05d}.csv").write_text("\n".join(rows) + "\n")
    rec = read_femto_csv(tmp_path / "acc_00001.csv")
    assert rec.ts == 1 / 25600 and rec.fs == 25600 and rec.n_samples == 2560
    np.testing.assert_allclose(rec.channel("vertical"), v, atol=1e-6)
    assert rec.meta["time"] == pytest.approx(9 * 3600 + 39 * 60 + 39)
    assert len(read_femto_directory(tmp_path)) == 2
    (tmp_path / "acc_bad.csv").write_text("1,2,3\n4,5,6\n")
    with pytest.raises(ValueError, match="6"):
        read_femto_csv(tmp_path / "acc_bad.csv")


def test_parquet_round_trip(tmp_path):
    needs.module("pyarrow")
    rec = SIM.simulate(0.5, seed=1)
    p = tmp_path / "rec.parquet"
    write_parquet(p, rec)
    back = read_parquet(p)
    assert back.ts == rec.ts and back.fs == rec.fs and back.rpm == rec.rpm
    np.testing.assert_array_equal(back.channel("acc"), rec.channel())
    assert read_record(p).names == ("acc",)
    import pyarrow.parquet as pq

    meta = pq.read_schema(p).metadata
    assert float(meta[b"ts"]) == rec.ts and float(meta[b"fs"]) == 12000.0
    # the rate given to read_record is checked against the file's (it used to be a no-op)
    assert read_record(p, ts=rec.ts).ts == rec.ts
    with pytest.raises(ValueError, match="does not match"):
        read_record(p, ts=1 / 48000)
    with pytest.warns(DeprecationWarning, match="ts="):
        assert read_parquet(p, fs=48000.0).ts == 1 / 48000  # an explicit rate overrides


def test_parquet_files_of_the_hz_version_still_read(tmp_path):
    pa = needs.module("pyarrow")
    import pyarrow.parquet as pq

    p = tmp_path / "old.parquet"
    table = pa.table({"acc": np.arange(5.0)}).replace_schema_metadata(
        {"fs": "25600.0", "rpm": "1800.0"})  # what write_parquet wrote before ts
    pq.write_table(table, p)
    rec = read_parquet(p)
    assert rec.ts == 1 / 25600 and rec.rpm == 1800.0
    q = tmp_path / "bare.parquet"
    pq.write_table(pa.table({"acc": np.arange(5.0)}), q)
    with pytest.raises(ValueError, match="ts="):
        read_parquet(q)
    assert read_record(q, ts=1e-3).ts == 1e-3
    write_parquet(tmp_path / "r.parquet", VibrationRecord({"x": np.zeros(2)}, ts=1e-3))
    assert read_parquet(tmp_path / "r.parquet").ts == 1e-3


def test_read_record_dispatch_errors(tmp_path):
    with pytest.raises(ValueError, match="extension"):
        read_record(tmp_path / "x.wav")
