//! The hierarchy in a precision: nodes of [`WIDTH`] children whose boxes are stored as structure
//! of arrays (one slab test of all children is one pass over eight lanes, which LLVM turns into
//! vector instructions), and the two traversals a ray needs: the nearest hit, and any hit.
//!
//! **Conservative by construction**, so that the hierarchy changes no result of the exhaustive
//! search: every object's box is padded by [`PAD_ULPS`] ulps of the larger of its parameters'
//! magnitude and its box's (what its computed hits' rounding error is a few ulps of), and each
//! slab interval is widened by [`WIDEN_ULPS`] ulps of the distances and of the ray origin's
//! magnitude (what the slab test's own rounding error and the hit distances' are a few ulps
//! of). A box is skipped only when the ray's whole interval in it lies beyond the best hit so
//! far, or outside `tmin..tmax`: a computed hit a few ulps outside the true box is still found.

use super::build::{Bounds, Child, MAX_DEPTH, Topology, WIDTH};
use crate::geom::Ray;
use crate::geom::polygon::projection_axes;
use crate::math::{Real, V3};
use core::ops::{Add, Div, Mul, Neg, Sub};
use multic::Vmask;

/// Object boxes grow by this many ulps (of the precision) of their magnitude.
pub const PAD_ULPS: f64 = 64.0;
/// Slab intervals grow by this many ulps of their distances and the ray origin's magnitude.
pub const WIDEN_ULPS: f64 = 64.0;
/// Slots of a traversal stack kept in the stack frame; deeper entries spill to the heap (only
/// for trees far deeper than a balanced tree of the object count).
const INLINE_STACK: usize = 40;

/// The padded box of an object in precision `R`: `b` is its exact (f64) box and `scale` the
/// magnitude of its parameters.
pub fn padded<R: Real>(b: Bounds, scale: f64) -> Bounds {
    let mag = b.lo.iter().chain(&b.hi).fold(scale.abs(), |m, v| if v.abs() > m { v.abs() } else { m });
    let pad = PAD_ULPS * R::EPSILON.f64() * mag.max(1e-30);
    Bounds { lo: b.lo.map(|v| v - pad), hi: b.hi.map(|v| v + pad) }
}

/// One node: its children's boxes by axis and lane, and what each child is.
#[derive(Clone, Debug)]
struct Node<R> {
    lo: [[R; WIDTH]; 3],
    hi: [[R; WIDTH]; 3],
    /// An inner child's node index, or a leaf's first position in `order`.
    link: [u32; WIDTH],
    /// 0 for an inner child (or an empty slot, whose box is empty), else the leaf's size.
    count: [u32; WIDTH],
}

/// A wide bounding volume hierarchy over objects' boxes, in precision `R`.
#[derive(Clone, Debug)]
pub struct Wide<R> {
    nodes: Vec<Node<R>>,
    order: Vec<u32>,
}

/// A stack entry: a child to visit and where the ray enters its box.
#[derive(Clone, Copy)]
struct Entry<R> {
    near: R,
    link: u32,
    count: u32,
}

/// A traversal stack of `E`s: [`INLINE_STACK`] entries in place, the rest (rarely any) on the
/// heap. (The packets' traversals once kept a bound's worth in place, `WIDTH * MAX_DEPTH`
/// entries zeroed for every packet: 5% of an SPD mount render went to that `memset`.)
struct Stack<E> {
    inline: [E; INLINE_STACK],
    len: usize,
    spill: Vec<E>,
}

impl<E: Copy> Stack<E> {
    /// An empty stack (`fill` only fills the slots not yet pushed).
    fn new(fill: E) -> Self {
        Stack { inline: [fill; INLINE_STACK], len: 0, spill: Vec::new() }
    }
    #[inline]
    fn push(&mut self, e: E) {
        if self.len < INLINE_STACK {
            self.inline[self.len] = e;
            self.len += 1;
        } else {
            self.spill.push(e);
        }
    }
    #[inline]
    fn pop(&mut self) -> Option<E> {
        if let Some(e) = self.spill.pop() {
            return Some(e);
        }
        if self.len == 0 {
            return None;
        }
        self.len -= 1;
        Some(self.inline[self.len])
    }
}

/// What one ray brings to every box test: its origin, reciprocal direction, near planes and
/// widening.
#[derive(Clone, Copy, Debug)]
pub struct RayBoxes<R> {
    o: [R; 3],
    inv: [R; 3],
    /// Per axis, whether the near plane is the low one (direction not negative).
    lo_near: [bool; 3],
    /// `1 - c` and `1 + c` for the widening `c`, and `c` times the origin's magnitude.
    shrink: R,
    grow: R,
    slack: R,
}

