//! The kernel language against hand-written scalar versions of the same kernels: every
//! construct, on awkward space shapes (sizes that are not multiples of the lane width, 1 to 3
//! axes), random inputs and random masks, on one and two threads.

mod common;

use common::{Rng, assert_same, canonical_product, canonical_sum_f32, random_f32, spaces};
use multic::{Multi, Space};

multic::kernel! {
    /// Arithmetic, casts and the float built-ins.
    fn arith(x: multi f32, y: multi f32, k: uni f32) -> multi f32 {
        let a = x * k + y / 2. - -x;
        let b = sqrt(abs(a)) + floor(y) * ceil(x) - trunc(a) + round(y);
        let i = (a as i32) + 3;
        let m = min(a, b) + max(x, y) + mul_add(x, y, 1.0) + pow(abs(y) * 0.1, x * 0.05);
        m + (i as f32) * 0.5 + select(x > y, 1.0, -1.0)
    }

    /// Masked `if` / `else`, nested, writing an outer variable; `&&`, `||` and `!` on masks.
    fn masked(x: multi f32, m: multi bool) -> multi f32 {
        let out = 0.0;
        if m && x > 0.0 {
            out = x;
            if x > 1.0 { out = out * 10.0; } else { out = -out; }
        } else if !m || x < -1.0 {
            out = 100.0;
        }
        out
    }

    fn bit_half(b: multi i32) -> multi i32 {
        let r = 0;
        if b == 1 { r = 0; }
        else if b > 1 { r = ((b as f32) * 0.5) as i32; }
        r
    }

    /// `n / 2` for even non-negative `n` without lane division: an elemental kernel others call.
    fn half(n: multi i32) -> multi i32 {
        let h = 0;
        let bit = 1048576;
        while bit > 0 {
            if h + h + bit + bit <= n { h = h + bit; }
            bit = select(bit > 0, bit, 0);
            bit = bit_half(bit);
        }
        h
    }

    /// A per-VP loop: count Collatz-like steps, leaving at a limit (break) and skipping the
    /// odd update on some steps (continue).
    fn steps(start: multi i32, limit: uni i32) -> multi i32 {
        let n = start;
        let count = 0;
        while n > 1 {
            count += 1;
            if count >= limit { break; }
            if (n & 1) == 0 {
                n = half(n);
                continue;
            }
            n = n * 3 + 1;
        }
        count
    }

    /// Uni control flow inside a pass: a `for` over uni data and a uni `if`.
    fn poly(x: multi f32, coef: uni &[f32], flip: uni bool) -> multi f32 {
        let acc = 0.0;
        for i in 0..coef.len() {
            acc = acc * x + coef[i];
        }
        if flip { acc = -acc; }
        acc
    }

    /// Shifts with both edge modes along every axis, and offsets from a uni variable.
    fn neighbours(t: multi f32, k: uni i32) -> multi f32 {
        let w = [.-1][.][.]t + [.+1][.][.](t else 0.5);
        let h = [.][.-1](t else -2.0) + [.][.+1]t;
        let d = [.][.][.+k](t else 7.0) + [.+k][.-k][.]t;
        w + 2.0 * h + 4.0 * d
    }

    /// A shift of a value the kernel itself computes: the kernel splits into two passes.
    fn smooth_of_square(t: multi f32) -> multi f32 {
        let s = t * t;
        let r = ([.-1](s else 0.0) + s + [.+1](s else 0.0)) / 3.0;
        r - s
    }

    /// Reductions as operators and as assignments, all in one pass.
    fn stats(x: multi f32, p: multi f32, i: multi i32, u: multi u32, b: multi bool) -> (uni f32, uni f32, uni f32, uni f32, uni i32, uni u32) {
        let total = (+= x);
        let neg = (-= x);
        let hi = (>?= x);
        let lo: uni f32 = 0.0;
        lo <?= x;
        let ib = (&= i) ^ (|= i) ^ (^= i);
        let n = (+= b);
        let uu = (+= u) + (*= u) + (>?= u) + (<?= u);
        (total, neg + lo, hi, (*= p) + (/= p), ib + (n as i32), uu)
    }

    /// A reduction used by the same kernel: a barrier between two passes.
    fn normalise(x: multi f32) -> multi f32 {
        let m = x * x;
        x / sqrt((+= m))
    }

    /// `if` as a value; vectors.
    fn vectors(x: multi f32, y: multi f32, c: uni Vec3) -> multi f32 {
        let v = vec3(x, y, 1.0);
        let n = normalize(v - c);
        let w = cross(n, vec3(0.0, 0.0, 1.0)) * 2.0 + c;
        let s = if dot(n, c) > 0.0 { length(w) } else { -w.x };
        s + n.y
    }

    /// Updates in place; a `for` loop on the host whose body shifts what it updates (each
    /// iteration is a pass, double-buffered).
    fn diffuse(t: mut multi f32, steps: uni usize) {
        for s in 0..steps {
            t = 0.5 * t + 0.25 * ([.-1]t + [.+1]t);
        }
    }

    /// Iterate while a reduction says so (the condition is a uni computed in the body).
    fn halve_until(x: mut multi f32, tol: uni f32) -> uni i32 {
        let rounds = 0;
        let big = (>?= abs(x));
        while big > tol {
            x = x * 0.5;
            rounds += 1;
            big = (>?= abs(x));
        }
        rounds
    }

    /// Kernels with passes of their own, called by other kernels: they run on the host between
    /// the caller's passes, on the caller's values in memory.
    fn lap(t: multi f32) -> multi f32 {
        [.-1](t else 0.0) + [.+1](t else 0.0) - 2.0 * t
    }
    fn bump(x: mut multi f32) {
        x = [.+1]x + 1.0;
    }
    fn norm1(x: multi f32) -> uni f32 {
        (+= abs(x))
    }
    fn heat_twice(t: mut multi f32, alpha: uni f32) {
        for s in 0..2 {
            let l = lap(t);
            t = t + alpha * l;
        }
    }
    fn calls(x: multi f32) -> (multi f32, uni f32) {
        let y = x * 2.0;
        bump(y);
        let total = norm1(y) + 1.0;
        (y, total)
    }

    /// Reductions per tile.
    fn per_tile(b: multi bool, i: multi i32, tw: uni usize) -> (uni Vec<bool>, uni Vec<u64>, uni Vec<i32>, uni Vec<i32>) {
        ((|= b per tw, 3), (+= b per tw, 3), (>?= i per 5, 2), (^= i per 1, 1))
    }

    /// The other per-tile operator and type pairs the language allows.
    fn per_tile_bool_i32(b: multi bool, i: multi i32, tw: uni usize) -> (uni Vec<bool>, uni Vec<bool>, uni Vec<i32>, uni Vec<i32>, uni Vec<i32>, uni Vec<i32>) {
        ((&= b per tw, 2), (^= b per tw, 2), (+= i per tw, 2), (<?= i per tw, 2), (|= i per tw, 2), (&= i per tw, 2))
    }
    fn per_tile_u32(u: multi u32, tw: uni usize) -> (uni Vec<u32>, uni Vec<u32>, uni Vec<u32>) {
        ((+= u per tw, 2), (>?= u per tw, 2), (<?= u per tw, 2))
    }

    /// VP coordinates and argument reductions.
    /// Arg reductions of given values (ties included).
    fn args(v: multi f32, k: multi i32) -> (uni Option<(f32, usize)>, uni Option<(f32, usize)>, uni Option<(i32, usize)>, uni Option<(i32, usize)>) {
        (argmax(v), argmin(v), argmax(k), argmin(k))
    }

    fn coords(w: uni f32) -> (multi f32, uni Option<(f32, usize)>, uni Option<(f32, usize)>) {
        let v = (pcoord(0) as f32) + w * (pcoord(1) as f32) - (vp_index() as f32) * 0.001;
        (v, argmax(v), argmin(v))
    }
}

