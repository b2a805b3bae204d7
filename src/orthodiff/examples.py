"""The example signal that ships with orthodiff (thesis Example 3.8, a synthetic replica).

``x(t) = 2.15 sin(2 pi 10 t) + 0.4 sin(2 pi 80 t)`` sampled at 5 kHz for 0.4 s, plus white
Gaussian noise scaled so that ``10 log10(sum y^2 / sum (y - x)^2) = 27 dB`` exactly (the SNR
definition of Example 3.8), drawn from ``numpy.random.default_rng(seed)``.  The thesis used a
laboratory measurement of this signal; ours is generated, so numbers that depend on the noise
differ from the thesis while noise-free quantities (SBR) follow from the formulas.

Examples
--------
>>> import orthodiff as od
>>> s = od.examples.two_sines()
>>> len(s.t), s.amplitudes, s.frequencies_hz
(2000, (2.15, 0.4), (10.0, 80.0))
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._validation import check_int, check_positive, check_real

__all__ = ["ExampleSignal", "two_sines"]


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
