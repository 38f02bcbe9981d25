#!/usr/bin/env bash
# Release wasm (simd128 comes from .cargo/config.toml) + wasm-bindgen into pkg/.
# Assumes scripts/setup.sh has run (serve.sh and test.sh run it first).
set -euo pipefail
cd "$(dirname "$0")/.."
target_dir="${CARGO_TARGET_DIR:-target}"
cargo build --release --lib --target wasm32-unknown-unknown
wasm-bindgen --target web --out-dir pkg --no-typescript \
  "$target_dir/wasm32-unknown-unknown/release/stylefilter.wasm"
echo "build-web: pkg/stylefilter_bg.wasm $(wc -c < pkg/stylefilter_bg.wasm) bytes"
