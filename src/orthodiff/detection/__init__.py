"""Fault detection with differentiator residuals (thesis chapter 4) and the approximate
inversion of anti-aliasing filters (3.3.2).

Common pieces: :class:`LinearResidual` (batch and streaming residuals from discrete
differentiators), :class:`GaussianThreshold` (thresholds from fault-free data),
:class:`NotchFilter` (4.1.3).  Case studies: :mod:`.collision` (levitated plate, 4.1),
:mod:`.bearing` (rolling-element bearings, 4.2), :mod:`.readers` (CWRU, PRONOSTIA/FEMTO,
Parquet), :mod:`.antialias` (3.3.2).
"""

from .antialias import RC_TABLE_3_7, Reconstruction, invert_filter, rc_case_study
from .bearing import (
    FAULT_TYPES,
    SKF_6203_2RS,
    SKF_6205_2RS,
    BearingGeometry,
    BearingModel,
    BearingSimulator,
    MonitorResult,
    MultiAxisModel,
    RunToFailureResult,
    VibrationRecord,
    envelope_spectrum,
    fit_bearing_model,
    run_to_failure,
    severity_for_diameter,
)
from .bearing import (
    identify as identify,  # deprecated alias of fit_bearing_model (fs in Hz), not in __all__
)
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
    "FAULT_TYPES",
    "RC_TABLE_3_7",
    "SKF_6203_2RS",
    "SKF_6205_2RS",
    "BearingGeometry",
    "BearingModel",
    "BearingSimulator",
    "MonitorResult",
    "MultiAxisModel",
    "Reconstruction",
    "RunToFailureResult",
    "VibrationRecord",
    "envelope_spectrum",
    "fit_bearing_model",
    "invert_filter",
    "rc_case_study",
    "run_to_failure",
    "severity_for_diameter",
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
