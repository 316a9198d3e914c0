//! The machine's SIMD lanes: the one module of multic that names `wide`.
//!
//! A *chunk* is [`LANES`] virtual processors held in one SIMD register per value. The lane types
//! ([`Vf32`], [`Vf64`], [`Vi32`], [`Vu32`], [`Vmask`]) are thin newtypes over `wide`'s vectors,
//! so that another backend (a run-time dispatched one, say) can replace this module without
//! touching the rest of the crate. Every method is `#[inline(always)]`: a kernel written with
//! them compiles to the same instructions as one written with `wide` directly.
//!
//! `LANES` follows the build's ISA: 16 f32 lanes with AVX-512F, 8 with AVX2, 4 otherwise (SSE2 or
//! NEON, or `wide`'s scalar fallback). `wide` picks instructions at compile time only, which is
//! why the workspace builds with `-C target-cpu=native`; [`isa()`] says what a build uses and
//! whether the CPU it runs on could do more.

use core::fmt;
use core::ops::{
    Add, AddAssign, BitAnd, BitAndAssign, BitOr, BitOrAssign, BitXor, BitXorAssign, Div, DivAssign, Mul,
    MulAssign, Neg, Not, Shl, Shr, Sub, SubAssign,
};

#[cfg(target_feature = "avx512f")]
mod native {
    pub type F32 = wide::f32x16;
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
}
#[cfg(all(target_feature = "avx2", not(target_feature = "avx512f")))]
mod native {
    pub type F32 = wide::f32x8;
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
        let lane_bit = I32::new(core::array::from_fn(|i| 1_i32 << i));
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
        let lane_bit = I64H::new(core::array::from_fn(|i| 1_i64 << i));
        let m = !(I64H::splat(i64::from(bits)) & lane_bit).simd_eq(I64H::splat(0));
        // SAFETY: as above.
        let v: F64H = unsafe { _mm256_maskload_pd(p, m.into()) }.into();
        let mf: F64H = bytemuck::cast(m);
        mf.select(v, fill)
    }
}
#[cfg(not(any(target_feature = "avx2", target_feature = "avx512f")))]
mod native {
    pub type F32 = wide::f32x4;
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
        F32::new(*s)
    }
    #[inline(always)]
    pub fn loadu_i32(s: &[i32; LANES]) -> I32 {
        I32::new(*s)
    }
    #[inline(always)]
    pub fn loadu_u32(s: &[u32; LANES]) -> U32 {
        U32::new(*s)
    }
    #[inline(always)]
    pub fn loadu_f64h(s: &[f64]) -> F64H {
        F64H::new(core::array::from_fn(|i| s[i]))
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
                <$v>::new(core::array::from_fn(|l| {
                    if bits & (1 << l) != 0 { unsafe { *p.wrapping_add(l) } } else { f[l] }
                }))
            }
        };
    }
    mask_load_lanes!(mask_loadu_f32, f32, F32, LANES);
    mask_load_lanes!(mask_loadu_i32, i32, I32, LANES);
    mask_load_lanes!(mask_loadu_u32, u32, U32, LANES);
    mask_load_lanes!(mask_loadu_f64h, f64, F64H, LANES / 2);
    /// Widens f32 lanes to two halves of f64 lanes, exactly.
    #[inline(always)]
    pub fn widen_f32(v: F32) -> (F64H, F64H) {
        let a = v.to_array();
        (
            F64H::new(core::array::from_fn(|i| f64::from(a[i]))),
            F64H::new(core::array::from_fn(|i| f64::from(a[i + LANES / 2]))),
        )
    }
}
use native::{F32, F64H, I32, I64H, U32};

/// Number of 32-bit lanes in one chunk: 16 with AVX-512F, 8 with AVX2, 4 otherwise.
pub const LANES: usize = native::LANES;
/// Lanes of one `f64` half-register: a [`Vf64`] holds two of them.
const HALF: usize = LANES / 2;
/// The widest chunk any build uses. Reductions combine VPs as if the lanes were this wide, so
/// their results are bit-identical whatever the build's lane width.
pub const MAX_LANES: usize = 16;

/// What a build's lanes are, and what the running CPU could do.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IsaInfo {
    /// The instruction set the build was compiled for (`avx512f`, `avx2`, `sse4.1`, ...).
    pub isa: &'static str,
    /// f32 lanes per chunk in this build.
    pub lanes: usize,
    /// Whether fused multiply-add is compiled in (`mul_add` is a single rounding).
    pub fma: bool,
    /// The widest lane count the running CPU supports (checked at run time).
    pub cpu_lanes: usize,
}

impl IsaInfo {
    /// True when the CPU could run wider lanes than the build uses (rebuild with
    /// `-C target-cpu=native`).
    #[must_use]
    pub fn could_do_more(&self) -> bool {
        self.cpu_lanes > self.lanes
    }
}

impl fmt::Display for IsaInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} x{} f32 lanes{}", self.isa, self.lanes, if self.fma { ", fma" } else { "" })?;
        if self.could_do_more() {
            write!(f, " (warning: this CPU has {} lanes; build with -C target-cpu=native)", self.cpu_lanes)?;
        }
        Ok(())
    }
}

/// Reports the ISA and lane width this build uses and whether the CPU could do more.
#[must_use]
pub fn isa() -> IsaInfo {
    IsaInfo { isa: native::ISA, lanes: LANES, fma: cfg!(target_feature = "fma"), cpu_lanes: cpu_lanes() }
}

#[cfg(target_arch = "x86_64")]
fn cpu_lanes() -> usize {
    if std::arch::is_x86_feature_detected!("avx512f") {
        16
    } else if std::arch::is_x86_feature_detected!("avx2") {
        8
    } else {
        4
    }
}

