"""`repose.sweep`, `repose.calibrate` and `repose.tradeoff`: the command line's commands,
their folders read back as records a DataFrame takes."""

import json

import pandas as pd
import pytest

import repose
from conftest import ROOT, TINY, cli

SWEEP = ROOT / "tests" / "data" / "tiny-sweep.toml"


def test_a_sweep_is_a_dataframe_of_its_runs(tmp_path):
    rows = repose.sweep(SWEEP, out=tmp_path / "s", jobs=2, progress=False)
    df = pd.DataFrame(rows)
    assert len(df) == 4 and set(df["status"]) == {"done"}
    assert sorted(set(df["materials.particle.sliding_friction"])) == [0.2, 0.5]
    assert df["angle_deg"].notna().all()
    # The same runs as the command line's results.json, and a second call resumes them.
    theirs = json.loads((tmp_path / "s" / "results.json").read_text())
    assert [r["angle_deg"] for r in theirs] == list(df["angle_deg"])
    again = repose.sweep(SWEEP, out=tmp_path / "s", progress=False)
    assert [r["wall_s"] for r in again] == list(df["wall_s"])


def test_a_bad_option_is_the_command_lines_message(tmp_path):
    with pytest.raises(repose.ReposeError, match="--batch must be at least 1"):
        repose.sweep(SWEEP, out=tmp_path / "s", batch=0, progress=False)
    with pytest.raises(repose.ReposeError, match="--seeds"):
        repose.tradeoff(TINY, seeds=1, out=tmp_path / "t", progress=False)


def test_a_calibration_answers_with_its_uncertainty(tmp_path):
    c = repose.calibrate(
        TINY,
        target_angle=43.0,
        vary="materials.particle.sliding_friction",
        range=(0.1, 0.9),
        seeds=2,
        max_runs=24,
        out=tmp_path / "c",
        jobs=2,
        progress=False,
    )
    assert c.to_dict() == json.loads((tmp_path / "c" / "calibration.json").read_text())
    df = pd.DataFrame(c.probes)
    assert len(df) >= 4 and "seed" in df.columns
    a = c.answer
    (v,), ((lo, hi),) = a["value"], a["interval_95"]
    assert a["converged"] and 0.1 < lo < v < hi < 0.9, a
    # A target the range does not reach: no answer, with the probes that say so.
    with pytest.raises(repose.ReposeError, match="no answer: .* the target 30 is not between"):
        repose.calibrate(TINY, target_angle=30.0, vary="materials.particle.sliding_friction",
                         range="0.1..0.9", seeds=2, out=tmp_path / "c30", jobs=2, progress=False)


def test_a_tradeoff_is_a_record_per_variant(tmp_path):
    scene = repose.Scene.load(TINY).set("simulation.dt_rayleigh", 0.5)
    rows = repose.tradeoff(scene, knobs=["dt"], seeds=2, out=tmp_path / "t", jobs=2, progress=False)
    df = pd.DataFrame(rows)
    assert list(df["knob"]) == ["reference", "dt", "dt"]
    assert list(df["value"].round(3)) == [0.5, 0.7, 0.9]
    assert {"equal_area.error", "profile.error", "verdict"} <= set(df.columns)
    assert df.loc[0, "verdict"] == "accurate"


def test_ctrl_c_stops_a_sweep_and_records_no_run_as_failed(tmp_path):
    import os
    import signal
    import threading
    import time

    slow = tmp_path / "slow.toml"
    slow.write_text(f"""name = "slow"
scene = "{TINY}"
set = ["render.stills=[]", "render.video=[]", "stages.2.max_time_s=50", "stages.2.min_time_s=40"]
seeds = [1, 2, 3]

[[parameters]]
path = "materials.particle.sliding_friction"
values = [0.3]
""")
    out = tmp_path / "s"
    threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
    start = time.perf_counter()
    with pytest.raises(KeyboardInterrupt, match="interrupted in stage"):
        repose.sweep(slow, out=out, jobs=2, progress=False)
    assert time.perf_counter() - start < 15.0
    runs = sorted((out / "runs").iterdir())
    # The two runs under way stopped with their state; the third never started; none failed.
    stopped = [r for r in runs if (r / "checkpoint_interrupted.json").exists()]
    assert len(stopped) == 2, [list(r.iterdir()) for r in runs]
    assert not any((r / "failed.txt").exists() for r in runs)
    assert not any((r / "result.json").exists() for r in runs)


def test_a_sweep_in_a_notebook_counts_its_runs_in_a_tqdm_bar(tmp_path, monkeypatch, capsys):
    import sys
    import types

    monkeypatch.setitem(sys.modules, "ipykernel", types.ModuleType("ipykernel"))
    repose.sweep(SWEEP, out=tmp_path / "s", jobs=2)
    err = capsys.readouterr().err
    assert "sweep: " in err and "4run" in err.replace(" ", ""), err
