//! The implementations the 32-bit lane types share, written once as macros.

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
    ($ty:ident, $inner:ty, $elem:ty, $loadu:ident, $mloadu:ident, $gather:ident, $scatter:ident) => {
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
                $ty(<$inner>::from(a))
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
            #[inline(always)]
            fn get_lane(&self, i: usize) -> $elem {
                bytemuck::cast_ref::<Self, [$elem; LANES]>(self)[i]
            }
            #[inline(always)]
            fn set_lane(&mut self, i: usize, e: $elem) {
                bytemuck::cast_mut::<Self, [$elem; LANES]>(self)[i] = e;
            }
            #[inline(always)]
            fn load_ref(r: &Self) -> Self {
                $ty(native::$loadu(bytemuck::cast_ref(r)))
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
            #[inline(always)]
            unsafe fn gather_unchecked(p: *const $elem, idx: Vi32, bits: u32, fill: Self) -> Self {
                // SAFETY: forwarded contract.
                $ty(unsafe { native::$gather(p, idx.0, bits, fill.0) })
            }
            #[inline(always)]
            unsafe fn scatter_unchecked(self, p: *mut $elem, idx: Vi32, bits: u32) {
                // SAFETY: forwarded contract.
                unsafe { native::$scatter(p, idx.0, bits, self.0) }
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

/// A backend's fused multiply-add and roundings as `wide`'s own instructions: the whole story on
/// builds with FMA and SSE4.1 (or NEON); the baseline wraps them for builds without
/// (`baseline.rs`). Expects `F32`, `F64H` and `Round` in scope.
macro_rules! wide_fma_and_rounding {
    ($vis:vis) => {
        /// `a * b + c` with one rounding where the build has FMA (`wide`'s `mul_add`).
        #[inline(always)]
        $vis fn mul_add_f32(a: F32, b: F32, c: F32) -> F32 {
            a.mul_add(b, c)
        }
        /// As [`mul_add_f32`], for f64 half registers.
        #[inline(always)]
        $vis fn mul_add_f64h(a: F64H, b: F64H, c: F64H) -> F64H {
            a.mul_add(b, c)
        }
        /// Lane-wise `floor`, `ceil`, `trunc` and round-ties-to-even, as `wide` computes them.
        #[inline(always)]
        $vis fn round_f32(v: F32, mode: Round) -> F32 {
            match mode {
                Round::Floor => v.floor(),
                Round::Ceil => v.ceil(),
                Round::Trunc => v.trunc(),
                Round::TiesEven => v.round_ties_even(),
            }
        }
    };
}

/// A backend's scatter written lane by lane, for backends without the instruction.
#[allow(unused_macros)]
macro_rules! scatter_lanes {
    ($name:ident, $t:ty, $v:ty) => {
        /// Lane by lane: `v`'s lane l to `p + idx[l]` where bit l of `bits` is set (for backends
        /// without a scatter instruction: AVX2, the baseline). Expects `I32` and `LANES` in scope.
        ///
        /// # Safety
        /// `p + idx[l]` must be writable for every selected lane.
        #[inline(always)]
        pub unsafe fn $name(p: *mut $t, idx: I32, bits: u32, v: $v) {
            let (a, i) = (v.to_array(), idx.to_array());
            for l in 0..LANES {
                if bits & (1 << l) != 0 {
                    // SAFETY: a selected lane; the caller guarantees it is writable.
                    unsafe { *p.add(i[l] as usize) = a[l] };
                }
            }
        }
    };
}
