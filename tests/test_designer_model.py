"""The designer's browser-independent model (orthodiff.designer.model, issue 14): the state
and its URL query, building a design and its figures, the plot data, the signal panel
(example and uploads), tuning and the exports."""

from __future__ import annotations

import io
import json
import math
import subprocess
import sys
import warnings
from dataclasses import fields

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import orthodiff as od
from orthodiff.designer import (
    EXAMPLE_CUTOFF,
    FIELDS,
    MAX_UPLOAD_BYTES,
    MAX_WINDOW,
    REALISATIONS_BY_FAMILY,
    DesignError,
    DesignState,
    Signal,
    autotune_result,
    build,
    example_signal,
    export_c,
    export_json,
    export_python,
    field_applies,
    front_view,
    parse_upload,
    signal_figures,
    state_for_signal,
    state_from_query,
    state_from_result,
    state_to_query,
    tune,
    views,
)
from orthodiff.designer import model as M
from orthodiff.tuning import SearchOptions
from orthodiff.tuning.problem import realised_attenuation_db

QUICK = SearchOptions(n_starts=0, n_local=1, maxiter=8)

# one state per (family, realisation) the library has, with a shape each realisation takes
REALISED = [
    DesignState(),
    DesignState(realisation="recursive"),
    DesignState(family="jacobi", alpha=1.5, beta=4.0, N=2, order=2, fir_rule="foh",
                fir_normalize="doe", cutoff=300.0, cutoff_unit="Hz"),
    DesignState(family="laguerre"),
    DesignState(family="laguerre", realisation="iir", iir_method="zoh", alpha=4.0),
    DesignState(family="laguerre", realisation="svf", order=2),
    DesignState(family="hermite", order=2, fir_rule="trapezoidal"),
    DesignState(family="hermite", mu=0.02, spec="T", T=1e-3, theta="value", theta_value=0.5),
    DesignState(family="jacobi", order=0, fir_normalize="none", spec="T", T=5e-3),
]
IDS = [f"{s.family}-{s.realisation}-n{s.order}" for s in REALISED]


# ----------------------------------------------------------------------------- the fields


def test_fields_describe_the_state_in_order_with_its_defaults():
    assert tuple(FIELDS) == tuple(f.name for f in fields(DesignState))
    s = DesignState()
    for name, f in FIELDS.items():
        assert getattr(s, name) == f.default, name
        assert f.kind in ("choice", "int", "float")
        if f.kind == "choice":
            assert f.default in f.choices
        assert set(f.families) <= set(REALISATIONS_BY_FAMILY)
    # the default is the shipped example's design (the CLI's default cutoff and the example's ts)
    assert s.cutoff == 8 * math.pi * 80 == EXAMPLE_CUTOFF
    assert s.ts == example_signal().ts


def test_choices_are_the_library_options():
    from orthodiff.discrete import fir, iir

    assert FIELDS["fir_rule"].choices == fir.METHODS
    assert FIELDS["fir_normalize"].choices == tuple("none" if v is None else v
                                                   for v in fir.NORMALIZATIONS)
    assert FIELDS["iir_method"].choices == iir.METHODS
    assert FIELDS["family"].choices == tuple(od.FAMILIES)
    from orthodiff.cli._common import EXAMPLE_CUTOFF as CLI_CUTOFF
    from orthodiff.cli._common import EXAMPLE_INPUT, REALIZATIONS

    assert FIELDS["realisation"].choices == REALIZATIONS
    assert M.EXAMPLE_NAME == EXAMPLE_INPUT and EXAMPLE_CUTOFF == CLI_CUTOFF


def test_field_applies_follows_family_realisation_and_when():
    s = DesignState()
    assert field_applies("beta", s) and not field_applies("mu", s)
    assert not field_applies("beta", s.replace(family="laguerre"))
    assert field_applies("mu", s.replace(family="hermite"))
    assert not field_applies("theta_value", s)
    assert field_applies("theta_value", s.replace(theta="value"))
    assert field_applies("cutoff", s) and not field_applies("T", s)
    lag = s.replace(family="laguerre", realisation="iir")
    assert field_applies("iir_method", lag) and field_applies("iir_prewarp", lag)
    assert not field_applies("iir_prewarp", lag.replace(iir_method="zoh"))
    assert not field_applies("fir_rule", lag)
    assert field_applies("recursive_bits", s.replace(realisation="recursive"))


@pytest.mark.parametrize("name,value", [
    ("alpha", "3"), ("alpha", math.nan), ("alpha", math.inf), ("order", 1.5), ("order", True),
    ("N", -1), ("family", "Jacobi2"), ("mu", "auto"), ("alpha", None), ("ts", [2e-4]),
])
def test_state_refuses_bad_values_naming_the_field(name, value):
    with pytest.raises(DesignError) as e:
        DesignState(**{name: value})
    assert e.value.field == name and name in str(e.value)


