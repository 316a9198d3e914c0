//! The kernel language's router against scalar references: gathers `t[i]` from uni slices by a
//! multi index, sends `h[i] op= v` into uni slices, and router reads `[i](x)` of other VPs'
//! values; sizes not a multiple of the lanes, 1 and 2 threads, masked and unmasked.

mod common;

use common::{Rng, same_f32};
use multic::{BLOCK_VPS, Multi, Space, Vec3};

multic::kernel! {
    fn lookup(i: multi i32, t: uni &[f32]) -> multi f32 {
        t[i]
    }
    fn lookup_masked(i: multi i32, t: uni &[f32]) -> multi f32 {
        let r = -1.0;
        if i >= 0 && i < 1000 {
            r = t[i] * 2.0;
        }
        r
    }
    fn lookup_u(i: multi u32, t: uni &Vec<i32>, v: uni &[Vec3]) -> (multi i32, multi Vec3) {
        (t[i] + 1, v[i])
    }
    fn lookup_f64(i: multi i32, t: uni &[f64; 5]) -> multi f64 {
        t[i] - 1.0
    }
    fn histogram(v: multi i32, h: uni &mut [u32]) {
        h[v] += 1;
    }
    fn histogram_masked(v: multi i32, h: uni &mut [u32]) {
        if v >= 0 {
            h[v] += 1;
        }
    }
    fn weighted(i: multi i32, w: multi f32, acc: uni &mut [f32], top: uni &mut [f32]) {
        acc[i] += w;
        top[7 - i] >?= w;
    }
    fn scatter(i: multi i32, x: multi f32, out: uni &mut [f32]) {
        out[i] = x;
    }
    /// Each VP sends once per step of its own loop (a different count per VP).
    fn steps(n: multi i32, h: uni &mut [i32]) {
        let k = 0;
        while k < n {
            h[k] += 1;
            k += 1;
        }
    }
    /// Sends, then reads what arrived (the pass ends between them).
    fn count_then_read(v: multi i32, h: uni &mut [u32]) -> uni u32 {
        h[v] += 1;
        h[0]
    }
    fn reverse(x: multi f32) -> multi f32 {
        let n = extent(0) as i32;
        [n - 1 - pcoord(0)](x)
    }
    fn transpose(x: multi f32) -> multi f32 {
        [pcoord(1)][pcoord(0)](x else -1.0)
    }
    fn by_offset(x: multi f32, d: multi i32) -> (multi f32, multi f32) {
        ([.+d](x else -1.0), [.-d]x)
    }
    fn gather_own(x: multi i32) -> multi i32 {
        let y = x * 2;
        [x](y else -5)
    }
}

const SIZES: &[usize] = &[1, 5, 16, 17, 33, 1000, 1025, 4099];

fn spaces(n: usize) -> Vec<Space> {
    let s = Space::new_1d(n).unwrap();
    vec![s.with_threads(1).unwrap(), s.with_threads(2).unwrap()]
}

#[test]
fn gathers_read_the_indexed_elements() {
    let mut rng = Rng::new(11);
    let table: Vec<f32> = (0..1000).map(|_| rng.f32_any()).collect();
    let ti: Vec<i32> = (0..1000).map(|_| rng.i32_any()).collect();
    let tv: Vec<Vec3> = (0..1000).map(|k| Vec3::new(k as f32, table[k], -1.0)).collect();
    let t5 = [1.5, -2.0, 0.25, 1e300, f64::NAN];
    for &n in SIZES {
        let idx: Vec<i32> = (0..n).map(|_| rng.below(1000) as i32).collect();
        let wild: Vec<i32> = (0..n).map(|k| if k % 3 == 0 { -1 - k as i32 } else { idx[k] }).collect();
        for s in spaces(n) {
            let i = Multi::from_slice(&s, &idx).unwrap();
            let got = lookup(&s, &i, &table).to_vec();
            assert!((0..n).all(|k| same_f32(got[k], table[idx[k] as usize])), "n {n}");
            let w = Multi::from_slice(&s, &wild).unwrap();
            let got = lookup_masked(&s, &w, &table).to_vec();
            for k in 0..n {
                let want = if wild[k] >= 0 { table[wild[k] as usize] * 2.0 } else { -1.0 };
                assert!(same_f32(got[k], want), "n {n} VP {k}");
            }
            let iu = Multi::from_fn(&s, |k| idx[k] as u32);
            let (a, b) = lookup_u(&s, &iu, &ti, &tv);
            let want: Vec<i32> = idx.iter().map(|&j| ti[j as usize].wrapping_add(1)).collect();
            assert_eq!(a.to_vec(), want);
            assert!(
                b.to_vec()
                    .iter()
                    .zip(&idx)
                    .all(|(v, &j)| v.x == j as f32 && same_f32(v.y, table[j as usize]))
            );
            let i5 = Multi::from_fn(&s, |k| (k % 5) as i32);
            let got = lookup_f64(&s, &i5, &t5).to_vec();
            assert!((0..n).all(|k| {
                let want = t5[k % 5] - 1.0;
                got[k].to_bits() == want.to_bits() || got[k].is_nan() && want.is_nan()
            }));
        }
    }
}

