"""Serialisation of designs and filters (JSON) and code generation (C99).

Every object has a JSON-ready dict with a ``"type"`` key; :func:`from_json` (and
:func:`from_dict`) rebuild the object from it, dispatching on the type:

===============  ==========================================================
``"jacobi"``     :class:`orthodiff.Jacobi`
``"laguerre"``   :class:`orthodiff.Laguerre`
``"hermite"``    :class:`orthodiff.Hermite`
``"fir"``        :class:`orthodiff.discrete.fir.FIRFilter`
``"iir"``        ``orthodiff.discrete.iir.IIRFilter``
``"svf"``        ``orthodiff.discrete.svf.StateVariableFilter``
``"recursive"``  ``orthodiff.discrete.recursive.RecursiveJacobi``
===============  ==========================================================

Floats are written by :mod:`json` with ``repr`` (the shortest string that reads back to the
same float64), so a round trip is exact: the taps are equal bit for bit.

Examples
--------
>>> import numpy as np, orthodiff as od
>>> from orthodiff.export import from_json
>>> f = od.Jacobi(alpha=2, beta=2, N=1, T=1e-2).discretize(1e-3, order=1)
>>> g = from_json(f.to_json())
>>> bool(np.array_equal(g.taps, f.taps)), g.differentiator == f.differentiator
(True, True)
"""

from __future__ import annotations

import importlib
import json
import math
import re
import warnings
from typing import TYPE_CHECKING, Any

import numpy as np

from ._validation import OrthodiffWarning

if TYPE_CHECKING:  # pragma: no cover
    from .discrete.fir import FIRFilter
    from .families.base import Differentiator

__all__ = [
    "FORMAT_VERSION",
    "ExportMismatchWarning",
    "design_from_dict",
    "design_to_dict",
    "filter_to_dict",
    "fir_from_dict",
    "fir_to_c",
    "from_dict",
    "from_json",
    "to_json",
]

#: Version of the dict layout written by this module (stored as ``"format_version"``).
FORMAT_VERSION = 1

FAMILY_TYPES = ("jacobi", "laguerre", "hermite")

# type -> (module, class); the class must provide ``from_dict``
_FILTER_TYPES = {
    "fir": ("orthodiff.discrete.fir", "FIRFilter"),
    "iir": ("orthodiff.discrete.iir", "IIRFilter"),
    "svf": ("orthodiff.discrete.svf", "StateVariableFilter"),
    "recursive": ("orthodiff.discrete.recursive", "RecursiveJacobi"),
    "notch": ("orthodiff.detection.notch", "NotchFilter"),
}


class ExportMismatchWarning(OrthodiffWarning):
    """A loaded design realises different values (theta, delay, cutoff) from those stored with
    it, e.g. because it was written by a version of orthodiff with another definition."""


# ---------------------------------------------------------------------- helpers


def _family_class(kind: str):
    from .families import Hermite, Jacobi, Laguerre

    return {"jacobi": Jacobi, "laguerre": Laguerre, "hermite": Hermite}[kind]


def _jsonable(v: Any) -> Any:
    """Python scalars for numpy scalars (json refuses np.float64 in some versions)."""
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v)
    return v


def _require(d: dict, key: str, what: str):
    if key not in d:
        raise ValueError(f"{what} dict has no {key!r} entry (keys: {sorted(d)})")
    return d[key]


def _check_type(d, expected: str | tuple[str, ...]) -> str:
    if not isinstance(d, dict):
        msg = f"expected a dict with a 'type' key, got {type(d).__name__}"
        raise ValueError(msg)  # noqa: TRY004 - the house rule: bad input is a ValueError
    kind = d.get("type")
    exp = (expected,) if isinstance(expected, str) else expected
    if kind not in exp:
        raise ValueError(f"type={kind!r} must be one of {exp}")
    version = d.get("format_version", FORMAT_VERSION)
    if not isinstance(version, int) or version > FORMAT_VERSION:
        raise ValueError(
            f"format_version={version!r} is newer than this orthodiff understands "
            f"({FORMAT_VERSION}); upgrade orthodiff"
        )
    return kind


# ---------------------------------------------------------------------- designs


