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
use multic::{Level, Multi, Space, copies};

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
    let mut h = copies::Digest::default();
    r.to_vec().iter().for_each(|v| h.eat(u64::from(v.to_bits())));
    n.to_vec().iter().for_each(|v| h.eat(*v as u32 as u64));
    w.to_vec().iter().for_each(|v| h.eat(v.to_bits()));
    h.eat(u64::from(total.to_bits()));
    h.eat(big as u32 as u64);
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
fn every_copy_the_cpu_runs_gives_the_same_bits() {
    let digest_of_all = copies::assert_all_agree("child_digest");
    // The digest is this process's own too (whatever MULTIC_ISA the suite runs under).
    assert_eq!(format!("{:016x}", digest()), digest_of_all);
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
