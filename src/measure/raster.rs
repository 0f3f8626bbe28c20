//! Exact CPU raster of spheres in orthographic projection.

use super::{check_diameter, check_pixel, BinaryImage, MeasureError, Silhouette};

/// Largest raster (width x height, pixels) [`try_rasterise`] will allocate: 2^28 pixels
/// (256 MiB as `bool`s). A larger request is an [`MeasureError::ImageTooLarge`].
pub const MAX_PIXELS: usize = 1 << 28;

/// Exact CPU raster: orthographic projection of spheres onto the vertical plane seen from
/// azimuth `azimuth_deg` (degrees).
///
/// Horizontal image coordinate `u = (x - cx) cos(az) + (y - cy) sin(az)`, vertical `z - cz`;
/// a pixel is covered when its centre lies inside (or on the rim of) some sphere's projected
/// disc. `spheres` are `[x, y, z, r]` in metres; `base_centre` is the centre `[cx, cy, cz]` of
/// the base disk's top surface (m); `base_diameter_m` is D (m); `pixel_m` the pixel edge (m).
///
/// Geometry of the result:
/// * margin = max(2 x the largest radius, 2 mm); the image has `width = 2 * n` columns with
///   `n = ceil((D/2 + margin) / pixel_m)` (both `ceil`s here ignore an excess of up to 1e-9
///   pixel, the rounding of the division), and `centre_col = n` (an integer), so the base
///   centre lies on a column boundary and the image is symmetric about it: column `col` has
///   its centre at `u = (col + 0.5 - n) * pixel_m`.
/// * Rows run from the base surface (`base_row = height`, no rows below the base) up to the
///   highest sphere top plus one pixel: `height = ceil(top / pixel_m) + 1`, with
///   `top = max(0, max_i(z_i + r_i) - cz)`; at least 1 row (also for no spheres). Row `row`
///   has its centre at `z = (height - row - 0.5) * pixel_m` above the base.
/// * Parts of spheres below the base or outside the image are clipped.
///
/// Cost: for each disc only the rows of its bounding box are visited and each row's covered
/// span is filled directly, so the work is proportional to the covered pixels.
///
/// # Panics
/// On any input [`try_rasterise`] rejects (pixel or diameter not finite or <= 0, non-finite
/// base centre or azimuth, a sphere with a non-finite value or radius <= 0, image over
/// [`MAX_PIXELS`]). Use [`try_rasterise`] or [`super::measure_heap`] to get an error instead.
pub fn rasterise(
    spheres: &[[f64; 4]],
    base_centre: [f64; 3],
    base_diameter_m: f64,
    azimuth_deg: f64,
    pixel_m: f64,
) -> Silhouette {
    match try_rasterise(spheres, base_centre, base_diameter_m, azimuth_deg, pixel_m) {
        Ok(s) => s,
        Err(e) => panic!("rasterise: {e}"),
    }
}

