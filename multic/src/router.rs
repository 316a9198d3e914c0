//! The router: per-VP indices into memory. A **gather** reads, for each active VP, the element
//! of a slice its own index names ([`Table::gather`]); a **send** writes or combines each active
//! VP's value into the element its index names ([`Sends`], an [`Updates`] of a pass).
//!
//! MultiC and C* had router get and send; ISPC has gathers and scatters. Here both are
//! bounds-checked: an active VP whose index lies outside the slice panics with the index, the
//! slice's length and the VP, before anything is read or written; inactive VPs touch nothing.
//!
//! # Order of combination
//! Values that meet at one element combine in a fixed order, whatever the lanes and threads:
//! within each block of [`crate::BLOCK_VPS`] VPs, in VP order (a VP that sends more than once, in
//! a loop, in the order it sent); then each block's combined value into the element, blocks in
//! order: `t[i] = (t[i] op B0) op B1 ...` with `Bk = v1 op v2 op ...` over block k's values.
//! For integer operations and booleans, which are exact, associative and commutative, the order
//! cannot show. For floats it makes the result bit-identical on every machine (sums and products
//! round at each step as a running scalar sum in that order would; max and min follow the
//! reductions' rule: NaN if any value is NaN, `-0.0 < +0.0`). A plain send ([`Set`]) leaves the
//! value of the last VP in that order (the highest VP index, its last send).

use core::cell::{Cell, UnsafeCell};
use core::marker::PhantomData;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::exec::{Ctx, Updates};
use crate::lanes::{FlatLane, LANES, Lane, Vf32, Vf64, Vi32, Vmask, Vu32};
use crate::multi::{Elem, Multi};
use crate::space::{BLOCK_VPS, Space};
use crate::vec3::{DVec3v, Vec3v};

/// Reports an active VP's index that lies outside a table.
#[cold]
#[inline(never)]
#[track_caller]
fn out_of_bounds(what: &str, len: usize, idx: Vi32, bad: Vmask, vp_base: usize) -> ! {
    let l = bad.bitmask().trailing_zeros() as usize;
    let i = idx.to_array()[l];
    panic!("index {i} out of bounds of {what} (length {len}) at VP {}", vp_base + l)
}

/// The active lanes of `mask` whose index is not in `0..len`.
#[inline(always)]
fn outside(idx: Vi32, len: usize, mask: Vmask) -> Vmask {
    // Negative indices are huge as u32, so one unsigned comparison checks both ends.
    let len = u32::try_from(len).unwrap_or(u32::MAX);
    mask & !idx.to_u32_bits().lt(len)
}

/// Per active lane `l`, element `idx[l]` of a multi array's lane `l` (`a[i]` with a multi index:
/// a gather from the array, each VP reading its own lane of the element it names); inactive
/// lanes read the default and are not checked.
///
/// # Panics
/// If an active lane's index is outside `0..N`, naming the array (`what`) and the VP.
#[inline(always)]
#[track_caller]
pub fn array_get<L: FlatLane, const N: usize>(
    a: &[L; N],
    idx: Vi32,
    mask: Vmask,
    vp_base: usize,
    what: &str,
) -> L {
    let bad = outside(idx, N, mask);
    if bad.any() {
        out_of_bounds(what, N, idx, bad, vp_base);
    }
    let at = idx * (LANES as i32) + Vi32::iota();
    // SAFETY: `idx[l] < N` for every selected lane (checked above), so `idx[l] * LANES + l` is
    // inside the `N * LANES` stored elements of `a` (a `FlatLane` is exactly `LANES` of them).
    unsafe { L::gather_unchecked(a.as_ptr().cast::<L::Stored>(), at, mask.bitmask(), L::default()) }
}

/// Per active lane `l`, `a[idx[l]]`'s lane `l` set to `v`'s (`a[i] = v` with a multi index: a
/// scatter, each VP writing its own lane, so no two lanes meet); inactive lanes write nothing.
///
/// # Panics
/// If an active lane's index is outside `0..N` (nothing is written then).
#[inline(always)]
#[track_caller]
pub fn array_set<L: FlatLane, const N: usize>(
    a: &mut [L; N],
    idx: Vi32,
    v: L,
    mask: Vmask,
    vp_base: usize,
    what: &str,
) {
    let bad = outside(idx, N, mask);
    if bad.any() {
        out_of_bounds(what, N, idx, bad, vp_base);
    }
    let at = idx * (LANES as i32) + Vi32::iota();
    // SAFETY: as in `array_get`; the selected lanes' positions are distinct (lane `l` writes
    // position `l` of its element).
    unsafe { v.scatter_unchecked(a.as_mut_ptr().cast::<L::Stored>(), at, mask.bitmask()) }
}

