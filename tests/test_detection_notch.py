"""orthodiff.detection.notch: the prewarped notch filter of 4.1.3 (coefficients, error norm,
streaming, export)."""

from __future__ import annotations

import math
import subprocess

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal

from orthodiff.detection import NotchFilter

W0, Q, TS = 946.1, 30.0, 1e-4


def thesis_notch(w0=W0, Q=Q, ts=TS):
    """The coefficients exactly as printed in 4.1.3."""
    x = w0 * ts / 2
    s, c = math.sin(x), math.cos(x)
    p0 = -s * c - Q
    p = [(4 * c * c * Q - 2 * Q) / p0, (s * c - Q) / p0]
    q = [-Q / p0, (4 * c * c * Q - 2 * Q) / p0, -Q / p0]
    return p, q


@pytest.mark.thesis
def test_notch_against_thesis_formulas_and_sign_typo():
    f = NotchFilter(W0, Q, TS)
    p, q = thesis_notch()
    np.testing.assert_allclose(f.b, q, rtol=1e-13)
    # the printed feedback coefficients carry the sign of a1, a2: the recursion
    # r~_k = sum p_n r~_{k-n} + ... needs p_n = -a_n (as printed it is unstable)
    np.testing.assert_allclose(f.a[1:], p, rtol=1e-13)
    printed_poles = np.roots([1.0, -p[0], -p[1]])
    assert np.max(np.abs(printed_poles)) > 1.0
    assert np.max(np.abs(np.roots(f.a))) < 1.0


def test_notch_against_scipy_bilinear_with_prewarping():
    f = NotchFilter(W0, Q, TS)
    wa = 2 / TS * math.tan(W0 * TS / 2)  # prewarped analogue notch frequency
    b, a = signal.bilinear([1 / wa**2, 0, 1], [1 / wa**2, 1 / (wa * Q), 1], fs=1 / TS)
    np.testing.assert_allclose(f.b, b / a[0], rtol=1e-12)
    np.testing.assert_allclose(f.a, a / a[0], rtol=1e-12)


@settings(max_examples=25, deadline=None)
@given(w0=st.floats(100.0, 20000.0), Q=st.floats(0.5, 200.0))
def test_notch_zero_dc_gain_and_bandwidth(w0, Q):
    f = NotchFilter(w0, Q, TS)
    assert abs(f.frequency_response(w0)) < 1e-7
    assert abs(f.frequency_response(0.0)) == pytest.approx(1.0, abs=1e-8)
    assert abs(f.frequency_response(math.pi / TS)) == pytest.approx(1.0, abs=1e-9)
    # -3 dB points of the prototype: |H| = 1/sqrt(2) at w0 (sqrt(1 + 1/(4Q^2)) +- 1/(2Q))
    wl = w0 * (math.sqrt(1 + 1 / (4 * Q * Q)) - 1 / (2 * Q))
    assert abs(f.continuous_response(wl)) == pytest.approx(1 / math.sqrt(2), rel=1e-9)
    assert np.max(np.abs(np.roots(f.a))) < 1.0


def test_notch_without_prewarp_misplaces_the_zero():
    f = NotchFilter(5000.0, 10.0, TS, prewarp=None)
    wz = 2 / TS * math.atan(5000.0 * TS / 2)  # where the plain bilinear map sends it
    assert abs(f.frequency_response(wz)) < 1e-9
    assert abs(f.frequency_response(5000.0)) > 1e-3


def test_notch_prewarp_is_the_exact_frequency_like_to_iir():
    """prewarp means what it means in Laguerre.to_iir: the frequency where the bilinear map
    is exact (default w0), None the plain bilinear transform."""
    f = NotchFilter(W0, Q, TS)
    assert f.prewarp == W0
    assert NotchFilter(W0, Q, TS, prewarp=W0).b.tolist() == f.b.tolist()
    # plain bilinear: scipy's bilinear transform of the unwarped prototype
    g = NotchFilter(5000.0, 10.0, TS, prewarp=None)
    b, a = signal.bilinear([1 / 5000.0**2, 0, 1], [1 / 5000.0**2, 1 / (5000.0 * 10.0), 1],
                           fs=1 / TS)
    np.testing.assert_allclose(g.b, b / a[0], rtol=1e-12)
    np.testing.assert_allclose(g.a, a / a[0], rtol=1e-12)
    # any other frequency: the discrete response equals the prototype exactly there
    for wp in (300.0, 5000.0, 20000.0):
        h = NotchFilter(W0, Q, TS, prewarp=wp)
        assert h.prewarp == wp
        assert abs(h.frequency_response(wp) - h.continuous_response(wp)) < 1e-9
        assert abs(h.frequency_response(W0)) > 1e-4  # the zero moved away from w0
    with pytest.raises(ValueError, match="Nyquist"):
        NotchFilter(W0, Q, TS, prewarp=math.pi / TS)
    with pytest.raises(ValueError, match="prewarp"):
        NotchFilter(W0, Q, TS, prewarp=-1.0)


