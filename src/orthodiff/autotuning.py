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
    "add_tune_arguments",  # noqa: F822 - served by __getattr__ from orthodiff.cli.tune
    "cli_tune",  # noqa: F822
    "cmd_tune",  # noqa: F822
]

_CLI = ("add_tune_arguments", "cli_tune", "cmd_tune")

warnings.warn("orthodiff.autotuning is deprecated: import from orthodiff.tuning (autotune, "
              "kappa_p, ...) or orthodiff.cli.tune (the 'orthodiff tune' command)",
              DeprecationWarning, stacklevel=2)


def __getattr__(name: str):
    if name in _CLI:
        from .cli import tune

        return getattr(tune, name)
    raise AttributeError(f"module 'orthodiff.autotuning' has no attribute {name!r}")
