"""Hostile and careless documents for ``od.from_json`` and names for ``to_c`` (issue 10, items
16 and 17): every malformed document is a ValueError naming the key and the rule, sizes are
bounded before anything is allocated, realised data must come from the stored design, and a
C name can neither break the file system nor shadow a standard header."""

from __future__ import annotations

import copy
import json
import math
import subprocess
import tracemalloc
import warnings

import needs
import numpy as np
import pytest
from golden_cases import GOLDEN
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import orthodiff as od
from orthodiff import _format
from orthodiff._c99 import MAX_C_NAME, STANDARD_HEADERS, check_c_name
from orthodiff.cli import main
from orthodiff.discrete.iir import AliasingWarning, IIRFilter, UnstableIIRWarning
from orthodiff.export import ExportMismatchWarning

GOLDEN_DOCS = {p.stem: p.read_text() for p in sorted(GOLDEN.glob("*.json"))}
GCC = needs.GCC


def doc(name: str) -> dict:
    return json.loads(GOLDEN_DOCS[name])


def load(d) -> object:
    return od.from_json(d if isinstance(d, str) else json.dumps(d))


def peak_bytes(fn) -> tuple[object, int]:
    """(result or exception, peak traced allocation in bytes) of fn()."""
    tracemalloc.start()
    try:
        try:
            out = fn()
        except Exception as exc:  # noqa: BLE001 - returned to the caller to inspect
            out = exc
        return out, tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


# ---------------------------------------------------------------------- the reported cases


def test_design_with_a_billion_N_is_refused_before_allocating():
    d = doc("design_jacobi")
    d["params"]["N"] = 10**9
    out, peak = peak_bytes(lambda: load(d))
    assert isinstance(out, ValueError)
    assert "N=1000000000 must be an integer in [0, 1000]" in str(out)
    assert peak < 20 * 2**20  # the 7.45 GiB of the report are never requested


def test_fir_with_a_huge_design_N_is_refused_too():
    d = doc("fir_midpoint")
    d["differentiator"]["params"]["N"] = 10**9
    with pytest.raises(ValueError, match=r"N=1000000000 must be an integer in \[0, 1000\]"):
        load(d)


@pytest.mark.parametrize("kind", [["fir"], {"a": 1}, 3, None, True, "x" * 300])
def test_a_type_that_is_not_a_known_string_is_a_value_error(kind):
    d = doc("fir_midpoint")
    d["type"] = kind
    with pytest.raises(ValueError, match="type|longer than"):
        load(d)


@pytest.mark.parametrize("text, match", [
    ('{"type": "fir", "taps": [1], "ts": 1' + "0" * 400 + ', "order": 0, "delay": 0}',
     r"too large: integers must be below 2\*\*1023"),
    ('{"type": "fir", "taps": [1], "ts": 1e400, "order": 0, "delay": 0}', "finite"),
    ('{"type": "fir", "taps": [NaN], "ts": 1e-3, "order": 0, "delay": 0}', "NaN is not a JSON"),
    ('{"type": "fir", "taps": [1], "ts": -Infinity, "order": 0, "delay": 0}', "-Infinity"),
    ("[" * 100_000 + "]" * 100_000, "nested deeper"),
    ('{"type": "fir", "taps": ' + "[" * 40 + "]" * 40 + "}", "nested deeper than 32"),
    ('{"type": "fir", "taps": [1], "ts": 1' + "0" * 5000 + "}", "not valid JSON"),
    (b"\xff\xfe\x00", "not valid JSON"),
    ("\ufeff{}", "not valid JSON"),
    ("", "not valid JSON"),
    ("[1, 2]", "dict"),
])
def test_malformed_text_is_a_value_error_naming_the_rule(text, match):
    with pytest.raises(ValueError, match=match):
        od.from_json(text)


def test_non_text_is_a_value_error():
    with pytest.raises(ValueError, match="str or bytes, got int"):
        od.from_json(3)


def test_a_huge_integer_in_a_tap_is_a_value_error_not_an_overflow():
    d = doc("fir_midpoint")
    d["taps"][0] = 10**400
    with pytest.raises(ValueError, match=r"document\['taps'\]\[0\]=.* too large"):
        load(d)


