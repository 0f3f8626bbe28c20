//! Tests of the rotating drum's measurement (`measure/drum.rs`): the free surface of one
//! axial silhouette, the MSER-5 truncation of a time series, the dynamic angle and interface
//! fluctuation over frames, and the Froude number and regime. CPU only.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use repose::measure::drum::*;
use repose::measure::{rasterise, Silhouette};

/// Millimetre, m.
const MM: f64 = 1e-3;
/// Drum inner radius, m.
const R_DRUM: f64 = 40.0 * MM;
/// Particle radius, m.
const R_P: f64 = 1.0 * MM;
/// Pixel edge, m.
const PIXEL: f64 = 0.1 * MM;
/// The drum's axis (x, y, z), m.
const AXIS: [f64; 3] = [0.0, 0.0, 0.05];
/// The gap the surface bridges: one particle diameter, m.
const GAP: f64 = 2.0 * R_P;

/// Tolerance on one synthetic bed's angle, degrees. The bed's top is rough: the packing's
/// tops sit up to a radius under the surface, an rms of about 0.2 mm over the fit window
/// (half the chord, 30-38 mm for tilts of 40-20 deg). A residual of sd s, correlated over
/// some l, moves the slope by about s sqrt(12) / W sqrt(l / W): with l of a radius that is
/// 0.2 mm * 3.46 / 34 mm * 0.17 = 0.0035, times cos^2(tilt), 0.15 deg at 32 deg. Over the 56
/// beds below (7 tilts, 8 packings) the errors have an sd of 0.15 deg and reach 0.37 deg;
/// 0.5 deg is three sd ("a few tenths": a radius of roughness over tens of millimetres).
const ANGLE_TOL_DEG: f64 = 0.5;

/// Tolerance on the mean error over the 8 packings of one tilt, degrees: the roughness
/// averages down by sqrt(8) to 0.05 deg, so three sd; a systematic error (a window that took
/// in the wall, a slope read off the wrong edge) does not average down.
const MEAN_TOL_DEG: f64 = 0.15;

fn tan_d(deg: f64) -> f64 {
    deg.to_radians().tan()
}

/// A bed surface: its height above the axis at `u` (m from the axis) and its slope there.
type Surface = dyn Fn(f64) -> (f64, f64);

/// One layer of 1 mm spheres in the plane `y`: a hexagonal grid of touching spheres turned
/// by `turn_deg` and shifted by `shift_m` (u, z), every centre at least a radius inside the
/// drum's wall and at least a radius (measured normal to the surface) under `surface`.
fn layer(surface: &Surface, turn_deg: f64, shift_m: (f64, f64), y: f64) -> Vec<[f64; 4]> {
    let (sin_t, cos_t) = turn_deg.to_radians().sin_cos();
    let e1 = (2.0 * R_P * cos_t, 2.0 * R_P * sin_t);
    let (h1, h2) = (R_P, 3f64.sqrt() * R_P);
    let e2 = (h1 * cos_t - h2 * sin_t, h1 * sin_t + h2 * cos_t);
    let n = (R_DRUM / R_P).ceil() as i64 + 2;
    let mut out = Vec::new();
    for i in -n..=n {
        for j in -n..=n {
            let u = i as f64 * e1.0 + j as f64 * e2.0 + shift_m.0;
            let z = i as f64 * e1.1 + j as f64 * e2.1 + shift_m.1; // above the axis
            if u * u + z * z > (R_DRUM - R_P).powi(2) {
                continue;
            }
            let (s, ds) = surface(u);
            if (s - z) / (1.0 + ds * ds).sqrt() >= R_P {
                out.push([AXIS[0] + u, AXIS[1] + y, AXIS[2] + z, R_P]);
            }
        }
    }
    out
}

/// A bed seen through its depth along the axis: `LAYERS` layers one diameter apart, each
/// grid turned and shifted at random (seed `seed`), so that no lattice row lines up with the
/// surface in all of them (a single perfect crystal's top is a lattice row, and its slope
/// snaps to the row's: 40.9 deg for a grid cut at 40 deg).
fn bed(surface: &Surface, seed: u64) -> Vec<[f64; 4]> {
    const LAYERS: usize = 10;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    for k in 0..LAYERS {
        let turn = rng.gen_range(0.0..60.0);
        let shift = (rng.gen_range(0.0..2.0 * R_P), rng.gen_range(0.0..2.0 * R_P));
        out.extend(layer(surface, turn, shift, k as f64 * 2.0 * R_P));
    }
    out
}

