//! The canonical capped cone.

use super::cylinder::unit_slab;
use super::{Ray, Span};
use crate::math::{Real, V3};
/// The canonical capped cone, by the quadratic `x^2 + z^2 - (1 - y)^2 = 0` clipped to the slab.
pub fn cone_span<R: Real>(ray: &Ray<R>) -> Option<Span<R>> {
    cone_span_with::<R, true>(ray)
}

/// [`cone_span`], with the normals found (`NORMALS`) or left zero: the same distances.
#[inline]
pub(super) fn cone_span_with<R: Real, const NORMALS: bool>(ray: &Ray<R>) -> Option<Span<R>> {
    let (s0, s1, c0, c1) = unit_slab(ray)?;
    let (o, d) = (ray.o, ray.d);
    let w = R::ONE - o.y;
    let a = d.x * d.x + d.z * d.z - d.y * d.y;
    let b = R::of(2.0) * (o.x * d.x + o.z * d.z + w * d.y);
    let c = o.x * o.x + o.z * o.z - w * w;
    let side = |t: R| {
        if !NORMALS {
            return V3::splat(R::ZERO);
        }
        let p = o + d * t;
        let n = V3::new(p.x, R::ONE - p.y, p.z);
        // At the tip (where the side has no normal) the axis, out of the tip.
        let len = n.length();
        if len > R::ZERO { n * (R::ONE / len) } else { V3::new(R::ZERO, R::ONE, R::ZERO) }
    };
    // The line inside the solid cone {sqrt(x^2 + z^2) <= 1 - y}: where the quadratic is <= 0
    // and on the lower nappe (y <= 1), then within the slab.
    let inf = R::INFINITY;
    let lower = |t: R| o.y + d.y * t <= R::ONE;
    let inside: Option<(R, R)> = if a == R::ZERO {
        if b == R::ZERO {
            (c <= R::ZERO).then_some((-inf, inf))
        } else {
            let t = -c / b;
            Some(if b > R::ZERO { (-inf, t) } else { (t, inf) })
        }
    } else {
        let disc = b * b - R::of(4.0) * a * c;
        if disc < R::ZERO {
            // No crossing: all inside the double cone (a < 0) or all outside.
            if a > R::ZERO { None } else { Some((-inf, inf)) }
        } else {
            let sq = disc.sqrt();
            let q = if b < R::ZERO { -(b - sq) * R::of(0.5) } else { -(b + sq) * R::of(0.5) };
            // The quadratic's roots carry the cancellation of its coefficients (large for rays
            // from far away); one Newton step on the implicit function at the root brings them to
            // the rounding error of the hit point itself, below the secondary rays' offset.
            let polish = |t: R| {
                let p = o + d * t;
                let f = p.x * p.x + p.z * p.z - (R::ONE - p.y) * (R::ONE - p.y);
                let df = R::of(2.0) * (p.x * d.x + p.z * d.z + (R::ONE - p.y) * d.y);
                if df != R::ZERO && f.is_finite() { t - f / df } else { t }
            };
            let (mut r0, mut r1) = (polish(q / a), polish(if q == R::ZERO { R::ZERO } else { c / q }));
            if r0 > r1 {
                core::mem::swap(&mut r0, &mut r1);
            }
            if a > R::ZERO {
                // One segment, in one nappe.
                lower(R::of(0.5) * (r0 + r1)).then_some((r0, r1))
            } else {
                // Steeper than the cone: two half-lines, one in each nappe; a point well inside
                // each tells which (the roots meet at the apex).
                let far = |t: R| t.abs().max(R::ONE);
                if lower(r0 - far(r0)) {
                    Some((-inf, r0))
                } else if lower(r1 + far(r1)) {
                    Some((r1, inf))
                } else {
                    None
                }
            }
        }
    };
    let (q0, q1) = inside?;
    let (t0, n0) = if q0 > s0 { (q0, side(q0)) } else { (s0, c0) };
    let (t1, n1) = if q1 < s1 { (q1, side(q1)) } else { (s1, c1) };
    (t0 <= t1).then_some(Span { t0, t1, n0, n1 })
}
