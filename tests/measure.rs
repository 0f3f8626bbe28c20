//! Tests of the silhouette measurement (docs/procedure.md 2): equal-area angle, profile fits,
//! the exact raster and aggregation over azimuths (the PNG path: tests/measure_png.rs).

use std::f64::consts::PI;

use repose::measure::*;

mod common;
use common::draw::*;

// ---------------------------------------------------------------------------------------
// Equal-area angle and profile fits on drawn shapes
// ---------------------------------------------------------------------------------------

#[test]
fn isosceles_triangles_recover_base_angle() {
    let mut worst_area: f64 = 0.0;
    let mut worst_prof: f64 = 0.0;
    for &(d, p) in &[(40.0 * MM, 0.05 * MM), (100.0 * MM, 0.1 * MM)] {
        for &theta in &[10.0, 20.0, 30.0, 45.0] {
            let r = d / 2.0;
            let h = r * tan_d(theta);
            let sil = Draw::new(d, p, h).draw(|u| h - u.abs() * tan_d(theta));
            let m = measure_silhouette(&sil, d, 0.0).unwrap();
            let e_area = (m.angle_deg - theta).abs();
            let prof = m.profile_angle_deg.unwrap();
            let (l, rt) = (m.profile_left_deg.unwrap(), m.profile_right_deg.unwrap());
            let e_prof = (prof - theta)
                .abs()
                .max((l - theta).abs())
                .max((rt - theta).abs());
            eprintln!(
                "D {:.0} mm p {:.2} mm theta {theta}: equal-area {:.3} profile {:.3} (L {:.3} R {:.3})",
                d / MM,
                p / MM,
                m.angle_deg,
                prof,
                l,
                rt
            );
            assert!(e_area < 0.5, "equal-area {} vs {theta}", m.angle_deg);
            assert!(e_prof < 0.5, "profile {prof} ({l}, {rt}) vs {theta}");
            // h = 2A/D is the triangle's height
            assert!(
                (m.height_m - h).abs() < 0.01 * h + p,
                "h {} vs {h}",
                m.height_m
            );
            worst_area = worst_area.max(e_area);
            worst_prof = worst_prof.max(e_prof);
        }
    }
    eprintln!("worst |error|: equal-area {worst_area:.4} deg, profile {worst_prof:.4} deg");
}

/// The error bar a picture's measurement gives (`checks::base_row_error_deg`) is what a base
/// line one row off does to the equal-area angle: on drawn cones of 20-50 deg and 60-250 px
/// of base radius, moving the base line up a row changes the angle by the bar within 10%.
#[test]
fn a_base_line_one_row_off_moves_the_angle_by_the_error_bar() {
    for &(r_px, theta) in &[(60.0, 20.0), (100.0, 35.0), (160.0, 45.0), (250.0, 50.0)] {
        let p = 0.1 * MM;
        let d = 2.0 * r_px * p;
        let h = 0.5 * d * tan_d(theta);
        let sil = Draw::new(d, p, h).draw(|u| h - u.abs() * tan_d(theta));
        let m = measure_silhouette(&sil, d, 0.0).unwrap();
        let up = Silhouette {
            base_row: sil.base_row - 1,
            ..sil.clone()
        };
        let moved = measure_silhouette(&up, d, 0.0).unwrap();
        let bar = checks::base_row_error_deg(m.angle_deg, r_px);
        let change = (m.angle_deg - moved.angle_deg).abs();
        eprintln!("R {r_px} px, {theta} deg: one row moves it {change:.3} deg, bar {bar:.3}");
        assert!(
            (change / bar - 1.0).abs() < 0.1,
            "R {r_px} px {theta} deg: a row moves the angle {change} deg, the bar says {bar}"
        );
    }
}

#[test]
fn base_centre_on_a_column_centre_gives_the_same_angles() {
    let (d, p, theta) = (40.0 * MM, 0.05 * MM, 30.0);
    let h = d / 2.0 * tan_d(theta);
    let mut dr = Draw::new(d, p, h);
    dr.centre_on_column_centre = true;
    let sil = dr.draw(|u| h - u.abs() * tan_d(theta));
    assert_eq!(sil.image.width % 2, 1);
    let m = measure_silhouette(&sil, d, 0.0).unwrap();
    assert!((m.angle_deg - theta).abs() < 0.5, "{}", m.angle_deg);
    assert!((m.profile_angle_deg.unwrap() - theta).abs() < 0.5);
}

