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
# As an artist first sees them: Blender's import, its default material (density 1), a sun and a
# sky (tests/blender/render_default.py), over the sky colour. BEFORE=<an older vdbnoise> adds the
# previous default cloud beside it.
render() {
  blender -b --factory-startup --python-exit-code 1 -P "$here/../tests/blender/render_default.py" -- \
    "$1" "$2" --res 360 --samples 48 "${@:3}" | grep '^render_default:'
}
"$vdbnoise" cloud -o "$tmp/cloud256.vdb" --res 256 --quiet
render "$tmp/cloud256.vdb" "$tmp/cloud_b0.png" --bounces 0
render "$tmp/cloud256.vdb" "$tmp/cloud_b4.png" --bounces 4
render "$tmp/marble.vdb" "$tmp/marble_default.png"
render "$tmp/marble.vdb" "$tmp/marble_color.png" --color
panels=("$tmp/cloud_b0.png" "default cloud, 0 bounces" "$tmp/cloud_b4.png" "default cloud, 4 bounces")
if [[ -n "${BEFORE:-}" ]]; then
  "$BEFORE" cloud -o "$tmp/before.vdb" --res 256 --quiet
  render "$tmp/before.vdb" "$tmp/before_b4.png" --bounces 4
  panels=("$tmp/before_b4.png" "previous default cloud, 4 bounces" "${panels[@]}")
fi
/usr/bin/python3 "$here/sky_panels.py" "$out/cloud.png" "${panels[@]}"
/usr/bin/python3 "$here/sky_panels.py" "$out/marble.png" "$tmp/marble_default.png" \
  "marble, Blender's default material" "$tmp/marble_color.png" "marble, color attribute wired"
# A cloud from a mesh: a torus 54 m across (docs/torus_obj.py) with smaller billows, from the side
# and from above; and an animation's contact sheet: frames 0, 24, 48, 72 of the default cloud at
# 24 fps, no wind (the noise evolves).
/usr/bin/python3 "$here/torus_obj.py" "$tmp/torus.obj"
"$vdbnoise" cloud --shape "$tmp/torus.obj" --res 256 --billow 0.1 -o "$tmp/torus.vdb" --quiet
render "$tmp/torus.vdb" "$tmp/torus.png" --res 300 --samples 24 --bounces 2
render "$tmp/torus.vdb" "$tmp/torus_top.png" --res 300 --samples 24 --bounces 2 --view top
/usr/bin/python3 "$here/sky_panels.py" "$out/mesh_cloud.png" "$tmp/torus.png" \
  "a torus mesh (40 m): --shape torus.obj" "$tmp/torus_top.png" "the same cloud from above"
sheet=()
for f in 0 24 48 72; do
  "$vdbnoise" cloud --res 160 --frame $f --quiet -o "$tmp/frame_$f.vdb"
  render "$tmp/frame_$f.vdb" "$tmp/frame_$f.png" --res 220 --samples 24 --bounces 2
  sheet+=("$tmp/frame_$f.png" "frame $f ($((f / 24)) s)")
done
/usr/bin/python3 "$here/sky_panels.py" "$out/frames.png" "${sheet[@]}"
# The default cloudscape, seen from low over the area, wide.
"$vdbnoise" cloudscape -o "$tmp/cloudscape.vdb" --quiet
render "$tmp/cloudscape.vdb" "$tmp/cloudscape.png" --bounces 2 --view low --distance 1.35 \
  --res 320 --width 800 --samples 32
/usr/bin/python3 "$here/sky_panels.py" "$out/cloudscape.png" "$tmp/cloudscape.png" \
  "vdbnoise cloudscape: 2 km, Blender's defaults, a sun"
"$vdbnoise" slice "$tmp/cloud.vdb" -o "$tmp/cloud_slice.exr" --axis y --png
cp "$tmp/cloud_slice.png" "$out/cloud_slice.png"
# Curl noise: a z slice of its normalised speed (the density grid), defaults at res 256.
"$vdbnoise" field --noise curl --res 256 -o "$tmp/curl.vdb" --quiet
"$vdbnoise" slice "$tmp/curl.vdb" -o "$tmp/curl_slice.exr" --axis z --png
cp "$tmp/curl_slice.png" "$out/curl_slice.png"
