#!/usr/bin/env bash
# Build (default) or run the share-link decoder fuzz target.
#   scripts/fuzz-codec.sh           build only (what CI does)
#   scripts/fuzz-codec.sh run 600   fuzz for 600 s from tests/hostile_links
# Needs `cargo install cargo-fuzz`; see fuzz-bvh.sh for RUSTC_BOOTSTRAP.
set -euo pipefail
cd "$(dirname "$0")/.."
# As fuzz-bvh.sh: the sanitizer build goes to a fuzz/ folder under the
# target dir when one is set (shared with the BVH target's warm build).
fuzz_target_args=()
if [[ -n "${CARGO_TARGET_DIR:-}" ]]; then
  fuzz_target_args=(--target-dir "$CARGO_TARGET_DIR/fuzz")
fi
unset CARGO_TARGET_DIR
export RUSTC_BOOTSTRAP=1
if [[ "${1:-build}" == "build" ]]; then
  # --dev as fuzz-bvh.sh's build: it only proves the target compiles, and
  # the two targets then share one sanitizer build of the crate.
  exec cargo fuzz build --dev "${fuzz_target_args[@]}" decode_link
fi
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
