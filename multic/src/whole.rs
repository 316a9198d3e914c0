//! Whole-array operations on multi values, each one fused pass over the space: maps, selects,
//! masked assignment, arithmetic and comparison operators, and the reductions to uni values.

use core::ops::{Add, BitAnd, BitOr, BitXor, Div, Mul, Neg, Not, Sub};

use crate::exec::{Ctx, Outputs, Reduction};
use crate::lanes::{Lane, Vmask};
use crate::multi::{Elem, Multi};
use crate::reduce::{ArgMax, ArgMin, Max, Min, Product, Sum};
use crate::space::Space;

impl<T: Elem> Multi<T> {
    /// `f` applied to every chunk: one fused pass.
    #[must_use]
    pub fn map<O: Outputs>(&self, f: impl Fn(T::Lanes) -> O + Sync) -> O::Multi {
        self.space().map(
            #[inline(always)]
            |c| f(c.load(self)),
        )
    }

    /// `f` applied to the chunks of `self` and `other` together: one fused pass.
    ///
    /// # Panics
    /// If the two belong to spaces of different shapes.
    #[must_use]
    pub fn zip_map<U: Elem, O: Outputs>(
        &self,
        other: &Multi<U>,
        f: impl Fn(T::Lanes, U::Lanes) -> O + Sync,
    ) -> O::Multi {
        assert!(self.space() == other.space(), "zip_map: spaces of different shapes");
        self.space().map(
            #[inline(always)]
            |c| f(c.load(self), c.load(other)),
        )
    }

    /// Per VP, `if_true` where `mask` holds, else `if_false`.
    ///
    /// # Panics
    /// If the three belong to spaces of different shapes.
    #[must_use]
    pub fn select(mask: &Multi<bool>, if_true: &Multi<T>, if_false: &Multi<T>) -> Multi<T>
    where
        T::Lanes: Outputs<Multi = Multi<T>>,
    {
        assert!(
            mask.space() == if_true.space() && mask.space() == if_false.space(),
            "select: spaces of different shapes"
        );
        mask.space().map(
            #[inline(always)]
            |c| T::Lanes::select(c.load(mask), c.load(if_true), c.load(if_false)),
        )
    }

    /// `self = value` on the VPs where `mask` holds; the others keep their values (masked
    /// assignment, MultiC's `where`).
    ///
    /// # Panics
    /// If the three belong to spaces of different shapes.
    pub fn assign_where(&mut self, mask: &Multi<bool>, value: &Multi<T>) {
        assert!(
            mask.space() == self.space() && value.space() == self.space(),
            "assign_where: spaces of different shapes"
        );
        let space = self.space().clone();
        space.update(self, |c, dst| *dst = T::Lanes::select(c.load(mask), c.load(value), *dst));
    }

    /// Reduces the values of all VPs with `red` (see [`crate::reduce`]).
    pub fn reduce<R: Reduction<Input = (T::Lanes, Vmask)>>(&self, red: &R) -> R::Output {
        self.space().reduce(red, |c| (c.load(self), c.active()))
    }

    /// Reduces the values of the VPs where `active` holds; the others, whatever they hold (NaN
    /// included), do not take part.
    ///
    /// # Panics
    /// If the two belong to spaces of different shapes.
    pub fn reduce_where<R: Reduction<Input = (T::Lanes, Vmask)>>(
        &self,
        red: &R,
        active: &Multi<bool>,
    ) -> R::Output {
        assert!(active.space() == self.space(), "reduce_where: spaces of different shapes");
        self.space().reduce(red, |c| (c.load(self), c.load(active)))
    }
}

impl Multi<i32> {
    /// Each VP's coordinate along `axis`.
    #[must_use]
    pub fn pcoord(space: &Space, axis: usize) -> Multi<i32> {
        space.map(|c| c.pcoord(axis))
    }

