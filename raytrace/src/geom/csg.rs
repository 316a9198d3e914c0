//! Constructive solid geometry by span lists along the ray (Roth 1982).
//!
//! A node's spans are the sorted, disjoint intervals of the ray inside it. Union, intersection
//! and difference sweep the boundaries of both operands in order of distance and emit a boundary
//! where the combined inside-ness changes. Boundaries at the same distance are applied together
//! before the state is compared, so coincident faces (a difference cutting exactly at a face,
//! two touching solids) leave no zero-length sliver, and a span that only grazes (entry equal to
//! exit) vanishes the same way in every operation. The subtracted operand's normals are flipped
//! where it bounds the result.

use super::polygon::polygon_hit;
use super::sphere::{sphere_normal, sphere_roots};
use super::{Prim, Ray, Span};
use crate::math::{Affine, Real, V3};

/// A CSG tree over primitives.
#[derive(Clone, Debug, PartialEq)]
pub enum Csg<R> {
    /// A primitive solid.
    Prim(Prim<R>),
    /// Points in either.
    Union(Box<Csg<R>>, Box<Csg<R>>),
    /// Points in both.
    Intersection(Box<Csg<R>>, Box<Csg<R>>),
    /// Points in the first and not the second.
    Difference(Box<Csg<R>>, Box<Csg<R>>),
    /// A flat polygon (not a solid: CSG operations ignore it; it is seen from both sides), as
    /// NFF's `p` gives them. Vertices in order, all in the plane `n . p = k`.
    Polygon {
        /// Vertices, in order.
        verts: Vec<V3<R>>,
        /// Unit normal.
        n: V3<R>,
    },
    /// A solid moved by an affine map (rotations, non-uniform scales, placed cylinders and
    /// cones): rays are taken into the solid's own frame, distances and normals brought back.
    Transform {
        /// The solid, in its own frame.
        solid: Box<Csg<R>>,
        /// World to local.
        to_local: Affine<R>,
        /// Local to world.
        to_world: Affine<R>,
    },
}

#[derive(Clone, Copy)]
enum Op {
    Union,
    Intersection,
    Difference,
}

impl<R: Real> Csg<R> {
    /// The spans of the ray inside this solid, sorted and disjoint, appended to `out`.
    pub fn spans(&self, ray: &Ray<R>, out: &mut Vec<Span<R>>) {
        match self {
            Csg::Prim(p) => out.extend(p.span(ray)),
            Csg::Polygon { verts, n } => out.extend(polygon_hit(ray, verts, *n, -R::INFINITY).map(|t| {
                let nf = facing(*n, ray.d);
                Span { t0: t, t1: t, n0: nf, n1: -nf }
            })),
            Csg::Union(a, b) => combine(a, b, ray, Op::Union, out),
            Csg::Intersection(a, b) => combine(a, b, ray, Op::Intersection, out),
            Csg::Difference(a, b) => combine(a, b, ray, Op::Difference, out),
            Csg::Transform { solid, to_local, .. } => {
                let Some((local, len)) = local_ray(to_local, ray) else { return };
                let start = out.len();
                solid.spans(&local, out);
                for s in &mut out[start..] {
                    *s = to_world_span::<R, true>(to_local, len, s);
                }
            }
        }
    }

    /// Whether the solid has at most one span along any ray with no list to build: a
    /// primitive, moved or not ([`Csg::lone_span`]).
    fn is_lone(&self) -> bool {
        match self {
            Csg::Prim(_) => true,
            Csg::Transform { solid, .. } => solid.is_lone(),
            _ => false,
        }
    }

