#!/usr/bin/env bash
# Builds the installable plugin zip (QGIS: Plugins ▸ Manage and Install
# Plugins ▸ Install from ZIP): dist/swathplan-<version>.zip holding the
# swathplan/ folder, optionally with the swathplan binaries for both
# systems inside (the plugin runs the one for the running system when no
# path is set and none is on PATH):
#   swathplan/bin/linux-x86_64/swathplan        static (musl), any x86-64 Linux
#   swathplan/bin/windows-x86_64/swathplan.exe  64-bit Windows
#
#   qgis-plugin/build.sh                         plugin only
#   qgis-plugin/build.sh --bundle                + both binaries (tests/build-portable builds them,
#                                                  installing the rustup targets and mingw if missing)
#   qgis-plugin/build.sh --linux PATH --windows PATH   + these binaries (either alone is fine)
#   qgis-plugin/build.sh --out DIR               zip into DIR (default qgis-plugin/dist)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(dirname "$here")
out="$here/dist"
linux=""
windows=""
usage() { echo "usage: $0 [--bundle | --linux PATH --windows PATH] [--out DIR]" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --bundle)
      built=$("$repo/tests/build-portable") || { echo "building the portable binaries failed" >&2; exit 1; }
      linux=$(sed -n 1p <<<"$built"); windows=$(sed -n 2p <<<"$built") ;;
    --linux) [ $# -gt 1 ] || usage; linux="$2"; shift ;;
    --windows) [ $# -gt 1 ] || usage; windows="$2"; shift ;;
    --out) [ $# -gt 1 ] || usage; out="$2"; shift ;;
    *) usage ;;
  esac
  shift
done
version=$(sed -n 's/^version=//p' "$here/swathplan/metadata.txt")
[ -n "$version" ] || { echo "no version= in metadata.txt" >&2; exit 1; }
if [ -n "$linux" ] && ! file -b "$linux" 2>/dev/null | grep -q '^ELF 64-bit.*x86-64'; then
  echo "$linux: not an x86-64 Linux executable" >&2; exit 2
fi
if [ -n "$windows" ] && ! file -b "$windows" 2>/dev/null | grep -q '^PE32+ executable.*x86-64'; then
  echo "$windows: not a 64-bit Windows executable" >&2; exit 2
fi
stage=$(mktemp -d)
trap 'rm -rf "$stage"' EXIT
cp -r "$here/swathplan" "$stage/swathplan"
find "$stage" -name __pycache__ -type d -prune -exec rm -rf {} +
find "$stage" -name '*.pyc' -delete
# Only the binaries: nothing else beside them (the test-only
# bcryptprimitives.dll of tests/suites/portable never gets in).
if [ -n "$linux" ]; then
  mkdir -p "$stage/swathplan/bin/linux-x86_64"
  cp "$linux" "$stage/swathplan/bin/linux-x86_64/swathplan"
  # Release builds may carry debug info; the plugin does not need it.
  if command -v strip >/dev/null 2>&1; then strip "$stage/swathplan/bin/linux-x86_64/swathplan"; fi
  chmod 755 "$stage/swathplan/bin/linux-x86_64/swathplan"
fi
if [ -n "$windows" ]; then
  mkdir -p "$stage/swathplan/bin/windows-x86_64"
  cp "$windows" "$stage/swathplan/bin/windows-x86_64/swathplan.exe"
  if command -v x86_64-w64-mingw32-strip >/dev/null 2>&1; then
    x86_64-w64-mingw32-strip "$stage/swathplan/bin/windows-x86_64/swathplan.exe"
  fi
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
