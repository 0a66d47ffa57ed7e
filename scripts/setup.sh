#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: install dependencies, build, then on the project's
# own content (no ../shared needed):
#   1. describe the generated default face (build/content/default-face),
#   2. make a "different person" from it (a smooth known warp) as the input head,
#   3. fit the default face onto that head (cages + harmonic coordinates, the refined method;
#      report.json also holds the paper method's figures),
#   4. render the project's demo FAP stream (content/faps/demo.fap) on the fitted head to PNG
#      frames and an MP4 (lavapipe when there is no GPU).
# Results land in ./out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
th=build/app/talkinghead
face=build/content/default-face
mkdir -p out
"$th" face info --model "$face"
"$th" warp --model "$face" --out out/person
"$th" fit --generic "$face" --input out/person/head.obj --landmarks out/person/head.landmarks.json \
  --method refined --compare --out out/fitted
"$th" render --model out/fitted --fap content/faps/demo.fap --size 512x512 --camera three-quarter \
  --out out/frames --mp4 out/demo.mp4
echo "main job done: out/fitted (face folder), out/frames/*.png, out/demo.mp4"
