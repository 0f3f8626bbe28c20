"""Measuring a photograph of a heap: a file, or an array.

    python examples/python/measure_photo.py [PHOTO BASE_MM]

With a photo (any image file) and its base's diameter in mm, measures it as
`repose measure PHOTO --base-mm BASE_MM` does and writes the overlay beside it. Without
arguments, makes a photograph-like picture with numpy (a dark heap of 38 deg flanks on a
light, noisy, unevenly lit ground) and measures the array.
"""

import math
import sys

import numpy as np

import repose


def synthetic_photo(angle_deg=38.0, width=640, height=420, base_px=440, seed=1):
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:height, 0:width].astype(float)
    ground = 185 + 20 * (x / width - 0.5) + rng.normal(0, 6, (height, width))
    base_row, cx, half = 360, width / 2, base_px / 2
    top = math.tan(math.radians(angle_deg)) * half
    h = base_row - y  # height above the base, px
    inside = (h >= 0) & (h <= top) & (np.abs(x - cx) <= half * (1 - h / top))
    heap = 70 + 25 * (x - cx) / half + rng.normal(0, 6, (height, width))
    return np.clip(np.where(inside, heap, ground), 0, 255).astype(np.uint8)


if len(sys.argv) > 2:
    photo, base_mm = sys.argv[1], float(sys.argv[2])
    m = repose.measure(photo, base_mm=base_mm, overlay=photo + ".overlay.png")
else:
    m = repose.measure(synthetic_photo(), base_mm=100.0)
    assert abs(m.angle_deg - 38.0) < 1.0, m.angle_deg  # the drawn flanks' angle
print(f"{m.status}: equal-area {m.angle_deg:.2f} deg, profile {m.angle_profile_deg:.2f} deg")
for check in m.checks:
    print(f"  {check['name']}: {check['value']:.3f} ({check['verdict']})")
for w in m.warnings:
    print(f"warning: {w}")
