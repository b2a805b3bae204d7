"""Quality measures of section 3.3.1: SNRout, SBR, delay-compensated RMSE.

Each measure skips the first ``start`` samples (the warm-up of a filter: pass its window
length) and compares sample by sample, so the reference must already be delayed by the
filter's delay (:meth:`orthodiff.examples.ExampleSignal.derivative` with ``delay=``).

Examples
--------
>>> import orthodiff as od
>>> s = od.examples.two_sines()
>>> f = od.Jacobi.from_cutoff(2010.6, alpha=3, beta=3, N=1, ts=s.ts).discretize(s.ts, order=1)
>>> truth = s.derivative(1, delay=f.delay)
>>> round(od.metrics.sbr_db(truth, f.apply(s.x), f.window), 1)  # bias of the noise-free output
44.1
"""

from __future__ import annotations

import numpy as np

__all__ = ["snr_out_db", "sbr_db", "rmse"]


def _window(a, start):
    a = np.asarray(a, dtype=float)
    return a[start:]


def snr_out_db(x_hat, y_hat, start: int) -> float:
    """Output signal-to-noise ratio ``SNRout = sum |x_hat|^2 / sum |x_hat - y_hat|^2`` in dB.

    Parameters
    ----------
    x_hat : array_like of float
        The filter applied to the noise-free signal.
    y_hat : array_like of float
        The filter applied to the measured (noisy) signal.
    start : int
        First sample compared (the window length: the outputs before are warm-up).

    Returns
    -------
    float
        SNRout in dB (``inf`` if the two agree exactly).

    Examples
    --------
    >>> round(snr_out_db([1.0, 1.0, 1.0, 1.0], [1.0, 1.0, 1.0, 2.0], 0), 4)  # 10 log10(4 / 1)
    6.0206
    """
    xh, yh = _window(x_hat, start), _window(y_hat, start)
    return float(10 * np.log10(np.sum(xh**2) / np.sum((xh - yh) ** 2)))


def sbr_db(truth_delayed, x_hat, start: int) -> float:
    """Signal-to-bias ratio ``SBR = sum |x_delta^(n)|^2 / sum |x_delta^(n) - x_hat|^2`` in dB.

    The error of the noise-free estimate against the exact derivative delayed by the
    filter's delay (the bias of the filter, without noise).

    Parameters
    ----------
    truth_delayed : array_like of float
        The exact n-th derivative at ``t - delay``.
    x_hat : array_like of float
        The filter applied to the noise-free signal.
    start : int
        First sample compared (the window length).

    Returns
    -------
    float
        SBR in dB.

    Examples
    --------
    >>> round(sbr_db([9.0, 1.0, 3.0], [0.0, 1.0, 2.0], 1), 6)  # 10 log10(10 / 1)
    10.0
    """
    tr, xh = _window(truth_delayed, start), _window(x_hat, start)
    return float(10 * np.log10(np.sum(tr**2) / np.sum((tr - xh) ** 2)))


def rmse(truth_delayed, estimate, start: int) -> float:
    """Root-mean-square error of ``estimate`` against the delayed truth from ``start``.

    Parameters
    ----------
    truth_delayed : array_like of float
        The exact n-th derivative at ``t - delay``.
    estimate : array_like of float
        The filter output.
    start : int
        First sample compared (the window length).

    Returns
    -------
    float
        The RMSE in the units of the derivative.

    Examples
    --------
    >>> round(rmse([0.0, 0.0, 3.0, 4.0], [9.0, 9.0, 3.0, 5.0], 2), 6)  # sqrt((0 + 1) / 2)
    0.707107
    """
    tr, es = _window(truth_delayed, start), _window(estimate, start)
    return float(np.sqrt(np.mean((tr - es) ** 2)))
