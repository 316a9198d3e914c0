//! What a build's lanes are, which copy of the kernels runs, and what the running CPU could do.
//!
//! With the dispatching backend (`dispatch.rs`), the copy is chosen once, at the first call of
//! [`level`]: the widest this CPU runs, unless the environment variable `MULTIC_ISA`
//! (`avx512`, `avx2` or `baseline`) asks for a narrower one. A request the CPU cannot honour is
//! not obeyed (that would be an illegal instruction): the widest it can run is used instead,
//! and [`IsaInfo::why`] says so. With a `wide` backend the instructions were fixed when multic
//! was compiled and `MULTIC_ISA` is ignored.

use core::fmt;
use std::sync::OnceLock;

use super::{LANES, native};

/// The environment variable that forces a copy of the kernels (dispatching backend only).
pub const ISA_VAR: &str = "MULTIC_ISA";

/// One of the instruction sets the dispatching backend compiles its kernels for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Level {
    /// x86-64's baseline: SSE2, no FMA (`mul_add` by the C library, lane by lane).
    Baseline,
    /// AVX2 and FMA (x86-64-v3).
    Avx2,
    /// AVX-512 F, BW, CD, DQ and VL, with AVX2 and FMA (x86-64-v4).
    Avx512,
}

impl Level {
    /// Every level, narrowest first.
    pub const ALL: [Level; 3] = [Level::Baseline, Level::Avx2, Level::Avx512];

    /// The name `MULTIC_ISA` takes and reports use.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Level::Baseline => "baseline",
            Level::Avx2 => "avx2",
            Level::Avx512 => "avx512",
        }
    }

    /// f32 lanes in one register of this instruction set.
    #[must_use]
    pub fn register_lanes(self) -> usize {
        match self {
            Level::Baseline => 4,
            Level::Avx2 => 8,
            Level::Avx512 => 16,
        }
    }

    /// Whether this level has fused multiply-add instructions.
    #[must_use]
    pub fn fma(self) -> bool {
        self != Level::Baseline
    }

    /// Parses a `MULTIC_ISA` value.
    #[must_use]
    pub fn parse(s: &str) -> Option<Level> {
        Level::ALL.into_iter().find(|l| l.name().eq_ignore_ascii_case(s.trim()))
    }

    /// Whether the running CPU has every instruction this level's copy uses.
    #[must_use]
    pub fn supported(self) -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            match self {
                Level::Baseline => true,
                Level::Avx2 => copies::avx2_supported(),
                Level::Avx512 => copies::avx512_supported(),
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            self == Level::Baseline
        }
    }
}

impl fmt::Display for Level {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The copy chosen for this process, and why.
struct Choice {
    level: Level,
    why: String,
}

fn choice() -> &'static Choice {
    static CHOICE: OnceLock<Choice> = OnceLock::new();
    CHOICE.get_or_init(|| choose(std::env::var(ISA_VAR).ok().as_deref()))
}

/// The widest level the CPU supports.
fn widest() -> Level {
    Level::ALL.into_iter().rev().find(|l| l.supported()).unwrap_or(Level::Baseline)
}

fn choose(request: Option<&str>) -> Choice {
    let best = widest();
    if !native::DISPATCH {
        return Choice {
            level: best,
            why: "fixed when multic was compiled (the build's target features)".into(),
        };
    }
    match request.filter(|r| !r.trim().is_empty()) {
        None => Choice { level: best, why: "chosen at run time: the widest this CPU runs".into() },
        Some(r) => match Level::parse(r) {
            Some(l) if l <= best => Choice { level: l, why: format!("forced by {ISA_VAR}={r}") },
            Some(l) => Choice {
                level: best,
                why: format!(
                    "{ISA_VAR}={r} asked for {l}, which this CPU cannot run; the widest it runs instead"
                ),
            },
            None => Choice {
                level: best,
                why: format!(
                    "{ISA_VAR}={r} is not one of avx512, avx2, baseline (ignored); the widest this CPU runs"
                ),
            },
        },
    }
}

/// The copy of the kernels this process runs (dispatching backend), chosen at the first call.
/// With a `wide` backend, the widest level the CPU supports (the build's instructions do not
/// depend on it).
#[must_use]
pub fn level() -> Level {
    choice().level
}

/// What a build's lanes are, and what the running CPU could do.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IsaInfo {
    /// The lane backend: `"dispatch"` (one copy of the kernels per instruction set, chosen at
    /// run time) or `"wide"` (the build's instructions).
    pub backend: &'static str,
    /// The instruction set the kernels run with (`avx512`, `avx2` or `baseline` when dispatched;
    /// `avx512f`, `avx2`, `sse4.1`, `sse2`, `neon`, ... for `wide`).
    pub isa: &'static str,
    /// f32 lanes per chunk (16 with the dispatching backend, whatever the instruction set).
    pub lanes: usize,
    /// f32 lanes per register: a chunk is `lanes / register_lanes` registers per value.
    pub register_lanes: usize,
    /// Whether fused multiply-add instructions are used (`mul_add` is a single rounding either
    /// way; without them it goes lane by lane in software).
    pub fma: bool,
    /// The widest register, in f32 lanes, the running CPU supports (checked at run time).
    pub cpu_lanes: usize,
    /// How the instruction set was chosen.
    pub why: String,
}

