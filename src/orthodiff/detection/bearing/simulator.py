"""Synthetic bearing-housing vibration from the lumped model (4.5) of thesis 4.2."""

from __future__ import annotations

import math
from dataclasses import KW_ONLY, dataclass

import numpy as np
from scipy import signal

from ..._validation import check_choice, check_int, check_positive, check_real
from .geometry import FAULT_TYPES, SKF_6205_2RS, BearingGeometry, severity_for_diameter
from .records import VibrationRecord
from .units import accepts_fs

__all__ = ["BearingSimulator", "NOISE_KINDS"]

#: Accelerometer noise distributions of :class:`BearingSimulator`.
NOISE_KINDS = ("uniform-poly", "gaussian", "laplace", "student-t")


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



@accepts_fs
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

    Parameters
    ----------
    ts : float
        Sampling period in seconds (default 1/12000 s, the CWRU rate of 12 kHz).  The
        deprecated ``fs=`` (Hz) is accepted with a :class:`DeprecationWarning`; :attr:`fs`
        reads the rate.
    rpm : float
        Nominal shaft speed.
    geometry : BearingGeometry
        The bearing (default :data:`SKF_6205_2RS`).
    mass, natural_frequency, damping_ratio : float
        Pedestal mass (kg), natural frequency (Hz, below the Nyquist frequency) and damping
        ratio.
    harmonic_acceleration, h_amplitude, h_frequency, broadband_rms : float
        Excitation: shaft-harmonic acceleration amplitude (m/s^2), slow force (N, Hz) and RMS
        of the broadband acceleration (m/s^2).
    noise, noise_rms : str, float
        Accelerometer noise kind (one of :data:`NOISE_KINDS`) and RMS (m/s^2).
    pulse_duration, slip : float
        Duration of an impact pulse (s) and relative random jitter of the impacts.
    speed_variation, speed_variation_hz : float
        Relative amplitude (< 1) and frequency (Hz) of a sinusoidal speed variation.
    oversample : int
        Integration steps per sample.

    Examples
    --------
    >>> from orthodiff.detection import BearingSimulator
    >>> rec = BearingSimulator().simulate(0.1, fault="outer-race", seed=0)
    >>> rec.ts == 1 / 12000, rec.n_samples, rec.meta["fault"]
    (True, 1200, 'outer-race')
    """

    _: KW_ONLY
    ts: float = 1.0 / 12000.0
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
        object.__setattr__(self, "ts", check_positive("ts", self.ts))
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
                             f"the Nyquist frequency 1/(2 ts) = {self.fs / 2!r} Hz")
        if self.speed_variation >= 1:
            raise ValueError(f"speed_variation={self.speed_variation!r} must be < 1")

    @property
    def fs(self) -> float:
        """Sampling rate in Hz, ``1 / ts`` (read-only)."""
        return 1.0 / self.ts

    @property
    def shaft_hz(self) -> float:
        """Nominal shaft frequency in Hz (``rpm / 60``)."""
        return self.rpm / 60.0

    @property
    def true_parameters(self) -> np.ndarray:
        """``(p0, p1, p2, p3)`` of (4.7) at the nominal speed.

        Examples
        --------
        >>> from orthodiff.detection import BearingSimulator
        >>> BearingSimulator().true_parameters.shape
        (4,)
        """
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
        """Simulate ``duration`` seconds of acceleration.

        Parameters
        ----------
        duration : float
            Length in seconds.
        fault : str or None
            One of :data:`FAULT_TYPES`, or None (healthy).
        severity : float, optional
            Impulse strength in N s (default: the 7-mil fault, :func:`severity_for_diameter`).
        seed : int, optional
            Seed of ``numpy.random.default_rng``.
        burn_in : float
            Seconds simulated before the first returned sample (start-up transient).
        t0 : float
            Clock time of the first returned sample (s).

        Returns
        -------
        VibrationRecord
            Channel ``"acc"``, the shaft ``angle`` and ``speed``, and ``meta`` with the fault,
            its severity, the impact times and the noise-free acceleration ``"clean"``.

        Examples
        --------
        >>> from orthodiff.detection import BearingSimulator
        >>> rec = BearingSimulator().simulate(0.05, fault="ball", seed=1)
        >>> rec.n_samples, len(rec.meta["impact_times"]) > 5
        (600, True)
        """
        duration = check_positive("duration", duration)
        if fault is not None:
            check_choice("fault", fault, FAULT_TYPES)
        sev = severity_for_diameter(7) if severity is None else check_real("severity", severity)
        if sev < 0:
            raise ValueError(f"severity={severity!r} must be >= 0")
        rng = np.random.default_rng(seed)
        os_ = self.oversample
        h = self.ts / os_
        n = int(round(duration / self.ts))
        nb = int(round(burn_in / self.ts))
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
            channels={"acc": y}, ts=self.ts, rpm=self.rpm, angle=phase[ts_idx].copy(),
            speed=speed[ts_idx].copy(),
            meta={"source": "simulator", "fault": fault, "severity": sev if fault else 0.0,
                  "impact_times": impacts[impacts >= t0].tolist(),
                  "clean": acc})
