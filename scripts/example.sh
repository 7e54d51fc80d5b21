#!/usr/bin/env bash
# The README's main job on bundled data: a real Kinect scan of a milk carton (PCL's milk.pcd,
# no normals) -> file summary -> normals estimated and oriented to the sensor -> PLY with
# normals -> imported into Blender through the add-on and rendered to a PNG.
# Needs scripts/setup.sh first. Writes into example_output/.
set -euo pipefail
cd "$(dirname "$0")/.."
out=example_output
mkdir -p "$out"
cli=build/native/infermod
scan=blend_examples/data/milk.pcd

echo "== 1. what the scan holds"
"$cli" info "$scan"

echo; echo "== 2. normals (k-nearest-neighbour PCA, oriented to the PCD VIEWPOINT) -> PLY"
"$cli" convert "$scan" "$out/milk_with_normals.ply" --estimate-normals
"$cli" info "$out/milk_with_normals.ply"

echo; echo "== 3. the add-on in Blender: import the scan, render it coloured by normal"
zip=$(ls -t dist/infermod-*.zip | head -n 1)
user_dir=$(mktemp -d)
trap 'rm -rf "$user_dir"' EXIT
rm -f "$out/milk_normals.png"
if ! BLENDER_USER_SCRIPTS="$user_dir/scripts" BLENDER_USER_CONFIG="$user_dir/config" \
  blender -b --factory-startup --python-exit-code 1 --python blend_examples/import_and_render.py -- \
  "$zip" "$scan" "$out/milk_normals.png" "$out/milk.blend" > "$out/blender.log" 2>&1; then
  cat "$out/blender.log"; echo "Blender step failed (log above)"; exit 1
fi
grep "^infermod:" "$out/blender.log"
echo; echo "Wrote $out/milk_with_normals.ply, $out/milk_normals.png and $out/milk.blend"
