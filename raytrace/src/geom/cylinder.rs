//! The canonical capped cylinder and the cap slab it shares with the cone.

use super::{Ray, Span};
use crate::math::{Real, V3};

/// The interval where the ray lies in the slab `0 <= y <= 1`, with the cap normals.
#[inline]
pub(super) fn unit_slab<R: Real>(ray: &Ray<R>) -> Option<(R, R, V3<R>, V3<R>)> {
    let (up, down) = (V3::new(R::ZERO, R::ONE, R::ZERO), V3::new(R::ZERO, -R::ONE, R::ZERO));
    let (oy, dy) = (ray.o.y, ray.d.y);
    if dy == R::ZERO {
        return (oy >= R::ZERO && oy <= R::ONE).then_some((-R::INFINITY, R::INFINITY, down, up));
    }
    let (a, b) = (-oy / dy, (R::ONE - oy) / dy);
    Some(if a <= b { (a, b, down, up) } else { (b, a, up, down) })
}

/// The canonical capped cylinder: the side by a geometric discriminant in the xz-plane, then
/// clipped to the cap slab.
pub fn cylinder_span<R: Real>(ray: &Ray<R>) -> Option<Span<R>> {
    cylinder_span_with::<R, true>(ray)
}

/// [`cylinder_span`], with the normals found (`NORMALS`) or left zero: the same distances.
#[inline]
pub(super) fn cylinder_span_with<R: Real, const NORMALS: bool>(ray: &Ray<R>) -> Option<Span<R>> {
    let (s0, s1, c0, c1) = unit_slab(ray)?;
    let len = (ray.d.x * ray.d.x + ray.d.z * ray.d.z).sqrt();
    let (mut t0, mut t1, mut n0, mut n1) = (s0, s1, c0, c1);
    let side = |t: R| {
        if !NORMALS {
            return V3::splat(R::ZERO);
        }
        let p = ray.o + ray.d * t;
        V3::new(p.x, R::ZERO, p.z).normalize()
    };
    if len == R::ZERO {
        // Parallel to the axis: inside the side for all t, or never.
        if ray.o.x * ray.o.x + ray.o.z * ray.o.z > R::ONE {
            return None;
        }
    } else {
        // In the xz-plane: a unit circle against a line with unit direction u.
        let (ux, uz) = (ray.d.x / len, ray.d.z / len);
        let b = -(ray.o.x * ux + ray.o.z * uz);
        let (gx, gz) = (ray.o.x + ux * b, ray.o.z + uz * b);
        let disc = R::ONE - (gx * gx + gz * gz);
        if disc < R::ZERO {
            return None;
        }
        let sq = disc.sqrt();
        let q = if b < R::ZERO { b - sq } else { b + sq };
        let fl = (ray.o.x * ray.o.x + ray.o.z * ray.o.z).sqrt();
        let c = (fl - R::ONE) * (fl + R::ONE);
        let (mut a, mut z) = if q == R::ZERO { (R::ZERO, R::ZERO) } else { (c / q, q) };
        if a > z {
            core::mem::swap(&mut a, &mut z);
        }
        let (a, z) = (a / len, z / len);
        if a > t0 {
            t0 = a;
            n0 = side(a);
        }
        if z < t1 {
            t1 = z;
            n1 = side(z);
        }
    }
    (t0 <= t1).then_some(Span { t0, t1, n0, n1 })
}
