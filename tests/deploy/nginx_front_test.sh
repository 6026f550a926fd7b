#!/usr/bin/env bash
# deploy/nginx/specula.conf in front of a real `specula serve`, all on loopback: `nginx -t`
# accepts it, and requests through it behave as the file says (HTTP -> HTTPS redirect, TLS and
# HTTP/2, renders, X-Request-Id passed on, server-sent events unbuffered, nginx's own 413 / 429 /
# 503 as problem documents).
#
# The file is used as shipped except for four substitutions, each checked to have happened: the
# upstream address, the two listen addresses and the certificate paths. A self-signed certificate
# for 127.0.0.1 is made for the run.
#   nginx_front_test.sh SPECULA_BINARY SOURCE_DIR
# Exits 77 (skipped) when nginx or openssl is missing, unless CI is set: CI installs them.
set -euo pipefail
specula=$1
source_dir=$2
for tool in nginx openssl curl python3; do
  if ! command -v "$tool" >/dev/null && ! [ -x "/usr/sbin/$tool" ]; then
    echo "nginx_front_test: $tool is not installed (scripts/install-deps.sh installs it)"
    [ -n "${CI:-}" ] && exit 1
    exit 77
  fi
done
NGINX=$(command -v nginx || echo /usr/sbin/nginx)

tmp=$(mktemp -d)
server_pid=""
cleanup() {
  [ -f "$tmp/nginx.pid" ] && kill "$(cat "$tmp/nginx.pid")" 2>/dev/null || true
  [ -n "$server_pid" ] && kill "$server_pid" 2>/dev/null && wait "$server_pid" 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() {
  echo "nginx_front_test: FAIL: $*"
  echo "--- nginx error log"; tail -20 "$tmp/error.log" 2>/dev/null || true
  echo "--- server log"; tail -20 "$tmp/server.log" 2>/dev/null || true
  exit 1
}

free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }

# The server, on a free port it picks itself.
"$specula" serve --port 0 --assets-dir "$source_dir/scenes" >"$tmp/server.log" 2>&1 &
server_pid=$!
for _ in $(seq 100); do
  server_port=$(sed -n 's/.*listening on http:\/\/127.0.0.1:\([0-9]*\).*/\1/p' "$tmp/server.log" | head -n 1)
  [ -n "$server_port" ] && break
  sleep 0.1
done
[ -n "$server_port" ] || fail "the server did not start"

http_port=$(free_port)
https_port=$(free_port)
openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=127.0.0.1 -addext subjectAltName=IP:127.0.0.1 \
  -keyout "$tmp/tls.key" -out "$tmp/tls.crt" 2>/dev/null
mkdir -p "$tmp/temp"
chmod 777 "$tmp/temp"

substitute() {  # from to: replaces a line of the config, failing if it is not there
  grep -qF "$1" "$tmp/specula.conf" || fail "deploy/nginx/specula.conf no longer has: $1"
  sed -i "s|$1|$2|" "$tmp/specula.conf"
}
cp "$source_dir/deploy/nginx/specula.conf" "$tmp/specula.conf"
substitute "server specula:8080;" "server 127.0.0.1:$server_port;"
substitute "listen 80;" "listen 127.0.0.1:$http_port;"
substitute "listen 443 ssl http2;" "listen 127.0.0.1:$https_port ssl http2;"
substitute "/etc/nginx/certs/" "$tmp/"
cat >"$tmp/nginx.conf" <<EOF
pid $tmp/nginx.pid;
error_log $tmp/error.log warn;
worker_processes 1;
events { worker_connections 256; }
http {
    access_log $tmp/access.log;
    client_body_temp_path $tmp/temp/body;
    proxy_temp_path $tmp/temp/proxy;
    fastcgi_temp_path $tmp/temp/fastcgi;
    uwsgi_temp_path $tmp/temp/uwsgi;
    scgi_temp_path $tmp/temp/scgi;
    include $tmp/specula.conf;
}
EOF

"$NGINX" -t -p "$tmp" -c "$tmp/nginx.conf" 2>"$tmp/nginx-t.log" || { cat "$tmp/nginx-t.log"; fail "nginx -t refused the configuration"; }
echo "nginx_front_test: nginx -t: $(tail -1 "$tmp/nginx-t.log")"
"$NGINX" -p "$tmp" -c "$tmp/nginx.conf" || fail "nginx did not start"
for _ in $(seq 50); do [ -f "$tmp/nginx.pid" ] && break; sleep 0.1; done

base="https://127.0.0.1:$https_port"
tls=(--cacert "$tmp/tls.crt" -sS)

