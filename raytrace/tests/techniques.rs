//! The techniques agree: homogeneous (f32) against the f64 reference, and the same scene scaled
//! or moved far from the origin renders the same picture.

use raytrace::math::V3;
use raytrace::render::{Frame, Options, Technique, render};
use raytrace::scene::Scene;

mod common;
use common::with_deferred_tree;

fn small() -> Scene {
    let mut s = Scene::default_scene();
    s.camera.width = 160;
    s.camera.height = 120;
    s
}

fn frame(scene: &Scene, technique: Technique) -> Frame {
    render(scene, &Options { technique, ..Options::default() }).unwrap().0
}

/// Pixels whose object id differs, and the RMSE of the colour over the pixels whose ids agree.
fn compare(a: &Frame, b: &Frame) -> (usize, f64) {
    let mut bad = 0;
    let (mut se, mut n) = (0.0, 0);
    for i in 0..a.ids.len() {
        if a.ids[i] != b.ids[i] {
            bad += 1;
            continue;
        }
        for k in 0..3 {
            se += f64::from(a.rgb[i][k] - b.rgb[i][k]).powi(2);
        }
        n += 3;
    }
    (bad, (se / n as f64).sqrt())
}

/// Homogeneous f32 against the f64 reference on the built-in scene at 160 x 120: the same id on
/// every pixel and colours within an RMSE of 1e-5 (measured: 0 ids, 3.8e-6; the scalar f32
/// tracer's arithmetic is the same on every machine).
#[test]
fn homogeneous_matches_the_reference() {
    let s = small();
    let (h, r) = (frame(&s, Technique::Homogeneous), frame(&s, Technique::Reference));
    let (bad, rmse) = compare(&h, &r);
    assert_eq!(bad, 0, "id mismatches");
    assert!(rmse <= 1e-5, "rmse {rmse}");
}

/// The same scene scaled by 1e-3 and 1e3 and moved by 1e4 renders the same picture in f32, each
/// within a bar near what it measures at 160 x 120 (ids differing of 19,200; colour RMSE over the
/// pixels whose ids agree):
/// - scaled by 1e3: 0 ids, RMSE 4.6e-6;
/// - scaled by 1e-3: 0 ids, RMSE 6.0e-3: secondary rays' offsets have an absolute floor of 16
///   ulps of 1 (`geom::surface_error`), 2e-3 of this scene's size, which shows in its shadows;
/// - moved by 1e4: 4 ids, RMSE 1.9e-2: its hit points carry only ~1e-3 of absolute precision.
#[test]
fn scaled_and_moved_scenes_render_the_same_picture() {
    let base = frame(&small(), Technique::Homogeneous);
    let cases = [(1e3, [0.0; 3], 0, 1e-5), (1e-3, [0.0; 3], 0, 1.2e-2), (1.0, [1e4, 1e4, 1e4], 12, 2.5e-2)];
    for (scale, shift, max_bad, max_rmse) in cases {
        let s = small().transformed(scale, V3::of(shift));
        let f = frame(&s, Technique::Homogeneous);
        let (bad, rmse) = compare(&base, &f);
        assert!(bad <= max_bad, "scale {scale} shift {shift:?}: {bad} id mismatches");
        assert!(rmse <= max_rmse, "scale {scale} shift {shift:?}: rmse {rmse}");
    }
}

/// Results do not depend on the thread count or the tile size.
#[test]
fn threads_and_tiles_do_not_change_the_image() {
    let s = small();
    let one = render(&s, &Options { threads: Some(1), tile: 7, ..Options::default() }).unwrap().0;
    let two = render(&s, &Options { threads: Some(2), tile: 32, ..Options::default() }).unwrap().0;
    assert_eq!(one.ids, two.ids);
    assert_eq!(one.rgb, two.rgb);
}

