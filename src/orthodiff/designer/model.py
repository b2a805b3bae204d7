"""The designer's model: the page's state, the design it describes and the data of its plots,
independent of any browser library (numpy, scipy and orthodiff only).

The interactive designer (``orthodiff designer``) is a page of controls and plots; this
module holds everything about it that is not drawing:

- :class:`DesignState`, one frozen value per control of the page (family, derivative order,
  alpha, beta, N, theta, Hermite mu, cutoff or T, sampling period, realisation and its
  options, the signal's source), described field by field in :data:`FIELDS` so that a user
  interface can build its controls from it.  :func:`state_to_query` writes every field of a
  state into a URL query and :func:`state_from_query` reads it back, exactly (floats by their
  repr), so a page's URL holds its whole design; a malformed query never raises: each bad
  value is replaced by the default and reported, unknown keys are ignored, and no user text
  is evaluated.
- :func:`build` turns a state into a :class:`Design` with the library's own calls
  (:func:`orthodiff.design`, then ``discretize``, ``to_iir``, ``state_variable_filter`` or
  ``to_recursive``): the continuous differentiator, its discrete filter, the warnings the
  library gave and the figures of the page (delay, window, degree of exactness, error norm
  J, Nyquist attenuation, cost per sample, cutoff, T), each computed by the library's own
  functions.  An inadmissible design is a :class:`DesignError` (a ``ValueError``) carrying
  the library's message and the field it belongs to.
- :func:`views` gives the plot data (amplitude, phase and group delay, kernel, impulse and
  step responses, the signal with its estimate aligned by the delay) as dicts of
  equal-length numpy columns; :func:`signal_figures` the signal panel's numbers.
- :func:`example_signal` is the shipped example (the signal ``orthodiff differentiate``
  uses without an input), :func:`parse_upload` reads an uploaded CSV or NPY with the same
  readers as the command line (:mod:`orthodiff.io`), size-limited.
- :func:`tune` runs :func:`orthodiff.autotune` on a signal and returns the chosen design as
  a state (:func:`autotune_result`, :func:`state_from_result` and :func:`front_view` give
  the steps and the delay/accuracy front).
- :func:`export_json`, :func:`export_c` and :func:`export_python` give the design as the
  filter's JSON, as C99 sources and as a Python snippet that rebuilds it.

Examples
--------
>>> from orthodiff.designer import DesignState, build, state_from_query, state_to_query
>>> s = DesignState(alpha=4.0)
>>> state_from_query(state_to_query(s)) == (s, {})
True
>>> d = build(s)
>>> d.figures["window"], d.figures["degree_of_exactness"]
(19, 3)
"""

from __future__ import annotations

import math
import os
import re
import tempfile
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np

__all__ = [
    "EXAMPLE_CUTOFF",
    "EXAMPLE_NAME",
    "FIELDS",
    "MAX_UPLOAD_BYTES",
    "MAX_RECURSIVE_WINDOW",
    "MAX_WINDOW",
    "REALISATIONS_BY_FAMILY",
    "Design",
    "DesignError",
    "DesignState",
    "Field",
    "Signal",
    "autotune_result",
    "build",
    "example_signal",
    "export_c",
    "export_json",
    "export_python",
    "field_applies",
    "front_view",
    "parse_upload",
    "signal_figures",
    "state_for_signal",
    "state_from_query",
    "state_from_result",
    "state_to_query",
    "tune",
    "views",
]

#: The shipped example's cutoff, the thesis' omega_0 = 8 pi 80 = 2010.6 rad/s (the default
#: of ``orthodiff differentiate`` without an input).
EXAMPLE_CUTOFF = 8 * math.pi * 80
#: How the designer names the shipped example.
EXAMPLE_NAME = "shipped example (thesis Example 3.8, synthetic)"
#: Uploads larger than this many bytes are refused (before any parsing).
MAX_UPLOAD_BYTES = 10 * 2**20
#: The longest FIR window (taps) the designer realises, also the longest impulse response
#: (samples, to ``fir_tol`` of its mass) of an IIR or state-variable filter; longer designs
#: are a DesignError naming the cutoff (or T) before any tap is computed (the library's
#: error norm of the longest takes about two seconds).
MAX_WINDOW = 2**15
#: ... and of the recursive realisation (its exact integer design takes about a second per
#: 10^4 taps).
MAX_RECURSIVE_WINDOW = 2**14
#: The realisations each family has (FIR for all; IIR and state-variable filters for
#: Laguerre, recursive integer filters for Jacobi).
REALISATIONS_BY_FAMILY = {
    "jacobi": ("fir", "recursive"),
    "laguerre": ("fir", "iir", "svf"),
    "hermite": ("fir",),
}

_FAMILIES = ("jacobi", "laguerre", "hermite")
_REALISATIONS = ("fir", "iir", "recursive", "svf")
# the library's options (orthodiff.discrete.fir.METHODS / NORMALIZATIONS and
# orthodiff.discrete.iir.METHODS), spelled here to keep the import of this module light;
# tests/test_designer_model.py checks that they agree
_FIR_RULES = ("midpoint", "trapezoidal", "zoh", "foh")
_FIR_NORMALIZE = ("poly", "doe", "moment", "none")
_IIR_METHODS = ("bilinear", "euler", "backward_diff", "zoh", "foh")
_RECURSIVE_RULES = ("midpoint", "zoh")  # taps polynomial in the tap index (to_recursive)


# ----------------------------------------------------------------------------- the fields


@dataclass(frozen=True)
class Field:
    """The description of one control of the page (one field of :class:`DesignState`).

    Attributes
    ----------
    name : str
        The field's name (also its URL query key).
    kind : {"choice", "int", "float"}
        What the control holds.
    default : object
        The value of a fresh page.
    label : str
        A short label for the control.
    unit : str
        The unit of the value ("" for none).
    choices : tuple of str
        The allowed values of a ``"choice"`` field (empty otherwise).
    low, high : float or None
        Inclusive bounds of an ``"int"`` or ``"float"`` field that :class:`DesignState`
        enforces (None: unbounded); the library's own rules (alpha > order - 1, a cutoff
        below Nyquist, ...) are checked by :func:`build`.
    optional : bool
        ``None`` is a value of the field ("automatic"; written ``auto`` in a query).
    families : tuple of str
        The families the field applies to.
    realisations : tuple of str
        The realisations it applies to.
    when : tuple of (str, tuple of str)
        Further conditions: each other field's value must be one of the listed ones.
    help : str
        One sentence for a tooltip.

    Examples
    --------
    >>> from orthodiff.designer import FIELDS, DesignState, field_applies
    >>> f = FIELDS["beta"]
    >>> f.kind, f.families, field_applies(f, DesignState(family="laguerre"))
    ('float', ('jacobi',), False)
    """

    name: str
    kind: str
    default: Any
    label: str
    unit: str = ""
    choices: tuple = ()
    low: float | None = None
    high: float | None = None
    optional: bool = False
    families: tuple = _FAMILIES
    realisations: tuple = _REALISATIONS
    when: tuple = ()
    help: str = ""


def _f(*args, **kw) -> Field:
    return Field(*args, **kw)


