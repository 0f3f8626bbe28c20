//! A picture of a heap measured (a photograph or a two-valued silhouette): read, binarised
//! (`photo`, `segment`), its body picked (`body`), its base line found (the body's bottom,
//! a plate under it, or the centre line of the base ellipse a tilted camera sees: `plate`,
//! `tilt`), measured (`angle`), corrected for the camera's tilt, and checked (`checks`).
//! A picture that fails a hard check is refused with the reason; one that fails a soft one
//! is measured with the check named.

use std::path::Path;

use serde::Serialize;

use super::base::{base_line, Base, BaseSeen};
use super::body::Border;
use super::checks::{self, Check, Facts};
use super::photo::Grey;
use super::plate::Plate;
use super::tilt::{self, Ellipse};
use super::{
    aggregate, check_diameter, check_pixel, measure_silhouette, AzimuthMeasurement, BinaryImage,
    HeapMeasurement, MeasureError, Silhouette,
};

/// Fraction of the foreground rows (the lowest ones) whose horizontal extent gives the
/// auto-detected base centre.
const CENTRE_ROWS_FRACTION: f64 = 0.05;
/// The largest pixel a picture may be given, m (a metre a pixel is no photograph of a heap).
pub const MAX_PIXEL_M: f64 = 1.0;
/// The largest base a picture may be given, m.
pub const MAX_BASE_M: f64 = 100.0;

/// Options for measuring a picture (a photograph of a real heap included).
#[derive(Clone, Debug, Default)]
pub struct PngOptions {
    /// Pixel edge length in the object plane, m (finite, > 0). None: the base diameter over
    /// the width of the heap's foot (or its plate).
    pub pixel_m: Option<f64>,
    /// Base diameter D, m (finite, > 0).
    pub base_diameter_m: f64,
    /// `true`: the heap is dark on a bright ground; `false`: its side is found.
    pub invert: bool,
    /// Luminance threshold on the 0-255 scale (16-bit samples are divided by 257). None:
    /// 127 for a two-valued picture, a segmentation for a photograph.
    pub threshold: Option<u8>,
    /// Base surface = bottom edge of row `base_row - 1`; `None`: found.
    pub base_row: Option<usize>,
    /// Base centre, pixel units from the left edge of column 0; `None`: the foot's middle.
    pub centre_col: Option<f64>,
    /// Only this rectangle `[x0, y0, x1, y1]` (pixels, x1 and y1 excluded) is looked at.
    pub roi: Option<[usize; 4]>,
    /// A pixel `(column, row)` inside the heap.
    pub heap_point: Option<(usize, usize)>,
}

/// What a picture's measurement says of itself.
#[derive(Clone, Debug, Serialize)]
pub struct Verdict {
    /// "measured", "measured with warnings" or "refused".
    pub status: &'static str,
    /// "high" when every check passed, "low" when a soft one failed, "none" when refused.
    pub confidence: &'static str,
    /// The reason of a refusal.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// The checks that warned, one line each.
    pub warnings: Vec<String>,
    /// Every check with its value and limits.
    pub checks: Vec<Check>,
    /// The equal-area angle's error bar, degrees: its change for a base line one row off
    /// (the base line is found to the row; the check `resolution`). None when refused.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub angle_uncertainty_deg: Option<f64>,
    /// The camera's tilt over the base plane, degrees, when the base was seen as an
    /// ellipse (the angles are corrected for it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub camera_tilt_deg: Option<f64>,
    /// The base line the heap was measured over (None where no body was found).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub base: Option<BaseSeen>,
}

/// A picture looked at: what was found, measured and checked, refused or not.
pub struct Inspection {
    pub picture: Grey,
    pub silhouette: Option<Silhouette>,
    pub measurement: Option<HeapMeasurement>,
    /// The plate under the heap, when the base was found as one.
    pub plate: Option<Plate>,
    /// The foot's first and last columns.
    pub foot: Option<(usize, usize)>,
    pub verdict: Verdict,
}

