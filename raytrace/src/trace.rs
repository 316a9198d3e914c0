//! Whitted shading: ambient, diffuse and specular light from each visible point light, mirror
//! reflection and refraction (Snell's law, total internal reflection), stopped at a maximum
//! depth and by Hall & Greenberg's adaptive test (a ray whose contribution to the pixel falls
//! below a threshold is not traced).

use crate::aggregate::Accel;
pub use crate::aggregate::Hit;
use crate::geom::{Ray, offset_origin, surface_error};
use crate::math::{Real, V3};
use crate::scene::{Compiled, Scene};

/// Ray-tree limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Deepest recursion: 0 traces primary rays and their shadow rays only.
    pub max_depth: u32,
    /// Hall & Greenberg's threshold: a secondary ray whose weight (the product of the
    /// coefficients on its path) is below this is not traced. 0 disables the test.
    pub threshold: f64,
}

impl Limits {
    /// The deepest ray tree a render accepts (POV-Ray's `max_trace_level` stops at 256 too):
    /// the recursion must fit a worker's stack.
    pub const MAX_DEPTH: u32 = 256;
}

impl Default for Limits {
    fn default() -> Limits {
        Limits { max_depth: 5, threshold: 1e-3 }
    }
}

/// Rays traced, by kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RayCount {
    /// Primary rays.
    pub primary: u64,
    /// Reflection and refraction rays.
    pub secondary: u64,
    /// Shadow rays.
    pub shadow: u64,
    /// Refraction rays (counted in `secondary` too).
    pub refraction: u64,
    /// Primary rays a SIMD phase deferred to the MIMD phase (traced there in full; counted in
    /// `primary` too).
    pub deferred: u64,
}

impl core::ops::AddAssign for RayCount {
    fn add_assign(&mut self, o: RayCount) {
        self.primary += o.primary;
        self.secondary += o.secondary;
        self.shadow += o.shadow;
        self.deferred += o.deferred;
        self.refraction += o.refraction;
    }
}

#[derive(Clone, Copy, Debug)]
struct Mat<R> {
    colour: V3<R>,
    diffuse: R,
    specular: R,
    shininess: R,
    reflection: R,
    transmission: R,
    ior: R,
}

/// A polygon's vertex normals, for shading: its vertices and normals in `R`, and the two axes
/// its plane is projected on.
#[derive(Clone, Debug)]
struct Smooth<R> {
    verts: Vec<V3<R>>,
    normals: Vec<V3<R>>,
    axes: (usize, usize),
}

impl<R: Real> Smooth<R> {
    /// The normal at `p` on the polygon: barycentric interpolation in the fan triangle
    /// `(v0, vi, vi+1)` that holds `p` (the last one when rounding puts `p` just outside all).
    fn at(&self, p: V3<R>) -> V3<R> {
        let (a, b) = self.axes;
        let q = |v: V3<R>| (v.get(a), v.get(b));
        let (px, py) = q(p);
        let (x0, y0) = q(self.verts[0]);
        let mut out = self.normals[0];
        for i in 1..self.verts.len() - 1 {
            let ((x1, y1), (x2, y2)) = (q(self.verts[i]), q(self.verts[i + 1]));
            let det = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
            if det == R::ZERO {
                continue;
            }
            let u = ((px - x0) * (y2 - y0) - (x2 - x0) * (py - y0)) / det;
            let v = ((x1 - x0) * (py - y0) - (px - x0) * (y1 - y0)) / det;
            out = self.normals[0] * (R::ONE - u - v) + self.normals[i] * u + self.normals[i + 1] * v;
            if u >= R::ZERO && v >= R::ZERO && u + v <= R::ONE {
                break;
            }
        }
        let len = out.length();
        if len > R::ZERO && len.is_finite() { out * (R::ONE / len) } else { self.normals[0] }
    }
}

/// A hit's shading frame: what its local shading, shadow rays and secondary rays read.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Surface<R> {
    m: Mat<R>,
    /// The hit point.
    p: V3<R>,
    /// Whether the ray enters the solid there.
    entering: bool,
    /// The shading normal, facing the ray.
    nf: V3<R>,
    /// The flat normal, facing the ray.
    ng: V3<R>,
    /// The hit point moved off the surface to the ray's side: where shadow rays and
    /// reflections start.
    pub above: V3<R>,
    /// The hit's rounding error bound.
    err: R,
    /// The distance below which a ray leaving the surface ignores hits.
    pub tmin: R,
}