impl IsaInfo {
    /// True when the CPU could run wider registers than the kernels use (a `wide` build for
    /// less than the CPU has, or a narrower copy forced by `MULTIC_ISA`).
    #[must_use]
    pub fn could_do_more(&self) -> bool {
        self.cpu_lanes > self.register_lanes
    }
}

impl fmt::Display for IsaInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} x{} f32 lanes{}", self.isa, self.lanes, if self.fma { ", fma" } else { "" })?;
        if self.backend == "dispatch" {
            write!(f, " ({} per register; dispatched, {})", self.register_lanes, self.why)?;
        } else if self.could_do_more() {
            write!(
                f,
                " (warning: this CPU has {} lanes; build with -C target-cpu=native, or without it for \
                 lanes chosen at run time)",
                self.cpu_lanes
            )?;
        }
        Ok(())
    }
}

/// Reports the backend, the instruction set and lane width kernels run with, how they were
/// chosen, and whether the CPU could do more.
#[must_use]
pub fn isa() -> IsaInfo {
    let c = choice();
    let cpu_lanes = if cfg!(target_arch = "x86_64") { widest().register_lanes() } else { LANES };
    if native::DISPATCH {
        IsaInfo {
            backend: "dispatch",
            isa: c.level.name(),
            lanes: LANES,
            register_lanes: c.level.register_lanes(),
            fma: c.level.fma(),
            cpu_lanes,
            why: c.why.clone(),
        }
    } else {
        IsaInfo {
            backend: "wide",
            isa: native::ISA,
            lanes: LANES,
            register_lanes: LANES,
            fma: cfg!(target_feature = "fma"),
            cpu_lanes,
            why: c.why.clone(),
        }
    }
}

/// Runs `f` in the copy of the code compiled for the chosen [`level`]: what the runtime does
/// with each block of a kernel, and what hand-written lane code (outside [`crate::Space::run`])
/// calls to get the same instructions. `f` should be small enough to inline, or a call of an
/// `#[inline(always)]` function: only code inlined into the copy is compiled for its
/// instructions. With a `wide` backend it is `f()`.
#[inline(always)]
pub fn dispatch<R, F: FnOnce() -> R>(f: F) -> R {
    #[cfg(target_arch = "x86_64")]
    if native::DISPATCH {
        return match level() {
            // SAFETY: `level` chooses a copy only if the CPU has every feature it is compiled
            // with (`Level::supported`).
            Level::Avx512 => unsafe { copies::avx512(f) },
            // SAFETY: as above.
            Level::Avx2 => unsafe { copies::avx2(f) },
            Level::Baseline => f(),
        };
    }
    f()
}

/// The copies: one function per level, compiled with its features, into which the caller's
/// closure is inlined, and the run-time checks of those same features.
#[cfg(target_arch = "x86_64")]
mod copies {
    macro_rules! copy {
        ($run:ident, $check:ident, $($feature:tt),*) => {
            /// # Safety
            /// The CPU must have every feature listed.
            #[inline(never)]
            $(#[target_feature(enable = $feature)])*
            pub(super) unsafe fn $run<R, F: FnOnce() -> R>(f: F) -> R {
                f()
            }
            pub(super) fn $check() -> bool {
                true $(&& std::arch::is_x86_feature_detected!($feature))*
            }
        };
    }
    // x86-64-v3's features make the AVX2 copy; v4 adds AVX-512's to the same list.
    macro_rules! levels {
        ($($v3:tt),*) => {
            copy!(avx2, avx2_supported, $($v3),*);
            copy!(avx512, avx512_supported, "avx512f", "avx512bw", "avx512cd", "avx512dq", "avx512vl", $($v3),*);
        };
    }
    levels!(
        "avx", "avx2", "fma", "bmi1", "bmi2", "lzcnt", "popcnt", "f16c", "sse3", "ssse3", "sse4.1", "sse4.2"
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn requests_are_honoured_only_within_the_cpu() {
        let best = widest();
        for l in Level::ALL {
            let c = choose(Some(l.name()));
            if !native::DISPATCH {
                assert_eq!(c.level, best);
            } else if l <= best {
                assert_eq!(c.level, l, "{}", c.why);
                assert!(c.why.contains("forced"), "{}", c.why);
            } else {
                assert_eq!(c.level, best, "{}", c.why);
                assert!(c.why.contains("cannot run"), "{}", c.why);
            }
        }
        for bad in ["avx3", "sse9"] {
            assert_eq!(choose(Some(bad)).level, best);
        }
        assert_eq!(choose(None).level, best);
        assert_eq!(choose(Some(" ")).level, best);
        assert_eq!(Level::parse("AVX2"), Some(Level::Avx2));
    }
}
