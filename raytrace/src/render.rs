//! The techniques: the paper's homogeneous one (a master splits the image into tiles, pool
//! workers trace each tile completely), its heterogeneous one (a SIMD phase finds every primary
//! ray's nearest object at once, then pool workers shade the live tiles), and the f64 reference
//! (the same tracer in f64, row by row), and what a render reports.

use std::time::Instant;

use rayon::prelude::*;

use crate::geom::Ray;
use crate::math::Real;
use crate::scene::Scene;
use crate::simd::LaneReal;
use crate::trace::{Hit, Limits, RayCount, Tracer};

/// How to render.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Technique {
    /// Tiles on the thread pool, each traced completely (primary and secondary rays).
    Homogeneous,
    /// The paper's heterogeneous technique: the SIMD phase (a multic kernel over the whole
    /// image) finds each pixel's nearest object and the tiles no primary ray hits; pool workers
    /// then shade the other tiles and trace their secondary rays (and the primary rays the SIMD
    /// phase deferred: those that may meet an object without a kernel in lanes).
    Heterogeneous,
    /// SIMD inside MIMD, as modern SPMD renderers do: each pool worker runs the SIMD phase's
    /// kernel on its own tile, then shades it.
    TiledSimd,
    /// The same tracer in f64 throughout: the accuracy reference.
    Reference,
}

impl Technique {
    /// The name the CLI and the stats use.
    pub fn name(self) -> &'static str {
        match self {
            Technique::Homogeneous => "homogeneous",
            Technique::Heterogeneous => "heterogeneous",
            Technique::TiledSimd => "tiled-simd",
            Technique::Reference => "reference",
        }
    }
}

/// The precision the homogeneous, heterogeneous and tiled-simd techniques trace in (the SIMD
/// phase's lanes included); the reference is always f64.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Precision {
    /// f32 throughout: 16 lanes per AVX-512 register.
    #[default]
    F32,
    /// f64 throughout: 8 lanes per register, and the reference's arithmetic.
    F64,
}

impl Precision {
    /// `f32` or `f64`.
    pub fn name(self) -> &'static str {
        match self {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        }
    }
}

/// Render settings.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// The technique.
    pub technique: Technique,
    /// Its precision (not the reference's, which is f64).
    pub precision: Precision,
    /// Tile side in pixels (homogeneous).
    pub tile: usize,
    /// Worker threads (`None`: every core).
    pub threads: Option<usize>,
    /// Ray-tree limits.
    pub limits: Limits,
}

impl Default for Options {
    fn default() -> Options {
        Options {
            technique: Technique::Homogeneous,
            precision: Precision::F32,
            tile: 32,
            threads: None,
            limits: Limits::default(),
        }
    }
}

/// A rendered image and its per-pixel outputs.
#[derive(Clone, Debug)]
pub struct Frame {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Linear RGB, row-major from the top-left.
    pub rgb: Vec<[f32; 3]>,
    /// Object id of each primary ray's first hit (scene order), -1 for none.
    pub ids: Vec<i32>,
    /// Distance to each primary ray's first hit along its unit direction, +inf for none.
    pub depth: Vec<f32>,
}

/// What a render measured.
#[derive(Clone, Debug)]
pub struct Stats {
    /// Technique name.
    pub technique: &'static str,
    /// `f32` or `f64` (the reference's is f64).
    pub precision: &'static str,
    /// Threads used.
    pub threads: usize,
    /// Objects in the scene.
    pub objects: usize,
    /// Fraction of pixels whose primary ray hits an object.
    pub occupancy: f64,
    /// Tiles in the image.
    pub tiles_total: usize,
    /// Tiles where no primary ray hits.
    pub tiles_degenerate: usize,
    /// Wall time of the whole render, ms.
    pub time_total_ms: f64,
    /// Time in the primary phase (primary rays and their nearest hits), ms, summed over the
    /// workers and divided by the thread count (so that primary + secondary is about the
    /// wall time when the workers are busy).
    pub time_primary_ms: f64,
    /// Time in the secondary phase (shading, shadow rays, reflection and refraction), ms, on
    /// the same scale.
    pub time_secondary_ms: f64,
    /// Rays traced.
    pub rays: RayCount,
    /// Bytes per pixel the primary phase hands to the secondary phase through memory: 4 for
    /// the heterogeneous technique (an object id; the direction follows from the pixel and the
    /// hit is recomputed for that one object), where the paper stored direction, id and t
    /// ([`PAPER_HANDOFF_BYTES`]); 0 for the others, which keep each tile's hits in the worker.
    pub handoff_bytes_per_pixel: usize,
}

