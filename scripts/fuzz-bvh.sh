#!/usr/bin/env bash
# Build (default) or run the BVH parser fuzz target.
#   scripts/fuzz-bvh.sh           build only (what CI does)
#   scripts/fuzz-bvh.sh run 600   fuzz for 600 s from fuzz/seeds + tests/malformed
# Needs `cargo install cargo-fuzz`. Only a stable toolchain exists here, so
# RUSTC_BOOTSTRAP=1 unlocks the -Z sanitizer flags cargo-fuzz passes.
set -euo pipefail
cd "$(dirname "$0")/.."
# The fuzz build uses sanitizer flags: keep it out of the main target dir,
# in a fuzz/ folder under it when one is set (CI's cache stays warm), else
# cargo-fuzz's own fuzz/target.
fuzz_target_args=()
if [[ -n "${CARGO_TARGET_DIR:-}" ]]; then
  fuzz_target_args=(--target-dir "$CARGO_TARGET_DIR/fuzz")
fi
unset CARGO_TARGET_DIR
export RUSTC_BOOTSTRAP=1
if [[ "${1:-build}" == "build" ]]; then
  # CI only proves the target compiles against the current API: --dev skips
  # optimisation (much less to compile); fuzzing itself uses the run mode.
  exec cargo fuzz build --dev "${fuzz_target_args[@]}" parse_bvh
fi
secs="${2:-600}"
corpus=fuzz/corpus/parse_bvh
mkdir -p "$corpus"
cp fuzz/seeds/*.bvh tests/malformed/*.bvh "$corpus/"
exec cargo fuzz run "${fuzz_target_args[@]}" parse_bvh "$corpus" -- \
  -max_total_time="$secs" -max_len=16384 -rss_limit_mb=1024
