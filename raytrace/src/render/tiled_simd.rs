//! The tiled-simd technique, SIMD inside MIMD as SPMD renderers do today: each worker runs the
//! SIMD phase's kernel on its own tile, then shades it.

use std::time::Instant;

use super::mimd::{Shader, TileDone, ms, over_tiles};
use super::{Frame, Options, Rendered, Tiles};
use crate::scene::{ObjectId, Scene};
use crate::simd_phase::{self, LaneReal};
use crate::trace::{RayCount, Tracer};

/// Renders on the current pool.
pub(super) fn render<R: LaneReal>(
    scene: &Scene,
    opts: &Options,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Rendered, String> {
    let tracer = Tracer::<R>::with_accel(scene, opts.limits, opts.accel);
    let terms = simd_phase::terms(&tracer.scene);
    let culls = simd_phase::culls(&tracer.scene);
    // One culling scratch per pool thread, kept from tile to tile (uncontended locks).
    let scratch: Vec<std::sync::Mutex<simd_phase::Cull<R>>> =
        (0..rayon::current_num_threads().max(1)).map(|_| std::sync::Mutex::default()).collect();
    let shader = Shader::new(&tracer, opts.secondary);
    let tiles = Tiles::new(scene.camera.width, scene.camera.height, opts.tile);
    let mut frame = Frame::background(scene);
    let totals = over_tiles(frame.tile_views(&tiles), progress, |view| {
        let mut count = RayCount::default();
        let r = view.rect;
        let t0 = Instant::now();
        // Each tile's kernel over the objects its rays may hit, where culling pays.
        let ids = if culls {
            let slot = &scratch[rayon::current_thread_index().unwrap_or(0) % scratch.len()];
            let mut cull = slot.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
            simd_phase::primary_tile_culled(&tracer.scene, &terms, &mut cull, (r.x0, r.y0), (r.w, r.h))
        } else {
            simd_phase::primary_tile(&tracer.scene, &terms, (r.x0, r.y0), (r.w, r.h))
        }
        .map_err(|e| format!("SIMD phase: {e}"))?;
        let ids = ids.as_slice();
        let t1 = Instant::now();
        shader.shade_from_ids(view, |x, y| ObjectId::from_lane(ids[(y - r.y0) * r.w + x - r.x0]), &mut count);
        count.primary = (r.w * r.h) as u64;
        let degenerate = view.degenerate();
        Ok(TileDone { rays: count, degenerate, primary_ms: ms(t0, t1), secondary_ms: ms(t1, Instant::now()) })
    })?;
    Ok(Rendered::of_tiles(frame, &tiles, totals)
        .with_bvh(tracer.scene.objects.bvh_info())
        .with_lanes(shader.lanes()))
}