impl<R: Real> RayBoxes<R> {
    /// The ray's terms.
    pub fn new(ray: &Ray<R>) -> Self {
        // A zero component becomes a huge finite reciprocal: the slab test stays free of
        // 0 * inf, and a ray parallel to a slab is inside it or not by its origin, as it should.
        let huge = Self::huge();
        let rcp = |d: R| if d == R::ZERO { huge } else { R::ONE / d };
        let c = Self::widen();
        RayBoxes {
            o: [ray.o.x, ray.o.y, ray.o.z],
            inv: [rcp(ray.d.x), rcp(ray.d.y), rcp(ray.d.z)],
            lo_near: [ray.d.x >= R::ZERO, ray.d.y >= R::ZERO, ray.d.z >= R::ZERO],
            shrink: R::ONE - c,
            grow: R::ONE + c,
            slack: c * ray.o.max_abs(),
        }
    }

    /// The widening's terms `(1 - c, 1 + c, c |o|)`, which depend only on the origin (the SIMD
    /// phase's clip of rays from the eye repeats them).
    pub fn widening(&self) -> (R, R, R) {
        (self.shrink, self.grow, self.slack)
    }

    /// The widening `c` of every ray's intervals: `WIDEN_ULPS` (64) ulps of the precision.
    pub fn widen() -> R {
        R::of(WIDEN_ULPS) * R::EPSILON
    }

    /// What stands in for the reciprocal of a zero direction component.
    pub fn huge() -> R {
        R::of(if R::EPSILON.f64() < 1e-10 { 1e300 } else { 1e30 })
    }

    /// The widened interval `(near, far)` of the ray inside the box `lo..hi`: the same
    /// arithmetic, operation for operation, as the node test's for one child, so that a box
    /// holding another gets an interval holding the other's.
    #[inline]
    pub fn interval(&self, lo: [R; 3], hi: [R; 3]) -> (R, R) {
        let (mut near, mut far) = (R::ZERO, R::ZERO);
        for k in 0..3 {
            let (np, fp) = if self.lo_near[k] { (lo[k], hi[k]) } else { (hi[k], lo[k]) };
            let a = (np - self.o[k]) * self.inv[k];
            let b = (fp - self.o[k]) * self.inv[k];
            if k == 0 {
                near = a;
                far = b;
            } else {
                near = if a > near { a } else { near };
                far = if b < far { b } else { far };
            }
        }
        (near * self.shrink - self.slack, far * self.grow + self.slack)
    }

    /// The widened entry distance into each child's box, and a mask of the children whose
    /// interval meets `tmin..=tmax`.
    #[inline]
    fn test(&self, n: &Node<R>, tmin: R, tmax: R) -> ([R; WIDTH], u32) {
        let mut near = [R::ZERO; WIDTH];
        let mut far = [R::ZERO; WIDTH];
        for k in 0..3 {
            let (np, fp) = if self.lo_near[k] { (&n.lo[k], &n.hi[k]) } else { (&n.hi[k], &n.lo[k]) };
            let (o, inv) = (self.o[k], self.inv[k]);
            for i in 0..WIDTH {
                let a = (np[i] - o) * inv;
                let b = (fp[i] - o) * inv;
                if k == 0 {
                    near[i] = a;
                    far[i] = b;
                } else {
                    near[i] = if a > near[i] { a } else { near[i] };
                    far[i] = if b < far[i] { b } else { far[i] };
                }
            }
        }
        let mut mask = 0u32;
        for i in 0..WIDTH {
            // Entry distances below zero need no widening (they are below tmin already).
            let lo = near[i] * self.shrink - self.slack;
            let hi = far[i] * self.grow + self.slack;
            near[i] = lo;
            let a = if lo > tmin { lo } else { tmin };
            let b = if hi < tmax { hi } else { tmax };
            mask |= u32::from(a <= b) << i;
        }
        (near, mask)
    }
}

/// The most rays a packet holds (`Wide::any_packet`): one register of lanes.
pub const PACKET: usize = multic::LANES;

/// The mask of a packet's first `n` lanes.
#[inline]
pub(super) fn lanes_of(n: usize) -> u32 {
    if n >= 32 { u32::MAX } else { (1u32 << n) - 1 }
}

/// `V3::dot` lane by lane (the same fused multiply-adds, in the same order).
#[inline(always)]
fn lanes_dot<R: PacketReal>(a: [R::L; 3], b: [R::L; 3]) -> R::L {
    R::lanes_mul_add(a[0], b[0], R::lanes_mul_add(a[1], b[1], a[2] * b[2]))
}

