//! A Whitted ray tracer with CSG, built to reproduce (and then beat) a 1993 paper on
//! heterogeneous SIMD + MIMD ray tracing on top of multic.
//!
//! The rooms, from the bottom up:
//! - [`math`]: the precision ([`math::Real`], f32 or f64), vectors and affine maps;
//! - [`geom`]: rays, each primitive's robust span in a file of its own, CSG span lists,
//!   polygons and bounding boxes;
//! - [`scene`]: the scene description (f64), object ids, the scene compiled to a precision,
//!   random-sphere scenes;
//! - [`aggregate`]: the one place rays reach the objects through (nearest hit, occlusion);
//! - [`trace`]: Whitted shading with shadows, reflection, refraction and adaptive depth;
//! - [`simd_phase`]: the heterogeneous technique's primary phase in multic's kernel language;
//! - [`render`]: the film and the techniques (homogeneous, heterogeneous, tiled-simd, the f64
//!   reference), one file each, and what a render measured;
//! - [`io`]: the scene language and NFF, the built-in scene, PNG / `.npy` / stats output;
//! - [`study`]: the paper's experiments and the speed-against-error report, with charts
//!   (feature `charts`).
//!
//! Every piece of the tracer is generic over the precision.
#![deny(missing_docs)]
#![forbid(unsafe_code)]

pub mod aggregate;
pub mod geom;
pub mod io;
pub mod math;
pub mod render;
pub mod scene;
pub mod simd_phase;
pub mod study;
pub mod trace;
pub mod waves;
