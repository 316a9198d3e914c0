//! Axis-aligned boxes by slabs, with rays parallel to a slab tested by position instead of
//! dividing by zero.

use super::{Ray, Span};
use crate::math::{Real, V3};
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
