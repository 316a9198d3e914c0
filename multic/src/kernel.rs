//! The fused-kernel API: one pass over a space, chunk by chunk, on registers.
//!
//! A kernel is a closure called once per chunk with a [`Ctx`]: it reads its inputs with
//! [`Ctx::load`] (or a neighbour's with [`Ctx::shifted`]), computes on lane values, and returns
//! its outputs (a lane value or a tuple of them), which the runtime stores into fresh
//! [`Multi`]s. Nothing is allocated inside the chunk loop, and each output is written once, so a
//! ten-statement kernel costs one read of its inputs and one write of its outputs. This is the
//! API the `kernel!` language generates code for; it is public so that hand-written kernels can
//! use it too.
//!
//! Blocks of [`crate::BLOCK_VPS`] VPs run on the space's threads; within a block the chunks run
//! in VP order on one thread.

use rayon::prelude::*;

use crate::comm::Edge;
use crate::lanes::{FlatLane, LANES, Lane, Vf32, Vi32, Vmask};
use crate::multi::{Elem, Multi};
use crate::reduce::Reduction;
use crate::space::{BLOCK_CHUNKS, Exec, Space};

/// Fewest blocks a parallel task takes: keeps rayon's per-task cost small beside the work.
const MIN_BLOCKS_PER_TASK: usize = 2;

/// Runs `f(block)` for every block and returns the results in block order.
pub(crate) fn collect_blocks<P: Send>(space: &Space, f: impl Fn(usize) -> P + Sync) -> Vec<P> {
    let nb = space.blocks();
    match space.exec() {
        Exec::Serial => (0..nb).map(f).collect(),
        _ if nb == 1 => vec![f(0)],
        Exec::Global => (0..nb).into_par_iter().with_min_len(MIN_BLOCKS_PER_TASK).map(|b| f(b)).collect(),
        Exec::Pool(p) => {
            p.install(|| (0..nb).into_par_iter().with_min_len(MIN_BLOCKS_PER_TASK).map(|b| f(b)).collect())
        }
    }
}

