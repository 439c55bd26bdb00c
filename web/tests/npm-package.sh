#!/usr/bin/env bash
# The npm package as a user gets it: `npm pack crate/wasm/npm`, the tarball
# installed into a scratch project (offline: it has no dependencies), then a
# plan of the harbour scene through require('swathplan') and through
# import, checked against the CLI's summary.json for the same input, and the
# bundler build loaded as an ES module with its .wasm (Node's
# --experimental-wasm-modules standing in for a bundler).
#   web/tests/npm-package.sh   (env: SWATHPLAN = CLI binary, COUNTS)
set -euo pipefail
cd "$(dirname "$0")/../.."
repo=$(pwd)
cli=${SWATHPLAN:-$repo/target/release/swathplan}
work=$repo/target/npm-test
rm -rf "$work"
mkdir -p "$work/app"
passed=0 failed=0
ok() { passed=$((passed + 1)); echo "ok   $1"; }
bad() { failed=$((failed + 1)); echo "FAIL $1${2:+: $2}"; }
finish() {
  echo "npm package: $passed passed, $failed failed"
  [ -n "${COUNTS:-}" ] && echo "$passed $failed 0" > "$COUNTS"
  [ $failed -eq 0 ]
}

version=$(sed -n '/^\[workspace.package\]/,/^\[/s/^version = "\(.*\)"/\1/p' Cargo.toml)
tgz=$(cd "$work" && npm pack "$repo/crate/wasm/npm" --silent --pack-destination "$work" | tail -1)
if [ "$tgz" = "swathplan-$version.tgz" ] && [ -f "$work/$tgz" ]; then
  ok "npm pack gives $tgz ($(stat -c %s "$work/$tgz") bytes)"
else
  bad "npm pack gives swathplan-$version.tgz" "got '$tgz'"; finish; exit 1
fi
listing=$(tar tzf "$work/$tgz" | sort)
missing=()
for f in package/package.json package/LICENSE package/README.md package/node/swathplan_wasm.js \
  package/node/index.mjs package/node/swathplan_wasm.d.ts \
  package/bundler/swathplan_wasm.js package/bundler/swathplan_wasm_bg.wasm; do
  grep -qx "$f" <<<"$listing" || missing+=("$f")
done
if [ ${#missing[@]} -eq 0 ]; then ok "the tarball has the Node and bundler builds, types, LICENSE, README"; else bad "tarball contents" "missing ${missing[*]}"; fi

echo '{ "name": "scratch", "private": true, "version": "1.0.0" }' > "$work/app/package.json"
if (cd "$work/app" && npm install "../$tgz" --offline --no-audit --no-fund --loglevel=error >/dev/null); then
  ok "npm install ./$tgz in a scratch project (offline)"
else
  bad "npm install ./$tgz (offline)"; finish; exit 1
fi

# The reference: the CLI on the same scene and settings.
"$cli" scene harbour --scale 0.5 --out "$work/harbour.tif" --roi-out "$work/harbour_roi.geojson"
"$cli" plan --dem "$work/harbour.tif" --roi "$work/harbour_roi.geojson" --planner adaptive --resolution 0.25 \
  --out "$work/cli" --quiet
cp "$work/cli/summary.json" "$work/app/cli-summary.json"
cp "$work/harbour.tif" "$work/harbour_roi.geojson" "$work/app/"

cat > "$work/app/check.js" <<'JS'
// Shared by the CommonJS and ES module checks: plan, compare with the CLI.
const fs = require('fs');
module.exports = function check(sp, how) {
  const r = sp.plan(fs.readFileSync('harbour.tif'), fs.readFileSync('harbour_roi.geojson', 'utf8'),
                    { planner: 'adaptive', resolutionM: 0.25 });
  const strip = (s) => JSON.stringify(s, (k, v) => (k.endsWith('_ms') ? undefined : v));
  const cli = JSON.parse(fs.readFileSync('cli-summary.json', 'utf8'));
  if (strip(r.summary) !== strip(cli)) throw new Error(`${how}: summary differs from the CLI's summary.json`);
  if (!(r.legs.features.length === cli.legs)) throw new Error(`${how}: ${r.legs.features.length} legs, CLI ${cli.legs}`);
  const kml = Buffer.from(sp.exportPlan('kml')).toString('utf8');
  if (!kml.startsWith('<?xml')) throw new Error(`${how}: exportPlan('kml') is no KML`);
  console.log(`${how}: adaptive plan, ${cli.legs} legs, coverage ${r.summary.coverage_pct} %, summary equals the CLI's`);
};
JS
cat > "$work/app/cjs.js" <<'JS'
const sp = require('swathplan');
require('./check.js')(sp, "require('swathplan')");
JS
cat > "$work/app/esm.mjs" <<'JS'
import check from './check.js';
import * as sp from 'swathplan';
import def, { plan, exportPlan } from 'swathplan';
if (typeof plan !== 'function' || typeof exportPlan !== 'function' || def.plan !== plan) throw new Error('named imports missing');
check(sp, "import { plan } from 'swathplan'");
JS
cat > "$work/app/bundler.mjs" <<'JS'
import check from './check.js';
// The exports map gives Node the node/ build; bundler/ is reached by path.
import * as sp from './node_modules/swathplan/bundler/swathplan_wasm.js';
check(sp, 'bundler build (ES module + .wasm import)');
JS

run() { # name, node args...
  local name=$1; shift
  local out
  if out=$(cd "$work/app" && node "$@" 2>&1); then ok "$(tail -1 <<<"$out")"; else bad "$name" "$(tail -3 <<<"$out" | tr '\n' ' ')"; fi
}
run "require('swathplan')" cjs.js
run "import from 'swathplan'" esm.mjs
run "bundler build" --no-warnings --experimental-wasm-modules bundler.mjs
# Bad input: one clear error, not a crash.
if out=$(cd "$work/app" && node -e "require('swathplan').plan(new Uint8Array([1,2,3]), undefined, {})" 2>&1); then
  bad "bad raster is refused"
elif grep -qiE 'tiff|raster|grid' <<<"$out"; then
  ok "a bad raster is refused: $(grep -m1 -iE 'tiff|raster|grid' <<<"$out" | cut -c1-160)"
else
  bad "bad raster is refused with a clear message" "$(head -3 <<<"$out" | tr '\n' ' ')"
fi
finish
