#!/usr/bin/env bash
# The two independent glTF consumers the tests use: the Khronos glTF-Validator (npm
# gltf-validator) and three.js (npm three), pinned in tests/node/package.json(+lock) and installed
# into tests/node/node_modules (never globally). Node.js and npm come from Debian 12 (`nodejs`,
# `npm`) when the machine has neither; a machine that already has a node with npm (e.g.
# NodeSource's) keeps it. Idempotent: does nothing when the pinned packages are present.
# Without network the tests that need these tools skip visibly (ctest SKIP).
set -euo pipefail
cd "$(dirname "$0")/../tests/node"
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  echo "install-node-tools: installing Debian nodejs npm"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO=sudo
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends nodejs npm
fi
if node -e "require.resolve('gltf-validator'); require.resolve('three')" 2>/dev/null &&
  [ node_modules/.package-lock.json -nt package-lock.json ]; then
  echo "install-node-tools: gltf-validator and three present in tests/node/node_modules"
  exit 0
fi
echo "install-node-tools: npm ci in tests/node"
npm ci --no-audit --no-fund || echo "install-node-tools: npm ci failed; the glTF node checks will skip"