/// Calls `f` with a context for each chunk of `block`, in VP order.
///
/// With `SPLIT`, the full chunks and the space's partial last chunk call `f` from two places:
/// the full chunks' loop sees the active mask as a constant (see [`tail_chunk`]). That suits
/// kernels inlined by force (the kernel language's); a closure the compiler is left to inline
/// is better served by one call site (`SPLIT = false`), where it stays inlined.
#[inline(always)]
pub(crate) fn for_chunks_of_block<const SPLIT: bool>(
    space: &Space,
    block: usize,
    mut f: impl FnMut(&Ctx<'_>),
) {
    let first = block * BLOCK_CHUNKS;
    let end = (first + BLOCK_CHUNKS).min(space.chunks());
    let full = space.len() / LANES;
    let partial = |c: usize| Vmask::first(space.len() - c * LANES);
    if SPLIT {
        // A full chunk's mask is a constant, so the kernel inlined in this loop folds every
        // `active & cond` to `cond`; the one partial chunk at the end of the space goes through
        // an out-of-line copy, after the loop.
        let end_full = end.min(full).max(first);
        walk(space, first, end_full, &mut f, |_| Vmask::all_set());
        if end > end_full {
            walk(space, end_full, end, &mut |c: &Ctx<'_>| tail_chunk(&mut f, c), partial);
        }
    } else {
        walk(space, first, end, &mut f, |c| if c < full { Vmask::all_set() } else { partial(c) });
    }
}

/// Calls `f` for chunks `first..end`, each with its coordinates and the mask `mask(chunk)`.
#[inline(always)]
fn walk(
    space: &Space,
    first: usize,
    end: usize,
    f: &mut impl FnMut(&Ctx<'_>),
    mask: impl Fn(usize) -> Vmask,
) {
    let (width, height, depth) = (space.extent(0), space.extent(1), space.extent(2));
    let mut coord = space.coord(first * LANES);
    let mut chunk = first;
    // Walk runs of chunks that lie in one row (a chunk that spans rows is a run of its own), so
    // that the per-chunk work is the x coordinate.
    while chunk < end {
        let in_row = coord[0] + LANES <= width;
        let run = if in_row { ((width - coord[0]) / LANES).min(end - chunk) } else { 1 };
        let (lo_y, hi_y) = (coord[1], height - 1 - coord[1]);
        let (lo_z, hi_z) = (coord[2], depth - 1 - coord[2]);
        for k in 0..run {
            let c = chunk + k;
            let x = coord[0] + k * LANES;
            // How far every lane may look down / up each axis and stay inside the space
            // (meaningless on axis 0 for a chunk that spans rows, which is never `in_row`).
            let (lo_x, hi_x) = if in_row { (x, width - LANES - x) } else { (0, 0) };
            f(&Ctx {
                space,
                chunk: c,
                coord: [x, coord[1], coord[2]],
                in_row,
                lo: [lo_x, lo_y, lo_z],
                hi: [hi_x, hi_y, hi_z],
                active: mask(c),
            });
        }
        chunk += run;
        // Advance the coordinate of lane 0 without dividing.
        coord[0] += run * LANES;
        while coord[0] >= width {
            coord[0] -= width;
            coord[1] += 1;
            if coord[1] >= height {
                coord[1] = 0;
                coord[2] += 1;
            }
        }
    }
}

/// The kernel on the space's partial last chunk, kept out of line so that the full chunks'
/// call site is the only one the kernel is inlined into.
#[inline(never)]
fn tail_chunk(f: &mut impl FnMut(&Ctx<'_>), c: &Ctx<'_>) {
    f(c);
}

/// The coordinates along `axis` of the VPs from `base` on, for a chunk that spans rows. Kept
/// out of line, and given values rather than the `Ctx`, so the `Ctx` does not escape and its
/// fields (the active mask above all) stay known constants in the kernel inlined around it.
#[inline(never)]
fn pcoord_slow(space: &Space, base: usize, axis: usize) -> Vi32 {
    if axis > 2 {
        return Vi32::splat(0);
    }
    Vi32::from_fn(|l| space.coord(base + l)[axis] as i32)
}

/// What a kernel sees of one chunk: its position in the space and its active lanes.
#[derive(Clone, Copy)]
pub struct Ctx<'s> {
    space: &'s Space,
    chunk: usize,
    coord: [usize; 3],
    in_row: bool,
    /// How far every lane may look down (`lo`) and up (`hi`) each axis and stay in the space.
    lo: [usize; 3],
    hi: [usize; 3],
    active: Vmask,
}

impl<'s> Ctx<'s> {
    /// The space the kernel runs over.
    #[inline(always)]
    #[must_use]
    pub fn space(&self) -> &'s Space {
        self.space
    }

    /// Index of this chunk (its VPs are `chunk * LANES ..`).
    #[inline(always)]
    #[must_use]
    pub fn chunk(&self) -> usize {
        self.chunk
    }

    /// Linear index of lane 0's VP.
    #[inline(always)]
    #[must_use]
    pub fn vp_base(&self) -> usize {
        self.chunk * LANES
    }

    /// The active lanes: those holding a VP of the space (the tail chunk's extra lanes are never
    /// active), narrowed by any enclosing [`Ctx::where_`].
    #[inline(always)]
    #[must_use]
    pub fn active(&self) -> Vmask {
        self.active
    }

    /// Lane 0's coordinates when every lane of the chunk lies in one row of the space (lane `l`
    /// at x + `l`), else `None`.
    #[inline(always)]
    pub(crate) fn row_start(&self) -> Option<[usize; 3]> {
        self.in_row.then_some(self.coord)
    }

    /// Linear VP index of each lane.
    #[inline(always)]
    #[must_use]
    pub fn vp_index(&self) -> Vi32 {
        Vi32::iota() + self.vp_base() as i32
    }

    /// Coordinate of each lane's VP along `axis` (0 for axes beyond the space's rank).
    #[inline(always)]
    #[must_use]
    pub fn pcoord(&self, axis: usize) -> Vi32 {
        if self.in_row {
            match axis {
                0 => Vi32::iota() + self.coord[0] as i32,
                1 | 2 => Vi32::splat(self.coord[axis] as i32),
                _ => Vi32::splat(0),
            }
        } else {
            pcoord_slow(self.space, self.vp_base(), axis)
        }
    }

    /// [`Ctx::pcoord`] as f32 lanes.
    #[inline(always)]
    #[must_use]
    pub fn pcoord_f32(&self, axis: usize) -> Vf32 {
        self.pcoord(axis).to_f32()
    }

    /// This chunk of `m`.
    ///
    /// # Panics
    /// If `m` belongs to a space of another shape.
    #[inline(always)]
    #[must_use]
    pub fn load<T: Elem>(&self, m: &Multi<T>) -> T::Lanes {
        m.chunks()[self.chunk]
    }

    /// The value of `m` at the VP `offset` away along each axis (`offset[a]` for axis `a`), with
    /// `edge` deciding what a VP whose neighbour is outside the space reads. This is the
    /// communication operator inside a kernel: `c.shifted(&t, [-1, 0, 0], Edge::Wrap)` reads
    /// `t` at `x - 1`. In a hot loop, make a [`Neighbor`] once and [`Ctx::read`] it instead.
    ///
    /// # Panics
    /// If `m` belongs to a space of another shape.
    #[inline(always)]
    #[must_use]
    pub fn shifted<T: Elem>(&self, m: &Multi<T>, offset: [isize; 3], edge: Edge<T>) -> T::Lanes
    where
        T::Lanes: FlatLane,
    {
        self.read(&m.neighbor(offset, edge))
    }

    /// This chunk's values of a [`Neighbor`]: `m` read at the VP `offset` away.
    ///
    /// # Panics
    /// If the neighbour's multi belongs to a space of another shape.
    #[inline(always)]
    #[must_use]
    pub fn read<T: Elem>(&self, nb: &Neighbor<'_, T>) -> T::Lanes
    where
        T::Lanes: FlatLane,
    {
        debug_assert!(nb.extents == [self.space.extent(0), self.space.extent(1), self.space.extent(2)]);
        // The common case: every lane's neighbour lies inside the space, so lane l reads VP
        // `base + l + offset`, a single unaligned load.
        let o = nb.offset;
        // Unsigned margins, so that an axis the shift does not move costs nothing.
        let inside = |a: usize| {
            if o[a] >= 0 { o[a] as usize <= self.hi[a] } else { o[a].unsigned_abs() <= self.lo[a] }
        };
        if self.in_row && inside(0) && inside(1) && inside(2) {
            let idx = (self.vp_base() as isize + nb.linear) as usize;
            return T::Lanes::load_unaligned(&nb.flat[idx..idx + LANES]);
        }
        self.shifted_edge(nb.flat, nb.offset, &nb.edge)
    }

    /// [`Ctx::shifted`] for chunks whose neighbours cross the border of the space: for a chunk
    /// in one row, a masked load of the lanes that stay in the row, plus the fill value or a
    /// second masked load of the lanes that wrap around. Compact and branch-light, so that it can
    /// be inlined beside several shifts without spilling the kernel's registers. Marked cold,
    /// so that the register allocator keeps its spills off the kernel's fast path.
    #[cold]
    #[inline(always)]
    fn shifted_edge<T: Elem>(
        &self,
        flat: &[<T::Lanes as FlatLane>::Stored],
        offset: [isize; 3],
        edge: &Edge<T>,
    ) -> T::Lanes
    where
        T::Lanes: FlatLane,
    {
        let edge = *edge;
        if self.in_row {
            let [w, h, d] = [self.space.extent(0), self.space.extent(1), self.space.extent(2)];
            let (y, z) = (self.coord[1] as isize + offset[1], self.coord[2] as isize + offset[2]);
            let row = match (resolve(y, h, &edge), resolve(z, d, &edge)) {
                (Some(y), Some(z)) => (z * h + y) * w,
                _ => return T::Lanes::splat(edge.fill_value()),
            };
            let wi = w as isize;
            let dx = match edge {
                Edge::Wrap => offset[0].rem_euclid(wi),
                Edge::Fill(_) => offset[0],
            };
            // Lane l reads x = xs + l; the lanes with x in 0..w read this row.
            let xs = self.coord[0] as isize + dx;
            let lanes = LANES as isize;
            let (lo, hi) = ((-xs).clamp(0, lanes), (wi - xs).clamp(0, lanes));
            let in_row = if hi > lo { (((1_u64 << hi) - 1) & !((1_u64 << lo) - 1)) as u32 } else { 0 };
            let start = row as isize + xs;
            return match edge {
                Edge::Fill(v) => T::Lanes::load_masked(flat, start, in_row, T::Lanes::splat(v)),
                // After normalising dx, only the right edge overflows: x - w is in the row.
                Edge::Wrap => {
                    let near = T::Lanes::load_masked(flat, start, in_row, T::Lanes::splat(T::default()));
                    let all = ((1_u64 << LANES) - 1) as u32;
                    T::Lanes::load_masked(flat, start - wi, all & !in_row, near)
                }
            };
        }
        self.shifted_slow(flat, offset, &edge)
    }

    /// Lane by lane, for chunks that span rows (spaces narrower than a chunk, say).
    #[cold]
    #[inline(never)]
    fn shifted_slow<T: Elem>(
        &self,
        flat: &[<T::Lanes as FlatLane>::Stored],
        offset: [isize; 3],
        edge: &Edge<T>,
    ) -> T::Lanes
    where
        T::Lanes: FlatLane,
    {
        let base = self.vp_base();
        let n = self.space.len();
        let ext = [self.space.extent(0), self.space.extent(1), self.space.extent(2)];
        T::Lanes::from_fn(|l| {
            if base + l >= n {
                return T::default();
            }
            let c = self.space.coord(base + l);
            let mut src = [0; 3];
            for a in 0..3 {
                match resolve(c[a] as isize + offset[a], ext[a], edge) {
                    Some(v) => src[a] = v,
                    None => return edge.fill_value(),
                }
            }
            <T::Lanes as FlatLane>::load_elem(flat[self.space.linear(src)])
        })
    }

    /// The context narrowed to the active lanes where `cond` holds (MultiC's `where`, or an
    /// `if` on a multi condition). Narrow again to nest; [`Ctx::assign`] on the narrowed
    /// context writes only its lanes.
    #[inline(always)]
    #[must_use]
    pub fn where_(&self, cond: Vmask) -> Ctx<'s> {
        Ctx { active: self.active & cond, ..*self }
    }

    /// The `else` of [`Ctx::where_`]: the active lanes where `cond` does not hold.
    #[inline(always)]
    #[must_use]
    pub fn else_(&self, cond: Vmask) -> Ctx<'s> {
        Ctx { active: self.active.and_not(cond), ..*self }
    }

    /// `*dst = value` on the active lanes only; inactive lanes keep their value.
    #[inline(always)]
    pub fn assign<L: Lane>(&self, dst: &mut L, value: L) {
        *dst = L::select(self.active, value, *dst);
    }

    /// `new` on the active lanes and `old` elsewhere: `x = c.merge(x, x * 0.5)` is a masked
    /// update that reads `x` on the right-hand side.
    #[inline(always)]
    #[must_use]
    pub fn merge<L: Lane>(&self, old: L, new: L) -> L {
        L::select(self.active, new, old)
    }

    /// Whether `cond` holds on any active lane of this chunk.
    #[inline(always)]
    #[must_use]
    pub fn any(&self, cond: Vmask) -> bool {
        (self.active & cond).any()
    }

    /// Whether `cond` holds on every active lane of this chunk.
    #[inline(always)]
    #[must_use]
    pub fn all(&self, cond: Vmask) -> bool {
        self.active.and_not(cond).none()
    }

    /// Number of active lanes of this chunk where `cond` holds.
    #[inline(always)]
    #[must_use]
    pub fn count(&self, cond: Vmask) -> u32 {
        (self.active & cond).count()
    }
}

/// A multi value seen through a fixed shift: what [`Ctx::read`] returns for a chunk is `m` at
/// the VP `offset` away along each axis, with `edge` at the border. Made once per kernel
/// (`m.neighbor([-1, 0, 0], Edge::Fill(0.0))`), so the per-chunk work is a bounds test and a
/// load.
#[derive(Clone, Copy)]
pub struct Neighbor<'a, T: Elem>
where
    T::Lanes: FlatLane,
{
    flat: &'a [<T::Lanes as FlatLane>::Stored],
    offset: [isize; 3],
    linear: isize,
    extents: [usize; 3],
    edge: Edge<T>,
}

impl<T: Elem> Multi<T>
where
    T::Lanes: FlatLane,
{
    /// This value read at the VP `offset` away (one entry per axis; entries beyond the space's
    /// rank must be 0), with `edge` at the border, for use with [`Ctx::read`].
    #[must_use]
    pub fn neighbor(&self, offset: [isize; 3], edge: Edge<T>) -> Neighbor<'_, T> {
        let s = self.space();
        let extents = [s.extent(0), s.extent(1), s.extent(2)];
        let linear = offset[0] + extents[0] as isize * (offset[1] + extents[1] as isize * offset[2]);
        Neighbor { flat: self.as_flat(), offset, linear, extents, edge }
    }
}

