//! A picture's base line: the line its heap is measured over (`--base-row`, the top of a
//! plate under the heap, the centre line of a tilted view's base ellipse, a table's edge
//! under a foot not seen against it, or the body's lowest row), and what it was found as.

use serde::Serialize;

use super::photo::Grey;
use super::picture::PngOptions;
use super::plate::Plate;
use super::tilt::{self, Ellipse};
use super::{BinaryImage, MeasureError};

/// The line a picture's heap was measured over, as the JSON gives it.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct BaseSeen {
    /// What the line is: "given" (`--base-row`), "foot" (the body's lowest row), "plate"
    /// (the top of a plate under the heap), "table_edge" (a foot not seen against a table:
    /// the table's edge) or "ellipse" (the centre line of a tilted view's base ellipse).
    pub kind: &'static str,
    /// The base surface, pixels from the picture's top (a fraction of a row for an ellipse).
    pub y_px: f64,
    /// The foot's (or plate's) first and last columns.
    pub left_col: usize,
    pub right_col: usize,
    /// The plate's rows, if one was found.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plate_rows: Option<usize>,
}

/// Where the base line is, and what it was found as.
pub(crate) struct Base {
    /// The base surface is the bottom edge of row `row - 1`.
    pub(crate) row: usize,
    pub(crate) plate: Option<Plate>,
    pub(crate) ellipse: Option<Ellipse>,
    /// How far below the bottom edge of row `row - 1` the base surface lies, rows: a base
    /// ellipse's centre line is found to a fraction of a row (0 elsewhere).
    pub(crate) below_rows: f64,
    /// A band at the foot read as the foot that may be a plate
    /// ([`super::plate::may_be_foot`]): the plate it would be (a cone on its own band and
    /// one on a plate have the same outline: the two readings are told apart by the
    /// picture's blur, the flank lines and the two estimates where they can be, else by
    /// the user, `--base-row`).
    pub(crate) band: Option<Plate>,
    /// What the line is ([`BaseSeen::kind`]).
    pub(crate) kind: &'static str,
}

impl Base {
    /// The line as the JSON gives it, over the foot's (or plate's) columns.
    pub(crate) fn seen(&self, foot: (usize, usize)) -> BaseSeen {
        BaseSeen {
            kind: self.kind,
            y_px: self.row as f64 + self.below_rows,
            left_col: foot.0,
            right_col: foot.1,
            plate_rows: self.plate.map(|p| p.rows),
        }
    }
}

