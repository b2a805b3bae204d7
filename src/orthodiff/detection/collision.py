"""Collision detection on a magnetically levitated plate (thesis 4.1).

Model (4.1a)-(4.1b)::

    M y'' + M Gamma - F = -C + nu,        C = xi delta(t - t_c),  xi = m (1 + k) sqrt(2 Gamma H)

and the residual (4.2) ``r = M g''' * y - g' * F = -xi g'(t - t_c) + g * nu'`` (plus the
differentiated measurement disturbances), compared with a threshold of ``k`` standard
deviations of the collision-free residual (k = 5 in the thesis).

Two designs are provided, as in 4.1.2:

* ``"jacobi"``: alpha = beta = 5, N = 0, T = 27.4 ms (the second spectral zero on the plate's
  eigenmode at 946.1 rad/s), realised as FIR filters (``realization="fir"``, the default) or as
  recursive integer filters (``"recursive"``, :mod:`orthodiff.discrete.recursive`); the
  collision time is the zero crossing after the peak minus the window centre T/2.
* ``"laguerre-notch"``: alpha = 5, N = 0, T = 2.8 ms, realised as IIR filters (bilinear,
  ``realization="iir"``, the default, :mod:`orthodiff.discrete.iir`) or FIR, followed by the
  notch filter (Q = 30, prewarped at 946.1 rad/s); the collision time is the zero crossing
  minus alpha T.

The keyword ``realisation=`` (and the attribute ``CollisionDetector.realisation``) of earlier
versions is accepted with a :class:`DeprecationWarning`: the public names use US spelling,
``realization``.

The lab data is not available, so :class:`PlateSimulator` replaces it.  Its disturbance levels
are calibrated (see the class docstring) so that the Jacobi design's minimal detectable height
is near the thesis' 0.94 cm and the Laguerre + notch design's near 0.83 cm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy import linalg, signal

from .._validation import as_float_array, check_int, check_positive, check_real, warn
from ..discrete.base import Cost
from ..families.jacobi import Jacobi
from ..families.laguerre import Laguerre
from .notch import NotchFilter
from .residual import LinearResidual, ResidualTerm
from .threshold import GaussianThreshold

__all__ = [
    "PLATE_MASS", "GRAVITY", "BALL_MASS", "RESTITUTION", "EIGENMODE", "SAMPLING_PERIOD",
    "HOVER_POSITION", "PlateSimulator", "PlateRecord", "CollisionDetector", "CollisionResult",
    "impulse_weight", "height_of_impulse", "collision_cost_table", "DESIGNS",
]

PLATE_MASS = 4.691  # kg
GRAVITY = 9.8091  # m/s^2
BALL_MASS = 2.7e-3  # kg
RESTITUTION = 0.9314
EIGENMODE = 946.1  # rad/s, the audible eigenmode of the plate
SAMPLING_PERIOD = 1e-4  # s
HOVER_POSITION = -4.5e-3  # m
DESIGNS = ("jacobi", "laguerre-notch")


def _realization(realization, realisation, where: str):
    """``realization``, or the deprecated UK-spelt keyword ``realisation`` (with a warning)."""
    if realisation is None:
        return realization
    warn(f"{where}(realisation=...) is deprecated; use realization=", DeprecationWarning)
    return realisation


def impulse_weight(height: float, *, ball_mass: float = BALL_MASS,
                   restitution: float = RESTITUTION, gravity: float = GRAVITY) -> float:
    """(4.1b): the impulse weight ``xi = m (1 + k) sqrt(2 Gamma H)`` in N s.

    Parameters
    ----------
    height : float
        Falling height H of the ball (m, >= 0).
    ball_mass, restitution, gravity : float
        m (kg), the restitution coefficient k and Gamma (m/s^2) (defaults: the thesis').

    Returns
    -------
    float

    Examples
    --------
    >>> round(impulse_weight(0.03), 7)
    0.0040006
    """
    H = check_real("height", height)
    if H < 0:
        raise ValueError(f"height={height!r} must be >= 0")
    return ball_mass * (1 + restitution) * math.sqrt(2 * gravity * H)


def height_of_impulse(xi: float, *, ball_mass: float = BALL_MASS,
                      restitution: float = RESTITUTION, gravity: float = GRAVITY) -> float:
    """Inverse of :func:`impulse_weight`: the falling height (m) of an impulse ``xi`` (N s).

    Parameters
    ----------
    xi : float
        Impulse weight in N s.
    ball_mass, restitution, gravity : float
        As :func:`impulse_weight`.

    Returns
    -------
    float

    Examples
    --------
    >>> round(height_of_impulse(impulse_weight(0.0123)), 12)
    0.0123
    """
    xi = check_real("xi", xi)
    return (xi / (ball_mass * (1 + restitution))) ** 2 / (2 * gravity)


# ====================================================================== simulator


@dataclass(frozen=True)
class PlateRecord:
    """A simulated record: samples ``t``, measured displacement ``y``, known force ``F``.

    Attributes
    ----------
    t, y, F, y_true : ndarray
        Sample times (s), measured and true displacement (m), force (N).
    ts : float
        Sampling period (s).
    t_collision : float or None
        Collision time (s), None without a collision.
    xi : float
        Impulse weight (N s).
    height : float or None
        Falling height (m) when given.

    Examples
    --------
    >>> from orthodiff.detection import PlateSimulator
    >>> rec = PlateSimulator().simulate(0.1, xi=1e-3, seed=0)
    >>> rec.t.size, rec.ts, round(rec.t_collision, 5), rec.height
    (1000, 0.0001, 0.06004, None)
    """

    t: np.ndarray
    y: np.ndarray
    F: np.ndarray
    y_true: np.ndarray
    ts: float
    t_collision: float | None
    xi: float
    height: float | None


@dataclass(frozen=True)
class PlateSimulator:
    """The levitated plate of 4.1 under a digital position controller, with a falling ball.

    Physics: ``M y'' = F - M Gamma + nu - C`` integrated exactly (matrix exponential) between
    samples; the force ``F`` follows the controller's command through the current loop, a
    first-order lag ``current_lag`` (so F is continuous and its samples are exact); the
    controller is a PID on the *measured* displacement with a filtered derivative, holding the
    plate at ``hover``.  The ball's impulse ``xi`` (4.1b) changes the plate's velocity by
    ``-xi/M`` at ``t_collision`` (not on the sample grid in general).  ``nu`` is a slowly varying
    uncertainty ``nu_mean + nu_amp sin(2 pi nu_freq t)``.

    Measurement: ``y_meas = y + n + e`` with ``n`` white Gaussian sensor noise (``noise_std``)
    and ``e`` the plate's audible eigenmode seen by the sensors: a lightly damped oscillator at
    ``eigen_w`` (damping ratio ``eigen_damping``) driven by white noise, of standard deviation
    ``eigen_std``.

    Calibration (chosen here, the thesis has measurements): with ``eigen_damping = 0.005`` the
    two levels ``noise_std = 0.755 um`` and ``eigen_std = 0.695 um`` are the ones for which the
    formula of 4.1.2 gives H_min = 0.94 cm for the Jacobi design (alpha = beta = 5, N = 0,
    T = 27.4 ms, FIR) and H_min = 0.83 cm for the Laguerre + notch design (alpha = 5, N = 0,
    T = 2.8 ms, Q = 30), the thesis' two values, computed from the realisations' frequency
    responses and the disturbance spectra (white noise dominates, as the thesis' T^-3 scaling
    of H_min for the Laguerre design suggests).  The same model then gives 4.1 cm for a
    Laguerre T = 2 ms design where the thesis reports 2.3 cm: the real disturbance is not
    exactly this two-component spectrum.

    Parameters
    ----------
    M, gravity, ts, hover : float
        Plate mass (kg), gravity (m/s^2), sampling period (s) and hover position (m).
    ball_mass, restitution : float
        The falling ball (kg) and its restitution coefficient (0..1).
    noise_std, eigen_w, eigen_std, eigen_damping : float
        Sensor noise (m), the eigenmode's frequency (rad/s), level (m) and damping ratio.
    nu_mean, nu_amp, nu_freq : float
        The slow uncertainty ``nu`` (N, N, Hz).
    current_lag, control_bandwidth, control_damping, derivative_filter : float
        Current-loop lag (s), the PID's bandwidth (rad/s), damping and derivative filter (s).

    Examples
    --------
    >>> from orthodiff.detection import PlateSimulator
    >>> rec = PlateSimulator().simulate(0.05, height=0.03, seed=1)
    >>> rec.y.shape, round(rec.xi, 7)
    ((500,), 0.0040006)
    """

    M: float = PLATE_MASS
    gravity: float = GRAVITY
    ts: float = SAMPLING_PERIOD
    hover: float = HOVER_POSITION
    ball_mass: float = BALL_MASS
    restitution: float = RESTITUTION
    noise_std: float = 0.755e-6
    eigen_w: float = EIGENMODE
    eigen_std: float = 0.695e-6
    eigen_damping: float = 0.005
    nu_mean: float = 0.05
    nu_amp: float = 0.02
    nu_freq: float = 0.3
    current_lag: float = 5e-4
    control_bandwidth: float = 2 * math.pi * 8.0
    control_damping: float = 0.8
    derivative_filter: float = 2e-3

    def __post_init__(self):
        for name in ("M", "gravity", "ts", "ball_mass", "current_lag", "control_bandwidth",
                     "control_damping", "derivative_filter", "eigen_w"):
            check_positive(name, getattr(self, name))
        for name in ("noise_std", "eigen_std", "eigen_damping", "nu_amp", "nu_freq"):
            v = check_real(name, getattr(self, name))
            if v < 0:
                raise ValueError(f"{name}={v!r} must be >= 0")
        if not 0 <= self.restitution <= 1:
            raise ValueError(f"restitution={self.restitution!r} must be in [0, 1]")
        if self.eigen_w * self.ts >= math.pi:
            raise ValueError(f"eigen_w={self.eigen_w!r} must be below pi/ts")

    def impulse(self, height: float) -> float:
        """(4.1b) for this simulator's ball: the impulse weight (N s) of a fall from ``height``.

        Parameters
        ----------
        height : float
            Falling height (m).

        Returns
        -------
        float

        Examples
        --------
        >>> from orthodiff.detection import PlateSimulator, impulse_weight
        >>> PlateSimulator().impulse(0.03) == impulse_weight(0.03)
        True
        """
        return impulse_weight(height, ball_mass=self.ball_mass, restitution=self.restitution,
                              gravity=self.gravity)

    def _discretization(self):
        M, tau = self.M, self.current_lag
        A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0 / M], [0.0, 0.0, -1.0 / tau]])
        B = np.array([[0.0, 0.0], [0.0, 1.0], [1.0 / tau, 0.0]])  # inputs: F_cmd, (nu/M - G)
        aug = np.zeros((5, 5))
        aug[:3, :3] = A
        aug[:3, 3:] = B
        E = linalg.expm(aug * self.ts)
        return A, E[:3, :3], E[:3, 3:]

    def _eigenmode(self, n: int, rng: np.random.Generator) -> np.ndarray:
        if self.eigen_std == 0 or n == 0:
            return np.zeros(n)
        rr = math.exp(-self.eigen_damping * self.eigen_w * self.ts)
        a1, a2 = -2 * rr * math.cos(self.eigen_w * self.ts), rr * rr
        var = (1 + a2) / ((1 - a2) * ((1 + a2) ** 2 - a1**2))
        burn = min(200_000, int(8.0 / max(self.eigen_damping * self.eigen_w, 1e-9) / self.ts))
        w = rng.standard_normal(n + burn)
        e = signal.lfilter([1.0], [1.0, a1, a2], w)[burn:]
        return e * (self.eigen_std / math.sqrt(var))

    def simulate(self, duration: float, *, height: float | None = None,
                 xi: float | None = None, t_collision: float | None = None,
                 seed: int | None = None, noise: bool = True, nu: bool = True) -> PlateRecord:
        """Simulate ``duration`` seconds (samples ``t_k = k ts``).

        Parameters
        ----------
        duration : float
            Length in seconds.
        height, xi : float, optional
            Falling height of the ball (m) or directly the impulse weight (N s); neither: no
            collision.
        t_collision : float, optional
            Collision time; default ``0.6 * duration + 0.37 ts`` (deliberately off the grid).
        seed : int, optional
            Seed of ``numpy.random.default_rng`` (sensor noise and eigenmode).
        noise : bool
            False: no sensor noise and no eigenmode (nominal signals).
        nu : bool
            False: no model uncertainty.

        Returns
        -------
        PlateRecord

        Examples
        --------
        >>> from orthodiff.detection import PlateSimulator
        >>> rec = PlateSimulator().simulate(0.2, height=0.05, seed=3, noise=False, nu=False)
        >>> k = int(rec.t_collision / rec.ts)
        >>> bool(rec.y[k + 50] < rec.y[k])          # the ball pushes the plate down
        True
        """
        duration = check_positive("duration", duration)
        n = int(round(duration / self.ts))
        if n < 2:
            raise ValueError(f"duration={duration!r} is shorter than two samples of {self.ts}")
        if height is not None and xi is not None:
            raise ValueError("give height or xi, not both")
        if height is not None:
            xi_v = self.impulse(height)
        elif xi is not None:
            xi_v = check_real("xi", xi)
        else:
            xi_v = 0.0
        tc = None
        if xi_v != 0.0 or height is not None:
            tc = 0.6 * duration + 0.37 * self.ts if t_collision is None else check_real(
                "t_collision", t_collision)
            if not 0 <= tc < (n - 1) * self.ts:
                raise ValueError(f"t_collision={tc!r} must lie inside the record [0, "
                                 f"{(n - 1) * self.ts!r}) s")
        rng = np.random.default_rng(seed)
        ts = self.ts
        t = np.arange(n) * ts
        if noise:
            meas = self.noise_std * rng.standard_normal(n) + self._eigenmode(n, rng)
        else:
            meas = np.zeros(n)
        nu_v = (self.nu_mean + self.nu_amp * np.sin(2 * math.pi * self.nu_freq * t)) if nu \
            else np.zeros(n)
        A, Phi, Gam = self._discretization()
        M, G = self.M, self.gravity
        wc, zc = self.control_bandwidth, self.control_damping
        kp, kd, ki = M * wc**2, 2 * zc * wc * M, M * wc**3 / 4.0
        alpha_d = ts / (self.derivative_filter + ts)
        x = np.array([self.hover, 0.0, M * G - nu_v[0]])
        integ = nu_v[0] / ki  # integral state that holds the equilibrium for nu(0)
        vhat = 0.0
        prev = self.hover + meas[0]
        y = np.empty(n)
        F = np.empty(n)
        kc = None if tc is None else int(math.floor(tc / ts))
        kick = np.zeros(3)
        if tc is not None:
            kick = linalg.expm(A * ((kc + 1) * ts - tc)) @ np.array([0.0, -xi_v / M, 0.0])
        for k in range(n):
            y[k] = x[0]
            F[k] = x[2]
            ym = x[0] + meas[k]
            e = ym - self.hover
            vhat += alpha_d * ((ym - prev) / ts - vhat)
            prev = ym
            integ += e * ts
            fcmd = M * G - kp * e - kd * vhat - ki * integ
            x = Phi @ x + Gam @ np.array([fcmd, nu_v[k] / M - G])
            if k == kc:
                x = x + kick
        return PlateRecord(t=t, y=y + meas, F=F, y_true=y, ts=ts, t_collision=tc, xi=xi_v,
                           height=height)


# ====================================================================== detection


@dataclass(frozen=True)
class CollisionResult:
    """Outcome of :meth:`CollisionDetector.detect` (times in seconds of the record's clock).

    Attributes
    ----------
    detected : bool
        Whether the residual crossed the threshold.
    t_detection : float or None
        Time of the first alarm.
    t_zero : float or None
        The residual's zero crossing next to the alarm (interpolated).
    t_collision_estimate : float or None
        ``t_zero`` minus the design's ``zero_lag``.
    peak : float or None
        Residual peak of the alarm lobe.
    residual : ndarray
        The residual.
    threshold : GaussianThreshold or None
        The threshold used.

    Examples
    --------
    >>> from orthodiff.detection import CollisionDetector, PlateSimulator
    >>> sim = PlateSimulator()
    >>> free = sim.simulate(0.5, seed=0)
    >>> det = CollisionDetector.jacobi().calibrate(free.y, free.F)
    >>> res = det.detect(*(lambda r: (r.y, r.F))(sim.simulate(0.2, height=0.1, seed=1)))
    >>> res.detected, sorted(res.to_dict())[:3]
    (True, ['detected', 'peak', 't_collision_estimate'])
    """

    detected: bool
    t_detection: float | None
    t_zero: float | None
    t_collision_estimate: float | None
    peak: float | None
    residual: np.ndarray = field(repr=False)
    threshold: GaussianThreshold | None = None

    def to_dict(self) -> dict:
        """JSON-ready summary (without the residual array).

        Examples
        --------
        >>> import numpy as np
        >>> from orthodiff.detection import CollisionResult
        >>> CollisionResult(False, None, None, None, None, np.zeros(3)).to_dict()["detected"]
        False
        """
        return {"detected": self.detected, "t_detection": self.t_detection,
                "t_zero": self.t_zero, "t_collision_estimate": self.t_collision_estimate,
                "peak": self.peak,
                "threshold": None if self.threshold is None else self.threshold.to_dict()}


def _jacobi_design() -> Jacobi:
    return Jacobi.with_spectral_zero(EIGENMODE, k=2, alpha=5)


@dataclass(frozen=True, eq=False)
class CollisionDetector:
    """Residual (4.2), threshold and collision-time estimate of one design.

    Build with :meth:`jacobi`, :meth:`laguerre_notch` or :meth:`design`; set the threshold from
    collision-free data with :meth:`calibrate`; then :meth:`detect`.

    Attributes
    ----------
    design : str
        ``"jacobi"`` or ``"laguerre-notch"``.
    residual : LinearResidual
        ``M g''' * y - g' * F`` (then the notch for the Laguerre design).
    differentiator : Differentiator
        The realised continuous design.
    zero_lag : float
        Lag (s) between the collision and the zero crossing of the sampled residual:
        T/2 (Jacobi) or alpha T (Laguerre), corrected by the discretisation's shift of the
        delay (half a sample for the mid-point rule).
    realization : str
        ``"fir"``, ``"recursive"`` or ``"iir"`` (``realisation``: deprecated alias).
    threshold : GaussianThreshold or None
        Set by :meth:`calibrate`.

    Examples
    --------
    >>> from orthodiff.detection import CollisionDetector, PlateSimulator
    >>> sim = PlateSimulator()
    >>> det = CollisionDetector.jacobi(realization="fir")
    >>> free = sim.simulate(1.0, seed=0)
    >>> det = det.calibrate(free.y, free.F)
    >>> rec = sim.simulate(0.2, height=0.03, seed=1)
    >>> res = det.detect(rec.y, rec.F)
    >>> res.detected, bool(abs(res.t_collision_estimate - rec.t_collision) < 3e-4)
    (True, True)
    """

    design: str
    residual: LinearResidual
    differentiator: object
    zero_lag: float
    realization: str
    M: float = PLATE_MASS
    threshold: GaussianThreshold | None = None
    first_lobe_sign: float = -1.0

    # ------------------------------------------------------------------ constructors
    @classmethod
    def jacobi(cls, ts: float = SAMPLING_PERIOD, *, realization: str = "fir",
               M: float = PLATE_MASS, differentiator: Jacobi | None = None,
               bits: int | None = None, lsb_y: float = 1e-7, lsb_F: float = 1e-3,
               input_bits: int = 20, realisation: str | None = None) -> CollisionDetector:
        """The Jacobi design of 4.1.2 (FIR mid-point or recursive realization).

        The window of the spectral-zero design (T = 27.41 ms) is rounded to whole samples
        (274 at ts = 0.1 ms, the thesis' 27.4 ms).

        Parameters
        ----------
        ts : float
            Sampling period (s).
        realization : {"fir", "recursive"}
            FIR filters (mid-point rule) or recursive integer filters.
        M : float
            Plate mass (kg).
        differentiator : Jacobi, optional
            Replaces the spectral-zero design (alpha = beta = 5, N = 0).
        bits, lsb_y, lsb_F, input_bits
            The recursive realization runs on integer ADC counts: ``lsb_y`` (m, default
            0.1 um, far below the sensor noise) and ``lsb_F`` (N, default 1 mN) quantize the
            two inputs, ``input_bits`` bounds the counts and ``bits`` the coefficients
            (default: the realization's choice for 64-bit state).
        realisation : str, optional
            Deprecated alias of ``realization``.

        Returns
        -------
        CollisionDetector

        Examples
        --------
        >>> from orthodiff.detection import CollisionDetector
        >>> det = CollisionDetector.jacobi()
        >>> det.realization, det.residual.terms[0].filter.window, round(det.zero_lag, 5)
        ('fir', 274, 0.01365)
        """
        realization = _realization(realization, realisation, "CollisionDetector.jacobi")
        ts = check_positive("ts", ts)
        d = _jacobi_design() if differentiator is None else differentiator
        L = max(1, round(d.T / ts))
        d = d.with_params(T=L * ts)
        if realization == "fir":
            f3 = d.discretize(ts, order=3)
            f1 = d.discretize(ts, order=1)
        elif realization == "recursive":
            f3 = d.to_recursive(ts, order=3, bits=bits, lsb=lsb_y, input_bits=input_bits)
            f1 = d.to_recursive(ts, order=1, bits=bits, lsb=lsb_F, input_bits=input_bits)
        else:
            raise ValueError(f"realization={realization!r} must be 'fir' or 'recursive' for "
                             "the Jacobi design")
        res = LinearResidual((ResidualTerm(f3, M, "y"), ResidualTerm(f1, -1.0, "F")),
                             name="collision-jacobi", remove_offset=True)
        shift = d.delay - f1.delay
        return cls(design="jacobi", residual=res, differentiator=d,
                   zero_lag=d.T / 2 - shift, realization=realization, M=M)

    @classmethod
    def laguerre_notch(cls, ts: float = SAMPLING_PERIOD, *, T: float = 2.8e-3,
                       alpha: float = 5, Q: float = 30.0, notch_w: float = EIGENMODE,
                       realization: str = "iir", M: float = PLATE_MASS,
                       prewarp: float | None = None,
                       realisation: str | None = None) -> CollisionDetector:
        """The Laguerre + notch design of 4.1.2 (IIR bilinear or FIR realization).

        Parameters
        ----------
        ts : float
            Sampling period (s).
        T, alpha : float
            The Laguerre design (N = 0).
        Q, notch_w : float
            Quality factor and frequency (rad/s) of the notch, prewarped at ``notch_w``.
        realization : {"iir", "fir"}
            Bilinear IIR filters or FIR filters.
        M : float
            Plate mass (kg).
        prewarp : float, optional
            Prewarping frequency (rad/s) of the IIR filters (None: plain bilinear, as in
            :meth:`orthodiff.Laguerre.to_iir`).
        realisation : str, optional
            Deprecated alias of ``realization``.

        Returns
        -------
        CollisionDetector

        Examples
        --------
        >>> from orthodiff.detection import CollisionDetector
        >>> det = CollisionDetector.laguerre_notch()
        >>> det.realization, det.residual.post.prewarp, det.cost().operations
        ('iir', 946.1, 57)
        """
        realization = _realization(realization, realisation, "CollisionDetector.laguerre_notch")
        ts = check_positive("ts", ts)
        d = Laguerre(alpha=alpha, N=0, T=T)
        if realization == "iir":
            f3 = d.to_iir(ts, order=3, method="bilinear", prewarp=prewarp)
            f1 = d.to_iir(ts, order=1, method="bilinear", prewarp=prewarp)
        elif realization == "fir":
            f3 = d.discretize(ts, order=3)
            f1 = d.discretize(ts, order=1)
        else:
            raise ValueError(f"realization={realization!r} must be 'iir' or 'fir' for the "
                             "Laguerre design")
        notch = NotchFilter(w0=notch_w, Q=Q, ts=ts)  # prewarped at notch_w
        # start-up of the recursions (the signal was not constant before the first sample):
        # the Laguerre kernel's effective length, then a decay of the notch's transient to 1 %
        # (about 0.35 s at ts = 0.1 ms, Q = 30)
        settle = d.discretize(ts, order=3).window + math.ceil(
            math.log(0.01) / math.log(math.sqrt(notch.a[2])))
        res = LinearResidual((ResidualTerm(f3, M, "y"), ResidualTerm(f1, -1.0, "F")),
                             post=notch, name="collision-laguerre-notch",
                             remove_offset=True, settle=settle)
        shift = d.delay - f1.delay
        return cls(design="laguerre-notch", residual=res, differentiator=d,
                   zero_lag=d.alpha * d.T - shift, realization=realization, M=M)

    @classmethod
    def design_named(cls, design: str, ts: float = SAMPLING_PERIOD,
                     realization: str | None = None, *, realisation: str | None = None,
                     **kw) -> CollisionDetector:
        """A design by name.

        Parameters
        ----------
        design : str
            ``"jacobi"`` (default realization FIR) or ``"laguerre-notch"`` (default IIR).
        ts : float
            Sampling period in seconds.
        realization : str, optional
            ``"fir"`` or ``"recursive"`` (Jacobi), ``"iir"`` or ``"fir"`` (Laguerre).
        realisation : str, optional
            Deprecated alias of ``realization``.
        **kw
            Passed to :meth:`jacobi` or :meth:`laguerre_notch`.

        Returns
        -------
        CollisionDetector

        Examples
        --------
        >>> from orthodiff.detection import CollisionDetector
        >>> CollisionDetector.design_named("laguerre-notch").realization
        'iir'
        """
        realization = _realization(realization, realisation, "CollisionDetector.design_named")
        if design == "jacobi":
            return cls.jacobi(ts, realization=realization or "fir", **kw)
        if design == "laguerre-notch":
            return cls.laguerre_notch(ts, realization=realization or "iir", **kw)
        raise ValueError(f"design={design!r} must be one of {DESIGNS}")

    @property
    def realisation(self) -> str:
        """Deprecated alias of :attr:`realization`."""
        warn("CollisionDetector.realisation is deprecated; use .realization",
             DeprecationWarning)
        return self.realization

    # ------------------------------------------------------------------ use
    @property
    def ts(self) -> float:
        """Sampling period (s) of the residual."""
        return self.residual.ts

    def residual_of(self, y, F) -> np.ndarray:
        """The residual (4.2) (notch-filtered for the Laguerre design) of samples y, F.

        Parameters
        ----------
        y, F : array_like
            1-D measured displacement (m) and force (N), equal lengths.

        Returns
        -------
        ndarray
            NaN during the warm-up.

        Examples
        --------
        >>> import numpy as np
        >>> from orthodiff.detection import CollisionDetector, PlateSimulator
        >>> rec = PlateSimulator().simulate(0.1, seed=0)
        >>> det = CollisionDetector.jacobi()
        >>> r = det.residual_of(rec.y, rec.F)
        >>> r.shape, int(np.isnan(r).sum()) == det.residual.warmup
        ((1000,), True)
        """
        y = as_float_array("y", y)
        F = as_float_array("F", F)
        if y.ndim != 1 or F.ndim != 1:
            raise ValueError(f"y and F must be 1-D; got shapes {y.shape} and {F.shape}")
        if y.shape != F.shape:
            raise ValueError(f"y has {y.size} samples and F has {F.size}; they must match")
        return self.residual.apply(y, F)

    def calibrate(self, y, F, *, k: float | None = 5.0,
                  false_alarm: float | None = None) -> CollisionDetector:
        """A copy with the threshold fitted to the collision-free residual of (y, F).

        Parameters
        ----------
        y, F : array_like
            Collision-free measured displacement and force.
        k : float, optional
            Multiple of the standard deviation (two-sided; thesis k = 5).
        false_alarm : float, optional
            Per-sample false-alarm probability (instead of ``k``).

        Returns
        -------
        CollisionDetector

        Examples
        --------
        >>> from orthodiff.detection import CollisionDetector, PlateSimulator
        >>> sim = PlateSimulator()
        >>> free = sim.simulate(0.5, seed=0)
        >>> det = CollisionDetector.jacobi().calibrate(free.y, free.F)
        >>> det.threshold.k, det.threshold.sided
        (5.0, 'two')
        """
        r = self.residual_of(y, F)
        kk = None if false_alarm is not None else k
        th = GaussianThreshold.fit(r, k=kk, false_alarm=false_alarm, sided="two")
        return replace(self, threshold=th)

    def _need_threshold(self) -> GaussianThreshold:
        if self.threshold is None:
            raise ValueError("the detector has no threshold; call calibrate(y, F) with "
                             "collision-free data first")
        return self.threshold

    def detect(self, y, F, *, t0: float = 0.0) -> CollisionResult:
        """Detect the first collision in (y, F); times are ``t0 + k ts``.

        Parameters
        ----------
        y, F : array_like
            Measured displacement and force.
        t0 : float
            Time of the first sample.

        Returns
        -------
        CollisionResult

        Examples
        --------
        >>> from orthodiff.detection import CollisionDetector, PlateSimulator
        >>> sim = PlateSimulator()
        >>> free = sim.simulate(0.5, seed=0)
        >>> det = CollisionDetector.jacobi().calibrate(free.y, free.F)
        >>> rec = sim.simulate(0.2, height=0.1, seed=1)
        >>> res = det.detect(rec.y, rec.F)
        >>> res.detected, bool(abs(res.t_collision_estimate - rec.t_collision) < 3e-4)
        (True, True)
        """
        th = self._need_threshold()
        r = self.residual_of(y, F)
        return self._analyze(r, th, t0)

    def _analyze(self, r: np.ndarray, th: GaussianThreshold, t0: float) -> CollisionResult:
        ts = self.ts
        kd = th.first_alarm(r)
        if kd is None:
            return CollisionResult(False, None, None, None, None, r, th)
        x = r - th.mean
        s = math.copysign(1.0, x[kd])
        n = r.size
        if s == self.first_lobe_sign:
            k = kd
            while k + 1 < n and np.isfinite(x[k + 1]) and math.copysign(1.0, x[k + 1]) == s:
                k += 1
            seg = x[kd:k + 1]
            kpk = kd + int(np.argmax(np.abs(seg)))
            if k + 1 >= n or not np.isfinite(x[k + 1]):
                return CollisionResult(True, t0 + kd * ts, None, None, float(r[kpk]), r, th)
            k0, k1 = k, k + 1
        else:  # detected on the second lobe: the crossing lies before the alarm
            k = kd
            while k - 1 >= 0 and np.isfinite(x[k - 1]) and math.copysign(1.0, x[k - 1]) == s:
                k -= 1
            seg = x[k:kd + 1]
            kpk = k + int(np.argmax(np.abs(seg)))
            if k - 1 < 0 or not np.isfinite(x[k - 1]):
                return CollisionResult(True, t0 + kd * ts, None, None, float(r[kpk]), r, th)
            k0, k1 = k - 1, k
        frac = x[k0] / (x[k0] - x[k1])
        tz = t0 + (k0 + frac) * ts
        return CollisionResult(True, float(t0 + kd * ts), float(tz), float(tz - self.zero_lag),
                               float(r[kpk]), r, th)

    # ------------------------------------------------------------------ nominal analysis
    def unit_response(self, *, duration: float | None = None, t_collision: float | None = None,
                      simulator: PlateSimulator | None = None) -> tuple[np.ndarray, float]:
        """Nominal residual of a unit impulse (xi = 1 N s) on a noise-free plate, and t_c.

        The residual is linear in xi, so ``xi * unit_response`` is the nominal residual of any
        height (the collision indicator ``-xi g'(t - t_c)`` through the realization).

        Parameters
        ----------
        duration : float, optional
            Record length (default: long enough for the whole response).
        t_collision : float, optional
            Collision time (default: after the warm-up, off the sample grid).
        simulator : PlateSimulator, optional
            At the detector's ``ts``.

        Returns
        -------
        (ndarray, float)
            The residual per N s and the collision time.

        Examples
        --------
        >>> import numpy as np
        >>> from orthodiff.detection import CollisionDetector
        >>> det = CollisionDetector.jacobi()
        >>> r, tc = det.unit_response()
        >>> peak = float(np.nanmax(np.abs(r)))
        >>> bool(abs(peak / det.max_kernel_derivative() - 1) < 0.01)   # the peak of g'
        True
        """
        sim = simulator or PlateSimulator(ts=self.ts, M=self.M)
        if not math.isclose(sim.ts, self.ts, rel_tol=1e-12):
            raise ValueError(f"simulator ts={sim.ts!r} must equal the detector's ts={self.ts!r}")
        if t_collision is None:  # after the warm-up, off the sample grid
            t_collision = (self.residual.warmup + 20.37) * self.ts
        if duration is None:
            duration = t_collision + 4 * self.zero_lag + 0.02
        xi_ref = impulse_weight(0.05)  # a realistic size (integer realisations quantise)
        rec = sim.simulate(duration, xi=xi_ref, t_collision=t_collision, noise=False, nu=False)
        free = sim.simulate(duration, noise=False, nu=False)
        r = (self.residual_of(rec.y, rec.F) - self.residual_of(free.y, free.F)) / xi_ref
        return r, float(rec.t_collision)

    def max_kernel_derivative(self) -> float:
        """``max_tau |g'(tau)|`` of the continuous differentiator (fine grid + refinement).

        Examples
        --------
        >>> from orthodiff.detection import CollisionDetector
        >>> round(CollisionDetector.jacobi().max_kernel_derivative())
        15007
        """
        d = self.differentiator
        hi = d.T if d.family == "jacobi" else (d.alpha + 12 * math.sqrt(d.alpha + 1) + 20) * d.T
        grid = np.linspace(0.0, hi, 20001)
        v = np.abs(d.kernel_derivative(grid, 1))
        i = int(np.argmax(v))
        from scipy.optimize import minimize_scalar

        lo_, hi_ = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
        opt = minimize_scalar(lambda t: -abs(float(d.kernel_derivative(np.array([t]), 1)[0])),
                              bounds=(lo_, hi_), method="bounded",
                              options={"xatol": 1e-12 * hi})
        return max(float(v[i]), -float(opt.fun))

    def hmin_formula(self, sigma: float | None = None, k: float | None = None) -> float:
        """H_min of 4.1.2: ``(k sigma / (m (1 + k_r) max|g'|))^2 / (2 Gamma)`` (m).

        Parameters
        ----------
        sigma, k : float, optional
            Residual standard deviation and threshold multiple (default: the threshold's).

        Returns
        -------
        float

        Examples
        --------
        >>> from orthodiff.detection import CollisionDetector, PlateSimulator
        >>> sim = PlateSimulator()
        >>> free = sim.simulate(0.5, seed=0)
        >>> det = CollisionDetector.jacobi().calibrate(free.y, free.F)
        >>> bool(0.005 < det.hmin_formula() < 0.02)
        True
        """
        th = self.threshold
        if sigma is None or k is None:
            th = self._need_threshold()
        sigma = th.std if sigma is None else check_positive("sigma", sigma)
        k = th.k if k is None else check_positive("k", k)
        xi = k * sigma / self.max_kernel_derivative()
        return height_of_impulse(xi)

    def hmin_simulated(self, unit: np.ndarray | None = None) -> float:
        """H_min from the nominal residual of the realization (discretization, notch and all):
        the height whose nominal residual peak equals the threshold.

        Parameters
        ----------
        unit : ndarray, optional
            :meth:`unit_response` (computed when not given).

        Returns
        -------
        float

        Examples
        --------
        >>> from orthodiff.detection import CollisionDetector, PlateSimulator
        >>> sim = PlateSimulator()
        >>> free = sim.simulate(0.5, seed=0)
        >>> det = CollisionDetector.jacobi().calibrate(free.y, free.F)
        >>> bool(abs(det.hmin_simulated() / det.hmin_formula() - 1) < 0.03)
        True
        """
        th = self._need_threshold()
        if unit is None:
            unit, _ = self.unit_response()
        peak = float(np.nanmax(np.abs(unit)))
        return height_of_impulse(th.level / peak)

    def detection_times(self, heights, unit: tuple[np.ndarray, float] | None = None
                        ) -> np.ndarray:
        """Detection time ``t_d - t_c`` (s) of the nominal residual for each height (NaN when
        it never crosses the threshold): the data of Fig. 4.9.

        Parameters
        ----------
        heights : array_like
            Falling heights (m).
        unit : (ndarray, float), optional
            :meth:`unit_response` (computed when not given).

        Returns
        -------
        ndarray
            Shaped like ``heights``.

        Examples
        --------
        >>> from orthodiff.detection import CollisionDetector, PlateSimulator
        >>> sim = PlateSimulator()
        >>> free = sim.simulate(0.5, seed=0)
        >>> det = CollisionDetector.jacobi().calibrate(free.y, free.F)
        >>> t = det.detection_times([0.001, 0.03, 0.15])
        >>> bool(np.isnan(t[0])), bool(t[1] > t[2] > 0)
        (True, True)
        """
        th = self._need_threshold()
        h = as_float_array("heights", heights)
        if np.any(h < 0):
            raise ValueError("heights must be >= 0")
        r1, tc = self.unit_response() if unit is None else unit
        a = np.abs(np.nan_to_num(r1, nan=0.0))
        out = np.full(h.shape, np.nan)
        for idx, H in np.ndenumerate(h):
            hit = np.flatnonzero(impulse_weight(float(H)) * a > th.level)
            if hit.size:
                out[idx] = hit[0] * self.ts - tc
        return out

    def detection_probability(self, heights, *, n_runs: int = 20, seed: int = 0,
                              simulator: PlateSimulator | None = None,
                              duration: float | None = None) -> np.ndarray:
        """Monte-Carlo probability of detection for each height (noisy simulations).

        Parameters
        ----------
        heights : array_like
            Falling heights (m).
        n_runs : int
            Simulations per height.
        seed : int
            Seed of the simulation seeds.
        simulator : PlateSimulator, optional
            At the detector's ``ts``.
        duration : float, optional
            Record length (default: warm-up plus 0.1 s after the collision).

        Returns
        -------
        ndarray
            Fraction of the runs with an alarm after the collision.

        Examples
        --------
        >>> from orthodiff.detection import CollisionDetector, PlateSimulator
        >>> sim = PlateSimulator()
        >>> free = sim.simulate(0.5, seed=0)
        >>> det = CollisionDetector.jacobi().calibrate(free.y, free.F)
        >>> det.detection_probability([0.1], n_runs=2).tolist()
        [1.0]
        """
        th = self._need_threshold()
        if duration is None:
            duration = (self.residual.warmup * self.ts + 0.1) / 0.6
        n_runs = check_int("n_runs", n_runs, 1)
        sim = simulator or PlateSimulator(ts=self.ts, M=self.M)
        h = as_float_array("heights", heights).ravel()
        rng = np.random.default_rng(seed)
        probs = np.zeros(h.size)
        for i, H in enumerate(h):
            hits = 0
            for _ in range(n_runs):
                rec = sim.simulate(duration, height=float(H), seed=int(rng.integers(2**31)))
                r = self.residual_of(rec.y, rec.F)
                kc = int(rec.t_collision / self.ts)
                hits += bool(np.any(th.exceeds(r[kc:])))
            probs[i] = hits / n_runs
        return probs

    def cost(self) -> Cost:
        """Operations and storage per sample of the whole residual.

        Examples
        --------
        >>> from orthodiff.detection import CollisionDetector
        >>> CollisionDetector.jacobi().cost().operations      # 1094 (4.1.3) + the subtraction
        1095
        """
        return self.residual.cost()

    def to_summary(self) -> dict:
        """JSON-ready description: design, realization, ts, the differentiator's parameters,
        zero lag, cost and the threshold when set.

        Examples
        --------
        >>> from orthodiff.detection import CollisionDetector
        >>> s = CollisionDetector.laguerre_notch(realization="fir").to_summary()
        >>> s["design"], s["realization"], s["family"]
        ('laguerre-notch', 'fir', 'laguerre')
        """
        d = {"design": self.design, "realization": self.realization, "ts": self.ts,
             "differentiator": self.differentiator.params(),
             "family": self.differentiator.family, "zero_lag": self.zero_lag,
             "cost": self.cost().to_dict()}
        if self.threshold is not None:
            d["threshold"] = self.threshold.to_dict()
        return d


def collision_cost_table(ts: float = SAMPLING_PERIOD) -> list[dict]:
    """Per-sample operations and storage of each realization of the two designs.

    4.1.3 reports 1094 / 130 / 51 operations for FIR Jacobi / recursive Jacobi / IIR
    Laguerre + notch.

    Parameters
    ----------
    ts : float
        Sampling period in seconds.

    Returns
    -------
    list of dict
        One row per (design, realization): operations of the whole residual, of its filters
        and of the notch, storage, coefficients, the thesis' count and the full cost.

    Examples
    --------
    >>> from orthodiff.detection import collision_cost_table
    >>> import warnings
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("ignore")       # the recursive filter's quantization note
    ...     rows = collision_cost_table()
    >>> [(r["design"], r["realization"], r["operations"]) for r in rows]
    ... # doctest: +NORMALIZE_WHITESPACE
    [('jacobi', 'fir', 1095), ('jacobi', 'recursive', 66), ('laguerre-notch', 'iir', 57),
     ('laguerre-notch', 'fir', 2320)]
    """
    rows = []
    specs = [("jacobi", "fir", 1094), ("jacobi", "recursive", 130),
             ("laguerre-notch", "iir", 51), ("laguerre-notch", "fir", None)]
    for design, real, thesis in specs:
        det = CollisionDetector.design_named(design, ts, realization=real)
        c = det.cost()
        filt = sum(t.filter.cost().operations for t in det.residual.terms)
        rows.append({"design": design, "realization": real,
                     "operations": c.operations, "filter_operations": filt,
                     "post_operations": (det.residual.post.cost().operations
                                         if det.residual.post is not None else 0),
                     "storage": c.storage, "coefficients": c.coefficients,
                     "thesis_operations": thesis, "cost": c.to_dict()})
    return rows