# ----------------------------------------------------------------------------- queries


def _value(f):
    if f.kind == "choice":
        v = st.sampled_from(f.choices)
    elif f.kind == "int":
        v = st.integers(int(f.low), int(f.high))
    else:
        v = st.floats(f.low, f.high, allow_nan=False, allow_infinity=False)
    return st.one_of(st.none(), v) if f.optional else v


states = st.builds(DesignState, **{name: _value(f) for name, f in FIELDS.items()})


@settings(max_examples=60, deadline=None)
@given(states)
def test_query_round_trip_is_exact(s):
    q = state_to_query(s)
    assert list(q) == list(FIELDS) and all(isinstance(v, str) for v in q.values())
    back, problems = state_from_query(q)
    assert problems == {} and back == s
    # as Bokeh gives it: {name: [bytes]}
    back, problems = state_from_query({k: [v.encode()] for k, v in q.items()})
    assert problems == {} and back == s
    # floats bit for bit
    for name, f in FIELDS.items():
        if f.kind == "float" and getattr(s, name) is not None:
            assert float(q[name]).hex() == getattr(s, name).hex()


junk = st.one_of(
    st.text(max_size=80), st.binary(max_size=80), st.none(), st.integers(), st.floats(),
    st.lists(st.one_of(st.text(max_size=20), st.binary(max_size=20)), max_size=3),
    st.sampled_from(["nan", "inf", "-inf", "1e999", "__import__('os')", "1_0", " 3 ", "",
                     "auto", "0x10", "9" * 70, "Hz", "HERMITE", "\x00", "1e-320"]),
)


@settings(max_examples=80, deadline=None)
@given(st.dictionaries(st.one_of(st.sampled_from(list(FIELDS)), st.text(max_size=10),
                                 st.binary(max_size=10)), junk, max_size=12))
def test_malformed_queries_never_raise(q):
    s, problems = state_from_query(q)
    assert isinstance(s, DesignState)
    assert set(problems) <= set(FIELDS)
    for name, msg in problems.items():
        assert getattr(s, name) == FIELDS[name].default  # a bad value: the default, reported
        assert name in msg and "default" in msg


def test_query_messages_and_spellings():
    s, bad = state_from_query({"alpha": [b"4.5", b"5"], "family": "HERMITE", "mu": "",
                               "cutoff_unit": "hz", "theta": "Delay-Free", "N": "1.0",
                               "ts": "-inf", "order": "99", "T": "__import__('os')",
                               b"beta": b"2.5"})
    assert (s.alpha, s.family, s.mu, s.cutoff_unit, s.theta) == (5.0, "hermite", None, "Hz",
                                                                  "delay-free")
    assert s.beta == 2.5  # a bytes key is read like its text
    assert set(bad) == {"N", "ts", "order", "T"}
    assert "not an integer" in bad["N"] and "finite" in bad["ts"]
    assert "[0, 8]" in bad["order"] and "not a number" in bad["T"]
    assert state_from_query("alpha=3") == (DesignState(), {})  # not a mapping: nothing used
    assert state_from_query({}) == (DesignState(), {})


# ----------------------------------------------------------------------------- building


def _library(state):
    """The filter of ``state`` by the library's own calls (what export_python writes)."""
    ns: dict = {}
    exec(export_python(state), ns)  # test only: the snippet is ours, not user text
    return ns["d"], ns["f"]


@pytest.mark.parametrize("state", REALISED, ids=IDS)
def test_figures_are_the_library_values(state):
    d = build(state)
    _, f = _library(state)
    assert type(d.filter) is type(f) and d.filter.to_json() == f.to_json()
    r = f.differentiator or d.differentiator
    fig = d.figures
    assert fig["delay_s"] == f.delay and fig["delay_samples"] == f.delay_samples
    assert fig["delay_samples"] * fig["ts"] == pytest.approx(fig["delay_s"], rel=1e-12)
    assert fig["window"] == getattr(f, "window", None)
    assert fig["degree_of_exactness"] == r.degree_of_exactness(f.order)
    assert fig["error_norm_db"] == pytest.approx(f.error_norm(), abs=1e-9)
    nyq = math.pi / f.ts
    assert fig["nyquist_attenuation_db"] == pytest.approx(
        realised_attenuation_db(f, nyq, r.cutoff), abs=1e-9)
    c = f.cost()
    assert (fig["cost_multiplications"], fig["cost_additions"], fig["cost_operations"],
            fig["cost_storage"]) == (c.multiplications, c.additions, c.operations, c.storage)
    assert fig["cutoff_rad_s"] == r.cutoff and fig["cutoff_hz"] == r.cutoff_hz
    assert fig["cutoff_hz"] == pytest.approx(fig["cutoff_rad_s"] / (2 * math.pi), rel=1e-12)
    assert fig["T"] == r.T and fig["nyquist_rad_s"] == nyq
    assert d.differentiator == r
    json.dumps(fig)  # plain values for the page


