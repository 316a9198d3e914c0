//! [`Vmask`]: an activity mask, one bool per lane.

use super::*;

/// An activity mask: one bool per lane, stored as i32 lanes of 0 (false) or -1 (true).
#[derive(Clone, Copy, Default, PartialEq)]
#[repr(transparent)]
pub struct Vmask(pub(super) I32);

impl Vmask {
    #[inline(always)]
    pub(super) fn from_lanes(v: I32) -> Vmask {
        Vmask(v)
    }
    #[inline(always)]
    pub(super) fn ne_zero_bits(self) -> Vmask {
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
        Vmask(I32::from(core::array::from_fn(|i| -i32::from(a[i]))))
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
        let lane_bit = I32::from(core::array::from_fn(|i| 1_i32 << i));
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
    pub(super) fn halves(self) -> (F64H, F64H) {
        let bits = self.bitmask();
        let lane_bit = I64H::from(core::array::from_fn(|i| 1_i64 << i));
        let lo = !(I64H::splat(i64::from(bits & ((1 << HALF) - 1))) & lane_bit).simd_eq(I64H::splat(0));
        let hi = !(I64H::splat(i64::from(bits >> HALF)) & lane_bit).simd_eq(I64H::splat(0));
        (bytemuck::cast(lo), bytemuck::cast(hi))
    }
    #[inline(always)]
    pub(super) fn from_halves(lo: F64H, hi: F64H) -> Vmask {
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
    fn get_lane(&self, i: usize) -> bool {
        bytemuck::cast_ref::<Self, [i32; LANES]>(self)[i] != 0
    }
    #[inline(always)]
    fn set_lane(&mut self, i: usize, e: bool) {
        bytemuck::cast_mut::<Self, [i32; LANES]>(self)[i] = -i32::from(e);
    }
    #[inline(always)]
    fn load_ref(r: &Self) -> Self {
        Vmask(native::loadu_i32(bytemuck::cast_ref(r)))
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
