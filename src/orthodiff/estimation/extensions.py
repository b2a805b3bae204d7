"""Regressor extensions (thesis 5.1.2, "DREM-operators"): from one regression
``y = phi^T theta`` to ``Y = Phi theta`` with several equations per sample.

Every extension applies a linear operator ``H`` to ``y`` and to each column of ``phi``; since
``theta`` is constant, ``H[y] = H[phi^T] theta`` holds exactly (with the operators' zero
initial conditions).  The first equation of each result is the original one, so ``n_eq`` is
one more than the number of delays/filters (except Kreisselmeier's, which is square).
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence

import numpy as np
from scipy import signal

from .._validation import as_float_array, check_positive

__all__ = ["extend_delay", "extend_lti", "extend_kreisselmeier", "extend_filters"]


def _as_lre(y, phi) -> tuple[np.ndarray, np.ndarray]:
    y = as_float_array("y", y)
    phi = as_float_array("phi", phi)
    if phi.ndim == 1:
        phi = phi[:, None]
    if y.ndim != 1 or phi.ndim != 2 or phi.shape[0] != y.shape[0]:
        raise ValueError(
            f"y has shape {y.shape} and phi has shape {phi.shape}; expected y (n,) and phi "
            "(n, n_params) with the same n"
        )
    if y.size == 0:
        raise ValueError("y is empty")
    return y, phi


def extend_delay(y, phi, delays: Sequence[int], *, fill: float = 0.0):
    """Extension by pure delays: rows ``[y(t), y(t - d_1 ts), ...]``.

    Parameters
    ----------
    y : array (n,)
        Left-hand side of the regression ``y = phi^T theta``.
    phi : array (n, n_params)
        Regressor (``(n,)`` for one parameter).
    delays : sequence of int
        Delays in samples, distinct integers ``1 <= d < n``.
    fill : float
        Value of the delayed signals before their first sample (default 0: the delay
        operator's zero initial condition keeps ``Y = Phi theta`` exact, as ``0 = 0 theta``).
        ``fill=nan`` marks those samples as missing instead.

    Returns
    -------
    Y : ndarray (n, 1 + len(delays))
    Phi : ndarray (n, 1 + len(delays), n_params)

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff import estimation as est
    >>> Y, Phi = est.extend_delay(np.arange(4.0), np.arange(4.0)[:, None], delays=[1])
    >>> Y.tolist()
    [[0.0, 0.0], [1.0, 0.0], [2.0, 1.0], [3.0, 2.0]]
    """
    y, phi = _as_lre(y, phi)
    n = y.size
    ds = list(delays) if not isinstance(delays, numbers.Integral) else [delays]
    if len(ds) == 0:
        raise ValueError("delays is empty; give at least one delay in samples")
    for d in ds:
        if isinstance(d, bool) or not isinstance(d, numbers.Integral):
            raise ValueError(f"delay {d!r} must be an integer number of samples")
        if d < 1:
            raise ValueError(
                f"delay {d!r} must be >= 1 sample (a zero delay repeats the equation and makes "
                "the extension singular)"
            )
        if d >= n:
            raise ValueError(f"delay {d!r} must be shorter than the signal ({n} samples)")
    if len(set(int(d) for d in ds)) != len(ds):
        raise ValueError(
            f"delays={list(ds)!r} contains repeated values: repeated equations make the "
            "extension singular"
        )
    fill = float(fill)
    Y = np.empty((n, 1 + len(ds)))
    Phi = np.empty((n, 1 + len(ds), phi.shape[1]))
    Y[:, 0] = y
    Phi[:, 0] = phi
    for j, d in enumerate(ds, start=1):
        d = int(d)
        Y[:d, j] = fill
        Y[d:, j] = y[:-d]
        Phi[:d, j] = fill
        Phi[d:, j] = phi[:-d]
    return Y, Phi


def _lowpass(x: np.ndarray, lam: float, ts: float, gain: float) -> np.ndarray:
    """Backward-Euler discretization of ``gain / (s + lam)`` along axis 0, zero initial state:
    ``x_k = (x_{k-1} + ts gain u_k) / (1 + ts lam)``."""
    c = 1.0 + ts * lam
    return signal.lfilter([ts * gain / c], [1.0, -1.0 / c], x, axis=0)


def extend_lti(y, phi, poles: Sequence[float], ts: float):
    """Extension by first-order LTI filters ``lambda_i / (s + lambda_i)`` (unit DC gain),
    discretized by backward Euler with zero initial state (Aranovskiy et al. 2017).

    Parameters
    ----------
    y : array (n,)
        Left-hand side of the regression ``y = phi^T theta``.
    phi : array (n, n_params)
        Regressor (``(n,)`` for one parameter).
    poles : sequence of float
        Distinct positive ``lambda_i`` (rad/s).
    ts : float
        Sampling period (s).

    Returns
    -------
    Y : ndarray (n, 1 + len(poles))
    Phi : ndarray (n, 1 + len(poles), n_params)

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff import estimation as est
    >>> Y, Phi = est.extend_lti(np.ones(3), np.ones((3, 1)), poles=[1.0], ts=1.0)
    >>> Y[:, 1].tolist()
    [0.5, 0.75, 0.875]
    """
    y, phi = _as_lre(y, phi)
    ts = check_positive("ts", ts)
    lams = [check_positive("pole", lam) for lam in np.atleast_1d(np.asarray(poles, dtype=float))]
    if len(lams) == 0:
        raise ValueError("poles is empty; give at least one filter pole")
    if len(set(lams)) != len(lams):
        raise ValueError(
            f"poles={list(lams)!r} contains repeated values: identical filters make the "
            "extension singular"
        )
    n, p = phi.shape
    Y = np.empty((n, 1 + len(lams)))
    Phi = np.empty((n, 1 + len(lams), p))
    Y[:, 0], Phi[:, 0] = y, phi
    for j, lam in enumerate(lams, start=1):
        Y[:, j] = _lowpass(y, lam, ts, lam)
        Phi[:, j] = _lowpass(phi, lam, ts, lam)
    return Y, Phi


def extend_kreisselmeier(y, phi, ts: float, a: float = 1.0):
    """Kreisselmeier's extension: ``dPhi/dt = -a Phi + phi phi^T``, ``dY/dt = -a Y + phi y``
    (zero initial state, backward Euler).  Gives a square, symmetric positive semi-definite
    ``Phi`` ``(n, n_params, n_params)``.

    Parameters
    ----------
    y : array (n,)
        Left-hand side of the regression ``y = phi^T theta``.
    phi : array (n, n_params)
        Regressor (``(n,)`` for one parameter).
    ts : float
        Sampling period (s).
    a : float > 0
        Forgetting rate (1/s) of the filter.

    Returns
    -------
    Y : ndarray (n, n_params)
    Phi : ndarray (n, n_params, n_params)

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff import estimation as est
    >>> t = np.arange(0, 5, 1e-2)
    >>> phi = np.stack([np.sin(t), np.cos(t)], axis=1)
    >>> Y, Phi = est.extend_kreisselmeier(phi @ [1.0, 2.0], phi, 1e-2)
    >>> Phi.shape, bool(np.allclose(Phi[-1] @ [1.0, 2.0], Y[-1]))
    ((500, 2, 2), True)
    """
    y, phi = _as_lre(y, phi)
    ts = check_positive("ts", ts)
    a = check_positive("a", a)
    outer = phi[:, :, None] * phi[:, None, :]
    Phi = _lowpass(outer, a, ts, 1.0)
    Y = _lowpass(phi * y[:, None], a, ts, 1.0)
    return Y, Phi


def extend_filters(y, phi, filters: Sequence, *, include_original: bool = True):
    """Extension by a bank of discrete filters (e.g. orthodiff FIR differentiators).

    Each filter needs ``apply(x, axis=0, nan_policy="propagate")`` (every
    :class:`orthodiff.discrete.base.DiscreteFilter` has it).  A derivative filter of order
    ``k`` gives the equation ``y^(k) = (phi^(k))^T theta`` (as in Example 5.9, where ``Phi =
    [phi; dphi/dt]``).  Filters of different windows shift their equations in time; that is
    harmless because ``theta`` is constant.  The warm-up samples are NaN: run the estimators
    with ``nan_policy="omit"``.

    Parameters
    ----------
    y : array (n,)
        Left-hand side of the regression ``y = phi^T theta``.
    phi : array (n, n_params)
        Regressor (``(n,)`` for one parameter).
    filters : sequence of filters
        The discrete filters, one extra equation each.
    include_original : bool
        Keep ``y = phi^T theta`` itself as the first equation (default True).

    Returns
    -------
    Y : ndarray (n, len(filters) + include_original)
    Phi : ndarray (n, len(filters) + include_original, n_params)

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> from orthodiff import estimation as est
    >>> ts = 1e-2; t = np.arange(0, 3, ts)
    >>> phi = np.stack([t, t**2], axis=1)
    >>> f = od.Jacobi(alpha=2, beta=2, N=0, T=0.2).discretize(ts, order=1)
    >>> Y, Phi = est.extend_filters(phi @ [1.0, 2.0], phi, [f])
    >>> Y.shape, Phi.shape
    ((300, 2), (300, 2, 2))
    """
    y, phi = _as_lre(y, phi)
    filters = list(filters)
    if not filters:
        raise ValueError("filters is empty; give at least one filter")
    n, p = phi.shape
    rows_y = [y] if include_original else []
    rows_phi = [phi] if include_original else []
    for f in filters:
        if not hasattr(f, "apply"):
            raise ValueError(f"filter {f!r} has no apply(x, axis=...) method")
        rows_y.append(f.apply(y, axis=0, nan_policy="propagate"))
        rows_phi.append(f.apply(phi, axis=0, nan_policy="propagate"))
    return np.stack(rows_y, axis=1), np.stack(rows_phi, axis=1)
