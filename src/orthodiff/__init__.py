"""orthodiff: numerical differentiation with orthogonal-polynomial differentiators.

A differentiator estimates the n-th derivative of a noisy signal, delayed by a known
``delay`` (seconds), as the convolution with a kernel built from Jacobi, Laguerre or Hermite
polynomials (the thesis' chapter 2); its cutoff (rad/s) sets the noise suppression.  Design
a continuous differentiator (:class:`Jacobi`, :class:`Laguerre`, :class:`Hermite`, or
:func:`design` by family name), then realise it for samples spaced ``ts`` seconds: an FIR
filter (``d.discretize``), an IIR or state-variable filter (Laguerre ``d.to_iir``,
``d.state_variable_filter``) or a recursive integer filter (Jacobi ``d.to_recursive``).
:func:`differentiate` does it all in one call.

The core (families, ``design``/``differentiate``, ``examples``, ``metrics``) is imported
eagerly; the realisations (FIR included), analysis, applications and plotting load on first
use (``od.FIRFilter``, ``od.IIRFilter``, ``od.spectra``, ``od.tuning``, ``od.estimation``,
``od.detection``, ``od.plotting``, ...).

Examples
--------
>>> import numpy as np, orthodiff as od
>>> d = od.Jacobi.from_cutoff(2010.6, alpha=3, beta=3, N=1, ts=2e-4)
>>> f = d.discretize(2e-4, order=1)
>>> f.window, round(f.delay_samples, 3)
(19, 5.833)

Exact on a ramp once the window is full:

>>> t = np.arange(40) * 2e-4
>>> round(float(f.apply(5.0 * t - 1.0)[-1]), 9)
5.0
"""
from __future__ import annotations

import importlib

from . import examples, metrics
from ._validation import (
    DesignWarning,
    OrthodiffWarning,
    TruncationWarning,
    WindowRoundingWarning,
)
from .api import FAMILIES, design, differentiate
from .families import Differentiator, Hermite, Jacobi, Laguerre

Legendre = Jacobi.legendre
Gegenbauer = Jacobi.gegenbauer
Chebyshev = Jacobi.chebyshev

__version__ = "0.1.0"

_LAZY_MODULES = {
    "spectra", "plotting", "export", "streaming", "estimation", "detection", "adaptive",
    "tuning", "autotuning",  # autotuning: deprecated alias of tuning
    "io", "cli",
}
_LAZY_NAMES = {
    "autotune": ("orthodiff.tuning", "autotune"),
    "AutotuneResult": ("orthodiff.tuning", "AutotuneResult"),
    "AutotuneComparison": ("orthodiff.tuning", "AutotuneComparison"),
    "AutotuneWarning": ("orthodiff.tuning", "AutotuneWarning"),
    "RelaxedConstraintWarning": ("orthodiff.tuning", "RelaxedConstraintWarning"),
    "AdaptiveDifferentiator": ("orthodiff.adaptive", "AdaptiveDifferentiator"),
    "derivative_risk": ("orthodiff.tuning", "derivative_risk"),
    "kappa_p": ("orthodiff.tuning", "kappa_p"),
    "error_norm": ("orthodiff.discrete.analysis", "error_norm"),
    "from_json": ("orthodiff.export", "from_json"),
    "FIRFilter": ("orthodiff.discrete.fir", "FIRFilter"),
    "FIRStream": ("orthodiff.discrete.fir", "FIRStream"),
    "IrregularEstimate": ("orthodiff.discrete.irregular", "IrregularEstimate"),
    "IrregularStream": ("orthodiff.discrete.irregular", "IrregularStream"),
    "GapWarning": ("orthodiff.discrete.irregular", "GapWarning"),
    "IIRFilter": ("orthodiff.discrete.iir", "IIRFilter"),
    "IIRDesignWarning": ("orthodiff.discrete.iir", "IIRDesignWarning"),
    "UnstableIIRWarning": ("orthodiff.discrete.iir", "UnstableIIRWarning"),
    "AliasingWarning": ("orthodiff.discrete.iir", "AliasingWarning"),
    "InexactHoldWarning": ("orthodiff.discrete.iir", "InexactHoldWarning"),
    "StateVariableFilter": ("orthodiff.discrete.svf", "StateVariableFilter"),
    "HighGainDifferentiator": ("orthodiff.discrete.svf", "HighGainDifferentiator"),
    "RecursiveJacobi": ("orthodiff.discrete.recursive", "RecursiveJacobi"),
    "StateOverflowError": ("orthodiff.discrete.recursive", "StateOverflowError"),
    "QuantizationWarning": ("orthodiff.discrete.recursive", "QuantizationWarning"),
    "QuantisationWarning": ("orthodiff.discrete.recursive", "QuantisationWarning"),
}


def __getattr__(name: str):
    if name in _LAZY_MODULES:
        mod = importlib.import_module(f"orthodiff.{name}")
        globals()[name] = mod
        return mod
    if name in _LAZY_NAMES:
        modname, attr = _LAZY_NAMES[name]
        value = getattr(importlib.import_module(modname), attr)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'orthodiff' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | _LAZY_MODULES | set(_LAZY_NAMES))


__all__ = [
    "FAMILIES",
    "Chebyshev",
    "Differentiator",
    "Gegenbauer",
    "Hermite",
    "Jacobi",
    "Laguerre",
    "Legendre",
    "DesignWarning",
    "OrthodiffWarning",
    "TruncationWarning",
    "WindowRoundingWarning",
    "design",
    "differentiate",
    "examples",
    "metrics",
    *sorted(_LAZY_NAMES),
]
