//! A foot wider on one side than the other: a shadow of the heap's own tone beside one
//! flank's foot (a dark heap lit from a side, its shadow on a lighter wall or table). No
//! grey level parts them there, so the outline does: a heap poured from a funnel is the same
//! both sides of its axis, and a shadow only ever adds to one side. The axis is read off the
//! body's upper rows (a shadow reaches a third of the way up at most); where the rows round
//! the foot's most one-sided stand out on one side by more than [`ONE_SIDED_SHARE`] of the
//! half-width (reaching past the base's end), or by [`BUMP_SHARE`] as a bump above a foot
//! whose sides agree, that side is cut back to the mirror of the other, row by row, from the
//! most one-sided row down and up until the two sides agree within [`AGREE_PX`]. The share of the
//! body cut is a soft check (`one_sided_foot`): the angle is given, with the warning.

use super::checks::limits::FOOT_WARN;
use super::BinaryImage;

/// A foot whose one side stands out past the other's by this share of their mean
/// half-width is one-sided: a cone drawn to the pixel keeps its sides within a pixel or
/// two, a shadow of the heap's tone adds a quarter to a half of the base radius.
pub const ONE_SIDED_SHARE: f64 = 0.2;
/// ... and by at least this many pixels, either way.
pub const ONE_SIDED_MIN_PX: f64 = 4.0;
/// A foot is one-sided too by this share where the stand-out is a bump that closes again at
/// the base, the other side's foot reaching the base's end (a soft shadow beside the lower
/// flank, its dark core taken, its fringe not: 0.88 deg high, seed 5037 of
/// tests/photo_random.rs).
pub const BUMP_SHARE: f64 = 0.08;
/// ... with its most one-sided row this share of the height above the body's lowest.
pub const BUMP_ABOVE: f64 = 0.15;
/// The rows cut are those where the wide side stands out by more than this, pixels (over a
/// running median of [`SMOOTH_ROWS`] rows: an edge's noise is a pixel a side).
pub const AGREE_PX: f64 = 1.5;
pub const SMOOTH_ROWS: usize = 5;
/// The axis is the median middle of the rows between these shares of the body's height
/// above its lowest row (above a shadow's reach, below a rounded top's few rows).
const AXIS_ROWS: [f64; 2] = [0.55, 0.9];
/// The most one-sided row is looked for in this share of the body's rows above its lowest (the
/// base line of a level view, the centre line of a tilted one's base ellipse).
const FOOT_ROWS: f64 = 0.3;
/// Above this share of the height the sides must agree: one side wider all the way up is
/// a heap poured off its axis or a wrong body, for the checks to refuse, not a shadow.
const UPPER_AGREE: f64 = 0.5;

/// What was cut from a one-sided foot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cut {
    /// The side cut: `true` the right.
    pub right: bool,
    /// The pixels cut, and their share of the body's.
    pub pixels: usize,
    pub share: f64,
}

/// Each row's outer extent `(left, right + 1)` in pixel edges, `None` where it is empty.
fn extents(img: &BinaryImage) -> Vec<Option<(f64, f64)>> {
    (0..img.height)
        .map(|r| img.row_extent(r).map(|(l, rt)| (l as f64, (rt + 1) as f64)))
        .collect()
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(v[v.len() / 2])
}

