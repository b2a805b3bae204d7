"""Differentiation on irregular time stamps (issue 13): batch :func:`estimate` and a stream.

The estimate produced at the output time ``s`` is that of ``y^(n)(s - delay)``, the integral
over the lags ``tau`` in ``[0, W]`` of ``g^(n)(tau) y_lin(s - tau)``, with ``y_lin`` the
piecewise-linear interpolant of the real samples (a first-order hold on the actual stamps,
never beyond them) and ``g`` the kernel of the design:

* ``W`` is the kernel's support ``T`` for Jacobi (not rounded to samples: there is no grid);
  for the infinite Laguerre and Hermite kernels the FIR truncation window of the design at the
  nominal step ``ts`` (the median step unless given): ``W = cells * ts`` with ``cells`` from
  ``d.fir_window(ts, order=order, tol=tol)``, and the realised design of that call (a Hermite
  centre ``mu`` shifted so that the window starts at lag 0).  Uniform stamps therefore give the
  first-order-hold FIR ``d.discretize(ts, order=n, method="foh")``.
* The weight of sample ``j`` is the integral of ``g^(n)`` times its hat function over the part
  of its two cells inside ``[0, W]``.  The cell that crosses the far end of the window uses the
  sample just before the window; an output time between two stamps (``at``) uses the sample
  just after it (the output then needs that one later sample).
* Exact cell integrals from the primitives ``G1 = g^(n-1)``, ``G2 = g^(n-2)`` (for ``n = 1, 0``
  the once and twice integrated kernel, :meth:`Differentiator.kernel_primitive`)::

      int_c^d g^(n)(tau) (tau - a) dtau = (d - a) G1(d) - (c - a) G1(c) - (G2(d) - G2(c)).

  Summed over its two cells, the ``G1`` terms of a sample inside the window cancel: its
  weight is a second divided difference of ``G2`` (``G1`` is needed at the window ends
  only), one evaluation of ``G2`` per (output, sample) pair.  The divided difference of a
  cell of width ``h`` carries a rounding error of about ``eps |G2| / h``, which reaches the
  output multiplied by the difference of the two samples' values: harmless for smooth data,
  ``eps (W / h)`` of the output's scale for noisy samples on near-duplicate stamps.  Cells
  narrower than ``W /`` :data:`GAUSS_RATIO` that do not touch a window end are therefore
  integrated by :data:`GAUSS_NODES`-point Gauss-Legendre (the kernel is smooth there).
  Measured on uniform grids against the Gauss-16 FOH FIR (exact for integer shapes), the
  output error relative to its scale is below 1e-14 for 20 samples per window and below
  2e-12 for 10 000 (``eps W / h`` from the far-end cell of the smoother); with the exact
  primitives alone it would grow to 5e-12 at 10 000, and to 1e-6 for noisy samples 1e-10
  steps apart.
* Then the least-norm (Euclidean) change of each output's weights that makes them exact, at
  ``s - delay``, for every polynomial of degree <= ``order`` (``normalize="poly"``), <= the
  degree of exactness (``"doe"``), or no change (``None``); Legendre basis of the lag scaled to
  the window, as :func:`orthodiff.discrete.fir.correct_taps` does on the grid.  Uniform stamps
  give the FIR ``d.discretize(ts, order=n, method="foh", normalize=...)`` to rounding (1e-14 of
  the output's scale for integer shapes; for non-integer shapes the FIR's 16-point Gauss rule
  is the less accurate of the two next to a singular window end).

Evaluation: outputs are processed in chunks of about 2**18 (output, sample) pairs, grouped
by their number of samples into dense arrays, so memory beyond the input is one chunk.  The
closed forms are used as they are, except re-expressions of ``G2`` for speed, each checked
against the closed forms when the plan is made (and not used if it differs): a Chebyshev
series for Jacobi designs with integer alpha and beta (``G2`` is then a polynomial),
``exp(-u)`` times a polynomial plus a line for Laguerre designs with integer alpha, ``erfc``
plus ``exp(-u^2)`` times a polynomial for Hermite designs (all three exact to rounding), and
for other Jacobi shapes the end factors ``x^p (1-x)^q`` times Chebyshev interpolants of the
analytic rest on each half window (to 4e-15 of the peak of ``G2``; Laguerre with non-integer
alpha keeps the incomplete gamma function).  Measured (benchmarks/bench_irregular_core.py,
900 000 jittered samples, windows of about 18 samples, a shared two-core machine): about 1 s
for Jacobi alpha = beta = 3 and for Hermite, 0.6 s for Laguerre alpha = 3, 1.8 s for Jacobi
alpha = 2.5, beta = 3.5.

An output is NaN, and counted in :attr:`IrregularEstimate.dropped`, when its window reaches
before the first sample (``"not filled"``), holds a step longer than ``max_gap``
(``"gap"``), has fewer samples than the exactness conditions need (``"too few samples"``), or
(``nan_policy="propagate"``) holds a non-finite sample (``"non-finite y"``).

Examples
--------
>>> import numpy as np, orthodiff as od
>>> rng = np.random.default_rng(1)
>>> t = np.cumsum(rng.uniform(0.6e-3, 1.4e-3, 400))   # jittered 1 ms stamps
>>> d = od.Jacobi(alpha=3, beta=3, N=1, T=2e-2)
>>> r = d.estimate(t, 3.0 * t**2 - t, order=1, normalize="doe")   # exact up to degree 3
>>> ok = r.valid
>>> bool(np.allclose(r.values[ok], 6.0 * r.time[ok] - 1.0, rtol=0, atol=1e-9))
True
>>> r.dropped["not filled"] == int((t < t[0] + d.T).sum())
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .._validation import (
    NAN_POLICIES,
    OrthodiffWarning,
    as_signal,
    check_choice,
    check_order,
    check_positive,
    check_sample,
    warn,
)

if TYPE_CHECKING:  # pragma: no cover
    from ..families.base import Differentiator

__all__ = [
    "DEFAULT_GAP_STEPS",
    "GAUSS_NODES",
    "GAUSS_RATIO",
    "NORMALIZATIONS",
    "REASONS",
    "GapWarning",
    "IrregularEstimate",
    "IrregularStream",
    "estimate",
    "irregular_window",
]

#: Why an output is NaN, in the order the reasons are checked (an output counts once).
REASONS = ("not filled", "gap", "too few samples", "non-finite y")
#: Weight corrections of :func:`estimate`.
NORMALIZATIONS = ("poly", "doe", None)
#: ``max_gap`` defaults to this many nominal steps (the median step unless ``ts`` is given):
#: one or two missing samples of a jittered record pass, a longer outage does not.
DEFAULT_GAP_STEPS = 4.0
#: Cells narrower than ``W / GAUSS_RATIO`` (and not touching a window end) are integrated by
#: Gauss-Legendre rather than by second differences of the primitives: each cell's rounding
#: share of the output stays below about ``GAUSS_RATIO * eps`` (6e-14) of its scale.
GAUSS_RATIO = 256.0
#: Gauss-Legendre nodes per such cell (as the FIR's first-order-hold rule).
GAUSS_NODES = 16
# stamps within this fraction of the window (plus a few ulps of the stamp) of a window end
# count as on it (rounding of t_k - W, of a median step, of a grid ``at``)
_SNAP = 1e-9
# outputs per chunk: about this many (output, sample) pairs per chunk
_CHUNK_PAIRS = 1 << 18


class GapWarning(OrthodiffWarning):
    """Some outputs of an irregular-stamp estimate were dropped because their window holds a
    step longer than ``max_gap``.

    Issued by :func:`estimate` (``d.estimate``, ``od.differentiate(y, t=t)``) once per call,
    with the count and the longest step; the warm-up (windows not yet filled) does not warn.
    Pass ``max_gap=np.inf`` to interpolate over any gap instead.

    Examples
    --------
    >>> import warnings, numpy as np, orthodiff as od
    >>> t = np.r_[np.arange(50), np.arange(60, 100)] * 1e-3      # 10 ms without samples
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     r = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).estimate(t, t, order=1)
    >>> caught[0].category.__name__, r.dropped["gap"]
    ('GapWarning', 10)
    """


@dataclass(frozen=True, eq=False, repr=False)
class IrregularEstimate:
    """The result of :func:`estimate`: estimates of ``y^(order)`` on irregular stamps.

    Attributes
    ----------
    t : ndarray
        Output times in seconds (the sample stamps, or ``at``).
    values : ndarray
        ``values[k]`` estimates ``y^(order)(t[k] - delay)``; NaN where dropped.
    order : int
        Derivative order.
    delay : float
        Delay of the estimates in seconds (of the realised design).
    window : float
        Window ``W`` in seconds: the lags ``[0, W]`` the estimate integrates over.
    max_gap : float
        The longest step a window may hold (seconds; ``inf``: no limit).
    valid : ndarray of bool
        Outputs that were computed.
    dropped : dict
        Reason (:data:`REASONS`) -> number of outputs dropped for it.
    normalize : str or None
        Weight correction applied.
    ts : float
        Nominal step (seconds): the median step unless given.
    differentiator : Differentiator
        The realised design (Hermite: ``mu`` of the truncated window).

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> t = np.cumsum(np.random.default_rng(0).uniform(0.5, 1.5, 60)) * 1e-3
    >>> r = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).estimate(t, 2.0 * t, order=1)
    >>> bool(np.allclose(np.asarray(r)[r.valid], 2.0)), bool(r.time[-1] == t[-1] - r.delay)
    (True, True)
    """

    t: np.ndarray
    values: np.ndarray
    order: int
    delay: float
    window: float
    max_gap: float
    valid: np.ndarray
    dropped: dict
    normalize: str | None
    ts: float
    differentiator: Differentiator = field(repr=False)

    def __post_init__(self):
        for name in ("t", "values", "valid"):
            a = np.array(getattr(self, name), copy=True)
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        object.__setattr__(self, "dropped", dict(self.dropped))

    @property
    def time(self) -> np.ndarray:
        """The instants estimated, ``t - delay`` (seconds)."""
        return self.t - self.delay

    def __array__(self, dtype=None, copy=None):
        if copy is False:
            raise ValueError("an IrregularEstimate's values are read-only; np.asarray copies")
        return np.array(self.values, dtype=dtype, copy=True)

    def __len__(self) -> int:
        return int(self.values.size)

    def __repr__(self) -> str:
        drops = ", ".join(f"{k!r}: {v}" for k, v in self.dropped.items() if v) or "none"
        return (
            f"IrregularEstimate({self.values.size} outputs, order={self.order}, "
            f"delay={self.delay:.6g} s, window={self.window:.6g} s, "
            f"max_gap={self.max_gap:.6g} s, "
            f"normalize={self.normalize!r}, valid={int(self.valid.sum())}, dropped: {drops}; "
            f"design {self.differentiator!r})"
        )


# ---------------------------------------------------------------------- the plan


def irregular_window(d: Differentiator, order: int, ts: float, tol: float = 1e-4):
    """The realised design and the window ``W`` (seconds) of :func:`estimate` at nominal step
    ``ts``.

    Jacobi: the design itself and ``W = T`` (no rounding to samples).  Laguerre and Hermite:
    ``realised, cells = d.fir_window(ts, order=order, tol=tol)`` and ``W = cells * ts``, the
    window of the FIR filter at that step.

    Parameters
    ----------
    d : Differentiator
        The continuous design.
    order : int
        Derivative order.
    ts : float
        Nominal step in seconds.
    tol : float
        Truncation tolerance of the infinite kernels (see :meth:`Differentiator.fir_window`).

    Returns
    -------
    realised : Differentiator
    W : float

    Examples
    --------
    >>> import orthodiff as od
    >>> irregular_window(od.Jacobi(alpha=2, beta=2, N=0, T=1.05e-2), 1, 1e-3)[1]
    0.0105
    >>> r, W = irregular_window(od.Laguerre(alpha=3, N=1, T=1e-3), 1, 1e-4)
    >>> round(W / 1e-4)
    177
    """
    order = d.check_order(order)
    ts = check_positive("ts", ts)
    if d.family == "jacobi":
        return d, float(d.T)
    realised, cells = d.fir_window(ts, order=order, tol=tol)
    return realised, float(cells * ts)


class _Plan:
    """What every output needs: the realised design, window, delay, exactness conditions."""

    def __init__(self, d, order, ts, max_gap, normalize, tol):
        from ..families.base import Differentiator

        if not isinstance(d, Differentiator):
            raise TypeError(f"d={d!r} must be a Differentiator (Jacobi, Laguerre or Hermite)")
        check_choice("normalize", normalize, NORMALIZATIONS)
        self.order = n = d.check_order(check_order(order))
        self.ts = ts = check_positive("ts", ts)
        if max_gap is None:
            max_gap = DEFAULT_GAP_STEPS * ts
        elif isinstance(max_gap, bool) or not isinstance(max_gap, (int, float, np.number)):
            raise ValueError(f"max_gap={max_gap!r} must be a positive number of seconds "
                             "(np.inf: no limit)")
        elif not float(max_gap) > 0:
            raise ValueError(f"max_gap={max_gap!r} must be > 0 seconds (np.inf: no limit)")
        self.max_gap = float(max_gap)
        self.d, self.W = irregular_window(d, n, ts, tol)
        self.delay = float(self.d.delay)
        self.normalize = normalize
        if normalize == "poly":
            self.degree = n
        elif normalize == "doe":
            self.degree = self.d.degree_of_exactness(n)
        else:
            self.degree = None
        self.snap = _SNAP * self.W
        if self.degree is not None:
            D = self.degree + 1
            c = 2.0 / self.W
            xe = 1.0 - 2.0 * self.delay / self.W
            b = np.zeros(D)
            for j in range(n, D):
                e = np.zeros(j + 1)
                e[j] = 1.0
                b[j] = c**n * np.polynomial.legendre.legval(
                    xe, np.polynomial.legendre.legder(e, n))
            self.b = b
        xg, wg = np.polynomial.legendre.leggauss(GAUSS_NODES)
        self.gauss = (0.5 * (xg + 1.0), 0.5 * wg)

        ends = np.array([0.0, self.W])
        self.g1_ends = tuple(float(v) for v in self.g1(ends))
        self.g2_ends = tuple(float(v) for v in self.g2_exact(ends))
        self.poly = (_ChebyshevG2.of(self) or _ExpPolyG2.of(self) or _GaussPolyG2.of(self)
                     or _FactoredG2.of(self))

    # G1 with G1' = g^(n), G2 with G2' = G1
    def g1(self, e):
        d, n = self.d, self.order
        if n == 0:
            return d.kernel_primitive(e, 1)
        return d.kernel_derivative(e, n - 1)

    def g2(self, e):
        if self.poly is not None:
            return self.poly(e)
        return self.g2_exact(e)

    def g2_exact(self, e):
        d, n = self.d, self.order
        if n <= 1:
            return d.kernel_primitive(e, 2 - n)
        return d.kernel_derivative(e, n - 2)

    def snap_of(self, s):
        return self.snap + 8.0 * np.finfo(float).eps * np.abs(s)


class _ChebyshevG2:
    """``G2`` of a Jacobi design with integer alpha, beta >= 0 is a polynomial on [0, T] (of
    degree ``alpha + beta + N + 2 - n``): its Chebyshev interpolant at that many points is
    exact to rounding and is evaluated by Clenshaw's recurrence, several times faster than the
    incomplete beta function.  Checked against the closed form at twice as many points; not
    used when they differ by more than :data:`_POLY_CHECK` of the largest value."""

    def __init__(self, coef: np.ndarray, W: float):
        self.coef = coef
        self.W = W

    @classmethod
    def of(cls, plan: _Plan):
        d = plan.d
        if d.family != "jacobi":
            return None
        a, b = d.alpha, d.beta
        if not (a == int(a) and b == int(b) and a >= 0 and b >= 0):
            return None
        deg = int(a + b) + d.N + 2 - plan.order
        if deg < 0 or deg > 60:
            return None
        W = plan.W
        z = np.cos(np.pi * (np.arange(deg + 1) + 0.5) / (deg + 1))
        coef = np.polynomial.chebyshev.chebfit(z, plan.g2_exact(0.5 * W * (z + 1.0)), deg)
        fit = cls(coef, W)
        zz = np.linspace(-1.0, 1.0, 2 * deg + 7)
        ref = plan.g2_exact(0.5 * W * (zz + 1.0))
        err = np.max(np.abs(fit(0.5 * W * (zz + 1.0)) - ref))
        if not err <= _POLY_CHECK * max(np.max(np.abs(ref)), 1e-300):
            return None  # pragma: no cover - a safety net, not seen
        return fit

    def __call__(self, e: np.ndarray) -> np.ndarray:
        return _clenshaw(self.coef, (2.0 / self.W) * e - 1.0)


def _clenshaw(c: np.ndarray, z: np.ndarray) -> np.ndarray:
    """``sum_k c[k] T_k(z)`` by Clenshaw's recurrence, in place on three buffers."""
    if c.size == 1:
        return np.full(z.shape, c[0])
    z2 = 2.0 * z
    b1 = np.full(z.shape, c[-1])
    b2 = np.zeros(z.shape)
    tmp = np.empty(z.shape)
    for ck in c[-2:0:-1]:
        np.multiply(z2, b1, out=tmp)
        tmp -= b2
        tmp += ck
        b1, b2, tmp = tmp, b1, b2
    np.multiply(z, b1, out=tmp)
    tmp -= b2
    tmp += c[0]
    return tmp


