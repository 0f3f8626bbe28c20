//! ParaView files: a state as VTK XML PolyData (`vtkio`), and the `.pvd` collection that
//! plays the frames as an animation (`quick-xml`). A frame is three files: the particles
//! (points with radius, velocity, angular velocity, force, temperature, material and id), the
//! particle-particle contacts (lines with their normal and tangential forces and overlaps:
//! the force chains) and the walls (the base disk, the cylinder while it stands, as it lifts,
//! and the planes as squares). The collection names them as parts 0, 1 and 2 of each time,
//! so ParaView opens `run.pvd` as one multiblock animation.

use std::path::{Path, PathBuf};

use glam::DVec3;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use vtkio::model::{
    Attribute, Attributes, ByteOrder, DataSet, IOBuffer, PolyDataPiece, Version, VertexNumbers,
};
use vtkio::Vtk;

use super::{write_atomic, Checkpoint};
use crate::physics::walls::scene_cylinder_lift_m;
use crate::scene::{SimParams, WallKind};

/// The parts of a frame, in the collection's part order.
pub const PARTS: [&str; 3] = ["particles", "contacts", "walls"];
/// Segments of the base disk's and the cylinder's circles.
const CIRCLE_SEGMENTS: usize = 64;
/// A plane is drawn as a square this many times the particles' extent (at least 0.1 m).
const PLANE_SCALE: f64 = 1.5;

/// A growing series of frames in one folder, its collection rewritten after each frame (so
/// a run that stops still leaves a collection of the frames it wrote).
pub struct VtkSeries {
    dir: PathBuf,
    /// (simulated time s, frame number) of each frame written.
    frames: Vec<(f64, usize)>,
    /// The step of the last frame (a stage's end and a cadence can fall on one step).
    last_step: Option<u64>,
}

impl VtkSeries {
    /// A series in `dir` (created), the collection `dir/run.pvd`.
    pub fn create(dir: &Path) -> anyhow::Result<Self> {
        std::fs::create_dir_all(dir)
            .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", dir.display()))?;
        Ok(VtkSeries {
            dir: dir.to_path_buf(),
            frames: Vec::new(),
            last_step: None,
        })
    }

    /// Write the state `c` of `params`' scene as the next frame (once a step), then the
    /// collection.
    pub fn frame(&mut self, c: &Checkpoint, params: &SimParams) -> anyhow::Result<()> {
        if self.last_step == Some(c.steps) {
            return Ok(());
        }
        let k = self.frames.len();
        for (part, vtk) in PARTS.iter().zip(frame(c, params)) {
            let mut bytes = Vec::new();
            vtk.write_xml(&mut bytes)
                .map_err(|e| anyhow::anyhow!("cannot write the {part} of frame {k} as VTK: {e}"))?;
            write_atomic(&self.dir.join(file_name(part, k)), &bytes)?;
        }
        self.frames.push((c.time_s, k));
        self.last_step = Some(c.steps);
        write_atomic(&self.dir.join("run.pvd"), &collection(&self.frames)?)?;
        Ok(())
    }
}

/// `<part>_NNNNN.vtp`.
pub fn file_name(part: &str, frame: usize) -> String {
    format!("{part}_{frame:05}.vtp")
}

/// The three parts of a frame.
fn frame(c: &Checkpoint, params: &SimParams) -> [Vtk; 3] {
    [particles(c), contacts(c), walls(c, params)]
}

fn vtk(title: &str, piece: PolyDataPiece) -> Vtk {
    Vtk {
        version: Version::new((1, 0)),
        title: title.to_string(),
        byte_order: ByteOrder::LittleEndian,
        data: DataSet::inline(piece),
        file_path: None,
    }
}

fn flat(v: impl Iterator<Item = DVec3>) -> Vec<f64> {
    v.flat_map(|x| x.to_array()).collect()
}

/// Cells of `sizes[i]` consecutive points each, numbered from 0.
fn cells(sizes: impl Iterator<Item = usize>) -> VertexNumbers {
    let mut connectivity = Vec::new();
    let mut offsets = Vec::new();
    for n in sizes {
        let start = connectivity.len() as u64;
        connectivity.extend(start..start + n as u64);
        offsets.push(connectivity.len() as u64);
    }
    VertexNumbers::XML {
        connectivity,
        offsets,
    }
}

