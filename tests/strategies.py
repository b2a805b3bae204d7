"""Hypothesis strategies for valid differentiator parameters.

The time scale T is drawn log-uniformly over five decades (1 ms to 100 s) and the Hermite
centre mu in proportion to it, so properties are checked at every scale, not only at T = 1:
tests must scale their lags and tolerances with ``d.T``.
"""

from __future__ import annotations

from hypothesis import strategies as st

import orthodiff as od

orders = st.integers(min_value=0, max_value=2)
Ns = st.integers(min_value=0, max_value=3)
thetas = st.sampled_from(["min-delay", "delay-free"])


def _exp(lo, hi):
    return st.floats(min_value=lo, max_value=hi, allow_nan=False, allow_infinity=False)


#: log10 of the time scale T in seconds
log10_T = _exp(-3.0, 2.0)


def _T(draw):
    return float(10.0 ** draw(log10_T))


def _dyadic_T(draw):
    """T = 2^k over the same decades.  Jacobi kernels are evaluated through u = 1 - 2 t / T,
    so near the lag-T end 1 + u carries a relative rounding error eps T / (T - t) unless T is
    a power of two; the quadrature of the tests probes to 1e-12 T of that end, where an
    integrable singularity (beta < n) turns it into a 1e-8 error of the integral."""
    return float(2.0 ** draw(st.integers(-10, 7)))


@st.composite
def jacobi(draw, order=None, margin=0.3):
    n = draw(orders) if order is None else order
    a = draw(_exp(max(-0.9, n - 1 + margin), 7.0))
    b = draw(_exp(max(-0.9, n - 1 + margin), 7.0))
    N = draw(Ns)
    th = "min-delay" if N == 0 else draw(thetas)
    return od.Jacobi(alpha=a, beta=b, N=N, T=_dyadic_T(draw), theta=th), n


@st.composite
def laguerre(draw, order=None, margin=0.3):
    n = draw(orders) if order is None else order
    a = draw(_exp(max(-0.9, n - 1 + margin), 7.0))
    N = draw(Ns)
    th = "min-delay" if N == 0 else draw(thetas)
    return od.Laguerre(alpha=a, N=N, T=_T(draw), theta=th), n


@st.composite
def hermite(draw, order=None):
    n = draw(orders) if order is None else order
    N = draw(Ns)
    # delay-free Hermite extrapolates far outside the Gaussian: keep mu/T moderate there
    th = "min-delay" if N == 0 else draw(thetas)
    mu_over_T = draw(_exp(0.1, 2.0)) if th == "delay-free" else draw(_exp(3.0, 12.0))
    T = _T(draw)
    return od.Hermite(N=N, T=T, mu=mu_over_T * T, theta=th), n


any_family = st.one_of(jacobi(), laguerre(), hermite())
