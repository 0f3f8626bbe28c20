//! `repose tradeoff`: what a cheaper method costs in degrees. The scene as given (the
//! reference method) runs over N fill seeds; each simulation knob is a sweep that changes
//! one thing from it, over the same seeds, on the sweep machinery (resume, shards, locks):
//! the folders are `DIR/reference/` and `DIR/<knob>/`. The measurement knobs ([`remeasure`])
//! measure the reference's kept final states again, into `DIR/<knob>/` too. The knobs are
//! in [`Knob`]; [`settle`] builds the settle criteria's sweeps, [`backend`] puts the backend
//! knob's on the GPU. [`analysis`] sets each variant's angles against the reference's with
//! their standard errors ([`stats`]: paired for the knobs that keep the reference's heaps)
//! over the scene's angle estimates ([`estimates`]: a heap's two, a drum's one) and gives a
//! verdict, [`pareto`] finds the variants nothing beats on both cost and error;
//! [`report`] writes the table and `index.md`, [`charts`] the charts.

pub mod analysis;
pub mod backend;
pub mod charts;
pub mod convergence;
pub mod envelope;
pub mod estimates;
mod knob;
pub mod pareto;
pub mod remeasure;
pub mod report;
pub mod settle;
pub mod size;
pub mod stats;

pub use knob::{Knob, SeKind};

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use serde::{Deserialize, Serialize};

use crate::output;
use crate::run::Backend;
use crate::scene::{self, Scene, SimParams};
use crate::sweep::{self, Parameter, Sweep, SweepOptions, Tied};

/// Time steps of the `dt` knob, as fractions of the Rayleigh time (the reference's own
/// fraction runs as the reference; the validator allows dt < T_R).
pub const DT_FRACTIONS: [f64; 7] = [0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9];

/// Young's modulus factors of the `modulus` knob (every material softened alike, the time
/// step kept at the reference's fraction of the Rayleigh time, which grows as E^-1/2).
pub const MODULUS_FACTORS: [f64; 4] = [1.0 / 3.0, 0.1, 1.0 / 30.0, 0.01];

/// Neighbour skins of the `skin` knob, in largest particle diameters (the default is
/// `scene::DEFAULT_SKIN_DIAMETERS`): speed only, the results must not move.
pub const SKIN_DIAMETERS: [f64; 4] = [0.02, 0.05, 0.2, 0.5];

/// Overrides every tradeoff run takes: no pictures (the checkpoints are kept).
const NO_PICTURES: [&str; 2] = ["render.stills=[]", "render.video=[]"];

/// The reference sweep's folder name.
pub const REFERENCE: &str = "reference";

/// What the variants are measured against, kept as `tradeoff.json` (a resumed tradeoff
/// must be the same one).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    pub scene: PathBuf,
    pub sets: Vec<String>,
    pub seeds: u64,
    pub knobs: Vec<String>,
    /// The reference's time step (s) and its fraction of the Rayleigh time.
    pub dt_s: f64,
    pub dt_over_rayleigh: f64,
    /// The first material's Young's modulus (Pa): the modulus knob's values over it.
    pub youngs_modulus_pa: f64,
    /// The largest particle diameter (m): the skin knob's values over it.
    pub max_diameter_m: f64,
    /// The reference's neighbour skin, m.
    pub skin_m: f64,
    /// The reference's silhouette pixel (mm) and view azimuths (`[measure]`). Absent from a
    /// tradeoff.json written before the measurement knobs; [`run`] fills them in.
    #[serde(default)]
    pub pixel_mm: Option<f64>,
    #[serde(default)]
    pub azimuths: Option<usize>,
    /// The first settle stage's still speed (m/s) and the first non-zero hold time (s):
    /// the settle and hold knobs' values are over them. None: the scene has no such stage
    /// (or a tradeoff.json from before those knobs; [`run`] fills them in).
    #[serde(default)]
    pub still_speed_m_s: Option<f64>,
    #[serde(default)]
    pub hold_s: Option<f64>,
    /// The base's radius, m: the heap_size knob's values are over it. None: the scene has
    /// no base (or a tradeoff.json from before the size knobs; [`run`] fills it in).
    #[serde(default)]
    pub base_radius_m: Option<f64>,
    /// The scene is a rotating drum: its one estimate is the dynamic angle ([`estimates`]).
    /// Absent from a tradeoff.json written before the drum (a heap's).
    #[serde(default)]
    pub drum: bool,
}

