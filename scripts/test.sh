#!/usr/bin/env bash
# Every test, in order, stopping at the first failure. Run from a fresh clone:
# it installs what it needs (scripts/setup.sh) and builds what it tests.
set -euo pipefail
cd "$(dirname "$0")/.."
export CHROMEDRIVER="${CHROMEDRIVER:-/usr/bin/chromedriver}"

# CI runs in a fresh clone on a machine of this kind, which keeps files
# between runs: a build cache outside the clone makes repeat runs warm. A new
# machine still builds everything from scratch here (the cold time).
if [ "${CI:-}" = true ] && [ -z "${CARGO_TARGET_DIR:-}" ]; then
  export CARGO_TARGET_DIR="$HOME/.cache/stylefilter/target"
fi

# Each step header shows the seconds the whole run has taken so far.
step() { printf '\n== [%4ds] %s\n' "$SECONDS" "$*"; }

step setup
bash scripts/setup.sh --test

step "cargo fmt --check"
cargo fmt --check

step "clippy (native, all targets)"
cargo clippy --all-targets -- -D warnings

# The wasm run builds the library (core + web) and the browser tests with the
# disallowed-methods list that keeps fs, threads and Instant out of the core.
step "clippy (wasm32, disallowed methods)"
CLIPPY_CONF_DIR=scripts/clippy_wasm cargo clippy --target wasm32-unknown-unknown \
  --lib --test web_page --test web_worker -- -D warnings

# Tests skip nothing silently: the ones marked #[ignore] are counted here,
# and a test that needs ../shared fails under CI instead of skipping.
step "cargo test (native)"
cargo_log=$(mktemp)
e2e_log=$(mktemp)
trap 'rm -f "$cargo_log" "$e2e_log"' EXIT
cargo test 2>&1 | tee "$cargo_log"
awk '/^test result:/ { for (i = 1; i <= NF; i++) { if ($(i + 1) ~ /^passed/) p += $i; if ($(i + 1) ~ /^ignored/) g += $i } }
     END { printf "cargo test: %d passed, %d ignored (#[ignore]: run with --ignored)\n", p, g }' "$cargo_log"

step "wasm-bindgen-test (headless Chromium: page and dedicated worker)"
cargo test --target wasm32-unknown-unknown --test web_page --test web_worker

# cargo-fuzz passes nightly -Z flags; fuzz-bvh.sh sets RUSTC_BOOTSTRAP=1 so
# the stable toolchain accepts them.
step "build the fuzz targets (BVH parser, link decoder)"
bash scripts/fuzz-bvh.sh build
bash scripts/fuzz-codec.sh build

step "build the release wasm for the browser suite"
bash scripts/build-web.sh

# tests/e2e/bench.test.mjs compares the browser's figures with this binary's.
step "build the release CLI for the wasm/native bench ratios"
cargo build --release --bin stylefilter

step "end-to-end browser suite (node --test, WebGL2 and WebGPU)"
log=$e2e_log
status=0
# The test files by name: node's directory scan would also walk a
# crashed run's leftover browser profiles in tests/e2e/.profiles.
node --test --test-concurrency=1 tests/e2e/*.test.mjs 2>&1 | tee "$log" || status=$?
passed=$(awk '/^# pass / { print $3 }' "$log")
failed=$(awk '/^# fail / { print $3 }' "$log")
skipped=$(awk '/^# skipped / { print $3 }' "$log")
echo "e2e: ${passed:-0} passed, ${failed:-?} failed, ${skipped:-?} skipped (total ${SECONDS}s)"
exit "$status"
