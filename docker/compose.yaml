# Specula render server with Docker Compose (or podman-compose), from the repository root:
#
#   docker compose -f docker/compose.yaml up --build -d
#   curl -sS -H 'Content-Type: application/json' --data-binary @scenes/two_mirrors.json \
#        -o two_mirrors.png http://localhost:8080/v1/render
#
# Server settings come from the shell that runs compose: each SPECULA_* name listed under
# `environment` without a value is passed on only when it is set there, so unset ones keep the
# server's defaults (`docker run --rm specula --help` lists them all).
services:
  specula:
    build:
      context: ..
      dockerfile: docker/Dockerfile
      args:
        JOBS: "${SPECULA_BUILD_JOBS:-2}"
    image: specula:latest
    ports:
      - "${SPECULA_PUBLISH:-8080}:8080"
    environment:
      # Set in the image: SPECULA_HOST=0.0.0.0, SPECULA_PORT=8080, SPECULA_DATA_DIR=/var/lib/specula,
      # SPECULA_ASSETS_DIR=/usr/local/share/specula/scenes. Changing SPECULA_PORT here needs the
      # `ports` mapping changed to match.
      SPECULA_GRACE_SECONDS: "25"   # fits stop_grace_period below
      SPECULA_WORKERS:
      SPECULA_THREADS:
      SPECULA_QUEUE:
      SPECULA_MAX_BODY_BYTES:
      SPECULA_MAX_PIXELS:
      SPECULA_MAX_SPP:
      SPECULA_MAX_DEPTH:
      SPECULA_MAX_TRIANGLES:
      SPECULA_JOB_TIME_LIMIT:
      SPECULA_KEEP_FINISHED:
      SPECULA_API_TOKEN:
      SPECULA_CORS_ORIGIN:
    volumes:
      - specula-data:/var/lib/specula
    # The server writes only to its data volume and /tmp.
    read_only: true
    tmpfs:
      - /tmp
    cap_drop:
      - ALL
    security_opt:
      - no-new-privileges:true
    # On SIGTERM the server refuses new jobs and gives running ones SPECULA_GRACE_SECONDS to finish.
    stop_grace_period: 30s
    restart: unless-stopped
    # The image's HEALTHCHECK (`specula healthcheck`, GET /healthz) applies as is.

volumes:
  specula-data:
