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

/// `wide`'s instructions are the build's: nothing is dispatched.
pub const DISPATCH: bool = false;