def test_notch_boolean_prewarp_is_deprecated_and_keeps_its_meaning():
    with pytest.warns(DeprecationWarning, match="prewarp=True is deprecated"):
        on = NotchFilter(W0, Q, TS, prewarp=True)
    with pytest.warns(DeprecationWarning, match="prewarp=None"):
        off = NotchFilter(W0, Q, TS, prewarp=False)
    assert on.prewarp == W0 and on.b.tolist() == NotchFilter(W0, Q, TS).b.tolist()
    assert off.prewarp is None
    assert off.a.tolist() == NotchFilter(W0, Q, TS, prewarp=None).a.tolist()


def test_notch_old_dicts_with_a_boolean_prewarp_still_load(recwarn):
    new = NotchFilter(W0, Q, TS).to_dict()
    assert new["prewarp"] == W0
    old = dict(new, prewarp=True)
    assert NotchFilter.from_dict(old).prewarp == W0
    plain = NotchFilter(W0, Q, TS, prewarp=None).to_dict()
    assert plain["prewarp"] is None
    assert NotchFilter.from_dict(dict(plain, prewarp=False)).prewarp is None
    assert NotchFilter.from_dict(plain).b.tolist() == NotchFilter(W0, Q, TS, None).b.tolist()
    del old["prewarp"]  # the oldest dicts: prewarped at w0
    assert NotchFilter.from_dict(old).prewarp == W0
    assert not [w for w in recwarn if issubclass(w.category, DeprecationWarning)]


def _notch_error_norm_by_quad(f, omega):
    """J of (3.12) by adaptive quadrature, the discrete response from the coefficients."""
    from scipy import integrate

    shift = 1 / (f.w0 * f.Q) - f.delay

    def hd(w):
        z = np.exp(1j * w * f.ts)
        return np.exp(-1j * w * shift) * np.polyval(f.b[::-1], 1 / z) / np.polyval(
            f.a[::-1], 1 / z)

    def hc(w):
        s = 1j * w / f.w0
        return (1 + s * s) / (1 + s / f.Q + s * s)

    pts = [f.w0 * (1 + k / (4 * f.Q)) for k in range(-8, 9)]
    pts = [p for p in pts if 0 < p < omega]
    kw = dict(points=pts, limit=2000, epsabs=0, epsrel=1e-11)
    num = integrate.quad(lambda w: abs(hd(w) - hc(w)) ** 2, 0, omega, **kw)[0]
    den = integrate.quad(lambda w: abs(hc(w)) ** 2, 0, omega, **kw)[0]
    return num / den, den


@pytest.mark.parametrize("w0, q, ts, prewarp", [(W0, Q, TS, "w0"), (W0, Q, TS, None),
                                                (2 * math.pi * 50, 2.0, 1e-3, "w0"),
                                                (5000.0, 10.0, TS, 3000.0)])
def test_notch_error_norm_against_independent_quadrature(w0, q, ts, prewarp):
    f = NotchFilter(w0, q, ts) if prewarp == "w0" else NotchFilter(w0, q, ts, prewarp=prewarp)
    for omega in (None, 2 * w0):
        om = math.pi / ts if omega is None else omega
        ref, den = _notch_error_norm_by_quad(f, om)
        assert den > 0.5 * om  # |Hc| ~ 1 away from the notch: the normalisation is sound
        J = f.error_norm(db=False, omega=omega)
        assert isinstance(J, float) and 0 < J < 0.1
        assert J == pytest.approx(ref, rel=1e-6)
        assert f.error_norm(omega=omega) == pytest.approx(10 * math.log10(ref), abs=1e-5)


