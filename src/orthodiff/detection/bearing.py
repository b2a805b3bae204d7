"""Model-based fault detection for rolling-element bearings (thesis 4.2).

Model (4.5): ``m_b x'' + d x' + c x = u0 u + f + h`` with a harmonic input ``u`` at the shaft
frequency, slowly varying ``h`` and the fault force ``f`` (impulse trains at the bearing's
characteristic frequencies); the accelerometer measures ``y = x''`` plus noise.  Eliminating
``u`` and ``h`` gives (4.6)/(4.7): in the fault-free case
``y'''' + p3 y''' + p2 y'' + p1 y' + p0 y = 0`` with ``p3 = d/m_b``, ``p2 = c/m_b + w_u^2``,
``p1 = w_u^2 d/m_b``, ``p0 = w_u^2 c/m_b``.

* :func:`identify` estimates ``p0..p3`` by least squares over the outputs of Jacobi
  differentiators of orders 0..4 (alpha = beta > 3, N = 0, window from a cutoff), 4.2.2;
* :class:`BearingModel` computes the residual (4.8a) ``rbar = y^(4) + sum p_i y^(i)``, the
  moving average (4.9) of ``|rbar|`` over a number of revolutions normalised by ``kappa``, the
  angle-based version (4.8b) for a varying speed, and the threshold for a false-alarm
  probability (4.2.3);
* :class:`MultiAxisModel` sums the residuals of several axes (the Torino rig);
* :class:`BearingSimulator` generates the synthetic vibrations the tests and examples use;
* :func:`run_to_failure` is the PRONOSTIA-like scenario of Fig. 4.19.

About the identified parameters: when the structure is also excited by broadband forces that
the model does not contain (as in any real machine, and in the simulator's ``broadband_rms``),
least squares over the equation error does not return the physical ``d/m_b`` and ``c/m_b`` but
the polynomial that best annihilates the fault-free vibration: the residual then acts as a
whitening filter of the healthy signal, which is what detection needs.  On data that satisfy
(4.7) exactly the physical values are recovered (tested).
"""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np
from scipy import signal

from .._validation import (
    OrthodiffWarning,
    as_float_array,
    check_choice,
    check_int,
    check_positive,
    check_real,
)
from ..families.jacobi import Jacobi
from .threshold import GaussianThreshold

__all__ = [
    "BearingGeometry", "SKF_6205_2RS", "SKF_6203_2RS", "FAULT_TYPES", "VibrationRecord",
    "BearingSimulator", "BearingModel", "MultiAxisModel", "MonitorResult", "identify",
    "run_to_failure", "RunToFailureResult", "severity_for_diameter", "BearingWarning",
    "envelope_spectrum",
]

FAULT_TYPES = ("outer-race", "inner-race", "ball")
INCH = 0.0254


class BearingWarning(OrthodiffWarning):
    """Something about bearing data deserves attention (e.g. a poorly conditioned fit)."""


# ====================================================================== geometry


@dataclass(frozen=True)
class BearingGeometry:
    """Rolling-element bearing geometry and its characteristic frequencies.

    Ratios to the shaft frequency ``fr`` (McFadden & Smith 1984), ``r = d/D cos(phi)``:
    ``bpfo = n/2 (1 - r)``, ``bpfi = n/2 (1 + r)``, ``ftf = (1 - r)/2``,
    ``bsf = D/(2 d) (1 - r^2)`` (ball spin).  A ball defect strikes both races once per spin,
    so its impacts come at ``2 bsf`` (the "rolling element" frequency CWRU lists).

    Examples
    --------
    >>> from orthodiff.detection.bearing import SKF_6205_2RS
    >>> [round(v, 4) for v in (SKF_6205_2RS.bpfi, SKF_6205_2RS.bpfo, SKF_6205_2RS.ftf,
    ...                        2 * SKF_6205_2RS.bsf)]
    [5.4152, 3.5848, 0.3983, 4.7134]
    """

    n_elements: int
    ball_diameter: float  # m
    pitch_diameter: float  # m
    contact_angle: float = 0.0  # rad
    name: str = "custom"

    def __post_init__(self):
        check_int("n_elements", self.n_elements, 1)
        check_positive("ball_diameter", self.ball_diameter)
        check_positive("pitch_diameter", self.pitch_diameter)
        if self.ball_diameter >= self.pitch_diameter:
            raise ValueError(f"ball_diameter={self.ball_diameter!r} must be smaller than "
                             f"pitch_diameter={self.pitch_diameter!r}")

    @property
    def _r(self) -> float:
        return self.ball_diameter / self.pitch_diameter * math.cos(self.contact_angle)

    @property
    def bpfo(self) -> float:
        return self.n_elements / 2 * (1 - self._r)

    @property
    def bpfi(self) -> float:
        return self.n_elements / 2 * (1 + self._r)

    @property
    def ftf(self) -> float:
        return (1 - self._r) / 2

    @property
    def bsf(self) -> float:
        return self.pitch_diameter / (2 * self.ball_diameter) * (1 - self._r**2)

    def impact_ratio(self, fault: str) -> float:
        """Impacts per shaft revolution of a localised ``fault``."""
        _check_fault(fault)
        return {"outer-race": self.bpfo, "inner-race": self.bpfi, "ball": 2 * self.bsf}[fault]

    def frequencies(self, shaft_hz: float) -> dict:
        """Characteristic frequencies in Hz at a shaft frequency ``shaft_hz``."""
        f = check_positive("shaft_hz", shaft_hz)
        return {"shaft": f, "bpfo": self.bpfo * f, "bpfi": self.bpfi * f, "ftf": self.ftf * f,
                "bsf": self.bsf * f, "ball_impacts": 2 * self.bsf * f}


