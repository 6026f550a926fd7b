#!/usr/bin/env bash
# Builds docker/Dockerfile with podman and checks the image end to end, on a machine that has no
# Docker engine and reaches no container registry (only Debian's package mirror):
#
#   1. host tools (podman, crun, debootstrap, ...), installed with apt when missing
#   2. a private podman store (CONTAINERS_STORAGE_CONF / CONTAINERS_REGISTRIES_CONF written under
#      $SPECULA_DOCKER_CACHE; no system file is changed)
#   3. the base images: debootstrap (minbase) of Debian 12 from the host's own apt mirror, cached as
#      tarballs, imported as docker.io/library/debian:bookworm and :bookworm-slim, the names that the
#      Dockerfile's `FROM debian:bookworm[-slim]` resolve to, so the build never pulls
#   4. podman build --pull=never --network host from a snapshot of the work tree (the builder stage
#      runs the accuracy tests; BUILDER_TESTS="unit|accuracy" for both)
#   5. the image's config (user, port, volume, entrypoint, healthcheck, env)
#   6. the runtime stage's contents, through `podman image mount` (no `podman run`), seen read-only
#      with tmpfs where a container has writable space: the binary's libraries all resolve, no
#      toolchain, the user and its data dir; `specula render` in a chroot as that user
#   7. the entrypoint with the image's env, as pid 1 of its own pid namespace in that chroot, as the
#      image's non-root user, on a free loopback port: /readyz and /healthz, the web page, every
#      bundled scene POSTed to /v1/render (whole PNGs of the scene's size; two have image
#      textures) and one as EXR, jobs written to the data volume, the
#      image's HEALTHCHECK command, SIGTERM during a render -> exit 0 within docker stop's 10 s
#   8. the image size, printed as `image size: N MiB`; more than MAX_IMAGE_MIB (420) fails
#
# Run as root. Environment: IMAGE (default localhost/specula:test), JOBS (default: nproc),
# SPECULA_DOCKER_CACHE (default /var/cache/specula-docker), STORAGE_DRIVER (auto|overlay|vfs),
# ISOLATION (chroot, the default, which works in sandboxes whose cgroups crun rejects; or oci),
# NO_CACHE=1 (rebuild the builder stage from its base; remove the cache folder for a cold start),
# REFRESH_BASE=1 (debootstrap again), MIRROR / SECURITY_MIRROR (instead of the host's apt mirrors),
# SOURCE=head (build the last commit rather than the work tree).
set -euo pipefail

T0=$(date +%s)
cd "$(dirname "$0")/.."
REPO=$(pwd)