class _ExpPolyG2:
    """``G2`` of a Laguerre design with integer alpha is ``A(u) + exp(-u) Q(u)``, ``u = t/T``,
    with ``A`` of degree <= 1 and ``Q`` a polynomial (the incomplete gamma function of an
    integer parameter is ``1 - exp(-u) sum_{k<p} u^k / k!``): one exponential and a Horner
    sum, several times faster than ``gammainc``.  Built from the public parameters
    (``c_m = L_m^(alpha)(theta) m! / Gamma(m + alpha + 1)``, the relations of
    :meth:`Laguerre.kernel_primitive`) and checked against the closed form like
    :class:`_ChebyshevG2`."""

    def __init__(self, A: np.ndarray, Q: np.ndarray, T: float, scale: float):
        self.A, self.Q, self.T, self.scale = A, Q, T, scale

    @classmethod
    def of(cls, plan: _Plan):
        from numpy.polynomial import Polynomial as P
        from scipy import special

        d, n = plan.d, plan.order
        if d.family != "laguerre":
            return None
        a = d.alpha
        if not (a == int(a) and 0 <= a <= 30 and d.N <= 12):
            return None
        a = int(a)
        p = a + 1
        u = P([0.0, 1.0])

        def lag(m, alpha):  # L_m^(alpha) as a Polynomial in u
            return P(special.genlaguerre(m, alpha).coeffs[::-1])

        c = [float(special.eval_genlaguerre(m, a, d.theta)) * math.factorial(m)
             / special.gamma(m + a + 1) for m in range(d.N + 1)]
        S = sum((u**k / math.factorial(k) for k in range(p)), P([0.0]))
        if n == 0:
            L1 = float(special.eval_genlaguerre(1, a, d.theta)) if d.N >= 1 else 0.0
            A = u - p + L1
            Q = -A * S + (1.0 - L1 / p) / math.factorial(a) * u**p
            for m in range(2, d.N + 1):
                Q = Q + c[m] / (m * (m - 1)) * u ** (a + 2) * lag(m - 2, a + 2)
            scale = d.T
        elif n == 1:
            A = P([1.0])
            Q = -S
            for m in range(1, d.N + 1):
                Q = Q + c[m] / m * u ** (a + 1) * lag(m - 1, a + 1)
            scale = 1.0
        else:
            k = n - 2
            A = P([0.0])
            Q = P([0.0])
            for m in range(d.N + 1):
                Q = Q + c[m] * special.poch(m + 1, k) * u ** (a - k) * lag(m + k, a - k)
            scale = d.T ** (-(k + 1))
        fit = cls(np.asarray(A.coef, float), np.asarray(Q.coef, float), d.T, scale)
        x = np.linspace(0.0, plan.W, 61)
        ref = plan.g2_exact(x)
        err = np.max(np.abs(fit(x) - ref))
        if not err <= _POLY_CHECK * max(np.max(np.abs(ref)), 1e-300):
            return None  # pragma: no cover - a safety net, not seen
        return fit

    def __call__(self, e: np.ndarray) -> np.ndarray:
        u = e / self.T
        Q = self.Q
        acc = np.full(u.shape, Q[-1])
        for q in Q[-2::-1]:
            acc *= u
            acc += q
        acc *= np.exp(-u)
        A = self.A
        if A.size > 1:
            acc += A[1] * u
        acc += A[0]
        if self.scale != 1.0:
            acc *= self.scale
        return acc


