//! Issue 18 probe: one kernel (nearest of M spheres for N rays from one eye, f32) as `wide` at the build's
//! width (multic's fixed backend), as `pulp` dispatched at run time, and as arrays of 16 lanes
//! compiled per instruction set and dispatched (multic's dispatching backend), against a scalar
//! reference.
use pulp::{Arch, Simd, WithSimd};
use std::time::Instant;

struct Scene {
    cx: Vec<f32>,
    cy: Vec<f32>,
    cz: Vec<f32>,
    r2: Vec<f32>,
}

fn scalar(dx: &[f32], dy: &[f32], dz: &[f32], s: &Scene, out: &mut [f32]) {
    for i in 0..dx.len() {
        let mut best = f32::INFINITY;
        for k in 0..s.cx.len() {
            let b = dx[i] * s.cx[k] + dy[i] * s.cy[k] + dz[i] * s.cz[k];
            let c = s.cx[k] * s.cx[k] + s.cy[k] * s.cy[k] + s.cz[k] * s.cz[k] - s.r2[k];
            let disc = b * b - c;
            let t = b - disc.max(0.0).sqrt();
            if disc >= 0.0 && t > 0.0 && t < best {
                best = t;
            }
        }
        out[i] = best;
    }
}

#[cfg(target_feature = "avx512f")]
type W = wide::f32x16;
#[cfg(all(target_feature = "avx2", not(target_feature = "avx512f")))]
type W = wide::f32x8;
#[cfg(not(target_feature = "avx2"))]
type W = wide::f32x4;
const L: usize = std::mem::size_of::<W>() / 4;

fn with_wide(dx: &[f32], dy: &[f32], dz: &[f32], s: &Scene, out: &mut [f32]) {
    for i in (0..dx.len()).step_by(L) {
        let ld = |v: &[f32]| {
            let mut a = [0f32; L];
            a.copy_from_slice(&v[i..i + L]);
            W::from(a)
        };
        let (x, y, z) = (ld(dx), ld(dy), ld(dz));
        let mut best = W::splat(f32::INFINITY);
        for k in 0..s.cx.len() {
            let b = x * W::splat(s.cx[k]) + y * W::splat(s.cy[k]) + z * W::splat(s.cz[k]);
            let c = s.cx[k] * s.cx[k] + s.cy[k] * s.cy[k] + s.cz[k] * s.cz[k] - s.r2[k];
            let disc = b * b - W::splat(c);
            let t = b - disc.max(W::splat(0.0)).sqrt();
            let hit = disc.simd_ge(W::splat(0.0)) & t.simd_gt(W::splat(0.0)) & t.simd_lt(best);
            best = hit.select(t, best);
        }
        let a: [f32; L] = best.into();
        out[i..i + L].copy_from_slice(&a);
    }
}

struct Pulp<'a> {
    dx: &'a [f32],
    dy: &'a [f32],
    dz: &'a [f32],
    s: &'a Scene,
    out: &'a mut [f32],
}
impl WithSimd for Pulp<'_> {
    type Output = usize;
    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> usize {
        let (hx, _) = S::as_simd_f32s(self.dx);
        let (hy, _) = S::as_simd_f32s(self.dy);
        let (hz, _) = S::as_simd_f32s(self.dz);
        let (ho, _) = S::as_mut_simd_f32s(self.out);
        let s = self.s;
        for (((x, y), z), o) in hx.iter().zip(hy).zip(hz).zip(ho.iter_mut()) {
            let mut best = simd.splat_f32s(f32::INFINITY);
            for k in 0..s.cx.len() {
                let b = simd.add_f32s(
                    simd.add_f32s(
                        simd.mul_f32s(*x, simd.splat_f32s(s.cx[k])),
                        simd.mul_f32s(*y, simd.splat_f32s(s.cy[k])),
                    ),
                    simd.mul_f32s(*z, simd.splat_f32s(s.cz[k])),
                );
                let c = s.cx[k] * s.cx[k] + s.cy[k] * s.cy[k] + s.cz[k] * s.cz[k] - s.r2[k];
                let disc = simd.sub_f32s(simd.mul_f32s(b, b), simd.splat_f32s(c));
                let t = simd.sub_f32s(b, simd.sqrt_f32s(simd.max_f32s(disc, simd.splat_f32s(0.0))));
                let hit = simd.and_m32s(
                    simd.and_m32s(
                        simd.greater_than_or_equal_f32s(disc, simd.splat_f32s(0.0)),
                        simd.greater_than_f32s(t, simd.splat_f32s(0.0)),
                    ),
                    simd.less_than_f32s(t, best),
                );
                best = simd.select_f32s(hit, t, best);
            }
            *o = best;
        }
        std::mem::size_of::<S::f32s>() / 4
    }
}