/// A single layer, rows horizontal, shifted by `shift_m` along u.
fn crystal(surface: &Surface, shift_m: f64) -> Vec<[f64; 4]> {
    layer(surface, 0.0, (shift_m, -R_DRUM + R_P), 0.0)
}

/// A flat surface through the axis tilted by `tilt_deg` (rising toward -u when positive).
fn flat(tilt_deg: f64) -> Box<Surface> {
    let b = -tan_d(tilt_deg);
    Box::new(move |u| (b * u, b))
}

/// The drum's axial silhouette of `spheres`, framed as the run frames it.
fn view(spheres: &[[f64; 4]]) -> Silhouette {
    let bottom = [AXIS[0], AXIS[1], AXIS[2] - R_DRUM];
    rasterise(spheres, bottom, 2.0 * R_DRUM, 0.0, PIXEL)
}

/// A few spheres in flight: above the surface by more than one diameter (over the chord,
/// the fit window included) and one beyond the bed's lower end, with empty columns between.
fn flyers(surface: &Surface, tilt_deg: f64) -> Vec<[f64; 4]> {
    let side = tilt_deg.signum();
    let mut out: Vec<[f64; 4]> = [-14.0, -3.0, 0.0, 6.0, 12.0, 25.0]
        .iter()
        .map(|&u_mm| {
            let u = u_mm * MM * side;
            [AXIS[0] + u, 0.0, AXIS[2] + surface(u).0 + 4.5 * R_P, R_P]
        })
        .collect();
    // Beyond the lower end (toward +u for a positive tilt), 1 mm above the axis' height.
    out.push([AXIS[0] + 38.0 * MM * side, 0.0, AXIS[2] + 1.0 * MM, R_P]);
    out
}

#[test]
fn flat_bed_angle_within_tolerance_both_signs_and_packings() {
    let mut worst: f64 = 0.0;
    for &tilt in &[20.0, 25.0, 32.0, 40.0, -25.0, -32.0, -40.0] {
        let mut sum = 0.0;
        const PACKINGS: u64 = 8;
        for seed in 0..PACKINGS {
            let surf = flat(tilt);
            let fit = surface(&view(&bed(&*surf, seed)), GAP).expect("fit");
            let err = fit.tilt_deg - tilt;
            eprintln!(
                "tilt {tilt:6.1} seed {seed}: measured {:8.4} (err {err:+.4}) rms {:.3} mm \
                 curvature {:+.3} /m chord [{:.2}, {:.2}] mm, {} columns",
                fit.tilt_deg,
                fit.residual_rms_m / MM,
                fit.curvature_per_m,
                fit.chord_from_m / MM,
                fit.chord_to_m / MM,
                fit.u_m.len()
            );
            worst = worst.max(err.abs());
            sum += err;
            assert!(
                err.abs() < ANGLE_TOL_DEG,
                "tilt {tilt}: measured {}",
                fit.tilt_deg
            );
            assert_eq!(fit.angle_deg, fit.tilt_deg.abs());
            assert_eq!(fit.u_m.len(), fit.z_m.len());
            // The roughness is the packing's, under half a radius.
            assert!(fit.residual_rms_m < 0.5 * R_P, "rms {}", fit.residual_rms_m);
        }
        let mean = sum / PACKINGS as f64;
        eprintln!("tilt {tilt}: mean error {mean:+.4} deg");
        assert!(mean.abs() < MEAN_TOL_DEG, "tilt {tilt}: mean error {mean}");
    }
    eprintln!("worst error {worst:.4} deg");
}

#[test]
fn single_crystal_at_32_deg_both_signs() {
    // One layer, rows horizontal: the top is a staircase of the rows (rms about 0.6 mm), whose
    // sawtooth biases the slope by about h P / W^2 (h the rows' 1.73 mm step, P = h / tan 32
    // its period, W the window): 0.0037, 0.15 deg; the grid's shift along u moves the
    // window's phase on the sawtooth by as much again.
    for &tilt in &[32.0, -32.0] {
        for &shift in &[0.0, 0.37 * MM, 0.81 * MM] {
            let fit = surface(&view(&crystal(&*flat(tilt), shift)), GAP).expect("crystal");
            assert!(
                (fit.tilt_deg - tilt).abs() < ANGLE_TOL_DEG,
                "tilt {tilt}, shift {shift}: {}",
                fit.tilt_deg
            );
        }
    }
}

