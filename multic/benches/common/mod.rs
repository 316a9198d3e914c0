//! The `wide` vectors of the build's width, for the hand-written loops the benches compare
//! multic against.
#![allow(dead_code, unused_imports)]

#[cfg(target_feature = "avx512f")]
mod w {
    pub type F = wide::f32x16;
    pub type I = wide::i32x16;
    pub type D = wide::f64x8;
}
#[cfg(all(target_feature = "avx2", not(target_feature = "avx512f")))]
mod w {
    pub type F = wide::f32x8;
    pub type I = wide::i32x8;
    pub type D = wide::f64x4;
}
#[cfg(not(any(target_feature = "avx2", target_feature = "avx512f")))]
mod w {
    pub type F = wide::f32x4;
    pub type I = wide::i32x4;
    pub type D = wide::f64x2;
}
pub use w::{D, F, I};

pub mod raysphere;
pub mod stencil;
