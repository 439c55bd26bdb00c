#!/usr/bin/env bash
# The adaptive planner on every docs/results.md scene at 25 cm and 10 cm
# (and the saddle at its default 80 m scale, and Puget Sound):
# swath coverage, path / lower bound, path and survey length, legs, plan time.
#   docs/adaptive.sh [OUTDIR]            (default: out/adaptive)
#   SWATHPLAN=path/to/swathplan docs/adaptive.sh   (another build, e.g. an older one)
# Medes needs ../shared/data (or SWATHPLAN_DATA=…); its rows are skipped without it.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/adaptive}
mkdir -p "$out"
if [ -z "${SWATHPLAN:-}" ]; then
  cargo build --release -q -p swathplan
  SWATHPLAN=target/release/swathplan
fi
S=$(realpath "$SWATHPLAN")
data=${SWATHPLAN_DATA:-../shared/data}/medes_islands_10m
# Puget Sound (NOAA F00788, 8 m): the whole grid's data is the area.
puget=${SWATHPLAN_DATA:-../shared/data}/puget_sound_F00788_8m/F00788_SR_8m_elev.tif
$S scene saddle --scale 10 --cell 1 --out "$out/saddle.tif" --roi-out "$out/saddle_roi.geojson" >/dev/null
$S scene saddle --out "$out/saddle80.tif" --roi-out "$out/saddle80_roi.geojson" >/dev/null
$S scene shaft --out "$out/shaft.tif" --roi-out "$out/shaft_roi.geojson" >/dev/null
$S scene harbour --out "$out/harbour.tif" --roi-out "$out/harbour_roi.geojson" >/dev/null
echo "| scene | resolution | coverage % | path / lower bound | path (m) | survey (m) | legs | plan (ms) |"
echo "|---|---:|---:|---:|---:|---:|---:|---:|"
for r in 0.25 0.1; do
  for c in saddle saddle80 shaft harbour cove islands puget; do
    case $c in
      saddle) a=(--dem "$out/saddle.tif" --roi "$out/saddle_roi.geojson" --bands 4) ;;
      saddle80) a=(--dem "$out/saddle80.tif" --roi "$out/saddle80_roi.geojson" --bands 4) ;;
      puget) a=(--dem "$puget") ;;
      shaft) a=(--dem "$out/shaft.tif" --roi "$out/shaft_roi.geojson" --depth-breaks 17.5) ;;
      harbour) a=(--dem "$out/harbour.tif" --roi "$out/harbour_roi.geojson" --depth-breaks 15) ;;
      cove) a=(--dem "$data/medes_islands_10m_elev.tif" --roi "$data/roi_cove_wgs84.geojson" --depth-breaks 15) ;;
      islands) a=(--dem "$data/medes_islands_10m_elev.tif" --roi "$data/roi_islands_wgs84.geojson" --depth-breaks 15) ;;
    esac
    if [ "$c" = cove ] || [ "$c" = islands ]; then [ -d "$data" ] || continue; fi
    if [ "$c" = puget ]; then [ -f "$puget" ] || continue; fi
    $S plan --planner adaptive "${a[@]}" --resolution $r --out "$out/${c}_$r" --format geojson --quiet
    python3 - "$out/${c}_$r/summary.json" "$c" "$r" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print("| %s | %s m | %.2f | %.2f | %.0f | %.0f | %d | %.0f |" % (
    sys.argv[2], sys.argv[3], s["coverage_pct"], s["path_over_lower_bound"],
    s["path_length_m"], s["survey_length_m"], s["legs"], s["plan_ms"]))
PY
  done
done
