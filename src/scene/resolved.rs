//! A validated scene in SI units ([`SimParams`]) and what it is made of (walls, particles,
//! the fill), with the facts derived from it (dt / T_R, the skin, the base disk). It is
//! made by `SimParams::resolve` (resolve.rs).

use super::*;

/// A wall resolved to SI units.
#[derive(Clone, Debug, Serialize)]
pub enum WallKind {
    /// Top surface of a thin disk at height z, centre (x, y).
    Disk {
        centre: [f64; 3],
        radius: f64,
    },
    /// Thin vertical cylindrical shell from z_bottom to z_top around (x, y) of the centre.
    Cylinder {
        centre: [f64; 3],
        radius: f64,
        z_top: f64,
        lift_speed: f64,
    },
    Plane {
        point: [f64; 3],
        normal: [f64; 3],
    },
    /// The inside of a horizontal drum's shell: a cylinder of `radius` about the axis through
    /// `centre` along y, from `centre.y - half_length` to `centre.y + half_length` (its end
    /// walls are planes of their own).
    Drum {
        centre: [f64; 3],
        radius: f64,
        half_length: f64,
    },
}

/// A wall that turns with the drum from the release on, about the axis through `axis_point`
/// along +y (right-handed), spun up linearly over `spin_up_s` to `omega_rad_s`
/// (`physics::walls::drum_spin_rad_s`).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct WallSpin {
    pub axis_point: [f64; 3],
    pub omega_rad_s: f64,
    pub spin_up_s: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct WallParams {
    pub kind: WallKind,
    pub material: usize,
    pub temperature_k: Option<f64>,
    /// Turning with the drum (None: the wall stands still, or only lifts).
    pub spin: Option<WallSpin>,
}

/// One particle's initial state.
#[derive(Clone, Debug, Serialize)]
pub struct ParticleInit {
    pub position: [f64; 3],
    pub velocity: [f64; 3],
    pub omega: [f64; 3],
    pub radius: f64,
    pub material: usize,
    pub temperature_k: f64,
    pub fixed: bool,
}

/// A validated scene in SI units.
#[derive(Clone, Debug, Serialize)]
pub struct SimParams {
    pub name: String,
    pub gravity: [f64; 3],
    pub dt_s: f64,
    pub rayleigh_time_s: f64,
    pub seed: u64,
    /// `simulation.neighbour_skin_m` (None: the default, see [`SimParams::skin_m`]).
    pub neighbour_skin_m: Option<f64>,
    pub rolling: bool,
    /// Heat conducted now (the scene's switch, turned off in stages outside `heat_stages`).
    pub heat: bool,
    pub clamp_normal: bool,
    pub heat_area: HeatArea,
    /// Thermal time scaling (`physics.heat_time_scale`).
    pub heat_time_scale: f64,
    /// The stages that conduct heat (None: every stage).
    pub heat_stages: Option<Vec<String>>,
    pub materials: Vec<MaterialParams>,
    /// pairs[a * n + b]
    pub pairs: Vec<PairParams>,
    /// Walls; the base (if any) is walls[base_wall], the cylinder walls[cylinder_wall].
    pub walls: Vec<WallParams>,
    pub base_wall: Option<usize>,
    pub cylinder_wall: Option<usize>,
    /// The rotating drum (`[drum]`), whose walls are `walls[drum.walls]`.
    pub drum: Option<DrumParams>,
    pub explicit: Vec<ParticleInit>,
    pub fill: Option<FillParams>,
    pub stages: Vec<Stage>,
    /// Remove particles below this height, m (None: never).
    pub removal_z_m: Option<f64>,
    pub measure: Measure,
    pub output: Output,
    pub render: Render,
}

/// The rotating drum resolved: its geometry, speed and the dynamic angle's cadence.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct DrumParams {
    /// A point on the axis, midway between the end walls, m.
    pub centre: [f64; 3],
    /// Inner radius, m.
    pub radius_m: f64,
    /// Inner length between the end walls, m.
    pub length_m: f64,
    /// Angular speed once spun up, about +y, rad/s.
    pub omega_rad_s: f64,
    /// The linear spin-up from rest after the release, s.
    pub spin_up_s: f64,
    /// Simulated time between axial silhouettes while the drum turns, s.
    pub frame_every_s: f64,
    /// The shell and its two end walls in `SimParams::walls`.
    pub walls: [usize; 3],
}

