"""repose from Python: the DEM simulator of granular heaps and its angle of repose.

The physics, the rendering and the measurement are the Rust crate's (the extension module
``repose._repose``); this package gives them Python's shape::

    import repose
    scene = repose.Scene.load("scenes/paper-fast.toml")
    scene.set("materials.particle.sliding_friction", 0.5)
    result = repose.run(scene)
    print(result.angle_deg, result.angle_spread_deg)
    state = result.state()          # numpy arrays: state.positions, state.radii, ...

Errors are exceptions with the command line's message: ``SceneError`` (a scene file or a
``set``), ``BlowUp`` (a numerical blow-up, with the time step to use), ``MeasureError`` (a
picture that cannot be measured), ``ReposeError`` (their base, and the rest). Ctrl-C stops
a run cleanly: its state is kept as ``checkpoint_interrupted.json`` and KeyboardInterrupt is
raised. docs/python.md has the whole of it.
"""

from __future__ import annotations

import json
import math
import os
import sys
import tempfile
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Union

from . import _repose
from ._repose import BlowUp, MeasureError, ReposeError, SceneError
from .commands import Calibration, _path, calibrate, sweep, tradeoff

__version__ = _repose.__version__

__all__ = [
    "Scene",
    "Result",
    "State",
    "Measurement",
    "run",
    "measure",
    "load_state",
    "sweep",
    "calibrate",
    "tradeoff",
    "Calibration",
    "ReposeError",
    "SceneError",
    "BlowUp",
    "MeasureError",
]

PathLike = Union[str, "os.PathLike[str]"]