impl Reference {
    /// A variant's value in its knob's unit ([`Knob::unit`]) from the swept value; the
    /// reference (no knob) by its dt / T_R.
    pub fn value_of(&self, knob: Option<Knob>, swept: f64) -> f64 {
        match knob {
            None => self.dt_over_rayleigh,
            Some(Knob::Dt) => swept,
            Some(Knob::Modulus) => swept / self.youngs_modulus_pa,
            Some(Knob::Skin) => swept / self.max_diameter_m,
            Some(Knob::HeapSize) => swept / self.base_radius_m.unwrap_or(f64::NAN),
            Some(Knob::ParticleSize) => swept / self.max_diameter_m,
            Some(Knob::Settle) => swept / self.still_speed_m_s.unwrap_or(f64::NAN),
            Some(Knob::Hold) => swept / self.hold_s.unwrap_or(f64::NAN),
            // The one variant: the GPU.
            Some(Knob::Backend) => 1.0,
            Some(Knob::Pixel | Knob::Azimuths) => swept,
        }
    }

    /// The reference's own place on a knob's axis, in the knob's unit.
    pub fn on_axis(&self, knob: Knob) -> f64 {
        match knob {
            Knob::Dt => self.dt_over_rayleigh,
            Knob::Modulus | Knob::Settle | Knob::Hold | Knob::HeapSize | Knob::ParticleSize => 1.0,
            // The reference runs on the CPU (`backend::check`).
            Knob::Backend => 0.0,
            Knob::Skin => self.skin_m / self.max_diameter_m,
            Knob::Pixel => self.pixel_mm.unwrap_or(f64::NAN),
            Knob::Azimuths => self.azimuths.map_or(f64::NAN, |n| n as f64),
        }
    }
}

/// A tradeoff as sweeps: the reference first, then one per simulation knob; the
/// measurement knobs after them, on the reference's runs.
pub struct Plan {
    pub reference: Reference,
    pub sweeps: Vec<(String, Sweep)>,
    pub remeasures: Vec<Knob>,
}

/// The sweeps of a tradeoff of `scene` (with `sets`) over seeds 1..=`seeds`.
pub fn plan(
    scene_path: &Path,
    sets: &[String],
    seeds: u64,
    knobs: &[Knob],
) -> anyhow::Result<Plan> {
    anyhow::ensure!(
        (2..=crate::sweep::MAX_SEEDS).contains(&seeds),
        "--seeds {seeds}: 2 to {} (a spread needs two)",
        crate::sweep::MAX_SEEDS
    );
    let (sc, p) = scene::load(scene_path, sets)?;
    let mut base: Vec<String> = sets.to_vec();
    base.extend(NO_PICTURES.map(String::from));
    let sweep = |name: &str, parameter: Parameter| Sweep {
        name: Some(name.to_string()),
        scene: scene_path.to_path_buf(),
        set: base.clone(),
        seeds: (1..=seeds).collect(),
        parameters: vec![parameter],
        study: Default::default(),
    };
    let reference = Reference {
        scene: scene_path.to_path_buf(),
        sets: sets.to_vec(),
        seeds,
        knobs: knobs.iter().map(|k| k.name().to_string()).collect(),
        dt_s: p.dt_s,
        dt_over_rayleigh: p.dt_over_rayleigh(),
        youngs_modulus_pa: sc
            .materials
            .values()
            .next()
            .context("the scene has no materials")?
            .youngs_modulus_pa,
        max_diameter_m: p.max_diameter(),
        skin_m: p.skin_m(p.max_diameter()),
        pixel_mm: Some(p.measure.pixel_mm),
        azimuths: Some(p.measure.azimuths),
        still_speed_m_s: settle::reference_still_speed(&p),
        hold_s: settle::reference_hold(&p),
        base_radius_m: sc.base.as_ref().map(|b| b.radius_m),
        drum: p.drum.is_some(),
    };
    let mut sweeps = vec![(REFERENCE.to_string(), sweep(REFERENCE, own_dt(&p)))];
    let remeasures: Vec<Knob> = knobs.iter().copied().filter(|k| k.remeasures()).collect();
    for k in &remeasures {
        remeasure::check_scene(&p).map_err(|e| anyhow::anyhow!("--knobs {}: {e}", k.name()))?;
    }
    for &k in knobs.iter().filter(|k| !k.remeasures()) {
        if let Some(parameter) = knob_parameter(k, &sc, &p)? {
            sweeps.push((k.name().to_string(), sweep(k.name(), parameter)));
        }
    }
    for (name, s) in &sweeps {
        s.check()
            .map_err(|(f, m)| anyhow::anyhow!("tradeoff {name}: {f}: {m}"))?;
    }
    Ok(Plan {
        reference,
        sweeps,
        remeasures,
    })
}

