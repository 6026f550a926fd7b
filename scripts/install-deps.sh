#!/usr/bin/env bash
# Installs the Debian 12 packages Specula builds and tests with (only those that are missing).
# Used by the README, .ci/run and docker/Dockerfile alike. SPECULA_DEPS=build installs only what
# building and the C++ tests need (the Docker builder, scripts/run.sh); the default adds the tools
# of the other tests.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git ca-certificates curl
  libembree-dev libopenimageio-dev openimageio-tools nlohmann-json3-dev libcpp-httplib-dev
  libtbb-dev libgtest-dev libgmock-dev libbenchmark-dev libtinyobjloader-dev
)
if [ "${SPECULA_DEPS:-all}" != build ]; then
  PACKAGES+=(
    python3 python3-venv  # the pinned test venv (scripts/venv.sh): schema and API contract tests
    prometheus            # promtool, for the /metrics lint test (tests/server/metrics_promtool_test.cpp)
  )
fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
