//! Scans: the inclusive or exclusive prefix combination of a multi value along one axis of its
//! space (C*'s scan), with the router's operators ([`crate::router::SendOp`]: `+ * max min & | ^`).
//!
//! # Order of combination
//! Each line along the axis (a row for axis 0, a column for axis 1, ...) is scanned on its own,
//! from coordinate 0 up. Along axis 0 a row is cut into segments of [`SEGMENT`] VPs: within a
//! segment the values combine one after another from the segment's start, and each later
//! segment's results are the running total of the segments before it combined with the
//! segment's own prefix: `out[k] = (T0 op T1 op ... op T(j-1)) op (x[s] op ... op x[k])` for `k`
//! in segment `j` starting at `s`, the totals `T` combined in order. Along the other axes every
//! line combines one value after another. The order depends on neither the lane width nor the
//! thread count; integer operations cannot show it. The exclusive scan is the inclusive one moved
//! one place along the line, with the operation's identity at coordinate 0.

use crate::lanes::{FlatLane, LANES, Lane, Vi32, Vmask};
use crate::multi::{Elem, Multi};
use crate::router::SendOp;
use crate::space::Space;

/// VPs per segment of a row, along axis 0. Not a power of two: sixteen segments side by side
/// then start in sixteen different cache sets (a stride of 4,096 bytes would put them all in
/// one, and the gathers would thrash it).
pub const SEGMENT: usize = 1008;

/// The scan of `m` along `axis` (0 to 2; an axis beyond the space's rank has extent 1, where a
/// scan is the identity map), inclusive or exclusive, with operation `O`.
///
/// # Panics
/// If `axis > 2`.
pub fn scan_axis<T: Elem, O: SendOp<T>>(m: &Multi<T>, axis: usize, exclusive: bool) -> Multi<T>
where
    T::Lanes: FlatLane<Stored = T>,
{
    assert!(axis <= 2, "a scan runs along axis 0, 1 or 2, not {axis}");
    let space = m.space();
    let src = m.as_slice();
    // Every element is written below: start from zeroed memory the system maps on first write
    // (no fill pass).
    let mut out = Multi::from_chunks_unchecked(space.clone(), bytemuck::zeroed_vec(space.chunks()));
    {
        let dst = out.as_mut_slice();
        if axis == 0 {
            rows::<T, O>(space, src, dst);
        } else {
            columns::<T, O>(space, src, dst, axis);
        }
    }
    if exclusive {
        shift_exclusive(space, out.as_mut_slice(), axis, O::identity());
    }
    out
}

/// Axis 0: every row's segments, sixteen (a chunk's worth) at a time in lanes, each lane
/// walking its own segment with gathers and scatters; the segments' totals then carried along
/// each row.
fn rows<T: Elem, O: SendOp<T>>(space: &Space, src: &[T], dst: &mut [T])
where
    T::Lanes: FlatLane<Stored = T>,
{
    let (identity, lanes_op, op) = (O::identity, O::combine_lanes, O::combine);
    let w = space.extent(0);
    let nrows = space.len() / w;
    let per_row = w.div_ceil(SEGMENT);
    // Segment `g` is row `g / per_row`, piece `g % per_row`.
    let nseg = nrows * per_row;
    let seg = |g: usize| {
        let (r, j) = (g / per_row, g % per_row);
        let start = r * w + j * SEGMENT;
        (start, SEGMENT.min(w - j * SEGMENT))
    };
    let groups = nseg.div_ceil(LANES);
    let dst_ptr = SharedSlice(dst.as_mut_ptr());
    {
        space.for_each_index(groups, 4, |gi| {
            let first = gi * LANES;
            let count = LANES.min(nseg - first);
            let full = (0..count).all(|l| seg(first + l).1 == SEGMENT);
            let p = dst_ptr;
            if full && count == LANES {
                let starts = Vi32::from_fn(|l| seg(first + l).0 as i32);
                let all = Vmask::all_set().bitmask();
                let mut acc = <T::Lanes as Lane>::splat(identity());
                for k in 0..SEGMENT {
                    let at = starts + k as i32;
                    // SAFETY: `start + k` is inside the segment, inside the space; segments are
                    // disjoint, so no other group writes these elements.
                    unsafe {
                        let v = <T::Lanes as FlatLane>::gather_unchecked(src.as_ptr(), at, all, acc);
                        acc = lanes_op(acc, v);
                        acc.scatter_unchecked(p.0, at, all);
                    }
                }
            } else {
                for l in 0..count {
                    let (start, len) = seg(first + l);
                    let mut acc = identity();
                    for (k, &x) in src.iter().enumerate().skip(start).take(len) {
                        acc = op(acc, x);
                        // SAFETY: as above, one element of this group's own segment.
                        unsafe { *p.0.add(k) = acc };
                    }
                }
            }
        });
    }
    // Carry each row's segment totals along the row, in order.
    if per_row > 1 {
        space.for_each_index(nrows, 4, |r| {
            let p = dst_ptr;
            // SAFETY: row `r` alone, which no other task touches.
            let row = unsafe { core::slice::from_raw_parts_mut(p.0.add(r * w), w) };
            {
                let mut carry = row[SEGMENT - 1];
                for j in 1..per_row {
                    let piece = &mut row[j * SEGMENT..(j * SEGMENT + SEGMENT).min(w)];
                    let total = op(carry, piece[piece.len() - 1]);
                    for e in piece.iter_mut() {
                        *e = op(carry, *e);
                    }
                    carry = total;
                }
            }
        });
    }
}

