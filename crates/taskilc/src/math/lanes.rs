//! Numbers in lanes: [`Real`], the arithmetic a fused kernel is written in, for one `f64` (one
//! simulation) or a [`Pack`] of [`LANES`] `f64`s (that many simulations of one robot shape in
//! lockstep, [`crate::sim::lockstep`]).
//!
//! A kernel written once over `T: Real` computes, in every lane of a `Pack`, exactly what it
//! computes for that lane's numbers as `f64`: the lane operations are the same IEEE operations,
//! in the same order, with no fused multiply-add (Rust never contracts `a * b + c`), and
//! [`Real::sin_cos`] gives the scalar path's values bit for bit. A case's result therefore does
//! not depend on its lane or on the other cases in its pack.
//!
//! A `Pack`'s operations are loops over its lanes that the compiler turns into vector
//! instructions: two SSE2 registers per operation in the portable build, one AVX register where
//! the lockstep simulator has found AVX2 at run time and runs a copy compiled for it.

// lane loops read best indexed by lane
#![allow(clippy::needless_range_loop)]

use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// Cases per [`Pack`]: four `f64`s, one AVX register.
pub const LANES: usize = 4;

/// The arithmetic of the fused kernels: `f64`, or [`Pack`] lane by lane.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
{
    /// The value `x` in every lane.
    fn splat(x: f64) -> Self;
    /// (sin, cos): the scalar path's Cephes polynomials, bit for bit in every lane.
    fn sin_cos(self) -> (Self, Self);
    /// (sin, cos) of each of N ≤ 8 values: for `f64` the N at once, in lanes of their own
    /// padded to whole vectors (`sin_cos_padded`); for a `Pack`, one after the other.
    fn sin_cos_each<const N: usize>(x: [Self; N]) -> ([Self; N], [Self; N]);
    /// A bit per lane (bit l for lane l; bit 0 for `f64`) where the value is not positive or is
    /// NaN: an LDL^T pivot that fails.
    fn not_positive(self) -> u32;
    /// Every lane's bit: [`not_positive`](Self::not_positive) when every lane fails.
    const ALL_LANES: u32;
}

impl Real for f64 {
    const ALL_LANES: u32 = 1;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        crate::math::trig::sin_cos(self)
    }
    #[inline(always)]
    fn sin_cos_each<const N: usize>(x: [Self; N]) -> ([Self; N], [Self; N]) {
        crate::math::trig::sin_cos_padded(x)
    }
    #[inline(always)]
    fn not_positive(self) -> u32 {
        u32::from(self <= 0.0 || self.is_nan())
    }
}

/// [`LANES`] `f64`s, one per case, aligned for an AVX load.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub struct Pack(pub [f64; LANES]);

impl Pack {
    /// Lane `l`.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> f64 {
        self.0[l]
    }
    /// Sets lane `l`.
    #[inline(always)]
    pub fn set_lane(&mut self, l: usize, x: f64) {
        self.0[l] = x;
    }
}

macro_rules! lanewise {
    ($op:ident, $f:ident, $assign:ident, $fa:ident, $sym:tt) => {
        impl $op for Pack {
            type Output = Pack;
            #[inline(always)]
            fn $f(self, o: Pack) -> Pack {
                let mut r = [0.0; LANES];
                for l in 0..LANES {
                    r[l] = self.0[l] $sym o.0[l];
                }
                Pack(r)
            }
        }
        impl $assign for Pack {
            #[inline(always)]
            fn $fa(&mut self, o: Pack) {
                *self = *self $sym o;
            }
        }
    };
}
lanewise!(Add, add, AddAssign, add_assign, +);
lanewise!(Sub, sub, SubAssign, sub_assign, -);
lanewise!(Mul, mul, MulAssign, mul_assign, *);

impl Div for Pack {
    type Output = Pack;
    #[inline(always)]
    fn div(self, o: Pack) -> Pack {
        let mut r = [0.0; LANES];
        for l in 0..LANES {
            r[l] = self.0[l] / o.0[l];
        }
        Pack(r)
    }
}

impl Neg for Pack {
    type Output = Pack;
    #[inline(always)]
    fn neg(self) -> Pack {
        let mut r = [0.0; LANES];
        for l in 0..LANES {
            r[l] = -self.0[l];
        }
        Pack(r)
    }
}

impl Real for Pack {
    const ALL_LANES: u32 = (1 << LANES) - 1;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Pack([x; LANES])
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = crate::math::trig::sin_cos_lanes(self.0);
        (Pack(s), Pack(c))
    }
    #[inline(always)]
    fn sin_cos_each<const N: usize>(x: [Self; N]) -> ([Self; N], [Self; N]) {
        let (mut s, mut c) = ([Pack::splat(0.0); N], [Pack::splat(0.0); N]);
        for i in 0..N {
            (s[i], c[i]) = x[i].sin_cos();
        }
        (s, c)
    }
    #[inline(always)]
    fn not_positive(self) -> u32 {
        let mut bits = 0;
        for l in 0..LANES {
            bits |= self.0[l].not_positive() << l;
        }
        bits
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_compute_what_scalars_do() {
        let a = Pack([1.5, -2.0, 1e-300, f64::NAN]);
        let b = Pack([3.0, 0.1, 7.0, 2.0]);
        for l in 0..LANES {
            let (x, y) = (a.lane(l), b.lane(l));
            let same = |p: Pack, s: f64| p.lane(l).to_bits() == s.to_bits();
            assert!(same(a + b, x + y) && same(a - b, x - y) && same(a * b, x * y));
            assert!(same(a / b, x / y) && same(-a, -x));
        }
        assert_eq!(a.not_positive(), 0b1010);
        assert_eq!(Pack::splat(0.0).not_positive(), 0b1111);
        assert_eq!(2.0f64.not_positive() + (-0.0f64).not_positive(), 1);
    }
}
