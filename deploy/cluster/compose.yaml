# Cluster mode on one Docker host (docs/cluster.md): PostgreSQL, three render replicas of the
# project's image and nginx spreading requests over them. From the repository root:
#
#   export SPECULA_DB_PASSWORD="$(openssl rand -hex 16)"
#   docker compose -f deploy/cluster/compose.yaml up --build -d
#   curl -sS --data-binary @scenes/soft_shadows.json -H 'Content-Type: application/json' \
#        -o soft_shadows.png http://localhost:8080/v1/render
#
# `docker compose -f deploy/cluster/compose.yaml up -d --scale specula=6` changes the replica
# count at any time; a replica that stops hands its pieces back (stop_grace_period covers the
# drain). Only nginx publishes a port; the database is reachable from the replicas alone.
services:
  postgres:
    image: postgres:15
    environment:
      POSTGRES_DB: specula
      POSTGRES_USER: specula
      POSTGRES_PASSWORD: "${SPECULA_DB_PASSWORD:?set SPECULA_DB_PASSWORD}"
    volumes:
      - specula-db:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "specula", "-d", "specula"]
      interval: 2s
      timeout: 3s
      retries: 30
    restart: unless-stopped

  specula:
    build:
      context: ../..
      dockerfile: docker/Dockerfile
      args:
        JOBS: "${SPECULA_BUILD_JOBS:-2}"
    image: specula:latest
    deploy:
      replicas: 3
    depends_on:
      postgres:
        condition: service_healthy
    expose:
      - "8080"
    environment:
      SPECULA_CLUSTER_URL: "postgresql://specula:${SPECULA_DB_PASSWORD}@postgres:5432/specula"
      SPECULA_DATA_DIR: ""          # jobs live in the database (the image sets a data dir)
      SPECULA_THREADS: "${SPECULA_THREADS:-1}"
      SPECULA_GRACE_SECONDS: "25"
      SPECULA_PIECE_PIXELS:
      SPECULA_API_TOKEN:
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
      - "${SPECULA_HTTP_PORT:-8080}:80"
    volumes:
      - ./nginx.conf:/etc/nginx/conf.d/default.conf:ro
    restart: unless-stopped

volumes:
  specula-db:
