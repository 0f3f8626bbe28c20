//! The picture measurement refuses what it must, with the reason, and never hangs or
//! overwrites: cones cut by the frame, two bodies, specks and holes (two-valued and
//! photograph versions), the run's own silhouettes measured bit for bit as before, the
//! overlay never written onto the input, every numeric option bounded, the hints (`--roi`,
//! `--heap-point`) picking one of two heaps, `calibrate --photo` refusing before any run, and
//! the JSON verdict on stdout.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use image::{GrayImage, Luma};
use repose::measure::{
    inspect_picture, measure_picture, measure_png, measure_silhouette, rasterise, write_png,
    BinaryImage, MeasureError, PngOptions,
};
use serde_json::Value;

mod common;
use common::files::{repose, show, temp_dir, text};
use common::heap_photo::{self, save_png, HeapPhoto, PIXEL_M};

/// Two-valued pictures: 400 x 300 pixels of 0.1 mm.
const W: usize = 400;
const H: usize = 300;
const P: f64 = 1e-4;

/// A cone of `angle_deg` standing on the bottom edge of row `base_row - 1`, its base
/// `2 half` pixels wide centred at column boundary `cx` (pixel centres inside are covered).
fn cone(img: &mut BinaryImage, cx: f64, base_row: usize, half: f64, angle_deg: f64) {
    let tan = angle_deg.to_radians().tan();
    for r in 0..base_row.min(img.height) {
        let up = base_row as f64 - (r as f64 + 0.5);
        for c in 0..img.width {
            let u = (c as f64 + 0.5 - cx).abs();
            if u <= half && up <= (half - u) * tan {
                img.set(c, r, true);
            }
        }
    }
}

fn square(img: &mut BinaryImage, x0: usize, y0: usize, side: usize) {
    for r in y0..y0 + side {
        for c in x0..x0 + side {
            img.set(c, r, true);
        }
    }
}

fn save_mask(img: &BinaryImage, dir: &Path, name: &str) -> PathBuf {
    let path = dir.join(name);
    write_png(img, &path).unwrap();
    path
}

/// A photograph-like picture: the heap photo's dark noisy wall, with bright `squares`
/// (x0, y0, side) and no heap.
fn noisy_wall_with_squares(squares: &[(u32, u32, u32)]) -> GrayImage {
    let (w, h) = (heap_photo::WIDTH, heap_photo::HEIGHT);
    GrayImage::from_fn(w, h, |x, y| {
        let inside = squares
            .iter()
            .any(|&(x0, y0, s)| (x0..x0 + s).contains(&x) && (y0..y0 + s).contains(&y));
        let level = if inside { 185.0 } else { 70.0 };
        Luma([(level + 12.0 * heap_photo::noise(x, y, 7)).round() as u8])
    })
}

/// Two heap photos side by side: the left half of `a`'s picture and the right half of `b`'s.
fn side_by_side(a: &HeapPhoto, b: &HeapPhoto) -> GrayImage {
    let (ia, ib) = (a.render(), b.render());
    let mid = heap_photo::WIDTH / 2;
    GrayImage::from_fn(heap_photo::WIDTH, heap_photo::HEIGHT, |x, y| {
        if x < mid {
            *ia.get_pixel(x, y)
        } else {
            *ib.get_pixel(x, y)
        }
    })
}

fn opts(base_m: f64) -> PngOptions {
    PngOptions {
        base_diameter_m: base_m,
        ..PngOptions::default()
    }
}

/// The reason `path` is refused as no heap (a panic if it is measured or fails otherwise).
fn refusal(path: &Path, o: &PngOptions) -> String {
    match measure_picture(path, o) {
        Err(MeasureError::NotAHeap { why, .. }) => {
            // inspect_picture says the same in its verdict (a refusal, not an error).
            if let Ok(i) = inspect_picture(path, o) {
                assert_eq!(i.verdict.status, "refused", "{}", path.display());
                assert_eq!(i.verdict.reason.as_deref(), Some(why.as_str()));
            }
            why
        }
        Err(e) => panic!("{}: not a NotAHeap refusal: {e}", path.display()),
        Ok(m) => panic!(
            "{}: measured {:.2} deg (profile {:?}) instead of refused",
            path.display(),
            m.measurement.angle_deg,
            m.measurement.angle_profile_deg
        ),
    }
}

