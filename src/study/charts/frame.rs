//! What every chart shares: the fixed layout of a single-plot chart, the bundled font and
//! the text sizes, the white canvas and its PNG, the title strip, the legend box, the axes'
//! text and grid styles, the series colours and the number labels.

use std::path::Path;
use std::sync::OnceLock;

use anyhow::{anyhow, ensure, Context};
use plotters::chart::MeshStyle;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{PlotRect, HEIGHT, PALETTE, WIDTH};
use crate::image::{self, Rgba};

// Fixed layout of a single-plot chart (x-y and bar charts).
pub(super) const TITLE_H: i32 = 40;
pub(super) const MARGIN_TOP: i32 = 10;
pub(super) const MARGIN_BOTTOM: i32 = 10;
pub(super) const MARGIN_LEFT: i32 = 10;
pub(super) const MARGIN_RIGHT: i32 = 20;
pub(super) const Y_LABEL_AREA: i32 = 80;
pub(super) const X_LABEL_AREA: i32 = 56;

pub(super) const TITLE_PX: u32 = 22;
pub(super) const LABEL_PX: u32 = 16;
pub(super) const TICK_PX: u32 = 14;
pub(super) const FONT: &str = "sans-serif";

/// The plot area of [`super::xy_chart`] and [`super::bar_chart`] (the same fixed layout).
pub fn xy_plot_rect() -> PlotRect {
    PlotRect {
        x0: MARGIN_LEFT + Y_LABEL_AREA,
        y0: TITLE_H + MARGIN_TOP,
        x1: WIDTH as i32 - MARGIN_RIGHT,
        y1: HEIGHT as i32 - MARGIN_BOTTOM - X_LABEL_AREA,
    }
}

pub(super) fn half_error(e: f64) -> f64 {
    if e.is_finite() {
        e.abs()
    } else {
        0.0
    }
}

/// A chart builder for the single-plot layout ([`xy_plot_rect`]) on the area below the title.
pub(super) fn single_chart<'a, 'b>(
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
pub(super) fn titled<'a>(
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

pub(super) fn legend<'a, 'b: 'a, X: Ranged, Y: Ranged>(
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
pub(super) fn check_rect<CT: CoordTranslate>(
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

pub(super) fn palette(i: usize) -> RGBColor {
    let c = PALETTE[i % PALETTE.len()];
    RGBColor(c[0], c[1], c[2])
}

/// A tick or level label: 4 significant digits, trailing zeros dropped; scientific notation
/// below 1e-3 and from 1e5 in magnitude.
pub(super) fn fmt_num(v: f64) -> String {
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

pub(super) fn plot_err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("plotting failed: {e:?}")
}

const FONT_BYTES: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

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
pub(super) fn render(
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

pub(super) fn write(path: &Path, img: &Rgba) -> anyhow::Result<()> {
    image::write_png(path, img).with_context(|| format!("cannot write chart {}", path.display()))
}

/// The axes' text: tick labels 14 px, axis descriptions 16 px.
pub(super) fn axis_text<'m, 'a, 'b, X: Ranged, Y: Ranged, DB: DrawingBackend>(
    mesh: &'m mut MeshStyle<'a, 'b, X, Y, DB>,
) -> &'m mut MeshStyle<'a, 'b, X, Y, DB> {
    mesh.label_style((FONT, TICK_PX))
        .axis_desc_style((FONT, LABEL_PX))
}

/// The axes' text and a faint grid (x-y and bar charts).
pub(super) fn gridded<'m, 'a, 'b, X: Ranged, Y: Ranged, DB: DrawingBackend>(
    mesh: &'m mut MeshStyle<'a, 'b, X, Y, DB>,
) -> &'m mut MeshStyle<'a, 'b, X, Y, DB> {
    axis_text(mesh)
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.04))
}
