//! `repose measure` on a corpus of synthetic photographs of heaps of known angle
//! (tests/common/heap_photo.rs): tables, textured walls, vignetting, grains, shadows, a box
//! beside the heap, low contrast, blur, a tilted camera, JPEG, plates, and combinations.
//! Every picture is measured right (equal-area within 0.5 deg, profile within 1.5 deg) or
//! refused with a reason; none is measured wrong, and at least 90% are measured. Beside it,
//! single cases whose truth is checked alone (the outline's closed form, a sharp cone, a
//! tilted view, a table of the heap's tone).
//!
//! `cargo test --release --test photo_corpus -- --nocapture` prints the table;
//! `REPOSE_CORPUS_OUT=folder` also copies the pictures there.

use std::path::Path;

use rayon::prelude::*;
use repose::measure::{measure_picture, PngOptions};

mod common;
use common::files::temp_dir;
use common::heap_corpus::{corpus, light, Case};
use common::heap_photo::{self, HeapPhoto, Plate, PIXEL_M};

/// Tolerances of a right measurement, degrees.
const EQUAL_AREA_TOL_DEG: f64 = 0.5;
const PROFILE_TOL_DEG: f64 = 1.5;
/// The share of the corpus that must be measured (not refused).
const MIN_MEASURED: f64 = 0.9;

/// What the measurement made of one picture.
#[derive(Clone, Debug)]
enum Outcome {
    Measured {
        equal_area_deg: f64,
        profile_deg: Option<f64>,
    },
    Refused(String),
}

/// The one use of the measurement API: a picture at 0.1 mm a pixel, base `base_diameter_m`,
/// everything else detected.
fn measure(path: &Path, base_diameter_m: f64) -> Outcome {
    let opts = PngOptions {
        pixel_m: Some(PIXEL_M),
        base_diameter_m,
        invert: false,
        threshold: None,
        base_row: None,
        centre_col: None,
        roi: None,
        heap_point: None,
    };
    match measure_picture(path, &opts) {
        Ok(got) => Outcome::Measured {
            equal_area_deg: got.measurement.angle_deg,
            profile_deg: got.measurement.angle_profile_deg,
        },
        Err(e) => Outcome::Refused(e.to_string()),
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Verdict {
    Right,
    Wrong,
    Refused,
}

fn verdict(photo: &HeapPhoto, outcome: &Outcome) -> Verdict {
    match outcome {
        Outcome::Refused(_) => Verdict::Refused,
        Outcome::Measured {
            equal_area_deg,
            profile_deg,
        } => {
            let ea_ok = (equal_area_deg - photo.true_equal_area_deg()).abs() <= EQUAL_AREA_TOL_DEG;
            let profile_ok = profile_deg
                .is_some_and(|p| (p - photo.true_profile_deg()).abs() <= PROFILE_TOL_DEG);
            if ea_ok && profile_ok {
                Verdict::Right
            } else {
                Verdict::Wrong
            }
        }
    }
}

/// What was measured, or the refusal (the temporary folder left out), angles to `width`.
fn got(outcome: &Outcome, dir: &Path, width: usize) -> String {
    match outcome {
        Outcome::Measured {
            equal_area_deg,
            profile_deg,
        } => format!(
            "{equal_area_deg:width$.2} / {}",
            profile_deg.map_or("none".into(), |p| format!("{p:width$.2}"))
        ),
        Outcome::Refused(why) => why.replace(&format!("{}/", dir.display()), ""),
    }
}

/// One row of the printed table: name, truth, measurement or refusal, verdict.
fn row(case: &Case, outcome: &Outcome, v: Verdict, dir: &Path) -> String {
    let p = &case.photo;
    format!(
        "{:<44} {:6.2} / {:6.2}   {:<8} {}",
        case.name,
        p.true_equal_area_deg(),
        p.true_profile_deg(),
        format!("{v:?}").to_lowercase(),
        got(outcome, dir, 6),
    )
}

/// One row of docs/photos.md's table.
fn doc_row(case: &Case, outcome: &Outcome, v: Verdict, dir: &Path) -> String {
    let p = &case.photo;
    format!(
        "| `{}` | {:.2} / {:.2} | {} | {} |\n",
        case.file_name(),
        p.true_equal_area_deg(),
        p.true_profile_deg(),
        got(outcome, dir, 0),
        format!("{v:?}").to_lowercase(),
    )
}

#[test]
fn every_picture_of_the_corpus_is_measured_right_or_refused() {
    let cases = corpus();
    assert!(cases.len() >= 64, "{} cases", cases.len());
    let mut names: Vec<&str> = cases.iter().map(|c| c.name.as_str()).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), cases.len(), "the names are unique");

    let dir = temp_dir("photo_corpus");
    let out = std::env::var_os("REPOSE_CORPUS_OUT").map(std::path::PathBuf::from);
    if let Some(out) = &out {
        std::fs::create_dir_all(out).unwrap();
    }
    let results: Vec<(Outcome, Verdict)> = cases
        .par_iter()
        .map(|case| {
            let path = case.write(&dir);
            if let Some(out) = &out {
                std::fs::copy(&path, out.join(case.file_name())).unwrap();
            }
            let outcome = measure(&path, case.photo.base_diameter_m());
            let v = verdict(&case.photo, &outcome);
            (outcome, v)
        })
        .collect();

    let mut table = format!(
        "{:<44} {:>15}   {:<8} measured ea / profile\n",
        "case", "truth ea / prof", "outcome"
    );
    for (case, (outcome, v)) in cases.iter().zip(&results) {
        table += &row(case, outcome, *v, &dir);
        table.push('\n');
    }
    let count = |want: Verdict| results.iter().filter(|(_, v)| *v == want).count();
    let (right, wrong, refused) = (
        count(Verdict::Right),
        count(Verdict::Wrong),
        count(Verdict::Refused),
    );
    let summary = format!(
        "{} cases: {right} right, {wrong} wrong, {refused} refused",
        cases.len()
    );
    println!("{table}{summary}");
    if let Some(out) = &out {
        std::fs::write(out.join("outcomes.txt"), format!("{table}{summary}\n")).unwrap();
    }
    let mut doc = String::from(
        "| picture | true equal-area / profile, deg | measured equal-area / profile, deg | outcome |\n\
         |---|---:|---:|---|\n",
    );
    for (case, (outcome, v)) in cases.iter().zip(&results) {
        doc += &doc_row(case, outcome, *v, &dir);
    }
    doc += &format!(
        "\n**{}** pictures: **{right}** measured right, **{wrong}** measured wrong, \
         **{refused}** refused.\n",
        cases.len()
    );
    common::files::check_generated("docs/photos.md", "photo_corpus", &doc);
    let wrong_names: Vec<&str> = cases
        .iter()
        .zip(&results)
        .filter(|(_, (_, v))| *v == Verdict::Wrong)
        .map(|(c, _)| c.name.as_str())
        .collect();
    assert!(wrong == 0, "{summary}; measured wrong: {wrong_names:?}");
    let measured = (right + wrong) as f64 / cases.len() as f64;
    assert!(
        measured >= MIN_MEASURED,
        "{summary}: only {:.0}% measured",
        100.0 * measured
    );
}