#[test]
fn a_gather_out_of_bounds_names_the_slice_kernel_and_vp() {
    let s = Space::new_1d(40).unwrap();
    let i = Multi::from_fn(&s, |k| if k == 37 { 10 } else { 0 });
    let table = [0.0_f32; 10];
    let e = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| lookup(&s, &i, &table)))
        .expect_err("out of bounds");
    let msg = e.downcast_ref::<String>().unwrap();
    assert_eq!(msg, "index 10 out of bounds of `t` in kernel `lookup` (length 10) at VP 37");
    // Masked off, the same index reads nothing.
    let w = Multi::from_fn(&s, |k| if k == 37 { -3 } else { 0 });
    assert_eq!(lookup_masked(&s, &w, &table).get(37), Some(-1.0));
}

#[test]
fn histograms_count_like_a_scalar_loop() {
    let mut rng = Rng::new(12);
    for &n in SIZES {
        for bins in [1, 16, 1024, 5000] {
            let v: Vec<i32> = (0..n)
                .map(|_| {
                    if rng.bool(0.1) {
                        -1
                    } else {
                        (rng.below(bins as u64) as i32).min(rng.below(3) as i32 * bins as i32)
                    }
                })
                .map(|x| x.min(bins as i32 - 1))
                .collect();
            let mut want = vec![7_u32; bins];
            for &x in &v {
                if x >= 0 {
                    want[x as usize] += 1;
                }
            }
            for s in spaces(n) {
                let m = Multi::from_slice(&s, &v).unwrap();
                let mut h = vec![7_u32; bins];
                histogram_masked(&s, &m, &mut h);
                assert_eq!(h, want, "n {n} bins {bins}");
                if v.iter().all(|&x| x >= 0) {
                    let mut h = vec![7_u32; bins];
                    histogram(&s, &m, &mut h);
                    assert_eq!(h, want);
                }
            }
        }
    }
}

#[test]
fn float_sends_combine_per_block_then_in_block_order() {
    let mut rng = Rng::new(13);
    for &n in SIZES {
        let len = 8;
        let idx: Vec<i32> = (0..n).map(|_| rng.below(len as u64) as i32).collect();
        let w: Vec<f32> = (0..n).map(|_| rng.f32_any()).collect();
        let init: Vec<f32> = (0..len).map(|_| rng.f32_any()).collect();
        // The documented order, by hand.
        let mut want = init.clone();
        let mut want_top = vec![f32::NEG_INFINITY; len];
        for b in 0..n.div_ceil(BLOCK_VPS) {
            let mut part: Vec<Option<f32>> = vec![None; len];
            for k in b * BLOCK_VPS..((b + 1) * BLOCK_VPS).min(n) {
                let e = &mut part[idx[k] as usize];
                *e = Some(e.map_or(w[k], |p| p + w[k]));
                let t = &mut want_top[7 - idx[k] as usize];
                // IEEE maximum: NaN wins, -0 < +0.
                if !t.is_nan() && (w[k].is_nan() || w[k] > *t || (w[k] == *t && t.is_sign_negative())) {
                    *t = w[k];
                }
            }
            for (o, p) in want.iter_mut().zip(part) {
                if let Some(p) = p {
                    *o += p;
                }
            }
        }
        let mut scat = vec![0.0_f32; len];
        let mut last = vec![None; len];
        for k in 0..n {
            last[idx[k] as usize] = Some(w[k]);
        }
        for s in spaces(n) {
            let (i, x) = (Multi::from_slice(&s, &idx).unwrap(), Multi::from_slice(&s, &w).unwrap());
            let mut acc = init.clone();
            let mut top = vec![f32::NEG_INFINITY; len];
            weighted(&s, &i, &x, &mut acc, &mut top);
            assert!(acc.iter().zip(&want).all(|(a, b)| same_f32(*a, *b)), "n {n}: {acc:?} vs {want:?}");
            assert!(top.iter().zip(&want_top).all(|(a, b)| same_f32(*a, *b)), "n {n}");
            scatter(&s, &i, &x, &mut scat);
            for e in 0..len {
                if let Some(l) = last[e] {
                    assert!(same_f32(scat[e], l), "the highest VP's value wins");
                }
            }
        }
    }
}

