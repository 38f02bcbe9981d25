#!/usr/bin/env bash
# The wasm/native ratios to quote: builds the release wasm (pkg/) and the
# release CLI, then runs the browser bench page and `stylefilter bench` on
# the same files in one run (tests/e2e/bench.test.mjs prints the table).
#   scripts/bench-web.sh                  fastest of 3 cold calls per workload
#   BENCH_COLD=0 BENCH_MIN_SECS=1 scripts/bench-web.sh   warmed, repeated
# Needs ../shared/data/bandai-namco-1 and scripts/setup.sh --test.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build-web.sh
cargo build --release --bin stylefilter
export STYLEFILTER_BIN="${CARGO_TARGET_DIR:-target}/release/stylefilter"
exec node --test tests/e2e/bench.test.mjs