/// A 16-lane chunk as a plain array: its loops compile to whatever vectors the function they are
/// inlined into may use (one zmm with AVX-512, two ymm with AVX2, four xmm at baseline).
#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct A([f32; 16]);
#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct M([i32; 16]);
impl A {
    #[inline(always)]
    fn splat(v: f32) -> A {
        A([v; 16])
    }
    #[inline(always)]
    fn zip(self, o: A, f: impl Fn(f32, f32) -> f32) -> A {
        let mut r = [0f32; 16];
        for i in 0..16 {
            r[i] = f(self.0[i], o.0[i]);
        }
        A(r)
    }
    #[inline(always)]
    fn cmp(self, o: A, f: impl Fn(f32, f32) -> bool) -> M {
        let mut r = [0i32; 16];
        for i in 0..16 {
            r[i] = -(f(self.0[i], o.0[i]) as i32);
        }
        M(r)
    }
    #[inline(always)]
    fn sqrt(self) -> A {
        let mut r = [0f32; 16];
        for i in 0..16 {
            r[i] = self.0[i].sqrt();
        }
        A(r)
    }
}
impl M {
    #[inline(always)]
    fn and(self, o: M) -> M {
        let mut r = [0i32; 16];
        for i in 0..16 {
            r[i] = self.0[i] & o.0[i];
        }
        M(r)
    }
    #[inline(always)]
    fn select(self, a: A, b: A) -> A {
        let mut r = [0f32; 16];
        for i in 0..16 {
            r[i] = if self.0[i] != 0 { a.0[i] } else { b.0[i] };
        }
        A(r)
    }
}

