//! The techniques: the paper's homogeneous one (a master splits the image into tiles, pool
//! workers trace each tile completely), its heterogeneous one (a SIMD phase finds every primary
//! ray's nearest object at once, then pool workers shade the live tiles), and the f64 reference
//! (the same tracer in f64, one tile), and what a render reports. One file per technique; the
//! film they write into (`film.rs`); the MIMD phase's tile work they share (`mimd.rs`).

pub mod farm;
mod film;
mod heterogeneous;
mod homogeneous;
mod mimd;
mod stats;
mod tiled_simd;
mod wire;

use std::fmt;
use std::time::Instant;

pub use crate::scene::{Rect, Tiles};
pub use film::{Frame, TilePixels, TileView};
pub use stats::{ClusterStats, PAPER_HANDOFF_BYTES, RankLoad, Stats};

use crate::aggregate::{Accel, BvhInfo};
use crate::scene::Scene;
use crate::trace::{Limits, RayCount};
use crate::waves::LaneUse;
pub use crate::waves::Secondary;

/// How to render.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Technique {
    /// Tiles on the thread pool, each traced completely (primary and secondary rays).
    Homogeneous,
    /// The paper's heterogeneous technique: the SIMD phase (a multic kernel over the whole
    /// image) finds each pixel's nearest object and the tiles no primary ray hits; pool workers
    /// then shade the other tiles and trace their secondary rays (and the primary rays the SIMD
    /// phase deferred: those that may meet an object without a kernel in lanes).
    Heterogeneous,
    /// SIMD inside MIMD, as modern SPMD renderers do: each pool worker runs the SIMD phase's
    /// kernel on its own tile, then shades it.
    TiledSimd,
    /// The same tracer in f64 throughout: the accuracy reference.
    Reference,
}

impl Technique {
    /// Bytes per pixel its primary phase hands to its secondary phase through memory (an object
    /// id for the heterogeneous technique; the others keep each tile's hits in the worker).
    pub fn handoff_bytes_per_pixel(self) -> usize {
        if self == Technique::Heterogeneous { size_of::<crate::scene::ObjectId>() } else { 0 }
    }

    /// The name the CLI and the stats use.
    pub fn name(self) -> &'static str {
        match self {
            Technique::Homogeneous => "homogeneous",
            Technique::Heterogeneous => "heterogeneous",
            Technique::TiledSimd => "tiled-simd",
            Technique::Reference => "reference",
        }
    }
}

/// The precision the homogeneous, heterogeneous and tiled-simd techniques trace in (the SIMD
/// phase's lanes included); the reference is always f64.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Precision {
    /// f32 throughout: 16 lanes per AVX-512 register.
    #[default]
    F32,
    /// f64 throughout: 8 lanes per register, and the reference's arithmetic.
    F64,
}

impl fmt::Display for Technique {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl Precision {
    /// `f32` or `f64`.
    pub fn name(self) -> &'static str {
        match self {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        }
    }
}

/// The most worker threads a render accepts.
pub const MAX_THREADS: usize = 256;

/// Render settings.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// The technique.
    pub technique: Technique,
    /// Its precision (not the reference's, which is f64).
    pub precision: Precision,
    /// Tile side in pixels (homogeneous).
    pub tile: usize,
    /// Worker threads (`None`: every core).
    pub threads: Option<usize>,
    /// Ray-tree limits.
    pub limits: Limits,
    /// How rays reach the objects (every technique, the reference included: the hierarchy
    /// changes no hit).
    pub accel: Accel,
    /// How the secondary rays are traced (every technique, the reference included: the image
    /// is the same either way).
    pub secondary: Secondary,
}

impl Default for Options {
    fn default() -> Options {
        Options {
            technique: Technique::Homogeneous,
            precision: Precision::F32,
            tile: 32,
            threads: None,
            limits: Limits::default(),
            accel: Accel::Auto,
            secondary: Secondary::Lanes,
        }
    }
}

