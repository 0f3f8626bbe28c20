//! `repose calibrate`: its arguments and what it prints.

use std::path::PathBuf;

use anyhow::{bail, Context as _};
use clap::{Args, ValueEnum};

use super::{PictureArgs, RunsArgs, SceneArgs};
use crate::calibrate::{self, Calibration, Target, Varied};
use crate::sweep;

/// Seeds a probe at most.
use crate::sweep::MAX_SEEDS;

/// Which angle of a run a target angle is compared with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Estimate {
    /// The equal-area angle (result.json's angle_deg).
    EqualArea,
    /// The flanks' profile fits (angle_profile_deg).
    Profile,
}

impl Estimate {
    fn field(self) -> &'static str {
        match self {
            Estimate::EqualArea => "angle_deg",
            Estimate::Profile => "angle_profile_deg",
        }
    }
}

#[derive(Args, Debug)]
pub struct CalibrateArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// The angle of repose to meet, deg (compared with --estimate's angle); with --test,
    /// one a test, in order (a drum's is its dynamic angle).
    #[arg(long)]
    pub target_angle: Vec<f64>,
    /// A test scene the calibration runs (instead of SCENE), each with its --target-angle
    /// in order: `--test heap.toml --target-angle 38 --test drum.toml --target-angle 42`
    /// with two --vary (docs/drum.md).
    #[arg(long = "test")]
    pub tests: Vec<PathBuf>,
    /// A photograph of the lab's heap: the target is its measured angle (with --base-mm,
    /// and --pixel-mm, --invert, --threshold as for `repose measure`).
    #[arg(long)]
    pub photo: Option<PathBuf>,
    /// The photo's base diameter, mm.
    #[arg(long)]
    pub base_mm: Option<f64>,
    /// The photo's --pixel-mm, --invert and --threshold, as for `repose measure`.
    #[command(flatten)]
    pub picture: PictureArgs,
    /// The standard uncertainty of the target angle, deg (e.g. the lab repeats' sd over the
    /// root of their count): carried into the answer's uncertainty. One for every target
    /// angle, or one each in order (with --test). Default 0.
    #[arg(long)]
    pub target_sd: Vec<f64>,
    /// Any number of result.json to meet, FIELD=VALUE (e.g. particles_final=140); with two
    /// --vary, two targets.
    #[arg(long = "target", value_name = "FIELD=VALUE")]
    pub targets: Vec<String>,
    /// Which angle --target-angle and --photo mean.
    #[arg(long, value_enum, default_value_t = Estimate::EqualArea)]
    pub estimate: Estimate,
    /// The scene field to vary (as for --set); twice for two fields against two targets.
    /// `A,B,...`: the fields after the first are tied to it, set to its value in every run
    /// (e.g. the wall's friction with the particle's, for one material).
    #[arg(long, required = true)]
    pub vary: Vec<String>,
    /// LO..HI for each --vary, in order (negative ends too: --range -0.5..0.5).
    #[arg(long, required = true, allow_hyphen_values = true)]
    pub range: Vec<String>,
    /// Fill seeds per probe (1..=N).
    #[arg(long, default_value_t = 3)]
    pub seeds: u64,
    /// Runs at most (probes x seeds).
    #[arg(long, default_value_t = 60)]
    pub max_runs: usize,
    /// Output folder. Default: renders/calibrate-<scene stem>/
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub runs: RunsArgs,
    /// Keep the scene's stills and video (a calibration renders only its silhouettes).
    #[arg(long)]
    pub pictures: bool,
    /// A test to predict once converged: the scene run at the answer over the seeds, and a
    /// tenth of each range either side for its local slope; its angle printed with the
    /// answer's uncertainty carried through that slope (prediction.json). Repeatable.
    #[arg(long)]
    pub predict: Vec<PathBuf>,
    /// Write the calibrated materials for use elsewhere, once converged: `toml` (the
    /// scene's `[materials]` tables, material.toml) or `liggghts` (a `fix property/global`
    /// block for the same contact model, material.liggghts); repeatable.
    #[arg(long, value_enum)]
    pub emit: Vec<Emit>,
}

/// A calibrated material's file for another use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Emit {
    /// The `[materials]` tables of the scene at the answer (material.toml).
    Toml,
    /// A LIGGGHTS 3.8 `fix property/global` block (material.liggghts).
    Liggghts,
}

