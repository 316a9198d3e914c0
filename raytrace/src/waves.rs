//! Secondary rays in lanes: a tile's shading breadth first.
//!
//! The scalar tracer shades depth first ([`Tracer::shade`]): each shadow ray, reflection and
//! refraction is traced the moment it arises, one at a time. Here a tile's hits are shaded in
//! waves instead. One kernel in the language (`shade_hits`) shades a wave's hits in lanes: each
//! hit's surface frame, each light's shadow ray (traced inside the kernel by the ray kernel's
//! body, for the lanes whose surface faces the light), the unblocked lights' terms in light
//! order, and the refraction and reflection rays; those form the next wave's queue, traced by the
//! ray kernel (`nearest_ray`) for their nearest hits, until the maximum depth or Hall &
//! Greenberg's threshold leaves the queue empty. A wave's hits stay in the kernels' lanes from the
//! ray kernel that finds them to the shading kernel (only the branches the shading gives are
//! gathered, straight from its outputs into the ray kernel's). Every hit's node in the tile's ray
//! tree keeps its local colour and its two children (another hit's node, or "met nothing": the
//! background); the tree is folded bottom-up at the end, each node adding its refraction's
//! colour, then its reflection's, exactly as the recursion adds them.
//!
//! Where a SIMD phase named each pixel's object (the heterogeneous and tiled-simd techniques), a
//! tile's primary rays come from a kernel too (`primary_rays`, [`Scratch::shade_named`]): a block
//! of pixels' directions and their hits on the objects named, in lanes, straight into the first
//! wave's.
//!
//! **The same image**: the kernels repeat [`Tracer`]'s arithmetic (the same surface frame, light
//! terms, branches and offsets) and the aggregate's operation for operation; the hit on the
//! object the ray kernel names is made of its answer as the scalar tracer makes it
//! ([`kernel_hit`]); colours are added in the same order, so each pixel is the depth-first one
//! bit for bit (tested). A ray that may meet an object without terms in lanes is deferred to the
//! scalar tracer, as the SIMD phase defers pixels (a hit with such a shadow ray is shaded by the
//! scalar tracer).
//!
//! Past [`RAY_KERNEL_MAX`] objects under a hierarchy, the kernel's exhaustive search over every
//! object loses: the hits are then shaded by the scalar tracer's parts, and the queues (shadow
//! rays first, then the branches) go through the hierarchy's wide nodes in packets of a register's
//! rays (in f32; in f64 one at a time, each node's eight children's boxes one vector test): a
//! light's shadow rays together, that light's last blocker tried first, and the branches a
//! register of the queue at a time ([`crate::aggregate::Aggregate::occluded_packet`],
//! [`crate::aggregate::Aggregate::nearest_packet`]), still breadth first.

use multic::{Multi, Space};

use crate::aggregate::{Aggregate, Hit, PACKET};
use crate::geom::Ray;
use crate::math::V3;
use crate::scene::ObjectId;
use crate::simd_phase::{DEFER, HitLanes, LaneReal, RayTerms, ShadeTerms, ShadedLanes, ray_terms};
use crate::trace::{RayCount, Surface, Tracer};

/// How the secondary rays (shadows, reflections, refractions) are traced.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Secondary {
    /// Breadth first, in queues traced by the ray kernel in lanes (this module).
    #[default]
    Lanes,
    /// Depth first, one ray at a time ([`Tracer::shade`]), as the paper's MIMD nodes did.
    Scalar,
}

impl Secondary {
    /// The name the CLI and the stats use.
    pub fn name(self) -> &'static str {
        match self {
            Secondary::Lanes => "lanes",
            Secondary::Scalar => "scalar",
        }
    }
}

/// The most objects the ray kernel searches exhaustively where the scene has a hierarchy (with
/// more, the rays go through the hierarchy). Measured (AVX-512, 16 f32 lanes; the paper's
/// random spheres at 384 x 384, the heterogeneous technique's secondary phase, medians of 3-5
/// runs): kernel against the hierarchy ray by ray 11.5 against 17.6 ms at 32 spheres, 15.5 / 21.1
/// at 128, 17.7 / 22.6 at 256, 23.7 / 25.9 at 512, 33.4 / 29.5 at 1,024; against the hierarchy
/// in packets (medians of 5, interleaved) 10.6 / 12.5 at 32, 12.6 / 15.0 at 128, 15.7 / 16.0 at
/// 256: the crossover did not move (BENCHMARKS.md).
pub const RAY_KERNEL_MAX: usize = 256;

/// How full the ray kernel's lanes were.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LaneUse {
    /// Rays the kernel traced.
    pub rays: u64,
    /// Lanes its calls ran (rays rounded up to whole registers, per call).
    pub slots: u64,
    /// Kernel calls.
    pub calls: u64,
    /// Rays it deferred to the scalar tracer (for the shading kernel: hits, each shaded locally
    /// by the scalar tracer because a shadow ray of it was deferred).
    pub deferred: u64,
}

impl core::ops::AddAssign for LaneUse {
    fn add_assign(&mut self, o: LaneUse) {
        self.rays += o.rays;
        self.slots += o.slots;
        self.calls += o.calls;
        self.deferred += o.deferred;
    }
}

impl LaneUse {
    /// The share of the lanes that carried a ray (1 when nothing ran).
    pub fn occupancy(&self) -> f64 {
        if self.slots == 0 { 1.0 } else { self.rays as f64 / self.slots as f64 }
    }
}

