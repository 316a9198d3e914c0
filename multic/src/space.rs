//! Solution spaces: the shape of the virtual-processor array and how it folds onto lanes and
//! threads.
//!
//! A [`Space`] of 1, 2 or 3 extents is fixed at run time. Its `n` virtual processors (VPs) are
//! stored in row-major order (axis 0 varies fastest) as `ceil(n / LANES)` chunks; the extra lanes
//! of the last chunk are permanently inactive. Chunks are grouped in blocks of [`BLOCK_VPS`] VPs
//! and the blocks are spread over the space's threads.

use std::fmt;
use std::sync::Arc;

use crate::lanes::{LANES, MAX_LANES};

/// VPs per block: the unit of work handed to a thread, and the unit over which reductions
/// accumulate before blocks are combined in order. A multiple of [`MAX_LANES`], so blocks hold
/// whole chunks at every lane width and reductions associate the same way everywhere.
pub const BLOCK_VPS: usize = 1024;
const _: () = assert!(BLOCK_VPS.is_multiple_of(MAX_LANES) && MAX_LANES.is_multiple_of(LANES));

/// Chunks per block in this build.
pub(crate) const BLOCK_CHUNKS: usize = BLOCK_VPS / LANES;

/// Largest number of VPs a space may hold. Coordinates and indices must fit in the 32-bit lanes
/// that kernels compute with.
pub const MAX_VPS: usize = (i32::MAX as usize) - MAX_LANES;

/// Why a space could not be made.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SpaceError {
    /// A space needs 1, 2 or 3 extents.
    Rank(usize),
    /// An extent was zero.
    ZeroExtent {
        /// The axis whose extent was zero.
        axis: usize,
    },
    /// The product of the extents exceeds [`MAX_VPS`] (or overflows).
    TooLarge {
        /// The extents asked for.
        extents: Vec<usize>,
    },
    /// A thread count of zero.
    ZeroThreads,
    /// The thread pool could not be built.
    Pool(String),
}

impl fmt::Display for SpaceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SpaceError::Rank(n) => write!(f, "a space has 1, 2 or 3 extents, not {n}"),
            SpaceError::ZeroExtent { axis } => write!(f, "extent of axis {axis} is zero"),
            SpaceError::TooLarge { extents } => {
                write!(f, "space {extents:?} holds more than {MAX_VPS} virtual processors")
            }
            SpaceError::ZeroThreads => write!(f, "thread count must be at least 1"),
            SpaceError::Pool(e) => write!(f, "could not build the thread pool: {e}"),
        }
    }
}

impl std::error::Error for SpaceError {}

/// Where a space's blocks run.
#[derive(Clone)]
pub(crate) enum Exec {
    /// rayon's global pool (every core).
    Global,
    /// The calling thread only.
    Serial,
    /// A pool of the space's own.
    Pool(Arc<rayon::ThreadPool>),
}

/// A 1-, 2- or 3-D solution space: its extents, and the threads its kernels run on.
///
/// Cloning is cheap (the thread pool is shared).
#[derive(Clone)]
pub struct Space {
    extents: [usize; 3],
    rank: usize,
    len: usize,
    exec: Exec,
}

impl fmt::Debug for Space {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Space").field("extents", &self.extents()).field("threads", &self.threads()).finish()
    }
}

impl PartialEq for Space {
    /// Spaces are equal when their shapes are (threads do not matter).
    fn eq(&self, other: &Space) -> bool {
        self.rank == other.rank && self.extents == other.extents
    }
}

impl Space {
    /// A space with the given extents (axis 0 first, varying fastest in VP order).
    ///
    /// # Errors
    /// [`SpaceError`] when there are not 1 to 3 extents, an extent is zero, or the space would
    /// hold more than [`MAX_VPS`] VPs.
    pub fn new(extents: &[usize]) -> Result<Space, SpaceError> {
        if extents.is_empty() || extents.len() > 3 {
            return Err(SpaceError::Rank(extents.len()));
        }
        if let Some(axis) = extents.iter().position(|&e| e == 0) {
            return Err(SpaceError::ZeroExtent { axis });
        }
        let len = extents
            .iter()
            .try_fold(1_usize, |acc, &e| acc.checked_mul(e))
            .filter(|&n| n <= MAX_VPS)
            .ok_or_else(|| SpaceError::TooLarge { extents: extents.to_vec() })?;
        let mut ext = [1; 3];
        ext[..extents.len()].copy_from_slice(extents);
        Ok(Space { extents: ext, rank: extents.len(), len, exec: Exec::Global })
    }

    /// A 1-D space of `n` VPs.
    ///
    /// # Errors
    /// As [`Space::new`].
    pub fn new_1d(n: usize) -> Result<Space, SpaceError> {
        Space::new(&[n])
    }

    /// A 2-D space of `width` x `height` VPs (axis 0 is x).
    ///
    /// # Errors
    /// As [`Space::new`].
    pub fn new_2d(width: usize, height: usize) -> Result<Space, SpaceError> {
        Space::new(&[width, height])
    }

    /// A 3-D space.
    ///
    /// # Errors
    /// As [`Space::new`].
    pub fn new_3d(x: usize, y: usize, z: usize) -> Result<Space, SpaceError> {
        Space::new(&[x, y, z])
    }

