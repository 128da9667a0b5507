#!/usr/bin/env bash
# Installs what the tests need on a Debian or Ubuntu machine: Mesa's software Vulkan device
# (lavapipe) and the loader; Xvfb, xdotool and the X libraries winit loads, for the window tests;
# Chromium (which brings SwiftShader) for the SwiftShader tests, the Tint check and the browser
# test; Node.js and the test's npm packages; the wasm32 target and wasm-bindgen-cli for the web
# build. Safe to run again: what is there already is kept.
set -euo pipefail
cd "$(dirname "$0")/.."

sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update
$sudo apt-get install -y mesa-vulkan-drivers libvulkan1 \
    xvfb xdotool libx11-6 libx11-xcb1 libxcursor1 libxrandr2 libxi6 libxkbcommon-x11-0 \
    chromium chromium-common
command -v npm >/dev/null || $sudo apt-get install -y nodejs npm

# Dawn's Node bindings (npm `webgpu`) for the Tint check, puppeteer-core for the browser test.
npm ci --prefix tests/web --no-audit --no-fund

# The web build: the wasm target and the wasm-bindgen-cli that matches Cargo.lock.
rustup target add wasm32-unknown-unknown
wasm_bindgen_version=0.2.130
if [ "$(wasm-bindgen --version 2>/dev/null)" != "wasm-bindgen $wasm_bindgen_version" ]; then
    cargo install wasm-bindgen-cli --version "$wasm_bindgen_version"
fi
