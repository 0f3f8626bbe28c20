//! Command-line definitions (clap) only.

pub mod app;
pub mod bench;
pub mod calibrate;
pub mod drum;
pub mod folders;
pub mod measure;

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

/// repose: DEM simulation of granular heaps and their angle of repose.
///
/// With no command, runs scenes/paper-default.toml into renders/paper-default/.
#[derive(Parser, Debug)]
#[command(version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run a scene: fill, settle, release, run off, settle, measure.
    Run(RunArgs),
    /// Validate a scene and print its derived constants (time step, Rayleigh time).
    Check(SceneArgs),
    /// Measure the angle of repose of any binarised image (a photograph of a heap included).
    Measure(MeasureArgs),
    /// Measure a drum's dynamic angle on another code's frames (LAMMPS or LIGGGHTS `dump
    /// custom` files of x y z radius), as `repose run` measures its own.
    MeasureDrum(drum::MeasureDrumArgs),
    /// Particle-steps per second at 1 and all threads: the settled column, 20k and 200k boxes.
    Bench(BenchArgs),
    /// Render a checkpoint written by a run: one view into one PNG.
    Render(RenderArgs),
    /// Write a checkpoint written by a run as ParaView files (VTK XML and a .pvd).
    Export(ExportArgs),
    /// Run (or resume) a parameter sweep: runs in parallel, results.csv and results.json.
    Sweep(SweepArgs),
    /// Speed against accuracy: the scene over fill seeds against variants that change one
    /// knob (time step, Young's modulus, settle criteria, backend, neighbour skin, heap and
    /// particle size, pixel, azimuths), with the table, the charts and verdicts.
    Tradeoff(TradeoffArgs),
    /// The stability envelope: a sweep of the time step (as a fraction of the Rayleigh time)
    /// by Young's modulus (scenes/sweeps/envelope.toml) as regions against a tradeoff's
    /// reference runs, with the predicted limit.
    Envelope(EnvelopeArgs),
    /// Find the value of a scene field (or two) whose seed-mean angle (or any result) meets a
    /// target: a given angle, or a photo's measured one.
    Calibrate(Box<calibrate::CalibrateArgs>),
    /// Join the output folders of sweep shards into one.
    Merge(MergeArgs),
    /// The study reproduced: tables, charts and findings from sweep and run folders.
    Report(ReportArgs),
    /// The GPU adapter, its backend and the limits that matter.
    Info,
}

#[derive(Args, Debug)]
pub struct ExportArgs {
    /// A checkpoint_<stage>.json written by `repose run`.
    pub checkpoint: PathBuf,
    /// The folder of the ParaView files (particles, contacts, walls and run.pvd).
    #[arg(long)]
    pub vtk: PathBuf,
    /// The scene of the run. Default: scene.toml beside the checkpoint (written by the run).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Write it even when the scene's physics or geometry is not the checkpoint's.
    #[arg(long)]
    pub other_scene: bool,
}

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// A checkpoint_<stage>.json written by `repose run`.
    pub checkpoint: PathBuf,
    /// shaded, force_chains, temperature, base_stress or silhouette.
    #[arg(long, default_value = "shaded")]
    pub view: String,
    /// Camera azimuth (the silhouette's azimuth for --view silhouette), degrees. Default:
    /// the scene's.
    #[arg(long)]
    pub azimuth: Option<f64>,
    /// Picture size WIDTHxHEIGHT in pixels. Default: the scene's still size.
    #[arg(long)]
    pub size: Option<String>,
    /// The scene of the run. Default: scene.toml beside the checkpoint (written by the run).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Override a scene field for this picture, e.g. `render.colour_by=speed` (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub sets: Vec<String>,
    /// The PNG to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Render even when the scene's physics or geometry is not the checkpoint's (the
    /// differences are printed).
    #[arg(long)]
    pub other_scene: bool,
}