/// What breadth-first shading needs of a scene, made once per render.
#[derive(Debug)]
pub struct Waves<R: LaneReal> {
    /// The ray kernel's terms, or `None` where the queues are traced through the hierarchy.
    terms: Option<RayTerms<R>>,
    /// The shading kernel's tables, with the ray kernel's terms.
    shading: Option<ShadeTerms<R>>,
    /// Whether some object has vertex normals (the hits' interpolated normals are then found
    /// before the shading kernel runs).
    smooth: bool,
}

impl<R: LaneReal> Waves<R> {
    /// The kernel's terms of the tracer's objects, unless there are more than
    /// [`RAY_KERNEL_MAX`] under a hierarchy.
    pub fn new(tracer: &Tracer<R>) -> Waves<R> {
        let objects = &tracer.scene.objects;
        // (The kernel hands ids over as floats: exact below 2^24.)
        let kernel =
            (objects.bvh_info().is_none() || objects.len() <= RAY_KERNEL_MAX) && objects.len() < 1 << 24;
        Waves {
            terms: kernel.then(|| ray_terms(objects)),
            shading: kernel.then(|| shade_terms(tracer)),
            smooth: tracer.any_smooth(),
        }
    }

    /// Whether the queues are traced by the ray kernel in lanes.
    pub fn in_lanes(&self) -> bool {
        self.terms.is_some()
    }
}

/// The shading kernel's tables of `tracer`'s objects and lights.
fn shade_terms<R: LaneReal>(tracer: &Tracer<R>) -> ShadeTerms<R> {
    let objects = &tracer.scene.objects;
    let mut t = ShadeTerms {
        light_pos: tracer.lights().iter().map(|l| R::v3(l.0)).collect(),
        light_colour: tracer.lights().iter().map(|l| R::v3(l.1)).collect(),
        ambient: R::v3(tracer.ambient()),
        background: R::v3(tracer.background()),
        threshold: R::of(tracer.limits().threshold),
        eps16: R::of(16.0) * R::EPSILON,
        ..ShadeTerms::default()
    };
    for object in 0..objects.len() {
        let (colour, [diffuse, specular, shininess, reflection, transmission, ior]) =
            tracer.material_of(object);
        t.colours.push(R::v3(colour));
        t.diffuse.push(diffuse);
        t.specular.push(specular);
        t.shininess.push(shininess);
        t.reflection.push(reflection);
        t.transmission.push(transmission);
        t.ior.push(ior);
        t.scales.push(objects.error_scale(object));
    }
    t
}

/// The hit on `object` that the ray kernel (`LaneReal::run_rays`) names for `ray`, beyond
/// `tmin`, given its distance `t` and boundary `ev`, exactly as the scalar tracer computes it
/// ([`Aggregate::hit_on`]): a solid's normal from the primitive whose end bounds it there (where
/// no other end lies at that distance), a plain sphere's, polygon's or half-space's from the
/// distance ([`Aggregate::hit_at`]), any other hit searched again.
pub fn kernel_hit<R: LaneReal>(
    objects: &Aggregate<R>,
    terms: &RayTerms<R>,
    object: usize,
    (t, ev): (R, i32),
    ray: &Ray<R>,
    tmin: R,
) -> Option<Hit<R>> {
    let frame = usize::try_from(ev).ok().and_then(|e| Some((terms.leaf_frames.get(e / 2)?, e % 2 == 1)));
    match frame.and_then(|(f, exit)| f.normal(ray, exit, t)) {
        Some(normal) => Some(Hit { t, object, normal }),
        None => objects.hit_at(object, ray, tmin, t),
    }
}

/// A queued ray: origin, direction, and the open interval of distances searched.
#[derive(Clone, Copy, Debug)]
pub struct Queued<R> {
    /// The ray.
    pub ray: Ray<R>,
    /// Hits nearer than this are ignored (the offset off the surface it leaves).
    pub tmin: R,
    /// Hits farther than this are ignored (a shadow ray's light; infinity otherwise).
    pub tmax: R,
}

/// The first secondary rays of some primary hits, by kind: what a wave queues, for measuring
/// each kind alone (`benches/ray_kinds.rs`).
#[derive(Clone, Debug, Default)]
pub struct Batches<R> {
    /// Towards each light the hit faces.
    pub shadow: Vec<Queued<R>>,
    /// Mirror reflections that reach the threshold.
    pub reflection: Vec<Queued<R>>,
    /// Refractions that reach it.
    pub refraction: Vec<Queued<R>>,
}

/// The rays the first wave of [`Scratch::shade`] queues for the primary hits `prims`, by kind
/// (the same surfaces, lights and branches). The shadow rays come light by light, each light's
/// in the hits' order, as a wave traces them through a hierarchy.
pub fn first_batches<R: LaneReal>(tracer: &Tracer<R>, prims: &[(Ray<R>, Option<Hit<R>>)]) -> Batches<R> {
    let mut out = Batches { shadow: Vec::new(), reflection: Vec::new(), refraction: Vec::new() };
    let mut by_light = vec![Vec::new(); tracer.light_count()];
    for (ray, hit) in prims {
        let Some(hit) = hit else { continue };
        let s = tracer.surface(ray, hit);
        for (light, queue) in by_light.iter_mut().enumerate() {
            if let Some((l, dist, _)) = tracer.towards(&s, light) {
                queue.push(Queued { ray: Ray { o: s.above, d: l }, tmin: s.tmin, tmax: dist });
            }
        }
        if tracer.limits().max_depth > 0 {
            for b in tracer.branches(&s, ray, R::ONE).into_iter().flatten() {
                let q = Queued { ray: b.ray, tmin: s.tmin, tmax: R::INFINITY };
                if b.refraction { out.refraction.push(q) } else { out.reflection.push(q) }
            }
        }
    }
    out.shadow = by_light.concat();
    out
}

