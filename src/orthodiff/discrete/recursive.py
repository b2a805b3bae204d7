"""Recursive realisation of Jacobi differentiators in exact integer arithmetic (thesis 3.2.3).

Why a recursion exists
----------------------
For integer ``alpha`` and ``beta`` the n-th derivative of a Jacobi kernel is, on its window,
a polynomial of degree ``r = alpha + beta + N - n`` in the lag.  The mid-point rule samples it at
``(k + 1/2) ts``, so the FIR taps ``w_k`` (k = 0..L-1) are a polynomial of degree r in the tap
index k.  The normalisation ``normalize="poly"`` (or ``"doe"``) adds the minimum-norm correction
that lies in the span of the exactness conditions, i.e. a polynomial of degree ``order`` (or the
degree of exactness) in k; ``"moment"`` scales.  The corrected taps are therefore still a
polynomial in k, of degree ``max(r, correction degree)``.

Multiplying ``H(z) = sum_k w_k z^-k`` by ``(1 - z^-1)^p`` with ``p = degree + 1`` annihilates the
polynomial except at the two window ends: the numerator ``C(z) = (1 - z^-1)^p H(z)`` has
non-zero coefficients only at the lags ``0..p-1`` and ``L..L+p-1``.  The filter is then
``H(z) = C(z) / (1 - z^-1)^p``: a short FIR followed by ``p`` accumulators.  The per-sample cost
does not depend on the window length L (only the delay line of past inputs does).

Why integers
------------
The accumulators have poles at ``z = 1``; in floating point every rounding error is integrated
``p`` times and the output drifts without bound.  In integer arithmetic there is no rounding:
each accumulator state equals, exactly, the output of the FIR filter
``(1 - z^-1)^(p-m) H(z)`` (m = 1..p) applied to the input since the start, so it is bounded by
the l1 norm of that FIR times the largest input.  These bounds are computed (exact Python
integers) before anything runs; the realisation refuses to exist if they exceed the chosen word.
With all states inside the word, numpy ``int64`` and C ``int64_t`` give bit-identical results
and there is no drift, ever: the output at sample k depends only on the last L inputs.

Quantisation
------------
The integer taps ``Q_k`` must themselves be a polynomial of degree ``<= p - 1`` in k (otherwise
``(1 - z^-1)^p`` does not cancel and the recursion is not FIR).  An integer sequence that is a
polynomial is an integer combination of the binomials ``binom(k, j)``.  Rounding each tap
separately would destroy the structure, so the taps are rounded *as a polynomial*: Babai's
nearest-plane rounding in the binomial basis, whose Gram-Schmidt vectors are the discrete
Chebyshev (Gram) polynomials of the window (the thesis' "approximation ... using discrete
Chebyshev polynomials").  The error vector is a combination ``sum_j d_j b_j*`` with
``|d_j| <= 1/2`` of those orthogonal polynomials; the top one is removed by choosing the output
scale so that the leading coefficient is exactly an integer.  Hence the a-priori bound

    ||Q / lambda - w||_2 <= (1/2) sqrt(sum_{j < degree} ||b_j*||^2) / lambda,

with ``lambda = 2^bits / 2^ceil(log2 max|w|)`` up to the leading-coefficient adjustment.  The
bound is stored on the object (:attr:`RecursiveJacobi.quantization_bound`);
:meth:`RecursiveJacobi.tap_error` measures the realised error against the float taps.

For (anti)symmetric taps (alpha = beta, N = 0) half the target is rounded and the mirror
image added: the integer taps are then exactly (anti)symmetric, so the two window ends share
their multipliers (Example 3.7).  The error is the half's error plus its mirror image: the
Gram polynomial ``b_j*`` has the parity ``(-1)^j``, so the components of the other parity
cancel and the others double, ``||Q / lambda - w||_2 <= sqrt(sum_{j < degree, (-1)^j = s}
||b_j*||^2) / lambda`` for the symmetry sign ``s``.  A common
factor of the integer taps is divided out (it would only cost state bits).

The integers
------------
The input is quantised to ``input_bits``-bit signed counts (ADC counts): give integer counts
(``lsb=None``) or floats with a quantisation step ``lsb`` (``counts = rint(y / lsb)``).  The
integer output ``Y_k = sum_i Q_i X_{k-i}`` is exact; the float output is ``Y_k * scale * lsb``.

Examples
--------
>>> import numpy as np, orthodiff as od
>>> d = od.Jacobi(alpha=1, beta=1, N=0, T=20e-3)
>>> f = d.to_recursive(1e-3, order=1, bits=20)
>>> f.degree, f.integrators, sorted(f.numerator)
(1, 2, [0, 1, 20, 21])
>>> x = np.arange(200) * 7                      # a ramp in ADC counts
>>> y = f.apply(x)                               # 7 counts per 1 ms: 7000 counts/s
>>> round(float(y[-1]), 6)
7000.0
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from fractions import Fraction
from typing import TYPE_CHECKING

import numpy as np

from .._format import register
from .._validation import (
    ORDER_NOT_GIVEN,
    OrthodiffWarning,
    as_signal,
    check_axis,
    check_choice,
    check_chunk,
    check_int,
    check_order,
    check_positive,
    check_sample,
    order_or_default,
)
from .base import (
    Cost,
    DiscreteFilter,
    check_signal_shape,
    chunk_nonfinite_error,
    signal_apply,
)

if TYPE_CHECKING:  # pragma: no cover
    from ..families.base import Differentiator
    from .fir import FIRFilter

__all__ = [
    "QuantisationWarning",
    "QuantizationWarning",
    "RecursiveJacobi",
    "RecursiveStream",
    "StateOverflowError",
    "MAX_RECURSIVE_TAPS",
    "design_recursive",
    "thesis_recursive_cost",
]

NAN_POLICIES = ("raise", "propagate")
MAX_STATE_BITS = 64


class QuantizationWarning(OrthodiffWarning):
    """The quantized taps deviate noticeably (> 1 % in l2) from the FIR taps: too few bits.

    Issued by :func:`design_recursive` (``d.to_recursive``) after rounding.
    ``QuantisationWarning`` is the same class under its deprecated spelling.

    Examples
    --------
    Three fractional bits leave a 10-tap, degree-3 polynomial 59 % off:

    >>> import warnings, orthodiff as od
    >>> d = od.Jacobi(alpha=2, beta=2, N=0, T=10e-3)
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     f = d.to_recursive(1e-3, order=1, bits=3)
    >>> caught[0].category is QuantizationWarning is QuantisationWarning
    True
    >>> print(caught[0].message)
    bits=3 leaves a relative tap error of 0.586 (l2): the window of 10 taps and degree 3 need
    more bits for an accurate integer polynomial
    >>> f.integer_taps
    (9, 7, 5, 3, 1, -1, -3, -5, -7, -9)
    """


#: Deprecated spelling of :class:`QuantizationWarning` (the same class), kept for one release.
QuantisationWarning = QuantizationWarning


class StateOverflowError(ValueError):
    """The proven bound of a recursion state exceeds the chosen integer word (raised before any
    data is processed).

    A ``ValueError``, so the house rule "bad input is a ValueError" holds.

    Examples
    --------
    >>> import orthodiff as od
    >>> d = od.Jacobi(alpha=2, beta=2, N=0, T=10e-3)
    >>> d.to_recursive(1e-3, order=1, bits=20, state_bits=16)
    Traceback (most recent call last):
    ...
    orthodiff.discrete.recursive.StateOverflowError: the recursion state needs 39 bits ...
    """


# ---------------------------------------------------------------------- integer helpers


def _poly_order(q: list[int]) -> int:
    """Smallest p with (forward difference)^p q == 0: the sequence is a polynomial of degree
    p - 1 in its index (p = len(q) for a general sequence, 0 for all zeros)."""
    d = list(q)
    p = 0
    while d and any(d):
        d = [b - a for a, b in zip(d[:-1], d[1:])]
        p += 1
    return p


def _times_one_minus_z(q: list[int], p: int) -> list[int]:
    """Coefficients of (1 - z^-1)^p * sum_k q_k z^-k (length len(q) + p), exact."""
    c = list(q)
    for _ in range(p):
        c = [a - b for a, b in zip(c + [0], [0] + c)]
    return c


def _binomial_gram(L: int, d: int) -> list[list[int]]:
    """G[a][b] = sum_{k=0}^{L-1} binom(k, a) binom(k, b), exactly.

    Uses binom(k,a) binom(k,b) = sum_{m=max(a,b)}^{a+b} binom(m,a) binom(a, m-b) binom(k,m) and
    sum_{k<L} binom(k, m) = binom(L, m+1).
    """
    G = [[0] * (d + 1) for _ in range(d + 1)]
    for a in range(d + 1):
        for b in range(a + 1):
            s = 0
            for m in range(max(a, b), a + b + 1):
                s += math.comb(m, a) * math.comb(a, m - b) * math.comb(L, m + 1)
            G[a][b] = G[b][a] = s
    return G


def quantize_polynomial_taps(taps, degree: int, bits: int, *, exact_leading: bool = True):
    """Round real taps, a polynomial of ``degree`` in the tap index, to integer taps that are
    again a polynomial of at most that degree.

    Parameters
    ----------
    taps : array_like
        Real taps ``w_k``, k = 0..L-1.
    degree : int
        Polynomial degree of the taps in k.
    bits : int
        Fractional bits: the target is ``lambda0 * w`` with ``lambda0 = 2^bits / 2^e``,
        ``2^e`` the smallest power of two >= max|w| (so ``|target| <= 2^bits``).
    exact_leading : bool
        Adjust the scale so that the leading (highest Gram-Schmidt) coefficient needs no
        rounding (removes the largest error component).

    Returns
    -------
    q : list of int
        Integer taps ``Q_k``.
    lam : Fraction
        Realised scale: ``Q_k ~ lam * w_k``.
    gs_norm2 : list of Fraction
        Squared norms ``||b_j*||^2`` of the Gram-Schmidt (discrete Chebyshev) vectors of the
        binomial basis; the a-priori l2 error of ``Q - lam w`` is at most
        ``sqrt(sum over rounded j of ||b_j*||^2) / 2``.
    rounded : list of int
        The indices j whose coefficient was rounded.

    Examples
    --------
    >>> q, lam, _, _ = quantize_polynomial_taps([3.0, 1.0, -1.0, -3.0], 1, 4)
    >>> q, float(lam)
    ([12, 4, -4, -12], 4.0)
    """
    w = np.asarray(taps, dtype=np.float64).ravel()
    L = int(w.size)
    degree = int(degree)
    if not np.all(np.isfinite(w)):
        raise ValueError("taps must be finite")
    wmax = float(np.max(np.abs(w)))
    if wmax == 0.0:
        raise ValueError("taps are all zero; nothing to quantise")
    degree = min(degree, L - 1)
    e = math.frexp(wmax)[1]  # wmax < 2^e
    lam0 = Fraction(2) ** (bits - e)
    # exact inner products t_j = <w, binom(., j)> (floats are dyadic rationals)
    ratios = [float(v).as_integer_ratio() for v in w]
    den = max(r[1] for r in ratios)
    W = [n * (den // dd) for n, dd in ratios]
    binoms = [[math.comb(k, j) for k in range(L)] for j in range(degree + 1)]
    t = [Fraction(sum(a * b for a, b in zip(W, binoms[j])), den) for j in range(degree + 1)]
    G = _binomial_gram(L, degree)
    # Gram-Schmidt in coefficient space: b_j* = sum_l R[j][l] b_l
    R: list[list[Fraction]] = []
    N: list[Fraction] = []
    for j in range(degree + 1):
        rj = [Fraction(0)] * (degree + 1)
        rj[j] = Fraction(1)
        for i in range(j):
            mu = sum((G[j][l] * R[i][l] for l in range(i + 1)), Fraction(0)) / N[i]
            for l in range(i + 1):
                rj[l] -= mu * R[i][l]
        nj = sum(
            (rj[a] * G[a][b] * rj[b] for a in range(j + 1) for b in range(j + 1)), Fraction(0)
        )
        R.append(rj)
        N.append(nj)
    # <w, b_j*> and <b_l, b_j*>
    wproj = [sum((R[j][l] * t[l] for l in range(j + 1)), Fraction(0)) for j in range(degree + 1)]
    lam = lam0
    A = [0] * (degree + 1)
    rounded = []
    for j in range(degree, -1, -1):
        acc = lam * wproj[j]
        for l in range(j + 1, degree + 1):
            if A[l]:
                acc -= A[l] * sum((G[l][m] * R[j][m] for m in range(j + 1)), Fraction(0))
        c = acc / N[j]
        if j == degree and exact_leading and round(c) != 0 and degree > 0:
            A[j] = int(round(c))
            lam = lam * A[j] / c  # c is now exactly the integer A[j]
            continue
        A[j] = int(round(c))
        rounded.append(j)
    q = [sum(A[j] * binoms[j][k] for j in range(degree + 1)) for k in range(L)]
    return q, lam, N, rounded


# ---------------------------------------------------------------------- the vectorised kernel
#
# The recursion runs in int64 arithmetic, which is exact modulo 2^64: every operation of the
# numerator and of the accumulators is a ring operation (sums and products by integer
# constants), so the integer output is right modulo 2^64 whatever the intermediate values do,
# and it is right, exactly, because it fits (|Y| <= state_bound < 2^63): the CIC principle.
# (With state_bits=64 no state even wraps: the proven bound keeps each inside int64.)
#
# Speed comes from doing in numpy what numpy does fast:
#
# - the numerator (2p taps on the small input counts) as float64 matrix products of blocks of
#   samples: the integer coefficients are split into "limbs" of b bits so that every product
#   and every partial sum is an integer below 2^53 (exact in float64 in any summation
#   order); the limbs are recombined in int64;
# - each accumulator as a prefix sum in a transposed layout: R rows of consecutive samples per
#   column, the prefix down the rows as R - 1 vector additions across all columns, then the
#   carries of the columns (the cumulative sum of the last row) added to the columns after.
#
# Both run on chunks that stay in the cache (2^17 samples for the prefix sums, 2^14 for the
# products, small enough for one BLAS thread: threads only wait for each other here).

_ROWS = 16  # rows of the transposed prefix-sum layout (samples per column)
_CHUNK = 2**17  # samples per chunk of the long-row kernel (1 MB of int64: in the cache)
_LONG = 4096  # rows of at least this many samples take the long-row kernel
_GEMM_ROWS = 8  # samples per block row of the numerator matrix products
_GEMM_WORK = 262144  # m * n * k of one product: small enough for a single BLAS thread


def _limb_plan(nz: dict, input_bits: int):
    """The float64 block matrices of the numerator, or None if the input word is too wide for
    exact float64 products (then the numerator runs in int64)."""
    R = _GEMM_ROWS
    nterm = len(nz)
    # |limb| <= 2^(b-1), |X| <= 2^(input_bits-1), at most nterm products per output
    b = 55 - input_bits - max(1, (nterm - 1).bit_length()) - 1
    if b < 12:
        return None
    cmax = max(abs(v) for v in nz.values())
    nl = 1
    while cmax >= 2 ** (nl * b - 1):
        nl += 1
    lags = sorted(nz)
    groups, run = [], []
    for j in lags:
        if run and j - run[0] >= R:
            groups.append(run)
            run = []
        run.append(j)
    groups.append(run)
    views = []
    for g in groups:
        base, span = g[0], g[-1] - g[0]
        nv = -(-(R + span) // R)
        M = np.zeros((nv * R, nl, R))
        for j in g:
            digits, v = [], nz[j]
            for _ in range(nl):  # balanced base-2^b digits, |digit| <= 2^(b-1)
                d = v & ((1 << b) - 1)
                if d >= 1 << (b - 1):
                    d -= 1 << b
                digits.append(d)
                v = (v - d) >> b
            for r in range(R):
                M[r - (j - base) + span, :, r] = digits
        for k in range(nv):
            views.append((-base - span + k * R,
                          np.ascontiguousarray(M[k * R:(k + 1) * R].reshape(R, nl * R))))
    return b, nl, tuple(views)


def _numerator_gemm(plan, xf: np.ndarray, D: int, n: int, out: np.ndarray) -> None:
    """Numerator outputs (into the int64 ``out``, length n) of the counts ``xf`` (float64, D
    history samples then the n samples, then at least _GEMM_ROWS zeros), n a multiple of
    _GEMM_ROWS."""
    b, nl, views = plan
    R = _GEMM_ROWS
    C = n // R
    cg = max(1, _GEMM_WORK // (nl * R * R))
    v = out.reshape(C, R)
    P = np.empty((min(cg, C), nl * R))
    tmp = np.empty_like(P)
    digit = np.empty((min(cg, C), R), dtype=np.int64)
    shift = np.int64(1 << b)
    for c0 in range(0, C, cg):
        cc = min(cg, C - c0)
        Pv, tv = P[:cc], tmp[:cc]
        for i, (o, M) in enumerate(views):
            s = D + c0 * R + o
            E = xf[s:s + cc * R].reshape(cc, R)
            if i == 0:
                np.matmul(E, M, out=Pv)
            else:
                np.matmul(E, M, out=tv)
                Pv += tv
        dst = v[c0:c0 + cc]
        np.copyto(dst, Pv[:, (nl - 1) * R:], casting="unsafe")
        for l in range(nl - 2, -1, -1):
            dst *= shift  # wraps modulo 2^64: exact where it matters
            np.copyto(digit[:cc], Pv[:, l * R:(l + 1) * R], casting="unsafe")
            dst += digit[:cc]


def _numerator_int(nz: dict, ext: np.ndarray, D: int, n: int) -> np.ndarray:
    """Numerator outputs of int64 counts ``ext`` (..., D + n): one vector multiply-add per
    non-zero lag, over every row at once."""
    v = np.zeros(ext.shape[:-1] + (n,), dtype=np.int64)
    t = np.empty_like(v)
    for j, cj in nz.items():
        np.multiply(ext[..., D - j:D - j + n], np.int64(cj), out=t)
        v += t
    return v


def _prefix_long(v: np.ndarray, acc: np.ndarray) -> None:
    """p nested prefix sums of the 1-D int64 ``v`` in place, starting from the states ``acc``
    (int64, length p, updated in place): the transposed layout of the module comment."""
    R = _ROWS
    n = v.size
    head = n - n % R
    T = np.empty((R, min(_CHUNK, head) // R), dtype=np.int64)
    for s in range(0, head, _CHUNK):
        k = min(_CHUNK, head - s)
        Tv = T[:, :k // R]
        np.copyto(Tv, v[s:s + k].reshape(-1, R).T)
        carry = np.empty(Tv.shape[1], dtype=np.int64)
        for m in range(acc.size):
            Tv[0, 0] += acc[m]
            for r in range(1, R):
                np.add(Tv[r], Tv[r - 1], out=Tv[r])
            # carry[c]: the end of column c - 1, added to every row of column c (a whole
            # contiguous block is faster than the slice of columns 1..)
            np.cumsum(Tv[R - 1, :-1], out=carry[1:])
            carry[0] = 0
            acc[m] = carry[-1] + Tv[R - 1, -1]
            Tv += carry
        np.copyto(v[s:s + k].reshape(-1, R), Tv.T)
    if head < n:
        _prefix_rows(v[None, head:], acc[None])


def _prefix_rows(v: np.ndarray, acc: np.ndarray) -> None:
    """p nested prefix sums of int64 ``v`` (rows, n) along the last axis in place, from the
    states ``acc`` (rows, p; updated in place)."""
    for m in range(acc.shape[-1]):
        np.cumsum(v, axis=-1, out=v)
        v += acc[:, m:m + 1]
        acc[:, m] = v[:, -1]


def _window_hit(bad: np.ndarray, L: int, last=None) -> np.ndarray:
    """Outputs whose window of L samples holds a marked sample: ``bad`` (..., n) along the
    last axis; ``last`` (...,) the index of the latest mark before the chunk (relative to it,
    negative; None: none)."""
    cs = np.cumsum(bad, axis=-1, dtype=np.int64)
    win = cs.copy()
    win[..., L:] -= cs[..., :-L]
    hit = win > 0
    if last is not None:
        hit |= np.arange(bad.shape[-1]) - last[..., None] < L
    return hit


# ---------------------------------------------------------------------- the filter


@register("recursive")
@dataclass(frozen=True, eq=False)
class RecursiveJacobi(DiscreteFilter):
    """Exact-integer recursive realisation of an FIR filter whose integer taps are a polynomial
    in the tap index (thesis 3.2.3): ``(1 - z^-1)^p`` numerator with taps at the window ends,
    then ``p`` integer accumulators.

    Build it with :meth:`orthodiff.Jacobi.to_recursive` (or :func:`design_recursive`).  The
    integer output ``Y_k = sum_i integer_taps[i] * X_{k-i}`` (X: input counts) is computed
    exactly; :meth:`apply` returns ``Y_k * scale * lsb``, which estimates
    ``y^(order)(t_k - delay)``.

    Initialisation: the recursion starts from zero states at the first sample, as if all
    samples before it were zero.  Because the recursion is exactly the FIR filter of the
    zero-padded input, every output from index ``window - 1`` on (a full window of real
    samples) is exact; the first ``window - 1`` outputs of :meth:`apply` are NaN like
    :meth:`FIRFilter.apply`.  (:meth:`apply_counts` returns them too: they are the FIR output
    of the zero-padded signal.)

    Attributes
    ----------
    integer_taps : tuple of int
        Quantised taps ``Q_k`` (newest sample first), a polynomial of degree ``degree`` in k.
    scale : float
        Output scale per count: the quantised FIR taps are ``integer_taps * scale``.
    ts, order, delay : float, int, float
        As for :class:`FIRFilter` (delay in seconds, mid-point half sample included).
    input_bits : int
        Signed width of the input counts: ``-2^(input_bits-1) <= X < 2^(input_bits-1)``.
    lsb : float or None
        Quantisation step for float input (``X = rint(y / lsb)``); ``None``: the input must be
        integer counts and the output is per count.
    state_bits : int or None
        Integer word of the states (<= 64: numpy int64 / C int64_t, checked against the proven
        bound at construction); ``None``: unbounded Python integers (object arrays, slow).
    bits : int or None
        Fractional bits the taps were quantised with (information).
    method, normalize : str
        Discretisation of the parent FIR filter.
    differentiator : Differentiator or None
        The realised continuous design.
    quantization_bound : float or None
        A-priori bound of ``||integer_taps - taps / scale||_2`` (integer-tap units) from the
        polynomial rounding, if the taps were quantised by :func:`design_recursive`.

    Raises
    ------
    ValueError
        If the taps are not integers or all zero, an argument breaks its rule, or
        (:class:`StateOverflowError`) the proven state bound needs more than ``state_bits``.

    Examples
    --------
    Any integer taps that are a polynomial in k run as a recursion; these four (degree 1)
    need two accumulators and four numerator coefficients, at lags 0, 1, 4 and 5:

    >>> import numpy as np
    >>> f = RecursiveJacobi(integer_taps=(3, 1, -1, -3), scale=100.0, ts=1e-3, order=1,
    ...                     delay=1.5e-3)
    >>> f.degree, f.integrators, f.numerator, f.required_state_bits
    (1, 2, {0: 3, 1: -5, 4: 5, 5: -3}, 21)
    >>> x = np.array([0, 5, 10, 15, 20, 25])       # a ramp of 5 counts per sample
    >>> f.apply_counts(x), f.fir_counts(x)           # the recursion is the FIR filter, exactly
    (array([ 0, 15, 35, 50, 50, 50]), array([ 0, 15, 35, 50, 50, 50]))
    >>> f.apply(x)                                   # 5 counts / 1 ms, after the warm-up
    array([  nan,   nan,   nan, 5000., 5000., 5000.])
    """

    integer_taps: tuple
    scale: float
    ts: float
    order: int
    delay: float
    input_bits: int = 16
    lsb: float | None = None
    state_bits: int | None = 64
    bits: int | None = None
    method: str = "custom"
    normalize: str | None = None
    differentiator: Differentiator | None = field(default=None, repr=False)
    quantization_bound: float | None = field(default=None, repr=False)

    def __post_init__(self):
        q = []
        for v in np.asarray(self.integer_taps, dtype=object).ravel():
            if isinstance(v, (bool, np.bool_)):
                raise ValueError("integer_taps must be integers, got a bool")
            if isinstance(v, (int, np.integer)):
                q.append(int(v))
            elif isinstance(v, (float, np.floating)) and float(v).is_integer():
                q.append(int(v))
            else:
                raise ValueError(f"integer_taps must be integers, got {v!r}")
        if not q:
            raise ValueError("integer_taps must not be empty")
        if not any(q):
            raise ValueError("integer_taps are all zero (too few bits?)")
        object.__setattr__(self, "integer_taps", tuple(q))
        object.__setattr__(self, "scale", check_positive("scale", self.scale))
        object.__setattr__(self, "ts", check_positive("ts", self.ts))
        object.__setattr__(self, "order", check_order(self.order))
        object.__setattr__(self, "delay", float(self.delay))
        object.__setattr__(self, "input_bits", check_int("input_bits", self.input_bits, 2))
        if self.input_bits > 63:
            raise ValueError(f"input_bits={self.input_bits!r} must be <= 63")
        if self.lsb is not None:
            object.__setattr__(self, "lsb", check_positive("lsb", self.lsb))
        if self.state_bits is not None:
            sb = check_int("state_bits", self.state_bits, 8)
            if sb > MAX_STATE_BITS:
                raise ValueError(
                    f"state_bits={sb!r} must be <= {MAX_STATE_BITS} (numpy int64 / int64_t); "
                    "pass state_bits=None for unbounded Python integers"
                )
        L = len(q)
        p = _poly_order(q)
        c = _times_one_minus_z(q, p)
        # bounds: state after m accumulators = FIR h_m = (1 - z^-1)^(p-m) H applied to the input
        norms = []
        h = list(c)
        for m in range(p + 1):
            norms.append(sum(abs(v) for v in h))
            if m < p:
                acc = 0
                for i, v in enumerate(h):
                    acc += v
                    h[i] = acc
        if h[:L] != q or any(h[L:]):  # pragma: no cover - algebraic identity
            raise AssertionError("accumulating the numerator did not give the taps back")
        xmax = 2 ** (self.input_bits - 1)
        bound = max(norms) * xmax
        need = bound.bit_length() + 1
        if self.state_bits is not None and need > self.state_bits:
            raise StateOverflowError(
                f"the recursion state needs {need} bits (largest |state| <= {bound} for "
                f"input_bits={self.input_bits}, window {L}, {p} accumulators), more than "
                f"state_bits={self.state_bits}; lower bits or input_bits, or pass "
                "state_bits=None for Python integers"
            )
        nz = {i: v for i, v in enumerate(c) if v != 0}
        # pair lag j with lag L+p-1-j when the numerator is (anti)symmetric
        M = L + p - 1
        sign = 0
        for s in (1, -1):
            if all(c[j] == s * c[M - j] for j in range(len(c))):
                sign = s
                break
        terms = []  # (coef, lag_a, lag_b or None, sign)
        if sign and M > 0:
            for j in sorted(nz):
                if j < M - j:
                    terms.append((nz[j], j, M - j, sign))
                elif j == M - j:
                    terms.append((nz[j], j, None, 0))
        else:
            terms = [(v, j, None, 0) for j, v in sorted(nz.items())]
        object.__setattr__(self, "_L", L)
        object.__setattr__(self, "_p", p)
        object.__setattr__(self, "_numerator", nz)
        object.__setattr__(self, "_terms", tuple(terms))
        # runs of lags (gaps < 8 merged) for the vectorised numerator
        dt = np.int64 if self.state_bits is not None else object
        blocks, run = [], []
        for j in sorted(nz):
            if run and j - run[-1] >= 8:
                blocks.append(run)
                run = []
            run.append(j)
        blocks.append(run)
        object.__setattr__(self, "_blocks", tuple(
            (b[0], np.array([nz.get(j, 0) for j in range(b[0], b[-1] + 1)], dtype=dt))
            for b in blocks
        ))
        object.__setattr__(self, "_maxlag", max(nz))
        object.__setattr__(self, "_norms", tuple(norms))
        object.__setattr__(self, "_bound", bound)
        object.__setattr__(self, "_need", need)
        object.__setattr__(self, "_out", float(self.scale) * (1.0 if self.lsb is None else
                                                              float(self.lsb)))
        object.__setattr__(self, "_dtype", np.int64 if self.state_bits is not None else object)
        # int64 arithmetic is exact modulo 2^64, so the batch output is exact whenever it fits
        # (|Y| <= ||Q||_1 * 2^(input_bits-1) < 2^63), even if a state of an unbounded design
        # (state_bits=None) would not: its batch path runs in int64 as well
        object.__setattr__(self, "_wraps_exactly", norms[p] * xmax < 2**63)
        object.__setattr__(self, "_plan", _limb_plan(nz, self.input_bits))

    # ------------------------------------------------------------------ structure
    @property
    def window(self) -> int:
        """Number of taps L of the equivalent FIR filter."""
        return self._L

    @property
    def degree(self) -> int:
        """Polynomial degree of the integer taps in the tap index (thesis' r)."""
        return self._p - 1

    @property
    def integrators(self) -> int:
        """Number of accumulators p = degree + 1 (poles at z = 1)."""
        return self._p

    @property
    def numerator(self) -> dict[int, int]:
        """Non-zero integer coefficients of ``(1 - z^-1)^p sum_k Q_k z^-k``, by lag."""
        return dict(self._numerator)

    @property
    def symmetric(self) -> bool:
        """True if the numerator is (anti)symmetric, so the window ends share multipliers."""
        return any(t[2] is not None for t in self._terms)

    @property
    def state_bound(self) -> int:
        """Proven bound of |state| (and of every partial sum) over all inputs in range."""
        return self._bound

    @property
    def state_bound_by_stage(self) -> tuple[int, ...]:
        """``||h_m||_1 * 2^(input_bits-1)`` for m = 0 (numerator) .. p (output)."""
        x = 2 ** (self.input_bits - 1)
        return tuple(n * x for n in self._norms)

    @property
    def required_state_bits(self) -> int:
        """Signed bits that hold every state: ``bit_length(state_bound) + 1``."""
        return self._need

    @property
    def quantized_taps(self) -> np.ndarray:
        """Float taps of the filter actually realised: ``integer_taps * scale``."""
        return np.array([float(v) for v in self.integer_taps]) * self.scale

    def quantized_fir(self) -> FIRFilter:
        """The quantised-coefficient FIR filter as an :class:`FIRFilter` (float taps).

        Its ``method`` is ``"custom"``: the quantised taps are not those the design gives
        (so its JSON loads without being checked against the design, which it keeps for
        :meth:`~FIRFilter.error_norm`); ``normalize`` is the recursion's.
        """
        from .fir import FIRFilter

        return FIRFilter(taps=self.quantized_taps, ts=self.ts, order=self.order,
                         delay=self.delay, method="custom", normalize=self.normalize,
                         differentiator=self.differentiator)

    @property
    def quantised_taps(self) -> np.ndarray:
        """Deprecated spelling of :attr:`quantized_taps`."""
        warnings.warn("quantised_taps is deprecated; use quantized_taps", DeprecationWarning,
                      stacklevel=2)
        return self.quantized_taps

    def quantised_fir(self) -> FIRFilter:
        """Deprecated spelling of :meth:`quantized_fir`."""
        warnings.warn("quantised_fir is deprecated; use quantized_fir", DeprecationWarning,
                      stacklevel=2)
        return self.quantized_fir()

    @property
    def quantisation_bound(self) -> float | None:
        """Deprecated spelling of :attr:`quantization_bound`."""
        warnings.warn("quantisation_bound is deprecated; use quantization_bound",
                      DeprecationWarning, stacklevel=2)
        return self.quantization_bound

    def reference_fir(self) -> FIRFilter | None:
        """The float FIR filter this realisation was quantised from (None if unknown)."""
        d = self.differentiator
        if d is None or self.method == "custom":
            return None
        from .fir import design_fir

        return design_fir(d, self.ts, self.order, self.method, normalize=self.normalize)

    def tap_error(self, fir: FIRFilter | None = None) -> dict:
        """Deviation of :attr:`quantized_taps` from the float taps: l1, l2, max and the l2 norm
        relative to that of the taps."""
        fir = fir if fir is not None else self.reference_fir()
        if fir is None:
            raise ValueError("no reference FIR filter (the filter was built from custom taps)")
        e = self.quantized_taps - fir.taps
        return {
            "l1": float(np.sum(np.abs(e))),
            "l2": float(np.linalg.norm(e)),
            "max": float(np.max(np.abs(e))),
            "relative_l2": float(np.linalg.norm(e) / np.linalg.norm(fir.taps)),
        }

    def error_bound(self, fir: FIRFilter | None = None, xmax: float | None = None) -> float:
        """Largest |recursive output - float FIR output| for counts |X| <= xmax (default the
        input range): ``||quantized_taps - taps||_1 * xmax * lsb``, coefficient part only.
        With float input add ``||taps||_1 * lsb / 2`` for the input rounding."""
        if xmax is None:
            xmax = 2.0 ** (self.input_bits - 1)
        lsb = 1.0 if self.lsb is None else self.lsb
        return self.tap_error(fir)["l1"] * float(xmax) * lsb

    # ------------------------------------------------------------------ input
    def quantize(self, y, *, nan_policy: str = "raise"):
        """Input counts (int64 array, same shape) and the mask of non-finite samples (or None).

        ``lsb=None``: ``y`` must hold integer values (any dtype).  Otherwise
        ``X = rint(y / lsb)``.  Counts outside the ``input_bits`` range raise ``ValueError``
        (the state bound assumes the range).
        """
        check_choice("nan_policy", nan_policy, NAN_POLICIES)
        arr = as_signal("y", y)  # real numbers only (TypeError for bool, str, complex, ...)
        lo, hi = -(2 ** (self.input_bits - 1)), 2 ** (self.input_bits - 1) - 1
        bad = None
        if arr.dtype.kind in "iu" and self.lsb is None:
            if arr.size and (int(arr.min()) < lo or int(arr.max()) > hi):
                v = int(arr.min()) if int(arr.min()) < lo else int(arr.max())
                raise ValueError(self._range_msg(v, lo, hi))
            return arr.astype(np.int64, copy=False), None  # never written to
        a = np.asarray(arr, dtype=np.float64)
        fin = np.isfinite(a)
        if not fin.all():
            if nan_policy == "raise":
                idx = tuple(int(i) for i in np.argwhere(~fin)[0])
                raise ValueError(
                    f"y contains NaN or inf (first at index {idx}); clean the data or pass "
                    "nan_policy='propagate'"
                )
            bad = ~fin
            a = np.where(fin, a, 0.0)
        if self.lsb is not None:
            with np.errstate(over="ignore"):  # huge values fail the range check below
                a = np.rint(a / self.lsb)
        elif not np.array_equal(a, np.rint(a)):
            idx = tuple(int(i) for i in np.argwhere(a != np.rint(a))[0])
            raise ValueError(
                f"y has a non-integer sample {a[idx]!r} at index {idx}; the recursive "
                "realisation runs on integer ADC counts: pass counts, or set lsb (the "
                "quantisation step) in to_recursive(...) to quantise float samples"
            )
        if a.size and (a.min() < lo or a.max() > hi):
            v = a.min() if a.min() < lo else a.max()
            raise ValueError(self._range_msg(v, lo, hi))
        return a.astype(np.int64), bad

    def _range_msg(self, v, lo, hi) -> str:
        return (
            f"input count {v!r} is outside the input_bits={self.input_bits} range "
            f"[{lo}, {hi}] the state bound was proven for; rescale, or design with a larger "
            "input_bits (or lsb)"
        )

    # ------------------------------------------------------------------ batch
    def _numerator_ext(self, ext: np.ndarray, n: int) -> np.ndarray:
        """Numerator output for the last n samples of ext, which holds maxlag samples of
        history before them (last axis).  Each run of neighbouring lags is one short integer
        convolution (numpy's int64 convolution is exact and fast)."""
        D = self._maxlag
        lead = ext.shape[:-1]
        e2 = ext.reshape(-1, ext.shape[-1])
        v = np.zeros((e2.shape[0], n), dtype=self._dtype)
        for lag0, coefs in self._blocks:
            for i in range(e2.shape[0]):
                full = np.convolve(e2[i], coefs)
                v[i] += full[D - lag0 : D - lag0 + n]
        return v.reshape(lead + (n,))

    def _integrate(self, v: np.ndarray, states=None) -> np.ndarray:
        for m in range(self._p):
            v = np.cumsum(v, axis=-1, dtype=self._dtype, out=v)
            if states is not None:
                if states[m]:
                    v += states[m] if self._dtype is object else np.int64(states[m])
                if v.shape[-1]:
                    states[m] = int(v[..., -1])
        return v

    def apply_counts(self, x, axis: int = -1) -> np.ndarray:
        """Exact integer outputs ``Y_k = sum_i Q_i X_{k-i}`` of integer counts ``x`` (zero
        history before the first sample), computed by the recursion.  int64 (object array of
        Python ints if ``state_bits=None``); same shape."""
        X = np.asarray(x)
        if X.dtype.kind not in "iu":
            Xf = np.asarray(X, dtype=np.float64)
            if not np.array_equal(Xf, np.rint(Xf)):
                raise ValueError("apply_counts needs integer counts")
            X = Xf.astype(np.int64)
        X = self._check_counts(X)
        ax = check_axis(axis, X.ndim)
        return np.moveaxis(self._counts_last(np.moveaxis(X, ax, -1)), -1, ax)

    def _counts_last(self, X: np.ndarray) -> np.ndarray:
        """:meth:`apply_counts` of in-range int64 counts with time last (zero history)."""
        lead, n = X.shape[:-1], X.shape[-1]
        X2 = X.reshape(-1, n)
        m = X2.shape[0]
        if self._dtype is np.int64 or self._wraps_exactly:
            Y, _, _ = self._run_counts(X2, np.zeros((m, self._maxlag), dtype=np.int64),
                                       np.zeros((m, self._p), dtype=np.int64))
            if self._dtype is object:
                Y = Y.astype(object)
        else:
            Y = self._reference_counts(X2)
        return Y.reshape(lead + (n,))

    def _run_counts(self, X: np.ndarray, hist: np.ndarray, acc: np.ndarray):
        """The vectorised recursion (module comment "the vectorised kernel").

        ``X`` int64 counts (rows, n), ``hist`` the ``maxlag`` counts before them (rows, D;
        oldest first), ``acc`` the accumulator states (rows, p).  Returns the int64 outputs
        (rows, n) and the new ``hist`` and ``acc`` (fresh arrays); exact modulo 2^64.
        """
        D = self._maxlag
        rows, n = X.shape
        hist = np.asarray(hist, dtype=np.int64)
        acc = np.array(acc, dtype=np.int64)  # a copy: updated in place below
        with np.errstate(over="ignore"):  # int64 wraps: exact modulo 2^64 (module comment)
            Y = self._run_counts_ext(hist, X, acc)
        tail = np.concatenate([hist, X[:, max(0, n - D):]], axis=-1)
        return Y, tail[:, tail.shape[-1] - D:].copy(), acc

    def _run_counts_ext(self, hist: np.ndarray, X: np.ndarray, acc: np.ndarray) -> np.ndarray:
        D, nz = self._maxlag, self._numerator
        rows, n = X.shape
        if n < _LONG:
            Y = _numerator_int(nz, np.concatenate([hist, X], axis=-1), D, n)
            _prefix_rows(Y, acc)
            return Y
        R = _GEMM_ROWS
        head = n - n % R if self._plan is not None else 0
        Y = np.empty((rows, n), dtype=np.int64)
        xf = np.zeros(D + head + 2 * R) if head else None
        for i in range(rows):
            if head:
                xf[:D] = hist[i]
                xf[D:D + head] = X[i, :head]
                _numerator_gemm(self._plan, xf, D, head, Y[i, :head])
            if head < n:
                ext = np.concatenate([hist[i], X[i]])[head:]
                Y[i, head:] = _numerator_int(nz, ext, D, n - head)
            _prefix_long(Y[i], acc[i])
        return Y

    def _reference_counts(self, X2: np.ndarray) -> np.ndarray:
        """The recursion as first written (one integer convolution per row and run of lags,
        then ``p`` cumulative sums): the slow reference of the tests and benchmarks, and the
        path of unbounded designs whose output exceeds int64."""
        X2 = np.asarray(X2, dtype=self._dtype)
        n = X2.shape[-1]
        D = self._maxlag
        ext = np.concatenate([np.zeros(X2.shape[:-1] + (D,), dtype=self._dtype), X2], axis=-1)
        return self._integrate(self._numerator_ext(ext, n))

    def _check_counts(self, X):
        lo, hi = -(2 ** (self.input_bits - 1)), 2 ** (self.input_bits - 1) - 1
        if X.size and (int(X.min()) < lo or int(X.max()) > hi):
            v = int(X.min()) if int(X.min()) < lo else int(X.max())
            raise ValueError(self._range_msg(v, lo, hi))
        return np.asarray(X, dtype=np.int64)

    def fir_counts(self, x, axis: int = -1) -> np.ndarray:
        """The same integer outputs by direct convolution with :attr:`integer_taps` (the
        quantised-coefficient FIR filter, O(L) per sample): the reference for
        :meth:`apply_counts`.  Exact (int64 when the bound fits, else Python integers)."""
        X = self._check_counts(np.asarray(x).astype(np.int64))
        ax = check_axis(axis, X.ndim)
        Xm = np.moveaxis(X, ax, -1)
        lead = Xm.shape[:-1]
        n = Xm.shape[-1]
        X2 = Xm.reshape(-1, n)
        if self._dtype is np.int64:
            q = np.array(self.integer_taps, dtype=np.int64)
            out = np.stack([np.convolve(row, q)[:n] for row in X2]) if X2.size else X2.copy()
        else:
            q = np.array(self.integer_taps, dtype=object)
            out = np.stack([np.convolve(row.astype(object), q)[:n] for row in X2])
        return np.moveaxis(out.reshape(lead + (n,)), -1, ax)

    @signal_apply(complex_ok=False, keep_float32=False)
    def apply(self, y, axis: int = -1, *, nan_policy: str = "raise") -> np.ndarray:
        """Filter ``y`` along ``axis``; same shape out, float64 for every input dtype (float32
        included: the exact integer outputs carry up to 64 bits, more than float32 holds).
        Complex, bool, datetime, text, object and masked input is a ``TypeError``
        (:func:`orthodiff.discrete.base.signal_apply`).

        ``y`` is quantised by :meth:`quantize` (integer counts, or ``rint(y / lsb)``).  The
        first ``window - 1`` outputs are NaN (warm-up); with ``nan_policy="propagate"`` a
        non-finite sample counts as 0 and the ``window`` outputs whose window contains it are
        NaN, as in :meth:`FIRFilter.apply`.

        >>> import numpy as np, orthodiff as od
        >>> f = od.Jacobi(alpha=2, beta=2, N=0, T=10e-3).to_recursive(1e-3, order=1)
        >>> out = f.apply(np.arange(50) * 3)
        >>> bool(np.allclose(out[9:], 3e3, rtol=1e-6)), bool(np.isnan(out[:9]).all())
        (True, True)
        """
        L = self._L
        X, bad = self.quantize(y, nan_policy=nan_policy)
        ax = check_signal_shape(X.shape, axis, window=L, ts=self.ts)
        Y = self._counts_last(np.moveaxis(X, ax, -1))
        out = Y.astype(np.float64)
        out *= self._out
        out[..., : L - 1] = np.nan
        if bad is not None:
            out[_window_hit(np.moveaxis(bad, ax, -1), L)] = np.nan
        return np.moveaxis(out, -1, ax)

    def _chunk(self, x, data, options, offset):
        """:meth:`apply_chunk` for every lane at once, by the kernel of :meth:`apply`.  The
        state holds, per lane, the last ``maxlag`` input counts, the ``p`` accumulators
        (int64, exact modulo 2^64: the outputs are exact where they fit, which the design
        proves) and the record index of the latest non-finite sample."""
        if not (self._dtype is np.int64 or self._wraps_exactly):
            return super()._chunk(x, data, options, offset)  # Python integers
        nan_policy = options["nan_policy"]
        L, D, p = self._L, self._maxlag, self._p
        if nan_policy == "raise" and x.dtype.kind == "f":
            fin = np.isfinite(x)
            if not fin.all():
                raise chunk_nonfinite_error(~fin, offset)
        X, bad = self.quantize(x, nan_policy="propagate")
        lanes, n = x.shape[:-1], x.shape[-1]
        X2 = X.reshape(-1, n)
        m = X2.shape[0]
        if data is None:
            hist = np.zeros((m, D), dtype=np.int64)
            acc = np.zeros((m, p), dtype=np.int64)
            last = np.full(m, -(2**62), dtype=np.int64)
        else:
            hist, acc, last = (a.reshape(m, -1) for a in data)
            last = last[:, 0]
        Y, hist, acc = self._run_counts(X2, hist, acc)
        out = Y.astype(np.float64)
        out *= self._out
        out[:, : max(0, min(n, L - 1 - offset))] = np.nan
        if bad is not None or (last > offset - L).any():
            b2 = np.zeros((m, n), dtype=bool) if bad is None else bad.reshape(m, n)
            out[_window_hit(b2, L, last - offset)] = np.nan
            seen = b2.any(axis=-1)
            if seen.any():
                lastbad = n - 1 - np.argmax(b2[:, ::-1], axis=-1)
                last = np.where(seen, offset + lastbad, last)
        state = (hist.reshape(lanes + (D,)), acc.reshape(lanes + (p,)), last.reshape(lanes))
        return out.reshape(lanes + (n,)), state

    # ------------------------------------------------------------------ analysis
    def frequency_response(self, w) -> np.ndarray:
        """``scale * sum_k Q_k e^{-i w k ts}``: the realised (quantised) filter, output units
        per input unit (the ``lsb`` cancels); evaluated as the equivalent FIR sum (the rational
        form ``C(z) / (1 - z^-1)^p`` is the same function but ill-conditioned near w = 0)."""
        from .._validation import as_float_array
        from .analysis import fir_response

        return fir_response(self.quantized_taps, self.ts, as_float_array("w", w))

    def cost(self) -> Cost:
        """Operations and storage per sample of this realisation.

        Numerator: one multiplication per distinct coefficient (the window ends share them
        when the numerator is (anti)symmetric, after one pre-addition), the additions that
        sum the terms; then ``p`` accumulator additions (no multiplications: the
        denominator ``(1 - z^-1)^p`` is realised as a cascade of accumulators) and one
        multiplication for the output scale.  Coefficients: the numerator's plus the scale.
        Past inputs: ``L + p`` samples (lags 0 .. L + p - 1, the current one included, like
        :meth:`FIRFilter.cost`); past outputs: the ``p`` accumulator states.
        """
        t = self._terms
        pre = sum(1 for c in t if c[2] is not None)
        mults = len(t) + 1
        adds = pre + (len(t) - 1) + self._p
        return Cost(multiplications=mults, additions=adds, coefficients=len(t) + 1,
                    past_inputs=self._maxlag + 1, past_outputs=self._p)

    def thesis_cost(self) -> Cost:
        """The counts of section 3.2.3 for this window and degree (q = 1): see
        :func:`thesis_recursive_cost`."""
        return thesis_recursive_cost(self.degree, self._L)

    # ------------------------------------------------------------------ streaming/export
    def stream(self, *, nan_policy: str = "raise") -> RecursiveStream:
        """A sample-by-sample runner (:class:`RecursiveStream`); any chunking equals
        :meth:`apply` exactly."""
        return RecursiveStream(self, nan_policy=nan_policy)

    def to_dict(self) -> dict:
        """JSON-ready dict (``type="recursive"``); integer taps as JSON integers (exact)."""
        from .._format import FORMAT_VERSION

        d = self.differentiator
        return {
            "type": "recursive",
            "format_version": FORMAT_VERSION,
            "integer_taps": [int(v) for v in self.integer_taps],
            "scale": float(self.scale),
            "ts": float(self.ts),
            "order": int(self.order),
            "delay": float(self.delay),
            "input_bits": int(self.input_bits),
            "lsb": None if self.lsb is None else float(self.lsb),
            "state_bits": None if self.state_bits is None else int(self.state_bits),
            "bits": None if self.bits is None else int(self.bits),
            "method": self.method,
            "normalize": self.normalize,
            "required_state_bits": int(self._need),
            "quantisation_bound": self.quantization_bound,  # key kept: format version 1
            "differentiator": None if d is None else d.to_dict(),
        }

    @classmethod
    def from_dict(cls, d: dict) -> RecursiveJacobi:
        """Inverse of :meth:`to_dict`.

        Every entry is checked before the recursion is built: ``integer_taps`` at most
        ``orthodiff._format.LIMITS["integer_taps"]`` integers forming a polynomial sequence of
        degree below ``LIMITS["degree"]``, ``order`` up to ``LIMITS["order"]``, numbers finite.
        When the document holds a design and a method other than ``"custom"``, the filter
        is designed again (:func:`design_recursive` with the stored bits) and the integer taps,
        scale and delay must agree to ``MISMATCH_RTOL`` (1e-6), else ValueError.

        Examples
        --------
        >>> import orthodiff as od
        >>> f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).to_recursive(1e-3, order=1)
        >>> d = f.to_dict()
        >>> d["delay"] = 1.0
        >>> RecursiveJacobi.from_dict(d)
        Traceback (most recent call last):
        ...
        ValueError: recursive: the stored delay=1.0 is not what the stored design realises ...
        """
        from .._format import (
            LIMITS,
            check_realised_arrays,
            check_type,
            get_int,
            get_number,
            get_str,
            get_vector,
        )
        from ..families.base import Differentiator
        from .fir import METHODS, NORMALIZATIONS

        what = "recursive"
        check_type(d, what)
        taps = get_vector(d, "integer_taps", what, LIMITS["integer_taps"], integer=True)
        # the recursion needs the degree of the tap sequence: bound it before the constructor
        # runs its exact integer differences (each costs a pass over the taps)
        diff = np.array(taps, dtype=object)
        for _ in range(LIMITS["degree"]):
            if not diff.size or not diff.any():
                break
            diff = diff[1:] - diff[:-1]
        else:
            if diff.size and diff.any():
                raise ValueError(
                    f"{what}: integer_taps is not a polynomial sequence of degree < "
                    f"{LIMITS['degree']} (LIMITS['degree']): it has no recursive realisation")
        method = get_str(d, "method", what, (*METHODS, "custom"), "custom")
        normalize = get_str(d, "normalize", what, NORMALIZATIONS, None)
        kw = {
            "ts": get_number(d, "ts", what),
            "order": get_int(d, "order", what, 0, LIMITS["order"]),
            "input_bits": get_int(d, "input_bits", what, 2, 63, 16),
            "lsb": get_number(d, "lsb", what, None, none=True),
            "state_bits": get_int(d, "state_bits", what, 8, MAX_STATE_BITS, 64, none=True),
            "bits": get_int(d, "bits", what, 0, LIMITS["int_bits"], None, none=True),
        }
        parent = d.get("differentiator")
        design = None if parent is None else Differentiator.from_dict(parent)
        if design is not None and "method" not in d:
            raise ValueError('recursive: a document with a differentiator needs its "method" (the '
                             'realisation is checked against the design; "custom" for data '
                             'that do not come from it)')
        f = cls(
            integer_taps=tuple(taps),
            scale=get_number(d, "scale", what),
            delay=get_number(d, "delay", what),
            method=method,
            normalize=normalize,
            differentiator=design,
            quantization_bound=get_number(d, "quantisation_bound", what, None, none=True),
            **kw,
        )
        need = get_int(d, "required_state_bits", what, 0, LIMITS["int_bits"], None, none=True)
        if need is not None and need != f._need:
            raise ValueError(f"{what}: required_state_bits={need} is not what the integer taps "
                             f"need ({f._need} bits); remove the entry or write {f._need}")
        if design is not None and method != "custom":
            hint = ('set "method": "custom" to load integer taps that do not come from the '
                    "design, or design the filter again")
            if design.family != "jacobi":
                raise ValueError(f"{what}: the stored design {design!r} has no recursive "
                                 f"realisation (a Jacobi design with integer alpha and beta); "
                                 f"{hint}")
            cells = design.T / f.ts
            if not cells <= len(taps) + 1:  # checked before designing: the window's size
                raise ValueError(
                    f"{what}: the stored design {design!r} has a window of {cells:.6g} samples "
                    f"at ts={f.ts!r}, the stored integer_taps {len(taps)}; {hint}")
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    g = design_recursive(design, method=method, normalize=normalize, **kw)
            except (ValueError, ArithmeticError) as exc:  # OverflowError included
                raise ValueError(f"{what}: the stored design cannot be realised: {exc}; "
                                 f"{hint}") from None
            check_realised_arrays(what, [
                ("integer_taps", np.array(f.integer_taps, dtype=float),
                 np.array(g.integer_taps, dtype=float), None),
                ("scale", f.scale, g.scale, None),
                # a stored bound above the proven one is still a bound (documents written
                # before the symmetric designs' bound counted only the surviving parity)
                *([] if f.quantization_bound is None or g.quantization_bound is None
                  or f.quantization_bound > g.quantization_bound else [
                    ("quantisation_bound", f.quantization_bound, g.quantization_bound, None)]),
                ("delay", f.delay, g.delay, f.ts)], custom_hint=hint)
        return f

    def to_c(self, name: str) -> dict[str, str]:
        """C99 sources ``{"name.h", "name.c"}`` of the integer recursion.

        Types: input counts ``int32_t`` (``input_bits <= 32``) or ``int64_t``; every state,
        coefficient and intermediate ``int64_t`` (the proven bound keeps them all inside, so no
        signed overflow can occur); output ``double = Y * NAME_SCALE`` (``scale * lsb``).
        ``double name_step(name_state *s, in_t x)`` returns NAN for the first ``window - 1``
        samples after ``name_init`` (warm-up, as :meth:`apply`);
        ``int64_t name_step_counts(name_state *s, in_t x)`` advances the same state and returns
        the exact integer output ``Y``.  Input counts must be inside the ``input_bits`` range
        (the C code does not check).
        """
        if self.state_bits is None:
            raise ValueError("state_bits=None (unbounded integers) has no C99 export; "
                             "design with state_bits=64")
        return _recursive_to_c(self, name)

    def __repr__(self) -> str:
        return (
            f"RecursiveJacobi(window={self._L}, degree={self.degree}, ts={self.ts!r}, "
            f"order={self.order}, delay={self.delay!r} ({self.delay_samples:.4g} samples), "
            f"bits={self.bits!r}, input_bits={self.input_bits}, "
            f"state needs {self._need} bits of {self.state_bits})"
        )


def thesis_recursive_cost(r: int, L: int, q: int = 1) -> Cost:
    """Counts of the recursive Jacobi scheme as stated in section 3.2.3 of the thesis:
    ``(q+1)(2r+1)+2`` operations, ``(q+2)(r+1)`` coefficients, ``L+r`` past measurements and
    ``r+1`` past outputs (q = 1 for integer alpha and beta).

    The operations are split as ``(q+1)(r+1)+1`` multiplications (numerator and the output
    scale 1/Theta) and ``(q+1)r+1`` additions: the formula counts the numerator and the
    scaling but not the ``r+1`` multiply-adds of the output recursion; the coefficient count
    includes the ``r+1`` binomials of the direct-form denominator; the past measurements do
    not include the current one.

    Parameters
    ----------
    r : int
        Polynomial degree of the kernel on its window, ``alpha + beta + N - n`` (>= 0).
    L : int
        Window length in samples (>= 1).
    q : int
        The thesis' q (1 for integer alpha and beta).

    Returns
    -------
    Cost

    Examples
    --------
    >>> c = thesis_recursive_cost(6, 17)     # Table 3.4: alpha = beta = 3, N = 1, n = 1
    >>> c.coefficients, c.operations, c.past_inputs, c.past_outputs
    (21, 28, 23, 7)
    """
    r = check_int("r", r, 0)
    L = check_int("L", L, 1)
    return Cost(
        multiplications=(q + 1) * (r + 1) + 1,
        additions=(q + 1) * r + 1,
        coefficients=(q + 2) * (r + 1),
        past_inputs=L + r,
        past_outputs=r + 1,
    )


# ---------------------------------------------------------------------- streaming


class RecursiveStream:
    """Sample-by-sample runner of a :class:`RecursiveJacobi`, exactly equal to its
    :meth:`~RecursiveJacobi.apply` for any chunking (the integer outputs are identical, the
    float outputs are the same IEEE products).

    :meth:`step` uses Python integers (a ring of the last ``L + p - 1`` counts and the ``p``
    accumulators); :meth:`process` runs the vectorised recursion on a chunk with the stored
    history and states.

    Parameters
    ----------
    filt : RecursiveJacobi
        The filter to run.
    nan_policy : {"raise", "propagate"}
        ``"raise"``: a non-finite sample raises ``ValueError``; ``"propagate"``: it counts as
        0 and the ``window`` outputs whose window contains it are NaN, as in
        :meth:`RecursiveJacobi.apply`.

    Attributes
    ----------
    filter : RecursiveJacobi
        The filter being run.
    samples_seen : int
        Samples consumed since the last :meth:`reset` (history included).

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> f = od.Jacobi(alpha=2, beta=2, N=0, T=10e-3).to_recursive(1e-3, order=1)
    >>> x = np.arange(40) * 5
    >>> s = f.stream()
    >>> out = np.concatenate([s.process(x[:13]), [s.step(x[13])], s.process(x[14:])])
    >>> bool(np.array_equal(out, f.apply(x), equal_nan=True))
    True
    """

    def __init__(self, filt: RecursiveJacobi, *, nan_policy: str = "raise"):
        check_choice("nan_policy", nan_policy, NAN_POLICIES)
        self.filter = filt
        self.nan_policy = nan_policy
        self._D = filt._maxlag
        self.reset()

    def reset(self, history=None) -> None:
        """Zero state (the next ``window - 1`` outputs are NaN); with ``history`` (1-D, oldest
        first, in the units :meth:`step` takes) those samples are consumed first (outputs
        discarded)."""
        self._ring = [0] * (self._D + 1)  # ring of counts, lags 0..D
        self._pos = 0
        self._acc = [0] * self.filter._p
        self._nan_left = self.filter._L - 1
        self.samples_seen = 0
        if history is not None:
            h = np.atleast_1d(np.asarray(history))
            if h.ndim != 1:
                raise ValueError(f"history must be 1-D, got shape {h.shape}")
            self.process(h)

    @property
    def state(self) -> tuple[int, ...]:
        """The accumulator states (exact integers), first to last (the last is the output)."""
        return tuple(self._acc)

    def _advance(self, X: int, bad: bool) -> int:
        D = self._D
        self._pos = (self._pos + 1) % (D + 1)
        ring = self._ring
        ring[self._pos] = X
        pos = self._pos
        v = 0
        for coef, la, lb, sgn in self.filter._terms:
            a = ring[(pos - la) % (D + 1)]
            if lb is None:
                v += coef * a
            else:
                b = ring[(pos - lb) % (D + 1)]
                v += coef * (a - b if sgn < 0 else a + b)
        acc = self._acc
        for m in range(len(acc)):
            acc[m] += v
            v = acc[m]
        if bad:
            self._nan_left = max(self._nan_left, self.filter._L)
        self.samples_seen += 1
        return v

    def _sample(self, x):
        """One sample under the stream rule, quantised: (count, non-finite?)."""
        v = check_sample(x, self.samples_seen, nan_policy=self.nan_policy, keep_int=True)
        f = self.filter
        if isinstance(v, int) and f.lsb is None:
            lo, hi = -(2 ** (f.input_bits - 1)), 2 ** (f.input_bits - 1) - 1
            if not lo <= v <= hi:
                msg = f._range_msg(v, lo, hi) if abs(v) < 10**20 else f._range_msg(
                    0, lo, hi).replace("input count 0", f"an integer of {len(str(abs(v)))} "
                                                        "digits")
                raise ValueError(f"sample {self.samples_seen} of the stream: {msg}")
            return v, False
        if isinstance(v, int):  # with an lsb: a float sample (a ValueError if it overflows)
            v = check_sample(v, self.samples_seen, nan_policy=self.nan_policy)
        if f.lsb is None and math.isfinite(v) and v != round(v):
            raise ValueError(
                f"sample {self.samples_seen} of the stream is {v!r}, not an integer; the "
                "recursive realisation runs on integer ADC counts: pass counts, or set lsb "
                "(the quantisation step) in to_recursive(...) to quantise float samples")
        X, bad = f.quantize(np.array([float(v)]), nan_policy=self.nan_policy)
        return int(X[0]), bad is not None

    def step_counts(self, x) -> int:
        """Consume one sample; return the exact integer output Y (also during warm-up)."""
        Y = self._advance(*self._sample(x))
        if self._nan_left > 0:
            self._nan_left -= 1
        return Y

    def step(self, x) -> float:
        """Consume one sample; the float output (NaN during warm-up or near a NaN sample).

        ``x`` follows the rule of every stream (:func:`orthodiff._validation.check_sample`):
        a real number (str, bytes, bool, None, complex are a ``TypeError``); a non-finite one
        is a ``ValueError`` naming its sample number under ``nan_policy="raise"``.
        """
        Y = self._advance(*self._sample(x))
        if self._nan_left > 0:
            self._nan_left -= 1
            return math.nan
        return float(Y) * self.filter._out

    def process(self, chunk) -> np.ndarray:
        """Consume a 1-D chunk; float outputs equal to :meth:`RecursiveJacobi.apply`."""
        f = self.filter
        x = check_chunk(chunk, self.samples_seen, nan_policy=self.nan_policy, keep_int=True)
        X, bad = f.quantize(x, nan_policy=self.nan_policy)
        n = X.size
        if n == 0:
            return np.zeros(0)
        D = self._D
        hist = [self._ring[(self._pos - lag) % (D + 1)] for lag in range(D - 1, -1, -1)]
        if f._dtype is np.int64:  # the vectorised kernel of apply
            Y, h, acc = f._run_counts(X.reshape(1, n), np.array([hist], dtype=np.int64),
                                      np.array([self._acc], dtype=np.int64))
            Y = Y[0]
            self._acc = [int(a) for a in acc[0]]
            tail = np.concatenate([np.array(hist, dtype=np.int64), X[-(D + 1):]])[-(D + 1):]
            self._ring = [int(t) for t in tail]
            self._pos = D
        else:
            ext = np.concatenate([np.array(hist, dtype=f._dtype), X.astype(f._dtype)])
            v = f._numerator_ext(ext, n)
            Y = f._integrate(v, self._acc)
            self._ring = [int(t) for t in ext[-(D + 1):]]
            self._pos = D
        out = Y.astype(np.float64) * f._out
        idx = np.arange(n)
        nanmask = idx < self._nan_left
        left = max(0, self._nan_left - n)
        if bad is not None and bad.any():
            last = np.maximum.accumulate(np.where(bad, idx, -(10**18)))
            nanmask |= (idx - last) < f._L
            lb = int(np.flatnonzero(bad)[-1])
            left = max(left, f._L - (n - lb))
        out[nanmask] = np.nan
        self._nan_left = left
        self.samples_seen += n
        return out


# ---------------------------------------------------------------------- design


#: Largest window (samples) of :func:`design_recursive`: 2**16 = 65,536.  The exact integer
#: design is linear in the window with Python integers (about 8 s at the limit, on a laptop
#: core), and long windows of a polynomial of high degree need more bits than a 64-bit state
#: offers (:class:`QuantizationWarning` reports the tap error).
MAX_RECURSIVE_TAPS = 2**16


def design_recursive(
    d: Differentiator,
    ts: float,
    order: int = ORDER_NOT_GIVEN,
    bits: int | None = None,
    *,
    input_bits: int = 16,
    lsb: float | None = None,
    state_bits: int | None = 64,
    method: str = "midpoint",
    normalize: str | None = "poly",
) -> RecursiveJacobi:
    """Recursive integer realisation of a Jacobi differentiator with integer alpha and beta.

    Parameters
    ----------
    d : Jacobi
        The continuous design (integer ``alpha`` and ``beta``, any ``N`` and ``theta``).
    ts : float
        Sampling period (s); the window is rounded to whole samples as in ``discretize``.
    order : int
        Derivative order n (alpha, beta > n - 1).
        Always pass it: omitting it is deprecated (it falls back to 0, the smoother,
        with a ``DeprecationWarning``).
    bits : int or None
        Fractional bits of the taps, which are scaled to ``|Q_k| <= 2^bits`` (up to the
        leading-coefficient adjustment).  ``None``: the largest value whose proven state bound
        fits ``state_bits``, or the first at which the integer taps already equal the float
        taps to a relative l2 error of 1e-15 (48 with ``state_bits=None``).
    input_bits : int
        Signed width of the input counts (ADC word); the state bound assumes
        ``|X| <= 2^(input_bits-1)``.
    lsb : float or None
        Quantisation step of float input (``X = rint(y / lsb)``); ``None``: integer counts.
    state_bits : int or None
        Word of the states (<= 64); a design whose bound exceeds it raises
        :class:`StateOverflowError` here, before any data.  ``None``: Python integers.
    method, normalize : str
        Passed to :func:`~orthodiff.discrete.fir.design_fir`; the resulting taps must be a
        polynomial in the tap index (true for ``"midpoint"`` and ``"zoh"``, with any
        normalisation).

    Returns
    -------
    RecursiveJacobi
        Whose :meth:`~RecursiveJacobi.quantized_fir` is the realised FIR filter and
        :meth:`~RecursiveJacobi.tap_error` its deviation from the float taps.

    Raises
    ------
    ValueError
        If ``d`` is not a Jacobi design with integer alpha and beta, the taps of ``method``
        are not a polynomial in the tap index, the window has more than
        :data:`MAX_RECURSIVE_TAPS` samples (checked before any tap is computed), or an
        argument breaks its rule;
        :class:`StateOverflowError` (a ValueError) if no ``bits`` keeps the states inside
        ``state_bits``.

    Warns
    -----
    QuantizationWarning
        If the quantized taps are more than 1 % (l2) off the float taps.

    Examples
    --------
    Table 3.4's design (alpha = beta = 3, N = 1, 17 samples): with the default ``bits`` the
    integer taps equal the float taps to rounding, and the recursion costs 35 operations per
    sample whatever the window length (a 17-tap FIR filter costs 33, a 170-tap one 339):

    >>> import orthodiff as od
    >>> f = design_recursive(od.Jacobi(alpha=3, beta=3, N=1, T=17e-3), 1e-3, order=1)
    >>> f.window, f.degree, f.bits, f.required_state_bits
    (17, 6, 45, 64)
    >>> f.tap_error()["relative_l2"] < 1e-12, f.cost().operations
    (True, 35)
    >>> design_recursive(od.Jacobi(alpha=2.5, beta=2, N=0, T=10e-3), 1e-3, order=1)
    Traceback (most recent call last):
    ...
    ValueError: alpha=2.5 must be an integer for the recursive realisation: ...
    """
    from ..families.jacobi import Jacobi
    from .fir import design_fir

    order = order_or_default(order, "design_recursive")
    if not isinstance(d, Jacobi):
        raise ValueError(f"d={d!r} must be a Jacobi differentiator (section 3.2.3)")
    for nm in ("alpha", "beta"):
        v = getattr(d, nm)
        if not float(v).is_integer():
            raise ValueError(
                f"{nm}={v!r} must be an integer for the recursive realisation: only for "
                "integer alpha and beta is the kernel a polynomial on its window, so that "
                "its samples are a polynomial in the tap index (section 3.2.3)"
            )
    ts = check_positive("ts", ts)
    order = check_order(order)
    input_bits = check_int("input_bits", input_bits, 2)
    if bits is not None:
        bits = check_int("bits", bits, 0)
        if bits > 256:
            raise ValueError(f"bits={bits!r} must be <= 256")
    realised, cells = d.fir_window(ts, order)  # no allocation: the window is checked first
    if cells > MAX_RECURSIVE_TAPS:
        raise ValueError(
            f"the window of {d!r} (T={d.T!r} s) at ts={ts!r} s has {cells} samples, more than "
            f"MAX_RECURSIVE_TAPS={MAX_RECURSIVE_TAPS} for the recursive realisation (its exact "
            "integer design costs seconds per 10^4 taps, and its taps lose accuracy in a "
            "64-bit state): shorten the window (a smaller T) or sample more slowly (a larger "
            "ts), or use discretize for a long FIR filter"
        )
    fir = design_fir(realised, ts, order, method, normalize=normalize, cells=cells,
                     check=True)
    w = fir.taps
    L = w.size
    r = int(d.alpha) + int(d.beta) + d.N - order
    corr = {"poly": order, "doe": None, "moment": 0, None: 0}[normalize]
    if corr is None:
        corr = fir.differentiator.degree_of_exactness(order)
    deg = min(max(r, corr), L - 1)
    _check_polynomial(w, deg, method, normalize)

    def build(b: int) -> RecursiveJacobi:
        if sym:
            # (anti)symmetric taps: round half the target, add the mirror image.  The result is
            # again an integer polynomial, exactly (anti)symmetric, so both window ends share
            # their multipliers; the error at most doubles with the doubled scale.
            q, lam, N, rounded = quantize_polynomial_taps(w, deg, max(b - 1, 0))
            q = [q[i] + sym * q[L - 1 - i] for i in range(L)]
            lam = 2 * lam
            # the half's error sum_j d_j b_j* (|d_j| <= 1/2) plus its mirror image: the Gram
            # polynomial b_j* has the parity (-1)^j, so the components of the other parity
            # cancel and the others double; the part of w of the other parity (float
            # rounding) is orthogonal to all of it
            odd = 0.5 * float(np.linalg.norm(w - sym * w[::-1]))
            bound = math.sqrt(sum(float(N[j]) for j in rounded if (-1) ** j == sym)
                              + (float(lam) * odd) ** 2)
        else:
            q, lam, N, rounded = quantize_polynomial_taps(w, deg, b)
            bound = 0.5 * math.sqrt(sum(float(N[j]) for j in rounded))
        if not any(q):
            raise ValueError(f"bits={b} rounds every tap to zero; use more bits")
        g = math.gcd(*q)  # a common factor carries no information: fewer state bits
        if g > 1:
            q = [v // g for v in q]
            lam = lam / g
            bound = bound / g
        return RecursiveJacobi(
            integer_taps=tuple(q), scale=float(1 / lam), ts=ts, order=order, delay=fir.delay,
            input_bits=input_bits, lsb=lsb, state_bits=state_bits, bits=b, method=method,
            normalize=normalize, differentiator=fir.differentiator,
            quantization_bound=bound,
        )

    wmax = float(np.max(np.abs(w)))
    sym = 0
    for sgn in (1, -1):
        if np.max(np.abs(w - sgn * w[::-1])) <= 1e-12 * wmax:
            sym = sgn
            break

    if bits is None:
        if state_bits is None:
            res = build(48)
        else:
            # the bound grows by one bit per bit of taps: start from an estimate, then adjust
            l1 = float(np.sum(np.abs(w))) / 2.0 ** math.frexp(float(np.max(np.abs(w))))[1]
            b = max(1, int(state_bits) - 2 - (input_bits - 1) - math.ceil(math.log2(
                max(l1, 1.0) * 2.0 ** (deg + 1))))
            res = None
            while b <= 256:
                try:
                    cand = build(b)
                except StateOverflowError:
                    break
                res = cand
                if cand.tap_error(fir)["relative_l2"] <= 1e-15:
                    break  # the taps are already exact to float precision
                b += 1
            if res is None:
                b = max(0, b - 1)
                while res is None and b >= 0:
                    try:
                        res = build(b)
                    except StateOverflowError:
                        b -= 1
                if res is None:
                    raise StateOverflowError(
                        f"no bits >= 0 keeps the state within state_bits={state_bits} for "
                        f"input_bits={input_bits}; lower input_bits or use state_bits=None"
                    )
    else:
        res = build(bits)
    rel = res.tap_error(fir)["relative_l2"]
    if rel > 1e-2:
        warnings.warn(
            f"bits={res.bits} leaves a relative tap error of {rel:.3g} (l2): the window of "
            f"{L} taps and degree {deg} need more bits for an accurate integer polynomial",
            QuantizationWarning,
            stacklevel=3,
        )
    return res


def _check_polynomial(w: np.ndarray, deg: int, method, normalize) -> None:
    L = w.size
    if deg >= L - 1:
        return
    x = (2.0 * np.arange(L) - (L - 1)) / max(L - 1, 1)
    V = np.polynomial.legendre.legvander(x, deg)
    coef, *_ = np.linalg.lstsq(V, w, rcond=None)
    resid = float(np.linalg.norm(V @ coef - w))
    if resid > 1e-9 * float(np.linalg.norm(w)):
        raise ValueError(
            f"method={method!r}, normalize={normalize!r}: the FIR taps are not a polynomial of "
            f"degree {deg} in the tap index (relative residual "
            f"{resid / np.linalg.norm(w):.2g}); the recursive realisation needs "
            "method='midpoint' or 'zoh'"
        )


# ---------------------------------------------------------------------- C export


def _recursive_to_c(f: RecursiveJacobi, name: str) -> dict[str, str]:
    from .._c99 import c_comment, check_c_name

    name = check_c_name(name)
    M = name.upper()
    in_t = "int32_t" if f.input_bits <= 32 else "int64_t"
    D = f._maxlag
    R = D + 1
    desc = repr(f.differentiator) if f.differentiator is not None else "custom taps"
    info = c_comment(
        f"Recursive integer Jacobi differentiator of order {f.order}: window {f._L} samples,\n"
        f" * polynomial degree {f.degree} ({f._p} accumulators), ts = {f.ts!r} s, "
        f"delay = {f.delay!r} s ({f.delay_samples:.17g} samples).\n"
        f" * Design: {desc}\n"
        f" * Input counts: {f.input_bits}-bit signed; the states need {f._need} bits "
        f"(|state| <= {f._bound})."
    )

    def lit(v: int) -> str:
        return f"INT64_C({v})" if v >= 0 else f"(-INT64_C({-v}))"

    lines = []
    for coef, la, lb, sgn in f._terms:
        a = f"s->buf[(s->pos + {R - la}u) % {M}_RING]" if la else "s->buf[s->pos]"
        if lb is None:
            lines.append(f"    v += {lit(coef)} * {a};")
        else:
            b = f"s->buf[(s->pos + {R - lb}u) % {M}_RING]"
            op = "-" if sgn < 0 else "+"
            lines.append(f"    v += {lit(coef)} * ({a} {op} {b});")
    body = "\n".join(lines)
    h = f"""/* {name}.h - generated by orthodiff.
 * {info}
 *
 * Exact integer recursion: v = sum of numerator terms on the input counts (lags 0..{D}),
 * then {f._p} accumulators acc[m] += (previous stage); the last accumulator is the exact
 * integer output Y = sum_i Q_i x[k-i] of the quantised FIR filter.  The output estimate is
 * Y * {M}_SCALE.  Input: {in_t} ADC counts within +-2^{f.input_bits - 1}; states: int64_t.
 * {name}_step returns NAN (math.h) for the first {M}_WINDOW - 1 samples after {name}_init.
 */
#ifndef {M}_H
#define {M}_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {{
#endif

#define {M}_WINDOW {f._L}u
#define {M}_RING {R}u
#define {M}_STAGES {f._p}u
#define {M}_TS {f.ts:.17g}
#define {M}_DELAY {f.delay:.17g}
#define {M}_ORDER {f.order}
#define {M}_SCALE {f._out:.17g}
#define {M}_INPUT_BITS {f.input_bits}
#define {M}_STATE_BITS {f._need}

typedef struct {{
    int64_t buf[{M}_RING];      /* last {R} input counts, ring */
    unsigned int pos;          /* slot of the newest count */
    int64_t acc[{M}_STAGES];    /* accumulator states */
    unsigned int nan_left;     /* warm-up outputs still to be returned as NAN */
}} {name}_state;

void {name}_init({name}_state *s);
int64_t {name}_step_counts({name}_state *s, {in_t} x);
double {name}_step({name}_state *s, {in_t} x);

#ifdef __cplusplus
}}
#endif

#endif /* {M}_H */
"""
    c = f"""/* {name}.c - generated by orthodiff; see {name}.h. C99. */
#include <math.h>
#include <stdint.h>
#include "{name}.h"

void {name}_init({name}_state *s)
{{
    unsigned int i;
    for (i = 0u; i < {M}_RING; ++i) {{
        s->buf[i] = 0;
    }}
    for (i = 0u; i < {M}_STAGES; ++i) {{
        s->acc[i] = 0;
    }}
    s->pos = 0u;
    s->nan_left = {M}_WINDOW - 1u;
}}

static int64_t {name}_update({name}_state *s, {in_t} x)
{{
    unsigned int m;
    int64_t v = 0;
    s->pos = (s->pos + 1u) % {M}_RING;
    s->buf[s->pos] = (int64_t)x;
{body}
    for (m = 0u; m < {M}_STAGES; ++m) {{
        s->acc[m] += v;
        v = s->acc[m];
    }}
    return v;
}}

int64_t {name}_step_counts({name}_state *s, {in_t} x)
{{
    int64_t y = {name}_update(s, x);
    if (s->nan_left > 0u) {{
        s->nan_left -= 1u;
    }}
    return y;
}}

double {name}_step({name}_state *s, {in_t} x)
{{
    int64_t y = {name}_update(s, x);
    if (s->nan_left > 0u) {{
        s->nan_left -= 1u;
        return NAN;
    }}
    return (double)y * {M}_SCALE;
}}
"""
    return {f"{name}.h": h, f"{name}.c": c}
