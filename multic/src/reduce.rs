//! Reductions: an operation applied to the values of the *active* VPs, condensed into one uni
//! value (MultiC's reduction operators).
//!
//! # Order of combination
//! The result never depends on the lane width or the thread count, because the association is a
//! fixed function of the VP index:
//! 1. VP `i` of block `b` (blocks of [`crate::BLOCK_VPS`] VPs) belongs to *virtual lane*
//!    `i % 32` ([`REDUCE_LANES`]), as if every machine had 32 lanes; each virtual lane
//!    accumulates its VPs in index order.
//! 2. The 32 virtual lanes of a block are combined by a fixed pairwise tree.
//! 3. Blocks are combined in block order on the calling thread.
//!
//! Integer and boolean reductions, max and min are associative and commutative, so for them this
//! only matters for speed; for float sums and products it makes the result bit-identical on
//! every machine.
//!
//! # Floating point
//! - [`Sum<f32>`] accumulates in f64 and rounds once at the end. With `S` the exact sum,
//!   `A = sum |x_i|`, `u32 = 2^-24` and `u64 = 2^-53`, the result `r` satisfies
//!   `|r - S| <= u32 |S| + 72 u64 A` (each virtual lane adds at most 32 terms, the lane tree is
//!   5 deep, and blocks are added with Neumaier's compensation). A set such as `1e8, 1, -1e8`
//!   shuffled (condition number ~1e8) comes out exact; a naive f32 running sum loses it all.
//! - [`Sum<f64>`] uses Neumaier's compensated summation in every virtual lane and across lanes
//!   and blocks: `|r - S| <= 2 u64 |S| + 4 n u64^2 A` for `n` VPs. An infinite term gives an
//!   infinite sum; infinities of both signs give NaN.
//! - [`Product`] of f32 multiplies in f64 (relative error `<= n u64 + u32`); of f64, plainly
//!   (relative error `<= n u64`, the usual bound).
//! - [`Subtract`] is the negated sum and [`Divide`] the reciprocal of the product (MultiC's `-=`
//!   and `/=` reductions: `u -= multi` is `u + Subtract`, `u /= multi` is `u * Divide`).
//! - Every max / min reduction has one rule, IEEE 754's `maximum` / `minimum`: NaN if any active
//!   VP holds NaN, and `-0.0 < +0.0`. So [`Max`] and [`Min`] of floats are NaN then, and
//!   [`ArgMax`] / [`ArgMin`] report a NaN and the lowest VP index holding one (as NumPy's
//!   `argmax` does); otherwise the lowest VP index among equal values (`+0.0` beats `-0.0` for
//!   the max, `-0.0` wins the min).
//! - A reduction over no active VP yields the operation's identity: 0 for sums, 1 for products,
//!   `-inf` / `+inf` (or the integer type's MIN / MAX) for max / min, `true` for and, `false` for
//!   or and xor, and `None` for arg-reductions.
//!
//! Inactive VPs never take part: whatever they hold (NaN and infinity included) is replaced by
//! the identity before it reaches an accumulator.

use core::marker::PhantomData;

use crate::exec::Ctx;
pub use crate::exec::Reduction;
use crate::lanes::{LANES, MAX_LANES, Vf32, Vf64, Vi32, Vkey64, Vmask, Vu32};

/// Virtual lanes of the canonical order: as if every machine had 32 lanes. Wider than any
/// build's chunk, so that each build keeps at least two independent accumulators (two chains of
/// dependent additions overlap their latencies).
pub const REDUCE_LANES: usize = 2 * MAX_LANES;

/// Accumulator slots per block: chunk `k` of a block feeds slot `k % SLOTS`, so that slot `s`,
/// lane `l` is virtual lane `s * LANES + l` of the canonical `REDUCE_LANES`.
const SLOTS: usize = REDUCE_LANES / LANES;
const _: () = assert!(crate::space::BLOCK_VPS.is_multiple_of(REDUCE_LANES));

