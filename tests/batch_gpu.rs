//! A batch on the GPU (gpu::heaps, run::lockstep): heaps side by side in one domain. What
//! is guaranteed and tested here: a heap's physics does not depend on its neighbours (two
//! heaps alike step to the same bits, with a different heap between them); a frozen heap
//! waits unchanged and, thawed, goes on as if it had never waited; each heap keeps its own
//! walls (a cylinder released in one heap only); and `repose sweep --batch` on the GPU gives
//! the seed-mean angle of the runs alone within the seed noise. Not guaranteed: the same
//! bits as the run alone on the GPU (the domain's position unit and grid are the batch's).
//! Runs on lavapipe where no GPU is (scripts/test installs it); never skipped.

mod common;

use common::files::{result_json, show, sweep_into, temp_dir, text};
use common::*;
use repose::gpu::{GpuContext, GpuSolver};
use repose::output::Checkpoint;
use std::path::{Path, PathBuf};

const TINY: &str = "tests/data/tiny-heap.toml";

fn ctx() -> GpuContext {
    GpuContext::new().unwrap_or_else(|e| panic!("{e:#}"))
}

/// Step every heap not frozen; no heap may stop.
fn step(g: &mut GpuSolver, n: u64) {
    let stopped = g.advance_heaps(n).unwrap_or_else(|e| panic!("{e:#}"));
    assert!(
        stopped.is_empty(),
        "{:?}",
        stopped
            .iter()
            .map(|s| format!("{:#}", s.1))
            .collect::<Vec<_>>()
    );
}

/// Heap `h`'s state, in its own frame.
fn state(g: &GpuSolver, h: usize) -> Checkpoint {
    g.checkpoint(h, "test").unwrap_or_else(|e| panic!("{e:#}"))
}

/// The two states' particles (positions, velocities, spins, temperatures) and contact
/// histories are the same bits.
fn assert_same_bits(a: &Checkpoint, b: &Checkpoint, what: &str) {
    assert_eq!(a.particles.len(), b.particles.len(), "{what}: particles");
    for (p, q) in a.particles.iter().zip(&b.particles) {
        assert_eq!(p.id, q.id, "{what}");
        assert_eq!(p.pos, q.pos, "{what}: particle {} position", p.id);
        assert_eq!(p.vel, q.vel, "{what}: particle {} velocity", p.id);
        assert_eq!(p.omega, q.omega, "{what}: particle {} spin", p.id);
    }
    assert_eq!(a.contacts.len(), b.contacts.len(), "{what}: contacts");
    for (c, d) in a.contacts.iter().zip(&b.contacts) {
        assert_eq!(
            (c.0, c.1, c.2.xi, c.2.mk),
            (d.0, d.1, d.2.xi, d.2.mk),
            "{what}: a contact"
        );
    }
    assert_eq!(a.wall_active, b.wall_active, "{what}: walls");
}

#[test]
fn heaps_alike_step_alike_beside_another_and_a_frozen_heap_waits_unchanged() {
    let alike = cpu(TINY, &[]);
    // Another material, fill and geometry: a cylinder and base of 20 mm, not 12.
    let other = cpu(
        TINY,
        &[
            "materials.particle.sliding_friction=0.9",
            "simulation.seed=8",
            "cylinder.radius_m=0.02",
            "base.radius_m=0.02",
        ],
    );
    let mut g = GpuSolver::from_states(ctx(), &[&alike, &other, &alike]).unwrap();
    step(&mut g, 3000);
    let (a, b) = (state(&g, 0), state(&g, 2));
    assert_same_bits(&a, &b, "heaps 0 and 2 after 3000 steps");
    // Each heap in its own frame, inside its own cylinder about the axis: 12 mm for heaps 0
    // and 2; heap 1's fill reaches past 12 mm in its 20 mm one.
    let rho = |c: &Checkpoint| {
        c.particles
            .iter()
            .map(|p| p.pos.truncate().length())
            .fold(0.0, f64::max)
    };
    assert!(rho(&a) < 0.012, "heap 0 reaches {} m", rho(&a));
    let wide = rho(&state(&g, 1));
    assert!((0.012..0.02).contains(&wide), "heap 1 reaches {wide} m");
    // Heap 2 frozen for 2000 steps: unchanged to the bit, its clock stopped.
    g.set_frozen(2, true);
    step(&mut g, 2000);
    let frozen = state(&g, 2);
    assert_same_bits(&frozen, &b, "heap 2 frozen");
    assert_eq!(frozen.steps, 3000);
    assert_eq!(state(&g, 0).steps, 5000);
    assert_ne!(
        state(&g, 0).particles[0].pos,
        a.particles[0].pos,
        "heap 0 moved on"
    );
    // Thawed, with heap 0 frozen in turn: heap 2 catches up to heap 0's bits.
    g.set_frozen(2, false);
    g.set_frozen(0, true);
    step(&mut g, 2000);
    assert_same_bits(&state(&g, 0), &state(&g, 2), "heap 2 caught up");
    // Heap 0's cylinder lifted alone: its heap spreads over the base, heap 2's stays held.
    g.set_frozen(0, false);
    g.release(0);
    step(&mut g, 15000);
    let (spread, held) = (rho(&state(&g, 0)), rho(&state(&g, 2)));
    assert!(held < 0.012, "heap 2 still in its cylinder: {held}");
    assert!(
        spread > 0.012 || g.removed(0) > 0,
        "heap 0 ran off its base: reach {spread} m, removed {}",
        g.removed(0)
    );
    assert_eq!(g.removed(2), 0);
}

