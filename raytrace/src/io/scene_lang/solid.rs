//! Solids: primitives, polygons, CSG combinations and the transforms written in their blocks.

use super::tokens::{Failed, P, Parser, Tok};
use crate::geom::Prim;
use crate::geom::csg::Csg;
use crate::geom::polygon::newell_normal;
use crate::math::{Affine, V3};
/// The deepest nesting of CSG blocks accepted: every level is a recursion in the parser and in
/// each ray's span combination. Many solids side by side go in one block instead, which becomes
/// a balanced tree (depth log2 of their number).
pub const MAX_NESTING: usize = 200;

/// A binary CSG node's constructor (`Csg::Union`, `Csg::Intersection`).
type Combine = fn(Box<Csg<f64>>, Box<Csg<f64>>) -> Csg<f64>;

/// `parts` combined by `op` (union or intersection, associative) as a balanced tree, in order.
fn balanced(mut parts: Vec<Csg<f64>>, op: Combine) -> Csg<f64> {
    if parts.len() == 1 {
        return parts.pop().expect("one part");
    }
    let right = parts.split_off(parts.len() / 2);
    op(Box::new(balanced(parts, op)), Box::new(balanced(right, op)))
}

/// A solid with its position in the file, for messages.
pub(super) fn solid(p: &mut Parser) -> P<Csg<f64>> {
    let (kind, t) =
        p.word("a solid (sphere, plane, box, cylinder, cone, polygon, union, intersection, difference)")?;
    let boxed = |c: Csg<f64>| Box::new(c);
    match kind.as_str() {
        "union" | "intersection" | "difference" => {
            if p.depth >= MAX_NESTING {
                let e = p.error_at(
                    &t,
                    format!("{kind} nested deeper than {MAX_NESTING} levels; put the solids side by side in one block"),
                );
                // The whole block goes with it (one error, not one per level below).
                let mut open = 0usize;
                loop {
                    match p.peek().tok {
                        Tok::Open => open += 1,
                        Tok::Close if open <= 1 => {
                            p.next();
                            break;
                        }
                        Tok::Close => open -= 1,
                        Tok::Eof => break,
                        _ => {}
                    }
                    p.next();
                }
                return Err(e);
            }
            p.expect_open(&kind)?;
            p.depth += 1;
            let parts = combination_parts(p, &kind);
            p.depth -= 1;
            let (parts, transform, failed) = parts?;
            if failed {
                // A part's error is reported already; the count would follow from it.
                return Err(Failed);
            }
            if parts.len() < 2 {
                return Err(
                    p.error_at(&t, format!("{kind} needs at least two solids, found {}", parts.len()))
                );
            }
            // Balanced, so that thousands of solids in one block cost a shallow tree; a
            // difference takes away the union of everything after its first solid.
            let node = match kind.as_str() {
                "union" => balanced(parts, Csg::Union),
                "intersection" => balanced(parts, Csg::Intersection),
                _ => {
                    let mut parts = parts;
                    let rest = parts.split_off(1);
                    let first = parts.pop().expect("two parts");
                    Csg::Difference(boxed(first), boxed(balanced(rest, Csg::Union)))
                }
            };
            Ok(node.moved(&transform))
        }
        "polygon" => {
            p.expect_open("polygon")?;
            let mut verts: Vec<V3<f64>> = Vec::new();
            let mut transform = Affine::<f64>::identity();
            p.fields("polygon", |p, key, _| {
                Ok(match key {
                    "vertex" => {
                        verts.push(p.vec3("a vertex")?);
                        true
                    }
                    k if TRANSFORMS.contains(&k) => {
                        transform_field(p, key, &mut transform)?;
                        true
                    }
                    _ => false,
                })
            })?;
            let n = newell_normal(&verts)
                .ok_or_else(|| p.error_at(&t, format!("polygon needs 3 or more vertices not in a line, found {}", verts.len())))?;
            Ok(Csg::Polygon { verts, n }.moved(&transform))
        }
        "sphere" | "plane" | "box" | "cylinder" | "cone" => {
            p.expect_open(&kind)?;
            let (mut centre, mut radius, mut normal, mut offset, mut lo, mut hi) =
                (None, None, None, None, None, None);
            let mut transform = Affine::<f64>::identity();
            p.fields(&kind, |p, key, _| {
                Ok(match (kind.as_str(), key) {
                    ("sphere", "centre" | "center") => {
                        centre = Some(p.vec3("the centre")?);
                        true
                    }
                    ("sphere" | "cylinder" | "cone", "radius") => {
                        radius = Some(p.positive("the radius", "a radius")?);
                        true
                    }
                    ("plane", "normal") => {
                        let at = p.peek().clone();
                        let n = p.vec3("the normal")?;
                        let len = n.length();
                        if len == 0.0 {
                            return Err(p.error_at(&at, "expected a non-zero normal, found 0 0 0".into()));
                        }
                        normal = Some(n);
                        true
                    }
                    ("plane", "offset") => {
                        offset = Some(p.number("the offset")?);
                        true
                    }
                    ("box", "min") => {
                        lo = Some(p.vec3("the lowest corner")?);
                        true
                    }
                    ("box", "max") => {
                        hi = Some(p.vec3("the highest corner")?);
                        true
                    }
                    ("cylinder" | "cone", "base") => {
                        lo = Some(p.vec3("the base centre")?);
                        true
                    }
                    ("cylinder", "top") | ("cone", "apex") => {
                        let at = p.peek().clone();
                        let v = p.vec3(key)?;
                        if lo == Some(v) {
                            return Err(p.error_at(
                                &at,
                                format!("expected the {key} away from the base, found the base point"),
                            ));
                        }
                        hi = Some(v);
                        true
                    }
                    (_, k) if TRANSFORMS.contains(&k) => {
                        transform_field(p, key, &mut transform)?;
                        true
                    }
                    _ => false,
                })
            })?;
            let missing =
                |p: &mut Parser, what: &str| p.error_at(&t, format!("{kind} is missing its {what}"));
            let mut frame = Affine::identity();
            let prim = match kind.as_str() {
                "cylinder" | "cone" => match (lo, hi, radius) {
                    (Some(b), Some(top), Some(r)) => {
                        let (b, top) = (b, top);
                        frame = Affine::axis_frame(b, top - b, r);
                        if kind == "cylinder" { Prim::Cylinder } else { Prim::Cone }
                    }
                    (None, ..) => return Err(missing(p, "base")),
                    (_, None, _) => return Err(missing(p, if kind == "cone" { "apex" } else { "top" })),
                    _ => return Err(missing(p, "radius")),
                },
                "sphere" => match (centre, radius) {
                    (Some(c), Some(r)) => Prim::Sphere { c, r },
                    (None, _) => return Err(missing(p, "centre")),
                    _ => return Err(missing(p, "radius")),
                },
                "plane" => match normal {
                    // Scaled first, so that a normal like 1e300 1e300 0 does not overflow to zero.
                    Some(n) => Prim::Plane { n: (n * (1.0 / n.max_abs())).normalize(), k: offset.unwrap_or(0.0) },
                    None => return Err(missing(p, "normal")),
                },
                _ => match (lo, hi) {
                    (Some(l), Some(h)) => {
                        if (0..3).any(|a| l.get(a) > h.get(a)) {
                            return Err(p.error_at(&t, "box: min must not exceed max on any axis".into()));
                        }
                        Prim::Cuboid { lo: l, hi: h }
                    }
                    _ => return Err(missing(p, "min and max corners")),
                },
            };
            if !transform.after(&frame).is_usable() {
                return Err(p.error_at(&t, format!("{kind}: its size and transforms make a degenerate solid")));
            }
            Ok(Csg::Prim(prim).moved(&frame).moved(&transform))
        }
        other => Err(p.error_at(
            &t,
            format!(
                "expected a solid (sphere, plane, box, cylinder, cone, polygon, union, intersection, difference), found '{other}'"
            ),
        )),
    }
}
/// Transform keywords, accepted in every solid's block.
pub(super) const TRANSFORMS: [&str; 4] = ["translate", "scale", "rotate", "affine"];

