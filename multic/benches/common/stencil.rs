//! The 5-point stencil of the benches on a 1024 x 1024 f32 grid (fill 0 beyond the border):
//! the hand-written `wide` loop and the kernel-language kernel, shared by the criterion suite
//! and the interleaved timings.

use multic::LANES;

use super::F;

pub const W: usize = 1024;
pub const H: usize = 1024;

/// The hand-written `wide` stencil, `dst = src + alpha * laplacian(src)`: plain unaligned loads
/// inside, the scalar rule at the first and last chunk of every row.
pub fn wide(v: &[f32], dst: &mut [f32], alpha: f32) {
    let at = |x: isize, y: isize| -> f32 {
        if x < 0 || y < 0 || x >= W as isize || y >= H as isize {
            0.0
        } else {
            v[y as usize * W + x as usize]
        }
    };
    let zero = [0f32; W];
    for y in 0..H {
        let row = &v[y * W..][..W];
        let up = if y > 0 { &v[(y - 1) * W..][..W] } else { &zero[..] };
        let down = if y + 1 < H { &v[(y + 1) * W..][..W] } else { &zero[..] };
        let out = &mut dst[y * W..][..W];
        let load = |s: &[f32], i: usize| F::new(s[i..i + LANES].try_into().unwrap());
        let mut x = LANES;
        while x + 2 * LANES <= W {
            let t = load(row, x);
            let lap = load(row, x - 1) + load(row, x + 1) + load(up, x) + load(down, x) - F::splat(4.0) * t;
            out[x..x + LANES].copy_from_slice(&super::fma(F::splat(alpha), lap, t).to_array());
            x += LANES;
        }
        for x in (0..LANES).chain(x..W) {
            let (xi, yi) = (x as isize, y as isize);
            let t = at(xi, yi);
            let lap = at(xi - 1, yi) + at(xi + 1, yi) + at(xi, yi - 1) + at(xi, yi + 1) - 4.0 * t;
            out[x] = alpha.mul_add(lap, t);
        }
    }
}

/// The stencil as a Rust programmer would write it without SIMD: a plain, branch-free loop over
/// each row's interior (equal-length slices, so LLVM drops the bounds checks and vectorises it),
/// the first and last column apart; any `w x h` grid. The same arithmetic in the same order.
pub fn autovec(v: &[f32], dst: &mut [f32], w: usize, h: usize, alpha: f32) {
    assert!(w >= 3 && v.len() == w * h && dst.len() == w * h);
    let zero = vec![0f32; w];
    for y in 0..h {
        let row = &v[y * w..][..w];
        let up = if y > 0 { &v[(y - 1) * w..][..w] } else { &zero[..] };
        let down = if y + 1 < h { &v[(y + 1) * w..][..w] } else { &zero[..] };
        let out = &mut dst[y * w..][..w];
        let n = w - 2;
        let (l, c, r, u, d) = (&row[..n], &row[1..=n], &row[2..], &up[1..=n], &down[1..=n]);
        for (i, o) in out[1..=n].iter_mut().enumerate() {
            let lap = l[i] + r[i] + u[i] + d[i] - 4.0 * c[i];
            *o = alpha.mul_add(lap, c[i]);
        }
        for x in [0, w - 1] {
            let at = |s: &[f32], x: isize| if x < 0 || x >= w as isize { 0.0 } else { s[x as usize] };
            let xi = x as isize;
            let lap = at(row, xi - 1) + at(row, xi + 1) + up[x] + down[x] - 4.0 * row[x];
            out[x] = alpha.mul_add(lap, row[x]);
        }
    }
}

multic::kernel! {
    /// The stencil in the kernel language.
    pub fn dsl(t: multi f32, out: mut multi f32, alpha: uni f32) {
        let lap = [.-1][.](t else 0.0) + [.+1][.](t else 0.0)
            + [.][.-1](t else 0.0) + [.][.+1](t else 0.0) - 4.0 * t;
        out = mul_add(alpha, lap, t);
    }
}
