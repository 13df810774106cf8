#!/usr/bin/env bash
# Regenerates the README pictures from real output: the default cloud and marble block rendered
# by Blender (Cycles), and an EXR slice preview. Usage: docs/make_images.sh [BUILD_DIR]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="${1:-$here/../build}"
vdbnoise="$build/cli/vdbnoise"
out="$here/images"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$out"
"$vdbnoise" cloud -o "$tmp/cloud.vdb" --quiet
"$vdbnoise" marble -o "$tmp/marble.vdb" --quiet
render() {
  blender -b --factory-startup --python-exit-code 1 -P "$here/../tests/blender/render_check.py" -- \
    "$1" "$2" --res 360 --samples 64 "${@:3}" | grep '^render_check:'
}
render "$tmp/cloud.vdb" "$out/cloud.png" --density-scale 12
render "$tmp/marble.vdb" "$out/marble.png" --require density color --density-scale 60
"$vdbnoise" slice "$tmp/cloud.vdb" -o "$tmp/cloud_slice.exr" --axis y --png
cp "$tmp/cloud_slice.png" "$out/cloud_slice.png"
# Curl noise: a z slice of its normalised speed (the density grid), defaults at res 256.
"$vdbnoise" field --noise curl --res 256 -o "$tmp/curl.vdb" --quiet
"$vdbnoise" slice "$tmp/curl.vdb" -o "$tmp/curl_slice.exr" --axis z --png
cp "$tmp/curl_slice.png" "$out/curl_slice.png"
