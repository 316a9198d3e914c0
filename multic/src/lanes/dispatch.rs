//! The dispatching backend: 16 lanes held as plain arrays, compiled once per instruction set.
//!
//! `wide` chooses its instructions when multic is compiled, so a build for baseline x86-64 (what
//! a crate depending on multic gets without flags) would run SSE2's 4 lanes on any CPU. Here a
//! chunk is always 16 lanes, and every operation is written out lane by lane with no intrinsic
//! in it (but SSE's `movmsk`, which every x86-64 CPU has): the compiler turns the lanes into the
//! vectors of the function they are inlined into. The runtime runs each block of a kernel
//! through one of three copies of its block loop ([`super::dispatch`], from `run_block` in
//! `exec/pass.rs`), compiled with AVX-512 (one 512-bit register per value),
//! AVX2 and FMA (two 256-bit registers) or no extra features (four SSE2 registers), and picks the
//! copy the CPU can run once, at the first kernel. The arithmetic is the same in every copy (IEEE
//! operations, `mul_add` a single rounding whether an instruction or the C library computes it),
//! so results are bit-identical across the three.
//!
//! The operations mirror what the `wide` backends compute on x86, so a build with this backend
//! gives the same bits as one with `wide`: `min` / `max` return the other operand where one is
//! NaN, masks select on each lane's sign bit, float to int conversion out of range gives
//! `i32::MIN` where `wide`'s does (`fast_trunc_int`) and saturates where `wide`'s does
//! (`trunc_int`).

use core::ops::{
    Add, AddAssign, BitAnd, BitAndAssign, BitOr, BitOrAssign, BitXor, BitXorAssign, Div, DivAssign, Mul,
    MulAssign, Neg, Not, Shl, Shr, Sub, SubAssign,
};

use super::Round;

/// f32 lanes per chunk: always 16, whichever copy runs.
pub const LANES: usize = 16;
/// What [`super::isa`] reports as the build's backend (the copy chosen at run time is reported
/// beside it).
pub const ISA: &str = "dispatch";

/// `N` lanes of `T`, aligned to a 512-bit register.
#[derive(Clone, Copy, PartialEq, Debug)]
#[repr(C, align(64))]
pub struct Arr<T, const N: usize>(pub [T; N]);

pub type F32 = Arr<f32, 16>;
pub type I32 = Arr<i32, 16>;
pub type U32 = Arr<u32, 16>;
pub type F64H = Arr<f64, 8>;
pub type I64H = Arr<i64, 8>;

impl<T: Copy + Default, const N: usize> Default for Arr<T, N> {
    #[inline(always)]
    fn default() -> Self {
        Arr([T::default(); N])
    }
}

impl<T: Copy + Default, const N: usize> Arr<T, N> {
    #[inline(always)]
    pub fn splat(v: T) -> Self {
        Arr([v; N])
    }
    #[inline(always)]
    pub fn to_array(self) -> [T; N] {
        self.0
    }
}

// Lane by lane, written out: straight-line code, which the compiler vectorises as readily as a
// loop and optimises far faster in kernels of thousands of operations (loops of 16 made the
// ray tracer's kernels take a quarter of an hour to compile).
macro_rules! each {
    ($n:literal: $($i:literal)*) => {
        impl<T: Copy> Arr<T, $n> {
            #[inline(always)]
            fn map<U>(self, f: impl Fn(T) -> U) -> Arr<U, $n> {
                let a = self.0;
                Arr([$(f(a[$i])),*])
            }
            #[inline(always)]
            fn zip<U>(self, o: Self, f: impl Fn(T, T) -> U) -> Arr<U, $n> {
                let (a, b) = (self.0, o.0);
                Arr([$(f(a[$i], b[$i])),*])
            }
            #[inline(always)]
            fn zip3<U>(self, o: Self, p: Self, f: impl Fn(T, T, T) -> U) -> Arr<U, $n> {
                let (a, b, c) = (self.0, o.0, p.0);
                Arr([$(f(a[$i], b[$i], c[$i])),*])
            }
            /// Lane `i` is `f(i, lane)`.
            #[inline(always)]
            fn indexed<U>(self, f: impl Fn(usize, T) -> U) -> Arr<U, $n> {
                let a = self.0;
                Arr([$(f($i, a[$i])),*])
            }
        }
    };
}
each!(16: 0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15);
each!(8: 0 1 2 3 4 5 6 7);

impl<T, const N: usize> From<[T; N]> for Arr<T, N> {
    #[inline(always)]
    fn from(a: [T; N]) -> Self {
        Arr(a)
    }
}

// SAFETY: each is an array of plain numbers exactly 64 bytes long, so the 64-byte alignment adds
// no padding.
unsafe impl bytemuck::Zeroable for F32 {}
// SAFETY: as above.
unsafe impl bytemuck::Pod for F32 {}
// SAFETY: as above.
unsafe impl bytemuck::Zeroable for I32 {}
// SAFETY: as above.
unsafe impl bytemuck::Pod for I32 {}
// SAFETY: as above.
unsafe impl bytemuck::Zeroable for U32 {}
// SAFETY: as above.
unsafe impl bytemuck::Pod for U32 {}
// SAFETY: as above.
unsafe impl bytemuck::Zeroable for F64H {}
// SAFETY: as above.
unsafe impl bytemuck::Pod for F64H {}
// SAFETY: as above.
unsafe impl bytemuck::Zeroable for I64H {}
// SAFETY: as above.
unsafe impl bytemuck::Pod for I64H {}

macro_rules! binops {
    ($t:ty, $n:literal, $($tr:ident $m:ident $tra:ident $ma:ident $f:expr),*) => {$(
        impl $tr for Arr<$t, $n> {
            type Output = Self;
            #[inline(always)]
            fn $m(self, o: Self) -> Self {
                self.zip(o, $f)
            }
        }
        impl $tra for Arr<$t, $n> {
            #[inline(always)]
            fn $ma(&mut self, o: Self) {
                *self = self.zip(o, $f);
            }
        }
    )*};
}

/// What every element type shares: comparisons to all-ones / all-zero lanes, sign-bit selects
/// and masks.
macro_rules! common {
    ($t:ty, $n:literal, $bits:ty, $from_bits:expr, $to_bits:expr) => {
        // One interface for every element type; not every type needs all of it. Comparisons are
        // IEEE's, exactly.
        #[allow(dead_code, clippy::float_cmp)]
        impl Arr<$t, $n> {
            #[inline(always)]
            fn truth(b: bool) -> $t {
                $from_bits(if b { !0 } else { 0 })
            }
            #[inline(always)]
            pub fn simd_eq(self, o: Self) -> Self {
                self.zip(o, |a, b| Self::truth(a == b))
            }
            #[inline(always)]
            pub fn simd_ne(self, o: Self) -> Self {
                self.zip(o, |a, b| Self::truth(a != b))
            }
            #[inline(always)]
            pub fn simd_lt(self, o: Self) -> Self {
                self.zip(o, |a, b| Self::truth(a < b))
            }
            #[inline(always)]
            pub fn simd_le(self, o: Self) -> Self {
                self.zip(o, |a, b| Self::truth(a <= b))
            }
            #[inline(always)]
            pub fn simd_gt(self, o: Self) -> Self {
                self.zip(o, |a, b| Self::truth(a > b))
            }
            #[inline(always)]
            pub fn simd_ge(self, o: Self) -> Self {
                self.zip(o, |a, b| Self::truth(a >= b))
            }
            /// Per lane `t` where this mask lane's sign bit is set, else `f` (as `blendv`).
            #[inline(always)]
            pub fn select(self, t: Self, f: Self) -> Self {
                self.zip3(t, f, |m, t, f| if ($to_bits(m) as $bits) < 0 { t } else { f })
            }
            /// Bit `i` is lane `i`'s sign bit.
            #[inline(always)]
            pub fn to_bitmask(self) -> u32 {
                sign_bits::<{ core::mem::size_of::<$bits>() == 8 }>(bytemuck::cast_ref(&self.0))
            }
            #[inline(always)]
            pub fn any(self) -> bool {
                self.to_bitmask() != 0
            }
            #[inline(always)]
            pub fn all(self) -> bool {
                self.to_bitmask() == (1_u32 << $n) - 1
            }
        }
    };
}

