"""A calibration: the sliding friction that gives a measured angle, with its uncertainty.

    python examples/python/calibration.py [SCENE TARGET_DEG] [OUT]

SCENE defaults to scenes/paper-fast.toml and TARGET_DEG to 38 (a lab's heap); the answer is
the friction, its standard uncertainty and 95% interval, and the probes as a DataFrame.
"""

import sys

import pandas as pd

import repose

scene = sys.argv[1] if len(sys.argv) > 2 else "scenes/paper-fast.toml"
target = float(sys.argv[2]) if len(sys.argv) > 2 else 38.0
out = sys.argv[3] if len(sys.argv) > 3 else None

field = "materials.particle.sliding_friction"
c = repose.calibrate(scene, target_angle=target, vary=field, range=(0.1, 0.9), seeds=2, out=out)
a = c.answer
(value,), (u,), ((lo, hi),) = a["value"], a["standard_uncertainty"], a["interval_95"]
print(f"{field} = {value:.4f} +- {u:.4f} (95%: {lo:.4f} to {hi:.4f}), converged: {a['converged']}")
probes = pd.DataFrame(c.probes)
print(probes.groupby("probe").agg(value=(field, "first"), mean=("angle_deg", "mean")).to_string())
