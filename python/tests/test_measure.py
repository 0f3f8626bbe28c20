"""`repose.measure` as `repose measure`: a run's silhouette by path and as an array, a cone
drawn with numpy at a known angle, and a refused picture."""

import json
import math

import numpy as np
import pytest

import repose
from conftest import cli


def cone(angle_deg, width=400, height=300, base_px=300):
    """A light isosceles triangle on black, its flanks at `angle_deg`, base on row 250."""
    img = np.zeros((height, width), np.uint8)
    base_row, half = 250, base_px / 2
    cx = width / 2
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
    # The same picture as an array: the same angle.
    a = repose._repose.read_grey_png(str(path))
    assert repose.measure(a, base_mm=base_mm).angle_deg == m.angle_deg


def test_a_drawn_cone_reads_its_angle():
    m = repose.measure(cone(35.0), base_mm=30.0)
    assert abs(m.angle_deg - 35.0) < 0.5, m.to_dict()


def test_a_picture_without_a_heap_is_refused_with_the_reason(tmp_path):
    with pytest.raises(repose.MeasureError, match="not a heap to measure|no heap"):
        repose.measure(np.zeros((100, 100), np.uint8), base_mm=30.0)
    with pytest.raises(repose.MeasureError, match="--base-mm"):
        repose.measure(cone(35.0), base_mm=-1.0)
    with pytest.raises(repose.MeasureError, match="uint8"):
        repose.measure(np.zeros((10, 10, 3)), base_mm=30.0)
