//! The aggregate: the one place every ray reaches the scene's objects through.
//!
//! The scalar tracer asks it for a ray's nearest hit ([`Aggregate::nearest`]), whether a shadow
//! ray is blocked ([`Aggregate::occluded`]), and, in the MIMD phase after a SIMD phase, the hit on
//! one object the SIMD phase named ([`Aggregate::hit_on`]); the SIMD phase compiles its kernels'
//! terms from the same objects ([`Aggregate::solids`]).
//!
//! Behind it, the objects are reached one of two ways ([`Accel`]): exhaustively, every object in
//! scene order (fastest for a handful of objects), or through a wide bounding volume hierarchy
//! over the bounded objects (`build.rs` builds it in f64, `wide.rs` stores and traverses it in
//! the precision), with the unbounded ones (planes, half-space CSG) tested for every ray. Both
//! give the same hits bit for bit: the hierarchy is conservative (see `wide.rs`), the hits are
//! the objects' own, and ties go to the lower object index as in scene order.

mod build;
mod placed;
mod wide;

pub use build::{MAX_LEAF, WIDTH};

use crate::geom::Ray;
use crate::geom::bounds::bounding_box;
use crate::geom::csg::{Csg, Normal};
use crate::math::{Real, V3};
use build::{Bounds, Item};
use multic::Vmask;
use wide::Wide;
pub use wide::{PACKET, PacketBoxes, PacketReal, RayBoxes};

/// How rays reach the objects.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Accel {
    /// The hierarchy when there are more bounded objects than [`EXHAUSTIVE_MAX`], else
    /// exhaustive search.
    #[default]
    Auto,
    /// Every object for every ray.
    Exhaustive,
    /// The hierarchy over every bounded object (however few).
    Bvh,
}

/// The most bounded objects [`Accel::Auto`] searches exhaustively: one node's worth. The scalar
/// tracer's measured crossover is below 10 spheres (9.2 ms exhaustive against 7.9 over the
/// hierarchy for the primary rays at 10 spheres, 384 x 384; docs/scaling/SCALING.md).
pub const EXHAUSTIVE_MAX: usize = 8;

/// What a built hierarchy holds and cost.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BvhInfo {
    /// Wide nodes.
    pub nodes: usize,
    /// Objects under it (the bounded ones).
    pub objects: usize,
    /// Objects tested for every ray (unbounded ones).
    pub unbounded: usize,
    /// Bytes of nodes and object order.
    pub bytes: usize,
    /// Build time in seconds (from the objects' boxes to the nodes in the precision).
    pub build_seconds: f64,
}

#[derive(Clone, Debug)]
struct Hierarchy<R> {
    wide: Wide<R>,
    /// Objects without a box, in scene order.
    unbounded: Vec<u32>,
    info: BvhInfo,
}

/// A surface hit: distance, object and outward normal.
#[derive(Clone, Copy, Debug)]
pub struct Hit<R> {
    /// Distance along the (unit) ray direction.
    pub t: R,
    /// Object index in scene order.
    pub object: usize,
    /// Outward unit normal of the object's surface.
    pub normal: V3<R>,
}

/// The scene's objects in precision `R`, in scene order (an object's index is its id).
#[derive(Clone, Debug)]
pub struct Aggregate<R> {
    solids: Vec<Csg<R>>,
    /// Per object, the magnitude of its parameters (`Csg::error_scale`), for secondary rays'
    /// offsets.
    scales: Vec<R>,
    /// Per object, the padded box its hits are clipped to ([`Aggregate::clip_box`]).
    clips: Vec<Option<([R; 3], [R; 3])>>,
    /// Per object, its form in a packet's lanes where it is a placed cylinder or cone (plain
    /// spheres and polygons have theirs in `PacketBoxes`).
    placed: Vec<Option<placed::Placed<R>>>,
    bvh: Option<Hierarchy<R>>,
}