@settings(max_examples=12, deadline=None)
@given(alpha=st.floats(0.2, 8.0), beta=st.floats(0.2, 8.0), N=st.integers(0, 3),
       cutoff=st.floats(100.0, 1500.0), ts=st.sampled_from([1e-4, 2e-4, 1e-3]))
def test_jacobi_delay_window_and_exactness_facts(alpha, beta, N, cutoff, ts):
    # cutoff scaled by the sampling rate: the window stays between a few and ~1000 taps
    s = DesignState(alpha=alpha, beta=beta, N=N, cutoff=cutoff * 2e-4 / ts, ts=ts)
    d = build(s)
    r, f = d.differentiator, d.filter
    # the realised window is whole samples, the midpoint rule takes half a sample off the
    # continuous delay (1 - theta) T / 2
    L = round(r.T / ts)
    assert r.T == pytest.approx(L * ts, rel=1e-12) and d.figures["window"] == L
    assert d.figures["delay_s"] == pytest.approx((1 - r.theta) * r.T / 2 - ts / 2, rel=1e-9,
                                                 abs=1e-15)
    # "poly": a ramp's slope comes out exactly once the window is full
    t = np.arange(L + 5) * ts
    out = f.apply(7.0 * t - 3.0)
    assert np.allclose(out[L - 1:], 7.0, rtol=1e-7)


@pytest.mark.parametrize("changes,field", [
    (dict(alpha=0.5, order=2), "alpha"),
    (dict(beta=0.2, order=2), "beta"),
    (dict(alpha=-1.0), "alpha"),
    (dict(cutoff=20000.0), "cutoff"),                        # above pi / ts = 15708 rad/s
    (dict(cutoff=5000.0, cutoff_unit="Hz"), "cutoff"),
    (dict(spec="T", T=0.0), "T"),
    (dict(spec="T", T=1e-4, ts=2e-4, N=3, fir_normalize="doe"), "T"),  # beyond Nyquist
    (dict(ts=-1.0), "ts"),
    (dict(theta="delay-free", N=0), "theta"),
    (dict(theta="value", theta_value=0.5, N=0), "theta_value"),
    (dict(family="hermite", mu=-1.0), "mu"),
    (dict(family="laguerre", realisation="iir", alpha=2.5), "alpha"),
    (dict(family="laguerre", realisation="iir", iir_prewarp=-5.0), "iir_prewarp"),
    (dict(family="laguerre", realisation="recursive"), "realisation"),
    (dict(family="hermite", realisation="svf"), "realisation"),
    (dict(realisation="iir"), "realisation"),
    (dict(realisation="recursive", alpha=2.5), "alpha"),
    (dict(realisation="recursive", fir_rule="foh"), "fir_rule"),
    (dict(realisation="recursive", recursive_bits=0), "recursive_bits"),
    (dict(realisation="recursive", recursive_lsb=-1.0), "recursive_lsb"),
    (dict(cutoff=0.3), "cutoff"),                            # a window beyond MAX_WINDOW
    (dict(order=0, alpha=0.0, beta=0.0, N=3, fir_normalize="doe", cutoff=15000.0),
     "fir_normalize"),
])
def test_build_errors_name_the_field_and_carry_the_library_message(changes, field):
    s = DesignState(**changes)
    with pytest.raises(DesignError) as e:
        build(s)
    assert e.value.field == field, str(e.value)
    assert isinstance(e.value, ValueError)
    if s.realisation in REALISATIONS_BY_FAMILY[s.family] and "MAX" not in str(e.value) \
            and not (s.realisation == "recursive" and s.fir_rule == "foh") \
            and "limit" not in str(e.value):
        with pytest.raises(ValueError) as lib:  # the same calls, straight to the library
            _library(s)
        assert str(lib.value) == str(e.value)


def test_window_limit_is_checked_before_any_tap():
    s = DesignState(cutoff=0.3)  # about 5 million taps: refused by counting, not computing
    with pytest.raises(DesignError, match=f"limit of {MAX_WINDOW}") as e:
        build(s)
    assert e.value.field == "cutoff" and "ts" in str(e.value)


def test_library_warnings_are_kept_not_raised():
    # pytest turns OrthodiffWarning into errors: build records them instead
    d = build(DesignState(realisation="recursive", recursive_bits=4))
    assert len(d.warnings) == 1 and d.warnings[0].startswith("QuantizationWarning: bits=4")
    assert build(DesignState()).warnings == ()


