//! A kernel's outputs: lane values (or tuples of them) written once into fresh multi values.

use crate::lanes::{Lane, Vmask};
use crate::multi::Multi;
use crate::space::Space;

/// Chunk-indexed storage that disjoint blocks write from several threads at once.
pub struct OutBuf<L> {
    vec: Vec<L>,
    ptr: *mut L,
    len: usize,
}

// SAFETY: blocks write disjoint chunk indices (each chunk belongs to exactly one block, and each
// block runs once), so concurrent writes never alias; `L` is plain data.
unsafe impl<L: Send> Sync for OutBuf<L> {}
// SAFETY: as above.
unsafe impl<L: Send> Send for OutBuf<L> {}

impl<L: Lane> OutBuf<L> {
    fn new(len: usize) -> OutBuf<L> {
        let mut vec = Vec::with_capacity(len);
        let ptr = vec.as_mut_ptr();
        OutBuf { vec, ptr, len }
    }

    /// # Safety
    /// Each index in `0..len` must be written exactly once, by one thread.
    #[inline(always)]
    unsafe fn write(&self, chunk: usize, v: L) {
        debug_assert!(chunk < self.len);
        // SAFETY: in bounds of the allocation; the caller guarantees exclusive access.
        unsafe { self.ptr.add(chunk).write(v) }
    }

    /// # Safety
    /// Every index in `0..len` must have been written.
    unsafe fn finish(mut self) -> Vec<L> {
        // SAFETY: capacity is `len` and all of it is initialised, per the caller.
        unsafe { self.vec.set_len(self.len) };
        self.vec
    }
}

/// What a kernel returns per chunk: `()`, one lane value, or a tuple of up to four.
pub trait Outputs: Sized {
    /// The multi values the outputs become.
    type Multi;
    #[doc(hidden)]
    type Store: Sync;
    #[doc(hidden)]
    fn alloc(chunks: usize) -> Self::Store;
    /// # Safety
    /// See [`OutBuf::write`].
    #[doc(hidden)]
    unsafe fn write(store: &Self::Store, chunk: usize, v: Self);
    /// # Safety
    /// See [`OutBuf::finish`].
    #[doc(hidden)]
    unsafe fn finish(store: Self::Store, space: &Space) -> Self::Multi;
}

impl Outputs for () {
    type Multi = ();
    type Store = ();
    fn alloc(_: usize) {}
    unsafe fn write((): &(), _: usize, (): ()) {}
    unsafe fn finish((): (), _: &Space) {}
}

macro_rules! lane_output {
    ($($l:ty),*) => {$(
        impl Outputs for $l {
            type Multi = Multi<<$l as Lane>::Elem>;
            type Store = OutBuf<$l>;
            fn alloc(chunks: usize) -> OutBuf<$l> { OutBuf::new(chunks) }
            #[inline(always)]
            unsafe fn write(store: &OutBuf<$l>, chunk: usize, v: $l) {
                // SAFETY: forwarded contract.
                unsafe { store.write(chunk, v) }
            }
            unsafe fn finish(store: OutBuf<$l>, space: &Space) -> Self::Multi {
                // SAFETY: forwarded contract.
                Multi::from_chunks_unchecked(space.clone(), unsafe { store.finish() })
            }
        }
    )*};
}
lane_output!(
    crate::lanes::Vf32,
    crate::lanes::Vf64,
    crate::lanes::Vi32,
    crate::lanes::Vu32,
    Vmask,
    crate::vec3::Vec3v,
    crate::vec3::DVec3v
);

macro_rules! tuple_output {
    ($($t:ident $i:tt),*) => {
        impl<$($t: Outputs),*> Outputs for ($($t,)*) {
            type Multi = ($($t::Multi,)*);
            type Store = ($($t::Store,)*);
            fn alloc(chunks: usize) -> Self::Store { ($($t::alloc(chunks),)*) }
            #[inline(always)]
            unsafe fn write(store: &Self::Store, chunk: usize, v: Self) {
                // SAFETY: forwarded contract.
                unsafe { $($t::write(&store.$i, chunk, v.$i);)* }
            }
            unsafe fn finish(store: Self::Store, space: &Space) -> Self::Multi {
                // SAFETY: forwarded contract.
                unsafe { ($($t::finish(store.$i, space),)*) }
            }
        }
    };
}
tuple_output!(A 0);
tuple_output!(A 0, B 1);
tuple_output!(A 0, B 1, C 2);
tuple_output!(A 0, B 1, C 2, D 3);