/// A picture measured: the measurement, the silhouette it was taken on and the picture.
pub struct MeasuredPicture {
    pub measurement: HeapMeasurement,
    pub silhouette: Silhouette,
    pub picture: Grey,
    pub plate: Option<Plate>,
    pub verdict: Verdict,
}

/// Measure one picture (see [`inspect_picture`]); a refused picture is an error
/// ([`MeasureError::NotAHeap`], with the reason).
pub fn measure_png(path: &Path, opts: &PngOptions) -> Result<HeapMeasurement, MeasureError> {
    Ok(measure_picture(path, opts)?.measurement)
}

/// As [`measure_png`], keeping the silhouette, the picture and the checks.
pub fn measure_picture(path: &Path, opts: &PngOptions) -> Result<MeasuredPicture, MeasureError> {
    let i = inspect_picture(path, opts)?;
    match (i.verdict.reason.clone(), i.measurement, i.silhouette) {
        (None, Some(measurement), Some(silhouette)) => Ok(MeasuredPicture {
            measurement,
            silhouette,
            picture: i.picture,
            plate: i.plate,
            verdict: i.verdict,
        }),
        (why, _, _) => Err(MeasureError::NotAHeap {
            path: path.to_path_buf(),
            why: why.unwrap_or_else(|| "no measurement".into()),
        }),
    }
}

/// Check the options that need no picture: the pixel and the base, bounded.
fn check_options(opts: &PngOptions) -> Result<(), MeasureError> {
    if let Some(p) = opts.pixel_m {
        check_pixel(p)?;
        if p > MAX_PIXEL_M {
            return Err(MeasureError::BadPixelSize(p));
        }
    }
    check_diameter(opts.base_diameter_m)?;
    if opts.base_diameter_m > MAX_BASE_M {
        return Err(MeasureError::BadBaseDiameter(opts.base_diameter_m));
    }
    Ok(())
}

/// Check the options that name pixels against the picture's size.
fn check_pixels(opts: &PngOptions, w: usize, h: usize) -> Result<(), String> {
    if let Some([x0, y0, x1, y1]) = opts.roi {
        if !(x0 < x1 && y0 < y1 && x1 <= w && y1 <= h) {
            return Err(format!(
                "--roi {x0},{y0},{x1},{y1}: must be x0 < x1 <= {w} and y0 < y1 <= {h} (the \
                 picture is {w} x {h})"
            ));
        }
    }
    if let Some((x, y)) = opts.heap_point {
        let [x0, y0, x1, y1] = opts.roi.unwrap_or([0, 0, w, h]);
        if !(x0..x1).contains(&x) || !(y0..y1).contains(&y) {
            return Err(format!(
                "--heap-point {x},{y}: outside the picture (or --roi) {x0}..{x1} x {y0}..{y1}"
            ));
        }
    }
    if let Some(b) = opts.base_row {
        if b == 0 || b > h {
            return Err(format!(
                "--base-row {b}: outside the picture (the base surface is the bottom edge of \
                 row base-row - 1: 1 to {h})"
            ));
        }
    }
    if let Some(c) = opts.centre_col {
        if !(c.is_finite() && (0.0..=w as f64).contains(&c)) {
            return Err(format!(
                "--centre-col {c}: outside the picture (columns 0 to {w})"
            ));
        }
    }
    Ok(())
}

