//! Interprocessor communication: every VP reads the value of the VP at the same uni offset.
//!
//! The data flow is identical for the whole space (MultiC's communication operator): for an
//! offset `o`, VP `p` reads `p + o`. What a VP whose neighbour lies outside the space reads is
//! the [`Edge`] mode: the space wraps around (a torus), or a fill value comes in.
//!
//! VPs are stored in row-major order, so a shift is a copy of row segments: it runs at memory
//! speed. Inside a fused kernel, [`crate::Ctx::shifted`] reads the shifted value of one chunk
//! without materialising the whole shifted array.

use rayon::prelude::*;

use crate::lanes::FlatLane;
use crate::multi::{Elem, Multi};
use crate::space::{Exec, Space};

/// What a VP whose neighbour lies outside the space reads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Edge<T> {
    /// Coordinates wrap around: the space is a torus.
    Wrap,
    /// The VP reads this value.
    Fill(T),
}

impl<T: Elem> Edge<T> {
    /// The value read from outside the space (`T::default()` for [`Edge::Wrap`], where it is
    /// never used).
    #[inline(always)]
    #[must_use]
    pub fn fill_value(&self) -> T {
        match self {
            Edge::Wrap => T::default(),
            Edge::Fill(v) => *v,
        }
    }
}

/// Rows handed to one task at a time when a shift runs on several threads.
const ROWS_PER_TASK_MIN_VPS: usize = 16 * 1024;

impl<T: Elem> Multi<T>
where
    T::Lanes: FlatLane,
{
    /// The shifted copy: the result at VP `p` is `self` at `p + offset` (one offset per axis;
    /// missing trailing axes are 0), with `edge` at the border. `a.shift(&[1, 0], Edge::Wrap)`
    /// holds at `(x, y)` the value of `a` at `(x + 1, y)`, wrapping at the right edge.
    ///
    /// # Panics
    /// If `offset` has more entries than the space has axes.
    #[must_use]
    pub fn shift(&self, offset: &[isize], edge: Edge<T>) -> Multi<T> {
        let mut out = Multi::splat(self.space(), T::default());
        self.shift_into(offset, edge, &mut out);
        out
    }

    /// [`Multi::shift`] into an existing multi value (no allocation).
    ///
    /// # Panics
    /// If `offset` has more entries than the space has axes, or `out` belongs to a space of
    /// another shape.
    pub fn shift_into(&self, offset: &[isize], edge: Edge<T>, out: &mut Multi<T>) {
        let space = self.space().clone();
        assert!(
            offset.len() <= space.rank(),
            "shift: {} offsets for a space of rank {}",
            offset.len(),
            space.rank()
        );
        assert!(out.space() == &space, "shift_into: output belongs to another space");
        let mut off = [0_isize; 3];
        off[..offset.len()].copy_from_slice(offset);
        let w = space.extent(0);
        let n = space.len();
        let src = self.as_flat();
        let fill = <T::Lanes as FlatLane>::store_elem(edge.fill_value());
        let dst = &mut out.as_flat_mut()[..n];
        let rows_per_task = ROWS_PER_TASK_MIN_VPS.div_ceil(w).max(1);
        let do_rows = |first_row: usize, rows: &mut [<T::Lanes as FlatLane>::Stored]| {
            for (i, row) in rows.chunks_exact_mut(w).enumerate() {
                shift_row(&space, first_row + i, off, &edge, fill, src, row);
            }
        };
        let parallel = !matches!(space.exec(), Exec::Serial) && n > 2 * ROWS_PER_TASK_MIN_VPS;
        if parallel {
            space.install(|| {
                dst.par_chunks_mut(rows_per_task * w)
                    .enumerate()
                    .for_each(|(t, rows)| do_rows(t * rows_per_task, rows));
            });
        } else {
            do_rows(0, dst);
        }
    }
}

/// Fills one destination row (`row` counts rows over axes 1 and 2) from the source.
fn shift_row<T: Elem, S: Copy>(
    space: &Space,
    row: usize,
    off: [isize; 3],
    edge: &Edge<T>,
    fill: S,
    src: &[S],
    dst: &mut [S],
) {
    let (w, h, d) = (space.extent(0), space.extent(1), space.extent(2));
    let y = (row % h) as isize + off[1];
    let z = (row / h) as isize + off[2];
    let wrap = matches!(edge, Edge::Wrap);
    let resolve = |v: isize, e: usize| -> Option<usize> {
        if v >= 0 && (v as usize) < e {
            Some(v as usize)
        } else if wrap {
            Some(v.rem_euclid(e as isize) as usize)
        } else {
            None
        }
    };
    let (Some(sy), Some(sz)) = (resolve(y, h), resolve(z, d)) else {
        dst.fill(fill);
        return;
    };
    let srow = &src[(sz * h + sy) * w..][..w];
    if wrap {
        let k = off[0].rem_euclid(w as isize) as usize;
        dst[..w - k].copy_from_slice(&srow[k..]);
        dst[w - k..].copy_from_slice(&srow[..k]);
    } else if off[0].unsigned_abs() >= w {
        dst.fill(fill);
    } else if off[0] >= 0 {
        let k = off[0] as usize;
        dst[..w - k].copy_from_slice(&srow[k..]);
        dst[w - k..].fill(fill);
    } else {
        let k = off[0].unsigned_abs();
        dst[..k].fill(fill);
        dst[k..].copy_from_slice(&srow[..w - k]);
    }
}
