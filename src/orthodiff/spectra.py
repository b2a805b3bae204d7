"""Family-agnostic analysis of continuous differentiators: responses, group delay, slopes,
step responses, low-pass approximations (thesis 3.1) and spectral zeros (3.1.3).

Every function dispatches through the design's own methods (each family owns its spectra:
``frequency_response``, ``group_delay``, ``step_response``, ``stopband_exponent``,
``asymptote_coefficient``; the Jacobi transform lives in
:mod:`orthodiff.families.jacobi_fourier`), so this module holds no family's numerics: it only
checks that ``d`` is a Jacobi, Laguerre or Hermite design (by its ``family``) and refuses the
Jacobi-only analyses (envelopes, spectral zeros) for the other families.

Examples
--------
>>> import orthodiff as od
>>> d = od.Jacobi(alpha=2, beta=3, N=0, T=1.0)
>>> w = [0.5 * d.cutoff, 10 * d.cutoff]
>>> [round(float(v), 6) for v in od.spectra.lowpass_approximation(d, w)]
[1.0, 0.001]
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ._validation import as_float_array, check_order
from .families import jacobi_fourier as _jf

if TYPE_CHECKING:  # pragma: no cover
    from .families.base import Differentiator
    from .families.jacobi import Jacobi

__all__ = [
    "frequency_response",
    "amplitude",
    "phase",
    "group_delay",
    "step_response",
    "lowpass_approximation",
    "asymptote",
    "envelopes",
    "stopband_slope",
    "local_slope",
    "attenuation",
    "spectral_zeros",
    "bessel_zeros",
    "window_for_spectral_zero",
]

# ---------------------------------------------------------------------------- helpers


def _family(d) -> str:
    fam = getattr(d, "family", None)
    if fam not in ("jacobi", "laguerre", "hermite"):
        raise ValueError(f"d={d!r} must be a Jacobi, Laguerre or Hermite differentiator")
    return fam


def _freqs(w) -> np.ndarray:
    w = as_float_array("w", w)
    if not np.all(np.isfinite(w)):
        raise ValueError("w must contain finite frequencies only (rad/s)")
    return w


def frequency_response(d: Differentiator, w, n: int = 0) -> np.ndarray:
    """``(i w)^n G(w)`` of a continuous differentiator (same as ``d.frequency_response``).

    Parameters
    ----------
    d : Differentiator
        A continuous :class:`~orthodiff.Jacobi`, :class:`~orthodiff.Laguerre` or
        :class:`~orthodiff.Hermite` design.
    w : array_like of float
        Angular frequencies in rad/s (finite).
    n : int
        Derivative order (>= 0).

    Returns
    -------
    numpy.ndarray of complex
        The response, the shape of ``w``; ``G(0) = 1``.

    Raises
    ------
    ValueError
        If ``d`` is not a Jacobi, Laguerre or Hermite design, or an argument breaks its rule.

    Examples
    --------
    >>> import orthodiff as od
    >>> d = od.Jacobi(alpha=3, beta=3, N=1, T=0.01)
    >>> float(abs(frequency_response(d, [0.0])[0]))
    1.0
    """
    _family(d)
    return d.frequency_response(w, n)


def amplitude(d: Differentiator, w, n: int = 0, db: bool = False) -> np.ndarray:
    """``|(i w)^n G(w)|``, optionally in dB (``d.amplitude(w, n, db)``).

    Parameters
    ----------
    d : Differentiator
        A continuous :class:`~orthodiff.Jacobi`, :class:`~orthodiff.Laguerre` or
        :class:`~orthodiff.Hermite` design.
    w : array_like of float
        Angular frequencies in rad/s (finite).
    n : int
        Derivative order (>= 0).
    db : bool
        Return ``20 log10`` of the amplitude.

    Returns
    -------
    numpy.ndarray
        The amplitude, the shape of ``w``.

    Examples
    --------
    >>> import orthodiff as od
    >>> d = od.Laguerre(alpha=1, N=0, T=1e-3)  # |G(w)| = 1 / (1 + (w T)^2)
    >>> round(float(amplitude(d, [1e3])[0]), 12), round(float(amplitude(d, [1e3], db=True)[0]), 4)
    (0.5, -6.0206)
    """
    _family(d)
    return d.amplitude(w, n, db)


def phase(d: Differentiator, w, n: int = 0, unwrap: bool = True) -> np.ndarray:
    """Phase of ``(i w)^n G(w)`` in radians (``d.phase(w, n, unwrap)``).

    Parameters
    ----------
    d : Differentiator
        A continuous :class:`~orthodiff.Jacobi`, :class:`~orthodiff.Laguerre` or
        :class:`~orthodiff.Hermite` design.
    w : array_like of float
        Angular frequencies in rad/s (finite).
    n : int
        Derivative order (>= 0).
    unwrap : bool
        Unwrap along the last axis of ``w`` (sample densely: steps well below
        ``pi / group delay``).

    Returns
    -------
    numpy.ndarray
        Phase in radians, the shape of ``w``.

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> d = od.Jacobi(alpha=2, beta=2, N=0, T=1.0)
    >>> float(np.round(phase(d, [0.0, 0.1])[1], 6))  # -w T / 2 for a symmetric kernel
    -0.05
    """
    _family(d)
    return d.phase(w, n, unwrap)


def group_delay(d: Differentiator, w) -> np.ndarray:
    """Group delay ``-d arg G / d w`` in seconds (``d.group_delay(w)``; the factor
    ``(i w)^n`` adds none); ``group_delay(d, 0)`` is the kernel's first moment.

    Parameters
    ----------
    d : Differentiator
        A continuous :class:`~orthodiff.Jacobi`, :class:`~orthodiff.Laguerre` or
        :class:`~orthodiff.Hermite` design.
    w : array_like of float
        Angular frequencies in rad/s (finite).

    Returns
    -------
    numpy.ndarray
        Group delay in seconds, the shape of ``w``.

    Examples
    --------
    >>> import orthodiff as od
    >>> d = od.Laguerre(alpha=3, N=1, T=1e-3)
    >>> bool(abs(group_delay(d, [0.0])[0] - d.delay) < 1e-15)
    True
    """
    _family(d)
    return d.group_delay(w)


def local_slope(d: Differentiator, w, n: int = 0) -> np.ndarray:
    """Slope of the amplitude spectrum of ``(i w)^n G`` in dB per decade at ``w``
    (``d.local_slope(w, n)``, closed form).

    Parameters
    ----------
    d : Differentiator
        A continuous :class:`~orthodiff.Jacobi`, :class:`~orthodiff.Laguerre` or
        :class:`~orthodiff.Hermite` design.
    w : array_like of float
        Angular frequencies in rad/s (finite).
    n : int
        Derivative order (>= 0).

    Returns
    -------
    numpy.ndarray
        Slope in dB/decade, the shape of ``w``.

    Examples
    --------
    >>> import orthodiff as od
    >>> d = od.Laguerre(alpha=3, N=0, T=1.0)
    >>> round(float(local_slope(d, [1e6])[0]), 3)
    -80.0
    """
    _family(d)
    return d.local_slope(w, n)


def stopband_slope(d: Differentiator, n: int = 0) -> float:
    """Asymptotic stop-band slope of ``|(i w)^n G|`` in dB per decade,
    ``-20 (d.stopband_exponent - n)``:
    ``-20 (1 + min(alpha, beta) - n)`` for Jacobi (3.3), ``-20 (1 + alpha - n)`` for
    Laguerre (3.2); ``-inf`` for Hermite (Gaussian decay).

    Parameters
    ----------
    d : Differentiator
        A continuous :class:`~orthodiff.Jacobi`, :class:`~orthodiff.Laguerre` or
        :class:`~orthodiff.Hermite` design.
    n : int
        Derivative order (>= 0).

    Returns
    -------
    float
        Slope in dB/decade.

    Examples
    --------
    >>> import orthodiff as od
    >>> stopband_slope(od.Jacobi(alpha=3, beta=5, N=1, T=1.0), n=1)
    -60.0
    >>> stopband_slope(od.Hermite(N=0, T=1.0, mu=10.0))
    -inf
    """
    n = check_order(n)
    _family(d)
    return -20.0 * (d.stopband_exponent - n)


def _asymptote_parts(d: Differentiator) -> tuple[float, float]:
    """(q, mu) with |G| ~ q / (w T)^mu for large w."""
    _family(d)
    return d.asymptote_coefficient(), d.stopband_exponent


def asymptote(d: Differentiator, w, n: int = 0) -> np.ndarray:
    """High-frequency asymptote of ``|(i w)^n G(w)|``: ``w^n (w_c / w)^mu``.

    Jacobi (3.3) with ``mu = 1 + min(alpha, beta)`` (the amplitude ``q / (w T)^mu`` of the
    dominant window end, derived from the end-point behaviour of the kernel); Laguerre (3.1a)
    with ``mu = alpha + 1``.  For ``alpha = beta`` the larger of the two end-point amplitudes is
    used (the spectrum oscillates between the envelopes of :func:`envelopes`).

    Parameters
    ----------
    d : Jacobi or Laguerre
        The continuous design (Hermite has no power-law asymptote).
    w : array_like of float
        Angular frequencies in rad/s (finite).
    n : int
        Derivative order (>= 0).

    Returns
    -------
    numpy.ndarray
        The asymptote, the shape of ``w``; at ``w = 0`` its limit (``inf`` for ``n < mu``,
        ``q / T^mu`` for ``n = mu``).

    Raises
    ------
    ValueError
        For a Hermite design.

    Examples
    --------
    >>> import orthodiff as od
    >>> d = od.Laguerre(alpha=2, N=0, T=1.0)
    >>> float(asymptote(d, [d.cutoff])[0])
    1.0
    >>> round(float(asymptote(d, [10.0])[0]), 12)  # (w_c / w)^3 with w_c = 1 rad/s
    0.001
    """
    n = check_order(n)
    w = np.abs(_freqs(w))
    q, mu = _asymptote_parts(d)
    with np.errstate(divide="ignore"):  # w = 0: the limit, inf for n < mu (not 0 / 0)
        return q * w ** (n - mu) / d.T**mu


def lowpass_approximation(d: Differentiator, w, n: int = 0) -> np.ndarray:
    """Piecewise low-pass approximation of ``|(i w)^n G(w)|``: ``w^n`` times 1 in the pass
    band ``|w| <= w_c`` and ``(w_c / |w|)^mu`` above; (3.2) for Laguerre, (3.7) for Jacobi.

    Parameters
    ----------
    d : Jacobi or Laguerre
        The continuous design (a ValueError for Hermite, which has no power-law asymptote).
    w : array_like of float
        Angular frequencies in rad/s (finite).
    n : int
        Derivative order (>= 0).

    Returns
    -------
    numpy.ndarray
        The approximation, the shape of ``w``.

    Examples
    --------
    >>> import orthodiff as od
    >>> d = od.Jacobi(alpha=2, beta=3, N=0, T=1.0)
    >>> [round(float(v), 6) for v in lowpass_approximation(d, [0.5 * d.cutoff, 10 * d.cutoff])]
    [1.0, 0.001]
    """
    n = check_order(n)
    w = np.abs(_freqs(w))
    q, mu = _asymptote_parts(d)
    wc = d.cutoff
    with np.errstate(divide="ignore"):
        return w**n * np.where(w <= wc, 1.0, (wc / np.where(w > 0, w, 1.0)) ** mu)


def envelopes(d: Jacobi, w, n: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper envelopes (3.4) of ``|(i w)^n G(w)|`` of a Jacobi differentiator
    (``d.envelopes(w, n)``).

    Parameters
    ----------
    d : Jacobi
        The continuous design.
    w : array_like of float
        Angular frequencies in rad/s (finite).
    n : int
        Derivative order (>= 0).

    Returns
    -------
    lower, upper : numpy.ndarray
        The envelopes, the shape of ``w``.

    Raises
    ------
    ValueError
        If ``d`` is not a Jacobi design.

    Examples
    --------
    >>> import orthodiff as od
    >>> d = od.Jacobi(alpha=2, beta=2, N=0, T=1.0)
    >>> lo, up = envelopes(d, [1e3])
    >>> bool(lo[0] <= abs(d.frequency_response([1e3])[0]) <= up[0])
    True
    """
    _family(d)
    if not hasattr(d, "envelopes"):
        raise ValueError(f"envelopes (3.4) are defined for Jacobi differentiators, not {d!r}")
    return d.envelopes(w, n)


