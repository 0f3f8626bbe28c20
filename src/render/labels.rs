//! Text and figure furniture (colour bar, scale bar, caption) drawn on an [`Rgba`] on the host.
//!
//! Text uses the bundled DejaVu Sans (`assets/fonts/DejaVuSans.ttf`, licence beside it),
//! rasterised by `ab_glyph` with antialiased coverage composited by [`Rgba::blend`]. Text is a
//! single line; control characters are skipped.
//!
//! Sizes: a text size `px` is the pixel height of a line, ascent plus descent (ab_glyph's
//! `PxScale`); for DejaVu Sans the em is about `0.86 px` and capitals are about `0.63 px` tall.
//! The furniture scales with the image: [`label_px`] gives `max(12, height / 40)` pixels (12 px
//! is the smallest size that stays legible; 1/40 of the height is 27 px on a 1080-row frame),
//! and gaps, tick lengths and line widths are fixed fractions of that size.

use std::sync::OnceLock;

use ab_glyph::{point, Font, FontRef, GlyphId, OutlinedGlyph, PxScale, ScaleFont};

use crate::image::colormap::{to_u8, ColourMap};
use crate::image::Rgba;

/// Colour of labels, ticks and the scale bar: near-black, opaque.
pub const INK: [u8; 4] = [20, 20, 20, 255];
/// Colour of the colour bar frame: black.
pub const FRAME: [u8; 4] = [0, 0, 0, 255];
/// Colour of caption text: dark grey.
pub const CAPTION: [u8; 4] = [48, 48, 48, 255];

fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    FONT.get_or_init(|| {
        FontRef::try_from_slice(include_bytes!("../../assets/fonts/DejaVuSans.ttf"))
            .expect("the bundled DejaVu Sans is a valid font")
    })
}

/// Text size for figure furniture on an image `height` pixels tall: `max(12, height / 40)`.
pub fn label_px(height: u32) -> f32 {
    (height as f32 / 40.0).max(12.0)
}

/// A laid-out line: outlined glyphs with the pen starting at (0, 0) and the baseline at the
/// ascent, the shift (`dx`, `dy`) that puts the box's top-left corner at (0, 0), and the box
/// size. The box is the union of the line box (pen advance by `px`) and the ink.
struct Layout {
    glyphs: Vec<OutlinedGlyph>,
    dx: i32,
    dy: i32,
    width: u32,
    height: u32,
}

fn layout(s: &str, px: f32) -> Layout {
    let px = if px.is_finite() { px.max(1.0) } else { 12.0 };
    let f = font();
    let scale = PxScale::from(px);
    let scaled = f.as_scaled(scale);
    let ascent = scaled.ascent();
    let mut pen = 0.0f32;
    let mut prev: Option<GlyphId> = None;
    let mut glyphs = Vec::new();
    for c in s.chars().filter(|c| !c.is_control()) {
        let id = scaled.glyph_id(c);
        if let Some(p) = prev {
            pen += scaled.kern(p, id);
        }
        let g = id.with_scale_and_position(scale, point(pen, ascent));
        pen += scaled.h_advance(id);
        prev = Some(id);
        if let Some(og) = f.outline_glyph(g) {
            glyphs.push(og);
        }
    }
    // Line box [0, pen] x [0, px], grown to hold any ink that pokes out (negative side
    // bearings, tall accents).
    let (mut x0, mut y0, mut x1, mut y1) = (0.0f32, 0.0f32, pen.ceil(), px.ceil());
    for og in &glyphs {
        let b = og.px_bounds();
        x0 = x0.min(b.min.x);
        y0 = y0.min(b.min.y);
        x1 = x1.max(b.max.x);
        y1 = y1.max(b.max.y);
    }
    let (x0, y0) = (x0.floor(), y0.floor());
    Layout {
        glyphs,
        dx: -x0 as i32,
        dy: -y0 as i32,
        width: (x1 - x0).ceil() as u32,
        height: (y1 - y0).ceil() as u32,
    }
}

/// Size in pixels `(width, height)` of the box that [`draw_text`] fills for `s` at size `px`:
/// the advance width by the line height `px` (both rounded up), grown where ink pokes out.
/// All ink lies inside it. Empty text is `(0, ceil(px))`.
pub fn text_size(s: &str, px: f32) -> (u32, u32) {
    let l = layout(s, px);
    (l.width, l.height)
}

