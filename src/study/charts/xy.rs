//! X-y charts: means +- sd with error bars, lines, dashed lines and dots over linear or log
//! x axes, their axis ranges from the data, and the legend's corner where it hides the
//! fewest data.

use std::path::Path;

use anyhow::{bail, ensure, Context};
use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::frame::{
    check_rect, fmt_num, gridded, half_error, legend, palette, plot_err, render, single_chart,
    titled, write,
};
use super::xy_plot_rect;
use super::{Series, Style};
use crate::image::Rgba;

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
    gridded(&mut chart.configure_mesh())
        .x_desc(t.x_label)
        .y_desc(t.y_label)
        .x_label_formatter(&|v| fmt_num(*v))
        .y_label_formatter(&|v| fmt_num(*v))
        .x_labels(8)
        .y_labels(8)
        .draw()
        .map_err(plot_err)?;
    let mut any_label = false;
    for (i, s) in t.series.iter().enumerate() {
        any_label |= draw_series(&mut chart, s, palette(i))?;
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

/// Draw one series in `colour` in its style, with its legend entry when it has a label;
/// returns whether it has one.
fn draw_series<'a, 'b: 'a, X: Ranged<ValueType = f64>>(
    chart: &mut ChartContext<'a, BitMapBackend<'b>, Cartesian2d<X, RangedCoordf64>>,
    s: &Series,
    colour: RGBColor,
) -> anyhow::Result<bool> {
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
        return Ok(false);
    }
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
    Ok(true)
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
