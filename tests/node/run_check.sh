#!/usr/bin/env bash
# ctest wrapper: run_check.sh SCRIPT.mjs ARGS…; exits 77 (ctest SKIP_RETURN_CODE) with a message
# when node or the npm packages (scripts/install-node-tools.sh) are absent.
here="$(cd "$(dirname "$0")" && pwd)"
if ! command -v node >/dev/null; then
  echo "SKIP: node is not installed (bash scripts/install-node-tools.sh)"
  exit 77
fi
if ! (cd "$here" && node -e "require.resolve('gltf-validator'); require.resolve('three')") 2>/dev/null; then
  echo "SKIP: gltf-validator/three not in tests/node/node_modules (bash scripts/install-node-tools.sh)"
  exit 77
fi
exec node "$here/$1" "${@:2}"
