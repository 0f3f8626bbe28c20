//! Charts for the study report: x-y charts (mean +- sd with error bars, trend lines, per-seed
//! dots), pairs of filled-contour panels (our fitted surface beside the study's) and grouped bar
//! charts, drawn with `plotters` into an in-memory RGB buffer and written as 8-bit RGBA sRGB
//! PNGs of [`WIDTH`] x [`HEIGHT`] pixels through [`canvas::write_png`] (temporary file, then
//! rename: a chart is written whole or not at all).
//!
//! Conventions: all values are in the caller's units (the charts only scale them); pixel
//! coordinates are image pixels with `x` to the right and `y` downwards, origin top-left. The
//! layout is fixed (it does not depend on the text drawn), so the plot rectangles are known in
//! advance: [`xy_plot_rect`] (x-y and bar charts) and [`contour_layout`]; a value maps to pixels
//! linearly, see [`map_range`]. All text uses the bundled DejaVu Sans, registered with
//! `plotters` as family "sans-serif": titles 22 px, axis descriptions, legends and category
//! names 16 px, tick labels 14 px. Series take their colours from [`PALETTE`] in order.

use std::path::Path;
use std::sync::OnceLock;

use anyhow::{anyhow, bail, ensure, Context};
use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::render::canvas::{self, Rgba};
use crate::render::colormap::{to_u8, ColourMap};

/// Width of every chart in pixels.
pub const WIDTH: u32 = 800;
/// Height of every chart in pixels.
pub const HEIGHT: u32 = 520;

/// Series colours (8-bit sRGB), used in order and repeated: dark blue, orange, green, red,
/// purple, teal, near-black, brown, pink, olive (a chart of up to five series uses the first
/// five; the tradeoff's error chart has ten).
pub const PALETTE: [[u8; 3]; 10] = [
    [31, 73, 160],
    [245, 130, 20],
    [40, 150, 60],
    [210, 35, 40],
    [140, 80, 180],
    [20, 160, 170],
    [40, 40, 40],
    [150, 95, 45],
    [225, 110, 190],
    [170, 170, 30],
];

/// How an x-y series is drawn.
#[derive(Clone, Debug)]
pub enum Style {
    /// A filled dot (radius 4 px) at each point with a vertical error bar of +- the half-error
    /// (2 px, with 10 px caps) where it is > 0; no connecting line. For means +- sd.
    ErrorBars,
    /// A solid 2 px line through the points in the given order (e.g. a trend).
    Line,
    /// Small filled dots (radius 3 px), no line (e.g. individual seeds).
    Dots,
    /// A dashed 2 px line through the points in the given order.
    DashedLine,
}

/// One x-y series. Points with a non-finite `x` or `y` are skipped; a non-finite half-error
/// counts as 0 and a negative one by its magnitude.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend text; an empty label leaves the series out of the legend.
    pub label: String,
    /// How the series is drawn.
    pub style: Style,
    /// (x, y, y half-error; 0 for none)
    pub points: Vec<(f64, f64, f64)>,
}

/// A rectangle of image pixels: `x0 <= x < x1`, `y0 <= y < y1`.
///
/// For a plot area, an axis range `lo..hi` maps `lo` to column `x0` and `hi` to column
/// `x1 - 1` (and, upwards, `lo` to row `y1 - 1` and `hi` to row `y0`); see [`map_range`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PlotRect {
    /// Left column (inclusive).
    pub x0: i32,
    /// Top row (inclusive).
    pub y0: i32,
    /// Right column (exclusive).
    pub x1: i32,
    /// Bottom row (exclusive).
    pub y1: i32,
}

/// Where the parts of a [`contour_pair`] chart lie.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ContourLayout {
    /// The plot areas of the left and right panels (the filled contours).
    pub panels: [PlotRect; 2],
    /// The colour bar: one equal-height segment per band, lowest band at the bottom.
    pub colour_bar: PlotRect,
}

/// `v` mapped linearly from the range `lo..hi` to `px_lo..px_hi` (pixels, fractional; no
/// clamping). With [`PlotRect`] `r` and an axis range `lo..hi`: the column of `x` is
/// `map_range(x, lo, hi, r.x0, r.x1 - 1)` and the row of `y` is
/// `map_range(y, lo, hi, r.y1 - 1, r.y0)`; on a log axis pass log10 of the value and range.
/// The charts round to whole pixels towards the axes' low ends: a value lands in column
/// `floor(c + 1e-3)` and row `ceil(r - 1e-3)` of the fractional `c`, `r` from here.
pub fn map_range(v: f64, lo: f64, hi: f64, px_lo: i32, px_hi: i32) -> f64 {
    px_lo as f64 + (v - lo) / (hi - lo) * (px_hi - px_lo) as f64
}

