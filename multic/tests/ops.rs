//! Every lane operation against its scalar reference, over random shapes and values (NaN,
//! infinities, signed zeros, subnormals and extremes included).
#![allow(clippy::type_complexity)]

mod common;

use common::{Rng, same_f32, same_f64, shape};
use multic::{Lane, Multi, Space, Vf32, Vf64, Vi32, Vmask, Vu32};
use proptest::prelude::*;

/// Checks a kernel's output against a scalar reference, VP by VP.
fn check<T: multic::Elem, U: multic::Elem>(
    name: &str,
    inputs: &[T],
    got: &Multi<U>,
    want: impl Fn(usize) -> U,
    same: impl Fn(U, U) -> bool,
) {
    let got = got.to_vec();
    assert_eq!(got.len(), inputs.len());
    for (i, &g) in got.iter().enumerate() {
        let w = want(i);
        assert!(same(g, w), "{name}: VP {i}: got {g:?}, want {w:?}");
    }
}

fn eq<T: PartialEq>(a: T, b: T) -> bool {
    a == b
}

/// Same float value where the sign of a zero may differ (IEEE min / max leave it open).
fn same_f32_zero(a: f32, b: f32) -> bool {
    same_f32(a, b) || (a == 0.0 && b == 0.0)
}
fn same_f64_zero(a: f64, b: f64) -> bool {
    same_f64(a, b) || (a == 0.0 && b == 0.0)
}

