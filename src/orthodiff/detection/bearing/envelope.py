"""The classical baseline detector: the envelope spectrum."""

from __future__ import annotations

import numpy as np
from scipy import signal

from ..._validation import as_float_array
from .units import sampling_period

__all__ = ["envelope_spectrum"]


def envelope_spectrum(y, fs: float | None = None, *, ts: float | None = None,
                      band: tuple | None = None, order: int = 4):
    """Envelope spectrum (the classical detector).

    Band-pass (Butterworth of ``order``, ``band`` in Hz), Hilbert envelope, amplitude spectrum
    of the mean-removed envelope.

    Parameters
    ----------
    y : array_like
        1-D acceleration.
    fs : float, optional
        Deprecated (the old positional argument): sampling rate in Hz.
    ts : float
        Sampling period in seconds (keyword; the positional slot keeps the old meaning, Hz,
        for one release).
    band : (float, float), optional
        Pass band in Hz, ``0 < low < high < 1/(2 ts)``; None: no band-pass.
    order : int
        Butterworth order.

    Returns
    -------
    freqs, amplitude : ndarray
        Frequencies in Hz and the amplitude spectrum of the envelope.

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff.detection import envelope_spectrum
    >>> ts = 1e-4
    >>> t = np.arange(10000) * ts
    >>> y = (1 + np.cos(2 * np.pi * 37 * t)) * np.sin(2 * np.pi * 2000 * t)   # 37 Hz envelope
    >>> f, a = envelope_spectrum(y, ts=ts, band=(1000.0, 3000.0))
    >>> float(f[np.argmax(a)])
    37.0
    """
    ts = sampling_period(ts, fs, where="envelope_spectrum")
    y = as_float_array("y", y)
    rate = 1.0 / ts
    if band is not None:
        lo, hi = band
        if not 0 < lo < hi < rate / 2:
            raise ValueError(f"band={band!r} must satisfy 0 < low < high < 1/(2 ts)="
                             f"{rate / 2!r} Hz")
        sos = signal.butter(order, [lo, hi], btype="bandpass", fs=rate, output="sos")
        y = signal.sosfiltfilt(sos, y)
    env = np.abs(signal.hilbert(y))
    env = env - env.mean()
    spec = np.abs(np.fft.rfft(env)) * 2 / env.size
    return np.fft.rfftfreq(env.size, ts), spec