// Fixed layout of a single-plot chart (x-y and bar charts).
const TITLE_H: i32 = 40;
const MARGIN_TOP: i32 = 10;
const MARGIN_BOTTOM: i32 = 10;
const MARGIN_LEFT: i32 = 10;
const MARGIN_RIGHT: i32 = 20;
const Y_LABEL_AREA: i32 = 80;
const X_LABEL_AREA: i32 = 56;

// Fixed layout of the contour pair.
const CB_STRIP_W: i32 = 120;
const PANEL_W: i32 = (WIDTH as i32 - CB_STRIP_W) / 2;
const PANEL_MARGIN_LEFT: i32 = 8;
const PANEL_MARGIN_RIGHT: i32 = 14;
const PANEL_Y_LABEL_AREA: i32 = 70;
const CB_BAR_X: i32 = 2 * PANEL_W + 16;
const CB_BAR_W: i32 = 20;
/// Cells of the grid each contour panel is evaluated on, in x and in y.
const CONTOUR_CELLS: usize = 160;

const TITLE_PX: u32 = 22;
const LABEL_PX: u32 = 16;
const TICK_PX: u32 = 14;
const FONT: &str = "sans-serif";

/// The plot area of [`xy_chart`] and [`bar_chart`] (the same fixed layout).
pub fn xy_plot_rect() -> PlotRect {
    PlotRect {
        x0: MARGIN_LEFT + Y_LABEL_AREA,
        y0: TITLE_H + MARGIN_TOP,
        x1: WIDTH as i32 - MARGIN_RIGHT,
        y1: HEIGHT as i32 - MARGIN_BOTTOM - X_LABEL_AREA,
    }
}

/// The layout of [`contour_pair`]: two panels side by side, the colour bar at the right.
pub fn contour_layout() -> ContourLayout {
    let panel = |i: i32| PlotRect {
        x0: i * PANEL_W + PANEL_MARGIN_LEFT + PANEL_Y_LABEL_AREA,
        y0: TITLE_H + MARGIN_TOP,
        x1: (i + 1) * PANEL_W - PANEL_MARGIN_RIGHT,
        y1: HEIGHT as i32 - MARGIN_BOTTOM - X_LABEL_AREA,
    };
    let p = panel(0);
    ContourLayout {
        panels: [p, panel(1)],
        colour_bar: PlotRect {
            x0: CB_BAR_X,
            y0: p.y0,
            x1: CB_BAR_X + CB_BAR_W,
            y1: p.y1,
        },
    }
}

/// The axis ranges [`xy_chart`] uses for `series`, `((x_lo, x_hi), (y_lo, y_hi))` in data
/// units: the extent of the finite points (y including +- the half-errors) with 5% margins on
/// each side, or, on a log x axis, 5% of the extent in decades. The y range starts at 0 when
/// every lower end `y - err` is >= 0 and the smallest is below 40% of the largest upper end.
/// A single value is widened by 10% of its magnitude (at least 1) either way (half a decade on
/// a log axis). Errors when there is no finite point, or with `log_x` when an x is <= 0.
pub fn xy_ranges(series: &[Series], log_x: bool) -> anyhow::Result<((f64, f64), (f64, f64))> {
    let (mut xlo, mut xhi) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut ylo, mut yhi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for &(x, y, e) in &s.points {
            if log_x && x <= 0.0 {
                bail!(
                    "log x axis needs x > 0, but series '{}' has x = {x}",
                    s.label
                );
            }
            if !(x.is_finite() && y.is_finite()) {
                continue;
            }
            let e = half_error(e);
            let xv = if log_x { x.log10() } else { x };
            xlo = xlo.min(xv);
            xhi = xhi.max(xv);
            ylo = ylo.min(y - e);
            yhi = yhi.max(y + e);
        }
    }
    ensure!(
        xlo.is_finite(),
        "nothing to plot: no series has a finite point"
    );
    let (xlo, xhi) = padded(xlo, xhi, if log_x { Some(0.5) } else { None });
    let (xlo, xhi) = if log_x {
        (10f64.powf(xlo), 10f64.powf(xhi))
    } else {
        (xlo, xhi)
    };
    let y = if ylo >= 0.0 && ylo < 0.4 * yhi {
        (0.0, yhi * 1.05)
    } else {
        padded(ylo, yhi, None)
    };
    Ok(((xlo, xhi), y))
}

/// `lo..hi` with 5% margins; a degenerate range is first widened by `single` either way (by
/// default 10% of the magnitude, at least 1).
fn padded(lo: f64, hi: f64, single: Option<f64>) -> (f64, f64) {
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        let w = single.unwrap_or((lo.abs() * 0.1).max(1.0));
        (lo - w, hi + w)
    };
    let m = 0.05 * (hi - lo);
    (lo - m, hi + m)
}