/// A precision whose packets of rays go through the hierarchy in lanes: multic's lane type of
/// it and the few lane operations a box test takes (each the scalar one, lane by lane, bit for
/// bit: multic tests that).
pub trait PacketReal: Real {
    /// [`PACKET`] values of the precision.
    type L: Copy
        + Add<Output = Self::L>
        + Sub<Output = Self::L>
        + Mul<Output = Self::L>
        + Div<Output = Self::L>
        + Neg<Output = Self::L>;
    /// Whether packets pay in this precision (measured: not in f64, whose lanes take two
    /// registers; there each ray goes alone).
    const PACKETS: bool;
    /// Lane-wise `a * b + c`, one rounding.
    fn lanes_mul_add(a: Self::L, b: Self::L, c: Self::L) -> Self::L;
    /// Lane-wise square root.
    fn lanes_sqrt(a: Self::L) -> Self::L;
    /// Lane-wise absolute value.
    fn lanes_abs(a: Self::L) -> Self::L;
    /// The lanes as an array.
    fn to_lanes(a: Self::L) -> [Self; PACKET];
    /// Lanes neither infinite nor NaN.
    fn lanes_finite(a: Self::L) -> Vmask;
    /// Every lane `x`.
    fn splat(x: Self) -> Self::L;
    /// The lanes `a`.
    fn lanes(a: [Self; PACKET]) -> Self::L;
    /// Lane-wise `a > b`.
    fn lanes_gt(a: Self::L, b: Self::L) -> Vmask;
    /// Lane-wise `a < b`.
    fn lanes_lt(a: Self::L, b: Self::L) -> Vmask;
    /// Lane-wise `a <= b`.
    fn lanes_le(a: Self::L, b: Self::L) -> Vmask;
    /// Lane-wise `a >= b`.
    fn lanes_ge(a: Self::L, b: Self::L) -> Vmask;
    /// Lane-wise `a == b`.
    fn lanes_eq(a: Self::L, b: Self::L) -> Vmask;
    /// Lane-wise `if m { a } else { b }`.
    fn select(m: Vmask, a: Self::L, b: Self::L) -> Self::L;
}

macro_rules! packet_real {
    (@compare $v:ty, $($name:ident $op:ident),*) => {$(
        #[inline(always)]
        fn $name(a: $v, b: $v) -> Vmask {
            a.$op(b)
        }
    )*};
    ($f:ty, $v:ty, $packets:expr) => {
        impl PacketReal for $f {
            type L = $v;
            const PACKETS: bool = $packets;
            #[inline(always)]
            fn lanes_mul_add(a: $v, b: $v, c: $v) -> $v {
                a.mul_add(b, c)
            }
            #[inline(always)]
            fn lanes_sqrt(a: $v) -> $v {
                a.sqrt()
            }
            #[inline(always)]
            fn lanes_abs(a: $v) -> $v {
                a.abs()
            }
            #[inline(always)]
            fn to_lanes(a: $v) -> [$f; PACKET] {
                multic::Lane::to_array(a)
            }
            #[inline(always)]
            fn lanes_finite(a: $v) -> Vmask {
                a.is_finite()
            }
            #[inline(always)]
            fn splat(x: $f) -> $v {
                <$v>::splat(x)
            }
            #[inline(always)]
            fn lanes(a: [$f; PACKET]) -> $v {
                <$v>::from_array(a)
            }
            packet_real!(@compare $v, lanes_gt gt, lanes_lt lt, lanes_le le, lanes_ge ge, lanes_eq eq);
            #[inline(always)]
            fn select(m: Vmask, a: $v, b: $v) -> $v {
                <$v>::select(m, a, b)
            }
        }
    };
}
packet_real!(f32, multic::Vf32, true);
packet_real!(f64, multic::Vf64, false);

/// Up to [`PACKET`] rays' box-test terms in lanes, lane `j` being ray `j`'s [`RayBoxes`] (the
/// same values: a packet's box test is each of its rays' own).
#[derive(Clone, Copy, Debug)]
pub struct PacketBoxes<R: PacketReal> {
    o: [R::L; 3],
    d: [R::L; 3],
    inv: [R::L; 3],
    lo_near: [Vmask; 3],
    slack: R::L,
    tmin: R::L,
    tmax: R::L,
    shrink: R::L,
    grow: R::L,
    /// Rays present.
    len: usize,
}

