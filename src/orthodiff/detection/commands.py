"""Functions behind the ``orthodiff bearing ...`` and ``orthodiff collision`` commands.

Each returns a JSON-ready dict (and :func:`format_report` turns one into text), so the CLI only
parses arguments.  With no file, the shipped simulators provide the data.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .._validation import check_choice
from .bearing import FAULT_TYPES, BearingModel, BearingSimulator, identify
from .collision import DESIGNS, CollisionDetector, PlateSimulator

__all__ = ["bearing_fit", "bearing_monitor", "collision", "format_report", "SIMULATE_CHOICES"]

SIMULATE_CHOICES = ("healthy",) + FAULT_TYPES


def _load(path, fs, rpm, channel):
    from .readers import read_record

    rec = read_record(path, fs=fs, rpm=rpm)
    return rec, rec.channel(channel)


def bearing_fit(path=None, *, fs: float | None = None, rpm: float | None = None,
                channel: str | None = None, out=None, identify_seconds: float = 0.25,
                k: float = 4.0, seed: int = 0) -> dict:
    """``orthodiff bearing fit``: identify p0..p3 on the first ``identify_seconds`` (0.25 s) of
    a fault-free record, fit the threshold (``k`` std, one-sided) on the rest, and write the
    model JSON to ``out`` if given.  ``path=None``: 6.25 s of the healthy simulator."""
    model, info = _fit(path, fs=fs, rpm=rpm, channel=channel, identify_seconds=identify_seconds,
                       k=k, seed=seed)
    if out is not None:
        Path(out).write_text(model.to_json(indent=2))
    info["model"] = None if out is None else str(out)
    return info


def _fit(path, *, fs, rpm, channel, identify_seconds, k, seed):
    """Identify p0..p3 on the first ``identify_seconds`` of a fault-free record and fit the
    threshold on the rest (at least one second is needed in total; the simulator provides
    6.25 s when ``path`` is None).  Writes the model JSON to ``out`` if given."""
    if path is None:
        sim = BearingSimulator() if fs is None else BearingSimulator(fs=fs)
        if rpm is not None:
            from dataclasses import replace

            sim = replace(sim, rpm=rpm)
        rec = sim.simulate(identify_seconds + 6.0, seed=seed)
        y, source = rec.channel(), "simulator (healthy)"
    else:
        rec, y = _load(path, fs, rpm, channel)
        source = str(path)
    if rec.rpm is None:
        raise ValueError("the shaft speed is unknown: pass --rpm")
    n_id = int(round(identify_seconds * rec.fs))
    if y.size < n_id + int(rec.fs):
        raise ValueError(f"the fault-free record has {y.size} samples; identification on "
                         f"{identify_seconds} s plus one second for the threshold needs "
                         f"{n_id + int(rec.fs)}")
    model = identify(y[:n_id], rec.fs, rpm=rec.rpm).calibrate(y[n_id:], k=k)
    return model, {"source": source, "fs": rec.fs, "rpm": rec.rpm, "p": list(model.p),
                   "threshold": model.threshold.to_dict(), "diagnostics": model.diagnostics}


def bearing_monitor(path=None, *, model=None, simulate: str | None = None,
                    channel: str | None = None, fs: float | None = None, plot=None,
                    duration: float = 2.0, seed: int = 1) -> dict:
    """Residual statistics, threshold and verdict of one record (a file, or the simulator with
    ``simulate`` in :data:`SIMULATE_CHOICES`).  ``model`` is a path to a model JSON or a
    :class:`BearingModel`; None fits one on the simulator (as :func:`bearing_fit`)."""
    if model is None:
        mdl, _ = _fit(None, fs=fs, rpm=None, channel=None, identify_seconds=0.25, k=4.0,
                      seed=0)
    elif isinstance(model, BearingModel):
        mdl = model
    else:
        mdl = BearingModel.from_json(Path(model).read_text())
    if path is None:
        kind = simulate or "healthy"
        if kind not in SIMULATE_CHOICES:
            raise ValueError(f"simulate={kind!r} must be one of {SIMULATE_CHOICES}")
        sim = BearingSimulator(fs=mdl.fs, rpm=mdl.rpm or 1797.0)
        rec = sim.simulate(duration, fault=None if kind == "healthy" else kind, seed=seed)
        y, source = rec.channel(), f"simulator ({kind})"
    else:
        if simulate is not None:
            raise ValueError("give a file or --simulate, not both")
        rec, y = _load(path, fs, mdl.rpm, channel)
        source = str(path)
    res = mdl.monitor(y, fs=rec.fs)
    out = {"source": source, **res.to_dict()}
    if plot is not None:
        _plot(res, mdl, plot)
        out["plot"] = str(plot)
    return out


def _plot(res, model, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 3))
    t = np.arange(res.residual.size) * model.ts
    ax.plot(t, res.residual, label="residual (4.9)")
    ax.axhline(res.threshold, color="r", ls="--", label="threshold")
    ax.set_xlabel("time (s)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def collision(height: float = 0.03, design: str = "jacobi", *, realisation: str | None = None,
              seed: int = 1, calibration_seconds: float = 5.0) -> dict:
    """Simulate a ball falling from ``height`` (m) on the plate; detect it with ``design``."""
    check_choice("design", design, DESIGNS)
    sim = PlateSimulator()
    det = CollisionDetector.design_named(design, sim.ts, realisation=realisation)
    free = sim.simulate(calibration_seconds, seed=seed + 1000)
    det = det.calibrate(free.y, free.F)
    rec = sim.simulate(0.8, height=height, seed=seed)  # collision at 0.48 s, after settling
    res = det.detect(rec.y, rec.F)
    return {"design": design, "realisation": det.realisation, "height": height,
            "detected": res.detected, "t_collision": rec.t_collision,
            "t_detection": res.t_detection, "t_collision_estimate": res.t_collision_estimate,
            "detection_delay": None if res.t_detection is None
            else res.t_detection - rec.t_collision,
            "threshold": det.threshold.level, "hmin_formula": det.hmin_formula()}


def format_report(d: dict) -> str:
    """Plain ``key: value`` lines (nested dicts flattened with dots)."""
    lines = []

    def walk(prefix, v):
        if isinstance(v, dict):
            for k, w in v.items():
                walk(f"{prefix}{k}.", w)
        else:
            val = f"{v:.6g}" if isinstance(v, float) else json.dumps(v) if isinstance(
                v, (list, tuple)) else str(v)
            lines.append(f"{prefix[:-1]}: {val}")

    walk("", d)
    return "\n".join(lines)
