//! The SIMD phase (a kernel in multic's language) against the scalar tracer's primary phase:
//! the same nearest object on every pixel (it decides by the same distances, computed bit for bit
//! as the scalar tracer does; the MIMD phase recomputes the hit on that object).

use raytrace::scene::random;
use raytrace::scene::{Compiled, Scene};
use raytrace::simd_phase::{self as simd, LaneReal};
use raytrace::trace::{Limits, RayCount, Tracer};

/// Pixels where the kernel and `Tracer::<f32>::primary` disagree on the object, and pixels that
/// hit something.
fn mismatches<R: LaneReal>(scene: &Scene, threads: Option<usize>) -> (usize, usize) {
    let tracer = Tracer::<R>::new(scene, Limits::default());
    let p = simd::primary(&tracer.scene, threads, 16).unwrap();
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
            let (bad, hits) = mismatches::<f32>(&scene, threads);
            assert_eq!(bad, 0, "{count} spheres, {occupancy} occupancy, {size} px");
            let (bad64, hits64) = mismatches::<f64>(&scene, threads);
            assert_eq!(bad64, 0, "f64 lanes: {count} spheres, {occupancy} occupancy, {size} px");
            // Measured: the same hit count in f32 and f64 on these seeds, and the generator's
            // half point of occupancy (0.0016-0.0030 of the pixels off the target).
            assert!(hits64.abs_diff(hits) <= 2, "f64 hits {hits64} against f32 {hits}");
            let expected = occupancy * (size * size) as f64;
            assert!((hits as f64 - expected).abs() <= 0.005 * (size * size) as f64, "{hits} hits");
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
    raytrace::io::scene_lang::parse(&src).unwrap()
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
        let (bad, hits) = mismatches::<f32>(scene, None);
        assert_eq!(bad, 0, "case {i}");
        assert!(hits > 0, "case {i} hits nothing");
        let (bad, hits) = mismatches::<f64>(scene, None);
        assert_eq!(bad, 0, "f64 lanes, case {i}");
        assert!(hits > 0, "f64 lanes, case {i} hits nothing");
    }
}

