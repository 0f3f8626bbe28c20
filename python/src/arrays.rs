//! The crate's files as numpy arrays, each built in Rust and handed over whole (one array
//! per quantity, no Python object per particle): a checkpoint's state, a PNG's grey samples.

use std::path::PathBuf;

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use repose::output::Checkpoint;

use crate::errors;

/// A Vec of `n * k` values as an (n, k) array (its memory moved into numpy, not copied).
fn matrix<'py, T: numpy::Element>(
    py: Python<'py>,
    v: Vec<T>,
    k: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let n = v.len() / k;
    Ok(PyArray1::from_vec(py, v).reshape([n, k])?.into_any())
}

/// A checkpoint file read (`checkpoint_<stage>.json`), held in Rust until its arrays are
/// asked for: reading (JSON) and handing over (numpy) are timed apart by the benchmark.
#[pyclass(module = "repose._repose", name = "Checkpoint", frozen)]
pub struct PyCheckpoint(pub Checkpoint);

#[pyfunction]
pub fn read_checkpoint(py: Python<'_>, path: PathBuf) -> PyResult<PyCheckpoint> {
    let cp = py
        .detach(|| Checkpoint::load(&path))
        .map_err(errors::to_py)?;
    Ok(PyCheckpoint(cp))
}

#[pymethods]
impl PyCheckpoint {
    #[getter]
    fn stage(&self) -> String {
        self.0.stage.clone()
    }

    #[getter]
    fn particles(&self) -> usize {
        self.0.particles.len()
    }

    /// The state as arrays: `positions`, `velocities`, `spins` ((n, 3) float64: m, m/s,
    /// rad/s), `radii` (m), `masses` (kg), `temperatures` (K) (n, float64), `ids` and
    /// `materials` (n, uint32), `fixed` (n, bool), with the stage, the time (s), the steps,
    /// the particles removed and the ids of those left out as not finite.
    fn arrays<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let cp = &self.0;
        let ps = &cp.particles;
        let n = ps.len();
        let vec3 = |f: fn(&repose::physics::Particle) -> glam::DVec3| -> Vec<f64> {
            let mut v = Vec::with_capacity(3 * n);
            for p in ps {
                v.extend_from_slice(&f(p).to_array());
            }
            v
        };
        let column =
            |f: fn(&repose::physics::Particle) -> f64| -> Vec<f64> { ps.iter().map(f).collect() };
        let d = PyDict::new(py);
        d.set_item("positions", matrix(py, vec3(|p| p.pos), 3)?)?;
        d.set_item("velocities", matrix(py, vec3(|p| p.vel), 3)?)?;
        d.set_item("spins", matrix(py, vec3(|p| p.omega), 3)?)?;
        d.set_item("radii", PyArray1::from_vec(py, column(|p| p.radius)))?;
        d.set_item("masses", PyArray1::from_vec(py, column(|p| p.mass)))?;
        d.set_item("temperatures", PyArray1::from_vec(py, column(|p| p.temp)))?;
        let ids: Vec<u32> = ps.iter().map(|p| p.id).collect();
        d.set_item("ids", PyArray1::from_vec(py, ids))?;
        let materials: Vec<u32> = ps.iter().map(|p| p.material).collect();
        d.set_item("materials", PyArray1::from_vec(py, materials))?;
        let fixed: Vec<bool> = ps.iter().map(|p| p.fixed).collect();
        d.set_item("fixed", PyArray1::from_vec(py, fixed))?;
        d.set_item("stage", &cp.stage)?;
        d.set_item("time_s", cp.time_s)?;
        d.set_item("steps", cp.steps)?;
        d.set_item("removed", cp.removed)?;
        let non_finite: Vec<u32> = cp.non_finite.iter().map(|p| p.id).collect();
        d.set_item("non_finite_ids", non_finite)?;
        Ok(d)
    }
}

/// A PNG's first channel (the grey of a silhouette) as an (height, width) uint8 array.
#[pyfunction]
pub fn read_grey_png<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyAny>> {
    let img = py
        .detach(|| repose::image::read_png(&path))
        .map_err(errors::to_py)?;
    let grey: Vec<u8> = img.data.chunks_exact(4).map(|px| px[0]).collect();
    let (h, w) = (img.height as usize, img.width as usize);
    Ok(PyArray1::from_vec(py, grey).reshape([h, w])?.into_any())
}

/// Write a uint8 array as a PNG: (height, width) grey, or (height, width, 3 or 4) RGB(A)
/// (what `repose.measure` measures an array through, read back as a file is).
#[pyfunction]
pub fn write_png_array(
    py: Python<'_>,
    path: PathBuf,
    pixels: numpy::PyReadonlyArrayDyn<'_, u8>,
) -> PyResult<()> {
    let a = pixels.as_array();
    let shape = a.shape().to_vec();
    let data: Vec<u8> = a.iter().copied().collect();
    let (h, w, channels) = match shape[..] {
        [h, w] => (h, w, 1),
        [h, w, c @ (3 | 4)] => (h, w, c),
        _ => {
            return Err(errors::MeasureError::new_err(format!(
                "an image array must be (height, width) or (height, width, 3 or 4), not {shape:?}"
            )))
        }
    };
    py.detach(|| -> anyhow::Result<()> {
        let png = match channels {
            1 => repose::image::png_io::encode_grey(w as u32, h as u32, &data)?,
            c => {
                let mut rgba = Vec::with_capacity(4 * w * h);
                for px in data.chunks_exact(c) {
                    rgba.extend_from_slice(&[
                        px[0],
                        px[1],
                        px[2],
                        if c == 4 { px[3] } else { 255 },
                    ]);
                }
                repose::image::encode_png(&repose::image::Rgba {
                    width: w as u32,
                    height: h as u32,
                    data: rgba,
                })?
            }
        };
        Ok(repose::image::write_atomic(&path, &png)?)
    })
    .map_err(errors::to_py)
}
