//! The SIMD phase of the heterogeneous technique, in multic's kernel language: the primary ray
//! of every pixel of the image and its nearest object, all at once (the paper's first phase).
//!
//! The kernel is specialised to what the scene contains. A spheres-only scene (the paper's
//! experiments) runs `nearest_sphere`; any other runs `nearest_object`, which intersects spheres,
//! planes and polygons in lanes, and every other solid (boxes, placed primitives, CSG trees of up
//! to [`MAX_LEAVES`] primitives) by its primitives' spans and a boolean program over them (see
//! [`SolidTerms`]). For an object it cannot take (a larger tree) it tests a conservative bounding
//! box: a pixel whose ray may meet such an object before the nearest lane hit gets the id
//! [`DEFER`], and the MIMD phase traces its primary ray in full, so nothing is approximated. The
//! kernels are written once and instantiated in f32 lanes ([`lanes32`]) and f64 lanes
//! ([`lanes64`]); each repeats the scalar tracer's arithmetic of its precision operation for
//! operation (the same primary direction, the same geometric discriminant and stable root pair,
//! the same slabs, the same fused dot products, the same "nearest, first in scene order on ties"
//! rule), so every id they give is [`crate::trace::Tracer::primary`]'s; the tests check it pixel
//! by pixel.
//!
//! **Culling by the hierarchy** (scenes with an [`crate::aggregate::Accel`] hierarchy and at least
//! [`CULL_MIN_OBJECTS`] objects, the measured crossover): the
//! kernels are exhaustive over the objects they are given, which is fastest for the paper's
//! tens of objects and hopeless for thousands; so for a large scene the phase runs tile by tile
//! ([`primary_culled`], [`primary_tile_culled`]), each tile's kernel over only the objects whose
//! boxes meet the pyramid of the tile's corner rays ([`crate::aggregate::Aggregate::in_frustum`],
//! a packet traversal of the hierarchy by the tile's frustum). Culling is conservative, so the
//! ids are the same as the whole scene's kernel's.
//!
//! The phase hands over only the object ids (the MIMD phase recomputes the hit on that one
//! object), and writes them into a buffer the caller may keep from frame to frame
//! ([`primary_into`]): a fresh output costs its page faults (BENCHMARKS.md, the SIMD phase).

mod compile;
mod kernels;
mod terms;

pub use compile::{ray_terms, sphere_terms, terms};
pub use kernels::{lanes32, lanes64};
pub use terms::*;

use multic::{Multi, Space, SpaceError};
use rayon::prelude::*;

use crate::math::{Real, V3};
use crate::scene::{Compiled, ObjectId, Tiles};

/// The id a kernel writes for a pixel whose nearest object the SIMD phase leaves to the MIMD
/// phase (its ray may meet an object that has no kernel in lanes): [`ObjectId::DEFERRED`].
pub const DEFER: i32 = ObjectId::DEFERRED.lane();

/// A precision the SIMD phase runs in: f32 lanes (16 per AVX-512 register) or f64 (8), with the
/// scalar tracer's arithmetic of the same precision repeated operation for operation.
pub trait LaneReal: Real + crate::aggregate::PacketReal + Default + multic::Elem {
    /// glam's vector of this precision (`Vec3`, `DVec3`).
    type V: Copy + core::fmt::Debug + PartialEq + Default + Send + Sync + multic::Elem;
    /// The vector as glam's.
    fn v3(v: V3<Self>) -> Self::V;
    /// glam's vector as ours.
    fn from_v(v: Self::V) -> V3<Self>;
    /// The kernel the terms call for, on `space`, whose VP (0, 0) is pixel `origin`.
    #[doc(hidden)]
    fn run_kernel(
        scene: &Compiled<Self>,
        t: &Terms<Self>,
        space: &Space,
        origin: (usize, usize),
        tile: usize,
        ids: &mut Multi<i32>,
    ) -> Vec<bool>;
    /// The ray kernel (`nearest_ray`) over the rays `o + d t`, `tmin < t < tmax`, on `space`:
    /// per ray its nearest object, -1 for none, [`DEFER`] for the scalar tracer to find, into
    /// `ids`, the distance it is hit at into `ts`, and for a solid the primitive's end that
    /// bounds it there into `evs` ([`RayTerms::leaf_frames`]`[e / 2]`, its entry for an even `e`,
    /// its exit for an odd one; -1 for other objects and where another end lies at that distance).
    #[doc(hidden)]
    fn run_rays(
        t: &RayTerms<Self>,
        space: &Space,
        rays: (&Multi<Self::V>, &Multi<Self::V>),
        span: (&Multi<Self>, &Multi<Self>),
        out: (&mut Multi<i32>, &mut Multi<Self>, &mut Multi<i32>),
    );
    /// The primary rays of the pixels of `space` (a 2-D block whose VP (0, 0) is pixel
    /// `origin`), each traced from the eye against the one object `want` names (a SIMD phase's
    /// answer; none for -1 or [`DEFER`]) by the ray kernel's search (`primary_rays`): each
    /// ray's direction into `dirs` ([`Compiled::primary_dir`]'s bits), and the hit on that
    /// object into `ids` (the object, or -1), `ts` and `evs` as [`LaneReal::run_rays`] gives
    /// them.
    #[doc(hidden)]
    fn run_primary(
        t: &RayTerms<Self>,
        scene: &Compiled<Self>,
        space: &Space,
        origin: (usize, usize),
        want: &Multi<i32>,
        dirs: &mut Multi<Self::V>,
        out: (&mut Multi<i32>, &mut Multi<Self>, &mut Multi<i32>),
    );
    /// The shading kernel (`shade_hits`) over a wave's hits on `space`.
    #[doc(hidden)]
    fn run_shade(
        t: &RayTerms<Self>,
        s: &ShadeTerms<Self>,
        space: &Space,
        hits: &HitLanes<Self>,
        out: &mut ShadedLanes<Self>,
    );
}

