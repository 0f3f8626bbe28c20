//! Tests of the PNG path of the measurement: writing silhouettes, reading any binarised
//! image back (colour types, auto base and centre), and its errors.

use repose::measure::*;

mod common;
use common::draw::*;

fn opts(p: f64, d: f64) -> PngOptions {
    PngOptions {
        pixel_m: Some(p),
        base_diameter_m: d,
        invert: false,
        threshold: Some(127),
        base_row: None,
        centre_col: None,
        ..Default::default()
    }
}

#[test]
fn write_png_is_8bit_grayscale_and_leaves_no_temporary() {
    let mut img = BinaryImage::new(7, 3);
    img.set(0, 0, true);
    img.set(6, 2, true);
    let path = test_path("small.png");
    write_png(&img, &path).unwrap();
    let dec = png::Decoder::new(std::fs::File::open(&path).unwrap());
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (7, 3));
    assert_eq!(info.color_type, png::ColorType::Grayscale);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    assert_eq!(buf[0], 255);
    assert_eq!(buf[1], 0);
    assert_eq!(buf[2 * info.line_size + 6], 255);
    assert_eq!(buf.iter().filter(|&&b| b == 255).count(), 2);
    let dir = path.parent().unwrap();
    let stray = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("small.png."))
        .count();
    assert_eq!(stray, 0);
    // a folder that does not exist: an error that names the path, nothing written
    let bad = test_path("no-such-dir").join("x.png");
    let err = write_png(&img, &bad).unwrap_err();
    assert!(err.to_string().contains("no-such-dir"), "{err}");
    assert!(!bad.exists());
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn png_round_trip_with_auto_base_and_centre() {
    // a 30 deg cone drawn off-centre in a wide image, with no rows below the base
    let (d, p, theta) = (40.0 * MM, 0.05 * MM, 30.0);
    let h = d / 2.0 * tan_d(theta);
    let mut dr = Draw::new(d, p, h);
    dr.pad = 0;
    let cone = dr.draw(|u| h - u.abs() * tan_d(theta));
    // shift it: 137 empty columns on the left, 61 on the right
    let (wl, wr) = (137, 61);
    let w = cone.image.width + wl + wr;
    let mut img = BinaryImage::new(w, cone.image.height);
    for row in 0..cone.image.height {
        for col in 0..cone.image.width {
            img.set(col + wl, row, cone.image.get(col, row));
        }
    }
    let sil = Silhouette {
        image: img,
        pixel_m: p,
        base_row: cone.base_row,
        centre_col: cone.centre_col + wl as f64,
    };
    let direct = measure_silhouette(&sil, d, 0.0).unwrap();

    let path = test_path("cone.png");
    write_png(&sil.image, &path).unwrap();
    let m = measure_png(&path, &opts(p, d)).unwrap();
    assert_eq!(m.azimuths.len(), 1);
    assert_eq!(m.azimuths[0].azimuth_deg, 0.0);
    eprintln!(
        "png: {:.4} deg vs direct {:.4}; profile {:.4} vs {:.4}",
        m.angle_deg,
        direct.angle_deg,
        m.angle_profile_deg.unwrap(),
        direct.profile_angle_deg.unwrap()
    );
    assert!((m.angle_deg - direct.angle_deg).abs() < 0.1);
    assert!((m.angle_profile_deg.unwrap() - direct.profile_angle_deg.unwrap()).abs() < 0.1);
    assert_eq!(m.azimuths[0].area_m2, direct.area_m2);

    // inverted picture (dark heap on white) read with invert = true
    let mut inv = sil.image.clone();
    inv.pixels.iter_mut().for_each(|v| *v = !*v);
    let ipath = test_path("cone-inverted.png");
    write_png(&inv, &ipath).unwrap();
    let mut o = opts(p, d);
    o.invert = true;
    let mi = measure_png(&ipath, &o).unwrap();
    assert!((mi.angle_deg - direct.angle_deg).abs() < 0.1);
    assert_eq!(mi.azimuths[0].area_m2, direct.area_m2);
    // Read without invert, the heap's side is found from the picture's edges (issue 14;
    // before, the foreground was the complement, the image less the cone): the same heap.
    let auto = measure_png(&ipath, &opts(p, d)).unwrap();
    assert_eq!(auto.azimuths[0].area_m2, direct.area_m2);

    // given base row and centre are used as given: centre moved by 200 px changes the area
    let mut o = opts(p, d);
    o.base_row = Some(sil.base_row);
    o.centre_col = Some(sil.centre_col);
    let mg = measure_png(&path, &o).unwrap();
    assert_eq!(mg.azimuths[0].area_m2, direct.area_m2);
    o.centre_col = Some(sil.centre_col - 100.0);
    let moved = measure_png(&path, &o).unwrap();
    assert!(moved.azimuths[0].area_m2 < direct.area_m2);

    std::fs::remove_file(&path).unwrap();
    std::fs::remove_file(&ipath).unwrap();
}