#[test]
fn arithmetic_matches_scalar() {
    let mut rng = Rng::new(1);
    for s in spaces() {
        let x = random_f32(&s, &mut rng, -50.0, 50.0);
        let y = random_f32(&s, &mut rng, -50.0, 50.0);
        let got = arith(&s, &x, &y, 1.5).to_vec();
        let want: Vec<f32> = x
            .to_vec()
            .iter()
            .zip(y.to_vec())
            .map(|(&x, y)| {
                let a = x * 1.5 + y / 2.0 - -x;
                let b = a.abs().sqrt() + y.floor() * x.ceil() - a.trunc() + y.round_ties_even();
                let i = (a as i32) + 3;
                let m = a.min(b) + x.max(y) + x.mul_add(y, 1.0) + (y.abs() * 0.1).powf(x * 0.05);
                m + (i as f32) * 0.5 + if x > y { 1.0 } else { -1.0 }
            })
            .collect();
        assert_same(&got, &want, "arith");
    }
}

#[test]
fn masked_if_matches_scalar() {
    let mut rng = Rng::new(2);
    for s in spaces() {
        let x = random_f32(&s, &mut rng, -3.0, 3.0);
        let mv = rng.mask(s.len());
        let m = Multi::from_slice(&s, &mv).unwrap();
        let got = masked(&s, &x, &m).to_vec();
        let want: Vec<f32> = x
            .to_vec()
            .iter()
            .zip(&mv)
            .map(|(&x, &m)| {
                if m && x > 0.0 {
                    if x > 1.0 { x * 10.0 } else { -x }
                } else if !m || x < -1.0 {
                    100.0
                } else {
                    0.0
                }
            })
            .collect();
        assert_same(&got, &want, "masked");
    }
}

