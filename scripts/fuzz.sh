#!/usr/bin/env bash
# Coverage-guided fuzzing of both scene parsers and a tiny render (cargo-fuzz, nightly):
#   scripts/fuzz.sh [SECONDS per target, default 300]
# The corpora start from the seeds of fuzz/src/lib.rs (deep and wide nesting, long tokens, odd
# encodings, the shipped scenes), written by the stable test that also runs them. A crash,
# a stack overflow, an input slower than 10 s or one over 4 GB of memory stops the run with the
# input saved under fuzz/artifacts/.
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-300}
if ! cargo +nightly fuzz --version >/dev/null 2>&1; then
    echo "skipped: needs the nightly toolchain and cargo-fuzz (cargo install cargo-fuzz)"
    exit 0
fi
corpus=$PWD/fuzz/corpus
FUZZ_SEEDS_OUT=$corpus cargo test -q -p raytrace --test fuzz_seeds
# cargo-fuzz's own RUSTFLAGS replace the workspace's `-C target-cpu=native`, which would make
# multic's dispatching backend (three copies of every kernel: minutes more to compile under
# the fuzzer's instrumentation). The fuzz targets are the parsers and a tiny render, whatever
# the lanes: keep `wide`'s baseline backend (cargo-fuzz appends RUSTFLAGS to its own).
export RUSTFLAGS="${RUSTFLAGS:-} --cfg multic_lanes=\"wide\""
for target in scene_lang nff; do
    echo "== $target for $secs s"
    cargo +nightly fuzz run --fuzz-dir fuzz "$target" "$corpus/$target" -- \
        -max_total_time="$secs" -max_len=65536 -timeout=10 -rss_limit_mb=4096 -print_final_stats=1
done
