//! The image room's files: PNG and APNG files (round trips,
//! conversions, errors that name the path) and the golden comparison (exact diff counts,
//! tolerance, update, failure files). Every check decodes the files it wrote.

use std::path::{Path, PathBuf};

use repose::image::{self as canvas, ImageDiff, Rgba};

mod common;
use common::files::dir_names;
use common::pixels::count;

const WHITE: [u8; 4] = [255, 255, 255, 255];

/// A deterministic pattern with every channel (alpha included) varying.
fn pattern(w: u32, h: u32, seed: u32) -> Rgba {
    let mut img = Rgba::new(w, h, [0; 4]);
    for y in 0..h {
        for x in 0..w {
            let v = x.wrapping_mul(73) ^ y.wrapping_mul(151) ^ seed.wrapping_mul(2654435761);
            img.put(
                x,
                y,
                [
                    (v & 0xff) as u8,
                    ((v >> 3) & 0xff) as u8,
                    ((x * 255) / w.max(1)) as u8,
                    (128 + (y * 127) / h.max(1)) as u8,
                ],
            );
        }
    }
    img
}

/// Encode raw 8-bit samples of `color` with the png crate directly.
fn raw_png(path: &Path, w: u32, h: u32, color: png::ColorType, data: &[u8]) {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(color);
        enc.set_depth(png::BitDepth::Eight);
        let mut wr = enc.write_header().unwrap();
        wr.write_image_data(data).unwrap();
    }
    std::fs::write(path, out).unwrap();
}

// ---------------------------------------------------------------------------------------------
// PNG and APNG files
// ---------------------------------------------------------------------------------------------

#[test]
fn png_round_trip_is_exact_atomic_and_srgb() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("pattern.png");
    let img = pattern(37, 23, 1);
    canvas::write_png(&path, &img).unwrap();
    assert_eq!(
        dir_names(dir.path()),
        vec!["pattern.png"],
        "no temporary left"
    );
    let back = canvas::read_png(&path).unwrap();
    assert_eq!(back, img);

    let dec = png::Decoder::new(std::fs::File::open(&path).unwrap());
    let reader = dec.read_info().unwrap();
    let info = reader.info();
    assert_eq!(info.color_type, png::ColorType::Rgba);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    assert!(info.srgb.is_some(), "sRGB chunk");
    assert!(info.animation_control.is_none());

    // encode_png gives the same bytes that write_png stored.
    assert_eq!(
        canvas::encode_png(&img).unwrap(),
        std::fs::read(&path).unwrap()
    );
}

#[test]
fn read_png_converts_grey_grey_alpha_and_rgb() {
    let dir = tempfile::tempdir().unwrap();
    let g = dir.path().join("g.png");
    raw_png(&g, 2, 1, png::ColorType::Grayscale, &[10, 250]);
    assert_eq!(
        canvas::read_png(&g).unwrap().data,
        vec![10, 10, 10, 255, 250, 250, 250, 255]
    );
    let ga = dir.path().join("ga.png");
    raw_png(&ga, 2, 1, png::ColorType::GrayscaleAlpha, &[10, 20, 30, 40]);
    assert_eq!(
        canvas::read_png(&ga).unwrap().data,
        vec![10, 10, 10, 20, 30, 30, 30, 40]
    );
    let rgb = dir.path().join("rgb.png");
    raw_png(&rgb, 1, 2, png::ColorType::Rgb, &[1, 2, 3, 4, 5, 6]);
    let img = canvas::read_png(&rgb).unwrap();
    assert_eq!((img.width, img.height), (1, 2));
    assert_eq!(img.data, vec![1, 2, 3, 255, 4, 5, 6, 255]);
}

#[test]
fn read_png_errors_name_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.png");
    let e = format!("{:#}", canvas::read_png(&missing).unwrap_err());
    assert!(e.contains("missing.png"), "{e}");
    let junk = dir.path().join("junk.png");
    std::fs::write(&junk, b"not a png").unwrap();
    let e = format!("{:#}", canvas::read_png(&junk).unwrap_err());
    assert!(e.contains("junk.png"), "{e}");
}

fn write_frames(dir: &Path, n: u32, w: u32, h: u32) -> (Vec<PathBuf>, Vec<Rgba>) {
    let mut paths = Vec::new();
    let mut imgs = Vec::new();
    for i in 0..n {
        let img = pattern(w, h, 10 + i);
        let p = dir.join(format!("frame{i:03}.png"));
        canvas::write_png(&p, &img).unwrap();
        paths.push(p);
        imgs.push(img);
    }
    (paths, imgs)
}