fn assert_refused(path: &Path, o: &PngOptions, want: &[&str]) {
    let why = refusal(path, o);
    assert!(
        want.iter().any(|w| why.contains(w)),
        "{}: refused, but the reason names none of {want:?}: {why}",
        path.display()
    );
    // The binary: exit 1, the reason on stderr.
    let base_mm = format!("{}", o.base_diameter_m * 1e3);
    let out = path.with_extension("overlay.png");
    let b = repose(&[
        "measure",
        path.to_str().unwrap(),
        "--base-mm",
        &base_mm,
        "--overlay",
        out.to_str().unwrap(),
    ]);
    let err = text(&b.stderr);
    assert_eq!(b.status.code(), Some(1), "{}", show(&b));
    assert!(
        err.contains("Error") && !err.contains("panicked"),
        "{}",
        show(&b)
    );
    assert!(want.iter().any(|w| err.contains(w)), "{}", show(&b));
}

// ---------------------------------------------------------------------------------------
// Refusals, two-valued and photograph.

#[test]
fn two_valued_pictures_that_are_no_whole_heap_are_refused_with_the_reason() {
    let d = temp_dir("refuse-mask");
    let base = 20e-3;
    let cases: Vec<(&str, BinaryImage, &[&str])> = vec![
        (
            "top",
            {
                let mut m = BinaryImage::new(W, H);
                cone(&mut m, 200.0, 40, 100.0, 35.0);
                m
            },
            &["top edge"],
        ),
        (
            "left",
            {
                let mut m = BinaryImage::new(W, H);
                cone(&mut m, 60.0, 250, 100.0, 35.0);
                m
            },
            &["left edge"],
        ),
        // A 35 deg cone cut by the right edge once measured 45.88 deg with exit 0.
        (
            "right",
            {
                let mut m = BinaryImage::new(W, H);
                cone(&mut m, 340.0, 250, 100.0, 35.0);
                m
            },
            &["right edge"],
        ),
        // Two equal cones once gave 16.09 deg and a profile of -10.51 deg.
        (
            "two",
            {
                let mut m = BinaryImage::new(W, H);
                cone(&mut m, 100.0, 250, 90.0, 35.0);
                cone(&mut m, 300.0, 250, 90.0, 35.0);
                m
            },
            &["two large bodies"],
        ),
        // A 6 x 6 square in a corner of a black frame once measured 75.96 deg.
        (
            "corner",
            {
                let mut m = BinaryImage::new(W, H);
                square(&mut m, 0, 0, 6);
                m
            },
            &["speck", "top edge", "left edge"],
        ),
        (
            "near-corner",
            {
                let mut m = BinaryImage::new(W, H);
                square(&mut m, 2, 2, 6);
                m
            },
            &["speck"],
        ),
        (
            "speck",
            {
                let mut m = BinaryImage::new(W, H);
                square(&mut m, 197, 147, 6);
                m
            },
            &["speck"],
        ),
        // A hole of 4.5% of the cone: no heap's silhouette has one.
        (
            "hole",
            {
                let mut m = BinaryImage::new(W, H);
                cone(&mut m, 200.0, 250, 100.0, 35.0);
                for r in 0..H {
                    for c in 0..W {
                        if (c as f64 + 0.5 - 200.0).hypot(r as f64 + 0.5 - 225.0) < 10.0 {
                            m.set(c, r, false);
                        }
                    }
                }
                m
            },
            &["hole"],
        ),
    ];
    for (name, m, want) in &cases {
        let path = save_mask(m, &d, &format!("{name}.png"));
        assert_refused(&path, &opts(base), want);
        // And with the pixel given.
        let o = PngOptions {
            pixel_m: Some(P),
            ..opts(base)
        };
        let why = refusal(&path, &o);
        assert!(want.iter().any(|w| why.contains(w)), "{name}: {why}");
    }
    // The whole cone is measured right (the control).
    let mut m = BinaryImage::new(W, H);
    cone(&mut m, 200.0, 250, 100.0, 35.0);
    let path = save_mask(&m, &d, "whole.png");
    let got = measure_png(&path, &opts(base)).unwrap();
    assert!((got.angle_deg - 35.0).abs() < 0.5, "{}", got.angle_deg);
}

