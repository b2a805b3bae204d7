"""Jacobi parameters are bounded by PARAM_MAX (500): every part of a design works up to it,
and a larger alpha or beta is refused with the value and the rule."""

import math
import re

import mpmath
import numpy as np
import pytest

import orthodiff as od
from orthodiff.families.jacobi import PARAM_MAX


def _message(name, value):
    return (
        f"{name}={value!r} must be <= 500: beyond it the Gauss-Jacobi rule behind the "
        "evaluation point and the spectrum over- and underflows float64; such a kernel is a "
        "near-Gaussian of width ~T/sqrt(alpha + beta) (a spike of width ~T/alpha at a window "
        "end), so use a Hermite design or a shorter window T"
    )


@pytest.mark.parametrize("value", [math.nextafter(500.0, math.inf), 501, 1e4, math.inf])
@pytest.mark.parametrize("name", ["alpha", "beta"])
def test_parameters_above_the_bound_are_refused(name, value):
    kw = dict(alpha=3.0, beta=3.0, N=1, T=1.0)
    kw[name] = value
    if math.isinf(value):
        with pytest.raises(ValueError, match=f"^{name}=inf must be finite$"):
            od.Jacobi(**kw)
        return
    with pytest.raises(ValueError, match="^" + re.escape(_message(name, value)) + "$"):
        od.Jacobi(**kw)


def test_with_spectral_zero_refuses_alpha_above_the_bound():
    with pytest.raises(ValueError, match="^" + re.escape(_message("alpha", 501.0)) + "$"):
        od.Jacobi.with_spectral_zero(1000.0, k=1, alpha=501.0)


def test_the_bound_is_500():
    assert PARAM_MAX == 500.0


def _kernel_mp(a, b, N, T, theta, t, n):
    """d^n g / dt^n from the definition (Table 2.1 norms, DLMF 18.3) in 40 digits."""
    with mpmath.workdps(40):
        a, b, th = mpmath.mpf(a), mpmath.mpf(b), mpmath.mpf(theta)

        def h(m):
            return (2 ** (a + b + 1) / (2 * m + a + b + 1) * mpmath.gamma(m + a + 1)
                    * mpmath.gamma(m + b + 1) / (mpmath.gamma(m + a + b + 1)
                                                 * mpmath.factorial(m)))

        c = [mpmath.jacobi(m, a, b, th) / h(m) for m in range(N + 1)]

        def wp(u):
            return sum(c[m] * (1 - u) ** a * (1 + u) ** b * mpmath.jacobi(m, a, b, u)
                       for m in range(N + 1))

        u = 1 - 2 * mpmath.mpf(t) / T
        du = mpmath.mpf(-2) / T
        return float(abs(du) * du**n * (mpmath.diff(wp, u, n) if n else wp(u)))


@pytest.mark.parametrize(("a", "b", "N", "n"), [
    (500.0, 500.0, 2, 1), (500.0, 3.0, 1, 1), (3.0, 500.0, 2, 2), (500.0, -0.5, 1, 0),
    (499.5, 0.0, 0, 0),
])
def test_kernels_up_to_the_bound_against_the_definition(a, b, N, n):
    T = 0.02
    d = od.Jacobi(alpha=a, beta=b, N=N, T=T)
    # the min-delay point is the largest zero of P_{N+1}
    with mpmath.workdps(40):
        assert float(mpmath.jacobi(N + 1, a, b, d.theta)) == pytest.approx(0.0, abs=1e-10 * float(
            mpmath.jacobi(N + 1, a, b, 1)))
    # where the weight lives: around its peak u0 = (b - a) / (a + b), width ~ 2 / sqrt(a + b)
    u0 = (b - a) / (a + b) if a + b > 0 else 0.0
    wid = 2.0 / math.sqrt(a + b + 2)
    u = np.clip(u0 + wid * np.array([-0.6, -0.1, 0.0, 0.25]), -1 + 1e-9, 1 - 1e-9)
    t = (1.0 - u) * T / 2.0
    got = d.kernel_derivative(t, n)
    want = [_kernel_mp(a, b, N, T, d.theta, ti, n) for ti in t]
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12 * np.max(np.abs(want)))


def test_the_fir_check_says_when_the_continuous_response_is_not_finite():
    # a spectrum that fails numerically (as Jacobi(500, 500, N=3) did before the Golub-Welsch
    # fallback) gave "differs ... by nan%"; now the warning says what could not be checked
    import dataclasses
    import warnings

    from orthodiff._validation import DesignWarning
    from orthodiff.discrete import fir as fir_mod

    class NaNSpectrum(od.Jacobi):
        def frequency_response(self, w, n=0):
            return np.full(np.shape(w), np.nan, dtype=complex)

    d = od.Jacobi(alpha=2, beta=2, N=1, T=1e-2)
    f = dataclasses.replace(d.discretize(1e-3, order=1),
                            differentiator=NaNSpectrum(alpha=2, beta=2, N=1, T=1e-2))
    msg = ("the 10-tap FIR realisation of NaNSpectrum(alpha=2.0, beta=2.0, N=1, T=0.01, "
           "theta='min-delay') at ts=0.001 s could not be checked against the continuous "
           "design: the continuous response is not finite in the pass band [0, 602.5] rad/s "
           "(it over- or underflows float64 for such extreme parameters); check the "
           "realisation by other means (its moments, a simulation) or use moderate parameters")
    with pytest.warns(DesignWarning, match="^" + re.escape(msg) + "$"):
        fir_mod._check_realised(f, None, d.cutoff)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fir_mod._check_realised(d.discretize(1e-3, order=1), None, d.cutoff)  # a sound design
