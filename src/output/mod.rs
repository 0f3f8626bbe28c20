//! Output files: written whole or not at all (through `image::atomic`, a temporary file in
//! the same folder, then a rename), JSON for results and checkpoints, CSV for traces.

pub mod trace;

use std::path::Path;

use anyhow::Context;
use serde::{Deserialize, Serialize};

pub use crate::image::atomic::write_atomic;
use crate::physics::{Contact, Load, Particle, Solver};

/// Serialize as pretty JSON and write atomically.
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> anyhow::Result<()> {
    let mut s = serde_json::to_string_pretty(value)?;
    s.push('\n');
    Ok(write_atomic(path, s.as_bytes())?)
}

/// Everything needed to look at (and later restart or render) a state.
#[derive(Serialize, Deserialize)]
pub struct Checkpoint {
    pub scene_name: String,
    pub stage: String,
    pub time_s: f64,
    pub steps: u64,
    pub removed: usize,
    pub wall_active: Vec<bool>,
    pub lift_start_s: Option<f64>,
    pub particles: Vec<Particle>,
    /// The loads of the last step (so that a restored run continues bit for bit).
    #[serde(default)]
    pub loads: Vec<Load>,
    /// Touching particle pairs: (id a, id b, history), a < b.
    pub contacts: Vec<(u32, u32, Contact)>,
    pub wall_contacts: Vec<Vec<Contact>>,
}

impl Checkpoint {
    /// Read a checkpoint written by a run.
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read checkpoint {}", path.display()))?;
        serde_json::from_str(&text)
            .with_context(|| format!("{}: not a repose checkpoint", path.display()))
    }

    /// Put this state into a solver made from the same scene.
    pub fn restore_into(&self, s: &mut Solver) -> anyhow::Result<()> {
        s.restore(
            self.particles.clone(),
            self.time_s,
            self.steps,
            self.removed,
            self.wall_active.clone(),
            self.lift_start_s,
            &self.contacts,
            self.wall_contacts.clone(),
            Some(self.loads.clone()),
        )
        .map_err(|e| anyhow::anyhow!("checkpoint does not fit the scene: {e}"))
    }

    pub fn of(s: &Solver, stage: &str) -> Self {
        Checkpoint {
            scene_name: s.params.name.clone(),
            stage: stage.to_string(),
            time_s: s.time_s,
            steps: s.steps,
            removed: s.removed,
            wall_active: s.wall_active.clone(),
            lift_start_s: s.lift_start_s,
            particles: s.particles.clone(),
            loads: s.loads.clone(),
            contacts: s.nb.pairs(&s.particles),
            wall_contacts: s.wall_contacts.clone(),
        }
    }
}
