//! The study's charts: each writes a WIDTH x HEIGHT PNG whose pixels show the data where the
//! fixed layout says they should be.

use std::path::Path;

use repose::image::colormap::{to_u8, ColourMap};
use repose::study::charts::{
    bar_chart, contour_layout, contour_pair, legend_corner, map_range, xy_chart, xy_plot_rect,
    xy_ranges, Corner, PlotRect, Series, Style, HEIGHT, PALETTE, WIDTH,
};

mod common;
use common::files::dir_names;

/// A decoded chart: RGB pixels, top row first.
struct Img {
    w: u32,
    h: u32,
    rgba: Vec<u8>,
}

impl Img {
    fn px(&self, x: i32, y: i32) -> [u8; 3] {
        assert!(x >= 0 && y >= 0 && (x as u32) < self.w && (y as u32) < self.h);
        let i = (y as usize * self.w as usize + x as usize) * 4;
        [self.rgba[i], self.rgba[i + 1], self.rgba[i + 2]]
    }

    /// Whether a pixel within `r` (Chebyshev) of (`x`, `y`) is within `tol` of `c`.
    fn near(&self, x: f64, y: f64, r: i32, c: [u8; 3], tol: u8) -> bool {
        let (x, y) = (x.round() as i32, y.round() as i32);
        (-r..=r).any(|dy| (-r..=r).any(|dx| close(self.px(x + dx, y + dy), c, tol)))
    }

    /// Pixels within `tol` of `c` in columns `x0..x1`, rows `y0..y1`.
    fn count(&self, (x0, x1): (i32, i32), (y0, y1): (i32, i32), c: [u8; 3], tol: u8) -> usize {
        (y0..y1)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| close(self.px(x, y), c, tol))
            .count()
    }
}

fn close(a: [u8; 3], b: [u8; 3], tol: u8) -> bool {
    a.iter().zip(b).all(|(&p, q)| p.abs_diff(q) <= tol)
}

/// Decode with the png crate; asserts an 8-bit RGBA image of WIDTH x HEIGHT. With
/// `REPOSE_CHARTS_KEEP=DIR` set, a copy of the chart is left in DIR to look at.
fn decode(path: &Path) -> Img {
    if let Some(keep) = std::env::var_os("REPOSE_CHARTS_KEEP") {
        let keep = Path::new(&keep);
        std::fs::create_dir_all(keep).unwrap();
        std::fs::copy(path, keep.join(path.file_name().unwrap())).unwrap();
    }
    let dec = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(
        (info.width, info.height),
        (WIDTH, HEIGHT),
        "{}",
        path.display()
    );
    assert_eq!(info.color_type, png::ColorType::Rgba);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    buf.truncate(info.buffer_size());
    Img {
        w: info.width,
        h: info.height,
        rgba: buf,
    }
}

/// Pixel position of data (`x`, `y`) in plot rect `r` with axis ranges `xr`, `yr`.
fn at(r: PlotRect, xr: (f64, f64), yr: (f64, f64), x: f64, y: f64) -> (f64, f64) {
    (
        map_range(x, xr.0, xr.1, r.x0, r.x1 - 1),
        map_range(y, yr.0, yr.1, r.y1 - 1, r.y0),
    )
}

/// At `(fx, fy)` fractions of `r` (fy upwards from the bottom).
fn frac(r: PlotRect, fx: f64, fy: f64) -> (i32, i32) {
    let (x, y) = at(r, (0.0, 1.0), (0.0, 1.0), fx, fy);
    (x.round() as i32, y.round() as i32)
}

const BLUE: [u8; 3] = PALETTE[0];
const ORANGE: [u8; 3] = PALETTE[1];
const RED: [u8; 3] = PALETTE[3];