/// A rasterised heap (a symmetric pyramid of spheres in the plane y = 0) through the PNG path.
#[test]
fn png_round_trip_of_a_rasterised_heap() {
    let (d, p, r) = (40.0 * MM, 0.05 * MM, 2.0 * MM);
    let mut spheres = Vec::new();
    for layer in 0..5 {
        let n = 10 - layer;
        for i in 0..n {
            let x = (i as f64 - (n as f64 - 1.0) / 2.0) * 2.0 * r;
            let z = r + layer as f64 * 2.0 * r * 3f64.sqrt() / 2.0;
            spheres.push([x, 0.0, z, r]);
        }
    }
    let sil = rasterise(&spheres, [0.0; 3], d, 0.0, p);
    let direct = measure_silhouette(&sil, d, 0.0).unwrap();
    let path = test_path("pyramid.png");
    write_png(&sil.image, &path).unwrap();
    let m = measure_png(&path, &opts(p, d)).unwrap();
    eprintln!(
        "pyramid: png {:.4} deg, direct {:.4} deg",
        m.angle_deg, direct.angle_deg
    );
    assert!((m.angle_deg - direct.angle_deg).abs() < 0.1);
    std::fs::remove_file(&path).unwrap();
}

/// RGB 16-bit and 1-bit palette pictures are converted to luminance.
#[test]
fn png_colour_types_are_converted_to_luminance() {
    let (d, p, theta) = (20.0 * MM, 0.1 * MM, 35.0);
    let h = d / 2.0 * tan_d(theta);
    let sil = Draw::new(d, p, h).draw(|u| h - u.abs() * tan_d(theta));
    let direct = measure_silhouette(&sil, d, 0.0).unwrap();
    let (w, ht) = (sil.image.width as u32, sil.image.height as u32);

    // RGB, 16 bit: heap (40000, 50000, 30000) -> luma 174; background (1000, 2000, 500) -> 6
    let mut data = Vec::new();
    for &v in &sil.image.pixels {
        let px: [u16; 3] = if v {
            [40000, 50000, 30000]
        } else {
            [1000, 2000, 500]
        };
        for s in px {
            data.extend_from_slice(&s.to_be_bytes());
        }
    }
    let path16 = test_path("rgb16.png");
    {
        let f = std::fs::File::create(&path16).unwrap();
        let mut enc = png::Encoder::new(std::io::BufWriter::new(f), w, ht);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Sixteen);
        enc.write_header().unwrap().write_image_data(&data).unwrap();
    }
    let m = measure_png(&path16, &opts(p, d)).unwrap();
    assert_eq!(m.azimuths[0].area_m2, direct.area_m2);
    // threshold above the heap's luma 174: nothing is foreground
    let mut o = opts(p, d);
    o.threshold = Some(180);
    assert!(matches!(
        measure_png(&path16, &o),
        Err(MeasureError::NoForeground { .. })
    ));

    // 1-bit palette: index 1 = white for the heap, index 0 = black
    let row_bytes = (w as usize).div_ceil(8);
    let mut data = vec![0u8; row_bytes * ht as usize];
    for row in 0..ht as usize {
        for col in 0..w as usize {
            if sil.image.get(col, row) {
                data[row * row_bytes + col / 8] |= 0x80 >> (col % 8);
            }
        }
    }
    let pathp = test_path("palette1.png");
    {
        let f = std::fs::File::create(&pathp).unwrap();
        let mut enc = png::Encoder::new(std::io::BufWriter::new(f), w, ht);
        enc.set_color(png::ColorType::Indexed);
        enc.set_depth(png::BitDepth::One);
        enc.set_palette(vec![0, 0, 0, 255, 255, 255]);
        enc.write_header().unwrap().write_image_data(&data).unwrap();
    }
    let m = measure_png(&pathp, &opts(p, d)).unwrap();
    assert_eq!(m.azimuths[0].area_m2, direct.area_m2);
    std::fs::remove_file(&path16).unwrap();
    std::fs::remove_file(&pathp).unwrap();
}