def test_build_refuses_other_types():
    with pytest.raises(TypeError):
        build({"family": "jacobi"})


# ----------------------------------------------------------------------------- views


@pytest.mark.parametrize("state", REALISED, ids=IDS)
def test_views_columns_and_the_library_responses(state):
    design = build(state)
    sig = example_signal()
    v = views(design, sig, n_freq=123, n_kernel=77)
    assert set(v) == {"amplitude", "markers", "phase", "kernel", "impulse", "step", "signal"}
    for name, cols in v.items():
        n = {len(c) for c in cols.values()}
        assert len(n) == 1, name
        for c in cols.values():
            assert isinstance(c, np.ndarray)
    f, d = design.filter, design.differentiator
    a = v["amplitude"]
    w = a["w"]
    assert len(w) == 123 and np.all(np.diff(np.log(w)) > 0)
    assert np.allclose(np.diff(np.log(w)), np.log(w[1] / w[0]))  # log-spaced
    assert w[-1] == pytest.approx(math.pi / f.ts, rel=1e-12)
    assert np.allclose(a["f_hz"], w / (2 * math.pi), rtol=1e-15)
    H = np.asarray(f.frequency_response(w))
    H = H[-1] if H.ndim == 2 else H
    np.testing.assert_allclose(a["discrete"], np.abs(H), rtol=1e-12, atol=0)
    np.testing.assert_allclose(a["continuous"], np.abs(d.frequency_response(w, f.order)),
                               rtol=1e-12, atol=0)
    if d.family == "hermite":
        assert np.isnan(a["lowpass"]).all()
    else:
        np.testing.assert_allclose(a["lowpass"], od.spectra.lowpass_approximation(
            d, w, f.order), rtol=1e-12)
    if d.family != "jacobi":
        assert np.isnan(a["envelope_lower"]).all() and np.isnan(a["envelope_upper"]).all()
    mk = v["markers"]
    assert list(mk["name"]) == ["cutoff", "nyquist"]
    assert mk["w"][0] == d.cutoff and mk["w"][1] == math.pi / f.ts
    # the phase after removing the stated delay, and the group delay at low frequency: the
    # stated delay (exactness >= 1 makes the first moment the delay)
    p = v["phase"]
    np.testing.assert_allclose(np.exp(1j * p["phase_discrete"]),
                               np.exp(1j * np.angle(H * np.exp(1j * w * f.delay))), atol=1e-9)
    if design.figures["degree_of_exactness"] >= 1 and state.fir_normalize != "none":
        assert p["group_delay_discrete"][0] == pytest.approx(f.delay, abs=2e-2 * f.ts)
        assert p["group_delay_continuous"][0] == pytest.approx(d.delay, abs=2e-2 * f.ts)
    np.testing.assert_allclose(p["group_delay_continuous"], d.group_delay(w), rtol=1e-12)
    taps = getattr(f, "taps", None)
    if taps is not None:  # the exact group delay of the taps (scipy) where |H| is not tiny
        from scipy.signal import group_delay

        _, gd = group_delay((taps, [1.0]), w * f.ts)
        big = np.abs(H) > 1e-6 * np.abs(H).max()
        np.testing.assert_allclose(p["group_delay_discrete"][big], gd[big] * f.ts,
                                   rtol=1e-5, atol=1e-6 * f.ts)


@pytest.mark.parametrize("state", REALISED, ids=IDS)
def test_impulse_and_step_views_are_the_filter(state):
    design = build(state)
    f, d = design.filter, design.differentiator
    v = views(design, n_kernel=4001)
    h = v["impulse"]["h"]
    assert np.array_equal(v["impulse"]["t"], v["impulse"]["k"] * f.ts)
    assert np.allclose(v["impulse"]["h_over_ts"], h / f.ts)
    # the impulse response is the filter: its convolution with a signal is the filter's output
    y = np.random.default_rng(1).standard_normal(max(h.size + 50, 400))
    if state.realisation == "recursive":
        y = np.rint(1000 * y)  # integer counts (lsb None)
    out = np.asarray(f.apply(y))
    out = out[-1] if out.ndim == 2 else out
    ref = np.convolve(y, h)[: y.size]
    ok = np.isfinite(out)
    assert ok.sum() > 50
    tail = 0 if state.realisation in ("fir", "recursive") else 1e-5
    np.testing.assert_allclose(out[ok], ref[ok], rtol=1e-9,
                               atol=(1e-9 + tail) * np.max(np.abs(out[ok])))
    np.testing.assert_allclose(v["step"]["s"], np.cumsum(h), rtol=1e-12)
    # the continuous step response is the integral of the continuous kernel g^(n)
    # (from the second lag: the kernel may be infinite at lag 0, NaN in the view)
    k = v["kernel"]
    t, g, step = k["t"][1:], k["g"][1:], k["step"][1:]
    assert np.isfinite(g).all() and np.isfinite(step).all()
    integral = np.concatenate([[0.0], np.cumsum(0.5 * (g[1:] + g[:-1]) * np.diff(t))])
    scale = np.max(np.abs(step))
    assert np.max(np.abs(integral - (step - step[0]))) < 5e-3 * scale
    np.testing.assert_allclose(g, d.kernel_derivative(t, f.order), rtol=1e-12)
    if np.isfinite(k["step"][0]):
        assert k["step"][0] == pytest.approx(0.0, abs=1e-12 * scale)


