#!/usr/bin/env bash
# Configures and builds Specula (Release, warnings as errors) into ${BUILD_DIR:-build}: every
# target, or only those named in BUILD_TARGETS (scripts/run.sh builds just `specula`). The flags are
# the same for every caller, so run.sh and test.sh share one build tree and each other's objects.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=${BUILD_TYPE:-Release} -DSPECULA_WERROR=ON "$@"
# shellcheck disable=SC2086  # BUILD_TARGETS is a list of target names
cmake --build "$BUILD_DIR" --parallel "${JOBS:-$(nproc)}" ${BUILD_TARGETS:+--target $BUILD_TARGETS}
