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

step "setup (system packages, toolchain parts, npm)"
bash scripts/setup.sh --test --no-bindgen

step "cargo fmt --check"
cargo fmt --check

# Clippy runs inside the builds the tests need, not as builds of its own:
# clippy-driver is rustc plus the lints, so as the workspace's compiler
# wrapper it lints each of this crate's targets while compiling it, and
# dependencies compile once per profile instead of once more in check mode
# per target (measured cold: the two `cargo clippy` steps were 334 s of 1,779).
# CLIPPY_ARGS is how `cargo clippy -- -D warnings` hands its flags to the driver.
lint_env=(RUSTC_WORKSPACE_WRAPPER=clippy-driver CLIPPY_ARGS=-D__CLIPPY_HACKERY__warnings__CLIPPY_HACKERY__)
lint() { env "${lint_env[@]}" "$@"; }
# The lints must really be on: a snippet with a clippy finding and a file
# read must fail under the same driver settings, or this run proves nothing.
lint_canary() {
  local dir
  dir=$(mktemp -d)
  printf 'fn main() { let v = vec![1]; let _ = v.len() == 0; let _ = std::fs::read("x"); }\n' > "$dir/canary.rs"
  if env "${lint_env[@]}" CLIPPY_CONF_DIR=scripts/clippy_wasm clippy-driver rustc --edition 2021 --crate-type bin \
      --out-dir "$dir" "$dir/canary.rs" > "$dir/log" 2>&1; then
    echo "test.sh: clippy-driver accepted the canary: the lints are off" >&2; exit 1
  fi
  for lint_name in len_zero disallowed_methods; do
    grep -q "clippy::$lint_name" "$dir/log" || { echo "test.sh: the canary did not trip clippy::$lint_name" >&2; cat "$dir/log" >&2; exit 1; }
  done
  rm -rf "$dir"
}

step "clippy canary (the lint settings below are live)"
lint_canary

# Two lanes share the two cores: compiling one crate at a time leaves a core
# idle for long stretches (the release wasm's single codegen unit and LTO,
# each test binary's link), so the web lane (wasm-bindgen-cli, then the
# release wasm the browser suite loads) builds beside the test lane, in its
# own target dirs (one dir would make the two take turns on its lock). Its
# log is printed when it is waited for.
marks=$(mktemp -d)
web_log="$marks/web.log"
(
  step "[web lane] wasm-bindgen-cli"
  bash scripts/setup.sh --bindgen-only
  touch "$marks/bindgen"
  step "[web lane] release wasm for the browser suite"
  bash scripts/build-web.sh
  touch "$marks/web"
  step "[web lane] done"
) > "$web_log" 2>&1 &
web_pid=$!
# On any exit the lane stops too, with the compilers it started.
kill_tree() {
  local child
  for child in $(pgrep -P "$1" || true); do kill_tree "$child"; done
  kill "$1" 2>/dev/null || true
}
e2e_pid=
trap 'kill_tree "$web_pid"; [ -z "$e2e_pid" ] || kill_tree "$e2e_pid"; rm -rf "$marks"' EXIT
# Waits until the web lane left mark $1 or ended; false when it ended
# without it. (kill -0 rather than wait: callable from a subshell too.)
web_mark() {
  while [ ! -e "$marks/$1" ] && kill -0 "$web_pid" 2>/dev/null; do sleep 2; done
  [ -e "$marks/$1" ]
}
# Waits for the web lane's mark $1 (or its end), failing when it failed.
web_lane() {
  if ! web_mark "$1" || [ "$1" = end ]; then
    local status=0
    wait "$web_pid" || status=$?
    cat "$web_log"
    if [ "$status" -ne 0 ]; then echo "test.sh: the web lane failed ($status)" >&2; exit "$status"; fi
  fi
}

# Every native target (lib, its unit tests, the CLI, the suite, benches)
# compiles once here, linted, in the test profile.
step "cargo test (native, every target linted by clippy)"
cargo_log="$marks/cargo.log"
e2e_log="$marks/e2e.log"
lint cargo test --all-targets --no-run
# Tests skip nothing silently: the ones marked #[ignore] are counted here,
# and a test that needs ../shared fails under CI instead of skipping.
lint cargo test 2>&1 | tee "$cargo_log"
awk '/^test result:/ { for (i = 1; i <= NF; i++) { if ($(i + 1) ~ /^passed/) p += $i; if ($(i + 1) ~ /^ignored/) g += $i } }
     END { printf "cargo test: %d passed, %d ignored (#[ignore]: run with --ignored)\n", p, g }' "$cargo_log"

# The browser suite starts as soon as what it loads exists (the release
# wasm from the web lane, the CLI this step built) and runs beside the
# remaining builds and the wasm tests: it spends much of its time waiting on
# pages, Workers and animation frames (about a quarter of two cores idle,
# measured), so the builds fill those gaps instead of running after it. Its
# log is printed when it is waited for, at the end.
e2e_status="$marks/e2e.status"
(
  # The web lane is not this subshell's child: waited for by its mark.
  if ! web_mark web; then echo "the web lane failed: no browser suite" > "$e2e_log"; echo 1 > "$e2e_status"; exit 0; fi
  step "[e2e lane] end-to-end browser suite (node --test, WebGL2 and WebGPU)"
  status=0
  # The test files by name: node's directory scan would also walk a
  # crashed run's leftover browser profiles in tests/e2e/.profiles.
  node --test --test-concurrency=1 tests/e2e/*.test.mjs > "$e2e_log" 2>&1 || status=$?
  echo "$status" > "$e2e_status"
  step "[e2e lane] done"
) > "$marks/e2e-lane.log" 2>&1 &
e2e_pid=$!

# Plain builds: they prove the targets compile and link against the current
# API (and lint them); the sanitizer builds that fuzzing needs are the
# scripts' `run` mode, which installs cargo-fuzz when it is missing.
step "build the fuzz targets (BVH parser, link decoder)"
lint bash scripts/fuzz-bvh.sh build
lint bash scripts/fuzz-codec.sh build

# The wasm build of the library (core + web) and its browser tests, linted
# with the disallowed-methods list that keeps fs, threads and Instant out of
# the core. It compiles before it needs the web lane's test runner.
step "wasm-bindgen-test (headless Chromium: page and dedicated worker; linted, disallowed methods)"
wasm_test=(lint env CLIPPY_CONF_DIR=scripts/clippy_wasm cargo test --target wasm32-unknown-unknown --test web_page --test web_worker)
"${wasm_test[@]}" --no-run
web_lane bindgen
"${wasm_test[@]}"

step "wait for the web lane and the end-to-end browser suite"
web_lane end
wait "$e2e_pid" || true
cat "$marks/e2e-lane.log" "$e2e_log"
status=$(cat "$e2e_status" 2>/dev/null || echo 1)
passed=$(awk '/^# pass / { print $3 }' "$e2e_log")
failed=$(awk '/^# fail / { print $3 }' "$e2e_log")
skipped=$(awk '/^# skipped / { print $3 }' "$e2e_log")
echo "e2e: ${passed:-0} passed, ${failed:-?} failed, ${skipped:-?} skipped (total ${SECONDS}s)"
exit "$status"
