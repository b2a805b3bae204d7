"""Simultaneous (matched) derivative estimation with a state-variable filter, and the
high-gain differentiator (thesis section 3.2.2, Corollaries 3.1 and 3.2, (3.21)-(3.26)).

One continuous state-space system (3.21) of dimension ``abar = alpha + N + 1`` driven by f
yields, through the output rows (3.22a), the estimates of ``f^(l)``, ``l = 0..n``, of one and
the same Laguerre differentiator ``g = g_{N,T,theta}^(alpha)``: all derivatives are filtered by
the same filter, so they share delay, amplitude and phase distortion (a set of *matched*
derivatives).  The state is that of (3.21) rescaled by powers of T (see
:func:`orthodiff.discrete.iir.laguerre_state_space`); :func:`scipy.signal.cont2discrete` gives
the discrete system (3.26) ``z[k+1] = A z[k] + B f[k]``, ``out[k] = C z[k] + D f[k]``.

Matching after discretisation: bilinear, zoh and foh keep one common delay for all orders;
forward/backward Euler shift the order-l output by ``-/+ l ts/2`` (``delays`` shows it and
``matched`` is then False).

The high-gain differentiator (3.24) with the characteristic polynomial ``(lambda + 1)^n``
(all roots at -1) is, by Corollary 3.2, a bank of Laguerre differentiators: its state ``x_m``
(m = 1..n) converges to the order-(m-1) derivative estimate of the Laguerre design
``g_{n-m,T,theta}^(m-1)`` with ``theta = 0`` (delay-free) for m < n and, for m = n (N = 0),
the minimal-delay ``theta = n`` (delay ``nT``);
:meth:`HighGainDifferentiator.laguerre_equivalents` returns them.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from scipy import signal

from .._c99 import c_comment, c_double, check_c_name
from .._format import register
from .._validation import (
    as_float_array,
    check_choice,
    check_chunk,
    check_design_below_nyquist,
    check_int,
    check_order,
    check_positive,
    check_real,
    check_sample,
)
from .analysis import error_norm_of_responses
from .base import (
    Cost,
    DiscreteFilter,
    check_output_finite,
    copy_on_read,
    poison_chunk,
    signal_apply,
)
from .iir import (
    INITIAL,
    METHODS,
    NAN_POLICIES,
    _check_design,
    _check_hold,
    _check_integer_alpha,
    _check_method,
    _prepare_input,
    _ro,
    laguerre_state_space,
    method_delay,
)

if TYPE_CHECKING:  # pragma: no cover
    from ..families.laguerre import Laguerre

__all__ = ["HighGainDifferentiator", "StateVariableFilter", "SVFStream", "design_svf"]

_BLOCK = 32  # samples per block: out and drive by matrix products
_GROUP = 32  # blocks per group: the block states by matrix products (_block_states)


def _c2d(ss, ts, method, prewarp):
    dt = ts if prewarp is None else 2.0 * math.tan(prewarp * ts / 2.0) / prewarp
    Ad, Bd, Cd, Dd, _ = signal.cont2discrete(ss, dt, method=method)
    return Ad, Bd[:, 0], Cd, Dd[:, 0]


def design_svf(d: Laguerre, ts: float, order: int = 1, method: str = "bilinear",
               prewarp: float | None = None, *, max_order: int | None = None
               ) -> StateVariableFilter:
    """State-variable filter of a Laguerre differentiator with outputs of orders 0..order.

    Parameters
    ----------
    d : Laguerre
        The design (integer alpha >= order).
    ts : float
        Sampling period in seconds.
    order : int
        Highest derivative order; the filter estimates the orders 0..order with one state.
    method : {"bilinear", "euler", "backward_diff", "zoh", "foh"}
        Discretisation of the continuous state space (as in :func:`design_iir`).
    prewarp : float, optional
        Frequency (rad/s) where the bilinear map is exact (bilinear only).
    max_order : int, optional
        Deprecated name of ``order``.

    Returns
    -------
    StateVariableFilter
        Outputs of orders ``0..order``, each with its delay (s).

    Raises
    ------
    ValueError
        If ``alpha`` is not an integer, ``order > alpha``, or ``method``/``prewarp`` break
        their rules (as in :func:`design_iir`).
    orthodiff._validation.CutoffAboveNyquistError
        (a ``ValueError``) If the design's cutoff is above ``pi/ts`` (as in
        :func:`design_iir`).

    Warns
    -----
    UnstableIIRWarning, AliasingWarning, InexactHoldWarning
        As :func:`design_iir`.

    Examples
    --------
    Bilinear keeps the outputs matched (one delay, 27.6 ms); forward Euler shifts the
    order-l output by ``-l ts / 2``:

    >>> import orthodiff as od
    >>> d = od.Laguerre(alpha=3, N=1, T=1e-2)
    >>> s = design_svf(d, 1e-3, order=2)
    >>> s.orders, s.n_states, s.matched, round(s.delay * 1e3, 5)
    ((0, 1, 2), 5, True, 27.63932)
    >>> e = design_svf(d, 1e-3, order=2, method="euler")
    >>> e.matched, [round(t * 1e3, 5) for t in e.delays]
    (False, [27.63932, 27.13932, 26.63932])
    >>> design_svf(od.Laguerre(alpha=1, N=1, T=1e-2), 1e-3, order=2)
    Traceback (most recent call last):
    ...
    ValueError: order=2 must not exceed alpha=1.0: the state-variable filter ...
    """
    if max_order is not None:
        warnings.warn("design_svf(max_order=...) is deprecated; use order=...",
                      DeprecationWarning, stacklevel=3)
        order = max_order
    ts = check_positive("ts", ts)
    max_order = check_order(order)
    alpha = _check_integer_alpha(d)
    if max_order > alpha:
        raise ValueError(
            f"order={max_order} must not exceed alpha={d.alpha!r}: the state-variable "
            "filter (3.21)-(3.22a) of a Laguerre differentiator gives the orders 0..alpha "
            "(alpha > n-1)")
    prewarp = _check_method(ts, method, prewarp)
    check_design_below_nyquist(d, ts)  # before any work, as design_iir
    orders = tuple(range(max_order + 1))
    ss = laguerre_state_space(d, orders)
    A, B, C, D = _c2d(ss, ts, method, prewarp)
    pole = float(_pole_probe(d.T, ts, method, prewarp)[0, 0])
    _check_design(d, ts, orders, method, pole)
    _check_hold(method, max_order)
    delays = tuple(method_delay(d, ts, l, method, prewarp) for l in orders)
    return StateVariableFilter(
        A=A, B=B, C=C, D=D, ts=ts, orders=orders, delays=delays, method=method,
        prewarp=prewarp, continuous=(ss[0], ss[1][:, 0], ss[2], ss[3][:, 0]),
        continuous_delays=tuple(d.delay for _ in orders), differentiator=d,
    )


def _pole_probe(T, ts, method, prewarp):
    """The discrete image of the pole -1/T (1x1 system)."""
    Ad, *_ = _c2d((np.array([[-1.0 / T]]), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1))),
                  ts, method, prewarp)
    return Ad


@register("svf")
@copy_on_read("A", "B", "C", "D", "continuous")
@dataclass(frozen=True, eq=False)
class StateVariableFilter(DiscreteFilter):
    """Discrete state-variable filter (3.26) with several outputs.

    ``apply(y)`` returns an array with a NEW LEADING AXIS of length ``len(orders)``:
    ``out[r, ..., k]`` estimates ``y^(orders[r])(t_k - delays[r])``.  ``frequency_response(w)``
    likewise has shape ``(len(orders),) + w.shape``; ``stream().step(x)`` returns a vector.

    Attributes
    ----------
    A, B, C, D : ndarray
        ``z[k+1] = A z[k] + B y[k]``, ``out[k] = C z[k] + D y[k]``; shapes (ns, ns), (ns,),
        (n_out, ns), (n_out,).  Each read (like one of ``continuous``) gives a fresh
        writable copy for scipy.signal; the filter's own matrices are read-only.
    ts : float
    orders : tuple of int
        Derivative order of each output (0..order for a Laguerre design).
    delays : tuple of float
        Delay (s) of each output; :attr:`delay` is that of the highest order.
    method, prewarp
        Discretisation.
    continuous : tuple
        The continuous ``(A, B, C, D)`` the filter was discretised from.
    continuous_delays : tuple of float
        Delays of the continuous outputs.
    differentiator
        The Laguerre parent (None for a high-gain differentiator).

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> s = od.Laguerre(alpha=3, N=1, T=1e-2).state_variable_filter(1e-3, order=2)
    >>> t = np.arange(4000) * 1e-3
    >>> out = s.apply(t**2)                      # shape (3, 4000)
    >>> [round(float(v), 6) for v in out[:, -1]]  # y, y', y'' at t - delay, one delay
    [15.771706, 7.942721, 2.0]
    >>> tau = s.delay
    >>> round(float(t[-1] - tau) ** 2, 6), round(2 * float(t[-1] - tau), 6)
    (15.771706, 7.942721)
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    ts: float
    orders: tuple
    delays: tuple
    method: str = "custom"
    prewarp: float | None = None
    continuous: tuple | None = field(default=None, repr=False)
    continuous_delays: tuple | None = None
    differentiator: Laguerre | None = field(default=None, repr=False)

    def __post_init__(self):
        A = np.array(self.A, dtype=float)
        ns = A.shape[0] if A.ndim == 2 else -1
        if A.ndim != 2 or A.shape != (ns, ns) or ns == 0:
            raise ValueError(f"A must be a non-empty square matrix, got shape {A.shape}")
        B = np.array(self.B, dtype=float).reshape(-1)
        C = np.atleast_2d(np.array(self.C, dtype=float))
        D = np.array(self.D, dtype=float).reshape(-1)
        if B.size != ns or C.shape[1] != ns or D.size != C.shape[0]:
            raise ValueError(
                f"inconsistent shapes A {A.shape}, B {B.shape}, C {C.shape}, D {D.shape}")
        for name, M in (("A", A), ("B", B), ("C", C), ("D", D)):
            if not np.all(np.isfinite(M)):
                raise ValueError(f"{name} must be finite")
        orders = tuple(check_order(o) for o in self.orders)
        delays = tuple(float(v) for v in self.delays)
        if len(orders) != C.shape[0] or len(delays) != C.shape[0]:
            raise ValueError(
                f"orders={orders} and delays={delays} need one entry per output row of C "
                f"({C.shape[0]})")
        for k, v in (("A", A), ("B", B), ("C", C), ("D", D)):
            object.__setattr__(self, k, _ro(v))
        object.__setattr__(self, "orders", orders)
        object.__setattr__(self, "delays", delays)
        object.__setattr__(self, "ts", check_positive("ts", self.ts))
        if self.continuous is not None:
            cont = tuple(np.asarray(m, dtype=float) for m in self.continuous)
            Ac = cont[0] if len(cont) == 4 else np.zeros((0,))
            n = Ac.shape[0] if Ac.ndim == 2 else -1
            if (len(cont) != 4 or Ac.shape != (n, n) or n == 0 or cont[1].shape != (n,)
                    or cont[2].shape != (C.shape[0], n) or cont[3].shape != (C.shape[0],)):
                raise ValueError(
                    "continuous must be (A, B, C, D) of one system with a square A (n, n), "
                    f"B (n,), C ({C.shape[0]}, n) and D ({C.shape[0]},): one row per output; "
                    f"got shapes {[np.shape(m) for m in cont]}")
            object.__setattr__(self, "continuous", tuple(_ro(m) for m in cont))
        if self.continuous_delays is not None:
            object.__setattr__(self, "continuous_delays",
                               tuple(float(v) for v in self.continuous_delays))
        object.__setattr__(self, "_blocks", _block_matrices(A, B, C, D, _BLOCK))

    # ------------------------------------------------------------------ properties
    @property
    def order(self) -> int:  # type: ignore[override]
        """Highest derivative order among the outputs."""
        return max(self.orders)

    @property
    def delay(self) -> float:  # type: ignore[override]
        """Delay (s) of the highest-order output."""
        return self.delays[self.orders.index(self.order)]

    @property
    def matched(self) -> bool:
        """True if all outputs share one delay (to 1e-12 s relative)."""
        return bool(np.allclose(self.delays, self.delays[0], rtol=1e-12, atol=1e-15))

    @property
    def n_states(self) -> int:
        """Dimension of the state (``alpha + N + 1`` for a Laguerre design)."""
        return int(self.A.shape[0])

    @property
    def n_outputs(self) -> int:
        """Number of outputs, ``len(orders)``."""
        return int(self.C.shape[0])

    @property
    def stable(self) -> bool:
        """True if every eigenvalue of :attr:`A` is strictly inside the unit circle."""
        return bool(np.max(np.abs(np.linalg.eigvals(self.A))) < 1.0)

    def steady_state(self, x0: float) -> np.ndarray:
        """State of a constant input ``x0``: ``(I - A)^-1 B x0``."""
        return np.linalg.solve(np.eye(self.n_states) - self.A, self.B) * float(x0)

    # ------------------------------------------------------------------ application
    @signal_apply(complex_ok=True, keep_float32=True)
    def apply(self, y, axis: int = -1, *, nan_policy: str = "raise",
              initial: str = "zero") -> np.ndarray:
        """Run the filter along ``axis``.

        Returns an array of shape ``(len(orders),) + y.shape``: ``out[r]`` is the estimate of
        the derivative of order ``orders[r]``.  ``initial`` and ``nan_policy`` as in
        :meth:`orthodiff.discrete.iir.IIRFilter.apply`; float32 ``y`` gives float32, complex
        ``y`` complex output, other dtypes and overflowing input are refused
        (:func:`orthodiff.discrete.base.signal_apply`).
        """
        check_choice("initial", initial, INITIAL)
        x, ax, poisoned = _prepare_input(y, axis, nan_policy)
        lead = x.shape[:-1]
        n = x.shape[-1]
        x2 = x.reshape(-1, n)
        if initial == "steady":
            z0 = np.outer(x2[:, 0], self.steady_state(1.0))
        else:
            z0 = np.zeros((x2.shape[0], self.n_states))
        out, _ = _run_blocks(self._blocks, x2, z0)
        check_output_finite(out, x2, self)
        out = out.reshape((self.n_outputs,) + lead + (n,))
        if poisoned is not None:
            out = np.where(poisoned[None], np.nan, out)
        return np.moveaxis(out, -1, ax + 1)

    def _chunk(self, x, data, options, offset):
        """:meth:`apply_chunk` for every lane at once, by the block kernel of :meth:`apply`:
        the state is the state vector of each lane and whether a non-finite sample has been
        seen (every later output NaN)."""
        nan_policy, initial = options["nan_policy"], options["initial"]
        x = np.asarray(x, dtype=np.float64)
        lanes, n = x.shape[:-1], x.shape[-1]
        if data is None:
            check_choice("initial", initial, INITIAL)
            z, poisoned = None, np.zeros(lanes, dtype=bool)
        else:
            z, poisoned = data
        x, poisoned, pois = poison_chunk(x, poisoned, nan_policy, offset)
        x2 = np.ascontiguousarray(x).reshape(-1, n)
        if z is None:
            z = (np.outer(x2[:, 0], self.steady_state(1.0)) if initial == "steady"
                 else np.zeros((x2.shape[0], self.n_states)))
        else:
            z = z.reshape(-1, self.n_states)
        out, zf = _run_blocks(self._blocks, x2, z)
        check_output_finite(out, x2, self)
        out = out.reshape((self.n_outputs,) + lanes + (n,))
        if pois is not None:
            out = np.where(pois[None], np.nan, out)
        return out, (zf.reshape(lanes + (self.n_states,)), poisoned)

    def frequency_response(self, w) -> np.ndarray:
        """``C (e^{i w ts} I - A)^-1 B + D``, shape ``(len(orders),) + w.shape``."""
        w = as_float_array("w", w)
        flat = np.atleast_1d(w).ravel()
        z = np.exp(1j * flat * self.ts)
        M = z[:, None, None] * np.eye(self.n_states)[None] - self.A[None]
        sol = np.linalg.solve(M, np.broadcast_to(self.B, (flat.size, self.n_states))[..., None])
        h = (self.C[None] @ sol)[..., 0] + self.D[None]
        return h.T.reshape((self.n_outputs,) + w.shape)

    def continuous_frequency_response(self, w) -> np.ndarray:
        """Response of the continuous parent system, shape ``(len(orders),) + w.shape``."""
        if self.continuous is None:
            raise ValueError("this filter carries no continuous parent system")
        Ac, Bc, Cc, Dc = self.continuous
        w = as_float_array("w", w)
        flat = np.atleast_1d(w).ravel()
        M = 1j * flat[:, None, None] * np.eye(Ac.shape[0])[None] - Ac[None]
        sol = np.linalg.solve(M, np.broadcast_to(Bc, (flat.size, Ac.shape[0]))[..., None])
        h = (Cc[None] @ sol)[..., 0] + Dc[None]
        return h.T.reshape((Cc.shape[0],) + w.shape)

    def error_norm(self, db: bool = True, omega: float | None = None, *,
                   order: int | None = None) -> float:
        """J of (3.12) of the output of derivative ``order`` (default the highest) against the
        continuous parent system; the discrete response is aligned by ``exp(i w (delay_r -
        continuous_delay_r))``.  ``omega`` defaults to pi/ts.  :meth:`error_norms` gives all.

        >>> import orthodiff as od
        >>> s = od.Laguerre(alpha=3, N=1, T=1e-2).state_variable_filter(5e-4, order=2)
        >>> round(s.error_norm(), 1), [round(float(J), 1) for J in s.error_norms()]
        (-39.2, [-66.8, -55.3, -39.2])
        """
        order = self.order if order is None else check_order(order)
        if order not in self.orders:
            raise ValueError(f"order={order!r} is not an output of this filter ({self.orders})")
        return float(self._error_norms(db, omega, rows=[self.orders.index(order)])[0])

    def error_norms(self, db: bool = True, omega: float | None = None) -> np.ndarray:
        """J of (3.12) for every output (one entry per order of :attr:`orders`)."""
        return self._error_norms(db, omega, rows=list(range(self.n_outputs)))

    def _error_norms(self, db, omega, rows) -> np.ndarray:
        if self.continuous_delays is None:
            raise ValueError("this filter carries no continuous parent system")
        omega = math.pi / self.ts if omega is None else check_positive("omega", omega)
        shift = (np.array(self.delays) - np.array(self.continuous_delays))[rows]

        def responses(w):
            hd = self.frequency_response(w)[rows] * np.exp(1j * np.outer(shift, w))
            return hd, self.continuous_frequency_response(w)[rows]

        J = np.atleast_1d(error_norm_of_responses(
            responses, omega, start_nodes=256,
            what="the continuous response of the state-variable filter"))
        if db:
            with np.errstate(divide="ignore"):
                return 10.0 * np.log10(J)
        return J

    def cost(self) -> Cost:
        """One multiplication per non-zero entry of A, B, C, D, one addition fewer per row of
        ``[A B]`` and ``[C D]``; the state variables are reported as ``past_outputs``
        (``past_inputs = 0``)."""
        AB = np.column_stack([self.A, self.B])
        CD = np.column_stack([self.C, self.D])
        nnz = int(np.count_nonzero(AB) + np.count_nonzero(CD))
        adds = sum(max(int(np.count_nonzero(r)) - 1, 0) for r in np.vstack([AB, CD]))
        return Cost(multiplications=nnz, additions=adds, coefficients=nnz, past_inputs=0,
                    past_outputs=self.n_states)

    def stream(self, *, initial: str = "zero", nan_policy: str = "raise") -> SVFStream:
        """Sample-by-sample runner; ``step`` returns a vector of ``len(orders)`` estimates."""
        return SVFStream(self, initial=initial, nan_policy=nan_policy)

    # ------------------------------------------------------------------ export
    def to_dict(self) -> dict:
        """JSON-ready dict (``type="svf"``): the matrices as nested lists, orders, delays,
        method, the continuous system and the parent design."""
        from .._format import FORMAT_VERSION

        def m(a):
            return np.asarray(a, dtype=float).tolist()

        return {
            "type": "svf",
            "format_version": FORMAT_VERSION,
            "A": m(self.A), "B": m(self.B), "C": m(self.C), "D": m(self.D),
            "ts": float(self.ts),
            "orders": list(self.orders),
            "delays": list(self.delays),
            "method": self.method,
            "prewarp": None if self.prewarp is None else float(self.prewarp),
            "continuous": None if self.continuous is None else [m(a) for a in self.continuous],
            "continuous_delays": None if self.continuous_delays is None else list(
                self.continuous_delays),
            "differentiator": (None if self.differentiator is None
                               else self.differentiator.to_dict()),
        }

    @classmethod
    def from_dict(cls, d: dict) -> StateVariableFilter:
        """Rebuild from :meth:`to_dict` output (matrices bit for bit).

        Every entry is checked before anything is allocated: at most
        ``orthodiff._format.LIMITS["states"]`` states and ``LIMITS["order"] + 1`` outputs,
        rectangular matrices of finite numbers, orders up to ``LIMITS["order"]``.  When the
        document holds a design and a method other than ``"custom"``, the filter is designed
        again (:func:`design_svf`) and ``A``, ``B``, ``C``, ``D`` and the delays must agree to
        ``MISMATCH_RTOL`` (1e-6, relative to each matrix's largest entry; to ``ts`` for the
        delays), else ValueError (beyond ``REALISED_RTOL``, 1e-9, an
        ``ExportMismatchWarning``).  An unstable loaded filter (an eigenvalue of ``A`` on or
        outside the unit circle) warns :class:`~orthodiff.discrete.iir.UnstableIIRWarning`.

        Examples
        --------
        >>> import orthodiff as od
        >>> d = od.Laguerre(alpha=2, N=0, T=1e-2).state_variable_filter(1e-3, order=1).to_dict()
        >>> d["delays"] = [0.5, 0.5]
        >>> StateVariableFilter.from_dict(d)
        Traceback (most recent call last):
        ...
        ValueError: svf: the stored delays=[0.5, 0.5] is not what the stored design realises ...
        """
        from .._format import (
            LIMITS,
            check_realised_arrays,
            check_type,
            get_int,
            get_matrix,
            get_number,
            get_str,
            get_vector,
        )
        from .._validation import warn
        from ..families.base import Differentiator
        from .iir import UnstableIIRWarning

        what = "svf"
        check_type(d, what)
        ns, no = LIMITS["states"], LIMITS["order"] + 1
        orders = get_vector(d, "orders", what, no, integer=True)
        for i, o in enumerate(orders):
            get_int({f"orders[{i}]": o}, f"orders[{i}]", what, 0, LIMITS["order"])
        method = get_str(d, "method", what, (*METHODS, "custom"), "custom")

        def system(src, key):
            return (get_matrix(src, "A", key, ns, ns), get_vector(src, "B", key, ns),
                    get_matrix(src, "C", key, no, ns), get_vector(src, "D", key, no))

        A, B, C, D = system(d, what)
        cont = d.get("continuous")
        if cont is not None:
            if not isinstance(cont, (list, tuple)) or len(cont) != 4:
                raise ValueError(f"{what}: continuous must be null or the list [A, B, C, D] "
                                 "of the continuous system")
            cont = system(dict(zip("ABCD", cont)), f"{what} continuous")
        parent = d.get("differentiator")
        design = None if parent is None else Differentiator.from_dict(parent)
        if design is not None and "method" not in d:
            raise ValueError('svf: a document with a differentiator needs its "method" (the '
                             'realisation is checked against the design; "custom" for data '
                             'that do not come from it)')
        f = cls(
            A=A, B=B, C=C, D=D, ts=get_number(d, "ts", what), orders=tuple(orders),
            delays=tuple(get_vector(d, "delays", what, no)), method=method,
            prewarp=get_number(d, "prewarp", what, None, none=True), continuous=cont,
            continuous_delays=(None if d.get("continuous_delays") is None else tuple(
                get_vector(d, "continuous_delays", what, no))),
            differentiator=design,
        )
        if design is not None and method != "custom":
            hint = ('set "method": "custom" to load matrices that do not come from the '
                    "design, or design the filter again")
            alpha, N = getattr(design, "alpha", None), design.N
            if design.family != "laguerre" or not float(alpha).is_integer() or alpha < 0:
                raise ValueError(f"{what}: the stored design {design!r} has no state-variable "
                                 f"realisation (a Laguerre design with integer alpha); {hint}")
            if int(alpha) + N + 1 != f.n_states:  # checked before designing: cheap
                raise ValueError(
                    f"{what}: the stored design has {int(alpha) + N + 1} states (alpha + N + "
                    f"1), the stored A has {f.n_states}; {hint}")
            if f.orders != tuple(range(f.order + 1)):
                raise ValueError(f"{what}: orders={list(f.orders)} must be 0..{f.order} for a "
                                 f"filter designed from a Laguerre design; {hint}")
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    g = design_svf(design, f.ts, f.order, method, f.prewarp)
            except (ValueError, ArithmeticError) as exc:  # OverflowError included
                raise ValueError(f"{what}: the stored design cannot be realised: {exc}; "
                                 f"{hint}") from None
            pairs = [("A", f.A, g.A, None), ("B", f.B, g.B, None), ("C", f.C, g.C, None),
                     ("D", f.D, g.D, None),
                     ("delays", np.array(f.delays), np.array(g.delays), f.ts)]
            if f.continuous is not None and g.continuous is not None:
                pairs += [(f"continuous {k}", m, n, None)
                          for k, m, n in zip("ABCD", f.continuous, g.continuous)]
            if f.continuous_delays is not None and g.continuous_delays is not None:
                pairs.append(("continuous_delays", np.array(f.continuous_delays),
                              np.array(g.continuous_delays), f.ts))
            check_realised_arrays(what, pairs, custom_hint=hint)
        scale = float(np.max(np.abs(f.A)))  # eigenvalues of A / scale: no overflow in LAPACK
        with np.errstate(over="ignore"):
            radius = 0.0 if scale == 0 else scale * float(
                np.max(np.abs(np.linalg.eigvals(f.A / scale))))
        if not radius < 1.0:
            warn(f"the loaded state-variable filter has an eigenvalue of A of magnitude "
                 f"{radius:.6g} on or outside the unit circle: it is unstable (its output grows "
                 "without bound); design it again with method='bilinear' or a smaller ts",
                 UnstableIIRWarning)
        return f

    def to_c(self, name: str) -> dict[str, str]:
        """C99 sources.  Header::

            typedef struct { double z[NAME_NSTATE]; } name_state;
            void name_init(name_state *s);                    /* rest */
            void name_init_steady(name_state *s, double x0);  /* constant-input steady state */
            void name_step_all(name_state *s, double x, double out[NAME_NOUT]);
            double name_step(name_state *s, double x);

        ``name_step_all`` writes the estimates of all orders (``out[r]`` of order
        ``NAME_ORDER_r``, listed in the header) and advances the state; ``name_step`` does the
        same and returns only the highest order (call one or the other per sample, not both).
        """
        name = check_c_name(name)
        return _svf_c(self, name)

    def __repr__(self) -> str:
        return (f"StateVariableFilter(orders={self.orders}, states={self.n_states}, "
                f"ts={self.ts!r}, delays={self.delays}, method={self.method!r})")


