//! `Vec3v` and `DVec3v`: three f32 (f64) lane vectors (SoA), the multi counterparts of glam's
//! `Vec3` and `DVec3`.
//!
//! A `Multi<glam::Vec3>` stores, per chunk, the x lanes, then the y lanes, then the z lanes, so a
//! kernel loads a whole chunk of vectors with three aligned loads and computes on all lanes at
//! once. Both types are written once, by `vec3_lanes!`.

use core::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

use crate::lanes::{LANES, Lane, Vf32, Vf64, Vmask};

macro_rules! vec3_lanes {
    ($V:ident, $F:ident, $G:ident, $f:ty, $doc:literal) => {
        #[doc = $doc]
        #[derive(Clone, Copy, Debug, Default, PartialEq)]
        #[repr(C)]
        pub struct $V {
            /// The x components.
            pub x: $F,
            /// The y components.
            pub y: $F,
            /// The z components.
            pub z: $F,
        }

        impl $V {
            /// A vector from its component lanes.
            #[inline(always)]
            #[must_use]
            pub fn new(x: $F, y: $F, z: $F) -> $V {
                $V { x, y, z }
            }

            /// Every lane holds `v`.
            #[inline(always)]
            #[must_use]
            pub fn splat(v: glam::$G) -> $V {
                $V { x: $F::splat(v.x), y: $F::splat(v.y), z: $F::splat(v.z) }
            }

            /// Dot product per lane (two fused multiply-adds).
            #[inline(always)]
            #[must_use]
            pub fn dot(self, o: $V) -> $F {
                self.x.mul_add(o.x, self.y.mul_add(o.y, self.z * o.z))
            }

            /// Dot product with one uni vector.
            #[inline(always)]
            #[must_use]
            pub fn dot_uni(self, o: glam::$G) -> $F {
                self.x.mul_add($F::splat(o.x), self.y.mul_add($F::splat(o.y), self.z * o.z))
            }

            /// Cross product per lane.
            #[inline(always)]
            #[must_use]
            pub fn cross(self, o: $V) -> $V {
                $V {
                    x: self.y * o.z - self.z * o.y,
                    y: self.z * o.x - self.x * o.z,
                    z: self.x * o.y - self.y * o.x,
                }
            }

            /// Squared length per lane.
            #[inline(always)]
            #[must_use]
            pub fn length_squared(self) -> $F {
                self.dot(self)
            }

            /// Length per lane.
            #[inline(always)]
            #[must_use]
            pub fn length(self) -> $F {
                self.length_squared().sqrt()
            }

            /// Unit vector per lane (NaN lanes for zero vectors, as glam's `normalize`).
            #[inline(always)]
            #[must_use]
            pub fn normalize(self) -> $V {
                self * self.length().recip()
            }

            /// Component-wise multiply-add: `self * a + b` with `a` per lane.
            #[inline(always)]
            #[must_use]
            pub fn mul_add(self, a: $F, b: $V) -> $V {
                $V { x: self.x.mul_add(a, b.x), y: self.y.mul_add(a, b.y), z: self.z.mul_add(a, b.z) }
            }

            /// Lane `i` as a glam vector.
            #[inline(always)]
            #[must_use]
            pub fn lane(self, i: usize) -> glam::$G {
                glam::$G::new(self.x.to_array()[i], self.y.to_array()[i], self.z.to_array()[i])
            }
        }

        impl Lane for $V {
            type Elem = glam::$G;
            #[inline(always)]
            fn splat(e: glam::$G) -> Self {
                $V::splat(e)
            }
            #[inline(always)]
            fn from_array(a: [glam::$G; LANES]) -> Self {
                $V { x: $F::from_fn(|i| a[i].x), y: $F::from_fn(|i| a[i].y), z: $F::from_fn(|i| a[i].z) }
            }
            #[inline(always)]
            fn to_array(self) -> [glam::$G; LANES] {
                let (x, y, z) = (self.x.to_array(), self.y.to_array(), self.z.to_array());
                core::array::from_fn(|i| glam::$G::new(x[i], y[i], z[i]))
            }
            #[inline(always)]
            fn select(m: Vmask, t: Self, f: Self) -> Self {
                $V { x: $F::select(m, t.x, f.x), y: $F::select(m, t.y, f.y), z: $F::select(m, t.z, f.z) }
            }
            #[inline(always)]
            fn get_lane(&self, i: usize) -> glam::$G {
                glam::$G::new(self.x.get_lane(i), self.y.get_lane(i), self.z.get_lane(i))
            }
            #[inline(always)]
            fn set_lane(&mut self, i: usize, e: glam::$G) {
                self.x.set_lane(i, e.x);
                self.y.set_lane(i, e.y);
                self.z.set_lane(i, e.z);
            }
            #[inline(always)]
            fn load_ref(r: &Self) -> Self {
                $V { x: Lane::load_ref(&r.x), y: Lane::load_ref(&r.y), z: Lane::load_ref(&r.z) }
            }
        }

        impl Add for $V {
            type Output = $V;
            #[inline(always)]
            fn add(self, o: $V) -> $V {
                $V { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
            }
        }
        impl Sub for $V {
            type Output = $V;
            #[inline(always)]
            fn sub(self, o: $V) -> $V {
                $V { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
            }
        }
        impl AddAssign for $V {
            #[inline(always)]
            fn add_assign(&mut self, o: $V) {
                *self = *self + o;
            }
        }
        impl SubAssign for $V {
            #[inline(always)]
            fn sub_assign(&mut self, o: $V) {
                *self = *self - o;
            }
        }
        impl Mul<$F> for $V {
            type Output = $V;
            #[inline(always)]
            fn mul(self, s: $F) -> $V {
                $V { x: self.x * s, y: self.y * s, z: self.z * s }
            }
        }
        impl Mul<$f> for $V {
            type Output = $V;
            #[inline(always)]
            fn mul(self, s: $f) -> $V {
                self * $F::splat(s)
            }
        }
        impl Mul<$V> for $F {
            type Output = $V;
            #[inline(always)]
            fn mul(self, v: $V) -> $V {
                v * self
            }
        }
        impl Div<$F> for $V {
            type Output = $V;
            #[inline(always)]
            fn div(self, s: $F) -> $V {
                $V { x: self.x / s, y: self.y / s, z: self.z / s }
            }
        }
        impl Add<glam::$G> for $V {
            type Output = $V;
            #[inline(always)]
            fn add(self, o: glam::$G) -> $V {
                self + $V::splat(o)
            }
        }
        impl Sub<glam::$G> for $V {
            type Output = $V;
            #[inline(always)]
            fn sub(self, o: glam::$G) -> $V {
                self - $V::splat(o)
            }
        }
        impl Neg for $V {
            type Output = $V;
            #[inline(always)]
            fn neg(self) -> $V {
                $V { x: -self.x, y: -self.y, z: -self.z }
            }
        }
    };
}

vec3_lanes!(Vec3v, Vf32, Vec3, f32, "`LANES` three-component f32 vectors in SoA form.");
vec3_lanes!(
    DVec3v,
    Vf64,
    DVec3,
    f64,
    "`LANES` three-component f64 vectors in SoA form (each component two registers' worth of f64 lanes)."
);