#: Every field of :class:`DesignState`, in the order of the page, by name.
FIELDS: dict[str, Field] = {f.name: f for f in (
    _f("family", "choice", "jacobi", "Family", choices=_FAMILIES,
       help="Jacobi: finite window; Laguerre: exponential memory; Hermite: Gaussian kernel"),
    _f("order", "int", 1, "Derivative order", low=0, high=8,
       help="n of the estimated derivative y^(n)"),
    _f("alpha", "float", 3.0, "alpha", low=-1e3, high=1e3, families=("jacobi", "laguerre"),
       help="weight exponent at the newest samples (> order - 1)"),
    _f("beta", "float", 3.0, "beta", low=-1e3, high=1e3, families=("jacobi",),
       help="Jacobi weight exponent at the oldest samples (> order - 1)"),
    _f("N", "int", 1, "N", low=0, high=40,
       help="polynomial degree of the projection (0: minimal differentiator)"),
    _f("theta", "choice", "min-delay", "theta", choices=("min-delay", "delay-free", "value"),
       help="evaluation point: the smallest delay of the raised exactness, none, or a value"),
    _f("theta_value", "float", 0.0, "theta value", low=-1e6, high=1e6,
       when=(("theta", ("value",)),), help="the evaluation point theta"),
    _f("mu", "float", None, "mu", unit="s", optional=True, low=-1e6, high=1e6,
       families=("hermite",),
       help="centre of the Hermite kernel (auto: Hermite.default_mu, negligible future part)"),
    _f("spec", "choice", "cutoff", "Bandwidth by", choices=("cutoff", "T"),
       help="give the cutoff frequency or the time scale T"),
    _f("cutoff", "float", EXAMPLE_CUTOFF, "Cutoff", low=-1e15, high=1e15,
       when=(("spec", ("cutoff",)),),
       help="cutoff frequency (the family's definition, section 3.1)"),
    _f("cutoff_unit", "choice", "rad/s", "Cutoff unit", choices=("rad/s", "Hz"),
       when=(("spec", ("cutoff",)),), help="unit of the cutoff"),
    _f("T", "float", 3.6e-3, "T", unit="s", low=-1e6, high=1e6, when=(("spec", ("T",)),),
       help="window length (Jacobi) or time scale (Laguerre, Hermite)"),
    _f("ts", "float", 2e-4, "Sampling period", unit="s", low=-1e6, high=1e6,
       help="the step of the samples"),
    _f("realisation", "choice", "fir", "Realisation", choices=_REALISATIONS,
       help="FIR (any family), IIR or state-variable filter (Laguerre, integer alpha), "
            "recursive integer filter (Jacobi, integer alpha and beta)"),
    _f("fir_rule", "choice", "midpoint", "FIR rule", choices=_FIR_RULES,
       realisations=("fir", "recursive"),
       help="quadrature rule of the discretisation (recursive: midpoint or zoh)"),
    _f("fir_normalize", "choice", "poly", "Tap normalisation", choices=_FIR_NORMALIZE,
       realisations=("fir", "recursive"),
       help="poly: exact for polynomials of degree <= order; doe: up to the degree of "
            "exactness; moment: the thesis' scaling; none: raw taps"),
    _f("fir_tol", "float", 1e-4, "Truncation tolerance", low=1e-15, high=0.5,
       families=("laguerre", "hermite"), realisations=("fir",),
       help="mass of the infinite kernel left out at each truncated end"),
    _f("iir_method", "choice", "bilinear", "IIR method", choices=_IIR_METHODS,
       realisations=("iir", "svf"), families=("laguerre",),
       help="discretisation of the continuous transfer function"),
    _f("iir_prewarp", "float", None, "Prewarp", unit="rad/s", optional=True, low=-1e15,
       high=1e15, realisations=("iir", "svf"), families=("laguerre",),
       when=(("iir_method", ("bilinear",)),),
       help="frequency where the bilinear map is exact (auto: none)"),
    _f("recursive_bits", "int", None, "Coefficient bits", optional=True, low=0, high=256,
       realisations=("recursive",), families=("jacobi",),
       help="fractional bits of the integer taps (auto: the most the 64-bit state allows)"),
    _f("recursive_input_bits", "int", 16, "Input bits", low=2, high=64,
       realisations=("recursive",), families=("jacobi",),
       help="signed width of the integer input (ADC word)"),
    _f("recursive_lsb", "float", None, "Input LSB", optional=True, low=-1e15, high=1e15,
       realisations=("recursive",), families=("jacobi",),
       help="quantisation step of the input (auto: integer counts; the signal panel scales "
            "the signal to the input width)"),
    _f("signal", "choice", "example", "Signal", choices=("example", "upload"),
       help="the shipped example or an uploaded CSV/NPY"),
)}


def field_applies(f: Field | str, state: DesignState) -> bool:
    """Whether the control ``f`` matters for ``state`` (its family, realisation and the
    fields its ``when`` names), i.e. whether a page shows or enables it.

    Parameters
    ----------
    f : Field or str
        The field or its name.
    state : DesignState
        The page's state.

    Returns
    -------
    bool

    Examples
    --------
    >>> from orthodiff.designer import DesignState, field_applies
    >>> field_applies("T", DesignState()), field_applies("T", DesignState(spec="T"))
    (False, True)
    """
    f = FIELDS[f] if isinstance(f, str) else f
    if state.family not in f.families or state.realisation not in f.realisations:
        return False
    return all(getattr(state, other) in allowed for other, allowed in f.when)


# ----------------------------------------------------------------------------- the state


class DesignError(ValueError):
    """An inadmissible design or input: the library's message and the control it belongs to.

    Parameters
    ----------
    message : str
        What is wrong and what to change (the library's message where it gave one).
    field : str or None
        The name of the :data:`FIELDS` entry to show it next to (``"signal"`` for the signal
        panel); None when no one control is to blame.

    Examples
    --------
    >>> from orthodiff.designer import DesignState, DesignError, build
    >>> try:
    ...     build(DesignState(alpha=0.5, order=2))
    ... except DesignError as exc:
    ...     exc.field
    'alpha'
    """

    def __init__(self, message: str, field: str | None = None):
        super().__init__(message)
        self.field = field


def _check_value(f: Field, value):
    """``value`` of field ``f`` in its canonical type, or a DesignError naming the rule."""
    if value is None:
        if f.optional:
            return None
        raise DesignError(f"{f.name}=None is not allowed (the field is not optional)", f.name)
    if f.kind == "choice":
        if not isinstance(value, str) or value not in f.choices:
            raise DesignError(f"{f.name}={value!r} must be one of {f.choices}", f.name)
        return value
    if isinstance(value, (bool, np.bool_)):
        raise DesignError(f"{f.name}={value!r} must be a number, not a bool", f.name)
    if f.kind == "int":
        if isinstance(value, (float, np.floating)) and float(value).is_integer():
            value = int(value)
        if not isinstance(value, (int, np.integer)):
            raise DesignError(f"{f.name}={value!r} must be an integer", f.name)
        value = int(value)
    else:
        if not isinstance(value, (int, float, np.integer, np.floating)):
            raise DesignError(f"{f.name}={value!r} must be a real number", f.name)
        value = float(value)
        if not math.isfinite(value):
            raise DesignError(f"{f.name}={value!r} must be finite", f.name)
    if (f.low is not None and value < f.low) or (f.high is not None and value > f.high):
        raise DesignError(f"{f.name}={value!r} must lie in [{f.low:g}, {f.high:g}]", f.name)
    return value


