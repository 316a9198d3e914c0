//! NFF, the Neutral File Format of Eric Haines' Standard Procedural Databases, read by tokens
//! (so the one-line and multi-line forms both parse), with every error collected.
//!
//! Mapping to the tracer's scene:
//! - `v` / `from` / `at` / `up` / `angle` / `hither` / `resolution`: the camera. NFF's angle
//!   spans the centres of the edge pixels, so the field of view over the full image height is
//!   `2 atan(tan(angle / 2) h / (h - 1))`. `hither` is read and not used (no near clipping).
//! - `b`: background; `l x y z [r g b]`: a point light (without a colour, every light gets
//!   `1 / sqrt(number of lights)`, so the total stays near 1); ambient is 0.
//! - `f r g b Kd Ks Shine T ior`: the material of the primitives that follow; `Ks` is also the
//!   mirror reflection, as in the SPD renderers.
//! - `s`: sphere; `c`: cylinder or (truncated) cone, rendered capped (as a solid); `p`: polygon;
//!   `pp`: polygon patch, its vertex normals interpolated over it for shading (the hit, the
//!   object id and the secondary rays' offsets keep the flat normal).
//! - A polygon whose vertices are all in one line (or all one point: zero area, as the SPD
//!   generators emit at a patch's pole) is skipped, and [`parse_with_warnings`] reports one
//!   warning that counts them and points at the first; real data has them and renderers skip
//!   them.

use crate::geom::Prim;
use crate::geom::csg::Csg;
use crate::geom::polygon::newell_normal;
use crate::io::Diagnostic;
use crate::math::{Affine, V3};
use crate::scene::{Camera, Light, Material, Object, Scene};

struct Tok<'a> {
    text: &'a str,
    line: usize,
    col: usize,
}

struct Reader<'a> {
    toks: Vec<Tok<'a>>,
    pos: usize,
    errs: Vec<Diagnostic>,
    eof: (usize, usize),
}

