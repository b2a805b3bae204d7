"""Plots render with the Agg backend (skipped without matplotlib)."""

from __future__ import annotations

import needs
import numpy as np
import pytest

import orthodiff as od
from orthodiff import plotting

matplotlib = needs.module("matplotlib")
matplotlib.use("Agg")
plt = needs.module("matplotlib.pyplot")


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def _render(ax, path):
    ax.figure.savefig(path)
    assert path.stat().st_size > 1000


def test_amplitude_continuous_with_approximation_and_envelopes(tmp_path):
    d = od.Jacobi(alpha=3, beta=5, N=1, T=1e-2)
    ax = plotting.plot_amplitude(d)
    labels = [ln.get_label() for ln in ax.get_lines()]
    assert any("low-pass" in s for s in labels) and any("envelopes" in s for s in labels)
    _render(ax, tmp_path / "amp.png")


def test_amplitude_filter_against_parent_on_given_axes(tmp_path):
    f = od.Laguerre(alpha=3, N=1, T=0.6e-3).discretize(2e-4, order=1)
    fig, ax0 = plt.subplots()
    ax = plotting.plot_amplitude(f, ax=ax0, db=False)
    assert ax is ax0
    labels = [ln.get_label() for ln in ax.get_lines()]
    assert "discrete" in labels and "Nyquist" in labels
    _render(ax, tmp_path / "famp.png")


def test_phase_impulse_step_error(tmp_path):
    f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=0)
    for i, fn in enumerate(
        (
            plotting.plot_phase,
            plotting.plot_impulse_response,
            plotting.plot_step_response,
            plotting.plot_error_spectrum,
        )
    ):
        ax = fn(f)
        assert len(ax.get_lines()) >= 2
        _render(ax, tmp_path / f"p{i}.png")
    ax = plotting.plot_step_response(od.Hermite(N=1, T=1e-3, mu=5e-3))
    _render(ax, tmp_path / "hstep.png")
    ax = plotting.plot_impulse_response(od.Laguerre(alpha=2, N=1, T=1e-3), order=1)
    _render(ax, tmp_path / "limp.png")


def test_error_spectrum_needs_a_filter():
    with pytest.raises(ValueError, match="discrete filter"):
        plotting.plot_error_spectrum(od.Jacobi(alpha=2, beta=2, N=0, T=1e-2))


# ------------------------------------------------------------ the plotted data themselves
def _dtft(taps, ts, w):
    """H(e^(i w ts)) = sum_k taps[k] e^(-i w k ts) straight from the taps (newest first)."""
    return np.exp(-1j * np.outer(w, np.arange(len(taps)) * ts)) @ np.asarray(taps)


def _line(ax, label):
    (line,) = [ln for ln in ax.get_lines() if ln.get_label() == label]
    return line.get_xydata()


def test_amplitude_lines_carry_the_spectra():
    f = od.Laguerre(alpha=3, N=1, T=0.6e-3).discretize(2e-4, order=1)
    d = f.differentiator
    ax = plotting.plot_amplitude(f, db=False)
    disc = _line(ax, "discrete")
    w = disc[:, 0]
    assert w.size > 100 and w.max() > 0.9 * np.pi / f.ts
    np.testing.assert_allclose(disc[:, 1], np.abs(_dtft(f.taps, f.ts, w)), rtol=1e-9,
                               atol=1e-12 * np.abs(f.taps).sum())
    cont = _line(ax, "laguerre (continuous)")
    np.testing.assert_allclose(cont[:, 0], w)
    # Laguerre: |w G(w)| from the Laplace transform, s = i w T, theta = smallest zero of L_2^3
    s, th = 1j * w * d.T, 5 - np.sqrt(5)
    G = 1j * w * (1 / (1 + s) ** 4 + (4 - th) * s / (1 + s) ** 5)
    np.testing.assert_allclose(cont[:, 1], np.abs(G), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(_line(ax, "Nyquist")[:, 0], np.pi / f.ts)
    np.testing.assert_allclose(_line(ax, "cutoff")[:, 0], d.cutoff)


def test_amplitude_in_db_and_jacobi_envelopes_bracket_the_spectrum():
    d = od.Jacobi(alpha=3, beta=5, N=1, T=1e-2)
    ax = plotting.plot_amplitude(d)
    cont = _line(ax, "jacobi (continuous)")
    w = cont[:, 0]
    np.testing.assert_allclose(cont[:, 1], 20 * np.log10(np.abs(d.frequency_response(w))),
                               rtol=1e-12)
    up = _line(ax, "envelopes (3.4)")
    amp = np.interp(up[:, 0], w, cont[:, 1])
    assert up.shape[0] > 10 and np.all(up[:, 1] >= amp - 0.1)  # the upper envelope, in dB


def test_phase_impulse_step_and_error_lines_carry_the_data():
    f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=0)
    d = f.differentiator
    disc = _line(plotting.plot_phase(f), "discrete")
    w = disc[:, 0]
    # aligned to the parent's delay (plot_phase docstring): half a sample more than the taps'
    hd = _dtft(f.taps, f.ts, w) * np.exp(-1j * w * (d.delay - f.delay))
    ok = np.abs(hd) > 1e-6 * np.abs(hd).max()  # the phase of an exact zero (Nyquist) is noise
    assert ok.sum() > 1900
    np.testing.assert_allclose(disc[ok, 1], np.unwrap(np.angle(hd))[ok], atol=1e-9)
    assert d.delay - f.delay == pytest.approx(f.ts / 2)
    taps = _line(plotting.plot_impulse_response(f), "taps / ts")
    k = np.arange(f.window)
    np.testing.assert_allclose(taps[:, 0], k * f.ts + d.delay - f.delay, rtol=1e-12)
    np.testing.assert_allclose(taps[:, 1], f.taps / f.ts, rtol=1e-12)
    step = _line(plotting.plot_step_response(f), "discrete")
    np.testing.assert_allclose(step[:, 1], np.cumsum(f.taps), rtol=1e-12)
    ax = plotting.plot_error_spectrum(f)
    err = _line(ax, "|H_d - (iw)^n G|")
    w = err[:, 0]
    hd = _dtft(f.taps, f.ts, w) * np.exp(1j * w * (f.delay - d.delay))  # aligned delays
    hc = d.frequency_response(w, 0)
    np.testing.assert_allclose(err[:, 1], 20 * np.log10(np.abs(hd - hc)), atol=1e-6)
    np.testing.assert_allclose(_line(ax, "|(iw)^n G|")[:, 1], 20 * np.log10(np.abs(hc)),
                               atol=1e-9)
