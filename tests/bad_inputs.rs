//! Bad inputs by class, each through the binary as a user would give it: every one must be
//! refused (exit 1) with `Error:` and a message that names what is wrong (the fragment
//! below), and none may panic. The table in docs/reliability.md is made from these cases
//! and cannot drift; after adding one, regenerate it with
//! `UPDATE_DOCS=1 scripts/test --test bad_inputs`; `BAD_INPUTS_SHOW=1` prints every message.

use std::path::{Path, PathBuf};

mod common;
use common::files::{repose, temp_dir, text};

/// One bad input: its class, the arguments (`{d}` is a folder of prepared files) and a
/// fragment the error must hold.
struct Case {
    class: &'static str,
    args: &'static [&'static str],
    want: &'static str,
}

const fn case(class: &'static str, args: &'static [&'static str], want: &'static str) -> Case {
    Case { class, args, want }
}

const SYNTAX: &str = "scene syntax and types";
const RANGE: &str = "values out of range";
const GEOMETRY: &str = "geometry that cannot be";
const PROCEDURE: &str = "stages and times";
const COST: &str = "runs that would not finish";
const SET: &str = "`--set`";
const VIEWS: &str = "measurement and pictures";
const FILES: &str = "files: missing, large, foreign, broken";
const CALIBRATE: &str = "calibration questions";
const RUNS: &str = "how runs are run: batches";

#[rustfmt::skip]
const CASES: &[Case] = &[
    // The scene file's syntax and types.
    case(SYNTAX, &["check", "{d}/syntax.toml"], "syntax.toml:2: (syntax)"),
    case(SYNTAX, &["check", "{d}/nul.toml"], "the character '\\0' is not allowed here"),
    case(SYNTAX, &["check", "{d}/unknown.toml"], "unknown field `diameter`"),
    case(SYNTAX, &["check", "{d}/type.toml"], "fill.count: invalid type: string"),
    case(SYNTAX, &["check", "{d}/variant.toml"], "stages.0.kind: unknown variant `sett`"),
    // Issue 25: a field under a release stage, refused, was named in the first stage.
    case(SYNTAX, &["check", "{d}/release-field.toml"], "release-field.toml:7: stages.1.max_time_s: unknown field `max_time_s`"),
    case(SYNTAX, &["check", "{d}/negative-count.toml"], "fill.count: invalid value: integer `-5`"),
    // Physical values out of their ranges.
    case(RANGE, &["check", "--set", "materials.particle.youngs_modulus_pa=-1"], "materials.particle.youngs_modulus_pa"),
    case(RANGE, &["check", "--set", "materials.particle.poisson_ratio=0.5"], "materials.particle.poisson_ratio"),
    case(RANGE, &["check", "--set", "materials.particle.restitution=1.5"], "materials.particle.restitution"),
    case(RANGE, &["check", "--set", "materials.particle.density_kg_m3=0"], "materials.particle.density_kg_m3"),
    case(RANGE, &["check", "--set", "materials.particle.sliding_friction=-0.1"], "materials.particle.sliding_friction"),
    case(RANGE, &["check", "--set", "materials.particle.diameter_m=nan"], "materials.particle.diameter_m"),
    case(RANGE, &["check", "--set", "materials.particle.diameter_range_m=[0.005, 0.004]"], "materials.particle.diameter_range_m"),
    case(RANGE, &["check", "--set", "simulation.dt_s=-1e-6"], "simulation.dt_s"),
    case(RANGE, &["check", "--set", "simulation.dt_rayleigh=1.5"], "simulation.dt_rayleigh"),
    case(RANGE, &["check", "--set", "simulation.gravity_m_s2=[0.0, 0.0, inf]"], "simulation.gravity_m_s2"),
    case(RANGE, &["check", "--set", "fill.temperature_k=0"], "fill.temperature_k"),
    case(RANGE, &["check", "--set", "fill.temperature_k=1e308"], "fill.temperature_k: 1e308 K: must be in (0, 10000] K"),
    case(RANGE, &["check", "--set", "physics.heat_time_scale=1e9"], "physics.heat_time_scale"),
    case(RANGE, &["check", "scenes/verify/hertz-impact.toml", "--set", "particles.0.velocity_m_s=[1e300, 0.0, 0.0]"], "a speed above 1000 m/s"),
    case(RANGE, &["check", "scenes/verify/hertz-impact.toml", "--set", "particles.0.angular_velocity_rad_s=[1e300, 0.0, 0.0]"], "a surface speed |omega| d/2 above 1000 m/s"),
    // Geometry that cannot be what the user meant.
    case(GEOMETRY, &["check", "--set", "base.radius_m=0"], "base.radius_m"),
    case(GEOMETRY, &["check", "--set", "cylinder.radius_m=0.0035", "--set", "fill.count=10"], "is not larger than the particle diameter"),
    case(GEOMETRY, &["check", "--set", "cylinder.height_m=0.01"], "above the cylinder's height_m"),
    case(GEOMETRY, &["check", "--set", "fill.count=5000001"], "fill.count"),
    case(GEOMETRY, &["check", "--set", "fill.box_m=[[0.0, 0.0, 0.0], [0.0, 0.1, 0.1]]"], "fill.box_m: need max > min on every axis"),
    case(GEOMETRY, &["check", "--set", "fill.loose_packing_fraction=0.5"], "fill.loose_packing_fraction"),
    case(GEOMETRY, &["check", "scenes/verify/hertz-impact.toml", "--set", "particles.0.position_m=[-0.0005, 0.0, 0.0]"], "particles.0 and particles.1 start overlapping"),
    case(GEOMETRY, &["check", "scenes/verify/wall-impact.toml", "--set", "particles.0.position_m=[0.0, 0.0, 0.001]"], "particles.0 starts 1.000e-3 m into planes.0"),
    case(GEOMETRY, &["check", "scenes/verify/creep.toml", "--set", "particles.0.position_m=[0.05, 0.0, 0.0005]"], "into the [base]"),
    case(GEOMETRY, &["check", "--set", "planes=[{point_m=[0.0,0.0,0.0], normal=[0.0,0.0,0.0]}]"], "planes.0.normal: must be a non-zero vector"),
    // Stages and times.
    case(PROCEDURE, &["check", "--set", "stages=[]"], "stages"),
    case(PROCEDURE, &["check", "--set", "stages=[{kind=\"settle\"}]"], "never released"),
    case(PROCEDURE, &["check", "--set", "stages.0.min_time_s=3.0"], "min_time_s"),
    case(PROCEDURE, &["check", "--set", "stages.0.max_time_s=0"], "stages.0.max_time_s"),
    case(PROCEDURE, &["check", "scenes/verify/hertz-impact.toml", "--set", "stages=[{kind=\"release\"}]"], "release"),
    case(PROCEDURE, &["check", "scenes/verify/hertz-impact.toml", "--set", "stages.0.duration_s=0"], "stages.0.duration_s"),
    case(PROCEDURE, &["check", "--set", "physics.heat_stages=[\"cooling\"]"], "physics.heat_stages"),
    case(PROCEDURE, &["check", "--set", "output.trace_stages=[\"cooling\"]"], "output.trace_stages"),
    case(PROCEDURE, &["check", "scenes/verify/hertz-impact.toml", "--set", "output.trace_particles=[7]"], "output.trace_particles"),
    // Runs that would not finish (refused by run; check prints the cost).
    case(COST, &["run", "--quiet", "--out", "{d}/cost", "--set", "simulation.dt_s=1e-12"], "years on the CPU"),
    case(COST, &["run", "--quiet", "--out", "{d}/cost", "--set", "stages.0.max_time_s=1e7"], "on the CPU"),
    case(COST, &["sweep", "{d}/endless.toml", "--quiet", "--out", "{d}/endless"], "the run could take up to"),
    case(RUNS, &["sweep", "{d}/endless.toml", "--quiet", "--out", "{d}/endless", "--batch", "0"], "--batch must be at least 1"),
    case(RUNS, &["tradeoff", "scenes/paper-default.toml", "--out", "{d}/tradeoff", "--batch", "0"], "--batch must be at least 1"),
    // Issue 25: a knob named twice ran and reported its rows twice; 100000 seeds were taken.
    case(RUNS, &["tradeoff", "scenes/paper-default.toml", "--out", "{d}/tradeoff", "--knobs", "dt,dt"], "--knobs dt,dt: dt is named twice"),
    case(RUNS, &["tradeoff", "scenes/paper-default.toml", "--out", "{d}/tradeoff", "--seeds", "100000"], "--seeds 100000: 2 to 1000"),
    case(RUNS, &["bench", "--cases", "", "--batch", "0", "--out", "{d}/bench.json"], "--batch must be at least 1"),
    case(COST, &["check", "--set", "simulation.dt_s=1e-3"], "simulation.dt_s"),
    // --set.
    case(SET, &["check", "--set", "fill.count"], "expected path=value"),
    // Issue 25: a name field given a number said "expected string only", naming no name.
    case(SET, &["check", "--set", "fill.packing=3"], "fill.packing: --set fill.packing=3: invalid type: unit variant, expected string only (one of: loose, lattice)"),
    // Issue 25: a field set on a release stage (which has none) was taken and ignored.
    case(SET, &["check", "scenes/paper-fast.toml", "--set", "stages.1.max_time_s=2"], "stages.1.max_time_s: --set stages.1.max_time_s=2: unknown field `max_time_s`, there are no fields"),
    // Issue 25: a stage's kind given a number said "expected variant identifier" alone.
    case(SET, &["check", "--set", "stages.0.kind=3"], "stages.0.kind: --set stages.0.kind=3: invalid type: integer `3`, expected variant identifier (one of: settle, release, run)"),
    // Issue 25: "invalid type: string" for numbers TOML cannot hold.
    case(SET, &["check", "--set", "fill.count=1e400"], "fill.count: --set fill.count=1e400: `1e400` is a number past what a scene holds"),
    case(SET, &["check", "--set", "fill.count=12345678901234567890123"], "`12345678901234567890123` is a number past what a scene holds (integers to 9223372036854775807"),
    case(SET, &["check", "--set", "materials.partcle.sliding_friction=0.9"], "materials.partcle: no wall, particle or fill uses the material `partcle` (in use: particle, wall)"),
    case(SET, &["check", "--set", "materials.partícula.rolling_friction=0.2"], "no wall, particle or fill uses the material `partícula`"),
    case(SET, &["check", "--set", "=1"], "bad path"),
    case(SET, &["check", "--set", "fill..count=1"], "bad path"),
    case(SET, &["check", "--set", "fill.count=-5"], "fill.count: --set fill.count=-5: invalid value: integer `-5`, expected usize"),
    case(SET, &["check", "--set", "fill.count=\"many\""], "fill.count: --set fill.count=\"many\": invalid type: string"),
    case(SET, &["check", "--set", "fill.colour=1"], "fill.colour: --set fill.colour=1: unknown field `colour`"),
    case(SET, &["check", "--set", "stages.9.kind=\"run\""], "stages.9.kind: --set stages.9.kind=\"run\": index 9 out of range"),
    case(SET, &["check", "scenes/verify/hertz-impact.toml", "--set", "particles.0.angular_velocity_rad_s.1=1.0"], "is not in the scene, so it has no element 1"),
    case(SET, &["check", "--set", "name.x=1"], "name.x: --set name.x=1: `x` is inside a value that is not a table"),
    case(SET, &["check", "--set", "physics.heat=1"], "physics.heat: --set physics.heat=1: invalid type: integer `1`, expected a boolean"),
    // Measurement and pictures.
    case(VIEWS, &["check", "--set", "measure.azimuths=0"], "measure.azimuths"),
    case(VIEWS, &["check", "--set", "measure.azimuths=361"], "measure.azimuths"),
    case(VIEWS, &["check", "--set", "measure.pixel_mm=0"], "measure.pixel_mm"),
    case(VIEWS, &["check", "--set", "measure.pixel_mm=0.0001"], "pixels across the base"),
    case(VIEWS, &["check", "--set", "render.width=9"], "render.width"),
    case(VIEWS, &["check", "--set", "render.height=100000"], "render.height"),
    case(VIEWS, &["check", "scenes/verify/hertz-impact.toml", "--set", "render.stills=[\"silhouette\"]"], "needs a base"),
    case(VIEWS, &["render", "{d}/run/checkpoint_run.json", "--out", "{d}/x.png", "--size", "9x9"], "[16, 8192]"),
    case(VIEWS, &["render", "{d}/run/checkpoint_run.json", "--out", "{d}/x.png", "--view", "xray"], "--view xray: not one of"),
    case(VIEWS, &["render", "{d}/run/checkpoint_run.json", "--out", "{d}/x.png", "--azimuth", "nan"], "--azimuth NaN: must be finite"),
    case(VIEWS, &["measure", "{d}/blank.png", "--pixel-mm", "0.1", "--base-mm", "5"], "no heap pixel"),
    case(VIEWS, &["measure", "{d}/white.png", "--pixel-mm", "0.1", "--base-mm", "5"], "no heap pixel (threshold 127, the heap taken as the dark side)"),
    case(VIEWS, &["measure", "{d}/black.png", "--invert", "--pixel-mm", "0.1", "--base-mm", "5"], "not a heap to measure: the heap would cover 100% of the frame"),
    case(VIEWS, &["measure", "{d}/blank.png", "--pixel-mm=-1", "--base-mm", "10"], "--pixel-mm -1: must be a length in mm"),
    case(VIEWS, &["measure", "{d}/blank.png", "--pixel-mm", "0.1", "--base-mm", "0"], "--base-mm 0: must be a length in mm"),
    case(VIEWS, &["measure", "{d}/cone.png", "--base-mm", "1e308"], "--base-mm 1e308: must be a length in mm, finite, > 0 and at most 100000"),
    case(VIEWS, &["measure", "{d}/cone.png", "--base-mm", "nan"], "--base-mm NaN: must be a length in mm"),
    case(VIEWS, &["measure", "{d}/cone.png", "--base-mm", "20", "--pixel-mm", "1e200"], "--pixel-mm 1e200: must be a length in mm, finite, > 0 and at most 1000"),
    case(VIEWS, &["measure", "{d}/cone.png", "--base-mm", "20", "--overlay", "{d}/cone.png"], "that is the input picture; the overlay never overwrites it"),
    case(VIEWS, &["measure", "{d}/cone.png", "--base-mm", "20", "--overlay", "{d}/./cone.png"], "that is the input picture; the overlay never overwrites it"),
    case(VIEWS, &["measure", "{d}/cone.png", "--base-mm", "20", "--pixel-mm", "0.1", "--centre-col", "5000"], "--centre-col 5000: outside the picture"),
    case(VIEWS, &["measure", "{d}/cone.png", "--base-mm", "20", "--centre-col=-3"], "--centre-col -3: outside the picture"),
    case(VIEWS, &["measure", "{d}/cone.png", "--base-mm", "20", "--roi", "10,10,5,5"], "--roi 10,10,5,5: must be x0 < x1"),
    case(VIEWS, &["measure", "{d}/cone.png", "--base-mm", "20", "--roi", "0,0,99999,10"], "--roi 0,0,99999,10: must be x0 < x1 <= 400"),
    case(VIEWS, &["measure", "{d}/cone.png", "--base-mm", "20", "--heap-point", "99999,1"], "--heap-point 99999,1: outside the picture"),
    // Files.
    case(FILES, &["check", "{d}/missing.toml"], "missing.toml: (file): cannot read: No such file"),
    case(FILES, &["check", "{d}/folder.toml"], "folder.toml: (file): cannot read"),
    case(FILES, &["check", "{d}/big.toml"], "big.toml: (file): cannot read: larger than 64 MiB"),
    case(FILES, &["check", "/dev/zero"], "larger than 64 MiB"),
    case(FILES, &["check", "{d}/binary.toml"], "binary.toml: (file): cannot read: stream did not contain valid UTF-8"),
    case(FILES, &["render", "{d}/missing.json", "--out", "{d}/x.png"], "cannot read checkpoint"),
    case(FILES, &["render", "{d}/scene-only/checkpoint.json", "--out", "{d}/x.png"], "not a repose checkpoint"),
    case(FILES, &["render", "{d}/cut/checkpoint_run.json", "--out", "{d}/x.png"], "not a repose checkpoint"),
    case(FILES, &["render", "{d}/lone/checkpoint_run.json", "--out", "{d}/x.png"], "name the scene with --scene"),
    case(FILES, &["render", "{d}/run/checkpoint_run.json", "--out", "{d}/x.png", "--scene", "scenes/verify/wall-impact.toml"], "was not made from this scene"),
    case(FILES, &["render", "{d}/run/checkpoint_run.json", "--out", "{d}/x.png", "--set", "materials.particle.youngs_modulus_pa=2e8"], "materials.0.youngs_modulus_pa: 100000000.0 against 200000000.0"),
    case(FILES, &["render", "{d}/run/checkpoint_run.json", "--out", "{d}/no-such-folder/x.png"], "cannot write"),
    // Issue 25: checkpoints that contradict themselves were exported as if whole, and an
    // export into a run's own vtk/ replaced its frames.
    case(FILES, &["export", "{d}/ghost/checkpoint_run.json", "--vtk", "{d}/vtk-ghost"], "a contact between particles 0 and 9, which are not both in it"),
    case(FILES, &["export", "{d}/more/checkpoint_run.json", "--vtk", "{d}/vtk-more"], "3 particles, but the scene makes 2"),
    case(FILES, &["export", "{d}/radius/checkpoint_run.json", "--vtk", "{d}/vtk-radius"], "particle 0 has radius 1e300 m"),
    case(FILES, &["export", "{d}/nan/checkpoint_run.json", "--vtk", "{d}/vtk-nan"], "in field `radius` (`NaN` is no JSON number"),
    case(FILES, &["export", "{d}/loads/checkpoint_run.json", "--vtk", "{d}/vtk-loads"], "1 loads for 2 particles"),
    case(FILES, &["render", "{d}/ghost/checkpoint_run.json", "--out", "{d}/x.png"], "a contact between particles 0 and 9"),
    case(FILES, &["export", "{d}/cold/checkpoint_run.json", "--vtk", "{d}/vtk-cold"], "particle 0 has a temperature of -5 K (a temperature is > 0 K)"),
    case(FILES, &["export", "{d}/run/checkpoint_run.json", "--vtk", "{d}/series"], "series: holds a ParaView series already"),
    case(FILES, &["measure", "{d}/huge.png", "--pixel-mm", "0.1", "--base-mm", "10"], "20000 x 20000 pixels is over the 67108864 pixels"),
    case(FILES, &["measure", "{d}/cut.png", "--pixel-mm", "0.1", "--base-mm", "10"], "cut.png"),
    case(FILES, &["measure", "{d}/syntax.toml", "--pixel-mm", "0.1", "--base-mm", "10"], "syntax.toml"),
    case(FILES, &["run", "--quiet", "--out", "{d}/syntax.toml/out"], "cannot create"),
    case(FILES, &["sweep", "{d}/syntax.toml", "--quiet"], "syntax.toml"),
    case(CALIBRATE, &["calibrate", "--target-angle", "35", "--vary", "materials.particle.sliding_friction", "--range", "0.1..1", "--vary", "materials.particle.rolling_friction", "--range", "0.05..0.3", "--out", "{d}/cal"], "every point of a curve meets it"),
    case(CALIBRATE, &["calibrate", "--target-angle", "35", "--target", "particles_final=140", "--vary", "materials.particle.sliding_friction", "--range", "0.1..1", "--out", "{d}/cal"], "met together only by chance"),
    case(CALIBRATE, &["calibrate", "--target-angle", "35", "--vary", "materials.particle.sliding_friction", "--out", "{d}/cal", "--range", "1..0.1"], "LO < HI"),
    case(CALIBRATE, &["calibrate", "--target-angle", "35", "--vary", "materials.particle.sliding_friction", "--out", "{d}/cal", "--range", "0.1-1"], "expected LO..HI"),
    // Issue 25: refused only after 6 runs, or (a negative end) not parsed.
    case(CALIBRATE, &["calibrate", "--target-angle", "95", "--vary", "materials.particle.sliding_friction", "--range", "0.1..1", "--out", "{d}/cal"], "target angle_deg = 95 deg (given): an angle of repose lies between 0 and 90 deg"),
    case(CALIBRATE, &["calibrate", "--target-angle=-5", "--vary", "materials.particle.sliding_friction", "--range", "0.1..1", "--out", "{d}/cal"], "target angle_deg = -5 deg (given): an angle of repose lies between 0 and 90 deg"),
    case(CALIBRATE, &["calibrate", "--target", "angle_dg=35", "--vary", "materials.particle.sliding_friction", "--range", "0.1..1", "--out", "{d}/cal"], "target angle_dg (given): not a number of result.json a calibration can aim at"),
    case(CALIBRATE, &["calibrate", "--target-angle", "35", "--vary", "materials.particle.sliding_friction", "--range", "-0.5..0.5", "--out", "{d}/cal"], "materials.particle.sliding_friction: -0.5 must be >= 0"),
    case(CALIBRATE, &["calibrate", "--target-angle", "35", "--vary", "materials.particle.sliding_friction", "--out", "{d}/cal", "--range", "0.1..1", "--range", "0.2..0.3"], "one range for each varied field"),
    case(CALIBRATE, &["calibrate", "--target-angle", "35", "--vary", "materials.particle.sliding_friction", "--out", "{d}/cal", "--range", "0.1..1", "--seeds", "1"], "--seeds 1: 2 to 1000"),
    case(CALIBRATE, &["calibrate", "--target-angle", "35", "--vary", "materials.particle.sliding_friction", "--out", "{d}/cal", "--range", "0.1..1", "--seeds", "10000000000"], "--seeds 10000000000: 2 to 1000"),
    case(CALIBRATE, &["calibrate", "--target-angle", "35", "--vary", "materials.particle.sliding_friction", "--out", "{d}/cal", "--range", "0.1..1", "--max-runs", "5"], "at least 4 probes of 3 seeds (12 runs)"),
    case(CALIBRATE, &["calibrate", "--target", "angle", "--vary", "materials.particle.sliding_friction", "--out", "{d}/cal", "--range", "0.1..1"], "--target angle: expected FIELD=VALUE"),
    case(CALIBRATE, &["calibrate", "--target", "angle_deg=steep", "--vary", "materials.particle.sliding_friction", "--out", "{d}/cal", "--range", "0.1..1"], "`steep` is not a number"),
    case(CALIBRATE, &["calibrate", "--target-angle", "nan", "--vary", "materials.particle.sliding_friction", "--out", "{d}/cal", "--range", "0.1..1"], "not a finite number"),
    case(CALIBRATE, &["calibrate", "--target-angle", "35", "--target-sd=-1", "--vary", "materials.particle.sliding_friction", "--out", "{d}/cal", "--range", "0.1..1"], "--target-sd -1"),
    case(CALIBRATE, &["calibrate", "--vary", "materials.particle.sliding_friction", "--out", "{d}/cal", "--range", "0.1..1"], "no target"),
    case(CALIBRATE, &["calibrate", "--photo", "{d}/white.png", "--vary", "materials.particle.sliding_friction", "--out", "{d}/cal", "--range", "0.1..1"], "--photo needs --base-mm"),
    case(CALIBRATE, &["calibrate", "--photo", "{d}/white.png", "--base-mm", "40", "--vary", "materials.particle.sliding_friction", "--out", "{d}/cal", "--range", "0.1..1"], "white.png"),
    case(CALIBRATE, &["calibrate", "--target-angle", "35", "--vary", "materials.particle.sliding_friction,materials.particle.sliding_friction", "--out", "{d}/cal", "--range", "0.1..1"], "--vary materials.particle.sliding_friction given twice"),
    case(CALIBRATE, &["calibrate", "--target-angle", "35", "--vary", "materials.particle.sliding_friction,", "--out", "{d}/cal", "--range", "0.1..1"], "no empty names"),
    case(CALIBRATE, &["calibrate", "--target-angle", "35", "--vary", "materials.particle.sliding_friction,materials.wall.sliding_fiction", "--out", "{d}/cal", "--range", "0.1..1"], "sliding_fiction"),
    case(CALIBRATE, &["calibrate", "--target-angle", "35", "--target-sd", "0.5", "--target-sd", "0.4", "--vary", "materials.particle.sliding_friction", "--out", "{d}/cal", "--range", "0.1..1"], "2 --target-sd for 1 target angles"),
    case(CALIBRATE, &["calibrate", "--target-angle", "35", "--vary", "materials.particle.sliding_friction", "--out", "{d}/cal", "--range", "0.1..1", "--predict", "{d}/nosuch.toml"], "nosuch.toml"),
    case(CALIBRATE, &["calibrate", "--target-angle", "35", "--base-mm", "40", "--vary", "materials.particle.sliding_friction", "--out", "{d}/cal", "--range", "0.1..1"], "give --photo IMG"),
];

/// The prepared files the cases name (`{d}/...`).
fn prepare(d: &Path) {
    let w = |name: &str, text: &str| std::fs::write(d.join(name), text).unwrap();
    w("syntax.toml", "name = \"x\"\n[fill\ncount = 3\n");
    w("nul.toml", "# a\0 comment\nname = \"x\"\n");
    w("unknown.toml", "[materials.particle]\ndiameter = 0.004\n");
    w("type.toml", "[fill]\ncount = \"many\"\n");
    w("variant.toml", "[[stages]]\nkind = \"sett\"\n");
    w(
        "release-field.toml",
        "[[stages]]\nkind = \"settle\"\nmax_time_s = 1.0\n\n[[stages]]\nkind = \"release\"\nmax_time_s = 2.0\n",
    );
    w("negative-count.toml", "[fill]\ncount = -5\n");
    std::fs::write(d.join("binary.toml"), [0xff, 0xfe, 0x00, 0x41]).unwrap();
    std::fs::create_dir_all(d.join("folder.toml")).unwrap();
    let big = std::fs::File::create(d.join("big.toml")).unwrap();
    big.set_len(65 << 20).unwrap();
    let scene = root().join("scenes/verify/hertz-impact.toml");
    w(
        "endless.toml",
        &format!(
            "scene = \"{}\"\nseeds = [1]\nset = ['stages=[{{kind=\"run\",duration_s=1.0}}]']\n\
             [[parameters]]\npath = \"simulation.dt_s\"\nvalues = [2e-7, 1e-13]\n",
            scene.display()
        ),
    );
    // A run's folder, and broken or foreign copies of its checkpoint.
    let run = d.join("run");
    let o = repose(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{o:?}");
    let cp = std::fs::read(run.join("checkpoint_run.json")).unwrap();
    for (dir, bytes) in [
        ("cut", &cp[..cp.len() / 2]),
        ("lone", &cp[..]),
        ("scene-only", &b"{\"name\": 1}"[..]),
    ] {
        std::fs::create_dir_all(d.join(dir)).unwrap();
        let name = if dir == "scene-only" {
            "checkpoint.json"
        } else {
            "checkpoint_run.json"
        };
        std::fs::write(d.join(dir).join(name), bytes).unwrap();
        if dir != "lone" {
            std::fs::copy(run.join("scene.toml"), d.join(dir).join("scene.toml")).unwrap();
        }
    }
    // Checkpoints that contradict themselves (issue 25: each was exported as if whole).
    let json: serde_json::Value = serde_json::from_slice(&cp).unwrap();
    let forged = |dir: &str, edit: &dyn Fn(&mut serde_json::Value)| {
        let mut v = json.clone();
        edit(&mut v);
        std::fs::create_dir_all(d.join(dir)).unwrap();
        std::fs::write(
            d.join(dir).join("checkpoint_run.json"),
            serde_json::to_vec(&v).unwrap(),
        )
        .unwrap();
        std::fs::copy(run.join("scene.toml"), d.join(dir).join("scene.toml")).unwrap();
    };
    forged("ghost", &|v| {
        v["contacts"] = serde_json::json!([[0, 9, {"partner": 9, "xi": [0.0, 0.0, 0.0],
            "mk": [0.0, 0.0, 0.0], "overlap_m": 1e-6, "normal_n": 1.0, "tangential_n": 0.0}]]);
    });
    forged("more", &|v| {
        let mut p = v["particles"][1].clone();
        p["id"] = serde_json::json!(2);
        v["particles"].as_array_mut().unwrap().push(p);
        for list in ["loads", "wall_contacts"] {
            if let Some(a) = v[list].as_array_mut().filter(|a| !a.is_empty()) {
                a.push(a[1].clone());
            }
        }
    });
    forged("radius", &|v| {
        v["particles"][0]["radius"] = serde_json::json!(1e300)
    });
    // A NaN written where JSON holds no such number (issue 25: the message named no field).
    let mut v = json.clone();
    v["particles"][0]["radius"] = serde_json::json!(12345.678);
    let text = serde_json::to_string(&v)
        .unwrap()
        .replacen("12345.678", "NaN", 1);
    std::fs::create_dir_all(d.join("nan")).unwrap();
    std::fs::write(d.join("nan").join("checkpoint_run.json"), text).unwrap();
    std::fs::copy(run.join("scene.toml"), d.join("nan").join("scene.toml")).unwrap();
    // A series already in a folder (as a run's own vtk/ holds).
    let cp_path = run.join("checkpoint_run.json");
    let series = d.join("series");
    let o = repose(&[
        "export",
        cp_path.to_str().unwrap(),
        "--vtk",
        series.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{o:?}");
    forged("cold", &|v| {
        v["particles"][0]["temp"] = serde_json::json!(-5.0)
    });
    forged("loads", &|v| {
        v["loads"].as_array_mut().unwrap().truncate(1);
    });
    // PNGs: blank, cut short, and one whose header claims 20000 x 20000 pixels.
    let blank = repose::image::png_io::encode_grey(64, 32, &[0u8; 64 * 32]).unwrap();
    std::fs::write(d.join("blank.png"), &blank).unwrap();
    std::fs::copy(d.join("blank.png"), d.join("black.png")).unwrap();
    let white = repose::image::png_io::encode_grey(64, 32, &[255u8; 64 * 32]).unwrap();
    std::fs::write(d.join("white.png"), &white).unwrap();
    std::fs::write(d.join("cut.png"), &blank[..blank.len() / 2]).unwrap();
    let huge = common::pixels::png_with_size(&blank, 20000, 20000);
    std::fs::write(d.join("huge.png"), &huge).unwrap();
    // A two-valued 35 deg cone, 200 px across, in a 400 x 300 frame.
    let mut cone = repose::measure::BinaryImage::new(400, 300);
    for r in 0..250 {
        for c in 0..400 {
            let (u, up) = ((c as f64 + 0.5 - 200.0).abs(), 250.0 - (r as f64 + 0.5));
            cone.set(
                c,
                r,
                u <= 100.0 && up <= (100.0 - u) * 35f64.to_radians().tan(),
            );
        }
    }
    repose::measure::write_png(&cone, &d.join("cone.png")).unwrap();
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn every_bad_input_is_refused_with_its_reason_and_none_panics() {
    let d = temp_dir("bad-inputs");
    prepare(&d);
    let dir = d.to_str().unwrap();
    let mut failures = Vec::new();
    for c in CASES {
        let args: Vec<String> = c.args.iter().map(|a| a.replace("{d}", dir)).collect();
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = repose(&args);
        let err = text(&o.stderr);
        let ok = o.status.code() == Some(1)
            && err.contains("Error:")
            && err.contains(c.want)
            && !err.contains("panicked");
        if std::env::var_os("BAD_INPUTS_SHOW").is_some() {
            eprintln!("repose {}\n  {}", c.args.join(" "), err.trim());
        }
        if !ok {
            failures.push(format!(
                "repose {}\n  status {:?}, wanted `{}` in:\n  {}",
                c.args.join(" "),
                o.status.code(),
                c.want,
                err.trim()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // Nothing half-written is left by the refusals.
    assert_eq!(
        common::files::files_with_ext(&d, "tmp"),
        Vec::<PathBuf>::new()
    );
    check_docs();
}

/// The docs table: each class, its inputs, how many were refused with their reason, panics.
fn table() -> String {
    let mut classes: Vec<&str> = Vec::new();
    for c in CASES {
        if !classes.contains(&c.class) {
            classes.push(c.class);
        }
    }
    let mut out = String::from(
        "| class | bad inputs | refused, naming the field or file and the reason | panics |\n\
         |---|---:|---:|---:|\n",
    );
    for k in &classes {
        let n = CASES.iter().filter(|c| c.class == *k).count();
        out.push_str(&format!("| {k} | {n} | {n} | 0 |\n"));
    }
    let n = CASES.len();
    out.push_str(&format!("| **all** | **{n}** | **{n}** | **0** |\n"));
    out
}

fn check_docs() {
    common::files::check_generated("docs/reliability.md", "bad_inputs", &table());
}
