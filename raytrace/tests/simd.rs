//! The SIMD phase (a kernel in multic's language) against the scalar tracer's primary phase:
//! the same nearest object on every pixel (it decides by the same distances, computed bit for bit
//! as the scalar tracer does; the MIMD phase recomputes the hit on that object).

use raytrace::random;
use raytrace::scene::{Compiled, Scene};
use raytrace::simd;
use raytrace::trace::{Limits, RayCount, Tracer};

/// Pixels where the kernel and `Tracer::<f32>::primary` disagree on the object, and pixels that
/// hit something.
fn mismatches(scene: &Scene, threads: Option<usize>) -> (usize, usize) {
    let tracer = Tracer::<f32>::new(scene, Limits::default());
    let p = simd::primary(&tracer.scene, threads, 16).unwrap().expect("a spheres-only scene");
    let ids = p.ids.to_vec();
    let (w, h) = (scene.camera.width, scene.camera.height);
    // The live-tile map: a 16 x 16 tile is live when any of its pixels hits.
    let (tx, ty) = p.tiles;
    assert_eq!((tx, ty), (w.div_ceil(16), h.div_ceil(16)));
    let mut want_live = vec![false; tx * ty];
    for (i, &id) in ids.iter().enumerate() {
        want_live[(i / w / 16) * tx + (i % w) / 16] |= id >= 0;
    }
    assert_eq!(p.live, want_live);
    let mut count = RayCount::default();
    let mut bad = 0;
    let hits = ids.iter().filter(|&&i| i >= 0).count();
    for y in 0..h {
        for x in 0..w {
            let (_, hit) = tracer.primary(x, y, &mut count);
            let want = hit.map_or(-1, |h| h.object as i32);
            if ids[y * w + x] != want {
                bad += 1;
            }
        }
    }
    (bad, hits)
}

#[test]
fn random_sphere_scenes_match_the_scalar_primary_phase() {
    // The paper's kind of scene, at small sizes: counts, occupancies, odd image sizes.
    for (count, occupancy, size, seed) in
        [(10, 0.2, 64, 1), (50, 0.8, 96, 2), (30, 0.5, 77, 3), (1, 0.3, 33, 4)]
    {
        let (scene, _) = random::spheres(count, occupancy, size, seed).unwrap();
        for threads in [Some(1), Some(2)] {
            let (bad, hits) = mismatches(&scene, threads);
            assert_eq!(bad, 0, "{count} spheres, {occupancy} occupancy, {size} px");
            let expected = occupancy * (size * size) as f64;
            assert!((hits as f64 - expected).abs() < 0.05 * (size * size) as f64, "{hits} hits");
        }
    }
}

fn spheres_scene(eye: [f64; 3], look_at: [f64; 3], spheres: &[([f64; 3], f64)], size: usize) -> Scene {
    let mut src = format!(
        "camera {{ eye {} {} {} look_at {} {} {} up 0 1 0 fov 50 resolution {size} {size} }}\n\
         light {{ position 5 5 5 colour 1 1 1 }}\nmaterial m {{ colour 1 1 1 diffuse 1 }}\n",
        eye[0], eye[1], eye[2], look_at[0], look_at[1], look_at[2]
    );
    for (c, r) in spheres {
        src += &format!("object m {{ sphere {{ centre {} {} {} radius {r} }} }}\n", c[0], c[1], c[2]);
    }
    raytrace::lang::parse(&src).unwrap()
}

#[test]
fn hard_sphere_cases_match_the_scalar_primary_phase() {
    let cases = [
        // A small sphere very far away.
        spheres_scene([0.0, 0.0, 0.0], [0.0, 0.0, -1.0], &[([0.0, 0.0, -1e4], 400.0)], 41),
        // A huge sphere just under the eye.
        spheres_scene([0.0, 1.0, 0.0], [0.0, 0.0, -5.0], &[([0.0, -1e4, 0.0], 1e4)], 41),
        // The eye inside a sphere, with another inside it.
        spheres_scene(
            [0.0, 0.0, 0.0],
            [0.0, 0.0, -1.0],
            &[([0.0, 0.0, 0.0], 5.0), ([0.0, 0.0, -2.0], 0.5)],
            41,
        ),
        // Tangent and coincident spheres (ties go to the first).
        spheres_scene(
            [0.0, 0.0, 5.0],
            [0.0, 0.0, 0.0],
            &[([-1.0, 0.0, 0.0], 1.0), ([1.0, 0.0, 0.0], 1.0), ([1.0, 0.0, 0.0], 1.0)],
            64,
        ),
        // Far from the origin.
        spheres_scene(
            [1e4, 1e4, 1e4 + 6.0],
            [1e4, 1e4, 1e4],
            &[([1e4, 1e4, 1e4], 1.0), ([1e4 + 1.5, 1e4, 1e4], 0.7)],
            48,
        ),
    ];
    for (i, scene) in cases.iter().enumerate() {
        let (bad, hits) = mismatches(scene, None);
        assert_eq!(bad, 0, "case {i}");
        assert!(hits > 0, "case {i} hits nothing");
    }
}

#[test]
fn scenes_with_other_objects_have_no_sphere_kernel() {
    let scene = Scene::default_scene();
    let tracer = Tracer::<f32>::new(&scene, Limits::default());
    assert!(simd::primary(&tracer.scene, Some(1), 32).unwrap().is_none());
    assert!(simd::sphere_terms(&Compiled::<f32>::new(&scene)).is_none());
}