#[cfg(not(target_arch = "x86_64"))]
fn cpu_lanes() -> usize {
    LANES
}

/// A chunk of lane values of one element type: the register form of a [`crate::Multi`].
pub trait Lane: Copy + Send + Sync + Default + fmt::Debug + 'static {
    /// The element type of one lane.
    type Elem: Copy + Send + Sync + Default + fmt::Debug + PartialEq + 'static;
    /// All lanes equal to `e`.
    fn splat(e: Self::Elem) -> Self;
    /// Lanes from an array, lane 0 first.
    fn from_array(a: [Self::Elem; LANES]) -> Self;
    /// The lanes as an array, lane 0 first.
    fn to_array(self) -> [Self::Elem; LANES];
    /// Per lane, `if_true` where `mask` is set and `if_false` elsewhere.
    fn select(mask: Vmask, if_true: Self, if_false: Self) -> Self;
    /// Lane `i` (panics if `i >= LANES`).
    #[inline(always)]
    fn extract(self, i: usize) -> Self::Elem {
        self.to_array()[i]
    }
    /// Lanes from a function of the lane index.
    #[inline(always)]
    fn from_fn(f: impl FnMut(usize) -> Self::Elem) -> Self {
        Self::from_array(core::array::from_fn(f))
    }
}

/// A lane type whose memory layout is exactly `[Elem; LANES]`, so a run of chunks can be viewed as
/// a flat slice of elements (VP order).
///
/// # Safety
/// Implementors must be `#[repr(transparent)]` or `#[repr(C)]` over vectors whose layout is
/// `[Self::Elem; LANES]` with no padding, and every bit pattern must be valid.
pub unsafe trait FlatLane: Lane + bytemuck::Pod {
    /// The element as stored in memory (`bool` masks are stored as `i32` 0 / -1).
    type Stored: bytemuck::Pod + Copy + Send + Sync + PartialEq + fmt::Debug;
    /// Converts an element to its stored form.
    fn store_elem(e: Self::Elem) -> Self::Stored;
    /// Converts a stored element back.
    fn load_elem(s: Self::Stored) -> Self::Elem;
    /// Loads a chunk from the first `LANES` stored elements of `s` (unaligned).
    ///
    /// # Panics
    /// If `s` holds fewer than `LANES` elements.
    fn load_unaligned(s: &[Self::Stored]) -> Self;
    /// Lane `l` from `s[start + l]` where bit `l` of `bits` is set, and from `fill` elsewhere;
    /// lanes not selected are not read, so `start` may lie outside `s`.
    ///
    /// # Panics
    /// If a selected lane's index lies outside `s`.
    #[inline(always)]
    fn load_masked(s: &[Self::Stored], start: isize, bits: u32, fill: Self) -> Self {
        let bits = bits & ((1_u64 << LANES) - 1) as u32;
        if bits == 0 {
            return fill;
        }
        let lo = start + bits.trailing_zeros() as isize;
        let hi = start + bits.ilog2() as isize;
        assert!(lo >= 0 && (hi as usize) < s.len(), "load_masked: lanes {lo}..={hi} outside 0..{}", s.len());
        // SAFETY: every selected lane lies in `lo..=hi`, inside `s`, as just checked.
        unsafe { Self::load_masked_unchecked(s.as_ptr().wrapping_offset(start), bits, fill) }
    }
    /// [`FlatLane::load_masked`] without the bounds check.
    ///
    /// # Safety
    /// `p + l` must be readable for every lane `l` selected by `bits`.
    unsafe fn load_masked_unchecked(p: *const Self::Stored, bits: u32, fill: Self) -> Self;
}

macro_rules! forward_binop {
    ($ty:ident, $elem:ty, $($tr:ident $m:ident $tra:ident $ma:ident),*) => {$(
        impl $tr for $ty {
            type Output = $ty;
            #[inline(always)]
            fn $m(self, rhs: $ty) -> $ty { $ty(self.0.$m(rhs.0)) }
        }
        impl $tr<$elem> for $ty {
            type Output = $ty;
            #[inline(always)]
            fn $m(self, rhs: $elem) -> $ty { $ty(self.0.$m(<$ty>::splat(rhs).0)) }
        }
        impl $tr<$ty> for $elem {
            type Output = $ty;
            #[inline(always)]
            fn $m(self, rhs: $ty) -> $ty { $ty(<$ty>::splat(self).0.$m(rhs.0)) }
        }
        impl $tra for $ty {
            #[inline(always)]
            fn $ma(&mut self, rhs: $ty) { *self = (*self).$m(rhs); }
        }
        impl $tra<$elem> for $ty {
            #[inline(always)]
            fn $ma(&mut self, rhs: $elem) { *self = (*self).$m(rhs); }
        }
    )*};
}

