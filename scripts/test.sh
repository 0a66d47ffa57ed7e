#!/usr/bin/env bash
# The whole test suite: dependencies, build, unit/integration/render tests (ctest), then the
# short fuzzing runs. This is what .ci/run executes.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
# Force lavapipe so a developer's GPU cannot change golden images.
export VK_DRIVER_FILES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json
# A missing Vulkan device fails the engine tests instead of skipping them.
export TH_REQUIRE_VULKAN=1
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
chmod 700 "$XDG_RUNTIME_DIR"
ctest --test-dir build --output-on-failure -j 2
# Short libFuzzer runs of the FAP, FDP and OBJ readers on the committed seed corpus.
FUZZ_SECONDS="${FUZZ_SECONDS:-10}" bash scripts/fuzz.sh