# Plain HTTP is redirected, keeping the method (308).
out=$(curl -sS -o /dev/null -w '%{http_code} %{redirect_url}' "http://127.0.0.1:$http_port/livez")
[ "$out" = "308 https://127.0.0.1/livez" ] || fail "HTTP answered '$out', not a 308 to https"

# TLS and HTTP/2.
out=$(curl "${tls[@]}" --http2 -w ' %{http_version}' "$base/livez")
[ "$(echo $out)" = '{"status":"ok"} 2' ] || fail "GET /livez over TLS answered '$out'"

# A render through the proxy, with the client's request id reaching the server's log.
scene='{"image": {"width": 32, "height": 24}, "render": {"spp": 1},
        "camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]}, "background": 0.5, "objects": []}'
code=$(curl "${tls[@]}" -o "$tmp/image.png" -w '%{http_code} %{content_type}' -H 'X-Request-Id: through-nginx-1' \
  -H 'Content-Type: application/json' --data-binary "$scene" "$base/v1/render")
[ "$code" = "200 image/png" ] || fail "POST /v1/render answered '$code': $(head -c 300 "$tmp/image.png")"
[ "$(head -c 8 "$tmp/image.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] || fail "the render is not a PNG"
grep -q '"request_id":"through-nginx-1"' "$tmp/server.log" || fail "the server did not log the client's X-Request-Id"

# A body over client_max_body_size: nginx's 413, as a problem document.
head -c $((17 << 20)) /dev/zero | tr '\0' ' ' >"$tmp/big.json"
out=$(curl "${tls[@]}" -o "$tmp/413.json" -w '%{http_code} %{content_type}' -H 'Content-Type: application/json' \
  --data-binary @"$tmp/big.json" "$base/v1/validate")
[ "$out" = "413 application/problem+json" ] || fail "a 17 MiB body answered '$out'"
grep -q '"type":"https://specula.dev/problems/payload-too-large"' "$tmp/413.json" || fail "413 body: $(cat "$tmp/413.json")"

# Server-sent events arrive while the job runs (proxy_buffering off for /events): a job of a few
# seconds, and a client that listens for one second.
job=$(curl "${tls[@]}" -H 'Content-Type: application/json' -D - -o /dev/null --data-binary \
  '{"image": {"width": 256, "height": 256}, "render": {"spp": 4096},
    "camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]}, "background": 0.5,
    "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": {"color": 0.7}}]}' \
  "$base/v1/jobs" | sed -n 's/^[Ll]ocation: \(\/v1\/jobs\/[^[:space:]]*\).*/\1/p')
[ -n "$job" ] || fail "POST /v1/jobs gave no Location"
curl "${tls[@]}" -N --max-time 1.5 "$base$job/events" >"$tmp/events.txt" 2>/dev/null || true
grep -q '^event: ' "$tmp/events.txt" || fail "no event arrived within 1.5 s through the proxy: $(head -c 300 "$tmp/events.txt")"
state=$(curl "${tls[@]}" "$base$job" | python3 -c 'import json,sys; print(json.load(sys.stdin)["state"])')
[ "$state" = running ] || [ "$state" = queued ] || fail "the SSE check needs a job still running, it is $state"
curl "${tls[@]}" -o /dev/null -X POST "$base$job/cancel"

# Past the per-address rate (20/s, burst 40): of 100 requests at once over HTTP/2 some get
# nginx's 429, with Retry-After, as a problem document.
args=()
for i in $(seq 100); do args+=(-o /dev/null "$base/livez?n=$i"); done
curl "${tls[@]}" --http2 --parallel --parallel-max 100 \
  -w '%{http_code} %{content_type} retry-after=%header{retry-after}\n' "${args[@]}" >"$tmp/burst.txt"
limited=$(grep -c '^429 application/problem+json retry-after=1$' "$tmp/burst.txt" || true)
served=$(grep -c '^200 ' "$tmp/burst.txt" || true)
echo "nginx_front_test: 100 requests at once: $served served, $limited limited"
[ "$limited" -ge 20 ] && [ "$served" -ge 40 ] || fail "a burst of 100: $(sort "$tmp/burst.txt" | uniq -c)"
sleep 2.5  # the bucket refills

# The server gone: 503 with Retry-After, as a problem document.
kill "$server_pid"; wait "$server_pid" 2>/dev/null || true; server_pid=""
out=$(curl "${tls[@]}" -o "$tmp/503.json" -w '%{http_code} %{content_type}' "$base/livez")
[ "$out" = "503 application/problem+json" ] || fail "with the server gone nginx answered '$out'"

echo "nginx_front_test: ok (nginx $("$NGINX" -v 2>&1 | sed 's/.*\///'), server port $server_port, https $https_port)"