#[test]
fn surface_geometry_matches_the_bed() {
    // A 32 deg flat bed through the axis: its chord spans about +-R cos(32) (less a particle
    // at each end), the window is the middle half, and the line passes about a radius' worth
    // of packing below the surface's height R at the axis.
    let surf = flat(32.0);
    let fit = surface(&view(&bed(&*surf, 0)), GAP).expect("fit");
    let half_chord = R_DRUM * 32f64.to_radians().cos();
    assert!(
        (fit.chord_from_m + half_chord).abs() < 3.0 * R_P,
        "{}",
        fit.chord_from_m
    );
    assert!(
        (fit.chord_to_m - half_chord).abs() < 3.0 * R_P,
        "{}",
        fit.chord_to_m
    );
    let chord = fit.chord_to_m - fit.chord_from_m;
    let mid = 0.5 * (fit.chord_from_m + fit.chord_to_m);
    let (lo, hi) = (fit.u_m[0], fit.u_m[fit.u_m.len() - 1]);
    assert!(
        (lo - (mid - 0.25 * chord)).abs() <= PIXEL,
        "window starts at {lo}"
    );
    assert!(
        (hi - (mid + 0.25 * chord)).abs() <= PIXEL,
        "window ends at {hi}"
    );
    assert!(fit
        .u_m
        .windows(2)
        .all(|w| (w[1] - w[0] - PIXEL).abs() < 1e-9));
    let depth = R_DRUM - fit.height_at_axis_m;
    assert!(
        (0.0..R_P).contains(&depth),
        "line {depth} m below the surface at the axis"
    );
    // Flat: the parabola over the chord bends by under 0.5 mm over its half chord (34 mm).
    assert!(
        fit.curvature_per_m.abs() * half_chord * half_chord < 0.5 * MM,
        "curvature {} /m",
        fit.curvature_per_m
    );
}

#[test]
fn particles_in_flight_do_not_move_the_surface() {
    for &tilt in &[32.0, -32.0] {
        let surf = flat(tilt);
        let calm = crystal(&*surf, 0.0);
        let mut flying = calm.clone();
        flying.extend(flyers(&*surf, tilt));
        let a = surface(&view(&calm), GAP).expect("calm");
        let b = surface(&view(&flying), GAP).expect("flying");
        assert!((b.tilt_deg - tilt).abs() < ANGLE_TOL_DEG, "{}", b.tilt_deg);
        // The gap rule leaves the flyers out entirely: the same columns and heights.
        assert_eq!(a, b, "tilt {tilt}: a flyer changed the surface");
        // Without the gap rule (gap 0) the packing's interstices cut the bed into single
        // rows: the fit then sees only the lowest row, nothing like the surface.
        let no_gap = surface(&view(&flying), 0.0).expect("no gap");
        assert!((no_gap.tilt_deg - tilt).abs() > 5.0, "{}", no_gap.tilt_deg);
        // A gap far larger than the flyers' height over the bed takes them in, and the
        // surface moves.
        let wide = surface(&view(&flying), 10.0 * R_P).expect("wide gap");
        assert_ne!(
            wide.z_m, a.z_m,
            "tilt {tilt}: the wide gap took in no flyer"
        );
    }
}

/// Where [`s_shaped`] bends, m from the axis.
const U_BEND: f64 = 21.0 * MM;

/// A cascading-like S: straight (tilt 32 deg) over `|u| <= U_BEND` and flatter beyond, at
/// both ends (the steepest part in the middle): `kappa sign(u) (|u| - U_BEND)^2` added.
fn s_shaped(kappa_per_m: f64) -> Box<Surface> {
    let b = -tan_d(32.0);
    Box::new(move |u: f64| {
        let e = (u.abs() - U_BEND).max(0.0);
        (
            b * u + kappa_per_m * u.signum() * e * e,
            b + 2.0 * kappa_per_m * e,
        )
    })
}