    /// The one span of a solid that [`Csg::is_lone`], by the arithmetic of [`Csg::spans`]
    /// (bit for bit: the same steps, no list); its normals left zero unless `NORMALS`.
    fn lone_span<const NORMALS: bool>(&self, ray: &Ray<R>) -> Option<Span<R>> {
        match self {
            Csg::Prim(p) if NORMALS => p.span(ray),
            Csg::Prim(p) => p.span_distances(ray),
            Csg::Transform { solid, to_local, .. } => {
                let (local, len) = local_ray(to_local, ray)?;
                solid.lone_span::<NORMALS>(&local).map(|s| to_world_span::<R, NORMALS>(to_local, len, &s))
            }
            _ => unreachable!("lone_span of a solid that is not lone"),
        }
    }

    /// The spans of two lone solids combined by `op` ([`combine`]'s sweep over their four ends,
    /// no lists), each given to `emit` in turn.
    fn lone_pair<const NORMALS: bool>(
        &self,
        a: &Csg<R>,
        b: &Csg<R>,
        ray: &Ray<R>,
        emit: impl FnMut(Span<R>),
    ) {
        let op = match self {
            Csg::Union(..) => Op::Union,
            Csg::Intersection(..) => Op::Intersection,
            _ => Op::Difference,
        };
        let blank = (R::ZERO, false, false, V3::splat(R::ZERO));
        let mut ev = [blank; 4];
        let mut n = 0;
        for (s, from_b) in [(a.lone_span::<NORMALS>(ray), false), (b.lone_span::<NORMALS>(ray), true)] {
            if let Some(s) = s {
                ev[n] = (s.t0, from_b, true, s.n0);
                ev[n + 1] = (s.t1, from_b, false, s.n1);
                n += 2;
            }
        }
        sweep(&mut ev[..n], op, emit);
    }

    /// The first boundary beyond `tmin` (its normal left zero unless `NORMALS`) of a moved
    /// primitive or of two lone solids combined, found without span lists; `None` for every
    /// other solid (the list's way, or a primitive's own).
    #[inline]
    fn lone_first<const NORMALS: bool>(&self, ray: &Ray<R>, tmin: R) -> Option<Option<(R, V3<R>)>> {
        match self {
            Csg::Transform { .. } if self.is_lone() => {
                Some(self.lone_span::<NORMALS>(ray).and_then(|s| first_boundary(&s, tmin)))
            }
            Csg::Union(a, b) | Csg::Intersection(a, b) | Csg::Difference(a, b)
                if a.is_lone() && b.is_lone() =>
            {
                let mut first = None;
                self.lone_pair::<NORMALS>(a, b, ray, |s| {
                    if first.is_none() {
                        first = first_boundary(&s, tmin);
                    }
                });
                Some(first)
            }
            _ => None,
        }
    }

    /// The distance of [`Csg::first_hit_at`]'s hit, bit for bit, with no normal found on the way
    /// (what a shadow ray asks).
    #[inline]
    pub fn first_distance(&self, ray: &Ray<R>, tmin: R) -> Option<R> {
        match self {
            Csg::Prim(Prim::Sphere { .. }) | Csg::Polygon { .. } => self.first_hit_at(ray, tmin).map(|h| h.0),
            Csg::Prim(p) => first_boundary(&p.span_distances(ray)?, tmin).map(|h| h.0),
            _ => match self.lone_first::<false>(ray, tmin) {
                Some(first) => first.map(|h| h.0),
                None => self.first_hit_at(ray, tmin).map(|h| h.0),
            },
        }
    }