@pytest.mark.parametrize("key, value, match", [
    ("ts", "0.0002", "ts='0.0002' must be a finite number"),
    ("ts", [2e-4], "must be a finite number"),
    ("ts", True, "must be a finite number"),
    ("delay", None, "delay=None must be a finite number"),
    ("order", 1.0, r"order=1.0 must be an integer in \[0, 64\]"),
    ("order", 10**9, r"order=1000000000 must be an integer in \[0, 64\]"),
    ("method", ["midpoint"], "method=.* must be one of"),
    ("normalize", "polynomial", "normalize='polynomial' must be one of"),
    ("taps", "1, 2", "taps='1, 2' must be a list of numbers"),
    ("taps", [], "taps has 0 entries"),
    ("taps", [1.0, [2.0]], r"taps\[1\]=\[2.0\] must be a number"),
    ("differentiator", "jacobi", "expected a dict"),
    ("differentiator", [1], "expected a dict"),
    ("format_version", "1", "format_version='1' must be an integer from 1 to 1"),
    ("format_version", 0, "format_version=0 must be an integer from 1 to 1"),
    ("format_version", 2, "newer than this orthodiff"),
])
def test_a_wrong_type_or_range_names_the_key_and_the_rule(key, value, match):
    d = doc("fir_midpoint")
    d[key] = value
    with pytest.raises(ValueError, match=match):
        load(d)


@pytest.mark.parametrize("key, value, match", [
    ("params", [1], "params=.* must be a dict"),
    ("params", {"alpha": 3, "beta": 3, "N": 1, "T": 1e-2, "gamma": 2}, "do not fit Jacobi"),
    ("params", {"alpha": [3], "beta": 3, "N": 1, "T": 1e-2}, "alpha=.* must be a real number"),
    ("realised", "x", "realised='x' must be a dict"),
    ("realised", {"delay": [1]}, r"realised delay=\[1\] must be a finite number"),
])
def test_design_entries_are_checked(key, value, match):
    d = doc("design_jacobi")
    d[key] = value
    with pytest.raises(ValueError, match=match):
        load(d)


def test_long_strings_and_keys_are_refused_before_use():
    d = doc("fir_midpoint")
    d["method"] = "m" * 10**6
    with pytest.raises(ValueError, match="longer than 256 characters") as info:
        load(d)
    assert len(str(info.value)) < 300  # the message never echoes the document
    d = doc("fir_midpoint")
    d["k" * 1000] = 1
    with pytest.raises(ValueError, match="keys must be strings of at most 256"):
        load(d)


def test_sizes_are_checked_against_the_limits_before_allocating(monkeypatch):
    monkeypatch.setitem(_format.LIMITS, "taps", 10)
    d = doc("fir_midpoint")
    with pytest.raises(ValueError, match="taps has 18 entries; it must have 1 to 10"):
        load(d)
    monkeypatch.setitem(_format.LIMITS, "sections", 2)
    with pytest.raises(ValueError, match="sos has 3 rows; at most 2"):
        load(doc("iir_bilinear"))
    monkeypatch.setitem(_format.LIMITS, "states", 4)
    with pytest.raises(ValueError, match="A has 5 rows; at most 4"):
        load(doc("svf"))
    monkeypatch.setitem(_format.LIMITS, "integer_taps", 5)
    with pytest.raises(ValueError, match="integer_taps has 20 entries"):
        load(doc("recursive"))


def test_the_text_and_its_number_of_values_are_bounded_before_parsing(monkeypatch):
    monkeypatch.setitem(_format.LIMITS, "document_chars", 100)
    with pytest.raises(ValueError, match="the limit is LIMITS\\['document_chars'\\]=100"):
        od.from_json(GOLDEN_DOCS["fir_midpoint"])
    monkeypatch.setitem(_format.LIMITS, "document_chars", 2**26)
    monkeypatch.setitem(_format.LIMITS, "items", 10)
    with pytest.raises(ValueError, match="more than 10 values"):
        od.from_json(GOLDEN_DOCS["fir_midpoint"])


def test_a_long_list_of_zeros_costs_a_bounded_parse():
    text = "[" + "0," * (2**22) + "0]"
    out, peak = peak_bytes(lambda: od.from_json(text))
    assert isinstance(out, ValueError) and "more than" in str(out)
    assert peak < 3 * len(text)  # refused before the list is built


def test_a_recursive_document_with_random_integer_taps_is_refused_by_its_degree():
    d = doc("recursive")
    d["integer_taps"] = [int(v) for v in np.random.default_rng(0).integers(-2**40, 2**40, 3000)]
    with pytest.raises(ValueError, match="not a polynomial sequence of degree < 128"):
        load(d)


# ---------------------------------------------------------------------- realised vs design


