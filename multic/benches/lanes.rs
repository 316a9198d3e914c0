//! Microbenchmarks of the lanes: each kernel as a scalar loop, a hand-written `wide` loop of the
//! build's width, a multic fused kernel, and (`dsl`) the same kernel in the `kernel!` language,
//! measured in the same run.
//!
//! `cargo bench -p multic --bench lanes`, then `python3 scripts/bench_table.py` to print the
//! medians and ratios table of BENCHMARKS.md. Every multic variant runs on one thread unless its
//! name says otherwise, like the scalar and `wide` loops.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use glam::Vec3;
use multic::reduce::{Max, Sum};
use multic::{Edge, LANES, Multi, Space, Vf32, Vi32};

mod common;
use common::raysphere::{iota, rng};
use common::{D, F, I};

/// A vector of `wide` registers holding `v` (zero padded), for the hand-written loops.
fn to_wide(v: &[f32]) -> Vec<F> {
    v.chunks(LANES).map(F::from).collect()
}

fn one_thread(s: Space) -> Space {
    s.with_threads(1).expect("one thread")
}

// ---------------------------------------------------------------------------------------------
// The kernels in the language: what a user would write.

multic::kernel! {
    fn saxpy_dsl(x: multi f32, y: mut multi f32, a: uni f32) {
        y = mul_add(x, a, y);
    }

    fn mandel_dsl(out: mut multi i32, x0: uni f32, y0: uni f32, dx: uni f32, dy: uni f32, max_it: uni i32) {
        let cr = (pcoord(0) as f32) * dx + x0;
        let ci = (pcoord(1) as f32) * dy + y0;
        let zr = 0.0;
        let zi = 0.0;
        let zr2 = 0.0;
        let zi2 = 0.0;
        let n = 0;
        while n < max_it && zr2 + zi2 <= 4.0 {
            zi = mul_add(zr + zr, zi, ci);
            zr = zr2 - zi2 + cr;
            zr2 = zr * zr;
            zi2 = zi * zi;
            n += 1;
        }
        out = n;
    }

}

// ---------------------------------------------------------------------------------------------

const N: usize = 1 << 20;

fn saxpy(c: &mut Criterion) {
    let mut seed = 1;
    let x: Vec<f32> = (0..N).map(|_| rng(&mut seed)).collect();
    let y: Vec<f32> = (0..N).map(|_| rng(&mut seed)).collect();
    let a = 1.5_f32;
    let mut g = c.benchmark_group("saxpy_1M");
    g.throughput(Throughput::Elements(N as u64));
    let mut ys = y.clone();
    g.bench_function("scalar", |b| {
        b.iter(|| {
            for (yi, &xi) in ys.iter_mut().zip(&x) {
                *yi += a * xi;
            }
            black_box(&ys);
        });
    });
    let (xw, mut yw) = (to_wide(&x), to_wide(&y));
    g.bench_function("wide", |b| {
        b.iter(|| {
            for (yi, &xi) in yw.iter_mut().zip(&xw) {
                *yi = xi.mul_add(F::splat(a), *yi);
            }
            black_box(&yw);
        });
    });
    let s = one_thread(Space::new_1d(N).unwrap());
    let mx = Multi::from_slice(&s, &x).unwrap();
    let mut my = Multi::from_slice(&s, &y).unwrap();
    g.bench_function("multic_update", |b| {
        b.iter(|| {
            s.update(&mut my, |c, y| *y = c.load(&mx).mul_add(Vf32::splat(a), *y));
            black_box(&my);
        });
    });
    g.bench_function("multic_map", |b| {
        b.iter(|| black_box(s.map(|c| c.load(&mx).mul_add(Vf32::splat(a), c.load(&my)))));
    });
    let mut dy = Multi::from_slice(&s, &y).unwrap();
    g.bench_function("dsl", |b| {
        b.iter(|| {
            saxpy_dsl(&s, &mx, &mut dy, a);
            black_box(&dy);
        });
    });
    g.finish();
    // The language's kernel computes what the hand-written one does.
    let mut check = Multi::from_slice(&s, &y).unwrap();
    let mut want = Multi::from_slice(&s, &y).unwrap();
    saxpy_dsl(&s, &mx, &mut check, a);
    s.update(&mut want, |c, y| *y = c.load(&mx).mul_add(Vf32::splat(a), *y));
    assert_eq!(check.as_slice(), want.as_slice(), "dsl and multic saxpy differ");
}

// ---------------------------------------------------------------------------------------------

const POLY: [f32; 8] = [0.3, -1.2, 0.7, 2.1, -0.4, 0.05, 1.1, -0.9];