/// Look at a picture: binarise it, pick the heap's body, find its base, measure and check.
/// A refusal (no heap, a body cut by the frame, a failed hard check) is in the verdict,
/// with what was found so far; errors are for files and options.
pub fn inspect_picture(path: &Path, opts: &PngOptions) -> Result<Inspection, MeasureError> {
    check_options(opts)?;
    let grey = super::photo::read_grey(path)?;
    let bad_flag = |why: String| MeasureError::BadFlag {
        path: path.to_path_buf(),
        why,
    };
    check_pixels(opts, grey.width, grey.height).map_err(bad_flag)?;
    if let Some(p) = opts.pixel_m {
        let base_px = opts.base_diameter_m / p;
        if base_px > grey.width as f64 + 1e-6 {
            return Err(MeasureError::InFile {
                path: path.to_path_buf(),
                cause: Box::new(MeasureError::BaseWiderThanImage {
                    base_diameter_m: opts.base_diameter_m,
                    base_px,
                    centre_col: opts.centre_col.unwrap_or(0.5 * grey.width as f64),
                    width: grey.width,
                }),
            });
        }
    }
    let refused = |picture: Grey, why: String| Inspection {
        picture,
        silhouette: None,
        measurement: None,
        plate: None,
        foot: None,
        verdict: refused_verdict(why, Vec::new()),
    };
    let [x0, y0, x1, y1] = opts.roi.unwrap_or([0, 0, grey.width, grey.height]);
    let crop = crop(&grey, [x0, y0, x1, y1]);
    let point = opts.heap_point.map(|(x, y)| (x - x0, y - y0));
    let (fg, how) =
        match super::photo::binarise(&crop, opts.threshold, opts.invert.then_some(true), point) {
            Ok(b) => b,
            Err(why) => return Ok(refused(grey, why)),
        };
    if fg.count() == 0 {
        return Err(MeasureError::NoForeground {
            path: path.to_path_buf(),
            threshold: how.threshold.unwrap_or(super::photo::BINARY_THRESHOLD),
            invert: how.dark_heap,
        });
    }
    let border = Border {
        bottom: how.border.bottom.filter(|_| opts.base_row.is_none()),
        ..how.border
    };
    let body = match super::body::pick(&fg, point, !how.photo, border) {
        Ok(b) => b,
        Err(why) => return Ok(refused(grey, why)),
    };
    let mut img = uncrop(&body, grey.width, grey.height, x0, y0);
    let cut = opts
        .pixel_m
        .filter(|_| how.photo)
        .and_then(|p| super::shadow::cut_one_sided_foot(&mut img, opts.base_diameter_m / p));
    let table_row = how.table_row.map(|t| t + y0);
    let in_file = |e: MeasureError| MeasureError::InFile {
        path: path.to_path_buf(),
        cause: Box::new(e),
    };
    let base = base_line(
        &mut img,
        opts,
        how.photo.then(|| (&grey, how.edge_step.unwrap_or(0.0))),
        table_row,
        cut.is_some(),
    )
    .map_err(in_file)?;
    let bad_row = |e: MeasureError| match (e, opts.base_row) {
        (MeasureError::BadBaseRow { .. }, Some(b)) => {
            bad_flag(format!("--base-row {b}: no heap above it"))
        }
        (e, _) => in_file(e),
    };
    // (The mask is kept only where a band may yet be read again as a plate.)
    let kept = base.band.map(|_| img.clone());
    let mut reading = read(img, opts, &base, &how, cut).map_err(bad_row)?;
    let mut base = base;
    if let (Some(p), Some(img)) = (base.band, kept) {
        let plate = Base {
            row: p.top_row,
            plate: Some(p),
            ellipse: None,
            band: None,
            below_rows: 0.0,
            kind: "plate",
        };
        if band_is_plate(&grey, &reading.sil, &p, opts.base_diameter_m).map_err(in_file)? {
            reading = read(img, opts, &plate, &how, cut).map_err(bad_row)?;
            base = plate;
        } else if let Some(on_plate) =
            agrees_on_plate(&reading, || read(img, opts, &plate, &how, cut))
        {
            (reading, base) = (on_plate, plate);
        }
    }
    let Reading {
        sil,
        foot,
        m,
        checks,
    } = reading;
    let measurement = aggregate(vec![m], sil.pixel_m, opts.base_diameter_m);
    let mut verdict = match checks::refusal(&checks) {
        Some(why) => refused_verdict(why, checks),
        None => measured_verdict(checks, base.ellipse),
    };
    verdict.base = Some(base.seen(foot));
    Ok(Inspection {
        picture: grey,
        silhouette: Some(sil),
        measurement: Some(measurement),
        plate: base.plate,
        foot: Some(foot),
        verdict,
    })
}

