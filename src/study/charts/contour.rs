//! The contour pair: two filled-contour panels side by side (e.g. our fitted surface beside
//! the study's) on one colour scale, with the sampled points and a colour bar.

use std::path::Path;

use anyhow::{ensure, Context};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::frame::{
    axis_text, check_rect, fmt_num, plot_err, render, titled, write, FONT, LABEL_PX, MARGIN_BOTTOM,
    MARGIN_TOP, TICK_PX, TITLE_H, X_LABEL_AREA,
};
use super::{PlotRect, HEIGHT, WIDTH};
use crate::image::colormap::{to_u8, ColourMap};
use crate::image::Rgba;

/// Where the parts of a [`contour_pair`] chart lie.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ContourLayout {
    /// The plot areas of the left and right panels (the filled contours).
    pub panels: [PlotRect; 2],
    /// The colour bar: one equal-height segment per band, lowest band at the bottom.
    pub colour_bar: PlotRect,
}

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

/// A panel's grid of [`CONTOUR_CELLS`] x [`CONTOUR_CELLS`] cells: their edges in data units
/// and the band of each (`bands[j][i]` for cell (i, j), evaluated at its centre).
struct Cells {
    xs: Vec<f64>,
    ys: Vec<f64>,
    bands: Vec<Vec<Option<usize>>>,
}

impl Cells {
    fn of(p: &Panel, band: &dyn Fn(f64, f64) -> Option<usize>) -> Cells {
        let (xa, xb) = p.x_range;
        let (ya, yb) = p.y_range;
        let n = CONTOUR_CELLS;
        let dx = (xb - xa) / n as f64;
        let dy = (yb - ya) / n as f64;
        Cells {
            xs: (0..=n)
                .map(|i| if i == n { xb } else { xa + i as f64 * dx })
                .collect(),
            ys: (0..=n)
                .map(|j| if j == n { yb } else { ya + j as f64 * dy })
                .collect(),
            bands: (0..n)
                .map(|j| {
                    (0..n)
                        .map(|i| band(xa + (i as f64 + 0.5) * dx, ya + (j as f64 + 0.5) * dy))
                        .collect()
                })
                .collect(),
        }
    }

    /// The fill: one rectangle per run of equal bands along each row.
    fn fills(&self, colours: &[RGBColor]) -> Vec<Rectangle<(f64, f64)>> {
        let (gx, gy) = (&self.xs, &self.ys);
        let n = CONTOUR_CELLS;
        let missing = RGBColor(200, 200, 200);
        let colour = |b: Option<usize>| b.map_or(missing, |k| colours[k]);
        let mut fills = Vec::new();
        for (j, row) in self.bands.iter().enumerate() {
            let mut i0 = 0;
            for i in 1..=n {
                if i == n || row[i] != row[i0] {
                    fills.push(Rectangle::new(
                        [(gx[i0], gy[j]), (gx[i], gy[j + 1])],
                        colour(row[i0]).filled(),
                    ));
                    i0 = i;
                }
            }
        }
        fills
    }

    /// The band edges: the shared side of neighbouring cells in different bands, merged
    /// into runs.
    fn edges(&self) -> Vec<PathElement<(f64, f64)>> {
        let (gx, gy, grid) = (&self.xs, &self.ys, &self.bands);
        let edge = ShapeStyle {
            color: RGBColor(25, 25, 25).mix(0.85),
            filled: false,
            stroke_width: 1,
        };
        let mut edges = Vec::new();
        for i in 1..CONTOUR_CELLS {
            // Vertical boundary at x = gx(i), between columns i - 1 and i.
            for (j0, j1) in runs(grid.iter().map(|row| row[i - 1] != row[i])) {
                edges.push(PathElement::new(
                    vec![(gx[i], gy[j0]), (gx[i], gy[j1])],
                    edge,
                ));
            }
        }
        for (j, pair) in grid.windows(2).enumerate() {
            // Horizontal boundary at y = gy(j + 1), between rows j and j + 1.
            let differs = pair[0].iter().zip(&pair[1]).map(|(a, b)| a != b);
            for (i0, i1) in runs(differs) {
                edges.push(PathElement::new(
                    vec![(gx[i0], gy[j + 1]), (gx[i1], gy[j + 1])],
                    edge,
                ));
            }
        }
        edges
    }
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
    let cells = Cells::of(p, band);
    chart
        .draw_series(cells.fills(p.colours))
        .map_err(plot_err)?;
    chart.draw_series(cells.edges()).map_err(plot_err)?;
    axis_text(&mut chart.configure_mesh())
        .disable_mesh()
        .x_desc(p.x_label)
        .y_desc(p.y_label)
        .x_label_formatter(&|v| fmt_num(*v))
        .y_label_formatter(&|v| fmt_num(*v))
        .x_labels(5)
        .y_labels(8)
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
