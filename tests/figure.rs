//! Host-side figure code: the RGBA canvas, colour maps (Rust and WGSL), text and figure furniture, and a
//! composed figure. Every check measures pixels. PNG/APNG files and the golden
//! comparison are in tests/image_files.rs.

use repose::image::{self as canvas, Rgba};
use repose::render::colormap::{self, ColourMap};
use repose::render::labels;

mod common;
use common::pixels::{count, is_ink};

const WHITE: [u8; 4] = [255, 255, 255, 255];

// ---------------------------------------------------------------------------------------------
// Canvas basics
// ---------------------------------------------------------------------------------------------

#[test]
fn rgba_accessors_fill_and_blend() {
    let mut img = Rgba::new(4, 3, [1, 2, 3, 4]);
    assert_eq!(img.data.len(), 48);
    assert_eq!(img.get(3, 2), [1, 2, 3, 4]);
    img.put(1, 2, [9, 8, 7, 6]);
    assert_eq!(img.get(1, 2), [9, 8, 7, 6]);
    assert_eq!(img.data[(2 * 4 + 1) * 4..(2 * 4 + 1) * 4 + 4], [9, 8, 7, 6]);

    assert!(Rgba::from_raw(2, 2, vec![0; 15]).is_err());
    assert_eq!(Rgba::from_raw(2, 2, vec![7; 16]).unwrap().get(1, 1), [7; 4]);

    // fill_rect clips signed coordinates to the image.
    let mut img = Rgba::new(5, 5, WHITE);
    img.fill_rect(-3, -3, 2, 2, [0, 0, 0, 255]);
    img.fill_rect(4, 4, 100, 100, [0, 0, 0, 255]);
    img.fill_rect(3, 3, 1, 1, [0, 0, 0, 255]); // reversed: nothing
    assert_eq!(count(&img, 0, 0, 5, 5, is_ink), 4 + 1);
    assert_eq!(img.get(1, 1), [0, 0, 0, 255]);
    assert_eq!(img.get(2, 2), WHITE);
    assert_eq!(img.get(4, 4), [0, 0, 0, 255]);

    // blend: source over, in sRGB-encoded values.
    let mut img = Rgba::new(2, 1, [200, 100, 0, 255]);
    img.blend(0, 0, [0, 0, 200, 255], 0.5);
    assert_eq!(img.get(0, 0), [100, 50, 100, 255]);
    img.blend(1, 0, [0, 0, 0, 255], 1.0);
    assert_eq!(img.get(1, 0), [0, 0, 0, 255]);
    img.blend(-1, 0, [0, 0, 0, 255], 1.0); // outside: ignored
    img.blend(0, 5, [0, 0, 0, 255], 1.0);
    // Half-transparent source at full coverage acts like coverage 0.5.
    let mut a = Rgba::new(1, 1, WHITE);
    a.blend(0, 0, [0, 0, 0, 128], 1.0);
    assert!(
        (a.get(0, 0)[0] as i32 - 127).abs() <= 1,
        "{:?}",
        a.get(0, 0)
    );
    // Onto a transparent pixel the source colour is kept and alpha becomes the coverage.
    let mut t = Rgba::new(1, 1, [0, 0, 0, 0]);
    t.blend(0, 0, [10, 20, 30, 255], 0.25);
    assert_eq!(t.get(0, 0), [10, 20, 30, 64]);
}

// ---------------------------------------------------------------------------------------------
// Colour maps
// ---------------------------------------------------------------------------------------------

fn hex(s: &str) -> [f64; 3] {
    let v = u32::from_str_radix(s.trim_start_matches('#'), 16).unwrap();
    [
        ((v >> 16) & 0xff) as f64 / 255.0,
        ((v >> 8) & 0xff) as f64 / 255.0,
        (v & 0xff) as f64 / 255.0,
    ]
}

