//! Scenes: camera, lights, materials and CSG objects, held in f64 and converted once to the
//! precision a technique runs in.

use crate::csg::Csg;
use crate::geom::Prim;
use crate::math::{Affine, Real, V3};

/// Most pixels an image may have (8192 x 8192): a frame costs about 20 bytes a pixel.
pub const MAX_PIXELS: usize = 1 << 26;

/// The built-in scene's source.
pub const DEFAULT_SCENE: &str = include_str!("../scenes/default.csg");

/// A pinhole camera.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    /// Eye position.
    pub eye: [f64; 3],
    /// Point looked at.
    pub look_at: [f64; 3],
    /// Up direction (need not be orthogonal to the view).
    pub up: [f64; 3],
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
    pub pos: [f64; 3],
    /// Colour (linear RGB).
    pub colour: [f64; 3],
}

/// A surface material (Whitted's model).
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Name, as the scene file gives it.
    pub name: String,
    /// Surface colour (linear RGB).
    pub colour: [f64; 3],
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
}

/// A whole scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The camera.
    pub camera: Camera,
    /// Point lights.
    pub lights: Vec<Light>,
    /// Ambient light colour.
    pub ambient: [f64; 3],
    /// Colour of rays that hit nothing.
    pub background: [f64; 3],
    /// Materials, referenced by index.
    pub materials: Vec<Material>,
    /// Objects, in scene-file order (their index is the object id).
    pub objects: Vec<Object>,
}

impl Scene {
    /// The built-in scene, `raytrace/scenes/default.csg`: a floor, a mirror sphere, a glass
    /// sphere, a CSG piece (a box with a spherical bite, rounded by a sphere), a pair of united
    /// spheres, a tilted cylinder and a cone, under two lights that cast shadows. It shows every
    /// feature the tracer has.
    pub fn default_scene() -> Scene {
        // The file is part of the crate and parsed by a test, so this cannot fail at run time.
        crate::lang::parse(DEFAULT_SCENE).expect("the built-in scene parses")
    }

    /// The same scene scaled by `s` about the origin, then moved by `t`: camera, lights and
    /// every solid. A robust tracer renders the same picture for any `s > 0` and `t`.
    pub fn transformed(&self, s: f64, t: [f64; 3]) -> Scene {
        let p = |v: [f64; 3]| [v[0] * s + t[0], v[1] * s + t[1], v[2] * s + t[2]];
        let mut out = self.clone();
        out.camera.eye = p(self.camera.eye);
        out.camera.look_at = p(self.camera.look_at);
        for l in &mut out.lights {
            l.pos = p(l.pos);
        }
        let a = Affine::translate(V3::of(t)).after(&Affine::scale(s));
        for o in &mut out.objects {
            o.solid = o.solid.moved(&a);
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
                "image size {}x{} has more than {MAX_PIXELS} pixels (8192 x 8192); the frame would not fit in memory comfortably",
                c.width, c.height
            ));
        }
        if !(c.fov_deg > 0.0 && c.fov_deg < 180.0) {
            errs.push(format!("field of view {} is outside (0, 180) degrees", c.fov_deg));
        }
        let view = V3::<f64>::of(c.look_at) - V3::of(c.eye);
        if view.length() == 0.0 || V3::<f64>::of(c.up).cross(view).length() == 0.0 {
            errs.push("the camera's view direction is zero or parallel to its up vector".into());
        }
        for (i, o) in self.objects.iter().enumerate() {
            if o.material >= self.materials.len() {
                errs.push(format!("object {i} names material {} of {}", o.material, self.materials.len()));
            }
        }
        errs
    }
}

/// A scene's geometry and camera in the precision `R`.
#[derive(Clone, Debug)]
pub struct Compiled<R> {
    /// Objects' solids, in object order.
    pub solids: Vec<Csg<R>>,
    /// Camera basis: eye, and the vectors from the image centre to its right and top edges
    /// (scaled by the field of view), and the forward direction.
    pub eye: V3<R>,
    /// Right half-extent of the image plane at distance 1.
    pub right: V3<R>,
    /// Up half-extent of the image plane at distance 1.
    pub up: V3<R>,
    /// Unit forward direction.
    pub forward: V3<R>,
    /// Image width.
    pub width: usize,
    /// Image height.
    pub height: usize,
}

fn convert<R: Real>(c: &Csg<f64>) -> Csg<R> {
    let p = |p: &Prim<f64>| match *p {
        Prim::Sphere { c, r } => Prim::Sphere { c: V3::of(c.to_f64()), r: R::of(r) },
        Prim::Plane { n, k } => Prim::Plane { n: V3::of(n.to_f64()), k: R::of(k) },
        Prim::Cuboid { lo, hi } => Prim::Cuboid { lo: V3::of(lo.to_f64()), hi: V3::of(hi.to_f64()) },
        Prim::Cylinder => Prim::Cylinder,
        Prim::Cone => Prim::Cone,
    };
    match c {
        Csg::Prim(x) => Csg::Prim(p(x)),
        Csg::Union(a, b) => Csg::Union(Box::new(convert(a)), Box::new(convert(b))),
        Csg::Intersection(a, b) => Csg::Intersection(Box::new(convert(a)), Box::new(convert(b))),
        Csg::Difference(a, b) => Csg::Difference(Box::new(convert(a)), Box::new(convert(b))),
        Csg::Polygon { verts, n } => {
            Csg::Polygon { verts: verts.iter().map(|v| V3::of(v.to_f64())).collect(), n: V3::of(n.to_f64()) }
        }
        Csg::Transform { solid, to_local, to_world } => Csg::Transform {
            solid: Box::new(convert(solid)),
            to_local: to_local.convert(),
            to_world: to_world.convert(),
        },
    }
}

impl<R: Real> Compiled<R> {
    /// Converts the scene's geometry and camera (computed in f64, then rounded once).
    pub fn new(scene: &Scene) -> Compiled<R> {
        let c = &scene.camera;
        let eye = V3::<f64>::of(c.eye);
        let forward = (V3::<f64>::of(c.look_at) - eye).normalize();
        let right = forward.cross(V3::of(c.up)).normalize();
        let up = right.cross(forward);
        let half_h = (c.fov_deg.to_radians() * 0.5).tan();
        let half_w = half_h * c.width as f64 / c.height as f64;
        Compiled {
            solids: scene.objects.iter().map(|o| convert(&o.solid)).collect(),
            eye: V3::of(eye.to_f64()),
            right: V3::of((right * half_w).to_f64()),
            up: V3::of((up * half_h).to_f64()),
            forward: V3::of(forward.to_f64()),
            width: c.width,
            height: c.height,
        }
    }

    /// The unit direction of the primary ray through the centre of pixel `(px, py)` (row 0 at
    /// the top).
    #[inline]
    pub fn primary_dir(&self, px: usize, py: usize) -> V3<R> {
        // Multiplications by the reciprocal extents (not divisions), which the SIMD phase's
        // lanes repeat exactly and cheaply.
        let u = R::of((2.0 * (px as f64 + 0.5)) * (1.0 / self.width as f64) - 1.0);
        let v = R::of(1.0 - (2.0 * (py as f64 + 0.5)) * (1.0 / self.height as f64));
        (self.forward + self.right * u + self.up * v).normalize()
    }
}
