"""JSON round trips (bit-exact), dispatch by type, C99 export compiled with gcc, cost counts."""

from __future__ import annotations

import json
import subprocess
import warnings

import needs
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import orthodiff as od
from orthodiff import export
from orthodiff.export import ExportMismatchWarning, from_dict, from_json

design_from_dict = od.Differentiator.from_dict

DESIGNS = [
    od.Jacobi(alpha=3, beta=3, N=1, T=3.6e-3),
    od.Jacobi(alpha=2.5, beta=7.25, N=2, T=1e-2, theta="delay-free"),
    od.Jacobi(alpha=1, beta=2, N=2, T=5e-3, theta=0.3),
    od.Jacobi(alpha=5, beta=5, N=0, T=27.4e-3),
    od.Laguerre(alpha=3, N=1, T=6e-4),
    od.Laguerre(alpha=0.5, N=2, T=1e-3, theta="delay-free"),
    od.Laguerre(alpha=4, N=1, T=1e-3, theta=0.7),
    od.Hermite(N=1, T=0.91e-3, mu=90e-3),
    od.Hermite(N=2, T=1e-3, mu=10e-3, theta=-0.25),
]


@pytest.mark.parametrize("d", DESIGNS, ids=repr)
def test_design_round_trip_exact(d):
    s = d.to_json()
    for back in (from_json(s), type(d).from_json(s), type(d).from_dict(json.loads(s))):
        assert type(back) is type(d)
        assert back == d
        assert back.theta == d.theta and back.theta_mode == d.theta_mode
        assert back.delay == d.delay and back.T == d.T
    doc = json.loads(s)
    assert doc["type"] == d.family
    assert doc["realised"]["theta"] == d.theta
    assert doc["realised"]["delay"] == d.delay
    # theta is stored as requested: the mode string, or the float for a custom point
    assert doc["params"]["theta"] == (d.theta if d.theta_mode == "custom" else d.theta_mode)


def test_design_dict_layout():
    d = od.Jacobi(alpha=3, beta=3, N=1, T=3.6e-3)
    doc = d.to_dict()
    assert doc["params"] == {"alpha": 3.0, "beta": 3.0, "N": 1, "T": 3.6e-3,
                             "theta": "min-delay"}
    assert doc["realised"]["cutoff"] == d.cutoff
    assert doc["format_version"] == export.FORMAT_VERSION


def test_design_from_wrong_class_and_bad_params():
    s = od.Laguerre(alpha=3, N=1, T=6e-4).to_json()
    with pytest.raises(ValueError, match="Jacobi"):
        od.Jacobi.from_json(s)
    doc = json.loads(s)
    doc["params"]["beta"] = 2.0
    with pytest.raises(ValueError, match="do not fit Laguerre"):
        design_from_dict(doc)
    doc["params"] = {"alpha": -3.0, "N": 1, "T": 6e-4, "theta": "min-delay"}
    with pytest.raises(ValueError, match="alpha"):
        design_from_dict(doc)
    with pytest.raises(ValueError, match="newer"):
        design_from_dict({**json.loads(s), "format_version": 99})
    with pytest.raises(ValueError, match="not valid JSON"):
        od.Jacobi.from_json("{nope")


def test_mismatched_realised_values_warn():
    doc = od.Jacobi(alpha=3, beta=3, N=1, T=3.6e-3).to_dict()
    doc["realised"]["delay"] *= 1.001
    with pytest.warns(ExportMismatchWarning, match="delay"):
        design_from_dict(doc)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        design_from_dict(doc, check=False)


FIRS = [
    od.Jacobi(alpha=3, beta=3, N=1, T=3.6e-3).discretize(2e-4, order=1),
    od.Jacobi(alpha=3, beta=3, N=1, T=3.6e-3).discretize(2e-4, order=2, method="trapezoidal",
                                                         normalize="doe"),
    od.Laguerre(alpha=3, N=1, T=6e-4).discretize(2e-4, order=1, method="foh",
                                                 normalize="moment"),
    od.Hermite(N=1, T=0.91e-3, mu=90e-3).discretize(2e-4, order=1, normalize=None),
    od.FIRFilter(taps=[0.1, 1 / 3, -2e-300, 7.0], ts=1e-3, order=0, delay=1.5e-3),
]


@pytest.mark.parametrize("f", FIRS, ids=repr)
def test_fir_round_trip_bit_exact(f):
    s = f.to_json()
    g = from_json(s)
    assert type(g) is type(f)
    assert g.taps.dtype == np.float64
    assert np.array_equal(g.taps.view(np.uint64), f.taps.view(np.uint64))  # bit for bit
    assert (g.ts, g.order, g.delay, g.method, g.normalize) == (
        f.ts, f.order, f.delay, f.method, f.normalize)
    assert g.differentiator == f.differentiator
    assert od.FIRFilter.from_dict(json.loads(s)).window == f.window
    # and the rebuilt filter computes the same thing
    y = np.random.default_rng(0).normal(size=f.window + 20)
    assert np.array_equal(g.apply(y), f.apply(y), equal_nan=True)


