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

/// The scene ready to trace in precision `R`.
#[derive(Clone, Debug)]
pub struct Tracer<R> {
    /// Geometry and camera.
    pub scene: Compiled<R>,
    mats: Vec<Mat<R>>,
    obj_mat: Vec<usize>,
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

    /// The colour of a hit (the shading the MIMD phase shares with every technique).
    pub fn shade(&self, ray: &Ray<R>, hit: &Hit<R>, depth: u32, weight: R, count: &mut RayCount) -> V3<R> {
        let m = self.mats[self.obj_mat[hit.object]];
        let p = ray.o + ray.d * hit.t;
        // The normal facing the incoming ray, and whether the ray is entering the solid.
        let entering = hit.normal.dot(ray.d) <= R::ZERO;
        let nf = if entering { hit.normal } else { -hit.normal };
        let err = surface_error(p, self.scene.objects.error_scale(hit.object));
        let above = offset_origin(p, nf, err);
        // Secondary rays also ignore hits closer than the offset: quadrics solved by the
        // quadratic formula (the cone) can report a root within rounding error of their own
        // surface for rays that leave it at a grazing angle.
        let tmin = err;
        let mut c = self.ambient.mul_elem(m.colour) * m.diffuse.max(R::of(0.2));
        for &(lp, lc) in &self.lights {
            let to_l = lp - above;
            let dist = to_l.length();
            let l = to_l * (R::ONE / dist);
            let ndl = nf.dot(l);
            if ndl <= R::ZERO {
                continue;
            }
            count.shadow += 1;
            if self.scene.objects.occluded(&Ray { o: above, d: l }, tmin, dist) {
                continue;
            }
            c += m.colour.mul_elem(lc) * (m.diffuse * ndl);
            if m.specular > R::ZERO {
                // Phong: the light's mirror direction against the view direction.
                let r = nf * (R::of(2.0) * ndl) - l;
                let rv = -r.dot(ray.d);
                if rv > R::ZERO {
                    c += lc * (m.specular * rv.powf(m.shininess));
                }
            }
        }
        if depth >= self.limits.max_depth {
            return c;
        }
        let threshold = R::of(self.limits.threshold);
        let cosi = -nf.dot(ray.d);
        let reflect_dir = ray.d + nf * (R::of(2.0) * cosi);
        let mut kr = m.reflection;
        if m.transmission > R::ZERO {
            let eta = if entering { R::ONE / m.ior } else { m.ior };
            let k = R::ONE - eta * eta * (R::ONE - cosi * cosi);
            if k < R::ZERO {
                // Total internal reflection: the transmitted part is reflected instead.
                kr += m.transmission;
            } else if weight * m.transmission >= threshold {
                let dir = (ray.d * eta + nf * (eta * cosi - k.sqrt())).normalize();
                let below = offset_origin(p, -nf, err);
                c += self.trace(&Ray { o: below, d: dir }, tmin, depth + 1, weight * m.transmission, count)
                    * m.transmission;
            }
        }
        if kr > R::ZERO && weight * kr >= threshold {
            c += self.trace(
                &Ray { o: above, d: reflect_dir.normalize() },
                tmin,
                depth + 1,
                weight * kr,
                count,
            ) * kr;
        }
        c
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
