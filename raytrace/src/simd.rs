//! The SIMD phase of the heterogeneous technique, in multic's kernel language: the primary ray
//! of every pixel of the image and its nearest object, all at once (the paper's first phase).
//!
//! The kernel is specialised to what the scene contains. A spheres-only scene (the paper's
//! experiments) runs `nearest_sphere`; any other runs `nearest_object`, which intersects spheres,
//! planes and polygons in lanes, and every other solid (boxes, placed primitives, CSG trees of up
//! to [`MAX_LEAVES`] primitives) by its primitives' spans and a boolean program over them (see
//! [`SolidTerms`]). For an object it cannot take (a larger tree) it tests a conservative bounding
//! box: a pixel whose ray may meet such an object before the nearest lane hit gets the id
//! [`DEFER`], and the MIMD phase traces its primary ray in full, so nothing is approximated. The
//! kernels are written once and instantiated in f32 lanes ([`lanes32`]) and f64 lanes
//! ([`lanes64`]); each repeats the scalar tracer's arithmetic of its precision operation for
//! operation (the same primary direction, the same geometric discriminant and stable root pair,
//! the same slabs, the same fused dot products, the same "nearest, first in scene order on ties"
//! rule), so every id they give is [`crate::trace::Tracer::primary`]'s; the tests check it pixel
//! by pixel.
//!
//! The phase hands over only the object ids (the MIMD phase recomputes the hit on that one
//! object), and writes them into a buffer the caller may keep from frame to frame
//! ([`primary_into`]): a fresh output costs its page faults (about 0.3 ms for 384 x 384 x 4 bytes
//! here, a sixth of the phase).

use multic::{Multi, Space, SpaceError};

use crate::csg::Csg;
use crate::geom::Prim;
use crate::math::{Real, V3};
use crate::scene::Compiled;

/// The id of a pixel whose nearest object the SIMD phase leaves to the MIMD phase (its ray may
/// meet an object that has no kernel in lanes).
pub const DEFER: i32 = -2;

/// A precision the SIMD phase runs in: f32 lanes (16 per AVX-512 register) or f64 (8), with the
/// scalar tracer's arithmetic of the same precision repeated operation for operation.
pub trait LaneReal: Real + Default {
    /// glam's vector of this precision (`Vec3`, `DVec3`).
    type V: Copy + core::fmt::Debug + PartialEq + Default + Send + Sync;
    /// The vector as glam's.
    fn v3(v: V3<Self>) -> Self::V;
    /// The kernel the terms call for, on `space`, whose VP (0, 0) is pixel `origin`.
    #[doc(hidden)]
    fn run_kernel(
        scene: &Compiled<Self>,
        t: &Terms<Self>,
        space: &Space,
        origin: (usize, usize),
        tile: usize,
        ids: &mut Multi<i32>,
    ) -> Vec<bool>;
}

/// What the SIMD phase hands over to the MIMD phase.
#[derive(Clone, Debug)]
pub struct Primary {
    /// Per pixel (row-major from the top left), the nearest object, -1 for none, [`DEFER`] for
    /// the MIMD phase to find.
    pub ids: Multi<i32>,
    /// Per tile (row-major), whether any primary ray in it hits an object (or is deferred): the
    /// tiles that are not degenerate.
    pub live: Vec<bool>,
    /// Tiles across and down.
    pub tiles: (usize, usize),
}

/// A sphere as the kernels read it: the terms of the intersection that do not depend on the
/// pixel, computed once in f32 exactly as the scalar tracer computes them per ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SphereTerms<R: LaneReal> {
    /// The eye minus the centre (`f = o - c`).
    pub f: R::V,
    /// The squared radius.
    pub r2: R,
    /// `|f|^2 - r^2`, as `(|f| - r)(|f| + r)`: the product of the two roots.
    pub cc: R,
    /// Object index.
    pub id: i32,
}

/// A half-space `n . p <= k`: its normal and `k - n . eye`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneTerms<R: LaneReal> {
    /// Outward unit normal.
    pub n: R::V,
    /// `k - n . eye`: positive when the eye is inside.
    pub dist: R,
    /// Object index.
    pub id: i32,
}

