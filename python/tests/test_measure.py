"""`repose.measure` as `repose measure`: a run's silhouette by path and as an array, a cone
drawn with numpy at a known angle, and a refused picture."""

import json
import math

import numpy as np
import pytest

import repose
from conftest import cli


def cone(angle_deg, width=400, height=300, base_px=300, cx=None):
    """A light isosceles triangle on black, its flanks at `angle_deg`, base on row 250."""
    img = np.zeros((height, width), np.uint8)
    base_row, half = 250, base_px / 2
    cx = width / 2 if cx is None else cx
    top = math.tan(math.radians(angle_deg)) * half
    for y in range(height):
        h = base_row - y  # height above the base, px
        if 0 <= h <= top:
            w = half * (1 - h / top)
            img[y, int(round(cx - w)) : int(round(cx + w))] = 255
    return img


def test_a_silhouette_by_path_is_the_command_lines(tiny_run, tmp_path):
    path = tiny_run.out / "silhouette.png"
    base_mm = tiny_run.base_diameter_mm
    m = repose.measure(path, base_mm=base_mm, overlay=tmp_path / "o.png")
    o = cli("measure", str(path), "--base-mm", repr(base_mm), "--overlay", str(tmp_path / "c.png"))
    assert o.returncode == 0, o.stderr
    theirs = json.loads(o.stdout)
    assert m.angle_deg == theirs["angle_deg"] and m.status == theirs["status"]
    assert m.to_dict() == theirs
    assert (tmp_path / "o.png").read_bytes() == (tmp_path / "c.png").read_bytes()
    # The same picture as the arrays users hand over: grey, a bool mask, an RGB and an RGBA
    # stack as imaging libraries load a photo, a non-contiguous view (a crop of a larger
    # frame), each measured as that image in a file is: the same angle to the bit.
    a = repose._repose.read_grey_png(str(path))
    big = np.zeros((a.shape[0] + 40, a.shape[1] + 60), np.uint8)
    big[20:-20, 30:-30] = a
    rgba = np.dstack([a, a, a, np.full_like(a, 255)])
    for kind, x in [("grey", a), ("mask", a == 255), ("rgb", np.dstack([a, a, a])),
                    ("rgba", rgba), ("view", big[20:-20, 30:-30])]:
        assert repose.measure(x, base_mm=base_mm).angle_deg == m.angle_deg, kind


def test_drawn_cones_read_their_angles():
    """Cones of 20 to 50 deg, narrow and wide, off centre: none read outside its own stated
    uncertainty, nor 0.5 deg off without a warning (a low cone of few rows is warned of:
    20 deg on 200 px, 37 rows, reads 20.54 with a 1.0 deg bar and the resolution warning)."""
    wrong = []
    for angle in (20.0, 28.0, 35.0, 42.0, 50.0):
        for base_px, cx in ((300, 200.0), (200, 150.0), (360, 195.0)):
            m = repose.measure(cone(angle, base_px=base_px, cx=cx), base_mm=30.0)
            err = abs(m.angle_deg - angle)
            if err > max(m.angle_uncertainty_deg, 0.5) or (err >= 0.5 and not m.warnings):
                wrong.append((angle, base_px, cx, m.angle_deg, m.angle_uncertainty_deg))
    assert not wrong, wrong


def test_a_picture_without_a_heap_is_refused_with_the_reason(tmp_path):
    with pytest.raises(repose.MeasureError, match="not a heap to measure|no heap"):
        repose.measure(np.zeros((100, 100), np.uint8), base_mm=30.0)
    with pytest.raises(repose.MeasureError, match="--base-mm"):
        repose.measure(cone(35.0), base_mm=-1.0)
    with pytest.raises(repose.MeasureError, match="uint8"):
        repose.measure(np.zeros((10, 10, 3)), base_mm=30.0)
    with pytest.raises(repose.MeasureError, match=r"not \[10, 10, 2\]"):
        repose.measure(np.zeros((10, 10, 2), np.uint8), base_mm=30.0)