@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(allow_nan=False, allow_infinity=False, width=64), min_size=1,
                max_size=40))
def test_any_float_taps_round_trip(taps):
    f = od.FIRFilter(taps=taps, ts=1e-3, order=0, delay=0.0)
    g = from_json(f.to_json())
    assert np.array_equal(g.taps.view(np.uint64), f.taps.view(np.uint64))


def test_dispatch_errors():
    with pytest.raises(ValueError, match="unknown"):
        from_json('{"type": "kalman"}')
    with pytest.raises(ValueError, match="unknown"):
        from_dict({"taps": [1.0]})
    with pytest.raises(ValueError, match="dict"):
        from_json("[1, 2]")
    with pytest.raises(ValueError, match="not valid JSON"):
        from_json("{")
    with pytest.raises(ValueError, match="'taps'"):
        from_json('{"type": "fir", "ts": 1.0, "order": 0, "delay": 0.0}')
    with pytest.raises(ValueError, match="list of numbers"):
        from_json('{"type": "fir", "taps": ["a"], "ts": 1.0, "order": 0, "delay": 0.0}')
    with pytest.raises(ValueError, match="ts"):
        from_json('{"type": "fir", "taps": [1.0], "ts": -1.0, "order": 0, "delay": 0.0}')


def test_front_door_finds_every_type_in_a_fresh_interpreter():
    """from_json works for every registered type without the caller importing its module
    (the registry imports the providers on the first unknown type)."""
    import subprocess
    import sys

    from golden_cases import GOLDEN

    texts = {p.stem: p.read_text() for p in sorted(GOLDEN.glob("*.json"))}
    code = (
        "import json, sys, orthodiff as od\n"
        "texts = json.loads(sys.stdin.read())\n"
        "out = {k: [type(od.from_json(t)).__name__, od.from_json(t).to_json() == t]\n"
        "       for k, t in texts.items()}\n"
        "print(json.dumps(out))\n"
    )
    res = subprocess.run([sys.executable, "-c", code], input=json.dumps(texts),
                         capture_output=True, text=True, check=True)
    out = json.loads(res.stdout)
    names = {k: v[0] for k, v in out.items()}
    assert all(v[1] for v in out.values()), out
    assert names["iir_bilinear"] == "IIRFilter" and names["svf"] == "StateVariableFilter"
    assert names["recursive"] == "RecursiveJacobi" and names["notch"] == "NotchFilter"
    assert names["design_hermite"] == "Hermite" and names["fir_midpoint"] == "FIRFilter"


def test_deprecated_export_helpers_still_work_and_say_so():
    f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
    with pytest.warns(DeprecationWarning, match="to_dict"):
        assert export.filter_to_dict(f) == f.to_dict()
    with pytest.warns(DeprecationWarning, match="from_dict"):
        assert export.fir_from_dict(f.to_dict()).to_json() == f.to_json()
    with pytest.warns(DeprecationWarning, match="to_c"):
        assert export.fir_to_c(f, "x") == f.to_c("x")
    with pytest.warns(DeprecationWarning, match="from_dict"):
        assert export.design_from_dict(f.differentiator.to_dict()) == f.differentiator


# ---------------------------------------------------------------------- C export

GCC = needs.GCC

MAIN_C = r"""
#include <stdio.h>
#include <math.h>
#include "NAME.h"
int main(int argc, char **argv) {
    FILE *in = fopen(argv[1], "r");
    FILE *out = fopen(argv[2], "w");
    NAME_state s;
    double x, y;
    (void)argc;
    if (!in || !out) return 2;
    NAME_init(&s);
    while (fscanf(in, "%lf", &x) == 1) {
        y = NAME_step(&s, x);
        if (isnan(y)) fprintf(out, "nan\n"); else fprintf(out, "%.17g\n", y);
    }
    fclose(in);
    fclose(out);
    return 0;
}
"""


def _build(tmp_path, f, name):
    src = f.to_c(name)
    assert set(src) == {f"{name}.h", f"{name}.c"}
    for fn, text in src.items():
        (tmp_path / fn).write_text(text)
    (tmp_path / "main.c").write_text(MAIN_C.replace("NAME", name))
    exe = tmp_path / "run"
    subprocess.run(
        [GCC, "-std=c99", "-O2", "-Wall", "-Werror", "-pedantic", "-o", str(exe),
         str(tmp_path / "main.c"), str(tmp_path / f"{name}.c"), "-lm"],
        check=True, capture_output=True, text=True,
    )
    return exe