#[derive(Args, Debug)]
pub struct TradeoffArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Fill seeds of every variant (1..=N).
    #[arg(long, default_value_t = 5)]
    pub seeds: u64,
    /// Knobs, each a variant set: dt (the time step, as a fraction of the Rayleigh time),
    /// modulus (Young's modulus softened, the step at the same fraction of the Rayleigh time),
    /// settle (every settle stage's still speed x2, x5, x10), hold (every settle stage's hold
    /// time x0.5, x0.25), backend (the reference's scene on the GPU; needs --backend cpu and
    /// an adapter), skin (the neighbour skin: speed only), heap_size (base and cylinder
    /// x1.5-x4, the fill's count with the base's area), particle_size (the particles
    /// coarse-grained: diameter x0.5-x2, the count over its cube), pixel (the silhouette pixel,
    /// 0.025-1 mm) and azimuths (1-16 views): these two measure the reference's final states
    /// again, no new runs, once the reference is finished. A folder's tradeoff may gain knobs
    /// later.
    #[arg(long, default_value = "dt,modulus,skin")]
    pub knobs: String,
    /// Output folder. Default: renders/tradeoff-<scene name>/
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Runs at once (one solver thread each). Default: the cores.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Run only shard K of N of every variant set (as `repose sweep --shard`); the report
    /// is written from the runs finished so far.
    #[arg(long)]
    pub shard: Option<String>,
    /// Up to K runs of a variant set as one batch (as `repose sweep --batch`): their speed
    /// is then each run's share of its batch.
    #[arg(long, default_value_t = 1)]
    pub batch: usize,
    #[arg(long, value_enum, default_value_t = Backend::Cpu)]
    pub backend: Backend,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Args, Debug)]
pub struct EnvelopeArgs {
    /// The sweep's output folder (`repose sweep scenes/sweeps/envelope.toml`).
    pub sweep_dir: PathBuf,
    /// The reference runs: a tradeoff's `reference/` folder of the same scene.
    #[arg(long)]
    pub reference: PathBuf,
    /// Where to write index.md, envelope.{json,csv,png}. Default: the sweep folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct SweepArgs {
    /// A sweep file (scenes/sweeps/*.toml).
    pub sweep: PathBuf,
    /// Output folder. Default: renders/<sweep name>/
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub runs: RunsArgs,
    /// Run only shard K of N (every N-th run from the K-th, 1 <= K <= N), e.g. for a Slurm
    /// array job: --shard $((SLURM_ARRAY_TASK_ID + 1))/$SLURM_ARRAY_TASK_COUNT
    #[arg(long)]
    pub shard: Option<String>,
    /// Run again the runs that failed before (otherwise a failure is kept as a result).
    #[arg(long)]
    pub retry_failed: bool,
    /// Run up to K runs together as one batch: runs that share their stages, time step,
    /// physics switches, walls and backend. On the CPU each heap's stages on one solver
    /// thread, the results those of the runs alone bit for bit; on the GPU the heaps side
    /// by side in one solver's domain, the seed-mean angle that of the runs alone within
    /// the seed noise (docs/sweeps.md).
    #[arg(long, default_value_t = 1)]
    pub batch: usize,
}

