//! The heap's contrast as a plane across its body, not one number: a heap lit from one
//! side is lighter on that flank (a quarter of its contrast and more), and a single level
//! set between it and the ground leaves holes in its lit foot where the noise dips.

/// The plane is kept within this share of the body's one level either way (outside the
/// body it is extrapolated; inside it a lighting gradient stays well within).
const PLANE_CLAMP: f64 = 0.4;
/// A body pixel farther than this share of the level from the first plane is left out of
/// the second fit (a shadow's tone, a grain, the blurred rim).
const PLANE_KEEP: f64 = 0.2;
/// The pixels that the first fit takes: at least this share of the level (the heap's own
/// tone, not a shadow beside it).
const PLANE_FROM: f64 = 0.8;

/// The heap's contrast (a signed residual `sign * d` over the ground model) as a plane
/// `a + b x + c y` in pixel coordinates, within [`PLANE_CLAMP`] of `level`.
#[derive(Clone, Copy, Debug)]
pub struct Plane {
    q: [f64; 3],
    level: f64,
}

impl Plane {
    /// One level everywhere.
    pub fn flat(level: f64) -> Plane {
        Plane {
            q: [level, 0.0, 0.0],
            level,
        }
    }

    /// The contrast at pixel `(c, r)`.
    pub fn at(&self, c: usize, r: usize) -> f64 {
        let v = self.q[0] + self.q[1] * c as f64 + self.q[2] * r as f64;
        v.clamp(
            (1.0 - PLANE_CLAMP) * self.level,
            (1.0 + PLANE_CLAMP) * self.level,
        )
    }
}

/// The plane fitted to the body's pixels `body` (indices into a `w`-wide picture) of
/// contrast `v(i)`, twice: over those of at least [`PLANE_FROM`] of `level`, then over those
/// within [`PLANE_KEEP`] of the first plane. [`Plane::flat`] where a fit fails.
pub fn fit(body: &[usize], w: usize, v: &dyn Fn(usize) -> f64, level: f64) -> Plane {
    let solve = |keep: &dyn Fn(usize) -> bool| -> Option<[f64; 3]> {
        let (mut a, mut b) = (
            nalgebra::Matrix3::<f64>::zeros(),
            nalgebra::Vector3::<f64>::zeros(),
        );
        let mut n = 0usize;
        for &i in body.iter().filter(|&&i| keep(i)) {
            let p = nalgebra::Vector3::new(1.0, (i % w) as f64, (i / w) as f64);
            a += p * p.transpose();
            b += p * v(i);
            n += 1;
        }
        if n < 30 {
            return None;
        }
        a.lu().solve(&b).map(|q| [q[0], q[1], q[2]])
    };
    let Some(first) = solve(&|i| v(i) >= PLANE_FROM * level) else {
        return Plane::flat(level);
    };
    let p1 = Plane { q: first, level };
    let keep = |i: usize| (v(i) - p1.at(i % w, i / w)).abs() <= PLANE_KEEP * level;
    match solve(&keep) {
        Some(q) => Plane { q, level },
        None => p1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lighting_ramp_is_found_and_a_shadow_beside_it_is_not_taken() {
        // A body 100 x 40 whose contrast runs 75 to 125 left to right, beside a shadow of
        // contrast 50 (columns 100-139).
        let w = 140;
        let body: Vec<usize> = (0..40)
            .flat_map(|r| (0..w).map(move |c| r * w + c))
            .collect();
        let v = |i: usize| {
            let c = (i % w) as f64;
            if c < 100.0 {
                75.0 + 0.5 * c
            } else {
                50.0
            }
        };
        let p = fit(&body, w, &v, 100.0);
        assert!((p.at(0, 10) - 75.0).abs() < 2.0, "{}", p.at(0, 10));
        assert!((p.at(99, 10) - 124.5).abs() < 2.0, "{}", p.at(99, 10));
        // Clamped far outside the body.
        assert_eq!(p.at(1000, 10), 140.0);
    }
}
