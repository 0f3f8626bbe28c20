//! The sweep file (TOML) and its expansion into runs: the swept parameters, the seeds,
//! each run's key and overrides, shards, and the plan kept as `sweep.json`.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use serde::{Deserialize, Serialize};

/// One swept scene field.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Parameter {
    /// The scene field, as for `--set` (e.g. `materials.particle.sliding_friction`).
    pub path: String,
    /// Other fields set to the same value (e.g. the wall's friction, the cylinder's radius).
    #[serde(default)]
    pub also: Vec<String>,
    /// The values, in the field's unit.
    pub values: Vec<f64>,
    /// Other fields that take their own value with each of this parameter's values (the
    /// same number of values), e.g. the fill count scaled with the base:
    /// `with = [{ path = "fill.count", values = [1500, 3375, 6000] }]`.
    #[serde(default)]
    pub with: Vec<Tied>,
    /// Axis label for charts. Default: the path.
    #[serde(default)]
    pub label: Option<String>,
    /// Charts show value x `display_factor` (e.g. 2000 for a radius in m shown as a diameter
    /// in mm). Default 1.
    #[serde(default = "one")]
    pub display_factor: f64,
}

fn one() -> f64 {
    1.0
}

/// A field set along a parameter, value by value (`Parameter::with`).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Tied {
    pub path: String,
    pub values: Vec<f64>,
}

/// What the study reports for this sweep (for the report).
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StudyTrend {
    /// The study's finding in words (docs/procedure.md 3).
    #[serde(default)]
    pub finding: String,
    /// Draw the study's fitted surface (eq. 13, corrected constant) along the parameter.
    #[serde(default)]
    pub eq13: bool,
    /// The study's angle at the parameter's values, where it gives numbers.
    #[serde(default)]
    pub angles_deg: Vec<f64>,
    /// The trend the verdict checks the sweep's angles against. Default: the study's
    /// trend for the swept field where it has one (`study::trend::Field::expectation`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trend: Option<Trend>,
}

/// What the study finds a parameter does to the angle (docs/procedure.md 3), as a sweep's
/// `[study] trend` writes it: `"none"`, `{ falls_under_deg = 3 }`,
/// `{ rises_to_deg = 40 }` or `{ plateau_above = 7 }`.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum Trend {
    /// No significant effect.
    None,
    /// The angle falls, by under this many degrees over the sweep.
    FallsUnderDeg(f64),
    /// The angle rises, to about this many degrees at the largest value.
    RisesToDeg(f64),
    /// The angle rises, then stops rising above this value of the parameter.
    PlateauAbove(f64),
}

/// A sweep file (TOML).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    /// Default: the file stem. Names the output folder `renders/<name>/`.
    #[serde(default)]
    pub name: Option<String>,
    /// The base scene, relative to the sweep file.
    pub scene: PathBuf,
    /// Overrides for every run (`path=value`, as `--set`).
    #[serde(default)]
    pub set: Vec<String>,
    /// Fill seeds (`simulation.seed`): every combination runs once per seed. Default [1, 2, 3].
    #[serde(default = "d_seeds")]
    pub seeds: Vec<u64>,
    /// One or two swept fields.
    pub parameters: Vec<Parameter>,
    #[serde(default)]
    pub study: StudyTrend,
}

/// The most seeds a `--seeds N` may ask for (`repose calibrate`, `repose tradeoff`): a
/// thousand seeds a probe or a variant is already days of runs of the smallest heap.
pub const MAX_SEEDS: u64 = 1000;

fn d_seeds() -> Vec<u64> {
    vec![1, 2, 3]
}

/// One run of a sweep.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct RunSpec {
    /// Position in the sweep's order (values of the first parameter outermost, seeds
    /// innermost); shards take `index % N == K - 1`.
    pub index: usize,
    /// The run's folder name under `runs/`, from its values and seed.
    pub key: String,
    pub values: Vec<f64>,
    pub seed: u64,
    /// Every override of this run, in order: the sweep's, the parameters', the seed.
    pub sets: Vec<String>,
}

