"""Example signals: the one that ships with orthodiff (thesis Example 3.8, a synthetic
replica) and test problems with known truth for tuning from the signal alone.

``x(t) = 2.15 sin(2 pi 10 t) + 0.4 sin(2 pi 80 t)`` sampled at 5 kHz for 0.4 s, plus white
Gaussian noise scaled so that ``10 log10(sum y^2 / sum (y - x)^2) = 27 dB`` exactly (the SNR
definition of Example 3.8), drawn from ``numpy.random.default_rng(seed)``.  The thesis used a
laboratory measurement of this signal; ours is generated, so numbers that depend on the noise
differ from the thesis while noise-free quantities (SBR) follow from the formulas.

The test problems (:func:`swept_sine`, :func:`triangle_wave`, :func:`damped_step`,
:func:`two_tones`) return a :class:`SyntheticSignal` subclass holding ``t``, ``y``, ``x``,
``ts``, the parameters, ``derivative(order, delay)`` in closed form, the discontinuities of the
truth and :meth:`SyntheticSignal.true_rmse`, the error of an estimate at a filter's delay with
the warm-up and the windows spanning an impulse of the truth left out.  Their defaults are chosen
to be hard (see each generator); ``snr_db=10`` is the low-SNR case of each.

Examples
--------
>>> import orthodiff as od
>>> s = od.examples.two_sines()
>>> len(s.t), s.amplitudes, s.frequencies_hz
(2000, (2.15, 0.4), (10.0, 80.0))
>>> [p().name for p in (od.examples.swept_sine, od.examples.triangle_wave,
...                     od.examples.damped_step, od.examples.two_tones)]
['swept_sine', 'triangle_wave', 'damped_step', 'two_tones']
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ._validation import check_int, check_order, check_positive, check_real

__all__ = [
    "DampedStep",
    "ExampleSignal",
    "SweptSine",
    "SyntheticSignal",
    "TriangleWave",
    "TwoTones",
    "damped_step",
    "swept_sine",
    "triangle_wave",
    "two_sines",
    "two_tones",
]


@dataclass(frozen=True, eq=False)
class ExampleSignal:
    """A sampled sum of sines with noise, and the exact derivatives of its noise-free part.

    Made by :func:`two_sines`; frozen (compared by identity, as it holds arrays).

    Attributes
    ----------
    t : numpy.ndarray
        Sample times in seconds, ``k ts``.
    y : numpy.ndarray
        The measured (noisy) signal ``x + noise``.
    x : numpy.ndarray
        The noise-free signal ``sum_i a_i sin(2 pi f_i t)``.
    ts : float
        Sampling period in seconds.
    amplitudes : tuple of float
        The amplitudes ``a_i``.
    frequencies_hz : tuple of float
        The frequencies ``f_i`` in Hz.
    snr_db : float
        The SNR ``10 log10(sum y^2 / sum (y - x)^2)`` in dB the noise was scaled to.
    seed : int
        Seed of :func:`numpy.random.default_rng` the noise was drawn with.

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> s = od.examples.two_sines()
    >>> round(float(10 * np.log10(np.sum(s.y**2) / np.sum((s.y - s.x) ** 2))), 9)
    27.0
    """

    t: np.ndarray
    y: np.ndarray  # measured (noisy)
    x: np.ndarray  # noise-free
    ts: float
    amplitudes: tuple[float, ...]
    frequencies_hz: tuple[float, ...]
    snr_db: float
    seed: int

    def derivative(self, order: int, delay: float = 0.0) -> np.ndarray:
        """Exact ``x^(order)(t - delay)`` at the sample times: the truth a differentiator of
        delay ``delay`` (seconds) estimates.

        Parameters
        ----------
        order : int
            Derivative order (>= 0).
        delay : float
            Delay in seconds.

        Returns
        -------
        numpy.ndarray
            The derivative, the shape of ``t``.

        Examples
        --------
        >>> import math, orthodiff as od
        >>> s = od.examples.two_sines()
        >>> round(float(s.derivative(1)[0]), 6), round(2 * math.pi * (2.15 * 10 + 0.4 * 80), 6)
        (336.150414, 336.150414)
        """
        order = check_int("order", order, 0)
        out = np.zeros_like(self.t)
        for a, f in zip(self.amplitudes, self.frequencies_hz):
            w = 2 * math.pi * f
            out += a * w**order * np.sin(w * (self.t - delay) + order * math.pi / 2)
        return out


def two_sines(
    *,
    duration: float = 0.4,
    fs: float = 5000.0,
    snr_db: float = 27.0,
    seed: int = 20221,
    amplitudes: tuple[float, float] = (2.15, 0.4),
    frequencies_hz: tuple[float, float] = (10.0, 80.0),
) -> ExampleSignal:
    """The two-sine signal of Example 3.8 with white noise at ``snr_db`` (fixed seed).

    The noise is white Gaussian, drawn from ``numpy.random.default_rng(seed)`` and scaled so
    that ``10 log10(sum y^2 / sum (y - x)^2) = snr_db`` exactly; the same arguments give the
    same signal.

    Parameters
    ----------
    duration : float
        Length in seconds, > 0 (``round(duration * fs)`` samples, at least 2).
    fs : float
        Sampling frequency in Hz, > 0 (``ts = 1 / fs``).
    snr_db : float
        Signal-to-noise ratio in dB, > 0.
    seed : int
        Seed of the noise.
    amplitudes : tuple of float
        Amplitudes of the sines.
    frequencies_hz : tuple of float
        Frequencies of the sines in Hz.

    Returns
    -------
    ExampleSignal

    Raises
    ------
    ValueError
        If ``duration`` or ``fs`` is not positive, they give fewer than 2 samples, or
        ``snr_db`` is not > 0.

    Examples
    --------
    >>> import orthodiff as od
    >>> s = od.examples.two_sines()
    >>> s.y.shape, s.ts
    ((2000,), 0.0002)
    >>> s = od.examples.two_sines(duration=0.01, fs=1000.0)
    >>> s.t.shape, s.ts
    ((10,), 0.001)
    """
    duration = check_positive("duration", duration)
    fs = check_positive("fs", fs)
    snr_db = check_real("snr_db", snr_db)
    n = int(round(duration * fs))
    if n < 2:
        raise ValueError(f"duration={duration!r} at fs={fs!r} gives fewer than 2 samples")
    ts = 1.0 / fs
    t = np.arange(n) * ts
    x = np.zeros(n)
    for a, f in zip(amplitudes, frequencies_hz):
        x += a * np.sin(2 * math.pi * f * t)
    eta = np.random.default_rng(seed).standard_normal(n)
    # solve sum (x + s eta)^2 = r s^2 sum eta^2 for the scale s > 0, r = 10^(snr/10)
    r = 10 ** (snr_db / 10)
    A = (r - 1) * np.dot(eta, eta)
    B = -2 * np.dot(x, eta)
    C = -np.dot(x, x)
    if A <= 0:
        raise ValueError(f"snr_db={snr_db!r} must be > 0 dB for this definition")
    s = (-B + math.sqrt(B * B - 4 * A * C)) / (2 * A)
    y = x + s * eta
    return ExampleSignal(
        t=t, y=y, x=x, ts=ts, amplitudes=tuple(amplitudes),
        frequencies_hz=tuple(frequencies_hz), snr_db=snr_db, seed=seed,
    )


# --------------------------------------------------------------------------------------------
# Test problems with known truth (issue 11): hard cases for tuning from the signal alone
# --------------------------------------------------------------------------------------------


def _noise(x: np.ndarray, snr_db: float, seed: int) -> tuple[np.ndarray, float]:
    """White Gaussian noise scaled so that 10 log10(sum y^2 / sum (y - x)^2) = snr_db exactly
    (y = x + noise), and its scale (the standard deviation it was drawn with)."""
    eta = np.random.default_rng(seed).standard_normal(x.size)
    # solve sum (x + s eta)^2 = r s^2 sum eta^2 for the scale s > 0, r = 10^(snr/10)
    r = 10 ** (snr_db / 10)
    A = (r - 1) * np.dot(eta, eta)
    if A <= 0:
        raise ValueError(f"snr_db={snr_db!r} must be > 0 dB: the SNR is 10 log10(sum y^2 / sum "
                         "noise^2) with y = x + noise, which is below 0 dB only for noise "
                         "anti-correlated with x")
    B = -2 * np.dot(x, eta)
    C = -np.dot(x, x)
    s = (-B + math.sqrt(B * B - 4 * A * C)) / (2 * A)
    return s * eta, float(s)


def _grid(duration, fs, what: str) -> tuple[np.ndarray, float]:
    duration = check_positive("duration", duration)
    fs = check_positive("fs", fs)
    n = int(round(duration * fs))
    if n < 2:
        raise ValueError(f"duration={duration!r} at fs={fs!r} gives {n} samples; {what} needs "
                         "at least 2 (raise duration or fs)")
    ts = 1.0 / fs
    return np.arange(n) * ts, ts


def _check_seed(seed) -> int:
    return check_int("seed", seed, 0)


@dataclass(frozen=True, eq=False)
class SyntheticSignal:
    """Base of the test problems with known truth: samples, noise and the exact derivatives
    of the noise-free part, in closed form.

    Made by :func:`swept_sine`, :func:`triangle_wave`, :func:`damped_step` and
    :func:`two_tones` (subclasses add their parameters as attributes); frozen (compared by
    identity, as it holds arrays).  The SNR is that of Example 3.8,
    ``10 log10(sum y^2 / sum (y - x)^2)``, met exactly by scaling one draw of white Gaussian
    noise from ``numpy.random.default_rng(seed)``; the same arguments give the same signal.

    Attributes
    ----------
    t : numpy.ndarray
        Sample times in seconds, ``k ts``.
    y : numpy.ndarray
        The measured signal ``x + noise``.
    x : numpy.ndarray
        The noise-free signal.
    ts : float
        Sampling period in seconds.
    snr_db : float
        The SNR in dB the noise was scaled to.
    seed : int
        Seed of the noise.
    noise_std : float
        Standard deviation of the white noise (the scale of the draw).

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> s = od.examples.swept_sine()
    >>> isinstance(s, od.examples.SyntheticSignal), s.y.shape
    (True, (1000,))
    >>> round(float(10 * np.log10(np.sum(s.y**2) / np.sum((s.y - s.x) ** 2))), 9)
    40.0
    """

    t: np.ndarray
    y: np.ndarray
    x: np.ndarray
    ts: float
    snr_db: float
    seed: int
    noise_std: float

    @property
    def name(self) -> str:
        """The generator's name (``"swept_sine"``, ...).

        Examples
        --------
        >>> import orthodiff as od
        >>> od.examples.triangle_wave().name
        'triangle_wave'
        """
        return _NAMES.get(type(self).__name__, type(self).__name__)

    def derivative(self, order: int, delay: float = 0.0) -> np.ndarray:
        """Exact ``x^(order)(t - delay)`` at the sample times: the truth a differentiator of
        delay ``delay`` (seconds) estimates.

        Closed forms (no numerical differentiation).  Where ``x^(order)`` jumps (see
        :meth:`discontinuities`) the value is the right-hand limit; where ``x^(order - 1)``
        jumps, ``x^(order)`` holds a Dirac impulse, which no array shows (the value is that
        of the pieces beside it): :meth:`valid` and :meth:`true_rmse` leave the estimates
        whose window spans such a point out.
        Times before the record (``t - delay < 0``) get the closed form's continuation.

        Parameters
        ----------
        order : int
            Derivative order (>= 0).
        delay : float
            Delay in seconds (a real number; negative values look ahead).

        Returns
        -------
        numpy.ndarray
            The derivative, the shape of ``t``.

        Examples
        --------
        >>> import orthodiff as od
        >>> s = od.examples.damped_step()
        >>> float(s.derivative(1)[0]), round(float(s.derivative(0, delay=-2.0)[0]), 9)
        (0.0, 1.0)
        """
        order = check_order(order)
        delay = check_real("delay", delay)
        return self._value(order, self.t - delay)

    def discontinuities(self, order: int) -> tuple[float, ...]:
        """The times (seconds) at which ``x^(order)`` jumps (a corner of ``x^(order-1)``).

        Parameters
        ----------
        order : int
            Derivative order (>= 0).

        Returns
        -------
        tuple of float
            Empty for the smooth signals.

        Examples
        --------
        >>> import orthodiff as od
        >>> s = od.examples.damped_step()
        >>> s.discontinuities(1), s.discontinuities(2)
        ((), (0.05,))
        """
        check_order(order)
        return ()

    def valid(self, order: int, delay: float = 0.0, window: int = 1, *,
              jumps: str = "keep") -> np.ndarray:
        """Samples at which an estimate of ``x^(order)`` is measured against the truth.

        The estimate at sample k of a filter with ``window`` taps uses the samples
        ``k - window + 1 .. k``.  Excluded are the warm-up ``k < window - 1`` and the
        estimates whose window spans a point where ``x^(order)`` is no function (a jump of
        ``x^(order - 1)``: ``x^(order)`` holds a Dirac impulse there, e.g. the second
        derivative of the triangle at its corners).  Where ``x^(order)`` itself only jumps
        (the slope of the triangle at a corner, the second derivative of the step response
        at the step) the truth is a function, the right-hand limit at the jump itself, and the
        filter's error near it is part of its error; ``jumps="exclude"`` leaves those
        estimates out too.

        Parameters
        ----------
        order : int
            Derivative order.
        delay : float
            The filter's delay in seconds.
        window : int
            The filter's window in samples (>= 1; an IIR filter: its settling length).
        jumps : {"keep", "exclude"}
            Whether estimates whose window spans a jump of ``x^(order)`` count.

        Returns
        -------
        numpy.ndarray of bool
            The shape of ``t``.

        Examples
        --------
        >>> import orthodiff as od
        >>> s = od.examples.damped_step()       # x'' jumps at the step, 0.05 s = sample 50
        >>> m = s.valid(2, delay=0.0, window=11, jumps="exclude")
        >>> int(m[:10].sum()), bool(m[50]), bool(m[49]), bool(m[60]), bool(m[61])
        (0, False, True, False, True)
        >>> bool(s.valid(2, window=11)[55]), bool(s.valid(3, window=11)[55])
        (True, False)
        """
        check_order(order)
        check_real("delay", delay)
        window = check_int("window", window, 1)
        if jumps not in ("keep", "exclude"):
            raise ValueError(f"jumps={jumps!r} must be 'keep' or 'exclude'")
        k = np.arange(self.t.size)
        ok = k >= window - 1
        lo = self.t - (window - 1) * self.ts
        tol = 1e-9 * self.ts
        bad = set(self.discontinuities(order - 1)) if order >= 1 else set()
        if jumps == "exclude":
            bad |= set(self.discontinuities(order))
        for c in sorted(bad):
            ok &= ~((lo <= c + tol) & (c - tol <= self.t))
        return ok

    def true_rmse(self, estimate, order: int, delay: float = 0.0, window: int = 1, *,
                  jumps: str = "keep") -> float:
        """Root-mean-square error of ``estimate`` against ``x^(order)(t - delay)`` over the
        samples :meth:`valid` keeps (the warm-up and the windows spanning an impulse of the
        truth left out; with ``jumps="exclude"`` also those spanning a jump).

        Parameters
        ----------
        estimate : array_like
            The estimate, one value per sample (e.g. ``filt.apply(s.y)``).
        order : int
            Derivative order.
        delay : float
            The filter's delay in seconds.
        window : int
            The filter's window in samples.
        jumps : {"keep", "exclude"}
            As in :meth:`valid`.

        Returns
        -------
        float
            In units of y / s^order.

        Examples
        --------
        >>> import orthodiff as od
        >>> s = od.examples.two_tones()
        >>> f = od.Jacobi(alpha=2, beta=2, N=1, T=30 * s.ts).discretize(s.ts, order=1)
        >>> round(s.true_rmse(f.apply(s.y), 1, f.delay, f.window), 1)
        19.9
        """
        est = np.asarray(estimate, dtype=float)
        if est.shape != self.t.shape:
            raise ValueError(f"estimate has shape {est.shape}; it must have one value per sample "
                             f"{self.t.shape}")
        m = self.valid(order, delay, window, jumps=jumps)
        if not m.any():
            raise ValueError(f"no sample is valid for order={order}, delay={delay!r} s and "
                             f"window={window} samples (of {self.t.size}): shorten the window")
        e = est[m] - self.derivative(order, delay)[m]
        return float(np.sqrt(np.mean(e * e)))

    def _value(self, order: int, tau: np.ndarray) -> np.ndarray:  # pragma: no cover
        raise NotImplementedError


@dataclass(frozen=True, eq=False)
class SweptSine(SyntheticSignal):
    """A linear chirp ``x(t) = a sin(phi(t))``, ``phi(t) = 2 pi (f0 t + (f1 - f0) t^2 /
    (2 D)) + phase``, sweeping from ``f0`` at t = 0 to ``f1`` at the record's length ``D``.

    Made by :func:`swept_sine`.  Its derivatives are ``a Im(p_n(t) e^{i phi(t)})`` with the
    polynomials ``p_0 = 1``, ``p_{n+1} = p_n' + i phi' p_n`` (exact to round-off).

    Attributes
    ----------
    amplitude : float
    f0_hz, f1_hz : float
        Start and end frequencies in Hz.
    phase : float
        Phase at t = 0 in radians.
    duration : float
        ``D``, the record's length ``n ts`` in seconds.

    Examples
    --------
    >>> import orthodiff as od
    >>> s = od.examples.swept_sine()
    >>> s.f0_hz, s.f1_hz, s.duration
    (2.0, 62.0, 1.0)
    """

    amplitude: float
    f0_hz: float
    f1_hz: float
    phase: float
    duration: float

    def instantaneous_frequency_hz(self, delay: float = 0.0) -> np.ndarray:
        """``phi'(t - delay) / (2 pi)`` in Hz at the sample times.

        Parameters
        ----------
        delay : float
            Delay in seconds.

        Returns
        -------
        numpy.ndarray

        Examples
        --------
        >>> import orthodiff as od
        >>> s = od.examples.swept_sine()
        >>> float(s.instantaneous_frequency_hz()[0]), float(s.instantaneous_frequency_hz()[500])
        (2.0, 32.0)
        """
        delay = check_real("delay", delay)
        return self.f0_hz + (self.f1_hz - self.f0_hz) / self.duration * (self.t - delay)

    def _value(self, order, tau):
        from numpy.polynomial import Polynomial

        k = (self.f1_hz - self.f0_hz) / self.duration
        dphi = Polynomial([2 * math.pi * self.f0_hz, 2 * math.pi * k])
        p = Polynomial([1.0 + 0j])
        for _ in range(order):
            p = p.deriv() + 1j * dphi * p
        phi = 2 * math.pi * (self.f0_hz * tau + 0.5 * k * tau * tau) + self.phase
        return self.amplitude * np.imag(p(tau) * np.exp(1j * phi))


@dataclass(frozen=True, eq=False)
class TriangleWave(SyntheticSignal):
    """PyNumDiff's ``triangle`` problem shape: straight lines between the extrema of
    ``sin(c t^2)`` (corners at ``t_k = sqrt((pi/2 + k pi) / c)`` with values
    ``a (-1)^k``), from ``(0, 0)`` to ``(D, a sin(c D^2))``; the corners come ever closer.

    Made by :func:`triangle_wave`.  The first derivative is piecewise constant and jumps at
    every corner; higher derivatives are zero between the corners (Dirac impulses at them,
    which are no function): :meth:`valid` excludes the estimates whose window spans a corner.

    Attributes
    ----------
    amplitude : float
    chirp : float
        ``c`` in rad/s^2.
    duration : float
        ``D`` in seconds.
    corners : tuple of float
        The corner times ``t_k`` in (0, D) in seconds.

    Examples
    --------
    >>> import orthodiff as od
    >>> s = od.examples.triangle_wave()
    >>> len(s.corners), round(s.corners[0], 6)
    (5, 1.253314)
    """

    amplitude: float
    chirp: float
    duration: float
    corners: tuple[float, ...]

    def _knots(self):
        tk = np.array((0.0,) + self.corners + (self.duration,))
        vk = self.amplitude * np.array(
            [0.0] + [(-1.0) ** i for i in range(len(self.corners))]
            + [math.sin(self.chirp * self.duration ** 2)])
        return tk, vk

    def discontinuities(self, order: int) -> tuple[float, ...]:
        """The corners for ``order >= 1`` (the slope jumps there), none for ``order = 0``.

        Parameters
        ----------
        order : int
            Derivative order (>= 0).

        Returns
        -------
        tuple of float

        Examples
        --------
        >>> import orthodiff as od
        >>> s = od.examples.triangle_wave()
        >>> s.discontinuities(0), s.discontinuities(1) == s.corners
        ((), True)
        """
        return self.corners if check_order(order) >= 1 else ()

    def _value(self, order, tau):
        tk, vk = self._knots()
        slopes = np.diff(vk) / np.diff(tk)
        if order == 0:
            # the outer segments continue as straight lines outside [0, D]
            i = np.clip(np.searchsorted(tk, tau, side="right") - 1, 0, slopes.size - 1)
            return vk[i] + slopes[i] * (tau - tk[i])
        if order == 1:
            i = np.clip(np.searchsorted(tk, tau, side="right") - 1, 0, slopes.size - 1)
            return slopes[i].astype(float)
        return np.zeros_like(tau, dtype=float)


@dataclass(frozen=True, eq=False)
class DampedStep(SyntheticSignal):
    """Step response of a damped second-order plant ``w_n^2 / (s^2 + 2 zeta w_n s + w_n^2)``:
    ``x = offset`` before the step at ``t_step``, then
    ``offset + a (1 - e^{-zeta w_n u} (cos(w_d u) + zeta w_n / w_d sin(w_d u)))``,
    ``u = t - t_step``, ``w_d = w_n sqrt(1 - zeta^2)`` (underdamped, 0 < zeta < 1).

    Made by :func:`damped_step`.  With ``s = -zeta w_n + i w_d`` and ``c = 1 - i zeta w_n /
    w_d`` the derivatives are ``-a Re(c s^n e^{s u})`` for n >= 1 after the step and zero
    before: x and x' are continuous, x'' and higher jump at ``t_step``.

    Attributes
    ----------
    amplitude : float
        Step height ``a`` (the final value minus the offset).
    wn : float
        Natural frequency in rad/s.
    zeta : float
        Damping ratio.
    t_step : float
        Time of the step in seconds.
    offset : float
        Value before the step.

    Examples
    --------
    >>> import orthodiff as od
    >>> s = od.examples.damped_step()
    >>> s.zeta, s.t_step, round(s.wn / (2 * 3.141592653589793), 6)
    (0.2, 0.05, 12.0)
    """

    amplitude: float
    wn: float
    zeta: float
    t_step: float
    offset: float

    def discontinuities(self, order: int) -> tuple[float, ...]:
        """The step time for ``order >= 2`` (x'' jumps by ``a w_n^2`` there), none below.

        Parameters
        ----------
        order : int
            Derivative order (>= 0).

        Returns
        -------
        tuple of float

        Examples
        --------
        >>> import orthodiff as od
        >>> od.examples.damped_step().discontinuities(3)
        (0.05,)
        """
        return (self.t_step,) if check_order(order) >= 2 else ()

    def _value(self, order, tau):
        a, z, wn = self.amplitude, self.zeta, self.wn
        wd = wn * math.sqrt(1.0 - z * z)
        s = complex(-z * wn, wd)
        c = complex(1.0, -z * wn / wd)
        u = tau - self.t_step
        after = u >= 0
        ua = np.where(after, u, 0.0)
        if order == 0:
            v = self.offset + a * (1.0 - np.real(c * np.exp(s * ua)))
            return np.where(after, v, self.offset)
        v = -a * np.real(c * s ** order * np.exp(s * ua))
        return np.where(after, v, 0.0)


@dataclass(frozen=True, eq=False)
class TwoTones(SyntheticSignal):
    """``x(t) = sum_i a_i sin(2 pi f_i t + phi_i)`` with incommensurate frequencies over a
    record that holds no whole number of periods of either (non-periodic: the ends do not
    meet, so the spectrum leaks).

    Made by :func:`two_tones`.

    Attributes
    ----------
    amplitudes : tuple of float
    frequencies_hz : tuple of float
    phases : tuple of float
        In radians.

    Examples
    --------
    >>> import orthodiff as od
    >>> s = od.examples.two_tones()
    >>> [round(f, 4) for f in s.frequencies_hz], s.y.size
    ([9.8995, 40.8407], 1300)
    """

    amplitudes: tuple[float, ...]
    frequencies_hz: tuple[float, ...]
    phases: tuple[float, ...]

    def _value(self, order, tau):
        out = np.zeros_like(tau, dtype=float)
        for a, f, p in zip(self.amplitudes, self.frequencies_hz, self.phases):
            w = 2 * math.pi * f
            out += a * w ** order * np.sin(w * tau + p + order * math.pi / 2)
        return out


_NAMES = {"SweptSine": "swept_sine", "TriangleWave": "triangle_wave",
          "DampedStep": "damped_step", "TwoTones": "two_tones"}


def swept_sine(*, duration: float = 1.0, fs: float = 1000.0, f0_hz: float = 2.0,
               f1_hz: float = 62.0, amplitude: float = 1.0, phase: float = 0.0,
               snr_db: float = 40.0, seed: int = 11) -> SweptSine:
    """A linear chirp from ``f0_hz`` to ``f1_hz`` over the record, in white noise (issue 11's
    case: 1,000 samples at 1 kHz, 2 to 62 Hz, 40 dB).

    Hard for a fixed filter: the frequency, hence the derivative's amplitude (up to
    ``2 pi 62 a`` = 390 a / s) and the best window, change over the record; at 62 Hz a period
    is 16 samples, so a window long enough to smooth the noise at the start blurs the end.

    Parameters
    ----------
    duration : float
        Length in seconds (``round(duration fs)`` samples, at least 2); the sweep ends at
        ``n ts``.
    fs : float
        Sampling frequency in Hz.
    f0_hz, f1_hz : float
        Frequencies at the start and at the end of the record in Hz (>= 0, below fs / 2).
    amplitude : float
        Amplitude (> 0).
    phase : float
        Phase at t = 0 in radians.
    snr_db : float
        ``10 log10(sum y^2 / sum (y - x)^2)`` in dB (> 0; 10 is a low-SNR case).
    seed : int
        Seed of :func:`numpy.random.default_rng` for the noise (>= 0).

    Returns
    -------
    SweptSine

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> s = od.examples.swept_sine(snr_db=10, seed=3)
    >>> s.y.shape, s.ts, s.snr_db
    ((1000,), 0.001, 10.0)
    >>> d = np.gradient(s.x, s.ts)   # a check only (error ts^2/6 x'''): the truth is closed form
    >>> bool(np.max(np.abs(d - s.derivative(1))[1:-1]) < 0.03 * np.max(np.abs(s.derivative(1))))
    True
    """
    t, ts = _grid(duration, fs, "swept_sine")
    nyq = 0.5 / ts
    for name, f in (("f0_hz", f0_hz), ("f1_hz", f1_hz)):
        v = check_real(name, f)
        if not 0 <= v < nyq:
            raise ValueError(f"{name}={f!r} must lie in [0, fs/2) = [0, {nyq!r}) Hz")
    amplitude = check_positive("amplitude", amplitude)
    phase = check_real("phase", phase)
    snr_db = check_real("snr_db", snr_db)
    seed = _check_seed(seed)
    proto = SweptSine(t=t, y=t, x=t, ts=ts, snr_db=snr_db, seed=seed, noise_std=0.0,
                      amplitude=amplitude, f0_hz=float(f0_hz), f1_hz=float(f1_hz),
                      phase=phase, duration=t.size * ts)
    x = proto._value(0, t)
    e, sd = _noise(x, snr_db, seed)
    return replace(proto, x=x, y=x + e, noise_std=sd)


def triangle_wave(*, duration: float = 4.0, fs: float = 100.0, amplitude: float = 1.0,
                  chirp: float = 1.0, snr_db: float = 20.0, seed: int = 11) -> TriangleWave:
    """PyNumDiff's ``triangle`` problem shape (4 s at 100 Hz, corners at the extrema of
    ``sin(t^2)``), in white noise at ``snr_db`` (default 20 dB).

    Hard: the slope jumps at every corner and the corners come closer (from 125 samples
    apart to 44 in the default), while the noise asks for long windows.  PyNumDiff adds
    noise of standard deviation 0.5 (about 1 dB on this signal; ``snr_db=1`` comes close).

    Parameters
    ----------
    duration : float
        Length in seconds.
    fs : float
        Sampling frequency in Hz.
    amplitude : float
        Height of the corners (> 0).
    chirp : float
        ``c`` of ``sin(c t^2)`` in rad/s^2 (> 0): larger values bring the corners closer.
    snr_db : float
        ``10 log10(sum y^2 / sum (y - x)^2)`` in dB (> 0).
    seed : int
        Seed of the noise (>= 0).

    Returns
    -------
    TriangleWave

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> s = od.examples.triangle_wave()
    >>> s.y.size, sorted({round(float(v), 3) for v in s.derivative(1)})[:2]
    (400, [-5.365, -3.895])
    >>> bool(np.all(s.derivative(2) == 0)), int((~s.valid(2, window=5)).sum())
    (True, 24)
    """
    t, ts = _grid(duration, fs, "triangle_wave")
    amplitude = check_positive("amplitude", amplitude)
    chirp = check_positive("chirp", chirp)
    snr_db = check_real("snr_db", snr_db)
    seed = _check_seed(seed)
    D = t.size * ts
    corners = []
    k = 0
    while True:
        c = math.sqrt((math.pi / 2 + k * math.pi) / chirp)
        if c >= D:
            break
        corners.append(c)
        k += 1
    proto = TriangleWave(t=t, y=t, x=t, ts=ts, snr_db=snr_db, seed=seed, noise_std=0.0,
                         amplitude=amplitude, chirp=chirp, duration=D, corners=tuple(corners))
    x = proto._value(0, t)
    e, sd = _noise(x, snr_db, seed)
    return replace(proto, x=x, y=x + e, noise_std=sd)


def damped_step(*, duration: float = 0.5, fs: float = 1000.0, amplitude: float = 1.0,
                f_n_hz: float = 12.0, zeta: float = 0.2, t_step: float = 0.05,
                offset: float = 0.0, snr_db: float = 30.0, seed: int = 11) -> DampedStep:
    """Step response of a damped second-order plant (natural frequency ``f_n_hz``, damping
    ``zeta``), stepped at ``t_step``, in white noise.

    Hard: flat, then a ringing transient that decays (``zeta = 0.2``: a 53 % overshoot, 8 %
    left after two periods) into a constant; the signal is not stationary, most of its power
    is the constant, and the second derivative jumps by ``a w_n^2`` at the step.

    Parameters
    ----------
    duration : float
        Length in seconds.
    fs : float
        Sampling frequency in Hz.
    amplitude : float
        Step height (non-zero real).
    f_n_hz : float
        Natural frequency in Hz (> 0, below fs / 2).
    zeta : float
        Damping ratio in (0, 1).
    t_step : float
        Time of the step in seconds, in [0, duration).
    offset : float
        The value before the step.
    snr_db : float
        ``10 log10(sum y^2 / sum (y - x)^2)`` in dB (> 0; the constant counts as signal).
    seed : int
        Seed of the noise (>= 0).

    Returns
    -------
    DampedStep

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> s = od.examples.damped_step()
    >>> s.y.size, round(float(np.max(s.x)), 2)             # 1 + exp(-pi zeta / sqrt(1 - zeta^2))
    (500, 1.53)
    >>> round(float(s.derivative(2)[50]), 3), round(s.wn ** 2, 3)    # x'' jumps from 0 to a w_n^2
    (5684.892, 5684.892)
    """
    t, ts = _grid(duration, fs, "damped_step")
    amplitude = check_real("amplitude", amplitude)
    if amplitude == 0:
        raise ValueError("amplitude=0 gives no step: pass a non-zero step height")
    f_n = check_positive("f_n_hz", f_n_hz)
    if f_n >= 0.5 / ts:
        raise ValueError(f"f_n_hz={f_n_hz!r} must lie below fs/2 = {0.5 / ts!r} Hz")
    zeta = check_real("zeta", zeta)
    if not 0 < zeta < 1:
        raise ValueError(f"zeta={zeta!r} must lie in (0, 1) (an underdamped plant)")
    t_step = check_real("t_step", t_step)
    D = t.size * ts
    if not 0 <= t_step < D:
        raise ValueError(f"t_step={t_step!r} must lie in [0, {D!r}) s, inside the record")
    offset = check_real("offset", offset)
    snr_db = check_real("snr_db", snr_db)
    seed = _check_seed(seed)
    proto = DampedStep(t=t, y=t, x=t, ts=ts, snr_db=snr_db, seed=seed, noise_std=0.0,
                       amplitude=amplitude, wn=2 * math.pi * f_n, zeta=zeta, t_step=t_step,
                       offset=offset)
    x = proto._value(0, t)
    e, sd = _noise(x, snr_db, seed)
    return replace(proto, x=x, y=x + e, noise_std=sd)


def two_tones(*, duration: float = 1.3, fs: float = 1000.0,
              amplitudes: tuple[float, ...] = (1.0, 0.25),
              frequencies_hz: tuple[float, ...] = (7 * math.sqrt(2), 13 * math.pi),
              phases: tuple[float, ...] = (0.3, 1.9), snr_db: float = 30.0,
              seed: int = 11) -> TwoTones:
    """Two tones of incommensurate frequencies (``7 sqrt 2`` and ``13 pi`` Hz by default)
    over a record of no whole number of periods (12.87 and 53.09 periods), in white noise.

    Hard: the record is not periodic (its spectrum leaks, which a periodogram-based estimate
    must survive), and the weak upper tone carries as much of the first derivative as the
    strong lower one (4 times as much of the second).

    Parameters
    ----------
    duration : float
        Length in seconds.
    fs : float
        Sampling frequency in Hz.
    amplitudes : tuple of float
        Amplitudes of the tones.
    frequencies_hz : tuple of float
        Frequencies in Hz (>= 0, below fs / 2), as many as amplitudes.
    phases : tuple of float
        Phases in radians, as many as amplitudes.
    snr_db : float
        ``10 log10(sum y^2 / sum (y - x)^2)`` in dB (> 0).
    seed : int
        Seed of the noise (>= 0).

    Returns
    -------
    TwoTones

    Examples
    --------
    >>> import orthodiff as od
    >>> s = od.examples.two_tones(snr_db=10)
    >>> s.y.size, s.snr_db, s.amplitudes
    (1300, 10.0, (1.0, 0.25))
    """
    t, ts = _grid(duration, fs, "two_tones")
    amps = tuple(check_real("amplitudes", a) for a in amplitudes)
    freqs = tuple(check_real("frequencies_hz", f) for f in frequencies_hz)
    phs = tuple(check_real("phases", p) for p in phases)
    if not (len(amps) == len(freqs) == len(phs)) or not amps:
        raise ValueError(f"amplitudes, frequencies_hz and phases must have the same non-zero "
                         f"length (got {len(amps)}, {len(freqs)}, {len(phs)})")
    for f in freqs:
        if not 0 <= f < 0.5 / ts:
            raise ValueError(f"frequencies_hz entry {f!r} must lie in [0, fs/2 = {0.5 / ts!r}) Hz")
    snr_db = check_real("snr_db", snr_db)
    seed = _check_seed(seed)
    proto = TwoTones(t=t, y=t, x=t, ts=ts, snr_db=snr_db, seed=seed, noise_std=0.0,
                     amplitudes=amps, frequencies_hz=freqs, phases=phs)
    x = proto._value(0, t)
    if not np.any(x):
        raise ValueError("the tones sum to zero at every sample: nothing to measure")
    e, sd = _noise(x, snr_db, seed)
    return replace(proto, x=x, y=x + e, noise_std=sd)
