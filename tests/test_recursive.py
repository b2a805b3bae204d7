"""Recursive Jacobi realisation (thesis 3.2.3): exact integer recursion = quantised FIR."""

import json
import math
import subprocess
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import orthodiff as od
from orthodiff.discrete.recursive import (
    QuantizationWarning,
    RecursiveJacobi,
    StateOverflowError,
    _binomial_gram,
    quantize_polynomial_taps,
    thesis_recursive_cost,
)

RNG = np.random.default_rng(20261213)


def counts(n, bits=16, rng=RNG):
    return rng.integers(-(2 ** (bits - 1)), 2 ** (bits - 1), n)


def babai_bound(taps, degree, bits):
    """A-priori l2 error bound of the polynomial rounding (in units of the integer taps)."""
    _, _, N, rounded = quantize_polynomial_taps(taps, degree, bits)
    return 0.5 * math.sqrt(sum(float(N[j]) for j in rounded))


# ---------------------------------------------------------------------- Example 3.7


@pytest.mark.thesis
@pytest.mark.parametrize("L", [5, 20, 37])
def test_example_3_7_reproduced_exactly(L):
    """alpha = beta = 1, N = 0, first derivative: z_k = d1 (f_k - f_{k-L-1})
    - d2 (f_{k-1} - f_{k-L}) + 2 z_{k-1} - z_{k-2}, d1 = L-1, d2 = L+1, output
    6 / ((L^2 - 1) T) z_k."""
    ts = 1e-3
    T = L * ts
    d = od.Jacobi(alpha=1, beta=1, N=0, T=T)
    f = d.to_recursive(ts, order=1, bits=24)
    assert f.degree == 1 and f.integrators == 2
    g = math.gcd(L - 1, L + 1)  # 2 for odd L: the realisation drops a common factor
    d1, d2 = (L - 1) // g, (L + 1) // g
    assert f.numerator == {0: d1, 1: -d2, L: d2, L + 1: -d1}
    assert f.scale == pytest.approx(g * 6 / ((L**2 - 1) * T), rel=1e-14)
    # the taps 6 (L-1-2i) / ((L^2-1) T) of the normalised mid-point FIR, here exactly
    assert f.integer_taps == tuple((L - 1 - 2 * i) // g for i in range(L))
    fir = d.discretize(ts, order=1)
    np.testing.assert_allclose(f.quantized_taps, fir.taps, rtol=1e-13, atol=1e-13 * fir.taps.max())
    # the thesis' recursion, literally
    x = [int(v) for v in counts(300)]
    fx = lambda k: x[k] if k >= 0 else 0  # noqa: E731
    z = []
    for k in range(len(x)):
        zk = d1 * (fx(k) - fx(k - L - 1)) - d2 * (fx(k - 1) - fx(k - L))
        zk += 2 * (z[k - 1] if k >= 1 else 0) - (z[k - 2] if k >= 2 else 0)
        z.append(zk)
    assert f.apply_counts(np.array(x)).tolist() == z
    # nine operations in the thesis (direct form 2 z_{k-1} - z_{k-2}: one multiplication more);
    # the accumulator cascade needs 8: 2 pre-subtractions, 2 + 1 multiplications, 1 + 2 additions
    c = f.cost()
    assert (c.multiplications, c.additions, c.operations) == (3, 5, 8)
    assert (c.past_inputs, c.past_outputs) == (L + 2, 2)


# ---------------------------------------------------------------------- Table 3.4 and 4.1.3


@pytest.mark.thesis
def test_table_3_4_counts():
    """Jacobi alpha = beta = 3, N = 1, first derivative, window 17 samples (Table 3.1)."""
    ts = 2e-4
    d = od.Jacobi(alpha=3, beta=3, N=1, T=17 * ts)
    f = d.to_recursive(ts, order=1)
    assert f.window == 17 and f.degree == 6  # r = alpha + beta + N - n
    th = f.thesis_cost()
    assert (th.coefficients, th.operations, th.past_inputs, th.past_outputs) == (21, 28, 23, 7)
    c = f.cost()
    # our realisation: 14 numerator taps (no symmetry: theta is not the window centre) + scale,
    # 6 + ... accumulators instead of the 7 binomials of the direct-form denominator
    assert (c.coefficients, c.multiplications, c.additions) == (15, 15, 20)
    assert c.past_inputs == 24 and c.past_outputs == 7  # 23 past + the current sample
    assert not f.symmetric


@pytest.mark.thesis
def test_section_4_1_3_counts():
    """alpha = beta = 5, N = 0, T = 27.4 ms, ts = 0.1 ms: first and third derivative."""
    ts = 1e-4
    d = od.Jacobi(alpha=5, beta=5, N=0, T=274 * ts)
    fir1 = d.discretize(ts, order=1)
    fir3 = d.discretize(ts, order=3)
    assert fir1.window == fir3.window == 274
    assert fir1.cost().operations + fir3.cost().operations == 1094  # the thesis' FIR count
    assert fir1.cost().coefficients + fir3.cost().coefficients == 548
    f1 = d.to_recursive(ts, order=1, bits=60, state_bits=None)
    f3 = d.to_recursive(ts, order=3, bits=60, state_bits=None)
    assert (f1.degree, f3.degree) == (9, 7)
    assert f1.symmetric and f3.symmetric  # alpha = beta, N = 0: (anti)symmetric taps
    ops = f1.cost().operations + f3.cost().operations
    th = f1.thesis_cost().operations + f3.thesis_cost().operations
    assert (ops, th) == (72, 72)  # the thesis' 130 comes from Kiltz et al. (2014), not (3.2.3)
    assert f1.cost().coefficients + f3.cost().coefficients == 20
    assert f1.thesis_cost().coefficients + f3.thesis_cost().coefficients == 54
    assert thesis_recursive_cost(9, 274).past_inputs == 283


# ---------------------------------------------------------------------- exactness


# any design, also an under-sampled one (a short window for N = 2): the identity is exact
@pytest.mark.filterwarnings("ignore::orthodiff.DesignWarning")
@settings(max_examples=40, deadline=None)
@given(
    a=st.integers(1, 4),
    b=st.integers(1, 4),
    N=st.integers(0, 2),
    n=st.integers(0, 2),
    L=st.integers(6, 40),
    normalize=st.sampled_from(["poly", "doe", "moment", None]),
    method=st.sampled_from(["midpoint", "zoh"]),
    ib=st.integers(8, 16),
)
def test_recursion_equals_quantized_fir_exactly(a, b, N, n, L, normalize, method, ib):
    n = min(n, a, b)
    if method == "zoh" and n == 0:
        method = "midpoint"
    ts = 1e-3
    d = od.Jacobi(alpha=a, beta=b, N=N, T=L * ts)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", QuantizationWarning)
        f = d.to_recursive(ts, order=n, input_bits=ib, method=method, normalize=normalize)
    assert f.required_state_bits <= 64
    x = counts(3 * L + 50, ib)
    x[:5] = 2 ** (ib - 1) - 1  # extremes of the range
    x[5:10] = -(2 ** (ib - 1))
    Y = f.apply_counts(x)
    assert Y.dtype == np.int64
    assert np.array_equal(Y, f.fir_counts(x))
    # exact Python-integer convolution as an independent oracle
    q = f.integer_taps
    k = len(x) - 1
    assert int(Y[k]) == sum(q[i] * int(x[k - i]) for i in range(len(q)))
    # taps are an integer polynomial of degree <= the theoretical one
    r = a + b + N - n
    extra = {"poly": n, "doe": d.with_params(T=L * ts).degree_of_exactness(n)}.get(normalize, 0)
    assert f.degree <= max(r, extra)
    # quantisation error within the a-priori (Babai / discrete Chebyshev) bound
    fir = f.reference_fir()
    # (dividing by the gcd of the taps only shrinks the error; the float scale adds ~1e-16)
    lam = 1.0 / f.scale
    err = np.linalg.norm(np.array(q, dtype=float) - lam * fir.taps)
    assert err <= f.quantization_bound * (1 + 1e-9) + 1e-12 * lam * np.linalg.norm(fir.taps)
    if not f.symmetric and math.gcd(*q) == 1:
        deg = min(max(r, extra), L - 1)
        assert f.quantization_bound <= babai_bound(fir.taps, deg, f.bits) * (1 + 1e-12)


def test_float_fir_within_quantization_bound():
    ts = 2e-4
    d = od.Jacobi(alpha=3, beta=3, N=1, T=17 * ts)
    rel = {}
    for bits in (8, 16, 30):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", QuantizationWarning)
            f = d.to_recursive(ts, order=1, bits=bits)
        fir = f.reference_fir()
        x = counts(2000)
        got = f.apply(x)[16:]
        ref = fir.apply(x.astype(float))[16:]
        e = np.abs(f.quantized_taps - fir.taps)
        per_sample = np.convolve(np.abs(x).astype(float), e)[: x.size][16:]
        rounding = 1e-12 * np.convolve(np.abs(x).astype(float), np.abs(fir.taps))[: x.size][16:]
        assert np.all(np.abs(got - ref) <= per_sample + rounding)
        assert np.max(np.abs(got - ref)) <= f.error_bound()
        rel[bits] = f.tap_error()["relative_l2"]
    # one bit of taps halves the error (small windows: about 6 bits go to the lattice)
    assert rel[16] / rel[30] > 2.0**10 and rel[30] < 1e-7


def test_float_input_with_lsb():
    ts = 1e-3
    d = od.Jacobi(alpha=2, beta=2, N=1, T=25 * ts)
    lsb = 2.5e-3
    f = d.to_recursive(ts, order=1, lsb=lsb, input_bits=14)
    X = counts(400, 14)
    y = X * lsb + RNG.uniform(-0.49, 0.49, X.size) * lsb  # rounds back to X
    out = f.apply(y)
    ref = f.apply_counts(X).astype(float) * (f.scale * lsb)
    ref[: f.window - 1] = np.nan
    assert np.array_equal(out, ref, equal_nan=True)
    # a ramp of slope 3 units/s, differentiated
    t = np.arange(400) * ts
    y = 3.0 * t - 4.0
    out = f.apply(y)
    fir = f.reference_fir()
    # input rounding (||w||_1 lsb / 2) plus the coefficient part for |X| <= max|y| / lsb
    bound = np.abs(fir.taps).sum() * lsb / 2 + f.error_bound(xmax=np.abs(y).max() / lsb + 1)
    assert np.all(np.abs(out[f.window - 1 :] - 3.0) <= bound)


def test_zero_drift_long_run():
    """Integers never round: every output equals the FIR output of the last L inputs.  Over a
    long worst-case run (alternating extremes, bursts) the recursion and the direct integer
    convolution agree at every sample, and the largest state stays within the proven bound."""
    ts = 2e-4
    d = od.Jacobi(alpha=3, beta=3, N=1, T=17 * ts)
    f = d.to_recursive(ts, order=1)
    n = 2_000_000
    x = counts(n)
    x[: n // 4] = np.where(np.arange(n // 4) % 2, 2**15 - 1, -(2**15))
    Y = f.apply_counts(x)
    assert np.array_equal(Y, f.fir_counts(x))
    assert int(np.abs(Y).max()) <= f.state_bound
    # the same window content far apart gives the identical integer output
    x2 = np.concatenate([x, x[:1000]])
    Y2 = f.apply_counts(x2)
    assert np.array_equal(Y2[-1000 + f.window :], Y[f.window : 1000])
    # the same recursion with float64 states drifts (poles at z = 1): why integers are needed
    c = np.convolve(f.quantized_taps, [1.0])
    for _ in range(f.integrators):
        c = np.convolve(c, [1.0, -1.0])
    num = np.zeros_like(c)
    for lag in f.numerator:
        num[lag] = c[lag]  # the ideal sparse numerator, rounded to float
    v = np.convolve(x[:200_000].astype(float), num)[:200_000]
    for _ in range(f.integrators):
        v = np.cumsum(v)
    exact = Y[:200_000] * f.scale
    err = np.abs(v - exact)
    top = np.abs(exact).max()
    assert err[: 2 * f.window].max() < 1e-6 * top
    assert err[-1000:].max() > 1e-3 * top


def test_states_are_bounded_by_stage():
    ts = 1e-3
    d = od.Jacobi(alpha=2, beta=3, N=1, T=30 * ts)
    f = d.to_recursive(ts, order=2, input_bits=12)
    s = f.stream()
    worst = [0] * f.integrators
    x = np.where(RNG.random(5000) < 0.5, 2**11 - 1, -(2**11))
    for v in x[:3000]:
        s.step_counts(int(v))
        worst = [max(w, abs(a)) for w, a in zip(worst, s.state)]
    bounds = f.state_bound_by_stage[1:]
    assert all(w <= b for w, b in zip(worst, bounds))
    assert f.required_state_bits == f.state_bound.bit_length() + 1


# ---------------------------------------------------------------------- quantiser


def test_binomial_gram_identity():
    for L, d in [(7, 3), (30, 6)]:
        G = _binomial_gram(L, d)
        for a in range(d + 1):
            for b in range(d + 1):
                assert G[a][b] == sum(math.comb(k, a) * math.comb(k, b) for k in range(L))


@settings(max_examples=20, deadline=None)
@given(L=st.integers(3, 60), deg=st.integers(0, 8), bits=st.integers(2, 40),
       seed=st.integers(0, 1000))
def test_polynomial_rounding_bound(L, deg, bits, seed):
    deg = min(deg, L - 1)
    rng = np.random.default_rng(seed)
    k = np.arange(L)
    w = np.polynomial.legendre.legval(2 * k / max(L - 1, 1) - 1, rng.normal(size=deg + 1))
    if not np.any(w):
        return
    q, lam, N, rounded = quantize_polynomial_taps(w, deg, bits)
    # integer polynomial of degree <= deg: (deg+1)-th differences vanish
    assert np.all(np.diff(np.array(q, dtype=object), deg + 1) == 0) if L > deg + 1 else True
    err = np.array([qi - float(lam) * wi for qi, wi in zip(q, w)])
    bound = 0.5 * math.sqrt(sum(float(N[j]) for j in rounded))
    assert np.linalg.norm(err) <= bound * (1 + 1e-9) + 1e-9 * float(lam) * np.abs(w).max()


# ---------------------------------------------------------------------- error norm


def _J(filt, parent, n, num=20001):
    ts = filt.ts
    w = np.linspace(0, np.pi / ts, num)
    Hd = np.exp(-1j * w * (parent.delay - filt.delay)) * filt.frequency_response(w)
    G = parent.frequency_response(w, n)
    from scipy.integrate import simpson

    return simpson(np.abs(Hd - G) ** 2, x=w) / simpson(np.abs(G) ** 2, x=w)


def test_error_norm_of_quantised_filter():
    ts = 2e-4
    d = od.Jacobi(alpha=3, beta=3, N=1, T=17 * ts)
    fir = d.discretize(ts, order=1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", QuantizationWarning)
        coarse = d.to_recursive(ts, order=1, bits=6)
    fine = d.to_recursive(ts, order=1)
    parent = fir.differentiator
    J_fir = _J(fir, parent, 1)
    J_fine = _J(fine, parent, 1)
    J_coarse = _J(coarse, parent, 1)
    assert J_fine == pytest.approx(J_fir, rel=1e-6)
    # Parseval: int_0^{pi/ts} |dH|^2 = (pi / ts) ||dw||^2, relative to int |G_n|^2
    w = np.linspace(0, np.pi / ts, 20001)
    from scipy.integrate import simpson

    den = simpson(np.abs(parent.frequency_response(w, 1)) ** 2, x=w)
    e = coarse.quantized_taps - fir.taps
    Jq = (np.pi / ts) * np.dot(e, e) / den
    assert math.sqrt(J_coarse) <= math.sqrt(J_fir) + math.sqrt(Jq) + 1e-9
    assert math.sqrt(J_coarse) >= abs(math.sqrt(J_fir) - math.sqrt(Jq)) - 1e-9
    # the library's error norm (discrete/analysis.py) agrees with this evaluation
    assert 10 * math.log10(J_fine) == pytest.approx(fine.error_norm(db=True), abs=0.05)
    assert 10 * math.log10(J_coarse) == pytest.approx(coarse.error_norm(db=True), abs=0.05)


# ---------------------------------------------------------------------- batch interface


def test_apply_shape_axis_nan_warmup():
    ts = 1e-3
    d = od.Jacobi(alpha=2, beta=2, N=0, T=12 * ts)
    f = d.to_recursive(ts, order=1)
    X = counts(3 * 90).reshape(3, 90)
    out = f.apply(X.T, axis=0)
    assert out.shape == (90, 3)
    assert np.isnan(out[:11]).all() and np.isfinite(out[11:]).all()
    for i in range(3):
        assert np.array_equal(out[:, i], f.apply(X[i]), equal_nan=True)
    ref = f.reference_fir().apply(X.astype(float))
    scale = np.abs(ref[:, 11:]).max()
    assert np.allclose(f.apply(X), ref, equal_nan=True, rtol=1e-9, atol=1e-9 * scale)
    assert f.delay == f.reference_fir().delay and f.delay_samples == pytest.approx(5.5)


def test_nan_policy():
    ts = 1e-3
    f = od.Jacobi(alpha=2, beta=2, N=0, T=10 * ts).to_recursive(ts, order=1)
    x = counts(60).astype(float)
    x[30] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        f.apply(x)
    out = f.apply(x, nan_policy="propagate")
    assert np.isnan(out[30:40]).all() and np.isfinite(out[40:]).all()
    assert np.isfinite(out[9:30]).all()
    x0 = np.where(np.isnan(x), 0, x)
    ref = f.apply(x0)
    ok = np.isfinite(out)
    assert np.array_equal(out[ok], ref[ok])


# ---------------------------------------------------------------------- streaming


@settings(max_examples=40, deadline=None)
@given(cuts=st.lists(st.integers(0, 200), min_size=0, max_size=6), nan_at=st.integers(-1, 199))
def test_stream_equals_apply_any_chunking(cuts, nan_at):
    ts = 2e-4
    f = od.Jacobi(alpha=3, beta=3, N=1, T=17 * ts).to_recursive(ts, order=1)
    x = counts(200).astype(float)
    policy = "raise"
    if nan_at >= 0:
        x[nan_at] = np.nan
        policy = "propagate"
    ref = f.apply(x, nan_policy=policy)
    s = f.stream(nan_policy=policy)
    pieces, start = [], 0
    for c in sorted(cuts) + [200]:
        if c - start == 1:
            pieces.append(np.array([s.step(x[start])]))
        elif c > start:
            pieces.append(s.process(x[start:c]))
        start = max(start, c)
    out = np.concatenate(pieces)
    assert np.array_equal(out, ref, equal_nan=True)
    s.reset()
    assert np.array_equal(np.array([s.step(v) for v in x]), ref, equal_nan=True)


def test_stream_reset_history_and_counts():
    ts = 1e-3
    f = od.Jacobi(alpha=1, beta=2, N=1, T=15 * ts).to_recursive(ts, order=1)
    x = counts(100)
    s = f.stream()
    s.reset(history=x[:40])
    assert s.samples_seen == 40
    Y = f.apply_counts(x)
    assert [s.step_counts(v) for v in x[40:]] == Y[40:].tolist()


# ---------------------------------------------------------------------- export


def test_json_holds_exact_integers():
    """The round trip itself is in tests/test_contract.py; here: the taps are JSON integers."""
    ts = 2e-4
    f = od.Jacobi(alpha=3, beta=3, N=1, T=17 * ts).to_recursive(ts, order=1, lsb=1e-3)
    d = json.loads(f.to_json())
    assert d["type"] == "recursive" and all(isinstance(v, int) for v in d["integer_taps"])
    assert RecursiveJacobi.from_dict(f.to_dict()).numerator == f.numerator


@pytest.mark.needs_gcc
@pytest.mark.parametrize("case", ["table34", "example37"])
def test_c_export_matches_python(tmp_path, case):
    if case == "table34":
        ts = 2e-4
        f = od.Jacobi(alpha=3, beta=3, N=1, T=17 * ts).to_recursive(ts, order=1)
    else:
        ts = 1e-3
        f = od.Jacobi(alpha=1, beta=1, N=0, T=20 * ts).to_recursive(ts, order=1, input_bits=40)
    src = f.to_c("rjac")
    for k, v in src.items():
        (tmp_path / k).write_text(v)
    ib = min(f.input_bits, 32)
    x = counts(3000, ib)
    in_t = "int32_t" if f.input_bits <= 32 else "int64_t"
    main = f"""
#include <stdio.h>
#include <stdint.h>
#include <inttypes.h>
#include "rjac.h"
int main(void) {{
    rjac_state a, b;
    long long v;
    rjac_init(&a);
    rjac_init(&b);
    while (scanf("%lld", &v) == 1) {{
        double y = rjac_step(&a, ({in_t})v);
        int64_t z = rjac_step_counts(&b, ({in_t})v);
        printf("%.17g %" PRId64 "\\n", y, z);
    }}
    return 0;
}}
"""
    (tmp_path / "main.c").write_text(main)
    exe = tmp_path / "rjac"
    subprocess.run(
        ["gcc", "-std=c99", "-O2", "-Wall", "-Werror", "-o", str(exe), str(tmp_path / "main.c"),
         str(tmp_path / "rjac.c"), "-lm"],
        check=True, capture_output=True,
    )
    res = subprocess.run([str(exe)], input="\n".join(str(int(v)) for v in x), text=True,
                         capture_output=True, check=True)
    rows = [line.split() for line in res.stdout.strip().splitlines()]
    yc = np.array([float(r[0]) for r in rows])
    zc = [int(r[1]) for r in rows]
    assert zc == f.apply_counts(x).tolist()
    assert np.array_equal(yc, f.apply(x), equal_nan=True)


# ---------------------------------------------------------------------- bad input


def test_non_integer_alpha_beta_rejected():
    d = od.Jacobi(alpha=2.5, beta=2, N=0, T=1e-2)
    with pytest.raises(ValueError, match=r"alpha=2\.5 must be an integer"):
        d.to_recursive(1e-3, order=1)
    d = od.Jacobi(alpha=2, beta=1.5, N=0, T=1e-2)
    with pytest.raises(ValueError, match=r"beta=1\.5 must be an integer"):
        d.to_recursive(1e-3, order=1)
    with pytest.raises(ValueError, match="Jacobi"):
        from orthodiff.discrete.recursive import design_recursive

        design_recursive(od.Laguerre(alpha=2, N=0, T=1e-3), 1e-4, 1)


def test_state_overflow_raises_before_running():
    ts = 1e-4
    d = od.Jacobi(alpha=5, beta=5, N=0, T=274 * ts)
    with pytest.raises(StateOverflowError, match=r"needs \d+ bits .* more than state_bits=64"):
        d.to_recursive(ts, order=3, bits=50)
    with pytest.raises(StateOverflowError, match="state_bits=32"):
        d.to_recursive(ts, order=3, bits=20, state_bits=32)
    with pytest.raises(ValueError, match="state_bits"):
        d.to_recursive(ts, order=3, bits=20, state_bits=65)
    assert issubclass(StateOverflowError, ValueError)


def test_bad_samples_rejected():
    ts = 1e-3
    f = od.Jacobi(alpha=2, beta=2, N=0, T=10 * ts).to_recursive(ts, order=1, input_bits=12)
    with pytest.raises(ValueError, match="non-integer sample"):
        f.apply(np.linspace(0, 1, 50))
    with pytest.raises(ValueError, match="outside the input_bits=12 range"):
        f.apply(np.full(50, 2048))
    with pytest.raises(ValueError, match="outside the input_bits=12 range"):
        f.stream().step(-2049)
    with pytest.raises(ValueError, match="fewer than the filter window"):
        f.apply(np.arange(5))
    with pytest.raises(ValueError, match="not a polynomial"):
        od.Jacobi(alpha=1, beta=1, N=0, T=10 * ts).to_recursive(ts, order=1,
                                                                 method="trapezoidal")
    with pytest.raises(ValueError, match="integer_taps"):
        RecursiveJacobi(integer_taps=(1.5, 2), scale=1.0, ts=1.0, order=0, delay=0.0)


def test_too_few_bits_warns():
    ts = 2e-4
    d = od.Jacobi(alpha=3, beta=3, N=1, T=17 * ts)
    with pytest.warns(QuantizationWarning, match="relative tap error"):
        f = d.to_recursive(ts, order=1, bits=6)
    assert f.tap_error()["relative_l2"] > 1e-2
    with pytest.raises(ValueError, match="rounds every tap to zero"):
        d.to_recursive(ts, order=1, bits=0)


def test_uk_spellings_are_deprecated_aliases():
    f = od.Jacobi(alpha=2, beta=2, N=1, T=2e-2).to_recursive(1e-3, order=1)
    with pytest.warns(DeprecationWarning, match="quantized_taps"):
        assert np.array_equal(f.quantised_taps, f.quantized_taps)
    with pytest.warns(DeprecationWarning, match="quantization_bound"):
        assert f.quantisation_bound == f.quantization_bound > 0
    with pytest.warns(DeprecationWarning, match="quantized_fir"):
        assert np.array_equal(f.quantised_fir().taps, f.quantized_fir().taps)
    assert od.QuantisationWarning is od.QuantizationWarning
