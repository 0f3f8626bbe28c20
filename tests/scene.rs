//! Tests of the scene format (src/scene/): bad fields are named with their dotted path, allowed range and line, `--set` overrides reach the resolved
//! parameters, and the derived constants (E*, G*, beta, fill count) follow docs/model.md 1
//! and docs/procedure.md 1.

use std::f64::consts::PI;

use repose::scene::{self, load, load_str, SceneError, SimParams, Stage};

/// A minimal valid heap: two materials, base, cylinder, a fill and the three stages. Line
/// numbers matter to the tests below; keep the layout.
const GOOD: &str = r#"name = "t"

[simulation]
dt_s = 1e-6

[materials.particle]
diameter_m = 0.004
poisson_ratio = 0.25
restitution = 0.3
density_kg_m3 = 1137

[materials.wall]
poisson_ratio = 0.25

[base]
radius_m = 0.02

[cylinder]
height_m = 0.2

[fill]
count = 100
material = "particle"

[[stages]]
kind = "settle"
max_time_s = 1.0

[[stages]]
kind = "release"

[[stages]]
kind = "settle"
name = "run_off"
max_time_s = 2.0
"#;

fn ok(text: &str, sets: &[&str]) -> (scene::Scene, SimParams) {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    load_str(text, "t.toml", &sets).unwrap_or_else(|e| panic!("should load: {e}"))
}

fn fail(text: &str, sets: &[&str]) -> SceneError {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    match load_str(text, "t.toml", &sets) {
        Ok(_) => panic!("should fail:\n{text}\nwith sets {sets:?}"),
        Err(e) => e,
    }
}

