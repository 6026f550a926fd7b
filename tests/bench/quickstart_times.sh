#!/usr/bin/env bash
# The README's two quick-start commands, timed on a Debian 12 that has nothing installed: a chroot
# of the minbase debootstrap that docker/test-image.sh makes and caches (run that once first), with
# /proc, /dev and the host's network. From the repository root, as root, on an otherwise idle machine:
#
#   tests/bench/quickstart_times.sh
#
# 1. ./scripts/run.sh, until the server answers GET /livez (installs the build packages, builds the
#    `specula` target only, starts the server with the bundled scenes); the server is then stopped.
# 2. ./scripts/test.sh in the same tree (installs the test packages, builds everything else with the
#    same flags, runs the whole suite as a user would, CI unset).
# Prints both times and the test summary; the chroot is removed afterwards.
set -euo pipefail
cd "$(dirname "$0")/../.."
[ "$(id -u)" -eq 0 ] || { echo "quickstart_times: run as root (chroot, mounts)" >&2; exit 1; }
TAR=${SPECULA_BASE_TAR:-/var/cache/specula-docker/debian-bookworm-amd64.tar}
[ -f "$TAR" ] || { echo "quickstart_times: no $TAR: run docker/test-image.sh once" >&2; exit 1; }
PORT=${PORT:-18999}
root=$(mktemp -d /var/tmp/specula-quickstart.XXXXXX)
cleanup() {
  for pid in $(ls /proc | grep -E '^[0-9]+$'); do
    [ "$(readlink "/proc/$pid/root" 2>/dev/null)" = "$root" ] && kill -9 "$pid" 2>/dev/null || true
  done
  sleep 1
  for m in dev/shm dev/pts dev sys proc; do umount -l "$root/$m" 2>/dev/null || true; done
  rm -rf "$root"
}
trap cleanup EXIT
tar -xf "$TAR" -C "$root"
mount -t proc proc "$root/proc"
mount --rbind /sys "$root/sys"
mount --rbind /dev "$root/dev"
mkdir -p "$root/dev/shm" && mount -t tmpfs -o size=2g tmpfs "$root/dev/shm"
cp /etc/resolv.conf "$root/etc/resolv.conf"
mkdir -p "$root/src"
git archive HEAD | tar -x -C "$root/src"
echo "quickstart_times: a fresh Debian 12 chroot in $root, $(nproc) cores, commit $(git rev-parse --short HEAD)"

start=$(date +%s.%N)
chroot "$root" /bin/bash -c "cd /src && SPECULA_PORT=$PORT exec ./scripts/run.sh" > "$root/run.log" 2>&1 &
until curl -fsS "http://127.0.0.1:$PORT/livez" > /dev/null 2>&1; do
  if ! kill -0 $! 2>/dev/null; then tail -n 30 "$root/run.log"; echo "quickstart_times: run.sh ended" >&2; exit 1; fi
  sleep 1
done
run_s=$(echo "$(date +%s.%N) - $start" | bc)
curl -fsS --data-binary @scenes/two_mirrors.json -H 'Content-Type: application/json' \
  "http://127.0.0.1:$PORT/v1/render" -o "$root/two_mirrors.png"
echo "run.sh: the server answered after $(printf %.0f "$run_s") s; a render: $(stat -c %s "$root/two_mirrors.png") bytes"
kill "$!" 2>/dev/null || true
wait "$!" 2>/dev/null || true

start=$(date +%s.%N)
rc=0
chroot "$root" /bin/bash -c "cd /src && unset CI && ./scripts/test.sh" > "$root/test.log" 2>&1 || rc=$?
test_s=$(echo "$(date +%s.%N) - $start" | bc)
grep -E "tests passed|tests failed|Total Test time" "$root/test.log" || tail -n 30 "$root/test.log"
echo "test.sh: $(printf %.0f "$test_s") s after run.sh, exit $rc"
grep -E "^\s+[0-9]+ - " "$root/test.log" || true
exit $rc