/// How many runs at once and how: what `repose sweep` and `repose calibrate` share.
#[derive(Args, Debug)]
pub struct RunsArgs {
    /// Runs at once. Default: the cores divided by --threads-per-job.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Solver threads of each run (results do not depend on it).
    #[arg(long, default_value_t = 1)]
    pub threads_per_job: usize,
    #[arg(long, value_enum, default_value_t = Backend::Cpu)]
    pub backend: Backend,
    /// Start runs past the cost limits (an estimated 7 days or 64 GiB a run; `repose check`
    /// prints a scene's estimate).
    #[arg(long)]
    pub no_cost_limit: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

impl RunsArgs {
    /// Runs at once: `--jobs`, or the cores over `--threads-per-job`; both at least 1.
    pub fn jobs(&self) -> anyhow::Result<usize> {
        anyhow::ensure!(
            self.threads_per_job >= 1,
            "--threads-per-job must be at least 1"
        );
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let jobs = self.jobs.unwrap_or((cores / self.threads_per_job).max(1));
        anyhow::ensure!(jobs >= 1, "--jobs must be at least 1");
        Ok(jobs)
    }
}

#[derive(Args, Debug)]
pub struct ReportArgs {
    /// Sweep folders (renders/<sweep>/), run folders, or folders of runs (renders/seeds/).
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Where index.md and its PNGs go.
    #[arg(long, default_value = "renders/report")]
    pub out: PathBuf,
}

#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The shards' output folders.
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
    /// The merged folder (may be one of the shards).
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Backend {
    /// The rayon/f64 reference solver.
    Cpu,
    /// The wgpu/WGSL solver (Vulkan; lavapipe on machines without a GPU).
    Gpu,
    /// The GPU when an adapter exists, else the CPU (with a note).
    Auto,
}

impl From<Backend> for crate::run::Backend {
    fn from(b: Backend) -> Self {
        match b {
            Backend::Cpu => crate::run::Backend::Cpu,
            Backend::Gpu => crate::run::Backend::Gpu,
            Backend::Auto => crate::run::Backend::Auto,
        }
    }
}

#[derive(Args, Debug)]
pub struct SceneArgs {
    /// Scene file (TOML).
    #[arg(default_value = "scenes/paper-default.toml")]
    pub scene: PathBuf,
    /// Override any scene field: --set materials.particle.sliding_friction=1.0
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub sets: Vec<String>,
}

#[derive(Args, Debug)]
pub struct RunArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    #[arg(long, value_enum, default_value_t = Backend::Cpu)]
    pub backend: Backend,
    /// Output folder. Default: renders/<scene file stem>/
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Start even when the cost estimate (`repose check`) passes its limits: 7 days on the
    /// CPU or 64 GiB.
    #[arg(long)]
    pub no_cost_limit: bool,
}

#[derive(Args, Debug)]
#[command(after_long_help = MEASURE_HELP)]
pub struct MeasureArgs {
    /// A picture (PNG, JPEG, TIFF, WebP, BMP) of a heap on its base, seen from the side: a
    /// photograph, or a two-valued silhouette.
    pub image: PathBuf,
    /// Base diameter, mm (at most 100 m).
    #[arg(long, allow_negative_numbers = true)]
    pub base_mm: f64,
    #[command(flatten)]
    pub picture: PictureArgs,
    /// The picture with what was measured drawn on it (the heap's outline, the base line,
    /// the foot, the equal-area triangle, the profile fits, the checks). Default:
    /// <image stem>.measured.png beside the image; never the input itself.
    #[arg(long)]
    pub overlay: Option<PathBuf>,
}

/// What `repose measure --help` says of a good photograph and of the checks.
const MEASURE_HELP: &str = "\
A good photograph: the heap seen from the side, the camera at the base's height (a camera
looking down shows the base as an ellipse; up to 12 deg it is measured and corrected, under
a named warning past 3 deg), the whole heap in the frame with ground on both sides, above
and below it, a ground that contrasts with the heap (a plain wall, a table band below is
fine; a table of the heap's own tone hides its foot, and its edge is taken as the base),
sharp focus. The heap is found as a region against the ground modelled from the frame's
border, its outline placed between the local heap and ground levels.

The checks (in the JSON on stdout, each with its value and limits, and on the overlay):
the body rests on the base line, its foot spans the base (with --pixel-mm or a plate), its
top is over the base's middle, its flanks fall monotonically and alike, the equal-area and
profile angles agree as a heap's do, the camera is near level, the contrast is enough, the
heap is enough pixels across and has a height, a thin band under the heap is its foot or a
plate (told apart by where the flank lines meet it, by the picture's blur and by which
reading the two estimates agree on, else warned), a foot standing out on one side past the
base's end, or a bump on one lower flank above a foot that spans the base (a shadow of the
heap's tone: cut to the other side's mirror, warned; --pixel-mm needed). The JSON's base
says what the heap was measured over (foot, plate, table_edge, ellipse or given).
The JSON's angle_uncertainty_deg is the equal-area angle's error bar: its change for a base
line one row off (past 0.5 deg, under about 140 px of base radius, a warning; past 2 deg
refused). Refused (exit 1, the reason on stderr and in the JSON, the overlay written): no
heap, a body
cut by the top or a side edge or reaching the bottom edge, two large bodies, a speck, a
failed hard check (flanks over 4 deg apart, the two estimates over 1.5 deg apart, a foot
outside 0.85-1.15 of the base, no height over the base). A soft check that fails gives the angle with status \"measured with warnings\" and
confidence \"low\". For a hard picture: --roi x0,y0,x1,y1 (look only there), --heap-point
x,y (a pixel inside the heap), --base-row (the base line).";

