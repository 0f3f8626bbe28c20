//! The self-checks a picture's measurement passes before its angle is given (issue 24): the
//! body rests on the base line, its foot spans the base, its top is over the base's middle,
//! its flanks fall monotonically and alike, the two estimates agree as a heap's do, and the
//! camera is near the base's height. Each check has a value, a soft limit (past it the angle
//! is given with a named warning) and a hard one (past it the picture is refused).

use serde::Serialize;

use super::{AzimuthMeasurement, Silhouette};

/// One check of a measured picture.
#[derive(Clone, Debug, Serialize)]
pub struct Check {
    /// Its name, as in the JSON and the overlay.
    pub name: &'static str,
    /// What it measures, with the unit.
    pub what: &'static str,
    /// The measured value.
    pub value: f64,
    /// The soft and hard limits: `[lo, hi]` of the allowed range, either end open as null.
    pub warn_outside: [Option<f64>; 2],
    pub refuse_outside: [Option<f64>; 2],
    /// "pass", "warn" or "refuse".
    pub verdict: &'static str,
}

fn outside(v: f64, [lo, hi]: [Option<f64>; 2]) -> bool {
    !v.is_finite() || lo.is_some_and(|l| v < l) || hi.is_some_and(|h| v > h)
}

impl Check {
    fn new(
        name: &'static str,
        what: &'static str,
        value: f64,
        warn_outside: [Option<f64>; 2],
        refuse_outside: [Option<f64>; 2],
    ) -> Check {
        let verdict = if outside(value, refuse_outside) {
            "refuse"
        } else if outside(value, warn_outside) {
            "warn"
        } else {
            "pass"
        };
        Check {
            name,
            what,
            value,
            warn_outside,
            refuse_outside,
            verdict,
        }
    }

    /// One line for a person: the name, the value and the limit it passed or failed.
    pub fn line(&self) -> String {
        let lim = |[lo, hi]: [Option<f64>; 2]| match (lo, hi) {
            (Some(l), Some(h)) => format!("{l}..{h}"),
            (Some(l), None) => format!(">= {l}"),
            (None, Some(h)) => format!("<= {h}"),
            (None, None) => "any".into(),
        };
        let limit = match self.verdict {
            "refuse" => lim(self.refuse_outside),
            _ => lim(self.warn_outside),
        };
        format!(
            "{} {}: {:.3} ({}, allowed {limit})",
            self.verdict, self.name, self.value, self.what
        )
    }
}