macro_rules! float {
    ($t:ty, $n:literal, $bits:ty, $ubits:ty) => {
        common!($t, $n, $bits, <$t>::from_bits, <$t>::to_bits);
        binops!($t, $n, Add add AddAssign add_assign |a, b| a + b, Sub sub SubAssign sub_assign |a, b| a - b,
            Mul mul MulAssign mul_assign |a, b| a * b, Div div DivAssign div_assign |a, b| a / b);
        impl Neg for Arr<$t, $n> {
            type Output = Self;
            #[inline(always)]
            fn neg(self) -> Self {
                self.map(|a| -a)
            }
        }
        impl Arr<$t, $n> {
            /// `rhs` unless it is NaN or `self` is greater (`wide`'s `max` on x86).
            #[inline(always)]
            pub fn max(self, o: Self) -> Self {
                self.zip(o, |a, b| if b.is_nan() || b < a { a } else { b })
            }
            /// `rhs` unless it is NaN or `self` is less (`wide`'s `min` on x86).
            #[inline(always)]
            pub fn min(self, o: Self) -> Self {
                self.zip(o, |a, b| if b.is_nan() || b > a { a } else { b })
            }
            #[inline(always)]
            pub fn abs(self) -> Self {
                self.map(|a| <$t>::from_bits(a.to_bits() & (<$ubits>::MAX >> 1)))
            }
            #[inline(always)]
            pub fn sqrt(self) -> Self {
                self.map(<$t>::sqrt)
            }
            #[inline(always)]
            pub fn floor(self) -> Self {
                self.map(<$t>::floor)
            }
            #[inline(always)]
            pub fn ceil(self) -> Self {
                self.map(<$t>::ceil)
            }
            #[inline(always)]
            pub fn trunc(self) -> Self {
                self.map(<$t>::trunc)
            }
            #[inline(always)]
            pub fn round_ties_even(self) -> Self {
                self.map(<$t>::round_ties_even)
            }
            /// One rounding: an instruction where the copy has FMA, the C library's `fma` otherwise.
            #[inline(always)]
            pub fn mul_add(self, a: Self, b: Self) -> Self {
                self.zip3(a, b, <$t>::mul_add)
            }
            /// All ones where the lane is neither infinite nor NaN.
            #[inline(always)]
            pub fn is_finite(self) -> Self {
                self.map(|a| Self::truth(a.is_finite()))
            }
        }
    };
}

macro_rules! int {
    ($t:ty, $n:literal, $signed:ty) => {
        common!($t, $n, $signed, |b: $t| b, |b: $t| b);
        binops!($t, $n, Add add AddAssign add_assign <$t>::wrapping_add, Sub sub SubAssign sub_assign <$t>::wrapping_sub,
            Mul mul MulAssign mul_assign <$t>::wrapping_mul, BitAnd bitand BitAndAssign bitand_assign |a, b| a & b,
            BitOr bitor BitOrAssign bitor_assign |a, b| a | b, BitXor bitxor BitXorAssign bitxor_assign |a, b| a ^ b);
        impl Not for Arr<$t, $n> {
            type Output = Self;
            #[inline(always)]
            fn not(self) -> Self {
                self.map(|a| !a)
            }
        }
        impl Shl<u32> for Arr<$t, $n> {
            type Output = Self;
            #[inline(always)]
            fn shl(self, s: u32) -> Self {
                self.map(|a| a << s)
            }
        }
        impl Shr<u32> for Arr<$t, $n> {
            type Output = Self;
            #[inline(always)]
            fn shr(self, s: u32) -> Self {
                self.map(|a| a >> s)
            }
        }
        impl Arr<$t, $n> {
            #[inline(always)]
            pub fn max(self, o: Self) -> Self {
                self.zip(o, |a, b| if a > b { a } else { b })
            }
            #[inline(always)]
            pub fn min(self, o: Self) -> Self {
                self.zip(o, |a, b| if a < b { a } else { b })
            }
        }
    };
}

float!(f32, 16, i32, u32);
float!(f64, 8, i64, u64);
int!(i32, 16, i32);
int!(u32, 16, i32);
int!(i64, 8, i64);

impl I32 {
    /// Wrapping absolute value.
    #[inline(always)]
    pub fn abs(self) -> Self {
        self.map(i32::wrapping_abs)
    }
}

impl F32 {
    /// Toward zero, saturating, NaN to 0 (Rust's `as`, and `wide`'s `trunc_int`).
    #[inline(always)]
    pub fn trunc_int(self) -> I32 {
        self.map(|a| a as i32)
    }
    /// Toward zero; `i32::MIN` outside i32's range and for NaN (the instruction's answer).
    #[inline(always)]
    pub fn fast_trunc_int(self) -> I32 {
        self.map(|a| {
            if (-2_147_483_648.0..2_147_483_648.0).contains(&a) {
                // SAFETY: in range and not NaN, checked just above.
                unsafe { a.to_int_unchecked::<i32>() }
            } else {
                i32::MIN
            }
        })
    }
}