impl Sweep {
    /// Read and check a sweep file; the scene path is made relative to the current folder.
    pub fn load(path: &Path) -> anyhow::Result<Sweep> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let mut s: Sweep =
            toml::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e))?;
        if s.name.is_none() {
            s.name = path.file_stem().map(|n| n.to_string_lossy().into_owned());
        }
        if s.scene.is_relative() {
            s.scene = path.parent().unwrap_or(Path::new(".")).join(&s.scene);
        }
        s.check()
            .map_err(|(f, m)| anyhow::anyhow!("{}: {f}: {m}", path.display()))?;
        Ok(s)
    }

    /// Ranges: 1 or 2 parameters, each with values, at least one seed, no repeats.
    pub fn check(&self) -> Result<(), (String, String)> {
        if !(1..=2).contains(&self.parameters.len()) {
            return Err((
                "parameters".into(),
                format!("{} given; a sweep has 1 or 2", self.parameters.len()),
            ));
        }
        for (i, p) in self.parameters.iter().enumerate() {
            let f = format!("parameters.{i}.values");
            if p.values.is_empty() {
                return Err((f, "at least one value is needed".into()));
            }
            if let Some(v) = p.values.iter().find(|v| !v.is_finite()) {
                return Err((f, format!("{v} is not finite")));
            }
            let mut sorted = p.values.clone();
            sorted.sort_by(|a, b| a.partial_cmp(b).unwrap());
            if sorted.windows(2).any(|w| w[0] == w[1]) {
                return Err((f, "a value repeats".into()));
            }
            if p.path.trim().is_empty() || p.path.contains('=') {
                return Err((
                    format!("parameters.{i}.path"),
                    format!("`{}` is not a field path", p.path),
                ));
            }
            for (j, t) in p.with.iter().enumerate() {
                if t.path.trim().is_empty() || t.path.contains('=') {
                    return Err((
                        format!("parameters.{i}.with.{j}.path"),
                        format!("`{}` is not a field path", t.path),
                    ));
                }
                if t.values.len() != p.values.len() {
                    return Err((
                        format!("parameters.{i}.with.{j}.values"),
                        format!(
                            "{} values given; one for each of the parameter's {} values is needed",
                            t.values.len(),
                            p.values.len()
                        ),
                    ));
                }
                if let Some(v) = t.values.iter().find(|v| !v.is_finite()) {
                    return Err((
                        format!("parameters.{i}.with.{j}.values"),
                        format!("{v} is not finite"),
                    ));
                }
            }
        }
        if self.seeds.is_empty() {
            return Err(("seeds".into(), "at least one seed is needed".into()));
        }
        let mut s = self.seeds.clone();
        s.sort();
        if s.windows(2).any(|w| w[0] == w[1]) {
            return Err(("seeds".into(), "a seed repeats".into()));
        }
        Ok(())
    }

    pub fn name(&self) -> &str {
        self.name.as_deref().unwrap_or("sweep")
    }

    /// Every run, in the sweep's order.
    pub fn expand(&self) -> Vec<RunSpec> {
        let p0 = &self.parameters[0];
        // Value indices of each run, the first parameter outermost.
        let combos: Vec<Vec<usize>> = match self.parameters.get(1) {
            None => (0..p0.values.len()).map(|a| vec![a]).collect(),
            Some(p1) => (0..p0.values.len())
                .flat_map(|a| (0..p1.values.len()).map(move |b| vec![a, b]))
                .collect(),
        };
        let short = self.short_names();
        let mut runs = Vec::new();
        for at in combos {
            let values: Vec<f64> = self
                .parameters
                .iter()
                .zip(&at)
                .map(|(p, &k)| p.values[k])
                .collect();
            for &seed in &self.seeds {
                let mut sets = self.set.clone();
                for (p, &k) in self.parameters.iter().zip(&at) {
                    let v = p.values[k];
                    for path in std::iter::once(&p.path).chain(&p.also) {
                        sets.push(format!("{path}={}", toml_number(v)));
                    }
                    for t in &p.with {
                        sets.push(format!("{}={}", t.path, toml_number(t.values[k])));
                    }
                }
                sets.push(format!("simulation.seed={seed}"));
                let key = run_key(&short, &values, seed);
                runs.push(RunSpec {
                    index: runs.len(),
                    key,
                    values: values.clone(),
                    seed,
                    sets,
                });
            }
        }
        runs
    }

    fn short_names(&self) -> Vec<String> {
        let paths: Vec<&str> = self.parameters.iter().map(|p| p.path.as_str()).collect();
        short_names(&paths)
    }
}

/// The names of the fields in run keys: the last segment of each path, or the whole path
/// (dots as `-`) when two fields share it.
pub fn short_names(paths: &[&str]) -> Vec<String> {
    let last: Vec<&str> = paths
        .iter()
        .map(|p| p.rsplit('.').next().unwrap_or(p))
        .collect();
    let clash = last.len() == 2 && last[0] == last[1];
    paths
        .iter()
        .zip(&last)
        .map(|(p, l)| {
            if clash {
                p.replace('.', "-")
            } else {
                l.to_string()
            }
        })
        .collect()
}

/// A run's folder name: `name=value_` for each field (`short_names`), then `seed=N`.
pub fn run_key(names: &[String], values: &[f64], seed: u64) -> String {
    let mut key = String::new();
    for (name, v) in names.iter().zip(values) {
        key += &format!("{name}={}_", toml_number(*v));
    }
    key + &format!("seed={seed}")
}

/// A number as TOML writes it (integers keep a `.0` off: `3`, `0.35`, `0.005`, `1e-9`).
pub fn toml_number(v: f64) -> String {
    if v == v.trunc() && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        format!("{v}")
    }
}

/// `K/N` with 1 <= K <= N.
pub fn parse_shard(s: &str) -> anyhow::Result<(usize, usize)> {
    let bad = || anyhow::anyhow!("--shard {s}: expected K/N with 1 <= K <= N (e.g. 2/8)");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let k: usize = k.trim().parse().map_err(|_| bad())?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    if n == 0 || k == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

/// The runs of shard `K/N`: every N-th from the (K-1)-th.
pub fn shard(runs: &[RunSpec], shard: Option<(usize, usize)>) -> Vec<RunSpec> {
    match shard {
        None => runs.to_vec(),
        Some((k, n)) => runs
            .iter()
            .filter(|r| r.index % n == k - 1)
            .cloned()
            .collect(),
    }
}

/// The expanded sweep, kept as `sweep.json` in the output folder.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct Plan {
    pub sweep: Sweep,
    pub runs: Vec<RunSpec>,
}
