//! [`Vi32`] and [`Vu32`]: `LANES` 32-bit integers (arithmetic wraps on overflow).

use super::*;

/// `LANES` i32 values (arithmetic wraps on overflow).
#[derive(Clone, Copy, Default, PartialEq)]
#[repr(transparent)]
pub struct Vi32(pub(super) I32);

/// `LANES` u32 values (arithmetic wraps on overflow).
#[derive(Clone, Copy, Default, PartialEq)]
#[repr(transparent)]
pub struct Vu32(pub(super) U32);

lane_common!(Vi32, I32, i32, loadu_i32, mask_loadu_i32, gather_i32, scatter_i32);
lane_common!(Vu32, U32, u32, loadu_u32, mask_loadu_u32, gather_u32, scatter_u32);
compare_ops!(Vi32, i32);
compare_ops!(Vu32, u32);
forward_binop!(Vi32, i32, Add add AddAssign add_assign, Sub sub SubAssign sub_assign,
    Mul mul MulAssign mul_assign, BitAnd bitand BitAndAssign bitand_assign,
    BitOr bitor BitOrAssign bitor_assign, BitXor bitxor BitXorAssign bitxor_assign);
forward_binop!(Vu32, u32, Add add AddAssign add_assign, Sub sub SubAssign sub_assign,
    Mul mul MulAssign mul_assign, BitAnd bitand BitAndAssign bitand_assign,
    BitOr bitor BitOrAssign bitor_assign, BitXor bitxor BitXorAssign bitxor_assign);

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
int_shifts!(Vi32);
int_shifts!(Vu32);

impl Vi32 {
    /// Converts to f32 (rounding to nearest as `as` does).
    #[inline(always)]
    #[must_use]
    pub fn to_f32(self) -> Vf32 {
        Vf32(native::i32_to_f32(self.0))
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
            lo: F64H::from(core::array::from_fn(|i| f64::from(a[i]))),
            hi: F64H::from(core::array::from_fn(|i| f64::from(a[i + HALF]))),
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
