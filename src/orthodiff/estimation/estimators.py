"""Online estimators for linear regression equations ``Y(t) = Phi(t) theta`` (thesis chapter 5).

All estimators share one interface:

* ``est.update(Y_k, Phi_k, ts)`` consumes one sample (``Y_k``: ``(n_eq,)``, ``Phi_k``:
  ``(n_eq, n_params)``) and returns the new estimate;
* ``est.run(Y, Phi, ts, initial=None)`` runs over arrays ``Y``: ``(n, n_eq)``, ``Phi``:
  ``(n, n_eq, n_params)`` and returns the trajectory ``(n, n_params)`` (the estimate after
  each sample); it also stores an :class:`ExcitationReport` in ``est.report``.

Every continuous-time law ``d theta/dt = L(t) (Y - Phi theta)`` (5.10) is discretised by the
backward Euler method, as in section 5.3: ``theta_k = theta_{k-1} + ts L_k (Y_k - Phi_k
theta_k)``, solved for ``theta_k``.  For the DREM family the error dynamics are decoupled,
``e_{i,k} = e_{i,k-1} / (1 + ts gamma_i rate_k)``, so the scheme is unconditionally stable
for any gain and sampling period.

Notes on the thesis text
------------------------
* (5.15a) prints ``L = -|det R_1|^p Gamma K``; with (5.11) ``de/dt = -L Phi e`` the sign must
  be ``+`` for the error to decay (the proof's second line silently drops it).  We use ``+``.
* The thesis states gDREM for a square ``Phi``; :class:`GDREM` also accepts ``n_eq >
  n_params`` (the economic QR of a tall matrix), where ``|det R_1|`` is the product of the
  leading ``|R_ii|`` (``sqrt(det(Phi^T Phi))`` at full rank).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import linalg

from .._validation import as_float_array, check_choice, check_positive, check_real
from ._linalg import adjugate, numerical_rank, pivoted_qr_solve

__all__ = [
    "Estimator",
    "Gradient",
    "DREM",
    "ModifiedDREM",
    "GDREM",
    "AlgebraicLS",
    "ExcitationReport",
    "excitation",
    "least_squares",
]

NAN_POLICIES = ("raise", "skip")
DEFAULT_RTOL = 1e-9


# ---------------------------------------------------------------------------- validation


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
    g = as_float_array("gain", gain)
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

    A plain regression ``y`` ``(n,)``, ``phi`` ``(n, n_params)`` is accepted as ``n_eq = 1``.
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
        "the data from Regression.start, or pass nan_policy='skip' to hold the estimate there"
    )


# ---------------------------------------------------------------------------- report


@dataclass(frozen=True, eq=False)
class ExcitationReport:
    """What an estimator saw and did at each sample.

    Attributes
    ----------
    t : ndarray (n,)
        Sample times ``k ts`` (s).
    rank : ndarray of int (n,)
        Numerical rank of ``Phi_k`` from its singular values: ``s_i > rtol s_0`` (0 for a
        non-finite sample).
    abs_det : ndarray (n,)
        ``|det Phi_k|`` (for ``n_eq > n_params``: the product of the singular values,
        ``sqrt(det(Phi^T Phi))``).
    adapted : ndarray of bool (n, n_params)
        Whether the estimator updated parameter ``i`` at sample ``k``.
    rate : ndarray (n, n_params)
        For the DREM family, the factor ``rate`` of the decoupled error dynamics
        ``de_i/dt = -gamma_i rate e_i``: ``Delta^2`` (DREM), ``|det Phi|^p`` (modified
        DREM), ``|det R_1|^p f_i`` (gDREM).  NaN for estimators without decoupled dynamics.
    gain : ndarray (n_params,)
        The per-parameter gains ``gamma_i`` (diagonal of the gain matrix for a gradient
        estimator with a full matrix).
    ts, rtol : float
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

    @property
    def integral(self) -> np.ndarray:
        """``int_0^{t_k} rate dt`` per parameter (rectangle rule matching backward Euler)."""
        return np.cumsum(self.rate, axis=0) * self.ts

    def predicted_error(self, e0, *, continuous: bool = False) -> np.ndarray:
        """Error trajectory that the decoupled dynamics predict from ``e0 = theta - theta_0``.

        ``continuous=False`` (default) is exact for the backward-Euler scheme on exact data:
        ``e_k = e_0 prod_j 1 / (1 + ts gamma_i rate_j)``.  ``continuous=True`` gives the
        continuous-time ``e_0 exp(-gamma_i int rate)`` of Propositions 5.1 and 5.2.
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
        """Time (s) at which each parameter is first adapted (NaN if never)."""
        out = np.full(self.adapted.shape[1], np.nan)
        for i in range(self.adapted.shape[1]):
            idx = np.flatnonzero(self.adapted[:, i])
            if idx.size:
                out[i] = self.t[idx[0]]
        return out

    def intervals(self, i: int) -> list[tuple[float, float]]:
        """Time intervals ``[t_start, t_end]`` (s) over which parameter ``i`` is adapted."""
        a = self.adapted[:, i].astype(np.int8)
        edges = np.diff(np.concatenate([[0], a, [0]]))
        starts = np.flatnonzero(edges == 1)
        ends = np.flatnonzero(edges == -1) - 1
        return [(float(self.t[s]), float(self.t[e])) for s, e in zip(starts, ends)]

    def summary(self) -> str:
        """A short text table: per parameter, the adapted fraction, first time, rate integral."""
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


def _svd_rank_det(Phi: np.ndarray, finite: np.ndarray, rtol: float):
    n, m, p = Phi.shape
    rank = np.zeros(n, dtype=int)
    absdet = np.zeros(n)
    if finite.any():
        s = np.linalg.svd(Phi[finite], compute_uv=False)
        rank[finite] = numerical_rank(s, rtol)
        absdet[finite] = np.prod(s, axis=-1) if m >= p else 0.0
    return rank, absdet


# ---------------------------------------------------------------------------- base class


class Estimator:
    """Common machinery: state, validation, ``update``/``run``/``reset``.

    Subclasses implement ``_step(Y_k, Phi_k, ts) -> (theta, adapted, rate)``.
    """

    name = "estimator"
    #: minimal relation between n_eq and n_params: "any", "square" or "tall"
    _shape_rule = "any"
    _allow_matrix_gain = False

    def __init__(self, gain, *, rtol: float = DEFAULT_RTOL):
        self._gain_spec = _check_gain_spec(gain, self._allow_matrix_gain)
        self.rtol = _check_rtol(rtol)
        self.theta: np.ndarray | None = None
        self.gamma: np.ndarray | None = None
        self.report: ExcitationReport | None = None
        self.last_adapted: np.ndarray | None = None

    # -- state -------------------------------------------------------------------------
    def reset(self, initial=None, n_params: int | None = None) -> None:
        """Start again from ``initial`` (default zeros; ``n_params`` needed without it)."""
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
        g = self.gamma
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

        ``Y``: ``(n_eq,)`` (or a scalar for ``n_eq = 1``), ``Phi``: ``(n_eq, n_params)`` (or
        ``(n_params,)`` for ``n_eq = 1``).  The first call without :meth:`reset` starts from
        zeros.
        """
        ts = _check_ts(ts)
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

    # -- whole arrays ----------------------------------------------------------------------
    def run(self, Y, Phi, ts: float, initial=None, *, nan_policy: str = "raise") -> np.ndarray:
        """Estimate over whole arrays; returns the trajectory ``(n, n_params)``.

        Parameters
        ----------
        Y : array (n, n_eq)
        Phi : array (n, n_eq, n_params)
            A plain regression ``y`` ``(n,)``, ``phi`` ``(n, n_params)`` is taken as
            ``n_eq = 1``.
        ts : float
            Sampling period (s).
        initial : array (n_params,), optional
            Initial estimate (default zeros).
        nan_policy : {"raise", "skip"}
            ``"skip"`` holds the estimate at samples where ``Y`` or ``Phi`` is not finite
            (e.g. a FIR warm-up); ``"raise"`` refuses them.

        Returns
        -------
        ndarray (n, n_params)
            The estimate after each sample; ``self.report`` holds an
            :class:`ExcitationReport`.
        """
        check_choice("nan_policy", nan_policy, NAN_POLICIES)
        ts = _check_ts(ts)
        Y, Phi = as_regression(Y, Phi)
        n, m, p = Phi.shape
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
        self.report = ExcitationReport(
            t=np.arange(n) * ts, rank=rank, abs_det=absdet, adapted=adapted, rate=rate,
            gain=self.gain_diagonal, ts=ts, rtol=self.rtol, estimator=self.name,
        )
        return traj

    def _check_excitation(self, rank: np.ndarray, p: int) -> None:
        if rank.max() == 0:
            raise ValueError(
                "Phi is zero (rank 0) at every sample: nothing can be estimated from this "
                "regressor"
            )

    def _run(self, Y, Phi, ts, finite):
        n, m, p = Phi.shape
        traj = np.empty((n, p))
        adapted = np.zeros((n, p), dtype=bool)
        rate = np.full((n, p), np.nan)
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

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff import estimation as est
    >>> t = np.arange(0, 20, 1e-2)
    >>> phi = np.stack([np.sin(t), np.cos(2 * t)], axis=1)
    >>> y = phi @ [1.5, -0.5]
    >>> traj = est.Gradient(5.0).run(y[:, None], phi[:, None, :], 1e-2)
    >>> np.round(traj[-1], 4).tolist()
    [1.5, -0.5]
    """

    name = "Gradient"
    _allow_matrix_gain = True

    def _step(self, Yk, Phik, ts):
        G = self.gamma if self.gamma.ndim == 2 else np.diag(self.gamma)
        A = G @ (Phik.T @ Phik)
        b = G @ (Phik.T @ Yk)
        p = A.shape[0]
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
    >>> traj = est.ModifiedDREM(10.0, p=1).run(Y, Phi, 1e-2)
    >>> np.round(traj[-1], 6).tolist()
    [1.0, 2.0]
    """

    name = "ModifiedDREM"
    _shape_rule = "square"

    def __init__(self, gain, p: float = 1.0, *, rtol: float = DEFAULT_RTOL):
        super().__init__(gain, rtol=rtol)
        self.p = _check_p(p)

    def _repr_extra(self) -> str:
        return f", p={self.p!r}"

    def _coefficients(self, adj, det, s):
        """(w, f) with w = f/det and f = |det|^p; zero where singular by rtol."""
        singular = (s[..., -1] <= self.rtol * s[..., 0]) | (det == 0.0)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            a = np.abs(det)
            f = np.where(singular, 0.0, a**self.p)
            w = np.where(singular, 0.0, np.sign(det) * a ** (self.p - 1.0))
        return w, f

    def _step(self, Yk, Phik, ts):
        adj, det, s = adjugate(Phik, return_singular_values=True)
        w, f = self._coefficients(adj, det, s)
        return self._combine(adj @ Yk, float(w), float(f), ts)

    def _combine(self, adjY, w, f, ts):
        g = self.gamma
        theta = (self.theta + ts * g * w * adjY) / (1.0 + ts * g * f)
        p = g.size
        return theta, np.full(p, f > 0.0), np.full(p, f)

    def _run(self, Y, Phi, ts, finite):
        n, m, p = Phi.shape
        traj = np.empty((n, p))
        adapted = np.zeros((n, p), dtype=bool)
        rate = np.full((n, p), np.nan)
        idx = np.flatnonzero(finite)
        adj, det, s = adjugate(Phi[idx], return_singular_values=True)
        adjY = np.einsum("kij,kj->ki", adj, Y[idx])
        w, f = self._coefficients(adj, det, s)
        pos = np.full(n, -1)
        pos[idx] = np.arange(idx.size)
        for k in range(n):
            j = pos[k]
            if j >= 0:
                self.theta, adapted[k], rate[k] = self._combine(adjY[j], w[j], f[j], ts)
            traj[k] = self.theta
        self.last_adapted = adapted[-1].copy()
        return traj, adapted, rate

    def _check_excitation(self, rank, p):
        if rank.max() < p:
            raise ValueError(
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

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff import estimation as est
    >>> t = np.arange(0, 10, 1e-2)
    >>> y, phi = np.sin(t) + 2 * np.cos(t), np.stack([np.sin(t), np.cos(t)], axis=1)
    >>> Y, Phi = est.extend_delay(y, phi, delays=[50])
    >>> np.round(est.DREM(10.0).run(Y, Phi, 1e-2)[-1], 6).tolist()
    [1.0, 2.0]
    """

    name = "DREM"

    def __init__(self, gain, *, rtol: float = DEFAULT_RTOL):
        # rtol only enters the excitation report: (5.7) needs no rank decision
        super().__init__(gain, p=2.0, rtol=rtol)

    def _repr_extra(self) -> str:
        return ""

    def _coefficients(self, adj, det, s):
        return det, det * det  # (5.7): theta' = gamma Delta (adjY - Delta theta)


class GDREM(Estimator):
    """Generalised DREM (second modification, (5.14)-(5.15)) with pivoted QR.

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
    >>> traj = est.GDREM(5.0, p=1).run(Y, Phi, 1e-3)
    >>> bool(traj[1700, 1] == 0.0 and traj[1700, 0] > 0.99)
    True
    """

    name = "GDREM"
    _shape_rule = "tall"

    def __init__(self, gain, p: float = 1.0, *, rtol: float = DEFAULT_RTOL):
        super().__init__(gain, rtol=rtol)
        self.p = _check_p(p)

    def _repr_extra(self) -> str:
        return f", p={self.p!r}, rtol={self.rtol!r}"

    def _step(self, Yk, Phik, ts):
        p = Phik.shape[1]
        kappa, piv, diag, r2max, sol = pivoted_qr_solve(Phik, Yk, self.rtol)
        adapted = np.zeros(p, dtype=bool)
        rate = np.zeros(p)
        if kappa == 0:
            return self.theta, adapted, rate
        if kappa < p and r2max > self.rtol * diag[0]:
            return self.theta, adapted, rate  # R_2 != 0: K = 0 (5.15b)
        r1 = float(np.prod(diag[:kappa]) ** self.p)
        ex = piv[:kappa]
        theta = self.theta.copy()
        g = self.gamma[ex]
        theta[ex] = (theta[ex] + ts * g * r1 * sol) / (1.0 + ts * g * r1)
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
    >>> np.round(est.AlgebraicLS().run(Y, Phi, 1e-2)[10], 9).tolist()
    [3.0, -1.0]
    """

    name = "AlgebraicLS"
    _shape_rule = "tall"

    def __init__(self, *, rtol: float = DEFAULT_RTOL):
        super().__init__(1.0, rtol=rtol)

    def _repr_extra(self) -> str:
        return f"rtol={self.rtol!r}"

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
            raise ValueError(
                f"Phi is rank deficient at every sample (largest numerical rank "
                f"{int(rank.max())} < n_params={p}): the equations never determine theta"
            )


# ---------------------------------------------------------------------------- utilities


def excitation(Phi, ts: float, *, p: float = 1.0, rtol: float = DEFAULT_RTOL) -> ExcitationReport:
    """Excitation report of an extended regressor ``Phi`` ``(n, n_eq, n_params)``.

    ``rank`` and ``abs_det`` from the SVD; ``adapted`` and ``rate`` are what gDREM (pivoted
    QR, exponent ``p``, unit gains) would do: which parameters are excited at each sample.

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
    est.run(np.zeros(Phi.shape[:2]), Phi, ts, nan_policy="skip")
    return est.report


def least_squares(Y, Phi, *, nan_policy: str = "omit", rcond: float | None = None) -> np.ndarray:
    """Offline least squares over all samples: ``argmin sum_k |Y_k - Phi_k theta|^2``.

    Stacks every equation of every sample (``y`` ``(n,)``, ``phi`` ``(n, n_params)`` or
    ``Y`` ``(n, n_eq)``, ``Phi`` ``(n, n_eq, n_params)``), equilibrates the columns and solves
    by SVD (``scipy.linalg.lstsq``).  ``nan_policy="omit"`` (default) drops samples with
    non-finite entries (FIR warm-up); ``"raise"`` refuses them.

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff import estimation as est
    >>> phi = np.random.default_rng(0).normal(size=(50, 3))
    >>> np.round(est.least_squares(phi @ [1.0, -2.0, 0.5], phi), 9).tolist()
    [1.0, -2.0, 0.5]
    """
    if nan_policy not in ("omit", "raise"):
        raise ValueError(f"nan_policy={nan_policy!r} must be 'omit' or 'raise'")
    Y, Phi = as_regression(Y, Phi)
    finite = _finite_rows(Y, Phi)
    if not finite.all():
        if nan_policy == "raise":
            raise _nan_error(int(np.flatnonzero(~finite)[0]))
    A = Phi[finite].reshape(-1, Phi.shape[2])
    b = Y[finite].reshape(-1)
    p = A.shape[1]
    if A.shape[0] < p:
        raise ValueError(
            f"only {A.shape[0]} finite equations for n_params={p} parameters; need at least {p}"
        )
    scale = np.linalg.norm(A, axis=0)
    if np.any(scale == 0):
        raise ValueError(
            f"regressor column(s) {np.flatnonzero(scale == 0).tolist()} are identically zero: "
            "those parameters are not identifiable"
        )
    sol, _, rank, sv = linalg.lstsq(A / scale, b, cond=rcond)
    if rank < p:
        raise ValueError(
            f"the stacked regressor has numerical rank {rank} < n_params={p}: the parameters "
            "are not identifiable from these data"
        )
    return sol / scale
