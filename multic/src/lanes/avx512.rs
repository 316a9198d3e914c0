//! The AVX-512F backend: 16 f32 lanes, `wide`'s 512-bit vectors and masked loads as single
//! instructions.

pub type F32 = wide::f32x16;
use super::Round;
pub type I32 = wide::i32x16;
pub type U32 = wide::u32x16;
pub type F64H = wide::f64x8;
pub type I64H = wide::i64x8;
pub const LANES: usize = 16;
pub const ISA: &str = "avx512f";
use core::arch::x86_64::{__m512, __m512d, __m512i};
/// Unaligned loads as single vector instructions. (Copying the 64-byte-aligned `wide` type
/// with `read_unaligned` goes through the stack in two halves, and the reload stalls.)
#[inline(always)]
pub fn loadu_f32(s: &[f32; LANES]) -> F32 {
    // SAFETY: the array holds exactly one vector's bytes; the load is unaligned.
    unsafe { core::ptr::read_unaligned(s.as_ptr().cast::<__m512>()) }.into()
}
#[inline(always)]
pub fn loadu_i32(s: &[i32; LANES]) -> I32 {
    // SAFETY: as above.
    unsafe { core::ptr::read_unaligned(s.as_ptr().cast::<__m512i>()) }.into()
}
#[inline(always)]
pub fn loadu_u32(s: &[u32; LANES]) -> U32 {
    // SAFETY: as above.
    unsafe { core::ptr::read_unaligned(s.as_ptr().cast::<__m512i>()) }.into()
}
#[inline(always)]
pub fn loadu_f64h(s: &[f64]) -> F64H {
    assert!(s.len() >= LANES / 2);
    // SAFETY: at least one half-vector of elements, checked above.
    unsafe { core::ptr::read_unaligned(s.as_ptr().cast::<__m512d>()) }.into()
}
use core::arch::x86_64::{
    _mm256_castpd_ps, _mm512_castps_pd, _mm512_castps512_ps256, _mm512_cvtps_pd, _mm512_extractf64x4_pd,
};
use core::arch::x86_64::{_mm512_mask_loadu_epi32, _mm512_mask_loadu_pd, _mm512_mask_loadu_ps};
/// Widens f32 lanes to two halves of f64 lanes, exactly.
#[inline(always)]
pub fn widen_f32(v: F32) -> (F64H, F64H) {
    let v: __m512 = v.into();
    // SAFETY: plain register operations on an AVX-512F build.
    unsafe {
        let hi = _mm256_castpd_ps(_mm512_extractf64x4_pd::<1>(_mm512_castps_pd(v)));
        (_mm512_cvtps_pd(_mm512_castps512_ps256(v)).into(), _mm512_cvtps_pd(hi).into())
    }
}
/// Masked loads: lane l from `p + l` where bit l of `bits` is set, else from `fill`. Lanes
/// not selected are not read (the hardware suppresses their faults).
///
/// # Safety
/// `p + l` must be readable for every selected lane.
#[inline(always)]
pub unsafe fn mask_loadu_f32(p: *const f32, bits: u32, fill: F32) -> F32 {
    // SAFETY: the caller guarantees the selected lanes are readable.
    unsafe { _mm512_mask_loadu_ps(fill.into(), bits as u16, p) }.into()
}
/// # Safety
/// As [`mask_loadu_f32`].
#[inline(always)]
pub unsafe fn mask_loadu_i32(p: *const i32, bits: u32, fill: I32) -> I32 {
    // SAFETY: as above.
    unsafe { _mm512_mask_loadu_epi32(fill.into(), bits as u16, p) }.into()
}
/// # Safety
/// As [`mask_loadu_f32`].
#[inline(always)]
pub unsafe fn mask_loadu_u32(p: *const u32, bits: u32, fill: U32) -> U32 {
    // SAFETY: as above.
    unsafe { _mm512_mask_loadu_epi32(fill.into(), bits as u16, p.cast::<i32>()) }.into()
}
/// # Safety
/// As [`mask_loadu_f32`], for the `LANES / 2` lanes of a half.
#[inline(always)]
pub unsafe fn mask_loadu_f64h(p: *const f64, bits: u32, fill: F64H) -> F64H {
    // SAFETY: as above.
    unsafe { _mm512_mask_loadu_pd(fill.into(), bits as u8, p) }.into()
}
use core::arch::x86_64::{
    _mm512_mask_i32gather_epi32, _mm512_mask_i32gather_ps, _mm512_mask_i32scatter_epi32,
    _mm512_mask_i32scatter_ps,
};
/// Gathers: lane l from `p + idx[l]` where bit l of `bits` is set, else from `fill`, as one
/// `vgatherdps` / `vpgatherdd` (lanes not selected are not read).
///
/// # Safety
/// `p + idx[l]` must be readable for every selected lane.
#[inline(always)]
pub unsafe fn gather_f32(p: *const f32, idx: I32, bits: u32, fill: F32) -> F32 {
    // SAFETY: the caller guarantees the selected lanes are readable.
    unsafe { _mm512_mask_i32gather_ps::<4>(fill.into(), bits as u16, idx.into(), p) }.into()
}
/// # Safety
/// As [`gather_f32`].
#[inline(always)]
pub unsafe fn gather_i32(p: *const i32, idx: I32, bits: u32, fill: I32) -> I32 {
    // SAFETY: as above.
    unsafe { _mm512_mask_i32gather_epi32::<4>(fill.into(), bits as u16, idx.into(), p) }.into()
}
/// # Safety
/// As [`gather_f32`].
#[inline(always)]
pub unsafe fn gather_u32(p: *const u32, idx: I32, bits: u32, fill: U32) -> U32 {
    // SAFETY: as above.
    bytemuck::cast(unsafe { gather_i32(p.cast::<i32>(), idx, bits, bytemuck::cast(fill)) })
}
/// Scatters: `v`'s lane l to `p + idx[l]` where bit l of `bits` is set, as one `vscatterdps` /
/// `vpscatterdd` (for lanes naming one element, the highest lane's value is left).
///
/// # Safety
/// `p + idx[l]` must be writable for every selected lane.
#[inline(always)]
pub unsafe fn scatter_f32(p: *mut f32, idx: I32, bits: u32, v: F32) {
    // SAFETY: the caller guarantees the selected lanes are writable.
    unsafe { _mm512_mask_i32scatter_ps::<4>(p, bits as u16, idx.into(), v.into()) }
}
/// # Safety
/// As [`scatter_f32`].
#[inline(always)]
pub unsafe fn scatter_i32(p: *mut i32, idx: I32, bits: u32, v: I32) {
    // SAFETY: as above.
    unsafe { _mm512_mask_i32scatter_epi32::<4>(p, bits as u16, idx.into(), v.into()) }
}
/// # Safety
/// As [`scatter_f32`].
#[inline(always)]
pub unsafe fn scatter_u32(p: *mut u32, idx: I32, bits: u32, v: U32) {
    // SAFETY: as above.
    unsafe { scatter_i32(p.cast::<i32>(), idx, bits, bytemuck::cast(v)) }
}
// x86-64-v3 and AVX-512 builds have FMA and `roundps`: `wide`'s instructions are exact.
wide_fma_and_rounding!(pub);
