//! The scene compiled into the kernels' terms: plain spheres, planes and polygons directly,
//! boxes, placed primitives and CSG trees of up to [`MAX_LEAVES`] primitives as postfix programs
//! over their primitives' spans, and everything else as a conservative bound.

use super::LaneReal;
use super::terms::*;
use crate::aggregate::{Aggregate, RayBoxes};
use crate::geom::Prim;
use crate::geom::bounds::bounding_box;
use crate::geom::csg::Csg;
use crate::math::{Real, V3};
use crate::scene::Compiled;

/// A scene's objects as the kernels read them.
pub fn terms<R: LaneReal>(scene: &Compiled<R>) -> Terms<R> {
    let eye = scene.eye;
    let mut t = Terms::default();
    // The clip's terms for rays from the eye, from the aggregate's own arithmetic.
    let rb = RayBoxes::new(&crate::geom::Ray { o: eye, d: scene.forward });
    let (shrink, grow, slack) = rb.widening();
    t.clip = ClipTerms { shrink, grow, slack, huge: RayBoxes::<R>::huge() };
    for (i, solid) in scene.objects.solids().iter().enumerate() {
        let id = i as i32;
        match solid.as_prim() {
            Some(&Prim::Sphere { c, r }) => t.spheres.push(SphereTerms { id, ..sphere_terms_at(eye, c, r) }),
            Some(&Prim::Plane { n, k }) => {
                t.planes.push(PlaneTerms { n: R::v3(n), dist: k - n.dot(eye), id })
            }
            _ if let Csg::Polygon { verts, n } = solid => {
                // One with fewer than three vertices is never hit: no terms at all.
                if verts.len() >= 3 {
                    let first = t.edges.len();
                    let (ex, ey, ylo, yhi) = polygon_edges(verts, *n, &mut t.edges);
                    t.polygons.push(PolygonTerms {
                        n: R::v3(*n),
                        num: n.dot(verts[0] - eye),
                        ex,
                        ey,
                        ylo,
                        yhi,
                        first,
                        end: t.edges.len(),
                        id,
                    });
                }
            }
            _ if leaf_count(solid).is_some_and(|n| n <= MAX_LEAVES) => {
                let (first_leaf, first_op) = (t.leaves.len(), t.ops.len());
                program(solid, eye, &mut t, first_leaf, 0);
                t.solid_clips.push(match scene.objects.clip_box(i) {
                    Some((lo, hi)) => BoundTerms {
                        lo: R::v3(V3::new(lo[0], lo[1], lo[2]) - eye),
                        hi: R::v3(V3::new(hi[0], hi[1], hi[2]) - eye),
                        id,
                    },
                    None => BoundTerms {
                        lo: R::v3(V3::splat(-R::INFINITY)),
                        hi: R::v3(V3::splat(R::INFINITY)),
                        id,
                    },
                });
                t.solids.push(SolidTerms {
                    first_leaf,
                    end_leaf: t.leaves.len(),
                    first_op,
                    end_op: t.ops.len(),
                    single: t.leaves.len() - first_leaf == 1,
                    id,
                });
            }
            _ => t.bounds.push(match bounding_box(solid) {
                Some((lo, hi)) => {
                    // Grown by 1e-4 of the box's size and distance from the eye: the rounding
                    // of the scalar hit distance and of the kernel's slab distances is a few
                    // ulps (1e-7) of those.
                    let scale = (hi - lo).max_abs() + (lo - eye).max_abs().max((hi - eye).max_abs());
                    let pad = V3::splat(R::of(1e-4) * scale + R::of(1e-6));
                    BoundTerms { lo: R::v3(lo - pad - eye), hi: R::v3(hi + pad - eye), id }
                }
                None => {
                    BoundTerms { lo: R::v3(V3::splat(-R::INFINITY)), hi: R::v3(V3::splat(R::INFINITY)), id }
                }
            }),
        }
    }
    t.index_slots(scene.objects.len());
    t
}

