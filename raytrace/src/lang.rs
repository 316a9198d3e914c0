//! The scene description language (CSG based): a tokenizer and a recursive-descent parser that
//! collects every error with its line, column, the offending text and what was expected, and
//! never panics. The grammar is in `docs/SCENES.md`.

use std::collections::HashMap;
use std::fmt;

use crate::csg::Csg;
use crate::geom::Prim;
use crate::math::{Affine, V3};
use crate::scene::{Camera, Light, Material, Object, Scene};

/// One problem in a scene file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// 1-based line.
    pub line: usize,
    /// 1-based column (in characters).
    pub col: usize,
    /// What is wrong, naming the offending text and what was expected.
    pub message: String,
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}: error: {}", self.line, self.col, self.message)
    }
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Word(String),
    Num(f64),
    /// Text that looks like a number but is not one.
    Bad,
    Open,
    Close,
    Eof,
}

#[derive(Clone, Debug)]
struct Token {
    tok: Tok,
    text: String,
    line: usize,
    col: usize,
}

/// The keywords that start a statement.
const STATEMENTS: [&str; 6] = ["camera", "light", "material", "object", "ambient", "background"];

fn tokenize(src: &str, errs: &mut Vec<Diagnostic>) -> Vec<Token> {
    let mut out = Vec::new();
    for (ln, line) in src.lines().enumerate() {
        let chars: Vec<char> = line.chars().collect();
        let mut i = 0;
        while i < chars.len() {
            let c = chars[i];
            if c == '#' {
                break;
            }
            if c.is_whitespace() {
                i += 1;
                continue;
            }
            let start = i;
            let tok = if c == '{' {
                i += 1;
                Tok::Open
            } else if c == '}' {
                i += 1;
                Tok::Close
            } else {
                while i < chars.len() && !chars[i].is_whitespace() && !matches!(chars[i], '{' | '}' | '#') {
                    i += 1;
                }
                let text: String = chars[start..i].iter().collect();
                let first = text.chars().next().unwrap_or(' ');
                if let Ok(v) = text.parse::<f64>() {
                    // Includes "nan" and "inf", refused where a number is read.
                    Tok::Num(v)
                } else if first.is_ascii_digit() || first == '-' || first == '+' || first == '.' {
                    Tok::Bad
                } else if text.chars().all(|ch| ch.is_alphanumeric() || ch == '_' || ch == '-') {
                    Tok::Word(text)
                } else {
                    errs.push(Diagnostic {
                        line: ln + 1,
                        col: start + 1,
                        message: format!("unexpected '{text}'"),
                    });
                    continue;
                }
            };
            out.push(Token { tok, text: chars[start..i].iter().collect(), line: ln + 1, col: start + 1 });
        }
    }
    // End of file: just past the last character (line 2, column 1 after "a\n").
    let line = src.matches('\n').count() + 1;
    let col = src.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    out.push(Token { tok: Tok::Eof, text: "end of file".into(), line, col });
    out
}

struct Parser {
    toks: Vec<Token>,
    pos: usize,
    errs: Vec<Diagnostic>,
}

/// A parse step failed; the error is recorded and the parser resynchronises.
struct Failed;

type P<T> = Result<T, Failed>;