#[test]
fn xy_chart_draws_series_where_the_data_lie() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("xy.png");
    let series = vec![
        Series {
            label: "mean ± sd".into(),
            style: Style::ErrorBars,
            points: vec![(1.0, 3.0, 1.0), (5.0, 3.0, 1.0), (8.0, 3.0, 1.0)],
        },
        Series {
            label: "seeds".into(),
            style: Style::Dots,
            points: vec![(1.0, 6.0, 0.0), (9.0, 6.0, 0.0), (f64::NAN, 1.0, 0.0)],
        },
        Series {
            label: String::new(),
            style: Style::DashedLine,
            points: vec![(0.0, 9.0, 0.0), (10.0, 9.0, 0.0)],
        },
        Series {
            label: "trend".into(),
            style: Style::Line,
            points: (0..=10).map(|i| (i as f64, i as f64, 0.0)).collect(),
        },
    ];
    xy_chart(&path, "Rising", "x (mm)", "angle (deg)", &series, false).unwrap();
    assert_eq!(dir_names(dir.path()), vec!["xy.png"], "no temporary left");
    let img = decode(&path);

    // x: 0..10 with 5% margins; y from 0 (min 0 < 40% of max 10) to 10 + 5%.
    let (xr, yr) = xy_ranges(&series, false).unwrap();
    assert!(
        (xr.0 + 0.5).abs() < 1e-12 && (xr.1 - 10.5).abs() < 1e-12,
        "{xr:?}"
    );
    assert!(yr.0 == 0.0 && (yr.1 - 10.5).abs() < 1e-12, "{yr:?}");
    let r = xy_plot_rect();
    let p = |x: f64, y: f64| at(r, xr, yr, x, y);

    // The red trend passes through (x, x) and nowhere near the lower right.
    for x in [0.5, 2.5, 4.5, 6.5, 9.5] {
        let (px, py) = p(x, x);
        assert!(img.near(px, py, 2, RED, 40), "red line at ({x}, {x})");
    }
    for (x, y) in [(8.0, 2.0), (9.5, 5.0), (6.0, 1.0)] {
        let (px, py) = p(x, y);
        assert!(!img.near(px, py, 4, RED, 60), "no red at ({x}, {y})");
    }
    // Blue error bars: dots at the means, caps at mean +- sd, nothing well above.
    for x in [1.0, 5.0, 8.0] {
        for y in [2.0, 3.0, 4.0] {
            let (px, py) = p(x, y);
            assert!(img.near(px, py, 1, BLUE, 40), "blue at ({x}, {y})");
        }
        let (px, py) = p(x, 5.5);
        assert!(
            !img.near(px, py, 3, BLUE, 60),
            "no blue above the bar at x = {x}"
        );
    }
    // Orange seed dots.
    for x in [1.0, 9.0] {
        let (px, py) = p(x, 6.0);
        assert!(img.near(px, py, 1, ORANGE, 40), "orange dot at x = {x}");
    }
    // The legend, in the lower right (the one corner its box leaves the data clear: the
    // unlabelled dashed line runs along the top, the trend and the bars through the lower
    // left), shows the red trend swatch; the upper left, where it used to go, has none.
    assert!(
        img.count((r.x1 - 220, r.x1), (r.y1 - 110, r.y1), RED, 40) > 10,
        "legend"
    );
    assert!(
        img.count((r.x0, r.x0 + 150), (r.y0, r.y0 + 90), RED, 40) == 0,
        "no legend in the upper left"
    );
    // A title in the strip above the plot: dark glyph pixels.
    assert!(
        img.count((0, WIDTH as i32), (0, r.y0 - 12), [0, 0, 0], 80) > 50,
        "title"
    );
}