fn half_error(e: f64) -> f64 {
    if e.is_finite() {
        e.abs()
    } else {
        0.0
    }
}

/// An x-y chart: mean +- sd with error bars, lines (e.g. the study's trend), dots (individual seeds). Axis ranges from the data with 5% margins (y from 0 when all y >= 0 and the min is below 40% of the max), legend top-left inside, title at the top. `log_x`: log10 x axis (all x > 0 required, else error).
///
/// The ranges are those of [`xy_ranges`], the plot area is [`xy_plot_rect`]; series `i` is
/// drawn in `PALETTE[i % PALETTE.len()]`, in order (later series on top). The legend lists the series with
/// non-empty labels. Errors (naming `path`) when there is nothing finite to plot, on a log axis
/// with an x <= 0, or when the PNG cannot be written.
pub fn xy_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log_x: bool,
) -> anyhow::Result<()> {
    let chart = || -> anyhow::Result<Rgba> {
        let ((xlo, xhi), (ylo, yhi)) = xy_ranges(series, log_x)?;
        render(|root| {
            let body = titled(root, title)?;
            let labels = XyText {
                x_label,
                y_label,
                y_range: (ylo, yhi),
                series,
            };
            if log_x {
                draw_xy(&body, (xlo..xhi).log_scale(), &labels)
            } else {
                draw_xy(&body, xlo..xhi, &labels)
            }
        })
    };
    let img = chart().with_context(|| format!("cannot draw chart {}", path.display()))?;
    write(path, &img)
}

struct XyText<'a> {
    x_label: &'a str,
    y_label: &'a str,
    y_range: (f64, f64),
    series: &'a [Series],
}

fn draw_xy<X>(body: &DrawingArea<BitMapBackend, Shift>, x_spec: X, t: &XyText) -> anyhow::Result<()>
where
    X: AsRangedCoord<Value = f64>,
    X::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let mut chart = single_chart(body)
        .build_cartesian_2d(x_spec, t.y_range.0..t.y_range.1)
        .map_err(plot_err)?;
    check_rect(chart.plotting_area(), xy_plot_rect())?;
    chart
        .configure_mesh()
        .x_desc(t.x_label)
        .y_desc(t.y_label)
        .x_label_formatter(&|v| fmt_num(*v))
        .y_label_formatter(&|v| fmt_num(*v))
        .x_labels(8)
        .y_labels(8)
        .label_style((FONT, TICK_PX))
        .axis_desc_style((FONT, LABEL_PX))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.04))
        .draw()
        .map_err(plot_err)?;

    let mut any_label = false;
    for (i, s) in t.series.iter().enumerate() {
        let colour = palette(i);
        let line = ShapeStyle {
            color: colour.to_rgba(),
            filled: false,
            stroke_width: 2,
        };
        let pts: Vec<(f64, f64, f64)> = s
            .points
            .iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .map(|&(x, y, e)| (x, y, half_error(e)))
            .collect();
        let xy = pts.iter().map(|&(x, y, _)| (x, y));
        let anno = match s.style {
            Style::Line => chart.draw_series(LineSeries::new(xy, line)),
            Style::DashedLine => chart.draw_series(DashedLineSeries::new(xy, 8, 5, line)),
            Style::Dots => chart.draw_series(xy.map(|p| Circle::new(p, 3, colour.filled()))),
            Style::ErrorBars => {
                chart
                    .draw_series(
                        pts.iter()
                            .filter(|p| p.2 > 0.0)
                            .map(|&(x, y, e)| PathElement::new(vec![(x, y - e), (x, y + e)], line)),
                    )
                    .map_err(plot_err)?;
                let cap = |x: f64, y: f64| {
                    EmptyElement::at((x, y)) + PathElement::new(vec![(-5, 0), (5, 0)], line)
                };
                chart
                    .draw_series(
                        pts.iter()
                            .filter(|p| p.2 > 0.0)
                            .flat_map(|&(x, y, e)| [cap(x, y - e), cap(x, y + e)]),
                    )
                    .map_err(plot_err)?;
                chart.draw_series(xy.map(|p| Circle::new(p, 4, colour.filled())))
            }
        }
        .map_err(plot_err)?;
        if s.label.is_empty() {
            continue;
        }
        any_label = true;
        anno.label(s.label.as_str());
        match s.style {
            Style::Line => anno.legend(move |(x, y)| {
                EmptyElement::at((x, y)) + PathElement::new(vec![(0, 0), (22, 0)], line)
            }),
            Style::DashedLine => anno.legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (8, 0)], line)
                    + PathElement::new(vec![(14, 0), (22, 0)], line)
            }),
            Style::Dots => anno.legend(move |(x, y)| {
                EmptyElement::at((x, y)) + Circle::new((11, 0), 3, colour.filled())
            }),
            Style::ErrorBars => anno.legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + Circle::new((11, 0), 4, colour.filled())
                    + PathElement::new(vec![(11, -7), (11, 7)], line)
            }),
        };
    }
    if any_label {
        let area = chart.plotting_area();
        let corner = legend_corner(
            t.series,
            |x, y| area.map_coordinate(&(x, y)),
            area.get_pixel_range(),
        );
        legend(&mut chart, corner.position())?;
    }
    Ok(())
}

