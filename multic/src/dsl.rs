//! Run-time support for code the `kernel!` language generates: the multi-output pass
//! ([`Space::run`]), the [`Updates`] a pass writes in place, and the built-in functions, written
//! once for uni values and lanes so that the macro emits the same call for both.
//!
//! Everything here is public so that generated code in other crates can name it, but only
//! [`Space::run`] and [`Updates`] are meant for hand-written code; the rest is reached through
//! `multic::__private` and may change.

use core::marker::PhantomData;

use crate::kernel::{Ctx, Outputs, collect_blocks, for_chunks_of_block};
use crate::lanes::{Lane, Vf32, Vf64, Vi32, Vmask, Vu32};
use crate::multi::{Elem, Multi};
use crate::reduce::Reduction;
use crate::space::Space;
use crate::vec3::{DVec3v, Vec3v};

/// Multi values a pass updates in place: `()`, one `&mut Multi<T>`, or a tuple of up to six.
/// The kernel sees, per chunk, a `&mut` to that chunk of each.
pub trait Updates {
    /// The values shared by the threads of a pass.
    #[doc(hidden)]
    type Shared: Sync;
    /// What the kernel receives per chunk.
    type Slots<'a>;
    /// Checks the values belong to `space` and shares them.
    ///
    /// # Panics
    /// If one belongs to a space of another shape.
    #[doc(hidden)]
    fn share(self, space: &Space) -> Self::Shared;
    /// # Safety
    /// Each chunk index may be handed out once per pass, to one thread.
    #[doc(hidden)]
    unsafe fn slots(shared: &Self::Shared, chunk: usize) -> Self::Slots<'_>;
}

/// One updated multi value, shared by the blocks of a pass that touch disjoint chunks.
#[doc(hidden)]
pub struct SharedChunks<'m, L> {
    ptr: *mut L,
    len: usize,
    _life: PhantomData<&'m mut [L]>,
}
// SAFETY: blocks touch disjoint chunk indices; `L` is plain data.
unsafe impl<L: Send> Sync for SharedChunks<'_, L> {}

impl Updates for () {
    type Shared = ();
    type Slots<'a> = ();
    fn share(self, _: &Space) {}
    unsafe fn slots((): &(), _: usize) {}
}

impl<'m, T: Elem> Updates for &'m mut Multi<T> {
    type Shared = SharedChunks<'m, T::Lanes>;
    type Slots<'a> = &'a mut T::Lanes;
    fn share(self, space: &Space) -> Self::Shared {
        assert!(self.space() == space, "a multi value passed to a kernel belongs to another space");
        let data = self.chunks_mut();
        SharedChunks { ptr: data.as_mut_ptr(), len: data.len(), _life: PhantomData }
    }
    #[inline(always)]
    unsafe fn slots(shared: &Self::Shared, chunk: usize) -> &mut T::Lanes {
        debug_assert!(chunk < shared.len);
        // SAFETY: in bounds (the space has `len` chunks); the caller hands each chunk out once.
        unsafe { &mut *shared.ptr.add(chunk) }
    }
}

macro_rules! tuple_updates {
    ($($t:ident $i:tt),*) => {
        impl<$($t: Updates),*> Updates for ($($t,)*) {
            type Shared = ($($t::Shared,)*);
            type Slots<'a> = ($($t::Slots<'a>,)*);
            fn share(self, space: &Space) -> Self::Shared { ($(self.$i.share(space),)*) }
            #[inline(always)]
            unsafe fn slots(shared: &Self::Shared, chunk: usize) -> Self::Slots<'_> {
                // SAFETY: forwarded contract.
                unsafe { ($($t::slots(&shared.$i, chunk),)*) }
            }
        }
    };
}
tuple_updates!(A 0);
tuple_updates!(A 0, B 1);
tuple_updates!(A 0, B 1, C 2);
tuple_updates!(A 0, B 1, C 2, D 3);
tuple_updates!(A 0, B 1, C 2, D 3, E 4);
tuple_updates!(A 0, B 1, C 2, D 3, E 4, F 5);

