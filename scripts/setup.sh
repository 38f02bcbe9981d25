#!/usr/bin/env bash
# Installs what building and serving the app need, and with `--test` what
# the tests need too (Chromium and ChromeDriver, clippy and rustfmt); safe
# to rerun (each step checks first). Debian/Ubuntu with
# rustup and apt; run as root or with sudo.
#   scripts/setup.sh          for scripts/serve.sh
#   scripts/setup.sh --test   for scripts/test.sh
# scripts/test.sh splits it: `--test --no-bindgen` first, then
# `--bindgen-only` (minutes of compiling) beside the native tests.
set -euo pipefail
cd "$(dirname "$0")/.."
for_tests=false
bindgen=true
others=true
for arg in "$@"; do
  case "$arg" in
    --test) for_tests=true ;;
    --no-bindgen) bindgen=false ;;
    --bindgen-only) others=false ;;
    *) echo "setup: unknown option $arg" >&2; exit 2 ;;
  esac
done

# The CLI must match the wasm-bindgen crate exactly; Cargo.lock is the truth.
want_bindgen=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)

# `--locked` first (reproducible); when the registry no longer holds a locked
# dependency (wasm-bindgen-cli 0.2.130's webpki-roots 1.0.11 went), resolve
# afresh rather than leave the machine without the tool. Never in the
# project's target dir: a build there would wait on the lock of the tests
# compiling beside it.
install_crate() {
  env -u CARGO_TARGET_DIR cargo install --locked "$@" \
    || { echo "setup: --locked failed; resolving $1 afresh"; env -u CARGO_TARGET_DIR cargo install "$@"; }
}

install_bindgen() {
  local have
  have=$( (wasm-bindgen --version 2>/dev/null || true) | awk '{print $2}')
  if [ "$have" != "$want_bindgen" ]; then
    echo "setup: wasm-bindgen-cli $want_bindgen (found '${have:-none}')"
    # No default features: they add a TLS stack (rustls, ring) only for
    # downloading a WebDriver, and the tests use the system's chromedriver.
    install_crate wasm-bindgen-cli --version "$want_bindgen" --no-default-features
  fi
}

if ! $others; then
  install_bindgen
  echo "setup: ok (wasm-bindgen $want_bindgen)"
  exit 0
fi

as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

apt_missing=()
if $for_tests; then
  command -v chromium >/dev/null 2>&1 || apt_missing+=(chromium)
  command -v chromedriver >/dev/null 2>&1 || apt_missing+=(chromium-driver)
  # The CLI's answer store links the system SQLite (compiling the bundled
  # amalgamation was the slowest build step of a cold test run: 54 s).
  [ -e /usr/include/sqlite3.h ] || apt_missing+=(libsqlite3-dev)
  command -v pkg-config >/dev/null 2>&1 || apt_missing+=(pkg-config)
fi
command -v node >/dev/null 2>&1 || apt_missing+=(nodejs)
command -v npm >/dev/null 2>&1 || apt_missing+=(npm)
if [ "${#apt_missing[@]}" -gt 0 ]; then
  echo "setup: apt-get install ${apt_missing[*]}"
  as_root apt-get update -qq
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${apt_missing[@]}"
fi

if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
  rustup target add wasm32-unknown-unknown
fi
if $for_tests; then
  for component in rustfmt clippy; do
    if ! rustup component list --installed | grep -q "^$component"; then
      rustup component add "$component"
    fi
  done
fi

$bindgen && install_bindgen

# npm ci only when node_modules is missing or older than the lock file.
if [ ! -f node_modules/.package-lock.json ] || [ package-lock.json -nt node_modules/.package-lock.json ]; then
  npm ci --no-audit --no-fund
fi
echo "setup: ok ($($bindgen && echo "wasm-bindgen $want_bindgen, ")node $(node --version)$($for_tests && echo ", $(chromium --version 2>/dev/null | head -1)"))"
