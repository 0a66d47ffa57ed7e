#!/usr/bin/env bash
# Export time and file size per morph-target set for the default face (`talkinghead export`).
# Usage: bash tests/bench/bench_gltf_export.sh [BUILD_DIR] [REPEATS]. Prints a table; asserts
# nothing (tests/app/test_gltf_export.cpp holds the behaviour).
set -euo pipefail
cd "$(dirname "$0")/../.."
build="${1:-build}"
repeats="${2:-3}"
exe="$build/app/talkinghead"
face="$build/content/default-face"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
printf '%-44s %8s %12s %10s\n' "sets (options)" targets "GLB bytes" "best s"
run() {
  local label="$1"
  shift
  local best=""
  for _ in $(seq 1 "$repeats"); do
    local t0 t1
    t0=$(date +%s.%N)
    "$exe" export --model "$face" --out "$tmp/x.glb" "$@" >"$tmp/log"
    t1=$(date +%s.%N)
    best=$(awk -v a="$best" -v b="$(echo "$t1 - $t0" | bc)" 'BEGIN{ if (a == "" || b < a) print b; else print a }')
  done
  local targets
  targets=$(sed -E 's/.*: ([0-9]+) morph targets.*/\1/' "$tmp/log")
  printf '%-44s %8s %12s %10.3f\n' "$label" "$targets" "$(stat -c %s "$tmp/x.glb")" "$best"
}
for s in faps visemes oculus arkit vrm; do run "$s" --targets "$s"; done
run "all five" --targets faps,visemes,oculus,arkit,vrm
run "all five --normals" --targets faps,visemes,oculus,arkit,vrm --normals
run "all five --no-texture" --targets faps,visemes,oculus,arkit,vrm --no-texture
run "all five --fap demo.fap" --targets faps,visemes,oculus,arkit,vrm --fap content/faps/demo.fap
run "all five --quantize" --targets faps,visemes,oculus,arkit,vrm --quantize
run "all five --normals --quantize" --targets faps,visemes,oculus,arkit,vrm --normals --quantize
