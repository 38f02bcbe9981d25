#!/usr/bin/env bash
# Build (default) or run the BVH parser fuzz target.
#   scripts/fuzz-bvh.sh           build only (what CI does)
#   scripts/fuzz-bvh.sh run 600   fuzz for 600 s from fuzz/seeds + tests/malformed
# `build` is a plain cargo build (no cargo-fuzz, no sanitizer): it proves the
# target compiles and links against the current API. `run` installs
# cargo-fuzz when missing; only a stable toolchain exists here, so
# RUSTC_BOOTSTRAP=1 unlocks the -Z sanitizer flags cargo-fuzz passes.
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ "${1:-build}" == "build" ]]; then
  # Its own folder under the target dir: the fuzz crate is its own
  # workspace (its own lock file and profiles), kept apart from the
  # sanitizer build below.
  exec cargo build --manifest-path fuzz/Cargo.toml --bin parse_bvh \
    --target-dir "${CARGO_TARGET_DIR:-fuzz/target}/fuzz-build"
fi
cargo fuzz --version >/dev/null 2>&1 || cargo install cargo-fuzz
# The sanitizer build (cargo fuzz run) stays out of the main target dir, in
# a fuzz/ folder under it when one is set, else cargo-fuzz's own fuzz/target.
fuzz_target_args=()
if [[ -n "${CARGO_TARGET_DIR:-}" ]]; then
  fuzz_target_args=(--target-dir "$CARGO_TARGET_DIR/fuzz")
fi
unset CARGO_TARGET_DIR
export RUSTC_BOOTSTRAP=1
secs="${2:-600}"
corpus=fuzz/corpus/parse_bvh
mkdir -p "$corpus"
cp fuzz/seeds/*.bvh tests/malformed/*.bvh "$corpus/"
exec cargo fuzz run "${fuzz_target_args[@]}" parse_bvh "$corpus" -- \
  -max_total_time="$secs" -max_len=16384 -rss_limit_mb=1024
