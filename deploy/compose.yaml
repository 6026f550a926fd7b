# Production layout: nginx terminates TLS in front of one Specula server (docs/deploy.md).
# From the repository root, with a certificate and key in deploy/certs/tls.crt and tls.key:
#
#   docker compose -f deploy/compose.yaml up --build -d
#   curl -sS --data-binary @scenes/two_mirrors.json -H 'Content-Type: application/json' \
#        -o two_mirrors.png https://your.host/v1/render
#
# Only nginx publishes ports (80 redirects to 443); the server is reachable from nginx alone.
# The server's settings pass on from the shell as in docker/compose.yaml.
services:
  specula:
    build:
      context: ..
      dockerfile: docker/Dockerfile
      args:
        JOBS: "${SPECULA_BUILD_JOBS:-2}"
    image: specula:latest
    expose:
      - "8080"
    environment:
      SPECULA_GRACE_SECONDS: "25"
      SPECULA_WORKERS:
      SPECULA_THREADS:
      SPECULA_QUEUE:
      SPECULA_MAX_BODY_BYTES:    # keep nginx's client_max_body_size in step
      SPECULA_MAX_PIXELS:
      SPECULA_MAX_SPP:
      SPECULA_JOB_TIME_LIMIT:    # keep nginx's proxy_read_timeout above it
      SPECULA_KEEP_FINISHED:
      SPECULA_API_TOKEN:
    volumes:
      - specula-data:/var/lib/specula
    read_only: true
    tmpfs:
      - /tmp
    cap_drop:
      - ALL
    security_opt:
      - no-new-privileges:true
    stop_grace_period: 30s
    restart: unless-stopped

  nginx:
    image: nginx:1.22
    depends_on:
      - specula
    ports:
      - "${SPECULA_HTTP_PORT:-80}:80"
      - "${SPECULA_HTTPS_PORT:-443}:443"
    volumes:
      - ./nginx/specula.conf:/etc/nginx/conf.d/default.conf:ro
      - ./certs:/etc/nginx/certs:ro
    restart: unless-stopped

volumes:
  specula-data:
