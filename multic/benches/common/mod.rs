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

/// `a * b + c` with one rounding, as multic's lanes and `f32::mul_add` compute it. `wide`'s own
/// `mul_add` rounds twice on builds without FMA (the baseline backend), so the hand-written loops
/// call this to stay comparable bit for bit on every backend; with FMA it is `wide`'s.
#[inline(always)]
pub fn fma(a: F, b: F, c: F) -> F {
    if cfg!(any(target_feature = "fma", target_arch = "aarch64")) {
        a.mul_add(b, c)
    } else {
        let (x, y, z) = (a.to_array(), b.to_array(), c.to_array());
        F::new(core::array::from_fn(|i| x[i].mul_add(y[i], z[i])))
    }
}
