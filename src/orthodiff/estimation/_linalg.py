"""Small, numerically careful linear-algebra kernels used by the estimators.

* :func:`adjugate` computes ``adj(M)`` and ``det(M)`` from one SVD (no cofactors): with
  ``M = U diag(s) V^T``, ``adj(M) = det(U) det(V) V diag(prod_{j != i} s_j) U^T``.  The
  products leave out one singular value without dividing by it, so the result is exact in
  the limit of a singular ``M`` (rank n-1 gives the rank-one adjugate, rank <= n-2 gives 0),
  in O(n^3) instead of the O(n^4) of n^2 cofactor determinants (Stewart 1998 uses QR for
  the same purpose).
* :func:`pivoted_qr_solve` factors ``Phi P = Q R`` with column pivoting (LAPACK ``dgeqp3``),
  decides the numerical rank with a relative tolerance on the diagonal of ``R`` (Golub & Van
  Loan, Sec. 5.4.3) and solves for the excited parameters.

The module is private: :func:`adjugate` is public as ``orthodiff.estimation.adjugate``; the
other kernels are tested through the estimators that use them.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import lapack

__all__ = ["adjugate", "pivoted_qr_solve", "numerical_rank", "prod_except", "column_svd",
           "rank_tolerance", "two_columns"]


def prod_except(s: np.ndarray) -> np.ndarray:
    """``out[..., i] = prod_{j != i} s[..., j]`` without division (prefix/suffix products).

    Parameters
    ----------
    s : array_like (..., n)
        Factors along the last axis.

    Returns
    -------
    ndarray (..., n)

    Examples
    --------
    >>> prod_except(np.array([2.0, 3.0, 0.0]))
    array([0., 0., 6.])
    """
    s = np.asarray(s, dtype=np.float64)
    n = s.shape[-1]
    ones = np.ones(s.shape[:-1] + (1,))
    left = np.concatenate([ones, np.cumprod(s[..., :-1], axis=-1)], axis=-1)
    right = np.concatenate(
        [np.cumprod(s[..., :0:-1], axis=-1)[..., ::-1], ones], axis=-1
    ) if n > 1 else ones
    return left * right


def adjugate(M, *, return_singular_values: bool = False):
    """Adjugate and determinant of one square matrix or a stack ``(..., n, n)``.

    Parameters
    ----------
    M : array_like (..., n, n)
        Square matrix or stack of them.
    return_singular_values : bool
        Also return the singular values.

    Returns
    -------
    adj : ndarray, shape (..., n, n)
        ``adj(M)``, satisfying ``adj(M) @ M = det(M) I`` also for singular ``M``.
    det : ndarray, shape (...)
        ``det(M)``.
    s : ndarray, shape (..., n)
        Singular values in descending order (only with ``return_singular_values=True``).

    Examples
    --------
    >>> import numpy as np
    >>> A, d = adjugate(np.array([[1.0, 2.0], [3.0, 4.0]]))
    >>> np.round(A, 12).tolist(), round(float(d), 12)
    ([[4.0, -2.0], [-3.0, 1.0]], -2.0)
    """
    M = np.asarray(M, dtype=np.float64)
    if M.ndim < 2 or M.shape[-1] != M.shape[-2]:
        raise ValueError(f"M has shape {M.shape}; the adjugate needs square matrices (..., n, n)")
    n = M.shape[-1]
    if n == 1:
        out = (np.ones_like(M), M[..., 0, 0].copy())
        return out + (np.abs(M[..., 0, :]),) if return_singular_values else out
    U, s, Vt = np.linalg.svd(M)
    # det(U), det(V) are +-1: their sign from an LU factorization is exact
    sgn = np.sign(np.linalg.det(U)) * np.sign(np.linalg.det(Vt))
    pe = prod_except(s)
    adj = sgn[..., None, None] * np.einsum("...ij,...i,...ki->...jk", Vt, pe, U)
    det = sgn * np.prod(s, axis=-1)
    return (adj, det, s) if return_singular_values else (adj, det)


def numerical_rank(s: np.ndarray, rtol: float) -> np.ndarray:
    """Rank from singular values (last axis, descending): count of ``s > rtol * s[0]``.

    Parameters
    ----------
    s : array_like (..., n)
        Singular values in descending order.
    rtol : float
        Relative tolerance.

    Returns
    -------
    ndarray of int (...)

    Examples
    --------
    >>> numerical_rank(np.array([[2.0, 1e-12], [0.0, 0.0]]), 1e-9).tolist()
    [1, 0]
    """
    s = np.asarray(s)
    top = s[..., :1]
    return np.sum((s > rtol * top) & (s > 0), axis=-1)


def rank_tolerance(shape: tuple[int, int], s_max: float, rcond: float | None = None) -> float:
    """The singular-value cut-off of a ``(M, N)`` matrix: ``rcond * s_max``, by default
    ``max(M, N) * eps * s_max`` (numpy's ``matrix_rank`` and ``lstsq(rcond=None)`` rule: the
    rounding error of the factorisation itself, not machine epsilon alone).

    Parameters
    ----------
    shape : (int, int)
        Shape of the matrix.
    s_max : float
        Its largest singular value.
    rcond : float, optional
        Relative cut-off instead of the default.

    Returns
    -------
    float

    Examples
    --------
    >>> bool(rank_tolerance((1000, 3), 2.0) == 1000 * np.finfo(float).eps * 2.0)
    True
    """
    rel = max(shape) * np.finfo(np.float64).eps if rcond is None else float(rcond)
    return rel * float(s_max)


def column_svd(A: np.ndarray):
    """SVD of ``A`` ``(M, N)`` after scaling its columns to unit norm (zero columns stay zero).

    The column scaling makes the rank decision independent of the units of the regressors.
    Tall matrices are reduced to their ``R`` factor first, so only ``A`` itself is stored.

    Parameters
    ----------
    A : ndarray (M, N)
        The matrix (finite).

    Returns
    -------
    tuple
        ``(scale, s, Vt)``: the column norms ``(N,)``, the singular values of the scaled
        matrix in descending order ``(min(M, N),)`` and its right singular vectors
        ``(min(M, N), N)``.

    Examples
    --------
    >>> scale, s, Vt = column_svd(np.array([[1.0, 2.0], [2.0, 4.0], [0.0, 0.0]]))
    >>> scale.round(6).tolist(), s.round(6).tolist()
    ([2.236068, 4.472136], [1.414214, 0.0])
    """
    A = np.asarray(A, dtype=np.float64)
    scale = np.linalg.norm(A, axis=0)
    As = A / np.where(scale > 0, scale, 1.0)
    if As.shape[0] > 2 * As.shape[1]:
        As = np.linalg.qr(As, mode="r")
    _, s, Vt = np.linalg.svd(As, full_matrices=False)
    return scale, s, Vt


def pivoted_qr_solve(Phi: np.ndarray, y: np.ndarray, rtol: float):
    """One pivoted QR (LAPACK ``dgeqp3``, the routine behind
    ``scipy.linalg.qr(pivoting=True)``, called directly to save ~15 us per sample) and the
    solution for the excited parameters.

    Parameters
    ----------
    Phi : ndarray (m, n)
        The sample's regressor.
    y : ndarray (m,)
        The sample's left-hand side.
    rtol : float
        Relative rank tolerance on ``|R_ii|``.

    Returns
    -------
    tuple
        ``(kappa, piv, diag, r2max, sol)``: the numerical rank, the 0-based column
        permutation, ``|R_ii|``, ``max |R_2|`` (0 when ``kappa`` is full) and the solution
        ``R_1^{-1} (Q^T y)[:kappa]`` (in pivoted order, None when ``kappa = 0``).

    Examples
    --------
    >>> kappa, piv, diag, r2max, sol = pivoted_qr_solve(
    ...     np.array([[0.0, 2.0], [0.0, 0.0]]), np.array([4.0, 0.0]), 1e-9)
    >>> kappa, piv.tolist(), r2max, sol.tolist()
    (1, [1, 0], 0.0, [2.0])
    """
    m, n = Phi.shape
    qr, jpvt, tau, _, info = lapack.dgeqp3(np.array(Phi, dtype=np.float64, order="F"))
    if info != 0:  # pragma: no cover - LAPACK argument error
        raise ValueError(f"LAPACK dgeqp3 failed with info={info}")
    piv = jpvt - 1
    k = min(m, n)
    diag = np.abs(np.diagonal(qr)[:k])
    if k == 0 or diag[0] == 0.0:
        return 0, piv, diag, 0.0, None
    kappa = int(np.sum(diag > rtol * diag[0]))
    r2max = float(np.max(np.abs(np.triu(qr[:kappa, kappa:], 0)))) if kappa < n else 0.0
    cq, _, info = lapack.dormqr("L", "T", qr, tau, np.asarray(y, dtype=np.float64)[:, None],
                                lwork=max(1, 64 * m))
    if info != 0:  # pragma: no cover
        raise ValueError(f"LAPACK dormqr failed with info={info}")
    sol, info = lapack.dtrtrs(np.triu(qr[:kappa, :kappa]), cq[:kappa])
    if info != 0:  # pragma: no cover - R_1 is non-singular by construction
        raise ValueError(f"LAPACK dtrtrs failed with info={info}")
    return kappa, piv, diag, r2max, sol[:, 0]


def two_columns(rows, y, *, pivot: bool):
    """QR of an ``(m, 2)`` regressor in Python floats (the estimators' two-parameter fast
    path): modified Gram-Schmidt, backward stable for least squares like Householder.

    Parameters
    ----------
    rows : list of [float, float]
        The m rows of the regressor.
    y : list of float
        The m left-hand sides.
    pivot : bool
        Take first the column of the larger norm (the first on a tie), as LAPACK ``dgeqp3``.

    Returns
    -------
    tuple
        ``(n0, n1, r01, sol, piv)``: ``|R_00|``, ``|R_11|``, ``|R_01|`` (up to sign), the
        least-squares solution ``[x0, x1]`` in pivoted order followed by the solution on the
        first pivoted column alone (``sol[2]``; NaN where a norm is zero), and ``piv``.

    Examples
    --------
    >>> n0, n1, r01, sol, piv = two_columns([[3.0, 1.0], [4.0, 2.0]], [5.0, 6.0], pivot=False)
    >>> n0, round(n1, 12), [round(v, 12) for v in sol[:2]], piv
    (5.0, 0.4, [2.0, -1.0], [0, 1])
    """
    c0 = [r[0] for r in rows]
    c1 = [r[1] for r in rows]
    piv = [0, 1]
    if pivot and _dot(c1, c1) > _dot(c0, c0):
        c0, c1, piv = c1, c0, [1, 0]
    n0 = math.sqrt(_dot(c0, c0))
    nan = math.nan
    if n0 == 0.0:
        return 0.0, 0.0, 0.0, [nan, nan, nan], piv
    q0 = [v / n0 for v in c0]
    r01 = _dot(q0, c1)
    u = [b - r01 * a for a, b in zip(q0, c1)]
    n1 = math.sqrt(_dot(u, u))
    qy = _dot(q0, y)
    alone = qy / n0
    if n1 == 0.0:
        return n0, 0.0, r01, [nan, nan, alone], piv
    y1 = [b - qy * a for a, b in zip(q0, y)]
    x1 = _dot(u, y1) / (n1 * n1)
    x0 = (qy - r01 * x1) / n0
    return n0, n1, r01, [x0, x1, alone], piv


def _dot(a, b) -> float:
    s = 0.0
    for x, y in zip(a, b):
        s += x * y
    return s