/// Whether a band read as the foot is a plate after all: where the flank lines of the foot
/// reading meet it, and the picture's blur read off those flanks, decide
/// ([`super::plate::band_is_plate`]).
fn band_is_plate(
    grey: &Grey,
    sil: &Silhouette,
    p: &Plate,
    base_diameter_m: f64,
) -> Result<bool, MeasureError> {
    let px = sil.pixel_m;
    let lines =
        super::angle::flank_lines(sil, base_diameter_m)?.map(|l| l.map(|l| (l.a_m / px, l.b)));
    let blur = super::blur::edge_blur_px(grey, sil, lines, 0.5 * base_diameter_m / px);
    let lines: Vec<(f64, f64)> = lines.into_iter().flatten().collect();
    let half = 0.5 * (p.right + 1 - p.left) as f64;
    let top_z = (sil.base_row - p.top_row) as f64;
    Ok(super::plate::band_is_plate(
        half, p.rows, top_z, &lines, blur,
    ))
}

/// The reading over the plate, where a band still undecided is read as the foot and its two
/// estimates disagree past [`super::plate::BAND_DISAGREE_DEG`] while the plate reading's
/// agree within half as much: a band holding its extent under the heap is no cone's foot
/// there (its area lifts the equal-area angle past the flanks' cone).
fn agrees_on_plate(
    on_foot: &Reading,
    on_plate: impl FnOnce() -> Result<Reading, MeasureError>,
) -> Option<Reading> {
    let apart = |r: &Reading| {
        r.checks
            .iter()
            .find(|c| c.name == "estimates_agree")
            .map(|c| c.value)
    };
    let foot = apart(on_foot).filter(|&a| a > super::plate::BAND_DISAGREE_DEG)?;
    let plate = on_plate().ok()?;
    apart(&plate)
        .is_some_and(|a| a < 0.5 * foot)
        .then_some(plate)
}

/// One reading of a picture's body over a base: the silhouette, the foot's columns, the
/// measurement (corrected for the camera's tilt) and its checks.
struct Reading {
    sil: Silhouette,
    foot: (usize, usize),
    m: AzimuthMeasurement,
    checks: Vec<Check>,
}

fn read(
    img: BinaryImage,
    opts: &PngOptions,
    base: &Base,
    how: &super::photo::Binarised,
    cut: Option<super::shadow::Cut>,
) -> Result<Reading, MeasureError> {
    let (sil, foot) = silhouette(img, opts, base)?;
    let raw = measure_silhouette(&sil, opts.base_diameter_m, 0.0)?;
    // The area between the row and the base surface, over the foot (within the base).
    let base_px = opts.base_diameter_m / sil.pixel_m;
    let width_px = ((foot.1 + 1 - foot.0) as f64).min(base_px);
    let raw = tilt::with_area(
        raw,
        base.below_rows * width_px * sil.pixel_m * sil.pixel_m,
        opts.base_diameter_m,
    );
    let tilt_rad = base.ellipse.map_or(0.0, |e| e.tilt_deg().to_radians());
    let m = tilt::corrected(raw, tilt_rad);
    let facts = Facts {
        foot,
        base_apart: opts.pixel_m.is_some() || base.plate.is_some(),
        on_plate: base.plate.is_some(),
        tilt_deg: tilt_rad.to_degrees(),
        meets_ellipse: tilt::meets_ellipse(m.angle_deg.to_radians().tan(), tilt_rad),
        contrast_sds: how.contrast_sds,
        photo: how.photo,
        band_rows: base.band.map(|p| p.rows),
        cut_share: cut.map(|c| c.share),
    };
    let checks = checks::checks(&sil, &m, base_px, &facts);
    Ok(Reading {
        sil,
        foot,
        m,
        checks,
    })
}

