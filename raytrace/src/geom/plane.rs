//! Half-spaces `n.p <= k`: one division.

use super::{Ray, Span};
use crate::math::{Real, V3};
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