def attenuation(d: Differentiator, w, n: int = 0, db: bool = False, reference=None):
    """Relative attenuation ``w^n |G(w)| / (w_c^n |G(w_c)|)`` (left side of (3.30c);
    ``d.attenuation(w, n, db, reference)``).

    Parameters
    ----------
    d : Differentiator
        A continuous :class:`~orthodiff.Jacobi`, :class:`~orthodiff.Laguerre` or
        :class:`~orthodiff.Hermite` design.
    w : float or array_like of float
        Angular frequencies in rad/s; with ``pi / ts`` the aliasing measure (3.30c).
    n : int
        Derivative order (>= 0).
    db : bool
        Return ``20 log10`` of the ratio.
    reference : float, optional
        Reference frequency in rad/s; default the cutoff ``w_c``.

    Returns
    -------
    float or numpy.ndarray
        The ratio (or dB), a scalar for a scalar ``w``.

    Examples
    --------
    >>> import math, orthodiff as od
    >>> d = od.Jacobi.from_cutoff(500.0, alpha=3, beta=3, N=0)
    >>> float(attenuation(d, math.pi / 1e-3, db=True)) < -60
    True
    """
    _family(d)
    return d.attenuation(w, n, db, reference)


def step_response(d: Differentiator, t) -> np.ndarray:
    """Step response ``h(t) = int_0^t g(tau) d tau`` (``d.step_response(t)``).

    Closed forms: Hermite (2.45), Laguerre (2.55), Jacobi via the regularised incomplete beta
    function (thesis section 2.4.3, corrected: the sum runs over ``m >= 1`` and carries a
    factor ``1 / (2 m)``).  ``h = 0`` for ``t < 0`` (and 1 for ``t >= T`` for Jacobi).

    Parameters
    ----------
    d : Differentiator
        A continuous :class:`~orthodiff.Jacobi`, :class:`~orthodiff.Laguerre` or
        :class:`~orthodiff.Hermite` design.
    t : array_like of float
        Times in seconds after the unit step (finite).

    Returns
    -------
    numpy.ndarray
        ``h(t)``, the shape of ``t``.

    Examples
    --------
    >>> import orthodiff as od
    >>> d = od.Jacobi(alpha=2, beta=2, N=0, T=1.0)
    >>> float(step_response(d, [0.5])[0])
    0.5
    >>> d = od.Laguerre(alpha=1, N=0, T=1.0)  # h(t) = 1 - (1 + t) exp(-t)
    >>> round(float(step_response(d, [2.0])[0]), 9)
    0.59399415
    """
    _family(d)
    return d.step_response(t)


