"""Linear regressions from a linear model's terms, filtered by differentiators (thesis 5.3).

A linear differential model such as ``phi_J'' = th1 phi_J + th2 phi_J' + th3 phi_B' + th4 u``
contains derivatives of measured signals that are not available.  Convolving the whole
equation with one differentiator kernel ``g`` (a modulating function) replaces every
``f^(k)`` by ``hat f^(k) = g^(k) * f``, which is computable: the FIR filters of orders
``0..k`` discretized from the *same* design share its window and its delay, so the filtered
equation ``hat lhs = hat phi^T theta`` holds at every sample after the warm-up.

A bank of differentiators (different ``alpha, beta``, or windows) yields several such
equations per sample (the algebraic approach (5.20), or the square ``Phi`` that DREM needs).

Model strings
-------------
``"d2(phiJ) = phiJ + d1(phiJ) + d1(phiB) + u"``: the left-hand side is a sum of terms, each
right-hand term is one regressor column (so one unknown parameter).  A term is
``[coef *] dK(name)`` or ``[coef *] name``, with an optional sign; ``dK`` is the K-th
derivative.  ``"d4(y) = -d2(y) - y"`` is (5.19) with ``phi = -[y'', y]``.

:func:`model_regression` builds the filtered regression; :func:`identify` builds it and runs
one of the :data:`ESTIMATORS` on it.  Both take ``(signals, model, ts, differentiator)`` in
that order.
"""

from __future__ import annotations

import functools
import numbers
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from .._validation import NAN_POLICIES as FILTER_NAN_POLICIES
from .._validation import as_float_array, check_choice, check_int, check_positive, warn
from ..discrete.fir import METHODS as FIR_METHODS
from ..discrete.fir import taps_of_cells
from .estimators import (
    DREM,
    GDREM,
    NAN_POLICIES,
    AlgebraicLS,
    ExcitationReport,
    Gradient,
    ModifiedDREM,
    check_identifiable,
    least_squares,
)
from .extensions import extend_delay

__all__ = [
    "ESTIMATORS",
    "Term",
    "parse_model",
    "Regression",
    "model_regression",
    "identify",
    "Identification",
]

#: The estimators :func:`identify` can run (its ``estimator=`` argument).
ESTIMATORS = ("ls", "gdrem", "drem", "modified-drem", "gradient", "algebraic")


def __getattr__(name: str):
    if name == "METHODS":
        warn("orthodiff.estimation.regression.METHODS is deprecated; use "
             "orthodiff.estimation.ESTIMATORS", DeprecationWarning)
        return ESTIMATORS
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


class Term(NamedTuple):
    """One term ``coef * d^order/dt^order signal`` of a linear model.

    Parameters
    ----------
    signal : str
        Name of the measured signal.
    order : int
        Derivative order (0: the signal itself).
    coef : float
        Constant factor.

    Examples
    --------
    >>> from orthodiff import estimation as est
    >>> est.Term("x", 2, -0.5)
    Term(signal='x', order=2, coef=-0.5)
    """

    signal: str
    order: int = 0
    coef: float = 1.0

    def label(self) -> str:
        """The term as it is written in a model string.

        Returns
        -------
        str

        Examples
        --------
        >>> from orthodiff import estimation as est
        >>> est.Term("x", 2, -0.5).label(), est.Term("u").label(), est.Term("x", 1, -1).label()
        ('-0.5*d2(x)', 'u', '-d1(x)')
        """
        body = f"d{self.order}({self.signal})" if self.order else self.signal
        if self.coef == 1.0:
            return body
        if self.coef == -1.0:
            return "-" + body
        return f"{self.coef:g}*{body}"


_TERM = re.compile(
    r"^\s*(?P<coef>[0-9.]+(?:[eE][-+]?\d+)?\s*\*)?\s*"
    r"(?:d(?P<k>\d+)\(\s*(?P<dn>[A-Za-z_][\w.]*)\s*\)|(?P<n>[A-Za-z_][\w.]*))\s*$"
)


