"""The default heap and its angle of repose, from Python.

    python examples/python/heap_angle.py [SCENE] [OUT]

SCENE defaults to scenes/paper-default.toml (the study's heap, about a minute on two cores;
scenes/paper-fast.toml takes seconds). Prints the angle with its spread over the views, the
heap's particles and where they lie, from the final state's arrays.
"""

import sys

import numpy as np

import repose

scene_path = sys.argv[1] if len(sys.argv) > 1 else "scenes/paper-default.toml"
out = sys.argv[2] if len(sys.argv) > 2 else None

scene = repose.Scene.load(scene_path)
print(f"{scene.name}: {scene.check()['lines'][0]}")
result = repose.run(scene, out=out)
print(f"angle of repose  {result.angle_deg:.2f} +- {result.angle_spread_deg:.2f} deg "
      f"(equal-area, {len(result.azimuths)} views)")
if result.angle_profile_deg is not None:
    print(f"profile angle    {result.angle_profile_deg:.2f} deg")

state = result.state()
height_mm = 1e3 * (state.positions[:, 2] + state.radii).max()
r_mm = 1e3 * np.hypot(state.positions[:, 0], state.positions[:, 1])
print(f"heap             {len(state)} particles, {height_mm:.1f} mm high, "
      f"reaching {r_mm.max():.1f} mm from the axis")
print(f"wall time        {result.wall_s:.1f} s; outputs in {result.out}")