/// The heterogeneous technique (SIMD phase, then MIMD shading of the live tiles) and tiled-simd
/// (the SIMD kernel inside each worker's tile) give the homogeneous technique's image bit for
/// bit: the same ids, distances and colours, on the paper's kind of scene, for tile sizes that
/// do and do not divide the image and for one and two threads; and they count the same
/// degenerate tiles.
#[test]
fn heterogeneous_matches_homogeneous_bit_for_bit() {
    for (count, occupancy, size, seed) in [(10, 0.2, 96, 1), (50, 0.8, 128, 2), (30, 0.5, 77, 3)] {
        let (scene, _) = raytrace::scene::random::spheres(count, occupancy, size, seed).unwrap();
        for (tile, threads) in [(32, Some(2)), (20, Some(1))] {
            let opts = |technique| Options { technique, tile, threads, ..Options::default() };
            let (hom, hs) = render(&scene, &opts(Technique::Homogeneous)).unwrap();
            for technique in [Technique::Heterogeneous, Technique::TiledSimd] {
                let (het, es) = render(&scene, &opts(technique)).unwrap();
                let what =
                    format!("{}: {count} spheres, {occupancy}, {size} px, tile {tile}", technique.name());
                assert_eq!(het.ids, hom.ids, "{what}");
                let bits = |f: &Frame| f.depth.iter().map(|d| d.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&het), bits(&hom), "{what}");
                let rgb = |f: &Frame| f.rgb.iter().flatten().map(|c| c.to_bits()).collect::<Vec<_>>();
                assert_eq!(rgb(&het), rgb(&hom), "{what}");
                assert_eq!(
                    (es.tiles_total, es.tiles_degenerate),
                    (hs.tiles_total, hs.tiles_degenerate),
                    "{what}"
                );
                assert_eq!(es.rays, hs.rays, "{what}");
            }
            assert!(hs.tiles_degenerate > 0 || occupancy > 0.5, "the sparse scenes have degenerate tiles");
        }
    }
}

/// On scenes with other objects than spheres (the built-in one: a plane, CSG, a cylinder and a
/// cone; the NFF sample; the built-in one far from the origin), the SIMD techniques give the
/// homogeneous image bit for bit.
#[test]
fn simd_techniques_match_homogeneous_on_scenes_of_every_kind() {
    // The NFF sample: a polygon, a sphere, a cone and a truncated cone (CSG).
    let mut nff = raytrace::io::nff::parse(include_str!("../scenes/sample.nff")).unwrap();
    nff.camera.width = 96;
    nff.camera.height = 72;
    let mut scenes = vec![small(), nff];
    let mut far = small().transformed(1.0, V3::splat(1e4));
    far.camera.width = 96;
    far.camera.height = 72;
    scenes.push(far);
    for (i, scene) in scenes.iter().enumerate() {
        for (tile, threads) in [(32, Some(2)), (13, Some(1))] {
            let opts = |technique| Options { technique, tile, threads, ..Options::default() };
            let (hom, hs) = render(scene, &opts(Technique::Homogeneous)).unwrap();
            for technique in [Technique::Heterogeneous, Technique::TiledSimd] {
                let (f, st) = render(scene, &opts(technique)).unwrap();
                let what = format!("scene {i}, {}, tile {tile}", technique.name());
                assert_eq!(f.ids, hom.ids, "{what}");
                let bits = |f: &Frame| f.depth.iter().map(|d| d.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&f), bits(&hom), "{what}");
                let rgb = |f: &Frame| f.rgb.iter().flatten().map(|c| c.to_bits()).collect::<Vec<_>>();
                assert_eq!(rgb(&f), rgb(&hom), "{what}");
                // Every object of these scenes, CSG trees included, has its kernel in lanes:
                // nothing is deferred, the same rays are traced, the same tiles skipped.
                assert_eq!(st.rays.deferred, 0, "{what}");
                assert_eq!(st.rays, hs.rays, "{what}");
                assert_eq!(st.tiles_degenerate, hs.tiles_degenerate, "{what}");
            }
        }
    }
}

/// Every scene of the paper's experiments (every size, object count and occupancy, 32 x 32
/// tiles) and of the tile sweep's tile sides on one of them: the three f32 techniques give the
/// same image, bit for bit.
#[test]
fn every_experiment_scene_gives_the_same_image_with_every_technique() {
    use raytrace::study::experiment::{Plan, Which, check_images};
    let plan = Plan::paper();
    let (checked, mismatches) = check_images(&plan, &[Which::Size]).unwrap();
    assert_eq!(checked, 60);
    assert!(mismatches.is_empty(), "{mismatches:?}");
    let sweep = Plan { tile_counts: vec![30], occupancies: vec![0.5], ..Plan::paper() };
    let (checked, mismatches) = check_images(&sweep, &[Which::Tiles]).unwrap();
    assert_eq!(checked, 5);
    assert!(mismatches.is_empty(), "{mismatches:?}");
}

