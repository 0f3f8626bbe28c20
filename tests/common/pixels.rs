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

/// A PNG with its IHDR size set to `w` x `h`, the chunk's CRC made again (so that a decoder
/// reads the size and the size checks are what refuse it).
pub fn png_with_size(png: &[u8], w: u32, h: u32) -> Vec<u8> {
    let mut out = png.to_vec();
    if out.len() >= 33 {
        out[16..20].copy_from_slice(&w.to_be_bytes());
        out[20..24].copy_from_slice(&h.to_be_bytes());
        let crc = crc32fast::hash(&out[12..29]);
        out[29..33].copy_from_slice(&crc.to_be_bytes());
    }
    out
}
