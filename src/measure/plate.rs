//! A photograph's base plate: the band at the bottom of the heap's body where every row has
//! the same extent (a plate or disc seen edge-on, as dark or bright as the heap), so that
//! the base is the plate's width, not the heap's foot (which may not cover it), and the heap
//! is measured above it. A heap's own foot moves in by 1/tan(angle) pixels a side a row, so
//! over the 4 rows above its bottom an edge moves at least 2 whole pixels (past
//! [`PLATE_EDGE_PX`]) at any angle below 63 deg, whatever the edge's sub-pixel phase: it
//! never holds its extent for [`PLATE_MIN_ROWS`] rows.

use super::BinaryImage;

/// Rows of the same extent (within [`PLATE_EDGE_PX`] a side) that make a plate.
pub const PLATE_MIN_ROWS: usize = 5;
/// How far, pixels, a plate row's left or right edge may stray from the bottom row's.
pub const PLATE_EDGE_PX: usize = 1;
/// Rows at the body's bottom that may lie inside the plate's extent without holding it: the
/// plate's lowest row, partly covered where its bottom edge falls between rows, is ragged
/// under noise.
pub const PLATE_RAGGED_ROWS: usize = 2;

/// A band of at most this many rows that the heap's foot covers to its ends may be the foot
/// itself: a foot blurred into a contrasting table holds its extent over the blur's reach
/// (up to 2.5 sigma, 7.5 rows at sigma 3), as a thin plate the heap covers to its rim does.
pub const PLATE_BLUR_ROWS: usize = 8;
/// The foot covers a plate to its ends when the plate reaches less than this beyond the
/// body's row above it, pixels, on either side.
pub const PLATE_STICK_PX: usize = 3;

/// The plate found under a heap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plate {
    /// Its top row: the base surface (rows from it down are the plate, not the heap).
    pub top_row: usize,
    /// Its rows.
    pub rows: usize,
    /// Its first and last columns.
    pub left: usize,
    pub right: usize,
}

/// The heap's row extents: first and last foreground column of row `r`.
fn extent(img: &BinaryImage, r: usize) -> Option<(usize, usize)> {
    let line = &img.pixels[r * img.width..(r + 1) * img.width];
    Some((
        line.iter().position(|&v| v)?,
        line.iter().rposition(|&v| v)?,
    ))
}

/// The plate at the bottom of the body whose lowest row is `lowest`: its bottom row is
/// `lowest` or one of the [`PLATE_RAGGED_ROWS`] above it, the rows below that lying within
/// its extent.
pub fn find_plate(img: &BinaryImage, lowest: usize) -> Option<Plate> {
    (0..=PLATE_RAGGED_ROWS.min(lowest)).find_map(|skip| {
        let plate = plate_from(img, lowest - skip)?;
        let inside = (lowest - skip + 1..=lowest).all(|r| {
            extent(img, r).is_none_or(|(l, rt)| {
                l + PLATE_EDGE_PX >= plate.left && rt <= plate.right + PLATE_EDGE_PX
            })
        });
        inside.then_some(plate)
    })
}

/// The plate whose bottom row is `bottom`, if the rows from it up hold its extent for at
/// least [`PLATE_MIN_ROWS`] rows and the body goes on above them (no wider than the plate).
fn plate_from(img: &BinaryImage, bottom: usize) -> Option<Plate> {
    let (l0, r0) = extent(img, bottom)?;
    let near = |a: usize, b: usize| a.abs_diff(b) <= PLATE_EDGE_PX;
    let mut top = bottom;
    while top > 0 {
        match extent(img, top - 1) {
            Some((l, r)) if near(l, l0) && near(r, r0) => top -= 1,
            _ => break,
        }
    }
    let rows = bottom + 1 - top;
    let above = top.checked_sub(1).and_then(|r| extent(img, r))?;
    (rows >= PLATE_MIN_ROWS && above.0 + PLATE_EDGE_PX >= l0 && above.1 <= r0 + PLATE_EDGE_PX)
        .then_some(Plate {
            top_row: top,
            rows,
            left: l0,
            right: r0,
        })
}

/// Whether `plate` may be the heap's own foot: at most [`PLATE_BLUR_ROWS`] thick, and the
/// body's row above it reaches within [`PLATE_STICK_PX`] of its ends on a side. Such a band
/// is read as the foot (its bottom the base line), and the reading is warned of.
pub fn may_be_foot(img: &BinaryImage, plate: &Plate) -> bool {
    let Some((l, r)) = plate.top_row.checked_sub(1).and_then(|a| extent(img, a)) else {
        return false;
    };
    let stick = (l.saturating_sub(plate.left)).min(plate.right.saturating_sub(r));
    plate.rows <= PLATE_BLUR_ROWS && stick < PLATE_STICK_PX
}
