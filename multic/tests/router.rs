//! The router's runtime ([`multic::router`]) against scalar references: gathers of every table
//! type under random masks, sends with every operation into short (dense) and long (logged)
//! slices, in the documented order, on 1 and 2 threads and awkward sizes; bounds panics.

mod common;

use common::{Rng, same_f32, same_f64};
use multic::router::{self, Add, And, Max, Min, Mul, Or, SendOp, Sends, Set, Table, Xor};
use multic::{BLOCK_VPS, Lane, Multi, Space, Vi32};

const SIZES: &[usize] = &[1, 5, 16, 17, 33, 1000, 2049, 5003];

/// Spaces of `n` VPs on 1 and 2 threads.
fn spaces(n: usize) -> Vec<Space> {
    let s = Space::new_1d(n).unwrap();
    vec![s.with_threads(1).unwrap(), s.with_threads(2).unwrap()]
}

/// Random indices into a table of `len` (and a mask) for `n` VPs; where the mask is off, the
/// index is often out of bounds, which must not matter.
fn indices(rng: &mut Rng, n: usize, len: usize) -> (Vec<i32>, Vec<bool>) {
    let mask = rng.mask(n);
    let idx = mask
        .iter()
        .map(|&m| {
            if m || rng.bool(0.5) {
                rng.below(len as u64) as i32
            } else {
                [-1, len as i32, i32::MIN, i32::MAX][rng.below(4) as usize]
            }
        })
        .collect();
    (idx, mask)
}

fn gather_all<T: Table>(s: &Space, table: &[T], idx: &[i32], mask: &[bool]) -> Vec<T>
where
    T::Lanes: multic::Outputs<Multi = Multi<T>>,
{
    let (i, m) = (Multi::from_slice(s, idx).unwrap(), Multi::from_slice(s, mask).unwrap());
    s.map(|c| {
        let active = c.load(&m) & c.active();
        T::gather(table, c.load(&i), active, c.vp_base(), "`t`")
    })
    .to_vec()
}

#[test]
fn gathers_match_scalar_indexing() {
    let mut rng = Rng::new(1);
    for &n in SIZES {
        for len in [1, 3, 64, 4097] {
            let (idx, mask) = indices(&mut rng, n, len);
            let f: Vec<f32> = (0..len).map(|_| rng.f32_any()).collect();
            let d: Vec<f64> = (0..len).map(|_| rng.f64_any()).collect();
            let i: Vec<i32> = (0..len).map(|_| rng.i32_any()).collect();
            let u: Vec<u32> = (0..len).map(|_| rng.u32_any()).collect();
            let v: Vec<multic::Vec3> = (0..len).map(|k| multic::Vec3::new(f[k], -f[k], k as f32)).collect();
            let dv: Vec<multic::DVec3> = (0..len).map(|k| multic::DVec3::new(d[k], 1.0, -d[k])).collect();
            for s in spaces(n) {
                let at = |k: usize| mask[k].then(|| idx[k] as usize);
                let gf = gather_all(&s, &f, &idx, &mask);
                let gd = gather_all(&s, &d, &idx, &mask);
                for k in 0..n {
                    let (ef, ed) = at(k).map_or((0.0, 0.0), |j| (f[j], d[j]));
                    assert!(same_f32(gf[k], ef) && same_f64(gd[k], ed), "n {n} len {len} VP {k}");
                }
                let want_i: Vec<i32> = (0..n).map(|k| at(k).map_or(0, |j| i[j])).collect();
                let want_u: Vec<u32> = (0..n).map(|k| at(k).map_or(0, |j| u[j])).collect();
                assert_eq!(gather_all(&s, &i, &idx, &mask), want_i);
                assert_eq!(gather_all(&s, &u, &idx, &mask), want_u);
                let gv = gather_all(&s, &v, &idx, &mask);
                let gdv = gather_all(&s, &dv, &idx, &mask);
                for k in 0..n {
                    let ev = at(k).map_or(multic::Vec3::ZERO, |j| v[j]);
                    let edv = at(k).map_or(multic::DVec3::ZERO, |j| dv[j]);
                    let same3 = same_f32(gv[k].x, ev.x) && same_f32(gv[k].y, ev.y) && same_f32(gv[k].z, ev.z);
                    let same3d =
                        same_f64(gdv[k].x, edv.x) && same_f64(gdv[k].y, edv.y) && same_f64(gdv[k].z, edv.z);
                    assert!(same3 && same3d, "n {n} len {len} VP {k}");
                }
            }
        }
    }
}

/// The panic message of `f`, which must panic.
fn panic_message(f: impl FnOnce()) -> String {
    let e = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).expect_err("expected a panic");
    e.downcast_ref::<String>().cloned().or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string())).unwrap()
}