/// The sign bits of 64 bytes of lanes (16 of 32 bits or 8 of 64), lane 0 in bit 0.
///
/// Written lane by lane, this is a shift of every lane to its bit and a horizontal or, which the
/// compiler does not recognise as one `movmsk`; SSE's (which every x86-64 CPU has, so it is
/// legal in every copy) gives it a quarter at a time, and the compiler merges some of the
/// quarters into one wide instruction in the wider copies (the SIMD phase's bench binary: 133
/// 256-bit `vmovmskps` beside 292 of 128 bits).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn sign_bits<const WIDE: bool>(bytes: &[u8; 64]) -> u32 {
    use core::arch::x86_64::{__m128, __m128d, _mm_movemask_pd, _mm_movemask_ps};
    let mut m = 0_u32;
    for q in 0..4 {
        let quarter: &[u8; 16] = bytes[q * 16..q * 16 + 16].try_into().expect("16 bytes");
        if WIDE {
            // SAFETY: SSE2 is part of x86-64; the bytes are any 16-byte value.
            let v: __m128d = unsafe { core::mem::transmute_copy(quarter) };
            // SAFETY: as above.
            m |= (unsafe { _mm_movemask_pd(v) } as u32) << (2 * q);
        } else {
            // SAFETY: as above.
            let v: __m128 = unsafe { core::mem::transmute_copy(quarter) };
            // SAFETY: as above.
            m |= (unsafe { _mm_movemask_ps(v) } as u32) << (4 * q);
        }
    }
    m
}

/// i32 lanes to f32, rounding to nearest.
#[inline(always)]
pub fn i32_to_f32(v: I32) -> F32 {
    v.map(|a| a as f32)
}

#[inline(always)]
pub fn loadu_f32(s: &[f32; LANES]) -> F32 {
    Arr(*s)
}
#[inline(always)]
pub fn loadu_i32(s: &[i32; LANES]) -> I32 {
    Arr(*s)
}
#[inline(always)]
pub fn loadu_u32(s: &[u32; LANES]) -> U32 {
    Arr(*s)
}
#[inline(always)]
pub fn loadu_f64h(s: &[f64]) -> F64H {
    let a: &[f64; LANES / 2] = s[..LANES / 2].try_into().expect("half a chunk");
    Arr(*a)
}

macro_rules! mask_load_lanes {
    ($name:ident, $t:ty, $n:literal) => {
        /// Lane `l` from `p + l` where bit `l` of `bits` is set, else from `fill`.
        ///
        /// # Safety
        /// `p + l` must be readable for every selected lane.
        #[inline(always)]
        pub unsafe fn $name(p: *const $t, bits: u32, fill: Arr<$t, $n>) -> Arr<$t, $n> {
            // SAFETY: a selected lane; the caller guarantees it is readable.
            fill.indexed(|l, f| if bits & (1 << l) != 0 { unsafe { *p.wrapping_add(l) } } else { f })
        }
    };
}
mask_load_lanes!(mask_loadu_f32, f32, 16);
mask_load_lanes!(mask_loadu_i32, i32, 16);
mask_load_lanes!(mask_loadu_u32, u32, 16);
mask_load_lanes!(mask_loadu_f64h, f64, 8);

macro_rules! gather_lanes {
    ($name:ident, $t:ty) => {
        /// Lane `l` from `p + idx[l]` where bit `l` of `bits` is set, else from `fill`.
        ///
        /// # Safety
        /// `p + idx[l]` must be readable for every selected lane.
        #[inline(always)]
        pub unsafe fn $name(p: *const $t, idx: I32, bits: u32, fill: Arr<$t, LANES>) -> Arr<$t, LANES> {
            let idx = idx.0;
            // SAFETY: a selected lane; the caller guarantees it is readable.
            fill.indexed(|l, f| if bits & (1 << l) != 0 { unsafe { *p.add(idx[l] as usize) } } else { f })
        }
    };
}
gather_lanes!(gather_f32, f32);
gather_lanes!(gather_i32, i32);
gather_lanes!(gather_u32, u32);
scatter_lanes!(scatter_f32, f32, F32);
scatter_lanes!(scatter_i32, i32, I32);
scatter_lanes!(scatter_u32, u32, U32);

/// Widens f32 lanes to two halves of f64 lanes, exactly.
#[inline(always)]
pub fn widen_f32(v: F32) -> (F64H, F64H) {
    let a = v.map(f64::from).0;
    let (lo, hi) = (a.first_chunk::<8>(), a.last_chunk::<8>());
    (Arr(*lo.expect("16 lanes")), Arr(*hi.expect("16 lanes")))
}

// The arrays have `wide`'s names for these, so the shared forms serve.
wide_fma_and_rounding!(pub);

/// This backend compiles kernels once per instruction set ([`super::dispatch`]).
pub const DISPATCH: bool = true;