/// The paper's hand-off per primary ray: the direction (three floats), the object id and t.
pub const PAPER_HANDOFF_BYTES: usize = 3 * 4 + 4 + 4;

/// Renders a scene. The scene must have passed [`Scene::validate`].
///
/// # Errors
/// When the thread pool cannot be built or the tile size is zero.
pub fn render(scene: &Scene, opts: &Options) -> Result<(Frame, Stats), String> {
    render_with_progress(scene, opts, &|_, _| {})
}

/// [`render`], calling `progress(done, total)` from the workers as tiles finish.
///
/// # Errors
/// As [`render`].
pub fn render_with_progress(
    scene: &Scene,
    opts: &Options,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(Frame, Stats), String> {
    if opts.tile == 0 {
        return Err("tile size must be at least 1".into());
    }
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(t) = opts.threads {
        if t == 0 {
            return Err("thread count must be at least 1".into());
        }
        builder = builder.num_threads(t);
    }
    let pool = builder.build().map_err(|e| format!("thread pool: {e}"))?;
    let start = Instant::now();
    let threads = pool.current_num_threads();
    let (frame, rays, tiles_total, tiles_degenerate, phase_ms) =
        pool.install(|| match (opts.technique, opts.precision) {
            (Technique::Homogeneous, Precision::F32) => Ok(tiled::<f32>(scene, opts, progress)),
            (Technique::Homogeneous, Precision::F64) => Ok(tiled::<f64>(scene, opts, progress)),
            (Technique::Heterogeneous, Precision::F32) => heterogeneous::<f32>(scene, opts, progress),
            (Technique::Heterogeneous, Precision::F64) => heterogeneous::<f64>(scene, opts, progress),
            (Technique::TiledSimd, Precision::F32) => tiled_simd::<f32>(scene, opts, progress),
            (Technique::TiledSimd, Precision::F64) => tiled_simd::<f64>(scene, opts, progress),
            (Technique::Reference, _) => {
                let side = scene.camera.width.max(scene.camera.height);
                Ok(tiled::<f64>(scene, &Options { tile: side, ..*opts }, progress))
            }
        })?;
    let hits = frame.ids.iter().filter(|&&i| i >= 0).count();
    // The heterogeneous technique's phases are wall times already (they run one after the
    // other, each on every worker); the others' are summed over the workers.
    let workers =
        if opts.technique == Technique::Heterogeneous { 1.0 } else { threads.min(tiles_total).max(1) as f64 };
    let stats = Stats {
        time_primary_ms: phase_ms.0 / workers,
        time_secondary_ms: phase_ms.1 / workers,
        technique: opts.technique.name(),
        precision: if opts.technique == Technique::Reference { "f64" } else { opts.precision.name() },
        // The reference is one path: a single tile, so a single thread does the work.
        threads: threads.min(tiles_total),
        objects: scene.objects.len(),
        occupancy: hits as f64 / frame.ids.len() as f64,
        tiles_total,
        tiles_degenerate,
        time_total_ms: start.elapsed().as_secs_f64() * 1e3,
        rays,
        handoff_bytes_per_pixel: if opts.technique == Technique::Heterogeneous {
            size_of::<i32>()
        } else {
            0
        },
    };
    Ok((frame, stats))
}

/// What a technique returns: the frame, rays traced, tiles, degenerate tiles, and the time of
/// the primary and secondary phases (ms).
type Rendered = (Frame, RayCount, usize, usize, (f64, f64));

/// The heterogeneous technique on the current pool: the SIMD phase over the whole image, then
/// the MIMD phase over the live tiles only. The SIMD phase hands over one object id per pixel
/// (4 bytes; the direction follows from the pixel, and the hit itself is recomputed exactly for
/// that one object), so shading sees the same hits as the homogeneous technique and the images
/// are bit-identical.
fn heterogeneous<R: LaneReal>(
    scene: &Scene,
    opts: &Options,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Rendered, String> {
    let tracer = Tracer::<R>::new(scene, opts.limits);
    let (w, h) = (scene.camera.width, scene.camera.height);
    let t = opts.tile;
    let t0 = Instant::now();
    // On the current pool (the render's), like the MIMD phase after it.
    let simd = crate::simd::primary(&tracer.scene, None, t).map_err(|e| format!("SIMD phase: {e}"))?;
    let ids = simd.ids.as_slice();
    let t1 = Instant::now();
    let (tx, ty) = simd.tiles;
    let live: Vec<(usize, usize)> = (0..ty)
        .flat_map(|y| (0..tx).map(move |x| (x, y)))
        .filter(|&(x, y)| simd.live[y * tx + x])
        .map(|(x, y)| (x * t, y * t))
        .collect();
    let done = over_tiles(&live, progress, |x0, y0| {
        let mut count = RayCount::default();
        let (x1, y1) = ((x0 + t).min(w), (y0 + t).min(h));
        let px = shade_from_ids(&tracer, (x0, y0), (x1, y1), |x, y| ids[y * w + x], &mut count);
        Ok((px, count, (0.0, 0.0)))
    })?;
    let (frame, mut rays, _, _) = assemble(scene, done);
    rays.primary = (w * h) as u64;
    let degenerate = tx * ty - live.len();
    Ok((frame, rays, tx * ty, degenerate, (ms(t0, t1), ms(t1, Instant::now()))))
}

/// One pixel's colour and hit, with its coordinates.
type Shaded = (usize, usize, crate::math::V3<f32>, Option<(usize, f32)>);

/// The MIMD phase's work on the pixels `(x0..x1, y0..y1)` given each one's nearest object from
/// a SIMD phase: the hit on that one object, exactly as the scalar tracer computes it (the whole
/// primary ray, for a pixel the SIMD phase deferred), and the shading every technique shares.
fn shade_from_ids<R: Real>(
    tracer: &Tracer<R>,
    (x0, y0): (usize, usize),
    (x1, y1): (usize, usize),
    id_at: impl Fn(usize, usize) -> i32,
    count: &mut RayCount,
) -> Vec<Shaded> {
    let mut px = Vec::with_capacity((x1 - x0) * (y1 - y0));
    for y in y0..y1 {
        for x in x0..x1 {
            let id = id_at(x, y);
            let (ray, hit) = if id == crate::simd::DEFER {
                count.deferred += 1;
                tracer.primary(x, y, count)
            } else {
                let ray = Ray { o: tracer.scene.eye, d: tracer.scene.primary_dir(x, y) };
                let hit = usize::try_from(id).ok().and_then(|object| {
                    let (t, normal) = tracer.scene.solids[object].first_hit(&ray, R::ZERO)?;
                    Some(Hit { t, object, normal })
                });
                (ray, hit)
            };
            let c = tracer.shade_primary(&ray, hit.as_ref(), count);
            px.push((x, y, to_f32(c), hit.map(|h| (h.object, h.t.f64() as f32))));
        }
    }
    px
}

/// A frame of background pixels that no ray hit.
fn background_frame(scene: &Scene) -> Frame {
    let (w, h) = (scene.camera.width, scene.camera.height);
    let b = scene.background.map(|c| c as f32);
    Frame {
        width: w,
        height: h,
        rgb: vec![b; w * h],
        ids: vec![-1; w * h],
        depth: vec![f32::INFINITY; w * h],
    }
}

/// Writes shaded pixels into the frame.
fn put(frame: &mut Frame, px: Vec<Shaded>) {
    for (x, y, c, hit) in px {
        let i = y * frame.width + x;
        frame.rgb[i] = [c.x, c.y, c.z];
        if let Some((obj, t)) = hit {
            frame.ids[i] = obj as i32;
            frame.depth[i] = t;
        }
    }
}

/// The tiled-simd technique: each worker runs the SIMD kernel on its own tile, then shades it.
fn tiled_simd<R: LaneReal>(
    scene: &Scene,
    opts: &Options,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Rendered, String> {
    let tracer = Tracer::<R>::new(scene, opts.limits);
    let terms = crate::simd::terms(&tracer.scene);
    let (w, h) = (scene.camera.width, scene.camera.height);
    let t = opts.tile;
    let tiles = tile_origins(w, h, t);
    let done = over_tiles(&tiles, progress, |x0, y0| {
        let mut count = RayCount::default();
        let (x1, y1) = ((x0 + t).min(w), (y0 + t).min(h));
        let t0 = Instant::now();
        let ids = crate::simd::primary_tile(&tracer.scene, &terms, (x0, y0), (x1 - x0, y1 - y0))
            .map_err(|e| format!("SIMD phase: {e}"))?;
        let ids = ids.as_slice();
        let t1 = Instant::now();
        let tw = x1 - x0;
        let px = shade_from_ids(&tracer, (x0, y0), (x1, y1), |x, y| ids[(y - y0) * tw + x - x0], &mut count);
        count.primary = (tw * (y1 - y0)) as u64;
        Ok((px, count, (ms(t0, t1), ms(t1, Instant::now()))))
    })?;
    let (frame, rays, degenerate, phase) = assemble(scene, done);
    Ok((frame, rays, tiles.len(), degenerate, phase))
}

/// The top-left pixels of the `t` x `t` tiles of a `w` x `h` image, row by row.
fn tile_origins(w: usize, h: usize, t: usize) -> Vec<(usize, usize)> {
    (0..h.div_ceil(t)).flat_map(|ty| (0..w.div_ceil(t)).map(move |tx| (tx * t, ty * t))).collect()
}

/// What a worker returns for one tile: its pixels, its rays, and the time of its primary and
/// secondary phases (ms).
type TileDone = (Vec<Shaded>, RayCount, (f64, f64));

/// A colour rounded to the frame's f32 (exact for f32).
fn to_f32<R: Real>(c: crate::math::V3<R>) -> crate::math::V3<f32> {
    crate::math::V3::new(c.x.f64() as f32, c.y.f64() as f32, c.z.f64() as f32)
}

/// Milliseconds from `a` to `b`.
fn ms(a: Instant, b: Instant) -> f64 {
    (b - a).as_secs_f64() * 1e3
}

/// Runs `work` for every tile origin on the current pool, reporting progress as tiles finish.
fn over_tiles(
    tiles: &[(usize, usize)],
    progress: &(dyn Fn(usize, usize) + Sync),
    work: impl Fn(usize, usize) -> Result<TileDone, String> + Sync,
) -> Result<Vec<TileDone>, String> {
    let finished = std::sync::atomic::AtomicUsize::new(0);
    tiles
        .par_iter()
        .map(|&(x0, y0)| {
            let done = work(x0, y0)?;
            let n = finished.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress(n, tiles.len());
            Ok(done)
        })
        .collect()
}

/// The frame from the tiles' pixels (background elsewhere), with the rays, the tiles where no
/// primary ray hits, and the phase times summed over the tiles.
fn assemble(scene: &Scene, done: Vec<TileDone>) -> (Frame, RayCount, usize, (f64, f64)) {
    let mut frame = background_frame(scene);
    let (mut rays, mut degenerate, mut phase) = (RayCount::default(), 0, (0.0, 0.0));
    for (px, count, (p, s)) in done {
        rays += count;
        phase.0 += p;
        phase.1 += s;
        degenerate += usize::from(px.iter().all(|p| p.3.is_none()));
        put(&mut frame, px);
    }
    (frame, rays, degenerate, phase)
}

/// Traces the image tile by tile on the current pool; each tile completely.
fn tiled<R: Real>(scene: &Scene, opts: &Options, progress: &(dyn Fn(usize, usize) + Sync)) -> Rendered {
    let tracer = Tracer::<R>::new(scene, opts.limits);
    let (w, h) = (scene.camera.width, scene.camera.height);
    let t = opts.tile;
    let tiles = tile_origins(w, h, t);
    let done = over_tiles(&tiles, progress, |x0, y0| {
        // The tile's primary rays first, then their shading, timed apart.
        let mut count = RayCount::default();
        let t0 = Instant::now();
        let mut prim = Vec::with_capacity(t * t);
        for y in y0..(y0 + t).min(h) {
            for x in x0..(x0 + t).min(w) {
                let (ray, hit) = tracer.primary(x, y, &mut count);
                prim.push((x, y, ray, hit));
            }
        }
        let t1 = Instant::now();
        let px = prim
            .iter()
            .map(|(x, y, ray, hit)| {
                let c = tracer.shade_primary(ray, hit.as_ref(), &mut count);
                (*x, *y, to_f32(c), hit.map(|h| (h.object, h.t.f64() as f32)))
            })
            .collect();
        Ok((px, count, (ms(t0, t1), ms(t1, Instant::now()))))
    });
    // The workers above cannot fail.
    let (frame, rays, degenerate, phase) = assemble(scene, done.unwrap_or_default());
    (frame, rays, tiles.len(), degenerate, phase)
}
