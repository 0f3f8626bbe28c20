//! Output files: written whole or not at all (through `image::atomic`, a temporary file in
//! the same folder, then a rename), JSON for results and checkpoints, CSV for traces.

pub mod liggghts;
pub mod trace;
pub mod vtk;

use std::path::Path;

use anyhow::Context;
use serde::{Deserialize, Serialize};

pub use crate::image::atomic::{remove_stale_temporaries, write_atomic, WriteError};
use crate::physics::{Contact, Load, Particle, Solver};
use crate::scene::{SceneIdentity, SimParams};

/// The largest checkpoint read, bytes (4 GiB: about four million particles with their
/// contacts); a larger file is refused before it is read.
pub const MAX_CHECKPOINT_BYTES: u64 = 4 << 30;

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
    /// The scene the run was made from (None in checkpoints written before scenes were
    /// hashed, which load unchecked).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scene: Option<SceneIdentity>,
    /// Particles whose state was not finite when the checkpoint was written (a blow-up):
    /// left out of `particles`, so that the rest reads and renders, and kept here as text.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub non_finite: Vec<NonFinite>,
}

/// A particle whose state was not finite, its values as text (`NaN`, `inf`, `-inf`, or the
/// number).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NonFinite {
    pub id: u32,
    pub pos: [String; 3],
    pub vel: [String; 3],
    pub omega: [String; 3],
    pub temp: String,
}

impl NonFinite {
    fn of(p: &Particle) -> Self {
        let t = |v: glam::DVec3| v.to_array().map(|x| x.to_string());
        NonFinite {
            id: p.id,
            pos: t(p.pos),
            vel: t(p.vel),
            omega: t(p.omega),
            temp: p.temp.to_string(),
        }
    }
}

fn finite_particle(p: &Particle) -> bool {
    p.pos.is_finite() && p.vel.is_finite() && p.omega.is_finite() && p.temp.is_finite()
}

fn finite_contact(c: &Contact) -> bool {
    c.xi.is_finite()
        && c.mk.is_finite()
        && c.overlap_m.is_finite()
        && c.normal_n.is_finite()
        && c.tangential_n.is_finite()
}

fn finite_load(l: &Load) -> bool {
    l.force.is_finite()
        && l.torque.is_finite()
        && l.heat_w.is_finite()
        && l.max_overlap_ratio.is_finite()
}

/// `, in field NAME` for the JSON key the value at `line`, `column` (1-based, serde_json's)
/// belongs to, and a word on a literal JSON has no number for (NaN, inf): serde's "expected
/// value at line 1 column 5231" named neither.
fn json_field_at(text: &str, line: usize, column: usize) -> String {
    let start: usize = text
        .split_inclusive('\n')
        .take(line.saturating_sub(1))
        .map(str::len)
        .sum();
    let mut at = (start + column.saturating_sub(1)).min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    let before = &text[..at];
    let after = &text[before.len()..];
    let key = before.rfind("\":").and_then(|end| {
        let open = before[..end].rfind('"')?;
        Some(&before[open + 1..end])
    });
    let literal = ["NaN", "nan", "inf", "-inf", "Infinity", "-Infinity"]
        .into_iter()
        .find(|l| after.trim_start_matches([':', ' ']).starts_with(l) || before.ends_with(l));
    let mut out = String::new();
    if let Some(k) = key {
        out.push_str(&format!(", in field `{k}`"));
    }
    if let Some(l) = literal {
        out.push_str(&format!(
            " (`{l}` is no JSON number: a value that was not finite)"
        ));
    }
    out
}

