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
use raytrace::simd_phase as simd;
use raytrace::trace::{Limits, RayCount, Tracer};

mod common;
use common::wide_phase;

fn phase(c: &mut Criterion) {
    let (scene, _) = raytrace::scene::random::spheres(50, 0.5, 384, 7).unwrap();
    let tracer = Tracer::<f32>::new(&scene, Limits::default());
    let terms = simd::terms(&tracer.scene);
    let spheres = &terms.spheres;
    let mut g = c.benchmark_group("simd_phase_384x384x50");
    g.throughput(Throughput::Elements((384 * 384 * 50) as u64));
    g.sample_size(20);
    for threads in [1, 2] {
        let space = Space::new_2d(384, 384).unwrap().with_threads(threads).unwrap();
        let mut ids = Multi::splat(&space, -1);
        g.bench_function(format!("kernel_{threads}thread"), |b| {
            b.iter(|| black_box(simd::primary_into(&tracer.scene, &terms, &space, 32, &mut ids)));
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
            wide_phase(&tracer, spheres, &mut ids, 32, &mut live);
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
    let p = simd::primary(&tracer.scene, Some(1), 32).unwrap();
    wide_phase(&tracer, spheres, &mut ids, 32, &mut live);
    assert_eq!(p.ids.as_slice(), ids.as_slice(), "kernel and wide ids differ");
    assert_eq!(p.live, live, "kernel and wide live tiles differ");
}

fn config() -> Criterion {
    Criterion::default().warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2))
}

criterion_group! { name = benches; config = config(); targets = phase }
criterion_main!(benches);