#[test]
fn colour_maps_match_matplotlib_anchors() {
    // matplotlib's tables at t = 0, 0.25, 0.5, 0.75, 1. The published polynomial fits are
    // within 0.02 for viridis (worst 0.017, red at 0.75) but only within 0.025 for inferno
    // (worst 0.0247, blue at 0.25; 0.022 blue at 0.75), so inferno gets 0.03: the
    // coefficients are kept verbatim rather than refitted, to stay the widely used ones.
    let ts = [0.0, 0.25, 0.5, 0.75, 1.0];
    let viridis = ["#440154", "#3b528b", "#21918c", "#5ec962", "#fde725"];
    let inferno = ["#000004", "#57106e", "#bc3754", "#f98e09", "#fcffa4"];
    for (map, anchors, tol) in [
        (ColourMap::Viridis, viridis, 0.02),
        (ColourMap::Inferno, inferno, 0.03),
    ] {
        let mut worst = 0.0f64;
        for (t, h) in ts.iter().zip(anchors) {
            let got = map.eval(*t);
            let want = hex(h);
            for k in 0..3 {
                let e = (got[k] as f64 - want[k]).abs();
                worst = worst.max(e);
                assert!(e <= tol, "{map:?}({t}) = {got:?}, matplotlib {h}");
            }
        }
        // The fit is not trivially loose either.
        assert!(worst > 0.01 && worst < 0.026, "{map:?}: worst {worst}");
    }
    // Clamped outside [0, 1], components within [0, 1].
    assert_eq!(ColourMap::Viridis.eval(-3.0), ColourMap::Viridis.eval(0.0));
    assert_eq!(ColourMap::Inferno.eval(7.0), ColourMap::Inferno.eval(1.0));
    for i in 0..=100 {
        for map in [ColourMap::Viridis, ColourMap::Inferno] {
            assert!(map
                .eval(i as f64 / 100.0)
                .iter()
                .all(|c| (0.0..=1.0).contains(c)));
        }
    }
    assert_eq!(colormap::to_u8([0.0, 0.5, 1.0]), [0, 128, 255, 255]);
    assert_eq!(colormap::to_u8([-1.0, 0.2, 2.0]), [0, 51, 255, 255]);
}

#[test]
fn normalise_linear_log_and_degenerate() {
    use colormap::normalise;
    assert_eq!(normalise(5.0, 0.0, 10.0, false), 0.5);
    assert_eq!(normalise(2.5, 0.0, 10.0, false), 0.25);
    assert_eq!(normalise(-1.0, 0.0, 10.0, false), 0.0);
    assert_eq!(normalise(11.0, 0.0, 10.0, false), 1.0);
    assert_eq!(normalise(2.5, 10.0, 0.0, false), 0.75, "reversed range");
    assert!((normalise(10.0, 1.0, 1000.0, true) - 1.0 / 3.0).abs() < 1e-12);
    assert!((normalise(100.0, 1.0, 1000.0, true) - 2.0 / 3.0).abs() < 1e-12);
    assert_eq!(normalise(0.5, 1.0, 1000.0, true), 0.0);
    assert_eq!(normalise(1e6, 1.0, 1000.0, true), 1.0);
    assert_eq!(
        normalise(0.0, 1.0, 1000.0, true),
        0.0,
        "log: zero maps to 0"
    );
    assert_eq!(
        normalise(-5.0, 1.0, 1000.0, true),
        0.0,
        "log: negative maps to 0"
    );
    assert_eq!(normalise(3.0, 2.0, 2.0, false), 0.5, "min == max");
    assert_eq!(normalise(3.0, 2.0, 2.0, true), 0.5, "min == max, log");
    assert_eq!(
        normalise(3.0, 0.0, 10.0, true),
        0.5,
        "log with a bound <= 0"
    );
    assert_eq!(normalise(f64::NAN, 0.0, 1.0, false), 0.0);
}

