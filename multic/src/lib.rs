//! Data-parallel kernels over SIMD lanes in the style of MultiC.
//!
//! MultiC, the language of the WaveTracer SIMD machine, extended C with three things, and this
//! crate gives each of them to Rust:
//! 1. **`multi` and `uni` values.** A [`Multi<T>`] holds one value per virtual processor (VP) of
//!    a [`Space`]; a uni value is a plain Rust value.
//! 2. **Interprocessor communication.** [`Multi::shift`] (and [`Ctx::shifted`] inside a kernel)
//!    moves values by the same offset for every VP, with an explicit [`Edge`] mode.
//! 3. **Reductions** over the active VPs to a uni value ([`reduce`]): sum, subtraction, product,
//!    division, and, or, xor, max, min, with a result that is bit-identical on every machine.
//!
//! A space of 1 to 3 extents, of any size, is chosen at run time and *folded* onto the
//! machine: [`LANES`] SIMD lanes (16 with AVX-512, 8 with AVX2, 4 otherwise when built for the
//! native CPU; 16 in a build without target flags, which compiles each kernel for AVX-512, AVX2
//! and baseline x86-64 and runs the widest the CPU has: [`isa`], [`level`]) times the space's
//! threads. Kernels ([`Space::map`]) run chunk by chunk on registers, with masked control flow
//! ([`Ctx::where_`], [`Ctx::else_`]) narrowing the active set.
//!
//! ```
//! use multic::{Space, Edge, Vf32};
//! let space = Space::new_2d(5, 3)?;
//! // A multi value: each VP's x coordinate.
//! let x = space.map(|c| c.pcoord_f32(0));
//! // A fused kernel: a neighbour's value plus one, only where x > 1.
//! let y = space.map(|c| {
//!     let right = c.shifted(&x, [1, 0, 0], Edge::Fill(0.0));
//!     let mut out = Vf32::splat(-1.0);
//!     c.where_(c.load(&x).gt(1.0)).assign(&mut out, right + 1.0);
//!     out
//! });
//! assert_eq!(&y.to_vec()[..5], &[-1.0, -1.0, 4.0, 5.0, 1.0]);
//! // A reduction to a uni value.
//! assert_eq!(x.sum(), 30.0);
//! # Ok::<(), multic::SpaceError>(())
//! ```
#![deny(missing_docs)]
#![warn(clippy::pedantic)]
#![allow(
    clippy::cast_possible_truncation,
    clippy::cast_possible_wrap,
    clippy::cast_sign_loss,
    clippy::cast_precision_loss,
    clippy::cast_lossless,
    clippy::module_name_repetitions,
    clippy::inline_always,
    clippy::wildcard_imports,
    clippy::similar_names,
    clippy::many_single_char_names,
    clippy::return_self_not_must_use,
    clippy::must_use_candidate,
    clippy::doc_markdown,
    clippy::redundant_closure,
    clippy::missing_fields_in_debug,
    clippy::redundant_closure_for_method_calls
)]

#[doc(hidden)]
pub mod builtins;
pub mod comm;
pub mod copies;
pub mod exec;
#[doc = include_str!("../../docs/LANGUAGE.md")]
pub mod language {}
pub mod lanes;
pub mod multi;
pub mod pow;
pub mod reduce;
pub mod router;
pub mod scan;
pub mod space;
pub mod tiles;
pub mod vec3;
mod whole;

pub use comm::Edge;
pub use exec::{Ctx, Neighbor, Outputs, Updates};
/// The vector types kernels take and return as uni values (`uni Vec3`, `uni DVec3`), and the
/// crate they come from, so an embedder needs no `glam` dependency of its own.
pub use glam::{self, DVec3, Vec3};
pub use lanes::{
    FlatLane, ISA_VAR, IsaInfo, LANES, Lane, Level, MAX_LANES, Vf32, Vf64, Vi32, Vmask, Vu32, dispatch, isa,
    level,
};
pub use multi::{Elem, LenMismatch, Multi};
pub use reduce::Reduction;
pub use space::{BLOCK_VPS, MAX_VPS, Space, SpaceError};
pub use vec3::{DVec3v, Vec3v};

/// Items the `kernel!` macro's generated code names by absolute path. Not a stable API.
#[doc(hidden)]
pub mod __private {
    pub use crate::builtins::{CastTo, Float, IntAbs, MinMax, Vector, splat};
    pub use crate::comm::Edge;
    pub use crate::exec::{
        Ctx, Neighbor, Outputs, Shifted, Updates, View, check_space, run_split, run_unsplit,
    };
    pub use crate::lanes::{LANES, Lane, Vf32, Vf64, Vi32, Vmask, Vu32};
    pub use crate::multi::{Elem, Multi};
    pub use crate::reduce;
    pub use crate::router::{self, Index as _, SendSlot, Sends, Table};
    pub use crate::scan::scan_axis;
    pub use crate::space::Space;
    pub use crate::tiles::per_tile;
    pub use crate::vec3::{DVec3v, Vec3v};
    pub use glam::{DVec3, Vec3};
}

/// Defines data-parallel kernels in the multic language (MultiC's `multi` / `uni` values,
/// masked control flow, shifts and reductions); each becomes a Rust function whose first
/// argument is the [`Space`] it runs over. The language is described in `docs/LANGUAGE.md`.
///
/// ```
/// multic::kernel! {
///     /// One explicit step of the heat equation, with a cold border.
///     pub fn heat(t: multi f32, alpha: uni f32) -> multi f32 {
///         let lap = [.-1][.](t else 0.0) + [.+1][.](t else 0.0)
///             + [.][.-1](t else 0.0) + [.][.+1](t else 0.0) - 4.0 * t;
///         t + alpha * lap
///     }
/// }
/// let space = multic::Space::new_2d(3, 3)?;
/// let mut t = multic::Multi::splat(&space, 0.0_f32);
/// t.set(4, 1.0);
/// let next = heat(&space, &t, 0.25);
/// assert_eq!(next.to_vec(), [0.0, 0.25, 0.0, 0.25, 0.0, 0.25, 0.0, 0.25, 0.0]);
/// # Ok::<(), multic::SpaceError>(())
/// ```
pub use multic_macros::kernel;