fn polynomial(c: &mut Criterion) {
    let mut seed = 2;
    let x: Vec<f32> = (0..N).map(|_| rng(&mut seed) * 2.0 - 1.0).collect();
    let mut g = c.benchmark_group("poly8_1M");
    g.throughput(Throughput::Elements(N as u64));
    let mut out = vec![0.0f32; N];
    g.bench_function("scalar", |b| {
        b.iter(|| {
            for (o, &xi) in out.iter_mut().zip(&x) {
                let mut p = POLY[0];
                for &k in &POLY[1..] {
                    p = p.mul_add(xi, k);
                }
                *o = p;
            }
            black_box(&out);
        });
    });
    let xw = to_wide(&x);
    let mut ow = vec![F::splat(0.0); xw.len()];
    g.bench_function("wide", |b| {
        b.iter(|| {
            for (o, &xi) in ow.iter_mut().zip(&xw) {
                let mut p = F::splat(POLY[0]);
                for &k in &POLY[1..] {
                    p = p.mul_add(xi, F::splat(k));
                }
                *o = p;
            }
            black_box(&ow);
        });
    });
    let s = one_thread(Space::new_1d(N).unwrap());
    let mx = Multi::from_slice(&s, &x).unwrap();
    let mut mo = Multi::splat(&s, 0.0f32);
    g.bench_function("multic_update", |b| {
        b.iter(|| {
            s.update(&mut mo, |c, o| {
                let xi = c.load(&mx);
                let mut p = Vf32::splat(POLY[0]);
                for &k in &POLY[1..] {
                    p = p.mul_add(xi, Vf32::splat(k));
                }
                *o = p;
            });
            black_box(&mo);
        });
    });
    g.finish();
}

// ---------------------------------------------------------------------------------------------

const MW: usize = 512;
const MH: usize = 512;
const MAX_IT: i32 = 256;

fn mandel_params() -> (f32, f32, f32, f32) {
    // x0, y0, dx, dy over [-2, 1] x [-1.5, 1.5]
    (-2.0, -1.5, 3.0 / MW as f32, 3.0 / MH as f32)
}

fn mandelbrot(c: &mut Criterion) {
    let (x0, y0, dx, dy) = mandel_params();
    let mut g = c.benchmark_group("mandelbrot_512");
    g.throughput(Throughput::Elements((MW * MH) as u64));
    let mut out = vec![0i32; MW * MH];
    g.bench_function("scalar", |b| {
        b.iter(|| {
            for py in 0..MH {
                for px in 0..MW {
                    let (cr, ci) = (x0 + px as f32 * dx, y0 + py as f32 * dy);
                    let (mut zr, mut zi, mut n) = (0.0f32, 0.0f32, 0);
                    while n < MAX_IT && zr * zr + zi * zi <= 4.0 {
                        let t = zr * zr - zi * zi + cr;
                        zi = 2.0 * zr * zi + ci;
                        zr = t;
                        n += 1;
                    }
                    out[py * MW + px] = n;
                }
            }
            black_box(&out);
        });
    });
    let mut ow = vec![I::splat(0); MW * MH / LANES];
    g.bench_function("wide", |b| {
        b.iter(|| {
            for py in 0..MH {
                for cx in 0..MW / LANES {
                    let cr = (iota() + F::splat((cx * LANES) as f32)) * F::splat(dx) + F::splat(x0);
                    let ci = F::splat(y0 + py as f32 * dy);
                    let (mut zr, mut zi, mut n) = (F::splat(0.0), F::splat(0.0), I::splat(0));
                    for _ in 0..MAX_IT {
                        let (zr2, zi2) = (zr * zr, zi * zi);
                        let live = (zr2 + zi2).simd_le(F::splat(4.0));
                        if !live.any() {
                            break;
                        }
                        let li: I = bytemuck::cast(live);
                        n = li.select(n + I::splat(1), n);
                        let t = zr2 - zi2 + cr;
                        zi = live.select((zr + zr).mul_add(zi, ci), zi);
                        zr = live.select(t, zr);
                    }
                    ow[py * (MW / LANES) + cx] = n;
                }
            }
            black_box(&ow);
        });
    });
    let s = one_thread(Space::new_2d(MW, MH).unwrap());
    let mut mo = Multi::splat(&s, 0i32);
    let multic_kernel = |mo: &mut Multi<i32>| {
        s.update(mo, |c, o| {
            let cr = c.pcoord_f32(0) * dx + x0;
            let ci = c.pcoord_f32(1) * dy + y0;
            let (mut zr, mut zi, mut n) = (Vf32::splat(0.0), Vf32::splat(0.0), Vi32::splat(0));
            for _ in 0..MAX_IT {
                let (zr2, zi2) = (zr * zr, zi * zi);
                let body = c.where_((zr2 + zi2).le(4.0));
                if !body.active().any() {
                    break;
                }
                n = body.merge(n, n + 1);
                let t = zr2 - zi2 + cr;
                zi = body.merge(zi, (zr + zr).mul_add(zi, ci));
                zr = body.merge(zr, t);
            }
            *o = n;
        });
    };
    g.bench_function("multic_update", |b| {
        b.iter(|| {
            multic_kernel(&mut mo);
            black_box(&mo);
        });
    });
    let mut dm = Multi::splat(&s, 0i32);
    g.bench_function("dsl", |b| {
        b.iter(|| {
            mandel_dsl(&s, &mut dm, x0, y0, dx, dy, MAX_IT);
            black_box(&dm);
        });
    });
    g.finish();
    mandel_dsl(&s, &mut dm, x0, y0, dx, dy, MAX_IT);
    multic_kernel(&mut mo);
    assert_eq!(dm.as_slice(), mo.as_slice(), "dsl and multic mandelbrot differ");
}