#[test]
fn wgsl_colormap_validates_with_naga() {
    let src = colormap::WGSL;
    let module =
        naga::front::wgsl::parse_str(src).unwrap_or_else(|e| panic!("{}", e.emit_to_string(src)));
    for caps in [
        naga::valid::Capabilities::all(),
        naga::valid::Capabilities::default(),
    ] {
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps)
            .validate(&module)
            .unwrap_or_else(|e| panic!("{}", e.emit_to_string(src)));
    }
    let names: Vec<&str> = module
        .functions
        .iter()
        .filter_map(|(_, f)| f.name.as_deref())
        .collect();
    for want in [
        "colormap",
        "normalise",
        "colormap_viridis",
        "colormap_inferno",
    ] {
        assert!(names.contains(&want), "{want} missing from {names:?}");
    }
    // Signatures the render passes rely on.
    let sig = |name: &str| {
        let f = module
            .functions
            .iter()
            .find(|(_, f)| f.name.as_deref() == Some(name))
            .unwrap()
            .1;
        let args: Vec<naga::TypeInner> = f
            .arguments
            .iter()
            .map(|a| module.types[a.ty].inner.clone())
            .collect();
        let ret = f.result.as_ref().map(|r| module.types[r.ty].inner.clone());
        (args, ret)
    };
    let u32_ty = naga::TypeInner::Scalar(naga::Scalar::U32);
    let f32_ty = naga::TypeInner::Scalar(naga::Scalar::F32);
    let vec3_ty = naga::TypeInner::Vector {
        size: naga::VectorSize::Tri,
        scalar: naga::Scalar::F32,
    };
    assert_eq!(
        sig("colormap"),
        (vec![u32_ty.clone(), f32_ty.clone()], Some(vec3_ty))
    );
    assert_eq!(
        sig("normalise"),
        (
            vec![f32_ty.clone(), f32_ty.clone(), f32_ty.clone(), u32_ty],
            Some(f32_ty)
        )
    );
}

/// The seven `vec3<f32>(r, g, b)` literals in the body of WGSL function `name`, in order.
fn wgsl_coefficients(src: &str, name: &str) -> Vec<[f64; 3]> {
    let start = src
        .find(&format!("fn {name}("))
        .unwrap_or_else(|| panic!("fn {name} not in the WGSL"));
    let body = &src[start..];
    let body = &body[..body.find("return").expect("return")];
    let mut out = Vec::new();
    let mut rest = body;
    while let Some(i) = rest.find("vec3<f32>(") {
        rest = &rest[i + "vec3<f32>(".len()..];
        let end = rest.find(')').unwrap();
        let nums: Vec<f64> = rest[..end]
            .split(',')
            .map(|s| {
                s.trim()
                    .parse()
                    .unwrap_or_else(|_| panic!("bad literal {s:?}"))
            })
            .collect();
        assert_eq!(nums.len(), 3, "{name}: {:?}", &rest[..end]);
        out.push([nums[0], nums[1], nums[2]]);
        rest = &rest[end..];
    }
    out
}

#[test]
fn wgsl_and_rust_coefficients_agree() {
    for (name, rust) in [
        ("colormap_viridis", &colormap::VIRIDIS),
        ("colormap_inferno", &colormap::INFERNO),
    ] {
        let wgsl = wgsl_coefficients(colormap::WGSL, name);
        assert_eq!(wgsl.len(), 7, "{name}: c0..c6");
        assert_eq!(&wgsl[..], &rust[..], "{name}");
    }
    assert_eq!(ColourMap::Viridis.coefficients(), &colormap::VIRIDIS);
    assert_eq!(ColourMap::Inferno.coefficients(), &colormap::INFERNO);
    assert_eq!(ColourMap::Viridis.shader_index(), 0);
    assert_eq!(ColourMap::Inferno.shader_index(), 1);
    // The shader's Horner form and clamps are the ones eval uses.
    assert_eq!(
        colormap::WGSL
            .matches("return c0 + t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * (c5 + t * c6)))));")
            .count(),
        2
    );
}

// ---------------------------------------------------------------------------------------------
// Text and figure furniture
// ---------------------------------------------------------------------------------------------