/// The calibrated materials written into `out` as `emit` asks: the scene at the answer.
fn emit_materials(
    c: &Calibration,
    value: &[f64],
    emit: &[Emit],
    out: &std::path::Path,
) -> anyhow::Result<Vec<PathBuf>> {
    let mut sets = c.sets.clone();
    sets.extend(c.varied_sets(value));
    let (scene, params) = crate::scene::load(&c.scene, &sets)?;
    let origin = format!("{} calibrated: {}", c.scene.display(), sets.join(" "));
    let mut written = Vec::new();
    for e in emit {
        let (name, text) = match e {
            Emit::Toml => {
                #[derive(serde::Serialize)]
                struct Materials<'a> {
                    materials: &'a std::collections::BTreeMap<String, crate::scene::Material>,
                }
                let t = toml::to_string_pretty(&Materials {
                    materials: &scene.materials,
                })?;
                ("material.toml", format!("# repose: {origin}\n{t}"))
            }
            Emit::Liggghts => (
                "material.liggghts",
                crate::output::liggghts::property_block(&params, &origin),
            ),
        };
        let path = out.join(name);
        crate::output::write_atomic(&path, text.as_bytes())?;
        written.push(path);
    }
    Ok(written)
}

/// `LO..HI`.
fn parse_range(s: &str) -> anyhow::Result<(f64, f64)> {
    let bad = || anyhow::anyhow!("--range {s}: expected LO..HI (e.g. 0.1..1)");
    let (lo, hi) = s.split_once("..").ok_or_else(bad)?;
    Ok((
        lo.trim().parse().map_err(|_| bad())?,
        hi.trim().parse().map_err(|_| bad())?,
    ))
}

/// A photo's overlay, written once the calibration is found sound.
struct Overlay {
    path: PathBuf,
    img: crate::image::Rgba,
}

fn targets(
    a: &CalibrateArgs,
    out: &std::path::Path,
) -> anyhow::Result<(Vec<Target>, Option<Overlay>)> {
    let angles = a.target_angle.len() + usize::from(a.photo.is_some());
    for &sd in &a.target_sd {
        anyhow::ensure!(
            sd.is_finite() && sd >= 0.0,
            "--target-sd {sd}: a standard uncertainty in deg, finite and >= 0"
        );
    }
    anyhow::ensure!(
        a.target_sd.is_empty() || angles > 0,
        "--target-sd is the uncertainty of --target-angle or --photo's angle; a --target \
         FIELD=VALUE takes none"
    );
    anyhow::ensure!(
        a.target_sd.len() <= 1 || a.target_sd.len() == angles,
        "{} --target-sd for {angles} target angles: give one for all, or one each in order",
        a.target_sd.len()
    );
    // The k-th target angle's variance (the photo's is the first).
    let var = |k: usize| {
        let sd = a.target_sd.get(k).or(a.target_sd.first()).unwrap_or(&0.0);
        sd * sd
    };
    let mut t = Vec::new();
    if a.tests.is_empty() {
        anyhow::ensure!(
            angles <= 1,
            "{angles} target angles of one scene (--target-angle, --photo): give one, or each \
             with its --test SCENE"
        );
    } else {
        anyhow::ensure!(
            a.tests.len() == angles,
            "{} --test and {angles} target angles: each test with its --target-angle, in \
             order (a --photo is the first test's)",
            a.tests.len()
        );
    }
    let mut overlay = None;
    if let Some(photo) = &a.photo {
        let (mut target, o) = photo_target(a, photo, out)?;
        target.var = var(0);
        t.push(target);
        overlay = Some(o);
    }
    for &deg in &a.target_angle {
        let k = t.len();
        t.push(Target {
            field: a.estimate.field().into(),
            value: deg,
            var: var(k),
            from: "given".into(),
            // The first test is the calibration's scene.
            scene: a.tests.get(k).filter(|_| k > 0).cloned(),
        });
    }
    if a.photo.is_none()
        && (a.base_mm.is_some()
            || a.picture.pixel_mm.is_some()
            || a.picture.invert
            || a.picture.threshold.is_some())
    {
        bail!("--base-mm, --pixel-mm, --invert and --threshold are the photo's: give --photo IMG");
    }
    for s in &a.targets {
        let (f, v) = s
            .split_once('=')
            .with_context(|| format!("--target {s}: expected FIELD=VALUE (e.g. angle_deg=35)"))?;
        let value = v
            .trim()
            .parse()
            .map_err(|_| anyhow::anyhow!("--target {s}: `{v}` is not a number"))?;
        t.push(Target {
            field: f.trim().into(),
            value,
            var: 0.0,
            scene: None,
            from: "given".into(),
        });
    }
    Ok((t, overlay))
}