#[test]
fn photographs_that_are_no_whole_heap_are_refused_with_the_reason() {
    let d = temp_dir("refuse-photo");
    let base = 2.0 * 200.0 * PIXEL_M;
    let photo = |p: HeapPhoto| p.render();
    let small = |centre_x| HeapPhoto {
        base_radius_px: 150.0,
        centre_x,
        ..HeapPhoto::default()
    };
    let cases: Vec<(&str, GrayImage, &[&str])> = vec![
        (
            "top",
            photo(HeapPhoto {
                base_y: 100.0,
                ..HeapPhoto::default()
            }),
            &["top edge"],
        ),
        (
            "left",
            photo(HeapPhoto {
                centre_x: 120.0,
                ..HeapPhoto::default()
            }),
            &["left edge"],
        ),
        (
            "right",
            photo(HeapPhoto {
                centre_x: 600.0,
                ..HeapPhoto::default()
            }),
            &["right edge"],
        ),
        (
            "two",
            side_by_side(&small(180.0), &small(540.0)),
            &["two large bodies"],
        ),
        (
            "corner",
            noisy_wall_with_squares(&[(2, 2, 6)]),
            &["speck", "edge"],
        ),
        (
            "speck",
            noisy_wall_with_squares(&[(357, 237, 6)]),
            &["speck"],
        ),
    ];
    for (name, img, want) in &cases {
        let path = d.join(format!("{name}.png"));
        save_png(img, &path);
        assert_refused(&path, &opts(base), want);
    }
}

/// A photograph's dark blob inside a light heap (glare, a shadowed pocket) is filled: the
/// heap is measured right.
#[test]
fn a_photographed_heap_with_a_dark_blob_inside_is_measured_right() {
    let d = temp_dir("photo-hole");
    let p = HeapPhoto::default();
    let mut img = p.render();
    for y in 0..heap_photo::HEIGHT {
        for x in 0..heap_photo::WIDTH {
            if (x as f64 + 0.5 - 360.0).hypot(y as f64 + 0.5 - 340.0) < 15.0 {
                img.put_pixel(x, y, Luma([70]));
            }
        }
    }
    let path = d.join("blob.png");
    save_png(&img, &path);
    let m = measure_picture(&path, &opts(p.base_diameter_m())).unwrap();
    let truth = p.true_equal_area_deg();
    assert!(
        (m.measurement.angle_deg - truth).abs() < 0.5,
        "{} against {truth}",
        m.measurement.angle_deg
    );
}

