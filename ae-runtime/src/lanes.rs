//! Two lanes of `f64`, for the Jacobian `component!` generates for two instances of
//! one component at once ([`crate::Component::jacobian_pair`]).
//!
//! Every operation is the scalar one in each lane, so a lane holds bit for bit what
//! the one-instance Jacobian computes; the compiler turns the pairs of operations into
//! SIMD instructions (SSE2 `addpd`, `mulpd`, `sqrtpd`, ... on x86-64). Functions that
//! have no SIMD form (`sin`, `atan2`, ...) are called once per lane.

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// One value of each of two instances, in one SSE2 register on x86-64.
#[derive(Debug, Clone, Copy)]
pub struct L2(Pair);

#[cfg(target_arch = "x86_64")]
type Pair = std::arch::x86_64::__m128d;
#[cfg(not(target_arch = "x86_64"))]
type Pair = [f64; 2];

/// One truth value of each of two instances.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct M2(pub [bool; 2]);

// SAFETY (every `unsafe` below): SSE2 is part of the x86-64 baseline, so every
// x86-64 processor has these instructions; they touch registers only, no memory.
#[cfg(target_arch = "x86_64")]
mod simd {
    use std::arch::x86_64::*;

    macro_rules! sse2 {
        ($($name:ident $intrinsic:ident)*) => {
            $(
                #[inline(always)]
                pub fn $name(a: __m128d, b: __m128d) -> __m128d {
                    unsafe { $intrinsic(a, b) }
                }
            )*
        };
    }
    sse2!(add _mm_add_pd sub _mm_sub_pd mul _mm_mul_pd div _mm_div_pd);

    #[inline(always)]
    pub fn sqrt(a: __m128d) -> __m128d {
        unsafe { _mm_sqrt_pd(a) }
    }

    #[inline(always)]
    pub fn new(a: f64, b: f64) -> __m128d {
        unsafe { _mm_set_pd(b, a) }
    }

    #[inline(always)]
    pub fn lanes(v: __m128d) -> [f64; 2] {
        unsafe { [_mm_cvtsd_f64(v), _mm_cvtsd_f64(_mm_unpackhi_pd(v, v))] }
    }
}

#[cfg(not(target_arch = "x86_64"))]
mod simd {
    macro_rules! lane_op {
        ($($name:ident $op:tt)*) => {
            $(
                #[inline(always)]
                pub fn $name(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
                    [a[0] $op b[0], a[1] $op b[1]]
                }
            )*
        };
    }
    lane_op!(add + sub - mul * div /);

    #[inline(always)]
    pub fn sqrt(a: [f64; 2]) -> [f64; 2] {
        [a[0].sqrt(), a[1].sqrt()]
    }

    #[inline(always)]
    pub fn new(a: f64, b: f64) -> [f64; 2] {
        [a, b]
    }

    #[inline(always)]
    pub fn lanes(v: [f64; 2]) -> [f64; 2] {
        v
    }
}

macro_rules! lane_wise {
    ($($name:ident)*) => {
        $(
            #[inline(always)]
            pub fn $name(self) -> L2 {
                let [a, b] = self.lanes();
                L2::new(a.$name(), b.$name())
            }
        )*
    };
}

macro_rules! lane_wise2 {
    ($($name:ident)*) => {
        $(
            #[inline(always)]
            pub fn $name(self, other: L2) -> L2 {
                let ([a, b], [c, d]) = (self.lanes(), other.lanes());
                L2::new(a.$name(c), b.$name(d))
            }
        )*
    };
}

macro_rules! compare {
    ($($name:ident $op:tt)*) => {
        $(
            #[inline(always)]
            pub fn $name(self, other: L2) -> M2 {
                let ([a, b], [c, d]) = (self.lanes(), other.lanes());
                M2([a $op c, b $op d])
            }
        )*
    };
}

impl L2 {
    #[inline(always)]
    pub fn new(a: f64, b: f64) -> L2 {
        L2(simd::new(a, b))
    }

    #[inline(always)]
    pub fn splat(v: f64) -> L2 {
        L2::new(v, v)
    }

