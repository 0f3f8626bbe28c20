//! `repose._repose`: the Python package's extension module. Bindings only: the scene, the
//! run, the measurement and the arrays are the `repose` crate's; `repose/__init__.py` wraps
//! them in the package's classes. One file per binding: [`scene`] (load, `--set`, check),
//! [`run`] (a run on a thread of its own, watched for Ctrl-C and progress with the GIL
//! released, [`watch`]), [`arrays`] (checkpoints and PNGs to numpy), [`measure`] (a picture
//! measured), [`command`] (sweep, calibrate, tradeoff: the command line's own), [`errors`]
//! (the crate's errors as the package's exceptions).

use pyo3::prelude::*;

mod arrays;
mod command;
mod errors;
mod measure;
mod run;
mod scene;
mod watch;

#[pymodule]
fn _repose(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::add(m)?;
    m.add_class::<scene::Scene>()?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_class::<arrays::PyCheckpoint>()?;
    m.add_function(wrap_pyfunction!(arrays::read_checkpoint, m)?)?;
    m.add_function(wrap_pyfunction!(arrays::read_grey_png, m)?)?;
    m.add_function(wrap_pyfunction!(arrays::write_png_array, m)?)?;
    m.add_function(wrap_pyfunction!(measure::measure, m)?)?;
    m.add_function(wrap_pyfunction!(command::command, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
