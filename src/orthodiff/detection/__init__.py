"""Fault detection with differentiator residuals (thesis chapter 4) and the approximate
inversion of anti-aliasing filters (3.3.2).

Common pieces: :class:`LinearResidual` (batch and streaming residuals from discrete
differentiators), :class:`GaussianThreshold` (thresholds from fault-free data),
:class:`NotchFilter` (4.1.3).  Case studies: :mod:`.collision` (levitated plate, 4.1),
:mod:`.bearing` (rolling-element bearings, 4.2), :mod:`.readers` (CWRU, PRONOSTIA/FEMTO,
Parquet), :mod:`.antialias` (3.3.2).
"""

from .collision import (
    CollisionDetector,
    CollisionResult,
    PlateRecord,
    PlateSimulator,
    collision_cost_table,
    height_of_impulse,
    impulse_weight,
)
from .notch import NotchFilter, NotchStream
from .residual import LinearResidual, ResidualStream, ResidualTerm
from .threshold import CDFComparison, GaussianThreshold

__all__ = [
    "CDFComparison",
    "CollisionDetector",
    "CollisionResult",
    "GaussianThreshold",
    "LinearResidual",
    "NotchFilter",
    "NotchStream",
    "PlateRecord",
    "PlateSimulator",
    "ResidualStream",
    "ResidualTerm",
    "collision_cost_table",
    "height_of_impulse",
    "impulse_weight",
]