    /// Each VP's linear index.
    #[must_use]
    pub fn vp_index(space: &Space) -> Multi<i32> {
        space.map(|c: &Ctx<'_>| c.vp_index())
    }
}

macro_rules! multi_binops {
    ($t:ty: $($tr:ident $m:ident),*) => {$(
        impl $tr for &Multi<$t> {
            type Output = Multi<$t>;
            /// Lane-wise, one fused pass.
            ///
            /// # Panics
            /// If the two belong to spaces of different shapes.
            fn $m(self, rhs: &Multi<$t>) -> Multi<$t> {
                self.zip_map(rhs, |a, b| a.$m(b))
            }
        }
        impl $tr<$t> for &Multi<$t> {
            type Output = Multi<$t>;
            fn $m(self, rhs: $t) -> Multi<$t> {
                self.map(#[inline(always)] |a| a.$m(rhs))
            }
        }
    )*};
}
macro_rules! multi_binops_mask {
    ($($tr:ident $m:ident),*) => {$(
        impl $tr for &Multi<bool> {
            type Output = Multi<bool>;
            /// Lane-wise, one fused pass.
            ///
            /// # Panics
            /// If the two belong to spaces of different shapes.
            fn $m(self, rhs: &Multi<bool>) -> Multi<bool> {
                self.zip_map(rhs, |a, b| a.$m(b))
            }
        }
    )*};
}
multi_binops!(f32: Add add, Sub sub, Mul mul, Div div);
multi_binops!(f64: Add add, Sub sub, Mul mul, Div div);
multi_binops!(i32: Add add, Sub sub, Mul mul, BitAnd bitand, BitOr bitor, BitXor bitxor);
multi_binops!(u32: Add add, Sub sub, Mul mul, BitAnd bitand, BitOr bitor, BitXor bitxor);
multi_binops_mask!(BitAnd bitand, BitOr bitor, BitXor bitxor);

impl Neg for &Multi<f32> {
    type Output = Multi<f32>;
    fn neg(self) -> Multi<f32> {
        self.map(
            #[inline(always)]
            |a| -a,
        )
    }
}
impl Neg for &Multi<f64> {
    type Output = Multi<f64>;
    fn neg(self) -> Multi<f64> {
        self.map(
            #[inline(always)]
            |a| -a,
        )
    }
}
impl Not for &Multi<bool> {
    type Output = Multi<bool>;
    fn not(self) -> Multi<bool> {
        self.map(
            #[inline(always)]
            |a| !a,
        )
    }
}

macro_rules! multi_compare {
    ($($t:ty),*) => {$(
        impl Multi<$t> {
            /// Lane-wise `self < rhs`.
            #[must_use]
            pub fn lt(&self, rhs: &Multi<$t>) -> Multi<bool> { self.zip_map(rhs, |a, b| a.lt(b)) }
            /// Lane-wise `self <= rhs`.
            #[must_use]
            pub fn le(&self, rhs: &Multi<$t>) -> Multi<bool> { self.zip_map(rhs, |a, b| a.le(b)) }
            /// Lane-wise `self > rhs`.
            #[must_use]
            pub fn gt(&self, rhs: &Multi<$t>) -> Multi<bool> { self.zip_map(rhs, |a, b| a.gt(b)) }
            /// Lane-wise `self >= rhs`.
            #[must_use]
            pub fn ge(&self, rhs: &Multi<$t>) -> Multi<bool> { self.zip_map(rhs, |a, b| a.ge(b)) }
            /// Lane-wise `self == rhs`.
            #[must_use]
            pub fn eq_lanes(&self, rhs: &Multi<$t>) -> Multi<bool> { self.zip_map(rhs, |a, b| a.eq(b)) }
            /// Lane-wise `self != rhs`.
            #[must_use]
            pub fn ne_lanes(&self, rhs: &Multi<$t>) -> Multi<bool> { self.zip_map(rhs, |a, b| a.ne(b)) }
        }
    )*};
}
multi_compare!(f32, f64, i32, u32);

impl Multi<bool> {
    /// Whether any VP holds true.
    #[must_use]
    pub fn any(&self) -> bool {
        self.reduce(&crate::reduce::Or::<bool>::new())
    }
    /// Whether every VP holds true.
    #[must_use]
    pub fn all(&self) -> bool {
        self.reduce(&crate::reduce::And::<bool>::new())
    }
    /// Number of VPs holding true.
    #[must_use]
    pub fn count(&self) -> u64 {
        self.reduce(&crate::reduce::Count::new())
    }
}

// ---------------------------------------------------------------------------------------------
// Sugar on Multi.

type Out<R> = <R as Reduction>::Output;

impl<T: Elem> Multi<T> {
    /// Sum over all VPs (see the module docs for the float error bound).
    pub fn sum(&self) -> Out<Sum<T>>
    where
        Sum<T>: Reduction<Input = (T::Lanes, Vmask)>,
    {
        self.reduce(&Sum::new())
    }
    /// Product over all VPs.
    pub fn product(&self) -> Out<Product<T>>
    where
        Product<T>: Reduction<Input = (T::Lanes, Vmask)>,
    {
        self.reduce(&Product::new())
    }
    /// Maximum over all VPs (IEEE `maximum` for floats: NaN wins).
    pub fn max(&self) -> Out<Max<T>>
    where
        Max<T>: Reduction<Input = (T::Lanes, Vmask)>,
    {
        self.reduce(&Max::new())
    }
    /// Minimum over all VPs (IEEE `minimum` for floats: NaN wins).
    pub fn min(&self) -> Out<Min<T>>
    where
        Min<T>: Reduction<Input = (T::Lanes, Vmask)>,
    {
        self.reduce(&Min::new())
    }
    /// Maximum and the lowest VP index holding it (a NaN, where there is one: see [`crate::reduce`]).
    pub fn argmax(&self) -> Out<ArgMax<T>>
    where
        ArgMax<T>: Reduction<Input = (T::Lanes, Vmask)>,
    {
        self.reduce(&ArgMax::new())
    }
    /// Minimum and the lowest VP index holding it (a NaN, where there is one: see [`crate::reduce`]).
    pub fn argmin(&self) -> Out<ArgMin<T>>
    where
        ArgMin<T>: Reduction<Input = (T::Lanes, Vmask)>,
    {
        self.reduce(&ArgMin::new())
    }
}
