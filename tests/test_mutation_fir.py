"""Tests for the 17 mutation holes left open in ``discrete/fir.py`` (issue 15).

The mutants are listed in docs/mutation.md (section ``discrete/fir.py``, "Holes left open")
and classified in docs/mutation/fir_holes.md; each test below names the mutants it was
checked to kill by applying the change to the source by hand.  The facts asserted come from
the definitions, not from the library's output: the closed form of the Jacobi kernel
``g(t) = 30 t^2 (T - t)^2 / T^5`` (alpha = beta = 2, N = 0), the unique two-tap filter exact
for straight lines (the backward difference ``[1, -1] / ts``), the documented defaults and
rules of :meth:`FIRFilter.from_dict`, and the documented messages, written out in full.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import orthodiff as od
from orthodiff._validation import WindowTooLongError
from orthodiff.discrete.fir import FIRFilter, FIRStream, design_fir

HINT = ('set "method": "custom" to load taps that do not come from the design, or '
        "discretise the design again")


def _one_sample_jacobi(ts):
    """Jacobi(2, 2, N=0, T=ts): a window of exactly one sample, cutoff 3.91/ts above the
    Nyquist frequency pi/ts (so only a design with ``cells`` given realises it)."""
    d = od.Jacobi(alpha=2, beta=2, N=0, T=ts)
    assert d.cutoff > math.pi / ts
    return d


# ------------------------------------------------------------------ design_fir


def test_too_long_given_window_names_the_design_in_full():
    """A given ``cells`` above MAX_TAPS (2**20) is refused before any tap is computed, with
    the design's repr, T, ts, the span and the rule (kills ``design_fir`` 56: the design left
    out of the message, ``None`` shown instead)."""
    d = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2)
    message = (f"the FIR window of {d!r} (T=0.01 s) at ts=0.001 s spans 2000 s = 2e+06 "
               "samples, more than MAX_TAPS=1048576: shorten the window (a smaller T, i.e. "
               "a higher cutoff) or sample more slowly (decimate to a larger ts)")
    with pytest.raises(WindowTooLongError, match="^" + re.escape(message) + "$"):
        design_fir(d, 1e-3, order=1, cells=2_000_000)


@pytest.mark.parametrize("ts", [1e-3, 0.25])
def test_one_tap_raw_and_moment_designs_above_nyquist_are_realised_as_asked(ts):
    """``normalize="moment"`` and ``None`` ask for no polynomial exactness (degree 0), so a
    one-tap window with ``cells`` given is realised even above Nyquist, as for the other
    rules with enough taps: the raw mid-point tap is ``ts g(ts/2) = 30 / 16`` of the closed
    form; the moment-scaled smoother tap is 1 (its zeroth moment).  Kills ``design_fir`` 81,
    83 (degree taken as the degree of exactness, 1 here) and 88 (degree 1): both refuse the
    window as too short for a design above Nyquist."""
    d = _one_sample_jacobi(ts)
    g_mid = 30 * (ts / 2) ** 2 * (ts - ts / 2) ** 2 / ts**5          # g(ts/2)
    raw = design_fir(d, ts, order=0, method="midpoint", normalize=None, cells=1)
    np.testing.assert_allclose(raw.taps, [ts * g_mid], rtol=1e-12)
    assert ts * g_mid == pytest.approx(30 / 16, rel=1e-14)
    scaled = design_fir(d, ts, order=0, method="midpoint", normalize="moment", cells=1)
    np.testing.assert_allclose(scaled.taps, [1.0], rtol=1e-12)
    assert (raw.normalize, scaled.normalize) == (None, "moment")


# ------------------------------------------------------------------ FIRFilter.from_dict


def test_document_without_method_or_design_loads_as_custom_taps():
    """``method`` may be left out of a document without a design: it is then ``"custom"``,
    the default of :class:`FIRFilter` (kills ``from_dict`` 67: None, 79: "XXcustomXX", 80:
    "CUSTOM"); the filter is the stored one and writes the same document back with the
    method filled in."""
    doc = {"type": "fir", "format_version": 1, "taps": [1000.0, -1000.0], "ts": 1e-3,
           "order": 1, "delay": 5e-4, "normalize": None, "differentiator": None}
    f = FIRFilter.from_dict(doc)
    assert f.method == "custom" == FIRFilter(taps=[1.0], ts=1.0, order=0, delay=0.0).method
    assert f.to_dict() == {**doc, "method": "custom"}
    np.testing.assert_allclose(f.apply(3e-3 * np.arange(4.0)), [np.nan, 3.0, 3.0, 3.0],
                               rtol=1e-12)


@pytest.mark.parametrize("method", ["trapezoidal", "foh"])
def test_two_tap_edge_rule_documents_load_as_the_backward_difference(method):
    """Trapezoidal and FOH windows have one tap more than cells: a document of two taps is
    one cell of the stored design and loads; with ``normalize="poly"`` and order 1 its taps
    are the only two-tap filter exact for straight lines, ``[1, -1] / ts`` (kills
    ``from_dict`` 151 ``cells <= 1`` and 152 ``cells < 2``: refused).  One tap is no such
    window: refused with the full message (kills 153, the message replaced by None)."""
    ts = 1e-2
    d = _one_sample_jacobi(ts)
    doc = design_fir(d, ts, order=1, method=method, cells=1).to_dict()
    assert len(doc["taps"]) == 2 and doc["method"] == method
    f = FIRFilter.from_dict(doc)
    np.testing.assert_allclose(f.taps, [1 / ts, -1 / ts], rtol=1e-12)
    assert f.method == method and f.differentiator is not None
    one = {**doc, "taps": [100.0]}
    message = f"fir: 1 tap(s) cannot be a {method} window; {HINT}"
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        FIRFilter.from_dict(one)


@pytest.mark.parametrize("tol", [1e-12, 1e-300])
def test_laguerre_documents_of_any_tol_load_bit_for_bit(tol):
    """A Laguerre window is as long as its truncation tolerance asks; a document made with a
    smaller tol than the default 1e-4 (more cells) and one made at the smallest tol (the
    bound itself, 1e-300) both load, taps bit for bit, because the check bounds the window by
    that of the smallest tol and the redesign uses the stored number of cells (kills
    ``from_dict`` 170: bound at the default tol; 173: ``cells >= most``, the bound itself
    refused; 212, 218: redesign without ``cells``, i.e. at the default tol, a different
    window)."""
    ts = 1e-3
    d = od.Laguerre(alpha=2, N=1, T=4 * ts)
    f = d.discretize(ts, order=1, tol=tol)
    assert f.window > d.discretize(ts, order=1).window     # longer than at the default tol
    g = FIRFilter.from_dict(f.to_dict())
    np.testing.assert_array_equal(g.taps, f.taps)
    assert (g.delay, g.method, g.normalize) == (f.delay, f.method, f.normalize)
    # one cell more than the bound is refused, naming the bound
    most = d.fir_window(ts, 1, 1e-300)[1]
    assert tol != 1e-300 or f.window == most
    longer = {**f.to_dict(), "taps": [0.0] * (most + 1)}
    message = (f"fir: the stored design's window has at most {most} cells of ts={ts!r} s "
               f"(any tol), the stored taps make {most + 1}; {HINT}")
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        FIRFilter.from_dict(longer)


def test_a_stored_design_that_cannot_be_realised_says_why_in_full():
    """A document whose order the stored design does not admit (Jacobi alpha = beta = 2 is
    valid up to order 2: alpha, beta > n - 1) is refused with the design's rule and the hint
    (kills ``from_dict`` 219: the message replaced by None)."""
    d = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2)
    doc = d.discretize(1e-3, order=1).to_dict()
    doc["order"] = 3
    message = ("fir: the stored design cannot be realised: alpha=2.0, beta=2.0: a Jacobi "
               "differentiator of order n=3 needs alpha > n-1=2 and beta > n-1=2; " + HINT)
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        FIRFilter.from_dict(doc)


# ------------------------------------------------------------------ FIRStream


def test_stream_argument_errors_name_the_argument_first():
    """The messages start with the argument's name (kills ``FIRStream.__init__`` 9 and
    ``reset`` 22: ``XXnan_policyXX``, ``XXhistoryXX``)."""
    f = FIRFilter(taps=[1000.0, -1000.0], ts=1e-3, order=1, delay=5e-4)
    with pytest.raises(ValueError, match="^" + re.escape(
            "nan_policy='skip' must be one of ('raise', 'propagate')") + "$"):
        FIRStream(f, nan_policy="skip")
    s = FIRStream(f)
    with pytest.raises(TypeError, match="^" + re.escape(
            "history='1.0' is text; a sample must be a real number (int, float or a numpy "
            "integer/floating scalar; not bool, str, bytes, None or complex): ")):
        s.reset("1.0")
    with pytest.raises(ValueError, match="^" + re.escape(
            "history must be a rectangular array of numbers (")):
        s.reset([[1.0, 2.0], [3.0]])