#[test]
fn while_with_break_and_continue_matches_scalar() {
    let mut rng = Rng::new(3);
    for s in spaces() {
        let start = Multi::from_fn(&s, |_| rng.below(60) as i32 - 5);
        let got = steps(&s, &start, 40).to_vec();
        let want: Vec<i32> = start
            .to_vec()
            .iter()
            .map(|&n0| {
                let (mut n, mut count) = (n0, 0);
                while n > 1 {
                    count += 1;
                    if count >= 40 {
                        break;
                    }
                    if n % 2 == 0 {
                        n /= 2;
                        continue;
                    }
                    n = n * 3 + 1;
                }
                count
            })
            .collect();
        assert_eq!(got, want, "steps on {:?}", s.extents());
    }
}

#[test]
fn uni_control_flow_matches_scalar() {
    let mut rng = Rng::new(4);
    let coef = [0.5_f32, -1.0, 2.0, 0.25];
    for s in spaces() {
        let x = random_f32(&s, &mut rng, -2.0, 2.0);
        for flip in [false, true] {
            let got = poly(&s, &x, &coef, flip).to_vec();
            let want: Vec<f32> = x
                .to_vec()
                .iter()
                .map(|&x| {
                    let v = coef.iter().fold(0.0_f32, |a, &c| a * x + c);
                    if flip { -v } else { v }
                })
                .collect();
            assert_same(&got, &want, "poly");
        }
    }
}

/// `t` at `c + off`, wrapped or filled.
fn at(s: &Space, t: &[f32], c: [usize; 3], off: [isize; 3], fill: Option<f32>) -> f32 {
    let mut src = [0; 3];
    for a in 0..3 {
        let e = s.extent(a) as isize;
        let v = c[a] as isize + off[a];
        src[a] = if (0..e).contains(&v) {
            v as usize
        } else if let Some(f) = fill {
            return f;
        } else {
            v.rem_euclid(e) as usize
        };
    }
    t[s.linear(src)]
}