/// The base line: `--base-row`; else, for a photograph, the top of a plate under the heap,
/// or the centre line of the base ellipse when the foot sinks below its ends (a camera
/// above the base); else the bottom edge of the lowest row that holds the heap. A
/// photograph's foot whose lower outline is ragged (no line or ellipse within
/// [`tilt::FIT_RMS_PX`]) inside a table band is a foot not seen against the table: the
/// body is cut at the table's edge, which is its base line.
pub(crate) fn base_line(
    img: &mut BinaryImage,
    opts: &PngOptions,
    grey: Option<(&Grey, f64)>,
    table_row: Option<usize>,
    one_sided: bool,
) -> Result<Base, MeasureError> {
    let w = img.width;
    let lowest_row = |img: &BinaryImage| {
        (0..img.height)
            .rev()
            .find(|&r| img.pixels[r * w..(r + 1) * w].iter().any(|&v| v))
            .unwrap_or(0)
    };
    let mut lowest = lowest_row(img);
    // The base's half-width in pixels, where the pixel is given (else the foot's).
    let half = opts.pixel_m.map(|p| 0.5 * opts.base_diameter_m / p);
    let (mut plate, mut ellipse, mut band) = (None, None, None);
    let mut at_table = false;
    let mut below = 0.0;
    // A plate, or a band that may be the foot (read as the foot, its rows kept for the
    // warning).
    let mut read_plate = |img: &BinaryImage, lowest: usize| {
        let p = super::plate::find_plate(img, lowest);
        match p.filter(|p| super::plate::may_be_foot(img, p, one_sided)) {
            Some(p) => {
                band = Some(p);
                None
            }
            None => {
                band = None;
                p
            }
        }
    };
    let row = match opts.base_row {
        Some(b) => b,
        None if grey.is_some() => {
            plate = read_plate(img, lowest);
            let mut fit = tilt::fit_foot(img, grey, half);
            let ragged = fit.is_some_and(|e| e.rms_px > tilt::FIT_RMS_PX);
            if let Some(t) =
                table_row.filter(|&t| ragged && plate.is_none() && lowest >= t && t > 0)
            {
                img.pixels[t * w..].fill(false);
                at_table = true;
                lowest = lowest_row(img);
                plate = read_plate(img, lowest);
                fit = tilt::fit_foot(img, grey, half);
            }
            ellipse = fit.filter(|e| {
                plate.is_none()
                    && e.depth_px >= tilt::TILT_MIN_PX
                    && e.depth_px >= tilt::TILT_MIN_SE * e.depth_se_px
                    && e.rms_px <= tilt::FIT_RMS_PX
            });
            match (plate, ellipse) {
                (Some(p), _) => p.top_row,
                (None, Some(e)) => {
                    let row = e.centre_y.round().max(1.0) as usize;
                    below = e.centre_y - row as f64;
                    row
                }
                (None, None) => match level_line(img, grey, lowest) {
                    Some(y) if (1.0..=4.0).contains(&((lowest + 1) as f64 - y)) => {
                        let row = y.round().max(1.0) as usize;
                        below = y - row as f64;
                        row
                    }
                    _ => lowest + 1,
                },
            }
        }
        None => lowest + 1,
    };
    if row == 0 || row > img.height {
        return Err(MeasureError::BadBaseRow {
            base_row: row,
            height: img.height,
        });
    }
    let kind = match (opts.base_row, plate, ellipse) {
        (Some(_), ..) => "given",
        (None, Some(_), _) => "plate",
        (None, None, Some(_)) => "ellipse",
        (None, None, None) if at_table => "table_edge",
        _ => "foot",
    };
    Ok(Base {
        row,
        plate,
        ellipse,
        band,
        below_rows: below,
        kind,
    })
}

/// Rows either side of a level foot's last heap row over which its edge is found again: a
/// blur of 3 px spreads it over 7 rows a side, past the 4 of [`tilt::sub_pixel_bottom`].
const LEVEL_EDGE_ROWS: usize = 6;

/// A level view's base line from the grey levels: the median sub-row bottom edge of the
/// middle half of the foot's columns. Where the mask's lowest row lies 1-4 rows below it,
/// the mask hangs a fringe of noise into the ground (3 rows under blur 3 and noise 31, 0.52
/// deg high, seed 5050 of tests/photo_random.rs) and this line is the base.
fn level_line(img: &BinaryImage, grey: Option<(&Grey, f64)>, lowest: usize) -> Option<f64> {
    let (g, step) = grey?;
    let w = img.width;
    let (l, r) = img.row_extent(lowest)?;
    let q = (r + 1 - l) / 4;
    let mut ys: Vec<f64> = (l + q..r + 1 - q)
        .filter_map(|c| {
            let last = (0..img.height).rev().find(|&y| img.pixels[y * w + c])?;
            Some(tilt::sub_pixel_bottom_within(
                g,
                c,
                last + 1,
                step as f32,
                LEVEL_EDGE_ROWS,
            ))
        })
        .collect();
    if ys.len() < 5 {
        return None;
    }
    ys.sort_by(f64::total_cmp);
    Some(ys[ys.len() / 2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fringe_hanging_under_a_level_foot_is_not_the_base() {
        // A heap 100 levels over its ground, its bottom edge at y = 100.3, blurred over 3
        // rows; its mask hangs 3 rows of fringe below the edge.
        let (w, h) = (200, 140);
        let edge = 100.3;
        let luma = (0..w * h)
            .map(|i| {
                let y = (i / w) as f64 + 0.5;
                (50.0 + 100.0 / (1.0 + ((y - edge) / 1.2).exp())) as f32
            })
            .collect();
        let g = Grey {
            width: w,
            height: h,
            luma,
        };
        let mut img = BinaryImage::new(w, h);
        for y in 60..103 {
            for x in 40..160 {
                img.pixels[y * w + x] = true;
            }
        }
        let y = level_line(&img, Some((&g, 10.0)), 102).expect("a line");
        assert!((y - edge).abs() < 0.2, "the line at {y} for {edge}");
    }
}
