"""The commands that run many heaps: ``sweep``, ``calibrate`` and ``tradeoff``. Each is the
command line's own (its options, checks, resume and messages), given the keyword arguments
as its flags, and returns what its folder holds as records that ``pandas.DataFrame`` takes
directly. Ctrl-C stops every run under way with its state kept; none is recorded as failed,
so the same call resumes."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

from . import _repose

PathLike = Union[str, "os.PathLike[str]"]


def _flags(**options: Any) -> List[str]:
    """Keyword arguments as flags: ``jobs=2`` as ``--jobs 2``, ``retry_failed=True`` as
    ``--retry-failed``, a list as its flag once a value, None and False left out."""
    out: List[str] = []
    for key, value in options.items():
        flag = "--" + key.replace("_", "-")
        if value is None or value is False:
            continue
        if value is True:
            out.append(flag)
        elif isinstance(value, (list, tuple)):
            for v in value:
                out += [flag, str(v)]
        else:
            out += [flag, str(value)]
    return out


def _scene_args(scene: Any) -> List[str]:
    """A scene for a command: its file and its sets (``--set``)."""
    from . import Scene

    if isinstance(scene, Scene):
        if scene.path is None:
            raise _repose.ReposeError(
                "this command reads its scene from a file (it resumes from the folder by the "
                "scene's path): save the scene's to_toml() to a file and load that"
            )
        return [os.fspath(scene.path)] + [a for s in scene.sets for a in ("--set", s)]
    return [os.fspath(scene)]


def _path(p: Optional[PathLike]) -> Optional[str]:
    return None if p is None else os.fspath(p)


def _quiet(progress: bool) -> List[str]:
    return [] if progress else ["--quiet"]


def _run(args: List[str], progress: bool, what: str) -> Path:
    """The command, with a tqdm count of its finished runs in a notebook (the command line's
    own bars draw only on a terminal)."""
    tick = _notebook_counter(what) if progress else None
    try:
        folder = Path(_repose.command(args + _quiet(progress), tick))
        if tick is not None:
            tick(str(folder), force=True)
        return folder
    finally:
        if tick is not None:
            tick.close()


class _Counter:
    """Counts a command's finished runs (result.json or failed.txt under its folder) into a
    tqdm bar, once a second."""

    def __init__(self, bar: Any) -> None:
        self.bar, self.last = bar, 0.0

    def __call__(self, folder: str, force: bool = False) -> None:
        import time

        now = time.monotonic()
        if now - self.last < 1.0 and not force:
            return
        self.last = now
        root = Path(folder)
        done = sum(1 for _ in root.glob("**/runs/*/result.json"))
        done += sum(1 for _ in root.glob("**/runs/*/failed.txt"))
        self.bar.n = done
        self.bar.refresh()

    def close(self) -> None:
        self.bar.close()


def _notebook_counter(what: str) -> Optional[_Counter]:
    from . import _in_notebook

    if not _in_notebook():
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None
    return _Counter(tqdm(desc=what, unit="run"))


def _read(path: Path) -> Any:
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def flat(record: Dict[str, Any], prefix: str = "") -> Dict[str, Any]:
    """A record's nested objects as dotted columns (``equal_area.mean``); lists stay."""
    out: Dict[str, Any] = {}
    for k, v in record.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flat(v, name + "."))
        else:
            out[name] = v
    return out


def sweep(
    sweep_file: PathLike,
    out: Optional[PathLike] = None,
    jobs: Optional[int] = None,
    threads_per_job: int = 1,
    backend: str = "cpu",
    batch: int = 1,
    retry_failed: bool = False,
    shard: Optional[str] = None,
    no_cost_limit: bool = False,
    progress: bool = True,
) -> List[Dict[str, Any]]:
    """``repose sweep``: every run of a sweep file (resumed where a run is done), then a row
    per run (its swept values, seed, status, error and every result.json field), as the
    folder's results.json holds them."""
    args = ["sweep", os.fspath(sweep_file)] + _flags(
        out=_path(out),
        jobs=jobs,
        threads_per_job=threads_per_job,
        backend=backend,
        batch=batch,
        retry_failed=retry_failed,
        shard=shard,
        no_cost_limit=no_cost_limit,
    )
    folder = _run(args, progress, "sweep")
    return [flat(r) for r in _read(folder / "results.json")]