#[test]
fn a_vp_sends_once_per_iteration_of_its_loop() {
    for &n in SIZES {
        let counts: Vec<i32> = (0..n).map(|k| (k * 7 % 11) as i32).collect();
        let mut want = vec![0; 11];
        for &c in &counts {
            for k in 0..c {
                want[k as usize] += 1;
            }
        }
        for s in spaces(n) {
            let c = Multi::from_slice(&s, &counts).unwrap();
            let mut h = vec![0; 11];
            steps(&s, &c, &mut h);
            assert_eq!(h, want);
        }
    }
}

#[test]
fn a_read_after_a_send_sees_what_arrived() {
    let s = Space::new_1d(100).unwrap();
    let v = Multi::from_fn(&s, |k| (k % 4) as i32);
    let mut h = vec![1_u32; 4];
    assert_eq!(count_then_read(&s, &v, &mut h), 26);
    assert_eq!(h, vec![26; 4]);
}

#[test]
fn router_reads_fetch_other_vps_values() {
    let mut rng = Rng::new(14);
    for &n in SIZES {
        let xs: Vec<f32> = (0..n).map(|_| rng.f32_any()).collect();
        let ds: Vec<i32> = (0..n).map(|_| rng.below(2 * n as u64 + 1) as i32 - n as i32).collect();
        for s in spaces(n) {
            let x = Multi::from_slice(&s, &xs).unwrap();
            let r = reverse(&s, &x).to_vec();
            assert!((0..n).all(|k| same_f32(r[k], xs[n - 1 - k])));
            let d = Multi::from_slice(&s, &ds).unwrap();
            let (filled, wrapped) = by_offset(&s, &x, &d);
            let (filled, wrapped) = (filled.to_vec(), wrapped.to_vec());
            for k in 0..n {
                let at = k as i64 + i64::from(ds[k]);
                let want = if (0..n as i64).contains(&at) { xs[at as usize] } else { -1.0 };
                assert!(same_f32(filled[k], want), "n {n} VP {k} d {}", ds[k]);
                let back = (k as i64 - i64::from(ds[k])).rem_euclid(n as i64) as usize;
                assert!(same_f32(wrapped[k], xs[back]), "n {n} VP {k} d {}", ds[k]);
            }
            let g: Vec<i32> = (0..n).map(|k| (k * 5 % (n + 3)) as i32 - 1).collect();
            let gm = Multi::from_slice(&s, &g).unwrap();
            let got = gather_own(&s, &gm).to_vec();
            for k in 0..n {
                let j = g[k];
                let want = if j >= 0 && (j as usize) < n { 2 * g[j as usize] } else { -5 };
                assert_eq!(got[k], want, "n {n} VP {k}");
            }
        }
    }
    for (w, h) in [(1, 1), (5, 5), (17, 17), (33, 20), (20, 33)] {
        let s = Space::new_2d(w, h).unwrap();
        let x = Multi::from_fn(&s, |k| k as f32);
        let t = transpose(&s, &x).to_vec();
        for y in 0..h {
            for xx in 0..w {
                // VP (xx, y) reads (y, xx): inside when y < w and xx < h.
                let want = if y < w && xx < h { (y + w * xx) as f32 } else { -1.0 };
                assert_eq!(t[xx + w * y], want, "{w} x {h} at ({xx}, {y})");
            }
        }
    }
}