class _GaussPolyG2:
    """``G2`` of a Hermite design is ``A0 + A1 u + (B u + C) erfc(u) + exp(-u^2) Q(u)``,
    ``u = (mu - t) / T``, with ``Q`` a polynomial (the relations of
    :meth:`Hermite.kernel_primitive`): one ``erfc``, one exponential and a Horner sum instead
    of a Hermite polynomial and an exponential per term.  Built from the public parameters
    (``c_m = H_m(theta) / (sqrt(pi) 2^m m!)``) and checked like :class:`_ChebyshevG2`."""

    def __init__(self, A0, A1, B, C, Q, mu, T, scale):
        self.A0, self.A1, self.B, self.C, self.Q = A0, A1, B, C, Q
        self.mu, self.T, self.scale = mu, T, scale

    @classmethod
    def of(cls, plan: _Plan):
        from numpy.polynomial import Polynomial as P
        from scipy import special

        d, n = plan.d, plan.order
        if d.family != "hermite" or d.N > 12 or n > 12:
            return None
        N, T = d.N, d.T
        u0 = d.mu / T
        rp = math.sqrt(math.pi)
        c = [float(special.eval_hermite(m, d.theta)) / (rp * 2.0**m * math.factorial(m))
             for m in range(N + 1)]

        def H(k):  # H_k as a Polynomial in u
            return P(special.hermite(k).coeffs[::-1])

        def E(k):  # exp(-u0^2) H_k(u0)
            return math.exp(-(u0**2)) * float(special.eval_hermite(k, u0))

        ec0 = float(special.erfc(u0))
        A0 = A1 = B = C = 0.0
        Q = P([0.0])
        if n == 0:
            A0 = -0.5 * math.exp(-(u0**2)) / rp
            A1 = 0.5 * ec0
            B = -0.5
            Q = P([0.5 / rp])
            for m in range(1, N + 1):
                A0 -= c[m] * E(m - 1) * u0
                A1 += c[m] * E(m - 1)
                if m == 1:
                    C += c[1] * rp / 2
                    A0 -= c[1] * rp / 2 * ec0
                else:
                    Q = Q + c[m] * H(m - 2)
                    A0 -= c[m] * E(m - 2)
            scale = T
        elif n == 1:
            A0 = -0.5 * ec0
            C = 0.5
            for m in range(1, N + 1):
                A0 -= c[m] * E(m - 1)
                Q = Q + c[m] * H(m - 1)
            scale = 1.0
        else:
            k = n - 2
            for m in range(N + 1):
                Q = Q + c[m] * H(m + k)
            scale = T ** (-(k + 1))
        fit = cls(A0, A1, B, C, np.asarray(Q.coef, float), d.mu, T, scale)
        x = np.linspace(0.0, plan.W, 61)
        ref = plan.g2_exact(x)
        err = np.max(np.abs(fit(x) - ref))
        if not err <= _POLY_CHECK * max(np.max(np.abs(ref)), 1e-300):
            return None  # pragma: no cover - a safety net, not seen
        return fit

    def __call__(self, e: np.ndarray) -> np.ndarray:
        from scipy import special

        u = (self.mu - e) / self.T
        Q = self.Q
        acc = np.full(u.shape, Q[-1])
        for q in Q[-2::-1]:
            acc *= u
            acc += q
        with np.errstate(under="ignore"):
            acc *= np.exp(-(u * u))
        if self.B != 0.0:
            acc += (self.B * u + self.C) * special.erfc(u)
        elif self.C != 0.0:
            acc += self.C * special.erfc(u)
        if self.A1 != 0.0:
            acc += self.A1 * u
        acc += self.A0
        if self.scale != 1.0:
            acc *= self.scale
        return acc