/// A tree too large for the kernel in lanes (more than `simd::MAX_LEAVES` primitives) is
/// bounded, and the pixels whose rays may meet it are deferred: the MIMD phase traces them in
/// full, so the image is still the homogeneous one bit for bit.
#[test]
fn deferred_pixels_are_traced_in_full() {
    let mut scene = with_deferred_tree();
    scene.camera.width = 120;
    scene.camera.height = 90;
    let opts = |technique| Options { technique, tile: 16, threads: Some(2), ..Options::default() };
    let (hom, hs) = render(&scene, &opts(Technique::Homogeneous)).unwrap();
    for technique in [Technique::Heterogeneous, Technique::TiledSimd] {
        let (f, st) = render(&scene, &opts(technique)).unwrap();
        let what = technique.name();
        assert_eq!(f.ids, hom.ids, "{what}");
        let rgb = |f: &Frame| f.rgb.iter().flatten().map(|c| c.to_bits()).collect::<Vec<_>>();
        assert_eq!(rgb(&f), rgb(&hom), "{what}");
        let (mut a, b) = (st.rays, hs.rays);
        assert!(a.deferred > 0, "{what}: nothing deferred");
        a.deferred = 0;
        assert_eq!(a, b, "{what}");
        // Deferred pixels that miss make their tiles live: never more degenerate tiles.
        assert!(st.tiles_degenerate <= hs.tiles_degenerate, "{what}");
    }
}

/// In f64 every technique gives the reference's image bit for bit: the SIMD phase's f64 lanes
/// repeat the f64 tracer's arithmetic as the f32 lanes repeat the f32 tracer's, and the
/// homogeneous technique in f64 is the reference cut into tiles.
#[test]
fn f64_techniques_give_the_reference_image() {
    use raytrace::render::Precision;
    let mut nff = raytrace::io::nff::parse(include_str!("../scenes/sample.nff")).unwrap();
    nff.camera.width = 80;
    nff.camera.height = 60;
    let (spheres, _) = raytrace::scene::random::spheres(20, 0.5, 72, 3).unwrap();
    for (i, scene) in [small(), nff, spheres].iter().enumerate() {
        let opts = |technique| Options {
            technique,
            precision: Precision::F64,
            tile: 16,
            threads: Some(2),
            ..Options::default()
        };
        let (reference, rs) = render(scene, &opts(Technique::Reference)).unwrap();
        assert_eq!(rs.precision, Precision::F64);
        let rgb = |f: &Frame| f.rgb.iter().flatten().map(|c| c.to_bits()).collect::<Vec<_>>();
        for technique in [Technique::Homogeneous, Technique::Heterogeneous, Technique::TiledSimd] {
            let (f, st) = render(scene, &opts(technique)).unwrap();
            let what = format!("scene {i}, {} in f64", technique.name());
            assert_eq!(st.precision, Precision::F64, "{what}");
            assert_eq!(f.ids, reference.ids, "{what}");
            assert_eq!(rgb(&f), rgb(&reference), "{what}");
            assert_eq!(st.rays, rs.rays, "{what}");
        }
        // And f32 is not f64: the same scene's f32 image differs somewhere (a vacuous
        // comparison would not notice).
        let (f32_frame, _) =
            render(scene, &Options { precision: Precision::F32, ..opts(Technique::Heterogeneous) }).unwrap();
        assert_ne!(rgb(&f32_frame), rgb(&reference), "scene {i}: f32 gave the f64 image");
    }
}

/// On random-sphere scenes of the paper's sizes the f32 SIMD techniques' ids equal the f64
/// reference's on every pixel, at a PSNR in linear colour near what each seed measures (76.7 dB
/// and 121.8 dB; the bars allow about 2x the RMSE).
#[test]
fn f32_lanes_on_the_papers_scenes_are_within_the_bar() {
    use raytrace::scene::Compiled;
    use raytrace::study::accuracy::errors;
    for (count, occupancy, size, seed, min_psnr) in [(50, 0.5, 384, 1, 70.0), (10, 0.8, 192, 2, 115.0)] {
        let (scene, _) = raytrace::scene::random::spheres(count, occupancy, size, seed).unwrap();
        let (reference, _) =
            render(&scene, &Options { technique: Technique::Reference, ..Options::default() }).unwrap();
        let f64_scene = Compiled::<f64>::new(&scene);
        for technique in [Technique::Heterogeneous, Technique::TiledSimd] {
            let (f, _) = render(&scene, &Options { technique, ..Options::default() }).unwrap();
            let e = errors(&f, &reference, &f64_scene);
            let what = format!("{count} spheres, {size} px, {}", technique.name());
            assert_eq!(e.id_mismatches, 0, "{what}: {e:?}");
            assert!(e.psnr >= min_psnr, "{what}: {e:?}");
        }
    }
}

