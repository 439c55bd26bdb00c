#!/usr/bin/env bash
# Builds the WebAssembly packages from crate/wasm:
#   crate/wasm/pkg       --target web     (imported by web/, inlined into the single file)
#   crate/wasm/pkg-node  --target nodejs  (Node: tests and the benchmark)
# Needs: rustup target wasm32-unknown-unknown, wasm-bindgen-cli of the same
# version as the wasm-bindgen crate (see Cargo.toml), and wasm-opt from the
# npm package binaryen (web/node_modules, `npm ci` in web/).
set -euo pipefail
cd "$(dirname "$0")/../.."
nice cargo build -q -p swathplan-wasm --target wasm32-unknown-unknown --release
wasm=target/wasm32-unknown-unknown/release/swathplan_wasm.wasm
wasm-bindgen --target web --omit-default-module-path --out-dir crate/wasm/pkg "$wasm"
wasm-bindgen --target nodejs --out-dir crate/wasm/pkg-node "$wasm"
opt=web/node_modules/.bin/wasm-opt
if [ -x "$opt" ]; then
  for d in pkg pkg-node; do
    f=crate/wasm/$d/swathplan_wasm_bg.wasm
    "$opt" -O3 --enable-bulk-memory --enable-nontrapping-float-to-int --enable-sign-ext \
      --enable-mutable-globals --enable-reference-types --enable-multivalue "$f" -o "$f"
  done
else
  echo "note: $opt missing (npm ci in web/); the wasm is not optimised" >&2
fi
ls -l crate/wasm/pkg/swathplan_wasm_bg.wasm