#[test]
fn xy_chart_log_x_maps_decades_and_rejects_non_positive_x() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("log.png");
    let series = vec![Series {
        label: "a".into(),
        style: Style::Dots,
        points: vec![(1.0, 1.0, 0.0), (10.0, 2.0, 0.0), (1000.0, 4.0, 0.0)],
    }];
    xy_chart(&path, "Log", "k (N/m)", "y", &series, true).unwrap();
    let img = decode(&path);
    let (xr, yr) = xy_ranges(&series, true).unwrap();
    // 3 decades plus 5% of them either side.
    assert!((xr.0.log10() + 0.15).abs() < 1e-9 && (xr.1.log10() - 3.15).abs() < 1e-9);
    // y: min 1 is below 40% of 4, so from 0.
    assert_eq!(yr.0, 0.0);
    let r = xy_plot_rect();
    let (lx, ly) = (xr.0.log10(), xr.1.log10());
    for &(x, y, _) in &series[0].points {
        let px = map_range(x.log10(), lx, ly, r.x0, r.x1 - 1);
        let py = map_range(y, yr.0, yr.1, r.y1 - 1, r.y0);
        assert!(img.near(px, py, 1, BLUE, 40), "dot at ({x}, {y})");
        // Linear placement would put x = 10 near the left edge instead.
    }
    let lin = map_range(10.0, xr.0, xr.1, r.x0, r.x1 - 1);
    let py = map_range(2.0, yr.0, yr.1, r.y1 - 1, r.y0);
    assert!(
        !img.near(lin, py, 2, BLUE, 40),
        "not at the linear position"
    );

    for bad in [0.0, -3.0] {
        let p2 = dir.path().join("bad.png");
        let s = vec![Series {
            label: "bad".into(),
            style: Style::Line,
            points: vec![(bad, 1.0, 0.0), (2.0, 3.0, 0.0)],
        }];
        let err = xy_chart(&p2, "t", "x", "y", &s, true).unwrap_err();
        let msg = format!("{err:#}");
        assert!(msg.contains("x > 0") && msg.contains("bad.png"), "{msg}");
        assert!(xy_ranges(&s, true).is_err());
        // The same data plot fine on a linear axis.
        assert!(xy_ranges(&s, false).is_ok());
    }
    assert_eq!(
        dir_names(dir.path()),
        vec!["log.png"],
        "nothing else written"
    );
}

#[test]
fn contour_pair_colours_bands_by_value_on_both_panels() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("contour.png");
    // Left: a gradient along x; right: along y. Both scaled to 0..1 over the ranges.
    let f = |x: f64, _y: f64| x / 2.0;
    let g = |_x: f64, y: f64| (y - 10.0) / 10.0;
    // Levels out of order: the chart sorts them (10 bands of 0.1).
    let mut levels: Vec<f64> = (0..=10).map(|k| k as f64 / 10.0).collect();
    levels.reverse();
    let point = (1.0, 12.0); // x fraction 0.5, y fraction 0.2
    contour_pair(
        &path,
        ["ours", "study"],
        [&f, &g],
        (0.0, 2.0),
        (10.0, 20.0),
        "x",
        "y",
        "z (-)",
        &levels,
        &[point, (5.0, 15.0)],
    )
    .unwrap();
    assert_eq!(
        dir_names(dir.path()),
        vec!["contour.png"],
        "no temporary left"
    );
    let img = decode(&path);
    let lay = contour_layout();
    let [left, right] = lay.panels;
    assert!(
        left.x1 <= right.x0 && right.x1 <= lay.colour_bar.x0,
        "{lay:?}"
    );
    let band = |k: usize| {
        let c = to_u8(ColourMap::Viridis.eval(k as f64 / 9.0));
        [c[0], c[1], c[2]]
    };
    // Fractions inside bands 2, 5 and 8 (away from the band edges at multiples of 0.1).
    let fr = [(0.25, 2), (0.55, 5), (0.85, 8)];
    let across = [0.35, 0.65, 0.92];
    for &(t, k) in &fr {
        for &s in &across {
            // Left panel: colour set by the x fraction only.
            let (x, y) = frac(left, t, s);
            assert!(close(img.px(x, y), band(k), 1), "left ({t}, {s})");
            // Right panel: by the y fraction only.
            let (x, y) = frac(right, s, t);
            assert!(close(img.px(x, y), band(k), 1), "right ({s}, {t})");
        }
    }
    // Distinct bands differ visibly.
    assert!(!close(band(2), band(5), 20) && !close(band(5), band(8), 20));
    // Below the first level / above the last: the end colours (x = 0 and 1 at the edges).
    let (x, y) = frac(left, 0.01, 0.5);
    assert!(close(img.px(x, y), band(0), 1));
    let (x, y) = frac(left, 0.99, 0.5);
    assert!(close(img.px(x, y), band(9), 1));

    // A dark band edge where x crosses 0.5 (between bands 4 and 5) on the left panel.
    let (x, y) = frac(left, 0.5, 0.6);
    let dark = (x - 2..=x + 2).any(|x| img.px(x, y).iter().map(|&c| c as u32).sum::<u32>() < 200);
    assert!(dark, "band edge near x = 0.5");
    // ...and none in the middle of a band.
    let (x, y) = frac(left, 0.55, 0.6);
    assert!((x - 3..=x + 3).all(|x| close(img.px(x, y), band(5), 1)));

    // The sampled point: a dark dot with a white rim on both panels.
    for r in [left, right] {
        // Where the chart puts it: columns round down, rows up (towards the axes' low ends).
        let (x, y) = at(r, (0.0, 1.0), (0.0, 1.0), 0.5, 0.2);
        let (x, y) = ((x + 1e-3).floor() as i32, (y - 1e-3).ceil() as i32);
        assert!(img.px(x, y).iter().all(|&c| c < 50), "dot centre");
        let rim = [(x + 4, y), (x - 4, y), (x, y + 4), (x, y - 4)];
        assert!(
            rim.iter()
                .all(|&(a, b)| img.px(a, b).iter().all(|&c| c > 200)),
            "rim"
        );
    }

    // The colour bar: lowest band at the bottom, highest at the top.
    let cb = lay.colour_bar;
    let cx = (cb.x0 + cb.x1) / 2;
    assert!(close(img.px(cx, cb.y1 - 3), band(0), 1));
    assert!(close(img.px(cx, cb.y0 + 3), band(9), 1));
    assert!(close(img.px(cx, (cb.y0 + cb.y1) / 2 + 10), band(4), 1));
    // Level labels to its right: dark glyph pixels.
    assert!(
        img.count(
            (cb.x1 + 6, WIDTH as i32),
            (cb.y0 - 8, cb.y1 + 8),
            [0, 0, 0],
            80
        ) > 50
    );

    // Fewer than two distinct levels is an error naming the file.
    let bad = dir.path().join("bad.png");
    let err = contour_pair(
        &bad,
        ["a", "b"],
        [&f, &g],
        (0.0, 2.0),
        (10.0, 20.0),
        "x",
        "y",
        "z",
        &[0.5, 0.5],
        &[],
    )
    .unwrap_err();
    assert!(format!("{err:#}").contains("bad.png"), "{err:#}");
    assert_eq!(dir_names(dir.path()), vec!["contour.png"]);
}

