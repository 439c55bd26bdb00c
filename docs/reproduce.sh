#!/usr/bin/env bash
# (SWATHPLAN_DATA overrides ../shared/data.)
# Reproduces docs/results.md: the paper's four-planner experiment plus the
# adaptive planner on the synthetic scenes (saddle, shaft, harbour) and on
# the Medes Islands cove and islands ROIs (../shared/data), at 10 cm and
# 25 cm with 256 beams.
#   docs/reproduce.sh [OUTDIR]     (default: out/experiment)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/experiment}
mkdir -p "$out"
cargo build --release -q -p swathplan
S=target/release/swathplan
# The reference saddle is 80 m across: smaller than one mesh face at 25 cm
# (W = 64 m), so it is planned at 10× scale (800 m, same depths).
$S scene saddle --scale 10 --cell 1 --out "$out/saddle.tif" --roi-out "$out/saddle_roi.geojson"
$S scene shaft --out "$out/shaft.tif" --roi-out "$out/shaft_roi.geojson"
$S scene harbour --out "$out/harbour.tif" --roi-out "$out/harbour_roi.geojson"
data=${SWATHPLAN_DATA:-../shared/data}/medes_islands_10m
for r in 0.1 0.25; do
  $S compare --dem "$out/saddle.tif" --roi "$out/saddle_roi.geojson" --resolution $r --bands 4 --out "$out/saddle_$r" -q --png-width 600 > "$out/saddle_$r.md"
  $S compare --dem "$out/shaft.tif" --roi "$out/shaft_roi.geojson" --resolution $r --depth-breaks 17.5 --out "$out/shaft_$r" -q --png-width 600 > "$out/shaft_$r.md"
  $S compare --dem "$out/harbour.tif" --roi "$out/harbour_roi.geojson" --resolution $r --depth-breaks 15 --out "$out/harbour_$r" -q --png-width 600 > "$out/harbour_$r.md"
  if [ -d "$data" ]; then
    $S compare --dem "$data/medes_islands_10m_elev.tif" --roi "$data/roi_cove_wgs84.geojson" --resolution $r --depth-breaks 15 --out "$out/medes_$r" -q --png-width 600 > "$out/medes_$r.md"
    $S compare --dem "$data/medes_islands_10m_elev.tif" --roi "$data/roi_islands_wgs84.geojson" --resolution $r --depth-breaks 15 --out "$out/islands_$r" -q --png-width 600 > "$out/islands_$r.md"
  else
    echo "skipped Medes cove: $data not found" >&2
  fi
done
for f in "$out"/*.md; do echo "== $f"; cat "$f"; done
