"""Real `specula serve` processes on loopback for the client tests (port 0: the server picks a free
one and names it in its "listening on" log line), and a tiny scripted HTTP stub for what a real
server does not do on demand (503, a given Retry-After, a non-problem error).

SPECULA_BINARY names the executable (ctest passes it); else build/server/specula of this checkout.
"""
import http.server
import json
import os
import signal
import subprocess
import tempfile
import threading
import time

import pytest

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
SPECULA = os.environ.get("SPECULA_BINARY") or os.path.join(REPO, "build", "server", "specula")
TOKEN = "client-test-token"


def scene(width=32, height=24, spp=4, **render):
    """A sphere on a plane under a point light; the random sampler, so that the error estimate exists."""
    return {
        "image": {"width": width, "height": height},
        "render": {"spp": spp, "sampler": "random", **render},
        "camera": {"position": [0, 1, 5], "look_at": [0, 1, 0]},
        "objects": [
            {"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": {"color": 0.7}},
            {"type": "sphere", "center": [0, 1, 0], "radius": 1, "material": {"color": [0.8, 0.2, 0.1]}},
        ],
        "lights": [{"type": "point", "position": [3, 5, 4], "intensity": 40}],
    }


# About a second of rendering on one 2-thread worker (several SSE status events, 200 ms apart).
MEDIUM = scene(160, 160, 512)
# Minutes: only ever canceled.
LONG = scene(512, 512, 4096)


class Server:
    def __init__(self, *args, token=None):
        self.log = tempfile.NamedTemporaryFile(prefix="specula-client-test-", suffix=".log", delete=False)
        env = {k: v for k, v in os.environ.items() if not k.startswith("SPECULA_")}
        if token:
            env["SPECULA_API_TOKEN"] = token  # as the server's help prefers (not on the command line)
        cmd = [SPECULA, "serve", "--host", "127.0.0.1", "--port", "0", "--assets-dir", os.path.join(REPO, "scenes"),
               "--keep-finished", "600", "--job-time-limit", "120", "--grace-seconds", "0", *args]
        self.proc = subprocess.Popen(cmd, env=env, stdout=self.log, stderr=subprocess.STDOUT)
        self.token = token
        self.url = self._wait_listening()

    def _wait_listening(self):
        deadline = time.time() + 30
        while time.time() < deadline and self.proc.poll() is None:
            with open(self.log.name) as f:
                for line in f:
                    try:
                        doc = json.loads(line)
                    except ValueError:
                        continue
                    if str(doc.get("msg", "")).startswith("listening on"):
                        return f"http://127.0.0.1:{doc['port']}"
            time.sleep(0.02)
        self.proc.kill()
        raise RuntimeError("specula serve did not come up: " + open(self.log.name).read()[-2000:])

    def stop(self):
        self.proc.send_signal(signal.SIGTERM)
        try:
            self.proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        os.unlink(self.log.name)


@pytest.fixture(scope="session")
def server():
    s = Server()
    yield s
    s.stop()


@pytest.fixture(scope="session")
def auth_server():
    s = Server(token=TOKEN)
    yield s
    s.stop()


@pytest.fixture(scope="session")
def one_slot_server():
    """One worker and no waiting room: a second job while one runs is answered 429 queue-full."""
    s = Server("--workers", "1", "--queue", "0")
    yield s
    s.stop()


class Stub:
    """Answers each request with the next of `answers` (status, headers, body), the last one for
    ever; records each request's (method, path, headers, time)."""

    def __init__(self, answers):
        self.answers = list(answers)
        self.requests = []
        stub = self

        class Handler(http.server.BaseHTTPRequestHandler):
            def _answer(self):
                length = int(self.headers.get("Content-Length") or 0)
                if length:
                    self.rfile.read(length)
                stub.requests.append((self.command, self.path, dict(self.headers), time.monotonic()))
                status, headers, body = stub.answers[min(len(stub.requests), len(stub.answers)) - 1]
                body = body if isinstance(body, bytes) else json.dumps(body).encode()
                self.send_response(status)
                for k, v in headers.items():
                    self.send_header(k, v)
                self.send_header("Content-Length", str(len(body)))
                self.end_headers()
                self.wfile.write(body)

            do_GET = do_POST = do_DELETE = _answer

            def log_message(self, *args):
                pass

        self.httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.url = f"http://127.0.0.1:{self.httpd.server_address[1]}"
        self.thread = threading.Thread(target=self.httpd.serve_forever, args=(0.05,), daemon=True)
        self.thread.start()

    def close(self):
        self.httpd.shutdown()
        self.httpd.server_close()


@pytest.fixture
def stub():
    made = []

    def make(answers):
        made.append(Stub(answers))
        return made[-1]

    yield make
    for s in made:
        s.close()