#[test]
fn shifts_match_scalar() {
    let mut rng = Rng::new(5);
    for s in spaces() {
        let t = random_f32(&s, &mut rng, -1.0, 1.0);
        let tv = t.to_vec();
        for k in [0, 1, 3] {
            let got = neighbours(&s, &t, k).to_vec();
            let k = k as isize;
            let want: Vec<f32> = (0..s.len())
                .map(|i| {
                    let c = s.coord(i);
                    let w = at(&s, &tv, c, [-1, 0, 0], None) + at(&s, &tv, c, [1, 0, 0], Some(0.5));
                    let h = at(&s, &tv, c, [0, -1, 0], Some(-2.0)) + at(&s, &tv, c, [0, 1, 0], None);
                    let d = at(&s, &tv, c, [0, 0, k], Some(7.0)) + at(&s, &tv, c, [k, -k, 0], None);
                    w + 2.0 * h + 4.0 * d
                })
                .collect();
            assert_same(&got, &want, "neighbours");
        }
        let got = smooth_of_square(&s, &t).to_vec();
        let want: Vec<f32> = (0..s.len())
            .map(|i| {
                let c = s.coord(i);
                let sq: Vec<f32> = tv.iter().map(|v| v * v).collect();
                let r =
                    (at(&s, &sq, c, [-1, 0, 0], Some(0.0)) + sq[i] + at(&s, &sq, c, [1, 0, 0], Some(0.0)))
                        / 3.0;
                r - sq[i]
            })
            .collect();
        assert_same(&got, &want, "smooth_of_square");
    }
}

/// Every reduction operator of the language against independent scalar folds (the floats' in
/// the documented association, `common::canonical_*`): sums and extremes of values of both
/// signs (so `lo <?= x` from 0 is not 0), products of values near 1 (finite on the largest
/// spaces), bitwise and integer reductions.
#[test]
fn reductions_match_scalar_folds() {
    let mut rng = Rng::new(6);
    for s in spaces() {
        let x = random_f32(&s, &mut rng, -1.5, 1.5);
        let p = random_f32(&s, &mut rng, 0.999, 1.001);
        let i = Multi::from_fn(&s, |_| rng.i32_any());
        let u = Multi::from_fn(&s, |_| rng.below(1000) as u32);
        let b = Multi::from_slice(&s, &rng.mask(s.len())).unwrap();
        let (total, neg_lo, hi, pd, ib, uu) = stats(&s, &x, &p, &i, &u, &b);
        let (xs, all) = (x.to_vec(), vec![true; s.len()]);
        let sum = canonical_sum_f32(&xs, &all);
        assert_eq!(total.to_bits(), sum.to_bits(), "{:?}: sum", s.extents());
        let lo = xs.iter().fold(0.0_f32, |m, &v| if v < m { v } else { m });
        assert_eq!(neg_lo.to_bits(), (-sum + lo).to_bits(), "{:?}: -= and <?=", s.extents());
        let hi_want = xs.iter().fold(f32::NEG_INFINITY, |m, &v| if v > m { v } else { m });
        assert_eq!(hi.to_bits(), hi_want.to_bits(), "{:?}: >?=", s.extents());
        let ps: Vec<f64> = p.to_vec().iter().map(|&v| f64::from(v)).collect();
        let prod = canonical_product(&ps, &all);
        assert!(prod.is_finite() && prod > 0.0, "{prod}");
        assert_eq!(
            pd.to_bits(),
            ((prod as f32) + (1.0 / prod) as f32).to_bits(),
            "{:?}: *= and /=",
            s.extents()
        );
        let is = i.to_vec();
        let (and, or, xor) = is.iter().fold((!0_i32, 0_i32, 0_i32), |(a, o, x), &v| (a & v, o | v, x ^ v));
        let count = b.to_vec().iter().filter(|&&v| v).count() as i32;
        assert_eq!(ib, (and ^ or ^ xor).wrapping_add(count), "{:?}: &= |= ^= and count", s.extents());
        let us = u.to_vec();
        let (su, pu, mx, mn) = us.iter().fold((0_u32, 1_u32, 0_u32, u32::MAX), |(s, p, a, b), &v| {
            (s.wrapping_add(v), p.wrapping_mul(v), a.max(v), b.min(v))
        });
        assert_eq!(
            uu,
            su.wrapping_add(pu).wrapping_add(mx).wrapping_add(mn),
            "{:?}: u32 reductions",
            s.extents()
        );
        let n = normalise(&s, &x).to_vec();
        let squares: Vec<f32> = xs.iter().map(|v| v * v).collect();
        let norm = canonical_sum_f32(&squares, &all).sqrt();
        let want: Vec<f32> = xs.iter().map(|v| v / norm).collect();
        assert_same(&n, &want, "normalise");
    }
}

