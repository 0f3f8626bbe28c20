//! `repose measure-drum`: another code's drum frames (LAMMPS or LIGGGHTS `dump custom` text
//! files of `x y z radius`) measured as repose measures its own (docs/drum.md): each frame's
//! axial silhouette by the exact raster in the scene's drum, its free surface, the steady
//! window and the dynamic angle; the series as CSV and the result as JSON.

use std::path::PathBuf;

use anyhow::{bail, Context};
use clap::Args;
use serde::Serialize;

use crate::measure::drum::DynamicAngle;
use crate::measure::drum_series::DrumSeries;
use crate::measure::{lammps_dump, try_rasterise};
use crate::output;
use crate::scene;

/// `repose measure-drum`'s arguments.
#[derive(Args, Debug)]
pub struct MeasureDrumArgs {
    /// The frames: `dump custom` text files with the columns x, y, z and radius (or
    /// diameter), in m; measured in step order.
    #[arg(required = true)]
    pub dumps: Vec<PathBuf>,
    /// The scene whose drum the frames are of (its [drum], pixel and particle size).
    #[arg(long)]
    pub scene: PathBuf,
    /// Override any scene field, as for `repose run`.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub sets: Vec<String>,
    /// The time step of the code that wrote the frames, s: a frame's time is its step times
    /// this. Default: the scene's.
    #[arg(long)]
    pub dt_s: Option<f64>,
    /// Frames before this step are not measured (give the step the drum reached full
    /// speed). Default: all.
    #[arg(long, default_value_t = 0)]
    pub from_step: u64,
    /// Write the series here as CSV and the result beside it as JSON (`.json`).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// What `repose measure-drum` writes as JSON.
#[derive(Serialize)]
struct Measured {
    frames: usize,
    frames_without_surface: usize,
    dynamic: DynamicAngle,
}

pub fn measure_drum_cmd(a: MeasureDrumArgs) -> anyhow::Result<()> {
    let (_, p) = scene::load(&a.scene, &a.sets)?;
    let Some(d) = p.drum else {
        bail!(
            "{}: the scene has no [drum] to measure the frames in",
            a.scene.display()
        );
    };
    let dt = a.dt_s.unwrap_or(p.dt_s);
    if !(dt.is_finite() && dt > 0.0) {
        bail!("--dt-s {dt}: must be a time step > 0 s");
    }
    let mut frames = Vec::with_capacity(a.dumps.len());
    for path in &a.dumps {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let f = lammps_dump::parse(&text).with_context(|| format!("{}", path.display()))?;
        if f.step >= a.from_step {
            frames.push(f);
        }
    }
    if frames.is_empty() {
        bail!(
            "no frame at or after step {} among the {} files",
            a.from_step,
            a.dumps.len()
        );
    }
    frames.sort_by_key(|f| f.step);
    let gap = p.max_diameter();
    let mut series = DrumSeries::default();
    for f in &frames {
        let sil = try_rasterise(
            &f.spheres,
            d.bottom(),
            2.0 * d.radius_m,
            0.0,
            p.measure.pixel_m(),
        )
        .with_context(|| format!("the frame of step {}", f.step))?;
        series.push(f.step as f64 * dt, &sil, gap);
    }
    if let Some(out) = &a.out {
        output::write_atomic(out, series.csv().as_bytes())?;
    }
    let dynamic = series.dynamic_angle(d.radius_m)?;
    println!(
        "dynamic angle    {:.2} +- {:.2} deg (sd over {} steady frames from t = {:.2} s, of {})",
        dynamic.angle_deg,
        dynamic.sd_frames_deg,
        dynamic.frames,
        dynamic.steady_from_s,
        frames.len()
    );
    println!(
        "interface        sd {:.3} mm, cohesive index {:.4}",
        1e3 * dynamic.interface_sd_m,
        dynamic.cohesive_index
    );
    if let Some(out) = &a.out {
        let m = Measured {
            frames: frames.len(),
            frames_without_surface: series.without_surface(),
            dynamic,
        };
        output::write_json(&out.with_extension("json"), &m)?;
        println!("series           {}", out.display());
    }
    Ok(())
}