#[test]
fn bar_chart_bar_areas_follow_values_and_nan_bars_are_absent() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bars.png");
    let cats = vec!["low k".to_string(), "high k".to_string()];
    let series = vec![
        ("A".to_string(), vec![(10.0, 1.0), (5.0, 0.5)]),
        ("B".to_string(), vec![(8.0, 0.0), (f64::NAN, 0.0)]),
    ];
    bar_chart(&path, "Bars", "angle (deg)", &cats, &series).unwrap();
    assert_eq!(dir_names(dir.path()), vec!["bars.png"], "no temporary left");
    let img = decode(&path);
    let r = xy_plot_rect();
    let mid = (r.x0 + r.x1) / 2;
    // Rows below the legend: the lower 60% of the plot.
    let rows = (r.y1 - (r.y1 - r.y0) * 6 / 10, r.y1);
    let a_left = img.count((r.x0, mid), rows, BLUE, 2);
    let a_right = img.count((mid, r.x1), rows, BLUE, 2);
    let b_left = img.count((r.x0, mid), rows, ORANGE, 2);
    let b_right = img.count((mid, r.x1), rows, ORANGE, 2);
    assert!(a_right > 500, "short bar drawn: {a_right}");
    assert!(
        a_left > a_right + 500,
        "taller bar larger: {a_left} vs {a_right}"
    );
    assert!(b_left > 500, "B's bar in the first group: {b_left}");
    assert_eq!(b_right, 0, "B's NaN bar is absent");
    // Whole plot area: the value 10 bar is about twice the value 5 bar (legend swatches aside).
    let full = (r.y0, r.y1);
    let ratio =
        img.count((r.x0, mid), full, BLUE, 2) as f64 / img.count((mid, r.x1), full, BLUE, 2) as f64;
    assert!((1.7..2.4).contains(&ratio), "area ratio {ratio}");
    // The legend shows both series, top-left.
    assert!(
        img.count((r.x0, mid), (r.y0, r.y0 + 90), ORANGE, 2) > 50,
        "legend"
    );
    // Whisker: dark pixels just above the first bar's top (10 + 1 sd).
    let cx = at(r, (-0.5, 1.5), (0.0, 1.0), -0.2, 0.0).0.round() as i32;
    let dark = img.count((cx - 8, cx + 9), (r.y0 + 70, rows.0), [40, 40, 40], 3);
    assert!(dark > 10, "error whisker: {dark}");

    // Mismatched lengths are an error.
    let bad = vec![("A".to_string(), vec![(1.0, 0.0)])];
    assert!(bar_chart(&dir.path().join("b.png"), "t", "y", &cats, &bad).is_err());
    assert_eq!(dir_names(dir.path()), vec!["bars.png"]);
}