@dataclass(frozen=True)
class DesignState:
    """Every control of the designer's page: one immutable value (the defaults design the
    Jacobi differentiator of the thesis' Table 3.1 for the shipped example: alpha = beta = 3,
    N = 1, cutoff 2010.6 rad/s at ts = 0.2 ms, a 19-tap FIR filter).

    The names mirror the library: ``family``, ``order``, ``alpha``, ``beta``, ``N``,
    ``theta`` and ``mu`` are the arguments of :func:`orthodiff.design`; ``cutoff`` is in
    ``cutoff_unit`` (``cutoff=`` or ``cutoff_hz=`` of :func:`orthodiff.design`), used when
    ``spec == "cutoff"``, else ``T``; ``fir_rule``, ``fir_normalize`` and ``fir_tol`` are
    ``method``, ``normalize`` (``"none"`` for None) and ``tol`` of
    :meth:`Differentiator.discretize`; ``iir_method`` and ``iir_prewarp`` are ``method`` and
    ``prewarp`` of :meth:`Laguerre.to_iir` and :meth:`Laguerre.state_variable_filter`;
    ``recursive_bits``, ``recursive_input_bits`` and ``recursive_lsb`` are ``bits``,
    ``input_bits`` and ``lsb`` of :meth:`Jacobi.to_recursive` (which takes the FIR rule and
    normalisation as well).  None in an optional field means automatic (the library's
    default).  :data:`FIELDS` describes each field; the values are checked against it on
    construction (types, choices, the bounds there), the library's rules by :func:`build`.

    Parameters
    ----------
    family : {"jacobi", "laguerre", "hermite"}
        The family.
    order : int
        Derivative order n.
    alpha, beta : float
        Jacobi weight exponents (``alpha`` also the Laguerre exponent).
    N : int
        Polynomial degree.
    theta : {"min-delay", "delay-free", "value"}
        Evaluation point; ``"value"`` takes ``theta_value``.
    theta_value : float
        The evaluation point when ``theta == "value"``.
    mu : float or None
        Hermite centre in seconds; None: :meth:`Hermite.default_mu`.
    spec : {"cutoff", "T"}
        Whether the bandwidth is given by ``cutoff`` or by ``T``.
    cutoff : float
        Cutoff frequency in ``cutoff_unit``.
    cutoff_unit : {"rad/s", "Hz"}
        Its unit.
    T : float
        Window length or time scale in seconds.
    ts : float
        Sampling period in seconds.
    realisation : {"fir", "iir", "recursive", "svf"}
        The discrete realisation (see :data:`REALISATIONS_BY_FAMILY`).
    fir_rule : {"midpoint", "trapezoidal", "zoh", "foh"}
        FIR quadrature rule (recursive: ``"midpoint"`` or ``"zoh"``).
    fir_normalize : {"poly", "doe", "moment", "none"}
        FIR tap normalisation.
    fir_tol : float
        Truncation tolerance of the infinite Laguerre and Hermite kernels (FIR).
    iir_method : {"bilinear", "euler", "backward_diff", "zoh", "foh"}
        Discretisation of the IIR and state-variable filters.
    iir_prewarp : float or None
        Bilinear prewarping frequency in rad/s; None: none.
    recursive_bits : int or None
        Fractional bits of the recursive filter's taps; None: automatic.
    recursive_input_bits : int
        Signed width of its integer input.
    recursive_lsb : float or None
        Quantisation step of its float input; None: integer counts.
    signal : {"example", "upload"}
        The signal panel's source.

    Raises
    ------
    DesignError
        For a value of the wrong type, not among the choices, not finite or out of bounds
        (``field`` names it).

    Examples
    --------
    >>> from orthodiff.designer import DesignState
    >>> s = DesignState()
    >>> s.family, s.alpha, s.beta, s.N, s.ts
    ('jacobi', 3.0, 3.0, 1, 0.0002)
    >>> DesignState(order=2.0).order      # whole floats are accepted for integer fields
    2
    """

    family: str = "jacobi"
    order: int = 1
    alpha: float = 3.0
    beta: float = 3.0
    N: int = 1
    theta: str = "min-delay"
    theta_value: float = 0.0
    mu: float | None = None
    spec: str = "cutoff"
    cutoff: float = EXAMPLE_CUTOFF
    cutoff_unit: str = "rad/s"
    T: float = 3.6e-3
    ts: float = 2e-4
    realisation: str = "fir"
    fir_rule: str = "midpoint"
    fir_normalize: str = "poly"
    fir_tol: float = 1e-4
    iir_method: str = "bilinear"
    iir_prewarp: float | None = None
    recursive_bits: int | None = None
    recursive_input_bits: int = 16
    recursive_lsb: float | None = None
    signal: str = "example"

    def __post_init__(self):
        for fl in fields(self):
            object.__setattr__(self, fl.name, _check_value(FIELDS[fl.name],
                                                           getattr(self, fl.name)))

    def replace(self, **changes) -> DesignState:
        """A copy with ``changes`` (checked like the constructor's arguments).

        Examples
        --------
        >>> from orthodiff.designer import DesignState
        >>> DesignState().replace(alpha=5).alpha
        5.0
        """
        return replace(self, **changes)


assert tuple(FIELDS) == tuple(fl.name for fl in fields(DesignState))

_NONE_WORDS = ("", "auto", "none", "default")
_INT = re.compile(r"[+-]?\d{1,20}")
_MAX_QUERY_VALUE = 64


def _text(v) -> str:
    """One query value as text: the last of a list, bytes decoded as UTF-8."""
    if isinstance(v, (list, tuple)):
        if not v:
            raise ValueError("an empty list of values")
        v = v[-1]
    if isinstance(v, (bytes, bytearray, memoryview)):
        try:
            v = bytes(v).decode("utf-8")
        except UnicodeDecodeError:
            raise ValueError("bytes that are not UTF-8 text") from None
    if not isinstance(v, str):
        raise ValueError(f"a {type(v).__name__}, not text")
    v = v.strip()
    if len(v) > _MAX_QUERY_VALUE:
        raise ValueError(f"{len(v)} characters (at most {_MAX_QUERY_VALUE})")
    return v


def _parse(f: Field, text: str):
    """The value of field ``f`` written ``text`` (never evaluated), checked."""
    if f.optional and text.lower() in _NONE_WORDS:
        return None
    if f.kind == "choice":
        for c in f.choices:
            if text.lower() == c.lower():
                return c
        raise ValueError(f"{text!r} is not one of {f.choices}")
    if f.kind == "int":
        if not _INT.fullmatch(text):
            raise ValueError(f"{text!r} is not an integer")
        value = int(text)
    else:
        try:
            value = float(text)
        except ValueError:
            raise ValueError(f"{text!r} is not a number") from None
    return _check_value(f, value)


def state_from_query(q: Mapping) -> tuple[DesignState, dict[str, str]]:
    """The state a URL query describes, and a message for each value that could not be used.

    Never raises: unknown keys are ignored, a malformed or out-of-range value is replaced by
    the field's default and reported.  Values may be ``str``, ``bytes`` or lists of them (the
    last counts), as Bokeh's ``request.arguments`` gives them (``{name: [bytes]}``); nothing
    is evaluated.  ``auto`` (or an empty value) is None for an optional field.

    Parameters
    ----------
    q : mapping
        Query key -> value(s).

    Returns
    -------
    state : DesignState
    problems : dict of str to str
        Field name -> what was wrong with its value (empty for a clean query).

    Examples
    --------
    >>> from orthodiff.designer import state_from_query
    >>> s, bad = state_from_query({"alpha": [b"4.5"], "N": "x", "zzz": "1"})
    >>> s.alpha, s.N, bad
    (4.5, 1, {'N': "N='x' is not an integer; the default 1 is used"})
    """
    values: dict[str, Any] = {}
    problems: dict[str, str] = {}
    items: dict = {}
    try:
        for k, v in (q.items() if isinstance(q, Mapping) else ()):
            if isinstance(k, (bytes, bytearray)):
                k = bytes(k).decode("utf-8", "replace")
            if isinstance(k, str) and k in FIELDS:
                items[k] = v
    except Exception:  # a mapping that cannot be read: nothing usable in it
        items = {}
    for name, f in FIELDS.items():
        if name not in items:
            continue
        raw = items[name]
        try:
            values[name] = _parse(f, _text(raw))
        except (ValueError, TypeError) as exc:
            msg = exc.args[0] if exc.args else str(exc)
            prefix = "" if msg.startswith(f"{name}=") else f"{name}="
            if prefix and not msg.startswith("'"):
                shown = repr(_safe_text(raw))
                problems[name] = f"{name}={shown}: {msg}; the default {f.default!r} is used"
            else:
                problems[name] = f"{prefix}{msg}; the default {f.default!r} is used"
    return DesignState(**values), problems


def _safe_text(raw) -> str:
    try:
        s = raw[-1] if isinstance(raw, (list, tuple)) and raw else raw
        if isinstance(s, (bytes, bytearray)):
            s = bytes(s).decode("utf-8", "replace")
        s = str(s)
    except Exception:
        s = "?"
    return s if len(s) <= _MAX_QUERY_VALUE else s[:_MAX_QUERY_VALUE] + "..."


def state_to_query(state: DesignState) -> dict[str, str]:
    """Every field of ``state`` as URL query text (floats by their repr, None as ``auto``).

    All fields are written, defaults included, so a bookmarked URL keeps its meaning when the
    defaults change; ``state_from_query(state_to_query(s))[0] == s`` exactly.

    Parameters
    ----------
    state : DesignState

    Returns
    -------
    dict of str to str
        In the order of :data:`FIELDS`.

    Examples
    --------
    >>> from orthodiff.designer import DesignState, state_to_query
    >>> q = state_to_query(DesignState())
    >>> q["family"], q["cutoff"], q["mu"]
    ('jacobi', '2010.6192982974676', 'auto')
    """
    out = {}
    for name in FIELDS:
        v = getattr(state, name)
        out[name] = "auto" if v is None else (repr(v) if isinstance(v, float) else str(v))
    return out


