//! The SIMD phase's kernel written by hand with `wide`, shared by the benches.

use raytrace::simd_phase::SphereTerms;
use raytrace::trace::Tracer;

struct Width<const N: usize>;
trait Pick {
    type F;
    type I;
}
impl Pick for Width<4> {
    type F = wide::f32x4;
    type I = wide::i32x4;
}
impl Pick for Width<8> {
    type F = wide::f32x8;
    type I = wide::i32x8;
}
impl Pick for Width<16> {
    type F = wide::f32x16;
    type I = wide::i32x16;
}
// As wide as multic's chunks: the build's widest with a `wide` backend; 16 with the dispatching
// one, where `wide` compiles them for the build's instructions (SSE2 at baseline), as code
// written by hand without dispatch would be.
type F = <Width<{ multic::LANES }> as Pick>::F;
type I = <Width<{ multic::LANES }> as Pick>::I;
const LANES: usize = size_of::<F>() / 4;

/// The kernel by hand: the same arithmetic, with the per-pixel offsets of the image plane taken
/// from per-column and per-row tables (computed in f64 and rounded, as the tracer does), and the
/// live tiles of `tile` x `tile` pixels.
pub fn wide_phase(
    tracer: &Tracer<f32>,
    spheres: &[SphereTerms<f32>],
    ids: &mut [i32],
    tile: usize,
    live: &mut [bool],
) {
    let s = &tracer.scene;
    let (w, h) = (s.width, s.height);
    let tx = w.div_ceil(tile);
    live.fill(false);
    let us: Vec<f32> = (0..w).map(|x| ((2.0 * (x as f64 + 0.5)) / w as f64 - 1.0) as f32).collect();
    let vs: Vec<f32> = (0..h).map(|y| (1.0 - (2.0 * (y as f64 + 0.5)) / h as f64) as f32).collect();
    let sp = |v: f32| F::splat(v);
    for y in 0..h {
        let v = sp(vs[y]);
        for x0 in (0..w).step_by(LANES) {
            let u = F::new(core::array::from_fn(|l| us.get(x0 + l).copied().unwrap_or(0.0)));
            let dx = sp(s.forward.x) + sp(s.right.x) * u + sp(s.up.x) * v;
            let dy = sp(s.forward.y) + sp(s.right.y) * u + sp(s.up.y) * v;
            let dz = sp(s.forward.z) + sp(s.right.z) * u + sp(s.up.z) * v;
            let inv = sp(1.0) / dx.mul_add(dx, dy.mul_add(dy, dz * dz)).sqrt();
            let (dx, dy, dz) = (dx * inv, dy * inv, dz * inv);
            let (mut best, mut id) = (sp(f32::INFINITY), I::splat(-1));
            for (k, t) in spheres.iter().enumerate() {
                let b = -dx.mul_add(sp(t.f.x), dy.mul_add(sp(t.f.y), dz * sp(t.f.z)));
                let (gx, gy, gz) = (sp(t.f.x) + dx * b, sp(t.f.y) + dy * b, sp(t.f.z) + dz * b);
                let disc = sp(t.r2) - gx.mul_add(gx, gy.mul_add(gy, gz * gz));
                let m = disc.simd_ge(sp(0.0));
                if !m.any() {
                    continue;
                }
                let sq = disc.sqrt();
                let q = b.simd_lt(sp(0.0)).select(b - sq, b + sq);
                let a = sp(t.cc) / q;
                let le = a.simd_le(q);
                let (t0, t1) = (le.select(a, q), le.select(q, a));
                let near = t0.simd_gt(sp(0.0)) & t0.simd_lt(sp(f32::INFINITY));
                let far = t1.simd_gt(sp(0.0)) & t1.simd_lt(sp(f32::INFINITY));
                let tt = near.select(t0, t1);
                let hit = m & q.simd_ne(sp(0.0)) & (near | far) & tt.simd_lt(best);
                best = hit.select(tt, best);
                let hi: I = bytemuck_cast(hit);
                id = hi.select(I::splat(k as i32), id);
            }
            let a = id.to_array();
            let n = LANES.min(w - x0);
            ids[y * w + x0..y * w + x0 + n].copy_from_slice(&a[..n]);
            for (l, &i) in a[..n].iter().enumerate() {
                live[(y / tile) * tx + (x0 + l) / tile] |= i >= 0;
            }
        }
    }
}

fn bytemuck_cast(m: F) -> I {
    I::new(core::array::from_fn(|l| if m.to_array()[l].to_bits() != 0 { -1 } else { 0 }))
}
