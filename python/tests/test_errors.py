"""Every error an exception with the command line's message, bad input refused where it is
given and never kept."""

import pytest

import repose
from conftest import TINY, cli


def cli_error(*args):
    o = cli(*args)
    assert o.returncode == 1, o.stdout
    line = [l for l in o.stderr.splitlines() if l.startswith("Error: ")][0]
    return line[len("Error: "):]


def test_a_bad_set_is_the_command_lines_scene_error_and_is_not_kept():
    s = repose.Scene.load(TINY)
    with pytest.raises(repose.SceneError) as e:
        s.set("materials.particle.sliding_friction", -1.0)
    theirs = cli_error("check", str(TINY), "--set", "materials.particle.sliding_friction=-1.0")
    assert str(e.value) == theirs
    assert "sliding_friction" in theirs and s.sets == []
    with pytest.raises(repose.SceneError, match="unknown field"):
        s.set("materials.particle.no_such_field", 1)
    with pytest.raises(TypeError):
        s.set("simulation.seed", object())
    # numpy's scalars are numbers too (float64's repr is "np.float64(0.5)").
    import numpy as np

    s.set("materials.particle.sliding_friction", np.float64(0.5)).set("simulation.seed", np.int64(4))
    assert s.sets == ["materials.particle.sliding_friction=0.5", "simulation.seed=4"]


def test_a_missing_file_names_itself():
    with pytest.raises(repose.SceneError) as e:
        repose.Scene.load("no/such/scene.toml")
    assert str(e.value) == cli_error("check", "no/such/scene.toml")


def test_a_blow_up_is_blowup_with_the_fix(tmp_path):
    text = """name = "blowup"
[simulation]
gravity_m_s2 = [0.0, 0.0, 0.0]
dt_rayleigh = 0.9
[materials.particle]
diameter_m = 0.004
[[particles]]
position_m = [-0.003, 0.0, 0.0]
velocity_m_s = [50.0, 0.0, 0.0]
[[particles]]
position_m = [0.003, 0.0, 0.0]
velocity_m_s = [-50.0, 0.0, 0.0]
[[stages]]
kind = "run"
duration_s = 0.001
"""
    with pytest.raises(repose.BlowUp) as e:
        repose.run(repose.Scene.from_toml(text), out=tmp_path / "b", progress=False)
    assert "dt <= 4.000e-6 s" in str(e.value)
    assert (tmp_path / "b" / "checkpoint_failed.json").exists()
    assert not (tmp_path / "b" / "result.json").exists()
    assert issubclass(repose.BlowUp, repose.ReposeError)


def test_a_bad_backend_or_thread_count_is_refused(tmp_path):
    s = repose.Scene.load(TINY)
    with pytest.raises(ValueError, match="backend"):
        repose.run(s, backend="tpu", out=tmp_path / "x", progress=False)
    with pytest.raises(repose.ReposeError, match="at least 1"):
        repose.run(s, threads=0, out=tmp_path / "x", progress=False)
    assert not (tmp_path / "x").exists()


def test_the_cost_refusal_is_the_command_lines(tmp_path):
    s = repose.Scene.load(TINY).set("stages.2.max_time_s", 1e7)
    with pytest.raises(repose.ReposeError) as e:
        repose.run(s, threads=1, out=tmp_path / "x", progress=False)
    theirs = cli_error("run", str(TINY), "--threads", "1", "--set", "stages.2.max_time_s=1e7",
                       "--out", str(tmp_path / "y"), "--quiet")
    assert str(e.value) == theirs and "--no-cost-limit" in theirs
