//! Scenes: camera, lights, materials and CSG objects, held in f64 and converted once to the
//! precision a technique runs in.

use crate::csg::Csg;
use crate::geom::Prim;
use crate::math::{Real, V3};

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

#[allow(clippy::too_many_arguments)]
fn mat(
    name: &str,
    colour: [f64; 3],
    diffuse: f64,
    specular: f64,
    shininess: f64,
    reflection: f64,
    transmission: f64,
    ior: f64,
) -> Material {
    Material { name: name.into(), colour, diffuse, specular, shininess, reflection, transmission, ior }
}

fn sphere(c: [f64; 3], r: f64) -> Box<Csg<f64>> {
    Box::new(Csg::Prim(Prim::Sphere { c: V3::of(c), r }))
}

fn cuboid(lo: [f64; 3], hi: [f64; 3]) -> Box<Csg<f64>> {
    Box::new(Csg::Prim(Prim::Cuboid { lo: V3::of(lo), hi: V3::of(hi) }))
}

impl Scene {
    /// The built-in scene: a chequer-free floor, a mirror sphere, a glass sphere, a CSG piece
    /// (a box with a sphere cut out of it, intersected with a larger sphere), under two lights
    /// that cast shadows. It shows every feature the tracer has.
    pub fn default_scene() -> Scene {
        let materials = vec![
            mat("floor", [0.8, 0.8, 0.75], 0.8, 0.1, 10.0, 0.1, 0.0, 1.0),
            mat("mirror", [0.9, 0.9, 0.95], 0.1, 0.8, 200.0, 0.8, 0.0, 1.0),
            mat("glass", [1.0, 1.0, 1.0], 0.05, 0.9, 300.0, 0.1, 0.85, 1.5),
            mat("red", [0.85, 0.15, 0.1], 0.85, 0.4, 40.0, 0.0, 0.0, 1.0),
            mat("blue", [0.15, 0.3, 0.85], 0.8, 0.5, 60.0, 0.15, 0.0, 1.0),
        ];
        let objects = vec![
            Object { solid: Csg::Prim(Prim::Plane { n: V3::of([0.0, 1.0, 0.0]), k: 0.0 }), material: 0 },
            Object { solid: *sphere([-1.6, 1.0, -0.5], 1.0), material: 1 },
            Object { solid: *sphere([0.9, 0.8, 1.4], 0.8), material: 2 },
            Object {
                // A cube with a spherical bite out of its top corner, rounded by a sphere.
                solid: Csg::Intersection(
                    Box::new(Csg::Difference(
                        cuboid([1.0, 0.0, -2.2], [2.6, 1.6, -0.6]),
                        sphere([2.6, 1.6, -0.6], 0.9),
                    )),
                    sphere([1.8, 0.8, -1.4], 1.05),
                ),
                material: 3,
            },
            Object {
                // Two overlapping spheres, united.
                solid: Csg::Union(sphere([-0.3, 0.45, 2.2], 0.45), sphere([0.2, 0.35, 2.6], 0.35)),
                material: 4,
            },
        ];
        Scene {
            camera: Camera {
                eye: [0.0, 2.2, 7.0],
                look_at: [0.0, 0.7, 0.0],
                up: [0.0, 1.0, 0.0],
                fov_deg: 45.0,
                width: 640,
                height: 480,
            },
            lights: vec![
                Light { pos: [-4.0, 7.0, 5.0], colour: [0.75, 0.75, 0.7] },
                Light { pos: [5.0, 5.0, 3.0], colour: [0.35, 0.35, 0.45] },
            ],
            ambient: [0.12, 0.12, 0.14],
            background: [0.35, 0.5, 0.75],
            materials,
            objects,
        }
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
        fn map(c: &Csg<f64>, s: f64, t: V3<f64>) -> Csg<f64> {
            let f = |x: &Csg<f64>| Box::new(map(x, s, t));
            match c {
                Csg::Prim(Prim::Sphere { c, r }) => Csg::Prim(Prim::Sphere { c: *c * s + t, r: r * s }),
                // n.p <= k  becomes  n.(p' - t)/s <= k, i.e. n.p' <= k s + n.t.
                Csg::Prim(Prim::Plane { n, k }) => Csg::Prim(Prim::Plane { n: *n, k: k * s + n.dot(t) }),
                Csg::Prim(Prim::Cuboid { lo, hi }) => {
                    Csg::Prim(Prim::Cuboid { lo: *lo * s + t, hi: *hi * s + t })
                }
                Csg::Union(a, b) => Csg::Union(f(a), f(b)),
                Csg::Intersection(a, b) => Csg::Intersection(f(a), f(b)),
                Csg::Difference(a, b) => Csg::Difference(f(a), f(b)),
            }
        }
        for o in &mut out.objects {
            o.solid = map(&o.solid, s, V3::of(t));
        }
        out
    }

    /// Checks the values a renderer relies on; returns what is wrong, one line each.
    pub fn validate(&self) -> Vec<String> {
        let mut errs = Vec::new();
        let c = &self.camera;
        if c.width == 0 || c.height == 0 || c.width > 1 << 15 || c.height > 1 << 15 {
            errs.push(format!("image size {}x{} is outside 1..=32768 per side", c.width, c.height));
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
    };
    match c {
        Csg::Prim(x) => Csg::Prim(p(x)),
        Csg::Union(a, b) => Csg::Union(Box::new(convert(a)), Box::new(convert(b))),
        Csg::Intersection(a, b) => Csg::Intersection(Box::new(convert(a)), Box::new(convert(b))),
        Csg::Difference(a, b) => Csg::Difference(Box::new(convert(a)), Box::new(convert(b))),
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
        let u = R::of((2.0 * (px as f64 + 0.5) / self.width as f64) - 1.0);
        let v = R::of(1.0 - (2.0 * (py as f64 + 0.5) / self.height as f64));
        (self.forward + self.right * u + self.up * v).normalize()
    }
}