def _toml_value(value: Any) -> str:
    """A Python value as the TOML text ``--set path=value`` takes."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            # TOML's own spellings, which the scene's range checks then refuse by name.
            return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
        # float(): a numpy float64 is a float whose repr is "np.float64(...)".
        return repr(float(value))
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if hasattr(value, "item"):  # a numpy scalar
        return _toml_value(value.item())
    raise TypeError(f"cannot set a {type(value).__name__} in a scene: a number, bool, str or list")


class Scene:
    """A scene: a TOML file (or text) and the fields set on it, checked at every change."""

    def __init__(self, inner: "_repose.Scene") -> None:
        self._inner = inner

    @staticmethod
    def load(path: PathLike) -> "Scene":
        """Read and check a scene file; ``SceneError`` names the file, field and range."""
        return Scene(_repose.Scene.load(os.fspath(path)))

    @staticmethod
    def from_toml(text: str, name: str = "<string>") -> "Scene":
        """A scene from TOML text; ``name`` is what its errors call it."""
        return Scene(_repose.Scene.from_toml(text, name))

    def set(self, path: str, value: Any) -> "Scene":
        """Set one field as ``--set path=value`` does (``"materials.particle.sliding_friction"``,
        ``"stages.2.duration_s"``); a value ``--set`` would refuse raises ``SceneError`` and
        is not kept. Returns the scene, so calls chain."""
        self._inner.set_raw(path, _toml_value(value))
        return self

    def copy(self) -> "Scene":
        """An independent copy (its sets change apart from this one's)."""
        return Scene(self._inner.__copy__())

    @property
    def sets(self) -> List[str]:
        """The fields set so far, as ``--set`` takes them."""
        return list(self._inner.sets)

    @property
    def path(self) -> Optional[Path]:
        p = self._inner.path
        return None if p is None else Path(p)

    @property
    def name(self) -> str:
        return self._inner.name

    def check(self, threads: Optional[int] = None) -> Dict[str, Any]:
        """``repose check``: the step against the Rayleigh time, the margins against the
        stability envelope, the cost (``wall_s``, ``particle_steps``, ``memory_bytes``) and
        ``refusal`` (why a run would not start, or None); ``lines`` is the printed report."""
        return dict(self._inner.check(threads))

    def to_toml(self) -> str:
        """The scene as it would run, every set applied."""
        return self._inner.to_toml()

    def __repr__(self) -> str:
        return repr(self._inner)


class State:
    """One saved state of a run (a checkpoint) as numpy arrays, one per quantity:
    ``positions``, ``velocities``, ``spins`` ((n, 3) float64; m, m/s, rad/s), ``radii`` (m),
    ``masses`` (kg), ``temperatures`` (K), ``ids``, ``materials`` (uint32), ``fixed`` (bool);
    and ``stage``, ``time_s``, ``steps``, ``removed``, ``non_finite_ids``."""

    positions: Any
    velocities: Any
    spins: Any
    radii: Any
    masses: Any
    temperatures: Any
    ids: Any
    materials: Any
    fixed: Any
    stage: str
    time_s: float
    steps: int
    removed: int
    non_finite_ids: List[int]

    def __init__(self, fields: Dict[str, Any], path: Path) -> None:
        self.__dict__.update(fields)
        self.path = path

    def __len__(self) -> int:
        return len(self.ids)

    def to_dict(self) -> Dict[str, Any]:
        d = dict(self.__dict__)
        d.pop("path", None)
        return d

    def __repr__(self) -> str:
        return f"State({len(self)} particles, stage {self.stage!r}, t = {self.time_s:.4f} s)"


def load_state(path: PathLike) -> State:
    """A checkpoint file (``checkpoint_<stage>.json``) as a :class:`State`."""
    p = Path(path)
    return State(_repose.read_checkpoint(os.fspath(p)).arrays(), p)


class _Record:
    """A JSON object's fields as attributes (``None`` for JSON null), ``to_dict()`` whole."""

    def __init__(self, fields: Dict[str, Any]) -> None:
        self._fields = fields

    def __getattr__(self, name: str) -> Any:
        try:
            return self.__dict__["_fields"][name]
        except KeyError:
            raise AttributeError(f"{type(self).__name__} has no field {name!r}") from None

    def __dir__(self) -> List[str]:
        return sorted(set(super().__dir__()) | set(self._fields))

    def to_dict(self) -> Dict[str, Any]:
        return json.loads(json.dumps(self._fields))


class Result(_Record):
    """A finished run: every field of its result.json as an attribute (``angle_deg``,
    ``angle_spread_deg``, ``wall_s``, ``stages``, ``drum``, ...), ``out`` (its folder),
    ``state(stage)`` and ``silhouettes()``."""

    def __init__(self, fields: Dict[str, Any], out: Path, last: Any = None) -> None:
        super().__init__(fields)
        self.__dict__["out"] = out
        # The last stage's state as the run left it (a `_repose.Checkpoint`), so that
        # state() needs no file read back.
        self.__dict__["_last"] = last

    def state(self, stage: Optional[str] = None) -> State:
        """The state at the end of ``stage`` (default: the last stage that kept one)."""
        last = self.__dict__["_last"]
        if last is not None and stage in (None, last.stage):
            return State(last.arrays(), self.out / f"checkpoint_{last.stage}.json")
        if stage is None:
            kept = [s["name"] for s in self._fields.get("stages", []) if s.get("kind") != "release"]
            kept = [n for n in kept if (self.out / f"checkpoint_{n}.json").exists()]
            if not kept:
                raise ReposeError(f"{self.out}: the run kept no checkpoint (output.checkpoints = false?)")
            stage = kept[-1]
        path = self.out / f"checkpoint_{stage}.json"
        if not path.exists():
            names = sorted(p.name for p in self.out.glob("checkpoint_*.json"))
            raise ReposeError(f"{path}: no such checkpoint; the run kept {', '.join(names) or 'none'}")
        return load_state(path)

    def silhouettes(self) -> Dict[str, Any]:
        """The binary silhouettes the angle was measured on, by file name, each an
        (height, width) uint8 array (255 inside the heap)."""
        return {p.name: _repose.read_grey_png(os.fspath(p)) for p in sorted(self.out.glob("silhouette_az*.png"))}

    def __repr__(self) -> str:
        a = self._fields.get("angle_deg")
        angle = "not measured" if a is None else f"{a:.2f} deg"
        return f"Result({self._fields.get('scene_name')!r}, angle {angle}, {self.out})"


class Measurement(_Record):
    """A picture measured: every field ``repose measure`` prints (``angle_deg``,
    ``angle_profile_deg``, ``status``, ``checks``, ...) as an attribute, and ``warnings``."""

    def __init__(self, fields: Dict[str, Any], warnings: List[str]) -> None:
        super().__init__(fields)
        self.__dict__["warnings"] = warnings

    def __repr__(self) -> str:
        return f"Measurement(angle {self._fields.get('angle_deg')}, {self._fields.get('status')})"


def _in_notebook() -> bool:
    return "ipykernel" in sys.modules


def _progress_callback(scene_name: str) -> Optional[Callable[[Dict[str, Any]], None]]:
    """A tqdm bar fed by the run's progress, in a notebook with tqdm installed; else None."""
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None
    bar = None

    def update(p: Dict[str, Any]) -> None:
        nonlocal bar
        if bar is None:
            bar = tqdm(total=p["stages"], desc=scene_name, unit="stage")
        bar.n = p["stage_index"]
        bar.set_postfix_str(
            f"{p['stage']}: t = {p['time_s']:.4f} s, {p['steps_per_s']:.0f} steps/s", refresh=True
        )

    return update


def run(
    scene: Union[Scene, PathLike],
    backend: str = "cpu",
    threads: Optional[int] = None,
    out: Optional[PathLike] = None,
    progress: bool = True,
    on_progress: Optional[Callable[[Dict[str, Any]], None]] = None,
    no_cost_limit: bool = False,
) -> Result:
    """Run a scene as ``repose run`` does and return its :class:`Result`.

    ``backend``: "cpu" (the f64 reference), "gpu" or "auto". ``threads``: the CPU solver's
    threads (default: one a core). ``out``: the run's folder (default:
    renders/<scene file stem>/). ``progress``: a bar (tqdm in a notebook, the crate's own on a
    terminal), off with False. ``on_progress``: called a few times a second with a dict
    (stage, stage_index, stages, time_s, steps, particles, kinetic_energy_j, steps_per_s).
    The GIL is released while the run steps; Ctrl-C stops it, keeps its state as
    checkpoint_interrupted.json and raises KeyboardInterrupt.
    """
    if not isinstance(scene, Scene):
        scene = Scene.load(scene)
    callback = on_progress
    bar = False
    if progress and callback is None:
        if _in_notebook():
            callback = _progress_callback(scene.name)
        bar = callback is None and sys.stderr.isatty()
    text, folder, last = _repose.run(
        scene._inner,
        backend=backend,
        threads=threads,
        out=_path(out),
        bar=bar,
        on_progress=callback,
        no_cost_limit=no_cost_limit,
    )
    return Result(json.loads(text), Path(folder), last)


def measure(
    image: Any,
    base_mm: float,
    pixel_mm: Optional[float] = None,
    *,
    invert: bool = False,
    threshold: Optional[int] = None,
    base_row: Optional[int] = None,
    centre_col: Optional[float] = None,
    roi: Optional[List[int]] = None,
    heap_point: Optional[List[int]] = None,
    overlay: Optional[PathLike] = None,
) -> Measurement:
    """Measure a picture of a heap as ``repose measure`` does: a path to an image file, or a
    uint8 array, (height, width) grey or (height, width, 3 or 4) RGB(A) as imaging libraries
    load a photo, or a bool mask (the heap True), measured as that image in a file would be. ``base_mm`` is
    the base's diameter; ``pixel_mm`` the pixel (default: from the base). The options are
    ``repose measure``'s flags. A refused picture raises ``MeasureError`` with the reason;
    the soft checks' warnings are in ``.warnings``."""
    opts = dict(
        base_mm=float(base_mm),
        pixel_mm=None if pixel_mm is None else float(pixel_mm),
        invert=invert,
        threshold=threshold,
        base_row=base_row,
        centre_col=None if centre_col is None else float(centre_col),
        roi=None if roi is None else list(roi),
        heap_point=None if heap_point is None else list(heap_point),
        overlay_path=_path(overlay),
    )
    if isinstance(image, (str, os.PathLike)):
        text, warnings = _repose.measure(os.fspath(image), **opts)
        return Measurement(json.loads(text), list(warnings))
    import numpy as np

    a = np.asarray(image)
    if a.dtype == np.bool_:
        a = a.astype(np.uint8) * 255  # a mask: the heap True
    if a.dtype != np.uint8:
        raise MeasureError(
            f"an image array must be uint8 (or a bool mask), (height, width) or (height, width, "
            f"3 or 4), not {a.shape} {a.dtype}"
        )
    with tempfile.TemporaryDirectory(prefix="repose-") as d:
        path = os.path.join(d, "array.png")
        _repose.write_png_array(path, a)
        text, warnings = _repose.measure(path, **opts)
    return Measurement(json.loads(text), list(warnings))