/// How a picture is read and scaled: what `repose measure` and `repose calibrate --photo`
/// share.
#[derive(Args, Debug, Clone)]
pub struct PictureArgs {
    /// Pixel edge, mm (at most 1000). Default: the base diameter over the width of the base
    /// found in the picture (the plate under the heap, else the heap's foot).
    #[arg(long, allow_negative_numbers = true)]
    pub pixel_mm: Option<f64>,
    /// The heap is dark on a bright background (default: found from the picture).
    #[arg(long)]
    pub invert: bool,
    /// Luminance threshold (0-255) between background and heap: a global split instead of
    /// the segmentation. Default: 127 for a two-valued picture, a segmentation for a
    /// photograph.
    #[arg(long)]
    pub threshold: Option<u8>,
    /// Row of the base surface (pixels below it are ignored). Default: found (the heap's
    /// bottom, the plate under it, or the base ellipse's centre line).
    #[arg(long)]
    pub base_row: Option<usize>,
    /// Column of the base centre. Default: the middle of the heap's foot (or its plate).
    #[arg(long, allow_negative_numbers = true)]
    pub centre_col: Option<f64>,
    /// Look only at this rectangle, pixels: x0,y0,x1,y1 (x1 and y1 excluded).
    #[arg(long, value_parser = pixels::<4>)]
    pub roi: Option<[usize; 4]>,
    /// A pixel inside the heap, x,y: the body under it is the heap (even beside a second
    /// body of its size).
    #[arg(long, value_parser = pixels::<2>)]
    pub heap_point: Option<[usize; 2]>,
}

/// `N` pixel coordinates written `a,b,...` (whole numbers >= 0).
fn pixels<const N: usize>(s: &str) -> Result<[usize; N], String> {
    let v: Vec<&str> = s.split(',').map(str::trim).collect();
    let bad = || format!("{s:?}: want {N} whole pixel numbers >= 0 separated by commas");
    if v.len() != N {
        return Err(bad());
    }
    let mut out = [0; N];
    for (o, x) in out.iter_mut().zip(v) {
        *o = x.parse().map_err(|_| bad())?;
    }
    Ok(out)
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// cpu, gpu, or both side by side (`auto`).
    #[arg(long, value_enum, default_value_t = Backend::Cpu)]
    pub backend: Backend,
    /// Cases: `column` (the paper-default heap's settled column, 1,500), `box-20k`,
    /// `box-200k` (packings settling in a box); `--cases ""` for none (with `--batch`).
    #[arg(long, value_delimiter = ',', default_value = "column,box-20k,box-200k")]
    pub cases: Vec<String>,
    /// Box packings of these sizes besides the cases, e.g. 2000,1000000.
    #[arg(long, value_delimiter = ',')]
    pub sizes: Vec<usize>,
    /// Batches of this many copies of the settled column besides the cases, e.g.
    /// 1,4,16,64: on the GPU one solver over one domain, on the CPU one thread a copy.
    #[arg(long, value_delimiter = ',')]
    pub batch: Vec<usize>,
    /// Repeats per case and thread count, in rounds that run every thread count once (the
    /// median is reported; the parallel efficiency is the median of the rounds' ratios).
    #[arg(long, default_value_t = 5)]
    pub repeats: usize,
    /// Timed steps per repeat of the column (scaled down for larger cases).
    #[arg(long, default_value_t = 1000)]
    pub steps: u64,
    /// CPU thread counts, each case run at each (default: 1 and all cores); the table gives
    /// the parallel efficiency against the 1-thread rate.
    #[arg(long, value_delimiter = ',')]
    pub threads: Vec<usize>,
    /// Also time the renderer (needs a Vulkan adapter): its table goes to render.json.
    #[arg(long)]
    pub render: bool,
    /// Where to write the JSON table.
    #[arg(long, default_value = "renders/bench/bench.json")]
    pub out: PathBuf,
}