def bessel_zeros(nu: float, k: int) -> np.ndarray:
    """The first ``k`` positive zeros of ``J_nu`` (any real ``nu > -1``); see
    :func:`orthodiff.families.jacobi_fourier.bessel_zeros`.

    Parameters
    ----------
    nu : float
        Order, > -1.
    k : int
        Number of zeros, >= 1.

    Returns
    -------
    numpy.ndarray
        The ``k`` smallest positive zeros, ascending.

    Examples
    --------
    >>> [round(float(z), 6) for z in bessel_zeros(0.5, 2)]  # sin(x) / sqrt(x)
    [3.141593, 6.283185]
    """
    return _jf.bessel_zeros(nu, k)


def spectral_zeros(d: Jacobi, k: int = 3) -> np.ndarray:
    """The first ``k`` frequencies (rad/s) where ``|G| = 0`` for a Jacobi design with
    alpha = beta, N = 0 (``d.spectral_zeros(k)``, section 3.1.3).

    Parameters
    ----------
    d : Jacobi
        The design (alpha = beta, N = 0).
    k : int
        Number of zeros, >= 1.

    Returns
    -------
    numpy.ndarray
        ``k`` ascending frequencies in rad/s.

    Raises
    ------
    ValueError
        If ``d`` is not a Jacobi design with alpha = beta and N = 0.

    Examples
    --------
    >>> import orthodiff as od
    >>> d = od.Jacobi(alpha=0, beta=0, N=0, T=1.0)  # sinc: zeros at 2 pi k / T
    >>> [round(float(z), 6) for z in spectral_zeros(d, 2)]
    [6.283185, 12.566371]
    """
    if _family(d) != "jacobi":
        raise ValueError(
            f"{d!r}: spectral zeros exist in closed form for Jacobi differentiators with "
            "alpha = beta and N = 0 only (section 3.1.3)"
        )
    return d.spectral_zeros(k)


def window_for_spectral_zero(w_zero: float, k: int = 2, alpha: float = 5.0) -> float:
    """Window T (s) of the Jacobi differentiator with alpha = beta, N = 0 whose k-th
    spectral zero lies at ``w_zero`` (rad/s): ``T = 2 j_{alpha+1/2, k} / w_zero``
    (``Jacobi.with_spectral_zero(w_zero, k, alpha).T``).

    Parameters
    ----------
    w_zero : float
        Frequency of the zero in rad/s, > 0.
    k : int
        Which zero (1 = the first).
    alpha : float
        ``alpha = beta``, > -1.

    Returns
    -------
    float
        The window T in seconds.

    Examples
    --------
    >>> round(window_for_spectral_zero(946.1, k=2, alpha=5) * 1e3, 2)  # section 4.1.2
    27.41
    """
    from .families.jacobi import Jacobi

    return Jacobi.with_spectral_zero(w_zero, k, alpha).T