macro_rules! compare_ops {
    ($ty:ident, $elem:ty) => {
        impl $ty {
            /// Lane-wise `self == rhs`.
            #[inline(always)]
            #[must_use]
            pub fn eq(self, rhs: impl Into<$ty>) -> Vmask {
                Vmask::from_lanes(bytemuck::cast(self.0.simd_eq(rhs.into().0)))
            }
            /// Lane-wise `self != rhs` (true where either is NaN).
            #[inline(always)]
            #[must_use]
            pub fn ne(self, rhs: impl Into<$ty>) -> Vmask {
                Vmask::from_lanes(bytemuck::cast(self.0.simd_ne(rhs.into().0)))
            }
            /// Lane-wise `self < rhs`.
            #[inline(always)]
            #[must_use]
            pub fn lt(self, rhs: impl Into<$ty>) -> Vmask {
                Vmask::from_lanes(bytemuck::cast(self.0.simd_lt(rhs.into().0)))
            }
            /// Lane-wise `self <= rhs`.
            #[inline(always)]
            #[must_use]
            pub fn le(self, rhs: impl Into<$ty>) -> Vmask {
                Vmask::from_lanes(bytemuck::cast(self.0.simd_le(rhs.into().0)))
            }
            /// Lane-wise `self > rhs`.
            #[inline(always)]
            #[must_use]
            pub fn gt(self, rhs: impl Into<$ty>) -> Vmask {
                Vmask::from_lanes(bytemuck::cast(self.0.simd_gt(rhs.into().0)))
            }
            /// Lane-wise `self >= rhs`.
            #[inline(always)]
            #[must_use]
            pub fn ge(self, rhs: impl Into<$ty>) -> Vmask {
                Vmask::from_lanes(bytemuck::cast(self.0.simd_ge(rhs.into().0)))
            }
        }
    };
}

macro_rules! lane_common {
    ($ty:ident, $inner:ty, $elem:ty, $loadu:ident, $mloadu:ident) => {
        impl $ty {
            /// All lanes equal to `e`.
            #[inline(always)]
            #[must_use]
            pub fn splat(e: $elem) -> Self {
                $ty(<$inner>::splat(e))
            }
            /// Lanes from an array, lane 0 first.
            #[inline(always)]
            #[must_use]
            pub fn from_array(a: [$elem; LANES]) -> Self {
                $ty(<$inner>::new(a))
            }
            /// The lanes as an array, lane 0 first.
            #[inline(always)]
            #[must_use]
            pub fn to_array(self) -> [$elem; LANES] {
                self.0.to_array()
            }
            /// Per lane, `if_true` where `mask` is set and `if_false` elsewhere.
            #[inline(always)]
            #[must_use]
            pub fn select(mask: Vmask, if_true: Self, if_false: Self) -> Self {
                <Self as Lane>::select(mask, if_true, if_false)
            }
            /// Lane-wise maximum (for floats, a NaN lane yields the other operand).
            #[inline(always)]
            #[must_use]
            pub fn max(self, rhs: Self) -> Self {
                $ty(self.0.max(rhs.0))
            }
            /// Lane-wise minimum (for floats, a NaN lane yields the other operand).
            #[inline(always)]
            #[must_use]
            pub fn min(self, rhs: Self) -> Self {
                $ty(self.0.min(rhs.0))
            }
        }
        impl Lane for $ty {
            type Elem = $elem;
            #[inline(always)]
            fn splat(e: $elem) -> Self {
                $ty::splat(e)
            }
            #[inline(always)]
            fn from_array(a: [$elem; LANES]) -> Self {
                $ty::from_array(a)
            }
            #[inline(always)]
            fn to_array(self) -> [$elem; LANES] {
                $ty::to_array(self)
            }
            #[inline(always)]
            fn select(mask: Vmask, if_true: Self, if_false: Self) -> Self {
                let m: $inner = bytemuck::cast(mask.0);
                $ty(m.select(if_true.0, if_false.0))
            }
        }
        // SAFETY: a transparent wrapper over a `wide` vector, which is `[elem; LANES]` in memory.
        unsafe impl FlatLane for $ty {
            type Stored = $elem;
            #[inline(always)]
            fn store_elem(e: $elem) -> $elem {
                e
            }
            #[inline(always)]
            fn load_elem(s: $elem) -> $elem {
                s
            }
            #[inline(always)]
            fn load_unaligned(s: &[$elem]) -> Self {
                let a: &[$elem; LANES] = s[..LANES].try_into().expect("LANES elements");
                $ty(native::$loadu(a))
            }
            #[inline(always)]
            unsafe fn load_masked_unchecked(p: *const $elem, bits: u32, fill: Self) -> Self {
                // SAFETY: forwarded contract.
                $ty(unsafe { native::$mloadu(p, bits, fill.0) })
            }
        }
        impl From<$elem> for $ty {
            #[inline(always)]
            fn from(e: $elem) -> Self {
                $ty::splat(e)
            }
        }
        impl fmt::Debug for $ty {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.debug_list().entries(self.to_array()).finish()
            }
        }
        // SAFETY: transparent over a Pod vector.
        unsafe impl bytemuck::Zeroable for $ty {}
        // SAFETY: transparent over a Pod vector.
        unsafe impl bytemuck::Pod for $ty {}
    };
}

/// `LANES` f32 values, one per virtual processor of a chunk.
#[derive(Clone, Copy, Default, PartialEq)]
#[repr(transparent)]
pub struct Vf32(F32);

/// `LANES` i32 values (arithmetic wraps on overflow).
#[derive(Clone, Copy, Default, PartialEq)]
#[repr(transparent)]
pub struct Vi32(I32);

/// `LANES` u32 values (arithmetic wraps on overflow).
#[derive(Clone, Copy, Default, PartialEq)]
#[repr(transparent)]
pub struct Vu32(U32);

lane_common!(Vf32, F32, f32, loadu_f32, mask_loadu_f32);
lane_common!(Vi32, I32, i32, loadu_i32, mask_loadu_i32);
lane_common!(Vu32, U32, u32, loadu_u32, mask_loadu_u32);
compare_ops!(Vf32, f32);
compare_ops!(Vi32, i32);
compare_ops!(Vu32, u32);
forward_binop!(Vf32, f32, Add add AddAssign add_assign, Sub sub SubAssign sub_assign,
    Mul mul MulAssign mul_assign, Div div DivAssign div_assign);