/// A polygon's edges projected on its two axes (the normal's largest one dropped), each from
/// vertex `j` to vertex `i`, appended to `edges`; the two axes as unit vectors, and the least and
/// greatest second coordinates among the vertices (outside them no edge crosses a point's line).
fn polygon_edges<R: LaneReal>(
    verts: &[V3<R>],
    n: V3<R>,
    edges: &mut Vec<EdgeTerms<R>>,
) -> (R::V, R::V, R, R) {
    let (ax, ay) = crate::geom::polygon::projection_axes(n);
    let unit = |a: usize| {
        let e = |k: usize| if a == k { R::ONE } else { R::ZERO };
        R::v3(V3::new(e(0), e(1), e(2)))
    };
    for i in 0..verts.len() {
        let j = if i == 0 { verts.len() - 1 } else { i - 1 };
        let (vi, vj) = (verts[i], verts[j]);
        edges.push(EdgeTerms { xi: vi.get(ax), yi: vi.get(ay), xj: vj.get(ax), yj: vj.get(ay) });
    }
    let ys = verts.iter().map(|v| v.get(ay));
    let ylo = ys.clone().fold(R::INFINITY, |m, y| if y < m { y } else { m });
    let yhi = ys.fold(-R::INFINITY, |m, y| if y > m { y } else { m });
    (unit(ax), unit(ay), ylo, yhi)
}

/// A sphere's terms for rays from `o` (`geom::sphere_roots`' per-ray values that depend on the
/// origin only).
fn sphere_terms_at<R: LaneReal>(o: V3<R>, c: V3<R>, r: R) -> SphereTerms<R> {
    let f = o - c;
    let fl = f.length();
    SphereTerms { f: R::v3(f), r2: r * r, cc: (fl - r) * (fl + r), id: -1 }
}

/// The primitives of a solid the kernel can run (primitives, each under at most one transform,
/// combined by CSG; polygons inside count and change nothing), or `None`.
fn leaf_count<R: Real>(c: &Csg<R>) -> Option<usize> {
    match c {
        Csg::Prim(_) | Csg::Polygon { .. } => Some(1),
        Csg::Transform { solid, .. } => matches!(**solid, Csg::Prim(_)).then_some(1),
        Csg::Union(a, b) | Csg::Intersection(a, b) | Csg::Difference(a, b) => {
            Some(leaf_count(a)? + leaf_count(b)?)
        }
    }
}

/// One step of a solid's postfix program: a combination of two solids, or a primitive (none for a
/// polygon inside a tree) with its world-to-local map when placed.
enum Step<'a, R> {
    Combine(&'a Csg<R>, &'a Csg<R>, i32),
    Leaf(Option<Prim<R>>, Option<crate::math::Affine<R>>),
}

/// The step a solid [`leaf_count`] accepts starts with.
fn step<R: Real>(c: &Csg<R>) -> Step<'_, R> {
    match c {
        Csg::Union(a, b) => Step::Combine(a, b, OP_UNION),
        Csg::Intersection(a, b) => Step::Combine(a, b, OP_INTERSECTION),
        Csg::Difference(a, b) => Step::Combine(a, b, OP_DIFFERENCE),
        Csg::Prim(p) => Step::Leaf(Some(*p), None),
        Csg::Transform { solid, to_local, .. } => Step::Leaf(solid.as_prim().copied(), Some(*to_local)),
        Csg::Polygon { .. } => Step::Leaf(None, None),
    }
}

