//! Reductions per tile: a 2-D space cut into `tw` x `th` tiles (the last ones clipped), each
//! tile's active VPs reduced to one value; the result is one value per tile, row-major. The ray
//! tracer's SIMD phase uses `(|= hit per 32, 32)` to tell the MIMD phase which tiles no primary
//! ray hits.
//!
//! Only operations that are exact whatever the order are offered (or, and, xor, integer sums,
//! max and min of integers, counts), so a tile's value does not depend on how blocks or threads
//! cut it. Spaces of rank 3 reduce each z-slice's tiles apart (tile index
//! `(z * tiles_y + ty) * tiles_x + tx`).

use crate::exec::Ctx;
use crate::lanes::{LANES, Lane, Vi32, Vmask, Vu32};
use crate::reduce::{And, Max, Min, Or, Reduction, Sum, Xor};
use crate::space::{BLOCK_VPS, Space};

/// An order-independent operation a tile reduction can use: `Sum<bool>` counts.
pub trait TileOp: Sync {
    /// The lanes reduced.
    type Lanes: Lane;
    /// One tile's value.
    type Out: Copy + Send + Sync + PartialEq + core::fmt::Debug;
    /// The value of a tile with no active VP.
    fn identity(&self) -> Self::Out;
    /// One VP's contribution.
    fn lift(&self, e: <Self::Lanes as Lane>::Elem) -> Self::Out;
    /// Two contributions combined.
    fn combine(&self, a: Self::Out, b: Self::Out) -> Self::Out;
    /// The contributions of the lanes selected by `bits` (at least one), combined.
    #[inline(always)]
    fn fold(&self, v: Self::Lanes, bits: u32) -> Self::Out {
        let mut acc: Option<Self::Out> = None;
        for (l, &e) in v.to_array().iter().enumerate() {
            if bits & (1 << l) != 0 {
                let e = self.lift(e);
                acc = Some(acc.map_or(e, |a| self.combine(a, e)));
            }
        }
        acc.unwrap_or_else(|| self.identity())
    }
}

macro_rules! tile_op {
    ($op:ident < $t:ty >, $l:ty, $out:ty, $id:expr, |$e:ident| $lift:expr, |$a:ident, $b:ident| $comb:expr) => {
        impl TileOp for $op<$t> {
            type Lanes = $l;
            type Out = $out;
            #[inline(always)]
            fn identity(&self) -> $out {
                $id
            }
            #[inline(always)]
            fn lift(&self, $e: <$l as Lane>::Elem) -> $out {
                $lift
            }
            #[inline(always)]
            fn combine(&self, $a: $out, $b: $out) -> $out {
                $comb
            }
        }
    };
}
/// Masks fold by their bits: no lane loop.
macro_rules! mask_op {
    ($op:ident, $out:ty, $id:expr, |$e:ident| $lift:expr, |$a:ident, $b:ident| $comb:expr, |$v:ident, $m:ident| $fold:expr) => {
        impl TileOp for $op<bool> {
            type Lanes = Vmask;
            type Out = $out;
            #[inline(always)]
            fn identity(&self) -> $out {
                $id
            }
            #[inline(always)]
            fn lift(&self, $e: bool) -> $out {
                $lift
            }
            #[inline(always)]
            fn combine(&self, $a: $out, $b: $out) -> $out {
                $comb
            }
            #[inline(always)]
            fn fold(&self, v: Vmask, bits: u32) -> $out {
                let ($v, $m) = (v.bitmask(), bits);
                $fold
            }
        }
    };
}
mask_op!(Or, bool, false, |e| e, |a, b| a | b, |v, m| v & m != 0);
mask_op!(And, bool, true, |e| e, |a, b| a & b, |v, m| v & m == m);
mask_op!(Xor, bool, false, |e| e, |a, b| a ^ b, |v, m| (v & m).count_ones() % 2 == 1);
mask_op!(Sum, u64, 0, |e| u64::from(e), |a, b| a + b, |v, m| u64::from((v & m).count_ones()));
tile_op!(Sum<i32>, Vi32, i32, 0, |e| e, |a, b| a.wrapping_add(b));
tile_op!(Max<i32>, Vi32, i32, i32::MIN, |e| e, |a, b| a.max(b));
tile_op!(Min<i32>, Vi32, i32, i32::MAX, |e| e, |a, b| a.min(b));
tile_op!(Or<i32>, Vi32, i32, 0, |e| e, |a, b| a | b);
tile_op!(And<i32>, Vi32, i32, !0, |e| e, |a, b| a & b);
tile_op!(Xor<i32>, Vi32, i32, 0, |e| e, |a, b| a ^ b);
tile_op!(Sum<u32>, Vu32, u32, 0, |e| e, |a, b| a.wrapping_add(b));
tile_op!(Max<u32>, Vu32, u32, 0, |e| e, |a, b| a.max(b));
tile_op!(Min<u32>, Vu32, u32, u32::MAX, |e| e, |a, b| a.min(b));

/// [`TileOp`] `O` over the tiles of a space.
#[derive(Clone, Debug)]
pub struct PerTile<O> {
    op: O,
    tw: usize,
    th: usize,
    tiles_x: usize,
    tiles_y: usize,
    tiles: usize,
    /// Most runs a block can make: every chunk loop appends to a buffer of this capacity, made
    /// before the block's chunk loop, so the loop never allocates.
    runs: usize,
}

