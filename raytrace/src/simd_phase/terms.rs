//! The scene as the SIMD phase's kernels read it: per object kind, the terms of its
//! intersection that do not depend on the pixel, computed once per frame.

use multic::Multi;

use super::LaneReal;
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

pub(super) const LEAF_SPHERE: i32 = 0;
pub(super) const LEAF_PLANE: i32 = 1;
pub(super) const LEAF_BOX: i32 = 2;
pub(super) const LEAF_CYLINDER: i32 = 3;
pub(super) const LEAF_CONE: i32 = 4;
/// A polygon inside a tree: CSG ignores it (its zero-length span changes nothing).
pub(super) const LEAF_EMPTY: i32 = 5;

pub(super) const OP_LEAF: i32 = 0;
pub(super) const OP_UNION: i32 = 1;
pub(super) const OP_INTERSECTION: i32 = 2;
pub(super) const OP_DIFFERENCE: i32 = 3;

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
    /// The least second coordinate among the vertices (projected).
    pub ylo: R,
    /// The greatest.
    pub yhi: R,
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
    /// Object index.
    pub id: i32,
}

/// What the kernels clip solids' hits with, as `aggregate::RayBoxes` computes it for rays from
/// the eye: the widening's factors and slack, and the stand-in for the reciprocal of zero.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ClipTerms<R: LaneReal> {
    /// `1 - c`.
    pub shrink: R,
    /// `1 + c`.
    pub grow: R,
    /// `c` times the eye's largest coordinate magnitude.
    pub slack: R,
    /// The reciprocal of a zero direction component.
    pub huge: R,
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
    /// Per solid (in step with `solids`), its clip box relative to the eye (infinite when the
    /// solid is unbounded).
    pub solid_clips: Vec<BoundTerms<R>>,
    /// The clip's per-frame terms.
    pub clip: ClipTerms<R>,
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
    /// Per object, where its terms are: the list (the top two bits: spheres, polygons, solids,
    /// bounds) and the index in it; [`NO_SLOT`] for planes and objects without terms. Derived
    /// from the lists ([`Terms::index_slots`], which `terms` calls); empty in a subset.
    pub(crate) slots: Vec<u32>,
}

/// [`Terms::slots`]' value for an object that is in none of the culled lists.
pub(crate) const NO_SLOT: u32 = u32::MAX;

impl<R: LaneReal> Terms<R> {
    /// Fills [`Terms::slots`] from the lists, for `objects` objects.
    pub(crate) fn index_slots(&mut self, objects: usize) {
        self.slots = vec![NO_SLOT; objects];
        let ids = [
            self.spheres.iter().map(|s| s.id).collect::<Vec<_>>(),
            self.polygons.iter().map(|s| s.id).collect(),
            self.solids.iter().map(|s| s.id).collect(),
            self.bounds.iter().map(|s| s.id).collect(),
        ];
        for (kind, list) in ids.iter().enumerate() {
            for (i, &id) in list.iter().enumerate() {
                self.slots[id as usize] = (kind as u32) << 30 | i as u32;
            }
        }
    }

    /// Whether the scene has only plain spheres (the spheres-only kernel's case).
    pub fn spheres_only(&self) -> bool {
        self.planes.is_empty() && self.polygons.is_empty() && self.solids.is_empty() && self.bounds.is_empty()
    }

    /// Into `out`, these terms with only the spheres, polygons, solids and bounds of `objects`
    /// (ascending object indices, no repeats; planes are unbounded and always kept), in the
    /// whole's order; the shared tables (edges, leaves, CSG programs) are copied only when `out`
    /// does not have them yet, so `out` is best kept from tile to tile. The kernels give a
    /// subset's ids exactly as the whole's for every ray that can only hit kept objects. The
    /// work is the subset's size, not the scene's (each object's place in its list is indexed
    /// when the terms are made).
    pub fn subset_of(&self, objects: &[u32], out: &mut Terms<R>) {
        if out.edges.len() != self.edges.len()
            || out.leaves.len() != self.leaves.len()
            || out.ops.len() != self.ops.len()
            || out.planes.len() != self.planes.len()
        {
            *out = Terms {
                spheres: Vec::new(),
                polygons: Vec::new(),
                solids: Vec::new(),
                solid_clips: Vec::new(),
                bounds: Vec::new(),
                slots: Vec::new(),
                ..self.clone()
            };
        }
        out.spheres.clear();
        out.polygons.clear();
        out.solids.clear();
        out.solid_clips.clear();
        out.bounds.clear();
        for &o in objects {
            let slot = self.slots[o as usize];
            if slot == NO_SLOT {
                continue;
            }
            let i = (slot & ((1 << 30) - 1)) as usize;
            match slot >> 30 {
                0 => out.spheres.push(self.spheres[i]),
                1 => out.polygons.push(self.polygons[i]),
                2 => {
                    out.solids.push(self.solids[i]);
                    out.solid_clips.push(self.solid_clips[i]);
                }
                _ => out.bounds.push(self.bounds[i]),
            }
        }
    }
}