impl<R: PacketReal> PacketBoxes<R> {
    /// The packet of `rays` (at most [`PACKET`]), each searched within `tmin..=tmax`: each lane
    /// [`RayBoxes::new`]'s terms of its ray (the reciprocals divided in lanes, which rounds as
    /// one division at a time does).
    #[inline]
    pub fn new(rays: &[(Ray<R>, R, R)]) -> Self {
        assert!(rays.len() <= PACKET, "a packet holds at most {PACKET} rays");
        let c = RayBoxes::<R>::widen();
        // Per lane: origin, direction, widening slack; absent lanes an empty interval, so they
        // meet no box.
        let mut v = [[R::ZERO; PACKET]; 7];
        let (mut tmin, mut tmax) = ([R::INFINITY; PACKET], [-R::INFINITY; PACKET]);
        for (j, (ray, t0, t1)) in rays.iter().enumerate() {
            for (k, x) in [ray.o.x, ray.o.y, ray.o.z, ray.d.x, ray.d.y, ray.d.z, c * ray.o.max_abs()]
                .into_iter()
                .enumerate()
            {
                v[k][j] = x;
            }
            (tmin[j], tmax[j]) = (*t0, *t1);
        }
        let o = [R::lanes(v[0]), R::lanes(v[1]), R::lanes(v[2])];
        let d = [R::lanes(v[3]), R::lanes(v[4]), R::lanes(v[5])];
        let (zero, one, huge) = (R::splat(R::ZERO), R::splat(R::ONE), R::splat(RayBoxes::<R>::huge()));
        PacketBoxes {
            o,
            d,
            inv: d.map(|d| R::select(R::lanes_eq(d, zero), huge, one / d)),
            lo_near: d.map(|d| R::lanes_ge(d, zero)),
            slack: R::lanes(v[6]),
            tmin: R::lanes(tmin),
            tmax: R::lanes(tmax),
            shrink: R::splat(R::ONE - c),
            grow: R::splat(R::ONE + c),
            len: rays.len(),
        }
    }

    /// The rays (of `active`) whose widened interval in child `i`'s box meets their
    /// `tmin..=tmax`: per lane, [`RayBoxes::test`]'s arithmetic, operation for operation.
    #[inline(always)]
    fn test(&self, n: &Node<R>, i: usize, active: u32) -> u32 {
        self.test_within(n, i, active, self.tmax).0
    }

    /// [`PacketBoxes::test`] against `tmax` instead of the rays' own (a nearest-hit search's
    /// best distances so far), with the widened entry distances.
    #[inline(always)]
    fn test_within(&self, n: &Node<R>, i: usize, active: u32, tmax: R::L) -> (u32, R::L) {
        // (Each corner read from the node in place: `n.lo.map(..)` copied the node's boxes to the
        // stack for every child.)
        let corner = |c: &[[R; WIDTH]; 3]| [c[0][i], c[1][i], c[2][i]];
        let (lo, hi) = self.interval(corner(&n.lo), corner(&n.hi));
        let a = R::select(R::lanes_gt(lo, self.tmin), lo, self.tmin);
        let b = R::select(R::lanes_lt(hi, tmax), hi, tmax);
        (R::lanes_le(a, b).bitmask() & active, lo)
    }

    /// Per lane, [`RayBoxes::interval`]: the widened interval `(near, far)` of the ray inside
    /// the box `lo..hi`, operation for operation.
    #[inline(always)]
    pub(super) fn interval(&self, lo: [R; 3], hi: [R; 3]) -> (R::L, R::L) {
        let (mut near, mut far) = (R::splat(R::ZERO), R::splat(R::ZERO));
        for k in 0..3 {
            let (lo, hi) = (R::splat(lo[k]), R::splat(hi[k]));
            let np = R::select(self.lo_near[k], lo, hi);
            let fp = R::select(self.lo_near[k], hi, lo);
            let a = (np - self.o[k]) * self.inv[k];
            let b = (fp - self.o[k]) * self.inv[k];
            if k == 0 {
                (near, far) = (a, b);
            } else {
                near = R::select(R::lanes_gt(a, near), a, near);
                far = R::select(R::lanes_lt(b, far), b, far);
            }
        }
        (near * self.shrink - self.slack, far * self.grow + self.slack)
    }

    /// The rays' origins and directions, and the distances their searches start from.
    #[inline(always)]
    pub(super) fn rays(&self) -> ([R::L; 3], [R::L; 3], R::L) {
        (self.o, self.d, self.tmin)
    }

    /// Per lane, the sphere `c`, `r`'s first root beyond the ray's `tmin` (`geom::sphere_roots`
    /// and `csg::first_boundary`, operation for operation), and the lanes that have one.
    #[inline(always)]
    pub fn sphere_first(&self, c: V3<R>, r: R) -> (Vmask, R::L) {
        let (o, d) = (self.o, self.d);
        let f = [o[0] - R::splat(c.x), o[1] - R::splat(c.y), o[2] - R::splat(c.z)];
        let b = -lanes_dot::<R>(f, d);
        let g = [f[0] + d[0] * b, f[1] + d[1] * b, f[2] + d[2] * b];
        let disc = R::splat(r * r) - lanes_dot::<R>(g, g);
        let zero = R::splat(R::ZERO);
        let meets = !R::lanes_lt(disc, zero);
        let sq = R::lanes_sqrt(disc);
        let q = R::select(R::lanes_lt(b, zero), b - sq, b + sq);
        let fl = R::lanes_sqrt(lanes_dot::<R>(f, f));
        let rr = R::splat(r);
        let cc = (fl - rr) * (fl + rr);
        let tangent = R::lanes_eq(q, zero);
        let (a, z) = (cc / q, q);
        let ordered = R::lanes_le(a, z);
        let t0 = R::select(tangent, zero, R::select(ordered, a, z));
        let t1 = R::select(tangent, zero, R::select(ordered, z, a));
        let beyond = |t: R::L| R::lanes_gt(t, self.tmin) & R::lanes_finite(t);
        let (b0, b1) = (beyond(t0), beyond(t1));
        (meets & (b0 | b1), R::select(b0, t0, t1))
    }

