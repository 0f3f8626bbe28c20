//! The rotating drum's dynamic angle of repose from its axial silhouettes.
//!
//! Pipeline: each frame's spheres -> [`super::rasterise`] looking along the drum's axis
//! (`base_centre` the drum's lowest inner point, `base_diameter_m` = 2R, azimuth 0) ->
//! [`surface`] (the free surface's line over the middle of its chord) -> over the frames,
//! [`steady_start`] (the start-up transient's end, MSER-5) -> [`dynamic_angle`] (the mean
//! over the steady frames). [`froude`] and [`regime`] name the form of motion to expect.
//!
//! # Conventions (lengths in metres, angles in degrees)
//!
//! * `u` is the horizontal image coordinate measured from the drum's axis (`u = x - c.x` for
//!   the silhouettes above), `z` the height above the drum's lowest inner point.
//! * The tilt is positive when the surface rises toward `-u`: the side a drum turning with a
//!   positive angular velocity about `+y` lifts its bed on.

use std::collections::BTreeMap;
use std::fmt;

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use super::{check_pixel, mean_spread, MeasureError, Silhouette};

/// Share of the chord, centred on its middle, over which the surface line is fitted
/// (dimensionless). The surface bends where it meets the wall (the toe thins out at the
/// lower end, the flowing layer curves at both), so the ends are left out; half the chord
/// still spans some fifteen particles in a 40 mm drum of 2 mm ones.
pub const CHORD_FIT_FRACTION: f64 = 0.5;

/// Fewest bed columns the fit window must hold (columns): a line has two parameters, five
/// columns leave three residuals to judge it by.
pub const MIN_FIT_COLUMNS: usize = 5;

/// Values per batch in MSER-5 (frames): White (1997) batches five consecutive values so that
/// the batch means are nearly independent and nearly normal.
pub const MSER_BATCH: usize = 5;

/// Fewest steady values (frames) a truncation may leave: two MSER batches, the fewest that
/// have a spread at all.
pub const MIN_STEADY_FRAMES: usize = 10;

/// Most refits after cutting the wall off the chord ([`surface`]): one cut finds the wall,
/// a second fit confirms it, a third allows for a first cut a few columns off.
const TRIM_PASSES: usize = 3;

/// Tolerance, in pixels, of the window and gap comparisons, so that a column centre or an
/// empty run that falls exactly on a limit by construction is not lost to rounding.
const EDGE_TOL_PX: f64 = 1e-9;

/// Relative tolerance on two frames' pixels to count as one (dimensionless): above any
/// rounding, below any change a user makes.
const PIXEL_REL_TOL: f64 = 1e-9;

/// The upper Froude bound (dimensionless) of each regime but [`Regime::Centrifuging`], in
/// order; a Froude number at or above a bound belongs to the next regime.
///
/// Mellmann (2001, Powder Technology 118, Table 1) gives ranges that overlap: slumping
/// `1e-5 < Fr < 1e-3`, rolling `1e-4 < Fr < 1e-2`, cascading `1e-3 < Fr < 0.1`, cataracting
/// `0.1 < Fr < 1`, centrifuging `Fr >= 1` (inside an overlap the fill and the wall friction
/// decide). These are the boundaries chosen inside the overlaps: rolling from `1e-4` (its
/// range's lower end), cascading from `1e-2` (rolling's upper end), then 0.1 and 1.
pub const FROUDE_BOUNDS: [(Regime, f64); 4] = [
    (Regime::Slumping, 1e-4),
    (Regime::Rolling, 1e-2),
    (Regime::Cascading, 0.1),
    (Regime::Cataracting, 1.0),
];