impl Parser {
    fn peek(&self) -> &Token {
        &self.toks[self.pos]
    }
    fn next(&mut self) -> Token {
        let t = self.toks[self.pos].clone();
        if self.pos + 1 < self.toks.len() {
            self.pos += 1;
        }
        t
    }
    fn error_at(&mut self, t: &Token, message: String) -> Failed {
        self.errs.push(Diagnostic { line: t.line, col: t.col, message });
        Failed
    }
    fn found(t: &Token) -> String {
        if t.tok == Tok::Eof { "end of file".into() } else { format!("'{}'", t.text) }
    }
    fn expect_open(&mut self, what: &str) -> P<()> {
        let t = self.next();
        if t.tok == Tok::Open {
            Ok(())
        } else {
            Err(self.error_at(&t, format!("expected '{{' after {what}, found {}", Self::found(&t))))
        }
    }
    fn number(&mut self, what: &str) -> P<f64> {
        let t = self.next();
        match t.tok {
            Tok::Num(v) if v.is_finite() => Ok(v),
            Tok::Num(_) => {
                Err(self.error_at(&t, format!("expected a finite number for {what}, found '{}'", t.text)))
            }
            Tok::Bad => Err(self.error_at(&t, format!("expected a number for {what}, found '{}'", t.text))),
            _ => Err(self.error_at(&t, format!("expected a number for {what}, found {}", Self::found(&t)))),
        }
    }
    /// A number that must be > 0 (`what` for a missing number, `noun` for a wrong one).
    fn positive(&mut self, what: &str, noun: &str) -> P<f64> {
        let at = self.peek().clone();
        let v = self.number(what)?;
        if v <= 0.0 {
            return Err(self.error_at(&at, format!("expected {noun} > 0, found '{}'", at.text)));
        }
        Ok(v)
    }
    fn vec3(&mut self, what: &str) -> P<[f64; 3]> {
        Ok([self.number(what)?, self.number(what)?, self.number(what)?])
    }
    fn word(&mut self, what: &str) -> P<(String, Token)> {
        let t = self.next();
        match &t.tok {
            Tok::Word(w) => Ok((w.clone(), t.clone())),
            _ => Err(self.error_at(&t, format!("expected {what}, found {}", Self::found(&t)))),
        }
    }
    /// Skips to just past the `}` closing the current block (depth counts from inside it).
    fn skip_block(&mut self) {
        let mut depth = 1;
        loop {
            match self.next().tok {
                Tok::Open => depth += 1,
                Tok::Close => {
                    depth -= 1;
                    if depth == 0 {
                        return;
                    }
                }
                Tok::Eof => return,
                _ => {}
            }
        }
    }
    /// Parses `key values...` pairs until `}`; `f` handles one key and returns false for an
    /// unknown one. Every bad field is reported and the block is read to its end; the result is
    /// then `Err`, so that the caller does not go on to report what the bad field left missing.
    fn fields(&mut self, block: &str, mut f: impl FnMut(&mut Parser, &str, &Token) -> P<bool>) -> P<()> {
        let before = self.errs.len();
        loop {
            let t = self.peek().clone();
            match &t.tok {
                Tok::Close => {
                    self.next();
                    return if self.errs.len() > before { Err(Failed) } else { Ok(()) };
                }
                Tok::Eof => {
                    return Err(
                        self.error_at(&t, format!("expected '}}' to close {block}, found end of file"))
                    );
                }
                Tok::Word(w) => {
                    self.next();
                    match f(self, w, &t) {
                        Ok(true) => {}
                        Ok(false) => {
                            self.error_at(&t, format!("unknown keyword '{w}' in {block}"));
                            // Skip the values of the unknown key.
                            while matches!(self.peek().tok, Tok::Num(_) | Tok::Bad) {
                                self.next();
                            }
                        }
                        Err(Failed) => {
                            while matches!(self.peek().tok, Tok::Num(_) | Tok::Bad) {
                                self.next();
                            }
                        }
                    }
                }
                _ => {
                    self.next();
                    self.error_at(&t, format!("expected a keyword in {block}, found {}", Self::found(&t)));
                }
            }
        }
    }
}