/// A sphere as the ray kernel reads it: its own parameters (a ray's origin-dependent terms are
/// computed per lane).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RaySphere<R: LaneReal> {
    /// Centre.
    pub c: R::V,
    /// Radius.
    pub r: R,
    /// Squared radius.
    pub r2: R,
    /// Object index (-1 inside a solid).
    pub id: i32,
}

/// A half-space `n . p <= k` as the ray kernel reads it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayPlane<R: LaneReal> {
    /// Outward unit normal.
    pub n: R::V,
    /// The offset `k`.
    pub k: R,
    /// Object index (-1 inside a solid).
    pub id: i32,
}

/// A flat polygon as the ray kernel reads it: [`PolygonTerms`] with its first vertex in place of
/// the eye's distance to its plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayPolygon<R: LaneReal> {
    /// Unit normal.
    pub n: R::V,
    /// The first vertex.
    pub v0: R::V,
    /// The first projection axis, as a unit vector.
    pub ex: R::V,
    /// The second projection axis.
    pub ey: R::V,
    /// The least second coordinate among the vertices (projected).
    pub ylo: R,
    /// The greatest.
    pub yhi: R,
    /// First edge.
    pub first: usize,
    /// One past the last edge.
    pub end: usize,
    /// Object index.
    pub id: i32,
}

/// One primitive of a solid as the ray kernel reads it: [`LeafTerms`] with the world-to-local
/// translation too (the ray's origin is mapped per lane).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayLeaf<R: LaneReal> {
    /// Sphere, plane, box, cylinder, cone, or nothing (a polygon inside a tree).
    pub kind: i32,
    /// Index into [`RayTerms::leaf_spheres`], [`RayTerms::leaf_planes`] or
    /// [`RayTerms::leaf_boxes`] (the cylinder and cone are canonical: no parameters).
    pub index: usize,
    /// Under a transform: the ray is taken into the primitive's frame.
    pub placed: bool,
    /// Row 0 of the world-to-local linear part.
    pub r0: R::V,
    /// Row 1.
    pub r1: R::V,
    /// Row 2.
    pub r2: R::V,
    /// The world-to-local translation.
    pub t: R::V,
}

/// An axis-aligned box in world (or a primitive's) coordinates: a box primitive, a solid's clip
/// box, or the clip box of an object without terms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayBox<R: LaneReal> {
    /// Lowest corner.
    pub lo: R::V,
    /// Highest corner.
    pub hi: R::V,
    /// Object index (-1 for a primitive).
    pub id: i32,
}

/// A scene's objects as the ray kernel (`nearest_ray`, rays from any origin: the secondary and
/// shadow rays) reads them: the lists of [`Terms`] with each object's own parameters in place
/// of the eye's terms.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RayTerms<R: LaneReal> {
    /// Plain spheres.
    pub spheres: Vec<RaySphere<R>>,
    /// Plain half-spaces.
    pub planes: Vec<RayPlane<R>>,
    /// Polygons (of three or more vertices).
    pub polygons: Vec<RayPolygon<R>>,
    /// The polygons' edges.
    pub edges: Vec<EdgeTerms<R>>,
    /// Boxes, placed primitives and CSG trees.
    pub solids: Vec<SolidTerms>,
    /// Per solid, its clip box (infinite when it has none).
    pub solid_clips: Vec<RayBox<R>>,
    /// The slab intervals' widening `c` (`aggregate::RayBoxes`).
    pub widen: R,
    /// The reciprocal of a zero direction component.
    pub huge: R,
    /// The solids' primitives.
    pub leaves: Vec<RayLeaf<R>>,
    /// Spheres among them.
    pub leaf_spheres: Vec<RaySphere<R>>,
    /// Half-spaces among them.
    pub leaf_planes: Vec<RayPlane<R>>,
    /// Boxes among them.
    pub leaf_boxes: Vec<RayBox<R>>,
    /// The solids' programs.
    pub ops: Vec<CsgOp>,
    /// The clip boxes of the objects without terms (infinite for an unbounded one): a ray that
    /// may meet one is deferred.
    pub bounds: Vec<RayBox<R>>,
    /// Per primitive of [`RayTerms::leaves`], what gives its normals on the host.
    pub leaf_frames: Vec<LeafFrame<R>>,
}