/// The run's own silhouettes: what `measure_png` gives of one written as a PNG is what
/// `measure_silhouette` gives of it, bit for bit.
#[test]
fn a_runs_own_silhouette_is_measured_bit_for_bit_as_before() {
    let d = temp_dir("own-silhouette");
    let (dm, p, r) = (40e-3, 0.05e-3, 2e-3);
    let mut spheres = Vec::new();
    for layer in 0..5 {
        let n = 10 - layer;
        for i in 0..n {
            let x = (i as f64 - (n as f64 - 1.0) / 2.0) * 2.0 * r + 0.3 * r * layer as f64;
            let z = r + layer as f64 * 2.0 * r * 3f64.sqrt() / 2.0;
            spheres.push([x, 0.0, z, r]);
        }
    }
    spheres.push([0.0, 0.0, 5.0 * 2.0 * r * 3f64.sqrt() / 2.0 + r, r]);
    let sil = rasterise(&spheres, [0.0; 3], dm, 0.0, p);
    let direct = measure_silhouette(&sil, dm, 0.0).unwrap();
    let path = d.join("own.png");
    write_png(&sil.image, &path).unwrap();
    // As the run's own measurement would give it: its pixel, base row and centre.
    let full = PngOptions {
        pixel_m: Some(p),
        base_row: Some(sil.base_row),
        centre_col: Some(sil.centre_col),
        ..opts(dm)
    };
    let m = measure_png(&path, &full).unwrap();
    assert_eq!(m.angle_deg.to_bits(), direct.angle_deg.to_bits());
    assert_eq!(
        m.angle_profile_deg.map(f64::to_bits),
        direct.profile_angle_deg.map(f64::to_bits)
    );
    let a = &m.azimuths[0];
    assert_eq!(a.profile_left_deg, direct.profile_left_deg);
    assert_eq!(a.profile_right_deg, direct.profile_right_deg);
    assert_eq!(a.area_m2.to_bits(), direct.area_m2.to_bits());
    // With only the pixel given, the base row and centre are found: the same.
    let found = PngOptions {
        pixel_m: Some(p),
        ..opts(dm)
    };
    let m = measure_png(&path, &found).unwrap();
    assert_eq!(m.angle_deg.to_bits(), direct.angle_deg.to_bits());
    assert_eq!(
        m.angle_profile_deg.map(f64::to_bits),
        direct.profile_angle_deg.map(f64::to_bits)
    );
}

// ---------------------------------------------------------------------------------------
// The overlay never overwrites the input.