macro_rules! marker {
    ($($(#[$doc:meta])* $name:ident),*) => {$(
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, Default)]
        pub struct $name<T>(PhantomData<fn() -> T>);
        impl<T> $name<T> {
            /// The reduction.
            #[must_use]
            pub const fn new() -> Self { $name(PhantomData) }
        }
    )*};
}
marker!(
    /// Sum (`+=`).
    Sum,
    /// Negated sum (`-=`): the amount a uni decreases by.
    Subtract,
    /// Product (`*=`).
    Product,
    /// Reciprocal of the product (`/=`): the factor a uni is multiplied by.
    Divide,
    /// Maximum (`>?=`).
    Max,
    /// Minimum (`<?=`).
    Min,
    /// Bitwise or logical and (`&=`).
    And,
    /// Bitwise or logical or (`|=`).
    Or,
    /// Bitwise or logical exclusive or (`^=`).
    Xor,
    /// Maximum with the lowest VP index holding it.
    ArgMax,
    /// Minimum with the lowest VP index holding it.
    ArgMin
);

/// Number of active VPs where a mask holds.
#[derive(Clone, Copy, Debug, Default)]
pub struct Count;
impl Count {
    /// The reduction.
    #[must_use]
    pub const fn new() -> Self {
        Count
    }
}

// ---------------------------------------------------------------------------------------------
// Float sums and products.

/// Per-slot f64 accumulators of one block. The slots rotate after every chunk, so that the
/// current one is always `v[0]`: indexing by `slot % SLOTS` would force the array into memory.
#[derive(Clone, Copy)]
pub struct SlotLanes {
    v: [Vf64; SLOTS],
    n: usize,
}

impl SlotLanes {
    #[inline(always)]
    fn new(x: f64) -> SlotLanes {
        SlotLanes { v: [Vf64::splat(x); SLOTS], n: 0 }
    }
    /// Moves on to the next chunk's slot.
    #[inline(always)]
    fn advance(&mut self) {
        self.v.rotate_left(1);
        self.n += 1;
    }
    /// The canonical virtual lanes: after `n` rotations, position `p` holds slot `(p + n) %
    /// SLOTS`.
    fn virtual_lanes(&self) -> [f64; REDUCE_LANES] {
        let mut out = [0.0; REDUCE_LANES];
        for (p, a) in self.v.iter().enumerate() {
            let slot = (p + self.n) % SLOTS;
            out[slot * LANES..(slot + 1) * LANES].copy_from_slice(&a.to_array());
        }
        out
    }
}

/// Combines the virtual lanes by a fixed pairwise tree: adjacent pairs, then pairs of pairs.
/// For a power-of-two count this is the recursive halving tree, written as loops that LLVM
/// unrolls.
#[inline(always)]
fn pairwise(mut v: [f64; REDUCE_LANES], op: impl Fn(f64, f64) -> f64) -> f64 {
    const _: () = assert!(REDUCE_LANES.is_power_of_two());
    let mut len = REDUCE_LANES;
    while len > 1 {
        len /= 2;
        for i in 0..len {
            v[i] = op(v[2 * i], v[2 * i + 1]);
        }
    }
    v[0]
}

/// Neumaier's step: adds `x` to the running sum `s`, collecting the rounding error in `c`.
#[inline(always)]
fn neumaier(s: &mut f64, c: &mut f64, x: f64) {
    let t = *s + x;
    *c += if s.abs() >= x.abs() { (*s - t) + x } else { (x - t) + *s };
    *s = t;
}

/// Final value of a compensated sum; an infinite or NaN running sum is the answer as it is
/// (its compensation would be NaN).
#[inline(always)]
fn neumaier_result(s: f64, c: f64) -> f64 {
    if s.is_finite() { s + c } else { s }
}

/// Sums block partials with compensation, in block order.
fn combine_compensated(parts: impl Iterator<Item = (f64, f64)>) -> f64 {
    let (mut s, mut c) = (0.0, 0.0);
    for (ps, pc) in parts {
        neumaier(&mut s, &mut c, ps);
        c += pc;
    }
    neumaier_result(s, c)
}

