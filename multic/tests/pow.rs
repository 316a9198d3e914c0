//! The kernel language's `pow` in f32: every lane is `multic::pow::pow_f32` of its values bit for
//! bit (sizes that are not multiples of the lane width, masked calls), within one unit in the
//! last place of the exact power (f64's `powf`, rounded once, is the reference), and Rust's
//! `f32::powf` exactly on the inputs it leaves to it (zeros, negatives, subnormals, infinities,
//! NaNs).

mod common;

use common::Rng;
use multic::pow::pow_f32;
use multic::{Multi, Space};

multic::kernel! {
    fn pow_all(x: multi f32, e: multi f32) -> multi f32 {
        pow(x, e)
    }

    /// `pow` under a mask, as a shading kernel calls it: only where `x > 0.5`.
    fn pow_where(x: multi f32, e: multi f32) -> multi f32 {
        let out = -1.0;
        if x > 0.5 {
            out = pow(x, e);
        }
        out
    }
}

/// Units in the last place between two finite non-negative f32s.
fn ulps(a: f32, b: f32) -> u32 {
    a.to_bits().abs_diff(b.to_bits())
}

/// Inputs: a shading exponent's range (bases in (0, 1], exponents up to 500, where results
/// underflow), general positive bases and signed exponents, values near 1, and the special ones.
fn inputs(rng: &mut Rng, n: usize) -> Vec<(f32, f32)> {
    let specials = [
        0.0,
        -0.0,
        -1.0,
        -2.5,
        1.0,
        f32::MIN_POSITIVE,
        f32::MIN_POSITIVE / 8.0,
        f32::MAX,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NAN,
        0.5,
        2.0,
    ];
    let exps =
        [0.0, -0.0, 1.0, 0.5, -1.0, 2.0, 3.0, 200.0, -200.0, f32::INFINITY, f32::NEG_INFINITY, f32::NAN];
    let mut v = Vec::new();
    for &x in &specials {
        for &e in &exps {
            v.push((x, e));
        }
    }
    while v.len() < n {
        let x = match rng.below(4) {
            0 => rng.unit() as f32,
            1 => (rng.unit() * 8.0).exp2() as f32 * if rng.bool(0.5) { 1.0 } else { 1e-20 },
            2 => 1.0 + (rng.unit() as f32 - 0.5) * 1e-3,
            _ => (rng.unit() * 250.0 - 125.0).exp2() as f32,
        };
        let e = match rng.below(3) {
            0 => (rng.unit() * 500.0) as f32,
            1 => (rng.unit() * 20.0 - 10.0) as f32,
            _ => (rng.unit() * 4000.0 - 2000.0) as f32,
        };
        v.push((x, e));
    }
    v
}

#[test]
fn lanes_are_the_scalar_pow_bit_for_bit() {
    let mut rng = Rng::new(7);
    for n in [1, 7, 33, 1000, 4099] {
        let v = inputs(&mut rng, n);
        let s = Space::new_1d(v.len()).unwrap();
        let x = Multi::from_fn(&s, |i| v[i].0);
        let e = Multi::from_fn(&s, |i| v[i].1);
        let (all, masked) = (pow_all(&s, &x, &e).to_vec(), pow_where(&s, &x, &e).to_vec());
        for (i, &(x, e)) in v.iter().enumerate() {
            let want = pow_f32(x, e);
            assert_eq!(
                all[i].to_bits(),
                want.to_bits(),
                "pow({x:e}, {e:e}) = {} in lanes, {want} alone",
                all[i]
            );
            let want = if x > 0.5 { want } else { -1.0 };
            assert_eq!(masked[i].to_bits(), want.to_bits(), "masked pow({x:e}, {e:e})");
        }
    }
}

#[test]
fn pow_is_within_one_ulp_and_powf_where_it_defers() {
    let mut rng = Rng::new(8);
    let v = inputs(&mut rng, 200_000);
    let (mut worst, mut off) = (0, 0);
    for &(x, e) in &v {
        let got = pow_f32(x, e);
        let ordinary = x >= f32::MIN_POSITIVE && x.is_finite() && e.is_finite();
        if !ordinary {
            let want = x.powf(e);
            assert!(got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()), "pow({x:e}, {e:e})");
            continue;
        }
        let want = f64::from(x).powf(f64::from(e)) as f32;
        let d = ulps(got, want);
        assert!(d <= 1, "pow({x:e}, {e:e}) = {got:e}, want {want:e}: {d} ulps");
        worst = worst.max(d);
        off += usize::from(d != 0);
    }
    // Measured: every one of the 200,000 correctly rounded (the bound allows one ulp within
    // about 3e-12 of a halfway point).
    assert_eq!(off, 0, "{off} of {} not correctly rounded (worst {worst} ulps)", v.len());
}