impl<'a> Reader<'a> {
    fn new(src: &'a str) -> Reader<'a> {
        let mut toks = Vec::new();
        for (ln, line) in src.lines().enumerate() {
            let line = line.split('#').next().unwrap_or("");
            let mut chars = line.char_indices().peekable();
            while let Some(&(start, c)) = chars.peek() {
                if c.is_whitespace() {
                    chars.next();
                    continue;
                }
                let mut end = line.len();
                while let Some(&(j, c2)) = chars.peek() {
                    if c2.is_whitespace() {
                        end = j;
                        break;
                    }
                    chars.next();
                }
                toks.push(Tok {
                    text: &line[start..end],
                    line: ln + 1,
                    col: line[..start].chars().count() + 1,
                });
            }
        }
        let eof =
            (src.matches('\n').count() + 1, src.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1);
        Reader { toks, pos: 0, errs: Vec::new(), eof }
    }
    fn at(&self) -> (usize, usize, String) {
        self.toks.get(self.pos).map_or((self.eof.0, self.eof.1, "end of file".into()), |t| {
            (t.line, t.col, format!("'{}'", t.text))
        })
    }
    fn err(&mut self, message: String) {
        let (line, col, _) = self.at();
        self.errs.push(Diagnostic { line, col, message });
    }
    fn num(&mut self, what: &str) -> Option<f64> {
        let v = self.toks.get(self.pos).map(|t| t.text.parse::<f64>());
        match v {
            Some(Ok(x)) if x.is_finite() => {
                self.pos += 1;
                Some(x)
            }
            Some(Ok(_)) => {
                let (_, _, found) = self.at();
                self.err(format!("expected a finite number for {what}, found {found}"));
                None
            }
            _ => {
                let (_, _, found) = self.at();
                self.err(format!("expected a number for {what}, found {found}"));
                None
            }
        }
    }
    fn vec3(&mut self, what: &str) -> Option<V3<f64>> {
        Some(V3::new(self.num(what)?, self.num(what)?, self.num(what)?))
    }
    fn keyword(&mut self, kw: &str) -> Option<()> {
        if self.toks.get(self.pos).is_some_and(|t| t.text == kw) {
            self.pos += 1;
            Some(())
        } else {
            let (_, _, found) = self.at();
            self.err(format!("expected '{kw}', found {found}"));
            None
        }
    }
    fn next_is_number(&self) -> bool {
        self.toks.get(self.pos).is_some_and(|t| t.text.parse::<f64>().is_ok())
    }
    fn count(&mut self, what: &str) -> Option<usize> {
        let (_, _, found) = self.at();
        let v = self.num(what)?;
        if v.fract() != 0.0 || !(3.0..=1e6).contains(&v) {
            self.pos -= 1;
            self.err(format!("expected a vertex count of at least 3, found {found}"));
            self.pos += 1;
            return None;
        }
        Some(v as usize)
    }
}

/// A capped cylinder or cone between two points: a cone from `b` (radius `rb`) narrowing to a
/// point, or the truncated cone between radii `rb` and `ra`, as CSG.
fn cone_between(b: V3<f64>, rb: f64, a: V3<f64>, ra: f64) -> Option<Csg<f64>> {
    let frame = Affine::axis_frame;
    let ok = Affine::is_usable;
    let axis = a - b;
    if (rb - ra).abs() <= 1e-12 * rb.max(ra) {
        let f = frame(b, axis, rb);
        return ok(&f).then(|| Csg::Prim(Prim::Cylinder).moved(&f));
    }
    // Orient from the wide end; extend to the tip, then cut at the narrow end.
    let (base, r_wide, r_narrow, dir) = if rb > ra { (b, rb, ra, axis) } else { (a, ra, rb, -axis) };
    let full = dir * (r_wide / (r_wide - r_narrow));
    let (fc, fs) = (frame(base, full, r_wide), frame(base, dir, r_wide));
    if !ok(&fc) || !ok(&fs) {
        return None;
    }
    let cone = Csg::Prim(Prim::Cone).moved(&fc);
    if r_narrow == 0.0 {
        return Some(cone);
    }
    let slab = Csg::Prim(Prim::Cylinder).moved(&fs);
    Some(Csg::Intersection(Box::new(cone), Box::new(slab)))
}

/// Parses an NFF scene (dropping [`parse_with_warnings`]' warnings).
///
/// # Errors
/// Every problem found, with line and column, in file order.
pub fn parse(src: &str) -> Result<Scene, Vec<Diagnostic>> {
    parse_with_warnings(src).map(|(scene, _)| scene)
}

/// Parses an NFF scene, with what was read but left out: at most one warning, for the polygons
/// skipped as degenerate (their count, at the first one's position).
///
/// # Errors
/// Every problem found, with line and column, in file order.
pub fn parse_with_warnings(src: &str) -> Result<(Scene, Vec<Diagnostic>), Vec<Diagnostic>> {
    let src = crate::io::text::normalize(src);
    let mut r = Reader::new(&src);
    let mut degenerate: (usize, Option<(usize, usize)>) = (0, None);
    let mut camera: Option<Camera> = None;
    // Whether a `v` was read at all: a broken one has its own error, not also "no viewpoint".
    let mut viewpoint_seen = false;
    let mut lights: Vec<(Light, bool)> = Vec::new();
    let mut background = V3::splat(0.0);
    let mut materials: Vec<Material> = Vec::new();
    let mut objects = Vec::new();
    while r.pos < r.toks.len() {
        let kw = r.toks[r.pos].text;
        let start = r.pos;
        r.pos += 1;
        let ok: Option<()> = (|| {
            match kw {
                "v" => {
                    if viewpoint_seen {
                        r.pos = start;
                        r.err("a second viewpoint ('v'): an NFF file has one".into());
                        r.pos = start + 1;
                        return None;
                    }
                    viewpoint_seen = true;
                    r.keyword("from")?;
                    let from = r.vec3("from")?;
                    r.keyword("at")?;
                    let at = r.vec3("at")?;
                    r.keyword("up")?;
                    let up = r.vec3("up")?;
                    r.keyword("angle")?;
                    let angle = r.num("angle")?;
                    if !(angle > 0.0 && angle < 180.0) {
                        r.pos -= 1;
                        r.err(format!("expected an angle in (0, 180) degrees, found '{angle}'"));
                        r.pos += 1;
                        return None;
                    }
                    r.keyword("hither")?;
                    r.num("hither")?;
                    r.keyword("resolution")?;
                    let (w, h) = (r.num("resolution")?, r.num("resolution")?);
                    if !(1.0..=32768.0).contains(&w)
                        || !(1.0..=32768.0).contains(&h)
                        || w.fract() != 0.0
                        || h.fract() != 0.0
                    {
                        r.pos -= 1;
                        r.err(format!("expected a resolution of whole pixels in 1..=32768, found {w} {h}"));
                        r.pos += 1;
                        return None;
                    }
                    let (w, h) = (w as usize, h as usize);
                    let half = (angle.to_radians() * 0.5).tan()
                        * if h > 1 { h as f64 / (h as f64 - 1.0) } else { 1.0 };
                    camera = Some(Camera {
                        eye: from,
                        look_at: at,
                        up,
                        fov_deg: 2.0 * half.atan().to_degrees(),
                        width: w,
                        height: h,
                    });
                }
                "b" => background = r.vec3("the background colour")?,
                "l" => {
                    let pos = r.vec3("the light position")?;
                    let colour = if r.next_is_number() { Some(r.vec3("the light colour")?) } else { None };
                    lights.push((Light { pos, colour: colour.unwrap_or(V3::splat(1.0)) }, colour.is_some()));
                }
                "f" => {
                    let colour = r.vec3("the colour")?;
                    let (kd, ks, shine, t, ior) = (
                        r.num("Kd")?,
                        r.num("Ks")?,
                        r.num("Shine")?,
                        r.num("T")?,
                        r.num("the index of refraction")?,
                    );
                    if t > 0.0 && (ior.is_nan() || ior <= 0.0) {
                        r.pos -= 1;
                        r.err(format!("expected an index of refraction > 0 for a transparent material (T = {t}), found '{ior}'"));
                        r.pos += 1;
                        return None;
                    }
                    materials.push(Material {
                        name: format!("f{}", materials.len()),
                        colour,
                        diffuse: kd.clamp(0.0, 1.0),
                        specular: ks.clamp(0.0, 1.0),
                        shininess: shine.clamp(0.0, 1e4),
                        reflection: ks.clamp(0.0, 1.0),
                        transmission: t.clamp(0.0, 1.0),
                        // Opaque materials often carry 0 here; it is never used for them.
                        ior: if ior > 0.0 { ior } else { 1.0 },
                    });
                }
                "s" | "c" | "p" | "pp" => {
                    let mut normals = Vec::new();
                    let solid = match kw {
                        "s" => {
                            let c = r.vec3("the centre")?;
                            let rad = r.num("the radius")?;
                            if rad <= 0.0 {
                                r.pos -= 1;
                                r.err(format!("expected a radius > 0, found '{rad}'"));
                                r.pos += 1;
                                return None;
                            }
                            Csg::Prim(Prim::Sphere { c, r: rad })
                        }
                        "c" => {
                            let (b, rb) = (r.vec3("the base")?, r.num("the base radius")?);
                            let (a, ra) = (r.vec3("the apex")?, r.num("the apex radius")?);
                            if rb < 0.0 || ra < 0.0 || rb.max(ra) == 0.0 || b == a {
                                let end = r.pos;
                                r.pos = start;
                                r.err("expected a cone with distinct ends and radii >= 0, not both 0".into());
                                r.pos = end;
                                return None;
                            }
                            match cone_between(b, rb, a, ra) {
                                Some(c) => c,
                                None => {
                                    let end = r.pos;
                                    r.pos = start;
                                    r.err("expected a cone whose size can be represented (not vanishingly small)".into());
                                    r.pos = end;
                                    return None;
                                }
                            }
                        }
                        _ => {
                            let n = r.count("the vertex count")?;
                            let mut verts = Vec::with_capacity(n);
                            for _ in 0..n {
                                verts.push(r.vec3("a vertex")?);
                                if kw == "pp" {
                                    let at = r.pos;
                                    let nv = r.vec3("a vertex normal")?;
                                    if nv.length().is_nan() || nv.length() <= 0.0 {
                                        let end = r.pos;
                                        r.pos = at;
                                        r.err("expected a vertex normal of non-zero length".into());
                                        r.pos = end;
                                        return None;
                                    }
                                    normals.push(nv.normalize());
                                }
                            }
                            let Some(normal) = newell_normal(&verts) else {
                                // Zero area: nothing to hit. Counted, reported once, skipped.
                                let at = (r.toks[start].line, r.toks[start].col);
                                degenerate = (degenerate.0 + 1, degenerate.1.or(Some(at)));
                                return Some(());
                            };
                            Csg::Polygon { verts, n: normal }
                        }
                    };
                    if materials.is_empty() {
                        r.pos = start;
                        r.err(format!("'{kw}' before any 'f': a primitive needs a material"));
                        r.pos = start + 1;
                        return None;
                    }
                    objects.push(Object { solid, material: materials.len() - 1, normals });
                }
                other => {
                    r.pos = start;
                    r.err(format!("unknown keyword '{other}'; expected v, b, l, f, s, c, p, pp or #"));
                    r.pos = start + 1;
                    return None;
                }
            }
            Some(())
        })();
        if ok.is_none() {
            // Skip to the next token that starts a statement.
            while r.pos < r.toks.len()
                && !["v", "b", "l", "f", "s", "c", "p", "pp"].contains(&r.toks[r.pos].text)
            {
                r.pos += 1;
            }
        }
    }
    let Some(camera) = camera else {
        if !viewpoint_seen {
            r.errs
                .insert(0, Diagnostic { line: 1, col: 1, message: "the file has no viewpoint ('v')".into() });
        }
        return Err(r.errs);
    };
    let uncoloured = (lights.len() as f64).sqrt().max(1.0);
    let lights = lights
        .into_iter()
        .map(|(mut l, coloured)| {
            if !coloured {
                l.colour = V3::splat(1.0 / uncoloured);
            }
            l
        })
        .collect();
    let scene = Scene { camera, lights, ambient: V3::splat(0.0), background, materials, objects };
    if r.errs.is_empty() {
        let more: Vec<Diagnostic> =
            scene.validate().into_iter().map(|m| Diagnostic { line: 1, col: 1, message: m }).collect();
        r.errs.extend(more);
    }
    if r.errs.is_empty() {
        let warnings = match degenerate {
            (n, Some((line, col))) => vec![Diagnostic {
                line,
                col,
                message: format!(
                    "skipped {n} degenerate polygon{} (zero area: vertices in one line, or a bow-tie whose halves cancel), the first here",
                    if n == 1 { "" } else { "s" }
                ),
            }],
            _ => Vec::new(),
        };
        Ok((scene, warnings))
    } else {
        r.errs.sort_by_key(|d| (d.line, d.col));
        Err(r.errs)
    }
}

/// Writes a scene as NFF, when NFF can say it: spheres and polygons with their materials, point
/// lights, the background and the camera (angle converted back to NFF's edge-pixel-centre
/// convention). Reading the result with [`parse`] gives the same scene.
///
/// # Errors
/// When the scene has something NFF cannot express (CSG, planes, boxes, transformed solids,
/// ambient light), naming it.
pub fn write(scene: &Scene) -> Result<String, String> {
    use std::fmt::Write;
    let c = &scene.camera;
    if scene.ambient != V3::splat(0.0) {
        return Err("NFF has no ambient light".into());
    }
    let h = c.height as f64;
    let half = (c.fov_deg.to_radians() * 0.5).tan() / if c.height > 1 { h / (h - 1.0) } else { 1.0 };
    let v = |a: V3<f64>| format!("{} {} {}", a.x, a.y, a.z);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "v\nfrom {}\nat {}\nup {}\nangle {}\nhither 0\nresolution {} {}",
        v(c.eye),
        v(c.look_at),
        v(c.up),
        2.0 * half.atan().to_degrees(),
        c.width,
        c.height
    );
    let _ = writeln!(s, "b {}", v(scene.background));
    for l in &scene.lights {
        let _ = writeln!(s, "l {} {}", v(l.pos), v(l.colour));
    }
    let mut current = None;
    for (i, o) in scene.objects.iter().enumerate() {
        if current != Some(o.material) {
            let m = &scene.materials[o.material];
            if m.reflection != m.specular {
                return Err(format!("material '{}': NFF's Ks is both specular and reflection", m.name));
            }
            let _ = writeln!(
                s,
                "f {} {} {} {} {} {}",
                v(m.colour),
                m.diffuse,
                m.specular,
                m.shininess,
                m.transmission,
                m.ior
            );
            current = Some(o.material);
        }
        match &o.solid {
            Csg::Prim(Prim::Sphere { c, r }) => {
                let _ = writeln!(s, "s {} {} {} {}", c.x, c.y, c.z, r);
            }
            Csg::Polygon { verts, .. } if !o.normals.is_empty() => {
                let _ = writeln!(s, "pp {}", verts.len());
                for (p, n) in verts.iter().zip(&o.normals) {
                    let _ = writeln!(s, "{} {} {} {} {} {}", p.x, p.y, p.z, n.x, n.y, n.z);
                }
            }
            Csg::Polygon { verts, .. } => {
                let _ = writeln!(s, "p {}", verts.len());
                for p in verts {
                    let _ = writeln!(s, "{} {} {}", p.x, p.y, p.z);
                }
            }
            _ => return Err(format!("object {i}: NFF writes only spheres and polygons")),
        }
    }
    Ok(s)
}