/// A tile side far larger than the image (and the reference's one tile of a long thin image)
/// costs only the image's pixels: every technique gives the same frame as with 32 x 32 tiles.
/// (A per-tile buffer of side x side pixels once made these abort on a 28.8 GB allocation.)
#[test]
fn tiles_larger_than_the_image_cost_only_the_image() {
    let mut s = Scene::default_scene();
    s.camera.width = 32;
    s.camera.height = 24;
    for technique in [Technique::Homogeneous, Technique::Heterogeneous, Technique::TiledSimd] {
        let (huge, st) = render(&s, &Options { technique, tile: 60_000, ..Options::default() }).unwrap();
        let (small, _) = render(&s, &Options { technique, tile: 32, ..Options::default() }).unwrap();
        assert_eq!(st.tiles_total, 1, "{}", technique.name());
        assert_eq!((huge.ids, huge.depth.len()), (small.ids, small.depth.len()), "{}", technique.name());
    }
    s.camera.width = 30_000;
    s.camera.height = 1;
    let (f, _) = render(&s, &Options { technique: Technique::Reference, ..Options::default() }).unwrap();
    assert_eq!(f.rgb.len(), 30_000);
}

/// The hierarchy changes no pixel: on random spheres (the paper's counts and more), the SPD
/// sphereflake with its floor, the built-in scene (planes, CSG, placed primitives), the NFF
/// sample, and a crowd of built-in scenes with deferred trees (culled by the SIMD phase), every
/// technique in both precisions gives with `Accel::Bvh` (the scalar tracer over
/// the hierarchy, the SIMD phase culled by it) exhaustive search's image bit for bit: ids,
/// depths, colours and ray counts.
#[test]
fn the_hierarchy_changes_no_pixel() {
    use raytrace::aggregate::Accel;
    use raytrace::render::Precision;
    let mut scenes = Vec::new();
    for (count, occupancy, seed) in [(12, 0.4, 1), (50, 0.6, 2), (300, 0.5, 3)] {
        scenes.push(raytrace::scene::random::spheres(count, occupancy, 96, seed).unwrap().0);
    }
    let mut balls = raytrace::io::nff::parse(&raytrace::io::spd::balls(2).unwrap()).unwrap();
    balls.camera.width = 128;
    balls.camera.height = 96;
    scenes.push(balls);
    scenes.push(small());
    let mut nff = raytrace::io::nff::parse(include_str!("../scenes/sample.nff")).unwrap();
    nff.camera.width = 96;
    nff.camera.height = 72;
    scenes.push(nff);
    // Enough objects of every kind for the SIMD phase to cull them: the built-in scene (a plane,
    // CSG, placed primitives) and a tree too large for the lanes (deferred), in six copies side by
    // side and behind.
    let mut crowd = with_deferred_tree();
    let originals = crowd.objects.clone();
    for k in 1..6 {
        let shift =
            raytrace::math::Affine::translate(V3::new(0.9 * k as f64 - 1.8, 0.1 * k as f64, -1.2 * k as f64));
        crowd.objects.extend(
            originals.iter().map(|o| raytrace::scene::Object { solid: o.solid.moved(&shift), ..o.clone() }),
        );
    }
    crowd.camera.width = 120;
    crowd.camera.height = 90;
    assert!(crowd.objects.len() >= raytrace::simd_phase::CULL_MIN_OBJECTS);
    scenes.push(crowd);
    let bits = |f: &Frame| {
        let d: Vec<u32> = f.depth.iter().map(|d| d.to_bits()).collect();
        let c: Vec<u32> = f.rgb.iter().flatten().map(|c| c.to_bits()).collect();
        (f.ids.clone(), d, c)
    };
    for (i, scene) in scenes.iter().enumerate() {
        for precision in [Precision::F32, Precision::F64] {
            for technique in
                [Technique::Homogeneous, Technique::Heterogeneous, Technique::TiledSimd, Technique::Reference]
            {
                let opts = |accel| Options { technique, precision, accel, tile: 16, ..Options::default() };
                let (a, sa) = render(scene, &opts(Accel::Exhaustive)).unwrap();
                let (b, sb) = render(scene, &opts(Accel::Bvh)).unwrap();
                let what = format!("scene {i}, {technique}, {precision}");
                assert!(bits(&a) == bits(&b), "{what}: the images differ");
                assert_eq!(sa.rays, sb.rays, "{what}");
            }
        }
    }
}
