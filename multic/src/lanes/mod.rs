//! The machine's SIMD lanes: the one module of multic that names `wide` (and `core::arch`).
//!
//! Two kinds of backend, chosen when multic is compiled:
//! - **`wide`** (`wide.rs`: one file per width, `avx512.rs`, `avx2.rs`, `baseline.rs`, `wide`'s
//!   vector types of the build's width and the loads it lacks), for builds with AVX2 in their
//!   target features (the workspace's, `-C target-cpu=native`) or `--cfg multic_lanes="wide"`.
//!   `LANES` follows the build: 16 f32 lanes with AVX-512F, 8 with AVX2, 4 otherwise (SSE2 or
//!   NEON, or `wide`'s scalar fallback).
//! - **Dispatching** (`dispatch.rs`), for x86-64 builds without AVX2 (a crate depending on multic
//!   with no flags) or `--cfg multic_lanes="dispatch"`: `LANES` is 16, held as plain arrays, and
//!   each kernel's block loop is compiled once per [`Level`] (AVX-512, AVX2 + FMA, baseline); the
//!   widest the CPU runs is chosen once at run time, or the one `MULTIC_ISA` names ([`level`],
//!   [`dispatch`]).
//!
//! One file per lane family (`f32.rs`, `int.rs`, `mask.rs`, `f64.rs`), the traits they share
//! (`traits.rs`, with the shared implementations in `macros.rs`) and the ISA report and
//! dispatch (`detect.rs`).
//!
//! A *chunk* is [`LANES`] virtual processors held in one SIMD register per value (with
//! dispatching, one to four registers of the chosen level). The lane types ([`Vf32`], [`Vf64`],
//! [`Vi32`], [`Vu32`], [`Vmask`]) are thin newtypes over the backend's vectors, so the rest of
//! the crate never names one. Every method is `#[inline(always)]`: a kernel written with them
//! compiles to the same instructions as one written with the backend's vectors directly.
//! [`isa()`] says what a build uses, how it was chosen and whether the CPU could do more.

use core::fmt;
use core::ops::{
    Add, AddAssign, BitAnd, BitAndAssign, BitOr, BitOrAssign, BitXor, BitXorAssign, Div, DivAssign, Mul,
    MulAssign, Neg, Not, Shl, Shr, Sub, SubAssign,
};

#[macro_use]
mod macros;
mod detect;
mod f32;
mod f64;
mod int;
mod mask;
// Which backend a build uses. `dispatch.rs` on x86-64 builds without AVX2 (an embedder's
// default) or where `--cfg multic_lanes="dispatch"` asks for it; `wide` at the build's width
// otherwise, or where `--cfg multic_lanes="wide"` asks for it.
#[cfg(all(
    target_arch = "x86_64",
    not(multic_lanes = "wide"),
    any(multic_lanes = "dispatch", not(target_feature = "avx2"))
))]
#[path = "dispatch.rs"]
mod native;
#[cfg(not(all(
    target_arch = "x86_64",
    not(multic_lanes = "wide"),
    any(multic_lanes = "dispatch", not(target_feature = "avx2"))
)))]
#[path = "wide.rs"]
mod native;
mod traits;

pub use detect::{ISA_VAR, IsaInfo, Level, dispatch, isa, level};
pub use f32::Vf32;
pub use f64::{Vf64, Vkey64};
pub use int::{Vi32, Vu32};
pub use mask::Vmask;
pub use traits::{FlatLane, Lane};

use native::{F32, F64H, I32, I64H, U32};

/// Which rounding of a float to an integer value a backend applies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Round {
    Floor,
    Ceil,
    Trunc,
    TiesEven,
}

/// Number of 32-bit lanes in one chunk: 16 with AVX-512F, 8 with AVX2, 4 otherwise.
pub const LANES: usize = native::LANES;
/// Lanes of one `f64` half-register: a [`Vf64`] holds two of them.
const HALF: usize = LANES / 2;
/// The widest chunk any build uses. Reductions combine VPs as if the lanes were this wide, so
/// their results are bit-identical whatever the build's lane width.
pub const MAX_LANES: usize = 16;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_match_isa() {
        let info = isa();
        if native::DISPATCH {
            // Sixteen lanes whatever runs them, in registers of the chosen level's width.
            assert_eq!((info.lanes, LANES, info.backend), (16, 16, "dispatch"));
            assert_eq!(info.isa, level().name());
            assert_eq!(info.register_lanes, level().register_lanes());
            assert_eq!(info.fma, level().fma());
            assert!(level().supported());
        } else {
            // What the build's target features say, independently of the backend's constants.
            let (lanes, name) = if cfg!(target_feature = "avx512f") {
                (16, Some("avx512f"))
            } else if cfg!(target_feature = "avx2") {
                (8, Some("avx2"))
            } else {
                (4, None)
            };
            assert_eq!((info.lanes, LANES, info.register_lanes, info.backend), (lanes, lanes, lanes, "wide"));
            if let Some(name) = name {
                assert_eq!(info.isa, name);
            }
            assert_eq!(info.fma, cfg!(target_feature = "fma"));
        }
        // Kernels run only with instructions the CPU has.
        assert!(info.cpu_lanes >= info.register_lanes, "{info:?}");
        assert_eq!(info.could_do_more(), info.cpu_lanes > info.register_lanes);
    }

    #[test]
    fn mask_bit_round_trip() {
        for bits in [0_u32, 1, 0b1011, (1 << LANES) - 1, 1 << (LANES - 1)] {
            assert_eq!(Vmask::from_bitmask(bits).bitmask(), bits);
            let (lo, hi) = Vmask::from_bitmask(bits).halves();
            assert_eq!(Vmask::from_halves(lo, hi).bitmask(), bits);
        }
        assert_eq!(Vmask::first(3).count(), 3.min(LANES as u32));
    }
}
