//! The paper's heterogeneous technique: the SIMD phase over the whole image, then the MIMD phase
//! over the live tiles only. The SIMD phase hands over one object id per pixel (4 bytes; the
//! direction follows from the pixel, and the hit itself is recomputed exactly for that one
//! object), so shading sees the same hits as the homogeneous technique and the images are
//! bit-identical.

use std::time::Instant;

use super::mimd::{Shader, TileDone, ms, over_tiles};
use super::{Frame, Options, Rendered, Tiles};
use crate::scene::{ObjectId, Scene};
use crate::simd_phase::{self, LaneReal};
use crate::trace::{RayCount, Tracer};

/// Renders on the current pool (the SIMD phase too).
pub(super) fn render<R: LaneReal>(
    scene: &Scene,
    opts: &Options,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Rendered, String> {
    let tracer = Tracer::<R>::with_accel(scene, opts.limits, opts.accel);
    let (w, h) = (scene.camera.width, scene.camera.height);
    let tiles = Tiles::new(w, h, opts.tile);
    let t0 = Instant::now();
    // Tile by tile over the hierarchy's culled objects where that pays, else the whole image at
    // once over every object.
    let simd = if simd_phase::culls(&tracer.scene) {
        simd_phase::primary_culled(&tracer.scene, &simd_phase::terms(&tracer.scene), tiles.side)
    } else {
        simd_phase::primary(&tracer.scene, None, tiles.side)
    }
    .map_err(|e| format!("SIMD phase: {e}"))?;
    let ids = simd.ids.as_slice();
    let t1 = Instant::now();
    let shader = Shader::new(&tracer, opts.secondary);
    let mut frame = Frame::background(scene);
    let live: Vec<_> =
        frame.tile_views(&tiles).into_iter().zip(&simd.live).filter_map(|(v, &l)| l.then_some(v)).collect();
    let degenerate = tiles.count() - live.len();
    let totals = over_tiles(live, progress, |view| {
        let mut count = RayCount::default();
        shader.shade_from_ids(view, |x, y| ObjectId::from_lane(ids[y * w + x]), &mut count);
        Ok(TileDone { rays: count, degenerate: false, primary_ms: 0.0, secondary_ms: 0.0 })
    })?;
    let mut rays = totals.rays;
    rays.primary = (w * h) as u64;
    Ok(Rendered {
        frame,
        rays,
        tiles_total: tiles.count(),
        tiles_degenerate: degenerate,
        primary_ms: ms(t0, t1),
        secondary_ms: ms(t1, Instant::now()),
        bvh: tracer.scene.objects.bvh_info(),
        lanes: shader.lanes(),
    })
}
