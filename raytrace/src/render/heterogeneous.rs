//! The paper's heterogeneous technique: the SIMD phase over the whole image, then the MIMD phase
//! over the live tiles only. The SIMD phase hands over one object id per pixel (4 bytes; the
//! direction follows from the pixel, and the hit itself is recomputed exactly for that one
//! object), so shading sees the same hits as the homogeneous technique and the images are
//! bit-identical.

use std::time::Instant;

use super::mimd::{Shader, TileDone, TileJob, ms, over_tiles};
use super::{Frame, Options, Rendered, TileView, Tiles};
use crate::scene::{ObjectId, Scene};
use crate::simd_phase::{self, LaneReal};
use crate::trace::{RayCount, Tracer};
use crate::waves::LaneUse;

/// The SIMD phase over the whole image, on the current pool: tile by tile over the hierarchy's
/// culled objects where that pays, else the whole image at once over every object.
/// Each pixel's object id (row-major, as the kernels write it) and which tiles any primary ray
/// hits.
pub(super) fn simd<R: LaneReal>(tracer: &Tracer<R>, tiles: &Tiles) -> Result<simd_phase::Primary, String> {
    if simd_phase::culls(&tracer.scene) {
        simd_phase::primary_culled(&tracer.scene, &simd_phase::terms(&tracer.scene), tiles.side)
    } else {
        simd_phase::primary(&tracer.scene, None, tiles.side)
    }
    .map_err(|e| format!("SIMD phase: {e}"))
}

/// A worker's share: the live tiles' shading from the ids the SIMD phase found.
pub(super) struct Worker<'t, R: LaneReal> {
    shader: Shader<'t, R>,
}

impl<'t, R: LaneReal> Worker<'t, R> {
    /// Set up on the current pool.
    pub fn new(tracer: &'t Tracer<R>, opts: &Options) -> Self {
        Worker { shader: Shader::new(tracer, opts.secondary) }
    }

    /// Shades a tile, `id_at(x, y)` giving each pixel's id.
    fn shade(&self, view: &mut TileView<'_>, id_at: impl Fn(usize, usize) -> ObjectId) -> TileDone {
        let mut count = RayCount::default();
        self.shader.shade_from_ids(view, id_at, &mut count);
        TileDone { rays: count, degenerate: false, primary_ms: 0.0, secondary_ms: 0.0 }
    }
}

impl<R: LaneReal> TileJob for Worker<'_, R> {
    /// `ids`: the tile's own, row-major (checked valid when they arrived).
    fn run(&self, view: &mut TileView<'_>, ids: &[i32]) -> Result<TileDone, String> {
        let r = view.rect;
        if ids.len() != r.w * r.h {
            return Err(format!("a {}x{} tile came with {} object ids", r.w, r.h, ids.len()));
        }
        Ok(self.shade(view, |x, y| ObjectId::from_lane(ids[(y - r.y0) * r.w + x - r.x0])))
    }

    fn lanes(&self) -> Option<LaneUse> {
        self.shader.lanes()
    }
}

/// Renders on the current pool (the SIMD phase too).
pub(super) fn render<R: LaneReal>(
    scene: &Scene,
    opts: &Options,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Rendered, String> {
    let tracer = Tracer::<R>::with_accel(scene, opts.limits, opts.accel);
    let w = scene.camera.width;
    let tiles = Tiles::new(w, scene.camera.height, opts.tile);
    let t0 = Instant::now();
    let found = simd(&tracer, &tiles)?;
    let ids = found.ids.as_slice();
    let t1 = Instant::now();
    let worker = Worker::new(&tracer, opts);
    // The live tiles shaded, the others (no primary ray hits anything in them) only filled with
    // the background, on the same pool threads: the frame's pages are first written there.
    let mut frame = Frame::unwritten(scene);
    let views: Vec<_> = frame.tile_views(&tiles).into_iter().zip(found.live.iter().copied()).collect();
    let degenerate = found.live.iter().filter(|&&live| !live).count();
    let totals = over_tiles(views, progress, |(view, live)| {
        if *live {
            Ok(worker.shade(view, |x, y| ObjectId::from_lane(ids[y * w + x])))
        } else {
            view.fill_background(scene);
            Ok(TileDone { rays: RayCount::default(), degenerate: true, primary_ms: 0.0, secondary_ms: 0.0 })
        }
    })?;
    let mut rays = totals.rays;
    rays.primary = (w * scene.camera.height) as u64;
    Ok(Rendered {
        frame,
        rays,
        tiles_total: tiles.count(),
        tiles_degenerate: degenerate,
        primary_ms: ms(t0, t1),
        secondary_ms: ms(t1, Instant::now()),
        bvh: tracer.scene.objects.bvh_info(),
        lanes: worker.lanes(),
    })
}
