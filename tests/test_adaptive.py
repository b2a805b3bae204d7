"""The adaptive streaming tuner (thesis 3.4.3, question 4)."""

from __future__ import annotations

import numpy as np
import pytest

from orthodiff.adaptive import AdaptiveDifferentiator
from orthodiff.tuning import SearchOptions, kappa_p

TS = 2e-4
CHANGE = 4000  # the 80 Hz component drops to 25 Hz here
FAST = SearchOptions(n_starts=2, n_local=1, maxiter=12)


def _signal(n=7000, noise=0.0, seed=1):
    t = np.arange(n) * TS
    f2 = np.where(np.arange(n) < CHANGE, 80.0, 25.0)
    ph = np.cumsum(2 * np.pi * f2 * TS)  # phase-continuous
    x = 2.15 * np.sin(2 * np.pi * 10 * t) + 0.4 * np.sin(ph)
    return x + noise * np.random.default_rng(seed).standard_normal(n)


def _run(y, **kw):
    ad = AdaptiveDifferentiator(TS, order=1, family="laguerre", kappa=0.99, window=1500,
                                search=FAST, **kw)
    return ad, ad.process(y)


@pytest.fixture(scope="module")
def clean():
    y = _signal()
    ad, out = _run(y)
    return y, ad, out


def test_retunes_after_the_bandwidth_change(clean):
    y, ad, out = clean
    ev = ad.events
    assert ev[0].mode == "initial" and ev[0].index == 1499
    later = ev[1:]
    assert later, "the bandwidth change must trigger a re-tuning"
    assert all(e.index > CHANGE for e in later)  # nothing before the change
    for e in later:
        assert abs(e.kappa_p_before - 0.99) > ad.band
    # the slower signal needs a longer window to remove the same share of power
    assert later[-1].window > ev[0].window and later[-1].delay > ev[0].delay
    # at the end the measured ratio is back in the band
    assert abs(kappa_p(ad._filt0, y[-ad.window:]) - 0.99) <= ad.band
    assert np.isnan(out[:1499]).all() and np.isfinite(out[1499:]).all()


def test_switch_without_a_jump(clean):
    y, ad, out = clean
    d = np.abs(np.diff(out))
    for e in ad.events[1:]:
        i = e.index
        near = d[i - 2: i + ad.crossfade + 2].max()
        before = d[i - 400: i - 50].max()
        assert near <= 1.05 * before
    # a hard switch (no cross-fade) does jump: the test above can fail
    _, hard = _run(y, crossfade=0)
    dh = np.abs(np.diff(hard))
    i = ad.events[1].index
    assert dh[i - 2: i + 2].max() > 1.3 * dh[i - 400: i - 50].max()


def test_any_chunking_equals_step_by_step():
    y = _signal(n=5200, noise=0.02)
    _, whole = _run(y)
    ad = AdaptiveDifferentiator(TS, order=1, family="laguerre", kappa=0.99, window=1500,
                                search=FAST)
    rng = np.random.default_rng(0)
    cuts = np.sort(rng.choice(np.arange(1, y.size), 12, replace=False))
    parts = [ad.process(c) for c in np.split(y, cuts)]
    np.testing.assert_array_equal(np.concatenate(parts), whole)


def test_bad_arguments():
    with pytest.raises(ValueError, match="band"):
        AdaptiveDifferentiator(TS, band=0.0)
    with pytest.raises(ValueError, match="family"):
        AdaptiveDifferentiator(TS, family="x")
    with pytest.raises(ValueError, match="kappa"):
        AdaptiveDifferentiator(TS, kappa=2.0)
    ad = AdaptiveDifferentiator(TS, window=100)
    with pytest.raises(ValueError, match="finite"):
        ad.step(float("nan"))


def test_option_objects_and_deprecated_flat_keywords():
    from orthodiff.tuning import Constraints

    y = _signal(n=2600)
    ad = AdaptiveDifferentiator(TS, order=1, family="laguerre", kappa=0.99, window=1500,
                                search=FAST, constraints=Constraints(j_max=-62))
    assert ad.tune_kwargs["constraints"].j_max == -62 and ad.tune_kwargs["search"] == FAST
    with pytest.warns(DeprecationWarning, match=r"AdaptiveDifferentiator\(j_max=\.\.\., "
                      r"n_starts=\.\.\..*search=SearchOptions\(n_starts"):
        old = AdaptiveDifferentiator(TS, order=1, family="laguerre", kappa=0.99, window=1500,
                                     j_max=-62, n_starts=2, n_local=1, maxiter=12)
    assert old.tune_kwargs == ad.tune_kwargs
    np.testing.assert_array_equal(old.process(y), ad.process(y))
    with pytest.raises(ValueError, match="FIR"):
        AdaptiveDifferentiator(TS, realization="iir")
    with pytest.raises(ValueError, match="unknown keyword"):
        AdaptiveDifferentiator(TS, windw=10)