/// A secondary ray a surface spawns, its weight on the pixel, and the coefficient its colour is
/// added with.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Branch<R> {
    pub ray: Ray<R>,
    pub weight: R,
    pub k: R,
    /// Refraction (else reflection).
    pub refraction: bool,
}

/// The scene ready to trace in precision `R`.
#[derive(Clone, Debug)]
pub struct Tracer<R> {
    /// Geometry and camera.
    pub scene: Compiled<R>,
    mats: Vec<Mat<R>>,
    obj_mat: Vec<usize>,
    /// Per object, its vertex normals when it has them.
    smooth: Vec<Option<Smooth<R>>>,
    lights: Vec<(V3<R>, V3<R>)>,
    ambient: V3<R>,
    background: V3<R>,
    limits: Limits,
}

impl<R: Real> Tracer<R> {
    /// Prepares a scene.
    pub fn new(scene: &Scene, limits: Limits) -> Tracer<R> {
        Tracer::with_accel(scene, limits, Accel::Auto)
    }

    /// [`Tracer::new`], with the objects reached as `accel` says.
    pub fn with_accel(scene: &Scene, limits: Limits, accel: Accel) -> Tracer<R> {
        let v = |c: V3<f64>| c.cast::<R>();
        Tracer {
            scene: Compiled::with_accel(scene, accel),
            mats: scene
                .materials
                .iter()
                .map(|m| Mat {
                    colour: v(m.colour),
                    diffuse: R::of(m.diffuse),
                    specular: R::of(m.specular),
                    shininess: R::of(m.shininess),
                    reflection: R::of(m.reflection),
                    transmission: R::of(m.transmission),
                    ior: R::of(m.ior),
                })
                .collect(),
            obj_mat: scene.objects.iter().map(|o| o.material).collect(),
            smooth: scene
                .objects
                .iter()
                .map(|o| match &o.solid {
                    crate::geom::csg::Csg::Polygon { verts, n } if !o.normals.is_empty() => Some(Smooth {
                        verts: verts.iter().map(|v| v.cast()).collect(),
                        normals: o.normals.iter().map(|v| v.cast()).collect(),
                        axes: crate::geom::polygon::projection_axes(*n),
                    }),
                    _ => None,
                })
                .collect(),
            lights: scene.lights.iter().map(|l| (v(l.pos), v(l.colour))).collect(),
            ambient: v(scene.ambient),
            background: v(scene.background),
            limits,
        }
    }

    /// The colour seen along a primary ray through pixel `(px, py)`, and its first hit.
    pub fn pixel(&self, px: usize, py: usize, count: &mut RayCount) -> (V3<R>, Option<Hit<R>>) {
        let (ray, hit) = self.primary(px, py, count);
        (self.shade_primary(&ray, hit.as_ref(), count), hit)
    }

    /// The primary ray through pixel `(px, py)` and its first hit: the primary phase.
    pub fn primary(&self, px: usize, py: usize, count: &mut RayCount) -> (Ray<R>, Option<Hit<R>>) {
        let ray = Ray { o: self.scene.eye, d: self.scene.primary_dir(px, py) };
        count.primary += 1;
        let hit = self.scene.objects.nearest(&ray, R::ZERO);
        (ray, hit)
    }

    /// The colour of a primary ray given its first hit: the secondary phase (local shading,
    /// shadow rays and the ray tree), or the background.
    pub fn shade_primary(&self, ray: &Ray<R>, hit: Option<&Hit<R>>, count: &mut RayCount) -> V3<R> {
        match hit {
            Some(h) => self.shade(ray, h, 0, R::ONE, count),
            None => self.background,
        }
    }

    /// The colour of a hit (the shading the MIMD phase shares with every technique), depth
    /// first: each shadow ray, reflection and refraction traced as it arises.
    /// [`crate::waves`] computes the same colour breadth first, from the same parts.
    pub fn shade(&self, ray: &Ray<R>, hit: &Hit<R>, depth: u32, weight: R, count: &mut RayCount) -> V3<R> {
        let s = self.surface(ray, hit);
        let mut c = self.local(&s, ray.d, count);
        if depth >= self.limits.max_depth {
            return c;
        }
        for b in self.branches(&s, ray, weight).into_iter().flatten() {
            count.refraction += u64::from(b.refraction);
            c += self.trace(&b.ray, s.tmin, depth + 1, b.weight, count) * b.k;
        }
        c
    }