class _FactoredG2:
    """``G2`` of a Jacobi design with non-integer shapes, ``x = t / T``, ``p, q`` the end
    exponents of ``G2`` (``alpha + 1, beta + 1`` for n <= 1; ``alpha - n + 2, beta - n + 2``
    for n >= 2):

    * n >= 2: ``G2 = x^p (1-x)^q R(x)`` with ``R`` a polynomial (the kernel derivative of
      order n - 2, DLMF 18.9.16);
    * n <= 1: ``G2 = x^p (1-x)^q R_0(x)`` on ``[0, 1/2]`` (the incomplete beta function is
      ``x^p (1-x)^q / (p B)`` times a hypergeometric series convergent for ``x < 1``) and
      ``G2 = L(x) + x^p (1-x)^q R_1(x)`` on ``[1/2, 1]``, ``L`` the tangent of ``G2`` at
      ``T`` (the reflected design ``Jacobi(beta, alpha, N, T, -theta)`` gives the part
      anchored at ``T`` accurately);

    ``R``, ``R_0``, ``R_1`` are analytic on their intervals: Chebyshev interpolants, checked
    against the closed form like :class:`_ChebyshevG2`.  Two powers and a Clenshaw sum per
    point instead of the incomplete beta function of non-integer parameters."""

    _DEGREES = (16, 20, 24, 28, 32, 40)

    def __init__(self, p, q, T, pieces, tangent):
        self.p, self.q, self.T = p, q, T
        self.pieces = pieces  # [(lo, hi, coef)]
        self.tangent = tangent  # (value at T, slope) for the right piece, or None

    @classmethod
    def of(cls, plan: _Plan):
        d, n = plan.d, plan.order
        if d.family != "jacobi":
            return None
        T = d.T
        if n >= 2:
            p, q = d.alpha - n + 2, d.beta - n + 2
        else:
            p, q = d.alpha + 1, d.beta + 1

        def factor(x):
            return np.exp(p * np.log(x) + q * np.log1p(-x))

        def cheb(fun, lo, hi, deg):
            z = np.cos(np.pi * (np.arange(deg + 1) + 0.5) / (deg + 1))
            x = lo + 0.5 * (hi - lo) * (z + 1.0)
            return np.polynomial.chebyshev.chebfit(z, fun(x) / factor(x), deg)

        x = np.r_[np.linspace(0.0, plan.W, 97), plan.W * np.geomspace(1e-9, 1e-2, 15),
                  plan.W * (1 - np.geomspace(1e-9, 1e-2, 15))]
        ref = plan.g2_exact(x)
        tol = _FACTORED_CHECK * max(np.max(np.abs(ref)), 1e-300)
        if n >= 2:
            deg = d.N + n - 2 + 2
            fit = cls(p, q, T, [(0.0, 1.0, cheb(lambda x: plan.g2_exact(T * x), 0.0, 1.0,
                                                 deg))], None)
            return fit if np.max(np.abs(fit(x) - ref)) <= tol else None
        # g(t) of (alpha, beta, theta) is g(T - t) of (beta, alpha, -theta)
        refl = d.with_params(alpha=d.beta, beta=d.alpha, theta=-d.theta)
        slope = 1.0 if n == 0 else 0.0  # G1(T): 1 for the smoother, g(T) = 0 for n = 1
        # the part of G2 beyond its tangent at T: the reflected G2 at T - t (n = 0: the
        # twice integrated reflected kernel; n = 1: G2 = G1 is the step response)

        def upper(x):
            if n == 0:
                return refl.kernel_primitive(T * (1.0 - x), 2)
            return -refl.kernel_primitive(T * (1.0 - x), 1)

        for deg in cls._DEGREES:  # the smallest degree that passes the check
            pieces = [(0.0, 0.5, cheb(lambda x: plan.g2_exact(T * x), 0.0, 0.5, deg)),
                      (0.5, 1.0, cheb(upper, 0.5, 1.0, deg))]
            fit = cls(p, q, T, pieces, (plan.g2_ends[1], slope))
            if np.max(np.abs(fit(x) - ref)) <= tol:
                return fit
        return None

    def __call__(self, e: np.ndarray) -> np.ndarray:
        x = np.clip(e / self.T, 0.0, 1.0)
        inside = (x > 0.0) & (x < 1.0)
        xi = np.where(inside, x, 0.5)
        with np.errstate(under="ignore"):
            fac = np.where(inside, np.exp(self.p * np.log(xi) + self.q * np.log1p(-xi)), 0.0)
        out = np.empty(x.shape)
        for k, (lo, hi, coef) in enumerate(self.pieces):
            sel = (x <= hi) if k == 0 else (x > lo)
            z = (2.0 / (hi - lo)) * (x[sel] - lo) - 1.0
            out[sel] = fac[sel] * _clenshaw(coef, z)
        if self.tangent is not None:
            g2T, slope = self.tangent
            right = x > self.pieces[0][1]
            out[right] += g2T + slope * self.T * (x[right] - 1.0)
        return out


