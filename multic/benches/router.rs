//! The router and scans against what a kernel writer would otherwise write: a 16-bin histogram
//! of 1M values (a plain scalar loop, the same loop with four sub-histograms, 16 `count`
//! reductions in the kernel language, and the language's send `h[v] += 1`, which counts in
//! registers), the same with multi weights `h[v] += w` (sent through lane-private copies), a gather of 1M
//! values from a 256-entry table (a plain indexed loop against the language's `t[i]`), and
//! prefix sums along a row and down columns (running loops against `(+= x scan)`). Interleaved
//! rounds, medians, one thread and both; prints a Markdown table, and checks every variant's
//! result against the plain loop's.
//!
//! `cargo bench -p multic --bench router` (about 10 s).

use std::hint::black_box;
use std::time::Instant;

use multic::{Multi, Space};

const N: usize = 1 << 20;
const BINS: usize = 16;

multic::kernel! {
    fn hist_send(v: multi i32, h: uni &mut [u32]) {
        h[v] += 1;
    }
    fn hist_weighted(v: multi i32, w: multi u32, h: uni &mut [u32]) {
        h[v] += w;
    }
    fn hist_count(v: multi i32, b: uni i32) -> uni u64 {
        count(v == b)
    }
    fn lookup(i: multi i32, t: uni &[f32]) -> multi f32 {
        t[i]
    }
    fn prefix(x: multi f32) -> multi f32 {
        (+= x scan)
    }
    fn prefix_down(x: multi f32) -> multi f32 {
        (+= x scan along 1)
    }
}

/// The running sum a Rust programmer writes (one dependent add per element), into a fresh
/// vector as the kernel's result is.
fn prefix_scalar(x: &[f32]) -> Vec<f32> {
    x.iter()
        .scan(0.0, |acc, &v| {
            *acc += v;
            Some(*acc)
        })
        .collect()
}

/// Column sums down a `w`-wide grid: each row adds the previous row's results (LLVM
/// vectorises the row loop), into a fresh vector.
fn prefix_down_scalar(x: &[f32], w: usize) -> Vec<f32> {
    let mut out = vec![0.0_f32; x.len()];
    out[..w].copy_from_slice(&x[..w]);
    for y in 1..x.len() / w {
        let (done, rest) = out.split_at_mut(y * w);
        let prev = &done[(y - 1) * w..];
        for ((o, &p), &v) in rest[..w].iter_mut().zip(prev).zip(&x[y * w..(y + 1) * w]) {
            *o = p + v;
        }
    }
    out
}

fn hist_scalar(v: &[i32], h: &mut [u32; BINS]) {
    for &x in v {
        h[x as usize] += 1;
    }
}

/// Four sub-histograms, so that runs of one bin do not wait on one counter.
fn hist_scalar4(v: &[i32], h: &mut [u32; BINS]) {
    let mut sub = [[0_u32; BINS]; 4];
    let mut it = v.chunks_exact(4);
    for c in &mut it {
        for k in 0..4 {
            sub[k][c[k] as usize] += 1;
        }
    }
    for &x in it.remainder() {
        sub[0][x as usize] += 1;
    }
    for b in 0..BINS {
        h[b] += sub[0][b] + sub[1][b] + sub[2][b] + sub[3][b];
    }
}

fn hist_weighted_scalar(v: &[i32], w: &[u32], h: &mut [u32; BINS]) {
    for (&x, &w) in v.iter().zip(w) {
        h[x as usize] = h[x as usize].wrapping_add(w);
    }
}

