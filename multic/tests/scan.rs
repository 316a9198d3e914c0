//! Scans ([`multic::scan`]) against a scalar reference of the documented order: every axis of
//! awkward 1-3-D shapes (rows longer than a segment among them), inclusive and exclusive, 1 and
//! 2 threads, float and integer operations.

mod common;

use common::{Rng, same_f32};
use multic::router::{Add, Max, Min, Mul, SendOp, Xor};
use multic::scan::{SEGMENT, scan_axis};
use multic::{Multi, Space};

/// The documented order, written out: each line from coordinate 0; along axis 0 in segments of
/// `SEGMENT`, each later segment's results the carried total of those before combined with its
/// own running prefix.
fn reference<T: multic::Elem, O: SendOp<T>>(
    ext: [usize; 3],
    x: &[T],
    axis: usize,
    exclusive: bool,
) -> Vec<T> {
    let [w, h, d] = ext;
    let at = |c: [usize; 3]| c[0] + w * (c[1] + h * c[2]);
    let mut out = vec![O::identity(); x.len()];
    let len = ext[axis];
    for z in 0..d {
        for y in 0..h {
            for xx in 0..w {
                let c = [xx, y, z];
                if c[axis] != 0 {
                    continue;
                }
                let line: Vec<usize> = (0..len)
                    .map(|k| {
                        let mut e = c;
                        e[axis] = k;
                        at(e)
                    })
                    .collect();
                let mut res = Vec::with_capacity(len);
                let seg = if axis == 0 { SEGMENT } else { usize::MAX };
                let mut carry: Option<T> = None;
                let mut run = O::identity();
                for (k, &i) in line.iter().enumerate() {
                    if k > 0 && k % seg == 0 {
                        let total = *res.last().unwrap();
                        carry = Some(total);
                        run = O::identity();
                    }
                    run = O::combine(run, x[i]);
                    res.push(carry.map_or(run, |c| O::combine(c, run)));
                }
                for (k, &i) in line.iter().enumerate() {
                    out[i] = if !exclusive {
                        res[k]
                    } else if k == 0 {
                        O::identity()
                    } else {
                        res[k - 1]
                    };
                }
            }
        }
    }
    out
}

fn shapes() -> Vec<[usize; 3]> {
    vec![
        [1, 1, 1],
        [7, 1, 1],
        [17, 1, 1],
        [1025, 1, 1],
        [2500, 1, 1],
        [13, 17, 1],
        [1030, 3, 1],
        [5, 7, 11],
        [33, 1, 9],
    ]
}

fn check<T, O>(rng: &mut Rng, draw: fn(&mut Rng) -> T, same: fn(T, T) -> bool, name: &str)
where
    T: multic::Elem,
    O: SendOp<T>,
    T::Lanes: multic::FlatLane<Stored = T>,
{
    for ext in shapes() {
        let rank = if ext[2] > 1 {
            3
        } else if ext[1] > 1 {
            2
        } else {
            1
        };
        let base = Space::new(&ext[..rank]).unwrap();
        let x: Vec<T> = (0..base.len()).map(|_| draw(rng)).collect();
        for axis in 0..3 {
            for exclusive in [false, true] {
                let want = reference::<T, O>(ext, &x, axis, exclusive);
                for t in [1, 2] {
                    let s = base.with_threads(t).unwrap();
                    let m = Multi::from_slice(&s, &x).unwrap();
                    let got = scan_axis::<T, O>(&m, axis, exclusive).to_vec();
                    for (k, (g, w)) in got.iter().zip(&want).enumerate() {
                        assert!(
                            same(*g, *w),
                            "{name}: {ext:?} axis {axis} exclusive {exclusive} threads {t}: VP {k} is {g:?}, want {w:?}"
                        );
                    }
                }
            }
        }
    }
}

fn sum_f32(rng: &mut Rng) -> f32 {
    // Magnitudes far apart, so that any other order of the sum shows.
    let v = rng.f32_any();
    if v.is_nan() || v.is_infinite() { 1.5 } else { v }
}

#[test]
fn float_scans_follow_the_documented_order() {
    let mut rng = Rng::new(21);
    check::<f32, Add>(&mut rng, sum_f32, same_f32, "f32 +");
    check::<f32, Mul>(&mut rng, |r| 1.0 + (r.unit() as f32 - 0.5) * 0.01, same_f32, "f32 *");
    check::<f32, Max>(&mut rng, Rng::f32_any, same_f32, "f32 max");
    check::<f64, Add>(
        &mut rng,
        Rng::f64_any,
        |a, b| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
        "f64 +",
    );
}

#[test]
fn integer_scans_match_a_running_loop() {
    let mut rng = Rng::new(22);
    check::<i32, Add>(&mut rng, Rng::i32_any, |a, b| a == b, "i32 +");
    check::<i32, Xor>(&mut rng, Rng::i32_any, |a, b| a == b, "i32 ^");
    check::<u32, Min>(&mut rng, Rng::u32_any, |a, b| a == b, "u32 min");
}

#[test]
fn a_long_row_is_segmented_as_documented() {
    // 1e8 in the first segment, -1e8 and 1 in the second: segment 1's local prefix is
    // -1e8 + 1 = -1e8 (f32), so the carried result is 1e8 + -1e8 = 0 at the end; a running sum
    // gives (1e8 - 1e8) + 1 = 1 there.
    let n = SEGMENT + 2;
    let mut x = vec![0.0_f32; n];
    x[0] = 1e8;
    x[SEGMENT] = -1e8;
    x[SEGMENT + 1] = 1.0;
    let s = Space::new_1d(n).unwrap();
    let m = Multi::from_slice(&s, &x).unwrap();
    let got = scan_axis::<f32, Add>(&m, 0, false).to_vec();
    assert_eq!((got[SEGMENT], got[n - 1]), (0.0, 0.0));
}
