//! [`Vf32`]: `LANES` f32 values.

use super::*;

/// `LANES` f32 values, one per virtual processor of a chunk.
#[derive(Clone, Copy, Default, PartialEq)]
#[repr(transparent)]
pub struct Vf32(pub(super) F32);

lane_common!(Vf32, F32, f32, loadu_f32, mask_loadu_f32, gather_f32, scatter_f32);
compare_ops!(Vf32, f32);
forward_binop!(Vf32, f32, Add add AddAssign add_assign, Sub sub SubAssign sub_assign,
    Mul mul MulAssign mul_assign, Div div DivAssign div_assign);

impl Neg for Vf32 {
    type Output = Vf32;
    #[inline(always)]
    fn neg(self) -> Vf32 {
        Vf32(-self.0)
    }
}

impl Vf32 {
    /// `self * a + b` with a single rounding, as `f32::mul_add`: one instruction with FMA,
    /// lane by lane in software without it.
    #[inline(always)]
    #[must_use]
    pub fn mul_add(self, a: Vf32, b: Vf32) -> Vf32 {
        Vf32(native::mul_add_f32(self.0, a.0, b.0))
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
        Vf32(native::round_f32(self.0, Round::Floor))
    }
    /// Smallest integer not below each lane.
    #[inline(always)]
    #[must_use]
    pub fn ceil(self) -> Vf32 {
        Vf32(native::round_f32(self.0, Round::Ceil))
    }
    /// Integer part, rounding toward zero.
    #[inline(always)]
    #[must_use]
    pub fn trunc(self) -> Vf32 {
        Vf32(native::round_f32(self.0, Round::Trunc))
    }
    /// Nearest integer, ties to even.
    #[inline(always)]
    #[must_use]
    pub fn round_ties_even(self) -> Vf32 {
        Vf32(native::round_f32(self.0, Round::TiesEven))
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
    /// Converts to i32 toward zero, for lanes known to be finite and inside i32's range (what
    /// other lanes give depends on the ISA).
    #[inline(always)]
    #[must_use]
    pub(crate) fn to_i32_in_range(self) -> Vi32 {
        Vi32(self.0.fast_trunc_int())
    }
    /// Widens to f64 lanes (exact).
    #[inline(always)]
    #[must_use]
    pub fn to_f64(self) -> Vf64 {
        let (lo, hi) = native::widen_f32(self.0);
        Vf64 { lo, hi }
    }
}