def design_to_dict(d: Differentiator) -> dict:
    """JSON-ready description of a continuous design.

    ``params`` holds the constructor arguments (``theta`` as requested: a mode string such as
    ``"min-delay"``, or a float); ``realised`` holds, for information and as a consistency check
    on loading, the realised ``theta``, ``theta_mode``, ``delay`` (s) and ``cutoff`` (rad/s,
    ``None`` if undefined).

    >>> import orthodiff as od
    >>> from orthodiff.export import design_to_dict
    >>> design_to_dict(od.Laguerre(alpha=3, N=1, T=6e-4))["params"]
    {'alpha': 3.0, 'N': 1, 'T': 0.0006, 'theta': 'min-delay'}
    """
    kind = getattr(d, "family", None)
    if kind not in FAMILY_TYPES:
        raise ValueError(f"d={d!r} is not a Jacobi, Laguerre or Hermite design")
    try:
        cutoff = float(d.cutoff)
    except ValueError:
        cutoff = None
    return {
        "type": kind,
        "format_version": FORMAT_VERSION,
        "params": {k: _jsonable(v) for k, v in d.params().items()},
        "realised": {
            "theta": float(d.theta),
            "theta_mode": d.theta_mode,
            "delay": float(d.delay),
            "cutoff": cutoff,
        },
    }


def design_from_dict(d: dict, *, check: bool = True) -> Differentiator:
    """Rebuild a continuous design from :func:`design_to_dict` output.

    With ``check`` (default) the realised theta, delay and cutoff are compared with the stored
    ones (relative tolerance 1e-9) and an :class:`ExportMismatchWarning` is issued if they
    differ.
    """
    kind = _check_type(d, FAMILY_TYPES)
    params = _require(d, "params", kind)
    if not isinstance(params, dict):
        msg = f"params={params!r} must be a dict of constructor arguments"
        raise ValueError(msg)  # noqa: TRY004
    cls = _family_class(kind)
    try:
        obj = cls(**params)
    except TypeError as exc:  # unknown or missing keyword
        raise ValueError(f"params={params!r} do not fit {cls.__name__}: {exc}") from None
    info = d.get("realised")
    if check and isinstance(info, dict):
        _check_realised(obj, info)
    return obj


def _check_realised(obj, info: dict) -> None:
    for key in ("theta", "delay", "cutoff"):
        stored = info.get(key)
        if stored is None:
            continue
        try:
            now = float(getattr(obj, key))
        except ValueError:
            now = math.nan
        if not math.isclose(now, float(stored), rel_tol=1e-9, abs_tol=1e-300):
            warnings.warn(
                f"the loaded {type(obj).__name__} realises {key}={now!r}, the stored value is "
                f"{stored!r}; the file was probably written by another version of orthodiff",
                ExportMismatchWarning,
                stacklevel=3,
            )


# ---------------------------------------------------------------------- FIR


def filter_to_dict(fir: FIRFilter) -> dict:
    """JSON-ready description of an FIR filter (``type="fir"``), parent design included.

    >>> import orthodiff as od
    >>> from orthodiff.export import filter_to_dict
    >>> f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
    >>> sorted(filter_to_dict(f))[:4]
    ['delay', 'differentiator', 'format_version', 'method']
    """
    taps = getattr(fir, "taps", None)
    if taps is None:
        raise ValueError(f"fir={fir!r} is not an FIR filter (no taps)")
    parent = fir.differentiator
    return {
        "type": "fir",
        "format_version": FORMAT_VERSION,
        "taps": [float(v) for v in np.asarray(taps, dtype=np.float64)],
        "ts": float(fir.ts),
        "order": int(fir.order),
        "delay": float(fir.delay),
        "method": fir.method,
        "normalize": fir.normalize,
        "differentiator": None if parent is None else design_to_dict(parent),
    }


def fir_from_dict(d: dict) -> FIRFilter:
    """Rebuild an :class:`~orthodiff.discrete.fir.FIRFilter` from :func:`filter_to_dict`."""
    from .discrete.fir import FIRFilter

    _check_type(d, "fir")
    taps = _require(d, "taps", "fir")
    if not isinstance(taps, (list, tuple)) or not all(
        isinstance(v, (int, float)) and not isinstance(v, bool) for v in taps
    ):
        raise ValueError("taps must be a list of numbers")
    parent = d.get("differentiator")
    return FIRFilter(
        taps=np.array(taps, dtype=np.float64),
        ts=_require(d, "ts", "fir"),
        order=_require(d, "order", "fir"),
        delay=_require(d, "delay", "fir"),
        method=d.get("method", "custom"),
        normalize=d.get("normalize"),
        differentiator=None if parent is None else design_from_dict(parent),
    )


