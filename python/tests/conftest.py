"""Shared by the package's tests: the repository's root, the command line's binary (built
by `cargo test --release` before scripts/test runs these) and a run of the tiny heap."""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TINY = ROOT / "tests" / "data" / "tiny-heap.toml"


def repose_bin() -> Path:
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    path = target / "release" / "repose"
    if not path.exists():
        pytest.fail(f"{path} not found: build it with `cargo build --release` (scripts/test does)")
    return path


def cli(*args: str) -> subprocess.CompletedProcess:
    """`repose ARGS...` from the repository's root, its output as text."""
    return subprocess.run([str(repose_bin()), *args], cwd=ROOT, capture_output=True, text=True)


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory):
    """The tiny heap run once from Python (its pictures off), shared by the tests that read it."""
    import repose

    out = tmp_path_factory.mktemp("tiny") / "run"
    scene = repose.Scene.load(TINY).set("render.video", [])
    return repose.run(scene, out=out, progress=False)