/// An axis-aligned box relative to the eye in its frame (`lo - eye`, `hi - eye`), and, per axis,
/// whether the eye lies outside its slab (a ray parallel to that slab misses).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxTerms<R: LaneReal> {
    /// `lo - eye`.
    pub lo: R::V,
    /// `hi - eye`.
    pub hi: R::V,
    /// The eye outside the x slab.
    pub out_x: bool,
    /// The eye outside the y slab.
    pub out_y: bool,
    /// The eye outside the z slab.
    pub out_z: bool,
}

/// The canonical capped cylinder: the eye in its frame, and the eye's terms of
/// `geom::cylinder_span`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CylinderTerms<R: LaneReal> {
    /// The eye in the local frame.
    pub o: R::V,
    /// `-o.y`.
    pub neg_oy: R,
    /// `1 - o.y`.
    pub one_oy: R,
    /// `(|o_xz| - 1)(|o_xz| + 1)`: the product of the side's two roots.
    pub c: R,
    /// The eye outside the cap slab `0 <= y <= 1`.
    pub out_slab: bool,
    /// The eye outside the side's infinite tube.
    pub out_side: bool,
}

/// The canonical capped cone, as [`CylinderTerms`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConeTerms<R: LaneReal> {
    /// The eye in the local frame.
    pub o: R::V,
    /// `-o.y`.
    pub neg_oy: R,
    /// `1 - o.y`.
    pub one_oy: R,
    /// `o.x^2 + o.z^2 - (1 - o.y)^2`: the quadratic's constant term.
    pub c: R,
    /// The eye outside the cap slab `0 <= y <= 1`.
    pub out_slab: bool,
    /// `!(c <= 0)`: the eye outside the double cone.
    pub c_pos: bool,
}

const LEAF_SPHERE: i32 = 0;
const LEAF_PLANE: i32 = 1;
const LEAF_BOX: i32 = 2;
const LEAF_CYLINDER: i32 = 3;
const LEAF_CONE: i32 = 4;
/// A polygon inside a tree: CSG ignores it (its zero-length span changes nothing).
const LEAF_EMPTY: i32 = 5;

const OP_LEAF: i32 = 0;
const OP_UNION: i32 = 1;
const OP_INTERSECTION: i32 = 2;
const OP_DIFFERENCE: i32 = 3;

/// The most primitives a solid may have for its kernel in lanes (each holds two distances per
/// pixel in registers); a larger tree is bounded and its pixels deferred.
pub const MAX_LEAVES: usize = 16;

/// One primitive of a solid: its kind, its terms' index in that kind's list, and the rows of
/// its world-to-local linear part when it is placed by a transform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeafTerms<R: LaneReal> {
    /// Sphere, plane, box, cylinder, cone, or nothing (a polygon inside a tree).
    pub kind: i32,
    /// Index into [`Terms::leaf_spheres`] and its siblings.
    pub index: usize,
    /// Under a transform: the ray is taken into the primitive's frame.
    pub placed: bool,
    /// Row 0 of the world-to-local linear part.
    pub r0: R::V,
    /// Row 1.
    pub r1: R::V,
    /// Row 2.
    pub r2: R::V,
}

/// An instruction of a solid's postfix program: push a primitive's inside-ness into `slot`, or
/// combine `slot` and `slot + 1` into `slot` (union, intersection, difference). Slots are the
/// stack depths, fixed when the program is made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CsgOp {
    /// Leaf, union, intersection or difference.
    pub kind: i32,
    /// The primitive a leaf pushes, counted from the solid's first.
    pub leaf: usize,
    /// The stack slot written.
    pub slot: usize,
}

/// A solid the kernel intersects in lanes: a box, a placed primitive, or a CSG tree of up to
/// [`MAX_LEAVES`] primitives. Its primitives are `leaves[first_leaf..end_leaf]`, its program
/// `ops[first_op..end_op]`. Every primitive is convex, so each gives one span per ray, and the
/// tree's boundaries are among those spans' ends: the kernel finds the nearest where the
/// program's value changes, which is the boundary `csg::combine` would report, with no span
/// list to overflow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolidTerms {
    /// First primitive.
    pub first_leaf: usize,
    /// One past the last.
    pub end_leaf: usize,
    /// First instruction.
    pub first_op: usize,
    /// One past the last.
    pub end_op: usize,
    /// One primitive, not a tree: its span's first boundary is the hit.
    pub single: bool,
    /// Object index.
    pub id: i32,
}