/// An element type a kernel can gather from a slice of: `table[i]` with a multi index.
pub trait Table: Elem {
    /// Lane `l` is `table[idx[l]]` where `mask` is set, and the type's default elsewhere.
    ///
    /// # Panics
    /// If an active lane's index is negative or not less than `table.len()`; `what` names the
    /// table in the message (e.g. "`weights` in kernel `smooth`").
    #[track_caller]
    fn gather(table: &[Self], idx: Vi32, mask: Vmask, vp_base: usize, what: &str) -> Self::Lanes;
}

macro_rules! flat_table {
    ($($t:ty),*) => {$(
        impl Table for $t {
            #[inline(always)]
            #[track_caller]
            fn gather(table: &[$t], idx: Vi32, mask: Vmask, vp_base: usize, what: &str) -> Self::Lanes {
                let bad = outside(idx, table.len(), mask);
                if bad.any() {
                    out_of_bounds(what, table.len(), idx, bad, vp_base);
                }
                // SAFETY: every selected lane's index is in bounds, as just checked.
                unsafe {
                    FlatLane::gather_unchecked(table.as_ptr(), idx, mask.bitmask(), Default::default())
                }
            }
        }
    )*};
}
flat_table!(f32, f64, i32, u32);

macro_rules! vec_table {
    ($t:ty, $v:ident, $c:ty, $f:ident) => {
        impl Table for $t {
            #[inline(always)]
            #[track_caller]
            fn gather(table: &[$t], idx: Vi32, mask: Vmask, vp_base: usize, what: &str) -> $v {
                let bad = outside(idx, table.len(), mask);
                if bad.any() {
                    out_of_bounds(what, table.len(), idx, bad, vp_base);
                }
                let bits = mask.bitmask();
                let p = table.as_ptr().cast::<$c>();
                if table.len() <= (i32::MAX / 3) as usize {
                    // Components by stride 3: glam's vectors are three packed components.
                    let at = idx * 3;
                    // SAFETY: `i < len` for every selected lane, so `3 i + 2 < 3 len` (which fits
                    // in i32), inside the table's components.
                    unsafe {
                        let z = <$f>::default();
                        $v {
                            x: FlatLane::gather_unchecked(p, at, bits, z),
                            y: FlatLane::gather_unchecked(p.add(1), at, bits, z),
                            z: FlatLane::gather_unchecked(p.add(2), at, bits, z),
                        }
                    }
                } else {
                    let i = idx.to_array();
                    let get =
                        |l: usize| if bits >> l & 1 != 0 { table[i[l] as usize] } else { <$t>::default() };
                    let a: [$t; LANES] = core::array::from_fn(get);
                    $v {
                        x: <$f>::from_fn(|l| a[l].x),
                        y: <$f>::from_fn(|l| a[l].y),
                        z: <$f>::from_fn(|l| a[l].z),
                    }
                }
            }
        }
    };
}
vec_table!(glam::Vec3, Vec3v, f32, Vf32);
vec_table!(glam::DVec3, DVec3v, f64, Vf64);

/// How a send combines the values that meet at one element (see the module's order).
pub trait SendOp<T: Elem>: Send + Sync + 'static {
    /// Exact, associative and commutative on `T`: the order of combination cannot show, so
    /// values may be combined as they come.
    const EXACT: bool;
    /// The value that changes nothing.
    fn identity() -> T;
    /// `a` then `b`.
    fn combine(a: T, b: T) -> T;
    /// [`SendOp::combine`] lane by lane.
    #[inline(always)]
    fn combine_lanes(a: T::Lanes, b: T::Lanes) -> T::Lanes {
        let (x, y) = (a.to_array(), b.to_array());
        <T::Lanes as Lane>::from_fn(|l| Self::combine(x[l], y[l]))
    }
    /// `k >= 1` copies of `c` combined, where that has a closed form (exact operations): it
    /// lets a block count the uni values it sends to a short target instead of sending them.
    fn repeated(c: T, k: u32) -> Option<T> {
        let _ = (c, k);
        None
    }
}

macro_rules! op_marker {
    ($($(#[$doc:meta])* $name:ident),*) => {$(
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, Default)]
        pub struct $name;
    )*};
}
op_marker!(
    /// `t[i] += v`: a sum (wrapping for integers).
    Add,
    /// `t[i] *= v`: a product (wrapping for integers).
    Mul,
    /// `t[i] >?= v`: the largest.
    Max,
    /// `t[i] <?= v`: the smallest.
    Min,
    /// `t[i] &= v`.
    And,
    /// `t[i] |= v`.
    Or,
    /// `t[i] ^= v`.
    Xor,
    /// `t[i] = v`: the last value in the module's order.
    Set
);