/// A node of a tile's ray tree: its colour (local until the fold, then whole), and its
/// refraction and reflection with their coefficients.
#[derive(Clone, Copy, Debug)]
struct Node<R> {
    colour: V3<R>,
    child: [u32; 2],
    k: [R; 2],
}

/// No branch.
const NONE: u32 = u32::MAX;
/// A branch traced that met nothing (the background's colour).
const MISS: u32 = u32::MAX - 1;

/// A hit waiting to be shaded: its node, the ray and hit, depth and weight.
#[derive(Clone, Copy, Debug)]
struct Pending<R> {
    node: u32,
    ray: Ray<R>,
    hit: Hit<R>,
    depth: u32,
    weight: R,
}

/// A traced branch waiting for its hit: the parent node, which child, depth and weight.
#[derive(Clone, Copy, Debug)]
struct Spawned<R> {
    parent: u32,
    slot: usize,
    depth: u32,
    weight: R,
}

/// A shadow ray's purpose: whose light, and what lighting it would add.
#[derive(Clone, Copy, Debug)]
struct Shadow<R> {
    owner: u32,
    light: usize,
    l: V3<R>,
    ndl: R,
}

/// One worker's queues and tree, kept from tile to tile.
#[derive(Debug, Default)]
pub struct Scratch<R: LaneReal> {
    nodes: Vec<Node<R>>,
    pending: Vec<Pending<R>>,
    next: Vec<Pending<R>>,
    surfaces: Vec<Surface<R>>,
    shadows: Vec<Shadow<R>>,
    spawned: Vec<Spawned<R>>,
    queue: Vec<Queued<R>>,
    ids: Vec<i32>,
    /// Per queued ray, the distance of the hit the kernel found.
    ts: Vec<R>,
    /// Per queued ray, the solid's boundary the kernel found (`LaneReal::run_rays`).
    evs: Vec<i32>,
    blocked: Vec<bool>,
    /// Per light, the object that blocked its last shadow ray traced through the hierarchy.
    hints: Vec<Option<u32>>,
    /// Per light, the queued shadow rays towards it (their places in the queue).
    members: Vec<Vec<u32>>,
    hits: Vec<Option<Hit<R>>>,
    /// A wave in lanes' buffers (boxed: the scratch of a tracer without kernels stays small).
    bufs: Option<Box<LaneBufs<R>>>,
    /// The lanes' use so far.
    pub lanes: LaneUse,
}

