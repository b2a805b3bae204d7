"""Second-order notch filter of thesis 4.1.3, discretised by the bilinear transform with
frequency prewarping at the notch frequency.

Continuous prototype (Tietze et al., 13.8)::

    H(s) = (1 + (s/w0)^2) / (1 + s/(w0 Q) + (s/w0)^2)

Bilinear transform ``s = c (z - 1)/(z + 1)``.  ``prewarp`` has the meaning it has in
:meth:`orthodiff.Laguerre.to_iir`: the frequency ``wp`` (rad/s) where the map is exact,
``c = wp / tan(wp ts/2)``; the default ``wp = w0`` places the discrete zero exactly at ``w0``
(4.1.3); ``prewarp=None`` is the plain bilinear transform ``c = 2/ts``.  At ``wp = w0``, with
``x = w0 ts / 2`` and ``sc = sin(x) cos(x)``, the coefficients are::

    b0 = b2 = Q / (Q + sc),   b1 = a1 = Q (2 - 4 cos^2 x) / (Q + sc),   a2 = (Q - sc)/(Q + sc)

and ``r~_k = b0 r_k + b1 r_{k-1} + b2 r_{k-2} - a1 r~_{k-1} - a2 r~_{k-2}``.  The thesis prints
``p_{1,N}, p_{2,N}`` (its feedback coefficients, used with a + sign) with the sign of ``a1, a2``
instead of ``-a1, -a2``: as printed the recursion is not a notch (and not stable); the tests
check the corrected coefficients against the printed formulas up to that sign, against the
unit DC gain, the zero at w0 and scipy's bilinear transform.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import signal

from .._format import register
from .._validation import (
    NAN_POLICIES,
    as_float_array,
    check_choice,
    check_chunk,
    check_positive,
    check_sample,
    warn,
)
from ..discrete.analysis import error_norm_of_responses
from ..discrete.base import (
    Cost,
    DiscreteFilter,
    check_output_finite,
    chunk_nonfinite_error,
    signal_along_axis,
    signal_apply,
)

__all__ = ["NotchFilter", "NotchStream"]


class _AtNotchFrequency:
    """Default of ``NotchFilter.prewarp``: the notch frequency ``w0``."""

    def __repr__(self) -> str:
        return "w0"


_W0 = _AtNotchFrequency()


@register("notch")
@dataclass(frozen=True, eq=False)
class NotchFilter(DiscreteFilter):
    """Discrete second-order notch at ``w0`` rad/s with quality factor ``Q``.

    Parameters
    ----------
    w0 : float
        Notch frequency in rad/s (below the Nyquist frequency pi/ts).
    Q : float
        Quality factor (> 0); the -3 dB stopband width is about w0/Q.
    ts : float
        Sampling period in seconds.
    prewarp : float or None
        The frequency (rad/s, below pi/ts) where the bilinear map is exact, as in
        :meth:`orthodiff.Laguerre.to_iir`; default the notch frequency ``w0`` (4.1.3), which
        places the discrete zero exactly at ``w0``; ``None``: the plain bilinear transform
        (``c = 2/ts``).  The former booleans are accepted with a :class:`DeprecationWarning`
        (``True`` -> ``w0``, ``False`` -> ``None``).

    Attributes
    ----------
    prewarp : float or None
        The realised prewarping frequency (rad/s).
    b, a : ndarray
        Numerator and denominator in powers of z^-1 (a[0] = 1), read-only.
    delay : float
        Low-frequency group delay in seconds (``sum k b_k / sum b_k - sum k a_k / sum a_k``
        samples); the notch is a pass-through at low frequency, so ``order = 0``.

    Examples
    --------
    >>> from orthodiff.detection import NotchFilter
    >>> f = NotchFilter(w0=946.1, Q=30, ts=1e-4)
    >>> h0, hr = abs(f.frequency_response(0.0)), abs(f.frequency_response(946.1))
    >>> bool(hr < 1e-9), round(float(h0), 12)
    (True, 1.0)
    >>> f.cost().operations, f.prewarp == f.w0
    (9, True)
    >>> bool(f.error_norm() < NotchFilter(946.1, 30, 1e-4, prewarp=None).error_norm())
    True
    """

    w0: float
    Q: float
    ts: float
    prewarp: float | None = _W0
    b: np.ndarray = field(init=False, repr=False)
    a: np.ndarray = field(init=False, repr=False)
    order: int = field(init=False, default=0)
    delay: float = field(init=False, default=0.0)
    differentiator: None = field(init=False, default=None, repr=False)

    def __post_init__(self):
        w0 = check_positive("w0", self.w0)
        Q = check_positive("Q", self.Q)
        ts = check_positive("ts", self.ts)
        if w0 * ts >= math.pi:
            raise ValueError(
                f"w0={w0!r} rad/s must be below the Nyquist frequency pi/ts={math.pi / ts!r}"
            )
        wp = self.prewarp
        if isinstance(wp, (bool, np.bool_)):
            warn(f"prewarp={bool(wp)!r} is deprecated: prewarp is the frequency (rad/s) where "
                 "the bilinear map is exact, as in Laguerre.to_iir; pass prewarp="
                 f"{'w0 (the default)' if wp else 'None'}", DeprecationWarning)
            wp = w0 if wp else None
        elif wp is _W0:
            wp = w0
        if wp is not None:
            wp = check_positive("prewarp", wp)
            if not wp < math.pi / ts:
                raise ValueError(f"prewarp={wp!r} rad/s must be below the Nyquist frequency "
                                 f"pi/ts={math.pi / ts!r} rad/s")
        if wp is None:
            t = w0 * ts / 2  # c = 2/ts: s/w0 = (z-1)/((w0 ts/2)(z+1))
        else:  # c = wp / tan(wp ts/2): s/w0 = (z-1)/(t (z+1)), t = w0 tan(wp ts/2) / wp
            t = math.tan(wp * ts / 2) * (w0 / wp)
        # with S = s/w0 = (z-1)/(t (z+1)); multiply through by t^2 (z+1)^2 / (1 + t^2)
        n0 = 1.0 + t * t
        b = np.array([n0, 2 * t * t - 2, n0])
        a = np.array([n0 + t / Q, 2 * t * t - 2, n0 - t / Q])
        b, a = b / a[0], a / a[0]
        b.setflags(write=False)
        a.setflags(write=False)
        kk = np.arange(3)
        delay_samples = float(kk @ b / b.sum() - kk @ a / a.sum())
        object.__setattr__(self, "w0", w0)
        object.__setattr__(self, "Q", Q)
        object.__setattr__(self, "ts", ts)
        object.__setattr__(self, "prewarp", wp)
        object.__setattr__(self, "b", b)
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "delay", delay_samples * ts)

    # ------------------------------------------------------------------ analysis
    @property
    def continuous_delay(self) -> float:
        """Low-frequency group delay of the continuous prototype, ``1/(w0 Q)`` seconds."""
        return 1.0 / (self.w0 * self.Q)

    def continuous_response(self, w) -> np.ndarray:
        """The prototype ``H(i w)`` of the continuous notch at ``w`` in rad/s.

        Parameters
        ----------
        w : float or array_like
            Frequencies in rad/s.

        Returns
        -------
        ndarray
            Complex response, shaped like ``w``.

        Examples
        --------
        >>> from orthodiff.detection import NotchFilter
        >>> f = NotchFilter(w0=100.0, Q=2.0, ts=1e-3)
        >>> float(abs(f.continuous_response(100.0))), float(abs(f.continuous_response(0.0)))
        (0.0, 1.0)
        """
        s = 1j * as_float_array("w", w) / self.w0
        return (1 + s * s) / (1 + s / self.Q + s * s)

    def frequency_response(self, w) -> np.ndarray:
        """``H(e^{i w ts})`` at ``w`` in rad/s (phase referred to the sample instant).

        Parameters
        ----------
        w : float or array_like
            Frequencies in rad/s.

        Returns
        -------
        ndarray
            Complex response, shaped like ``w``.

        Examples
        --------
        >>> from orthodiff.detection import NotchFilter
        >>> f = NotchFilter(w0=100.0, Q=2.0, ts=1e-3)
        >>> bool(abs(f.frequency_response(100.0)) < 1e-12)
        True
        """
        w = as_float_array("w", w)
        _, h = signal.freqz(self.b, self.a, worN=np.atleast_1d(w).ravel() * self.ts)
        return h.reshape(w.shape)

    def error_norm(self, db: bool = True, omega: float | None = None, *,
                   rtol: float = 1e-7) -> float:
        """The error norm J of (3.12) of the discrete notch against its continuous prototype.

        ``J = int_0^omega |Hd - Hc|^2 dw / int_0^omega |Hc|^2 dw`` with ``Hc`` the prototype
        :meth:`continuous_response` and ``Hd`` the discrete response aligned by the stated
        delays, ``Hd(w) = exp(-i w (continuous_delay - delay)) frequency_response(w)`` (as
        :func:`orthodiff.discrete.analysis.error_norm` aligns a differentiator with its
        parent), computed by :func:`orthodiff.discrete.analysis.error_norm_of_responses`.
        The denominator is positive although ``Hc`` vanishes at ``w0`` (``|Hc| ~ 1`` away
        from the notch).

        Prewarping at ``w0`` lowers J for the narrow notch of 4.1.3 (Q = 30); for broad
        notches (Q ~ 2) the plain bilinear transform can give the lower J, because it keeps
        the prototype's low-frequency delay ``1/(w0 Q)`` while the prewarped filter's
        stated delay differs from it slightly and the alignment turns that into a phase
        error growing with ``w``.

        Parameters
        ----------
        db : bool
            Return ``10 log10 J`` instead of J.
        omega : float, optional
            Upper frequency (rad/s); default the Nyquist frequency ``pi / ts``.
        rtol : float
            Relative convergence tolerance of the quadrature.

        Returns
        -------
        float

        Examples
        --------
        >>> from orthodiff.detection import NotchFilter
        >>> f = NotchFilter(w0=946.1, Q=30, ts=1e-4)                  # prewarped at w0
        >>> g = NotchFilter(w0=946.1, Q=30, ts=1e-4, prewarp=None)     # plain bilinear
        >>> round(f.error_norm(), 1), round(g.error_norm(), 1), round(f.error_norm(omega=2e3), 1)
        (-59.9, -57.3, -74.6)
        """
        omega = math.pi / self.ts if omega is None else check_positive("omega", omega)
        shift = self.continuous_delay - self.delay
        # The notch is only w0/Q wide: the integrals are taken in v, w = w0 + h sinh(v) with
        # h = w0/(2Q) (an exact change of variables, dw = h cosh(v) dv, which puts the nodes
        # of the one Gauss-Legendre rule where the notch is; both integrands get the factor).
        h = self.w0 / (2 * self.Q)
        v0 = math.asinh(-self.w0 / h)
        span = math.asinh((omega - self.w0) / h) - v0

        def responses(u):
            v = v0 + u
            w = self.w0 + h * np.sinh(v)
            jac = np.sqrt(h * np.cosh(v))
            hd = np.exp(-1j * w * shift) * self.frequency_response(w)
            return jac * hd, jac * self.continuous_response(w)

        J = error_norm_of_responses(responses, span, rtol=rtol, start_nodes=64,
                                    what="the continuous notch response")
        if db:
            return 10.0 * math.log10(J) if J > 0 else -math.inf
        return J

    def cost(self) -> Cost:
        """Operations and storage per sample.

        5 multiplications, 4 additions, 5 coefficients, 2 past inputs and 2 past outputs
        (direct form I, as counted in 4.1.3; the transposed form used by :meth:`to_c` stores
        two state values instead of four).

        Examples
        --------
        >>> from orthodiff.detection import NotchFilter
        >>> NotchFilter(w0=100.0, Q=2.0, ts=1e-3).cost().storage
        9
        """
        return Cost(multiplications=5, additions=4, coefficients=5, past_inputs=2,
                    past_outputs=2)

    # ------------------------------------------------------------------ application
    @signal_apply(complex_ok=True, keep_float32=True)
    def apply(self, y, axis: int = -1, *, nan_policy: str = "raise") -> np.ndarray:
        """Filter ``y`` along ``axis`` from a zero state; same shape out (float32 for float32
        ``y``, complex for complex ``y``, else float64; other dtypes and overflowing input are
        refused, see :func:`orthodiff.discrete.base.signal_apply`).

        Parameters
        ----------
        y : array_like
            Input samples.
        axis : int
            Time axis.
        nan_policy : {"raise", "propagate"}
            ``"propagate"``: leading non-finite samples (e.g. the warm-up NaNs of an FIR
            residual) give NaN and the recursion starts, from a zero state, at the first
            finite sample; a non-finite sample after that makes every later output NaN (the
            recursion has infinite memory).  ``"raise"`` refuses any non-finite sample.

        Returns
        -------
        ndarray

        Examples
        --------
        >>> import numpy as np
        >>> from orthodiff.detection import NotchFilter
        >>> f = NotchFilter(w0=2 * np.pi * 50, Q=5.0, ts=1e-3)
        >>> t = np.arange(2000) * 1e-3
        >>> out = f.apply(np.r_[np.nan, 1 + np.sin(2 * np.pi * 50 * t)], nan_policy="propagate")
        >>> bool(np.isnan(out[0])), bool(np.allclose(out[-500:], 1.0, atol=1e-6))
        (True, True)
        """
        check_choice("nan_policy", nan_policy, NAN_POLICIES)
        x, axis = signal_along_axis(y, axis)
        bad = ~np.isfinite(x)
        if bad.any() and nan_policy == "raise":
            raise ValueError(
                "y contains NaN or inf; clean the data or pass nan_policy='propagate' (leading "
                "NaNs are then treated as a warm-up)"
            )
        if not bad.any():
            out = signal.lfilter(self.b, self.a, x, axis=-1)
            check_output_finite(out, x, self)
            return np.moveaxis(out, -1, axis)
        flat = x.reshape(-1, x.shape[-1])
        out = np.full(flat.shape, np.nan)
        for i, row in enumerate(flat):
            s = NotchStream(self, nan_policy="propagate")
            out[i] = s.process(row)
        return np.moveaxis(out.reshape(x.shape), -1, axis)

    def _chunk(self, x, data, options, offset):
        """:meth:`apply_chunk` for every lane at once: the state is the two
        transposed-direct-form values per lane (as :func:`scipy.signal.lfilter` carries them)
        and whether the lane has started (its leading non-finite samples are a warm-up)."""
        x = np.asarray(x, dtype=np.float64)
        lanes = x.shape[:-1]
        if data is None:
            z, started = np.zeros(lanes + (2,)), np.zeros(lanes, dtype=bool)
        else:
            z, started = data
        finite = np.isfinite(x)
        allfinite = bool(finite.all())
        if not allfinite and options["nan_policy"] == "raise":
            raise chunk_nonfinite_error(~finite, offset)
        lead = None
        if not allfinite:  # before a lane's first finite sample: NaN out, zero state kept
            lead = ~started[..., None] & (np.cumsum(finite, axis=-1) == 0)
            x = np.where(lead, 0.0, x)
        out, zf = signal.lfilter(self.b, self.a, x, axis=-1, zi=z)
        ok = finite.all(axis=-1) & np.isfinite(z).all(axis=-1)
        if ok.any():
            check_output_finite(out[ok], x[ok], self)
        if lead is not None:
            out[lead] = np.nan
        return out, (zf, started | finite.any(axis=-1))

    def stream(self, *, nan_policy: str = "raise") -> NotchStream:
        """A sample-by-sample runner (:class:`NotchStream`); any chunking equals :meth:`apply`.

        Parameters
        ----------
        nan_policy : {"raise", "propagate"}
            As :meth:`apply`.

        Returns
        -------
        NotchStream

        Examples
        --------
        >>> from orthodiff.detection import NotchFilter
        >>> f = NotchFilter(w0=100.0, Q=2.0, ts=1e-3)
        >>> f.stream().step(1.0) == float(f.b[0])
        True
        """
        return NotchStream(self, nan_policy=nan_policy)

    # ------------------------------------------------------------------ export
    def to_dict(self) -> dict:
        """JSON-ready description (``"type": "notch"``; ``prewarp`` a frequency or None).

        Examples
        --------
        >>> from orthodiff.detection import NotchFilter
        >>> d = NotchFilter(w0=100.0, Q=2.0, ts=1e-3).to_dict()
        >>> d["type"], d["prewarp"]
        ('notch', 100.0)
        """
        return {"type": "notch", "w0": self.w0, "Q": self.Q, "ts": self.ts,
                "prewarp": self.prewarp, "b": self.b.tolist(), "a": self.a.tolist(),
                "delay": self.delay}

    @classmethod
    def from_dict(cls, d: dict) -> NotchFilter:
        """Rebuild from :meth:`to_dict`; stored coefficients must agree with the design.

        Dicts written before ``prewarp`` became a frequency store a boolean (``true``: at
        ``w0``, ``false``: plain bilinear); they load unchanged, without a warning.

        Parameters
        ----------
        d : dict
            With ``"type": "notch"``, ``w0``, ``Q``, ``ts`` and optionally ``prewarp``,
            ``b``, ``a`` (checked against the design).

        Returns
        -------
        NotchFilter

        Examples
        --------
        >>> from orthodiff.detection import NotchFilter
        >>> old = {"type": "notch", "w0": 100.0, "Q": 2.0, "ts": 1e-3, "prewarp": True}
        >>> NotchFilter.from_dict(old).prewarp
        100.0
        """
        from .._format import (
            check_realised_arrays,
            check_type,
            get_number,
            get_vector,
            short_repr,
        )

        if not isinstance(d, dict) or d.get("type") != "notch":
            kind = short_repr(d.get("type")) if isinstance(d, dict) else None
            raise ValueError(f"d must be a dict with type='notch', got {type(d).__name__} "
                             f"with type={kind}")
        check_type(d, "notch")
        w0 = get_number(d, "w0", "notch")
        pw = d.get("prewarp", w0)
        if isinstance(pw, bool):  # format before prewarp was a frequency
            pw = w0 if pw else None
        else:
            pw = get_number(d, "prewarp", "notch", w0, none=True)
        f = cls(w0=w0, Q=get_number(d, "Q", "notch"), ts=get_number(d, "ts", "notch"),
                prewarp=pw)
        for key in ("b", "a"):
            if key in d:
                v = get_vector(d, key, "notch", 3, min_len=3)
                if not np.allclose(v, getattr(f, key), rtol=1e-12, atol=0):
                    raise ValueError(f"stored {key}={v.tolist()!r} does not match the design "
                                     f"{getattr(f, key).tolist()!r}")
        if "delay" in d:
            check_realised_arrays("notch", [("delay", get_number(d, "delay", "notch"), f.delay,
                                             f.ts)],
                                  custom_hint="the delay follows from w0, Q, ts and prewarp; "
                                  "remove it or write the design's value")
        return f

    def to_c(self, name: str) -> dict[str, str]:
        """C99 ``{"name.h", "name.c"}``: transposed direct form II with ``double`` state.

        Semantics equal :class:`NotchStream` with ``nan_policy="propagate"``: outputs are NAN
        until the first finite input, from which the recursion starts at a zero state.

        Parameters
        ----------
        name : str
            A C identifier: the file names and the prefix of ``name_state``, ``name_init``
            and ``name_step``.

        Returns
        -------
        dict
            ``{"name.h": ..., "name.c": ...}``.

        Examples
        --------
        >>> from orthodiff.detection import NotchFilter
        >>> src = NotchFilter(w0=100.0, Q=2.0, ts=1e-3).to_c("hum")
        >>> sorted(src), "double hum_step(hum_state *s, double x);" in src["hum.h"]
        (['hum.c', 'hum.h'], True)
        """
        from .._c99 import c_double, check_c_name

        name = check_c_name(name)
        M = name.upper()
        b0, b1, b2 = (c_double(v) for v in self.b)
        _, a1, a2 = (c_double(v) for v in self.a)
        pw = "none (plain bilinear)" if self.prewarp is None else f"{self.prewarp!r} rad/s"
        h = f"""/* {name}.h - generated by orthodiff: second-order notch filter.
 * w0 = {self.w0!r} rad/s, Q = {self.Q!r}, ts = {self.ts!r} s, prewarp = {pw}.
 * y[k] = b0 x[k] + b1 x[k-1] + b2 x[k-2] - a1 y[k-1] - a2 y[k-2] (transposed direct form II).
 * Outputs are NAN until the first finite input; the recursion then starts at a zero state.
 */