/// The area of a cone of `angle_deg` on a foot of radius `foot` with a top rounded over
/// `|u| < cap * foot`, in closed form: the sharp cone's `foot^2 tan a` less what the arc
/// cuts off, `2 * int_0^c ((foot - u) tan a - z0 - sqrt(r^2 - u^2)) du`.
fn closed_form_area(angle_deg: f64, foot: f64, cap: f64) -> f64 {
    let a = angle_deg.to_radians();
    let c = cap * foot;
    let r = c / a.sin();
    let z0 = (foot - c) * a.tan() - r * a.cos();
    let arc = 0.5 * (c * (r * r - c * c).sqrt() + r * r * (c / r).asin());
    let cut = (foot * c - 0.5 * c * c) * a.tan() - z0 * c - arc;
    foot * foot * a.tan() - 2.0 * cut
}

#[test]
fn the_true_angles_are_those_of_the_outline() {
    for angle in [20.0, 32.5, 45.0, 55.0] {
        // A sharp cone covering its base: atan(tan a) = a.
        let sharp = HeapPhoto {
            cap: 0.0,
            ..light(angle)
        };
        assert!(
            (sharp.true_equal_area_deg() - angle).abs() < 1e-9,
            "{angle}: {}",
            sharp.true_equal_area_deg()
        );
        // A rounded top takes a little area off, as the closed form says.
        for cap in [0.05, 0.12, 0.18] {
            let round = HeapPhoto {
                cap,
                ..light(angle)
            };
            let want = closed_form_area(angle, 200.0, cap);
            assert!(
                (round.true_area_px2() / want - 1.0).abs() < 1e-9,
                "{angle} cap {cap}: {} against {want}",
                round.true_area_px2()
            );
            let ea = round.true_equal_area_deg();
            assert!(ea < angle && ea > angle - 1.5, "{angle} cap {cap}: {ea}");
            assert_eq!(round.true_profile_deg(), angle);
        }
        // On a plate 400 px wide under a 320 px foot: tan = 0.64 tan a (sharp).
        let plate = HeapPhoto {
            cap: 0.0,
            plate: Some(Plate::under(320.0)),
            ..light(angle)
        };
        let want = (0.64 * angle.to_radians().tan()).atan().to_degrees();
        assert!(
            (plate.true_equal_area_deg() - want).abs() < 1e-9,
            "{angle} on a plate: {} against {want}",
            plate.true_equal_area_deg()
        );
        // A tilt changes the picture, not the truth.
        let tilted = HeapPhoto {
            tilt_deg: 7.0,
            ..sharp.clone()
        };
        assert_eq!(tilted.true_equal_area_deg(), sharp.true_equal_area_deg());
    }
}

