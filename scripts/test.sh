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
bash scripts/setup.sh

step "cargo fmt --check"
cargo fmt --check

step "clippy (native, all targets)"
cargo clippy --all-targets -- -D warnings

# The wasm run builds the library (core + web) and the browser tests with the
# disallowed-methods list that keeps fs, threads and Instant out of the core.
step "clippy (wasm32, disallowed methods)"
CLIPPY_CONF_DIR=scripts/clippy_wasm cargo clippy --target wasm32-unknown-unknown \
  --lib --test web_page --test web_worker -- -D warnings

step "cargo test (native)"
cargo test

step "wasm-bindgen-test (headless Chromium: page and dedicated worker)"
cargo test --target wasm32-unknown-unknown --test web_page --test web_worker

# cargo-fuzz passes nightly -Z flags; fuzz-bvh.sh sets RUSTC_BOOTSTRAP=1 so
# the stable toolchain accepts them.
step "build the BVH fuzz target (cargo fuzz build --dev)"
bash scripts/fuzz-bvh.sh build

step "build the release wasm for the browser suite"
bash scripts/build-web.sh

# tests/e2e/bench.test.mjs compares the browser's figures with this binary's.
step "build the release CLI for the wasm/native bench ratios"
cargo build --release --bin stylefilter

step "end-to-end browser suite (node --test, WebGL2 and WebGPU)"
log=$(mktemp)
trap 'rm -f "$log"' EXIT
status=0
# The test files by name: node's directory scan would also walk a
# crashed run's leftover browser profiles in tests/e2e/.profiles.
node --test --test-concurrency=1 tests/e2e/*.test.mjs 2>&1 | tee "$log" || status=$?
passed=$(awk '/^# pass / { print $3 }' "$log")
failed=$(awk '/^# fail / { print $3 }' "$log")
echo "e2e: ${passed:-0} passed, ${failed:-?} failed (total ${SECONDS}s)"
exit "$status"