#[test]
fn an_active_index_out_of_bounds_panics_with_where() {
    let table = [1.0_f32; 7];
    for (bad, at) in [(7, 3), (-1, 20), (i32::MAX, 0)] {
        let mut idx = vec![0; 21];
        idx[at] = bad;
        let mask = vec![true; 21];
        let s = Space::new_1d(21).unwrap();
        let msg = panic_message(|| {
            gather_all(&s, &table, &idx, &mask);
        });
        assert_eq!(msg, format!("index {bad} out of bounds of `t` (length 7) at VP {at}"));
        // The same index under an inactive lane reads nothing.
        let mut off = mask.clone();
        off[at] = false;
        assert_eq!(gather_all(&s, &table, &idx, &off)[at], 0.0);
    }
}

/// The documented order: per block, each element's values combined in VP order (each VP's
/// sends in its order), then into the element, blocks in order. `sends[k]` are VP `k`'s sends.
fn reference<T: multic::Elem, O: SendOp<T>>(init: &[T], sends: &[Vec<(usize, T)>]) -> Vec<T> {
    let mut out = init.to_vec();
    for block in sends.chunks(BLOCK_VPS) {
        let mut partial: Vec<Option<T>> = vec![None; init.len()];
        for vp in block {
            for &(i, v) in vp {
                partial[i] = Some(partial[i].map_or(v, |p| O::combine(p, v)));
            }
        }
        for (o, p) in out.iter_mut().zip(partial) {
            if let Some(p) = p {
                *o = O::combine(*o, p);
            }
        }
    }
    out
}

/// Sends `vals[k]` to `idx[k]` from every VP `k` where `mask[k]`, twice when `twice` (the second
/// time `second[k]` to element `idx[k] / 2`), through the runtime.
#[allow(clippy::too_many_arguments)]
fn send_all<T: router::SendElem, O: SendOp<T>>(
    s: &Space,
    target: &mut [T],
    idx: &[i32],
    vals: &[T],
    second: &[T],
    mask: &[bool],
    twice: bool,
) {
    let (i, m) = (Multi::from_slice(s, idx).unwrap(), Multi::from_slice(s, mask).unwrap());
    let (v, w) = (Multi::from_slice(s, vals).unwrap(), Multi::from_slice(s, second).unwrap());
    let _: ((), ()) = s.run(Sends::<T, O>::new(target, "`h`"), &(), |c, mut slot| {
        let active = c.load(&m) & c.active();
        let at = c.load(&i);
        slot.send(c, at, c.load(&v), active);
        if twice {
            let half = Vi32::from_fn(|l| at.to_array()[l] / 2);
            slot.send(c, half, c.load(&w), active);
        }
        ((), ())
    });
}

/// Every operation on one element type against [`reference`], on both threads counts, table
/// lengths either side of [`router::DENSE_MAX`], one and two sends per VP.
fn check_op<T, O>(rng: &mut Rng, draw: fn(&mut Rng) -> T, same: fn(T, T) -> bool, name: &str)
where
    T: router::SendElem,
    O: SendOp<T>,
{
    for &n in SIZES {
        for len in [
            1,
            3,
            16,
            router::LANE_PRIVATE_MAX,
            router::LANE_PRIVATE_MAX + 1,
            router::DENSE_MAX,
            router::DENSE_MAX + 1,
            5000,
        ] {
            for twice in [false, true] {
                let mask = rng.mask(n);
                // A few hot elements, so values meet.
                let hot = len.min(1 + rng.below(8) as usize);
                let idx: Vec<i32> = (0..n)
                    .map(|k| {
                        if !mask[k] && rng.bool(0.3) {
                            -7
                        } else if rng.bool(0.7) {
                            rng.below(hot as u64) as i32
                        } else {
                            rng.below(len as u64) as i32
                        }
                    })
                    .collect();
                let vals: Vec<T> = (0..n).map(|_| draw(rng)).collect();
                let second: Vec<T> = (0..n).map(|_| draw(rng)).collect();
                let init: Vec<T> = (0..len).map(|_| draw(rng)).collect();
                let sends: Vec<Vec<(usize, T)>> = (0..n)
                    .map(|k| {
                        let mut v = Vec::new();
                        if mask[k] {
                            v.push((idx[k] as usize, vals[k]));
                            if twice {
                                v.push((idx[k] as usize / 2, second[k]));
                            }
                        }
                        v
                    })
                    .collect();
                let want = reference::<T, O>(&init, &sends);
                for s in spaces(n) {
                    let mut got = init.clone();
                    send_all::<T, O>(&s, &mut got, &idx, &vals, &second, &mask, twice);
                    for (e, (g, w)) in got.iter().zip(&want).enumerate() {
                        assert!(
                            same(*g, *w),
                            "{name}: n {n} len {len} twice {twice} threads {}: element {e} is {g:?}, want {w:?}",
                            s.threads()
                        );
                    }
                }
            }
        }
    }
}

fn small_f32(rng: &mut Rng) -> f32 {
    // Magnitudes far apart, so the order of a sum shows.
    let v = rng.f32_any();
    if v.is_nan() && rng.bool(0.8) { 1.0 } else { v }
}
fn small_f64(rng: &mut Rng) -> f64 {
    let v = rng.f64_any();
    if v.is_nan() && rng.bool(0.8) { 1.0 } else { v }
}