/// What the SIMD phase hands over to the MIMD phase.
#[derive(Clone, Debug)]
pub struct Primary {
    /// Per pixel (row-major from the top left), the nearest object, -1 for none, [`DEFER`] for
    /// the MIMD phase to find.
    pub ids: Multi<i32>,
    /// Per tile (row-major), whether any primary ray in it hits an object (or is deferred): the
    /// tiles that are not degenerate.
    pub live: Vec<bool>,
    /// Tiles across and down.
    pub tiles: (usize, usize),
}

/// Runs the SIMD phase over the whole image on `threads` threads (`None`: rayon's pool), with
/// `tile` x `tile` tiles for the MIMD phase.
///
/// # Errors
/// When the image is too large for a space or `threads` is 0.
pub fn primary<R: LaneReal>(
    scene: &Compiled<R>,
    threads: Option<usize>,
    tile: usize,
) -> Result<Primary, SpaceError> {
    let mut space = Space::new_2d(scene.width, scene.height)?;
    if let Some(t) = threads {
        space = space.with_threads(t)?;
    }
    let mut ids = Multi::splat(&space, -1);
    let (live, tiles) = primary_into(scene, &terms(scene), &space, tile, &mut ids);
    Ok(Primary { ids, live, tiles })
}

/// [`primary`] into `ids`, a buffer of a space of the image's pixels that the caller may keep
/// from frame to frame, on that space's threads, with the scene's [`terms`]: the live-tile map
/// and the tiles across and down.
///
/// # Panics
/// When `ids` does not belong to `space` or `space` is not the image's.
pub fn primary_into<R: LaneReal>(
    scene: &Compiled<R>,
    terms: &Terms<R>,
    space: &Space,
    tile: usize,
    ids: &mut Multi<i32>,
) -> (Vec<bool>, (usize, usize)) {
    assert_eq!(space.extents(), [scene.width, scene.height], "the space is not the image's");
    let tiles = Tiles::new(scene.width, scene.height, tile);
    let live = R::run_kernel(scene, terms, space, (0, 0), tiles.side, ids);
    (live, (tiles.across(), tiles.down()))
}

/// The SIMD phase of one `w` x `h` tile whose top-left pixel is `(x0, y0)`, on the calling
/// thread: the tiled-simd technique (SIMD inside each MIMD worker). Ids per pixel of the tile,
/// row-major, as [`Primary::ids`].
///
/// # Errors
/// When the tile is empty.
pub fn primary_tile<R: LaneReal>(
    scene: &Compiled<R>,
    terms: &Terms<R>,
    origin: (usize, usize),
    (w, h): (usize, usize),
) -> Result<Multi<i32>, SpaceError> {
    let space = Space::new_2d(w, h)?.with_threads(1)?;
    let mut ids = Multi::splat(&space, -1);
    R::run_kernel(scene, terms, &space, origin, w.max(h), &mut ids);
    Ok(ids)
}