#[test]
fn the_overlay_never_overwrites_the_input() {
    let d = temp_dir("overlay-input");
    let mut m = BinaryImage::new(W, H);
    cone(&mut m, 200.0, 250, 100.0, 35.0);
    let path = save_mask(&m, &d, "x.png");
    let before = std::fs::read(&path).unwrap();
    let dir = d.to_str().unwrap();
    let link = d.join("link.png");
    #[cfg(unix)]
    std::os::unix::fs::symlink(&path, &link).unwrap();
    let spellings = [
        format!("{dir}/x.png"),
        format!("{dir}/./x.png"),
        format!(
            "{dir}/../{}/x.png",
            d.file_name().unwrap().to_str().unwrap()
        ),
        link.to_str().unwrap().to_string(),
    ];
    for s in &spellings {
        if !Path::new(s).exists() {
            continue;
        }
        let o = repose(&[
            "measure",
            path.to_str().unwrap(),
            "--base-mm",
            "20",
            "--overlay",
            s,
        ]);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "--overlay {s}: {}", show(&o));
        assert!(
            err.contains("Error") && err.contains("--overlay") && err.contains("input"),
            "--overlay {s}: {}",
            show(&o)
        );
        assert_eq!(std::fs::read(&path).unwrap(), before, "--overlay {s}");
    }
    // Named through the other spelling (the input given as the link).
    let o = repose(&[
        "measure",
        link.to_str().unwrap(),
        "--base-mm",
        "20",
        "--overlay",
        path.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", show(&o));
    assert_eq!(std::fs::read(&path).unwrap(), before);
    // The default overlay lies beside the input as x.measured.png.
    let o = repose(&["measure", path.to_str().unwrap(), "--base-mm", "20"]);
    assert!(o.status.success(), "{}", show(&o));
    let over = d.join("x.measured.png");
    let img = image::open(&over).unwrap();
    assert_eq!((img.width() as usize, img.height() as usize), (W, H));
    assert_eq!(std::fs::read(&path).unwrap(), before);
}

// ---------------------------------------------------------------------------------------
// Every numeric option bounded: no hang, exit 1 (2 for a parse error) naming the flag.

/// `repose ARGS`, killed (and the test failed) past 30 s.
fn repose_guarded(args: &[&str], d: &Path) -> Output {
    let (out, err) = (d.join("guard.out"), d.join("guard.err"));
    let mut child = Command::new(env!("CARGO_BIN_EXE_repose"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&out).unwrap())
        .stderr(std::fs::File::create(&err).unwrap())
        .spawn()
        .expect("cannot start the repose binary");
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > Duration::from_secs(30) {
            child.kill().unwrap();
            child.wait().unwrap();
            panic!("hang: repose {} ran over 30 s", args.join(" "));
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Output {
        status,
        stdout: std::fs::read(&out).unwrap(),
        stderr: std::fs::read(&err).unwrap(),
    }
}

#[test]
fn every_numeric_option_is_bounded_and_none_hangs() {
    let d = temp_dir("bounds");
    let mut m = BinaryImage::new(W, H);
    cone(&mut m, 200.0, 250, 100.0, 35.0);
    let path = save_mask(&m, &d, "cone.png");
    let img = path.to_str().unwrap();
    let over = d.join("o.png");
    let over = over.to_str().unwrap();
    // (extra arguments, the exit code, fragments the message must hold, one that it must not)
    let cases: &[(&[&str], i32, &[&str], Option<&str>)] = &[
        (&["--base-mm", "1e308"], 1, &["--base-mm"], None),
        (&["--base-mm", "1e158"], 1, &["--base-mm"], None),
        (&["--base-mm", "nan"], 1, &["--base-mm"], None),
        (
            &["--base-mm", "20", "--pixel-mm", "1e200"],
            1,
            &["--pixel-mm"],
            None,
        ),
        (
            &["--base-mm", "20", "--pixel-mm", "0"],
            1,
            &["--pixel-mm"],
            None,
        ),
        (
            &["--base-mm", "20", "--pixel-mm=-1"],
            1,
            &["--pixel-mm"],
            None,
        ),
        (
            &["--base-mm", "20", "--pixel-mm", "-1"],
            2,
            &["--pixel-mm"],
            None,
        ),
        (
            &["--base-mm", "20", "--centre-col", "5000"],
            1,
            &["--centre-col", "outside"],
            Some("wider"),
        ),
        (
            &[
                "--base-mm",
                "20",
                "--pixel-mm",
                "0.1",
                "--centre-col",
                "5000",
            ],
            1,
            &["--centre-col", "outside"],
            Some("wider"),
        ),
        (
            &["--base-mm", "20", "--centre-col=-3"],
            1,
            &["--centre-col", "outside"],
            Some("wider"),
        ),
        (
            &["--base-mm", "20", "--centre-col", "-3"],
            2,
            &["--centre-col"],
            None,
        ),
        (
            &["--base-mm", "20", "--centre-col", "nan"],
            1,
            &["--centre-col"],
            None,
        ),
        (
            &["--base-mm", "20", "--base-row", "0"],
            1,
            &["--base-row"],
            None,
        ),
        (
            &["--base-mm", "20", "--base-row", "100000"],
            1,
            &["--base-row"],
            None,
        ),
        (
            &["--base-mm", "20", "--base-row", "18446744073709551615"],
            1,
            &["--base-row"],
            None,
        ),
        (
            &["--base-mm", "20", "--roi", "10,10,5,5"],
            1,
            &["--roi"],
            None,
        ),
        (
            &["--base-mm", "20", "--roi", "0,0,99999,10"],
            1,
            &["--roi"],
            None,
        ),
        (
            &["--base-mm", "20", "--roi", "0,0,18446744073709551615,10"],
            1,
            &["--roi"],
            None,
        ),
        (&["--base-mm", "20", "--roi", "1,2,3"], 2, &["--roi"], None),
        (
            &["--base-mm", "20", "--heap-point", "99999,1"],
            1,
            &["--heap-point"],
            None,
        ),
        (
            &["--base-mm", "20", "--heap-point", "18446744073709551615,1"],
            1,
            &["--heap-point"],
            None,
        ),
        (
            &["--base-mm", "20", "--heap-point", "5,5"],
            1,
            &["--heap-point"],
            None,
        ),
        (
            &["--base-mm", "20", "--threshold", "300"],
            2,
            &["--threshold"],
            None,
        ),
    ];
    let mut failures = Vec::new();
    for (extra, code, want, never) in cases {
        let mut args = vec!["measure", img, "--overlay", over];
        args.extend_from_slice(extra);
        let o = repose_guarded(&args, &d);
        let err = text(&o.stderr);
        let named = want.iter().all(|w| err.contains(w));
        let clean = never.is_none_or(|n| !err.contains(n));
        let said = if *code == 1 {
            err.contains("Error")
        } else {
            err.contains("error")
        };
        if o.status.code() != Some(*code) || !named || !clean || !said || err.contains("panicked") {
            failures.push(format!(
                "repose measure ... {}: wanted exit {code} naming {want:?}{}\n  {}",
                extra.join(" "),
                never.map_or(String::new(), |n| format!(" and not `{n}`")),
                show(&o).replace('\n', "\n  ")
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

// ---------------------------------------------------------------------------------------
// The hints pick one of two heaps.

fn json(o: &Output) -> Value {
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", show(o)))
}

#[test]
fn roi_and_heap_point_pick_one_of_two_heaps() {
    let d = temp_dir("hints");
    let heap = |centre_x| HeapPhoto {
        base_radius_px: 100.0,
        centre_x,
        ..HeapPhoto::default()
    };
    let (a, b) = (heap(180.0), heap(540.0));
    let truth = a.true_equal_area_deg();
    assert_eq!(truth, b.true_equal_area_deg());
    let path = d.join("two.png");
    save_png(&side_by_side(&a, &b), &path);
    let img = path.to_str().unwrap();
    let base_mm = format!("{}", a.base_diameter_m() * 1e3);
    let run = |extra: &[&str]| {
        let over = d.join("o.png");
        let mut args = vec![
            "measure",
            img,
            "--base-mm",
            &base_mm,
            "--overlay",
            over.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        repose_guarded(&args, &d)
    };
    let o = run(&[]);
    assert_eq!(o.status.code(), Some(1), "{}", show(&o));
    assert!(text(&o.stderr).contains("two large bodies"), "{}", show(&o));
    assert_eq!(json(&o)["status"], "refused");
    let good: &[&[&str]] = &[
        &["--roi", "0,0,360,480"],
        &["--roi", "360,0,720,480"],
        &["--roi", "400,200,700,420"],
        &["--heap-point", "180,380"],
        &["--heap-point", "540,350"],
        &["--roi", "360,0,720,480", "--heap-point", "540,380"],
        // --centre-col and --base-row are the full picture's, whatever the --roi.
        &["--roi", "360,0,720,480", "--centre-col", "540"],
        &["--roi", "360,0,720,480", "--base-row", "400"],
        &["--heap-point", "540,380", "--pixel-mm", "0.1"],
    ];
    let mut failures = Vec::new();
    for extra in good {
        let o = run(extra);
        let v = serde_json::from_slice::<Value>(&o.stdout).unwrap_or(Value::Null);
        let got = v["angle_deg"].as_f64().unwrap_or(f64::NAN);
        if !o.status.success() || (got - truth).abs() >= 0.5 {
            failures.push(format!(
                "{}: {got} against {truth}\n  {}",
                extra.join(" "),
                show(&o).replace('\n', "\n  ")
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // A point outside the --roi, or on the wall, is refused by name.
    for (extra, want) in [
        (
            &["--roi", "0,0,360,480", "--heap-point", "540,380"][..],
            "--heap-point",
        ),
        (&["--heap-point", "360,50"][..], "--heap-point"),
    ] {
        let o = run(extra);
        assert_eq!(o.status.code(), Some(1), "{}", show(&o));
        assert!(text(&o.stderr).contains(want), "{}", show(&o));
    }
}

// ---------------------------------------------------------------------------------------
// calibrate --photo refuses before any run.

#[test]
fn calibrate_refuses_a_photo_cut_by_the_left_edge_before_any_run() {
    let d = temp_dir("calibrate-cut");
    let p = HeapPhoto {
        centre_x: 120.0,
        ..HeapPhoto::default()
    };
    let photo = d.join("cut.png");
    save_png(&p.render(), &photo);
    let mut mask = BinaryImage::new(W, H);
    cone(&mut mask, 60.0, 250, 100.0, 35.0);
    let drawn = save_mask(&mask, &d, "cut-mask.png");
    for (k, pic) in [photo, drawn].iter().enumerate() {
        let out = d.join(format!("cal-{k}"));
        let start = Instant::now();
        let o = repose_guarded(
            &[
                "calibrate",
                "tests/data/tiny-heap.toml",
                "--out",
                out.to_str().unwrap(),
                "--quiet",
                "--photo",
                pic.to_str().unwrap(),
                "--base-mm",
                "40",
                "--vary",
                "materials.particle.sliding_friction",
                "--range",
                "0.05..0.5",
            ],
            &d,
        );
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{}", show(&o));
        assert!(
            err.contains("Error") && err.contains("left edge"),
            "{}",
            show(&o)
        );
        // No run: nothing under the output folder, and well under a run's time.
        let ran = out.exists() && std::fs::read_dir(&out).unwrap().next().is_some();
        assert!(!ran, "calibrate ran into {}: {}", out.display(), show(&o));
        assert!(start.elapsed() < Duration::from_secs(20));
    }
}

// ---------------------------------------------------------------------------------------
// The JSON verdict on stdout.

fn assert_checks(v: &Value) {
    let checks = v["checks"].as_array().expect("checks: an array");
    for c in checks {
        assert!(c["name"].is_string(), "{c}");
        assert!(c["value"].is_number() || c["value"].is_null(), "{c}");
        let verdict = c["verdict"].as_str().unwrap();
        assert!(["pass", "warn", "refuse"].contains(&verdict), "{c}");
    }
}

#[test]
fn the_json_says_the_status_confidence_and_checks_and_a_refusal_still_prints_it() {
    let d = temp_dir("json");
    // Measured: a photograph and a two-valued cone.
    let p = HeapPhoto::default();
    let photo = d.join("heap.png");
    save_png(&p.render(), &photo);
    let mut m = BinaryImage::new(W, H);
    cone(&mut m, 200.0, 250, 100.0, 35.0);
    let mask = save_mask(&m, &d, "cone.png");
    for (pic, base) in [(&photo, "40"), (&mask, "20")] {
        let o = repose(&["measure", pic.to_str().unwrap(), "--base-mm", base]);
        assert!(o.status.success(), "{}", show(&o));
        let v = json(&o);
        let status = v["status"].as_str().unwrap();
        assert!(
            ["measured", "measured with warnings"].contains(&status),
            "{v}"
        );
        let conf = v["confidence"].as_str().unwrap();
        assert_eq!(conf, if status == "measured" { "high" } else { "low" });
        assert!(v["reason"].is_null(), "{v}");
        assert!(!v["checks"].as_array().unwrap().is_empty(), "{v}");
        assert_checks(&v);
        assert!(v["angle_deg"].is_number(), "{v}");
    }
    // Refused: a cone cut by the right edge (photograph and two-valued).
    let cut = d.join("cut.png");
    save_png(
        &HeapPhoto {
            centre_x: 600.0,
            ..HeapPhoto::default()
        }
        .render(),
        &cut,
    );
    let mut m = BinaryImage::new(W, H);
    cone(&mut m, 340.0, 250, 100.0, 35.0);
    let cut_mask = save_mask(&m, &d, "cut-mask.png");
    for pic in [&cut, &cut_mask] {
        let over = pic.with_extension("measured.png");
        let o = repose(&["measure", pic.to_str().unwrap(), "--base-mm", "40"]);
        assert_eq!(o.status.code(), Some(1), "{}", show(&o));
        let v = json(&o);
        assert_eq!(v["status"], "refused", "{v}");
        assert_eq!(v["confidence"], "none", "{v}");
        assert!(v["reason"].as_str().unwrap().contains("right edge"), "{v}");
        assert!(v["angle_deg"].is_null(), "a refusal gives no angle: {v}");
        assert_checks(&v);
        assert!(text(&o.stderr).contains("right edge"), "{}", show(&o));
        assert!(over.exists(), "no overlay {}", over.display());
        image::open(&over).unwrap();
    }
}