#[test]
fn a_plain_sharp_cone_measures_within_a_fifth_of_a_degree() {
    // No noise, texture, shading or blur, a sharp apex: the anti-aliased edges put the
    // binarised outline where the analytic one is.
    let dir = temp_dir("photo_corpus_plain");
    for angle in [20.0, 26.57, 35.0, 45.0, 55.0] {
        let photo = HeapPhoto {
            cap: 0.0,
            shading: 0.0,
            wall_texture: 0.0,
            noise: 0.0,
            ..light(angle)
        };
        let case = Case {
            name: format!("sharp-{angle}"),
            photo,
            jpeg_quality: None,
        };
        let path = case.write(&dir);
        let Outcome::Measured {
            equal_area_deg,
            profile_deg,
        } = measure(&path, case.photo.base_diameter_m())
        else {
            panic!("{angle} deg refused")
        };
        assert!(
            (equal_area_deg - angle).abs() < 0.2,
            "{angle}: equal-area {equal_area_deg}"
        );
        let profile = profile_deg.expect("a profile");
        assert!((profile - angle).abs() < 0.2, "{angle}: profile {profile}");
    }
}

#[test]
fn a_tilted_view_shows_the_base_ellipse_below_the_base_line() {
    // 10 deg from above: the foot's front is R sin 10 = 34.7 px below the base line, the
    // top z_top cos 10 above it; at zero tilt the heap stops at the base line.
    let flat = HeapPhoto {
        cap: 0.0,
        noise: 0.0,
        wall_texture: 0.0,
        shading: 0.0,
        ..light(40.0)
    };
    let rows = |p: &HeapPhoto| {
        let img = p.render();
        let lit: Vec<u32> = (0..img.height())
            .filter(|&y| img.get_pixel(360, y)[0] > 128)
            .collect();
        (lit[0], *lit.last().unwrap())
    };
    let (top, bottom) = rows(&flat);
    let height = 200.0 * 40f64.to_radians().tan();
    assert_eq!(bottom, 399);
    assert!((400.0 - top as f64 - height).abs() <= 1.0, "top row {top}");
    let tilted = HeapPhoto {
        tilt_deg: 10.0,
        ..flat
    };
    let (top, bottom) = rows(&tilted);
    let t = 10f64.to_radians();
    assert!(
        (bottom as f64 + 0.5 - 400.0 - 200.0 * t.sin()).abs() <= 1.0,
        "{bottom}"
    );
    // The apex is highest: max over z of z cos t + sin t rho(z) is at the top for a flank
    // steeper than the tilt.
    assert!(
        (400.0 - top as f64 - height * t.cos()).abs() <= 1.5,
        "top row {top}"
    );
}

/// The options of a picture at 0.1 mm a pixel on a base `base_m` wide.
fn scaled(base_m: f64) -> PngOptions {
    PngOptions {
        pixel_m: Some(PIXEL_M),
        base_diameter_m: base_m,
        ..PngOptions::default()
    }
}

/// A heap on a table of its own tone (a level camera): its foot is not seen in the table, the
/// table's edge is its base line, and with `--pixel-mm` it is measured right (the foot used
/// to sink a few rows into the table, ragged, and read 3 deg high; without the scale its
/// foot's blurred corners narrow the base and it reads 0.65 deg high, issue 24's note); a
/// heap reaching the bottom edge is measured once `--base-row` says where its base is.
#[test]
fn a_heap_on_a_table_of_its_tone_stands_on_the_tables_edge() {
    let d = temp_dir("table-tone");
    let p = HeapPhoto {
        angle_deg: 24.0,
        base_radius_px: 170.0,
        heap_level: 150.0,
        wall_level: 182.0,
        table: Some(152.0),
        shading: 6.0,
        wall_texture: 4.0,
        noise: 4.0,
        seed: 110,
        ..HeapPhoto::default()
    };
    let path = d.join("tone.png");
    heap_photo::save_png(&p.render(), &path);
    let m = measure_picture(&path, &scaled(p.base_diameter_m())).map_err(|e| e.to_string());
    let m = m.unwrap_or_else(|e| panic!("refused: {e}"));
    assert_eq!(m.silhouette.base_row, p.base_y.round() as usize);
    let (ea, pr) = (m.measurement.angle_deg, m.measurement.angle_profile_deg);
    assert!(
        (ea - p.true_equal_area_deg()).abs() <= 0.5,
        "equal-area {ea} for {}",
        p.true_equal_area_deg()
    );
    assert!(pr.is_some_and(|a| (a - p.true_profile_deg()).abs() <= 1.5));

    let low = HeapPhoto {
        base_y: 479.0,
        ..HeapPhoto::default()
    };
    let path = d.join("low.png");
    heap_photo::save_png(&low.render(), &path);
    let refused = measure_picture(&path, &scaled(low.base_diameter_m())).err();
    assert!(refused.is_some_and(|e| e.to_string().contains("bottom edge")));
    let given = PngOptions {
        base_row: Some(479),
        ..scaled(low.base_diameter_m())
    };
    let m = measure_picture(&path, &given).map_err(|e| e.to_string());
    let ea = m.map(|m| m.measurement.angle_deg);
    assert!(
        ea.as_ref()
            .is_ok_and(|a| (a - low.true_equal_area_deg()).abs() <= 0.5),
        "{ea:?} for {}",
        low.true_equal_area_deg()
    );
}