macro_rules! int_ops {
    ($($t:ty),*) => {$(
        impl SendOp<$t> for Add {
            const EXACT: bool = true;
            fn identity() -> $t { 0 }
            fn combine(a: $t, b: $t) -> $t { a.wrapping_add(b) }
            #[inline(always)]
            fn combine_lanes(a: <$t as Elem>::Lanes, b: <$t as Elem>::Lanes) -> <$t as Elem>::Lanes { a + b }
            #[allow(clippy::cast_possible_wrap)]
            fn repeated(c: $t, k: u32) -> Option<$t> { Some(c.wrapping_mul(k as $t)) }
        }
        impl SendOp<$t> for Mul {
            const EXACT: bool = true;
            fn identity() -> $t { 1 }
            fn combine(a: $t, b: $t) -> $t { a.wrapping_mul(b) }
            fn repeated(c: $t, k: u32) -> Option<$t> { Some(c.wrapping_pow(k)) }
        }
        impl SendOp<$t> for Max {
            const EXACT: bool = true;
            fn identity() -> $t { <$t>::MIN }
            fn combine(a: $t, b: $t) -> $t { a.max(b) }
            fn repeated(c: $t, _: u32) -> Option<$t> { Some(c) }
        }
        impl SendOp<$t> for Min {
            const EXACT: bool = true;
            fn identity() -> $t { <$t>::MAX }
            fn combine(a: $t, b: $t) -> $t { a.min(b) }
            fn repeated(c: $t, _: u32) -> Option<$t> { Some(c) }
        }
        impl SendOp<$t> for And {
            const EXACT: bool = true;
            fn identity() -> $t { !0 }
            fn combine(a: $t, b: $t) -> $t { a & b }
            fn repeated(c: $t, _: u32) -> Option<$t> { Some(c) }
        }
        impl SendOp<$t> for Or {
            const EXACT: bool = true;
            fn identity() -> $t { 0 }
            fn combine(a: $t, b: $t) -> $t { a | b }
            fn repeated(c: $t, _: u32) -> Option<$t> { Some(c) }
        }
        impl SendOp<$t> for Xor {
            const EXACT: bool = true;
            fn identity() -> $t { 0 }
            fn combine(a: $t, b: $t) -> $t { a ^ b }
            fn repeated(c: $t, k: u32) -> Option<$t> { Some(if k % 2 == 1 { c } else { 0 }) }
        }
    )*};
}
int_ops!(i32, u32);

macro_rules! float_ops {
    ($($t:ty),*) => {$(
        // Max and min compare exactly: equal values differ only in the sign of a zero.
        // -0.0 is the sum's identity: -0 + x is x for every x, +0 and -0 included.
        impl SendOp<$t> for Add {
            const EXACT: bool = false;
            fn identity() -> $t { -0.0 }
            #[inline(always)]
            fn combine(a: $t, b: $t) -> $t { a + b }
            #[inline(always)]
            fn combine_lanes(a: <$t as Elem>::Lanes, b: <$t as Elem>::Lanes) -> <$t as Elem>::Lanes { a + b }
        }
        impl SendOp<$t> for Mul {
            const EXACT: bool = false;
            fn identity() -> $t { 1.0 }
            #[inline(always)]
            fn combine(a: $t, b: $t) -> $t { a * b }
            #[inline(always)]
            fn combine_lanes(a: <$t as Elem>::Lanes, b: <$t as Elem>::Lanes) -> <$t as Elem>::Lanes { a * b }
        }
        impl SendOp<$t> for Max {
            const EXACT: bool = false;
            fn identity() -> $t { <$t>::NEG_INFINITY }
            #[allow(clippy::float_cmp)]
            fn combine(a: $t, b: $t) -> $t {
                if a.is_nan() { a } else if b.is_nan() || b > a || (b == a && a.is_sign_negative()) { b } else { a }
            }
        }
        impl SendOp<$t> for Min {
            const EXACT: bool = false;
            fn identity() -> $t { <$t>::INFINITY }
            #[allow(clippy::float_cmp)]
            fn combine(a: $t, b: $t) -> $t {
                if a.is_nan() { a } else if b.is_nan() || b < a || (b == a && b.is_sign_negative()) { b } else { a }
            }
        }
    )*};
}
float_ops!(f32, f64);

impl SendOp<bool> for And {
    const EXACT: bool = true;
    fn identity() -> bool {
        true
    }
    fn combine(a: bool, b: bool) -> bool {
        a & b
    }
    fn repeated(c: bool, _: u32) -> Option<bool> {
        Some(c)
    }
}
impl SendOp<bool> for Or {
    const EXACT: bool = true;
    fn identity() -> bool {
        false
    }
    fn combine(a: bool, b: bool) -> bool {
        a | b
    }
    fn repeated(c: bool, _: u32) -> Option<bool> {
        Some(c)
    }
}
impl SendOp<bool> for Xor {
    const EXACT: bool = true;
    fn identity() -> bool {
        false
    }
    fn combine(a: bool, b: bool) -> bool {
        a ^ b
    }
    fn repeated(c: bool, k: u32) -> Option<bool> {
        Some(c && k % 2 == 1)
    }
}
impl<T: Elem> SendOp<T> for Set {
    const EXACT: bool = false;
    fn identity() -> T {
        T::default()
    }
    fn combine(_: T, b: T) -> T {
        b
    }
}