/// Resolves a coordinate that may lie outside `0..extent` by the edge mode: wrapped, or `None`
/// when the edge fills.
#[inline(always)]
fn resolve<T: Elem>(v: isize, extent: usize, edge: &Edge<T>) -> Option<usize> {
    if v >= 0 && (v as usize) < extent {
        Some(v as usize)
    } else {
        match edge {
            Edge::Wrap => Some(v.rem_euclid(extent as isize) as usize),
            Edge::Fill(_) => None,
        }
    }
}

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

impl Space {
    /// Runs a fused kernel over every chunk and collects its outputs into multi values.
    ///
    /// ```
    /// use multic::{Space, Vf32};
    /// let s = Space::new_1d(10)?;
    /// let x = s.map(|c| c.pcoord_f32(0));
    /// let y = s.map(|c| c.load(&x) * 2.0 + 1.0);
    /// assert_eq!(y.to_vec()[9], 19.0);
    /// # Ok::<(), multic::SpaceError>(())
    /// ```
    pub fn map<O: Outputs>(&self, f: impl Fn(&Ctx<'_>) -> O + Sync) -> O::Multi {
        self.run((), &(), |c, ()| (f(c), ())).0
    }

    /// Runs a kernel that updates `m` in place, chunk by chunk.
    ///
    /// # Panics
    /// If `m` belongs to a space of another shape.
    pub fn update<T: Elem>(&self, m: &mut Multi<T>, f: impl Fn(&Ctx<'_>, &mut T::Lanes) + Sync) {
        assert!(m.space() == self, "update: the multi belongs to another space");
        self.run(m, &(), |c, slot| {
            f(c, slot);
            ((), ())
        });
    }

    /// Runs a fused kernel and stores its output into an existing multi value (no allocation):
    /// the in-place counterpart of [`Space::map`] for one output.
    ///
    /// # Panics
    /// If `out` belongs to a space of another shape.
    pub fn map_into<T: Elem>(&self, out: &mut Multi<T>, f: impl Fn(&Ctx<'_>) -> T::Lanes + Sync) {
        self.update(out, |c, o| *o = f(c));
    }

    /// Runs a kernel for its side effects on captured state only (no outputs); for a kernel whose
    /// result is a reduction, use [`Space::reduce`].
    pub fn for_each(&self, f: impl Fn(&Ctx<'_>) + Sync) {
        self.run((), &(), |c, ()| {
            f(c);
            ((), ())
        });
    }

    /// Runs a fused kernel that stores outputs and feeds a reduction in the same pass. The
    /// kernel returns `(outputs, input)`, where `input` is the reduction's per-chunk input
    /// (for the built-in reductions, a lane value and the mask of lanes that take part; the
    /// space's inactive tail lanes are removed automatically).
    pub fn map_reduce<O: Outputs, R: Reduction>(
        &self,
        red: &R,
        f: impl Fn(&Ctx<'_>) -> (O, R::Input) + Sync,
    ) -> (O::Multi, R::Output) {
        self.run((), red, |c, ()| f(c))
    }

    /// Runs a kernel whose only result is a reduction: `f` returns the reduction's per-chunk
    /// input.
    ///
    /// ```
    /// use multic::{Space, reduce::Sum};
    /// let s = Space::new_1d(100)?;
    /// let total = s.reduce(&Sum::<f32>::new(), |c| (c.pcoord_f32(0), c.active()));
    /// assert_eq!(total, 4950.0);
    /// # Ok::<(), multic::SpaceError>(())
    /// ```
    pub fn reduce<R: Reduction>(&self, red: &R, f: impl Fn(&Ctx<'_>) -> R::Input + Sync) -> R::Output {
        self.run((), red, |c, ()| ((), f(c))).1
    }
}