/// The soft and hard limits, in one place.
pub mod limits {
    /// The heap's (equal-area) height over the base line, pixels: under this it is a band
    /// (a plate or a table's edge taken alone), not a heap.
    pub const HEIGHT_REFUSE_PX: f64 = 4.0;
    /// The body's lowest row above the base line, pixels.
    pub const GAP_WARN_PX: f64 = 2.0;
    pub const GAP_REFUSE_PX: f64 = 6.0;
    /// The foot's (or plate's) width over the base's, where the base is given apart from
    /// the foot (`--pixel-mm`, a plate). Cones measured right keep it within 0.94-1.06 but
    /// for a blurred foot's corners; a base line found too high (a foot lost in a table of
    /// its tone, under a tilt) gives 0.8 and less, a shadow taken with the heap 1.2.
    pub const FOOT_WARN: [f64; 2] = [0.9, 1.1];
    pub const FOOT_REFUSE: [f64; 2] = [0.85, 1.15];
    /// The top's offset from the base centre, base radii.
    pub const APEX_WARN: f64 = 0.15;
    pub const APEX_REFUSE: f64 = 0.5;
    /// The largest rise along a flank going outward, over the heap's height.
    pub const DIP_WARN: f64 = 0.05;
    pub const DIP_REFUSE: f64 = 0.2;
    /// The flanks' profile angles apart, degrees. Cones measured right keep them within
    /// 1.1 deg (tests/photo_random.rs); a shadow of the heap's tone taken with it parts
    /// them by 4-12 deg, as does a heap poured off-centre (refused: it has no one angle).
    pub const SYMMETRY_WARN_DEG: f64 = 2.0;
    pub const SYMMETRY_REFUSE_DEG: f64 = 4.0;
    /// The equal-area and profile angles apart, degrees: a rounded top of a fifth of the
    /// height parts them by 0.4 deg; a foot corner lost, a soft shadow taken with the foot,
    /// a foot hidden in a table under a tilted camera by 1.5-3, a wrong base or body by 4
    /// and more. Of the 600 random pictures of tests/photo_random.rs's first five blocks,
    /// those measured with them over 1.5 deg apart were 7 wrong to 4 right: refused there.
    pub const AGREE_WARN_DEG: f64 = 1.25;
    pub const AGREE_REFUSE_DEG: f64 = 1.5;
    /// The share of the body cut off a one-sided foot to the mirror of the other side
    /// (`shadow`): a shadow of the heap's tone beside one foot holds 5-10% of it; past 15%
    /// the body is not a heap and a shadow.
    pub const CUT_REFUSE: f64 = 0.15;
    /// The camera's tilt over the base plane, degrees (corrected up to the hard limit).
    pub const TILT_WARN_DEG: f64 = 3.0;
    pub const TILT_REFUSE_DEG: f64 = 12.0;
    /// The heap's contrast against its ground, in noise sds.
    pub const CONTRAST_WARN: f64 = 8.0;
    /// The equal-area angle's change for a base line one row off, degrees
    /// ([`base_row_error_deg`]). The base line is found to the row: on the random
    /// pictures every equal-area angle but a wrong body's lies within it of the truth. Past
    /// half a degree (under about 140 px of radius at 38 deg) the angle is given with that
    /// error bar and a warning; past 2 deg (under about 35 px) the heap is too few pixels
    /// to measure.
    pub const RESOLUTION_WARN_DEG: f64 = 0.5;
    pub const RESOLUTION_REFUSE_DEG: f64 = 2.0;
}

/// The equal-area angle's change, degrees, for a base line one row off under a heap of
/// `angle_deg` over a base of radius `r_px` pixels: the area over the line changes by the
/// foot's width (2 r), so the height (area over r) by 2 px and the angle by
/// cos^2(angle) 2 / r radians.
pub fn base_row_error_deg(angle_deg: f64, r_px: f64) -> f64 {
    (angle_deg.to_radians().cos().powi(2) * 2.0 / r_px).to_degrees()
}

/// What the checks are computed from, besides the silhouette and its measurement.
pub struct Facts {
    /// The foot's first and last columns, and whether the base was given apart from the
    /// foot (`--pixel-mm`, a plate).
    pub foot: (usize, usize),
    pub base_apart: bool,
    /// The base is a plate found under the heap (its foot may be narrower).
    pub on_plate: bool,
    /// The camera's tilt, degrees, and where the flanks meet the base ellipse (base radii).
    pub tilt_deg: f64,
    pub meets_ellipse: f64,
    /// The heap's contrast over the noise (photographs).
    pub contrast_sds: Option<f64>,
    /// A photograph: its shape checks can refuse. A two-valued picture (a run's own
    /// silhouette, a drawn mask) has no segmentation that could have taken a wrong body: its
    /// shape is what it is, and past a hard limit it is measured with the warning.
    pub photo: bool,
    /// The rows of a band at the foot read as the foot that may be a plate.
    pub band_rows: Option<usize>,
    /// The share of the body cut off a one-sided foot (`shadow`), if any.
    pub cut_share: Option<f64>,
}

/// The body's shape over the base: its lowest row's gap above the base line (px), its top's
/// offset from the base centre (base radii) and the largest rise along a flank going
/// outward (share of the height).
struct Shape {
    gap_px: f64,
    apex_u: f64,
    dip: f64,
}

