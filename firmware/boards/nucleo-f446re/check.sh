#!/usr/bin/env bash
# CI's cross-compile check of the Nucleo-F446RE board port: build it for its Cortex-M4F target
# when that target's standard library is installed, else say so and pass.
set -euo pipefail
cd "$(dirname "$0")"

target=thumbv7em-none-eabihf
if command -v rustup >/dev/null 2>&1 && rustup target list --installed 2>/dev/null | grep -qx "$target"; then
    echo "nucleo-f446re: cargo build --release --locked (target $target)"
    cargo build --release --locked
else
    echo "nucleo-f446re: $target not installed; cross-compile check skipped"
fi