/// A sweep file in `dir` of the tiny heap with `sets`, over `path`'s `values` and `seeds`
/// (TOML arrays).
fn tiny_sweep(dir: &Path, sets: &[&str], path: &str, values: &str, seeds: &str) -> PathBuf {
    let file = dir.join("tiny-sweep.toml");
    let text = format!(
        "scene = \"{}\"\nset = {sets:?}\nseeds = {seeds}\n[[parameters]]\npath = \"{path}\"\n\
         values = {values}\n",
        Path::new(env!("CARGO_MANIFEST_DIR")).join(TINY).display()
    );
    std::fs::write(&file, text).unwrap();
    file
}

/// The angles of a sweep's runs (seeds 1-8 of the tiny heap).
fn angles(out: &Path, extra: &[&str]) -> Vec<f64> {
    let file = tiny_sweep(
        out.parent().unwrap(),
        &["render.stills=[]", "render.video=[]"],
        "materials.particle.sliding_friction",
        "[0.5]",
        "[1, 2, 3, 4, 5, 6, 7, 8]",
    );
    let o = sweep_into(&file, out, extra);
    assert!(o.status.success(), "{}", show(&o));
    let mut v = Vec::new();
    for e in std::fs::read_dir(out.join("runs")).unwrap() {
        let r = result_json(&e.unwrap().path());
        if extra.contains(&"gpu") {
            assert_eq!(r["batch"]["runs"], 8);
            assert!(r["backend"].as_str().unwrap().starts_with("gpu"));
        }
        v.push(r["angle_deg"].as_f64().unwrap());
    }
    v
}

