//! [`Vf64`]: `LANES` f64 values in two half-width registers, and [`Vkey64`], their total-order
//! keys.

use super::*;

/// `LANES` f64 values, held as two half-width registers (lanes `0..LANES/2` and the rest).
#[derive(Clone, Copy, Default, PartialEq)]
#[repr(C)]
pub struct Vf64 {
    pub(super) lo: F64H,
    pub(super) hi: F64H,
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
            lo: F64H::from(core::array::from_fn(|i| a[i])),
            hi: F64H::from(core::array::from_fn(|i| a[i + HALF])),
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
    /// `self * a + b` with a single rounding, as `f64::mul_add`: one instruction with FMA,
    /// lane by lane in software without it.
    #[inline(always)]
    #[must_use]
    pub fn mul_add(self, a: Vf64, b: Vf64) -> Vf64 {
        Vf64 { lo: native::mul_add_f64h(self.lo, a.lo, b.lo), hi: native::mul_add_f64h(self.hi, a.hi, b.hi) }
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
    pub(super) lo: I64H,
    pub(super) hi: I64H,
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
    fn get_lane(&self, i: usize) -> f64 {
        bytemuck::cast_ref::<Self, [f64; LANES]>(self)[i]
    }
    #[inline(always)]
    fn set_lane(&mut self, i: usize, e: f64) {
        bytemuck::cast_mut::<Self, [f64; LANES]>(self)[i] = e;
    }
    #[inline(always)]
    fn load_ref(r: &Self) -> Self {
        let a: &[f64; LANES] = bytemuck::cast_ref(r);
        Vf64 { lo: native::loadu_f64h(&a[..HALF]), hi: native::loadu_f64h(&a[HALF..]) }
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
