//! The scene description language (CSG based): a tokenizer and a recursive-descent parser that
//! collects every error with its line, column, the offending text and what was expected, and
//! never panics. The grammar is in `docs/SCENES.md`.

mod solid;
mod tokens;
mod write;

pub use write::write;

use std::collections::HashMap;

use crate::io::Diagnostic;
use crate::math::V3;
use crate::scene::{Camera, Light, Material, Object, Scene};
use solid::solid;
use tokens::{P, Parser, STATEMENTS, Tok, tokenize};

/// Parses a scene. On failure, every problem found, in file order.
///
/// # Errors
/// The diagnostics, one per problem.
pub fn parse(src: &str) -> Result<Scene, Vec<Diagnostic>> {
    let src = crate::io::text::normalize(src);
    let mut errs = Vec::new();
    let toks = tokenize(&src, &mut errs);
    let mut p = Parser { toks, pos: 0, errs, depth: 0 };
    let mut camera: Option<Camera> = None;
    let mut saw_camera = false;
    let mut lights = Vec::new();
    let mut ambient = V3::splat(0.1);
    let mut background = V3::splat(0.0);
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
                        eye: V3::new(0.0, 0.0, 5.0),
                        look_at: V3::splat(0.0),
                        up: V3::new(0.0, 1.0, 0.0),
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
                    let mut l = Light { pos: V3::splat(0.0), colour: V3::splat(1.0) };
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
                        colour: V3::splat(1.0),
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
                        Some(&material) => objects.push(Object::new(s, material)),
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
            Camera {
                eye: V3::splat(0.0),
                look_at: V3::splat(0.0),
                up: V3::splat(0.0),
                fov_deg: 0.0,
                width: 0,
                height: 0,
            }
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
