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

__all__ = ["error_norm", "error_norm_of_responses", "error_spectrum", "fir_response"]

#: Largest Gauss-Legendre rule :func:`error_norm_of_responses` starts from or refines to by
#: default (its nodes and the responses on them take about 100 MB).
MAX_NODES = 1 << 22


_GLOBAL_MAX = 1024  # largest global Gauss-Legendre rule (its nodes cost O(M^2) to compute)
_PANEL = 32  # nodes per panel of the composite rule beyond


def _leggauss(M: int) -> tuple[np.ndarray, np.ndarray]:
    """An ``M``-node rule on [-1, 1]: Gauss-Legendre up to 1024 nodes; beyond, the composite
    rule of ``ceil(M / 32)`` equal panels of 32 Gauss-Legendre nodes (scipy computes an
    ``M``-node rule in ``O(M^2)``: 2.4 s for 8192 nodes)."""
    if M <= _GLOBAL_MAX:
        return _leggauss_cached(M)
    P = -(-M // _PANEL)
    x, wq = _leggauss_cached(_PANEL)
    h = 2.0 / P
    left = -1.0 + h * np.arange(P)
    nodes = (left[:, None] + 0.5 * h * (x[None, :] + 1.0)).ravel()
    weights = np.tile(0.5 * h * wq, P)
    return nodes, weights


@lru_cache(maxsize=32)
def _leggauss_cached(M: int) -> tuple[np.ndarray, np.ndarray]:
    # scipy switches to an O(M) asymptotic method for large M (numpy's leggauss is an
    # O(M^3) eigenvalue problem: seconds for M ~ 2000)
    from scipy.special import roots_legendre

    x, w = roots_legendre(M)
    x.setflags(write=False)
    w.setflags(write=False)
    return x, w


# From this many taps and frequencies on, fir_response interpolates an FFT instead of summing
# directly (the direct sum costs taps * frequencies cos/sin pairs).
_FFT_MIN = 128
_OVERSAMPLE = 8  # FFT length / taps
_STENCIL = 40  # Lagrange points per interpolated frequency
_BLOCK = 1 << 20  # elements of the temporaries of one block of frequencies


def fir_response(taps, ts: float, w, shift: float = 0.0) -> np.ndarray:
    """``sum_k taps[k] exp(-i w (k ts + shift))`` at the frequencies ``w`` (rad/s), in
    ``O(L log L + M)`` time and bounded memory for ``L`` taps and ``M`` frequencies.

    Small cases are summed directly (in blocks of frequencies).  From 128 taps and 128
    frequencies on, the response is computed by one real FFT of the taps zero-padded to
    about ``8 L`` points (the response on a uniform grid of ``[0, 2 pi)`` in ``w ts``) and
    interpolated to each frequency by barycentric Lagrange interpolation on the 40 nearest
    grid points.  The response is a trigonometric polynomial of degree ``L - 1``, so with
    this oversampling the interpolation error, about ``(pi / 8)^40 sum |taps|``, is far below
    the rounding of the direct sum (both are near ``1e-14 sum |taps|``).

    Parameters
    ----------
    taps : array_like of float
        FIR coefficients, newest sample first.
    ts : float
        Sampling period in seconds.
    w : array_like of float
        Frequencies in rad/s (any shape, any sign).
    shift : float
        An extra delay in seconds (``exp(-i w shift)``).

    Returns
    -------
    ndarray of complex
        The shape of ``w``.

    Examples
    --------
    >>> import numpy as np
    >>> taps = np.random.default_rng(0).standard_normal(500)
    >>> w = np.linspace(0.0, np.pi / 1e-3, 1000)
    >>> direct = np.exp(-1j * np.multiply.outer(w, np.arange(500) * 1e-3)) @ taps
    >>> bool(np.abs(fir_response(taps, 1e-3, w) - direct).max() < 1e-12 * np.abs(taps).sum())
    True
    """
    taps = np.asarray(taps, dtype=np.float64).ravel()
    w = np.asarray(w, dtype=np.float64)
    flat = w.ravel()
    L, M = taps.size, flat.size
    out = np.empty(M, dtype=complex)
    if L < _FFT_MIN or M < _FFT_MIN:
        lag = np.arange(L) * ts + shift
        step = max(1, _BLOCK // max(L, 1))
        with np.errstate(invalid="ignore"):  # a non-finite frequency gives NaN, silently
            for i in range(0, M, step):
                ph = np.multiply.outer(flat[i:i + step], lag)
                out.real[i:i + step] = np.cos(ph) @ taps
                out.imag[i:i + step] = -(np.sin(ph) @ taps)
        return out.reshape(w.shape)
    from math import comb

    from scipy import fft as sfft

    p = _STENCIL
    K = sfft.next_fast_len(max(_OVERSAMPLE * L, 4 * p), real=True)
    R = sfft.rfft(taps, K)  # R[j] = response at w ts = 2 pi j / K, j = 0..K/2
    bary = np.array([(-1.0) ** j * comb(p - 1, j) for j in range(p)])
    bary /= np.abs(bary).max()
    offsets = np.arange(p) - (p // 2 - 1)
    step = max(1, _BLOCK // p)
    for i in range(0, M, step):
        x = flat[i:i + step] * (ts * K / (2.0 * np.pi))  # position in grid units
        bad = ~np.isfinite(x)  # NaN for a non-finite frequency, as the direct sum gives
        x = np.where(bad, 0.0, x)
        idx = np.floor(x).astype(np.int64)[:, None] + offsets[None, :]
        d = x[:, None] - idx
        m = np.mod(idx, K)
        upper = m > K // 2  # the real taps' response is conjugate symmetric
        f = R[np.where(upper, K - m, m)]
        f = np.where(upper, np.conj(f), f)
        with np.errstate(divide="ignore", invalid="ignore"):
            c = bary / d
            v = (c * f).sum(axis=1) / c.sum(axis=1)
        on = d == 0.0  # a frequency on a grid point (one per row at most): its value
        hit = on.any(axis=1)
        if hit.any():
            v[hit] = f[on]
        v[bad] = complex(np.nan, np.nan)
        out[i:i + step] = v
    if shift:
        with np.errstate(invalid="ignore"):  # NaN rows stay NaN, as on the direct path
            out *= np.exp(-1j * flat * shift)
    return out.reshape(w.shape)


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

    For a plain FIR filter the shift goes into the lags of :func:`fir_response` (the same
    function as ``FIRFilter.frequency_response``).
    """
    from .base import stored
    from .fir import FIRFilter

    if (
        isinstance(filt, FIRFilter)
        and type(filt).frequency_response is FIRFilter.frequency_response
    ):
        return fir_response(stored(filt, "taps"), filt.ts, w, shift)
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
    return int(min(max(32, 0.6 * span * omega + 24), MAX_NODES))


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
        65536 or four times the start, whichever is larger, and at most :data:`MAX_NODES`);
        the value at the cap is returned if ``rtol`` is not reached before.  The start grows
        with the window (about two nodes per tap), so a long FIR filter gets enough nodes;
        its response costs ``O(L log L)`` (:func:`fir_response`).  The tuner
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
        Convergence tolerance, first rule size (at most :data:`MAX_NODES`) and cap (default
        ``64 * start_nodes``, at most ``max(65536, 4 * start_nodes)`` and :data:`MAX_NODES`).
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
    M = int(min(max(8, start_nodes), MAX_NODES))
    if max_nodes is None:  # 64 times the start, at most 65536, but two doublings at least
        M_max = min(64 * M, max(1 << 16, 4 * M), MAX_NODES)
    else:
        M_max = max(M, int(max_nodes))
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