/// `argmax` / `argmin` with ties: the lowest VP index among equal values, as a scalar scan
/// with strict comparisons finds it.
#[test]
fn arg_reductions_report_the_lowest_index_of_ties() {
    let mut rng = Rng::new(11);
    for s in spaces() {
        let k = Multi::from_fn(&s, |_| rng.below(5) as i32 - 2);
        let v = Multi::from_fn(&s, |_| (rng.below(5) as f32 - 2.0) * 0.5);
        let (vmax, vmin, kmax, kmin) = args(&s, &v, &k);
        let scan = |xs: &[f32], better: fn(f32, f32) -> bool| {
            let mut best: Option<(f32, usize)> = None;
            for (i, &x) in xs.iter().enumerate() {
                if best.is_none_or(|(b, _)| better(x, b)) {
                    best = Some((x, i));
                }
            }
            best
        };
        let (vs, ks) = (v.to_vec(), k.to_vec());
        let kf: Vec<f32> = ks.iter().map(|&x| x as f32).collect();
        assert_eq!(vmax, scan(&vs, |a, b| a > b), "{:?}", s.extents());
        assert_eq!(vmin, scan(&vs, |a, b| a < b), "{:?}", s.extents());
        assert_eq!(kmax.map(|(x, i)| (x as f32, i)), scan(&kf, |a, b| a > b), "{:?}", s.extents());
        assert_eq!(kmin.map(|(x, i)| (x as f32, i)), scan(&kf, |a, b| a < b), "{:?}", s.extents());
    }
}

#[test]
fn vectors_and_if_values_match_scalar() {
    // The re-export: an embedder needs no glam dependency of its own.
    use multic::Vec3;
    let mut rng = Rng::new(7);
    let c = Vec3::new(0.3, -0.2, 0.9);
    for s in spaces() {
        let x = random_f32(&s, &mut rng, -1.0, 1.0);
        let y = random_f32(&s, &mut rng, -1.0, 1.0);
        let got = vectors(&s, &x, &y, c).to_vec();
        // The lanes' dot is two fused multiply-adds, length its square root, normalise a
        // multiplication by the correctly rounded reciprocal: the same here, bit for bit (as
        // the f64 twin in lang_arrays.rs).
        let dot = |a: Vec3, b: Vec3| a.x.mul_add(b.x, a.y.mul_add(b.y, a.z * b.z));
        let want: Vec<f32> = x
            .to_vec()
            .iter()
            .zip(y.to_vec())
            .map(|(&x, y)| {
                let d = Vec3::new(x, y, 1.0) - c;
                let n = d * (1.0 / dot(d, d).sqrt());
                let w = n.cross(Vec3::Z) * 2.0 + c;
                let s = if dot(n, c) > 0.0 { dot(w, w).sqrt() } else { -w.x };
                s + n.y
            })
            .collect();
        assert_same(&got, &want, "vectors");
    }
}

#[test]
fn host_loops_around_passes_match_repeated_calls() {
    let mut rng = Rng::new(8);
    for s in spaces() {
        let t0 = random_f32(&s, &mut rng, -1.0, 1.0);
        let mut t = t0.clone();
        diffuse(&s, &mut t, 3);
        let mut want = t0.to_vec();
        for _ in 0..3 {
            let prev = want.clone();
            want = (0..s.len())
                .map(|i| {
                    let c = s.coord(i);
                    0.5 * prev[i]
                        + 0.25 * (at(&s, &prev, c, [-1, 0, 0], None) + at(&s, &prev, c, [1, 0, 0], None))
                })
                .collect();
        }
        assert_same(&t.to_vec(), &want, "diffuse");

        let mut x = random_f32(&s, &mut rng, -8.0, 8.0);
        let start_max = x.to_vec().iter().fold(0.0_f32, |m, v| m.max(v.abs()));
        let rounds = halve_until(&s, &mut x, 0.5);
        let mut want_rounds = 0;
        let mut m = start_max;
        while m > 0.5 {
            m *= 0.5;
            want_rounds += 1;
        }
        assert_eq!(rounds, want_rounds);
    }
}

