//! The renderer on lavapipe (or whatever Vulkan adapter is present; a missing adapter fails
//! with the install hint, never skips): golden images of fixed checkpoints, the GPU
//! silhouette against the exact CPU raster, and the measurement on GPU silhouettes.
//!
//! Golden images: `tests/golden/*.png`, rewritten with `UPDATE_GOLDEN=1 scripts/test --test
//! render` (review the new images before committing them). Tolerance: a pixel counts as
//! different when some channel differs by more than 8 of 255, and at most 0.5% of the
//! pixels may differ. The renders are deterministic on one driver (same bits twice, asserted
//! below); the margin is for another Mesa or LLVM version, whose rasteriser may place an
//! antialiased edge sample or a glyph's coverage differently (such edge pixels are well under
//! 0.5% of these pictures, while a wrong colour map, camera, lighting or missing pass changes
//! far more).

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use repose::gpu::{GpuContext, GpuSolver};
use repose::image as canvas;
use repose::measure::{self, rasterise};
use repose::output::Checkpoint;
use repose::physics::{Load, Particle, Solver};
use repose::render::{Picture, Renderer, State, Studio, Uploaded};
use repose::scene::{self, SimParams, ViewKind};

const THRESHOLD: u8 = 8;
const MAX_FRACTION: f64 = 0.005;
const MM: f64 = 1e-3;

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(rel)
}

fn golden(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(format!("{name}.png"))
}

/// A fixed checkpoint and its scene (with overrides).
fn case(dir: &str, sets: &[&str]) -> (Checkpoint, SimParams) {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let (_, p) =
        scene::load(&data(&format!("{dir}/scene.toml")), &sets).unwrap_or_else(|e| panic!("{e}"));
    let c = Checkpoint::load(&data(&format!("{dir}/checkpoint.json"))).unwrap();
    (c, p)
}

fn studio(p: &SimParams) -> Studio {
    Studio::new(None, p).unwrap_or_else(|e| panic!("{e:#}"))
}

fn picture(s: &Studio, c: &Checkpoint, p: &SimParams, view: ViewKind) -> canvas::Rgba {
    let pic = s.picture(view, (320, 240), p.render.silhouette_azimuth_deg, p);
    s.render(State::Host(c), p, &pic)
        .unwrap_or_else(|e| panic!("{e:#}"))
}

fn check(img: &canvas::Rgba, name: &str) {
    let d = canvas::check_golden(img, &golden(name), THRESHOLD, MAX_FRACTION)
        .unwrap_or_else(|e| panic!("{e:#}"));
    eprintln!(
        "{name}: {} of {} pixels over {THRESHOLD}/255 (largest {}, mean {:.3})",
        d.over, d.pixels, d.max, d.mean
    );
}

/// Pixels whose colour is not the white background nor grey (no hue): the coloured ink of
/// spheres, chains or colour bars.
fn coloured(img: &canvas::Rgba) -> usize {
    img.data
        .chunks(4)
        .filter(|c| {
            let (mx, mn) = (c[0].max(c[1]).max(c[2]), c[0].min(c[1]).min(c[2]));
            mx - mn > 40
        })
        .count()
}

#[test]
fn golden_small_heap_shaded_force_chains_base_stress() {
    let (c, p) = case("heap", &[]);
    let s = studio(&p);
    let shaded = picture(&s, &c, &p, ViewKind::Shaded);
    // The same bits twice.
    assert_eq!(shaded.data, picture(&s, &c, &p, ViewKind::Shaded).data);
    // The spheres' brown covers a good part of the picture (the heap fills the frame).
    let ink = coloured(&shaded);
    assert!(ink > shaded.pixels() / 10, "coloured pixels {ink}");
    check(&shaded, "heap_shaded");

    let chains = picture(&s, &c, &p, ViewKind::ForceChains);
    check(&chains, "heap_force_chains");
    // The faded spheres are pale: the colour comes from the chains and the colour bar.
    assert!(
        coloured(&chains) < ink,
        "chains {} vs shaded {ink}",
        coloured(&chains)
    );

    let stress = picture(&s, &c, &p, ViewKind::BaseStress);
    check(&stress, "heap_base_stress");
}

