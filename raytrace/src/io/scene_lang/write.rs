//! The scene language's writer.

use crate::geom::Prim;
use crate::geom::csg::Csg;
use crate::math::V3;
use crate::scene::Scene;

/// Writes a scene in the scene language; [`super::parse`] reads it back to the same scene (numbers are
/// written with Rust's shortest round-trip formatting).
pub fn write(scene: &Scene) -> String {
    use std::fmt::Write;
    let v = |a: V3<f64>| format!("{} {} {}", a.x, a.y, a.z);
    let mut s = String::new();
    let c = &scene.camera;
    let _ = writeln!(
        s,
        "camera {{\n  eye {}\n  look_at {}\n  up {}\n  fov {}\n  resolution {} {}\n}}",
        v(c.eye),
        v(c.look_at),
        v(c.up),
        c.fov_deg,
        c.width,
        c.height
    );
    let _ = writeln!(s, "ambient {}\nbackground {}", v(scene.ambient), v(scene.background));
    for l in &scene.lights {
        let _ = writeln!(s, "light {{ position {}  colour {} }}", v(l.pos), v(l.colour));
    }
    for m in &scene.materials {
        let _ = writeln!(
            s,
            "material {} {{ colour {}  diffuse {}  specular {}  shininess {}  reflection {}  transmission {}  ior {} }}",
            m.name,
            v(m.colour),
            m.diffuse,
            m.specular,
            m.shininess,
            m.reflection,
            m.transmission,
            m.ior
        );
    }
    fn solid(c: &Csg<f64>, out: &mut String) {
        solid_with(c, out, "");
    }
    /// Writes a solid, with `extra` (a transform) inside its block.
    fn solid_with(c: &Csg<f64>, out: &mut String, extra: &str) {
        let v = |a: V3<f64>| format!("{} {} {}", a.x, a.y, a.z);
        let sep = if extra.is_empty() { "" } else { " " };
        match c {
            Csg::Transform { solid: inner, to_world: a, .. } => {
                let m = &a.m;
                let aff = format!(
                    "affine {} {} {} {} {} {} {} {} {} {} {} {}",
                    m[0][0],
                    m[0][1],
                    m[0][2],
                    m[1][0],
                    m[1][1],
                    m[1][2],
                    m[2][0],
                    m[2][1],
                    m[2][2],
                    a.t.x,
                    a.t.y,
                    a.t.z
                );
                solid_with(inner, out, &format!("{aff}{sep}{extra}"));
            }
            Csg::Prim(Prim::Cylinder) => {
                out.push_str(&format!("cylinder {{ base 0 0 0  top 0 1 0  radius 1 {extra} }}"))
            }
            Csg::Prim(Prim::Cone) => {
                out.push_str(&format!("cone {{ base 0 0 0  apex 0 1 0  radius 1 {extra} }}"))
            }
            Csg::Prim(Prim::Sphere { c, r }) => {
                out.push_str(&format!("sphere {{ centre {}  radius {} {extra} }}", v(*c), r))
            }
            Csg::Prim(Prim::Plane { n, k }) => {
                out.push_str(&format!("plane {{ normal {}  offset {} {extra} }}", v(*n), k))
            }
            Csg::Prim(Prim::Cuboid { lo, hi }) => {
                out.push_str(&format!("box {{ min {}  max {} {extra} }}", v(*lo), v(*hi)))
            }
            Csg::Polygon { verts, .. } => {
                out.push_str("polygon {");
                for p in verts {
                    out.push_str(&format!(" vertex {}", v(*p)));
                }
                out.push_str(&format!(" {extra} }}"));
            }
            Csg::Union(a, b) | Csg::Intersection(a, b) | Csg::Difference(a, b) => {
                let kw = match c {
                    Csg::Union(..) => "union",
                    Csg::Intersection(..) => "intersection",
                    _ => "difference",
                };
                out.push_str(kw);
                out.push_str(" { ");
                solid(a, out);
                out.push(' ');
                solid(b, out);
                out.push_str(&format!(" {extra} }}"));
            }
        }
    }
    for o in &scene.objects {
        if !o.normals.is_empty() {
            // The language has no vertex normals: the polygon is written flat.
            s.push_str("# (this polygon's vertex normals are not expressible here: drawn flat)\n");
        }
        let _ = write!(s, "object {} {{ ", scene.materials[o.material].name);
        solid(&o.solid, &mut s);
        s.push_str(" }\n");
    }
    s
}
