#!/usr/bin/env bash
# ARKit round trip per stream: the demo and every shared stream (../shared/data/faps) through a
# Live Link capture of their least-squares ARKit weights (`fap to-arkit`) and back
# (`fap from-arkit`), on the default face. Per stream: the worst vertex distance to the original
# over all frames as a share of the stream's peak displacement, the same without the FAPs no
# ARKit shape carries, and the FAPs whose residual moves a vertex most at the worst frame.
# Usage: bash tests/bench/bench_arkit_roundtrip.sh [BUILD_DIR]. Prints; asserts nothing
# (tests/app/test_arkit_capture.cpp holds the bounds).
set -euo pipefail
cd "$(dirname "$0")/../.."
build="${1:-build}"
"$build/tests/app/test_arkit_capture" \
  --gtest_filter='ArkitCapture.DemoRoundTrip*:ArkitCapture.EverySharedStreamRoundTrips' |
  grep -E '^(round trip|FAPs no)'