IMAGE=${IMAGE:-localhost/specula:test}
BUILDER_IMAGE=${IMAGE%:*}-builder:${IMAGE##*:}
JOBS=${JOBS:-$(nproc)}
CACHE=${SPECULA_DOCKER_CACHE:-/var/cache/specula-docker}
SUITE=bookworm
BASE_FULL=docker.io/library/debian:$SUITE
BASE_SLIM=docker.io/library/debian:$SUITE-slim
SCENES=()  # every bundled scene, POSTed to /v1/render (two of them have image textures)
for f in scenes/*.json; do SCENES+=("$(basename "$f")"); done
EXR_SCENE=two_mirrors.json                    # also asked for as EXR
MAX_IMAGE_MIB=${MAX_IMAGE_MIB:-420}           # the image may not be larger
INFLIGHT_SCENE=two_mirrors_aa.json            # rendering when SIGTERM arrives
LIVENESS_PATH=/healthz   # what `specula healthcheck` asks by default

STEP="start"
WORK=""
SERVER_PID=""      # the unshare process (waited on)
SERVER_HOST_PID="" # specula serve itself, pid 1 of its own pid namespace (signalled)
CURL_PID=""
MOUNTS=()          # mounted by this script, unmounted in reverse order
IMAGE_MOUNTED=0

elapsed() { local s=$(( $(date +%s) - T0 )); printf '%d:%02d' $((s / 60)) $((s % 60)); }
step() { STEP="$*"; printf '\n==> [%s] %s\n' "$(elapsed)" "$*"; }
ok() { printf '    ok: %s\n' "$*"; }
die() { printf '\ntest-image: FAILED in step "%s": %s\n' "$STEP" "$*" >&2; exit 1; }
on_err() { printf '\ntest-image: FAILED in step "%s": command at line %s exited %s\n' "$STEP" "$1" "$2" >&2; }
trap 'on_err $LINENO $?' ERR

cleanup() {
  local rc=$?
  set +e
  trap - ERR
  if [ -n "$SERVER_PID" ] && kill -0 "$SERVER_PID" 2>/dev/null; then
    [ -z "$SERVER_HOST_PID" ] || kill -KILL "$SERVER_HOST_PID" 2>/dev/null
    kill -TERM "$SERVER_PID" 2>/dev/null; sleep 1   # unshare --kill-child takes the server along
    kill -KILL "$SERVER_PID" 2>/dev/null; wait "$SERVER_PID" 2>/dev/null
  fi
  [ -z "$CURL_PID" ] || kill "$CURL_PID" 2>/dev/null
  local i
  for (( i=${#MOUNTS[@]}-1; i>=0; i-- )); do
    umount -R "${MOUNTS[i]}" 2>/dev/null || umount -R -l "${MOUNTS[i]}" 2>/dev/null \
      || echo "test-image: could not unmount ${MOUNTS[i]}" >&2
  done
  [ "$IMAGE_MOUNTED" = 1 ] && { podman image unmount "$IMAGE" >/dev/null || echo "test-image: podman image unmount $IMAGE failed" >&2; }
  cd /
  if [ -n "$WORK" ]; then
    if findmnt -rn -o TARGET | grep "^$WORK/" >/dev/null; then
      echo "test-image: something is still mounted under $WORK; left it in place" >&2
    else
      rm -rf "$WORK"
    fi
  fi
  if [ $rc -eq 0 ]; then echo "test-image: PASSED in $(elapsed)"; else echo "test-image: FAILED after $(elapsed)" >&2; fi
  exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT TERM

[ "$(id -u)" -eq 0 ] || die "run as root (debootstrap, podman image mount and chroot need it)"
WORK=$(mktemp -d /tmp/specula-docker-test.XXXXXX)

# --------------------------------------------------------------------------------------------------
step "1/8 host tools"
need=()
command -v podman >/dev/null || need+=(podman)
command -v crun >/dev/null || need+=(crun)
command -v debootstrap >/dev/null || need+=(debootstrap)
command -v curl >/dev/null || need+=(curl)
command -v python3 >/dev/null || need+=(python3)
[ -e /usr/share/keyrings/debian-archive-keyring.gpg ] || need+=(debian-archive-keyring)
if [ ${#need[@]} -gt 0 ]; then
  echo "    installing ${need[*]}"
  DEBIAN_FRONTEND=noninteractive apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${need[@]}" uidmap \
    || die "apt-get install ${need[*]} failed"
fi
ok "podman $(podman --version | awk '{print $3}'), $(debootstrap --version | head -n1)"

# --------------------------------------------------------------------------------------------------
step "2/8 podman store under $CACHE"
mkdir -p "$CACHE/containers"
driver=${STORAGE_DRIVER:-auto}
if [ "$driver" = auto ]; then
  # Native overlay when the kernel lets root mount it here, else vfs (slow: a full copy per layer).
  p="$WORK/ovl"; mkdir -p "$p"/{l,u,w,m}
  if mount -t overlay overlay -o "lowerdir=$p/l,upperdir=$p/u,workdir=$p/w" "$p/m" 2>/dev/null; then
    umount "$p/m"; driver=overlay
  else
    driver=vfs
  fi
fi
export CONTAINERS_STORAGE_CONF="$CACHE/containers/storage.conf"
export CONTAINERS_REGISTRIES_CONF="$CACHE/containers/registries.conf"
cat > "$CONTAINERS_STORAGE_CONF" <<EOF
# Written by docker/test-image.sh: a store of its own, so the host's podman setup is left alone.
[storage]
driver = "$driver"
graphroot = "$CACHE/storage-$driver"
runroot = "/run/specula-docker/$driver"
EOF
cat > "$CONTAINERS_REGISTRIES_CONF" <<'EOF'
# Written by docker/test-image.sh: short names (FROM debian:bookworm) mean docker.io, where the
# imported base images are tagged; nothing is ever pulled (podman build --pull=never).
unqualified-search-registries = ["docker.io"]
short-name-mode = "permissive"
EOF
podman info --format '{{.Store.GraphDriverName}} {{.Store.GraphRoot}}' >/dev/null \
  || die "podman does not start with storage driver $driver (try STORAGE_DRIVER=vfs)"
ok "driver $driver, graphroot $CACHE/storage-$driver"

# --------------------------------------------------------------------------------------------------
step "3/8 base images ($BASE_FULL, $BASE_SLIM)"

# The mirror the host's apt uses: deb822 *.sources first, then one-line sources.list files.
read_mirrors() {
  local f
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    awk -v suite="$SUITE" '
      function flush() {
        if (types ~ /(^| )deb( |$)/ && enabled != "no" && uris != "") {
          split(uris, u, " "); n = split(suites, s, " ")
          for (i = 1; i <= n; i++) {
            if (s[i] == suite) print "main", u[1]
            else if (s[i] == suite "-security") print "security", u[1]
            else if (s[i] !~ /-security$/) print "other", u[1]
          }
        }
        types = uris = suites = enabled = ""
      }
      /^[ \t]*#/ { next }
      /^[ \t]*$/ { flush(); next }
      { key = tolower($1); sub(/:$/, "", key); $1 = ""; sub(/^[ \t]+/, "")
        if (key == "types") types = $0; else if (key == "uris") uris = $0
        else if (key == "suites") suites = $0; else if (key == "enabled") enabled = tolower($0) }
      END { flush() }' "$f"
  done
  for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
    [ -f "$f" ] || continue
    sed -e 's/#.*//' -e 's/\[[^]]*\]//' "$f" | awk -v suite="$SUITE" '$1 == "deb" && NF >= 3 {
      if ($3 == suite) print "main", $2
      else if ($3 == suite "-security") print "security", $2
      else if ($3 !~ /-security$/) print "other", $2 }'
  done
}
mirrors=$(read_mirrors)
MIRROR=${MIRROR:-$(awk '$1 == "main" {print $2; exit}' <<<"$mirrors")}
MIRROR=${MIRROR:-$(awk '$1 == "other" {print $2; exit}' <<<"$mirrors")}
SECURITY_MIRROR=${SECURITY_MIRROR:-$(awk '$1 == "security" {print $2; exit}' <<<"$mirrors")}
[ -n "$MIRROR" ] || die "found no Debian mirror in /etc/apt/sources.list.d/*.sources or sources.list (set MIRROR=)"
ok "mirror $MIRROR${SECURITY_MIRROR:+, security $SECURITY_MIRROR}"