/// A corner of the plot for the legend.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Corner {
    UpperLeft,
    UpperRight,
    LowerRight,
    LowerLeft,
}

impl Corner {
    fn position(self) -> SeriesLabelPosition {
        match self {
            Corner::UpperLeft => SeriesLabelPosition::UpperLeft,
            Corner::UpperRight => SeriesLabelPosition::UpperRight,
            Corner::LowerRight => SeriesLabelPosition::LowerRight,
            Corner::LowerLeft => SeriesLabelPosition::LowerLeft,
        }
    }
}

/// The legend's corner: of the four (upper left first, then clockwise), the first where the
/// legend's box (its size estimated from the labels: 16 px text about 9 px a character, a
/// 30 px swatch, 25 px a row, 10 px margins) covers the fewest data: points, error-bar ends
/// and lines sampled every 4 px, so the legend hides no data where it can help it. `to_px`
/// maps a value to pixels; `range` is the plot's pixel range (x, y).
pub fn legend_corner(
    series: &[Series],
    to_px: impl Fn(f64, f64) -> (i32, i32),
    range: (std::ops::Range<i32>, std::ops::Range<i32>),
) -> Corner {
    let (xr, yr) = range;
    let labelled: Vec<&Series> = series.iter().filter(|s| !s.label.is_empty()).collect();
    let chars = labelled
        .iter()
        .map(|s| s.label.chars().count())
        .max()
        .unwrap_or(0);
    let (w, h) = (9 * chars as i32 + 60, 25 * labelled.len() as i32 + 20);
    let (x0, x1) = (xr.start + 10, xr.end - 10 - w);
    let (y0, y1) = (yr.start + 10, yr.end - 10 - h);
    let corners = [
        (Corner::UpperLeft, x0, y0),
        (Corner::UpperRight, x1, y0),
        (Corner::LowerRight, x1, y1),
        (Corner::LowerLeft, x0, y1),
    ];
    let mut count = [0usize; 4];
    let mut hit = |(px, py): (i32, i32)| {
        for (c, &(_, cx, cy)) in count.iter_mut().zip(&corners) {
            *c += usize::from((cx..cx + w).contains(&px) && (cy..cy + h).contains(&py));
        }
    };
    for s in series {
        let pts: Vec<(f64, f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect();
        match s.style {
            Style::Line | Style::DashedLine => {
                for pair in pts.windows(2) {
                    let (a, b) = (to_px(pair[0].0, pair[0].1), to_px(pair[1].0, pair[1].1));
                    let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) / 4).max(1);
                    for i in 0..=n {
                        let f = f64::from(i) / f64::from(n);
                        let lerp = |p: i32, q: i32| p + (f * f64::from(q - p)).round() as i32;
                        hit((lerp(a.0, b.0), lerp(a.1, b.1)));
                    }
                }
            }
            Style::Dots | Style::ErrorBars => {
                for &(x, y, e) in &pts {
                    let e = half_error(e);
                    hit(to_px(x, y));
                    if e > 0.0 {
                        hit(to_px(x, y - e));
                        hit(to_px(x, y + e));
                    }
                }
            }
        }
    }
    let best = (0..4).min_by_key(|&i| count[i]).unwrap_or(0);
    corners[best].0
}

