#!/usr/bin/env bash
# Renders the default face from its exported GLB at jawOpen = 1, mouthSmileLeft = 1,
# eyeBlinkRight = 1: `talkinghead export` → th_gltf_pose (the test evaluator: base + Σ w·target,
# skinning) → an OBJ in the face's vertex order, wrapped as a face folder with the original FDP,
# landmarks and texture → `talkinghead render` of one neutral frame (lavapipe).
# Usage: bash scripts/render-gltf-preview.sh [BUILD_DIR] → content/images/gltf_arkit_*.png
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
face="$build/content/default-face"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$build/app/talkinghead" export --model "$face" --targets arkit --out "$tmp/face.glb"
mkdir -p "$tmp/posed"
"$build/tests/app/th_gltf_pose" "$tmp/face.glb" "$face/generic_head.obj" "$tmp/posed/head.obj" \
  jawOpen=1 mouthSmileLeft=1 eyeBlinkRight=1
abs() { readlink -f "$1"; }
# The landmarks by vertex only (their stored positions are the neutral face's).
python3 -c 'import json,sys; d=json.load(open(sys.argv[1]))
for l in d["landmarks"]: l.pop("position", None)
json.dump(d, open(sys.argv[2], "w"))' "$face/generic_head.landmarks.json" "$tmp/posed/head.landmarks.json"
cat >"$tmp/posed/face.json" <<JSON
{"format": "talkinghead-face", "version": 1, "name": "glb-posed", "mesh": "head.obj",
 "fdp": "$(abs "$face/generic_head.fdp")", "landmarks": "head.landmarks.json",
 "texture": "$(abs "$face/skin.png")"}
JSON
# One neutral frame: a 68-token mask of zeros and a frame line with no values.
{
  echo "2.1 neutral 25 1"
  printf '0 %.0s' $(seq 1 67)
  echo 0
  echo 0
} >"$tmp/neutral.fap"
export VK_DRIVER_FILES="${VK_DRIVER_FILES:-/usr/share/vulkan/icd.d/lvp_icd.x86_64.json}"
for camera in front three-quarter; do
  "$build/app/talkinghead" render --model "$tmp/posed" --fap "$tmp/neutral.fap" \
    --out "$tmp/frames_$camera" --size 512x512 --camera "$camera" 2>"$tmp/render.log" || { cat "$tmp/render.log"; exit 1; }
  cp "$tmp/frames_$camera/frame_00000.png" "content/images/gltf_arkit_${camera/-/_}.png"
  echo "wrote content/images/gltf_arkit_${camera/-/_}.png"
done
