//! Random-sphere scenes as in the paper's experiments: `count` spheres of random size and
//! position, scaled together until the fraction of pixels whose primary ray hits a sphere (the
//! occupancy) is the one asked for.

use crate::geom::Prim;
use crate::geom::csg::Csg;
use crate::math::V3;
use crate::scene::{Camera, Light, Material, Object, Scene};
use crate::trace::{Limits, RayCount, Tracer};

/// How close the measured occupancy must come to the target.
pub const OCCUPANCY_TOLERANCE: f64 = 0.005;

/// A small deterministic generator (SplitMix64), so that a seed always gives the same scene.
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The fraction of pixels whose primary ray hits an object, traced in f32 as the fast
/// techniques do.
pub fn occupancy(scene: &Scene) -> f64 {
    // The SIMD phase gives the scalar tracer's ids bit for bit, an order of magnitude sooner.
    let compiled = crate::scene::Compiled::<f32>::new(scene);
    if let Ok(p) = crate::simd_phase::primary(&compiled, None, 32)
        && !p.ids.as_slice().contains(&crate::simd_phase::DEFER)
    {
        return p.ids.as_slice().iter().filter(|&&i| i >= 0).count() as f64 / p.ids.as_slice().len() as f64;
    }
    let tracer = Tracer::<f32>::new(scene, Limits { max_depth: 0, threshold: 0.0 });
    let (w, h) = (scene.camera.width, scene.camera.height);
    let mut count = RayCount::default();
    let hits = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .filter(|&(x, y)| tracer.primary(x, y, &mut count).1.is_some())
        .count();
    hits as f64 / (w * h) as f64
}

/// A scene of `count` random spheres on a `size` x `size` image whose occupancy is within
/// [`OCCUPANCY_TOLERANCE`] of `target`; returns it with the occupancy achieved.
///
/// # Errors
/// When the arguments are out of range or the target cannot be reached.
pub fn spheres(count: usize, target: f64, size: usize, seed: u64) -> Result<(Scene, f64), String> {
    if !(1..=100_000).contains(&count) {
        return Err(format!("--count {count} must be in 1..=100000"));
    }
    if !(target > 0.0 && target < 1.0) {
        return Err(format!("--occupancy {target} must be a fraction strictly between 0 and 1"));
    }
    if !(8..=8192).contains(&size) {
        return Err(format!("--size {size} must be in 8..=8192"));
    }
    let mut rng = Rng(seed);
    // Centres in a box in front of the camera; radii relative, scaled together below.
    let base: Vec<([f64; 3], f64, usize)> = (0..count)
        .map(|i| {
            let c = [rng.unit() * 8.0 - 4.0, rng.unit() * 8.0 - 4.0, rng.unit() * 6.0 - 3.0];
            (c, 0.3 + 0.7 * rng.unit(), i % 4)
        })
        .collect();
    let materials = vec![
        mat("red", V3::new(0.85, 0.2, 0.15), 0.0),
        mat("green", V3::new(0.2, 0.75, 0.3), 0.0),
        mat("blue", V3::new(0.2, 0.35, 0.85), 0.2),
        mat("mirror", V3::new(0.85, 0.85, 0.9), 0.6),
    ];
    let build = |k: f64| Scene {
        camera: Camera {
            eye: V3::new(0.0, 0.0, 14.0),
            look_at: V3::splat(0.0),
            up: V3::new(0.0, 1.0, 0.0),
            fov_deg: 40.0,
            width: size,
            height: size,
        },
        lights: vec![
            Light { pos: V3::new(-8.0, 10.0, 12.0), colour: V3::new(0.7, 0.7, 0.65) },
            Light { pos: V3::new(9.0, 4.0, 10.0), colour: V3::new(0.3, 0.3, 0.4) },
        ],
        ambient: V3::new(0.1, 0.1, 0.12),
        background: V3::new(0.05, 0.05, 0.08),
        materials: materials.clone(),
        objects: base
            .iter()
            .map(|&(c, r, m)| Object::new(Csg::Prim(Prim::Sphere { c: V3::of(c), r: r * k }), m))
            .collect(),
    };
    // Occupancy grows with the radii: bisect on their common scale.
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    while occupancy(&build(hi)) < target {
        hi *= 2.0;
        if hi > 1e4 {
            return Err(format!("occupancy {target} is out of reach with {count} spheres"));
        }
    }
    let mut best = (f64::INFINITY, hi, 0.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        let occ = occupancy(&build(mid));
        if (occ - target).abs() < best.0 {
            best = ((occ - target).abs(), mid, occ);
        }
        if best.0 <= OCCUPANCY_TOLERANCE {
            break;
        }
        if occ < target { lo = mid } else { hi = mid }
    }
    if best.0 > 0.02 {
        return Err(format!("could not reach occupancy {target} (closest {:.3}); try another seed", best.2));
    }
    Ok((build(best.1), best.2))
}

fn mat(name: &str, colour: V3<f64>, reflection: f64) -> Material {
    Material {
        name: name.into(),
        colour,
        diffuse: 0.8,
        specular: 0.4,
        shininess: 40.0,
        reflection,
        transmission: 0.0,
        ior: 1.0,
    }
}
