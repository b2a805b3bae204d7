"""Discrete realisations of the continuous differentiators.

The realisation modules load on first use (``orthodiff.discrete.IIRFilter`` etc.).
"""

import importlib

from .base import Cost, DiscreteFilter
from .fir import FIRFilter

_LAZY = {
    "IIRFilter": "iir",
    "StateVariableFilter": "svf",
    "HighGainDifferentiator": "svf",
    "RecursiveJacobi": "recursive",
    "StateOverflowError": "recursive",
    "QuantizationWarning": "recursive",
    "QuantisationWarning": "recursive",
    "error_norm": "analysis",
}


def __getattr__(name):
    if name in _LAZY:
        return getattr(importlib.import_module(f"orthodiff.discrete.{_LAZY[name]}"), name)
    raise AttributeError(f"module 'orthodiff.discrete' has no attribute {name!r}")


__all__ = ["Cost", "DiscreteFilter", "FIRFilter", *sorted(_LAZY)]
