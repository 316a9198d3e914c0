//! Lanes chosen at run time: the copy of the kernels a process runs, and the same bits from
//! every copy.
//!
//! With the dispatching backend (multic built without AVX2 in its target features, as a crate
//! depending on multic is by default), the widest copy the CPU runs is chosen unless
//! `MULTIC_ISA` forces another; this test binary runs itself once per level the CPU has and
//! compares a digest of one kernel's outputs (arithmetic, fused multiply-adds, roundings, square
//! roots, conversions, NaN-aware min / max, `pow`, masked control flow, f64 and reductions, on
//! special values and on a space that is no multiple of 16) bit for bit. With a `wide` backend
//! the checks say what that build is and the digest still runs once.

mod common;

use common::Rng;
use multic::{Level, Multi, Space};

multic::kernel! {
    fn mixed(x: multi f32, y: multi f32) -> (multi f32, multi i32, multi f64, uni f32, uni i32) {
        let a = mul_add(x, y, 1.5) - sqrt(abs(y)) * 0.25;
        let b = min(x, y) + max(y, x);
        let r = floor(a) + ceil(b * 0.5) + round(x * 3.0) - trunc(y);
        let n = (x * 1000.0) as i32 + (y as i32);
        let w = x as f64 * 1.0e-3 + sqrt(abs(y as f64));
        let p = 0.0;
        if x > 0.0 {
            p = pow(x, abs(y) * 0.5);
        } else {
            p = a / (b + 2.0);
        }
        let total: uni f32 = 0.0;
        total += select(p == p, p, 0.0);
        let big: uni i32 = 0;
        big >?= n;
        (r + p, n, w, total, big)
    }
}

/// Inputs with NaNs, infinities, zeros of both signs and values far outside i32's range.
fn inputs(len: usize) -> (Vec<f32>, Vec<f32>) {
    let mut rng = Rng::new(18);
    (0..len)
        .map(|i| {
            if i % 7 == 3 {
                (rng.f32_any(), rng.f32_any())
            } else {
                ((rng.unit() * 8.0 - 4.0) as f32, rng.f32_any())
            }
        })
        .unzip()
}

/// FNV-1a over the bits of every output.
fn digest() -> u64 {
    let n = 4099;
    let space = Space::new_2d(n, 3).expect("space");
    let (x, y) = inputs(n * 3);
    let (x, y) = (Multi::from_fn(&space, |i| x[i]), Multi::from_fn(&space, |i| y[i]));
    let (r, n, w, total, big) = mixed(&space, &x, &y);
    let mut h = 0xcbf2_9ce4_8422_2325_u64;
    let mut eat = |bits: u64| {
        h ^= bits;
        h = h.wrapping_mul(0x0100_0000_01b3);
    };
    r.to_vec().iter().for_each(|v| eat(u64::from(v.to_bits())));
    n.to_vec().iter().for_each(|v| eat(*v as u32 as u64));
    w.to_vec().iter().for_each(|v| eat(v.to_bits()));
    eat(u64::from(total.to_bits()));
    eat(big as u32 as u64);
    h
}

/// Run by the parent with `MULTIC_ISA` set: prints the digest for it to read.
#[test]
fn child_digest() {
    if std::env::var_os("MULTIC_DISPATCH_CHILD").is_some() {
        println!("digest={:016x} isa={}", digest(), multic::isa().isa);
    }
}

/// The digest and the reported ISA from a child run with `MULTIC_ISA=level`, or with no
/// `MULTIC_ISA` at all (as an embedder's program runs) for `None`.
fn run_child(level: Option<Level>) -> (String, String) {
    let mut child = std::process::Command::new(std::env::current_exe().expect("test binary"));
    child
        .args(["--exact", "child_digest", "--nocapture", "--test-threads", "1"])
        .env("MULTIC_DISPATCH_CHILD", "1");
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
fn every_copy_the_cpu_runs_gives_the_same_bits() {
    let info = multic::isa();
    let levels: Vec<Level> = Level::ALL.into_iter().filter(|l| l.supported()).collect();
    let runs: Vec<(Level, (String, String))> = levels.iter().map(|&l| (l, run_child(Some(l)))).collect();
    for (level, (digest, isa)) in &runs {
        if info.backend == "dispatch" {
            // The child ran the copy it was asked for.
            assert_eq!(isa, level.name());
        }
        assert_eq!(digest, &runs[0].1.0, "{level} differs from {}", runs[0].0);
    }
    // Nothing forced: the widest copy the CPU runs, with the same bits.
    let (unforced, isa) = run_child(None);
    if info.backend == "dispatch" {
        assert_eq!(isa, levels.last().expect("baseline always runs").name());
    }
    assert_eq!(unforced, runs[0].1.0);
    // The digest is this process's own too (whatever MULTIC_ISA the suite runs under).
    assert_eq!(format!("{:016x}", digest()), runs[0].1.0);
}

#[test]
fn the_widest_copy_is_chosen_unless_one_is_forced() {
    let info = multic::isa();
    let widest = Level::ALL.into_iter().rev().find(|l| l.supported()).expect("baseline always runs");
    if info.backend != "dispatch" {
        assert_eq!(info.why, "fixed when multic was compiled (the build's target features)");
        return;
    }
    match std::env::var(multic::ISA_VAR).ok().and_then(|v| Level::parse(&v)) {
        Some(forced) if forced <= widest => assert_eq!(multic::level(), forced, "{info}"),
        _ => {
            assert_eq!(multic::level(), widest, "{info}");
            assert_eq!(info.register_lanes, widest.register_lanes());
            assert!(!info.could_do_more(), "{info}");
        }
    }
    assert_eq!(info.lanes, 16);
    assert!(info.to_string().contains("dispatched"), "{info}");
}