/// A bed flat above the axis' height toward -u and falling at 30 deg toward +u from `u = 0`,
/// 1 mm above the axis there: the concave surface of a LIGGGHTS frame at the end of the
/// spin-up (flat 41-42 mm high on the upper half, steep below), which an earlier wall trim
/// cut at the knee, reading 1 deg for 14 (issue 28).
fn knee() -> Box<Surface> {
    let b = -tan_d(30.0);
    Box::new(
        move |u: f64| {
            if u < 0.0 {
                (MM, 0.0)
            } else {
                (MM + b * u, b)
            }
        },
    )
}

#[test]
fn a_surface_bent_down_toward_its_falling_end_keeps_its_steep_part() {
    for seed in 0..3 {
        let sil = view(&bed(&*knee(), seed));
        let fit = surface(&sil, GAP).expect("a surface");
        // The steep part meets the wall near u = 35 mm (z = 1 mm - 0.577 u on the circle).
        assert!(
            fit.chord_to_m > 30.0 * MM,
            "bed {seed}: the chord stops at {:.1} mm, short of the falling end",
            fit.chord_to_m / MM
        );
        // The line the window's columns would give on the surface itself, a radius under it.
        let pts: Vec<(f64, f64)> = fit.u_m.iter().map(|&u| (u, knee()(u).0)).collect();
        let n = pts.len() as f64;
        let (mu, mz) = (
            pts.iter().map(|p| p.0).sum::<f64>() / n,
            pts.iter().map(|p| p.1).sum::<f64>() / n,
        );
        let b = pts.iter().map(|p| (p.0 - mu) * (p.1 - mz)).sum::<f64>()
            / pts.iter().map(|p| (p.0 - mu).powi(2)).sum::<f64>();
        let want = (-b).atan().to_degrees();
        eprintln!(
            "knee bed {seed}: {:.2} deg against {want:.2} over [{:.1}, {:.1}] mm",
            fit.tilt_deg,
            fit.u_m[0] / MM,
            fit.u_m[fit.u_m.len() - 1] / MM
        );
        assert!(want > 8.0, "{want}");
        // The corner rounds the packing's tops off over a diameter: 1 deg.
        assert!(
            (fit.tilt_deg - want).abs() < 1.0,
            "bed {seed}: {} for {want}",
            fit.tilt_deg
        );
    }
}

#[test]
fn middle_half_fit_ignores_bent_ends_where_whole_chord_does_not() {
    // The S flattens by 40 /m * (|u| - 21 mm)^2: 6 mm of bend 12 mm beyond the bend.
    for seed in 0..4 {
        let sil = view(&bed(&*s_shaped(40.0), seed));
        let middle = surface(&sil, GAP).expect("middle half");
        let whole = surface_in_window(&sil, GAP, 1.0).expect("whole chord");
        eprintln!(
            "S-shaped bed {seed}, straight part 32 deg: middle half {:.3}, whole chord {:.3}, \
             chord [{:.1}, {:.1}] mm, window [{:.1}, {:.1}] mm",
            middle.tilt_deg,
            whole.tilt_deg,
            middle.chord_from_m / MM,
            middle.chord_to_m / MM,
            middle.u_m[0] / MM,
            middle.u_m[middle.u_m.len() - 1] / MM
        );
        // The middle-half window lies inside the straight part...
        assert!(middle.u_m.iter().all(|u| u.abs() < U_BEND));
        assert!(
            (middle.tilt_deg - 32.0).abs() < ANGLE_TOL_DEG,
            "{}",
            middle.tilt_deg
        );
        // ... where the whole chord takes the flatter ends in and reads low by degrees.
        assert!(
            32.0 - whole.tilt_deg > 3.0 * ANGLE_TOL_DEG,
            "{}",
            whole.tilt_deg
        );
        assert_eq!(middle.chord_from_m, whole.chord_from_m);
        assert!(whole.residual_rms_m > 2.0 * middle.residual_rms_m);
    }
}