/// Truncated cone of 45 deg on D = 40 mm, cut at half its height (flat top over |u| <= R/2).
/// Equal area: A = H_t (D - H_t / tan 45) = 10 mm x 30 mm = 300 mm^2, angle atan(4A/D^2) =
/// atan(0.75) = 36.87 deg. Profile: over |u| in [0.2R, 0.8R] the edge is flat up to 0.5R and
/// falls at 45 deg beyond; the continuous least-squares slope is -0.5 tan 45 (cov(x, ramp) =
/// -0.015, var(x) = 0.03 in units of R), so the profile angle is atan(0.5) = 26.57 deg.
#[test]
fn truncated_cone_equal_area_and_profile_differ_as_computed() {
    let (d, p) = (40.0 * MM, 0.05 * MM);
    let r = d / 2.0;
    let ht = r / 2.0; // tan 45 = 1
    let sil = Draw::new(d, p, ht).draw(|u| ht.min(r - u.abs()));
    let m = measure_silhouette(&sil, d, 0.0).unwrap();
    let want_area = atan_d(0.75);
    let want_prof = atan_d(0.5);
    eprintln!(
        "truncated cone: equal-area {:.3} (want {want_area:.3}), profile {:.3} (want {want_prof:.3})",
        m.angle_deg,
        m.profile_angle_deg.unwrap()
    );
    assert!((m.area_m2 - 300.0 * MM * MM).abs() < 0.005 * 300.0 * MM * MM);
    assert!((m.angle_deg - want_area).abs() < 0.5);
    assert!((m.profile_angle_deg.unwrap() - want_prof).abs() < 0.5);
    assert!((m.profile_left_deg.unwrap() - want_prof).abs() < 0.5);
    assert!((m.profile_right_deg.unwrap() - want_prof).abs() < 0.5);
}

/// A 20 deg cone on a 4 mm slab (the monolayer effect of docs/procedure.md 2): the profile
/// sees only the slope, 20 deg; the equal-area angle is atan(tan 20 + 4 t / D) = 37.38 deg.
#[test]
fn cone_on_a_slab_profile_sees_slope_equal_area_sees_slab() {
    let (d, p, theta, t) = (40.0 * MM, 0.05 * MM, 20.0, 4.0 * MM);
    let r = d / 2.0;
    let sil = Draw::new(d, p, t + r * tan_d(theta)).draw(|u| t + (r - u.abs()) * tan_d(theta));
    let m = measure_silhouette(&sil, d, 0.0).unwrap();
    let want_area = atan_d(tan_d(theta) + 4.0 * t / d);
    eprintln!(
        "cone on slab: equal-area {:.3} (want {want_area:.3}), profile {:.3} (want {theta})",
        m.angle_deg,
        m.profile_angle_deg.unwrap()
    );
    assert!((m.angle_deg - want_area).abs() < 0.5);
    assert!((m.profile_angle_deg.unwrap() - theta).abs() < 0.5);
}

/// Left flank 20 deg, right flank 40 deg: each flank is fitted on its own side and the
/// equal-area angle is atan((tan 20 + tan 40) / 2) = 30.83 deg.
#[test]
fn asymmetric_heap_flanks_are_fitted_separately() {
    let (d, p) = (40.0 * MM, 0.05 * MM);
    let r = d / 2.0;
    let f = |u: f64| (r - u.abs()) * if u < 0.0 { tan_d(20.0) } else { tan_d(40.0) };
    let sil = Draw::new(d, p, r * tan_d(40.0)).draw(f);
    let m = measure_silhouette(&sil, d, 0.0).unwrap();
    let (l, rt) = (m.profile_left_deg.unwrap(), m.profile_right_deg.unwrap());
    eprintln!(
        "asymmetric: L {l:.3} R {rt:.3} equal-area {:.3}",
        m.angle_deg
    );
    assert!((l - 20.0).abs() < 0.5, "left {l}");
    assert!((rt - 40.0).abs() < 0.5, "right {rt}");
    assert!((m.profile_angle_deg.unwrap() - 30.0).abs() < 0.5);
    let want = atan_d((tan_d(20.0) + tan_d(40.0)) / 2.0);
    assert!(
        (m.angle_deg - want).abs() < 0.5,
        "{} vs {want}",
        m.angle_deg
    );
}

