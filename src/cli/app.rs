//! What each command does.

use std::path::{Path, PathBuf};

use anyhow::Context;

use super::bench;
use crate::cli::{
    BenchArgs, Cli, Command, EnvelopeArgs, ExportArgs, MergeArgs, RenderArgs, RunArgs, SceneArgs,
    SweepArgs, TradeoffArgs,
};
use crate::scene::ViewKind;
use crate::{measure, output, render, run, scene, sweep, tradeoff};

pub fn main(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        None => run_cmd(RunArgs {
            scene: SceneArgs {
                scene: PathBuf::from("scenes/paper-default.toml"),
                sets: vec![],
            },
            backend: crate::cli::Backend::Cpu,
            out: None,
            threads: None,
            quiet: false,
            no_cost_limit: false,
        }),
        Some(Command::Run(a)) => run_cmd(a),
        Some(Command::Check(a)) => check_cmd(a),
        Some(Command::Measure(a)) => super::measure::measure_cmd(a),
        Some(Command::MeasureDrum(a)) => super::drum::measure_drum_cmd(a),
        Some(Command::Bench(a)) => bench_cmd(a),
        Some(Command::Render(a)) => render_cmd(a),
        Some(Command::Export(a)) => export_cmd(a),
        Some(Command::Sweep(a)) => sweep_cmd(a),
        Some(Command::Tradeoff(a)) => tradeoff_cmd(a),
        Some(Command::Envelope(a)) => envelope_cmd(a),
        Some(Command::Calibrate(a)) => super::calibrate::calibrate_cmd(*a),
        Some(Command::Merge(a)) => merge_cmd(a),
        Some(Command::Report(a)) => {
            let index = crate::study::report::report(&a.inputs, &a.out)?;
            println!("report           {}", index.display());
            Ok(())
        }
        Some(Command::Info) => info_cmd(),
    }
}

fn render_cmd(a: RenderArgs) -> anyhow::Result<()> {
    let view = ViewKind::parse(&a.view).with_context(|| {
        let names: Vec<&str> = ViewKind::ALL.iter().map(|v| v.name()).collect();
        format!("--view {}: not one of {}", a.view, names.join(", "))
    })?;
    let size = a.size.as_deref().map(parse_size).transpose()?;
    let cp = output::Checkpoint::load(&a.checkpoint)?;
    let mut params = checkpoint_scene(&a.checkpoint, a.scene.as_deref(), &a.sets)?;
    check_checkpoint_scene(&a.checkpoint, a.other_scene, &cp, &params)?;
    cp.check_whole(&params)
        .map_err(|e| anyhow::anyhow!("checkpoint does not fit the scene: {e}"))?;
    if let Some(az) = a.azimuth {
        if !az.is_finite() {
            anyhow::bail!("--azimuth {az}: must be finite");
        }
        params.render.azimuth_deg = az;
        params.render.silhouette_azimuth_deg = az;
    }
    let (w, h) = size.unwrap_or((params.render.width, params.render.height));
    let studio = render::Studio::new(None, &params)?;
    let pic = studio.picture(view, (w, h), params.render.silhouette_azimuth_deg, &params);
    if view == ViewKind::Silhouette {
        let sil = studio.with_state(render::State::Host(&cp), &params, |ctx, r, p| {
            r.silhouette(ctx, p, pic.azimuth_deg, pic.pixel_m)
        })?;
        measure::write_png(&sil.image, &a.out)?;
    } else {
        let img = studio.render(render::State::Host(&cp), &params, &pic)?;
        crate::image::write_png(&a.out, &img)?;
    }
    println!(
        "{}: {} of {} at t = {:.4} s ({} particles)",
        a.out.display(),
        view.name(),
        a.checkpoint.display(),
        cp.time_s,
        cp.particles.len()
    );
    Ok(())
}

/// The scene of a checkpoint: `scene`, or the run's scene.toml beside it, with `sets`.
fn checkpoint_scene(
    checkpoint: &Path,
    scene: Option<&Path>,
    sets: &[String],
) -> anyhow::Result<crate::scene::SimParams> {
    let path = match scene {
        Some(p) => p.to_path_buf(),
        None => {
            let path = checkpoint
                .parent()
                .unwrap_or(Path::new("."))
                .join("scene.toml");
            if !path.exists() {
                anyhow::bail!(
                    "{} not found (`repose run` writes it beside its checkpoints); name the scene with --scene",
                    path.display()
                );
            }
            path
        }
    };
    Ok(scene::load(&path, sets)?.1)
}