# the polynomial form of G2 must agree with the closed form to this fraction of its peak
_POLY_CHECK = 1e-13
# ... and the factored form of non-integer Jacobi shapes (an approximation: kept at rounding)
_FACTORED_CHECK = 4e-15


def _chunk(plan: _Plan, t: np.ndarray, y: np.ndarray, bad: np.ndarray | None, s: np.ndarray,
           out: np.ndarray, code: np.ndarray) -> None:
    """Outputs at the times ``s`` (ascending, within [t[0], t[-1]]) into ``out``; the reason
    (index into REASONS, -1 valid) into ``code``.

    The nodes (samples) of an output, newest first, run from the first stamp at or after
    ``s`` to the last at or before ``s - W``: lags ``lam_0 <= 0 < ... < lam_{K-1} >= W``
    (a stamp within the snapping distance of a window end stands for it).  Outputs are
    grouped by their number of nodes K, so that every group is a dense (outputs, K) array.
    """
    W = plan.W
    snap = plan.snap_of(s)
    jhi = np.searchsorted(t, s - snap, "left")
    jlo = np.searchsorted(t, s - W + snap, "right") - 1
    code[:] = 0  # not filled, unless computed below
    out[:] = np.nan
    K = np.where(jlo < 0, 0, jhi - jlo + 1)
    order = np.argsort(K, kind="stable")
    Ks = K[order]
    for grp in np.split(order, np.flatnonzero(np.diff(Ks)) + 1):
        k = int(K[grp[0]])
        if k >= 2:
            out[grp], code[grp] = _group(plan, t, y, bad, s[grp], jhi[grp], k)


def _group(plan: _Plan, t: np.ndarray, y: np.ndarray, bad: np.ndarray | None, s: np.ndarray,
           jhi: np.ndarray, K: int):
    """Outputs with K nodes each: values and reason codes.

    Weights from ``G2`` alone: summed over its two cells, the ``G1`` terms of a node inside
    the window cancel, so that the weight of node i is ``A_i - A_{i-1}`` with
    ``A_i = (G2(e_{i+1}) - G2(e_i)) / h_i`` over the integration edges
    ``e = (0, lam_1, ..., lam_{K-2}, W)``, plus the boundary terms of ``G1(0)`` and
    ``G1(W)`` in the two end cells.
    """
    W = plan.W
    B = s.size
    ar = np.arange(K)
    idx = jhi[:, None] - ar[None, :]
    lag = s[:, None] - t[idx]  # ascending along axis 1
    h = np.diff(lag, axis=1)
    code = np.full(B, -1, dtype=np.int8)
    code[h.max(axis=1) > plan.max_gap] = 1
    if plan.degree is not None and K < plan.degree + 1:
        code[code < 0] = 2
    G = np.empty((B, K))
    G[:, 0], G[:, -1] = plan.g2_ends
    if K > 2:
        G[:, 1:-1] = plan.g2(lag[:, 1:-1])
    A = np.diff(G, axis=1)
    A /= h
    w = np.zeros((B, K))
    w[:, :-1] = A
    w[:, 1:] -= A
    g10, g1W = plan.g1_ends
    if g10 != 0.0:
        w[:, 0] -= g10 * lag[:, 1] / h[:, 0]
        w[:, 1] += g10 * lag[:, 0] / h[:, 0]
    if g1W != 0.0:
        w[:, -2] += g1W * (lag[:, -1] - W) / h[:, -1]
        w[:, -1] += g1W * (W - lag[:, -2]) / h[:, -1]
    if K > 3:
        small = h[:, 1:-1] < W / GAUSS_RATIO  # the cells with both edges inside the window
        if small.any():
            r, c = np.nonzero(small)
            _gauss_cells(plan, r, c + 1, lag, A, w)
    yy = y[idx]
    if bad is not None:
        hit = bad[idx].any(axis=1)
        code[(code < 0) & hit] = 3
    val = np.einsum("ij,ij->i", w, yy)
    if plan.degree is not None and K >= plan.degree + 1:
        D = plan.degree + 1
        x = 1.0 - (2.0 / W) * lag
        V = [None, x]  # Legendre P_j of the scaled lag; P_0 = 1
        for j in range(1, D - 1):
            prev = 1.0 if j == 1 else V[j - 1]
            V.append(((2 * j + 1) / (j + 1)) * x * V[j] - (j / (j + 1)) * prev)
        V = V[:D]

        def dot(a, b):
            if a is None and b is None:
                return np.full(B, float(K))
            if a is None or b is None:
                return (b if a is None else a).sum(axis=1)
            return np.einsum("ij,ij->i", a, b)

        resid = plan.b[None, :] - np.stack([dot(w, v) for v in V], axis=1)
        gram = np.empty((B, D, D))
        for i in range(D):
            for j in range(i, D):
                gram[:, i, j] = gram[:, j, i] = dot(V[i], V[j])
        if D == 1:
            corr = resid / gram[:, :, 0]
        elif D == 2:  # Cramer's rule: the Legendre Gram matrix is well conditioned
            g00, g01, g11 = gram[:, 0, 0], gram[:, 0, 1], gram[:, 1, 1]
            det = g00 * g11 - g01 * g01
            corr = np.stack([(g11 * resid[:, 0] - g01 * resid[:, 1]) / det,
                             (g00 * resid[:, 1] - g01 * resid[:, 0]) / det], axis=1)
        else:
            corr = np.linalg.solve(gram, resid[:, :, None])[:, :, 0]
        for j, v in enumerate(V):
            val += corr[:, j] * dot(v, yy)
    return np.where(code < 0, val, np.nan), code