def _range(r: Union[str, Tuple[float, float], Sequence[float]]) -> str:
    if isinstance(r, str):
        return r
    lo, hi = r
    return f"{lo!r}..{hi!r}"


class Calibration:
    """A finished calibration: ``answer`` (each varied field's value, its uncertainty and
    interval, or why none), ``probes`` (a record per run: probe, values, seed, angles),
    ``folder`` and ``to_dict()`` (its calibration.json whole)."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self._whole = _read(folder / "calibration.json")

    @property
    def answer(self) -> Any:
        return self._whole.get("answer")

    @property
    def probes(self) -> List[Dict[str, Any]]:
        import csv

        with open(self.folder / "probes.csv", newline="", encoding="utf-8") as f:
            return [{k: _number(v) for k, v in row.items()} for row in csv.DictReader(f)]

    def to_dict(self) -> Dict[str, Any]:
        return json.loads(json.dumps(self._whole))

    def __repr__(self) -> str:
        return f"Calibration({self.folder})"


def _number(text: str) -> Any:
    try:
        return int(text)
    except ValueError:
        try:
            return float(text)
        except ValueError:
            return text


def calibrate(
    scene: Any = None,
    *,
    vary: Union[str, Sequence[str]],
    range: Union[str, Tuple[float, float], Sequence[Any]],
    target_angle: Union[None, float, Sequence[float]] = None,
    tests: Optional[Sequence[PathLike]] = None,
    photo: Optional[PathLike] = None,
    base_mm: Optional[float] = None,
    target_sd: Union[None, float, Sequence[float]] = None,
    seeds: int = 3,
    max_runs: int = 60,
    predict: Optional[Sequence[PathLike]] = None,
    out: Optional[PathLike] = None,
    jobs: Optional[int] = None,
    backend: str = "cpu",
    progress: bool = True,
    **flags: Any,
) -> Calibration:
    """``repose calibrate``: the varied fields' values that give the target angles, with
    their uncertainty. ``vary`` one field or a list; ``range`` "lo..hi", (lo, hi), or one such
    per field; ``target_angle`` one angle or one per test (``tests``: scenes, for a
    calibration on several); ``photo`` and ``base_mm`` a measured picture as the target;
    ``predict`` scenes run at the answer. Other ``repose calibrate`` flags by name
    (``estimate="profile"``, ``emit=["liggghts"]``)."""
    fields = [vary] if isinstance(vary, str) else list(vary)
    # One field: one range; several: a list of one each (the command checks the count).
    ranges = [range] if len(fields) == 1 else list(range)
    as_list = lambda v: None if v is None else ([v] if isinstance(v, (int, float)) else list(v))
    args = ["calibrate"] + (_scene_args(scene) if scene is not None else [])
    args += _flags(
        test=None if tests is None else [_path(t) for t in tests],
        target_angle=as_list(target_angle),
        photo=_path(photo),
        base_mm=base_mm,
        target_sd=as_list(target_sd),
        vary=fields,
        range=[_range(r) for r in ranges],
        seeds=seeds,
        max_runs=max_runs,
        predict=None if predict is None else [_path(p) for p in predict],
        out=_path(out),
        jobs=jobs,
        backend=backend,
        **flags,
    )
    return Calibration(_run(args, progress, "calibrate"))


def tradeoff(
    scene: Any,
    knobs: Union[str, Sequence[str]] = ("dt", "modulus", "skin"),
    seeds: int = 5,
    out: Optional[PathLike] = None,
    jobs: Optional[int] = None,
    backend: str = "cpu",
    batch: int = 1,
    shard: Optional[str] = None,
    progress: bool = True,
) -> List[Dict[str, Any]]:
    """``repose tradeoff``: the reference and each knob's variants over ``seeds`` seeds, then
    a record per variant (knob, value, wall time, speed-up, each estimate's mean, sd, error and
    standard error as ``equal_area.error`` ..., the verdict), as its results.json holds them."""
    knob_list = knobs if isinstance(knobs, str) else ",".join(knobs)
    args = ["tradeoff"] + _scene_args(scene) + _flags(
        seeds=seeds,
        knobs=knob_list,
        out=_path(out),
        jobs=jobs,
        backend=backend,
        batch=batch,
        shard=shard,
    )
    folder = _run(args, progress, "tradeoff")
    return [flat(r) for r in _read(folder / "results.json")]
