//! Speed against error of the ways to sum 1M f32 values: naive sequential, a lane tree (lane
//! accumulators, then a horizontal sum), pairwise, Neumaier, f64 accumulation, and multic's
//! `Sum<f32>`, on uniform data and on a cancellation set with a known exact sum. Interleaved
//! rounds, medians; error in units in the last place (ulps) of the exact sum. Prints a Markdown
//! table.
//!
//! `cargo bench -p multic --bench sums` (about 10 s).

use std::hint::black_box;
use std::time::Instant;

use multic::reduce::Sum;
use multic::{LANES, Multi, Space};

mod common;
use common::F;

const N: usize = 1 << 20;

fn naive(v: &[f32]) -> f32 {
    v.iter().sum()
}

fn lane_tree(v: &[F]) -> f32 {
    let mut acc = [F::splat(0.0); 4];
    for c in v.chunks_exact(4) {
        for k in 0..4 {
            acc[k] += c[k];
        }
    }
    ((acc[0] + acc[1]) + (acc[2] + acc[3])).reduce_add()
}

fn pairwise(v: &[f32]) -> f32 {
    if v.len() <= 64 {
        return v.iter().sum();
    }
    let mid = v.len() / 2;
    pairwise(&v[..mid]) + pairwise(&v[mid..])
}

fn neumaier(v: &[f32]) -> f32 {
    let (mut s, mut c) = (0.0f32, 0.0f32);
    for &x in v {
        let t = s + x;
        c += if s.abs() >= x.abs() { (s - t) + x } else { (x - t) + s };
        s = t;
    }
    s + c
}

fn f64_acc(v: &[f32]) -> f32 {
    let mut acc = [0.0f64; 8];
    for c in v.chunks_exact(8) {
        for k in 0..8 {
            acc[k] += f64::from(c[k]);
        }
    }
    acc.iter().sum::<f64>() as f32
}

/// Error of `got` in ulps of the exact sum (the spacing of f32 values at `exact`).
fn ulps(got: f32, exact: f64) -> f64 {
    let e = exact as f32;
    let ulp = f64::from(f32::from_bits(e.abs().to_bits() + 1) - e.abs()).max(f64::from(f32::from_bits(1)));
    (f64::from(got) - exact).abs() / ulp
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let rounds = if std::env::args().any(|a| a == "--bench") { 100 } else { 2 };
    let mut seed = 1u64;
    let mut next = move || {
        seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (seed >> 33) as u32
    };
    // Uniform: integers / 2^10 in [0, 1), so every partial sum is exact in f64 and the exact
    // total is known. Cancellation: 1e8, 1, -1e8 shuffled (condition number ~1e8), exact sum the
    // sum of the set (integers, so the f64 sum below is exact).
    let uniform: Vec<f32> = (0..N).map(|_| (next() % 1024) as f32 / 1024.0).collect();
    let exact_uniform: f64 = uniform.iter().map(|&x| f64::from(x)).sum();
    let mut cancel: Vec<f32> = (0..N).map(|i| [1e8, 1.0, -1e8][i % 3]).collect();
    for i in (1..N).rev() {
        cancel.swap(i, next() as usize % (i + 1));
    }
    let exact_cancel: f64 = cancel.iter().map(|&x| f64::from(x)).sum();
    let space = Space::new_1d(N).unwrap().with_threads(1).unwrap();

    println!("lanes: {}; {N} f32, {rounds} interleaved rounds on one thread", multic::isa());
    println!(
        "| method | uniform: median | uniform: error (ulps) | cancellation: median | cancellation: error (ulps) |"
    );
    println!("|---|---:|---:|---:|---:|");
    let names = [
        "naive sequential",
        "lane tree (wide)",
        "pairwise",
        "Neumaier",
        "f64 accumulation",
        "multic Sum<f32>",
    ];
    let run = |data: &[f32]| {
        let lanes: Vec<F> = data.chunks(LANES).map(F::from).collect();
        let m = Multi::from_slice(&space, data).unwrap();
        let mut times = vec![Vec::new(); names.len()];
        let mut results = vec![0.0f32; names.len()];
        for _ in 0..rounds {
            for (i, t) in times.iter_mut().enumerate() {
                let start = Instant::now();
                let r = match i {
                    0 => naive(black_box(data)),
                    1 => lane_tree(black_box(&lanes)),
                    2 => pairwise(black_box(data)),
                    3 => neumaier(black_box(data)),
                    4 => f64_acc(black_box(data)),
                    _ => black_box(&m).reduce(&Sum::<f32>::new()),
                };
                t.push(start.elapsed().as_secs_f64() * 1e6);
                results[i] = r;
            }
        }
        (times.into_iter().map(|mut t| median(&mut t)).collect::<Vec<_>>(), results)
    };
    let (tu, ru) = run(&uniform);
    let (tc, rc) = run(&cancel);
    for i in 0..names.len() {
        println!(
            "| {} | {:.1} µs | {:.1} | {:.1} µs | {:.3e} |",
            names[i],
            tu[i],
            ulps(ru[i], exact_uniform),
            tc[i],
            ulps(rc[i], exact_cancel)
        );
    }
    // The library's sum must be the exact sum correctly rounded on both sets (its bound is
    // u32 |S| + 72 u64 sum |x|, and here every f64 partial sum is exact).
    assert!(ulps(rc[5], exact_cancel) <= 0.5, "multic's sum must round the exact cancellation sum correctly");
    assert!(ulps(ru[5], exact_uniform) <= 0.5, "multic's sum must round the exact uniform sum correctly");
}
