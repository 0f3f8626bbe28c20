//! `repose.Scene`: a scene file's text and its `--set` overrides, resolved by the crate's
//! `scene::load_str` whenever it is used, so a `set` fails as `--set` does (the file, the
//! field, the allowed range) at the call that made it, and is then not kept.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::PyDict;

use repose::scene::{self, SceneError, SimParams};

use crate::errors;

#[pyclass(module = "repose._repose", name = "Scene", from_py_object)]
#[derive(Clone)]
pub struct Scene {
    text: String,
    /// The name its errors give the file: the path, or `<string>`.
    file: String,
    path: Option<PathBuf>,
    sets: Vec<String>,
}

impl Scene {
    /// The scene and its parameters, every override applied and every range checked.
    pub fn resolve(&self) -> Result<(scene::Scene, SimParams), SceneError> {
        scene::load_str(&self.text, &self.file, &self.sets)
    }

    /// The file it came from (None: from text).
    pub fn file_path(&self) -> Option<&PathBuf> {
        self.path.as_ref()
    }
}

#[pymethods]
impl Scene {
    /// Read a scene file (TOML) and check it.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Scene> {
        // `scene::load` reads and checks it, with its errors for a file it cannot read.
        scene::load(&path, &[]).map_err(errors::scene)?;
        let text = scene::read_bounded(&path, scene::MAX_SCENE_BYTES)
            .map_err(|e| errors::ReposeError::new_err(format!("{}: {e}", path.display())))?;
        Ok(Scene {
            text,
            file: path.display().to_string(),
            path: Some(path),
            sets: Vec::new(),
        })
    }

    /// A scene from its TOML text; `name` is what its errors call it.
    #[staticmethod]
    #[pyo3(signature = (text, name = "<string>"))]
    fn from_toml(text: String, name: &str) -> PyResult<Scene> {
        let s = Scene {
            text,
            file: name.to_string(),
            path: None,
            sets: Vec::new(),
        };
        s.resolve().map_err(errors::scene)?;
        Ok(s)
    }

    /// Override one field as `--set path=value` does, `value` as TOML text; refused (and
    /// not kept) where `--set` would refuse it.
    fn set_raw(&mut self, path: &str, value: &str) -> PyResult<()> {
        self.sets.push(format!("{path}={value}"));
        if let Err(e) = self.resolve() {
            self.sets.pop();
            return Err(errors::scene(e));
        }
        Ok(())
    }

    /// The overrides so far, as `--set` takes them.
    #[getter]
    fn sets(&self) -> Vec<String> {
        self.sets.clone()
    }

    #[getter]
    fn path(&self) -> Option<PathBuf> {
        self.path.clone()
    }

    /// The scene's name (`name`, else the file's stem).
    #[getter]
    fn name(&self) -> PyResult<String> {
        Ok(self.resolve().map_err(errors::scene)?.1.name)
    }

    /// The scene as it would run, overrides applied, as TOML (what a run writes as
    /// scene.toml).
    fn to_toml(&self) -> PyResult<String> {
        let (sc, _) = self.resolve().map_err(errors::scene)?;
        toml_text(&sc)
    }

    /// `repose check`: the step against the Rayleigh time, the margins against the stability
    /// envelope, the cost estimate on `threads` threads (default: all), and the refusal a
    /// run would meet.
    #[pyo3(signature = (threads = None))]
    fn check<'py>(&self, py: Python<'py>, threads: Option<usize>) -> PyResult<Bound<'py, PyDict>> {
        let (_, p) = self.resolve().map_err(errors::scene)?;
        let threads = threads.unwrap_or_else(rayon::current_num_threads).max(1);
        let c = repose::run::check(&p, threads);
        let d = PyDict::new(py);
        d.set_item("lines", c.lines)?;
        d.set_item("refusal", c.refusal)?;
        d.set_item("cost_refusal", c.cost.refusal())?;
        d.set_item("particles", c.cost.particles)?;
        d.set_item("steps", c.cost.steps)?;
        d.set_item("particle_steps", c.cost.particle_steps)?;
        d.set_item("memory_bytes", c.cost.memory_bytes)?;
        d.set_item("wall_s", c.cost.wall_s)?;
        d.set_item("threads", c.cost.threads)?;
        d.set_item("dt_s", p.dt_s)?;
        d.set_item("rayleigh_time_s", p.rayleigh_time_s)?;
        d.set_item("dt_over_rayleigh", p.dt_over_rayleigh())?;
        Ok(d)
    }

    fn __copy__(&self) -> Scene {
        self.clone()
    }

    fn __repr__(&self) -> String {
        let sets: Vec<String> = self.sets.iter().map(|s| format!("{s:?}")).collect();
        format!("Scene({:?}, sets=[{}])", self.file, sets.join(", "))
    }
}

fn toml_text(sc: &scene::Scene) -> PyResult<String> {
    toml::to_string_pretty(sc).map_err(|e| errors::ReposeError::new_err(format!("{e}")))
}
