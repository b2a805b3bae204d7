"""Collision detection on the levitated plate (thesis 4.1) with both designs.

Run: python examples/detection_collision.py
"""

import warnings

from orthodiff.detection import CollisionDetector, PlateSimulator

warnings.simplefilter("ignore")  # quantisation notes of the integer realisation

sim = PlateSimulator()
free = sim.simulate(10.0, seed=0)  # collision-free data for the thresholds
rec = sim.simulate(0.8, height=0.03, seed=1)  # a ball falling from 3 cm
print(f"true collision time {1e3 * rec.t_collision:.2f} ms")
for design in ("jacobi", "laguerre-notch"):
    det = CollisionDetector.design_named(design).calibrate(free.y, free.F, k=5)
    res = det.detect(rec.y, rec.F)
    print(f"{design:15} H_min {100 * det.hmin_formula():.3f} cm, detected {res.detected}, "
          f"t_d - t_c {1e3 * (res.t_detection - rec.t_collision):.2f} ms, "
          f"t_c estimate {1e3 * res.t_collision_estimate:.2f} ms, "
          f"{det.cost().operations} operations per sample")
