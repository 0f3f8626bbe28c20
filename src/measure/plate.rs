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

/// The plate whose bottom row is `bottom` (the body's lowest row), if the rows from it up
/// hold its extent for at least [`PLATE_MIN_ROWS`] rows and the body goes on above them
/// (no wider than the plate).
pub fn find_plate(img: &BinaryImage, bottom: usize) -> Option<Plate> {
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
