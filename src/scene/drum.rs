//! The `[drum]` table: a horizontal rotating drum (its shell and its two end walls, turning
//! together from the `release` stage on), resolved into walls, the fill's region and count,
//! and the dynamic angle's cadence ([`DrumParams`]).

use super::resolve::{bad, Res};
use super::*;
use schemars::JsonSchema;

/// The fastest drum, as a Froude number omega^2 R / g: twice the speed at which the bed
/// centrifuges (Fr = 1), past any regime a dynamic angle is measured in.
pub const MAX_DRUM_FROUDE: f64 = 4.0;
/// The largest share of the drum's volume a settled bed may fill: at a loose fill's
/// packing fraction half the settled one, a larger bed does not fit in the drum to be
/// placed.
pub const MAX_DRUM_FILL_FRACTION: f64 = 0.5;
/// The narrowest drum, in particle diameters across its radius and along its length: fewer
/// and the bed has no free surface to measure.
pub const MIN_DRUM_DIAMETERS: f64 = 3.0;

/// Its axis lies along y; shell and end walls turn together at `rpm` from the `release`
/// stage on (docs/drum.md).
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Drum {
    /// Inner radius, m, at least [`MIN_DRUM_DIAMETERS`] particle diameters.
    pub radius_m: f64,
    /// Inner length between the end walls, m, at least [`MIN_DRUM_DIAMETERS`] particle
    /// diameters.
    pub length_m: f64,
    /// A point on the axis midway between the end walls, m. Default: `[0, 0, radius_m]`
    /// (the drum's inner bottom at z = 0).
    #[serde(default)]
    pub centre_m: Option<[f64; 3]>,
    /// Speed once spun up, revolutions per minute, about +y (the bed rises on the -x side),
    /// > 0, at a Froude number omega^2 R / g of at most [`MAX_DRUM_FROUDE`].
    pub rpm: f64,
    /// The spin-up from rest after the release: the speed rises linearly over this time, s,
    /// >= 0.
    #[serde(default = "d_spin_up")]
    pub spin_up_s: f64,
    /// The share of the drum's volume the settled bed fills (at a packing fraction of
    /// [`COLUMN_PACKING_FRACTION`]), in (0, [`MAX_DRUM_FILL_FRACTION`]]: sets `fill.count`
    /// when the fill gives none.
    #[serde(default)]
    pub fill_fraction: Option<f64>,
    /// Simulated time between the axial silhouettes the dynamic angle is measured on, s,
    /// > 0.
    #[serde(default = "d_frame_every")]
    pub frame_every_s: f64,
    /// Material name of the shell and the end walls. Default `wall`, else `particle`, else
    /// the first by name.
    #[serde(default)]
    pub material: Option<String>,
}

fn d_spin_up() -> f64 {
    0.5
}
fn d_frame_every() -> f64 {
    0.05
}

/// The drum's walls appended to `list` (shell, the end wall at -y, the one at +y), all
/// turning with it, and the drum resolved. `d_max` is the largest particle diameter, m;
/// `g` gravity, m/s^2.
pub(super) fn walls(
    d: &Drum,
    material: usize,
    d_max: f64,
    g: f64,
    list: &mut Vec<WallParams>,
) -> Res<DrumParams> {
    for (field, v) in [("drum.radius_m", d.radius_m), ("drum.length_m", d.length_m)] {
        if !(v.is_finite() && v >= MIN_DRUM_DIAMETERS * d_max) {
            return bad(
                field,
                format!(
                    "{v} m is below {MIN_DRUM_DIAMETERS} particle diameters ({:.4} m): the bed \
                     would have no free surface",
                    MIN_DRUM_DIAMETERS * d_max
                ),
            );
        }
    }
    let centre = d.centre_m.unwrap_or([0.0, 0.0, d.radius_m]);
    if centre.iter().any(|v| !v.is_finite()) {
        return bad("drum.centre_m", "must be finite".into());
    }
    let omega = d.rpm * std::f64::consts::TAU / 60.0;
    let froude = omega * omega * d.radius_m / g;
    if !(d.rpm > 0.0 && froude <= MAX_DRUM_FROUDE) {
        return bad(
            "drum.rpm",
            format!(
                "{} is outside (0, {:.1}]: at most a Froude number omega^2 R / g of \
                 {MAX_DRUM_FROUDE} at this radius and gravity",
                d.rpm,
                (MAX_DRUM_FROUDE * g / d.radius_m).sqrt() * 60.0 / std::f64::consts::TAU
            ),
        );
    }
    if !(d.spin_up_s.is_finite() && d.spin_up_s >= 0.0) {
        return bad("drum.spin_up_s", format!("{} s is not >= 0", d.spin_up_s));
    }
    if !(d.frame_every_s.is_finite() && d.frame_every_s > 0.0) {
        return bad(
            "drum.frame_every_s",
            format!("{} s is not > 0", d.frame_every_s),
        );
    }
    let spin = Some(WallSpin {
        axis_point: centre,
        omega_rad_s: omega,
        spin_up_s: d.spin_up_s,
    });
    let half = 0.5 * d.length_m;
    let first = list.len();
    list.push(WallParams {
        kind: WallKind::Drum {
            centre,
            radius: d.radius_m,
            half_length: half,
        },
        material,
        temperature_k: None,
        spin,
    });
    for side in [-1.0, 1.0] {
        list.push(WallParams {
            kind: WallKind::Plane {
                point: [centre[0], centre[1] + side * half, centre[2]],
                normal: [0.0, -side, 0.0],
            },
            material,
            temperature_k: None,
            spin,
        });
    }
    Ok(DrumParams {
        centre,
        radius_m: d.radius_m,
        length_m: d.length_m,
        omega_rad_s: omega,
        spin_up_s: d.spin_up_s,
        frame_every_s: d.frame_every_s,
        walls: [first, first + 1, first + 2],
    })
}

/// The fill's count from `drum.fill_fraction` (None when it gives none): the particles
/// of mean volume `vp` (m^3) that fill that share of the drum at
/// [`COLUMN_PACKING_FRACTION`].
pub(super) fn fill_count(d: &Drum, vp: f64) -> Res<Option<usize>> {
    let Some(f) = d.fill_fraction else {
        return Ok(None);
    };
    if !(f > 0.0 && f <= MAX_DRUM_FILL_FRACTION) {
        return bad(
            "drum.fill_fraction",
            format!("{f} is outside (0, {MAX_DRUM_FILL_FRACTION}]"),
        );
    }
    let volume = std::f64::consts::PI * d.radius_m * d.radius_m * d.length_m;
    Ok(Some(
        (f * volume * COLUMN_PACKING_FRACTION / vp).round() as usize
    ))
}

/// The loose fill placed at `phi` (its packing fraction) takes no more than the drum's
/// inside less a gap of a diameter `d_max` (m) at its walls: else it cannot be placed.
pub(super) fn check_fill_fits(
    d: &DrumParams,
    count: usize,
    vp: f64,
    phi: f64,
    d_max: f64,
) -> Res<()> {
    let inner = std::f64::consts::PI * (d.radius_m - 0.5 * d_max).powi(2) * (d.length_m - d_max);
    let takes = count as f64 * vp / phi;
    if takes > inner {
        return bad(
            "fill.count",
            format!(
                "{count} particles placed loose at a packing fraction of {phi:.2} take {takes:.3e} \
                 m^3, more than the drum's {inner:.3e} m^3: allowed about {} particles, a \
                 larger drum, a smaller drum.fill_fraction or a denser \
                 fill.loose_packing_fraction",
                (inner * phi / vp).floor()
            ),
        );
    }
    Ok(())
}