/// Rows below the base and material beyond |u| > D/2 do not count; the footprint test uses
/// pixel centres (a column whose centre is just outside is excluded).
#[test]
fn only_pixels_above_base_and_inside_footprint_count() {
    let (d, p, theta) = (40.0 * MM, 0.05 * MM, 30.0);
    let h = d / 2.0 * tan_d(theta);
    let plain = Draw::new(d, p, h).draw(|u| h - u.abs() * tan_d(theta));
    let m0 = measure_silhouette(&plain, d, 0.0).unwrap();

    let mut dr = Draw::new(d, p, h);
    dr.below = 30;
    dr.fill_below = true;
    let mut sil = dr.draw(|u| h - u.abs() * tan_d(theta));
    // a lump of material just outside the footprint on both sides (columns whose centre has
    // |u| > R), full height
    let n = sil.centre_col as usize;
    let r_px = (d / 2.0 / p).round() as usize; // 400
    for row in 0..sil.base_row {
        for col in (n + r_px)..(n + r_px + 10) {
            sil.image.set(col, row, true);
        }
        for col in (n - r_px - 10)..(n - r_px) {
            sil.image.set(col, row, true);
        }
    }
    let m1 = measure_silhouette(&sil, d, 0.0).unwrap();
    assert_eq!(m0.area_m2, m1.area_m2);
    assert_eq!(m0.angle_deg, m1.angle_deg);
    assert_eq!(m0.profile_angle_deg, m1.profile_angle_deg);

    // the count is exactly the pixels drawn above the base inside the footprint
    let mut count = 0usize;
    for row in 0..plain.base_row {
        for col in 0..plain.image.width {
            count += plain.image.get(col, row) as usize;
        }
    }
    assert!((m0.area_m2 - count as f64 * p * p).abs() < 1e-18);
}

#[test]
fn empty_view_has_zero_angle_and_no_profile() {
    let sil = Silhouette {
        image: BinaryImage::new(1000, 10),
        pixel_m: 0.05 * MM,
        base_row: 10,
        centre_col: 500.0,
    };
    let m = measure_silhouette(&sil, 40.0 * MM, 0.0).unwrap();
    assert_eq!(m.area_m2, 0.0);
    assert_eq!(m.angle_deg, 0.0);
    assert_eq!(m.profile_angle_deg, None);
    assert_eq!(m.profile_left_deg, None);
    assert_eq!(m.profile_right_deg, None);
}

/// A flank with fewer than 3 columns of material gives None; the other flank alone gives the
/// profile angle.
#[test]
fn profile_needs_three_columns_per_flank() {
    let (d, p, theta) = (40.0 * MM, 0.05 * MM, 30.0);
    let r = d / 2.0;
    let h = r * tan_d(theta);
    // right flank only, plus 2 columns of material in the left fit window
    let mut sil = Draw::new(d, p, h).draw(|u| if u > 0.0 { h - u * tan_d(theta) } else { -1.0 });
    let n = sil.centre_col as usize;
    for k in 0..2 {
        let col = n - 200 - k; // |u| about 0.5 R
        sil.image.set(col, sil.base_row - 1, true);
    }
    let m = measure_silhouette(&sil, d, 0.0).unwrap();
    assert_eq!(m.profile_left_deg, None);
    let rt = m.profile_right_deg.unwrap();
    assert!((rt - theta).abs() < 0.5);
    assert_eq!(m.profile_angle_deg, Some(rt));
    // with a third column the left flank is fitted (a flat line at one pixel: 0 deg)
    sil.image.set(n - 202, sil.base_row - 1, true);
    let m = measure_silhouette(&sil, d, 0.0).unwrap();
    assert!(m.profile_left_deg.unwrap().abs() < 1e-9);
}