impl<R: LaneReal> Scratch<R> {
    /// Per queued ray, its nearest object's id by the ray kernel, -1 for none, [`DEFER`] for
    /// the scalar tracer to find, into `self.ids` (the hit's distance and boundary into
    /// `self.ts`, `self.evs`); the kernel's terms, or `None` where the queue is traced through
    /// the hierarchy instead.
    fn run_kernel<'w>(&mut self, waves: &'w Waves<R>) -> Option<&'w RayTerms<R>> {
        let terms = waves.terms.as_ref()?;
        self.ids.clear();
        let n = self.queue.len();
        if n == 0 {
            return Some(terms);
        }
        let space = Space::new_1d(n).and_then(|s| s.with_threads(1)).expect("a tile's queue fits a space");
        let q = &self.queue;
        let (o, d) =
            (Multi::from_fn(&space, |i| R::v3(q[i].ray.o)), Multi::from_fn(&space, |i| R::v3(q[i].ray.d)));
        let (tmin, tmax) = (Multi::from_fn(&space, |i| q[i].tmin), Multi::from_fn(&space, |i| q[i].tmax));
        let (mut ids, mut ts, mut evs) =
            (Multi::splat(&space, -1), Multi::splat(&space, R::ZERO), Multi::splat(&space, -1));
        R::run_rays(terms, &space, (&o, &d), (&tmin, &tmax), (&mut ids, &mut ts, &mut evs));
        let lanes = multic::LANES as u64;
        self.lanes.rays += n as u64;
        self.lanes.slots += (n as u64).div_ceil(lanes) * lanes;
        self.lanes.calls += 1;
        self.ids.extend_from_slice(ids.as_slice());
        self.ts.clear();
        self.ts.extend(ts.to_vec());
        self.evs.clear();
        self.evs.extend_from_slice(evs.as_slice());
        Some(terms)
    }

    /// Traces `rays` as a wave traces its queues, shadow rays (`shadow`: whether each is blocked)
    /// or nearest-hit rays (each one's hit, recomputed on the object the kernel names); returns
    /// how many are blocked or hit something. For measuring the kinds apart.
    pub fn trace_batch(
        &mut self,
        tracer: &Tracer<R>,
        waves: &Waves<R>,
        rays: &[Queued<R>],
        shadow: bool,
    ) -> usize {
        self.queue.clear();
        self.queue.extend_from_slice(rays);
        // Not a wave's rays: no lights to key the shadow hints by.
        self.shadows.clear();
        if shadow {
            self.trace_shadows(tracer, waves);
            self.blocked.iter().filter(|&&b| b).count()
        } else {
            self.trace_nearest(tracer, waves);
            self.hits.iter().filter(|h| h.is_some()).count()
        }
    }

    /// Per queued shadow ray, whether it is blocked, into `self.blocked`.
    fn trace_shadows(&mut self, tracer: &Tracer<R>, waves: &Waves<R>) {
        let objects = &tracer.scene.objects;
        let scalar = |q: &Queued<R>| objects.occluded(&q.ray, q.tmin, q.tmax);
        self.blocked.clear();
        if self.run_kernel(waves).is_none() {
            self.shadows_through_hierarchy(tracer);
            return;
        }
        for (&id, q) in self.ids.iter().zip(&self.queue) {
            self.blocked.push(match id {
                DEFER => {
                    self.lanes.deferred += 1;
                    scalar(q)
                }
                id => id != -1,
            });
        }
    }

    /// Per queued shadow ray, whether it is blocked, into `self.blocked`, through the hierarchy.
    /// Out of line: the kernel's path, for scenes of a few objects, stays as compact as before.
    #[inline(never)]
    fn shadows_through_hierarchy(&mut self, tracer: &Tracer<R>) {
        let objects = &tracer.scene.objects;
        // Through the hierarchy, each light's last blocker tried first, since neighbouring
        // pixels' shadow rays tend to be blocked by the same object; in packets where they
        // pay (f32): each light's rays in queue order (neighbouring points' rays to one
        // light), up to `PACKET` together. (Whether a ray is blocked depends on neither.)
        // Rays queued without their lights (`trace_batch`) go as one light's.
        let lights = tracer.light_count().max(1);
        self.hints.resize(lights, None);
        if !R::PACKETS {
            for (i, q) in self.queue.iter().enumerate() {
                let hint = &mut self.hints[self.shadows.get(i).map_or(0, |s| s.light)];
                let by = objects.occluded_by(&q.ray, q.tmin, q.tmax, *hint);
                *hint = by.or(*hint);
                self.blocked.push(by.is_some());
            }
            return;
        }
        self.blocked.resize(self.queue.len(), false);
        // Kept from call to call, with their capacity.
        self.members.resize_with(lights, Vec::new);
        self.members.iter_mut().for_each(Vec::clear);
        for i in 0..self.queue.len() {
            let light = self.shadows.get(i).map_or(0, |s| s.light);
            self.members[light].push(i as u32);
        }
        let mut packet = Vec::with_capacity(PACKET);
        for (light, members) in self.members.iter().enumerate() {
            for chunk in members.chunks(PACKET) {
                packet.clear();
                packet.extend(chunk.iter().map(|&i| {
                    let q = &self.queue[i as usize];
                    (q.ray, q.tmin, q.tmax)
                }));
                let (blocked, by) = objects.occluded_packet(&packet, self.hints[light]);
                if by.is_some() {
                    self.hints[light] = by;
                }
                for (j, &i) in chunk.iter().enumerate() {
                    self.blocked[i as usize] = blocked >> j & 1 != 0;
                }
            }
        }
    }

    /// Per queued ray, its nearest hit, into `self.hits`.
    fn trace_nearest(&mut self, tracer: &Tracer<R>, waves: &Waves<R>) {
        let objects = &tracer.scene.objects;
        self.hits.clear();
        let Some(terms) = self.run_kernel(waves) else {
            self.nearest_through_hierarchy(tracer);
            return;
        };
        for (((&id, &t), &ev), q) in self.ids.iter().zip(&self.ts).zip(&self.evs).zip(&self.queue) {
            self.hits.push(match id {
                DEFER => {
                    self.lanes.deferred += 1;
                    objects.nearest(&q.ray, q.tmin)
                }
                id => usize::try_from(id)
                    .ok()
                    .and_then(|o| kernel_hit(objects, terms, o, (t, ev), &q.ray, q.tmin)),
            });
        }
    }

    /// Per queued ray, its nearest hit, into `self.hits`, through the hierarchy: a register's
    /// worth of the queue (neighbouring hits' branches) at a time. Out of line, as above.
    #[inline(never)]
    fn nearest_through_hierarchy(&mut self, tracer: &Tracer<R>) {
        let mut packet = Vec::with_capacity(PACKET);
        for chunk in self.queue.chunks(PACKET) {
            packet.clear();
            packet.extend(chunk.iter().map(|q| (q.ray, q.tmin, q.tmax)));
            tracer.scene.objects.nearest_packet(&packet, &mut self.hits);
        }
    }

    /// Shades the primary hits `prims` (ray and nearest hit, or none) breadth first: each one's
    /// colour into `out`, exactly [`Tracer::shade_primary`]'s.
    pub fn shade(
        &mut self,
        tracer: &Tracer<R>,
        waves: &Waves<R>,
        prims: &[(Ray<R>, Option<Hit<R>>)],
        out: &mut Vec<V3<R>>,
        count: &mut RayCount,
    ) {
        self.nodes.clear();
        self.pending.clear();
        out.clear();
        out.extend(prims.iter().map(|_| tracer.background()));
        if let (Some(terms), Some(shading)) = (&waves.terms, &waves.shading) {
            self.shade_in_lanes(tracer, waves, (terms, shading), prims, count);
        } else {
            for (ray, hit) in prims {
                if let Some(hit) = hit {
                    let node = self.push_node(tracer.background());
                    self.pending.push(Pending { node, ray: *ray, hit: *hit, depth: 0, weight: R::ONE });
                }
            }
            while !self.pending.is_empty() {
                self.wave(tracer, waves, count);
            }
        }
        self.fold_into(tracer, out, prims.iter().map(|(_, hit)| hit.is_some()));
    }

    /// The tree folded bottom-up, then the roots' colours (the first nodes, one per hit in
    /// order) into the pixels of `out` that `hit` says have one.
    fn fold_into(&mut self, tracer: &Tracer<R>, out: &mut [V3<R>], hit: impl Iterator<Item = bool>) {
        // Children were made after their parents, so they are whole by then.
        for i in (0..self.nodes.len()).rev() {
            let n = self.nodes[i];
            let mut c = n.colour;
            for slot in 0..2 {
                match n.child[slot] {
                    NONE => {}
                    MISS => c += tracer.background() * n.k[slot],
                    child => c += self.nodes[child as usize].colour * n.k[slot],
                }
            }
            self.nodes[i].colour = c;
        }
        let mut root = 0;
        for (px, hit) in out.iter_mut().zip(hit) {
            if hit {
                *px = self.nodes[root].colour;
                root += 1;
            }
        }
    }

    /// [`Scratch::shade`] of the primary rays of the `w` x `h` pixels from pixel `(x0, y0)`, row
    /// by row, given each one's nearest object by a SIMD phase (`id_at`), where the waves run in
    /// lanes (else `false`, and nothing done). The rays and their first hits come from a kernel
    /// (`primary_rays`: the ray kernel's search from the eye, each lane against the one object
    /// the SIMD phase named): a pixel's hit is made of its answer ([`kernel_hit`]) where it is
    /// that object's, else by the scalar tracer ([`Aggregate::hit_on`], as the MIMD phase
    /// recomputes every first hit without lanes); a pixel the SIMD phase deferred gets the scalar
    /// tracer's whole primary ray. The kernel's lanes are the first wave's hits as they stand,
    /// in pixel order (a pixel without a hit keeps its lane as no object, and the shading kernel
    /// gives it the background): the host adds each hit's normal. Each pixel's colour into `out`
    /// and first hit (object and distance) into `hits`, exactly as [`Scratch::shade`] gives them
    /// for the same rays and hits. (Measured against making the directions and hits one at a
    /// time, and against gathering the hits into lanes of their own: BENCHMARKS.md, "The
    /// primary hits in lanes, again" and "The first wave in pixel order".)
    #[allow(clippy::too_many_arguments)]
    pub fn shade_named(
        &mut self,
        tracer: &Tracer<R>,
        waves: &Waves<R>,
        (x0, y0, w, h): (usize, usize, usize, usize),
        id_at: &impl Fn(usize, usize) -> ObjectId,
        out: &mut Vec<V3<R>>,
        hits: &mut Vec<Option<(usize, R)>>,
        count: &mut RayCount,
    ) -> bool {
        let (Some(terms), Some(shading)) = (&waves.terms, &waves.shading) else { return false };
        self.nodes.clear();
        out.clear();
        hits.clear();
        if w * h == 0 {
            return true;
        }
        // (At most a tile's pixels: a space of any such size exists.)
        let block = Space::new_2d(w, h).and_then(|s| s.with_threads(1)).expect("a tile's block fits a space");
        let n = block.len();
        let most = wave_space(n).expect("a block has pixels");
        let mut b = self.lane_bufs(&most);
        let LaneBufs { hits: h, d: dirs, ids, ts, evs, want, .. } = &mut *b;
        want.set_from_fn(&block, |i| id_at(x0 + i % w, y0 + i / w).lane());
        // The kernel's directions, answers and distances are the first wave's hits, in pixel
        // order (a pixel without a hit keeps its lane, as no object: the shading kernel gives it
        // the background), so only each hit's normal is the host's to add.
        core::mem::swap(dirs, &mut h.d);
        core::mem::swap(ids, &mut h.obj);
        core::mem::swap(ts, &mut h.t);
        h.d.resize(&block, R::V::default());
        h.obj.resize(&block, -1);
        h.t.resize(&block, R::ZERO);
        evs.resize(&block, -1);
        R::run_primary(terms, &tracer.scene, &block, (x0, y0), want, &mut h.d, (&mut h.obj, &mut h.t, evs));
        let same = "a block and its wave have as many VPs";
        h.d.reshape(&most).expect(same);
        h.obj.reshape(&most).expect(same);
        h.t.reshape(&most).expect(same);
        h.o.fill(&most, R::v3(tracer.scene.eye));
        h.w.fill(&most, R::ONE);
        h.resize(&most);
        let objects = &tracer.scene.objects;
        let (named, ev_of) = (want.as_slice(), evs.as_slice());
        for i in 0..n {
            let id = ObjectId::from_lane(named[i]);
            let hit = match id.index() {
                Some(object) => {
                    let ray = Ray { o: tracer.scene.eye, d: R::from_v(lane(h.d.chunks(), i)) };
                    let hit = if lane(h.obj.chunks(), i) == object as i32 {
                        kernel_hit(objects, terms, object, (lane(h.t.chunks(), i), ev_of[i]), &ray, R::ZERO)
                    } else {
                        objects.hit_on(object, &ray, R::ZERO)
                    };
                    // (The ray is the lanes' already.)
                    h.set_hit(i, hit.as_ref());
                    hit
                }
                None if id.is_deferred() => {
                    count.deferred += 1;
                    let (ray, hit) = tracer.primary(x0 + i % w, y0 + i / w, count);
                    set_lane(h.o.chunks_mut(), i, R::v3(ray.o));
                    set_lane(h.d.chunks_mut(), i, R::v3(ray.d));
                    h.set_hit(i, hit.as_ref());
                    hit
                }
                None => {
                    h.set_hit(i, None);
                    None
                }
            };
            hits.push(hit.map(|h| (h.object, h.t)));
        }
        out.extend(hits.iter().map(|_| tracer.background()));
        if hits.iter().all(Option::is_none) {
            // Nothing to shade (nor, in a scene without objects, any terms to read).
            self.bufs = Some(b);
            return true;
        }
        self.waves_in_lanes(tracer, waves, (terms, shading), b, n, count);
        self.fold_into(tracer, out, hits.iter().map(|_| true));
        true
    }

    fn push_node(&mut self, colour: V3<R>) -> u32 {
        self.nodes.push(Node { colour, child: [NONE; 2], k: [R::ZERO; 2] });
        (self.nodes.len() - 1) as u32
    }

    /// One wave: the pending hits' shadow rays, their local colours, their branches traced to
    /// the next wave's hits.
    fn wave(&mut self, tracer: &Tracer<R>, waves: &Waves<R>, count: &mut RayCount) {
        let max_depth = tracer.limits().max_depth;
        self.surfaces.clear();
        self.shadows.clear();
        self.queue.clear();
        for (i, p) in self.pending.iter().enumerate() {
            let s = tracer.surface(&p.ray, &p.hit);
            for light in 0..tracer.light_count() {
                if let Some((l, dist, ndl)) = tracer.towards(&s, light) {
                    count.shadow += 1;
                    self.shadows.push(Shadow { owner: i as u32, light, l, ndl });
                    self.queue.push(Queued { ray: Ray { o: s.above, d: l }, tmin: s.tmin, tmax: dist });
                }
            }
            self.surfaces.push(s);
        }
        self.trace_shadows(tracer, waves);
        for (i, p) in self.pending.iter().enumerate() {
            self.nodes[p.node as usize].colour = tracer.ambient_of(&self.surfaces[i]);
        }
        for (sh, &blocked) in self.shadows.iter().zip(&self.blocked) {
            if !blocked {
                let p = &self.pending[sh.owner as usize];
                let c = &mut self.nodes[p.node as usize].colour;
                tracer.lit(&self.surfaces[sh.owner as usize], c, p.ray.d, sh.light, sh.l, sh.ndl);
            }
        }
        // The branches, traced for their nearest hits.
        self.queue.clear();
        self.spawned.clear();
        for (i, p) in self.pending.iter().enumerate() {
            if p.depth >= max_depth {
                continue;
            }
            let s = &self.surfaces[i];
            for (slot, b) in tracer.branches(s, &p.ray, p.weight).into_iter().enumerate() {
                let Some(b) = b else { continue };
                count.secondary += 1;
                count.refraction += u64::from(b.refraction);
                self.nodes[p.node as usize].k[slot] = b.k;
                self.spawned.push(Spawned { parent: p.node, slot, depth: p.depth + 1, weight: b.weight });
                self.queue.push(Queued { ray: b.ray, tmin: s.tmin, tmax: R::INFINITY });
            }
        }
        self.follow(tracer, waves);
    }

    /// The wave's queued branches (`self.queue`, made by `self.spawned`) traced to their
    /// nearest hits: each one's node in the tree, and the hits pending for the next wave.
    fn follow(&mut self, tracer: &Tracer<R>, waves: &Waves<R>) {
        self.trace_nearest(tracer, waves);
        self.next.clear();
        for k in 0..self.spawned.len() {
            let (sp, q, hit) = (self.spawned[k], self.queue[k], self.hits[k]);
            let node = self.push_node(tracer.background());
            self.nodes[sp.parent as usize].child[sp.slot] = node;
            if let Some(hit) = hit {
                self.next.push(Pending { node, ray: q.ray, hit, depth: sp.depth, weight: sp.weight });
            }
        }
        core::mem::swap(&mut self.pending, &mut self.next);
    }

    /// [`Scratch::shade`] with the ray kernel's and the shading kernel's terms: every wave's
    /// hits stay in lanes ([`HitLanes`]) from the kernel that found them to the one that shades
    /// them. Each wave: the hits shaded by `shade_hits` (a hit with a shadow ray the kernel
    /// deferred is shaded locally by the scalar tracer instead), their branches gathered from
    /// its outputs into the ray kernel's lanes and traced, and the hits the kernel names made
    /// ([`kernel_hit`]) into the next wave's lanes.
    fn shade_in_lanes(
        &mut self,
        tracer: &Tracer<R>,
        waves: &Waves<R>,
        (terms, shading): (&RayTerms<R>, &ShadeTerms<R>),
        prims: &[(Ray<R>, Option<Hit<R>>)],
        count: &mut RayCount,
    ) {
        let Some(most) = wave_space(prims.len()) else { return };
        let mut b = self.lane_bufs(&most);
        let mut roots = 0;
        for (ray, hit) in prims {
            if let Some(hit) = hit {
                b.hits.set(roots, ray, hit, R::ONE);
                roots += 1;
            }
        }
        self.waves_in_lanes(tracer, waves, (terms, shading), b, roots, count);
    }

    /// The lane buffers, the hits' on `most` (kept from wave to wave and part to part: fresh
    /// ones for every output of every wave measured slower, BENCHMARKS.md, "A wave kept in
    /// lanes").
    fn lane_bufs(&mut self, most: &Space) -> Box<LaneBufs<R>> {
        let mut b = self.bufs.take().unwrap_or_else(|| Box::new(LaneBufs::new(most)));
        b.hits.resize(most);
        b
    }

    /// The waves from the first one's `roots` hits (`b.hits` below `roots`; a lane of no object
    /// among them is the background's, with no branch), whose nodes come first, one per hit in
    /// order. (A wave's hits' nodes are made in the wave's order as they are shaded, so hit
    /// `i`'s is the wave's first node + `i`.) `b` is kept for the next call.
    fn waves_in_lanes(
        &mut self,
        tracer: &Tracer<R>,
        waves: &Waves<R>,
        (terms, shading): (&RayTerms<R>, &ShadeTerms<R>),
        mut b: Box<LaneBufs<R>>,
        roots: usize,
        count: &mut RayCount,
    ) {
        let Some(space) = wave_space(roots) else {
            self.bufs = Some(b);
            return;
        };
        b.hits.resize(&space);
        let objects = &tracer.scene.objects;
        let max_depth = tracer.limits().max_depth;
        let lanes = multic::LANES as u64;
        for depth in 0.. {
            let LaneBufs { hits: h, shaded: out, o, d, tmin, tmax, ids, ts, evs, .. } = &mut *b;
            let space = h.t.space().clone();
            let n = space.len();
            if waves.smooth {
                for i in 0..n {
                    let (o, d, t) = (
                        R::from_v(lane(h.o.chunks(), i)),
                        R::from_v(lane(h.d.chunks(), i)),
                        lane(h.t.chunks(), i),
                    );
                    // (A lane without a hit has none.)
                    let ns = usize::try_from(lane(h.obj.chunks(), i))
                        .ok()
                        .and_then(|obj| tracer.smooth_normal(obj, o + d * t));
                    h.ns.set(i, R::v3(ns.unwrap_or_default()));
                    h.smooth.set(i, ns.is_some());
                }
            }
            out.resize(&space);
            R::run_shade(terms, shading, &space, h, out);
            let traced: u64 = out.flags.as_slice().iter().map(|&f| (f >> 3) as u64).sum();
            self.lanes.rays += traced;
            self.lanes.slots += (n as u64).div_ceil(lanes) * lanes * tracer.light_count() as u64;
            self.lanes.calls += 1;
            count.shadow += traced;
            // The local colours, and the branches to trace, written into the ray kernel's lanes
            // as they are found (at most two a hit; cut to their number after).
            self.spawned.clear();
            let most = wave_space(2 * n).expect("a wave has hits");
            o.resize(&most, R::V::default());
            d.resize(&most, R::V::default());
            tmin.resize(&most, R::ZERO);
            let (flags, err, kr) = (out.flags.as_slice(), out.err.chunks(), out.kr.chunks());
            let (weights, objs) = (h.w.chunks(), h.obj.as_slice());
            let (bo, bd, bt) = (o.chunks_mut(), d.chunks_mut(), tmin.chunks_mut());
            let branching = depth < max_depth;
            let (mut spawned, mut refracted) = (0, 0);
            self.nodes.reserve(n);
            for (i, &fl) in flags.iter().enumerate() {
                let colour = if fl & 4 != 0 {
                    self.lanes.deferred += 1;
                    let (ray, hit) = h.hit(i);
                    let s = tracer.surface(&ray, &hit);
                    tracer.local(&s, ray.d, &mut RayCount::default())
                } else {
                    R::from_v(lane(out.colour.chunks(), i))
                };
                let node = self.nodes.len() as u32;
                let mut k = [R::ZERO; 2];
                if branching && fl & 3 != 0 {
                    let (w, e) = (lane(weights, i), lane(err, i));
                    let mut branch = |slot: usize, (ro, rd): (R::V, R::V), ks: R| {
                        let j = spawned;
                        set_lane(bo, j, ro);
                        set_lane(bd, j, rd);
                        set_lane(bt, j, e);
                        self.spawned.push(Spawned { parent: node, slot, depth: depth + 1, weight: w * ks });
                        spawned += 1;
                        ks
                    };
                    if fl & 1 != 0 {
                        let kt = shading.transmission[objs[i] as usize];
                        k[0] = branch(0, (lane(out.refr_o.chunks(), i), lane(out.refr_d.chunks(), i)), kt);
                        refracted += 1;
                    }
                    if fl & 2 != 0 {
                        k[1] =
                            branch(1, (lane(out.above.chunks(), i), lane(out.refl.chunks(), i)), lane(kr, i));
                    }
                }
                self.nodes.push(Node { colour, child: [NONE; 2], k });
            }
            count.secondary += spawned as u64;
            count.refraction += refracted;
            let Some(bspace) = wave_space(self.spawned.len()) else { break };
            o.resize(&bspace, R::V::default());
            d.resize(&bspace, R::V::default());
            tmin.resize(&bspace, R::ZERO);
            tmax.resize(&bspace, R::INFINITY);
            // (The kernel sets every answer.)
            ids.resize(&bspace, -1);
            ts.resize(&bspace, R::ZERO);
            evs.resize(&bspace, -1);
            R::run_rays(terms, &bspace, (o, d), (tmin, tmax), (ids, ts, evs));
            let m = bspace.len() as u64;
            self.lanes.rays += m;
            self.lanes.slots += m.div_ceil(lanes) * lanes;
            self.lanes.calls += 1;
            // Each branch as its parent's child (a hit's node is made when it is shaded); the hits
            // the kernel names written into the hits' lanes for the next wave as they are made
            // (this wave's are read no more; at most one a branch, cut to their number after).
            let next_base = self.nodes.len();
            h.resize(&bspace);
            let mut hits = 0;
            let (id_of, ev_of) = (ids.as_slice(), evs.as_slice());
            let (oc, dc, tc, tsc) = (o.chunks(), d.chunks(), tmin.chunks(), ts.chunks());
            for (j, sp) in self.spawned.iter().enumerate() {
                let id = id_of[j];
                let child = &mut self.nodes[sp.parent as usize].child[sp.slot];
                if id == -1 {
                    *child = MISS;
                    continue;
                }
                let ray = Ray { o: R::from_v(lane(oc, j)), d: R::from_v(lane(dc, j)) };
                let hit = if id == DEFER {
                    self.lanes.deferred += 1;
                    objects.nearest(&ray, lane(tc, j))
                } else {
                    kernel_hit(objects, terms, id as usize, (lane(tsc, j), ev_of[j]), &ray, lane(tc, j))
                };
                *child = match hit {
                    Some(hit) => {
                        h.set(hits, &ray, &hit, sp.weight);
                        hits += 1;
                        (next_base + hits - 1) as u32
                    }
                    None => MISS,
                };
            }
            let Some(next) = wave_space(hits) else { break };
            h.resize(&next);
        }
        self.bufs = Some(b);
    }
}

