"""The three classical families of orthogonal differentiators (thesis section 2.4).

:class:`Jacobi` (finite window, section 2.4.3), :class:`Laguerre` (exponentially decaying,
2.4.2) and :class:`Hermite` (Gaussian, 2.4.1), with their common base
:class:`Differentiator`.  Each family owns its kernel, spectra, delay and cutoff; the
numerics of the Jacobi Fourier transform live in :mod:`orthodiff.families.jacobi_fourier`.

Examples
--------
>>> from orthodiff.families import Jacobi, Laguerre, Hermite
>>> [d.family for d in (Jacobi(alpha=1, beta=1, T=1.0), Laguerre(alpha=1, T=1.0),
...                     Hermite(T=1.0, mu=10.0))]
['jacobi', 'laguerre', 'hermite']
"""

from .base import Differentiator
from .hermite import Hermite
from .jacobi import Jacobi
from .laguerre import Laguerre

__all__ = ["Differentiator", "Hermite", "Jacobi", "Laguerre"]
