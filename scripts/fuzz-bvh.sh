#!/usr/bin/env bash
# Build (default) or run the BVH parser fuzz target.
#   scripts/fuzz-bvh.sh           build only (what CI does)
#   scripts/fuzz-bvh.sh run 600   fuzz for 600 s from fuzz/seeds + tests/malformed
# Needs `cargo install cargo-fuzz`. Only a stable toolchain exists here, so
# RUSTC_BOOTSTRAP=1 unlocks the -Z sanitizer flags cargo-fuzz passes.
set -euo pipefail
cd "$(dirname "$0")/.."
# The fuzz build uses sanitizer flags: keep it out of a shared target dir.
unset CARGO_TARGET_DIR
export RUSTC_BOOTSTRAP=1
if [[ "${1:-build}" == "build" ]]; then
  exec cargo fuzz build parse_bvh
fi
secs="${2:-600}"
corpus=fuzz/corpus/parse_bvh
mkdir -p "$corpus"
cp fuzz/seeds/*.bvh tests/malformed/*.bvh "$corpus/"
exec cargo fuzz run parse_bvh "$corpus" -- \
  -max_total_time="$secs" -max_len=16384 -rss_limit_mb=1024
