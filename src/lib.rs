//! Shared helpers for the workspace's top-level examples and integration tests.
//!
//! The real code lives in the `multic`, `multic-macros` and `raytrace` crates; this package only
//! owns `examples/` and `tests/` so that they can use every crate of the workspace at once.

pub use multic;