impl<R: Real> Aggregate<R> {
    /// The objects' solids (exact, in f64, in scene order) rounded to `R`, reached as `accel`
    /// says.
    pub fn new<'a>(exact: impl IntoIterator<Item = &'a Csg<f64>>, accel: Accel) -> Aggregate<R> {
        let exact: Vec<&Csg<f64>> = exact.into_iter().collect();
        let solids: Vec<Csg<R>> = exact.iter().map(|c| c.cast()).collect();
        let scales = solids.iter().map(Csg::error_scale).collect();
        let start = std::time::Instant::now();
        let mut items = Vec::new();
        let mut unbounded = Vec::new();
        let mut clips = Vec::with_capacity(exact.len());
        for (i, c) in exact.iter().enumerate() {
            match bounding_box(c).filter(|_| !c.is_degenerate()) {
                Some((lo, hi)) => {
                    let b = wide::padded::<R>(Bounds { lo: lo.to_f64(), hi: hi.to_f64() }, c.error_scale());
                    items.push(Item { bounds: b, object: i as u32 });
                    let robust =
                        matches!(c, Csg::Prim(crate::geom::Prim::Sphere { .. }) | Csg::Polygon { .. });
                    clips.push((!robust).then(|| (b.lo.map(R::of), b.hi.map(R::of))));
                }
                None => {
                    unbounded.push(i as u32);
                    clips.push(None);
                }
            }
        }
        let use_bvh = match accel {
            Accel::Auto => items.len() > EXHAUSTIVE_MAX,
            Accel::Exhaustive => false,
            Accel::Bvh => !items.is_empty(),
        };
        let bvh = use_bvh.then(|| {
            let objects = items.len();
            let wide = Wide::new(&build::build(items));
            let info = BvhInfo {
                nodes: wide.node_count(),
                objects,
                unbounded: unbounded.len(),
                bytes: wide.bytes(),
                build_seconds: start.elapsed().as_secs_f64(),
            };
            Hierarchy { wide, unbounded, info }
        });
        let placed = solids.iter().map(placed::Placed::of).collect();
        Aggregate { solids, scales, clips, placed, bvh }
    }

    /// The box object `object`'s hits are clipped to, if any: its padded bounding box (as the
    /// hierarchy holds it) for every bounded object but plain spheres and polygons, whose
    /// computed hits always lie within rounding error of their surfaces. A placed quadric or a
    /// CSG tree seen from far away can report a boundary far from the solid (its equation solved
    /// where it has lost its bits); clipping drops those, and makes the hierarchy's answers
    /// exhaustive search's by construction (a box holding the object's gets an interval holding
    /// its interval: see `wide.rs`). The SIMD phase's kernels clip the same way.
    pub fn clip_box(&self, object: usize) -> Option<([R; 3], [R; 3])> {
        self.clips[object]
    }

    /// Object `object`'s first hit beyond `tmin`, clipped to its box: the first boundary beyond
    /// the later of `tmin` and the box's entry, and not beyond its exit. Its normal is found
    /// when asked ([`Normal::at`]): searches compare distances, and shade one hit.
    #[inline]
    fn clipped_hit(&self, object: usize, ray: &Ray<R>, rb: &RayBoxes<R>, tmin: R) -> Option<(R, Normal<R>)> {
        let solid = &self.solids[object];
        self.clipped(object, rb, tmin, |from| solid.first_hit_at(ray, from), |h| h.0)
    }

    /// [`Aggregate::clipped_hit`]'s distance alone ([`Csg::first_distance`]: no normal found),
    /// for shadow rays.
    #[inline]
    fn clipped_distance(&self, object: usize, ray: &Ray<R>, rb: &RayBoxes<R>, tmin: R) -> Option<R> {
        let solid = &self.solids[object];
        self.clipped(object, rb, tmin, |from| solid.first_distance(ray, from), |&t| t)
    }

    /// The clip of [`Aggregate::clipped_hit`] around `first(from)`, a solid's first hit beyond
    /// `from` (`distance` reads its distance): for an object clipped to its box, `from` is the
    /// later of `tmin` and the box's entry, and a hit beyond the box's exit does not count.
    #[inline(always)]
    fn clipped<H>(
        &self,
        object: usize,
        rb: &RayBoxes<R>,
        tmin: R,
        first: impl FnOnce(R) -> Option<H>,
        distance: impl FnOnce(&H) -> R,
    ) -> Option<H> {
        match self.clips[object] {
            None => first(tmin),
            Some((lo, hi)) => {
                let (near, far) = rb.interval(lo, hi);
                let from = if near > tmin { near } else { tmin };
                // No overlap (or a NaN interval): no hit.
                if !matches!(
                    from.partial_cmp(&far),
                    Some(core::cmp::Ordering::Less | core::cmp::Ordering::Equal)
                ) {
                    return None;
                }
                first(from).filter(|h| distance(h) <= far)
            }
        }
    }

    /// [`Aggregate::clipped_hit`] for a ray met alone (in a packet): its box terms made only
    /// for a solid clipped to its box (not spheres or polygons).
    #[inline]
    fn hit_alone(&self, object: usize, ray: &Ray<R>, tmin: R) -> Option<(R, Normal<R>)> {
        match self.clips[object] {
            None => self.solids[object].first_hit_at(ray, tmin),
            Some(_) => self.clipped_hit(object, ray, &RayBoxes::new(ray), tmin),
        }
    }

    /// [`Aggregate::hit_alone`]'s distance alone, for shadow rays.
    #[inline]
    fn distance_alone(&self, object: usize, ray: &Ray<R>, tmin: R) -> Option<R> {
        match self.clips[object] {
            None => self.solids[object].first_distance(ray, tmin),
            Some(_) => self.clipped_distance(object, ray, &RayBoxes::new(ray), tmin),
        }
    }

    /// What the hierarchy holds, when there is one.
    pub fn bvh_info(&self) -> Option<BvhInfo> {
        self.bvh.as_ref().map(|h| h.info)
    }

    /// How many objects there are.
    pub fn len(&self) -> usize {
        self.solids.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.solids.is_empty()
    }

    /// The objects' solids, in scene order.
    pub fn solids(&self) -> &[Csg<R>] {
        &self.solids
    }

    /// The magnitude of object `object`'s parameters ([`Csg::error_scale`]): its hits' rounding
    /// error is a few ulps of this.
    pub fn error_scale(&self, object: usize) -> R {
        self.scales[object]
    }

    /// The nearest hit beyond `tmin`; on equal distances, the object first in scene order. A
    /// ray that is not [`traceable`] meets nothing.
    pub fn nearest(&self, ray: &Ray<R>, tmin: R) -> Option<Hit<R>> {
        if !traceable(ray) {
            return None;
        }
        let rb = RayBoxes::new(ray);
        if let Some(h) = &self.bvh {
            let mut best: Option<(R, u32, Normal<R>)> = None;
            for &object in &h.unbounded {
                if let Some((t, n)) = self.clipped_hit(object as usize, ray, &rb, tmin)
                    && best.is_none_or(|b| t < b.0)
                {
                    best = Some((t, object, n));
                }
            }
            let best = h.wide.nearest(&rb, tmin, best, |o| self.clipped_hit(o as usize, ray, &rb, tmin));
            return best.map(|(t, object, n)| Hit { t, object: object as usize, normal: n.at(ray, t) });
        }
        let mut best: Option<(R, usize, Normal<R>)> = None;
        for object in 0..self.solids.len() {
            if let Some((t, n)) = self.clipped_hit(object, ray, &rb, tmin)
                && best.is_none_or(|b| t < b.0)
            {
                best = Some((t, object, n));
            }
        }
        best.map(|(t, object, n)| Hit { t, object, normal: n.at(ray, t) })
    }

    /// Whether anything lies on the ray between `tmin` and `tmax` (nothing, for a ray that is
    /// not [`traceable`]).
    pub fn occluded(&self, ray: &Ray<R>, tmin: R, tmax: R) -> bool {
        self.occluded_by(ray, tmin, tmax, None).is_some()
    }

    /// An object that lies on the ray between `tmin` and `tmax`, if any: `hint` first (say, the
    /// object that blocked the last shadow ray towards the same light, as Haines and Greenberg's
    /// shadow cache keeps), then the search. Whether one is found does not depend on the hint;
    /// which one may.
    pub fn occluded_by(&self, ray: &Ray<R>, tmin: R, tmax: R, hint: Option<u32>) -> Option<u32> {
        if !traceable(ray) {
            return None;
        }
        let rb = RayBoxes::new(ray);
        let blocks = |o: u32| self.clipped_distance(o as usize, ray, &rb, tmin).is_some_and(|t| t < tmax);
        if let Some(o) = hint.filter(|&o| (o as usize) < self.solids.len() && blocks(o)) {
            return Some(o);
        }
        if let Some(h) = &self.bvh {
            return h
                .unbounded
                .iter()
                .copied()
                .find(|&o| blocks(o))
                .or_else(|| h.wide.any(&rb, tmin, tmax, blocks));
        }
        (0..self.solids.len() as u32).find(|&o| blocks(o))
    }

    /// The objects a ray from `eye` with a direction inside the pyramid spanned by `corners` (in
    /// order around it) may hit, in scene order, into `out`: those whose boxes meet the pyramid
    /// (grown by rounding error) and the unbounded ones. `None` without a hierarchy (then every
    /// object may be hit). The SIMD phase culls each tile's objects by its corner rays with this.
    pub fn in_frustum(&self, eye: V3<R>, corners: [V3<R>; 4], out: &mut Vec<u32>) -> Option<()> {
        let h = self.bvh.as_ref()?;
        out.clear();
        out.extend_from_slice(&h.unbounded);
        let centre = corners[0] + corners[1] + corners[2] + corners[3];
        // The side planes through the eye, normals pointing in.
        let planes = [0, 1, 2, 3].map(|i| {
            let n = corners[i].cross(corners[(i + 1) % 4]);
            if n.dot(centre) < R::ZERO { -n } else { n }
        });
        let c = R::of(wide::WIDEN_ULPS) * R::EPSILON;
        let eye_mag = eye.max_abs();
        h.wide.collect(
            |lo, hi| {
                planes.iter().all(|n| {
                    // The corner farthest along the normal, relative to the eye.
                    let p = V3::new(
                        if n.x >= R::ZERO { hi[0] } else { lo[0] },
                        if n.y >= R::ZERO { hi[1] } else { lo[1] },
                        if n.z >= R::ZERO { hi[2] } else { lo[2] },
                    ) - eye;
                    let slack = c * (n.x.abs() + n.y.abs() + n.z.abs()) * (p.max_abs() + eye_mag);
                    n.dot(p) >= -slack
                })
            },
            out,
        );
        out.sort_unstable();
        Some(())
    }

    /// The first hit beyond `tmin` on object `object` alone (what [`Aggregate::nearest`] would
    /// report when that object is the nearest).
    pub fn hit_on(&self, object: usize, ray: &Ray<R>, tmin: R) -> Option<Hit<R>> {
        let (t, n) = self.hit_alone(object, ray, tmin)?;
        Some(Hit { t, object, normal: n.at(ray, t) })
    }

    /// [`Aggregate::hit_on`], given the distance `t` of the hit, found by arithmetic that repeats
    /// `Aggregate::hit_alone`'s operation for operation (the ray kernel's): a plain sphere's,
    /// polygon's or half-space's normal follows from `t` (as its spans' does), so only the other
    /// solids are searched again.
    pub fn hit_at(&self, object: usize, ray: &Ray<R>, tmin: R, t: R) -> Option<Hit<R>> {
        if self.clips[object].is_none() {
            let normal = match &self.solids[object] {
                &Csg::Prim(crate::geom::Prim::Sphere { c, r }) => Some(Normal::Sphere { c, r }),
                &Csg::Prim(crate::geom::Prim::Plane { n, .. }) => Some(Normal::Known(n)),
                Csg::Polygon { n, .. } => Some(Normal::Polygon(*n)),
                _ => None,
            };
            if let Some(normal) = normal {
                return Some(Hit { t, object, normal: normal.at(ray, t) });
            }
        }
        self.hit_on(object, ray, tmin)
    }
}