forward_binop!(Vi32, i32, Add add AddAssign add_assign, Sub sub SubAssign sub_assign,
    Mul mul MulAssign mul_assign, BitAnd bitand BitAndAssign bitand_assign,
    BitOr bitor BitOrAssign bitor_assign, BitXor bitxor BitXorAssign bitxor_assign);
forward_binop!(Vu32, u32, Add add AddAssign add_assign, Sub sub SubAssign sub_assign,
    Mul mul MulAssign mul_assign, BitAnd bitand BitAndAssign bitand_assign,
    BitOr bitor BitOrAssign bitor_assign, BitXor bitxor BitXorAssign bitxor_assign);

impl Neg for Vf32 {
    type Output = Vf32;
    #[inline(always)]
    fn neg(self) -> Vf32 {
        Vf32(-self.0)
    }
}
impl Neg for Vi32 {
    type Output = Vi32;
    #[inline(always)]
    fn neg(self) -> Vi32 {
        Vi32(I32::splat(0) - self.0)
    }
}
impl Not for Vi32 {
    type Output = Vi32;
    #[inline(always)]
    fn not(self) -> Vi32 {
        Vi32(!self.0)
    }
}
impl Not for Vu32 {
    type Output = Vu32;
    #[inline(always)]
    fn not(self) -> Vu32 {
        Vu32(!self.0)
    }
}
macro_rules! int_shifts {
    ($ty:ident) => {
        impl Shl<u32> for $ty {
            type Output = $ty;
            /// Shift left by `rhs` bits; `rhs` is taken modulo 32 (as `wrapping_shl`).
            #[inline(always)]
            fn shl(self, rhs: u32) -> $ty {
                $ty(self.0 << (rhs & 31))
            }
        }
        impl Shr<u32> for $ty {
            type Output = $ty;
            /// Shift right by `rhs` bits (arithmetic for i32, logical for u32); `rhs` modulo 32.
            #[inline(always)]
            fn shr(self, rhs: u32) -> $ty {
                $ty(self.0 >> (rhs & 31))
            }
        }
    };
}
int_shifts!(Vi32);
int_shifts!(Vu32);

impl Vf32 {
    /// `self * a + b`, with a single rounding when the build has FMA.
    #[inline(always)]
    #[must_use]
    pub fn mul_add(self, a: Vf32, b: Vf32) -> Vf32 {
        Vf32(self.0.mul_add(a.0, b.0))
    }
    /// Correctly rounded square root (NaN for negative lanes).
    #[inline(always)]
    #[must_use]
    pub fn sqrt(self) -> Vf32 {
        Vf32(self.0.sqrt())
    }
    /// Absolute value (clears the sign bit).
    #[inline(always)]
    #[must_use]
    pub fn abs(self) -> Vf32 {
        Vf32(self.0.abs())
    }
    /// Largest integer not above each lane.
    #[inline(always)]
    #[must_use]
    pub fn floor(self) -> Vf32 {
        Vf32(self.0.floor())
    }
    /// Smallest integer not below each lane.
    #[inline(always)]
    #[must_use]
    pub fn ceil(self) -> Vf32 {
        Vf32(self.0.ceil())
    }
    /// Integer part, rounding toward zero.
    #[inline(always)]
    #[must_use]
    pub fn trunc(self) -> Vf32 {
        Vf32(self.0.trunc())
    }
    /// Nearest integer, ties to even.
    #[inline(always)]
    #[must_use]
    pub fn round_ties_even(self) -> Vf32 {
        Vf32(self.0.round_ties_even())
    }
    /// `1 / self`, correctly rounded.
    #[inline(always)]
    #[must_use]
    pub fn recip(self) -> Vf32 {
        Vf32(F32::splat(1.0) / self.0)
    }
    /// Magnitude of `self` with the sign of `sign`.
    #[inline(always)]
    #[must_use]
    pub fn copysign(self, sign: Vf32) -> Vf32 {
        let mag: I32 = bytemuck::cast::<F32, I32>(self.0) & I32::splat(i32::MAX);
        let sgn: I32 = bytemuck::cast::<F32, I32>(sign.0) & I32::splat(i32::MIN);
        Vf32(bytemuck::cast(mag | sgn))
    }
    /// Lanes holding NaN.
    #[inline(always)]
    #[must_use]
    pub fn is_nan(self) -> Vmask {
        self.ne(self)
    }
    /// Lanes that are neither infinite nor NaN.
    #[inline(always)]
    #[must_use]
    pub fn is_finite(self) -> Vmask {
        Vmask::from_lanes(bytemuck::cast(self.0.is_finite()))
    }
    /// Lanes whose sign bit is set (including -0.0 and negative NaN).
    #[inline(always)]
    #[must_use]
    pub fn is_sign_negative(self) -> Vmask {
        Vmask::from_lanes((self.to_bits() >> 31_u32).0).ne_zero_bits()
    }
    /// The raw bits of each lane.
    #[inline(always)]
    #[must_use]
    pub fn to_bits(self) -> Vi32 {
        Vi32(bytemuck::cast(self.0))
    }
    /// Lanes from raw bits.
    #[inline(always)]
    #[must_use]
    pub fn from_bits(bits: Vi32) -> Vf32 {
        Vf32(bytemuck::cast(bits.0))
    }
    /// Converts to i32 as Rust's `as` does: toward zero, saturating, NaN to 0.
    #[inline(always)]
    #[must_use]
    pub fn to_i32(self) -> Vi32 {
        Vi32(self.0.trunc_int())
    }
    /// Widens to f64 lanes (exact).
    #[inline(always)]
    #[must_use]
    pub fn to_f64(self) -> Vf64 {
        let (lo, hi) = native::widen_f32(self.0);
        Vf64 { lo, hi }
    }
}