arch=$(dpkg --print-architecture)
TAR_FULL="$CACHE/debian-$SUITE-$arch.tar"
TAR_SLIM="$CACHE/debian-$SUITE-slim-$arch.tar"
INFO="$CACHE/debian-$SUITE-$arch.info"
want_info="suite=$SUITE mirror=$MIRROR security=$SECURITY_MIRROR"

if [ "${REFRESH_BASE:-0}" != 1 ] && [ -s "$TAR_FULL" ] && [ -s "$TAR_SLIM" ] && [ "$(head -n1 "$INFO" 2>/dev/null)" = "$want_info" ]; then
  ok "cached rootfs tarballs from $(sed -n 2p "$INFO")"
else
  rootfs="$WORK/rootfs"
  echo "    debootstrap --variant=minbase $SUITE from $MIRROR (a few minutes, once)"
  debootstrap --variant=minbase --components=main --keyring=/usr/share/keyrings/debian-archive-keyring.gpg \
    "$SUITE" "$rootfs" "$MIRROR" > "$WORK/debootstrap.log" 2>&1 \
    || { tail -n 30 "$WORK/debootstrap.log" >&2; die "debootstrap failed (log above)"; }

  # What Debian's official images add on top of a minbase debootstrap.
  rm -f "$rootfs/etc/apt/sources.list"
  {
    printf 'Types: deb\nURIs: %s\nSuites: %s %s-updates\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' \
      "$MIRROR" "$SUITE" "$SUITE"
    [ -z "$SECURITY_MIRROR" ] || printf '\nTypes: deb\nURIs: %s\nSuites: %s-security\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' \
      "$SECURITY_MIRROR" "$SUITE"
  } > "$rootfs/etc/apt/sources.list.d/debian.sources"
  cat > "$rootfs/etc/apt/apt.conf.d/docker-clean" <<'EOF'
