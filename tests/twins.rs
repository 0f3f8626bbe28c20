//! ARCHITECTURE.md's twin rule: every WGSL entry point's CPU twin is findable by name. Each
//! shader's header comment (its leading `//` lines) lists its twins, one a line:
//!
//!     // CPU twin: kick_drift -> physics::step::kick_drift_one
//!     // CPU twin: sphere_vs -> none: render only (a picture; ...)
//!
//! This file checks, for every `.wgsl` under `shaders/`: that each `@compute`, `@vertex` and
//! `@fragment` entry point has a line (a twin, or `none:` with its reason), that each name a
//! line gives is a `fn` of that shader (helpers with twins are listed too), and that each
//! Rust path names a `fn` of that module in `src/` (and the types on the way). And, on the
//! GPU, that the lift law's two twins agree (`cylinder_lift_m`).

use std::path::PathBuf;

mod common;
use common::files::files_with_ext;

const TWIN: &str = "CPU twin:";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn ident(s: &str) -> String {
    s.trim_start()
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect()
}

/// The entry points of a shader: the `fn` after each stage attribute.
fn entry_points(src: &str) -> Vec<String> {
    let mut out = Vec::new();
    for stage in ["@compute", "@vertex", "@fragment"] {
        for (at, _) in src.match_indices(stage) {
            let rest = &src[at..];
            let f = rest.find("fn ").expect("a stage attribute before its fn");
            out.push(ident(&rest[f + 3..]));
        }
    }
    out
}

/// Whether `src` (WGSL or Rust) defines `fn name`.
fn defines_fn(src: &str, name: &str) -> bool {
    src.match_indices(&format!("fn {name}")).any(|(at, m)| {
        let next = src[at + m.len()..].chars().next();
        let before = src[..at].chars().next_back();
        matches!(next, Some('(') | Some('<'))
            && !before.is_some_and(|c| c.is_alphanumeric() || c == '_')
    })
}

/// One twin line: the WGSL function and its twin (a Rust path, or Err(reason) for none).
struct Line {
    wgsl: String,
    twin: Result<String, String>,
}

/// The twin lines of a shader's header (its leading comment lines).
fn twin_lines(file: &str, src: &str) -> Vec<Line> {
    let mut out = Vec::new();
    for l in src.lines().take_while(|l| l.trim_start().starts_with("//")) {
        let Some(at) = l.find(TWIN) else { continue };
        let body = l[at + TWIN.len()..].trim();
        let (wgsl, twin) = body.split_once("->").unwrap_or_else(|| {
            panic!("{file}: `{l}` is not `name -> path` or `name -> none: why`")
        });
        let twin = twin.trim();
        let twin = match twin.strip_prefix("none") {
            Some(why) => {
                let why = why.trim_start_matches(':').trim();
                assert!(why.len() > 8, "{file}: `{l}`: say why it has no CPU twin");
                Err(why.to_string())
            }
            None => Ok(twin.to_string()),
        };
        out.push(Line {
            wgsl: wgsl.trim().to_string(),
            twin,
        });
    }
    out
}

/// The Rust sources a module path's leading segments name (`physics::walls` is
/// src/physics/walls.rs; `physics` alone, a folder, is every file under it), and the
/// segments left (types, then the function).
fn scope(path: &str) -> (Vec<PathBuf>, Vec<String>) {
    let segs: Vec<String> = path.split("::").map(|s| s.trim().to_string()).collect();
    let mut at = root().join("src");
    let mut used = 0;
    let mut file = None;
    for s in &segs[..segs.len() - 1] {
        if file.is_some() {
            break;
        }
        if at.join(s).is_dir() {
            at = at.join(s);
        } else if at.join(format!("{s}.rs")).is_file() {
            file = Some(at.join(format!("{s}.rs")));
        } else {
            break;
        }
        used += 1;
    }
    let files = match file {
        Some(f) => vec![f],
        None => files_with_ext(&at, "rs"),
    };
    (files, segs[used..].to_vec())
}

/// Why a Rust path names no function (None: it does).
fn missing(path: &str) -> Option<String> {
    let (files, rest) = scope(path);
    if files.is_empty() || rest.is_empty() {
        return Some("names no module of src/".into());
    }
    let text: String = files
        .iter()
        .map(|f| std::fs::read_to_string(f).unwrap())
        .collect::<Vec<_>>()
        .join("\n");
    let (func, types) = rest.split_last().unwrap();
    for t in types {
        let has_type = text.lines().any(|l| {
            let l = l.trim_start();
            let l = l.strip_prefix("pub ").unwrap_or(l);
            (l.starts_with("impl") || l.starts_with("struct") || l.starts_with("enum"))
                && l.split(|c: char| !c.is_alphanumeric() && c != '_')
                    .any(|w| w == t)
        });
        if !has_type {
            return Some(format!("no `impl {t}`, `struct {t}` or `enum {t}` there"));
        }
    }
    if !defines_fn(&text, func) {
        return Some(format!("no `fn {func}` in {}", scope_name(&files)));
    }
    None
}

fn scope_name(files: &[PathBuf]) -> String {
    let src = root().join("src");
    match files {
        [f] => f.strip_prefix(&src).unwrap().display().to_string(),
        _ => format!("{} files", files.len()),
    }
}