def _one(plan: _Plan, t: np.ndarray, y: np.ndarray, bad: np.ndarray | None, s: float,
         jhi: int, K: int):
    """:func:`_group` for a single output (the stream's step): the same arithmetic on 1-D
    arrays, without the batch bookkeeping."""
    W = plan.W
    sl = slice(jhi - K + 1, jhi + 1)
    lag = s - t[sl][::-1]
    h = np.diff(lag)
    if h.max() > plan.max_gap:
        return math.nan, 1
    D = None if plan.degree is None else plan.degree + 1
    if D is not None and K < D:
        return math.nan, 2
    if bad is not None and bad[sl].any():
        return math.nan, 3
    G = np.empty(K)
    G[0], G[-1] = plan.g2_ends
    if K > 2:
        G[1:-1] = plan.g2(lag[1:-1])
    A = np.diff(G) / h
    w = np.zeros(K)
    w[:-1] = A
    w[1:] -= A
    g10, g1W = plan.g1_ends
    if g10 != 0.0:
        w[0] -= g10 * lag[1] / h[0]
        w[1] += g10 * lag[0] / h[0]
    if g1W != 0.0:
        w[-2] += g1W * (lag[-1] - W) / h[-1]
        w[-1] += g1W * (W - lag[-2]) / h[-1]
    if K > 3:
        small = h[1:-1] < W / GAUSS_RATIO
        if small.any():
            c = np.flatnonzero(small) + 1
            w2 = w[None, :]
            _gauss_cells(plan, np.zeros(c.size, dtype=int), c, lag[None, :], A[None, :], w2)
    yy = y[sl][::-1]
    val = float(w @ yy)
    if D is not None:
        x = 1.0 - (2.0 / W) * lag
        V = np.empty((D, K))
        V[0] = 1.0
        if D > 1:
            V[1] = x
        for j in range(1, D - 1):
            V[j + 1] = ((2 * j + 1) / (j + 1)) * x * V[j] - (j / (j + 1)) * V[j - 1]
        resid = plan.b - V @ w
        corr = np.linalg.solve(V @ V.T, resid)
        val += float(corr @ (V @ yy))
    return val, -1


def _gauss_cells(plan: _Plan, r: np.ndarray, k: np.ndarray, lag: np.ndarray, A: np.ndarray,
                 w: np.ndarray) -> None:
    """Replace the contribution of the cells ``(r, k)`` (narrow, inside the window) by
    Gauss-Legendre integrals.  A cell's contribution in the G2-only form is ``(A, -A)``,
    which is the exact one plus ``(G1(lo), -G1(hi))`` (the terms that cancel between cells):
    add the quadrature and those terms, remove ``(A, -A)``."""
    sg, wg = plan.gauss
    lo, hi = lag[r, k], lag[r, k + 1]
    width = hi - lo
    tau = lo[:, None] + width[:, None] * sg[None, :]
    gk = plan.d.kernel_derivative(tau, plan.order) * wg[None, :]
    up = (gk * sg[None, :]).sum(axis=1) * width  # int g^(n) (tau - lo) / h
    I0 = gk.sum(axis=1) * width
    g1 = plan.g1(np.stack([lo, hi]))
    a = A[r, k]
    np.add.at(w, (r, k), I0 - up + g1[0] - a)
    np.add.at(w, (r, k + 1), up - g1[1] + a)


def _evaluate(plan: _Plan, t: np.ndarray, y: np.ndarray, bad, s: np.ndarray):
    out = np.empty(s.size)
    code = np.empty(s.size, dtype=np.int8)
    if s.size == 0:
        return out, code
    # chunks of outputs with about _CHUNK_PAIRS (output, sample) pairs
    per = 2.0 + plan.W * (t.size - 1) / max(t[-1] - t[0], plan.W * 1e-300)
    step = max(1, int(_CHUNK_PAIRS / per))
    for i in range(0, s.size, step):
        sl = slice(i, min(i + step, s.size))
        _chunk(plan, t, y, bad, s[sl], out[sl], code[sl])
    return out, code


# ---------------------------------------------------------------------- checks


def _check_stamps(t, name: str = "t") -> np.ndarray:
    t = as_signal(name, t)
    t = np.asarray(t, dtype=np.float64)
    if t.ndim != 1:
        raise ValueError(f"{name} must be a 1-D array of time stamps in seconds, got shape "
                         f"{t.shape}")
    bad = ~np.isfinite(t)
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(f"{name}[{i}]={float(t[i])!r} is not finite; time stamps must be finite "
                         "seconds (drop or repair the samples without a valid stamp)")
    return t


def _check_increasing(t: np.ndarray, name: str = "t") -> None:
    if t.size < 2:
        raise ValueError(f"{name} has {t.size} sample(s); differentiating needs at least 2 "
                         "time-stamped samples (and a window's worth for a valid output)")
    step = np.diff(t)
    if not np.all(step > 0):
        i = int(np.argmax(~(step > 0)))
        what = "repeated" if step[i] == 0 else "not sorted"
        raise ValueError(
            f"{name} is {what} at index {i + 1}: {name}[{i}]={float(t[i])!r}, {name}[{i + 1}]="
            f"{float(t[i + 1])!r}; time stamps must be strictly increasing (sort the samples by "
            "time and merge or drop duplicate stamps)"
        )