/// What can go wrong measuring a drum; each message says what to change.
#[derive(Debug, thiserror::Error)]
pub enum DrumMeasureError {
    /// A silhouette the general checks reject.
    #[error(transparent)]
    Measure(#[from] MeasureError),
    /// The bridged gap is not finite or is negative.
    #[error(
        "the gap bridged above the bed must be finite and >= 0 m (give one particle \
         diameter), got {0}"
    )]
    BadGap(f64),
    /// The fit window's share of the chord is outside (0, 1].
    #[error("the fit window's share of the chord must be in (0, 1], got {0}")]
    BadFitFraction(f64),
    /// Fewer than [`MIN_FIT_COLUMNS`] bed columns in the fit window.
    #[error(
        "only {columns} column(s) with bed in the fit window ({} needed): the bed's chord is \
         {chord_columns} pixel(s) of {pixel_m} m; fill the drum more or render at a finer \
         pixel",
        MIN_FIT_COLUMNS
    )]
    TooFewColumns {
        /// Bed columns in the window.
        columns: usize,
        /// Columns of the whole chord.
        chord_columns: usize,
        /// Pixel edge, m.
        pixel_m: f64,
    },
    /// No frames at all.
    #[error("no drum frames to measure: the run recorded no silhouette of the drum")]
    NoFrames,
    /// `frames` and `times_s` differ in length: (frames, times).
    #[error("{0} frame(s) but {1} time(s): give one time per frame")]
    LengthMismatch(usize, usize),
    /// The drum radius is not finite or not > 0.
    #[error("the drum radius must be finite and > 0 m, got {0}")]
    BadRadius(f64),
    /// No steady window in the angle series: (frames, first frame's time s, last's s).
    #[error(
        "the angle series did not settle over {0} frame(s) from {1} to {2} s; run the drum \
         longer (`stages`' last `run` duration) or check the regime"
    )]
    NotSettled(usize, f64, f64),
    /// The steady frames were rendered at different pixels: (the first's, another's), m.
    #[error(
        "the frames were rendered at different pixels ({0} m and {1} m): render every frame \
         of a drum at the same pixel"
    )]
    PixelMismatch(f64, f64),
    /// The (this many) steady frames' fit windows have no column in common.
    #[error(
        "the {0} steady frames' fit windows share no column: the surface moves by more than \
         its fit window between frames; check the regime (cataracting?) or the frames"
    )]
    NoCommonWindow(usize),
}

/// One frame's free surface (`u` from the axis, `z` above the drum's lowest inner point).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SurfaceFit {
    /// The tilt `atan(-b)` of the line `z = a + b u`, degrees; positive rising toward `-u`.
    pub tilt_deg: f64,
    /// `|tilt_deg|`, degrees.
    pub angle_deg: f64,
    /// The line's height `a` at the axis (`u = 0`), m.
    pub height_at_axis_m: f64,
    /// The chord's ends toward `-u` and `+u` (the outer edges of its end columns), m.
    pub chord_from_m: f64,
    /// See `chord_from_m`, m.
    pub chord_to_m: f64,
    /// Pixel edge of the silhouette, m.
    pub pixel_m: f64,
    /// The fit window's column centres, m (increasing).
    pub u_m: Vec<f64>,
    /// The bed's top at each of `u_m`, m.
    pub z_m: Vec<f64>,
    /// RMS of the line's residuals over the window (population, over n columns), m.
    pub residual_rms_m: f64,
    /// The coefficient `c` of `z = a + b u + c u^2` fitted over the whole chord, 1/m: near 0
    /// for a flat (rolling) surface; a curved one (cascading) shows here, an S in the rms.
    pub curvature_per_m: f64,
}