/// Two filled-contour panels side by side (e.g. our fitted surface and the study's), same colour scale (viridis) and levels, each with its title; contour bands are the function evaluated on a fine grid (e.g. 160 x 160 cells) and coloured by the band its value falls in (levels sorted ascending; values below the first / above the last get the end colours), with the band edges drawn as thin dark lines where neighbouring cells fall in different bands; `points` are marked as small white-edged dots on both panels (the sampled combinations); a colour bar at the right labelled with the levels and `z_label`.
///
/// Details: each panel is evaluated at the centres of 160 x 160 cells spanning `x_range` x
/// `y_range` (data units, `lo < hi`, finite). The `n` distinct levels (sorted, duplicates
/// dropped; at least 2, all finite) make `n - 1` bands `[L_k, L_k+1)`; band `k` is
/// `ColourMap::Viridis` at `k / (n - 2)` (0.5 for a single band). A NaN value is drawn light
/// grey. The colour bar has one equal-height segment per band with the level values at the
/// segment boundaries. Points outside the ranges are not drawn. The layout is
/// [`contour_layout`]. Errors (naming `path`) on bad ranges or levels, or when the PNG cannot
/// be written.
#[allow(clippy::too_many_arguments)]
pub fn contour_pair(
    path: &Path,
    titles: [&str; 2],
    f: [&dyn Fn(f64, f64) -> f64; 2],
    x_range: (f64, f64),
    y_range: (f64, f64),
    x_label: &str,
    y_label: &str,
    z_label: &str,
    levels: &[f64],
    points: &[(f64, f64)],
) -> anyhow::Result<()> {
    let chart = || -> anyhow::Result<Rgba> {
        for (name, r) in [("x", x_range), ("y", y_range)] {
            ensure!(
                r.0.is_finite() && r.1.is_finite() && r.0 < r.1,
                "{name} range {}..{} must be finite and increasing",
                r.0,
                r.1
            );
        }
        ensure!(
            levels.iter().all(|l| l.is_finite()),
            "contour levels must be finite, got {levels:?}"
        );
        let mut lv = levels.to_vec();
        lv.sort_by(|a, b| a.total_cmp(b));
        lv.dedup();
        ensure!(
            lv.len() >= 2,
            "contour needs at least 2 distinct levels, got {levels:?}"
        );
        let bands = lv.len() - 1;
        let colours: Vec<RGBColor> = (0..bands)
            .map(|k| {
                let t = if bands == 1 {
                    0.5
                } else {
                    k as f64 / (bands - 1) as f64
                };
                let c = to_u8(ColourMap::Viridis.eval(t));
                RGBColor(c[0], c[1], c[2])
            })
            .collect();
        let layout = contour_layout();
        render(|root| {
            let (left, rest) = root.split_horizontally(PANEL_W);
            let (right, _) = rest.split_horizontally(PANEL_W);
            for (i, area) in [left, right].iter().enumerate() {
                let band = |x: f64, y: f64| band_of(f[i](x, y), &lv);
                let panel = Panel {
                    x_range,
                    y_range,
                    x_label,
                    y_label,
                    colours: &colours,
                    points,
                };
                let body = titled(area, titles[i])?;
                draw_panel(&body, &panel, &band, layout.panels[i])?;
            }
            draw_colour_bar(root, layout.colour_bar, &lv, &colours, z_label)
        })
    };
    let img = chart().with_context(|| format!("cannot draw chart {}", path.display()))?;
    write(path, &img)
}

/// The band of `v` among the sorted levels `lv` (clamped to the end bands); `None` for NaN.
fn band_of(v: f64, lv: &[f64]) -> Option<usize> {
    if v.is_nan() {
        return None;
    }
    let interior = &lv[1..lv.len() - 1];
    Some(interior.partition_point(|&l| l <= v))
}

/// The runs `start..end` of consecutive `true`s in `flags`.
fn runs(flags: impl Iterator<Item = bool>) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    let mut len = 0;
    for (k, f) in flags.enumerate() {
        match (f, start) {
            (true, None) => start = Some(k),
            (false, Some(k0)) => {
                out.push((k0, k));
                start = None;
            }
            _ => {}
        }
        len = k + 1;
    }
    if let Some(k0) = start {
        out.push((k0, len));
    }
    out
}

struct Panel<'a> {
    x_range: (f64, f64),
    y_range: (f64, f64),
    x_label: &'a str,
    y_label: &'a str,
    colours: &'a [RGBColor],
    points: &'a [(f64, f64)],
}