# ----------------------------------------------------------------------------- building


@dataclass(frozen=True, eq=False)
class Design:
    """A built design: the state, the continuous differentiator, its discrete filter and the
    figures of the page.

    Attributes
    ----------
    state : DesignState
        What was built.
    differentiator : Differentiator
        The realised continuous design (``filter.differentiator``: a Jacobi window rounded
        to whole samples, a Hermite centre shifted by the truncation).
    filter : DiscreteFilter
        The realisation: FIRFilter, IIRFilter, StateVariableFilter or RecursiveJacobi.
    figures : dict
        ``family``, ``realisation`` (the filter's class), ``order``, ``ts``, ``delay_s``,
        ``delay_samples``, ``window`` (taps; None for the infinite IIR and state-variable
        responses), ``window_s``, ``degree_of_exactness``, ``error_norm_db`` (J of (3.12),
        ``filter.error_norm()``), ``nyquist_attenuation_db`` (``|H(pi/ts)| / |H(w_c)|`` of the
        realised filter, :func:`orthodiff.tuning.problem.realised_attenuation_db`), the
        ``cost_*`` counts of ``filter.cost()`` (multiplications, additions, operations,
        coefficients, past_inputs, past_outputs, storage), ``cutoff_rad_s``, ``cutoff_hz``,
        ``nyquist_rad_s``, ``T``, ``theta`` (the realised number) and the realised shape
        (``alpha``, ``beta``, ``N``, ``mu`` where the family has them).
    warnings : tuple of str
        The library's warnings while building (``"Category: message"``).

    Examples
    --------
    >>> from orthodiff.designer import DesignState, build
    >>> d = build(DesignState())
    >>> type(d.filter).__name__, d.figures["delay_samples"] == d.filter.delay_samples
    ('FIRFilter', True)
    """

    state: DesignState
    differentiator: Any
    filter: Any
    figures: dict
    warnings: tuple = ()


_NAME_FIELD = {
    "alpha": "alpha", "beta": "beta", "N": "N", "mu": "mu", "ts": "ts", "order": "order",
    "n": "order", "theta": "theta_value", "cutoff": "cutoff", "cutoff_hz": "cutoff",
    "T": "T", "bits": "recursive_bits", "input_bits": "recursive_input_bits",
    "lsb": "recursive_lsb", "tol": "fir_tol", "normalize": "fir_normalize",
    "prewarp": "iir_prewarp", "lam": "alpha",
}
_LEADING_NAME = re.compile(r"^\s*(?:the\s+)?([A-Za-z_]\w*)=")


def _field_of(exc: Exception, state: DesignState, stage: str) -> str | None:
    """The control a library error belongs to, from the name its message starts with."""
    from .._validation import CutoffAboveNyquistError

    spec_field = "cutoff" if state.spec == "cutoff" else "T"
    if isinstance(exc, CutoffAboveNyquistError) or "Nyquist" in str(exc):
        return spec_field
    if type(exc).__name__ == "StateOverflowError":
        return "recursive_bits"
    if "n-1=" in str(exc) and state.family in ("jacobi", "laguerre"):
        # the order rule names alpha and beta: the one that breaks it (alpha first)
        return "beta" if state.alpha > state.order - 1 and state.family == "jacobi" else "alpha"
    if "normalisation" in str(exc) or "normalization" in str(exc):
        return "fir_normalize"
    m = _LEADING_NAME.match(str(exc))
    if m:
        name = m.group(1)
        if name == "method":
            return "fir_rule" if state.realisation in ("fir", "recursive") else "iir_method"
        if name == "theta" and state.theta != "value":
            return "theta"
        if name in ("T", "cutoff", "cutoff_hz"):
            return spec_field
        if name in _NAME_FIELD:
            return _NAME_FIELD[name]
    if stage == "window":
        return spec_field
    return None if stage == "design" else "realisation"


def _recipe(state: DesignState) -> tuple[dict, str, dict]:
    """The library calls a state stands for: the keywords of :func:`orthodiff.design`, the
    name of the realising method and its keywords (after ``ts``)."""
    s = state
    theta = s.theta_value if s.theta == "value" else s.theta
    dk: dict[str, Any] = {"family": s.family}
    if s.spec == "cutoff":
        dk["cutoff_hz" if s.cutoff_unit == "Hz" else "cutoff"] = s.cutoff
    else:
        dk["T"] = s.T
    dk["ts"] = s.ts
    dk["order"] = s.order
    if s.family in ("jacobi", "laguerre"):
        dk["alpha"] = s.alpha
    if s.family == "jacobi":
        dk["beta"] = s.beta
    dk["N"] = s.N
    dk["theta"] = theta
    if s.family == "hermite" and s.mu is not None:
        dk["mu"] = s.mu
    normalize = None if s.fir_normalize == "none" else s.fir_normalize
    if s.realisation == "fir":
        meth = "discretize"
        rk: dict[str, Any] = {"order": s.order, "method": s.fir_rule, "normalize": normalize}
        if s.family != "jacobi":
            rk["tol"] = s.fir_tol
    elif s.realisation in ("iir", "svf"):
        meth = "to_iir" if s.realisation == "iir" else "state_variable_filter"
        rk = {"order": s.order, "method": s.iir_method}
        if s.iir_prewarp is not None:
            rk["prewarp"] = s.iir_prewarp
    else:
        meth = "to_recursive"
        rk = {"order": s.order}
        if s.recursive_bits is not None:
            rk["bits"] = s.recursive_bits
        rk["input_bits"] = s.recursive_input_bits
        if s.recursive_lsb is not None:
            rk["lsb"] = s.recursive_lsb
        rk["method"] = s.fir_rule
        rk["normalize"] = normalize
    return dk, meth, rk


def _check_combination(s: DesignState) -> None:
    if s.realisation not in REALISATIONS_BY_FAMILY[s.family]:
        need = {"iir": "laguerre", "svf": "laguerre", "recursive": "jacobi"}[s.realisation]
        raise DesignError(
            f"realisation={s.realisation!r} needs family={need!r} (a {s.family} design has "
            f"the realisations {REALISATIONS_BY_FAMILY[s.family]}); choose another "
            "realisation or family", "realisation")
    if s.realisation == "recursive" and s.fir_rule not in _RECURSIVE_RULES:
        raise DesignError(
            f"fir_rule={s.fir_rule!r}: the recursive realisation needs taps that are a "
            f"polynomial in the tap index, given by the rules {_RECURSIVE_RULES}", "fir_rule")


def _warning_text(w) -> str:
    return f"{w.category.__name__}: {w.message}"


def build(state: DesignState, *, error_norm: bool = True) -> Design:
    """The design ``state`` describes, with the library's calls: :func:`orthodiff.design`
    then the realisation's method (see :func:`export_python` for the exact calls).

    The window is counted (``fir_window``) and refused beyond :data:`MAX_WINDOW` taps
    (:data:`MAX_RECURSIVE_WINDOW` for the recursive realisation) before any tap is computed,
    so no state takes more than about a second and a half (the error norm J of the longest
    windows dominates; see ``benchmarks/bench_designer_model.py``).

    Parameters
    ----------
    state : DesignState
    error_norm : bool
        Compute the error norm J (``figures["error_norm_db"]``); with False it is None, to be
        computed later (the designer page does it off the redraw path: J of a window of
        thousands of taps takes a few tenths of a second).

    Returns
    -------
    Design

    Raises
    ------
    DesignError
        The library's message for an inadmissible design (alpha below the order, a cutoff
        above Nyquist, a realisation the family does not have, ...), with ``field`` naming
        the control to change.

    Examples
    --------
    >>> from orthodiff.designer import DesignState, build
    >>> d = build(DesignState(family="laguerre", realisation="iir"))
    >>> type(d.filter).__name__, d.figures["window"]
    ('IIRFilter', None)
    >>> build(DesignState(), error_norm=False).figures["error_norm_db"] is None
    True
    >>> try:
    ...     build(DesignState(cutoff=20000.0))
    ... except ValueError as exc:
    ...     exc.field, "Nyquist" in str(exc)
    ('cutoff', True)
    """
    if not isinstance(state, DesignState):
        raise TypeError(f"state={state!r} must be a DesignState")
    import orthodiff as od

    _check_combination(state)
    dk, meth, rk = _recipe(state)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        stage = "design"
        try:
            d = od.design(**dk)
            stage = "window"
            _check_window(d, state)
            stage = "realisation"
            f = getattr(d, meth)(state.ts, **rk)
            stage = "figures"
            figures = _figures(state, d, f, error_norm)
        except DesignError:
            raise
        except (ValueError, ZeroDivisionError, ArithmeticError) as exc:
            field_ = _field_of(exc, state, stage)
            raise DesignError(str(exc), field_) from None
    seen = []
    for w in caught:
        t = _warning_text(w)
        if t not in seen and not issubclass(w.category, DeprecationWarning):
            seen.append(t)
    return Design(state=state, differentiator=getattr(f, "differentiator", None) or d,
                  filter=f, figures=figures, warnings=tuple(seen))


