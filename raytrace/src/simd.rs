//! The SIMD phase of the heterogeneous technique, in multic's kernel language: the primary ray
//! of every pixel of the image and its nearest object, all at once (the paper's first phase).
//!
//! The kernel is specialised to what the scene contains; this module has the spheres-only one so
//! far. It repeats the scalar tracer's f32 arithmetic operation for operation (the same primary
//! direction, the same geometric discriminant and stable root pair, the same fused dot products,
//! the same "nearest, first on ties" rule), so its object ids and distances are bit-identical to
//! [`crate::trace::Tracer::primary`]'s; the tests check it pixel by pixel.
//!
//! It hands over only the object ids (the MIMD phase recomputes the hit on that one object), and
//! writes them into a buffer the caller may keep from frame to frame ([`primary_into`]): a fresh
//! output costs its page faults (about 0.3 ms for 384 x 384 x 4 bytes here, a sixth of the
//! phase).

use glam::Vec3;
use multic::{Multi, Space, SpaceError};

use crate::geom::Prim;
use crate::scene::Compiled;

/// What the SIMD phase hands over to the MIMD phase.
#[derive(Clone, Debug)]
pub struct Primary {
    /// Per pixel (row-major from the top left), the nearest object, -1 for none.
    pub ids: Multi<i32>,
    /// Per tile (row-major), whether any primary ray in it hits an object: the tiles that are
    /// not degenerate.
    pub live: Vec<bool>,
    /// Tiles across and down.
    pub tiles: (usize, usize),
}

/// A sphere as the kernel reads it: the terms of the intersection that do not depend on the
/// pixel, computed once in f32 exactly as the scalar tracer computes them per ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SphereTerms {
    /// The eye minus the centre (`f = o - c`).
    pub f: Vec3,
    /// The squared radius.
    pub r2: f32,
    /// `|f|^2 - r^2`, as `(|f| - r)(|f| + r)`: the product of the two roots.
    pub cc: f32,
}

multic::kernel! {
    /// Per pixel, the index of the nearest sphere hit by the primary ray (-1 for none), into
    /// `ids`; per `tile` x `tile` tile, whether any ray hits.
    pub fn nearest_sphere(
        spheres: uni &[SphereTerms], forward: uni Vec3, right: uni Vec3, up: uni Vec3,
        width: uni f64, height: uni f64, x0: uni f64, y0: uni f64, far: uni f32, tile: uni usize,
        ids: mut multi i32,
    ) -> uni Vec<bool> {
        // The primary direction of pixel (x0, y0) + pcoord, as `Compiled::primary_dir` computes
        // it (the sums are exact in f64).
        let u = ((2.0 * ((pcoord(0) as f64) + x0 + 0.5)) * (1.0 / width) - 1.0) as f32;
        let v = (1.0 - (2.0 * ((pcoord(1) as f64) + y0 + 0.5)) * (1.0 / height)) as f32;
        let d0 = forward + right * u + up * v;
        let d = d0 * (1.0 / length(d0));
        let best = far;
        let id = -1;
        for k in 0..spheres.len() {
            let s = spheres[k];
            // `geom::sphere_roots`: b = -f.d, the squared distance from the centre to the line
            // as |f + b d|^2, the stable root pair q and cc / q.
            let b = -dot(d, s.f);
            let g = s.f + d * b;
            let disc = s.r2 - dot(g, g);
            if disc >= 0.0 {
                let sq = sqrt(disc);
                let q = select(b < 0.0, b - sq, b + sq);
                let a = s.cc / q;
                let t0 = select(a <= q, a, q);
                let t1 = select(a <= q, q, a);
                // `csg::first_boundary` beyond 0; a ray tangent at the eye (q = 0) has none.
                let near_ok = t0 > 0.0 && t0 < far;
                let t = select(near_ok, t0, t1);
                if q != 0.0 && (near_ok || (t1 > 0.0 && t1 < far)) && t < best {
                    best = t;
                    id = k as i32;
                }
            }
        }
        ids = id;
        (|= id >= 0 per tile, tile)
    }
}

/// The per-sphere terms of a scene whose objects are all plain spheres, or `None`.
pub fn sphere_terms(scene: &Compiled<f32>) -> Option<Vec<SphereTerms>> {
    scene
        .solids
        .iter()
        .map(|s| match s.as_prim()? {
            &Prim::Sphere { c, r } => {
                let f = scene.eye - c;
                let fl = f.length();
                Some(SphereTerms { f: Vec3::new(f.x, f.y, f.z), r2: r * r, cc: (fl - r) * (fl + r) })
            }
            _ => None,
        })
        .collect()
}

/// Runs the SIMD phase over the whole image on `threads` threads (`None`: rayon's pool), with
/// `tile` x `tile` tiles for the MIMD phase. `None` when the scene has objects other than
/// spheres (no kernel for them yet).
///
/// # Errors
/// When the image is too large for a space or `threads` is 0.
pub fn primary(
    scene: &Compiled<f32>,
    threads: Option<usize>,
    tile: usize,
) -> Result<Option<Primary>, SpaceError> {
    let Some(spheres) = sphere_terms(scene) else { return Ok(None) };
    let mut space = Space::new_2d(scene.width, scene.height)?;
    if let Some(t) = threads {
        space = space.with_threads(t)?;
    }
    let mut ids = Multi::splat(&space, -1);
    let (live, tiles) = primary_into(scene, &spheres, &space, tile, &mut ids);
    Ok(Some(Primary { ids, live, tiles }))
}

/// [`primary`] into `ids`, a buffer of a space of the image's pixels that the caller may keep
/// from frame to frame, on that space's threads: the live-tile map and the tiles across and
/// down.
///
/// # Panics
/// When `ids` does not belong to `space` or `space` is not the image's.
pub fn primary_into(
    scene: &Compiled<f32>,
    spheres: &[SphereTerms],
    space: &Space,
    tile: usize,
    ids: &mut Multi<i32>,
) -> (Vec<bool>, (usize, usize)) {
    assert_eq!(space.extents(), [scene.width, scene.height], "the space is not the image's");
    let tile = tile.max(1);
    let live = nearest_sphere(
        space,
        spheres,
        v3(scene.forward),
        v3(scene.right),
        v3(scene.up),
        scene.width as f64,
        scene.height as f64,
        0.0,
        0.0,
        f32::INFINITY,
        tile,
        ids,
    );
    (live, (scene.width.div_ceil(tile), scene.height.div_ceil(tile)))
}

fn v3(v: crate::math::V3<f32>) -> Vec3 {
    Vec3::new(v.x, v.y, v.z)
}

/// The SIMD phase of one `w` x `h` tile whose top-left pixel is `(x0, y0)`, on the calling
/// thread: the tiled-simd technique (SIMD inside each MIMD worker). Ids per pixel of the tile,
/// row-major.
///
/// # Errors
/// When the tile is empty.
pub fn primary_tile(
    scene: &Compiled<f32>,
    spheres: &[SphereTerms],
    (x0, y0): (usize, usize),
    (w, h): (usize, usize),
) -> Result<Multi<i32>, SpaceError> {
    let space = Space::new_2d(w, h)?.with_threads(1)?;
    let mut ids = Multi::splat(&space, -1);
    nearest_sphere(
        &space,
        spheres,
        v3(scene.forward),
        v3(scene.right),
        v3(scene.up),
        scene.width as f64,
        scene.height as f64,
        x0 as f64,
        y0 as f64,
        f32::INFINITY,
        w.max(h),
        &mut ids,
    );
    Ok(ids)
}
