"""Tests for the mutation holes of ``discrete/iir.py``'s documents, streams and C export
(issue 15; classified in docs/mutation/iir_docs.md).

The facts asserted come from the definitions and the documentation, not from the library's
output: the documented messages written out in full, the documented defaults and limits of
:meth:`IIRFilter.from_dict`, pole magnitudes from :func:`numpy.roots` of each section or of
``a``, operation counts done by hand on literal coefficients (and the state count read off
:func:`scipy.signal.sosfilt`'s final state), :func:`scipy.signal.lfilter` /
:func:`~scipy.signal.sosfilt` as the reference of every stream, and the generated C compiled
with gcc.
"""

from __future__ import annotations

import math
import re
import subprocess
import warnings

import needs
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import signal

import orthodiff as od
from orthodiff.discrete.base import Cost
from orthodiff.discrete.iir import (
    IIRFilter,
    IIRStream,
    InexactHoldWarning,
    UnstableIIRWarning,
)

HINT = ('set "method": "custom" to load coefficients that do not come from the design, or '
        "design the filter again")
UNSTABLE = ("the loaded IIR filter has a pole {size}on or outside the unit circle: the discrete "
            "filter is unstable (its output grows without bound); design it again with "
            "method='bilinear' or a smaller ts")


def full(message: str) -> str:
    return "^" + re.escape(message) + "$"


def _design_doc() -> dict:
    """A bilinear design with N = 1 (alpha + N + 1 = 4 poles, 5 coefficients in a)."""
    return od.Laguerre(alpha=2, N=1, T=1e-2).to_iir(1e-3, order=1).to_dict()


def _custom_doc(**entries) -> dict:
    """The smallest document: a stable one-pole section, no design, no zpk."""
    d = {"type": "iir", "format_version": 1, "sos": [[1.0, 0.0, 0.0, 1.0, -0.5, 0.0]],
         "b": [1.0, 0.0], "a": [1.0, -0.5], "ts": 1e-3, "order": 0, "delay": 0.0}
    d.update(entries)
    return d


def _load(d: dict) -> IIRFilter:
    return IIRFilter.from_dict(d)


# ---------------------------------------------------------------------- from_dict: messages

_BAD_ENTRIES = [
    ("order", "x", "iir: order='x' must be an integer in [0, 64]"),
    ("ts", "x", "iir: ts='x' must be a finite number"),
    ("delay", "x", "iir: delay='x' must be a finite number"),
    ("prewarp", "x", "iir: prewarp='x' must be a finite number"),
    ("gain", "x", "iir: gain='x' must be a finite number"),
    ("method", "magic", "iir: method='magic' must be one of ('bilinear', 'euler', "
                        "'backward_diff', 'zoh', 'foh', 'custom')"),
    ("form", "magic", "iir: form='magic' must be one of ('sos', 'direct')"),
    ("delay_steps", -1, "iir: delay_steps=-1 must be an integer in [0, 129]"),
    ("b", "x", "iir: b='x' must be a list of numbers"),
    ("a", "x", "iir: a='x' must be a list of numbers"),
    ("sos", "x", "iir: sos='x' must be a non-empty list of rows"),
    ("zeros", "x", "iir: zeros='x' must be a non-empty list of rows"),
    ("poles", "x", "iir: poles='x' must be a non-empty list of rows"),
    ("sos", [[1.0, 0.0, 0.0, 1.0, -0.5]], "iir: sos[0] has 5 entries; it must have 6"),
    ("sos", [[1.0, 0.0, 0.0, 1.0, -0.5, 0.0]] * 65,
     "iir: sos has 65 rows; at most 64 are allowed"),
    ("b", [0.0] * 130, "iir: b has 130 entries; it must have 1 to 129"),
    ("a", [1.0] + [0.0] * 129, "iir: a has 130 entries; it must have 1 to 129"),
    ("zeros", [[0.0, 0.0, 0.0]], "iir: zeros[0] has 3 entries; it must have 2"),
    ("poles", [[0.5]], "iir: poles[0] has 1 entries; it must have 2"),
]


@pytest.mark.parametrize("key, value, message", _BAD_ENTRIES)
def test_every_malformed_entry_is_refused_with_the_documented_message(key, value, message):
    """Each entry of a document without a design, malformed, gives the message of
    ``orthodiff._format``'s readers naming "iir", the key and the rule; the limits are those
    of the docstring (``LIMITS["sections"]`` = 64 rows, ``2 * 64 + 1`` coefficients, ``order``
    up to 64, ``delay_steps`` in ``[0, 129]``)."""
    with pytest.raises(ValueError, match=full(message)):
        _load(_custom_doc(**{key: value}))


def test_zeros_and_poles_may_have_as_many_entries_as_the_sections_and_the_order_allow():
    """``2 * 64 + 1 + order`` pairs are accepted (order 2: 131), one more is refused."""
    ok = [[0.5, 0.0]] * 131
    f = _load(_custom_doc(order=2, zeros=ok))
    assert f.zeros.shape == (131,) and f.zeros.dtype == np.complex128
    assert f.poles is None
    message = "iir: zeros has 132 rows; at most 131 are allowed"
    with pytest.raises(ValueError, match=full(message)):
        _load(_custom_doc(order=2, zeros=ok + [[0.5, 0.0]]))


