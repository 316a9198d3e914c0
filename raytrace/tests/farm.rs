//! The MIMD phase farmed out to worker ranks gives one process's image bit for bit, whatever the
//! number of ranks: here ranks are threads of one process (`render::farm::render_local`); the
//! same protocol runs over MPI under `mpirun` (`tests/mpi.sh`).

use raytrace::aggregate::Accel;
use raytrace::render::{Frame, Options, Precision, Secondary, Technique, farm, render};
use raytrace::scene::Scene;

mod common;
use common::with_deferred_tree;

fn sized(mut s: Scene, w: usize, h: usize) -> Scene {
    s.camera.width = w;
    s.camera.height = h;
    s
}

/// Every pixel's colour, id and depth, bit for bit.
fn same(a: &Frame, b: &Frame) -> Result<(), String> {
    if (a.width, a.height) != (b.width, b.height) {
        return Err(format!("{}x{} against {}x{}", a.width, a.height, b.width, b.height));
    }
    for i in 0..a.ids.len() {
        let bits = |f: &Frame| (f.rgb[i].map(f32::to_bits), f.ids[i], f.depth[i].to_bits());
        if bits(a) != bits(b) {
            return Err(format!("pixel {i}: {:?} against {:?}", bits(a), bits(b)));
        }
    }
    Ok(())
}

fn scenes() -> Vec<(&'static str, Scene)> {
    let balls = raytrace::io::nff::parse(&raytrace::io::spd::balls(2).unwrap()).unwrap();
    vec![
        ("built-in", sized(Scene::default_scene(), 67, 45)),
        // A scene whose SIMD phase defers pixels to the MIMD phase.
        ("deferred tree", sized(with_deferred_tree(), 50, 37)),
        // 91 spheres under a hierarchy.
        ("balls 2", sized(balls, 48, 40)),
    ]
}

/// Each farmed technique, in both precisions and both secondary paths, on 1 to 3 ranks (2 and 3:
/// one and two workers), against the same render in one process: the same pixels, rays and
/// degenerate tiles, every tile handed out once (degenerate ones too but for the heterogeneous
/// technique, which never sends them).
#[test]
fn ranks_give_one_process_image() {
    let techniques = [Technique::Homogeneous, Technique::Heterogeneous, Technique::TiledSimd];
    for (name, scene) in scenes() {
        let mut opts = Vec::new();
        for (t, p, sec) in techniques.iter().flat_map(|&t| {
            [
                (Precision::F32, Secondary::Lanes),
                (Precision::F64, Secondary::Scalar),
                (Precision::F32, Secondary::Scalar),
            ]
            .map(|(p, s)| (t, p, s))
        }) {
            // Tiles of 8 pixels, not a divisor of the sizes; two threads a rank.
            opts.push(Options {
                technique: t,
                precision: p,
                secondary: sec,
                tile: 8,
                threads: Some(2),
                ..Options::default()
            });
        }
        let alone: Vec<_> = opts.iter().map(|o| render(&scene, o).unwrap()).collect();
        for ranks in 1..=3 {
            let farmed = farm::render_local(&scene, &opts, ranks).unwrap();
            for ((o, (fa, sa)), (ff, sf)) in opts.iter().zip(&alone).zip(&farmed) {
                let what =
                    format!("{name}, {} {} {}, {ranks} ranks", o.technique, o.precision, o.secondary.name());
                same(fa, ff).map_err(|e| format!("{what}: {e}")).unwrap();
                assert_eq!(
                    (sa.rays, sa.tiles_degenerate, sa.tiles_total),
                    (sf.rays, sf.tiles_degenerate, sf.tiles_total),
                    "{what}"
                );
                assert_eq!(sa.lanes, sf.lanes, "{what}: lane use");
                match &sf.cluster {
                    None => assert_eq!(ranks, 1, "{what}: no cluster stats"),
                    Some(c) => {
                        assert_eq!((c.ranks, c.workers.len()), (ranks, ranks - 1), "{what}");
                        let sent = if o.technique == Technique::Heterogeneous {
                            sf.tiles_total - sf.tiles_degenerate
                        } else {
                            sf.tiles_total
                        };
                        assert_eq!(c.workers.iter().map(|w| w.tiles).sum::<usize>(), sent, "{what}: tiles");
                        assert!(c.workers.iter().all(|w| w.threads == 2), "{what}: {c:?}");
                        assert!((0.0..=1.0).contains(&c.master_idle_share), "{what}: {c:?}");
                    }
                }
            }
        }
    }
}

/// The hierarchy's statistics reach the master from the workers; the reference renders on the
/// master alone.
#[test]
fn the_master_reports_the_workers_hierarchy_and_renders_the_reference() {
    let (_, scene) = scenes().pop().unwrap();
    let bvh = Options { accel: Accel::Bvh, threads: Some(1), ..Options::default() };
    let reference = Options { technique: Technique::Reference, ..bvh };
    let out = farm::render_local(&scene, &[bvh, reference], 3).unwrap();
    let b = out[0].1.bvh.expect("a hierarchy");
    assert_eq!(b.objects, scene.objects.len(), "{b:?}");
    assert!(out[1].1.cluster.is_none());
    same(&out[1].0, &render(&scene, &reference).unwrap().0).unwrap();
}

/// A render the options refuse fails on the master before any worker starts, and the workers are
/// told to stop.
#[test]
fn refused_options_fail_once_and_stop_the_workers() {
    let (_, scene) = scenes().remove(0);
    let bad = Options { tile: 0, ..Options::default() };
    let e = farm::render_local(&scene, &[bad], 3).unwrap_err();
    assert!(e.contains("tile size"), "{e}");
}
