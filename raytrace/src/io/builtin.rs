//! The built-in scene, `raytrace/scenes/default.csg`, compiled into the crate.

use crate::scene::Scene;

/// The built-in scene's source.
pub const DEFAULT_SCENE: &str = include_str!("../../scenes/default.csg");

impl Scene {
    /// The built-in scene, `raytrace/scenes/default.csg`: a floor, a mirror sphere, a glass
    /// sphere, a CSG piece (a box with a spherical bite, rounded by a sphere), a pair of united
    /// spheres, a tilted cylinder and a cone, under two lights that cast shadows. It shows every
    /// feature the tracer has.
    pub fn default_scene() -> Scene {
        // The file is part of the crate and parsed by a test, so this cannot fail at run time.
        super::scene_lang::parse(DEFAULT_SCENE).expect("the built-in scene parses")
    }
}