impl Space {
    /// One pass over the space that updates some multi values in place, produces fresh ones and
    /// feeds a reduction (or a tuple of them, or `()`), all at once: the general form of
    /// [`Space::map`], [`Space::update`] and [`Space::map_reduce`], and what each phase of a
    /// `kernel!` compiles to. The kernel receives the context and `&mut` to this chunk of each
    /// updated value, and returns its outputs and the reductions' inputs.
    ///
    /// ```
    /// use multic::{Space, Multi, reduce::{Sum, Max}};
    /// let s = Space::new_1d(100)?;
    /// let mut y = Multi::splat(&s, 1.0_f32);
    /// let (twice, (sum, max)) = s.run(&mut y, &(Sum::<f32>::new(), Max::<f32>::new()), |c, y| {
    ///     let x = c.pcoord_f32(0);
    ///     *y = *y + x;
    ///     (x * 2.0, ((x, c.active()), (x, c.active())))
    /// });
    /// assert_eq!((sum, max, y.get(99), twice.get(99)), (4950.0, 99.0, Some(100.0), Some(198.0)));
    /// # Ok::<(), multic::SpaceError>(())
    /// ```
    ///
    /// # Panics
    /// If an updated value belongs to a space of another shape.
    pub fn run<U: Updates, O: Outputs, R: Reduction>(
        &self,
        updates: U,
        red: &R,
        f: impl Fn(&Ctx<'_>, U::Slots<'_>) -> (O, R::Input) + Sync,
    ) -> (O::Multi, R::Output) {
        run_pass::<false, U, O, R, _>(self, updates, red, &f)
    }
}

/// [`Space::run`] for a kernel marked `#[inline(always)]`, as the kernel language's are: the
/// full chunks get a call site of their own, where the active mask is a constant.
///
/// # Panics
/// As [`Space::run`].
pub fn run_split<U: Updates, O: Outputs, R: Reduction>(
    space: &Space,
    updates: U,
    red: &R,
    f: impl Fn(&Ctx<'_>, U::Slots<'_>) -> (O, R::Input) + Sync,
) -> (O::Multi, R::Output) {
    run_pass::<true, U, O, R, _>(space, updates, red, &f)
}

/// [`Space::run`] as a free function: the kernel language's passes without masked control flow.
///
/// # Panics
/// As [`Space::run`].
pub fn run_unsplit<U: Updates, O: Outputs, R: Reduction>(
    space: &Space,
    updates: U,
    red: &R,
    f: impl Fn(&Ctx<'_>, U::Slots<'_>) -> (O, R::Input) + Sync,
) -> (O::Multi, R::Output) {
    run_pass::<false, U, O, R, _>(space, updates, red, &f)
}

fn run_pass<const SPLIT: bool, U: Updates, O: Outputs, R: Reduction, F>(
    space: &Space,
    updates: U,
    red: &R,
    f: &F,
) -> (O::Multi, R::Output)
where
    F: Fn(&Ctx<'_>, U::Slots<'_>) -> (O, R::Input) + Sync,
{
    let shared = updates.share(space);
    let store = O::alloc(space.chunks());
    let partials = collect_blocks(space, |b| {
        // SAFETY: `collect_blocks` runs each block once.
        unsafe { run_block::<SPLIT, U, O, R, _>(space, b, &shared, &store, red, f) }
    });
    // SAFETY: every block ran, so every chunk was written.
    (unsafe { O::finish(store, space) }, red.combine(&partials))
}

/// One block of [`Space::run`], out of line: the kernel arrives as a `&F`, which the compiler
/// knows nothing writes during the call, so what it captures is loaded once per block rather
/// than reloaded after every chunk's stores (measured: about 15% on a 5-point stencil).
///
/// # Safety
/// Each block may run once per pass.
#[inline(never)]
unsafe fn run_block<const SPLIT: bool, U: Updates, O: Outputs, R: Reduction, F>(
    space: &Space,
    b: usize,
    shared: &U::Shared,
    store: &O::Store,
    red: &R,
    f: &F,
) -> R::Partial
where
    F: Fn(&Ctx<'_>, U::Slots<'_>) -> (O, R::Input),
{
    let mut acc = red.init();
    let mut slot = 0;
    for_chunks_of_block::<SPLIT>(
        space,
        b,
        #[inline(always)]
        |c| {
            // SAFETY: each chunk is visited exactly once, by the block that owns it (the caller runs
            // each block once).
            let (v, input) = f(c, unsafe { U::slots(shared, c.chunk()) });
            // SAFETY: as above.
            unsafe { O::write(store, c.chunk(), v) };
            red.accumulate(&mut acc, slot, c, input);
            slot += 1;
        },
    );
    red.finish_block(acc)
}

