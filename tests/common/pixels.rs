//! Pixel counts over a canvas, for the figure and image tests.

use repose::image::Rgba;

/// Not white: text, lines, marks.
pub fn is_ink(c: [u8; 4]) -> bool {
    c != [255, 255, 255, 255]
}

/// Pixels of `img` inside [x0, x1) x [y0, y1) that satisfy `f`.
pub fn count(img: &Rgba, x0: u32, y0: u32, x1: u32, y1: u32, f: impl Fn([u8; 4]) -> bool) -> usize {
    let mut n = 0;
    for y in y0..y1.min(img.height) {
        for x in x0..x1.min(img.width) {
            if f(img.get(x, y)) {
                n += 1;
            }
        }
    }
    n
}