impl Checkpoint {
    /// Read a checkpoint written by a run.
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        let text = crate::scene::read_bounded(path, MAX_CHECKPOINT_BYTES)
            .with_context(|| format!("cannot read checkpoint {}", path.display()))?;
        serde_json::from_str(&text).map_err(|e| {
            anyhow::anyhow!(
                "{}: not a repose checkpoint: {e}{}",
                path.display(),
                json_field_at(&text, e.line(), e.column())
            )
        })
    }

    /// Whether this state can be a state of `params`' scene at all: its walls, and each
    /// particle's material, sizes and state (a checkpoint edited by hand, or another
    /// scene's, must be refused, not indexed out of range). The first fault, named.
    pub fn check_fits(&self, params: &SimParams) -> Result<(), String> {
        let walls = params.walls.len();
        if self.wall_active.len() != walls {
            return Err(format!(
                "the checkpoint has {} walls, the scene {walls}",
                self.wall_active.len()
            ));
        }
        if !self.particles.windows(2).all(|w| w[0].id < w[1].id) {
            return Err("its particles are not in increasing id order".into());
        }
        let materials = params.materials.len();
        for p in &self.particles {
            let fault = if p.material as usize >= materials {
                Some(format!(
                    "material {} (the scene has {materials})",
                    p.material
                ))
            } else if ![p.radius, p.mass, p.inertia]
                .iter()
                .all(|x| x.is_finite() && *x > 0.0)
            {
                Some("a radius, mass or inertia that is not finite and > 0".into())
            } else if !finite_particle(p) {
                Some("a position, velocity, spin or temperature that is not finite".into())
            } else if p.temp <= 0.0 {
                Some(format!(
                    "a temperature of {} K (a temperature is > 0 K)",
                    p.temp
                ))
            } else {
                None
            };
            if let Some(f) = fault {
                return Err(format!("particle {} has {f}", p.id));
            }
        }
        self.check_links()?;
        let bad_wall = self
            .wall_contacts
            .iter()
            .flatten()
            .find(|c| c.partner as usize >= walls);
        if let Some(c) = bad_wall {
            return Err(format!(
                "a wall contact names wall {} (the scene has {walls})",
                c.partner
            ));
        }
        Ok(())
    }

    /// A checkpoint read from a file (`repose render`, `repose export`) is a state of its
    /// scene as a run makes it: [`Checkpoint::check_fits`], no more particles than the scene
    /// makes (they are only ever removed) and ids below that count, each radius one the
    /// scene's materials or particles allow (200,000 particles in a checkpoint of a
    /// 60-particle scene, or a radius of 1e300, were exported as if whole).
    pub fn check_whole(&self, params: &SimParams) -> Result<(), String> {
        self.check_fits(params)?;
        let made = params.explicit.len() + params.fill.as_ref().map_or(0, |f| f.count);
        let n = self.particles.len();
        if n > made {
            return Err(format!(
                "{n} particles, but the scene makes {made} (particles are only ever removed)"
            ));
        }
        if let Some(p) = self.particles.iter().find(|p| p.id as usize >= made) {
            return Err(format!(
                "particle id {} (the scene's ids are 0 to {})",
                p.id,
                made.saturating_sub(1)
            ));
        }
        // The radii the scene allows: its materials' diameter ranges and its particles' own.
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for m in &params.materials {
            lo = lo.min(0.5 * m.diameter_m[0]);
            hi = hi.max(0.5 * m.diameter_m[1]);
        }
        for p in &params.explicit {
            lo = lo.min(p.radius);
            hi = hi.max(p.radius);
        }
        // A GPU state's radius is an f32 (2.0000001e-3 for 2e-3): a millionth of slack.
        let tol = 1e-6 * hi;
        if let Some(p) = self
            .particles
            .iter()
            .find(|p| p.radius < lo - tol || p.radius > hi + tol)
        {
            return Err(format!(
                "particle {} has radius {:e} m; the scene's radii are {lo} to {hi} m",
                p.id, p.radius
            ));
        }
        Ok(())
    }

    /// The checkpoint agrees with itself: one load and one wall-contact list a particle (or
    /// none), and every contact between two particles it holds (a contact whose partner is
    /// gone, or loads for some particles only, were written as if whole).
    fn check_links(&self) -> Result<(), String> {
        let n = self.particles.len();
        for (what, len) in [
            ("loads", self.loads.len()),
            ("wall-contact lists", self.wall_contacts.len()),
        ] {
            if len != 0 && len != n {
                return Err(format!("{len} {what} for {n} particles"));
            }
        }
        let has = |id: u32| self.particles.binary_search_by_key(&id, |p| p.id).is_ok();
        if let Some((a, b, _)) = self
            .contacts
            .iter()
            .find(|(a, b, _)| a >= b || !has(*a) || !has(*b))
        {
            return Err(format!(
                "a contact between particles {a} and {b}, which {}",
                if a >= b {
                    "is not written a < b".to_string()
                } else {
                    "are not both in it".to_string()
                }
            ));
        }
        Ok(())
    }

    /// Put this state into a solver made from the same scene.
    pub fn restore_into(&self, s: &mut Solver) -> anyhow::Result<()> {
        self.check_fits(&s.params)
            .map_err(|e| anyhow::anyhow!("checkpoint does not fit the scene: {e}"))?;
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

    /// Write it (atomically), marked with the scene it was run from. A state that is not
    /// finite (JSON has no NaN) is written as its finite part, the rest in `non_finite`.
    pub fn save(mut self, path: &Path, scene: &SceneIdentity) -> anyhow::Result<()> {
        self.scene = Some(scene.clone());
        if !self.particles.iter().all(finite_particle) {
            self = self.finite_part();
        }
        if !self.loads.iter().all(finite_load) {
            // Loads only make a restored run continue bit for bit; such a state does not.
            self.loads.clear();
        }
        self.contacts.retain(|(_, _, c)| finite_contact(c));
        for w in &mut self.wall_contacts {
            w.retain(finite_contact);
        }
        write_json(path, &self)
    }

    /// The finite particles (their wall contacts with them), the others in `non_finite`,
    /// and the contacts between finite particles.
    fn finite_part(mut self) -> Self {
        let aligned = self.wall_contacts.len() == self.particles.len();
        let mut walls = std::mem::take(&mut self.wall_contacts).into_iter();
        let mut kept = Vec::with_capacity(self.particles.len());
        for p in std::mem::take(&mut self.particles) {
            let w = walls.next();
            if finite_particle(&p) {
                if let (true, Some(w)) = (aligned, w) {
                    self.wall_contacts.push(w);
                }
                kept.push(p);
            } else {
                self.non_finite.push(NonFinite::of(&p));
            }
        }
        let bad: std::collections::HashSet<u32> = self.non_finite.iter().map(|n| n.id).collect();
        self.contacts
            .retain(|(a, b, _)| !bad.contains(a) && !bad.contains(b));
        self.particles = kept;
        self.loads.clear();
        self
    }

    /// Whether this checkpoint was made from `params`' physics and geometry: Ok when it
    /// was, or when it predates scene hashes (the second value says which); else the
    /// fields that differ.
    pub fn check_scene(&self, params: &SimParams) -> Result<bool, Vec<String>> {
        let Some(mine) = &self.scene else {
            return Ok(false);
        };
        let theirs = params.identity();
        if mine.hash == theirs.hash && mine.physics == theirs.physics {
            return Ok(true);
        }
        Err(mine.differences(&theirs, 8))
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
            scene: None,
            non_finite: Vec::new(),
        }
    }
}
