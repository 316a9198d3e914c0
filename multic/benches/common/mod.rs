//! The `wide` vectors of multic's chunk width, for the hand-written loops the benches compare
//! multic against.
#![allow(dead_code, unused_imports)]

/// `wide`'s vectors by width.
pub struct Width<const N: usize>;
pub trait Pick {
    type F;
    type I;
    type D;
}
impl Pick for Width<4> {
    type F = wide::f32x4;
    type I = wide::i32x4;
    type D = wide::f64x2;
}
impl Pick for Width<8> {
    type F = wide::f32x8;
    type I = wide::i32x8;
    type D = wide::f64x4;
}
impl Pick for Width<16> {
    type F = wide::f32x16;
    type I = wide::i32x16;
    type D = wide::f64x8;
}
// As wide as multic's chunks: the build's widest with a `wide` backend; 16 with the dispatching
// one, where `wide` compiles them for the build's instructions (SSE2 at baseline), as code
// written by hand without dispatch would be.
pub type F = <Width<{ multic::LANES }> as Pick>::F;
pub type I = <Width<{ multic::LANES }> as Pick>::I;
pub type D = <Width<{ multic::LANES }> as Pick>::D;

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