    /// This solid moved by `a`: baked into the primitives' parameters where `a` is a uniform
    /// scale and a translation (spheres, planes and boxes stay primitives, which the tracer
    /// intersects fastest), wrapped in a [`Csg::Transform`] otherwise. A singular `a` gives a
    /// solid that is never hit ([`Csg::is_degenerate`]).
    #[must_use]
    pub fn moved(&self, a: &Affine<R>) -> Csg<R> {
        if *a == Affine::identity() {
            return self.clone();
        }
        let m = |x: &Csg<R>| Box::new(x.moved(a));
        match (a.as_uniform_scale().filter(|&s| s > R::ZERO), self) {
            (Some(s), Csg::Prim(Prim::Sphere { c, r })) => {
                Csg::Prim(Prim::Sphere { c: a.point(*c), r: *r * s })
            }
            // n.p <= k with p = (p' - t) / s becomes n.p' <= k s + n.t.
            (Some(s), Csg::Prim(Prim::Plane { n, k })) => {
                Csg::Prim(Prim::Plane { n: *n, k: *k * s + n.dot(a.t) })
            }
            (Some(_), Csg::Prim(Prim::Cuboid { lo, hi })) => {
                Csg::Prim(Prim::Cuboid { lo: a.point(*lo), hi: a.point(*hi) })
            }
            (_, Csg::Union(x, y)) => Csg::Union(m(x), m(y)),
            (_, Csg::Intersection(x, y)) => Csg::Intersection(m(x), m(y)),
            (_, Csg::Difference(x, y)) => Csg::Difference(m(x), m(y)),
            (_, Csg::Polygon { verts, n }) => {
                // Points map directly; the normal by the inverse transpose (NaN, never hit, for
                // a singular map: see `is_degenerate`).
                let inv = a.inverse().unwrap_or_else(nan_affine);
                Csg::Polygon {
                    verts: verts.iter().map(|v| a.point(*v)).collect(),
                    n: inv.transpose_vector(*n).normalize(),
                }
            }
            (_, other) => other.clone().transformed(*a),
        }
    }

    /// This solid moved by `a` (local to world), as one [`Csg::Transform`] (composed with one
    /// already there).
    pub fn transformed(self, a: Affine<R>) -> Csg<R> {
        match self {
            Csg::Transform { solid, to_world, .. } => {
                let to_world = a.after(&to_world);
                let to_local = to_world.inverse().unwrap_or_else(nan_affine);
                Csg::Transform { solid, to_local, to_world }
            }
            other => Csg::Transform {
                solid: Box::new(other),
                to_local: a.inverse().unwrap_or_else(nan_affine),
                to_world: a,
            },
        }
    }

    /// Whether a transform in the tree is singular (such a solid is never hit; scene readers
    /// refuse it).
    pub fn is_degenerate(&self) -> bool {
        match self {
            Csg::Prim(_) => false,
            Csg::Polygon { n, .. } => !n.length().is_finite(),
            Csg::Union(a, b) | Csg::Intersection(a, b) | Csg::Difference(a, b) => {
                a.is_degenerate() || b.is_degenerate()
            }
            Csg::Transform { solid, to_local, .. } => {
                !to_local.m.iter().flatten().all(|v| v.is_finite()) || solid.is_degenerate()
            }
        }
    }

    /// The largest magnitude among the solid's parameters, as they enter its intersection
    /// arithmetic (a sphere's centre coordinates plus its radius, a plane's offset, a box's
    /// corners, a transform's translation plus its linear part times the solid's own): its hits'
    /// rounding error is a few ulps of this (`geom::surface_error`).
    pub fn error_scale(&self) -> R {
        match self {
            Csg::Prim(Prim::Sphere { c, r }) => c.max_abs() + r.abs(),
            Csg::Prim(Prim::Plane { k, .. }) => k.abs(),
            Csg::Prim(Prim::Cuboid { lo, hi }) => lo.max_abs().max(hi.max_abs()),
            Csg::Prim(Prim::Cylinder | Prim::Cone) => R::ONE,
            Csg::Union(a, b) | Csg::Intersection(a, b) | Csg::Difference(a, b) => {
                a.error_scale().max(b.error_scale())
            }
            // Folds by plain comparison (`docs/rustc-fold-miscompile/NOTE.md`).
            Csg::Polygon { verts, .. } => verts.iter().fold(R::ZERO, |m, v| larger(m, v.max_abs())),
            Csg::Transform { solid, to_world, .. } => {
                let lin = to_world.m.iter().flatten().fold(R::ZERO, |m, v| larger(m, v.abs()));
                to_world.t.max_abs() + R::of(3.0) * lin * solid.error_scale()
            }
        }
    }