    /// The local colour of a surface seen along direction `d`: its ambient term and each light's
    /// that a shadow ray finds unblocked, in light order.
    pub(crate) fn local(&self, s: &Surface<R>, d: V3<R>, count: &mut RayCount) -> V3<R> {
        let mut c = self.ambient_of(s);
        for light in 0..self.lights.len() {
            let Some((l, dist, ndl)) = self.towards(s, light) else { continue };
            count.shadow += 1;
            if self.scene.objects.occluded(&Ray { o: s.above, d: l }, s.tmin, dist) {
                continue;
            }
            self.lit(s, &mut c, d, light, l, ndl);
        }
        c
    }

    /// How many lights there are.
    pub(crate) fn light_count(&self) -> usize {
        self.lights.len()
    }

    /// The lights: position and colour.
    pub(crate) fn lights(&self) -> &[(V3<R>, V3<R>)] {
        &self.lights
    }

    /// The ambient light.
    pub(crate) fn ambient(&self) -> V3<R> {
        self.ambient
    }

    /// Object `object`'s material: colour, then the diffuse, specular, shininess, reflection,
    /// transmission and index of refraction.
    pub(crate) fn material_of(&self, object: usize) -> (V3<R>, [R; 6]) {
        let m = &self.mats[self.obj_mat[object]];
        (m.colour, [m.diffuse, m.specular, m.shininess, m.reflection, m.transmission, m.ior])
    }

    /// The interpolated vertex normal at `p` on object `object`, if it has vertex normals (not
    /// yet turned to the ray's side).
    pub(crate) fn smooth_normal(&self, object: usize, p: V3<R>) -> Option<V3<R>> {
        self.smooth[object].as_ref().map(|s| s.at(p))
    }

    /// Whether any object has vertex normals.
    pub(crate) fn any_smooth(&self) -> bool {
        self.smooth.iter().any(Option::is_some)
    }

    /// The background colour (what a ray that hits nothing sees).
    pub fn background(&self) -> V3<R> {
        self.background
    }

    /// The ray-tree limits.
    pub fn limits(&self) -> Limits {
        self.limits
    }

    /// A hit's shading frame.
    pub(crate) fn surface(&self, ray: &Ray<R>, hit: &Hit<R>) -> Surface<R> {
        let m = self.mats[self.obj_mat[hit.object]];
        let p = ray.o + ray.d * hit.t;
        // The normal facing the incoming ray, and whether the ray is entering the solid.
        let entering = hit.normal.dot(ray.d) <= R::ZERO;
        let nf = if entering { hit.normal } else { -hit.normal };
        let err = surface_error(p, self.scene.objects.error_scale(hit.object));
        let above = offset_origin(p, nf, err);
        // The shading normal: the flat one, or a patch's interpolated vertex normals turned to
        // the side the ray comes from (offsets keep the flat one, `ng`).
        let ng = nf;
        let nf = match &self.smooth[hit.object] {
            Some(s) => {
                let ns = s.at(p);
                if ns.dot(nf) < R::ZERO { -ns } else { ns }
            }
            None => nf,
        };
        // Secondary rays also ignore hits closer than the offset: quadrics solved by the
        // quadratic formula (the cone) can report a root within rounding error of their own
        // surface for rays that leave it at a grazing angle.
        Surface { m, p, entering, nf, ng, above, err, tmin: err }
    }

    /// The ambient term of a surface's colour.
    pub(crate) fn ambient_of(&self, s: &Surface<R>) -> V3<R> {
        self.ambient.mul_elem(s.m.colour) * s.m.diffuse.max(R::of(0.2))
    }

    /// The unit direction to light `light` from the surface, its distance, and the cosine at
    /// the surface, when the surface faces it: then a shadow ray `above + l t`, `tmin < t < dist`,
    /// decides whether it is lit.
    pub(crate) fn towards(&self, s: &Surface<R>, light: usize) -> Option<(V3<R>, R, R)> {
        let to_l = self.lights[light].0 - s.above;
        let dist = to_l.length();
        let l = to_l * (R::ONE / dist);
        let ndl = s.nf.dot(l);
        // Not `ndl > 0`: a NaN cosine traces its shadow ray, as it always has.
        match ndl.partial_cmp(&R::ZERO) {
            Some(core::cmp::Ordering::Less | core::cmp::Ordering::Equal) => None,
            _ => Some((l, dist, ndl)),
        }
    }

