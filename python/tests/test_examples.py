"""The examples under examples/python/ run as a user runs them, on scenes small enough for
the suite (each takes its scene as an argument), and print what they say they print."""

import subprocess
import sys

import pytest

from conftest import ROOT, TINY

EXAMPLES = ROOT / "examples" / "python"


def example(name, *args):
    o = subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args)], cwd=ROOT,
                       capture_output=True, text=True, timeout=600)
    assert o.returncode == 0, o.stdout + o.stderr
    return o.stdout


def test_heap_angle(tmp_path):
    out = example("heap_angle.py", TINY, tmp_path / "h")
    assert "angle of repose" in out and "particles" in out


def test_friction_sweep(tmp_path):
    out = example("friction_sweep.py", ROOT / "tests" / "data" / "tiny-sweep.toml", tmp_path / "s")
    rows = [l.split() for l in out.splitlines() if l[:3] in ("0.2", "0.5")]
    assert [r[0] for r in rows] == ["0.2", "0.5"] and all(r[3] == "2" for r in rows), out
    png = tmp_path / "s" / "angle_vs_friction.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_measure_photo():
    out = example("measure_photo.py")
    assert out.startswith("measured: equal-area 3")


def test_calibration(tmp_path):
    out = example("calibration.py", TINY, 43.0, tmp_path / "c")
    assert "materials.particle.sliding_friction = 0.1" in out and "converged: True" in out