def _check_window(d, state: DesignState) -> None:
    """Refuse, by counting, a window (an IIR or state-variable filter: the FIR truncation of
    its response at 1e-4 of the mass) longer than the designer's limit."""
    from ..discrete.fir import taps_of_cells

    infinite = state.realisation in ("iir", "svf")
    tol = {} if state.family == "jacobi" else {"tol": 1e-4 if infinite else state.fir_tol}
    _, cells = d.fir_window(state.ts, order=state.order, **tol)
    if not infinite:
        taps = taps_of_cells(cells, state.fir_rule)
        what = f"the window has {taps} taps"
    else:
        taps = int(cells)
        what = f"the impulse response lasts {taps} samples (to 1e-4 of its mass)"
    limit = MAX_RECURSIVE_WINDOW if state.realisation == "recursive" else MAX_WINDOW
    if taps > limit:
        spec = "cutoff" if state.spec == "cutoff" else "T"
        raise DesignError(
            f"{what} at ts={state.ts!r} s, more than the designer's limit of {limit} for the "
            f"{state.realisation} realisation: raise the cutoff (or shorten T) or sample more "
            "slowly (a larger ts); the library realises longer windows", spec)


def _filter_response(f, w: np.ndarray) -> np.ndarray:
    """The filter's response at ``w``; the highest order's row of a state-variable filter."""
    H = np.asarray(f.frequency_response(w))
    return H[-1] if H.ndim == 2 else H


def _figures(state: DesignState, d0, f, error_norm: bool = True) -> dict:
    from ..tuning.problem import realised_attenuation_db

    d = getattr(f, "differentiator", None) or d0
    nyq = math.pi / f.ts
    c = f.cost()
    window = getattr(f, "window", None)
    fig: dict[str, Any] = {
        "family": d.family,
        "realisation": type(f).__name__,
        "order": int(f.order),
        "ts": float(f.ts),
        "delay_s": float(f.delay),
        "delay_samples": float(f.delay_samples),
        "window": None if window is None else int(window),
        "window_s": None if window is None else float(window * f.ts),
        "degree_of_exactness": int(d.degree_of_exactness(f.order)),
        "error_norm_db": float(f.error_norm()) if error_norm else None,
        "nyquist_attenuation_db": float(realised_attenuation_db(f, nyq, d.cutoff)),
        "cost_multiplications": c.multiplications,
        "cost_additions": c.additions,
        "cost_operations": c.operations,
        "cost_coefficients": c.coefficients,
        "cost_past_inputs": c.past_inputs,
        "cost_past_outputs": c.past_outputs,
        "cost_storage": c.storage,
        "cutoff_rad_s": float(d.cutoff),
        "cutoff_hz": float(d.cutoff_hz),
        "nyquist_rad_s": nyq,
        "T": float(d.T),
        "theta": float(d.theta),
    }
    for name in ("alpha", "beta", "N", "mu"):
        if hasattr(d, name):
            v = getattr(d, name)
            fig[name] = int(v) if name == "N" else float(v)
    return fig


# ----------------------------------------------------------------------------- signals


@dataclass(frozen=True, eq=False)
class Signal:
    """A uniformly sampled signal for the signal panel.

    Attributes
    ----------
    t : numpy.ndarray
        Sample times in seconds (uniform, step ``ts``).
    y : numpy.ndarray
        The samples.
    ts : float
        Sampling period in seconds.
    name : str
        Where it came from (the file name, or :data:`EXAMPLE_NAME`).
    column : str
        The column of the file the samples are from.
    x : numpy.ndarray or None
        The noise-free signal, where known (the shipped example).
    truth : callable or None
        ``truth(order, delay)``: the exact ``x^(order)(t - delay)`` at the sample times,
        where known.

    Examples
    --------
    >>> from orthodiff.designer import example_signal
    >>> s = example_signal()
    >>> s.y.size, s.ts, s.truth is not None
    (2000, 0.0002, True)
    """

    t: np.ndarray
    y: np.ndarray
    ts: float
    name: str
    column: str = "y"
    x: np.ndarray | None = None
    truth: Callable[[int, float], np.ndarray] | None = field(default=None, repr=False)


def example_signal() -> Signal:
    """The shipped example (:func:`orthodiff.examples.two_sines`, the signal of
    ``orthodiff differentiate`` without an input), with its noise-free part and exact
    derivatives.

    Returns
    -------
    Signal

    Examples
    --------
    >>> from orthodiff.designer import example_signal
    >>> example_signal().name
    'shipped example (thesis Example 3.8, synthetic)'
    """
    from ..examples import two_sines

    s = two_sines()
    return Signal(t=s.t, y=s.y, ts=float(s.ts), name=EXAMPLE_NAME, column="y", x=s.x,
                  truth=s.derivative)


_UPLOAD_EXTENSIONS = (".csv", ".txt", ".tsv", ".dat", ".npy", ".parquet")


def _safe_name(filename: str) -> str:
    base = os.path.basename(str(filename).replace("\\", "/")) or "upload"
    base = re.sub(r"[^A-Za-z0-9._-]", "_", base)[:100]
    return base if base.strip(".") else "upload"