/// `repose export`: one checkpoint as a ParaView frame and its collection.
fn export_cmd(a: ExportArgs) -> anyhow::Result<()> {
    let cp = output::Checkpoint::load(&a.checkpoint)?;
    let params = checkpoint_scene(&a.checkpoint, a.scene.as_deref(), &[])?;
    check_checkpoint_scene(&a.checkpoint, a.other_scene, &cp, &params)?;
    cp.check_whole(&params)
        .map_err(|e| anyhow::anyhow!("checkpoint does not fit the scene: {e}"))?;
    // A folder that holds a series (a run's own vtk/) would lose its frames to this one.
    let pvd = a.vtk.join("run.pvd");
    anyhow::ensure!(
        !pvd.exists(),
        "--vtk {}: holds a ParaView series already ({}), whose frames this export would \
         replace; export into another folder",
        a.vtk.display(),
        pvd.display()
    );
    let mut series = output::vtk::VtkSeries::create(&a.vtk)?;
    series.frame(&cp, &params)?;
    println!(
        "{}: {} particles and {} contacts at t = {:.4} s (open run.pvd in ParaView)",
        a.vtk.display(),
        cp.particles.len(),
        cp.contacts.len(),
        cp.time_s
    );
    Ok(())
}

/// Refuse a scene whose physics or geometry is not the checkpoint's, naming what differs
/// (unless `other_scene`); say so when the checkpoint cannot be checked, or has particles
/// left out as not finite.
fn check_checkpoint_scene(
    checkpoint: &Path,
    other_scene: bool,
    cp: &output::Checkpoint,
    params: &crate::scene::SimParams,
) -> anyhow::Result<()> {
    let name = checkpoint.display();
    match cp.check_scene(params) {
        Ok(true) => {}
        Ok(false) => eprintln!(
            "note: {name} was written before checkpoints carried their scene's hash; not checked against the scene"
        ),
        Err(diff) => {
            let list = diff.join("\n  ");
            let list = format!("(field: the checkpoint's against the scene's)\n  {list}");
            if !other_scene {
                anyhow::bail!(
                    "{name} was not made from this scene: its physics or geometry differ (only the name, [render], [measure] and [output] may):\n  {list}\nrender it with the run's own scene.toml, or pass --other-scene"
                );
            }
            eprintln!("warning: {name} was made from another scene (--other-scene):\n  {list}");
        }
    }
    if !cp.non_finite.is_empty() {
        eprintln!(
            "note: {} particles of {name} were not finite (the blow-up) and are not drawn; their values are in its non_finite list",
            cp.non_finite.len()
        );
    }
    Ok(())
}

fn envelope_cmd(a: EnvelopeArgs) -> anyhow::Result<()> {
    let e = tradeoff::envelope::cells(&a.sweep_dir, &a.reference)?;
    let out = a.out.unwrap_or_else(|| a.sweep_dir.clone());
    for f in tradeoff::envelope::write(&out, &e.cells, &e.predicted, &a.sweep_dir, &a.reference)? {
        println!("{}", f.display());
    }
    Ok(())
}