impl Vi32 {
    /// Converts to f32 (rounding to nearest as `as` does).
    #[inline(always)]
    #[must_use]
    pub fn to_f32(self) -> Vf32 {
        Vf32(F32::from_i32x16_like(self.0))
    }
    /// Lane-wise absolute value (wrapping: `abs(i32::MIN) == i32::MIN`).
    #[inline(always)]
    #[must_use]
    pub fn abs(self) -> Vi32 {
        Vi32(self.0.abs())
    }
    /// Reinterprets the bits as u32.
    #[inline(always)]
    #[must_use]
    pub fn to_u32_bits(self) -> Vu32 {
        Vu32(bytemuck::cast(self.0))
    }
    /// Lanes `[0, 1, 2, ..., LANES - 1]`.
    #[inline(always)]
    #[must_use]
    pub fn iota() -> Vi32 {
        Vi32::from_fn(|i| i as i32)
    }
    /// Converts to f64 lanes (exact).
    #[inline(always)]
    #[must_use]
    pub fn to_f64(self) -> Vf64 {
        let a = self.to_array();
        Vf64 {
            lo: F64H::new(core::array::from_fn(|i| f64::from(a[i]))),
            hi: F64H::new(core::array::from_fn(|i| f64::from(a[i + HALF]))),
        }
    }
}

impl Vu32 {
    /// Converts to f32 (rounding to nearest as `as` does).
    #[inline(always)]
    #[must_use]
    pub fn to_f32(self) -> Vf32 {
        let a = self.to_array();
        Vf32::from_fn(|i| a[i] as f32)
    }
    /// Reinterprets the bits as i32.
    #[inline(always)]
    #[must_use]
    pub fn to_i32_bits(self) -> Vi32 {
        Vi32(bytemuck::cast(self.0))
    }
}

/// Conversion from i32 lanes to f32 lanes, named the same whatever the width.
trait FromIntLanes {
    fn from_i32x16_like(v: I32) -> Self;
}
impl FromIntLanes for F32 {
    #[inline(always)]
    fn from_i32x16_like(v: I32) -> Self {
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
}

/// An activity mask: one bool per lane, stored as i32 lanes of 0 (false) or -1 (true).
#[derive(Clone, Copy, Default, PartialEq)]
#[repr(transparent)]
pub struct Vmask(I32);

impl Vmask {
    #[inline(always)]
    fn from_lanes(v: I32) -> Vmask {
        Vmask(v)
    }
    #[inline(always)]
    fn ne_zero_bits(self) -> Vmask {
        Vmask(!self.0.simd_eq(I32::splat(0)))
    }
    /// All lanes `b`.
    #[inline(always)]
    #[must_use]
    pub fn splat(b: bool) -> Vmask {
        Vmask(I32::splat(-i32::from(b)))
    }
    /// Every lane set.
    #[inline(always)]
    #[must_use]
    pub fn all_set() -> Vmask {
        Vmask::splat(true)
    }
    /// No lane set.
    #[inline(always)]
    #[must_use]
    pub fn none_set() -> Vmask {
        Vmask::splat(false)
    }
    /// Lanes from bools, lane 0 first.
    #[inline(always)]
    #[must_use]
    pub fn from_array(a: [bool; LANES]) -> Vmask {
        Vmask(I32::new(core::array::from_fn(|i| -i32::from(a[i]))))
    }
    /// The lanes as bools.
    #[inline(always)]
    #[must_use]
    pub fn to_array(self) -> [bool; LANES] {
        let a = self.0.to_array();
        core::array::from_fn(|i| a[i] != 0)
    }
    /// Lanes set where bit `i` of `bits` is set (lane 0 is the least significant bit).
    #[inline(always)]
    #[must_use]
    pub fn from_bitmask(bits: u32) -> Vmask {
        let lane_bit = I32::new(core::array::from_fn(|i| 1_i32 << i));
        Vmask(!(I32::splat(bits as i32) & lane_bit).simd_eq(I32::splat(0)))
    }
    /// The first `n` lanes set, the rest clear (`n >= LANES` sets all).
    #[inline(always)]
    #[must_use]
    pub fn first(n: usize) -> Vmask {
        Vmask(Vi32::iota().lt(n.min(LANES) as i32).0)
    }
    /// One bit per lane, lane 0 the least significant.
    #[inline(always)]
    #[must_use]
    pub fn bitmask(self) -> u32 {
        self.0.to_bitmask()
    }
    /// Any lane set.
    #[inline(always)]
    #[must_use]
    pub fn any(self) -> bool {
        self.0.any()
    }
    /// Every lane set.
    #[inline(always)]
    #[must_use]
    pub fn all(self) -> bool {
        self.0.all()
    }
    /// No lane set.
    #[inline(always)]
    #[must_use]
    pub fn none(self) -> bool {
        !self.0.any()
    }
    /// Number of lanes set.
    #[inline(always)]
    #[must_use]
    pub fn count(self) -> u32 {
        self.bitmask().count_ones()
    }
    /// `self & !other`.
    #[inline(always)]
    #[must_use]
    pub fn and_not(self, other: Vmask) -> Vmask {
        Vmask(self.0 & !other.0)
    }
    /// Per lane, `if_true` where set and `if_false` elsewhere, for any lane type.
    #[inline(always)]
    #[must_use]
    pub fn select<L: Lane>(self, if_true: L, if_false: L) -> L {
        L::select(self, if_true, if_false)
    }
    /// The mask as i32 lanes: -1 where set, 0 elsewhere.
    #[inline(always)]
    #[must_use]
    pub fn to_i32(self) -> Vi32 {
        Vi32(self.0)
    }
    #[inline(always)]
    fn halves(self) -> (F64H, F64H) {
        let bits = self.bitmask();
        let lane_bit = I64H::new(core::array::from_fn(|i| 1_i64 << i));
        let lo = !(I64H::splat(i64::from(bits & ((1 << HALF) - 1))) & lane_bit).simd_eq(I64H::splat(0));
        let hi = !(I64H::splat(i64::from(bits >> HALF)) & lane_bit).simd_eq(I64H::splat(0));
        (bytemuck::cast(lo), bytemuck::cast(hi))
    }
    #[inline(always)]
    fn from_halves(lo: F64H, hi: F64H) -> Vmask {
        Vmask::from_bitmask(lo.to_bitmask() | (hi.to_bitmask() << HALF))
    }
}

impl Lane for Vmask {
    type Elem = bool;
    #[inline(always)]
    fn splat(e: bool) -> Self {
        Vmask::splat(e)
    }
    #[inline(always)]
    fn from_array(a: [bool; LANES]) -> Self {
        Vmask::from_array(a)
    }
    #[inline(always)]
    fn to_array(self) -> [bool; LANES] {
        Vmask::to_array(self)
    }
    #[inline(always)]
    fn select(mask: Vmask, if_true: Self, if_false: Self) -> Self {
        Vmask(mask.0.select(if_true.0, if_false.0))
    }
}
// SAFETY: transparent over i32 lanes; stored elements are the i32 lane values.
unsafe impl bytemuck::Zeroable for Vmask {}
// SAFETY: transparent over a Pod vector. A stored value other than 0 / -1 can only arise from a
// flat slice written by the user, and `load_elem` maps every non-zero value to `true`.
unsafe impl bytemuck::Pod for Vmask {}
// SAFETY: transparent over i32 lanes.
unsafe impl FlatLane for Vmask {
    type Stored = i32;
    #[inline(always)]
    fn store_elem(e: bool) -> i32 {
        -i32::from(e)
    }
    #[inline(always)]
    fn load_elem(s: i32) -> bool {
        s != 0
    }
    #[inline(always)]
    fn load_unaligned(s: &[i32]) -> Self {
        let a: &[i32; LANES] = s[..LANES].try_into().expect("LANES elements");
        let v = native::loadu_i32(a);
        // Normalise: any non-zero stored value is true.
        Vmask(!v.simd_eq(I32::splat(0)))
    }
    #[inline(always)]
    unsafe fn load_masked_unchecked(p: *const i32, bits: u32, fill: Self) -> Self {
        // SAFETY: forwarded contract.
        let v = unsafe { native::mask_loadu_i32(p, bits, fill.0) };
        Vmask(!v.simd_eq(I32::splat(0)))
    }
}

impl fmt::Debug for Vmask {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.to_array()).finish()
    }
}

