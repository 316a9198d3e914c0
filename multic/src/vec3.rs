//! `Vec3v`: three f32 lane vectors (SoA), the multi counterpart of glam's `Vec3`.
//!
//! A `Multi<glam::Vec3>` stores, per chunk, the x lanes, then the y lanes, then the z lanes, so a
//! kernel loads a whole chunk of vectors with three aligned loads and computes on all lanes at
//! once.

use core::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

use crate::lanes::{LANES, Lane, Vf32, Vmask};

/// `LANES` three-component f32 vectors in SoA form.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct Vec3v {
    /// The x components.
    pub x: Vf32,
    /// The y components.
    pub y: Vf32,
    /// The z components.
    pub z: Vf32,
}

impl Vec3v {
    /// A vector from its component lanes.
    #[inline(always)]
    #[must_use]
    pub fn new(x: Vf32, y: Vf32, z: Vf32) -> Vec3v {
        Vec3v { x, y, z }
    }

    /// Every lane holds `v`.
    #[inline(always)]
    #[must_use]
    pub fn splat(v: glam::Vec3) -> Vec3v {
        Vec3v { x: Vf32::splat(v.x), y: Vf32::splat(v.y), z: Vf32::splat(v.z) }
    }

    /// Dot product per lane (two fused multiply-adds).
    #[inline(always)]
    #[must_use]
    pub fn dot(self, o: Vec3v) -> Vf32 {
        self.x.mul_add(o.x, self.y.mul_add(o.y, self.z * o.z))
    }

    /// Dot product with one uni vector.
    #[inline(always)]
    #[must_use]
    pub fn dot_uni(self, o: glam::Vec3) -> Vf32 {
        self.x.mul_add(Vf32::splat(o.x), self.y.mul_add(Vf32::splat(o.y), self.z * o.z))
    }

    /// Cross product per lane.
    #[inline(always)]
    #[must_use]
    pub fn cross(self, o: Vec3v) -> Vec3v {
        Vec3v {
            x: self.y * o.z - self.z * o.y,
            y: self.z * o.x - self.x * o.z,
            z: self.x * o.y - self.y * o.x,
        }
    }

    /// Squared length per lane.
    #[inline(always)]
    #[must_use]
    pub fn length_squared(self) -> Vf32 {
        self.dot(self)
    }

    /// Length per lane.
    #[inline(always)]
    #[must_use]
    pub fn length(self) -> Vf32 {
        self.length_squared().sqrt()
    }

    /// Unit vector per lane (NaN lanes for zero vectors, as glam's `normalize`).
    #[inline(always)]
    #[must_use]
    pub fn normalize(self) -> Vec3v {
        self * self.length().recip()
    }

    /// Component-wise multiply-add: `self * a + b` with `a` per lane.
    #[inline(always)]
    #[must_use]
    pub fn mul_add(self, a: Vf32, b: Vec3v) -> Vec3v {
        Vec3v { x: self.x.mul_add(a, b.x), y: self.y.mul_add(a, b.y), z: self.z.mul_add(a, b.z) }
    }

    /// Lane `i` as a glam vector.
    #[inline(always)]
    #[must_use]
    pub fn lane(self, i: usize) -> glam::Vec3 {
        glam::Vec3::new(self.x.to_array()[i], self.y.to_array()[i], self.z.to_array()[i])
    }
}

impl Lane for Vec3v {
    type Elem = glam::Vec3;
    #[inline(always)]
    fn splat(e: glam::Vec3) -> Self {
        Vec3v::splat(e)
    }
    #[inline(always)]
    fn from_array(a: [glam::Vec3; LANES]) -> Self {
        Vec3v { x: Vf32::from_fn(|i| a[i].x), y: Vf32::from_fn(|i| a[i].y), z: Vf32::from_fn(|i| a[i].z) }
    }
    #[inline(always)]
    fn to_array(self) -> [glam::Vec3; LANES] {
        let (x, y, z) = (self.x.to_array(), self.y.to_array(), self.z.to_array());
        core::array::from_fn(|i| glam::Vec3::new(x[i], y[i], z[i]))
    }
    #[inline(always)]
    fn select(m: Vmask, t: Self, f: Self) -> Self {
        Vec3v { x: Vf32::select(m, t.x, f.x), y: Vf32::select(m, t.y, f.y), z: Vf32::select(m, t.z, f.z) }
    }
}

impl Add for Vec3v {
    type Output = Vec3v;
    #[inline(always)]
    fn add(self, o: Vec3v) -> Vec3v {
        Vec3v { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }
}
impl Sub for Vec3v {
    type Output = Vec3v;
    #[inline(always)]
    fn sub(self, o: Vec3v) -> Vec3v {
        Vec3v { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }
}
impl AddAssign for Vec3v {
    #[inline(always)]
    fn add_assign(&mut self, o: Vec3v) {
        *self = *self + o;
    }
}
impl SubAssign for Vec3v {
    #[inline(always)]
    fn sub_assign(&mut self, o: Vec3v) {
        *self = *self - o;
    }
}
impl Mul<Vf32> for Vec3v {
    type Output = Vec3v;
    #[inline(always)]
    fn mul(self, s: Vf32) -> Vec3v {
        Vec3v { x: self.x * s, y: self.y * s, z: self.z * s }
    }
}
impl Mul<f32> for Vec3v {
    type Output = Vec3v;
    #[inline(always)]
    fn mul(self, s: f32) -> Vec3v {
        self * Vf32::splat(s)
    }
}
impl Mul<Vec3v> for Vf32 {
    type Output = Vec3v;
    #[inline(always)]
    fn mul(self, v: Vec3v) -> Vec3v {
        v * self
    }
}
impl Div<Vf32> for Vec3v {
    type Output = Vec3v;
    #[inline(always)]
    fn div(self, s: Vf32) -> Vec3v {
        Vec3v { x: self.x / s, y: self.y / s, z: self.z / s }
    }
}
impl Add<glam::Vec3> for Vec3v {
    type Output = Vec3v;
    #[inline(always)]
    fn add(self, o: glam::Vec3) -> Vec3v {
        self + Vec3v::splat(o)
    }
}
impl Sub<glam::Vec3> for Vec3v {
    type Output = Vec3v;
    #[inline(always)]
    fn sub(self, o: glam::Vec3) -> Vec3v {
        self - Vec3v::splat(o)
    }
}
impl Neg for Vec3v {
    type Output = Vec3v;
    #[inline(always)]
    fn neg(self) -> Vec3v {
        Vec3v { x: -self.x, y: -self.y, z: -self.z }
    }
}