#: Drive-end bearing of the CWRU rig (dimensions in inches from the data set's description).
SKF_6205_2RS = BearingGeometry(9, 0.3126 * INCH, 1.537 * INCH, 0.0, "6205-2RS JEM SKF")
#: Fan-end bearing of the CWRU rig.
SKF_6203_2RS = BearingGeometry(8, 0.2656 * INCH, 1.122 * INCH, 0.0, "6203-2RS JEM SKF")


def _check_fault(fault):
    check_choice("fault", fault, FAULT_TYPES)


def severity_for_diameter(mil: float) -> float:
    """Impulse strength (N s) the simulator uses for a defect of ``mil`` thousandths of an
    inch: ``3e-5 * mil / 7`` (a stated assumption: proportional to the defect size, the
    7-mil defect of CWRU being the smallest synthetic fault)."""
    return 3e-5 * check_positive("mil", mil) / 7.0


# ====================================================================== records


@dataclass(frozen=True, eq=False)
class VibrationRecord:
    """Vibration channels sampled at ``fs`` with optional speed information.

    Attributes
    ----------
    channels : dict
        Name -> 1-D array (acceleration).
    fs : float
        Sampling frequency in Hz.
    rpm : float or None
        Nominal shaft speed.
    angle, speed : ndarray or None
        Shaft angle (rad) and speed (rad/s) at the samples, when known.
    meta : dict
        Source, fault type, impact times, ...
    """

    channels: dict
    fs: float
    rpm: float | None = None
    angle: np.ndarray | None = None
    speed: np.ndarray | None = None
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        check_positive("fs", self.fs)
        if not self.channels:
            raise ValueError("a record needs at least one channel")
        if self.rpm is not None:
            object.__setattr__(self, "rpm", check_positive("rpm", self.rpm))

    @property
    def names(self) -> tuple:
        return tuple(self.channels)

    def channel(self, name: str | None = None) -> np.ndarray:
        """One channel (the first one by default)."""
        if name is None:
            return self.channels[self.names[0]]
        if name not in self.channels:
            raise ValueError(f"channel={name!r} is not in the record; it has {self.names}")
        return self.channels[name]

    @property
    def n_samples(self) -> int:
        return int(np.size(self.channel()))

    @property
    def duration(self) -> float:
        return self.n_samples / self.fs


# ====================================================================== simulator


def _noise(kind: str, n: int, rms: float, rng: np.random.Generator) -> np.ndarray:
    if rms == 0 or n == 0:
        return np.zeros(n)
    if kind == "uniform-poly":  # the variable of Fig. 4.11: eps^5 + sqrt(eps + 1)
        e = rng.uniform(-0.5, 0.5, n)
        v = e**5 + np.sqrt(e + 1)
        mean = 1.0 / 6.0 * 0.0 + 2.0 / 3.0 * (1.5**1.5 - 0.5**1.5)  # E[eps^5] = 0
    elif kind == "gaussian":
        v, mean = rng.standard_normal(n), 0.0
    elif kind == "laplace":
        v, mean = rng.laplace(size=n), 0.0
    elif kind == "student-t":
        v, mean = rng.standard_t(5, size=n), 0.0
    else:
        raise ValueError(f"noise={kind!r} must be one of {NOISE_KINDS}")
    v = v - mean
    std = {"uniform-poly": None, "gaussian": 1.0, "laplace": math.sqrt(2.0),
           "student-t": math.sqrt(5.0 / 3.0)}[kind]
    if std is None:
        # Var[eps^5 + sqrt(eps+1)] for eps ~ U(-1/2, 1/2), by Gauss-Legendre (exact enough)
        x, w = np.polynomial.legendre.leggauss(64)
        u = 0.5 * x
        f = u**5 + np.sqrt(u + 1)
        m1 = 0.5 * np.dot(w, f)
        std = math.sqrt(0.5 * np.dot(w, f * f) - m1 * m1)
        v = v + mean - m1
    return v * (rms / std)


NOISE_KINDS = ("uniform-poly", "gaussian", "laplace", "student-t")


