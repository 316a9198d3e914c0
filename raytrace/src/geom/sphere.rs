//! Spheres: the geometric discriminant `r^2 - |f - (f.d) d|^2` (Hearn & Baker) and the stable
//! root pair `q = b + sign(b) sqrt(D)`, `t0 = c / q`, `t1 = q`, so that neither a small sphere far
//! away nor a huge sphere close by loses its bits to cancellation.

use super::{Ray, Span};
use crate::math::{Real, V3};
/// Sphere span by the geometric discriminant and the stable root pair.
#[inline]
pub fn sphere_span<R: Real>(ray: &Ray<R>, c: V3<R>, r: R) -> Option<Span<R>> {
    let (t0, t1) = sphere_roots(ray, c, r)?;
    Some(Span { t0, t1, n0: sphere_normal(ray, c, r, t0), n1: sphere_normal(ray, c, r, t1) })
}

/// The outward normal of the sphere at distance `t` along the ray.
#[inline(always)]
pub fn sphere_normal<R: Real>(ray: &Ray<R>, c: V3<R>, r: R, t: R) -> V3<R> {
    (ray.o + ray.d * t - c) * (R::ONE / r)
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