/// `GOOD` with the (unique) line starting with `from` replaced by `to`.
fn edit(from: &str, to: &str) -> String {
    let n = GOOD.lines().filter(|l| l.starts_with(from)).count();
    assert_eq!(n, 1, "`{from}` must start exactly one line of GOOD");
    GOOD.lines()
        .map(|l| if l.starts_with(from) { to } else { l })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

/// 1-based line of the first line of `text` starting with `prefix`.
fn line_of(text: &str, prefix: &str) -> usize {
    text.lines()
        .position(|l| l.starts_with(prefix))
        .unwrap_or_else(|| panic!("no line starts with `{prefix}`"))
        + 1
}

fn mat(p: &SimParams, name: &str) -> usize {
    p.materials
        .iter()
        .position(|m| m.name == name)
        .unwrap_or_else(|| panic!("no material {name}"))
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

fn assert_field(e: &SceneError, field: &str, line: Option<usize>, needles: &[&str]) {
    assert_eq!(e.field, field, "{e}");
    assert_eq!(e.line, line, "{e}");
    assert_eq!(e.file, "t.toml");
    for n in needles {
        assert!(
            e.message.contains(n),
            "`{}` should contain `{n}`",
            e.message
        );
    }
    let shown = e.to_string();
    match line {
        Some(l) => assert!(
            shown.starts_with(&format!("t.toml:{l}: {field}: ")),
            "{shown}"
        ),
        None => assert!(shown.starts_with(&format!("t.toml: {field}: ")), "{shown}"),
    }
}

#[test]
fn good_scene_loads() {
    let (_, p) = ok(GOOD, &[]);
    assert_eq!(p.fill.as_ref().unwrap().count, 100);
    assert_eq!(p.stages.len(), 3);
}

#[test]
fn poisson_ratio_half_and_negative_are_rejected() {
    for v in ["0.5", "-0.1"] {
        // GOOD has two poisson lines: the first is the particle's.
        let t = GOOD.replacen("poisson_ratio = 0.25", &format!("poisson_ratio = {v}"), 1);
        let e = fail(&t, &[]);
        assert_field(
            &e,
            "materials.particle.poisson_ratio",
            Some(line_of(&t, "poisson_ratio")),
            &[v, "[0, 0.5)"],
        );
    }
    // 0 and 0.499 are allowed.
    ok(
        &GOOD.replacen("poisson_ratio = 0.25", "poisson_ratio = 0.0", 1),
        &[],
    );
    ok(
        &GOOD.replacen("poisson_ratio = 0.25", "poisson_ratio = 0.499", 1),
        &[],
    );
}

#[test]
fn poisson_of_the_wall_names_the_wall() {
    // The second material: the line must be the one in [materials.wall], not the particle's.
    let t = GOOD.replace(
        "[materials.wall]\npoisson_ratio = 0.25",
        "[materials.wall]\npoisson_ratio = 0.5",
    );
    let e = fail(&t, &[]);
    let want = line_of(&t, "[materials.wall]") + 1;
    assert_field(
        &e,
        "materials.wall.poisson_ratio",
        Some(want),
        &["[0, 0.5)"],
    );
}

#[test]
fn restitution_above_one_is_rejected() {
    let t = edit("restitution", "restitution = 1.2");
    let e = fail(&t, &[]);
    assert_field(
        &e,
        "materials.particle.restitution",
        Some(line_of(&t, "restitution")),
        &["1.2", "[0, 1]"],
    );
    ok(&edit("restitution", "restitution = 1.0"), &[]);
    ok(&edit("restitution", "restitution = 0.0"), &[]);
}

#[test]
fn negative_density_is_rejected() {
    let t = edit("density_kg_m3", "density_kg_m3 = -1137");
    let e = fail(&t, &[]);
    assert_field(
        &e,
        "materials.particle.density_kg_m3",
        Some(line_of(&t, "density_kg_m3")),
        &["-1137", "positive"],
    );
}

#[test]
fn zero_diameter_is_rejected() {
    let t = edit("diameter_m", "diameter_m = 0.0");
    let e = fail(&t, &[]);
    assert_field(
        &e,
        "materials.particle.diameter_m",
        Some(line_of(&t, "diameter_m")),
        &["positive"],
    );
}

#[test]
fn dt_at_or_above_the_rayleigh_time_is_rejected() {
    let (_, p) = ok(GOOD, &[]);
    let tr = p.rayleigh_time_s;
    // Exactly T_R (Rust prints the shortest string that parses back to the same f64),
    // and above it.
    for dt in [tr, 2.0 * tr, 1e-4] {
        let t = edit("dt_s", &format!("dt_s = {dt:e}"));
        let e = fail(&t, &[]);
        assert_field(
            &e,
            "simulation.dt_s",
            Some(line_of(&t, "dt_s")),
            &["Rayleigh time", &format!("{tr:.3e}")],
        );
    }
    // Just below it is allowed.
    let below = tr * (1.0 - 1e-9);
    let (_, p) = ok(&edit("dt_s", &format!("dt_s = {below:e}")), &[]);
    assert_eq!(p.dt_s, below);
    // dt_rayleigh outside (0, 1) names that field.
    let t = edit("dt_s", "dt_rayleigh = 1.0");
    let e = fail(&t, &[]);
    assert_field(
        &e,
        "simulation.dt_rayleigh",
        Some(line_of(&t, "dt_rayleigh")),
        &["(0, 1)"],
    );
    let (_, p) = ok(&edit("dt_s", "dt_rayleigh = 0.5"), &[]);
    assert!(rel(p.dt_s, 0.5 * p.rayleigh_time_s) < 1e-12);
}

#[test]
fn fill_with_count_and_column_height_is_rejected() {
    let t = edit("count", "count = 100\ncolumn_height_m = 0.07");
    let e = fail(&t, &[]);
    assert_field(
        &e,
        "fill.count",
        Some(line_of(&t, "count")),
        &["count", "column_height_m", "not both"],
    );
    // Neither is an error too.
    let t = edit("count", "");
    let e = fail(&t, &[]);
    assert_eq!(e.field, "fill.count");
}

#[test]
fn release_without_a_cylinder_is_rejected() {
    // The release is the first stage here, so the line of the first `kind` is the right one.
    let t = GOOD
        .replace("[cylinder]\nheight_m = 0.2\n", "")
        .replace(
            "[fill]\n",
            "[fill]\nbox_m = [[-0.01, -0.01, 0.0], [0.01, 0.01, 0.05]]\n",
        )
        .replace("[[stages]]\nkind = \"settle\"\nmax_time_s = 1.0\n\n", "");
    let e = fail(&t, &[]);
    assert_field(
        &e,
        "stages.0.kind",
        Some(line_of(&t, "kind = \"release\"")),
        &["release", "[cylinder]"],
    );
}

#[test]
fn release_without_a_cylinder_in_a_later_stage_has_its_own_line() {
    let t = GOOD.replace("[cylinder]\nheight_m = 0.2\n", "").replace(
        "[fill]\n",
        "[fill]\nbox_m = [[-0.01, -0.01, 0.0], [0.01, 0.01, 0.05]]\n",
    );
    let e = fail(&t, &[]);
    assert_field(
        &e,
        "stages.1.kind",
        Some(line_of(&t, "kind = \"release\"")),
        &["release", "[cylinder]"],
    );
}

#[test]
fn unknown_material_lists_the_known_ones() {
    let t = edit("material = \"particle\"", "material = \"steel\"");
    let e = fail(&t, &[]);
    assert_field(
        &e,
        "fill.material",
        Some(line_of(&t, "material = \"steel\"")),
        &["steel", "particle", "wall"],
    );
    // A wall material too.
    let t = edit("radius_m", "radius_m = 0.02\nmaterial = \"glass\"");
    let e = fail(&t, &[]);
    assert_field(
        &e,
        "base.material",
        Some(line_of(&t, "material = \"glass\"")),
        &["glass", "particle, wall"],
    );
}

#[test]
fn unknown_field_is_named() {
    let t = edit("restitution", "restitution = 0.3\nrestitusion = 0.4");
    let e = fail(&t, &[]);
    assert!(e.field.contains("restitusion"), "{e}");
    assert!(e.message.contains("restitusion"), "{e}");
    assert!(e.message.contains("unknown field"), "{e}");
    assert_eq!(e.line, Some(line_of(&t, "restitusion")), "{e}");
    // In a table without a typo'd sibling, and a whole unknown table.
    let t = GOOD.to_string() + "\n[camera]\nzoom = 2\n";
    let e = fail(&t, &[]);
    assert!(e.message.contains("camera"), "{e}");
    // A wrong stage kind.
    let t = edit("kind = \"release\"", "kind = \"remove\"");
    let e = fail(&t, &[]);
    assert!(e.message.contains("remove"), "{e}");
}

#[test]
fn unknown_field_that_exists_elsewhere_has_its_own_line() {
    // `radius_m` is a field of [base] but not of [fill].
    let t = edit("count", "count = 100\nradius_m = 0.01");
    let e = fail(&t, &[]);
    assert_eq!(e.line, Some(line_of(&t, "count") + 1), "{e}");
    assert_eq!(e.field, "fill.radius_m", "{e}");
}

#[test]
fn toml_syntax_error_gives_the_line() {
    for (bad, needle) in [
        ("diameter_m = = 0.004", "diameter_m"),
        ("diameter_m = 0.004 0.005", "diameter_m"),
        ("[materials.particle", "[materials.particle]"),
        ("foo", "count"),
    ] {
        let t = match needle {
            "diameter_m" => edit("diameter_m", bad),
            "[materials.particle]" => GOOD.replace("[materials.particle]", bad),
            _ => edit("count", &format!("count = 100\n{bad}")),
        };
        let e = fail(&t, &[]);
        assert_eq!(e.field, "(syntax)", "{e}");
        let want = line_of(&t, bad);
        assert_eq!(e.line, Some(want), "{bad}: {e}");
        assert!(
            e.to_string().starts_with(&format!("t.toml:{want}: ")),
            "{e}"
        );
    }
}

#[test]
fn toml_syntax_error_at_line_start_gives_the_line() {
    // A duplicate table header: the error span starts at the `[`.
    let t = GOOD.to_string() + "[materials.particle]\n";
    let e = fail(&t, &[]);
    assert_eq!(e.field, "(syntax)", "{e}");
    assert_eq!(e.line, Some(t.lines().count()), "{e}");
}

// ---------------------------------------------------------------------------------------
// --set

#[test]
fn set_sliding_friction_changes_the_pair() {
    let (_, p0) = ok(GOOD, &[]);
    let (sc, p) = ok(GOOD, &["materials.particle.sliding_friction=1.0"]);
    let (a, w) = (mat(&p, "particle"), mat(&p, "wall"));
    assert_eq!(p0.pair(a, a).mu_s, 0.35);
    assert_eq!(p.pair(a, a).mu_s, 1.0);
    // Mixed pairs take the mean (src/scene.rs PairParams); the wall pair is untouched.
    assert!((p.pair(a, w).mu_s - 0.675).abs() < 1e-12);
    assert_eq!(p.pair(a, w).mu_s, p.pair(w, a).mu_s);
    assert_eq!(p.pair(w, w).mu_s, 0.35);
    assert_eq!(sc.materials["particle"].sliding_friction, 1.0);
    // A set of a field absent from the file creates it.
    let (_, p) = ok(GOOD, &["materials.wall.sliding_friction=0.55"]);
    assert_eq!(p.pair(mat(&p, "wall"), mat(&p, "wall")).mu_s, 0.55);
}

#[test]
fn set_indexes_arrays() {
    let (sc, p) = ok(
        GOOD,
        &["stages.0.max_time_s=0.5", "stages.2.name=\"after\""],
    );
    match &p.stages[0] {
        Stage::Settle { max_time_s, .. } => assert_eq!(*max_time_s, 0.5),
        s => panic!("{s:?}"),
    }
    // The others are untouched.
    match &p.stages[2] {
        Stage::Settle {
            max_time_s, name, ..
        } => {
            assert_eq!(*max_time_s, 2.0);
            assert_eq!(name, "after");
        }
        s => panic!("{s:?}"),
    }
    match &sc.stages[0] {
        Stage::Settle { max_time_s, .. } => assert_eq!(*max_time_s, 0.5),
        s => panic!("{s:?}"),
    }
    // Later sets win.
    let (_, p) = ok(GOOD, &["simulation.seed=5", "simulation.seed=7"]);
    assert_eq!(p.seed, 7);
    // A string value without quotes is taken as a string.
    let (_, p) = ok(GOOD, &["name=plain"]);
    assert_eq!(p.name, "plain");
}

#[test]
fn bad_set_path_is_an_error() {
    for s in [
        "stages.9.x=1",
        "stages.x.kind=1",
        "name.x=1",
        "no_equals_sign",
        "a..b=1",
    ] {
        let e = fail(GOOD, &[s]);
        assert_eq!(e.line, None, "{s}: {e}");
        assert!(!e.message.is_empty());
    }
    let e = fail(GOOD, &["stages.9.x=1"]);
    assert!(e.field.contains("stages.9.x"), "{e}");
    assert!(e.message.contains('9') && e.message.contains('3'), "{e}");
    // A set path that lands on an unknown field is caught by the schema.
    let e = fail(GOOD, &["materials.particle.poisson=0.3"]);
    assert!(e.message.contains("poisson"), "{e}");
}

#[test]
fn set_of_an_invalid_value_names_the_field_and_no_line() {
    let e = fail(GOOD, &["materials.particle.poisson_ratio=0.7"]);
    assert_field(
        &e,
        "materials.particle.poisson_ratio",
        None,
        &["0.7", "[0, 0.5)"],
    );
    // Also when the file does not give the field at all.
    let e = fail(GOOD, &["materials.wall.restitution=2"]);
    assert_field(&e, "materials.wall.restitution", None, &["[0, 1]"]);
}

#[test]
fn set_of_the_wrong_type_names_the_field_the_value_and_the_type() {
    // Before issue 13 these named "(scene)" or the value as the field.
    for (set, field, needles) in [
        (
            "fill.count=abc",
            "fill.count",
            ["\"abc\"", "expected usize"],
        ),
        ("fill.count=-5", "fill.count", ["-5", "expected usize"]),
        (
            "simulation.seed=1.5",
            "simulation.seed",
            ["1.5", "expected u64"],
        ),
        (
            "materials.particle.density_kg_m3=\"x\"",
            "materials.particle.density_kg_m3",
            ["\"x\"", "expected f64"],
        ),
        (
            "stages.0.max_time_s=\"a\"",
            "stages.0.max_time_s",
            ["\"a\"", "expected f64"],
        ),
        (
            "simulation.nope=3",
            "simulation.nope",
            ["unknown field `nope`", "dt_s"],
        ),
    ] {
        let e = fail(GOOD, &[set]);
        assert_field(&e, field, None, &needles);
        assert!(e.message.contains(&format!("--set {set}")), "{e}");
    }
    // The first of several overrides that breaks it is the one named.
    let e = fail(
        GOOD,
        &["fill.count=50", "simulation.seed=x", "fill.count=y"],
    );
    assert_eq!(e.field, "simulation.seed", "{e}");
}

// ---------------------------------------------------------------------------------------
// Derived constants (docs/model.md 1, docs/procedure.md 1)

#[test]
fn pair_moduli_of_table_1() {
    let (_, p) = ok(GOOD, &[]);
    let (e, nu) = (1e8, 0.25);
    for (a, b) in [
        ("particle", "particle"),
        ("particle", "wall"),
        ("wall", "wall"),
    ] {
        let pp = p.pair(mat(&p, a), mat(&p, b));
        let e_star = e / (2.0 * (1.0 - nu * nu));
        let g_star = e / (4.0 * (2.0 - nu) * (1.0 + nu));
        assert!(
            rel(pp.e_star, e_star) < 1e-12,
            "{a}-{b}: E* {} vs {e_star}",
            pp.e_star
        );
        assert!(
            rel(pp.g_star, g_star) < 1e-12,
            "{a}-{b}: G* {} vs {g_star}",
            pp.g_star
        );
    }
    // Shear modulus and Rayleigh time (docs/model.md 1.5), by hand.
    let m = &p.materials[mat(&p, "particle")];
    let g = e / (2.0 * (1.0 + nu));
    assert!(rel(m.shear_modulus_pa, g) < 1e-12);
    let tr = PI * 0.002 * (1137.0 / g).sqrt() / (0.1631 * nu + 0.8766);
    assert!(
        rel(p.rayleigh_time_s, tr) < 1e-12,
        "{} vs {tr}",
        p.rayleigh_time_s
    );
}

#[test]
fn pair_moduli_of_unlike_materials() {
    // A soft particle on a stiff wall: E* and G* from the two-sided formulas.
    let t = GOOD.replace(
        "[materials.wall]\npoisson_ratio = 0.25",
        "[materials.wall]\npoisson_ratio = 0.3\nyoungs_modulus_pa = 7e10",
    );
    let (_, p) = ok(&t, &[]);
    let pp = p.pair(mat(&p, "particle"), mat(&p, "wall"));
    let (e1, n1, e2, n2) = (1e8, 0.25, 7e10, 0.3);
    let e_star = 1.0 / ((1.0 - n1 * n1) / e1 + (1.0 - n2 * n2) / e2);
    let g_star = 1.0 / (2.0 * (2.0 - n1) * (1.0 + n1) / e1 + 2.0 * (2.0 - n2) * (1.0 + n2) / e2);
    assert!(rel(pp.e_star, e_star) < 1e-12);
    assert!(rel(pp.g_star, g_star) < 1e-12);
}

#[test]
fn beta_of_restitution() {
    assert_eq!(scene::beta_of(0.0), -1.0);
    assert_eq!(scene::beta_of(1.0), 0.0);
    let l = 0.3f64.ln();
    let want = l / (l * l + PI * PI).sqrt();
    assert!(rel(scene::beta_of(0.3), want) < 1e-12);
    assert!(want < -0.35 && want > -0.37); // about -0.358
                                           // Through the resolved pair, for both materials at e.
    for (e, want) in [(0.0, -1.0), (1.0, 0.0), (0.3, want)] {
        let t = GOOD
            .replace("restitution = 0.3", &format!("restitution = {e:?}"))
            .replace(
                "[materials.wall]\n",
                &format!("[materials.wall]\nrestitution = {e:?}\n"),
            );
        let (_, p) = ok(&t, &[]);
        let b = p.pair(mat(&p, "particle"), mat(&p, "wall")).beta;
        assert!((b - want).abs() < 1e-12, "e = {e}: beta = {b}, want {want}");
    }
}

#[test]
fn column_height_gives_the_count() {
    // Cylinder radius from the base (0.02 m), d = 4 mm: 0.6 pi R^2 H / V_p.
    for (h, r) in [(0.07, 0.02), (0.05, 0.02), (0.07, 0.035)] {
        let t = edit("count", &format!("column_height_m = {h:?}"))
            .replace("radius_m = 0.02", &format!("radius_m = {r:?}"));
        let (_, p) = ok(&t, &[]);
        let vp = PI / 6.0 * 0.004f64.powi(3);
        let want = (0.6 * PI * r * r * h / vp).round() as usize;
        assert_eq!(p.fill.as_ref().unwrap().count, want, "H = {h}, R = {r}");
    }
    // The default heap's 1,500 particles stand about 0.067 m: 0.07 m gives about 1,575.
    let (_, p) = ok(&edit("count", "column_height_m = 0.07"), &[]);
    assert_eq!(p.fill.as_ref().unwrap().count, 1575);
    // A non-positive height is rejected with its field.
    let t = edit("count", "column_height_m = 0.0");
    let e = fail(&t, &[]);
    assert_field(
        &e,
        "fill.column_height_m",
        Some(line_of(&t, "column_height_m")),
        &["positive"],
    );
}

#[test]
fn set_with_spaces_around_the_equals_sign_reports_no_line() {
    // apply_set trims the path, so the value is applied; the error must still say so.
    let e = fail(GOOD, &["materials.particle.poisson_ratio = 0.7"]);
    assert_eq!(e.field, "materials.particle.poisson_ratio", "{e}");
    assert_eq!(e.line, None, "{e}");
}

#[test]
fn heat_and_trace_stages_name_real_stages_and_the_scale_is_in_range() {
    for field in ["physics.heat_stages", "output.trace_stages"] {
        let e = fail(GOOD, &[&format!("{field}=[\"run_off\", \"heat\"]")]);
        assert_eq!(e.field, field, "{e}");
        // The stages by name: the first settle's default name, the release, the run-off.
        assert!(
            e.message.contains("`heat`") && e.message.contains("settle, release, run_off"),
            "{e}"
        );
        let (_, p) = ok(GOOD, &[&format!("{field}=[\"run_off\"]")]);
        let got = if field.starts_with("physics") {
            p.heat_stages
        } else {
            p.output.trace_stages
        };
        assert_eq!(got, Some(vec!["run_off".to_string()]));
    }
    for bad in ["0.5", "2e6", "nan"] {
        let e = fail(GOOD, &[&format!("physics.heat_time_scale={bad}")]);
        assert_eq!(e.field, "physics.heat_time_scale", "{e}");
        assert!(e.message.contains("[1, 1e6]"), "{e}");
    }
    let (_, p) = ok(GOOD, &["physics.heat_time_scale=1e4"]);
    assert_eq!(p.heat_time_scale, 1e4);
    assert_eq!(ok(GOOD, &[]).1.heat_time_scale, 1.0);
}

/// Issue 11: an override of the time step by either field replaces the other, so the
/// blow-up advice (`--set simulation.dt_rayleigh=0.1`) works on a scene that sets `dt_s`.
#[test]
fn time_step_override_by_either_field_replaces_the_other() {
    let (_, p) = scene::load(
        &scene::shipped("scenes/paper-default.toml"),
        &["simulation.dt_rayleigh=0.1".to_string()],
    )
    .expect("dt_rayleigh over a scene's dt_s");
    assert!(
        (p.dt_s / p.rayleigh_time_s - 0.1).abs() < 1e-12,
        "{}",
        p.dt_s
    );
    let (_, p) = scene::load(
        &scene::shipped("tests/data/tiny-heap.toml"),
        &["simulation.dt_s=2e-6".to_string()],
    )
    .expect("dt_s over a scene's dt_rayleigh");
    assert_eq!(p.dt_s, 2e-6);
    // In the file itself, both stay an error.
    let text = "name = \"x\"\n[simulation]\ndt_s = 1e-6\ndt_rayleigh = 0.1\n[materials.particle]\ndiameter_m = 0.004\n[[particles]]\nposition_m = [0.0, 0.0, 0.01]\n";
    let e = scene::load_str(text, "both.toml", &[]).expect_err("both given");
    assert!(e.to_string().contains("not both"), "{e}");
}

/// scenes/paper-fast.toml is paper-default with the time step at 0.5 T_R (the cheapest
/// method within the noise of docs/tradeoff/) and no pictures, nothing else changed.
#[test]
fn paper_fast_is_paper_default_at_half_the_rayleigh_time() {
    let (fs, fast) = load(&scene::shipped("scenes/paper-fast.toml"), &[]).unwrap();
    let (ds, default) = load(&scene::shipped("scenes/paper-default.toml"), &[]).unwrap();
    assert!((fast.dt_s / fast.rayleigh_time_s - 0.5).abs() < 1e-12);
    assert_eq!(fast.rayleigh_time_s, default.rayleigh_time_s);
    assert!(fs.render.stills.is_empty() && fs.render.video.is_empty());
    // The same heap: serialise both scenes with the differing fields set alike.
    let same = |mut s: scene::Scene| {
        s.name = None;
        s.simulation.dt_s = None;
        s.simulation.dt_rayleigh = None;
        s.render = Default::default();
        toml::to_string(&s).unwrap()
    };
    assert_eq!(same(fs), same(ds));
}

// ---------------------------------------------------------------------------------------
// Scenes that cannot be what the user meant (issue 13)

/// `GOOD` without its `[[stages]]` (the default: one 0.1 s run).
fn good_without_stages() -> String {
    GOOD[..GOOD.find("[[stages]]").unwrap()].to_string()
}

#[test]
fn a_measured_cylinder_that_is_never_released_is_rejected() {
    // No stages: the default 0.1 s run would measure the column inside its cylinder.
    let e = fail(&good_without_stages(), &[]);
    assert_eq!(e.field, "stages", "{e}");
    for n in ["never released", "no [[stages]]", "measure.enabled = false"] {
        assert!(
            e.message.contains(n),
            "`{}` should contain `{n}`",
            e.message
        );
    }
    // Stages, but none releases it.
    let t = GOOD.replace("kind = \"release\"", "kind = \"run\"\nduration_s = 0.01");
    let e = fail(&t, &[]);
    assert_eq!(e.field, "stages", "{e}");
    assert!(e.message.contains("no stage has kind = \"release\""), "{e}");
    // Not measured (a packed column, say for heat): a cylinder may stay.
    ok(&good_without_stages(), &["measure.enabled=false"]);
    ok(&t, &["measure.enabled=false"]);
}

#[test]
fn a_settle_whose_minimum_passes_its_cap_is_rejected() {
    let e = fail(GOOD, &["stages.0.min_time_s=1.5"]);
    assert_eq!(e.field, "stages.0.min_time_s", "{e}");
    assert!(e.message.contains("above max_time_s = 1 s"), "{e}");
    // Equal is allowed: the stage runs exactly that long.
    ok(GOOD, &["stages.0.min_time_s=1.0"]);
}

#[test]
fn a_fill_taller_than_its_cylinder_is_rejected_with_the_count_that_fits() {
    // 40 mm cylinder 0.2 m high, 4 mm spheres at the loose packing 0.3 over the 36 mm the
    // centres may take: (0.2 - 0.004) m x 0.3 x pi 0.018^2 / (pi/6 0.004^3) = about 1,786.
    let e = fail(GOOD, &["fill.count=5000"]);
    assert_eq!(e.field, "fill.count", "{e}");
    assert!(e.message.contains("spill over"), "{e}");
    let fits: f64 = e
        .message
        .split("allowed: about ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no count in `{}`", e.message));
    // The count it names loads, one more than a few percent beyond it does not.
    assert!((1750.0..1820.0).contains(&fits), "{fits}");
    ok(GOOD, &[&format!("fill.count={fits}")]);
    fail(GOOD, &[&format!("fill.count={}", (fits * 1.03) as usize)]);
    // A taller cylinder takes 5,000.
    ok(GOOD, &["fill.count=5000", "cylinder.height_m=0.6"]);
}

#[test]
fn a_default_material_is_what_an_empty_material_table_reads_as() {
    // Material::default (the study's Table 1 for the report) and serde's defaults agree.
    let read: scene::Material = toml::from_str("").unwrap();
    let made = scene::Material::default();
    assert_eq!(format!("{read:?}"), format!("{made:?}"));
    assert_eq!((made.sliding_friction, made.rolling_friction), (0.35, 0.15));
}
