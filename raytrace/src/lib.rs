//! A Whitted ray tracer with CSG, built to reproduce (and then beat) a 1993 paper on
//! heterogeneous SIMD + MIMD ray tracing on top of multic.
//!
//! Robust primitives and CSG span lists ([`geom`], [`csg`]); Whitted shading with shadows,
//! reflection, refraction and adaptive depth ([`trace`]); scenes in a CSG language and NFF
//! ([`lang`], [`nff`]), a built-in scene and random-sphere scenes ([`scene`], [`random`]); the
//! paper's homogeneous and heterogeneous techniques, tiled-simd and an f64 reference
//! ([`render`]), the heterogeneous technique's SIMD phase in multic's kernel language
//! ([`simd`]); the paper's experiments with their report and charts ([`experiment`],
//! [`chart`]); PNG / .npy / stats output ([`output`]). Every piece of the tracer is generic over
//! the precision ([`math::Real`]). The SIMD phase handles spheres-only scenes so far.
#![deny(missing_docs)]

pub mod accuracy;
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
