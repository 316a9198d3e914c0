//! The kernel language against hand-written scalar versions, continued: multi arrays (a sort, a
//! stack machine with masked writes, one whose stack pointer moves), locals of blocks, and f64
//! vectors, on awkward space shapes, random inputs and masks, on one and two threads.

mod common;

use common::{Rng, assert_same, random_f32, same_f32, spaces};
use multic::Multi;

multic::kernel! {
    /// The same in f64: `vec3` of f64 components is a DVec3; DVec3 in and out of memory.
    fn dvectors(x: multi f64, p: multi DVec3, c: uni DVec3) -> (multi f64, multi DVec3) {
        let v = vec3(x, p.y, 1.0);
        let n = normalize(v - c);
        let w = cross(n, dvec3(0.0, 0.0, 1.0)) * 2.0 + c;
        let s = if dot(n, c) > 0.0 { length(w) } else { -w.x };
        (s + n.y, select(x > 0.0, w, -p) / 2.0)
    }

    /// Multi arrays: four values per VP, put in order by compare-and-swap under masks (uni
    /// indices from the loops), then one of them read at a uni index.
    fn kth(x: multi f32, y: multi f32, k: uni usize) -> multi f32 {
        let a = [0.0; 4];
        a[0] = x;
        a[1] = y;
        a[2] = x * y;
        a[3] = x - y;
        for i in 1..4 {
            for j in 0..i {
                let lo = a[j];
                let hi = a[i];
                if hi < lo {
                    a[j] = hi;
                    a[i] = lo;
                }
            }
        }
        a[k]
    }

    /// A stack machine per VP over a uni program whose slots are fixed in advance: pushes,
    /// `+=` and `>?=` of the top two, and a masked negation; an integer array alongside.
    fn stack_eval(x: multi f32, m: multi bool, prog: uni &[Op]) -> (multi f32, multi i32) {
        let st = [0.0; 8];
        let hits = [0; 8];
        for p in 0..prog.len() {
            let op = prog[p];
            if op.kind == 0 {
                st[op.slot] = x * op.c;
            } else if op.kind == 1 {
                st[op.slot] += st[op.slot + 1];
            } else if op.kind == 2 {
                st[op.slot] >?= st[op.slot + 1];
            } else if m && x > op.c {
                st[op.slot] = -st[op.slot];
                hits[op.slot] += 1;
            }
        }
        (st[0], hits[0] + hits[1] * 10)
    }

    /// Variables declared inside masked blocks and loops, assigned at their own level (no
    /// select needed), in nested `if`s (a select), and after a `continue` took lanes out.
    fn block_locals(x: multi f32, m: multi bool, n: uni i32) -> multi f32 {
        let out = 0.0;
        if m {
            let y = x;
            y = y + 1.0;
            if x > 0.5 { y = -y; }
            let a = [y; 2];
            a[1] = a[0] * 3.0;
            if x < -0.5 { a[0] = 0.25; }
            out = a[0] + a[1];
        }
        let i: multi i32 = 0;
        while i < n {
            i += 1;
            let acc = x * (i as f32);
            if acc > 1.0 { continue; }
            acc = acc + 0.5;
            out = out + acc;
        }
        out
    }

    /// Loop variables of literal ranges converted with `as` (they once kept the literal's
    /// adaptable type and were spliced unconverted), negative bounds included.
    fn literal_loops(x: multi f32) -> multi f32 {
        let acc: multi f32 = 0.0;
        for k in 0..16 {
            acc = acc + x * (k as f32);
        }
        for j in -3..3 {
            acc = acc - (j as f32) * 0.5 + ((j * 2) as f32);
        }
        acc
    }

    /// `continue` under multi `if`s inside uni loops, as in ISPC: the lanes taking it sit out
    /// the rest of that iteration, then rejoin; uni code after it still runs every iteration.
    fn masked_continue(x: multi f32, n: uni usize) -> (multi f32, multi i32) {
        let acc: multi f32 = 0.0;
        let seen: multi i32 = 0;
        let iters = 0;
        for k in 0..n {
            let v = x * (k as f32);
            if v > 1.0 {
                if x > 0.75 {
                    continue;
                }
                acc = acc - 0.25;
            }
            acc = acc + v;
            let j: uni i32 = 0;
            while j < 2 {
                j += 1;
                if acc > 4.0 * (j as f32) {
                    continue;
                }
                seen += 1;
            }
            iters += 1;
        }
        (acc, seen + iters)
    }

    /// Host loops whose uni counter the loop itself moves, around passes that shift what they
    /// assign: a Hillis-Steele prefix sum (the offset doubling each round) and Jacobi steps.
    fn prefix_sum(x: mut multi f32) {
        let d: uni usize = 1;
        while d < extent(0) {
            x = x + [.-d](x else 0.0);
            d = d * 2;
        }
    }

    fn jacobi_steps(t: mut multi f32, steps: uni usize) {
        let s: uni usize = 0;
        while s < steps {
            t = 0.5 * ([.-1](t else 0.0) + [.+1](t else 0.0));
            s += 1;
        }
    }

    /// The stack machine written naturally: a uni stack pointer that the uni loop moves (it
    /// lives in the pass, every chunk computing it alike), and uni code reading it after.
    fn stack_sp(x: multi f32, prog: uni &[Op]) -> (multi f32, multi f32) {
        let st = [0.0; 8];
        let sp = 0;
        for p in 0..prog.len() {
            let op = prog[p];
            if op.kind == 0 {
                st[sp] = x * op.c;
                sp += 1;
            } else if op.kind == 1 {
                sp -= 1;
                st[sp - 1] += st[sp];
            } else {
                sp -= 1;
                st[sp - 1] >?= st[sp];
            }
        }
        let depth = sp * 10;
        (st[0], (depth as f32) + x)
    }
}

