//! Masked execution: where / else (nested), assignment under a mask, any / all / count, and
//! the guarantee that inactive VPs' values (NaN and infinity included) reach no result.

mod common;

use common::{Rng, shape};
use multic::reduce::{Max, Min, Product, Sum};
use multic::{Multi, Space, Vf32};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// A kernel with nested where / else against the same control flow written per VP.
    #[test]
    fn nested_where_else_matches_scalar(shape in shape(5000), seed in any::<u64>()) {
        let s = Space::new(&shape).unwrap();
        let mut r = Rng::new(seed);
        let a: Vec<f32> = (0..s.len()).map(|_| r.f32_any()).collect();
        let ma = Multi::from_slice(&s, &a).unwrap();
        let out = s.map(|c| {
            let x = c.load(&ma);
            let mut y = Vf32::splat(7.0);
            let mut z = x;
            let pos = x.gt(0.0);
            let then = c.where_(pos);
            then.assign(&mut y, x.sqrt());
            then.where_(x.gt(100.0)).assign(&mut z, Vf32::splat(100.0));
            let other = c.else_(pos);
            other.where_(x.lt(-1.0)).assign(&mut y, -x);
            other.where_(x.is_nan()).assign(&mut z, Vf32::splat(0.0));
            (y, z)
        });
        let (y, z) = (out.0.to_vec(), out.1.to_vec());
        for i in 0..s.len() {
            let x = a[i];
            let (mut wy, mut wz) = (7.0_f32, x);
            if x > 0.0 {
                wy = x.sqrt();
                if x > 100.0 { wz = 100.0; }
            } else {
                if x < -1.0 { wy = -x; }
                if x.is_nan() { wz = 0.0; }
            }
            prop_assert!(common::same_f32(y[i], wy), "y at {}: {} vs {}", i, y[i], wy);
            prop_assert!(common::same_f32(z[i], wz), "z at {}: {} vs {}", i, z[i], wz);
        }
    }

    /// A masked while loop (run until no VP is active), as the DSL generates it: iterations of
    /// x -> x / 2 until x < 1, counted per VP.
    #[test]
    fn masked_while_matches_scalar(shape in shape(3000), seed in any::<u64>()) {
        let s = Space::new(&shape).unwrap();
        let mut r = Rng::new(seed);
        let a: Vec<f32> = (0..s.len()).map(|_| (r.unit() * 1e6) as f32).collect();
        let ma = Multi::from_slice(&s, &a).unwrap();
        let steps = s.map(|c| {
            let mut x = c.load(&ma);
            let mut n = multic::Vi32::splat(0);
            let mut live = c.active() & x.ge(1.0);
            while live.any() {
                let body = c.where_(live);
                x = body.merge(x, x * 0.5);
                n = body.merge(n, n + 1);
                live &= x.ge(1.0);
            }
            n
        });
        for (i, &n) in steps.to_vec().iter().enumerate() {
            let (mut x, mut want) = (a[i], 0);
            while x >= 1.0 { x *= 0.5; want += 1; }
            prop_assert_eq!(n, want);
        }
    }

    /// Reductions over a random active set see only the active VPs, whatever the others hold.
    #[test]
    fn inactive_values_reach_no_result(shape in shape(5000), seed in any::<u64>()) {
        let s = Space::new(&shape).unwrap();
        let mut r = Rng::new(seed);
        let mask = r.mask(s.len());
        let poison = [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, f32::MAX];
        let clean: Vec<f32> = (0..s.len()).map(|_| (r.unit() * 2.0 - 1.0) as f32).collect();
        let dirty: Vec<f32> = (0..s.len())
            .map(|i| if mask[i] { clean[i] } else { poison[r.below(4) as usize] })
            .collect();
        let m = Multi::from_slice(&s, &mask).unwrap();
        let d = Multi::from_slice(&s, &dirty).unwrap();
        let active_clean: Vec<f32> = (0..s.len()).filter(|&i| mask[i]).map(|i| clean[i]).collect();
        let sum = d.reduce_where(&Sum::<f32>::new(), &m);
        let want = common::exact_sum(active_clean.iter().map(|&x| f64::from(x))) as f32;
        prop_assert!(sum.is_finite());
        prop_assert!((sum - want).abs() <= f32::EPSILON * want.abs().max(1e-30), "{} vs {}", sum, want);
        let mx = d.reduce_where(&Max::<f32>::new(), &m);
        let mn = d.reduce_where(&Min::<f32>::new(), &m);
        // Products of values near 1 stay finite and non-zero on every shape, so a leaked poison
        // (NaN, an infinity, f32::MAX) changes them.
        let dirty_p: Vec<f32> = (0..s.len())
            .map(|i| if mask[i] { 0.99 + 0.02 * r.unit() as f32 } else { poison[r.below(4) as usize] })
            .collect();
        let p = Multi::from_slice(&s, &dirty_p).unwrap().reduce_where(&Product::<f32>::new(), &m);
        prop_assert_eq!(mx, active_clean.iter().copied().fold(f32::NEG_INFINITY, f32::max));
        prop_assert_eq!(mn, active_clean.iter().copied().fold(f32::INFINITY, f32::min));
        let p_want = common::canonical_product(&dirty_p.iter().map(|&v| f64::from(v)).collect::<Vec<_>>(), &mask) as f32;
        prop_assert!(p.is_finite() && p > 0.0 && p.to_bits() == p_want.to_bits(), "{} vs {}", p, p_want);
        prop_assert_eq!(m.count() as usize, active_clean.len());
        // Assignment under the mask leaves the inactive VPs' (poisoned) values alone.
        let mut target = d.clone();
        target.assign_where(&m, &Multi::splat(&s, 5.0));
        for (i, v) in target.to_vec().iter().enumerate() {
            if mask[i] { prop_assert_eq!(*v, 5.0); } else { prop_assert!(common::same_f32(*v, dirty[i])); }
        }
        // Selecting by the mask.
        let sel = Multi::select(&m, &d, &Multi::splat(&s, 0.0)).to_vec();
        for (i, v) in sel.iter().enumerate() {
            prop_assert!(common::same_f32(*v, if mask[i] { clean[i] } else { 0.0 }), "VP {}: {}", i, v);
        }
    }
}

#[test]
fn chunk_any_all_count_respect_activity() {
    let s = Space::new_1d(multic::LANES * 3 + 1).unwrap();
    let counts = s.map(|c| {
        let even = (c.vp_index() & 1).eq(0);
        let (n, any, all, any_odd) = (c.count(even) as i32, c.any(even), c.all(even), c.any(!even));
        multic::Vi32::splat(n * 8 + i32::from(any) * 4 + i32::from(all) * 2 + i32::from(any_odd))
    });
    let v = counts.to_vec();
    // The tail chunk has one live VP (index LANES * 3, even): count 1, any even, all even, no
    // odd one; counting its inactive lanes (odd indices among them) would break all three.
    assert_eq!(v[multic::LANES * 3], 8 + 4 + 2);
    // A full chunk: half its lanes even, so not all, and some odd.
    assert_eq!(v[0], (multic::LANES as i32 / 2) * 8 + 4 + 1);
}
