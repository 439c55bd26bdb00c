#!/usr/bin/env bash
# Builds the installable plugin zip (QGIS: Plugins ▸ Manage and Install
# Plugins ▸ Install from ZIP): dist/swathplan-<version>.zip holding the
# swathplan/ folder, optionally with a Linux swathplan binary in
# swathplan/bin/ (the plugin uses it when no path is set and before PATH).
#
#   qgis-plugin/build.sh                        plugin only
#   qgis-plugin/build.sh --bundle               + target/release/swathplan (built if missing)
#   qgis-plugin/build.sh --bundle PATH          + that binary
#   qgis-plugin/build.sh --out DIR              zip into DIR (default qgis-plugin/dist)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(dirname "$here")
out="$here/dist"
bundle=""
while [ $# -gt 0 ]; do
  case "$1" in
    --bundle)
      if [ $# -gt 1 ] && [ "${2#--}" = "$2" ]; then bundle="$2"; shift; else bundle="$repo/target/release/swathplan"; fi ;;
    --out) out="$2"; shift ;;
    *) echo "usage: $0 [--bundle [PATH]] [--out DIR]" >&2; exit 2 ;;
  esac
  shift
done
version=$(sed -n 's/^version=//p' "$here/swathplan/metadata.txt")
[ -n "$version" ] || { echo "no version= in metadata.txt" >&2; exit 1; }
if [ -n "$bundle" ] && [ ! -x "$bundle" ]; then
  if [ "$bundle" = "$repo/target/release/swathplan" ]; then
    (cd "$repo" && cargo build --release -q -p swathplan)
  else
    echo "$bundle: not an executable swathplan" >&2; exit 2
  fi
fi
stage=$(mktemp -d)
trap 'rm -rf "$stage"' EXIT
cp -r "$here/swathplan" "$stage/swathplan"
find "$stage" -name __pycache__ -type d -prune -exec rm -rf {} +
find "$stage" -name '*.pyc' -delete
if [ -n "$bundle" ]; then
  mkdir -p "$stage/swathplan/bin"
  cp "$bundle" "$stage/swathplan/bin/swathplan"
  # Release builds carry debug info; the plugin does not need it.
  if command -v strip >/dev/null 2>&1; then strip "$stage/swathplan/bin/swathplan"; fi
  chmod 755 "$stage/swathplan/bin/swathplan"
fi
mkdir -p "$out"
zipfile="$out/swathplan-$version.zip"
rm -f "$zipfile"
(cd "$stage" && python3 - "$zipfile" <<'PY'
import os, sys, zipfile
with zipfile.ZipFile(sys.argv[1], "w", zipfile.ZIP_DEFLATED) as z:
    for root, dirs, files in os.walk("swathplan"):
        dirs.sort()
        for f in sorted(files):
            z.write(os.path.join(root, f))
PY
)
echo "$zipfile"