# ---------------------------------------------------------------------- dispatch


def from_dict(d: dict):
    """Rebuild any design or filter from its dict, dispatching on ``d["type"]``.

    Filter modules are imported lazily; an unknown type, or a type whose module is not part of
    this installation, raises ``ValueError``.
    """
    if not isinstance(d, dict):
        msg = f"expected a dict with a 'type' key, got {type(d).__name__}"
        raise ValueError(msg)  # noqa: TRY004 - the house rule: bad input is a ValueError
    kind = d.get("type")
    if kind in FAMILY_TYPES:
        return design_from_dict(d)
    if kind == "fir":
        return fir_from_dict(d)
    if kind not in _FILTER_TYPES:
        known = FAMILY_TYPES + tuple(_FILTER_TYPES)
        raise ValueError(f"type={kind!r} is unknown; it must be one of {known}")
    modname, clsname = _FILTER_TYPES[kind]
    try:
        mod = importlib.import_module(modname)
    except ModuleNotFoundError as exc:
        if exc.name is not None and not modname.startswith(exc.name):
            raise  # a dependency of the module is missing: show the real cause
        raise ValueError(
            f"type={kind!r} needs {modname}, which is not available in this installation"
        ) from None
    cls = getattr(mod, clsname, None)
    if cls is None or not hasattr(cls, "from_dict"):
        raise ValueError(f"type={kind!r} needs {modname}.{clsname}.from_dict, which is missing")
    return cls.from_dict(d)


def from_json(s: str | bytes):
    """Rebuild a design or filter from a JSON string written by ``to_json()``.

    >>> import orthodiff as od
    >>> from orthodiff.export import from_json
    >>> d = od.Jacobi(alpha=3, beta=3, N=1, T=3.6e-3)
    >>> from_json(d.to_json()) == d
    True
    """
    try:
        d = json.loads(s)
    except (TypeError, json.JSONDecodeError) as exc:
        raise ValueError(f"not valid JSON: {exc}") from None
    return from_dict(d)


def to_json(obj, **kwargs) -> str:
    """``json.dumps(obj.to_dict(), allow_nan=False, **kwargs)`` (e.g. ``indent=2``)."""
    to_dict = getattr(obj, "to_dict", None)
    if to_dict is None:
        raise ValueError(f"obj={obj!r} has no to_dict()")
    return json.dumps(to_dict(), allow_nan=False, **kwargs)


# ---------------------------------------------------------------------- C export

_C_KEYWORDS = frozenset(
    [
        "auto", "break", "case", "char", "const", "continue", "default", "do", "double",
        "else", "enum", "extern", "float", "for", "goto", "if", "inline", "int", "long",
        "register", "restrict", "return", "short", "signed", "sizeof", "static", "struct",
        "switch", "typedef", "union", "unsigned", "void", "volatile", "while", "_Bool",
        "_Complex", "_Imaginary",
    ]
)
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def check_c_name(name) -> str:
    """Return ``name`` if it is a valid C identifier (not a keyword), else raise ValueError."""
    if not isinstance(name, str) or not _IDENT.match(name):
        raise ValueError(
            f"name={name!r} must be a C identifier (a letter or '_' followed by letters, digits "
            "or '_')"
        )
    if name in _C_KEYWORDS:
        raise ValueError(f"name={name!r} is a C keyword")
    if name.startswith("__") or (name.startswith("_") and name[1:2].isupper()):
        raise ValueError(f"name={name!r} is reserved in C (leading '__' or '_' + capital)")
    return name


def _comment(text: str) -> str:
    return text.replace("*/", "* /")


