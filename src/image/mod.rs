//! Image files, a leaf room (it imports nothing of ours): the 8-bit RGBA image (`rgba`), PNG
//! stills in and out (`png_io`), animated PNG (`apng`), the colour maps (`colormap`), the
//! golden-image comparison (`golden`) and the atomic write every output file goes through
//! (`atomic`). render, measure, output and study use it.

pub mod apng;
pub mod atomic;
pub mod colormap;
pub mod golden;
pub mod png_io;
pub mod rgba;

pub use apng::write_apng;
pub use atomic::{write_atomic, AtomicFile, WriteError};
pub use colormap::ColourMap;
pub use golden::{
    check_golden, check_golden_with, diff, golden_failure_dir, update_requested, ImageDiff,
};
pub use png_io::{encode_png, read_png, write_png};
pub use rgba::Rgba;