/// The free surface of one frame, fitted over the middle [`CHORD_FIT_FRACTION`] of its chord.
///
/// `gap_m` (m) is one particle diameter: per column the bed's top is the top edge of the
/// covered run from the column's lowest covered pixel up, bridging empty runs shorter than
/// `gap_m` (the packing's interstices), so a particle in flight is not the surface.
///
/// The chord is the longest run of consecutive columns with bed (a flyer beyond the bed's
/// ends, empty columns between, does not stretch it), less the wall: where the surface meets
/// the wall above the axis' height (its upper end, in a drum filled to half), the bed fills
/// the columns beyond up to the wall's arc, which falls away from the surface; the outer
/// columns fallen more than `gap_m` below it are cut off (`trim_wall`) and the line refitted.
/// A bed filled past half is not measured right (its falling end meets the wall above the
/// axis too); scenes are held to half (`MAX_DRUM_FILL_FRACTION`). See [`surface_in_window`] for the fits.
///
/// Errors: the silhouette's own checks ([`MeasureError`]), a bad `gap_m`, or fewer than
/// [`MIN_FIT_COLUMNS`] columns in the window.
pub fn surface(s: &Silhouette, gap_m: f64) -> Result<SurfaceFit, DrumMeasureError> {
    surface_in_window(s, gap_m, CHORD_FIT_FRACTION)
}

/// [`surface`] with the line fitted over the middle `fit_fraction` (in (0, 1]) of the chord
/// instead of [`CHORD_FIT_FRACTION`]; 1 fits the whole chord, the ends' bends included.
///
/// The window is centred on the chord's middle, `fit_fraction` of its length wide, and holds
/// the columns whose centre lies inside. The line `z = a + b u` is a least-squares fit to the
/// window's columns' tops; the parabola for `curvature_per_m` to all the chord's.
pub fn surface_in_window(
    s: &Silhouette,
    gap_m: f64,
    fit_fraction: f64,
) -> Result<SurfaceFit, DrumMeasureError> {
    check(s)?;
    if !(gap_m.is_finite() && gap_m >= 0.0) {
        return Err(DrumMeasureError::BadGap(gap_m));
    }
    if !(fit_fraction > 0.0 && fit_fraction <= 1.0) {
        return Err(DrumMeasureError::BadFitFraction(fit_fraction));
    }
    let p = s.pixel_m;
    let tops = bed_tops(s, gap_m / p);
    let too_few = |columns: usize, chord_columns: usize| DrumMeasureError::TooFewColumns {
        columns,
        chord_columns,
        pixel_m: p,
    };
    let Some((c0, c1)) = chord(&tops) else {
        return Err(too_few(0, 0));
    };
    let bed: Vec<(f64, f64)> = (c0..=c1)
        .filter_map(|col| tops[col].map(|z| ((col as f64 + 0.5 - s.centre_col) * p, z)))
        .collect();
    // First over every bed column, then over the chord less the wall's arc beyond the
    // surface's ends, until the trimmed chord stays put.
    let mut span = 0..bed.len();
    let mut fit = window_fit(&bed, fit_fraction, p).map_err(|n| too_few(n, bed.len()))?;
    for _ in 0..TRIM_PASSES {
        let mid_m = 0.5 * (fit.from_m + fit.to_m);
        let trimmed = trim_wall(&bed, fit.line.1, gap_m, mid_m);
        if trimmed == span {
            break;
        }
        span = trimmed;
        let chord = &bed[span.clone()];
        fit = window_fit(chord, fit_fraction, p).map_err(|n| too_few(n, chord.len()))?;
    }
    let chord = &bed[span];
    let (mid_m, half_m) = (0.5 * (fit.from_m + fit.to_m), 0.5 * (fit.to_m - fit.from_m));
    let (a, b) = fit.line;
    let ss: f64 = fit.pts.iter().map(|&(u, z)| (z - a - b * u).powi(2)).sum();
    let tilt_deg = (-b).atan().to_degrees();
    Ok(SurfaceFit {
        tilt_deg,
        angle_deg: tilt_deg.abs(),
        height_at_axis_m: a,
        chord_from_m: fit.from_m,
        chord_to_m: fit.to_m,
        pixel_m: p,
        u_m: fit.pts.iter().map(|w| w.0).collect(),
        z_m: fit.pts.iter().map(|w| w.1).collect(),
        residual_rms_m: (ss / fit.pts.len() as f64).sqrt(),
        curvature_per_m: quadratic_coefficient(chord, mid_m, half_m).unwrap_or(f64::NAN),
    })
}