/// Panics unless `m` belongs to `space`: the check a generated kernel makes of each multi
/// argument before any work starts.
///
/// # Panics
/// If `m` belongs to a space of another shape.
#[track_caller]
pub fn check_space<T: Elem>(space: &Space, m: &Multi<T>, name: &str) {
    assert!(
        m.space() == space,
        "kernel argument `{name}` belongs to a space of extents {:?}, not the kernel's {:?}",
        m.space().extents(),
        space.extents()
    );
}

/// Float built-ins (`sqrt`, `abs`, ...), for uni floats and float lanes alike.
pub trait Float: Copy {
    /// Square root, correctly rounded.
    fn sqrt(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// Largest integer not above.
    fn floor(self) -> Self;
    /// Smallest integer not below.
    fn ceil(self) -> Self;
    /// Integer part, toward zero.
    fn trunc(self) -> Self;
    /// Nearest integer, ties to even.
    fn round(self) -> Self;
    /// `self * a + b` with one rounding.
    fn mul_add(self, a: Self, b: Self) -> Self;
}

macro_rules! float_lanes {
    ($($t:ty),*) => {$(
        impl Float for $t {
            #[inline(always)] fn sqrt(self) -> Self { <$t>::sqrt(self) }
            #[inline(always)] fn abs(self) -> Self { <$t>::abs(self) }
            #[inline(always)] fn floor(self) -> Self { <$t>::floor(self) }
            #[inline(always)] fn ceil(self) -> Self { <$t>::ceil(self) }
            #[inline(always)] fn trunc(self) -> Self { <$t>::trunc(self) }
            #[inline(always)] fn round(self) -> Self { <$t>::round_ties_even(self) }
            #[inline(always)] fn mul_add(self, a: Self, b: Self) -> Self { <$t>::mul_add(self, a, b) }
        }
    )*};
}
float_lanes!(Vf32, Vf64, f32, f64);

/// `min` and `max` built-ins. On floats they follow the lanes' instructions exactly, for uni
/// values too: where one operand is NaN the result is the second operand.
pub trait MinMax: Copy {
    /// The smaller.
    fn min(self, o: Self) -> Self;
    /// The larger.
    fn max(self, o: Self) -> Self;
}
macro_rules! minmax_lanes {
    ($($t:ty),*) => {$(
        impl MinMax for $t {
            #[inline(always)] fn min(self, o: Self) -> Self { <$t>::min(self, o) }
            #[inline(always)] fn max(self, o: Self) -> Self { <$t>::max(self, o) }
        }
    )*};
}
minmax_lanes!(Vf32, Vf64, Vi32, Vu32);
macro_rules! minmax_ord {
    ($($t:ty),*) => {$(
        impl MinMax for $t {
            #[inline(always)] fn min(self, o: Self) -> Self { Ord::min(self, o) }
            #[inline(always)] fn max(self, o: Self) -> Self { Ord::max(self, o) }
        }
    )*};
}
minmax_ord!(i32, u32, usize, u64, i64);
macro_rules! minmax_uni_float {
    ($($t:ty => $l:ty),*) => {$(
        impl MinMax for $t {
            #[inline(always)] fn min(self, o: Self) -> Self { <$l>::splat(self).min(<$l>::splat(o)).extract(0) }
            #[inline(always)] fn max(self, o: Self) -> Self { <$l>::splat(self).max(<$l>::splat(o)).extract(0) }
        }
    )*};
}
minmax_uni_float!(f32 => Vf32, f64 => Vf64);

/// `abs` of integers (wrapping: `abs(i32::MIN)` is `i32::MIN`).
pub trait IntAbs: Copy {
    /// Absolute value.
    fn abs(self) -> Self;
}
impl IntAbs for Vi32 {
    #[inline(always)]
    fn abs(self) -> Self {
        Vi32::abs(self)
    }
}
impl IntAbs for i32 {
    #[inline(always)]
    fn abs(self) -> Self {
        self.wrapping_abs()
    }
}

/// The `as` conversions of the language, for lanes and uni values alike, with Rust's `as`
/// semantics (float to int truncates and saturates, NaN gives 0; bool gives 0 or 1).
pub trait CastTo<T> {
    /// Converts.
    fn cast_to(self) -> T;
}
macro_rules! cast_uni {
    ($($from:ty => $($to:ty),*);*) => {$($(
        impl CastTo<$to> for $from {
            #[inline(always)] fn cast_to(self) -> $to { self as $to }
        }
    )*)*};
}
cast_uni!(
    f32 => f32, f64, i32, u32, usize, u64, i64;
    f64 => f32, f64, i32, u32, usize, u64, i64;
    i32 => f32, f64, i32, u32, usize, u64, i64;
    u32 => f32, f64, i32, u32, usize, u64, i64;
    usize => f32, f64, i32, u32, usize, u64, i64;
    u64 => f32, f64, i32, u32, usize, u64, i64;
    i64 => f32, f64, i32, u32, usize, u64, i64;
    bool => i32, u32, usize, u64, i64
);
macro_rules! cast_lanes {
    ($($from:ty => $to:ty: |$v:ident| $e:expr);* $(;)?) => {$(
        impl CastTo<$to> for $from {
            #[inline(always)] fn cast_to(self) -> $to { let $v = self; $e }
        }
    )*};
}
cast_lanes!(
    Vf32 => Vf32: |v| v;
    Vf32 => Vf64: |v| v.to_f64();
    Vf32 => Vi32: |v| v.to_i32();
    Vf64 => Vf64: |v| v;
    Vf64 => Vf32: |v| v.to_f32();
    Vf64 => Vi32: |v| v.to_i32();
    Vi32 => Vi32: |v| v;
    Vi32 => Vf32: |v| v.to_f32();
    Vi32 => Vf64: |v| v.to_f64();
    Vi32 => Vu32: |v| v.to_u32_bits();
    Vu32 => Vu32: |v| v;
    Vu32 => Vf32: |v| v.to_f32();
    Vu32 => Vi32: |v| v.to_i32_bits();
    Vmask => Vi32: |v| Vi32::select(v, Vi32::splat(1), Vi32::splat(0));
    Vmask => Vu32: |v| Vu32::select(v, Vu32::splat(1), Vu32::splat(0));
);

/// Vector built-ins (`dot`, `cross`, `length`, `normalize`) for uni `glam::Vec3` / `DVec3` and
/// `Vec3v` / `DVec3v`.
pub trait Vector: Copy {
    /// The scalar type (`f32` or `Vf32`).
    type Scalar;
    /// Dot product.
    fn dot(self, o: Self) -> Self::Scalar;
    /// Cross product.
    fn cross(self, o: Self) -> Self;
    /// Euclidean length.
    fn length(self) -> Self::Scalar;
    /// The vector divided by its length.
    fn normalize(self) -> Self;
}
macro_rules! vector_impls {
    ($V:ty, $F:ty, $G:ty, $f:ty) => {
        impl Vector for $V {
            type Scalar = $F;
            #[inline(always)]
            fn dot(self, o: Self) -> $F {
                <$V>::dot(self, o)
            }
            #[inline(always)]
            fn cross(self, o: Self) -> Self {
                <$V>::cross(self, o)
            }
            #[inline(always)]
            fn length(self) -> $F {
                <$V>::length(self)
            }
            #[inline(always)]
            fn normalize(self) -> Self {
                <$V>::normalize(self)
            }
        }
        impl Vector for $G {
            type Scalar = $f;
            #[inline(always)]
            fn dot(self, o: Self) -> $f {
                <$G>::dot(self, o)
            }
            #[inline(always)]
            fn cross(self, o: Self) -> Self {
                <$G>::cross(self, o)
            }
            #[inline(always)]
            fn length(self) -> $f {
                <$G>::length(self)
            }
            #[inline(always)]
            fn normalize(self) -> Self {
                <$G>::normalize(self)
            }
        }
    };
}
vector_impls!(Vec3v, Vf32, glam::Vec3, f32);
vector_impls!(DVec3v, Vf64, glam::DVec3, f64);

/// All lanes equal to `e`: how a uni value meets a multi one.
#[inline(always)]
#[must_use]
pub fn splat<L: Lane>(e: L::Elem) -> L {
    L::splat(e)
}