/// The lanes a wave in lanes fills, kept from wave to wave: the hits, the shading kernel's
/// outputs, and the branches' rays and the ray kernel's answers.
#[derive(Debug)]
struct LaneBufs<R: LaneReal> {
    hits: HitLanes<R>,
    shaded: ShadedLanes<R>,
    o: Multi<R::V>,
    d: Multi<R::V>,
    tmin: Multi<R>,
    tmax: Multi<R>,
    ids: Multi<i32>,
    ts: Multi<R>,
    evs: Multi<i32>,
    /// A block's objects the SIMD phase named ([`Scratch::shade_named`]).
    want: Multi<i32>,
}

impl<R: LaneReal> LaneBufs<R> {
    fn new(space: &Space) -> LaneBufs<R> {
        let (v, f) = (Multi::splat(space, R::V::default()), Multi::splat(space, R::ZERO));
        let i = Multi::splat(space, -1);
        LaneBufs {
            hits: HitLanes {
                o: v.clone(),
                d: v.clone(),
                t: f.clone(),
                n: v.clone(),
                obj: i.clone(),
                w: f.clone(),
                ns: v.clone(),
                smooth: Multi::splat(space, false),
            },
            shaded: ShadedLanes::new(space),
            o: v.clone(),
            d: v,
            tmin: f.clone(),
            // Only ever infinite (the branches search the whole ray), so resizing keeps it so.
            tmax: Multi::splat(space, R::INFINITY),
            ids: i.clone(),
            ts: f,
            evs: i.clone(),
            want: i,
        }
    }
}

