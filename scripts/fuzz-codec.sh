#!/usr/bin/env bash
# Build (default) or run the share-link decoder fuzz target.
#   scripts/fuzz-codec.sh           build only (what CI does)
#   scripts/fuzz-codec.sh run 600   fuzz for 600 s from tests/hostile_links
# `build` needs only cargo; `run` installs cargo-fuzz when missing (see
# fuzz-bvh.sh for RUSTC_BOOTSTRAP).
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ "${1:-build}" == "build" ]]; then
  # Its own folder under the target dir: the fuzz crate is its own
  # workspace (its own lock file and profiles), kept apart from the
  # sanitizer build below.
  exec cargo build --manifest-path fuzz/Cargo.toml --bin decode_link \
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
corpus=fuzz/corpus/decode_link
mkdir -p "$corpus"
# Seeds: each hostile link as text (selector byte 0 = link text).
for f in tests/hostile_links/*.link; do
  [[ -e "$f" ]] || continue
  { printf '\0'; sed -e 's/^.*#f=//' -e 's/^.*#r=//' "$f"; } > "$corpus/$(basename "$f").seed"
done
exec cargo fuzz run "${fuzz_target_args[@]}" decode_link "$corpus" -- \
  -max_total_time="$secs" -max_len=8192 -rss_limit_mb=1024
