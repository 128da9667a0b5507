#!/usr/bin/env bash
# Builds the page's wasm module into examples/web/pkg (needs the wasm32-unknown-unknown target
# and wasm-bindgen-cli of the version Cargo.lock names).
set -euo pipefail
cd "$(dirname "$0")"
cargo build --release --target wasm32-unknown-unknown
wasm-bindgen --target web --no-typescript --out-dir pkg \
    "${CARGO_TARGET_DIR:-target}/wasm32-unknown-unknown/release/tilelight_web.wasm"
echo "built examples/web/pkg; serve it with: python3 -m http.server -d examples/web 8000"
