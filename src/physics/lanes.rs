//! Four f64 lanes (x86_64 AVX) and 3-vectors of them. Every operation is the IEEE
//! operation of each lane, so a formula written on lanes gives, lane by lane, the same bits
//! as the same formula on `f64` and `DVec3` (glam's order of operations kept: `dot` is
//! `(x x' + y y') + z z'`, `cross` is glam's). No fused multiply-add, no reciprocal
//! estimate, and each `select` takes one of two computed values whole.

use std::arch::x86_64::*;
use std::ops::{Add, Div, Mul, Neg, Sub};

use super::real::{Real, Vector};

/// Lanes per group.
pub const LANES: usize = 4;

/// Four f64, one per pair of a group (one AVX register).
#[derive(Clone, Copy, Debug)]
pub struct F(__m256d);

/// A lane mask (all bits set where it holds).
#[derive(Clone, Copy, Debug)]
pub struct M(__m256d);

// Every operation below is one AVX instruction, `#[inline(always)]` so that it lands in
// the AVX-compiled caller (`pair4`), which alone may run it, after checking for AVX.
macro_rules! lanewise {
    ($tr:ident, $f:ident, $op:ident) => {
        impl $tr for F {
            type Output = F;
            #[inline(always)]
            fn $f(self, o: F) -> F {
                // SAFETY: only reached from code compiled for AVX on a CPU that has it.
                F(unsafe { $op(self.0, o.0) })
            }
        }
    };
}
lanewise!(Add, add, _mm256_add_pd);
lanewise!(Sub, sub, _mm256_sub_pd);
lanewise!(Mul, mul, _mm256_mul_pd);
lanewise!(Div, div, _mm256_div_pd);

impl Neg for F {
    type Output = F;
    /// The sign flipped (exactly what `-a` does to an f64).
    #[inline(always)]
    fn neg(self) -> F {
        // SAFETY: as for the operators.
        F(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
    }
}

macro_rules! compare {
    ($f:ident, $pred:ident) => {
        #[inline(always)]
        fn $f(self, o: F) -> M {
            // SAFETY: as for the operators.
            M(unsafe { _mm256_cmp_pd::<$pred>(self.0, o.0) })
        }
    };
}

impl F {
    /// Lane l from `v[l]`.
    #[inline(always)]
    pub fn new(v: [f64; LANES]) -> F {
        // SAFETY: as for the operators.
        F(unsafe { _mm256_setr_pd(v[0], v[1], v[2], v[3]) })
    }

    #[inline(always)]
    pub fn to_array(self) -> [f64; LANES] {
        let mut a = [0.0; LANES];
        // SAFETY: as for the operators; `a` holds four f64.
        unsafe { _mm256_storeu_pd(a.as_mut_ptr(), self.0) };
        a
    }

    /// `if a < b { a } else { b }` per lane: `minpd` is exactly that.
    #[inline(always)]
    pub fn min(self, o: F) -> F {
        // SAFETY: as for the operators.
        F(unsafe { _mm256_min_pd(self.0, o.0) })
    }
}

/// Each operation one AVX instruction; the comparisons are ordered and quiet (false on NaN,
/// as in Rust).
impl Real for F {
    type Mask = M;

    #[inline(always)]
    fn splat(a: f64) -> F {
        // SAFETY: as for the operators.
        F(unsafe { _mm256_set1_pd(a) })
    }

    #[inline(always)]
    fn sqrt(self) -> F {
        // SAFETY: as for the operators.
        F(unsafe { _mm256_sqrt_pd(self.0) })
    }

    /// The sign cleared (exactly `f64::abs`).
    #[inline(always)]
    fn abs(self) -> F {
        // SAFETY: as for the operators.
        F(unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0) })
    }

    /// `maxpd(a, 0)` is exactly `if a > 0 { a } else { 0 }` (NaN gives +0).
    #[inline(always)]
    fn positive_part(self) -> F {
        // SAFETY: as for the operators.
        F(unsafe { _mm256_max_pd(self.0, _mm256_setzero_pd()) })
    }

    compare!(gt, _CMP_GT_OQ);
    compare!(ge, _CMP_GE_OQ);
    compare!(lt, _CMP_LT_OQ);
    compare!(eq, _CMP_EQ_OQ);

    #[inline(always)]
    fn select(m: M, a: F, b: F) -> F {
        // SAFETY: as for the operators.
        F(unsafe { _mm256_blendv_pd(b.0, a.0, m.0) })
    }
}

/// A 3-vector per lane.
#[derive(Clone, Copy, Debug)]
pub struct V3 {
    pub x: F,
    pub y: F,
    pub z: F,
}

impl Add for V3 {
    type Output = V3;
    #[inline(always)]
    fn add(self, o: V3) -> V3 {
        V3 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
}

impl Sub for V3 {
    type Output = V3;
    #[inline(always)]
    fn sub(self, o: V3) -> V3 {
        V3 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
}

/// Each component over `s`, as glam's `DVec3 / f64`.
impl Div<F> for V3 {
    type Output = V3;
    #[inline(always)]
    fn div(self, s: F) -> V3 {
        V3 {
            x: self.x / s,
            y: self.y / s,
            z: self.z / s,
        }
    }
}

/// `s v`, as glam's `f64 * DVec3`.
impl Mul<V3> for F {
    type Output = V3;
    #[inline(always)]
    fn mul(self, v: V3) -> V3 {
        V3 {
            x: self * v.x,
            y: self * v.y,
            z: self * v.z,
        }
    }
}

/// glam's order of operations: `dot` is `(x x' + y y') + z z'`, `cross` glam's.
impl Vector for V3 {
    type R = F;

    #[inline(always)]
    fn zero() -> V3 {
        let z = F::splat(0.0);
        V3 { x: z, y: z, z }
    }

    #[inline(always)]
    fn dot(self, o: V3) -> F {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    #[inline(always)]
    fn cross(self, o: V3) -> V3 {
        V3 {
            x: self.y * o.z - o.y * self.z,
            y: self.z * o.x - o.z * self.x,
            z: self.x * o.y - o.x * self.y,
        }
    }

    #[inline(always)]
    fn select(m: M, a: V3, b: V3) -> V3 {
        V3 {
            x: F::select(m, a.x, b.x),
            y: F::select(m, a.y, b.y),
            z: F::select(m, a.z, b.z),
        }
    }
}
