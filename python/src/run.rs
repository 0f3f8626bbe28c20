//! `repose.run`: one run of a scene, as `repose run` does it, on a thread of its own
//! ([`crate::watch`]: the GIL released meanwhile); Ctrl-C asks the run to stop through
//! `run::Control` (it ends after its current chunk of steps with its state in
//! checkpoint_interrupted.json and raises KeyboardInterrupt), and its progress goes to the
//! caller's function.

use std::path::PathBuf;
use std::sync::Arc;

use pyo3::prelude::*;
use pyo3::types::PyDict;

use repose::run::{self as runs, Backend, Control, Progress, RunOptions};

use crate::arrays::PyCheckpoint;
use crate::errors;
use crate::scene::Scene;
use crate::watch::{watch, Watched};

fn backend(name: &str) -> PyResult<Backend> {
    match name {
        "cpu" => Ok(Backend::Cpu),
        "gpu" => Ok(Backend::Gpu),
        "auto" => Ok(Backend::Auto),
        other => Err(pyo3::exceptions::PyValueError::new_err(format!(
            "backend={other:?}: one of \"cpu\", \"gpu\", \"auto\""
        ))),
    }
}

/// Run `scene` into `out` (default: renders/<the file's stem>/, as `repose run`); the result
/// as result.json's text, the folder and the last stage's state (held, not read back). `bar`: the crate's own progress bar on stderr (a
/// terminal); `on_progress`: called with a dict of the run's progress a few times a second.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (scene, backend = "cpu", threads = None, out = None, bar = false, on_progress = None, no_cost_limit = false))]
pub fn run(
    py: Python<'_>,
    scene: &Scene,
    backend: &str,
    threads: Option<usize>,
    out: Option<PathBuf>,
    bar: bool,
    on_progress: Option<Py<PyAny>>,
    no_cost_limit: bool,
) -> PyResult<(String, PathBuf, Option<PyCheckpoint>)> {
    let backend = self::backend(backend)?;
    if threads == Some(0) {
        return Err(errors::ReposeError::new_err("--threads must be at least 1"));
    }
    let (sc, params) = scene.resolve().map_err(errors::scene)?;
    // The cost refusal names the scene as `repose run` does: its file, else its name.
    let label = scene
        .file_path()
        .map_or(params.name.clone(), |p| p.display().to_string());
    let out = out.unwrap_or_else(|| match scene.file_path() {
        Some(p) => runs::default_out_dir(p),
        None => PathBuf::from("renders").join(&params.name),
    });
    let control = Arc::new(Control::keeping_state());
    let opts = RunOptions {
        out_dir: out.clone(),
        backend,
        progress: bar,
        stage_lines: bar,
        control: Some(control.clone()),
    };
    let work = move || {
        runs::in_pool(threads, || {
            let cost = repose::physics::cost::Cost::of(&params, rayon::current_num_threads());
            if let Some(why) = cost.refusal().filter(|_| !no_cost_limit) {
                anyhow::bail!("{label}: {why}");
            }
            runs::run(&sc, params, &opts)
        })?
    };
    let mut shown = Progress::default();
    let watched = watch(
        py,
        work,
        || control.stop(),
        |py| {
            let now = control.progress();
            if let Some(f) = on_progress.as_ref().filter(|_| now != shown) {
                f.call1(py, (progress_dict(py, &now)?,))?;
                shown = now;
            }
            Ok(())
        },
    )?;
    let Watched {
        result,
        interrupted,
    } = watched;
    match (result, interrupted) {
        (Ok(r), None) => {
            let text = serde_json::to_string(&r)
                .map_err(|e| errors::ReposeError::new_err(e.to_string()))?;
            Ok((text, out, control.take_state().map(PyCheckpoint)))
        }
        // Stopped by Ctrl-C: the run's own message (where its state is) on the interrupt.
        (Err(e), Some(_)) => Err(errors::to_py(e)),
        // A signal handler's own exception (not KeyboardInterrupt) after a finished run.
        (Ok(_), Some(e)) => Err(e),
        (Err(e), None) => Err(errors::to_py(e)),
    }
}

fn progress_dict<'py>(py: Python<'py>, p: &Progress) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("stage", &p.stage)?;
    d.set_item("stage_index", p.stage_index)?;
    d.set_item("stages", p.stages)?;
    d.set_item("time_s", p.time_s)?;
    d.set_item("steps", p.steps)?;
    d.set_item("particles", p.particles)?;
    d.set_item("kinetic_energy_j", p.kinetic_energy_j)?;
    d.set_item("steps_per_s", p.steps_per_s)?;
    Ok(d)
}