#[test]
fn measure_silhouette_rejects_bad_input() {
    let (d, p) = (40.0 * MM, 0.05 * MM);
    let good = Draw::new(d, p, 1.0 * MM).draw(|_| 0.5 * MM);
    for bad_p in [0.0, -1e-4, f64::NAN, f64::INFINITY] {
        let mut s = good.clone();
        s.pixel_m = bad_p;
        assert!(matches!(
            measure_silhouette(&s, d, 0.0),
            Err(MeasureError::BadPixelSize(_))
        ));
    }
    assert!(matches!(
        measure_silhouette(&good, 0.0, 0.0),
        Err(MeasureError::BadBaseDiameter(_))
    ));
    // base wider than the image: 40 mm base in a 40 mm + 2 x 20 px wide image is fine, 43 mm
    // is not
    assert!(measure_silhouette(&good, d + 2.0 * 20.0 * p, 0.0).is_ok());
    assert!(matches!(
        measure_silhouette(&good, 43.0 * MM, 0.0),
        Err(MeasureError::BaseWiderThanImage { .. })
    ));
    let mut s = good.clone();
    s.centre_col = 100.0; // footprint leaves the left edge
    assert!(matches!(
        measure_silhouette(&s, d, 0.0),
        Err(MeasureError::BaseWiderThanImage { .. })
    ));
    let mut s = good.clone();
    s.base_row = 0;
    assert!(matches!(
        measure_silhouette(&s, d, 0.0),
        Err(MeasureError::BadBaseRow { .. })
    ));
    s.base_row = s.image.height + 1;
    assert!(matches!(
        measure_silhouette(&s, d, 0.0),
        Err(MeasureError::BadBaseRow { .. })
    ));
    let empty = Silhouette {
        image: BinaryImage::new(0, 0),
        pixel_m: p,
        base_row: 0,
        centre_col: 0.0,
    };
    assert!(matches!(
        measure_silhouette(&empty, d, 0.0),
        Err(MeasureError::EmptyImage { .. })
    ));
    let mut s = good.clone();
    s.image.pixels.pop();
    assert!(matches!(
        measure_silhouette(&s, d, 0.0),
        Err(MeasureError::MalformedImage { .. })
    ));
}

// ---------------------------------------------------------------------------------------
// Raster
// ---------------------------------------------------------------------------------------

/// Brute force reference: every pixel against every sphere, in metres.
fn brute_force(sil: &Silhouette, spheres: &[[f64; 4]], c: [f64; 3], az: f64) -> BinaryImage {
    let (s, co) = az.to_radians().sin_cos();
    let p = sil.pixel_m;
    let mut img = BinaryImage::new(sil.image.width, sil.image.height);
    for row in 0..sil.image.height {
        let z = (sil.base_row as f64 - row as f64 - 0.5) * p;
        for col in 0..sil.image.width {
            let u = (col as f64 + 0.5 - sil.centre_col) * p;
            let hit = spheres.iter().any(|sp| {
                let us = (sp[0] - c[0]) * co + (sp[1] - c[1]) * s;
                let zs = sp[2] - c[2];
                (u - us).powi(2) + (z - zs).powi(2) <= sp[3] * sp[3]
            });
            img.set(col, row, hit);
        }
    }
    img
}