@dataclass(frozen=True)
class BearingSimulator:
    """Synthetic bearing-housing acceleration from the lumped model (4.5).

    The pedestal (mass ``mass``, natural frequency ``natural_frequency`` Hz, damping ratio
    ``damping_ratio``) is driven by: the harmonic input at the shaft angle (amplitude chosen so
    that the steady-state acceleration amplitude is ``harmonic_acceleration``); a slowly varying
    force ``h`` (``h_amplitude`` N at ``h_frequency`` Hz, so ``h'' ~ 0``); a broadband force
    standing for the healthy bearing's roughness and the machine (scaled so that its
    acceleration has RMS ``broadband_rms``; it is not in the model (4.5), like in real data);
    and, for a fault, half-sine impact pulses of duration ``pulse_duration`` and area
    ``severity`` (N s) at the fault's impact angles: every ``1/bpfo`` revolution (outer race,
    constant amplitude: the defect sits in the load zone), every ``1/bpfi`` revolution with the
    amplitude modulated by the shaft rotation ``(1 + cos(shaft angle))/2`` (inner race), every
    ``1/(2 bsf)`` with the amplitude modulated by the cage rotation (ball), each impact
    jittered by ``slip`` (relative, random) as bearings slip.  The speed may vary:
    ``rpm (1 + speed_variation sin(2 pi speed_variation_hz t))``.  The accelerometer adds
    non-Gaussian noise (``noise`` kind, RMS ``noise_rms``).  The continuous model is
    integrated exactly for piecewise-linear forces (first-order hold) at ``oversample`` times
    the sampling rate and read at the sampling instants.

    Calibration (chosen, stated): m_b = 1 kg, 2.9 kHz resonance with 3 % damping, 1 m/s^2
    shaft harmonic, 0.05 m/s^2 broadband vibration, 0.02 m/s^2 noise; the smallest synthetic
    fault (7 mil, :func:`severity_for_diameter`) has 3e-5 N s impacts, which raise the RMS of
    the raw acceleration by about one per cent only.

    Examples
    --------
    >>> from orthodiff.detection import BearingSimulator
    >>> rec = BearingSimulator().simulate(0.1, fault="outer-race", seed=0)
    >>> rec.fs, rec.n_samples, rec.meta["fault"]
    (12000.0, 1200, 'outer-race')
    """

    fs: float = 12000.0
    rpm: float = 1797.0
    geometry: BearingGeometry = SKF_6205_2RS
    mass: float = 1.0
    natural_frequency: float = 2900.0
    damping_ratio: float = 0.03
    harmonic_acceleration: float = 1.0
    h_amplitude: float = 5.0
    h_frequency: float = 0.2
    broadband_rms: float = 0.05
    noise: str = "uniform-poly"
    noise_rms: float = 0.02
    pulse_duration: float = 1.5e-4
    slip: float = 0.01
    speed_variation: float = 0.0
    speed_variation_hz: float = 0.5
    oversample: int = 8

    def __post_init__(self):
        object.__setattr__(self, "fs", check_positive("fs", self.fs))
        for name in ("rpm", "mass", "natural_frequency", "damping_ratio", "pulse_duration"):
            check_positive(name, getattr(self, name))
        for name in ("harmonic_acceleration", "h_amplitude", "broadband_rms", "noise_rms",
                     "slip", "speed_variation", "speed_variation_hz", "h_frequency"):
            if check_real(name, getattr(self, name)) < 0:
                raise ValueError(f"{name}={getattr(self, name)!r} must be >= 0")
        if self.noise not in NOISE_KINDS:
            raise ValueError(f"noise={self.noise!r} must be one of {NOISE_KINDS}")
        check_int("oversample", self.oversample, 1)
        if self.natural_frequency >= self.fs / 2:
            raise ValueError(f"natural_frequency={self.natural_frequency!r} Hz must be below "
                             f"the Nyquist frequency {self.fs / 2!r} Hz")
        if self.speed_variation >= 1:
            raise ValueError(f"speed_variation={self.speed_variation!r} must be < 1")

    @property
    def shaft_hz(self) -> float:
        return self.rpm / 60.0

    @property
    def true_parameters(self) -> np.ndarray:
        """``(p0, p1, p2, p3)`` of (4.7) at the nominal speed."""
        wn = 2 * math.pi * self.natural_frequency
        a = 2 * self.damping_ratio * wn
        b = wn * wn
        wu = 2 * math.pi * self.shaft_hz
        return np.array([wu**2 * b, wu**2 * a, b + wu**2, a])

    def _tf(self, h: float):
        wn = 2 * math.pi * self.natural_frequency
        a = 2 * self.damping_ratio * wn
        m = self.mass
        c = m * wn * wn
        A = [[0.0, 1.0], [-c / m, -a]]
        sysd = signal.StateSpace(A, [[0.0], [1.0 / m]], [[-c / m, -a]], [[1.0 / m]]
                                 ).to_discrete(h, method="foh")
        b, aa = signal.ss2tf(sysd.A, sysd.B, sysd.C, sysd.D)
        return np.ravel(b), np.ravel(aa)

    def simulate(self, duration: float, *, fault: str | None = None,
                 severity: float | None = None, seed: int | None = None,
                 burn_in: float = 0.1, t0: float = 0.0) -> VibrationRecord:
        """Simulate ``duration`` seconds; ``fault`` in :data:`FAULT_TYPES` or None (healthy);
        ``severity`` the impulse strength in N s (default: the 7-mil fault)."""
        duration = check_positive("duration", duration)
        if fault is not None:
            _check_fault(fault)
        sev = severity_for_diameter(7) if severity is None else check_real("severity", severity)
        if sev < 0:
            raise ValueError(f"severity={severity!r} must be >= 0")
        rng = np.random.default_rng(seed)
        os_ = self.oversample
        h = 1.0 / (self.fs * os_)
        n = int(round(duration * self.fs))
        nb = int(round(burn_in * self.fs))
        nf = (n + nb) * os_
        t = (np.arange(nf) - nb * os_) * h + t0  # time 0 = first returned sample (+ t0)
        w0 = 2 * math.pi * self.shaft_hz
        if self.speed_variation:
            ws = 2 * math.pi * self.speed_variation_hz
            speed = w0 * (1 + self.speed_variation * np.sin(ws * t))
            phase = w0 * (t + self.speed_variation * (1 - np.cos(ws * t)) / ws)
        else:
            speed = np.full(nf, w0)
            phase = w0 * t
        phase = phase + rng.uniform(0, 2 * math.pi)
        wn = 2 * math.pi * self.natural_frequency
        a = 2 * self.damping_ratio * wn
        # force per unit mass giving the requested acceleration amplitude at the nominal speed
        gain = w0**2 / abs(complex(wn * wn - w0 * w0, a * w0))
        F = (self.harmonic_acceleration / gain * self.mass) * np.cos(phase)
        F += self.h_amplitude * np.sin(2 * math.pi * self.h_frequency * t)
        b, aa = self._tf(h)
        if self.broadband_rms:
            wnoise = rng.standard_normal(nf)
            imp = signal.lfilter(b, aa, np.r_[1.0, np.zeros(20 * os_ * int(
                self.fs / max(self.damping_ratio * self.natural_frequency, 1.0)) + 100)])
            F += wnoise * (self.broadband_rms / math.sqrt(np.sum(imp**2)))
        impacts = np.empty(0)
        if fault is not None and sev > 0:
            ratio = self.geometry.impact_ratio(fault)
            cyc = ratio * phase / (2 * math.pi)  # impact index as a function of time
            k0, k1 = math.ceil(cyc[0]), math.floor(cyc[-1])
            idx = np.arange(k0, k1 + 1, dtype=float)
            idx = idx + self.slip * rng.uniform(-0.5, 0.5, idx.size)
            impacts = np.interp(idx, cyc, t)
            if fault == "inner-race":
                ang = np.interp(impacts, t, phase)
                amp = 0.5 * (1 + np.cos(ang))
            elif fault == "ball":
                ang = np.interp(impacts, t, phase) * self.geometry.ftf
                amp = 0.5 * (1 + np.cos(ang))
            else:
                amp = np.ones(impacts.size)
            tp = self.pulse_duration
            npk = int(math.ceil(tp / h)) + 2
            for ti, ai in zip(impacts, amp):
                k = int((ti - t[0]) / h)
                kk = np.arange(k, min(nf, k + npk))
                s = (t[kk] - ti) / tp
                F[kk] += np.where((s >= 0) & (s <= 1), np.sin(math.pi * s), 0.0) * (
                    ai * sev * math.pi / (2 * tp))
        acc = signal.lfilter(b, aa, F)[nb * os_ :: os_]
        y = acc + _noise(self.noise, acc.size, self.noise_rms, rng)
        ts_idx = slice(nb * os_, None, os_)
        return VibrationRecord(
            channels={"acc": y}, fs=self.fs, rpm=self.rpm, angle=phase[ts_idx].copy(),
            speed=speed[ts_idx].copy(),
            meta={"source": "simulator", "fault": fault, "severity": sev if fault else 0.0,
                  "impact_times": impacts[impacts >= t0].tolist(),
                  "clean": acc})