/// Whether a ray can be searched for: its origin and direction finite. One that is not (a NaN
/// from a degenerate normal, say) meets nothing, by either search: a hierarchy's box tests
/// cannot place it (every comparison with a NaN fails, and a node's empty slots would be met).
#[inline]
pub fn traceable<R: Real>(ray: &Ray<R>) -> bool {
    [ray.o.x, ray.o.y, ray.o.z, ray.d.x, ray.d.y, ray.d.z].iter().all(|v| v.is_finite())
}

/// The mask of the traceable rays of a packet.
fn traceable_lanes<R: Real>(rays: &[(Ray<R>, R, R)]) -> u32 {
    rays.iter().enumerate().fold(0, |m, (j, (ray, _, _))| m | u32::from(traceable(ray)) << j)
}

impl<R: PacketReal> Aggregate<R> {
    /// Object `object`'s first hit for every ray of the packet at once, where its kind has a
    /// test in lanes (plain spheres and polygons, whose hits are never clipped; placed cylinders
    /// and cones, clipped to their boxes): which lanes hit it beyond their `tmin`, where, and
    /// what gives the normal (`None`: the solid's own search, [`Aggregate::hit_alone`], for
    /// the one hit kept). `None`: ray by ray.
    #[inline]
    fn first_in_lanes(&self, object: u32, p: &PacketBoxes<R>) -> Option<(Vmask, R::L, Option<Normal<R>>)> {
        let object = object as usize;
        if let Some(clip) = self.clips[object] {
            let (has, t) = self.placed[object].as_ref()?.first(p, clip);
            return Some((has, t, None));
        }
        match &self.solids[object] {
            &Csg::Prim(crate::geom::Prim::Sphere { c, r }) => {
                let (has, t) = p.sphere_first(c, r);
                Some((has, t, Some(Normal::Sphere { c, r })))
            }
            Csg::Polygon { verts, n } => {
                let (has, t) = p.polygon_first(verts, *n);
                Some((has, t, Some(Normal::Polygon(*n))))
            }
            _ => None,
        }
    }

