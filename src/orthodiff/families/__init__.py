"""The three classical families of orthogonal differentiators."""

from .base import Differentiator
from .hermite import Hermite
from .jacobi import Jacobi
from .laguerre import Laguerre

__all__ = ["Differentiator", "Hermite", "Jacobi", "Laguerre"]