def _split_signed(text: str) -> list[tuple[str, str]]:
    """Split at top-level '+'/'-' (not the sign of a number's exponent): [(sign, body)]."""
    parts, sign, buf = [], "", ""
    for i, ch in enumerate(text):
        exponent = ch in "+-" and i > 1 and text[i - 1] in "eE" and text[i - 2].isdigit()
        if ch in "+-" and not exponent:
            if buf.strip():
                parts.append((sign, buf))
                sign = ""
            # consecutive signs multiply: "+ -x" is "-x", "- -x" is "+x"
            sign = "-" if (sign == "-") != (ch == "-") else "+"
            buf = ""
        else:
            buf += ch
    if not buf.strip():
        raise ValueError(f"{text!r} ends with a sign")
    parts.append((sign, buf))
    return parts


def _parse_side(text: str, where: str) -> list[Term]:
    text = text.strip()
    if not text:
        raise ValueError(f"the {where} of the model is empty")
    parts = _split_signed(text)
    terms = []
    for sign, body in parts:
        m = _TERM.match(body)
        if m is None:
            raise ValueError(
                f"cannot read the term {sign + body.strip()!r} in the {where}; write "
                "'[coef *] dK(name)' or '[coef *] name'"
            )
        coef = float(m.group("coef").rstrip("* ")) if m.group("coef") else 1.0
        if sign == "-":
            coef = -coef
        if m.group("dn"):
            terms.append(Term(m.group("dn"), int(m.group("k")), coef))
        else:
            terms.append(Term(m.group("n"), 0, coef))
    return terms


def parse_model(model: str) -> tuple[list[Term], list[list[Term]]]:
    """Parse ``"lhs = rhs"`` into (lhs terms, one list of terms per regressor column).

    Parameters
    ----------
    model : str
        ``"lhs = rhs"`` with one ``=``; each side a sum of terms ``[coef *] dK(name)`` or
        ``[coef *] name`` with optional signs (see the module docstring).

    Returns
    -------
    lhs : list of Term
        The left-hand side (summed).
    rhs : list of list of Term
        One single-term list per right-hand term, i.e. per regressor column.

    Raises
    ------
    ValueError
        If a term cannot be read or there is not exactly one ``=``.

    Examples
    --------
    >>> from orthodiff.estimation import parse_model
    >>> lhs, rhs = parse_model("d2(x) = x + -1*d1(x) + 2*u")
    >>> lhs, [r[0].label() for r in rhs]
    ([Term(signal='x', order=2, coef=1.0)], ['x', '-d1(x)', '2*u'])
    """
    if not isinstance(model, str) or model.count("=") != 1:
        raise ValueError(f"model={model!r} must be a string 'lhs = rhs' with one '='")
    left, right = model.split("=")
    lhs = _parse_side(left, "left-hand side")
    rhs = [[t] for t in _parse_side(right, "right-hand side")]
    return lhs, rhs


def _as_terms(spec, where: str) -> list[Term]:
    if isinstance(spec, Term):
        return [spec]
    if isinstance(spec, tuple) and spec and isinstance(spec[0], str):
        return [Term(*spec)]
    if isinstance(spec, str):
        return [Term(spec)]
    out = []
    for s in spec:
        out.extend(_as_terms(s, where))
    if not out:
        raise ValueError(f"the {where} has no terms")
    return out


def _as_model(model, rhs=None):
    if rhs is None:
        if isinstance(model, str):
            return parse_model(model)
        lhs, rhs = model
    else:
        lhs = model
    lhs_t = _as_terms(lhs, "left-hand side")
    cols = [_as_terms(c, "regressor") for c in rhs]
    if not cols:
        raise ValueError("the model has no regressors (right-hand side is empty)")
    for t in lhs_t + [t for c in cols for t in c]:
        check_int(f"order of {t.signal!r}", t.order, 0)
    return lhs_t, cols