/// A swept field of a tradeoff sweep, labelled, in its own unit.
fn parameter(path: &str, values: Vec<f64>, with: Vec<Tied>, label: &str) -> Parameter {
    Parameter {
        path: path.to_string(),
        also: vec![],
        values,
        with,
        label: Some(label.to_string()),
        display_factor: 1.0,
    }
}

/// The reference: the scene's own time step, given exactly (the shortest decimal that reads
/// back as the same f64), so its runs are the scene's to the bit.
fn own_dt(p: &SimParams) -> Parameter {
    parameter("simulation.dt_s", vec![p.dt_s], vec![], "dt (s)")
}

/// The parameter the simulation knob `k` sweeps over the scene `sc` (resolved as `p`);
/// None for a re-measure, which runs no sweep.
fn knob_parameter(k: Knob, sc: &Scene, p: &SimParams) -> anyhow::Result<Option<Parameter>> {
    let fraction = p.dt_over_rayleigh();
    Ok(Some(match k {
        Knob::Dt => {
            let values: Vec<f64> = DT_FRACTIONS
                .into_iter()
                .filter(|&f| f > fraction * 1.01)
                .collect();
            anyhow::ensure!(
                !values.is_empty(),
                "the scene's dt is already {fraction:.3} T_R: the dt knob has no larger step to try"
            );
            parameter("simulation.dt_rayleigh", values, vec![], k.unit())
        }
        Knob::Modulus => modulus_parameter(sc, fraction)?,
        Knob::Settle => settle::still_speed_parameter(p)?,
        Knob::Hold => settle::hold_parameter(p)?,
        // The reference's runs to the override; `backend::of` puts them on the GPU.
        Knob::Backend => own_dt(p),
        Knob::Skin => {
            let values = SKIN_DIAMETERS
                .iter()
                .map(|f| f * p.max_diameter())
                .collect();
            parameter("simulation.neighbour_skin_m", values, vec![], "skin (m)")
        }
        Knob::HeapSize => size::heap_size_parameter(sc)?,
        Knob::ParticleSize => size::particle_size_parameter(sc, p)?,
        Knob::Pixel | Knob::Azimuths => return Ok(None),
    }))
}

