"""Quality measures of section 3.3.1: SNRout, SBR, delay-compensated RMSE."""

from __future__ import annotations

import numpy as np

__all__ = ["snr_out_db", "sbr_db", "rmse"]


def _window(a, start):
    a = np.asarray(a, dtype=float)
    return a[start:]


def snr_out_db(x_hat, y_hat, start: int) -> float:
    """SNRout = sum |x_hat|^2 / sum |x_hat - y_hat|^2 from sample ``start`` (the window
    length), in dB; x_hat: filter applied to the noise-free signal, y_hat: to the measured."""
    xh, yh = _window(x_hat, start), _window(y_hat, start)
    return float(10 * np.log10(np.sum(xh**2) / np.sum((xh - yh) ** 2)))


def sbr_db(truth_delayed, x_hat, start: int) -> float:
    """SBR = sum |x_delta^(n)|^2 / sum |x_delta^(n) - x_hat|^2 from ``start``, in dB, with
    ``truth_delayed`` the exact derivative delayed by the filter's delay."""
    tr, xh = _window(truth_delayed, start), _window(x_hat, start)
    return float(10 * np.log10(np.sum(tr**2) / np.sum((tr - xh) ** 2)))


def rmse(truth_delayed, estimate, start: int) -> float:
    """Root-mean-square error of ``estimate`` against the delayed truth from ``start``."""
    tr, es = _window(truth_delayed, start), _window(estimate, start)
    return float(np.sqrt(np.mean((tr - es) ** 2)))
