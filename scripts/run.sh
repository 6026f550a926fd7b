#!/usr/bin/env bash
# Quick start, first command: installs what is missing, builds, and runs the main job: the render
# server on port ${SPECULA_PORT:-8080}, with the bundled scenes as its asset folder.
#   curl --data-binary @scenes/soft_shadows.json -H 'Content-Type: application/json' \
#        localhost:8080/v1/render -o soft.png
set -euo pipefail
cd "$(dirname "$0")/.."
SPECULA_DEPS=build ./scripts/install-deps.sh
BUILD_TARGETS=specula ./scripts/build.sh  # only what it runs
export SPECULA_ASSETS_DIR=${SPECULA_ASSETS_DIR:-$(pwd)/scenes}
export SPECULA_DATA_DIR=${SPECULA_DATA_DIR:-$(pwd)/out/data}
mkdir -p "$SPECULA_DATA_DIR"
exec ./build/server/specula serve --host "${SPECULA_HOST:-0.0.0.0}" --port "${SPECULA_PORT:-8080}" "$@"