/// A flat polygon (`csg::polygon_hit`): its normal, `n . (v0 - eye)`, the two axes it is
/// projected on (the normal's largest one dropped) as unit vectors, and its edges' range in
/// [`Terms::edges`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolygonTerms<R: LaneReal> {
    /// Unit normal.
    pub n: R::V,
    /// `n . (v0 - eye)`: the distance along the normal from the eye to the plane.
    pub num: R,
    /// The first projection axis, as a unit vector.
    pub ex: R::V,
    /// The second projection axis.
    pub ey: R::V,
    /// First edge.
    pub first: usize,
    /// One past the last edge.
    pub end: usize,
    /// Object index.
    pub id: i32,
}

/// A polygon edge from vertex `j` to vertex `i`, projected: `(xi, yi)` and `(xj, yj)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EdgeTerms<R: LaneReal> {
    /// Vertex i, first axis.
    pub xi: R,
    /// Vertex i, second axis.
    pub yi: R,
    /// Vertex j, first axis.
    pub xj: R,
    /// Vertex j, second axis.
    pub yj: R,
}

/// A conservative bounding box of an object without a kernel in lanes, relative to the eye and
/// grown by a margin far above the rounding of either side's distances.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundTerms<R: LaneReal> {
    /// Lowest corner minus the eye.
    pub lo: R::V,
    /// Highest corner minus the eye.
    pub hi: R::V,
}

/// A scene's objects as the kernels read them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Terms<R: LaneReal> {
    /// Plain spheres.
    pub spheres: Vec<SphereTerms<R>>,
    /// Plain half-spaces.
    pub planes: Vec<PlaneTerms<R>>,
    /// Polygons (of three or more vertices).
    pub polygons: Vec<PolygonTerms<R>>,
    /// The polygons' edges.
    pub edges: Vec<EdgeTerms<R>>,
    /// Boxes, placed primitives and CSG trees.
    pub solids: Vec<SolidTerms>,
    /// The solids' primitives.
    pub leaves: Vec<LeafTerms<R>>,
    /// Spheres among the solids' primitives (the eye in their frames).
    pub leaf_spheres: Vec<SphereTerms<R>>,
    /// Half-spaces among them.
    pub leaf_planes: Vec<PlaneTerms<R>>,
    /// Boxes among them.
    pub leaf_boxes: Vec<BoxTerms<R>>,
    /// Cylinders among them.
    pub leaf_cylinders: Vec<CylinderTerms<R>>,
    /// Cones among them.
    pub leaf_cones: Vec<ConeTerms<R>>,
    /// The solids' programs.
    pub ops: Vec<CsgOp>,
    /// Bounds of the other objects (an unbounded one defers every pixel): trees of more than
    /// [`MAX_LEAVES`] primitives, or with a transform above a combination.
    pub bounds: Vec<BoundTerms<R>>,
}

impl<R: LaneReal> Terms<R> {
    /// Whether the scene has only plain spheres (the spheres-only kernel's case).
    pub fn spheres_only(&self) -> bool {
        self.planes.is_empty() && self.polygons.is_empty() && self.solids.is_empty() && self.bounds.is_empty()
    }
}

