"""Guards against absurd or dangerous designs (issue 10, items 1, 5, 6, 18)."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import orthodiff as od
from orthodiff.discrete.fir import design_fir
from orthodiff.discrete.iir import design_iir
from orthodiff.discrete.recursive import design_recursive

# ----------------------------------------------------------------- item 5: order must be explicit
JAC = od.Jacobi(alpha=3, beta=3, N=1, T=2e-3)
LAG = od.Laguerre(alpha=3, N=1, T=1e-3)
TS = 1e-4

OMITTED = {
    "discretize": (lambda: JAC.discretize(TS), lambda: JAC.discretize(TS, order=0)),
    "fir_window": (lambda: JAC.fir_window(TS), lambda: JAC.fir_window(TS, order=0)),
    "to_iir": (lambda: LAG.to_iir(TS), lambda: LAG.to_iir(TS, order=0)),
    "to_recursive": (lambda: JAC.to_recursive(TS), lambda: JAC.to_recursive(TS, order=0)),
    "design_fir": (lambda: design_fir(JAC, TS), lambda: design_fir(JAC, TS, order=0)),
    "design_iir": (lambda: design_iir(LAG, TS), lambda: design_iir(LAG, TS, order=0)),
    "design_recursive": (lambda: design_recursive(JAC, TS),
                         lambda: design_recursive(JAC, TS, order=0)),
}


def _same(a, b) -> bool:
    if isinstance(a, tuple):
        return a[1] == b[1] and a[0] == b[0]
    return a.to_dict() == b.to_dict()


@pytest.mark.parametrize("name", sorted(OMITTED))
def test_omitting_order_is_deprecated_and_keeps_the_smoother(name):
    omitted, explicit = OMITTED[name]
    with pytest.warns(DeprecationWarning, match=r"pass order= explicitly: order=0 is the "
                      r"smoother, order=1 the first derivative") as rec:
        got = omitted()
    assert len([w for w in rec if w.category is DeprecationWarning]) == 1
    assert rec[0].filename == __file__  # attributed to the caller's line, not the library
    assert str(rec[0].message).startswith(f"{name}():")
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        want = explicit()
    assert _same(got, want)


# ----------------------------------------------------------------- item 1: huge windows
def _run(code: str, limit_mb: int = 1500):
    """Run ``code`` in a fresh interpreter with bounded memory (a crash is a return code)."""
    import os
    import subprocess
    import sys

    import orthodiff

    # the child imports the same orthodiff as this process (a worktree's src/, or mutmut's
    # mutants/src/), not whatever the interpreter's site-packages would give it
    env = dict(os.environ)
    src = os.path.dirname(os.path.dirname(os.path.abspath(orthodiff.__file__)))
    env["PYTHONPATH"] = os.pathsep.join(p for p in (src, env.get("PYTHONPATH")) if p)
    prelude = (
        "import resource\n"
        f"resource.setrlimit(resource.RLIMIT_AS, ({limit_mb} << 20, {limit_mb} << 20))\n"
        "import warnings\nwarnings.simplefilter('ignore')\n"
        "import numpy as np, orthodiff as od\n"
    )
    return subprocess.run([sys.executable, "-c", prelude + code], capture_output=True,
                          text=True, timeout=120, env=env)


HUGE = {
    "discretize": "od.Jacobi(alpha=3, beta=3, N=1, T=6.0).discretize(1e-6, order=1)",
    "differentiate": "od.differentiate(np.sin(np.arange(2000) * 2e-4), 2e-4, cutoff=1e-3)",
    "to_recursive": "od.Jacobi(alpha=5, beta=5, N=0, T=1e3).to_recursive(1e-4, order=1, "
                    "lsb=1e-3)",
    "laguerre": "od.Laguerre(alpha=3, N=1, T=1.0).discretize(1e-7, order=1)",
    "hermite": "od.Hermite(N=1, T=1.0, mu=30.0).discretize(1e-6, order=1)",
}


def test_huge_windows_are_a_value_error_naming_T_ts_and_the_window():
    """Each reproduction of issue 10 item 1, in one fresh interpreter under a 1.5 GB address
    space limit: a ValueError, not a segfault or a MemoryError."""
    code = "".join(f"try:\n    {c}\n    print({n!r}, 'OK')\nexcept ValueError as e:\n"
                   f"    print({n!r}, 'VE', e)\n" for n, c in HUGE.items())
    r = _run(code)
    assert r.returncode == 0, (r.returncode, r.stderr[-2000:])
    out = dict(line.split(" ", 1) for line in r.stdout.splitlines())
    assert sorted(out) == sorted(HUGE), r.stdout
    for name, msg in out.items():
        assert msg.startswith("VE "), (name, msg)
        assert "T=" in msg and "ts=" in msg and "window" in msg, msg
        if name == "differentiate":
            assert "y has 2000 samples" in msg and "fewer than the filter window" in msg
        elif name == "to_recursive":
            assert "has 10000000 samples, more than MAX_RECURSIVE_TAPS=65536" in msg, msg
        else:
            assert "MAX_TAPS=1048576" in msg, msg


def test_window_limit_is_checked_before_any_allocation(monkeypatch):
    from orthodiff import _validation
    from orthodiff.families.jacobi import Jacobi

    calls = []
    monkeypatch.setattr(Jacobi, "kernel_derivative",
                        lambda self, t, n=0: calls.append(len(t)) or 0 * t)
    with pytest.raises(_validation.WindowTooLongError, match=r"T=6\.0 s\) at ts=1e-06 s "
                       r"spans 6 s = 6e\+06 samples, more than MAX_TAPS=1048576") as exc:
        od.Jacobi(alpha=3, beta=3, N=1, T=6.0).discretize(1e-6, order=1)
    assert calls == [] and exc.value.cells == 6e6
    with pytest.raises(ValueError, match="MAX_TAPS"):
        design_fir(JAC, 1e-6, order=1, cells=_validation.MAX_TAPS + 1)


def test_recursive_window_limit_is_checked_before_the_design(monkeypatch):
    from orthodiff.discrete import recursive

    monkeypatch.setattr(recursive, "MAX_RECURSIVE_TAPS", 100)
    with pytest.raises(ValueError, match=r"has 101 samples, more than MAX_RECURSIVE_TAPS=100"):
        od.Jacobi(alpha=3, beta=3, N=1, T=101e-3).to_recursive(1e-3, order=1)
    assert od.Jacobi(alpha=3, beta=3, N=1, T=100e-3).to_recursive(1e-3, order=1).window == 100


def test_differentiate_checks_the_window_against_the_signal_first():
    y = np.zeros(50)
    with pytest.raises(ValueError, match=r"y has 50 samples along axis=-1, fewer than the "
                       r"filter window of 51 samples \(T=0\.05 s at ts=0\.001 s\)"):
        od.differentiate(y, 1e-3, T=5e-2, method="trapezoidal")
    assert od.differentiate(np.arange(51.0), 1e-3, T=5e-2)[-1] == pytest.approx(1e3)
    # along another axis of a 2-D signal
    with pytest.raises(ValueError, match=r"y has 3 samples along axis=0"):
        od.differentiate(np.zeros((3, 100)), 1e-3, T=5e-3, axis=0)


@settings(max_examples=25, deadline=None)
@given(alpha=st.integers(0, 6), beta=st.integers(0, 6), N=st.integers(0, 3),
       order=st.integers(0, 2), L=st.integers(8, 80),
       method=st.sampled_from(["midpoint", "trapezoidal", "zoh", "foh"]),
       normalize=st.sampled_from(["poly", "doe"]))
def test_qr_tap_correction_equals_the_least_squares_one(alpha, beta, N, order, L, method,
                                                        normalize):
    """The least-norm correction through the QR of the tall Legendre matrix equals numpy's
    lstsq on the wide system (the former algorithm) to rounding."""
    from numpy.polynomial import legendre as npleg

    from orthodiff.discrete.fir import correct_taps, raw_taps

    assume(alpha > order - 1 and beta > order - 1)
    ts = 1e-3
    d = od.Jacobi(alpha=alpha, beta=beta, N=N, T=L * ts)
    taps, delay = raw_taps(d, ts, order, method, L)
    assume(np.all(np.isfinite(taps)))
    degree = order if normalize == "poly" else d.degree_of_exactness(order)
    assume(taps.size >= degree + 1)
    got = correct_taps(taps, ts, order, delay, degree)
    c = 1.0 / (taps.size * ts)
    A = npleg.legvander(c * (delay - np.arange(taps.size) * ts), degree).T
    b = np.array([c**order * npleg.legval(0.0, npleg.legder(np.eye(degree + 1)[j], order))
                  if order <= j else 0.0 for j in range(degree + 1)])
    want = taps + np.linalg.lstsq(A, b - A @ taps, rcond=None)[0]
    scale = np.max(np.abs(want))
    assert np.max(np.abs(got - want)) <= 1e-11 * scale
    assert np.allclose(A @ got, b, rtol=0, atol=1e-9 * np.max(np.abs(A)) * np.sum(np.abs(got)))


def test_long_window_is_exact_on_polynomials_without_lstsq():
    """A 2e5-tap window designs in bounded memory and stays exact (constant and ramp)."""
    f = od.Jacobi(alpha=3, beta=3, N=1, T=0.2).discretize(1e-6, order=1)
    assert f.window == 200_000
    m = f.moments(1)
    assert abs(m[0]) < 1e-9 and m[1] == pytest.approx(1.0, abs=1e-9)


# ----------------------------------------------------------------- item 18: arrays for scipy
X = np.sin(np.arange(600) * 0.05) + 0.1 * np.cos(np.arange(600) * 0.7)


def test_fir_taps_work_in_scipy_signal_and_cannot_change_the_filter():
    from scipy import signal

    f = od.Jacobi(alpha=3, beta=3, N=1, T=2e-3).discretize(1e-4, order=1)
    L = f.window
    assert np.allclose(signal.lfilter(f.taps, 1.0, X)[L - 1:], f.apply(X)[L - 1:], rtol=1e-12,
                       atol=1e-9)
    assert np.allclose(signal.convolve(X, f.taps, mode="valid"), f.apply(X)[L - 1:])
    w, h = signal.freqz(f.taps, worN=8)
    assert np.allclose(h, f.frequency_response(w / f.ts))
    taps = f.taps
    taps[:] = 0.0
    assert np.any(f.taps != 0.0) and f.taps is not f.taps


def test_iir_sos_b_a_zeros_poles_work_in_scipy_signal():
    from scipy import signal

    f = od.Laguerre(alpha=5, N=0, T=2.8e-3).to_iir(1e-4, order=1)
    want = f.apply(X)
    assert np.allclose(signal.sosfilt(f.sos, X), want, rtol=1e-10, atol=1e-8)  # was read-only
    assert np.allclose(signal.sosfilt(f.sos, X, zi=signal.sosfilt_zi(f.sos) * 0)[0], want,
                       rtol=1e-10, atol=1e-8)
    assert signal.sosfiltfilt(f.sos, X).shape == X.shape
    # the direct form of a 6-pole filter loses digits to rounding (why the sections exist)
    assert np.allclose(signal.lfilter(f.b, f.a, X), want, rtol=0, atol=1e-4 * abs(want).max())
    _, h = signal.sosfreqz(f.sos, worN=[0.1, 0.5])
    assert np.allclose(h, f.frequency_response(np.array([0.1, 0.5]) / f.ts))
    # zeros and poles are in x = z^-1; as z-plane roots they are the reciprocals
    sos = signal.zpk2sos(1 / f.zeros[f.zeros != 0], 1 / f.poles, 1.0)
    assert sos.shape[1] == 6 and np.all(np.isfinite(sos))
    s = f.sos
    s[:] = 0.0
    assert np.any(f.sos != 0.0)


def test_svf_matrices_work_in_scipy_signal():
    from scipy import signal

    s = od.Laguerre(alpha=3, N=1, T=1e-2).state_variable_filter(1e-3, order=2)
    _, out, _ = signal.dlsim((s.A, s.B[:, None], s.C, s.D[:, None], s.ts), X)
    assert np.allclose(out.T, s.apply(X), rtol=1e-9, atol=1e-9)
    Ac, Bc, Cc, Dc = s.continuous
    Ad, Bd, *_ = signal.cont2discrete((Ac, Bc.reshape(-1, 1), Cc, Dc.reshape(len(Cc), -1)),
                                      s.ts, method="bilinear")
    assert Ad.shape == s.A.shape
    A = s.A
    A[:] = 0.0
    assert np.any(s.A != 0.0)


def test_recursive_realisation_arrays_work_in_scipy_signal():
    from scipy import signal

    r = od.Jacobi(alpha=3, beta=3, N=1, T=3.4e-3).to_recursive(2e-4, order=1)
    q = r.quantized_fir()
    L = q.window
    counts = np.round(X * 1000).astype(np.int64)
    want = r.apply(counts)[L - 1:]
    assert np.allclose(signal.lfilter(q.taps, 1.0, counts)[L - 1:], want, rtol=1e-9, atol=1e-6)
    assert np.allclose(np.convolve(counts, r.integer_taps, "valid") * r.scale, want,
                       rtol=1e-9, atol=1e-6)


def test_stored_arrays_stay_read_only():
    from orthodiff.discrete.base import stored

    f = od.Laguerre(alpha=5, N=0, T=2.8e-3).to_iir(1e-4, order=1)
    g = od.Jacobi(alpha=3, beta=3, N=1, T=2e-3).discretize(1e-4, order=1)
    s = od.Laguerre(alpha=3, N=1, T=1e-2).state_variable_filter(1e-3, order=2)
    arrays = [stored(f, k) for k in ("sos", "b", "a", "zeros", "poles")]
    arrays += [stored(g, "taps")] + [stored(s, k) for k in "ABCD"] + list(stored(s, "continuous"))
    assert all(not a.flags.writeable for a in arrays)
    with pytest.raises(AttributeError):
        g.taps = np.zeros(3)  # frozen


# ----------------------------------------------------------------- item 6: above Nyquist
@pytest.mark.parametrize("make", [
    lambda: od.Jacobi.from_cutoff(5000.0, alpha=3, beta=3, N=1, ts=1e-3),
    lambda: od.Laguerre.from_cutoff(5000.0, alpha=3, N=1, ts=1e-3),
    lambda: od.Hermite.from_cutoff(5000.0, N=1, mu=1e-2, ts=1e-3),
    lambda: od.design("laguerre", cutoff=5000.0, ts=1e-3),
    lambda: od.differentiate(np.arange(100.0), 1e-3, cutoff=5000.0),
    lambda: od.differentiate(np.arange(100.0), 1e-3, cutoff=5000.0, family="hermite"),
])
def test_a_cutoff_above_nyquist_says_so(make):
    from orthodiff._validation import CutoffAboveNyquistError

    with pytest.raises(CutoffAboveNyquistError, match=r"^cutoff 5000 rad/s is above pi/ts = "
                       r"3141\.59 rad/s, the Nyquist frequency of ts=0\.001 s"):
        make()


def test_cutoff_hz_above_nyquist_names_both_units():
    with pytest.raises(ValueError, match=r"cutoff_hz=600 Hz \(3769\.91 rad/s\) is above pi/ts "
                       r"= 3141\.59 rad/s"):
        od.differentiate(np.arange(100.0), 1e-3, cutoff_hz=600)
    # just below Nyquist is a (short) filter, not this error
    assert od.design("jacobi", cutoff_hz=400, ts=1e-3).T > 0


def test_a_window_too_short_beyond_nyquist_says_why():
    with pytest.raises(ValueError, match=r"the design's cutoff 7613\.51 rad/s \(Jacobi\(.*T=0\.001"
                       r".*\) is above pi/ts = 3141\.59 rad/s"):
        od.Jacobi(alpha=3, beta=3, N=1, T=1e-3).discretize(1e-3, order=1)
    # below Nyquist, a window too short keeps its own message
    with pytest.raises(ValueError, match="cannot be exact for polynomials of degree 2"):
        d = od.Jacobi(alpha=3, beta=3, N=0, T=2e-3)
        assert d.cutoff < np.pi / 1e-3
        d.discretize(1e-3, order=2)


def test_cli_hints_at_the_units_of_the_time_column(tmp_path, capsys):
    from orthodiff.cli import main

    t = np.arange(400) * 0.2  # a time column written in milliseconds
    p = tmp_path / "ms.csv"
    np.savetxt(p, np.c_[t, np.sin(t / 50)], delimiter=",", header="t,x", comments="")
    code = main(["differentiate", str(p), "--cutoff", "2000", "-o", str(tmp_path / "o.csv")])
    err = capsys.readouterr().err
    assert code != 0
    assert "cutoff 2000 rad/s is above pi/ts = 15.708 rad/s" in err
    assert "(is the time column in seconds?)" in err
    assert not (tmp_path / "o.csv").exists()
    code = main(["design", "--ts", "1e-3", "--cutoff", "20000"])
    err = capsys.readouterr().err
    assert code != 0 and "(is --ts in seconds?)" in err


# ----------------------------------------------------------------- item 5: absurd designs
def _design_warnings(make):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        make()
    return [w for w in caught if issubclass(w.category, od.DesignWarning)]


REFUSED = {  # the cases whose cutoff is above pi/ts: no filter on the grid
    "alpha=200 on 19 taps": lambda: od.Jacobi(alpha=200, beta=3, N=1, T=19 * 2e-4).discretize(
        2e-4, order=1),
    "N=50 on 19 taps": lambda: od.Jacobi(alpha=3, beta=3, N=50, T=19 * 2e-4).discretize(
        2e-4, order=1),
    "Laguerre T=1e-12, 1 tap": lambda: od.Laguerre(alpha=3, N=1, T=1e-12).discretize(
        2e-4, order=0),
    "to_recursive": lambda: od.Jacobi(alpha=30, beta=3, N=1, T=5 * 2e-4).to_recursive(
        2e-4, order=1),
    "differentiate": lambda: od.differentiate(np.zeros(100), 2e-4, T=1e-12,
                                              family="laguerre"),
}


@pytest.mark.parametrize("name", sorted(REFUSED))
def test_designs_beyond_the_grid_are_refused(name):
    from orthodiff._validation import CutoffAboveNyquistError

    with pytest.raises(CutoffAboveNyquistError, match=r"the design's cutoff .* rad/s \(.*\) is "
                       r"above pi/ts = .* rad/s.*lower the cutoff \(a longer window T\) or "
                       r"sample faster"):
        REFUSED[name]()


def test_under_sampled_kernel_warns_with_the_measured_error():
    ws = _design_warnings(lambda: od.Jacobi(alpha=30, beta=3, N=1, T=19 * 2e-4).discretize(
        2e-4, order=1))
    assert len(ws) == 1
    msg = str(ws[0].message)
    assert ws[0].filename == __file__
    assert "the 19-tap FIR realisation of Jacobi(alpha=30.0" in msg
    assert "differs from the continuous design by 23% of its peak response" in msg
    assert "Use a longer window" in msg
    # the measured fact behind it: the realised response is 23 % off at the cutoff
    from orthodiff.discrete.analysis import error_spectrum

    f = design_fir(od.Jacobi(alpha=30, beta=3, N=1, T=19 * 2e-4), 2e-4, order=1, check=False)
    wc = f.differentiator.cutoff
    hd, hc = error_spectrum(f, [wc])
    assert abs(hd[0] - hc[0]) / abs(hc[0]) > 0.2


def test_ill_conditioned_tap_correction_warns():
    ws = _design_warnings(lambda: od.Jacobi(alpha=50, beta=50, N=1, T=100 * 2e-4).discretize(
        2e-4, order=50))
    assert len(ws) == 1
    msg = str(ws[0].message)
    assert "the tap correction is ill-conditioned, its 51 moment conditions" in msg
    assert "lower the derivative order (order=50)" in msg


def test_the_tuner_path_with_known_cells_is_not_checked():
    d = od.Jacobi(alpha=30, beta=3, N=1, T=19 * 2e-4)
    assert _design_warnings(lambda: design_fir(d, 2e-4, order=1, cells=19)) == []
    assert len(_design_warnings(lambda: design_fir(d, 2e-4, order=1, cells=19,
                                                   check=True))) == 1


@settings(max_examples=100, deadline=None)
@given(family=st.sampled_from(["jacobi", "laguerre", "hermite"]), order=st.integers(0, 2),
       N=st.integers(0, 2), a=st.floats(0, 6), b=st.floats(0, 6), size=st.floats(0, 1),
       method=st.sampled_from(["midpoint", "trapezoidal", "zoh", "foh"]),
       normalize=st.sampled_from(["poly", "doe", "moment", None]))
def test_sensible_designs_do_not_warn(family, order, N, a, b, size, method, normalize):
    """Kernels with bounded derivatives (alpha, beta >= order + 1) resolved by the grid
    (Jacobi: 30..200 taps; Laguerre and Hermite: T of 3..20 samples) realise their design
    within a few per cent: no DesignWarning.  Jacobi's worst case is a corner (alpha = order
    + 1, beta = order + 7, N = 2, trapezoidal): 7.2 % at 30 taps in a scan of the corners of
    this domain (1728 designs), but 14 % at 20 taps, where the warning is right (the error
    falls as 1/taps^2: 12 %, 7.8 %, 5.6 % at 20, 25, 30 taps for alpha = 2, beta = 8, N = 2,
    order 1; found by hypothesis).
    The "moment" normalisation fixes the order-th moment only, so the lower moments leak
    (see the next two tests): it is checked where they vanish by symmetry (order 0, or a
    symmetric Jacobi kernel of order 1, whose derivative kernel is odd), else "poly"."""
    if normalize == "moment" and not (order == 0 or (order == 1 and family == "jacobi"
                                                      and a == b)):
        normalize = "poly"
    ts = 1e-3
    if family == "jacobi":
        d = od.Jacobi(alpha=order + 1 + a, beta=order + 1 + b, N=N, T=round(30 + 170 * size) * ts)
    elif family == "laguerre":
        d = od.Laguerre(alpha=order + 1 + a, N=N, T=(3 + 17 * size) * ts)
    else:
        T = (3 + 17 * size) * ts
        d = od.Hermite(N=N, T=T, mu=od.Hermite.default_mu(T, N, order))
    assert _design_warnings(lambda: d.discretize(ts, order=order, method=method,
                                                 normalize=normalize)) == []


def test_moment_normalisation_of_an_asymmetric_first_derivative_warns_the_offset_leaks():
    # found by hypothesis: Jacobi(5, 2, N=1) on 21 trapezoidal taps. "moment" scales the taps
    # to the first moment only; the asymmetric kernel's zeroth moment is not 0 (1.6 % of the
    # peak response leaks as an offset) and the response is 11 % of the peak off in
    # [0, cutoff] ("poly": 2 %, no warning).
    d = od.Jacobi(alpha=5.0, beta=2.0, N=1, T=20e-3)
    ts = 1e-3
    got = _design_warnings(lambda: d.discretize(ts, order=1, method="trapezoidal",
                                                normalize="moment"))
    assert len(got) == 1 and "under-sampled" in str(got[0].message)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        f = d.discretize(ts, order=1, method="trapezoidal", normalize="moment")
    w = np.linspace(0, d.cutoff, 200)
    peak = np.max(np.abs(d.frequency_response(w, n=1)))
    assert abs(np.sum(f.taps)) > 0.01 * peak  # the leaked offset: H(0) = sum(taps), not 0
    assert _design_warnings(lambda: d.discretize(ts, order=1, method="trapezoidal",
                                                 normalize="poly")) == []


def test_moment_normalisation_of_a_second_derivative_warns_because_the_offset_leaks():
    # found by hypothesis: Jacobi(4, 3) on 21 trapezoidal taps. "moment" scales the taps to the
    # second moment only; their zeroth and first moments are not 0 (offset and ramp leak into
    # y''), and the amplitude is 19 % of the peak off in [0, cutoff] ("poly": 0.08 %).
    d = od.Jacobi(alpha=4.0, beta=3.0, N=0, T=20e-3)
    ts = 1e-3
    got = _design_warnings(lambda: d.discretize(ts, order=2, method="trapezoidal",
                                                normalize="moment"))
    assert len(got) == 1 and "under-sampled" in str(got[0].message)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        f = d.discretize(ts, order=2, method="trapezoidal", normalize="moment")
    w = np.linspace(0, d.cutoff, 200)
    peak = np.max(np.abs(d.frequency_response(w, n=2)))
    assert abs(np.sum(f.taps)) > 0.01 * peak  # the leaked offset: H(0) = sum(taps), not 0
    amp_err = np.max(np.abs(np.abs(f.frequency_response(w)) - np.abs(d.frequency_response(w, n=2))))
    assert amp_err > 0.1 * peak
    assert _design_warnings(lambda: d.discretize(ts, order=2, method="trapezoidal",
                                                 normalize="poly")) == []


def test_jacobi_cutoff_of_large_alpha_does_not_overflow():
    d = od.Jacobi(alpha=200, beta=3, N=1, T=1.0)
    a0, aT = d.endpoint_coefficients()
    assert a0 == math.inf and math.isfinite(aT)
    assert d.cutoff == pytest.approx(aT ** (1 / 4))
    both = od.Jacobi(alpha=200, beta=200, N=0, T=1.0).cutoff  # q = inf, q^(1/mu) is not
    assert math.isfinite(both) and both > od.Jacobi(alpha=150, beta=150, N=0, T=1.0).cutoff


def test_notch_coefficients_work_in_scipy_signal():
    from scipy import signal

    from orthodiff.detection import NotchFilter

    n = NotchFilter(w0=2 * np.pi * 50, Q=2.0, ts=1e-3)
    y = signal.lfilter(n.b, n.a, X)
    assert np.allclose(y, n.apply(X), rtol=1e-10, atol=1e-12)
    assert signal.filtfilt(n.b, n.a, X).shape == X.shape
    assert np.allclose(signal.sosfilt(signal.tf2sos(n.b, n.a), X), y, atol=1e-10)


def test_cli_identify_with_a_tiny_cutoff_is_an_error_not_a_crash(tmp_path, capsys):
    from orthodiff.cli import main

    t = np.arange(2000) * 2e-4
    p = tmp_path / "s.csv"
    np.savetxt(p, np.c_[t, np.sin(50 * t), np.cos(50 * t)], delimiter=",", header="t,x,u",
               comments="")
    code = main(["identify", str(p), "--model", "d1(x) = x + u", "--cutoff", "0.001"])
    err = capsys.readouterr().err
    assert code != 0
    assert "T=" in err and "ts=0.0002 s" in err and "samples" in err


def test_n_not_small_against_the_window_warns_and_a_longer_window_does_not():
    ws = _design_warnings(lambda: od.Jacobi(alpha=3, beta=3, N=20, T=50e-3).discretize(
        1e-3, order=1))
    assert len(ws) == 1 and "the 50-tap FIR realisation" in str(ws[0].message)
    assert "by 24% of its peak response" in str(ws[0].message)
    # the same kernel on three times the window is resolved
    assert _design_warnings(lambda: od.Jacobi(alpha=3, beta=3, N=20, T=150e-3).discretize(
        1e-3, order=1)) == []


# ----------------------------------------------------------------- item 6: every realisation
# A design whose cutoff is above pi/ts is refused by every realisation with the FIR's error,
# before any work; bilinear (prewarped or not) maps the whole axis below Nyquist, so it would
# build a filter, but one that squeezes the design's pass band: refused the same way.
LAG_FAST = od.Laguerre(alpha=3, N=1, T=1e-5)  # cutoff 1.2e5 rad/s
ABOVE = r"the design's cutoff 122284 rad/s \(Laguerre\(alpha=3\.0, N=1, T=1e-05, " \
        r"theta='min-delay'\)\) is above pi/ts = 3141\.59 rad/s, the Nyquist frequency of " \
        r"ts=0\.001 s: no filter on this sampling grid reaches it; lower the cutoff"
IIR_METHODS = ["bilinear", "euler", "backward_diff", "zoh", "foh"]
REALISATIONS = {
    **{f"to_iir {m}": (lambda m=m: LAG_FAST.to_iir(1e-3, order=1, method=m))
       for m in IIR_METHODS},
    "to_iir prewarped": lambda: LAG_FAST.to_iir(1e-3, order=1, prewarp=1000.0),
    "to_iir prewarped near Nyquist": lambda: LAG_FAST.to_iir(1e-3, order=1, prewarp=3000.0),
    **{f"state_variable_filter {m}": (
        lambda m=m: LAG_FAST.state_variable_filter(1e-3, order=2, method=m))
       for m in IIR_METHODS},
    "state_variable_filter prewarped": lambda: LAG_FAST.state_variable_filter(
        1e-3, order=1, prewarp=1000.0),
    "design_iir": lambda: design_iir(LAG_FAST, 1e-3, order=0),
    "discretize": lambda: LAG_FAST.discretize(1e-3, order=1),
}


@pytest.mark.parametrize("name", sorted(REALISATIONS))
def test_every_laguerre_realisation_refuses_a_cutoff_above_nyquist(name, monkeypatch):
    from orthodiff._validation import CutoffAboveNyquistError
    from orthodiff.discrete import iir, svf

    def work(*args, **kwargs):  # the first step of the IIR / SVF design: never reached
        raise AssertionError("the design was started before the Nyquist check")

    monkeypatch.setattr(iir, "_continuous_zpk", work)
    monkeypatch.setattr(svf, "laguerre_state_space", work)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # refused before any warning about the design
        with pytest.raises(CutoffAboveNyquistError, match=ABOVE):
            REALISATIONS[name]()


@settings(max_examples=30, deadline=None)
@given(alpha=st.integers(1, 6), N=st.integers(0, 3), ratio=st.floats(0.3, 3.0),
       method=st.sampled_from(IIR_METHODS), svf=st.booleans())
def test_iir_and_svf_refuse_exactly_the_designs_above_nyquist(alpha, N, ratio, method, svf):
    """Over shapes and cutoffs around Nyquist (cutoff = ratio * pi/ts): built iff the cutoff
    is at most pi/ts, as the FIR realisation decides."""
    from orthodiff._validation import CutoffAboveNyquistError

    ts = 1e-3
    d = od.Laguerre.from_cutoff(ratio * math.pi / ts, alpha=alpha, N=N)
    assume(abs(d.cutoff * ts / math.pi - 1.0) > 1e-9)
    make = ((lambda: d.state_variable_filter(ts, order=1, method=method)) if svf
            else (lambda: d.to_iir(ts, order=1, method=method)))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # aliasing or unstable designs below Nyquist warn
        if d.cutoff > math.pi / ts:
            with pytest.raises(CutoffAboveNyquistError, match="is above pi/ts"):
                make()
        else:
            assert make().ts == ts


def test_below_nyquist_the_same_designs_are_built_with_or_without_prewarping():
    d = od.Laguerre(alpha=3, N=1, T=3e-3)  # cutoff 407.6 rad/s < pi/ts = 3141.6 rad/s
    f = d.to_iir(1e-3, order=1, prewarp=1000.0)
    s = d.state_variable_filter(1e-3, order=1, prewarp=1000.0)
    assert f.prewarp == s.prewarp == 1000.0 and f.stable
    # the boundary: a cutoff at pi/ts is allowed, 0.1 % above it is not
    from orthodiff._validation import CutoffAboveNyquistError

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # an aliasing design
        at = od.Laguerre.from_cutoff(math.pi / 1e-3 * (1 - 1e-12), alpha=3, N=1)
        assert at.to_iir(1e-3, order=1).ts == 1e-3
        with pytest.raises(CutoffAboveNyquistError):
            od.Laguerre.from_cutoff(math.pi / 1e-3 * 1.001, alpha=3, N=1).to_iir(1e-3, order=1)


def test_recursive_and_jacobi_windows_under_half_a_sample_say_above_nyquist():
    from orthodiff._validation import CutoffAboveNyquistError

    d = od.Jacobi(alpha=3, beta=3, N=1, T=1e-4)  # a tenth of a sample of 1 ms
    for make in (lambda: d.to_recursive(1e-3, order=1), lambda: d.discretize(1e-3, order=1),
                 lambda: d.fir_window(1e-3, order=1)):
        with pytest.raises(CutoffAboveNyquistError, match=r"the design's cutoff 76135\.1 rad/s "
                           r"\(Jacobi\(.*T=0\.0001.*\) is above pi/ts = 3141\.59 rad/s"):
            make()
    # a design whose cutoff is below pi/ts is still built recursively
    assert od.Jacobi(alpha=1, beta=1, N=0, T=10e-3).to_recursive(1e-3, order=1).window == 10


@pytest.mark.parametrize("kind", ["iir", "svf"])
def test_a_stored_iir_or_svf_design_above_the_nyquist_of_its_ts_is_refused(kind):
    import json

    d = od.Laguerre(alpha=3, N=1, T=1e-3)
    f = d.to_iir(1e-4, order=1) if kind == "iir" else d.state_variable_filter(1e-4, order=1)
    doc = f.to_dict()
    doc["ts"] = 0.1  # pi/ts = 31.4 rad/s, far below the design's 1222.8 rad/s
    with pytest.raises(ValueError, match=rf"^{kind}: the stored design cannot be realised: the "
                       r"design's cutoff 1222\.84 rad/s .* is above pi/ts = 31\.4159 rad/s"):
        od.from_json(json.dumps(doc))


@pytest.mark.parametrize("realization", ["iir", "svf"])
def test_cli_realisation_of_a_T_above_nyquist_hints_at_the_units(realization, capsys):
    from orthodiff.cli import main

    code = main(["design", "--family", "laguerre", "--alpha", "3", "--T", "1e-5", "--ts",
                 "1e-3", "--realization", realization])
    out, err = capsys.readouterr()
    assert code == 1 and out == ""
    assert err.startswith("orthodiff: error: the design's cutoff 122284 rad/s")
    assert err.rstrip().endswith("(is --ts in seconds?)")


# ----------------------------------------------------------------- item 1: identify's window
def _signals(n, ts=1e-3):
    t = np.arange(n) * ts
    return {"x": np.sin(3 * t), "u": np.cos(3 * t)}


@pytest.mark.parametrize("T, method, L", [(0.5, "midpoint", 500), (0.2, "trapezoidal", 201),
                                          (1e5, "midpoint", 100_000_000)])
def test_identify_checks_the_window_against_the_signals_before_designing(T, method, L,
                                                                        monkeypatch):
    from orthodiff import estimation as est
    from orthodiff.families.base import Differentiator

    def work(*args, **kwargs):
        raise AssertionError("a filter was designed before the window was checked")

    monkeypatch.setattr(Differentiator, "discretize", work)
    d = od.Jacobi(alpha=3, beta=3, N=0, T=T)
    msg = (rf"^the signals have 200 samples, fewer than the filter window of {L} samples "
           rf"\(T={T!r} s, ts=0\.001 s\) of Jacobi\(alpha=3\.0, .*\): record a longer signal, "
           r"or shorten the window")
    for estimator in ("ls", "gdrem"):
        with pytest.raises(ValueError, match=msg):
            est.identify(_signals(200), "d1(x) = x + u", 1e-3, d, estimator=estimator,
                         method=method)
    with pytest.raises(ValueError, match=msg):
        est.model_regression(_signals(200), "d1(x) = x + u", 1e-3, d, method=method)


def test_identify_names_the_longest_filter_of_a_bank_and_accepts_a_window_that_fits():
    from orthodiff import estimation as est

    fits, long = od.Jacobi(alpha=3, beta=3, N=0, T=0.1), od.Laguerre(alpha=3, N=0, T=0.02)
    with pytest.raises(ValueError, match=r"fewer than the filter window of 334 samples "
                       r"\(T=0\.02 s, ts=0\.001 s\) of the order-1 filter of Laguerre\("):
        est.identify(_signals(300), "d1(x) = x + u", 1e-3, [fits, long])
    # a window of exactly n samples fits: one equation
    r = est.model_regression(_signals(200), "d1(x) = x + u", 1e-3,
                             od.Jacobi(alpha=3, beta=3, N=0, T=0.2))
    assert r.start == 199


def test_cli_identify_with_a_window_longer_than_the_file_says_so(tmp_path, capsys):
    from orthodiff.cli import main

    t = np.arange(2000) * 2e-4
    p = tmp_path / "s.csv"
    np.savetxt(p, np.c_[t, np.sin(50 * t), np.cos(50 * t)], delimiter=",", header="t,x,u",
               comments="")
    for cutoff, L in (("0.001", 299114529), ("30", 9970)):
        code = main(["identify", str(p), "--model", "d1(x) = x + u", "--cutoff", cutoff])
        out, err = capsys.readouterr()
        assert code == 1 and out == ""
        assert err.startswith(f"orthodiff: error: the signals have 2000 samples, fewer than "
                              f"the filter window of {L} samples (T=")
        assert "ts=0.0002 s) of Jacobi(alpha=40.0" in err and "MAX_TAPS" not in err


def test_an_under_resolved_corner_design_warns():
    # the counterexample hypothesis found for the 20-tap domain: 12 % off in [0, cutoff]
    d = od.Jacobi(alpha=2.0, beta=8.0, N=2, T=20e-3)
    ws = _design_warnings(lambda: d.discretize(1e-3, order=1, method="trapezoidal",
                                               normalize="poly"))
    assert len(ws) == 1 and "differs from the continuous design by 12% of its peak" in str(
        ws[0].message)
    assert _design_warnings(lambda: od.Jacobi(alpha=2.0, beta=8.0, N=2, T=30e-3).discretize(
        1e-3, order=1, method="trapezoidal", normalize="poly")) == []
