//! The ray tracer on every copy of the kernels the CPU runs: the same bits from each.
//!
//! With multic's dispatching backend (the ray tracer built without AVX2 in its target features,
//! as `.ci/run` builds it with `RUSTFLAGS=""`), every kernel is compiled once per instruction
//! set and `MULTIC_ISA` forces the copy a process runs. This binary runs itself once per level
//! the CPU has, and once with nothing forced, and compares a digest of renders of the built-in
//! scene (every technique in lanes, f32 and f64, the secondary rays in lanes and scalar, the
//! hierarchy forced and exhaustive search) bit for bit: colours, object ids and depths. With a
//! `wide` backend (the native build) there is one copy, and the children still agree.

use multic::Level;
use raytrace::aggregate::Accel;
use raytrace::render::{Frame, Options, Precision, Technique, render};
use raytrace::scene::Scene;
use raytrace::waves::Secondary;

/// FNV-1a over every pixel's colour, id and depth bits of the renders this test compares.
fn digest() -> u64 {
    let mut scene = Scene::default_scene();
    scene.camera.width = 96;
    scene.camera.height = 72;
    let mut h = 0xcbf2_9ce4_8422_2325_u64;
    let mut eat = |bits: u64| {
        h ^= bits;
        h = h.wrapping_mul(0x0100_0000_01b3);
    };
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
            rgb.iter().for_each(|c| eat(u64::from(c.to_bits())));
            eat(u64::from(id.lane() as u32));
            eat(u64::from(depth.to_bits()));
        }
    }
    h
}

/// Run by the parent with `MULTIC_ISA` set: prints the digest for it to read.
#[test]
fn child_digest() {
    if std::env::var_os("RAYTRACE_DISPATCH_CHILD").is_some() {
        println!("digest={:016x} isa={}", digest(), multic::isa().isa);
    }
}

/// The digest and the reported ISA from a child run with `MULTIC_ISA=level`, or with no
/// `MULTIC_ISA` at all (as a user's run is) for `None`.
fn run_child(level: Option<Level>) -> (String, String) {
    let mut child = std::process::Command::new(std::env::current_exe().expect("test binary"));
    child
        .args(["--exact", "child_digest", "--nocapture", "--test-threads", "1"])
        .env("RAYTRACE_DISPATCH_CHILD", "1");
    match level {
        Some(level) => child.env(multic::ISA_VAR, level.name()),
        None => child.env_remove(multic::ISA_VAR),
    };
    let out = child.output().expect("run the test binary again");
    let level = level.map_or("no MULTIC_ISA", Level::name);
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "child at {level} failed:\n{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The harness prints the test's name on the same line, before the test's own output.
    let field = |key: &str| {
        let at = text.find(key).unwrap_or_else(|| panic!("no {key} in:\n{text}")) + key.len();
        text[at..].split_whitespace().next().unwrap_or_default().to_owned()
    };
    (field("digest="), field("isa="))
}

#[test]
fn every_copy_the_cpu_runs_renders_the_same_bits() {
    let dispatching = multic::isa().backend == "dispatch";
    let levels: Vec<Level> = Level::ALL.into_iter().filter(|l| l.supported()).collect();
    let runs: Vec<(Level, (String, String))> = levels.iter().map(|&l| (l, run_child(Some(l)))).collect();
    for (level, (digest, isa)) in &runs {
        if dispatching {
            // The child ran the copy it was asked for.
            assert_eq!(isa, level.name());
        }
        assert_eq!(digest, &runs[0].1.0, "{level} renders differently from {}", runs[0].0);
    }
    let (unforced, isa) = run_child(None);
    if dispatching {
        assert_eq!(isa, levels.last().expect("baseline always runs").name());
    }
    assert_eq!(unforced, runs[0].1.0, "the unforced run renders differently");
}
