//! What a build's lanes are, and what the running CPU could do.

use core::fmt;

use super::{LANES, native};

/// What a build's lanes are, and what the running CPU could do.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IsaInfo {
    /// The instruction set the build was compiled for (`avx512f`, `avx2`, `sse4.1`, ...).
    pub isa: &'static str,
    /// f32 lanes per chunk in this build.
    pub lanes: usize,
    /// Whether fused multiply-add instructions are compiled in (`mul_add` is a single rounding
    /// either way; without them it goes lane by lane in software).
    pub fma: bool,
    /// The widest lane count the running CPU supports (checked at run time).
    pub cpu_lanes: usize,
}

impl IsaInfo {
    /// True when the CPU could run wider lanes than the build uses (rebuild with
    /// `-C target-cpu=native`).
    #[must_use]
    pub fn could_do_more(&self) -> bool {
        self.cpu_lanes > self.lanes
    }
}

impl fmt::Display for IsaInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} x{} f32 lanes{}", self.isa, self.lanes, if self.fma { ", fma" } else { "" })?;
        if self.could_do_more() {
            write!(f, " (warning: this CPU has {} lanes; build with -C target-cpu=native)", self.cpu_lanes)?;
        }
        Ok(())
    }
}

/// Reports the ISA and lane width this build uses and whether the CPU could do more.
#[must_use]
pub fn isa() -> IsaInfo {
    IsaInfo { isa: native::ISA, lanes: LANES, fma: cfg!(target_feature = "fma"), cpu_lanes: cpu_lanes() }
}

#[cfg(target_arch = "x86_64")]
fn cpu_lanes() -> usize {
    if std::arch::is_x86_feature_detected!("avx512f") {
        16
    } else if std::arch::is_x86_feature_detected!("avx2") {
        8
    } else {
        4
    }
}

#[cfg(not(target_arch = "x86_64"))]
fn cpu_lanes() -> usize {
    LANES
}
