//! A scene's geometry and camera in the precision a technique runs in, rounded once from f64.

use crate::aggregate::{Accel, Aggregate};
use crate::math::{Real, V3};
use crate::scene::Scene;

/// A scene's geometry and camera in the precision `R`.
#[derive(Clone, Debug)]
pub struct Compiled<R> {
    /// The objects, as every ray reaches them.
    pub objects: Aggregate<R>,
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

impl<R: Real> Compiled<R> {
    /// Converts the scene's geometry and camera (computed in f64, then rounded once).
    pub fn new(scene: &Scene) -> Compiled<R> {
        Compiled::with_accel(scene, Accel::Auto)
    }

    /// [`Compiled::new`], with the objects reached as `accel` says.
    pub fn with_accel(scene: &Scene, accel: Accel) -> Compiled<R> {
        let c = &scene.camera;
        let eye = c.eye;
        let forward = (c.look_at - eye).normalize();
        let right = forward.cross(c.up).normalize();
        let up = right.cross(forward);
        let half_h = (c.fov_deg.to_radians() * 0.5).tan();
        let half_w = half_h * c.width as f64 / c.height as f64;
        Compiled {
            objects: Aggregate::new(scene.objects.iter().map(|o| &o.solid), accel),
            eye: eye.cast(),
            right: V3::of((right * half_w).to_f64()),
            up: V3::of((up * half_h).to_f64()),
            forward: forward.cast(),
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