impl Reduction for Sum<f32> {
    type Input = (Vf32, Vmask);
    type Acc = SlotLanes;
    type Partial = f64;
    type Output = f32;
    #[inline(always)]
    fn init(&self) -> Self::Acc {
        SlotLanes::new(0.0)
    }
    #[inline(always)]
    fn accumulate(&self, acc: &mut Self::Acc, _slot: usize, c: &Ctx<'_>, (v, m): (Vf32, Vmask)) {
        let x = Vf32::select(m & c.active(), v, Vf32::splat(0.0));
        acc.v[0] += x.to_f64();
        acc.advance();
    }
    fn finish_block(&self, acc: Self::Acc) -> f64 {
        pairwise(acc.virtual_lanes(), |a, b| a + b)
    }
    fn combine(&self, p: &[f64]) -> f32 {
        combine_compensated(p.iter().map(|&s| (s, 0.0))) as f32
    }
}

/// Neumaier accumulator for f64 lanes.
#[derive(Clone, Copy)]
pub struct CompensatedLanes {
    s: SlotLanes,
    c: SlotLanes,
}

impl Reduction for Sum<f64> {
    type Input = (Vf64, Vmask);
    type Acc = CompensatedLanes;
    type Partial = (f64, f64);
    type Output = f64;
    #[inline(always)]
    fn init(&self) -> Self::Acc {
        CompensatedLanes { s: SlotLanes::new(0.0), c: SlotLanes::new(0.0) }
    }
    #[inline(always)]
    fn accumulate(&self, acc: &mut Self::Acc, _slot: usize, c: &Ctx<'_>, (v, m): (Vf64, Vmask)) {
        let x = Vf64::select(m & c.active(), v, Vf64::splat(0.0));
        Vf64::neumaier_step(&mut acc.s.v[0], &mut acc.c.v[0], x);
        acc.s.advance();
        acc.c.advance();
    }
    fn finish_block(&self, acc: Self::Acc) -> (f64, f64) {
        // Combine the (sum, compensation) pairs of the virtual lanes by the same pairwise tree.
        let (mut s, mut c) = (acc.s.virtual_lanes(), acc.c.virtual_lanes());
        let mut len = REDUCE_LANES;
        while len > 1 {
            len /= 2;
            for i in 0..len {
                let (mut t, mut e) = (s[2 * i], c[2 * i] + c[2 * i + 1]);
                neumaier(&mut t, &mut e, s[2 * i + 1]);
                s[i] = t;
                c[i] = e;
            }
        }
        (s[0], c[0])
    }
    fn combine(&self, p: &[(f64, f64)]) -> f64 {
        combine_compensated(p.iter().copied())
    }
}

impl Reduction for Product<f32> {
    type Input = (Vf32, Vmask);
    type Acc = SlotLanes;
    type Partial = f64;
    type Output = f32;
    #[inline(always)]
    fn init(&self) -> Self::Acc {
        SlotLanes::new(1.0)
    }
    #[inline(always)]
    fn accumulate(&self, acc: &mut Self::Acc, _slot: usize, c: &Ctx<'_>, (v, m): (Vf32, Vmask)) {
        let x = Vf32::select(m & c.active(), v, Vf32::splat(1.0));
        acc.v[0] *= x.to_f64();
        acc.advance();
    }
    fn finish_block(&self, acc: Self::Acc) -> f64 {
        pairwise(acc.virtual_lanes(), |a, b| a * b)
    }
    fn combine(&self, p: &[f64]) -> f32 {
        p.iter().product::<f64>() as f32
    }
}

impl Reduction for Product<f64> {
    type Input = (Vf64, Vmask);
    type Acc = SlotLanes;
    type Partial = f64;
    type Output = f64;
    #[inline(always)]
    fn init(&self) -> Self::Acc {
        SlotLanes::new(1.0)
    }
    #[inline(always)]
    fn accumulate(&self, acc: &mut Self::Acc, _slot: usize, c: &Ctx<'_>, (v, m): (Vf64, Vmask)) {
        acc.v[0] *= Vf64::select(m & c.active(), v, Vf64::splat(1.0));
        acc.advance();
    }
    fn finish_block(&self, acc: Self::Acc) -> f64 {
        pairwise(acc.virtual_lanes(), |a, b| a * b)
    }
    fn combine(&self, p: &[f64]) -> f64 {
        p.iter().product()
    }
}

