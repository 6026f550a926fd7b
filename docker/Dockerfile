# Specula render server image. Build from the repository root:
#
#   docker build -f docker/Dockerfile -t specula .
#   docker run --rm -p 8080:8080 -v specula-data:/var/lib/specula specula
#
# Two stages on Debian 12:
# - builder: installs the build dependencies with scripts/install-deps.sh (the same list the README
#   and CI use), builds the `specula` executable and the unit and accuracy tests (Release, Ninja),
#   runs those tests, and derives the runtime package list from the binary (docker/runtime-packages.sh:
#   ldd + dpkg -S), so the runtime stage installs exactly what the executable links against.
# - runtime: debian:bookworm-slim plus that list, the executable, the bundled scenes, and a
#   non-root user. No compiler, no headers, no test binaries.
#
# docker/test-image.sh builds this file with podman on a machine without a container registry
# (debootstrap-made base images imported under these same names) and checks the result.

ARG DEBIAN_IMAGE=debian:bookworm
ARG DEBIAN_SLIM_IMAGE=debian:bookworm-slim

# --------------------------------------------------------------------------------------------------
FROM ${DEBIAN_IMAGE} AS builder

ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /src

# The dependency layer depends on the install list alone, so editing the sources keeps it cached.
COPY scripts/install-deps.sh scripts/install-deps.sh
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

# The runtime stage's packages, derived from the binary (fails on a library no package owns).
RUN mkdir -p /out \
 && docker/runtime-packages.sh build/server/specula > /out/runtime-packages.txt \
 && dpkg-query -W -f='${Package}=${Version}\n' $(cat /out/runtime-packages.txt) > /out/runtime-packages.versions \
 && echo "runtime packages ($(wc -l < /out/runtime-packages.txt)):" && tr '\n' ' ' < /out/runtime-packages.txt && echo \
 && cp build/server/specula /out/specula

# --------------------------------------------------------------------------------------------------
FROM ${DEBIAN_SLIM_IMAGE} AS runtime

ARG SPECULA_UID=10001

COPY --from=builder /out/runtime-packages.txt /out/runtime-packages.versions /usr/local/share/specula/
RUN export DEBIAN_FRONTEND=noninteractive \
 && apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends $(cat /usr/local/share/specula/runtime-packages.txt) \
 && apt-get clean \
 && rm -rf /var/lib/apt/lists/* /var/cache/apt/*.bin /var/log/apt /var/log/dpkg.log

RUN groupadd --system --gid "${SPECULA_UID}" specula \
 && useradd --system --uid "${SPECULA_UID}" --gid specula --home-dir /var/lib/specula \
      --no-create-home --shell /usr/sbin/nologin specula \
 && install -d -o specula -g specula -m 0750 /var/lib/specula

COPY --from=builder /out/specula /usr/local/bin/specula
COPY --from=builder /src/scenes /usr/local/share/specula/scenes

# Defaults for `specula serve` in a container: listen on every interface (the server's own default
# is loopback), keep finished jobs in the volume, resolve scene file references against the bundled
# scenes, and drain for 8 s on SIGTERM so that `docker stop`'s default 10 s ends with exit 0 rather
# than SIGKILL (give a longer --stop-timeout / stop_grace_period with a longer grace). Every other
# SPECULA_* setting (SPECULA_WORKERS, SPECULA_THREADS, SPECULA_QUEUE, SPECULA_MAX_*,
# SPECULA_JOB_TIME_LIMIT, SPECULA_KEEP_FINISHED, SPECULA_API_TOKEN, SPECULA_CORS_ORIGIN, ...) keeps
# the server's own default unless given with `-e`; `specula serve --help` lists them.
ENV SPECULA_HOST=0.0.0.0 \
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
