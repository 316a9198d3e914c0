//! Secondary rays in lanes give the depth-first tracer's image: `Secondary::Lanes` (each tile
//! shaded breadth first, its queues traced by the ray kernel) against `Secondary::Scalar` (one
//! ray at a time), bit for bit (ids, depths, colours) with the same ray counts, for every
//! technique in both precisions, over scenes that exercise every path: spheres only (the
//! paper's), planes, CSG and placed primitives, a tree too large for the lanes (deferred to the
//! scalar tracer), polygons, patches with vertex normals (SPD's teapot), scenes scaled and moved to where offsets matter, a mirror sphere
//! around the eye (deep ray trees), and scenes under a hierarchy (traced in packets, still
//! breadth first: spheres, patches with vertex normals, glass).

use raytrace::math::V3;
use raytrace::render::{Frame, Options, Precision, Secondary, Technique, render};
use raytrace::scene::Scene;
use raytrace::trace::Limits;

mod common;

fn sized(mut s: Scene, w: usize, h: usize) -> Scene {
    s.camera.width = w;
    s.camera.height = h;
    s
}

/// The scenes, each with whether its queues go through the ray kernel (no hierarchy) and
/// whether some of its rays must be deferred.
fn scenes() -> Vec<(&'static str, Scene, bool, bool)> {
    let small = || sized(Scene::default_scene(), 96, 72);
    let spheres = |n, seed| raytrace::scene::random::spheres(n, 0.5, 72, seed).unwrap().0;
    let nff = raytrace::io::nff::parse(include_str!("../scenes/sample.nff")).unwrap();
    let mirror = raytrace::io::scene_lang::parse(
        "camera { eye 0 0 0 look_at 0 0 -1 up 0 1 0 fov 60 resolution 48 36 }\n\
         light { position 0.3 0.4 0.2 colour 1 1 1 }\n\
         material m { colour 0.9 0.9 0.9 diffuse 0.2 specular 0.5 shininess 30 reflection 0.9 }\n\
         material g { colour 1 1 1 diffuse 0.1 reflection 0.1 transmission 0.8 ior 1.3 }\n\
         object m { sphere { centre 0 0 0 radius 3 } }\n\
         object g { sphere { centre 0.5 -0.2 -1.5 radius 0.6 } }\n",
    )
    .unwrap();
    let teapot = raytrace::io::spd::Database::Teapot.generate(1).unwrap();
    let teapot = raytrace::io::nff::parse(&teapot).unwrap();
    let mut balls = raytrace::io::nff::parse(&raytrace::io::spd::balls(3).unwrap()).unwrap();
    assert!(balls.objects.len() > raytrace::waves::RAY_KERNEL_MAX);
    balls = sized(balls, 64, 48);
    // Under a hierarchy too: patches with vertex normals, and glass (refraction).
    let spd = |db: raytrace::io::spd::Database, size| {
        let s = raytrace::io::nff::parse(&db.generate(size).unwrap()).unwrap();
        assert!(s.objects.len() > raytrace::waves::RAY_KERNEL_MAX);
        sized(s, 48, 48)
    };
    let (teapot_3, mount_4) =
        (spd(raytrace::io::spd::Database::Teapot, 3), spd(raytrace::io::spd::Database::Mount, 4));
    vec![
        ("built-in", small(), true, false),
        // Edge tiles of 13 x 5 pixels: blocks of rays that fill no whole register.
        ("built-in 61 x 37", sized(Scene::default_scene(), 61, 37), true, false),
        ("built-in x 1e-3", small().transformed(1e-3, V3::splat(0.0)), true, false),
        ("built-in moved 1e4", small().transformed(1.0, V3::splat(1e4)), true, false),
        ("12 spheres", spheres(12, 4), true, false),
        ("50 spheres, exhaustive", spheres(50, 5), true, false),
        ("NFF sample", sized(nff, 72, 54), true, false),
        ("deferred tree", sized(common::with_deferred_tree(), 96, 72), true, true),
        ("mirror around the eye", mirror, true, false),
        ("teapot 1 (vertex normals)", sized(teapot, 48, 48), true, false),
        ("balls 3 (hierarchy)", balls, false, false),
        ("teapot 3 (hierarchy, vertex normals)", teapot_3, false, false),
        ("mount 4 (hierarchy, glass)", mount_4, false, false),
    ]
}