/// An element type a kernel can send into a slice of.
pub trait SendElem: Elem {
    /// `p[at[l]] = O::combine(p[at[l]], v[l])` for every lane `l` set in `bits`.
    ///
    /// # Safety
    /// The selected lanes' `at[l]` must be distinct, non-negative and inside the allocation at
    /// `p`.
    #[inline(always)]
    unsafe fn update_distinct<O: SendOp<Self>>(p: *mut Self, at: Vi32, v: Self::Lanes, bits: u32) {
        let (i, v) = (at.to_array(), v.to_array());
        for l in 0..LANES {
            if bits >> l & 1 != 0 {
                // SAFETY: forwarded contract.
                unsafe {
                    let e = p.add(i[l] as usize);
                    *e = O::combine(*e, v[l]);
                }
            }
        }
    }
}
impl SendElem for bool {}
macro_rules! flat_send_elem {
    ($($t:ty),*) => {$(
        impl SendElem for $t {
            /// A gather, the combination lane by lane in registers, and a scatter (one
            /// instruction each with AVX-512F).
            #[inline(always)]
            unsafe fn update_distinct<O: SendOp<$t>>(p: *mut $t, at: Vi32, v: Self::Lanes, bits: u32) {
                // SAFETY: forwarded contract; distinct elements, so the scatter loses nothing.
                unsafe {
                    let old = <Self::Lanes as FlatLane>::gather_unchecked(p, at, bits, Default::default());
                    FlatLane::scatter_unchecked(O::combine_lanes(old, v), p, at, bits);
                }
            }
        }
    )*};
}
flat_send_elem!(f32, f64, i32, u32);

/// Tables of at most this many elements are combined per block in a dense copy (for exact
/// operations); longer ones, and every inexact operation, keep a log of what each block sent.
pub const DENSE_MAX: usize = BLOCK_VPS;

/// Tables of at most this many elements get one dense copy per lane in each block (for exact
/// operations), so that the lanes of a chunk never wait on one another's element.
pub const LANE_PRIVATE_MAX: usize = 4096 / (LANES * SETS);

/// Targets of at most this many elements count the uni values a block sends them (exact
/// operations with a [`SendOp::repeated`]): per lane, a byte per element in registers, one
/// compare and add per four elements and chunk, and no memory traffic until the block ends.
pub const COUNT_MAX: usize = 4 * COUNT_WORDS;

/// Registers of byte counters a block keeps (four elements each).
const COUNT_WORDS: usize = 4;

/// Sets of lane-private copies a block cycles through, chunk by chunk, so that a chunk's
/// gather does not wait on the scatter of the chunk before it.
const SETS: usize = 4;

/// What one block has sent so far.
enum BlockAcc<T: Elem> {
    Empty,
    /// One value per element, set and lane (`element * LANES * SETS + set * LANES + lane`),
    /// the identity where nothing came.
    Lanes(Vec<T>),
    /// One value per element, the identity where nothing came.
    Dense(Vec<T>),
    /// `(element, VP, value)` in the order sent.
    Log(Vec<(u32, u32, T)>),
}

/// A block's uni sends into a target of at most [`COUNT_MAX`] elements, counted: per lane, a
/// byte per element (element `e` is byte `e % 4` of `words[e / 4]`), every count since the last
/// flush for the same value `c`.
#[derive(Clone, Copy)]
struct Counts<T> {
    words: [Vi32; COUNT_WORDS],
    c: T,
    /// Sends counted since the last flush: a byte holds at most 255.
    n: u32,
    /// Whether this target's uni sends are counted.
    on: bool,
}

/// A slice a pass sends into, with operation `O`: an [`Updates`] whose per-chunk slot is a
/// [`SendSlot`]. The blocks' values reach the slice when the pass ends, in the module's order.
pub struct Sends<'a, T, O> {
    target: &'a mut [T],
    what: &'static str,
    _op: PhantomData<O>,
}

impl<'a, T, O> Sends<'a, T, O> {
    /// Sends into `target`; `what` names it in a bounds panic (e.g. "`hist` in kernel `count`").
    pub fn new(target: &'a mut [T], what: &'static str) -> Self {
        Sends { target, what, _op: PhantomData }
    }
}

