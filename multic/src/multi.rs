//! `Multi<T>`: one value per virtual processor of a space, stored as lane chunks in VP order.
//!
//! Whole-array operations here (`&a + &b`, [`Multi::map`], [`Multi::zip_map`]) are each one
//! fused pass; for several statements in one pass write a kernel with [`Space::map`].

use core::fmt;
use core::ops::{Add, BitAnd, BitOr, BitXor, Div, Mul, Neg, Not, Sub};

use crate::kernel::{Ctx, Outputs};
use crate::lanes::{FlatLane, LANES, Lane, Vf32, Vf64, Vi32, Vmask, Vu32};
use crate::reduce::Reduction;
use crate::space::Space;
use crate::vec3::{DVec3v, Vec3v};

/// An element type a [`Multi`] can hold, with its lane (chunk) type.
pub trait Elem: Copy + Send + Sync + Default + fmt::Debug + PartialEq + 'static {
    /// The chunk of `LANES` values of this type.
    type Lanes: Lane<Elem = Self>;
}
impl Elem for f32 {
    type Lanes = Vf32;
}
impl Elem for f64 {
    type Lanes = Vf64;
}
impl Elem for i32 {
    type Lanes = Vi32;
}
impl Elem for u32 {
    type Lanes = Vu32;
}
impl Elem for bool {
    type Lanes = Vmask;
}
impl Elem for glam::Vec3 {
    type Lanes = Vec3v;
}
impl Elem for glam::DVec3 {
    type Lanes = DVec3v;
}

/// A slice had the wrong number of elements for the space.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LenMismatch {
    /// VPs in the space.
    pub expected: usize,
    /// Elements given.
    pub found: usize,
}

impl fmt::Display for LenMismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "expected {} values (one per VP), found {}", self.expected, self.found)
    }
}
impl std::error::Error for LenMismatch {}

/// One value of type `T` per virtual processor of a [`Space`].
///
/// The tail chunk's extra lanes hold unspecified values and are never read by any operation.
#[derive(Clone)]
pub struct Multi<T: Elem> {
    space: Space,
    data: Vec<T::Lanes>,
}

impl<T: Elem> fmt::Debug for Multi<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Multi")
            .field("extents", &self.space.extents())
            .field("values", &self.to_vec())
            .finish()
    }
}

impl<T: Elem> PartialEq for Multi<T> {
    /// Equal shapes and equal values at every VP (padding lanes are ignored).
    fn eq(&self, other: &Multi<T>) -> bool {
        self.space == other.space && self.to_vec() == other.to_vec()
    }
}

impl<T: Elem> Multi<T> {
    pub(crate) fn from_chunks_unchecked(space: Space, data: Vec<T::Lanes>) -> Multi<T> {
        debug_assert_eq!(data.len(), space.chunks());
        Multi { space, data }
    }

    /// Every VP holds `v`.
    #[must_use]
    pub fn splat(space: &Space, v: T) -> Multi<T> {
        Multi { space: space.clone(), data: vec![T::Lanes::splat(v); space.chunks()] }
    }

    /// VP `i` holds `values[i]` (VP order: axis 0 fastest).
    ///
    /// # Errors
    /// [`LenMismatch`] unless `values.len() == space.len()`.
    pub fn from_slice(space: &Space, values: &[T]) -> Result<Multi<T>, LenMismatch> {
        if values.len() != space.len() {
            return Err(LenMismatch { expected: space.len(), found: values.len() });
        }
        let data = values
            .chunks(LANES)
            .map(|c| T::Lanes::from_fn(|l| c.get(l).copied().unwrap_or_default()))
            .collect();
        Ok(Multi { space: space.clone(), data })
    }

    /// VP `i` holds `f(i)`.
    #[must_use]
    pub fn from_fn(space: &Space, mut f: impl FnMut(usize) -> T) -> Multi<T> {
        let n = space.len();
        let data = (0..space.chunks())
            .map(|c| T::Lanes::from_fn(|l| if c * LANES + l < n { f(c * LANES + l) } else { T::default() }))
            .collect();
        Multi { space: space.clone(), data }
    }

    /// The values in VP order.
    #[must_use]
    pub fn to_vec(&self) -> Vec<T> {
        let mut v: Vec<T> = self.data.iter().flat_map(|c| c.to_array()).collect();
        v.truncate(self.space.len());
        v
    }

    /// The value at VP `index`, or `None` past the end.
    #[must_use]
    pub fn get(&self, index: usize) -> Option<T> {
        (index < self.space.len()).then(|| self.data[index / LANES].extract(index % LANES))
    }