# ====================================================================== identification


def _jacobi_filters(d: Jacobi, ts: float):
    return tuple(d.discretize(ts, order=i) for i in range(5))


def default_differentiator(fs: float, *, cutoff_hz: float = 1500.0, alpha: float = 8.0
                           ) -> Jacobi:
    """Jacobi alpha = beta = 8, N = 0, window from a 1.5 kHz cutoff rounded to samples (the
    choice used throughout: its fourth-derivative FIR has an error norm near -49 dB at 12 kHz)."""
    fs = check_positive("fs", fs)
    return Jacobi.from_cutoff(2 * math.pi * cutoff_hz, alpha=alpha, beta=alpha, N=0,
                              ts=1.0 / fs)


def _regressors(filters, y: np.ndarray) -> np.ndarray:
    L = filters[0].window
    return np.array([f.apply(y) for f in filters])[:, L - 1 :]


def identify(data, fs: float, *, rpm: float | None = None,
             differentiator: Jacobi | None = None, cutoff_hz: float = 1500.0,
             alpha: float = 8.0, revolutions: float = 3.0, min_rows: int = 200,
             max_condition: float = 1e8) -> BearingModel:
    """Least-squares identification of ``p0..p3`` in (4.7) from fault-free acceleration.

    Parameters
    ----------
    data : array_like or sequence of array_like
        One fault-free record or several segments (e.g. PRONOSTIA snapshots); each segment is
        filtered separately and the equations are stacked.
    fs : float
        Sampling frequency in Hz.
    rpm : float, optional
        Nominal shaft speed (needed for the moving average over revolutions).
    differentiator : Jacobi, optional
        alpha = beta > 3, N = 0 (default :func:`default_differentiator` from ``cutoff_hz`` and
        ``alpha``).
    min_rows : int
        Minimal number of valid equations (samples after the filter warm-up).
    max_condition : float
        Largest accepted condition number of the column-scaled regressor matrix.

    Returns
    -------
    BearingModel
        Without threshold; use :meth:`BearingModel.calibrate`.
    """
    fs = check_positive("fs", fs)
    d = default_differentiator(fs, cutoff_hz=cutoff_hz, alpha=alpha) if differentiator is None \
        else differentiator
    if not isinstance(d, Jacobi):
        raise ValueError(f"differentiator={d!r} must be a Jacobi differentiator")
    if not (d.alpha > 3 and d.beta > 3):
        raise ValueError(f"alpha={d.alpha!r}, beta={d.beta!r} must exceed 3 (fourth derivative "
                         "transferred to the kernel, 4.2.2)")
    segs = _segments(data)
    ts = 1.0 / fs
    with warnings.catch_warnings():
        from .._validation import WindowRoundingWarning

        warnings.simplefilter("ignore", WindowRoundingWarning)
        filters = _jacobi_filters(d, ts)
    L = filters[0].window
    rows = []
    for i, s in enumerate(segs):
        if s.size < L:
            raise ValueError(f"segment {i} has {s.size} samples, fewer than the differentiator "
                             f"window of {L} samples")
        rows.append(_regressors(filters, s))
    Z = np.concatenate(rows, axis=1)
    if Z.shape[1] < min_rows:
        raise ValueError(
            f"too little fault-free data: {Z.shape[1]} equations after the {L}-sample warm-up, "
            f"at least min_rows={min_rows} are needed (give more samples)"
        )
    A = Z[:4].T
    b = -Z[4]
    scale = np.linalg.norm(A, axis=0)
    if not np.all(scale > 0) or not np.all(np.isfinite(scale)):
        raise ValueError("unidentifiable model: a derivative of the data vanishes identically "
                         "(constant or polynomial data cannot identify p0..p3)")
    As = A / scale
    cond = float(np.linalg.cond(As))
    if not cond < max_condition:
        raise ValueError(
            f"unidentifiable model: the regressors are (nearly) linearly dependent (condition "
            f"number {cond:.3g} >= max_condition={max_condition:.3g}); the data do not excite "
            "(4.7) enough, e.g. a single sinusoid"
        )
    sol, *_ = np.linalg.lstsq(As, b, rcond=None)
    p = sol / scale
    fit_err = float(np.linalg.norm(A @ p - b) / np.linalg.norm(b))
    return BearingModel(p=tuple(float(v) for v in p), fs=fs, rpm=rpm, differentiator=d,
                        revolutions=revolutions,
                        diagnostics={"condition": cond, "relative_fit_error": fit_err,
                                     "equations": int(Z.shape[1]), "window": L})