def test_jacobi_envelopes_bracket_the_spectrum():
    # (3.4) holds asymptotically: within a percent from 30 cutoffs on
    d = build(DesignState(alpha=2.0, beta=5.0, cutoff=50.0))
    a = views(d, n_freq=300)["amplitude"]
    far = a["w"] > 30 * d.differentiator.cutoff
    assert far.sum() > 50
    assert np.all(a["envelope_lower"][far] <= a["continuous"][far] * 1.01)
    assert np.all(a["continuous"][far] <= a["envelope_upper"][far] * 1.01)
    assert np.all(a["envelope_lower"] <= a["envelope_upper"])


# ----------------------------------------------------------------------------- signals


def test_example_signal_panel_is_the_cli_example():
    sig = example_signal()
    ex = od.examples.two_sines()
    assert np.array_equal(sig.y, ex.y) and np.array_equal(sig.x, ex.x) and sig.ts == ex.ts
    d = build(DesignState())
    v = views(d, sig)["signal"]
    f = d.filter
    np.testing.assert_array_equal(v["estimate"], f.apply(sig.y))
    np.testing.assert_allclose(v["t_estimate"], sig.t - f.delay, rtol=0, atol=1e-15)
    np.testing.assert_allclose(v["truth"], ex.derivative(1, f.delay), rtol=1e-15)
    fig = signal_figures(d, sig)
    assert fig["rmse"] == od.metrics.rmse(ex.derivative(1, f.delay), f.apply(sig.y), f.window)
    assert fig["samples"] == 2000 and fig["valid"] == 2000 - f.window + 1
    assert round(fig["rmse"], 2) == 35.69  # what `orthodiff differentiate` prints


def test_signal_panel_is_exact_on_a_polynomial_upload():
    # a cubic through the CSV reader: the default design (degree of exactness 3 with "doe")
    # gives the exact derivative at the stated delay
    ts = 1e-3
    t = np.arange(300) * ts
    y = 2.0 + 3.0 * t - 40.0 * t**2 + 500.0 * t**3
    csv = "time,y\n" + "".join(f"{a!r},{b!r}\n" for a, b in zip(t.tolist(), y.tolist()))
    sig = parse_upload(csv.encode(), "cubic.csv")
    assert sig.ts == ts and sig.truth is None
    s = state_for_signal(DesignState(cutoff=300.0, fir_normalize="doe"), sig)
    assert s.ts == ts and s.signal == "upload"
    d = build(s)
    assert d.figures["degree_of_exactness"] == 3
    v = views(d, sig)["signal"]
    te = v["t_estimate"]
    ok = np.isfinite(v["estimate"])
    np.testing.assert_allclose(v["estimate"][ok], (3.0 - 80.0 * te + 1500.0 * te**2)[ok],
                               rtol=1e-8, atol=1e-8)
    assert np.isnan(v["truth"]).all()
    fig = signal_figures(d, sig)
    assert fig["rmse"] is None and fig["samples"] == 300


def test_signal_errors_name_the_field():
    sig = parse_upload(b"t,y\n0,1\n0.0002,2\n0.0004,3\n0.0006,4\n", "short.csv")
    d = build(DesignState())
    with pytest.raises(DesignError, match="longer than the signal") as e:
        views(d, sig)
    assert e.value.field == "signal"
    with pytest.raises(DesignError) as e:
        signal_figures(build(DesignState(ts=1e-4, cutoff=2000.0)), example_signal())
    assert e.value.field == "ts" and "0.0002" in str(e.value)


def test_signal_view_is_thinned_to_max_points():
    sig = example_signal()
    v = views(build(DesignState()), sig, max_points=300)["signal"]
    assert len(v["t"]) <= 300 and np.array_equal(v["t"], sig.t[:: math.ceil(2000 / 300)])