#[test]
fn writing_into_a_missing_folder_errors_naming_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no_such_folder");
    let s = vec![Series {
        label: "s".into(),
        style: Style::Line,
        points: vec![(0.0, 1.0, 0.0), (1.0, 2.0, 0.0)],
    }];
    let f = |x: f64, _: f64| x;
    let checks: Vec<(String, anyhow::Error)> = vec![
        ("xy.png".into(), {
            let p = missing.join("xy.png");
            xy_chart(&p, "t", "x", "y", &s, false).unwrap_err()
        }),
        ("contour.png".into(), {
            let p = missing.join("contour.png");
            contour_pair(
                &p,
                ["a", "b"],
                [&f, &f],
                (0.0, 1.0),
                (0.0, 1.0),
                "x",
                "y",
                "z",
                &[0.0, 0.5, 1.0],
                &[],
            )
            .unwrap_err()
        }),
        ("bars.png".into(), {
            let p = missing.join("bars.png");
            let series = vec![("a".to_string(), vec![(1.0, 0.0)])];
            bar_chart(&p, "t", "y", &["c".to_string()], &series).unwrap_err()
        }),
    ];
    for (name, err) in checks {
        let msg = format!("{err:#}");
        let want = missing.join(&name).display().to_string();
        assert!(msg.contains(&want), "{name}: {msg}");
    }
    assert!(!missing.exists());
    assert!(dir_names(dir.path()).is_empty(), "nothing written");
}

/// The legend goes to the first corner (upper left, then clockwise) whose legend box covers
/// the fewest data: a point in the upper left (the 40 mm heap of base-diameter-scaled once hid under the
/// legend) moves it, and with only the lower right clear it goes there.
#[test]
fn legend_takes_the_emptiest_corner() {
    // Values 0..100 on both axes onto a 1000 x 1000 pixel plot, y upwards.
    let to_px = |x: f64, y: f64| ((10.0 * x) as i32, (10.0 * (100.0 - y)) as i32);
    let range = (0..1000, 0..1000);
    let s = |points: Vec<(f64, f64, f64)>| Series {
        label: "s".into(),
        style: Style::ErrorBars,
        points,
    };
    let line = Series {
        label: String::new(),
        style: Style::Line,
        points: vec![(0.0, 97.0, 0.0), (100.0, 97.0, 0.0)],
    };
    let cases = [
        (
            "nothing in a corner",
            vec![s(vec![(50.0, 50.0, 0.0)])],
            Corner::UpperLeft,
        ),
        (
            "a bar in the upper left",
            vec![s(vec![(5.0, 95.0, 1.0), (50.0, 50.0, 0.0)])],
            Corner::UpperRight,
        ),
        (
            "all but the lower right",
            vec![s(vec![
                (3.0, 97.0, 0.0),
                (95.0, 97.0, 0.0),
                (3.0, 3.0, 0.0),
            ])],
            Corner::LowerRight,
        ),
        // An error bar's ends count, and so does a line crossing a corner's box.
        (
            "a long bar on the left",
            vec![s(vec![(5.0, 50.0, 45.0), (95.0, 95.0, 0.0)])],
            Corner::LowerRight,
        ),
        (
            "a line along the top",
            vec![s(vec![(50.0, 50.0, 0.0)]), line],
            Corner::LowerRight,
        ),
    ];
    for (what, series, want) in cases {
        assert_eq!(legend_corner(&series, to_px, range.clone()), want, "{what}");
    }
}