impl BitAnd for Vmask {
    type Output = Vmask;
    #[inline(always)]
    fn bitand(self, rhs: Vmask) -> Vmask {
        Vmask(self.0 & rhs.0)
    }
}
impl BitOr for Vmask {
    type Output = Vmask;
    #[inline(always)]
    fn bitor(self, rhs: Vmask) -> Vmask {
        Vmask(self.0 | rhs.0)
    }
}
impl BitXor for Vmask {
    type Output = Vmask;
    #[inline(always)]
    fn bitxor(self, rhs: Vmask) -> Vmask {
        Vmask(self.0 ^ rhs.0)
    }
}
impl Not for Vmask {
    type Output = Vmask;
    #[inline(always)]
    fn not(self) -> Vmask {
        Vmask(!self.0)
    }
}
impl BitAndAssign for Vmask {
    #[inline(always)]
    fn bitand_assign(&mut self, rhs: Vmask) {
        *self = *self & rhs;
    }
}
impl BitOrAssign for Vmask {
    #[inline(always)]
    fn bitor_assign(&mut self, rhs: Vmask) {
        *self = *self | rhs;
    }
}
impl BitXorAssign for Vmask {
    #[inline(always)]
    fn bitxor_assign(&mut self, rhs: Vmask) {
        *self = *self ^ rhs;
    }
}

/// `LANES` f64 values, held as two half-width registers (lanes `0..LANES/2` and the rest).
#[derive(Clone, Copy, Default, PartialEq)]
#[repr(C)]
pub struct Vf64 {
    lo: F64H,
    hi: F64H,
}

// SAFETY: two Pod vectors of equal size and alignment, no padding.
unsafe impl bytemuck::Zeroable for Vf64 {}
// SAFETY: as above.
unsafe impl bytemuck::Pod for Vf64 {}
// SAFETY: `lo` then `hi` is `[f64; LANES]` in memory.
unsafe impl FlatLane for Vf64 {
    type Stored = f64;
    #[inline(always)]
    fn store_elem(e: f64) -> f64 {
        e
    }
    #[inline(always)]
    fn load_elem(s: f64) -> f64 {
        s
    }
    #[inline(always)]
    fn load_unaligned(s: &[f64]) -> Self {
        Vf64 { lo: native::loadu_f64h(&s[..HALF]), hi: native::loadu_f64h(&s[HALF..LANES]) }
    }
    #[inline(always)]
    unsafe fn load_masked_unchecked(p: *const f64, bits: u32, fill: Self) -> Self {
        let half = (1_u32 << HALF) - 1;
        // SAFETY: forwarded contract; the high half starts HALF elements on.
        unsafe {
            Vf64 {
                lo: native::mask_loadu_f64h(p, bits & half, fill.lo),
                hi: native::mask_loadu_f64h(p.wrapping_add(HALF), bits >> HALF, fill.hi),
            }
        }
    }
}

