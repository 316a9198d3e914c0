//! `mount`: a fractal mountain by Carpenter's midpoint displacement on a square grid (each
//! square's edge midpoints and centre raised by Gaussian amounts shrinking with the square,
//! `size` times, then every square cut into two triangles), and a pyramid of four glass
//! spheres before it. One light.
//!
//! The heights come from the database's own generator of pseudo-random numbers, seeded by a
//! hash of each midpoint's grid position (the original's hash, repetitions and all, so that
//! the mountain is the one every SPD timing used).

use std::f64::consts::PI;

use super::Nff;
use crate::math::{Affine, V3};

/// The largest size: the original hash shifts a grid coordinate left by `7 - size` bits.
pub(super) const MAX_SIZE: u32 = 7;
/// The mountain's fractal dimension (between 2 and 3: the larger, the rougher).
const FRACTAL_DIMENSION: f64 = 2.2;
/// Which mountain: an offset added to every seed.
const MOUNTAIN_NO: u64 = 21;
/// How much more a square's centre is raised than its edges' midpoints: the original's rounding
/// of the square root of 2, kept so that the heights are the original's.
#[allow(clippy::approx_constant)]
const CENTRE_RISE: f64 = 1.4142136;

/// The original's seed for grid point `(a, b)` at `size`: three shifted copies of the
/// coordinates, summed, low 16 bits.
fn hash(a: u64, b: u64, size: u32) -> u64 {
    ((a << (23 - size)) + (b << (15 - size)) + (a << (7 - size))) & 0xffff
}

/// A standard normal deviate from `seed` by the polar method over the SPD's linear
/// congruential generator (`x -> (28411 + 8121 x) mod 134456`, two steps a draw).
fn gauss(seed: u64) -> f64 {
    const M: u64 = 134_456;
    let mut x2 = seed;
    loop {
        let x1 = (28_411 + x2 * 8_121) % M;
        x2 = (28_411 + x1 * 8_121) % M;
        let v1 = x1 as f64 * 2.0 / M as f64 - 1.0;
        let v2 = x2 as f64 * 2.0 / M as f64 - 1.0;
        let r = v1 * v1 + v2 * v2;
        // r = 0, which the original would turn into an infinite height, is drawn again.
        if r < 1.0 && r > 0.0 {
            return v1 * (-2.0 * r.ln() / r).sqrt();
        }
    }
}

struct Mountain {
    size: u32,
    /// Grid squares along each side (`2^size`).
    points: f64,
    roughness: f64,
}

impl Mountain {
    fn height_noise(&self, a: u64, b: u64) -> f64 {
        gauss(MOUNTAIN_NO + hash(a, b, self.size))
    }

    /// The square of side `width` grid steps at `(x, y)` with corner heights lower-left,
    /// lower-right, upper-right, upper-left: split in four, or (side 1) two triangles.
    #[allow(clippy::too_many_arguments)]
    fn grow(&self, out: &mut Nff, width: u64, x: u64, y: u64, ll: f64, lr: f64, ur: f64, ul: f64) {
        if width == 1 {
            let at = |i: u64| -1.0 + i as f64 * 2.0 / self.points;
            let (l, r, lo, up) = (at(x), at(x + 1), at(y), at(y + 1));
            let c = [V3::new(l, lo, ll), V3::new(r, lo, lr), V3::new(r, up, ur), V3::new(l, up, ul)];
            out.polygon(&[c[0], c[1], c[2]]);
            out.polygon(&[c[2], c[3], c[0]]);
            return;
        }
        let h = width / 2;
        let rise = h as f64 * 2.0 / self.points * self.roughness;
        let lower = (ll + lr) / 2.0 + rise * self.height_noise(x + h, y);
        let right = (lr + ur) / 2.0 + rise * self.height_noise(x + width, y + h);
        let upper = (ur + ul) / 2.0 + rise * self.height_noise(x + h, y + width);
        let left = (ul + ll) / 2.0 + rise * self.height_noise(x, y + h);
        let middle = (ll + lr + ur + ul) / 4.0 + CENTRE_RISE * rise * self.height_noise(x + h, y + h);
        self.grow(out, h, x, y, ll, lower, middle, left);
        self.grow(out, h, x + h, y, lower, lr, right, middle);
        self.grow(out, h, x + h, y + h, middle, right, ur, upper);
        self.grow(out, h, x, y + h, left, middle, upper, ul);
    }
}

/// Four touching spheres of radius `r`: three on the ground about `centre`, one on top.
fn pyramid(out: &mut Nff, centre: V3<f64>, r: f64) {
    let top = V3::new(0.0, 0.0, r * 1.5f64.sqrt());
    out.sphere(centre + top, r);
    // Turned down by the tetrahedron's angle between centre-to-vertex directions.
    let tilt = Affine::rotate(V3::new(1.0, 1.0, 0.0), (-1.0f64 / 3.0).acos().to_degrees());
    let low = tilt.vector(top);
    for i in 0..3 {
        let turn = Affine::rotate(V3::new(0.0, 0.0, 1.0), (f64::from(i) * 2.0 * PI / 3.0).to_degrees());
        out.sphere(centre + turn.vector(low), r);
    }
}

pub(super) fn generate(size: u32) -> String {
    let mut out = Nff::new(&format!("mount, size {size}"));
    out.view(V3::new(-1.6, 1.6, 1.7), V3::splat(0.0), V3::new(0.0, 0.0, 1.0), 45.0, 0.01);
    out.light(V3::new(-100.0, -100.0, 100.0));
    // Crystal spheres: clear white glass.
    out.fill(V3::splat(1.0), 0.1, 0.1, 6.7, 0.9, 1.5);
    pyramid(&mut out, V3::new(-0.8, 0.8, 1.0), 0.17);
    // The mountain: grey.
    out.fill(V3::new(0.5, 0.45, 0.35), 1.0, 0.0, 0.0, 0.0, 0.0);
    let ratio = 2.0 / (2f64.ln() / (FRACTAL_DIMENSION - 1.0)).exp();
    let m = Mountain { size, points: f64::from(1u32 << size), roughness: (ratio * ratio - 1.0).sqrt() };
    m.grow(&mut out, 1 << size, 0, 0, 0.0, 0.0, 0.0, 0.0);
    out.text
}
