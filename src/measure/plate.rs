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
/// A band of this many rows is a plate too where the heap's row above it stands at least
/// [`PLATE_STEP_PX`] inside its ends on both sides (or the row above that twice as far): a
/// foot's corners move in by `1 / tan(angle)` a row, 3.1 px at 18 deg and under 1 px at the
/// steepest heaps, and a band of 3 rows that holds its extent is a steep foot's.
pub const PLATE_THIN_ROWS: usize = 3;
pub const PLATE_STEP_PX: usize = 4;
/// How far, pixels, a plate row's left or right edge may stray from the bottom row's.
pub const PLATE_EDGE_PX: usize = 1;
/// Rows at the body's bottom that may lie inside the plate's extent without holding it: the
/// plate's lowest row, partly covered where its bottom edge falls between rows, is ragged
/// under noise.
pub const PLATE_RAGGED_ROWS: usize = 2;

/// Below its ragged rows, the rows of a soft plate's rounded bottom (a blur or a resampled
/// picture: 3 rows at 1.6x Lanczos, tests/photo_transformed.rs), each no wider than the one
/// above, are passed over up to this many rows under a plate of [`PLATE_MIN_ROWS`]: a base
/// ellipse whose middle rows hold their extent that long sinks 8 rows and more below them.
pub const PLATE_ROUNDED_ROWS: usize = 4;

/// Below its ragged rows, rows of at most this share of a plate's pixels (specks of noise
/// hanging from it) are passed over, up to this many rows.
pub const PLATE_SPECK_SHARE: f64 = 0.25;
pub const PLATE_SPECK_ROWS: usize = 8;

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

/// The plate at the bottom of the body whose lowest row is `lowest`: its bottom row is
/// `lowest` or one of the [`PLATE_RAGGED_ROWS`] above it (or of the [`PLATE_SPECK_ROWS`]
/// where only specks lie below), the rows below that lying within its extent.
pub fn find_plate(img: &BinaryImage, lowest: usize) -> Option<Plate> {
    let count = |r: usize| {
        img.pixels[r * img.width..(r + 1) * img.width]
            .iter()
            .filter(|&&v| v)
            .count()
    };
    (0..=PLATE_SPECK_ROWS.min(lowest)).find_map(|skip| {
        let bottom = lowest - skip;
        // Past the ragged rows, only specks hang below a plate, or the rounded corners of
        // a soft one's bottom (each row no wider than the one above it), or a corner eaten
        // on one side (a shadow over the plate's end: tests/photo_transformed.rs's r6047
        // at 1.6x, 6 rows), the other side's edge holding the plate's.
        let specks = (bottom + 1..=lowest)
            .all(|r| count(r) as f64 <= PLATE_SPECK_SHARE * count(bottom) as f64);
        let below = || (bottom + 1..=lowest).filter_map(|r| img.row_extent(r));
        let narrowing =
            (bottom + 1..=lowest).all(|r| match (img.row_extent(r - 1), img.row_extent(r)) {
                (Some((l0, r0)), Some((l, rt))) => l >= l0 && rt <= r0,
                _ => true,
            });
        let plate = plate_from(img, bottom)?;
        let rounded = narrowing && skip <= PLATE_ROUNDED_ROWS;
        let corner = narrowing
            && (below().all(|(l, _)| l <= plate.left + PLATE_EDGE_PX)
                || below().all(|(_, rt)| rt + PLATE_EDGE_PX >= plate.right));
        if skip > PLATE_RAGGED_ROWS && !specks && !rounded && !corner {
            return None;
        }
        if skip > PLATE_RAGGED_ROWS && !specks && plate.rows < PLATE_MIN_ROWS {
            return None;
        }
        let inside = (bottom + 1..=lowest).all(|r| {
            img.row_extent(r).is_none_or(|(l, rt)| {
                l + PLATE_EDGE_PX >= plate.left && rt <= plate.right + PLATE_EDGE_PX
            })
        });
        inside.then_some(plate)
    })
}

/// The plate whose bottom row is `bottom`, if the rows from it up hold its extent for at
/// least [`PLATE_MIN_ROWS`] rows and the body goes on above them (no wider than the plate).
fn plate_from(img: &BinaryImage, bottom: usize) -> Option<Plate> {
    let (l0, r0) = img.row_extent(bottom)?;
    let near = |a: usize, b: usize| a.abs_diff(b) <= PLATE_EDGE_PX;
    let mut top = bottom;
    while top > 0 {
        match img.row_extent(top - 1) {
            Some((l, r)) if near(l, l0) && near(r, r0) => top -= 1,
            _ => break,
        }
    }
    let rows = bottom + 1 - top;
    let above = top.checked_sub(1).and_then(|r| img.row_extent(r))?;
    // Thinner, it is a plate where the heap above it stands well inside its ends (or the
    // row above that twice as far, past the plate's partly covered top row).
    let step = |(l, r): (usize, usize), px: usize| l >= l0 + px && r + px <= r0;
    let above2 = top.checked_sub(2).and_then(|r| img.row_extent(r));
    let stepped = step(above, PLATE_STEP_PX) || above2.is_some_and(|a| step(a, 2 * PLATE_STEP_PX));
    let thick = rows >= PLATE_MIN_ROWS || (rows >= PLATE_THIN_ROWS && stepped);
    (thick && above.0 + PLATE_EDGE_PX >= l0 && above.1 <= r0 + PLATE_EDGE_PX).then_some(Plate {
        top_row: top,
        rows,
        left: l0,
        right: r0,
    })
}