// ---------------------------------------------------------------------------------------------

fn raysphere(c: &mut Criterion) {
    use common::raysphere::{self as rs, EPS, RH, RW, SPHERES};
    let sph = rs::spheres();
    let (sx, sy, ox, oy) = rs::camera();
    let mut g = c.benchmark_group("raysphere_384x384x50");
    g.throughput(Throughput::Elements((RW * RH * SPHERES) as u64));
    g.sample_size(20);

    let (mut t_out, mut id_out) = (vec![0f32; RW * RH], vec![0i32; RW * RH]);
    let scalar = |t_out: &mut [f32], id_out: &mut [i32]| {
        for py in 0..RH {
            for px in 0..RW {
                let d = Vec3::new((px as f32 + 0.5) * sx + ox, oy - (py as f32 + 0.5) * sy, -1.0).normalize();
                let (mut best, mut id) = (f32::INFINITY, -1);
                for (k, s) in sph.iter().enumerate() {
                    let bb = s.oc.dot(d);
                    let f = s.oc - d * bb;
                    let disc = s.r2 - f.dot(f);
                    if disc >= 0.0 {
                        let sq = disc.sqrt();
                        let q = if bb < 0.0 { bb - sq } else { bb + sq };
                        let t0 = s.c / q;
                        let t = if t0 > EPS { t0 } else { q };
                        if t > EPS && t < best {
                            best = t;
                            id = k as i32;
                        }
                    }
                }
                t_out[py * RW + px] = best;
                id_out[py * RW + px] = id;
            }
        }
    };
    g.bench_function("scalar", |b| {
        b.iter(|| {
            scalar(&mut t_out, &mut id_out);
            black_box((&t_out, &id_out));
        });
    });
    let (mut tw, mut iw) = (vec![F::splat(0.0); RW * RH / LANES], vec![I::splat(0); RW * RH / LANES]);
    g.bench_function("wide", |b| {
        b.iter(|| {
            rs::wide(&sph, &mut tw, &mut iw);
            black_box((&tw, &iw));
        });
    });
    let s1 = one_thread(Space::new_2d(RW, RH).unwrap());
    g.bench_function("multic", |b| b.iter(|| black_box(rs::multic_fused(&s1, &sph))));
    let s2 = Space::new_2d(RW, RH).unwrap().with_threads(2).unwrap();
    g.bench_function("multic_2threads", |b| b.iter(|| black_box(rs::multic_fused(&s2, &sph))));
    let (mut dt, mut di) = (Multi::splat(&s1, 0f32), Multi::splat(&s1, 0i32));
    g.bench_function("dsl", |b| {
        b.iter(|| {
            rs::run_dsl(&s1, &sph, &mut dt, &mut di);
            black_box((&dt, &di));
        });
    });
    let (mut dt2, mut di2) = (Multi::splat(&s2, 0f32), Multi::splat(&s2, 0i32));
    g.bench_function("dsl_2threads", |b| {
        b.iter(|| {
            rs::run_dsl(&s2, &sph, &mut dt2, &mut di2);
            black_box((&dt2, &di2));
        });
    });

    // The variants must agree: the lane kernels exactly (same maths, same order); the scalar
    // normalisation may differ in the last bit, so compare its ids loosely.
    let (mt, mi) = rs::multic_fused(&s1, &sph);
    rs::run_dsl(&s1, &sph, &mut dt, &mut di);
    scalar(&mut t_out, &mut id_out);
    rs::wide(&sph, &mut tw, &mut iw);
    let flat_t: Vec<f32> = tw.iter().flat_map(|v| v.to_array()).collect();
    let flat_i: Vec<i32> = iw.iter().flat_map(|v| v.to_array()).collect();
    assert_eq!(mi.as_slice(), flat_i.as_slice(), "multic and wide ids differ");
    assert_eq!(mt.as_slice(), flat_t.as_slice(), "multic and wide t differ");
    assert_eq!(di.as_slice(), flat_i.as_slice(), "dsl and wide ids differ");
    assert_eq!(dt.as_slice(), flat_t.as_slice(), "dsl and wide t differ");
    let mismatched = id_out.iter().zip(&flat_i).filter(|(a, b)| a != b).count();
    assert!(mismatched <= RW * RH / 1000, "scalar and lane ids differ on {mismatched} rays");
    g.finish();
}

