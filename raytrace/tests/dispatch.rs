//! The ray tracer on every copy of the kernels the CPU runs: the same bits from each.
//!
//! With multic's dispatching backend (the ray tracer built without AVX2 in its target features:
//! `RUSTFLAGS="" cargo test -p raytrace --test dispatch`), every kernel is compiled once per
//! instruction set and `MULTIC_ISA` forces the copy a process runs. `.ci/run` builds it
//! unoptimised (10 minutes at the test profile's opt-level 2, about 3.5 at 0), which needs larger
//! thread stacks (`RUST_MIN_STACK`, 16 MiB or more). This binary runs itself once per level
//! the CPU has, and once with nothing forced, and compares a digest of renders of the built-in
//! scene (every technique in lanes, f32 and f64, the secondary rays in lanes and scalar, the
//! hierarchy forced and exhaustive search) bit for bit: colours, object ids and depths. With a
//! `wide` backend (the native build) there is one copy, and the children still agree.

use multic::copies;
use raytrace::aggregate::Accel;
use raytrace::render::{Frame, Options, Precision, Technique, render};
use raytrace::scene::Scene;
use raytrace::waves::Secondary;

/// FNV-1a over every pixel's colour, id and depth bits of the renders this test compares.
fn digest() -> u64 {
    let mut scene = Scene::default_scene();
    scene.camera.width = 96;
    scene.camera.height = 72;
    let mut h = copies::Digest::default();
    let mut runs = Vec::new();
    for technique in [Technique::Homogeneous, Technique::Heterogeneous, Technique::TiledSimd] {
        for precision in [Precision::F32, Precision::F64] {
            for secondary in [Secondary::Lanes, Secondary::Scalar] {
                runs.push(Options { technique, precision, secondary, ..Options::default() });
            }
        }
    }
    for accel in [Accel::Bvh, Accel::Exhaustive] {
        runs.push(Options { technique: Technique::Heterogeneous, accel, ..Options::default() });
    }
    for o in &runs {
        let frame: Frame = render(&scene, o).expect("the built-in scene renders").0;
        for (rgb, (id, depth)) in frame.rgb.iter().zip(frame.ids.iter().zip(&frame.depth)) {
            rgb.iter().for_each(|c| h.eat(u64::from(c.to_bits())));
            h.eat(u64::from(id.lane() as u32));
            h.eat(u64::from(depth.to_bits()));
        }
    }
    h.value()
}

/// Run by the parent with `MULTIC_ISA` set: prints the digest for it to read.
#[test]
fn child_digest() {
    if copies::is_child() {
        copies::report(digest());
    }
}

#[test]
fn every_copy_the_cpu_runs_renders_the_same_bits() {
    let _ = copies::assert_all_agree("child_digest");
}
