//! The baseline backend: 4 f32 lanes (SSE2 or NEON, or `wide`'s scalar fallback).

pub type F32 = wide::f32x4;
use super::Round;
pub type I32 = wide::i32x4;
pub type U32 = wide::u32x4;
pub type F64H = wide::f64x2;
pub type I64H = wide::i64x2;
pub const LANES: usize = 4;
#[cfg(target_arch = "aarch64")]
pub const ISA: &str = "neon";
#[cfg(all(target_arch = "x86_64", target_feature = "sse4.1"))]
pub const ISA: &str = "sse4.1";
#[cfg(all(target_arch = "x86_64", not(target_feature = "sse4.1")))]
pub const ISA: &str = "sse2";
#[cfg(not(any(target_arch = "aarch64", target_arch = "x86_64")))]
pub const ISA: &str = "scalar";
#[inline(always)]
pub fn loadu_f32(s: &[f32; LANES]) -> F32 {
    F32::from(*s)
}
#[inline(always)]
pub fn loadu_i32(s: &[i32; LANES]) -> I32 {
    I32::from(*s)
}
#[inline(always)]
pub fn loadu_u32(s: &[u32; LANES]) -> U32 {
    U32::from(*s)
}
#[inline(always)]
pub fn loadu_f64h(s: &[f64]) -> F64H {
    F64H::from(core::array::from_fn(|i| s[i]))
}
macro_rules! mask_load_lanes {
    ($name:ident, $t:ty, $v:ty, $n:expr) => {
        /// Lane by lane: lane l from `p + l` where bit l of `bits` is set, else `fill`.
        ///
        /// # Safety
        /// `p + l` must be readable for every selected lane.
        #[inline(always)]
        pub unsafe fn $name(p: *const $t, bits: u32, fill: $v) -> $v {
            let f = fill.to_array();
            // SAFETY: only selected lanes are read; the caller guarantees they are readable.
            <$v>::from(core::array::from_fn(|l| {
                if bits & (1 << l) != 0 { unsafe { *p.wrapping_add(l) } } else { f[l] }
            }))
        }
    };
}
mask_load_lanes!(mask_loadu_f32, f32, F32, LANES);
mask_load_lanes!(mask_loadu_i32, i32, I32, LANES);
mask_load_lanes!(mask_loadu_u32, u32, U32, LANES);
mask_load_lanes!(mask_loadu_f64h, f64, F64H, LANES / 2);
macro_rules! gather_lanes {
    ($name:ident, $t:ty, $v:ty) => {
        /// Lane by lane: lane l from `p + idx[l]` where bit l of `bits` is set, else `fill`.
        ///
        /// # Safety
        /// `p + idx[l]` must be readable for every selected lane.
        #[inline(always)]
        pub unsafe fn $name(p: *const $t, idx: I32, bits: u32, fill: $v) -> $v {
            let (f, i) = (fill.to_array(), idx.to_array());
            // SAFETY: only selected lanes are read; the caller guarantees they are readable.
            <$v>::from(core::array::from_fn(|l| {
                if bits & (1 << l) != 0 { unsafe { *p.add(i[l] as usize) } } else { f[l] }
            }))
        }
    };
}
gather_lanes!(gather_f32, f32, F32);
gather_lanes!(gather_i32, i32, I32);
gather_lanes!(gather_u32, u32, U32);
scatter_lanes!(scatter_f32, f32, F32);
scatter_lanes!(scatter_i32, i32, I32);
scatter_lanes!(scatter_u32, u32, U32);

/// Widens f32 lanes to two halves of f64 lanes, exactly.
#[inline(always)]
pub fn widen_f32(v: F32) -> (F64H, F64H) {
    let a = v.to_array();
    (
        F64H::from(core::array::from_fn(|i| f64::from(a[i]))),
        F64H::from(core::array::from_fn(|i| f64::from(a[i + LANES / 2]))),
    )
}
/// `wide`'s own instructions, used where the build has them.
mod wide_ops {
    use super::{F32, F64H, Round};
    wide_fma_and_rounding!(pub(super));
}

/// Whether `wide`'s `mul_add` is one rounding here (FMA, or NEON's fused multiply-add).
const FMA_IN_HARDWARE: bool = cfg!(any(target_feature = "fma", target_arch = "aarch64"));

/// Whether `wide`'s roundings are single instructions here (SSE4.1's `roundps`, NEON). Without
/// them `wide` emulates them and a zero result can lose its sign (`-0.3` rounds to `+0.0`).
const ROUND_IN_HARDWARE: bool = cfg!(any(target_feature = "sse4.1", target_arch = "aarch64"));

/// `a * b + c` with one rounding, as the scalar `f32::mul_add`. Without FMA `wide` rounds twice,
/// so such builds go lane by lane through the correctly rounded software `fma` (slow, but the
/// same result as every other backend and as uni values).
#[inline(always)]
pub fn mul_add_f32(a: F32, b: F32, c: F32) -> F32 {
    if FMA_IN_HARDWARE {
        return wide_ops::mul_add_f32(a, b, c);
    }
    let (x, y, z) = (a.to_array(), b.to_array(), c.to_array());
    F32::from(core::array::from_fn(|i| x[i].mul_add(y[i], z[i])))
}

/// As [`mul_add_f32`], for f64 half registers.
#[inline(always)]
pub fn mul_add_f64h(a: F64H, b: F64H, c: F64H) -> F64H {
    if FMA_IN_HARDWARE {
        return wide_ops::mul_add_f64h(a, b, c);
    }
    let (x, y, z) = (a.to_array(), b.to_array(), c.to_array());
    F64H::from(core::array::from_fn(|i| x[i].mul_add(y[i], z[i])))
}

/// Lane-wise `floor`, `ceil`, `trunc` and round-ties-to-even, as the scalar functions: lane by
/// lane where `wide` would emulate them.
#[inline(always)]
pub fn round_f32(v: F32, mode: Round) -> F32 {
    if ROUND_IN_HARDWARE {
        return wide_ops::round_f32(v, mode);
    }
    let f: fn(f32) -> f32 = match mode {
        Round::Floor => f32::floor,
        Round::Ceil => f32::ceil,
        Round::Trunc => f32::trunc,
        Round::TiesEven => f32::round_ties_even,
    };
    let x = v.to_array();
    F32::from(core::array::from_fn(|i| f(x[i])))
}
