//! Rays, primitives and their intersection spans, in the numerically robust forms.
//!
//! Every primitive yields the *span* of the ray inside it (entry and exit distances with the
//! outward normals there), which is what CSG combines. Methods, each in one place:
//! - sphere: the geometric discriminant `r^2 - |f - (f.d) d|^2` (Hearn & Baker) and the stable
//!   root pair `q = b + sign(b) sqrt(D)`, `t0 = c / q`, `t1 = q`, so that neither a small sphere
//!   far away nor a huge sphere close by loses its bits to cancellation;
//! - plane: a half-space `n.p <= k`, one division;
//! - box: slabs, with rays parallel to a slab tested by position instead of dividing by zero.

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
}

impl<R: Real> Prim<R> {
    /// The span of `ray` inside the solid, if the ray's line meets it.
    #[inline]
    pub fn span(&self, ray: &Ray<R>) -> Option<Span<R>> {
        match *self {
            Prim::Sphere { c, r } => sphere_span(ray, c, r),
            Prim::Plane { n, k } => plane_span(ray, n, k),
            Prim::Cuboid { lo, hi } => box_span(ray, lo, hi),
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
        }
    }
}

/// Sphere span by the geometric discriminant and the stable root pair.
#[inline]
pub fn sphere_span<R: Real>(ray: &Ray<R>, c: V3<R>, r: R) -> Option<Span<R>> {
    let (t0, t1) = sphere_roots(ray, c, r)?;
    let n = |t: R| (ray.o + ray.d * t - c) * (R::ONE / r);
    Some(Span { t0, t1, n0: n(t0), n1: n(t1) })
}

/// The two distances where the ray's line meets the sphere, `t0 <= t1`.
#[inline(always)]
pub fn sphere_roots<R: Real>(ray: &Ray<R>, c: V3<R>, r: R) -> Option<(R, R)> {
    let f = ray.o - c;
    // b = -f.d: the distance along the ray to the point closest to the centre.
    let b = -f.dot(ray.d);
    // Squared distance from the centre to the line, without cancellation: |f + b d|^2.
    let g = f + ray.d * b;
    let disc = r * r - g.length_squared();
    if disc < R::ZERO {
        return None;
    }
    let sq = disc.sqrt();
    let q = if b < R::ZERO { b - sq } else { b + sq };
    // c' = |f|^2 - r^2 = t0 * t1, computed as (|f| - r)(|f| + r) to keep its sign right.
    let fl = f.length();
    let cc = (fl - r) * (fl + r);
    if q == R::ZERO {
        // Tangent at the origin: both roots are 0.
        return Some((R::ZERO, R::ZERO));
    }
    let (a, z) = (cc / q, q);
    Some(if a <= z { (a, z) } else { (z, a) })
}

/// Half-space span.
#[inline]
pub fn plane_span<R: Real>(ray: &Ray<R>, n: V3<R>, k: R) -> Option<Span<R>> {
    let dn = n.dot(ray.d);
    let dist = k - n.dot(ray.o); // > 0: the origin is inside
    let zero = V3::splat(R::ZERO);
    if dn == R::ZERO {
        return (dist >= R::ZERO).then_some(Span { t0: -R::INFINITY, t1: R::INFINITY, n0: zero, n1: zero });
    }
    let t = dist / dn;
    Some(if dn < R::ZERO {
        Span { t0: t, t1: R::INFINITY, n0: n, n1: zero }
    } else {
        Span { t0: -R::INFINITY, t1: t, n0: zero, n1: n }
    })
}

/// Axis-aligned box span by slabs.
#[inline]
pub fn box_span<R: Real>(ray: &Ray<R>, lo: V3<R>, hi: V3<R>) -> Option<Span<R>> {
    let (mut t0, mut t1) = (-R::INFINITY, R::INFINITY);
    let (mut a0, mut a1) = (None, None);
    for a in 0..3 {
        let (o, d) = (ray.o.get(a), ray.d.get(a));
        if d == R::ZERO {
            // Parallel to this slab: inside it or missing the box entirely.
            if o < lo.get(a) || o > hi.get(a) {
                return None;
            }
            continue;
        }
        let inv = R::ONE / d;
        let (mut near, mut far) = ((lo.get(a) - o) * inv, (hi.get(a) - o) * inv);
        let mut sign = -R::ONE; // the normal at `near` points against the ray
        if near > far {
            core::mem::swap(&mut near, &mut far);
            sign = R::ONE;
        }
        if near > t0 {
            t0 = near;
            a0 = Some((a, sign));
        }
        if far < t1 {
            t1 = far;
            a1 = Some((a, -sign));
        }
    }
    if t0 > t1 {
        return None;
    }
    let axis = |x: Option<(usize, R)>| {
        let mut n = V3::splat(R::ZERO);
        if let Some((a, s)) = x {
            match a {
                0 => n.x = s,
                1 => n.y = s,
                _ => n.z = s,
            }
        }
        n
    };
    Some(Span { t0, t1, n0: axis(a0), n1: axis(a1) })
}

/// Offsets a ray origin off a surface at `p` with unit normal `n` (pointing to the side the new
/// ray leaves into): by an amount proportional to the magnitude of `p` (Wachter & Binder's idea,
/// Ray Tracing Gems ch. 6), so that the offset outgrows the rounding error of `p` wherever the
/// scene sits, and stays tiny near the origin.
#[inline]
pub fn offset_origin<R: Real>(p: V3<R>, n: V3<R>) -> V3<R> {
    // The error of a computed hit point is a few ulps of its largest coordinate; 16 ulps, plus
    // an absolute floor for points at the origin, keeps clear of it.
    let scale = R::of(16.0) * R::EPSILON * p.max_abs().max(R::ONE);
    p + n * scale
}