#[test]
fn every_entry_point_names_its_cpu_twin() {
    let shaders = files_with_ext(&root().join("shaders"), "wgsl");
    assert!(shaders.len() > 10, "only {} shaders found", shaders.len());
    let (mut wrong, mut entries, mut twins) = (Vec::new(), 0, 0);
    for f in &shaders {
        let name = f.strip_prefix(root()).unwrap().display().to_string();
        let src = std::fs::read_to_string(f).unwrap();
        let lines = twin_lines(&name, &src);
        for e in entry_points(&src) {
            entries += 1;
            if !lines.iter().any(|l| l.wgsl == e) {
                wrong.push(format!(
                    "{name}: entry point {e} has no `// {TWIN} {e} -> ...` line"
                ));
            }
        }
        for l in &lines {
            if !defines_fn(&src, &l.wgsl) {
                wrong.push(format!("{name}: lists {}, which is no fn of it", l.wgsl));
            }
            if let Ok(path) = &l.twin {
                twins += 1;
                if let Some(why) = missing(path) {
                    wrong.push(format!("{name}: {} -> {path}: {why}", l.wgsl));
                }
            }
        }
    }
    assert!(
        entries > 20 && twins > 15,
        "{entries} entry points, {twins} twins: is the scan right?"
    );
    assert!(
        wrong.is_empty(),
        "the twin lines are wrong:\n{}",
        wrong.join("\n")
    );
}

/// The checks of this file catch what they should: a missing `fn`, a wrong type, a missing
/// module, an entry point without its line.
#[test]
fn the_twin_checks_catch_a_wrong_line() {
    assert!(missing("physics::walls::wall_contact").is_none());
    assert!(missing("physics::Solver::kick_drift").is_none());
    assert!(missing("physics::walls::no_such_fn").is_some());
    assert!(missing("physics::grid::NoSuchType::build").is_some());
    assert!(missing("no_such_room::f").is_some());
    let src = "// CPU twin: a -> physics::pair\n@compute @workgroup_size(1)\nfn a() {}\n@vertex\nfn b() {}\n";
    assert_eq!(entry_points(src), ["a", "b"]);
    let lines = twin_lines("t", src);
    assert_eq!(lines.len(), 1);
    assert_eq!(lines[0].twin.as_deref(), Ok("physics::pair"));
    assert!(defines_fn(src, "a") && !defines_fn(src, "ab"));
}

/// The lift law's twins: the GPU's cylinder (raised by integrate.wgsl's `cylinder_lift_m`
/// each step, in f32) stands where `physics::walls::cylinder_lift_m` puts it after the same
/// time, to f32 rounding of the sum; and the renderer draws it there
/// (`physics::walls::scene_cylinder_lift_m`).
/// The value of `const NAME: f32 = value;` in a shader.
fn wgsl_const(src: &str, name: &str) -> Option<f64> {
    let at = src.find(&format!("const {name}: f32 = "))?;
    let rest = &src[at..];
    let value = &rest[rest.find('=')? + 1..rest.find(';')?];
    value.trim().parse().ok()
}

/// The contact law's constants, once per language: each WGSL one equals its Rust twin (to
/// f32, the precision the shader holds it in).
#[test]
fn the_law_constants_match_their_twins() {
    use repose::physics::{contact, rolling};
    let src = std::fs::read_to_string(root().join("shaders/forces.wgsl")).unwrap();
    for (name, cpu) in [
        ("TSUJI_DAMPING", contact::TSUJI_DAMPING),
        ("EPSD_STIFFNESS", rolling::EPSD_STIFFNESS),
    ] {
        let gpu = wgsl_const(&src, name).unwrap_or_else(|| panic!("forces.wgsl has no {name}"));
        assert_eq!(
            gpu as f32, cpu as f32,
            "{name}: WGSL {gpu} against the CPU's {cpu}"
        );
    }
    assert_eq!(contact::TSUJI_DAMPING, 2.0 * (5.0f64 / 6.0).sqrt());
    assert_eq!(wgsl_const("const X: f32 = 2.5; // x", "X"), Some(2.5));
}

#[test]
fn gpu_cylinder_lift_matches_the_cpu_law() {
    use repose::gpu::{GpuContext, GpuSolver};
    use repose::physics::walls::cylinder_lift_m;
    let text = r#"
[simulation]
dt_s = 2e-6
[materials.particle]
diameter_m = 0.004
[base]
radius_m = 0.02
[cylinder]
height_m = 0.05
lift_speed_m_s = 0.05
[[particles]]
position_m = [0.0, 0.0, 0.01]
[[stages]]
kind = "run"
duration_s = 0.01
[measure]
enabled = false
"#;
    let (_, p) = repose::scene::load_str(text, "lift.toml", &[]).unwrap();
    let dt = p.dt_s;
    let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e:#}"));
    let mut g = GpuSolver::new(ctx, p).unwrap_or_else(|e| panic!("{e:#}"));
    assert_eq!(g.cylinder_lift_m(0).unwrap(), Some(0.0), "not lifting yet");
    g.release(0);
    let steps = 2_000;
    g.advance(steps).unwrap();
    let gpu = g.cylinder_lift_m(0).unwrap().unwrap();
    let cpu = cylinder_lift_m(0.05, steps as f64 * dt);
    assert!(
        (gpu / cpu - 1.0).abs() < 1e-3,
        "the GPU raised the cylinder {gpu} m, the law says {cpu} m"
    );
    let drawn = g.render_source(0).lift_m;
    assert!(
        (drawn / cpu - 1.0).abs() < 1e-12,
        "drawn at {drawn} m, the law says {cpu} m"
    );
}