    /// Per lane, where the ray crosses the polygon `verts` (normal `n`) beyond its `tmin`
    /// (`geom::polygon::polygon_hit`'s plane distance and crossing-number test, operation for
    /// operation), and the lanes that do.
    #[inline]
    pub fn polygon_first(&self, verts: &[V3<R>], n: V3<R>) -> (Vmask, R::L) {
        let zero = R::splat(R::ZERO);
        if verts.len() < 3 {
            return (Vmask::from_bitmask(0), zero);
        }
        let (o, d) = (self.o, self.d);
        let sn = [R::splat(n.x), R::splat(n.y), R::splat(n.z)];
        let dn = lanes_dot::<R>(sn, d);
        let v0 = verts[0];
        let t =
            lanes_dot::<R>(sn, [R::splat(v0.x) - o[0], R::splat(v0.y) - o[1], R::splat(v0.z) - o[2]]) / dn;
        let ahead = !R::lanes_eq(dn, zero) & R::lanes_finite(t) & R::lanes_gt(t, self.tmin);
        if ahead.bitmask() == 0 {
            return (ahead, t);
        }
        let p = [o[0] + d[0] * t, o[1] + d[1] * t, o[2] + d[2] * t];
        let (ax, ay) = projection_axes(n);
        let (px, py) = (p[ax], p[ay]);
        let mut inside = Vmask::from_bitmask(0);
        let mut j = verts.len() - 1;
        for i in 0..verts.len() {
            let (xi, yi, xj, yj) = (verts[i].get(ax), verts[i].get(ay), verts[j].get(ax), verts[j].get(ay));
            let crosses = R::lanes_gt(R::splat(yi), py) ^ R::lanes_gt(R::splat(yj), py);
            let x = R::splat(xj - xi) * (py - R::splat(yi)) / R::splat(yj - yi) + R::splat(xi);
            inside ^= crosses & R::lanes_lt(px, x);
            j = i;
        }
        (ahead & inside, t)
    }

    /// The rays (of `active`) whose first hit `(has, t)` (from [`PacketBoxes::sphere_first`] or
    /// [`PacketBoxes::polygon_first`]) lies below their `tmax`: the rays it blocks.
    #[inline(always)]
    pub fn blocked_by(&self, (has, t): (Vmask, R::L), active: u32) -> u32 {
        (has & R::lanes_lt(t, self.tmax)).bitmask() & active
    }
}

impl<R: Real> Wide<R> {
    /// The wide tree with its boxes rounded to `R` (each box holds its f64 original: a
    /// rounding outward of at most half an ulp is within the objects' padding).
    pub fn new(t: &Topology) -> Wide<R> {
        let nodes = t
            .nodes
            .iter()
            .map(|slots| {
                let mut n = Node {
                    lo: [[R::INFINITY; WIDTH]; 3],
                    hi: [[-R::INFINITY; WIDTH]; 3],
                    link: [0; WIDTH],
                    count: [0; WIDTH],
                };
                for (i, c) in slots.iter().enumerate() {
                    let b = match *c {
                        Child::Empty => continue,
                        Child::Leaf { bounds, first, count } => {
                            (n.link[i], n.count[i]) = (first, count);
                            bounds
                        }
                        Child::Node { bounds, index } => {
                            n.link[i] = index;
                            bounds
                        }
                    };
                    for k in 0..3 {
                        n.lo[k][i] = R::of(b.lo[k]);
                        n.hi[k][i] = R::of(b.hi[k]);
                    }
                }
                n
            })
            .collect();
        debug_assert!(t.nodes.len() < u32::MAX as usize && MAX_DEPTH * WIDTH < 1 << 16);
        Wide { nodes, order: t.order.clone() }
    }

    /// How many nodes there are.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Bytes the nodes and the object order take.
    pub fn bytes(&self) -> usize {
        self.nodes.len() * size_of::<Node<R>>() + self.order.len() * 4
    }

