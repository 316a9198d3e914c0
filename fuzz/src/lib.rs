//! The fuzz targets' bodies and their seeds, shared by the cargo-fuzz targets (nightly) and by
//! the stable test that runs every seed (`raytrace/tests/fuzz_seeds.rs` includes this file).
//! A body returns normally for every input, saying how far it got: an error is an answer; a
//! panic, an abort, a stack overflow or a hang is the bug the fuzzer looks for.

use raytrace::render::{Options, Precision, Secondary, Technique, render};
use raytrace::scene::Scene;
use raytrace::trace::Limits;

/// How far an input got.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Not text (refused with a position).
    NotText,
    /// Refused by the parser or the scene's checks, with diagnostics.
    Refused,
    /// Parsed and rendered.
    Rendered,
}

/// Scene-language bytes: decoded, parsed, and rendered tiny when they make a valid scene.
pub fn scene_lang(data: &[u8]) -> Outcome {
    let Ok(text) = raytrace::io::text::decode(data) else { return Outcome::NotText };
    match raytrace::io::scene_lang::parse(&text) {
        Ok(scene) => render_tiny(scene, data.len()),
        Err(_) => Outcome::Refused,
    }
}

/// NFF bytes: decoded, parsed (warnings and all), and rendered tiny when they make a valid scene.
pub fn nff(data: &[u8]) -> Outcome {
    let Ok(text) = raytrace::io::text::decode(data) else { return Outcome::NotText };
    match raytrace::io::nff::parse_with_warnings(&text) {
        Ok((scene, _warnings)) => render_tiny(scene, data.len()),
        Err(_) => Outcome::Refused,
    }
}

/// The scene at most 6 x 4 pixels on one thread, to depth 3, with the technique, precision and
/// secondary-ray path picked by `salt` (so the fuzzer reaches each).
fn render_tiny(mut scene: Scene, salt: usize) -> Outcome {
    scene.camera.width = scene.camera.width.clamp(1, 6);
    scene.camera.height = scene.camera.height.clamp(1, 4);
    if !scene.validate().is_empty() {
        return Outcome::Refused;
    }
    let technique =
        [Technique::Homogeneous, Technique::Heterogeneous, Technique::TiledSimd, Technique::Reference]
            [salt % 4];
    let opts = Options {
        technique,
        precision: if salt & 4 == 0 { Precision::F32 } else { Precision::F64 },
        secondary: if salt & 8 == 0 { Secondary::Lanes } else { Secondary::Scalar },
        tile: 1 + salt / 16 % 4,
        threads: Some(1),
        limits: Limits { max_depth: 3, ..Limits::default() },
        ..Options::default()
    };
    let _ = scene.beyond_f32();
    if let Err(e) = render(&scene, &opts) {
        panic!("a valid scene failed to render: {e}");
    }
    Outcome::Rendered
}

/// Which parser a seed is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// The scene language (`.csg`).
    SceneLang,
    /// NFF.
    Nff,
}

/// The seeds: the shipped scenes, and the shapes that broke or might break a parser (deep
/// nesting, very wide unions, long tokens, odd encodings and line ends), each named, with how
/// far it must get.
pub fn seeds() -> Vec<(&'static str, Format, Vec<u8>, Outcome)> {
    let head = "camera { eye 0 0 30 look_at 0 0 0 up 0 1 0 fov 40 resolution 6 4 }\n\
                light { position 5 5 30 colour 1 1 1 }\nmaterial m { colour 1 1 1 diffuse 1 reflection 0.5 }\n";
    let sphere = |i: usize| format!("sphere {{ centre {} {} 0 radius 0.3 }}", i % 100, i / 100);
    let nested = |op: &str, depth: usize| {
        let mut s = sphere(0);
        for i in 0..depth {
            s = format!("{op} {{ {s} {} }}", sphere(i + 1));
        }
        format!("{head}object m {{ {s} }}\n")
    };
    let open_only = |depth: usize| format!("{head}object m {{ {} sphere {{", "union { ".repeat(depth));
    let wide =
        |n: usize| format!("{head}object m {{ union {{ {} }} }}\n", (0..n).map(sphere).collect::<String>());
    let nff_head = "v\nfrom 0 0 30\nat 0 0 0\nup 0 1 0\nangle 40\nhither 1\nresolution 6 4\nl 5 5 30\n\
                    f 1 1 1 1 0.5 10 0 1\n";
    vec![
        ("default", Format::SceneLang, include_bytes!("../../raytrace/scenes/default.csg").to_vec(), Outcome::Rendered),
        ("sample", Format::Nff, include_bytes!("../../raytrace/scenes/sample.nff").to_vec(), Outcome::Rendered),
        ("union-300-deep", Format::SceneLang, nested("union", 300).into_bytes(), Outcome::Refused),
        ("difference-1000-deep", Format::SceneLang, nested("difference", 1000).into_bytes(), Outcome::Refused),
        ("union-190-deep", Format::SceneLang, nested("union", 190).into_bytes(), Outcome::Rendered),
        ("intersection-250-deep", Format::SceneLang, nested("intersection", 250).into_bytes(), Outcome::Refused),
        ("open-braces-20000", Format::SceneLang, open_only(20_000).into_bytes(), Outcome::Refused),
        ("union-8000-wide", Format::SceneLang, wide(8000).into_bytes(), Outcome::Rendered),
        ("union-100000-wide", Format::SceneLang, wide(100_000).into_bytes(), Outcome::Rendered),
        ("long-token", Format::SceneLang, format!("{head}object m {{ {} }}", "x".repeat(1 << 20)).into_bytes(), Outcome::Refused),
        ("long-number", Format::SceneLang, format!("{head}ambient {} 0 0", "9".repeat(100_000)).into_bytes(), Outcome::Refused),
        ("bom-crlf", Format::SceneLang, format!("\u{feff}{}", head.replace('\n', "\r\n")).into_bytes(), Outcome::Rendered),
        ("lone-cr", Format::SceneLang, head.replace('\n', "\r").into_bytes(), Outcome::Rendered),
        ("latin-1", Format::SceneLang, [head.as_bytes(), b"# caf\xe9\n"].concat(), Outcome::NotText),
        ("nff-spheres", Format::Nff, format!("{nff_head}{}", (0..2000).map(|i| format!("s {} {} 0 0.3\n", i % 50, i / 50)).collect::<String>()).into_bytes(), Outcome::Rendered),
        ("nff-polygons", Format::Nff, format!("{nff_head}p 3 0 0 0 1 0 0 0 1 0\np 3 0 0 0 0 0 0 0 0 0\np 4 0 0 0 1 1 0 1 0 0 0 1 0\npp 3 0 0 0 0 0 1 1 0 0 0 0 1 0 1 0 0 0 1\nc 0 0 0 1 0 2 0 0.5\n").into_bytes(), Outcome::Rendered),
        ("nff-huge", Format::Nff, format!("{nff_head}s 0 0 0 1e300\np 3 1e200 0 0 0 1e200 0 0 0 1e200\n").into_bytes(), Outcome::Rendered),
        ("nff-broken-v", Format::Nff, b"v\nfrom 0 0 x\nat 0 0 0\nf 1 1 1 1 0 0 0 1\ns 0 0 0 1\n".to_vec(), Outcome::Refused),
    ]
}