def _segments(data) -> list[np.ndarray]:
    if isinstance(data, np.ndarray) and data.ndim == 1:
        segs = [data]
    elif isinstance(data, (list, tuple)) and data and np.ndim(data[0]) == 1:
        segs = list(data)
    else:
        arr = as_float_array("data", data)
        if arr.ndim != 1:
            raise ValueError(f"data must be 1-D or a list of 1-D segments, got shape {arr.shape}")
        segs = [arr]
    out = []
    for i, s in enumerate(segs):
        a = as_float_array(f"segment {i}", s)
        if a.ndim != 1:
            raise ValueError(f"segment {i} must be 1-D, got shape {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"segment {i} contains NaN or inf")
        out.append(a)
    return out


# ====================================================================== model and residuals


@dataclass(frozen=True)
class MonitorResult:
    """Residual statistics and verdict of :meth:`BearingModel.monitor`."""

    verdict: str
    residual: np.ndarray = field(repr=False)
    threshold: float
    mean: float
    maximum: float
    fraction_above: float
    first_alarm: float | None

    def to_dict(self) -> dict:
        return {"verdict": self.verdict, "threshold": self.threshold, "mean": self.mean,
                "max": self.maximum, "fraction_above": self.fraction_above,
                "first_alarm": self.first_alarm, "ratio_max": self.maximum / self.threshold}


@dataclass(frozen=True, eq=False)
class BearingModel:
    """Identified model (4.7) with its residual generators and threshold.

    Attributes
    ----------
    p : tuple
        ``(p0, p1, p2, p3)``.
    fs : float
        Sampling frequency (Hz) the model was identified at; other rates are refused.
    rpm : float or None
        Nominal shaft speed.
    differentiator : Jacobi
        The continuous design behind the five FIR filters.
    revolutions : float
        Length of the moving average (4.9) in revolutions (3 in the thesis).
    threshold : GaussianThreshold or None
        Set by :meth:`calibrate`.
    """

    p: tuple
    fs: float
    rpm: float | None
    differentiator: Jacobi
    revolutions: float = 3.0
    threshold: GaussianThreshold | None = None
    diagnostics: dict = field(default_factory=dict, compare=False)

    def __post_init__(self):
        if len(self.p) != 4:
            raise ValueError(f"p={self.p!r} must hold p0, p1, p2, p3")
        object.__setattr__(self, "p", tuple(check_real("p", v) for v in self.p))
        check_positive("fs", self.fs)
        check_positive("revolutions", self.revolutions)
        if self.rpm is not None:
            check_positive("rpm", self.rpm)

    # ------------------------------------------------------------------ filters
    @property
    def ts(self) -> float:
        return 1.0 / self.fs

    @cached_property
    def filters(self) -> tuple:
        with warnings.catch_warnings():
            from .._validation import WindowRoundingWarning

            warnings.simplefilter("ignore", WindowRoundingWarning)
            return _jacobi_filters(self.differentiator, self.ts)

    @cached_property
    def rbar_filter(self):
        """One FIR realising (4.8a): ``taps4 + sum p_i taps_i``."""
        from .residual import LinearResidual, ResidualTerm

        terms = [ResidualTerm(self.filters[4], 1.0, "y")]
        terms += [ResidualTerm(self.filters[i], self.p[i], "y") for i in range(4)]
        res = LinearResidual(tuple(terms), combine=True, name="bearing-rbar")
        return res.terms[0].filter

    @property
    def shaft_rad_s(self) -> float | None:
        return None if self.rpm is None else 2 * math.pi * self.rpm / 60.0

    def _omega2(self) -> float:
        if self.rpm is not None:
            return self.shaft_rad_s**2
        p1, p3 = self.p[1], self.p[3]
        return p1 / p3 if p3 != 0 and p1 / p3 > 0 else 0.0

    def kappa(self, omega=None) -> np.ndarray | float:
        """``kappa = int |g''''(t) + w^2 g''(t)| dt`` (4.8b) at shaft speed(s) ``omega`` rad/s
        (default: the nominal speed; without rpm ``p1/p3``), by the FIR taps."""
        t4 = self.filters[4].taps
        t2 = self.filters[2].taps
        if omega is None:
            return float(np.sum(np.abs(t4 + self._omega2() * t2)))
        w = as_float_array("omega", omega)
        return np.abs(t4[None, :] + (w.ravel() ** 2)[:, None] * t2[None, :]).sum(1).reshape(
            w.shape)

    @property
    def average_samples(self) -> int:
        """Samples in the moving average: ``revolutions`` shaft revolutions."""
        if self.rpm is None:
            raise ValueError("the model has no rpm; the moving average over revolutions (4.9) "
                             "needs the shaft speed (identify(..., rpm=...))")
        return max(1, int(round(self.revolutions * self.fs * 60.0 / self.rpm)))

    def _check(self, y, fs):
        y = as_float_array("y", y)
        if y.ndim != 1:
            raise ValueError(f"y must be 1-D, got shape {y.shape}")
        if fs is not None and not math.isclose(check_positive("fs", fs), self.fs,
                                               rel_tol=1e-9):
            raise ValueError(f"fs={fs!r} Hz does not match the model's fs={self.fs!r} Hz "
                             "(identify a model at this sampling rate)")
        need = self.filters[0].window
        if y.size < need:
            raise ValueError(f"y has {y.size} samples, fewer than the window of {need}")
        return y

    # ------------------------------------------------------------------ residuals
    def residual_bar(self, y, *, fs: float | None = None) -> np.ndarray:
        """(4.8a) ``rbar = y^(4) + sum_i p_i y^(i)`` (NaN during the warm-up)."""
        return self.rbar_filter.apply(self._check(y, fs))

    def residual(self, y, *, fs: float | None = None) -> np.ndarray:
        """(4.9): ``(1/(N kappa)) sum of |rbar|`` over the last N samples (``revolutions``
        shaft revolutions); NaN until the window is full."""
        rb = self.residual_bar(y, fs=fs)
        N = self.average_samples
        return _moving_mean_abs(rb, N) / self.kappa()

    def speed_parameters(self, omega) -> np.ndarray:
        """``p_i`` at shaft speed(s) ``omega`` (rad/s): the identified polynomial divided by
        ``s^2 + w0^2`` at the nominal speed, ``(s^2 + w^2)(s^2 + a s + b) + r1 s + r0`` (this
        reproduces the identified p at w0).  Shape ``(4,) + omega.shape``."""
        if self.rpm is None:
            raise ValueError("speed-dependent parameters need the model's nominal rpm")
        w2 = as_float_array("omega", omega) ** 2
        w02 = self.shaft_rad_s**2
        p0, p1, p2, p3 = self.p
        a, b = p3, p2 - w02
        r1, r0 = p1 - w02 * a, p0 - w02 * b
        return np.array([w2 * b + r0, w2 * a + r1, b + w2, np.full(w2.shape, a)])

    def residual_angle(self, y, *, angle=None, speed=None, fs: float | None = None
                       ) -> np.ndarray:
        """(4.8b) for a varying speed: ``rbar`` with the speed-dependent parameters, averaged
        over the last ``revolutions`` revolutions of the shaft angle and normalised by
        ``kappa(w(t))``: ``r_k = sum_{phi_j > phi_k - phi_1} |rbar_j| dphi_j / (phi_1 kappa_k)``
        with ``phi_1 = 2 pi revolutions`` (equal to (4.9) at constant speed).

        Give the measured shaft ``angle`` (rad) or ``speed`` (rad/s) at the samples.
        """
        y = self._check(y, fs)
        n = y.size
        if (angle is None) == (speed is None):
            raise ValueError("give exactly one of angle or speed")
        if angle is not None:
            phi = as_float_array("angle", angle)
            if phi.shape != (n,):
                raise ValueError(f"angle has shape {phi.shape}; it must match y ({n},)")
            w = np.gradient(phi, self.ts)
        else:
            w = as_float_array("speed", speed)
            if w.shape != (n,):
                raise ValueError(f"speed has shape {w.shape}; it must match y ({n},)")
            phi = np.concatenate([[0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) * self.ts)])
        if not np.all(np.isfinite(phi)) or np.any(np.diff(phi) <= 0):
            raise ValueError("the shaft angle must increase strictly (the speed must be > 0)")
        f = self.filters
        delay = f[0].delay
        t = np.arange(n) * self.ts
        w_est = np.interp(t - delay, t, w)  # speed at the instant the filters estimate
        P = self.speed_parameters(w_est)
        rb = f[4].apply(y)
        for i in range(4):
            rb = rb + P[i] * f[i].apply(y)
        dphi = np.empty(n)
        dphi[0] = phi[1] - phi[0]
        dphi[1:] = np.diff(phi)
        phi1 = 2 * math.pi * self.revolutions
        v = np.abs(rb) * dphi
        bad = ~np.isfinite(v)
        cs = np.concatenate([[0.0], np.cumsum(np.where(bad, 0.0, v))])
        cb = np.concatenate([[0], np.cumsum(bad)])
        # samples with phi_j > phi_k - phi_1 (half a step of tolerance: at constant speed with a
        # whole number of samples per window this is exactly the window of (4.9))
        start = np.searchsorted(phi, phi - phi1 + 0.5 * dphi, side="right")
        k = np.arange(n)
        out = (cs[k + 1] - cs[start]) / (phi1 * self.kappa(w_est))
        full = phi - phi[0] >= phi1 - 0.5 * dphi
        out[(cb[k + 1] - cb[start] > 0) | ~full] = np.nan
        return out

    def stream(self) -> BearingResidualStream:
        """Streaming (4.9) residual; any chunking equals :meth:`residual`."""
        return BearingResidualStream(self)

    # ------------------------------------------------------------------ thresholds
    def calibrate(self, fault_free, *, k: float | None = 4.0, false_alarm: float | None = None,
                  angle=None, speed=None) -> BearingModel:
        """A copy with the threshold fitted to the residual of fault-free data (one-sided:
        ``mean + k std``; thesis k = 4)."""
        r = self._residual_any(fault_free, angle, speed)
        kk = None if false_alarm is not None else k
        th = GaussianThreshold.fit(r, k=kk, false_alarm=false_alarm, sided="upper",
                                   min_samples=20)
        return replace(self, threshold=th)

    def _residual_any(self, y, angle, speed):
        if isinstance(y, (list, tuple)) and y and np.ndim(y[0]) == 1:
            return np.concatenate([self._residual_any(s, None, None) for s in y])
        if angle is None and speed is None:
            return self.residual(y)
        return self.residual_angle(y, angle=angle, speed=speed)

    def monitor(self, y, *, fs: float | None = None, angle=None, speed=None) -> MonitorResult:
        """Residual, statistics and verdict (``"fault"`` if the residual ever exceeds the
        threshold, else ``"healthy"``)."""
        if self.threshold is None:
            raise ValueError("the model has no threshold; call calibrate(fault_free) first")
        if fs is not None:
            self._check(y, fs)
        r = self._residual_any(y, angle, speed)
        return _verdict(r, self.threshold, self.ts)

    # ------------------------------------------------------------------ export
    def to_dict(self) -> dict:

        return {"type": "bearing-model", "p": list(self.p), "fs": self.fs, "rpm": self.rpm,
                "revolutions": self.revolutions,
                "differentiator": self.differentiator.to_dict(),
                "threshold": None if self.threshold is None else self.threshold.to_dict(),
                "diagnostics": self.diagnostics}

    def to_json(self, **kw) -> str:
        return json.dumps(self.to_dict(), **kw)

    @classmethod
    def from_dict(cls, d: dict) -> BearingModel:
        from ..families.base import Differentiator

        if not isinstance(d, dict) or d.get("type") != "bearing-model":
            raise ValueError("not a bearing model: the dict needs type='bearing-model'")
        th = d.get("threshold")
        return cls(p=tuple(d["p"]), fs=d["fs"], rpm=d.get("rpm"),
                   differentiator=Differentiator.from_dict(d["differentiator"]),
                   revolutions=d.get("revolutions", 3.0),
                   threshold=None if th is None else GaussianThreshold.from_dict(th),
                   diagnostics=d.get("diagnostics", {}))

    @classmethod
    def from_json(cls, s: str) -> BearingModel:
        try:
            d = json.loads(s)
        except (TypeError, json.JSONDecodeError) as exc:
            raise ValueError(f"not valid JSON: {exc}") from None
        return cls.from_dict(d)