#[test]
fn text_draws_ink_only_inside_its_box() {
    for (s, px) in [
        ("Angle of repose 31.2°", 20.0),
        ("jgpqy|ÅÉ", 16.0),
        ("t = 1.23e-4 s", 12.0),
    ] {
        let (w, h) = labels::text_size(s, px);
        let mut img = Rgba::new(w + 40, h + 40, WHITE);
        labels::draw_text(&mut img, 20, 20, px, [0, 0, 0, 255], s);
        let total = count(&img, 0, 0, img.width, img.height, is_ink);
        let inside = count(&img, 20, 20, 20 + w, 20 + h, is_ink);
        let dark = count(&img, 20, 20, 20 + w, 20 + h, |c| c[0] < 128);
        assert!(dark > 0, "{s:?}: no dark pixels");
        assert!(inside > (w * h) as usize / 20, "{s:?}: {inside} ink pixels");
        assert_eq!(total, inside, "{s:?}: ink outside {w}x{h} box");
        // Only grey levels of the colour: antialiasing blends black over white.
        for y in 0..img.height {
            for x in 0..img.width {
                let c = img.get(x, y);
                assert!(c[0] == c[1] && c[1] == c[2] && c[3] == 255);
            }
        }
    }
    // Clipped at the edges without panicking.
    let mut img = Rgba::new(10, 10, WHITE);
    labels::draw_text(&mut img, -5, -5, 30.0, [0, 0, 0, 255], "WW");
    labels::draw_text(&mut img, 8, 8, 30.0, [0, 0, 0, 255], "WW");
    assert!(count(&img, 0, 0, 10, 10, is_ink) > 0);
}

#[test]
fn text_size_grows_with_size_and_length() {
    let (w12, h12) = labels::text_size("normal force", 12.0);
    let (w24, h24) = labels::text_size("normal force", 24.0);
    let (w_long, h_long) = labels::text_size("normal force (N)", 12.0);
    assert!(w24 > w12 * 19 / 10 && w24 < w12 * 21 / 10, "{w12} {w24}");
    assert!(h24 > h12 * 19 / 10, "{h12} {h24}");
    assert!(w_long > w12);
    assert_eq!(h_long, h12);
    assert_eq!(h12, 12);
    assert_eq!(labels::text_size("", 12.0), (0, 12));
    assert!(labels::text_size("W", 12.0).0 > labels::text_size("i", 12.0).0);
    assert_eq!(labels::label_px(100), 12.0);
    assert_eq!(labels::label_px(1080), 27.0);
}

#[test]
fn colour_bar_ends_match_the_map_and_labels_have_ink() {
    for (map, log, min, max) in [
        (ColourMap::Viridis, false, 0.0, 2.5),
        (ColourMap::Inferno, true, 1e-3, 10.0),
    ] {
        let mut img = Rgba::new(400, 480, WHITE); // label_px = 12
        let (x, y, w, h) = (60, 80, 24u32, 300u32);
        labels::colour_bar(&mut img, x, y, w, h, map, min, max, log, "normal force (N)");
        let (xu, yu) = (x as u32, y as u32);
        let close = |a: [u8; 4], b: [u8; 4]| (0..3).all(|k| a[k].abs_diff(b[k]) <= 1);
        let top = colormap::to_u8(map.eval(1.0));
        let bottom = colormap::to_u8(map.eval(0.0));
        let middle = colormap::to_u8(map.eval(0.5));
        for xi in xu + 1..xu + w - 1 {
            assert!(close(img.get(xi, yu + 1), top), "{map:?} top");
            assert!(close(img.get(xi, yu + h - 2), bottom), "{map:?} bottom");
        }
        let mid_px = img.get(xu + w / 2, yu + h / 2);
        assert!(
            (0..3).all(|k| mid_px[k].abs_diff(middle[k]) <= 3),
            "{map:?} middle {mid_px:?} vs {middle:?}"
        );
        // Black 1-px frame all round.
        for xi in xu..xu + w {
            assert_eq!(img.get(xi, yu), [0, 0, 0, 255]);
            assert_eq!(img.get(xi, yu + h - 1), [0, 0, 0, 255]);
        }
        for yi in yu..yu + h {
            assert_eq!(img.get(xu, yi), [0, 0, 0, 255]);
            assert_eq!(img.get(xu + w - 1, yi), [0, 0, 0, 255]);
        }
        // Tick labels to the right near the top, middle and bottom; the label above.
        let right = xu + w + 4;
        let dark = |c: [u8; 4]| c[0] < 128;
        assert!(
            count(&img, right, yu - 8, 400, yu + 8, dark) > 10,
            "max label"
        );
        assert!(count(&img, right, yu + h / 2 - 8, 400, yu + h / 2 + 8, dark) > 10);
        assert!(count(&img, right, yu + h - 10, 400, yu + h + 8, dark) > 10);
        assert!(count(&img, xu, 0, 400, yu, dark) > 30, "bar label above");
        // Between the ticks it is blank.
        assert_eq!(
            count(&img, xu + w, yu + 30, 400, yu + h / 2 - 30, is_ink),
            0
        );
        // Nothing left of the bar or far below.
        assert_eq!(count(&img, 0, 0, xu, 480, is_ink), 0);
        assert_eq!(count(&img, 0, yu + h + 10, 400, 480, is_ink), 0);
    }
}