def test_recursive_panel_quantises_to_the_input_width():
    sig = example_signal()
    d = build(DesignState(realisation="recursive"))
    fig = signal_figures(d, sig)
    q = fig["lsb"]
    assert q == pytest.approx(np.max(np.abs(sig.y)) / (2**15 - 1), rel=1e-12)
    est = views(d, sig)["signal"]["estimate"]
    ref = d.filter.quantized_fir().apply(np.rint(sig.y / q)) * q
    np.testing.assert_allclose(est[18:], ref[18:], rtol=1e-9, atol=1e-9)
    fir = build(DesignState()).filter.apply(sig.y)
    assert np.max(np.abs(est[18:] - fir[18:])) < 1e-3 * np.max(np.abs(fir[18:]))


# ----------------------------------------------------------------------------- uploads


def _npy(a) -> bytes:
    b = io.BytesIO()
    np.save(b, a)
    return b.getvalue()


def test_upload_csv_with_and_without_time_column():
    s = parse_upload(b"t,y\n0,0\n0.001,1\n0.002,4\n0.003,9\n", "sq.csv")
    assert (s.ts, s.column, s.name) == (0.001, "y", "sq.csv")
    assert s.y.tolist() == [0, 1, 4, 9] and s.t.tolist() == [0, 0.001, 0.002, 0.003]
    s = parse_upload(b"y\n5\n6\n7\n", "plain.csv", ts=0.5)
    assert s.ts == 0.5 and s.t.tolist() == [0.0, 0.5, 1.0] and s.y.tolist() == [5, 6, 7]
    with pytest.raises(ValueError, match="no time column") as e:
        parse_upload(b"y\n5\n6\n7\n", "plain.csv")
    assert "--" not in str(e.value) and "plain.csv" in str(e.value)
    # several signal columns: the column is chosen by name, as with --column
    s = parse_upload(b"time,a,b\n0,1,2\n1,3,4\n2,5,6\n", "ab.csv", column="b")
    assert s.y.tolist() == [2, 4, 6] and s.column == "b"
    with pytest.raises(ValueError, match=r"^ab.csv: name the signal column .*\['a', 'b'\]"):
        parse_upload(b"time,a,b\n0,1,2\n1,3,4\n2,5,6\n", "ab.csv")


def test_upload_npy():
    s = parse_upload(_npy(np.arange(10.0) ** 2), "sq.npy", ts=0.1)
    assert s.ts == 0.1 and s.y.tolist() == (np.arange(10.0) ** 2).tolist()
    two = np.column_stack([np.arange(5) * 0.01, np.arange(5) * 3.0])
    s = parse_upload(_npy(two), "two.npy", time_column="0")
    assert s.ts == 0.01 and s.y.tolist() == [0, 3, 6, 9, 12] and s.column == "1"
    with pytest.raises(ValueError, match="not an NPY file"):
        parse_upload(b"y\n1\n2\n", "fake.npy", ts=1.0)
    with pytest.raises(ValueError, match="3-d"):
        parse_upload(_npy(np.zeros((2, 2, 2))), "cube.npy", ts=1.0)


def test_upload_limits_and_garbage():
    with pytest.raises(ValueError) as e:
        parse_upload(b"y\n" + b"1\n" * 600, "big.csv", limit=1000, ts=1.0)
    assert "1202 bytes" in str(e.value) and "limit of 1000 bytes" in str(e.value)
    assert MAX_UPLOAD_BYTES == 10 * 2**20
    with pytest.raises(ValueError, match="binary"):
        parse_upload(b"\x00\x01\x02garbage", "g.csv", ts=1.0)
    with pytest.raises(ValueError, match="UTF-8|UTF-16|line"):
        parse_upload(b"y\n\xff\xfe1\n", "bad.csv", ts=1.0)
    with pytest.raises(ValueError, match="empty"):
        parse_upload(b"  \n", "e.csv", ts=1.0)
    with pytest.raises(ValueError, match="CSV or NPY"):
        parse_upload(b"y\n1\n", "sheet.xlsx", ts=1.0)
    with pytest.raises(ValueError, match="ZIP"):
        parse_upload(b"PK\x03\x04rest", "a.csv", ts=1.0)
    with pytest.raises(TypeError):
        parse_upload("y\n1\n", "a.csv", ts=1.0)
    with pytest.raises(ValueError, match="at least 2"):
        parse_upload(b"y\n1\n", "one.csv", ts=1.0)
    with pytest.raises(ValueError, match="NaN or inf at sample 1"):
        parse_upload(b"y\n1\nnan\n3\n", "n.csv", ts=1.0)