def _run(tmp_path, exe, y):
    inp = tmp_path / "in.txt"
    outp = tmp_path / "out.txt"
    # write samples; non-finite ones as text the C library reads back (nan, inf)
    inp.write_text("\n".join("nan" if np.isnan(v) else ("inf" if v > 0 else "-inf")
                             if np.isinf(v) else f"{v:.17g}" for v in y) + "\n")
    subprocess.run([str(exe), str(inp), str(outp)], check=True)
    return np.array([float(t) for t in outp.read_text().split()])


@pytest.mark.needs_gcc
@pytest.mark.parametrize("f, name", [(FIRS[0], "jac18"), (FIRS[3], "herm"),
                                     (od.Jacobi(alpha=5, beta=5, N=0, T=27.4e-3)
                                      .discretize(1e-4, order=3), "coll_g3"),
                                     (FIRS[4], "_custom4")])
def test_c_export_matches_python(tmp_path, f, name):
    exe = _build(tmp_path, f, name)
    rng = np.random.default_rng(7)
    y = 2.0 + np.sin(np.arange(f.window + 400) * 0.01) + 0.05 * rng.normal(size=f.window + 400)
    out = _run(tmp_path, exe, y)
    ref = f.apply(y)
    assert out.shape == ref.shape
    np.testing.assert_array_equal(np.isnan(out), np.isnan(ref))
    ok = ~np.isnan(ref)
    scale = np.sum(np.abs(f.taps)) * np.max(np.abs(y))
    assert np.max(np.abs(out[ok] - ref[ok])) <= 1e-12 * scale
    # the coefficients in the C source read back to the same float64
    csrc = f.to_c(name)[f"{name}.c"]
    body = csrc[csrc.index("= {") + 3 : csrc.index("};")]
    back = np.array([float(t) for t in body.replace("\n", " ").split(",")])
    assert np.array_equal(back.view(np.uint64), f.taps.view(np.uint64))


@pytest.mark.needs_gcc
def test_c_export_nonfinite_input_matches_propagate(tmp_path):
    f = FIRS[0]
    exe = _build(tmp_path, f, "jprop")
    y = np.random.default_rng(2).normal(size=f.window * 4)
    y[[30, 31, 60]] = [np.nan, np.inf, -np.inf]
    out = _run(tmp_path, exe, y)
    ref = f.apply(y, nan_policy="propagate")
    np.testing.assert_array_equal(np.isnan(out), np.isnan(ref))
    ok = ~np.isnan(ref)
    assert np.max(np.abs(out[ok] - ref[ok])) <= 1e-12 * np.sum(np.abs(f.taps)) * 4


@pytest.mark.parametrize("bad", ["1abc", "a-b", "", "int", "while", "__x", "_Abc", "a b", 3,
                                 "é"])
def test_c_name_must_be_identifier(bad):
    with pytest.raises(ValueError, match="name="):
        FIRS[0].to_c(bad)


def test_c_header_declares_the_interface():
    h = FIRS[0].to_c("dd")["dd.h"]
    assert "} dd_state;" in h
    assert "void dd_init(dd_state *s);" in h
    assert "double dd_step(dd_state *s, double x);" in h
    assert f"#define DD_TAPS {FIRS[0].window}u" in h


# ---------------------------------------------------------------------- cost (thesis counts)


@pytest.mark.thesis
def test_cost_matches_thesis_text_and_section_4_1_3():
    """Thesis (3.11) text and (3.28): a window of L taps needs L multiplications, L - 1
    additions (2L - 1 operations), L coefficients and L past values.  Section 4.1.3: the Jacobi
    differentiator alpha = beta = 5, N = 0, T = 27.4 ms at ts = 0.1 ms has 274 taps; its first
    and third derivative filters together need 1094 operations and 548 coefficients."""
    d = od.Jacobi(alpha=5, beta=5, N=0, T=27.4e-3)
    f1, f3 = d.discretize(1e-4, order=1), d.discretize(1e-4, order=3)
    assert f1.window == f3.window == 274
    c1, c3 = f1.cost(), f3.cost()
    assert c1.operations + c3.operations == 1094
    assert c1.coefficients + c3.coefficients == 548
    assert c1.past_inputs + c3.past_inputs == 548
    assert c1.past_outputs == 0


@pytest.mark.thesis
@pytest.mark.parametrize("L, ops, past", [(28, 55, 28), (55, 109, 55)])
def test_cost_reproduces_table_3_4_fir_operations(L, ops, past):
    """Table 3.4, rows C, Hermite (window 28) and Laguerre (window 55): 55 and 109 arithmetic
    operations, 28 and 55 past values.  (The table's coefficient row, 56 and 110, is 2L: the
    coefficients plus the past values, i.e. Cost.storage.)"""
    c = od.FIRFilter(taps=np.ones(L) / L, ts=1e-3, order=0, delay=0.0).cost()
    assert c.operations == ops
    assert c.past_inputs == past
    assert c.storage == 2 * L
    assert c.multiplications == L and c.additions == L - 1