#[test]
fn curvature_reads_the_parabola_of_a_curved_bed() {
    // A bowl-shaped surface z = -tan(32) u + c u^2 - 2 mm. The parabola over the chord reads c
    // to within 15 %: the bowl's lower end meets the wall nearly level (slope -0.05 at
    // u = 36 mm), where the wedge under the surface is thinner than a particle for
    // millimetres and the bed's top sags below the surface, which reads as a dome (-0.5 /m
    // over 8 packings; a flat bed's steeper ends sag by -0.1 to -0.4 /m). The flat bed's
    // curvature is under a tenth of the bowl's.
    let c = 8.0; // 1/m: 6.4 mm of bend at 28 mm from the middle
    let b = -tan_d(32.0);
    let bowl: Box<Surface> = Box::new(move |u| (b * u + c * u * u - 2.0 * MM, b + 2.0 * c * u));
    for seed in 0..4 {
        let fit = surface(&view(&bed(&*bowl, seed)), GAP).expect("bowl");
        let flat_fit = surface(&view(&bed(&*flat(32.0), seed)), GAP).expect("flat");
        eprintln!(
            "seed {seed}: bowl curvature {:.3} /m (want {c}), flat {:.3} /m",
            fit.curvature_per_m, flat_fit.curvature_per_m
        );
        assert!(
            (fit.curvature_per_m - c).abs() < 0.15 * c,
            "{}",
            fit.curvature_per_m
        );
        assert!(flat_fit.curvature_per_m.abs() < 0.1 * c);
    }
}

#[test]
fn surface_refuses_what_it_cannot_fit() {
    // Nothing in the drum.
    let empty = view(&[]);
    assert!(matches!(
        surface(&empty, GAP),
        Err(DrumMeasureError::TooFewColumns { columns: 0, .. })
    ));
    // One sphere at a 0.5 mm pixel: a chord of 4 columns, 2 in the window.
    let bottom = [AXIS[0], AXIS[1], AXIS[2] - R_DRUM];
    let one = rasterise(
        &[[0.0, 0.0, AXIS[2] - R_DRUM + R_P, R_P]],
        bottom,
        2.0 * R_DRUM,
        0.0,
        0.5 * MM,
    );
    let err = surface(&one, GAP).expect_err("too few columns");
    assert!(
        matches!(err, DrumMeasureError::TooFewColumns { .. }),
        "{err}"
    );
    assert!(err.to_string().contains("(5 needed)"), "{err}");
    assert!(err.to_string().contains("finer"), "{err}");
    let sil = view(&bed(&*flat(32.0), 0));
    for gap in [f64::NAN, -1e-3, f64::INFINITY] {
        assert!(matches!(
            surface(&sil, gap),
            Err(DrumMeasureError::BadGap(_))
        ));
    }
    for frac in [0.0, 1.5, f64::NAN] {
        assert!(matches!(
            surface_in_window(&sil, GAP, frac),
            Err(DrumMeasureError::BadFitFraction(_))
        ));
    }
    let mut bad = sil.clone();
    bad.pixel_m = 0.0;
    assert!(matches!(
        surface(&bad, GAP),
        Err(DrumMeasureError::Measure(_))
    ));
    let mut bad = sil;
    bad.base_row = 0;
    assert!(matches!(
        surface(&bad, GAP),
        Err(DrumMeasureError::Measure(_))
    ));
}

// ---------------------------------------------------------------------------------------
// MSER-5
// ---------------------------------------------------------------------------------------

/// Uniform noise in [-a, a] (sd a / sqrt(3)).
fn noise(rng: &mut ChaCha8Rng, a: f64) -> f64 {
    rng.gen_range(-a..=a)
}

#[test]
fn steady_start_cuts_an_exponential_transient() {
    // 30 deg + 10 deg e^(-i / 10) + noise of sd 0.29 deg, 400 values: the transient sinks
    // below the noise's sd near i = 35 and below a tenth of it near i = 58; the steady mean's
    // standard error is 0.29 / sqrt(350) = 0.016 deg, which the transient passes near
    // i = 65. The cut must lie past 25 (where the transient is still 0.8 deg) and before the
    // half.
    for seed in 0..20 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = 400;
        let tau = 10.0;
        let series: Vec<f64> = (0..n)
            .map(|i| 30.0 + 10.0 * (-(i as f64) / tau).exp() + noise(&mut rng, 0.5))
            .collect();
        let start = steady_start(&series).expect("settles");
        eprintln!("seed {seed}: steady from {start}");
        assert_eq!(start % MSER_BATCH, 0);
        assert!(start >= 25 && start < n / 2, "seed {seed}: start {start}");
    }
}

