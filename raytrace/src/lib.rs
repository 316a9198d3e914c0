//! A Whitted ray tracer with CSG, built to reproduce (and then beat) a 1993 paper on
//! heterogeneous SIMD + MIMD ray tracing on top of multic.
//!
//! Written so far: robust primitives and CSG span lists ([`geom`], [`csg`]), Whitted shading
//! with shadows, reflection, refraction and adaptive depth ([`trace`]), a built-in scene
//! ([`scene`]), the paper's homogeneous technique and an f64 reference ([`render`]), and PNG /
//! stats output ([`output`]). Every piece is generic over the precision ([`math::Real`]).
//! Still to come: the scene language and NFF, the SIMD phase in multic's kernel language, and the
//! experiments.
#![deny(missing_docs)]

pub mod chart;
pub mod csg;
pub mod experiment;
pub mod geom;
pub mod lang;
pub mod math;
pub mod nff;
pub mod output;
pub mod random;
pub mod render;
pub mod scene;
pub mod simd;
pub mod trace;