macro_rules! f64_binop {
    ($($tr:ident $m:ident $tra:ident $ma:ident),*) => {$(
        impl $tr for Vf64 {
            type Output = Vf64;
            #[inline(always)]
            fn $m(self, rhs: Vf64) -> Vf64 { Vf64 { lo: self.lo.$m(rhs.lo), hi: self.hi.$m(rhs.hi) } }
        }
        impl $tr<f64> for Vf64 {
            type Output = Vf64;
            #[inline(always)]
            fn $m(self, rhs: f64) -> Vf64 { self.$m(Vf64::splat(rhs)) }
        }
        impl $tr<Vf64> for f64 {
            type Output = Vf64;
            #[inline(always)]
            fn $m(self, rhs: Vf64) -> Vf64 { Vf64::splat(self).$m(rhs) }
        }
        impl $tra for Vf64 {
            #[inline(always)]
            fn $ma(&mut self, rhs: Vf64) { *self = (*self).$m(rhs); }
        }
        impl $tra<f64> for Vf64 {
            #[inline(always)]
            fn $ma(&mut self, rhs: f64) { *self = (*self).$m(rhs); }
        }
    )*};
}
f64_binop!(Add add AddAssign add_assign, Sub sub SubAssign sub_assign,
    Mul mul MulAssign mul_assign, Div div DivAssign div_assign);

impl Neg for Vf64 {
    type Output = Vf64;
    #[inline(always)]
    fn neg(self) -> Vf64 {
        Vf64 { lo: -self.lo, hi: -self.hi }
    }
}