/// Draw `s` at size `px` with its box's top-left corner at (`x`, `y_top`) (the baseline is
/// about `0.8 px` below `y_top`), blending antialiased coverage in `colour` (whose alpha
/// scales it). Clipped to the image.
pub fn draw_text(img: &mut Rgba, x: i32, y_top: i32, px: f32, colour: [u8; 4], s: &str) {
    let l = layout(s, px);
    for og in l.glyphs {
        let b = og.px_bounds();
        let (ox, oy) = (x + l.dx + b.min.x as i32, y_top + l.dy + b.min.y as i32);
        og.draw(|gx, gy, cov| {
            if cov > 0.0 {
                img.blend(ox + gx as i32, oy + gy as i32, colour, cov.min(1.0));
            }
        });
    }
}

/// `v` to 3 significant figures, trailing zeros dropped: `0`, `1`, `-2.5`, `123`, `0.0123`.
/// Scientific as `1.23e-4` or `1.5e4` when the rounded magnitude is below 1e-2 or at least 1e4.
/// Non-finite values print as `NaN`, `inf`, `-inf`.
pub fn format_value(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".into();
    }
    // Round to 3 significant figures first; the exponent is that of the rounded value, so
    // 9999.7 is "1e4" and 0.0099996 is "0.01".
    let sci = format!("{v:.2e}");
    let (mantissa, exp) = sci.split_once('e').expect("LowerExp has an exponent");
    let exp: i32 = exp.parse().expect("LowerExp exponent is an integer");
    if !(-2..4).contains(&exp) {
        format!("{}e{exp}", strip_zeros(mantissa))
    } else {
        // The rounded value (1234.5 -> 1230), printed with the decimals that 3 significant
        // figures need.
        let rounded: f64 = sci.parse().expect("LowerExp output parses");
        let decimals = (2 - exp).max(0) as usize;
        strip_zeros(&format!("{rounded:.decimals$}")).to_string()
    }
}

/// Drop trailing zeros after a decimal point, and the point itself if nothing follows.
fn strip_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

/// Draw a vertical colour bar for `map` over [`min`, `max`] (log10 scale with `log`).
///
/// The bar occupies `w` x `h` pixels with its top-left corner at (`x`, `y`), including a
/// 1-pixel black frame. Inside the frame the top row has the colour of `t = 1` (`max`) and the
/// bottom row that of `t = 0` (`min`), linear in `t` between. Tick marks and labels
/// ([`format_value`]) stand to the right at `max`, `min` and the middle (the arithmetic mean,
/// or the geometric mean on a log scale); the middle is left out when the bar is shorter than
/// three label heights or its label would repeat an end's. `label` (e.g. `"normal force (N)"`)
/// goes above the bar, left-aligned with it. Text size is [`label_px`] of the image height;
/// leave about `6 px` of room to the right and `1.4 px` above. Clipped to the image.
#[allow(clippy::too_many_arguments)]
pub fn colour_bar(
    img: &mut Rgba,
    x: i32,
    y: i32,
    w: u32,
    h: u32,
    map: ColourMap,
    min: f64,
    max: f64,
    log: bool,
    label: &str,
) {
    if w == 0 || h == 0 {
        return;
    }
    let px = label_px(img.height);
    let (wi, hi) = (w as i32, h as i32);
    // Gradient rows inside the frame: y + 1 (t = 1) ..= y + h - 2 (t = 0).
    let inner = hi - 2;
    for r in 0..inner.max(0) {
        let t = if inner > 1 {
            1.0 - r as f64 / (inner - 1) as f64
        } else {
            0.5
        };
        let c = to_u8(map.eval(t));
        img.fill_rect(x + 1, y + 1 + r, x + wi - 1, y + 2 + r, c);
    }
    // Frame.
    img.fill_rect(x, y, x + wi, y + 1, FRAME);
    img.fill_rect(x, y + hi - 1, x + wi, y + hi, FRAME);
    img.fill_rect(x, y, x + 1, y + hi, FRAME);
    img.fill_rect(x + wi - 1, y, x + wi, y + hi, FRAME);

    let tick = (px / 3.0).round().max(3.0) as i32;
    let gap = (px / 4.0).round().max(2.0) as i32;
    let (top, bottom) = (y + 1, y + (hi - 2).max(1));
    let mut ticks = vec![(top, max), (bottom, min)];
    let mid = if log && min > 0.0 && max > 0.0 {
        (min * max).sqrt()
    } else {
        0.5 * (min + max)
    };
    let (_, th) = text_size("0", px);
    let mid_text = format_value(mid);
    if h as f32 >= 3.0 * th as f32 && mid_text != format_value(min) && mid_text != format_value(max)
    {
        ticks.push(((top + bottom) / 2, mid));
    }
    for (row, v) in ticks {
        img.fill_rect(x + wi, row, x + wi + tick, row + 1, INK);
        let s = format_value(v);
        let (_, sh) = text_size(&s, px);
        draw_text(img, x + wi + tick + gap, row - sh as i32 / 2, px, INK, &s);
    }
    if !label.is_empty() {
        let (_, lh) = text_size(label, px);
        draw_text(img, x, y - gap - lh as i32, px, INK, label);
    }
}