macro_rules! derived_float {
    ($($t:ty),*) => {$(
        impl Reduction for Subtract<$t> {
            type Input = <Sum<$t> as Reduction>::Input;
            type Acc = <Sum<$t> as Reduction>::Acc;
            type Partial = <Sum<$t> as Reduction>::Partial;
            type Output = $t;
            #[inline(always)]
            fn init(&self) -> Self::Acc { Sum::<$t>::new().init() }
            #[inline(always)]
            fn accumulate(&self, acc: &mut Self::Acc, slot: usize, c: &Ctx<'_>, input: Self::Input) {
                Sum::<$t>::new().accumulate(acc, slot, c, input)
            }
            fn finish_block(&self, acc: Self::Acc) -> Self::Partial { Sum::<$t>::new().finish_block(acc) }
            fn combine(&self, p: &[Self::Partial]) -> $t { -Sum::<$t>::new().combine(p) }
        }
        impl Reduction for Divide<$t> {
            type Input = <Product<$t> as Reduction>::Input;
            type Acc = <Product<$t> as Reduction>::Acc;
            type Partial = <Product<$t> as Reduction>::Partial;
            type Output = $t;
            #[inline(always)]
            fn init(&self) -> Self::Acc { Product::<$t>::new().init() }
            #[inline(always)]
            fn accumulate(&self, acc: &mut Self::Acc, slot: usize, c: &Ctx<'_>, input: Self::Input) {
                Product::<$t>::new().accumulate(acc, slot, c, input)
            }
            fn finish_block(&self, acc: Self::Acc) -> Self::Partial { Product::<$t>::new().finish_block(acc) }
            fn combine(&self, p: &[Self::Partial]) -> $t {
                // The product of f32 terms is held in f64 until here; take its reciprocal there.
                (1.0 / p.iter().product::<f64>()) as $t
            }
        }
    )*};
}
derived_float!(f32, f64);

// ---------------------------------------------------------------------------------------------
// Integer and boolean reductions (associative and commutative: one accumulator per block).

macro_rules! int_reductions {
    ($t:ty, $l:ident) => {
        int_reduction!(Sum, $t, $l, 0, |a: $l, x: $l| a + x, |a: $t, b: $t| a.wrapping_add(b));
        int_reduction!(Product, $t, $l, 1, |a: $l, x: $l| a * x, |a: $t, b: $t| a.wrapping_mul(b));
        int_reduction!(Max, $t, $l, <$t>::MIN, |a: $l, x: $l| a.max(x), |a: $t, b: $t| a.max(b));
        int_reduction!(Min, $t, $l, <$t>::MAX, |a: $l, x: $l| a.min(x), |a: $t, b: $t| a.min(b));
        int_reduction!(And, $t, $l, !0, |a: $l, x: $l| a & x, |a: $t, b: $t| a & b);
        int_reduction!(Or, $t, $l, 0, |a: $l, x: $l| a | x, |a: $t, b: $t| a | b);
        int_reduction!(Xor, $t, $l, 0, |a: $l, x: $l| a ^ x, |a: $t, b: $t| a ^ b);
        impl Reduction for Subtract<$t> {
            type Input = ($l, Vmask);
            type Acc = $l;
            type Partial = $t;
            type Output = $t;
            #[inline(always)]
            fn init(&self) -> $l {
                Sum::<$t>::new().init()
            }
            #[inline(always)]
            fn accumulate(&self, acc: &mut $l, slot: usize, c: &Ctx<'_>, input: ($l, Vmask)) {
                Sum::<$t>::new().accumulate(acc, slot, c, input)
            }
            fn finish_block(&self, acc: $l) -> $t {
                Sum::<$t>::new().finish_block(acc)
            }
            fn combine(&self, p: &[$t]) -> $t {
                (0 as $t).wrapping_sub(Sum::<$t>::new().combine(p))
            }
        }
    };
}
macro_rules! int_reduction {
    ($name:ident, $t:ty, $l:ident, $id:expr, $lane_op:expr, $op:expr) => {
        impl Reduction for $name<$t> {
            type Input = ($l, Vmask);
            type Acc = $l;
            type Partial = $t;
            type Output = $t;
            #[inline(always)]
            fn init(&self) -> $l {
                $l::splat($id)
            }
            #[inline(always)]
            fn accumulate(&self, acc: &mut $l, _slot: usize, c: &Ctx<'_>, (v, m): ($l, Vmask)) {
                let x = $l::select(m & c.active(), v, $l::splat($id));
                *acc = ($lane_op)(*acc, x);
            }
            fn finish_block(&self, acc: $l) -> $t {
                acc.to_array().into_iter().fold($id, $op)
            }
            fn combine(&self, p: &[$t]) -> $t {
                p.iter().copied().fold($id, $op)
            }
        }
    };
}
int_reductions!(i32, Vi32);
int_reductions!(u32, Vu32);