def _check_values(y, n: int, nan_policy: str):
    y = np.asarray(as_signal("y", y), dtype=np.float64)
    if y.ndim != 1:
        raise ValueError(f"y must be 1-D (one sample per time stamp), got shape {y.shape}")
    if y.size != n:
        raise ValueError(f"t has {n} stamps but y has {y.size} samples; give one time stamp "
                         "per sample")
    bad = ~np.isfinite(y)
    if not bad.any():
        return y, None
    if nan_policy == "raise":
        i = int(np.argmax(bad))
        raise ValueError(f"y[{i}]={float(y[i])!r} is not finite; clean the data or pass "
                         "nan_policy='propagate' (outputs whose window holds it become NaN)")
    return np.where(bad, 0.0, y), bad


def _check_at(at, t: np.ndarray) -> np.ndarray:
    s = _check_stamps(np.atleast_1d(as_signal("at", at)), "at")
    if s.size > 1 and not np.all(np.diff(s) >= 0):
        i = int(np.argmax(~(np.diff(s) >= 0)))
        raise ValueError(f"at is not sorted at index {i + 1}: at[{i}]={float(s[i])!r} > "
                         f"at[{i + 1}]={float(s[i + 1])!r}; give the output times in "
                         "ascending order")
    out = (s < t[0]) | (s > t[-1])
    if out.any():
        i = int(np.argmax(out))
        raise ValueError(
            f"at[{i}]={float(s[i])!r} is outside the stamps [t[0], t[-1]] = "
            f"[{float(t[0])!r}, {float(t[-1])!r}]: "
            "an estimate is never extrapolated; keep the output times within the record"
        )
    return s


def _nominal_step(t: np.ndarray, ts) -> float:
    if ts is not None:
        return check_positive("ts", ts)
    return float(np.median(np.diff(t)))


def _counts(code: np.ndarray) -> dict:
    return {r: int(np.count_nonzero(code == i)) for i, r in enumerate(REASONS)}


def _gap_warning(count: int, plan: _Plan, t: np.ndarray) -> None:
    step = np.diff(t)
    i = int(np.argmax(step))
    warn(
        f"{count} output(s) dropped (NaN): their window of {plan.W:.6g} s holds a step longer "
        f"than max_gap={plan.max_gap:.6g} s (the longest step is {step[i]:.6g} s, after "
        f"t={float(t[i])!r}); pass a larger max_gap (np.inf: interpolate over any gap) or "
        "fill the record",
        GapWarning,
    )


# ---------------------------------------------------------------------- batch


def estimate(
    d: Differentiator,
    t,
    y,
    order: int,
    at=None,
    max_gap: float | None = None,
    *,
    normalize: str | None = "poly",
    tol: float = 1e-4,
    nan_policy: str = "raise",
    ts: float | None = None,
) -> IrregularEstimate:
    """Estimate ``y^(order)`` from samples on irregular time stamps (first-order hold on the
    real stamps, exact kernel integrals, per-window exactness correction).

    The method is described in :mod:`orthodiff.discrete.irregular`; the convenience method is
    :meth:`Differentiator.estimate`.

    Parameters
    ----------
    d : Differentiator
        The continuous design.
    t : array_like of float
        Time stamps in seconds, strictly increasing, finite (at least 2).
    y : array_like of float
        One sample per stamp (1-D).
    order : int
        Derivative order n.
    at : float or array_like of float, optional
        Output times (ascending, within ``[t[0], t[-1]]``); default the stamps ``t``.  An
        output between two stamps uses the sample just after it.
    max_gap : float, optional
        Longest step (seconds) a window may hold; default :data:`DEFAULT_GAP_STEPS` nominal
        steps; ``np.inf`` disables the check.
    normalize : {"poly", "doe", None}
        Least-norm correction of each window's weights to be exact for polynomials of degree
        <= order (``"poly"``), <= the degree of exactness (``"doe"``), or none.
    tol : float
        Truncation tolerance of the infinite Laguerre and Hermite kernels.
    nan_policy : {"raise", "propagate"}
        ``"raise"`` refuses NaN or inf in ``y``; ``"propagate"`` makes NaN exactly the outputs
        whose window holds a non-finite sample.
    ts : float, optional
        Nominal step (seconds) for the Laguerre/Hermite window and the default ``max_gap``;
        default the median step of ``t``.

    Returns
    -------
    IrregularEstimate

    Raises
    ------
    ValueError
        For stamps that are not finite, not strictly increasing, or fewer than 2; ``y`` of
        another length or non-finite under ``nan_policy="raise"``; ``at`` unsorted or
        outside the stamps; a bad ``order``, ``max_gap``, ``normalize``, ``tol``, ``ts``.

    Warns
    -----
    GapWarning
        If outputs were dropped for a gap (not for the warm-up).

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> t = np.cumsum(np.random.default_rng(2).uniform(0.6, 1.4, 300)) * 1e-3
    >>> r = estimate(od.Laguerre(alpha=3, N=1, T=1e-3), t, np.sin(t), order=1)
    >>> err = r.values[r.valid] - np.cos(r.time[r.valid])
    >>> bool(np.max(np.abs(err)) < 1e-5)
    True
    """
    check_choice("nan_policy", nan_policy, NAN_POLICIES)
    t = _check_stamps(t)
    _check_increasing(t)
    y, bad = _check_values(y, t.size, nan_policy)
    s = t if at is None else _check_at(at, t)
    plan = _Plan(d, order, _nominal_step(t, ts), max_gap, normalize, tol)
    out, code = _evaluate(plan, t, y, bad, s)
    counts = _counts(code)
    if counts["gap"]:
        _gap_warning(counts["gap"], plan, t)
    return IrregularEstimate(
        t=s, values=out, order=plan.order, delay=plan.delay, window=plan.W,
        max_gap=plan.max_gap, valid=code < 0, dropped=counts, normalize=normalize,
        ts=plan.ts, differentiator=plan.d,
    )


# ---------------------------------------------------------------------- stream


