//! The numbers the contact law is written on, so that it is written once (`law.rs`,
//! `contact.rs`, `rolling.rs`): one contact as `f64` and glam's `DVec3`, or four contacts
//! at once as AVX lanes (`lanes.rs`: `F` and `V3`). Every operation is the IEEE operation
//! of each lane, in glam's order (`dot` is `(x x' + y y') + z z'`), and every branch of the
//! law is a `select` of two computed values, so the law gives the same bits on either
//! (`tests/pair_lanes.rs`). As rapier writes its constraints once over `SimdReal`.

use std::ops::{Add, Div, Mul, Neg, Sub};

use glam::DVec3;

/// A real number, or one per lane.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// What a comparison gives: a `bool`, or one per lane.
    type Mask: Copy;
    fn splat(a: f64) -> Self;
    fn sqrt(self) -> Self;
    /// The sign cleared (`f64::abs`).
    fn abs(self) -> Self;
    /// `if a > 0 { a } else { 0 }` (a NaN gives +0).
    fn positive_part(self) -> Self;
    fn gt(self, o: Self) -> Self::Mask;
    fn ge(self, o: Self) -> Self::Mask;
    fn lt(self, o: Self) -> Self::Mask;
    fn eq(self, o: Self) -> Self::Mask;
    /// `a` where `m` holds, else `b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
}

/// A 3-vector of [`Real`]s.
pub trait Vector: Copy + Add<Output = Self> + Sub<Output = Self> {
    type R: Real + Mul<Self, Output = Self>;
    fn zero() -> Self;
    fn dot(self, o: Self) -> Self::R;
    fn cross(self, o: Self) -> Self;
    #[inline(always)]
    fn length_squared(self) -> Self::R {
        self.dot(self)
    }
    #[inline(always)]
    fn length(self) -> Self::R {
        self.dot(self).sqrt()
    }
    /// `a` where `m` holds, else `b`.
    fn select(m: <Self::R as Real>::Mask, a: Self, b: Self) -> Self;
}

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(a: f64) -> f64 {
        a
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline(always)]
    fn positive_part(self) -> f64 {
        if self > 0.0 {
            self
        } else {
            0.0
        }
    }
    #[inline(always)]
    fn gt(self, o: f64) -> bool {
        self > o
    }
    #[inline(always)]
    fn ge(self, o: f64) -> bool {
        self >= o
    }
    #[inline(always)]
    fn lt(self, o: f64) -> bool {
        self < o
    }
    #[inline(always)]
    fn eq(self, o: f64) -> bool {
        self == o
    }
    #[inline(always)]
    fn select(m: bool, a: f64, b: f64) -> f64 {
        if m {
            a
        } else {
            b
        }
    }
}

impl Vector for DVec3 {
    type R = f64;
    #[inline(always)]
    fn zero() -> DVec3 {
        DVec3::ZERO
    }
    #[inline(always)]
    fn dot(self, o: DVec3) -> f64 {
        DVec3::dot(self, o)
    }
    #[inline(always)]
    fn cross(self, o: DVec3) -> DVec3 {
        DVec3::cross(self, o)
    }
    #[inline(always)]
    fn select(m: bool, a: DVec3, b: DVec3) -> DVec3 {
        if m {
            a
        } else {
            b
        }
    }
}
