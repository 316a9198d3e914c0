//! One pass of a kernel ([`Space::run`]): in-place [`Updates`], fresh outputs and a reduction at
//! once, and the two call sites generated code picks between (`run_split` for passes with masked
//! control flow, `run_unsplit` for the rest).

use core::marker::PhantomData;

use super::walk::{collect_blocks, for_chunks_of_block};
use super::{Ctx, Outputs, Reduction};
use crate::lanes::Lane;
use crate::multi::{Elem, Multi};
use crate::space::Space;

/// Multi values a pass updates in place (`&mut Multi<T>`: the kernel sees, per chunk, a `&mut`
/// to that chunk) or reads (`&Multi<T>`: the kernel sees the chunk's value), `()`, or a tuple
/// of up to six of these (tuples nest for more).
///
/// A value the kernel reads through its slot rather than through [`Ctx::load`] is fetched from
/// a view the pass holds for the whole block, so its address is loaded once per block even when
/// the kernel's stores (a send's scatter, say) could, as far as the compiler knows, change the
/// `Multi` it came from.
pub trait Updates {
    /// The values shared by the threads of a pass.
    #[doc(hidden)]
    type Shared: Sync;
    /// What one block holds while it runs (made once per block, so that what a slot needs from
    /// its thread is fetched once, not per chunk).
    #[doc(hidden)]
    type Block<'a>;
    /// What the kernel receives per chunk.
    type Slots<'a>;
    /// Checks the values belong to `space` and shares them.
    ///
    /// # Panics
    /// If one belongs to a space of another shape.
    #[doc(hidden)]
    fn share(self, space: &Space) -> Self::Shared;
    /// # Safety
    /// Each block index may be handed out once per pass, to one thread, which runs that block's
    /// chunks through it and drops it when the block ends.
    #[doc(hidden)]
    unsafe fn block(shared: &Self::Shared, block: usize) -> Self::Block<'_>;
    /// # Safety
    /// `chunk` belongs to the block `block` was made for; the block's chunks are handed out in
    /// order, each slot dropped before the next is made.
    #[doc(hidden)]
    unsafe fn slots<'b>(block: &'b mut Self::Block<'_>, chunk: usize) -> Self::Slots<'b>;
    /// Called once after every block of the pass has run (sends reach their slices here).
    #[doc(hidden)]
    fn finish(shared: Self::Shared) {
        let _ = shared;
    }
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
    type Block<'a> = ();
    type Slots<'a> = ();
    fn share(self, _: &Space) {}
    unsafe fn block((): &(), _: usize) {}
    unsafe fn slots((): &mut (), _: usize) {}
}

impl<'m, T: Elem> Updates for &'m mut Multi<T> {
    type Shared = SharedChunks<'m, T::Lanes>;
    type Block<'a> = SharedChunks<'m, T::Lanes>;
    type Slots<'a> = &'a mut T::Lanes;
    fn share(self, space: &Space) -> Self::Shared {
        assert!(self.space() == space, "a multi value passed to a kernel belongs to another space");
        let data = self.chunks_mut();
        SharedChunks { ptr: data.as_mut_ptr(), len: data.len(), _life: PhantomData }
    }
    #[inline(always)]
    unsafe fn block(shared: &Self::Shared, _: usize) -> Self::Block<'_> {
        SharedChunks { ptr: shared.ptr, len: shared.len, _life: PhantomData }
    }
    #[inline(always)]
    unsafe fn slots<'b>(shared: &'b mut Self::Block<'_>, chunk: usize) -> &'b mut T::Lanes {
        debug_assert!(chunk < shared.len);
        // SAFETY: in bounds (the space has `len` chunks); the caller hands each chunk out once.
        unsafe { &mut *shared.ptr.add(chunk) }
    }
}

impl<'m, T: Elem> Updates for &'m Multi<T> {
    type Shared = &'m [T::Lanes];
    type Block<'a> = &'m [T::Lanes];
    type Slots<'a> = T::Lanes;
    fn share(self, space: &Space) -> Self::Shared {
        assert!(self.space() == space, "a multi value passed to a kernel belongs to another space");
        self.chunks()
    }
    #[inline(always)]
    unsafe fn block(shared: &Self::Shared, _: usize) -> Self::Block<'_> {
        shared
    }
    #[inline(always)]
    unsafe fn slots(chunks: &mut Self::Block<'_>, chunk: usize) -> T::Lanes {
        debug_assert!(chunk < chunks.len());
        // SAFETY: in bounds (the space has `chunks.len()` chunks, and the caller hands out only
        // the space's chunks).
        Lane::load_ref(unsafe { chunks.get_unchecked(chunk) })
    }
}

