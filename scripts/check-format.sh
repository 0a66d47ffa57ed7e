#!/usr/bin/env bash
# Fails when a tracked C++ source differs from what the committed .clang-format makes of it
# (clang-format 14, Debian 12). Part of scripts/test.sh; fix with
#   git ls-files '*.cpp' '*.h' | xargs clang-format -i
set -euo pipefail
cd "$(dirname "$0")/.."
if ! git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  echo "check-format: not a git checkout, nothing to check"
  exit 0
fi
mapfile -t files < <(git ls-files '*.cpp' '*.h')
clang-format --dry-run --Werror "${files[@]}"
echo "check-format: ${#files[@]} C++ files follow .clang-format"
