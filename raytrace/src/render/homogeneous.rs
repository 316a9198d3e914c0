//! The paper's homogeneous technique: the image in tiles on the thread pool, each traced
//! completely by one worker (its primary rays first, then their shading, timed apart). The f64
//! reference is the same in one tile.

use super::mimd::{Shader, TileDone, TileJob, render_tiles};
use super::{Options, Rendered, TileView};
use crate::scene::Scene;
use crate::simd_phase::LaneReal;
use crate::trace::{RayCount, Tracer};
use crate::waves::LaneUse;

/// A worker's share: whole tiles, primary rays and all.
pub(super) struct Worker<'t, R: LaneReal> {
    tracer: &'t Tracer<R>,
    shader: Shader<'t, R>,
}

impl<'t, R: LaneReal> Worker<'t, R> {
    /// Set up on the current pool.
    pub fn new(tracer: &'t Tracer<R>, opts: &Options) -> Self {
        Worker { tracer, shader: Shader::new(tracer, opts.secondary) }
    }
}

impl<R: LaneReal> TileJob for Worker<'_, R> {
    fn run(&self, view: &mut TileView<'_>, _ids: &[i32]) -> Result<TileDone, String> {
        let mut count = RayCount::default();
        let tracer = self.tracer;
        let (primary_ms, secondary_ms) =
            self.shader.shade_by_parts(view, &mut count, |x, y, count| tracer.primary(x, y, count));
        let degenerate = view.degenerate();
        Ok(TileDone { rays: count, degenerate, primary_ms, secondary_ms })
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