impl fmt::Display for Precision {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Renders a scene. The scene must have passed [`Scene::validate`].
///
/// # Errors
/// When the thread pool cannot be built or the tile size is zero.
pub fn render(scene: &Scene, opts: &Options) -> Result<(Frame, Stats), String> {
    render_with_progress(scene, opts, &|_, _| {})
}

/// [`render`], calling `progress(done, total)` from the workers as tiles finish.
///
/// # Errors
/// As [`render`].
pub fn render_with_progress(
    scene: &Scene,
    opts: &Options,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(Frame, Stats), String> {
    let pool = checked_pool(opts)?;
    let start = Instant::now();
    let threads = pool.current_num_threads();
    let Rendered { frame, rays, tiles_total, tiles_degenerate, primary_ms, secondary_ms, bvh, lanes } = pool
        .install(|| match (opts.technique, opts.precision) {
            (Technique::Homogeneous, Precision::F32) => homogeneous::render::<f32>(scene, opts, progress),
            (Technique::Homogeneous, Precision::F64) => homogeneous::render::<f64>(scene, opts, progress),
            (Technique::Heterogeneous, Precision::F32) => heterogeneous::render::<f32>(scene, opts, progress),
            (Technique::Heterogeneous, Precision::F64) => heterogeneous::render::<f64>(scene, opts, progress),
            (Technique::TiledSimd, Precision::F32) => tiled_simd::render::<f32>(scene, opts, progress),
            (Technique::TiledSimd, Precision::F64) => tiled_simd::render::<f64>(scene, opts, progress),
            (Technique::Reference, _) => {
                // One path: a single tile, traced in f64.
                let side = scene.camera.width.max(scene.camera.height);
                homogeneous::render::<f64>(scene, &Options { tile: side, ..*opts }, progress)
            }
        })?;
    // The heterogeneous technique's phases are wall times already (they run one after the
    // other, each on every worker); the others' are summed over the workers.
    let workers =
        if opts.technique == Technique::Heterogeneous { 1.0 } else { threads.min(tiles_total).max(1) as f64 };
    let stats = Stats {
        time_primary_ms: primary_ms / workers,
        time_secondary_ms: secondary_ms / workers,
        technique: opts.technique,
        precision: if opts.technique == Technique::Reference { Precision::F64 } else { opts.precision },
        // The reference is one path: a single tile, so a single thread does the work.
        threads: threads.min(tiles_total),
        objects: scene.objects.len(),
        occupancy: frame.occupancy(),
        tiles_total,
        tiles_degenerate,
        time_total_ms: start.elapsed().as_secs_f64() * 1e3,
        rays,
        bvh,
        secondary: opts.secondary,
        lanes,
        handoff_bytes_per_pixel: opts.technique.handoff_bytes_per_pixel(),
        cluster: None,
    };
    Ok((frame, stats))
}

/// The options checked (tile size, depth, threads) and the pool they ask for.
fn checked_pool(opts: &Options) -> Result<rayon::ThreadPool, String> {
    if opts.tile == 0 {
        return Err("tile size must be at least 1".into());
    }
    if opts.limits.max_depth > Limits::MAX_DEPTH {
        return Err(format!("maximum depth {} is above {}", opts.limits.max_depth, Limits::MAX_DEPTH));
    }
    if opts.threads.is_some_and(|t| t > MAX_THREADS) {
        return Err(format!(
            "{} worker threads is above {MAX_THREADS} (more threads than cores only adds overhead)",
            opts.threads.unwrap_or(0)
        ));
    }
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(t) = opts.threads {
        if t == 0 {
            return Err("thread count must be at least 1".into());
        }
        builder = builder.num_threads(t);
    }
    builder.build().map_err(|e| format!("thread pool: {e}"))
}

/// What a technique returns.
struct Rendered {
    frame: Frame,
    rays: RayCount,
    tiles_total: usize,
    /// Tiles where no primary ray hits.
    tiles_degenerate: usize,
    /// Time of the primary phase, ms (summed over the workers but for the heterogeneous
    /// technique, whose phases are wall times).
    primary_ms: f64,
    /// Time of the secondary phase, ms, likewise.
    secondary_ms: f64,
    /// The hierarchy the objects were reached through, if any.
    bvh: Option<BvhInfo>,
    /// How full the secondary rays' lanes were (`None`: depth first).
    lanes: Option<LaneUse>,
}

impl Rendered {
    /// A technique whose every tile went through the MIMD phase's workers.
    fn of_tiles(frame: Frame, tiles: &Tiles, totals: mimd::Totals) -> Rendered {
        Rendered {
            frame,
            rays: totals.rays,
            tiles_total: tiles.count(),
            tiles_degenerate: totals.degenerate,
            primary_ms: totals.primary_ms,
            secondary_ms: totals.secondary_ms,
            bvh: None,
            lanes: None,
        }
    }

    fn with_bvh(self, bvh: Option<BvhInfo>) -> Rendered {
        Rendered { bvh, ..self }
    }

    fn with_lanes(self, lanes: Option<LaneUse>) -> Rendered {
        Rendered { lanes, ..self }
    }
}
