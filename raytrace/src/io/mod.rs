//! What comes in and goes out: the scene language and NFF readers (one [`Diagnostic`] type for
//! both), the built-in scene, and the PNG / `.npy` / stats JSON outputs, each written whole or
//! not at all.

mod builtin;
mod diagnostic;
pub mod nff;
pub mod output;
pub mod scene_lang;
pub mod spd;
pub mod text;

pub use builtin::DEFAULT_SCENE;
pub use diagnostic::Diagnostic;