impl DrumParams {
    /// The drum's lowest inner point: the origin of its axial silhouettes, m.
    pub fn bottom(&self) -> [f64; 3] {
        let c = self.centre;
        [c[0], c[1], c[2] - self.radius_m]
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct FillParams {
    pub count: usize,
    pub material: usize,
    pub seed: u64,
    pub temperature_k: f64,
    pub packing: Packing,
    pub loose_packing_fraction: f64,
    /// Region: a cylinder (centre of its bottom, radius) or a box.
    pub region: FillRegion,
}

#[derive(Clone, Debug, Serialize)]
pub enum FillRegion {
    Cylinder {
        centre: [f64; 3],
        radius: f64,
    },
    Box {
        min: [f64; 3],
        max: [f64; 3],
    },
    /// The inside of the drum: axis through `centre` along y.
    Drum {
        centre: [f64; 3],
        radius: f64,
        half_length: f64,
    },
}

/// The largest time step, as a fraction of the Rayleigh time, at which the study's heap was
/// measured within the seed noise of the study's own step (docs/tradeoff/, `repose
/// tradeoff`; the bias found beyond it is in [`SimParams::dt_note`]). The validator allows
/// up to T_R; beyond this a run says so.
pub const DT_RAYLEIGH_CHARTED: f64 = 0.7;

/// The heap measurement's setting (docs/procedure.md 2), resolved once for both measurement paths.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeapSetup {
    /// The base disk's top centre, m.
    pub base_centre: [f64; 3],
    /// The base diameter D, m.
    pub base_diameter_m: f64,
    /// Views, evenly spaced in [0, 180) degrees.
    pub azimuths: usize,
    /// The silhouette pixel edge, m.
    pub pixel_m: f64,
}

impl SimParams {
    /// The base disk's top centre and radius, m (None without a base).
    pub fn base_disk(&self) -> Option<([f64; 3], f64)> {
        match self.walls.get(self.base_wall?)?.kind {
            WallKind::Disk { centre, radius } => Some((centre, radius)),
            _ => None,
        }
    }

    /// What the heap's measurement is taken on, in SI units; None without a base or with
    /// measuring off (`[measure] enabled = false`).
    pub fn heap_setup(&self) -> Option<HeapSetup> {
        let (centre, radius) = self.base_disk()?;
        self.measure.enabled.then(|| HeapSetup {
            base_centre: centre,
            base_diameter_m: 2.0 * radius,
            azimuths: self.measure.azimuths,
            pixel_m: self.measure.pixel_m(),
        })
    }

    /// The particles the scene starts with: the explicit ones and the fill's.
    pub fn initial_particles(&self) -> usize {
        self.explicit.len() + self.fill.as_ref().map_or(0, |f| f.count)
    }

    /// The neighbour skin for particles of largest diameter `max_d`, m.
    pub fn skin_m(&self, max_d: f64) -> f64 {
        self.neighbour_skin_m
            .unwrap_or(DEFAULT_SKIN_DIAMETERS * max_d)
    }

    /// dt / T_R.
    pub fn dt_over_rayleigh(&self) -> f64 {
        self.dt_s / self.rayleigh_time_s
    }

    /// A note when the time step is past what the tradeoff chart supports.
    pub fn dt_note(&self) -> Option<String> {
        let f = self.dt_over_rayleigh();
        (f > DT_RAYLEIGH_CHARTED).then(|| {
            format!(
                "note: dt = {f:.3} T_R is above {DT_RAYLEIGH_CHARTED} T_R, beyond which docs/tradeoff/ \
                 found the study's heap biased (at 0.9 T_R, -1.75 +- 0.60 deg); check with \
                 `repose tradeoff` or use --set simulation.dt_rayleigh={DT_RAYLEIGH_CHARTED}"
            )
        })
    }

    pub fn pair(&self, a: usize, b: usize) -> &PairParams {
        &self.pairs[a * self.materials.len() + b]
    }

    /// Largest particle diameter any source can create, m.
    pub fn max_diameter(&self) -> f64 {
        let mut d: f64 = 0.0;
        for p in &self.explicit {
            d = d.max(2.0 * p.radius);
        }
        if let Some(f) = &self.fill {
            d = d.max(self.materials[f.material].diameter_m[1]);
        }
        d
    }
}