#[test]
fn steady_start_finds_a_step() {
    // A level that steps down by 3 deg at value 120 of 500, with noise of sd 0.29 deg.
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let series: Vec<f64> = (0..500)
        .map(|i| if i < 120 { 33.0 } else { 30.0 } + noise(&mut rng, 0.5))
        .collect();
    assert_eq!(steady_start(&series), Some(120));
}

#[test]
fn steady_start_keeps_all_of_a_stationary_series() {
    // Pure noise: MSER cuts little (the statistic grows as batches are dropped); over 20
    // seeds none is refused and the cut stays in the first tenth on most.
    let mut early = 0;
    for seed in 0..20 {
        let mut rng = ChaCha8Rng::seed_from_u64(100 + seed);
        let series: Vec<f64> = (0..300).map(|_| 30.0 + noise(&mut rng, 1.0)).collect();
        let start = steady_start(&series).expect("stationary noise settles");
        if start < 30 {
            early += 1;
        }
    }
    assert!(early >= 15, "only {early} of 20 cut in the first tenth");
    // A constant series: nothing to cut.
    assert_eq!(steady_start(&[30.0; 50]), Some(0));
}

#[test]
fn steady_start_refuses_drift_short_series_and_nan() {
    // A ramp never settles: the statistic falls all the way to the half.
    let ramp: Vec<f64> = (0..300).map(|i| 20.0 + 0.05 * i as f64).collect();
    assert_eq!(steady_start(&ramp), None);
    // A ramp with noise on it, too.
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let noisy: Vec<f64> = ramp.iter().map(|v| v + noise(&mut rng, 0.5)).collect();
    assert_eq!(steady_start(&noisy), None);
    // Too few values: fewer than MIN_STEADY_FRAMES would be left at the half.
    for n in [0, 1, 5, 9, 10, 15, 19] {
        assert_eq!(steady_start(&vec![30.0; n]), None, "{n} values");
    }
    assert_eq!(steady_start(&[30.0; 20]), Some(0));
    let mut with_nan = vec![30.0; 50];
    with_nan[17] = f64::NAN;
    assert_eq!(steady_start(&with_nan), None);
}

// ---------------------------------------------------------------------------------------
// The dynamic angle over frames
// ---------------------------------------------------------------------------------------

/// A synthetic frame: a line of tilt `tilt_deg` through height `a_m` at the axis, raised by
/// `shift_m`, sampled at the column centres `(k + 0.5) * PIXEL` for k in `cols`.
fn frame(tilt_deg: f64, shift_m: f64, cols: std::ops::Range<i64>) -> SurfaceFit {
    let a_m = R_DRUM;
    let b = -tan_d(tilt_deg);
    let u_m: Vec<f64> = cols.map(|k| (k as f64 + 0.5) * PIXEL).collect();
    let z_m = u_m.iter().map(|u| a_m + shift_m + b * u).collect();
    SurfaceFit {
        tilt_deg,
        angle_deg: tilt_deg.abs(),
        height_at_axis_m: a_m + shift_m,
        chord_from_m: -30.0 * MM,
        chord_to_m: 30.0 * MM,
        pixel_m: PIXEL,
        u_m,
        z_m,
        residual_rms_m: 0.1 * MM,
        curvature_per_m: 0.5,
    }
}

fn times(n: usize) -> Vec<f64> {
    (0..n).map(|i| 0.02 * i as f64).collect()
}

#[test]
fn dynamic_angle_mean_and_sd_of_known_noise() {
    // 100 frames at 31 deg +- 0.4 deg alternately: MSER keeps them all (the batch means
    // alternate +-0.08 deg and dropping batches only raises the statistic), the mean is 31 and
    // the sample sd 0.4 sqrt(100 / 99).
    let n = 100;
    let frames: Vec<SurfaceFit> = (0..n)
        .map(|i| frame(31.0 + if i % 2 == 0 { 0.4 } else { -0.4 }, 0.0, -150..150))
        .collect();
    let d = dynamic_angle(&frames, &times(n), R_DRUM).expect("steady");
    assert_eq!(d.first_frame, 0);
    assert_eq!(d.frames, n);
    assert!((d.angle_deg - 31.0).abs() < 1e-12, "{}", d.angle_deg);
    let want_sd = 0.4 * (n as f64 / (n as f64 - 1.0)).sqrt();
    assert!(
        (d.sd_frames_deg - want_sd).abs() < 1e-12,
        "{}",
        d.sd_frames_deg
    );
    assert!(d.tilt_sign_consistent);
    assert!((d.curvature_per_m - 0.5).abs() < 1e-12);
    assert!((d.residual_rms_m - 0.1 * MM).abs() < 1e-15);
    assert_eq!(d.steady_from_s, 0.0);
}