def test_fir_delay_and_taps_must_come_from_the_stored_design():
    d = doc("fir_midpoint")
    d["delay"] = 123
    with pytest.raises(ValueError, match="stored delay=123.0 is not what the stored design"):
        load(d)
    d = doc("fir_midpoint")
    d["taps"] = [1, -1]
    with pytest.raises(ValueError, match="the stored design's window has 18 cells of "
                                         r"ts=0.0002 s, the stored taps make 2"):
        load(d)
    d = doc("fir_midpoint")
    d["taps"][3] *= 1.001
    with pytest.raises(ValueError, match='set "method": "custom"'):
        load(d)


def test_a_laguerre_fir_longer_than_any_tolerance_gives_is_refused_before_designing():
    d = doc("fir_zoh_moment")
    d["taps"] = d["taps"] * 100
    with pytest.raises(ValueError, match="window has at most .* cells of ts=0.0001 s .any tol.,"
                                         " the stored taps make"):
        load(d)


def test_fir_taps_off_by_rounding_load_with_a_warning_and_custom_taps_load_silently():
    d = doc("fir_midpoint")
    d["taps"][3] *= 1 + 1e-8  # another version's rounding: a warning, the stored taps kept
    with pytest.warns(ExportMismatchWarning, match="written by another version"):
        f = load(d)
    assert f.taps[3] == d["taps"][3]
    d = doc("fir_midpoint")
    d["taps"] = [1, -1]
    d["delay"] = 123
    d["method"] = "custom"  # the document says the taps are its own
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        f = load(d)
    assert list(f.taps) == [1.0, -1.0] and f.delay == 123.0


@pytest.mark.parametrize("bits", [12, 20, None])
def test_a_quantized_fir_loads_back_whatever_its_bits(bits):
    r = od.Jacobi(alpha=2, beta=2, N=1, T=2e-2).to_recursive(1e-3, order=1, bits=bits)
    q = r.quantized_fir()
    assert q.method == "custom" and q.differentiator == r.differentiator
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        g = od.from_json(q.to_json())
    assert np.array_equal(g.taps, q.taps)


def test_a_document_with_a_design_must_state_its_method():
    d = doc("fir_midpoint")
    del d["method"]
    with pytest.raises(ValueError, match='needs its "method"'):
        load(d)


@pytest.mark.parametrize("name, key, index", [
    ("iir_bilinear", "sos", (0, 0)), ("iir_zoh", "b", (1,)), ("iir_zoh", "a", (2,)),
    ("iir_zoh", "delay", ()), ("iir_zoh", "gain", ()), ("iir_zoh", "poles", (0, 0)),
    ("svf", "A", (1, 1)), ("svf", "C", (2, 0)), ("svf", "delays", (0,)),
    ("svf", "continuous", (0, 4, 1)), ("svf", "continuous_delays", (1,)),
    ("recursive", "integer_taps", (3,)), ("recursive", "scale", ()),
    ("recursive_lsb", "delay", ()), ("notch", "delay", ()), ("notch", "b", (0,)),
])
def test_every_realisation_checks_its_data_against_its_design(name, key, index):
    d = doc(name)
    if index:
        target = d[key]
        for i in index[:-1]:
            target = target[i]
        target[index[-1]] = target[index[-1]] * 1.01 + 1
    else:
        d[key] = d[key] * 1.01 + 1e-3
    with pytest.raises(ValueError, match=f"{key}|does not match"):
        load(d)


@pytest.mark.filterwarnings("ignore::orthodiff.export.ExportMismatchWarning")
def test_iir_with_another_number_of_poles_than_its_design_is_refused_cheaply():
    d = doc("iir_zoh")
    d["differentiator"]["params"]["alpha"] = 900.0
    with pytest.raises(ValueError, match=r"has 902 poles \(alpha \+ N \+ 1\), the stored a has "
                                         "5"):
        load(d)


def test_an_unstable_iir_warns_on_loading_as_to_iir_does():
    with pytest.warns(UnstableIIRWarning), warnings.catch_warnings():
        warnings.simplefilter("ignore", AliasingWarning)
        f = od.Laguerre(alpha=5, N=0, T=2.8e-3).to_iir(6e-3, order=1, method="euler")
    text = f.to_json()
    with pytest.warns(UnstableIIRWarning, match="on or outside the unit circle"):
        g = od.from_json(text)
    assert g.to_json() == text
    custom = IIRFilter(sos=[[1, 0, 0, 1, -1.5, 0]], b=[1, 0], a=[1, -1.5], ts=1e-3,
                                   order=0, delay=0.0)
    with pytest.warns(UnstableIIRWarning, match="magnitude 1.5"):
        od.from_json(custom.to_json())
    with pytest.warns(UnstableIIRWarning, match="pole on or outside the unit circle"):
        od.from_json(custom.with_form("direct").to_json())  # a Schur-Cohn test, no roots