def fir_to_c(fir: FIRFilter, name: str) -> dict[str, str]:
    """C99 source of a streaming FIR filter: ``{"name.h": ..., "name.c": ...}``.

    The header declares ``name_state`` (a doubled ring buffer of the last ``NAME_TAPS``
    samples, ``2 * NAME_TAPS`` doubles, and two counters), ``void name_init(name_state *s)``
    and ``double name_step(name_state *s, double x)``.  The taps are a ``static const double``
    array printed with ``%.17g`` (they read back to the same float64).

    Semantics match :meth:`FIRStream.step` with ``nan_policy="propagate"``: the first
    ``NAME_TAPS - 1`` outputs after ``name_init`` are ``NAN`` (warm-up, as in
    :meth:`FIRFilter.apply`); a non-finite input is stored as 0 and makes exactly the outputs
    whose window contains it ``NAN``.  Each step costs ``NAME_TAPS`` multiplications and
    additions.  Link with ``-lm`` on platforms where ``isfinite`` needs it.

    >>> import orthodiff as od
    >>> f = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)
    >>> src = f.to_c("djac")
    >>> sorted(src), "double djac_step(djac_state *s, double x);" in src["djac.h"]
    (['djac.c', 'djac.h'], True)
    """
    name = check_c_name(name)
    taps = np.asarray(getattr(fir, "taps", None), dtype=np.float64)
    if taps.ndim != 1 or taps.size == 0:
        raise ValueError(f"fir={fir!r} is not an FIR filter with taps")
    L = int(taps.size)
    M = name.upper()
    guard = f"{M}_H"
    desc = repr(fir.differentiator) if fir.differentiator is not None else "custom taps"
    info = _comment(
        f"FIR differentiator of order {fir.order}: {L} taps, ts = {fir.ts!r} s,\n"
        f" * delay = {fir.delay!r} s ({fir.delay / fir.ts:.17g} samples), "
        f"method = {fir.method}, normalize = {fir.normalize}.\n"
        f" * Design: {desc}"
    )
    h = f"""/* {name}.h - generated by orthodiff.
 * {info}
 *
 * y_hat[k] = sum_{{i=0}}^{{{M}_TAPS-1}} taps[i] * x[k-i] estimates the order-{fir.order}
 * derivative at t_k - {M}_DELAY.
 * name_step returns NAN (math.h) during the warm-up: the first {M}_TAPS - 1 outputs after
 * {name}_init, exactly like orthodiff's FIRFilter.apply.  A non-finite input is stored as 0
 * and the {M}_TAPS outputs whose window contains it are NAN.
 * Per step: {M}_TAPS multiplications and additions; state: 2*{M}_TAPS doubles + 2 counters.
 */
#ifndef {guard}
#define {guard}

#ifdef __cplusplus
extern "C" {{
#endif

#define {M}_TAPS {L}u
#define {M}_TS {fir.ts:.17g}
#define {M}_DELAY {fir.delay:.17g}
#define {M}_ORDER {fir.order}

typedef struct {{
    double buf[2u * {M}_TAPS]; /* ring buffer, each sample stored twice */
    unsigned int pos;         /* slot of the newest sample, 0 .. {M}_TAPS-1 */
    unsigned int nan_left;    /* outputs still to be returned as NAN */
}} {name}_state;

void {name}_init({name}_state *s);
double {name}_step({name}_state *s, double x);

#ifdef __cplusplus
}}
#endif

#endif /* {guard} */
"""
    rows = []
    per_line = 3
    for i in range(0, L, per_line):
        rows.append("    " + ", ".join(f"{v:.17g}" for v in taps[i : i + per_line]))
    coeff = ",\n".join(rows)
    c = f"""/* {name}.c - generated by orthodiff; see {name}.h. C99. */
#include <math.h>
#include "{name}.h"

/* taps[i] multiplies the sample of age i (taps[0]: the newest) */
static const double {name}_taps[{M}_TAPS] = {{
{coeff}
}};

void {name}_init({name}_state *s)
{{
    unsigned int i;
    for (i = 0u; i < 2u * {M}_TAPS; ++i) {{
        s->buf[i] = 0.0;
    }}
    s->pos = {M}_TAPS - 1u;
    s->nan_left = {M}_TAPS - 1u;
}}

double {name}_step({name}_state *s, double x)
{{
    unsigned int i;
    const double *w;
    double acc = 0.0;
    if (!isfinite(x)) {{
        x = 0.0;
        s->nan_left = {M}_TAPS;
    }}
    s->pos = (s->pos + 1u == {M}_TAPS) ? 0u : s->pos + 1u;
    s->buf[s->pos] = x;
    s->buf[s->pos + {M}_TAPS] = x;
    if (s->nan_left > 0u) {{
        s->nan_left -= 1u;
        return NAN;
    }}
    w = s->buf + s->pos + {M}_TAPS; /* w[0] newest, w[-i] age i */
    for (i = 0u; i < {M}_TAPS; ++i) {{
        acc += {name}_taps[i] * w[-(long)i];
    }}
    return acc;
}}
"""
    return {f"{name}.h": h, f"{name}.c": c}
