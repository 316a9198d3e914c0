//! The hierarchy changes no hit: for every ray, `Accel::Bvh` gives exhaustive search's nearest
//! hit bit for bit (distance, object, normal; ties to the lower index) and the same occlusion,
//! in f32 and f64, over soups of every kind of object at awkward scales, with rays aimed at
//! silhouettes and edges (where a box test that rounds the wrong way would drop a hit). The
//! same rays go through the secondary rays' kernel in lanes (`nearest_ray`), which must name
//! exhaustive search's nearest object and occlusion for every ray it does not defer.

use raytrace::aggregate::{Accel, Aggregate};
use raytrace::geom::csg::Csg;
use raytrace::geom::polygon::newell_normal;
use raytrace::geom::{Prim, Ray, surface_error};
use raytrace::math::{Affine, Real, V3};
use raytrace::simd_phase::{DEFER, LaneReal};

/// xorshift64*: a small, seeded, reproducible stream.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
    fn point(&mut self, s: f64) -> V3<f64> {
        V3::new(self.range(-s, s), self.range(-s, s), self.range(-s, s))
    }
    fn unit(&mut self) -> V3<f64> {
        loop {
            let p = self.point(1.0);
            if p.length() > 0.1 && p.length() < 1.0 {
                return p.normalize();
            }
        }
    }
}

fn sphere(c: V3<f64>, r: f64) -> Csg<f64> {
    Csg::Prim(Prim::Sphere { c, r })
}

/// A random unit axis, or half the time a coordinate axis (either way along it).
fn axis(rng: &mut Rng) -> V3<f64> {
    let k = (rng.next() * 6.0) as usize;
    match k {
        0..=2 => rng.unit(),
        _ => {
            let mut a = [0.0; 3];
            a[k - 3] = if rng.next() < 0.5 { 1.0 } else { -1.0 };
            V3::new(a[0], a[1], a[2])
        }
    }
}

/// NFF's truncated cone as its reader builds it: the cone from `base` along `axis` (radius `r`
/// there, `r_top < r` at the other end) extended to its tip, cut by the slab between the ends.
fn truncated_cone(base: V3<f64>, axis: V3<f64>, r: f64, r_top: f64) -> Csg<f64> {
    let full = axis * (r / (r - r_top));
    let cone = Csg::Prim(Prim::Cone).moved(&Affine::axis_frame(base, full, r));
    let slab = Csg::Prim(Prim::Cylinder).moved(&Affine::axis_frame(base, axis, r));
    Csg::Intersection(Box::new(cone), Box::new(slab))
}

