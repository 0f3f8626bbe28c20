//! One run a folder: the outputs of an earlier run there are moved into `previous/` before
//! a new run writes its first file, so result.json, scene.toml, the checkpoints and the
//! pictures in a run folder always come from one run. Only the run before the new one is
//! kept (an older `previous/` is replaced); files a run does not write are left alone.

use std::path::Path;

use anyhow::Context as _;

use crate::scene::ViewKind;

/// The folder an earlier run's outputs are moved into.
pub const PREVIOUS: &str = "previous";
/// The folder of a run's ParaView files (`output.vtk_every_steps`).
pub const VTK_DIR: &str = "vtk";

/// `name` is a file (or, `dir`, a folder of video frames) that a run writes.
fn is_run_output(name: &str, dir: bool) -> bool {
    let view = |f: &dyn Fn(&str) -> bool| ViewKind::ALL.iter().any(|v| f(v.name()));
    if dir {
        return name == VTK_DIR || view(&|v| name == v);
    }
    matches!(name, "result.json" | "scene.toml" | "trace.csv")
        || (name.starts_with("checkpoint_") && name.ends_with(".json"))
        || (name.starts_with("silhouette_az") && name.ends_with(".png"))
        || view(&|v| name == format!("{v}.png") || name == format!("{v}_animation.png"))
}

/// Move an earlier run's outputs in `out` into `out/previous/`, and remove the temporaries
/// a killed run left there; the number moved.
pub fn set_aside(out: &Path) -> anyhow::Result<usize> {
    let read = || format!("cannot read {}", out.display());
    crate::image::atomic::remove_stale_temporaries(out).with_context(read)?;
    let mut names = Vec::new();
    for e in std::fs::read_dir(out).with_context(read)? {
        let e = e.with_context(read)?;
        let dir = e.file_type().with_context(read)?.is_dir();
        let name = e.file_name().to_string_lossy().into_owned();
        if is_run_output(&name, dir) {
            names.push(name);
        }
    }
    if names.is_empty() {
        return Ok(0);
    }
    let prev = out.join(PREVIOUS);
    if prev.exists() {
        std::fs::remove_dir_all(&prev)
            .with_context(|| format!("cannot remove the older {}", prev.display()))?;
    }
    std::fs::create_dir(&prev).with_context(|| format!("cannot create {}", prev.display()))?;
    names.sort();
    for n in &names {
        std::fs::rename(out.join(n), prev.join(n))
            .with_context(|| format!("cannot move {} into {}", n, prev.display()))?;
    }
    Ok(names.len())
}