#[test]
fn apng_of_three_frames_decodes_as_animation() {
    let dir = tempfile::tempdir().unwrap();
    let frames_dir = dir.path().join("frames");
    std::fs::create_dir(&frames_dir).unwrap();
    let (paths, imgs) = write_frames(&frames_dir, 3, 31, 17);
    let out_dir = dir.path().join("out");
    std::fs::create_dir(&out_dir).unwrap();
    let out = out_dir.join("movie.png");
    canvas::write_apng(&out, &paths, 10.0).unwrap();
    assert_eq!(dir_names(&out_dir), vec!["movie.png"], "no temporary left");

    let dec = png::Decoder::new(std::fs::File::open(&out).unwrap());
    let mut reader = dec.read_info().unwrap();
    let info = reader.info();
    assert_eq!((info.width, info.height), (31, 17));
    let actl = info.animation_control.expect("acTL chunk");
    assert_eq!(actl.num_frames, 3);
    assert_eq!(actl.num_plays, 0, "loops forever");
    let mut buf = vec![0; reader.output_buffer_size()];
    for (i, want) in imgs.iter().enumerate() {
        let fi = reader.next_frame(&mut buf).unwrap();
        assert_eq!((fi.width, fi.height), (31, 17));
        assert_eq!(&buf[..fi.buffer_size()], &want.data[..], "frame {i}");
        let fctl = reader.info().frame_control.expect("fcTL chunk");
        assert_eq!(
            fctl.delay_num as f64 / fctl.delay_den as f64,
            0.1,
            "frame {i} delay"
        );
    }
    assert!(reader.next_frame(&mut buf).is_err(), "exactly three frames");
    // A still-image reader gets the first frame.
    assert_eq!(canvas::read_png(&out).unwrap(), imgs[0]);
}

#[test]
fn apng_single_frame_empty_list_and_size_mismatch() {
    let dir = tempfile::tempdir().unwrap();
    let (paths, _) = write_frames(dir.path(), 1, 8, 6);
    let one = dir.path().join("one.apng");
    canvas::write_apng(&one, &paths, 29.97).unwrap();
    let reader = png::Decoder::new(std::fs::File::open(&one).unwrap())
        .read_info()
        .unwrap();
    let actl = reader.info().animation_control.expect("acTL");
    assert_eq!(actl.num_frames, 1);
    let fctl = reader.info().frame_control.expect("fcTL");
    let delay = fctl.delay_num as f64 / fctl.delay_den as f64;
    assert!((delay - 1.0 / 29.97).abs() < 1e-9, "delay {delay}");

    let empty = dir.path().join("empty.apng");
    assert!(canvas::write_apng(&empty, &[], 30.0).is_err());
    assert!(!empty.exists());
    assert!(canvas::write_apng(&empty, &paths, 0.0).is_err());

    let odd = dir.path().join("odd-size.png");
    canvas::write_png(&odd, &Rgba::new(9, 6, WHITE)).unwrap();
    let frames = vec![paths[0].clone(), paths[0].clone(), odd.clone()];
    let bad = dir.path().join("bad.apng");
    let e = format!("{:#}", canvas::write_apng(&bad, &frames, 30.0).unwrap_err());
    assert!(e.contains("odd-size.png") && e.contains("9x6"), "{e}");
    assert!(!bad.exists());
    assert!(!repose::image::atomic::tmp_path(&bad).exists());
}

// ---------------------------------------------------------------------------------------------
// Golden comparison
// ---------------------------------------------------------------------------------------------

#[test]
fn diff_counts_changed_pixels_exactly() {
    let golden = Rgba::new(10, 10, [100, 100, 100, 255]);
    let mut actual = golden.clone();
    actual.put(0, 0, [100, 100, 103, 255]); // 3: at the threshold, not over
    actual.put(1, 0, [104, 100, 100, 255]); // 4: over
    actual.put(2, 0, [100, 0, 100, 255]); // 100: over
    actual.put(9, 9, [100, 100, 100, 0]); // alpha 255: over
    let (d, img) = canvas::diff(&actual, &golden, 3).unwrap();
    assert_eq!(d.over, 3);
    assert_eq!(d.max, 255);
    assert_eq!(d.pixels, 100);
    assert!((d.mean - (3.0 + 4.0 + 100.0 + 255.0) / 100.0).abs() < 1e-12);
    // The diff image: the golden dimmed to 25 % grey, red where over, brighter for more.
    assert_eq!(img.get(5, 5), [25, 25, 25, 255]);
    assert_eq!(img.get(0, 0), [25, 25, 25, 255]);
    let (r1, r2, r3) = (img.get(1, 0), img.get(2, 0), img.get(9, 9));
    for c in [r1, r2, r3] {
        assert!(c[0] >= 96 && c[1] == 0 && c[2] == 0, "{c:?}");
    }
    assert!(r1[0] < r2[0] && r2[0] < r3[0] && r3[0] == 255);
    let n_red = count(&img, 0, 0, 10, 10, |c| c[1] == 0 && c[0] > c[1]);
    assert_eq!(n_red, 3);

    let (same, _) = canvas::diff(&golden, &golden, 0).unwrap();
    assert_eq!(
        same,
        ImageDiff {
            max: 0,
            mean: 0.0,
            over: 0,
            pixels: 100
        }
    );
    assert!(canvas::diff(&Rgba::new(10, 9, WHITE), &golden, 0).is_err());
}