/// The photo's measured angle; its overlay goes to `<out>/<photo stem>.measured.png`.
fn photo_target(
    a: &CalibrateArgs,
    photo: &std::path::Path,
    out: &std::path::Path,
) -> anyhow::Result<(Target, Overlay)> {
    let base = a
        .base_mm
        .context("--photo needs --base-mm (the base diameter in the photo)")?;
    let measured = super::measure::measure_picture(photo, &a.picture, base)
        .with_context(|| format!("measuring {}", photo.display()))?;
    let m = measured
        .measurement
        .as_ref()
        .context("the photo gave no measurement")?;
    let value = match a.estimate {
        Estimate::EqualArea => m.angle_deg,
        Estimate::Profile => m.angle_profile_deg.unwrap_or(f64::NAN),
    };
    anyhow::ensure!(
        value.is_finite(),
        "{}: no {} angle measured",
        photo.display(),
        a.estimate.field()
    );
    let stem = photo.file_stem().unwrap_or_default().to_string_lossy();
    let path = out.join(format!("{stem}.measured.png"));
    let img = super::measure::overlay(&measured)?;
    eprintln!("photo            {}: {value:.3} deg", photo.display());
    Ok((
        Target {
            field: a.estimate.field().into(),
            value,
            var: 0.0,
            from: format!("photo {}", photo.display()),
            scene: None,
        },
        Overlay { path, img },
    ))
}