#[test]
fn png_errors_name_the_path() {
    let missing = std::env::temp_dir().join(format!("repose-missing-{}.png", std::process::id()));
    let err = measure_png(&missing, &opts(1e-4, 0.04)).unwrap_err();
    assert!(matches!(err, MeasureError::Io { .. }));
    assert!(
        err.to_string().contains(&missing.display().to_string()),
        "{err}"
    );

    for bad in [0.0, -1e-4, f64::NAN] {
        assert!(matches!(
            measure_png(&missing, &opts(bad, 0.04)),
            Err(MeasureError::BadPixelSize(_))
        ));
    }

    // not a PNG
    let junk = test_path("junk.png");
    std::fs::write(&junk, b"this is not a png").unwrap();
    let err = measure_png(&junk, &opts(1e-4, 0.04)).unwrap_err();
    assert!(matches!(err, MeasureError::UnsupportedPng { .. }), "{err}");
    assert!(
        err.to_string()
            .contains("junk.png: unsupported image: cannot decode"),
        "{err}"
    );

    // all black: no foreground to detect the base from
    let black = test_path("black.png");
    write_png(&BinaryImage::new(50, 20), &black).unwrap();
    let err = measure_png(&black, &opts(1e-4, 0.004)).unwrap_err();
    assert!(matches!(err, MeasureError::NoForeground { .. }));
    assert!(err.to_string().contains("black.png"), "{err}");

    // base wider than the picture: wrapped with the path
    let mut img = BinaryImage::new(50, 20);
    img.set(25, 19, true);
    let small = test_path("small-heap.png");
    write_png(&img, &small).unwrap();
    let err = measure_png(&small, &opts(1e-4, 0.04)).unwrap_err();
    assert!(
        matches!(&err, MeasureError::InFile { cause, .. }
            if matches!(**cause, MeasureError::BaseWiderThanImage { .. })),
        "{err:?}"
    );
    assert!(err.to_string().contains("small-heap.png"), "{err}");
    for f in [junk, black, small] {
        std::fs::remove_file(f).unwrap();
    }
}

/// CRC-32 (PNG's, ISO 3309), for the forged header below.
fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xFFFF_FFFFu32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

/// A small grey PNG whose header claims `w` x `h` pixels: a decoder that trusts it
/// allocates the claimed size before it finds the data short.
fn forged_png(path: &std::path::Path, w: u32, h: u32) {
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, 4, 4);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Eight);
        enc.write_header()
            .unwrap()
            .write_image_data(&[0; 16])
            .unwrap();
    }
    // Signature (8), IHDR length (4) and type (4), then width and height.
    bytes[16..20].copy_from_slice(&w.to_be_bytes());
    bytes[20..24].copy_from_slice(&h.to_be_bytes());
    let crc = crc32(&bytes[12..29]);
    bytes[29..33].copy_from_slice(&crc.to_be_bytes());
    std::fs::write(path, bytes).unwrap();
}

#[test]
fn a_png_too_large_to_decode_is_refused_from_its_header() {
    // Before issue 13 a 20,000 x 20,000 picture took 0.8-3.5 GB before any error.
    let dir = common::files::temp_dir("png-too-large");
    let path = dir.join("huge.png");
    forged_png(&path, 20_000, 20_000);
    let e = measure_png(&path, &opts(1e-4, 0.04))
        .unwrap_err()
        .to_string();
    for n in ["huge.png", "20000 x 20000", "MAX_DECODE_PIXELS"] {
        assert!(e.contains(n), "`{e}` should contain `{n}`");
    }
    let e = format!("{:#}", repose::image::read_png(&path).unwrap_err());
    assert!(e.contains("20000 x 20000") && e.contains("huge.png"), "{e}");
    // At the limit's own size the header passes and the short data is the error.
    forged_png(&path, 8192, 8192);
    let e = format!("{:#}", repose::image::read_png(&path).unwrap_err());
    assert!(!e.contains("MAX_DECODE_PIXELS"), "{e}");
}