    /// Adds light `light`'s diffuse and specular (Phong) terms to `c`, for a ray of direction `d`
    /// that sees the surface lit along `l` with cosine `ndl`.
    pub(crate) fn lit(&self, s: &Surface<R>, c: &mut V3<R>, d: V3<R>, light: usize, l: V3<R>, ndl: R) {
        let (m, lc) = (&s.m, self.lights[light].1);
        *c += m.colour.mul_elem(lc) * (m.diffuse * ndl);
        if m.specular > R::ZERO {
            // Phong: the light's mirror direction against the view direction.
            let r = s.nf * (R::of(2.0) * ndl) - l;
            let rv = -r.dot(d);
            if rv > R::ZERO {
                *c += lc * (m.specular * rv.powf(m.shininess));
            }
        }
    }

    /// The refraction and the reflection a surface spawns (in the order their colours are
    /// added), each when its weight on the pixel reaches the threshold; for a ray of weight
    /// `weight` below the maximum depth.
    pub(crate) fn branches(&self, s: &Surface<R>, ray: &Ray<R>, weight: R) -> [Option<Branch<R>>; 2] {
        let (m, nf) = (&s.m, s.nf);
        let threshold = R::of(self.limits.threshold);
        let cosi = -nf.dot(ray.d);
        let reflect_dir = ray.d + nf * (R::of(2.0) * cosi);
        let mut kr = m.reflection;
        let mut refraction = None;
        if m.transmission > R::ZERO {
            let eta = if s.entering { R::ONE / m.ior } else { m.ior };
            let k = R::ONE - eta * eta * (R::ONE - cosi * cosi);
            if k < R::ZERO {
                // Total internal reflection: the transmitted part is reflected instead.
                kr += m.transmission;
            } else if weight * m.transmission >= threshold {
                let dir = (ray.d * eta + nf * (eta * cosi - k.sqrt())).normalize();
                let below = offset_origin(s.p, -s.ng, s.err);
                refraction = Some(Branch {
                    ray: Ray { o: below, d: dir },
                    weight: weight * m.transmission,
                    k: m.transmission,
                    refraction: true,
                });
            }
        }
        let reflection = (kr > R::ZERO && weight * kr >= threshold).then(|| Branch {
            ray: Ray { o: s.above, d: reflect_dir.normalize() },
            weight: weight * kr,
            k: kr,
            refraction: false,
        });
        [refraction, reflection]
    }

    /// The colour seen along a secondary ray.
    fn trace(&self, ray: &Ray<R>, tmin: R, depth: u32, weight: R, count: &mut RayCount) -> V3<R> {
        count.secondary += 1;
        match self.scene.objects.nearest(ray, tmin) {
            Some(h) => self.shade(ray, &h, depth, weight, count),
            None => self.background,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Interpolated normals: each vertex's own at the vertex, the barycentric mix (renormalised)
    /// inside, and in a quad the fan triangle that holds the point.
    #[test]
    fn vertex_normals_interpolate_over_the_fan() {
        let n = |x: f64, y: f64, z: f64| V3::<f64>::new(x, y, z).normalize();
        let quad = Smooth {
            verts: vec![
                V3::new(0.0, 0.0, 0.0),
                V3::new(2.0, 0.0, 0.0),
                V3::new(2.0, 2.0, 0.0),
                V3::new(0.0, 2.0, 0.0),
            ],
            normals: vec![n(0.0, 0.0, 1.0), n(1.0, 0.0, 1.0), n(1.0, 1.0, 1.0), n(0.0, 1.0, 1.0)],
            axes: (0, 1),
        };
        for (i, v) in quad.verts.iter().enumerate() {
            let got = quad.at(*v);
            assert!((got - quad.normals[i]).length() < 1e-15, "vertex {i}: {got:?}");
        }
        // (1, 0.5) is in the first fan triangle (v0, v1, v2), weights (0.5, 0.25, 0.25).
        let want = (quad.normals[0] * 0.5 + quad.normals[1] * 0.25 + quad.normals[2] * 0.25).normalize();
        assert!((quad.at(V3::new(1.0, 0.5, 0.0)) - want).length() < 1e-15);
        // (0.5, 1.5) is in the second one (v0, v2, v3): weights (0.25, 0.25, 0.5).
        let want = (quad.normals[0] * 0.25 + quad.normals[2] * 0.25 + quad.normals[3] * 0.5).normalize();
        assert!((quad.at(V3::new(0.5, 1.5, 0.0)) - want).length() < 1e-15);
    }
}
