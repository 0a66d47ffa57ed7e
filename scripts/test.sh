#!/usr/bin/env bash
# The whole test suite: dependencies, the format check, build, unit/integration/render tests
# (ctest), then the short fuzzing runs. This is what .ci/run executes.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/install-node-tools.sh
bash scripts/check-format.sh
bash scripts/build.sh
# Force lavapipe so a developer's GPU cannot change golden images.
export VK_DRIVER_FILES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
chmod 700 "$XDG_RUNTIME_DIR"
log=$(mktemp)
ctest --test-dir build --output-on-failure -j 2 2>&1 | tee "$log"
# Short libFuzzer runs of the FAP, FDP, OBJ, glTF, landmarks and binding-cache readers on the
# committed seed corpus.
FUZZ_SECONDS="${FUZZ_SECONDS:-10}" bash scripts/fuzz.sh
# One closing summary line for whoever reads the end of the log.
summary=$(grep -E "tests passed, [0-9]+ tests failed out of [0-9]+" "$log" | tail -n 1)
failed=$(sed -E 's/.* ([0-9]+) tests failed out of ([0-9]+).*/\1/' <<<"$summary")
total=$(sed -E 's/.* tests failed out of ([0-9]+).*/\1/' <<<"$summary")
skipped=$(grep -cE "\*\*\*Skipped|Skipped " "$log" || true)
echo "ctest: $((total - failed)) passed, ${failed} failed, ${skipped} skipped"