pub fn calibrate_cmd(a: CalibrateArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        a.vary.len() == a.range.len(),
        "{} --vary and {} --range: one range for each varied field, in order",
        a.vary.len(),
        a.range.len()
    );
    anyhow::ensure!(
        (2..=MAX_SEEDS).contains(&a.seeds),
        "--seeds {}: 2 to {MAX_SEEDS} (their spread is the noise the search stops at)",
        a.seeds
    );
    let out = out_dir(&a);
    let vary = a
        .vary
        .iter()
        .zip(&a.range)
        .map(|(p, r)| {
            let (lo, hi) = parse_range(r)?;
            let mut fields = p.split(',').map(|f| f.trim().to_string());
            let path = fields.next().unwrap_or_default();
            let also: Vec<String> = fields.collect();
            anyhow::ensure!(
                !path.is_empty() && also.iter().all(|f| !f.is_empty()),
                "--vary {p}: a field, or fields tied to the first as A,B (no empty names)"
            );
            Ok(Varied { path, also, lo, hi })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let c = Calibration {
        scene: a.tests.first().unwrap_or(&a.scene.scene).clone(),
        sets: a.scene.sets.clone(),
        vary,
        targets: Vec::new(),
        seeds: (1..=a.seeds).collect(),
        max_runs: a.max_runs,
        pictures: a.pictures,
    };
    let (targets, overlay) = targets(&a, &out)?;
    let c = Calibration { targets, ..c };
    let jobs = a.runs.jobs()?;
    let opts = sweep::SweepOptions {
        out_dir: out.clone(),
        backend: a.runs.backend.into(),
        jobs,
        threads_per_job: a.runs.threads_per_job,
        shard: None,
        progress: !a.runs.quiet,
        retry_failed: false,
        no_cost_limit: a.runs.no_cost_limit,
        batch: 1,
    };
    // Nothing is written before the question is found sound (and the folder free).
    for scene in &a.predict {
        calibrate::predict::check(&c, scene, &opts)?;
    }
    calibrate::prepare(&c, &opts)?;
    if let Some(o) = overlay {
        crate::image::write_png(&o.path, &o.img)?;
        eprintln!("overlay          {}", o.path.display());
    }
    eprintln!(
        "repose calibrate: {} -> {}, {} seeds a probe, at most {} runs, {jobs} at once",
        c.scene.display(),
        out.display(),
        c.seeds.len(),
        c.max_runs
    );
    let start = std::time::Instant::now();
    let o = calibrate::calibrate(&c, &opts, &mut |line| eprintln!("{line}"))?;
    report(&c, &a, &o, &out, start)?;
    predictions(&c, &a, &o.answer, &opts)
}

/// `--predict`: each test run at a converged answer and its angle printed with the
/// answer's uncertainty carried into it; prediction.json written whole.
fn predictions(
    c: &Calibration,
    a: &CalibrateArgs,
    answer: &calibrate::Answer,
    opts: &sweep::SweepOptions,
) -> anyhow::Result<()> {
    if a.predict.is_empty() {
        return Ok(());
    }
    if !answer.converged {
        println!("{:<16} not run: the search did not converge", "predicted");
        return Ok(());
    }
    let mut all = Vec::new();
    for scene in &a.predict {
        let p = calibrate::predict::predict(c, answer, scene, opts, &mut |l| eprintln!("{l}"))?;
        let through: Vec<String> = p
            .slopes
            .iter()
            .map(|s| format!("{:.2} +- {:.2} per unit of {}", s.per_unit, s.se, s.field))
            .collect();
        println!(
            "{:<16} {} {} = {:.3} +- {:.3} (standard; 95%: {:.3} to {:.3}): the seeds {:.3}, \
             the answer's uncertainty {:.3} through {}",
            "predicted",
            p.scene.display(),
            p.field,
            p.value,
            p.standard_uncertainty,
            p.interval_95[0],
            p.interval_95[1],
            p.seed_se,
            p.from_answer,
            through.join(", ")
        );
        all.push(p);
    }
    let path = opts.out_dir.join("prediction.json");
    crate::output::write_json(&path, &all)?;
    println!("{:<16} {}", "prediction", path.display());
    Ok(())
}

/// What a finished calibration prints (and `--emit` writes).
fn report(
    c: &Calibration,
    a: &CalibrateArgs,
    o: &calibrate::Outcome,
    out: &std::path::Path,
    start: std::time::Instant,
) -> anyhow::Result<()> {
    let ans = &o.answer;
    for (i, v) in c.vary.iter().enumerate() {
        let [lo, hi] = ans.interval_95[i];
        println!(
            "{:<16} {} = {:.5} +- {:.5} (standard uncertainty; 95%: {:.5} to {:.5})",
            "answer", v.path, ans.value[i], ans.standard_uncertainty[i], lo, hi
        );
    }
    if let Some(l) = &ans.line {
        println!(
            "{:<16} {:.3} per unit (+- {:.3}); one heap strays {:.3} ({:.5} of the field) from the mean",
            "local slope", l.slope, l.slope_se, l.seed_sd, l.seed_sd_as_parameter
        );
        if l.crossings > 1 {
            println!("{:<16} the probes cross the target {} times: the response is not monotonic within the noise", "warning", l.crossings);
        }
    }
    println!(
        "{:<16} {} ({})",
        "converged",
        if ans.converged { "yes" } else { "NO" },
        ans.stop
    );
    println!(
        "{:<16} {} probes, {} runs ({} run now), {:.0} s",
        "runs",
        o.probes.len(),
        o.runs,
        o.ran,
        start.elapsed().as_secs_f64()
    );
    if !a.emit.is_empty() {
        if ans.converged {
            for path in emit_materials(c, &ans.value, &a.emit, out)? {
                println!("{:<16} {}", "material", path.display());
            }
        } else {
            println!(
                "{:<16} not written: the search did not converge",
                "material"
            );
        }
    }
    println!(
        "{:<16} {}",
        "calibration",
        out.join("calibration.json").display()
    );
    println!("{:<16} {}", "chart", out.join("calibration.png").display());
    Ok(())
}

/// The calibration's folder: `--out`, else renders/calibrate-<the first test's stem>/.
pub fn out_dir(a: &CalibrateArgs) -> PathBuf {
    let stem = a
        .tests
        .first()
        .unwrap_or(&a.scene.scene)
        .file_stem()
        .unwrap_or_default()
        .to_string_lossy()
        .into_owned();
    a.out
        .clone()
        .unwrap_or_else(|| PathBuf::from("renders").join(format!("calibrate-{stem}")))
}
