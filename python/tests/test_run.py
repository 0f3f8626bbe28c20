"""`repose.run` against the command line: the same bits, the state's arrays against the
checkpoint's JSON, the GIL released while it steps, Ctrl-C stopping it cleanly, progress."""

import json
import os
import signal
import threading
import time

import numpy as np
import pytest

import repose
from conftest import ROOT, TINY, cli


def test_the_angle_is_the_command_lines_to_the_bit(tiny_run, tmp_path):
    out = tmp_path / "cli"
    o = cli("run", str(TINY), "--set", "render.video=[]", "--out", str(out), "--quiet")
    assert o.returncode == 0, o.stderr
    theirs = json.loads((out / "result.json").read_text())
    assert tiny_run.angle_deg == theirs["angle_deg"]
    assert tiny_run.steps == theirs["steps"]
    assert tiny_run.to_dict()["stages"] == theirs["stages"]
    # Every result.json field is an attribute.
    for k, v in theirs.items():
        if k not in ("wall_s", "particle_steps_per_s", "threads", "renders", "scene"):
            assert getattr(tiny_run, k) == v, k


def test_threads_change_no_bit(tiny_run, tmp_path):
    scene = repose.Scene.load(TINY).set("render.video", [])
    one = repose.run(scene, threads=1, out=tmp_path / "one", progress=False)
    assert one.angle_deg == tiny_run.angle_deg
    assert one.state().positions.tobytes() == tiny_run.state().positions.tobytes()


def test_the_state_is_the_checkpoint_as_arrays(tiny_run):
    s = tiny_run.state()
    last = [st["name"] for st in tiny_run.stages if st["kind"] != "release"][-1]
    assert s.stage == last
    raw = json.loads((tiny_run.out / f"checkpoint_{last}.json").read_text())
    ps = raw["particles"]
    assert len(s) == len(ps) == tiny_run.particles_final
    assert s.positions.shape == (len(ps), 3) and s.positions.dtype == np.float64
    assert np.array_equal(s.positions, np.array([p["pos"] for p in ps]))
    assert np.array_equal(s.velocities, np.array([p["vel"] for p in ps]))
    assert np.array_equal(s.spins, np.array([p["omega"] for p in ps]))
    assert np.array_equal(s.radii, np.array([p["radius"] for p in ps]))
    assert np.array_equal(s.temperatures, np.array([p["temp"] for p in ps]))
    assert s.ids.dtype == np.uint32 and list(s.ids) == [p["id"] for p in ps]
    assert s.time_s == raw["time_s"] and s.steps == raw["steps"]
    # The run's held last state (state() reads no file) is the file's, array for array.
    f = repose.load_state(tiny_run.out / f"checkpoint_{last}.json")
    for k in ("positions", "velocities", "spins", "radii", "masses", "ids", "materials"):
        assert getattr(f, k).tobytes() == getattr(s, k).tobytes(), k
    # Every other stage's state too, and a stage that kept none is named.
    fill = tiny_run.state("fill")
    assert fill.stage == "fill" and len(fill) == tiny_run.particles_initial
    with pytest.raises(repose.ReposeError, match="no such checkpoint"):
        tiny_run.state("nope")


def test_silhouettes_are_the_measured_pictures(tiny_run):
    sil = tiny_run.silhouettes()
    assert len(sil) == len(tiny_run.azimuths) >= 2
    for name, a in sil.items():
        assert a.dtype == np.uint8 and a.ndim == 2, name
        assert set(np.unique(a)) <= {0, 255} and (a == 255).any(), name


def slow_scene():
    """The tiny heap, its run-off lengthened so that the run lasts many seconds."""
    s = repose.Scene.load(TINY).set("render.video", []).set("render.stills", [])
    return s.set("stages.2.max_time_s", 50.0).set("stages.2.min_time_s", 40.0)


