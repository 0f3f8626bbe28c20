//! `repose._repose`: the Python package's extension module. Bindings only: the scene, the
//! run, the measurement and the arrays are the `repose` crate's; `repose/__init__.py` wraps
//! them in the package's classes. One file per binding: [`scene`] (load, `--set`, check),
//! [`run`] (a run on a thread of its own, watched for Ctrl-C and progress with the GIL
//! released), [`arrays`] (checkpoints and PNGs to numpy), [`measure`] (a picture measured),
//! [`errors`] (the crate's errors as the package's exceptions).

use pyo3::prelude::*;

mod arrays;
mod errors;
mod measure;
mod run;
mod scene;

#[pymodule]
fn _repose(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::add(m)?;
    m.add_class::<scene::Scene>()?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(arrays::load_state, m)?)?;
    m.add_function(wrap_pyfunction!(arrays::read_grey_png, m)?)?;
    m.add_function(wrap_pyfunction!(arrays::write_grey_png, m)?)?;
    m.add_function(wrap_pyfunction!(measure::measure, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