/// The modulus knob: every material's modulus times the factor, each from its own value;
/// the time step at the reference's `fraction` of the (new) Rayleigh time.
fn modulus_parameter(sc: &Scene, fraction: f64) -> anyhow::Result<Parameter> {
    let mut paths = sc.materials.iter().map(|(name, m)| {
        (
            format!("materials.{name}.youngs_modulus_pa"),
            m.youngs_modulus_pa,
        )
    });
    let (first, e0) = paths.next().context("the scene has no materials")?;
    let mut with: Vec<Tied> = paths
        .map(|(path, e)| Tied {
            path,
            values: MODULUS_FACTORS.iter().map(|f| f * e).collect(),
        })
        .collect();
    with.push(Tied {
        path: "simulation.dt_rayleigh".into(),
        values: vec![fraction; MODULUS_FACTORS.len()],
    });
    let values = MODULUS_FACTORS.iter().map(|f| f * e0).collect();
    Ok(parameter(&first, values, with, "E (Pa)"))
}

/// The tradeoff's own file in its folder.
const PLAN_FILE: &str = "tradeoff.json";

/// The reference of the tradeoff in `dir`.
pub fn read_reference(dir: &Path) -> anyhow::Result<Reference> {
    let path = dir.join(PLAN_FILE);
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("{}: not a tradeoff", path.display()))
}

/// How to run a tradeoff.
pub struct Options {
    pub out_dir: PathBuf,
    pub backend: Backend,
    pub jobs: usize,
    pub shard: Option<(usize, usize)>,
    pub progress: bool,
    /// Runs per batch (`repose sweep --batch`; 1: each run alone).
    pub batch: usize,
}

/// Run (or resume) every sweep of the plan; returns each one's summary.
pub fn run(plan: &Plan, o: &Options) -> anyhow::Result<Vec<(String, sweep::SweepSummary)>> {
    // Before anything runs: the backend knob needs a CPU reference and a GPU adapter.
    backend::check(plan, o.backend)?;
    std::fs::create_dir_all(&o.out_dir)
        .with_context(|| format!("cannot create {}", o.out_dir.display()))?;
    let kept = o.out_dir.join(PLAN_FILE);
    let mut reference = plan.reference.clone();
    if kept.exists() {
        // The same reference may gain knobs (their sweeps are new folders).
        let mut before = read_reference(&o.out_dir)?;
        // A tradeoff.json from before the measurement knobs does not name the measurement.
        before.pixel_mm = before.pixel_mm.or(plan.reference.pixel_mm);
        before.azimuths = before.azimuths.or(plan.reference.azimuths);
        // Nor one from before the settle knobs the settle criteria.
        before.still_speed_m_s = before.still_speed_m_s.or(plan.reference.still_speed_m_s);
        before.hold_s = before.hold_s.or(plan.reference.hold_s);
        // Nor one from before the size knobs the base.
        before.base_radius_m = before.base_radius_m.or(plan.reference.base_radius_m);
        // Nor one from before the drum whether the scene is one.
        before.drum |= plan.reference.drum;
        let same = Reference {
            knobs: before.knobs.clone(),
            ..plan.reference.clone()
        };
        anyhow::ensure!(
            before == same,
            "{} holds another tradeoff ({}); use another --out",
            o.out_dir.display(),
            kept.display()
        );
        reference.knobs = before.knobs;
        for k in &plan.reference.knobs {
            if !reference.knobs.contains(k) {
                reference.knobs.push(k.clone());
            }
        }
    }
    output::write_json(&kept, &reference)?;
    let mut out = Vec::new();
    for (name, s) in &plan.sweeps {
        let opts = SweepOptions {
            out_dir: o.out_dir.join(name),
            backend: backend::of(name, o.backend),
            jobs: o.jobs,
            threads_per_job: 1,
            shard: o.shard,
            progress: o.progress,
            retry_failed: false,
            no_cost_limit: false,
            batch: o.batch,
        };
        if o.progress {
            eprintln!("tradeoff {name}: {} runs", s.expand().len());
        }
        out.push((name.clone(), sweep::run_sweep(s, &opts)?));
    }
    // The re-measures read the reference's finished runs: after its sweep.
    for &k in &plan.remeasures {
        out.push((
            k.name().to_string(),
            remeasure::run(&o.out_dir, &reference, k, o.progress)?,
        ));
    }
    Ok(out)
}
