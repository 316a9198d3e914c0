//! Issue 18 probe: one kernel (nearest of M spheres for N rays from one eye, f32) as `wide` at the build's
//! width (multic's way) and as `pulp` dispatched at run time, against a scalar reference.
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
    let (mut tw, mut tp, mut ts) = (vec![], vec![], vec![]);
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
        scalar(&dx, &dy, &dz, &s, &mut o);
        ts.push(t.elapsed().as_secs_f64() * 1e3);
    }
    println!("build: {} f32 lanes (wide); pulp dispatched {} lanes ({:?})", L, lanes_p, arch);
    println!("medians of 15, ms: scalar {:.2}, wide {:.2}, pulp {:.2}", median(ts), median(tw), median(tp));
}
