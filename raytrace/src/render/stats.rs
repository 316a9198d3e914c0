//! What a render measured.

use super::{Precision, Technique};
use crate::aggregate::BvhInfo;
use crate::trace::RayCount;
use crate::waves::{LaneUse, Secondary};

/// What a render measured.
#[derive(Clone, Debug)]
pub struct Stats {
    /// The technique.
    pub technique: Technique,
    /// Its precision (the reference's is f64).
    pub precision: Precision,
    /// Threads used.
    pub threads: usize,
    /// Objects in the scene.
    pub objects: usize,
    /// Fraction of pixels whose primary ray hits an object.
    pub occupancy: f64,
    /// Tiles in the image.
    pub tiles_total: usize,
    /// Tiles where no primary ray hits.
    pub tiles_degenerate: usize,
    /// Wall time of the whole render, ms.
    pub time_total_ms: f64,
    /// Time in the primary phase (primary rays and their nearest hits), ms, summed over the
    /// workers and divided by the thread count (so that primary + secondary is about the
    /// wall time when the workers are busy).
    pub time_primary_ms: f64,
    /// Time in the secondary phase (shading, shadow rays, reflection and refraction), ms, on
    /// the same scale.
    pub time_secondary_ms: f64,
    /// Rays traced.
    pub rays: RayCount,
    /// The bounding volume hierarchy rays reached the objects through (its build is part of the
    /// total time), or `None` for exhaustive search.
    pub bvh: Option<BvhInfo>,
    /// How the secondary rays were traced.
    pub secondary: Secondary,
    /// With [`Secondary::Lanes`] over a scene without a hierarchy, how full the ray kernel's
    /// lanes were; `None` when no kernel traced secondary rays.
    pub lanes: Option<LaneUse>,
    /// Bytes per pixel the primary phase hands to the secondary phase through memory: 4 for
    /// the heterogeneous technique (an object id; the direction follows from the pixel and the
    /// hit is recomputed for that one object), where the paper stored direction, id and t
    /// ([`PAPER_HANDOFF_BYTES`]); 0 for the others, which keep each tile's hits in the worker.
    pub handoff_bytes_per_pixel: usize,
    /// Across processes (MPI ranks): what each worker rank did, and how idle the master was;
    /// `None` for a render in one process.
    pub cluster: Option<ClusterStats>,
}

/// A render farmed out to worker processes ([`crate::render::farm`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ClusterStats {
    /// Processes, the master (rank 0) included.
    pub ranks: usize,
    /// Each worker rank's share, rank 1 first.
    pub workers: Vec<RankLoad>,
    /// The fraction of the farm's wall time the master spent waiting for a worker's message
    /// (the rest: handing out tiles, placing results and, for the heterogeneous technique,
    /// its SIMD phase).
    pub master_idle_share: f64,
}

/// One worker rank's share of a farmed render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RankLoad {
    /// Its pool threads.
    pub threads: usize,
    /// Tiles it rendered.
    pub tiles: usize,
    /// Time its threads spent rendering tiles, summed over them, ms.
    pub busy_ms: f64,
}

/// The paper's hand-off per primary ray: the direction (three floats), the object id and t.
pub const PAPER_HANDOFF_BYTES: usize = 3 * 4 + 4 + 4;
