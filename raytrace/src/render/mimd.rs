//! The MIMD phase's share of every technique: tiles handed to the pool's workers, and the
//! shading of a tile from object ids a SIMD phase found.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;

use std::sync::{Mutex, PoisonError};

use super::{Frame, Options, Rendered, TileView, Tiles};
use crate::geom::Ray;
use crate::math::V3;
use crate::scene::{ObjectId, Scene};
use crate::simd_phase::LaneReal;
use crate::trace::{Hit, RayCount, Tracer};
use crate::waves::{LaneUse, Scratch, Secondary, Waves};

/// What a worker reports for one tile.
#[derive(Clone, Copy, Debug)]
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

/// One technique's work on a tile, set up once per render and run by any pool thread.
pub(super) trait TileJob: Send + Sync {
    /// Renders the tile into `view`; `ids` are the SIMD phase's object ids for its pixels
    /// (row-major, the tile's own) for the technique that hands them over, else empty.
    fn run(&self, view: &mut TileView<'_>, ids: &[i32]) -> Result<TileDone, String>;
    /// How full the secondary rays' lanes were over every tile so far.
    fn lanes(&self) -> Option<LaneUse>;
}

/// Renders a technique whose every tile goes to the pool's workers, on the current pool: its
/// job made once over the tracer, then run on each tile.
pub(super) fn render_tiles<R: LaneReal>(
    scene: &Scene,
    opts: &Options,
    progress: &(dyn Fn(usize, usize) + Sync),
    job: impl for<'t> FnOnce(&'t Tracer<R>, &Options) -> Box<dyn TileJob + 't>,
) -> Result<Rendered, String> {
    let tracer = Tracer::<R>::with_accel(scene, opts.limits, opts.accel);
    let job = job(&tracer, opts);
    let tiles = Tiles::new(scene.camera.width, scene.camera.height, opts.tile);
    // Every tile's job writes each of its pixels.
    let mut frame = Frame::unwritten(scene);
    let totals = over_tiles(frame.tile_views(&tiles), progress, |view| job.run(view, &[]))?;
    Ok(Rendered::of_tiles(frame, &tiles, totals)
        .with_bvh(tracer.scene.objects.bvh_info())
        .with_lanes(job.lanes()))
}

/// The tiles' reports summed: rays, degenerate tiles, and the phase times.
pub(super) struct Totals {
    pub rays: RayCount,
    pub degenerate: usize,
    pub primary_ms: f64,
    pub secondary_ms: f64,
}

/// Runs `work` for every tile (its view, and whatever else the technique pairs with it) on the
/// current pool, each writing its own pixels in place, reporting progress as tiles finish; the
/// reports summed in tile order.
pub(super) fn over_tiles<T: Send>(
    tiles: Vec<T>,
    progress: &(dyn Fn(usize, usize) + Sync),
    work: impl Fn(&mut T) -> Result<TileDone, String> + Sync,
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

/// The most pixels shaded breadth first together (a quarter of a 32 x 32 tile). Smaller parts
/// keep a wave's lanes, queues and tree in the caches: on the built-in scene, both cores, 21
/// interleaved rounds, 256 against 1,024 rendered 48.7 against 51.1 ms (medians; minima 39.5
/// against 41.5), 512 about as 1,024, 128 about as 256 (BENCHMARKS.md, "A wave's host work").
const WAVE_PIXELS: usize = 256;

/// The MIMD phase's shading of tiles: depth first one ray at a time, or breadth first with the
/// secondary rays in lanes ([`Secondary`]), with one worker's queues per pool thread.
pub(super) struct Shader<'a, R: LaneReal> {
    pub tracer: &'a Tracer<R>,
    /// `None`: depth first.
    waves: Option<Waves<R>>,
    scratch: Vec<Mutex<Scratch<R>>>,
}

impl<'a, R: LaneReal> Shader<'a, R> {
    /// Shading as `secondary` says, on the current pool.
    pub fn new(tracer: &'a Tracer<R>, secondary: Secondary) -> Self {
        let waves = (secondary == Secondary::Lanes).then(|| Waves::new(tracer));
        let threads = if waves.is_some() { rayon::current_num_threads().max(1) } else { 0 };
        Shader { tracer, waves, scratch: (0..threads).map(|_| Mutex::default()).collect() }
    }

    /// Shades the tile part by part (at most [`WAVE_PIXELS`] pixels at a time, so a tile of
    /// any size, like the reference's whole image, holds one part's rays and hits, never the
    /// tile's): `primary(x, y, count)` gives each pixel's primary ray and first hit, then the
    /// part is shaded, writing colour, id and depth. Returns the time spent in `primary` and in
    /// the shading, ms.
    pub fn shade_by_parts(
        &self,
        view: &mut TileView<'_>,
        count: &mut RayCount,
        mut primary: impl FnMut(usize, usize, &mut RayCount) -> (Ray<R>, Option<Hit<R>>),
    ) -> (f64, f64) {
        let rect = view.rect;
        let part = WAVE_PIXELS.min(rect.w * rect.h);
        let (mut xy, mut prims) = (Vec::with_capacity(part), Vec::with_capacity(part));
        let mut colours = Vec::with_capacity(part);
        let (mut primary_ms, mut shading_ms) = (0.0, 0.0);
        // In 4 x 4 blocks: the queues then hold neighbourhoods, not rows, and a packet of
        // secondary rays through the hierarchy stays more together (the image is the same in any
        // order: each pixel's rays are its own).
        let mut pixels = rect.pixels_in_blocks();
        loop {
            xy.clear();
            xy.extend(pixels.by_ref().take(WAVE_PIXELS));
            if xy.is_empty() {
                return (primary_ms, shading_ms);
            }
            let t0 = Instant::now();
            prims.clear();
            prims.extend(xy.iter().map(|&(x, y)| primary(x, y, count)));
            let t1 = Instant::now();
            self.shade_part(view, &xy, &prims, &mut colours, count);
            primary_ms += ms(t0, t1);
            shading_ms += ms(t1, Instant::now());
        }
    }