/// A line `(a, b)` of `z = a + b u` fitted to the `(u, z)` samples `pts` (m) of the middle of
/// a chord whose ends (the outer edges of its end columns) are `from_m` and `to_m`.
struct WindowFit {
    from_m: f64,
    to_m: f64,
    pts: Vec<(f64, f64)>,
    line: (f64, f64),
}

/// The least-squares line over the middle `fraction` of `chord` (consecutive columns'
/// `(u, z)`, m, `pixel_m` apart), the window as [`surface_in_window`] says. `Err` with the
/// window's column count when it holds fewer than [`MIN_FIT_COLUMNS`].
fn window_fit(chord: &[(f64, f64)], fraction: f64, pixel_m: f64) -> Result<WindowFit, usize> {
    let (Some(first), Some(last)) = (chord.first(), chord.last()) else {
        return Err(0);
    };
    let (from_m, to_m) = (first.0 - 0.5 * pixel_m, last.0 + 0.5 * pixel_m);
    let mid_m = 0.5 * (from_m + to_m);
    let half_m = 0.5 * fraction * (to_m - from_m) + EDGE_TOL_PX * pixel_m;
    let pts: Vec<(f64, f64)> = chord
        .iter()
        .copied()
        .filter(|&(u, _)| (u - mid_m).abs() <= half_m)
        .collect();
    match line_fit(&pts) {
        Some(line) if pts.len() >= MIN_FIT_COLUMNS => Ok(WindowFit {
            from_m,
            to_m,
            pts,
            line,
        }),
        _ => Err(pts.len()),
    }
}

/// The part of `bed` (consecutive columns' `(u, z)`, m) that is free surface, given the slope
/// `b` of the line `z = a + b u` fitted last and its window's middle `mid_m` (m): the end where the bed fills its
/// columns up to the drum's wall is cut off. At the rising end (toward `-u` when `b < 0`)
/// the wall's arc falls away from the peak where it meets the surface: the outer run of
/// columns more than `drop_m` below the highest top between them and the middle is cut. A
/// surface rough by less than `drop_m` loses nothing. The falling end is never cut: in a
/// drum filled to half or less (`MAX_DRUM_FILL_FRACTION`) the surface meets the wall there
/// below the axis, with no wall above it, and a surface that bends down toward it (the
/// concave surface of a spin-up or an avalanche) is surface. An earlier rule also cut the
/// falling end's columns more than `drop_m` below the line: on a bed flat above and steep
/// below it cut the steep half away and read 1 deg for 14 (LIGGGHTS frames, issue 28).
fn trim_wall(bed: &[(f64, f64)], b: f64, drop_m: f64, mid_m: f64) -> std::ops::Range<usize> {
    let n = bed.len();
    if n == 0 {
        return 0..0;
    }
    let centre = bed.iter().position(|p| p.0 >= mid_m).unwrap_or(n - 1);
    // The run, at the end, of columns (walked from the middle out) fallen more than `drop_m`
    // below the peak behind them.
    let fallen = |order: &mut dyn Iterator<Item = usize>| {
        let (mut peak, mut run) = (f64::NEG_INFINITY, 0);
        for i in order {
            peak = peak.max(bed[i].1);
            run = if bed[i].1 < peak - drop_m { run + 1 } else { 0 };
        }
        run
    };
    if b < 0.0 {
        fallen(&mut (0..=centre).rev())..n
    } else {
        0..n - fallen(&mut (centre..n))
    }
}

/// The silhouette checks: pixel, image, base row, centre.
fn check(s: &Silhouette) -> Result<(), MeasureError> {
    check_pixel(s.pixel_m)?;
    s.image.validate()?;
    if s.base_row == 0 || s.base_row > s.image.height {
        return Err(MeasureError::BadBaseRow {
            base_row: s.base_row,
            height: s.image.height,
        });
    }
    if !s.centre_col.is_finite() {
        return Err(MeasureError::BadCentre(s.centre_col));
    }
    Ok(())
}