/// Whether `plate` may be the heap's own foot: at most [`PLATE_BLUR_ROWS`] thick, and the
/// body's row above it reaches within [`PLATE_STICK_PX`] of its ends on a side. Such a band
/// is read as the foot (its bottom the base line), and the reading is warned of. A band too
/// thin for a plate on its extent alone, under a body cut to the mirror of one side
/// (`shadow`), holds its extent on that one side's say: it may be the foot too.
pub fn may_be_foot(img: &BinaryImage, plate: &Plate, one_sided: bool) -> bool {
    let Some((l, r)) = plate.top_row.checked_sub(1).and_then(|a| img.row_extent(a)) else {
        return false;
    };
    let stick = (l.saturating_sub(plate.left)).min(plate.right.saturating_sub(r));
    (one_sided && plate.rows < PLATE_MIN_ROWS)
        || (plate.rows <= PLATE_BLUR_ROWS && stick < PLATE_STICK_PX)
}

/// The most a sharp foot's corner moves in over a band that holds its extent, pixels:
/// [`PLATE_EDGE_PX`] a side either way, and the pixel and a half by which the segmentation
/// holds a sharp corner out over its last rows (3.2 px over 5 rows at 57 deg, seed 83 of
/// tests/photo_random.rs).
pub const FOOT_HOLD_PX: f64 = 4.0;

/// A band the blur and the flank lines leave undecided is read over the plate after all
/// where, read as the foot, the equal-area and profile estimates lie this far apart, deg,
/// and read over the plate within half of it. Of 720 random pictures (tests/photo_random.rs)
/// the 19 undecided bands that are feet lie 0.03-0.82 deg apart read as the foot; the two
/// that are thin plates under a blurred foot 1.11 and 1.32 (0.25 and 0.03 over the plate),
/// read as the foot 2.0 and 2.6 deg high.
pub const BAND_DISAGREE_DEG: f64 = 1.0;

/// A blur of sd sigma spreads an edge over this many sigmas a side.
pub const BLUR_REACH_SD: f64 = 2.5;