    /// Whether the tree is a single primitive (the tracer skips span lists for those).
    pub fn as_prim(&self) -> Option<&Prim<R>> {
        match self {
            Csg::Prim(p) => Some(p),
            _ => None,
        }
    }

    /// The nearest surface point along the ray beyond `tmin`: distance and outward normal.
    pub fn first_hit(&self, ray: &Ray<R>, tmin: R) -> Option<(R, V3<R>)> {
        self.first_hit_at(ray, tmin).map(|(t, n)| (t, n.at(ray, t)))
    }

    /// [`Csg::first_hit`] with the normal left to be found ([`Normal::at`]): a search over many
    /// objects compares their distances and needs the normal of one. A sphere's or a polygon's
    /// is then computed for the winner alone; any other solid's comes with its spans.
    #[inline]
    pub fn first_hit_at(&self, ray: &Ray<R>, tmin: R) -> Option<(R, Normal<R>)> {
        match self {
            &Csg::Prim(Prim::Sphere { c, r }) => {
                let (t0, t1) = sphere_roots(ray, c, r)?;
                // `first_boundary`'s choice, on the roots alone.
                let t = if t0 > tmin && t0.is_finite() {
                    t0
                } else if t1 > tmin && t1.is_finite() {
                    t1
                } else {
                    return None;
                };
                Some((t, Normal::Sphere { c, r }))
            }
            Csg::Prim(p) => {
                let s = p.span(ray)?;
                first_boundary(&s, tmin).map(|(t, n)| (t, Normal::Known(n)))
            }
            Csg::Polygon { verts, n } => {
                let t = polygon_hit(ray, verts, *n, tmin)?;
                Some((t, Normal::Polygon(*n)))
            }
            // A moved primitive (NFF's cylinders) or two of them combined (its cones: a cone cut
            // by a slab): their spans without a list, the same spans as the general path's.
            _ if let Some(first) = self.lone_first::<true>(ray, tmin) => {
                first.map(|(t, n)| (t, Normal::Known(n)))
            }
            _ => {
                let mut spans = Vec::new();
                self.spans(ray, &mut spans);
                spans.iter().find_map(|s| first_boundary(s, tmin)).map(|(t, n)| (t, Normal::Known(n)))
            }
        }
    }
}

/// The normal a CSG tree's primitive carries at its entry (or, `exit`, its exit) along `ray`, as
/// [`Csg::spans`] finds it for the primitive moved by `to_local` (world to local) or not: what a
/// tree's boundary there carries when no other primitive's end lies at the same distance (up to
/// the flips of the differences above it). `None` where the primitive has no span.
pub(crate) fn leaf_normal<R: Real>(
    prim: &Prim<R>,
    to_local: Option<&Affine<R>>,
    ray: &Ray<R>,
    exit: bool,
) -> Option<V3<R>> {
    let end = |s: Span<R>| if exit { s.n1 } else { s.n0 };
    match to_local {
        None => prim.span(ray).map(end),
        Some(m) => {
            let (local, len) = local_ray(m, ray)?;
            prim.span(&local).map(|s| end(to_world_span::<R, true>(m, len, &s)))
        }
    }
}

/// `ray` in a moved solid's frame (`to_local`): its origin mapped, its direction mapped and made
/// unit, and the factor `len` local distances exceed the world's by; `None` for a direction
/// the map sends to zero or past the finite.
#[inline]
fn local_ray<R: Real>(to_local: &Affine<R>, ray: &Ray<R>) -> Option<(Ray<R>, R)> {
    let d = to_local.vector(ray.d);
    let len = d.length();
    if len == R::ZERO || !len.is_finite() {
        return None;
    }
    Some((Ray { o: to_local.point(ray.o), d: d * (R::ONE / len) }, len))
}