#[doc(hidden)]
pub struct SharedSends<'a, T: Elem, O> {
    target: &'a mut [T],
    what: &'static str,
    /// For inexact operations: one accumulator per block, combined in block order.
    blocks: Vec<UnsafeCell<BlockAcc<T>>>,
    /// For exact operations: one accumulator per thread (per visit of a thread, see
    /// [`THREAD_ACC`]), combined in any order. Boxed: a thread keeps a pointer to its own
    /// while others push theirs.
    #[allow(clippy::vec_box)]
    threads: Mutex<Vec<Box<UnsafeCell<BlockAcc<T>>>>>,
    /// Names this pass's sends in the threads' caches; never reused.
    id: u64,
    _op: PhantomData<O>,
}
// SAFETY: each block's accumulator is touched only by the thread running that block, one chunk
// at a time (the contract of `Updates::block` and `Updates::slots`); each thread's accumulator
// only by the thread that made it, by one block at a time; the target only by `finish`, after
// every block has run.
unsafe impl<T: Elem, O> Sync for SharedSends<'_, T, O> {}

static NEXT_ID: AtomicU64 = AtomicU64::new(1);

thread_local! {
    /// The accumulator this thread made for the sends it last served, `(pass id, accumulator)`,
    /// while no block holds it: a running block takes it out and puts it back when it ends, so
    /// that a block started while another is running on this thread (a closure that calls into
    /// the pool, which then runs another block of the same pass here) gets an accumulator of its
    /// own.
    static THREAD_ACC: Cell<(u64, *mut ())> = const { Cell::new((0, core::ptr::null_mut())) };
}

/// One block's sends while the block runs: its accumulator (a thread's, taken out of the
/// thread's cache for as long as the block runs, or the block's own).
#[doc(hidden)]
pub struct SendBlock<'s, T: SendElem, O: SendOp<T>> {
    acc: &'s mut BlockAcc<T>,
    counts: Counts<T>,
    /// The lane-private copies when the accumulator has them (the fast path), else null.
    lanes: *mut T,
    /// For a thread's accumulator: the cache entry to put back when the block ends.
    release: Option<(u64, *mut ())>,
    len: usize,
    what: &'static str,
    _op: PhantomData<O>,
}

/// One block's sends, as a chunk of a pass sees them.
pub struct SendSlot<'b, T: Elem, O> {
    acc: &'b mut BlockAcc<T>,
    counts: &'b mut Counts<T>,
    lanes: *mut T,
    len: usize,
    what: &'static str,
    _op: PhantomData<O>,
}

impl<T: SendElem, O: SendOp<T>> SendSlot<'_, T, O>
where
    T::Lanes: Lane<Elem = T>,
{
    /// Sends lane `l`'s `value` to element `idx[l]` for every lane `l` set in `mask`.
    ///
    /// # Panics
    /// If an active lane's index is outside the target (nothing is sent then).
    #[inline(always)]
    #[track_caller]
    pub fn send(&mut self, ctx: &Ctx<'_>, idx: Vi32, value: T::Lanes, mask: Vmask) {
        let bad = outside(idx, self.len, mask);
        if bad.any() {
            out_of_bounds(self.what, self.len, idx, bad, ctx.vp_base());
        }
        let bits = mask.bitmask();
        if bits == 0 {
            return;
        }
        if self.lanes.is_null() {
            Self::send_other(self.acc, ctx.vp_base(), idx, value, bits);
            return;
        }
        let set = (ctx.chunk() % SETS * LANES) as i32;
        let at = idx * ((LANES * SETS) as i32) + (Vi32::iota() + set);
        // SAFETY: `lanes` holds `len * LANES * SETS` elements (see `SendBlock::lanes`) and
        // `idx[l] < len` for every selected lane (checked above), so the lanes' positions are
        // distinct and inside it (and fit in i32: `len <= LANE_PRIVATE_MAX`).
        unsafe { T::update_distinct::<O>(self.lanes, at, value, bits) };
    }

    /// [`Self::send`] of one value `c` for every lane (a uni value): counted in registers when
    /// the target is short (see [`COUNT_MAX`]), else sent.
    ///
    /// # Panics
    /// If an active lane's index is outside the target (nothing is sent then).
    #[inline(always)]
    #[track_caller]
    pub fn send_uni(&mut self, ctx: &Ctx<'_>, idx: Vi32, c: T, mask: Vmask) {
        if !self.counts.on {
            self.send(ctx, idx, <T::Lanes as Lane>::splat(c), mask);
            return;
        }
        let bad = outside(idx, self.len, mask);
        if bad.any() {
            out_of_bounds(self.what, self.len, idx, bad, ctx.vp_base());
        }
        let k = &mut *self.counts;
        if k.n == 255 || (k.n > 0 && k.c != c) {
            // By value, so that the counters need not leave their registers on the way here.
            flush_counts::<T, O>(self.acc, k.words, k.c);
            k.words = [Vi32::splat(0); COUNT_WORDS];
            k.n = 0;
        }
        k.c = c;
        k.n += 1;
        // A one in byte `idx % 4`: 2^(8 * (idx % 4)) from an f32's exponent field (the lanes
        // have no per-lane shift), exact up to 2^24.
        let byte = idx & Vi32::splat(3);
        let exponent = ((byte << 3) + Vi32::splat(127)) << 23;
        let one = crate::Vf32::from_bits(exponent).to_i32_in_range() & mask.to_i32();
        let word = idx >> 2;
        for (w, acc) in k.words.iter_mut().enumerate() {
            *acc += one & word.eq(w as i32).to_i32();
        }
    }

    /// [`Self::send`] into a dense copy or a log. (It takes the accumulator alone, so that the
    /// slot itself need not be in memory on the fast path.)
    #[inline(never)]
    fn send_other(acc: &mut BlockAcc<T>, vp_base: usize, idx: Vi32, value: T::Lanes, bits: u32) {
        let (i, v) = (idx.to_array(), value.to_array());
        let mut b = bits;
        match acc {
            BlockAcc::Dense(t) => {
                while b != 0 {
                    let l = b.trailing_zeros() as usize;
                    b &= b - 1;
                    let e = &mut t[i[l] as usize];
                    *e = O::combine(*e, v[l]);
                }
            }
            BlockAcc::Log(log) => {
                let base = vp_base as u32;
                while b != 0 {
                    let l = b.trailing_zeros() as usize;
                    b &= b - 1;
                    log.push((i[l] as u32, base + l as u32, v[l]));
                }
            }
            BlockAcc::Lanes(_) | BlockAcc::Empty => {
                unreachable!("on the fast path, or made by `Updates::block`")
            }
        }
    }
}

