//! `Multi<T>`: one value per virtual processor of a space, stored as lane chunks in VP order.
//!
//! Whole-array operations here (`&a + &b`, [`Multi::map`], [`Multi::zip_map`]) are each one
//! fused pass; for several statements in one pass write a kernel with [`Space::map`].

use core::fmt;

use crate::lanes::{FlatLane, LANES, Lane, Vf32, Vf64, Vi32, Vmask, Vu32};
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
    pub fn from_fn(space: &Space, f: impl FnMut(usize) -> T) -> Multi<T> {
        let mut m = Multi { space: space.clone(), data: Vec::with_capacity(space.chunks()) };
        m.set_from_fn(space, f);
        m
    }

    /// This value moved onto `space`, keeping its storage (no allocation unless `space` has
    /// more chunks than the storage has ever held), as `Vec::resize` in VP order: VP `i` keeps
    /// its value for `i` below both lengths, and the VPs past the old length hold `fill`. For
    /// buffers a caller refills space after space (a kernel's outputs, wave after wave).
    pub fn resize(&mut self, space: &Space, fill: T) {
        let (old, new) = (self.space.len(), space.len());
        // The old tail chunk's padding lanes that become VPs.
        for i in old..new.min(self.data.len() * LANES) {
            self.data[i / LANES].set_lane(i % LANES, fill);
        }
        self.data.resize(space.chunks(), T::Lanes::splat(fill));
        self.space = space.clone();
    }

    /// [`Multi::splat`] into this value's storage: every VP of `space` holds `v`, with no
    /// allocation unless `space` has more chunks than the storage has ever held.
    pub fn fill(&mut self, space: &Space, v: T) {
        self.data.clear();
        self.data.resize(space.chunks(), T::Lanes::splat(v));
        self.space = space.clone();
    }

    /// These values, in VP order, seen from `space`: a space of any shape with as many VPs (a
    /// 2-D block's VPs as a 1-D list of them, row after row, say). Nothing is copied: VP order
    /// is the storage's order whatever the shape.
    ///
    /// # Errors
    /// [`LenMismatch`] (and nothing changed) unless `space.len() == self.len()`.
    pub fn reshape(&mut self, space: &Space) -> Result<(), LenMismatch> {
        if space.len() != self.space.len() {
            return Err(LenMismatch { expected: space.len(), found: self.space.len() });
        }
        self.space = space.clone();
        Ok(())
    }

    /// [`Multi::from_fn`] into this value's storage: VP `i` of `space` holds `f(i)`, with no
    /// allocation unless `space` has more chunks than the storage has ever held.
    pub fn set_from_fn(&mut self, space: &Space, mut f: impl FnMut(usize) -> T) {
        self.data.clear();
        self.data.resize(space.chunks(), T::Lanes::splat(T::default()));
        // Lane by lane where the chunks are stored (building each chunk from an array first
        // went through the stack twice for a vector's three components).
        for (c, chunk) in self.data.iter_mut().enumerate() {
            for l in 0..LANES.min(space.len() - c * LANES) {
                chunk.set_lane(l, f(c * LANES + l));
            }
        }
        self.space = space.clone();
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
        (index < self.space.len()).then(|| self.data[index / LANES].get_lane(index % LANES))
    }

    /// Sets the value at VP `index`.
    ///
    /// # Panics
    /// If `index >= len()`.
    pub fn set(&mut self, index: usize, v: T) {
        assert!(index < self.space.len(), "set: VP {index} out of {}", self.space.len());
        self.data[index / LANES].set_lane(index % LANES, v);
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