fn draw_panel(
    body: &DrawingArea<BitMapBackend, Shift>,
    p: &Panel,
    band: &dyn Fn(f64, f64) -> Option<usize>,
    rect: PlotRect,
) -> anyhow::Result<()> {
    let (xa, xb) = p.x_range;
    let (ya, yb) = p.y_range;
    let mut chart = ChartBuilder::on(body)
        .margin_top(MARGIN_TOP)
        .margin_bottom(MARGIN_BOTTOM)
        .margin_left(PANEL_MARGIN_LEFT)
        .margin_right(PANEL_MARGIN_RIGHT)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(PANEL_Y_LABEL_AREA)
        .build_cartesian_2d(xa..xb, ya..yb)
        .map_err(plot_err)?;
    check_rect(chart.plotting_area(), rect)?;

    let n = CONTOUR_CELLS;
    let dx = (xb - xa) / n as f64;
    let dy = (yb - ya) / n as f64;
    let gx = |i: usize| if i == n { xb } else { xa + i as f64 * dx };
    let gy = |j: usize| if j == n { yb } else { ya + j as f64 * dy };
    // grid[j][i]: the band of cell (i, j), evaluated at its centre.
    let grid: Vec<Vec<Option<usize>>> = (0..n)
        .map(|j| {
            (0..n)
                .map(|i| band(xa + (i as f64 + 0.5) * dx, ya + (j as f64 + 0.5) * dy))
                .collect()
        })
        .collect();
    let missing = RGBColor(200, 200, 200);
    let colour = |b: Option<usize>| b.map_or(missing, |k| p.colours[k]);

    // Fill: one rectangle per run of equal bands along each row.
    let mut fills = Vec::new();
    for (j, row) in grid.iter().enumerate() {
        let mut i0 = 0;
        for i in 1..=n {
            if i == n || row[i] != row[i0] {
                fills.push(Rectangle::new(
                    [(gx(i0), gy(j)), (gx(i), gy(j + 1))],
                    colour(row[i0]).filled(),
                ));
                i0 = i;
            }
        }
    }
    chart.draw_series(fills).map_err(plot_err)?;

    // Band edges: the shared side of neighbouring cells in different bands, merged into runs.
    let edge = ShapeStyle {
        color: RGBColor(25, 25, 25).mix(0.85),
        filled: false,
        stroke_width: 1,
    };
    let mut edges = Vec::new();
    for i in 1..n {
        // Vertical boundary at x = gx(i), between columns i - 1 and i.
        for (j0, j1) in runs(grid.iter().map(|row| row[i - 1] != row[i])) {
            edges.push(PathElement::new(
                vec![(gx(i), gy(j0)), (gx(i), gy(j1))],
                edge,
            ));
        }
    }
    for (j, pair) in grid.windows(2).enumerate() {
        // Horizontal boundary at y = gy(j + 1), between rows j and j + 1.
        let differs = pair[0].iter().zip(&pair[1]).map(|(a, b)| a != b);
        for (i0, i1) in runs(differs) {
            edges.push(PathElement::new(
                vec![(gx(i0), gy(j + 1)), (gx(i1), gy(j + 1))],
                edge,
            ));
        }
    }
    chart.draw_series(edges).map_err(plot_err)?;

    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(p.x_label)
        .y_desc(p.y_label)
        .x_label_formatter(&|v| fmt_num(*v))
        .y_label_formatter(&|v| fmt_num(*v))
        .x_labels(5)
        .y_labels(8)
        .label_style((FONT, TICK_PX))
        .axis_desc_style((FONT, LABEL_PX))
        .draw()
        .map_err(plot_err)?;

    let inside = |&&(x, y): &&(f64, f64)| x >= xa && x <= xb && y >= ya && y <= yb;
    chart
        .draw_series(p.points.iter().filter(inside).map(|&pt| {
            EmptyElement::at(pt)
                + Circle::new((0, 0), 5, WHITE.filled())
                + Circle::new((0, 0), 3, RGBColor(20, 20, 20).filled())
        }))
        .map_err(plot_err)?;
    Ok(())
}