fn f32_case(
    shape: &[usize],
    seed: u64,
) -> (Space, Vec<f32>, Vec<f32>, Vec<f32>, Multi<f32>, Multi<f32>, Multi<f32>) {
    let s = Space::new(shape).unwrap();
    let mut r = Rng::new(seed);
    let a: Vec<f32> = (0..s.len()).map(|_| r.f32_any()).collect();
    let b: Vec<f32> = (0..s.len()).map(|_| r.f32_any()).collect();
    let c: Vec<f32> = (0..s.len()).map(|_| r.f32_any()).collect();
    let (ma, mb, mc) = (
        Multi::from_slice(&s, &a).unwrap(),
        Multi::from_slice(&s, &b).unwrap(),
        Multi::from_slice(&s, &c).unwrap(),
    );
    (s, a, b, c, ma, mb, mc)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn f32_ops_match_scalar(shape in shape(5000), seed in any::<u64>()) {
        let (s, a, b, c, ma, mb, mc) = f32_case(&shape, seed);
        type Bin = (&'static str, fn(Vf32, Vf32) -> Vf32, fn(f32, f32) -> f32);
        let binary: &[Bin] = &[
            ("add", |x, y| x + y, |x, y| x + y),
            ("sub", |x, y| x - y, |x, y| x - y),
            ("mul", |x, y| x * y, |x, y| x * y),
            ("div", |x, y| x / y, |x, y| x / y),
            ("copysign", Vf32::copysign, f32::copysign),
        ];
        for (name, lane, scalar) in binary {
            check(name, &a, &ma.zip_map(&mb, *lane), |i| scalar(a[i], b[i]), same_f32);
        }
        let minmax: &[Bin] = &[("min", Vf32::min, f32::min), ("max", Vf32::max, f32::max)];
        for (name, lane, scalar) in minmax {
            check(name, &a, &ma.zip_map(&mb, *lane), |i| scalar(a[i], b[i]), same_f32_zero);
        }
        type Un = (&'static str, fn(Vf32) -> Vf32, fn(f32) -> f32);
        let unary: &[Un] = &[
            ("neg", |x| -x, |x| -x),
            ("abs", Vf32::abs, f32::abs),
            ("sqrt", Vf32::sqrt, f32::sqrt),
            ("floor", Vf32::floor, f32::floor),
            ("ceil", Vf32::ceil, f32::ceil),
            ("trunc", Vf32::trunc, f32::trunc),
            ("round_ties_even", Vf32::round_ties_even, f32::round_ties_even),
            ("recip", Vf32::recip, f32::recip),
            ("scalar add", |x| x + 0.25, |x| x + 0.25),
            ("scalar rsub", |x| 3.0 - x, |x| 3.0 - x),
        ];
        for (name, lane, scalar) in unary {
            check(name, &a, &ma.map(*lane), |i| scalar(a[i]), same_f32);
        }
        // mul_add is one rounding on every backend (an FMA instruction, or software without one).
        let fma = ma.zip_map(&mb, |x, y| (x, y));
        let fused = s.map(|k| k.load(&fma.0).mul_add(k.load(&fma.1), k.load(&mc)));
        check("mul_add", &a, &fused, |i| a[i].mul_add(b[i], c[i]), same_f32);
        check("to_i32", &a, &ma.map(Vf32::to_i32), |i| a[i] as i32, eq);
        check("to_f64", &a, &ma.map(Vf32::to_f64), |i| f64::from(a[i]), same_f64);
        check("to_bits", &a, &ma.map(Vf32::to_bits), |i| a[i].to_bits() as i32, eq);
        check("is_nan", &a, &ma.map(Vf32::is_nan), |i| a[i].is_nan(), eq);
        check("is_finite", &a, &ma.map(Vf32::is_finite), |i| a[i].is_finite(), eq);
        check("is_sign_negative", &a, &ma.map(Vf32::is_sign_negative), |i| a[i].is_sign_negative(), eq);
        type Cmp = (&'static str, fn(Vf32, Vf32) -> Vmask, fn(&f32, &f32) -> bool);
        let cmps: &[Cmp] = &[
            ("lt", |x, y| x.lt(y), f32::lt),
            ("le", |x, y| x.le(y), f32::le),
            ("gt", |x, y| x.gt(y), f32::gt),
            ("ge", |x, y| x.ge(y), f32::ge),
            ("eq", |x, y| x.eq(y), f32::eq),
            ("ne", |x, y| x.ne(y), f32::ne),
        ];
        for (name, lane, scalar) in cmps {
            check(name, &a, &ma.zip_map(&mb, *lane), |i| scalar(&a[i], &b[i]), eq);
        }
        let sel = s.map(|k| Vf32::select(k.load(&ma).lt(k.load(&mb)), k.load(&ma), k.load(&mc)));
        check("select", &a, &sel, |i| if a[i] < b[i] { a[i] } else { c[i] }, same_f32);
    }

    #[test]
    fn f64_ops_match_scalar(shape in shape(3000), seed in any::<u64>()) {
        let s = Space::new(&shape).unwrap();
        let mut r = Rng::new(seed);
        let a: Vec<f64> = (0..s.len()).map(|_| r.f64_any()).collect();
        let b: Vec<f64> = (0..s.len()).map(|_| r.f64_any()).collect();
        let (ma, mb) = (Multi::from_slice(&s, &a).unwrap(), Multi::from_slice(&s, &b).unwrap());
        type Bin = (&'static str, fn(Vf64, Vf64) -> Vf64, fn(f64, f64) -> f64);
        let binary: &[Bin] = &[
            ("add", |x, y| x + y, |x, y| x + y),
            ("sub", |x, y| x - y, |x, y| x - y),
            ("mul", |x, y| x * y, |x, y| x * y),
            ("div", |x, y| x / y, |x, y| x / y),
            ("mul_add", |x, y| x.mul_add(y, Vf64::splat(1.5)), |x, y| x.mul_add(y, 1.5)),
        ];
        for (name, lane, scalar) in binary {
            check(name, &a, &ma.zip_map(&mb, *lane), |i| scalar(a[i], b[i]), same_f64);
        }
        let minmax: &[Bin] = &[("min", Vf64::min, f64::min), ("max", Vf64::max, f64::max)];
        for (name, lane, scalar) in minmax {
            check(name, &a, &ma.zip_map(&mb, *lane), |i| scalar(a[i], b[i]), same_f64_zero);
        }
        type Un = (&'static str, fn(Vf64) -> Vf64, fn(f64) -> f64);
        let unary: &[Un] = &[
            ("neg", |x| -x, |x| -x),
            ("abs", Vf64::abs, f64::abs),
            ("sqrt", Vf64::sqrt, f64::sqrt),
            ("floor", Vf64::floor, f64::floor),
            ("ceil", Vf64::ceil, f64::ceil),
            ("trunc", Vf64::trunc, f64::trunc),
            ("round_ties_even", Vf64::round_ties_even, f64::round_ties_even),
            ("recip", Vf64::recip, f64::recip),
        ];
        for (name, lane, scalar) in unary {
            check(name, &a, &ma.map(*lane), |i| scalar(a[i]), same_f64);
        }
        check("to_f32", &a, &ma.map(Vf64::to_f32), |i| a[i] as f32, same_f32);
        check("to_i32", &a, &ma.map(Vf64::to_i32), |i| a[i] as i32, eq);
        check("is_nan", &a, &ma.map(Vf64::is_nan), |i| a[i].is_nan(), eq);
        check("is_finite", &a, &ma.map(Vf64::is_finite), |i| a[i].is_finite(), eq);
        type Cmp = (&'static str, fn(Vf64, Vf64) -> Vmask, fn(&f64, &f64) -> bool);
        let cmps: &[Cmp] = &[
            ("lt", |x, y| x.lt(y), f64::lt),
            ("le", |x, y| x.le(y), f64::le),
            ("gt", |x, y| x.gt(y), f64::gt),
            ("ge", |x, y| x.ge(y), f64::ge),
            ("eq", |x, y| x.eq(y), f64::eq),
            ("ne", |x, y| x.ne(y), f64::ne),
        ];
        for (name, lane, scalar) in cmps {
            check(name, &a, &ma.zip_map(&mb, *lane), |i| scalar(&a[i], &b[i]), eq);
        }
        let sel = s.map(|k| Vf64::select(k.load(&ma).lt(k.load(&mb)), k.load(&ma), k.load(&mb)));
        check("select", &a, &sel, |i| if a[i] < b[i] { a[i] } else { b[i] }, same_f64);
    }

    #[test]
    fn integer_ops_match_scalar(shape in shape(5000), seed in any::<u64>(), sh in 0u32..40) {
        let s = Space::new(&shape).unwrap();
        let mut r = Rng::new(seed);
        let a: Vec<i32> = (0..s.len()).map(|_| r.i32_any()).collect();
        let b: Vec<i32> = (0..s.len()).map(|_| r.i32_any()).collect();
        let (ma, mb) = (Multi::from_slice(&s, &a).unwrap(), Multi::from_slice(&s, &b).unwrap());
        type Bin = (&'static str, fn(Vi32, Vi32) -> Vi32, fn(i32, i32) -> i32);
        let binary: &[Bin] = &[
            ("add", |x, y| x + y, i32::wrapping_add),
            ("sub", |x, y| x - y, i32::wrapping_sub),
            ("mul", |x, y| x * y, i32::wrapping_mul),
            ("and", |x, y| x & y, |x, y| x & y),
            ("or", |x, y| x | y, |x, y| x | y),
            ("xor", |x, y| x ^ y, |x, y| x ^ y),
            ("min", Vi32::min, i32::min),
            ("max", Vi32::max, i32::max),
        ];
        for (name, lane, scalar) in binary {
            check(name, &a, &ma.zip_map(&mb, *lane), |i| scalar(a[i], b[i]), eq);
        }
        check("neg", &a, &ma.map(|x| -x), |i| a[i].wrapping_neg(), eq);
        check("not", &a, &ma.map(|x| !x), |i| !a[i], eq);
        check("abs", &a, &ma.map(Vi32::abs), |i| a[i].wrapping_abs(), eq);
        check("shl", &a, &ma.map(|x| x << sh), |i| a[i].wrapping_shl(sh), eq);
        check("shr", &a, &ma.map(|x| x >> sh), |i| a[i].wrapping_shr(sh), eq);
        check("to_f32", &a, &ma.map(Vi32::to_f32), |i| a[i] as f32, same_f32);
        check("to_f64", &a, &ma.map(Vi32::to_f64), |i| f64::from(a[i]), same_f64);
        check("lt", &a, &ma.zip_map(&mb, |x, y| x.lt(y)), |i| a[i] < b[i], eq);
        check("ge", &a, &ma.zip_map(&mb, |x, y| x.ge(y)), |i| a[i] >= b[i], eq);
        check("eq", &a, &ma.zip_map(&mb, |x, y| x.eq(y)), |i| a[i] == b[i], eq);

        let ua: Vec<u32> = (0..s.len()).map(|_| r.u32_any()).collect();
        let ub: Vec<u32> = (0..s.len()).map(|_| r.u32_any()).collect();
        let (mua, mub) = (Multi::from_slice(&s, &ua).unwrap(), Multi::from_slice(&s, &ub).unwrap());
        type UBin = (&'static str, fn(Vu32, Vu32) -> Vu32, fn(u32, u32) -> u32);
        let ubinary: &[UBin] = &[
            ("u add", |x, y| x + y, u32::wrapping_add),
            ("u sub", |x, y| x - y, u32::wrapping_sub),
            ("u mul", |x, y| x * y, u32::wrapping_mul),
            ("u and", |x, y| x & y, |x, y| x & y),
            ("u xor", |x, y| x ^ y, |x, y| x ^ y),
            ("u min", Vu32::min, u32::min),
            ("u max", Vu32::max, u32::max),
        ];
        for (name, lane, scalar) in ubinary {
            check(name, &ua, &mua.zip_map(&mub, *lane), |i| scalar(ua[i], ub[i]), eq);
        }
        check("u shr", &ua, &mua.map(|x| x >> sh), |i| ua[i].wrapping_shr(sh), eq);
        check("u to_f32", &ua, &mua.map(Vu32::to_f32), |i| ua[i] as f32, same_f32);
        check("u lt", &ua, &mua.zip_map(&mub, |x, y| x.lt(y)), |i| ua[i] < ub[i], eq);
        check("u gt", &ua, &mua.zip_map(&mub, |x, y| x.gt(y)), |i| ua[i] > ub[i], eq);
    }

    #[test]
    fn masks_match_scalar(shape in shape(5000), seed in any::<u64>()) {
        let s = Space::new(&shape).unwrap();
        let mut r = Rng::new(seed);
        let a = r.mask(s.len());
        let b = r.mask(s.len());
        let (ma, mb) = (Multi::from_slice(&s, &a).unwrap(), Multi::from_slice(&s, &b).unwrap());
        check("and", &a, &(&ma & &mb), |i| a[i] & b[i], eq);
        check("or", &a, &(&ma | &mb), |i| a[i] | b[i], eq);
        check("xor", &a, &(&ma ^ &mb), |i| a[i] ^ b[i], eq);
        check("not", &a, &!&ma, |i| !a[i], eq);
        check("and_not", &a, &ma.zip_map(&mb, Vmask::and_not), |i| a[i] & !b[i], eq);
        prop_assert_eq!(ma.any(), a.iter().any(|&x| x));
        prop_assert_eq!(ma.all(), a.iter().all(|&x| x));
        prop_assert_eq!(ma.count(), a.iter().filter(|&&x| x).count() as u64);
    }

    #[test]
    fn vec3_ops_match_glam(shape in shape(3000), seed in any::<u64>()) {
        use glam::Vec3;
        let s = Space::new(&shape).unwrap();
        let mut r = Rng::new(seed);
        let mut v = || Vec3::new(r.unit() as f32 * 4.0 - 2.0, r.unit() as f32 * 4.0 - 2.0, r.unit() as f32 * 4.0 - 2.0);
        let a: Vec<Vec3> = (0..s.len()).map(|_| v()).collect();
        let b: Vec<Vec3> = (0..s.len()).map(|_| v()).collect();
        let (ma, mb) = (Multi::from_slice(&s, &a).unwrap(), Multi::from_slice(&s, &b).unwrap());
        prop_assert_eq!(ma.to_vec(), a.clone());
        // The lane dot product is fused (two FMAs), glam's is not: allow the difference in
        // rounding, a few ulps of the magnitudes involved.
        let close = |g: f32, w: f32, scale: f32| (g - w).abs() <= 4.0 * f32::EPSILON * scale;
        let dot = ma.zip_map(&mb, |x, y| x.dot(y)).to_vec();
        let len = ma.map(|x| x.length()).to_vec();
        let cross = ma.zip_map(&mb, |x, y| x.cross(y)).to_vec();
        let unit = ma.map(|x| x.normalize()).to_vec();
        let sum = ma.zip_map(&mb, |x, y| x + y * multic::Vf32::splat(0.5)).to_vec();
        for i in 0..s.len() {
            let scale = a[i].abs().dot(b[i].abs()) + 1e-30;
            prop_assert!(close(dot[i], a[i].dot(b[i]), scale), "dot {i}");
            prop_assert!(close(len[i], a[i].length(), a[i].length()), "length {i}");
            prop_assert!((cross[i] - a[i].cross(b[i])).abs().max_element() <= 4.0 * f32::EPSILON * scale, "cross {i}");
            prop_assert!((unit[i] - a[i].normalize()).abs().max_element() <= 4.0 * f32::EPSILON, "normalize {i}");
            prop_assert_eq!(sum[i], a[i] + b[i] * 0.5);
        }
    }
}

#[test]
fn lane_arrays_round_trip() {
    let a: [f32; multic::LANES] = core::array::from_fn(|i| i as f32 * 1.5);
    assert_eq!(Vf32::from_array(a).to_array(), a);
    assert_eq!(<Vf32 as Lane>::from_fn(|i| a[i]).extract(multic::LANES - 1), a[multic::LANES - 1]);
    let m: [bool; multic::LANES] = core::array::from_fn(|i| i % 3 == 0);
    assert_eq!(Vmask::from_array(m).to_array(), m);
    let d: [f64; multic::LANES] = core::array::from_fn(|i| i as f64 - 3.25);
    assert_eq!(Vf64::from_array(d).to_array(), d);
}
