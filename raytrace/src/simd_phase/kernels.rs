//! The SIMD phase's kernels in the kernel language, written once and instantiated in f32 lanes
//! ([`lanes32`]) and f64 lanes ([`lanes64`]). Each repeats the scalar tracer's arithmetic of its
//! precision operation for operation; the comments name the scalar function each part repeats.

use multic::{Multi, Space};

use super::terms::*;
use super::{DEFER, LaneReal};
use crate::math::V3;
use crate::scene::Compiled;

/// The kernels, written once and instantiated in f32 lanes ([`lanes32`]) and f64 lanes
/// ([`lanes64`]).
macro_rules! phase_kernels {
    ($m:ident, $f:ident, $v:ident, $doc:literal) => {
        #[doc = $doc]
        pub mod $m {
            use super::*;
            // The shading kernel's tables of vectors name the type as the kernel language does.
            use glam::$v;

            multic::kernel! {
                /// The unit primary direction of pixel (x0, y0) + pcoord, as `Compiled::primary_dir`
                /// computes it (the sums are exact in f64).
                fn primary_dir(
                    forward: uni $v, right: uni $v, up: uni $v, width: uni f64, height: uni f64,
                    x0: uni f64, y0: uni f64,
                ) -> multi $v {
                    let u = ((2.0 * ((pcoord(0) as f64) + x0 + 0.5)) * (1.0 / width) - 1.0) as $f;
                    let v = (1.0 - (2.0 * ((pcoord(1) as f64) + y0 + 0.5)) * (1.0 / height)) as $f;
                    let d0 = forward + right * u + up * v;
                    d0 * (1.0 / length(d0))
                }

                /// `m d` for the rows of a linear map, as `math::Affine::vector` computes it (unfused).
                fn row_map(r0: uni $v, r1: uni $v, r2: uni $v, d: multi $v) -> multi $v {
                    vec3(r0.x * d.x + r0.y * d.y + r0.z * d.z, r1.x * d.x + r1.y * d.y + r1.z * d.z,
                        r2.x * d.x + r2.y * d.y + r2.z * d.z)
                }

                /// One Newton step of `geom::cone_span` on the cone's implicit function at distance `t`
                /// along the local ray `o + d t`.
                fn cone_polish(o: multi $v, d: multi $v, t: multi $f, far: uni $f) -> multi $f {
                    let px = o.x + d.x * t;
                    let py = o.y + d.y * t;
                    let pz = o.z + d.z * t;
                    let f = px * px + pz * pz - (1.0 - py) * (1.0 - py);
                    let df = 2.0 * (px * d.x + pz * d.z + (1.0 - py) * d.y);
                    select(df != 0.0 && abs(f) < far, t - f / df, t)
                }

                /// Per pixel, the object index (`id`) of the nearest sphere hit by the primary ray (-1 for none;
                /// the first in list order on ties, so a list in scene order breaks them by index), into
                /// `ids`; per `tile` x `tile` tile, whether any ray hits.
                pub fn nearest_sphere(
                    spheres: uni &[SphereTerms<$f>], forward: uni $v, right: uni $v, up: uni $v,
                    width: uni f64, height: uni f64, x0: uni f64, y0: uni f64, far: uni $f, tile: uni usize,
                    ids: mut multi i32,
                ) -> uni Vec<bool> {
                    let d = primary_dir(forward, right, up, width, height, x0, y0);
                    let best = far;
                    let id = -1;
                    for k in 0..spheres.len() {
                        let s = spheres[k];
                        // `geom::sphere_roots`: b = -f.d, the squared distance from the centre to the line
                        // as |f + b d|^2, the stable root pair q and cc / q.
                        let b = -dot(d, s.f);
                        let g = s.f + d * b;
                        let disc = s.r2 - dot(g, g);
                        if disc >= 0.0 {
                            let sq = sqrt(disc);
                            let q = select(b < 0.0, b - sq, b + sq);
                            let a = s.cc / q;
                            let t0 = select(a <= q, a, q);
                            let t1 = select(a <= q, q, a);
                            // `csg::first_boundary` beyond 0; a ray tangent at the eye (q = 0) has none.
                            let near_ok = t0 > 0.0 && t0 < far;
                            let t = select(near_ok, t0, t1);
                            if q != 0.0 && (near_ok || (t1 > 0.0 && t1 < far)) && t < best {
                                best = t;
                                id = s.id;
                            }
                        }
                    }
                    ids = id;
                    (|= id >= 0 per tile, tile)
                }

                /// `geom::sphere_roots` of a ray (unit direction `ld`) whose origin is `f` from the centre,
                /// with `cc` the product of the roots, as `(|f| - r)(|f| + r)`: `(t0, t1, 0)` by the
                /// geometric discriminant and the stable root pair (both 0 for a ray tangent at its origin),
                /// `(far, far, 0)` where the line misses.
                fn sphere_core(f: multi $v, r2: uni $f, cc: multi $f, ld: multi $v, far: uni $f) -> multi $v {
                    let b = -dot(ld, f);
                    let g = f + ld * b;
                    let disc = r2 - dot(g, g);
                    let sq = sqrt(disc);
                    let q = select(b < 0.0, b - sq, b + sq);
                    let a = cc / q;
                    let t0 = select(q == 0.0, 0.0, select(a <= q, a, q));
                    let t1 = select(q == 0.0, 0.0, select(a <= q, q, a));
                    vec3(select(disc >= 0.0, t0, far), select(disc >= 0.0, t1, far), 0.0)
                }

                /// `geom::plane_span` of the half-space with normal `n`, `dist` = `k - n . o` (positive with
                /// the origin inside): entered or left at one crossing, as [`sphere_core`] reports spans.
                fn plane_core(n: uni $v, dist: multi $f, ld: multi $v, far: uni $f) -> multi $v {
                    let dn = dot(ld, n);
                    let t = dist / dn;
                    let hit = dn != 0.0 || dist >= 0.0;
                    vec3(select(hit, select(dn < 0.0, t, -far), far), select(hit, select(dn > 0.0, t, far), far), 0.0)
                }

                /// `geom::box_span` of the box `lo..hi` taken relative to the ray's origin, `out_*` saying
                /// whether the origin lies outside each slab: the slabs in x, y, z order, each skipped when
                /// the ray is parallel to it (and missed when the origin is outside it).
                fn box_core(
                    lo: multi $v, hi: multi $v, out_x: multi bool, out_y: multi bool, out_z: multi bool,
                    ld: multi $v, far: uni $f,
                ) -> multi $v {
                    let near = -far;
                    let away = far;
                    let px = ld.x == 0.0;
                    let ix = 1.0 / ld.x;
                    let nx = lo.x * ix;
                    let fx = hi.x * ix;
                    let sx = nx > fx;
                    let ax = select(sx, fx, nx);
                    let bx1 = select(sx, nx, fx);
                    near = select(!px && ax > near, ax, near);
                    away = select(!px && bx1 < away, bx1, away);
                    let py = ld.y == 0.0;
                    let iy = 1.0 / ld.y;
                    let ny = lo.y * iy;
                    let fy = hi.y * iy;
                    let sy = ny > fy;
                    let ay = select(sy, fy, ny);
                    let by = select(sy, ny, fy);
                    near = select(!py && ay > near, ay, near);
                    away = select(!py && by < away, by, away);
                    let pz = ld.z == 0.0;
                    let iz = 1.0 / ld.z;
                    let nz = lo.z * iz;
                    let fz = hi.z * iz;
                    let sz = nz > fz;
                    let az = select(sz, fz, nz);
                    let bz = select(sz, nz, fz);
                    near = select(!pz && az > near, az, near);
                    away = select(!pz && bz < away, bz, away);
                    let hit = !((px && out_x) || (py && out_y) || (pz && out_z) || near > away);
                    vec3(select(hit, near, far), select(hit, away, far), 0.0)
                }

                /// `geom::cylinder_span` of the canonical capped cylinder from the local origin `o`
                /// (`neg_oy` = `-o.y`, `one_oy` = `1 - o.y`, `c` the side's root product, `out_slab` /
                /// `out_side`: the origin outside the cap slab / the tube): the cap slab, then the side
                /// circle in the xz-plane by the geometric discriminant and the stable root pair.
                fn cylinder_core(
                    o: multi $v, neg_oy: multi $f, one_oy: multi $f, c: multi $f, out_slab: multi bool,
                    out_side: multi bool, ld: multi $v, far: uni $f,
                ) -> multi $v {
                    let flat = ld.y == 0.0;
                    let sa = neg_oy / ld.y;
                    let sb = one_oy / ld.y;
                    let s0 = select(flat, -far, select(sa <= sb, sa, sb));
                    let s1 = select(flat, far, select(sa <= sb, sb, sa));
                    let len2 = sqrt(ld.x * ld.x + ld.z * ld.z);
                    let axial = len2 == 0.0;
                    let ux = ld.x / len2;
                    let uz = ld.z / len2;
                    let b = -(o.x * ux + o.z * uz);
                    let gx = o.x + ux * b;
                    let gz = o.z + uz * b;
                    let disc = 1.0 - (gx * gx + gz * gz);
                    let sq = sqrt(disc);
                    let q = select(b < 0.0, b - sq, b + sq);
                    let qa = select(q == 0.0, 0.0, c / q);
                    let qz = select(q == 0.0, 0.0, q);
                    let sw = qa > qz;
                    let a1 = select(sw, qz, qa) / len2;
                    let z1 = select(sw, qa, qz) / len2;
                    let t0 = select(!axial && a1 > s0, a1, s0);
                    let t1 = select(!axial && z1 < s1, z1, s1);
                    let hit = !((flat && out_slab) || (axial && out_side) || (!axial && disc < 0.0) || !(t0 <= t1));
                    vec3(select(hit, t0, far), select(hit, t1, far), 0.0)
                }

                /// `geom::cone_span` of the canonical capped cone from the local origin `o` (terms as
                /// [`cylinder_core`]'s; `c` the quadratic's constant term, `c_pos` = `!(c <= 0)`): the
                /// quadratic x^2 + z^2 - (1 - y)^2 along the ray, its linear and no-crossing cases, the
                /// stable roots polished by a Newton step, the lower nappe, then the cap slab.
                fn cone_core(
                    o: multi $v, neg_oy: multi $f, one_oy: multi $f, c: multi $f, out_slab: multi bool,
                    c_pos: multi bool, ld: multi $v, far: uni $f,
                ) -> multi $v {
                    let flat = ld.y == 0.0;
                    let sa = neg_oy / ld.y;
                    let sb = one_oy / ld.y;
                    let s0 = select(flat, -far, select(sa <= sb, sa, sb));
                    let s1 = select(flat, far, select(sa <= sb, sb, sa));
                    let a = ld.x * ld.x + ld.z * ld.z - ld.y * ld.y;
                    let b = 2.0 * (o.x * ld.x + o.z * ld.z + one_oy * ld.y);
                    let lin = a == 0.0;
                    let tl = -c / b;
                    let lin0 = select(b == 0.0 || b > 0.0, -far, tl);
                    let lin1 = select(b == 0.0, far, select(b > 0.0, tl, far));
                    let lin_none = b == 0.0 && c_pos;
                    let disc = b * b - 4.0 * a * c;
                    let neg = disc < 0.0;
                    let sq = sqrt(disc);
                    let q = select(b < 0.0, (-(b - sq)) * 0.5, (-(b + sq)) * 0.5);
                    let ra = cone_polish(o, ld, q / a, far);
                    let rb = cone_polish(o, ld, select(q == 0.0, 0.0, c / q), far);
                    let r0 = select(ra > rb, rb, ra);
                    let r1 = select(ra > rb, ra, rb);
                    let mid_low = o.y + ld.y * (0.5 * (r0 + r1)) <= 1.0;
                    let low0 = o.y + ld.y * (r0 - max(abs(r0), 1.0)) <= 1.0;
                    let low1 = o.y + ld.y * (r1 + max(abs(r1), 1.0)) <= 1.0;
                    let one = a > 0.0;
                    let q0 = select(neg, -far, select(one, r0, select(low0, -far, r1)));
                    let q1 = select(neg, far, select(one, r1, select(low0, r0, far)));
                    let quad_none = (neg && one) || (!neg && one && !mid_low) || (!neg && !one && !low0 && !low1);
                    let i0 = select(lin, lin0, q0);
                    let i1 = select(lin, lin1, q1);
                    let t0 = select(i0 > s0, i0, s0);
                    let t1 = select(i1 < s1, i1, s1);
                    let hit = !((flat && out_slab) || (lin && lin_none) || (!lin && quad_none) || !(t0 <= t1));
                    vec3(select(hit, t0, far), select(hit, t1, far), 0.0)
                }

                /// A primitive's span in its own frame brought back to world distances: divided by the
                /// local direction's length `len`, none for a degenerate direction (`csg::Csg::spans` of a
                /// transform).
                fn placed_span(sp: multi $v, len: multi $f, far: uni $f) -> multi $v {
                    let ok = len != 0.0 && len < far;
                    vec3(select(ok, sp.x / len, far), select(ok, sp.y / len, far), 0.0)
                }

                /// The span of the primary ray (direction `d` from the eye) inside one primitive of a
                /// solid: `(t0, t1, 0)` in world distances, `(far, far, 0)` where the ray's line misses it,
                /// repeating `geom::Prim::span` (and `csg::Csg::spans` of a transform) operation for
                /// operation, from the eye's terms. `lf` says which primitive, in which of the lists, and
                /// its frame.
                fn leaf_span(
                    lf: uni LeafTerms<$f>, spheres: uni &[SphereTerms<$f>], planes: uni &[PlaneTerms<$f>], boxes: uni &[BoxTerms<$f>],
                    cylinders: uni &[CylinderTerms<$f>], cones: uni &[ConeTerms<$f>], d: multi $v, far: uni $f,
                ) -> multi $v {
                    // Into the primitive's frame: the direction by the linear part's rows (unfused sums),
                    // its length, the unit local direction; distances are divided by the length at the end.
                    let ld = d;
                    let len: multi $f = 1.0;
                    if lf.placed {
                        let l = row_map(lf.r0, lf.r1, lf.r2, d);
                        len = length(l);
                        ld = l * (1.0 / len);
                    }
                    let sp = vec3(far, far, 0.0);
                    if lf.kind == LEAF_SPHERE {
                        let s = spheres[lf.index];
                        sp = sphere_core(s.f, s.r2, s.cc, ld, far);
                    } else if lf.kind == LEAF_PLANE {
                        let p = planes[lf.index];
                        sp = plane_core(p.n, p.dist, ld, far);
                    } else if lf.kind == LEAF_BOX {
                        let bx = boxes[lf.index];
                        sp = box_core(bx.lo, bx.hi, bx.out_x, bx.out_y, bx.out_z, ld, far);
                    } else if lf.kind == LEAF_CYLINDER {
                        let cy = cylinders[lf.index];
                        sp = cylinder_core(cy.o, cy.neg_oy, cy.one_oy, cy.c, cy.out_slab, cy.out_side, ld, far);
                    } else if lf.kind == LEAF_CONE {
                        let co = cones[lf.index];
                        sp = cone_core(co.o, co.neg_oy, co.one_oy, co.c, co.out_slab, co.c_pos, ld, far);
                    }
                    if lf.placed {
                        sp = placed_span(sp, len, far);
                    }
                    sp
                }

                /// [`leaf_span`] for a ray from any origin `o`: the origin's terms computed per lane from
                /// the primitive's own parameters, as `compile::terms` computes the eye's.
                fn leaf_span_at(
                    lf: uni RayLeaf<$f>, spheres: uni &[RaySphere<$f>], planes: uni &[RayPlane<$f>], boxes: uni &[RayBox<$f>],
                    o: multi $v, d: multi $v, far: uni $f,
                ) -> multi $v {
                    let ld = d;
                    let lo = o;
                    let len: multi $f = 1.0;
                    if lf.placed {
                        let l = row_map(lf.r0, lf.r1, lf.r2, d);
                        len = length(l);
                        ld = l * (1.0 / len);
                        lo = row_map(lf.r0, lf.r1, lf.r2, o) + lf.t;
                    }
                    let sp = vec3(far, far, 0.0);
                    if lf.kind == LEAF_SPHERE {
                        let s = spheres[lf.index];
                        let f = lo - s.c;
                        let fl = length(f);
                        sp = sphere_core(f, s.r2, (fl - s.r) * (fl + s.r), ld, far);
                    } else if lf.kind == LEAF_PLANE {
                        let p = planes[lf.index];
                        sp = plane_core(p.n, p.k - dot(p.n, lo), ld, far);
                    } else if lf.kind == LEAF_BOX {
                        let bx = boxes[lf.index];
                        let out_x = lo.x < bx.lo.x || lo.x > bx.hi.x;
                        let out_y = lo.y < bx.lo.y || lo.y > bx.hi.y;
                        let out_z = lo.z < bx.lo.z || lo.z > bx.hi.z;
                        sp = box_core(bx.lo - lo, bx.hi - lo, out_x, out_y, out_z, ld, far);
                    } else if lf.kind == LEAF_CYLINDER {
                        let rr = lo.x * lo.x + lo.z * lo.z;
                        let fl = sqrt(rr);
                        let out_slab = !(lo.y >= 0.0 && lo.y <= 1.0);
                        sp = cylinder_core(lo, -lo.y, 1.0 - lo.y, (fl - 1.0) * (fl + 1.0), out_slab, rr > 1.0, ld, far);
                    } else if lf.kind == LEAF_CONE {
                        let w = 1.0 - lo.y;
                        let c = lo.x * lo.x + lo.z * lo.z - w * w;
                        let out_slab = !(lo.y >= 0.0 && lo.y <= 1.0);
                        sp = cone_core(lo, -lo.y, w, c, out_slab, !(c <= 0.0), ld, far);
                    }
                    if lf.placed {
                        sp = placed_span(sp, len, far);
                    }
                    sp
                }

                /// Per pixel, the nearest object among the spheres, planes, polygons and solids (boxes,
                /// placed primitives, CSG trees) (-1 for none), or
                /// [`DEFER`] where the ray meets one of `bounds` no farther than that, into `ids`; per
                /// `tile` x `tile` tile, whether any ray hits or is deferred. Objects are compared by
                /// distance, then by index, so the order of the lists does not matter.
                pub fn nearest_object(
                    spheres: uni &[SphereTerms<$f>], planes: uni &[PlaneTerms<$f>], polygons: uni &[PolygonTerms<$f>],
                    edges: uni &[EdgeTerms<$f>], solids: uni &[SolidTerms], solid_clips: uni &[BoundTerms<$f>],
                    shrink: uni $f, grow: uni $f, slack: uni $f, huge: uni $f, leaves: uni &[LeafTerms<$f>],
                    leaf_spheres: uni &[SphereTerms<$f>], leaf_planes: uni &[PlaneTerms<$f>], leaf_boxes: uni &[BoxTerms<$f>],
                    leaf_cylinders: uni &[CylinderTerms<$f>], leaf_cones: uni &[ConeTerms<$f>], ops: uni &[CsgOp],
                    bounds: uni &[BoundTerms<$f>], eye: uni $v, forward: uni $v,
                    right: uni $v, up: uni $v,
                    width: uni f64, height: uni f64, x0: uni f64, y0: uni f64, far: uni $f, tile: uni usize,
                    ids: mut multi i32,
                ) -> uni Vec<bool> {
                    let d = primary_dir(forward, right, up, width, height, x0, y0);
                    let best = far;
                    let id = -1;
                    for k in 0..spheres.len() {
                        // As in `nearest_sphere`, with ties broken by object index.
                        let s = spheres[k];
                        let b = -dot(d, s.f);
                        let g = s.f + d * b;
                        let disc = s.r2 - dot(g, g);
                        if disc >= 0.0 {
                            let sq = sqrt(disc);
                            let q = select(b < 0.0, b - sq, b + sq);
                            let a = s.cc / q;
                            let t0 = select(a <= q, a, q);
                            let t1 = select(a <= q, q, a);
                            let near_ok = t0 > 0.0 && t0 < far;
                            let t = select(near_ok, t0, t1);
                            if q != 0.0 && (near_ok || (t1 > 0.0 && t1 < far)) && (t < best || (t == best && s.id < id)) {
                                best = t;
                                id = s.id;
                            }
                        }
                    }
                    for k in 0..planes.len() {
                        // `geom::plane_span`, then its first boundary beyond 0: one finite crossing.
                        let p = planes[k];
                        let dn = dot(d, p.n);
                        let t = p.dist / dn;
                        if dn != 0.0 && t > 0.0 && t < far && (t < best || (t == best && p.id < id)) {
                            best = t;
                            id = p.id;
                        }
                    }
                    // The reciprocal direction, once per pixel, for the bounds' slabs.
                    let ix = 1.0 / d.x;
                    let iy = 1.0 / d.y;
                    let iz = 1.0 / d.z;
                    let defer = false;
                    // The clip boxes' reciprocal direction: `aggregate::RayBoxes`' (a zero component
                    // becomes a huge finite value).
                    let jx = select(d.x == 0.0, huge, 1.0 / d.x);
                    let jy = select(d.y == 0.0, huge, 1.0 / d.y);
                    let jz = select(d.z == 0.0, huge, 1.0 / d.z);
                    for k in 0..solids.len() {
                        // Boxes, placed primitives and CSG trees: every primitive's span, then the nearest
                        // boundary within the solid's clip box (see `SolidTerms`, `Aggregate::clip_box`).
                        let so = solids[k];
                        let cb = solid_clips[k];
                        // `RayBoxes::interval`, operation for operation.
                        let ax = select(d.x >= 0.0, cb.lo.x * jx, cb.hi.x * jx);
                        let bx = select(d.x >= 0.0, cb.hi.x * jx, cb.lo.x * jx);
                        let ay = select(d.y >= 0.0, cb.lo.y * jy, cb.hi.y * jy);
                        let by = select(d.y >= 0.0, cb.hi.y * jy, cb.lo.y * jy);
                        let az = select(d.z >= 0.0, cb.lo.z * jz, cb.hi.z * jz);
                        let bz = select(d.z >= 0.0, cb.hi.z * jz, cb.lo.z * jz);
                        let cn = ax;
                        cn = select(ay > cn, ay, cn);
                        cn = select(az > cn, az, cn);
                        let cf = bx;
                        cf = select(by < cf, by, cf);
                        cf = select(bz < cf, bz, cf);
                        let cnear = cn * shrink - slack;
                        let cfar = cf * grow + slack;
                        let from = select(cnear > 0.0, cnear, 0.0 as $f);
                        // Only where the clip box's interval is not empty and does not begin past the
                        // best hit so far (the widened interval holds the exact one, so the solid
                        // cannot win elsewhere), as `nearest_ray` does; a chunk with no such lane
                        // skips the program.
                        if from <= cfar && from <= best {
                            let los = [0.0 as $f; MAX_LEAVES];
                            let his = [0.0 as $f; MAX_LEAVES];
                            let bad = false;
                            let live = false;
                            for l in so.first_leaf..so.end_leaf {
                                let sp = leaf_span(leaves[l], leaf_spheres, leaf_planes, leaf_boxes, leaf_cylinders, leaf_cones, d, far);
                                los[l - so.first_leaf] = sp.x;
                                his[l - so.first_leaf] = sp.y;
                                bad = bad || sp.x != sp.x || sp.y != sp.y;
                                live = live || sp.x < far;
                            }
                            let t = far;
                            if so.single {
                                // `csg::first_boundary` beyond the clip box's entry.
                                let t0 = los[0];
                                let t1 = his[0];
                                t = select(t0 > from && t0 < far, t0, select(t1 > from && t1 < far, t1, far));
                            } else if live {
                                // `csg::combine`'s sweep, pointwise: the tree's boundaries are some of its
                                // primitives', and one at distance v is where the tree's inside-ness just before
                                // v differs from just after it (every boundary at v applied together). Each
                                // primitive's are `t0 < v <= t1` and `t0 <= v < t1`; the postfix program
                                // combines them on a stack whose slots are fixed in advance.
                                let after = [false; MAX_LEAVES];
                                let before = [false; MAX_LEAVES];
                                for c in 0..2 * (so.end_leaf - so.first_leaf) {
                                    let v = los[c / 2];
                                    if c % 2 == 1 {
                                        v = his[c / 2];
                                    }
                                    for p in so.first_op..so.end_op {
                                        let op = ops[p];
                                        let st = op.slot;
                                        if op.kind == OP_LEAF {
                                            let a = los[op.leaf];
                                            let b = his[op.leaf];
                                            after[st] = a <= v && v < b;
                                            before[st] = a < v && v <= b;
                                        } else if op.kind == OP_UNION {
                                            after[st] = after[st] || after[st + 1];
                                            before[st] = before[st] || before[st + 1];
                                        } else if op.kind == OP_INTERSECTION {
                                            after[st] = after[st] && after[st + 1];
                                            before[st] = before[st] && before[st + 1];
                                        } else {
                                            after[st] = after[st] && !after[st + 1];
                                            before[st] = before[st] && !before[st + 1];
                                        }
                                    }
                                    let edge = after[0] != before[0];
                                    t = select(edge && v > from && v < t, v, t);
                                }
                            }
                            if !bad && t < far && from <= cfar && t <= cfar && (t < best || (t == best && so.id < id)) {
                                best = t;
                                id = so.id;
                            }
                            // A primitive's span the sweep could not order (NaN): the MIMD phase decides.
                            defer = defer || bad;
                        }
                    }
                    for k in 0..polygons.len() {
                        // `csg::polygon_hit`: the plane's distance, the hit point projected on two axes, and
                        // the even-odd crossing test over the edges.
                        let pg = polygons[k];
                        let dn = dot(pg.n, d);
                        let t = pg.num / dn;
                        let p = eye + d * t;
                        let px = dot(p, pg.ex);
                        let py = dot(p, pg.ey);
                        let inside = false;
                        // The edges only where the hit could win and an edge could cross its line
                        // (outside the vertices' range of py none does): the same answers, and a
                        // chunk with no such lane skips the loop.
                        if dn != 0.0 && abs(t) < far && t > 0.0 && t <= best && py >= pg.ylo && py < pg.yhi {
                            for e in pg.first..pg.end {
                                let ed = edges[e];
                                let above_i = ed.yi > py;
                                let above_j = ed.yj > py;
                                if ((above_i && !above_j) || (!above_i && above_j)) && px < (ed.xj - ed.xi) * (py - ed.yi) / (ed.yj - ed.yi) + ed.xi {
                                    inside = !inside;
                                }
                            }
                        }
                        if inside && dn != 0.0 && abs(t) < far && t > 0.0 && (t < best || (t == best && pg.id < id)) {
                            best = t;
                            id = pg.id;
                        }
                    }
                    for k in 0..bounds.len() {
                        // The slab test on the grown box; a parallel ray inside a slab gets -inf..inf from
                        // it, outside it an empty interval, so no case needs a branch.
                        let bb = bounds[k];
                        let enter = max(max(min(bb.lo.x * ix, bb.hi.x * ix), min(bb.lo.y * iy, bb.hi.y * iy)), min(bb.lo.z * iz, bb.hi.z * iz));
                        let leave = min(min(max(bb.lo.x * ix, bb.hi.x * ix), max(bb.lo.y * iy, bb.hi.y * iy)), max(bb.lo.z * iz, bb.hi.z * iz));
                        if !(enter > leave) && !(leave < 0.0) && !(enter > best) {
                            defer = true;
                        }
                    }
                    ids = select(defer, DEFER, id);
                    (|= (defer || id >= 0) per tile, tile)
                }

                /// Per ray (origin `o`, unit direction `d`), the nearest object hit beyond `tmin` and before
                /// `tmax` (-1 for none), or [`DEFER`] where the ray may meet, no farther than that, an
                /// object without terms in lanes: [`crate::aggregate::Aggregate::nearest`] of a ray from
                /// anywhere, operation for operation (a shadow ray passes the light's distance as `tmax`:
                /// any id but -1 means blocked). Objects are compared by distance, then by index. Unless
                /// `every`, only object `want` is searched (no object for -1), and no object without terms
                /// defers the ray: the hit on that object alone, as `Aggregate::hit_on` finds it (an
                /// object whose test no lane of a register wants is skipped for the register). Where
                /// `any` (a shadow ray), a ray is searched no further once an object blocks it: its id
                /// is then that object's, not always the nearest's, and once every lane of a register
                /// is blocked the register skips the guarded part of each remaining object's test (what
                /// comes before the guard, a sphere's discriminant or a plane's distance, still runs).
                fn ray_id(
                    spheres: uni &[RaySphere<$f>], planes: uni &[RayPlane<$f>], polygons: uni &[RayPolygon<$f>],
                    edges: uni &[EdgeTerms<$f>], solids: uni &[SolidTerms], solid_clips: uni &[RayBox<$f>],
                    widen: uni $f, huge: uni $f, leaves: uni &[RayLeaf<$f>], leaf_spheres: uni &[RaySphere<$f>],
                    leaf_planes: uni &[RayPlane<$f>], leaf_boxes: uni &[RayBox<$f>], ops: uni &[CsgOp],
                    bounds: uni &[RayBox<$f>], o: multi $v, d: multi $v, tmin: multi $f, tmax: multi $f,
                    far: uni $f, every: uni bool, want: multi i32, any: uni bool,
                ) -> multi $v {
                    let best = tmax;
                    let id = -1;
                    // The winning solid's boundary: 2 (its first primitive + k) + end for primitive k's
                    // entry (0) or exit (1); -1 for other objects, or where another primitive's end lies
                    // at the same distance (the scalar tracer then finds the normal).
                    let won = -1;
                    for k in 0..spheres.len() {
                        // `geom::sphere_roots` from this origin, then `csg::first_boundary` beyond `tmin`.
                        let s = spheres[k];
                        let f = o - s.c;
                        let b = -dot(d, f);
                        let g = f + d * b;
                        let disc = s.r2 - dot(g, g);
                        if disc >= 0.0 && (every || s.id == want) && (!any || id == -1) {
                            let fl = length(f);
                            let cc = (fl - s.r) * (fl + s.r);
                            let sq = sqrt(disc);
                            let q = select(b < 0.0, b - sq, b + sq);
                            let a = cc / q;
                            let t0 = select(a <= q, a, q);
                            let t1 = select(a <= q, q, a);
                            let near_ok = t0 > tmin && t0 < far;
                            let t = select(near_ok, t0, t1);
                            if q != 0.0 && (near_ok || (t1 > tmin && t1 < far)) && (t < best || (t == best && s.id < id)) {
                                best = t;
                                id = s.id;
                                won = -1;
                            }
                        }
                    }
                    for k in 0..planes.len() {
                        // `geom::plane_span`, then its one finite crossing beyond `tmin`.
                        let p = planes[k];
                        let dn = dot(d, p.n);
                        let t = (p.k - dot(p.n, o)) / dn;
                        if dn != 0.0 && t > tmin && t < far && (t < best || (t == best && p.id < id)) && (every || p.id == want) && (!any || id == -1) {
                            best = t;
                            id = p.id;
                            won = -1;
                        }
                    }
                    // `aggregate::RayBoxes` of this ray: the reciprocal direction (a zero component
                    // becomes a huge finite value) and the widening's slack.
                    let jx = select(d.x == 0.0, huge, 1.0 / d.x);
                    let jy = select(d.y == 0.0, huge, 1.0 / d.y);
                    let jz = select(d.z == 0.0, huge, 1.0 / d.z);
                    let shrink = 1.0 - widen;
                    let grow = 1.0 + widen;
                    let slack = widen * max(max(abs(o.x), abs(o.y)), abs(o.z));
                    let defer = false;
                    for k in 0..solids.len() {
                        // As in `nearest_object`: every primitive's span from this origin, then the nearest
                        // boundary within the solid's clip box beyond `tmin`.
                        let so = solids[k];
                        if (every || so.id == want) && (!any || id == -1) {
                            let cb = solid_clips[k];
                            let ax = select(d.x >= 0.0, (cb.lo.x - o.x) * jx, (cb.hi.x - o.x) * jx);
                            let bx = select(d.x >= 0.0, (cb.hi.x - o.x) * jx, (cb.lo.x - o.x) * jx);
                            let ay = select(d.y >= 0.0, (cb.lo.y - o.y) * jy, (cb.hi.y - o.y) * jy);
                            let by = select(d.y >= 0.0, (cb.hi.y - o.y) * jy, (cb.lo.y - o.y) * jy);
                            let az = select(d.z >= 0.0, (cb.lo.z - o.z) * jz, (cb.hi.z - o.z) * jz);
                            let bz = select(d.z >= 0.0, (cb.hi.z - o.z) * jz, (cb.lo.z - o.z) * jz);
                            let cn = ax;
                            cn = select(ay > cn, ay, cn);
                            cn = select(az > cn, az, cn);
                            let cf = bx;
                            cf = select(by < cf, by, cf);
                            cf = select(bz < cf, bz, cf);
                            let cnear = cn * shrink - slack;
                            let cfar = cf * grow + slack;
                            let from = select(cnear > tmin, cnear, tmin);
                            if from <= cfar && from < best {
                                let los = [0.0 as $f; MAX_LEAVES];
                                let his = [0.0 as $f; MAX_LEAVES];
                                let bad = false;
                                let live = false;
                                for l in so.first_leaf..so.end_leaf {
                                    let sp = leaf_span_at(leaves[l], leaf_spheres, leaf_planes, leaf_boxes, o, d, far);
                                    los[l - so.first_leaf] = sp.x;
                                    his[l - so.first_leaf] = sp.y;
                                    bad = bad || sp.x != sp.x || sp.y != sp.y;
                                    live = live || sp.x < far;
                                }
                                let t = far;
                                let ev = 0;
                                if so.single {
                                    let t0 = los[0];
                                    let t1 = his[0];
                                    t = select(t0 > from && t0 < far, t0, select(t1 > from && t1 < far, t1, far));
                                    ev = select(t0 > from && t0 < far, 0, 1);
                                } else if live {
                                    // `csg::combine`'s sweep, pointwise, as in `nearest_object`.
                                    let after = [false; MAX_LEAVES];
                                    let before = [false; MAX_LEAVES];
                                    for c in 0..2 * (so.end_leaf - so.first_leaf) {
                                        let v = los[c / 2];
                                        if c % 2 == 1 {
                                            v = his[c / 2];
                                        }
                                        for p in so.first_op..so.end_op {
                                            let op = ops[p];
                                            let st = op.slot;
                                            if op.kind == OP_LEAF {
                                                let a = los[op.leaf];
                                                let b = his[op.leaf];
                                                after[st] = a <= v && v < b;
                                                before[st] = a < v && v <= b;
                                            } else if op.kind == OP_UNION {
                                                after[st] = after[st] || after[st + 1];
                                                before[st] = before[st] || before[st + 1];
                                            } else if op.kind == OP_INTERSECTION {
                                                after[st] = after[st] && after[st + 1];
                                                before[st] = before[st] && before[st + 1];
                                            } else {
                                                after[st] = after[st] && !after[st + 1];
                                                before[st] = before[st] && !before[st + 1];
                                            }
                                        }
                                        let edge = after[0] != before[0];
                                        let take = edge && v > from && v < t;
                                        t = select(take, v, t);
                                        ev = select(take, c as i32, ev);
                                    }
                                }
                                if !bad && t < far && t <= cfar && (t < best || (t == best && so.id < id)) {
                                    let dup = false;
                                    for c in 0..2 * (so.end_leaf - so.first_leaf) {
                                        let v = los[c / 2];
                                        if c % 2 == 1 {
                                            v = his[c / 2];
                                        }
                                        dup = dup || (v == t && (c as i32) != ev);
                                    }
                                    best = t;
                                    id = so.id;
                                    won = select(dup, -1, (2 * so.first_leaf) as i32 + ev);
                                }
                                defer = defer || bad;
                            }
                        }
                    }
                    for k in 0..polygons.len() {
                        // `csg::polygon_hit` from this origin.
                        let pg = polygons[k];
                        let dn = dot(pg.n, d);
                        let t = dot(pg.n, pg.v0 - o) / dn;
                        let p = o + d * t;
                        let px = dot(p, pg.ex);
                        let py = dot(p, pg.ey);
                        let inside = false;
                        // As in `nearest_object`: the edges only where they can matter.
                        if dn != 0.0 && abs(t) < far && t > tmin && t <= best && py >= pg.ylo && py < pg.yhi && (every || pg.id == want) && (!any || id == -1) {
                            for e in pg.first..pg.end {
                                let ed = edges[e];
                                let above_i = ed.yi > py;
                                let above_j = ed.yj > py;
                                if ((above_i && !above_j) || (!above_i && above_j)) && px < (ed.xj - ed.xi) * (py - ed.yi) / (ed.yj - ed.yi) + ed.xi {
                                    inside = !inside;
                                }
                            }
                        }
                        if inside && dn != 0.0 && abs(t) < far && t > tmin && (t < best || (t == best && pg.id < id)) {
                            best = t;
                            id = pg.id;
                            won = -1;
                        }
                    }
                    for k in 0..bounds.len() {
                        // An object without terms: its hits lie inside its clip box's widened interval
                        // (`Aggregate::clip_box`), so the ray is deferred where that interval meets
                        // `tmin..=best` (where every object is searched).
                        if every && (!any || id == -1) {
                            let bb = bounds[k];
                            let ax = select(d.x >= 0.0, (bb.lo.x - o.x) * jx, (bb.hi.x - o.x) * jx);
                            let bx = select(d.x >= 0.0, (bb.hi.x - o.x) * jx, (bb.lo.x - o.x) * jx);
                            let ay = select(d.y >= 0.0, (bb.lo.y - o.y) * jy, (bb.hi.y - o.y) * jy);
                            let by = select(d.y >= 0.0, (bb.hi.y - o.y) * jy, (bb.lo.y - o.y) * jy);
                            let az = select(d.z >= 0.0, (bb.lo.z - o.z) * jz, (bb.hi.z - o.z) * jz);
                            let bz = select(d.z >= 0.0, (bb.hi.z - o.z) * jz, (bb.lo.z - o.z) * jz);
                            let cnear = max(max(ax, ay), az) * shrink - slack;
                            let cfar = min(min(bx, by), bz) * grow + slack;
                            if !(cnear > cfar) && !(cfar < tmin) && !(cnear > best) {
                                defer = true;
                            }
                        }
                    }
                    // The id rides as a float (exact: `Waves` runs the kernel on fewer than 2^24 objects).
                    vec3(best, select(defer, DEFER, id) as $f, won as $f)
                }

                /// `ray_id` of every ray: the object into `ids`, where it is hit (the distance) into `ts`
                /// (the ray's `tmax` when there is none), and a solid's winning boundary into `evs`.
                pub fn nearest_ray(
                    spheres: uni &[RaySphere<$f>], planes: uni &[RayPlane<$f>], polygons: uni &[RayPolygon<$f>],
                    edges: uni &[EdgeTerms<$f>], solids: uni &[SolidTerms], solid_clips: uni &[RayBox<$f>],
                    widen: uni $f, huge: uni $f, leaves: uni &[RayLeaf<$f>], leaf_spheres: uni &[RaySphere<$f>],
                    leaf_planes: uni &[RayPlane<$f>], leaf_boxes: uni &[RayBox<$f>], ops: uni &[CsgOp],
                    bounds: uni &[RayBox<$f>], o: multi $v, d: multi $v, tmin: multi $f, tmax: multi $f,
                    far: uni $f, ids: mut multi i32, ts: mut multi $f, evs: mut multi i32,
                ) {
                    let hit = ray_id(spheres, planes, polygons, edges, solids, solid_clips, widen, huge, leaves,
                        leaf_spheres, leaf_planes, leaf_boxes, ops, bounds, o, d, tmin, tmax, far, true, -1, false);
                    ids = hit.y as i32;
                    ts = hit.x;
                    evs = hit.z as i32;
                }

                /// The primary rays of a block of pixels, pixel (x0, y0) + pcoord (`Compiled::primary_dir`,
                /// as the SIMD phase makes them), each traced from the eye beyond 0 by `ray_id` against
                /// the one object `want` (the SIMD phase's answer; none for -1 or `DEFER`): each ray's
                /// direction into `dirs`, and the hit on it (`Aggregate::hit_on`'s: its id, or -1, its
                /// distance and boundary) into `ids`, `ts` and `evs`, as `nearest_ray` gives them.
                pub fn primary_rays(
                    spheres: uni &[RaySphere<$f>], planes: uni &[RayPlane<$f>], polygons: uni &[RayPolygon<$f>],
                    edges: uni &[EdgeTerms<$f>], solids: uni &[SolidTerms], solid_clips: uni &[RayBox<$f>],
                    widen: uni $f, huge: uni $f, leaves: uni &[RayLeaf<$f>], leaf_spheres: uni &[RaySphere<$f>],
                    leaf_planes: uni &[RayPlane<$f>], leaf_boxes: uni &[RayBox<$f>], ops: uni &[CsgOp],
                    bounds: uni &[RayBox<$f>], eye: uni $v, forward: uni $v, right: uni $v, up: uni $v,
                    width: uni f64, height: uni f64, x0: uni f64, y0: uni f64, far: uni $f, want: multi i32,
                    dirs: mut multi $v, ids: mut multi i32, ts: mut multi $f, evs: mut multi i32,
                ) {
                    let d = primary_dir(forward, right, up, width, height, x0, y0);
                    let hit = ray_id(spheres, planes, polygons, edges, solids, solid_clips, widen, huge, leaves,
                        leaf_spheres, leaf_planes, leaf_boxes, ops, bounds, eye, d, 0.0, far, far, false, want, false);
                    dirs = d;
                    ids = hit.y as i32;
                    ts = hit.x;
                    evs = hit.z as i32;
                }

                /// One wave's local shading in lanes: per hit (ray `o + d t` on object `obj`, unit normal
                /// `n`, weight `w`; `ns` a patch's interpolated normal where `smooth`), `Tracer::surface`,
                /// `ambient_of`, `towards`, `lit` and `branches` operation for operation, each light's
                /// shadow ray traced by `ray_id` where the surface faces the light (a lane without a hit,
                /// `obj` -1, gets `background`, no shadow ray and no branch). Out: the local colour,
                /// the point moved off the surface (`above`, where the reflection starts) and its error
                /// (`err`, the branches' `tmin`), the reflection's direction and coefficient (`refl`,
                /// `kr`), the refraction's ray (`refr_o`, `refr_d`), and `flags`: bit 0 a refraction,
                /// bit 1 a reflection, bit 2 a shadow ray deferred (the colour is then the host's to
                /// find), the shadow rays traced from bit 3 up.
                pub fn shade_hits(
                    spheres: uni &[RaySphere<$f>], planes: uni &[RayPlane<$f>], polygons: uni &[RayPolygon<$f>],
                    edges: uni &[EdgeTerms<$f>], solids: uni &[SolidTerms], solid_clips: uni &[RayBox<$f>],
                    widen: uni $f, huge: uni $f, leaves: uni &[RayLeaf<$f>], leaf_spheres: uni &[RaySphere<$f>],
                    leaf_planes: uni &[RayPlane<$f>], leaf_boxes: uni &[RayBox<$f>], ops: uni &[CsgOp],
                    bounds: uni &[RayBox<$f>],
                    colours: uni &[$v], diffuse: uni &[$f], specular: uni &[$f], shininess: uni &[$f],
                    reflection: uni &[$f], transmission: uni &[$f], ior: uni &[$f], scales: uni &[$f],
                    light_pos: uni &[$v], light_colour: uni &[$v], ambient: uni $v, background: uni $v,
                    threshold: uni $f, eps16: uni $f, far: uni $f,
                    o: multi $v, d: multi $v, t: multi $f, n: multi $v, obj: multi i32, w: multi $f,
                    ns: multi $v, smooth: multi bool,
                    colour: mut multi $v, above: mut multi $v, err: mut multi $f, refl: mut multi $v,
                    kr: mut multi $f, refr_o: mut multi $v, refr_d: mut multi $v, flags: mut multi i32,
                ) {
                    // A lane without a hit (`obj` -1: a pixel whose primary ray met nothing, in a first
                    // wave kept in pixel order) reads object 0's terms, traces nothing and branches
                    // nowhere, and its colour is the background. (Guarding the whole body instead
                    // would mask every step of every lane.)
                    let live = obj >= 0;
                    let ob = max(obj, 0);
                    // `surface`: the hit point, the normal facing the ray, the error bound and offset.
                    let p = o + d * t;
                    let entering = dot(n, d) <= 0.0;
                    let nf = select(entering, n, -n);
                    let e = eps16 * max(max(max(max(abs(p.x), abs(p.y)), abs(p.z)), scales[ob]), 1.0);
                    let up = p + nf * e;
                    let ng = nf;
                    let sn = select(dot(ns, nf) < 0.0, -ns, ns);
                    nf = select(smooth, sn, nf);
                    // `ambient_of`.
                    let mc = colours[ob];
                    let md = diffuse[ob];
                    let ms = specular[ob];
                    let c = vec3(ambient.x * mc.x, ambient.y * mc.y, ambient.z * mc.z) * max(md, 0.2);
                    let fl = 0;
                    for li in 0..light_pos.len() {
                        // `towards`, the shadow ray, then `lit` where it is not blocked.
                        let to_l = light_pos[li] - up;
                        let dist = length(to_l);
                        let l = to_l * (1.0 / dist);
                        let ndl = dot(nf, l);
                        if live && !(ndl <= 0.0) {
                            fl = fl + 8;
                            let id = ray_id(spheres, planes, polygons, edges, solids, solid_clips, widen, huge,
                                leaves, leaf_spheres, leaf_planes, leaf_boxes, ops, bounds, up, l, e, dist, far, true, -1, true).y;
                            if id == DEFER as $f {
                                fl = fl | 4;
                            } else if id == -1.0 {
                                let lc = light_colour[li];
                                c = c + vec3(mc.x * lc.x, mc.y * lc.y, mc.z * lc.z) * (md * ndl);
                                if ms > 0.0 {
                                    let r = nf * (2.0 * ndl) - l;
                                    let rv = -dot(r, d);
                                    if rv > 0.0 {
                                        // The lanes this branch leaves out get an ordinary base, so that
                                        // `pow` stays on its polynomial path for the chunk.
                                        let sp = ms * pow(select(rv > 0.0, rv, 1.0), shininess[ob]);
                                        c = c + vec3(lc.x * sp, lc.y * sp, lc.z * sp);
                                    }
                                }
                            }
                        }
                    }
                    // `branches`: the refraction (unless totally reflected) and the reflection.
                    let cosi = -dot(nf, d);
                    let rdir = d + nf * (2.0 * cosi);
                    let k_r = reflection[ob];
                    let mt = transmission[ob];
                    let to = up;
                    let td = d;
                    if live && mt > 0.0 {
                        let mi = ior[ob];
                        let eta = select(entering, 1.0 / mi, mi);
                        let k = 1.0 - eta * eta * (1.0 - cosi * cosi);
                        if k < 0.0 {
                            k_r = k_r + mt;
                        } else if w * mt >= threshold {
                            td = normalize(d * eta + nf * (eta * cosi - sqrt(k)));
                            to = p + (-ng) * e;
                            fl = fl | 1;
                        }
                    }
                    let rd = d;
                    if live && k_r > 0.0 && w * k_r >= threshold {
                        rd = normalize(rdir);
                        fl = fl | 2;
                    }
                    colour = select(live, c, background);
                    above = up;
                    err = e;
                    refl = rd;
                    kr = k_r;
                    refr_o = to;
                    refr_d = td;
                    flags = fl;
                }
            }

        impl LaneReal for $f {
            fn run_rays(
                t: &RayTerms<$f>,
                space: &Space,
                (o, d): (&Multi<glam::$v>, &Multi<glam::$v>),
                (tmin, tmax): (&Multi<$f>, &Multi<$f>),
                (ids, ts, evs): (&mut Multi<i32>, &mut Multi<$f>, &mut Multi<i32>),
            ) {
                nearest_ray(
                    space,
                    &t.spheres,
                    &t.planes,
                    &t.polygons,
                    &t.edges,
                    &t.solids,
                    &t.solid_clips,
                    t.widen,
                    t.huge,
                    &t.leaves,
                    &t.leaf_spheres,
                    &t.leaf_planes,
                    &t.leaf_boxes,
                    &t.ops,
                    &t.bounds,
                    o,
                    d,
                    tmin,
                    tmax,
                    <$f>::INFINITY,
                    ids,
                    ts,
                    evs,
                )
            }
            fn run_primary(
                t: &RayTerms<$f>,
                scene: &Compiled<$f>,
                space: &Space,
                (x0, y0): (usize, usize),
                want: &Multi<i32>,
                dirs: &mut Multi<glam::$v>,
                (ids, ts, evs): (&mut Multi<i32>, &mut Multi<$f>, &mut Multi<i32>),
            ) {
                let v3 = <$f as LaneReal>::v3;
                primary_rays(
                    space, &t.spheres, &t.planes, &t.polygons, &t.edges, &t.solids, &t.solid_clips, t.widen,
                    t.huge, &t.leaves, &t.leaf_spheres, &t.leaf_planes, &t.leaf_boxes, &t.ops, &t.bounds,
                    v3(scene.eye), v3(scene.forward), v3(scene.right), v3(scene.up), scene.width as f64,
                    scene.height as f64, x0 as f64, y0 as f64, <$f>::INFINITY, want, dirs, ids, ts, evs,
                )
            }
            fn run_shade(
                t: &RayTerms<$f>,
                s: &ShadeTerms<$f>,
                space: &Space,
                h: &HitLanes<$f>,
                out: &mut ShadedLanes<$f>,
            ) {
                shade_hits(
                    space, &t.spheres, &t.planes, &t.polygons, &t.edges, &t.solids, &t.solid_clips, t.widen,
                    t.huge, &t.leaves, &t.leaf_spheres, &t.leaf_planes, &t.leaf_boxes, &t.ops, &t.bounds,
                    &s.colours, &s.diffuse, &s.specular, &s.shininess, &s.reflection, &s.transmission, &s.ior,
                    &s.scales, &s.light_pos, &s.light_colour, s.ambient, s.background, s.threshold, s.eps16,
                    <$f>::INFINITY, &h.o, &h.d, &h.t, &h.n, &h.obj, &h.w, &h.ns, &h.smooth,
                    &mut out.colour, &mut out.above, &mut out.err, &mut out.refl, &mut out.kr,
                    &mut out.refr_o, &mut out.refr_d, &mut out.flags,
                )
            }
            type V = glam::$v;
            fn v3(v: V3<$f>) -> glam::$v {
                glam::$v::new(v.x, v.y, v.z)
            }
            fn from_v(v: glam::$v) -> V3<$f> {
                V3::new(v.x, v.y, v.z)
            }
            fn run_kernel(
                scene: &Compiled<$f>,
                t: &Terms<$f>,
                space: &Space,
                (x0, y0): (usize, usize),
                tile: usize,
                ids: &mut Multi<i32>,
            ) -> Vec<bool> {
                let v3 = <$f as LaneReal>::v3;
                let (f, r, u) = (v3(scene.forward), v3(scene.right), v3(scene.up));
                let (w, h) = (scene.width as f64, scene.height as f64);
                let (x0, y0, far) = (x0 as f64, y0 as f64, <$f>::INFINITY);
                if t.spheres_only() {
                    nearest_sphere(space, &t.spheres, f, r, u, w, h, x0, y0, far, tile, ids)
                } else {
                    nearest_object(
                        space,
                        &t.spheres,
                        &t.planes,
                        &t.polygons,
                        &t.edges,
                        &t.solids,
                        &t.solid_clips,
                        t.clip.shrink,
                        t.clip.grow,
                        t.clip.slack,
                        t.clip.huge,
                        &t.leaves,
                        &t.leaf_spheres,
                        &t.leaf_planes,
                        &t.leaf_boxes,
                        &t.leaf_cylinders,
                        &t.leaf_cones,
                        &t.ops,
                        &t.bounds,
                        v3(scene.eye),
                        f,
                        r,
                        u,
                        w,
                        h,
                        x0,
                        y0,
                        far,
                        tile,
                        ids,
                    )
                }
            }
        }
        }
    };
}

phase_kernels!(lanes32, f32, Vec3, "The SIMD phase's kernels in f32 lanes.");
phase_kernels!(
    lanes64,
    f64,
    DVec3,
    "The SIMD phase's kernels in f64 lanes (half as many pixels per register)."
);