// ---------------------------------------------------------------------------------------------

const GW: usize = 1024;
const GH: usize = 1024;

fn grid() -> Vec<f32> {
    let mut seed = 11;
    (0..GW * GH).map(|_| rng(&mut seed)).collect()
}

fn shift2d(c: &mut Criterion) {
    let v = grid();
    let mut g = c.benchmark_group("shift_1024x1024");
    g.throughput(Throughput::Bytes((GW * GH * 4) as u64));
    let mut dst = vec![0f32; GW * GH];
    g.bench_function("memcpy", |b| {
        b.iter(|| {
            dst.copy_from_slice(&v);
            black_box(&dst);
        });
    });
    // Shift by (+1, +1) with wrap-around: out(x, y) = in(x + 1, y + 1).
    g.bench_function("scalar", |b| {
        b.iter(|| {
            for y in 0..GH {
                let sy = (y + 1) % GH;
                for x in 0..GW {
                    dst[y * GW + x] = v[sy * GW + (x + 1) % GW];
                }
            }
            black_box(&dst);
        });
    });
    g.bench_function("wide", |b| {
        b.iter(|| {
            for y in 0..GH {
                let src = &v[((y + 1) % GH) * GW..][..GW];
                let out = &mut dst[y * GW..][..GW];
                let body = GW - LANES;
                let mut x = 0;
                while x + LANES <= body {
                    let r: [f32; LANES] = src[x + 1..x + 1 + LANES].try_into().unwrap();
                    out[x..x + LANES].copy_from_slice(&F::new(r).to_array());
                    x += LANES;
                }
                for x in x..GW {
                    out[x] = src[(x + 1) % GW];
                }
            }
            black_box(&dst);
        });
    });
    let s = one_thread(Space::new_2d(GW, GH).unwrap());
    let m = Multi::from_slice(&s, &v).unwrap();
    let mut out = Multi::splat(&s, 0f32);
    g.bench_function("multic_shift_into", |b| {
        b.iter(|| {
            m.shift_into(&[1, 1], Edge::Wrap, &mut out);
            black_box(&out);
        });
    });
    g.bench_function("multic_fused", |b| {
        b.iter(|| {
            let nb = m.neighbor([1, 1, 0], Edge::Wrap);
            s.update(&mut out, |c, o| *o = c.read(&nb));
            black_box(&out);
        });
    });
    g.finish();
}

