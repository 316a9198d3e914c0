//! The tiled-simd technique, SIMD inside MIMD as SPMD renderers do today: each worker runs the
//! SIMD phase's kernel on its own tile, then shades it.

use std::sync::{Mutex, PoisonError};
use std::time::Instant;

use super::mimd::{Shader, TileDone, TileJob, ms, render_tiles};
use super::{Options, Rendered, TileView};
use crate::scene::{ObjectId, Scene};
use crate::simd_phase::{self, LaneReal};
use crate::trace::{RayCount, Tracer};
use crate::waves::LaneUse;

/// A worker's share: each tile's kernel, then its shading.
pub(super) struct Worker<'t, R: LaneReal> {
    tracer: &'t Tracer<R>,
    terms: simd_phase::Terms<R>,
    culls: bool,
    /// One culling scratch per pool thread, kept from tile to tile (uncontended locks).
    scratch: Vec<Mutex<simd_phase::Cull<R>>>,
    shader: Shader<'t, R>,
}

impl<'t, R: LaneReal> Worker<'t, R> {
    /// Set up on the current pool.
    pub fn new(tracer: &'t Tracer<R>, opts: &Options) -> Self {
        Worker {
            tracer,
            terms: simd_phase::terms(&tracer.scene),
            culls: simd_phase::culls(&tracer.scene),
            scratch: (0..rayon::current_num_threads().max(1)).map(|_| Mutex::default()).collect(),
            shader: Shader::new(tracer, opts.secondary),
        }
    }
}

impl<R: LaneReal> TileJob for Worker<'_, R> {
    fn run(&self, view: &mut TileView<'_>, _ids: &[i32]) -> Result<TileDone, String> {
        let mut count = RayCount::default();
        let r = view.rect;
        let scene = &self.tracer.scene;
        let t0 = Instant::now();
        // Each tile's kernel over the objects its rays may hit, where culling pays.
        let ids = if self.culls {
            let slot = &self.scratch[rayon::current_thread_index().unwrap_or(0) % self.scratch.len()];
            let mut cull = slot.lock().unwrap_or_else(PoisonError::into_inner);
            simd_phase::primary_tile_culled(scene, &self.terms, &mut cull, (r.x0, r.y0), (r.w, r.h))
        } else {
            simd_phase::primary_tile(scene, &self.terms, (r.x0, r.y0), (r.w, r.h))
        }
        .map_err(|e| format!("SIMD phase: {e}"))?;
        let ids = ids.as_slice();
        let t1 = Instant::now();
        self.shader.shade_from_ids(
            view,
            |x, y| ObjectId::from_lane(ids[(y - r.y0) * r.w + x - r.x0]),
            &mut count,
        );
        count.primary = (r.w * r.h) as u64;
        let degenerate = view.degenerate();
        Ok(TileDone { rays: count, degenerate, primary_ms: ms(t0, t1), secondary_ms: ms(t1, Instant::now()) })
    }

    fn lanes(&self) -> Option<LaneUse> {
        self.shader.lanes()
    }
}

/// Renders on the current pool.
pub(super) fn render<R: LaneReal>(
    scene: &Scene,
    opts: &Options,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Rendered, String> {
    render_tiles::<R>(scene, opts, progress, |tracer, opts| Box::new(Worker::new(tracer, opts)))
}
