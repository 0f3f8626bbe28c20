//! `repose.sweep`, `repose.calibrate` and `repose.tradeoff`: the command line's own
//! commands, given their arguments as `repose` takes them (so their options, checks and
//! messages are the command line's to the letter), run on a thread of their own
//! ([`crate::watch`]); Ctrl-C stops every run under way (`run::stop_all`: each keeps its
//! state, none is recorded as failed, so the same call resumes) and raises
//! KeyboardInterrupt. The package's Python side builds the arguments and reads the folder's
//! results back as records.

use std::path::PathBuf;

use clap::Parser;
use pyo3::prelude::*;

use repose::cli::{app, folders, Cli};

use crate::errors;
use crate::watch::{watch, Watched};

/// Run `repose ARGS...` (ARGS without the program's name); the folder it wrote its results
/// into (None: a command without one). `on_tick`, when given, is called with that folder
/// every tenth of a second while the command runs (the package's notebook progress counts
/// the runs finished in it).
#[pyfunction]
#[pyo3(signature = (args, on_tick = None))]
pub fn command(
    py: Python<'_>,
    args: Vec<String>,
    on_tick: Option<Py<PyAny>>,
) -> PyResult<Option<PathBuf>> {
    let cli = Cli::try_parse_from(std::iter::once("repose".to_string()).chain(args))
        .map_err(|e| errors::ReposeError::new_err(e.to_string().trim_end().to_string()))?;
    let out = match &cli.command {
        Some(c) => folders::out_dir(c).map_err(errors::to_py)?,
        None => None,
    };
    repose::run::clear_stop_all();
    let Watched {
        result,
        interrupted,
    } = watch(
        py,
        move || app::main(cli),
        repose::run::stop_all,
        |py| {
            if let (Some(f), Some(dir)) = (on_tick.as_ref(), out.as_ref()) {
                f.call1(py, (dir.clone(),))?;
            }
            Ok(())
        },
    )?;
    repose::run::clear_stop_all();
    match (result, interrupted) {
        (Ok(()), None) => Ok(out),
        (Err(e), None) => Err(errors::to_py(e)),
        // Stopped: the interrupt, with the command's own message when it stopped on it.
        (Err(e), Some(_)) => Err(pyo3::exceptions::PyKeyboardInterrupt::new_err(format!(
            "{e:#}"
        ))),
        (Ok(()), Some(i)) => Err(i),
    }
}
