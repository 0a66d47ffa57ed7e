#!/usr/bin/env bash
# Regenerates the engine's golden images (tests/engine/golden/*.png) on lavapipe. Review the
# images (git diff shows them as changed binaries) before committing.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
export VK_DRIVER_FILES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json
export TH_UPDATE_GOLDENS=1
"$build/tests/engine/test_engine" --gtest_filter='EngineGolden*'
"$build/tests/app/test_edit_render" --gtest_filter='EngineGolden*'