/// An instruction of `stack_eval`: 0 pushes `x * c` into `slot`, 1 and 2 fold `slot + 1` into
/// `slot` (sum, max), 3 negates `slot` where `m && x > c`.
#[derive(Clone, Copy)]
struct Op {
    kind: i32,
    slot: usize,
    c: f32,
}

#[test]
fn multi_arrays_match_scalar() {
    let mut rng = Rng::new(11);
    let op = |kind, slot, c| Op { kind, slot, c };
    // (x*1.5 + x*-2) max x*0.25, negated where m && x > 0.1, then x*3 added; slot 1 negated too.
    let prog = [
        op(0, 0, 1.5),
        op(0, 1, -2.0),
        op(1, 0, 0.0),
        op(0, 1, 0.25),
        op(2, 0, 0.0),
        op(3, 0, 0.1),
        op(0, 1, 3.0),
        op(3, 1, -0.5),
        op(1, 0, 0.0),
    ];
    // Every one of the 8 slots: pushes into 0..8, negations deep in the stack under the mask,
    // then folds from slot 6 down to 0, sums and maxima alternating.
    let mut deep: Vec<Op> = (0..8).map(|k| op(0, k, (k as f32 - 3.5) * 0.5)).collect();
    deep.extend([op(3, 5, -1.0), op(3, 7, 0.3), op(3, 1, 0.0)]);
    deep.extend((0..7).rev().map(|k| op(if k % 2 == 0 { 1 } else { 2 }, k, 0.0)));
    for s in spaces() {
        let x = random_f32(&s, &mut rng, -2.0, 2.0);
        let y = random_f32(&s, &mut rng, -2.0, 2.0);
        let m = Multi::from_fn(&s, |_| rng.unit() < 0.5);
        let (xs, ys, ms) = (x.to_vec(), y.to_vec(), m.to_vec());
        for k in 0..4 {
            let got = kth(&s, &x, &y, k).to_vec();
            let want: Vec<f32> = xs
                .iter()
                .zip(&ys)
                .map(|(&x, &y)| {
                    let mut a = [x, y, x * y, x - y];
                    a.sort_by(f32::total_cmp);
                    a[k]
                })
                .collect();
            assert_same(&got, &want, "kth");
        }
        for prog in [&prog[..], &deep[..]] {
            let (got, got_hits) = stack_eval(&s, &x, &m, prog);
            let (got, got_hits) = (got.to_vec(), got_hits.to_vec());
            for (i, (&x, &m)) in xs.iter().zip(&ms).enumerate() {
                let (mut st, mut hits) = ([0.0_f32; 8], [0_i32; 8]);
                for o in prog {
                    match o.kind {
                        0 => st[o.slot] = x * o.c,
                        1 => st[o.slot] += st[o.slot + 1],
                        2 => st[o.slot] = st[o.slot].max(st[o.slot + 1]),
                        _ if m && x > o.c => {
                            st[o.slot] = -st[o.slot];
                            hits[o.slot] += 1;
                        }
                        _ => {}
                    }
                }
                assert!(same_f32(got[i], st[0]), "stack_eval VP {i}: {} vs {}", got[i], st[0]);
                assert_eq!(got_hits[i], hits[0] + hits[1] * 10, "hits VP {i}");
            }
        }
    }
}

