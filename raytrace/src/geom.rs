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
    /// The canonical capped cylinder `x^2 + z^2 <= 1, 0 <= y <= 1`; place it with a
    /// [`crate::csg::Csg::Transform`].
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

/// The interval where the ray lies in the slab `0 <= y <= 1`, with the cap normals.
#[inline]
fn unit_slab<R: Real>(ray: &Ray<R>) -> Option<(R, R, V3<R>, V3<R>)> {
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
    let (s0, s1, c0, c1) = unit_slab(ray)?;
    let len = (ray.d.x * ray.d.x + ray.d.z * ray.d.z).sqrt();
    let (mut t0, mut t1, mut n0, mut n1) = (s0, s1, c0, c1);
    let side = |t: R| {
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

/// The canonical capped cone, by the quadratic `x^2 + z^2 - (1 - y)^2 = 0` clipped to the slab.
pub fn cone_span<R: Real>(ray: &Ray<R>) -> Option<Span<R>> {
    let (s0, s1, c0, c1) = unit_slab(ray)?;
    let (o, d) = (ray.o, ray.d);
    let w = R::ONE - o.y;
    let a = d.x * d.x + d.z * d.z - d.y * d.y;
    let b = R::of(2.0) * (o.x * d.x + o.z * d.z + w * d.y);
    let c = o.x * o.x + o.z * o.z - w * w;
    let side = |t: R| {
        let p = o + d * t;
        V3::new(p.x, R::ONE - p.y, p.z).normalize()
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
        assert!((s.t0 - 2.0).abs() < 1e-12 && (s.t1 - 4.0).abs() < 1e-12);
        assert_eq!(s.n0, V3::of([-1.0, 0.0, 0.0]));
        // Down the axis: through both caps.
        let s = cylinder_span(&ray([0.2, 3.0, 0.0], [0.0, -1.0, 0.0])).unwrap();
        assert!((s.t0 - 2.0).abs() < 1e-12 && (s.t1 - 3.0).abs() < 1e-12);
        assert_eq!(s.n0, V3::of([0.0, 1.0, 0.0]));
        assert!(cylinder_span(&ray([2.0, 3.0, 0.0], [0.0, -1.0, 0.0])).is_none());
        // The cone at height 0.5 has radius 0.5.
        let s = cone_span(&ray([-3.0, 0.5, 0.0], [1.0, 0.0, 0.0])).unwrap();
        assert!((s.t0 - 2.5).abs() < 1e-12 && (s.t1 - 3.5).abs() < 1e-12, "{s:?}");
        // Down the axis from above the apex: enters at the apex, leaves through the base.
        let s = cone_span(&ray([0.0, 3.0, 0.0], [0.0, -1.0, 0.0])).unwrap();
        assert!((s.t0 - 2.0).abs() < 1e-9 && (s.t1 - 3.0).abs() < 1e-12, "{s:?}");
        // Above the apex, sideways: misses (the upper nappe is not part of the solid).
        assert!(cone_span(&ray([-3.0, 1.5, 0.0], [1.0, 0.0, 0.0])).is_none());
    }
}
