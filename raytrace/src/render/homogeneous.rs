//! The paper's homogeneous technique: the image in tiles on the thread pool, each traced
//! completely by one worker (its primary rays first, then their shading, timed apart). The f64
//! reference is the same in one tile.

use std::time::Instant;

use super::mimd::{TileDone, ms, over_tiles};
use super::{Frame, Options, Rendered, Tiles};
use crate::math::Real;
use crate::scene::Scene;
use crate::trace::{RayCount, Tracer};

/// Renders on the current pool.
pub(super) fn render<R: Real>(
    scene: &Scene,
    opts: &Options,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Rendered, String> {
    let tracer = Tracer::<R>::with_accel(scene, opts.limits, opts.accel);
    let tiles = Tiles::new(scene.camera.width, scene.camera.height, opts.tile);
    let mut frame = Frame::background(scene);
    let totals = over_tiles(frame.tile_views(&tiles), progress, |view| {
        let mut count = RayCount::default();
        let t0 = Instant::now();
        let prim: Vec<_> = view.rect.pixels().map(|(x, y)| tracer.primary(x, y, &mut count)).collect();
        let t1 = Instant::now();
        for ((x, y), (ray, hit)) in view.rect.pixels().zip(&prim) {
            let c = tracer.shade_primary(ray, hit.as_ref(), &mut count);
            view.set((x, y), c, hit.map(|h| (h.object, h.t)));
        }
        let degenerate = view.degenerate();
        Ok(TileDone { rays: count, degenerate, primary_ms: ms(t0, t1), secondary_ms: ms(t1, Instant::now()) })
    })?;
    Ok(Rendered::of_tiles(frame, &tiles, totals).with_bvh(tracer.scene.objects.bvh_info()))
}