/// A space of `n` rays or hits on the calling thread (`None` for none).
fn wave_space(n: usize) -> Option<Space> {
    (n > 0).then(|| Space::new_1d(n).and_then(|s| s.with_threads(1)).expect("a wave fits a space"))
}

/// Element `i` of the values stored in `chunks` (a [`Multi`]'s, in VP order).
#[inline(always)]
fn lane<L: multic::Lane>(chunks: &[L], i: usize) -> L::Elem {
    chunks[i / multic::LANES].get_lane(i % multic::LANES)
}

/// Sets element `i` of the values stored in `chunks` (a [`Multi`]'s, in VP order).
#[inline(always)]
fn set_lane<L: multic::Lane>(chunks: &mut [L], i: usize, v: L::Elem) {
    chunks[i / multic::LANES].set_lane(i % multic::LANES, v);
}

impl<R: LaneReal> HitLanes<R> {
    /// These lanes moved onto `space` (as [`Multi::resize`]: the hits below both lengths kept).
    /// The interpolated normals are kept too: they are set for every hit of a wave before it is
    /// shaded where the scene has any, and stay zero where it has none.
    fn resize(&mut self, space: &Space) {
        let v = R::V::default();
        for m in [&mut self.o, &mut self.d, &mut self.n, &mut self.ns] {
            m.resize(space, v);
        }
        self.t.resize(space, R::ZERO);
        self.w.resize(space, R::ZERO);
        self.obj.resize(space, -1);
        self.smooth.resize(space, false);
    }

