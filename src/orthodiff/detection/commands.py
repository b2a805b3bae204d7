"""Deprecated: the functions behind ``orthodiff bearing ...`` and ``orthodiff collision`` moved
to :mod:`orthodiff.cli.detection` (the command line lives in one package).

This module re-exports them for one release; importing it emits a DeprecationWarning.

Examples
--------
>>> import warnings
>>> with warnings.catch_warnings():
...     warnings.simplefilter("ignore", DeprecationWarning)
...     from orthodiff.detection.commands import collision
>>> import orthodiff.cli.detection
>>> collision is orthodiff.cli.detection.collision
True
"""

from __future__ import annotations

import warnings

from ..cli.detection import (
    SIMULATE_CHOICES,
    bearing_fit,
    bearing_monitor,
    collision,
    format_report,
)

__all__ = ["bearing_fit", "bearing_monitor", "collision", "format_report", "SIMULATE_CHOICES"]

warnings.warn("orthodiff.detection.commands is deprecated: import from orthodiff.cli.detection",
              DeprecationWarning, stacklevel=2)