/// The kernels, written once and instantiated in f32 lanes ([`lanes32`]) and f64 lanes
/// ([`lanes64`]).
macro_rules! phase_kernels {
    ($m:ident, $f:ident, $v:ident, $doc:literal) => {
        #[doc = $doc]
        pub mod $m {
            use super::*;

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
                fn cone_polish(o: uni $v, d: multi $v, t: multi $f, far: uni $f) -> multi $f {
                    let px = o.x + d.x * t;
                    let py = o.y + d.y * t;
                    let pz = o.z + d.z * t;
                    let f = px * px + pz * pz - (1.0 - py) * (1.0 - py);
                    let df = 2.0 * (px * d.x + pz * d.z + (1.0 - py) * d.y);
                    select(df != 0.0 && abs(f) < far, t - f / df, t)
                }

                /// Per pixel, the index of the nearest sphere hit by the primary ray (-1 for none), into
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
                                id = k as i32;
                            }
                        }
                    }
                    ids = id;
                    (|= id >= 0 per tile, tile)
                }

                /// The span of the primary ray (direction `d` from the eye) inside one primitive of a
                /// solid: `(t0, t1, 0)` in world distances, `(far, far, 0)` where the ray's line misses it,
                /// repeating `geom::Prim::span` (and `csg::Csg::spans` of a transform) operation for
                /// operation. `lf` says which primitive, in which of the lists, and its frame.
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
                    let t0 = far;
                    let t1 = far;
                    let hit = false;
                    if lf.kind == LEAF_SPHERE {
                        // `geom::sphere_roots`: the geometric discriminant, the stable root pair, both
                        // roots 0 for a ray tangent at its origin.
                        let s = spheres[lf.index];
                        let b = -dot(ld, s.f);
                        let g = s.f + ld * b;
                        let disc = s.r2 - dot(g, g);
                        let sq = sqrt(disc);
                        let q = select(b < 0.0, b - sq, b + sq);
                        let a = s.cc / q;
                        t0 = select(q == 0.0, 0.0, select(a <= q, a, q));
                        t1 = select(q == 0.0, 0.0, select(a <= q, q, a));
                        hit = disc >= 0.0;
                    } else if lf.kind == LEAF_PLANE {
                        // `geom::plane_span`: a half-space, entered or left at one crossing.
                        let p = planes[lf.index];
                        let dn = dot(ld, p.n);
                        let t = p.dist / dn;
                        t0 = select(dn < 0.0, t, -far);
                        t1 = select(dn > 0.0, t, far);
                        hit = dn != 0.0 || p.dist >= 0.0;
                    } else if lf.kind == LEAF_BOX {
                        // `geom::box_span`: the slabs in x, y, z order, each skipped when the ray is
                        // parallel to it (and missed when the eye is outside it).
                        let bx = boxes[lf.index];
                        let lo = -far;
                        let hi = far;
                        let px = ld.x == 0.0;
                        let ix = 1.0 / ld.x;
                        let nx = bx.lo.x * ix;
                        let fx = bx.hi.x * ix;
                        let sx = nx > fx;
                        let ax = select(sx, fx, nx);
                        let bx1 = select(sx, nx, fx);
                        lo = select(!px && ax > lo, ax, lo);
                        hi = select(!px && bx1 < hi, bx1, hi);
                        let py = ld.y == 0.0;
                        let iy = 1.0 / ld.y;
                        let ny = bx.lo.y * iy;
                        let fy = bx.hi.y * iy;
                        let sy = ny > fy;
                        let ay = select(sy, fy, ny);
                        let by = select(sy, ny, fy);
                        lo = select(!py && ay > lo, ay, lo);
                        hi = select(!py && by < hi, by, hi);
                        let pz = ld.z == 0.0;
                        let iz = 1.0 / ld.z;
                        let nz = bx.lo.z * iz;
                        let fz = bx.hi.z * iz;
                        let sz = nz > fz;
                        let az = select(sz, fz, nz);
                        let bz = select(sz, nz, fz);
                        lo = select(!pz && az > lo, az, lo);
                        hi = select(!pz && bz < hi, bz, hi);
                        t0 = lo;
                        t1 = hi;
                        hit = !((px && bx.out_x) || (py && bx.out_y) || (pz && bx.out_z) || lo > hi);
                    } else if lf.kind == LEAF_CYLINDER {
                        // `geom::cylinder_span`: the cap slab, then the side circle in the xz-plane by the
                        // geometric discriminant and the stable root pair.
                        let cy = cylinders[lf.index];
                        let flat = ld.y == 0.0;
                        let sa = cy.neg_oy / ld.y;
                        let sb = cy.one_oy / ld.y;
                        let s0 = select(flat, -far, select(sa <= sb, sa, sb));
                        let s1 = select(flat, far, select(sa <= sb, sb, sa));
                        let len2 = sqrt(ld.x * ld.x + ld.z * ld.z);
                        let axial = len2 == 0.0;
                        let ux = ld.x / len2;
                        let uz = ld.z / len2;
                        let b = -(cy.o.x * ux + cy.o.z * uz);
                        let gx = cy.o.x + ux * b;
                        let gz = cy.o.z + uz * b;
                        let disc = 1.0 - (gx * gx + gz * gz);
                        let sq = sqrt(disc);
                        let q = select(b < 0.0, b - sq, b + sq);
                        let qa = select(q == 0.0, 0.0, cy.c / q);
                        let qz = select(q == 0.0, 0.0, q);
                        let sw = qa > qz;
                        let a1 = select(sw, qz, qa) / len2;
                        let z1 = select(sw, qa, qz) / len2;
                        t0 = select(!axial && a1 > s0, a1, s0);
                        t1 = select(!axial && z1 < s1, z1, s1);
                        hit = !((flat && cy.out_slab) || (axial && cy.out_side) || (!axial && disc < 0.0) || !(t0 <= t1));
                    } else if lf.kind == LEAF_CONE {
                        // `geom::cone_span`: the quadratic x^2 + z^2 - (1 - y)^2 along the ray, its linear
                        // and no-crossing cases, the stable roots polished by a Newton step, the lower
                        // nappe, then the cap slab.
                        let co = cones[lf.index];
                        let flat = ld.y == 0.0;
                        let sa = co.neg_oy / ld.y;
                        let sb = co.one_oy / ld.y;
                        let s0 = select(flat, -far, select(sa <= sb, sa, sb));
                        let s1 = select(flat, far, select(sa <= sb, sb, sa));
                        let a = ld.x * ld.x + ld.z * ld.z - ld.y * ld.y;
                        let b = 2.0 * (co.o.x * ld.x + co.o.z * ld.z + co.one_oy * ld.y);
                        let lin = a == 0.0;
                        let tl = -co.c / b;
                        let lin0 = select(b == 0.0 || b > 0.0, -far, tl);
                        let lin1 = select(b == 0.0, far, select(b > 0.0, tl, far));
                        let lin_none = b == 0.0 && co.c_pos;
                        let disc = b * b - 4.0 * a * co.c;
                        let neg = disc < 0.0;
                        let sq = sqrt(disc);
                        let q = select(b < 0.0, (-(b - sq)) * 0.5, (-(b + sq)) * 0.5);
                        let ra = cone_polish(co.o, ld, q / a, far);
                        let rb = cone_polish(co.o, ld, select(q == 0.0, 0.0, co.c / q), far);
                        let r0 = select(ra > rb, rb, ra);
                        let r1 = select(ra > rb, ra, rb);
                        let mid_low = co.o.y + ld.y * (0.5 * (r0 + r1)) <= 1.0;
                        let low0 = co.o.y + ld.y * (r0 - max(abs(r0), 1.0)) <= 1.0;
                        let low1 = co.o.y + ld.y * (r1 + max(abs(r1), 1.0)) <= 1.0;
                        let one = a > 0.0;
                        let q0 = select(neg, -far, select(one, r0, select(low0, -far, r1)));
                        let q1 = select(neg, far, select(one, r1, select(low0, r0, far)));
                        let quad_none = (neg && one) || (!neg && one && !mid_low) || (!neg && !one && !low0 && !low1);
                        let i0 = select(lin, lin0, q0);
                        let i1 = select(lin, lin1, q1);
                        t0 = select(i0 > s0, i0, s0);
                        t1 = select(i1 < s1, i1, s1);
                        hit = !((flat && co.out_slab) || (lin && lin_none) || (!lin && quad_none) || !(t0 <= t1));
                    }
                    if lf.placed {
                        // `csg::Csg::spans` of a transform: no spans for a degenerate direction.
                        t0 = t0 / len;
                        t1 = t1 / len;
                        hit = hit && len != 0.0 && len < far;
                    }
                    vec3(select(hit, t0, far), select(hit, t1, far), 0.0)
                }

                /// Per pixel, the nearest object among the spheres, planes, polygons and solids (boxes,
                /// placed primitives, CSG trees) (-1 for none), or
                /// [`DEFER`] where the ray meets one of `bounds` no farther than that, into `ids`; per
                /// `tile` x `tile` tile, whether any ray hits or is deferred. Objects are compared by
                /// distance, then by index, so the order of the lists does not matter.
                pub fn nearest_object(
                    spheres: uni &[SphereTerms<$f>], planes: uni &[PlaneTerms<$f>], polygons: uni &[PolygonTerms<$f>],
                    edges: uni &[EdgeTerms<$f>], solids: uni &[SolidTerms], leaves: uni &[LeafTerms<$f>],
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
                    for k in 0..solids.len() {
                        // Boxes, placed primitives and CSG trees: every primitive's span, then the nearest
                        // boundary beyond 0 (see `SolidTerms`).
                        let so = solids[k];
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
                            // `csg::first_boundary` beyond 0.
                            let t0 = los[0];
                            let t1 = his[0];
                            t = select(t0 > 0.0 && t0 < far, t0, select(t1 > 0.0 && t1 < far, t1, far));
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
                                t = select(edge && v > 0.0 && v < t, v, t);
                            }
                        }
                        if !bad && t < far && (t < best || (t == best && so.id < id)) {
                            best = t;
                            id = so.id;
                        }
                        // A primitive's span the sweep could not order (NaN): the MIMD phase decides.
                        defer = defer || bad;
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
                        for e in pg.first..pg.end {
                            let ed = edges[e];
                            let above_i = ed.yi > py;
                            let above_j = ed.yj > py;
                            if ((above_i && !above_j) || (!above_i && above_j)) && px < (ed.xj - ed.xi) * (py - ed.yi) / (ed.yj - ed.yi) + ed.xi {
                                inside = !inside;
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
            }

        impl LaneReal for $f {
            type V = glam::$v;
            fn v3(v: V3<$f>) -> glam::$v {
                glam::$v::new(v.x, v.y, v.z)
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

/// A scene's objects as the kernels read them.
pub fn terms<R: LaneReal>(scene: &Compiled<R>) -> Terms<R> {
    let eye = scene.eye;
    let mut t = Terms::default();
    for (i, solid) in scene.solids.iter().enumerate() {
        let id = i as i32;
        match solid.as_prim() {
            Some(&Prim::Sphere { c, r }) => t.spheres.push(SphereTerms { id, ..sphere_terms_at(eye, c, r) }),
            Some(&Prim::Plane { n, k }) => {
                t.planes.push(PlaneTerms { n: R::v3(n), dist: k - n.dot(eye), id })
            }
            _ if let Csg::Polygon { verts, n } = solid => {
                // One with fewer than three vertices is never hit: no terms at all.
                if verts.len() >= 3 {
                    let (ax, ay) = crate::csg::projection_axes(*n);
                    let unit = |a: usize| {
                        let e = |k: usize| if a == k { R::ONE } else { R::ZERO };
                        R::v3(V3::new(e(0), e(1), e(2)))
                    };
                    let first = t.edges.len();
                    for i in 0..verts.len() {
                        let j = if i == 0 { verts.len() - 1 } else { i - 1 };
                        let (vi, vj) = (verts[i], verts[j]);
                        t.edges.push(EdgeTerms {
                            xi: vi.get(ax),
                            yi: vi.get(ay),
                            xj: vj.get(ax),
                            yj: vj.get(ay),
                        });
                    }
                    t.polygons.push(PolygonTerms {
                        n: R::v3(*n),
                        num: n.dot(verts[0] - eye),
                        ex: unit(ax),
                        ey: unit(ay),
                        first,
                        end: t.edges.len(),
                        id,
                    });
                }
            }
            _ if leaf_count(solid).is_some_and(|n| n <= MAX_LEAVES) => {
                let (first_leaf, first_op) = (t.leaves.len(), t.ops.len());
                program(solid, eye, &mut t, first_leaf, 0);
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
                    BoundTerms { lo: R::v3(lo - pad - eye), hi: R::v3(hi + pad - eye) }
                }
                None => BoundTerms { lo: R::v3(V3::splat(-R::INFINITY)), hi: R::v3(V3::splat(R::INFINITY)) },
            }),
        }
    }
    t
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

/// Appends the solid's primitives to the leaf lists and its postfix program, leaving its value in
/// `slot` (the stack depth); `first_leaf` is the solid's first primitive. Only for solids
/// [`leaf_count`] accepts.
fn program<R: LaneReal>(c: &Csg<R>, eye: V3<R>, t: &mut Terms<R>, first_leaf: usize, slot: usize) {
    let combine = |t: &mut Terms<R>, a: &Csg<R>, b: &Csg<R>, kind: i32| {
        program(a, eye, t, first_leaf, slot);
        program(b, eye, t, first_leaf, slot + 1);
        t.ops.push(CsgOp { kind, leaf: 0, slot });
    };
    let (prim, to_local) = match c {
        Csg::Union(a, b) => return combine(t, a, b, OP_UNION),
        Csg::Intersection(a, b) => return combine(t, a, b, OP_INTERSECTION),
        Csg::Difference(a, b) => return combine(t, a, b, OP_DIFFERENCE),
        Csg::Prim(p) => (Some(*p), None),
        Csg::Transform { solid, to_local, .. } => (solid.as_prim().copied(), Some(*to_local)),
        Csg::Polygon { .. } => (None, None),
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

/// An axis-aligned box holding the solid, or `None` when it is unbounded (a half-space not cut
/// down by an intersection).
pub fn bounding_box<R: Real>(c: &Csg<R>) -> Option<(V3<R>, V3<R>)> {
    match c {
        Csg::Prim(Prim::Sphere { c, r }) => Some((*c - V3::splat(*r), *c + V3::splat(*r))),
        Csg::Prim(Prim::Plane { .. }) => None,
        Csg::Prim(Prim::Cuboid { lo, hi }) => Some((*lo, *hi)),
        Csg::Prim(Prim::Cylinder | Prim::Cone) => {
            Some((V3::new(-R::ONE, R::ZERO, -R::ONE), V3::new(R::ONE, R::ONE, R::ONE)))
        }
        Csg::Union(a, b) => {
            let (a, b) = (bounding_box(a)?, bounding_box(b)?);
            Some(hull([a.0, a.1, b.0, b.1]))
        }
        Csg::Intersection(a, b) => match (bounding_box(a), bounding_box(b)) {
            (Some(x), Some(y)) => Some((
                V3::new(x.0.x.max(y.0.x), x.0.y.max(y.0.y), x.0.z.max(y.0.z)),
                V3::new(x.1.x.min(y.1.x), x.1.y.min(y.1.y), x.1.z.min(y.1.z)),
            )),
            (x, y) => x.or(y),
        },
        Csg::Difference(a, _) => bounding_box(a),
        Csg::Polygon { verts, .. } => (!verts.is_empty()).then(|| hull(verts.iter().copied())),
        Csg::Transform { solid, to_world, .. } => {
            let (lo, hi) = bounding_box(solid)?;
            let corner = |i: usize| {
                V3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                )
            };
            Some(hull((0..8).map(|i| to_world.point(corner(i)))))
        }
    }
}

/// The smallest box holding the points (at least one). Written with plain comparisons: the same
/// hull as a fold of `f32::min` / `f32::max` over the corners was miscompiled by rustc 1.95 at
/// opt-level 2 (the last corner dropped; see the test `transformed_bounds_hold_every_corner`).
fn hull<R: Real>(points: impl IntoIterator<Item = V3<R>>) -> (V3<R>, V3<R>) {
    let (mut lo, mut hi) = ([R::INFINITY; 3], [-R::INFINITY; 3]);
    for p in points {
        for (k, v) in [p.x, p.y, p.z].into_iter().enumerate() {
            if v < lo[k] {
                lo[k] = v;
            }
            if v > hi[k] {
                hi[k] = v;
            }
        }
    }
    (V3::new(lo[0], lo[1], lo[2]), V3::new(hi[0], hi[1], hi[2]))
}

/// Runs the SIMD phase over the whole image on `threads` threads (`None`: rayon's pool), with
/// `tile` x `tile` tiles for the MIMD phase.
///
/// # Errors
/// When the image is too large for a space or `threads` is 0.
pub fn primary<R: LaneReal>(
    scene: &Compiled<R>,
    threads: Option<usize>,
    tile: usize,
) -> Result<Primary, SpaceError> {
    let mut space = Space::new_2d(scene.width, scene.height)?;
    if let Some(t) = threads {
        space = space.with_threads(t)?;
    }
    let mut ids = Multi::splat(&space, -1);
    let (live, tiles) = primary_into(scene, &terms(scene), &space, tile, &mut ids);
    Ok(Primary { ids, live, tiles })
}

/// [`primary`] into `ids`, a buffer of a space of the image's pixels that the caller may keep
/// from frame to frame, on that space's threads, with the scene's [`terms`]: the live-tile map
/// and the tiles across and down.
///
/// # Panics
/// When `ids` does not belong to `space` or `space` is not the image's.
pub fn primary_into<R: LaneReal>(
    scene: &Compiled<R>,
    terms: &Terms<R>,
    space: &Space,
    tile: usize,
    ids: &mut Multi<i32>,
) -> (Vec<bool>, (usize, usize)) {
    assert_eq!(space.extents(), [scene.width, scene.height], "the space is not the image's");
    let tile = tile.max(1);
    let live = R::run_kernel(scene, terms, space, (0, 0), tile, ids);
    (live, (scene.width.div_ceil(tile), scene.height.div_ceil(tile)))
}

/// The SIMD phase of one `w` x `h` tile whose top-left pixel is `(x0, y0)`, on the calling
/// thread: the tiled-simd technique (SIMD inside each MIMD worker). Ids per pixel of the tile,
/// row-major, as [`Primary::ids`].
///
/// # Errors
/// When the tile is empty.
pub fn primary_tile<R: LaneReal>(
    scene: &Compiled<R>,
    terms: &Terms<R>,
    origin: (usize, usize),
    (w, h): (usize, usize),
) -> Result<Multi<i32>, SpaceError> {
    let space = Space::new_2d(w, h)?.with_threads(1)?;
    let mut ids = Multi::splat(&space, -1);
    R::run_kernel(scene, terms, &space, origin, w.max(h), &mut ids);
    Ok(ids)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Affine;

    /// A rotated, scaled cylinder's box holds the images of all eight corners of the canonical
    /// cylinder's box (this exact map once lost its last corner to a miscompiled fold).
    #[test]
    fn transformed_bounds_hold_every_corner() {
        let to_world: Affine<f32> = Affine {
            m: [
                [0.12341625, 0.34907386, 0.10340075],
                [-0.14344835, 0.4057332, 0.0],
                [-0.07311537, -0.2068015, 0.17453693],
            ],
            t: V3::new(0.634889, 0.55059546, 0.19949648),
        };
        let to_local = to_world.inverse().unwrap();
        let c = Csg::Transform { solid: Box::new(Csg::Prim(Prim::Cylinder)), to_local, to_world };
        let (lo, hi) = bounding_box(&c).unwrap();
        for i in 0..8 {
            let p = to_world.point(V3::new(
                if i & 1 == 0 { -1.0 } else { 1.0 },
                if i & 2 == 0 { 0.0 } else { 1.0 },
                if i & 4 == 0 { -1.0 } else { 1.0 },
            ));
            for k in 0..3 {
                assert!(
                    lo.get(k) <= p.get(k) && p.get(k) <= hi.get(k),
                    "corner {i} axis {k}: {p:?} outside {lo:?}..{hi:?}"
                );
            }
        }
        assert_eq!(hi.x, 1.2107799);
    }

    #[test]
    fn bounds_of_csg_trees() {
        let s = |c: [f32; 3], r| Csg::Prim(Prim::Sphere { c: V3::new(c[0], c[1], c[2]), r });
        let plane = Csg::Prim(Prim::Plane { n: V3::new(0.0, 1.0, 0.0), k: 0.0 });
        let b = |c: &Csg<f32>| bounding_box(c).map(|(l, h)| ([l.x, l.y, l.z], [h.x, h.y, h.z]));
        type Bounds = Option<([f32; 3], [f32; 3])>;
        let cases: [(Csg<f32>, Bounds); 5] = [
            (
                Csg::Union(Box::new(s([0.0; 3], 1.0)), Box::new(s([3.0, 0.0, 0.0], 1.0))),
                Some(([-1.0; 3], [4.0, 1.0, 1.0])),
            ),
            (
                Csg::Intersection(Box::new(s([0.0; 3], 1.0)), Box::new(s([1.0, 0.0, 0.0], 1.0))),
                Some(([0.0, -1.0, -1.0], [1.0, 1.0, 1.0])),
            ),
            (
                Csg::Difference(Box::new(s([0.0; 3], 1.0)), Box::new(s([1.0, 0.0, 0.0], 1.0))),
                Some(([-1.0; 3], [1.0; 3])),
            ),
            (
                Csg::Intersection(Box::new(plane.clone()), Box::new(s([0.0; 3], 2.0))),
                Some(([-2.0; 3], [2.0; 3])),
            ),
            (Csg::Union(Box::new(plane), Box::new(s([0.0; 3], 2.0))), None),
        ];
        for (i, (c, want)) in cases.iter().enumerate() {
            assert_eq!(b(c), *want, "case {i}");
        }
    }
}