impl<'a, T: SendElem, O: SendOp<T>> Updates for Sends<'a, T, O> {
    type Shared = SharedSends<'a, T, O>;
    type Block<'s> = SendBlock<'s, T, O>;
    type Slots<'s> = SendSlot<'s, T, O>;
    fn share(self, space: &Space) -> Self::Shared {
        let nb = if O::EXACT { 0 } else { space.blocks() };
        let blocks = (0..nb).map(|_| UnsafeCell::new(BlockAcc::Empty)).collect();
        let id = NEXT_ID.fetch_add(1, Ordering::Relaxed);
        SharedSends {
            target: self.target,
            what: self.what,
            blocks,
            threads: Mutex::default(),
            id,
            _op: PhantomData,
        }
    }
    #[inline(always)]
    unsafe fn block(shared: &Self::Shared, block: usize) -> SendBlock<'_, T, O> {
        let (acc, release) = if O::EXACT {
            let (id, p) = THREAD_ACC.replace((0, core::ptr::null_mut()));
            let acc = if id == shared.id { p.cast::<BlockAcc<T>>() } else { new_thread_acc(shared) };
            (acc, Some((shared.id, acc.cast::<()>())))
        } else {
            (shared.blocks[block].get(), None)
        };
        // SAFETY: a block's accumulator serves its block, which the caller runs on one thread,
        // once; a thread's accumulator is out of the thread's cache while this block holds it
        // (see `THREAD_ACC`), and no other thread has it.
        let acc = unsafe { &mut *acc };
        let len = shared.target.len();
        if matches!(acc, BlockAcc::Empty) {
            *acc = if O::EXACT && len <= LANE_PRIVATE_MAX {
                BlockAcc::Lanes(vec![O::identity(); len * LANES * SETS])
            } else if O::EXACT && len <= DENSE_MAX {
                BlockAcc::Dense(vec![O::identity(); len])
            } else {
                BlockAcc::Log(Vec::new())
            };
        }
        let lanes = match acc {
            BlockAcc::Lanes(t) => t.as_mut_ptr(),
            _ => core::ptr::null_mut(),
        };
        let on = O::EXACT && len <= COUNT_MAX && O::repeated(O::identity(), 1).is_some();
        let counts = Counts { words: [Vi32::splat(0); COUNT_WORDS], c: O::identity(), n: 0, on };
        SendBlock { acc, counts, lanes, release, len, what: shared.what, _op: PhantomData }
    }
    #[inline(always)]
    unsafe fn slots<'b>(block: &'b mut SendBlock<'_, T, O>, _: usize) -> SendSlot<'b, T, O> {
        SendSlot {
            acc: &mut *block.acc,
            counts: &mut block.counts,
            lanes: block.lanes,
            len: block.len,
            what: block.what,
            _op: PhantomData,
        }
    }
    fn finish(shared: Self::Shared) {
        let target = shared.target;
        let threads = shared.threads.into_inner().unwrap_or_else(std::sync::PoisonError::into_inner);
        for b in threads
            .into_iter()
            .map(|b| b.into_inner())
            .chain(shared.blocks.into_iter().map(UnsafeCell::into_inner))
        {
            match b {
                BlockAcc::Empty => {}
                BlockAcc::Lanes(t) => {
                    for (e, lanes) in target.iter_mut().zip(t.chunks_exact(LANES * SETS)) {
                        *e = lanes.iter().fold(*e, |a, &b| O::combine(a, b));
                    }
                }
                BlockAcc::Dense(t) => {
                    for (e, v) in target.iter_mut().zip(t) {
                        *e = O::combine(*e, v);
                    }
                }
                BlockAcc::Log(log) if O::EXACT => {
                    for (i, _, v) in log {
                        let e = &mut target[i as usize];
                        *e = O::combine(*e, v);
                    }
                }
                BlockAcc::Log(mut log) => {
                    // By element, then VP; a stable sort keeps each VP's sends in its order.
                    log.sort_by_key(|&(i, vp, _)| (i, vp));
                    let mut k = 0;
                    while k < log.len() {
                        let (i, _, mut acc) = log[k];
                        k += 1;
                        while k < log.len() && log[k].0 == i {
                            acc = O::combine(acc, log[k].2);
                            k += 1;
                        }
                        let e = &mut target[i as usize];
                        *e = O::combine(*e, acc);
                    }
                }
            }
        }
    }
}