/// Appends the solid's primitives to the leaf lists and its postfix program, leaving its value in
/// `slot` (the stack depth); `first_leaf` is the solid's first primitive. Only for solids
/// [`leaf_count`] accepts.
fn program<R: LaneReal>(c: &Csg<R>, eye: V3<R>, t: &mut Terms<R>, first_leaf: usize, slot: usize) {
    let combine = |t: &mut Terms<R>, a: &Csg<R>, b: &Csg<R>, kind: i32| {
        program(a, eye, t, first_leaf, slot);
        program(b, eye, t, first_leaf, slot + 1);
        t.ops.push(CsgOp { kind, leaf: 0, slot });
    };
    let (prim, to_local) = match step(c) {
        Step::Combine(a, b, kind) => return combine(t, a, b, kind),
        Step::Leaf(prim, to_local) => (prim, to_local),
    };
    // The eye in the primitive's frame, as `Csg::spans` maps each ray's origin.
    let o = to_local.map_or(eye, |m| m.point(eye));
    let (kind, index) = match prim {
        Some(Prim::Sphere { c, r }) => {
            t.leaf_spheres.push(sphere_terms_at(o, c, r));
            (LEAF_SPHERE, t.leaf_spheres.len() - 1)
        }
        Some(Prim::Plane { n, k }) => {
            t.leaf_planes.push(PlaneTerms { n: R::v3(n), dist: k - n.dot(o), id: -1 });
            (LEAF_PLANE, t.leaf_planes.len() - 1)
        }
        Some(Prim::Cuboid { lo, hi }) => {
            t.leaf_boxes.push(BoxTerms {
                lo: R::v3(lo - o),
                hi: R::v3(hi - o),
                out_x: o.x < lo.x || o.x > hi.x,
                out_y: o.y < lo.y || o.y > hi.y,
                out_z: o.z < lo.z || o.z > hi.z,
            });
            (LEAF_BOX, t.leaf_boxes.len() - 1)
        }
        Some(Prim::Cylinder) => {
            let fl = (o.x * o.x + o.z * o.z).sqrt();
            t.leaf_cylinders.push(CylinderTerms {
                o: R::v3(o),
                neg_oy: -o.y,
                one_oy: R::ONE - o.y,
                c: (fl - R::ONE) * (fl + R::ONE),
                out_slab: !(o.y >= R::ZERO && o.y <= R::ONE),
                out_side: o.x * o.x + o.z * o.z > R::ONE,
            });
            (LEAF_CYLINDER, t.leaf_cylinders.len() - 1)
        }
        Some(Prim::Cone) => {
            let w = R::ONE - o.y;
            let c = o.x * o.x + o.z * o.z - w * w;
            t.leaf_cones.push(ConeTerms {
                o: R::v3(o),
                neg_oy: -o.y,
                one_oy: w,
                c,
                out_slab: !(o.y >= R::ZERO && o.y <= R::ONE),
                // Not `c <= 0`: NaN counts as positive.
                c_pos: !matches!(
                    c.partial_cmp(&R::ZERO),
                    Some(core::cmp::Ordering::Less | core::cmp::Ordering::Equal)
                ),
            });
            (LEAF_CONE, t.leaf_cones.len() - 1)
        }
        None => (LEAF_EMPTY, 0),
    };
    let row =
        |i: usize| to_local.map_or(R::V::default(), |m| R::v3(V3::new(m.m[i][0], m.m[i][1], m.m[i][2])));
    let leaf = t.leaves.len() - first_leaf;
    t.leaves.push(LeafTerms { kind, index, placed: to_local.is_some(), r0: row(0), r1: row(1), r2: row(2) });
    t.ops.push(CsgOp { kind: OP_LEAF, leaf, slot });
}

/// The per-sphere terms of a scene whose objects are all plain spheres, or `None`.
pub fn sphere_terms<R: LaneReal>(scene: &Compiled<R>) -> Option<Vec<SphereTerms<R>>> {
    let t = terms(scene);
    t.spheres_only().then_some(t.spheres)
}