#[inline(always)]
fn arr_body(dx: &[f32], dy: &[f32], dz: &[f32], s: &Scene, out: &mut [f32]) {
    for i in (0..dx.len()).step_by(16) {
        let ld = |v: &[f32]| A(v[i..i + 16].try_into().unwrap());
        let (x, y, z) = (ld(dx), ld(dy), ld(dz));
        let mut best = A::splat(f32::INFINITY);
        for k in 0..s.cx.len() {
            let b = x.zip(A::splat(s.cx[k]), |a, b| a * b).zip(y.zip(A::splat(s.cy[k]), |a, b| a * b), |a, b| a + b)
                .zip(z.zip(A::splat(s.cz[k]), |a, b| a * b), |a, b| a + b);
            let c = s.cx[k] * s.cx[k] + s.cy[k] * s.cy[k] + s.cz[k] * s.cz[k] - s.r2[k];
            let disc = b.zip(b, |a, b| a * b).zip(A::splat(c), |a, b| a - b);
            let t = b.zip(disc.zip(A::splat(0.0), f32::max).sqrt(), |a, b| a - b);
            let hit = disc.cmp(A::splat(0.0), |a, b| a >= b).and(t.cmp(A::splat(0.0), |a, b| a > b)).and(t.cmp(best, |a, b| a < b));
            best = hit.select(t, best);
        }
        out[i..i + 16].copy_from_slice(&best.0);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq,avx2,fma")]
fn arr_avx512(dx: &[f32], dy: &[f32], dz: &[f32], s: &Scene, out: &mut [f32]) {
    arr_body(dx, dy, dz, s, out)
}
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn arr_avx2(dx: &[f32], dy: &[f32], dz: &[f32], s: &Scene, out: &mut [f32]) {
    arr_body(dx, dy, dz, s, out)
}
fn arr_base(dx: &[f32], dy: &[f32], dz: &[f32], s: &Scene, out: &mut [f32]) {
    arr_body(dx, dy, dz, s, out)
}
fn arr_isa() -> &'static str {
    let forced = std::env::var("PROBE_ISA").ok();
    match forced.as_deref() {
        Some(f) => if f == "avx512" { "avx512" } else if f == "avx2" { "avx2" } else { "baseline" },
        None if is_x86_feature_detected!("avx512f") => "avx512",
        None if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") => "avx2",
        None => "baseline",
    }
}
fn with_arrays(isa: &str, dx: &[f32], dy: &[f32], dz: &[f32], s: &Scene, out: &mut [f32]) {
    // SAFETY: the CPU was checked (or the choice forced by the user) in `arr_isa`.
    match isa {
        "avx512" => unsafe { arr_avx512(dx, dy, dz, s, out) },
        "avx2" => unsafe { arr_avx2(dx, dy, dz, s, out) },
        _ => arr_base(dx, dy, dz, s, out),
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

fn main() {
    let (w, h, m) = (384usize, 384usize, 50usize);
    let n = w * h;
    let mut rng = 12345u64;
    let mut rnd = || {
        rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((rng >> 40) as f32) / (1u64 << 24) as f32
    };
    let s = Scene {
        cx: (0..m).map(|_| rnd() * 4.0 - 2.0).collect(),
        cy: (0..m).map(|_| rnd() * 4.0 - 2.0).collect(),
        cz: (0..m).map(|_| rnd() * 4.0 + 6.0).collect(),
        r2: (0..m)
            .map(|_| {
                let r = 0.2 + rnd() * 0.5;
                r * r
            })
            .collect(),
    };
    let (mut dx, mut dy, mut dz) = (vec![0f32; n], vec![0f32; n], vec![0f32; n]);
    for y in 0..h {
        for x in 0..w {
            let (a, b) = ((x as f32 + 0.5) / w as f32 - 0.5, (y as f32 + 0.5) / h as f32 - 0.5);
            let l = (a * a + b * b + 1.0).sqrt();
            let i = y * w + x;
            dx[i] = a / l;
            dy[i] = b / l;
            dz[i] = 1.0 / l;
        }
    }
    let mut reference = vec![0f32; n];
    scalar(&dx, &dy, &dz, &s, &mut reference);
    let arch = Arch::new();
    let (mut tw, mut tp, mut ts, mut ta) = (vec![], vec![], vec![], vec![]);
    let aisa = arr_isa();
    let mut lanes_p = 0;
    for _ in 0..15 {
        let mut o = vec![0f32; n];
        let t = Instant::now();
        with_wide(&dx, &dy, &dz, &s, &mut o);
        tw.push(t.elapsed().as_secs_f64() * 1e3);
        assert!(o.iter().zip(&reference).all(|(a, b)| a.to_bits() == b.to_bits()), "wide differs");
        let mut o = vec![0f32; n];
        let t = Instant::now();
        lanes_p = arch.dispatch(Pulp { dx: &dx, dy: &dy, dz: &dz, s: &s, out: &mut o });
        tp.push(t.elapsed().as_secs_f64() * 1e3);
        assert!(o.iter().zip(&reference).all(|(a, b)| a.to_bits() == b.to_bits()), "pulp differs");
        let mut o = vec![0f32; n];
        let t = Instant::now();
        with_arrays(aisa, &dx, &dy, &dz, &s, &mut o);
        ta.push(t.elapsed().as_secs_f64() * 1e3);
        assert!(o.iter().zip(&reference).all(|(a, b)| a.to_bits() == b.to_bits()), "arrays differ");
        let mut o = vec![0f32; n];
        let t = Instant::now();
        scalar(&dx, &dy, &dz, &s, &mut o);
        ts.push(t.elapsed().as_secs_f64() * 1e3);
    }
    println!("build: {} f32 lanes (wide); pulp dispatched {} lanes ({:?})", L, lanes_p, arch);
    println!("arrays of 16 dispatched to {aisa}");
    println!(
        "medians of 15, ms: scalar {:.2}, wide {:.2}, pulp {:.2}, arrays {:.2}",
        median(ts),
        median(tw),
        median(tp),
        median(ta)
    );
}