#[test]
fn raster_geometry_and_brute_force_agreement() {
    // one resting sphere r = 1 mm, D = 10 mm, pixel 0.1 mm: margin 2 mm, n = 70 columns each
    // side, rows = 20 (sphere top at 2 mm) + 1
    let sil = rasterise(
        &[[0.0, 0.0, 1.0 * MM, 1.0 * MM]],
        [0.0; 3],
        10.0 * MM,
        0.0,
        0.1 * MM,
    );
    assert_eq!(sil.image.width, 140);
    assert_eq!(sil.centre_col, 70.0);
    assert_eq!(sil.image.height, 21);
    assert_eq!(sil.base_row, 21);
    // top row empty, bottom row covered under the sphere, symmetric about the centre
    assert!((0..140).all(|c| !sil.image.get(c, 0)));
    assert!(sil.image.get(69, 20) && sil.image.get(70, 20));
    for row in 0..21 {
        for col in 0..70 {
            assert_eq!(sil.image.get(col, row), sil.image.get(139 - col, row));
        }
    }
    // large spheres widen the margin to 2 r
    let sil = rasterise(
        &[[0.0, 0.0, 3.0 * MM, 3.0 * MM]],
        [0.0; 3],
        10.0 * MM,
        0.0,
        0.1 * MM,
    );
    assert_eq!(sil.image.width, 2 * 110);
    assert_eq!(sil.image.height, 61);
    // no spheres: one empty row
    let sil = rasterise(&[], [0.0; 3], 10.0 * MM, 0.0, 0.1 * MM);
    assert_eq!((sil.image.height, sil.image.count()), (1, 0));

    // random spheres (some partly below the base, some beyond the image edge), random
    // azimuths and an off-origin base centre: identical to the brute-force raster
    let mut rng = Lcg(12345);
    let c = [0.3, -0.2, 0.05];
    for trial in 0..6 {
        let spheres: Vec<[f64; 4]> = (0..25)
            .map(|_| {
                [
                    c[0] + (rng.next() - 0.5) * 34.0 * MM,
                    c[1] + (rng.next() - 0.5) * 34.0 * MM,
                    c[2] + (rng.next() - 0.1) * 12.0 * MM,
                    (0.3 + rng.next() * 2.2) * MM,
                ]
            })
            .collect();
        let az = rng.next() * 360.0;
        let p = (0.07 + 0.05 * rng.next()) * MM;
        let sil = rasterise(&spheres, c, 20.0 * MM, az, p);
        let reference = brute_force(&sil, &spheres, c, az);
        let diff = sil
            .image
            .pixels
            .iter()
            .zip(&reference.pixels)
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(diff, 0, "trial {trial}: {diff} pixels differ");
        assert!(sil.image.count() > 1000);
    }
}

/// Five non-overlapping spheres in a row along x, all inside |u| <= D/2 and above the base:
/// covered area = sum of pi r^2. Rotated onto the y axis and seen at azimuth 90 they give the
/// same image; the x row seen at azimuth 90 collapses onto u = 0 (the largest disc only).
#[test]
fn known_packing_area_and_azimuth() {
    let (d, p) = (40.0 * MM, 0.05 * MM);
    let c = [0.01, 0.02, 0.0];
    let xs = [-14.0, -8.0, 0.0, 8.0, 14.0];
    let rs = [1.0, 1.5, 2.0, 1.5, 1.0];
    let along_x: Vec<[f64; 4]> = xs
        .iter()
        .zip(&rs)
        .map(|(&x, &r)| [c[0] + x * MM, c[1], 5.0 * MM, r * MM])
        .collect();
    let along_y: Vec<[f64; 4]> = xs
        .iter()
        .zip(&rs)
        .map(|(&x, &r)| [c[0], c[1] + x * MM, 5.0 * MM, r * MM])
        .collect();
    let want: f64 = rs.iter().map(|r| PI * (r * MM).powi(2)).sum();

    let sx = rasterise(&along_x, c, d, 0.0, p);
    let mx = measure_silhouette(&sx, d, 0.0).unwrap();
    let rel = (mx.area_m2 - want).abs() / want;
    eprintln!(
        "5 spheres: area {:.5e} m^2 vs sum pi r^2 {want:.5e}: rel. error {rel:.2e}",
        mx.area_m2
    );
    assert!(rel < 0.005);
    assert_eq!(sx.image.count() as f64 * p * p, mx.area_m2); // everything lies in the footprint

    let sy = rasterise(&along_y, c, d, 90.0, p);
    let my = measure_silhouette(&sy, d, 90.0).unwrap();
    let pix_diff = (sx.image.count() as i64 - sy.image.count() as i64).abs();
    assert!(pix_diff <= 4, "az 0 vs az 90: {pix_diff} pixels");
    assert!((mx.angle_deg - my.angle_deg).abs() < 1e-3);

    // the x row seen from azimuth 90: all discs at u = 0 and z = 5 mm, union = the r = 2 mm disc
    let s90 = rasterise(&along_x, c, d, 90.0, p);
    let m90 = measure_silhouette(&s90, d, 90.0).unwrap();
    let one = PI * (2.0 * MM).powi(2);
    eprintln!(
        "x row at az 90: area {:.5e} vs one disc {one:.5e}",
        m90.area_m2
    );
    assert!((m90.area_m2 - one).abs() / one < 0.005);
    // (1 + 2.25 + 4 + 2.25 + 1) / 4 = 2.625 times the largest disc when apart
    assert!((mx.area_m2 / m90.area_m2 - 2.625).abs() < 0.02);
    // and from azimuth 180 the row is mirrored: the same area
    let s180 = rasterise(&along_x, c, d, 180.0, p);
    let pix_diff = (s180.image.count() as i64 - sx.image.count() as i64).abs();
    assert!(pix_diff <= 4);
}