    /// Sets hit `i`: `ray`'s `hit`, at weight `w`.
    #[inline]
    fn set(&mut self, i: usize, ray: &Ray<R>, hit: &Hit<R>, w: R) {
        set_lane(self.o.chunks_mut(), i, R::v3(ray.o));
        set_lane(self.d.chunks_mut(), i, R::v3(ray.d));
        set_lane(self.t.chunks_mut(), i, hit.t);
        set_lane(self.n.chunks_mut(), i, R::v3(hit.normal));
        set_lane(self.obj.chunks_mut(), i, hit.object as i32);
        set_lane(self.w.chunks_mut(), i, w);
    }

    /// Sets hit `i`'s distance, normal and object to `hit`'s, or to no object for none (its
    /// ray and weight as they are).
    #[inline]
    fn set_hit(&mut self, i: usize, hit: Option<&Hit<R>>) {
        match hit {
            Some(hit) => {
                set_lane(self.t.chunks_mut(), i, hit.t);
                set_lane(self.n.chunks_mut(), i, R::v3(hit.normal));
                set_lane(self.obj.chunks_mut(), i, hit.object as i32);
            }
            None => set_lane(self.obj.chunks_mut(), i, -1),
        }
    }

    /// Hit `i`'s ray and hit, as the scalar tracer has them.
    fn hit(&self, i: usize) -> (Ray<R>, Hit<R>) {
        let ray = Ray { o: R::from_v(lane(self.o.chunks(), i)), d: R::from_v(lane(self.d.chunks(), i)) };
        let hit = Hit {
            t: lane(self.t.chunks(), i),
            object: lane(self.obj.chunks(), i) as usize,
            normal: R::from_v(lane(self.n.chunks(), i)),
        };
        (ray, hit)
    }
}