/// A multi value a pass reads at other VPs (shifts) as well as its own: its slot is a [`View`]
/// of the value's chunks that [`Ctx::shifted_view`] and [`Ctx::load_view`] read, held by the
/// pass for the whole block (see the read-only `&Multi<T>` above for why).
pub struct Shifted<'m, T: Elem>(pub &'m Multi<T>);

/// The chunks of a multi value, as a [`Shifted`] slot hands them to a kernel.
#[derive(Clone, Copy)]
pub struct View<'m, T: Elem> {
    pub(crate) chunks: &'m [T::Lanes],
    /// The extents of the value's space (checked against the reading context's).
    pub(crate) extents: [usize; 3],
}

impl<'m, T: Elem> Updates for Shifted<'m, T> {
    type Shared = View<'m, T>;
    type Block<'a> = View<'m, T>;
    type Slots<'a> = View<'m, T>;
    fn share(self, space: &Space) -> Self::Shared {
        assert!(self.0.space() == space, "a multi value passed to a kernel belongs to another space");
        View { chunks: self.0.chunks(), extents: [space.extent(0), space.extent(1), space.extent(2)] }
    }
    #[inline(always)]
    unsafe fn block(shared: &Self::Shared, _: usize) -> Self::Block<'_> {
        *shared
    }
    #[inline(always)]
    unsafe fn slots(view: &mut Self::Block<'_>, _: usize) -> View<'m, T> {
        *view
    }
}

macro_rules! tuple_updates {
    ($($t:ident $i:tt),*) => {
        impl<$($t: Updates),*> Updates for ($($t,)*) {
            type Shared = ($($t::Shared,)*);
            type Block<'a> = ($($t::Block<'a>,)*);
            type Slots<'a> = ($($t::Slots<'a>,)*);
            fn share(self, space: &Space) -> Self::Shared { ($(self.$i.share(space),)*) }
            #[inline(always)]
            unsafe fn block(shared: &Self::Shared, block: usize) -> Self::Block<'_> {
                // SAFETY: forwarded contract.
                unsafe { ($($t::block(&shared.$i, block),)*) }
            }
            #[inline(always)]
            unsafe fn slots<'b>(block: &'b mut Self::Block<'_>, chunk: usize) -> Self::Slots<'b> {
                // SAFETY: forwarded contract.
                unsafe { ($($t::slots(&mut block.$i, chunk),)*) }
            }
            fn finish(shared: Self::Shared) { $($t::finish(shared.$i);)* }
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
    /// **Lanes chosen at run time.** With the dispatching backend (a build without AVX2 in its
    /// target features: [`crate::isa`]), each block runs in a copy of the pass compiled for the
    /// CPU's widest instruction set, and a kernel gets those instructions only where it is
    /// inlined into that copy: mark a closure of more than a few operations `#[inline(always)]`
    /// (`s.run(.., #[inline(always)] |c, y| ..)`, as the kernel language's are), or it is
    /// compiled once, for baseline x86-64 (BENCHMARKS.md, "Lanes chosen at run time"). The same
    /// holds for [`Space::map`], [`Space::update`] and the other forms.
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
    U::finish(shared);
    // SAFETY: every block ran, so every chunk was written.
    (unsafe { O::finish(store, space) }, red.combine(&partials))
}

/// One block of [`Space::run`], out of line: the kernel arrives as a `&F`, which the compiler
/// knows nothing writes during the call, so what it captures is loaded once per block rather
/// than reloaded after every chunk's stores (BENCHMARKS.md, the stencil).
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
    // The block runs in the copy of this code compiled for the chosen instruction set (the
    // dispatching backend; with `wide`, here).
    crate::lanes::dispatch(
        #[inline(always)]
        || {
            let mut acc = red.init();
            let mut slot = 0;
            // SAFETY: the caller runs each block once.
            let mut held = unsafe { U::block(shared, b) };
            for_chunks_of_block::<SPLIT>(
                space,
                b,
                #[inline(always)]
                |c| {
                    // SAFETY: each chunk is visited exactly once, by the block that owns it (the
                    // caller runs each block once).
                    let (v, input) = f(c, unsafe { U::slots(&mut held, c.chunk()) });
                    // SAFETY: as above.
                    unsafe { O::write(store, c.chunk(), v) };
                    red.accumulate(&mut acc, slot, c, input);
                    slot += 1;
                },
            );
            red.finish_block(acc)
        },
    )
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