impl<O: TileOp> PerTile<O> {
    /// `op` over `tw` x `th` tiles of `space` (at least 1 x 1: a zero side counts as 1).
    #[must_use]
    pub fn new(op: O, space: &Space, tw: usize, th: usize) -> PerTile<O> {
        let (tw, th) = (tw.max(1), th.max(1));
        let tiles_x = space.extent(0).div_ceil(tw);
        let tiles_y = space.extent(1).div_ceil(th);
        // A block's VPs lie in at most BLOCK_VPS / width + 2 rows, and a row segment of length L
        // crosses at most L / tw + 1 tiles.
        let runs = (BLOCK_VPS / tw + BLOCK_VPS / space.extent(0) + 3).min(BLOCK_VPS);
        PerTile { op, tw, th, tiles_x, tiles_y, tiles: tiles_x * tiles_y * space.extent(2), runs }
    }

    /// Tiles across and down (per z-slice).
    #[must_use]
    pub fn grid(&self) -> (usize, usize) {
        (self.tiles_x, self.tiles_y)
    }
}

/// Contributions of one block, as runs of (tile, value) in VP order.
pub type TileRuns<T> = Vec<(usize, T)>;

impl<O: TileOp> PerTile<O> {
    /// A chunk that spans rows or tiles, lane by lane (out of line: rare, and it keeps the
    /// common path small enough to inline into the kernel's chunk loop).
    #[inline(never)]
    fn accumulate_lanes(
        &self,
        acc: &mut TileRuns<O::Out>,
        x: Vi32,
        y: Vi32,
        z: Vi32,
        lanes: O::Lanes,
        m: u32,
    ) {
        let (x, y, z) = (x.to_array(), y.to_array(), z.to_array());
        let tile_of = |l: usize| {
            ((z[l] as usize * self.tiles_y) + y[l] as usize / self.th) * self.tiles_x
                + x[l] as usize / self.tw
        };
        for (l, &e) in lanes.to_array().iter().enumerate() {
            if m & (1 << l) == 0 {
                continue;
            }
            let tile = tile_of(l);
            let e = self.op.lift(e);
            match acc.last_mut() {
                Some((t, a)) if *t == tile => *a = self.op.combine(*a, e),
                _ => push_run(acc, (tile, e)),
            }
        }
    }
}

/// A block's runs so far, and the tile of its last in-row chunk: the row (y, z), the x range
/// `[x_lo, x_hi)` that tile covers in it, and its index, so that the chunks after it in the
/// same tile need no division.
#[derive(Debug)]
pub struct TileAcc<T> {
    runs: TileRuns<T>,
    row: (usize, usize),
    span: (usize, usize),
    tile: usize,
}

impl<O: TileOp> Reduction for PerTile<O> {
    type Input = (O::Lanes, Vmask);
    type Acc = TileAcc<O::Out>;
    type Partial = TileRuns<O::Out>;
    type Output = Vec<O::Out>;

    fn init(&self) -> Self::Acc {
        TileAcc { runs: Vec::with_capacity(self.runs), row: (0, 0), span: (0, 0), tile: 0 }
    }

    #[inline(always)]
    fn accumulate(&self, acc: &mut Self::Acc, _slot: usize, c: &Ctx<'_>, (v, m): Self::Input) {
        let m = (m & c.active()).bitmask();
        if m == 0 {
            return;
        }
        let lanes = v;
        // The common case: the chunk lies in one row of one tile, so one tile index serves every
        // lane; it is the last chunk's tile when the chunk is in that tile's span of the same row
        // (no division), and costs two divisions otherwise.
        if let Some([x, y, z]) = c.row_start() {
            let xe = x + LANES - 1;
            let same = acc.row == (y, z) && x >= acc.span.0 && xe < acc.span.1;
            let tile = if same {
                Some(acc.tile)
            } else if x / self.tw == xe / self.tw {
                let tx = x / self.tw;
                acc.row = (y, z);
                acc.span = (tx * self.tw, (tx + 1) * self.tw);
                acc.tile = (z * self.tiles_y + y / self.th) * self.tiles_x + tx;
                Some(acc.tile)
            } else {
                None
            };
            if let Some(tile) = tile {
                let e = self.op.fold(lanes, m);
                match acc.runs.last_mut() {
                    Some((t, a)) if *t == tile => *a = self.op.combine(*a, e),
                    _ => push_run(&mut acc.runs, (tile, e)),
                }
                return;
            }
        }
        self.accumulate_lanes(&mut acc.runs, c.pcoord(0), c.pcoord(1), c.pcoord(2), lanes, m);
    }
    fn finish_block(&self, acc: Self::Acc) -> Self::Partial {
        acc.runs
    }

    fn combine(&self, partials: &[Self::Partial]) -> Vec<O::Out> {
        let mut out = vec![self.op.identity(); self.tiles];
        for p in partials {
            for &(t, v) in p {
                out[t] = self.op.combine(out[t], v);
            }
        }
        out
    }
}

/// Appends a run; the buffer was sized for every run a block can make.
#[inline(always)]
fn push_run<T>(acc: &mut TileRuns<T>, run: (usize, T)) {
    debug_assert!(acc.len() < acc.capacity(), "a block made more tile runs than its bound");
    acc.push(run);
}

/// `PerTile::new` with the operation named by its type: what generated code calls.
#[doc(hidden)]
pub fn per_tile<O: TileOp + Default>(space: &Space, tw: usize, th: usize) -> PerTile<O> {
    PerTile::new(O::default(), space, tw, th)
}