/// Per column, the height (m) of the bed's top: the top edge of the covered run from the
/// column's lowest covered pixel above the base, bridging empty runs shorter than `gap_px`
/// pixels. `None` for a column with no covered pixel above the base.
fn bed_tops(s: &Silhouette, gap_px: f64) -> Vec<Option<f64>> {
    let img = &s.image;
    let w = img.width;
    (0..w)
        .map(|col| {
            let mut top: Option<usize> = None;
            let mut empty: usize = 0;
            for row in (0..s.base_row).rev() {
                if img.pixels[row * w + col] {
                    top = Some(row);
                    empty = 0;
                } else if top.is_some() {
                    empty += 1;
                    // An empty run as long as the gap ends the bed: above it is in flight.
                    if empty as f64 >= gap_px - EDGE_TOL_PX {
                        break;
                    }
                }
            }
            top.map(|row| (s.base_row - row) as f64 * s.pixel_m)
        })
        .collect()
}

/// The longest run of consecutive columns with bed, `(first, last)`; the first such run on
/// a tie. `None` when no column has bed.
fn chord(tops: &[Option<f64>]) -> Option<(usize, usize)> {
    let (mut best, mut start) = (None::<(usize, usize)>, 0);
    // The runs between columns without bed; each starts one past the previous one's end.
    for run in tops.split(|t| t.is_none()) {
        if !run.is_empty() && best.is_none_or(|(b0, b1)| run.len() > b1 + 1 - b0) {
            best = Some((start, start + run.len() - 1));
        }
        start += run.len() + 1;
    }
    best
}

/// Least-squares line `z = a + b u` through `(u, z)` samples, `(a, b)`; `None` for fewer
/// than two samples or no spread in `u`.
fn line_fit(pts: &[(f64, f64)]) -> Option<(f64, f64)> {
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len() as f64;
    let mu = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let mz = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let (mut suu, mut suz) = (0.0, 0.0);
    for &(u, z) in pts {
        suu += (u - mu) * (u - mu);
        suz += (u - mu) * (z - mz);
    }
    if suu <= 0.0 {
        return None;
    }
    let b = suz / suu;
    Some((mz - b * mu, b))
}

/// The quadratic coefficient `c` (1/m) of the least-squares parabola `z = a + b u + c u^2`
/// through `pts`, fitted in the scaled coordinate `x = (u - mid_m) / half_m` for
/// conditioning. `None` for fewer than three samples or a singular system.
fn quadratic_coefficient(pts: &[(f64, f64)], mid_m: f64, half_m: f64) -> Option<f64> {
    if pts.len() < 3 || half_m <= 0.0 {
        return None;
    }
    let (mut m, mut r) = (Matrix3::<f64>::zeros(), Vector3::<f64>::zeros());
    for &(u, z) in pts {
        let x = (u - mid_m) / half_m;
        let g = Vector3::new(1.0, x, x * x);
        m += g * g.transpose();
        r += g * z;
    }
    let sol = m.lu().solve(&r)?;
    // z = ... + c_x x^2 with x = (u - mid) / half, so the u^2 coefficient is c_x / half^2.
    Some(sol[2] / (half_m * half_m))
}

