#!/usr/bin/env bash
# Quick start, first command: installs what is missing, builds, and runs the main job:
# renders every bundled scene into out/ (the HTTP server arrives with `specula serve`).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
mkdir -p out
for scene in scenes/*.json; do
  name=$(basename "$scene" .json)
  ./build/server/specula render "$scene" -o "out/$name.png"
done
echo "images in $(pwd)/out"