#[test]
fn block_locals_match_scalar() {
    let mut rng = Rng::new(12);
    for s in spaces() {
        let x = random_f32(&s, &mut rng, -2.0, 2.0);
        let m = Multi::from_fn(&s, |_| rng.unit() < 0.5);
        let got = block_locals(&s, &x, &m, 4).to_vec();
        let want: Vec<f32> = x
            .to_vec()
            .iter()
            .zip(m.to_vec())
            .map(|(&x, m)| {
                let mut out = 0.0_f32;
                if m {
                    let mut y = x + 1.0;
                    if x > 0.5 {
                        y = -y;
                    }
                    let mut a = [y, y * 3.0];
                    if x < -0.5 {
                        a[0] = 0.25;
                    }
                    out = a[0] + a[1];
                }
                for i in 1..=4 {
                    let acc = x * i as f32;
                    if acc > 1.0 {
                        continue;
                    }
                    out += acc + 0.5;
                }
                out
            })
            .collect();
        assert_same(&got, &want, "block_locals");
    }
}

#[test]
fn literal_range_loops_convert_their_variables() {
    let mut rng = Rng::new(14);
    for s in spaces() {
        let x = random_f32(&s, &mut rng, -2.0, 2.0);
        let want: Vec<f32> = x
            .to_vec()
            .iter()
            .map(|&x| {
                let mut acc = 0.0_f32;
                for k in 0..16 {
                    acc += x * k as f32;
                }
                for j in -3i32..3 {
                    acc = acc - j as f32 * 0.5 + (j * 2) as f32;
                }
                acc
            })
            .collect();
        assert_same(&literal_loops(&s, &x).to_vec(), &want, "literal_loops");
    }
}

#[test]
fn masked_continue_in_uni_loops_matches_scalar() {
    let mut rng = Rng::new(15);
    for s in spaces() {
        let x = random_f32(&s, &mut rng, -1.0, 1.5);
        for n in [0usize, 1, 5] {
            let (got, got_seen) = masked_continue(&s, &x, n);
            let (mut want, mut want_seen) = (Vec::new(), Vec::new());
            for &x in &x.to_vec() {
                let (mut acc, mut seen, mut iters) = (0.0_f32, 0i32, 0i32);
                for k in 0..n {
                    let v = x * k as f32;
                    iters += 1;
                    if v > 1.0 {
                        if x > 0.75 {
                            continue;
                        }
                        acc -= 0.25;
                    }
                    acc += v;
                    for j in 1..=2 {
                        if acc > 4.0 * j as f32 {
                            continue;
                        }
                        seen += 1;
                    }
                }
                want.push(acc);
                want_seen.push(seen + iters);
            }
            assert_same(&got.to_vec(), &want, "masked_continue acc");
            assert_eq!(got_seen.to_vec(), want_seen, "masked_continue seen, n = {n}");
        }
    }
}