@dataclass(frozen=True, eq=False)
class Regression:
    """Filtered regression ``Y = Phi theta``, made by :func:`model_regression`.

    Parameters
    ----------
    Y : ndarray (n, n_eq)
        One equation per differentiator of the bank.
    Phi : ndarray (n, n_eq, n_params)
        The filtered regressors.
    ts : float
        Sampling period (s).
    start : int
        First sample where every equation is available (after the longest warm-up).
    delays : tuple of float
        Delay (s) of each equation: sample ``k`` of equation ``j`` describes time
        ``t_k - delays[j]``.
    names : tuple of str
        Label of each regressor column (parameter).
    lhs : str
        Label of the left-hand side.
    filters : tuple of dict
        ``filters[j][order]`` is the FIR filter of equation ``j`` for that derivative order.

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> from orthodiff import estimation as est
    >>> ts = 1e-2; t = np.arange(0, 1, ts)
    >>> d = od.Jacobi(alpha=2, beta=2, N=0, T=0.2)
    >>> reg = est.model_regression({"x": t**2, "u": 2 * t}, "d1(x) = u", ts, d)
    >>> reg.names, reg.lhs, reg.n_eq, reg.start
    (('u',), 'd1(x)', 1, 19)
    >>> float(np.round(est.least_squares(*reg.valid()), 9)[0])
    1.0
    """

    Y: np.ndarray
    Phi: np.ndarray
    ts: float
    start: int
    delays: tuple[float, ...]
    names: tuple[str, ...]
    lhs: str
    filters: tuple = field(repr=False, default=())

    @property
    def n_eq(self) -> int:
        """Number of equations per sample (differentiators in the bank).

        Examples
        --------
        >>> import numpy as np, orthodiff as od
        >>> from orthodiff import estimation as est
        >>> bank = [od.Jacobi(alpha=a, beta=2, N=0, T=0.2) for a in (2, 3)]
        >>> est.model_regression({"x": np.ones(50)}, "d1(x) = x", 1e-2, bank).n_eq
        2
        """
        return self.Y.shape[1]

    @property
    def y(self) -> np.ndarray:
        """``(n,)`` left-hand side of a single-differentiator regression.

        Examples
        --------
        >>> import numpy as np, orthodiff as od
        >>> from orthodiff import estimation as est
        >>> d = od.Jacobi(alpha=2, beta=2, N=0, T=0.2)
        >>> est.model_regression({"x": np.ones(50)}, "d1(x) = x", 1e-2, d).y.shape
        (50,)
        """
        self._single()
        return self.Y[:, 0]

    @property
    def phi(self) -> np.ndarray:
        """``(n, n_params)`` regressor of a single-differentiator regression.

        Examples
        --------
        >>> import numpy as np, orthodiff as od
        >>> from orthodiff import estimation as est
        >>> d = od.Jacobi(alpha=2, beta=2, N=0, T=0.2)
        >>> est.model_regression({"x": np.ones(50)}, "d1(x) = x", 1e-2, d).phi.shape
        (50, 1)
        """
        self._single()
        return self.Phi[:, 0, :]

    def _single(self):
        if self.n_eq != 1:
            raise ValueError(
                f"this regression has n_eq={self.n_eq} equations (a bank); use Y and Phi"
            )

    def valid(self) -> tuple[np.ndarray, np.ndarray]:
        """``(Y, Phi)`` from ``start`` on (warm-up removed).

        Returns
        -------
        Y : ndarray (n - start, n_eq)
        Phi : ndarray (n - start, n_eq, n_params)

        Examples
        --------
        >>> import numpy as np, orthodiff as od
        >>> from orthodiff import estimation as est
        >>> d = od.Jacobi(alpha=2, beta=2, N=0, T=0.2)
        >>> reg = est.model_regression({"x": np.ones(50)}, "d1(x) = x", 1e-2, d)
        >>> Y, Phi = reg.valid()
        >>> Y.shape, bool(np.isfinite(Phi).all())
        ((31, 1), True)
        """
        return self.Y[self.start:], self.Phi[self.start:]


def _is_design(x) -> bool:
    """A continuous design, or a non-empty bank of them."""
    if hasattr(x, "discretize"):
        return True
    return (isinstance(x, Sequence) and not isinstance(x, str) and len(x) > 0
            and all(hasattr(d, "discretize") for d in x))


def _is_real(x) -> bool:
    return isinstance(x, numbers.Real) and not isinstance(x, bool)


def _legacy_ts_order(func):
    """Accept the 0.1 order ``(signals, model, differentiator, ts)`` with a warning.

    The swap is unambiguous: a design (or bank) where ``ts`` belongs, and a real number (or
    ``ts=``) where the design belongs.
    """

    @functools.wraps(func)
    def wrapper(signals, model, *args, **kwargs):
        old = None
        if args and _is_design(args[0]):
            if len(args) >= 2 and _is_real(args[1]) and "differentiator" not in kwargs:
                old, args = True, (args[1], args[0]) + tuple(args[2:])
            elif len(args) == 1 and "ts" in kwargs and "differentiator" not in kwargs:
                old, args = True, (kwargs.pop("ts"), args[0])
        if old:
            warn(f"{func.__name__}(signals, model, differentiator, ts) is deprecated; use "
                 f"{func.__name__}(signals, model, ts, differentiator)", DeprecationWarning)
        return func(signals, model, *args, **kwargs)

    return wrapper


