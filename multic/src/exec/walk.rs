//! The chunk walk: blocks on the space's threads (rayon's pool, the space's own, or the calling
//! thread), and within a block the chunks in VP order, in runs that lie in one row.

use rayon::prelude::*;

use super::Ctx;
use crate::lanes::{LANES, Vmask};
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
                extents: [width, height, depth],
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
/// call site is the only one the kernel is inlined into. Being out of line, it is compiled
/// once, for the build's baseline; with the dispatching backend it enters the chosen
/// instruction set's copy of itself ([`crate::lanes::dispatch`]), or the last chunk of every
/// space would run its kernel in SSE2.
#[inline(never)]
fn tail_chunk(f: &mut impl FnMut(&Ctx<'_>), c: &Ctx<'_>) {
    crate::lanes::dispatch(
        #[inline(always)]
        || f(c),
    );
}
