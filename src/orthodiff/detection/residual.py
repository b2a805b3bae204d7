"""Residual generators: linear combinations of differentiator outputs of known signals.

A residual is ``r = post( sum_j gain_j * (f_j applied to input_j) )`` where the ``f_j`` are
discrete realisations (FIR, IIR, recursive, ...) of differentiators that share one delay, and
``post`` an optional further filter (the notch of 4.1.3).  The collision residual (4.2) is
``M g''' * y - g' * F``; the bearing residual (4.8a) is ``sum_i p_i g^(i) * y + g^(4) * y``.

Batch (:meth:`LinearResidual.apply`) and streaming (:meth:`LinearResidual.stream`) give the
same values for any chunking, including the warm-up NaNs of FIR terms.

A :class:`LinearResidual` is a *residual generator*, not a filter: it combines several named
input signals (``y`` and ``F`` of the collision residual), so it is deliberately not a
:class:`~orthodiff.discrete.base.DiscreteFilter` and has no single-input frequency response,
error norm, order, JSON or C form.  Its whole interface is :attr:`~LinearResidual.inputs`,
:attr:`~LinearResidual.ts`, :attr:`~LinearResidual.delay`, :attr:`~LinearResidual.warmup`,
:meth:`~LinearResidual.apply` (also as a call), :meth:`~LinearResidual.stream` and
:meth:`~LinearResidual.cost`; its parts (the terms' filters and ``post``) are filters with the
full interface.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .._validation import as_signal, check_real, check_sample
from ..discrete.base import Cost, DiscreteFilter
from ..discrete.fir import FIRFilter

__all__ = ["ResidualTerm", "LinearResidual", "ResidualStream"]


@dataclass(frozen=True)
class ResidualTerm:
    """One term ``gain * filter(input)`` of a residual.

    Parameters
    ----------
    filter : DiscreteFilter
        Any realisation (FIR, IIR, recursive, notch, ...); a :class:`LinearResidual` is not
        one.
    gain : float
        Multiplies the filter's output.
    input : str
        Name of the input signal the filter is applied to.

    Examples
    --------
    >>> import orthodiff as od
    >>> from orthodiff.detection import ResidualTerm
    >>> f = od.Jacobi(alpha=3, beta=3, N=0, T=5e-3).discretize(1e-4, order=1)
    >>> ResidualTerm(f, -2.0, "F").gain
    -2.0
    """

    filter: DiscreteFilter
    gain: float = 1.0
    input: str = "y"

    def __post_init__(self):
        if not isinstance(self.filter, DiscreteFilter):
            raise ValueError(f"filter={self.filter!r} must be a DiscreteFilter")
        object.__setattr__(self, "gain", check_real("gain", self.gain))
        if not isinstance(self.input, str) or not self.input:
            raise ValueError(f"input={self.input!r} must be a non-empty signal name")


def _fold(term: ResidualTerm) -> ResidualTerm:
    f = term.filter
    if isinstance(f, FIRFilter) and term.gain != 1.0:
        g = FIRFilter(taps=f.taps * term.gain, ts=f.ts, order=f.order, delay=f.delay,
                      method=f.method, normalize=f.normalize, differentiator=f.differentiator)
        return ResidualTerm(g, 1.0, term.input)
    return term


def _combine(terms: list[ResidualTerm]) -> list[ResidualTerm]:
    """Merge FIR terms on the same input with the same window and delay into one FIR."""
    out: list[ResidualTerm] = []
    groups: dict[tuple, list[ResidualTerm]] = {}
    order: list[tuple] = []
    for t in terms:
        f = t.filter
        if isinstance(f, FIRFilter):
            key = (t.input, f.window, round(f.delay / f.ts, 9))
            if key not in groups:
                groups[key] = []
                order.append(key)
            groups[key].append(t)
        else:
            out.append(t)
    for key in order:
        g = groups[key]
        if len(g) == 1:
            out.append(g[0])
            continue
        taps = sum(t.gain * t.filter.taps for t in g)
        f0 = g[-1].filter
        comb = FIRFilter(taps=taps, ts=f0.ts, order=max(t.filter.order for t in g),
                         delay=f0.delay, method=f0.method, normalize=f0.normalize,
                         differentiator=f0.differentiator)
        out.append(ResidualTerm(comb, 1.0, key[0]))
    return out


@dataclass(frozen=True, eq=False)
class LinearResidual:
    """Residual generator ``r = post(sum_j gain_j * filter_j(input_j))``.

    Not a :class:`~orthodiff.discrete.base.DiscreteFilter` (it has several named inputs): its
    interface is :attr:`inputs`, :attr:`ts`, :attr:`delay`, :attr:`warmup`, :meth:`apply`
    (also ``res(...)``), :meth:`stream` and :meth:`cost` (a :class:`Cost` like a filter's).
    It cannot be used as a term's filter or as ``post``.

    Parameters
    ----------
    terms : sequence of ResidualTerm
        All filters must have the same sampling period and the same delay (the terms must
        estimate their derivatives at the same instant).
    post : DiscreteFilter or None
        Applied to the sum (e.g. :class:`~orthodiff.detection.NotchFilter`).
    fold_gains : bool
        Multiply the gains of FIR terms into their taps (no per-sample multiplication).
    combine : bool
        Merge FIR terms acting on the same input with equal windows and delays into one FIR
        (e.g. the five Jacobi filters of (4.8a) become one).
    remove_offset : bool
        Subtract the first sample of each input before filtering.  Derivative filters ignore
        constants, so this changes nothing but the start: a recursive (IIR) realisation,
        which starts from a zero state, then starts as if the signal had always been at its
        first value (no start-up transient), and floating-point cancellation of large offsets
        is avoided.  Streams do the same with the first sample they see.
    settle : int
        Outputs before this sample index are NaN, like the warm-up of an FIR term: the time a
        recursive realisation (IIR, notch) needs before its start-up transient (a signal that
        was not constant before the first sample) has died out.
    name : str
        A label.

    Attributes
    ----------
    inputs : tuple of str
        The input names, in the order :meth:`apply` takes them positionally.
    ts : float
        The common sampling period (s).
    delay : float
        The common delay of the terms plus the delay of ``post`` (s): ``r[k]`` refers to
        ``t_k - delay``.

    Examples
    --------
    >>> import numpy as np, orthodiff as od
    >>> from orthodiff.detection import LinearResidual, ResidualTerm
    >>> d = od.Jacobi(alpha=3, beta=3, N=0, T=5e-3)
    >>> f1, f2 = d.discretize(1e-4, order=1), d.discretize(1e-4, order=2)
    >>> res = LinearResidual([ResidualTerm(f2, 1.0, "y"), ResidualTerm(f1, -1.0, "v")])
    >>> t = np.arange(400) * 1e-4
    >>> r = res.apply(t**2, 2 * t)          # y'' - v' = 2 - 2 = 0
    >>> bool(np.allclose(r[res.warmup:], 0, atol=1e-6))
    True
    """

    terms: tuple
    post: DiscreteFilter | None = None
    fold_gains: bool = True
    combine: bool = False
    remove_offset: bool = False
    settle: int = 0
    name: str = "residual"
    inputs: tuple = field(init=False)
    ts: float = field(init=False)
    delay: float = field(init=False)

    def __post_init__(self):
        terms = list(self.terms)
        if not terms:
            raise ValueError("terms must contain at least one ResidualTerm")
        for t in terms:
            if not isinstance(t, ResidualTerm):
                raise ValueError(f"term {t!r} must be a ResidualTerm")
        if self.fold_gains:
            terms = [_fold(t) for t in terms]
        if self.combine:
            terms = _combine(terms)
        ts = terms[0].filter.ts
        delay = terms[0].filter.delay
        for t in terms[1:]:
            if not math.isclose(t.filter.ts, ts, rel_tol=1e-12):
                raise ValueError(
                    f"all terms must share one sampling period; got ts={t.filter.ts!r} and "
                    f"ts={ts!r}"
                )
            if abs(t.filter.delay - delay) > 1e-9 * ts:
                raise ValueError(
                    f"all terms must share one delay (they estimate derivatives at the same "
                    f"instant); got delay={t.filter.delay!r} s and delay={delay!r} s"
                )
        if isinstance(self.settle, bool) or not isinstance(self.settle, int) or self.settle < 0:
            raise ValueError(f"settle={self.settle!r} must be an integer >= 0")
        if self.post is not None:
            if not isinstance(self.post, DiscreteFilter):
                raise ValueError(f"post={self.post!r} must be a DiscreteFilter or None")
            if not math.isclose(self.post.ts, ts, rel_tol=1e-12):
                raise ValueError(f"post.ts={self.post.ts!r} must equal the terms' ts={ts!r}")
            delay = delay + self.post.delay
        names: list[str] = []
        for t in terms:
            if t.input not in names:
                names.append(t.input)
        object.__setattr__(self, "terms", tuple(terms))
        object.__setattr__(self, "inputs", tuple(names))
        object.__setattr__(self, "ts", float(ts))
        object.__setattr__(self, "delay", float(delay))

    # ------------------------------------------------------------------ properties
    @cached_property
    def warmup(self) -> int:
        """Number of leading NaN outputs: the longest warm-up of the terms (for FIR terms the
        window minus one; others found by running them on zeros) or ``settle``."""
        w = int(self.settle)
        for t in self.terms:
            f = t.filter
            if isinstance(f, FIRFilter):
                w = max(w, f.window - 1)
                continue
            n = int(f.cost().past_inputs) + 8
            out = np.asarray(f.apply(np.zeros(n)), dtype=float)
            fin = np.flatnonzero(np.isfinite(out))
            w = max(w, int(fin[0]) if fin.size else n)
        return w

    def _signals(self, args, kwargs, sample_offset: int | None = None
                 ) -> dict[str, np.ndarray]:
        if args and kwargs:
            raise ValueError("give the input signals either positionally or by name, not both")
        if args:
            if len(args) != len(self.inputs):
                raise ValueError(
                    f"expected {len(self.inputs)} input signals {self.inputs}, got {len(args)}"
                )
            kwargs = dict(zip(self.inputs, args))
        missing = [n for n in self.inputs if n not in kwargs]
        extra = [n for n in kwargs if n not in self.inputs]
        if missing or extra:
            raise ValueError(f"inputs must be exactly {self.inputs}; missing {missing}, "
                             f"unexpected {extra}")
        # the sample rule of every filter: real numbers (TypeError for text, bool, complex ...)
        sig = {n: np.asarray(as_signal(n, kwargs[n]), dtype=np.float64) for n in self.inputs}
        for n, v in sig.items():
            if v.ndim == 0:
                raise ValueError(f"input {n} must be an array, got a scalar")
        shapes = {n: s.shape for n, s in sig.items()}
        if len(set(shapes.values())) != 1:
            raise ValueError(f"all input signals must have the same shape; got {shapes}")
        for n, v in sig.items():
            bad = ~np.isfinite(v)
            if bad.any():
                idx = tuple(int(k) for k in np.argwhere(bad)[0])
                pos = str(idx[0]) if len(idx) == 1 else str(idx)
                if sample_offset is not None and len(idx) == 1:
                    where, fix = (f"sample {sample_offset + idx[0]} of the stream, counted "
                                  "from 0", "interpolate the gap, or reset() the stream after it")
                else:
                    where, fix = f"index {pos}", "interpolate the gap, or cut the record there"
                raise ValueError(
                    f"input {n!r} contains NaN or inf (first at {where}; {int(bad.sum())} of "
                    f"{v.size} values are not finite); a residual needs finite signals: clean "
                    f"the data ({fix})"
                )
        return sig

    # ------------------------------------------------------------------ batch
    def apply(self, *signals, axis: int = -1, **named) -> np.ndarray:
        """Residual of the input signals; same shape out, NaN during the warm-up.

        Parameters
        ----------
        *signals : array_like
            The inputs in the order of :attr:`inputs` (or give them by name).
        axis : int
            Time axis.
        **named : array_like
            The inputs by name.

        Returns
        -------
        ndarray

        Examples
        --------
        >>> import numpy as np, orthodiff as od
        >>> from orthodiff.detection import LinearResidual, ResidualTerm
        >>> f = od.Jacobi(alpha=3, beta=3, N=0, T=5e-3).discretize(1e-4, order=1)
        >>> res = LinearResidual([ResidualTerm(f, 1.0, "y"), ResidualTerm(f, -1.0, "F")])
        >>> x = np.arange(200.0)
        >>> bool(np.all(res(F=x, y=x)[res.warmup:] == 0.0))
        True
        """
        sig = self._signals(signals, named)
        if self.remove_offset:
            sig = {n: v - np.take(v, [0], axis=axis) for n, v in sig.items()}
        acc = None
        for t in self.terms:
            out = t.filter.apply(sig[t.input], axis=axis)
            if t.gain != 1.0:
                out = t.gain * out
            acc = out if acc is None else acc + out
        if self.post is not None:
            acc = self.post.apply(acc, axis=axis, nan_policy="propagate")
        if self.settle:
            acc = np.moveaxis(acc, axis, -1).copy()
            acc[..., : self.settle] = np.nan
            acc = np.moveaxis(acc, -1, axis)
        return acc

    __call__ = apply

    def stream(self) -> ResidualStream:
        """Sample-by-sample runner; ``step(*samples)`` / ``process(*chunks)``.

        Examples
        --------
        >>> import numpy as np, orthodiff as od
        >>> from orthodiff.detection import LinearResidual, ResidualTerm
        >>> f = od.Jacobi(alpha=3, beta=3, N=0, T=5e-3).discretize(1e-4, order=1)
        >>> res = LinearResidual([ResidualTerm(f, 2.0, "y")])
        >>> y = np.sin(np.arange(300) / 20)
        >>> s = res.stream()
        >>> out = np.concatenate([s.process(y[:120]), s.process(y[120:])])
        >>> bool(np.allclose(out, res.apply(y), equal_nan=True))
        True
        """
        return ResidualStream(self)

    def cost(self) -> Cost:
        """Operations and storage per sample.

        The sum of the filters' costs, plus the additions combining the terms and one
        multiplication (and coefficient) per gain not folded into taps.

        Examples
        --------
        >>> import orthodiff as od
        >>> from orthodiff.detection import LinearResidual, ResidualTerm
        >>> f = od.Jacobi(alpha=3, beta=3, N=0, T=5e-4).discretize(1e-4, order=1)
        >>> f.cost().operations, LinearResidual([ResidualTerm(f), ResidualTerm(f, 1.0, "F")]
        ...                                     ).cost().operations
        (9, 19)
        """
        mul = add = coef = pin = pout = 0
        for t in self.terms:
            c = t.filter.cost()
            mul += c.multiplications
            add += c.additions
            coef += c.coefficients
            pin += c.past_inputs
            pout += c.past_outputs
            if t.gain not in (1.0, -1.0):
                mul += 1
                coef += 1
        add += len(self.terms) - 1
        if self.post is not None:
            c = self.post.cost()
            mul += c.multiplications
            add += c.additions
            coef += c.coefficients
            pin += c.past_inputs
            pout += c.past_outputs
        return Cost(multiplications=mul, additions=add, coefficients=coef, past_inputs=pin,
                    past_outputs=pout)

    def __repr__(self) -> str:
        parts = ", ".join(f"{t.gain:+.6g}*{type(t.filter).__name__}(order={t.filter.order})"
                          f"[{t.input}]" for t in self.terms)
        post = f", post={self.post!r}" if self.post is not None else ""
        return f"LinearResidual({self.name!r}: {parts}{post}, delay={self.delay!r})"


class ResidualStream:
    """Streaming runner of a :class:`LinearResidual` (mutable: it holds the streams of the
    terms and of ``post``).

    Parameters
    ----------
    residual : LinearResidual

    Examples
    --------
    >>> import orthodiff as od
    >>> from orthodiff.detection import LinearResidual, ResidualTerm
    >>> f = od.Jacobi(alpha=3, beta=3, N=0, T=5e-4).discretize(1e-4, order=1)
    >>> s = LinearResidual([ResidualTerm(f, 1.0, "y")]).stream()
    >>> out = [s.step(k * 1e-4) for k in range(5)]           # y = t: y' = 1
    >>> round(out[-1], 9), s.samples_seen
    (1.0, 5)
    """

    def __init__(self, residual: LinearResidual):
        self.residual = residual
        self.reset()

    def reset(self) -> None:
        """Back to the initial state (warm-up again).

        Examples
        --------
        >>> import orthodiff as od
        >>> from orthodiff.detection import LinearResidual, ResidualTerm
        >>> f = od.Jacobi(alpha=3, beta=3, N=0, T=5e-4).discretize(1e-4, order=1)
        >>> s = LinearResidual([ResidualTerm(f)]).stream()
        >>> _ = s.process([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
        >>> s.reset()
        >>> s.samples_seen, s.step(1.0)
        (0, nan)
        """
        res = self.residual
        self._streams = [t.filter.stream() for t in res.terms]
        self._offset = None
        # post sees the warm-up NaNs of FIR terms, as in LinearResidual.apply
        self._post = None if res.post is None else res.post.stream(nan_policy="propagate")
        self.samples_seen = 0

    def process(self, *chunks: Sequence[float], **named) -> np.ndarray:
        """Consume one chunk per input (equal lengths); returns the residual chunk.

        Parameters
        ----------
        *chunks : array_like
            1-D chunks in the order of :attr:`LinearResidual.inputs` (or give them by name).
        **named : array_like
            The chunks by input name.

        Returns
        -------
        ndarray

        Examples
        --------
        >>> import numpy as np, orthodiff as od
        >>> from orthodiff.detection import LinearResidual, ResidualTerm
        >>> f = od.Jacobi(alpha=3, beta=3, N=0, T=5e-4).discretize(1e-4, order=1)
        >>> s = LinearResidual([ResidualTerm(f, 1.0, "y"), ResidualTerm(f, -1.0, "F")]).stream()
        >>> x = np.arange(10.0)
        >>> float(s.process(F=x, y=x)[-1])
        0.0
        """
        sig = self.residual._signals(chunks, named, sample_offset=self.samples_seen)
        for n, s in sig.items():
            if s.ndim != 1:
                raise ValueError(f"chunk {n} must be 1-D, got shape {s.shape}")
        if self.residual.remove_offset:
            if self._offset is None and next(iter(sig.values())).size:
                self._offset = {n: float(v[0]) for n, v in sig.items()}
            if self._offset is not None:
                sig = {n: v - self._offset[n] for n, v in sig.items()}
        acc = None
        for t, s in zip(self.residual.terms, self._streams):
            out = np.asarray(s.process(sig[t.input]), dtype=float)
            if t.gain != 1.0:
                out = t.gain * out
            acc = out if acc is None else acc + out
        if self._post is not None:
            acc = self._post.process(acc)
        left = self.residual.settle - self.samples_seen
        if left > 0:
            acc[:left] = np.nan
        self.samples_seen += acc.size
        return acc

    def step(self, *samples: float, **named) -> float:
        """Consume one sample per input; returns one residual value.

        Parameters
        ----------
        *samples : float
            One sample per input, in the order of :attr:`LinearResidual.inputs`.
        **named : float
            The samples by input name.

        Returns
        -------
        float

        Examples
        --------
        >>> import orthodiff as od
        >>> from orthodiff.detection import LinearResidual, ResidualTerm
        >>> f = od.Jacobi(alpha=3, beta=3, N=0, T=5e-4).discretize(1e-4, order=0)
        >>> s = LinearResidual([ResidualTerm(f, 1.0, "y"), ResidualTerm(f, 2.0, "F")]).stream()
        >>> [round(s.step(y=1.0, F=1.0), 12) for _ in range(6)][-1]
        3.0
        """
        k = self.samples_seen  # type rule here; NaN/inf is left to the terms' policy
        if named:
            arr = {n: [check_sample(v, k, nan_policy="propagate")] for n, v in named.items()}
            return float(self.process(**arr)[0])
        return float(self.process(*[[check_sample(v, k, nan_policy="propagate")]
                                    for v in samples])[0])