    /// Sets the value at VP `index`.
    ///
    /// # Panics
    /// If `index >= len()`.
    pub fn set(&mut self, index: usize, v: T) {
        assert!(index < self.space.len(), "set: VP {index} out of {}", self.space.len());
        let c = &mut self.data[index / LANES];
        let mut a = c.to_array();
        a[index % LANES] = v;
        *c = T::Lanes::from_array(a);
    }

    /// The space this value belongs to.
    #[must_use]
    pub fn space(&self) -> &Space {
        &self.space
    }

    /// Number of VPs.
    #[must_use]
    pub fn len(&self) -> usize {
        self.space.len()
    }

    /// Always false: a space has at least one VP.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The lane chunks (the last may hold padding lanes).
    #[must_use]
    pub fn chunks(&self) -> &[T::Lanes] {
        &self.data
    }

    /// The lane chunks, mutably.
    #[must_use]
    pub fn chunks_mut(&mut self) -> &mut [T::Lanes] {
        &mut self.data
    }

    /// The same values seen from a space of the same shape with another thread setting.
    ///
    /// # Panics
    /// If `space` has another shape.
    #[must_use]
    pub fn on(mut self, space: &Space) -> Multi<T> {
        assert!(space == &self.space, "on: spaces of different shapes");
        self.space = space.clone();
        self
    }

    /// `f` applied to every chunk: one fused pass.
    #[must_use]
    pub fn map<O: Outputs>(&self, f: impl Fn(T::Lanes) -> O + Sync) -> O::Multi {
        self.space.map(|c| f(c.load(self)))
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
        assert!(self.space == other.space, "zip_map: spaces of different shapes");
        self.space.map(|c| f(c.load(self), c.load(other)))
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
            mask.space == if_true.space && mask.space == if_false.space,
            "select: spaces of different shapes"
        );
        mask.space.map(|c| T::Lanes::select(c.load(mask), c.load(if_true), c.load(if_false)))
    }

    /// `self = value` on the VPs where `mask` holds; the others keep their values (masked
    /// assignment, MultiC's `where`).
    ///
    /// # Panics
    /// If the three belong to spaces of different shapes.
    pub fn assign_where(&mut self, mask: &Multi<bool>, value: &Multi<T>) {
        assert!(
            mask.space == self.space && value.space == self.space,
            "assign_where: spaces of different shapes"
        );
        let space = self.space.clone();
        space.update(self, |c, dst| *dst = T::Lanes::select(c.load(mask), c.load(value), *dst));
    }

    /// Reduces the values of all VPs with `red` (see [`crate::reduce`]).
    pub fn reduce<R: Reduction<Input = (T::Lanes, Vmask)>>(&self, red: &R) -> R::Output {
        self.space.reduce(red, |c| (c.load(self), c.active()))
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
        assert!(active.space == self.space, "reduce_where: spaces of different shapes");
        self.space.reduce(red, |c| (c.load(self), c.load(active)))
    }
}

impl<T: Elem> Multi<T>
where
    T::Lanes: FlatLane,
{
    /// The values in VP order as stored (`len()` elements, then the padding lanes).
    #[must_use]
    pub fn as_flat(&self) -> &[<T::Lanes as FlatLane>::Stored] {
        bytemuck::cast_slice(&self.data)
    }

    /// [`Multi::as_flat`], mutably.
    #[must_use]
    pub fn as_flat_mut(&mut self) -> &mut [<T::Lanes as FlatLane>::Stored] {
        bytemuck::cast_slice_mut(&mut self.data)
    }
}

impl<T: Elem> Multi<T>
where
    T::Lanes: FlatLane<Stored = T>,
{
    /// The values in VP order, without copying (numeric types).
    #[must_use]
    pub fn as_slice(&self) -> &[T] {
        &self.as_flat()[..self.space.len()]
    }

    /// The values in VP order, mutably.
    #[must_use]
    pub fn as_mut_slice(&mut self) -> &mut [T] {
        let n = self.space.len();
        &mut self.as_flat_mut()[..n]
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
                self.map(|a| a.$m(rhs))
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
        self.map(|a| -a)
    }
}
impl Neg for &Multi<f64> {
    type Output = Multi<f64>;
    fn neg(self) -> Multi<f64> {
        self.map(|a| -a)
    }
}
impl Not for &Multi<bool> {
    type Output = Multi<bool>;
    fn not(self) -> Multi<bool> {
        self.map(|a| !a)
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
