//! The paper's homogeneous technique: the image in tiles on the thread pool, each traced
//! completely by one worker (its primary rays first, then their shading, timed apart). The f64
//! reference is the same in one tile.

use std::time::Instant;

use super::mimd::{Shader, TileDone, ms, over_tiles};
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
        let t0 = Instant::now();
        let prim: Vec<_> = view.rect.pixels().map(|(x, y)| tracer.primary(x, y, &mut count)).collect();
        let t1 = Instant::now();
        shader.shade(view, &prim, &mut count);
        let degenerate = view.degenerate();
        Ok(TileDone { rays: count, degenerate, primary_ms: ms(t0, t1), secondary_ms: ms(t1, Instant::now()) })
    })?;
    Ok(Rendered::of_tiles(frame, &tiles, totals)
        .with_bvh(tracer.scene.objects.bvh_info())
        .with_lanes(shader.lanes()))
}