/// A solid's primitive as the host finds its normal from the ray kernel's answer: the primitive,
/// its world-to-local map when it is moved, and whether an odd number of differences subtract
/// it (its normals then face the other way where it bounds the solid).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeafFrame<R: LaneReal> {
    /// The primitive (none for a polygon inside a tree, which is never a boundary).
    pub prim: Option<crate::geom::Prim<R>>,
    /// World to local, when moved.
    pub to_local: Option<crate::math::Affine<R>>,
    /// Subtracted an odd number of times.
    pub flip: bool,
}

impl<R: LaneReal> LeafFrame<R> {
    /// The outward normal of the solid where this primitive's entry (exit, with `exit`) along
    /// `ray`, at distance `t` (the ray kernel's, which is the span's), bounds it alone: the
    /// normal [`crate::geom::csg::Csg::spans`] gives that boundary. A sphere in place has it from
    /// `t` alone (its span's normals are `geom::sphere_normal` at its ends); any other
    /// primitive's span is found again.
    pub fn normal(&self, ray: &crate::geom::Ray<R>, exit: bool, t: R) -> Option<crate::math::V3<R>> {
        let n = match (self.prim.as_ref()?, &self.to_local) {
            (&crate::geom::Prim::Sphere { c, r }, None) => crate::geom::sphere_normal(ray, c, r, t),
            (prim, to_local) => crate::geom::csg::leaf_normal(prim, to_local.as_ref(), ray, exit)?,
        };
        Some(if self.flip { -n } else { n })
    }
}

/// What the shading kernel (`shade_hits`) reads of a scene besides its objects' ray terms: per
/// object its material and error scale (indexed by object), the lights, and the constants of the
/// shading.
#[derive(Clone, Debug, Default)]
pub struct ShadeTerms<R: LaneReal> {
    /// Per object, its material's colour.
    pub colours: Vec<R::V>,
    /// Diffuse coefficient.
    pub diffuse: Vec<R>,
    /// Specular coefficient.
    pub specular: Vec<R>,
    /// Phong exponent.
    pub shininess: Vec<R>,
    /// Mirror reflection coefficient.
    pub reflection: Vec<R>,
    /// Transmission coefficient.
    pub transmission: Vec<R>,
    /// Index of refraction.
    pub ior: Vec<R>,
    /// Per object, its rounding error scale (`Aggregate::error_scale`).
    pub scales: Vec<R>,
    /// The lights' positions.
    pub light_pos: Vec<R::V>,
    /// The lights' colours.
    pub light_colour: Vec<R::V>,
    /// The ambient light.
    pub ambient: R::V,
    /// The background's colour (a lane without a hit).
    pub background: R::V,
    /// Hall & Greenberg's threshold.
    pub threshold: R,
    /// `16 epsilon`, `geom::surface_error`'s factor.
    pub eps16: R,
}

/// A wave's hits as the shading kernel reads them: per hit its ray, distance, unit normal,
/// object, weight, and a patch's interpolated normal where it has one.
#[derive(Clone, Debug)]
pub struct HitLanes<R: LaneReal> {
    /// Ray origins.
    pub o: Multi<R::V>,
    /// Ray directions.
    pub d: Multi<R::V>,
    /// Hit distances.
    pub t: Multi<R>,
    /// Unit normals at the hits (outward).
    pub n: Multi<R::V>,
    /// Objects hit (-1 for none: a lane of a first wave kept in pixel order whose pixel's ray
    /// met nothing, which the shading kernel gives the background).
    pub obj: Multi<i32>,
    /// The rays' weights on their pixels.
    pub w: Multi<R>,
    /// The interpolated normal, where `smooth`.
    pub ns: Multi<R::V>,
    /// Whether the hit is on a patch with vertex normals.
    pub smooth: Multi<bool>,
}

/// What the shading kernel gives per hit (see `shade_hits` in the kernels).
#[derive(Clone, Debug)]
pub struct ShadedLanes<R: LaneReal> {
    /// The local colour (ambient, and each unblocked light's terms).
    pub colour: Multi<R::V>,
    /// The hit point moved off the surface to the ray's side.
    pub above: Multi<R::V>,
    /// The hit's rounding error bound (its secondary rays' `tmin`).
    pub err: Multi<R>,
    /// The reflection's direction.
    pub refl: Multi<R::V>,
    /// The reflection's coefficient (with a totally reflected transmission).
    pub kr: Multi<R>,
    /// The refraction's origin.
    pub refr_o: Multi<R::V>,
    /// The refraction's direction.
    pub refr_d: Multi<R::V>,
    /// Bit 0: a refraction; bit 1: a reflection; bit 2: a shadow ray deferred to the scalar
    /// tracer (the colour is not the kernel's); from bit 3: the shadow rays traced.
    pub flags: Multi<i32>,
}