fn refused_verdict(why: String, checks: Vec<Check>) -> Verdict {
    Verdict {
        status: "refused",
        confidence: "none",
        reason: Some(why),
        warnings: Vec::new(),
        checks,
        angle_uncertainty_deg: None,
        camera_tilt_deg: None,
        base: None,
    }
}

fn measured_verdict(checks: Vec<Check>, ellipse: Option<Ellipse>) -> Verdict {
    let warnings: Vec<String> = checks
        .iter()
        .filter(|c| c.verdict == "warn")
        .map(Check::line)
        .collect();
    Verdict {
        status: if warnings.is_empty() {
            "measured"
        } else {
            "measured with warnings"
        },
        confidence: if warnings.is_empty() { "high" } else { "low" },
        reason: None,
        warnings,
        angle_uncertainty_deg: checks
            .iter()
            .find(|c| c.name == "resolution")
            .map(|c| c.value),
        checks,
        camera_tilt_deg: ellipse.map(|e| e.tilt_deg()),
        base: None,
    }
}

/// The picture's rectangle `[x0, y0, x1, y1]` (x1, y1 excluded).
fn crop(g: &Grey, [x0, y0, x1, y1]: [usize; 4]) -> Grey {
    if (x0, y0, x1, y1) == (0, 0, g.width, g.height) {
        return Grey {
            width: g.width,
            height: g.height,
            luma: g.luma.clone(),
        };
    }
    let luma = (y0..y1)
        .flat_map(|r| g.luma[r * g.width + x0..r * g.width + x1].iter().copied())
        .collect();
    Grey {
        width: x1 - x0,
        height: y1 - y0,
        luma,
    }
}

/// A cropped mask put back in a `w` x `h` frame at `(x0, y0)`.
fn uncrop(m: &BinaryImage, w: usize, h: usize, x0: usize, y0: usize) -> BinaryImage {
    if (m.width, m.height) == (w, h) {
        return m.clone();
    }
    let mut out = BinaryImage::new(w, h);
    for r in 0..m.height {
        let src = &m.pixels[r * m.width..(r + 1) * m.width];
        out.pixels[(r + y0) * w + x0..(r + y0) * w + x0 + m.width].copy_from_slice(src);
    }
    out
}

/// The silhouette to measure (its base, centre and pixel) and the foot's columns.
fn silhouette(
    img: BinaryImage,
    opts: &PngOptions,
    base: &Base,
) -> Result<(Silhouette, (usize, usize)), MeasureError> {
    let w = img.width;
    let row_has_fg = |row: usize| img.pixels[row * w..(row + 1) * w].iter().any(|&v| v);
    let fg_rows: Vec<usize> = (0..base.row).rev().filter(|&r| row_has_fg(r)).collect();
    if fg_rows.is_empty() {
        return Err(MeasureError::BadBaseRow {
            base_row: base.row,
            height: img.height,
        });
    }
    // The heap's foot: the combined extent of its lowest rows; or the plate.
    let foot = match base.plate {
        Some(p) => (p.left, p.right),
        None => {
            let k = ((CENTRE_ROWS_FRACTION * fg_rows.len() as f64).ceil() as usize).max(1);
            let (mut left, mut right) = (usize::MAX, 0usize);
            for (l, rt) in fg_rows[..k].iter().filter_map(|&r| img.row_extent(r)) {
                left = left.min(l);
                right = right.max(rt);
            }
            (left, right)
        }
    };
    let centre_col = opts
        .centre_col
        .unwrap_or((foot.0 + foot.1 + 1) as f64 / 2.0);
    // Without a pixel size, the heap's foot (or plate) is the base: D across its width.
    let pixel_m = opts
        .pixel_m
        .unwrap_or(opts.base_diameter_m / (foot.1 + 1 - foot.0) as f64);
    Ok((
        Silhouette {
            image: img,
            pixel_m,
            base_row: base.row,
            centre_col,
        },
        foot,
    ))
}