/// A span found in a moved solid's frame, brought back: distances divided by `len`
/// ([`local_ray`]), normals by the inverse transpose (left as they are unless `NORMALS`).
#[inline]
fn to_world_span<R: Real, const NORMALS: bool>(to_local: &Affine<R>, len: R, s: &Span<R>) -> Span<R> {
    let n = |v: V3<R>| {
        if !NORMALS || v == V3::splat(R::ZERO) { v } else { to_local.transpose_vector(v).normalize() }
    };
    Span { t0: s.t0 / len, t1: s.t1 / len, n0: n(s.n0), n1: n(s.n1) }
}

/// A hit's outward normal, or what gives it ([`Normal::at`]): the same arithmetic as the
/// solid's spans, so a normal found late is the one its spans would have carried, bit for bit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Normal<R> {
    /// Found with the hit (every solid but a plain sphere or polygon).
    Known(V3<R>),
    /// A sphere's, at the hit point.
    Sphere {
        /// Centre.
        c: V3<R>,
        /// Radius.
        r: R,
    },
    /// A polygon's plane normal, turned to face the ray (so shading sees the ray entering).
    Polygon(V3<R>),
}

impl<R: Real> Normal<R> {
    /// The outward normal of the hit at distance `t` along `ray`.
    #[inline]
    pub fn at(self, ray: &Ray<R>, t: R) -> V3<R> {
        match self {
            Normal::Known(n) => n,
            Normal::Sphere { c, r } => sphere_normal(ray, c, r, t),
            Normal::Polygon(n) => facing(n, ray.d),
        }
    }
}

/// A polygon's normal `n` turned against the direction `d`: the side a ray along `d` meets.
#[inline]
fn facing<R: Real>(n: V3<R>, d: V3<R>) -> V3<R> {
    if n.dot(d) <= R::ZERO { n } else { -n }
}

impl Csg<f64> {
    /// This solid rounded to the precision `R`, parameter by parameter.
    pub fn cast<R: Real>(&self) -> Csg<R> {
        let p = |p: &Prim<f64>| match *p {
            Prim::Sphere { c, r } => Prim::Sphere { c: c.cast(), r: R::of(r) },
            Prim::Plane { n, k } => Prim::Plane { n: n.cast(), k: R::of(k) },
            Prim::Cuboid { lo, hi } => Prim::Cuboid { lo: lo.cast(), hi: hi.cast() },
            Prim::Cylinder => Prim::Cylinder,
            Prim::Cone => Prim::Cone,
        };
        match self {
            Csg::Prim(x) => Csg::Prim(p(x)),
            Csg::Union(a, b) => Csg::Union(Box::new(a.cast()), Box::new(b.cast())),
            Csg::Intersection(a, b) => Csg::Intersection(Box::new(a.cast()), Box::new(b.cast())),
            Csg::Difference(a, b) => Csg::Difference(Box::new(a.cast()), Box::new(b.cast())),
            Csg::Polygon { verts, n } => {
                Csg::Polygon { verts: verts.iter().map(|v| v.cast()).collect(), n: n.cast() }
            }
            Csg::Transform { solid, to_local, to_world } => Csg::Transform {
                solid: Box::new(solid.cast()),
                to_local: to_local.convert(),
                to_world: to_world.convert(),
            },
        }
    }
}

fn larger<R: Real>(a: R, b: R) -> R {
    if b > a { b } else { a }
}

/// A map that sends everything to NaN: the inverse of a singular map, so that the solid is never
/// hit instead of the program stopping.
fn nan_affine<R: Real>() -> Affine<R> {
    let n = R::of(f64::NAN);
    Affine { m: [[n; 3]; 3], t: V3::splat(n) }
}

/// The first boundary of a span beyond `tmin`.
#[inline]
pub fn first_boundary<R: Real>(s: &Span<R>, tmin: R) -> Option<(R, V3<R>)> {
    if s.t0 > tmin && s.t0.is_finite() {
        Some((s.t0, s.n0))
    } else if s.t1 > tmin && s.t1.is_finite() {
        Some((s.t1, s.n1))
    } else {
        None
    }
}