def parse_upload(data: bytes, filename: str, *, limit: int = MAX_UPLOAD_BYTES,
                 ts: float | None = None, column: str | None = None,
                 time_column: str | None = None) -> Signal:
    """The signal of an uploaded file, read by the command line's readers.

    The bytes are written to a private temporary file and read by
    :func:`orthodiff.io.read_table` (CSV dialects, NPY, Parquet, told apart by content) and
    :func:`orthodiff.io.select_signal` (the time base: ``time_column``, ``ts``, or a column
    named ``t`` or ``time``; the signal: ``column``, a column named ``y`` or the only other
    one), exactly as ``orthodiff differentiate FILE`` reads it.  A time column must be
    uniformly sampled (the designer's filters run on a grid; a ValueError names the sample
    that is off).  Blank fields are refused with the line named.

    Parameters
    ----------
    data : bytes
        The file's content.
    filename : str
        Its name as the user gave it (the extension must be one of ``.csv``, ``.txt``,
        ``.tsv``, ``.dat``, ``.npy``, ``.parquet``; only the base name is used).
    limit : int
        The largest size in bytes (default :data:`MAX_UPLOAD_BYTES`).
    ts : float, optional
        The sampling period in seconds for a file without a time column (the designer passes
        its current ``ts``).
    column, time_column : str, optional
        The signal and time columns (name or position), as ``--column``/``--time-column``.

    Returns
    -------
    Signal

    Raises
    ------
    ValueError
        If the file is too large (the message names its size and the limit), has another
        extension, or is not a readable table (the readers' message, naming the line), has
        fewer than 2 samples or non-finite values.
    TypeError
        If ``data`` is not bytes.

    Examples
    --------
    >>> from orthodiff.designer import parse_upload
    >>> s = parse_upload(b"t,y\\n0,0\\n0.001,1\\n0.002,4\\n", "ramp.csv")
    >>> s.ts, s.y.tolist(), s.column
    (0.001, [0.0, 1.0, 4.0], 'y')
    """
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise TypeError(f"data must be bytes, not {type(data).__name__}")
    data = bytes(data)
    limit = int(limit)
    if len(data) > limit:
        raise ValueError(f"{filename!s} is {len(data)} bytes ({len(data) / 2**20:.1f} MiB), "
                         f"larger than the upload limit of {limit} bytes "
                         f"({limit / 2**20:.1f} MiB); upload a shorter record or a part of it")
    name = _safe_name(filename)
    ext = os.path.splitext(name)[1].lower()
    if ext not in _UPLOAD_EXTENSIONS:
        raise ValueError(f"{filename!s}: upload a CSV or NPY file (the name must end in one "
                         f"of {', '.join(_UPLOAD_EXTENSIONS)}), got {ext or 'no extension'!r}")
    if not data.strip():
        raise ValueError(f"{filename!s} is empty")
    from ..io import MissingValueError, NotUniformError, read_table, select_signal

    with tempfile.TemporaryDirectory(prefix="orthodiff-upload-") as tmp:
        path = os.path.join(tmp, name)
        with open(path, "wb") as fh:
            fh.write(data)
        try:
            table = read_table(path)
            t, y, ts_found, col = select_signal(table, column, time_column,
                                                None if _has_time(table, time_column) else ts)
        except ImportError as exc:
            raise ValueError(f"{filename!s}: {exc}") from None
        except NotUniformError as exc:
            raise ValueError(
                f"{filename!s}: the time column is not uniformly sampled (sample {exc.sample} "
                f"is {exc.distance:.3g} s off the least-squares grid; the largest step is "
                f"{exc.largest_step:.3g} s): the designer's filters run on a uniform grid; "
                "resample the signal, or upload the signal column alone and set the sampling "
                "period ts") from None
        except MissingValueError as exc:
            what = exc.what.replace(repr(path), repr(str(filename)))
            raise ValueError(f"{what}; fill it in (the designer needs every value)") from None
        except ValueError as exc:
            msg = str(exc).replace(repr(path), repr(str(filename))).replace(path, str(filename))
            for cli, here in _CLI_WORDS:
                msg = msg.replace(cli, here)
            if str(filename) not in msg:
                msg = f"{filename!s}: {msg}"
            raise ValueError(msg) from None
    y = np.ascontiguousarray(y, dtype=np.float64)
    t = np.ascontiguousarray(t, dtype=np.float64)
    if y.size < 2:
        raise ValueError(f"{filename!s} holds {y.size} sample(s); the signal needs at least 2")
    bad = ~np.isfinite(y)
    if bad.any():
        raise ValueError(f"{filename!s}: column {col!r} holds NaN or inf at sample "
                         f"{int(np.argmax(bad))} (counted from 0; {int(bad.sum())} of {y.size} "
                         "are not finite); clean the data")
    return Signal(t=t, y=y, ts=float(ts_found), name=str(filename), column=str(col))


_CLI_WORDS = (  # the readers' advice in the command line's words, and in the designer's
    ("give --time-column or --ts", "name the time column 't' or 'time', or set the sampling "
     "period ts"),
    ("choose the signal with --column", "name the signal column 'y' (or keep one column "
     "besides the time)"),
    ("--time-column", "the time column"), ("--column", "the signal column"), ("--ts", "ts"),
)


def _has_time(table, time_column) -> bool:
    return time_column is not None or "t" in table.names or "time" in table.names


def state_for_signal(state: DesignState, signal: Signal) -> DesignState:
    """``state`` with the sampling period of ``signal`` (and ``signal="example"`` for the
    shipped example, ``"upload"`` otherwise).

    Parameters
    ----------
    state : DesignState
    signal : Signal

    Returns
    -------
    DesignState

    Examples
    --------
    >>> from orthodiff.designer import DesignState, parse_upload, state_for_signal
    >>> s = parse_upload(b"t,y\\n0,0\\n0.001,1\\n0.002,4\\n", "ramp.csv")
    >>> state_for_signal(DesignState(), s).ts
    0.001
    """
    src = "example" if signal.name == EXAMPLE_NAME else "upload"
    return state.replace(ts=float(signal.ts), signal=src)


# ----------------------------------------------------------------------------- views


def _grid(design: Design, n_freq: int) -> np.ndarray:
    d, f = design.differentiator, design.filter
    nyq = math.pi / f.ts
    lo = min(d.cutoff, nyq) / 100.0
    return np.geomspace(lo, nyq, int(n_freq))


def _impulse(f, d, state: DesignState) -> np.ndarray:
    """The impulse response of the realised filter (taps; simulated for IIR and SVF)."""
    taps = getattr(f, "taps", None)
    if taps is not None:
        return np.asarray(taps, dtype=float)
    q = getattr(f, "quantized_taps", None)
    if q is not None:
        return np.asarray(q, dtype=float)
    # infinite responses: as long as the FIR truncation of the same design (tol 1e-6)
    _, cells = d.fir_window(f.ts, order=f.order, tol=1e-6)
    n = int(min(max(2 * cells, 16), MAX_WINDOW))
    imp = np.zeros(n)
    imp[0] = 1.0
    h = np.asarray(f.apply(imp))
    return np.asarray(h[-1] if h.ndim == 2 else h, dtype=float)


def _group_delay(f, w: np.ndarray) -> np.ndarray:
    """``-d arg H / d w`` by a central difference of the response ratio (no unwrapping)."""
    h = w * 1e-5
    up, dn = _filter_response(f, w + h), _filter_response(f, w - h)
    with np.errstate(divide="ignore", invalid="ignore"):
        return -np.angle(up / dn) / (2 * h)