@_legacy_ts_order
def model_regression(
    signals: Mapping,
    model,
    ts: float,
    differentiator,
    *,
    rhs=None,
    method: str = "midpoint",
    normalize: str | None = "poly",
    nan_policy: str = "raise",
) -> Regression:
    """Build ``Y = Phi theta`` from a linear model by filtering measured signals.

    Parameters
    ----------
    signals : mapping name -> array (n,)
        Sampled signals (a dict, or a pandas DataFrame / numpy structured array by column).
    model : str or (lhs, rhs)
        ``"d2(x) = x + d1(x) + u"`` (see the module docstring) or term lists:
        ``lhs`` a :class:`Term` (or ``(signal, order, coef)`` tuple) or list of them,
        ``rhs`` a list with one term (or list of terms, summed) per regressor column.
    ts : float
        Sampling period (s).
    differentiator : Differentiator or sequence of Differentiator
        One design (``n_eq = 1``) or a bank (one equation per design).  Each design is
        discretized for every order the model needs; all terms of an equation share the
        design's window and delay.
    rhs : list, optional
        The regressor columns when ``model`` is only the left-hand side.
    method : {"midpoint", "trapezoidal", "zoh", "foh"}
        FIR quadrature rule, passed to :meth:`Differentiator.discretize`.
    normalize : {"poly", "doe", "moment", None}
        Tap correction, passed to :meth:`Differentiator.discretize`.
    nan_policy : {"raise", "propagate"}
        For NaN/inf in the signals (passed to ``FIRFilter.apply``).

    Returns
    -------
    Regression

    Notes
    -----
    orthodiff 0.1 took ``(signals, model, differentiator, ts)``; that order (a design where
    ``ts`` belongs and a number after it, or ``ts=`` by keyword) still works for one release
    with a ``DeprecationWarning``.

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> from orthodiff import estimation as est
    >>> ts = 1e-3; t = np.arange(0, 2, ts); w = 7.0
    >>> d = od.Jacobi.from_cutoff(200.0, alpha=4, beta=4, N=0, ts=ts)
    >>> reg = est.model_regression({"y": np.sin(w * t)}, "d2(y) = -y", ts, d)
    >>> theta = est.least_squares(reg.y, reg.phi)
    >>> round(float(np.sqrt(theta[0])), 4)
    7.0
    """
    check_choice("nan_policy", nan_policy, FILTER_NAN_POLICIES)
    return _build_regression(
        signals, model, ts, differentiator, rhs=rhs, method=method, normalize=normalize,
        nan_policy=nan_policy,
        nan_hint="pass nan_policy='propagate' (the equations whose filter window holds such "
        "a sample become NaN)")