/// The coordinates router axes name (see [`get`]), in wrapping i32 arithmetic, and the lanes of
/// `mask` they put inside the space.
#[inline(always)]
fn coords(ctx: &Ctx<'_>, axes: &[(i8, Vi32); 3], mask: Vmask) -> ([Vi32; 3], Vmask) {
    let space = ctx.space();
    let mut c = [Vi32::splat(0); 3];
    let mut inside = mask;
    for a in 0..3 {
        let (sign, v) = axes[a];
        // Wrapping i32 arithmetic never lands inside the space by mistake: an overflow of a
        // coordinate (< 2^31) plus or minus an offset comes out negative.
        c[a] = match sign {
            0 => v,
            1 => ctx.pcoord(a) + v,
            _ => ctx.pcoord(a) - v,
        };
        inside &= c[a].to_u32_bits().lt(space.extent(a) as u32);
    }
    (c, inside)
}

/// The linear VP index of coordinates `c`, all inside the space.
#[inline(always)]
fn linear_of(space: &Space, c: &[Vi32; 3]) -> Vi32 {
    c[0] + Vi32::splat(space.extent(0) as i32) * (c[1] + Vi32::splat(space.extent(1) as i32) * c[2])
}

/// A router read: lane `l` is `m`'s value at the VP whose coordinate along axis `a` is
/// `axes[a].1[l]` where `axes[a].0` is 0, and the lane's own coordinate plus (1) or minus (-1)
/// it otherwise. A coordinate outside the space reads `fill`, or wraps around the space (as a
/// shift's `Edge::Wrap`) without one. Lanes outside `mask` read nothing (the fill, or zero).
#[inline(always)]
pub fn get<T: Elem>(
    ctx: &Ctx<'_>,
    m: &Multi<T>,
    axes: [(i8, Vi32); 3],
    mask: Vmask,
    fill: Option<T>,
) -> T::Lanes
where
    T::Lanes: FlatLane,
{
    let space = ctx.space();
    let (mut c, mut inside) = coords(ctx, &axes, mask);
    let fill_lanes = fill.map_or_else(<T::Lanes>::default, <T::Lanes as Lane>::splat);
    if fill.is_none() && inside.bitmask() != mask.bitmask() {
        // Wrap the lanes outside, lane by lane, in exact arithmetic.
        let own: [[i32; LANES]; 3] = core::array::from_fn(|a| ctx.pcoord(a).to_array());
        let v: [[i32; LANES]; 3] = core::array::from_fn(|a| axes[a].1.to_array());
        for a in 0..3 {
            let sign = i64::from(axes[a].0);
            let ext = space.extent(a) as i64;
            c[a] = Vi32::from_fn(|l| {
                let x = if sign == 0 {
                    i64::from(v[a][l])
                } else {
                    i64::from(own[a][l]) + sign * i64::from(v[a][l])
                };
                x.rem_euclid(ext) as i32
            });
        }
        inside = mask;
    }
    let lin = linear_of(space, &c);
    // SAFETY: every selected lane's coordinates lie inside the space, so its linear index is
    // below `space.len()`, inside `m`'s storage.
    unsafe { FlatLane::gather_unchecked(m.as_flat().as_ptr(), lin, inside.bitmask(), fill_lanes) }
}