# ---------------------------------------------------------------------- block evaluation


def _block_matrices(A, B, C, D, M):
    ns = A.shape[0]
    P = [np.eye(ns)]
    for _ in range(M):
        P.append(P[-1] @ A)
    P = np.array(P)  # (M+1, ns, ns)
    CA = np.einsum("os,isn->ion", C, P[:M])  # (M, nout, ns): C A^i
    h = np.empty((M, C.shape[0]))
    h[0] = D
    h[1:] = np.einsum("ion,n->io", CA[: M - 1], B)  # C A^(i-1) B
    H = np.zeros((C.shape[0], M, M))
    for i in range(M):
        H[:, i, : i + 1] = h[i::-1].T
    W = np.einsum("isn,n->si", P[:M][::-1], B)  # (ns, M): W[:, j] = A^(M-1-j) B
    # per output o: rows 0..ns-1 give (C A^i)[o], rows ns.. the Toeplitz h[i - j] (a column
    # per sample i of the block)
    out = np.concatenate([CA.transpose(1, 2, 0), H.transpose(0, 2, 1)], axis=1)
    # groups of blocks add rounding with the transient growth of ||A^i|| (non-normal A of
    # high order): 32 blocks up to a growth of 1e2, 8 up to 1e3 (both within 1e-12 of the
    # block-by-block run on the designs of tests/test_fast_paths.py), else, and for a filter
    # that is not stable, block by block
    stable = np.all(np.isfinite(P)) and np.max(np.abs(np.linalg.eigvals(A))) < 1.0
    growth = max(float(np.linalg.norm(m, 2)) for m in P) if stable else np.inf
    G = _GROUP if growth <= 1e2 else 8 if growth <= 1e3 else 0
    return {"M": M, "P": P, "CA": CA, "H": H, "W": W, "out": np.ascontiguousarray(out),
            "groups": _group_matrices(P[M], G) if G else None}


