"""Plots render with the Agg backend (skipped without matplotlib)."""

from __future__ import annotations

import needs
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