def _build_regression(signals, model, ts, differentiator, *, rhs, method, normalize,
                      nan_policy: str, nan_hint: str) -> Regression:
    """:func:`model_regression`; ``nan_hint`` is the remedy the NaN error of the caller names."""
    ts = check_positive("ts", ts)
    lhs, cols = _as_model(model, rhs)
    designs = list(differentiator) if isinstance(differentiator, Sequence) else [differentiator]
    if not designs:
        raise ValueError("differentiator is an empty bank")
    for d in designs:
        if not hasattr(d, "discretize"):
            raise ValueError(
                f"differentiator {d!r} is not a continuous design (od.Jacobi, od.Laguerre, "
                "od.Hermite)"
            )
    needed = {(t.signal, t.order) for t in lhs + [t for c in cols for t in c]}
    data = {}
    n = None
    for name in sorted({s for s, _ in needed}):
        try:
            col = signals[name]
        except (KeyError, IndexError, ValueError):
            raise ValueError(
                f"signal {name!r} used by the model is missing; available: "
                f"{list(signals.keys()) if hasattr(signals, 'keys') else '?'}"
            ) from None
        arr = as_float_array(name, col)
        if arr.ndim != 1:
            raise ValueError(f"signal {name!r} has shape {arr.shape}; expected (n,)")
        if n is None:
            n = arr.size
        elif arr.size != n:
            raise ValueError(f"signal {name!r} has {arr.size} samples, others have {n}")
        bad = ~np.isfinite(arr)
        if nan_policy == "raise" and bad.any():
            raise ValueError(
                f"signal {name!r} contains NaN or inf at sample {int(np.argmax(bad))} "
                f"(counted from 0; {int(bad.sum())} of {arr.size} samples are not finite); "
                f"clean the data or {nan_hint}"
            )
        data[name] = arr
    orders = sorted({k for _, k in needed})
    _check_windows_fit(designs, orders, n, ts, method)
    Ys, Phis, delays, filters, starts = [], [], [], [], []
    for d in designs:
        bank = {k: d.discretize(ts, order=k, method=method, normalize=normalize) for k in orders}
        dl = {round(f.delay, 12) for f in bank.values()}
        if len(dl) != 1:  # pragma: no cover - a core invariant
            raise ValueError(f"the filters of {d!r} do not share one delay: {sorted(dl)}")
        cache = {}

        def filt(term, bank=bank, cache=cache):
            key = (term.signal, term.order)
            if key not in cache:
                cache[key] = bank[term.order].apply(data[term.signal], nan_policy=nan_policy)
            return term.coef * cache[key]

        Ys.append(sum(filt(t) for t in lhs))
        Phis.append(np.stack([sum(filt(t) for t in c) for c in cols], axis=1))
        delays.append(float(next(iter(bank.values())).delay))
        filters.append(bank)
        starts.append(max(f.window for f in bank.values()) - 1)
    Y = np.stack(Ys, axis=1)
    Phi = np.stack(Phis, axis=1)
    names = tuple(" + ".join(t.label() for t in c) for c in cols)
    return Regression(
        Y=Y, Phi=Phi, ts=ts, start=max(starts), delays=tuple(delays), names=names,
        lhs=" + ".join(t.label() for t in lhs), filters=tuple(filters),
    )


def _check_windows_fit(designs, orders, n: int, ts: float, method) -> None:
    """Refuse a differentiator whose FIR window is longer than the ``n`` samples of the
    signals, before any tap is computed: the window is counted by ``fir_window`` (as in
    :func:`orthodiff.differentiate`), so a window of millions of samples costs nothing here."""
    check_choice("method", method, FIR_METHODS)
    for d in designs:
        windows = {k: d.fir_window(ts, order=k) for k in orders}
        k = max(orders, key=lambda o: windows[o][1])
        realised, cells = windows[k]
        taps = taps_of_cells(cells, method)
        if taps > n:
            which = (f"the order-{k} filter of {realised!r}"
                     if len({c for _, c in windows.values()}) > 1 else f"{realised!r}")
            raise ValueError(
                f"the signals have {n} samples, fewer than the filter window of "
                f"{taps} samples (T={realised.T!r} s, ts={ts!r} s) of {which}: "
                "record a longer signal, or shorten the window (a higher cutoff or a "
                "smaller T)"
            )


# ---------------------------------------------------------------------------- identify


