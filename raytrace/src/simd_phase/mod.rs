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
//! The phase hands over only the object ids (the MIMD phase recomputes the hit on that one
//! object), and writes them into a buffer the caller may keep from frame to frame
//! ([`primary_into`]): a fresh output costs its page faults (BENCHMARKS.md, the SIMD phase).

mod compile;
mod kernels;
mod terms;

pub use compile::{sphere_terms, terms};
pub use kernels::{lanes32, lanes64};
pub use terms::*;

use multic::{Multi, Space, SpaceError};

use crate::math::{Real, V3};
use crate::scene::{Compiled, ObjectId, Tiles};

/// The id a kernel writes for a pixel whose nearest object the SIMD phase leaves to the MIMD
/// phase (its ray may meet an object that has no kernel in lanes): [`ObjectId::DEFERRED`].
pub const DEFER: i32 = ObjectId::DEFERRED.lane();

/// A precision the SIMD phase runs in: f32 lanes (16 per AVX-512 register) or f64 (8), with the
/// scalar tracer's arithmetic of the same precision repeated operation for operation.
pub trait LaneReal: Real + Default {
    /// glam's vector of this precision (`Vec3`, `DVec3`).
    type V: Copy + core::fmt::Debug + PartialEq + Default + Send + Sync;
    /// The vector as glam's.
    fn v3(v: V3<Self>) -> Self::V;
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
