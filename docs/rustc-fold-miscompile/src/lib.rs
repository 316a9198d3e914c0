//! A fold of `f32::min` / `f32::max` over the eight transformed corners of a box, as raytrace's
//! bounding boxes once computed it, beside the same hull by plain comparisons.
use core::ops::{Add, Mul};

#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct V3<R> { pub x: R, pub y: R, pub z: R }
pub trait Real: Copy + Add<Output = Self> + Mul<Output = Self> + PartialOrd + core::fmt::Debug {}
impl Real for f32 {}
impl<R: Real> V3<R> { pub fn new(x: R, y: R, z: R) -> V3<R> { V3 { x, y, z } } }
impl<R: Real> Add for V3<R> { type Output = V3<R>; fn add(self, o: V3<R>) -> V3<R> { V3::new(self.x + o.x, self.y + o.y, self.z + o.z) } }

#[derive(Clone, Copy, Debug)]
pub struct Affine<R> { pub m: [[R; 3]; 3], pub t: V3<R> }
impl<R: Real> Affine<R> {
    pub fn vector(&self, v: V3<R>) -> V3<R> {
        let r = |i: usize| self.m[i][0] * v.x + self.m[i][1] * v.y + self.m[i][2] * v.z;
        V3::new(r(0), r(1), r(2))
    }
    pub fn point(&self, p: V3<R>) -> V3<R> { self.vector(p) + self.t }
}

pub enum Solid { Cylinder, Transform(Box<Solid>, Affine<f32>) }

/// The box by a fold of `f32::min` / `f32::max` (the code rustc 1.95 got wrong at opt-level 2).
pub fn folded(c: &Solid) -> Option<(V3<f32>, V3<f32>)> {
    let hull = |a: (V3<f32>, V3<f32>), b: (V3<f32>, V3<f32>)| {
        (
            V3::new(a.0.x.min(b.0.x), a.0.y.min(b.0.y), a.0.z.min(b.0.z)),
            V3::new(a.1.x.max(b.1.x), a.1.y.max(b.1.y), a.1.z.max(b.1.z)),
        )
    };
    match c {
        Solid::Cylinder => Some((V3::new(-1.0, 0.0, -1.0), V3::new(1.0, 1.0, 1.0))),
        Solid::Transform(solid, to_world) => {
            let (lo, hi) = folded(solid)?;
            let corner = |i: usize| {
                V3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                )
            };
            let p0 = to_world.point(corner(0));
            Some((1..8).fold((p0, p0), |b, i| {
                let p = to_world.point(corner(i));
                hull(b, (p, p))
            }))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fold_holds_every_corner() {
        let to_world = Affine {
            m: [[0.12341625, 0.34907386, 0.10340075], [-0.14344835, 0.4057332, 0.0], [-0.07311537, -0.2068015, 0.17453693]],
            t: V3::new(0.634889, 0.55059546, 0.19949648),
        };
        let (lo, hi) = folded(&Solid::Transform(Box::new(Solid::Cylinder), to_world)).unwrap();
        let mut missed = Vec::new();
        for i in 0..8 {
            let p = to_world.point(V3::new(
                if i & 1 == 0 { -1.0 } else { 1.0 },
                if i & 2 == 0 { 0.0 } else { 1.0 },
                if i & 4 == 0 { -1.0 } else { 1.0 },
            ));
            if !(lo.x <= p.x && p.x <= hi.x && lo.y <= p.y && p.y <= hi.y && lo.z <= p.z && p.z <= hi.z) {
                missed.push((i, p));
            }
        }
        assert!(missed.is_empty(), "corners outside {lo:?}..{hi:?}: {missed:?}");
    }
}
