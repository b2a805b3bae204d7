"""What the tuner measures on the signal: kappa_P (3.29), a data-driven kappa, the estimated
derivative error (risk, RMSE), the white-noise floor and the power cutoff.

kappa_P and the delay.  The estimate at sample k refers to the time ``t_k - delay``; P(f) is
taken over the same stretch of the signal's time axis as P(f_hat) (the cumulative power of the
measurement is interpolated at the delayed end points).  Without this alignment the ratio of a
record holding a few periods of a slow sine depends on where the stretch starts and even
exceeds 1 (the shipped example: kappa_P(T) is then not monotone).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .._validation import as_float_array, check_order, check_positive

__all__ = [
    "KAPPA_RISK_FACTORS",
    "LagTables",
    "RMSE_MODEL_FACTOR",
    "RMSEEstimate",
    "SPECTRAL_MIN_SAMPLES",
    "SPECTRAL_MIN_WINDOWS",
    "SignalSpectrum",
    "aligned_power",
    "check_signal",
    "derivative_power",
    "derivative_risk",
    "derivative_rmse",
    "derivative_rmse_interval",
    "kappa_p",
    "noise_floor",
    "power_cutoff",
    "signal_bins",
    "suggest_kappa",
    "use_spectrum",
]

#: Multiples c of the estimated noise share s tried by ``kappa="risk"`` (kappa = 1 - c s).
KAPPA_RISK_FACTORS = (1.0, 1.4, 2.0, 2.8, 4.0)


def check_signal(y, center: bool = False) -> np.ndarray:
    """The measured signal as a finite, non-constant 1-d float array (mean removed if
    ``center``), or a ValueError saying why kappa_P (3.29) cannot be computed from it.

    Parameters
    ----------
    y : array_like
        The measurement.
    center : bool
        Remove the mean.

    Returns
    -------
    ndarray

    Examples
    --------
    >>> check_signal([1.0, 2.0, 3.0], center=True)
    array([-1.,  0.,  1.])
    >>> check_signal([2.0, 2.0])
    Traceback (most recent call last):
    ...
    ValueError: y is constant (2.0): kappa_P (3.29) is undefined (P(f) = 0) or equal to 1 ...
    """
    y = as_float_array("y", y)
    if y.ndim != 1:
        raise ValueError(f"y must be one-dimensional (got shape {y.shape})")
    if not np.all(np.isfinite(y)):
        i = int(np.argmax(~np.isfinite(y)))
        raise ValueError(f"y contains NaN or inf (first at index {i}); kappa_P (3.29) needs "
                         "finite samples: clean or interpolate the data first")
    if y.size and np.all(y == y[0]):
        what = "all zero" if y[0] == 0 else f"constant ({float(y[0])!r})"
        raise ValueError(f"y is {what}: kappa_P (3.29) is undefined (P(f) = 0) or equal to 1 "
                         "for every filter, so there is nothing to tune against")
    if center:
        y = y - y.mean()
    return y


def aligned_power(c: np.ndarray, n: int, L: int, d: float) -> float:
    """Mean of y^2 over the time stretch the valid estimates ``[L-1, n-1]`` of an L-tap filter
    with delay ``d`` (samples) refer to; ``c`` is the cumulative power ``[0, cumsum(y**2)]``.

    Parameters
    ----------
    c : ndarray
        ``np.concatenate([[0], np.cumsum(y * y)])`` (n + 1 entries).
    n, L : int
        Signal length and filter window (samples).
    d : float
        Filter delay in samples (fractional delays interpolate ``c``).

    Returns
    -------
    float
        The aligned P(f), NaN if the stretch is empty.

    Examples
    --------
    >>> import numpy as np
    >>> y = np.arange(1.0, 5.0)                 # powers 1, 4, 9, 16
    >>> c = np.concatenate([[0.0], np.cumsum(y * y)])
    >>> aligned_power(c, 4, 2, 1.0)             # outputs 1..3 estimate samples 0..2
    4.666666666666667
    """
    a = max(L - 1 - d, 0.0)
    b = min(n - d, float(n))
    if not b > a:
        return float("nan")
    return float((_interp_cumulative(b, c, n) - _interp_cumulative(a, c, n)) / (b - a))


def _interp_cumulative(x: float, c: np.ndarray, n: int) -> float:
    """``np.interp(x, arange(n + 1), c)`` without building the O(n) grid (the same arithmetic:
    ``np.interp`` on the two neighbouring nodes)."""
    i = min(max(int(math.floor(x)), 0), n - 1)
    return float(np.interp(x, (float(i), float(i + 1)), c[i:i + 2]))


def kappa_p(filt, y, *, center: bool = False) -> float:
    """The power ratio (3.29) of an order-0 filter ``filt`` on the signal ``y``.

    ``P(f_hat)`` is the mean square of the valid outputs, ``P(f)`` the mean square of ``y`` over
    the stretch of time those outputs estimate (shifted by ``filt.delay``, fractional delays by
    interpolating the cumulative power).

    Parameters
    ----------
    filt : FIRFilter or IIRFilter
        An order-0 (smoothing) filter; an IIR filter's transient is skipped.
    y : array_like, 1-d
        The measured signal (finite, not constant).
    center : bool
        Remove the mean of ``y`` first.

    Returns
    -------
    float

    Examples
    --------
    >>> import orthodiff as od
    >>> s = od.examples.two_sines()
    >>> f = od.Jacobi(alpha=3, beta=3, N=1, T=60 * s.ts).discretize(s.ts, order=0)
    >>> round(kappa_p(f, s.y), 4)
    0.9907
    """
    if getattr(filt, "order", 0) != 0:
        raise ValueError(f"kappa_P (3.29) compares the smoothed signal (order 0) with the signal; "
                         f"got a filter of order={filt.order}")
    y = check_signal(y, center)
    n = y.size
    taps = getattr(filt, "taps", None)
    if taps is not None:
        L = taps.size
        if n < L + 1:
            raise ValueError(f"y has {n} samples, fewer than the filter window of {L} + 1")
        out = np.convolve(y, taps, mode="valid")
    else:  # IIR: skip the transient
        L = int(filt.settling_samples()) + 1
        if n < 2 * L:
            raise ValueError(f"y has {n} samples, fewer than twice the IIR settling time {L}")
        out = filt.apply(y, initial="steady")[L - 1:]
    c = np.concatenate([[0.0], np.cumsum(y * y)])
    den = aligned_power(c, n, L, filt.delay / filt.ts)
    return float(np.mean(out * out) / den)


def suggest_kappa(y, ts: float, *, center: bool = True) -> float:
    """A data-driven kappa (the thesis' open question 1): the signal fraction of the power.

    The white-noise floor is estimated as the median of the periodogram over the upper half of
    the band (where a band-limited signal has no power), and ``kappa = 1 - noise / total``.

    Parameters
    ----------
    y : array_like, 1-d
        The measured signal (at least 16 samples).
    ts : float
        Sampling period in seconds.
    center : bool
        Remove the mean first (default True: an offset is no noise).

    Returns
    -------
    float in [1e-3, 1]

    Examples
    --------
    >>> import orthodiff as od
    >>> s = od.examples.two_sines()
    >>> 0.99 < suggest_kappa(s.y, s.ts) < 1.0
    True
    """
    check_positive("ts", ts)
    y = check_signal(y, center)
    n = y.size
    if n < 16:
        raise ValueError(f"y has {n} samples; suggest_kappa needs at least 16")
    Y = np.abs(np.fft.rfft(y * np.hanning(n))) ** 2
    floor = float(np.median(Y[Y.size // 2:]))
    # periodogram bins of white noise have the mean floor / ln 2 (exponential distribution)
    noise_share = floor / math.log(2) * Y.size / float(np.sum(Y))
    return float(min(max(1.0 - noise_share, 1e-3), 1.0))


def noise_floor(y: np.ndarray, taper: float = 0.25) -> tuple[np.ndarray, float, np.ndarray]:
    """Tapered periodogram ``Y`` of ``y``, its white-noise level per bin and the window.

    The level is the median of ``Y`` over the upper half of the band divided by ln 2, as in
    :func:`suggest_kappa`.  The window is a Tukey window with 25 % cosine tapers: flat over most
    of the record, so the risk weights the samples (nearly) uniformly like an RMSE does, and,
    like Hann, with a continuous first derivative, so the leakage of a strong low-frequency
    signal into the high-frequency bins (where the ideal derivative weights it by w^2) falls off
    as 1/w^6.

    Parameters
    ----------
    y : ndarray, 1-d
    taper : float
        The fraction of the record in the two cosine tapers (``scipy.signal.windows.tukey``'s
        alpha, in [0, 1]; default 0.25).

    Returns
    -------
    Y : ndarray
        ``|rfft(y * w)|^2``.
    floor : float
        White-noise level of one bin of ``Y``.
    w : ndarray
        The window.

    Examples
    --------
    >>> import numpy as np
    >>> y = np.random.default_rng(0).standard_normal(4096)
    >>> Y, floor, w = noise_floor(y)
    >>> bool(abs(floor / np.sum(w ** 2) - 1) < 0.1)    # unit variance
    True
    """
    from scipy.signal.windows import tukey

    w = tukey(y.size, taper)
    Y = np.abs(np.fft.rfft(y * w)) ** 2
    return Y, float(np.median(Y[Y.size // 2:])) / math.log(2), w


def derivative_risk(filt, y, *, center: bool = True) -> float:
    """Estimated mean-square error of ``filt`` (n-th derivative) at its own delay, from ``y`` alone.

    A frequency-domain unbiased risk estimate (Stein's idea applied bin by bin): with the
    periodogram ``Y_k`` of the measurement tapered by a window ``w`` (Tukey, 25 % cosine
    tapers), its white-noise level ``s2`` (the median over the upper half of the band, as in
    :func:`suggest_kappa`), the filter's response ``H_k`` and the ideal delayed derivative
    ``D_k = (i w_k)^n exp(-i w_k delay)``,

        R = mean_k [ (|H_k - D_k|^2 - |D_k|^2) (Y_k / sum(w^2) - s2) + s2 |H_k|^2 ].

    ``E[Y_k / sum(w^2)] = S_k + s2`` makes ``R + mean_k |D_k|^2 S_k`` an unbiased estimate of the
    (window-weighted) mean-square error of the estimate against ``y^(n)(t - delay)``; the term
    ``mean_k |D_k|^2 S_k`` (the power of the true derivative) does not depend on the filter and
    is left out, since its unbiased estimate is dominated by the noise at high frequencies.
    ``R`` thus ranks filters by their expected error but is no error itself: it may be
    negative.  :func:`derivative_rmse` adds a thresholded estimate of the left-out term
    (:func:`derivative_power`) and reports a root-mean-square error.  For pure white noise of
    variance ``s2``, ``E[R] = s2 * sum(taps**2)`` (Parseval).

    Parameters
    ----------
    filt : DiscreteFilter
        Any filter with ``frequency_response``, ``order``, ``ts`` and ``delay``.
    y : array_like, 1-d
        The measured signal (at least 16 samples).
    center : bool
        Remove the mean first.

    Returns
    -------
    float

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> y = np.random.default_rng(0).standard_normal(2 ** 14)
    >>> f = od.Jacobi(alpha=2, beta=2, N=1, T=20e-3).discretize(1e-3, order=1)
    >>> r = derivative_risk(f, y)
    >>> bool(abs(r / np.sum(f.taps ** 2) - 1) < 0.1)
    True
    """
    R, _, _ = _risk_terms(filt, y, center)
    return R


def _spectrum(y, center, what, taper=0.25, with_window=False):
    y = check_signal(y, center)
    n = y.size
    if n < 16:
        raise ValueError(f"y has {n} samples; {what} needs at least 16")
    Y, floor, w = noise_floor(y, taper)
    sw2 = float(np.sum(w * w))
    wt = np.full(Y.size, 2.0)  # one-sided spectrum: the inner bins count twice
    wt[0] = 1.0
    if n % 2 == 0:
        wt[-1] = 1.0
    if with_window:
        return n, Y / sw2, floor / sw2, wt, w
    return n, Y / sw2, floor / sw2, wt


#: Probability that white noise alone makes :func:`signal_bins` count some band as signal
#: (a false band at high frequency inflates a derivative's power by its weight w^(2n)).
BAND_FALSE_ALARM = 1e-4


def signal_bins(P: np.ndarray, s2: float) -> np.ndarray:
    """The bins of the periodogram ``P`` (white-noise level ``s2`` per bin) counted as
    signal by :func:`derivative_power`.

    Two tests, each controlling its false detections over the whole band: a bin whose power
    exceeds ``2 ln(m) s2`` (m bins; white noise, exponential with mean ``s2``, exceeds it in
    about one bin of the m), and a band (of at least 8 bins, growing by 25 % per band, from
    bin 1 on) whose mean exceeds ``s2 (q + d)``: ``q`` the quantile of the mean of ``w``
    white-noise bins (a Gamma(w, 1/w) variable) exceeded with probability
    :data:`BAND_FALSE_ALARM` / (number of bands), and ``d = 3 * 1.44 / sqrt(number of bins of
    the upper half)`` (three standard deviations of the median estimate of ``s2``).  The band
    test finds the weak, broad content one bin does not show: the harmonics of a triangle wave
    or a transient, the spread of a sweep.  (With a Gaussian threshold ``sqrt(2 ln bands)``
    instead, about two records in a thousand of sines in white noise had a noise band counted
    as signal, and the estimated RMSE of a first derivative doubled.)

    Parameters
    ----------
    P : ndarray
        Periodogram bins (DC first).
    s2 : float
        White-noise level of one bin.

    Returns
    -------
    ndarray of bool

    Examples
    --------
    >>> import numpy as np
    >>> P = np.random.default_rng(1).exponential(1.0, 512)     # white noise, level 1
    >>> int(signal_bins(P, 1.0).sum())
    0
    >>> P[100:200] += 2.0            # weak and broad: no bin exceeds 2 ln(512) = 12.5
    >>> bool(signal_bins(P, 1.0)[120:170].all()), bool(P.max() < 12.5)
    (True, True)
    """
    P = np.asarray(P, dtype=float)
    m = P.size
    sig = P > 2.0 * math.log(max(m, 2)) * s2
    edges = [1]
    while edges[-1] < m:
        edges.append(min(m, max(edges[-1] + 8, int(edges[-1] * 1.25))))
    from scipy.special import gammainccinv

    bands = max(len(edges) - 1, 1)
    d = 3.0 * 1.44 / math.sqrt(max(m - m // 2, 1))
    for a, b in zip(edges[:-1], edges[1:]):
        w = b - a
        # the mean of w white-noise bins is Gamma(w, 1/w): exceeded with probability
        # BAND_FALSE_ALARM / bands, so that the whole band's false alarms stay that rare
        limit = gammainccinv(w, BAND_FALSE_ALARM / bands) / w
        if np.mean(P[a:b]) > s2 * (limit + d):
            sig[a:b] = True
    return sig


def _risk_terms(filt, y, center):
    """(R, the noise part s2 mean|H|^2, n) of :func:`derivative_risk`."""
    n, P, s2, wt = _spectrum(y, center, "derivative_risk")
    order = int(getattr(filt, "order", 0))
    om = 2 * math.pi * np.fft.rfftfreq(n, float(filt.ts))
    H = np.asarray(filt.frequency_response(om))
    if H.ndim == 2:  # a state-variable filter answers for each of its orders: the highest
        H = H[-1]
    D = (1j * om) ** order * np.exp(-1j * om * float(filt.delay))
    H2 = np.abs(H) ** 2
    R = (np.abs(H - D) ** 2 - np.abs(D) ** 2) * (P - s2) + s2 * H2
    return float(np.dot(wt, R) / n), float(s2 * np.dot(wt, H2) / n), n


def derivative_power(y, ts: float, order: int = 1, *, center: bool = True) -> float:
    """Estimated mean square of the n-th derivative of the clean signal, from ``y`` alone.

    The term :func:`derivative_risk` leaves out, ``mean_k |D_k|^2 S_k`` with
    ``|D_k|^2 = w_k^(2n)``, estimated by thresholding of the tapered periodogram: a bin counts
    as signal (``S_k = P_k - s2``) where it or its band stands out of the noise
    (:func:`signal_bins`), the other bins count as noise (``S_k = 0``).  Signal components
    buried in the noise are missed, so the estimate errs low.  (The band test was added for
    issue 11: with the single-bin test alone the derivative power of a triangle wave or of a
    step response, spread thinly over many bins, was missed and the RMSE of long filters
    underestimated up to nine times.)

    Parameters
    ----------
    y : array_like, 1-d
        The measured signal (at least 16 samples).
    ts : float
        Sampling period in seconds.
    order : int
        Derivative order n (0: the power of the clean signal).
    center : bool
        Remove the mean first (default True: a constant has no derivative).

    Returns
    -------
    float
        In (units of y / s^n)^2.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(4000) * 1e-3
    >>> y = np.sin(2 * np.pi * 5 * t) + 0.05 * np.random.default_rng(0).standard_normal(4000)
    >>> p = derivative_power(y, 1e-3, 1)        # exact: (2 pi 5)^2 / 2 = 493.5
    >>> bool(abs(p / 493.5 - 1) < 0.02)
    True
    """
    check_positive("ts", ts)
    order = check_order(order)
    n, P, s2, wt = _spectrum(y, center, "derivative_power")
    om = 2 * math.pi * np.fft.rfftfreq(n, float(ts))
    S = np.where(signal_bins(P, s2), P - s2, 0.0)
    return float(np.dot(wt, om ** (2 * order) * S) / n)


def derivative_rmse(filt, y, *, center: bool = True) -> float:
    """Estimated root-mean-square error of ``filt`` (n-th derivative) at its own delay, from
    ``y`` alone: ``sqrt(R + derivative_power)`` (with an interval:
    :func:`derivative_rmse_interval`).

    ``R`` is :func:`derivative_risk` (an unbiased estimate of the mean-square error minus the
    filter-independent power of the true derivative), :func:`derivative_power` estimates that
    power; the square root is taken of the sum, bounded below by the estimated noise part of
    the error, ``s2 mean |H|^2`` (the error is never smaller than the noise the filter
    passes).  Filters on the same signal rank alike by ``R`` and by this RMSE wherever the
    bound does not apply (``kappa="risk"`` ranks by the RMSE, ties by ``R``).  On the shipped
    example and on sines in white noise it lies within about 20 % of the true RMSE of
    well-tuned filters (more for filters far from the optimum, whose error is dominated by the
    estimated derivative power); on the harder problems of :mod:`orthodiff.examples` within a
    factor 1.4 in 90 % of the cases and 3 in all (see :func:`derivative_rmse_interval`).

    Parameters
    ----------
    filt : DiscreteFilter
        Any filter with ``frequency_response``, ``order``, ``ts`` and ``delay``.
    y : array_like, 1-d
        The measured signal (at least 16 samples).
    center : bool
        Remove the mean first.

    Returns
    -------
    float
        In units of y / s^n.

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> s = od.examples.two_sines()
    >>> f = od.Jacobi(alpha=3, beta=3, N=1, T=40 * s.ts).discretize(s.ts, order=1)
    >>> true = np.sqrt(np.mean((f.apply(s.y) - s.derivative(1, f.delay))[40:] ** 2))
    >>> bool(abs(derivative_rmse(f, s.y) / true - 1) < 0.1)
    True
    """
    return derivative_rmse_interval(filt, y, center=center).rmse


class RMSEEstimate(NamedTuple):
    """An estimated RMSE of a derivative filter with its interval
    (:func:`derivative_rmse_interval`).

    Attributes
    ----------
    rmse : float
        The estimate (:func:`derivative_rmse`), units of y / s^n.
    low, high : float
        The interval.
    std : float
        Standard deviation of the mean-square estimate from the noise (units of y^2 / s^2n).

    Examples
    --------
    >>> e = RMSEEstimate(2.0, 1.5, 2.6, 0.3)
    >>> e.rmse, e.high
    (2.0, 2.6)
    """

    rmse: float
    low: float
    high: float
    std: float


def _mean_square(filt, y, center, taper):
    """(M, the noise part, std(M), n) of :func:`derivative_rmse_interval` with a Tukey taper
    of fraction ``taper``."""
    n, P, s2, wt, w = _spectrum(y, center, "derivative_rmse", taper, with_window=True)
    order = int(getattr(filt, "order", 0))
    om = 2 * math.pi * np.fft.rfftfreq(n, float(filt.ts))
    H = np.asarray(filt.frequency_response(om))
    if H.ndim == 2:  # a state-variable filter answers for each of its orders: the highest
        H = H[-1]
    D = (1j * om) ** order * np.exp(-1j * om * float(filt.delay))
    E2 = np.abs(H - D) ** 2
    H2 = np.abs(H) ** 2
    sig = signal_bins(P, s2)
    # signal bins: |H - D|^2 (P - s2); noise bins: the risk's (|H - D|^2 - |D|^2) (P - s2)
    c = wt * np.where(sig, E2, E2 - np.abs(D) ** 2) / n
    noise = float(s2 * np.dot(wt, H2) / n)
    M = float(np.dot(c, P - s2)) + noise
    g = float(n * np.sum(w ** 4) / np.sum(w * w) ** 2)
    S = np.maximum(P - s2, 0.0)
    std = math.sqrt(max(g * float(np.dot(c * c, s2 * (2.0 * S + s2))), 0.0))
    return M, noise, std, n


def derivative_rmse_interval(filt, y, *, center: bool = True, z: float = 2.0) -> RMSEEstimate:
    """:func:`derivative_rmse` with an interval, from ``y`` alone.

    The mean-square estimate ``M = R + derivative_power`` (:func:`derivative_risk`) is a
    weighted sum of periodogram bins, ``M = sum_k c_k (P_k - s2) + s2 mean|H|^2`` with
    ``c_k = |H_k - D_k|^2`` in the bins counted as signal (:func:`signal_bins`) and
    ``|H_k - D_k|^2 - |D_k|^2`` in the others.  For a fixed signal in white Gaussian noise a
    bin of clean power ``S_k`` has the variance ``s2 (2 S_k + s2)``, so the noise alone gives

        std(M) = sqrt(g sum_k c_k^2 s2 (2 S_k + s2)),   S_k = max(P_k - s2, 0),

    ``g = n sum(w^4) / sum(w^2)^2`` (the taper's correlation of neighbouring bins).  That is
    not the whole uncertainty: the estimate is biased where the signal is not stationary
    (the taper weights the samples unequally, an RMSE does not: a transient near an end, a
    sweep), where content lies buried in the noise (missed, so the estimate errs low) and
    where the record leaks.  A model factor covers this:
    ``F = RMSE_MODEL_FACTOR * exp(|ln(rmse_10 / rmse)|)``, ``rmse_10`` the same estimate with
    a 10 % taper instead of 25 % (the two agree on stationary signals and differ where the
    taper's weighting matters), and the interval is

        low = sqrt(max(M - z std(M), noise part)) / F,    high = sqrt(M + z std(M)) * F.

    Measured on the synthetic problems of :mod:`orthodiff.examples` with known truth (swept
    sine, triangle, damped step, two tones at 30 and 10 dB, the shipped two sines; three
    seeds, orders 1 and 2, the three families, kappa 0.95, 0.99, 0.995 and "auto": 396
    tuned filters, the true RMSE at the filter's delay after the warm-up): ``rmse`` lies
    within a factor 1.4 of the truth in 90 % of the cases and within 3 in all (the worst: a
    second derivative of the step response, whose second derivative jumps, and long filters
    on the triangle), and the interval holds the truth in 98 % of them (89 % on the triangle,
    the worst kind); its median width ``high / low`` is 2.  On 54 other cases (one filter per
    problem, order and family tuned with ``kappa="auto"`` on seed 4, estimated on seeds 5 and
    6) the factors are 1.62 (90 %) and 2.57 (all) and the interval holds the truth in 98 %;
    ``tests/test_autotune_relax.py`` asserts 1.7, 3 and 90 % there.

    Parameters
    ----------
    filt : DiscreteFilter
        Any filter with ``frequency_response``, ``order``, ``ts`` and ``delay``.
    y : array_like, 1-d
        The measured signal (at least 16 samples).
    center : bool
        Remove the mean first.
    z : float
        Multiple of ``std(M)`` (> 0; 2: about 95 % for the noise part alone).

    Returns
    -------
    RMSEEstimate

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> s = od.examples.two_sines()
    >>> f = od.Jacobi(alpha=3, beta=3, N=1, T=40 * s.ts).discretize(s.ts, order=1)
    >>> e = derivative_rmse_interval(f, s.y)
    >>> true = s.derivative(1, f.delay)[f.window - 1:]
    >>> true = float(np.sqrt(np.mean((f.apply(s.y)[f.window - 1:] - true) ** 2)))
    >>> bool(e.low <= true <= e.high), e.rmse == derivative_rmse(f, s.y)
    (True, True)
    """
    z = check_positive("z", z)
    M, noise, std, _ = _mean_square(filt, y, center, 0.25)
    M10, _, _, _ = _mean_square(filt, y, center, 0.1)
    return _interval(M, noise, std, M10, z)


def _interval(M, noise, std, M10, z) -> RMSEEstimate:
    """The :class:`RMSEEstimate` of the mean squares ``M`` (25 % taper) and ``M10`` (10 %)."""
    rmse = math.sqrt(max(M, noise, 0.0))
    rmse10 = math.sqrt(max(M10, noise, 0.0))
    spread = abs(math.log(rmse10 / rmse)) if rmse > 0 and rmse10 > 0 else 0.0
    F = RMSE_MODEL_FACTOR * math.exp(spread)
    low = math.sqrt(max(M - z * std, noise, 0.0)) / F
    high = math.sqrt(max(M + z * std, noise, 0.0)) * F
    return RMSEEstimate(rmse, low, high, std)


#: The model factor of :func:`derivative_rmse_interval` (see there): the estimate's bias on
#: the test problems that no variance shows (calibrated on three seeds, checked on others).
RMSE_MODEL_FACTOR = 1.2


def power_cutoff(y, ts: float, kappa: float) -> float:
    """The frequency (rad/s) below which a fraction ``kappa`` of the signal's power lies.

    Parameters
    ----------
    y : ndarray, 1-d
    ts : float
        Sampling period in seconds.
    kappa : float in (0, 1]

    Returns
    -------
    float
        A bin frequency ``2 pi k / (n ts)``, k at least 1.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(1000) * 1e-3
    >>> y = 5 * np.sin(2 * np.pi * 10 * t) + np.sin(2 * np.pi * 80 * t)
    >>> round(power_cutoff(y, 1e-3, 0.95) / (2 * np.pi), 6)
    10.0
    """
    n = y.size
    Y = np.abs(np.fft.rfft(y)) ** 2
    if n % 2 == 0:
        Y[1:-1] *= 2
    else:
        Y[1:] *= 2
    cum = np.cumsum(Y) / np.sum(Y)
    k = int(np.searchsorted(cum, kappa))
    k = min(max(k, 1), Y.size - 1)
    return 2 * math.pi * k / (n * ts)


#: Records at least this long (samples) are tuned on :class:`SignalSpectrum` (kappa_P from the
#: autocorrelation, the risk from cached periodograms); shorter ones by the time-domain
#: measures exactly as before (a convolution per kappa_P evaluation costs well under a
#: millisecond there).  See also :data:`SPECTRAL_MIN_WINDOWS`.
SPECTRAL_MIN_SAMPLES = 20_000
#: ... and at least this many windows long: below, the O(L^2) edge terms of
#: :meth:`SignalSpectrum.filtered_energy` cost about what the O(n L) convolution does.
SPECTRAL_MIN_WINDOWS = 8


def use_spectrum(n: int, L: int = 1) -> bool:
    """The switch rule of the tuner: kappa_P of an ``L``-tap filter on an ``n``-sample record
    is evaluated by :meth:`SignalSpectrum.kappa_p` (cost independent of ``n``) rather than by
    convolution (cost ``n L``) when ``n >= SPECTRAL_MIN_SAMPLES`` and
    ``n >= SPECTRAL_MIN_WINDOWS * L``.

    Parameters
    ----------
    n : int
        Record length (samples).
    L : int
        Filter window (samples; 1: the record alone decides, as for the risk).

    Returns
    -------
    bool

    Examples
    --------
    >>> use_spectrum(2_000, 40), use_spectrum(1_000_000, 40), use_spectrum(100_000, 20_000)
    (False, True, False)
    """
    return n >= SPECTRAL_MIN_SAMPLES and n >= SPECTRAL_MIN_WINDOWS * L


def _fast_conv(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The full linear convolution, by FFT where both are long."""
    if min(a.size, b.size) < 1024:
        return np.convolve(a, b)
    from scipy.signal import fftconvolve

    return fftconvolve(a, b)


class SignalSpectrum:
    """What the tuner measures on one record, computed once per record so that each
    candidate filter costs O(window) (kappa_P) or one FFT of its taps (the risk) instead of a
    convolution with the whole record.

    kappa_P (3.29) of an L-tap FIR filter ``h`` with delay ``d`` samples is
    ``E_valid / (c(n - d) - c(L - 1 - d))``: the energy of the ``n - L + 1`` valid outputs
    over the energy of the signal on the stretch of time they estimate (:func:`kappa_p`,
    :func:`aligned_power`; ``c`` the cumulative power, interpolated at fractional delays).
    Its spectral counterpart: the energy of the *full* linear convolution (``n + L - 1``
    outputs) is, by Parseval and Wiener-Khinchin,

        E_full = (1/2 pi) int |H(e^jw)|^2 |Y(e^jw)|^2 dw = sum_{|l| < L} r_h[l] r_y[l],

    ``|Y|^2`` the periodogram of the untapered record (zero-padded to at least ``2n - 1``
    points, so that its inverse FFT is the linear autocorrelation ``r_y``, not a circular
    one) and ``r_h`` the autocorrelation of the taps: ``|H|^2`` is a trigonometric
    polynomial of degree ``L - 1``, so its integral against the periodogram needs only the
    ``2L - 1`` lags of ``r_y``: O(L) numbers per filter, computed once per record by one FFT.
    The full convolution differs from the valid one by its ``L - 1`` partial outputs at each
    end, which involve only the first and the last ``L - 1`` samples:

        E_valid = E_full - |conv(y[:L-1], h)[:L-1]|^2 - |conv(y[n-L+1:], h)[L-1:]|^2,

    an O(L^2) (or O(L log L)) correction.  With it, :meth:`kappa_p` equals the time-domain
    kappa_P up to rounding (the FFT's, relative ~1e-13), not only asymptotically.  Without it
    (:meth:`kappa_p_periodogram`, the plain ratio ``int |H|^2 S / int S`` of one spectral
    estimate) the two differ by the edge terms: relative ``O((L - 1) / n)`` times the peak to
    mean power of the record at its ends (a record starting or ending in a burst differs
    most).  A tapered periodogram (the Tukey window of :func:`noise_floor`) would not
    converge to kappa_P at all on a non-stationary record (a chirp): it weights the samples
    unequally, kappa_P does not.

    The risk measures (:func:`derivative_risk`, :func:`derivative_rmse_interval`) are already
    spectral; here their periodograms (the mean-removed record, Tukey tapers 25 % and 10 %),
    noise floors and signal bins are computed once, and a filter's response on the
    periodogram's grid is one real FFT of its taps zero-padded to ``n`` (exactly the
    response at the bins ``2 pi k / (n ts)``).

    Parameters
    ----------
    y : array_like, 1-d
        The record as the tuner uses it (finite, not constant; centred or not: kappa_P is
        taken on ``y`` as given, the risk on ``y`` minus its mean, as the functions do).
    ts : float
        Sampling period in seconds.
    risk_center : bool
        Remove the mean before the risk's periodograms (``center`` of
        :func:`derivative_risk`; default True, as there).

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> s = od.examples.two_sines(duration=8.0)            # 40,000 samples
    >>> f = od.Jacobi(alpha=3, beta=3, N=1, T=60 * s.ts).discretize(s.ts, order=0)
    >>> spec = SignalSpectrum(s.y, s.ts)
    >>> bool(abs(spec.kappa_p(f) / kappa_p(f, s.y) - 1) < 1e-10)
    True
    >>> bool(abs(spec.kappa_p_periodogram(f) / kappa_p(f, s.y) - 1) < 60 / 40_000)
    True
    """

    def __init__(self, y, ts: float, *, risk_center: bool = True):
        self.ts = check_positive("ts", ts)
        self.risk_center = bool(risk_center)
        self.y = check_signal(y, False)
        self.n = self.y.size
        self.cumulative = np.concatenate([[0.0], np.cumsum(self.y * self.y)])
        self._r = None
        self._power_cdf = None
        self._spectra: dict = {}
        self._omega = None
        self._last_response = None
        self._weight_cache: dict = {}
        self._lag_cache: dict = {}

    # -- kappa_P ------------------------------------------------------------------------------
    def autocorrelation(self) -> np.ndarray:
        """The linear autocorrelation ``r[l] = sum_t y[t] y[t + l]``, ``l = 0 .. n - 1`` (one
        FFT of the record zero-padded to at least ``2n - 1`` points, computed once).

        Examples
        --------
        >>> import numpy as np
        >>> y = np.array([1.0, 2.0, 3.0])
        >>> np.round(SignalSpectrum(y, 1.0).autocorrelation(), 12)
        array([14.,  8.,  3.])
        """
        if self._r is None:
            from scipy.fft import next_fast_len

            m = next_fast_len(2 * self.n - 1, real=True)
            Y = np.fft.rfft(self.y, m)
            self._r = np.fft.irfft(Y.real ** 2 + Y.imag ** 2, m)[:self.n]
        return self._r

    def filtered_energy(self, taps) -> float:
        """``sum(np.convolve(y, taps, "valid") ** 2)`` from the autocorrelation and the
        ``2 (L - 1)`` edge outputs (see the class description): O(L^2), or O(L log L) for
        long windows, whatever the record's length.

        Examples
        --------
        >>> import numpy as np
        >>> y = np.random.default_rng(0).standard_normal(1000)
        >>> h = np.array([0.5, 0.3, 0.2])
        >>> spec = SignalSpectrum(y, 1.0)
        >>> bool(np.isclose(spec.filtered_energy(h), np.sum(np.convolve(y, h, "valid") ** 2),
        ...                 rtol=1e-12))
        True
        """
        h = np.asarray(taps, dtype=float).ravel()
        L, n, y = h.size, self.n, self.y
        if not 0 < L <= n:
            raise ValueError(f"the filter has {L} taps; the record has {n} samples (it needs "
                             "at least one valid output)")
        r = self.autocorrelation()[:L]
        rh = _fast_conv(h, h[::-1])[L - 1:]  # rh[l] = sum_j h[j] h[j + l]
        full = float(rh[0] * r[0] + 2.0 * np.dot(rh[1:], r[1:]))
        if L == 1:
            return full
        head = _fast_conv(y[:L - 1], h)[:L - 1]
        tail = _fast_conv(y[n - L + 1:], h)[L - 1:]
        return full - float(np.dot(head, head)) - float(np.dot(tail, tail))

    def kappa_p(self, filt) -> float:
        """kappa_P (3.29) of the order-0 FIR filter ``filt`` on the record: equal to
        :func:`kappa_p` up to rounding, at a cost independent of the record's length.

        Examples
        --------
        >>> import orthodiff as od
        >>> s = od.examples.two_sines()
        >>> f = od.Jacobi(alpha=3, beta=3, N=1, T=60 * s.ts).discretize(s.ts, order=0)
        >>> round(SignalSpectrum(s.y, s.ts).kappa_p(f), 4)
        0.9907
        """
        taps = _order0_taps(filt)
        L = taps.size
        if self.n < L + 1:
            raise ValueError(f"y has {self.n} samples, fewer than the filter window of {L} + 1")
        den = aligned_power(self.cumulative, self.n, L, float(filt.delay) / float(filt.ts))
        return float(self.filtered_energy(taps) / (self.n - L + 1) / den)

    def kappa_p_periodogram(self, filt) -> float:
        """The plain spectral estimate ``int |H|^2 S dw / int S dw`` of kappa_P from the
        (untapered) periodogram ``S`` of the whole record: no edge terms, no alignment.  It
        converges to :func:`kappa_p` as the record grows, with a relative difference of
        order ``(L - 1) / n`` (see the class description).

        Examples
        --------
        >>> import orthodiff as od
        >>> s = od.examples.two_sines(duration=40.0)
        >>> f = od.Jacobi(alpha=3, beta=3, N=1, T=60 * s.ts).discretize(s.ts, order=0)
        >>> bool(abs(SignalSpectrum(s.y, s.ts).kappa_p_periodogram(f) / kappa_p(f, s.y) - 1)
        ...      < 1e-3)
        True
        """
        h = _order0_taps(filt)
        L = h.size
        r = self.autocorrelation()[:L]
        rh = _fast_conv(h, h[::-1])[L - 1:]
        return float((rh[0] * r[0] + 2.0 * np.dot(rh[1:], r[1:])) / r[0])

    def power_cutoff(self, kappa: float) -> float:
        """:func:`power_cutoff` of the record (its cumulative spectrum computed once).

        Examples
        --------
        >>> import numpy as np
        >>> t = np.arange(1000) * 1e-3
        >>> y = 5 * np.sin(2 * np.pi * 10 * t) + np.sin(2 * np.pi * 80 * t)
        >>> SignalSpectrum(y, 1e-3).power_cutoff(0.95) == power_cutoff(y, 1e-3, 0.95)
        True
        """
        n = self.n
        if self._power_cdf is None:
            Y = np.abs(np.fft.rfft(self.y)) ** 2
            if n % 2 == 0:
                Y[1:-1] *= 2
            else:
                Y[1:] *= 2
            self._power_cdf = np.cumsum(Y) / np.sum(Y)
        cum = self._power_cdf
        k = int(np.searchsorted(cum, kappa))
        k = min(max(k, 1), cum.size - 1)
        return 2 * math.pi * k / (n * self.ts)

    # -- the risk ------------------------------------------------------------------------------
    def periodogram(self, taper: float = 0.25):
        """``(P, s2, wt, w)`` of the mean-removed record with a Tukey taper of fraction
        ``taper``: the periodogram divided by ``sum(w^2)``, its white-noise level per bin, the
        one-sided weights and the window (as :func:`derivative_risk` computes them), cached.

        Examples
        --------
        >>> import numpy as np
        >>> y = np.random.default_rng(0).standard_normal(4096)
        >>> P, s2, wt, w = SignalSpectrum(y, 1.0).periodogram()
        >>> P.size, bool(abs(s2 - 1) < 0.1)
        (2049, True)
        """
        key = float(taper)
        if key not in self._spectra:
            n, P, s2, wt, w = _spectrum(self.y, self.risk_center, "the risk", key,
                                        with_window=True)
            self._spectra[key] = (P, s2, wt, w, signal_bins(P, s2))
        return self._spectra[key][:4]

    def _bins(self, taper):
        self.periodogram(taper)
        return self._spectra[float(taper)][4]

    @property
    def omega(self) -> np.ndarray:
        """The periodogram's frequencies ``2 pi k / (n ts)`` in rad/s.

        Examples
        --------
        >>> import numpy as np
        >>> SignalSpectrum(np.arange(8.0), 0.5).omega[:3] / np.pi
        array([0. , 0.5, 1. ])
        """
        if self._omega is None:
            self._omega = 2 * math.pi * np.fft.rfftfreq(self.n, self.ts)
        return self._omega

    def response(self, filt) -> np.ndarray:
        """The filter's response on the periodogram's grid: one real FFT of the taps
        zero-padded to ``n`` (a state-variable filter: its highest order; a filter without
        taps: its ``frequency_response``).

        Examples
        --------
        >>> import numpy as np, orthodiff as od
        >>> s = od.examples.two_sines()
        >>> f = od.Jacobi(alpha=2, beta=2, N=1, T=10 * s.ts).discretize(s.ts, order=1)
        >>> spec = SignalSpectrum(s.y, s.ts)
        >>> bool(np.allclose(spec.response(f), f.frequency_response(spec.omega)))
        True
        """
        last = self._last_response
        if last is not None and last[0] is filt:  # risk and interval of one filter: one FFT
            return last[1]
        taps = getattr(filt, "taps", None)
        if taps is not None and np.ndim(taps) == 1 and taps.size <= self.n:
            H = np.fft.rfft(np.asarray(taps, dtype=float), self.n)
        else:
            H = np.asarray(filt.frequency_response(self.omega))
            H = H[-1] if H.ndim == 2 else H
        self._last_response = (filt, H)
        return H

    def _weights(self, taper, order):
        """``(a, b, k, sig, P, s2, wt, w)`` of a taper: ``a = wt P / n`` and
        ``b = wt (P - s2) / n`` per bin, ``k = sum_sig b w^(2 order)`` (cached)."""
        key = (float(taper), int(order))
        if key not in self._weight_cache:
            P, s2, wt, w = self.periodogram(taper)
            sig = self._bins(taper)
            a = wt * P / self.n
            b = wt * (P - s2) / self.n
            k = float(np.dot(np.where(sig, b, 0.0), self.omega ** (2 * int(order))))
            self._weight_cache[key] = (a, b, k, sig, P, s2, wt, w)
        return self._weight_cache[key]

    def _cross(self, filt, H):
        """``(|H|^2, Re(H conj D), |D|^2)`` on the grid, ``D = (i w)^n exp(-i w delay)`` the
        ideal delayed derivative (cos and sin instead of a complex power and exponential)."""
        order = int(getattr(filt, "order", 0))
        om = self.omega
        He = H * self._phase(float(filt.delay))
        X, Y = He.real, He.imag  # H e^{i w delay}
        # Re(H conj(D)) = w^n Re((-i)^n H e^{i w delay})
        q = order % 4
        re = X if q == 0 else Y if q == 1 else -X if q == 2 else -Y
        wn = om ** order if order else None
        if wn is not None:
            re = re * wn
        H2 = H.real ** 2 + H.imag ** 2
        D2 = wn * wn if wn is not None else np.ones_like(om)
        return H2, re, D2

    def _phase(self, delay: float) -> np.ndarray:
        """``exp(i w_k delay)`` on the grid, as the outer product of a coarse and a fine
        exponential (two short ``exp`` instead of one over every bin; the product of two
        unit numbers keeps the rounding of one)."""
        K = self.omega.size
        B = 1024
        dphi = 2 * math.pi * delay / (self.n * self.ts)  # the phase step per bin
        nb = -(-K // B)
        coarse = np.exp(1j * dphi * B * np.arange(nb))
        fine = np.exp(1j * dphi * np.arange(B))
        return np.multiply.outer(coarse, fine).ravel()[:K]

    def risk_terms(self, filt, H=None) -> tuple[float, float]:
        """``(R, the noise part s2 mean|H|^2)`` of :func:`derivative_risk` of ``filt`` on the
        record (equal to it up to rounding).

        Examples
        --------
        >>> import math, orthodiff as od
        >>> s = od.examples.two_sines()
        >>> f = od.Jacobi(alpha=3, beta=3, N=1, T=40 * s.ts).discretize(s.ts, order=1)
        >>> R, noise = SignalSpectrum(s.y, s.ts).risk_terms(f)
        >>> math.isclose(R, derivative_risk(f, s.y), rel_tol=1e-9)
        True
        """
        order = int(getattr(filt, "order", 0))
        a, b, _, _, _, s2, wt, _ = self._weights(0.25, order)
        taps = getattr(filt, "taps", None)
        if H is None and taps is not None and np.ndim(taps) == 1 and use_spectrum(self.n,
                                                                                 taps.size):
            # long records: the same sums in the lag domain, O(window) per filter
            key = ("risk", order)
            if key not in self._lag_cache:
                m = self.n // SPECTRAL_MIN_WINDOWS
                self._lag_cache[key] = (LagTables(a, self.n, self.ts, 0, m),
                                        LagTables(b, self.n, self.ts, order, m))
            la, lb = self._lag_cache[key]
            h = np.asarray(taps, dtype=float)
            x = lb.cross(h, float(filt.delay))
            if x is not None:
                # sum_k wt |H_k|^2 / n = sum(h^2) (Parseval on the n-point grid)
                return la.power(h) - 2.0 * x, float(s2 * np.dot(h, h))
        H = self.response(filt) if H is None else H
        H2, re, _ = self._cross(filt, H)
        # (|H - D|^2 - |D|^2) (P - s2) + s2 |H|^2 = |H|^2 P - 2 Re(H conj D) (P - s2)
        R = float(np.dot(a, H2)) - 2.0 * float(np.dot(b, re))
        return R, float(s2 * np.dot(wt, H2) / self.n)

    def _mean_square(self, filt, taper, H, with_std=True):
        order = int(getattr(filt, "order", 0))
        a, b, k, sig, P, s2, wt, w = self._weights(taper, order)
        n = self.n
        H2, re, D2 = self._cross(filt, H)
        noise = float(s2 * np.dot(wt, H2) / n)
        # signal bins: |H - D|^2 (P - s2); noise bins: (|H - D|^2 - |D|^2) (P - s2)
        M = float(np.dot(b, H2)) - 2.0 * float(np.dot(b, re)) + k + noise
        if not with_std:
            return M, noise, math.nan
        c = wt * (H2 - 2.0 * re + np.where(sig, D2, 0.0)) / n
        g = float(n * np.sum(w ** 4) / np.sum(w * w) ** 2)
        S = np.maximum(P - s2, 0.0)
        std = math.sqrt(max(g * float(np.dot(c * c, s2 * (2.0 * S + s2))), 0.0))
        return M, noise, std

    def rmse_interval(self, filt, z: float = 2.0) -> RMSEEstimate:
        """:func:`derivative_rmse_interval` of ``filt`` on the record (equal to it up to
        rounding; the filter's response computed once for both tapers).

        Examples
        --------
        >>> import math, orthodiff as od
        >>> s = od.examples.two_sines()
        >>> f = od.Jacobi(alpha=3, beta=3, N=1, T=40 * s.ts).discretize(s.ts, order=1)
        >>> e = SignalSpectrum(s.y, s.ts).rmse_interval(f)
        >>> math.isclose(e.rmse, derivative_rmse(f, s.y), rel_tol=1e-9)
        True
        """
        z = check_positive("z", z)
        H = self.response(filt)
        M, noise, std = self._mean_square(filt, 0.25, H)
        M10, _, _ = self._mean_square(filt, 0.1, H, with_std=False)
        return _interval(M, noise, std, M10, z)


def _order0_taps(filt) -> np.ndarray:
    if getattr(filt, "order", 0) != 0:
        raise ValueError(f"kappa_P (3.29) compares the smoothed signal (order 0) with the signal; "
                         f"got a filter of order={filt.order}")
    taps = getattr(filt, "taps", None)
    if taps is None:
        raise ValueError("SignalSpectrum.kappa_p needs an FIR filter (taps); use kappa_p for "
                         "an IIR filter")
    return np.asarray(taps, dtype=float)


class LagTables:
    """``sum_k c_k |H_k|^2`` and ``sum_k c_k Re(H_k conj D_k)`` of many FIR filters against
    fixed weights ``c_k`` on the real-FFT grid of an ``n``-sample record, each in O(L) (plus
    an ``O(L^2)`` autocorrelation of the taps) instead of one FFT of length ``n``.

    ``H_k = sum_j h_j e^{-i w_k j ts}`` (the taps' response at ``w_k = 2 pi k / (n ts)``) and
    ``D_k = (i w_k)^order e^{-i w_k delay}`` (the ideal delayed derivative).  Then exactly

        sum_k c_k |H_k|^2 = sum_{|l| < L} r_h[l] C[l],    C[l] = sum_k c_k cos(w_k l ts),
        sum_k c_k Re(H_k conj D_k) = sum_j h_j V(j ts - delay),
        V(tau) = Re sum_k c_k (-i w_k)^order e^{-i w_k tau},

    ``r_h`` the autocorrelation of the taps.  ``C`` is one inverse FFT; ``V``, a band-limited
    function needed at lags shifted by the filter's (non-integer) delay, is tabulated on a
    grid ``q = 4`` times finer than ``ts`` (``q`` inverse FFTs) and interpolated by Lagrange
    on the 40 nearest points: its frequencies reach a quarter of that grid's Nyquist
    frequency, where the interpolation error (about ``(pi/4)^40 / 2^40 sqrt(40 pi)``, 1e-15)
    is below the rounding of the FFTs.  Tables cover windows up to ``max_lag`` samples and
    delays within ``[-max_lag, max_lag]`` samples (:meth:`cross` returns None outside).

    Parameters
    ----------
    c : ndarray
        Weights on the ``n // 2 + 1`` bins (one-sided: count the inner bins twice yourself).
    n : int
        Record length.
    ts : float
        Sampling period.
    order : int
        The derivative order of ``D``.
    max_lag : int
        Largest window (samples) served.

    Examples
    --------
    >>> import numpy as np
    >>> n, ts = 4096, 1e-3
    >>> c = np.random.default_rng(0).exponential(1.0, n // 2 + 1)
    >>> lt = LagTables(c, n, ts, order=1, max_lag=64)
    >>> h = np.random.default_rng(1).standard_normal(40)
    >>> w = 2 * np.pi * np.fft.rfftfreq(n, ts)
    >>> H = np.fft.rfft(h, n)
    >>> D = 1j * w * np.exp(-1j * w * 17.3 * ts)
    >>> bool(np.isclose(lt.power(h), np.dot(c, np.abs(H) ** 2), rtol=1e-12))
    True
    >>> bool(np.isclose(lt.cross(h, 17.3 * ts), np.dot(c, (H * np.conj(D)).real), rtol=1e-10))
    True
    """

    Q = 4
    STENCIL = 40

    def __init__(self, c, n: int, ts: float, order: int, max_lag: int):
        c = np.asarray(c, dtype=float)
        self.n, self.ts, self.order = int(n), float(ts), int(order)
        K = self.n // 2 + 1
        if c.size != K:
            raise ValueError(f"c has {c.size} weights; an {n}-point real FFT has {K} bins")
        inner = np.full(K, 0.5)
        inner[0] = 1.0
        if self.n % 2 == 0:
            inner[-1] = 1.0
        self.max_lag = int(min(max_lag, self.n - 1))
        self._C = self.n * np.fft.irfft(c * inner, self.n)[:self.max_lag]
        # V on the fine grid u = q m' + r (lag u ts / q), |m'| <= M
        q, S = self.Q, self.STENCIL
        M = 2 * self.max_lag + S
        # V is n-periodic in the lag (samples): where the lags needed reach half the period,
        # the whole period is kept and indexed modulo n q
        self._periodic = 2 * M + 1 >= self.n
        if self._periodic:
            M = (self.n - 1) // 2
        self._M = M
        k = np.arange(K, dtype=float)
        om = 2 * math.pi * k / (self.n * self.ts)
        # conj((-i w)^order) c inner = i^order w^order c inner
        x0 = (1j ** self.order) * (c * inner * (om ** self.order if self.order else 1.0))
        rows = self.n if self._periodic else 2 * M + 1
        F = np.empty((rows, q))
        # m' = -M .. M (or, periodic, every m' in [-M, n - M))
        idx = np.r_[np.arange(self.n - M, self.n), np.arange(0, rows - M)]
        # the phase exp(+2 pi i k r / (n q)) of the sub-grid r (conjugated), r = 0 .. q - 1
        step = np.exp(2j * math.pi * (k % (self.n * q)) / (self.n * q))
        x = x0
        for r in range(q):
            if r:
                x = x * step
            F[:, r] = (self.n * np.fft.irfft(x, self.n))[idx]
        self._F = F.ravel()  # index q (m' + M) + r
        s = np.arange(-S // 2 + 1, S // 2 + 1)
        self._nodes = s.astype(float)
        # barycentric weights of equispaced nodes: (-1)^i binom(S - 1, i)
        from scipy.special import comb

        i = np.arange(S)
        self._lam = (-1.0) ** i * comb(S - 1, i)

    def power(self, taps) -> float:
        """``sum_k c_k |H_k|^2`` of the taps.

        Examples
        --------
        >>> import numpy as np
        >>> lt = LagTables(np.ones(5), 8, 1.0, order=0, max_lag=4)   # c = 1 on every bin
        >>> h = np.array([1.0, 2.0])
        >>> H = np.fft.rfft(h, 8)
        >>> bool(np.isclose(lt.power(h), np.sum(np.abs(H) ** 2)))
        True
        """
        h = np.asarray(taps, dtype=float).ravel()
        L = h.size
        if L > self.max_lag:
            raise ValueError(f"{L} taps exceed the tables' max_lag={self.max_lag}")
        rh = _fast_conv(h, h[::-1])[L - 1:]
        C = self._C[:L]
        return float(rh[0] * C[0] + 2.0 * np.dot(rh[1:], C[1:]))

    def cross(self, taps, delay: float):
        """``sum_k c_k Re(H_k conj D_k)`` of the taps with the ideal derivative delayed by
        ``delay`` seconds (None if the lags fall outside the tables).

        Examples
        --------
        >>> import numpy as np
        >>> n = 256
        >>> lt = LagTables(np.ones(n // 2 + 1), n, 1.0, order=0, max_lag=8)
        >>> h = np.array([0.25, 0.5, 0.25])
        >>> H = np.fft.rfft(h, n)
        >>> D = np.exp(-1j * 2 * np.pi * np.fft.rfftfreq(n) * 1.5)    # order 0, delay 1.5
        >>> bool(np.isclose(lt.cross(h, 1.5), np.sum((H * np.conj(D)).real)))
        True
        """
        h = np.asarray(taps, dtype=float).ravel()
        L = h.size
        q, M = self.Q, self._M
        u0 = -q * float(delay) / self.ts  # the fine position of tap 0
        if not math.isfinite(u0):
            return None
        base = math.floor(u0)
        frac = u0 - base
        if frac >= 1.0:  # u0 a hair below an integer
            base, frac = base + 1, 0.0
        lo = base + int(self._nodes[0])
        hi = q * (L - 1) + base + int(self._nodes[-1])
        if L > self.max_lag or (not self._periodic
                                and (lo < -q * M or hi > q * M + q - 1)):
            return None
        diff = frac - self._nodes
        near = np.abs(diff) < 1e-13  # on a node (to 1e-13 of the fine step: the error of
        if np.any(near):             # taking the node, 1e-13 |V'|, is below the rounding)
            w = near.astype(float)
        else:
            t = self._lam / diff
            w = t / t.sum()
        idx = (q * np.arange(L) + base + q * M)[:, None] + self._nodes.astype(int)[None, :]
        if self._periodic:
            idx %= self._F.size
        return float(h @ (self._F[idx] @ w))
