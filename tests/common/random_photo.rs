//! The random photographs of tests/photo_random.rs (and their transformed copies,
//! tests/photo_transformed.rs): one draw of the heap, its ground and the camera per seed.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::heap_photo::{HeapPhoto, Plate, Shadow, Side, HEIGHT, WIDTH};

/// One random picture of seed `k`, and its JPEG quality (None: PNG).
pub fn draw(k: u64) -> (HeapPhoto, Option<u8>) {
    let mut r = ChaCha8Rng::seed_from_u64(k);
    let angle: f64 = r.gen_range(18.0..58.0);
    let base_y: f64 = r.gen_range(300.0..(HEIGHT as f64 - 10.0));
    // The heap fits under the top with 20 px to spare, and beside the side strips.
    let room = (base_y - 20.0) / angle.to_radians().tan();
    let radius: f64 = r.gen_range(60.0..260.0f64.min(room).min(0.5 * WIDTH as f64 - 60.0));
    let margin = radius + 50.0;
    let centre_x = r.gen_range(margin..WIDTH as f64 - margin);
    let (a, b): (f64, f64) = loop {
        let (a, b): (f64, f64) = (r.gen_range(20.0..235.0), r.gen_range(20.0..235.0));
        if (a - b).abs() >= 30.0 {
            break (a, b);
        }
    };
    let contrast = (a - b).abs();
    let photo = HeapPhoto {
        angle_deg: angle,
        cap: r.gen_range(0.0..0.19),
        base_radius_px: radius,
        centre_x,
        base_y,
        tilt_deg: if r.gen_bool(0.25) {
            r.gen_range(2.0..10.0)
        } else {
            0.0
        },
        heap_level: a,
        wall_level: b,
        table: r.gen_bool(0.5).then(|| r.gen_range(10.0..245.0)),
        shading: r.gen_range(0.0..0.25) * contrast,
        wall_texture: r.gen_range(0.0..0.25) * contrast,
        noise: r.gen_range(0.0..0.25) * contrast,
        vignette: r.gen_range(0.0..0.5),
        grains: if r.gen_bool(0.3) {
            r.gen_range(0.0..1.0)
        } else {
            0.0
        },
        shadow: r.gen_bool(0.25).then(|| Shadow {
            strength: r.gen_range(0.15..0.45),
            ..Shadow::on(if r.gen_bool(0.5) {
                Side::Left
            } else {
                Side::Right
            })
        }),
        blur_sigma: if r.gen_bool(0.4) {
            r.gen_range(0.3..3.0)
        } else {
            0.0
        },
        seed: k as u32 + 1000,
        ..HeapPhoto::default()
    };
    let q = r.gen_bool(0.7).then(|| r.gen_range(50..96u8));
    // A plate under one untilted heap in five (a disc seen edge-on, 4-12 rows, the base's
    // width, under a foot of 0.75-1 of it), drawn apart so that the rest stay as they were.
    let mut rp = ChaCha8Rng::seed_from_u64(k ^ 0x5eed_91a7e);
    let plate = (photo.tilt_deg == 0.0 && rp.gen_bool(0.2)).then(|| Plate {
        rows: rp.gen_range(4.0..12.0f64).round(),
        width_px: 2.0 * radius,
        foot_px: 2.0 * radius * rp.gen_range(0.75..1.0),
    });
    // A shadow's shape as lamps give it: reaching 0.15-0.9 of the base radius past the foot,
    // 0.1-0.5 of the way up the flank, its edge 2-16 px soft (drawn apart as the plate).
    let mut rs = ChaCha8Rng::seed_from_u64(k ^ 0x5ad0_77ed);
    let shadow = photo.shadow.clone().map(|s| Shadow {
        reach: rs.gen_range(0.15..0.9),
        height: rs.gen_range(0.1..0.5),
        soft_px: rs.gen_range(2.0..16.0),
        ..s
    });
    (
        HeapPhoto {
            plate,
            shadow,
            ..photo
        },
        q,
    )
}

/// What a drawn picture holds, for the tests' lists of wrong and refused pictures.
#[allow(dead_code)]
pub fn describe(ph: &HeapPhoto) -> String {
    format!(
        "D {:.3} mm, base {:.1}, R {:.0} px, heap {:.0} on {:.0}, table {:?}, plate {:?}, \
         tilt {:.1}, blur {:.1}, shadow {:?}, grains {:.2}, noise {:.0}",
        1e3 * ph.base_diameter_m(),
        ph.base_y,
        ph.base_radius_px,
        ph.heap_level,
        ph.wall_level,
        ph.table.map(|t| t.round()),
        ph.plate.as_ref().map(|p| (p.rows, p.foot_px.round())),
        ph.tilt_deg,
        ph.blur_sigma,
        ph.shadow.as_ref().map(
            |s| [s.strength, s.reach, s.height, s.soft_px].map(|v| (v * 100.0).round() / 100.0)
        ),
        ph.grains,
        ph.noise
    )
}