#[test]
fn coordinates_and_arg_reductions_match_scalar() {
    for s in spaces() {
        let (v, hi, lo) = coords(&s, 0.25);
        let want: Vec<f32> = (0..s.len())
            .map(|i| {
                let c = s.coord(i);
                c[0] as f32 + 0.25 * c[1] as f32 - i as f32 * 0.001
            })
            .collect();
        assert_same(&v.to_vec(), &want, "coords");
        assert_eq!(hi, v.argmax());
        assert_eq!(lo, v.argmin());
    }
}

#[test]
fn a_multi_argument_of_another_space_is_refused_before_work() {
    let a = Space::new_1d(10).unwrap();
    let b = Space::new_1d(11).unwrap();
    let x = Multi::splat(&b, 1.0_f32);
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| normalise(&a, &x)));
    let msg = r.err().and_then(|e| e.downcast_ref::<String>().cloned()).unwrap_or_default();
    assert!(msg.contains("kernel argument `x` belongs to a space of extents [11]"), "{msg}");
}

#[test]
fn kernels_with_passes_called_from_kernels_match_scalar() {
    let mut rng = Rng::new(9);
    for s in spaces() {
        let n = s.len();
        let x = random_f32(&s, &mut rng, -1.0, 1.0);
        let xv = x.to_vec();
        let at = |v: &[f32], i: usize, d: isize, fill: Option<f32>| at(&s, v, s.coord(i), [d, 0, 0], fill);
        // heat_twice: two explicit steps with the called laplacian.
        let mut t = x.clone();
        heat_twice(&s, &mut t, 0.25);
        let mut want = xv.clone();
        for _ in 0..2 {
            let prev = want.clone();
            want = (0..n)
                .map(|i| {
                    let l = at(&prev, i, -1, Some(0.0)) + at(&prev, i, 1, Some(0.0)) - 2.0 * prev[i];
                    prev[i] + 0.25 * l
                })
                .collect();
        }
        assert_same(&t.to_vec(), &want, "heat_twice");
        // calls: an in-place call, then a call with a uni result inside an expression.
        let (y, total) = calls(&s, &x);
        let doubled: Vec<f32> = xv.iter().map(|v| v * 2.0).collect();
        let bumped: Vec<f32> = (0..n).map(|i| at(&doubled, i, 1, None) + 1.0).collect();
        assert_same(&y.to_vec(), &bumped, "calls");
        let abs: Vec<f32> = bumped.iter().map(|v| v.abs()).collect();
        let norm = canonical_sum_f32(&abs, &vec![true; n]);
        assert_eq!(total, norm + 1.0);
    }
}

