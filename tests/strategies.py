"""Hypothesis strategies for valid differentiator parameters."""

from __future__ import annotations

from hypothesis import strategies as st

import orthodiff as od

orders = st.integers(min_value=0, max_value=2)
Ns = st.integers(min_value=0, max_value=3)
thetas = st.sampled_from(["min-delay", "delay-free"])


def _exp(lo, hi):
    return st.floats(min_value=lo, max_value=hi, allow_nan=False, allow_infinity=False)


@st.composite
def jacobi(draw, order=None, margin=0.3):
    n = draw(orders) if order is None else order
    a = draw(_exp(max(-0.9, n - 1 + margin), 7.0))
    b = draw(_exp(max(-0.9, n - 1 + margin), 7.0))
    N = draw(Ns)
    th = "min-delay" if N == 0 else draw(thetas)
    return od.Jacobi(alpha=a, beta=b, N=N, T=1.0, theta=th), n


@st.composite
def laguerre(draw, order=None, margin=0.3):
    n = draw(orders) if order is None else order
    a = draw(_exp(max(-0.9, n - 1 + margin), 7.0))
    N = draw(Ns)
    th = "min-delay" if N == 0 else draw(thetas)
    return od.Laguerre(alpha=a, N=N, T=1.0, theta=th), n


@st.composite
def hermite(draw, order=None):
    n = draw(orders) if order is None else order
    N = draw(Ns)
    # delay-free Hermite extrapolates far outside the Gaussian: keep mu/T moderate there
    th = "min-delay" if N == 0 else draw(thetas)
    mu = draw(_exp(0.1, 2.0)) if th == "delay-free" else 6.0
    return od.Hermite(N=N, T=1.0, mu=mu, theta=th), n


any_family = st.one_of(jacobi(), laguerre(), hermite())