DPkg::Post-Invoke { "rm -f /var/cache/apt/archives/*.deb /var/cache/apt/archives/partial/*.deb /var/cache/apt/*.bin || true"; };
APT::Update::Post-Invoke { "rm -f /var/cache/apt/archives/*.deb /var/cache/apt/archives/partial/*.deb /var/cache/apt/*.bin || true"; };
Dir::Cache::pkgcache "";
Dir::Cache::srcpkgcache "";
EOF
  echo 'Acquire::Languages "none";' > "$rootfs/etc/apt/apt.conf.d/docker-no-languages"
  echo 'Acquire::GzipIndexes "true";' > "$rootfs/etc/apt/apt.conf.d/docker-gzip-indexes"
  echo 'Apt::AutoRemove::SuggestsImportant "false";' > "$rootfs/etc/apt/apt.conf.d/docker-autoremove-suggests"
  printf '#!/bin/sh\nexit 101\n' > "$rootfs/usr/sbin/policy-rc.d"; chmod 755 "$rootfs/usr/sbin/policy-rc.d"
  rm -rf "$rootfs"/var/lib/apt/lists/* "$rootfs"/var/cache/apt/*.bin "$rootfs"/var/cache/apt/archives/*.deb \
         "$rootfs"/var/log/bootstrap.log "$rootfs/etc/resolv.conf" "$rootfs/etc/hostname"
  : > "$rootfs/etc/machine-id"

  make_tar() {  # ROOTFS OUT
    tar --numeric-owner --xattrs -C "$1" --exclude='./proc/*' --exclude='./sys/*' --exclude='./dev/*' \
      --exclude='./run/*' --exclude='./tmp/*' -cf "$2.tmp" . && mv "$2.tmp" "$2"
  }
  make_tar "$rootfs" "$TAR_FULL"

  # -slim: as Debian's, no documentation, manuals or translations (now or from later installs).
  cat > "$rootfs/etc/dpkg/dpkg.cfg.d/docker" <<'EOF'
path-exclude /usr/share/doc/*
path-include /usr/share/doc/*/copyright
path-exclude /usr/share/man/*
path-exclude /usr/share/groff/*
path-exclude /usr/share/info/*
path-exclude /usr/share/lintian/*
path-exclude /usr/share/linda/*
path-exclude /usr/share/locale/*
path-include /usr/share/locale/locale.alias
EOF
  find "$rootfs/usr/share/doc" -mindepth 1 -not -name copyright -not -type d -delete
  find "$rootfs/usr/share/doc" -mindepth 1 -type d -empty -delete
  rm -rf "$rootfs"/usr/share/{man,groff,info,lintian,linda}/*
  find "$rootfs/usr/share/locale" -mindepth 1 -maxdepth 1 -not -name locale.alias -exec rm -rf {} +
  make_tar "$rootfs" "$TAR_SLIM"
  rm -rf "$rootfs"
  printf '%s\n%s\n' "$want_info" "$(date -u +%Y-%m-%dT%H:%MZ)" > "$INFO"
  ok "debootstrapped and cached in $CACHE"
fi

import_base() {  # TARBALL NAME
  local sum cur
  sum=$(sha256sum "$1" | cut -c1-64)
  cur=$(podman image inspect --format '{{index .Labels "org.specula.rootfs-sha256"}}' "$2" 2>/dev/null || true)
  if [ "$cur" = "$sum" ]; then ok "$2 already imported"; return; fi
  podman import -q \
    --change 'ENV PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin' \
    --change 'CMD ["bash"]' --change "LABEL org.specula.rootfs-sha256=$sum" \
    --message "debootstrap --variant=minbase $SUITE ($MIRROR)" "$1" "$2" >/dev/null \
    || die "podman import $1 as $2 failed"
  ok "imported $2"
}
import_base "$TAR_FULL" "$BASE_FULL"
import_base "$TAR_SLIM" "$BASE_SLIM"

# --------------------------------------------------------------------------------------------------
step "4/8 podman build $IMAGE (builder stage builds and runs the ${BUILDER_TESTS:-accuracy} tests)"
build_args=(--pull=never --network host --format docker --build-arg "JOBS=$JOBS" -f docker/Dockerfile)
# The accuracy tests (known answers) prove the binary built in the image renders right; the unit
# tests ran on the same sources before this (scripts/test.sh), and building them again in the image
# would cost minutes of .ci/run. BUILDER_TESTS="unit|accuracy" is the Dockerfile's own default.
builder_tests=${BUILDER_TESTS:-accuracy}
builder_targets="specula"
for label in ${builder_tests//|/ }; do builder_targets+=" ${label}_tests"; done
build_args+=(--build-arg "BUILD_TARGETS=$builder_targets" --build-arg "TEST_LABELS=$builder_tests")
build_args+=(--isolation "${ISOLATION:-chroot}")
no_cache=(); [ "${NO_CACHE:-0}" != 1 ] || no_cache=(--no-cache)
# Build from a snapshot of the work tree taken now (without what .dockerignore leaves out anyway),
# so that edits made while the build runs can't mix two states of the sources into one image;
# SOURCE=head takes the last commit instead (git archive HEAD), whatever the work tree holds.
ctx="$WORK/context"; mkdir -p "$ctx"
if [ "${SOURCE:-worktree}" = head ]; then
  git -C "$REPO" archive --format=tar HEAD | tar -C "$ctx" -xf - || die "git archive HEAD failed"
  ok "build context: git HEAD $(git -C "$REPO" rev-parse --short HEAD) ($(du -sh "$ctx" | cut -f1))"
else
  tar -C "$REPO" --exclude=./.git --exclude='./build*' --exclude=./out -cf - . | tar -C "$ctx" -xf - \
    || die "cannot snapshot $REPO into $ctx"
  ok "build context: snapshot of the work tree $REPO ($(du -sh "$ctx" | cut -f1))"
fi
# One fixed mtime for every file: podman's layer cache keys on mtimes too, and an unchanged
# install-deps.sh (worktree or commit, touched or not) should not reinstall the build dependencies.
find "$ctx" -exec touch -h -d @946684800 {} +
cd "$ctx"
image_id() { podman image inspect --format '{{.Id}}' "$1" 2>/dev/null || true; }
old_ids="$(image_id "$IMAGE") $(image_id "$BUILDER_IMAGE")"
b0=$(date +%s)
# The builder stage is tagged too (a second, fully cached pass), so that the layer cache survives
# and the previous run's images can be removed instead of piling up untagged in the store.
podman build "${build_args[@]}" "${no_cache[@]}" --target builder -t "$BUILDER_IMAGE" . 2>&1 | tee "$WORK/build.log" | sed -u 's/^/    | /' \
  || die "podman build (builder stage: build and tests) failed; its output is above"
podman build "${build_args[@]}" -t "$IMAGE" . 2>&1 | tee -a "$WORK/build.log" | sed -u 's/^/    | /' \
  || die "podman build (runtime stage) failed; its output is above"
ok "built in $(( $(date +%s) - b0 )) s"
new_ids=" $(image_id "$IMAGE") $(image_id "$BUILDER_IMAGE") "
for id in $old_ids; do
  [[ "$new_ids" == *" $id "* ]] || podman rmi "$id" >/dev/null 2>&1 || true
done

# --------------------------------------------------------------------------------------------------
step "5/8 image configuration"
cfg() { podman image inspect --format "$1" "$IMAGE"; }
user=$(cfg '{{.Config.User}}')
[ "$user" = specula ] || die "image user is '$user', expected specula"
entrypoint_json=$(cfg '{{json .Config.Entrypoint}}')
[ "$entrypoint_json" = '["specula","serve"]' ] || die "entrypoint is $entrypoint_json"
cfg '{{json .Config.ExposedPorts}}' | grep '"8080/tcp"' >/dev/null || die "8080/tcp is not exposed"
cfg '{{json .Config.Volumes}}' | grep '"/var/lib/specula"' >/dev/null || die "/var/lib/specula is not a volume"
health_json=$(cfg '{{json .Config.Healthcheck.Test}}')
[ "$health_json" = '["CMD","specula","healthcheck"]' ] || die "healthcheck is $health_json (built without --format docker?)"
workdir=$(cfg '{{.Config.WorkingDir}}')
mapfile -t IMAGE_ENV < <(podman image inspect --format '{{range .Config.Env}}{{println .}}{{end}}' "$IMAGE" | sed '/^$/d')
for want in SPECULA_DATA_DIR=/var/lib/specula SPECULA_PORT=8080 SPECULA_HOST=0.0.0.0 \
            SPECULA_ASSETS_DIR=/usr/local/share/specula/scenes; do
  printf '%s\n' "${IMAGE_ENV[@]}" | grep -x "$want" >/dev/null || die "image env lacks $want"
done
printf '%s\n' "${IMAGE_ENV[@]}" | grep '^PATH=' >/dev/null || die "image env has no PATH"
ok "user specula, entrypoint $entrypoint_json, 8080/tcp, volume /var/lib/specula, healthcheck $health_json"
ok "env: ${IMAGE_ENV[*]}"

# --------------------------------------------------------------------------------------------------
step "6/8 runtime stage contents (podman image mount, chroot)"
mnt=$(podman image mount "$IMAGE") || die "podman image mount failed"
IMAGE_MOUNTED=1
[ -d "$mnt" ] || die "podman image mount gave '$mnt'"

# Checks on the image's own files, before anything is mounted over them.
[ -x "$mnt/usr/local/bin/specula" ] || die "no /usr/local/bin/specula"
for f in usr/bin/gcc usr/bin/g++ usr/bin/c++ usr/bin/cmake usr/bin/ninja usr/include/embree3; do
  [ ! -e "$mnt/$f" ] || die "runtime image contains /$f (a build tool or header)"
done
[ -s "$mnt/usr/local/share/specula/runtime-packages.txt" ] || die "no runtime package list in the image"
for s in "${SCENES[@]}"; do [ -s "$mnt/usr/local/share/specula/scenes/$s" ] || die "scene $s missing from the image"; done
[ -d "$mnt/usr/local/share/specula/scenes/assets" ] || die "scene assets missing from the image"
pw=$(grep '^specula:' "$mnt/etc/passwd") || die "no user specula in the image's /etc/passwd"
SPEC_UID=$(cut -d: -f3 <<<"$pw"); SPEC_GID=$(cut -d: -f4 <<<"$pw")
[ "$SPEC_UID" -ne 0 ] || die "user specula is uid 0"
[ "$(stat -c %u:%g "$mnt/var/lib/specula")" = "$SPEC_UID:$SPEC_GID" ] || die "/var/lib/specula is not owned by specula"
ok "binary, scenes, package list ($(wc -l < "$mnt/usr/local/share/specula/runtime-packages.txt") packages), no toolchain; specula is $SPEC_UID:$SPEC_GID and owns /var/lib/specula"

# A read-only view of the image, with fresh tmpfs where a container would have writable space, so
# that nothing this test runs can write into the image's layers.
root="$WORK/root"; mkdir -p "$root"
mount --bind "$mnt" "$root" && MOUNTS+=("$root")
mount -o remount,bind,ro "$root" || die "cannot remount the image view read-only"
mount -t proc proc "$root/proc" 2>/dev/null || mount --rbind /proc "$root/proc" || die "cannot mount /proc in the chroot"
MOUNTS+=("$root/proc")
mount -t tmpfs -o mode=755,size=1m tmpfs "$root/dev" && MOUNTS+=("$root/dev")
for d in null zero random urandom; do
  touch "$root/dev/$d" && mount --bind "/dev/$d" "$root/dev/$d" && MOUNTS+=("$root/dev/$d")
done
mount -t tmpfs -o mode=1777,size=256m tmpfs "$root/tmp" && MOUNTS+=("$root/tmp")
mount -t tmpfs -o "mode=750,uid=$SPEC_UID,gid=$SPEC_GID,size=256m" tmpfs "$root/var/lib/specula" \
  && MOUNTS+=("$root/var/lib/specula")

# Runs a command in the image as its user, with only the image's environment (plus extra NAME=VALUE
# words given before --): what `podman run` would do, except that the working directory is / (the
# image has no tool to change it after chroot; the server uses absolute folders only).
# image_cmd sets CMD to that command line (so that `"${CMD[@]}" &` gives the server's own pid:
# env and chroot exec, no shell stays in between); in_image runs it.
image_cmd() {
  local extra=()
  while [ $# -gt 0 ] && [ "$1" != -- ]; do extra+=("$1"); shift; done
  shift
  CMD=(/usr/bin/env -i "${IMAGE_ENV[@]}" "${extra[@]}"
       /usr/sbin/chroot --userspec="$SPEC_UID:$SPEC_GID" --groups="$SPEC_GID" "$root" "$@")
}
in_image() { image_cmd "$@"; "${CMD[@]}"; }

# The image has no ldd (no shell at all): its own loader lists what the binary resolves to.
listing=$(chroot "$root" /lib64/ld-linux-x86-64.so.2 --list /usr/local/bin/specula) || die "the image's loader cannot list the binary's libraries"
missing=$(grep 'not found' <<<"$listing" || true)
[ -z "$missing" ] || die "libraries missing in the runtime image: $missing"
[ ! -e "$mnt/bin/sh" ] && [ ! -e "$mnt/usr/bin/apt-get" ] || die "the runtime image has a shell or apt"
ok "the loader resolves all $(grep -c '=>' <<<"$listing") libraries; no shell, no apt"

cat > "$WORK/png_check.py" <<'EOF'
# png_check.py FILE WIDTH HEIGHT: a complete, valid PNG (signature, chunk CRCs, IHDR, IDAT inflates
# to exactly the rows, IEND) of that size, not one flat colour. Prints WxH and the channel count.
import struct, sys, zlib
path, want_w, want_h = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
data = open(path, "rb").read()
if data[:8] != b"\x89PNG\r\n\x1a\n":
    sys.exit(f"{path}: not a PNG (starts {data[:16]!r})")
pos, ihdr, idat, seen_end = 8, None, b"", False
while pos < len(data):
    if pos + 12 > len(data):
        sys.exit(f"{path}: truncated chunk at byte {pos}")
    length, kind = struct.unpack(">I4s", data[pos:pos + 8])
    body = data[pos + 8:pos + 8 + length]
    (crc,) = struct.unpack(">I", data[pos + 8 + length:pos + 12 + length])
    if zlib.crc32(kind + body) & 0xFFFFFFFF != crc:
        sys.exit(f"{path}: bad CRC in chunk {kind!r}")
    if kind == b"IHDR": ihdr = body
    elif kind == b"IDAT": idat += body
    elif kind == b"IEND": seen_end = True; break
    pos += 12 + length
if ihdr is None or not seen_end:
    sys.exit(f"{path}: no IHDR or no IEND")
w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", ihdr)
if (w, h) != (want_w, want_h):
    sys.exit(f"{path}: {w}x{h}, expected {want_w}x{want_h}")
channels = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}[ctype]
if interlace != 0 or depth != 8:
    print(f"{w}x{h} depth {depth} interlace {interlace} (pixels not inspected)"); sys.exit(0)
raw = zlib.decompress(idat)
stride = w * channels
if len(raw) != h * (stride + 1):
    sys.exit(f"{path}: IDAT inflates to {len(raw)} bytes, expected {h * (stride + 1)}")
prev, rows = bytearray(stride), []
for y in range(h):                      # undo the PNG row filters
    f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
    for i in range(stride):
        a = line[i - channels] if i >= channels else 0
        b, c = prev[i], (prev[i - channels] if i >= channels else 0)
        if f == 1: line[i] = (line[i] + a) & 255
        elif f == 2: line[i] = (line[i] + b) & 255
        elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
        elif f == 4:
            p = a + b - c; pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        elif f != 0: sys.exit(f"{path}: bad filter {f} in row {y}")
    rows.append(bytes(line)); prev = line
pixels = {r[i:i + channels] for r in rows[::7] for i in range(0, stride, channels * 7)}
if len(pixels) < 16:
    sys.exit(f"{path}: nearly flat image ({len(pixels)} distinct sampled colours)")
print(f"{w}x{h}, {channels} channels, {len(pixels)} distinct sampled colours")
EOF
scene_size() { python3 -c 'import json,sys; i=json.load(open(sys.argv[1]))["image"]; print(i["width"], i["height"])' "$1"; }

read -r w h < <(scene_size "$ctx/scenes/two_mirrors.json")
in_image -- specula render /usr/local/share/specula/scenes/two_mirrors.json -o /tmp/cli.png \
  > "$WORK/render.log" 2>&1 || { cat "$WORK/render.log" >&2; die "specula render in the image failed"; }
ok "specula render two_mirrors.json: $(python3 "$WORK/png_check.py" "$root/tmp/cli.png" "$w" "$h") ($(tr '\r' '\n' < "$WORK/render.log" | grep '^rendered:' | tail -n1))"

# --------------------------------------------------------------------------------------------------
step "7/8 entrypoint as pid 1 in a chroot, user specula: /readyz, POST /v1/render, HEALTHCHECK, SIGTERM"
in_image -- specula serve --help > "$WORK/serve-help.txt" 2>&1 \
  || { cat "$WORK/serve-help.txt" >&2; die "this build's specula has no working 'serve' command"; }
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
base="http://127.0.0.1:$port"
# The image's entrypoint and environment as they are, bound to loopback on a free port for the test,
# run as a container runs it: pid 1 of a new pid namespace (pid 1 gets no default signal actions,
# so this shows that SIGTERM is really handled), its own /proc, the image's user and workdir.
mapfile -t entrypoint < <(cfg '{{range .Config.Entrypoint}}{{println .}}{{end}}' | sed '/^$/d')
image_cmd SPECULA_HOST=127.0.0.1 "SPECULA_PORT=$port" -- "${entrypoint[@]}"
unshare --pid --fork --kill-child --mount-proc="$root/proc" "${CMD[@]}" > "$WORK/serve.log" 2>&1 &
SERVER_PID=$!
deadline=$(( $(date +%s) + 60 ))
until curl -fsS -o /dev/null --max-time 2 "$base/readyz" 2>/dev/null; do
  kill -0 "$SERVER_PID" 2>/dev/null || { cat "$WORK/serve.log" >&2; die "specula serve exited before it was ready (log above)"; }
  [ "$(date +%s)" -lt "$deadline" ] || { cat "$WORK/serve.log" >&2; die "no 200 from $base/readyz within 60 s"; }
  sleep 0.2
done
SERVER_HOST_PID=$(pgrep -P "$SERVER_PID" | head -n1)
[ -n "$SERVER_HOST_PID" ] || die "cannot find the server under unshare (pid $SERVER_PID)"
nspid=$(awk '/^NSpid:/ {print $NF}' "/proc/$SERVER_HOST_PID/status")
srv_uid=$(awk '/^Uid:/ {print $2}' "/proc/$SERVER_HOST_PID/status")
srv_cmd=$(tr '\0' ' ' < "/proc/$SERVER_HOST_PID/cmdline")
ok "ready on $base: '${srv_cmd% }', host pid $SERVER_HOST_PID = pid $nspid of its namespace, uid $srv_uid"
[ "$srv_uid" = "$SPEC_UID" ] || die "the server runs as uid $srv_uid, not specula ($SPEC_UID)"
[ "$nspid" = 1 ] || die "the server is not pid 1 of its namespace"
curl -fsS -o /dev/null --max-time 5 "$base$LIVENESS_PATH" || die "GET $LIVENESS_PATH failed"
ok "GET $LIVENESS_PATH 200, GET /readyz 200"
# The web page and the bundled scenes it offers, from the image.
page=$(curl -fsS --max-time 5 -H 'Accept: text/html' "$base/") || die "GET / (text/html) failed"
grep -q '<script src="/ui/app.js">' <<<"$page" || die "GET / for a browser is not the web page"
curl -fsS -o /dev/null --max-time 5 "$base/ui/app.js" || die "GET /ui/app.js failed"
listed=$(curl -fsS --max-time 5 "$base/v1/scenes") || die "GET /v1/scenes failed"
for s in "${SCENES[@]}"; do
  grep -q "\"name\":\"${s%.json}\"" <<<"$listed" || die "GET /v1/scenes does not list ${s%.json}: $listed"
done
ok "GET / serves the web page; /v1/scenes lists the ${#SCENES[@]} bundled scenes"

for s in "${SCENES[@]}"; do
  read -r w h < <(scene_size "$ctx/scenes/$s")
  t=$(date +%s.%N)
  meta=$(curl -sS -o "$WORK/${s%.json}.png" -w '%{http_code} %{content_type}' --max-time 300 \
           -H 'Content-Type: application/json' --data-binary "@$ctx/scenes/$s" "$base/v1/render") \
    || die "POST /v1/render $s: curl failed"
  code=${meta%% *}; ctype=${meta#* }
  [ "$code" = 200 ] || { head -c 2000 "$WORK/${s%.json}.png" >&2; echo >&2; die "POST /v1/render $s answered $code"; }
  [[ "$ctype" == image/png* ]] || die "POST /v1/render $s: Content-Type '$ctype'"
  info=$(python3 "$WORK/png_check.py" "$WORK/${s%.json}.png" "$w" "$h") || die "POST /v1/render $s: invalid PNG"
  ok "POST /v1/render $s: 200 image/png, $info, $(python3 -c "import time; print(f'{time.time() - $t:.1f}')") s"
done
# The EXR path: the same scene asked for as image/x-exr.
meta=$(curl -sS -o "$WORK/exr.exr" -w '%{http_code} %{content_type}' --max-time 300 -H 'Accept: image/x-exr' \
         -H 'Content-Type: application/json' --data-binary "@$ctx/scenes/$EXR_SCENE" "$base/v1/render") \
  || die "POST /v1/render $EXR_SCENE as EXR: curl failed"
[ "$meta" = "200 image/x-exr" ] || die "POST /v1/render $EXR_SCENE as EXR answered '$meta'"
[ "$(head -c 4 "$WORK/exr.exr" | od -An -tx1 | tr -d ' ')" = 762f3101 ] || die "the EXR answer is not an OpenEXR file"
ok "POST /v1/render $EXR_SCENE with Accept: image/x-exr: 200, OpenEXR, $(stat -c %s "$WORK/exr.exr") bytes"
# Finished jobs persist under SPECULA_DATA_DIR (the volume), written by the image's user.
[ -n "$(find "$root/var/lib/specula" -mindepth 1 -user "$SPEC_UID" -print -quit)" ] \
  || die "nothing written by specula under SPECULA_DATA_DIR=/var/lib/specula"
ok "SPECULA_DATA_DIR: $(find "$root/var/lib/specula" -type f | wc -l) files written by specula"

# The image's HEALTHCHECK, as a container engine would run it (exec form, in the container's env).
mapfile -t health < <(cfg '{{range .Config.Healthcheck.Test}}{{println .}}{{end}}' | sed '/^$/d')
[ "${health[0]}" = CMD ] || die "healthcheck is not exec form: ${health[*]}"
in_image "SPECULA_PORT=$port" -- "${health[@]:1}" > "$WORK/health.log" 2>&1 \
  || { cat "$WORK/health.log" >&2; die "HEALTHCHECK '${health[*]:1}' failed against the running server"; }
ok "HEALTHCHECK ${health[*]:1}: exit 0"

# SIGTERM while a render is running, as `docker stop` sends it: the image's SPECULA_GRACE_SECONDS
# lets the running job finish, and the server must be gone (exit 0) within docker's default 10 s.
curl -sS -o "$WORK/inflight.png" -w '%{http_code}' --max-time 120 -H 'Content-Type: application/json' \
  --data-binary "@$ctx/scenes/$INFLIGHT_SCENE" "$base/v1/render" > "$WORK/inflight.code" 2>&1 &
CURL_PID=$!
deadline=$(( $(date +%s) + 10 ))
until curl -fsS --max-time 2 "$base/metrics" 2>/dev/null | grep -E '^specula_jobs_running [1-9]' >/dev/null; do
  [ "$(date +%s)" -lt "$deadline" ] || { echo "    (did not see the job running in /metrics; SIGTERM anyway)"; break; }
  sleep 0.1
done
t_term=$(date +%s.%N)
kill -TERM "$SERVER_HOST_PID"
deadline=$(( $(date +%s) + 30 ))
while kill -0 "$SERVER_PID" 2>/dev/null; do
  [ "$(date +%s)" -lt "$deadline" ] || die "specula serve still running 30 s after SIGTERM"
  sleep 0.1
done
rc=0; wait "$SERVER_PID" || rc=$?
stop_s=$(python3 -c "import time; print(f'{time.time() - $t_term:.1f}')")
SERVER_PID=""; SERVER_HOST_PID=""
[ "$rc" -eq 0 ] || { tail -n 20 "$WORK/serve.log" >&2; die "specula serve exited $rc on SIGTERM, expected 0"; }
wait "$CURL_PID" || true
CURL_PID=""
inflight=$(cat "$WORK/inflight.code")
python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) < 10 else 1)" "$stop_s" \
  || die "the server took $stop_s s to stop: docker stop (10 s) would SIGKILL it"
ok "SIGTERM with a render in flight: exit 0 after $stop_s s; the in-flight POST got $inflight"
if in_image "SPECULA_PORT=$port" -- "${health[@]:1}" > /dev/null 2>&1; then
  die "HEALTHCHECK still succeeds with the server stopped"
fi
ok "HEALTHCHECK fails once the server is gone"

# --------------------------------------------------------------------------------------------------
step "8/8 image size"
size=$(cfg '{{.Size}}')
slim=$(podman image inspect --format '{{.Size}}' "$BASE_SLIM")
mib=$(( size / 1048576 ))
echo "image size: $mib MiB"
ok "$IMAGE: $size bytes ($(numfmt --to=iec "$size")); for comparison, $BASE_SLIM alone: $(numfmt --to=iec "$slim")"
[ "$mib" -le "$MAX_IMAGE_MIB" ] || die "the image is $mib MiB, over the bound of $MAX_IMAGE_MIB MiB"
echo "    use it: CONTAINERS_STORAGE_CONF=$CONTAINERS_STORAGE_CONF podman images"
