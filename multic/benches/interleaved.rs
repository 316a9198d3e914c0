//! Interleaved timing of the memory-bound kernels, whose ratios drift most between criterion's
//! back-to-back groups on a shared machine: each round runs every variant once, in turn, and the
//! medians over many rounds are compared. Prints a Markdown table.
//!
//! `cargo bench -p multic --bench interleaved` (about 15 s): the 5-point stencil and shifts on
//! 1024 x 1024 f32 (against the `wide` loop and a plain loop LLVM auto-vectorises), the stencil
//! on 384 x 384 (in cache), then the ray/sphere nearest-hit kernel against its `wide` loop.

use std::hint::black_box;
use std::time::Instant;

use multic::{Edge, LANES, Multi, Space, Vf32};

mod common;
use common::F;
use common::raysphere as rs;
use common::stencil::{self, H, W};

const ROUNDS: usize = 300;
const ALPHA: f32 = 0.2;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The multic stencil's body for one chunk.
#[inline(always)]
fn stencil_chunk(c: &multic::Ctx<'_>, m: &Multi<f32>) -> Vf32 {
    let z = Edge::Fill(0.0);
    let t = c.load(m);
    let lap = c.shifted(m, [-1, 0, 0], z)
        + c.shifted(m, [1, 0, 0], z)
        + c.shifted(m, [0, -1, 0], z)
        + c.shifted(m, [0, 1, 0], z)
        - Vf32::splat(4.0) * t;
    Vf32::splat(ALPHA).mul_add(lap, t)
}

fn main() {
    // `cargo test --benches` runs bench targets once with `--bench` absent: keep that quick.
    let rounds = if std::env::args().any(|a| a == "--bench") { ROUNDS } else { 3 };
    let space = Space::new_2d(W, H).unwrap().with_threads(1).unwrap();
    let src: Vec<f32> = (0..W * H).map(|i| ((i * 7919) % 1000) as f32 / 1000.0).collect();
    let m = Multi::from_slice(&space, &src).unwrap();
    let mut out = Multi::splat(&space, 0f32);
    let mut dst = vec![0f32; W * H];

    let names = [
        "memcpy",
        "wide stencil",
        "multic stencil (update)",
        "multic stencil (map_into)",
        "multic shift (+1,+1) wrap",
        "multic shift_into",
        "kernel! stencil",
        "auto-vectorised loop",
    ];
    let mut times: Vec<Vec<f64>> = vec![Vec::with_capacity(rounds); names.len()];
    for _ in 0..rounds {
        for (i, t) in times.iter_mut().enumerate() {
            let start = Instant::now();
            match i {
                0 => dst.copy_from_slice(&src),
                1 => stencil::wide(&src, &mut dst, ALPHA),
                2 => space.update(
                    &mut out,
                    #[inline(always)]
                    |c, o| *o = stencil_chunk(c, &m),
                ),
                3 => space.map_into(
                    &mut out,
                    #[inline(always)]
                    |c| stencil_chunk(c, &m),
                ),
                4 => space.map_into(
                    &mut out,
                    #[inline(always)]
                    |c| c.shifted(&m, [1, 1, 0], Edge::Wrap),
                ),
                5 => m.shift_into(&[1, 1], Edge::Wrap, &mut out),
                6 => stencil::dsl(&space, &m, &mut out, ALPHA),
                _ => stencil::autovec(&src, &mut dst, W, H, ALPHA),
            }
            black_box((&dst, &out));
            t.push(start.elapsed().as_secs_f64() * 1e6);
        }
    }
    // The multic and wide stencils must agree (same arithmetic, same order).
    stencil::wide(&src, &mut dst, ALPHA);
    space.map_into(
        &mut out,
        #[inline(always)]
        |c| stencil_chunk(c, &m),
    );
    assert_eq!(out.as_slice(), dst.as_slice(), "multic and wide stencils differ");
    stencil::dsl(&space, &m, &mut out, ALPHA);
    assert_eq!(out.as_slice(), dst.as_slice(), "kernel! and wide stencils differ");
    let mut auto = vec![0f32; W * H];
    stencil::autovec(&src, &mut auto, W, H, ALPHA);
    assert_eq!(auto, dst, "the auto-vectorised loop and the wide stencil differ");

    let medians: Vec<f64> = times.iter_mut().map(|t| median(t)).collect();
    println!("lanes: {}; {} interleaved rounds on one thread, 1024 x 1024 f32", multic::isa(), rounds);
    println!("| variant | median | vs memcpy | vs wide stencil |");
    println!("|---|---:|---:|---:|");
    for (n, &t) in names.iter().zip(&medians) {
        println!("| {n} | {t:.1} µs | {:.2}x | {:.2}x |", medians[0] / t, medians[1] / t);
    }
    small_stencil(if rounds == ROUNDS { 1000 } else { 2 });
    raysphere(if rounds == ROUNDS { 150 } else { 2 });
}