@dataclass(frozen=True, eq=False)
class Identification:
    """Result of :func:`identify`.

    Parameters
    ----------
    theta : ndarray (n_params,)
        The estimates (for online estimators: the mean of the last ``tail`` estimates, as in
        thesis 5.3.3).
    names : tuple of str
        Regressor label of each parameter.
    estimator : str
        The estimator that was run (one of :data:`ESTIMATORS`).
    regression : Regression
        The filtered regression.
    trajectory : ndarray (n, n_params) or None
        The online estimates (None for ``"ls"``).
    report : ExcitationReport or None
        The online estimator's report (None for ``"ls"``).
    residual_rms : float
        RMS of ``Y - Phi theta`` over the valid samples.
    not_adapted : tuple of str
        The parameters an online estimator did not determine (never adapted, or only in a
        combination the regressor cannot split): their ``theta`` is the initial value or
        depends on it.  Empty for ``"ls"`` and for a run that adapted every parameter.

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> from orthodiff import estimation as est
    >>> ts = 1e-2; t = np.arange(0, 1, ts)
    >>> d = od.Jacobi(alpha=2, beta=2, N=0, T=0.2)
    >>> res = est.identify({"x": t**2, "u": 2 * t}, "d1(x) = u", ts, d)
    >>> res.estimator, res.names, np.round(res.theta, 9).tolist()
    ('ls', ('u',), [1.0])
    """

    theta: np.ndarray
    names: tuple[str, ...]
    estimator: str
    regression: Regression
    trajectory: np.ndarray | None
    report: ExcitationReport | None
    residual_rms: float
    not_adapted: tuple[str, ...] = ()

    @property
    def method(self) -> str:
        """Deprecated: :attr:`estimator`."""
        warn("Identification.method is deprecated; use Identification.estimator",
             DeprecationWarning)
        return self.estimator

    def table(self) -> str:
        """The estimates as a text table, one line per parameter, and the residual RMS.

        Returns
        -------
        str

        Examples
        --------
        >>> import numpy as np, orthodiff as od
        >>> from orthodiff import estimation as est
        >>> ts = 1e-2; t = np.arange(0, 1, ts)
        >>> d = od.Jacobi(alpha=2, beta=2, N=0, T=0.2)
        >>> print(est.identify({"x": t**2, "u": 2 * t}, "d1(x) = u", ts, d).table())
        ... # doctest: +ELLIPSIS
        d1(x) = sum theta_i * regressor_i   (ls)
          u   1
          residual RMS ...
        """
        w = max(len(s) for s in self.names)
        lines = [f"{self.regression.lhs} = sum theta_i * regressor_i   ({self.estimator})"]
        lines += [f"  {s:<{w}}  {v: .6g}" + ("   (not adapted)"
                                              if s in self.not_adapted else "")
                  for s, v in zip(self.names, self.theta)]
        lines.append(f"  residual RMS {self.residual_rms:.4g}")
        return "\n".join(lines)


def _make_estimator(estimator: str, gain, p: float, rtol: float):
    if estimator == "gradient":
        return Gradient(gain)
    if estimator == "algebraic":
        return AlgebraicLS(rtol=rtol)
    if estimator == "drem":
        return DREM(gain)
    if estimator == "modified-drem":
        return ModifiedDREM(gain, p=p, rtol=rtol)
    return GDREM(gain, p=p, rtol=rtol)