def views(design: Design, signal: Signal | None = None, *, n_freq: int = 400,
          n_kernel: int = 400, max_points: int = 20000) -> dict[str, dict[str, np.ndarray]]:
    """The data of every plot of the page, as dicts of equal-length columns (ready for a
    ``ColumnDataSource`` each).

    Frequencies are log-spaced from a hundredth of the cutoff (or of Nyquist) to the Nyquist
    frequency ``pi / ts``, given in rad/s (``w``) and Hz (``f_hz``).  Columns that do not
    apply to the design are NaN (so every design has the same columns).

    - ``"amplitude"``: ``w``, ``f_hz``, ``continuous`` ``|(i w)^n G(w)|`` of the realised
      continuous design, ``discrete`` ``|H(w)|`` of the filter
      (``filter.frequency_response``), ``lowpass`` (:func:`orthodiff.spectra.
      lowpass_approximation`; NaN for Hermite), ``envelope_lower`` and ``envelope_upper``
      (:meth:`Jacobi.envelopes`; NaN for the other families).
    - ``"markers"``: ``name`` ("cutoff", "nyquist"), ``w``, ``f_hz``.
    - ``"phase"``: ``w``, ``f_hz``, ``phase_continuous`` and ``phase_discrete`` (radians,
      after removing the stated delay: ``arg(H(w) e^{i w delay})``), ``group_delay_continuous``
      (:meth:`Differentiator.group_delay`) and ``group_delay_discrete`` (seconds).
    - ``"kernel"``: ``t`` (lags over the support, or the truncated window), ``g`` (the
      kernel of the n-th derivative, :meth:`Differentiator.kernel_derivative`) and ``step``
      (the continuous step response of the n-th derivative estimator); NaN at a window end
      where the kernel is infinite (alpha or beta below the order).
    - ``"impulse"``: ``k``, ``t = k ts``, ``h`` (taps, or the simulated impulse response of an
      IIR or state-variable filter) and ``h_over_ts`` (comparable with ``g``).
    - ``"step"``: ``t``, ``s`` (the discrete step response, the cumulative sum of ``h``).
    - ``"signal"`` (with ``signal``): ``t``, ``y``, ``estimate`` (the filter's output at
      ``t``), ``t_estimate = t - delay`` (where the estimate belongs), ``x`` (the noise-free
      signal) and ``truth`` (``x^(n)(t - delay)``), NaN where unknown; at most
      ``max_points`` rows (every k-th sample of a longer signal).

    Parameters
    ----------
    design : Design
    signal : Signal, optional
        Its ``ts`` must be the design's.
    n_freq, n_kernel : int
        Points of the frequency grid and of the kernel's lag grid.
    max_points : int
        The most rows of the signal view.

    Returns
    -------
    dict of str to dict of str to numpy.ndarray

    Raises
    ------
    DesignError
        With ``field="signal"`` for a signal shorter than the window, ``field="ts"`` for a
        signal sampled at another step.

    Examples
    --------
    >>> import numpy as np
    >>> from orthodiff.designer import DesignState, build, views
    >>> d = build(DesignState())
    >>> v = views(d, n_freq=50)
    >>> a = v["amplitude"]
    >>> bool(np.allclose(a["discrete"], abs(d.filter.frequency_response(a["w"]))))
    True
    """
    f, d, s = design.filter, design.differentiator, design.state
    n = int(f.order)
    w = _grid(design, n_freq)
    H = _filter_response(f, w)
    G = d.frequency_response(w, n)
    nanw = np.full(w.shape, np.nan)
    if d.family in ("jacobi", "laguerre"):
        from ..spectra import lowpass_approximation

        low = lowpass_approximation(d, w, n)
    else:
        low = nanw.copy()
    lo_env, up_env = nanw.copy(), nanw.copy()
    if d.family == "jacobi":
        try:
            lo_env, up_env = d.envelopes(w, n)
        except (ValueError, ArithmeticError):  # no closed form for this design
            pass
    out: dict[str, dict[str, np.ndarray]] = {}
    fhz = w / (2 * math.pi)
    out["amplitude"] = {"w": w, "f_hz": fhz, "continuous": np.abs(G), "discrete": np.abs(H),
                        "lowpass": np.asarray(low, float), "envelope_lower":
                        np.asarray(lo_env, float), "envelope_upper": np.asarray(up_env, float)}
    marks = np.array([d.cutoff, math.pi / f.ts])
    out["markers"] = {"name": np.array(["cutoff", "nyquist"]), "w": marks,
                      "f_hz": marks / (2 * math.pi)}
    with np.errstate(invalid="ignore", divide="ignore"):
        out["phase"] = {
            "w": w, "f_hz": fhz,
            "phase_continuous": np.angle(G * np.exp(1j * w * d.delay)),
            "phase_discrete": np.angle(H * np.exp(1j * w * f.delay)),
            "group_delay_continuous": np.asarray(d.group_delay(w), float),
            "group_delay_discrete": _group_delay(f, w),
        }
    h = _impulse(f, d, s)
    k = np.arange(h.size)
    lo_s, hi_s = d.support
    span = h.size * f.ts if not math.isfinite(hi_s - lo_s) else hi_s
    t = np.linspace(max(lo_s, 0.0), span, int(n_kernel))
    g = d.kernel_derivative(t, n)
    if n == 0:
        step = d.step_response(t)
    else:
        step = d.kernel_derivative(t, n - 1) - d.kernel_derivative(np.array([0.0]), n - 1)[0]
    g, step = np.asarray(g, float), np.asarray(step, float)
    # an integrable singularity at a window end (alpha or beta below the order): NaN, a gap
    out["kernel"] = {"t": t, "g": np.where(np.isfinite(g), g, np.nan),
                     "step": np.where(np.isfinite(step), step, np.nan)}
    out["impulse"] = {"k": k, "t": k * f.ts, "h": h, "h_over_ts": h / f.ts}
    out["step"] = {"t": k * f.ts, "s": np.cumsum(h)}
    if signal is not None:
        run = _run(design, signal)
        stride = max(1, math.ceil(signal.y.size / max(int(max_points), 2)))
        sl = slice(None, None, stride)
        out["signal"] = {"t": signal.t[sl], "y": signal.y[sl], "estimate": run["estimate"][sl],
                         "t_estimate": (signal.t - f.delay)[sl], "x": run["x"][sl],
                         "truth": run["truth"][sl]}
    return out


def _start(f, d) -> int:
    """The first output compared with the truth: past the window (the CLI's convention), or
    past the FIR truncation of an infinite response."""
    window = getattr(f, "window", None)
    if window is not None:
        return int(window)
    return int(d.fir_window(f.ts, order=f.order, tol=1e-4)[1])


def _run(design: Design, signal: Signal) -> dict:
    f = design.filter
    if not isinstance(signal, Signal):
        raise TypeError(f"signal={signal!r} must be a Signal")
    if not math.isclose(signal.ts, f.ts, rel_tol=1e-9):
        raise DesignError(f"the signal is sampled at ts={signal.ts!r} s and the design at "
                          f"ts={f.ts!r} s: set ts to {signal.ts!r}", "ts")
    window = getattr(f, "window", None)
    if window is not None and window > signal.y.size:
        raise DesignError(
            f"the window of {window} samples is longer than the signal ({signal.y.size} "
            f"samples of {signal.name}): shorten the window (a higher cutoff or a smaller T) "
            "or use a longer record", "signal")
    y = signal.y
    info: dict[str, Any] = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            if type(f).__name__ == "RecursiveJacobi" and f.lsb is None:
                peak = float(np.max(np.abs(y)))
                q = peak / (2 ** (f.input_bits - 1) - 1) if peak > 0 else 1.0
                est = np.asarray(f.apply(np.rint(y / q)), dtype=float) * q
                info["lsb"] = q
            else:
                est = np.asarray(f.apply(y))
                if est.ndim == 2:  # a state-variable filter: orders 0..n
                    est = est[-1]
        except ValueError as exc:
            raise DesignError(f"{signal.name}: {exc}", "signal") from None
    nan = np.full(y.shape, np.nan)
    x = signal.x if signal.x is not None else nan
    truth = (np.asarray(signal.truth(int(f.order), float(f.delay)), dtype=float)
             if signal.truth is not None else nan)
    return {"estimate": np.asarray(est, dtype=float), "x": x, "truth": truth, **info}


def signal_figures(design: Design, signal: Signal) -> dict:
    """The numbers of the signal panel.

    Parameters
    ----------
    design : Design
    signal : Signal

    Returns
    -------
    dict
        ``name``, ``column``, ``samples``, ``ts``, ``duration_s``, ``valid`` (outputs with a
        full window), ``rmse`` (against the truth at the stated delay, from the sample
        ``rmse_from``, :func:`orthodiff.metrics.rmse`; None without a truth) and, for a
        recursive filter without an ``lsb``, the ``lsb`` the panel quantised the signal with.

    Raises
    ------
    DesignError
        As :func:`views`.

    Examples
    --------
    >>> from orthodiff.designer import DesignState, build, example_signal, signal_figures
    >>> fig = signal_figures(build(DesignState()), example_signal())
    >>> fig["samples"], round(fig["rmse"], 2)    # as ``orthodiff differentiate`` reports it
    (2000, 35.69)
    """
    from .. import metrics

    run = _run(design, signal)
    f, d = design.filter, design.differentiator
    start = _start(f, d)
    est = run["estimate"]
    out: dict[str, Any] = {
        "name": signal.name, "column": signal.column, "samples": int(signal.y.size),
        "ts": float(signal.ts), "duration_s": float(signal.y.size * signal.ts),
        "valid": int(np.isfinite(est).sum()), "rmse": None, "rmse_from": start,
    }
    if signal.truth is not None and start < est.size:
        out["rmse"] = metrics.rmse(run["truth"], est, start)
    if "lsb" in run:
        out["lsb"] = run["lsb"]
    return out


# ----------------------------------------------------------------------------- tuning


def autotune_result(signal: Signal, *, family: str = "all", order: int = 1,
                    progress=None, **options):
    """:func:`orthodiff.autotune` on ``signal`` (its ``y`` and ``ts``).

    Parameters
    ----------
    signal : Signal
    family : {"all", "jacobi", "laguerre", "hermite"}
        ``"all"`` (default): the three families compared (an ``AutotuneComparison``).
    order : int
    progress : callable, optional
        ``progress(evaluations, elapsed_seconds)``, as for :func:`orthodiff.autotune`.
    **options
        Further keywords of :func:`orthodiff.autotune` (``kappa``, ``N``, ``constraints``,
        ``search``, ...).

    Returns
    -------
    AutotuneResult or AutotuneComparison

    Examples
    --------
    >>> from orthodiff.designer import autotune_result, example_signal
    >>> from orthodiff.tuning import SearchOptions
    >>> r = autotune_result(example_signal(), family="laguerre",
    ...                     search=SearchOptions(n_starts=0, n_local=1, maxiter=8))
    >>> r.family
    'laguerre'
    """
    import orthodiff as od

    return od.autotune(signal.y, signal.ts, order=order, family=family, progress=progress,
                       **options)


