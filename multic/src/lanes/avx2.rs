//! The AVX2 backend: 8 f32 lanes, `wide`'s 256-bit vectors.

pub type F32 = wide::f32x8;
use super::Round;
pub type I32 = wide::i32x8;
pub type U32 = wide::u32x8;
pub type F64H = wide::f64x4;
pub type I64H = wide::i64x4;
pub const LANES: usize = 8;
pub const ISA: &str = "avx2";
use core::arch::x86_64::{__m256, __m256d, __m256i};
#[inline(always)]
pub fn loadu_f32(s: &[f32; LANES]) -> F32 {
    // SAFETY: the array holds exactly one vector's bytes; the load is unaligned.
    unsafe { core::ptr::read_unaligned(s.as_ptr().cast::<__m256>()) }.into()
}
#[inline(always)]
pub fn loadu_i32(s: &[i32; LANES]) -> I32 {
    // SAFETY: as above.
    unsafe { core::ptr::read_unaligned(s.as_ptr().cast::<__m256i>()) }.into()
}
#[inline(always)]
pub fn loadu_u32(s: &[u32; LANES]) -> U32 {
    // SAFETY: as above.
    unsafe { core::ptr::read_unaligned(s.as_ptr().cast::<__m256i>()) }.into()
}
#[inline(always)]
pub fn loadu_f64h(s: &[f64]) -> F64H {
    assert!(s.len() >= LANES / 2);
    // SAFETY: at least one half-vector of elements, checked above.
    unsafe { core::ptr::read_unaligned(s.as_ptr().cast::<__m256d>()) }.into()
}
use core::arch::x86_64::{_mm256_castps256_ps128, _mm256_cvtps_pd, _mm256_extractf128_ps};
use core::arch::x86_64::{_mm256_maskload_epi32, _mm256_maskload_pd, _mm256_maskload_ps};
/// Widens f32 lanes to two halves of f64 lanes, exactly.
#[inline(always)]
pub fn widen_f32(v: F32) -> (F64H, F64H) {
    let v: __m256 = v.into();
    // SAFETY: plain register operations on an AVX build.
    unsafe {
        (
            _mm256_cvtps_pd(_mm256_castps256_ps128(v)).into(),
            _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(v)).into(),
        )
    }
}
#[inline(always)]
fn lane_mask32(bits: u32) -> I32 {
    let lane_bit = I32::from(core::array::from_fn(|i| 1_i32 << i));
    !(I32::splat(bits as i32) & lane_bit).simd_eq(I32::splat(0))
}
/// Masked loads: lane l from `p + l` where bit l of `bits` is set, else from `fill`.
///
/// # Safety
/// `p + l` must be readable for every selected lane.
#[inline(always)]
pub unsafe fn mask_loadu_f32(p: *const f32, bits: u32, fill: F32) -> F32 {
    let m = lane_mask32(bits);
    // SAFETY: the caller guarantees the selected lanes are readable.
    let v: F32 = unsafe { _mm256_maskload_ps(p, m.into()) }.into();
    let mf: F32 = bytemuck::cast(m);
    mf.select(v, fill)
}
/// # Safety
/// As [`mask_loadu_f32`].
#[inline(always)]
pub unsafe fn mask_loadu_i32(p: *const i32, bits: u32, fill: I32) -> I32 {
    let m = lane_mask32(bits);
    // SAFETY: as above.
    let v: I32 = unsafe { _mm256_maskload_epi32(p, m.into()) }.into();
    m.select(v, fill)
}
/// # Safety
/// As [`mask_loadu_f32`].
#[inline(always)]
pub unsafe fn mask_loadu_u32(p: *const u32, bits: u32, fill: U32) -> U32 {
    // SAFETY: as above.
    bytemuck::cast(unsafe { mask_loadu_i32(p.cast::<i32>(), bits, bytemuck::cast(fill)) })
}
/// # Safety
/// As [`mask_loadu_f32`], for the `LANES / 2` lanes of a half.
#[inline(always)]
pub unsafe fn mask_loadu_f64h(p: *const f64, bits: u32, fill: F64H) -> F64H {
    let lane_bit = I64H::from(core::array::from_fn(|i| 1_i64 << i));
    let m = !(I64H::splat(i64::from(bits)) & lane_bit).simd_eq(I64H::splat(0));
    // SAFETY: as above.
    let v: F64H = unsafe { _mm256_maskload_pd(p, m.into()) }.into();
    let mf: F64H = bytemuck::cast(m);
    mf.select(v, fill)
}
use core::arch::x86_64::{_mm256_mask_i32gather_epi32, _mm256_mask_i32gather_ps};
/// Gathers: lane l from `p + idx[l]` where bit l of `bits` is set, else from `fill`, as one
/// `vgatherdps` / `vpgatherdd` (lanes not selected are not read).
///
/// # Safety
/// `p + idx[l]` must be readable for every selected lane.
#[inline(always)]
pub unsafe fn gather_f32(p: *const f32, idx: I32, bits: u32, fill: F32) -> F32 {
    let m: F32 = bytemuck::cast(lane_mask32(bits));
    // SAFETY: the caller guarantees the selected lanes are readable.
    unsafe { _mm256_mask_i32gather_ps::<4>(fill.into(), p, idx.into(), m.into()) }.into()
}
/// # Safety
/// As [`gather_f32`].
#[inline(always)]
pub unsafe fn gather_i32(p: *const i32, idx: I32, bits: u32, fill: I32) -> I32 {
    let m = lane_mask32(bits);
    // SAFETY: as above.
    unsafe { _mm256_mask_i32gather_epi32::<4>(fill.into(), p, idx.into(), m.into()) }.into()
}
/// # Safety
/// As [`gather_f32`].
#[inline(always)]
pub unsafe fn gather_u32(p: *const u32, idx: I32, bits: u32, fill: U32) -> U32 {
    // SAFETY: as above.
    bytemuck::cast(unsafe { gather_i32(p.cast::<i32>(), idx, bits, bytemuck::cast(fill)) })
}
scatter_lanes!(scatter_f32, f32, F32);
scatter_lanes!(scatter_i32, i32, I32);
scatter_lanes!(scatter_u32, u32, U32);
// x86-64-v3 and AVX-512 builds have FMA and `roundps`: `wide`'s instructions are exact.
wide_fma_and_rounding!(pub);