/// The failure files `check_golden_with` writes for a golden called `stem`.
fn failure_files(stem: &str) -> (PathBuf, PathBuf) {
    let dir = canvas::golden_failure_dir();
    (
        dir.join(format!("{stem}.actual.png")),
        dir.join(format!("{stem}.diff.png")),
    )
}

#[test]
fn check_golden_update_pass_tolerance_and_failure_files() {
    let dir = tempfile::tempdir().unwrap();
    let stem = format!("figure-test-golden-{}", std::process::id());
    let golden = dir.path().join("nested").join(format!("{stem}.png"));
    let img = pattern(40, 25, 3);

    // Missing golden: the error says how to create it.
    let e = format!(
        "{:#}",
        canvas::check_golden_with(&img, &golden, 2, 0.0, false).unwrap_err()
    );
    assert!(e.contains("UPDATE_GOLDEN=1") && e.contains(&stem), "{e}");

    // Update: writes the golden (creating the folder) and reports no difference.
    let d = canvas::check_golden_with(&img, &golden, 2, 0.0, true).unwrap();
    assert_eq!((d.over, d.max, d.pixels), (0, 0, 1000));
    assert_eq!(canvas::read_png(&golden).unwrap(), img);

    // Identical image passes with zero tolerance.
    let d = canvas::check_golden_with(&img, &golden, 0, 0.0, false).unwrap();
    assert_eq!((d.over, d.max), (0, 0));

    // 5 pixels changed by 50 out of 1000: pass at 1 %, and below the threshold at 60.
    let mut changed = img.clone();
    for i in 0..5 {
        let mut c = changed.get(i * 3, 7);
        c[0] = if c[0] >= 128 { c[0] - 50 } else { c[0] + 50 };
        changed.put(i * 3, 7, c);
    }
    let d = canvas::check_golden_with(&changed, &golden, 2, 0.01, false).unwrap();
    assert_eq!((d.over, d.max), (5, 50));
    let d = canvas::check_golden_with(&changed, &golden, 60, 0.0, false).unwrap();
    assert_eq!(d.over, 0);

    // ... but fail at 0.4 %: both failure files written and named, with the numbers.
    let (actual_path, diff_path) = failure_files(&stem);
    let _ = std::fs::remove_file(&actual_path);
    let _ = std::fs::remove_file(&diff_path);
    let e = format!(
        "{:#}",
        canvas::check_golden_with(&changed, &golden, 2, 0.004, false).unwrap_err()
    );
    assert!(
        e.contains(&actual_path.display().to_string())
            && e.contains(&diff_path.display().to_string()),
        "{e}"
    );
    assert!(e.contains("5 of 1000") && e.contains("0.400 %"), "{e}");
    assert_eq!(canvas::read_png(&actual_path).unwrap(), changed);
    let diff_img = canvas::read_png(&diff_path).unwrap();
    assert_eq!((diff_img.width, diff_img.height), (40, 25));
    assert_eq!(
        count(&diff_img, 0, 0, 40, 25, |c| c[0] >= 96 && c[1] == 0),
        5
    );
    std::fs::remove_file(&actual_path).unwrap();
    std::fs::remove_file(&diff_path).unwrap();

    // Size mismatch fails whatever the tolerance, with the failure files.
    let e = format!(
        "{:#}",
        canvas::check_golden_with(&pattern(41, 25, 3), &golden, 255, 1.0, false).unwrap_err()
    );
    assert!(e.contains("41x25") && e.contains("40x25"), "{e}");
    assert!(actual_path.exists() && diff_path.exists());
    std::fs::remove_file(&actual_path).unwrap();
    std::fs::remove_file(&diff_path).unwrap();
}

#[test]
fn golden_failure_dir_is_under_the_manifest_target() {
    // cargo sets CARGO_MANIFEST_DIR for test processes.
    let want = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("target")
        .join("golden-failures");
    assert_eq!(canvas::golden_failure_dir(), want);
}
