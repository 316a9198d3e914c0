//! The `wide` backends: the build's widest lanes, chosen when multic is compiled.

#[cfg(target_feature = "avx2")]
#[cfg(not(target_feature = "avx512f"))]
#[path = "avx2.rs"]
mod isa;
#[cfg(target_feature = "avx512f")]
#[path = "avx512.rs"]
mod isa;
#[cfg(not(any(target_feature = "avx2", target_feature = "avx512f")))]
#[path = "baseline.rs"]
mod isa;

pub use isa::*;

use super::Round;

/// i32 lanes to f32, rounding to nearest (`wide` names the conversion by width).
#[inline(always)]
pub fn i32_to_f32(v: I32) -> F32 {
    #[cfg(target_feature = "avx512f")]
    {
        F32::from_i32x16(v)
    }
    #[cfg(all(target_feature = "avx2", not(target_feature = "avx512f")))]
    {
        F32::from_i32x8(v)
    }
    #[cfg(not(any(target_feature = "avx2", target_feature = "avx512f")))]
    {
        F32::from_i32x4(v)
    }
}

/// A mask's lanes from its bits by an instruction of the backend's own, where it has one
/// (`Vmask::from_bitmask` otherwise builds them by lanes): not for `wide`.
#[inline(always)]
pub fn mask_of_bits(_bits: u32) -> Option<I32> {
    None
}

/// [`mask_of_bits`] for the eight 64-bit lanes of a half (the low eight bits): not for `wide`.
#[inline(always)]
pub fn half_mask_of_bits(_bits: u32) -> Option<I64H> {
    None
}

/// `wide`'s instructions are the build's: nothing is dispatched.
pub const DISPATCH: bool = false;