def test_the_longest_direct_form_and_a_single_coefficient_load():
    """``b`` and ``a`` of 129 coefficients (``2 * 64 + 1``) load, and so do one-entry ``b``
    and ``a`` (a pure gain); ``delay_steps`` = 0 and 129 are in range."""
    f = _load(_custom_doc(b=[1.0] + [0.0] * 128, a=[1.0] + [0.0] * 127 + [0.25],
                          form="direct", delay_steps=129))
    assert f.b.size == 129 and f.a.size == 129 and f.delay_steps == 129
    g = _load(_custom_doc(b=[2.0], a=[1.0], delay_steps=0))
    assert g.b.tolist() == [2.0] and g.a.tolist() == [1.0] and g.delay_steps == 0


def test_the_documented_defaults_of_a_document_without_the_optional_entries():
    """Absent ``method``, ``form``, ``prewarp``, ``gain``, ``delay_steps``, ``zeros``,
    ``poles`` and ``differentiator`` mean "custom", "sos", None, None, 0, None, None, None
    (and no design check), as :meth:`IIRFilter` defaults them."""
    d = _custom_doc()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        f = _load(d)
    assert (f.method, f.form, f.prewarp, f.gain, f.delay_steps) == ("custom", "sos", None,
                                                                     None, 0)
    assert f.zeros is None and f.poles is None and f.differentiator is None
    assert type(f.delay_steps) is int
    # explicit nulls are the same
    g = _load(_custom_doc(prewarp=None, gain=None, zeros=None, poles=None, differentiator=None))
    assert (g.prewarp, g.gain, g.zeros, g.poles, g.differentiator) == (None,) * 5
    # an explicit "custom" and a discretisation method without a design load as given
    for method in ("custom", "bilinear", "zoh"):
        assert _load(_custom_doc(method=method)).method == method
    assert _load(_custom_doc(form="direct")).form == "direct"


def test_a_design_without_its_method_is_refused_with_the_full_message():
    d = _design_doc()
    del d["method"]
    message = ('iir: a document with a differentiator needs its "method" (the realisation is '
               'checked against the design; "custom" for data that do not come from it)')
    with pytest.raises(ValueError, match=full(message)):
        _load(d)


def test_custom_coefficients_with_a_design_load_bit_for_bit():
    """``"method": "custom"`` skips the check against the design: altered coefficients are
    kept as stored."""
    d = _design_doc()
    d["method"] = "custom"
    d["sos"][0][0] *= 2
    d["b"][1] += 1e-3
    d["gain"] = 3.0
    f = _load(d)
    assert f.sos[0, 0] == d["sos"][0][0] and f.b[1] == d["b"][1] and f.gain == 3.0
    assert f.differentiator is not None and f.method == "custom"


@pytest.mark.parametrize("design", [
    od.Jacobi(alpha=1, beta=1, N=0, T=1e-2),       # has an integer alpha, not a Laguerre
    od.Hermite(N=0, T=1e-2, mu=1),                # has no alpha at all
    od.Laguerre(alpha=1.5, N=1, T=1e-2),          # a Laguerre design with alpha not integer
])
def test_a_design_without_an_iir_realisation_is_refused_with_the_full_message(design):
    d = _design_doc()
    d["differentiator"] = design.to_dict()
    message = (f"iir: the stored design {design!r} has no IIR realisation (a Laguerre design "
               f"with integer alpha >= 0); {HINT}")
    with pytest.raises(ValueError, match=full(message)):
        _load(d)


def test_a_design_with_alpha_zero_is_realisable_and_checked():
    """alpha = 0 is an integer >= 0: the document of its IIR smoother (order 0; a derivative
    needs alpha > n - 1) loads, and a changed coefficient is refused."""
    f = od.Laguerre(alpha=0, N=1, T=1e-2).to_iir(1e-3, order=0)
    d = f.to_dict()
    g = _load(d)
    assert np.array_equal(g.sos, f.sos) and g.method == "bilinear"
    d["a"][1] *= 1.01
    with pytest.raises(ValueError, match=re.escape("iir: the stored a=")):
        _load(d)


def test_another_number_of_poles_than_the_design_is_refused_with_the_full_message():
    d = _design_doc()  # alpha = 2, N = 1: 4 poles
    d["differentiator"]["params"]["alpha"] = 4.0   # 6 poles, with N = 1
    del d["differentiator"]["realised"]
    message = ("iir: the stored design has 6 poles (alpha + N + 1), the stored a has 4; "
               + HINT)
    with pytest.raises(ValueError, match=full(message)):
        _load(d)


@pytest.mark.parametrize("key", ["sos", "b", "a", "delay", "gain", "zeros", "poles"])
def test_each_realised_entry_is_checked_against_the_design(key):
    """A stored entry 1 % off what the design realises: ValueError naming the key, with the
    hint, the relative difference and the 1e-6 limit."""
    d = _design_doc()
    if key in ("delay", "gain"):
        d[key] *= 1.01
    elif key in ("zeros", "poles"):
        d[key][0][0] = d[key][0][0] * 1.01 + 0.01
    elif key == "sos":
        d[key][0][0] *= 1.01
    else:
        d[key][1] *= 1.01
    pattern = (f"^iir: the stored {key}=.* is not what the stored design realises "
               rf"\(.*, relative difference .* > 1e-06\); {re.escape(HINT)}$")
    with pytest.raises(ValueError, match=pattern):
        _load(d)


def test_the_stored_delay_steps_is_compared_in_samples():
    """``delay_steps`` off by one sample: relative difference 1 (in units of one step)."""
    d = _design_doc()
    assert d["delay_steps"] == 0
    d["delay_steps"] = 1
    message = ("iir: the stored delay_steps=1 is not what the stored design realises (0, "
               f"relative difference 1 > 1e-06); {HINT}")
    with pytest.raises(ValueError, match=full(message)):
        _load(d)