#[test]
fn reductions_per_tile_match_scalar_folds() {
    let mut rng = Rng::new(10);
    for s in spaces() {
        let bv = rng.mask(s.len());
        let b = Multi::from_slice(&s, &bv).unwrap();
        let i = Multi::from_fn(&s, |_| rng.i32_any());
        let iv = i.to_vec();
        let u = Multi::from_fn(&s, |_| rng.u32_any());
        let uv = u.to_vec();
        for tw in [1, 4, 7] {
            let (any, count, max, xor) = per_tile(&s, &b, &i, tw);
            // Scalar folds, tile index (z * tiles_y + ty) * tiles_x + tx.
            let fold = |w: usize, h: usize| {
                let (nx, ny) = (s.extent(0).div_ceil(w), s.extent(1).div_ceil(h));
                let s = &s;
                let tile = move |k: usize| {
                    let c = s.coord(k);
                    (c[2] * ny + c[1] / h) * nx + c[0] / w
                };
                (nx * ny * s.extent(2), tile)
            };
            let (n, tile) = fold(tw, 3);
            let mut want_any = vec![false; n];
            let mut want_count = vec![0u64; n];
            for k in 0..s.len() {
                want_any[tile(k)] |= bv[k];
                want_count[tile(k)] += u64::from(bv[k]);
            }
            assert_eq!((any, count), (want_any, want_count), "{:?} tw {tw}", s.extents());
            let (n, tile) = fold(5, 2);
            let mut want_max = vec![i32::MIN; n];
            for k in 0..s.len() {
                want_max[tile(k)] = want_max[tile(k)].max(iv[k]);
            }
            assert_eq!(max, want_max);
            assert_eq!(xor, iv, "1 x 1 tiles are the VPs themselves (rank <= 2) or their slices");
            // The other nine pairs, on tw x 2 tiles, against folds from each operator's identity.
            let (n, tile) = fold(tw, 2);
            let folded = |id: i64, f: &dyn Fn(i64, i64) -> i64, v: &dyn Fn(usize) -> i64| {
                let mut out = vec![id; n];
                for k in 0..s.len() {
                    out[tile(k)] = f(out[tile(k)], v(k));
                }
                out
            };
            let (and_b, xor_b, sum_i, min_i, or_i, and_i) = per_tile_bool_i32(&s, &b, &i, tw);
            let as_bool = |v: Vec<i64>| v.into_iter().map(|x| x != 0).collect::<Vec<_>>();
            let as_i32 = |v: Vec<i64>| v.into_iter().map(|x| x as i32).collect::<Vec<_>>();
            let bk = |k: usize| i64::from(bv[k]);
            let ik = |k: usize| i64::from(iv[k]);
            assert_eq!(and_b, as_bool(folded(1, &|a, x| a & x, &bk)), "&= bool");
            assert_eq!(xor_b, as_bool(folded(0, &|a, x| a ^ x, &bk)), "^= bool");
            let wrap = |a: i64, x: i64| i64::from((a as i32).wrapping_add(x as i32));
            assert_eq!(sum_i, as_i32(folded(0, &wrap, &ik)), "+= i32");
            assert_eq!(min_i, as_i32(folded(i64::from(i32::MAX), &|a, x| a.min(x), &ik)), "<?= i32");
            assert_eq!(or_i, as_i32(folded(0, &|a, x| a | x, &ik)), "|= i32");
            assert_eq!(and_i, as_i32(folded(-1, &|a, x| a & x, &ik)), "&= i32");
            let (sum_u, max_u, min_u) = per_tile_u32(&s, &u, tw);
            let as_u32 = |v: Vec<i64>| v.into_iter().map(|x| x as u32).collect::<Vec<_>>();
            let uk = |k: usize| i64::from(uv[k]);
            let wrap_u = |a: i64, x: i64| i64::from((a as u32).wrapping_add(x as u32));
            assert_eq!(sum_u, as_u32(folded(0, &wrap_u, &uk)), "+= u32");
            assert_eq!(max_u, as_u32(folded(0, &|a, x| a.max(x), &uk)), ">?= u32");
            assert_eq!(min_u, as_u32(folded(i64::from(u32::MAX), &|a, x| a.min(x), &uk)), "<?= u32");
        }
    }
}

multic::kernel! {
    /// `let n = 0;` compared with a usize: n is a usize (as Rust would infer).
    fn steps_to_extent(x: multi f32) -> (multi f32, uni usize) {
        let n = 0;
        let y = x;
        while n < extent(0) {
            n += 1;
        }
        (y, n)
    }
    /// The Hillis-Steele prefix sum with an unannotated doubling offset.
    fn prefix_sum(x: multi i32) -> multi i32 {
        let y = x;
        let d = 1;
        while d < extent(0) {
            y = y + [.-d](y else 0);
            d = d * 2;
        }
        y
    }
    /// An integer `let` meeting a multi u32 becomes u32; one meeting nothing stays i32.
    fn literal_follows_use(x: multi u32) -> (multi u32, uni i32) {
        let k = 3;
        let j = 5;
        (x + k, j)
    }
}

