#!/usr/bin/env bash
# The README's main job on bundled data: (A) Reconstruct on a synthetic cluttered scene: three
# templates (box, notched box, can) heaped, scanned by the synthetic scanner, recognized and
# rebuilt as one closed mesh per object, scored against the ground truth; (B) a real Kinect scan
# of a milk carton (PCL's milk.pcd, no normals) -> normals estimated and oriented to the sensor
# -> imported into Blender through the add-on and rendered to a PNG.
# Needs scripts/setup.sh first. Writes into example_output/.
set -euo pipefail
cd "$(dirname "$0")/.."
out=example_output
mkdir -p "$out"
cli=build/native/infermod
scan=blend_examples/data/milk.pcd

echo "== 1. Reconstruct: a heap of 8 objects from 3 templates, scanned from 5 views"
scene="$out/scene"
rm -rf "$scene" "$out/reconstruction"
mkdir -p "$scene"
python3 blend_examples/make_example_templates.py "$scene/templates"
templates=(--template "box=$scene/templates/box.obj" --template "notched_box=$scene/templates/notched_box.obj"
           --template "can=$scene/templates/can.obj")
"$cli" pile "${templates[@]}" --count 8 --seed 3 --out "$scene/scene.json" > /dev/null
"$cli" scan "$scene/scene.json" --out "$scene/cloud.ply" --views 5 --resolution 240 --normals estimated | tail -n 3
"$cli" reconstruct "$scene/cloud.ply" "${templates[@]}" --out "$out/reconstruction"
echo; echo "== 2. Reconstruct scored against the truth (ADD-S < 10% of the diameter, meshes closed?)"
"$cli" eval --truth "$scene/scene.json" --result "$out/reconstruction/RESULT.json" --json "$out/reconstruction/eval.json"

echo; echo "== 3. the same heap through the add-on in Blender: Infer > Reconstruct, rendered"
zip=$(ls -t dist/infermod-*.zip | head -n 1)
user_dir=$(mktemp -d)
trap 'rm -rf "$user_dir"' EXIT
rm -f "$out/reconstruction.png"
if ! BLENDER_USER_SCRIPTS="$user_dir/scripts" BLENDER_USER_CONFIG="$user_dir/config" \
  blender -b --factory-startup --python-exit-code 1 --python blend_examples/reconstruct_and_render.py -- \
  "$zip" "$scene/cloud.ply" "$scene/templates" "$out/reconstruction.png" "$out/reconstruction.blend" > "$out/blender_reconstruct.log" 2>&1; then
  cat "$out/blender_reconstruct.log"; echo "Blender step failed (log above)"; exit 1
fi
grep "^infermod:" "$out/blender_reconstruct.log"

echo; echo "== 4. a real scan: what the file holds"
"$cli" info "$scan"

echo; echo "== 5. normals (k-nearest-neighbor PCA, oriented to the PCD VIEWPOINT) -> PLY"
"$cli" convert "$scan" "$out/milk_with_normals.ply" --estimate-normals
"$cli" info "$out/milk_with_normals.ply"

echo; echo "== 6. the add-on in Blender: import the scan, render it colored by normal"
rm -f "$out/milk_normals.png"
if ! BLENDER_USER_SCRIPTS="$user_dir/scripts" BLENDER_USER_CONFIG="$user_dir/config" \
  blender -b --factory-startup --python-exit-code 1 --python blend_examples/import_and_render.py -- \
  "$zip" "$scan" "$out/milk_normals.png" "$out/milk.blend" > "$out/blender.log" 2>&1; then
  cat "$out/blender.log"; echo "Blender step failed (log above)"; exit 1
fi
grep "^infermod:" "$out/blender.log"
echo; echo "Wrote $out/reconstruction/ (one closed mesh per object, RESULT.json, eval.json), $out/reconstruction.png, $out/milk_with_normals.ply, $out/milk_normals.png and $out/milk.blend"