/// Whether a band that may be the foot ([`may_be_foot`]) is a plate, from where the heap's
/// flank lines (fitted clear of the foot; `z = a + b |u|` in pixels above the base line of
/// the foot reading, one per flank) meet the band's bottom (where a sharp foot's corners
/// lie) and its top (`top_z_px` above the bottom: where a plate's heap stands), and the
/// picture's blur (`blur_px`, sd). A band ending within [`PLATE_STICK_PX`] and the blur's
/// reach of the lines' base crossing may be the foot: a steep foot's corners move in by
/// under a pixel a row, and the segmentation holds a sharp corner's extent over its last
/// rows, so such a band stays undecided (read as the foot, warned of). Otherwise, reaching
/// more than that past the crossing of its top, it is a plate wider than the heap's foot;
/// ending there, a plate covered to its rim, or a foot whose corners a blur took back to
/// there: a foot only if the blur reaches over the band's rows ([`BLUR_REACH_SD`] sigmas
/// and the [`PLATE_RAGGED_ROWS`]).
pub fn band_is_plate(
    band_half_px: f64,
    rows: usize,
    top_z_px: f64,
    lines: &[(f64, f64)],
    blur_px: Option<f64>,
) -> bool {
    if lines.is_empty() || lines.iter().any(|&(_, b)| b.is_nan() || b >= 0.0) {
        return false;
    }
    let n = lines.len() as f64;
    let cross = |z: f64| lines.iter().map(|&(a, b)| (z - a) / b).sum::<f64>() / n;
    let (top, foot) = (cross(top_z_px), cross(0.0));
    let reach = blur_px.unwrap_or(0.0) * BLUR_REACH_SD;
    let stick = PLATE_STICK_PX as f64;
    // A band a steep foot's corner could hold, ending where that corner would.
    if foot - top <= FOOT_HOLD_PX && (band_half_px - foot).abs() <= stick + reach {
        false
    } else if band_half_px > top + stick + reach {
        true
    } else if band_half_px + stick >= top {
        blur_px.is_some_and(|_| rows as f64 > reach + PLATE_RAGGED_ROWS as f64 + 1.0)
    } else {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_band_reaching_past_where_the_flanks_meet_its_top_or_too_thick_for_the_blur_is_a_plate() {
        // A 40 deg heap standing on an 8-row band: its flank lines cross the band's top at
        // 150 px from the middle.
        let b = -40f64.to_radians().tan();
        let a = 8.0 - b * 150.0;
        let lines = [(a, b), (a, b)];
        // Wider than the heap's foot by 10 px a side: a plate in a sharp picture; a blur of
        // 3 px can push a foot's band 7.5 px out, not 15.
        assert!(band_is_plate(160.0, 8, 8.0, &lines, Some(0.3)));
        assert!(!band_is_plate(160.0, 8, 8.0, &lines, Some(3.0)));
        assert!(band_is_plate(165.0, 8, 8.0, &lines, Some(3.0)));
        // Ending where the flanks meet its top: a plate in a sharp picture, undecided where a
        // blur of 2.5 px reaches over 8 rows (2.5 sd a side and the ragged rows: 9.25).
        assert!(band_is_plate(151.0, 8, 8.0, &lines, Some(0.3)));
        assert!(!band_is_plate(151.0, 8, 8.0, &lines, Some(2.5)));
        assert!(!band_is_plate(151.0, 8, 8.0, &lines, None));
        // Specks hanging 3 rows below the band lift the foot reading's base line: its top
        // then lies 11 rows up.
        let low = [(a + 3.0, b), (a + 3.0, b)];
        assert!(band_is_plate(151.0, 8, 11.0, &low, Some(0.3)));
        // Inside the crossing (a foot's own rows): not read as a plate.
        assert!(!band_is_plate(140.0, 8, 8.0, &lines, Some(0.3)));
    }

    /// A heap on a band of `rows` rows 380 px wide, under which `shrink` rows each lose
    /// `step` px a side (a soft plate's rounded bottom, or a base ellipse's front).
    fn band_with_bottom(rows: usize, shrink: usize, step: usize) -> (BinaryImage, usize) {
        let (w, top) = (600, 100);
        let mut img = BinaryImage::new(w, top + rows + shrink + 2);
        let c = w / 2;
        let mut fill = |r: usize, half: usize| {
            for x in c - half..c + half {
                img.pixels[r * w + x] = true;
            }
        };
        for r in 0..top {
            fill(r, 30 + r * 3 / 2);
        }
        for r in top..top + rows {
            fill(r, 190);
        }
        for k in 1..=shrink {
            fill(top + rows - 1 + k, 190 - k * step);
        }
        (img, top + rows + shrink - 1)
    }

    #[test]
    fn a_soft_plates_rounded_bottom_is_passed_over_and_an_ellipses_front_is_not() {
        // Three rows rounded by a pixel a side each (1.6x Lanczos): the plate is found.
        let (img, lowest) = band_with_bottom(8, 3, 1);
        // (The first rounded row, a pixel in, is within the band's extent: its bottom.)
        let p = find_plate(&img, lowest).expect("the plate over its rounded bottom");
        assert_eq!((p.top_row, p.rows, p.right + 1 - p.left), (100, 9, 378));
        // Four rounded rows are passed over too, five are not.
        let (img, lowest) = band_with_bottom(8, 4, 1);
        assert!(find_plate(&img, lowest).is_some());
        let (img, lowest) = band_with_bottom(8, PLATE_ROUNDED_ROWS + 2, 1);
        assert_eq!(find_plate(&img, lowest), None);
        // Eight rows shrinking below the band: the front of a base ellipse, no plate.
        let (img, lowest) = band_with_bottom(6, 8, 3);
        assert_eq!(find_plate(&img, lowest), None);
    }

    #[test]
    fn a_plates_corner_eaten_on_one_side_is_passed_over() {
        // A 19-row plate whose last 6 rows lose 20 px more each on the left (a shadow over
        // its end), the right edge holding: the plate over the 13 rows above them.
        let (mut img, lowest) = band_with_bottom(19, 0, 0);
        let w = img.width;
        for k in 0..6 {
            let r = lowest - 5 + k;
            for x in 300 - 190..300 - 190 + 20 * (k + 1) {
                img.pixels[r * w + x] = false;
            }
        }
        let p = find_plate(&img, lowest).expect("the plate over its eaten corner");
        assert_eq!((p.top_row, p.rows, p.right + 1 - p.left), (100, 13, 380));
        // Eaten on both sides, it is no plate's bottom (an ellipse's front).
        for k in 0..6 {
            let r = lowest - 5 + k;
            for x in 300 + 190 - 20 * (k + 1)..300 + 190 {
                img.pixels[r * w + x] = false;
            }
        }
        assert_eq!(find_plate(&img, lowest), None);
    }

    #[test]
    fn a_steep_foots_band_ending_at_its_corners_stays_undecided() {
        // A 57 deg heap whose corners lie 134 px from the middle: over a 5-row band they
        // move 3.2 px, which the segmentation can hold. A band ending there may be the
        // foot, and so may one ending where the flanks meet its top, 3.2 px in (a plate
        // covered to its rim): both are read as the foot and warned of. A 10-row band is no
        // foot's (6.5 px), nor is a 5-row band 8 px past the corners.
        let b = -57f64.to_radians().tan();
        let a = -b * 134.0;
        let lines = [(a, b), (a, b)];
        assert!(!band_is_plate(133.5, 5, 5.0, &lines, Some(0.3)));
        assert!(!band_is_plate(130.8, 5, 5.0, &lines, Some(0.3)));
        assert!(band_is_plate(127.5, 10, 10.0, &lines, Some(0.3)));
        assert!(band_is_plate(142.0, 5, 5.0, &lines, Some(0.3)));
    }
}