fn stencil(c: &mut Criterion) {
    let v = grid();
    let alpha = 0.2f32;
    let mut g = c.benchmark_group("stencil5_1024x1024");
    g.throughput(Throughput::Bytes((GW * GH * 4) as u64));
    let mut dst = vec![0f32; GW * GH];
    g.bench_function("memcpy", |b| {
        b.iter(|| {
            dst.copy_from_slice(&v);
            black_box(&dst);
        });
    });
    let at = |x: isize, y: isize| -> f32 {
        if x < 0 || y < 0 || x >= GW as isize || y >= GH as isize {
            0.0
        } else {
            v[y as usize * GW + x as usize]
        }
    };
    g.bench_function("scalar", |b| {
        b.iter(|| {
            for y in 0..GH as isize {
                for x in 0..GW as isize {
                    let t = at(x, y);
                    let lap = at(x - 1, y) + at(x + 1, y) + at(x, y - 1) + at(x, y + 1) - 4.0 * t;
                    dst[y as usize * GW + x as usize] = alpha.mul_add(lap, t);
                }
            }
            black_box(&dst);
        });
    });
    g.bench_function("wide", |b| {
        b.iter(|| {
            common::stencil::wide(&v, &mut dst, alpha);
            black_box(&dst);
        });
    });
    let s = one_thread(Space::new_2d(GW, GH).unwrap());
    let m = Multi::from_slice(&s, &v).unwrap();
    let mut out = Multi::splat(&s, 0f32);
    g.bench_function("multic_fused_runtime_offsets", |b| {
        b.iter(|| {
            // Offsets known only at run time: the neighbours are resolved once per kernel.
            let z = Edge::Fill(0.0);
            let (l, r) = (m.neighbor([-1, 0, 0], z), m.neighbor([1, 0, 0], z));
            let (u, d) = (m.neighbor([0, -1, 0], z), m.neighbor([0, 1, 0], z));
            s.update(&mut out, |c, o| {
                let t = c.load(&m);
                let lap = c.read(&l) + c.read(&r) + c.read(&u) + c.read(&d) - Vf32::splat(4.0) * t;
                *o = Vf32::splat(alpha).mul_add(lap, t);
            });
            black_box(&out);
        });
    });
    let fused = |out: &mut Multi<f32>| {
        s.update(out, |c, o| {
            let z = Edge::Fill(0.0);
            let t = c.load(&m);
            let lap = c.shifted(&m, [-1, 0, 0], z)
                + c.shifted(&m, [1, 0, 0], z)
                + c.shifted(&m, [0, -1, 0], z)
                + c.shifted(&m, [0, 1, 0], z)
                - Vf32::splat(4.0) * t;
            *o = Vf32::splat(alpha).mul_add(lap, t);
        });
    };
    g.bench_function("multic_fused", |b| {
        b.iter(|| {
            fused(&mut out);
            black_box(&out);
        });
    });
    let mut dout = Multi::splat(&s, 0f32);
    g.bench_function("dsl", |b| {
        b.iter(|| {
            common::stencil::dsl(&s, &m, &mut dout, alpha);
            black_box(&dout);
        });
    });
    g.finish();
    common::stencil::dsl(&s, &m, &mut dout, alpha);
    fused(&mut out);
    assert_eq!(dout.as_slice(), out.as_slice(), "dsl and multic stencils differ");
}

// ---------------------------------------------------------------------------------------------

fn reductions(c: &mut Criterion) {
    let mut seed = 5;
    let v: Vec<f32> = (0..N).map(|_| rng(&mut seed)).collect();
    let mut g = c.benchmark_group("sum_1M");
    g.throughput(Throughput::Bytes((N * 4) as u64));
    g.bench_function("scalar_naive", |b| b.iter(|| black_box(v.iter().sum::<f32>())));
    let vw = to_wide(&v);
    g.bench_function("wide_naive_lanes", |b| {
        b.iter(|| {
            let mut acc = F::splat(0.0);
            for &x in &vw {
                acc += x;
            }
            black_box(acc.reduce_add())
        });
    });
    g.bench_function("wide_f64_accumulate", |b| {
        b.iter(|| {
            let mut acc = [D::splat(0.0); 2];
            for &x in &vw {
                let a = x.to_array();
                acc[0] += D::new(core::array::from_fn(|i| f64::from(a[i])));
                acc[1] += D::new(core::array::from_fn(|i| f64::from(a[i + LANES / 2])));
            }
            black_box((acc[0] + acc[1]).reduce_add())
        });
    });
    let s = one_thread(Space::new_1d(N).unwrap());
    let m = Multi::from_slice(&s, &v).unwrap();
    g.bench_function("multic_sum_f32", |b| b.iter(|| black_box(m.reduce(&Sum::<f32>::new()))));
    g.bench_function("multic_max_f32", |b| b.iter(|| black_box(m.reduce(&Max::<f32>::new()))));
    let d: Vec<f64> = v.iter().map(|&x| f64::from(x)).collect();
    let md = Multi::from_slice(&s, &d).unwrap();
    g.bench_function("multic_sum_f64_neumaier", |b| b.iter(|| black_box(md.reduce(&Sum::<f64>::new()))));
    g.finish();

    // The same sum across thread counts, to show the MIMD layer scaling.
    let mut g = c.benchmark_group("sum_1M_threads");
    g.throughput(Throughput::Bytes((N * 4) as u64));
    for t in [1, 2] {
        let s = Space::new_1d(N).unwrap().with_threads(t).unwrap();
        let m = Multi::from_slice(&s, &v).unwrap();
        g.bench_with_input(BenchmarkId::new("multic_sum_f32", t), &m, |b, m| b.iter(|| black_box(m.sum())));
    }
    g.finish();
}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(30)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
}

criterion_group! {
    name = lanes;
    config = config();
    targets = saxpy, polynomial, mandelbrot, raysphere, shift2d, stencil, reductions
}
criterion_main!(lanes);
