//! `pow` for f32, written once for lanes ([`pow_f32_lanes`]) and for one value ([`pow_f32`]) with
//! the same operations in the same order, so a lane's result is the scalar one bit for bit.
//!
//! For a positive normal `x` and a finite `e`: `x = m 2^k` with `m` in `[sqrt(1/2), sqrt(2))`,
//! `log m = 2 atanh(s)`, `s = (m - 1) / (m + 1)`, by its series to `s^15` (relative error below
//! 1e-13), `t = e log2 x` in f64, and `2^t = 2^j exp((t - j) ln 2)`, `j` the nearest integer, by
//! the Taylor series to the twelfth power (below 2e-16); the product is rounded to f32 once.
//! With `|t|` at most 250 (beyond that the f32 result is 0 or infinity anyway, and `t` is
//! clamped), the f64 value before the rounding is within about 3e-12 of `x^e` relative, so
//! the result is `x^e` correctly rounded except within that distance of a halfway point between
//! two f32s, and never more than one unit in the last place off (tested against f64's `powf`).
//! Every other input (zero, negative, subnormal, infinite or NaN `x`; infinite or NaN `e`) goes
//! to Rust's `f32::powf`, lane by lane.

use crate::lanes::{LANES, Vf32, Vf64, Vi32, Vmask};

const LN_2: f64 = core::f64::consts::LN_2;
const LOG2_E: f64 = core::f64::consts::LOG2_E;
/// `sqrt(2)` rounded to f32 (the split point of the mantissa; any value near it would do).
const SQRT_2: f32 = core::f32::consts::SQRT_2;
/// `2 / (2 i + 1)`: `log m = s (c0 + c1 s^2 + c2 s^4 + ...)`.
const LOG_C: [f64; 8] = [2.0, 2.0 / 3.0, 2.0 / 5.0, 2.0 / 7.0, 2.0 / 9.0, 2.0 / 11.0, 2.0 / 13.0, 2.0 / 15.0];
/// `1 / i!`.
const EXP_C: [f64; 13] = [
    1.0,
    1.0,
    1.0 / 2.0,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5040.0,
    1.0 / 40320.0,
    1.0 / 362_880.0,
    1.0 / 3_628_800.0,
    1.0 / 39_916_800.0,
    1.0 / 479_001_600.0,
];
/// The largest `|e log2 x|` computed (see the module's notes).
const T_MAX: f64 = 250.0;

/// Whether `(x, e)` takes the polynomial path.
#[inline(always)]
fn ordinary(x: f32, e: f32) -> bool {
    (f32::MIN_POSITIVE..f32::INFINITY).contains(&x) && e.is_finite()
}

/// `x` to the power `e`, as [`pow_f32_lanes`] computes each lane.
#[must_use]
pub fn pow_f32(x: f32, e: f32) -> f32 {
    if !ordinary(x, e) {
        return x.powf(e);
    }
    let bits = x.to_bits() as i32;
    let mut k = (bits >> 23) - 127;
    let mut m = f32::from_bits(((bits & 0x007f_ffff) | 0x3f80_0000) as u32);
    if m > SQRT_2 {
        m *= 0.5;
        k += 1;
    }
    let m = f64::from(m);
    let s = (m - 1.0) / (m + 1.0);
    let z = s * s;
    let mut p = LOG_C[7];
    for &c in LOG_C[..7].iter().rev() {
        p = p.mul_add(z, c);
    }
    let lg = (s * p).mul_add(LOG2_E, f64::from(k));
    let t = (f64::from(e) * lg).clamp(-T_MAX, T_MAX);
    let j = (t + 0.5).floor();
    let u = (t - j) * LN_2;
    let mut q = EXP_C[12];
    for &c in EXP_C[..12].iter().rev() {
        q = q.mul_add(u, c);
    }
    // 2^j as two powers of two inside f32's normal range, each exact in f64.
    let j = j as i32;
    let (h, r) = (j >> 1, j - (j >> 1));
    let two = |i: i32| f64::from(f32::from_bits(((i + 127) << 23) as u32));
    (q * two(h) * two(r)) as f32
}

/// `x` to the power `e` in every lane, each lane [`pow_f32`] of its own values bit for bit.
///
/// Out of line (a kernel calls it rather than inlining its ~150 operations), and with the
/// dispatching backend it enters the copy of its code for the chosen instruction set itself
/// ([`crate::lanes::dispatch`]): a function the kernels' copies call is compiled once, for the
/// build's baseline, so without this a kernel's `pow` ran in SSE2 with a library call for each
/// lane's every fused multiply-add.
#[must_use]
pub fn pow_f32_lanes(x: Vf32, e: Vf32) -> Vf32 {
    crate::lanes::dispatch(
        #[inline(always)]
        || pow_lanes(x, e),
    )
}

/// [`pow_f32_lanes`]'s body, inlined into each instruction set's copy.
#[inline(always)]
fn pow_lanes(x: Vf32, e: Vf32) -> Vf32 {
    let ord: Vmask = x.ge(f32::MIN_POSITIVE) & x.lt(f32::INFINITY) & e.is_finite();
    let (xs, es) = (Vf32::select(ord, x, Vf32::splat(1.0)), Vf32::select(ord, e, Vf32::splat(0.0)));
    let bits = xs.to_bits();
    let k = (bits >> 23) - Vi32::splat(127);
    let m = Vf32::from_bits((bits & Vi32::splat(0x007f_ffff)) | Vi32::splat(0x3f80_0000));
    let big = m.gt(SQRT_2);
    let m = Vf32::select(big, m * 0.5, m).to_f64();
    let k = Vi32::select(big, k + Vi32::splat(1), k);
    let s = (m - 1.0) / (m + 1.0);
    let z = s * s;
    let mut p = Vf64::splat(LOG_C[7]);
    for &c in LOG_C[..7].iter().rev() {
        p = p.mul_add(z, Vf64::splat(c));
    }
    let lg = (s * p).mul_add(Vf64::splat(LOG2_E), k.to_f64());
    let t = (es.to_f64() * lg).max(Vf64::splat(-T_MAX)).min(Vf64::splat(T_MAX));
    let j = (t + 0.5).floor();
    let u = (t - j) * LN_2;
    let mut q = Vf64::splat(EXP_C[12]);
    for &c in EXP_C[..12].iter().rev() {
        q = q.mul_add(u, Vf64::splat(c));
    }
    let j = j.to_i32();
    let h = j >> 1;
    let r = j - h;
    let two = |i: Vi32| Vf32::from_bits((i + Vi32::splat(127)) << 23).to_f64();
    let out = (q * two(h) * two(r)).to_f32();
    if ord.all() {
        return out;
    }
    let (xa, ea) = (x.to_array(), e.to_array());
    let other = Vf32::from_array(core::array::from_fn::<f32, LANES, _>(|i| xa[i].powf(ea[i])));
    Vf32::select(ord, out, other)
}