fn shape(sil: &Silhouette, r_px: f64) -> Shape {
    let img = &sil.image;
    let w = img.width;
    // Column tops over the base (rows above the base line), as heights in pixels.
    let height = |c: usize| -> f64 {
        (0..sil.base_row)
            .find(|&r| img.pixels[r * w + c])
            .map_or(0.0, |r| (sil.base_row - r) as f64)
    };
    let c_lo = (sil.centre_col - r_px).floor().max(0.0) as usize;
    let c_hi = ((sil.centre_col + r_px).ceil() as usize).min(w);
    let heights: Vec<f64> = (c_lo..c_hi).map(height).collect();
    let lowest = (0..img.height)
        .rev()
        .find(|&r| img.pixels[r * w..(r + 1) * w].iter().any(|&v| v));
    let gap_px = lowest.map_or(f64::INFINITY, |l| sil.base_row as f64 - (l + 1) as f64);
    let (apex_i, apex_h) =
        heights
            .iter()
            .enumerate()
            .fold((0, 0.0), |b, (i, &v)| if v > b.1 { (i, v) } else { b });
    // The top: the middle of the columns within 5% of the highest (a flat top's middle).
    let top: Vec<f64> = (0..heights.len())
        .filter(|&i| heights[i] >= 0.95 * apex_h)
        .map(|i| i as f64)
        .collect();
    let top_i = top.iter().sum::<f64>() / top.len().max(1) as f64;
    let apex_u = (c_lo as f64 + top_i + 0.5 - sil.centre_col) / r_px;
    // The largest rise going outward from the top, on either side.
    let mut dip: f64 = 0.0;
    for side in [-1i64, 1] {
        let mut low = apex_h;
        let mut i = apex_i as i64;
        while i >= 0 && (i as usize) < heights.len() {
            low = low.min(heights[i as usize]);
            dip = dip.max(heights[i as usize] - low);
            i += side;
        }
    }
    Shape {
        gap_px,
        apex_u,
        dip: if apex_h > 0.0 { dip / apex_h } else { f64::NAN },
    }
}

/// The width of the heap's foot over the base line, pixels (the foot on a plate): the
/// narrower of the body's two rows above the line (the lower may hold the plate's partly
/// covered top row, the plate's whole width).
fn lowest_width(sil: &Silhouette) -> f64 {
    let width = |r: usize| sil.image.row_extent(r).map(|(a, b)| (b + 1 - a) as f64);
    (1..=2)
        .filter_map(|k| sil.base_row.checked_sub(k).and_then(width))
        .min_by(f64::total_cmp)
        .unwrap_or(0.0)
}

