//! Charts for the study report: x-y charts (mean +- sd with error bars, trend lines, per-seed
//! dots), pairs of filled-contour panels (our fitted surface beside the study's) and grouped bar
//! charts, drawn with `plotters` into an in-memory RGB buffer and written as 8-bit RGBA sRGB
//! PNGs of [`WIDTH`] x [`HEIGHT`] pixels through [`crate::image::write_png`] (temporary file, then
//! rename: a chart is written whole or not at all).
//!
//! Conventions: all values are in the caller's units (the charts only scale them); pixel
//! coordinates are image pixels with `x` to the right and `y` downwards, origin top-left. The
//! layout is fixed (it does not depend on the text drawn), so the plot rectangles are known in
//! advance: [`xy_plot_rect`] (x-y and bar charts) and [`contour_layout`]; a value maps to pixels
//! linearly, see [`map_range`]. All text uses the bundled DejaVu Sans, registered with
//! `plotters` as family "sans-serif": titles 22 px, axis descriptions, legends and category
//! names 16 px, tick labels 14 px. Series take their colours from [`PALETTE`] in order.
//!
//! The kinds, one file each: `xy.rs` (x-y charts and the legend's corner), `contour.rs` (the
//! contour pair), `bars.rs` (grouped bars); `frame.rs` holds what they share (the fixed layout,
//! the font, title, legend, mesh and number styles, the canvas and its PNG). A new kind of
//! chart is a file here that draws on `frame::render` and writes with `frame::write`.

mod bars;
mod contour;
mod frame;
mod xy;

pub use bars::bar_chart;
pub use contour::{contour_layout, contour_pair, ContourLayout};
pub use frame::xy_plot_rect;
pub use xy::{legend_corner, xy_chart, xy_ranges, Corner};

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

/// `v` mapped linearly from the range `lo..hi` to `px_lo..px_hi` (pixels, fractional; no
/// clamping). With [`PlotRect`] `r` and an axis range `lo..hi`: the column of `x` is
/// `map_range(x, lo, hi, r.x0, r.x1 - 1)` and the row of `y` is
/// `map_range(y, lo, hi, r.y1 - 1, r.y0)`; on a log axis pass log10 of the value and range.
/// The charts round to whole pixels towards the axes' low ends: a value lands in column
/// `floor(c + 1e-3)` and row `ceil(r - 1e-3)` of the fractional `c`, `r` from here.
pub fn map_range(v: f64, lo: f64, hi: f64, px_lo: i32, px_hi: i32) -> f64 {
    px_lo as f64 + (v - lo) / (hi - lo) * (px_hi - px_lo) as f64
}