fn bits(f: &Frame) -> (Vec<raytrace::scene::ObjectId>, Vec<u32>, Vec<u32>) {
    let d = f.depth.iter().map(|d| d.to_bits()).collect();
    let c = f.rgb.iter().flatten().map(|c| c.to_bits()).collect();
    (f.ids.clone(), d, c)
}

#[test]
fn lanes_and_scalar_secondary_rays_give_the_same_image() {
    let limits = [
        Limits::default(),
        Limits { max_depth: 0, threshold: 1e-3 },
        Limits { max_depth: 12, threshold: 0.0 },
    ];
    for (name, scene, kernel, defers) in scenes() {
        let mut accel = raytrace::aggregate::Accel::Auto;
        if name.contains("exhaustive") {
            // Many spheres without the hierarchy: the kernel over all fifty.
            accel = raytrace::aggregate::Accel::Exhaustive;
        }
        let mut traced = 0;
        let mut deferred = 0;
        for limits in limits {
            for precision in [Precision::F32, Precision::F64] {
                for technique in [
                    Technique::Homogeneous,
                    Technique::Heterogeneous,
                    Technique::TiledSimd,
                    Technique::Reference,
                ] {
                    let opts = |secondary| Options {
                        technique,
                        precision,
                        limits,
                        accel,
                        secondary,
                        tile: 16,
                        ..Options::default()
                    };
                    let (a, sa) = render(&scene, &opts(Secondary::Scalar)).unwrap();
                    let (b, sb) = render(&scene, &opts(Secondary::Lanes)).unwrap();
                    let what = format!("{name}, {technique}, {precision}, {limits:?}");
                    assert!(bits(&a) == bits(&b), "{what}: the images differ");
                    assert_eq!(sa.rays, sb.rays, "{what}");
                    assert_eq!((sa.secondary, sb.secondary), (Secondary::Scalar, Secondary::Lanes));
                    assert!(sa.lanes.is_none(), "{what}");
                    // Every shadow and secondary ray went through the kernel, or none did.
                    let all = sb.rays.shadow + sb.rays.secondary;
                    traced += all;
                    if !kernel {
                        assert!(sb.lanes.is_none(), "{what}");
                        continue;
                    }
                    let lanes = sb.lanes.expect("the lanes' use is reported");
                    assert_eq!(lanes.rays, all, "{what}");
                    assert!(lanes.occupancy() > 0.0 && lanes.occupancy() <= 1.0, "{what}");
                    deferred += lanes.deferred;
                }
            }
        }
        assert!(traced > 1000, "{name}: {traced} secondary and shadow rays");
        assert_eq!(deferred > 0, defers, "{name}: {deferred} rays deferred");
    }
}

/// A scene without objects (the fuzzer's find: a first wave kept in pixel order once ran the
/// shading kernel on lanes of no object, reading object 0's terms, which such a scene has not)
/// renders the background, hit by nothing, with every technique, both precisions and both
/// secondary paths; so does a scene whose objects no primary ray meets.
#[test]
fn scenes_whose_rays_meet_nothing_render_the_background() {
    let empty = "camera { eye 0 0 30 look_at 0 0 0 up 0 1 0 fov 40 resolution 6 4 }\n\
                 light { position 5 5 30 colour 1 1 1 }\n\
                 material m { colour 1 1 1 diffuse 1 reflection 0.5 }\n";
    let behind = format!("{empty}object m {{ sphere {{ centre 0 0 60 radius 1 }} }}\n");
    for src in [empty.to_string(), behind] {
        let scene = raytrace::io::scene_lang::parse(&src).unwrap();
        let background = Frame::background(&scene);
        for technique in [Technique::Homogeneous, Technique::Heterogeneous, Technique::TiledSimd] {
            for precision in [Precision::F32, Precision::F64] {
                for secondary in [Secondary::Lanes, Secondary::Scalar] {
                    let opts = Options { technique, precision, secondary, ..Options::default() };
                    let (f, _) = render(&scene, &opts).unwrap();
                    let what = format!("{} {precision:?} {secondary:?}", technique.name());
                    assert_eq!(f.rgb, background.rgb, "{what}");
                    assert_eq!(f.ids, background.ids, "{what}");
                    assert_eq!(f.depth.len(), background.depth.len(), "{what}");
                    assert!(f.depth.iter().all(|d| *d == f32::INFINITY), "{what}");
                }
            }
        }
    }
}
