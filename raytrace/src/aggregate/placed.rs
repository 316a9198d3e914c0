//! Placed cylinders and cones in a packet's lanes: NFF's cylinders (a moved canonical cylinder),
//! its cones (a moved canonical cone) and its truncated cones (a cone cut by a slab, the
//! intersection of the two), which the SPD databases `rings` and `tree` are made of.
//!
//! Each is the scalar path's arithmetic lane by lane, operation for operation, so that a lane
//! gives its ray's own answer bit for bit: the ray taken into the solid's frame
//! (`csg::local_ray`), the canonical primitive's span (`cylinder_span_with`, `cone_span_with`:
//! every branch of theirs a select here, comparisons kept as they are, so a NaN goes the same way),
//! the span brought back (`to_world_span`), two spans combined as `csg::sweep` combines them, the
//! first boundary beyond the search's start (`first_boundary`), and the clip to the object's box
//! (`Aggregate::clipped`). `tests/bvh.rs` holds packets of these against the scalar search.

use super::wide::{PacketBoxes, PacketReal};
use crate::geom::Prim;
use crate::geom::csg::Csg;
use crate::math::{Affine, Real};
use multic::Vmask;

/// A canonical primitive the lanes have a span for.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Shape {
    Cylinder,
    Cone,
}

/// A canonical primitive moved into the world: its map from world to local.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Moved<R> {
    shape: Shape,
    to_local: Affine<R>,
}

/// A solid whose first boundary the packets find in lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Placed<R> {
    /// One moved primitive.
    One(Moved<R>),
    /// Two moved primitives intersected (a cone cut by its slab), in the tree's order.
    Both(Moved<R>, Moved<R>),
}

impl<R: Real> Moved<R> {
    fn of(c: &Csg<R>) -> Option<Self> {
        match c {
            Csg::Transform { solid, to_local, .. } => {
                let shape = match **solid {
                    Csg::Prim(Prim::Cylinder) => Shape::Cylinder,
                    Csg::Prim(Prim::Cone) => Shape::Cone,
                    _ => return None,
                };
                Some(Moved { shape, to_local: *to_local })
            }
            _ => None,
        }
    }
}

impl<R: Real> Placed<R> {
    /// The solid's form in lanes, if it has one.
    pub(super) fn of(c: &Csg<R>) -> Option<Self> {
        match c {
            Csg::Intersection(a, b) => Some(Placed::Both(Moved::of(a)?, Moved::of(b)?)),
            c => Moved::of(c).map(Placed::One),
        }
    }
}

/// A span per lane: the lanes that have one, and its ends.
type Spans<L> = (Vmask, L, L);

impl<R: PacketReal> Placed<R> {
    /// Per lane, the solid's first boundary beyond the ray's start, clipped to the box `clip`:
    /// which lanes have one, and its distance (`Aggregate::clipped_distance`'s, bit for bit).
    #[inline]
    pub(super) fn first(&self, p: &PacketBoxes<R>, (lo, hi): ([R; 3], [R; 3])) -> (Vmask, R::L) {
        let (o, d, tmin) = p.rays();
        let (near, far) = p.interval(lo, hi);
        let from = R::select(R::lanes_gt(near, tmin), near, tmin);
        let overlap = R::lanes_le(from, far);
        if overlap.bitmask() == 0 {
            return (overlap, far);
        }
        let (has, t0, t1) = match self {
            Placed::One(m) => m.span(o, d),
            Placed::Both(a, b) => intersect::<R>(a.span(o, d), b.span(o, d)),
        };
        let b0 = R::lanes_gt(t0, from) & R::lanes_finite(t0);
        let b1 = R::lanes_gt(t1, from) & R::lanes_finite(t1);
        let t = R::select(b0, t0, t1);
        (overlap & has & (b0 | b1) & R::lanes_le(t, far), t)
    }
}

/// `csg::sweep`'s intersection of two lone spans (neither end ever NaN: a span is kept only where
/// its ends compare): the later entry and the earlier exit, where the one lies before the other.
/// At equal distances the sweep's group takes the first operand's end (its events sort first),
/// as the selects here do; equal entry and exit leave nothing (one group, no change of state).
#[inline(always)]
fn intersect<R: PacketReal>((ha, a0, a1): Spans<R::L>, (hb, b0, b1): Spans<R::L>) -> Spans<R::L> {
    let t0 = R::select(R::lanes_gt(b0, a0), b0, a0);
    let t1 = R::select(R::lanes_lt(b1, a1), b1, a1);
    (ha & hb & R::lanes_lt(t0, t1), t0, t1)
}