macro_rules! bool_reduction {
    ($name:ident, $id:expr, $lane:expr, $op:expr) => {
        impl Reduction for $name<bool> {
            type Input = (Vmask, Vmask);
            type Acc = Vmask;
            type Partial = bool;
            type Output = bool;
            #[inline(always)]
            fn init(&self) -> Vmask {
                Vmask::splat($id)
            }
            #[inline(always)]
            fn accumulate(&self, acc: &mut Vmask, _slot: usize, c: &Ctx<'_>, (v, m): (Vmask, Vmask)) {
                let x = Vmask::select(m & c.active(), v, Vmask::splat($id));
                *acc = ($lane)(*acc, x);
            }
            fn finish_block(&self, acc: Vmask) -> bool {
                acc.to_array().into_iter().fold($id, $op)
            }
            fn combine(&self, p: &[bool]) -> bool {
                p.iter().copied().fold($id, $op)
            }
        }
    };
}
bool_reduction!(And, true, |a: Vmask, x: Vmask| a & x, |a: bool, b: bool| a & b);
bool_reduction!(Or, false, |a: Vmask, x: Vmask| a | x, |a: bool, b: bool| a | b);
bool_reduction!(Xor, false, |a: Vmask, x: Vmask| a ^ x, |a: bool, b: bool| a ^ b);

impl Reduction for Count {
    type Input = (Vmask, Vmask);
    type Acc = u64;
    type Partial = u64;
    type Output = u64;
    #[inline(always)]
    fn init(&self) -> u64 {
        0
    }
    #[inline(always)]
    fn accumulate(&self, acc: &mut u64, _slot: usize, c: &Ctx<'_>, (v, m): (Vmask, Vmask)) {
        *acc += u64::from((v & m & c.active()).count());
    }
    fn finish_block(&self, acc: u64) -> u64 {
        acc
    }
    fn combine(&self, p: &[u64]) -> u64 {
        p.iter().sum()
    }
}

// ---------------------------------------------------------------------------------------------
// Float max / min by total-order keys.

/// Maps f32 bits to an i32 whose integer order is IEEE 754's total order (`-0 < +0`).
#[inline(always)]
fn key32(v: Vf32) -> Vi32 {
    let b = v.to_bits();
    b ^ ((b >> 31) & Vi32::splat(i32::MAX))
}
#[inline(always)]
fn unkey32(k: i32) -> f32 {
    f32::from_bits((k ^ ((k >> 31) & i32::MAX)) as u32)
}
#[inline(always)]
fn key64(v: f64) -> i64 {
    let b = v.to_bits() as i64;
    b ^ ((b >> 63) & i64::MAX)
}
#[inline(always)]
fn unkey64(k: i64) -> f64 {
    f64::from_bits((k ^ ((k >> 63) & i64::MAX)) as u64)
}

/// Accumulator of a float max or min: best key per lane, and whether a NaN was seen.
#[derive(Clone, Copy)]
pub struct ExtremumLanes<K> {
    key: K,
    nan: Vmask,
}