fn tradeoff_cmd(a: TradeoffArgs) -> anyhow::Result<()> {
    let knobs = tradeoff::Knob::parse_list(&a.knobs)?;
    let shard = a.shard.as_deref().map(sweep::parse_shard).transpose()?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let jobs = a.jobs.unwrap_or(cores);
    anyhow::ensure!(jobs >= 1, "--jobs must be at least 1");
    anyhow::ensure!(a.batch >= 1, "--batch must be at least 1");
    let plan = tradeoff::plan(&a.scene.scene, &a.scene.sets, a.seeds, &knobs)?;
    let out = super::folders::tradeoff_out(&a);
    let runs: usize = plan.sweeps.iter().map(|(_, s)| s.expand().len()).sum();
    eprintln!(
        "repose tradeoff: {} ({} variant sets, {runs} runs{}) -> {}, {jobs} at once",
        a.scene.scene.display(),
        plan.sweeps.len(),
        shard.map_or(String::new(), |(k, m)| format!(", shard {k}/{m}")),
        out.display()
    );
    let sums = tradeoff::run(
        &plan,
        &tradeoff::Options {
            out_dir: out.clone(),
            backend: a.backend.into(),
            jobs,
            shard,
            progress: !a.quiet,
            batch: a.batch,
        },
    )?;
    for (name, s) in &sums {
        println!(
            "{name:<16} {} runs: {} done before, {} run now, {} failed",
            s.runs_in_shard, s.already_done, s.ran, s.failed
        );
    }
    // A shard's report is written from the runs finished so far: none yet while the
    // reference has fewer than two (another shard runs them), which is no failure.
    let finished = tradeoff::analysis::reference_runs(&out)?;
    if shard.is_some() && finished < 2 {
        println!(
            "report           not yet: the reference has {finished} finished runs (a spread \
             needs two; they are another shard's): run the other shards, then this command \
             again without --shard"
        );
        return Ok(());
    }
    let vars = tradeoff::analysis::analyse(&out)?;
    let reference = tradeoff::read_reference(&out)?;
    let w = tradeoff::report::write(&out, &reference, &vars)?;
    for v in &vars {
        let errors: Vec<String> = tradeoff::estimates::of(&reference)
            .iter()
            .map(|k| {
                let e = (k.pick)(v);
                format!("{} {:+6.2} +- {:4.2}", k.name, e.error, e.standard_error)
            })
            .collect();
        println!(
            "{:<9} {:<12} {:>7.1} s  {}  {:?}",
            v.knob,
            format!("{:.4}", v.value),
            v.wall_s,
            errors.join("  "),
            v.verdict
        );
    }
    if let Some(c) = &w.cheapest {
        println!(
            "cheapest within the noise: {} = {:.4} ({:.1} s a run, {:.2}x the reference)",
            c.knob, c.value, c.wall_s, c.speedup
        );
    }
    println!("report           {}", out.join("index.md").display());
    Ok(())
}

fn sweep_cmd(a: SweepArgs) -> anyhow::Result<()> {
    let s = sweep::Sweep::load(&a.sweep)?;
    let shard = a.shard.as_deref().map(sweep::parse_shard).transpose()?;
    let jobs = a.runs.jobs()?;
    anyhow::ensure!(a.batch >= 1, "--batch must be at least 1");
    let out = super::folders::sweep_out(&a, &s);
    let n = s.expand().len();
    eprintln!(
        "repose sweep: {} ({} runs{}) -> {}, {jobs} at once, {} thread(s) each",
        a.sweep.display(),
        n,
        shard.map_or(String::new(), |(k, m)| format!(", shard {k}/{m}")),
        out.display(),
        a.runs.threads_per_job
    );
    let sum = sweep::run_sweep(
        &s,
        &sweep::SweepOptions {
            out_dir: out.clone(),
            backend: a.runs.backend.into(),
            jobs,
            threads_per_job: a.runs.threads_per_job,
            shard,
            progress: !a.runs.quiet,
            retry_failed: a.retry_failed,
            no_cost_limit: a.runs.no_cost_limit,
            batch: a.batch,
        },
    )?;
    println!(
        "runs             {} in the sweep, {} in this shard: {} done before, {} run now, {} failed",
        sum.runs_total, sum.runs_in_shard, sum.already_done, sum.ran, sum.failed
    );
    println!("results          {}", out.join("results.csv").display());
    if !sum.held.is_empty() {
        println!(
            "left to others   {} runs held by another live process: {} (remove runs/<key>/running.lock if that process is gone)",
            sum.held.len(),
            sum.held.join(", ")
        );
    }
    if sum.failed > 0 {
        anyhow::bail!("{} runs failed (see runs/*/failed.txt)", sum.failed);
    }
    Ok(())
}

fn merge_cmd(a: MergeArgs) -> anyhow::Result<()> {
    let m = sweep::merge(&a.shards, &a.out)?;
    println!(
        "merged           {} of {} runs done, {} failed, {} missing -> {}",
        m.done,
        m.runs_total,
        m.failed,
        m.missing.len(),
        a.out.join("results.csv").display()
    );
    if !m.missing.is_empty() {
        println!("missing          {}", m.missing.join(" "));
    }
    Ok(())
}

/// `WIDTHxHEIGHT`, each in [16, 8192].
fn parse_size(s: &str) -> anyhow::Result<(u32, u32)> {
    let bad = || anyhow::anyhow!("--size {s}: expected WIDTHxHEIGHT, each in [16, 8192]");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if !(16..=8192).contains(&w) || !(16..=8192).contains(&h) {
        return Err(bad());
    }
    Ok((w, h))
}