#[test]
fn integer_lets_take_the_type_of_their_first_use() {
    for n in [1, 5, 16, 17, 1025] {
        for t in [1, 2] {
            let s = Space::new_1d(n).unwrap().with_threads(t).unwrap();
            let x = Multi::splat(&s, 1.0_f32);
            assert_eq!(steps_to_extent(&s, &x).1, n);
            let v: Vec<i32> = (0..n as i32).map(|k| k * 3 - 7).collect();
            let m = Multi::from_slice(&s, &v).unwrap();
            let want: Vec<i32> = v
                .iter()
                .scan(0, |acc, &e| {
                    *acc += e;
                    Some(*acc)
                })
                .collect();
            assert_eq!(prefix_sum(&s, &m).to_vec(), want, "n {n}");
            let u = Multi::from_fn(&s, |k| k as u32);
            let (sum, j) = literal_follows_use(&s, &u);
            assert_eq!((sum.get(n - 1), j), (Some(n as u32 + 2), 5));
        }
    }
}

multic::kernel! {
    /// More multi values updated in place, fresh results and reductions in one pass than the
    /// runtime's tuples hold: the generated tuples nest.
    fn many_at_once(a: mut multi f32, b: mut multi f32, c: mut multi f32, d: mut multi f32,
                    e: mut multi f32, f: mut multi f32, g: mut multi i32)
        -> (multi f32, multi f32, multi f32, multi f32, multi i32, uni f32, uni f32, uni f32,
            uni i32, uni i32, uni i32)
    {
        a = a + 1.0;
        b = b * 2.0;
        c = c - a;
        d = d + b;
        e = -e;
        f = f + c;
        g = g + 3;
        (a + b, c * 2.0, d - 1.0, e + f, g * 2, (+= a), (>?= b), (<?= c), (+= g), (>?= g), (<?= g))
    }
}

#[test]
fn many_values_in_one_pass_nest_their_tuples() {
    let mut rng = Rng::new(41);
    for s in spaces() {
        let n = s.len();
        let cols: Vec<Vec<f32>> = (0..6).map(|_| (0..n).map(|_| rng.below(100) as f32).collect()).collect();
        let gs: Vec<i32> = (0..n).map(|_| rng.below(100) as i32 - 50).collect();
        let mut m: Vec<Multi<f32>> = cols.iter().map(|c| Multi::from_slice(&s, c).unwrap()).collect();
        let mut g = Multi::from_slice(&s, &gs).unwrap();
        let [a, b, c, d, e, f] = &mut m[..] else { unreachable!() };
        let (r0, r1, r2, r3, r4, sa, mb, mc, sg, xg, ng) = many_at_once(&s, a, b, c, d, e, f, &mut g);
        let (mut want_sa, mut want_mb, mut want_mc) = (0.0_f32, f32::NEG_INFINITY, f32::INFINITY);
        let (mut want_sg, mut want_xg, mut want_ng) = (0_i32, i32::MIN, i32::MAX);
        for k in 0..n {
            let (a, b) = (cols[0][k] + 1.0, cols[1][k] * 2.0);
            let c = cols[2][k] - a;
            let (d, e, f, g2) = (cols[3][k] + b, -cols[4][k], cols[5][k] + c, gs[k] + 3);
            let got = [m[0].get(k), m[1].get(k), m[2].get(k), m[3].get(k), m[4].get(k), m[5].get(k)];
            assert_eq!(got, [a, b, c, d, e, f].map(Some), "updates at {k}");
            assert_eq!(g.get(k), Some(g2));
            assert_eq!(
                (r0.get(k), r1.get(k), r2.get(k), r3.get(k), r4.get(k)),
                (Some(a + b), Some(c * 2.0), Some(d - 1.0), Some(e + f), Some(g2 * 2))
            );
            // Small integers: every partial sum is exact, so any order gives this.
            want_sa += a;
            want_mb = want_mb.max(b);
            want_mc = want_mc.min(c);
            want_sg += g2;
            want_xg = want_xg.max(g2);
            want_ng = want_ng.min(g2);
        }
        assert_eq!((sa, mb, mc, sg, xg, ng), (want_sa, want_mb, want_mc, want_sg, want_xg, want_ng));
    }
}