macro_rules! f32_extremum {
    ($name:ident, $id:expr, $pick:ident) => {
        impl Reduction for $name<f32> {
            type Input = (Vf32, Vmask);
            type Acc = ExtremumLanes<Vi32>;
            type Partial = (i32, bool);
            type Output = f32;
            #[inline(always)]
            fn init(&self) -> Self::Acc {
                ExtremumLanes { key: key32(Vf32::splat($id)), nan: Vmask::none_set() }
            }
            #[inline(always)]
            fn accumulate(&self, acc: &mut Self::Acc, _slot: usize, c: &Ctx<'_>, (v, m): (Vf32, Vmask)) {
                let m = m & c.active();
                acc.nan |= m & v.is_nan();
                let k = Vi32::select(m, key32(v), key32(Vf32::splat($id)));
                acc.key = acc.key.$pick(k);
            }
            fn finish_block(&self, acc: Self::Acc) -> (i32, bool) {
                (
                    acc.key.to_array().into_iter().fold(key32(Vf32::splat($id)).to_array()[0], <i32>::$pick),
                    acc.nan.any(),
                )
            }
            fn combine(&self, p: &[(i32, bool)]) -> f32 {
                if p.iter().any(|x| x.1) {
                    return f32::NAN;
                }
                unkey32(p.iter().map(|x| x.0).fold(key32(Vf32::splat($id)).to_array()[0], <i32>::$pick))
            }
        }
    };
}
f32_extremum!(Max, f32::NEG_INFINITY, max);
f32_extremum!(Min, f32::INFINITY, min);

macro_rules! f64_extremum {
    ($name:ident, $id:expr, $pick:ident) => {
        impl Reduction for $name<f64> {
            type Input = (Vf64, Vmask);
            type Acc = ExtremumLanes<Vkey64>;
            type Partial = (i64, bool);
            type Output = f64;
            #[inline(always)]
            fn init(&self) -> Self::Acc {
                ExtremumLanes { key: Vkey64::splat(key64($id)), nan: Vmask::none_set() }
            }
            #[inline(always)]
            fn accumulate(&self, acc: &mut Self::Acc, _slot: usize, c: &Ctx<'_>, (v, m): (Vf64, Vmask)) {
                let m = m & c.active();
                acc.nan |= m & v.is_nan();
                let k = Vkey64::select(m, Vkey64::of(v), Vkey64::splat(key64($id)));
                acc.key = acc.key.$pick(k);
            }
            fn finish_block(&self, acc: Self::Acc) -> (i64, bool) {
                (acc.key.to_array().into_iter().fold(key64($id), <i64>::$pick), acc.nan.any())
            }
            fn combine(&self, p: &[(i64, bool)]) -> f64 {
                if p.iter().any(|x| x.1) {
                    return f64::NAN;
                }
                unkey64(p.iter().map(|x| x.0).fold(key64($id), <i64>::$pick))
            }
        }
    };
}
f64_extremum!(Max, f64::NEG_INFINITY, max);
f64_extremum!(Min, f64::INFINITY, min);

// ---------------------------------------------------------------------------------------------
// Arg-reductions.

/// Accumulator of an arg-reduction: best key and its VP index per lane, and whether any lane
/// took a value.
#[derive(Clone, Copy)]
pub struct ArgLanes {
    key: Vi32,
    index: Vi32,
    seen: Vmask,
}

/// Picks the better of two (key, index) candidates: higher (or lower) key, then lower index.
#[inline(always)]
fn better(max: bool, a: (i32, i32), b: (i32, i32)) -> (i32, i32) {
    let b_wins = if max { b.0 > a.0 } else { b.0 < a.0 };
    if b_wins || (b.0 == a.0 && b.1 < a.1) { b } else { a }
}

