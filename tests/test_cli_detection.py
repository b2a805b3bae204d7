"""orthodiff.cli.detection: the bearing and collision command functions."""

from __future__ import annotations

import json

import pytest

from orthodiff.cli.detection import SIMULATE_CHOICES, bearing_fit, bearing_monitor, collision
from orthodiff.detection import (
    BearingSimulator,
    fit_bearing_model,
)

SIM = BearingSimulator()




def test_collision_command_both_designs():
    for design in ("jacobi", "laguerre-notch"):
        out = collision(0.03, design, calibration_seconds=3.0)
        assert out["detected"]
        assert abs(out["t_collision_estimate"] - out["t_collision"]) < 2e-3  # noise at 3 cm
        json.dumps(out)


def test_monitor_command_on_simulator(tmp_path):
    m = tmp_path / "m.json"
    bearing_fit(out=m)
    verdicts = {s: bearing_monitor(model=m, simulate=s, duration=1.5)["verdict"]
                for s in SIMULATE_CHOICES}
    assert verdicts == {"healthy": "healthy", "outer-race": "fault", "inner-race": "fault",
                        "ball": "fault"}
    with pytest.raises(ValueError, match="simulate"):
        bearing_monitor(model=m, simulate="cage")


def test_identify_needs_matching_rate_from_files(tmp_path):
    y = SIM.simulate(0.5, seed=0).channel()
    m = fit_bearing_model(y[:3000], 1 / 12000, rpm=1797).calibrate(y[3000:])
    with pytest.raises(ValueError, match="does not match"):
        m.monitor(y, ts=1 / 48000)
