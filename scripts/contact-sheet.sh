#!/usr/bin/env bash
# The fitted face a user gets, on the six shared heads: per head (one row) the input head, front
# and three-quarter, then the built-in default face fitted to it at neutral and at xface_joy's
# frame 60, front and three-quarter — six 200×200 tiles a row, one PNG.
#   scripts/contact-sheet.sh OUT.png [WORK_DIR]
# Needs ../shared (the heads and xface_joy.fap) and a build (build/app/talkinghead). The input
# heads are shown through a face folder of their own (an FDP made by `fdp build` from their
# landmarks), rendered by the same `render` as the fitted faces.
set -euo pipefail
cd "$(dirname "$0")/.."
out=$(realpath -m "$1")
work=$(realpath -m "${2:-build/contact-sheet}")
th=$(realpath build/app/talkinghead)
shared=$(realpath -m ../shared/data)
[ -d "$shared/heads" ] || { echo "contact-sheet: ../shared/data/heads not found, nothing to draw"; exit 0; }
export VK_DRIVER_FILES=${VK_DRIVER_FILES:-/usr/share/vulkan/icd.d/lvp_icd.x86_64.json}
rm -rf "$work"
mkdir -p "$work"
neutral=$work/neutral.fap
{
  echo "2.1 neutral 25 1"
  printf '0 %.0s' $(seq 68) | sed 's/ $//'
  echo
  echo 0
} >"$neutral"
joy=$shared/faps/xface_joy.fap
rows=()
for obj in "$shared"/heads/*.obj; do
  name=$(basename "$obj" .obj)
  marks=$shared/heads/$name.landmarks.json
  [ -f "$marks" ] || continue
  d=$work/$name
  mkdir -p "$d/input"
  # The input as a face: its own mesh, landmarks and an FDP made from them.
  cp "$obj" "$d/input/head.obj"
  cp "$marks" "$d/input/head.landmarks.json"
  "$th" fdp build --mesh "$d/input/head.obj" --landmarks "$d/input/head.landmarks.json" \
    --out "$d/input/head.fdp" >/dev/null
  printf '{"format": "talkinghead-face", "version": 1, "name": "%s", "mesh": "head.obj", "fdp": "head.fdp", "landmarks": "head.landmarks.json"}\n' \
    "$name" >"$d/input/face.json"
  "$th" fit --input "$obj" --landmarks "$marks" --out "$d/fitted" >"$d/fit.log" 2>&1
  tiles=()
  for spec in "input:$neutral:0:front" "input:$neutral:0:three-quarter" \
    "fitted:$neutral:0:front" "fitted:$neutral:0:three-quarter" \
    "fitted:$joy:60:front" "fitted:$joy:60:three-quarter"; do
    IFS=: read -r model fap frame camera <<<"$spec"
    tile=$d/$model-$(basename "$fap" .fap)-$frame-$camera
    "$th" render --model "$d/$model" --fap "$fap" --frames "$frame:$frame" --size 200x200 \
      --camera "$camera" --out "$tile" >/dev/null 2>&1
    tiles+=("$(printf '%s/frame_%05d.png' "$tile" "$frame")")
  done
  args=()
  for t in "${tiles[@]}"; do args+=(-i "$t"); done
  ffmpeg -loglevel error -y "${args[@]}" -filter_complex "hstack=inputs=6" "$d/row.png"
  rows+=("$d/row.png")
done
[ ${#rows[@]} -gt 0 ] || { echo "contact-sheet: no head with landmarks found"; exit 1; }
inputs=()
for r in "${rows[@]}"; do inputs+=(-i "$r"); done
mkdir -p "$(dirname "$out")"
ffmpeg -loglevel error -y "${inputs[@]}" -filter_complex "vstack=inputs=${#rows[@]}" "$out.tmp.png"
mv "$out.tmp.png" "$out"
echo "contact-sheet: ${#rows[@]} heads → $out"
