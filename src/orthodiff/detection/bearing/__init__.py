"""Model-based fault detection for rolling-element bearings (thesis 4.2).

Model (4.5): ``m_b x'' + d x' + c x = u0 u + f + h`` with a harmonic input ``u`` at the shaft
frequency, slowly varying ``h`` and the fault force ``f`` (impulse trains at the bearing's
characteristic frequencies); the accelerometer measures ``y = x''`` plus noise.  Eliminating
``u`` and ``h`` gives (4.6)/(4.7): in the fault-free case
``y'''' + p3 y''' + p2 y'' + p1 y' + p0 y = 0`` with ``p3 = d/m_b``, ``p2 = c/m_b + w_u^2``,
``p1 = w_u^2 d/m_b``, ``p0 = w_u^2 c/m_b``.

Sampling is given as the period ``ts`` in seconds, like everywhere in orthodiff (the rate
``fs`` in Hz is accepted for one release with a :class:`DeprecationWarning`, and ``.fs``
still reads it).  One module per job:

==================  =========================================================================
:mod:`.geometry`    :class:`BearingGeometry`, the CWRU bearings, :data:`FAULT_TYPES`,
                    :func:`severity_for_diameter`
:mod:`.records`     :class:`VibrationRecord` (what the simulator and the readers return)
:mod:`.simulator`   :class:`BearingSimulator`: synthetic vibrations for tests and examples
:mod:`.model`       :func:`fit_bearing_model` (least squares for ``p0..p3`` over the outputs
                    of Jacobi differentiators of orders 0..4, 4.2.2; formerly ``identify``),
                    :class:`BearingModel` (residual (4.8a), moving average (4.9) normalised
                    by ``kappa``, angle-based (4.8b), threshold, 4.2.3), its stream, and
                    :class:`MultiAxisModel` (the sum over several axes, the Torino rig)
:mod:`.scenario`    :func:`run_to_failure`: the PRONOSTIA-like scenario of Fig. 4.19
:mod:`.envelope`    :func:`envelope_spectrum`: the classical baseline
:mod:`.units`       the ``ts``/``fs`` conversion of the deprecation period
:mod:`.validity`    :func:`check_record`: dead, constant, stuck, clipped or non-finite
                    records, which :meth:`BearingModel.monitor` calls ``"invalid"``
                    (:class:`RecordCheck`: the same over a record in pieces)
:mod:`.files`       :func:`monitor_files`: many record files (Parquet, NPY, CSV, CWRU,
                    FEMTO), each read in pieces, one row per record and channel, here or
                    on a Dask cluster
==================  =========================================================================

Examples
--------
>>> from orthodiff.detection.bearing import BearingSimulator, fit_bearing_model
>>> sim = BearingSimulator()
>>> m = fit_bearing_model(sim.simulate(0.25, seed=0).channel(), sim.ts, rpm=sim.rpm)
>>> m = m.calibrate(sim.simulate(1.0, seed=1).channel())
>>> m.monitor(sim.simulate(0.5, fault="outer-race", seed=2).channel()).verdict
'fault'
"""

from .envelope import envelope_spectrum
from .files import (
    CHUNK_ROWS,
    MONITOR_COLUMNS,
    MonitorRow,
    MonitorTable,
    RecordSource,
    monitor_chunks,
    monitor_files,
    monitor_record,
    open_record,
)
from .geometry import (
    FAULT_TYPES,
    INCH,
    SKF_6203_2RS,
    SKF_6205_2RS,
    BearingGeometry,
    severity_for_diameter,
)
from .model import (
    BearingModel,
    BearingResidualStream,
    BearingWarning,
    MonitorResult,
    MultiAxisModel,
    default_differentiator,
    fit_bearing_model,
)
from .model import (
    identify as identify,  # deprecated alias of fit_bearing_model (fs in Hz), not in __all__
)
from .records import VibrationRecord
from .scenario import RunToFailureResult, run_to_failure
from .simulator import NOISE_KINDS, BearingSimulator
from .validity import RecordCheck, check_record

__all__ = [
    "BearingGeometry", "SKF_6205_2RS", "SKF_6203_2RS", "FAULT_TYPES", "VibrationRecord",
    "BearingSimulator", "BearingModel", "MultiAxisModel", "MonitorResult", "fit_bearing_model",
    "run_to_failure", "RunToFailureResult", "severity_for_diameter", "BearingWarning",
    "envelope_spectrum", "BearingResidualStream", "default_differentiator", "NOISE_KINDS",
    "INCH", "check_record", "RecordCheck", "CHUNK_ROWS", "MONITOR_COLUMNS", "MonitorRow",
    "MonitorTable", "RecordSource", "monitor_chunks", "monitor_files", "monitor_record",
    "open_record",
]
