//! The fuzz targets' bodies (fuzz/src/lib.rs) over their seeds on the stable toolchain: deep
//! and wide nesting, long tokens, odd encodings and the shipped scenes neither crash nor overflow
//! the stack, and each gets as far as it should (refused, or parsed and rendered). With
//! `FUZZ_SEEDS_OUT=DIR` the seeds up to 64 KB are also written to `DIR/scene_lang/` and
//! `DIR/nff/`, the corpora `scripts/fuzz.sh` starts from.

#[path = "../../fuzz/src/lib.rs"]
mod fuzz_body;

use fuzz_body::Format;

#[test]
fn every_fuzz_seed_runs_clean() {
    let out = std::env::var_os("FUZZ_SEEDS_OUT").map(std::path::PathBuf::from);
    for (name, format, bytes, want) in fuzz_body::seeds() {
        let start = std::time::Instant::now();
        let got = match format {
            Format::SceneLang => fuzz_body::scene_lang(&bytes),
            Format::Nff => fuzz_body::nff(&bytes),
        };
        eprintln!("{name}: {} bytes, {got:?} in {:.1} ms", bytes.len(), start.elapsed().as_secs_f64() * 1e3);
        assert_eq!(got, want, "{name}");
        if let Some(dir) = &out
            && bytes.len() <= 1 << 16
        {
            let dir = dir.join(if format == Format::SceneLang { "scene_lang" } else { "nff" });
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(dir.join(name), &bytes).unwrap();
        }
    }
}