/// Dense hexagonal monolayer of spheres of diameter `d` resting on the base (z = r), centres
/// on the disk |centre| <= `limit`, lattice turned by `rot_deg` about z.
fn hex_layer(d: f64, limit: f64, rot_deg: f64) -> Vec<[f64; 4]> {
    let r = d / 2.0;
    let (s, c) = rot_deg.to_radians().sin_cos();
    let n = (limit / d).ceil() as i64 + 2;
    let mut v = Vec::new();
    for j in -2 * n..=2 * n {
        for i in -n..=n {
            let x0 = i as f64 * d + if j % 2 != 0 { r } else { 0.0 };
            let y0 = j as f64 * d * 3f64.sqrt() / 2.0;
            let (x, y) = (c * x0 - s * y0, s * x0 + c * y0);
            if (x * x + y * y).sqrt() <= limit + 1e-12 {
                v.push([x, y, r, r]);
            }
        }
    }
    v
}

/// docs/procedure.md 2: a flat monolayer of d = 4 mm on D = 40 mm reads atan(4 d / D) =
/// 21.80 deg.
/// Seen along a lattice direction the projected discs repeat every r and leave cusps at the
/// top and bottom of the band; the band then holds a fraction sqrt(3)/4 + pi/6 = 0.9566 of
/// d x D, i.e. atan(0.4 x 0.9566) = 20.94 deg.
#[test]
fn hexagonal_monolayer_reads_atan_4d_over_d() {
    let (d, big_d, p) = (4.0 * MM, 40.0 * MM, 0.05 * MM);
    let want = atan_d(4.0 * d / big_d);
    assert!((want - 21.80).abs() < 0.01);
    // lattice turned by 7 deg: no view of the 12 lies along a lattice direction
    let spheres = hex_layer(d, big_d / 2.0, 7.0);
    let (m, sils) = measure_heap(&spheres, [0.0; 3], big_d, 12, p).unwrap();
    assert_eq!(sils.len(), 12);
    let worst = m
        .azimuths
        .iter()
        .map(|a| (a.angle_deg - want).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "hex monolayer ({} spheres): mean {:.3} deg (want {want:.3}), spread {:.3}, worst view off by {worst:.3}",
        spheres.len(),
        m.angle_deg,
        m.angle_spread_deg
    );
    assert!((m.angle_deg - want).abs() < 0.5);
    assert!(worst < 0.5);
    // the layer's profile is flat
    assert!(m.angle_profile_deg.unwrap().abs() < 2.0);

    // along a lattice row (azimuth 0, lattice not turned): the hand-computed cusp deficit
    let spheres = hex_layer(d, big_d / 2.0, 0.0);
    let sil = rasterise(&spheres, [0.0; 3], big_d, 0.0, p);
    let m0 = measure_silhouette(&sil, big_d, 0.0).unwrap();
    let want0 = atan_d(4.0 * d / big_d * (3f64.sqrt() / 4.0 + PI / 6.0));
    eprintln!(
        "hex monolayer along a row: {:.3} deg (want {want0:.3})",
        m0.angle_deg
    );
    assert!((m0.angle_deg - want0).abs() < 0.1);
}