macro_rules! f64_unary {
    ($($(#[$doc:meta])* $name:ident => $op:ident),*) => {$(
        $(#[$doc])*
        #[inline(always)]
        #[must_use]
        pub fn $name(self) -> Vf64 { Vf64 { lo: self.lo.$op(), hi: self.hi.$op() } }
    )*};
}
macro_rules! f64_cmp {
    ($($(#[$doc:meta])* $name:ident => $op:ident),*) => {$(
        $(#[$doc])*
        #[inline(always)]
        #[must_use]
        pub fn $name(self, rhs: impl Into<Vf64>) -> Vmask {
            let rhs = rhs.into();
            Vmask::from_halves(self.lo.$op(rhs.lo), self.hi.$op(rhs.hi))
        }
    )*};
}

impl Vf64 {
    /// All lanes equal to `e`.
    #[inline(always)]
    #[must_use]
    pub fn splat(e: f64) -> Vf64 {
        Vf64 { lo: F64H::splat(e), hi: F64H::splat(e) }
    }
    /// Lanes from an array, lane 0 first.
    #[inline(always)]
    #[must_use]
    pub fn from_array(a: [f64; LANES]) -> Vf64 {
        Vf64 {
            lo: F64H::new(core::array::from_fn(|i| a[i])),
            hi: F64H::new(core::array::from_fn(|i| a[i + HALF])),
        }
    }
    /// The lanes as an array, lane 0 first.
    #[inline(always)]
    #[must_use]
    pub fn to_array(self) -> [f64; LANES] {
        let (lo, hi) = (self.lo.to_array(), self.hi.to_array());
        core::array::from_fn(|i| if i < HALF { lo[i] } else { hi[i - HALF] })
    }
    f64_unary!(
        /// Correctly rounded square root.
        sqrt => sqrt,
        /// Absolute value.
        abs => abs,
        /// Largest integer not above each lane.
        floor => floor,
        /// Smallest integer not below each lane.
        ceil => ceil,
        /// Integer part, rounding toward zero.
        trunc => trunc,
        /// Nearest integer, ties to even.
        round_ties_even => round_ties_even
    );
    f64_cmp!(
        /// Lane-wise `self == rhs`.
        eq => simd_eq,
        /// Lane-wise `self != rhs` (true where either is NaN).
        ne => simd_ne,
        /// Lane-wise `self < rhs`.
        lt => simd_lt,
        /// Lane-wise `self <= rhs`.
        le => simd_le,
        /// Lane-wise `self > rhs`.
        gt => simd_gt,
        /// Lane-wise `self >= rhs`.
        ge => simd_ge
    );
    /// Per lane, `if_true` where `mask` is set and `if_false` elsewhere.
    #[inline(always)]
    #[must_use]
    pub fn select(mask: Vmask, if_true: Vf64, if_false: Vf64) -> Vf64 {
        <Self as Lane>::select(mask, if_true, if_false)
    }
    /// Lane-wise maximum (a NaN lane yields the other operand).
    #[inline(always)]
    #[must_use]
    pub fn max(self, rhs: Vf64) -> Vf64 {
        Vf64 { lo: self.lo.max(rhs.lo), hi: self.hi.max(rhs.hi) }
    }
    /// Lane-wise minimum (a NaN lane yields the other operand).
    #[inline(always)]
    #[must_use]
    pub fn min(self, rhs: Vf64) -> Vf64 {
        Vf64 { lo: self.lo.min(rhs.lo), hi: self.hi.min(rhs.hi) }
    }
    /// `self * a + b`, with a single rounding when the build has FMA.
    #[inline(always)]
    #[must_use]
    pub fn mul_add(self, a: Vf64, b: Vf64) -> Vf64 {
        Vf64 { lo: self.lo.mul_add(a.lo, b.lo), hi: self.hi.mul_add(a.hi, b.hi) }
    }
    /// `1 / self`, correctly rounded.
    #[inline(always)]
    #[must_use]
    pub fn recip(self) -> Vf64 {
        Vf64::splat(1.0) / self
    }
    /// Lanes holding NaN.
    #[inline(always)]
    #[must_use]
    pub fn is_nan(self) -> Vmask {
        self.ne(self)
    }
    /// Lanes that are neither infinite nor NaN.
    #[inline(always)]
    #[must_use]
    pub fn is_finite(self) -> Vmask {
        Vmask::from_halves(self.lo.is_finite(), self.hi.is_finite())
    }
    /// The raw bits of each lane, as i64 lanes in an array.
    #[inline(always)]
    #[must_use]
    pub fn to_bits_array(self) -> [i64; LANES] {
        let a = self.to_array();
        core::array::from_fn(|i| a[i].to_bits() as i64)
    }
    /// Rounds to f32 lanes (to nearest, as `as` does).
    #[inline(always)]
    #[must_use]
    pub fn to_f32(self) -> Vf32 {
        let a = self.to_array();
        Vf32::from_fn(|i| a[i] as f32)
    }
    /// Converts to i32 as Rust's `as` does: toward zero, saturating, NaN to 0.
    #[inline(always)]
    #[must_use]
    pub fn to_i32(self) -> Vi32 {
        let a = self.to_array();
        Vi32::from_fn(|i| a[i] as i32)
    }
}

/// f64 lanes as i64 keys whose integer order is IEEE 754's total order (`-0 < +0`, NaN at the
/// ends): what float max / min reductions compare.
#[derive(Clone, Copy, Debug)]
pub struct Vkey64 {
    lo: I64H,
    hi: I64H,
}

impl Vkey64 {
    #[inline(always)]
    fn key(h: F64H) -> I64H {
        let b: I64H = bytemuck::cast(h);
        b ^ ((b >> 63_u32) & I64H::splat(i64::MAX))
    }
    /// The keys of `v`.
    #[inline(always)]
    pub(crate) fn of(v: Vf64) -> Vkey64 {
        Vkey64 { lo: Self::key(v.lo), hi: Self::key(v.hi) }
    }
    /// All lanes `k`.
    #[inline(always)]
    pub(crate) fn splat(k: i64) -> Vkey64 {
        Vkey64 { lo: I64H::splat(k), hi: I64H::splat(k) }
    }
    /// Lane-wise maximum.
    #[inline(always)]
    pub(crate) fn max(self, o: Vkey64) -> Vkey64 {
        Vkey64 { lo: self.lo.max(o.lo), hi: self.hi.max(o.hi) }
    }
    /// Lane-wise minimum.
    #[inline(always)]
    pub(crate) fn min(self, o: Vkey64) -> Vkey64 {
        Vkey64 { lo: self.lo.min(o.lo), hi: self.hi.min(o.hi) }
    }
    /// `a` where `m` is set, `b` elsewhere.
    #[inline(always)]
    pub(crate) fn select(m: Vmask, a: Vkey64, b: Vkey64) -> Vkey64 {
        let (ml, mh) = m.halves();
        let (ml, mh): (I64H, I64H) = (bytemuck::cast(ml), bytemuck::cast(mh));
        Vkey64 { lo: ml.select(a.lo, b.lo), hi: mh.select(a.hi, b.hi) }
    }
    /// The keys, lane 0 first.
    #[inline(always)]
    pub(crate) fn to_array(self) -> [i64; LANES] {
        let (lo, hi) = (self.lo.to_array(), self.hi.to_array());
        core::array::from_fn(|i| if i < HALF { lo[i] } else { hi[i - HALF] })
    }
}

impl Vf64 {
    /// One step of Neumaier's compensated summation on every lane: `s += x`, with the rounding
    /// error added to `c`. Works on the half registers directly (no mask conversions).
    #[inline(always)]
    pub(crate) fn neumaier_step(s: &mut Vf64, c: &mut Vf64, x: Vf64) {
        #[inline(always)]
        fn half(s: &mut F64H, c: &mut F64H, x: F64H) {
            let t = *s + x;
            let big = s.abs().simd_ge(x.abs());
            *c += big.select((*s - t) + x, (x - t) + *s);
            *s = t;
        }
        half(&mut s.lo, &mut c.lo, x.lo);
        half(&mut s.hi, &mut c.hi, x.hi);
    }
}

impl Lane for Vf64 {
    type Elem = f64;
    #[inline(always)]
    fn splat(e: f64) -> Self {
        Vf64::splat(e)
    }
    #[inline(always)]
    fn from_array(a: [f64; LANES]) -> Self {
        Vf64::from_array(a)
    }
    #[inline(always)]
    fn to_array(self) -> [f64; LANES] {
        Vf64::to_array(self)
    }
    #[inline(always)]
    fn select(mask: Vmask, if_true: Self, if_false: Self) -> Self {
        let (ml, mh) = mask.halves();
        Vf64 { lo: ml.select(if_true.lo, if_false.lo), hi: mh.select(if_true.hi, if_false.hi) }
    }
}

impl From<f64> for Vf64 {
    #[inline(always)]
    fn from(e: f64) -> Self {
        Vf64::splat(e)
    }
}

impl fmt::Debug for Vf64 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.to_array()).finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_match_isa() {
        let info = isa();
        assert_eq!(info.lanes, LANES);
        assert!(matches!(LANES, 4 | 8 | 16));
        assert!(info.cpu_lanes >= 4);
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