def test_an_unstable_state_variable_filter_warns_on_loading():
    d = doc("svf")
    d["method"] = "custom"
    d["A"] = [[1.2 if i == j else 0.0 for j in range(5)] for i in range(5)]
    with pytest.warns(UnstableIIRWarning, match="magnitude 1.2"):
        load(d)


@pytest.mark.parametrize("name", sorted(GOLDEN_DOCS))
def test_every_golden_document_loads_silently_and_identically(name):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        obj = od.from_json(GOLDEN_DOCS[name])
    assert obj.to_json() == GOLDEN_DOCS[name]


# ---------------------------------------------------------------------- fuzz


def _paths(v, prefix=()):
    """Every path (tuple of keys/indices) into a decoded document, the root included."""
    out = [prefix]
    if isinstance(v, dict):
        for k, item in v.items():
            out += _paths(item, (*prefix, k))
    elif isinstance(v, list):
        for i, item in enumerate(v[:4]):  # a few entries of each list
            out += _paths(item, (*prefix, i))
    return out


_NAN = object()  # replaced by the NaN literal in the text
MUTATIONS = ["delete", "list", "dict", "string", "long string", "null", "bool", "deep",
             "1e300", "-1", "0", "NaN", "huge int", "negative", "int", "empty list"]


def _scaled(old, factor):
    """old * factor for a number (inf if that overflows: written as the Infinity literal),
    else factor."""
    if not isinstance(old, (int, float)) or isinstance(old, bool):
        return factor
    try:
        return old * factor
    except OverflowError:
        return math.inf


def _mutate(d, path, how):
    if not path:
        return {"type": d.get("type")} if how == "delete" else d
    parent = d
    for k in path[:-1]:
        parent = parent[k]
    k = path[-1]
    old = parent[k]
    if how == "delete":
        if isinstance(parent, dict):
            del parent[k]
        else:
            parent.pop(k)
        return d
    new = {
        "list": [old], "dict": {"x": old}, "string": str(old)[:20], "long string": "s" * 5000,
        "null": None, "bool": True, "deep": json.loads("[" * 50 + "1" + "]" * 50),
        "1e300": _scaled(old, 1e300),
        "-1": -1, "0": 0, "NaN": _NAN, "huge int": 10**400, "int": 7,
        "negative": -old if isinstance(old, (int, float)) else -3.5, "empty list": [],
    }[how]
    parent[k] = new
    return d


def _text(d) -> str:
    return json.dumps(d, allow_nan=True, default=lambda o: float("nan"))


def _check_load(text: str, loader=None):
    """from_json (or ``loader``, a class's own from_json) raises only ValueError, allocates a
    bounded amount, and what it returns re-serialises to a document that loads again to the
    same text."""
    loader = od.from_json if loader is None else loader
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out, peak = peak_bytes(lambda: loader(text))
        assert peak < 64 * 2**20, peak
        if isinstance(out, Exception):
            assert isinstance(out, ValueError), repr(out)
            assert len(str(out)) < 2000
            return
        again = out.to_json()
        assert od.from_json(again).to_json() == again


@settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_fuzz_mutations_of_every_golden_document(data):
    name = data.draw(st.sampled_from(sorted(GOLDEN_DOCS)), label="golden")
    d = doc(name)
    for _ in range(data.draw(st.integers(1, 3), label="mutations")):
        paths = _paths(d)
        path = data.draw(st.sampled_from(paths), label="path")
        how = data.draw(st.sampled_from(MUTATIONS), label="mutation")
        d = _mutate(copy.deepcopy(d), path, how)
    text = _text(d)
    _check_load(text)
    cls = _format.lookup(json.loads(GOLDEN_DOCS[name])["type"])  # the class's own door
    _check_load(text, cls.from_json)


@settings(max_examples=40, deadline=None)
@given(st.one_of(
    st.text(max_size=200),
    st.binary(max_size=200),
    st.recursive(st.none() | st.booleans() | st.floats() | st.integers() | st.text(max_size=8),
                 lambda c: st.lists(c, max_size=4) | st.dictionaries(st.text(max_size=8), c,
                                                                     max_size=4),
                 max_leaves=20).map(lambda v: json.dumps(v, allow_nan=True)),
    st.fixed_dictionaries({"type": st.sampled_from(sorted({json.loads(t)["type"]
                                                            for t in GOLDEN_DOCS.values()}))},
                          optional={k: st.none() | st.floats() | st.integers() | st.text(
                              max_size=5) | st.lists(st.floats(), max_size=3)
                              for k in ("taps", "ts", "order", "delay", "params", "sos", "b",
                                        "a", "A", "B", "C", "D", "orders", "delays",
                                        "integer_taps", "scale", "w0", "Q")}
                          ).map(lambda v: json.dumps(v, allow_nan=True)),
))
def test_fuzz_random_text(text):
    _check_load(text)