def _verdict(r: np.ndarray, th: GaussianThreshold, ts: float) -> MonitorResult:
    fin = r[np.isfinite(r)]
    if fin.size == 0:
        raise ValueError("the record is too short: the residual has no valid sample (it needs "
                         "the filter window plus the moving average)")
    alarms = th.exceeds(r)
    first = th.first_alarm(r)
    return MonitorResult(verdict="fault" if alarms.any() else "healthy", residual=r,
                         threshold=th.upper, mean=float(fin.mean()), maximum=float(fin.max()),
                         fraction_above=float(alarms.sum() / fin.size),
                         first_alarm=None if first is None else first * ts)


def _moving_mean_abs(x: np.ndarray, N: int) -> np.ndarray:
    """Trailing mean of |x| over N samples; NaN while the window is incomplete or holds NaN."""
    a = np.abs(x)
    out = np.full(a.shape, np.nan)
    if a.size >= N:
        out[N - 1 :] = np.convolve(a, np.full(N, 1.0 / N), mode="valid")
    return out


class BearingResidualStream:
    """Streaming runner of the (4.9) residual of a :class:`BearingModel`."""

    def __init__(self, model: BearingModel):
        self.model = model
        self.reset()

    def reset(self) -> None:
        self._fir = self.model.rbar_filter.stream()
        self._N = self.model.average_samples
        self._hist = np.full(self._N - 1, np.nan)
        self._kappa = self.model.kappa()
        self.samples_seen = 0

    def process(self, chunk) -> np.ndarray:
        x = as_float_array("chunk", chunk)
        if x.ndim != 1:
            raise ValueError(f"chunk must be 1-D, got shape {x.shape}")
        rb = np.abs(self._fir.process(x))
        ext = np.concatenate([self._hist, rb])
        N = self._N
        out = np.convolve(ext, np.full(N, 1.0 / N), mode="valid") / self._kappa
        self._hist = ext[ext.size - (N - 1):] if N > 1 else ext[:0]
        self.samples_seen += x.size
        return out

    def step(self, x) -> float:
        return float(self.process(np.array([float(x)]))[0])


