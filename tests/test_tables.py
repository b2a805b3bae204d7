"""Reproduction of the thesis' Tables 3.1 and 3.5 (Example 3.8) where they follow from the
formulas.  See docs/thesis_tables.md for every entry and the reason for each difference.

Rounding conventions: a Jacobi window is rounded to the nearest whole number of samples
(``from_cutoff(..., ts=ts)``); Laguerre/Hermite windows end where the distribution function
(3.9) of |g^(n)| reaches 1 - 1e-4, rounded up to whole samples (Hermite: also starting where it
reaches 1e-4); the mid-point rule reduces every delay by half a sample.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.polynomial import polynomial as P
from scipy import integrate, optimize

import orthodiff as od

pytestmark = pytest.mark.thesis

TS = 2e-4
W0 = 8 * math.pi * 80  # 2010.6 rad/s


@pytest.fixture(scope="module")
def sig():
    return od.examples.two_sines()


def sbr(d, n, sig):
    f = d.discretize(TS, order=n)
    xh = f.apply(sig.x)
    return f, od.metrics.sbr_db(sig.derivative(n, f.delay), xh, f.window)


def test_example_signal_is_the_thesis_signal(sig):
    assert sig.y.size == 2000 and sig.ts == TS
    assert 10 * np.log10(np.sum(sig.y**2) / np.sum((sig.y - sig.x) ** 2)) == pytest.approx(27)
    assert np.allclose(sig.x, 2.15 * np.sin(20 * np.pi * sig.t) + 0.4 * np.sin(160 * np.pi * sig.t))


# ---------------------------------------------------------------- independent derivations
# Written out from the thesis' definitions with numpy/scipy only (no orthodiff code), so the
# pinned values below do not depend on the library being right.


def _laguerre_coeffs(k, a):
    """Power-series coefficients of L_k^(a) (DLMF 18.5.12), integer a."""
    return np.array([(-1) ** j * math.comb(k + a, k - j) / math.factorial(j)
                     for j in range(k + 1)])


def _independent_laguerre_fir(alpha, N, n, T=None, wc=W0, ts=TS, tol=1e-4):
    """Taps, delay, window and T of the Laguerre FIR differentiator, from the definitions.

    theta: smallest zero of L_{N+1}^(alpha); T from (3.2b); kernel (lag form)
    g(t) = w(u) sum_m L_m(theta) L_m(u) / ||L_m||^2 / T, u = t/T, w = u^alpha e^-u,
    ||L_m||^2 = (m + alpha)! / m!; g^(n) by d/du[e^-u q(u)] = e^-u (q' - q); window: where
    the distribution function (3.9) of |g^(n)| reaches 1 - tol (scipy quad + brentq), rounded
    up; mid-point rule (delay less half a sample); least-norm tap change making the filter
    exact on s^j, j <= n (the ``normalize="poly"`` rule).
    """
    theta = min(np.roots(_laguerre_coeffs(N + 1, alpha)[::-1]).real)
    if T is None:
        q = abs(sum(P.polyval(theta, _laguerre_coeffs(m, alpha)) for m in range(N + 1)))
        T = q ** (1 / (alpha + 1)) / wc
    q = np.zeros(1)
    for m in range(N + 1):
        c = P.polyval(theta, _laguerre_coeffs(m, alpha)) * math.factorial(m) / math.factorial(
            m + alpha)
        q = P.polyadd(q, c * _laguerre_coeffs(m, alpha))
    q = P.polymul(q, [0] * alpha + [1])
    for _ in range(n):
        q = P.polysub(P.polyder(q), q)

    def g(t):
        return np.exp(-t / T) * P.polyval(t / T, q) / T ** (n + 1)

    total = integrate.quad(lambda t: abs(g(t)), 0, np.inf, limit=200)[0]
    end = optimize.brentq(
        lambda e: integrate.quad(lambda t: abs(g(t)), 0, e, limit=200)[0] / total - (1 - tol),
        T, 200 * T, xtol=1e-14)
    L = math.ceil(end / ts)
    k = np.arange(L)
    taps = ts * g((k + 0.5) * ts)
    V = np.vstack([(-k * ts) ** j for j in range(n + 1)])
    b = np.zeros(n + 1)
    b[n] = math.factorial(n)
    taps = taps + np.linalg.lstsq(V, b - V @ taps, rcond=None)[0]
    return taps, theta * T - ts / 2, L, T


def _independent_sbr(taps, delay, L, n, size=2000):
    """SBR (section 3.3.1) of causal taps on the noise-free two sines, closed-form truth."""
    t = np.arange(size) * TS
    parts = ((2.15, 10.0), (0.4, 80.0))
    x = sum(a * np.sin(2 * np.pi * f * t) for a, f in parts)
    xh = np.convolve(x, taps)[:size]
    truth = sum(a * (2 * np.pi * f) ** n * np.sin(2 * np.pi * f * (t - delay) + n * np.pi / 2)
                for a, f in parts)
    return 10 * np.log10(np.sum(truth[L:] ** 2) / np.sum((truth[L:] - xh[L:]) ** 2))


def _hermite_T(wc, level_db=-3.0):
    """Hermite N = 1 at theta = 1/sqrt(2) (zero of H_2): g(u) = e^-u^2 (1 + 2 theta u)/sqrt(pi)
    has |G(nu)|^2 = e^(-nu^2/2) (1 + nu^2/2) (nu = w T); T puts |G(wc)| at level_db."""
    nu = optimize.brentq(lambda v: np.exp(-v * v / 2) * (1 + v * v / 2) - 10 ** (level_db / 10),
                         0.1, 10.0, xtol=1e-15)
    return nu / wc


def test_table_3_1_parameters():
    jac = od.Jacobi.from_cutoff(W0, alpha=3, beta=3, N=1)
    lag = od.Laguerre.from_cutoff(W0, alpha=3, N=1)
    her = od.Hermite.from_cutoff(W0, N=1, mu=90e-3)
    # Laguerre (3.2b): theta = 5 - sqrt(5) (smallest zero of L_2^(3), x^2 - 10x + 20 = 0),
    # q = |L_0 + L_1(theta)| = |1 + 4 - theta| = sqrt(5): T = 5^(1/8) / w0 = 0.60819 ms (the
    # table prints 0.6 ms)
    assert lag.T == pytest.approx(5 ** (1 / 8) / W0, rel=1e-12)
    assert lag.T == pytest.approx(_independent_laguerre_fir(3, 1, 1)[3], rel=1e-12)
    # Hermite: |G(w0)| = -3 dB from the closed-form spectrum: 0.91020 ms (table: 0.91 ms)
    assert her.T == pytest.approx(_hermite_T(W0), rel=1e-9)
    assert her.T == pytest.approx(0.91020e-3, abs=5e-9)
    # Jacobi: (3.6) gives 3.787 ms (the table prints 3.6 ms; see docs/thesis_tables.md)
    assert jac.T == pytest.approx(3.7866e-3, rel=1e-4)
    # delays (continuous, in samples) at the table's printed T: Jacobi 6, Laguerre 8
    assert od.Jacobi(alpha=3, beta=3, N=1, T=3.6e-3).delay / TS == pytest.approx(6.0)
    assert round(od.Laguerre(alpha=3, N=1, T=0.6e-3).delay / TS) == 8


def test_table_3_1_windows():
    jac = od.Jacobi.from_cutoff(W0, alpha=3, beta=3, N=1, ts=TS).discretize(TS, 1)
    assert jac.window == 19  # 18.93 samples rounded (table: 17, see docs/thesis_tables.md)
    lag = od.Laguerre.from_cutoff(W0, alpha=3, N=1).discretize(TS, 1)
    her = od.Hermite.from_cutoff(W0, N=1, mu=90e-3).discretize(TS, 1)
    # the truncation rule is exact: 1 - 1e-4 of the mass of |g'|, rounded up
    assert lag.window == _independent_laguerre_fir(3, 1, 1)[2] == 54  # table: 55
    assert her.window == 29  # table: 28 (docs/thesis_tables.md: equal tails of 1e-4)
    # Hermite delay 10.53 samples (docs/thesis_tables.md; the table's 9 needs a shorter start)
    assert her.delay / TS == pytest.approx(10.5294, abs=1e-4)


@pytest.mark.parametrize(
    "make, n, thesis",
    [
        (lambda: od.Jacobi.from_cutoff(W0, alpha=3, beta=3, N=1, ts=TS), 1, 44.08),  # Table 3.1
        (lambda: od.Jacobi.from_cutoff(W0, alpha=12, beta=12, N=1, ts=TS), 2, 28.61),  # 3.5
        (lambda: od.Laguerre(alpha=12, N=1, T=0.5e-3), 2, 16.43),  # Table 3.5, printed T
        (lambda: od.Hermite.from_cutoff(W0, N=1, mu=91e-3), 2, 39.01),  # Table 3.5
    ],
)
def test_sbr_matches_thesis(make, n, thesis, sig):
    _, s = sbr(make(), n, sig)
    assert s == pytest.approx(thesis, abs=0.5)


@pytest.mark.parametrize(
    "make, n, ours",
    [
        (lambda: od.Jacobi.from_cutoff(W0, alpha=3, beta=3, N=1, ts=TS), 1, 44.13),  # 3.1
        (lambda: od.Jacobi.from_cutoff(W0, alpha=12, beta=12, N=1, ts=TS), 2, 28.54),  # 3.5
        (lambda: od.Hermite.from_cutoff(W0, N=1, mu=91e-3), 2, 38.72),  # 3.5
    ],
)
def test_sbr_equals_the_ours_column_of_docs(make, n, ours, sig):
    """The "ours" SBR of docs/thesis_tables.md to its printed digits (the CLI prints 44.13)."""
    _, s = sbr(make(), n, sig)
    assert s == pytest.approx(ours, abs=0.005)


@pytest.mark.parametrize(
    "alpha, n, T, ours",
    [
        (3, 1, None, 27.85),  # Table 3.1: thesis 24.82 (docs/thesis_tables.md)
        (12, 2, None, 14.45),  # Table 3.5 at the formula's T = 0.5505 ms (thesis 16.43 ...)
        (12, 2, 0.5e-3, 16.43),  # ... which the printed T = 0.5 ms reproduces
    ],
)
def test_laguerre_sbr_equals_its_independent_derivation(alpha, n, T, ours, sig):
    """Our Laguerre SBR (differs from the thesis' 24.82 dB for n = 1, docs/thesis_tables.md)
    equals the one derived from the definitions without orthodiff, window and taps included."""
    taps, delay, L, T = _independent_laguerre_fir(alpha, 1, n, T)
    f, s = sbr(od.Laguerre(alpha=alpha, N=1, T=T), n, sig)
    assert f.window == L and f.delay == pytest.approx(delay, abs=1e-15)
    np.testing.assert_allclose(f.taps, taps, rtol=0, atol=1e-12 * np.abs(taps).max())
    ref = _independent_sbr(taps, delay, L, n)
    assert s == pytest.approx(ref, abs=1e-9)
    assert ref == pytest.approx(ours, abs=0.005)


def test_hermite_first_order_sbr_is_pinned(sig):
    """Table 3.1 Hermite: 40.51 dB (thesis 34.84 dB; docs/thesis_tables.md explains the
    truncation difference).  Pinned: no independent derivation of the Hermite window here."""
    _, s = sbr(od.Hermite.from_cutoff(W0, N=1, mu=90e-3), 1, sig)
    assert s == pytest.approx(40.51, abs=0.005)


def test_table_3_5_parameters():
    jac = od.Jacobi.from_cutoff(W0, alpha=12, beta=12, N=1, ts=TS)
    f = jac.discretize(TS, 2)
    # T on the grid: 53.28 samples -> 53 -> 10.6 ms; delay theta T with theta the smallest
    # zero of P_2^(12,12) rescaled to [0, 1]: 1/2 - 1/(2 sqrt(27)) (P_2 zeros +-1/sqrt(2a+3))
    theta = 0.5 - 0.5 / math.sqrt(2 * 12 + 3)
    assert jac.T == pytest.approx(53 * TS, rel=1e-12)
    assert jac.delay / TS == pytest.approx(53 * theta, rel=1e-9)  # 21.40 (table: 21)
    assert f.delay / TS == pytest.approx(53 * theta - 0.5, rel=1e-9)  # 20.90
    assert f.window == 53  # table: 52 (the toolbox floors T to 10 ms)
    lag = od.Laguerre.from_cutoff(W0, alpha=12, N=1)
    _, delay, L, T = _independent_laguerre_fir(12, 1, 2)
    assert lag.T == pytest.approx(T, rel=1e-12)  # 0.5505 ms (table prints 0.5 ms)
    assert lag.delay / TS == pytest.approx(28.2357, abs=1e-4)  # table: 28
    assert lag.discretize(TS, 2).window == L == 95  # table: 97
    assert od.Laguerre(alpha=12, N=1, T=0.5e-3).discretize(TS, 2).window == 86
    her = od.Hermite.from_cutoff(W0, N=1, mu=91e-3)
    assert her.T == pytest.approx(_hermite_T(W0), rel=1e-9)
    fh = her.discretize(TS, 2)
    assert fh.window == 30  # table: 34 (docs/thesis_tables.md)
    assert fh.delay / TS == pytest.approx(11.3583, abs=1e-4)  # table: 13