/// The particles as points (one vertex cell each).
fn particles(c: &Checkpoint) -> Vtk {
    let p = &c.particles;
    let mut point = vec![
        Attribute::scalars("radius_m", 1).with_data(p.iter().map(|p| p.radius).collect::<Vec<_>>()),
        Attribute::vectors("velocity_m_s").with_data(flat(p.iter().map(|p| p.vel))),
        Attribute::vectors("angular_velocity_rad_s").with_data(flat(p.iter().map(|p| p.omega))),
        Attribute::scalars("temperature_k", 1)
            .with_data(p.iter().map(|p| p.temp).collect::<Vec<_>>()),
        Attribute::scalars("material", 1)
            .with_data(p.iter().map(|p| p.material as i32).collect::<Vec<_>>()),
        Attribute::scalars("id", 1).with_data(p.iter().map(|p| p.id).collect::<Vec<_>>()),
    ];
    // The loads are there in every checkpoint a run writes (not in a non-finite one).
    if c.loads.len() == p.len() {
        point.push(Attribute::vectors("force_n").with_data(flat(c.loads.iter().map(|l| l.force))));
    }
    vtk(
        &format!("{} particles at t = {} s", c.scene_name, c.time_s),
        PolyDataPiece {
            points: IOBuffer::F64(flat(p.iter().map(|p| p.pos))),
            verts: Some(cells(p.iter().map(|_| 1))),
            lines: None,
            polys: None,
            strips: None,
            data: Attributes {
                point,
                cell: vec![],
            },
        },
    )
}

/// The particle-particle contacts as lines between the centres (the force chains).
fn contacts(c: &Checkpoint) -> Vtk {
    let index: std::collections::HashMap<u32, u64> = c
        .particles
        .iter()
        .enumerate()
        .map(|(i, p)| (p.id, i as u64))
        .collect();
    let mut connectivity = Vec::new();
    let mut offsets = Vec::new();
    let (mut normal, mut tangential, mut overlap) = (Vec::new(), Vec::new(), Vec::new());
    for (a, b, k) in &c.contacts {
        let (Some(&i), Some(&j)) = (index.get(a), index.get(b)) else {
            continue;
        };
        connectivity.extend([i, j]);
        offsets.push(connectivity.len() as u64);
        normal.push(k.normal_n);
        tangential.push(k.tangential_n);
        overlap.push(k.overlap_m);
    }
    vtk(
        &format!("{} contacts at t = {} s", c.scene_name, c.time_s),
        PolyDataPiece {
            points: IOBuffer::F64(flat(c.particles.iter().map(|p| p.pos))),
            verts: None,
            lines: Some(VertexNumbers::XML {
                connectivity,
                offsets,
            }),
            polys: None,
            strips: None,
            data: Attributes {
                point: vec![],
                cell: vec![
                    Attribute::scalars("normal_force_n", 1).with_data(normal),
                    Attribute::scalars("tangential_force_n", 1).with_data(tangential),
                    Attribute::scalars("overlap_m", 1).with_data(overlap),
                ],
            },
        },
    )
}