/// A solid with its position in the file, for messages.
fn solid(p: &mut Parser) -> P<Csg<f64>> {
    let (kind, t) =
        p.word("a solid (sphere, plane, box, cylinder, cone, polygon, union, intersection, difference)")?;
    let boxed = |c: Csg<f64>| Box::new(c);
    match kind.as_str() {
        "union" | "intersection" | "difference" => {
            p.expect_open(&kind)?;
            let mut parts = Vec::new();
            let mut transform = Affine::<f64>::identity();
            loop {
                match p.peek().tok.clone() {
                    Tok::Close => {
                        p.next();
                        break;
                    }
                    Tok::Eof => {
                        let e = p.peek().clone();
                        return Err(
                            p.error_at(&e, format!("expected '}}' to close {kind}, found end of file"))
                        );
                    }
                    Tok::Word(w) if TRANSFORMS.contains(&w.as_str()) => {
                        p.next();
                        transform_field(p, &w, &mut transform)?;
                    }
                    _ => {
                        if let Ok(s) = solid(p) {
                            parts.push(s);
                        }
                    }
                }
            }
            if parts.len() < 2 {
                return Err(
                    p.error_at(&t, format!("{kind} needs at least two solids, found {}", parts.len()))
                );
            }
            let mut it = parts.into_iter();
            let first = it.next().expect("two parts");
            let node = it.fold(first, |a, b| match kind.as_str() {
                "union" => Csg::Union(boxed(a), boxed(b)),
                "intersection" => Csg::Intersection(boxed(a), boxed(b)),
                _ => Csg::Difference(boxed(a), boxed(b)),
            });
            Ok(node.moved(&transform))
        }
        "polygon" => {
            p.expect_open("polygon")?;
            let mut verts: Vec<V3<f64>> = Vec::new();
            let mut transform = Affine::<f64>::identity();
            p.fields("polygon", |p, key, _| {
                Ok(match key {
                    "vertex" => {
                        verts.push(V3::of(p.vec3("a vertex")?));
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
                        let len = V3::<f64>::of(n).length();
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
                        let (b, top) = (V3::<f64>::of(b), V3::<f64>::of(top));
                        frame = Affine::axis_frame(b, top - b, r);
                        if kind == "cylinder" { Prim::Cylinder } else { Prim::Cone }
                    }
                    (None, ..) => return Err(missing(p, "base")),
                    (_, None, _) => return Err(missing(p, if kind == "cone" { "apex" } else { "top" })),
                    _ => return Err(missing(p, "radius")),
                },
                "sphere" => match (centre, radius) {
                    (Some(c), Some(r)) => Prim::Sphere { c: V3::of(c), r },
                    (None, _) => return Err(missing(p, "centre")),
                    _ => return Err(missing(p, "radius")),
                },
                "plane" => match normal {
                    Some(n) => Prim::Plane { n: V3::<f64>::of(n).normalize(), k: offset.unwrap_or(0.0) },
                    None => return Err(missing(p, "normal")),
                },
                _ => match (lo, hi) {
                    (Some(l), Some(h)) => {
                        if (0..3).any(|a| l[a] > h[a]) {
                            return Err(p.error_at(&t, "box: min must not exceed max on any axis".into()));
                        }
                        Prim::Cuboid { lo: V3::of(l), hi: V3::of(h) }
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

/// A polygon's unit normal by Newell's method (robust for any simple polygon), or `None` when
/// it has fewer than 3 vertices or they are collinear.
pub fn newell_normal(v: &[V3<f64>]) -> Option<V3<f64>> {
    if v.len() < 3 {
        return None;
    }
    let mut n = V3::splat(0.0);
    for i in 0..v.len() {
        let (a, b) = (v[i], v[(i + 1) % v.len()]);
        n.x += (a.y - b.y) * (a.z + b.z);
        n.y += (a.z - b.z) * (a.x + b.x);
        n.z += (a.x - b.x) * (a.y + b.y);
    }
    let len = n.length();
    (len > 0.0 && len.is_finite()).then(|| n * (1.0 / len))
}

/// Transform keywords, accepted in every solid's block.
const TRANSFORMS: [&str; 4] = ["translate", "scale", "rotate", "affine"];

/// Reads one transform and composes it after those already read (transforms apply in the
/// order written).
fn transform_field(p: &mut Parser, key: &str, acc: &mut Affine<f64>) -> P<()> {
    let at_key = p.toks[p.pos.saturating_sub(1)].clone();
    let next = match key {
        "translate" => Affine::translate(V3::of(p.vec3("translate")?)),
        "scale" => Affine::scale(p.positive("scale", "a scale")?),
        "rotate" => {
            let at = p.peek().clone();
            let axis = V3::<f64>::of(p.vec3("the rotation axis")?);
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

/// Parses a scene. On failure, every problem found, in file order.
///
/// # Errors
/// The diagnostics, one per problem.
pub fn parse(src: &str) -> Result<Scene, Vec<Diagnostic>> {
    let mut errs = Vec::new();
    let toks = tokenize(src, &mut errs);
    let mut p = Parser { toks, pos: 0, errs };
    let mut camera: Option<Camera> = None;
    let mut saw_camera = false;
    let mut lights = Vec::new();
    let mut ambient = [0.1; 3];
    let mut background = [0.0; 3];
    let mut materials: Vec<Material> = Vec::new();
    let mut mat_index: HashMap<String, usize> = HashMap::new();
    let mut objects = Vec::new();
    loop {
        let t = p.peek().clone();
        let kw = match &t.tok {
            Tok::Eof => break,
            Tok::Word(w) => w.clone(),
            _ => {
                p.next();
                p.error_at(&t, format!("expected a statement (camera, light, material, object, ambient, background), found {}", Parser::found(&t)));
                continue;
            }
        };
        let start = p.pos;
        p.next();
        let r: P<()> = (|| {
            match kw.as_str() {
                "ambient" => ambient = p.vec3("ambient")?,
                "background" => background = p.vec3("background")?,
                "camera" => {
                    saw_camera = true;
                    p.expect_open("camera")?;
                    let mut c = Camera {
                        eye: [0.0, 0.0, 5.0],
                        look_at: [0.0; 3],
                        up: [0.0, 1.0, 0.0],
                        fov_deg: 45.0,
                        width: 640,
                        height: 480,
                    };
                    p.fields("camera", |p, key, _| {
                        Ok(match key {
                            "eye" => {
                                c.eye = p.vec3("eye")?;
                                true
                            }
                            "look_at" => {
                                c.look_at = p.vec3("look_at")?;
                                true
                            }
                            "up" => {
                                c.up = p.vec3("up")?;
                                true
                            }
                            "fov" => {
                                let at = p.peek().clone();
                                let f = p.number("fov")?;
                                if !(f > 0.0 && f < 180.0) {
                                    return Err(p.error_at(
                                        &at,
                                        format!(
                                            "expected a field of view in (0, 180) degrees, found '{}'",
                                            at.text
                                        ),
                                    ));
                                }
                                c.fov_deg = f;
                                true
                            }
                            "resolution" => {
                                for side in 0..2 {
                                    let at = p.peek().clone();
                                    let v = p.number("resolution")?;
                                    if !((1.0..=32768.0).contains(&v) && v.fract() == 0.0) {
                                        return Err(p.error_at(
                                            &at,
                                            format!(
                                                "expected a whole number of pixels in 1..=32768, found '{}'",
                                                at.text
                                            ),
                                        ));
                                    }
                                    if side == 0 { c.width = v as usize } else { c.height = v as usize }
                                }
                                true
                            }
                            _ => false,
                        })
                    })?;
                    if camera.replace(c).is_some() {
                        p.error_at(&t, "a second camera (a scene has one)".into());
                    }
                }
                "light" => {
                    p.expect_open("light")?;
                    let mut l = Light { pos: [0.0; 3], colour: [1.0; 3] };
                    let mut has_pos = false;
                    p.fields("light", |p, key, _| {
                        Ok(match key {
                            "position" => {
                                l.pos = p.vec3("position")?;
                                has_pos = true;
                                true
                            }
                            "colour" | "color" => {
                                l.colour = p.vec3("colour")?;
                                true
                            }
                            _ => false,
                        })
                    })?;
                    if !has_pos {
                        return Err(p.error_at(&t, "light is missing its position".into()));
                    }
                    lights.push(l);
                }
                "material" => {
                    let (name, nt) = p.word("a material name")?;
                    p.expect_open("the material name")?;
                    let mut m = Material {
                        name: name.clone(),
                        colour: [1.0; 3],
                        diffuse: 0.8,
                        specular: 0.0,
                        shininess: 10.0,
                        reflection: 0.0,
                        transmission: 0.0,
                        ior: 1.0,
                    };
                    let read = p.fields("material", |p, key, _| {
                        let at = p.peek().clone();
                        let coef = |p: &mut Parser, dst: &mut f64, lo: f64, hi: f64| -> P<bool> {
                            let v = p.number(key)?;
                            if !(v >= lo && v <= hi) {
                                return Err(p.error_at(
                                    &at,
                                    format!("expected {key} in [{lo}, {hi}], found '{}'", at.text),
                                ));
                            }
                            *dst = v;
                            Ok(true)
                        };
                        match key {
                            "colour" | "color" => {
                                m.colour = p.vec3("colour")?;
                                Ok(true)
                            }
                            "diffuse" => coef(p, &mut m.diffuse, 0.0, 1.0),
                            "specular" => coef(p, &mut m.specular, 0.0, 1.0),
                            "shininess" => coef(p, &mut m.shininess, 0.0, 1e4),
                            "reflection" => coef(p, &mut m.reflection, 0.0, 1.0),
                            "transmission" => coef(p, &mut m.transmission, 0.0, 1.0),
                            "ior" => coef(p, &mut m.ior, 1e-3, 10.0),
                            _ => Ok(false),
                        }
                    });
                    // A material with a bad field is still defined, so that the objects using it
                    // are not reported too.
                    if mat_index.insert(name.clone(), materials.len()).is_some() {
                        p.error_at(&nt, format!("material '{name}' is defined twice"));
                    }
                    materials.push(m);
                    read?;
                }
                "object" => {
                    let (name, nt) = p.word("a material name")?;
                    p.expect_open("the object's material name")?;
                    // A broken solid has been reported; the statement is skipped as a whole.
                    let s = solid(&mut p)?;
                    if s.is_degenerate() {
                        return Err(
                            p.error_at(&t, "the object's transforms compose to a degenerate map".into())
                        );
                    }
                    let close = p.next();
                    if close.tok != Tok::Close {
                        return Err(p.error_at(
                            &close,
                            format!(
                                "expected '}}' after the object's solid, found {}",
                                Parser::found(&close)
                            ),
                        ));
                    }
                    match mat_index.get(&name) {
                        Some(&material) => objects.push(Object { solid: s, material }),
                        None => {
                            return Err(p.error_at(
                                &nt,
                                format!("unknown material '{name}' (define it before the object)"),
                            ));
                        }
                    }
                }
                other => {
                    let msg = format!(
                        "unknown keyword '{other}'; expected camera, light, material, object, ambient or background"
                    );
                    return Err(p.error_at(&t, msg));
                }
            }
            Ok(())
        })();
        if r.is_err() {
            // Skip the failed statement as a whole, from its keyword: up to its first block
            // and over it, or up to the next statement keyword.
            p.pos = start + 1;
            loop {
                match &p.peek().tok {
                    Tok::Eof => break,
                    Tok::Open => {
                        p.next();
                        p.skip_block();
                        break;
                    }
                    Tok::Word(w) if STATEMENTS.contains(&w.as_str()) => break,
                    _ => {
                        p.next();
                    }
                }
            }
        }
    }
    let camera = match camera {
        Some(c) => c,
        None => {
            if !saw_camera {
                p.errs.push(Diagnostic { line: 1, col: 1, message: "the scene has no camera".into() });
            }
            Camera { eye: [0.0; 3], look_at: [0.0; 3], up: [0.0; 3], fov_deg: 0.0, width: 0, height: 0 }
        }
    };
    let scene = Scene { camera, lights, ambient, background, materials, objects };
    if p.errs.is_empty() {
        for e in scene.validate() {
            p.errs.push(Diagnostic { line: 1, col: 1, message: e });
        }
    }
    if p.errs.is_empty() {
        Ok(scene)
    } else {
        p.errs.sort_by_key(|d| (d.line, d.col));
        Err(p.errs)
    }
}

/// Writes a scene in the scene language; [`parse`] reads it back to the same scene (numbers are
/// written with Rust's shortest round-trip formatting).
pub fn write(scene: &Scene) -> String {
    use std::fmt::Write;
    let v = |a: [f64; 3]| format!("{} {} {}", a[0], a[1], a[2]);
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
        let _ = write!(s, "object {} {{ ", scene.materials[o.material].name);
        solid(&o.solid, &mut s);
        s.push_str(" }\n");
    }
    s
}
