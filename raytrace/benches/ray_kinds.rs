//! Rays per second by kind, in lanes against one at a time: the primary rays (the SIMD phase's
//! kernel against the scalar tracer) and the first shadow, reflection and refraction rays of
//! those hits (the breadth-first waves' ray kernel, `nearest_ray`, with each hit recomputed on
//! the object it names, or past its crossover the hierarchy's packets, against the scalar
//! tracer's `occluded` / `nearest`), each kind timed
//! alone on one thread, lanes and scalar taking turns round after round; medians. Prints a
//! Markdown table.
//!
//! `cargo bench -p raytrace --bench ray_kinds` (about a minute).

use std::hint::black_box;
use std::time::Instant;

use raytrace::aggregate::Accel;
use raytrace::scene::Scene;
use raytrace::simd_phase as simd;
use raytrace::study::median;
use raytrace::trace::{Limits, RayCount, Tracer};
use raytrace::waves::{Queued, Scratch, Waves, first_batches};

/// Rays per kernel call, about a wave's queue of one 32 x 32 tile part.
const CALL: usize = 2048;

fn main() {
    let rounds = if std::env::args().any(|a| a == "--bench") { 15 } else { 1 };
    let balls = |level| {
        let s = raytrace::io::nff::parse(&raytrace::io::spd::balls(level).unwrap()).unwrap();
        Scene { camera: raytrace::scene::Camera { width: 512, height: 512, ..s.camera.clone() }, ..s }
    };
    let scenes: Vec<(&str, Scene)> = vec![
        ("built-in", Scene::default_scene()),
        ("50 random spheres, 384 x 384", raytrace::scene::random::spheres(50, 0.5, 384, 7).unwrap().0),
        ("SPD balls 2 (91 spheres), 512 x 512", balls(2)),
        // Past the ray kernel's crossover: the lanes are the hierarchy's packets.
        ("SPD balls 3 (820 spheres), 512 x 512", balls(3)),
    ];
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("a one-thread pool");
    println!("lanes: {}; one thread; medians of {rounds} rounds\n", multic::isa());
    println!("| scene | rays | count | scalar (Mrays/s) | lanes (Mrays/s) | lanes / scalar |");
    println!("|---|---|---:|---:|---:|---:|");
    for (name, scene) in &scenes {
        let tracer = Tracer::<f32>::with_accel(scene, Limits::default(), Accel::Auto);
        let (w, h) = (scene.camera.width, scene.camera.height);
        let mut count = RayCount::default();
        let prims: Vec<_> = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| tracer.primary(x, y, &mut count))
            .collect();
        let batches = first_batches(&tracer, &prims);
        let waves = Waves::new(&tracer);
        let mut scratch = Scratch::<f32>::default();
        let kinds: [(&str, &[Queued<f32>], bool); 3] = [
            ("shadow", &batches.shadow, true),
            ("reflection", &batches.reflection, false),
            ("refraction", &batches.refraction, false),
        ];
        // Primary rays: the whole image.
        let mut t = [Vec::new(), Vec::new()];
        for _ in 0..rounds {
            let start = Instant::now();
            let mut c = RayCount::default();
            for y in 0..h {
                for x in 0..w {
                    black_box(tracer.primary(x, y, &mut c));
                }
            }
            t[0].push(start.elapsed().as_secs_f64());
            // As the heterogeneous render runs it: culled tile by tile where that pays (on this
            // one-thread pool), else the whole image at once over every object.
            let start = Instant::now();
            if simd::culls(&tracer.scene) {
                let terms = simd::terms(&tracer.scene);
                black_box(one.install(|| simd::primary_culled(&tracer.scene, &terms, 32)).unwrap());
            } else {
                black_box(simd::primary(&tracer.scene, Some(1), 32).unwrap());
            }
            t[1].push(start.elapsed().as_secs_f64());
        }
        row(name, "primary (lanes: the SIMD phase's ids)", w * h, &t);
        for (kind, rays, shadow) in kinds {
            if rays.is_empty() {
                continue;
            }
            let objects = &tracer.scene.objects;
            let mut t = [Vec::new(), Vec::new()];
            let (mut found_scalar, mut found_lanes) = (0, 0);
            for _ in 0..rounds {
                let start = Instant::now();
                found_scalar = rays
                    .iter()
                    .filter(|q| {
                        if shadow {
                            objects.occluded(&q.ray, q.tmin, q.tmax)
                        } else {
                            objects.nearest(&q.ray, q.tmin).is_some()
                        }
                    })
                    .count();
                t[0].push(start.elapsed().as_secs_f64());
                let start = Instant::now();
                found_lanes =
                    rays.chunks(CALL).map(|part| scratch.trace_batch(&tracer, &waves, part, shadow)).sum();
                t[1].push(start.elapsed().as_secs_f64());
            }
            assert_eq!(found_scalar, found_lanes, "{name}, {kind}: the lanes and the scalar tracer disagree");
            row(name, kind, rays.len(), &t);
        }
    }
}

fn row(scene: &str, kind: &str, n: usize, t: &[Vec<f64>; 2]) {
    let (s, l) = (median(&t[0]), median(&t[1]));
    let rate = |secs: f64| n as f64 / secs / 1e6;
    println!("| {scene} | {kind} | {n} | {:.2} | {:.2} | {:.2}x |", rate(s), rate(l), s / l);
}
