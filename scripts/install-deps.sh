#!/usr/bin/env bash
# Installs the Debian 12 packages Specula builds and tests with (only those that are missing).
# Used by the README, .ci/run and docker/Dockerfile alike. SPECULA_DEPS=build installs only what
# building and the C++ tests need (the Docker builder, scripts/run.sh); the default adds the tools
# of the other tests. cpp-httplib comes from Debian's next release (scripts/fetch-httplib.sh).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git ca-certificates curl
  libembree-dev libopenimageio-dev openimageio-tools libpng-dev nlohmann-json3-dev dpkg-dev libssl-dev
  libtbb-dev libgtest-dev libgmock-dev libbenchmark-dev libtinyobjloader-dev
  libpq-dev  # PostgreSQL's client library, for cluster mode (server/cluster/)
)
if [ "${SPECULA_DEPS:-all}" != build ]; then
  PACKAGES+=(
    python3 python3-venv  # the pinned test venv (scripts/venv.sh): schema and API contract tests
    prometheus            # promtool, for the /metrics lint test (tests/server/metrics_promtool_test.cpp)
    nginx openssl         # the production front's test (tests/deploy/nginx_front_test.sh)
    chromium chromium-driver  # the web page's test in a real browser (tests/browser/)
    postgresql            # throwaway servers for the cluster tests (tests/support/temp_postgres.h)
  )
fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
else
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  # nginx, prometheus and postgresql ship services: installing them must not start daemons (on
  # public ports, or a database nobody asked for; the cluster tests start their own PostgreSQL).
  # Where no policy-rc.d says otherwise, one that refuses every start is in place for the install.
  policy=/usr/sbin/policy-rc.d
  if [ ! -e "$policy" ]; then
    printf '#!/bin/sh\nexit 101\n' | $SUDO tee "$policy" >/dev/null
    $SUDO chmod 755 "$policy"
    trap '$SUDO rm -f "$policy"' EXIT
  fi
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
$SUDO "$(dirname "$0")/fetch-httplib.sh"