/// Events a combination sorts in place without allocating (the operands' spans' ends).
const EVENTS: usize = 16;

fn combine<R: Real>(a: &Csg<R>, b: &Csg<R>, ray: &Ray<R>, op: Op, out: &mut Vec<Span<R>>) {
    // The operands' spans go on the end of `out` (no list of their own), their events into a
    // buffer of `EVENTS` on the stack unless there are more; the result replaces them.
    let base = out.len();
    a.spans(ray, out);
    let mid = out.len();
    b.spans(ray, out);
    // Events: (t, from_b, entering, normal).
    let n = 2 * (out.len() - base);
    let blank = (R::ZERO, false, false, V3::splat(R::ZERO));
    let (mut small, mut large) = ([blank; EVENTS], Vec::new());
    let ev: &mut [(R, bool, bool, V3<R>)] = if n <= EVENTS {
        &mut small[..n]
    } else {
        large.resize(n, blank);
        &mut large
    };
    for (k, s) in out[base..].iter().enumerate() {
        let from_b = base + k >= mid;
        ev[2 * k] = (s.t0, from_b, true, s.n0);
        ev[2 * k + 1] = (s.t1, from_b, false, s.n1);
    }
    out.truncate(base);
    sweep(ev, op, |s| out.push(s));
}

/// The boundary sweep of [`combine`]: the operands' span ends as events `(t, from_b, entering,
/// normal)`, the first operand's first, sorted here (stably) and swept in order; each span of
/// the result given to `emit` in turn.
fn sweep<R: Real>(ev: &mut [(R, bool, bool, V3<R>)], op: Op, mut emit: impl FnMut(Span<R>)) {
    ev.sort_by(|x, y| x.0.partial_cmp(&y.0).unwrap_or(core::cmp::Ordering::Equal));
    let inside = |ia: bool, ib: bool| match op {
        Op::Union => ia || ib,
        Op::Intersection => ia && ib,
        Op::Difference => ia && !ib,
    };
    let (mut ia, mut ib) = (false, false);
    let mut open: Option<(R, V3<R>)> = None;
    let mut i = 0;
    while i < ev.len() {
        let t = ev[i].0;
        let before = inside(ia, ib);
        let mut normal = V3::splat(R::ZERO);
        let mut chosen = false;
        // Apply every event at this distance before comparing states.
        while i < ev.len() && ev[i].0 == t {
            let (_, from_b, entering, n) = ev[i];
            if from_b {
                ib = entering
            } else {
                ia = entering
            }
            // The boundary's normal comes from the operand whose change the result follows;
            // a subtracted surface faces the other way.
            let n = if from_b && matches!(op, Op::Difference) { -n } else { n };
            if !chosen {
                normal = n;
                chosen = true;
            } else if inside(ia, ib) != before {
                normal = n;
            }
            i += 1;
        }
        let after = inside(ia, ib);
        match (before, after) {
            (false, true) => open = Some((t, normal)),
            (true, false) => {
                if let Some((t0, n0)) = open.take() {
                    emit(Span { t0, t1: t, n0, n1: normal });
                }
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The eager answer: the solid's span list, its first boundary beyond `tmin` with the normal
    /// the span carries.
    fn by_spans(s: &Csg<f32>, ray: &Ray<f32>, tmin: f32) -> Option<(f32, V3<f32>)> {
        let mut spans = Vec::new();
        s.spans(ray, &mut spans);
        spans.iter().find_map(|sp| {
            [(sp.t0, sp.n0), (sp.t1, sp.n1)].into_iter().find(|&(t, _)| t > tmin && t.is_finite())
        })
    }

    /// Combinations with more span ends than the in-place event buffer holds (and with fewer),
    /// against spans worked out by hand: unit spheres at x = 3i on the x axis, a ray along it from
    /// x = -5, each sphere's span [3i + 4, 3i + 6]; a union of k of them has exactly those k
    /// spans, and the same union less the middle of each sphere (a slab |x - 3i| < 0.5 of
    /// intersecting boxes) splits each span in two.
    #[test]
    fn combinations_of_many_spans() {
        let ray = Ray { o: V3::new(-5.0f64, 0.0, 0.0), d: V3::new(1.0, 0.0, 0.0) };
        let ball = |i: usize| Csg::Prim(Prim::Sphere { c: V3::new(3.0 * i as f64, 0.0, 0.0), r: 1.0 });
        let slab = |i: usize| {
            let x = 3.0 * i as f64;
            Csg::Prim(Prim::Cuboid { lo: V3::new(x - 0.5, -2.0, -2.0), hi: V3::new(x + 0.5, 2.0, 2.0) })
        };
        let (x_neg, x_pos) = (V3::new(-1.0, 0.0, 0.0), V3::new(1.0, 0.0, 0.0));
        for k in [1, 3, 8, 9, 12] {
            let union = (1..k).fold(ball(0), |u, i| Csg::Union(Box::new(u), Box::new(ball(i))));
            let mut got = Vec::new();
            union.spans(&ray, &mut got);
            let want: Vec<Span<f64>> = (0..k)
                .map(|i| Span { t0: 3.0 * i as f64 + 4.0, t1: 3.0 * i as f64 + 6.0, n0: x_neg, n1: x_pos })
                .collect();
            assert_eq!(got, want, "union of {k}");
            let slabs = (1..k).fold(slab(0), |u, i| Csg::Union(Box::new(u), Box::new(slab(i))));
            let cut = Csg::Difference(Box::new(union), Box::new(slabs));
            let mut got = Vec::new();
            cut.spans(&ray, &mut got);
            let want: Vec<Span<f64>> = (0..k)
                .flat_map(|i| {
                    let t = 3.0 * i as f64 + 5.0;
                    // The slab's faces, subtracted, face the other way.
                    [
                        Span { t0: t - 1.0, t1: t - 0.5, n0: x_neg, n1: x_pos },
                        Span { t0: t + 0.5, t1: t + 1.0, n0: x_neg, n1: x_pos },
                    ]
                })
                .collect();
            assert_eq!(got, want, "union of {k} less slabs");
        }
    }

    /// The canonical `prim` placed from `base` along `axis` (its length the solid's height),
    /// `r` wide, as NFF's cylinders and cones are (rounded to f32 after).
    fn placed(prim: Prim<f32>, base: [f64; 3], axis: [f64; 3], r: f64) -> Csg<f32> {
        let prim = match prim {
            Prim::Cylinder => Prim::Cylinder,
            _ => Prim::Cone,
        };
        Csg::Prim(prim).moved(&Affine::axis_frame(V3::of(base), V3::of(axis), r)).cast()
    }

    /// A hit found with its normal left for later gives the span list's distance and normal, bit
    /// for bit, from outside, inside and on the surface, for every kind of solid; so does the
    /// distance alone (`first_distance`, shadow rays').
    #[test]
    fn normals_found_late_are_the_spans_normals() {
        let v = |x: f32, y: f32, z: f32| V3::new(x, y, z);
        let sphere = |c, r| Csg::Prim(Prim::Sphere { c, r });
        let solids = [
            ("sphere", sphere(v(0.1, -0.2, 0.3), 0.7)),
            ("big sphere", sphere(v(3.0, 1.0, -2.0), 2.5)),
            (
                "square",
                Csg::Polygon {
                    verts: vec![v(-1.0, -1.0, 0.2), v(1.0, -1.0, 0.2), v(1.0, 1.0, 0.2), v(-1.0, 1.0, 0.2)],
                    n: v(0.0, 0.0, 1.0),
                },
            ),
            ("box", Csg::Prim(Prim::Cuboid { lo: v(-0.5, -0.4, -0.3), hi: v(0.6, 0.5, 0.4) })),
            (
                "union",
                Csg::Union(Box::new(sphere(v(-0.3, 0.0, 0.0), 0.5)), Box::new(sphere(v(0.3, 0.1, 0.0), 0.5))),
            ),
            ("cylinder", Csg::Prim(Prim::Cylinder)),
            ("cone", Csg::Prim(Prim::Cone)),
            // Moved primitives and pairs of them (their spans found without lists), and a moved
            // union (the lists' way), as NFF's cylinders and cut cones are built.
            ("moved cylinder", placed(Prim::Cylinder, [0.2, -0.1, -0.6], [0.3, 0.4, 1.1], 0.45)),
            (
                "cut cone",
                Csg::Intersection(
                    Box::new(placed(Prim::Cone, [0.0, -0.2, -0.5], [0.1, 0.3, 2.0], 0.7)),
                    Box::new(placed(Prim::Cylinder, [0.0, -0.2, -0.5], [0.05, 0.15, 1.0], 0.7)),
                ),
            ),
            (
                "moved cylinder less a ball",
                Csg::Difference(
                    Box::new(placed(Prim::Cylinder, [-0.4, 0.0, -0.2], [0.9, 0.1, 0.3], 0.5)),
                    Box::new(sphere(v(0.1, 0.05, 0.0), 0.4)),
                ),
            ),
            (
                "union of moved cones",
                Csg::Union(
                    Box::new(placed(Prim::Cone, [0.0, 0.0, -0.8], [0.0, 0.0, 1.2], 0.6)),
                    Box::new(placed(Prim::Cone, [0.3, 0.0, 0.8], [-0.2, 0.1, -1.2], 0.5)),
                ),
            ),
            (
                "moved union",
                Csg::Union(Box::new(sphere(v(-0.3, 0.0, 0.0), 0.5)), Box::new(Csg::Prim(Prim::Cylinder)))
                    .transformed(Affine::rotate(v(1.0, 2.0, 0.5), 30.0)),
            ),
        ];
        let mut hits = 0;
        for (name, s) in &solids {
            for i in 0..12 {
                for j in 0..12 {
                    let (a, b) = (i as f32 * 0.53 - 2.9, j as f32 * 0.41 - 2.3);
                    for o in [v(a, b, 4.0), v(0.05 * a, 0.05 * b, 0.0), v(4.0, a, b)] {
                        let d = (v(0.02 * b, -0.03 * a, 0.1) - o).normalize();
                        let ray = Ray { o, d };
                        // Also from exactly the first hit: a boundary at `tmin` is not beyond it.
                        let at_first = by_spans(s, &ray, 0.0).map_or(1.0, |h| h.0);
                        for tmin in [0.0, 1e-4, 2.0, 4.5, at_first] {
                            let want = by_spans(s, &ray, tmin);
                            let got = s.first_hit(&ray, tmin);
                            let far = s.first_distance(&ray, tmin);
                            assert_eq!(
                                far.map(f32::to_bits),
                                want.map(|h| h.0.to_bits()),
                                "{name}: ray {ray:?} beyond {tmin}: distance {far:?}, spans say {want:?}"
                            );
                            let same = match (got, want) {
                                (Some((t, n)), Some((u, m))) => {
                                    t.to_bits() == u.to_bits()
                                        && [n.x, n.y, n.z].map(f32::to_bits)
                                            == [m.x, m.y, m.z].map(f32::to_bits)
                                }
                                (None, None) => true,
                                _ => false,
                            };
                            assert!(same, "{name}: ray {ray:?} beyond {tmin}: {got:?}, spans say {want:?}");
                            hits += usize::from(want.is_some());
                        }
                    }
                }
            }
        }
        assert!(hits > 400, "too few hits ({hits}) to test anything");
    }
}