/// Where a time series' start-up transient ends, by MSER-5 (White 1997, "An effective
/// truncation heuristic for bias reduction in simulation output"): the index of the first
/// steady value, a multiple of [`MSER_BATCH`].
///
/// The series is cut into `k` batches of [`MSER_BATCH`] values (a last, incomplete batch is
/// left out of the statistic but stays in the steady window); for each cut of `d` batches,
/// `0 <= d <= k/2`, the statistic is the sum of squared deviations of the other `k - d`
/// batch means from their mean over `(k - d)^2` (the squared standard error of the steady
/// mean), and the `d` minimising it is the cut.
///
/// `None` when the minimum falls on the half itself (the statistic still falls there: its
/// minimum lies in the second half, the series never settled), for fewer than twice
/// [`MIN_STEADY_FRAMES`] values (a cut at the half would leave too few), or a non-finite one.
pub fn steady_start(series: &[f64]) -> Option<usize> {
    if series.len() < 2 * MIN_STEADY_FRAMES || series.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let k = series.len() / MSER_BATCH;
    let half = k / 2;
    let means: Vec<f64> = series
        .chunks_exact(MSER_BATCH)
        .map(|c| c.iter().sum::<f64>() / MSER_BATCH as f64)
        .collect();
    // Suffix sums of the batch means, shifted by their mean so the sums keep their digits.
    let shift = means.iter().sum::<f64>() / k as f64;
    let (mut sum, mut sum2) = (0.0, 0.0);
    let mut stat = vec![0.0; k];
    for d in (0..k).rev() {
        let z = means[d] - shift;
        sum += z;
        sum2 += z * z;
        let m = (k - d) as f64;
        stat[d] = (sum2 - sum * sum / m).max(0.0) / (m * m);
    }
    // The first minimum over 0..=half.
    let best = (1..=half).fold(0, |b, d| if stat[d] < stat[b] { d } else { b });
    (best < half).then_some(best * MSER_BATCH)
}

/// A drum's dynamic angle of repose over its steady frames.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct DynamicAngle {
    /// Mean of the steady frames' `angle_deg`, degrees.
    pub angle_deg: f64,
    /// Sample standard deviation (n - 1) of the steady frames' angles, degrees.
    pub sd_frames_deg: f64,
    /// Steady frames used.
    pub frames: usize,
    /// Index of the first steady frame.
    pub first_frame: usize,
    /// Time of the first steady frame, s.
    pub steady_from_s: f64,
    /// Whether every steady frame's tilt has the same (non-zero) sign.
    pub tilt_sign_consistent: bool,
    /// The interface's fluctuation (the GranuDrum's), m: at each column of the fit window
    /// common to all the steady frames, the sample sd (n - 1) over the frames of the surface
    /// height, averaged over those columns.
    pub interface_sd_m: f64,
    /// `interface_sd_m` over the drum radius (dimensionless): the GranuDrum's cohesive index.
    pub cohesive_index: f64,
    /// Mean of the steady frames' `curvature_per_m`, 1/m.
    pub curvature_per_m: f64,
    /// Mean of the steady frames' `residual_rms_m`, m.
    pub residual_rms_m: f64,
}

/// The dynamic angle over the steady frames, from the first that [`steady_start`] of the
/// frames' `angle_deg` finds; `times_s` holds each frame's time (s), `radius_m` the drum's
/// inner radius (m, for the cohesive index).
///
/// Errors: no frames, `frames` and `times_s` of different lengths, a bad radius, no steady
/// window (run longer), steady frames at different pixels or with no window column in common.
pub fn dynamic_angle(
    frames: &[SurfaceFit],
    times_s: &[f64],
    radius_m: f64,
) -> Result<DynamicAngle, DrumMeasureError> {
    if frames.len() != times_s.len() {
        return Err(DrumMeasureError::LengthMismatch(
            frames.len(),
            times_s.len(),
        ));
    }
    let (Some(&from_s), Some(&to_s)) = (times_s.first(), times_s.last()) else {
        return Err(DrumMeasureError::NoFrames);
    };
    if !(radius_m.is_finite() && radius_m > 0.0) {
        return Err(DrumMeasureError::BadRadius(radius_m));
    }
    let angles: Vec<f64> = frames.iter().map(|f| f.angle_deg).collect();
    let not_settled = DrumMeasureError::NotSettled(frames.len(), from_s, to_s);
    let first = steady_start(&angles).ok_or(not_settled)?;
    let steady = &frames[first..];
    // `steady_start` leaves at least MIN_STEADY_FRAMES frames, so the mean exists.
    let (angle_deg, sd_frames_deg) = mean_spread(&angles[first..]).unwrap_or((f64::NAN, 0.0));
    let mean_of =
        |f: fn(&SurfaceFit) -> f64| steady.iter().map(f).sum::<f64>() / steady.len() as f64;
    let interface_sd_m = interface_sd(steady)?;
    Ok(DynamicAngle {
        angle_deg,
        sd_frames_deg,
        frames: steady.len(),
        first_frame: first,
        steady_from_s: times_s[first],
        tilt_sign_consistent: steady.iter().all(|f| f.tilt_deg > 0.0)
            || steady.iter().all(|f| f.tilt_deg < 0.0),
        interface_sd_m,
        cohesive_index: interface_sd_m / radius_m,
        curvature_per_m: mean_of(|f| f.curvature_per_m),
        residual_rms_m: mean_of(|f| f.residual_rms_m),
    })
}

