"""Tests that fail on the wrong answers a mutation audit found unnoticed (issue 15).

Each group names the one-line change ("mutation") it was checked to kill by applying it to the
source by hand, and the independent fact it checks it against: a quadrature by
``scipy.integrate.quad``, a worst case found by search, the spectrum itself, scipy's group delay
of the composed filter, or the decay of an impulse response run through ``scipy.signal``.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate, signal

import orthodiff as od
from orthodiff.discrete.analysis import error_norm

TS = 1e-3


# ------------------------------------------------------------------ quadrature rules of the taps
# Mutations killed: the trapezoidal end weights not halved (``taps[0] *= 0.5`` /
# ``taps[-1] *= 0.5`` deleted), the mid-point rule sampling cell edges instead of centres, the
# zoh cell integrals shifted or of the wrong sign, the foh hat weights swapped (``rising`` and
# ``falling`` exchanged).  normalize=None: the tap correction would absorb a wrong rule into
# the moment conditions and hide it.
#
# Independent fact: each tap is the rule's weight of the kernel derivative g^(n) over the lag
# window, computed here by scipy.integrate.quad (zoh: the integral over the cell; foh: against
# the hat function of the sample) or by the point rule it names (midpoint: cell centres;
# trapezoidal: cell edges, the two end weights halved), and the trapezoidal taps lie within the
# rule's own error bound (ts^2 / 3 max|g^(n+1)|) of the exact hat integral.  The designs have
# alpha = order, so that g^(n) does not vanish at lag 0 and the end weights matter.

def _designs(order):
    return [
        od.Jacobi(alpha=order, beta=order + 1, N=1, T=16 * TS),
        od.Laguerre(alpha=order, N=1, T=4 * TS),
        od.Hermite(N=1, T=3 * TS, mu=60 * TS),
    ]


def _hat_integral(d, n, k, L):
    """int g^(n)(t) hat_k(t) dt over the window [0, L ts], hat_k(t) = max(0, 1 - |t/ts - k|)."""
    total = 0.0
    for a, b, up in ((k - 1, k, True), (k, k + 1, False)):
        if a < 0 or b > L:
            continue

        def f(t, a=a, up=up):
            s = t / TS - a
            return float(d.kernel_derivative(np.array([t]), n)[0]) * (s if up else 1.0 - s)

        total += integrate.quad(f, a * TS, b * TS, epsabs=0.0, epsrel=1e-11, limit=200)[0]
    return total


@pytest.mark.parametrize("order", [0, 1, 2])
@pytest.mark.parametrize("family", ["jacobi", "laguerre", "hermite"])
def test_raw_taps_follow_their_quadrature_rule(family, order):
    d0 = _designs(order)[["jacobi", "laguerre", "hermite"].index(family)]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # every design here is well sampled
        fs = {m: d0.discretize(TS, order=order, method=m, normalize=None)
              for m in ("midpoint", "trapezoidal", "zoh", "foh")}
    d = fs["midpoint"].differentiator  # the realised design (Hermite: shifted centre)
    L = fs["midpoint"].window
    g = lambda t: d.kernel_derivative(np.asarray(t, dtype=float), order)  # noqa: E731
    scale = float(np.max(np.abs(TS * g(np.linspace(0, L * TS, 20 * L + 1)))))
    k = np.arange(L)
    # the point rules: cell centres; cell edges with the end weights halved
    np.testing.assert_allclose(fs["midpoint"].taps, TS * g((k + 0.5) * TS), rtol=1e-13,
                               atol=1e-13 * scale)
    w = np.ones(L + 1)
    w[[0, -1]] = 0.5
    np.testing.assert_allclose(fs["trapezoidal"].taps, w * TS * g(np.arange(L + 1) * TS),
                               rtol=1e-13, atol=1e-13 * scale)
    # zoh: the exact integral of g^(n) over each cell
    zoh = [integrate.quad(lambda t: float(g([t])[0]), i * TS, (i + 1) * TS, epsabs=0.0,
                          epsrel=1e-11, limit=200)[0] for i in range(L)]
    np.testing.assert_allclose(fs["zoh"].taps, zoh, rtol=1e-8, atol=1e-10 * scale)
    # foh: the exact integral against the hat function of each sample
    hat = np.array([_hat_integral(d, order, i, L) for i in range(L + 1)])
    np.testing.assert_allclose(fs["foh"].taps, hat, rtol=1e-8, atol=1e-10 * scale)
    # the trapezoid rule is the hat integral with g^(n) frozen at the sample: within
    # ts^2/3 max|g^(n+1)| (interior, ts^2/6 at the ends) of it, the Lipschitz constant measured
    # as the largest slope of g^(n) on a fine grid of each sample's support
    fine = np.linspace(0.0, L * TS, 400 * L + 1)
    slope = np.abs(np.diff(g(fine))) / np.diff(fine)
    lip = np.array([slope[max(0, 400 * (i - 1)): 400 * (i + 1)].max() for i in range(L + 1)])
    reach = np.where((np.arange(L + 1) == 0) | (np.arange(L + 1) == L), 1 / 6, 1 / 3)
    gap = np.abs(fs["trapezoidal"].taps - hat)
    assert np.all(gap <= 1.01 * reach * TS**2 * lip + 1e-12 * scale), (gap, reach * TS**2 * lip)
    # the delays: half a sample earlier for the cell rules centred on the cell (midpoint, zoh)
    for m, shift in (("midpoint", TS / 2), ("zoh", TS / 2), ("trapezoidal", 0), ("foh", 0)):
        assert fs[m].delay == pytest.approx(d.delay - shift, rel=1e-12, abs=1e-15)
        assert fs[m].window == L + (m in ("trapezoidal", "foh"))


def _laguerre_alpha1_continuous(w):
    """(i w) G(w) of Laguerre(alpha=1, N=1, T=5 ts) from its kernel samples alone.

    On [0, inf) the kernel is p(t) exp(-t/T) with p a polynomial of degree alpha + N = 2;
    p is fitted (exactly, degree 4 allowed) to samples of ``kernel``, and each t^m exp(-t/T)
    has the Fourier transform m! / (1/T + i w)^(m+1).
    """
    d = od.Laguerre(alpha=1, N=1, T=5 * TS)
    t = np.linspace(0.0, 20 * d.T, 200)
    p = np.polynomial.Polynomial.fit(t / d.T, d.kernel(t) * np.exp(t / d.T), 4).convert()
    c = p.coef
    assert np.allclose(c[3:], 0.0, atol=1e-9 * np.max(np.abs(c)))  # really degree 2
    assert abs(c[0]) <= 1e-9 * np.max(np.abs(c))  # g(0) = 0: (i w) G is the transform of g'
    s = 1.0 / d.T + 1j * w
    G = sum(cm / d.T**m * math.factorial(m) / s ** (m + 1) for m, cm in enumerate(c[:3]))
    return 1j * w * G


@pytest.mark.parametrize("normalize, pinned", [(None, -14.90), ("poly", -14.88)])
def test_laguerre_trapezoidal_error_norm_is_derived_independently(normalize, pinned):
    """J (3.12) of Laguerre(alpha=1, N=1, T=5 ts), order 1, trapezoidal: -14.9 dB.

    Mutation killed: the trapezoidal end weights not halved (J goes to -4.7 dB).  Independent
    derivation: the FIR response of the taps summed directly, the continuous response as the
    Fourier transform of the kernel's fitted closed form (polynomial times exponential), and J
    as the ratio of the two integrals over [0, pi/ts] by Gauss-Legendre (400 nodes, converged
    to 1e-3 dB here); the pinned value is this derivation rounded to 0.01 dB.
    """
    d = od.Laguerre(alpha=1, N=1, T=5 * TS)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", od.DesignWarning)  # the kernel jumps at lag 0
        f = d.discretize(TS, order=1, method="trapezoidal", normalize=normalize)
    x, wq = np.polynomial.legendre.leggauss(400)
    omega = math.pi / TS
    w = 0.5 * omega * (x + 1)
    k = np.arange(f.window)
    hd = np.exp(-1j * np.outer(w, k * TS)) @ f.taps * np.exp(1j * w * (d.delay - f.delay))
    hc = _laguerre_alpha1_continuous(w)
    J = float(np.abs(hd - hc) ** 2 @ wq / (np.abs(hc) ** 2 @ wq))
    assert 10 * math.log10(J) == pytest.approx(pinned, abs=0.01)
    assert error_norm(f) == pytest.approx(10 * math.log10(J), abs=0.01)


# ------------------------------------------------------------------ recursive bounds are tight
# Mutations killed: ``RecursiveJacobi.error_bound`` multiplied by 100; the quantisation bound of
# the (anti)symmetric designs multiplied by 10 (or summed over both parities, as before issue
# 15: 0.37 integer units where the rounding is exact).  Independent facts: the worst-case input
# of an FIR error sum_i e_i x[k-i] with |x| <= xmax is x[k-i] = xmax sign(e_i), which the
# recursion is run on; and the realised tap error of a search over the tap bits reaches the
# a-priori quantisation bound to within the stated factor.

_RECURSIVE_DESIGNS = [
    (od.Jacobi(alpha=2, beta=3, N=0, T=15 * TS), 1),  # no symmetry
    (od.Jacobi(alpha=3, beta=3, N=1, T=17 * TS), 1),  # no symmetry (N = 1)
    (od.Jacobi(alpha=2, beta=2, N=0, T=15 * TS), 0),  # symmetric taps
    (od.Jacobi(alpha=3, beta=3, N=0, T=17 * TS), 1),  # antisymmetric taps
    (od.Jacobi(alpha=3, beta=3, N=0, T=17 * TS), 2),  # symmetric taps
]


def _recursive(d, order, bits, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", od.QuantizationWarning)  # few bits on purpose
        return d.to_recursive(TS, order=order, bits=bits, **kw)


@pytest.mark.parametrize("d, order", _RECURSIVE_DESIGNS)
def test_recursive_error_bound_is_reached_by_the_worst_case_input(d, order):
    for bits in (10, 14):
        f = _recursive(d, order, bits, input_bits=12)
        fir = f.reference_fir()
        e = f.quantized_taps - fir.taps
        xmax = 2 ** 11
        x = np.zeros(3 * f.window)
        k = 2 * f.window  # the output whose window holds the worst-case input
        # the counts' range is [-xmax, xmax - 1]: the bound's xmax is reached to 1/xmax
        x[k - np.arange(f.window)] = np.where(e > 0, xmax - 1, -xmax)
        realised = abs(f.apply(x)[k] - fir.apply(x)[k])
        bound = f.error_bound()
        assert bound == pytest.approx(np.sum(np.abs(e)) * xmax, rel=1e-12)
        assert 0.99 * bound <= realised <= bound * (1 + 1e-9)


@pytest.mark.parametrize("d, order", _RECURSIVE_DESIGNS)
def test_quantization_bound_is_reached_within_a_factor_two(d, order):
    ratios = []
    for bits in range(6, 36):
        f = _recursive(d, order, bits)
        fir = f.reference_fir()
        lam = 1.0 / f.scale
        realised = float(np.linalg.norm(np.array(f.integer_taps, dtype=float) - lam * fir.taps))
        # the a-priori bound holds (the float scale adds ~1e-16 relative)
        assert realised <= f.quantization_bound * (1 + 1e-9) + 1e-12 * lam * np.linalg.norm(
            fir.taps)
        ratios.append(realised / f.quantization_bound)
    assert f.symmetric == (d.alpha == d.beta and d.N == 0)
    # Babai rounding errors d_j are spread over [-1/2, 1/2]: thirty roundings come close to
    # the worst case (measured: 0.66-0.98 over these designs)
    assert max(ratios) >= 0.5, ratios


def test_quantization_bound_of_an_exactly_rounded_antisymmetric_design_is_zero():
    """Jacobi(1, 1, N=0), order 1: linear antisymmetric taps.  The only rounded component
    (the constant) is symmetric and cancels with the mirror image: the integer taps are the
    exact multiple of the float taps and the bound says so."""
    f = _recursive(od.Jacobi(alpha=1, beta=1, N=0, T=20 * TS), 1, 8)
    lam = 1.0 / f.scale
    assert f.symmetric
    assert np.allclose(np.array(f.integer_taps) / lam, f.reference_fir().taps, rtol=1e-14)
    assert f.quantization_bound <= 1e-9


def test_documents_with_the_looser_symmetric_bound_still_load():
    """A document written before the parity-aware bound (quantisation_bound 1.10 for the
    golden recursive_lsb design, now 0.745) still loads and keeps its value (a larger bound is
    still a bound); a stored bound below the proven one is refused."""
    import json

    from orthodiff.export import from_dict

    d = json.loads((Path(__file__).parent / "golden" / "recursive_lsb.json").read_text())
    proven = d["quantisation_bound"]
    assert proven == pytest.approx(0.7447825789175044, rel=1e-12)
    d["quantisation_bound"] = 1.1009583893136017  # the value written before issue 15
    assert from_dict(d).quantization_bound == 1.1009583893136017
    d["quantisation_bound"] = 0.5 * proven
    with pytest.raises(ValueError, match="quantisation_bound"):
        from_dict(d)


# ------------------------------------------------------------------ the lower spectral envelope
# Mutations killed: the lower envelope (3.4) halved (or the upper doubled) in
# ``Jacobi.envelopes``.  Independent fact: the amplitude |(i w)^n G(w)| itself (closed form,
# checked against Fourier integrals of the kernel in test_spectra.py) touches the envelopes:
# at every local minimum of |G| / lower and local maximum of |G| / upper for w T in [60, 150]
# (the asymptotic range, 14 touching points each) the ratio is within 3 % of 1.

@pytest.mark.parametrize("d, n", [
    (od.Jacobi(alpha=2, beta=3, N=0, T=2e-3), 0),
    (od.Jacobi(alpha=3, beta=4, N=1, T=2e-3), 2),
    (od.Jacobi(alpha=2.5, beta=1.5, N=2, T=5e-2), 1),
    (od.Jacobi(alpha=3, beta=3, N=1, T=1.0), 1),  # alpha = beta: lower > 0 since theta != 0
])
def test_spectral_envelopes_touch_the_amplitude(d, n):
    from orthodiff.spectra import envelopes

    w = np.linspace(60.0, 150.0, 9001) / d.T
    amp = np.abs(d.frequency_response(w, n))
    lower, upper = envelopes(d, w, n)
    np.testing.assert_array_equal((lower, upper), d.envelopes(w, n))
    rl, ru = amp / lower, amp / upper
    at_min = signal.argrelextrema(rl, np.less)[0]
    at_max = signal.argrelextrema(ru, np.greater)[0]
    assert at_min.size >= 10 and at_max.size >= 10
    assert np.all(np.abs(rl[at_min] - 1) <= 0.03), rl[at_min]
    assert np.all(np.abs(ru[at_max] - 1) <= 0.03), ru[at_max]
    # and between the touching points the amplitude stays inside (asymptotically)
    assert np.all(rl >= 0.97) and np.all(ru <= 1.03)


# ------------------------------------------------------------------ residual delay with a notch
# Mutation killed: ``LinearResidual.delay`` ignoring ``post.delay`` (0.35 samples for the
# thesis' notch at 946.1 rad/s, Q = 30, ts = 0.1 ms).  Independent fact:
# scipy.signal.group_delay of the composed transfer function notch(z) * gain H(z) of each
# input at 1e-4 rad/sample (for the IIR cascade the sum over its second-order sections), where
# the group delay of a differentiator exact beyond its order (normalize="doe", N = 1; the IIR
# realisation of such a design) is its delay to O(w^2) (3e-4 samples here).  (The thesis'
# collision residual uses normalize="poly", whose own low-frequency group delay differs from
# its delay by 0.2 samples: not a clean oracle.)

@pytest.mark.parametrize("realization", ["fir", "iir"])
def test_residual_delay_includes_the_notch_delay(realization):
    from orthodiff.detection import LinearResidual, NotchFilter, ResidualTerm

    ts = 1e-4
    d = od.Laguerre(alpha=3, N=1, T=1.5e-3)
    if realization == "fir":
        f1, f2 = (d.discretize(ts, order=n, normalize="doe") for n in (1, 2))
    else:
        f1, f2 = (d.to_iir(ts, order=n) for n in (1, 2))
    notch = NotchFilter(w0=946.1, Q=30.0, ts=ts)
    # one derivative order per input (a mix of orders has no constant low-frequency delay)
    res = LinearResidual([ResidualTerm(f2, 1.5, "y"), ResidualTerm(f1, -2.0, "v")],
                         post=notch, fold_gains=False)
    assert notch.delay > 0.3 * ts  # the mutation would show
    w = [1e-4]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # H(1) = 0: a derivative filter
        notch_gd = signal.group_delay((notch.b, notch.a), w=w)[1][0]
        for t in res.terms:
            f = t.filter
            if realization == "fir":
                (b, a), sections = (np.convolve(notch.b, f.taps), notch.a), []
            else:  # a cascade: the group delays of its sections add (well conditioned)
                (b, a), sections = (notch.b, notch.a), list(f.sos)
            gd = signal.group_delay((b, a), w=w)[1][0] + sum(
                signal.group_delay((sec[:3], sec[3:]), w=w)[1][0] for sec in sections)
            assert gd == pytest.approx(res.delay / ts, abs=0.01), (t.input, gd)
    assert notch_gd == pytest.approx(notch.delay / ts, abs=1e-3)


# ------------------------------------------------------------------ IIR settling, repeated poles
# Mutation killed: ``IIRFilter.settling_samples`` ignoring the pole multiplicity (``m = 1``:
# 516 instead of 1396 samples for the 6-fold pole below).  Independent fact: the impulse
# response of the recursion 1 / (1 - p z^-1)^m, run by scipy.signal.sosfilt, with the pole
# p = (2T - ts) / (2T + ts) the bilinear image of -1/T and m = alpha + N + 1 (the Laguerre
# kernel's Laplace transform, 3.17): the stated settling index is where that response falls
# below the tolerance for good, to within two samples.

@pytest.mark.parametrize("alpha, N, T, order", [(5, 0, 2.8e-3, 1), (3, 1, 1.5e-3, 2),
                                                (1, 0, 1e-3, 0), (2, 2, 0.7e-3, 1)])
def test_iir_settling_follows_the_impulse_response_of_the_repeated_pole(alpha, N, T, order):
    ts = 1e-4
    f = od.Laguerre(alpha=alpha, N=N, T=T).to_iir(ts, order=order)
    m = alpha + N + 1
    p = (2 * T - ts) / (2 * T + ts)
    assert f.filter_order == m
    sos = signal.zpk2sos([], [p] * m, 1.0)
    for tol in (1e-4, 1e-8, 1e-12):
        K = f.settling_samples(tol)
        x = np.zeros(2 * K + 50)
        x[0] = 1.0
        h = signal.sosfilt(sos, x)
        last = int(np.flatnonzero(np.abs(h) >= tol)[-1])  # the last sample still above tol
        assert abs(K - (last + 1)) <= 2, (tol, K, last + 1)


# ------------------------------------------------------------------ exact FIR window counts
# Mutation killed: a FIR window one sample longer (``+ 1`` on the cell count of any family's
# ``_fir_window``), which the former +-1 tolerance of test_fir.py accepted.  Independent fact:
# the documented rule applied to an independent computation of its input: Jacobi
# round(T / ts) cells; Laguerre ceil(end / ts) cells with end the lag where the distribution
# function (3.9) of |g^(n)| reaches 1 - tol; Hermite ceil((end - start) / ts) with start and end
# where it reaches tol and 1 - tol; the distribution function by scipy.integrate.quad and the
# lags by brentq.  Every method has one tap per cell (midpoint, zoh) or one more (the edge
# rules trapezoidal, foh).  Cases whose count sits within 0.05 of a whole number are skipped
# (there the rule's own quadrature grid may tip it; none of the fixed cases do).

def _mass_lag(d, order, lo, hi, frac):
    """The lag in [lo, hi] where the mass of |g^(n)| to its left is ``frac`` of the total
    (quad on pieces of a T each, so that no peak is missed)."""
    from scipy.optimize import brentq

    a = lambda t: float(abs(d.kernel_derivative(np.array([t]), order)[0]))  # noqa: E731
    edges = np.linspace(lo, hi, int(round((hi - lo) / d.T)) + 1)
    piece = np.array([integrate.quad(a, x0, x1, epsabs=0.0, epsrel=1e-12, limit=200)[0]
                      for x0, x1 in zip(edges[:-1], edges[1:])])
    cum = np.concatenate([[0.0], np.cumsum(piece)])
    total = cum[-1]
    i = int(np.searchsorted(cum, frac * total)) - 1  # the piece holding the lag

    def excess(t):
        if frac < 0.5:
            return cum[i] + integrate.quad(a, edges[i], t, epsabs=0.0, epsrel=1e-12)[0] \
                - frac * total
        # the short tail to the right, not the bulk to the left
        return (1 - frac) * total - (total - cum[i + 1]) - integrate.quad(
            a, t, edges[i + 1], epsabs=0.0, epsrel=1e-12)[0]

    return brentq(excess, edges[i], edges[i + 1], xtol=1e-12 * abs(hi))


def _taps_per_method(d, order, cells, tol=1e-4):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # under-sampled corners of the ranges
        for m in ("midpoint", "zoh", "trapezoidal", "foh"):
            f = d.discretize(TS, order=order, method=m, tol=tol)
            assert f.window == cells + (m in ("trapezoidal", "foh")), (m, f.window, cells)


@pytest.mark.parametrize("ratio", [3.2, 3.7, 16.45, 16.55, 27.9, 100.3])
def test_jacobi_window_is_the_nearest_whole_number_of_samples(ratio):
    d = od.Jacobi(alpha=2, beta=3, N=1, T=ratio * TS)
    _taps_per_method(d, 1, round(ratio))


@pytest.mark.parametrize("alpha, N, T, order, tol", [
    (0, 0, 2.3 * TS, 0, 1e-4), (1, 1, 4.0 * TS, 1, 1e-4), (2.5, 2, 1.7 * TS, 2, 1e-3),
    (3, 1, 0.6 * TS, 1, 1e-6), (1.5, 0, 5.2 * TS, 1, 1e-4)])
def test_laguerre_window_ends_where_the_distribution_function_reaches_one_minus_tol(
        alpha, N, T, order, tol):
    d = od.Laguerre(alpha=alpha, N=N, T=T)
    end = _mass_lag(d, order, 0.0, 200 * T, 1 - tol) / TS
    assert 0.05 <= end - math.floor(end) <= 0.95, end
    _taps_per_method(d, order, math.ceil(end), tol)


@pytest.mark.parametrize("N, T, order, tol", [
    (0, 2.2 * TS, 0, 1e-4), (1, 3.0 * TS, 1, 1e-4), (2, 1.3 * TS, 2, 1e-3), (1, 0.8 * TS, 1, 1e-6)])
def test_hermite_window_spans_the_distribution_function_from_tol_to_one_minus_tol(
        N, T, order, tol):
    d = od.Hermite(N=N, T=T, mu=80 * T)
    lo, hi = d.mu - 14 * T, d.mu + 14 * T
    span = (_mass_lag(d, order, lo, hi, 1 - tol) - _mass_lag(d, order, lo, hi, tol)) / TS
    assert 0.05 <= span - math.floor(span) <= 0.95, span
    _taps_per_method(d, order, math.ceil(span), tol)


# ------------------------------------------------------------------ discrete/fir.py audit
# Mutations of discrete/fir.py that the mapped tests did not notice (docs/mutation.md, fir.py
# section; mutmut numbers there).  Each test is checked against an independent fact.

def test_zoh_taps_of_a_first_derivative_singular_at_the_far_end_are_exact():
    """Jacobi beta = 0.6, order 1: g' ~ (T - t)^-0.4 at the far end.  The ZOH taps are the
    cell integrals of g', equal to QUADPACK's algebraic-weight quadrature of each cell; a
    16-point Gauss rule is 1.9e-2 off on the last cell (kills ``_finite_edges`` forced False:
    mutants 5, 7, 12, 13)."""
    d, ts, L = od.Jacobi(alpha=1.5, beta=0.6, N=1, T=1.0), 0.1, 10
    zoh = d.discretize(ts, order=1, method="zoh", normalize=None).taps
    a, b = 0.5, -0.4  # g' ~ t^(alpha - 1) (T - t)^(beta - 1)
    ref = np.zeros(L)
    for i in range(L):
        def f(tau, i=i):
            tau = min(max(tau, 1e-14), 1 - 1e-14)
            div = (tau**a if i == 0 else 1.0) * ((1 - tau) ** b if i == L - 1 else 1.0)
            return float(d.kernel_derivative(np.array([tau]), 1)[0]) / div

        wv = (a if i == 0 else 0.0, b if i == L - 1 else 0.0)
        ref[i] = integrate.quad(f, i * ts, (i + 1) * ts, weight="alg", wvar=wv, epsabs=0,
                                epsrel=1e-13, limit=200)[0]
    assert np.max(np.abs(zoh - ref)) < 1e-11


def test_foh_taps_of_a_third_derivative_follow_the_hat_integrals():
    """Order 3 (the by-parts form uses g^(n-1) and g^(n-2); for n = 3 that is g'' and g'):
    each FOH tap is the integral of g''' against its sample's hat function, by quad (kills
    ``_foh_cells`` 30: ``kernel_derivative(e)`` instead of order n - 2)."""
    for d0 in (od.Jacobi(alpha=3, beta=4, N=1, T=16 * TS), od.Laguerre(alpha=3, N=1, T=4 * TS)):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", od.DesignWarning)  # 3rd derivative on few taps
            f = d0.discretize(TS, order=3, method="foh", normalize=None)
        L = f.window - 1
        hat = np.array([_hat_integral(f.differentiator, 3, i, L) for i in range(L + 1)])
        scale = np.max(np.abs(hat))
        np.testing.assert_allclose(f.taps, hat, rtol=1e-8, atol=1e-10 * scale)


def test_foh_taps_of_a_window_of_more_than_two_gauss_blocks_follow_the_closed_form():
    """70 000 cells (beyond 2 x 2^15, the block of the cell quadrature): the Jacobi N = 0
    kernel with alpha = beta = 2 is the polynomial 30 t^2 (1 - t)^2 (T = 1), whose hat
    integrals have the closed form ts (g + ts^2 g'' / 12 + ts^4 g'''' / 360) at interior
    samples and ts sum_j g^(j)(0) ts^j / (j! (j + 1) (j + 2)) at the ends (kills
    ``_cell_gauss`` 24, 28, 30: cells past a block missed or a block edge off by one)."""
    from orthodiff.discrete.fir import raw_taps

    d, L = od.Jacobi(alpha=2, beta=2, N=0, T=1.0), 70_000
    ts = 1.0 / L
    t = np.linspace(0.0, 1.0, 11)
    p = np.polynomial.Polynomial.fit(t, d.kernel(t), 4).convert()
    np.testing.assert_allclose(p.coef, [0, 0, 30, -60, 30], atol=1e-9)
    taps, _ = raw_taps(d, ts, 0, "foh", L)
    tk = np.arange(L + 1) * ts
    want = ts * (p(tk) + ts**2 / 12 * p.deriv(2)(tk) + ts**4 / 360 * p.deriv(4)(tk))
    # the two end samples see half a hat: sum_j p^(j)(end) (+-ts)^j / (j! (j+1) (j+2))
    for k, sgn in ((0, 1.0), (L, -1.0)):
        want[k] = ts * sum(p.deriv(j)(tk[k]) * (sgn * ts) ** j / (math.factorial(j) * (j + 1)
                                                                 * (j + 2)) for j in range(5))
    # the samples of the far-end cell are left to the xfail below
    np.testing.assert_allclose(taps[:-2], want[:-2], rtol=1e-9, atol=1e-12 * np.max(want))


def test_far_end_foh_cell_of_a_long_window_follows_the_closed_form():
    """As above (70 000 cells, g = 30 t^2 (1 - t)^2): the last two taps, from the far-end
    cell, were 7 % and 100 % off (1.09e-13 for 1.02e-13; 0 for 7.3e-15) when that cell was
    integrated by parts (``rising = G1(b) - (G2(b) - G2(a)) / h`` subtracts numbers of size 1
    to get 1e-14); a kernel finite at the far end now takes the Gauss rule there."""
    from orthodiff.discrete.fir import raw_taps

    d, L = od.Jacobi(alpha=2, beta=2, N=0, T=1.0), 70_000
    ts = 1.0 / L
    taps, _ = raw_taps(d, ts, 0, "foh", L)
    p = np.polynomial.Polynomial([0, 0, 30, -60, 30])
    tk = 1.0 - ts
    want_last = ts * sum(p.deriv(j)(1.0) * (-ts) ** j / (math.factorial(j) * (j + 1) * (j + 2))
                         for j in range(5))
    want_before = ts * (p(tk) + ts**2 / 12 * p.deriv(2)(tk) + ts**4 / 360 * p.deriv(4)(tk))
    np.testing.assert_allclose(taps[-2:], [want_before, want_last], rtol=1e-6)


def test_correction_with_exactly_degree_plus_one_taps_is_the_backward_difference():
    """Two taps, exact for ramps at half a sample back: the unique solution is the backward
    difference [1/ts, -1/ts] (kills ``correct_taps`` 2, 4: two taps refused).  With fewer
    taps than conditions the message says how to fix it (8, 9)."""
    from orthodiff.discrete.fir import correct_taps

    ts = 2.5e-3
    np.testing.assert_allclose(correct_taps(np.zeros(2), ts, 1, ts / 2, 1), [1 / ts, -1 / ts],
                               rtol=1e-13)
    three = correct_taps(np.zeros(3), ts, 2, ts, 2)  # second difference, centred
    np.testing.assert_allclose(three, np.array([1.0, -2.0, 1.0]) / ts**2, rtol=1e-12)
    with pytest.raises(ValueError, match=r"1 taps .* degree 1; .* lower the normalisation "
                                         r"degree\)$"):
        correct_taps(np.zeros(1), ts, 1, ts / 2, 1)


def test_given_cells_skip_the_nyquist_refusal_unless_the_window_is_too_short():
    """``cells`` given means ``check=False``: a design above Nyquist is realised as asked when
    the window has enough taps (two taps, order 1: the backward difference), and a window
    too short to be exact says that the design is above Nyquist, with its cutoff; below
    Nyquist the same short window gets the correction's message (kills ``design_fir`` 92,
    94, 97-99, 101-107); ``cells`` must be an integer >= 1 (48, 49, 53)."""
    from orthodiff.discrete.fir import design_fir

    fast = od.Jacobi(alpha=2, beta=2, N=0, T=1e-3)
    ts = 1e-2
    assert fast.cutoff > math.pi / ts
    f = design_fir(fast, ts, order=1, cells=2, method="midpoint")  # 2 taps = degree + 1
    np.testing.assert_allclose(f.taps, [1 / ts, -1 / ts], rtol=1e-12)
    f = design_fir(fast, ts, order=1, cells=5, method="midpoint")
    assert f.window == 5 and f.moments(1) == pytest.approx([0.0, 1.0], abs=1e-9)
    f = design_fir(fast, ts, order=1, cells=1, method="trapezoidal")  # 1 cell = 2 taps
    assert f.window == 2 and f.moments(1) == pytest.approx([0.0, 1.0], abs=1e-9)
    for bad in (True, 2.0, 0):
        with pytest.raises(ValueError, match=rf"^cells={bad!r} must be an integer >= 1$"):
            design_fir(fast, ts, order=1, cells=bad)
    with pytest.raises(ValueError, match=rf"the design's cutoff {fast.cutoff:.6g} rad/s "
                                         r"\(Jacobi.*Nyquist"):
        design_fir(fast, ts, order=1, cells=1, method="midpoint")
    slow = od.Jacobi(alpha=2, beta=2, N=0, T=1.0)
    assert slow.cutoff < math.pi / ts
    with pytest.raises(ValueError, match="window of 1 taps cannot be exact"):
        design_fir(slow, ts, order=1, cells=1, method="midpoint")


def test_taps_per_cells_and_cost_of_each_rule_are_as_documented():
    """One tap per cell for midpoint and zoh, one more for trapezoidal and foh (both window
    ends); an L-tap direct form costs L multiplications, L - 1 additions, L coefficients, L
    past inputs and no past outputs (kills ``taps_of_cells`` 6, 7, ``cost`` 12-14 and
    ``design_fir`` 171: the method not stored)."""
    from orthodiff.discrete.fir import taps_of_cells

    d = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2)
    for m in ("midpoint", "trapezoidal", "zoh", "foh"):
        f = d.discretize(1e-3, order=1, method=m)
        assert taps_of_cells(10, m) == f.window == 10 + (m in ("trapezoidal", "foh"))
        assert (f.method, f.normalize) == (m, "poly")
        c = f.cost()
        L = f.window
        assert (c.multiplications, c.additions, c.coefficients, c.past_inputs,
                c.past_outputs) == (L, L - 1, L, L, 0)


@pytest.mark.parametrize("L", [19, 200])  # the direct loop and the overlap-add FFT
def test_large_and_strided_inputs_are_filtered_like_the_plain_convolution(L):
    """Jobs of more than 5e5 multiply-adds run on the thread pool in output segments; 3-D
    input filtered along a middle axis goes through a copied reshape.  Every output equals
    numpy's plain 'valid' convolution of its row (kills the segmentation, pool and copy-back
    mutants of ``_convolve_valid``, see docs/mutation.md)."""
    rng = np.random.default_rng(L)
    f = od.FIRFilter(taps=rng.standard_normal(L), ts=1e-3, order=1, delay=0.0)
    cases = [(rng.standard_normal(60_000), -1),            # one long row: split in segments
             (rng.standard_normal((5, 30_000)), -1),       # more rows than workers
             (rng.standard_normal((2, 700, 3)), 1)]        # strided: copy back
    for y, axis in cases:
        out = f.apply(y, axis=axis)
        yy = np.moveaxis(y, axis, -1).reshape(-1, y.shape[axis])
        want = np.array([np.convolve(r, f.taps, mode="valid") for r in yy])
        got = np.moveaxis(out, axis, -1).reshape(yy.shape)
        assert np.all(np.isnan(got[:, : L - 1]))
        np.testing.assert_allclose(got[:, L - 1:], want, rtol=1e-9,
                                   atol=1e-9 * np.sum(np.abs(f.taps)))


def _design_warning_messages(make):
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        make()
    return [str(w.message) for w in rec if issubclass(w.category, od.DesignWarning)]


def test_design_warnings_say_what_to_change_in_full():
    """The two DesignWarnings of design_fir carry their whole advice (kills the string
    mutants of ``_check_realised`` 44-47, 90, 92-98), and normalize='doe' is checked like
    'poly' (kills ``design_fir`` 185, 186: the moment check skipped for 'doe')."""
    ts = 2e-4
    (msg,) = _design_warning_messages(lambda: od.Jacobi(alpha=30, beta=3, N=1, T=19 * ts)
                                      .discretize(ts, order=1))
    assert msg.endswith(
        "kernel is under-sampled (the window holds too few samples for its shape). Use a "
        "longer window (more taps: a larger T or lower cutoff, or a smaller ts), or a kernel "
        "the grid resolves (moderate alpha, beta and N; method='zoh' integrates a kernel "
        "singular at a window end)"), msg
    for normalize in ("poly", "doe"):
        (msg,) = _design_warning_messages(lambda n=normalize: od.Jacobi(
            alpha=50, beta=50, N=1, T=100 * ts).discretize(ts, order=50, normalize=n))
        assert "the tap correction is ill-conditioned" in msg
        assert msg.endswith(
            "lower the derivative order (order=50) or the normalisation degree "
            "(normalize='poly' rather than 'doe'), or lengthen the window"), msg


def test_fir_documents_filters_and_streams_keep_their_rules_and_messages():
    """The documented rules of FIRFilter, its JSON form and FIRStream that no mapped test
    checked (kills ``__post_init__`` 4, 7, 8, 10-13, 17-19, 36-43, 50, 51, 59, 60;
    ``frequency_response`` 13, 17, 18; ``from_dict`` context and key names; ``FIRStream``
    ``step`` 12, 22, 44, 46-57, ``process`` 26, 37, 41-43, ``reset`` 18, 22-26, 31, 40, 41,
    ``__init__`` 9; ``_fir_c`` 9, 12, 13)."""
    # FIRFilter: one tap is a filter, none is refused; values stored as validated floats/ints;
    # the caller's array is copied, not frozen
    taps = np.array([2.0, -2.0])
    f = od.FIRFilter(taps=taps, ts=1, order=np.int64(1), delay=np.float32(0.5))
    assert taps.flags.writeable and type(f.ts) is float and type(f.order) is int
    assert type(f.delay) is float and f.ts == 1.0 and f.delay == 0.5
    taps[0] = 99.0  # changing the caller's array later does not change the filter
    assert f.taps.tolist() == [2.0, -2.0]
    assert od.FIRFilter(taps=[3.0], ts=1e-3, order=0, delay=0.0).apply([1.0, 2.0]).tolist() \
        == [3.0, 6.0]
    with pytest.raises(ValueError, match="^taps must not be empty$"):
        od.FIRFilter(taps=[], ts=1e-3, order=0, delay=0.0)
    with pytest.raises(ValueError, match="^taps must be finite$"):
        od.FIRFilter(taps=[1.0, np.inf], ts=1e-3, order=0, delay=0.0)
    with pytest.raises(ValueError, match="^ts=0 must be > 0"):
        od.FIRFilter(taps=[1.0], ts=0, order=0, delay=0.0)
    with pytest.raises(ValueError, match="^w must be an array of real numbers"):
        f.frequency_response("x")
    # documents: every bad entry is named, after the document type
    good = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1).to_dict()
    for key, bad in (("taps", "x"), ("ts", "x"), ("order", "x"), ("delay", "x"),
                     ("method", "x"), ("normalize", "x")):
        with pytest.raises(ValueError, match=rf"^fir: {key}\b"):
            od.FIRFilter.from_dict({**good, key: bad})
    for key, value in (("delay", good["delay"] * 1.5),
                       ("taps", [v * 1.01 for v in good["taps"]])):
        with pytest.raises(ValueError, match=rf"^fir: the stored {key}.*set \"method\": "
                                             r"\"custom\" to load taps that do not come from "
                                             r"the design, or discretise the design again"):
            od.FIRFilter.from_dict({**good, key: value})
    with pytest.raises(ValueError, match=r'^fir: a document with a differentiator needs its '
                                         r'"method" \(the realisation is checked against the '
                                         r'design; "custom" for data that do not come from it\)'):
        od.FIRFilter.from_dict({k: v for k, v in good.items() if k != "method"})
    # C form of custom taps says so
    assert "Design: custom taps" in od.FIRFilter(taps=[1.0, -1.0], ts=1e-3, order=1,
                                                 delay=5e-4).to_c("cust")["cust.h"]
    # streams: a non-finite sample is stored as 0 (history), scalar history counts L - 1
    # samples, 2-D history and bad policies are named, an overflowing step changes nothing
    g = od.FIRFilter(taps=[1.0, 2.0, 3.0], ts=1e-3, order=0, delay=0.0)
    s = g.stream(nan_policy="propagate")
    s.step(np.nan)
    assert s.history.tolist() == [0.0, 0.0]
    s.process([np.nan, 4.0])
    assert s.history.tolist() == [0.0, 4.0]
    s.reset(5.0)
    assert s.samples_seen == 2 and s.ready and s.step(5.0) == 30.0
    with pytest.raises(ValueError, match=r"^history must be a scalar or 1-D, got shape \(1, 2\)"):
        s.reset(np.zeros((1, 2)))
    with pytest.raises(ValueError, match="^history must contain finite samples only$"):
        s.reset([1.0, np.nan])
    with pytest.raises(ValueError, match="history"):
        s.reset("x")
    with pytest.raises(ValueError, match="nan_policy"):
        g.stream(nan_policy="x")
    big = od.FIRFilter(taps=[1e300, 1e300], ts=1.0, order=1, delay=0.0).stream()
    big.step(1e10)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # numpy's overflow in the dot product
        with pytest.raises(ValueError, match=r"^x has samples up to 1e\+10 in magnitude and "
                                             r"the filter outputs overflow"):
            big.step(1e10)
        assert big.history.tolist() == [1e10] and big.samples_seen == 1
        with pytest.raises(ValueError, match=r"^chunk has samples up to 1e\+10"):
            big.process([1e10])