impl<R: PacketReal> Moved<R> {
    /// Per lane, the span of the ray `(o, d)` inside the moved primitive, in world distances
    /// (`csg::local_ray`, the primitive's span, `csg::to_world_span`).
    #[inline(always)]
    fn span(&self, o: [R::L; 3], d: [R::L; 3]) -> Spans<R::L> {
        let m = &self.to_local;
        let s = R::splat;
        let row = |v: [R::L; 3], i: usize| s(m.m[i][0]) * v[0] + s(m.m[i][1]) * v[1] + s(m.m[i][2]) * v[2];
        let dl = [row(d, 0), row(d, 1), row(d, 2)];
        let len =
            R::lanes_sqrt(R::lanes_mul_add(dl[0], dl[0], R::lanes_mul_add(dl[1], dl[1], dl[2] * dl[2])));
        let usable = !R::lanes_eq(len, s(R::ZERO)) & R::lanes_finite(len);
        let k = s(R::ONE) / len;
        let dl = dl.map(|x| x * k);
        let ol = [row(o, 0) + s(m.t.x), row(o, 1) + s(m.t.y), row(o, 2) + s(m.t.z)];
        let (has, t0, t1) = match self.shape {
            Shape::Cylinder => cylinder::<R>(ol, dl),
            Shape::Cone => cone::<R>(ol, dl),
        };
        (has & usable, t0 / len, t1 / len)
    }
}

/// Lane-wise `if m { a } else { b }` of masks.
#[inline(always)]
fn pick(m: Vmask, a: Vmask, b: Vmask) -> Vmask {
    (m & a) | (!m & b)
}

/// `cylinder::unit_slab`'s interval in lanes (its normals aside).
#[inline(always)]
fn unit_slab<R: PacketReal>(oy: R::L, dy: R::L) -> Spans<R::L> {
    let (zero, one, inf) = (R::splat(R::ZERO), R::splat(R::ONE), R::splat(R::INFINITY));
    let level = R::lanes_eq(dy, zero);
    let within = R::lanes_ge(oy, zero) & R::lanes_le(oy, one);
    let (a, b) = (-oy / dy, (one - oy) / dy);
    let ordered = R::lanes_le(a, b);
    let s0 = R::select(level, -inf, R::select(ordered, a, b));
    let s1 = R::select(level, inf, R::select(ordered, b, a));
    (!level | within, s0, s1)
}

/// `cylinder::cylinder_span_with`'s distances in lanes.
#[inline(always)]
fn cylinder<R: PacketReal>(o: [R::L; 3], d: [R::L; 3]) -> Spans<R::L> {
    let (zero, one) = (R::splat(R::ZERO), R::splat(R::ONE));
    let (has, s0, s1) = unit_slab::<R>(o[1], d[1]);
    let len = R::lanes_sqrt(d[0] * d[0] + d[2] * d[2]);
    let parallel = R::lanes_eq(len, zero);
    let rr = o[0] * o[0] + o[2] * o[2];
    // Parallel to the axis: inside the side for all t, or never.
    let inside = !R::lanes_gt(rr, one);
    // Else a unit circle against a line of unit direction u in the xz-plane.
    let (ux, uz) = (d[0] / len, d[2] / len);
    let b = -(o[0] * ux + o[2] * uz);
    let (gx, gz) = (o[0] + ux * b, o[2] + uz * b);
    let disc = one - (gx * gx + gz * gz);
    let meets = !R::lanes_lt(disc, zero);
    let sq = R::lanes_sqrt(disc);
    let q = R::select(R::lanes_lt(b, zero), b - sq, b + sq);
    let fl = R::lanes_sqrt(rr);
    let c = (fl - one) * (fl + one);
    let tangent = R::lanes_eq(q, zero);
    let (a, z) = (R::select(tangent, zero, c / q), R::select(tangent, zero, q));
    let swap = R::lanes_gt(a, z);
    let (a, z) = (R::select(swap, z, a) / len, R::select(swap, a, z) / len);
    let t0 = R::select(parallel, s0, R::select(R::lanes_gt(a, s0), a, s0));
    let t1 = R::select(parallel, s1, R::select(R::lanes_lt(z, s1), z, s1));
    let side = pick(parallel, inside, meets);
    (has & side & R::lanes_le(t0, t1), t0, t1)
}