macro_rules! arg_reduction {
    ($name:ident, $t:ty, $l:ident, $max:expr, $key:expr, $unkey:expr, $nan:expr) => {
        impl Reduction for $name<$t> {
            type Input = ($l, Vmask);
            type Acc = ArgLanes;
            type Partial = Option<(i32, i32)>;
            type Output = Option<($t, usize)>;
            #[inline(always)]
            fn init(&self) -> ArgLanes {
                ArgLanes { key: Vi32::splat(0), index: Vi32::splat(0), seen: Vmask::none_set() }
            }
            #[inline(always)]
            fn accumulate(&self, acc: &mut ArgLanes, _slot: usize, c: &Ctx<'_>, (v, m): ($l, Vmask)) {
                let m = m & c.active();
                // A NaN outranks every value (the key of a NaN, which unkeys to NaN), so the
                // lowest index holding one wins.
                let nan_key = Vi32::splat(if $max { i32::MAX } else { i32::MIN });
                let k = Vi32::select(($nan)(v), nan_key, ($key)(v));
                // VPs reach a lane in increasing index, so a strict improvement keeps the
                // lowest index among equals.
                let improves = if $max { k.gt(acc.key) } else { k.lt(acc.key) };
                let take = m & (improves | !acc.seen);
                acc.key = Vi32::select(take, k, acc.key);
                acc.index = Vi32::select(take, c.vp_index(), acc.index);
                acc.seen |= m;
            }
            fn finish_block(&self, acc: ArgLanes) -> Option<(i32, i32)> {
                let (k, i, s) = (acc.key.to_array(), acc.index.to_array(), acc.seen.to_array());
                (0..LANES).filter(|&l| s[l]).map(|l| (k[l], i[l])).reduce(|a, b| better($max, a, b))
            }
            fn combine(&self, p: &[Option<(i32, i32)>]) -> Option<($t, usize)> {
                p.iter()
                    .flatten()
                    .copied()
                    .reduce(|a, b| better($max, a, b))
                    .map(|(k, i)| (($unkey)(k), i as usize))
            }
        }
    };
}
arg_reduction!(ArgMax, f32, Vf32, true, key32, unkey32, |v: Vf32| v.is_nan());
arg_reduction!(ArgMin, f32, Vf32, false, key32, unkey32, |v: Vf32| v.is_nan());
arg_reduction!(ArgMax, i32, Vi32, true, |v: Vi32| v, |k: i32| k, |_v: Vi32| Vmask::none_set());
arg_reduction!(ArgMin, i32, Vi32, false, |v: Vi32| v, |k: i32| k, |_v: Vi32| Vmask::none_set());

// ---------------------------------------------------------------------------------------------
// Several reductions in one pass.

impl Reduction for () {
    type Input = ();
    type Acc = ();
    type Partial = ();
    type Output = ();
    #[inline(always)]
    fn init(&self) {}
    #[inline(always)]
    fn accumulate(&self, (): &mut (), _: usize, _: &Ctx<'_>, (): ()) {}
    fn finish_block(&self, (): ()) {}
    fn combine(&self, _: &[()]) {}
}

macro_rules! tuple_reduction {
    ($($t:ident $i:tt),*) => {
        /// Several reductions fed by one pass; each sees its own input.
        impl<$($t: Reduction),*> Reduction for ($($t,)*)
        where
            $($t::Partial: Clone,)*
        {
            type Input = ($($t::Input,)*);
            type Acc = ($($t::Acc,)*);
            type Partial = ($($t::Partial,)*);
            type Output = ($($t::Output,)*);
            #[inline(always)]
            fn init(&self) -> Self::Acc { ($(self.$i.init(),)*) }
            #[inline(always)]
            fn accumulate(&self, acc: &mut Self::Acc, slot: usize, ctx: &Ctx<'_>, input: Self::Input) {
                $(self.$i.accumulate(&mut acc.$i, slot, ctx, input.$i);)*
            }
            fn finish_block(&self, acc: Self::Acc) -> Self::Partial { ($(self.$i.finish_block(acc.$i),)*) }
            fn combine(&self, p: &[Self::Partial]) -> Self::Output {
                ($(self.$i.combine(&p.iter().map(|p| p.$i.clone()).collect::<Vec<_>>()),)*)
            }
        }
    };
}
tuple_reduction!(A 0);
tuple_reduction!(A 0, B 1);
tuple_reduction!(A 0, B 1, C 2);
tuple_reduction!(A 0, B 1, C 2, D 3);
tuple_reduction!(A 0, B 1, C 2, D 3, E 4);
tuple_reduction!(A 0, B 1, C 2, D 3, E 4, F 5);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_follow_total_order() {
        let vals = [f32::NEG_INFINITY, -1e30, -1.0, -1e-45, -0.0, 0.0, 1e-45, 1.0, 1e30, f32::INFINITY];
        let keys: Vec<i32> = vals.iter().map(|&v| key32(Vf32::splat(v)).to_array()[0]).collect();
        assert!(keys.windows(2).all(|w| w[0] < w[1]), "{keys:?}");
        for &v in &vals {
            assert_eq!(unkey32(key32(Vf32::splat(v)).to_array()[0]).to_bits(), v.to_bits());
            assert_eq!(unkey64(key64(f64::from(v))).to_bits(), f64::from(v).to_bits());
        }
    }
}
