"""Parameter estimation with differentiators (thesis chapter 5).

Linear regression equations ``Y(t) = Phi(t) theta`` built by filtering measured signals with
orthogonal differentiators (modulating functions, :func:`model_regression`), regressor
extensions (``extend_*``), and estimators: gradient descent (5.2), standard DREM
(5.6)-(5.7), the first modification with ``|det Phi|^p`` (5.12)-(5.13), gDREM with pivoted
QR (5.14)-(5.15), the algebraic approach (5.20) and offline least squares.  Continuous laws
are discretized by backward Euler (5.3).  ``Estimator.run`` returns an
:class:`EstimatorResult` (trajectory, final estimate, :class:`ExcitationReport`);
:func:`identify` does everything from sampled signals to a table of estimates.  The worked
cases of the chapter are in :mod:`orthodiff.estimation.cases`.

>>> import numpy as np
>>> from orthodiff import estimation as est
>>> t = np.arange(0, 5, 1e-2)
>>> phi = np.stack([np.sin(t), np.ones_like(t)], axis=1)
>>> Y, Phi = est.extend_delay(phi @ [2.0, -1.0], phi, delays=[30])
>>> np.round(est.GDREM(20.0, p=1).run(Y, Phi, 1e-2).final, 6).tolist()
[2.0, -1.0]
"""

from ._linalg import adjugate
from .estimators import (
    DREM,
    GDREM,
    NAN_POLICIES,
    AlgebraicLS,
    Estimator,
    EstimatorResult,
    ExcitationReport,
    Gradient,
    IdentifiabilityError,
    ModifiedDREM,
    NotAdaptedWarning,
    as_regression,
    check_identifiable,
    excitation,
    least_squares,
)
from .extensions import extend_delay, extend_filters, extend_kreisselmeier, extend_lti
from .regression import (
    ESTIMATORS,
    Identification,
    Regression,
    Term,
    identify,
    model_regression,
    parse_model,
)

__all__ = [
    "AlgebraicLS",
    "DREM",
    "ESTIMATORS",
    "Estimator",
    "EstimatorResult",
    "ExcitationReport",
    "GDREM",
    "Gradient",
    "IdentifiabilityError",
    "Identification",
    "ModifiedDREM",
    "NAN_POLICIES",
    "NotAdaptedWarning",
    "Regression",
    "Term",
    "adjugate",
    "as_regression",
    "check_identifiable",
    "excitation",
    "extend_delay",
    "extend_filters",
    "extend_kreisselmeier",
    "extend_lti",
    "identify",
    "least_squares",
    "model_regression",
    "parse_model",
]