@dataclass(frozen=True, eq=False)
class MultiAxisModel:
    """Several axes, one model each; the residual is the sum ``r = sum_i r_i`` (Torino rig)."""

    models: tuple
    threshold: GaussianThreshold | None = None

    def __post_init__(self):
        if not self.models:
            raise ValueError("models must not be empty")
        fs = {m.fs for m in self.models}
        if len(fs) != 1:
            raise ValueError(f"all axes must share one sampling rate, got {sorted(fs)}")

    @classmethod
    def identify(cls, axes, fs: float, **kw) -> MultiAxisModel:
        """One :func:`identify` per axis (rows of ``axes``)."""
        return cls(tuple(identify(np.asarray(a, dtype=float), fs, **kw) for a in axes))

    def residual(self, axes) -> np.ndarray:
        if len(axes) != len(self.models):
            raise ValueError(f"got {len(axes)} axes for a model of {len(self.models)} axes")
        return sum(m.residual(a) for m, a in zip(self.models, axes))

    def calibrate(self, axes, *, k: float | None = 4.0, false_alarm: float | None = None
                  ) -> MultiAxisModel:
        r = self.residual(axes)
        kk = None if false_alarm is not None else k
        return replace(self, threshold=GaussianThreshold.fit(
            r, k=kk, false_alarm=false_alarm, sided="upper", min_samples=20))

    def monitor(self, axes) -> MonitorResult:
        if self.threshold is None:
            raise ValueError("the model has no threshold; call calibrate(fault_free_axes)")
        return _verdict(self.residual(axes), self.threshold, self.models[0].ts)


