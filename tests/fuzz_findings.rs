//! What the fuzz harness (tests/fuzz.rs) found, each fixed and kept as a case of its own,
//! so that it stays fixed whatever the fuzz's seeds reach.

use std::path::PathBuf;

use repose::output::Checkpoint;
use repose::physics::Solver;
use repose::scene;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn fuzz_findings_stay_fixed() {
    // A file that is no scene (a sweep file) and a `--set` of the wrong type on a table it
    // lacks: serde met the set's field first and the error named "(scene)"; now the set.
    let sweep = std::fs::read_to_string(root().join("tests/data/tiny-sweep.toml")).unwrap();
    let e = scene::load_str(&sweep, "f.toml", &["fill.count=0.0".into()]).unwrap_err();
    assert_eq!(e.field, "fill.count", "{e}");
    assert!(
        e.message
            .starts_with("--set fill.count=0.0: invalid type: floating point"),
        "{e}"
    );
    // A NUL in a comment: the TOML parser's message is empty.
    let e = scene::load_str("#\0 x\nname = \"a\"\n", "f.toml", &[]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "f.toml:1: (syntax): the character '\\0' is not allowed here"
    );
    // File errors named the value as the field ("stages.x", "fill.-5") or nothing
    // ("stages."): now the key on the line, in the numbered block.
    for (text, want) in [
        (
            "[[stages]]\nkind = \"\"\n",
            "f.toml:2: stages.0.kind: unknown variant ``",
        ),
        (
            "[[stages]]\nkind = \"run\"\nduration_s = 1.0\n[[stages]]\nkind = \"x\"\n",
            "f.toml:5: stages.1.kind: unknown variant `x`",
        ),
        (
            "[fill]\ncount = -5\n",
            "f.toml:2: fill.count: invalid value: integer `-5`",
        ),
        (
            "[render]\nstills = [\"x\"]\n",
            "f.toml:2: render.stills: unknown variant `x`",
        ),
    ] {
        let e = scene::load_str(text, "f.toml", &[])
            .unwrap_err()
            .to_string();
        assert!(e.starts_with(want), "{e}");
    }
    // Fills that never ended: a box with no room for a particle inside the walls' gap (the
    // loose fill's region test skipped its try count), a lattice layer of 2.5e17 sites.
    let boxed = std::fs::read_to_string(root().join("scenes/bench/box-20k.toml")).unwrap();
    for (sets, want) in [
        (
            vec![
                "fill.packing=\"loose\"",
                "fill.count=1",
                "fill.box_m=[[0,0,0],[0.00401,0.00401,1.0]]",
            ],
            "no place in the region is far enough from its walls",
        ),
        (
            vec!["fill.count=10", "fill.box_m=[[-1e6,-1e6,0],[1e6,1e6,1.0]]"],
            "the fill region is 2.501e17 particle sites wide",
        ),
    ] {
        let sets: Vec<String> = sets.into_iter().map(String::from).collect();
        let (_, p) = scene::load_str(&boxed, "box.toml", &sets).unwrap();
        let e = Solver::new(p).err().expect("refused");
        assert!(e.contains(want), "{e}");
    }
    // A checkpoint whose particle names a material the scene lacks indexed out of range.
    let data = root().join("tests/data/heap");
    let (_, params) = scene::load(&data.join("scene.toml"), &[]).unwrap();
    let mut cp = Checkpoint::load(&data.join("checkpoint.json")).unwrap();
    cp.particles[3].material = 6;
    let mut s = Solver::new(params.clone()).unwrap();
    let e = cp.restore_into(&mut s).unwrap_err().to_string();
    let id = cp.particles[3].id;
    assert!(
        e.contains(&format!("particle {id} has material 6 (the scene has 2)")),
        "{e}"
    );
    cp.particles[3].material = 0;
    cp.particles[5].radius = -1.0;
    let e = cp.check_fits(&params).unwrap_err();
    let id = cp.particles[5].id;
    assert!(
        e.contains(&format!("particle {id} has a radius, mass or inertia")),
        "{e}"
    );
    // An element of a vector the file leaves to its default became a table.
    let text = "[[particles]]\nposition_m = [0.0, 0.0, 0.0]\n";
    let sets = ["particles.0.velocity_m_s.2=1.0".to_string()];
    let e = scene::load_str(text, "f.toml", &sets).unwrap_err();
    assert_eq!(e.field, "particles.0.velocity_m_s.2");
    assert!(
        e.message
            .contains("`particles.0.velocity_m_s` is not in the scene, so it has no element 2"),
        "{e}"
    );
}
