"""Identification of the bearing model (4.7), the model with its residuals (4.8)-(4.9) and
thresholds, its stream, and the multi-axis sum (thesis 4.2.2-4.2.3).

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
from dataclasses import KW_ONLY, dataclass, field, replace
from functools import cached_property

import numpy as np

from ..._validation import (
    OrthodiffWarning,
    WindowRoundingWarning,
    as_float_array,
    check_chunk,
    check_positive,
    check_real,
    check_sample,
    warn,
)
from ...families.base import Differentiator
from ...families.jacobi import Jacobi
from ..residual import LinearResidual, ResidualTerm
from ..threshold import GaussianThreshold
from .units import accepts_fs, sampling_period
from .validity import check_record

__all__ = ["BearingWarning", "default_differentiator", "fit_bearing_model", "identify",
           "MonitorResult", "BearingModel", "BearingResidualStream", "MultiAxisModel"]


class BearingWarning(OrthodiffWarning):
    """Category for warnings about bearing data.

    Reserved: no function of this version emits it (bad or poorly conditioned data raise a
    ValueError); it stays importable for code that filters it.

    Examples
    --------
    >>> from orthodiff.detection.bearing import BearingWarning
    >>> issubclass(BearingWarning, UserWarning)
    True
    """


# ====================================================================== identification


def _jacobi_filters(d: Jacobi, ts: float):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", WindowRoundingWarning)
        return tuple(d.discretize(ts, order=i) for i in range(5))


def default_differentiator(fs: float | None = None, *, ts: float | None = None,
                           cutoff_hz: float = 1500.0, alpha: float = 8.0) -> Jacobi:
    """The differentiator :func:`fit_bearing_model` uses by default.

    Jacobi alpha = beta = 8, N = 0, window from a 1.5 kHz cutoff rounded to samples (the
    choice used throughout: its fourth-derivative FIR has an error norm near -49 dB at 12 kHz).

    Parameters
    ----------
    fs : float, optional
        Deprecated (the old positional argument): sampling rate in Hz.
    ts : float
        Sampling period in seconds (keyword; the positional slot keeps the old meaning, Hz,
        for one release).
    cutoff_hz : float
        Cutoff frequency in Hz.
    alpha : float
        alpha = beta of the Jacobi design (> 3 for the fourth derivative).

    Returns
    -------
    Jacobi

    Examples
    --------
    >>> from orthodiff.detection.bearing import default_differentiator
    >>> d = default_differentiator(ts=1 / 12000)
    >>> d.alpha, d.N, round(d.T * 12000)
    (8.0, 0, 16)
    """
    ts = sampling_period(ts, fs, where="default_differentiator")
    return Jacobi.from_cutoff(2 * math.pi * cutoff_hz, alpha=alpha, beta=alpha, N=0, ts=ts)


def _regressors(filters, y: np.ndarray) -> np.ndarray:
    L = filters[0].window
    return np.array([f.apply(y) for f in filters])[:, L - 1 :]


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
        what = "data" if len(segs) == 1 else f"segment {i}"
        a = as_float_array(what, s)
        if a.ndim != 1:
            raise ValueError(f"{what} must be 1-D, got shape {a.shape}")
        bad = ~np.isfinite(a)
        if bad.any():
            raise ValueError(
                f"{what} contains NaN or inf at sample {int(np.argmax(bad))} (counted from 0 "
                f"at the start of {'the data' if len(segs) == 1 else what}; "
                f"{int(bad.sum())} of {a.size} are not finite); "
                "the fit needs finite fault-free data: clean the data or cut the gap into "
                "separate segments"
            )
        reason = check_record(a)
        if reason is not None:
            raise ValueError(f"unidentifiable model: {what} is not a usable fault-free record: "
                             f"{reason}")
        out.append(a)
    return out


def fit_bearing_model(data, ts: float, *, rpm: float | None = None,
                      differentiator: Jacobi | None = None, cutoff_hz: float = 1500.0,
                      alpha: float = 8.0, revolutions: float = 3.0, min_rows: int = 200,
                      max_condition: float = 1e8) -> BearingModel:
    """Fit the bearing model: least squares for ``p0..p3`` in (4.7) from fault-free acceleration.

    Formerly ``identify(data, fs)`` (Hz), which is kept as a deprecated alias; the name says
    what is fitted, unlike :func:`orthodiff.estimation.identify` (a model from signals).

    Parameters
    ----------
    data : array_like or sequence of array_like
        One fault-free record or several segments (e.g. PRONOSTIA snapshots); each segment is
        filtered separately and the equations are stacked.
    ts : float
        Sampling period in seconds.
    rpm : float, optional
        Nominal shaft speed (needed for the moving average over revolutions).
    differentiator : Jacobi, optional
        alpha = beta > 3, N = 0 (default :func:`default_differentiator` from ``cutoff_hz`` and
        ``alpha``).
    cutoff_hz, alpha : float
        Cutoff (Hz) and alpha = beta of the default differentiator.
    revolutions : float
        Length of the moving average (4.9) in shaft revolutions.
    min_rows : int
        Minimal number of valid equations (samples after the filter warm-up).
    max_condition : float
        Largest accepted condition number of the column-scaled regressor matrix.

    Returns
    -------
    BearingModel
        Without threshold; use :meth:`BearingModel.calibrate`.

    Examples
    --------
    >>> from orthodiff.detection import BearingSimulator, fit_bearing_model
    >>> sim = BearingSimulator()
    >>> m = fit_bearing_model(sim.simulate(0.1, seed=0).channel(), sim.ts, rpm=sim.rpm)
    >>> len(m.p), m.ts == sim.ts, m.diagnostics["window"]
    (4, True, 16)
    """
    ts = check_positive("ts", ts)
    d = default_differentiator(ts=ts, cutoff_hz=cutoff_hz, alpha=alpha) \
        if differentiator is None else differentiator
    if not isinstance(d, Jacobi):
        raise ValueError(f"differentiator={d!r} must be a Jacobi differentiator")
    if not (d.alpha > 3 and d.beta > 3):
        raise ValueError(f"alpha={d.alpha!r}, beta={d.beta!r} must exceed 3 (fourth derivative "
                         "transferred to the kernel, 4.2.2)")
    segs = _segments(data)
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
    return BearingModel(tuple(float(v) for v in p), ts=ts, rpm=rpm, differentiator=d,
                        revolutions=revolutions,
                        diagnostics={"condition": cond, "relative_fit_error": fit_err,
                                     "equations": int(Z.shape[1]), "window": L})


def identify(data, fs: float, **kw) -> BearingModel:
    """Deprecated alias of :func:`fit_bearing_model` with the sampling rate ``fs`` in Hz.

    ``identify(data, fs, ...)`` equals ``fit_bearing_model(data, 1 / fs, ...)`` and emits a
    :class:`DeprecationWarning`.

    Parameters
    ----------
    data : array_like or sequence of array_like
        As :func:`fit_bearing_model`.
    fs : float
        Sampling rate in Hz.
    **kw
        The keywords of :func:`fit_bearing_model`.

    Returns
    -------
    BearingModel

    Examples
    --------
    >>> import warnings
    >>> from orthodiff.detection import BearingSimulator, fit_bearing_model, identify
    >>> sim = BearingSimulator()
    >>> y = sim.simulate(0.1, seed=0).channel()
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("ignore", DeprecationWarning)
    ...     old = identify(y, 12000.0, rpm=sim.rpm)
    >>> old.p == fit_bearing_model(y, 1 / 12000.0, rpm=sim.rpm).p
    True
    """
    fs = check_positive("fs", fs)
    warn("orthodiff.detection.identify(data, fs) is deprecated; use "
         "fit_bearing_model(data, ts) with the sampling period ts = 1/fs in seconds",
         DeprecationWarning)
    return fit_bearing_model(data, 1.0 / fs, **kw)


# ====================================================================== model and residuals


@dataclass(frozen=True)
class MonitorResult:
    """Residual statistics and verdict of :meth:`BearingModel.monitor`.

    Attributes
    ----------
    verdict : str
        ``"fault"`` if the residual ever exceeds the threshold, else ``"healthy"``;
        ``"invalid"`` if the record is unusable (dead, constant, stuck, clipped or
        non-finite: :func:`~orthodiff.detection.bearing.check_record`), with the ``reason``
        and no statistics (NaN, ``first_alarm`` None).
    residual : ndarray
        The residual (4.9) (NaN during the warm-up; all NaN for an invalid record).
    threshold : float
        The upper threshold.
    mean, maximum : float
        Mean and maximum of the finite residual samples.
    fraction_above : float
        Fraction of the finite samples above the threshold.
    first_alarm : float or None
        Time (s from the first sample) of the first alarm.
    reason : str or None
        Why the record is invalid (None for a verdict on a valid record).

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff.detection import MonitorResult
    >>> r = MonitorResult("healthy", np.zeros(3), 2.0, 0.5, 1.0, 0.0, None)
    >>> r.to_dict()["ratio_max"]
    0.5
    """

    verdict: str
    residual: np.ndarray = field(repr=False)
    threshold: float
    mean: float
    maximum: float
    fraction_above: float
    first_alarm: float | None
    reason: str | None = None

    @property
    def valid(self) -> bool:
        """False for the verdict ``"invalid"`` (an unusable record).

        Examples
        --------
        >>> import numpy as np
        >>> from orthodiff.detection import MonitorResult
        >>> MonitorResult("healthy", np.zeros(3), 2.0, 0.5, 1.0, 0.0, None).valid
        True
        """
        return self.verdict != "invalid"

    def to_dict(self) -> dict:
        """JSON-ready summary (without the residual array), with ``ratio_max`` =
        maximum / threshold.

        Examples
        --------
        >>> import numpy as np
        >>> from orthodiff.detection import MonitorResult
        >>> sorted(MonitorResult("fault", np.ones(2), 0.5, 1.0, 1.0, 1.0, 0.0).to_dict())
        ... # doctest: +NORMALIZE_WHITESPACE
        ['first_alarm', 'fraction_above', 'max', 'mean', 'ratio_max', 'reason', 'threshold',
         'verdict']

        The statistics of an invalid record are None (JSON ``null``), not NaN.
        """
        def num(v):
            return None if v is None or not math.isfinite(v) else v

        return {"verdict": self.verdict, "threshold": self.threshold, "mean": num(self.mean),
                "max": num(self.maximum), "fraction_above": num(self.fraction_above),
                "first_alarm": self.first_alarm,
                "ratio_max": num(self.maximum / self.threshold), "reason": self.reason}


@accepts_fs
@dataclass(frozen=True, eq=False)
class BearingModel:
    """Identified model (4.7) with its residual generators and threshold.

    Build it with :func:`fit_bearing_model`; the residual (4.8a) is
    ``rbar = y^(4) + sum p_i y^(i)``, (4.9) its moving average of ``|rbar|`` over a number of
    revolutions normalised by ``kappa``, (4.8b) the angle-based version for a varying speed.

    Parameters
    ----------
    p : tuple
        ``(p0, p1, p2, p3)``.
    ts : float
        Sampling period (s) the model was identified at; other periods are refused.  The
        deprecated ``fs=`` (Hz) is accepted with a :class:`DeprecationWarning`; :attr:`fs`
        reads the rate.
    rpm : float or None
        Nominal shaft speed.
    differentiator : Jacobi
        The continuous design behind the five FIR filters.
    revolutions : float
        Length of the moving average (4.9) in revolutions (3 in the thesis).
    threshold : GaussianThreshold or None
        Set by :meth:`calibrate`.
    diagnostics : dict
        Condition number, fit error, equations and window of the identification.

    Examples
    --------
    >>> from orthodiff.detection import BearingSimulator, fit_bearing_model
    >>> sim = BearingSimulator()
    >>> m = fit_bearing_model(sim.simulate(0.25, seed=0).channel(), sim.ts, rpm=sim.rpm)
    >>> m = m.calibrate(sim.simulate(1.0, seed=1).channel())
    >>> m.monitor(sim.simulate(0.5, fault="inner-race", seed=2).channel()).verdict
    'fault'
    """

    p: tuple
    _: KW_ONLY
    ts: float
    rpm: float | None
    differentiator: Jacobi
    revolutions: float = 3.0
    threshold: GaussianThreshold | None = None
    diagnostics: dict = field(default_factory=dict, compare=False)

    def __post_init__(self):
        if len(self.p) != 4:
            raise ValueError(f"p={self.p!r} must hold p0, p1, p2, p3")
        object.__setattr__(self, "p", tuple(check_real("p", v) for v in self.p))
        object.__setattr__(self, "ts", check_positive("ts", self.ts))
        check_positive("revolutions", self.revolutions)
        if self.rpm is not None:
            check_positive("rpm", self.rpm)

    # ------------------------------------------------------------------ filters
    @property
    def fs(self) -> float:
        """Sampling rate in Hz, ``1 / ts`` (read-only)."""
        return 1.0 / self.ts

    @cached_property
    def filters(self) -> tuple:
        """The FIR filters of the derivatives 0..4 (mid-point rule)."""
        return _jacobi_filters(self.differentiator, self.ts)

    @cached_property
    def rbar_filter(self):
        """One FIR realising (4.8a): ``taps4 + sum p_i taps_i``."""
        terms = [ResidualTerm(self.filters[4], 1.0, "y")]
        terms += [ResidualTerm(self.filters[i], self.p[i], "y") for i in range(4)]
        res = LinearResidual(tuple(terms), combine=True, name="bearing-rbar")
        return res.terms[0].filter

    @property
    def shaft_rad_s(self) -> float | None:
        """Nominal shaft speed in rad/s (None without rpm)."""
        return None if self.rpm is None else 2 * math.pi * self.rpm / 60.0

    def _omega2(self) -> float:
        if self.rpm is not None:
            return self.shaft_rad_s**2
        p1, p3 = self.p[1], self.p[3]
        return p1 / p3 if p3 != 0 and p1 / p3 > 0 else 0.0

    def kappa(self, omega=None) -> np.ndarray | float:
        """``kappa = int |g''''(t) + w^2 g''(t)| dt`` (4.8b), by the FIR taps.

        Parameters
        ----------
        omega : float or array_like, optional
            Shaft speed(s) in rad/s (default: the nominal speed; without rpm ``p1/p3``).

        Returns
        -------
        float or ndarray
            The normalisation of (4.9), shaped like ``omega``.

        Examples
        --------
        >>> from orthodiff.detection import BearingModel
        >>> from orthodiff.detection.bearing import default_differentiator
        >>> m = BearingModel((1.0, 0.0, 0.0, 0.0), ts=1 / 12000, rpm=1800.0,
        ...                  differentiator=default_differentiator(ts=1 / 12000))
        >>> bool(m.kappa() > 0), m.kappa([100.0, 200.0]).shape
        (True, (2,))
        """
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
                             "needs the shaft speed (fit_bearing_model(..., rpm=...))")
        return max(1, int(round(self.revolutions * self.fs * 60.0 / self.rpm)))

    def _check_period(self, ts, fs) -> None:
        if ts is not None or fs is not None:
            ts = sampling_period(ts, fs, where="BearingModel")
            if not math.isclose(ts, self.ts, rel_tol=1e-9):
                raise ValueError(f"ts={ts!r} s ({1 / ts!r} Hz) does not match the model's "
                                 f"ts={self.ts!r} s ({self.fs!r} Hz); fit a model at this "
                                 "sampling period")

    def _check(self, y, ts=None, fs=None):
        y = as_float_array("y", y)
        if y.ndim != 1:
            raise ValueError(f"y must be 1-D, got shape {y.shape}")
        self._check_period(ts, fs)
        need = self.filters[0].window
        if y.size < need:
            raise ValueError(f"y has {y.size} samples, fewer than the window of {need}")
        bad = ~np.isfinite(y)
        if bad.any():
            raise ValueError(
                f"y contains NaN or inf at sample {int(np.argmax(bad))} (counted from 0; "
                f"{int(bad.sum())} of {y.size} are not finite); the bearing residual needs a "
                "finite record: clean the data, or cut it at the gap (monitor() reports such a "
                "record as invalid)"
            )
        return y

    # ------------------------------------------------------------------ residuals
    def residual_bar(self, y, *, ts: float | None = None, fs: float | None = None
                     ) -> np.ndarray:
        """(4.8a) ``rbar = y^(4) + sum_i p_i y^(i)`` (NaN during the warm-up).

        Parameters
        ----------
        y : array_like
            1-D acceleration sampled every :attr:`ts`.
        ts : float, optional
            Sampling period of ``y`` (s); checked against the model's.
        fs : float, optional
            Deprecated: the rate of ``y`` in Hz, checked likewise.

        Returns
        -------
        ndarray

        Examples
        --------
        >>> import numpy as np
        >>> from orthodiff.detection import BearingModel
        >>> from orthodiff.detection.bearing import default_differentiator
        >>> m = BearingModel((1.0, 0.0, 0.0, 0.0), ts=1e-4, rpm=1800.0,
        ...                  differentiator=default_differentiator(ts=1e-4))
        >>> rb = m.residual_bar(np.zeros(100))
        >>> int(np.isnan(rb).sum()) == m.filters[0].window - 1, float(rb[-1])
        (True, 0.0)
        """
        return self.rbar_filter.apply(self._check(y, ts, fs))

    def residual(self, y, *, ts: float | None = None, fs: float | None = None) -> np.ndarray:
        """(4.9): ``(1/(N kappa)) sum of |rbar|`` over the last N samples.

        N samples make ``revolutions`` shaft revolutions; NaN until the window is full.

        Parameters
        ----------
        y : array_like
            1-D acceleration.
        ts, fs : float, optional
            As :meth:`residual_bar` (``fs`` deprecated).

        Returns
        -------
        ndarray

        Examples
        --------
        >>> from orthodiff.detection import BearingSimulator, fit_bearing_model
        >>> sim = BearingSimulator()
        >>> m = fit_bearing_model(sim.simulate(0.1, seed=0).channel(), sim.ts, rpm=sim.rpm)
        >>> r = m.residual(sim.simulate(0.2, seed=1).channel())
        >>> int(np.isnan(r).sum()) == m.average_samples + m.filters[0].window - 2
        True
        """
        rb = self.residual_bar(y, ts=ts, fs=fs)
        N = self.average_samples
        return _moving_mean_abs(rb, N) / self.kappa()

    def speed_parameters(self, omega) -> np.ndarray:
        """``p_i`` at shaft speed(s) ``omega`` (rad/s).

        The identified polynomial divided by ``s^2 + w0^2`` at the nominal speed,
        ``(s^2 + w^2)(s^2 + a s + b) + r1 s + r0`` (this reproduces the identified p at w0).

        Parameters
        ----------
        omega : float or array_like
            Shaft speed(s) in rad/s.

        Returns
        -------
        ndarray
            Shape ``(4,) + omega.shape``.

        Examples
        --------
        >>> from orthodiff.detection import BearingModel
        >>> from orthodiff.detection.bearing import default_differentiator
        >>> m = BearingModel((4.0, 3.0, 2.0, 1.0), ts=1e-4, rpm=60 / (2 * np.pi),
        ...                  differentiator=default_differentiator(ts=1e-4))
        >>> w0 = m.shaft_rad_s
        >>> bool(np.allclose(m.speed_parameters(w0), m.p, rtol=1e-12))
        True
        """
        if self.rpm is None:
            raise ValueError("speed-dependent parameters need the model's nominal rpm")
        w2 = as_float_array("omega", omega) ** 2
        w02 = self.shaft_rad_s**2
        p0, p1, p2, p3 = self.p
        a, b = p3, p2 - w02
        r1, r0 = p1 - w02 * a, p0 - w02 * b
        return np.array([w2 * b + r0, w2 * a + r1, b + w2, np.full(w2.shape, a)])

    def residual_angle(self, y, *, angle=None, speed=None, ts: float | None = None,
                       fs: float | None = None) -> np.ndarray:
        """(4.8b) for a varying speed.

        ``rbar`` with the speed-dependent parameters, averaged over the last ``revolutions``
        revolutions of the shaft angle and normalised by ``kappa(w(t))``:
        ``r_k = sum_{phi_j > phi_k - phi_1} |rbar_j| dphi_j / (phi_1 kappa_k)`` with
        ``phi_1 = 2 pi revolutions`` (equal to (4.9) at constant speed).

        Parameters
        ----------
        y : array_like
            1-D acceleration.
        angle, speed : array_like, optional
            Exactly one: the measured shaft angle (rad) or speed (rad/s) at the samples.
        ts, fs : float, optional
            As :meth:`residual_bar` (``fs`` deprecated).

        Returns
        -------
        ndarray

        Examples
        --------
        >>> from orthodiff.detection import BearingSimulator, fit_bearing_model
        >>> sim = BearingSimulator(rpm=1800.0)
        >>> rec = sim.simulate(0.3, seed=3)
        >>> m = fit_bearing_model(rec.channel()[:1200], sim.ts, rpm=sim.rpm)
        >>> r1, r2 = m.residual(rec.channel()), m.residual_angle(rec.channel(), angle=rec.angle)
        >>> ok = np.isfinite(r1)
        >>> bool(np.allclose(r1[ok], r2[ok], rtol=1e-9))
        True
        """
        y = self._check(y, ts, fs)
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
        """Streaming (4.9) residual; any chunking equals :meth:`residual`.

        Returns
        -------
        BearingResidualStream

        Examples
        --------
        >>> from orthodiff.detection import BearingSimulator, fit_bearing_model
        >>> sim = BearingSimulator()
        >>> m = fit_bearing_model(sim.simulate(0.1, seed=0).channel(), sim.ts, rpm=sim.rpm)
        >>> y = sim.simulate(0.2, seed=1).channel()
        >>> s = m.stream()
        >>> out = np.concatenate([s.process(y[:700]), s.process(y[700:])])
        >>> bool(np.allclose(out, m.residual(y), equal_nan=True))
        True
        """
        return BearingResidualStream(self)

    # ------------------------------------------------------------------ thresholds
    def calibrate(self, fault_free, *, k: float | None = 4.0, false_alarm: float | None = None,
                  angle=None, speed=None) -> BearingModel:
        """A copy with the threshold fitted to the residual of fault-free data.

        One-sided: ``mean + k std`` (thesis k = 4), or ``k`` from a per-sample false-alarm
        probability.

        Parameters
        ----------
        fault_free : array_like or list of array_like
            Fault-free record(s).
        k : float, optional
            Multiple of the standard deviation.
        false_alarm : float, optional
            Per-sample false-alarm probability (instead of ``k``).
        angle, speed : array_like, optional
            For the angle-based residual (:meth:`residual_angle`).

        Returns
        -------
        BearingModel

        Examples
        --------
        >>> from orthodiff.detection import BearingSimulator, fit_bearing_model
        >>> sim = BearingSimulator()
        >>> m = fit_bearing_model(sim.simulate(0.1, seed=0).channel(), sim.ts, rpm=sim.rpm)
        >>> m.calibrate(sim.simulate(0.5, seed=1).channel()).threshold.k
        4.0
        """
        for i, seg in enumerate(_records(fault_free)):
            reason = check_record(seg)
            if reason is not None:
                what = "fault_free" if not _is_segment_list(fault_free) else \
                    f"fault_free segment {i}"
                raise ValueError(f"{what} is not a usable fault-free record: {reason}")
        r = self._residual_any(fault_free, angle, speed)
        kk = None if false_alarm is not None else k
        th = GaussianThreshold.fit(r, k=kk, false_alarm=false_alarm, sided="upper",
                                   min_samples=20)
        return replace(self, threshold=th)

    def _residual_any(self, y, angle, speed):
        if _is_segment_list(y):
            return np.concatenate([self._residual_any(s, None, None) for s in y])
        if angle is None and speed is None:
            return self.residual(y)
        return self.residual_angle(y, angle=angle, speed=speed)

    def monitor(self, y, *, ts: float | None = None, fs: float | None = None, angle=None,
                speed=None) -> MonitorResult:
        """Residual, statistics and verdict of one record.

        Parameters
        ----------
        y : array_like
            1-D acceleration.
        ts : float, optional
            Sampling period of ``y`` (s), checked against the model's.
        fs : float, optional
            Deprecated: the rate of ``y`` in Hz, checked likewise.
        angle, speed : array_like, optional
            For the angle-based residual (:meth:`residual_angle`).

        Returns
        -------
        MonitorResult
            ``"fault"`` if the residual ever exceeds the threshold, else ``"healthy"``;
            ``"invalid"`` with its ``reason`` for a dead, constant, stuck, clipped or
            non-finite record (:func:`~orthodiff.detection.bearing.check_record`), which a
            residual cannot judge.

        Examples
        --------
        >>> from orthodiff.detection import BearingSimulator, fit_bearing_model
        >>> sim = BearingSimulator()
        >>> m = fit_bearing_model(sim.simulate(0.25, seed=0).channel(), sim.ts, rpm=sim.rpm)
        >>> m = m.calibrate(sim.simulate(1.0, seed=1).channel())
        >>> m.monitor(sim.simulate(0.5, seed=2).channel(), ts=sim.ts).verdict
        'healthy'
        """
        if self.threshold is None:
            raise ValueError("the model has no threshold; call calibrate(fault_free) first")
        self._check_period(ts, fs)
        segs = _records(y)
        for i, seg in enumerate(segs):
            reason = check_record(seg)
            if reason is not None:
                if _is_segment_list(y):
                    reason = f"segment {i}: {reason}"
                return _invalid(sum(np.size(s) for s in segs), self.threshold, reason)
        if ts is not None or fs is not None:
            self._check(y, ts, fs)
        r = self._residual_any(y, angle, speed)
        return _verdict(r, self.threshold, self.ts)

    # ------------------------------------------------------------------ export
    def to_dict(self) -> dict:
        """JSON-ready description (``"type": "bearing-model"``, the sampling period ``ts``).

        Examples
        --------
        >>> from orthodiff.detection import BearingModel
        >>> from orthodiff.detection.bearing import default_differentiator
        >>> m = BearingModel((1.0, 2.0, 3.0, 4.0), ts=1e-4, rpm=1800.0,
        ...                  differentiator=default_differentiator(ts=1e-4))
        >>> d = m.to_dict()
        >>> d["type"], d["ts"], "fs" in d
        ('bearing-model', 0.0001, False)
        """
        return {"type": "bearing-model", "p": list(self.p), "ts": self.ts, "rpm": self.rpm,
                "revolutions": self.revolutions,
                "differentiator": self.differentiator.to_dict(),
                "threshold": None if self.threshold is None else self.threshold.to_dict(),
                "diagnostics": self.diagnostics}

    def to_json(self, **kw) -> str:
        """:meth:`to_dict` as JSON.

        Parameters
        ----------
        **kw
            Passed to :func:`json.dumps` (e.g. ``indent=2``).

        Returns
        -------
        str

        Examples
        --------
        >>> from orthodiff.detection import BearingModel
        >>> from orthodiff.detection.bearing import default_differentiator
        >>> m = BearingModel((1.0, 2.0, 3.0, 4.0), ts=1e-4, rpm=None,
        ...                  differentiator=default_differentiator(ts=1e-4))
        >>> BearingModel.from_json(m.to_json()).p
        (1.0, 2.0, 3.0, 4.0)
        """
        return json.dumps(self.to_dict(), **kw)

    @classmethod
    def from_dict(cls, d: dict) -> BearingModel:
        """Rebuild from :meth:`to_dict`.

        Dicts written before the sampling period became ``ts`` store the rate ``"fs"`` in Hz;
        they load unchanged (``ts = 1 / fs``).

        Parameters
        ----------
        d : dict
            With ``"type": "bearing-model"``.

        Returns
        -------
        BearingModel

        Examples
        --------
        >>> from orthodiff.detection import BearingModel
        >>> from orthodiff.detection.bearing import default_differentiator
        >>> old = {"type": "bearing-model", "p": [1, 2, 3, 4], "fs": 12000.0, "rpm": 1797.0,
        ...        "differentiator": default_differentiator(ts=1 / 12000).to_dict()}
        >>> BearingModel.from_dict(old).ts == 1 / 12000
        True
        """
        if not isinstance(d, dict) or d.get("type") != "bearing-model":
            raise ValueError("not a bearing model: the dict needs type='bearing-model'")
        if "ts" in d:
            ts = d["ts"]
        elif "fs" in d:  # format before ts: the rate in Hz
            ts = 1.0 / check_positive("fs", d["fs"])
        else:
            raise ValueError(f"bearing-model dict has no 'ts' entry (keys: {sorted(d)})")
        for key in ("p", "differentiator"):
            if key not in d:
                raise ValueError(f"bearing-model dict has no {key!r} entry (keys: {sorted(d)})")
        th = d.get("threshold")
        return cls(tuple(d["p"]), ts=ts, rpm=d.get("rpm"),
                   differentiator=Differentiator.from_dict(d["differentiator"]),
                   revolutions=d.get("revolutions", 3.0),
                   threshold=None if th is None else GaussianThreshold.from_dict(th),
                   diagnostics=d.get("diagnostics", {}))

    @classmethod
    def from_json(cls, s: str) -> BearingModel:
        """Rebuild from :meth:`to_json` (old files with ``"fs"`` included).

        Parameters
        ----------
        s : str
            JSON text.

        Returns
        -------
        BearingModel

        Examples
        --------
        >>> from orthodiff.detection import BearingModel
        >>> BearingModel.from_json("[1, 2]")
        Traceback (most recent call last):
            ...
        ValueError: not a bearing model: the dict needs type='bearing-model'
        """
        try:
            d = json.loads(s)
        except (TypeError, json.JSONDecodeError) as exc:
            raise ValueError(f"not valid JSON: {exc}") from None
        return cls.from_dict(d)


def _is_segment_list(y) -> bool:
    return isinstance(y, (list, tuple)) and bool(y) and np.ndim(y[0]) == 1


def _records(y) -> list:
    """The 1-D records of ``y`` (one record, or a list of segments)."""
    return list(y) if _is_segment_list(y) else [y]


def _invalid(n: int, th: GaussianThreshold, reason: str) -> MonitorResult:
    return MonitorResult(verdict="invalid", residual=np.full(n, np.nan), threshold=th.upper,
                         mean=math.nan, maximum=math.nan, fraction_above=math.nan,
                         first_alarm=None, reason=reason)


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
    """Streaming runner of the (4.9) residual of a :class:`BearingModel`.

    Parameters
    ----------
    model : BearingModel

    Examples
    --------
    >>> from orthodiff.detection import BearingSimulator, fit_bearing_model
    >>> sim = BearingSimulator()
    >>> m = fit_bearing_model(sim.simulate(0.1, seed=0).channel(), sim.ts, rpm=sim.rpm)
    >>> s = m.stream()
    >>> s.step(0.0), s.samples_seen
    (nan, 1)
    """

    def __init__(self, model: BearingModel):
        self.model = model
        self.reset()

    def reset(self) -> None:
        """Back to the initial state (warm-up again).

        Examples
        --------
        >>> from orthodiff.detection import BearingSimulator, fit_bearing_model
        >>> sim = BearingSimulator()
        >>> m = fit_bearing_model(sim.simulate(0.1, seed=0).channel(), sim.ts, rpm=sim.rpm)
        >>> s = m.stream()
        >>> _ = s.process(sim.simulate(0.1, seed=1).channel())
        >>> s.reset()
        >>> s.samples_seen
        0
        """
        self._fir = self.model.rbar_filter.stream()
        self._N = self.model.average_samples
        self._hist = np.full(self._N - 1, np.nan)
        self._kappa = self.model.kappa()
        self.samples_seen = 0

    def process(self, chunk) -> np.ndarray:
        """Consume a 1-D chunk; returns the residual samples of the chunk.

        Parameters
        ----------
        chunk : array_like
            1-D acceleration samples.

        Returns
        -------
        ndarray

        Examples
        --------
        >>> from orthodiff.detection import BearingSimulator, fit_bearing_model
        >>> sim = BearingSimulator()
        >>> m = fit_bearing_model(sim.simulate(0.1, seed=0).channel(), sim.ts, rpm=sim.rpm)
        >>> y = sim.simulate(0.1, seed=1).channel()
        >>> out = m.stream().process(y)
        >>> bool(np.allclose(out, m.residual(y), equal_nan=True))
        True
        """
        # the sample rule of every stream (types, shape); NaN/inf named here, with no option
        x = check_chunk(chunk, self.samples_seen, nan_policy="propagate")
        bad = ~np.isfinite(x)
        if bad.any():
            raise ValueError(
                f"sample {self.samples_seen + int(np.argmax(bad))} of the stream (counted from "
                "0) is NaN or inf; the bearing residual needs finite samples: clean the data, "
                "or reset() the stream after the gap"
            )
        rb = np.abs(self._fir.process(x))
        ext = np.concatenate([self._hist, rb])
        N = self._N
        out = np.convolve(ext, np.full(N, 1.0 / N), mode="valid") / self._kappa
        self._hist = ext[ext.size - (N - 1):] if N > 1 else ext[:0]
        self.samples_seen += x.size
        return out

    def step(self, x) -> float:
        """Consume one sample; returns one residual value.

        Parameters
        ----------
        x : float
            One acceleration sample.

        Returns
        -------
        float

        Examples
        --------
        >>> from orthodiff.detection import BearingSimulator, fit_bearing_model
        >>> sim = BearingSimulator()
        >>> m = fit_bearing_model(sim.simulate(0.1, seed=0).channel(), sim.ts, rpm=sim.rpm)
        >>> m.stream().step(0.0)
        nan
        """
        v = check_sample(x, self.samples_seen, nan_policy="propagate")
        return float(self.process(np.array([v]))[0])


@dataclass(frozen=True, eq=False)
class MultiAxisModel:
    """Several axes, one model each; the residual is the sum ``r = sum_i r_i`` (Torino rig).

    Parameters
    ----------
    models : tuple of BearingModel
        One per axis, all at one sampling period.
    threshold : GaussianThreshold or None
        Set by :meth:`calibrate`.

    Examples
    --------
    >>> from orthodiff.detection import BearingSimulator, MultiAxisModel
    >>> sim = BearingSimulator()
    >>> axes = [sim.simulate(0.1, seed=i).channel() for i in range(2)]
    >>> mm = MultiAxisModel.fit(axes, sim.ts, rpm=sim.rpm)
    >>> len(mm.models), mm.residual(axes).shape
    (2, (1200,))
    """

    models: tuple
    threshold: GaussianThreshold | None = None

    def __post_init__(self):
        if not self.models:
            raise ValueError("models must not be empty")
        ts = {m.ts for m in self.models}
        if len(ts) != 1:
            raise ValueError(f"all axes must share one sampling period, got ts={sorted(ts)}")

    @classmethod
    def fit(cls, axes, ts: float, **kw) -> MultiAxisModel:
        """One :func:`fit_bearing_model` per axis (rows of ``axes``).

        Parameters
        ----------
        axes : sequence of array_like
            Fault-free records, one per axis.
        ts : float
            Sampling period in seconds.
        **kw
            The keywords of :func:`fit_bearing_model`.

        Returns
        -------
        MultiAxisModel

        Examples
        --------
        >>> from orthodiff.detection import BearingSimulator, MultiAxisModel
        >>> sim = BearingSimulator()
        >>> axes = [sim.simulate(0.1, seed=i).channel() for i in range(2)]
        >>> MultiAxisModel.fit(axes, sim.ts, rpm=sim.rpm).models[1].ts == sim.ts
        True
        """
        return cls(tuple(fit_bearing_model(np.asarray(a, dtype=float), ts, **kw)
                         for a in axes))

    @classmethod
    def identify(cls, axes, fs: float, **kw) -> MultiAxisModel:
        """Deprecated: :meth:`fit` with the sampling rate ``fs`` in Hz.

        Parameters
        ----------
        axes : sequence of array_like
            Fault-free records, one per axis.
        fs : float
            Sampling rate in Hz.
        **kw
            The keywords of :func:`fit_bearing_model`.

        Returns
        -------
        MultiAxisModel

        Examples
        --------
        >>> import warnings
        >>> from orthodiff.detection import BearingSimulator, MultiAxisModel
        >>> sim = BearingSimulator()
        >>> axes = [sim.simulate(0.1, seed=i).channel() for i in range(2)]
        >>> with warnings.catch_warnings():
        ...     warnings.simplefilter("ignore", DeprecationWarning)
        ...     mm = MultiAxisModel.identify(axes, 12000.0, rpm=sim.rpm)
        >>> mm.models[0].ts == 1 / 12000.0
        True
        """
        fs = check_positive("fs", fs)
        warn("MultiAxisModel.identify(axes, fs) is deprecated; use MultiAxisModel.fit(axes, ts)"
             " with the sampling period ts = 1/fs in seconds", DeprecationWarning)
        return cls.fit(axes, 1.0 / fs, **kw)

    @property
    def ts(self) -> float:
        """The common sampling period (s)."""
        return self.models[0].ts

    def residual(self, axes) -> np.ndarray:
        """Sum of the axes' residuals (4.9).

        Parameters
        ----------
        axes : sequence of array_like
            One record per axis.

        Returns
        -------
        ndarray

        Examples
        --------
        >>> from orthodiff.detection import BearingSimulator, MultiAxisModel
        >>> sim = BearingSimulator()
        >>> axes = [sim.simulate(0.1, seed=i).channel() for i in range(2)]
        >>> mm = MultiAxisModel.fit(axes, sim.ts, rpm=sim.rpm)
        >>> r = mm.residual(axes)
        >>> bool(np.allclose(r, mm.models[0].residual(axes[0]) + mm.models[1].residual(axes[1]),
        ...                  equal_nan=True))
        True
        """
        if len(axes) != len(self.models):
            raise ValueError(f"got {len(axes)} axes for a model of {len(self.models)} axes")
        return sum(m.residual(a) for m, a in zip(self.models, axes))

    def calibrate(self, axes, *, k: float | None = 4.0, false_alarm: float | None = None
                  ) -> MultiAxisModel:
        """A copy with the threshold fitted to the summed residual of fault-free ``axes``.

        Parameters
        ----------
        axes : sequence of array_like
            Fault-free records, one per axis.
        k : float, optional
            Multiple of the standard deviation (one-sided).
        false_alarm : float, optional
            Per-sample false-alarm probability (instead of ``k``).

        Returns
        -------
        MultiAxisModel

        Examples
        --------
        >>> from orthodiff.detection import BearingSimulator, MultiAxisModel
        >>> sim = BearingSimulator()
        >>> axes = [sim.simulate(0.1, seed=i).channel() for i in range(2)]
        >>> mm = MultiAxisModel.fit(axes, sim.ts, rpm=sim.rpm)
        >>> cal = [sim.simulate(0.5, seed=10 + i).channel() for i in range(2)]
        >>> mm.calibrate(cal).threshold.sided
        'upper'
        """
        r = self.residual(axes)
        kk = None if false_alarm is not None else k
        return replace(self, threshold=GaussianThreshold.fit(
            r, k=kk, false_alarm=false_alarm, sided="upper", min_samples=20))

    def monitor(self, axes) -> MonitorResult:
        """Verdict on the summed residual of ``axes`` (after :meth:`calibrate`).

        Parameters
        ----------
        axes : sequence of array_like
            One record per axis.

        Returns
        -------
        MonitorResult

        Examples
        --------
        >>> from orthodiff.detection import BearingSimulator, MultiAxisModel
        >>> sim = BearingSimulator()
        >>> axes = [sim.simulate(0.15, seed=i).channel() for i in range(2)]
        >>> mm = MultiAxisModel.fit(axes, sim.ts, rpm=sim.rpm)
        >>> mm = mm.calibrate([sim.simulate(0.5, seed=10 + i).channel() for i in range(2)])
        >>> bad = [sim.simulate(0.3, fault="ball", severity=1e-4, seed=20 + i).channel()
        ...        for i in range(2)]
        >>> mm.monitor(bad).verdict
        'fault'
        """
        if self.threshold is None:
            raise ValueError("the model has no threshold; call calibrate(fault_free_axes)")
        if len(axes) != len(self.models):
            raise ValueError(f"got {len(axes)} axes for a model of {len(self.models)} axes")
        for i, a in enumerate(axes):
            reason = check_record(a)
            if reason is not None:
                return _invalid(np.size(a), self.threshold, f"axis {i}: {reason}")
        return _verdict(self.residual(axes), self.threshold, self.models[0].ts)