/// The checks of one measured picture.
pub fn checks(sil: &Silhouette, m: &AzimuthMeasurement, base_px: f64, f: &Facts) -> Vec<Check> {
    use limits::*;
    let Shape {
        gap_px,
        apex_u,
        dip,
    } = shape(sil, 0.5 * base_px);
    let foot_share = (f.foot.1 + 1 - f.foot.0) as f64 / base_px;
    let mut out = vec![
        Check::new(
            "has_height",
            "the heap's equal-area height over the base line, px",
            m.height_m / sil.pixel_m,
            [Some(HEIGHT_REFUSE_PX), None],
            [Some(HEIGHT_REFUSE_PX), None],
        ),
        Check::new(
            "rests_on_base",
            "the heap's lowest row above the base line, px",
            gap_px,
            [None, Some(GAP_WARN_PX)],
            [None, Some(GAP_REFUSE_PX)],
        ),
        Check::new(
            "apex_over_base",
            "the top's offset from the base centre, base radii",
            apex_u.abs(),
            [None, Some(APEX_WARN)],
            [None, Some(APEX_REFUSE)],
        ),
        Check::new(
            "flanks_monotone",
            "the largest rise along a flank going outward, share of the height",
            dip,
            [None, Some(DIP_WARN)],
            [None, Some(DIP_REFUSE)],
        ),
    ];
    if f.base_apart {
        out.push(Check::new(
            "foot_spans_base",
            "the heap's foot over the base's width",
            foot_share,
            [Some(FOOT_WARN[0]), Some(FOOT_WARN[1])],
            [Some(FOOT_REFUSE[0]), Some(FOOT_REFUSE[1])],
        ));
    }
    if let (Some(l), Some(r)) = (m.profile_left_deg, m.profile_right_deg) {
        out.push(Check::new(
            "flanks_alike",
            "the two flanks' profile angles apart, deg",
            (l - r).abs(),
            [None, Some(SYMMETRY_WARN_DEG)],
            [None, Some(SYMMETRY_REFUSE_DEG)],
        ));
    }
    // On a plate wider than the foot, a cone of the profile's slope p over a foot of share
    // f of the base has the equal-area tangent p f^2.
    let plate_share = if f.on_plate {
        (lowest_width(sil) / base_px).min(1.0)
    } else {
        1.0
    };
    let expected = |p: f64| {
        (p.to_radians().tan() * plate_share.powi(2))
            .atan()
            .to_degrees()
    };
    out.push(Check::new(
        "estimates_agree",
        "the equal-area angle and the profile cone's (over the plate, if any) apart, deg",
        m.profile_angle_deg
            .map_or(f64::NAN, |p| (expected(p) - m.angle_deg).abs()),
        [None, Some(AGREE_WARN_DEG)],
        [None, Some(AGREE_REFUSE_DEG)],
    ));
    out.push(Check::new(
        "resolution",
        "the equal-area angle's change for a base line one row off, deg",
        base_row_error_deg(m.angle_deg, 0.5 * base_px),
        [None, Some(RESOLUTION_WARN_DEG)],
        [None, Some(RESOLUTION_REFUSE_DEG)],
    ));
    if let Some(rows) = f.band_rows {
        out.push(Check::new(
            "plate_or_foot",
            "the equal-area angle between reading the band under the heap as its foot (as \
             measured) or as a plate it covers to the rim, deg (--base-row picks)",
            rows as f64 * base_row_error_deg(m.angle_deg, 0.5 * base_px),
            [None, Some(RESOLUTION_WARN_DEG)],
            [None, None],
        ));
    }
    if let Some(share) = f.cut_share {
        out.push(Check::new(
            "one_sided_foot",
            "the share of the body cut off one side's foot to the mirror of the other's (a \
             shadow of the heap's tone beside it)",
            share,
            [None, Some(0.0)],
            [None, Some(CUT_REFUSE)],
        ));
    }
    out.extend(view_checks(f));
    if !f.photo {
        for c in out.iter_mut().filter(|c| c.verdict == "refuse") {
            c.verdict = "warn";
        }
    }
    out
}

/// The checks of how the picture was taken: the camera's tilt, and the heap's contrast.
fn view_checks(f: &Facts) -> Vec<Check> {
    use limits::*;
    let mut out = vec![Check::new(
        "camera_level",
        "the camera's tilt over the base plane, deg (corrected)",
        f.tilt_deg,
        [None, Some(TILT_WARN_DEG)],
        [None, Some(TILT_REFUSE_DEG)],
    )];
    if f.tilt_deg > 0.0 {
        out.push(Check::new(
            "flank_clear_of_base",
            "where the seen flank meets the base ellipse, base radii (the fit window ends at 0.8)",
            f.meets_ellipse,
            [Some(0.8), None],
            [Some(0.8), None],
        ));
    }
    if let Some(c) = f.contrast_sds {
        out.push(Check::new(
            "contrast",
            "the heap's contrast against its ground, noise sds",
            c,
            [Some(CONTRAST_WARN), None],
            [None, None],
        ));
    }
    out
}

/// The first refusing check's reason, if any.
pub fn refusal(checks: &[Check]) -> Option<String> {
    checks.iter().find(|c| c.verdict == "refuse").map(|c| {
        format!(
            "the measurement fails its check {} (a wrong body or base, or not a heap; \
             --roi x0,y0,x1,y1, --heap-point x,y or --base-row can help a hard picture)",
            c.line()
        )
    })
}