# ---------------------------------------------------------------------- C names


def _fir():
    return od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)


def test_a_300_character_name_is_refused_in_the_library_and_the_cli(tmp_path, capsys):
    with pytest.raises(ValueError, match=f"has 300 characters; at most {MAX_C_NAME}"):
        _fir().to_c("a" * 300)
    code = main(["design", "--cutoff", "2010.6", "--ts", "2e-4", "--export", "c", "--name",
                 "a" * 300, "-o", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 1 and "at most 51" in err and "File name too long" not in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("header", sorted(STANDARD_HEADERS))
def test_names_of_standard_headers_are_refused_in_any_case(header):
    for name in (header, header.upper(), header.capitalize()):
        with pytest.raises(ValueError, match=f"hides the standard header <{header}.h>|keyword"):
            check_c_name(name)


@pytest.mark.parametrize("name, match", [
    ("int", "C keyword"), ("bool", "C keyword"), ("_Atomic", "C keyword"),
    ("__x", "reserved"), ("_Foo", "reserved"), ("con", "device name"), ("LPT1", "device"),
    ("1abc", "C identifier"), ("a-b", "C identifier"), ("", "C identifier"), (b"x", "string"),
    ("é", "C identifier"),
])
def test_keywords_reserved_and_invalid_names_are_refused(name, match):
    with pytest.raises(ValueError, match=match):
        check_c_name(name)


@pytest.mark.parametrize("filt", ["fir", "iir", "iir_direct", "svf", "recursive", "notch"])
def test_every_to_c_refuses_a_header_name(filt):
    from orthodiff.detection import NotchFilter

    lag = od.Laguerre(alpha=3, N=1, T=1e-2)
    f = {"fir": _fir, "iir": lambda: lag.to_iir(1e-3, order=1),
         "iir_direct": lambda: lag.to_iir(1e-3, order=1).with_form("direct"),
         "svf": lambda: lag.state_variable_filter(1e-3, order=1),
         "recursive": lambda: od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).to_recursive(1e-3,
                                                                                    order=1),
         "notch": lambda: NotchFilter(w0=300.0, Q=2.0, ts=1e-3)}[filt]()
    with pytest.raises(ValueError, match="standard header"):
        od.export.to_c(f, "Stdio")


def test_the_direct_form_header_names_the_arithmetic_it_runs():
    f = od.Laguerre(alpha=3, N=1, T=1e-2).to_iir(1e-3, order=1)
    sos = f.to_c("x")
    direct = f.with_form("direct").to_c("x")
    assert "scipy.signal.sosfilt)" in sos["x.h"] and "lfilter" not in sos["x.h"]
    assert "scipy.signal.lfilter)" in direct["x.h"] and "sosfilt" not in direct["x.h"]
    assert "lfilter_zi" in direct["x.c"] and "sosfilt" not in direct["x.c"]


@pytest.mark.needs_gcc
@pytest.mark.parametrize("form", ["fir", "direct"])
def test_the_longest_name_compiles_with_gcc(tmp_path, form):
    name = "n" * (MAX_C_NAME - 1) + "Q"
    if form == "fir":
        f = _fir()
    else:
        f = od.Laguerre(alpha=3, N=1, T=1e-2).to_iir(1e-3, order=1).with_form("direct")
    src = f.to_c(name)
    for fn, text in src.items():
        (tmp_path / fn).write_text(text)
    (tmp_path / "main.c").write_text(
        f'#include <math.h>\n#include <stdio.h>\n#include "{name}.h"\n'
        f"int main(void) {{ {name}_state s; double y = 0.0; int k;\n"
        f"  {name}_init(&s);\n  for (k = 0; k < 40; ++k) y = {name}_step(&s, 0.003 * k);\n"
        '  printf("%.17g\\n", y); return isnan(y) ? 1 : 0; }\n')
    exe = tmp_path / "run"
    subprocess.run([GCC, "-std=c99", "-Wall", "-Werror", "-pedantic", "-o", str(exe),
                    str(tmp_path / "main.c"), str(tmp_path / f"{name}.c"), "-lm"],
                   check=True, capture_output=True, text=True)
    out = float(subprocess.run([str(exe)], check=True, capture_output=True,
                               text=True).stdout)
    y = 0.003 * np.arange(40)
    ref = f.apply(y)[-1]
    assert math.isclose(out, ref, rel_tol=1e-9, abs_tol=1e-12)
