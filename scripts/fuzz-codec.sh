#!/usr/bin/env bash
# Build (default) or run the share-link decoder fuzz target.
#   scripts/fuzz-codec.sh           build only
#   scripts/fuzz-codec.sh run 600   fuzz for 600 s from tests/hostile_links
# Needs `cargo install cargo-fuzz`; see fuzz-bvh.sh for RUSTC_BOOTSTRAP.
set -euo pipefail
cd "$(dirname "$0")/.."
unset CARGO_TARGET_DIR
export RUSTC_BOOTSTRAP=1
if [[ "${1:-build}" == "build" ]]; then
  exec cargo fuzz build decode_link
fi
secs="${2:-600}"
corpus=fuzz/corpus/decode_link
mkdir -p "$corpus"
# Seeds: each hostile link as text (selector byte 0 = link text).
for f in tests/hostile_links/*.link; do
  [[ -e "$f" ]] || continue
  { printf '\0'; sed -e 's/^.*#f=//' -e 's/^.*#r=//' "$f"; } > "$corpus/$(basename "$f").seed"
done
exec cargo fuzz run decode_link "$corpus" -- \
  -max_total_time="$secs" -max_len=8192 -rss_limit_mb=1024
