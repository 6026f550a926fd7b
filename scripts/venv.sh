#!/usr/bin/env bash
# A pinned Python venv for the tests: ${BUILD_DIR:-build}/venv from scripts/requirements-test.txt.
# Reinstalls only when the requirements file changed since the last successful install.
# Usage: BUILD_DIR=build-foo scripts/venv.sh   (prints the venv's python on the last line)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(dirname "$here")"
build="${BUILD_DIR:-build}"
case "$build" in /*) ;; *) build="$repo/$build" ;; esac
venv="$build/venv"
requirements="$here/requirements-test.txt"
stamp="$venv/.requirements-test.txt"

if [[ -x "$venv/bin/python" && -f "$stamp" ]] && cmp -s "$requirements" "$stamp"; then
  echo "$venv/bin/python"
  exit 0
fi
mkdir -p "$build"
python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-input -r "$requirements"
cp "$requirements" "$stamp"
echo "$venv/bin/python"