fn draw_colour_bar(
    root: &DrawingArea<BitMapBackend, Shift>,
    r: PlotRect,
    lv: &[f64],
    colours: &[RGBColor],
    z_label: &str,
) -> anyhow::Result<()> {
    let bands = colours.len() as i32;
    let h = r.y1 - r.y0;
    // Row of the boundary below band k (k = bands: the top edge).
    let row = |k: i32| r.y1 - (k * h + bands / 2) / bands;
    for (k, c) in colours.iter().enumerate() {
        let k = k as i32;
        root.draw(&Rectangle::new(
            [(r.x0, row(k + 1)), (r.x1 - 1, row(k) - 1)],
            c.filled(),
        ))
        .map_err(plot_err)?;
    }
    root.draw(&Rectangle::new(
        [(r.x0 - 1, r.y0 - 1), (r.x1, r.y1)],
        BLACK.stroke_width(1),
    ))
    .map_err(plot_err)?;
    let text = TextStyle::from((FONT, TICK_PX).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    for (k, l) in lv.iter().enumerate() {
        let y = row(k as i32).min(r.y1 - 1);
        root.draw(&PathElement::new(vec![(r.x1, y), (r.x1 + 4, y)], BLACK))
            .map_err(plot_err)?;
        root.draw_text(&fmt_num(*l), &text, (r.x1 + 7, y))
            .map_err(plot_err)?;
    }
    let desc = TextStyle::from(
        (FONT, LABEL_PX)
            .into_font()
            .transform(FontTransform::Rotate270),
    )
    .pos(Pos::new(HPos::Center, VPos::Center));
    root.draw_text(z_label, &desc, (WIDTH as i32 - 12, (r.y0 + r.y1) / 2))
        .map_err(plot_err)?;
    Ok(())
}

/// Grouped bars: one group per category, one bar per series in each (series values in category order; NaN = missing bar), error whiskers where the error > 0, legend, y from 0.
///
/// Each series is `(label, values)` with one `(value, half-error)` per category, in category
/// order; series `k` is drawn in `PALETTE[k % PALETTE.len()]`. Category `i` is centred on x = `i` (the
/// groups span x = -0.5..n - 0.5 over the plot area [`xy_plot_rect`]), its bars sharing 80% of
/// the group's width; the names are written below the axis. The y axis runs from 0 (or below
/// it, with a 5% margin, if a bar or whisker is negative) to the tallest whisker plus headroom
/// for the legend (top-left, series with non-empty labels). Errors (naming `path`) when there
/// are no categories or a series' length differs from the categories', or when the PNG cannot
/// be written.
pub fn bar_chart(
    path: &Path,
    title: &str,
    y_label: &str,
    categories: &[String],
    series: &[(String, Vec<(f64, f64)>)],
) -> anyhow::Result<()> {
    let chart = || -> anyhow::Result<Rgba> {
        ensure!(
            !categories.is_empty(),
            "bar chart needs at least one category"
        );
        for (label, v) in series {
            ensure!(
                v.len() == categories.len(),
                "series '{label}' has {} values for {} categories",
                v.len(),
                categories.len()
            );
        }
        let (mut lo, mut hi) = (0.0f64, 0.0f64);
        for (v, e) in series.iter().flat_map(|s| s.1.iter()) {
            if v.is_finite() {
                let e = half_error(*e);
                lo = lo.min(v - e);
                hi = hi.max(v + e);
            }
        }
        if hi <= lo {
            hi = 1.0;
        }
        let span = hi - lo;
        let hi = hi + span * (0.15 + 0.06 * series.len() as f64);
        let lo = if lo < 0.0 { lo - 0.05 * span } else { 0.0 };
        render(|root| {
            let body = titled(root, title)?;
            draw_bars(root, &body, y_label, categories, series, (lo, hi))
        })
    };
    let img = chart().with_context(|| format!("cannot draw chart {}", path.display()))?;
    write(path, &img)
}

fn draw_bars(
    root: &DrawingArea<BitMapBackend, Shift>,
    body: &DrawingArea<BitMapBackend, Shift>,
    y_label: &str,
    categories: &[String],
    series: &[(String, Vec<(f64, f64)>)],
    (lo, hi): (f64, f64),
) -> anyhow::Result<()> {
    let nc = categories.len();
    let mut chart = single_chart(body)
        .build_cartesian_2d(-0.5..nc as f64 - 0.5, lo..hi)
        .map_err(plot_err)?;
    let rect = xy_plot_rect();
    check_rect(chart.plotting_area(), rect)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_desc(y_label)
        .y_label_formatter(&|v| fmt_num(*v))
        .y_labels(8)
        .label_style((FONT, TICK_PX))
        .axis_desc_style((FONT, LABEL_PX))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.04))
        .draw()
        .map_err(plot_err)?;

    let ns = series.len().max(1);
    let slot = 0.8 / ns as f64;
    let whisker = ShapeStyle {
        color: RGBColor(40, 40, 40).to_rgba(),
        filled: false,
        stroke_width: 2,
    };
    let mut any_label = false;
    for (k, (label, values)) in series.iter().enumerate() {
        let colour = palette(k);
        let bar_x = |i: usize| i as f64 - 0.4 + slot * k as f64;
        let bars = values.iter().enumerate().filter(|(_, v)| v.0.is_finite());
        let anno = chart
            .draw_series(bars.clone().map(|(i, &(v, _))| {
                Rectangle::new(
                    [(bar_x(i) + 0.05 * slot, 0.0), (bar_x(i) + 0.95 * slot, v)],
                    colour.filled(),
                )
            }))
            .map_err(plot_err)?;
        if !label.is_empty() {
            any_label = true;
            anno.label(label.as_str()).legend(move |(x, y)| {
                Rectangle::new([(x, y - 7), (x + 18, y + 7)], colour.filled())
            });
        }
        let errs = bars.filter(|(_, v)| half_error(v.1) > 0.0);
        let cap = |x: f64, y: f64| {
            EmptyElement::at((x, y)) + PathElement::new(vec![(-5, 0), (5, 0)], whisker)
        };
        chart
            .draw_series(errs.clone().map(|(i, &(v, e))| {
                let (x, e) = (bar_x(i) + 0.5 * slot, half_error(e));
                PathElement::new(vec![(x, v - e), (x, v + e)], whisker)
            }))
            .map_err(plot_err)?;
        chart
            .draw_series(errs.flat_map(|(i, &(v, e))| {
                let (x, e) = (bar_x(i) + 0.5 * slot, half_error(e));
                [cap(x, v - e), cap(x, v + e)]
            }))
            .map_err(plot_err)?;
    }

    // Category names below the axis, smaller when they do not fit their group's width.
    let group_px = (rect.x1 - rect.x0) as f64 / nc as f64;
    let style_of =
        |px: u32| TextStyle::from((FONT, px).into_font()).pos(Pos::new(HPos::Center, VPos::Top));
    for (i, name) in categories.iter().enumerate() {
        let mut style = style_of(LABEL_PX);
        let (w, _) = root.estimate_text_size(name, &style).map_err(plot_err)?;
        if w as f64 > 0.95 * group_px {
            style = style_of(11);
        }
        let (cx, _) = chart.backend_coord(&(i as f64, lo));
        root.draw_text(name, &style, (cx, rect.y1 + 8))
            .map_err(plot_err)?;
    }
    if any_label {
        legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    }
    Ok(())
}