    /// The nearest of `hit(object)` over the objects whose boxes the ray meets within
    /// `tmin..=best`, `best` being the distance to beat (with its object, for ties: on equal
    /// distances the lower index wins, as in scene order). Returns the improved best.
    #[inline]
    pub fn nearest<H>(
        &self,
        rb: &RayBoxes<R>,
        tmin: R,
        best: Option<(R, u32, H)>,
        hit: impl FnMut(u32) -> Option<(R, H)>,
    ) -> Option<(R, u32, H)> {
        self.nearest_below((0, 0), rb, tmin, best, hit)
    }

    /// [`Wide::nearest`] over the subtree (or leaf) `(link, count)` alone.
    #[inline]
    fn nearest_below<H>(
        &self,
        (link, count): (u32, u32),
        rb: &RayBoxes<R>,
        tmin: R,
        mut best: Option<(R, u32, H)>,
        mut hit: impl FnMut(u32) -> Option<(R, H)>,
    ) -> Option<(R, u32, H)> {
        let mut stack = Stack::new(Entry { near: R::ZERO, link: 0, count: 0 });
        stack.push(Entry { near: tmin, link, count });
        while let Some(e) = stack.pop() {
            let bound = best.as_ref().map_or(R::INFINITY, |b| b.0);
            if e.near > bound {
                continue;
            }
            if e.count > 0 {
                for &object in &self.order[e.link as usize..(e.link + e.count) as usize] {
                    if let Some((t, h)) = hit(object)
                        && best.as_ref().is_none_or(|b| t < b.0 || (t == b.0 && object < b.1))
                    {
                        best = Some((t, object, h));
                    }
                }
                continue;
            }
            let node = &self.nodes[e.link as usize];
            let (near, mut mask) = rb.test(node, tmin, bound);
            // Push the children far to near, so the nearest is visited first.
            let mut kids = [(R::ZERO, 0usize); WIDTH];
            let mut k = 0;
            while mask != 0 {
                let i = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let mut j = k;
                while j > 0 && kids[j - 1].0 < near[i] {
                    kids[j] = kids[j - 1];
                    j -= 1;
                }
                kids[j] = (near[i], i);
                k += 1;
            }
            for &(near, i) in &kids[..k] {
                stack.push(Entry { near, link: node.link[i], count: node.count[i] });
            }
        }
        best
    }

    /// Appends to `out` every object whose box `keep(lo, hi)` accepts, descending only into
    /// nodes whose boxes it accepts (a conservative query: `keep` must accept every box that holds
    /// an accepted one).
    pub fn collect(&self, keep: impl Fn([R; 3], [R; 3]) -> bool, out: &mut Vec<u32>) {
        let mut stack = vec![0u32];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            for i in 0..WIDTH {
                let lo = [node.lo[0][i], node.lo[1][i], node.lo[2][i]];
                let hi = [node.hi[0][i], node.hi[1][i], node.hi[2][i]];
                // An empty slot's box is inside out.
                if lo[0] > hi[0] || !keep(lo, hi) {
                    continue;
                }
                let (link, count) = (node.link[i], node.count[i]);
                if count == 0 {
                    stack.push(link);
                } else {
                    out.extend_from_slice(&self.order[link as usize..(link + count) as usize]);
                }
            }
        }
    }

    /// An object whose box the ray meets within `tmin..=tmax` and for which `hit(object)` holds,
    /// if there is one (the first found).
    #[inline]
    pub fn any(&self, rb: &RayBoxes<R>, tmin: R, tmax: R, hit: impl FnMut(u32) -> bool) -> Option<u32> {
        self.any_below((0, 0), rb, tmin, tmax, hit)
    }

    /// [`Wide::any`] over the subtree (or leaf) `(link, count)` alone.
    #[inline]
    fn any_below(
        &self,
        (link, count): (u32, u32),
        rb: &RayBoxes<R>,
        tmin: R,
        tmax: R,
        mut hit: impl FnMut(u32) -> bool,
    ) -> Option<u32> {
        let mut stack = Stack::new(Entry { near: R::ZERO, link: 0, count: 0 });
        stack.push(Entry { near: tmin, link, count });
        while let Some(e) = stack.pop() {
            if e.count > 0 {
                let leaf = &self.order[e.link as usize..(e.link + e.count) as usize];
                if let Some(&o) = leaf.iter().find(|&&o| hit(o)) {
                    return Some(o);
                }
                continue;
            }
            let node = &self.nodes[e.link as usize];
            let (_, mut mask) = rb.test(node, tmin, tmax);
            while mask != 0 {
                let i = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                stack.push(Entry { near: R::ZERO, link: node.link[i], count: node.count[i] });
            }
        }
        None
    }
}