#[test]
fn golden_temperature_with_half_section() {
    let (c, p) = case("heat", &["render.section_cut=true"]);
    let s = studio(&p);
    let img = picture(&s, &c, &p, ViewKind::Temperature);
    check(&img, "heat_temperature_cut");
    // Without the cut the front half is drawn: a different picture.
    let (c2, p2) = case("heat", &["render.section_cut=false"]);
    let whole = picture(&studio(&p2), &c2, &p2, ViewKind::Temperature);
    let (d, _) = canvas::diff(&img, &whole, THRESHOLD).unwrap();
    assert!(
        d.over > img.pixels() / 50,
        "cut changes only {} pixels",
        d.over
    );
}

#[test]
fn golden_silhouettes_at_two_azimuths() {
    let (c, p) = case("heap", &[]);
    let s = studio(&p);
    for az in [0.0, 90.0] {
        let sil = s
            .with_state(State::Host(&c), &p, |ctx, r, prep| {
                r.silhouette(ctx, prep, az, p.measure.pixel_mm * MM)
            })
            .unwrap();
        let img = canvas::Rgba::from_raw(
            sil.image.width as u32,
            sil.image.height as u32,
            sil.image
                .pixels
                .iter()
                .flat_map(|&b| if b { [255u8; 4] } else { [0, 0, 0, 255] })
                .collect(),
        )
        .unwrap();
        check(&img, &format!("heap_silhouette_az{az:03.0}"));
    }
}

/// The GPU silhouette of a state against the exact CPU raster of the same spheres: same
/// frame, covered pixels within 0.5% (the issue's bound; measured: a handful of rim pixels,
/// where the f32 disc test and the f64 one part).
fn gpu_vs_cpu(c: &Checkpoint, p: &SimParams, azimuths: &[f64]) -> f64 {
    let s = studio(p);
    let (centre, radius) = p.base_disk().unwrap();
    let spheres: Vec<[f64; 4]> = c
        .particles
        .iter()
        .map(|q| [q.pos.x, q.pos.y, q.pos.z, q.radius])
        .collect();
    let px = p.measure.pixel_mm * MM;
    let mut worst: f64 = 0.0;
    for &az in azimuths {
        let gpu = s
            .with_state(State::Host(c), p, |ctx, r, prep| {
                r.silhouette(ctx, prep, az, px)
            })
            .unwrap();
        let cpu = rasterise(&spheres, centre, 2.0 * radius, az, px);
        assert_eq!(
            (
                gpu.image.width,
                gpu.image.height,
                gpu.base_row,
                gpu.centre_col
            ),
            (
                cpu.image.width,
                cpu.image.height,
                cpu.base_row,
                cpu.centre_col
            ),
            "frame at az {az}"
        );
        let xor = gpu
            .image
            .pixels
            .iter()
            .zip(&cpu.image.pixels)
            .filter(|(a, b)| a != b)
            .count();
        let mg = measure::measure_silhouette(&gpu, 2.0 * radius, az).unwrap();
        let mc = measure::measure_silhouette(&cpu, 2.0 * radius, az).unwrap();
        let rel = (mg.area_m2 - mc.area_m2).abs() / mc.area_m2;
        eprintln!(
            "az {az:5.1}: {} covered (CPU {}), {xor} pixels differ; area rel. diff {rel:.2e}; angle GPU {:.4} CPU {:.4}",
            gpu.image.count(),
            cpu.image.count(),
            mg.angle_deg,
            mc.angle_deg
        );
        assert!(rel < 0.005, "area differs by {rel}");
        assert!(
            xor as f64 <= 1e-3 * cpu.image.count() as f64,
            "{xor} pixels differ"
        );
        worst = worst.max(rel);
    }
    worst
}

#[test]
fn gpu_silhouette_matches_the_cpu_raster_on_shipped_heaps() {
    let az: Vec<f64> = (0..8).map(|k| k as f64 * 22.5).collect();
    let (c, p) = case("heap", &[]);
    gpu_vs_cpu(&c, &p, &az);
    // The settled column of 1,500 inside the cylinder (the bench fixture), at 0.1 mm.
    let (_, p2) = case("heap", &[]);
    let c2 = Checkpoint::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/bench/paper-default-settled.json"),
    )
    .unwrap();
    gpu_vs_cpu(&c2, &p2, &[0.0, 45.0]);
}

