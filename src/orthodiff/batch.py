"""Many records, one task each: in this process, or on a Dask cluster (the optional extra
``dask``), with the failure of one task (an exception, a worker that died) reported in its
place while the others complete.

Examples
--------
>>> from orthodiff.batch import run_tasks
>>> [(r.item, r.value, r.error) for r in run_tasks(lambda x: 1 / x, [1, 0, 4])]
[(1, 1.0, None), (0, None, 'ZeroDivisionError: division by zero'), (4, 0.25, None)]
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = ["DASK_HINT", "TaskResult", "local_client", "run_tasks"]

#: How to get the distributed engine.
DASK_HINT = 'pip install "orthodiff[dask]"'


@dataclass(frozen=True)
class TaskResult:
    """The outcome of one task of :func:`run_tasks`.

    Attributes
    ----------
    item : object
        The task's input.
    value : object
        What the function returned (None if it failed).
    error : str or None
        Why it failed: ``"<ExceptionType>: <message>"`` (first line), or for a worker that
        died ``"KilledWorker: ..."``; None on success.

    Examples
    --------
    >>> TaskResult("a.npy", 3, None).ok
    True
    """

    item: Any
    value: Any
    error: str | None

    @property
    def ok(self) -> bool:
        """True if the task returned a value."""
        return self.error is None


def _reason(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__


def local_client(workers: int):
    """A ``dask.distributed.Client`` on a new ``LocalCluster`` of ``workers`` processes with
    one thread each (no dashboard); close both with ``client.close()`` and
    ``client.cluster.close()`` (or use it in a ``with`` block).

    Parameters
    ----------
    workers : int
        Worker processes (>= 1).

    Returns
    -------
    dask.distributed.Client

    Raises
    ------
    ImportError
        Without dask.distributed (the message says how to install it).
    ValueError
        If ``workers`` is not a positive integer.

    Examples
    --------
    >>> local_client(0)
    Traceback (most recent call last):
        ...
    ValueError: workers=0 must be a positive whole number of worker processes
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers={workers!r} must be a positive whole number of worker "
                         "processes")
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as exc:
        raise ImportError(f"workers need dask.distributed, which is not installed: "
                          f"{DASK_HINT}") from exc
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    try:
        return Client(cluster)
    except BaseException:
        cluster.close()
        raise


def run_tasks(func, items, *, client=None, workers: int | None = None) -> list[TaskResult]:
    """``func(item)`` for every item, in order of the items: in this process, on the Dask
    ``client`` given, or on a local cluster of ``workers`` processes started (and closed)
    here; one :class:`TaskResult` per item.

    An exception raised by ``func`` is that item's ``error``; so is a worker process that
    died during the task (Dask retries the task up to its ``allowed-failures`` setting, then
    reports ``KilledWorker``); the other items run to the end either way.

    Parameters
    ----------
    func : callable
        ``func(item) -> value``; with a cluster it must be picklable (a module-level
        function or a ``functools.partial`` of one).
    items : sequence
        The tasks' inputs.
    client : dask.distributed.Client, optional
        Run the tasks on this cluster (one task per item, ``pure=False``).
    workers : int, optional
        Without ``client``: start a ``LocalCluster`` of this many single-threaded worker
        processes for the run (:func:`local_client`).  None (default): run here, one item
        after the other.

    Returns
    -------
    list of TaskResult

    Examples
    --------
    >>> [r.value for r in run_tasks(abs, [-2, 3])]
    [2, 3]
    """
    items = list(items)
    if client is None and workers is None:
        out = []
        for it in items:
            try:
                out.append(TaskResult(it, func(it), None))
            except Exception as exc:  # reported in the item's place
                out.append(TaskResult(it, None, _reason(exc)))
        return out
    own = client is None
    if own:
        client = local_client(workers)
    try:
        futures = [client.submit(func, it, pure=False) for it in items]
        out = []
        for it, fut in zip(items, futures):
            try:
                out.append(TaskResult(it, fut.result(), None))
            except Exception as exc:  # the task's own error, or KilledWorker
                out.append(TaskResult(it, None, _reason(exc)))
        return out
    finally:
        if own:
            cluster = client.cluster
            client.close()
            cluster.close()