impl<R: PacketReal> Wide<R> {
    /// [`Wide::any`] for a packet of rays together: `hit(object, j)` says whether the object
    /// blocks ray `j`; each ray of `active` still unblocked is tested against every object whose
    /// box it meets (by its own interval, as [`Wide::any`] would), until it is blocked. Returns
    /// the rays blocked, with an object that blocked one of them. `hit_lanes(object, rays)`
    /// may answer for all of `rays` at once (a mask of those blocked), or `None` to have them
    /// asked one by one. A node is visited once for
    /// all the rays that meet it, and each of its children's boxes is one test over the lanes;
    /// at a node met by [`SOLO_RAYS`] rays or fewer, each goes on alone, by its own terms
    /// `boxes(j)` (ray `j`'s [`RayBoxes`]).
    #[inline]
    pub fn any_packet(
        &self,
        p: &PacketBoxes<R>,
        mut active: u32,
        mut hit_lanes: impl FnMut(u32, u32) -> Option<u32>,
        mut hit: impl FnMut(u32, usize) -> bool,
        boxes: impl Fn(usize) -> RayBoxes<R>,
    ) -> (u32, Option<u32>) {
        active &= lanes_of(p.len);
        let (tmins, tmaxs) = (R::to_lanes(p.tmin), R::to_lanes(p.tmax));
        let (mut blocked, mut by) = (0u32, None);
        // Entries: (link, count, rays that met its box).
        let mut stack = Stack::new((0u32, 0u32, 0u32));
        stack.push((0, 0, active));
        while let Some((link, count, rays)) = stack.pop() {
            let mut rays = rays & active;
            if rays == 0 {
                continue;
            }
            if count == 0 && rays.count_ones() <= SOLO_RAYS {
                // Too few rays left together for a packet's node tests to pay: each goes on
                // down this subtree alone.
                let mut m = rays;
                while m != 0 {
                    let j = m.trailing_zeros() as usize;
                    m &= m - 1;
                    if let Some(o) =
                        self.any_below((link, count), &boxes(j), tmins[j], tmaxs[j], |o| hit(o, j))
                    {
                        blocked |= 1 << j;
                        by = Some(o);
                    }
                }
                active &= !blocked;
                if active == 0 {
                    break;
                }
                continue;
            }
            if count > 0 {
                for &o in &self.order[link as usize..(link + count) as usize] {
                    if let Some(m) = hit_lanes(o, rays) {
                        if m != 0 {
                            blocked |= m;
                            by = Some(o);
                        }
                    } else {
                        let mut m = rays;
                        while m != 0 {
                            let j = m.trailing_zeros() as usize;
                            m &= m - 1;
                            if hit(o, j) {
                                blocked |= 1 << j;
                                by = Some(o);
                            }
                        }
                    }
                    rays &= !blocked;
                    if rays == 0 {
                        break;
                    }
                }
                active &= !blocked;
                if active == 0 {
                    break;
                }
                continue;
            }
            let node = &self.nodes[link as usize];
            for i in 0..WIDTH {
                // An empty slot's box is inside out: no ray meets it.
                let m = p.test(node, i, rays);
                if m != 0 {
                    stack.push((node.link[i], node.count[i], m));
                }
            }
        }
        (blocked, by)
    }
}

/// The fewest rays a packet keeps together at a node: with this many or fewer left, each goes
/// on down the subtree alone ([`Wide::nearest`]'s and [`Wide::any`]'s traversal, one ray's
/// eight child boxes a vector test), since a packet's node test costs the same for one ray as
/// for sixteen. Measured (AVX-512, 16 lanes; one thread, the heterogeneous technique's waves,
/// SPD balls 4 at 512 x 512, four interleaved runs): shadow rays 71 -> 65.5 ms, nearest-hit rays
/// 57 -> 51 with 1 or 2; 3 and more were slower than 2 on the terrain scene (BENCHMARKS.md).
const SOLO_RAYS: u32 = 2;

/// What a nearest-hit search in packets keeps per ray: its best hit so far.
pub type Best<R, H> = [Option<(R, u32, H)>; PACKET];