/// Run `f` on a pool of `n` threads (default: all cores), so that the solver steps on a
/// pool thread: with one thread it steps serially, with more it keeps the pool hot.
fn run_cmd(a: RunArgs) -> anyhow::Result<()> {
    let threads = a.threads;
    run::in_pool(threads, move || run_in_pool(a))?
}

fn run_in_pool(a: RunArgs) -> anyhow::Result<()> {
    let (sc, params) = scene::load(&a.scene.scene, &a.scene.sets)?;
    let out_dir = a
        .out
        .unwrap_or_else(|| run::default_out_dir(&a.scene.scene));
    eprintln!(
        "repose: {} -> {} (backend {:?}, {} threads, dt = {:.3e} s = {:.3} T_R)",
        a.scene.scene.display(),
        out_dir.display(),
        a.backend,
        rayon::current_num_threads(),
        params.dt_s,
        params.dt_over_rayleigh()
    );
    if let Some(note) = params.dt_note() {
        eprintln!("{note}");
    }
    if let Some(w) = crate::physics::limits::Margins::of(&params).and_then(|m| m.warning()) {
        eprintln!("{w}");
    }
    let cost = crate::physics::cost::Cost::of(&params, rayon::current_num_threads());
    if let Some(why) = cost.refusal().filter(|_| !a.no_cost_limit) {
        anyhow::bail!("{}: {why}", a.scene.scene.display());
    }
    let r = run::run(
        &sc,
        params,
        &run::RunOptions {
            out_dir: out_dir.clone(),
            progress: !a.quiet,
            backend: a.backend.into(),
            stage_lines: true,
            control: None,
        },
    )?;
    println!("scene            {} (backend {})", r.scene_name, r.backend);
    match (r.angle_deg, r.angle_spread_deg, &r.drum) {
        (Some(m), Some(s), Some(d)) => {
            let a = &d.dynamic;
            println!(
                "dynamic angle    {m:.2} +- {s:.2} deg (sd over {} steady frames from t = {:.2} s, pixel {} mm)",
                a.frames, a.steady_from_s, r.pixel_mm
            );
            println!(
                "interface        sd {:.3} mm, cohesive index {:.4}; regime {} (Froude {:.2e} at {:.3} rpm)",
                1e3 * a.interface_sd_m,
                a.cohesive_index,
                d.regime,
                d.froude,
                d.rpm
            );
        }
        (Some(m), Some(s), None) => println!(
            "angle of repose  {m:.2} +- {s:.2} deg (equal-area, {} azimuths, pixel {} mm)",
            r.azimuths.len(),
            r.pixel_mm
        ),
        _ => println!(
            "angle of repose  (not measured: the scene has no base or drum, or measure.enabled = false)"
        ),
    }
    if let Some(p) = r.angle_profile_deg {
        println!(
            "profile angle    {p:.2} +- {:.2} deg (flank line fits, 20-80% of the radius)",
            r.angle_profile_spread_deg.unwrap_or(0.0)
        );
    }
    println!(
        "particles        {} -> {} ({} removed)",
        r.particles_initial, r.particles_final, r.particles_removed
    );
    println!(
        "simulated        {:.4} s in {} steps of {:.3e} s",
        r.sim_time_s, r.steps, r.dt_s
    );
    println!(
        "wall time        {:.1} s, {:.3e} particle-steps/s",
        r.wall_s, r.particle_steps_per_s
    );
    println!("result           {}", out_dir.join("result.json").display());
    Ok(())
}

fn check_cmd(a: SceneArgs) -> anyhow::Result<()> {
    let (_, p) = scene::load(&a.scene, &a.sets)?;
    let c = run::check(&p, rayon::current_num_threads());
    for line in &c.lines {
        println!("{line}");
    }
    if let Some(why) = c.refusal {
        anyhow::bail!("{}: {why}", a.scene.display());
    }
    println!("{}: ok", a.scene.display());
    Ok(())
}