/// The largest "nice" length, 1, 2 or 5 x 10^k metres, at most `max_px` pixels long at
/// `metres_per_pixel`; `None` when the scale is not positive and finite or `max_px` is 0.
pub fn nice_scale_length(metres_per_pixel: f64, max_px: u32) -> Option<f64> {
    if !(metres_per_pixel.is_finite() && metres_per_pixel > 0.0) || max_px == 0 {
        return None;
    }
    let limit = metres_per_pixel * max_px as f64;
    // Slack for rounding in products such as 1e-4 * 150.
    let limit_slack = limit * (1.0 + 1e-9);
    let k = limit.log10().floor() as i32;
    // Try the next decade too, in case log10 rounded down across a power of ten.
    for e in [k + 1, k, k - 1] {
        for m in [5.0, 2.0, 1.0] {
            // Divide for negative exponents so that e.g. 5e-2 is the correctly rounded 0.05.
            let len = if e >= 0 {
                m * 10f64.powi(e)
            } else {
                m / 10f64.powi(-e)
            };
            if len <= limit_slack {
                return Some(len);
            }
        }
    }
    None
}

/// Text for a scale-bar length in metres: millimetres below 1 m (`"10 mm"`, `"0.5 mm"`),
/// metres from 1 m (`"2 m"`), numbers by [`format_value`].
pub fn scale_label(metres: f64) -> String {
    if metres >= 1.0 {
        format!("{} m", format_value(metres))
    } else {
        format!("{} mm", format_value(metres * 1e3))
    }
}

/// Draw a horizontal scale bar of the [`nice_scale_length`] for `metres_per_pixel` and
/// `max_px`, starting at `x` with its bottom edge on row `y_bottom - 1`, labelled
/// ([`scale_label`]) and centred above it. The bar is `round(length / metres_per_pixel)` pixels
/// long and `max(2, px / 5)` thick with end ticks twice that tall, in [`INK`]; text size is
/// [`label_px`] of the image height. Returns the length drawn in metres, `None` when nothing
/// fits (nothing is drawn then). Clipped to the image.
pub fn scale_bar(
    img: &mut Rgba,
    x: i32,
    y_bottom: i32,
    metres_per_pixel: f64,
    max_px: u32,
) -> Option<f64> {
    let len = nice_scale_length(metres_per_pixel, max_px)?;
    let len_px = ((len / metres_per_pixel).round() as u32).clamp(1, max_px) as i32;
    let px = label_px(img.height);
    let thick = (px / 5.0).round().max(2.0) as i32;
    let cap_w = (thick / 2).max(1);
    img.fill_rect(x, y_bottom - thick, x + len_px, y_bottom, INK);
    img.fill_rect(x, y_bottom - 2 * thick, x + cap_w, y_bottom, INK);
    img.fill_rect(
        x + len_px - cap_w,
        y_bottom - 2 * thick,
        x + len_px,
        y_bottom,
        INK,
    );
    let s = scale_label(len);
    let (tw, th) = text_size(&s, px);
    let gap = (px / 4.0).round().max(2.0) as i32;
    draw_text(
        img,
        x + (len_px - tw as i32) / 2,
        y_bottom - 2 * thick - gap - th as i32,
        px,
        INK,
        &s,
    );
    Some(len)
}

/// Draw `lines` top to bottom in the top-left corner in dark grey ([`CAPTION`]), at size
/// [`label_px`] of the image height, with a margin of `px / 2` (at least 4 px) and a line
/// pitch of `1.2 px`.
pub fn caption(img: &mut Rgba, lines: &[String]) {
    let px = label_px(img.height);
    let margin = (px / 2.0).round().max(4.0) as i32;
    let pitch = (px * 1.2).round() as i32;
    for (i, line) in lines.iter().enumerate() {
        draw_text(img, margin, margin + i as i32 * pitch, px, CAPTION, line);
    }
}