# ====================================================================== run to failure


@dataclass(frozen=True)
class RunToFailureResult:
    """Per-snapshot residual and raw RMS of :func:`run_to_failure` (Fig. 4.19 data)."""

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
        return {"onset": self.onset, "first_residual_alarm": self.first_residual_alarm,
                "first_rms_alarm": self.first_rms_alarm, "threshold": self.threshold.upper,
                "rms_threshold": self.rms_threshold.upper, "n_snapshots": int(self.times.size)}


def run_to_failure(*, n_snapshots: int = 360, interval: float = 10.0,
                   snapshot_duration: float = 0.1, fs: float = 25600.0, rpm: float = 1800.0,
                   onset: float = 3000.0, growth: float = 0.005 / 60.0,
                   initial_severity: float = 1e-5, fault: str = "outer-race",
                   healthy_snapshots: int = 40, identify_snapshots: int = 3,
                   revolutions: float = 2.0, k: float = 4.0, seed: int = 0,
                   simulator: BearingSimulator | None = None) -> RunToFailureResult:
    """PRONOSTIA-like run to failure: one ``snapshot_duration`` record every ``interval`` s;
    a fault appears at ``onset`` s with strength ``initial_severity`` growing like
    ``exp(growth (t - onset))``.  The model is identified on the first ``identify_snapshots``
    snapshots (0.3 s by default, as the thesis' 0.25 s), the threshold (``k`` std, one-sided)
    is fitted to the snapshot means of the first ``healthy_snapshots``; the same rule is
    applied to the raw RMS for comparison."""
    n_snapshots = check_int("n_snapshots", n_snapshots, 2)
    healthy_snapshots = check_int("healthy_snapshots", healthy_snapshots, 3)
    if healthy_snapshots >= n_snapshots:
        raise ValueError(f"healthy_snapshots={healthy_snapshots} must be < n_snapshots="
                         f"{n_snapshots}")
    sim = simulator or BearingSimulator(fs=fs, rpm=rpm)
    rng = np.random.default_rng(seed)
    times = np.arange(n_snapshots) * float(interval)
    sev = np.where(times >= onset, initial_severity * np.exp(growth * (times - onset)), 0.0)
    recs = [sim.simulate(snapshot_duration, fault=fault if s > 0 else None,
                         severity=float(s) if s > 0 else None,
                         seed=int(rng.integers(2**31)), t0=float(t0)).channel()
            for t0, s in zip(times, sev)]
    model = identify(recs[:identify_snapshots], sim.fs, rpm=sim.rpm, revolutions=revolutions)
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


# ====================================================================== classical baseline


def envelope_spectrum(y, fs: float, *, band: tuple | None = None, order: int = 4):
    """Envelope spectrum (the classical detector): band-pass (Butterworth, ``band`` in Hz),
    Hilbert envelope, spectrum of the mean-removed envelope.  Returns ``(freqs, amplitude)``."""
    fs = check_positive("fs", fs)
    y = as_float_array("y", y)
    if band is not None:
        lo, hi = band
        if not 0 < lo < hi < fs / 2:
            raise ValueError(f"band={band!r} must satisfy 0 < low < high < fs/2={fs / 2!r}")
        sos = signal.butter(order, [lo, hi], btype="bandpass", fs=fs, output="sos")
        y = signal.sosfiltfilt(sos, y)
    env = np.abs(signal.hilbert(y))
    env = env - env.mean()
    spec = np.abs(np.fft.rfft(env)) * 2 / env.size
    return np.fft.rfftfreq(env.size, 1.0 / fs), spec