/// Five spheres in a row above the base, apart: the silhouette's area is the sum of the
/// discs' within 0.5% (measured: the pixel quantisation, ~0.1% at 0.05 mm).
#[test]
fn gpu_silhouette_of_a_known_packing_has_the_discs_area() {
    let (_, p) = case("heap", &["measure.pixel_mm=0.05"]);
    let (centre, _) = p.base_disk().unwrap();
    let xs = [-14.0, -8.0, 0.0, 8.0, 14.0];
    let rs = [1.0, 1.5, 2.0, 1.5, 1.0];
    let parts: Vec<Particle> = xs
        .iter()
        .zip(&rs)
        .enumerate()
        .map(|(i, (&x, &r))| {
            sphere(
                i as u32,
                glam::DVec3::new(centre[0] + x * MM, centre[1], centre[2] + 5.0 * MM),
                r * MM,
            )
        })
        .collect();
    let c = checkpoint_of(parts, &p);
    let want: f64 = rs.iter().map(|r| PI * (r * MM).powi(2)).sum();
    let s = studio(&p);
    let sil = s
        .with_state(State::Host(&c), &p, |ctx, r, prep| {
            r.silhouette(ctx, prep, 0.0, 0.05 * MM)
        })
        .unwrap();
    let area = sil.image.count() as f64 * (0.05 * MM).powi(2);
    let rel = (area - want).abs() / want;
    eprintln!("5 discs: GPU area {area:.5e} vs sum pi r^2 {want:.5e}: {rel:.2e}");
    assert!(rel < 0.005);
    // Seen along the row (azimuth 90) the discs hide each other: the largest one's area.
    let side = s
        .with_state(State::Host(&c), &p, |ctx, r, prep| {
            r.silhouette(ctx, prep, 90.0, 0.05 * MM)
        })
        .unwrap();
    let one = PI * (2.0 * MM).powi(2);
    let a90 = side.image.count() as f64 * (0.05 * MM).powi(2);
    assert!(
        (a90 - one).abs() / one < 0.005,
        "az 90: {a90:.4e} vs {one:.4e}"
    );
}

/// A sphere at rest at `pos` (m) of radius `r` (m).
fn sphere(id: u32, pos: glam::DVec3, r: f64) -> Particle {
    Particle {
        id,
        material: 0,
        fixed: false,
        radius: r,
        mass: 1.0,
        inertia: 1.0,
        pos,
        vel: glam::DVec3::ZERO,
        omega: glam::DVec3::ZERO,
        temp: 300.0,
    }
}

/// A checkpoint holding just `parts` (no contacts), for synthetic states.
fn checkpoint_of(parts: Vec<Particle>, p: &SimParams) -> Checkpoint {
    let n = parts.len();
    Checkpoint {
        scene_name: "synthetic".into(),
        stage: "synthetic".into(),
        time_s: 0.0,
        steps: 0,
        removed: 0,
        wall_active: vec![true; p.walls.len()],
        lift_start_s: None,
        particles: parts,
        loads: vec![Load::default(); n],
        contacts: Vec::new(),
        wall_contacts: vec![Vec::new(); n],
        scene: None,
        non_finite: Vec::new(),
    }
}