def test_a_design_document_without_gain_zeros_and_poles_loads():
    """gain, zeros and poles are optional in a checked document too (nothing to compare)."""
    d = _design_doc()
    for key in ("gain", "zeros", "poles"):
        del d[key]
    f = _load(d)
    assert f.gain is None and f.zeros is None and f.poles is None
    assert np.array_equal(f.sos, np.array(_design_doc()["sos"]))


# ---------------------------------------------------------------------- from_dict: stability


def _pair(r, phi):
    """Monic second-order denominator with poles r exp(+-i phi)."""
    return [1.0, -2 * r * math.cos(phi), r * r]


def _roots_radius(a_rows) -> float:
    return max(float(np.max(np.abs(np.roots(a)))) if len(np.trim_zeros(a[1:], "b")) else 0.0
               for a in a_rows)


def _magnitude(r: float) -> str:
    return f"of magnitude {r:.6g} "


@pytest.mark.parametrize("a_rows", [
    [[1.0, 0.0, 1.0]],                  # poles +-i, exactly on the circle
    [[1.0, -1.0, 0.0]],                 # an integrator: pole 1
    [[1.0, 1.25, 0.0]],                 # pole -1.25
    [[1.0, -1.7, 0.3]],                 # poles 1.5 and 0.2
    [[1.0, 0.5, -0.5]],                 # poles 0.5 and -1
    [_pair(0.9, 0.3), _pair(1.2, 2.0)],  # the second section unstable
    [_pair(1.1, 0.0)[:2] + [0.0], _pair(0.5, 1.0)],
])
def test_an_unstable_sos_document_warns_with_the_largest_pole_magnitude(a_rows):
    """No stored poles, form "sos": the magnitude is that of the sections' roots
    (numpy.roots); a pole on the circle counts as unstable ("on or outside")."""
    sos = [[1.0, 0.0, 0.0, *row] for row in a_rows]
    r = _roots_radius(a_rows)
    assert r >= 1.0
    d = _custom_doc(sos=sos, b=[1.0], a=[1.0])
    with pytest.warns(UnstableIIRWarning) as caught:
        _load(d)
    text = str(caught[0].message)
    shown = float(re.search(r"of magnitude (\S+) ", text).group(1))
    assert shown == pytest.approx(r, rel=1e-5)
    assert text == UNSTABLE.format(size=_magnitude(shown))


@given(st.lists(st.tuples(st.floats(0.05, 0.97), st.floats(0.0, math.pi),
                          st.booleans()), min_size=1, max_size=4),
       st.integers(-1, 3), st.floats(1.03, 1.6))