/// Into a fresh vector, as the kernel's result is.
fn gather_scalar(idx: &[i32], t: &[f32]) -> Vec<f32> {
    idx.iter().map(|&i| t[i as usize]).collect()
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let rounds = if std::env::args().any(|a| a == "--bench") { 60 } else { 2 };
    let mut seed = 7_u64;
    let mut next = move || {
        seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (seed >> 33) as u32
    };
    // Uniform bins, and a skewed set (90% in bin 3) where one counter takes most increments.
    let uniform: Vec<i32> = (0..N).map(|_| (next() % BINS as u32) as i32).collect();
    let skewed: Vec<i32> =
        (0..N).map(|_| if next() % 10 == 0 { (next() % BINS as u32) as i32 } else { 3 }).collect();
    let table: Vec<f32> = (0..256).map(|k| k as f32 * 0.5).collect();
    let idx: Vec<i32> = (0..N).map(|_| (next() % 256) as i32).collect();
    let one = Space::new_1d(N).unwrap().with_threads(1).unwrap();
    let both = Space::new_1d(N).unwrap();
    println!(
        "lanes: {}; {N} values, {rounds} interleaved rounds; both = {} threads",
        multic::isa(),
        both.threads()
    );
    println!("| operation | variant | threads | median | vs plain loop |");
    println!("|---|---|---:|---:|---:|");
    for (name, data) in
        [("histogram, 16 bins, uniform", &uniform), ("histogram, 16 bins, 90% one bin", &skewed)]
    {
        let mut want = [0_u32; BINS];
        hist_scalar(data, &mut want);
        let m1 = Multi::from_slice(&one, data).unwrap();
        let m2 = Multi::from_slice(&both, data).unwrap();
        let variants = [
            "plain loop",
            "loop, 4 sub-histograms",
            "16 count reductions",
            "send h[v] += 1",
            "send h[v] += 1",
        ];
        let threads = [1, 1, 1, 1, both.threads()];
        let mut times = vec![Vec::new(); variants.len()];
        for _ in 0..rounds {
            for (k, t) in times.iter_mut().enumerate() {
                let mut h = [0_u32; BINS];
                let start = Instant::now();
                match k {
                    0 => hist_scalar(black_box(data), &mut h),
                    1 => hist_scalar4(black_box(data), &mut h),
                    2 => {
                        for (b, e) in h.iter_mut().enumerate() {
                            *e = hist_count(&one, black_box(&m1), b as i32) as u32;
                        }
                    }
                    3 => hist_send(&one, black_box(&m1), &mut h),
                    _ => hist_send(&both, black_box(&m2), &mut h),
                }
                t.push(start.elapsed().as_secs_f64() * 1e6);
                assert_eq!(h, want, "{}", variants[k]);
            }
        }
        let med: Vec<f64> = times.iter_mut().map(|t| median(t)).collect();
        for k in 0..variants.len() {
            println!(
                "| {name} | {} | {} | {:.0} µs | {:.2}x |",
                variants[k],
                threads[k],
                med[k],
                med[0] / med[k]
            );
        }
    }
    weighted(rounds, &uniform, &mut next);
    let want = gather_scalar(&idx, &table);
    let i1 = Multi::from_slice(&one, &idx).unwrap();
    let i2 = Multi::from_slice(&both, &idx).unwrap();
    let mut times = vec![Vec::new(); 3];
    for _ in 0..rounds {
        for (k, t) in times.iter_mut().enumerate() {
            let start = Instant::now();
            let (plain, lanes) = match k {
                0 => (Some(gather_scalar(black_box(&idx), &table)), None),
                1 => (None, Some(lookup(&one, black_box(&i1), &table))),
                _ => (None, Some(lookup(&both, black_box(&i2), &table))),
            };
            t.push(start.elapsed().as_secs_f64() * 1e6);
            let got = plain.as_deref().or(lanes.as_ref().map(Multi::as_slice)).unwrap();
            assert_eq!(got, &want[..]);
        }
    }
    let med: Vec<f64> = times.iter_mut().map(|t| median(t)).collect();
    for (k, (v, th)) in
        [("plain loop", 1), ("gather t[i]", 1), ("gather t[i]", both.threads())].iter().enumerate()
    {
        println!("| gather from 256 f32 | {v} | {th} | {:.0} µs | {:.2}x |", med[k], med[0] / med[k]);
    }
    scans(rounds);
}

