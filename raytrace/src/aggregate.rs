//! The aggregate: the one place every ray reaches the scene's objects through.
//!
//! The scalar tracer asks it for a ray's nearest hit ([`Aggregate::nearest`]), whether a shadow
//! ray is blocked ([`Aggregate::occluded`]), and, in the MIMD phase after a SIMD phase, the hit on
//! one object the SIMD phase named ([`Aggregate::hit_on`]); the SIMD phase compiles its kernels'
//! terms from the same objects ([`Aggregate::solids`]). Today it tests every object for every
//! ray, in scene order; an acceleration structure replaces that here and nowhere else.

use crate::geom::Ray;
use crate::geom::csg::Csg;
use crate::math::{Real, V3};

/// A surface hit: distance, object and outward normal.
#[derive(Clone, Copy, Debug)]
pub struct Hit<R> {
    /// Distance along the (unit) ray direction.
    pub t: R,
    /// Object index in scene order.
    pub object: usize,
    /// Outward unit normal of the object's surface.
    pub normal: V3<R>,
}

/// The scene's objects in precision `R`, in scene order (an object's index is its id).
#[derive(Clone, Debug)]
pub struct Aggregate<R> {
    solids: Vec<Csg<R>>,
    /// Per object, the magnitude of its parameters (`Csg::error_scale`), for secondary rays'
    /// offsets.
    scales: Vec<R>,
}

impl<R: Real> Aggregate<R> {
    /// The objects' solids, in scene order.
    pub fn new(solids: Vec<Csg<R>>) -> Aggregate<R> {
        let scales = solids.iter().map(Csg::error_scale).collect();
        Aggregate { solids, scales }
    }

    /// How many objects there are.
    pub fn len(&self) -> usize {
        self.solids.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.solids.is_empty()
    }

    /// The objects' solids, in scene order.
    pub fn solids(&self) -> &[Csg<R>] {
        &self.solids
    }

    /// The magnitude of object `object`'s parameters ([`Csg::error_scale`]): its hits' rounding
    /// error is a few ulps of this.
    pub fn error_scale(&self, object: usize) -> R {
        self.scales[object]
    }

    /// The nearest hit beyond `tmin`; on equal distances, the object first in scene order.
    pub fn nearest(&self, ray: &Ray<R>, tmin: R) -> Option<Hit<R>> {
        let mut best: Option<Hit<R>> = None;
        for (object, solid) in self.solids.iter().enumerate() {
            if let Some((t, normal)) = solid.first_hit(ray, tmin)
                && best.is_none_or(|b| t < b.t)
            {
                best = Some(Hit { t, object, normal });
            }
        }
        best
    }

    /// Whether anything lies on the ray between `tmin` and `tmax`.
    pub fn occluded(&self, ray: &Ray<R>, tmin: R, tmax: R) -> bool {
        self.solids.iter().any(|s| s.first_hit(ray, tmin).is_some_and(|(t, _)| t < tmax))
    }

    /// The first hit beyond `tmin` on object `object` alone (what [`Aggregate::nearest`] would
    /// report when that object is the nearest).
    pub fn hit_on(&self, object: usize, ray: &Ray<R>, tmin: R) -> Option<Hit<R>> {
        let (t, normal) = self.solids[object].first_hit(ray, tmin)?;
        Some(Hit { t, object, normal })
    }
}
