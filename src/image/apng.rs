//! Animated PNG (APNG) files: the video of a run, made from its frame PNGs, looping forever.

use std::path::{Path, PathBuf};

use anyhow::{ensure, Context};

use super::atomic::write_atomic;
use super::png_io::{read_png, rgba_encoder};

/// The frame delay `1 / fps` seconds as the closest fraction `num / den` with 16-bit terms,
/// as APNG stores it.
fn frame_delay(fps: f64) -> anyhow::Result<(u16, u16)> {
    ensure!(
        fps.is_finite() && fps > 0.0,
        "frame rate must be positive and finite, got {fps}"
    );
    let delay = 1.0 / fps;
    let mut best = (1u16, 1u16);
    let mut best_err = f64::INFINITY;
    for den in 1..=u16::MAX {
        let num = (delay * den as f64).round();
        if !(1.0..=u16::MAX as f64).contains(&num) {
            continue;
        }
        let err = (num / den as f64 - delay).abs();
        if err < best_err {
            best_err = err;
            best = (num as u16, den);
            if err <= delay * 1e-12 {
                break;
            }
        }
    }
    ensure!(
        best_err.is_finite(),
        "frame rate {fps} cannot be stored in an APNG"
    );
    Ok(best)
}

/// Write the PNG files `frames` (in order) as one animated PNG at `path`, `fps` frames a
/// second, looping forever, atomically. Every frame is converted to 8-bit RGBA and all must
/// have the size of the first (the error names the first that does not). One frame gives a
/// valid one-frame APNG; an empty list is an error. The first frame is also the default
/// image that viewers without APNG support show. Frames are read one at a time, so only the
/// compressed animation is held in memory.
pub fn write_apng(path: &Path, frames: &[PathBuf], fps: f64) -> anyhow::Result<()> {
    ensure!(
        !frames.is_empty(),
        "no frames to write into {}",
        path.display()
    );
    let (num, den) =
        frame_delay(fps).with_context(|| format!("cannot write {}", path.display()))?;
    let n = u32::try_from(frames.len()).context("too many frames")?;
    let first = read_png(&frames[0])?;
    let (w, h) = (first.width, first.height);
    let mut out = Vec::new();
    {
        let ctx = || format!("cannot encode APNG {}", path.display());
        let mut enc = rgba_encoder(&mut out, w, h);
        enc.set_animated(n, 0).with_context(ctx)?;
        enc.set_frame_delay(num, den).with_context(ctx)?;
        let mut writer = enc.write_header().with_context(ctx)?;
        writer.write_image_data(&first.data).with_context(ctx)?;
        drop(first);
        for f in &frames[1..] {
            let img = read_png(f)?;
            ensure!(
                (img.width, img.height) == (w, h),
                "frame {} is {}x{}, but the first frame {} is {w}x{h}",
                f.display(),
                img.width,
                img.height,
                frames[0].display()
            );
            writer.write_image_data(&img.data).with_context(ctx)?;
        }
        writer.finish().with_context(ctx)?;
    }
    Ok(write_atomic(path, &out)?)
}
