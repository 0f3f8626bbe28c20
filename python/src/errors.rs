//! The crate's errors as the package's exceptions, each with the message the command line
//! prints after `Error: ` (anyhow's chain, `{:#}`): `SceneError` for a scene file or
//! `--set`, `BlowUp` for a numerical blow-up, `MeasureError` for a picture or a drum series
//! that cannot be measured, `KeyboardInterrupt` for a run stopped by Ctrl-C (its state kept),
//! `ReposeError`, the base of the others, for the rest.

use pyo3::exceptions::{PyException, PyKeyboardInterrupt};
use pyo3::prelude::*;

pyo3::create_exception!(
    repose,
    ReposeError,
    PyException,
    "An error of repose: the message is the command line's."
);
pyo3::create_exception!(
    repose,
    SceneError,
    ReposeError,
    "A scene file or a `set` that cannot be run: the file, the line, the field and the allowed range."
);
pyo3::create_exception!(
    repose,
    BlowUp,
    ReposeError,
    "A numerical blow-up: the time step against the Rayleigh and Hertz times, and the fix."
);
pyo3::create_exception!(
    repose,
    MeasureError,
    ReposeError,
    "A picture or a drum's series that cannot be measured, and why."
);

pub fn add(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ReposeError", py.get_type::<ReposeError>())?;
    m.add("SceneError", py.get_type::<SceneError>())?;
    m.add("BlowUp", py.get_type::<BlowUp>())?;
    m.add("MeasureError", py.get_type::<MeasureError>())?;
    Ok(())
}

/// The exception of an error of the crate, by the first error in its chain that says what
/// it is.
pub fn to_py(e: anyhow::Error) -> PyErr {
    let message = format!("{e:#}");
    for cause in e.chain() {
        if cause.is::<repose::scene::SceneError>() {
            return SceneError::new_err(message);
        }
        if cause.is::<repose::physics::error::StepError>() {
            return BlowUp::new_err(message);
        }
        if cause.is::<repose::measure::MeasureError>()
            || cause.is::<repose::measure::drum::DrumMeasureError>()
        {
            return MeasureError::new_err(message);
        }
        if cause.is::<repose::run::Interrupted>() {
            return PyKeyboardInterrupt::new_err(message);
        }
    }
    ReposeError::new_err(message)
}

/// A scene error as its exception.
pub fn scene(e: repose::scene::SceneError) -> PyErr {
    SceneError::new_err(e.to_string())
}