/// Points of a placed primitive worth aiming at, in its own frame: the ends' centres (a cone's
/// tip), points of the ends' rims, the side half way up (a cylinder's and a cone's), the centre.
const PLACED_TARGETS: [[f64; 3]; 7] = [
    [0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [1.0, 0.0, 0.0],
    [0.0, 1.0, -1.0],
    [1.0, 0.5, 0.0],
    [0.5, 0.5, 0.0],
    [0.0, 0.5, 0.0],
];

/// [`PLACED_TARGETS`] of a placed primitive, in the world, or of an intersection's placed
/// operands (a truncated cone's cone and slab).
fn placed_targets(s: &Csg<f64>, out: &mut Vec<V3<f64>>) {
    match s {
        Csg::Transform { to_world, .. } => {
            out.extend(PLACED_TARGETS.map(|[x, y, z]| to_world.point(V3::new(x, y, z))));
        }
        Csg::Intersection(a, b) => {
            placed_targets(a, out);
            placed_targets(b, out);
        }
        _ => {}
    }
}

/// A soup of `n` objects of every kind within `size` of `centre`, with duplicates (exact ties).
fn soup(rng: &mut Rng, n: usize, centre: V3<f64>, size: f64) -> Vec<Csg<f64>> {
    let mut out: Vec<Csg<f64>> = Vec::new();
    while out.len() < n {
        let c = centre + rng.point(size);
        let r = size * 0.02 * (1.0 + 4.0 * rng.next());
        let solid = match out.len() % 10 {
            0..=2 => sphere(c, r),
            3 => {
                let e = V3::new(rng.range(0.1, 1.0), rng.range(0.1, 1.0), rng.range(0.1, 1.0)) * r;
                Csg::Prim(Prim::Cuboid { lo: c - e, hi: c + e })
            }
            // Placed cylinders and cones (NFF's), about random axes and the coordinate axes (where
            // rays along an axis or level with a cap are exact), and truncated cones.
            4 => Csg::Prim(Prim::Cylinder).moved(&Affine::axis_frame(c, axis(rng) * (2.0 * r), r * 0.5)),
            5 => match rng.next() {
                x if x < 0.5 => Csg::Prim(Prim::Cone).moved(&Affine::axis_frame(c, axis(rng) * (2.0 * r), r)),
                _ => truncated_cone(c, axis(rng) * (2.0 * r), r, r * rng.range(0.2, 0.9)),
            },
            6 => {
                let verts = vec![c + rng.point(r), c + rng.point(r), c + rng.point(r)];
                match newell_normal(&verts) {
                    Some(n) => Csg::Polygon { verts, n },
                    None => continue,
                }
            }
            7 => {
                let a = sphere(c, r);
                let b = sphere(c + rng.unit() * r, r * 0.8);
                match rng.next() {
                    x if x < 0.33 => Csg::Difference(Box::new(a), Box::new(b)),
                    x if x < 0.66 => Csg::Intersection(Box::new(a), Box::new(b)),
                    _ => Csg::Union(Box::new(a), Box::new(b)),
                }
            }
            // Boxes sharing faces (boundaries at equal distances), one inside a difference that is
            // itself subtracted (normals flipped twice).
            8 => {
                let e = V3::splat(r);
                let a = Csg::Prim(Prim::Cuboid { lo: c - e, hi: c + e });
                let b = Csg::Prim(Prim::Cuboid { lo: V3::new(c.x, c.y - r, c.z - r), hi: c + e * 2.0 });
                let bite = Csg::Difference(Box::new(b), Box::new(sphere(c + e, r * 0.7)));
                match rng.next() {
                    x if x < 0.33 => Csg::Difference(Box::new(a), Box::new(bite)),
                    x if x < 0.66 => Csg::Union(Box::new(a), Box::new(bite)),
                    _ => Csg::Intersection(Box::new(a), Box::new(bite)),
                }
            }
            // An exact copy of an earlier object: hits tie and the lower index must win.
            _ => out[(rng.next() * out.len() as f64) as usize % out.len()].clone(),
        };
        out.push(solid);
    }
    out
}

/// Points worth aiming at: the objects' silhouettes (sphere rims, box edges and corners,
/// polygon vertices), the centres, and points near them.
fn targets(rng: &mut Rng, solids: &[Csg<f64>], eye: V3<f64>) -> Vec<V3<f64>> {
    let mut out = Vec::new();
    for s in solids {
        match s {
            Csg::Prim(Prim::Sphere { c, r }) => {
                // A point on the rim as seen from the eye: the ray grazes.
                let d = (*c - eye).normalize();
                let side = d.cross(rng.unit()).normalize();
                out.push(*c + side * *r);
                out.push(*c);
            }
            Csg::Prim(Prim::Cuboid { lo, hi }) => {
                out.push(V3::new(lo.x, hi.y, lo.z));
                out.push(V3::new(hi.x, lo.y, rng.range(lo.z, hi.z)));
            }
            Csg::Polygon { verts, .. } => out.extend(verts.iter().copied()),
            Csg::Transform { .. } | Csg::Intersection(..) => placed_targets(s, &mut out),
            _ => {}
        }
    }
    let near: Vec<_> = out.iter().map(|&p| p + rng.point(1e-6 * (1.0 + p.max_abs()))).collect();
    out.extend(near);
    out
}

/// Bits of a hit, for exact comparison.
fn bits<R: Real>(h: Option<raytrace::aggregate::Hit<R>>) -> Option<(u64, usize, [u64; 3])> {
    h.map(|h| {
        (h.t.f64().to_bits(), h.object, [h.normal.x, h.normal.y, h.normal.z].map(|v| v.f64().to_bits()))
    })
}

/// A ray and the interval searched, for the ray kernel.
type Probe<R> = (Ray<R>, R, R);

/// The ray kernel's answers for `probes` over `flat`'s objects, each checked against exhaustive
/// search: the nearest object (unbounded `tmax`) or whether anything blocks (finite `tmax`).
/// Returns how many rays it deferred.
fn kernel_agrees<R: LaneReal>(flat: &Aggregate<R>, probes: &[Probe<R>]) -> usize {
    let space = multic::Space::new_1d(probes.len()).unwrap();
    let terms = raytrace::simd_phase::ray_terms(flat);
    let o = multic::Multi::from_fn(&space, |i| R::v3(probes[i].0.o));
    let d = multic::Multi::from_fn(&space, |i| R::v3(probes[i].0.d));
    let tmin = multic::Multi::from_fn(&space, |i| probes[i].1);
    let tmax = multic::Multi::from_fn(&space, |i| probes[i].2);
    let (mut ids, mut ts, mut evs) = (
        multic::Multi::splat(&space, -1),
        multic::Multi::splat(&space, R::ZERO),
        multic::Multi::splat(&space, -1),
    );
    R::run_rays(&terms, &space, (&o, &d), (&tmin, &tmax), (&mut ids, &mut ts, &mut evs));
    let (ts, evs) = (ts.to_vec(), evs.to_vec());
    let (mut deferred, mut by_boundary) = (0, 0);
    for (i, (&(ray, tmin, tmax), &id)) in probes.iter().zip(ids.as_slice()).enumerate() {
        if id == DEFER {
            deferred += 1;
        } else if tmax < R::INFINITY {
            assert_eq!(id != -1, flat.occluded(&ray, tmin, tmax), "shadow ray {ray:?} {tmin:?}..{tmax:?}");
        } else {
            let want = flat.nearest(&ray, tmin);
            assert_eq!(id, want.map_or(-1, |h| h.object as i32), "ray {ray:?} beyond {tmin:?}");
            // The hit the breadth-first path makes of the kernel's answer: the scalar one, bits
            // and all (distance, normal).
            if let Ok(object) = usize::try_from(id) {
                let got = raytrace::waves::kernel_hit(flat, &terms, object, (ts[i], evs[i]), &ray, tmin);
                assert_eq!(bits(got), bits(want), "the hit of ray {ray:?} beyond {tmin:?} ({:?})", evs[i]);
                by_boundary += usize::from(evs[i] >= 0);
            }
        }
    }
    assert!(by_boundary > 0, "no solid's hit found from its boundary");
    deferred
}

/// Rays through the hierarchy in packets (every size from 1 to a register's worth), each ray's
/// answer exhaustive search's bit for bit: as shadow rays (`occluded_packet`, with and without a
/// hint; the blocker named one that blocks a ray of the packet) and for their nearest hits
/// (`nearest_packet`).
fn packets_agree<R: LaneReal>(bvh: &Aggregate<R>, flat: &Aggregate<R>, probes: &[Probe<R>], objects: usize) {
    let (mut start, mut size, mut blocked_rays) = (0, 1, 0);
    while start < probes.len() {
        let chunk = &probes[start..(start + size).min(probes.len())];
        let hint = (size % 3 == 0).then_some((start % objects) as u32);
        let (blocked, by) = bvh.occluded_packet(chunk, hint);
        for (j, &(ray, tmin, tmax)) in chunk.iter().enumerate() {
            let want = flat.occluded(&ray, tmin, tmax);
            assert_eq!(
                blocked >> j & 1 != 0,
                want,
                "ray {j} of a packet of {}: {ray:?} {tmin:?}..{tmax:?}",
                chunk.len()
            );
            blocked_rays += usize::from(want);
        }
        assert_eq!(blocked >> chunk.len(), 0, "lanes past the packet's rays");
        let mut nearest = Vec::new();
        bvh.nearest_packet(chunk, &mut nearest);
        assert_eq!(nearest.len(), chunk.len());
        for (j, (&(ray, tmin, _), got)) in chunk.iter().zip(nearest).enumerate() {
            assert_eq!(
                bits(got),
                bits(flat.nearest(&ray, tmin)),
                "ray {j} of a packet of {}: {ray:?} beyond {tmin:?}",
                chunk.len()
            );
        }
        assert_eq!(by.is_some(), blocked != 0);
        if let Some(o) = by {
            let blocks = |&(ray, tmin, tmax): &Probe<R>| {
                flat.hit_on(o as usize, &ray, tmin).is_some_and(|h| h.t < tmax)
            };
            assert!(chunk.iter().any(blocks), "object {o} blocks no ray of its packet");
        }
        start += chunk.len();
        size = size % raytrace::aggregate::PACKET + 1;
    }
    assert!(blocked_rays * 5 > probes.len(), "only {blocked_rays} of {} rays blocked", probes.len());
}

/// Rays from `eyes` at every target, and secondary rays leaving each hit; returns how many rays
/// were compared and how many hit.
fn compare<R: LaneReal>(solids: &[Csg<f64>], eyes: &[V3<f64>], rng: &mut Rng) -> (usize, usize) {
    let bvh = Aggregate::<R>::new(solids, Accel::Bvh);
    let flat = Aggregate::<R>::new(solids, Accel::Exhaustive);
    assert!(bvh.bvh_info().is_some() && flat.bvh_info().is_none());
    let (mut rays, mut hits) = (0, 0);
    let mut probes: Vec<Probe<R>> = Vec::new();
    for &eye in eyes {
        for target in targets(rng, solids, eye) {
            let d = target - eye;
            if d.length() == 0.0 {
                continue;
            }
            let ray = Ray { o: eye.cast::<R>(), d: d.normalize().cast::<R>() };
            let (a, b) = (flat.nearest(&ray, R::ZERO), bvh.nearest(&ray, R::ZERO));
            assert_eq!(bits(a), bits(b), "primary ray {ray:?}");
            probes.push((ray, R::ZERO, R::INFINITY));
            // Clipping hits to the objects' boxes drops only hits far outside them: against
            // unclipped exhaustive search, written out here, any other answer is a spurious root.
            let mut raw: Option<(R, usize)> = None;
            for (i, s) in flat.solids().iter().enumerate() {
                if let Some((t, _)) = s.first_hit(&ray, R::ZERO)
                    && raw.is_none_or(|r| t < r.0)
                {
                    raw = Some((t, i));
                }
            }
            if raw.map(|r| r.1) != a.map(|h| h.object) {
                let (t, i) = raw.expect("clipping adds no hit");
                let p = ray.o + ray.d * t;
                let (lo, hi) = raytrace::geom::bounds::bounding_box(&solids[i])
                    .expect("unbounded objects are not clipped");
                let size = (hi - lo).max_abs() + eye.max_abs();
                let outside = (0..3).any(|k| {
                    p.get(k).f64() < lo.get(k) - 1e-3 * size || p.get(k).f64() > hi.get(k) + 1e-3 * size
                });
                assert!(outside, "a hit at {p:?} on object {i}, inside its box {lo:?}..{hi:?}, was clipped");
            }
            rays += 1;
            let Some(h) = a else {
                assert!(!bvh.occluded(&ray, R::ZERO, R::INFINITY));
                continue;
            };
            hits += 1;
            // Beyond exactly the hit's distance: a hit at `tmin` is not beyond it.
            probes.extend([(ray, h.t, R::INFINITY), (ray, h.t, h.t * R::of(2.0))]);
            // Occlusion up to the hit itself, just beyond it, and unbounded.
            for tmax in [h.t, h.t * R::of(1.0 + 1e-6), R::INFINITY] {
                probes.push((ray, R::ZERO, tmax));
                assert_eq!(
                    flat.occluded(&ray, R::ZERO, tmax),
                    bvh.occluded(&ray, R::ZERO, tmax),
                    "{ray:?} to {tmax:?}"
                );
            }
            // A secondary ray off the surface, as the tracer starts one.
            let p = ray.o + ray.d * h.t;
            let err = surface_error(p, flat.error_scale(h.object));
            let nf = if h.normal.dot(ray.d) <= R::ZERO { h.normal } else { -h.normal };
            let dir = (nf + rng.unit().cast::<R>() * R::of(0.9)).normalize();
            let sec = Ray { o: p + nf * err, d: dir };
            assert_eq!(bits(flat.nearest(&sec, err)), bits(bvh.nearest(&sec, err)), "secondary ray {sec:?}");
            assert_eq!(flat.occluded(&sec, err, R::of(1e3)), bvh.occluded(&sec, err, R::of(1e3)));
            probes.extend([(sec, err, R::INFINITY), (sec, err, R::of(1e3))]);
            // And from the hit point itself, into the object and out: its own surface is within
            // `err`, which only `tmin` keeps from counting.
            for d in [dir, -dir] {
                probes.extend([(Ray { o: p, d }, err, R::INFINITY), (Ray { o: p, d }, err, R::of(1e3))]);
            }
            rays += 1;
        }
    }
    packets_agree(&bvh, &flat, &probes, solids.len());
    // Again with the rays shuffled: packets of unrelated rays part at the first nodes, so rays
    // go on alone (`SOLO_RAYS`) deep in the tree too, not only from the root in packets of one
    // or two.
    let mut shuffled = probes.clone();
    for i in (1..shuffled.len()).rev() {
        shuffled.swap(i, (rng.next() * (i + 1) as f64) as usize % (i + 1));
    }
    packets_agree(&bvh, &flat, &shuffled, solids.len());
    // The kernel decides nearly every ray itself (the soups' trees fit its lanes).
    let deferred = kernel_agrees(&flat, &probes);
    assert!(deferred * 20 <= probes.len(), "{deferred} of {} rays deferred", probes.len());
    (rays, hits)
}

/// A scene's solids and the eyes its rays start from.
type Case = (Vec<Csg<f64>>, Vec<V3<f64>>);

fn scenes(seed: u64) -> Vec<Case> {
    let mut rng = Rng(seed);
    let mut out = Vec::new();
    for (n, centre, size) in [
        (300, V3::splat(0.0), 1.0),
        (200, V3::new(1e4, -3e3, 7e3), 10.0),
        (200, V3::splat(0.0), 1e-3),
        (120, V3::new(0.5, 0.5, 0.5), 1e3),
    ] {
        let mut solids = soup(&mut rng, n, centre, size);
        // An unbounded object too: a ground plane under everything.
        solids.push(Csg::Prim(Prim::Plane { n: V3::new(0.0, 1.0, 0.0), k: centre.y - 2.0 * size }));
        let eyes = vec![centre + V3::new(0.3, 0.2, 4.0) * size, centre + rng.point(0.5 * size), centre];
        out.push((solids, eyes));
    }
    // Placed cylinders and cones along the y axis and level with it, seen from eyes on the axes
    // and level with the caps and rims: rays exactly along a solid's axis (no direction in its
    // cross-section), exactly level with a cap (no direction along the axis), and along a cone's
    // side (its quadratic's leading term zero).
    let y = V3::new(0.0, 1.0, 0.0);
    let x = V3::new(1.0, 0.0, 0.0);
    let solids = vec![
        Csg::Prim(Prim::Cylinder).moved(&Affine::axis_frame(V3::new(0.0, 0.0, 0.0), y * 2.0, 2.0)),
        Csg::Prim(Prim::Cone).moved(&Affine::axis_frame(V3::new(0.0, 4.0, 0.0), y * 2.0, 2.0)),
        truncated_cone(V3::new(0.0, 8.0, 0.0), y * 2.0, 2.0, 1.0),
        Csg::Prim(Prim::Cylinder).moved(&Affine::axis_frame(V3::new(4.0, 0.0, 0.0), x * 2.0, 1.0)),
        Csg::Prim(Prim::Cone).moved(&Affine::axis_frame(V3::new(4.0, 4.0, 0.0), x * 2.0, 2.0)),
        truncated_cone(V3::new(4.0, 8.0, 0.0), -x * 2.0, 2.0, 0.5),
        Csg::Prim(Prim::Cylinder).moved(&Affine::axis_frame(V3::new(0.0, 12.0, 0.0), y * 2.0, 2.0)),
        truncated_cone(V3::new(0.0, 14.0, 0.0), y * 2.0, 2.0, 1.0),
        Csg::Prim(Prim::Plane { n: y, k: -3.0 }),
    ];
    let eyes = vec![
        V3::new(0.0, 20.0, 0.0),
        V3::new(0.0, -2.0, 0.0),
        V3::new(9.0, 0.0, 0.0),
        V3::new(-3.0, 2.0, 0.0),
        V3::new(0.0, 4.0, 7.0),
        V3::new(6.0, 3.0, 0.0),
        V3::new(0.0, 6.0, 2.0),
        V3::new(-4.0, 10.0, 0.0),
    ];
    out.push((solids, eyes));
    out
}

/// Every scene's rays in precision `R`, checked not vacuous: about half the aimed rays hit
/// something (measured 47%).
fn every_scene<R: LaneReal>(scene_seed: u64, ray_seed: u64) {
    let mut rng = Rng(ray_seed);
    let (mut rays, mut hits) = (0, 0);
    for (solids, eyes) in scenes(scene_seed) {
        let (r, h) = compare::<R>(&solids, &eyes, &mut rng);
        (rays, hits) = (rays + r, hits + h);
    }
    assert!(rays > 5000 && hits * 3 > rays, "{hits} hits of {rays} rays");
}

#[test]
fn the_hierarchy_changes_no_hit_in_f32() {
    every_scene::<f32>(5, 17);
}

#[test]
fn the_hierarchy_changes_no_hit_in_f64() {
    every_scene::<f64>(9, 23);
}

#[test]
fn a_huge_flat_scene_of_spheres_builds_and_agrees() {
    // 20,000 small spheres on a grid, seen from above at a grazing angle.
    let mut solids = Vec::new();
    for i in 0..20_000 {
        let (x, z) = ((i % 200) as f64, (i / 200) as f64);
        solids.push(sphere(V3::new(x, 0.0, z), 0.45));
    }
    let bvh = Aggregate::<f32>::new(&solids, Accel::Bvh);
    let flat = Aggregate::<f32>::new(&solids, Accel::Exhaustive);
    let info = bvh.bvh_info().unwrap();
    assert_eq!((info.objects, info.unbounded), (20_000, 0));
    let mut rng = Rng(3);
    for _ in 0..300 {
        let o = V3::new(rng.range(-10.0, 210.0), rng.range(0.5, 3.0), -5.0);
        let t = V3::new(rng.range(0.0, 200.0), 0.0, rng.range(0.0, 100.0));
        let ray = Ray { o: o.cast::<f32>(), d: (t - o).normalize().cast::<f32>() };
        assert_eq!(bits(flat.nearest(&ray, 0.0)), bits(bvh.nearest(&ray, 0.0)), "{ray:?}");
    }
}

/// Where two primitives of a tree end at the same distance (a union of a sphere with itself),
/// the ray kernel names no boundary and the hit is searched again; where one primitive's end
/// bounds the tree alone, it names that end. Either way the hit is the scalar tracer's.
#[test]
fn a_boundary_two_primitives_share_is_left_to_the_scalar_tracer() {
    let s = || sphere(V3::new(0.0, 0.0, -5.0), 1.0);
    let solids = [
        Csg::Union(Box::new(s()), Box::new(s())),
        Csg::Union(
            Box::new(sphere(V3::new(3.0, 0.0, -5.0), 1.0)),
            Box::new(sphere(V3::new(3.5, 0.0, -5.0), 1.0)),
        ),
    ];
    let flat = Aggregate::<f32>::new(&solids, Accel::Exhaustive);
    let terms = raytrace::simd_phase::ray_terms(&flat);
    let rays: Vec<Ray<f32>> = (0..64)
        .map(|i| {
            let x = -0.6 + 4.6 * i as f64 / 63.0;
            let d = V3::<f64>::new(x, 0.05, -5.0).normalize();
            Ray { o: V3::new(0.0, 0.1, 0.0).cast(), d: d.cast() }
        })
        .collect();
    let space = multic::Space::new_1d(rays.len()).unwrap();
    let o = multic::Multi::from_fn(&space, |i| f32::v3(rays[i].o));
    let d = multic::Multi::from_fn(&space, |i| f32::v3(rays[i].d));
    let (tmin, tmax) = (multic::Multi::splat(&space, 0.0), multic::Multi::splat(&space, f32::INFINITY));
    let (mut ids, mut ts, mut evs) = (
        multic::Multi::splat(&space, -1),
        multic::Multi::splat(&space, 0.0),
        multic::Multi::splat(&space, -1),
    );
    f32::run_rays(&terms, &space, (&o, &d), (&tmin, &tmax), (&mut ids, &mut ts, &mut evs));
    let mut seen = [0; 2];
    for (i, ray) in rays.iter().enumerate() {
        let (id, t, ev) = (ids.as_slice()[i], ts.get(i).unwrap(), evs.as_slice()[i]);
        let Ok(object) = usize::try_from(id) else { continue };
        seen[object] += 1;
        assert_eq!(ev < 0, object == 0, "ray {i} on object {object}: boundary {ev}");
        let got = raytrace::waves::kernel_hit(&flat, &terms, object, (t, ev), ray, 0.0);
        assert_eq!(bits(got), bits(flat.nearest(ray, 0.0)), "ray {i}");
    }
    assert!(seen[0] > 5 && seen[1] > 5, "{seen:?}");
}
