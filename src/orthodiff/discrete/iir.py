"""IIR realisation of Laguerre differentiators with integer alpha (thesis section 3.2.2).

Continuous-time transfer function
---------------------------------
For integer ``alpha`` the Laplace transform of the lag kernel (2.59) is rational::

    G(s) = sum_{m=0}^{N} L_m^(alpha)(theta) (sT)^m / (1 + sT)^(m+alpha+1)
         = sum_{p=0}^{N} h_{N-p} (sT)^p / (1 + sT)^abar,      abar = alpha + N + 1,

with ``h_m = sum_{k=0}^{N-m} binom(N-k, m) L_k^(alpha)(theta)`` (3.18), and the n-th derivative
filter is ``H(s) = s^n G(s)``.  Written with ``d/dt``, ``(d/dt + 1/T)^abar y =
sum_m h_m T^-(m+alpha+1) d^(N+n-m)/dt^(N+n-m) f`` (3.17).  (The thesis' example (3.16) has the
opposite sign on its right-hand side; its first-derivative filter must have gain ``+i w`` at low
frequency, which ``H`` has.)

Discretisation
--------------
``method`` is one of ``"bilinear"`` (Tustin, optionally prewarped), ``"euler"`` (forward
difference), ``"backward_diff"``, ``"zoh"`` and ``"foh"``, with the meaning of
:func:`scipy.signal.cont2discrete`.  Every method maps the ``abar``-fold pole ``-1/T`` to one
known ``abar``-fold real pole, so the poles are never computed by root finding: bilinear
``(1 - ts/2T)/(1 + ts/2T)``, euler ``1 - ts/T``, backward ``1/(1 + ts/T)``, zoh and foh
``exp(-ts/T)``.  The substitution methods map zeros by the same formula (the ``n`` zeros at
``s = 0`` go exactly to ``z = 1``, so constants and ramps below the derivative order leak
exactly nothing); zoh and foh zeros are the finite generalised eigenvalues of the Rosenbrock
pencil of :func:`scipy.signal.cont2discrete`'s state-space result (backward stable QZ), with the
structural zeros at ``z = 1`` set exactly.

Realisation
-----------
Second-order sections (``sos``, run by :func:`scipy.signal.sosfilt`, transposed direct form II)
by default: each section carries two of the equal poles and up to two zeros, scaled to equal peak
gain.  The direct form ``(b, a)`` of (3.19) is kept as :attr:`IIRFilter.ba` (it reproduces the
coefficients of the thesis' Example 3.6 and section 4.1.3) and can be run with
``f.with_form("direct")``; for ``abar`` beyond about 8 it loses digits (a 14-fold pole near
``z = 1``), which is why it is not the default.

Delay
-----
The continuous filter estimates ``f^(n)(t - T theta)``.  The discretisation shifts the
low-frequency phase (``H_d(e^{i w ts}) ~ (i w)^n exp(-i w delay)``) by a method-dependent amount,
and :attr:`IIRFilter.delay` stores the shifted value:

============== ==================================================================
bilinear       ``T theta`` (no shift: Tustin's frequency warping is O(w^3));
               prewarped at ``w0``: ``c T theta`` with ``c = (w0 ts/2)/tan(w0 ts/2)``,
               and the n-th derivative gain is scaled by ``c^n`` (prewarping is *not*
               advisable for a differentiator; it is offered for notch-type designs)
euler          ``T theta - n ts/2``  (``(z - 1)/ts ~ i w exp(+i w ts/2)``)
backward_diff  ``T theta + n ts/2``  (``(1 - 1/z)/ts ~ i w exp(-i w ts/2)``)
zoh            ``T theta + ts/2``    (the staircase hold lags by half a sample)
foh            ``T theta``           (the triangle hold is symmetric)
============== ==================================================================

zoh and foh are also inexact at low frequency: with ``n >= 2`` (zoh) or ``n >= 3`` (foh) they
are not exact even on polynomials of degree ``n`` (the hold does not reproduce them; an
:class:`InexactHoldWarning` says so); prefer bilinear.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np
from scipy import linalg, optimize, signal, special

from .._c99 import c_comment, c_double, check_c_name
from .._format import register
from .._validation import (
    ORDER_NOT_GIVEN,
    OrthodiffWarning,
    as_float_array,
    check_choice,
    check_chunk,
    check_design_below_nyquist,
    check_order,
    check_positive,
    check_real,
    check_sample,
    order_or_default,
)
from .analysis import error_norm_of_responses
from .base import (
    Cost,
    DiscreteFilter,
    check_output_finite,
    copy_on_read,
    nonfinite_error,
    poison_chunk,
    signal_along_axis,
    signal_apply,
)

if TYPE_CHECKING:  # pragma: no cover
    from ..families.laguerre import Laguerre

__all__ = [
    "ALIASING_THRESHOLD",
    "AliasingWarning",
    "IIRDesignWarning",
    "IIRFilter",
    "IIRStream",
    "InexactHoldWarning",
    "METHODS",
    "UnstableIIRWarning",
    "design_iir",
    "error_norm_quadrature",
    "laguerre_h",
    "laguerre_numerator",
    "laguerre_state_space",
    "laguerre_tf",
    "method_delay",
]

METHODS = ("bilinear", "euler", "backward_diff", "zoh", "foh")
FORMS = ("sos", "direct")
INITIAL = ("zero", "steady")
NAN_POLICIES = ("raise", "propagate")

#: An :class:`AliasingWarning` is issued when the continuous amplitude at the Nyquist frequency
#: exceeds this fraction of its maximum over ``[0, pi/ts]`` (-20 dB).
ALIASING_THRESHOLD = 0.1


class IIRDesignWarning(OrthodiffWarning):
    """Base class of the warnings about a questionable IIR (or state-variable) design.

    Its subclasses are issued by :func:`design_iir` and
    :func:`orthodiff.discrete.svf.design_svf` when the filter is built, before any data.

    Examples
    --------
    Forward Euler with ``ts > 2 T`` is both unstable and aliasing; one filter on the base
    class catches both:

    >>> import warnings, orthodiff as od
    >>> d = od.Laguerre(alpha=5, N=0, T=2.8e-3)
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always", IIRDesignWarning)
    ...     f = d.to_iir(6e-3, order=1, method="euler")
    >>> sorted(w.category.__name__ for w in caught)
    ['AliasingWarning', 'UnstableIIRWarning']
    """


class UnstableIIRWarning(IIRDesignWarning):
    """The discretised filter has a pole on or outside the unit circle (e.g. forward Euler with
    ``ts >= 2 T``): its output grows without bound.

    Examples
    --------
    >>> import warnings, orthodiff as od
    >>> d = od.Laguerre(alpha=5, N=0, T=2.8e-3)
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     f = d.to_iir(6e-3, order=1, method="euler")     # pole 1 - ts/T
    >>> print(next(w.message for w in caught if w.category is UnstableIIRWarning))
    method='euler' with T/ts=0.4667 gives the pole -1.1428571428571432 on or outside the unit
    circle: the discrete filter is unstable (forward Euler needs ts < 2 T); use
    method='bilinear' or a smaller ts
    >>> f.stable
    False
    """


class InexactHoldWarning(IIRDesignWarning):
    """zoh with order >= 2 or foh with order >= 3: the hold does not reproduce polynomials of
    the derivative's degree, so a low-frequency leak (e.g. a ramp giving a constant second
    derivative) spoils the estimate at low frequencies; use bilinear.

    Examples
    --------
    >>> import warnings, orthodiff as od
    >>> d = od.Laguerre(alpha=5, N=0, T=2.8e-3)
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     f = d.to_iir(1e-4, order=2, method="zoh")
    >>> caught[0].category.__name__
    'InexactHoldWarning'
    >>> print(caught[0].message)
    method='zoh' with order=2 > 1 is not exact on polynomials of degree 2 (the hold ...
    """


class AliasingWarning(IIRDesignWarning):
    """The continuous response has not decayed at the Nyquist frequency (``T/ts`` too small):
    the discrete filter cannot follow it and aliases.

    Issued when the amplitude at ``pi/ts`` exceeds :data:`ALIASING_THRESHOLD` times its
    maximum over ``[0, pi/ts]``.

    Examples
    --------
    >>> import warnings, orthodiff as od
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     f = od.Laguerre(alpha=1, N=0, T=1e-3).to_iir(1e-3, order=1)    # T/ts = 1
    >>> print(caught[0].message)
    the order-1 response of Laguerre(alpha=1.0, N=0, T=0.001, theta='min-delay') is still at
    0.578 of its peak at the Nyquist frequency pi/ts=3141.59 rad/s (T/ts=1): the discrete
    filter aliases; increase T/ts
    """


# ---------------------------------------------------------------------- continuous model


def _check_integer_alpha(d) -> int:
    a = float(d.alpha)
    if not float(a).is_integer() or a < 0:
        raise ValueError(
            f"alpha={d.alpha!r} must be a non-negative integer for an IIR or state-variable "
            "realisation: the transfer function (3.17) of a Laguerre differentiator is rational "
            "only for integer alpha (round alpha, e.g. d.with_params(alpha=round(d.alpha)))"
        )
    return int(a)


def laguerre_h(d) -> np.ndarray:
    """The coefficients ``h_m``, m = 0..N, of (3.18) for the realised theta of ``d``.

    ``h_m = sum_{k=0}^{N-m} binom(N-k, m) L_k^(alpha)(theta)``.

    Examples
    --------
    >>> import orthodiff as od
    >>> d = od.Laguerre(alpha=1, N=1, T=1.0, theta=0.5)
    >>> [float(v) for v in laguerre_h(d)]   # h_0 = L_0 + L_1(0.5), h_1 = binom(1,1) L_0
    [2.5, 1.0]
    """
    N = int(d.N)
    L = np.array([special.eval_genlaguerre(k, d.alpha, d.theta) for k in range(N + 1)])
    h = np.zeros(N + 1)
    for m in range(N + 1):
        h[m] = sum(math.comb(N - k, m) * L[k] for k in range(N - m + 1))
    return h


def laguerre_numerator(d) -> np.ndarray:
    """``c_p`` with ``G(s) = sum_p c_p (sT)^p / (1 + sT)^abar`` (so ``c_p = h_{N-p}``).

    Examples
    --------
    >>> import orthodiff as od
    >>> [float(v) for v in laguerre_numerator(od.Laguerre(alpha=1, N=1, T=1.0, theta=0.5))]
    [1.0, 2.5]
    """
    return laguerre_h(d)[::-1].copy()


def laguerre_tf(d, order: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Continuous ``(num, den)`` of ``s^order G(s)`` in descending powers of s (scipy style).

    ``den = (1 + sT)^abar`` with ``abar = alpha + N + 1``; ``num = s^order sum_p c_p (sT)^p``
    (:func:`laguerre_numerator`), leading zeros trimmed.

    Parameters
    ----------
    d : Laguerre
        The design; ``alpha`` must be a non-negative integer.
    order : int
        Derivative order n (alpha > n - 1).

    Returns
    -------
    num, den : ndarray
        Polynomial coefficients in s, highest power first (as :func:`scipy.signal.freqs`
        takes them).

    Raises
    ------
    ValueError
        If ``alpha`` is not an integer or the order is not admissible.

    Examples
    --------
    >>> import orthodiff as od
    >>> num, den = laguerre_tf(od.Laguerre(alpha=5, N=0, T=1.0), order=1)
    >>> [float(v) for v in num], [float(v) for v in den]
    ([1.0, 0.0], [1.0, 6.0, 15.0, 20.0, 15.0, 6.0, 1.0])
    >>> laguerre_tf(od.Laguerre(alpha=1.5, N=0, T=1.0))
    Traceback (most recent call last):
    ...
    ValueError: alpha=1.5 must be a non-negative integer for an IIR or state-variable ...
    """
    alpha = _check_integer_alpha(d)
    order = check_order(order)
    d.check_order(order)
    T = d.T
    abar = alpha + d.N + 1
    c = laguerre_numerator(d)
    num_asc = np.zeros(d.N + order + 1)  # ascending powers of s
    for p, cp in enumerate(c):
        num_asc[p + order] = cp * T**p
    den_asc = np.array([math.comb(abar, j) * T**j for j in range(abar + 1)])
    return np.trim_zeros(num_asc[::-1], "f"), den_asc[::-1]


def laguerre_state_space(d, orders) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Continuous state-variable filter (3.21) with outputs of the derivative ``orders``.

    The state is that of (3.21) rescaled by powers of T (a diagonal similarity, same transfer
    functions, no ``T^-abar`` entries): ``x~_j = (sT)^j F / (1 + sT)^abar``, ``j = 0..abar-1``,
    so ``T x~_j' = x~_{j+1}`` and ``T x~_{abar-1}' = f - sum_j binom(abar, j) x~_j``.  Output
    ``l`` is ``T^-l sum_p c_p x~_{p+l}`` (3.22a with the index corrected), defined for
    ``l <= alpha``.

    Parameters
    ----------
    d : Laguerre
        The design; ``alpha`` must be a non-negative integer.
    orders : iterable of int
        The derivative order of each output (each admissible: ``l <= alpha``).

    Returns
    -------
    A, B, C, D : ndarray
        Shapes (abar, abar), (abar, 1), (len(orders), abar), (len(orders), 1); ``D = 0``.

    Raises
    ------
    ValueError
        If ``alpha`` is not an integer or an order is not admissible.

    Examples
    --------
    ``alpha = 2, N = 0, T = 1``: three states, the characteristic polynomial ``(s + 1)^3``
    in the last row of A, outputs ``x~_0`` (order 0) and ``x~_1`` (order 1):

    >>> import orthodiff as od
    >>> A, B, C, D = laguerre_state_space(od.Laguerre(alpha=2, N=0, T=1.0), [0, 1])
    >>> A.tolist()
    [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, -3.0, -3.0]]
    >>> B.ravel().tolist(), C.tolist()
    ([0.0, 0.0, 1.0], [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    """
    alpha = _check_integer_alpha(d)
    T = d.T
    abar = alpha + d.N + 1
    c = laguerre_numerator(d)
    A = np.zeros((abar, abar))
    for j in range(abar - 1):
        A[j, j + 1] = 1.0 / T
    A[-1, :] = [-math.comb(abar, j) / T for j in range(abar)]
    B = np.zeros((abar, 1))
    B[-1, 0] = 1.0 / T
    orders = [check_order(o) for o in orders]
    C = np.zeros((len(orders), abar))
    for r, l in enumerate(orders):
        d.check_order(l)
        for p, cp in enumerate(c):
            C[r, p + l] += cp / T**l
    D = np.zeros((len(orders), 1))
    return A, B, C, D


def _continuous_zpk(d, order):
    """Finite zeros (s), the pole -1/T (multiplicity abar) and the gain of s^order G(s)."""
    T = d.T
    c = laguerre_numerator(d)
    nz = np.flatnonzero(c)
    if nz.size == 0:  # pragma: no cover - c_0 = h_N = L_0 = 1
        raise ValueError("the Laguerre numerator vanishes")
    top = int(nz[-1])
    u = np.roots(c[: top + 1][::-1]) if top > 0 else np.zeros(0)
    zeros = np.concatenate([np.zeros(order), u / T])
    abar = int(round(d.alpha)) + d.N + 1
    # the gain c_top T^(top - abar): beyond the float64 range for many poles and a small T
    log_gain = math.log(abs(float(c[top]))) + (top - abar) * math.log(T)
    if not (math.isfinite(log_gain) and abs(log_gain) < 700.0):
        raise ValueError(
            f"the IIR realisation of {d!r} has alpha + N + 1 = {abar} coincident poles at "
            f"-1/T and a continuous gain of about 10^{log_gain / math.log(10):.0f}, beyond the "
            "float64 range: use the FIR realisation (d.discretize(ts, order=...)), a smaller "
            "alpha + N or a T nearer 1 s")
    gain = c[top] * T ** (top - abar)
    return zeros.astype(complex), -1.0 / T, abar, gain


def method_delay(d, ts: float, order: int, method: str, prewarp: float | None = None) -> float:
    """The delay (s) a discretisation ``method`` realises (module docstring table).

    Parameters
    ----------
    d : Laguerre
        The design (its ``T`` in s and realised ``theta``: continuous delay ``T theta``).
    ts : float
        Sampling period in seconds.
    order : int
        Derivative order n (the Euler shifts are ``-/+ n ts / 2``).
    method : {"bilinear", "euler", "backward_diff", "zoh", "foh"}
        The discretisation.
    prewarp : float, optional
        Bilinear prewarp frequency in rad/s (scales the delay by
        ``(w0 ts/2) / tan(w0 ts/2)``).

    Returns
    -------
    float
        The delay in seconds.

    Raises
    ------
    ValueError
        If ``method`` is unknown.

    Examples
    --------
    The continuous delay is 168 samples; the methods shift it by half samples:

    >>> import orthodiff as od
    >>> d = od.Laguerre(alpha=5, N=0, T=2.8e-3)
    >>> {m: round(method_delay(d, 1e-4, 1, m) / 1e-4, 6) for m in METHODS}
    {'bilinear': 168.0, 'euler': 167.5, 'backward_diff': 168.5, 'zoh': 168.5, 'foh': 168.0}
    """
    tau = d.T * d.theta
    if method == "bilinear":
        return tau * _prewarp_factor(ts, prewarp)
    if method == "euler":
        return tau - order * ts / 2
    if method == "backward_diff":
        return tau + order * ts / 2
    if method == "zoh":
        return tau + ts / 2
    if method == "foh":
        return tau
    raise ValueError(f"method={method!r} must be one of {METHODS}")


def _prewarp_factor(ts, prewarp) -> float:
    if prewarp is None:
        return 1.0
    h = prewarp * ts / 2
    return h / math.tan(h)


def _check_method(ts, method, prewarp):
    check_choice("method", method, METHODS)
    if prewarp is not None:
        if method != "bilinear":
            raise ValueError(
                f"prewarp={prewarp!r} is only meaningful with method='bilinear' "
                f"(got method={method!r})"
            )
        prewarp = check_positive("prewarp", prewarp)
        if not prewarp < math.pi / ts:
            raise ValueError(
                f"prewarp={prewarp!r} rad/s must be below the Nyquist frequency pi/ts="
                f"{math.pi / ts!r} rad/s"
            )
    return prewarp


def _check_design(d, ts, orders, method, pole, stacklevel=4):
    """Warn about unstable poles and aliasing (module constants)."""
    if abs(pole) >= 1.0:
        warnings.warn(
            f"method={method!r} with T/ts={d.T / ts:.4g} gives the pole {pole!r} on or "
            "outside the unit circle: the discrete filter is unstable (forward Euler needs "
            "ts < 2 T); use method='bilinear' or a smaller ts",
            UnstableIIRWarning,
            stacklevel=stacklevel,
        )
    wn = math.pi / ts
    w = np.linspace(0.0, wn, 2049)
    for n in orders:
        amp = np.abs(d.frequency_response(w, n))
        peak = float(amp.max())
        if peak > 0 and amp[-1] > ALIASING_THRESHOLD * peak:
            warnings.warn(
                f"the order-{n} response of {d!r} is still at {amp[-1] / peak:.3g} of its "
                f"peak at the Nyquist frequency pi/ts={wn:.6g} rad/s (T/ts={d.T / ts:.4g}): "
                "the discrete filter aliases; increase T/ts",
                AliasingWarning,
                stacklevel=stacklevel,
            )
            break


def _check_hold(method, order, stacklevel=4):
    limit = {"zoh": 1, "foh": 2}.get(method)
    if limit is not None and order > limit:
        warnings.warn(
            f"method={method!r} with order={order} > {limit} is not exact on polynomials of "
            f"degree {order} (the hold does not reproduce them): the order-{order} estimate "
            "leaks at low frequencies. Use method='bilinear'",
            InexactHoldWarning,
            stacklevel=stacklevel,
        )


# ---------------------------------------------------------------------- discretisation


def _gain_in_logs(zc, pc, abar, kc, ts, method, prewarp) -> complex:
    """The gain of :func:`_substitution_zpk` summed in logarithms, for the designs whose
    direct product overflows (many coincident poles: (K - p)^abar beyond 1e308) though the
    gain itself is a float64; a ValueError when it is not."""
    with np.errstate(all="ignore"):
        if method == "bilinear":
            K = 2.0 / ts if prewarp is None else prewarp / math.tan(prewarp * ts / 2)
            logs = np.log(complex(kc)) + np.sum(np.log(K - zc + 0j)) - abar * np.log(K - pc + 0j)
        elif method == "euler":
            logs = np.log(complex(kc)) + (abar - zc.size) * math.log(ts)
        else:
            logs = (np.log(complex(kc)) + np.sum(np.log((1.0 - zc * ts) / ts + 0j))
                    - abar * np.log((1.0 - pc * ts) / ts + 0j))
        gain = complex(np.exp(logs))
    if not (math.isfinite(gain.real) and math.isfinite(gain.imag)) or gain == 0:
        raise ValueError(
            f"the {method} IIR realisation with {abar} coincident poles at ts={ts!r} s has a "
            f"gain of about 10^{logs.real / math.log(10):.0f}, beyond the float64 range: use "
            "the FIR realisation (d.discretize(ts, order=...)) or a smaller alpha + N")
    return gain


def _substitution_zpk(zc, pc, abar, kc, ts, method, prewarp):
    """Map a continuous zpk by s = f(z^-1); returns zeros, pole, gain, delay (samples) with
    H(x) = gain * x^delay * prod(1 - z_i x) / (1 - pole x)^abar, x = z^-1."""
    r = zc.size
    if method == "bilinear":
        K = 2.0 / ts if prewarp is None else prewarp / math.tan(prewarp * ts / 2)
        zd = (K + zc) / (K - zc)
        pd = (K + pc) / (K - pc)
        try:
            gain = kc * np.prod(K - zc) / (K - pc) ** abar
        except OverflowError:  # (K - p)^abar: many poles, summed in logs below
            gain = math.inf
        zd = np.concatenate([zd, -np.ones(abar - r)])
        delay = 0
    elif method == "euler":
        zd = 1.0 + zc * ts
        pd = 1.0 + pc * ts
        gain = kc * ts ** (abar - r)  # 0.0 on underflow: summed in logs below
        delay = abar - r
    else:  # backward_diff
        zd = 1.0 / (1.0 - zc * ts)
        pd = 1.0 / (1.0 - pc * ts)
        try:
            gain = kc * np.prod((1.0 - zc * ts) / ts) / ((1.0 - pc * ts) / ts) ** abar
        except OverflowError:
            gain = math.inf
        delay = 0
    gain = complex(gain)
    if not (math.isfinite(gain.real) and math.isfinite(gain.imag)) or gain == 0:
        gain = _gain_in_logs(zc, pc, abar, kc, ts, method, prewarp)
    if abs(gain.imag) > 1e-9 * abs(gain):  # pragma: no cover - conjugate zeros
        raise ValueError("complex gain in the discretised transfer function")
    return zd, float(pd.real), float(gain.real), int(delay)


def _pencil_zpk(d, order, ts, method):
    """zoh / foh: state space through cont2discrete, zeros from the Rosenbrock pencil."""
    A, B, C, D = laguerre_state_space(d, [order])
    Ad, Bd, Cd, Dd, _ = signal.cont2discrete((A, B, C, D), ts, method=method)
    ns = Ad.shape[0]
    M = np.block([[Ad, Bd], [Cd, Dd]])
    Nm = np.zeros_like(M)
    Nm[:ns, :ns] = np.eye(ns)
    with np.errstate(all="ignore"):
        ev = linalg.eigvals(M, Nm)
    zd = ev[np.isfinite(ev) & (np.abs(ev) < 1e8)]
    pole = math.exp(-ts / d.T)
    # structural zeros at z = 1: the hold reproduces constants (zoh) or ramps (foh)
    # (QZ resolves a cluster of m zeros near 1 only to ~eps^(1/m)): the n1 members of the
    # cluster nearest to 1 are replaced by the exact structural ones, and their error is
    # taken off the other members, which keeps the sum of the cluster's zeros (well
    # conditioned).  The other members keep their own positions: for T/ts above about 1e4
    # zeros of the Laguerre numerator, exp(u ts / T), lie within 1e-4 of 1 as well.  If the
    # cut splits a conjugate pair (an unresolved cluster), they all take their mean.
    n1 = min(order, 1 if method == "zoh" else 2)
    if n1:
        near = np.abs(zd - 1.0) < 1e-4
        if np.count_nonzero(near) >= n1:
            cl = zd[near]
            idx = np.argsort(np.abs(cl - 1.0), kind="stable")
            rest = cl[idx[n1:]]
            if rest.size:
                rest = rest + float((cl[idx[:n1]].sum() - n1).real) / rest.size
                if not np.allclose(np.sort_complex(rest), np.sort_complex(rest.conj()),
                                   rtol=0, atol=1e-12):
                    rest = np.full(rest.size, float(((cl.sum() - n1) / rest.size).real))
            zd = np.concatenate([zd[~near], np.ones(n1), rest])
    zd = _tidy_conjugates(zd)
    delay = ns - zd.size
    # gain: match the state-space response at w ts = 0.5
    z0 = np.exp(0.5j)
    x0 = 1.0 / z0
    hss = (Cd @ np.linalg.solve(z0 * np.eye(ns) - Ad, Bd) + Dd)[0, 0]
    hunit = x0**delay * np.prod(1.0 - zd * x0) / (1.0 - pole * x0) ** ns
    g = hss / hunit
    return zd, pole, float(g.real), int(delay)


def _tidy_conjugates(z: np.ndarray) -> np.ndarray:
    z = np.asarray(z, dtype=complex)
    tol = 1e-9 * np.maximum(1.0, np.abs(z))
    real = np.abs(z.imag) <= tol
    zr = z[real].real
    zc = z[~real]
    pos = np.sort_complex(zc[zc.imag > 0])
    neg = np.sort_complex(zc[zc.imag < 0].conj())
    if pos.size != neg.size or not np.allclose(pos, neg, rtol=1e-6, atol=1e-12):
        raise ValueError(  # pragma: no cover - real pencils give conjugate pairs
            f"the discrete zeros {z!r} are not conjugate-symmetric")
    pos = 0.5 * (pos + neg)
    return np.concatenate([zr.astype(complex), pos, pos.conj()])


def _poly_x(zeros: np.ndarray, delay: int) -> np.ndarray:
    """Coefficients (ascending powers of x) of x^delay * prod(1 - z_i x), exact for real zeros
    such as +-1 (integer products in floating point)."""
    zeros = _tidy_conjugates(zeros)
    p = np.zeros(delay + 1)
    p[delay] = 1.0
    for zr in zeros[zeros.imag == 0].real:
        p = np.convolve(p, [1.0, -zr])
    for zc in zeros[zeros.imag > 0]:
        p = np.convolve(p, [1.0, -2.0 * zc.real, abs(zc) ** 2])
    return p


def _build_sos(zeros, pole, n_poles, gain, delay) -> np.ndarray:
    """Second-order sections: equal poles, zeros grouped (z = 1 first), equal peak gains."""
    zeros = _tidy_conjugates(zeros)
    nsec = (n_poles + 1) // 2
    caps = [2] * (n_poles // 2) + ([1] if n_poles % 2 else [])
    # units of numerator: complex pairs (degree 2) and singles (degree 1)
    pairs = [np.array([1.0, -2.0 * z.real, abs(z) ** 2]) for z in zeros[zeros.imag > 0]]
    reals = zeros[zeros.imag == 0].real
    order_key = np.argsort(np.abs(reals - 1.0), kind="stable")  # z = 1 first
    singles = [np.array([1.0, -r]) for r in reals[order_key]]
    singles += [np.array([0.0, 1.0])] * delay
    nums = [np.array([1.0]) for _ in range(nsec)]
    left = list(caps)
    j = 0
    for p in pairs:
        while j < nsec and left[j] < 2:
            j += 1
        if j == nsec:  # pragma: no cover - capacities always suffice
            raise ValueError("too many zeros for the sections")
        nums[j] = np.convolve(nums[j], p)
        left[j] -= 2
    for s in singles:
        k = int(np.argmax(left))
        if left[k] == 0:  # pragma: no cover
            raise ValueError("too many zeros for the sections")
        nums[k] = np.convolve(nums[k], s)
        left[k] -= 1
    sos = np.zeros((nsec, 6))
    wgrid = np.exp(-1j * np.linspace(0.0, math.pi, 513))
    peaks = []
    for i in range(nsec):
        b = np.zeros(3)
        b[: nums[i].size] = nums[i]
        a = np.array([1.0, -2.0 * pole, pole * pole]) if caps[i] == 2 else np.array(
            [1.0, -pole, 0.0]
        )
        sos[i, :3] = b
        sos[i, 3:] = a
        with np.errstate(divide="ignore", invalid="ignore"):  # a pole on the unit circle
            h = np.abs(np.polyval(b[::-1], wgrid) / np.polyval(a[::-1], wgrid))
        h = h[np.isfinite(h)]  # (forward Euler with ts = 2 T: pole -1, infinite at z = -1)
        peaks.append(float(np.max(h)) if h.size else 1.0)
    for i in range(nsec):
        sos[i, :3] /= peaks[i]
    rest = gain * float(np.prod(peaks))
    each = abs(rest) ** (1.0 / nsec)
    sos[:, :3] *= each
    if rest < 0:
        sos[0, :3] *= -1.0
    return sos


def design_iir(d: Laguerre, ts: float, order: int = ORDER_NOT_GIVEN, method: str = "bilinear",
               prewarp: float | None = None) -> IIRFilter:
    """Discretise the Laguerre differentiator ``d`` (integer alpha) as an :class:`IIRFilter`.

    The function behind :meth:`orthodiff.Laguerre.to_iir`: the ``abar``-fold pole ``-1/T``
    and the zeros of ``s^order G(s)`` are mapped by ``method`` (module docstring), then
    grouped into second-order sections.

    Parameters
    ----------
    d : Laguerre
        The design; ``alpha`` must be a non-negative integer.
    ts : float
        Sampling period in seconds.
    order : int
        Derivative order n (alpha > n - 1).
        Always pass it: omitting it is deprecated (it falls back to 0, the smoother,
        with a ``DeprecationWarning``).
    method : {"bilinear", "euler", "backward_diff", "zoh", "foh"}
        The discretisation.
    prewarp : float, optional
        Frequency in rad/s (below Nyquist ``pi/ts``) where the bilinear map is exact;
        bilinear only.

    Returns
    -------
    IIRFilter
        Second-order sections, with the direct form, the zpk and the method's delay (s).

    Raises
    ------
    ValueError
        If ``alpha`` is not an integer, ``order`` is not admissible, ``method`` is unknown,
        or ``prewarp`` is given with another method or at or above Nyquist.
    orthodiff._validation.CutoffAboveNyquistError
        (a ``ValueError``) If the design's cutoff is above ``pi/ts``, as for every
        realisation.  Also with ``method="bilinear"``: Tustin maps the whole frequency axis
        below Nyquist, so a filter exists, but it squeezes the pass band into
        ``[0, pi/ts)`` (``w -> (2/ts) atan(w ts/2)``, prewarped or not), so the realised
        filter does not have the design's cutoff, gain or delay.

    Warns
    -----
    UnstableIIRWarning, AliasingWarning, InexactHoldWarning
        See the classes.

    Examples
    --------
    Six poles in three sections; the phase at low frequency gives back the 16.8 ms delay:

    >>> import orthodiff as od
    >>> f = design_iir(od.Laguerre(alpha=5, N=0, T=2.8e-3), 1e-4, order=1)
    >>> f.filter_order, f.n_sections, f.stable
    (6, 3, True)
    >>> round(f.delay * 1e3, 6), round(f.low_frequency_delay() * 1e3, 6)
    (16.8, 16.799995)
    """
    order = order_or_default(order, "design_iir")
    ts = check_positive("ts", ts)
    order = check_order(order)
    _check_integer_alpha(d)
    d.check_order(order)
    prewarp = _check_method(ts, method, prewarp)
    check_design_below_nyquist(d, ts)  # before any work, whatever the method (see Raises)
    zc, pc, abar, kc = _continuous_zpk(d, order)
    if method in ("bilinear", "euler", "backward_diff"):
        zd, pole, gain, delay_steps = _substitution_zpk(zc, pc, abar, kc, ts, method, prewarp)
    else:
        zd, pole, gain, delay_steps = _pencil_zpk(d, order, ts, method)
    _check_design(d, ts, [order], method, pole)
    _check_hold(method, order)
    zd = _tidy_conjugates(zd)
    b = gain * _poly_x(zd, delay_steps)
    b = np.concatenate([b, np.zeros(abar + 1 - b.size)]) if b.size < abar + 1 else b
    a = np.array([1.0])
    for _ in range(abar):
        a = np.convolve(a, [1.0, -pole])
    sos = _build_sos(zd, pole, abar, gain, delay_steps)
    return IIRFilter(
        sos=sos, b=b, a=a, ts=ts, order=order, delay=method_delay(d, ts, order, method, prewarp),
        method=method, prewarp=prewarp, zeros=zd, poles=np.full(abar, pole, dtype=complex),
        gain=gain, delay_steps=delay_steps, differentiator=d,
    )


# ---------------------------------------------------------------------- error norm


def error_norm_quadrature(discrete, continuous, omega: float, db: bool = True, panels: int = 64,
                          nodes: int = 24):
    """Deprecated: use :func:`orthodiff.discrete.analysis.error_norm_of_responses` (adaptive
    Gauss-Legendre to a stated tolerance instead of a fixed composite rule).

    It now calls that function: ``panels * nodes`` only sets the first rule size.

    Parameters
    ----------
    discrete, continuous : callable
        ``discrete(w)`` and ``continuous(w)``: the aligned responses at ``w`` (rad/s).
    omega : float
        Upper frequency of the integrals (rad/s).
    db : bool
        Return ``10 log10 J`` instead of J.
    panels, nodes : int
        Their product is the number of Gauss-Legendre nodes the refinement starts from.

    Examples
    --------
    A 10 % gain error is J = 0.01, i.e. -20 dB:

    >>> import warnings, numpy as np
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     J = error_norm_quadrature(lambda w: 1.1 * np.ones_like(w), np.ones_like, 1.0,
    ...                               panels=1, nodes=8)
    >>> round(float(J), 9), caught[0].category.__name__
    (-20.0, 'DeprecationWarning')
    """
    warnings.warn("error_norm_quadrature is deprecated; use "
                  "orthodiff.discrete.analysis.error_norm_of_responses", DeprecationWarning,
                  stacklevel=2)
    J = error_norm_of_responses(lambda w: (discrete(w), continuous(w)),
                                check_positive("omega", omega), start_nodes=panels * nodes)
    if db:
        with np.errstate(divide="ignore"):
            return 10.0 * np.log10(J)
    return J


# ---------------------------------------------------------------------- the filter


def _ro(x, dtype=np.float64):
    if x is None:
        return None
    arr = np.array(x, dtype=dtype, copy=True)
    arr.setflags(write=False)
    return arr


def _prepare_input(y, axis, nan_policy):
    check_choice("nan_policy", nan_policy, NAN_POLICIES)
    x, ax = signal_along_axis(y, axis)
    bad = ~np.isfinite(x)
    poisoned = None
    if bad.any():
        if nan_policy == "raise":
            raise nonfinite_error(bad)
        poisoned = np.cumsum(bad, axis=-1) > 0
        x = np.where(poisoned, 0.0, x)
    return np.ascontiguousarray(x), ax, poisoned


@register("iir")
@copy_on_read("sos", "b", "a", "zeros", "poles")
@dataclass(frozen=True, eq=False)
class IIRFilter(DiscreteFilter):
    """A discrete IIR differentiator (second-order sections by default).

    ``out[k]`` estimates ``y^(order)(t_k - delay)`` once the transient from the initial state
    has decayed (about ``settling_samples()`` samples; the transient of a high-order filter may
    peak, see the thesis' discussion of (3.17)).  Build it with
    :meth:`orthodiff.Laguerre.to_iir`.

    Attributes
    ----------
    sos : ndarray, shape (n_sections, 6)
        Second-order sections ``[b0, b1, b2, 1, a1, a2]`` (scipy layout).
    b, a : ndarray
        Direct form (3.19): ``sum_i a[i] out[k-i] = sum_i b[i] y[k-i]``, ``a[0] = 1`` (the
        thesis' ``q_i / p_0`` and ``p_i / p_0``).
    ts, order, delay
        Sampling period (s), derivative order, delay (s; see the module docstring).
    method, prewarp
        Discretisation method and prewarp frequency (rad/s) or None.
    form : {"sos", "direct"}
        The realisation :meth:`apply`, :meth:`stream`, :meth:`frequency_response` and
        :meth:`to_c` run.
    zeros, poles, gain, delay_steps
        ``H(x) = gain x^delay_steps prod(1 - z_i x) / prod(1 - p_i x)``, ``x = z^-1``.
    differentiator
        The continuous parent design.

    Each read of ``sos``, ``b``, ``a``, ``zeros`` or ``poles`` gives a fresh writable copy,
    so that ``scipy.signal.sosfilt(f.sos, x)`` works as it is; the filter's own arrays are
    read-only.

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> d = od.Laguerre(alpha=5, N=0, T=2.8e-3)
    >>> f = d.to_iir(1e-4, order=1)
    >>> t = np.arange(3000) * 1e-4
    >>> out = f.apply(2 * t + 1, initial="steady")
    >>> n = f.settling_samples(); n               # the start transient has decayed by 1e-8
    1396
    >>> round(float(np.abs(out[n:] - 2.0).max()), 6)
    0.0
    """

    sos: np.ndarray
    b: np.ndarray
    a: np.ndarray
    ts: float
    order: int
    delay: float
    method: str = "custom"
    prewarp: float | None = None
    form: str = "sos"
    zeros: np.ndarray | None = field(default=None, repr=False)
    poles: np.ndarray | None = field(default=None, repr=False)
    gain: float | None = None
    delay_steps: int = 0
    differentiator: Laguerre | None = field(default=None, repr=False)

    def __post_init__(self):
        sos = np.array(self.sos, dtype=np.float64, copy=True)
        if sos.ndim != 2 or sos.shape[1] != 6 or sos.shape[0] == 0:
            raise ValueError(f"sos must have shape (n_sections, 6), got {sos.shape}")
        if not np.all(np.isfinite(sos)) or not np.all(sos[:, 3] == 1.0):
            raise ValueError("sos must be finite with a0 = 1 in every section")
        b = np.array(self.b, dtype=np.float64, copy=True).ravel()
        a = np.array(self.a, dtype=np.float64, copy=True).ravel()
        if b.size == 0 or a.size == 0 or a[0] != 1.0:
            raise ValueError("the direct form needs non-empty b and a with a[0] = 1")
        if not (np.all(np.isfinite(b)) and np.all(np.isfinite(a))):
            raise ValueError("b and a must be finite")
        if self.form not in FORMS:
            raise ValueError(f"form={self.form!r} must be one of {FORMS}")
        object.__setattr__(self, "sos", _ro(sos))
        object.__setattr__(self, "b", _ro(b))
        object.__setattr__(self, "a", _ro(a))
        object.__setattr__(self, "zeros", _ro(self.zeros, complex))
        object.__setattr__(self, "poles", _ro(self.poles, complex))
        object.__setattr__(self, "ts", check_positive("ts", self.ts))
        object.__setattr__(self, "order", check_order(self.order))
        object.__setattr__(self, "delay", float(self.delay))
        object.__setattr__(self, "delay_steps", int(self.delay_steps))

    # ------------------------------------------------------------------ views
    @property
    def ba(self) -> tuple[np.ndarray, np.ndarray]:
        """The direct form ``(b, a)`` of (3.19), ``a[0] = 1``."""
        return self.b, self.a

    @property
    def zpk(self):
        """``(zeros, poles, gain)`` in the ``x = z^-1`` convention of the class docstring."""
        return self.zeros, self.poles, self.gain

    @property
    def n_sections(self) -> int:
        """Number of second-order sections (rows of :attr:`sos`)."""
        return int(self.sos.shape[0])

    @property
    def filter_order(self) -> int:
        """Order of the recursion (number of poles): ``alpha + N + 1`` for a Laguerre design."""
        return int(np.max(np.flatnonzero(self.a))) if np.any(self.a[1:]) else 0

    @property
    def stable(self) -> bool:
        """True if every pole is strictly inside the unit circle (the stored poles, else the
        roots of :attr:`a`)."""
        p = self.poles if self.poles is not None else np.roots(self.a)
        return bool(np.all(np.abs(p) < 1.0))

    def with_form(self, form: str) -> IIRFilter:
        """The same filter run as ``"sos"`` (default) or ``"direct"`` (3.19)."""
        check_choice("form", form, FORMS)
        return replace(self, form=form)

    def settling_samples(self, tol: float = 1e-8) -> int:
        """Samples after which the initial state has decayed by ``tol`` (worst case over the
        state: the envelope ``|p|^k k^(m-1) / (m-1)!`` of an m-fold pole, m the filter order,
        stays below ``tol`` from this sample on; ``inf`` for a pole on or outside the unit
        circle). No cap: a slow filter may need millions of samples."""
        p = float(np.max(np.abs(self.poles))) if self.poles is not None else float(
            np.max(np.abs(np.roots(self.a))))
        if p >= 1:
            return math.inf  # type: ignore[return-value]
        tol = check_positive("tol", tol)
        m = max(1, self.filter_order)
        lp, target = math.log(max(p, 1e-300)), math.log(tol) + special.gammaln(m)

        def excess(k):  # log envelope - log tol; decreasing for k >= the peak (m-1)/(-ln p)
            return k * lp + (m - 1) * math.log(k) - target

        lo = max(1.0, (m - 1) / -lp)
        if excess(lo) < 0:  # the peak is below tol: below from the first sample on
            return 1
        hi = 2.0 * lo
        while excess(hi) >= 0:
            lo, hi = hi, 2.0 * hi
        k = math.ceil(optimize.brentq(excess, lo, hi, xtol=1e-9, rtol=1e-14))
        while k - 1 >= lo and excess(k - 1) < 0:  # the root's rounding (decreasing side)
            k -= 1
        while excess(k) >= 0:
            k += 1
        return int(k)

    # ------------------------------------------------------------------ application
    def _zi_unit(self):
        if self.form == "sos":
            return signal.sosfilt_zi(np.array(self.sos))
        return signal.lfilter_zi(self.b, self.a)

    @signal_apply(complex_ok=True, keep_float32=True)
    def apply(self, y, axis: int = -1, *, nan_policy: str = "raise",
              initial: str = "zero") -> np.ndarray:
        """Filter ``y`` along ``axis``; same shape out: float32 for float32 ``y`` (computed in
        float64, rounded once), complex for complex ``y`` (the parts filtered separately),
        float64 otherwise; other dtypes and finite input that overflows are refused
        (:func:`orthodiff.discrete.base.signal_apply`).

        Parameters
        ----------
        y : array_like
        axis : int
        nan_policy : {"raise", "propagate"}
            ``"raise"`` refuses NaN/inf; ``"propagate"``: the recursion has infinite memory,
            so every output from the first non-finite sample on is NaN.
        initial : {"zero", "steady"}
            ``"zero"``: start from rest.  ``"steady"``: start from the steady state of a
            constant input equal to the first sample (:func:`scipy.signal.sosfilt_zi`); the
            output of a derivative filter then starts at 0 instead of with a transient spike.
        """
        check_choice("initial", initial, INITIAL)
        x, ax, poisoned = _prepare_input(y, axis, nan_policy)
        zi = None
        if initial == "steady":
            unit = self._zi_unit()
            x0 = x[..., 0]
            if self.form == "sos":
                zi = unit.reshape((unit.shape[0],) + (1,) * (x.ndim - 1) + (2,)) * x0[
                    None, ..., None]
            else:
                zi = unit * x0[..., None]
        out = self._run(x, zi)[0]
        check_output_finite(out, x, self)
        if poisoned is not None:
            out = np.where(poisoned, np.nan, out)
        return np.moveaxis(out, -1, ax)

    def _chunk(self, x, data, options, offset):
        """:meth:`apply_chunk` for every lane at once: the state is the sections' ``zi``
        (as :func:`scipy.signal.sosfilt` / :func:`~scipy.signal.lfilter` carry it) and, per
        lane, whether a non-finite sample has been seen (every later output NaN)."""
        nan_policy, initial = options["nan_policy"], options["initial"]
        x = np.asarray(x, dtype=np.float64)
        lanes = x.shape[:-1]
        if data is None:
            check_choice("initial", initial, INITIAL)
            zi, poisoned = None, np.zeros(lanes, dtype=bool)
        else:
            zi, poisoned = data
        x, poisoned, pois = poison_chunk(x, poisoned, nan_policy, offset)
        x = np.ascontiguousarray(x)
        if zi is None:
            unit = self._zi_unit()
            x0 = x[..., 0] if initial == "steady" else np.zeros(lanes)
            if self.form == "sos":
                zi = unit.reshape((unit.shape[0],) + (1,) * len(lanes) + (2,)) * x0[
                    None, ..., None]
            else:
                zi = unit * x0[..., None]
        out, zf = self._run(x, zi)
        check_output_finite(out, x, self)
        if pois is not None:
            out = np.where(pois, np.nan, out)
        return out, (zf, poisoned)

    def _run(self, x, zi):
        """Run along the last axis; returns (out, zf) (zf None when zi is None)."""
        if self.form == "sos":
            sos = np.array(self.sos)  # scipy's Cython kernel refuses read-only buffers
            if zi is None:
                return signal.sosfilt(sos, x, axis=-1), None
            return signal.sosfilt(sos, x, axis=-1, zi=zi)
        if zi is None:
            return signal.lfilter(self.b, self.a, x, axis=-1), None
        return signal.lfilter(self.b, self.a, x, axis=-1, zi=zi)

    def frequency_response(self, w) -> np.ndarray:
        """``H(e^{i w ts})`` at w (rad/s) of the active form; phase referred to the sample time
        (multiply by ``exp(1j * w * delay)`` to align with the continuous response)."""
        w = as_float_array("w", w)
        flat = np.atleast_1d(w).ravel() * self.ts
        if self.form == "sos":
            _, h = signal.sosfreqz(np.array(self.sos), worN=flat)
        else:
            _, h = signal.freqz(self.b, self.a, worN=flat)
        return np.asarray(h).reshape(w.shape)

    def low_frequency_delay(self, w: float | None = None) -> float:
        """The delay (s) read off the discrete phase at a low frequency ``w`` (rad/s;
        default ``1e-3 / (T + ts)``): ``-arg(H_d(w) / (i w)^order) / w``."""
        if w is None:
            T = self.differentiator.T if self.differentiator is not None else 0.0
            w = 1e-3 / (T + self.ts)
        h = self.frequency_response(np.array([w]))[0] / (1j) ** self.order
        return float(-np.angle(h) / w)

    # ------------------------------------------------------------------ cost
    def cost(self, form: str | None = None) -> Cost:
        """Per-sample cost as counted in Table 3.4.

        ``form="direct"`` (3.19), direct form I: one multiplication per non-zero coefficient
        (``b_i`` and ``a_i``, i >= 1; the thesis' ``p_i/p_0``, ``q_i/p_0``), one addition
        fewer, the same number of coefficients stored, ``past_inputs`` = degree of b (r_Q),
        ``past_outputs`` = degree of a (r_P).  For the thesis' Example 3.6 this gives 7
        multiplications, 6 additions, 7 coefficients, 3 and 3 past values; for the first
        derivative of section 4.1.3 (q_3 = 0) 12, 11, 12, 6, 6.

        ``form="sos"`` (what :meth:`apply` and :meth:`to_c` run), transposed direct form II:
        per section one multiplication per non-zero coefficient among b0, b1, b2, a1, a2 and
        one addition fewer; its state variables (2 per section, 1 for a first-order one) are
        reported as ``past_outputs`` (``past_inputs = 0``): DF-II keeps no separate input
        history.

        Default: the active :attr:`form`.
        """
        form = self.form if form is None else form
        check_choice("form", form, FORMS)
        if form == "direct":
            nb = int(np.count_nonzero(self.b))
            na = int(np.count_nonzero(self.a[1:]))
            rq = int(np.flatnonzero(self.b)[-1]) if nb else 0
            rp = int(np.flatnonzero(self.a)[-1])
            return Cost(multiplications=nb + na, additions=max(nb + na - 1, 0),
                        coefficients=nb + na, past_inputs=rq, past_outputs=rp)
        mult = add = states = 0
        for row in self.sos:
            m = int(np.count_nonzero(row[[0, 1, 2, 4, 5]]))
            mult += m
            add += max(m - 1, 0)
            states += 2 if (row[2] != 0 or row[5] != 0) else (1 if (row[1] or row[4]) else 0)
        return Cost(multiplications=mult, additions=add, coefficients=mult, past_inputs=0,
                    past_outputs=states)

    # ------------------------------------------------------------------ streaming & export
    def stream(self, *, initial: str = "zero", nan_policy: str = "raise") -> IIRStream:
        """A sample-by-sample runner (:class:`IIRStream`); any chunking equals :meth:`apply`."""
        return IIRStream(self, initial=initial, nan_policy=nan_policy)

    def to_dict(self) -> dict:
        """JSON-ready dict (``type="iir"``): sections, direct form, zpk (complex numbers as
        ``[re, im]`` pairs), method, form and the parent design."""
        from .._format import FORMAT_VERSION

        def cplx(z):
            return None if z is None else [[float(v.real), float(v.imag)] for v in z]

        return {
            "type": "iir",
            "format_version": FORMAT_VERSION,
            "sos": [[float(v) for v in row] for row in self.sos],
            "b": [float(v) for v in self.b],
            "a": [float(v) for v in self.a],
            "ts": float(self.ts),
            "order": int(self.order),
            "delay": float(self.delay),
            "method": self.method,
            "prewarp": None if self.prewarp is None else float(self.prewarp),
            "form": self.form,
            "zeros": cplx(self.zeros),
            "poles": cplx(self.poles),
            "gain": None if self.gain is None else float(self.gain),
            "delay_steps": int(self.delay_steps),
            "differentiator": (None if self.differentiator is None
                               else self.differentiator.to_dict()),
        }

    @classmethod
    def from_dict(cls, d: dict) -> IIRFilter:
        """Rebuild from :meth:`to_dict` output (coefficients bit for bit).

        Every entry is checked before anything is allocated: ``sos`` at most
        ``orthodiff._format.LIMITS["sections"]`` rows of 6 finite numbers, ``b``, ``a``,
        ``zeros`` and ``poles`` no longer than the sections allow, ``order`` up to
        ``LIMITS["order"]``.  When the document holds a design and a method other than
        ``"custom"``, the filter is designed again (:func:`design_iir`) and ``sos``, ``b``,
        ``a`` and ``delay`` must agree to ``MISMATCH_RTOL`` (1e-6, relative to the largest
        coefficient; to ``ts`` for the delay), else ValueError (beyond ``REALISED_RTOL``,
        1e-9, an ``ExportMismatchWarning``).

        Warns
        -----
        UnstableIIRWarning
            If a pole of the loaded filter is on or outside the unit circle, as
            :meth:`orthodiff.Laguerre.to_iir` warns.

        Examples
        --------
        >>> import orthodiff as od
        >>> d = od.Laguerre(alpha=2, N=0, T=1e-2).to_iir(1e-3, order=1).to_dict()
        >>> d["sos"][0][0] *= 2
        >>> IIRFilter.from_dict(d)
        Traceback (most recent call last):
        ...
        ValueError: iir: the stored sos=... is not what the stored design realises ...
        """
        from .._format import (
            LIMITS,
            check_realised_arrays,
            check_type,
            get_int,
            get_matrix,
            get_number,
            get_str,
            get_vector,
        )
        from .._validation import warn
        from ..families.base import Differentiator

        check_type(d, "iir")
        nsec = LIMITS["sections"]
        ncoef = 2 * nsec + 1
        order = get_int(d, "order", "iir", 0, LIMITS["order"])

        def cplx(key):
            v = d.get(key)
            if v is None:
                return None
            # [] is a design without zeros (all poles), as to_dict writes it
            pairs = get_matrix(d, key, "iir", ncoef + order, 2, cols=2, empty=True)
            return pairs[:, 0] + 1j * pairs[:, 1]

        sos = get_matrix(d, "sos", "iir", nsec, 6, cols=6)
        ts = get_number(d, "ts", "iir")
        method = get_str(d, "method", "iir", (*METHODS, "custom"), "custom")
        parent = d.get("differentiator")
        design = None if parent is None else Differentiator.from_dict(parent)
        if design is not None and "method" not in d:
            raise ValueError('iir: a document with a differentiator needs its "method" (the '
                             'realisation is checked against the design; "custom" for data '
                             'that do not come from it)')
        f = cls(
            sos=sos,
            b=get_vector(d, "b", "iir", ncoef),
            a=get_vector(d, "a", "iir", ncoef),
            ts=ts, order=order, delay=get_number(d, "delay", "iir"), method=method,
            prewarp=get_number(d, "prewarp", "iir", None, none=True),
            form=get_str(d, "form", "iir", FORMS, "sos"),
            zeros=cplx("zeros"), poles=cplx("poles"),
            gain=get_number(d, "gain", "iir", None, none=True),
            delay_steps=get_int(d, "delay_steps", "iir", 0, ncoef, 0),
            differentiator=design,
        )
        if design is not None and method != "custom":
            hint = ('set "method": "custom" to load coefficients that do not come from the '
                    "design, or design the filter again")
            alpha, N = getattr(design, "alpha", None), design.N
            if design.family != "laguerre" or not float(alpha).is_integer() or alpha < 0:
                raise ValueError(f"iir: the stored design {design!r} has no IIR realisation "
                                 f"(a Laguerre design with integer alpha >= 0); {hint}")
            if int(alpha) + N + 1 != f.a.size - 1:  # checked before designing: cheap
                raise ValueError(
                    f"iir: the stored design has {int(alpha) + N + 1} poles (alpha + N + 1), "
                    f"the stored a has {f.a.size - 1}; {hint}")
            import warnings

            try:
                with warnings.catch_warnings():  # the design's warnings: see below
                    warnings.simplefilter("ignore")
                    g = design_iir(design, f.ts, order, method, f.prewarp)
            except (ValueError, ArithmeticError) as exc:  # OverflowError included
                raise ValueError(f"iir: the stored design cannot be realised: {exc}; "
                                 f"{hint}") from None
            pairs = [("sos", f.sos, g.sos, None), ("b", f.b, g.b, None), ("a", f.a, g.a, None),
                     ("delay", f.delay, g.delay, f.ts),
                     ("delay_steps", f.delay_steps, g.delay_steps, 1.0)]
            if f.gain is not None:
                pairs.append(("gain", f.gain, g.gain, None))
            for key in ("zeros", "poles"):  # compared as sets: sorted
                mine, theirs = getattr(f, key), getattr(g, key)
                if mine is not None:
                    pairs.append((key, np.sort_complex(mine), np.sort_complex(theirs), None))
            check_realised_arrays("iir", pairs, custom_hint=hint)
        # the largest pole magnitude of the active form (the stored poles if any)
        if f.poles is not None and f.poles.size:
            radius = float(np.max(np.abs(f.poles)))
        elif f.form == "sos":
            a1, a2 = f.sos[:, 4], f.sos[:, 5]
            disc = np.sqrt((a1 * a1 - 4 * a2).astype(complex))
            radius = float(np.max(np.abs(np.concatenate([-a1 + disc, -a1 - disc]))) / 2)
        else:  # Schur-Cohn step-down: O(n^2), where np.roots costs O(n^3) for n <= 1024
            radius, a = 0.0, f.a.copy()
            for m in range(a.size - 1, 0, -1):
                k = a[m]
                if not abs(k) < 1.0:
                    radius = math.nan  # a pole on or outside the unit circle
                    break
                a = (a[:m] - k * a[m:0:-1]) / (1.0 - k * k)
        if not radius < 1.0:
            size = "" if math.isnan(radius) else f"of magnitude {radius:.6g} "
            warn(f"the loaded IIR filter has a pole {size}on or outside the unit circle: the "
                 "discrete filter is unstable (its output grows without bound); design it "
                 "again with method='bilinear' or a smaller ts", UnstableIIRWarning)
        return f

    def to_c(self, name: str) -> dict[str, str]:
        """C99 sources of the active form: a cascade of transposed direct-form-II sections
        (one section of order ``filter_order`` for ``form="direct"``).

        The header declares ``name_state`` (``double z[NAME_NSEC][NAME_SECORDER]``),
        ``void name_init(name_state *s)`` (rest), ``void name_init_steady(name_state *s,
        double x0)`` (steady state of a constant input x0, as ``initial="steady"``) and
        ``double name_step(name_state *s, double x)``.  Same order of operations as
        :func:`scipy.signal.sosfilt` (form ``"sos"``) or :func:`scipy.signal.lfilter` (form
        ``"direct"``), as :meth:`apply` runs them; a NaN input propagates to all later
        outputs.

        >>> import orthodiff as od
        >>> src = od.Laguerre(alpha=5, N=0, T=2.8e-3).to_iir(1e-4, order=1).to_c("dlag")
        >>> "#define DLAG_NSEC 3" in src["dlag.h"], "#define DLAG_SECORDER 2" in src["dlag.h"]
        (True, True)
        """
        name = check_c_name(name)
        if self.form == "sos":
            secs = [(row[:3], row[3:]) for row in self.sos]
        else:
            secs = [(self.b, self.a)]
        return _df2t_c(name, secs, self._zi_unit(), self._describe(),
                       lfilter_order=self.form == "direct")

    def _describe(self) -> str:
        d = self.differentiator
        return (f"IIR differentiator of order {self.order}, ts = {self.ts!r} s, delay = "
                f"{self.delay!r} s, method = {self.method}, form = {self.form}; design: "
                f"{d!r}")

    def __repr__(self) -> str:
        return (
            f"IIRFilter(order={self.order}, ts={self.ts!r}, poles={self.filter_order}, "
            f"sections={self.n_sections}, delay={self.delay!r} ({self.delay_samples:.4g} "
            f"samples), method={self.method!r}, form={self.form!r})"
        )


# ---------------------------------------------------------------------- streaming


class IIRStream:
    """Sample-by-sample runner of an :class:`IIRFilter` (transposed direct form II state).

    :meth:`step` runs the sections in pure Python with the arithmetic of
    :func:`scipy.signal.sosfilt`; :meth:`process` calls ``sosfilt`` (or ``lfilter``) with the
    carried state.  Any chunking reproduces :meth:`IIRFilter.apply` with the same ``initial``
    and ``nan_policy``.

    Parameters
    ----------
    filt : IIRFilter
        The filter to run (its active :attr:`~IIRFilter.form`).
    initial : {"zero", "steady"}
        ``"steady"``: the state is set from the first sample seen after creation or
        :meth:`reset`.
    nan_policy : {"raise", "propagate"}
        ``"raise"``: a non-finite sample raises ``ValueError`` naming its sample number
        (state unchanged); ``"propagate"``: it and every later output are NaN until
        :meth:`reset`.

    Attributes
    ----------
    samples_seen : int
        Samples consumed since creation or the last :meth:`reset` (the sample numbers of the
        error messages count from there).

    Notes
    -----
    Samples follow the rule of every stream (:func:`orthodiff._validation.check_sample`): a
    real number; str, bytes, bool, None and complex are a ``TypeError``.

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> f = od.Laguerre(alpha=2, N=0, T=1e-2).to_iir(1e-3, order=1)
    >>> y = np.sin(np.arange(50) * 1e-2)
    >>> s = f.stream()
    >>> out = np.concatenate([s.process(y[:20]), [s.step(y[20])], s.process(y[21:])])
    >>> bool(np.allclose(out, f.apply(y), rtol=0, atol=1e-12))
    True
    """

    def __init__(self, filt: IIRFilter, *, initial: str = "zero", nan_policy: str = "raise"):
        check_choice("initial", initial, INITIAL)
        check_choice("nan_policy", nan_policy, NAN_POLICIES)
        self.filter = filt
        self.initial = initial
        self.nan_policy = nan_policy
        if filt.form == "sos":
            self._secs = [(list(map(float, r[:3])), list(map(float, r[3:]))) for r in filt.sos]
        else:
            self._secs = [(list(map(float, filt.b)), list(map(float, filt.a)))]
        # pad b and a of each section to the same length
        self._secs = [_pad_ba(b, a) for b, a in self._secs]
        self._unit = filt._zi_unit()
        self._lf = filt.form == "direct"
        self.reset()

    def reset(self, x0: float | None = None) -> None:
        """Back to rest (``initial="zero"``), or to the steady state of the constant ``x0``
        if given; with ``initial="steady"`` and no ``x0`` the next sample sets the state."""
        self._poisoned = False
        self._pending = self.initial == "steady" and x0 is None
        self.samples_seen = 0
        self._set_state(0.0 if x0 is None else check_real("x0", x0))

    def _set_state(self, x0: float) -> None:
        with np.errstate(over="ignore"):  # beyond float64: the step or chunk refuses it
            u = np.asarray(self._unit, dtype=float) * x0
        if self.filter.form == "sos":
            self._z = [list(map(float, row)) for row in u]
        else:
            self._z = [list(map(float, u))]

    @property
    def state(self) -> np.ndarray:
        """The DF-II-transposed state (``zi`` of sosfilt / lfilter)."""
        z = np.array(self._z, dtype=float)
        return z if self.filter.form == "sos" else z[0]

    def step(self, x) -> float:
        """Consume one sample, return the estimate (state unchanged on any error)."""
        x = check_sample(x, self.samples_seen, nan_policy=self.nan_policy)
        if not math.isfinite(x):
            self._poisoned = True
        if self._poisoned:
            self.samples_seen += 1
            return math.nan
        saved = (self._pending, self._z)
        if self._pending:
            self._set_state(x)
            self._pending = False
        x0 = x
        if self._lf:  # scipy.signal.lfilter's order of operations
            b, a = self._secs[0]
            z = list(self._z[0])
            m = len(z)
            y = z[0] + b[0] * x
            for i in range(m - 1):
                z[i] = z[i + 1] + x * b[i + 1] - y * a[i + 1]
            z[m - 1] = x * b[m] - y * a[m]
            new = [z]
        else:
            new = []
            for (b, a), z in zip(self._secs, self._z):  # scipy.signal.sosfilt's
                y = b[0] * x + z[0]
                new.append([b[1] * x - a[1] * y + z[1], b[2] * x - a[2] * y])
                x = y
            y = x
        if not math.isfinite(y):  # finite sample, overflowing output: keep the old state
            self._pending, self._z = saved
            check_output_finite(np.array([y]), np.array([x0]), self.filter, what="x")
        self._z = new
        self.samples_seen += 1
        return y

    def process(self, chunk) -> np.ndarray:
        """Consume a 1-D chunk of real samples, return its estimates (state unchanged on any
        error)."""
        x = check_chunk(chunk, self.samples_seen, nan_policy=self.nan_policy)
        if x.size == 0:
            return np.zeros(0)
        out = np.full(x.size, np.nan)
        if self._poisoned:
            self.samples_seen += x.size
            return out
        bad = ~np.isfinite(x)
        if bad.any():
            first = int(np.flatnonzero(bad)[0])
            good = x[:first]
            if good.size:
                out[:first] = self.process(good)
            self._poisoned = True
            self.samples_seen += x.size - first
            return out
        pending = self._pending
        if pending:
            self._set_state(float(x[0]))
        zi = self.state
        y, zf = self.filter._run(x, zi)
        try:
            check_output_finite(y, x, self.filter, what="chunk")
        except ValueError:
            if pending:
                self._set_state(0.0)
            raise
        self._pending = False
        if self.filter.form == "sos":
            self._z = [list(map(float, row)) for row in zf]
        else:
            self._z = [list(map(float, zf))]
        self.samples_seen += x.size
        return y

    def __repr__(self) -> str:
        return f"IIRStream({self.filter!r}, initial={self.initial!r})"


def _pad_ba(b, a):
    m = max(len(b), len(a)) - 1
    b = list(b) + [0.0] * (m + 1 - len(b))
    a = list(a) + [0.0] * (m + 1 - len(a))
    return b, a


# ---------------------------------------------------------------------- C export




def _df2t_c(name: str, secs, zi_unit, info: str, lfilter_order: bool = False) -> dict[str, str]:
    secs = [_pad_ba(list(map(float, b)), list(map(float, a))) for b, a in secs]
    order = max(len(b) - 1 for b, _ in secs)
    secs = [(b + [0.0] * (order + 1 - len(b)), a + [0.0] * (order + 1 - len(a)))
            for b, a in secs]
    zi = np.asarray(zi_unit, dtype=float).reshape(len(secs), order)
    M = name.upper()
    ns = len(secs)
    info = c_comment(info)
    if lfilter_order:  # the order of operations of scipy.signal.lfilter
        body = f"""        double y = z[0] + b[0] * x;
        for (j = 0; j < {M}_SECORDER - 1; ++j) {{
            z[j] = z[j + 1] + x * b[j + 1] - y * a[j + 1];
        }}
        z[{M}_SECORDER - 1] = x * b[{M}_SECORDER] - y * a[{M}_SECORDER];"""
    else:  # that of scipy.signal.sosfilt
        body = f"""        double y = b[0] * x + z[0];
        for (j = 0; j < {M}_SECORDER - 1; ++j) {{
            z[j] = b[j + 1] * x - a[j + 1] * y + z[j + 1];
        }}
        z[{M}_SECORDER - 1] = b[{M}_SECORDER] * x - a[{M}_SECORDER] * y;"""
    if lfilter_order:
        form = (f"One transposed direct-form-II section of order {order} (the direct form;\n"
                " * the arithmetic of scipy.signal.lfilter)")
        zi_note = "scipy.signal.lfilter_zi"
    else:
        form = (f"Cascade of {ns} transposed direct-form-II section(s) of order {order}\n"
                " * (the arithmetic of scipy.signal.sosfilt)")
        zi_note = "scipy.signal.sosfilt_zi"
    h = f"""/* {name}.h - generated by orthodiff. C99, double precision.
 * {info}
 * {form}.  Per step: at most {ns * (2 * order + 1)}
 * multiplications and {ns * 2 * order} additions; state: {ns * order} doubles.
 * {name}_init: rest; {name}_init_steady: steady state of the constant input x0.
 */
#ifndef {M}_H
#define {M}_H

#ifdef __cplusplus
extern "C" {{
#endif

#define {M}_NSEC {ns}
#define {M}_SECORDER {order}

typedef struct {{
    double z[{M}_NSEC][{M}_SECORDER];
}} {name}_state;

void {name}_init({name}_state *s);
void {name}_init_steady({name}_state *s, double x0);
double {name}_step({name}_state *s, double x);

#ifdef __cplusplus
}}
#endif

#endif /* {M}_H */
"""
    brows = ",\n".join("    {" + ", ".join(c_double(v) for v in b) + "}" for b, _ in secs)
    arows = ",\n".join("    {" + ", ".join(c_double(v) for v in a) + "}" for _, a in secs)
    zrows = ",\n".join("    {" + ", ".join(c_double(v) for v in row) + "}" for row in zi)
    c = f"""/* {name}.c - generated by orthodiff; see {name}.h. C99. */
#include "{name}.h"

static const double {name}_b[{M}_NSEC][{M}_SECORDER + 1] = {{
{brows}
}};
static const double {name}_a[{M}_NSEC][{M}_SECORDER + 1] = {{
{arows}
}};
/* state for a unit constant input ({zi_note}) */
static const double {name}_zi[{M}_NSEC][{M}_SECORDER] = {{
{zrows}
}};

void {name}_init({name}_state *s)
{{
    int i, j;
    for (i = 0; i < {M}_NSEC; ++i) {{
        for (j = 0; j < {M}_SECORDER; ++j) {{
            s->z[i][j] = 0.0;
        }}
    }}
}}

void {name}_init_steady({name}_state *s, double x0)
{{
    int i, j;
    for (i = 0; i < {M}_NSEC; ++i) {{
        for (j = 0; j < {M}_SECORDER; ++j) {{
            s->z[i][j] = {name}_zi[i][j] * x0;
        }}
    }}
}}

double {name}_step({name}_state *s, double x)
{{
    int i, j;
    for (i = 0; i < {M}_NSEC; ++i) {{
        const double *b = {name}_b[i];
        const double *a = {name}_a[i];
        double *z = s->z[i];
{body}
        x = y;
    }}
    return x;
}}
"""
    return {f"{name}.h": h, f"{name}.c": c}
