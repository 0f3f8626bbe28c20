//! Drawn silhouettes and small helpers shared by the measurement tests (tests/measure.rs,
//! tests/measure_png.rs).

use std::path::PathBuf;

use repose::measure::*;

pub const MM: f64 = 1e-3;

/// A silhouette of the profile `z <= f(u)` (u signed, m) over the footprint `|u| <= D/2`,
/// drawn by pixel centres. `pad` empty columns each side beyond the footprint, `extra_rows`
/// empty rows above the highest point, `below` rows below the base (filled when `fill_below`).
/// `centre_on_column_centre` puts the base centre on the middle of a column instead of a
/// column boundary.
pub struct Draw {
    pub d: f64,
    pub p: f64,
    pub hmax: f64,
    pub pad: usize,
    pub below: usize,
    pub fill_below: bool,
    pub centre_on_column_centre: bool,
}

impl Draw {
    pub fn new(d: f64, p: f64, hmax: f64) -> Self {
        Draw {
            d,
            p,
            hmax,
            pad: 20,
            below: 0,
            fill_below: false,
            centre_on_column_centre: false,
        }
    }

    pub fn draw(&self, f: impl Fn(f64) -> f64) -> Silhouette {
        let r = self.d / 2.0;
        let n = (r / self.p).ceil() as usize + self.pad;
        let (width, centre_col) = if self.centre_on_column_centre {
            (2 * n + 1, n as f64 + 0.5)
        } else {
            (2 * n, n as f64)
        };
        let base_row = (self.hmax / self.p).ceil() as usize + 5;
        let height = base_row + self.below;
        let mut image = BinaryImage::new(width, height);
        for row in 0..height {
            for col in 0..width {
                let u = (col as f64 + 0.5 - centre_col) * self.p;
                let v = if row < base_row {
                    let z = (base_row as f64 - row as f64 - 0.5) * self.p;
                    u.abs() <= r && z <= f(u)
                } else {
                    self.fill_below
                };
                image.set(col, row, v);
            }
        }
        Silhouette {
            image,
            pixel_m: self.p,
            base_row,
            centre_col,
        }
    }
}

pub fn tan_d(deg: f64) -> f64 {
    deg.to_radians().tan()
}

pub fn atan_d(x: f64) -> f64 {
    x.atan().to_degrees()
}

/// A file path under target/measure-test/, unique per test and process.
pub fn test_path(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("target")
        .join("measure-test");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(format!("{}-{}", std::process::id(), name))
}

/// Deterministic pseudo-random numbers in [0, 1) (no extra crates).
pub struct Lcg(pub u64);
impl Lcg {
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}
