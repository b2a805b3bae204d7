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


def test_table_3_1_parameters():
    jac = od.Jacobi.from_cutoff(W0, alpha=3, beta=3, N=1)
    lag = od.Laguerre.from_cutoff(W0, alpha=3, N=1)
    her = od.Hermite.from_cutoff(W0, N=1, mu=90e-3)
    # Laguerre and Hermite T agree with the table to its printed precision
    assert round(lag.T * 1e4) / 1e4 == pytest.approx(0.6e-3)
    assert round(her.T * 1e5) / 1e5 == pytest.approx(0.91e-3)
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
    assert abs(lag.window - 55) <= 1  # table: 55
    assert abs(her.window - 28) <= 1  # table: 28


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
    "make, n, ours, thesis",
    [
        (lambda: od.Laguerre.from_cutoff(W0, alpha=3, N=1), 1, 27.85, 24.82),
        (lambda: od.Hermite.from_cutoff(W0, N=1, mu=90e-3), 1, 40.51, 34.84),
    ],
)
def test_sbr_entries_that_do_not_follow_from_the_formulas(make, n, ours, thesis, sig):
    """Documented differences (docs/thesis_tables.md): pinned so a change is noticed."""
    _, s = sbr(make(), n, sig)
    assert s == pytest.approx(ours, abs=0.05)
    assert abs(s - thesis) > 2


def test_table_3_5_parameters():
    jac = od.Jacobi.from_cutoff(W0, alpha=12, beta=12, N=1, ts=TS)
    f = jac.discretize(TS, 2)
    assert jac.delay / TS == pytest.approx(21.40, abs=0.01)  # table: 21 (whole samples)
    assert abs(f.window - 52) <= 1  # table: 52 (formula: 53.28 samples -> 53)
    lag = od.Laguerre.from_cutoff(W0, alpha=12, N=1)
    assert round(lag.delay / TS) == 28  # table: 28 (at the formula's T = 0.5505 ms)
    her = od.Hermite.from_cutoff(W0, N=1, mu=91e-3)
    assert round(her.T * 1e5) / 1e5 == pytest.approx(0.91e-3)