#[test]
fn scale_bar_picks_nice_lengths() {
    assert_eq!(labels::nice_scale_length(1e-4, 150), Some(0.01));
    assert_eq!(labels::nice_scale_length(1e-4, 250), Some(0.02));
    assert_eq!(
        labels::nice_scale_length(1e-4, 1000),
        Some(0.1),
        "exact decade"
    );
    assert_eq!(labels::nice_scale_length(1e-4, 999), Some(0.05));
    assert_eq!(labels::nice_scale_length(0.01, 100), Some(1.0));
    assert_eq!(labels::nice_scale_length(0.0, 100), None);
    assert_eq!(labels::nice_scale_length(1e-4, 0), None);
    assert_eq!(labels::scale_label(0.01), "10 mm");
    assert_eq!(labels::scale_label(0.0005), "0.5 mm");
    assert_eq!(labels::scale_label(2.0), "2 m");

    for (max_px, want, want_px) in [(150u32, 0.01, 100u32), (250, 0.02, 200)] {
        let mut img = Rgba::new(400, 200, WHITE);
        let (x, yb) = (30, 180);
        let got = labels::scale_bar(&mut img, x, yb, 1e-4, max_px);
        assert_eq!(got, Some(want));
        // The bottom row is exactly the bar.
        let row = yb as u32 - 1;
        assert_eq!(
            count(&img, 0, row, 400, row + 1, |c| c == labels::INK),
            want_px as usize
        );
        assert_eq!(img.get(x as u32, row), labels::INK);
        assert_eq!(img.get(x as u32 + want_px - 1, row), labels::INK);
        assert_eq!(img.get(x as u32 + want_px, row), WHITE);
        // Label ink above the bar, nothing below it.
        assert!(
            count(&img, x as u32, 100, x as u32 + want_px, row - 5, |c| c[0]
                < 128)
                > 20
        );
        assert_eq!(count(&img, 0, yb as u32, 400, 200, is_ink), 0);
    }
    // The label reads "10 mm": same ink as drawing the text alone at the same place.
    let mut a = Rgba::new(400, 200, WHITE);
    labels::scale_bar(&mut a, 30, 180, 1e-4, 150);
    let (tw, th) = labels::text_size("10 mm", labels::label_px(200));
    let mut b = Rgba::new(400, 200, WHITE);
    let thick = 2; // max(2, 12 / 5)
    labels::draw_text(
        &mut b,
        30 + (100 - tw as i32) / 2,
        180 - 2 * thick - 3 - th as i32,
        labels::label_px(200),
        labels::INK,
        "10 mm",
    );
    let (top, bottom) = (180 - 2 * thick - 3 - th as i32, 180 - 2 * thick - 3);
    for y in top.max(0) as u32..bottom as u32 {
        for x in 0..400 {
            assert_eq!(a.get(x, y), b.get(x, y), "label pixel ({x}, {y})");
        }
    }
    let mut none = Rgba::new(50, 50, WHITE);
    assert_eq!(labels::scale_bar(&mut none, 0, 49, -1.0, 40), None);
    assert_eq!(count(&none, 0, 0, 50, 50, is_ink), 0);
}