/// A scene's objects as the ray kernel reads them (rays from any origin): each object's own
/// parameters, in the lists [`terms`] makes for rays from the eye; every object it cannot take
/// is bounded by its clip box ([`crate::aggregate::Aggregate::clip_box`]), which holds all its
/// hits, or, unbounded, defers every ray.
pub fn ray_terms<R: LaneReal>(objects: &Aggregate<R>) -> RayTerms<R> {
    let mut t =
        RayTerms { widen: RayBoxes::<R>::widen(), huge: RayBoxes::<R>::huge(), ..RayTerms::default() };
    let infinite =
        |id: i32| RayBox { lo: R::v3(V3::splat(-R::INFINITY)), hi: R::v3(V3::splat(R::INFINITY)), id };
    let clip = |i: usize| match objects.clip_box(i) {
        Some((lo, hi)) => RayBox {
            lo: R::v3(V3::new(lo[0], lo[1], lo[2])),
            hi: R::v3(V3::new(hi[0], hi[1], hi[2])),
            id: i as i32,
        },
        None => infinite(i as i32),
    };
    for (i, solid) in objects.solids().iter().enumerate() {
        let id = i as i32;
        match solid.as_prim() {
            Some(&Prim::Sphere { c, r }) => t.spheres.push(RaySphere { c: R::v3(c), r, r2: r * r, id }),
            Some(&Prim::Plane { n, k }) => t.planes.push(RayPlane { n: R::v3(n), k, id }),
            _ if let Csg::Polygon { verts, n } = solid => {
                if verts.len() >= 3 {
                    let first = t.edges.len();
                    let (ex, ey, ylo, yhi) = polygon_edges(verts, *n, &mut t.edges);
                    let (n, v0) = (R::v3(*n), R::v3(verts[0]));
                    t.polygons.push(RayPolygon { n, v0, ex, ey, ylo, yhi, first, end: t.edges.len(), id });
                }
            }
            _ if leaf_count(solid).is_some_and(|n| n <= MAX_LEAVES) => {
                let (first_leaf, first_op) = (t.leaves.len(), t.ops.len());
                ray_program(solid, &mut t, first_leaf, 0, false);
                t.solid_clips.push(clip(i));
                let end_leaf = t.leaves.len();
                let single = end_leaf - first_leaf == 1;
                t.solids.push(SolidTerms { first_leaf, end_leaf, first_op, end_op: t.ops.len(), single, id });
            }
            _ => t.bounds.push(clip(i)),
        }
    }
    t
}

/// [`program`] for the ray kernel: the primitives' own parameters and frames (and, for the host,
/// each one's [`LeafFrame`]; `flip`: the tree is subtracted an odd number of times).
fn ray_program<R: LaneReal>(c: &Csg<R>, t: &mut RayTerms<R>, first_leaf: usize, slot: usize, flip: bool) {
    let combine = |t: &mut RayTerms<R>, a: &Csg<R>, b: &Csg<R>, kind: i32| {
        ray_program(a, t, first_leaf, slot, flip);
        ray_program(b, t, first_leaf, slot + 1, flip ^ (kind == OP_DIFFERENCE));
        t.ops.push(CsgOp { kind, leaf: 0, slot });
    };
    let (prim, to_local) = match step(c) {
        Step::Combine(a, b, kind) => return combine(t, a, b, kind),
        Step::Leaf(prim, to_local) => (prim, to_local),
    };
    let (kind, index) = match prim {
        Some(Prim::Sphere { c, r }) => {
            t.leaf_spheres.push(RaySphere { c: R::v3(c), r, r2: r * r, id: -1 });
            (LEAF_SPHERE, t.leaf_spheres.len() - 1)
        }
        Some(Prim::Plane { n, k }) => {
            t.leaf_planes.push(RayPlane { n: R::v3(n), k, id: -1 });
            (LEAF_PLANE, t.leaf_planes.len() - 1)
        }
        Some(Prim::Cuboid { lo, hi }) => {
            t.leaf_boxes.push(RayBox { lo: R::v3(lo), hi: R::v3(hi), id: -1 });
            (LEAF_BOX, t.leaf_boxes.len() - 1)
        }
        Some(Prim::Cylinder) => (LEAF_CYLINDER, 0),
        Some(Prim::Cone) => (LEAF_CONE, 0),
        None => (LEAF_EMPTY, 0),
    };
    let row =
        |i: usize| to_local.map_or(R::V::default(), |m| R::v3(V3::new(m.m[i][0], m.m[i][1], m.m[i][2])));
    let tr = to_local.map_or(R::V::default(), |m| R::v3(m.t));
    t.leaf_frames.push(LeafFrame { prim, to_local, flip });
    let leaf = t.leaves.len() - first_leaf;
    t.leaves.push(RayLeaf {
        kind,
        index,
        placed: to_local.is_some(),
        r0: row(0),
        r1: row(1),
        r2: row(2),
        t: tr,
    });
    t.ops.push(CsgOp { kind: OP_LEAF, leaf, slot });
}
