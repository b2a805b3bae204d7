"""Deprecated: the tuner moved to :mod:`orthodiff.tuning` (and ``orthodiff tune`` to
:mod:`orthodiff.cli.tune`).

This module re-exports the public names for one release; importing it emits a
DeprecationWarning.  ``od.autotune``, ``od.AutotuneResult``, ``od.kappa_p``, ... are served from
:mod:`orthodiff.tuning` and never import this module.

Examples
--------
>>> import warnings
>>> with warnings.catch_warnings():
...     warnings.simplefilter("ignore", DeprecationWarning)
...     from orthodiff.autotuning import autotune
>>> import orthodiff.tuning
>>> autotune is orthodiff.tuning.autotune
True
"""

from __future__ import annotations

import warnings

from .tuning import (
    KAPPA_RISK_FACTORS,
    AutotuneComparison,
    AutotuneResult,
    AutotuneWarning,
    Constraints,
    Realization,
    SearchOptions,
    TerminalProgress,
    autotune,
    derivative_risk,
    kappa_p,
    suggest_kappa,
)

__all__ = [
    "AutotuneResult",
    "AutotuneComparison",
    "AutotuneWarning",
    "Constraints",
    "Realization",
    "SearchOptions",
    "TerminalProgress",
    "autotune",
    "kappa_p",
    "suggest_kappa",
    "derivative_risk",
    "KAPPA_RISK_FACTORS",
]

warnings.warn("orthodiff.autotuning is deprecated: import from orthodiff.tuning (autotune, "
              "kappa_p, ...) or orthodiff.cli.tune (the 'orthodiff tune' command)",
              DeprecationWarning, stacklevel=2)