impl<R: LaneReal> ShadedLanes<R> {
    /// These outputs moved onto `space`, keeping their storage (the kernel sets every one).
    pub fn resize(&mut self, space: &multic::Space) {
        let (v, f) = (R::V::default(), R::ZERO);
        for m in [&mut self.colour, &mut self.above, &mut self.refl, &mut self.refr_o, &mut self.refr_d] {
            m.resize(space, v);
        }
        self.err.resize(space, f);
        self.kr.resize(space, f);
        self.flags.resize(space, 0);
    }

    /// Outputs for the hits of `space`.
    pub fn new(space: &multic::Space) -> ShadedLanes<R> {
        let (v, f) = (Multi::splat(space, R::V::default()), Multi::splat(space, R::ZERO));
        ShadedLanes {
            colour: v.clone(),
            above: v.clone(),
            err: f.clone(),
            refl: v.clone(),
            kr: f,
            refr_o: v.clone(),
            refr_d: v,
            flags: Multi::splat(space, 0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Compiled;

    /// A subset holds exactly the chosen objects' terms, in the whole's order, for scenes with
    /// every kind (the built-in scene: planes and CSG trees; an NFF scene: spheres, polygons and
    /// cones), against a filter of the whole's lists by membership.
    #[test]
    fn subsets_hold_the_chosen_objects_in_order() {
        let nff = "v\nfrom 0 -5 1\nat 0 0 0\nup 0 0 1\nangle 40\nhither 0.01\nresolution 32 32\n\
                   f 1 0 0 1 0 0 0 0\ns 0 0 0 1\np 3\n1 1 0\n2 1 0\n1 2 0\ns 1 1 1 0.5\n\
                   c\n0 0 0 0.5\n0 0 1 0.25\nc\n1 0 0 0.3\n1 1 0 0.3\np 4\n-1 -1 -1\n1 -1 -1\n1 1 -1\n-1 1 -1\n";
        let scenes = [
            crate::io::scene_lang::parse(crate::io::DEFAULT_SCENE).unwrap(),
            crate::io::nff::parse(nff).unwrap(),
        ];
        let mut kinds = Vec::new();
        for scene in &scenes {
            let c = Compiled::<f32>::new(scene);
            let all = crate::simd_phase::terms(&c);
            let n = c.objects.len() as u32;
            let mut out = Terms::default();
            let picks: [Vec<u32>; 5] = [
                (0..n).collect(),
                (0..n).step_by(2).collect(),
                (1..n).step_by(3).collect(),
                vec![n - 1],
                Vec::new(),
            ];
            for pick in &picks {
                all.subset_of(pick, &mut out);
                let has = |id: i32| pick.contains(&(id as u32));
                let want_spheres: Vec<_> = all.spheres.iter().filter(|s| has(s.id)).copied().collect();
                let want_polygons: Vec<_> = all.polygons.iter().filter(|s| has(s.id)).copied().collect();
                let want_bounds: Vec<_> = all.bounds.iter().filter(|s| has(s.id)).copied().collect();
                let (want_solids, want_clips): (Vec<_>, Vec<_>) = all
                    .solids
                    .iter()
                    .zip(&all.solid_clips)
                    .filter(|(s, _)| has(s.id))
                    .map(|(s, c)| (*s, *c))
                    .unzip();
                assert_eq!(out.spheres, want_spheres, "{pick:?}");
                assert_eq!(out.polygons, want_polygons, "{pick:?}");
                assert_eq!(out.solids, want_solids, "{pick:?}");
                assert_eq!(out.solid_clips, want_clips, "{pick:?}");
                assert_eq!(out.bounds, want_bounds, "{pick:?}");
                assert_eq!(
                    (&out.planes, &out.edges, &out.leaves, &out.ops),
                    (&all.planes, &all.edges, &all.leaves, &all.ops)
                );
            }
            kinds.push([all.spheres.len(), all.polygons.len(), all.solids.len(), all.planes.len()]);
        }
        // Something of each list was there to choose: the NFF scene's spheres, polygons and
        // cones, the built-in scene's planes.
        assert!(kinds[1][..3].iter().all(|&k| k > 0) && kinds[0][3] > 0, "{kinds:?}");
    }
}
