"""Holes of the session-6 partial re-run of discrete/iir.py (docs/mutation_runs/
iir_s6_partial.md): ``IIRFilter.settling_samples`` against its definition by brute force."""

import math

import numpy as np
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy import signal, special

from orthodiff.discrete.iir import IIRFilter


def _filter(p: float, m: int) -> IIRFilter:
    """An m-fold real pole at p (an all-pole filter, no design behind it)."""
    a = np.poly([p] * m)
    b = np.r_[1.0, np.zeros(m)]
    return IIRFilter(sos=signal.tf2sos(b, a), b=b, a=a, ts=1.0, order=0, delay=0.0)


def _brute(p: float, m: int, tol: float):
    """The documented count: the first sample K >= 1 from which the envelope
    ``p^k k^(m-1) / (m-1)!`` stays below tol, by evaluating it at every k (in logs), and the
    margin of the decisive comparison (to leave out draws that tie to rounding)."""
    k = np.arange(1, 2_000_001, dtype=float)
    excess = k * math.log(p) + (m - 1) * np.log(k) - special.gammaln(m) - math.log(tol)
    above = np.flatnonzero(excess >= 0)
    K = 1 if above.size == 0 else int(above[-1]) + 2
    near = np.min(np.abs(excess[max(K - 3, 0):K + 1]))
    return K, near


@given(p=st.floats(1e-6, 0.999), m=st.integers(1, 4), lt=st.floats(-12.0, -0.05))
def test_settling_samples_is_the_first_sample_from_which_the_envelope_stays_below_tol(
        p, m, lt):
    # settling_samples 50-54 (the peak's bracket), 56, 57, 60, 61, 63, 67 (the bracket and
    # its doubling), 78-99 (brentq's tolerances and the rounding fix-ups around its root)
    tol = 10.0**lt
    f = _filter(p, m)
    q = float(np.max(np.abs(np.roots(f.a))))  # the roots of (z - p)^m as numpy finds them
    assume(q < 1.0)
    want, near = _brute(q, m, tol)
    assume(near > 1e-9)  # not a tie of the envelope with tol to rounding
    assert f.settling_samples(tol) == want


def test_settling_of_a_fast_pole_counts_the_samples_above_tol():
    # settling_samples 50 (the search starts at 2): p = 1e-5, tol = 1e-8: p >= tol > p^2
    assert _filter(1e-5, 1).settling_samples(1e-8) == 2
    assert _filter(1e-5, 1).settling_samples(1e-4) == 1
    # 57 (``excess(lo) < 1``): the first sample is above tol by less than a factor e
    assert _filter(1e-3, 1).settling_samples(5e-4) == 2
    # 52 (the peak bracket (m + 1) / -ln p): a loose tol, p = 0.5: 0.5^3 >= 0.1 > 0.5^4
    assert _filter(0.5, 1).settling_samples(0.1) == 4
    assert _filter(0.5, 1).settling_samples(0.3) == 2  # the root (1.7) before 2 / ln 2
    assert _filter(0.5, 1).settling_samples(0.6) == 1


def test_settling_of_a_double_pole_whose_first_sample_is_below_tol_but_its_peak_is_not():
    # settling_samples 53 (the peak bracket (m - 2) / -ln p): for m = 2 the search must start
    # at the envelope's peak k = 1 / -ln p, not at 1 where it is still below tol
    f = _filter(0.9, 2)
    q = float(np.max(np.abs(np.roots(f.a))))
    want, near = _brute(q, 2, 0.95)
    assert near > 1e-6 and want > 10
    assert f.settling_samples(0.95) == want
