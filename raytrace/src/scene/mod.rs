//! Scenes: camera, lights, materials and CSG objects, held in f64 and converted once to the
//! precision a technique runs in.

mod compiled;
mod id;
pub mod random;
mod tiles;

pub use compiled::Compiled;
pub use id::ObjectId;
pub use tiles::{BlockPixels, Rect, Tiles};

use crate::geom::Prim;
use crate::geom::bounds::bounding_box;
use crate::geom::csg::Csg;
use crate::math::{Affine, V3};

/// The farthest an object or light may reach from the eye for f32 arithmetic to square the
/// distance (`sqrt(f32::MAX)` is 1.84e19, less a margin): past it, the square overflows and a
/// sphere around the eye or an object that far away vanishes in f32 where f64 shows it.
pub const F32_REACH: f64 = 1.8e19;

/// Most pixels an image may have (8192 x 8192): a frame costs 20 bytes a pixel, a render with
/// its outputs' encodings about 29.
pub const MAX_PIXELS: usize = 1 << 26;

/// A pinhole camera.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    /// Eye position.
    pub eye: V3<f64>,
    /// Point looked at.
    pub look_at: V3<f64>,
    /// Up direction (need not be orthogonal to the view).
    pub up: V3<f64>,
    /// Vertical field of view in degrees, spanning the image's full height.
    pub fov_deg: f64,
    /// Image width in pixels.
    pub width: usize,
    /// Image height in pixels.
    pub height: usize,
}

/// A point light.
#[derive(Clone, Debug, PartialEq)]
pub struct Light {
    /// Position.
    pub pos: V3<f64>,
    /// Colour (linear RGB).
    pub colour: V3<f64>,
}

/// A surface material (Whitted's model).
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Name, as the scene file gives it.
    pub name: String,
    /// Surface colour (linear RGB).
    pub colour: V3<f64>,
    /// Diffuse coefficient.
    pub diffuse: f64,
    /// Specular (Phong highlight) coefficient.
    pub specular: f64,
    /// Phong exponent.
    pub shininess: f64,
    /// Mirror reflection coefficient.
    pub reflection: f64,
    /// Transmission coefficient.
    pub transmission: f64,
    /// Index of refraction (for transmission).
    pub ior: f64,
}

/// A top-level object: a CSG solid with one material.
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    /// The solid.
    pub solid: Csg<f64>,
    /// Index into [`Scene::materials`].
    pub material: usize,
    /// Shading normals at a polygon's vertices, in order (NFF's `pp` patches), interpolated over
    /// it for shading only (hits, ids and ray offsets keep the flat normal); empty for flat
    /// shading and for every other solid.
    pub normals: Vec<V3<f64>>,
}

impl Object {
    /// A flat-shaded object.
    pub fn new(solid: Csg<f64>, material: usize) -> Object {
        Object { solid, material, normals: Vec::new() }
    }
}

/// A whole scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The camera.
    pub camera: Camera,
    /// Point lights.
    pub lights: Vec<Light>,
    /// Ambient light colour.
    pub ambient: V3<f64>,
    /// Colour of rays that hit nothing.
    pub background: V3<f64>,
    /// Materials, referenced by index.
    pub materials: Vec<Material>,
    /// Objects, in scene-file order (their index is the object id).
    pub objects: Vec<Object>,
}

impl Scene {
    /// The same scene scaled by `s` about the origin, then moved by `t`: camera, lights and
    /// every solid. A robust tracer renders the same picture for any `s > 0` and `t`.
    pub fn transformed(&self, s: f64, t: V3<f64>) -> Scene {
        let p = |v: V3<f64>| v * s + t;
        let mut out = self.clone();
        out.camera.eye = p(self.camera.eye);
        out.camera.look_at = p(self.camera.look_at);
        for l in &mut out.lights {
            l.pos = p(l.pos);
        }
        let a = Affine::translate(t).after(&Affine::scale(s));
        for o in &mut out.objects {
            o.solid = o.solid.moved(&a);
        }
        out
    }

    /// What f32 arithmetic cannot render of this scene, one line each: objects (their boxes'
    /// farthest corner, a plane's nearest point) and lights farther than [`F32_REACH`] from the
    /// eye (a hit that far cannot have its distance to a light squared either). Empty for the scenes f32 renders as f64 does,
    /// within rounding; the renderer warns, and `--precision f64` renders them.
    pub fn beyond_f32(&self) -> Vec<String> {
        let eye = self.camera.eye;
        let mut out = Vec::new();
        for (i, o) in self.objects.iter().enumerate() {
            let reach = match (&o.solid, bounding_box(&o.solid)) {
                (_, Some((lo, hi))) => {
                    let far = |a: f64, b: f64, e: f64| (a - e).abs().max((b - e).abs());
                    V3::new(far(lo.x, hi.x, eye.x), far(lo.y, hi.y, eye.y), far(lo.z, hi.z, eye.z)).length()
                }
                (Csg::Prim(Prim::Plane { n, k }), None) => (*k - n.dot(eye)).abs() / n.length(),
                _ => 0.0,
            };
            if reach > F32_REACH {
                out.push(format!(
                    "object id {i} reaches {reach:.2e} from the eye, past what f32 can square \
                     ({F32_REACH:.2e}): it may vanish or go unlit in f32; --precision f64 renders it"
                ));
            }
        }
        for (i, l) in self.lights.iter().enumerate() {
            let reach = (l.pos - eye).length();
            if reach > F32_REACH {
                out.push(format!(
                    "light {i} (counting from 0) is {reach:.2e} from the eye, past what f32 can square ({F32_REACH:.2e}): \
                     it may light nothing in f32; --precision f64 uses it"
                ));
            }
        }
        out
    }

    /// Checks the values a renderer relies on; returns what is wrong, one line each.
    pub fn validate(&self) -> Vec<String> {
        let mut errs = Vec::new();
        let c = &self.camera;
        if c.width == 0 || c.height == 0 || c.width > 1 << 15 || c.height > 1 << 15 {
            errs.push(format!("image size {}x{} is outside 1..=32768 per side", c.width, c.height));
        } else if c.width * c.height > MAX_PIXELS {
            errs.push(format!(
                "image size {}x{} has more than {MAX_PIXELS} pixels (8192 x 8192); a render takes about 29 bytes a pixel",
                c.width, c.height
            ));
        }
        if !(c.fov_deg > 0.0 && c.fov_deg < 180.0) {
            errs.push(format!("field of view {} is outside (0, 180) degrees", c.fov_deg));
        }
        let view = c.look_at - c.eye;
        if view.length() == 0.0 || c.up.cross(view).length() == 0.0 {
            errs.push("the camera's view direction is zero or parallel to its up vector".into());
        }
        for (i, o) in self.objects.iter().enumerate() {
            if o.material >= self.materials.len() {
                errs.push(format!("object {i} names material {} of {}", o.material, self.materials.len()));
            }
            if !o.normals.is_empty() {
                let fits = matches!(&o.solid, Csg::Polygon { verts, .. } if verts.len() == o.normals.len());
                if !fits {
                    errs.push(format!(
                        "object {i} has vertex normals but is not a polygon with one per vertex"
                    ));
                } else if !o.normals.iter().all(|n| n.length() > 0.0 && n.length().is_finite()) {
                    errs.push(format!("object {i} has a vertex normal of zero or non-finite length"));
                }
            }
        }
        errs
    }
}