/// Cones of 10 to 45 degrees drawn with small spheres at every pixel centre under the flanks
/// (in the plane y = 0): the GPU silhouette and the measurement recover the angle within
/// 0.5 degree (measured: equal-area within 0.05, profile within 0.31 at 45 degrees).
#[test]
fn gpu_silhouettes_of_cones_recover_their_angle() {
    let (_, p) = case("heap", &[]);
    let (centre, radius) = p.base_disk().unwrap();
    let px = 0.1 * MM;
    let s = studio(&p);
    for theta in [10.0f64, 20.0, 30.0, 45.0] {
        let h = radius * theta.to_radians().tan();
        let mut parts = Vec::new();
        let cols = (radius / px).round() as i64;
        for col in -cols..cols {
            let u = (col as f64 + 0.5) * px;
            let top = h - u.abs() * theta.to_radians().tan();
            let mut z = 0.5 * px;
            while z <= top {
                parts.push(sphere(
                    parts.len() as u32,
                    glam::DVec3::new(centre[0] + u, centre[1], centre[2] + z),
                    0.6 * px,
                ));
                z += px;
            }
        }
        let c = checkpoint_of(parts, &p);
        let m = s
            .with_state(State::Host(&c), &p, |ctx, r, prep| {
                let sil = r.silhouette(ctx, prep, 0.0, px)?;
                Ok(measure::measure_silhouette(&sil, 2.0 * radius, 0.0)?)
            })
            .unwrap();
        eprintln!(
            "cone {theta}: equal-area {:.3}, profile {:?}",
            m.angle_deg, m.profile_angle_deg
        );
        assert!(
            (m.angle_deg - theta).abs() < 0.5,
            "{} vs {theta}",
            m.angle_deg
        );
        let prof = m.profile_angle_deg.unwrap();
        assert!((prof - theta).abs() < 0.5, "profile {prof} vs {theta}");
    }
}

/// The GPU solver's own buffers (no upload): the measurement on its silhouettes equals the
/// CPU raster's of the state read back, and a render from its buffers equals the render of
/// the same state uploaded from the host.
#[test]
fn rendering_from_the_gpu_solvers_buffers() {
    let (c, p) = case("heap", &[]);
    let mut cpu = Solver::new(SimParams {
        fill: None,
        explicit: vec![],
        ..p.clone()
    })
    .unwrap();
    c.restore_into(&mut cpu).unwrap();
    let g =
        GpuSolver::from_state(GpuContext::new().unwrap_or_else(|e| panic!("{e:#}")), &cpu).unwrap();
    let studio = Studio::new(Some(&g.ctx), &p).unwrap();
    let (m, _, _) = studio
        .measure(State::Gpu(&g.ctx, g.render_source(0)), &p)
        .unwrap()
        .unwrap();
    let (want, _, _) = repose::run::measure_spheres(&p, &g.spheres(0).unwrap())
        .unwrap()
        .unwrap();
    eprintln!(
        "GPU silhouettes {:.4} +- {:.4} deg, CPU raster {:.4} +- {:.4}",
        m.angle_deg, m.angle_spread_deg, want.angle_deg, want.angle_spread_deg
    );
    assert!((m.angle_deg - want.angle_deg).abs() < 0.02);
    for (a, b) in m.azimuths.iter().zip(&want.azimuths) {
        assert!((a.area_m2 - b.area_m2).abs() / b.area_m2 < 0.005);
    }
    let pic = studio.picture(ViewKind::ForceChains, (320, 240), 0.0, &p);
    let on_gpu = studio
        .render(State::Gpu(&g.ctx, g.render_source(0)), &p, &pic)
        .unwrap();
    let host = g.checkpoint(0, "host").unwrap();
    let own = Studio::new(None, &p).unwrap();
    let uploaded = own.render(State::Host(&host), &p, &pic).unwrap();
    let (d, _) = canvas::diff(&on_gpu, &uploaded, THRESHOLD).unwrap();
    eprintln!("solver buffers vs upload: {} pixels differ", d.over);
    assert!(d.over as f64 <= 0.001 * d.pixels as f64);
}

/// Bad requests are errors that say what is wrong, not panics.
#[test]
fn render_errors_name_the_problem() {
    let (c, mut p) = case("heap", &[]);
    let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e:#}"));
    let r = Renderer::new(&ctx).unwrap();
    // A silhouette at a pixel so fine the texture would be too large.
    let up = Uploaded::new(&ctx, &c, &p).unwrap();
    let prep = r.prepare(&ctx, up.source(), &p).unwrap();
    let e = r.silhouette(&ctx, &prep, 0.0, 1e-7).unwrap_err();
    assert!(format!("{e:#}").contains("pixel too small"), "{e:#}");
    let pic = Picture {
        view: ViewKind::Shaded,
        width: 100_000,
        height: 10,
        camera: None,
        azimuth_deg: 0.0,
        pixel_m: 1e-4,
        title: String::new(),
    };
    let e = r.picture(&ctx, &prep, &pic, &p.render).unwrap_err();
    assert!(format!("{e:#}").contains("texture limit"), "{e:#}");
    // Without a base there is no silhouette.
    p.base_wall = None;
    let prep = r.prepare(&ctx, up.source(), &p).unwrap();
    let e = r.silhouette(&ctx, &prep, 0.0, 1e-4).unwrap_err();
    assert!(format!("{e:#}").contains("base"), "{e:#}");
}

