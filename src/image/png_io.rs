//! PNG stills in and out: 8-bit RGBA with an sRGB chunk (figures, charts, golden images),
//! 8-bit grey (silhouettes), and the samples of any PNG as stored (the measurement of a
//! photograph binarises them itself).

use std::fs::File;
use std::io::BufReader;
use std::path::Path;

use anyhow::{bail, ensure, Context};

use super::atomic::write_atomic;
use super::rgba::Rgba;

/// A PNG encoder for `width` x `height` 8-bit RGBA marked as sRGB (perceptual intent).
pub(super) fn rgba_encoder<W: std::io::Write>(
    w: W,
    width: u32,
    height: u32,
) -> png::Encoder<'static, W> {
    let mut enc = png::Encoder::new(w, width, height);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    enc
}

/// Encode `img` as an 8-bit RGBA PNG with an sRGB chunk.
pub fn encode_png(img: &Rgba) -> anyhow::Result<Vec<u8>> {
    ensure!(
        img.data.len() == img.pixels() * 4,
        "RGBA buffer for {}x{} has {} bytes",
        img.width,
        img.height,
        img.data.len()
    );
    let mut out = Vec::new();
    {
        let enc = rgba_encoder(&mut out, img.width, img.height);
        let mut writer = enc.write_header().context("cannot write PNG header")?;
        writer
            .write_image_data(&img.data)
            .context("cannot encode PNG image data")?;
        writer.finish().context("cannot finish PNG")?;
    }
    Ok(out)
}

/// Write `img` to `path` as an 8-bit RGBA sRGB PNG, atomically (temporary file, then rename).
pub fn write_png(path: &Path, img: &Rgba) -> anyhow::Result<()> {
    let bytes = encode_png(img).with_context(|| format!("cannot encode {}", path.display()))?;
    Ok(write_atomic(path, &bytes)?)
}

/// Read a PNG into RGBA. Grey, grey + alpha, RGB and RGBA are accepted (palette images and
/// 16-bit or sub-byte depths too: they are expanded and reduced to 8 bits); missing alpha
/// becomes 255. Of an animated PNG only the default image is read. Errors name the path.
pub fn read_png(path: &Path) -> anyhow::Result<Rgba> {
    let file = File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    decode_png(BufReader::new(file)).with_context(|| format!("cannot read PNG {}", path.display()))
}

fn decode_png<R: std::io::Read>(r: R) -> anyhow::Result<Rgba> {
    let mut dec = png::Decoder::new(r);
    dec.set_transformations(png::Transformations::normalize_to_color8());
    let mut reader = dec.read_info()?;
    check_size(reader.info().width, reader.info().height)?;
    let mut buf = vec![0; reader.output_buffer_size()];
    let frame = reader.next_frame(&mut buf)?;
    ensure!(
        frame.bit_depth == png::BitDepth::Eight,
        "unsupported bit depth {:?}",
        frame.bit_depth
    );
    let (w, h) = (frame.width, frame.height);
    let channels = match frame.color_type {
        png::ColorType::Grayscale => 1,
        png::ColorType::GrayscaleAlpha => 2,
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        other => bail!("unsupported colour type {other:?}"),
    };
    let mut data = Vec::with_capacity(w as usize * h as usize * 4);
    for row in buf.chunks(frame.line_size).take(h as usize) {
        for px in row[..w as usize * channels].chunks_exact(channels) {
            let rgba = match channels {
                1 => [px[0], px[0], px[0], 255],
                2 => [px[0], px[0], px[0], px[1]],
                3 => [px[0], px[1], px[2], 255],
                _ => [px[0], px[1], px[2], px[3]],
            };
            data.extend_from_slice(&rgba);
        }
    }
    Rgba::from_raw(w, h, data)
}

/// Encode `width` x `height` 8-bit grey samples (row-major, top row first, no padding) as a
/// greyscale PNG without colour chunks.
pub fn encode_grey(width: u32, height: u32, data: &[u8]) -> Result<Vec<u8>, png::EncodingError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width, height);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header()?;
        writer.write_image_data(data)?;
        writer.finish()?;
    }
    Ok(out)
}

/// The most pixels a PNG may have to be decoded (2^26, 67 Mpx: a 50 MP photograph fits, a
/// 20,000 x 20,000 picture does not). The header is read first and a larger image refused
/// before its buffer (up to 8 bytes a pixel) is allocated.
pub const MAX_DECODE_PIXELS: u64 = 1 << 26;

/// A picture past [`MAX_DECODE_PIXELS`], refused from its header.
#[derive(Debug, thiserror::Error)]
#[error(
    "{width} x {height} pixels is over the {MAX_DECODE_PIXELS} pixels a picture may have here \
     (image::png_io::MAX_DECODE_PIXELS); scale the picture down"
)]
pub struct TooLarge {
    pub width: u32,
    pub height: u32,
}

/// A header's size, refused past [`MAX_DECODE_PIXELS`] (every picture reader's bound).
pub fn check_size(width: u32, height: u32) -> Result<(), TooLarge> {
    if width as u64 * height as u64 > MAX_DECODE_PIXELS {
        return Err(TooLarge { width, height });
    }
    Ok(())
}