#[test]
fn sends_into_floats_combine_in_the_documented_order() {
    let mut rng = Rng::new(2);
    check_op::<f32, Add>(&mut rng, small_f32, same_f32, "f32 +=");
    check_op::<f32, Mul>(&mut rng, small_f32, same_f32, "f32 *=");
    check_op::<f32, Max>(&mut rng, small_f32, same_f32, "f32 >?=");
    check_op::<f32, Min>(&mut rng, small_f32, same_f32, "f32 <?=");
    check_op::<f32, Set>(&mut rng, small_f32, same_f32, "f32 =");
    check_op::<f64, Add>(&mut rng, small_f64, same_f64, "f64 +=");
    check_op::<f64, Max>(&mut rng, small_f64, same_f64, "f64 >?=");
}

#[test]
fn sends_into_integers_and_bools_match_a_scalar_loop() {
    let mut rng = Rng::new(3);
    let eq_i = |a: i32, b: i32| a == b;
    let eq_u = |a: u32, b: u32| a == b;
    check_op::<i32, Add>(&mut rng, Rng::i32_any, eq_i, "i32 +=");
    check_op::<i32, Mul>(&mut rng, Rng::i32_any, eq_i, "i32 *=");
    check_op::<i32, Max>(&mut rng, Rng::i32_any, eq_i, "i32 >?=");
    check_op::<i32, Min>(&mut rng, Rng::i32_any, eq_i, "i32 <?=");
    check_op::<i32, Set>(&mut rng, Rng::i32_any, eq_i, "i32 =");
    check_op::<u32, Add>(&mut rng, Rng::u32_any, eq_u, "u32 +=");
    check_op::<u32, And>(&mut rng, Rng::u32_any, eq_u, "u32 &=");
    check_op::<u32, Or>(&mut rng, Rng::u32_any, eq_u, "u32 |=");
    check_op::<u32, Xor>(&mut rng, Rng::u32_any, eq_u, "u32 ^=");
    check_op::<u32, Max>(&mut rng, Rng::u32_any, eq_u, "u32 >?=");
    check_op::<bool, Or>(&mut rng, |r| r.bool(0.1), |a, b| a == b, "bool |=");
    check_op::<bool, And>(&mut rng, |r| r.bool(0.9), |a, b| a == b, "bool &=");
    check_op::<bool, Xor>(&mut rng, |r| r.bool(0.5), |a, b| a == b, "bool ^=");
}

#[test]
fn the_float_order_is_not_a_running_sum() {
    // Block 0 sends 1e8 and -1e8, block 1 sends 1, into an element holding 1.
    let n = 2 * BLOCK_VPS;
    let mut vals = vec![0.0_f32; n];
    vals[0] = 1e8;
    vals[1] = -1e8;
    vals[BLOCK_VPS] = 1.0;
    let idx = vec![0; n];
    let mask: Vec<bool> = (0..n).map(|k| k < 2 || k == BLOCK_VPS).collect();
    for s in spaces(n) {
        let mut t = [1.0_f32];
        send_all::<f32, Add>(&s, &mut t, &idx, &vals, &vals, &mask, false);
        // (1 + (1e8 + -1e8)) + 1 = 2; a running sum (((1 + 1e8) - 1e8) + 1) gives 1.
        assert_eq!(t[0], 2.0);
    }
}

#[test]
fn a_send_out_of_bounds_panics_and_sends_nothing() {
    let s = Space::new_1d(40).unwrap();
    let mut idx = vec![1; 40];
    idx[33] = 9;
    let mask = vec![true; 40];
    let vals = vec![1_u32; 40];
    let mut h = vec![0_u32; 9];
    let msg = panic_message(|| {
        send_all::<u32, Add>(&s, &mut h, &idx, &vals, &vals, &mask, false);
    });
    assert_eq!(msg, "index 9 out of bounds of `h` (length 9) at VP 33");
    assert_eq!(h, vec![0; 9], "a pass that panics reaches no element");
}

#[test]
fn a_kernel_that_calls_into_the_pool_inside_a_chunk_still_counts_right() {
    // Each chunk's closure calls rayon::join, during which its thread may run other chunks of
    // the same pass: every slot must still get an accumulator no other live slot holds.
    let n = 64 * BLOCK_VPS + 5;
    let s = Space::new_1d(n).unwrap().with_threads(2).unwrap();
    let idx = Multi::from_fn(&s, |k| (k % 7) as i32);
    let mut h = vec![0_u32; 7];
    let _: ((), ()) = s.run(Sends::<u32, Add>::new(&mut h, "`h`"), &(), |c, mut slot| {
        slot.send(c, c.load(&idx), multic::Vu32::splat(1), c.active());
        let (a, b) = rayon::join(|| c.vp_base() % 3, || c.vp_base() % 5);
        std::hint::black_box((a, b));
        slot.send(c, c.load(&idx), multic::Vu32::splat(2), c.active());
        ((), ())
    });
    let want: Vec<u32> = (0..7).map(|b| 3 * (0..n).filter(|k| k % 7 == b).count() as u32).collect();
    assert_eq!(h, want);
}
