"""``f.apply`` on Dask arrays computed by a ``dask.distributed.LocalCluster`` of two worker
processes equals the numpy result for every realisation of the contract: the filters, the
chunk states and the tasks travel between processes by pickle.

One cluster for the module (started once, closed at teardown), a few small graphs computed
in one round trip: odd chunk sizes, chunks shorter than the window, 2-D input chunked along
both axes, time on either axis, a NaN under ``nan_policy="propagate"``.
"""

from __future__ import annotations

import needs
import numpy as np
import pytest
from test_chunks import _assert_equal, _record
from test_contract import REALISATIONS

da = needs.module("dask.array")
distributed = needs.module("dask.distributed")

NAMES = sorted(REALISATIONS)


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
    c = distributed.Client(cluster)
    try:
        yield c
    finally:
        c.close()
        cluster.close()


def _cases(f):
    """(dask input, axis, options, numpy reference) for one realisation."""
    y = _record(f, (3,), seed=11)
    y[1, y.shape[-1] // 2] = np.nan
    cases = [(da.from_array(y, chunks=(2, 101)), -1, {"nan_policy": "propagate"},
              f.apply(y, nan_policy="propagate"))]
    W = getattr(f, "window", 1)
    if W > 2:  # chunks shorter than the window, time first
        z = y[:2, : 2 * W + 5].T.copy()  # a few blocks of fewer than W samples
        z[np.isnan(z)] = 0.0
        cases.append((da.from_array(z, chunks=(W // 2 + 1, 1)), 0, {}, f.apply(z, axis=0)))
    return cases


def test_every_realisation_on_a_local_cluster_equals_numpy(client):
    assert len(client.scheduler_info()["workers"]) == 2
    jobs, refs = [], []
    for name in NAMES:
        f = REALISATIONS[name]
        for x, ax, options, ref in _cases(f):
            out = f.apply(x, axis=ax, **options)
            assert isinstance(out, da.Array)
            jobs.append(out)
            refs.append((name, f, ref))
    results = client.compute(jobs, sync=True)
    for (name, f, ref), got in zip(refs, results, strict=True):
        try:
            _assert_equal(f, got, ref)
        except AssertionError as exc:
            raise AssertionError(f"{name}: {exc}") from None


def test_a_bad_sample_on_the_cluster_is_the_same_clear_error(client):
    f = REALISATIONS["iir_bilinear"]
    y = _record(f, (), seed=12)
    y[100] = np.nan
    with pytest.raises(ValueError, match="sample 100 of the record"):
        client.compute(f.apply(da.from_array(y, chunks=64)), sync=True)
