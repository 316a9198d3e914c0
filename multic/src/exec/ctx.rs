//! What a kernel sees of one chunk ([`Ctx`]): its position, its active lanes, loads of its
//! inputs and of its neighbours'.

use super::pass::View;
use crate::comm::Edge;
use crate::lanes::{FlatLane, LANES, Lane, Vf32, Vi32, Vmask};
use crate::multi::{Elem, Multi};
use crate::space::Space;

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
    pub(super) space: &'s Space,
    /// The space's extents, by value: read from the space once per walk, so that a shifted
    /// read's shape check is against values the compiler keeps in registers (loaded through
    /// `space`, they were loaded again after every store of the kernel's).
    pub(super) extents: [usize; 3],
    pub(super) chunk: usize,
    pub(super) coord: [usize; 3],
    pub(super) in_row: bool,
    /// How far every lane may look down (`lo`) and up (`hi`) each axis and stay in the space.
    pub(super) lo: [usize; 3],
    pub(super) hi: [usize; 3],
    pub(super) active: Vmask,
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
        Lane::load_ref(&m.chunks()[self.chunk])
    }

    /// This chunk's values of a pass's [`View`] (the chunk of the space this context is at).
    #[inline(always)]
    #[must_use]
    pub fn load_view<T: Elem>(&self, v: View<'_, T>) -> T::Lanes {
        Lane::load_ref(&v.chunks[self.chunk])
    }

    /// [`Ctx::shifted`] of the value a pass's [`View`] shows.
    ///
    /// # Panics
    /// If the view is of a space of another shape.
    #[inline(always)]
    #[must_use]
    pub fn shifted_view<T: Elem>(&self, v: View<'_, T>, offset: [isize; 3], edge: Edge<T>) -> T::Lanes
    where
        T::Lanes: FlatLane,
    {
        self.read(&Neighbor::new(bytemuck::cast_slice(v.chunks), v.extents, offset, edge))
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
        // The unchecked load below relies on the neighbour's values covering this space.
        // (Element by element: an array comparison can become a call to `bcmp`.)
        let e = &nb.extents;
        if e[0] != self.extents[0] || e[1] != self.extents[1] || e[2] != self.extents[2] {
            another_shape();
        }
        // The common case: every lane's neighbour lies inside the space, so lane l reads VP
        // `base + l + offset`, a single unaligned load.
        let o = nb.offset;
        // Unsigned margins, so that an axis the shift does not move costs nothing.
        let inside = |a: usize| {
            if o[a] >= 0 { o[a] as usize <= self.hi[a] } else { o[a].unsigned_abs() <= self.lo[a] }
        };
        let edge: T::Lanes;
        let chunk = if self.in_row && inside(0) && inside(1) && inside(2) {
            let idx = (self.vp_base() as isize + nb.linear) as usize;
            debug_assert!(idx + LANES <= nb.flat.len());
            // SAFETY: every lane's neighbour lies inside the space (the margins just checked), so
            // the last lane's, `idx + LANES - 1`, is below `space.len() <= flat.len()`.
            unsafe { core::slice::from_raw_parts(nb.flat.as_ptr().add(idx), LANES) }
        } else {
            edge = self.shifted_edge(nb.flat, nb.offset, &nb.edge);
            bytemuck::cast_slice(core::slice::from_ref(&edge))
        };
        // One load from either place: the two paths meet as a pointer, not as a chunk of lanes.
        // (Where they met as lanes, the dispatching backend's arrays went through a stack slot,
        // stored and read back at every shifted read: its in-cache stencil 1.4x slower.)
        T::Lanes::load_unaligned(chunk)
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
            let [w, h, d] = self.extents;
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
        shifted_slow(self.space, self.vp_base(), flat, offset, edge)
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
        Neighbor::new(self.as_flat(), [s.extent(0), s.extent(1), s.extent(2)], offset, edge)
    }
}

impl<'a, T: Elem> Neighbor<'a, T>
where
    T::Lanes: FlatLane,
{
    /// The values `flat` of a space of `extents`, read at the VP `offset` away.
    #[inline(always)]
    fn new(
        flat: &'a [<T::Lanes as FlatLane>::Stored],
        extents: [usize; 3],
        offset: [isize; 3],
        edge: Edge<T>,
    ) -> Neighbor<'a, T> {
        let linear = offset[0] + extents[0] as isize * (offset[1] + extents[1] as isize * offset[2]);
        Neighbor { flat, offset, linear, extents, edge }
    }
}

#[cold]
#[inline(never)]
#[track_caller]
fn another_shape() -> ! {
    panic!("a shifted multi value belongs to a space of another shape")
}

/// [`Ctx::shifted`] lane by lane, for chunks that span rows (spaces narrower than a chunk, say).
/// It takes the context's parts by value, so that the context need not be in memory on the
/// kernel's fast path for this call to see it.
#[cold]
#[inline(never)]
fn shifted_slow<T: Elem>(
    space: &Space,
    base: usize,
    flat: &[<T::Lanes as FlatLane>::Stored],
    offset: [isize; 3],
    edge: Edge<T>,
) -> T::Lanes
where
    T::Lanes: FlatLane,
{
    let n = space.len();
    let ext = [space.extent(0), space.extent(1), space.extent(2)];
    T::Lanes::from_fn(|l| {
        if base + l >= n {
            return T::default();
        }
        let c = space.coord(base + l);
        let mut src = [0; 3];
        for a in 0..3 {
            match resolve(c[a] as isize + offset[a], ext[a], &edge) {
                Some(v) => src[a] = v,
                None => return edge.fill_value(),
            }
        }
        <T::Lanes as FlatLane>::load_elem(flat[space.linear(src)])
    })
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