class IrregularStream:
    """Sample-by-sample (or chunk-by-chunk) :func:`estimate` at the sample stamps.

    Each call takes time-stamped samples in time order and returns the estimates at their
    stamps; any chunking (``step`` one pair at a time, ``process`` arrays) gives the batch
    result ``estimate(d, t, y, order, ts=ts, ...)`` to rounding.  The state is the samples
    of the last window (plus the one before it), so memory is bounded by the window.

    Parameters
    ----------
    d : Differentiator
        The continuous design.
    order : int
        Derivative order.
    ts : float, optional
        Nominal step in seconds: required for Laguerre and Hermite (their window is the FIR's
        at that step) and for the default ``max_gap``; a batch run equals the stream when it
        is given the same ``ts``.
    max_gap : float, optional
        As for :func:`estimate` (default :data:`DEFAULT_GAP_STEPS` ``* ts``).
    normalize, tol, nan_policy
        As for :func:`estimate`.

    Attributes
    ----------
    dropped : dict
        Reason -> number of outputs dropped since the last :meth:`reset` (the stream does
        not warn; it counts).
    samples_seen : int
        Samples consumed since the last :meth:`reset`.

    Raises
    ------
    ValueError
        If neither ``ts`` nor (Jacobi) ``max_gap`` decides the window and gap rule, or an
        argument breaks its rule; in :meth:`step`/:meth:`process`, for a stamp not after the
        previous one or a bad sample.

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> d = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2)
    >>> t = np.cumsum(np.random.default_rng(3).uniform(0.6, 1.4, 100)) * 1e-3
    >>> s = IrregularStream(d, 1, ts=1e-3)
    >>> out = np.r_[s.process(t[:30], t[:30]), [s.step(t[30], t[30])], s.process(t[31:], t[31:])]
    >>> bool(np.allclose(out, d.estimate(t, t, 1, ts=1e-3).values, equal_nan=True))
    True
    """

    def __init__(self, d: Differentiator, order: int, *, ts: float | None = None,
                 max_gap: float | None = None, normalize: str | None = "poly",
                 tol: float = 1e-4, nan_policy: str = "raise"):
        check_choice("nan_policy", nan_policy, NAN_POLICIES)
        if ts is None:
            family = getattr(d, "family", None)
            if family != "jacobi" or max_gap is None:
                raise ValueError(
                    "ts=None: give the nominal step ts (seconds)"
                    + (" (the window of an infinite kernel is the FIR's at that step)"
                       if family != "jacobi" else
                       " or max_gap (seconds, np.inf: no limit)")
                )
            ts = d.T  # unused by Jacobi once max_gap is given
        self.nan_policy = nan_policy
        self._plan = _Plan(d, order, ts, max_gap, normalize, tol)
        self.reset()

    @property
    def window(self) -> float:
        """The window ``W`` in seconds."""
        return self._plan.W

    @property
    def delay(self) -> float:
        """Delay of the estimates in seconds."""
        return self._plan.delay

    @property
    def max_gap(self) -> float:
        """The longest step a window may hold (seconds)."""
        return self._plan.max_gap

    @property
    def differentiator(self):
        """The realised design."""
        return self._plan.d

    def __repr__(self) -> str:
        p = self._plan
        return (f"IrregularStream(order={p.order}, window={p.W:.6g} s, delay={p.delay:.6g} s, "
                f"max_gap={p.max_gap:.6g} s, normalize={p.normalize!r}, "
                f"buffered={self._t.size}; design {p.d!r})")

    def reset(self) -> None:
        """Forget every sample (the next outputs warm up again)."""
        self._t = np.empty(0)
        self._y = np.empty(0)
        self._bad = np.empty(0, dtype=bool)
        self.dropped = {r: 0 for r in REASONS}
        self.samples_seen = 0

    def step(self, t: float, y: float) -> float:
        """One time-stamped sample in, the estimate at its stamp out (NaN if dropped).

        ``t`` and ``y`` are real numbers (a ``TypeError`` otherwise); ``t`` must be finite and
        after the previous stamp; ``y`` finite unless ``nan_policy="propagate"``.
        """
        k = self.samples_seen
        tv = check_sample(t, k, nan_policy="propagate")
        if not math.isfinite(tv):
            raise ValueError(f"stamp {k} of the stream is {tv!r}; time stamps must be finite "
                             "seconds")
        if self._t.size and not tv > self._t[-1]:
            raise ValueError(f"t={tv!r} is not after the previous stamp "
                             f"{float(self._t[-1])!r}; stamps must be strictly increasing")
        yv = check_sample(y, k, nan_policy=self.nan_policy)
        isbad = not math.isfinite(yv)
        t_all = np.append(self._t, tv)
        y_all = np.append(self._y, 0.0 if isbad else yv)
        bad = np.append(self._bad, isbad)
        plan = self._plan
        snap = float(plan.snap_of(tv))
        jhi = int(np.searchsorted(t_all, tv - snap, "left"))
        jlo = int(np.searchsorted(t_all, tv - plan.W + snap, "right")) - 1
        if jlo < 0:
            val, code = math.nan, 0
        else:
            val, code = _one(plan, t_all, y_all, bad if bad.any() else None, tv, jhi,
                             jhi - jlo + 1)
        if code >= 0:
            self.dropped[REASONS[code]] += 1
        keep = max(0, int(np.searchsorted(t_all, tv - plan.W + snap, "right")) - 1)
        self._t, self._y, self._bad = t_all[keep:], y_all[keep:], bad[keep:]
        self.samples_seen = k + 1
        return val

    def process(self, t_chunk, y_chunk) -> np.ndarray:
        """Time-stamped samples in (time order, after the previous ones), the estimates at
        their stamps out."""
        tc = _check_stamps(t_chunk, "t_chunk")
        if tc.size == 0:
            return np.empty(0)
        yc = np.asarray(as_signal("y_chunk", y_chunk), dtype=np.float64)
        if yc.shape != tc.shape:
            raise ValueError(f"t_chunk has {tc.size} stamps but y_chunk has shape {yc.shape}; "
                             "give one time stamp per sample")
        badc = ~np.isfinite(yc)
        if badc.any() and self.nan_policy == "raise":
            i = int(np.argmax(badc))
            raise ValueError(f"y_chunk[{i}]={float(yc[i])!r} is not finite; clean the data or "
                             "create the stream with nan_policy='propagate'")
        if self._t.size and not tc[0] > self._t[-1]:
            raise ValueError(f"t_chunk[0]={float(tc[0])!r} is not after the previous stamp "
                             f"{float(self._t[-1])!r}; stamps must be strictly increasing")
        if tc.size > 1 and not np.all(np.diff(tc) > 0):
            _check_increasing(tc, "t_chunk")
        t = np.concatenate([self._t, tc])
        y = np.concatenate([self._y, np.where(badc, 0.0, yc)])
        bad = np.concatenate([self._bad, badc])
        out, code = _evaluate(self._plan, t, y, bad if bad.any() else None, tc)
        for k, v in _counts(code).items():
            self.dropped[k] += v
        self.samples_seen += int(tc.size)
        # keep from the last sample at or before t_last - W (the far node of the next output)
        snap = self._plan.snap_of(t[-1:])
        keep = max(0, int(np.searchsorted(t, t[-1] - self._plan.W + snap[0], "right")) - 1)
        self._t, self._y, self._bad = t[keep:], y[keep:], bad[keep:]
        return out
