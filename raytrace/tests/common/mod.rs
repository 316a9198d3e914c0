//! Scenes more than one test file renders.

use raytrace::scene::Scene;

/// The built-in scene and a chain of unions one primitive longer than the lanes take
/// (`simd::MAX_LEAVES`), which the SIMD phase bounds and defers.
pub fn with_deferred_tree() -> Scene {
    let mut chain = String::from("sphere { centre -1.5 0.4 0.5 radius 0.35 }");
    for i in 1..=raytrace::simd_phase::MAX_LEAVES {
        chain =
            format!("union {{ {chain} sphere {{ centre {} 0.4 0.5 radius 0.35 }} }}", -1.5 + 0.2 * i as f64);
    }
    let src = format!("{}\nobject gold {{ {chain} }}\n", raytrace::io::DEFAULT_SCENE);
    raytrace::io::scene_lang::parse(&src).unwrap()
}
