"""Online estimators for linear regression equations ``Y(t) = Phi(t) theta`` (thesis chapter 5).

All estimators share one interface:

* ``est.update(Y_k, Phi_k, ts)`` consumes one sample (``Y_k``: ``(n_eq,)``, ``Phi_k``:
  ``(n_eq, n_params)``) and returns the new estimate;
* ``est.run(Y, Phi, ts, initial=None)`` runs over arrays ``Y``: ``(n, n_eq)``, ``Phi``:
  ``(n, n_eq, n_params)`` and returns an :class:`EstimatorResult`: the trajectory
  ``result.theta`` ``(n, n_params)`` (the estimate after each sample), ``result.final`` and
  the :class:`ExcitationReport` ``result.report``.

Every continuous-time law ``d theta/dt = L(t) (Y - Phi theta)`` (5.10) is discretized by the
backward Euler method, as in section 5.3: ``theta_k = theta_{k-1} + ts L_k (Y_k - Phi_k
theta_k)``, solved for ``theta_k``.  For the DREM family the error dynamics are decoupled,
``e_{i,k} = e_{i,k-1} / (1 + ts gamma_i rate_k)``, so the scheme is unconditionally stable
for any gain and sampling period.

Missing samples (``NaN``/``inf`` in ``Y`` or ``Phi``, e.g. the warm-up of a FIR filter) follow
the library's NaN policy words: ``nan_policy="raise"`` (default) refuses them and
``nan_policy="omit"`` omits them from the update, i.e. holds the estimate there (rate 0 in the
excitation report).

Notes on the thesis text
------------------------
* (5.15a) prints ``L = -|det R_1|^p Gamma K``; with (5.11) ``de/dt = -L Phi e`` the sign must
  be ``+`` for the error to decay (the proof's second line silently drops it).  We use ``+``.
* The thesis states gDREM for a square ``Phi``; :class:`GDREM` also accepts ``n_eq >
  n_params`` (the economic QR of a tall matrix), where ``|det R_1|`` is the product of the
  leading ``|R_ii|`` (``sqrt(det(Phi^T Phi))`` at full rank).
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass

import numpy as np

from .._validation import (
    OrthodiffWarning,
    as_float_array,
    check_choice,
    check_int,
    check_positive,
    check_real,
    warn,
)
from ._linalg import (
    adjugate,
    column_svd,
    numerical_rank,
    pivoted_qr_solve,
    rank_tolerance,
    two_columns,
)

__all__ = [
    "Estimator",
    "EstimatorResult",
    "Gradient",
    "DREM",
    "ModifiedDREM",
    "GDREM",
    "AlgebraicLS",
    "ExcitationReport",
    "IdentifiabilityError",
    "NAN_POLICIES",
    "NotAdaptedWarning",
    "as_regression",
    "check_identifiable",
    "excitation",
    "least_squares",
]

#: The NaN policies of :meth:`Estimator.run` and :func:`least_squares`: ``"raise"`` refuses
#: non-finite samples, ``"omit"`` leaves them out (an online estimator holds its estimate
#: there).  ``"skip"``, the former name of ``"omit"``, is accepted by ``run`` with a
#: ``DeprecationWarning``.
NAN_POLICIES = ("raise", "omit")
DEFAULT_RTOL = 1e-9
#: A parameter counts as adapted when the error left of its initial error at the end of a run
#: (predicted from the regressor and the gain, exact for backward Euler on exact data) is at
#: most this fraction.
CONVERGED_FRACTION = 0.01
#: The two-parameter fast path of ``update`` takes regressors whose entries sum (in modulus)
#: to a value in this range (or zero): its Python-float laws square the entries and, for
#: AlgebraicLS, square those squares, which would under- or overflow outside it.
_FAST_SIZE = (1e-60, 1e60)


# ---------------------------------------------------------------------------- errors


class IdentifiabilityError(ValueError):
    """The regression cannot determine every parameter: too few equations, a regressor that
    is identically zero, or regressors that are (nearly) collinear over the whole record.

    Raised by :func:`least_squares`, :func:`check_identifiable` and
    :func:`~orthodiff.estimation.identify`; the message names the regressors involved and the
    singular values.  A subclass of ``ValueError``.

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff import estimation as est
    >>> x = np.sin(np.arange(50.0))
    >>> try:
    ...     est.least_squares(2 * x, np.stack([x, x], axis=1), names=["x", "w"])
    ... except est.IdentifiabilityError as exc:
    ...     print(str(exc)[:57])
    the regressors 'x', 'w' are (nearly) collinear: x - w = 0
    """


class NotAdaptedWarning(OrthodiffWarning):
    """An online estimator left parameters at their initial value: they were never adapted
    (the regressor, its rank or determinant never passed the estimator's threshold) or only
    in combination with others (the stacked regressor is rank deficient).

    :meth:`Estimator.run` warns with this category; the result says which parameters
    (:attr:`ExcitationReport.not_adapted`, :attr:`EstimatorResult.not_adapted`).

    Examples
    --------
    >>> import warnings
    >>> import numpy as np
    >>> from orthodiff import estimation as est
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     res = est.GDREM(1.0).run(np.zeros((3, 2)), np.ones((3, 2, 2)), 0.1)
    >>> caught[0].category.__name__, res.not_adapted.tolist()
    ('NotAdaptedWarning', [True, True])
    """


# ---------------------------------------------------------------------------- validation


def _check_nan_policy(nan_policy) -> str:
    if isinstance(nan_policy, str) and nan_policy == "skip":
        warn("nan_policy='skip' is deprecated; use nan_policy='omit' (the same: the sample is "
             "omitted from the update and the estimate held)", DeprecationWarning)
        return "omit"
    check_choice("nan_policy", nan_policy, NAN_POLICIES)
    return nan_policy


def _check_rtol(rtol) -> float:
    r = check_real("rtol", rtol)
    if not 0.0 <= r < 1.0:
        raise ValueError(f"rtol={rtol!r} must satisfy 0 <= rtol < 1 (a relative rank tolerance)")
    return r


def _check_p(p) -> float:
    v = check_real("p", p)
    if v <= 0:
        raise ValueError(f"p={p!r} must be > 0 (the exponent of |det Phi|^p, p in (0, inf))")
    return v


def _check_gain_spec(gain, allow_matrix: bool) -> np.ndarray:
    # a copy: a float64 array the caller changes later must not change the estimator's gains
    g = np.array(as_float_array("gain", gain), dtype=np.float64, copy=True)
    if g.ndim > (2 if allow_matrix else 1):
        raise ValueError(
            f"gain has shape {g.shape}; give a scalar, one positive gain per parameter"
            + (", or a positive-definite matrix" if allow_matrix else "")
        )
    if not np.all(np.isfinite(g)):
        raise ValueError(f"gain={gain!r} must be finite")
    if g.ndim <= 1 and np.any(g <= 0):
        raise ValueError(f"gain={gain!r} must be > 0 (every adaptation gain gamma_i > 0)")
    if g.ndim == 2:
        if g.shape[0] != g.shape[1] or not np.allclose(g, g.T, rtol=1e-12, atol=0):
            raise ValueError(f"gain matrix of shape {g.shape} must be square and symmetric")
        try:
            np.linalg.cholesky(g)
        except np.linalg.LinAlgError:
            raise ValueError("gain matrix must be positive definite") from None
    return g


def _gain_for(g: np.ndarray, n_params: int) -> np.ndarray:
    if g.ndim == 0:
        return np.full(n_params, float(g))
    if g.shape[0] != n_params:
        raise ValueError(
            f"gain has {g.shape[0]} entries but the regressor has n_params={n_params} "
            "parameters (one gain per parameter)"
        )
    return g.copy()


def _check_ts(ts) -> float:
    return check_positive("ts", ts)


def as_regression(Y, Phi) -> tuple[np.ndarray, np.ndarray]:
    """Validate and shape a regression: ``Y`` ``(n, n_eq)``, ``Phi`` ``(n, n_eq, n_params)``.

    Parameters
    ----------
    Y : array_like (n, n_eq) or (n,)
        Left-hand sides, one row per sample.
    Phi : array_like (n, n_eq, n_params) or (n, n_params)
        Regressors.  A plain regression ``y`` ``(n,)``, ``phi`` ``(n, n_params)`` is taken as
        ``n_eq = 1``.

    Returns
    -------
    Y : ndarray (n, n_eq)
    Phi : ndarray (n, n_eq, n_params)
        Float arrays (no copy when the input already is one).

    Raises
    ------
    ValueError
        If the shapes do not match or the regression is empty.

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff import estimation as est
    >>> Y, Phi = est.as_regression(np.zeros(5), np.zeros((5, 3)))
    >>> Y.shape, Phi.shape
    ((5, 1), (5, 1, 3))
    """
    Y = as_float_array("Y", Y)
    Phi = as_float_array("Phi", Phi)
    if Y.ndim == 1 and Phi.ndim == 2:
        Y = Y[:, None]
        Phi = Phi[:, None, :]
    if Y.ndim != 2 or Phi.ndim != 3:
        raise ValueError(
            f"Y has shape {Y.shape} and Phi has shape {Phi.shape}; expected Y (n, n_eq) and Phi "
            "(n, n_eq, n_params) (or y (n,) with phi (n, n_params))"
        )
    if Phi.shape[:2] != Y.shape:
        raise ValueError(
            f"Phi has shape {Phi.shape} but Y has shape {Y.shape}; Phi must be "
            "(n, n_eq, n_params) with (n, n_eq) == Y.shape"
        )
    if Y.shape[0] == 0:
        raise ValueError("Y and Phi are empty (n = 0 samples)")
    if Y.shape[1] == 0 or Phi.shape[2] == 0:
        raise ValueError(f"Phi has shape {Phi.shape}; need n_eq >= 1 and n_params >= 1")
    return Y, Phi


def _finite_rows(Y: np.ndarray, Phi: np.ndarray) -> np.ndarray:
    return np.isfinite(Y).all(axis=1) & np.isfinite(Phi).all(axis=(1, 2))


def _nan_error(k: int) -> ValueError:
    return ValueError(
        f"Y or Phi contains NaN or inf at sample {k} (e.g. the warm-up of a FIR filter): slice "
        "the data from Regression.start, or pass nan_policy='omit' to hold the estimate there"
    )


def _column_label(names, i: int) -> str:
    return f"column {i}" if names is None else str(names[i])


def _check_names(names, p: int):
    if names is None:
        return None
    names = [str(n) for n in names]
    if len(names) != p:
        raise ValueError(f"names has {len(names)} entries for n_params={p} regressor columns")
    return names


def _null_space(scale, s, Vt, tol):
    """Unit vectors of the numerical null space (``s <= tol``) of a column-scaled matrix with
    at least as many rows as columns, as relations between the original columns, ``(k, p)``."""
    null = Vt[s <= tol]
    # the scaled relation sum_i c_i A_i / scale_i = 0 in the original regressors
    orig = null / np.where(scale > 0, scale, 1.0)
    norm = np.linalg.norm(orig, axis=1, keepdims=True)
    return orig / np.where(norm > 0, norm, 1.0)


def _involved(null: np.ndarray) -> np.ndarray:
    """The parameters with a noticeable share (> 1 %) in a null-space direction."""
    if null.shape[0] == 0:
        return np.zeros(null.shape[1], dtype=bool)
    return np.linalg.norm(null, axis=0) > 1e-2


def _relation(v: np.ndarray, names) -> str:
    keep = np.flatnonzero(np.abs(v) > 1e-2 * np.max(np.abs(v)))
    v = v / v[keep[0]]  # the first regressor of the relation with coefficient 1
    parts = []
    for i in keep:
        c, lab = float(v[i]), _column_label(names, int(i))
        mag = "" if abs(abs(c) - 1) < 5e-4 else f"{abs(c):.4g}*"
        parts.append(("- " if c < 0 else "+ ") + mag + lab)
    text = " ".join(parts)
    return text[2:] if text.startswith("+ ") else "-" + text[2:]


def _identifiability(A: np.ndarray, rcond):
    """``(rank, s, tol, null)`` of the stacked regressor ``A`` ``(M, p)``."""
    p = A.shape[1]
    if A.shape[0] < p:  # zero rows complete the basis of the null space
        A = np.vstack([A, np.zeros((p - A.shape[0], p))])
    scale, s, Vt = column_svd(A)
    tol = rank_tolerance(A.shape, s[0] if s.size else 0.0, rcond)
    rank = int(np.sum(s > tol)) if s.size and s[0] > 0 else 0
    null = _null_space(scale, s, Vt, tol) if rank < p else np.zeros((0, p))
    return rank, s, tol, null


def _identifiability_message(rank, s, tol, null, names, p, rcond) -> str:
    inv = np.flatnonzero(_involved(null))
    labels = ", ".join(repr(_column_label(names, int(i))) for i in inv)
    rule = ("max(M, N) * eps * s_max" if rcond is None else f"rcond * s_max, rcond={rcond:g}")
    svals = ", ".join(f"{v:.3g}" for v in s)
    if null.shape[0] == 1 and inv.size > 1:
        what = f"the regressors {labels} are (nearly) collinear: {_relation(null[0], names)} = 0"
    elif inv.size == 1:
        what = f"the regressor {labels} is (nearly) zero or a combination of the others"
    else:
        what = f"the regressors {labels} are (nearly) linearly dependent"
    return (
        f"{what} over the whole record, so the parameters are not identifiable: the "
        f"column-normalised regressor has rank {rank} < n_params={p} (singular values "
        f"{svals}; tolerance {rule} = {tol:.3g}); remove one of them from the model, or "
        "excite the system so that they differ"
    )


def check_identifiable(Phi, *, names=None, rcond: float | None = None) -> np.ndarray:
    """Check that the stacked regressor determines every parameter; return its singular values.

    Every equation of every finite sample is stacked into one ``(M, n_params)`` matrix whose
    columns are scaled to unit norm; its numerical rank counts the singular values above
    ``max(M, N) * eps * s_max`` (numpy's ``matrix_rank`` rule) or ``rcond * s_max``.

    Parameters
    ----------
    Phi : array_like (n, n_eq, n_params) or (n, n_params)
        Regressors; samples with a non-finite entry are left out.
    names : sequence of str, optional
        The regressors' labels for the message (default ``column 0``, ...).
    rcond : float, optional
        Relative cut-off instead of ``max(M, N) * eps``.

    Returns
    -------
    ndarray
        The singular values of the column-normalised stacked regressor, descending.

    Raises
    ------
    IdentifiabilityError
        If there are fewer finite equations than parameters, a column is zero, or the rank
        is below ``n_params``: the message names the (nearly) collinear regressors and the
        singular values.

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff import estimation as est
    >>> t = np.arange(100) * 0.1
    >>> est.check_identifiable(np.stack([np.sin(t), np.cos(t)], axis=1)).round(3).tolist()
    [1.012, 0.987]
    >>> try:
    ...     est.check_identifiable(np.stack([t, 3 * t], axis=1), names=["x", "w"])
    ... except est.IdentifiabilityError as exc:
    ...     print(str(exc)[:64])
    the regressors 'x', 'w' are (nearly) collinear: x - 0.3333*w = 0
    """
    Phi = as_float_array("Phi", Phi)
    if Phi.ndim == 2:
        Phi = Phi[:, None, :]
    if Phi.ndim != 3 or Phi.shape[2] == 0:
        raise ValueError(f"Phi has shape {Phi.shape}; expected (n, n_eq, n_params)")
    finite = np.isfinite(Phi).all(axis=(1, 2))
    A = Phi[finite].reshape(-1, Phi.shape[2])
    return _check_stacked(A, _check_names(names, A.shape[1]), rcond)


def _check_stacked(A: np.ndarray, names, rcond) -> np.ndarray:
    p = A.shape[1]
    if A.shape[0] < p:
        raise IdentifiabilityError(
            f"only {A.shape[0]} finite equations for n_params={p} parameters; need at least "
            f"{p} (a longer record, or fewer regressors)"
        )
    zero = np.flatnonzero(np.linalg.norm(A, axis=0) == 0)
    if zero.size:
        labels = ", ".join(repr(_column_label(names, int(i))) for i in zero)
        raise IdentifiabilityError(
            f"regressor column(s) {zero.tolist()} ({labels}) are identically zero: those "
            "parameters are not identifiable; remove them from the model or excite them"
        )
    rank, s, tol, null = _identifiability(A, rcond)
    if rank < p:
        raise IdentifiabilityError(_identifiability_message(rank, s, tol, null, names, p, rcond))
    return s


# ---------------------------------------------------------------------------- report


@dataclass(frozen=True, eq=False)
class ExcitationReport:
    """What an estimator saw and did at each sample.

    Made by :meth:`Estimator.run` (``result.report``) and :func:`excitation`.

    Parameters
    ----------
    t : ndarray (n,)
        Sample times ``k ts`` (s).
    rank : ndarray of int (n,)
        Numerical rank of ``Phi_k`` from its singular values: ``s_i > rtol s_0`` (0 for a
        non-finite sample).
    abs_det : ndarray (n,)
        ``|det Phi_k|`` (for ``n_eq > n_params``: the product of the singular values,
        ``sqrt(det(Phi^T Phi))``; 0 for a non-finite sample).
    adapted : ndarray of bool (n, n_params)
        Whether the estimator updated parameter ``i`` at sample ``k``.
    rate : ndarray (n, n_params)
        For the DREM family, the factor ``rate`` of the decoupled error dynamics
        ``de_i/dt = -gamma_i rate e_i``: ``Delta^2`` (DREM), ``|det Phi|^p`` (modified
        DREM), ``|det R_1|^p f_i`` (gDREM); 0 at an omitted sample (the estimate is held).
        NaN for estimators without decoupled dynamics (:class:`Gradient`,
        :class:`AlgebraicLS`).
    gain : ndarray (n_params,)
        The per-parameter gains ``gamma_i`` (diagonal of the gain matrix for a gradient
        estimator with a full matrix).
    ts : float
        Sampling period (s).
    rtol : float
        Relative rank tolerance used for ``rank``.
    estimator : str
        Name of the estimator (``""`` if unknown).
    singular_values : ndarray or None
        Singular values of the stacked regressor (every equation of every finite sample,
        columns scaled to unit norm), descending; None if not computed.
    null_space : ndarray (k, n_params) or None
        Unit relations ``sum_i c_i Phi_i = 0`` between the regressor columns that hold over
        the whole run (singular values ``<= max(M, N) eps s_max``): the estimate never moves
        along them.  Empty ``(0, n_params)`` for an identifiable regression.
    remaining : ndarray (n_params,) or None
        The fraction of the initial error ``|theta - theta_0|`` left after the run, as the
        error dynamics predict from the regressor and the gains (exact for backward Euler on
        exact data): ``prod_k 1 / (1 + ts gamma_i rate_k)`` for the DREM family, the row
        norms of ``prod_k (I + ts Gamma Phi_k^T Phi_k)^{-1}`` for :class:`Gradient`, 0 or 1
        for :class:`AlgebraicLS` (solved or never solved); None if not computed.

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff import estimation as est
    >>> Phi = np.zeros((4, 2, 2)); Phi[:, 0, 0] = 1.0; Phi[2:, 1, 1] = 1.0
    >>> rep = est.GDREM(20.0).run(np.zeros((4, 2)), Phi, 0.5).report
    >>> rep.rank.tolist(), rep.adapted[:, 1].tolist()
    ([1, 1, 2, 2], [False, False, True, True])
    """

    t: np.ndarray
    rank: np.ndarray
    abs_det: np.ndarray
    adapted: np.ndarray
    rate: np.ndarray
    gain: np.ndarray
    ts: float
    rtol: float
    estimator: str = ""
    singular_values: np.ndarray | None = None
    null_space: np.ndarray | None = None
    remaining: np.ndarray | None = None

    @property
    def never_adapted(self) -> np.ndarray:
        """Parameters the estimator never updated, bool ``(n_params,)``.

        Examples
        --------
        >>> import numpy as np
        >>> from orthodiff import estimation as est
        >>> Phi = np.zeros((4, 2, 2)); Phi[:, 0, 0] = 1.0
        >>> est.excitation(Phi, 0.5).never_adapted.tolist()
        [False, True]
        """
        return ~self.adapted.any(axis=0)

    @property
    def not_adapted(self) -> np.ndarray:
        """Parameters the run did not determine, bool ``(n_params,)``: never updated,
        updated only in a combination with others that the stacked regressor cannot split
        (a relation in :attr:`null_space`), or updated too little (more than
        ``CONVERGED_FRACTION`` = 1 % of the initial error :attr:`remaining`), so their
        estimate is, or depends on, the initial value.

        Examples
        --------
        >>> import warnings
        >>> import numpy as np
        >>> from orthodiff import estimation as est
        >>> x = np.sin(np.arange(200) / 10)
        >>> phi = np.stack([x, x, np.ones(200)], axis=1)    # a duplicated regressor
        >>> with warnings.catch_warnings():
        ...     warnings.simplefilter("ignore", est.NotAdaptedWarning)
        ...     rep = est.Gradient(1.0).run(phi @ [1.0, 1.0, 2.0], phi, 0.1).report
        >>> rep.never_adapted.tolist(), rep.not_adapted.tolist()
        ([False, False, False], [True, True, False])
        """
        out = self.never_adapted
        if self.null_space is not None and self.null_space.shape[0]:
            out = out | (np.linalg.norm(self.null_space, axis=0) > 1e-2)
        if self.remaining is not None:
            out = out | (self.remaining > CONVERGED_FRACTION)
        return out

    def diagnostic(self, names=None) -> str | None:
        """Why parameters were not adapted (see :attr:`not_adapted`), or None if all were.

        Parameters
        ----------
        names : sequence of str, optional
            Labels of the parameters (default ``column 0``, ...).

        Returns
        -------
        str or None

        Examples
        --------
        >>> import warnings
        >>> import numpy as np
        >>> from orthodiff import estimation as est
        >>> with warnings.catch_warnings():
        ...     warnings.simplefilter("ignore", est.NotAdaptedWarning)
        ...     rep = est.GDREM(1.0).run(np.zeros((3, 2)), np.ones((3, 2, 2)), 0.1).report
        >>> print(rep.diagnostic(["a", "b"]))  # doctest: +ELLIPSIS
        GDREM never adapted 'a', 'b': no sample excited them enough ...
        """
        p = self.adapted.shape[1]
        names = None if names is None else _check_names(names, p)
        bad = self.not_adapted
        if not bad.any():
            return None
        never = np.flatnonzero(self.never_adapted)
        who = self.estimator or "the estimator"
        parts = []
        if never.size:
            labels = ", ".join(repr(_column_label(names, int(i))) for i in never)
            det = float(np.max(self.abs_det)) if self.abs_det.size else 0.0
            parts.append(
                f"{who} never adapted {labels}: no sample excited them enough (largest "
                f"numerical rank of Phi_k {int(self.rank.max()) if self.rank.size else 0} "
                f"of n_params={p}, largest |det Phi_k| {det:.3g}, rtol={self.rtol:g}), so "
                "they stay at their initial value"
            )
        if self.null_space is not None and self.null_space.shape[0]:
            rel = "; ".join(f"{_relation(v, names)} = 0" for v in self.null_space)
            inv = np.flatnonzero(_involved(self.null_space) & ~self.never_adapted)
            if inv.size:
                labels = ", ".join(repr(_column_label(names, int(i))) for i in inv)
                parts.append(
                    f"{who} adapted {labels} only in combination: the regressors satisfy "
                    f"{rel} over the whole run, so their estimates depend on the initial value"
                )
        if self.remaining is not None:
            slow = np.flatnonzero((self.remaining > CONVERGED_FRACTION) & ~self.never_adapted
                                  & ~_involved(self.null_space if self.null_space is not None
                                               else np.zeros((0, p))))
            if slow.size:
                left = ", ".join(f"{_column_label(names, int(i))!r} keeps up to "
                                 f"{100 * self.remaining[i]:.3g} %" for i in slow)
                parts.append(
                    f"{who} adapted too little: {left} of its initial error at the end (more "
                    f"than {100 * CONVERGED_FRACTION:g} %), so the estimates are still near the "
                    "initial value; raise the gain or record longer"
                )
                return "; ".join(parts)
        parts.append("remove a regressor, excite the system more, or extend the regression "
                     "differently (other delays or filters)")
        return "; ".join(parts)

    @property
    def integral(self) -> np.ndarray:
        """``int_0^{t_k} rate dt`` per parameter, ``(n, n_params)`` (rectangle rule matching
        backward Euler).

        Examples
        --------
        >>> import numpy as np
        >>> from orthodiff import estimation as est
        >>> Phi = np.ones((3, 1, 1))
        >>> est.ModifiedDREM(100.0, p=1).run(np.ones((3, 1)), Phi, 0.5).report.integral.ravel()
        array([0.5, 1. , 1.5])
        """
        return np.cumsum(self.rate, axis=0) * self.ts

    def predicted_error(self, e0, *, continuous: bool = False) -> np.ndarray:
        """Error trajectory that the decoupled dynamics predict from ``e0 = theta - theta_0``.

        Parameters
        ----------
        e0 : array_like (n_params,)
            Initial error ``theta - theta_0`` (true parameters minus the initial estimate).
        continuous : bool
            ``False`` (default) is exact for the backward-Euler scheme on exact data:
            ``e_k = e_0 prod_j 1 / (1 + ts gamma_i rate_j)``.  ``True`` gives the
            continuous-time ``e_0 exp(-gamma_i int rate)`` of Propositions 5.1 and 5.2.

        Returns
        -------
        ndarray (n, n_params)
            The predicted error after each sample.

        Raises
        ------
        ValueError
            For an estimator without decoupled error dynamics (rate NaN).

        Examples
        --------
        >>> import numpy as np
        >>> from orthodiff import estimation as est
        >>> Phi = np.ones((3, 1, 1))
        >>> res = est.ModifiedDREM(18.0, p=1).run(2.0 * np.ones((3, 1)), Phi, 0.5)
        >>> np.round(res.report.predicted_error([2.0]).ravel(), 12).tolist()
        [0.2, 0.02, 0.002]
        >>> np.round(2.0 - res.theta, 12).ravel().tolist()
        [0.2, 0.02, 0.002]
        """
        e0 = np.asarray(e0, dtype=np.float64)
        if np.all(np.isnan(self.rate)):
            raise ValueError(
                f"{self.estimator or 'this estimator'} has no decoupled error dynamics "
                "(rate is NaN); predicted_error applies to DREM, ModifiedDREM and GDREM"
            )
        if continuous:
            return e0 * np.exp(-self.gain * self.integral)
        return e0 * np.exp(-np.cumsum(np.log1p(self.ts * self.gain * self.rate), axis=0))

    def first_adapted(self) -> np.ndarray:
        """Time (s) at which each parameter is first adapted (NaN if never).

        Returns
        -------
        ndarray (n_params,)

        Examples
        --------
        >>> import numpy as np
        >>> from orthodiff import estimation as est
        >>> Phi = np.zeros((4, 2, 2)); Phi[:, 0, 0] = 1.0; Phi[2:, 1, 1] = 1.0
        >>> est.excitation(Phi, 0.5).first_adapted().tolist()
        [0.0, 1.0]
        """
        out = np.full(self.adapted.shape[1], np.nan)
        for i in range(self.adapted.shape[1]):
            idx = np.flatnonzero(self.adapted[:, i])
            if idx.size:
                out[i] = self.t[idx[0]]
        return out

    def intervals(self, i: int) -> list[tuple[float, float]]:
        """Time intervals ``[t_start, t_end]`` (s) over which parameter ``i`` is adapted.

        Parameters
        ----------
        i : int
            Parameter index.

        Returns
        -------
        list of (float, float)
            The first and last sample time of each run of adapted samples.

        Examples
        --------
        >>> import numpy as np
        >>> from orthodiff import estimation as est
        >>> Phi = np.zeros((6, 1, 1)); Phi[[1, 2, 4], 0, 0] = 1.0
        >>> est.excitation(Phi, 0.5).intervals(0)
        [(0.5, 1.0), (2.0, 2.0)]
        """
        a = self.adapted[:, i].astype(np.int8)
        edges = np.diff(np.concatenate([[0], a, [0]]))
        starts = np.flatnonzero(edges == 1)
        ends = np.flatnonzero(edges == -1) - 1
        return [(float(self.t[s]), float(self.t[e])) for s, e in zip(starts, ends)]

    def summary(self) -> str:
        """A short text table: per parameter, the adapted fraction, first time, rate integral.

        Returns
        -------
        str

        Examples
        --------
        >>> import numpy as np
        >>> from orthodiff import estimation as est
        >>> Phi = np.zeros((4, 2, 2)); Phi[:, 0, 0] = 1.0; Phi[2:, 1, 1] = 1.0
        >>> print(est.excitation(Phi, 0.5).summary())
        param adapted % first (s)   int rate
            0     100.0         0          2
            1      50.0         1          1
        rank: min 1, max 2; |det Phi|: max 1
        """
        lines = [f"{'param':>5} {'adapted %':>9} {'first (s)':>9} {'int rate':>10}"]
        integ = self.integral[-1] if self.rate.size else np.zeros(self.adapted.shape[1])
        first = self.first_adapted()
        for i in range(self.adapted.shape[1]):
            lines.append(
                f"{i:>5} {100 * self.adapted[:, i].mean():>9.1f} {first[i]:>9.4g} "
                f"{integ[i]:>10.4g}"
            )
        lines.append(
            f"rank: min {int(self.rank.min())}, max {int(self.rank.max())}; "
            f"|det Phi|: max {float(np.nanmax(self.abs_det)) if self.abs_det.size else 0:.4g}"
        )
        return "\n".join(lines)


def _toward(theta, cf, cnum, sol):
    """One backward-Euler step of ``de/dt = -rate e`` toward ``sol``: ``(theta + cnum) /
    (1 + cf)`` with ``cf = ts gamma rate >= 0`` and ``cnum = cf sol`` (as the law writes it).
    Where ``cf > 1`` it is ``(theta / cf + sol) / (1 / cf + 1)``, so a rate that overflows
    (``cf = inf``: ``|det Phi|^p`` beyond float64) gives ``sol`` instead of ``inf / inf``.
    Arrays broadcast."""
    # both forms are evaluated everywhere: the unused one may be inf / inf (invalid); the
    # divisions are by cf > 1 or 1 + cf >= 1, so nothing divides by zero or overflows here
    with np.errstate(invalid="ignore"):
        big = cf > 1.0
        inv = 1.0 / np.where(big, cf, 1.0)
        return np.where(big, (theta * inv + sol) / (inv + 1.0), (theta + cnum) / (1.0 + cf))


def _toward1(theta: float, cf: float, cnum: float, sol) -> float:
    """:func:`_toward` in Python floats; ``sol`` is called (only) where ``cf > 1``."""
    if cf > 1.0:
        inv = 1.0 / cf
        return (theta * inv + sol()) / (inv + 1.0)
    return (theta + cnum) / (1.0 + cf)


def _svd_rank_det(Phi: np.ndarray, finite: np.ndarray, rtol: float):
    n, m, p = Phi.shape
    rank = np.zeros(n, dtype=int)
    absdet = np.zeros(n)
    if finite.any():
        s = np.linalg.svd(Phi[finite], compute_uv=False)
        rank[finite] = numerical_rank(s, rtol)
        absdet[finite] = np.prod(s, axis=-1) if m >= p else 0.0
    return rank, absdet


# ---------------------------------------------------------------------------- result


def _array_use_deprecated(what: str) -> None:
    warn(f"{what} on the result of Estimator.run is deprecated (run returns an "
         "EstimatorResult, no longer the trajectory array); use result.theta",
         DeprecationWarning)


@dataclass(frozen=True, eq=False, repr=False)
class EstimatorResult:
    """The outcome of :meth:`Estimator.run`: the estimate after each sample and what the
    estimator saw.

    Parameters
    ----------
    theta : ndarray (n, n_params)
        The trajectory: ``theta[k]`` is the estimate after sample ``k``.
    report : ExcitationReport
        Rank, ``|det Phi|``, adapted parameters and rates at each sample.

    Notes
    -----
    *Array protocol.*  ``np.asarray(result)`` is ``result.theta`` (without a copy), so numpy
    functions and operations with numpy arrays take the result as its trajectory, e.g.
    ``np.testing.assert_allclose(result, ...)`` or ``theta_true - result``.

    *Deprecated.*  In orthodiff 0.1 ``run`` returned the trajectory array itself.  For one
    release, indexing (``result[-1]``), ``len``, iteration, ``shape``, ``ndim`` and the
    arithmetic operators of the result (``1 - result``, ``-result``, ...) still act on
    ``result.theta``, with a ``DeprecationWarning``.  Use ``result.theta`` or
    ``result.final``.

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff import estimation as est
    >>> phi = np.stack([np.ones(300), np.sin(np.arange(300) / 5)], axis=1)
    >>> res = est.Gradient(5.0).run(phi @ [1.0, -2.0], phi, 0.1)
    >>> res.theta.shape, np.round(res.final, 3).tolist()
    ((300, 2), [1.0, -2.0])
    >>> np.asarray(res) is res.theta
    True
    """

    theta: np.ndarray
    report: ExcitationReport

    @property
    def final(self) -> np.ndarray:
        """The last estimate ``theta[-1]`` (a copy), ``(n_params,)``.

        Examples
        --------
        >>> import numpy as np
        >>> from orthodiff import estimation as est
        >>> est.AlgebraicLS().run([2.0, 4.0], [[1.0], [2.0]], 0.1).final
        array([2.])
        """
        return self.theta[-1].copy()

    @property
    def t(self) -> np.ndarray:
        """Sample times ``k ts`` (s), ``(n,)``.

        Examples
        --------
        >>> from orthodiff import estimation as est
        >>> est.AlgebraicLS().run([2.0, 4.0], [[1.0], [2.0]], 0.1).t.tolist()
        [0.0, 0.1]
        """
        return self.report.t

    @property
    def ts(self) -> float:
        """Sampling period (s).

        Examples
        --------
        >>> from orthodiff import estimation as est
        >>> est.AlgebraicLS().run([2.0, 4.0], [[1.0], [2.0]], 0.1).ts
        0.1
        """
        return self.report.ts

    @property
    def estimator(self) -> str:
        """Name of the estimator that produced the result.

        Examples
        --------
        >>> from orthodiff import estimation as est
        >>> est.AlgebraicLS().run([2.0, 4.0], [[1.0], [2.0]], 0.1).estimator
        'AlgebraicLS'
        """
        return self.report.estimator

    @property
    def not_adapted(self) -> np.ndarray:
        """Parameters the run did not determine, bool ``(n_params,)``
        (:attr:`ExcitationReport.not_adapted`): their estimate is the initial value, or
        depends on it.

        Examples
        --------
        >>> from orthodiff import estimation as est
        >>> est.AlgebraicLS().run([2.0, 4.0], [[1.0], [2.0]], 0.1).not_adapted.tolist()
        [False]
        """
        return self.report.not_adapted

    def tail_mean(self, tail: int = 100) -> np.ndarray:
        """Mean of the last ``tail`` estimates (all of them if there are fewer), the thesis'
        (5.3.3) way of reading a converged estimate from a noisy trajectory.

        Parameters
        ----------
        tail : int >= 1
            Number of final samples averaged.

        Returns
        -------
        ndarray (n_params,)

        Examples
        --------
        >>> import numpy as np
        >>> from orthodiff import estimation as est
        >>> res = est.AlgebraicLS().run([1.0, 2.0, 4.0], [[1.0], [1.0], [1.0]], 0.1)
        >>> res.tail_mean(2).tolist(), res.tail_mean(10).tolist()
        ([3.0], [2.3333333333333335])
        """
        tail = check_int("tail", tail, 1)
        return self.theta[-min(tail, self.theta.shape[0]):].mean(axis=0)

    def __repr__(self) -> str:
        n, p = self.theta.shape
        final = np.array2string(self.theta[-1], precision=6)
        return f"EstimatorResult(estimator={self.estimator!r}, n={n}, n_params={p}, final={final})"

    # -- numpy interoperability ------------------------------------------------------------
    def __array__(self, dtype=None, copy=None):
        if copy:
            return np.array(self.theta, dtype=dtype, copy=True)
        if copy is False and dtype is not None and np.dtype(dtype) != self.theta.dtype:
            raise ValueError(f"the trajectory is {self.theta.dtype}: dtype={dtype!r} needs a copy")
        return np.asarray(self.theta, dtype=dtype)

    def __bool__(self) -> bool:
        return True  # a result, not an array (and no deprecated len() on the way)

    # -- deprecated array behavior (run returned the trajectory in 0.1) ------------------
    def __getitem__(self, key):
        _array_use_deprecated("indexing")
        return self.theta[key]

    def __len__(self) -> int:
        _array_use_deprecated("len()")
        return self.theta.shape[0]

    def __iter__(self):
        _array_use_deprecated("iteration")
        return iter(self.theta)

    @property
    def shape(self) -> tuple[int, ...]:
        """Deprecated: ``result.theta.shape``."""
        _array_use_deprecated(".shape")
        return self.theta.shape

    @property
    def ndim(self) -> int:
        """Deprecated: ``result.theta.ndim``."""
        _array_use_deprecated(".ndim")
        return self.theta.ndim


def _binary(op, reflected: bool):
    def method(self, other):
        _array_use_deprecated("arithmetic")
        if isinstance(other, EstimatorResult):
            other = other.theta
        return op(other, self.theta) if reflected else op(self.theta, other)
    return method


for _name, _op in (("add", operator.add), ("sub", operator.sub), ("mul", operator.mul),
                   ("truediv", operator.truediv), ("pow", operator.pow)):
    setattr(EstimatorResult, f"__{_name}__", _binary(_op, False))
    setattr(EstimatorResult, f"__r{_name}__", _binary(_op, True))


def _unary(op):
    def method(self):
        _array_use_deprecated("arithmetic")
        return op(self.theta)
    return method


EstimatorResult.__neg__ = _unary(operator.neg)
EstimatorResult.__pos__ = _unary(operator.pos)
EstimatorResult.__abs__ = _unary(operator.abs)
del _name, _op


# ---------------------------------------------------------------------------- base class


class Estimator:
    """Base class of the online estimators: state, validation, ``update``/``run``/``reset``.

    Subclasses implement ``_step(Y_k, Phi_k, ts) -> (theta, adapted, rate)``.

    Parameters
    ----------
    gain : float or array
        Adaptation gain(s) ``gamma_i`` (see each subclass).
    rtol : float in [0, 1)
        Relative rank tolerance (default 1e-9).

    Attributes
    ----------
    theta : ndarray (n_params,) or None
        The current estimate (None before the first sample or :meth:`reset`).
    gamma : ndarray or None
        The per-parameter gains (or the gain matrix) for the current ``n_params``.
    last_adapted : ndarray of bool (n_params,) or None
        Which parameters the last sample updated.

    Examples
    --------
    >>> from orthodiff import estimation as est
    >>> e = est.Gradient(2.0)
    >>> e.reset([0.0])
    >>> e.update(2.0, [1.0], 0.5)  # (0 + 0.5 * 2 * 1 * 2) / (1 + 0.5 * 2 * 1 * 1)
    array([1.])
    """

    name = "estimator"
    #: minimal relation between n_eq and n_params: "any", "square" or "tall"
    _shape_rule = "any"
    _allow_matrix_gain = False
    #: decoupled error dynamics de_i/dt = -gamma_i rate e_i (the DREM family)
    _decoupled = False
    #: run() warns (NotAdaptedWarning) about parameters it did not determine
    _warn_not_adapted = True

    def __init__(self, gain, *, rtol: float = DEFAULT_RTOL):
        self._gain_spec = _check_gain_spec(gain, self._allow_matrix_gain)
        self.rtol = _check_rtol(rtol)
        self.theta: np.ndarray | None = None
        self.gamma: np.ndarray | None = None
        self.last_adapted: np.ndarray | None = None
        self._report: ExcitationReport | None = None

    @property
    def report(self) -> ExcitationReport | None:
        """Deprecated: the :class:`ExcitationReport` of the last :meth:`run` (None before).

        Use ``result = est.run(...)`` and ``result.report``.
        """
        warn(f"{type(self).__name__}.report is deprecated; use the result of run: "
             "result = est.run(...); result.report", DeprecationWarning)
        return self._report

    # -- state -------------------------------------------------------------------------
    def reset(self, initial=None, n_params: int | None = None) -> None:
        """Start again from ``initial`` (default zeros; ``n_params`` needed without it).

        Parameters
        ----------
        initial : array_like (n_params,), optional
            Initial estimate.
        n_params : int, optional
            Number of parameters (checked against ``initial`` when both are given).

        Examples
        --------
        >>> from orthodiff import estimation as est
        >>> e = est.GDREM(1.0)
        >>> e.reset(n_params=2)
        >>> e.theta
        array([0., 0.])
        """
        if initial is None:
            if n_params is None:
                raise ValueError("reset needs initial=... or n_params=...")
            theta = np.zeros(int(n_params))
        else:
            theta = as_float_array("initial", initial).ravel().copy()
            if n_params is not None and theta.size != n_params:
                raise ValueError(
                    f"initial has {theta.size} entries but the regressor has "
                    f"n_params={n_params} parameters"
                )
            if not np.all(np.isfinite(theta)):
                raise ValueError(f"initial={initial!r} must be finite")
        if theta.size == 0:
            raise ValueError("n_params must be >= 1")
        self._setup_gain(theta.size)
        self.theta = theta
        self.last_adapted = np.zeros(theta.size, dtype=bool)

    def _setup_gain(self, n_params: int) -> None:
        self.gamma = _gain_for(self._gain_spec, n_params)

    @property
    def gain_diagonal(self) -> np.ndarray:
        """The per-parameter gains ``gamma_i`` (diagonal of a gain matrix), after
        :meth:`reset` or the first sample.

        Examples
        --------
        >>> from orthodiff import estimation as est
        >>> e = est.Gradient([[2.0, 0.5], [0.5, 3.0]])
        >>> e.reset(n_params=2)
        >>> e.gain_diagonal
        array([2., 3.])
        """
        g = self.gamma
        if g is None:
            raise ValueError("the gains are set by reset() or the first sample")
        return np.diag(g).copy() if g.ndim == 2 else g.copy()

    def _check_shape(self, m: int, p: int) -> None:
        if self._shape_rule == "square" and m != p:
            raise ValueError(
                f"{self.name} needs a square extended regressor: Phi has n_eq={m} equations "
                f"for n_params={p} parameters; extend the regression with {p - 1} more "
                "equations (extend_delay, extend_lti, extend_kreisselmeier, a bank of "
                "differentiators)"
            )
        if self._shape_rule == "tall" and m < p:
            raise ValueError(
                f"{self.name} needs at least as many equations as parameters: Phi has "
                f"n_eq={m} < n_params={p}; extend the regression (extend_delay, ...)"
            )

    # -- one sample ----------------------------------------------------------------------
    def update(self, Y, Phi, ts: float) -> np.ndarray:
        """Consume one sample; return the new estimate (a copy).

        Parameters
        ----------
        Y : array_like (n_eq,) or float
            Left-hand sides of the sample (a scalar for ``n_eq = 1``).
        Phi : array_like (n_eq, n_params) or (n_params,)
            Regressor of the sample (``(n_params,)`` for ``n_eq = 1``).
        ts : float
            Sampling period (s).

        Returns
        -------
        ndarray (n_params,)
            The estimate after the sample.  The first call without :meth:`reset` starts
            from zeros.  A non-finite sample raises ``ValueError`` (skip it instead of
            updating).

        Examples
        --------
        >>> from orthodiff import estimation as est
        >>> e = est.AlgebraicLS()
        >>> e.update([3.0, 1.0], [[1.0, 1.0], [1.0, -1.0]], 0.1)
        array([2., 1.])
        """
        fast = self._fast_update(Y, Phi, ts)
        if fast is not None:
            return fast
        ts = _check_ts(ts)
        self._ts_ok = ts
        Yk = np.atleast_1d(as_float_array("Y", Y))
        Phik = as_float_array("Phi", Phi)
        if Phik.ndim == 1:
            Phik = Phik[None, :]
        if Yk.ndim != 1 or Phik.ndim != 2 or Phik.shape[0] != Yk.shape[0]:
            raise ValueError(
                f"one sample needs Y (n_eq,) and Phi (n_eq, n_params); got Y {Yk.shape} and "
                f"Phi {Phik.shape}"
            )
        if self.theta is None:
            self.reset(n_params=Phik.shape[1])
        if Phik.shape[1] != self.theta.size:
            raise ValueError(
                f"Phi has {Phik.shape[1]} columns but the estimator tracks "
                f"{self.theta.size} parameters"
            )
        self._check_shape(*Phik.shape)
        if not (np.all(np.isfinite(Yk)) and np.all(np.isfinite(Phik))):
            raise ValueError("Y or Phi contains NaN or inf; skip the sample instead of updating")
        theta, adapted, _ = self._step(Yk, Phik, ts)
        self.theta = theta
        self.last_adapted = adapted
        return theta.copy()

    _ts_ok = None  # the last sampling period update() validated

    def _fast_update(self, Y, Phi, ts):
        """:meth:`update` for the common online case, in Python floats: two parameters, a
        float64 regressor array of the right shape, finite values and a sampling period that
        was validated before.  None (the general path, which validates and explains) for
        anything else.  Agrees with the general path to rounding (tests/test_fast_paths.py)."""
        theta = self.theta
        if (theta is None or type(Phi) is not np.ndarray or Phi.dtype != np.float64
                or not (type(ts) is float and ts == self._ts_ok)):
            return None
        if theta.size != 2:
            return self._fast_update_arrays(Y, Phi, ts)
        if Phi.ndim == 1:
            if Phi.shape[0] != 2:
                return None
            rows = [Phi.tolist()]
        elif Phi.ndim == 2 and Phi.shape[1] == 2:
            rows = Phi.tolist()
        else:
            return None
        m = len(rows)
        if type(Y) in (float, np.float64):
            y = [float(Y)]
        elif type(Y) is np.ndarray and Y.dtype == np.float64 and Y.size == m and Y.ndim <= 1:
            y = Y.tolist() if Y.ndim else [Y.item()]
        else:
            return None
        if m != len(y) or (self._shape_rule == "square" and m != 2) or (
                self._shape_rule == "tall" and m < 2):
            return None
        total = sum(y)
        size = 0.0
        for r in rows:
            total += r[0] + r[1]
            size += abs(r[0]) + abs(r[1])
        if not math.isfinite(total):
            return None  # NaN, inf or an overflow: the general path says which
        if not (size == 0.0 or _FAST_SIZE[0] < size < _FAST_SIZE[1]):
            return None  # the laws' squares and fourth powers of Phi would under/overflow
        try:
            step = self._step2(rows, y, ts, theta.tolist())
        except (OverflowError, ZeroDivisionError):
            return None
        if step is None:
            return None
        new, adapted = step
        self.theta = np.array(new)
        self.last_adapted = np.array(adapted)
        return np.array(new)

    def _fast_update_arrays(self, Y, Phi, ts):
        """More than two parameters: the law on the arrays as given (float64 of the right
        shapes, finite), without the conversions of the general path; None otherwise."""
        p = self.theta.size
        Phik = Phi[None, :] if Phi.ndim == 1 else Phi
        if type(Y) is np.ndarray and Y.dtype == np.float64 and Y.ndim == 1:
            Yk = Y
        elif type(Y) in (float, np.float64):
            Yk = np.array([float(Y)])
        else:
            return None
        m = Yk.shape[0]
        if Phik.shape != (m, p) or (self._shape_rule == "square" and m != p) or (
                self._shape_rule == "tall" and m < p):
            return None
        if not math.isfinite(float(Yk.sum()) + float(Phik.sum())):
            return None
        theta, adapted, _ = self._step(Yk, Phik, ts)
        self.theta = theta
        self.last_adapted = adapted
        return theta.copy()

    def _step2(self, rows, y, ts, theta):
        """The law for two parameters in Python floats: ``(theta, adapted)`` or None."""
        return None

    # -- whole arrays ----------------------------------------------------------------------
    def run(self, Y, Phi, ts: float, initial=None, *,
            nan_policy: str = "raise", names=None) -> EstimatorResult:
        """Estimate over whole arrays, starting from ``initial``.

        Parameters
        ----------
        Y : array_like (n, n_eq)
            Left-hand sides.
        Phi : array_like (n, n_eq, n_params)
            Regressors.  A plain regression ``y`` ``(n,)``, ``phi`` ``(n, n_params)`` is
            taken as ``n_eq = 1``.
        ts : float
            Sampling period (s).
        initial : array_like (n_params,), optional
            Initial estimate (default zeros).
        nan_policy : {"raise", "omit"}
            ``"omit"`` leaves samples where ``Y`` or ``Phi`` is not finite (e.g. a FIR
            warm-up) out of the update, so the estimate is held there; ``"raise"`` refuses
            them.  ``"skip"`` is a deprecated alias of ``"omit"``.
        names : sequence of str, optional
            Labels of the parameters, used in the :class:`NotAdaptedWarning`.

        Returns
        -------
        EstimatorResult
            ``theta`` the estimate after each sample ``(n, n_params)``, ``final`` the last
            one, ``report`` an :class:`ExcitationReport`.  ``np.asarray(result)`` is the
            trajectory.  The estimator's state (``theta``) is left at the last estimate.

        Warns
        -----
        NotAdaptedWarning
            If parameters were never adapted, or only in a combination the regressor cannot
            split (``result.not_adapted`` says which; ``result.report.diagnostic()`` why).

        Examples
        --------
        >>> import numpy as np
        >>> from orthodiff import estimation as est
        >>> Y = np.array([[3.0, np.nan], [3.0, 1.0]])
        >>> Phi = np.array([[[1.0, 1.0], [1.0, -1.0]]] * 2)
        >>> res = est.AlgebraicLS().run(Y, Phi, 0.1, nan_policy="omit")
        >>> np.round(res.theta, 12).tolist(), res.report.adapted[:, 0].tolist()
        ([[0.0, 0.0], [2.0, 1.0]], [False, True])
        """
        nan_policy = _check_nan_policy(nan_policy)
        ts = _check_ts(ts)
        Y, Phi = as_regression(Y, Phi)
        n, m, p = Phi.shape
        names = _check_names(names, p)
        self._check_shape(m, p)
        finite = _finite_rows(Y, Phi)
        if nan_policy == "raise" and not finite.all():
            raise _nan_error(int(np.flatnonzero(~finite)[0]))
        if not finite.any():
            raise ValueError("Y or Phi is not finite at any sample; nothing to estimate from")
        self.reset(initial, n_params=p)
        rank, absdet = _svd_rank_det(Phi, finite, self.rtol)
        self._check_excitation(rank, p)
        traj, adapted, rate = self._run(Y, Phi, ts, finite)
        _, s_st, _, null = _identifiability(Phi[finite].reshape(-1, p), None)
        report = ExcitationReport(
            t=np.arange(n) * ts, rank=rank, abs_det=absdet, adapted=adapted, rate=rate,
            gain=self.gain_diagonal, ts=ts, rtol=self.rtol, estimator=self.name,
            singular_values=s_st, null_space=null,
            remaining=self._remaining(Phi[finite], adapted, rate, ts),
        )
        self._report = report
        if self._warn_not_adapted:
            msg = report.diagnostic(names)
            if msg is not None:
                warn(msg, NotAdaptedWarning)
        return EstimatorResult(theta=traj, report=report)

    def _check_excitation(self, rank: np.ndarray, p: int) -> None:
        if rank.max() == 0:
            raise ValueError(
                "Phi is zero (rank 0) at every sample: nothing can be estimated from this "
                "regressor"
            )

    def _remaining(self, Phi, adapted, rate, ts) -> np.ndarray | None:
        """The fraction of the initial error left after the run (see ExcitationReport)."""
        if self._decoupled:
            g = self.gain_diagonal
            return np.exp(-np.sum(np.log1p(ts * g * rate), axis=0))
        return None

    def _rates(self, n: int, p: int) -> np.ndarray:
        """Rates before the run: 0 (held estimate) for decoupled dynamics, else NaN."""
        return np.zeros((n, p)) if self._decoupled else np.full((n, p), np.nan)

    def _run(self, Y, Phi, ts, finite):
        n, m, p = Phi.shape
        traj = np.empty((n, p))
        adapted = np.zeros((n, p), dtype=bool)
        rate = self._rates(n, p)
        for k in range(n):
            if finite[k]:
                self.theta, adapted[k], rate[k] = self._step(Y[k], Phi[k], ts)
            traj[k] = self.theta
        self.last_adapted = adapted[-1].copy()
        return traj, adapted, rate

    def _step(self, Yk, Phik, ts):  # pragma: no cover - abstract
        raise NotImplementedError

    def __repr__(self) -> str:
        g = self._gain_spec
        gs = repr(float(g)) if g.ndim == 0 else np.array2string(g, precision=4)
        return f"{type(self).__name__}(gain={gs}{self._repr_extra()})"

    def _repr_extra(self) -> str:
        return ""


# ---------------------------------------------------------------------------- gradient


class Gradient(Estimator):
    """Gradient-descent estimator (5.2): ``d theta/dt = Gamma Phi^T (Y - Phi theta)``.

    With ``n_eq = 1`` this is (5.2); with an extended regressor it is the gradient of
    ``|Y - Phi theta|^2 / 2`` (Kreisselmeier's estimator when combined with
    :func:`extend_kreisselmeier`).  Converges exponentially iff ``phi`` is persistently
    exciting; ``|e|`` is non-increasing (5.4) for ``Gamma = gamma I``.

    Parameters
    ----------
    gain : float, array (n_params,) or array (n_params, n_params)
        ``Gamma``: a scalar, per-parameter gains, or a symmetric positive-definite matrix.
    rtol : float in [0, 1)
        Relative rank tolerance of the excitation report (default 1e-9); the law itself
        needs no rank decision.

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff import estimation as est
    >>> t = np.arange(0, 20, 1e-2)
    >>> phi = np.stack([np.sin(t), np.cos(2 * t)], axis=1)
    >>> y = phi @ [1.5, -0.5]
    >>> res = est.Gradient(5.0).run(y[:, None], phi[:, None, :], 1e-2)
    >>> np.round(res.final, 4).tolist()
    [1.5, -0.5]
    """

    name = "Gradient"
    _allow_matrix_gain = True

    def _remaining(self, Phi, adapted, rate, ts):
        # e_k = (I + ts Gamma Phi_k^T Phi_k)^{-1} e_{k-1}: the ordered product by pairs
        p = Phi.shape[2]
        G = self.gamma if self.gamma.ndim == 2 else np.diag(self.gamma)
        if Phi.shape[0] == 0:
            return np.ones(p)
        A = np.einsum("kji,kjl->kil", Phi, Phi)
        B = np.linalg.inv(np.eye(p) + ts * np.einsum("ij,kjl->kil", G, A))
        while B.shape[0] > 1:
            if B.shape[0] % 2:
                B = np.concatenate([B, np.eye(p)[None]], axis=0)
            B = B[1::2] @ B[0::2]  # the later factor on the left
        return np.linalg.norm(B[0], axis=1)

    def _step2(self, rows, y, ts, theta):
        g = self.gamma
        if g.ndim == 2:
            (g00, g01), (g10, g11) = g.tolist()
        else:
            (g00, g11), g01, g10 = g.tolist(), 0.0, 0.0
        if len(rows) == 1:
            # one equation: the push-through form theta + ts G phi e / (1 + ts phi^T G phi)
            # (the 2 x 2 determinant below cancels catastrophically for a large ts G |phi|^2)
            (p0, p1), = rows
            gp0, gp1 = g00 * p0 + g01 * p1, g10 * p0 + g11 * p1
            den = 1.0 + ts * (p0 * gp0 + p1 * gp1)
            if not den > 0.0:
                return None
            e = ts * (y[0] - p0 * theta[0] - p1 * theta[1]) / den
            return ([theta[0] + gp0 * e, theta[1] + gp1 * e],
                    [gp0 * p0 != 0.0 or gp0 * p1 != 0.0, gp1 * p0 != 0.0 or gp1 * p1 != 0.0])
        s00 = s01 = s11 = t0 = t1 = 0.0
        for (p0, p1), yk in zip(rows, y):
            s00 += p0 * p0
            s01 += p0 * p1
            s11 += p1 * p1
            t0 += p0 * yk
            t1 += p1 * yk
        a00, a01 = g00 * s00 + g01 * s01, g00 * s01 + g01 * s11
        a10, a11 = g10 * s00 + g11 * s01, g10 * s01 + g11 * s11
        r0 = theta[0] + ts * (g00 * t0 + g01 * t1)
        r1 = theta[1] + ts * (g10 * t0 + g11 * t1)
        m00, m01, m10, m11 = 1.0 + ts * a00, ts * a01, ts * a10, 1.0 + ts * a11
        det = m00 * m11 - m01 * m10
        if not det > 0.0:  # I + ts Gamma Phi^T Phi has a positive determinant
            return None
        return ([(r0 * m11 - m01 * r1) / det, (m00 * r1 - m10 * r0) / det],
                [a00 != 0.0 or a01 != 0.0, a10 != 0.0 or a11 != 0.0])

    def _step(self, Yk, Phik, ts):
        G = self.gamma if self.gamma.ndim == 2 else np.diag(self.gamma)
        A = G @ (Phik.T @ Phik)
        b = G @ (Phik.T @ Yk)
        p = A.shape[0]
        m = Phik.shape[0]
        if m < p:
            # push-through form of (I + ts G Phi^T Phi)^-1: an m x m system, so a large
            # ts gamma |Phi|^2 (rank-deficient A of huge norm) is neither singular nor loses
            # the components of theta that Phi does not see
            GPt = G @ Phik.T
            S = np.eye(m) + ts * (Phik @ GPt)
            theta = self.theta + ts * (GPt @ np.linalg.solve(S, Yk - Phik @ self.theta))
        else:
            theta = np.linalg.solve(np.eye(p) + ts * A, self.theta + ts * b)
        adapted = np.any(A != 0.0, axis=1)
        return theta, adapted, np.full(p, np.nan)


# ---------------------------------------------------------------------------- DREM family


class ModifiedDREM(Estimator):
    """First modification of DREM (5.12)-(5.13): ``L = |det Phi|^p Gamma Phi^{-1}``.

    The errors obey ``de_i/dt = -gamma_i |det Phi|^p e_i``: each converges to zero iff
    ``det Phi`` is not in ``L_p`` (Proposition 5.1).  ``p = 2`` is standard DREM.

    ``f_p Phi^{-1} Y`` is computed as ``sign(det) |det|^(p-1) adj(Phi) Y`` with the SVD
    adjugate, so it stays bounded as ``Phi`` becomes singular for ``p >= 1``.  ``L = 0``
    (no adaptation) where ``Phi`` is numerically singular: smallest singular value
    ``<= rtol *`` largest.

    Parameters
    ----------
    gain : float or array (n_params,)
        ``Gamma = diag(gamma_i)``.
    p : float > 0
        Exponent of ``|det Phi|``.
    rtol : float in [0, 1)
        Relative rank tolerance (default 1e-9).

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff import estimation as est
    >>> t = np.arange(0, 10, 1e-2)
    >>> y, phi = np.sin(t) + 2 * np.cos(t), np.stack([np.sin(t), np.cos(t)], axis=1)
    >>> Y, Phi = est.extend_delay(y, phi, delays=[50])
    >>> res = est.ModifiedDREM(10.0, p=1).run(Y, Phi, 1e-2)
    >>> np.round(res.final, 6).tolist()
    [1.0, 2.0]
    """

    name = "ModifiedDREM"
    _shape_rule = "square"
    _decoupled = True

    def __init__(self, gain, p: float = 1.0, *, rtol: float = DEFAULT_RTOL):
        super().__init__(gain, rtol=rtol)
        self.p = _check_p(p)

    def _repr_extra(self) -> str:
        return f", p={self.p!r}"

    def _coefficients(self, adj, det, s):
        """(w, f) with w = f/det and f = |det|^p (inf where it overflows); zero where
        singular by rtol."""
        singular = (s[..., -1] <= self.rtol * s[..., 0]) | (det == 0.0)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            a = np.abs(det)
            f = np.where(singular, 0.0, a**self.p)
            w = np.where(singular, 0.0, np.sign(det) * a ** (self.p - 1.0))
        return w, f

    def _step(self, Yk, Phik, ts):
        adj, det, s = adjugate(Phik, return_singular_values=True)
        w, f = self._coefficients(adj, det, s)
        return self._combine(adj @ Yk, float(w), float(f), float(det), ts)

    def _coefficients2(self, det, a, b, c, d):
        """``_coefficients`` of a 2 x 2 regressor [[a, b], [c, d]] in Python floats (an
        OverflowError of the power sends the sample to the general path)."""
        top = 0.5 * (math.hypot(a + d, b - c) + math.hypot(a - d, b + c))  # largest s.v.
        if det == 0.0 or abs(det) <= self.rtol * top * top:  # s_min = |det| / s_max
            return 0.0, 0.0
        ad = abs(det)
        return math.copysign(ad ** (self.p - 1.0), det), ad**self.p

    def _step2(self, rows, y, ts, theta):
        (a, b), (c, d) = rows
        det = a * d - b * c
        w, f = self._coefficients2(det, a, b, c, d)
        g0, g1 = self.gamma.tolist()
        adj0, adj1 = d * y[0] - b * y[1], a * y[1] - c * y[0]
        return ([_toward1(theta[0], ts * g0 * f, ts * g0 * w * adj0, lambda: adj0 / det),
                 _toward1(theta[1], ts * g1 * f, ts * g1 * w * adj1, lambda: adj1 / det)],
                [f > 0.0] * 2)

    def _combine(self, adjY, w, f, det, ts):
        g = self.gamma
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            theta = _toward(self.theta, ts * g * f, ts * g * w * adjY, adjY / det)
        p = g.size
        return theta, np.full(p, f > 0.0), np.full(p, f)

    def _run(self, Y, Phi, ts, finite):
        n, m, p = Phi.shape
        traj = np.empty((n, p))
        adapted = np.zeros((n, p), dtype=bool)
        rate = self._rates(n, p)
        idx = np.flatnonzero(finite)
        adj, det, s = adjugate(Phi[idx], return_singular_values=True)
        adjY = np.einsum("kij,kj->ki", adj, Y[idx])
        w, f = self._coefficients(adj, det, s)
        pos = np.full(n, -1)
        pos[idx] = np.arange(idx.size)
        for k in range(n):
            j = pos[k]
            if j >= 0:
                self.theta, adapted[k], rate[k] = self._combine(adjY[j], w[j], f[j], det[j],
                                                                ts)
            traj[k] = self.theta
        self.last_adapted = adapted[-1].copy()
        return traj, adapted, rate

    def _check_excitation(self, rank, p):
        if rank.max() < p:
            raise IdentifiabilityError(
                f"Phi is singular at every sample (largest numerical rank {int(rank.max())} < "
                f"n_params={p}): the regressor extension generates no independent equations "
                f"and {self.name} would never adapt; choose other delays/filters or use GDREM"
            )


class DREM(ModifiedDREM):
    """Standard DREM (5.6)-(5.7) of Aranovskiy et al. (2017).

    ``calY = adj(Phi) Y``, ``Delta = det Phi``, and per parameter
    ``d theta_i/dt = gamma_i Delta (calY_i - Delta theta_i)``.  The errors obey
    ``de_i/dt = -gamma_i Delta^2 e_i``: convergence iff ``Delta`` is not square integrable.
    Equal to ``ModifiedDREM(gain, p=2, rtol=0)``.

    Parameters
    ----------
    gain : float or array (n_params,)
        ``Gamma = diag(gamma_i)``.
    rtol : float in [0, 1)
        Relative rank tolerance of the excitation report (default 1e-9); (5.7) itself needs
        no rank decision.

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff import estimation as est
    >>> t = np.arange(0, 10, 1e-2)
    >>> y, phi = np.sin(t) + 2 * np.cos(t), np.stack([np.sin(t), np.cos(t)], axis=1)
    >>> Y, Phi = est.extend_delay(y, phi, delays=[50])
    >>> np.round(est.DREM(10.0).run(Y, Phi, 1e-2).final, 6).tolist()
    [1.0, 2.0]
    """

    name = "DREM"

    def __init__(self, gain, *, rtol: float = DEFAULT_RTOL):
        # rtol only enters the excitation report: (5.7) needs no rank decision
        super().__init__(gain, p=2.0, rtol=rtol)

    def _repr_extra(self) -> str:
        return ""

    def _coefficients(self, adj, det, s):
        with np.errstate(over="ignore"):  # Delta^2 = inf: the step's limit (see _toward)
            return det, det * det  # (5.7): theta' = gamma Delta (adjY - Delta theta)

    def _coefficients2(self, det, a, b, c, d):
        return det, det * det


class GDREM(Estimator):
    """Generalized DREM (second modification, (5.14)-(5.15)) with pivoted QR.

    At each sample ``Phi Pi = Q R``; ``kappa`` = number of ``|R_ii| > rtol |R_00|``.  If
    ``kappa = n`` or (``kappa > 0`` and ``R_2 = 0``, i.e. every entry of ``R_2`` is at most
    ``rtol |R_00|`` in modulus), the excited parameters (columns ``Pi[:kappa]``) are adapted
    with ``de_i/dt = -gamma_i |det R_1|^p e_i`` and the others are held constant; otherwise
    nothing is adapted.  At full rank the gain equals that of :class:`ModifiedDREM`.

    Parameters
    ----------
    gain : float or array (n_params,)
        ``Gamma = diag(gamma_i)``.
    p : float > 0
        Exponent of ``|det R_1|``.
    rtol : float in [0, 1)
        Relative rank tolerance on the diagonal of ``R`` (default 1e-9; raise it for noisy
        regressors whose lost directions are buried in noise, e.g. 1e-6 relative to the
        noise-to-signal ratio).

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff import estimation as est
    >>> t = np.arange(0, 6, 1e-3)
    >>> phi = np.stack([1 / (t + 1), (t > 1.75).astype(float)], axis=1)
    >>> Y, Phi = est.extend_delay(phi @ [1.0, 1.0], phi, delays=[500])
    >>> theta = est.GDREM(30.0, p=1).run(Y, Phi, 1e-3).theta
    >>> bool(theta[1700, 1] == 0.0 and theta[1700, 0] > 0.99)
    True
    >>> np.round(theta[-1], 3).tolist()
    [1.0, 1.0]
    """

    name = "GDREM"
    _shape_rule = "tall"
    _decoupled = True

    def __init__(self, gain, p: float = 1.0, *, rtol: float = DEFAULT_RTOL):
        super().__init__(gain, rtol=rtol)
        self.p = _check_p(p)

    def _repr_extra(self) -> str:
        return f", p={self.p!r}, rtol={self.rtol!r}"

    def _step2(self, rows, y, ts, theta):
        n0, n1, r01, sol, piv = two_columns(rows, y, pivot=True)
        rt = self.rtol
        kappa = (n0 > 0.0) + (n0 > 0.0 and n1 > rt * n0)
        if kappa == 0 or (kappa == 1 and abs(r01) > rt * n0):
            return theta, [False, False]
        r1 = (n0 * n1 if kappa == 2 else n0) ** self.p
        g = self.gamma.tolist()
        new = list(theta)
        adapted = [False, False]
        ex = piv if kappa == 2 else piv[:1]
        sol = sol if kappa == 2 else [sol[2]]
        for i, v in zip(ex, sol):
            new[i] = _toward1(theta[i], ts * g[i] * r1, ts * g[i] * r1 * v, lambda v=v: v)
            adapted[i] = r1 > 0.0
        return new, adapted

    def _step(self, Yk, Phik, ts):
        p = Phik.shape[1]
        kappa, piv, diag, r2max, sol = pivoted_qr_solve(Phik, Yk, self.rtol)
        adapted = np.zeros(p, dtype=bool)
        rate = np.zeros(p)
        if kappa == 0:
            return self.theta, adapted, rate
        if kappa < p and r2max > self.rtol * diag[0]:
            return self.theta, adapted, rate  # R_2 != 0: K = 0 (5.15b)
        with np.errstate(over="ignore"):  # |det R_1|^p = inf: the step's limit (_toward)
            r1 = float(np.prod(diag[:kappa]) ** self.p)
            ex = piv[:kappa]
            theta = self.theta.copy()
            g = self.gamma[ex]
            theta[ex] = _toward(theta[ex], ts * g * r1, ts * g * r1 * sol, sol)
        adapted[ex] = r1 > 0.0
        rate[ex] = r1
        return theta, adapted, rate


# ---------------------------------------------------------------------------- algebraic


class AlgebraicLS(Estimator):
    """Algebraic approach (5.20): at each sample the least-squares solution of
    ``Y_k = Phi_k theta`` by SVD (``N_eq >= n_params`` equations).

    Finite-time: on exact data the estimate is exact from the first sample whose ``Phi`` has
    full numerical rank (singular values ``> rtol *`` the largest); before that, and
    wherever ``Phi`` is rank deficient, the previous estimate is held.

    Parameters
    ----------
    rtol : float in [0, 1)
        Relative rank tolerance (default 1e-9).

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff import estimation as est
    >>> t = np.arange(0, 1, 1e-2)
    >>> y, phi = 3 * np.sin(t) - np.cos(t), np.stack([np.sin(t), np.cos(t)], axis=1)
    >>> Y, Phi = est.extend_delay(y, phi, delays=[5, 10])
    >>> np.round(est.AlgebraicLS().run(Y, Phi, 1e-2).theta[10], 9).tolist()
    [3.0, -1.0]
    """

    name = "AlgebraicLS"
    _shape_rule = "tall"

    def _remaining(self, Phi, adapted, rate, ts):
        return np.where(adapted.any(axis=0), 0.0, 1.0)  # finite time: solved or not

    def __init__(self, *, rtol: float = DEFAULT_RTOL):
        super().__init__(1.0, rtol=rtol)

    def __repr__(self) -> str:
        return f"AlgebraicLS(rtol={self.rtol!r})"

    def _solve(self, Phik, Yk):
        U, s, Vt = np.linalg.svd(Phik, full_matrices=False)
        p = Phik.shape[-1]
        ok = numerical_rank(s, self.rtol) == p
        with np.errstate(divide="ignore", invalid="ignore"):
            c = np.einsum("...ji,...j->...i", U, Yk) / s
        sol = np.einsum("...ij,...i->...j", Vt, c)
        return sol, ok

    def _step2(self, rows, y, ts, theta):
        n0, n1, r01, sol, _ = two_columns(rows, y, pivot=False)
        # singular values: s0 s1 = n0 n1 (the area of the columns), s0^2 + s1^2 = |Phi|_F^2
        fro = n0 * n0 + n1 * n1 + r01 * r01
        area = n0 * n1
        s0 = math.sqrt(0.5 * (fro + math.sqrt(max(fro * fro - 4.0 * area * area, 0.0))))
        ok = s0 > 0.0 and area / s0 > self.rtol * s0
        return (sol[:2] if ok else theta), [ok, ok]

    def _step(self, Yk, Phik, ts):
        sol, ok = self._solve(Phik, Yk)
        p = Phik.shape[1]
        theta = sol if ok else self.theta
        return theta, np.full(p, bool(ok)), np.full(p, np.nan)

    def _run(self, Y, Phi, ts, finite):
        n, m, p = Phi.shape
        sol = np.full((n, p), np.nan)
        ok = np.zeros(n, dtype=bool)
        idx = np.flatnonzero(finite)
        sol[idx], ok[idx] = self._solve(Phi[idx], Y[idx])
        traj = np.empty((n, p))
        cur = self.theta
        for k in range(n):  # hold the last full-rank solution
            if ok[k]:
                cur = sol[k]
            traj[k] = cur
        self.theta = traj[-1].copy()
        adapted = np.repeat(ok[:, None], p, axis=1)
        self.last_adapted = adapted[-1].copy()
        return traj, adapted, np.full((n, p), np.nan)

    def _check_excitation(self, rank, p):
        if rank.max() < p:
            raise IdentifiabilityError(
                f"Phi is rank deficient at every sample (largest numerical rank "
                f"{int(rank.max())} < n_params={p}): the equations never determine theta"
            )


# ---------------------------------------------------------------------------- utilities


def excitation(Phi, ts: float, *, p: float = 1.0, rtol: float = DEFAULT_RTOL) -> ExcitationReport:
    """Excitation report of an extended regressor ``Phi`` ``(n, n_eq, n_params)``.

    ``rank`` and ``abs_det`` from the SVD; ``adapted`` and ``rate`` are what gDREM (pivoted
    QR, exponent ``p``, unit gains) would do: which parameters are excited at each sample.
    Non-finite samples are omitted (rank 0, nothing adapted, rate 0).

    Parameters
    ----------
    Phi : array_like (n, n_eq, n_params)
        Extended regressor.
    ts : float
        Sampling period (s).
    p : float > 0
        Exponent of ``|det R_1|`` in the rates.
    rtol : float in [0, 1)
        Relative rank tolerance (default 1e-9).

    Returns
    -------
    ExcitationReport

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff import estimation as est
    >>> Phi = np.zeros((4, 2, 2)); Phi[:, 0, 0] = 1.0; Phi[2:, 1, 1] = 1.0
    >>> rep = est.excitation(Phi, 0.1)
    >>> rep.rank.tolist(), rep.adapted[:, 1].tolist()
    ([1, 1, 2, 2], [False, False, True, True])
    """
    Phi = as_float_array("Phi", Phi)
    if Phi.ndim != 3:
        raise ValueError(f"Phi has shape {Phi.shape}; expected (n, n_eq, n_params)")
    est = GDREM(1.0, p=p, rtol=rtol)
    est._warn_not_adapted = False  # a report of the excitation, not an estimate
    return est.run(np.zeros(Phi.shape[:2]), Phi, ts, nan_policy="omit").report


def least_squares(Y, Phi, *, nan_policy: str = "omit", rcond: float | None = None,
                  names=None) -> np.ndarray:
    """Offline least squares over all samples: ``argmin sum_k |Y_k - Phi_k theta|^2``.

    Stacks every equation of every sample, scales the columns to unit norm and solves by SVD.
    A rank-deficient stacked regressor is an error (:class:`IdentifiabilityError`): the rank
    counts the singular values above ``max(M, N) * eps * s_max`` (numpy's ``matrix_rank``
    rule for an ``(M, N)`` matrix), not above machine epsilon, so a duplicated regressor is
    refused instead of splitting its parameter into two huge opposite values.

    Parameters
    ----------
    Y : array_like (n, n_eq) or (n,)
        Left-hand sides.
    Phi : array_like (n, n_eq, n_params) or (n, n_params)
        Regressors (see :func:`as_regression`).
    nan_policy : {"omit", "raise"}
        ``"omit"`` (default) drops samples with non-finite entries (FIR warm-up);
        ``"raise"`` refuses them.
    rcond : float, optional
        Relative cut-off for small singular values instead of ``max(M, N) * eps``.
    names : sequence of str, optional
        Labels of the regressor columns, used in the error message.

    Returns
    -------
    ndarray (n_params,)
        The estimate.

    Raises
    ------
    IdentifiabilityError
        If the parameters are not identifiable (too few equations, a zero column, rank
        deficiency); the message names the regressors and the singular values.

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff import estimation as est
    >>> phi = np.random.default_rng(0).normal(size=(50, 3))
    >>> np.round(est.least_squares(phi @ [1.0, -2.0, 0.5], phi), 9).tolist()
    [1.0, -2.0, 0.5]
    """
    check_choice("nan_policy", nan_policy, NAN_POLICIES)
    Y, Phi = as_regression(Y, Phi)
    finite = _finite_rows(Y, Phi)
    if nan_policy == "raise" and not finite.all():
        raise _nan_error(int(np.flatnonzero(~finite)[0]))
    A = Phi[finite].reshape(-1, Phi.shape[2])
    b = Y[finite].reshape(-1)
    names = _check_names(names, A.shape[1])
    _check_stacked(A, names, rcond)
    scale = np.linalg.norm(A, axis=0)
    sol, *_ = np.linalg.lstsq(A / scale, b, rcond=None)
    return sol / scale
