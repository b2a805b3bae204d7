"""orthodiff.detection.threshold: Gaussian thresholds from fault-free data, CDF comparison."""

from __future__ import annotations

import needs
import numpy as np
import pytest
from scipy import stats

from orthodiff.detection import GaussianThreshold


@pytest.mark.thesis
def test_k_for_false_alarm_matches_thesis_numbers():
    # 4.1.2: k = 5 gives "less than 0.6e-4 %" (two-sided 5.7e-7)
    assert GaussianThreshold.k_for(5.733e-7, "two") == pytest.approx(5.0, abs=1e-3)
    # 4.2.3: k = 3 and 4 leave 99.73 % and 99.99 % (two-sided) inside
    assert GaussianThreshold.k_for(1 - 0.9973, "two") == pytest.approx(3.0, abs=2e-3)
    assert GaussianThreshold.k_for(6.334e-5, "two") == pytest.approx(4.0, abs=1e-3)
    assert GaussianThreshold.k_for(stats.norm.sf(4.0), "upper") == pytest.approx(4.0)


def test_fit_recovers_gaussian_and_false_alarm_rate():
    rng = np.random.default_rng(0)
    th = GaussianThreshold.fit(rng.normal(2.0, 3.0, 200_000), false_alarm=0.01)
    assert th.mean == pytest.approx(2.0, abs=0.03)
    assert th.std == pytest.approx(3.0, rel=0.01)
    assert th.k == pytest.approx(stats.norm.isf(0.005))
    rate = th.false_alarm_rate(rng.normal(2.0, 3.0, 200_000))
    assert 0.005 < rate < 0.02  # within a factor of two of the design
    up = GaussianThreshold.fit(rng.normal(size=200_000), false_alarm=0.01, sided="upper")
    assert 0.005 < up.false_alarm_rate(rng.normal(size=200_000)) < 0.02
    assert not up.exceeds([-10.0])[0] and th.exceeds([-100.0])[0]


def test_fit_ignores_warmup_nans_and_reports():
    x = np.r_[np.full(50, np.nan), np.random.default_rng(1).normal(size=1000)]
    th = GaussianThreshold.fit(x, k=5)
    assert th.n_samples == 1000
    assert th.first_alarm(np.r_[0.0, 0.0, 10.0]) == 2
    assert th.first_alarm(np.zeros(3)) is None
    assert GaussianThreshold.from_dict(th.to_dict()) == th


def test_cdf_comparison_distinguishes_gaussian_from_uniform():
    rng = np.random.default_rng(2)
    g = rng.normal(size=20_000)
    u = rng.uniform(-1, 1, 20_000)
    cg = GaussianThreshold.fit(g, k=5).cdf_comparison(g)
    cu = GaussianThreshold.fit(u, k=5).cdf_comparison(u)
    assert cg.ks_statistic < 0.015 < 0.04 < cu.ks_statistic
    assert cg.x.size <= 400 and np.all(np.diff(cg.empirical) >= 0)


def test_cdf_plot_draws_two_lines():
    mpl = needs.module("matplotlib")
    mpl.use("Agg")
    x = np.random.default_rng(3).normal(size=1000)
    ax = GaussianThreshold.fit(x, k=5).cdf_comparison(x).plot()
    assert len(ax.lines) == 2


@pytest.mark.parametrize(
    "kwargs",
    [dict(k=5, false_alarm=0.01), dict(), dict(k=5, sided="left"), dict(false_alarm=1.5)],
)
def test_threshold_bad_arguments(kwargs):
    with pytest.raises(ValueError):
        GaussianThreshold.fit(np.random.default_rng(0).normal(size=500), **kwargs)


def test_threshold_bad_data():
    with pytest.raises(ValueError, match="constant"):
        GaussianThreshold.fit(np.ones(500), k=5)
    with pytest.raises(ValueError, match="finite samples"):
        GaussianThreshold.fit(np.ones(10), k=5)