#[test]
fn dynamic_angle_drops_the_transient() {
    // 40 frames settling from 40 deg (e^(-i/6)) then 160 at 30 +- 0.3 deg alternately.
    let n = 200;
    let angles: Vec<f64> = (0..n)
        .map(|i| {
            let alt = if i % 2 == 0 { 0.3 } else { -0.3 };
            30.0 + 10.0 * (-(i as f64) / 6.0).exp() + alt
        })
        .collect();
    let frames: Vec<SurfaceFit> = angles.iter().map(|&a| frame(a, 0.0, -150..150)).collect();
    let t = times(n);
    let d = dynamic_angle(&frames, &t, R_DRUM).expect("steady");
    let first = steady_start(&angles).expect("settles");
    assert!(first >= 20 && first < n / 2, "first {first}");
    assert_eq!(d.first_frame, first);
    assert_eq!(d.frames, n - first);
    assert_eq!(d.steady_from_s, t[first]);
    let steady = &angles[first..];
    let mean = steady.iter().sum::<f64>() / steady.len() as f64;
    assert!((d.angle_deg - mean).abs() < 1e-12);
    assert!((d.angle_deg - 30.0).abs() < 0.01, "{}", d.angle_deg);
}

#[test]
fn interface_sd_is_the_surface_shift() {
    // 60 frames, the surface raised and lowered by 0.7 mm alternately; the odd frames' window
    // is shifted by 3 columns, so only the common columns have all 60 heights. Each common
    // column's sample sd is 0.7 mm sqrt(60 / 59); a column seen by only the even frames would
    // give 0 and pull the mean down.
    let n = 60;
    let delta = 0.7 * MM;
    let frames: Vec<SurfaceFit> = (0..n)
        .map(|i| {
            if i % 2 == 0 {
                frame(30.0, delta, -100..100)
            } else {
                frame(30.0, -delta, -97..103)
            }
        })
        .collect();
    let d = dynamic_angle(&frames, &times(n), R_DRUM).expect("steady");
    let want = delta * (n as f64 / (n as f64 - 1.0)).sqrt();
    assert!(
        (d.interface_sd_m - want).abs() < 1e-12,
        "{} vs {want}",
        d.interface_sd_m
    );
    assert!((d.cohesive_index - want / R_DRUM).abs() < 1e-12);
    assert_eq!(d.sd_frames_deg, 0.0);
    // A still surface has no fluctuation.
    let still: Vec<SurfaceFit> = (0..n).map(|_| frame(30.0, 0.0, -100..100)).collect();
    let d = dynamic_angle(&still, &times(n), R_DRUM).expect("steady");
    assert!(d.interface_sd_m.abs() < 1e-15);
}

#[test]
fn dynamic_angle_flags_a_flipping_tilt() {
    let n = 50;
    let frames: Vec<SurfaceFit> = (0..n)
        .map(|i| frame(if i == 33 { -30.0 } else { 30.0 }, 0.0, -100..100))
        .collect();
    let d = dynamic_angle(&frames, &times(n), R_DRUM).expect("steady");
    assert!(!d.tilt_sign_consistent);
    assert!((d.angle_deg - 30.0).abs() < 1e-12);
}