def identify(
    signals: Mapping,
    model,
    ts: float,
    differentiator,
    *,
    estimator: str = "ls",
    method: str = "midpoint",
    normalize: str | None = "poly",
    delays: Sequence[int] | None = None,
    gain=1.0,
    p: float = 1.0,
    tail: int = 100,
    rtol: float = 1e-9,
    nan_policy: str = "raise",
) -> Identification:
    """Identify the parameters of a linear model from sampled signals.

    Parameters
    ----------
    signals : mapping name -> array (n,)
        E.g. the columns of a CSV file.
    model : str or (lhs, rhs)
        See :func:`model_regression`, e.g. ``"d2(phiJ) = phiJ + d1(phiJ) + d1(phiB) + u"``.
    ts : float
        Sampling period (s).
    differentiator : Differentiator or sequence
        Design(s) used as modulating function(s).
    estimator : {"ls", "gdrem", "drem", "modified-drem", "gradient", "algebraic"}
        ``"ls"``: offline least squares over all valid samples.  The online estimators run
        on the regression extended by ``delays`` (default: multiples of the filter window)
        unless a bank already gives enough equations; the gradient estimator runs on the
        regression as it is.
    method : {"midpoint", "trapezoidal", "zoh", "foh"}
        FIR quadrature rule of the differentiators (as in :func:`model_regression`).  An
        estimator name here is the deprecated spelling of ``estimator=`` (orthodiff 0.1) and
        gives a ``DeprecationWarning``.
    normalize : {"poly", "doe", "moment", None}
        Tap correction of the differentiators (as in :func:`model_regression`).
    delays : sequence of int, optional
        Delays in samples for the extension (DREM family, algebraic).
    gain : float or array
        Adaptation gain(s) of the online estimators (see :class:`GDREM`).
    p : float > 0
        Exponent of gDREM and the modified DREM.
    tail : int >= 1
        Number of final online estimates averaged into ``theta``.
    rtol : float in [0, 1)
        Relative rank tolerance of gDREM, the modified DREM and the algebraic approach.
    nan_policy : {"raise", "omit"}
        ``"raise"`` (default) refuses NaN or inf in the signals; ``"omit"`` leaves out the
        equations whose filter window holds such a sample.

    Returns
    -------
    Identification

    Raises
    ------
    IdentifiabilityError
        For every estimator, if the filtered regression is rank deficient over the whole
        record (e.g. a duplicated regressor, ``d1(x) = x + w + u`` with ``w = x``): the rank
        counts the singular values above ``max(M, N) * eps * s_max`` of the stacked,
        column-normalised regressor; the message names the collinear regressors.
    ValueError
        If a differentiator's filter window is longer than the signals (checked before any
        filter is designed), or an argument breaks its rule.

    Warns
    -----
    NotAdaptedWarning
        If an online estimator left parameters at their initial value (listed in
        :attr:`Identification.not_adapted`).

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> from orthodiff import estimation as est
    >>> ts = 1e-3; t = np.arange(0, 3, ts)
    >>> u = np.sin(3 * t) + np.sin(11 * t)
    >>> x = (np.sin(3 * t) - 3 * np.cos(3 * t)) / 10 + (np.sin(11 * t) - 11 * np.cos(11 * t)) / 122
    >>> d = od.Jacobi.from_cutoff(100.0, alpha=3, beta=3, N=0, ts=ts)
    >>> res = est.identify({"x": x, "u": u}, "d1(x) = x + u", ts, d)
    >>> np.round(res.theta, 3).tolist()
    [-1.0, 1.0]
    >>> res = est.identify({"x": x, "u": u}, "d1(x) = x + u", ts, d, estimator="gdrem", gain=1e3)
    >>> np.round(res.theta, 3).tolist()
    [-1.0, 1.0]
    """
    if isinstance(method, str) and method in ESTIMATORS:
        if estimator not in ("ls", method):
            raise ValueError(
                f"method={method!r} (the deprecated name of estimator=) contradicts "
                f"estimator={estimator!r}; give only estimator={method!r}"
            )
        warn(f"identify(..., method={method!r}) is deprecated; use estimator={method!r} "
             "(method= is the FIR quadrature rule, as in discretize)", DeprecationWarning)
        estimator, method = method, "midpoint"
    check_choice("estimator", estimator, ESTIMATORS)
    check_choice("method", method, FIR_METHODS)
    check_choice("nan_policy", nan_policy, NAN_POLICIES)
    tail = check_int("tail", tail, 1)
    reg = _build_regression(
        signals, model, ts, differentiator, rhs=None, method=method, normalize=normalize,
        nan_policy="raise" if nan_policy == "raise" else "propagate",
        nan_hint="pass nan_policy='omit' (the equations whose filter window holds such a "
        "sample are left out)")
    Y, Phi = reg.valid()
    n_params = Phi.shape[2]
    traj = report = None
    not_adapted: tuple[str, ...] = ()
    if estimator == "ls":
        theta = least_squares(Y, Phi, names=reg.names)
    else:
        # no estimator separates regressors that are collinear over the whole record
        check_identifiable(Phi, names=reg.names)
        est = _make_estimator(estimator, gain, p, rtol)
        if estimator != "gradient" and reg.n_eq < n_params:
            if reg.n_eq != 1:
                raise ValueError(
                    f"a bank of {reg.n_eq} differentiators gives fewer equations than "
                    f"n_params={n_params}; add differentiators or use one with delays"
                )
            if delays is None:
                w = max(f.window for f in reg.filters[0].values())
                delays = [w * j for j in range(1, n_params)]
            Y, Phi = extend_delay(Y[:, 0], Phi[:, 0, :], delays)
        run = est.run(Y, Phi, ts, nan_policy="omit", names=reg.names)
        traj, report = run.theta, run.report
        theta = run.tail_mean(tail)
        not_adapted = tuple(nm for nm, bad in zip(reg.names, run.not_adapted) if bad)
    Yv, Phiv = reg.valid()
    res = Yv - np.einsum("kjp,p->kj", Phiv, theta)
    rms = float(np.sqrt(np.nanmean(res**2)))
    return Identification(
        theta=np.asarray(theta), names=reg.names, estimator=estimator, regression=reg,
        trajectory=traj, report=report, residual_rms=rms, not_adapted=not_adapted,
    )