    /// [`Aggregate::nearest`] for up to [`PACKET`] rays `(ray, tmin, _)` at once, each ray's
    /// hit its own (the same bits), appended to `out`. Under a hierarchy (in f32: see
    /// [`PacketReal::PACKETS`]) the rays go down it together (`Wide::nearest_packet`), plain
    /// spheres and polygons tested in lanes.
    pub fn nearest_packet(&self, rays: &[(Ray<R>, R, R)], out: &mut Vec<Option<Hit<R>>>) {
        assert!(rays.len() <= PACKET, "a packet holds at most {PACKET} rays");
        let Some(h) = self.bvh.as_ref().filter(|_| R::PACKETS) else {
            out.extend(rays.iter().map(|(ray, tmin, _)| self.nearest(ray, *tmin)));
            return;
        };
        let mut best: wide::Best<R, Option<Normal<R>>> = [None; PACKET];
        let traced = traceable_lanes(rays);
        // The unbounded objects first, each ray's box terms made only when there are some.
        if !h.unbounded.is_empty() {
            for (j, (ray, tmin, _)) in rays.iter().enumerate().filter(|&(j, _)| traced >> j & 1 != 0) {
                let rb = RayBoxes::new(ray);
                for &object in &h.unbounded {
                    if let Some((t, n)) = self.clipped_hit(object as usize, ray, &rb, *tmin)
                        && best[j].is_none_or(|b| t < b.0)
                    {
                        best[j] = Some((t, object, Some(n)));
                    }
                }
            }
        }
        let p = PacketBoxes::new(rays);
        let in_lanes = |o: u32| self.first_in_lanes(o, &p);
        let hit =
            |o: u32, j: usize| self.hit_alone(o as usize, &rays[j].0, rays[j].1).map(|(t, n)| (t, Some(n)));
        let boxes = |j: usize| RayBoxes::new(&rays[j].0);
        h.wide.nearest_packet(&p, traced, &mut best, in_lanes, hit, boxes);
        out.extend(rays.iter().zip(&best).map(|((ray, tmin, _), b)| {
            b.map(|(t, object, n)| {
                // A solid found in lanes: its normal from its own search (the same distance).
                let n = n.or_else(|| {
                    let again = self.hit_alone(object as usize, ray, *tmin);
                    debug_assert!(again.is_some_and(|h| h.0 == t), "object {object}'s hit in lanes, again");
                    again.map(|h| h.1)
                });
                let normal = n.map_or(V3::splat(R::ZERO), |n| n.at(ray, t));
                Hit { t, object: object as usize, normal }
            })
        }));
    }