/// Cut a one-sided foot back to the mirror of the other side, in a body over a base of
/// `base_px` pixels (known apart from the foot: `--pixel-mm`); `None` when the foot is not
/// one-sided, or its wide side reaches no farther from the axis than the base's end (a
/// foot lost on the narrow side, to a table of its tone or a lit side, leaves the other
/// side standing out as much: cut, the body would lose the heap's own foot; 25.6 deg for
/// 27.6, seed 3049 of tests/photo_random.rs). The image is then left as it was.
pub fn cut_one_sided_foot(img: &mut BinaryImage, base_px: f64) -> Option<Cut> {
    let ext = extents(img);
    let top = ext.iter().position(Option::is_some)?;
    let lowest = ext.iter().rposition(Option::is_some)?;
    let h = (lowest - top + 1) as f64;
    // The row `z` rows above the lowest.
    let row = |z: f64| lowest - (z.round() as usize).min(lowest - top);
    let (hi, lo) = (row(AXIS_ROWS[1] * h), row(AXIS_ROWS[0] * h));
    if lo < hi + 4 {
        return None;
    }
    let axis = median(
        (hi..=lo)
            .filter_map(|r| ext[r].map(|(l, rt)| 0.5 * (l + rt)))
            .collect(),
    )?;
    // How far the right side stands out past the left, each row (0 where empty).
    let d: Vec<f64> = ext
        .iter()
        .map(|e| e.map_or(0.0, |(l, rt)| (rt - axis) - (axis - l)))
        .collect();
    let smooth = |r: usize| {
        let (a, b) = (
            r.saturating_sub(SMOOTH_ROWS / 2).max(top),
            (r + SMOOTH_ROWS / 2).min(lowest),
        );
        median(d[a..=b].to_vec()).unwrap_or(0.0)
    };
    let foot_top = row(FOOT_ROWS * h);

    // The foot's row that stands out most on one side (a plate under the heap is as wide
    // both sides; a shadow lies above it).
    let widest = (foot_top..=lowest).max_by(|&a, &b| {
        let share = |r: usize| {
            let half = ext[r].map_or(0.0, |(l, rt)| 0.5 * (rt - l));
            smooth(r).abs() / half.max(1.0)
        };
        share(a).total_cmp(&share(b)).then(b.cmp(&a))
    })?;
    let excess = smooth(widest);
    let half = ext[widest].map_or(0.0, |(l, rt)| 0.5 * (rt - l));
    // The wide side's reach from the axis.
    let reach = (foot_top..=lowest)
        .filter_map(|r| ext[r].map(|(l, rt)| if excess > 0.0 { rt - axis } else { axis - l }))
        .fold(0.0, f64::max);
    let narrow = (foot_top..=lowest)
        .filter_map(|r| ext[r].map(|(l, rt)| if excess > 0.0 { axis - l } else { rt - axis }))
        .fold(0.0, f64::max);
    // A shadow reaching past the base's end, or a bump above a foot whose sides agree.
    let beyond = excess.abs() >= ONE_SIDED_SHARE * half && reach > FOOT_WARN[1] * 0.5 * base_px;
    let bump = excess.abs() >= BUMP_SHARE * half
        && (lowest - widest) as f64 >= BUMP_ABOVE * h
        && smooth(lowest).abs() <= 0.25 * excess.abs()
        && narrow >= FOOT_WARN[0] * 0.5 * base_px;
    if excess.abs() < ONE_SIDED_MIN_PX || !(beyond || bump) {
        return None;
    }
    let upper = row(UPPER_AGREE * h);
    if smooth(upper).abs() > 0.25 * excess.abs() {
        return None;
    }
    let right = excess > 0.0;
    let stands_out = |r: usize| {
        let s = smooth(r);
        (if right { s } else { -s }) > AGREE_PX
    };
    let mut first = widest;
    while first > top && stands_out(first - 1) {
        first -= 1;
    }
    let mut last = widest;
    while last < lowest && stands_out(last + 1) {
        last += 1;
    }
    let body = img.pixels.iter().filter(|&&v| v).count();
    let w = img.width;
    let mut pixels = 0;
    for (r, e) in ext.iter().enumerate().take(last + 1).skip(first) {
        let Some((l, rt)) = *e else { continue };
        let line = &mut img.pixels[r * w..(r + 1) * w];
        // A pixel whose centre lies past the mirror of the other side's edge is cut.
        for (c, v) in line.iter_mut().enumerate() {
            let x = c as f64 + 0.5;
            let past = if right {
                x > 2.0 * axis - l
            } else {
                x < 2.0 * axis - rt
            };
            if past && *v {
                *v = false;
                pixels += 1;
            }
        }
    }
    (pixels > 0).then(|| Cut {
        right,
        pixels,
        share: pixels as f64 / body as f64,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cone of half-width `r` and height `h` over row `base`, centred on `c`, with a
    /// wedge on its right from `reach` past the foot up to `up` of the height.
    fn cone(c: f64, r: f64, h: f64, reach: f64, up: f64) -> BinaryImage {
        let (w, rows) = (400, 200);
        let base = 180.0;
        let mut img = BinaryImage::new(w, rows);
        for y in 0..rows {
            let z = base - (y as f64 + 0.5);
            if z < 0.0 {
                continue;
            }
            let half = r * (1.0 - z / h);
            // The wedge's edge: from `reach` past the foot to the flank at `up` of the height.
            let outer = r + reach - (r * up + reach) * z / (up * h);
            for x in 0..w {
                let u = x as f64 + 0.5 - c;
                img.pixels[y * w + x] = u.abs() <= half || (u > 0.0 && u <= outer);
            }
        }
        img
    }

    #[test]
    fn a_wedge_beside_one_flank_is_cut_to_the_mirror_of_the_other() {
        let clean = cone(200.5, 100.0, 80.0, 0.0, 0.3);
        let mut img = cone(200.5, 100.0, 80.0, 40.0, 0.3);
        let cut = cut_one_sided_foot(&mut img, 200.0).expect("a one-sided foot");
        assert!(cut.right, "the wedge is on the right");
        // The wedge holds 40 x 24 / 2 = 480 px less the flank's own triangle: what is left
        // differs from the clean cone by a pixel a row at most over the cut rows.
        let diff = (0..img.pixels.len())
            .filter(|&i| img.pixels[i] != clean.pixels[i])
            .count();
        assert!(diff <= 30, "{diff} pixels differ from the clean cone");
        assert!(cut.pixels > 300, "{} pixels cut", cut.pixels);
    }

    #[test]
    fn a_wide_side_ending_within_the_base_is_left_alone() {
        // The same outline over a base of 280 px: its wide side (140 px from the axis) is
        // the heap's own foot, the other side's lost.
        let mut img = cone(200.5, 100.0, 80.0, 40.0, 0.3);
        let before = img.clone();
        assert_eq!(cut_one_sided_foot(&mut img, 280.0), None);
        assert_eq!(img, before);
        // Over 250 px it reaches past the base's end (by 1.12 of its radius): cut.
        assert!(cut_one_sided_foot(&mut img, 250.0).is_some());
    }

    /// The cone of [`cone`] with a bump on its right flank: standing out `out` px at
    /// `zc` rows above the base, closing `hw` rows above and below.
    fn bumped(zc: f64, hw: f64, out: f64) -> BinaryImage {
        let mut img = cone(200.5, 100.0, 80.0, 0.0, 0.3);
        let w = img.width;
        for y in 0..img.height {
            let z = 180.0 - (y as f64 + 0.5);
            let k = 1.0 - (z - zc).abs() / hw;
            if z < 0.0 || k <= 0.0 {
                continue;
            }
            let edge = 200.5 + 100.0 * (1.0 - z / 80.0) + out * k;
            for x in 200..w {
                img.pixels[y * w + x] |= (x as f64 + 0.5) <= edge;
            }
        }
        img
    }

    #[test]
    fn a_bump_above_a_foot_whose_sides_agree_is_cut() {
        // 12 px out at a quarter of the height, a sixth of the half-width there: cut (the
        // foot's two sides reach the base's ends), within a pixel a row of the clean cone.
        let clean = cone(200.5, 100.0, 80.0, 0.0, 0.3);
        let mut img = bumped(20.0, 12.0, 12.0);
        let cut = cut_one_sided_foot(&mut img, 200.0).expect("a bump cut");
        assert!(cut.right && cut.pixels > 100, "{cut:?}");
        let diff = (0..img.pixels.len())
            .filter(|&i| img.pixels[i] != clean.pixels[i])
            .count();
        assert!(diff <= 25, "{diff} pixels differ from the clean cone");
        // Low on the foot (4 rows up), a bump is no shadow's to tell: left alone.
        let mut low = bumped(4.0, 8.0, 12.0);
        let before = low.clone();
        assert_eq!(cut_one_sided_foot(&mut low, 200.0), None);
        assert_eq!(low, before);
        // Nor where the other side's foot ends short of the base's end (lost to the table).
        let mut img = bumped(20.0, 12.0, 12.0);
        assert_eq!(cut_one_sided_foot(&mut img, 240.0), None);
    }

    #[test]
    fn a_symmetric_cone_is_left_alone() {
        let mut img = cone(200.5, 100.0, 80.0, 0.0, 0.3);
        let before = img.clone();
        assert_eq!(cut_one_sided_foot(&mut img, 200.0), None);
        assert_eq!(img, before);
    }
}