/// The stencil on 384 x 384 (in L2 cache): the kernel language against the auto-vectorised
/// loop, where per-chunk overheads are not hidden behind memory.
fn small_stencil(rounds: usize) {
    const N: usize = 384;
    let space = Space::new_2d(N, N).unwrap().with_threads(1).unwrap();
    let src: Vec<f32> = (0..N * N).map(|i| ((i * 7919) % 1000) as f32 / 1000.0).collect();
    let m = Multi::from_slice(&space, &src).unwrap();
    let mut out = Multi::splat(&space, 0f32);
    let mut dst = vec![0f32; N * N];
    let names = ["auto-vectorised loop", "kernel! stencil"];
    let mut times: Vec<Vec<f64>> = vec![Vec::with_capacity(rounds); names.len()];
    for _ in 0..rounds {
        for (i, t) in times.iter_mut().enumerate() {
            let start = Instant::now();
            if i == 0 {
                stencil::autovec(&src, &mut dst, N, N, ALPHA);
            } else {
                stencil::dsl(&space, &m, &mut out, ALPHA);
            }
            black_box((&dst, &out));
            t.push(start.elapsed().as_secs_f64() * 1e6);
        }
    }
    assert_eq!(out.as_slice(), dst.as_slice(), "kernel! and the auto-vectorised loop differ");
    let medians: Vec<f64> = times.iter_mut().map(|t| median(t)).collect();
    println!();
    println!("{rounds} interleaved rounds on one thread, 384 x 384 f32");
    println!("| variant | median | vs auto-vectorised loop |");
    println!("|---|---:|---:|");
    for (n, &t) in names.iter().zip(&medians) {
        println!("| {n} | {t:.1} µs | {:.2}x |", medians[0] / t);
    }
}

/// The ray/sphere kernel: `wide`, multic's fused API and the kernel language, interleaved.
fn raysphere(rounds: usize) {
    let sph = rs::spheres();
    let s1 = Space::new_2d(rs::RW, rs::RH).unwrap().with_threads(1).unwrap();
    let n = rs::RW * rs::RH / LANES;
    let (mut tw, mut iw) = (vec![F::splat(0.0); n], vec![common::I::splat(0); n]);
    let (mut dt, mut di) = (Multi::splat(&s1, 0f32), Multi::splat(&s1, 0i32));
    let names = ["wide", "multic fused", "kernel!"];
    let mut times: Vec<Vec<f64>> = vec![Vec::with_capacity(rounds); names.len()];
    for _ in 0..rounds {
        for (i, t) in times.iter_mut().enumerate() {
            let start = Instant::now();
            match i {
                0 => rs::wide(&sph, &mut tw, &mut iw),
                1 => drop(black_box(rs::multic_fused(&s1, &sph))),
                _ => rs::run_dsl(&s1, &sph, &mut dt, &mut di),
            }
            black_box((&tw, &dt));
            t.push(start.elapsed().as_secs_f64() * 1e6);
        }
    }
    let flat: Vec<i32> = iw.iter().flat_map(|v| v.to_array()).collect();
    assert_eq!(di.as_slice(), flat.as_slice(), "kernel! and wide ray/sphere ids differ");
    let medians: Vec<f64> = times.iter_mut().map(|t| median(t)).collect();
    println!();
    println!("{rounds} interleaved rounds on one thread, 384 x 384 rays x 50 spheres");
    println!("| variant | median | vs wide |");
    println!("|---|---:|---:|");
    for (n, &t) in names.iter().zip(&medians) {
        println!("| {n} | {t:.1} µs | {:.2}x |", medians[0] / t);
    }
}