/// [`DynamicAngle::interface_sd_m`] over `steady`, m; columns are matched across frames by
/// their offset in pixels from the first frame's first window column.
fn interface_sd(steady: &[SurfaceFit]) -> Result<f64, DrumMeasureError> {
    let Some(f0) = steady.first() else {
        return Err(DrumMeasureError::NoCommonWindow(0));
    };
    let p = f0.pixel_m;
    let origin = f0.u_m.first().copied().unwrap_or(0.0);
    let mut heights: BTreeMap<i64, Vec<f64>> = BTreeMap::new();
    for f in steady {
        if (f.pixel_m - p).abs() > PIXEL_REL_TOL * p {
            return Err(DrumMeasureError::PixelMismatch(p, f.pixel_m));
        }
        for (&u, &z) in f.u_m.iter().zip(&f.z_m) {
            // Column offsets are whole pixels up to rounding; `round` absorbs the rounding.
            let key = ((u - origin) / p).round() as i64;
            heights.entry(key).or_default().push(z);
        }
    }
    let sds: Vec<f64> = heights
        .values()
        .filter(|z| z.len() == steady.len())
        .filter_map(|z| mean_spread(z).map(|m| m.1))
        .collect();
    if sds.is_empty() {
        return Err(DrumMeasureError::NoCommonWindow(steady.len()));
    }
    Ok(sds.iter().sum::<f64>() / sds.len() as f64)
}

/// The drum's Froude number `omega^2 R / g` (dimensionless): the centripetal over the
/// gravitational acceleration at the wall. `omega_rad_s` in rad/s, `radius_m` in m,
/// `gravity_m_s2` in m/s^2.
pub fn froude(omega_rad_s: f64, radius_m: f64, gravity_m_s2: f64) -> f64 {
    omega_rad_s * omega_rad_s * radius_m / gravity_m_s2
}

/// The transverse form of motion of a rotating drum's bed (Mellmann 2001).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Regime {
    /// The bed is carried up and slides down in discrete avalanches.
    Slumping,
    /// A steady flat surface layer rolls down over a bed in solid-body rotation.
    Rolling,
    /// The surface curves into an S; particles cascade down it.
    Cascading,
    /// Particles leave the bed at the top and fly across the drum.
    Cataracting,
    /// The bed is held against the wall and turns with it.
    Centrifuging,
}

impl fmt::Display for Regime {
    /// The snake_case name, as serialised (`rolling`): each name is one word, so its
    /// variant's name in lower case.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&format!("{self:?}").to_lowercase())
    }
}

/// The regime a Froude number falls in, by [`FROUDE_BOUNDS`]: the first regime whose upper
/// bound lies above `froude`, otherwise [`Regime::Centrifuging`] (also for a NaN).
pub fn regime(froude: f64) -> Regime {
    FROUDE_BOUNDS
        .iter()
        .find(|(_, upper)| froude < *upper)
        .map_or(Regime::Centrifuging, |(r, _)| *r)
}
