//! ParaView output (issue 14): the VTK XML files parse back with `vtkio`'s reader and hold
//! every particle and contact of the state with their values; the `.pvd` collection lists
//! each frame's three parts at the frames' simulated times; `repose export` writes the
//! committed test checkpoints.

use std::path::Path;

use repose::output::Checkpoint;
use vtkio::model::{Attribute, DataSet, IOBuffer, Piece, PolyDataPiece, VertexNumbers};

mod common;
use common::files::{repose, show, temp_dir};

/// The one inline PolyData piece of a `.vtp` file, read back.
fn piece(path: &Path) -> PolyDataPiece {
    let text = std::fs::read(path).unwrap();
    let vtk =
        vtkio::Vtk::parse_xml(&text[..]).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    match vtk.data {
        DataSet::PolyData { mut pieces, .. } => match pieces.remove(0) {
            Piece::Inline(p) => *p,
            other => panic!("{}: not inline: {other:?}", path.display()),
        },
        other => panic!("{}: not PolyData: {other:?}", path.display()),
    }
}

fn f64s(b: &IOBuffer) -> Vec<f64> {
    match b {
        IOBuffer::F64(v) => v.clone(),
        other => panic!("not f64: {other:?}"),
    }
}

/// A named array of the point (or cell) data.
fn array<'a>(attrs: &'a [Attribute], name: &str) -> &'a IOBuffer {
    attrs
        .iter()
        .find_map(|a| match a {
            Attribute::DataArray(d) if d.name == name => Some(&d.data),
            _ => None,
        })
        .unwrap_or_else(|| panic!("no array {name}"))
}

/// The cells of a topology as point lists.
fn cell_list(v: &VertexNumbers) -> Vec<Vec<u64>> {
    match v {
        VertexNumbers::XML {
            connectivity,
            offsets,
        } => {
            let mut start = 0;
            offsets
                .iter()
                .map(|&end| {
                    let c = connectivity[start as usize..end as usize].to_vec();
                    start = end;
                    c
                })
                .collect()
        }
        VertexNumbers::Legacy { .. } => panic!("legacy cells in an XML file"),
    }
}

/// (timestep, part, file) of each DataSet of a `.pvd`.
fn collection(path: &Path) -> Vec<(f64, usize, String)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut r = quick_xml::Reader::from_str(&text);
    let mut buf = Vec::new();
    let mut out = Vec::new();
    loop {
        match r.read_event(&mut buf).unwrap() {
            quick_xml::events::Event::Empty(e) if e.name() == b"DataSet" => {
                let get = |k: &[u8]| {
                    e.attributes()
                        .map(|a| a.unwrap())
                        .find(|a| a.key == k)
                        .map(|a| a.unescape_and_decode_value(&r).unwrap())
                        .unwrap()
                };
                out.push((
                    get(b"timestep").parse().unwrap(),
                    get(b"part").parse().unwrap(),
                    get(b"file"),
                ));
            }
            quick_xml::events::Event::Eof => break,
            _ => {}
        }
        buf.clear();
    }
    out
}