    /// The same space running on `threads` threads: 1 runs on the calling thread, more on a
    /// pool of the space's own. Results do not depend on the thread count.
    ///
    /// # Errors
    /// [`SpaceError::ZeroThreads`] for 0, [`SpaceError::Pool`] if the pool cannot be built.
    pub fn with_threads(&self, threads: usize) -> Result<Space, SpaceError> {
        let exec = match threads {
            0 => return Err(SpaceError::ZeroThreads),
            1 => Exec::Serial,
            n => Exec::Pool(Arc::new(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .thread_name(|i| format!("multic-{i}"))
                    .build()
                    .map_err(|e| SpaceError::Pool(e.to_string()))?,
            )),
        };
        Ok(Space { exec, ..self.clone() })
    }

    /// The same space on rayon's global pool (the default).
    #[must_use]
    pub fn on_global_pool(&self) -> Space {
        Space { exec: Exec::Global, ..self.clone() }
    }

    /// The extents, axis 0 first.
    #[must_use]
    pub fn extents(&self) -> &[usize] {
        &self.extents[..self.rank]
    }

    /// Extent of `axis` (1 for axes beyond the rank).
    #[must_use]
    pub fn extent(&self, axis: usize) -> usize {
        self.extents.get(axis).copied().unwrap_or(1)
    }

    /// Number of axes (1 to 3).
    #[must_use]
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// Number of virtual processors.
    #[must_use]
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always false: a space holds at least one VP.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Number of lane chunks the VPs are stored in.
    #[must_use]
    pub fn chunks(&self) -> usize {
        self.len.div_ceil(LANES)
    }

    /// Number of blocks of [`BLOCK_VPS`] VPs (the last may be partial).
    #[must_use]
    pub fn blocks(&self) -> usize {
        self.len.div_ceil(BLOCK_VPS)
    }

    /// Threads this space's kernels run on.
    #[must_use]
    pub fn threads(&self) -> usize {
        match &self.exec {
            Exec::Global => rayon::current_num_threads(),
            Exec::Serial => 1,
            Exec::Pool(p) => p.current_num_threads(),
        }
    }

    /// The folding factor: virtual processors per physical lane, `ceil(n / (LANES * threads))`,
    /// counting only threads that get at least one block.
    #[must_use]
    pub fn folding_factor(&self) -> usize {
        let threads = self.threads().min(self.blocks());
        self.len.div_ceil(LANES * threads)
    }

    /// Row-major linear index of a coordinate (axes beyond the rank are 0).
    #[must_use]
    pub fn linear(&self, coord: [usize; 3]) -> usize {
        coord[0] + self.extents[0] * (coord[1] + self.extents[1] * coord[2])
    }

    /// Coordinate of a linear VP index.
    #[must_use]
    pub fn coord(&self, index: usize) -> [usize; 3] {
        let x = index % self.extents[0];
        let rest = index / self.extents[0];
        [x, rest % self.extents[1], rest / self.extents[1]]
    }

    pub(crate) fn exec(&self) -> &Exec {
        &self.exec
    }

    /// Calls `f(i)` for every `i` in `0..n` on the space's threads (at least `min_len` indices
    /// per task), or in order on the calling thread for a one-thread space.
    pub(crate) fn for_each_index(&self, n: usize, min_len: usize, f: impl Fn(usize) + Sync + Send) {
        use rayon::prelude::*;
        match &self.exec {
            Exec::Serial => (0..n).for_each(f),
            Exec::Global => (0..n).into_par_iter().with_min_len(min_len).for_each(f),
            Exec::Pool(p) => p.install(|| (0..n).into_par_iter().with_min_len(min_len).for_each(f)),
        }
    }

    /// Runs `f` inside this space's pool (so that rayon calls inside use it).
    pub fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        match &self.exec {
            Exec::Pool(p) => p.install(f),
            Exec::Global | Exec::Serial => f(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_shapes_are_errors() {
        let cases: &[(&[usize], SpaceError)] = &[
            (&[], SpaceError::Rank(0)),
            (&[1, 2, 3, 4], SpaceError::Rank(4)),
            (&[0], SpaceError::ZeroExtent { axis: 0 }),
            (&[3, 0], SpaceError::ZeroExtent { axis: 1 }),
            (&[usize::MAX, 2], SpaceError::TooLarge { extents: vec![usize::MAX, 2] }),
            (&[1 << 16, 1 << 16], SpaceError::TooLarge { extents: vec![1 << 16, 1 << 16] }),
        ];
        for (ext, err) in cases {
            assert_eq!(Space::new(ext).unwrap_err(), *err, "{ext:?}");
            assert!(!err.to_string().is_empty());
        }
        assert_eq!(Space::new_1d(4).unwrap().with_threads(0).unwrap_err(), SpaceError::ZeroThreads);
    }

    #[test]
    fn folding_counts_lanes_and_threads() {
        let s = Space::new_2d(384, 384).unwrap().with_threads(2).unwrap();
        assert_eq!(s.len(), 384 * 384);
        assert_eq!(s.threads(), 2);
        assert_eq!(s.folding_factor(), (384 * 384usize).div_ceil(LANES * 2));
        let one = Space::new_1d(1).unwrap().with_threads(4).unwrap();
        assert_eq!(one.folding_factor(), 1);
        assert_eq!(one.chunks(), 1);
    }

    #[test]
    fn coords_round_trip() {
        let s = Space::new_3d(5, 3, 7).unwrap();
        for i in 0..s.len() {
            assert_eq!(s.linear(s.coord(i)), i);
        }
    }
}