impl<R: PacketReal> Wide<R> {
    /// [`Wide::nearest`] for a packet of rays together: for each ray of `active`, the nearest of
    /// its hits over the objects whose boxes it meets within `tmin..=best`, improving `best`
    /// (ties to the lower index). `in_lanes(object)` may answer for every ray at once (which
    /// lanes hit it, where, and what gives the normal), or `None` to have the rays asked one by
    /// one, `hit(object, j)`. As in [`Wide::any_packet`], few rays at a node go on alone
    /// (`boxes(j)`: ray `j`'s terms).
    #[inline]
    pub fn nearest_packet<H: Copy>(
        &self,
        p: &PacketBoxes<R>,
        active: u32,
        best: &mut Best<R, H>,
        mut in_lanes: impl FnMut(u32) -> Option<(Vmask, R::L, H)>,
        mut hit: impl FnMut(u32, usize) -> Option<(R, H)>,
        boxes: impl Fn(usize) -> RayBoxes<R>,
    ) {
        let active = active & lanes_of(p.len);
        let tmins = R::to_lanes(p.tmin);
        let bound =
            |best: &Best<R, H>| R::lanes(core::array::from_fn(|j| best[j].map_or(R::INFINITY, |b| b.0)));
        let mut tmax = bound(best);
        let better = |t: R, o: u32, b: &Option<(R, u32, H)>| {
            b.as_ref().is_none_or(|b| t < b.0 || (t == b.0 && o < b.1))
        };
        let mut stack = Stack::new((0u32, 0u32, 0u32));
        stack.push((0, 0, active));
        while let Some((link, count, rays)) = stack.pop() {
            if count == 0 && rays.count_ones() <= SOLO_RAYS {
                let mut m = rays;
                while m != 0 {
                    let j = m.trailing_zeros() as usize;
                    m &= m - 1;
                    best[j] = self.nearest_below((link, count), &boxes(j), tmins[j], best[j], |o| hit(o, j));
                }
                tmax = bound(best);
                continue;
            }
            if count > 0 {
                for &o in &self.order[link as usize..(link + count) as usize] {
                    if let Some((has, t, h)) = in_lanes(o) {
                        let mut m = has.bitmask() & rays;
                        if m == 0 {
                            continue;
                        }
                        let ts = R::to_lanes(t);
                        while m != 0 {
                            let j = m.trailing_zeros() as usize;
                            m &= m - 1;
                            if better(ts[j], o, &best[j]) {
                                best[j] = Some((ts[j], o, h));
                            }
                        }
                    } else {
                        let mut m = rays;
                        while m != 0 {
                            let j = m.trailing_zeros() as usize;
                            m &= m - 1;
                            if let Some((t, h)) = hit(o, j)
                                && better(t, o, &best[j])
                            {
                                best[j] = Some((t, o, h));
                            }
                        }
                    }
                }
                tmax = bound(best);
                continue;
            }
            let node = &self.nodes[link as usize];
            // Children nearer (for the packet's first ray) pushed last, so visited first.
            let mut kids = [(R::ZERO, 0usize, 0u32); WIDTH];
            let mut k = 0;
            let lead = rays.trailing_zeros() as usize;
            for i in 0..WIDTH {
                let (m, near) = p.test_within(node, i, rays, tmax);
                if m == 0 {
                    continue;
                }
                let key =
                    R::to_lanes(near)[if m >> lead & 1 != 0 { lead } else { m.trailing_zeros() as usize }];
                let mut j = k;
                while j > 0 && kids[j - 1].0 < key {
                    kids[j] = kids[j - 1];
                    j -= 1;
                }
                kids[j] = (key, i, m);
                k += 1;
            }
            for &(_, i, m) in &kids[..k] {
                stack.push((node.link[i], node.count[i], m));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stack is last in, first out across its spill to the heap, against a `Vec`: pushes
    /// and pops interleaved, deep past the in-place slots and back, more than once.
    #[test]
    fn the_stack_is_last_in_first_out_past_its_slots() {
        let mut stack = Stack::new((0u32, 0u32, 0u32));
        let mut reference = Vec::new();
        let mut next = 0u32;
        // Every fifth push popped at once: up to 2.4x the slots and down to 10 entries, up to 1.85x
        // and down to 14, then empty.
        for (pushes, pops) in
            [(3 * INLINE_STACK, 2 * INLINE_STACK + 6), (2 * INLINE_STACK, INLINE_STACK + 20)]
        {
            for _ in 0..pushes {
                next += 1;
                stack.push((next, next * 7, !next));
                reference.push((next, next * 7, !next));
                if next.is_multiple_of(5) {
                    assert_eq!(stack.pop(), reference.pop());
                }
            }
            for _ in 0..pops {
                let e = reference.pop();
                assert!(e.is_some());
                assert_eq!(stack.pop(), e);
            }
        }
        while let Some(e) = reference.pop() {
            assert_eq!(stack.pop(), Some(e));
        }
        assert_eq!(stack.pop(), None);
    }

    #[test]
    fn padding_grows_with_the_magnitude() {
        let b = Bounds { lo: [1e4, 0.0, 0.0], hi: [1e4 + 1.0, 1.0, 1.0] };
        let p = padded::<f32>(b, 0.0);
        let pad = 64.0 * f32::EPSILON as f64 * (1e4 + 1.0);
        assert_eq!(p.lo[0], 1e4 - pad);
        assert_eq!(p.hi[1], 1.0 + pad);
        // f64 pads by f64 ulps.
        assert!(padded::<f64>(b, 0.0).lo[0] > 1e4 - 1e-9);
    }
}