fn mean_and_se(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

/// Eight seeds of the tiny heap in one GPU batch against the same eight runs alone on the
/// CPU: the seed means agree within three standard errors of their difference (the two
/// backends' rounding differs, so each seed's heap differs; the means may not). A batch
/// whose heaps touched, or saw each other's walls or materials, would be far off (an angle
/// of the wrong heap, particles lost through another heap's base).
#[test]
fn a_gpu_batch_gives_the_seed_mean_angle_of_the_runs_alone() {
    let d = temp_dir("batch-gpu-seeds");
    let gpu = angles(&d.join("gpu"), &["--batch", "8", "--backend", "gpu"]);
    let alone = angles(&d.join("cpu"), &["--backend", "cpu"]);
    let (mg, sg) = mean_and_se(&gpu);
    let (mc, sc) = mean_and_se(&alone);
    let se = (sg * sg + sc * sc).sqrt();
    assert!(
        (mg - mc).abs() <= 3.0 * se,
        "GPU batch {mg:.2} +- {sg:.2} deg against alone {mc:.2} +- {sc:.2} deg ({gpu:?} / {alone:?})"
    );
    assert!(sg < 2.0 && sc < 2.0, "seed noise: {sg} / {sc}");
}

/// The renderer draws one heap of a batch from the solver's own buffers: the prepare pass
/// counts that heap's particles only, and its silhouette is the one of the same state
/// uploaded alone (within 1% of its covered pixels: the upload re-encodes the positions);
/// the other heap's picture is another.
#[test]
fn the_renderer_draws_one_heap_of_a_batch_from_the_shared_buffers() {
    use repose::render::{Renderer, Uploaded};
    let a = cpu(TINY, &[]);
    let b = cpu(TINY, &["simulation.seed=8", "fill.count=30"]);
    let mut g = GpuSolver::from_states(ctx(), &[&a, &b]).unwrap();
    step(&mut g, 3000);
    let r = Renderer::new(&g.ctx).unwrap();
    let px = 0.2e-3;
    let covered = |src, params| {
        let prep = r.prepare(&g.ctx, src, params).unwrap();
        let sil = r.silhouette(&g.ctx, &prep, 0.0, px).unwrap();
        (prep.stats.active as usize, sil.image.count())
    };
    let (active, drawn) = covered(g.render_source(1), &b.params);
    assert_eq!(active, 30);
    let cp = g.checkpoint(1, "upload").unwrap();
    let up = Uploaded::new(&g.ctx, &cp, &b.params).unwrap();
    let (_, alone) = covered(up.source(), &b.params);
    assert!(drawn > 0, "an empty silhouette");
    assert!(
        (drawn as f64 - alone as f64).abs() <= 0.01 * alone as f64,
        "heap 1 from the batch: {drawn} px, uploaded alone: {alone} px"
    );
    let (active0, other) = covered(g.render_source(0), &a.params);
    assert_eq!(active0, 60);
    assert!(
        (other as f64 - drawn as f64).abs() > 0.1 * drawn as f64,
        "heap 0 drew {other} px, heap 1 {drawn} px"
    );
}

/// The device figure the issue asks for, K = 600 copies of the default heap (about 900,000
/// particles), fits one domain's grid (`domain::MAX_CELLS`), with every heap's box apart
/// from the next in its row (CPU only: the layout, not a run).
#[test]
fn six_hundred_default_heaps_fit_one_domain() {
    use repose::gpu::domain::{Bounds, MAX_CELLS};
    use repose::gpu::heaps::{place, BATCH_ROOM_DIAMETERS};
    let s = cpu("scenes/paper-default.toml", &[]);
    let b = Bounds::with_room(&s.params, &s.particles, BATCH_ROOM_DIAMETERS);
    let copies: Vec<&repose::physics::Solver> = (0..600).map(|_| &s).collect();
    let (domain, offsets) = place(&copies).unwrap_or_else(|e| panic!("{e:#}"));
    assert!(u64::from(domain.ncell) <= MAX_CELLS);
    let width = ((b.hi - b.lo).x / domain.fixed.unit_m) as i64;
    let mut xs: Vec<(i32, i32)> = offsets.iter().map(|o| (o[1], o[0])).collect();
    xs.sort();
    for w in xs.windows(2).filter(|w| w[0].0 == w[1].0) {
        assert!(
            i64::from(w[1].1 - w[0].1) > width,
            "two heaps' boxes overlap: {w:?}"
        );
    }
    eprintln!(
        "600 heaps: {} cells, {:.2e} m a unit",
        domain.ncell, domain.fixed.unit_m
    );
}

/// A heap of a GPU batch that blows up (a modulus 10^5 times its neighbour's at the same
/// step, far past its Verlet limit) fails alone, with the CPU solver's message and the state
/// before it kept; its neighbour in the batch finishes, with its stills and videos (drawn on
/// the batch's device, from its checkpoints while the batch steps and from the shared
/// buffers after) and its angle from the GPU's silhouettes.
#[test]
fn a_heap_that_blows_up_fails_alone() {
    let d = temp_dir("batch-gpu-blow-up");
    let file = tiny_sweep(
        &d,
        &[
            "simulation.dt_s=7.303e-6",
            "simulation.dt_past_rayleigh=true",
        ],
        "materials.particle.youngs_modulus_pa",
        "[1e7, 1e12]",
        "[1]",
    );
    let out = d.join("out");
    let o = sweep_into(&file, &out, &["--batch", "2", "--backend", "gpu"]);
    assert!(!o.status.success(), "{}", show(&o));
    assert!(
        text(&o.stdout).contains("2 run now, 1 failed"),
        "{}",
        show(&o)
    );
    let bad = out.join("runs/youngs_modulus_pa=1000000000000_seed=1");
    let why = std::fs::read_to_string(bad.join("failed.txt")).unwrap();
    assert!(why.contains("in one step"), "{why}");
    assert!(bad.join("checkpoint_failed.json").is_file());
    let good = out.join("runs/youngs_modulus_pa=10000000_seed=1");
    let r = result_json(&good);
    assert_eq!(r["batch"]["runs"], 2);
    assert_eq!(r["silhouettes_from"], "gpu");
    for f in ["shaded.png", "force_chains.png", "shaded_animation.png"] {
        assert!(good.join(f).is_file(), "{f}");
    }
    let angle = r["angle_deg"].as_f64().unwrap();
    assert!((30.0..60.0).contains(&angle), "{angle}");
}

/// A heap that has failed is not stepped again, even when thawed: its clock and state stay
/// those of its stop, while its neighbour steps on.
#[test]
fn a_failed_heap_is_not_stepped_again() {
    let at = |e: &str| {
        cpu(
            TINY,
            &[
                "simulation.dt_s=7.303e-6",
                "simulation.dt_past_rayleigh=true",
                &format!("materials.particle.youngs_modulus_pa={e}"),
            ],
        )
    };
    let (soft, stiff) = (at("1e7"), at("1e12"));
    let mut g = GpuSolver::from_states(ctx(), &[&soft, &stiff]).unwrap();
    let mut stopped = Vec::new();
    for _ in 0..20 {
        stopped = g.advance_heaps(500).unwrap_or_else(|e| panic!("{e:#}"));
        if !stopped.is_empty() {
            break;
        }
    }
    let failed: Vec<usize> = stopped.iter().map(|s| s.0).collect();
    assert_eq!(
        failed,
        [1],
        "{:?}",
        stopped
            .iter()
            .map(|s| format!("{:#}", s.1))
            .collect::<Vec<_>>()
    );
    let (steps, before) = (g.heaps[1].steps, state(&g, 1));
    g.set_frozen(1, false);
    step(&mut g, 1000);
    assert_eq!(g.heaps[1].steps, steps);
    assert_eq!(g.heaps[0].steps, steps + 1000);
    let after = state(&g, 1);
    for (p, q) in before.particles.iter().zip(&after.particles) {
        assert!(
            p.pos == q.pos || !p.pos.is_finite(),
            "particle {} moved after its heap failed",
            p.id
        );
    }
}
