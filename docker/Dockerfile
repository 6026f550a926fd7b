# Specula render server image. Build from the repository root:
#
#   docker build -f docker/Dockerfile -t specula .
#   docker run --rm -p 8080:8080 -v specula-data:/var/lib/specula specula
#
# Two stages:
# - builder (Debian 12): installs the build dependencies with scripts/install-deps.sh (the same list
#   the README and CI use), builds the `specula` executable and the unit and accuracy tests
#   (Release, Ninja), runs those tests, and stages the runtime files: the shared-object closure of
#   the binary and of its image I/O module (docker/runtime-closure.sh: ldd, each library checked
#   against dpkg), copied as files; the module goes to /usr/local/lib/specula/, where the binary
#   looks for it (../lib/specula/ beside /usr/local/bin/).
# - runtime: from scratch, those files, the executable, the bundled scenes and a non-root user.
#   No shell, no package manager, no compiler, no headers, no test binaries, and none of the
#   libraries Debian's OpenImageIO package depends on but the binary never loads.
#
# docker/test-image.sh builds this file with podman on a machine without a container registry
# (debootstrap-made base images imported under these same names) and checks the result.

ARG DEBIAN_IMAGE=debian:bookworm

# --------------------------------------------------------------------------------------------------
FROM ${DEBIAN_IMAGE} AS builder

ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /src

# The dependency layer depends on the install list alone, so editing the sources keeps it cached.
COPY scripts/install-deps.sh scripts/fetch-httplib.sh scripts/debian-archive.sh scripts/
RUN SPECULA_DEPS=build ./scripts/install-deps.sh && rm -rf /var/lib/apt/lists/*

COPY . .

# Parallel jobs (2 suits a 2-core machine; raise it on a bigger one), the targets to build and the
# ctest labels to run. The flags match scripts/build.sh (Release, Ninja; -Werror is left to
# development builds); only the targets that the image and its tests need are built. RUN_TESTS=0
# skips the tests (not recommended).
ARG JOBS=2
ARG BUILD_TARGETS="specula unit_tests accuracy_tests"
ARG TEST_LABELS="unit|accuracy"
ARG RUN_TESTS=1

RUN cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release \
 && cmake --build build --parallel "${JOBS}" --target ${BUILD_TARGETS}

RUN if [ "${RUN_TESTS}" = 1 ]; then \
      ctest --test-dir build -L "${TEST_LABELS}" --output-on-failure --parallel "${JOBS}" --timeout 600 \
      || { echo "builder: the ${TEST_LABELS} tests failed" >&2; exit 1; }; \
    fi

# The runtime image's files, staged under /out/root: the shared-object closure of the binary
# (docker/runtime-closure.sh; each library checked to come from a Debian package, whose version and
# copyright file are recorded), the binary, the bundled scenes, a user and its data folder.
ARG SPECULA_UID=10001
RUN docker/runtime-closure.sh /out/root build/server/specula build/server/libspecula_imageio.so \
 && install -D -m 0755 build/server/specula /out/root/usr/local/bin/specula \
 && install -D -m 0644 build/server/libspecula_imageio.so /out/root/usr/local/lib/specula/libspecula_imageio.so \
 && mkdir -p /out/root/usr/local/share/specula /out/root/tmp /out/root/proc /out/root/dev /out/root/sys /out/data \
 && cp -a scenes /out/root/usr/local/share/specula/scenes \
 && chmod 1777 /out/root/tmp \
 && printf 'root:x:0:0:root:/root:/usr/sbin/nologin\nspecula:x:%s:%s:Specula:/var/lib/specula:/usr/sbin/nologin\n' \
      "${SPECULA_UID}" "${SPECULA_UID}" > /out/root/etc/passwd \
 && printf 'root:x:0:\nspecula:x:%s:\n' "${SPECULA_UID}" > /out/root/etc/group \
 && echo "runtime packages ($(wc -l < /out/root/usr/local/share/specula/runtime-packages.txt)):" \
 && tr '\n' ' ' < /out/root/usr/local/share/specula/runtime-packages.txt && echo

# --------------------------------------------------------------------------------------------------
# No base image: only what the binary loads. No shell, no package manager, no libraries that
# nothing loads.
FROM scratch AS runtime

ARG SPECULA_UID=10001
COPY --from=builder /out/root/ /
COPY --from=builder --chown=${SPECULA_UID}:${SPECULA_UID} /out/data/ /var/lib/specula/

# Defaults for `specula serve` in a container: listen on every interface (the server's own default
# is loopback), keep finished jobs in the volume, resolve scene file references against the bundled
# scenes, and drain for 8 s on SIGTERM so that `docker stop`'s default 10 s ends with exit 0 rather
# than SIGKILL (give a longer --stop-timeout / stop_grace_period with a longer grace). Every other
# SPECULA_* setting (SPECULA_WORKERS, SPECULA_THREADS, SPECULA_QUEUE, SPECULA_MAX_*,
# SPECULA_JOB_TIME_LIMIT, SPECULA_KEEP_FINISHED, SPECULA_API_TOKEN, SPECULA_CORS_ORIGIN, ...) keeps
# the server's own default unless given with `-e`; `specula serve --help` lists them.
ENV PATH=/usr/local/bin \
    SPECULA_HOST=0.0.0.0 \
    SPECULA_PORT=8080 \
    SPECULA_DATA_DIR=/var/lib/specula \
    SPECULA_ASSETS_DIR=/usr/local/share/specula/scenes \
    SPECULA_GRACE_SECONDS=8

USER specula
WORKDIR /var/lib/specula
VOLUME ["/var/lib/specula"]
EXPOSE 8080
STOPSIGNAL SIGTERM
# `specula healthcheck` GETs /healthz on 127.0.0.1:$SPECULA_PORT; no curl needed in the image.
HEALTHCHECK --interval=30s --timeout=5s --start-period=10s --retries=3 CMD ["specula", "healthcheck"]
ENTRYPOINT ["specula", "serve"]
