//! Rays, primitives and their intersection spans, in the numerically robust forms.
//!
//! Every primitive yields the *span* of the ray inside it (entry and exit distances with the
//! outward normals there), which is what CSG combines. Methods, each in one place:
//! - sphere: the geometric discriminant `r^2 - |f - (f.d) d|^2` (Hearn & Baker) and the stable
//!   root pair `q = b + sign(b) sqrt(D)`, `t0 = c / q`, `t1 = q`, so that neither a small sphere
//!   far away nor a huge sphere close by loses its bits to cancellation;
//! - plane: a half-space `n.p <= k`, one division;
//! - box: slabs, with rays parallel to a slab tested by position instead of dividing by zero.

pub mod bounds;
mod cone;
pub mod csg;
mod cuboid;
mod cylinder;
mod plane;
pub mod polygon;
mod sphere;

pub use cone::cone_span;
pub use cuboid::box_span;
pub use cylinder::cylinder_span;
pub use plane::plane_span;
pub use sphere::{sphere_normal, sphere_roots, sphere_span};

use crate::math::{Real, V3};

/// A ray `o + t d` with `d` of unit length.
#[derive(Clone, Copy, Debug)]
pub struct Ray<R> {
    /// Origin.
    pub o: V3<R>,
    /// Unit direction.
    pub d: V3<R>,
}

/// The part of a ray inside a solid: from `t0` (entering, outward normal `n0`) to `t1`
/// (leaving, outward normal `n1`). `t0 = -inf` or `t1 = +inf` for unbounded solids.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Span<R> {
    /// Entry distance.
    pub t0: R,
    /// Exit distance.
    pub t1: R,
    /// Outward normal at the entry (zero when `t0` is infinite).
    pub n0: V3<R>,
    /// Outward normal at the exit (zero when `t1` is infinite).
    pub n1: V3<R>,
}

/// A primitive solid, in world coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Prim<R> {
    /// Centre and radius.
    Sphere {
        /// Centre.
        c: V3<R>,
        /// Radius (> 0).
        r: R,
    },
    /// The half-space `n . p <= k` (`n` of unit length, pointing out of the solid).
    Plane {
        /// Outward unit normal.
        n: V3<R>,
        /// Offset: the plane is `n . p = k`.
        k: R,
    },
    /// An axis-aligned box.
    Cuboid {
        /// Lowest corner.
        lo: V3<R>,
        /// Highest corner.
        hi: V3<R>,
    },
    /// The canonical capped cylinder `x^2 + z^2 <= 1, 0 <= y <= 1`; place it with a
    /// [`csg::Csg::Transform`].
    Cylinder,
    /// The canonical capped cone `x^2 + z^2 <= (1 - y)^2, 0 <= y <= 1` (apex at `y = 1`).
    Cone,
}

impl<R: Real> Prim<R> {
    /// The span of `ray` inside the solid, if the ray's line meets it.
    #[inline]
    pub fn span(&self, ray: &Ray<R>) -> Option<Span<R>> {
        match *self {
            Prim::Sphere { c, r } => sphere_span(ray, c, r),
            Prim::Plane { n, k } => plane_span(ray, n, k),
            Prim::Cuboid { lo, hi } => box_span(ray, lo, hi),
            Prim::Cylinder => cylinder_span(ray),
            Prim::Cone => cone_span(ray),
        }
    }

    /// [`Prim::span`]'s distances, its normals left zero where they cost anything (a cylinder's
    /// or a cone's side): for searches that need a distance alone.
    #[inline]
    pub fn span_distances(&self, ray: &Ray<R>) -> Option<Span<R>> {
        match *self {
            Prim::Cylinder => cylinder::cylinder_span_with::<R, false>(ray),
            Prim::Cone => cone::cone_span_with::<R, false>(ray),
            _ => self.span(ray),
        }
    }

