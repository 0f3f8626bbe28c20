//! The host-side image of a figure, re-exported from `image/` (where the RGBA buffer, PNG and
//! APNG files and the golden comparison now live) for the code that still says
//! `render::canvas`.

pub use crate::image::apng::write_apng;
pub use crate::image::golden::{
    check_golden, check_golden_with, diff, golden_failure_dir, update_requested, ImageDiff,
};
pub use crate::image::png_io::{encode_png, read_png, write_png};
pub use crate::image::rgba::Rgba;
