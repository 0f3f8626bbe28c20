//! Grouped bar charts: one group per category, one bar per series in each, with error
//! whiskers and the category names below the axis.

use std::path::Path;

use anyhow::{ensure, Context};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::frame::{
    check_rect, fmt_num, gridded, half_error, legend, palette, plot_err, render, single_chart,
    titled, write, FONT, LABEL_PX,
};
use super::xy_plot_rect;
use crate::image::Rgba;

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
    check_rect(chart.plotting_area(), xy_plot_rect())?;
    gridded(&mut chart.configure_mesh())
        .disable_x_mesh()
        .x_labels(0)
        .y_desc(y_label)
        .y_label_formatter(&|v| fmt_num(*v))
        .y_labels(8)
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
    category_names(root, &chart, categories, lo)?;
    if any_label {
        legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    }
    Ok(())
}

/// The category names below the axis, smaller when they do not fit their group's width.
fn category_names(
    root: &DrawingArea<BitMapBackend, Shift>,
    chart: &ChartContext<BitMapBackend, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    categories: &[String],
    lo: f64,
) -> anyhow::Result<()> {
    let rect = xy_plot_rect();
    let group_px = (rect.x1 - rect.x0) as f64 / categories.len() as f64;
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
    Ok(())
}