    /// Outward normal at a point on the surface.
    pub fn normal_at(&self, p: V3<R>) -> V3<R> {
        match *self {
            Prim::Sphere { c, r } => (p - c) * (R::ONE / r),
            Prim::Plane { n, .. } => n,
            Prim::Cuboid { lo, hi } => {
                // The face the point is closest to.
                let mut best = (R::INFINITY, V3::splat(R::ZERO));
                for a in 0..3 {
                    for (dist, sign) in
                        [((p.get(a) - lo.get(a)).abs(), -R::ONE), ((hi.get(a) - p.get(a)).abs(), R::ONE)]
                    {
                        if dist < best.0 {
                            let mut e = V3::splat(R::ZERO);
                            match a {
                                0 => e.x = sign,
                                1 => e.y = sign,
                                _ => e.z = sign,
                            }
                            best = (dist, e);
                        }
                    }
                }
                best.1
            }
            Prim::Cylinder => {
                if p.y <= R::of(1e-6) {
                    V3::new(R::ZERO, -R::ONE, R::ZERO)
                } else if p.y >= R::ONE - R::of(1e-6) {
                    V3::new(R::ZERO, R::ONE, R::ZERO)
                } else {
                    V3::new(p.x, R::ZERO, p.z).normalize()
                }
            }
            Prim::Cone => {
                if p.y <= R::of(1e-6) {
                    V3::new(R::ZERO, -R::ONE, R::ZERO)
                } else {
                    V3::new(p.x, R::ONE - p.y, p.z).normalize()
                }
            }
        }
    }
}

/// How far a secondary ray must start from a surface point `p` of an object whose parameters
/// reach magnitude `object_scale` (`csg::Csg::error_scale`): 16 ulps of the larger of the two
/// (and of 1, an absolute floor for points at the origin). The rounding error of a computed hit
/// is a few ulps of the magnitudes that went into it: the point's coordinates (Wachter &
/// Binder's offset, Ray Tracing Gems ch. 6), and the object's own, which dominate for a huge
/// sphere seen close up: its surface is only known to an ulp of its centre's distance.
#[inline]
pub fn surface_error<R: Real>(p: V3<R>, object_scale: R) -> R {
    R::of(16.0) * R::EPSILON * p.max_abs().max(object_scale).max(R::ONE)
}

/// Offsets a ray origin off a surface at `p` with unit normal `n` (pointing to the side the new
/// ray leaves into) by `err` ([`surface_error`]).
#[inline]
pub fn offset_origin<R: Real>(p: V3<R>, n: V3<R>, err: R) -> V3<R> {
    p + n * err
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ray(o: [f64; 3], d: [f64; 3]) -> Ray<f64> {
        Ray { o: V3::of(o), d: V3::<f64>::of(d).normalize() }
    }

    #[test]
    fn cylinder_and_cone_spans() {
        // Through the cylinder's side, at mid height.
        let s = cylinder_span(&ray([-3.0, 0.5, 0.0], [1.0, 0.0, 0.0])).unwrap();
        assert_eq!((s.t0, s.t1), (2.0, 4.0), "exact (measured)");
        assert_eq!(s.n0, V3::of([-1.0, 0.0, 0.0]));
        // Down the axis: through both caps.
        let s = cylinder_span(&ray([0.2, 3.0, 0.0], [0.0, -1.0, 0.0])).unwrap();
        assert_eq!((s.t0, s.t1), (2.0, 3.0), "exact (measured)");
        assert_eq!(s.n0, V3::of([0.0, 1.0, 0.0]));
        assert!(cylinder_span(&ray([2.0, 3.0, 0.0], [0.0, -1.0, 0.0])).is_none());
        // The cone at height 0.5 has radius 0.5.
        let s = cone_span(&ray([-3.0, 0.5, 0.0], [1.0, 0.0, 0.0])).unwrap();
        assert_eq!((s.t0, s.t1), (2.5, 3.5), "exact (measured)");
        // Down the axis from above the apex: enters at the apex, leaves through the base.
        let s = cone_span(&ray([0.0, 3.0, 0.0], [0.0, -1.0, 0.0])).unwrap();
        assert_eq!((s.t0, s.t1), (2.0, 3.0), "exact (measured)");
        // Above the apex, sideways: misses (the upper nappe is not part of the solid).
        assert!(cone_span(&ray([-3.0, 1.5, 0.0], [1.0, 0.0, 0.0])).is_none());
    }
}