def state_from_result(res, base: DesignState | None = None) -> DesignState:
    """The state of a tuning result's design (``res.best`` of a comparison): its family,
    shape, theta and realised ``T`` (``spec="T"``), sampling period and FIR options, the
    other fields from ``base``.

    Parameters
    ----------
    res : AutotuneResult or AutotuneComparison
    base : DesignState, optional
        Where the fields the result does not set come from (default: the defaults).

    Returns
    -------
    DesignState

    Examples
    --------
    >>> from orthodiff.designer import autotune_result, example_signal, state_from_result
    >>> from orthodiff.tuning import SearchOptions
    >>> r = autotune_result(example_signal(), family="laguerre",
    ...                     search=SearchOptions(n_starts=0, n_local=1, maxiter=8))
    >>> s = state_from_result(r)
    >>> s.family, s.spec, s.T == r.differentiator.T
    ('laguerre', 'T', True)
    """
    best = getattr(res, "best", res)
    best = best() if callable(best) else best
    d, f = best.differentiator, best.filter
    base = DesignState() if base is None else base
    p = d.params()
    th = p.get("theta", "min-delay")
    changes: dict[str, Any] = {"family": d.family, "order": int(f.order), "N": int(p["N"]),
                               "spec": "T", "T": float(d.T), "ts": float(f.ts)}
    if isinstance(th, str):
        changes["theta"] = th
    else:
        changes["theta"], changes["theta_value"] = "value", float(th)
    if "alpha" in p:
        changes["alpha"] = float(p["alpha"])
    if "beta" in p:
        changes["beta"] = float(p["beta"])
    if "mu" in p:
        changes["mu"] = float(p["mu"])
    kind = type(f).__name__
    if kind == "IIRFilter":
        changes["realisation"] = "iir"
        changes["iir_method"] = f.method
        changes["iir_prewarp"] = f.prewarp
    else:
        changes["realisation"] = "fir"
        changes["fir_rule"] = f.method
        changes["fir_normalize"] = "none" if f.normalize is None else f.normalize
    return base.replace(**changes)


def tune(signal: Signal, *, family: str = "all", order: int | None = None, progress=None,
         base: DesignState | None = None, **options) -> DesignState:
    """Tune a design on ``signal`` with :func:`orthodiff.autotune`; the chosen design as a
    state (:func:`autotune_result` then :func:`state_from_result`).

    Parameters
    ----------
    signal : Signal
    family : {"all", "jacobi", "laguerre", "hermite"}
        ``"all"`` (default) tunes the three families and keeps the best.
    order : int, optional
        Derivative order; default ``base.order``.
    progress : callable, optional
        ``progress(evaluations, elapsed_seconds)``, called at most every 0.1 s.
    base : DesignState, optional
        The fields the tuning does not set (default: the defaults); its ``ts`` and
        ``signal`` are replaced by the signal's (:func:`state_for_signal`).
    **options
        Further keywords of :func:`orthodiff.autotune`.

    Returns
    -------
    DesignState

    Examples
    --------
    >>> from orthodiff.designer import example_signal, tune
    >>> from orthodiff.tuning import SearchOptions
    >>> s = tune(example_signal(), family="laguerre",
    ...          search=SearchOptions(n_starts=0, n_local=1, maxiter=8))
    >>> s.family, s.signal
    ('laguerre', 'example')
    """
    base = state_for_signal(DesignState() if base is None else base, signal)
    order = base.order if order is None else order
    res = autotune_result(signal, family=family, order=order, progress=progress, **options)
    return state_from_result(res, base)


def front_view(res) -> dict[str, np.ndarray]:
    """The delay/accuracy front of a tuning result (``res.front``, computed on first access)
    as columns, one row per point of the front (ascending delay) and, when the tuned design
    is not on it, one more row for that design: ``delay_s``, ``delay_samples``, ``rmse``
    (estimated from the signal, units of y / s^n), ``window`` (taps), ``family``, ``N``,
    ``theta_mode``, ``source`` and ``chosen`` (True for the tuned design's row).

    Parameters
    ----------
    res : AutotuneResult or AutotuneComparison

    Returns
    -------
    dict of str to numpy.ndarray

    Examples
    --------
    >>> from orthodiff.designer import autotune_result, example_signal, front_view
    >>> r = autotune_result(example_signal(), family="hermite")
    >>> v = front_view(r)
    >>> len(v["delay_s"]) == len(v["rmse"]) > 1, int(v["chosen"].sum())
    (True, 1)
    """
    fr = res.front
    pts = list(fr.points)
    chosen = getattr(fr, "chosen", None)
    flags = [p is chosen for p in pts]
    if chosen is not None and not any(flags):
        pts.append(chosen)
        flags.append(True)

    def col(name, dtype=float):
        return np.array([getattr(p, name) for p in pts], dtype=dtype)

    return {
        "delay_s": col("delay"),
        "delay_samples": col("delay_samples"),
        "rmse": col("rmse"),
        "window": np.array([-1 if p.window is None else p.window for p in pts], dtype=int),
        "family": col("family", object).astype(str),
        "N": col("N", int),
        "theta_mode": col("theta_mode", object).astype(str),
        "source": col("source", object).astype(str),
        "chosen": np.array(flags, dtype=bool),
    }


# ----------------------------------------------------------------------------- exports


def export_json(design: Design) -> str:
    """The filter's JSON (``filter.to_json()``); :func:`orthodiff.from_json` rebuilds it
    exactly.

    Parameters
    ----------
    design : Design

    Returns
    -------
    str

    Examples
    --------
    >>> import orthodiff as od
    >>> from orthodiff.designer import DesignState, build, export_json
    >>> d = build(DesignState())
    >>> od.from_json(export_json(d)).to_json() == d.filter.to_json()
    True
    """
    return design.filter.to_json()


def export_c(design: Design, name: str = "orthodiff_filter") -> dict[str, str]:
    """C99 sources of the filter (``filter.to_c(name)``): ``{"name.h": ..., "name.c": ...}``.

    Parameters
    ----------
    design : Design
    name : str
        The C identifier prefix.

    Returns
    -------
    dict of str to str

    Raises
    ------
    DesignError
        With ``field=None`` if ``name`` is not a valid C identifier.

    Examples
    --------
    >>> from orthodiff.designer import DesignState, build, export_c
    >>> sorted(export_c(build(DesignState()), "diff"))
    ['diff.c', 'diff.h']
    """
    try:
        return design.filter.to_c(name)
    except (ValueError, TypeError) as exc:
        raise DesignError(str(exc), None) from None


def export_python(state: DesignState) -> str:
    """A Python snippet that rebuilds the design of ``state`` with the same library calls as
    :func:`build` (``f`` is the filter, ``d`` the continuous design).

    Parameters
    ----------
    state : DesignState

    Returns
    -------
    str

    Examples
    --------
    >>> from orthodiff.designer import DesignState, export_python
    >>> print(export_python(DesignState()))
    import orthodiff as od
    <BLANKLINE>
    d = od.design(
        "jacobi",
        cutoff=2010.6192982974676,
        ts=0.0002,
        order=1,
        alpha=3.0,
        beta=3.0,
        N=1,
        theta="min-delay",
    )
    f = d.discretize(0.0002, order=1, method="midpoint", normalize="poly")
    """
    dk, meth, rk = _recipe(state)
    dk = dict(dk)
    fam = dk.pop("family")
    dargs = "".join(f"    {_lit(v)},\n" for v in [fam]) + "".join(
        f"    {k}={_lit(v)},\n" for k, v in dk.items())
    rargs = ", ".join([_lit(state.ts)] + [f"{k}={_lit(v)}" for k, v in rk.items()])
    return f"import orthodiff as od\n\nd = od.design(\n{dargs})\nf = d.{meth}({rargs})"


def _lit(v) -> str:
    """A Python literal of a state value (str, int, float or None), double-quoted strings."""
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    return repr(v)