#[test]
fn host_loops_carrying_uni_counters_match_scalar() {
    let mut rng = Rng::new(16);
    for n in [1usize, 5, 16, 17, 37, 1000, 4099] {
        for threads in [1, 2] {
            let s = multic::Space::new_1d(n).unwrap().with_threads(threads).unwrap();
            // Small integers: every partial sum is exact, in any order.
            let v: Vec<f32> = (0..n).map(|_| (rng.unit() * 8.0).floor() as f32).collect();
            let mut x = Multi::from_slice(&s, &v).unwrap();
            prefix_sum(&s, &mut x);
            let want: Vec<f32> = v
                .iter()
                .scan(0.0, |acc, &a| {
                    *acc += a;
                    Some(*acc)
                })
                .collect();
            assert_eq!(x.to_vec(), want, "prefix sum, n = {n}, {threads} threads");
            let mut t = Multi::from_slice(&s, &v).unwrap();
            jacobi_steps(&s, &mut t, 5);
            let mut w = v.clone();
            for _ in 0..5 {
                let o = w.clone();
                for i in 0..n {
                    let l = if i > 0 { o[i - 1] } else { 0.0 };
                    let r = if i + 1 < n { o[i + 1] } else { 0.0 };
                    w[i] = 0.5 * (l + r);
                }
            }
            assert_same(&t.to_vec(), &w, "jacobi steps");
        }
    }
}

#[test]
fn f64_vectors_match_scalar() {
    use glam::DVec3;
    let mut rng = Rng::new(13);
    let c = DVec3::new(0.3, -0.2, 0.9);
    for s in spaces() {
        let x = Multi::from_fn(&s, |_| rng.unit() * 2.0 - 1.0);
        let p = Multi::from_fn(&s, |_| DVec3::new(rng.unit(), rng.unit() * 2.0 - 1.0, rng.unit()));
        let (got, got_w) = dvectors(&s, &x, &p, c);
        let dot = |a: DVec3, b: DVec3| a.x.mul_add(b.x, a.y.mul_add(b.y, a.z * b.z));
        for (i, (&x, &p)) in x.to_vec().iter().zip(&p.to_vec()).enumerate() {
            // The lanes' dot is two fused multiply-adds, length its square root, normalise a
            // multiplication by the correctly rounded reciprocal: the same here, bit for bit.
            let d = DVec3::new(x, p.y, 1.0) - c;
            let n = d * (1.0 / dot(d, d).sqrt());
            let w = n.cross(DVec3::Z) * 2.0 + c;
            let sv = if dot(n, c) > 0.0 { dot(w, w).sqrt() } else { -w.x };
            assert_eq!(got.get(i).unwrap().to_bits(), (sv + n.y).to_bits(), "VP {i}");
            let want_w = if x > 0.0 { w } else { -p } / 2.0;
            assert_eq!(got_w.get(i).unwrap(), want_w, "VP {i}");
        }
    }
}

#[test]
fn pass_local_uni_variables_match_scalar() {
    let mut rng = Rng::new(14);
    let op = |kind, c| Op { kind, slot: 0, c };
    // (1.5x + -2x) max 0.25x, then 3x left on the stack: depth 2.
    let prog = [op(0, 1.5), op(0, -2.0), op(1, 0.0), op(0, 0.25), op(2, 0.0), op(0, 3.0)];
    for s in spaces() {
        let x = random_f32(&s, &mut rng, -2.0, 2.0);
        let (got, got_depth) = stack_sp(&s, &x, &prog);
        let want: Vec<f32> = x.to_vec().iter().map(|&x| (1.5 * x + -2.0 * x).max(0.25 * x)).collect();
        assert_same(&got.to_vec(), &want, "stack_sp");
        let want_depth: Vec<f32> = x.to_vec().iter().map(|&x| 20.0 + x).collect();
        assert_same(&got_depth.to_vec(), &want_depth, "stack_sp depth");
    }
}