/// The fewest objects for which the SIMD phase culls by the hierarchy ([`culls`]): below, the
/// exhaustive kernel over the whole image is faster. The crossover follows the lane width, since
/// wider lanes make exhaustive search cheaper per object. Measured on the paper's random spheres
/// at 384 x 384 (both cores, the SIMD phase exhaustive against culled): with 8 lanes (AVX2)
/// 0.74 against 1.76 ms at 10 spheres, 0.95 against 0.80 at 20; with 16 (AVX-512, medians of 7)
/// 1.2 against 1.6 ms at 32 spheres, 1.8 against 1.6 at 50, 2.4 against 1.7 at 100 (BENCHMARKS.md).
/// Builds of 4 lanes keep 8's (not measured).
pub const CULL_MIN_OBJECTS: usize = if multic::LANES >= 16 { 40 } else { 20 };

/// Whether the SIMD phase culls this scene's objects by its hierarchy: it has one, and at least
/// [`CULL_MIN_OBJECTS`] objects.
pub fn culls<R: Real>(scene: &Compiled<R>) -> bool {
    scene.objects.bvh_info().is_some() && scene.objects.len() >= CULL_MIN_OBJECTS
}

/// Side of the tiles [`primary_culled`] culls by: small enough that a tile's pyramid meets few
/// objects, large enough that a tile fills the lanes many times over (BENCHMARKS.md, "The SIMD
/// phase over the hierarchy").
pub const CULL_SIDE: usize = 16;

/// What culling a tile's objects needs, kept from tile to tile on one thread.
#[derive(Debug, Default)]
pub struct Cull<R: LaneReal> {
    list: Vec<u32>,
    terms: Terms<R>,
}

impl<R: LaneReal> Cull<R> {
    /// The terms of the objects the rays of the `w` x `h` tile at `origin` may hit: `all`
    /// itself when the scene has no hierarchy.
    pub fn terms<'a>(
        &'a mut self,
        scene: &Compiled<R>,
        all: &'a Terms<R>,
        (x0, y0): (usize, usize),
        (w, h): (usize, usize),
    ) -> &'a Terms<R> {
        let (x1, y1) = (x0 + w.max(1) - 1, y0 + h.max(1) - 1);
        let corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)].map(|(x, y)| scene.primary_dir(x, y));
        if scene.objects.in_frustum(scene.eye, corners, &mut self.list).is_none() {
            return all;
        }
        self.list.sort_unstable();
        self.list.dedup();
        all.subset_of(&self.list, &mut self.terms);
        &self.terms
    }
}

/// [`primary_tile`] with the tile's objects culled first ([`Cull::terms`]; callers cull where
/// the scene [`culls`]).
///
/// # Errors
/// When the tile is empty.
pub fn primary_tile_culled<R: LaneReal>(
    scene: &Compiled<R>,
    terms: &Terms<R>,
    cull: &mut Cull<R>,
    origin: (usize, usize),
    size: (usize, usize),
) -> Result<Multi<i32>, SpaceError> {
    let t = cull.terms(scene, terms, origin, size);
    primary_tile(scene, t, origin, size)
}

/// [`primary`] tile by tile on rayon's pool: [`CULL_SIDE`] tiles, each over its culled objects
/// ([`primary_tile_culled`]), then the live map of `tile` x `tile` tiles from the ids.
///
/// # Errors
/// When the image is too large for a space.
pub fn primary_culled<R: LaneReal>(
    scene: &Compiled<R>,
    terms: &Terms<R>,
    tile: usize,
) -> Result<Primary, SpaceError> {
    let space = Space::new_2d(scene.width, scene.height)?;
    let cells = Tiles::new(scene.width, scene.height, CULL_SIDE);
    let parts: Vec<Multi<i32>> = (0..cells.count())
        .into_par_iter()
        .map_init(Cull::default, |cull, i| {
            let r = cells.rect(i);
            primary_tile_culled(scene, terms, cull, (r.x0, r.y0), (r.w, r.h))
        })
        .collect::<Result<_, _>>()?;
    let w = scene.width;
    let mut all = vec![-1i32; w * scene.height];
    for (i, part) in parts.iter().enumerate() {
        let r = cells.rect(i);
        for (row, src) in part.as_slice().chunks(r.w).enumerate() {
            let start = (r.y0 + row) * w + r.x0;
            all[start..start + r.w].copy_from_slice(src);
        }
    }
    let tiles = Tiles::new(scene.width, scene.height, tile);
    let live =
        (0..tiles.count()).map(|i| tiles.rect(i).pixels().any(|(x, y)| all[y * w + x] != -1)).collect();
    let ids = Multi::from_slice(&space, &all).expect("the ids have the image's size");
    Ok(Primary { ids, live, tiles: (tiles.across(), tiles.down()) })
}