/// Reads one transform and composes it after those already read (transforms apply in the
/// order written).
pub(super) fn transform_field(p: &mut Parser, key: &str, acc: &mut Affine<f64>) -> P<()> {
    let at_key = p.toks[p.pos.saturating_sub(1)].clone();
    let next = match key {
        "translate" => Affine::translate(p.vec3("translate")?),
        "scale" => Affine::scale(p.positive("scale", "a scale")?),
        "rotate" => {
            let at = p.peek().clone();
            let axis = p.vec3("the rotation axis")?;
            if axis.length() == 0.0 {
                return Err(p.error_at(&at, "expected a non-zero rotation axis, found 0 0 0".into()));
            }
            Affine::rotate(axis, p.number("the rotation angle")?)
        }
        _ => {
            let at = p.peek().clone();
            let mut v = [0.0; 12];
            for x in &mut v {
                *x = p.number("affine")?;
            }
            let a = Affine {
                m: [[v[0], v[1], v[2]], [v[3], v[4], v[5]], [v[6], v[7], v[8]]],
                t: V3::new(v[9], v[10], v[11]),
            };
            if a.inverse().is_none() {
                return Err(p.error_at(&at, "expected an invertible affine map, found a singular one".into()));
            }
            a
        }
    };
    let composed = next.after(acc);
    if !composed.is_usable() {
        return Err(p.error_at(
            &at_key,
            format!("'{key}' makes the transforms degenerate (a zero, infinite or singular map)"),
        ));
    }
    *acc = composed;
    Ok(())
}

/// The solids and transforms of a combination's block, up to its closing brace.
fn combination_parts(p: &mut Parser, kind: &str) -> P<(Vec<Csg<f64>>, Affine<f64>, bool)> {
    let mut parts = Vec::new();
    let mut failed = false;
    let mut transform = Affine::<f64>::identity();
    loop {
        match p.peek().tok.clone() {
            Tok::Close => {
                p.next();
                break;
            }
            Tok::Eof => {
                let e = p.peek().clone();
                return Err(p.error_at(&e, format!("expected '}}' to close {kind}, found end of file")));
            }
            Tok::Word(w) if TRANSFORMS.contains(&w.as_str()) => {
                p.next();
                transform_field(p, &w, &mut transform)?;
            }
            _ => match solid(p) {
                Ok(s) => parts.push(s),
                Err(_) => failed = true,
            },
        }
    }
    Ok((parts, transform, failed))
}