def test_upload_blank_fields_and_non_uniform_time_name_the_line():
    with pytest.raises(ValueError) as e:
        parse_upload(b"t,y\n0,1\n1,\n2,3\n", "blank.csv")
    msg = str(e.value)
    assert "'blank.csv' line 3" in msg and "blank" in msg and "/tmp" not in msg
    with pytest.raises(ValueError) as e:
        parse_upload(b"t,y\n0,1\n1,2\n3,3\n4,5\n5,6\n", "jitter.csv")
    msg = str(e.value)
    assert msg.startswith("jitter.csv: the time column is not uniformly sampled (sample 2")
    assert "largest step is 2 s" in msg and "/tmp" not in msg
    assert "fill it in (the designer needs every value)" in str(
        pytest.raises(ValueError, parse_upload, b"t,y\n0,1\n1,\n", "b.csv").value)
    with pytest.raises(ValueError) as e:
        parse_upload(b"t,y\n0,1\n1,2,3\n2,3\n", "ragged.csv")
    assert "line 3" in str(e.value)


@settings(max_examples=60, deadline=None)
@given(data=st.binary(max_size=300), ext=st.sampled_from([".csv", ".npy", ".txt", ".bin"]))
def test_uploads_of_random_bytes_give_a_signal_or_a_valueerror(data, ext):
    try:
        s = parse_upload(data, "r" + ext, ts=1e-3)
    except ValueError as exc:
        assert str(exc)
    else:
        assert isinstance(s, Signal) and s.y.size >= 2 and np.isfinite(s.y).all()


def test_upload_file_name_is_not_a_path():
    s = parse_upload(b"t,y\n0,1\n1,2\n", "../../etc/passwd.csv")
    assert s.name == "../../etc/passwd.csv" and s.y.tolist() == [1, 2]


# ----------------------------------------------------------------------------- exports


@pytest.mark.parametrize("state", REALISED, ids=IDS)
def test_python_snippet_and_json_rebuild_the_filter(state):
    d = build(state)
    _, f = _library(state)  # the snippet exec'd in a fresh namespace
    assert f.to_json() == d.filter.to_json()
    g = od.from_json(export_json(d))
    assert type(g) is type(d.filter) and g.to_json() == d.filter.to_json()
    w = np.geomspace(1.0, math.pi / state.ts, 7)
    np.testing.assert_array_equal(g.frequency_response(w), d.filter.frequency_response(w))
    src = export_c(d, "my_diff")
    assert set(src) == {"my_diff.h", "my_diff.c"} and "my_diff_step" in src["my_diff.h"]


def test_export_c_refuses_a_bad_name():
    with pytest.raises(DesignError):
        export_c(build(DesignState()), "not a name")


# ----------------------------------------------------------------------------- tuning


def _short():
    s = od.examples.two_sines(duration=0.2)
    return Signal(t=s.t, y=s.y, ts=s.ts, name="short", x=s.x, truth=s.derivative)


@pytest.mark.parametrize("family", ["jacobi", "laguerre"])
def test_tune_gives_the_autotune_design(family):
    sig = _short()
    calls = []
    res = autotune_result(sig, family=family, search=QUICK,
                          progress=lambda n, sec: calls.append((n, sec)))
    ref = od.autotune(sig.y, sig.ts, order=1, family=family, search=QUICK)
    assert res.filter.to_json() == ref.filter.to_json()
    s = state_from_result(res, state_for_signal(DesignState(), sig))
    assert s.spec == "T" and s.family == family and s.ts == sig.ts
    assert build(s).filter.to_json() == res.filter.to_json()  # the same filter, exactly
    assert tune(sig, family=family, search=QUICK) == s
    assert all(n >= 0 and sec >= 0 for n, sec in calls)


def test_tune_iir_and_the_base_state():
    sig = _short()
    res = autotune_result(sig, family="laguerre", realization="iir", search=QUICK)
    s = state_from_result(res)
    assert (s.realisation, s.iir_method, s.alpha) == ("iir", "bilinear", res.differentiator.alpha)
    assert build(s).filter.to_json() == res.filter.to_json()
    # the order and the untouched fields come from the base state, ts from the signal
    base = DesignState(order=2, alpha=4.0, ts=1e-3, cutoff_unit="Hz")
    s2 = tune(sig, family="laguerre", base=base, search=QUICK)
    assert (s2.order, s2.ts, s2.signal, s2.cutoff_unit) == (2, sig.ts, "upload", "Hz")
    assert build(s2).filter.order == 2


def test_tune_all_families_and_hermite():
    sig = _short()
    res = autotune_result(sig, family="all", search=QUICK)
    s = state_from_result(res)
    best = res.best
    assert s.family == best.family
    f = build(s.replace(ts=sig.ts)).filter
    # Hermite: the realised centre is shifted again on rebuilding (by rounding): equal taps to
    # rounding; the other families exactly
    np.testing.assert_allclose(f.taps, best.filter.taps, rtol=1e-12, atol=1e-12 * np.max(
        np.abs(best.filter.taps)))
    assert f.delay == pytest.approx(best.filter.delay, rel=1e-12)


