#!/usr/bin/env bash
# Release wasm (simd128 comes from .cargo/config.toml) + wasm-bindgen into pkg/,
# without the name section: measured, that alone takes gzip from 1.26 MB to
# 1.11 MB, while wasm-opt -O3 reached 1.11 MB too at minutes of CPU. WASM_OPT=1
# adds the -O3 pass (npm binaryen, a devDependency: Debian's is too old for
# this binary's features). Prints raw and gzip sizes.
# Size now comes from Cargo.toml's per-package opt-level "z" for the GPU
# stack (gzip 1,388,273 -> 1,174,349 B); wasm-opt -Oz on top was measured
# worse: 3,009,674 B raw but 1,197,734 B gzip, after 8.5 min of wall time.
# The shader as naga IR (src/render/shader.rs, wgpu feature naga-ir, not
# wgsl) drops naga's WGSL front end: gzip 1,209,899 -> 1,140,153 B; the
# filter file read through from_str like every other JSON read: 1,136,426 B.
# Where the bytes go: node scripts/wasm-breakdown.mjs (reads the cargo
# output, which still has its name section) [--depth 3] [--grep TEXT].
# Assumes scripts/setup.sh has run (serve.sh and test.sh run it first).
set -euo pipefail
cd "$(dirname "$0")/.."
# Its own target dir (web/ under the usual one): scripts/test.sh builds it
# beside the native and wasm tests, and one target dir would make the two
# cargo runs take turns on its lock.
target_dir="${CARGO_TARGET_DIR:-target}/web"
cargo build --release --lib --target wasm32-unknown-unknown --target-dir "$target_dir"
wasm-bindgen --target web --out-dir pkg --no-typescript --remove-name-section \
  "$target_dir/wasm32-unknown-unknown/release/stylefilter.wasm"
wasm=pkg/stylefilter_bg.wasm
sizes() { echo "$(wc -c < "$1") bytes raw, $(gzip -9 -c "$1" | wc -c) bytes gzip -9"; }
echo "build-web: $wasm from wasm-bindgen: $(sizes "$wasm")"
if [ "${WASM_OPT:-0}" = 1 ]; then
  # The features rustc enables for wasm32 by default plus simd128; wasm-opt
  # refuses (or miscompiles) instructions of features not enabled here.
  opt_start=$SECONDS
  ./node_modules/.bin/wasm-opt -O3 \
    --enable-simd --enable-bulk-memory --enable-nontrapping-float-to-int \
    --enable-sign-ext --enable-mutable-globals --enable-multivalue \
    --enable-reference-types \
    "$wasm" -o "$wasm.opt"
  mv "$wasm.opt" "$wasm"
  echo "build-web: $wasm after wasm-opt -O3 ($((SECONDS - opt_start)) s): $(sizes "$wasm")"
fi
# pkg/protocol.js (the message kinds, from the wasm) and index.html's
# modulepreload list (from the import graph): generated, never kept by hand.
node scripts/web-gen.mjs
