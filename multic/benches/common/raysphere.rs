//! The ray/sphere nearest-hit kernel of the benches: 384 x 384 primary rays against 50 spheres,
//! as a hand-written `wide` loop, a multic fused kernel and a `kernel!` kernel, shared by the
//! criterion suite and the interleaved timings.

use glam::Vec3;
use multic::{LANES, Multi, Space, Vf32, Vi32};

use super::{F, I};

pub const RW: usize = 384;
pub const RH: usize = 384;
pub const SPHERES: usize = 50;
pub const EPS: f32 = 1e-4;

/// A sphere with the per-sphere terms of the intersection hoisted out of the ray loop.
#[derive(Clone, Copy)]
pub struct Sphere {
    pub oc: Vec3, // centre minus eye
    pub r2: f32,
    pub c: f32, // |oc|^2 - r^2
}

/// A small deterministic generator in [0, 1).
pub fn rng(seed: &mut u64) -> f32 {
    *seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
    ((*seed >> 40) as f32) / (1u64 << 24) as f32
}

pub fn spheres() -> Vec<Sphere> {
    let mut seed = 7;
    (0..SPHERES)
        .map(|_| {
            let centre = Vec3::new(
                rng(&mut seed) * 8.0 - 4.0,
                rng(&mut seed) * 8.0 - 4.0,
                -6.0 - rng(&mut seed) * 10.0,
            );
            let r = 0.2 + rng(&mut seed) * 0.9;
            Sphere { oc: centre, r2: r * r, c: centre.length_squared() - r * r }
        })
        .collect()
}

/// The camera: eye at the origin looking down -z, 60 degree field of view; per-pixel steps and
/// the offset of pixel (0, 0): (sx, sy, ox, oy).
pub fn camera() -> (f32, f32, f32, f32) {
    let t = (30f32).to_radians().tan();
    let (sx, sy) = (2.0 * t / RW as f32, 2.0 * t / RH as f32);
    (sx, sy, -(RW as f32) * 0.5 * sx, (RH as f32) * 0.5 * sy)
}

pub fn iota() -> F {
    F::new(core::array::from_fn(|i| i as f32))
}

/// The hand-written `wide` loop: nearest t and sphere id per pixel.
pub fn wide(sph: &[Sphere], tw: &mut [F], iw: &mut [I]) {
    let (sx, sy, ox, oy) = camera();
    for py in 0..RH {
        for cx in 0..RW / LANES {
            let px = iota() + F::splat((cx * LANES) as f32);
            let dx = super::fma(px + F::splat(0.5), F::splat(sx), F::splat(ox));
            let dy = F::splat(oy - (py as f32 + 0.5) * sy);
            let dz = F::splat(-1.0);
            let inv = F::splat(1.0) / super::fma(dx, dx, super::fma(dy, dy, dz * dz)).sqrt();
            let (dx, dy, dz) = (dx * inv, dy * inv, dz * inv);
            let (mut best, mut id) = (F::splat(f32::INFINITY), I::splat(-1));
            for (k, s) in sph.iter().enumerate() {
                let bb =
                    super::fma(dx, F::splat(s.oc.x), super::fma(dy, F::splat(s.oc.y), dz * F::splat(s.oc.z)));
                let fx = F::splat(s.oc.x) - bb * dx;
                let fy = F::splat(s.oc.y) - bb * dy;
                let fz = F::splat(s.oc.z) - bb * dz;
                let disc = F::splat(s.r2) - super::fma(fx, fx, super::fma(fy, fy, fz * fz));
                let m = disc.simd_ge(F::splat(0.0));
                if !m.any() {
                    continue;
                }
                let sq = disc.sqrt();
                let q = bb.simd_lt(F::splat(0.0)).select(bb - sq, bb + sq);
                let t0 = F::splat(s.c) / q;
                let t = t0.simd_gt(F::splat(EPS)).select(t0, q);
                let hit = m & t.simd_gt(F::splat(EPS)) & t.simd_lt(best);
                best = hit.select(t, best);
                let hi: I = bytemuck::cast(hit);
                id = hi.select(I::splat(k as i32), id);
            }
            tw[py * (RW / LANES) + cx] = best;
            iw[py * (RW / LANES) + cx] = id;
        }
    }
}

/// The same kernel with multic's fused-kernel API, written by hand.
pub fn multic_fused(s: &Space, sph: &[Sphere]) -> (Multi<f32>, Multi<i32>) {
    let (sx, sy, ox, oy) = camera();
    s.map(
        #[inline(always)]
        |c| {
            let dx = (c.pcoord_f32(0) + 0.5).mul_add(Vf32::splat(sx), Vf32::splat(ox));
            let dy = Vf32::splat(oy) - (c.pcoord_f32(1) + 0.5) * sy;
            let d = multic::Vec3v::new(dx, dy, Vf32::splat(-1.0)).normalize();
            let (mut best, mut id) = (Vf32::splat(f32::INFINITY), Vi32::splat(-1));
            for (k, s) in sph.iter().enumerate() {
                let bb = d.dot_uni(s.oc);
                let fx = Vf32::splat(s.oc.x) - bb * d.x;
                let fy = Vf32::splat(s.oc.y) - bb * d.y;
                let fz = Vf32::splat(s.oc.z) - bb * d.z;
                let disc = Vf32::splat(s.r2) - fx.mul_add(fx, fy.mul_add(fy, fz * fz));
                let m = disc.ge(0.0);
                if !c.any(m) {
                    continue;
                }
                let sq = disc.sqrt();
                let q = Vf32::select(bb.lt(0.0), bb - sq, bb + sq);
                let t0 = Vf32::splat(s.c) / q;
                let t = Vf32::select(t0.gt(EPS), t0, q);
                let hit = m & t.gt(EPS) & t.lt(best);
                best = Vf32::select(hit, t, best);
                id = Vi32::select(hit, Vi32::splat(k as i32), id);
            }
            (best, id)
        },
    )
}

multic::kernel! {
    /// The same kernel in the kernel language.
    pub fn dsl(
        sph: uni &[Sphere], sx: uni f32, sy: uni f32, ox: uni f32, oy: uni f32, far: uni f32,
        t_out: mut multi f32, id_out: mut multi i32,
    ) {
        let dx = mul_add((pcoord(0) as f32) + 0.5, sx, ox);
        let dy = oy - ((pcoord(1) as f32) + 0.5) * sy;
        let d = normalize(vec3(dx, dy, -1.0));
        let best = far;
        let id = -1;
        for k in 0..sph.len() {
            let s = sph[k];
            let bb = dot(d, s.oc);
            let fx = s.oc.x - bb * d.x;
            let fy = s.oc.y - bb * d.y;
            let fz = s.oc.z - bb * d.z;
            let disc = s.r2 - mul_add(fx, fx, mul_add(fy, fy, fz * fz));
            if disc >= 0.0 {
                let sq = sqrt(disc);
                let q = select(bb < 0.0, bb - sq, bb + sq);
                let t0 = s.c / q;
                let t = select(t0 > EPS, t0, q);
                if t > EPS && t < best {
                    best = t;
                    id = k as i32;
                }
            }
        }
        t_out = best;
        id_out = id;
    }
}

/// Runs [`dsl`] with the bench's camera.
pub fn run_dsl(s: &Space, sph: &[Sphere], t: &mut Multi<f32>, id: &mut Multi<i32>) {
    let (sx, sy, ox, oy) = camera();
    dsl(s, sph, sx, sy, ox, oy, f32::INFINITY, t, id);
}