def test_sos_documents_warn_exactly_when_a_section_has_a_pole_outside(pairs, bad, r_bad):
    """Stable sections (pole magnitudes below 1) load silently; one section replaced by an
    unstable one (|p| = r_bad) warns with r_bad."""
    rows = [_pair(r, phi) if cplx else [1.0, -r, 0.0] for r, phi, cplx in pairs]
    d = _custom_doc(sos=[[1.0, 0.0, 0.0, *row] for row in rows], b=[1.0], a=[1.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _load(d)
    if 0 <= bad < len(rows):
        rows[bad] = [1.0, r_bad, 0.0] if bad % 2 else _pair(r_bad, 0.7)
        d = _custom_doc(sos=[[1.0, 0.0, 0.0, *row] for row in rows], b=[1.0], a=[1.0])
        with pytest.warns(UnstableIIRWarning) as caught:
            _load(d)
        shown = float(re.search(r"of magnitude (\S+) ", str(caught[0].message)).group(1))
        assert shown == pytest.approx(r_bad, rel=1e-5)


@given(st.lists(st.tuples(st.floats(0.05, 0.95), st.floats(0.0, math.pi), st.booleans()),
                min_size=1, max_size=4),
       st.one_of(st.none(), st.floats(1.05, 1.6), st.floats(-1.6, -1.05)))
def test_direct_documents_warn_exactly_when_a_root_of_a_is_outside(poles, outside):
    """Form "direct", no stored poles (the Schur-Cohn test of the code): a = prod of the
    factors of poles inside the circle loads silently; with one real pole outside (or a
    conjugate pair) it warns, without a magnitude (none is computed)."""
    roots = []
    for r, phi, cplx in poles:
        roots += [r * np.exp(1j * phi), r * np.exp(-1j * phi)] if cplx else [r]
    if outside is not None:
        roots.append(outside)
    a = np.real(np.poly(roots))
    assert (np.max(np.abs(np.roots(a))) >= 1.0) == (outside is not None)
    d = _custom_doc(form="direct", b=[1.0], a=[float(v) for v in a])
    if outside is None:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            _load(d)
    else:
        with pytest.warns(UnstableIIRWarning, match=full(UNSTABLE.format(size=""))):
            _load(d)


@pytest.mark.parametrize("a, unstable", [
    ([1.0, -0.5], False), ([1.0, -1.0], True), ([1.0, 0.0, 1.0], True),
    ([1.0, -1.7, 0.3], True),            # poles 1.5, 0.2: last coefficient 0.3 < 1
    ([1.0, -2.5, 2.0, -0.5], True),      # (z - 1)^2 (z - 0.5): a double pole at 1
    ([1.0, -1.2, 0.8, -0.3], False),
])
def test_direct_documents_with_known_roots(a, unstable):
    assert (np.max(np.abs(np.roots(a))) >= 1 - 1e-12) == unstable
    d = _custom_doc(form="direct", b=[1.0], a=a)
    if unstable:
        with pytest.warns(UnstableIIRWarning, match=full(UNSTABLE.format(size=""))):
            _load(d)
    else:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            _load(d)


def test_stored_poles_give_the_magnitude_for_the_direct_form_too():
    """With stored poles the message states their largest magnitude, in either form."""
    a = [1.0, -1.7, 0.3]                        # poles 1.5 and 0.2
    poles = [[1.5, 0.0], [0.2, 0.0]]
    for form in ("sos", "direct"):
        d = _custom_doc(form=form, sos=[[1.0, 0.0, 0.0, *a]], b=[1.0], a=a, poles=poles)
        with pytest.warns(UnstableIIRWarning, match=full(UNSTABLE.format(size=_magnitude(1.5)))):
            _load(d)


def test_a_pole_exactly_on_the_circle_and_a_stable_filter():
    """|p| = 1 exactly warns ("on or outside"); |p| = 0.999 does not."""
    with pytest.warns(UnstableIIRWarning, match=full(UNSTABLE.format(size=_magnitude(1.0)))):
        _load(_custom_doc(sos=[[1.0, 0.0, 0.0, 1.0, -1.0, 0.0]]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _load(_custom_doc(sos=[[1.0, 0.0, 0.0, 1.0, -0.999, 0.0]]))


# ---------------------------------------------------------------------- to_dict


def test_a_custom_filter_without_zpk_and_design_writes_nulls_and_reads_back():
    """``zeros``, ``poles``, ``gain`` and ``differentiator`` absent from the filter are
    written as null (to_dict's docstring) and read back as None."""
    f = IIRFilter(sos=[[1.0, 0.0, 0.0, 1.0, -0.5, 0.0]], b=[1.0, 0.0], a=[1.0, -0.5],
                  ts=1e-3, order=0, delay=0.0)
    d = f.to_dict()
    assert d["zeros"] is None and d["poles"] is None and d["gain"] is None
    assert d["differentiator"] is None and d["prewarp"] is None
    g = IIRFilter.from_dict(d)
    assert np.array_equal(g.sos, f.sos) and g.zeros is None and g.gain is None


# ---------------------------------------------------------------------- the constructor

_ONE = {"sos": [[1.0, 0.0, 0.0, 1.0, -0.5, 0.0]], "b": [1.0, 0.0], "a": [1.0, -0.5],
        "ts": 1e-3, "order": 0, "delay": 0.0}


@pytest.mark.parametrize("changes, message", [
    ({"sos": [[1.0, 0.0, 0.0, 1.0, -0.5]]}, "sos must have shape (n_sections, 6), got (1, 5)"),
    ({"sos": [1.0, 0.0, 0.0, 1.0, -0.5, 0.0]}, "sos must have shape (n_sections, 6), got (6,)"),
    ({"sos": np.zeros((0, 6))}, "sos must have shape (n_sections, 6), got (0, 6)"),
    ({"sos": [[1.0, math.nan, 0.0, 1.0, -0.5, 0.0]]},
     "sos must be finite with a0 = 1 in every section"),
    ({"sos": [[1.0, 0.0, 0.0, 2.0, -0.5, 0.0]]},
     "sos must be finite with a0 = 1 in every section"),
    ({"b": []}, "the direct form needs non-empty b and a with a[0] = 1"),
    ({"a": []}, "the direct form needs non-empty b and a with a[0] = 1"),
    ({"a": [2.0, -0.5]}, "the direct form needs non-empty b and a with a[0] = 1"),
    ({"b": [1.0, math.inf]}, "b and a must be finite"),
    ({"a": [1.0, math.nan]}, "b and a must be finite"),
    ({"form": "lattice"}, "form='lattice' must be one of ('sos', 'direct')"),
    ({"ts": -1.0}, "ts=-1.0 must be > 0"),
])
def test_the_constructor_refuses_bad_data_with_the_full_message(changes, message):
    with pytest.raises(ValueError, match=full(message)):
        IIRFilter(**{**_ONE, **changes})


def test_integer_coefficients_are_accepted_and_stored_as_float64():
    """sos, b and a given as Python ints (real numbers) are converted, not refused."""
    f = IIRFilter(sos=[[2, 0, 0, 1, 0, 0]], b=[2, 0], a=[1, 0], ts=1e-3, order=0, delay=0)
    assert f.sos.dtype == f.b.dtype == f.a.dtype == np.float64
    assert f.sos.tolist() == [[2.0, 0.0, 0.0, 1.0, 0.0, 0.0]] and f.a.tolist() == [1.0, 0.0]
    assert np.array_equal(f.apply(np.arange(4.0)), 2 * np.arange(4.0))


def test_one_coefficient_b_and_a_are_a_valid_direct_form():
    f = IIRFilter(**{**_ONE, "b": [2.0], "a": [1.0]})
    assert f.b.tolist() == [2.0] and f.a.tolist() == [1.0]


def test_the_scalar_fields_are_python_numbers_whatever_was_passed():
    """``ts`` and ``delay`` are stored as float, ``order`` and ``delay_steps`` as int (the
    dataclass annotations), so the repr shows plain numbers, not numpy scalars."""
    f = IIRFilter(**{**_ONE, "ts": np.float64(1e-3), "order": np.int64(1),
                     "delay": np.int64(1), "delay_steps": np.int64(2)})
    assert type(f.ts) is float and type(f.order) is int
    assert type(f.delay) is float and type(f.delay_steps) is int
    assert (f.ts, f.order, f.delay, f.delay_steps) == (1e-3, 1, 1.0, 2)
    assert repr(f) == ("IIRFilter(order=1, ts=0.001, poles=1, sections=1, delay=1.0 (1000 "
                       "samples), method='custom', form='sos')")


def test_zeros_and_poles_are_complex_copies_that_leave_the_callers_arrays_alone():
    """Real zeros and poles are stored as complex numbers (as from_dict and the designs give
    them); the caller's complex array is copied, not frozen or shared."""
    f = IIRFilter(**_ONE, zeros=[0.5, -1.0], poles=[0.5])
    assert f.zeros.dtype == np.complex128 and f.poles.dtype == np.complex128
    mine = np.array([0.5 + 0j, -1.0 + 0j])
    g = IIRFilter(**_ONE, zeros=mine, poles=np.array([0.5 + 0j]))
    assert mine.flags.writeable
    mine[0] = 7.0
    assert g.zeros[0] == 0.5


@pytest.mark.parametrize("call", ["with_form", "cost"])
def test_a_bad_form_is_named_in_the_message(call):
    f = IIRFilter(**_ONE)
    with pytest.raises(ValueError, match=full("form='lattice' must be one of ('sos', "
                                              "'direct')")):
        getattr(f, call)("lattice")


def test_with_form_direct_runs_the_direct_form():
    """with_form("direct") runs (b, a) as scipy.signal.lfilter does, and back."""
    f = od.Laguerre(alpha=2, N=1, T=1e-2).to_iir(1e-3, order=1)
    g = f.with_form("direct")
    assert g.form == "direct" and g.with_form("sos").form == "sos"
    y = np.sin(np.arange(200) * 0.05)
    assert np.array_equal(g.apply(y), signal.lfilter(f.b, f.a, y))
    assert np.array_equal(f.apply(y), signal.sosfilt(f.sos, y))


# ---------------------------------------------------------------------- cost

# Literal sections, counted by hand: (non-zero among b0 b1 b2 a1 a2, states)
_SECTIONS = [
    ([2.0, 0.0, -2.0, 1.0, -1.5, 0.5625], 4, 2),   # second order
    ([1.0, 1.0, 0.0, 1.0, -0.75, 0.0], 3, 1),      # first order, zero and pole
    ([3.0, 0.0, 0.0, 1.0, 0.0, 0.0], 1, 0),        # a pure gain: no memory
    ([1.0, 0.0, 1.0, 1.0, -0.5, 0.0], 3, 2),       # b2 != 0 with one pole: two states
    ([1.0, 0.5, 0.0, 1.0, 0.0, 0.0], 2, 1),        # first-order FIR
    ([1.0, 0.0, 0.0, 1.0, -0.5, 0.0], 2, 1),       # first-order all-pole
]


def test_the_sos_cost_counts_the_non_zero_coefficients_and_the_states():
    """Cost of the cascade of the literal sections above: multiplications = non-zero
    coefficients (15), additions one fewer per section (9), coefficients 15, no past inputs,
    7 states; the states are also those that scipy.signal.sosfilt leaves non-zero."""
    sos = np.array([row for row, _, _ in _SECTIONS])
    f = IIRFilter(sos=sos, b=[1.0], a=[1.0], ts=1e-3, order=0, delay=0.0)
    assert f.cost() == Cost(multiplications=15, additions=9, coefficients=15, past_inputs=0,
                            past_outputs=7)
    x = np.random.default_rng(1).standard_normal(20)
    _, zf = signal.sosfilt(sos, x, zi=np.zeros((len(_SECTIONS), 2)))
    assert int(np.count_nonzero(zf)) == 7
    for row, m, states in _SECTIONS:   # section by section
        g = IIRFilter(sos=[row], b=[1.0], a=[1.0], ts=1e-3, order=0, delay=0.0)
        assert g.cost("sos") == Cost(multiplications=m, additions=m - 1, coefficients=m,
                                     past_inputs=0, past_outputs=states)


@pytest.mark.parametrize("b, a, expected", [
    ([0.0], [1.0, -0.5], Cost(1, 0, 1, 0, 1)),            # no input term at all
    ([0.0], [1.0], Cost(0, 0, 0, 0, 0)),                  # the zero filter
    ([0.0, 0.0, 2.0], [1.0], Cost(1, 0, 1, 2, 0)),        # a delay by two samples
    ([1.0, 0.0, -1.0], [1.0, -1.5, 0.5625], Cost(4, 3, 4, 2, 2)),
])
def test_the_direct_cost_of_degenerate_filters(b, a, expected):
    """Direct form I: one multiplication per non-zero b_i and a_i (i >= 1), one addition
    fewer (none for no product), past inputs = degree of b, past outputs = degree of a."""
    f = IIRFilter(sos=[[1.0, 0.0, 0.0, 1.0, 0.0, 0.0]], b=b, a=a, ts=1e-3, order=0,
                  delay=0.0, form="direct")
    assert f.cost() == expected


# ---------------------------------------------------------------------- streams

_BIG = {"sos": [[1e300, 0.0, 0.0, 1.0, -0.5, 0.0]], "b": [1e300, 0.0], "a": [1.0, -0.5],
        "ts": 1e-3, "order": 0, "delay": 0.0}


def _overflow(what: str) -> str:
    """The documented overflow message for samples up to 1e10 through the gain 1e300 / (1 -
    0.5) = 2e300 (the l1 norm of 1e300 * 0.5^k), limit 1.797e308 / 2e300 = 8.99e7."""
    return (f"{what} has samples up to 1e+10 in magnitude and the filter outputs overflow "
            "float64: the filter amplifies by up to 2e+300 (the l1 norm of its impulse "
            f"response), so |{what}| below 8.99e+07 keeps every output finite; rescale {what} "
            "(e.g. change its units)")


def test_the_stream_defaults_are_zero_initial_state_and_raise():
    """IIRStream(f) starts from rest (initial="zero") and refuses NaN (nan_policy="raise")."""
    f = od.Laguerre(alpha=2, N=1, T=1e-2).to_iir(1e-3, order=1)
    y = 1.0 + np.sin(np.arange(60) * 0.1)
    s = IIRStream(f)
    out = np.array([s.step(v) for v in y])
    assert np.allclose(out, signal.sosfilt(f.sos, y), rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="sample 60 of the stream is nan"):
        s.step(math.nan)


@pytest.mark.parametrize("kw, message", [
    ({"initial": "rest"}, "initial='rest' must be one of ('zero', 'steady')"),
    ({"nan_policy": "omit"}, "nan_policy='omit' must be one of ('raise', 'propagate')"),
])
def test_bad_stream_options_are_named(kw, message):
    f = IIRFilter(**_ONE)
    with pytest.raises(ValueError, match=full(message)):
        IIRStream(f, **kw)


def test_an_overflowing_step_raises_the_overflow_error_and_keeps_the_state():
    f = IIRFilter(**_BIG)
    s = f.stream()
    assert s.step(1.0) == 1e300
    before = s.state.copy()
    with pytest.raises(ValueError, match=full(_overflow("x"))):
        s.step(1e10)
    assert np.array_equal(s.state, before) and s.samples_seen == 1
    # the refused sample was not consumed: the next output is that of [1, 0.5]
    assert s.step(0.5) == pytest.approx(float(signal.lfilter([1e300], [1, -0.5],
                                                             [1.0, 0.5])[-1]), rel=1e-15)


def test_an_overflowing_steady_step_leaves_the_stream_waiting_for_its_first_sample():
    f = IIRFilter(**_BIG)
    s = f.stream(initial="steady")
    # the steady state 1e10 * zi overflows first: the documented error alone, no numpy
    # RuntimeWarning (fixed in IIRStream._set_state, see docs/mutation/iir_docs.md)
    with pytest.raises(ValueError, match=full(_overflow("x"))), warnings.catch_warnings():
        warnings.simplefilter("error")
        s.step(1e10)
    with pytest.raises(ValueError, match=full(_overflow("chunk"))), warnings.catch_warnings():
        warnings.simplefilter("error")
        s.process([1e10, 1.0])
    assert np.array_equal(s.state, np.zeros((1, 2)))
    y = np.array([0.25, 0.5, 1.0])
    assert np.allclose([s.step(v) for v in y], f.apply(y, initial="steady"), rtol=1e-14,
                       atol=0)


@pytest.mark.parametrize("initial", ["zero", "steady"])
def test_an_overflowing_chunk_raises_and_leaves_the_stream_as_it_was(initial):
    f = IIRFilter(**_BIG)
    s = f.stream(initial=initial)
    with pytest.raises(ValueError, match=full(_overflow("chunk"))):
        s.process([1.0, 1e10])
    assert np.array_equal(s.state, np.zeros((1, 2))) and s.samples_seen == 0
    y = np.array([0.25, 0.5, 1.0])
    assert np.allclose(s.process(y), f.apply(y, initial=initial), rtol=1e-14, atol=0)


def test_samples_seen_counts_every_sample_of_every_chunk():
    f = od.Laguerre(alpha=2, N=1, T=1e-2).to_iir(1e-3, order=1)
    s = f.stream(nan_policy="propagate")
    s.process(np.ones(5))
    s.process(np.ones(3))
    assert s.samples_seen == 8
    out = s.process([1.0, 2.0, math.nan, 3.0])
    assert s.samples_seen == 12
    assert np.all(np.isfinite(out[:2])) and np.all(np.isnan(out[2:]))
    assert np.all(np.isnan(s.process([1.0, 2.0]))) and s.samples_seen == 14
    s.reset()
    assert s.samples_seen == 0 and np.isfinite(s.step(1.0))


@pytest.mark.parametrize("b, a", [
    ([1.0, 0.5, 0.25], [1.0]),                  # FIR: a shorter than b
    ([0.5], [1.0, -0.5, 0.25]),                 # all-pole: b shorter than a
    ([0.5, -0.5], [1.0, -0.9, 0.2, -0.01]),
])
def test_a_direct_stream_with_unequal_b_and_a_is_lfilter(b, a):
    """The direct form pads the shorter of b and a with zeros: steps and chunks reproduce
    scipy.signal.lfilter from rest and from the steady state (lfilter_zi)."""
    f = IIRFilter(sos=[[1.0, 0.0, 0.0, 1.0, 0.0, 0.0]], b=b, a=a, ts=1e-3, order=0,
                  delay=0.0, form="direct")
    y = 1.0 + np.cos(np.arange(40) * 0.3)
    ref = signal.lfilter(b, a, y)
    s = f.stream()
    assert np.allclose([s.step(v) for v in y], ref, rtol=0, atol=1e-13)
    s = f.stream(initial="steady")
    steady = signal.lfilter(b, a, y, zi=signal.lfilter_zi(b, a) * y[0])[0]
    got = np.concatenate([[s.step(y[0])], s.process(y[1:20]), [s.step(v) for v in y[20:]]])
    assert np.allclose(got, steady, rtol=0, atol=1e-13)


# ---------------------------------------------------------------------- hold warnings


@pytest.mark.parametrize("method, order, warns", [
    ("zoh", 1, False), ("zoh", 2, True), ("foh", 2, False), ("foh", 3, True),
])
def test_the_hold_warning_names_the_method_the_order_and_the_limit(method, order, warns):
    """zoh is exact on polynomials up to degree 1, foh up to degree 2 (module docstring)."""
    d = od.Laguerre(alpha=3, N=0, T=1e-2)
    if not warns:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            d.to_iir(1e-4, order=order, method=method)
        return
    limit = {"zoh": 1, "foh": 2}[method]
    message = (f"method={method!r} with order={order} > {limit} is not exact on polynomials "
               f"of degree {order} (the hold does not reproduce them): the order-{order} "
               "estimate leaks at low frequencies. Use method='bilinear'")
    with pytest.warns(InexactHoldWarning, match=full(message)):
        d.to_iir(1e-4, order=order, method=method)


# ---------------------------------------------------------------------- C export


def test_the_direct_form_c_comments_name_lfilter():
    f = od.Laguerre(alpha=2, N=1, T=1e-2).to_iir(1e-3, order=1).with_form("direct")
    src = f.to_c("dlag")
    assert (" * One transposed direct-form-II section of order 4 (the direct form;\n"
            " * the arithmetic of scipy.signal.lfilter).") in src["dlag.h"]
    assert "/* state for a unit constant input (scipy.signal.lfilter_zi) */" in src["dlag.c"]
    sos = f.with_form("sos").to_c("dlag")
    assert (" * Cascade of 2 transposed direct-form-II section(s) of order 2\n"
            " * (the arithmetic of scipy.signal.sosfilt).") in sos["dlag.h"]
    assert "/* state for a unit constant input (scipy.signal.sosfilt_zi) */" in sos["dlag.c"]


def _run_c(tmp_path, f, name, y, steady):
    src = f.to_c(name)
    for fn, text in src.items():
        (tmp_path / fn).write_text(text)
    init = f"{name}_init_steady(&s, y[0]);" if steady else f"{name}_init(&s);"
    values = ", ".join(repr(float(v)) for v in y)
    (tmp_path / "main.c").write_text(
        f'#include <stdio.h>\n#include "{name}.h"\n'
        f"static const double y[{len(y)}] = {{{values}}};\n"
        f"int main(void) {{ {name}_state s; int k;\n  {init}\n"
        f"  for (k = 0; k < {len(y)}; ++k) printf(\"%.17g\\n\", {name}_step(&s, y[k]));\n"
        "  return 0; }\n")
    exe = tmp_path / "run"
    subprocess.run([needs.gcc(), "-std=c99", "-Wall", "-Werror", "-pedantic", "-o", str(exe),
                    str(tmp_path / "main.c"), str(tmp_path / f"{name}.c")],
                   check=True, capture_output=True, text=True)
    out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    return np.array([float(v) for v in out.split()])


@pytest.mark.needs_gcc
@pytest.mark.parametrize("b, a", [([1.0, 0.5, 0.25], [1.0]), ([0.5], [1.0, -0.5, 0.25])])
def test_the_c_direct_form_with_unequal_b_and_a_is_lfilter(tmp_path, b, a):
    """The generated C of a direct form whose b and a differ in length, compiled with gcc,
    reproduces scipy.signal.lfilter from rest and from the steady state."""
    f = IIRFilter(sos=[[1.0, 0.0, 0.0, 1.0, 0.0, 0.0]], b=b, a=a, ts=1e-3, order=0,
                  delay=0.0, form="direct")
    y = 1.0 + np.cos(np.arange(30) * 0.3)
    assert np.allclose(_run_c(tmp_path, f, "uneq", y, False), signal.lfilter(b, a, y),
                       rtol=0, atol=1e-13)
    steady = signal.lfilter(b, a, y, zi=signal.lfilter_zi(b, a) * y[0])[0]
    assert np.allclose(_run_c(tmp_path, f, "uneq", y, True), steady, rtol=0, atol=1e-13)


@pytest.mark.needs_gcc
def test_the_c_sections_are_sosfilt(tmp_path):
    f = od.Laguerre(alpha=2, N=1, T=1e-2).to_iir(1e-3, order=1)
    y = 1.0 + np.sin(np.arange(50) * 0.05)
    assert np.allclose(_run_c(tmp_path, f, "lag", y, False), signal.sosfilt(f.sos, y),
                       rtol=0, atol=1e-12)
    zi = signal.sosfilt_zi(f.sos) * y[0]
    assert np.allclose(_run_c(tmp_path, f, "lag", y, True), signal.sosfilt(f.sos, y, zi=zi)[0],
                       rtol=0, atol=1e-12)


# ---------------------------------------------------------------------- design and input checks


def test_a_non_integer_alpha_is_refused_with_the_full_message():
    d = od.Laguerre(alpha=1.5, N=1, T=1e-2)
    message = ("alpha=1.5 must be a non-negative integer for an IIR or state-variable "
               "realisation: the transfer function (3.17) of a Laguerre differentiator is "
               "rational only for integer alpha (round alpha, e.g. "
               "d.with_params(alpha=round(d.alpha)))")
    with pytest.raises(ValueError, match=full(message)):
        d.to_iir(1e-3, order=1)


@pytest.mark.parametrize("kw, message", [
    ({"method": "zoh", "prewarp": 10.0},
     "prewarp=10.0 is only meaningful with method='bilinear' (got method='zoh')"),
    ({"prewarp": -1.0}, "prewarp=-1.0 must be > 0"),
    ({"prewarp": math.pi / 1e-3},       # exactly the Nyquist frequency: not below it
     f"prewarp={math.pi / 1e-3!r} rad/s must be below the Nyquist frequency pi/ts="
     f"{math.pi / 1e-3!r} rad/s"),
    ({"method": "magic"},
     "method='magic' must be one of ('bilinear', 'euler', 'backward_diff', 'zoh', 'foh')"),
])
def test_bad_methods_and_prewarps_are_refused_with_the_full_message(kw, message):
    with pytest.raises(ValueError, match=full(message)):
        od.Laguerre(alpha=2, N=1, T=1e-2).to_iir(1e-3, order=1, **kw)


def test_a_prewarped_design_keeps_its_prewarp():
    f = od.Laguerre(alpha=2, N=1, T=1e-2).to_iir(1e-3, order=1, prewarp=100.0)
    assert f.prewarp == 100.0 and f.method == "bilinear"


def test_apply_names_a_bad_nan_policy_and_poisons_each_lane_on_its_own():
    """nan_policy="propagate" along the last axis of a 2-D input: each row is NaN from its
    own first non-finite sample on, the other rows are the plain scipy.signal.sosfilt."""
    f = od.Laguerre(alpha=2, N=1, T=1e-2).to_iir(1e-3, order=1)
    with pytest.raises(ValueError, match=full("nan_policy='omit' must be one of ('raise', "
                                              "'propagate')")):
        f.apply(np.ones(5), nan_policy="omit")
    y = np.vstack([np.sin(np.arange(30) * 0.1), np.cos(np.arange(30) * 0.1)])
    y[1, 10] = math.nan
    out = f.apply(y, nan_policy="propagate")
    assert np.array_equal(out[0], signal.sosfilt(f.sos, y[0]))
    assert np.array_equal(out[1, :10], signal.sosfilt(f.sos, y[1, :10]))
    assert np.all(np.isnan(out[1, 10:]))
    out_t = f.apply(y.T.copy(), axis=0, nan_policy="propagate")   # the same along axis 0
    assert np.array_equal(out_t.T, out, equal_nan=True)


# ---------------------------------------------------------------------- apply_chunk


def _chunked(f, y, cuts, **options):
    outs, state = [], None
    for lo, hi in zip([0, *cuts], [*cuts, y.shape[-1]]):
        out, state = f.apply_chunk(y[..., lo:hi], state, **options)
        outs.append(out)
    return np.concatenate(outs, axis=-1)


def test_chunks_from_the_steady_state_are_sosfilt_from_the_steady_state():
    """initial="steady" over chunks: the state of the first chunk is sosfilt_zi times each
    lane's first sample (scipy.signal.sosfilt as the reference), in both forms."""
    f = od.Laguerre(alpha=2, N=1, T=1e-2).to_iir(1e-3, order=1)
    y = np.vstack([2.0 + np.sin(np.arange(60) * 0.1), -1.0 + np.cos(np.arange(60) * 0.07)])
    ref = np.vstack([signal.sosfilt(f.sos, row, zi=signal.sosfilt_zi(f.sos) * row[0])[0]
                     for row in y])
    assert np.allclose(_chunked(f, y, [1, 17, 40], initial="steady"), ref, rtol=0,
                       atol=1e-12)
    g = f.with_form("direct")
    ref = np.vstack([signal.lfilter(f.b, f.a, row, zi=signal.lfilter_zi(f.b, f.a) * row[0])[0]
                     for row in y])
    assert np.allclose(_chunked(g, y, [5, 33], initial="steady"), ref, rtol=0, atol=1e-9)


@pytest.mark.parametrize("where", [(1, 3), (1, 25), (0, 0)])
def test_chunks_propagate_nan_per_lane_from_its_first_non_finite_sample(where):
    """nan_policy="propagate" over chunks: a lane is NaN from its first non-finite sample on
    (in the chunk it falls in and every later one), the other lanes are plain sosfilt."""
    f = od.Laguerre(alpha=2, N=1, T=1e-2).to_iir(1e-3, order=1)
    y = np.vstack([np.sin(np.arange(50) * 0.1), np.cos(np.arange(50) * 0.1)])
    y[where] = math.nan
    lane, k = where
    out = _chunked(f, y, [10, 30], nan_policy="propagate")
    assert np.all(np.isnan(out[lane, k:]))
    if k:
        assert np.array_equal(out[lane, :k], signal.sosfilt(f.sos, y[lane, :k]))
    other = 1 - lane
    assert np.allclose(out[other], signal.sosfilt(f.sos, y[other]), rtol=0, atol=1e-12)


def test_a_bad_initial_and_an_overflowing_chunk_are_refused_with_the_full_message():
    f = IIRFilter(**_BIG)
    with pytest.raises(ValueError, match=full("initial='rest' must be one of ('zero', "
                                              "'steady')")):
        f.apply_chunk(np.array([1.0, 2.0]), initial="rest")
    with pytest.raises(ValueError, match=full(_overflow("y"))):
        f.apply_chunk(np.array([1.0, 1e10]))


def test_the_hold_warning_points_at_the_callers_line():
    """The InexactHoldWarning is attributed to the line that called ``to_iir``.  Cannot run
    under mutmut (its trampoline adds a frame): deselect it there
    (``CALLER_ATTRIBUTION_TESTS`` in tools/mutation.py).  Kills ``_check_hold`` 1 and 18."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        od.Laguerre(alpha=3, N=0, T=1e-2).to_iir(1e-4, order=2, method="zoh")
    assert [w.category for w in caught] == [InexactHoldWarning]
    assert caught[0].filename == __file__