/// `cone::cone_span_with`'s distances in lanes: the line inside the solid cone's lower nappe by
/// its quadratic (each case a select, the roots polished by one Newton step), within the slab.
#[inline(always)]
fn cone<R: PacketReal>(o: [R::L; 3], d: [R::L; 3]) -> Spans<R::L> {
    let s = R::splat;
    let (zero, one, two, half, inf) = (s(R::ZERO), s(R::ONE), s(R::of(2.0)), s(R::of(0.5)), s(R::INFINITY));
    let (has, s0, s1) = unit_slab::<R>(o[1], d[1]);
    let w = one - o[1];
    let a = d[0] * d[0] + d[2] * d[2] - d[1] * d[1];
    let b = two * (o[0] * d[0] + o[2] * d[2] + w * d[1]);
    let c = o[0] * o[0] + o[2] * o[2] - w * w;
    let lower = |t: R::L| R::lanes_le(o[1] + d[1] * t, one);
    // a == 0: a line crossing the cone once (or never, b == 0).
    let b_zero = R::lanes_eq(b, zero);
    let b_pos = R::lanes_gt(b, zero);
    let tl = -c / b;
    let line_has = pick(b_zero, R::lanes_le(c, zero), Vmask::splat(true));
    let line0 = R::select(b_zero | b_pos, -inf, tl);
    let line1 = R::select(b_zero, inf, R::select(b_pos, tl, inf));
    // a != 0: the quadratic's roots.
    let disc = b * b - s(R::of(4.0)) * a * c;
    let none_cross = R::lanes_lt(disc, zero);
    let a_pos = R::lanes_gt(a, zero);
    let sq = R::lanes_sqrt(disc);
    let q = R::select(R::lanes_lt(b, zero), -(b - sq) * half, -(b + sq) * half);
    let polish = |t: R::L| {
        let (px, py, pz) = (o[0] + d[0] * t, o[1] + d[1] * t, o[2] + d[2] * t);
        let f = px * px + pz * pz - (one - py) * (one - py);
        let df = two * (px * d[0] + pz * d[2] + (one - py) * d[1]);
        R::select(!R::lanes_eq(df, zero) & R::lanes_finite(f), t - f / df, t)
    };
    let (r0, r1) = (polish(q / a), polish(R::select(R::lanes_eq(q, zero), zero, c / q)));
    let swap = R::lanes_gt(r0, r1);
    let (r0, r1) = (R::select(swap, r1, r0), R::select(swap, r0, r1));
    // `t.abs().max(1)`: one where |t| is not above it (NaN included).
    let far = |t: R::L| {
        let m = R::lanes_abs(t);
        R::select(R::lanes_gt(m, one), m, one)
    };
    let segment = lower(half * (r0 + r1));
    let before = lower(r0 - far(r0));
    let after = lower(r1 + far(r1));
    let roots_has = pick(a_pos, segment, before | after);
    let roots0 = R::select(a_pos, r0, R::select(before, -inf, r1));
    let roots1 = R::select(a_pos, r1, R::select(before, r0, inf));
    // No crossing: all inside the double cone (a < 0) or all outside.
    let quad_has = pick(none_cross, !a_pos, roots_has);
    let quad0 = R::select(none_cross, -inf, roots0);
    let quad1 = R::select(none_cross, inf, roots1);
    let a_zero = R::lanes_eq(a, zero);
    let in_has = pick(a_zero, line_has, quad_has);
    let (q0, q1) = (R::select(a_zero, line0, quad0), R::select(a_zero, line1, quad1));
    let t0 = R::select(R::lanes_gt(q0, s0), q0, s0);
    let t1 = R::select(R::lanes_lt(q1, s1), q1, s1);
    (has & in_has & R::lanes_le(t0, t1), t0, t1)
}