/// A chart builder for the single-plot layout ([`xy_plot_rect`]) on the area below the title.
fn single_chart<'a, 'b>(
    body: &'a DrawingArea<BitMapBackend<'b>, Shift>,
) -> ChartBuilder<'a, 'b, BitMapBackend<'b>> {
    let mut b = ChartBuilder::on(body);
    b.margin_top(MARGIN_TOP)
        .margin_bottom(MARGIN_BOTTOM)
        .margin_left(MARGIN_LEFT)
        .margin_right(MARGIN_RIGHT)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA);
    b
}

/// Draw `title` centred in the top strip of `area`; returns the area below it.
fn titled<'a>(
    area: &DrawingArea<BitMapBackend<'a>, Shift>,
    title: &str,
) -> anyhow::Result<DrawingArea<BitMapBackend<'a>, Shift>> {
    let (top, body) = area.split_vertically(TITLE_H);
    let (w, _) = top.dim_in_pixel();
    let style =
        TextStyle::from((FONT, TITLE_PX).into_font()).pos(Pos::new(HPos::Center, VPos::Center));
    top.draw_text(title, &style, (w as i32 / 2, TITLE_H / 2 + 2))
        .map_err(plot_err)?;
    Ok(body)
}

fn legend<'a, 'b: 'a, X: Ranged, Y: Ranged>(
    chart: &mut ChartContext<'a, BitMapBackend<'b>, Cartesian2d<X, Y>>,
    pos: SeriesLabelPosition,
) -> anyhow::Result<()> {
    chart
        .configure_series_labels()
        .position(pos)
        .margin(10)
        .legend_area_size(30)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .label_font((FONT, LABEL_PX))
        .draw()
        .map_err(plot_err)?;
    Ok(())
}

/// Errors unless the plotting area lies where the fixed layout says.
fn check_rect<CT: CoordTranslate>(
    area: &DrawingArea<BitMapBackend, CT>,
    want: PlotRect,
) -> anyhow::Result<()> {
    let (x, y) = area.get_pixel_range();
    let got = PlotRect {
        x0: x.start,
        y0: y.start,
        x1: x.end,
        y1: y.end,
    };
    ensure!(
        got == want,
        "chart layout: plot area {got:?}, expected {want:?}"
    );
    Ok(())
}

fn palette(i: usize) -> RGBColor {
    let c = PALETTE[i % PALETTE.len()];
    RGBColor(c[0], c[1], c[2])
}

/// A tick or level label: 4 significant digits, trailing zeros dropped; scientific notation
/// below 1e-3 and from 1e5 in magnitude.
fn fmt_num(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v.is_finite() {
            "0".into()
        } else {
            v.to_string()
        };
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{v:.2e}");
    }
    let decimals = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
    let s = format!("{v:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

fn plot_err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("plotting failed: {e:?}")
}

const FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Register the bundled font as "sans-serif" with plotters, once per process.
fn ensure_font() -> anyhow::Result<()> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font("sans-serif", FontStyle::Normal, FONT_BYTES)
                .map_err(|_| "the bundled DejaVuSans.ttf is not a valid font".to_string())
        })
        .clone()
        .map_err(|e| anyhow!(e))
}

/// Draw with `draw` on a white [`WIDTH`] x [`HEIGHT`] RGB bitmap; returns it as RGBA.
fn render(
    draw: impl FnOnce(&DrawingArea<BitMapBackend, Shift>) -> anyhow::Result<()>,
) -> anyhow::Result<Rgba> {
    ensure_font()?;
    let mut rgb = vec![255u8; WIDTH as usize * HEIGHT as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (WIDTH, HEIGHT)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        draw(&root)?;
        root.present().map_err(plot_err)?;
    }
    let mut rgba = Vec::with_capacity(WIDTH as usize * HEIGHT as usize * 4);
    for px in rgb.chunks_exact(3) {
        rgba.extend_from_slice(&[px[0], px[1], px[2], 255]);
    }
    Rgba::from_raw(WIDTH, HEIGHT, rgba)
}

fn write(path: &Path, img: &Rgba) -> anyhow::Result<()> {
    canvas::write_png(path, img).with_context(|| format!("cannot write chart {}", path.display()))
}