#[test]
fn caption_sits_in_the_top_left_corner() {
    let mut img = Rgba::new(640, 480, WHITE);
    let lines = vec![
        "sand, 5000 grains".to_string(),
        "angle of repose 31.2°".to_string(),
    ];
    labels::caption(&mut img, &lines);
    let px = labels::label_px(480);
    let (w0, _) = labels::text_size(&lines[0], px);
    let (w1, _) = labels::text_size(&lines[1], px);
    let margin = 6; // px / 2
    let pitch = 14; // 1.2 px
    let box_w = margin + w0.max(w1) + 1;
    let box_h = margin + pitch + 12 + 1;
    assert!(
        count(&img, 0, 0, box_w, margin + 12, |c| c[0] < 128) > 20,
        "line 1"
    );
    assert!(
        count(&img, 0, margin + pitch, box_w, box_h, |c| c[0] < 128) > 20,
        "line 2"
    );
    assert_eq!(
        count(&img, 0, 0, img.width, img.height, is_ink),
        count(&img, 0, 0, box_w, box_h, is_ink)
    );
    assert_eq!(count(&img, 0, 0, margin, 480, is_ink), 0, "left margin");
    assert_eq!(count(&img, 0, 0, 640, margin, is_ink), 0, "top margin");
    // Dark grey, never black.
    let darkest = img.data.chunks(4).map(|c| c[0]).min().unwrap();
    assert!(
        darkest >= labels::CAPTION[0] && darkest < 100,
        "darkest {darkest}"
    );
}

#[test]
fn format_value_cases() {
    use labels::format_value as f;
    for (v, want) in [
        (0.0, "0"),
        (-0.0, "0"),
        (1.0, "1"),
        (-2.5, "-2.5"),
        (123.456, "123"),
        (1234.5, "1230"),
        (9999.0, "1e4"),
        (999.4, "999"),
        (999.6, "1000"),
        (-1234.0, "-1230"),
        (9999.7, "1e4"),
        (12345.0, "1.23e4"),
        (1.5e6, "1.5e6"),
        (0.0123, "0.0123"),
        (0.01, "0.01"),
        (0.0099996, "0.01"),
        (0.009, "9e-3"),
        (1.234e-4, "1.23e-4"),
        (-1.236e-4, "-1.24e-4"),
        (0.5, "0.5"),
        (4.56789, "4.57"),
        (2.0 / 3.0, "0.667"),
        (f64::INFINITY, "inf"),
        (f64::NAN, "NaN"),
    ] {
        assert_eq!(f(v), want, "format_value({v})");
    }
}

#[test]
fn composed_figure_is_reproducible_and_self_golden() {
    // A whole figure with every piece of furniture, drawn twice: identical pixels, and the
    // golden machinery accepts it against its own stored copy.
    let draw = || {
        let mut img = Rgba::new(320, 240, WHITE);
        labels::caption(&mut img, &["heap, t = 1.5 s".to_string()]);
        labels::colour_bar(
            &mut img,
            250,
            40,
            16,
            160,
            ColourMap::Viridis,
            0.0,
            0.05,
            false,
            "speed (m/s)",
        );
        labels::scale_bar(&mut img, 20, 230, 2e-4, 120);
        img
    };
    let a = draw();
    let b = draw();
    assert_eq!(a, b);
    let dir = tempfile::tempdir().unwrap();
    let golden = dir.path().join("figure.png");
    canvas::check_golden_with(&a, &golden, 0, 0.0, true).unwrap();
    let d = canvas::check_golden_with(&b, &golden, 0, 0.0, false).unwrap();
    assert_eq!((d.over, d.max), (0, 0));
}
