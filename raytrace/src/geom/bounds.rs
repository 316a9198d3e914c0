//! Axis-aligned bounding boxes of CSG trees: what the SIMD phase bounds an object it cannot take
//! in lanes by, and what an acceleration structure is built over.

use super::Prim;
use super::csg::Csg;
use crate::math::{Real, V3};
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
            (Some(x), Some(y)) => {
                let lo = V3::new(x.0.x.max(y.0.x), x.0.y.max(y.0.y), x.0.z.max(y.0.z));
                let hi = V3::new(x.1.x.min(y.1.x), x.1.y.min(y.1.y), x.1.z.min(y.1.z));
                // Operands whose boxes miss each other can still meet within rounding error
                // where they touch: the first operand's box bounds that.
                Some(if lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z { (lo, hi) } else { x })
            }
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

/// The smallest box holding the points (at least one), by plain comparisons: the same hull as a
/// fold of `f32::min` / `f32::max` is miscompiled (`docs/rustc-fold-miscompile/NOTE.md`).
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Affine;

    /// A rotated, scaled cylinder's box holds the images of all eight corners of the canonical
    /// cylinder's box (the map of `docs/rustc-fold-miscompile/`).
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
        let cases: [(Csg<f32>, Bounds); 6] = [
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
            // Disjoint operands: the first one's box, not an inside-out one.
            (
                Csg::Intersection(Box::new(s([0.0; 3], 1.0)), Box::new(s([3.0, 0.0, 0.0], 1.0))),
                Some(([-1.0; 3], [1.0; 3])),
            ),
        ];
        for (i, (c, want)) in cases.iter().enumerate() {
            assert_eq!(b(c), *want, "case {i}");
        }
    }
}