    /// [`Aggregate::occluded_by`] for up to [`PACKET`] shadow rays `(ray, tmin, tmax)` at once:
    /// bit `j` of the first result says whether ray `j` is blocked (each ray's answer is its
    /// own, as `occluded` gives it), and the second names an object that blocked one. `hint` is
    /// tried first on every ray. Under a hierarchy the rays still unblocked go through it
    /// together (`Wide::any_packet`): shadow rays from neighbouring points towards one light
    /// meet mostly the same nodes.
    pub fn occluded_packet(&self, rays: &[(Ray<R>, R, R)], hint: Option<u32>) -> (u32, Option<u32>) {
        assert!(rays.len() <= PACKET, "a packet holds at most {PACKET} rays");
        let Some(h) = self.bvh.as_ref().filter(|_| R::PACKETS) else {
            let (mut blocked, mut by) = (0, None);
            for (j, (ray, tmin, tmax)) in rays.iter().enumerate() {
                if let Some(o) = self.occluded_by(ray, *tmin, *tmax, hint) {
                    (blocked, by) = (blocked | 1 << j, Some(o));
                }
            }
            return (blocked, by);
        };
        let blocks = |o: u32, j: usize| {
            let (ray, tmin, tmax) = &rays[j];
            self.distance_alone(o as usize, ray, *tmin).is_some_and(|t| t < *tmax)
        };
        let all = traceable_lanes(rays);
        let p = PacketBoxes::new(rays);
        let lanes = |o: u32, m: u32| self.first_in_lanes(o, &p).map(|(has, t, _)| p.blocked_by((has, t), m));
        // The hint on every ray (in lanes where its kind has a test there), then the unbounded
        // objects on the rays it leaves.
        let (mut blocked, mut by) = (0u32, None);
        if let Some(o) = hint.filter(|&o| (o as usize) < self.solids.len()) {
            blocked = lanes(o, all).unwrap_or_else(|| {
                (0..rays.len()).filter(|&j| all >> j & 1 != 0 && blocks(o, j)).fold(0, |m, j| m | 1 << j)
            });
            by = (blocked != 0).then_some(o);
        }
        if !h.unbounded.is_empty() {
            for j in 0..rays.len() {
                if (blocked | !all) >> j & 1 != 0 {
                    continue;
                }
                if let Some(o) = h.unbounded.iter().copied().find(|&o| blocks(o, j)) {
                    (blocked, by) = (blocked | 1 << j, Some(o));
                }
            }
        }
        if blocked == all {
            return (blocked, by);
        }
        let boxes = |j: usize| RayBoxes::new(&rays[j].0);
        let (more, by_tree) = h.wide.any_packet(&p, all & !blocked, lanes, blocks, boxes);
        (blocked | more, by_tree.or(by))
    }
}