fn bench_cmd(a: BenchArgs) -> anyhow::Result<()> {
    let root = scene::shipped("");
    let backends: Vec<bool> = match a.backend {
        crate::cli::Backend::Cpu => vec![false],
        crate::cli::Backend::Gpu => vec![true],
        crate::cli::Backend::Auto => vec![false, true],
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut thread_counts = if a.threads.is_empty() {
        vec![1, cores]
    } else {
        a.threads.clone()
    };
    thread_counts.sort_unstable();
    thread_counts.dedup();
    anyhow::ensure!(
        thread_counts.iter().all(|&t| t >= 1),
        "--threads must be at least 1"
    );
    let mut cases = Vec::new();
    for name in a.cases.iter().filter(|n| !n.is_empty()) {
        cases.push(bench::Case::named(name, &root, a.steps)?);
    }
    for &n in &a.sizes {
        cases.push(bench::Case::box_of(n, &root, a.steps));
    }
    anyhow::ensure!(
        a.batch.iter().all(|&k| k >= 1),
        "--batch must be at least 1"
    );
    for &k in &a.batch {
        cases.push(bench::Case::batch_of(k, &root, a.steps));
    }
    let mut results = Vec::new();
    for gpu in backends {
        for case in &cases {
            // The GPU solver's host side is not threaded, and a batch's CPU copies take a
            // thread each: one row.
            let batch_threads = [cores.min(case.heaps.unwrap_or(1))];
            let counts = if case.heaps.is_some() {
                &batch_threads[..]
            } else if gpu {
                &thread_counts[..1]
            } else {
                &thread_counts[..]
            };
            let loaded = case.load()?;
            // Round by round, every thread count once a round: the rows' repeats are
            // side by side in time, so a slow spell of a shared machine hits them alike.
            let mut runs: Vec<Vec<bench::Repeat>> = counts.iter().map(|_| Vec::new()).collect();
            let mut failed = None;
            'rounds: for _ in 0..a.repeats.max(1) {
                for (k, &t) in counts.iter().enumerate() {
                    match run::in_pool(Some(t), || bench::repeat(case, &loaded, gpu))? {
                        Ok(r) => runs[k].push(r),
                        Err(e) => {
                            failed = Some(e);
                            break 'rounds;
                        }
                    }
                }
            }
            if let Some(e) = failed {
                eprintln!(
                    "skipped {} on {}: {e:#}",
                    case.name,
                    if gpu { "gpu" } else { "cpu" }
                );
                continue;
            }
            for (&t, r) in counts.iter().zip(&runs) {
                let c = bench::summarise(case, if gpu { 1 } else { t }, r);
                eprintln!("{}", bench::row(&c));
                results.push(c);
            }
        }
    }
    bench::add_efficiency(&mut results);
    print!("{}", bench::table(&results));
    if let Some(dir) = a.out.parent() {
        std::fs::create_dir_all(dir).ok();
    }
    output::write_json(&a.out, &results)?;
    println!("written {}", a.out.display());
    if a.render {
        // The renderer on the settled column and on the default heap's final state.
        let mut rc = bench::render_cases(
            "paper-default settled column",
            &root.join("scenes/paper-default.toml"),
            &root.join("scenes/bench/paper-default-settled.json"),
            a.repeats,
        )?;
        rc.extend(bench::render_cases(
            "paper-default final heap",
            &root.join("scenes/paper-default.toml"),
            &root.join("tests/data/heap/checkpoint.json"),
            a.repeats,
        )?);
        print!("{}", bench::render_table(&rc));
        let path = a.out.with_file_name("render.json");
        output::write_json(&path, &rc)?;
        println!("written {}", path.display());
    }
    Ok(())
}

fn info_cmd() -> anyhow::Result<()> {
    let ctx = crate::gpu::GpuContext::new()?;
    let l = &ctx.limits;
    println!("adapter    {}", ctx.describe());
    println!(
        "max_storage_buffer_binding_size     {}",
        l.max_storage_buffer_binding_size
    );
    println!("max_buffer_size                     {}", l.max_buffer_size);
    println!(
        "max_storage_buffers_per_shader_stage {}",
        l.max_storage_buffers_per_shader_stage
    );
    println!(
        "max_compute_workgroups_per_dimension {}",
        l.max_compute_workgroups_per_dimension
    );
    println!(
        "max_compute_invocations_per_workgroup {}",
        l.max_compute_invocations_per_workgroup
    );
    println!(
        "max_compute_workgroup_storage_size  {}",
        l.max_compute_workgroup_storage_size
    );
    let k =
        crate::gpu::layout::K_SLOTS as u64 * std::mem::size_of::<crate::gpu::layout::Slot>() as u64;
    println!(
        "particles that fit the contact slots ({} per particle): {}",
        crate::gpu::layout::K_SLOTS,
        l.max_storage_buffer_binding_size / k
    );
    Ok(())
}
