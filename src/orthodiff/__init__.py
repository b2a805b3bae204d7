"""orthodiff: numerical differentiation with orthogonal-polynomial differentiators.

>>> import orthodiff as od
>>> d = od.Jacobi.from_cutoff(2010.6, alpha=3, beta=3, N=1, ts=2e-4)
>>> f = d.discretize(2e-4, order=1)
"""

from . import examples, metrics
from ._validation import OrthodiffWarning, TruncationWarning, WindowRoundingWarning
from .api import FAMILIES, design, differentiate
from .discrete.fir import FIRFilter
from .families import Differentiator, Hermite, Jacobi, Laguerre

Legendre = Jacobi.legendre
Gegenbauer = Jacobi.gegenbauer
Chebyshev = Jacobi.chebyshev

__version__ = "0.1.0"

__all__ = [
    "FAMILIES",
    "examples",
    "metrics",
    "Chebyshev",
    "Differentiator",
    "FIRFilter",
    "Gegenbauer",
    "Hermite",
    "Jacobi",
    "Laguerre",
    "Legendre",
    "OrthodiffWarning",
    "TruncationWarning",
    "WindowRoundingWarning",
    "design",
    "differentiate",
]