/// Uniform numbers in [0, 1) from a seed (xorshift: the tests' scenes stay the same everywhere).
fn uniform(seed: u64, mix: u64) -> impl FnMut() -> f64 {
    let mut state = seed.wrapping_mul(mix) | 1;
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A scene of every kind of object the tracer has, at random: spheres, planes, boxes, cylinders,
/// cones, polygons and CSG trees.
fn mixed_scene(seed: u64, size: usize) -> Scene {
    let mut rnd = uniform(seed, 0x9e37_79b9_7f4a_7c15);
    let mut src = format!(
        "camera {{ eye 0 2 9 look_at 0 0.5 0 up 0 1 0 fov 50 resolution {size} {size} }}\n\
         light {{ position 5 8 5 colour 1 1 1 }}\nmaterial m {{ colour 0.8 0.7 0.6 diffuse 0.8 reflection 0.2 }}\n\
         object m {{ plane {{ normal 0 1 0 offset -1 }} }}\n"
    );
    for i in 0..14 {
        let (x, y, z) = (rnd() * 8.0 - 4.0, rnd() * 3.0 - 0.5, rnd() * 6.0 - 4.0);
        let r = 0.3 + 0.6 * rnd();
        let solid = match i % 7 {
            0 => format!("sphere {{ centre {x} {y} {z} radius {r} }}"),
            1 => format!("box {{ min {x} {y} {z} max {} {} {} }}", x + r, y + 1.5 * r, z + r),
            2 => format!(
                "cylinder {{ base {x} {y} {z} top {} {} {z} radius {} rotate 0 1 0 {} }}",
                x + r,
                y + r,
                0.5 * r,
                90.0 * rnd()
            ),
            3 => format!("cone {{ base {x} {y} {z} apex {x} {} {z} radius {r} }}", y + 2.0 * r),
            4 => format!(
                "difference {{ box {{ min {x} {y} {z} max {} {} {} }} sphere {{ centre {} {} {} radius {} }} }}",
                x + 2.0 * r,
                y + 2.0 * r,
                z + 2.0 * r,
                x + 2.0 * r,
                y + 2.0 * r,
                z + 2.0 * r,
                r
            ),
            5 => format!(
                "polygon {{ vertex {x} {y} {z} vertex {} {y} {z} vertex {x} {} {} }}",
                x + 2.0 * r,
                y + r,
                z + 0.5
            ),
            _ => format!(
                "intersection {{ sphere {{ centre {x} {y} {z} radius {r} }} plane {{ normal 0 1 0 offset {y} }} }}"
            ),
        };
        src += &format!("object m {{ {solid} }}\n");
    }
    raytrace::io::scene_lang::parse(&src).unwrap()
}

/// Pixels deferred to the MIMD phase, and pixels whose id disagrees with the scalar tracer's
/// (where not deferred) or whose nearest object is one of `bounded` (no kernel in lanes) but was
/// not deferred.
fn mixed_mismatches<R: LaneReal>(scene: &Scene, threads: Option<usize>, bounded: &[usize]) -> (usize, usize) {
    let tracer = Tracer::<R>::new(scene, Limits::default());
    let p = simd::primary(&tracer.scene, threads, 16).unwrap();
    let ids = p.ids.to_vec();
    let (w, h) = (scene.camera.width, scene.camera.height);
    let (mut deferred, mut bad) = (0, 0);
    let mut count = RayCount::default();
    for y in 0..h {
        for x in 0..w {
            let want = tracer.primary(x, y, &mut count).1.map_or(-1, |h| h.object as i32);
            let got = ids[y * w + x];
            if got == simd::DEFER {
                deferred += 1;
            } else if got != want || (want >= 0 && bounded.contains(&(want as usize))) {
                bad += 1;
            }
        }
    }
    // A tile is live when any pixel in it hits or is deferred.
    let (tx, _) = p.tiles;
    let mut want_live = vec![false; p.live.len()];
    for (i, &id) in ids.iter().enumerate() {
        want_live[(i / w / 16) * tx + (i % w) / 16] |= id != -1;
    }
    assert_eq!(p.live, want_live);
    (deferred, bad)
}

#[test]
fn scenes_of_every_object_kind_match_the_scalar_primary_phase_or_defer() {
    let mut scenes: Vec<Scene> = (1..=6).map(|seed| mixed_scene(seed, 72)).collect();
    let mut default = Scene::default_scene();
    default.camera.width = 160;
    default.camera.height = 120;
    scenes.push(default);
    // Cones and cylinders seen along their axes and across them, from outside and from inside:
    // rays steeper than a cone's side (through both nappes), shallower, parallel to a cap.
    for (eye, look) in [
        ([0.3, 6.0, 0.2], [0.0, 0.0, 0.0]),
        ([0.0, 0.5, 0.0], [3.0, 0.2, 1.0]),
        ([5.0, 0.6, 4.0], [0.0, 0.6, 0.0]),
        ([0.2, -3.0, 0.1], [0.0, 2.0, 0.0]),
    ] {
        let src = format!(
            "camera {{ eye {} {} {} look_at {} {} {} up 0 0 1 fov 70 resolution 80 80 }}\n\
             light {{ position 5 8 5 colour 1 1 1 }}\nmaterial m {{ colour 1 1 1 diffuse 1 }}\n\
             object m {{ cone {{ base 0 0 0 apex 0 2 0 radius 1.5 }} }}\n\
             object m {{ cone {{ base 2 0.5 -1 apex 2 0.5 1.5 radius 0.6 }} }}\n\
             object m {{ cone {{ base -2 0 1 apex -2 3 1 radius 0.4 rotate 1 0 0 35 }} }}\n\
             object m {{ cylinder {{ base -1 0.6 -2 top 1 0.6 -2 radius 0.5 }} }}\n\
             object m {{ cylinder {{ base 2.5 0 2 top 2.5 1.2 2 radius 0.7 }} }}\n\
             object m {{ sphere {{ centre 0 -0.5 2.5 radius 0.8 }} }}\n",
            eye[0], eye[1], eye[2], look[0], look[1], look[2]
        );
        scenes.push(raytrace::io::scene_lang::parse(&src).unwrap());
    }
    for (i, scene) in scenes.iter().enumerate() {
        for threads in [Some(1), Some(2)] {
            let n = scene.camera.width * scene.camera.height;
            for (precision, (deferred, bad)) in [
                ("f32", mixed_mismatches::<f32>(scene, threads, &[])),
                ("f64", mixed_mismatches::<f64>(scene, threads, &[])),
            ] {
                assert_eq!(bad, 0, "{precision}, scene {i}: {deferred} of {n} deferred");
                // Every object, CSG trees included, has its kernel in lanes.
                assert_eq!(deferred, 0, "{precision}, scene {i}: {deferred} of {n} deferred");
            }
        }
    }
}

#[test]
fn spheres_only_scenes_get_the_spheres_kernel_and_others_the_general_one() {
    let (spheres, _) = random::spheres(5, 0.3, 32, 1).unwrap();
    assert!(simd::terms(&Compiled::<f32>::new(&spheres)).spheres_only());
    assert!(simd::sphere_terms(&Compiled::<f32>::new(&spheres)).is_some());
    let t = simd::terms(&Compiled::<f32>::new(&Scene::default_scene()));
    assert!(!t.spheres_only());
    // The built-in scene: a plane and two spheres, and four solids: a CSG cube (a box and two
    // spheres), a CSG pair of spheres, a cylinder and a cone; nothing bounded.
    assert_eq!((t.spheres.len(), t.planes.len(), t.solids.len(), t.bounds.len()), (2, 1, 4, 0));
    assert_eq!((t.leaves.len(), t.leaf_spheres.len(), t.leaf_boxes.len(), t.ops.len()), (7, 4, 1, 10));
}

/// CSG trees in lanes, on the cases where span lists are delicate: faces that coincide (a
/// difference cut exactly at a box's faces, touching boxes, a solid intersected with or taken
/// from itself), primitives placed by rotations and non-uniform maps inside trees, the eye
/// inside a tree, deep trees (the largest the kernel takes, and one more, which is bounded and
/// deferred). Every pixel gets the scalar tracer's id, and a good share of them hit the trees.
#[test]
fn csg_trees_in_lanes_match_the_scalar_primary_phase() {
    let objects = [
        // Coincident faces.
        "difference { box { min -1 0 -1 max 1 1 1 } box { min 0 0 -1 max 1 1 1 } }",
        "union { box { min 1.5 0 -1 max 2.5 1 0 } box { min 1.5 0 0 max 2.5 1 1 } }",
        "intersection { sphere { centre -2.2 0.5 0 radius 0.7 } sphere { centre -2.2 0.5 0 radius 0.7 } }",
        "difference { sphere { centre 0 2.2 0 radius 0.6 } sphere { centre 0 2.2 0 radius 0.6 } }",
        "difference { box { min -1 1.2 -1 max 1 1.8 1 } sphere { centre 1 1.8 1 radius 0.5 } }",
        // Placed primitives inside trees.
        "difference { box { min -3 0 1.5 max -2 1 2.5 } cylinder { base -2.5 0.5 1.2 top -2.5 0.5 2.8 radius 0.3 } rotate 0 1 0 25 }",
        "intersection { sphere { centre 0 0 0 radius 1 } plane { normal 1 1 0 offset 0.3 } affine 0.5 0 0 0 0.8 0.2 0 0 0.4 2.5 1.5 2 }",
        "union { cone { base 0 0 2 apex 0 1.2 2 radius 0.5 } box { min -0.3 0 2.5 max 0.3 0.6 3.1 rotate 1 1 0 40 } }",
        "plane { normal 0 1 0 offset -0.5 }",
    ];
    let mut chain16 = String::from("sphere { centre -3 3 -2 radius 0.3 }");
    for i in 1..16 {
        chain16 =
            format!("union {{ {chain16} sphere {{ centre {} 3 -2 radius 0.3 }} }}", -3.0 + 0.4 * i as f64);
    }
    let chain17 = format!(
        "union {{ {} sphere {{ centre 3.5 3.5 -2 radius 0.3 }} }}",
        chain16.replace(" 3 -2 ", " 3.5 -2 ")
    );
    let mut src =
        String::from("light { position 5 8 5 colour 1 1 1 }\nmaterial m { colour 1 1 1 diffuse 1 }\n");
    for o in objects.iter().copied().chain([chain16.as_str(), chain17.as_str()]) {
        src += &format!("object m {{ {o} }}\n");
    }
    // The 17-sphere chain is the last object: bounded, its pixels deferred.
    let bounded = [objects.len() + 1];
    for (eye, look) in [
        ([3.0, 2.5, 6.0], [0.0, 0.8, 0.0]),
        ([-4.0, 1.0, 3.0], [0.0, 0.5, 0.0]),
        ([0.2, 0.5, 0.1], [3.0, 0.5, 1.0]), // inside the first difference's remaining half
        ([0.0, 0.5, 2.1], [0.0, 0.5, -3.0]), // inside the cone
        ([0.0, 8.0, 0.01], [0.0, 0.0, 0.0]), // straight down on the coincident faces
    ] {
        let scene_src = format!(
            "camera {{ eye {} {} {} look_at {} {} {} up 0 1 0 fov 70 resolution 96 80 }}\n{src}",
            eye[0], eye[1], eye[2], look[0], look[1], look[2]
        );
        let scene = raytrace::io::scene_lang::parse(&scene_src).unwrap();
        let tracer = Tracer::<f32>::new(&scene, Limits::default());
        let t = simd::terms(&tracer.scene);
        assert_eq!((t.solids.len(), t.bounds.len()), (objects.len() - 1 + 1, 1), "solids and bounds");
        // Pixels whose nearest object is a tree (not the plane).
        let mut count = RayCount::default();
        let mut on_trees = 0;
        for y in 0..80 {
            for x in 0..96 {
                let hit = tracer.primary(x, y, &mut count).1;
                on_trees += usize::from(hit.is_some_and(|h| h.object != 8));
            }
        }
        assert!(on_trees > 96 * 80 / 20, "eye {eye:?}: only {on_trees} pixels on trees");
        for threads in [Some(1), Some(2)] {
            for (precision, (deferred, bad)) in [
                ("f32", mixed_mismatches::<f32>(&scene, threads, &bounded)),
                ("f64", mixed_mismatches::<f64>(&scene, threads, &bounded)),
            ] {
                assert_eq!(bad, 0, "{precision}, eye {eye:?}: {deferred} deferred");
                assert!(deferred < 96 * 80 / 4, "{precision}, eye {eye:?}: {deferred} deferred");
            }
        }
    }
}

/// A random CSG tree in the scene language: up to `depth` levels of union, intersection and
/// difference over spheres, boxes, cylinders, cones and half-spaces, some rotated, near the
/// origin (so that coincident and touching faces are common: coordinates on a 0.25 grid).
fn random_tree(rng: &mut impl FnMut() -> f64, depth: u32) -> String {
    let grid =
        |rng: &mut dyn FnMut() -> f64, lo: f64, hi: f64| lo + ((rng() * (hi - lo) * 4.0).floor() / 4.0);
    if depth == 0 || rng() < 0.3 {
        let (x, y, z) = (grid(rng, -1.5, 1.5), grid(rng, 0.0, 1.5), grid(rng, -1.5, 1.5));
        let r = 0.25 + grid(rng, 0.0, 1.0);
        let rot = if rng() < 0.4 {
            format!(" rotate {} 1 {} {}", grid(rng, -1.0, 1.0), grid(rng, -1.0, 1.0), 90.0 * rng())
        } else {
            String::new()
        };
        return match (rng() * 5.0) as u32 {
            0 => format!("sphere {{ centre {x} {y} {z} radius {r}{rot} }}"),
            1 => format!("box {{ min {x} {y} {z} max {} {} {}{rot} }}", x + r, y + r, z + 2.0 * r),
            2 => {
                format!("cylinder {{ base {x} {y} {z} top {x} {} {z} radius {}{rot} }}", y + 2.0 * r, 0.5 * r)
            }
            3 => format!("cone {{ base {x} {y} {z} apex {} {} {z} radius {r}{rot} }}", x + 0.5, y + 1.5 * r),
            _ => format!("plane {{ normal {} 1 {} offset {y} }}", grid(rng, -1.0, 1.0), grid(rng, -1.0, 1.0)),
        };
    }
    let op = ["union", "intersection", "difference"][(rng() * 3.0) as usize % 3];
    format!("{op} {{ {} {} }}", random_tree(rng, depth - 1), random_tree(rng, depth - 1))
}

/// Random CSG trees, seen from random eyes: every pixel the SIMD phase decides gets the scalar
/// tracer's object, in f32 and f64 lanes; only trees the lanes cannot take may defer.
#[test]
fn random_csg_trees_match_the_scalar_primary_phase() {
    let (mut decided, mut hits) = (0, 0);
    for seed in 1..=24u64 {
        let mut rng = uniform(seed, 0x2545_f491_4f6c_dd1d);
        let eye = [rng() * 10.0 - 5.0, 0.5 + rng() * 5.0, 4.0 + rng() * 4.0];
        let mut src = format!(
            "camera {{ eye {} {} {} look_at 0 0.5 0 up 0 1 0 fov 60 resolution 48 40 }}\n\
             light {{ position 5 8 5 colour 1 1 1 }}\nmaterial m {{ colour 1 1 1 diffuse 1 }}\n",
            eye[0], eye[1], eye[2]
        );
        for _ in 0..3 {
            src += &format!("object m {{ {} }}\n", random_tree(&mut rng, 3));
        }
        let scene =
            raytrace::io::scene_lang::parse(&src).unwrap_or_else(|e| panic!("seed {seed}: {e:?}\n{src}"));
        let tracer = Tracer::<f32>::new(&scene, Limits::default());
        let mut count = RayCount::default();
        hits += (0..48 * 40).filter(|&i| tracer.primary(i % 48, i / 48, &mut count).1.is_some()).count();
        for (precision, (deferred, bad)) in [
            ("f32", mixed_mismatches::<f32>(&scene, Some(1), &[])),
            ("f64", mixed_mismatches::<f64>(&scene, Some(1), &[])),
        ] {
            assert_eq!(bad, 0, "{precision}, seed {seed}: {deferred} deferred\n{src}");
            decided += 48 * 40 - deferred;
        }
    }
    assert!(decided > 24 * 2 * 48 * 40 * 9 / 10, "most pixels decided in lanes: {decided}");
    assert!(hits > 24 * 48 * 40 / 5, "the trees cover a fifth of the pixels or more: {hits}");
}

/// Objects of different kinds at exactly the same distance: a sphere and the same sphere as a
/// CSG tree's leaf, a plane and the same half-space as a tree's leaf (their lanes arithmetic is
/// the same, so the distances tie bit for bit). The first in scene order wins, in lanes as in
/// the scalar tracer: every pixel on the sphere is object 0 and every pixel on the floor object
/// 2, whichever of the kernel's per-kind loops meets them first.
#[test]
fn ties_between_objects_of_different_kinds_go_to_the_first_in_scene_order() {
    let src = "camera { eye 0 2 6 look_at 0 0.5 0 up 0 1 0 fov 60 resolution 96 72 }\n\
               material m { colour 1 1 1 }\n\
               object m { union { sphere { centre 0 1 0 radius 1 } sphere { centre 40 40 -40 radius 0.01 } } }\n\
               object m { sphere { centre 0 1 0 radius 1 } }\n\
               object m { union { plane { normal 0 1 0 offset 0 } sphere { centre -40 40 -40 radius 0.01 } } }\n\
               object m { plane { normal 0 1 0 offset 0 } }\n";
    let scene = raytrace::io::scene_lang::parse(src).unwrap();
    let tracer = Tracer::<f32>::new(&scene, Limits::default());
    let t = simd::terms(&tracer.scene);
    assert_eq!((t.spheres.len(), t.planes.len(), t.solids.len()), (1, 1, 2), "one of each kind");
    let ids = simd::primary(&tracer.scene, Some(1), 16).unwrap().ids.to_vec();
    let (w, h) = (scene.camera.width, scene.camera.height);
    let (mut on_sphere, mut on_floor) = (0, 0);
    let mut count = RayCount::default();
    for y in 0..h {
        for x in 0..w {
            let (ray, nearest) = tracer.primary(x, y, &mut count);
            // The winner by geometry alone: the plain sphere's and the plain plane's own hits.
            let sphere = tracer.scene.objects.hit_on(1, &ray, 0.0).map(|h| h.t);
            let floor = tracer.scene.objects.hit_on(3, &ray, 0.0).map(|h| h.t);
            let want = match (sphere, floor) {
                (Some(s), Some(f)) if f < s => 2,
                (Some(_), _) => 0,
                (None, Some(_)) => 2,
                (None, None) => -1,
            };
            on_sphere += usize::from(want == 0);
            on_floor += usize::from(want == 2);
            assert_eq!(ids[y * w + x], want, "pixel ({x}, {y}): lanes");
            assert_eq!(nearest.map_or(-1, |h| h.object as i32), want, "pixel ({x}, {y}): scalar");
        }
    }
    assert!(on_sphere > 200 && on_floor > 1000, "{on_sphere} on the sphere, {on_floor} on the floor");
}

/// Concave and self-intersecting polygons in lanes: an L (a square without its top-right
/// quarter) and a pentagram, whose centre the even-odd rule leaves open. The lanes agree with the
/// scalar tracer on every pixel, and where the shapes say: the L's arm is hit and its notch is
/// not, the star's tips are hit and its centre is not.
#[test]
fn concave_and_self_intersecting_polygons_match_the_scalar_tracer() {
    let star: String = (0..5)
        .map(|k| {
            let a = std::f64::consts::FRAC_PI_2 + f64::from(k * 2 % 5) * 2.0 * std::f64::consts::PI / 5.0;
            format!("vertex {} {} 0 ", 1.5 * a.cos(), 1.5 * a.sin())
        })
        .collect();
    let shapes = [
        (
            "vertex -1 -1 0 vertex 1 -1 0 vertex 1 0 0 vertex 0 0 0 vertex 0 1 0 vertex -1 1 0".to_string(),
            [(36, 60), (30, 30)],
            (60, 36),
        ),
        (star, [(48, 16), (48, 20)], (48, 48)),
    ];
    for (verts, inside, outside) in shapes {
        let src = format!(
            "camera {{ eye 0 0 5 look_at 0 0 0 up 0 1 0 fov 40 resolution 96 96 }}\n\
             material m {{ colour 1 1 1 }}\nobject m {{ polygon {{ {verts} }} }}\n"
        );
        let scene = raytrace::io::scene_lang::parse(&src).unwrap();
        for threads in [Some(1), Some(2)] {
            let (bad, hits) = mismatches::<f32>(&scene, threads);
            assert_eq!(bad, 0, "{verts}");
            assert!(hits > 500, "{verts}: {hits} hits");
        }
        let tracer = Tracer::<f32>::new(&scene, Limits::default());
        let ids = simd::primary(&tracer.scene, None, 16).unwrap().ids.to_vec();
        for (x, y) in inside {
            assert_eq!(ids[y * 96 + x], 0, "{verts}: ({x}, {y}) inside");
        }
        assert_eq!(ids[outside.1 * 96 + outside.0], -1, "{verts}: {outside:?} outside");
    }
}