#ifndef {M}_H
#define {M}_H

#define {M}_TS {self.ts:.17g}
#define {M}_W0 {self.w0:.17g}

typedef struct {{
    double z1, z2;  /* transposed direct form II state */
    int started;    /* 0 until the first finite input */
}} {name}_state;

void {name}_init({name}_state *s);
double {name}_step({name}_state *s, double x);

#endif /* {M}_H */
"""
        c = f"""/* {name}.c - generated by orthodiff; see {name}.h. C99. */
#include <math.h>
#include "{name}.h"

static const double B0 = {b0}, B1 = {b1}, B2 = {b2};
static const double A1 = {a1}, A2 = {a2};

void {name}_init({name}_state *s)
{{
    s->z1 = 0.0;
    s->z2 = 0.0;
    s->started = 0;
}}

double {name}_step({name}_state *s, double x)
{{
    double y;
    if (!s->started) {{
        if (!isfinite(x)) {{
            return NAN;
        }}
        s->started = 1;
    }}
    y = B0 * x + s->z1;
    s->z1 = B1 * x - A1 * y + s->z2;
    s->z2 = B2 * x - A2 * y;
    return y;
}}
"""
        return {f"{name}.h": h, f"{name}.c": c}

    def __repr__(self) -> str:
        return (f"NotchFilter(w0={self.w0!r}, Q={self.Q!r}, ts={self.ts!r}, "
                f"prewarp={self.prewarp!r}, delay={self.delay!r})")


class NotchStream:
    """Sample-by-sample runner of a :class:`NotchFilter` (transposed direct form II).

    Any chunking of :meth:`process` / :meth:`step` reproduces :meth:`NotchFilter.apply`.

    Parameters
    ----------
    notch : NotchFilter
    nan_policy : {"raise", "propagate"}
        As :meth:`NotchFilter.apply`.

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff.detection import NotchFilter
    >>> f = NotchFilter(w0=100.0, Q=2.0, ts=1e-3)
    >>> x = np.random.default_rng(0).normal(size=50)
    >>> s = f.stream()
    >>> out = np.r_[s.process(x[:20]), [s.step(v) for v in x[20:]]]
    >>> bool(np.allclose(out, f.apply(x), rtol=1e-12)), s.samples_seen
    (True, 50)
    """

    __slots__ = ("filter", "nan_policy", "_z", "_started", "samples_seen")

    def __init__(self, notch: NotchFilter, *, nan_policy: str = "raise"):
        check_choice("nan_policy", nan_policy, NAN_POLICIES)
        self.filter = notch
        self.nan_policy = nan_policy
        self.reset()

    def reset(self, state=None) -> None:
        """Back to a zero state (default) or to the two transposed-direct-form values.

        Parameters
        ----------
        state : array_like, optional
            Two finite numbers (as :attr:`state` returns); the stream then counts as started.

        Examples
        --------
        >>> from orthodiff.detection import NotchFilter
        >>> s = NotchFilter(w0=100.0, Q=2.0, ts=1e-3).stream()
        >>> _ = s.step(1.0)
        >>> saved = s.state
        >>> s.reset(saved)
        >>> s.state.tolist() == saved.tolist(), s.samples_seen
        (True, 0)
        """
        self._z = np.zeros(2)
        self._started = False
        self.samples_seen = 0
        if state is not None:
            z = as_float_array("state", state).ravel()
            if z.shape != (2,) or not np.all(np.isfinite(z)):
                raise ValueError(f"state={state!r} must be two finite numbers")
            self._z = z.copy()
            self._started = True

    @property
    def state(self) -> np.ndarray:
        """A copy of the two transposed-direct-form state values."""
        return self._z.copy()

    def step(self, x) -> float:
        """Consume one sample; returns one output.

        Parameters
        ----------
        x : float
            A real sample.

        Returns
        -------
        float

        Examples
        --------
        >>> from orthodiff.detection import NotchFilter
        >>> f = NotchFilter(w0=100.0, Q=2.0, ts=1e-3)
        >>> f.stream().step(2.0) == 2.0 * float(f.b[0])
        True
        """
        v = check_sample(x, self.samples_seen, nan_policy=self.nan_policy)
        return float(self._feed(np.array([v]))[0])

    def process(self, chunk) -> np.ndarray:
        """Consume a 1-D chunk; returns the outputs of the chunk.

        Parameters
        ----------
        chunk : array_like
            1-D samples (non-finite ones only with ``nan_policy="propagate"``).

        Returns
        -------
        ndarray

        Examples
        --------
        >>> import numpy as np
        >>> from orthodiff.detection import NotchFilter
        >>> s = NotchFilter(w0=100.0, Q=2.0, ts=1e-3).stream(nan_policy="propagate")
        >>> out = s.process([np.nan, 1.0, 1.0])
        >>> bool(np.isnan(out[0])), bool(np.isfinite(out[1:]).all())
        (True, True)
        """
        return self._feed(check_chunk(chunk, self.samples_seen, nan_policy=self.nan_policy))

    def _feed(self, x: np.ndarray) -> np.ndarray:
        """Run checked float64 samples (the state is unchanged if the outputs overflow)."""
        out = np.full(x.shape, np.nan)
        if x.size == 0:
            return out
        finite = np.isfinite(x)
        start = 0
        if not self._started:
            idx = np.flatnonzero(finite)
            if idx.size == 0:
                self.samples_seen += x.size
                return out
            start = int(idx[0])
        f = self.filter
        res, z = signal.lfilter(f.b, f.a, x[start:], zi=self._z)
        if finite[start:].all() and np.isfinite(self._z).all():  # else NaN by policy
            check_output_finite(res, x[start:], f, what="chunk")
        out[start:], self._z = res, z
        self._started = True
        self.samples_seen += x.size
        return out