/// A histogram whose increments are multi values (so they cannot be counted): the send's
/// lane-private path against the plain loop.
fn weighted(rounds: usize, v: &[i32], next: &mut impl FnMut() -> u32) {
    let w: Vec<u32> = (0..v.len()).map(|_| next() % 100).collect();
    let mut want = [0_u32; BINS];
    hist_weighted_scalar(v, &w, &mut want);
    let one = Space::new_1d(N).unwrap().with_threads(1).unwrap();
    let both = Space::new_1d(N).unwrap();
    let (v1, w1) = (Multi::from_slice(&one, v).unwrap(), Multi::from_slice(&one, &w).unwrap());
    let (v2, w2) = (Multi::from_slice(&both, v).unwrap(), Multi::from_slice(&both, &w).unwrap());
    let mut times = vec![Vec::new(); 3];
    for _ in 0..rounds {
        for (k, t) in times.iter_mut().enumerate() {
            let mut h = [0_u32; BINS];
            let start = Instant::now();
            match k {
                0 => hist_weighted_scalar(black_box(v), black_box(&w), &mut h),
                1 => hist_weighted(&one, black_box(&v1), black_box(&w1), &mut h),
                _ => hist_weighted(&both, black_box(&v2), black_box(&w2), &mut h),
            }
            t.push(start.elapsed().as_secs_f64() * 1e6);
            assert_eq!(h, want, "weighted histogram, variant {k}");
        }
    }
    let med: Vec<f64> = times.iter_mut().map(|t| median(t)).collect();
    for (k, (var, th)) in
        [("plain loop", 1), ("send h[v] += w", 1), ("send h[v] += w", both.threads())].iter().enumerate()
    {
        println!(
            "| histogram, 16 bins, u32 weights | {var} | {th} | {:.0} µs | {:.2}x |",
            med[k],
            med[0] / med[k]
        );
    }
}

/// Prefix sums of 1M f32: along a row (1-D) against the running loop, and down the columns of
/// a 1024 x 1024 grid against the row-by-row loop. Values are the integers 0 to 3, so every
/// partial sum (below 2^24) is exact in any order and the results must agree bit for bit.
fn scans(rounds: usize) {
    let x: Vec<f32> = (0..N).map(|k| ((k * 7919) % 4) as f32).collect();
    for (name, grid) in [("prefix sum, 1M f32 row", false), ("prefix sum down 1024 columns", true)] {
        let sp = if grid { Space::new_2d(1024, N / 1024).unwrap() } else { Space::new_1d(N).unwrap() };
        let one = sp.with_threads(1).unwrap();
        let (m1, m2) = (Multi::from_slice(&one, &x).unwrap(), Multi::from_slice(&sp, &x).unwrap());
        let want = if grid { prefix_down_scalar(&x, 1024) } else { prefix_scalar(&x) };
        let mut times = vec![Vec::new(); 3];
        for _ in 0..rounds {
            for (k, t) in times.iter_mut().enumerate() {
                let start = Instant::now();
                let (plain, lanes) = match (k, grid) {
                    (0, false) => (Some(prefix_scalar(black_box(&x))), None),
                    (0, true) => (Some(prefix_down_scalar(black_box(&x), 1024)), None),
                    (1, false) => (None, Some(prefix(&one, black_box(&m1)))),
                    (1, true) => (None, Some(prefix_down(&one, black_box(&m1)))),
                    (_, false) => (None, Some(prefix(&sp, black_box(&m2)))),
                    (_, true) => (None, Some(prefix_down(&sp, black_box(&m2)))),
                };
                t.push(start.elapsed().as_secs_f64() * 1e6);
                let got = plain.as_deref().or(lanes.as_ref().map(Multi::as_slice)).unwrap();
                assert_eq!(got, &want[..], "{name}");
            }
        }
        let med: Vec<f64> = times.iter_mut().map(|t| median(t)).collect();
        for (k, (v, th)) in [("plain loop", 1), ("scan", 1), ("scan", sp.threads())].iter().enumerate() {
            println!("| {name} | {v} | {th} | {:.0} µs | {:.2}x |", med[k], med[0] / med[k]);
        }
    }
}
