"""The PRONOSTIA-like run-to-failure scenario of thesis Fig. 4.19 on the simulator."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..._validation import check_int
from ..threshold import GaussianThreshold
from .model import fit_bearing_model
from .simulator import BearingSimulator
from .units import sampling_period

__all__ = ["run_to_failure", "RunToFailureResult"]


@dataclass(frozen=True)
class RunToFailureResult:
    """Per-snapshot residual and raw RMS of :func:`run_to_failure` (Fig. 4.19 data).

    Attributes
    ----------
    times : ndarray
        Snapshot start times (s).
    residual : ndarray
        Mean residual (4.9) of each snapshot.
    rms : ndarray
        RMS of the raw acceleration of each snapshot.
    severity : ndarray
        Simulated impulse strength of each snapshot (N s).
    threshold, rms_threshold : GaussianThreshold
        Thresholds on the residual and on the RMS (fitted to the healthy snapshots).
    first_residual_alarm, first_rms_alarm : float or None
        Time of the first snapshot above each threshold.
    onset : float
        Time the fault appeared.

    Examples
    --------
    >>> from orthodiff.detection import run_to_failure
    >>> res = run_to_failure(n_snapshots=7, onset=40.0, growth=0.05, initial_severity=1e-4,
    ...                      healthy_snapshots=4, ts=1 / 12000, rpm=3600.0)
    >>> res.to_dict()["n_snapshots"], res.first_residual_alarm
    (7, 40.0)
    """

    times: np.ndarray  # s, snapshot start times
    residual: np.ndarray  # mean residual (4.9) of each snapshot
    rms: np.ndarray  # RMS of the raw acceleration of each snapshot
    severity: np.ndarray  # simulated impulse strength of each snapshot
    threshold: GaussianThreshold
    rms_threshold: GaussianThreshold
    first_residual_alarm: float | None
    first_rms_alarm: float | None
    onset: float

    def to_dict(self) -> dict:
        """JSON-ready summary: onset, first alarms, thresholds, number of snapshots.

        Examples
        --------
        >>> from orthodiff.detection import run_to_failure
        >>> res = run_to_failure(n_snapshots=7, onset=40.0, growth=0.05, initial_severity=1e-4,
        ...                      healthy_snapshots=4, ts=1 / 12000, rpm=3600.0)
        >>> sorted(res.to_dict())    # doctest: +NORMALIZE_WHITESPACE
        ['first_residual_alarm', 'first_rms_alarm', 'n_snapshots', 'onset', 'rms_threshold',
         'threshold']
        """
        return {"onset": self.onset, "first_residual_alarm": self.first_residual_alarm,
                "first_rms_alarm": self.first_rms_alarm, "threshold": self.threshold.upper,
                "rms_threshold": self.rms_threshold.upper, "n_snapshots": int(self.times.size)}


def run_to_failure(*, n_snapshots: int = 360, interval: float = 10.0,
                   snapshot_duration: float = 0.1, ts: float = 1.0 / 25600.0,
                   rpm: float = 1800.0, onset: float = 3000.0, growth: float = 0.005 / 60.0,
                   initial_severity: float = 1e-5, fault: str = "outer-race",
                   healthy_snapshots: int = 40, identify_snapshots: int = 3,
                   revolutions: float = 2.0, k: float = 4.0, seed: int = 0,
                   simulator: BearingSimulator | None = None,
                   fs: float | None = None) -> RunToFailureResult:
    """PRONOSTIA-like run to failure on the simulator.

    One ``snapshot_duration`` record every ``interval`` s; a fault appears at ``onset`` s with
    strength ``initial_severity`` growing like ``exp(growth (t - onset))``.  The model is
    fitted (:func:`fit_bearing_model`) on the first ``identify_snapshots`` snapshots (0.3 s by
    default, as the thesis' 0.25 s), the threshold (``k`` std, one-sided) on the snapshot
    means of the first ``healthy_snapshots``; the same rule is applied to the raw RMS for
    comparison.

    Parameters
    ----------
    n_snapshots, interval, snapshot_duration : int, float, float
        Number of snapshots, their spacing (s) and length (s).
    ts : float
        Sampling period in seconds (default 1/25600 s, PRONOSTIA's 25.6 kHz).
    rpm : float
        Shaft speed.
    onset, growth, initial_severity : float
        Fault onset (s), growth rate (1/s) and initial impulse strength (N s).
    fault : str
        One of :data:`FAULT_TYPES`.
    healthy_snapshots, identify_snapshots : int
        Snapshots for the thresholds and for the identification.
    revolutions, k : float
        Moving-average length (revolutions) and threshold multiple.
    seed : int
        Seed of the snapshot seeds.
    simulator : BearingSimulator, optional
        Replaces ``BearingSimulator(ts=ts, rpm=rpm)``.
    fs : float, optional
        Deprecated: the sampling rate in Hz instead of ``ts``.

    Returns
    -------
    RunToFailureResult

    Examples
    --------
    >>> from orthodiff.detection import run_to_failure
    >>> res = run_to_failure(n_snapshots=7, onset=40.0, growth=0.05, initial_severity=1e-4,
    ...                      healthy_snapshots=4, ts=1 / 12000, rpm=3600.0)
    >>> bool(res.residual[-1] > res.threshold.upper)
    True
    """
    if fs is not None:
        ts = sampling_period(fs=fs, where="run_to_failure")
    n_snapshots = check_int("n_snapshots", n_snapshots, 2)
    healthy_snapshots = check_int("healthy_snapshots", healthy_snapshots, 3)
    if healthy_snapshots >= n_snapshots:
        raise ValueError(f"healthy_snapshots={healthy_snapshots} must be < n_snapshots="
                         f"{n_snapshots}")
    sim = simulator or BearingSimulator(ts=ts, rpm=rpm)
    rng = np.random.default_rng(seed)
    times = np.arange(n_snapshots) * float(interval)
    sev = np.where(times >= onset, initial_severity * np.exp(growth * (times - onset)), 0.0)
    recs = [sim.simulate(snapshot_duration, fault=fault if s > 0 else None,
                         severity=float(s) if s > 0 else None,
                         seed=int(rng.integers(2**31)), t0=float(t0)).channel()
            for t0, s in zip(times, sev)]
    model = fit_bearing_model(recs[:identify_snapshots], sim.ts, rpm=sim.rpm,
                              revolutions=revolutions)
    res = np.array([np.nanmean(model.residual(r)) for r in recs])
    rms = np.array([float(np.sqrt(np.mean(r**2))) for r in recs])
    th = GaussianThreshold.fit(res[:healthy_snapshots], k=k, sided="upper", min_samples=3)
    th_rms = GaussianThreshold.fit(rms[:healthy_snapshots], k=k, sided="upper", min_samples=3)
    i1 = th.first_alarm(res)
    i2 = th_rms.first_alarm(rms)
    return RunToFailureResult(times=times, residual=res, rms=rms, severity=sev, threshold=th,
                              rms_threshold=th_rms,
                              first_residual_alarm=None if i1 is None else float(times[i1]),
                              first_rms_alarm=None if i2 is None else float(times[i2]),
                              onset=float(onset))
