//! The SIMD phase against its hand-written `wide` loop, interleaved: each round runs every
//! variant once, in turn, and the medians over many rounds are compared, so that slow spells of
//! a shared machine hit every variant alike. Prints a Markdown table.
//!
//! `cargo bench -p raytrace --bench simd_phase_interleaved` (about 10 s): 384 x 384 pixels, 50
//! random spheres at 50% occupancy, one thread, ids and live tiles into kept buffers (and the
//! kernel once more with a fresh output per call, as one render has).

use std::hint::black_box;
use std::time::Instant;

use multic::{Multi, Space};
use raytrace::simd_phase as simd;
use raytrace::study::median;
use raytrace::trace::{Limits, Tracer};

mod common;
use common::wide_phase;

const ROUNDS: usize = 400;

fn main() {
    // `cargo test --benches` runs bench targets once with `--bench` absent: keep that quick.
    let rounds = if std::env::args().any(|a| a == "--bench") { ROUNDS } else { 3 };
    let (scene, _) = raytrace::scene::random::spheres(50, 0.5, 384, 7).unwrap();
    let tracer = Tracer::<f32>::new(&scene, Limits::default());
    let terms = simd::terms(&tracer.scene);
    let spheres = &terms.spheres;
    let space = Space::new_2d(384, 384).unwrap().with_threads(1).unwrap();
    let mut ids = Multi::splat(&space, -1);
    let mut wide_ids = vec![0i32; 384 * 384];
    let mut live = vec![false; 12 * 12];
    // The same rays in f64 lanes (the tracer's f64 arithmetic): half the VPs per register.
    let tracer64 = Tracer::<f64>::new(&scene, Limits::default());
    let terms64 = simd::terms(&tracer64.scene);
    let mut ids64 = Multi::splat(&space, -1);
    let names = ["wide, by hand", "kernel", "kernel, fresh output", "kernel, f64 lanes"];
    let mut times: Vec<Vec<f64>> = vec![Vec::with_capacity(rounds); names.len()];
    for _ in 0..rounds {
        for (i, t) in times.iter_mut().enumerate() {
            let start = Instant::now();
            match i {
                0 => {
                    wide_phase(&tracer, spheres, &mut wide_ids, 32, &mut live);
                    black_box((&wide_ids, &live));
                }
                1 => {
                    black_box(simd::primary_into(&tracer.scene, &terms, &space, 32, &mut ids));
                }
                3 => {
                    black_box(simd::primary_into(&tracer64.scene, &terms64, &space, 32, &mut ids64));
                }
                _ => {
                    black_box(simd::primary(&tracer.scene, Some(1), 32).unwrap());
                }
            }
            t.push(start.elapsed().as_secs_f64() * 1e6);
        }
    }
    let (kept_live, _) = simd::primary_into(&tracer.scene, &terms, &space, 32, &mut ids);
    wide_phase(&tracer, spheres, &mut wide_ids, 32, &mut live);
    assert_eq!(ids.as_slice(), wide_ids.as_slice(), "kernel and wide ids differ");
    assert_eq!(kept_live, live, "kernel and wide live tiles differ");
    let med: Vec<f64> = times.iter().map(|v| median(v)).collect();
    println!(
        "lanes: {}; {rounds} interleaved rounds on one thread, 384 x 384 rays x 50 spheres",
        multic::isa()
    );
    println!("| variant | median | vs wide |\n|---|---:|---:|");
    for (n, m) in names.iter().zip(&med) {
        println!("| {n} | {m:.1} µs | {:.2}x |", med[0] / m);
    }
    builtin_scene(rounds / 4 + 1);
}

/// The general kernel (spheres, planes, cylinders, cones in lanes; CSG deferred) on the built-in
/// scene, against the scalar primary phase it replaces, one thread, interleaved.
fn builtin_scene(rounds: usize) {
    let scene = raytrace::scene::Scene::default_scene();
    let tracer = Tracer::<f32>::new(&scene, Limits::default());
    let terms = simd::terms(&tracer.scene);
    let (w, h) = (scene.camera.width, scene.camera.height);
    let space = Space::new_2d(w, h).unwrap().with_threads(1).unwrap();
    let mut ids = Multi::splat(&space, -1);
    let mut times = [Vec::new(), Vec::new()];
    for _ in 0..rounds {
        let start = Instant::now();
        black_box(simd::primary_into(&tracer.scene, &terms, &space, 32, &mut ids));
        times[0].push(start.elapsed().as_secs_f64() * 1e6);
        let start = Instant::now();
        let mut count = raytrace::trace::RayCount::default();
        for y in 0..h {
            for x in 0..w {
                black_box(tracer.primary(x, y, &mut count));
            }
        }
        times[1].push(start.elapsed().as_secs_f64() * 1e6);
    }
    let deferred = ids.as_slice().iter().filter(|&&i| i == simd::DEFER).count();
    let med: Vec<f64> = times.iter().map(|v| median(v)).collect();
    println!(
        "\n{rounds} interleaved rounds on one thread, the built-in scene ({w} x {h}, {} objects; {:.1}% of pixels deferred)",
        scene.objects.len(),
        100.0 * deferred as f64 / (w * h) as f64
    );
    println!("| variant | median | vs scalar |\n|---|---:|---:|");
    println!("| kernel (nearest_object) | {:.1} µs | {:.1}x |", med[0], med[1] / med[0]);
    println!("| scalar primary phase | {:.1} µs | 1 |", med[1]);
}