/// The walls present in `c` as polygons: the disk as one, the cylinder as quads around its
/// axis from its (lifted) bottom to its top, a plane as a square around the particles.
fn walls(c: &Checkpoint, params: &SimParams) -> Vtk {
    let mut points: Vec<DVec3> = Vec::new();
    let mut sizes = Vec::new();
    let mut wall = Vec::new();
    let ring = |centre: DVec3, r: f64, k: usize| {
        let a = std::f64::consts::TAU * k as f64 / CIRCLE_SEGMENTS as f64;
        centre + DVec3::new(r * a.cos(), r * a.sin(), 0.0)
    };
    let (lo, hi) = extent(c);
    for (w, p) in params.walls.iter().enumerate() {
        if !c.wall_active.get(w).copied().unwrap_or(false) {
            continue;
        }
        match p.kind {
            WallKind::Disk { centre, radius } => {
                let c0 = DVec3::from(centre);
                points.extend((0..CIRCLE_SEGMENTS).map(|k| ring(c0, radius, k)));
                sizes.push(CIRCLE_SEGMENTS);
                wall.push(w as i32);
            }
            WallKind::Cylinder {
                centre,
                radius,
                z_top,
                ..
            } => {
                let lifted = scene_cylinder_lift_m(params, c.lift_start_s, c.time_s);
                let bottom = DVec3::from(centre) + DVec3::Z * lifted;
                let top = DVec3::new(centre[0], centre[1], z_top);
                for k in 0..CIRCLE_SEGMENTS {
                    points.extend([
                        ring(bottom, radius, k),
                        ring(bottom, radius, k + 1),
                        ring(top, radius, k + 1),
                        ring(top, radius, k),
                    ]);
                    sizes.push(4);
                    wall.push(w as i32);
                }
            }
            WallKind::Drum {
                centre,
                radius,
                half_length,
            } => {
                // The shell as quads around the axis (along y); its end walls are planes.
                let c0 = DVec3::from(centre);
                let at = |k: usize, y: f64| {
                    let a = std::f64::consts::TAU * k as f64 / CIRCLE_SEGMENTS as f64;
                    c0 + DVec3::new(radius * a.cos(), y, radius * a.sin())
                };
                for k in 0..CIRCLE_SEGMENTS {
                    let (y0, y1) = (-half_length, half_length);
                    points.extend([at(k, y0), at(k + 1, y0), at(k + 1, y1), at(k, y1)]);
                    sizes.push(4);
                    wall.push(w as i32);
                }
            }
            WallKind::Plane { point, normal } => {
                let n = DVec3::from(normal);
                let (u, v) = n.any_orthonormal_pair();
                let half = (PLANE_SCALE * 0.5 * (hi - lo).max_element()).max(0.05);
                let mid = 0.5 * (lo + hi);
                // The plane's point nearest the particles' middle.
                let o = mid - n * (mid - DVec3::from(point)).dot(n);
                points.extend(
                    [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                        .map(|(a, b)| o + half * (a * u + b * v)),
                );
                sizes.push(4);
                wall.push(w as i32);
            }
        }
    }
    vtk(
        &format!("{} walls at t = {} s", c.scene_name, c.time_s),
        PolyDataPiece {
            points: IOBuffer::F64(flat(points.into_iter())),
            verts: None,
            lines: None,
            polys: Some(cells(sizes.into_iter())),
            strips: None,
            data: Attributes {
                point: vec![],
                cell: vec![Attribute::scalars("wall", 1).with_data(wall)],
            },
        },
    )
}

/// The particles' bounding box (the origin's unit box when there are none).
fn extent(c: &Checkpoint) -> (DVec3, DVec3) {
    if c.particles.is_empty() {
        return (DVec3::splat(-0.05), DVec3::splat(0.05));
    }
    c.particles.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(p.pos - p.radius), hi.max(p.pos + p.radius)),
    )
}

/// The `.pvd` collection: each frame's parts at its time.
fn collection(frames: &[(f64, usize)]) -> anyhow::Result<Vec<u8>> {
    let mut w = quick_xml::Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new(b"1.0", None, None)))?;
    let file = BytesStart::borrowed_name(b"VTKFile").with_attributes([
        ("type", "Collection"),
        ("version", "0.1"),
        ("byte_order", "LittleEndian"),
    ]);
    w.write_event(Event::Start(file))?;
    w.write_event(Event::Start(BytesStart::borrowed_name(b"Collection")))?;
    for &(t, k) in frames {
        for (part, name) in PARTS.iter().enumerate() {
            let (time, part, file) = (format!("{t:e}"), part.to_string(), file_name(name, k));
            let ds = BytesStart::borrowed_name(b"DataSet").with_attributes([
                ("timestep", time.as_str()),
                ("group", ""),
                ("part", part.as_str()),
                ("file", file.as_str()),
            ]);
            w.write_event(Event::Empty(ds))?;
        }
    }
    w.write_event(Event::End(BytesEnd::borrowed(b"Collection")))?;
    w.write_event(Event::End(BytesEnd::borrowed(b"VTKFile")))?;
    let mut out = w.into_inner();
    out.push(b'\n');
    Ok(out)
}
