//! The MIMD phase's share of every technique: tiles handed to the pool's workers, and the
//! shading of a tile from object ids a SIMD phase found.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;

use super::TileView;
use crate::geom::Ray;
use crate::math::Real;
use crate::scene::ObjectId;
use crate::trace::{RayCount, Tracer};

/// What a worker reports for one tile.
pub(super) struct TileDone {
    /// Rays it traced.
    pub rays: RayCount,
    /// Whether no primary ray in it hit an object.
    pub degenerate: bool,
    /// Time of its primary phase, ms.
    pub primary_ms: f64,
    /// Time of its secondary phase, ms.
    pub secondary_ms: f64,
}

/// The tiles' reports summed: rays, degenerate tiles, and the phase times.
pub(super) struct Totals {
    pub rays: RayCount,
    pub degenerate: usize,
    pub primary_ms: f64,
    pub secondary_ms: f64,
}

/// Runs `work` for every tile on the current pool, each writing its own pixels in place,
/// reporting progress as tiles finish; the reports summed in tile order.
pub(super) fn over_tiles(
    tiles: Vec<TileView<'_>>,
    progress: &(dyn Fn(usize, usize) + Sync),
    work: impl Fn(&mut TileView<'_>) -> Result<TileDone, String> + Sync,
) -> Result<Totals, String> {
    let total = tiles.len();
    let finished = AtomicUsize::new(0);
    let done: Vec<TileDone> = tiles
        .into_par_iter()
        .map(|mut view| {
            let done = work(&mut view)?;
            progress(finished.fetch_add(1, Ordering::Relaxed) + 1, total);
            Ok(done)
        })
        .collect::<Result<_, String>>()?;
    let mut t = Totals { rays: RayCount::default(), degenerate: 0, primary_ms: 0.0, secondary_ms: 0.0 };
    for d in done {
        t.rays += d.rays;
        t.degenerate += usize::from(d.degenerate);
        t.primary_ms += d.primary_ms;
        t.secondary_ms += d.secondary_ms;
    }
    Ok(t)
}

/// Shades a tile given each pixel's nearest object from a SIMD phase: the hit on that one
/// object, exactly as the scalar tracer computes it (the whole primary ray, for a pixel the SIMD
/// phase deferred), and the shading every technique shares.
pub(super) fn shade_from_ids<R: Real>(
    tracer: &Tracer<R>,
    view: &mut TileView<'_>,
    id_at: impl Fn(usize, usize) -> ObjectId,
    count: &mut RayCount,
) {
    for (x, y) in view.rect.pixels() {
        let id = id_at(x, y);
        let (ray, hit) = if id.is_deferred() {
            count.deferred += 1;
            tracer.primary(x, y, count)
        } else {
            let ray = Ray { o: tracer.scene.eye, d: tracer.scene.primary_dir(x, y) };
            let hit = id.index().and_then(|object| tracer.scene.objects.hit_on(object, &ray, R::ZERO));
            (ray, hit)
        };
        let c = tracer.shade_primary(&ray, hit.as_ref(), count);
        view.set((x, y), c, hit.map(|h| (h.object, h.t)));
    }
}

/// Milliseconds from `a` to `b`.
pub(super) fn ms(a: Instant, b: Instant) -> f64 {
    (b - a).as_secs_f64() * 1e3
}
