//! The heterogeneous technique's SIMD phase on the paper's largest configuration (384 x 384
//! pixels, 50 spheres, 50% occupancy): the kernel in multic's language on one and two threads,
//! the same kernel written by hand with `wide` (16-lane f32 on AVX-512, 8 on AVX2), and the
//! scalar tracer's primary phase. All give the same object ids and live tiles (checked).
//!
//! `kernel_*` and `wide_*` write into a buffer kept across iterations, as a renderer keeps its
//! frame buffers; `kernel_fresh_*` allocates its output every time (`simd::primary`, as one
//! render does), which adds the page faults of a new buffer.
//!
//! `cargo bench -p raytrace --bench simd_phase`

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use multic::{Multi, Space};
use raytrace::simd::{self, SphereTerms};
use raytrace::trace::{Limits, RayCount, Tracer};

#[cfg(target_feature = "avx512f")]
type F = wide::f32x16;
#[cfg(target_feature = "avx512f")]
type I = wide::i32x16;
#[cfg(all(target_feature = "avx2", not(target_feature = "avx512f")))]
type F = wide::f32x8;
#[cfg(all(target_feature = "avx2", not(target_feature = "avx512f")))]
type I = wide::i32x8;
#[cfg(not(any(target_feature = "avx2", target_feature = "avx512f")))]
type F = wide::f32x4;
#[cfg(not(any(target_feature = "avx2", target_feature = "avx512f")))]
type I = wide::i32x4;
const LANES: usize = size_of::<F>() / 4;

/// The kernel by hand: the same arithmetic, with the per-pixel offsets of the image plane taken
/// from per-column and per-row tables (computed in f64 and rounded, as the tracer does), and the
/// live tiles of `tile` x `tile` pixels.
fn wide_phase(
    tracer: &Tracer<f32>,
    spheres: &[SphereTerms],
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

fn phase(c: &mut Criterion) {
    let (scene, _) = raytrace::random::spheres(50, 0.5, 384, 7).unwrap();
    let tracer = Tracer::<f32>::new(&scene, Limits::default());
    let spheres = simd::sphere_terms(&tracer.scene).unwrap();
    let mut g = c.benchmark_group("simd_phase_384x384x50");
    g.throughput(Throughput::Elements((384 * 384 * 50) as u64));
    g.sample_size(20);
    for threads in [1, 2] {
        let space = Space::new_2d(384, 384).unwrap().with_threads(threads).unwrap();
        let mut ids = Multi::splat(&space, -1);
        g.bench_function(format!("kernel_{threads}thread"), |b| {
            b.iter(|| black_box(simd::primary_into(&tracer.scene, &spheres, &space, 32, &mut ids)));
        });
        // The render's pool: the SIMD phase runs on it like the MIMD phase after it.
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        g.bench_function(format!("kernel_fresh_{threads}thread"), |b| {
            b.iter(|| pool.install(|| black_box(simd::primary(&tracer.scene, None, 32).unwrap())));
        });
    }
    let mut ids = vec![0i32; 384 * 384];
    let mut live = vec![false; 12 * 12];
    g.bench_function("wide_1thread", |b| {
        b.iter(|| {
            wide_phase(&tracer, &spheres, &mut ids, 32, &mut live);
            black_box((&ids, &live));
        });
    });
    g.bench_function("scalar_1thread", |b| {
        b.iter(|| {
            let mut count = RayCount::default();
            for y in 0..384 {
                for x in 0..384 {
                    black_box(tracer.primary(x, y, &mut count));
                }
            }
        });
    });
    g.finish();
    let p = simd::primary(&tracer.scene, Some(1), 32).unwrap().unwrap();
    wide_phase(&tracer, &spheres, &mut ids, 32, &mut live);
    assert_eq!(p.ids.as_slice(), ids.as_slice(), "kernel and wide ids differ");
    assert_eq!(p.live, live, "kernel and wide live tiles differ");
}

fn config() -> Criterion {
    Criterion::default().warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2))
}

criterion_group! { name = benches; config = config(); targets = phase }
criterion_main!(benches);