/// The linear VP index router axes name (see [`get`]) for a send into a multi value: lanes
/// outside `mask` get 0.
///
/// # Panics
/// If an active lane's coordinates lie outside the space; `what` names the value sent into.
#[inline(always)]
#[track_caller]
pub fn linear(ctx: &Ctx<'_>, axes: [(i8, Vi32); 3], mask: Vmask, what: &str) -> Vi32 {
    let (c, inside) = coords(ctx, &axes, mask);
    if inside.bitmask() != mask.bitmask() {
        outside_space(ctx, &c, mask & !inside, what);
    }
    Vi32::select(mask, linear_of(ctx.space(), &c), Vi32::splat(0))
}

/// Reports a send whose coordinates lie outside the space.
#[cold]
#[inline(never)]
#[track_caller]
fn outside_space(ctx: &Ctx<'_>, c: &[Vi32; 3], bad: Vmask, what: &str) -> ! {
    let l = bad.bitmask().trailing_zeros() as usize;
    let at: Vec<i32> = c[..ctx.space().rank()].iter().map(|v| v.to_array()[l]).collect();
    panic!(
        "a send to {what} at coordinates {at:?}, outside the space {:?}, from VP {}",
        ctx.space().extents(),
        ctx.vp_base() + l
    )
}

/// Adds counters `words` of sends of `c` (see [`Counts`]) to `acc`, the block's lane-private
/// or dense copy. Inline, so that the counters never need an address (which would keep them in
/// memory on the hot path); the combination is out of line.
#[inline(always)]
fn flush_counts<T: SendElem, O: SendOp<T>>(acc: &mut BlockAcc<T>, words: [Vi32; COUNT_WORDS], c: T) {
    let mut n = [0_u32; COUNT_MAX];
    for (e, n) in n.iter_mut().enumerate() {
        let byte = (words[e / 4] >> (8 * (e % 4) as u32)) & Vi32::splat(0xff);
        *n = byte.to_array().iter().map(|&x| x as u32).sum();
    }
    add_counts::<T, O>(acc, &n, c);
}

/// `acc[e]` combined with `n[e]` copies of `c`, for every element `e` that got some.
#[inline(never)]
fn add_counts<T: SendElem, O: SendOp<T>>(acc: &mut BlockAcc<T>, n: &[u32; COUNT_MAX], c: T) {
    for (e, &n) in n.iter().enumerate() {
        if n == 0 {
            continue;
        }
        let v = O::repeated(c, n).expect("counted only for operations with a closed form");
        let at = match acc {
            BlockAcc::Lanes(t) => &mut t[e * LANES * SETS],
            BlockAcc::Dense(t) => &mut t[e],
            BlockAcc::Log(_) | BlockAcc::Empty => unreachable!("counted only into a copy"),
        };
        *at = O::combine(*at, v);
    }
}

/// Registers a fresh accumulator for the calling thread in `shared`.
#[cold]
#[inline(never)]
fn new_thread_acc<T: Elem, O>(shared: &SharedSends<'_, T, O>) -> *mut BlockAcc<T> {
    let b = Box::new(UnsafeCell::new(BlockAcc::Empty));
    let p = b.get();
    shared.threads.lock().unwrap_or_else(std::sync::PoisonError::into_inner).push(b);
    p
}

impl<T: SendElem, O: SendOp<T>> Drop for SendBlock<'_, T, O> {
    #[inline(always)]
    fn drop(&mut self) {
        if self.counts.n > 0 {
            flush_counts::<T, O>(self.acc, self.counts.words, self.counts.c);
        }
        if let Some(entry) = self.release {
            THREAD_ACC.set(entry);
        }
    }
}

/// The lanes of a multi index, as the router takes them.
pub trait Index: Copy {
    /// The indices as i32 lanes (u32 lanes reinterpreted: past `i32::MAX` they read as negative,
    /// which the bounds check refuses as it would the large value).
    fn lanes(self) -> Vi32;
}
impl Index for Vi32 {
    #[inline(always)]
    fn lanes(self) -> Vi32 {
        self
    }
}
impl Index for Vu32 {
    #[inline(always)]
    fn lanes(self) -> Vi32 {
        self.to_i32_bits()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn float_max_min_follow_the_reductions_rule() {
        let max = <Max as SendOp<f32>>::combine;
        let min = <Min as SendOp<f32>>::combine;
        assert!(max(1.0, f32::NAN).is_nan() && max(f32::NAN, 1.0).is_nan());
        assert!(max(-0.0, 0.0).is_sign_positive() && max(0.0, -0.0).is_sign_positive());
        assert!(min(-0.0, 0.0).is_sign_negative() && min(0.0, -0.0).is_sign_negative());
        assert_eq!((max(1.0, 2.0), min(1.0, 2.0)), (2.0, 1.0));
    }
}