#[test]
fn dynamic_angle_refusals_say_what_to_do() {
    let n = 100;
    let ramp: Vec<SurfaceFit> = (0..n)
        .map(|i| frame(20.0 + 0.1 * i as f64, 0.0, -100..100))
        .collect();
    let t = times(n);
    let err = dynamic_angle(&ramp, &t, R_DRUM).expect_err("never settles");
    let msg = err.to_string();
    assert!(
        matches!(err, DrumMeasureError::NotSettled(100, ..)),
        "{msg}"
    );
    assert!(
        msg.contains("did not settle over 100 frame(s) from 0 to 1.98 s"),
        "{msg}"
    );
    assert!(msg.contains("run the drum longer"), "{msg}");
    assert!(matches!(
        dynamic_angle(&ramp, &t[..99], R_DRUM),
        Err(DrumMeasureError::LengthMismatch(100, 99))
    ));
    assert!(matches!(
        dynamic_angle(&[], &[], R_DRUM),
        Err(DrumMeasureError::NoFrames)
    ));
    let steady: Vec<SurfaceFit> = (0..n).map(|_| frame(30.0, 0.0, -100..100)).collect();
    for r in [0.0, -1.0, f64::NAN] {
        assert!(matches!(
            dynamic_angle(&steady, &t, r),
            Err(DrumMeasureError::BadRadius(_))
        ));
    }
    // Too few frames to settle.
    assert!(matches!(
        dynamic_angle(&steady[..12], &t[..12], R_DRUM),
        Err(DrumMeasureError::NotSettled(12, ..))
    ));
    // Frames at different pixels do not share columns.
    let mut mixed = steady.clone();
    mixed[70].pixel_m = 2.0 * PIXEL;
    assert!(matches!(
        dynamic_angle(&mixed, &t, R_DRUM),
        Err(DrumMeasureError::PixelMismatch(..))
    ));
    // Windows that never overlap.
    let apart: Vec<SurfaceFit> = (0..n)
        .map(|i| frame(30.0, 0.0, if i % 2 == 0 { -100..-50 } else { 50..100 }))
        .collect();
    assert!(matches!(
        dynamic_angle(&apart, &t, R_DRUM),
        Err(DrumMeasureError::NoCommonWindow(100))
    ));
}

#[test]
fn dynamic_angle_round_trips_through_json() {
    let frames: Vec<SurfaceFit> = (0..40).map(|_| frame(28.0, 0.0, -50..50)).collect();
    let d = dynamic_angle(&frames, &times(40), R_DRUM).expect("steady");
    let text = serde_json::to_string(&d).expect("serialise");
    let back: DynamicAngle = serde_json::from_str(&text).expect("deserialise");
    assert_eq!(back.frames, d.frames);
    assert_eq!(back.angle_deg, d.angle_deg);
}

// ---------------------------------------------------------------------------------------
// Froude number and regime
// ---------------------------------------------------------------------------------------

#[test]
fn froude_of_a_40_mm_drum_at_10_rpm() {
    let omega = 10.0 * 2.0 * std::f64::consts::PI / 60.0;
    let fr = froude(omega, R_DRUM, 9.81);
    // (1.0472 rad/s)^2 * 0.04 m / 9.81 m/s^2 = 4.4715e-3.
    assert!((fr - 4.4715e-3).abs() < 1e-7, "{fr}");
    assert_eq!(regime(fr), Regime::Rolling);
}

#[test]
fn regime_at_each_boundary_and_inside_each_range() {
    use Regime::*;
    let cases = [
        (0.0, Slumping),
        (1e-5, Slumping),
        (0.99e-4, Slumping),
        (1e-4, Rolling),
        (1e-3, Rolling),
        (0.99e-2, Rolling),
        (1e-2, Cascading),
        (0.05, Cascading),
        (0.0999, Cascading),
        (0.1, Cataracting),
        (0.5, Cataracting),
        (0.999, Cataracting),
        (1.0, Centrifuging),
        (3.0, Centrifuging),
    ];
    for (fr, want) in cases {
        assert_eq!(regime(fr), want, "Fr {fr}");
    }
    // The bounds are increasing and each names the regime below it, in order.
    let order = [Slumping, Rolling, Cascading, Cataracting];
    for (k, (r, bound)) in FROUDE_BOUNDS.iter().enumerate() {
        assert_eq!(*r, order[k]);
        assert_eq!(
            regime(*bound),
            if k + 1 < 4 {
                order[k + 1]
            } else {
                Centrifuging
            }
        );
    }
}

#[test]
fn regime_names_are_snake_case() {
    let names = [
        (Regime::Slumping, "slumping"),
        (Regime::Rolling, "rolling"),
        (Regime::Cascading, "cascading"),
        (Regime::Cataracting, "cataracting"),
        (Regime::Centrifuging, "centrifuging"),
    ];
    for (r, name) in names {
        assert_eq!(r.to_string(), name);
        assert_eq!(
            serde_json::to_string(&r).expect("serialise"),
            format!("\"{name}\"")
        );
    }
}
