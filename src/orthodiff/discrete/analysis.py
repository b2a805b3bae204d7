"""How much a discrete realisation distorts its continuous parent: the error norm J of (3.12).

    J = int_0^Omega |H_d(w) - (i w)^n G(w)|^2 dw / int_0^Omega |(i w)^n G(w)|^2 dw

Phase alignment.  ``filt.frequency_response`` has its phase referred to the sample instant and
the filter's output at ``t_k`` estimates ``y^(n)(t_k - filt.delay)``; the continuous output at
``t`` estimates ``y^(n)(t - parent.delay)``.  Comparing the two *estimators* means comparing
``e^{i w filt.delay} H(w)`` with ``e^{i w parent.delay} (i w)^n G(w)``, i.e.::

    H_d(w) = exp(-i w (parent.delay - filt.delay)) * filt.frequency_response(w).

For the mid-point rule ``filt.delay = parent.delay - ts / 2``: the taps sample the kernel at
lags ``(k + 1/2) ts`` while ``H`` places tap k at lag ``k ts``, so ``H(w) ~ e^{i w ts/2} (i w)^n
G(w)`` and the factor ``e^{-i w ts / 2}`` removes exactly that half sample.  This is the
thesis' ``G_d(w) = sum_i w_i e^{-i w (i + theta) ts}`` with ``theta = 1/2``.  Without it the
half-sample phase error alone gives ``J ~ (w ts / 2)^2`` averaged over the band, about -20 dB
at Nyquist, which would hide every other effect.

The integrals are evaluated by Gauss-Legendre quadrature in ``w`` with the number of nodes
doubled until J changes by less than ``rtol`` (relative); the start is chosen from the
filter's memory (an L-tap FIR response is a trigonometric polynomial of degree L - 1 in
``w ts``), so one doubling usually confirms convergence.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from .._validation import check_positive

__all__ = ["error_norm", "error_norm_of_responses", "error_spectrum"]


@lru_cache(maxsize=32)
def _leggauss(M: int) -> tuple[np.ndarray, np.ndarray]:
    # scipy switches to an O(M) asymptotic method for large M (numpy's leggauss is an
    # O(M^3) eigenvalue problem: seconds for M ~ 2000)
    from scipy.special import roots_legendre

    x, w = roots_legendre(M)
    x.setflags(write=False)
    w.setflags(write=False)
    return x, w


def _parent(filt):
    parent = getattr(filt, "differentiator", None)
    if parent is None:
        raise ValueError(
            f"{filt!r} has no continuous parent (filt.differentiator is None); the error norm "
            "(3.12) compares a discrete filter with its continuous differentiator"
        )
    return parent


def _discrete_response(filt, w: np.ndarray, shift: float) -> np.ndarray:
    """``exp(-i w shift) filt.frequency_response(w)``.

    For a plain FIR filter the sum is formed with real cos/sin (numpy's complex exp is about
    ten times slower); it equals ``FIRFilter.frequency_response`` term by term.
    """
    from .fir import FIRFilter

    if (
        isinstance(filt, FIRFilter)
        and type(filt).frequency_response is FIRFilter.frequency_response
    ):
        lag = np.arange(filt.window) * filt.ts + shift
        ph = np.multiply.outer(w, lag)
        taps = filt.taps
        out = np.empty(w.shape, dtype=complex)
        out.real = np.cos(ph) @ taps
        out.imag = -(np.sin(ph) @ taps)
        return out
    return np.exp(-1j * w * shift) * np.asarray(filt.frequency_response(w))


def error_spectrum(filt, w) -> tuple[np.ndarray, np.ndarray]:
    """Aligned discrete response ``H_d(w)`` and continuous target ``(i w)^n G(w)`` at ``w``.

    ``H_d(w) = exp(-i w (parent.delay - filt.delay)) filt.frequency_response(w)`` (see the
    module docstring), so ``|H_d - (i w)^n G|`` is the error of the discrete *estimator*,
    free of the half-sample shift of the mid-point rule.

    Parameters
    ----------
    filt : DiscreteFilter
        A realisation whose ``differentiator`` is its continuous parent.
    w : array_like
        Frequencies in rad/s.

    Returns
    -------
    hd, hc : ndarray of complex
        The aligned discrete and the continuous responses, shape of ``w``.

    Raises
    ------
    ValueError
        If ``filt.differentiator`` is None.

    Examples
    --------
    The relative error of a 20-tap first-derivative filter at 10 rad/s and at 1000 rad/s
    (Nyquist is 3142 rad/s):

    >>> import numpy as np, orthodiff as od
    >>> f = od.Jacobi(alpha=3, beta=3, N=0, T=2e-2).discretize(1e-3, order=1)
    >>> hd, hc = error_spectrum(f, [10.0, 1000.0])
    >>> [float(f"{e:.1e}") for e in np.abs(hd - hc) / np.abs(hc)]
    [2e-07, 0.01]
    """
    parent = _parent(filt)
    w = np.asarray(w, dtype=float)
    shift = parent.delay - filt.delay
    hd = _discrete_response(filt, w, shift)
    hc = parent.frequency_response(w, filt.order)
    return hd, hc


def _start_nodes(filt, omega: float) -> int:
    ts = filt.ts
    parent = filt.differentiator
    mem = getattr(filt, "window", None)
    if mem is None:
        mem = getattr(filt, "taps", None)
        mem = None if mem is None else len(mem)
    span = (mem or 0) * ts
    T = getattr(parent, "T", 0.0)
    support = parent.support
    if math.isfinite(support[1]):
        span = max(span, support[1] - max(support[0], 0.0))
    else:
        span = max(span, abs(parent.delay) + 10 * T)
    # oscillation e^{i w span} over [0, omega]: about span * omega / pi half periods
    return int(min(max(32, 0.6 * span * omega + 24), 1 << 16))


def error_norm(
    filt,
    omega: float | None = None,
    db: bool = True,
    *,
    rtol: float = 1e-7,
    max_nodes: int | None = None,
) -> float:
    """Error norm J of (3.12) of a discrete filter against its continuous parent.

    A realisation with its own definition of J (the notch filter against its analog
    prototype, the state-variable filter for its highest order) is handed to its
    ``error_norm(db=, omega=)``; every other one is compared with its parent design here.

    Parameters
    ----------
    filt : DiscreteFilter
        Any realisation with ``frequency_response``, ``delay``, ``ts``, ``order`` and
        ``differentiator`` (the continuous design it realises).
    omega : float, optional
        Upper frequency Omega of the integrals in rad/s; defaults to Nyquist ``pi / ts``.
    db : bool
        Return ``10 log10 J`` (J is a power ratio) instead of J.
    rtol : float
        Relative convergence tolerance of the quadrature on J.
    max_nodes : int, optional
        Cap on the number of Gauss-Legendre nodes (default: 64 times the start, at most
        65536); the value at the cap is returned if ``rtol`` is not reached before.  The tuner
        uses ``rtol=1e-3, max_nodes=1024`` in its search, where singular kernels would make
        the full refinement expensive.

    Returns
    -------
    float
        J, or J in dB.

    Raises
    ------
    ValueError
        If ``filt`` has no continuous parent, ``omega`` is not positive, or the continuous
        response vanishes on ``[0, omega]`` (J undefined).

    Examples
    --------
    >>> import orthodiff as od
    >>> d = od.Jacobi(alpha=35, beta=36, N=0, T=22 * 5e-3)  # Table 5.1, 22 samples
    >>> round(error_norm(d.discretize(5e-3, order=0)), 1)
    -91.2
    >>> f = od.Jacobi(alpha=3, beta=3, N=0, T=2e-2).discretize(1e-3, order=1)
    >>> round(error_norm(f), 1), round(error_norm(f, omega=500.0), 1)   # whole band, 0..500 rad/s
    (-55.7, -79.6)
    """
    from .base import DiscreteFilter

    own = getattr(type(filt), "error_norm", None)
    if isinstance(filt, DiscreteFilter) and own is not DiscreteFilter.error_norm:
        return own(filt, db=db, omega=omega)
    _parent(filt)
    omega = math.pi / filt.ts if omega is None else check_positive("omega", omega)
    J = error_norm_of_responses(
        lambda w: error_spectrum(filt, w), omega, rtol=rtol,
        start_nodes=_start_nodes(filt, omega), max_nodes=max_nodes,
        what=f"the continuous response of {filt.differentiator!r}",
    )
    if db:
        return 10.0 * math.log10(J) if J > 0 else -math.inf
    return J


def error_norm_of_responses(
    responses,
    omega: float,
    *,
    rtol: float = 1e-7,
    start_nodes: int = 32,
    max_nodes: int | None = None,
    what: str = "the continuous response",
):
    """J of (3.12), ``int_0^omega |Hd - Hc|^2 dw / int_0^omega |Hc|^2 dw``, for responses given
    as a function: the one quadrature behind every realisation's ``error_norm``.

    Gauss-Legendre rules on ``[0, omega]`` with the number of nodes doubled from
    ``start_nodes`` until J changes by less than ``rtol`` (relative; J below 1e-20 counts as
    converged) or ``max_nodes`` is reached.

    Parameters
    ----------
    responses : callable
        ``responses(w) -> (hd, hc)``: the aligned discrete and the continuous responses at the
        frequencies ``w`` (rad/s).  Leading axes (one per output) are kept: J is then an
        array, converged in every entry.
    omega : float
        Upper frequency of the integrals (rad/s).
    rtol, start_nodes, max_nodes
        Convergence tolerance, first rule size and cap (default ``64 * start_nodes``, at most
        65536).
    what : str
        How to name the continuous response in the error raised when it vanishes.

    Returns
    -------
    float or ndarray
        J (not in dB).

    Examples
    --------
    >>> import numpy as np
    >>> J = error_norm_of_responses(lambda w: (1.1 * np.ones_like(w), np.ones_like(w)), 1.0)
    >>> round(J, 12)
    0.01
    """
    omega = check_positive("omega", omega)
    rtol = check_positive("rtol", rtol)
    M = int(min(max(8, start_nodes), 1 << 16))
    M_max = min(64 * M, 1 << 16) if max_nodes is None else max(M, int(max_nodes))
    prev = None
    while True:
        x, wq = _leggauss(M)
        w = 0.5 * omega * (x + 1.0)
        with np.errstate(invalid="ignore", over="ignore"):
            hd, hc = responses(w)
            num = np.asarray(np.abs(np.asarray(hd) - np.asarray(hc)) ** 2 @ wq)
            den = np.asarray(np.abs(np.asarray(hc)) ** 2 @ wq)
        if not (np.all(den > 0) and np.all(np.isfinite(num))):
            raise ValueError(
                f"{what} vanishes or is not finite on [0, omega={omega!r}]; J (3.12) is "
                "undefined"
            )
        J = num / den
        if prev is not None and np.all(np.abs(J - prev) <= rtol * np.abs(J) + 1e-20):
            break
        if M >= M_max:  # rtol below the rounding level of J: keep the finest value
            break
        prev = J
        M *= 2
    return float(J) if J.ndim == 0 else J