def test_another_python_thread_runs_while_it_steps(tmp_path):
    count = [0]
    done = threading.Event()

    def spin():
        while not done.is_set():
            count[0] += 1
            time.sleep(0.002)

    t = threading.Thread(target=spin)
    t.start()
    seen = []
    start = time.perf_counter()
    # Stopped after 1.5 s by the signal a user's Ctrl-C sends.
    timer = threading.Timer(1.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        # One solver thread: a core is left for the counting thread on a 2-core machine.
        repose.run(slow_scene(), threads=1, out=tmp_path / "r", progress=False,
                   on_progress=seen.append)
    wall = time.perf_counter() - start
    done.set()
    t.join()
    # Sleeping 2 ms a turn, the thread turns some 400 times in 1.5 s when the GIL is free;
    # held through the run, it would turn only in the tenth-of-a-second watches.
    assert count[0] >= 0.3 * wall / 0.002, (count[0], wall)
    assert seen and all(p["stage"] in ("fill", "run_off") for p in seen)
    times = [p["time_s"] for p in seen]
    assert times == sorted(times)


def test_ctrl_c_keeps_the_state_and_writes_no_result(tmp_path):
    out = tmp_path / "r"
    timer = threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    start = time.perf_counter()
    with pytest.raises(KeyboardInterrupt) as e:
        repose.run(slow_scene(), out=out, progress=False)
    # Stopped within a chunk of steps of the signal, not at the end of the 50 s stage.
    assert time.perf_counter() - start < 10.0
    assert "checkpoint_interrupted.json" in str(e.value)
    assert not (out / "result.json").exists()
    s = repose.load_state(out / "checkpoint_interrupted.json")
    assert s.stage == "interrupted" and len(s) > 0 and s.time_s > 0


def test_a_scene_from_text_runs_into_its_own_folder(tmp_path):
    text = TINY.read_text()
    s = repose.Scene.from_toml(text, name="inline.toml").set("render.video", [])
    r = repose.run(s, out=tmp_path / "t", progress=False)
    assert r.angle_deg is not None and r.out == tmp_path / "t"
    assert "[simulation]" in s.to_toml() and s.sets == ["render.video=[]"]


def test_the_gpu_backend_is_the_command_lines_to_the_bit(tmp_path):
    """The GPU solver (lavapipe where no GPU is) from Python: its angle and steps are
    `repose run --backend gpu`'s; without an adapter it fails with the install hint, as the
    command line does, never skipped."""
    scene = repose.Scene.load(TINY).set("render.video", []).set("render.stills", [])
    ours = repose.run(scene, backend="gpu", out=tmp_path / "py", progress=False)
    o = cli("run", str(TINY), "--backend", "gpu", "--set", "render.video=[]",
            "--set", "render.stills=[]", "--out", str(tmp_path / "cli"), "--quiet")
    assert o.returncode == 0, o.stderr
    theirs = json.loads((tmp_path / "cli" / "result.json").read_text())
    assert ours.backend == theirs["backend"] and ours.backend.startswith("gpu")
    assert ours.angle_deg == theirs["angle_deg"] and ours.steps == theirs["steps"]
    assert ours.state().positions.tobytes() == repose.load_state(
        tmp_path / "cli" / f"checkpoint_{ours.state().stage}.json").positions.tobytes()


def test_a_notebook_gets_a_tqdm_bar(tmp_path, monkeypatch, capsys):
    """In a notebook (ipykernel loaded) with tqdm installed, progress=True feeds a tqdm bar
    from the run's progress (outside a real notebook tqdm.auto draws its text bar)."""
    import sys
    import types

    monkeypatch.setitem(sys.modules, "ipykernel", types.ModuleType("ipykernel"))
    # A run-off of at least 1.5 s simulated: seconds of wall time, so that the progress
    # (published four times a second) reaches the bar.
    scene = repose.Scene.load(TINY).set("render.video", []).set("render.stills", [])
    scene.set("stages.2.max_time_s", 2.0).set("stages.2.min_time_s", 1.5)
    repose.run(scene, out=tmp_path / "n", progress=True)
    err = capsys.readouterr().err
    assert "tiny-heap" in err and "stage" in err and "steps/s" in err, err
