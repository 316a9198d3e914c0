//! The paper's homogeneous technique: the image in tiles on the thread pool, each traced
//! completely by one worker (its primary rays first, then their shading, timed apart). The f64
//! reference is the same in one tile.

use super::mimd::{Shader, TileDone, over_tiles};
use super::{Frame, Options, Rendered, Tiles};
use crate::scene::Scene;
use crate::simd_phase::LaneReal;
use crate::trace::{RayCount, Tracer};

/// Renders on the current pool.
pub(super) fn render<R: LaneReal>(
    scene: &Scene,
    opts: &Options,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Rendered, String> {
    let tracer = Tracer::<R>::with_accel(scene, opts.limits, opts.accel);
    let shader = Shader::new(&tracer, opts.secondary);
    let tiles = Tiles::new(scene.camera.width, scene.camera.height, opts.tile);
    let mut frame = Frame::background(scene);
    let totals = over_tiles(frame.tile_views(&tiles), progress, |view| {
        let mut count = RayCount::default();
        let (primary_ms, secondary_ms) =
            shader.shade_by_parts(view, &mut count, |x, y, count| tracer.primary(x, y, count));
        let degenerate = view.degenerate();
        Ok(TileDone { rays: count, degenerate, primary_ms, secondary_ms })
    })?;
    Ok(Rendered::of_tiles(frame, &tiles, totals)
        .with_bvh(tracer.scene.objects.bvh_info())
        .with_lanes(shader.lanes()))
}