    /// Shades pixels `xy` of the view from their primary rays and hits.
    fn shade_part(
        &self,
        view: &mut TileView<'_>,
        xy: &[(usize, usize)],
        prims: &[(Ray<R>, Option<Hit<R>>)],
        colours: &mut Vec<V3<R>>,
        count: &mut RayCount,
    ) {
        let Some(waves) = &self.waves else {
            for (&xy, (ray, hit)) in xy.iter().zip(prims) {
                let c = self.tracer.shade_primary(ray, hit.as_ref(), count);
                view.set(xy, c, hit.map(|h| (h.object, h.t)));
            }
            return;
        };
        let slot = &self.scratch[rayon::current_thread_index().unwrap_or(0) % self.scratch.len()];
        let mut scratch = slot.lock().unwrap_or_else(PoisonError::into_inner);
        scratch.shade(self.tracer, waves, prims, colours, count);
        for ((&xy, (_, hit)), &c) in xy.iter().zip(prims).zip(colours.iter()) {
            view.set(xy, c, hit.map(|h| (h.object, h.t)));
        }
    }

    /// How full the ray kernel's lanes were, over every tile so far (`None` when depth first or
    /// when the queues go through the hierarchy ray by ray).
    pub fn lanes(&self) -> Option<LaneUse> {
        self.waves.as_ref().filter(|w| w.in_lanes())?;
        let mut all = LaneUse::default();
        for s in &self.scratch {
            all += s.lock().unwrap_or_else(PoisonError::into_inner).lanes;
        }
        Some(all)
    }

    /// Shades a tile given each pixel's nearest object from a SIMD phase: the hit on that one
    /// object, exactly as the scalar tracer computes it (the whole primary ray, for a pixel the
    /// SIMD phase deferred), and the shading every technique shares.
    pub fn shade_from_ids(
        &self,
        view: &mut TileView<'_>,
        id_at: impl Fn(usize, usize) -> ObjectId,
        count: &mut RayCount,
    ) {
        let tracer = self.tracer;
        if let Some(waves) = &self.waves
            && self.shade_named_blocks(view, waves, &id_at, count)
        {
            return;
        }
        self.shade_by_parts(view, count, |x, y, count| {
            let id = id_at(x, y);
            if id.is_deferred() {
                count.deferred += 1;
                tracer.primary(x, y, count)
            } else {
                let ray = Ray { o: tracer.scene.eye, d: tracer.scene.primary_dir(x, y) };
                let hit = id.index().and_then(|object| tracer.scene.objects.hit_on(object, &ray, R::ZERO));
                (ray, hit)
            }
        });
    }

    /// [`Shader::shade_from_ids`] where the waves run in lanes (else `false`, nothing done):
    /// the tile in blocks of whole rows of at most [`WAVE_PIXELS`] pixels (a row that holds more
    /// in pieces), each block's primary rays traced in lanes ([`Scratch::shade_named`]).
    fn shade_named_blocks(
        &self,
        view: &mut TileView<'_>,
        waves: &Waves<R>,
        id_at: &impl Fn(usize, usize) -> ObjectId,
        count: &mut RayCount,
    ) -> bool {
        let r = view.rect;
        let (bw, bh) = (r.w.min(WAVE_PIXELS), (WAVE_PIXELS / r.w.max(1)).clamp(1, r.h.max(1)));
        let slot = &self.scratch[rayon::current_thread_index().unwrap_or(0) % self.scratch.len()];
        let mut scratch = slot.lock().unwrap_or_else(PoisonError::into_inner);
        let (mut colours, mut hits) = (Vec::with_capacity(WAVE_PIXELS), Vec::with_capacity(WAVE_PIXELS));
        for by in (0..r.h).step_by(bh) {
            for bx in (0..r.w).step_by(bw) {
                let (x0, y0, w, h) = (r.x0 + bx, r.y0 + by, bw.min(r.w - bx), bh.min(r.h - by));
                if !scratch.shade_named(
                    self.tracer,
                    waves,
                    (x0, y0, w, h),
                    id_at,
                    &mut colours,
                    &mut hits,
                    count,
                ) {
                    return false;
                }
                for (i, (&c, hit)) in colours.iter().zip(&hits).enumerate() {
                    view.set((x0 + i % w, y0 + i / w), c, *hit);
                }
            }
        }
        true
    }
}

/// Milliseconds from `a` to `b`.
pub(super) fn ms(a: Instant, b: Instant) -> f64 {
    (b - a).as_secs_f64() * 1e3
}