multic::kernel! {
    /// Scans in the language: inclusive along rows, exclusive along columns, of an expression.
    fn scans(x: multi f32, k: multi i32) -> (multi f32, multi i32, multi f32) {
        let run = (+= x scan);
        let before = (+= k * 2 scan exclusive along 1);
        let top = (>?= x + 1.0 scan along 1);
        (run, before, top)
    }
    /// A scan's result used in the same kernel's later pass: stream compaction's slots.
    fn compact_slots(keep: multi bool, out: uni &mut [i32]) {
        let one = select(keep, 1, 0);
        let slot = (+= one scan exclusive);
        if keep {
            out[slot] = pcoord(0);
        }
    }
}

#[test]
fn scans_in_the_language_match_running_loops() {
    let mut rng = Rng::new(15);
    for (w, h) in [(1, 1), (5, 3), (17, 4), (1030, 2)] {
        let n = w * h;
        let xs: Vec<f32> = (0..n).map(|_| (rng.below(2000) as f32 - 1000.0) / 8.0).collect();
        let ks: Vec<i32> = (0..n).map(|_| rng.i32_any()).collect();
        for t in [1, 2] {
            let s = Space::new_2d(w, h).unwrap().with_threads(t).unwrap();
            let (x, k) = (Multi::from_slice(&s, &xs).unwrap(), Multi::from_slice(&s, &ks).unwrap());
            let (run, before, top) = scans(&s, &x, &k);
            let (run, before, top) = (run.to_vec(), before.to_vec(), top.to_vec());
            for y in 0..h {
                // Eighths of integers below 1000: every partial sum is exact, so any order agrees.
                let mut acc = 0.0_f32;
                for xx in 0..w {
                    acc += xs[y * w + xx];
                    assert_eq!(run[y * w + xx], acc, "{w} x {h} row {y} at {xx}");
                }
            }
            for xx in 0..w {
                let (mut acc, mut m) = (0_i32, f32::NEG_INFINITY);
                for y in 0..h {
                    assert_eq!(before[y * w + xx], acc, "{w} x {h} column {xx} at {y}");
                    acc = acc.wrapping_add(ks[y * w + xx].wrapping_mul(2));
                    m = m.max(xs[y * w + xx] + 1.0);
                    assert_eq!(top[y * w + xx], m);
                }
            }
        }
    }
    for n in [1, 17, 1000, 3000] {
        let keep: Vec<bool> = (0..n).map(|_| rng.bool(0.3)).collect();
        let want: Vec<i32> = (0..n as i32).filter(|&k| keep[k as usize]).collect();
        for t in [1, 2] {
            let s = Space::new_1d(n).unwrap().with_threads(t).unwrap();
            let m = Multi::from_slice(&s, &keep).unwrap();
            let mut out = vec![-1; want.len()];
            compact_slots(&s, &m, &mut out);
            assert_eq!(out, want, "n {n}");
        }
    }
}

multic::kernel! {
    /// Each VP adds its weight into the VP its index names (C*'s send with combining).
    fn spread(i: multi i32, w: multi i32, acc: mut multi i32) {
        [i]acc += w;
    }
    /// How many VPs name each VP, read back in the same kernel (the pass ends between).
    fn named_by(i: multi i32) -> multi i32 {
        let c: multi i32 = 0;
        [i]c += 1;
        c * 10
    }
    /// A transpose by sends into a square grid.
    fn transpose_send(x: multi f32, t: mut multi f32) {
        [pcoord(1)][pcoord(0)]t = x;
    }
    /// Only some VPs send; the largest value meeting at a VP stays.
    fn masked_max(i: multi i32, w: multi f32, best: mut multi f32) {
        if w > 0.0 {
            [.+i]best >?= w;
        }
    }
}

