"""Bearing fault detection (thesis 4.2) on the synthetic vibration generator.

Identify p0..p3 on 0.25 s of fault-free acceleration, set the threshold (4 std) on more
fault-free data, then monitor records with each fault type.  With CWRU data instead:
``from orthodiff.detection.readers import read_cwru; rec = read_cwru("97.mat")``.

Run: python examples/detection_bearing.py
"""

from orthodiff.detection import FAULT_TYPES, BearingSimulator, fit_bearing_model, run_to_failure

sim = BearingSimulator()  # 6205-2RS JEM SKF, 1797 rpm, 12 kHz
model = fit_bearing_model(sim.simulate(0.25, seed=0).channel(), sim.ts, rpm=sim.rpm)
model = model.calibrate(sim.simulate(6.0, seed=1).channel(), k=4)
print(model.threshold)
for fault in (None,) + FAULT_TYPES:
    res = model.monitor(sim.simulate(2.0, fault=fault, seed=5).channel())
    ratio = res.maximum / res.threshold
    print(f"{fault or 'healthy':11} -> {res.verdict:8} max/threshold {ratio:.3f}")

rtf = run_to_failure(n_snapshots=120, onset=600.0, growth=0.01, initial_severity=4e-6, seed=1)
print(f"run to failure: fault onset {rtf.onset:.0f} s, residual alarm at "
      f"{rtf.first_residual_alarm} s, RMS alarm at {rtf.first_rms_alarm} s")