/// Axes 1 and 2: lines that are neighbours along axis 0 lie side by side in memory, so each step
/// along the axis combines a run of them at once, `out[k] = out[k - 1] op x[k]` a chunk at a
/// time, in memory order (each job a run of chunks of a plane: the plane's width shared among the
/// space's threads, so that each walks long contiguous pieces of its lines).
fn columns<T: Elem, O: SendOp<T>>(space: &Space, src: &[T], dst: &mut [T], axis: usize)
where
    T::Lanes: FlatLane<Stored = T>,
{
    let run_chunks = space.extent(0).div_ceil(LANES).div_ceil(space.threads()).max(1);
    let [w, h, d] = [space.extent(0), space.extent(1), space.extent(2)];
    // Lines start at (x, y, z) with the axis' coordinate 0; they step by `stride`.
    let (stride, len) = if axis == 1 { (w, h) } else { (w * h, d) };
    // Planes of lines: for axis 1, one per z (x varies inside); for axis 2, one per y.
    let planes = if axis == 1 { d } else { h };
    let plane_start = |p: usize| if axis == 1 { p * w * h } else { p * w };
    let runs = w.div_ceil(LANES * run_chunks);
    let dst_ptr = SharedSlice(dst.as_mut_ptr());
    space.for_each_index(planes * runs, 1, |job| {
        let (p, r) = (job / runs, job % runs);
        let x0 = r * LANES * run_chunks;
        let x1 = (x0 + LANES * run_chunks).min(w);
        let base = plane_start(p);
        let ptr = dst_ptr;
        // SAFETY: this job's elements, x in x0..x1 of this plane's lines, which no other job
        // writes.
        let line =
            |k: usize| unsafe { core::slice::from_raw_parts_mut(ptr.0.add(base + k * stride + x0), x1 - x0) };
        line(0).copy_from_slice(&src[base + x0..base + x1]);
        for k in 1..len {
            let (prev, cur) = (line(k - 1), line(k));
            let x = &src[base + k * stride + x0..base + k * stride + x1];
            let mut i = 0;
            while i + LANES <= cur.len() {
                let a = T::Lanes::load_unaligned(&prev[i..i + LANES]);
                let v = T::Lanes::load_unaligned(&x[i..i + LANES]);
                cur[i..i + LANES].copy_from_slice(&lanes_op::<T, O>(a, v).to_array());
                i += LANES;
            }
            for j in i..cur.len() {
                cur[j] = O::combine(prev[j], x[j]);
            }
        }
    });
}

#[inline(always)]
fn lanes_op<T: Elem, O: SendOp<T>>(a: T::Lanes, b: T::Lanes) -> T::Lanes {
    O::combine_lanes(a, b)
}

/// Moves every line's results one place up the axis, the identity at coordinate 0.
fn shift_exclusive<T: Copy + Send + Sync>(space: &Space, dst: &mut [T], axis: usize, identity: T) {
    let [w, h, _] = [space.extent(0), space.extent(1), space.extent(2)];
    let (stride, len) = match axis {
        0 => (1, w),
        1 => (w, h),
        _ => (w * h, space.extent(2)),
    };
    let n = dst.len();
    // Walk each line from its far end: k = len-1 .. 1 takes k-1's value.
    for start in (0..n).filter(|&i| (i / stride) % len == 0) {
        for k in (1..len).rev() {
            dst[start + k * stride] = dst[start + (k - 1) * stride];
        }
        dst[start] = identity;
    }
}

/// A raw pointer the scan's jobs share, each writing elements no other job writes.
#[derive(Clone, Copy)]
struct SharedSlice<T>(*mut T);
// SAFETY: jobs write disjoint elements (disjoint segments, disjoint lines).
unsafe impl<T: Send> Send for SharedSlice<T> {}
// SAFETY: as above.
unsafe impl<T: Send> Sync for SharedSlice<T> {}
