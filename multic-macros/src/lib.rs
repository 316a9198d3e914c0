//! Procedural macros for multic's MultiC-like kernel language.
//!
//! The kernel language itself is not written yet (see the project's issues); this crate exists so
//! that the workspace has its final shape and `multic` can re-export the macros once they land.