// ---------------------------------------------------------------------------------------
// Aggregation and measure_heap
// ---------------------------------------------------------------------------------------

fn az(azimuth_deg: f64, angle_deg: f64, prof: Option<f64>) -> AzimuthMeasurement {
    AzimuthMeasurement {
        azimuth_deg,
        area_m2: 0.0,
        height_m: 0.0,
        angle_deg,
        profile_angle_deg: prof,
        profile_left_deg: prof,
        profile_right_deg: prof,
    }
}

#[test]
fn aggregate_mean_and_sample_spread() {
    // angles 20, 22, 27: mean 23, sample sd sqrt((9 + 1 + 16) / 2) = sqrt(13) = 3.6056
    // profiles 10, -, 14: mean 12, sample sd sqrt((4 + 4) / 1) = 2.8284
    let per = vec![
        az(0.0, 20.0, Some(10.0)),
        az(60.0, 22.0, None),
        az(120.0, 27.0, Some(14.0)),
    ];
    let h = aggregate(per, 1e-4, 0.04);
    assert_eq!(h.pixel_m, 1e-4);
    assert_eq!(h.base_diameter_m, 0.04);
    assert_eq!(h.azimuths.len(), 3);
    assert!((h.angle_deg - 23.0).abs() < 1e-12);
    assert!((h.angle_spread_deg - 13f64.sqrt()).abs() < 1e-12);
    assert!((h.angle_profile_deg.unwrap() - 12.0).abs() < 1e-12);
    assert!((h.angle_profile_spread_deg.unwrap() - 8f64.sqrt()).abs() < 1e-12);

    let one = aggregate(vec![az(0.0, 31.5, Some(25.0))], 1e-4, 0.04);
    assert_eq!(one.angle_deg, 31.5);
    assert_eq!(one.angle_spread_deg, 0.0);
    assert_eq!(one.angle_profile_spread_deg, Some(0.0));
    let none = aggregate(vec![az(0.0, 31.5, None), az(90.0, 29.5, None)], 1e-4, 0.04);
    assert_eq!(none.angle_profile_deg, None);
    assert_eq!(none.angle_profile_spread_deg, None);
    assert!((none.angle_spread_deg - 2f64.sqrt()).abs() < 1e-12);
    // serialises (NaN-free here)
    let js = serde_json::to_string(&h).unwrap();
    assert!(js.contains("\"angle_deg\":23"));
}

#[test]
fn measure_heap_azimuths_and_errors() {
    let spheres = hex_layer(4.0 * MM, 20.0 * MM, 7.0);
    let (m, sils) = measure_heap(&spheres, [0.0; 3], 40.0 * MM, 4, 0.1 * MM).unwrap();
    let azs: Vec<f64> = m.azimuths.iter().map(|a| a.azimuth_deg).collect();
    assert_eq!(azs, vec![0.0, 45.0, 90.0, 135.0]);
    assert_eq!(sils.len(), 4);
    for (a, s) in m.azimuths.iter().zip(&sils) {
        let again = measure_silhouette(s, 40.0 * MM, a.azimuth_deg).unwrap();
        assert_eq!(again.area_m2, a.area_m2);
    }
    let mean = m.azimuths.iter().map(|a| a.angle_deg).sum::<f64>() / 4.0;
    assert!((m.angle_deg - mean).abs() < 1e-12);

    assert!(matches!(
        measure_heap(&spheres, [0.0; 3], 40.0 * MM, 0, 0.1 * MM),
        Err(MeasureError::NoAzimuths)
    ));
    assert!(matches!(
        measure_heap(&spheres, [0.0; 3], 40.0 * MM, 2, 0.0),
        Err(MeasureError::BadPixelSize(_))
    ));
    assert!(matches!(
        measure_heap(&spheres, [0.0; 3], -1.0, 2, 0.1 * MM),
        Err(MeasureError::BadBaseDiameter(_))
    ));
    let mut bad = spheres.clone();
    bad[7][2] = f64::NAN;
    assert!(matches!(
        measure_heap(&bad, [0.0; 3], 40.0 * MM, 2, 0.1 * MM),
        Err(MeasureError::BadSphere { index: 7, .. })
    ));
    // a sphere far above the base would need an enormous image
    let mut far = spheres.clone();
    far.push([0.0, 0.0, 1.0e4, 2.0 * MM]);
    assert!(matches!(
        measure_heap(&far, [0.0; 3], 40.0 * MM, 1, 0.01 * MM),
        Err(MeasureError::ImageTooLarge { .. })
    ));
}

