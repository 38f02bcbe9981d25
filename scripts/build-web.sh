#!/usr/bin/env bash
# Release wasm (simd128 comes from .cargo/config.toml) + wasm-bindgen into pkg/,
# then wasm-opt -O3 (npm binaryen, a devDependency: Debian's is too old for
# this binary's features). Prints raw and gzip sizes before and after.
# Assumes scripts/setup.sh has run (serve.sh and test.sh run it first).
# WASM_OPT=0 skips the wasm-opt pass (for a quick look at the raw output).
set -euo pipefail
cd "$(dirname "$0")/.."
target_dir="${CARGO_TARGET_DIR:-target}"
cargo build --release --lib --target wasm32-unknown-unknown
wasm-bindgen --target web --out-dir pkg --no-typescript \
  "$target_dir/wasm32-unknown-unknown/release/stylefilter.wasm"
wasm=pkg/stylefilter_bg.wasm
sizes() { echo "$(wc -c < "$1") bytes raw, $(gzip -9 -c "$1" | wc -c) bytes gzip -9"; }
echo "build-web: $wasm before wasm-opt: $(sizes "$wasm")"
if [ "${WASM_OPT:-1}" != 0 ]; then
  # The features rustc enables for wasm32 by default plus simd128; wasm-opt
  # refuses (or miscompiles) instructions of features not enabled here.
  ./node_modules/.bin/wasm-opt -O3 \
    --enable-simd --enable-bulk-memory --enable-nontrapping-float-to-int \
    --enable-sign-ext --enable-mutable-globals --enable-multivalue \
    --enable-reference-types \
    "$wasm" -o "$wasm.opt"
  mv "$wasm.opt" "$wasm"
  echo "build-web: $wasm after wasm-opt -O3: $(sizes "$wasm")"
fi