#[test]
fn sends_into_multi_values_land_at_the_named_vps() {
    let mut rng = Rng::new(16);
    for &n in SIZES {
        let idx: Vec<i32> = (0..n).map(|_| rng.below(n as u64) as i32).collect();
        let w: Vec<i32> = (0..n).map(|_| rng.i32_any()).collect();
        let mut want = vec![5_i32; n];
        let mut named = vec![0_i32; n];
        for k in 0..n {
            want[idx[k] as usize] = want[idx[k] as usize].wrapping_add(w[k]);
            named[idx[k] as usize] += 10;
        }
        let off: Vec<i32> = (0..n).map(|k| idx[k] - k as i32).collect();
        let wf: Vec<f32> = (0..n).map(|_| rng.below(200) as f32 - 100.0).collect();
        let mut best = vec![-1000.0_f32; n];
        for k in 0..n {
            if wf[k] > 0.0 {
                let e = &mut best[(k as i32 + off[k]) as usize];
                *e = e.max(wf[k]);
            }
        }
        for s in spaces(n) {
            let (i, wm) = (Multi::from_slice(&s, &idx).unwrap(), Multi::from_slice(&s, &w).unwrap());
            let mut acc = Multi::splat(&s, 5_i32);
            spread(&s, &i, &wm, &mut acc);
            assert_eq!(acc.to_vec(), want, "n {n}");
            assert_eq!(named_by(&s, &i).to_vec(), named, "n {n}");
            let (o, wfm) = (Multi::from_slice(&s, &off).unwrap(), Multi::from_slice(&s, &wf).unwrap());
            let mut b = Multi::splat(&s, -1000.0_f32);
            masked_max(&s, &o, &wfm, &mut b);
            assert_eq!(b.to_vec(), best, "n {n}");
        }
    }
    for side in [1, 5, 17, 40] {
        let s = Space::new_2d(side, side).unwrap();
        let x = Multi::from_fn(&s, |k| k as f32);
        let mut t = Multi::splat(&s, 0.0_f32);
        transpose_send(&s, &x, &mut t);
        let t = t.to_vec();
        for y in 0..side {
            for xx in 0..side {
                assert_eq!(t[xx + side * y], (y + side * xx) as f32);
            }
        }
    }
}

#[test]
fn a_send_outside_the_space_names_the_value_and_vp() {
    let s = Space::new_1d(30).unwrap();
    let i = Multi::from_fn(&s, |k| if k == 21 { 30 } else { 0 });
    let w = Multi::splat(&s, 1);
    let mut acc = Multi::splat(&s, 0);
    let e = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| spread(&s, &i, &w, &mut acc)))
        .expect_err("outside");
    assert_eq!(
        e.downcast_ref::<String>().unwrap(),
        "a send to `acc` in kernel `spread` at coordinates [30], outside the space [30], from VP 21"
    );
    assert_eq!(acc.to_vec(), vec![0; 30], "nothing was sent");
}

multic::kernel! {
    /// Uni values, one per iteration of a uni loop: a short target counts them per block (and
    /// flushes its counters when the value changes), a long one sends them.
    fn uni_sends(v: multi i32, reps: uni i32, add: uni &mut [i32], mul: uni &mut [i32],
                 max: uni &mut [i32], min: uni &mut [i32], or: uni &mut [u32], xor: uni &mut [u32]) {
        for k in 0..reps {
            if v >= 0 {
                add[v] += k - 3;
                mul[v] *= k + 2;
                max[v] >?= k * 7 % 5;
                min[v] <?= 5 - k;
                or[v] |= (k * 5) as u32;
                xor[v] ^= (k + 1) as u32;
            }
        }
    }
    /// More sends of one value to one element per block than a byte counts.
    fn many_sends(v: multi i32, reps: uni i32, h: uni &mut [u32]) {
        for k in 0..reps {
            h[v] += 1;
        }
    }
    /// Uni and multi values into one target in one pass.
    fn mixed_sends(v: multi i32, w: multi i32, h: uni &mut [i32]) {
        h[v] += 2;
        h[(v + 1) & 3] += w;
        h[v] += 1;
    }
    fn flag_sends(v: multi i32, seen: uni &mut [bool], odd: uni &mut [bool], all: uni &mut [bool]) {
        seen[v] |= true;
        odd[v] ^= true;
        all[v] &= v != 2;
    }
}