// ---------------------------------------------------------------------------------------
// PNG
// ---------------------------------------------------------------------------------------

/// A mask of a 45 deg heap of foot `foot` px (centred, its bottom row at `top - 1`) on a band
/// of `rows` rows from `top` down, `band` px wide, and under it a ragged row (every third
/// pixel of the band's middle third set: the plate's partly covered lowest row).
fn heap_on_band(foot: usize, band: usize, rows: usize, top: usize) -> BinaryImage {
    let (w, h) = (600, top + rows + 4);
    let mut img = BinaryImage::new(w, h);
    let c = w / 2;
    for r in 0..top {
        let half = (foot / 2).saturating_sub(top - 1 - r);
        for x in c - half..c + half {
            img.pixels[r * w + x] = half > 0;
        }
    }
    for r in top..top + rows {
        for x in c - band / 2..c + band / 2 {
            img.pixels[r * w + x] = true;
        }
    }
    for x in (c - band / 6..c + band / 6).step_by(3) {
        img.pixels[(top + rows) * w + x] = true;
    }
    img
}

/// A plate is found above a ragged lowest row, and a thin band the foot covers to its ends
/// is told apart as one that may be the foot itself (a foot blurred into a contrasting
/// table looks the same); a band sticking out past the foot, or thicker than a blur
/// reaches, is a plate.
#[test]
fn a_plate_is_found_above_its_ragged_row_and_a_band_the_foot_covers_may_be_the_foot() {
    use repose::measure::plate::{find_plate, may_be_foot, PLATE_BLUR_ROWS};
    let top = 200;
    let lowest = |img: &BinaryImage| {
        (0..img.height)
            .rev()
            .find(|&r| {
                img.pixels[r * img.width..(r + 1) * img.width]
                    .iter()
                    .any(|&v| v)
            })
            .unwrap()
    };
    let wide = heap_on_band(300, 380, 6, top);
    let p = find_plate(&wide, lowest(&wide)).expect("a plate above its ragged row");
    assert_eq!((p.top_row, p.rows, p.right + 1 - p.left), (top, 6, 380));
    assert!(
        !may_be_foot(&wide, &p, false),
        "a plate 40 px past the foot is a plate"
    );
    let covered = heap_on_band(300, 300, 6, top);
    let p = find_plate(&covered, lowest(&covered)).expect("a band under the foot");
    assert!(
        may_be_foot(&covered, &p, false),
        "6 rows the foot covers may be the foot"
    );
    let thick = heap_on_band(300, 300, PLATE_BLUR_ROWS + 2, top);
    let p = find_plate(&thick, lowest(&thick)).expect("a thick band");
    assert!(
        !may_be_foot(&thick, &p, false),
        "a band thicker than blur reaches is a plate"
    );
    // Three rows are a plate where the heap stands well inside them, not under a foot 2 px
    // inside them (a steep foot holds its extent over 3 rows).
    let thin = heap_on_band(300, 340, 3, top);
    let p = find_plate(&thin, lowest(&thin)).expect("a thin plate past the foot");
    assert_eq!((p.top_row, p.rows), (top, 3));
    let steep = heap_on_band(296, 300, 3, top);
    assert_eq!(find_plate(&steep, lowest(&steep)), None);
    // Specks of noise hanging 3 rows below a plate's ragged row do not hide it.
    let mut specked = heap_on_band(300, 380, 6, top);
    for r in top + 7..top + 10 {
        for x in 200..203 {
            specked.pixels[r * specked.width + x] = true;
        }
    }
    let p = find_plate(&specked, lowest(&specked)).expect("a plate above its specks");
    assert_eq!((p.top_row, p.rows), (top, 6));
}
