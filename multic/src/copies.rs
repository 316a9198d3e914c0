//! Testing kernels in every copy the CPU runs: a test binary that runs itself again once per
//! [`Level`], with [`ISA_VAR`] forcing each, and compares what the copies computed.
//!
//! With the dispatching backend every kernel is compiled once per instruction set and a process
//! picks one copy, once; comparing the copies takes one process per copy. Write two tests: a
//! child, which does nothing unless [`is_child`], and then prints its results' digest with
//! [`report`] (a [`Digest`] of its outputs' bits serves); and a parent, which calls
//! [`assert_all_agree`] (or [`run_each`], to compare the digests itself) with the child's name.
//! With a `wide` backend there is one copy, and the runs still compare separate processes.
//!
//! ```no_run
//! #[test]
//! fn child() {
//!     if multic::copies::is_child() {
//!         multic::copies::report(42); // a digest of what the kernels computed
//!     }
//! }
//!
//! #[test]
//! fn every_copy_gives_the_same_bits() {
//!     let _digest = multic::copies::assert_all_agree("child");
//! }
//! ```

use crate::lanes::{ISA_VAR, Level};

/// Set in a child run's environment.
const CHILD_VAR: &str = "MULTIC_COPIES_CHILD";

/// FNV-1a over 64-bit words: a digest of a child's outputs, fed their bits.
#[derive(Clone, Copy, Debug)]
pub struct Digest(u64);

impl Default for Digest {
    fn default() -> Digest {
        Digest(0xcbf2_9ce4_8422_2325)
    }
}

impl Digest {
    /// Feeds one word (a value's bits, widened).
    pub fn eat(&mut self, bits: u64) {
        self.0 = (self.0 ^ bits).wrapping_mul(0x0100_0000_01b3);
    }
    /// The digest of everything fed so far.
    #[must_use]
    pub fn value(self) -> u64 {
        self.0
    }
}

/// What one child run printed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ChildRun {
    /// The level [`ISA_VAR`] forced, or `None` for the run with nothing forced.
    pub forced: Option<Level>,
    /// The digest the child reported, in hexadecimal.
    pub digest: String,
    /// The instruction set the child ran ([`crate::IsaInfo::isa`]).
    pub isa: String,
}

/// Whether this process is a child run of [`run_each`].
#[must_use]
pub fn is_child() -> bool {
    std::env::var_os(CHILD_VAR).is_some()
}

/// In a child run: prints `digest` and the instruction set running, for [`run_each`] to read.
pub fn report(digest: u64) {
    println!("digest={digest:016x} isa={}", crate::isa().isa);
}

/// Runs the current test binary's test `child` (by its exact name, on one test thread) once
/// per level the CPU runs, with [`ISA_VAR`] set to it, and once with [`ISA_VAR`] removed (as a
/// user's program runs), and returns what each run reported: the forced runs first, narrowest
/// level first, then the unforced one.
///
/// # Panics
/// If the binary cannot be run again, a child fails, or a child reports nothing: this is for
/// tests, whose failure is a panic.
#[must_use]
pub fn run_each(child: &str) -> Vec<ChildRun> {
    let levels = Level::ALL.into_iter().filter(|l| l.supported()).map(Some);
    levels.chain([None]).map(|forced| run_child(child, forced)).collect()
}

/// [`run_each`], checked: every child ran the copy it was asked for (the widest the CPU runs
/// where nothing was forced; with a `wide` backend, the build's one) and reported the same
/// digest. Returns that digest.
///
/// # Panics
/// As [`run_each`], and where two runs' digests or a run's copy differ, naming them.
#[must_use]
#[track_caller]
pub fn assert_all_agree(child: &str) -> String {
    let runs = run_each(child);
    let info = crate::isa();
    let widest = Level::ALL.into_iter().rev().find(|l| l.supported()).unwrap_or(Level::Baseline);
    for run in &runs {
        let want = if info.backend == "dispatch" { run.forced.unwrap_or(widest).name() } else { info.isa };
        assert_eq!(run.isa, want, "the child forced to {:?} ran another copy", run.forced);
        assert_eq!(run.digest, runs[0].digest, "{:?} differs from {:?}", run.forced, runs[0].forced);
    }
    runs[0].digest.clone()
}

fn run_child(child: &str, forced: Option<Level>) -> ChildRun {
    let exe = std::env::current_exe().expect("the test binary's path");
    let mut cmd = std::process::Command::new(exe);
    cmd.args(["--exact", child, "--nocapture", "--test-threads", "1"]).env(CHILD_VAR, "1");
    match forced {
        Some(level) => cmd.env(ISA_VAR, level.name()),
        None => cmd.env_remove(ISA_VAR),
    };
    let out = cmd.output().expect("run the test binary again");
    let which = forced.map_or("no MULTIC_ISA", Level::name);
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "child at {which} failed:\n{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The harness prints the test's name on the same line, before the test's own output.
    let field = |key: &str| {
        let at = text.find(key).unwrap_or_else(|| panic!("no {key} from the child at {which}:\n{text}"));
        text[at + key.len()..].split_whitespace().next().unwrap_or_default().to_owned()
    };
    ChildRun { forced, digest: field("digest="), isa: field("isa=") }
}