#[test]
fn uni_sends_combine_like_a_scalar_loop() {
    let mut rng = Rng::new(16);
    for &n in SIZES {
        for bins in [1, 4, 16, 17, 40] {
            let v: Vec<i32> =
                (0..n).map(|_| if rng.bool(0.1) { -1 } else { rng.below(bins as u64) as i32 }).collect();
            let reps = 1 + rng.below(6) as i32;
            let init = |k: usize| k as i32 * 3 - 7;
            let (mut add, mut mul, mut max, mut min) = (
                (0..bins).map(init).collect::<Vec<_>>(),
                (0..bins).map(|k| init(k) | 1).collect::<Vec<_>>(),
                (0..bins).map(init).collect::<Vec<_>>(),
                (0..bins).map(init).collect::<Vec<_>>(),
            );
            let (mut or, mut xor) =
                ((0..bins as u32).collect::<Vec<_>>(), (0..bins as u32).collect::<Vec<_>>());
            let start = (add.clone(), mul.clone(), max.clone(), min.clone(), or.clone(), xor.clone());
            for k in 0..reps {
                for &x in &v {
                    if x >= 0 {
                        let e = x as usize;
                        add[e] = add[e].wrapping_add(k - 3);
                        mul[e] = mul[e].wrapping_mul(k + 2);
                        max[e] = max[e].max(k * 7 % 5);
                        min[e] = min[e].min(5 - k);
                        or[e] |= (k * 5) as u32;
                        xor[e] ^= (k + 1) as u32;
                    }
                }
            }
            for s in spaces(n) {
                let m = Multi::from_slice(&s, &v).unwrap();
                let (mut a, mut mu, mut ma, mut mi, mut o, mut x) = start.clone();
                uni_sends(&s, &m, reps, &mut a, &mut mu, &mut ma, &mut mi, &mut o, &mut x);
                let what = format!("n {n} bins {bins} reps {reps} threads {}", s.threads());
                assert_eq!(
                    (a, mu, ma, mi, o, x),
                    (add.clone(), mul.clone(), max.clone(), min.clone(), or.clone(), xor.clone()),
                    "{what}"
                );
            }
        }
    }
}

#[test]
fn counted_sends_do_not_overflow_their_counters() {
    // 300 sends per VP to one element: 300 in a lane's counter for one block, more than a
    // byte holds, unless the counters are flushed in time.
    for &n in &[16, 1000, 4099] {
        let v: Vec<i32> = (0..n).map(|k| (k % 3 == 0) as i32).collect();
        let mut want = vec![0_u32; 2];
        for &x in &v {
            want[x as usize] += 300;
        }
        for s in spaces(n) {
            let m = Multi::from_slice(&s, &v).unwrap();
            let mut h = vec![0_u32; 2];
            many_sends(&s, &m, 300, &mut h);
            assert_eq!(h, want, "n {n}");
        }
    }
}

#[test]
fn uni_and_multi_sends_meet_in_one_target() {
    let mut rng = Rng::new(17);
    for &n in SIZES {
        let v: Vec<i32> = (0..n).map(|_| rng.below(4) as i32).collect();
        let w: Vec<i32> = (0..n).map(|_| rng.i32_any()).collect();
        let mut want = vec![5_i32; 4];
        for k in 0..n {
            want[v[k] as usize] = want[v[k] as usize].wrapping_add(3);
            want[(v[k] as usize + 1) % 4] = want[(v[k] as usize + 1) % 4].wrapping_add(w[k]);
        }
        let mut seen = vec![false; 4];
        let mut odd = vec![false; 4];
        let mut all = vec![true; 4];
        for &x in &v {
            seen[x as usize] = true;
            odd[x as usize] ^= true;
            all[x as usize] &= x != 2;
        }
        for s in spaces(n) {
            let (mv, mw) = (Multi::from_slice(&s, &v).unwrap(), Multi::from_slice(&s, &w).unwrap());
            let mut h = vec![5_i32; 4];
            mixed_sends(&s, &mv, &mw, &mut h);
            assert_eq!(h, want, "n {n}");
            let (mut a, mut b, mut c) = (vec![false; 4], vec![false; 4], vec![true; 4]);
            flag_sends(&s, &mv, &mut a, &mut b, &mut c);
            assert_eq!((a, b, c), (seen.clone(), odd.clone(), all.clone()), "n {n}");
        }
    }
}