def test_front_view_columns():
    sig = _short()
    res = autotune_result(sig, family="laguerre", search=QUICK)
    v = front_view(res)
    n = {len(c) for c in v.values()}
    assert len(n) == 1 and n.pop() >= 2
    assert int(v["chosen"].sum()) == 1
    i = int(np.argmax(v["chosen"]))
    assert v["delay_s"][i] == pytest.approx(res.delay, rel=1e-9)
    assert set(v["family"]) == {"laguerre"}
    pts = res.front.points
    assert np.array_equal(v["rmse"][: len(pts)], [p.rmse for p in pts])


# ----------------------------------------------------------------------------- layering


def test_model_imports_no_browser_library():
    code = ("import sys, orthodiff.designer, orthodiff.designer.model as m; "
            "m.views(m.build(m.DesignState()), m.example_signal()); "
            "bad = [k for k in sys.modules if k.split('.')[0] in "
            "('bokeh', 'panel', 'tornado', 'selenium', 'matplotlib', 'pandas')]; "
            "print(bad); assert not bad")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr


@st.composite
def _any_state(draw):
    """Any state of the page with a window of at most a few hundred taps (keeps it quick):
    half of them shaped to be admissible, the rest anything the controls allow."""
    ts = draw(st.sampled_from([1e-4, 2e-4, 1e-3]))
    nyq = math.pi / ts
    fam = draw(st.sampled_from(list(REALISATIONS_BY_FAMILY)))
    order = draw(st.integers(0, 3))
    s = DesignState(
        family=fam, order=order, ts=ts,
        realisation=draw(st.sampled_from(REALISATIONS_BY_FAMILY[fam] + ("iir",))),
        alpha=draw(st.floats(-1.5, 9.0)), beta=draw(st.floats(-1.5, 9.0)),
        N=draw(st.integers(0, 4)), theta=draw(st.sampled_from(FIELDS["theta"].choices)),
        theta_value=draw(st.floats(-2.0, 2.0)),
        mu=draw(st.one_of(st.none(), st.floats(-1e-3, 0.05))),
        spec=draw(st.sampled_from(["cutoff", "T"])),
        cutoff=draw(st.floats(0.02 * nyq, 1.5 * nyq)) / draw(st.sampled_from([1.0, 2 * math.pi])),
        cutoff_unit=draw(st.sampled_from(["rad/s", "Hz"])),
        T=draw(st.floats(0.5, 60.0)) * ts,
        fir_rule=draw(st.sampled_from(FIELDS["fir_rule"].choices)),
        fir_normalize=draw(st.sampled_from(FIELDS["fir_normalize"].choices)),
        iir_method=draw(st.sampled_from(FIELDS["iir_method"].choices)),
        recursive_bits=draw(st.one_of(st.none(), st.integers(0, 60))),
    )
    if draw(st.booleans()):  # admissible shapes
        a = float(order + draw(st.integers(0, 5)))
        s = s.replace(alpha=a, beta=a + draw(st.integers(0, 2)), theta="min-delay", mu=None,
                      fir_rule="midpoint", recursive_bits=None,
                      realisation=draw(st.sampled_from(REALISATIONS_BY_FAMILY[fam])))
    return s


@settings(max_examples=30, deadline=None)
@given(_any_state())
def test_any_state_builds_or_names_the_field_and_its_views_never_fail(s):
    try:
        d = build(s)
    except DesignError as exc:
        assert exc.field in FIELDS and str(exc)
        return
    sig = example_signal() if s.ts == 2e-4 else None
    try:
        v = views(d, sig, n_freq=64, n_kernel=64)
        if sig is not None:
            signal_figures(d, sig)
    except DesignError as exc:  # the example is sampled at 0.2 ms; a window beyond it
        assert exc.field == "signal"
        v = views(d, None, n_freq=64, n_kernel=64)
    assert all(len({len(c) for c in cols.values()}) == 1 for cols in v.values())
    with warnings.catch_warnings():
        # a design with a pole on the unit circle (forward Euler at ts = 2 T) is built with
        # its warning, and loading it warns again: that warning only, and only for it
        marginal = getattr(d.filter, "poles", None) is not None and bool(
            np.any(np.abs(d.filter.poles) >= 1.0))
        if marginal:
            warnings.simplefilter("ignore", od.UnstableIIRWarning)
        assert od.from_json(export_json(d)).to_json() == d.filter.to_json()
    json.dumps(d.figures)
