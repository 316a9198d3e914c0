//! The built-in functions of the kernel language, written once for uni values and for lanes so
//! that the macro emits the same call for both (`multic_macros`' table of built-ins names each
//! one's trait here). Public so that generated code in other crates can name it, through
//! `multic::__private`; not a stable API.

use crate::lanes::{Lane, Vf32, Vf64, Vi32, Vmask, Vu32};
use crate::vec3::{DVec3v, Vec3v};

/// Float built-ins (`sqrt`, `abs`, ...), for uni floats and float lanes alike.
pub trait Float: Copy {
    /// Square root, correctly rounded.
    fn sqrt(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// Largest integer not above.
    fn floor(self) -> Self;
    /// Smallest integer not below.
    fn ceil(self) -> Self;
    /// Integer part, toward zero.
    fn trunc(self) -> Self;
    /// Nearest integer, ties to even.
    fn round(self) -> Self;
    /// `self * a + b` with one rounding.
    fn mul_add(self, a: Self, b: Self) -> Self;
    /// `self` to the power `e`, each lane's result the scalar one bit for bit: in f32
    /// [`crate::pow::pow_f32`] (in lanes, within one unit in the last place of the exact
    /// power), in f64 `f64::powf` lane by lane (no faster than the scalar calls).
    fn pow(self, e: Self) -> Self;
}

macro_rules! float_lanes {
    ($($t:ty),*) => {$(
        impl Float for $t {
            #[inline(always)] fn sqrt(self) -> Self { <$t>::sqrt(self) }
            #[inline(always)] fn abs(self) -> Self { <$t>::abs(self) }
            #[inline(always)] fn floor(self) -> Self { <$t>::floor(self) }
            #[inline(always)] fn ceil(self) -> Self { <$t>::ceil(self) }
            #[inline(always)] fn trunc(self) -> Self { <$t>::trunc(self) }
            #[inline(always)] fn round(self) -> Self { <$t>::round_ties_even(self) }
            #[inline(always)] fn mul_add(self, a: Self, b: Self) -> Self { <$t>::mul_add(self, a, b) }
            #[inline(always)] fn pow(self, e: Self) -> Self { Pow::pow(self, e) }
        }
    )*};
}

/// `pow` per type: f32's in [`crate::pow`], f64's Rust's `powf` (lane by lane for lanes).
trait Pow {
    fn pow(self, e: Self) -> Self;
}
impl Pow for f32 {
    #[inline(always)]
    fn pow(self, e: f32) -> f32 {
        crate::pow::pow_f32(self, e)
    }
}
impl Pow for Vf32 {
    #[inline(always)]
    fn pow(self, e: Vf32) -> Vf32 {
        crate::pow::pow_f32_lanes(self, e)
    }
}
impl Pow for f64 {
    #[inline(always)]
    fn pow(self, e: f64) -> f64 {
        self.powf(e)
    }
}
macro_rules! pow_lanes {
    ($($t:ty),*) => {$(
        impl Pow for $t {
            #[inline]
            fn pow(self, e: Self) -> Self {
                let (x, e) = (self.to_array(), e.to_array());
                <$t>::from_array(core::array::from_fn(|i| x[i].powf(e[i])))
            }
        }
    )*};
}
pow_lanes!(Vf64);
float_lanes!(Vf32, Vf64, f32, f64);

/// `min` and `max` built-ins. On floats they follow the lanes' instructions exactly, for uni
/// values too: where one operand is NaN the result is the second operand.
pub trait MinMax: Copy {
    /// The smaller.
    fn min(self, o: Self) -> Self;
    /// The larger.
    fn max(self, o: Self) -> Self;
}
macro_rules! minmax_lanes {
    ($($t:ty),*) => {$(
        impl MinMax for $t {
            #[inline(always)] fn min(self, o: Self) -> Self { <$t>::min(self, o) }
            #[inline(always)] fn max(self, o: Self) -> Self { <$t>::max(self, o) }
        }
    )*};
}
minmax_lanes!(Vf32, Vf64, Vi32, Vu32);
macro_rules! minmax_ord {
    ($($t:ty),*) => {$(
        impl MinMax for $t {
            #[inline(always)] fn min(self, o: Self) -> Self { Ord::min(self, o) }
            #[inline(always)] fn max(self, o: Self) -> Self { Ord::max(self, o) }
        }
    )*};
}
minmax_ord!(i32, u32, usize, u64, i64);
macro_rules! minmax_uni_float {
    ($($t:ty => $l:ty),*) => {$(
        impl MinMax for $t {
            #[inline(always)] fn min(self, o: Self) -> Self { <$l>::splat(self).min(<$l>::splat(o)).extract(0) }
            #[inline(always)] fn max(self, o: Self) -> Self { <$l>::splat(self).max(<$l>::splat(o)).extract(0) }
        }
    )*};
}
minmax_uni_float!(f32 => Vf32, f64 => Vf64);

/// `abs` of integers (wrapping: `abs(i32::MIN)` is `i32::MIN`).
pub trait IntAbs: Copy {
    /// Absolute value.
    fn abs(self) -> Self;
}
impl IntAbs for Vi32 {
    #[inline(always)]
    fn abs(self) -> Self {
        Vi32::abs(self)
    }
}
impl IntAbs for i32 {
    #[inline(always)]
    fn abs(self) -> Self {
        self.wrapping_abs()
    }
}

/// The `as` conversions of the language, for lanes and uni values alike, with Rust's `as`
/// semantics (float to int truncates and saturates, NaN gives 0; bool gives 0 or 1).
pub trait CastTo<T> {
    /// Converts.
    fn cast_to(self) -> T;
}
macro_rules! cast_uni {
    ($($from:ty => $($to:ty),*);*) => {$($(
        impl CastTo<$to> for $from {
            #[inline(always)] fn cast_to(self) -> $to { self as $to }
        }
    )*)*};
}
cast_uni!(
    f32 => f32, f64, i32, u32, usize, u64, i64;
    f64 => f32, f64, i32, u32, usize, u64, i64;
    i32 => f32, f64, i32, u32, usize, u64, i64;
    u32 => f32, f64, i32, u32, usize, u64, i64;
    usize => f32, f64, i32, u32, usize, u64, i64;
    u64 => f32, f64, i32, u32, usize, u64, i64;
    i64 => f32, f64, i32, u32, usize, u64, i64;
    bool => i32, u32, usize, u64, i64
);
macro_rules! cast_lanes {
    ($($from:ty => $to:ty: |$v:ident| $e:expr);* $(;)?) => {$(
        impl CastTo<$to> for $from {
            #[inline(always)] fn cast_to(self) -> $to { let $v = self; $e }
        }
    )*};
}
cast_lanes!(
    Vf32 => Vf32: |v| v;
    Vf32 => Vf64: |v| v.to_f64();
    Vf32 => Vi32: |v| v.to_i32();
    Vf64 => Vf64: |v| v;
    Vf64 => Vf32: |v| v.to_f32();
    Vf64 => Vi32: |v| v.to_i32();
    Vi32 => Vi32: |v| v;
    Vi32 => Vf32: |v| v.to_f32();
    Vi32 => Vf64: |v| v.to_f64();
    Vi32 => Vu32: |v| v.to_u32_bits();
    Vu32 => Vu32: |v| v;
    Vu32 => Vf32: |v| v.to_f32();
    Vu32 => Vi32: |v| v.to_i32_bits();
    Vmask => Vi32: |v| Vi32::select(v, Vi32::splat(1), Vi32::splat(0));
    Vmask => Vu32: |v| Vu32::select(v, Vu32::splat(1), Vu32::splat(0));
);

/// Vector built-ins (`dot`, `cross`, `length`, `normalize`) for uni `glam::Vec3` / `DVec3` and
/// `Vec3v` / `DVec3v`.
pub trait Vector: Copy {
    /// The scalar type (`f32` or `Vf32`).
    type Scalar;
    /// Dot product.
    fn dot(self, o: Self) -> Self::Scalar;
    /// Cross product.
    fn cross(self, o: Self) -> Self;
    /// Euclidean length.
    fn length(self) -> Self::Scalar;
    /// The vector divided by its length.
    fn normalize(self) -> Self;
}
macro_rules! vector_impls {
    ($V:ty, $F:ty, $G:ty, $f:ty) => {
        impl Vector for $V {
            type Scalar = $F;
            #[inline(always)]
            fn dot(self, o: Self) -> $F {
                <$V>::dot(self, o)
            }
            #[inline(always)]
            fn cross(self, o: Self) -> Self {
                <$V>::cross(self, o)
            }
            #[inline(always)]
            fn length(self) -> $F {
                <$V>::length(self)
            }
            #[inline(always)]
            fn normalize(self) -> Self {
                <$V>::normalize(self)
            }
        }
        impl Vector for $G {
            type Scalar = $f;
            #[inline(always)]
            fn dot(self, o: Self) -> $f {
                <$G>::dot(self, o)
            }
            #[inline(always)]
            fn cross(self, o: Self) -> Self {
                <$G>::cross(self, o)
            }
            #[inline(always)]
            fn length(self) -> $f {
                <$G>::length(self)
            }
            #[inline(always)]
            fn normalize(self) -> Self {
                <$G>::normalize(self)
            }
        }
    };
}
vector_impls!(Vec3v, Vf32, glam::Vec3, f32);
vector_impls!(DVec3v, Vf64, glam::DVec3, f64);

/// All lanes equal to `e`: how a uni value meets a multi one.
#[inline(always)]
#[must_use]
pub fn splat<L: Lane>(e: L::Elem) -> L {
    L::splat(e)
}
