//! Reductions against scalar references: the exact association the module documents (so the
//! result is bit-identical to a reference that knows nothing of the lane width), the stated
//! error bounds against an exact sum, determinism across thread counts, and the catastrophic
//! cancellation set.

mod common;

use common::{
    Rng, awkward_shapes, canonical_product, canonical_sum_f32, canonical_sum_f64, exact_sum, same_f32,
    same_f64, shape,
};
use multic::reduce::*;
use multic::{Multi, Space};
use proptest::prelude::*;

const U32: f64 = 1.0 / (1u64 << 24) as f64;
const U64: f64 = 1.0 / (1u64 << 53) as f64;

/// IEEE maximum / minimum over the active values: NaN wins, -0 < +0.
fn ieee_extremum<F: Copy + PartialOrd>(
    vals: impl Iterator<Item = F>,
    id: F,
    max: bool,
    is_nan: fn(F) -> bool,
    neg_zero: fn(F) -> bool,
) -> Option<F> {
    let mut best = id;
    for x in vals {
        if is_nan(x) {
            return None; // NaN
        }
        let better = if max {
            x > best || (x == best && !neg_zero(x))
        } else {
            x < best || (x == best && neg_zero(x))
        };
        if better {
            best = x;
        }
    }
    Some(best)
}

fn data_f32(r: &mut Rng, n: usize, specials: bool) -> Vec<f32> {
    (0..n)
        .map(|_| {
            if specials {
                r.f32_any()
            } else {
                (r.unit() * 2.0 - 1.0) as f32 * 10f32.powi(r.below(7) as i32 - 3)
            }
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn float_reductions_follow_the_documented_order(shape in shape(9000), seed in any::<u64>(), specials in any::<bool>()) {
        let s = Space::new(&shape).unwrap();
        let mut r = Rng::new(seed);
        let v = data_f32(&mut r, s.len(), specials);
        let mask = r.mask(s.len());
        let (mv, mm) = (Multi::from_slice(&s, &v).unwrap(), Multi::from_slice(&s, &mask).unwrap());
        let active = || v.iter().zip(&mask).filter(|p| *p.1).map(|p| *p.0);

        let sum = mv.reduce_where(&Sum::<f32>::new(), &mm);
        prop_assert!(same_f32(sum, canonical_sum_f32(&v, &mask)), "sum {} vs {}", sum, canonical_sum_f32(&v, &mask));
        prop_assert!(same_f32(mv.reduce_where(&Subtract::<f32>::new(), &mm), -sum));
        let wide: Vec<f64> = v.iter().map(|&x| f64::from(x)).collect();
        let prod = mv.reduce_where(&Product::<f32>::new(), &mm);
        prop_assert!(same_f32(prod, canonical_product(&wide, &mask) as f32));
        prop_assert!(same_f32(mv.reduce_where(&Divide::<f32>::new(), &mm), (1.0 / canonical_product(&wide, &mask)) as f32));

        let mx = mv.reduce_where(&Max::<f32>::new(), &mm);
        let want = ieee_extremum(active(), f32::NEG_INFINITY, true, f32::is_nan, f32::is_sign_negative);
        prop_assert!(match want { None => mx.is_nan(), Some(w) => mx.to_bits() == w.to_bits() }, "max {} vs {:?}", mx, want);
        let mn = mv.reduce_where(&Min::<f32>::new(), &mm);
        let want = ieee_extremum(active(), f32::INFINITY, false, f32::is_nan, f32::is_sign_negative);
        prop_assert!(match want { None => mn.is_nan(), Some(w) => mn.to_bits() == w.to_bits() }, "min {} vs {:?}", mn, want);

        // Arg-reductions by the same rule as max / min: the first NaN if there is one, else the
        // lowest index among equals by total order (-0 < +0).
        let key = |x: f32| { let b = x.to_bits() as i32; b ^ ((b >> 31) & i32::MAX) };
        let want_arg = |max: bool| {
            let mut best: Option<(f32, usize)> = None;
            for (i, (&x, &a)) in v.iter().zip(&mask).enumerate() {
                if !a { continue; }
                if x.is_nan() { return Some((f32::NAN, i)); }
                if best.is_none_or(|(b, _)| if max { key(x) > key(b) } else { key(x) < key(b) }) { best = Some((x, i)); }
            }
            best
        };
        // NaN compared as NaN (its payload is not kept), every other value bit for bit.
        let bits = |r: Option<(f32, usize)>| r.map(|(x, i)| (if x.is_nan() { u32::MAX } else { x.to_bits() }, i));
        let am = mv.reduce_where(&ArgMax::<f32>::new(), &mm);
        prop_assert_eq!(bits(am), bits(want_arg(true)));
        let an = mv.reduce_where(&ArgMin::<f32>::new(), &mm);
        prop_assert_eq!(bits(an), bits(want_arg(false)));

        let dv: Vec<f64> = (0..s.len()).map(|_| if specials { r.f64_any() } else { (r.unit() - 0.5) * 1e3 }).collect();
        let md = Multi::from_slice(&s, &dv).unwrap();
        let dsum = md.reduce_where(&Sum::<f64>::new(), &mm);
        prop_assert!(same_f64(dsum, canonical_sum_f64(&dv, &mask)), "f64 sum {} vs {}", dsum, canonical_sum_f64(&dv, &mask));
        prop_assert!(same_f64(md.reduce_where(&Product::<f64>::new(), &mm), canonical_product(&dv, &mask)));
        let dmx = md.reduce_where(&Max::<f64>::new(), &mm);
        let want = ieee_extremum(dv.iter().zip(&mask).filter(|p| *p.1).map(|p| *p.0), f64::NEG_INFINITY, true, f64::is_nan, f64::is_sign_negative);
        prop_assert!(match want { None => dmx.is_nan(), Some(w) => dmx.to_bits() == w.to_bits() }, "f64 max");
        let dmn = md.reduce_where(&Min::<f64>::new(), &mm);
        let want = ieee_extremum(dv.iter().zip(&mask).filter(|p| *p.1).map(|p| *p.0), f64::INFINITY, false, f64::is_nan, f64::is_sign_negative);
        prop_assert!(match want { None => dmn.is_nan(), Some(w) => dmn.to_bits() == w.to_bits() }, "f64 min");
    }

    #[test]
    fn sums_stay_within_their_error_bounds(shape in shape(9000), seed in any::<u64>(), cond in 0u32..3) {
        let s = Space::new(&shape).unwrap();
        let mut r = Rng::new(seed);
        // Well conditioned, mixed magnitudes, or large values nearly cancelling.
        let v: Vec<f32> = (0..s.len()).map(|i| match cond {
            0 => r.unit() as f32,
            1 => ((r.unit() - 0.5) * 10f64.powi(r.below(12) as i32 - 6)) as f32,
            _ => if i % 2 == 0 { 1e7 + r.unit() as f32 } else { -1e7 },
        }).collect();
        let m = Multi::from_slice(&s, &v).unwrap();
        let exact = exact_sum(v.iter().map(|&x| f64::from(x)));
        let abs: f64 = v.iter().map(|&x| f64::from(x).abs()).sum();
        let got = f64::from(m.sum());
        let bound = U32 * exact.abs() + 72.0 * U64 * abs;
        prop_assert!((got - exact).abs() <= bound * 1.0001 + f64::from(f32::from_bits(1)), "f32 sum {} exact {} bound {}", got, exact, bound);

        let d: Vec<f64> = v.iter().enumerate().map(|(i, &x)| f64::from(x) * (1.0 + 1e-9 * i as f64)).collect();
        let md = Multi::from_slice(&s, &d).unwrap();
        let exact = exact_sum(d.iter().copied());
        let abs: f64 = d.iter().map(|x| x.abs()).sum();
        let n = s.len() as f64;
        let bound = 2.0 * U64 * exact.abs() + 4.0 * n * U64 * U64 * abs;
        let got = md.sum();
        // One more ulp of slack: `exact_sum` is itself within an ulp of the exact value.
        prop_assert!((got - exact).abs() <= bound + U64 * exact.abs() * 2.0, "f64 sum {} exact {} bound {}", got, exact, bound);
    }

    #[test]
    fn integer_and_bool_reductions_match_scalar(shape in shape(9000), seed in any::<u64>()) {
        let s = Space::new(&shape).unwrap();
        let mut r = Rng::new(seed);
        let v: Vec<i32> = (0..s.len()).map(|_| r.i32_any()).collect();
        let u: Vec<u32> = (0..s.len()).map(|_| r.u32_any()).collect();
        let b = r.mask(s.len());
        let mask = r.mask(s.len());
        let (mv, mu, mb, mm) = (
            Multi::from_slice(&s, &v).unwrap(),
            Multi::from_slice(&s, &u).unwrap(),
            Multi::from_slice(&s, &b).unwrap(),
            Multi::from_slice(&s, &mask).unwrap(),
        );
        let act_i = || v.iter().zip(&mask).filter(|p| *p.1).map(|p| *p.0);
        let act_u = || u.iter().zip(&mask).filter(|p| *p.1).map(|p| *p.0);
        let act_b = || b.iter().zip(&mask).filter(|p| *p.1).map(|p| *p.0);
        prop_assert_eq!(mv.reduce_where(&Sum::<i32>::new(), &mm), act_i().fold(0, i32::wrapping_add));
        prop_assert_eq!(mv.reduce_where(&Subtract::<i32>::new(), &mm), act_i().fold(0, i32::wrapping_sub));
        prop_assert_eq!(mv.reduce_where(&Product::<i32>::new(), &mm), act_i().fold(1, i32::wrapping_mul));
        prop_assert_eq!(mv.reduce_where(&Max::<i32>::new(), &mm), act_i().fold(i32::MIN, i32::max));
        prop_assert_eq!(mv.reduce_where(&Min::<i32>::new(), &mm), act_i().fold(i32::MAX, i32::min));
        prop_assert_eq!(mv.reduce_where(&And::<i32>::new(), &mm), act_i().fold(!0, |a, x| a & x));
        prop_assert_eq!(mv.reduce_where(&Or::<i32>::new(), &mm), act_i().fold(0, |a, x| a | x));
        prop_assert_eq!(mv.reduce_where(&Xor::<i32>::new(), &mm), act_i().fold(0, |a, x| a ^ x));
        let first_max = act_i().enumerate().fold(None, |best: Option<(i32, usize)>, (_, x)| match best { Some((b, _)) if b >= x => best, _ => Some((x, 0)) }).map(|p| p.0);
        let am = mv.reduce_where(&ArgMax::<i32>::new(), &mm);
        prop_assert_eq!(am.map(|p| p.0), first_max);
        if let Some((x, i)) = am {
            prop_assert!(mask[i] && v[i] == x && (0..i).all(|j| !mask[j] || v[j] < x));
        }
        let an = mv.reduce_where(&ArgMin::<i32>::new(), &mm);
        if let Some((x, i)) = an {
            prop_assert!(mask[i] && v[i] == x && (0..i).all(|j| !mask[j] || v[j] > x));
            prop_assert_eq!(Some(x), act_i().min());
        } else {
            prop_assert!(act_i().next().is_none());
        }
        prop_assert_eq!(mu.reduce_where(&Sum::<u32>::new(), &mm), act_u().fold(0, u32::wrapping_add));
        prop_assert_eq!(mu.reduce_where(&Product::<u32>::new(), &mm), act_u().fold(1, u32::wrapping_mul));
        prop_assert_eq!(mu.reduce_where(&Max::<u32>::new(), &mm), act_u().fold(0, u32::max));
        prop_assert_eq!(mu.reduce_where(&Min::<u32>::new(), &mm), act_u().fold(u32::MAX, u32::min));
        prop_assert_eq!(mu.reduce_where(&Xor::<u32>::new(), &mm), act_u().fold(0, |a, x| a ^ x));
        prop_assert_eq!(mb.reduce_where(&And::<bool>::new(), &mm), act_b().all(|x| x));
        prop_assert_eq!(mb.reduce_where(&Or::<bool>::new(), &mm), act_b().any(|x| x));
        prop_assert_eq!(mb.reduce_where(&Xor::<bool>::new(), &mm), act_b().filter(|&x| x).count() % 2 == 1);
        prop_assert_eq!(mb.reduce_where(&Count::new(), &mm), act_b().filter(|&x| x).count() as u64);
    }
}

/// Every reduction, on every awkward shape, gives bit-identical results on 1, 2 and 4 threads.
#[test]
fn reductions_identical_for_1_2_4_threads() {
    let mut r = Rng::new(42);
    for shape in awkward_shapes().into_iter().chain([vec![384, 384], vec![1 << 20]]) {
        let base = Space::new(&shape).unwrap();
        let v = data_f32(&mut r, base.len(), false);
        let d: Vec<f64> = v.iter().map(|&x| f64::from(x) * 1.000_000_1).collect();
        let mask = r.mask(base.len());
        let results: Vec<_> = [1, 2, 4]
            .into_iter()
            .map(|t| {
                let s = base.with_threads(t).unwrap();
                let mv = Multi::from_slice(&s, &v).unwrap();
                let md = Multi::from_slice(&s, &d).unwrap();
                let mm = Multi::from_slice(&s, &mask).unwrap();
                (
                    mv.reduce_where(&Sum::<f32>::new(), &mm).to_bits(),
                    mv.reduce_where(&Product::<f32>::new(), &mm).to_bits(),
                    mv.reduce_where(&Max::<f32>::new(), &mm).to_bits(),
                    mv.reduce_where(&ArgMin::<f32>::new(), &mm).map(|(x, i)| (x.to_bits(), i)),
                    md.reduce_where(&Sum::<f64>::new(), &mm).to_bits(),
                    md.reduce_where(&Product::<f64>::new(), &mm).to_bits(),
                    mm.count(),
                )
            })
            .collect();
        assert_eq!(results[0], results[1], "{shape:?}: 1 vs 2 threads");
        assert_eq!(results[0], results[2], "{shape:?}: 1 vs 4 threads");
        // And identical to the lane-width-free reference.
        assert_eq!(results[0].0, canonical_sum_f32(&v, &mask).to_bits(), "{shape:?}");
        assert_eq!(results[0].4, canonical_sum_f64(&d, &mask).to_bits(), "{shape:?}");
    }
}

/// The catastrophic cancellation set: 1e8, 1, -1e8 repeated and shuffled (condition number
/// ~1e8). The exact sum is the number of ones; a naive f32 running sum loses it entirely.
#[test]
fn cancellation_set_is_summed_exactly() {
    let triples = 1 << 18;
    let mut v: Vec<f32> = (0..triples).flat_map(|_| [1e8_f32, 1.0, -1e8]).collect();
    let mut r = Rng::new(3);
    for i in (1..v.len()).rev() {
        v.swap(i, r.below(i as u64 + 1) as usize);
    }
    let naive: f32 = v.iter().sum();
    let exact = triples as f32;
    assert!((naive - exact).abs() > 0.5 * exact, "the naive sum should fail here: {naive}");
    for t in [1, 2] {
        let s = Space::new_1d(v.len()).unwrap().with_threads(t).unwrap();
        let m = Multi::from_slice(&s, &v).unwrap();
        assert_eq!(m.sum(), exact);
        assert_eq!(m.reduce(&Subtract::<f32>::new()), -exact);
        let d = Multi::from_slice(&s, &v.iter().map(|&x| f64::from(x)).collect::<Vec<_>>()).unwrap();
        assert_eq!(d.sum(), f64::from(exact));
    }
    // And the f64 set whose running sum loses the small terms: 1e16, 1, -1e16.
    let w: Vec<f64> = (0..3000).flat_map(|_| [1e16, 1.0, -1e16]).collect();
    let s = Space::new_1d(w.len()).unwrap();
    let naive: f64 = w.iter().sum();
    assert_ne!(naive, 3000.0);
    assert_eq!(Multi::from_slice(&s, &w).unwrap().sum(), 3000.0);
}

/// Reductions over no active VP give the identities the docs promise.
#[test]
fn empty_active_sets_give_identities() {
    let s = Space::new_2d(7, 5).unwrap();
    let none = Multi::splat(&s, false);
    let v = Multi::splat(&s, f32::NAN);
    assert_eq!(v.reduce_where(&Sum::<f32>::new(), &none).to_bits(), 0f32.to_bits());
    assert_eq!(v.reduce_where(&Product::<f32>::new(), &none), 1.0);
    assert_eq!(v.reduce_where(&Max::<f32>::new(), &none), f32::NEG_INFINITY);
    assert_eq!(v.reduce_where(&Min::<f32>::new(), &none), f32::INFINITY);
    assert_eq!(v.reduce_where(&ArgMax::<f32>::new(), &none), None);
    let i = Multi::splat(&s, 5i32);
    assert_eq!(i.reduce_where(&Max::<i32>::new(), &none), i32::MIN);
    assert_eq!(i.reduce_where(&And::<i32>::new(), &none), !0);
    assert!(Multi::splat(&s, false).reduce_where(&And::<bool>::new(), &none));
    assert_eq!(Multi::splat(&s, true).reduce_where(&Count::new(), &none), 0);
}

/// Special values: NaN propagates through max / min and the arg-reductions, infinities through
/// sums.
#[test]
fn special_values_in_reductions() {
    let s = Space::new_1d(100).unwrap();
    let mut v = vec![1.0f32; 100];
    v[57] = f32::INFINITY;
    assert_eq!(Multi::from_slice(&s, &v).unwrap().sum(), f32::INFINITY);
    v[3] = f32::NEG_INFINITY;
    assert!(Multi::from_slice(&s, &v).unwrap().sum().is_nan());
    v[3] = f32::NAN;
    assert!(Multi::from_slice(&s, &v).unwrap().max().is_nan());
    // The arg-reductions by the same rule: the NaN, and its index, whatever else is there.
    let (x, i) = Multi::from_slice(&s, &v).unwrap().argmax().unwrap();
    assert!(x.is_nan() && i == 3);
    let (x, i) = Multi::from_slice(&s, &v).unwrap().argmin().unwrap();
    assert!(x.is_nan() && i == 3);
    let z = Multi::from_slice(
        &s,
        &[-0.0f32; 100].iter().enumerate().map(|(i, &x)| if i == 9 { 0.0 } else { x }).collect::<Vec<_>>(),
    )
    .unwrap();
    assert_eq!(z.max().to_bits(), 0f32.to_bits());
    assert_eq!(z.min().to_bits(), (-0f32).to_bits());
    let d = Multi::from_slice(
        &s,
        &(0..100).map(|i| if i == 50 { f64::INFINITY } else { 1.0 }).collect::<Vec<_>>(),
    )
    .unwrap();
    assert_eq!(d.sum(), f64::INFINITY);
}

/// Reductions fused into a kernel: outputs and a reduction in one pass.
#[test]
fn map_reduce_fuses_outputs_and_reduction() {
    let s = Space::new_2d(33, 31).unwrap();
    let (sq, total) = s.map_reduce(&Sum::<f32>::new(), |c| {
        let x = c.pcoord_f32(0);
        let v = x * x;
        (v, (v, c.active()))
    });
    let want: f32 = (0..s.len()).map(|i| (s.coord(i)[0] * s.coord(i)[0]) as f32).sum();
    assert_eq!(total, want);
    assert_eq!(sq.sum(), want);
}
