#!/usr/bin/env bash
# The Python client's test venv: ${BUILD_DIR:-build}/venv-client from clients/python/requirements-test.txt
# (pinned; reinstalled only when that file changed, as scripts/venv.sh does for the shared venv),
# then the client itself installed from a copy of clients/python (a real, non-editable install, built
# in the copy so that the source tree stays clean), every time, so that the tests see the current code.
# Usage: BUILD_DIR=build clients/python/tests/venv.sh   (prints the venv's python on the last line)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
client="$(dirname "$here")"
repo="$(dirname "$(dirname "$client")")"
build="${BUILD_DIR:-build}"
case "$build" in /*) ;; *) build="$repo/$build" ;; esac
venv="$build/venv-client"
requirements="$client/requirements-test.txt"
stamp="$venv/.requirements-test.txt"
pip=("$venv/bin/python" -m pip --quiet --disable-pip-version-check --no-input)

if ! [[ -x "$venv/bin/python" && -f "$stamp" ]] || ! cmp -s "$requirements" "$stamp"; then
  mkdir -p "$build"
  python3 -m venv --clear "$venv"
  "${pip[@]}" install -r "$requirements"
  cp "$requirements" "$stamp"
fi
src="$build/client-src"
rm -rf "$src"
mkdir -p "$src"
cp -r "$client/pyproject.toml" "$client/README.md" "$client/specula_client" "$src/"
"${pip[@]}" install --no-deps --no-build-isolation --force-reinstall "$src"
echo "$venv/bin/python"
