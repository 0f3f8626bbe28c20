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

/// `path` refused (through the library and the binary) with a reason naming one of `want`;
/// else what happened.
fn refused_as(path: &Path, o: &PngOptions, want: &[&str]) -> Result<(), String> {
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    let why = match measure_picture(path, o) {
        Err(MeasureError::NotAHeap { why, .. }) => why,
        Err(e) => return Err(format!("{name}: not a NotAHeap refusal: {e}")),
        Ok(m) => {
            return Err(format!(
                "{name}: measured {:.2} deg (profile {:.2?}, {}) instead of refused",
                m.measurement.angle_deg, m.measurement.angle_profile_deg, m.verdict.status
            ))
        }
    };
    if !want.iter().any(|w| why.contains(w)) {
        return Err(format!("{name}: refused, but not naming {want:?}: {why}"));
    }
    // inspect_picture says the same in its verdict (a refusal, not an error).
    let i = inspect_picture(path, o).map_err(|e| format!("{name}: inspect: {e}"))?;
    if i.verdict.status != "refused" || i.verdict.reason.as_deref() != Some(why.as_str()) {
        return Err(format!(
            "{name}: inspect_picture's verdict differs: {:?}",
            i.verdict
        ));
    }
    // The binary: exit 1, the reason on stderr.
    let base_mm = format!("{}", o.base_diameter_m * 1e3);
    let out = path.with_extension("overlay.png");
    let mut args = vec![
        "measure".to_string(),
        path.to_str().unwrap().to_string(),
        "--base-mm".into(),
        base_mm,
        "--overlay".into(),
        out.to_str().unwrap().into(),
    ];
    if let Some(p) = o.pixel_m {
        args.extend(["--pixel-mm".into(), format!("{}", p * 1e3)]);
    }
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let b = repose(&args);
    let err = text(&b.stderr);
    let ok = b.status.code() == Some(1)
        && err.contains("Error")
        && !err.contains("panicked")
        && want.iter().any(|w| err.contains(w));
    if !ok {
        return Err(format!("{name}: the binary: {}", show(&b)));
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Refusals, two-valued and photograph.

#[test]
fn two_valued_pictures_that_are_no_whole_heap_are_refused_with_the_reason() {
    let d = temp_dir("refuse-mask");
    let base = 20e-3;
    // 35 deg cones (centre column, base row, half-width) and 6 x 6 squares (x0, y0).
    let cones = |list: &[(f64, usize, f64)]| {
        let mut m = BinaryImage::new(W, H);
        for &(cx, base_row, half) in list {
            cone(&mut m, cx, base_row, half, 35.0);
        }
        m
    };
    let squares = |x0, y0| {
        let mut m = BinaryImage::new(W, H);
        square(&mut m, x0, y0, 6);
        m
    };
    // A hole of 4.5% of the cone: no heap's silhouette has one.
    let mut holed = cones(&[(200.0, 250, 100.0)]);
    for r in 0..H {
        for c in 0..W {
            if (c as f64 + 0.5 - 200.0).hypot(r as f64 + 0.5 - 225.0) < 10.0 {
                holed.set(c, r, false);
            }
        }
    }
    let cases: Vec<(&str, BinaryImage, &[&str])> = vec![
        ("top", cones(&[(200.0, 40, 100.0)]), &["top edge"]),
        ("left", cones(&[(60.0, 250, 100.0)]), &["left edge"]),
        // A 35 deg cone cut by the right edge once measured 45.88 deg with exit 0.
        ("right", cones(&[(340.0, 250, 100.0)]), &["right edge"]),
        // Two equal cones once gave 16.09 deg and a profile of -10.51 deg.
        (
            "two",
            cones(&[(100.0, 250, 90.0), (300.0, 250, 90.0)]),
            &["two large bodies"],
        ),
        // A 6 x 6 square in a corner of a black frame once measured 75.96 deg.
        ("corner", squares(0, 0), &["speck", "top edge", "left edge"]),
        ("near-corner", squares(2, 2), &["speck"]),
        ("speck", squares(197, 147), &["speck"]),
        ("hole", holed, &["hole"]),
    ];
    let mut failures = Vec::new();
    for (name, m, want) in &cases {
        let path = save_mask(m, &d, &format!("{name}.png"));
        // Without and with the pixel given.
        for o in [
            opts(base),
            PngOptions {
                pixel_m: Some(P),
                ..opts(base)
            },
        ] {
            failures.extend(refused_as(&path, &o, want).err());
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // The whole cone is measured (the control; 100 px a flank, so within 1 deg).
    let mut m = BinaryImage::new(W, H);
    cone(&mut m, 200.0, 250, 100.0, 35.0);
    let path = save_mask(&m, &d, "whole.png");
    let got = measure_png(&path, &opts(base)).unwrap();
    assert!((got.angle_deg - 35.0).abs() < 1.0, "{}", got.angle_deg);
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
        // A photograph's heap cut by 5 px.
        (
            "left-5px",
            photo(HeapPhoto {
                centre_x: 195.0,
                ..HeapPhoto::default()
            }),
            &["left edge"],
        ),
        (
            "right-5px",
            photo(HeapPhoto {
                centre_x: 525.0,
                ..HeapPhoto::default()
            }),
            &["right edge"],
        ),
        (
            "right",
            photo(HeapPhoto {
                centre_x: 600.0,
                ..HeapPhoto::default()
            }),
            &["right edge"],
        ),
        // A camera 8 deg above the base: the foot's front arc runs off the bottom edge.
        (
            "bottom",
            photo(HeapPhoto {
                base_y: 470.0,
                base_radius_px: 120.0,
                tilt_deg: 8.0,
                ..HeapPhoto::default()
            }),
            &["bottom edge"],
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
    let mut failures = Vec::new();
    for (name, img, want) in &cases {
        let path = d.join(format!("{name}.png"));
        save_png(img, &path);
        failures.extend(refused_as(&path, &opts(base), want).err());
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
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

/// (arguments after the picture, the exit code, fragments the message must hold, one it
/// must not hold)
type Bound = (
    &'static [&'static str],
    i32,
    &'static [&'static str],
    Option<&'static str>,
);

#[rustfmt::skip]
const BOUNDS: &[Bound] = &[
    (&["--base-mm", "1e308"], 1, &["--base-mm"], None),
    (&["--base-mm", "1e158"], 1, &["--base-mm"], None),
    (&["--base-mm", "nan"], 1, &["--base-mm"], None),
    (&["--base-mm", "0"], 1, &["--base-mm"], None),
    (&["--base-mm", "20", "--pixel-mm", "1e200"], 1, &["--pixel-mm"], None),
    (&["--base-mm", "20", "--pixel-mm", "0"], 1, &["--pixel-mm"], None),
    (&["--base-mm", "20", "--pixel-mm", "nan"], 1, &["--pixel-mm"], None),
    (&["--base-mm", "20", "--pixel-mm=-1"], 1, &["--pixel-mm"], None),
    // A negative value after a space is clap's to refuse (exit 2), but by the flag's name.
    (&["--base-mm", "20", "--pixel-mm", "-1"], 1, &["--pixel-mm -1: must be"], None),
    (&["--base-mm", "20", "--centre-col", "5000"], 1, &["--centre-col", "outside"], Some("wider")),
    (&["--base-mm", "20", "--pixel-mm", "0.1", "--centre-col", "5000"], 1, &["--centre-col", "outside"], Some("wider")),
    (&["--base-mm", "20", "--centre-col=-3"], 1, &["--centre-col", "outside"], Some("wider")),
    (&["--base-mm", "20", "--centre-col", "-3"], 1, &["--centre-col -3: outside"], None),
    (&["--base-mm", "20", "--centre-col", "nan"], 1, &["--centre-col"], None),
    (&["--base-mm", "20", "--centre-col", "inf"], 1, &["--centre-col"], None),
    (&["--base-mm", "20", "--base-row", "0"], 1, &["--base-row"], None),
    (&["--base-mm", "20", "--base-row", "100000"], 1, &["--base-row"], None),
    (&["--base-mm", "20", "--base-row", "18446744073709551615"], 1, &["--base-row"], None),
    // Row 10 is inside the picture, above the whole heap: not "outside 1..=300".
    (&["--base-mm", "20", "--base-row", "10"], 1, &["--base-row"], Some("outside 1..=")),
    (&["--base-mm", "20", "--threshold", "300"], 2, &["--threshold"], None),
    (&["--base-mm", "20", "--roi", "10,10,5,5"], 1, &["--roi"], None),
    (&["--base-mm", "20", "--roi", "0,0,99999,10"], 1, &["--roi"], None),
    (&["--base-mm", "20", "--roi", "0,0,18446744073709551615,10"], 1, &["--roi"], None),
    (&["--base-mm", "20", "--roi", "1,2,3"], 2, &["--roi"], None),
    (&["--base-mm", "20", "--heap-point", "99999,1"], 1, &["--heap-point"], None),
    (&["--base-mm", "20", "--heap-point", "18446744073709551615,1"], 1, &["--heap-point"], None),
    (&["--base-mm", "20", "--heap-point", "5,5"], 1, &["--heap-point"], None),
];

/// Each bound through the binary: `(the case, what went wrong)` for those that failed.
fn bounds_failing(img: &str, over: &str, d: &Path, cases: &[Bound]) -> Vec<String> {
    let mut failures = Vec::new();
    for (extra, code, want, never) in cases {
        let mut args = vec!["measure", img, "--overlay", over];
        args.extend_from_slice(extra);
        let o = repose_guarded(&args, d);
        let err = text(&o.stderr);
        let named = want.iter().all(|w| err.contains(w));
        let clean = never.is_none_or(|n| !err.contains(n));
        let said = err.contains(if *code == 1 { "Error" } else { "error" });
        if o.status.code() != Some(*code) || !named || !clean || !said || err.contains("panicked") {
            failures.push(format!(
                "repose measure IMG {}: wanted exit {code} naming {want:?}{}\n  {}",
                extra.join(" "),
                never.map_or(String::new(), |n| format!(" and not `{n}`")),
                show(&o).replace('\n', "\n  ")
            ));
        }
    }
    failures
}

#[test]
fn every_numeric_option_is_bounded_and_none_hangs() {
    let d = temp_dir("bounds");
    let mut m = BinaryImage::new(W, H);
    cone(&mut m, 200.0, 250, 100.0, 35.0);
    let path = save_mask(&m, &d, "cone.png");
    let over = d.join("o.png");
    let failures = bounds_failing(path.to_str().unwrap(), over.to_str().unwrap(), &d, BOUNDS);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert_eq!(std::fs::read(&path).unwrap(), {
        let again = d.join("again.png");
        write_png(&m, &again).unwrap();
        std::fs::read(&again).unwrap()
    });
}

/// `--roi x0,y0,x1,y1` and `--heap-point x,y`, as `--help` and docs/photos.md write them,
/// are parsed (and so are the `=` spellings).
#[test]
fn roi_and_heap_point_parse_as_documented() {
    let d = temp_dir("hint-syntax");
    let mut m = BinaryImage::new(W, H);
    cone(&mut m, 200.0, 250, 100.0, 35.0);
    let path = save_mask(&m, &d, "cone.png");
    let over = d.join("o.png");
    let img = path.to_str().unwrap();
    let mut failures = Vec::new();
    for hint in [
        &["--roi", "50,100,350,290"][..],
        &["--roi=50,100,350,290"],
        &["--heap-point", "200,240"],
        &["--heap-point=200,240"],
    ] {
        let mut args = vec!["measure", img, "--base-mm", "20", "--overlay"];
        args.push(over.to_str().unwrap());
        args.extend_from_slice(hint);
        let o = repose_guarded(&args, &d);
        if !o.status.success() {
            failures.push(format!("{}: {}", hint.join(" "), show(&o)));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

// ---------------------------------------------------------------------------------------
// The hints pick one of two heaps.

fn json(o: &Output) -> Value {
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", show(o)))
}

/// Two equal light heaps of 200 px base at columns 180 and 540: refused without a hint; with
/// `--roi` around one, or `--heap-point` inside one, measured as that heap alone is.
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
    let alone = d.join("alone.png");
    save_png(&b.render(), &alone);
    let alone = measure_png(&alone, &opts(b.base_diameter_m()))
        .unwrap()
        .angle_deg;
    assert!((alone - truth).abs() < 1.0, "{alone} against {truth}");
    let path = d.join("two.png");
    save_png(&side_by_side(&a, &b), &path);
    let base_mm = format!("{}", a.base_diameter_m() * 1e3);
    let over = d.join("o.png");
    let run = |extra: &[&str]| {
        let mut args = vec!["measure", path.to_str().unwrap(), "--base-mm", &base_mm];
        args.extend(["--overlay", over.to_str().unwrap()]);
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
        // The right heap's own strip of the picture, and a box around it.
        &["--roi", "400,0,700,480"],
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
        // As the heap alone measures, or (with the pixel given, not taken off the foot)
        // as its true outline.
        let near = (got - alone).abs() < 0.2 || (got - truth).abs() < 0.5;
        if !o.status.success() || !near {
            failures.push(format!(
                "{}: {got} against {alone} alone (true {truth})\n  {}",
                extra.join(" "),
                show(&o).replace('\n', "\n  ")
            ));
        }
    }
    // A point outside the --roi, or on the wall, is refused by name.
    for extra in [
        &["--roi", "0,0,360,480", "--heap-point", "540,380"][..],
        &["--heap-point", "360,50"],
    ] {
        let o = run(extra);
        if o.status.code() != Some(1) || !text(&o.stderr).contains("--heap-point") {
            failures.push(format!("{}: {}", extra.join(" "), show(&o)));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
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
    let mut failures = Vec::new();
    for (k, pic) in [drawn, photo].iter().enumerate() {
        let out = d.join(format!("cal-{k}"));
        let mut args = vec!["calibrate", "tests/data/tiny-heap.toml", "--quiet", "--out"];
        args.extend([out.to_str().unwrap(), "--photo", pic.to_str().unwrap()]);
        args.extend([
            "--base-mm",
            "40",
            "--vary",
            "materials.particle.sliding_friction",
        ]);
        args.extend(["--range", "0.05..0.5", "--max-runs", "12"]);
        let o = repose_guarded(&args, &d);
        let err = text(&o.stderr);
        // No run: nothing under the output folder.
        let ran = out.exists() && std::fs::read_dir(&out).unwrap().next().is_some();
        if o.status.code() != Some(1) || !err.contains("Error") || !err.contains("left edge") || ran
        {
            failures.push(format!(
                "{}: ran {ran}\n  {}",
                pic.display(),
                show(&o).replace('\n', "\n  ")
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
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
    // Refused: a photograph of a heap cut by the top edge, a cone cut by the right edge.
    let cut = d.join("cut.png");
    save_png(
        &HeapPhoto {
            base_y: 100.0,
            ..HeapPhoto::default()
        }
        .render(),
        &cut,
    );
    let mut m = BinaryImage::new(W, H);
    cone(&mut m, 340.0, 250, 100.0, 35.0);
    let cut_mask = save_mask(&m, &d, "cut-mask.png");
    for (pic, why) in [(&cut, "top edge"), (&cut_mask, "right edge")] {
        let over = pic.with_extension("measured.png");
        let o = repose(&["measure", pic.to_str().unwrap(), "--base-mm", "40"]);
        assert_eq!(o.status.code(), Some(1), "{}", show(&o));
        let v = json(&o);
        assert_eq!(v["status"], "refused", "{v}");
        assert_eq!(v["confidence"], "none", "{v}");
        assert!(v["reason"].as_str().unwrap().contains(why), "{v}");
        assert!(v["angle_deg"].is_null(), "a refusal gives no angle: {v}");
        assert_checks(&v);
        assert!(text(&o.stderr).contains(why), "{}", show(&o));
        assert!(over.exists(), "no overlay {}", over.display());
        image::open(&over).unwrap();
    }
}