/// [`rasterise`] returning an error instead of panicking on bad input (same geometry and
/// units). Errors: [`MeasureError::BadPixelSize`], [`MeasureError::BadBaseDiameter`],
/// [`MeasureError::BadBaseCentre`], [`MeasureError::BadAzimuth`], [`MeasureError::BadSphere`]
/// (never skipped silently), [`MeasureError::ImageTooLarge`].
pub fn try_rasterise(
    spheres: &[[f64; 4]],
    base_centre: [f64; 3],
    base_diameter_m: f64,
    azimuth_deg: f64,
    pixel_m: f64,
) -> Result<Silhouette, MeasureError> {
    check_pixel(pixel_m)?;
    check_diameter(base_diameter_m)?;
    if !base_centre.iter().all(|v| v.is_finite()) {
        return Err(MeasureError::BadBaseCentre(base_centre));
    }
    if !azimuth_deg.is_finite() {
        return Err(MeasureError::BadAzimuth(azimuth_deg));
    }
    let mut r_max: f64 = 0.0;
    let mut top: f64 = 0.0;
    for (index, s) in spheres.iter().enumerate() {
        if !(s.iter().all(|v| v.is_finite()) && s[3] > 0.0) {
            return Err(MeasureError::BadSphere { index, sphere: *s });
        }
        r_max = r_max.max(s[3]);
        top = top.max(s[2] + s[3] - base_centre[2]);
    }
    let g = frame(r_max, top, base_diameter_m, pixel_m)?;
    let (width, height, centre_col, base_row) = (g.width, g.height, g.centre_col, g.height);
    let mut image = BinaryImage::new(width, height);

    let (sin_a, cos_a) = azimuth_deg.to_radians().sin_cos();
    // Work in pixel units: a column centre sits at col + 0.5, a row centre at height
    // z_px = base_row - row - 0.5 above the base.
    for s in spheres {
        let r_px = s[3] / pixel_m;
        let u_m = (s[0] - base_centre[0]) * cos_a + (s[1] - base_centre[1]) * sin_a;
        let us = u_m / pixel_m + centre_col; // disc centre, column coordinate
        let zs = (s[2] - base_centre[2]) / pixel_m; // disc centre, height in pixels
                                                    // Rows whose centre height lies in [zs - r, zs + r].
        let row_lo = (base_row as f64 - 0.5 - zs - r_px).ceil().max(0.0);
        let row_hi = (base_row as f64 - 0.5 - zs + r_px)
            .floor()
            .min(base_row as f64 - 1.0);
        if row_hi < row_lo {
            continue;
        }
        // Also skip discs entirely left or right of the image.
        if us + r_px < 0.0 || us - r_px > width as f64 {
            continue;
        }
        let r2 = r_px * r_px;
        for row in row_lo as usize..=row_hi as usize {
            let dz = (base_row - row) as f64 - 0.5 - zs;
            let w2 = r2 - dz * dz;
            if w2 < 0.0 {
                continue;
            }
            let hw = w2.sqrt();
            // Columns whose centre col + 0.5 lies in [us - hw, us + hw].
            let c_lo = (us - hw - 0.5).ceil().max(0.0);
            let c_hi = (us + hw - 0.5).floor().min(width as f64 - 1.0);
            if c_hi < c_lo {
                continue;
            }
            let start = row * width;
            image.pixels[start + c_lo as usize..=start + c_hi as usize].fill(true);
        }
    }
    Ok(Silhouette {
        image,
        pixel_m,
        base_row,
        centre_col,
    })
}

/// Size of a silhouette: `width` columns, `height` rows (the base under the last row), the
/// base centre on the column boundary `centre_col = width / 2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub width: usize,
    pub height: usize,
    pub centre_col: f64,
}

/// The silhouette frame of [`try_rasterise`] (see there) for spheres of largest radius
/// `r_max` whose highest top is `top` above the base (m); shared with the GPU silhouette so
/// the two rasters cover the same pixels.
pub fn frame(
    r_max: f64,
    top: f64,
    base_diameter_m: f64,
    pixel_m: f64,
) -> Result<Frame, MeasureError> {
    check_pixel(pixel_m)?;
    check_diameter(base_diameter_m)?;
    let top = top.max(0.0);
    let margin = (2.0 * r_max).max(0.002);
    // `ceil` with a tolerance of 1e-9 pixel, so that an extent that is a whole number of
    // pixels (7 mm at 0.1 mm) is not bumped up by the rounding of the division.
    let ceil_px = |x: f64| (x - 1e-9).ceil().max(0.0);
    let half_cols_f = ceil_px((0.5 * base_diameter_m + margin) / pixel_m);
    let width_f = 2.0 * half_cols_f;
    let height_f = ceil_px(top / pixel_m) + 1.0;
    if !(width_f.is_finite() && height_f.is_finite()) || width_f * height_f > MAX_PIXELS as f64 {
        return Err(MeasureError::ImageTooLarge {
            width: width_f,
            height: height_f,
            limit: MAX_PIXELS,
        });
    }
    let half_cols = half_cols_f as usize;
    Ok(Frame {
        width: 2 * half_cols,
        height: (height_f as usize).max(1),
        centre_col: half_cols as f64,
    })
}