def test_notch_error_norm_prewarping_lowers_it_for_the_thesis_notch():
    pre = NotchFilter(W0, Q, TS)
    plain = NotchFilter(W0, Q, TS, prewarp=None)
    assert pre.error_norm() < plain.error_norm() - 2.0  # dB, over [0, Nyquist]
    # near the notch, where prewarping puts the zero right, by much more
    assert pre.error_norm(omega=2 * W0) < plain.error_norm(omega=2 * W0) - 25.0
    # a sharper notch at a higher frequency suffers more from the plain bilinear map
    assert NotchFilter(5000.0, 30.0, TS, prewarp=None).error_norm() > plain.error_norm()


def test_notch_delay_is_low_frequency_group_delay():
    f = NotchFilter(W0, Q, TS)
    w, gd = signal.group_delay((f.b, f.a), w=[1e-4])
    assert f.delay == pytest.approx(gd[0] * TS, rel=1e-4)
    assert f.delay == pytest.approx(1 / (W0 * Q), rel=1e-3)  # continuous: 1/(w0 Q)


@pytest.mark.thesis
def test_notch_cost_matches_section_4_1_3():
    c = NotchFilter(W0, Q, TS).cost()
    assert (c.operations, c.coefficients, c.past_inputs, c.past_outputs) == (9, 5, 2, 2)


@settings(max_examples=20, deadline=None)
@given(cuts=st.lists(st.integers(0, 300), min_size=1, max_size=6), lead=st.integers(0, 5))
def test_notch_stream_equals_apply(cuts, lead):
    x = np.random.default_rng(4).normal(size=300)
    x[:lead] = np.nan
    f = NotchFilter(W0, Q, TS)
    ref = f.apply(x, nan_policy="propagate")
    s = f.stream(nan_policy="propagate")
    parts, prev = [], 0
    for c in sorted(cuts) + [300]:
        parts.append(s.process(x[prev:c]))
        prev = c
    out = np.concatenate(parts)
    np.testing.assert_allclose(out, ref, rtol=1e-12, atol=1e-12, equal_nan=True)
    assert np.all(np.isnan(out[:lead])) and np.all(np.isfinite(out[lead:]))
    assert f.stream().step(1.0) == pytest.approx(f.b[0])


def test_notch_apply_axis_and_errors():
    f = NotchFilter(W0, Q, TS)
    X = np.random.default_rng(5).normal(size=(3, 200))
    np.testing.assert_allclose(f.apply(X.T, axis=0).T, f.apply(X), rtol=1e-13)
    with pytest.raises(ValueError, match="NaN"):
        f.apply(np.r_[np.nan, 1.0])
    with pytest.raises(ValueError, match="Nyquist"):
        NotchFilter(40000.0, Q, TS)
    with pytest.raises(ValueError, match="Q"):
        NotchFilter(W0, 0.0, TS)


def test_notch_from_dict_refuses_inconsistent_coefficients():
    """The round trip itself is in tests/test_contract.py."""
    bad = NotchFilter(W0, Q, TS).to_dict()
    bad["b"] = [1.0, 0.0, 1.0]
    with pytest.raises(ValueError, match="does not match"):
        NotchFilter.from_dict(bad)


@pytest.mark.needs_gcc
def test_notch_c_export_matches_python(tmp_path):
    f = NotchFilter(W0, Q, TS)
    src = f.to_c("notch")
    for name, text in src.items():
        (tmp_path / name).write_text(text)
    x = np.random.default_rng(6).normal(size=500)
    x[:3] = np.nan
    (tmp_path / "main.c").write_text(
        '#include <stdio.h>\n#include <stdlib.h>\n#include <math.h>\n#include "notch.h"\n'
        "int main(void) { notch_state s; double x; notch_init(&s);\n"
        '  while (scanf("%lf", &x) == 1) printf("%.17g\\n", notch_step(&s, x));\n'
        "  return 0; }\n"
    )
    exe = tmp_path / "run"
    subprocess.run(["gcc", "-std=c99", "-O2", "-Wall", "-Werror", "-o", str(exe),
                    str(tmp_path / "main.c"), str(tmp_path / "notch.c"), "-lm"], check=True)
    inp = "\n".join("nan" if np.isnan(v) else repr(float(v)) for v in x)
    out = subprocess.run([str(exe)], input=inp, capture_output=True, text=True, check=True)
    got = np.array([float(v) for v in out.stdout.split()])
    np.testing.assert_allclose(got, f.apply(x, nan_policy="propagate"), rtol=1e-12,
                               atol=1e-12, equal_nan=True)