/// A short run on the GPU backend: the angle in result.json comes from the GPU silhouettes
/// (and equals the exact raster's of the final state to 0.02 deg), and the stills are
/// rendered from the solver's buffers.
#[test]
fn gpu_backend_run_measures_on_gpu_silhouettes() {
    // The 60-particle heap of tests/cli.rs, cut short: the measurement works on any state.
    let sets: Vec<String> = [
        r#"stages=[{kind="run",name="fall",duration_s=0.02},{kind="release"},{kind="run",name="spread",duration_s=0.005}]"#,
        r#"render.stills=["shaded","silhouette"]"#,
        "render.video=[]",
        "render.width=160",
        "render.height=120",
    ]
    .map(String::from)
    .to_vec();
    let (sc, params) =
        scene::load(&data("tiny-heap.toml"), &sets).unwrap_or_else(|e| panic!("{e}"));
    let out = std::env::temp_dir().join(format!("repose-gpu-run-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let r = repose::run::run(
        &sc,
        params.clone(),
        &repose::run::RunOptions {
            out_dir: out.clone(),
            backend: repose::run::Backend::Gpu,
            progress: false,
            stage_lines: false,
            control: None,
        },
    )
    .unwrap_or_else(|e| panic!("{e:#}"));
    assert!(r.backend.starts_with("gpu"), "{}", r.backend);
    assert_eq!(r.silhouettes_from.as_deref(), Some("gpu"));
    let c = Checkpoint::load(&out.join("checkpoint_spread.json")).unwrap();
    let spheres: Vec<[f64; 4]> = c
        .particles
        .iter()
        .map(|q| [q.pos.x, q.pos.y, q.pos.z, q.radius])
        .collect();
    let (cpu, _, _) = repose::run::measure_spheres(&params, &spheres)
        .unwrap()
        .unwrap();
    let gpu = r.angle_deg.unwrap();
    eprintln!(
        "GPU run: {gpu:.4} deg on GPU silhouettes, {:.4} on the raster",
        cpu.angle_deg
    );
    assert!((gpu - cpu.angle_deg).abs() < 0.02);
    assert_eq!(r.renders, vec!["shaded.png", "silhouette.png"]);
    let img = canvas::read_png(&out.join("shaded.png")).unwrap();
    assert_eq!((img.width, img.height), (160, 120));
    assert!(coloured(&img) > 200, "the heap is drawn");
    let _ = std::fs::remove_dir_all(&out);
}

/// The camera and colour settings of the scene reach the picture: an orthographic camera
/// from above coloured by height (golden), and the log force scale changes the chains.
#[test]
fn golden_orthographic_height_and_log_force_scale() {
    let (c, p) = case(
        "heap",
        &[
            "render.camera=\"orthographic\"",
            "render.colour_by=\"height\"",
            "render.elevation_deg=60",
            "render.azimuth_deg=-45",
        ],
    );
    let s = studio(&p);
    let img = picture(&s, &c, &p, ViewKind::Shaded);
    check(&img, "heap_orthographic_height");
    let (c1, p1) = case("heap", &[]);
    let persp = picture(&studio(&p1), &c1, &p1, ViewKind::Shaded);
    let (d, _) = canvas::diff(&img, &persp, THRESHOLD).unwrap();
    assert!(d.over > img.pixels() / 10, "only {} pixels differ", d.over);
    let linear = picture(&studio(&p1), &c1, &p1, ViewKind::ForceChains);
    let (c2, p2) = case("heap", &["render.force_scale=\"log\""]);
    let log = picture(&studio(&p2), &c2, &p2, ViewKind::ForceChains);
    let (d, _) = canvas::diff(&linear, &log, THRESHOLD).unwrap();
    assert!(
        d.over > linear.pixels() / 100,
        "log scale changes {} pixels",
        d.over
    );
}