#[test]
fn export_writes_every_particle_and_contact_of_a_checkpoint() {
    for data in ["tests/data/heap", "tests/data/heat"] {
        let dir = temp_dir("vtk-export");
        let cp_path = format!("{data}/checkpoint.json");
        let scene = format!("{data}/scene.toml");
        let vtk = dir.join("vtk");
        let o = repose(&[
            "export",
            &cp_path,
            "--scene",
            &scene,
            "--vtk",
            vtk.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", show(&o));
        let cp = Checkpoint::load(Path::new(&cp_path)).unwrap();
        let n = cp.particles.len();
        let p = piece(&vtk.join("particles_00000.vtp"));
        assert_eq!(p.num_points(), n);
        let pos = f64s(&p.points);
        for (k, q) in cp.particles.iter().enumerate() {
            assert_eq!(
                &pos[3 * k..3 * k + 3],
                &q.pos.to_array(),
                "particle {}",
                q.id
            );
        }
        let radius = f64s(array(&p.data.point, "radius_m"));
        let temp = f64s(array(&p.data.point, "temperature_k"));
        let force = f64s(array(&p.data.point, "force_n"));
        for (k, q) in cp.particles.iter().enumerate() {
            assert_eq!((radius[k], temp[k]), (q.radius, q.temp));
            assert_eq!(&force[3 * k..3 * k + 3], &cp.loads[k].force.to_array());
        }
        match array(&p.data.point, "id") {
            IOBuffer::U32(ids) => {
                assert_eq!(ids, &cp.particles.iter().map(|q| q.id).collect::<Vec<_>>())
            }
            other => panic!("ids: {other:?}"),
        }
        // Every contact as a line between its two particles, with its normal force.
        let c = piece(&vtk.join("contacts_00000.vtp"));
        let lines = cell_list(c.lines.as_ref().unwrap());
        assert_eq!(lines.len(), cp.contacts.len());
        let fnorm = f64s(array(&c.data.cell, "normal_force_n"));
        for (k, ((a, b, ct), l)) in cp.contacts.iter().zip(&lines).enumerate() {
            let ids = [
                cp.particles[l[0] as usize].id,
                cp.particles[l[1] as usize].id,
            ];
            assert_eq!(ids, [*a, *b]);
            assert_eq!(fnorm[k], ct.normal_n);
        }
        // The walls present: the base disk (64 points), as the heap stands after release.
        let w = piece(&vtk.join("walls_00000.vtp"));
        let active = cp.wall_active.iter().filter(|&&a| a).count();
        assert!(active >= 1);
        assert!(w.num_points() >= 64, "{}", w.num_points());
        let pvd = collection(&vtk.join("run.pvd"));
        assert_eq!(pvd.len(), 3);
        assert!(pvd.iter().all(|(t, _, _)| *t == cp.time_s));
        let parts: Vec<usize> = pvd.iter().map(|d| d.1).collect();
        assert_eq!(parts, [0, 1, 2]);
    }
}

#[test]
fn a_run_with_vtk_frames_plays_as_a_collection_in_time() {
    let dir = temp_dir("vtk-run");
    let out = dir.join("run");
    // 1500 steps of 2e-7 s: frames at 0, 500, 1000, 1500 (the last also the stage's end).
    let o = repose(&[
        "run",
        "scenes/verify/hertz-impact.toml",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--set",
        "output.vtk_every_steps=500",
    ]);
    assert!(o.status.success(), "{}", show(&o));
    let vtk = out.join("vtk");
    let pvd = collection(&vtk.join("run.pvd"));
    assert_eq!(pvd.len(), 4 * 3, "{pvd:?}");
    for (k, chunk) in pvd.chunks(3).enumerate() {
        let t = k as f64 * 500.0 * 2e-7;
        for (i, (time, part, file)) in chunk.iter().enumerate() {
            assert!((time - t).abs() < 1e-12, "frame {k}: {time} against {t}");
            assert_eq!(*part, i);
            assert!(vtk.join(file).exists(), "{file}");
        }
        // The spheres approach, touch and part: their gap closes and opens again.
        let p = piece(&vtk.join(&chunk[0].2));
        assert_eq!(p.num_points(), 2);
    }
    let gap = |k: usize| {
        let x = f64s(&piece(&vtk.join(&pvd[3 * k].2)).points);
        x[3] - x[0]
    };
    assert!(
        gap(1) < gap(0) && gap(3) > gap(2),
        "{} {} {} {}",
        gap(0),
        gap(1),
        gap(2),
        gap(3)
    );
    // A second run into the folder moves the frames aside with the rest.
    let o = repose(&[
        "run",
        "scenes/verify/hertz-impact.toml",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", show(&o));
    assert!(!vtk.exists() && out.join("previous/vtk/run.pvd").exists());
}