    /// The two values, instance 0's first.
    #[inline(always)]
    pub fn lanes(self) -> [f64; 2] {
        simd::lanes(self.0)
    }

    #[inline(always)]
    pub fn sqrt(self) -> L2 {
        L2(simd::sqrt(self.0))
    }

    lane_wise!(sin cos tan asin acos atan exp ln abs);
    lane_wise2!(atan2 hypot powf min max);
    compare!(lt < le <= gt > ge >= eq == ne !=);

    #[inline(always)]
    pub fn powi(self, k: i32) -> L2 {
        let [a, b] = self.lanes();
        L2::new(a.powi(k), b.powi(k))
    }

    /// `1` where the lane is `>= 0`, `-1` elsewhere (the DSL's `sign`).
    #[inline(always)]
    pub fn sign(self) -> L2 {
        let one = |v: f64| if v >= 0.0 { 1.0 } else { -1.0 };
        let [a, b] = self.lanes();
        L2::new(one(a), one(b))
    }

    /// `a` in the lanes where `c` holds, `b` elsewhere.
    #[inline(always)]
    pub fn select(c: M2, a: L2, b: L2) -> L2 {
        let ([a0, a1], [b0, b1]) = (a.lanes(), b.lanes());
        L2::new(if c.0[0] { a0 } else { b0 }, if c.0[1] { a1 } else { b1 })
    }
}

impl M2 {
    /// The common value of the two lanes, `None` when they differ (the two instances
    /// take different branches of an `if`).
    #[inline(always)]
    pub fn uniform(self) -> Option<bool> {
        (self.0[0] == self.0[1]).then_some(self.0[0])
    }
}

macro_rules! arithmetic {
    ($($trait:ident $method:ident)*) => {
        $(
            impl $trait for L2 {
                type Output = L2;
                #[inline(always)]
                fn $method(self, other: L2) -> L2 {
                    L2(simd::$method(self.0, other.0))
                }
            }
        )*
    };
}

arithmetic!(Add add Sub sub Mul mul Div div);

impl Neg for L2 {
    type Output = L2;
    #[inline(always)]
    fn neg(self) -> L2 {
        L2::splat(-0.0) - self
    }
}

impl BitAnd for M2 {
    type Output = M2;
    #[inline(always)]
    fn bitand(self, other: M2) -> M2 {
        M2([self.0[0] & other.0[0], self.0[1] & other.0[1]])
    }
}

impl BitOr for M2 {
    type Output = M2;
    #[inline(always)]
    fn bitor(self, other: M2) -> M2 {
        M2([self.0[0] | other.0[0], self.0[1] | other.0[1]])
    }
}

impl Not for M2 {
    type Output = M2;
    #[inline(always)]
    fn not(self) -> M2 {
        M2([!self.0[0], !self.0[1]])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_lane_is_the_scalar_operation() {
        // Exact equality: a lane must hold what the scalar code computes, bit for bit.
        let (a, b) = (L2::new(0.3, -2.5), L2::new(1.7, 0.25));
        assert_eq!(
            (a * b + a / b - -a).lanes()[1],
            -2.5 * 0.25 + -2.5 / 0.25 - 2.5
        );
        assert_eq!((-L2::splat(0.0)).lanes()[0].to_bits(), (-0.0f64).to_bits());
        assert_eq!(a.atan2(b).lanes()[0], 0.3f64.atan2(1.7));
        assert_eq!(b.sqrt().lanes()[1], 0.5);
        assert_eq!(a.sign().lanes(), [1.0, -1.0]);
        assert_eq!(L2::select(a.gt(b), a, b).lanes(), [1.7, 0.25]);
        assert_eq!((a.lt(b) & a.gt(L2::splat(0.0))).uniform(), None);
        assert_eq!(a.le(a).uniform(), Some(true));
        // `eq` and `ne` are lane-wise comparisons (L2 has no `PartialEq` to shadow).
        assert_eq!(a.eq(L2::new(0.3, 0.0)).0, [true, false]);
        assert_eq!(a.ne(L2::new(0.3, 0.0)).0, [false, true]);
    }
}