multic::kernel! {
    /// A per-VP stack: each VP pushes its own number of values (a multi stack pointer), then pops
    /// them all, weighting each by its depth; the pushes and pops are a scatter and a gather of
    /// the array's lanes.
    fn per_vp_stack(n: multi i32, x: multi f32) -> (multi f32, multi f32) {
        let st = [0.0; 8];
        let sp = 0;
        for k in 0..8 {
            if k < n {
                st[sp] = x + (k as f32);
                sp += 1;
            }
        }
        let acc = 0.0;
        let top = -1.0;
        if sp > 0 {
            top = st[sp - 1];
        }
        while sp > 0 {
            sp -= 1;
            acc = acc * 0.5 + st[sp];
        }
        (acc, top)
    }
    /// A per-VP index into i32, bool and f64 arrays, read and updated in place (`+=`, `|=`)
    /// under a mask.
    fn per_vp_bins(v: multi i32, w: multi f64) -> (multi i32, multi bool, multi f64) {
        let c = [0; 4];
        let seen = [false; 4];
        let s = [0.0f64; 4];
        for k in 0..3 {
            let b = (v + k) & 3;
            if w > 0.0 {
                c[b] += k + 1;
                seen[b] |= true;
                s[b] += w;
            }
        }
        (c[v & 3] * 10 + c[3], seen[(v + 1) & 3], s[v & 3] - s[0])
    }
    fn out_of_bounds(i: multi i32) -> multi f32 {
        let a = [1.0; 3];
        a[i]
    }
}

#[test]
fn per_vp_indices_into_multi_arrays_match_scalar() {
    let mut rng = Rng::new(23);
    for s in spaces() {
        let len = s.len();
        let n: Vec<i32> = (0..len).map(|_| rng.below(9) as i32).collect();
        let x: Vec<f32> = (0..len).map(|_| rng.below(100) as f32 * 0.25).collect();
        let v: Vec<i32> = (0..len).map(|_| rng.below(1000) as i32 - 500).collect();
        let w: Vec<f64> = (0..len).map(|_| rng.below(7) as f64 - 3.0).collect();
        let (mn, mx) = (Multi::from_slice(&s, &n).unwrap(), Multi::from_slice(&s, &x).unwrap());
        let (mv, mw) = (Multi::from_slice(&s, &v).unwrap(), Multi::from_slice(&s, &w).unwrap());
        let (acc, top) = per_vp_stack(&s, &mn, &mx);
        let (c, seen, sum) = per_vp_bins(&s, &mv, &mw);
        for k in 0..len {
            // The stack, by hand.
            let mut st = Vec::new();
            for j in 0..n[k].min(8) {
                st.push(x[k] + j as f32);
            }
            let want_top = st.last().copied().unwrap_or(-1.0);
            let mut want_acc = 0.0_f32;
            while let Some(e) = st.pop() {
                want_acc = want_acc * 0.5 + e;
            }
            assert!(same_f32(acc.get(k).unwrap(), want_acc), "stack at {k}: n {}", n[k]);
            assert!(same_f32(top.get(k).unwrap(), want_top), "top at {k}");
            // The bins, by hand.
            let (mut cb, mut sb, mut fb) = ([0_i32; 4], [false; 4], [0.0_f64; 4]);
            for j in 0..3 {
                let b = ((v[k] + j) & 3) as usize;
                if w[k] > 0.0 {
                    cb[b] += j + 1;
                    sb[b] = true;
                    fb[b] += w[k];
                }
            }
            let at = (v[k] & 3) as usize;
            assert_eq!(c.get(k), Some(cb[at] * 10 + cb[3]), "counts at {k}");
            assert_eq!(seen.get(k), Some(sb[(at + 1) & 3]), "flags at {k}");
            assert_eq!(sum.get(k), Some(fb[at] - fb[0]), "sums at {k}");
        }
    }
}

#[test]
fn a_per_vp_index_out_of_bounds_names_the_array_and_vp() {
    let s = multic::Space::new_1d(40).unwrap();
    let i = Multi::from_fn(&s, |k| if k == 37 { 3 } else { (k % 3) as i32 });
    let err = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| out_of_bounds(&s, &i))).unwrap_err();
    let msg = err.downcast_ref::<String>().cloned().unwrap_or_default();
    assert_eq!(msg, "index 3 out of bounds of `a` in kernel `out_of_bounds` (length 3) at VP 37");
    let ok = Multi::from_fn(&s, |k| (k % 3) as i32);
    assert_eq!(out_of_bounds(&s, &ok).to_vec(), vec![1.0; 40]);
}