#: m * n * k of one matrix product: below it OpenBLAS runs one thread (threads that wait
#: for each other on a shared machine cost more than they bring at these shapes)
_BLAS_WORK = 262144


def _products(a: np.ndarray, b: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """``a @ b`` (2-D) in slices of rows small enough for one BLAS thread."""
    if out is None:
        out = np.empty((a.shape[0], b.shape[1]))
    step = max(1, _BLAS_WORK // max(1, b.shape[0] * b.shape[1]))
    for i in range(0, a.shape[0], step):
        np.matmul(a[i:i + step], b, out=out[i:i + step])
    return out


def _group_matrices(PM: np.ndarray, G: int, depth: int = 0) -> dict:
    """The second level of blocks: ``G`` blocks of samples per group.  With ``Q[i] = PM^i``
    (PM = A^M, the transition over one block), the state at the start of block i of a group
    is ``Q[i] z + sum_{j<i} Q[i-1-j] d_j`` (z the state at the group's start, d_j the drive of
    block j): ``K`` holds the sums as one block-triangular matrix, ``E`` the group's end."""
    ns = PM.shape[0]
    Q = [np.eye(ns)]
    with np.errstate(over="ignore", invalid="ignore"):
        for _ in range(G):
            Q.append(Q[-1] @ PM)
    Q = np.array(Q)
    if not np.all(np.isfinite(Q)):
        return None  # an unstable filter: its block states go one by one
    K = np.zeros((G, ns, G, ns))
    for i in range(G):
        for j in range(i):
            K[i, :, j, :] = Q[i - 1 - j]
    E = np.concatenate([Q[G - 1 - j] for j in range(G)], axis=1)  # (ns, G ns)
    S = np.ascontiguousarray(Q[:G].transpose(2, 0, 1).reshape(ns, G * ns))  # S[n, (i, s)]
    # from group to group the recurrence has the same form, with the transition Q[G]: a
    # further level of groups (two levels more at most: 32^3 blocks need no more)
    nxt = None
    if depth < 2:
        G2 = _group_size(Q[G])
        nxt = _group_matrices(Q[G], G2, depth + 1) if G2 else None
    return {"G": G, "Q": Q, "K": K.reshape(G * ns, G * ns), "E": E, "S": S, "next": nxt}


def _group_size(T: np.ndarray) -> int:
    """Blocks per group for the transition ``T`` by the transient growth of its powers
    (see ``_block_matrices``): 32 up to 1e2, 8 up to 1e3, else 0 (one by one)."""
    Pk, growth = np.eye(T.shape[0]), 1.0
    with np.errstate(over="ignore", invalid="ignore"):
        for _ in range(_GROUP):
            Pk = Pk @ T
            growth = max(growth, float(np.linalg.norm(Pk, 2)) if np.all(np.isfinite(Pk))
                         else np.inf)
    return _GROUP if growth <= 1e2 else 8 if growth <= 1e3 else 0


def _block_states(blk, drive: np.ndarray, z0: np.ndarray) -> np.ndarray:
    """The state at the start of every block, ``Z[:, k + 1] = Z[:, k] A^M + drive[:, k]``,
    ``Z[:, 0] = z0``: groups of blocks by two matrix products each, then one small product
    per group (the only sequential part: len/(M G) steps)."""
    grp = blk["groups"]
    if grp is None:
        return _block_states_reference(blk, drive, z0)
    return _grouped_states(grp, drive, z0)


def _grouped_states(grp: dict, drive: np.ndarray, z0: np.ndarray) -> np.ndarray:
    """:func:`_block_states` by the groups ``grp`` (the states at the groups' starts by the
    next level of groups, or one small product per group)."""
    G = grp["G"]
    batch, nb, ns = drive.shape
    ng = -(-nb // G)
    dpad = np.zeros((batch, ng * G, ns))
    dpad[:, :nb] = drive
    Dg = dpad.reshape(batch * ng, G * ns)
    local = _products(Dg, grp["K"].T).reshape(batch, ng, G, ns)
    ends = _products(Dg, grp["E"].T).reshape(batch, ng, ns)
    nxt = grp["next"]
    if nxt is not None and ng > nxt["G"]:
        starts = _grouped_states(nxt, ends, z0)
    else:
        QGt = grp["Q"][G].T
        starts = np.empty((batch, ng, ns))
        z = z0
        for g in range(ng):
            starts[:, g] = z
            z = z @ QGt + ends[:, g]
    # Z[b, g, i] = Q[i] starts[b, g] + local[b, g, i]
    local += _products(starts.reshape(batch * ng, ns), grp["S"]).reshape(batch, ng, G, ns)
    return local.reshape(batch, ng * G, ns)[:, :nb]


def _block_states_reference(blk, drive: np.ndarray, z0: np.ndarray) -> np.ndarray:
    """:func:`_block_states` one block after the other (the reference of the tests, and the
    path of filters whose powers of A overflow)."""
    batch, nb, ns = drive.shape
    AMt = blk["P"][blk["M"]].T
    Z = np.empty((batch, nb, ns))
    z = np.array(z0, dtype=float)
    for k in range(nb):
        Z[:, k] = z
        z = z @ AMt + drive[:, k]
    return Z


def _run_blocks(blk, x, z0):
    """x (batch, n), z0 (batch, ns) -> out (nout, batch, n), zf (batch, ns)."""
    M = blk["M"]
    batch, n = x.shape
    nb = -(-n // M)
    pad = nb * M - n
    xp = np.concatenate([x, np.zeros((batch, pad))], axis=1) if pad else x
    U = xp.reshape(batch, nb, M)
    ns = z0.shape[1]
    nout = blk["H"].shape[0]
    drive = _products(U.reshape(batch * nb, M), blk["W"].T).reshape(batch, nb, ns)
    Z = _block_states(blk, drive, np.asarray(z0, dtype=float))
    # out[o, b, k, i] = (C A^i) z_bk + sum_j h[i - j] u_bkj: per output one BLAS product of
    # [z_bk, u_bk] (a row per block) with [C A^i; h[i - j]], written in time order
    zu = np.empty((batch * nb, ns + M))
    zu[:, :ns] = Z.reshape(batch * nb, ns)
    zu[:, ns:] = U.reshape(batch * nb, M)
    out = np.empty((nout, batch, nb * M))
    for o in range(nout):
        _products(zu, blk["out"][o], out=out[o].reshape(batch * nb, M))
    out = out[:, :, :n]
    r = n - (nb - 1) * M
    zl = Z[:, nb - 1]
    zf = zl @ blk["P"][r].T + U[:, nb - 1, :r] @ blk["W"][:, M - r:].T
    return out, zf


class SVFStream:
    """Sample-by-sample runner of a :class:`StateVariableFilter`.

    :meth:`step` returns the vector of estimates (one per order), :meth:`process` an array of
    shape ``(len(orders), len(chunk))``; any chunking equals :meth:`StateVariableFilter.apply`
    (to rounding: :meth:`process` evaluates blocks of samples at once).

    Parameters
    ----------
    filt : StateVariableFilter
        The filter to run.
    initial : {"zero", "steady"}
        ``"steady"``: the state is set from the first sample seen after creation or
        :meth:`reset` (the steady state of that constant input).
    nan_policy : {"raise", "propagate"}
        ``"raise"``: a non-finite sample raises ``ValueError`` naming its sample number
        (state unchanged); ``"propagate"``: it and every later output are NaN until
        :meth:`reset`.

    Attributes
    ----------
    state : ndarray
        The current state ``z`` (length ``n_states``).
    samples_seen : int
        Samples consumed since creation or the last :meth:`reset`.

    Notes
    -----
    Samples follow the rule of every stream (:func:`orthodiff._validation.check_sample`): a
    real number; str, bytes, bool, None and complex are a ``TypeError``.

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> f = od.Laguerre(alpha=3, N=1, T=1e-2).state_variable_filter(1e-3, order=2)
    >>> y = np.sin(np.arange(40) * 0.05)
    >>> s = f.stream()
    >>> parts = [s.process(y[:15]), s.step(y[15])[:, None], s.process(y[16:])]
    >>> out = np.concatenate(parts, axis=1)
    >>> out.shape, bool(np.allclose(out, f.apply(y), rtol=0, atol=1e-9))
    ((3, 40), True)
    """

    def __init__(self, filt: StateVariableFilter, *, initial: str = "zero",
                 nan_policy: str = "raise"):
        check_choice("initial", initial, INITIAL)
        check_choice("nan_policy", nan_policy, NAN_POLICIES)
        self.filter = filt
        self.initial = initial
        self.nan_policy = nan_policy
        self._unit = filt.steady_state(1.0)
        self.reset()

    def reset(self, x0: float | None = None) -> None:
        """Back to rest, or to the steady state of the constant ``x0``; with
        ``initial="steady"`` and no ``x0`` the next sample sets the state."""
        self._poisoned = False
        self._pending = self.initial == "steady" and x0 is None
        self.samples_seen = 0
        self.state = self._unit * (0.0 if x0 is None else check_real("x0", x0))

    def step(self, x) -> np.ndarray:
        """Consume one sample; return the ``len(orders)`` estimates (NaN once poisoned)."""
        x = check_sample(x, self.samples_seen, nan_policy=self.nan_policy)
        f = self.filter
        if not math.isfinite(x):
            self._poisoned = True
        if self._poisoned:
            self.samples_seen += 1
            return np.full(f.n_outputs, np.nan)
        state = self._unit * x if self._pending else self.state
        out = f.C @ state + f.D * x
        new = f.A @ state + f.B * x
        # finite sample: only overflow makes the sum non-finite (Python's sum is the cheapest)
        if not math.isfinite(sum(out.tolist()) + sum(new.tolist())):
            check_output_finite(np.r_[out, new], np.array([x]), f, what="x")
        self._pending = False
        self.state = new
        self.samples_seen += 1
        return out

    def process(self, chunk) -> np.ndarray:
        """Consume a 1-D chunk; return its estimates, shape ``(len(orders), len(chunk))``."""
        x = check_chunk(chunk, self.samples_seen, nan_policy=self.nan_policy)
        f = self.filter
        out = np.full((f.n_outputs, x.size), np.nan)
        if x.size == 0 or self._poisoned:
            self.samples_seen += x.size
            return out
        bad = ~np.isfinite(x)
        if bad.any():
            first = int(np.flatnonzero(bad)[0])
            if first:
                out[:, :first] = self.process(x[:first])
            self._poisoned = True
            self.samples_seen += x.size - first
            return out
        state = self._unit * float(x[0]) if self._pending else self.state
        with np.errstate(over="ignore", invalid="ignore"):
            y, zf = _run_blocks(f._blocks, x[None, :], state[None, :])
        check_output_finite(y, x, f, what="chunk")
        self._pending = False
        self.state = zf[0]
        self.samples_seen += x.size
        return y[:, 0, :]

    def __repr__(self) -> str:
        return f"SVFStream({self.filter!r}, initial={self.initial!r})"


def _svf_c(f: StateVariableFilter, name: str) -> dict[str, str]:
    M = name.upper()
    ns, no = f.n_states, f.n_outputs
    orders = "\n".join(f"#define {M}_ORDER_{r} {o}  /* delay {f.delays[r]!r} s */"
                       for r, o in enumerate(f.orders))
    info = c_comment(repr(f))
    h = f"""/* {name}.h - generated by orthodiff. C99, double precision.
 * {info}
 * State-variable filter (3.26): out = C z + D x; z <- A z + B x.
 * {name}_step_all writes the estimates of all orders into out[{M}_NOUT];
 * {name}_step returns only the highest order.  Call one of them per sample.
 */
#ifndef {M}_H
#define {M}_H

#ifdef __cplusplus
extern "C" {{
#endif

#define {M}_NSTATE {ns}
#define {M}_NOUT {no}
{orders}

typedef struct {{
    double z[{M}_NSTATE];
}} {name}_state;

void {name}_init({name}_state *s);
void {name}_init_steady({name}_state *s, double x0);
void {name}_step_all({name}_state *s, double x, double out[{M}_NOUT]);
double {name}_step({name}_state *s, double x);

#ifdef __cplusplus
}}
#endif

#endif /* {M}_H */
"""

    def mat(a):
        return ",\n".join("    {" + ", ".join(c_double(v) for v in row) + "}" for row in a)

    def vec(v):
        return "    " + ", ".join(c_double(x) for x in v)

    top = int(np.argmax(f.orders))
    c = f"""/* {name}.c - generated by orthodiff; see {name}.h. C99. */
#include "{name}.h"

static const double {name}_A[{M}_NSTATE][{M}_NSTATE] = {{
{mat(f.A)}
}};
static const double {name}_B[{M}_NSTATE] = {{
{vec(f.B)}
}};
static const double {name}_C[{M}_NOUT][{M}_NSTATE] = {{
{mat(f.C)}
}};
static const double {name}_D[{M}_NOUT] = {{
{vec(f.D)}
}};
/* steady state of a unit constant input, (I - A)^-1 B */
static const double {name}_zi[{M}_NSTATE] = {{
{vec(f.steady_state(1.0))}
}};

void {name}_init({name}_state *s)
{{
    int i;
    for (i = 0; i < {M}_NSTATE; ++i) {{
        s->z[i] = 0.0;
    }}
}}

void {name}_init_steady({name}_state *s, double x0)
{{
    int i;
    for (i = 0; i < {M}_NSTATE; ++i) {{
        s->z[i] = {name}_zi[i] * x0;
    }}
}}

void {name}_step_all({name}_state *s, double x, double out[{M}_NOUT])
{{
    int i, j;
    double zn[{M}_NSTATE];
    for (i = 0; i < {M}_NOUT; ++i) {{
        double acc = {name}_D[i] * x;
        for (j = 0; j < {M}_NSTATE; ++j) {{
            acc += {name}_C[i][j] * s->z[j];
        }}
        out[i] = acc;
    }}
    for (i = 0; i < {M}_NSTATE; ++i) {{
        double acc = {name}_B[i] * x;
        for (j = 0; j < {M}_NSTATE; ++j) {{
            acc += {name}_A[i][j] * s->z[j];
        }}
        zn[i] = acc;
    }}
    for (i = 0; i < {M}_NSTATE; ++i) {{
        s->z[i] = zn[i];
    }}
}}

double {name}_step({name}_state *s, double x)
{{
    double out[{M}_NOUT];
    {name}_step_all(s, x, out);
    return out[{top}];
}}
"""
    return {f"{name}.h": h, f"{name}.c": c}


# ---------------------------------------------------------------------- high-gain


@dataclass(frozen=True)
class HighGainDifferentiator:
    """The high-gain differentiator (3.24) with ``n`` states and time scale ``T``.

    ``x_1' = x_2 + (a_1/T)(f - x_1), ..., x_n' = (a_n/T^n)(f - x_1)``, i.e. ``A`` has the
    first column ``-a_k / T^k`` and ones on the superdiagonal, ``b_k = a_k / T^k``, with
    ``lambda^n + a_1 lambda^(n-1) + ... + a_n`` Hurwitz.  (The thesis' (3.24b)-(3.24c) index
    the coefficients inconsistently; this is the standard form of Khalil's observer.)  State
    ``x_k`` estimates ``f^(k-1)``.

    Parameters
    ----------
    n : int
        Number of states (derivatives 0..n-1), >= 1.
    T : float
        Time scale (the high-gain parameter epsilon), s.
    coefficients : tuple of float, optional
        ``(a_1, ..., a_n)``; default ``binom(n, k)``, i.e. the polynomial ``(lambda + 1)^n``,
        for which Corollary 3.2 holds.

    Examples
    --------
    >>> hg = HighGainDifferentiator(n=3, T=1e-2)
    >>> [(d.alpha, d.N, d.theta, k) for d, k in hg.laguerre_equivalents()]
    [(0.0, 2, 0.0, 0), (1.0, 1, 0.0, 1), (2.0, 0, 3.0, 2)]
    """

    n: int
    T: float
    coefficients: tuple | None = None

    def __post_init__(self):
        n = check_int("n", self.n, 1)
        object.__setattr__(self, "n", n)
        object.__setattr__(self, "T", check_positive("T", self.T))
        if self.coefficients is None:
            a = tuple(float(math.comb(n, k)) for k in range(1, n + 1))
        else:
            a = tuple(float(v) for v in self.coefficients)
            if len(a) != n:
                raise ValueError(f"coefficients={self.coefficients!r} must have n={n} entries")
            roots = np.roots(np.concatenate([[1.0], a]))
            if not np.all(roots.real < 0):
                raise ValueError(
                    f"coefficients={self.coefficients!r}: lambda^n + a_1 lambda^(n-1) + ... + "
                    "a_n must be Hurwitz (all roots with negative real part)")
        object.__setattr__(self, "coefficients", a)

    @property
    def binomial(self) -> bool:
        """True if the characteristic polynomial is ``(lambda + 1)^n`` (Corollary 3.2)."""
        return all(math.isclose(a, math.comb(self.n, k + 1), rel_tol=1e-12)
                   for k, a in enumerate(self.coefficients))

    def state_space(self):
        """``(A, B, C, D)``: C = I (all states are outputs), D = 0; B has shape (n, 1)."""
        n, T = self.n, self.T
        A = np.zeros((n, n))
        B = np.zeros((n, 1))
        for k in range(n):
            A[k, 0] = -self.coefficients[k] / T ** (k + 1)
            B[k, 0] = self.coefficients[k] / T ** (k + 1)
            if k + 1 < n:
                A[k, k + 1] = 1.0
        return A, B, np.eye(n), np.zeros((n, 1))

    def frequency_response(self, w) -> np.ndarray:
        """Responses of the states to f, shape ``(n,) + w.shape``.

        Closed form (no ill-conditioned solve with the ``T^-n`` entries of A):
        ``X_m / F = s^(m-1) Q_m(sT) / P(sT)``, ``P(u) = u^n + sum_j a_j u^(n-j)``,
        ``Q_m(u) = sum_{j>=m} a_j u^(n-j)``.
        """
        w = as_float_array("w", w)
        flat = np.atleast_1d(w).ravel()
        s = 1j * flat
        u = s * self.T
        n, a = self.n, self.coefficients
        P = u**n + sum(a[j - 1] * u ** (n - j) for j in range(1, n + 1))
        out = np.empty((n, flat.size), dtype=complex)
        for m in range(1, n + 1):
            Q = sum(a[j - 1] * u ** (n - j) for j in range(m, n + 1))
            out[m - 1] = s ** (m - 1) * Q / P
        return out.reshape((n,) + w.shape)

    def laguerre_equivalents(self) -> list:
        """Corollary 3.2: ``[(Laguerre(alpha=m-1, N=n-m, T, theta=0), m-1) for m = 1..n]``;
        state ``x_m`` converges to the order-(m-1) estimate of that design (for m = n,
        N = 0 and the design is the minimal-delay one, ``theta="min-delay"`` = n, delay nT).
        Requires the binomial coefficients (``ValueError`` otherwise)."""
        from ..families.laguerre import Laguerre

        if not self.binomial:
            raise ValueError(
                f"coefficients={self.coefficients!r}: Corollary 3.2 needs the characteristic "
                "polynomial (lambda + 1)^n, i.e. a_k = binom(n, k)")
        out = []
        for m in range(1, self.n + 1):
            N = self.n - m
            theta = 0.0 if N > 0 else "min-delay"
            out.append((Laguerre(alpha=float(m - 1), N=N, T=self.T, theta=theta), m - 1))
        return out

    def delays(self) -> tuple:
        """Low-frequency delay (s) of every state: ``-d/ds [H_m(s)/s^(m-1)]`` at 0."""
        # H_m(s) = s^(m-1) Q_m(s)/P(s), Q_m(s) = sum_{j=m}^{n} a_j T^-j s^(n-j),
        # P(s) = s^n + sum_j a_j T^-j s^(n-j); delay = P'(0)/P(0) - Q_m'(0)/Q_m(0)
        n, T, a = self.n, self.T, self.coefficients
        P0, P1 = a[n - 1] / T**n, (a[n - 2] / T ** (n - 1) if n >= 2 else 1.0)
        out = []
        for m in range(1, n + 1):
            Q0 = a[n - 1] / T**n
            Q1 = (a[n - 2] / T ** (n - 1) if m <= n - 1 else 0.0) if n >= 2 else 0.0
            out.append(P1 / P0 - Q1 / Q0)
        return tuple(out)

    def simulate(self, t, f, x0=None) -> np.ndarray:
        """Continuous solution by :func:`scipy.signal.lsim` (input linearly interpolated);
        returns the states, shape ``(n, len(t))``."""
        A, B, C, D = self.state_space()
        t = as_float_array("t", t)
        f = as_float_array("f", f)
        _, _, x = signal.lsim((A, B, C, D), f, t, X0=x0)
        return np.atleast_2d(x.T) if self.n > 1 else x[None, :]

    def discretize(self, ts: float, method: str = "bilinear",
                   prewarp: float | None = None) -> StateVariableFilter:
        """Discrete state-variable filter whose outputs are the states (orders 0..n-1) with
        their own delays (``delays()`` plus the method's shift: not matched).

        Warns ``InexactHoldWarning`` (as :func:`design_svf`) when ``method`` is ``"zoh"``
        with ``n > 2`` or ``"foh"`` with ``n > 3``: the hold does not reproduce polynomials
        of degree ``n - 1``, so the highest states leak at low frequencies."""
        ts = check_positive("ts", ts)
        prewarp = _check_method(ts, method, prewarp)
        if method not in METHODS:  # pragma: no cover - checked above
            raise ValueError(method)
        _check_hold(method, self.n - 1, stacklevel=3)
        ss = self.state_space()
        A, B, C, D = _c2d(ss, ts, method, prewarp)
        c = 1.0 if prewarp is None else (prewarp * ts / 2) / math.tan(prewarp * ts / 2)
        shift = {"bilinear": lambda l: 0.0, "euler": lambda l: -l * ts / 2,
                 "backward_diff": lambda l: l * ts / 2, "zoh": lambda l: ts / 2,
                 "foh": lambda l: 0.0}[method]
        cont = self.delays()
        delays = tuple(c * tau + shift(l) for l, tau in enumerate(cont))
        return StateVariableFilter(
            A=A, B=B, C=C, D=D, ts=ts, orders=tuple(range(self.n)), delays=delays,
            method=method, prewarp=prewarp, continuous=(ss[0], ss[1][:, 0], ss[2], ss[3][:, 0]),
            continuous_delays=cont, differentiator=None)
