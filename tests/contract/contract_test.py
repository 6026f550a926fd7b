"""The API as standard tools read it: api/openapi.yaml passes openapi-spec-validator, and
schemathesis, with all its phases and checks, finds nothing against a real `specula serve`, once
without authentication and once with an API token. Bounded: each run gets --seconds of fuzzing and
stateful testing (CONTRACT_SECONDS overrides it).

  contract_test.py --specula BIN --source DIR --venv DIR [--seconds N]
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time


def start_server(specula, source, token, log_path):
    """The server writes its log to a file (a pipe nobody reads would fill and stall it)."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("SPECULA_")}
    if token:
        env["SPECULA_API_TOKEN"] = token
    args = [specula, "serve", "--host", "127.0.0.1", "--port", "0", "--assets-dir", os.path.join(source, "scenes"),
            "--job-time-limit", "30", "--keep-finished", "600"]
    log = open(log_path, "w")
    proc = subprocess.Popen(args, env=env, stdout=log, stderr=subprocess.STDOUT)
    deadline = time.time() + 30
    while time.time() < deadline and proc.poll() is None:
        with open(log_path) as f:
            for line in f:
                try:
                    doc = json.loads(line)
                except ValueError:
                    continue
                if str(doc.get("msg", "")).startswith("listening on"):
                    return proc, doc["port"]
        time.sleep(0.05)
    proc.kill()
    raise RuntimeError("specula serve did not come up: " + open(log_path).read()[-2000:])


def stop_server(proc, log_path):
    proc.send_signal(signal.SIGTERM)
    try:
        proc.wait(timeout=60)
    except subprocess.TimeoutExpired:
        proc.kill()
        return "did not stop on SIGTERM", -1
    return open(log_path).read(), proc.returncode


def schemathesis(venv, port, token, seconds, workdir):
    url = f"http://127.0.0.1:{port}"
    config = os.path.join(os.path.dirname(os.path.abspath(__file__)), "schemathesis.toml")
    cmd = [os.path.join(venv, "bin", "schemathesis"), "--config-file", config, "run", f"{url}/v1/openapi.yaml", "--url", url,
           "--phases", "examples,coverage,fuzzing,stateful", "--checks", "all", "--max-time", str(seconds),
           "--workers", "1", "--request-timeout", "60", "--seed", "20261216", "--no-color"]
    if token:
        cmd += ["-H", f"Authorization: Bearer {token}"]
    env = dict(os.environ, PYTHONPATH=os.path.dirname(os.path.abspath(__file__)), SCHEMATHESIS_HOOKS="scene_repair")
    return subprocess.run(cmd, env=env, cwd=workdir, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--specula", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("--venv", required=True)
    ap.add_argument("--seconds", type=int, default=int(os.environ.get("CONTRACT_SECONDS", "45")))
    a = ap.parse_args()
    a.specula, a.source, a.venv = (os.path.abspath(p) for p in (a.specula, a.source, a.venv))

    failed = []
    spec = os.path.join(a.source, "api", "openapi.yaml")
    v = subprocess.run([os.path.join(a.venv, "bin", "openapi-spec-validator"), spec],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    print(v.stdout.strip())
    if v.returncode != 0:
        failed.append("openapi-spec-validator")

    for token in ("", "contract-test-token"):
        label = "auth on" if token else "auth off"
        with tempfile.TemporaryDirectory(prefix="specula-contract-") as work:
            log_path = os.path.join(work, "server.log")
            proc, port = start_server(a.specula, a.source, token, log_path)
            started = time.time()
            run = schemathesis(a.venv, port, token, a.seconds, work)
            out, code = stop_server(proc, log_path)
        print(f"===== schemathesis, {label}: exit {run.returncode} in {time.time() - started:.0f} s")
        print(run.stdout[-20000:] if run.returncode else run.stdout[-3000:])
        if run.returncode != 0:
            failed.append(f"schemathesis ({label})")
        if code != 0:
            print(out[-5000:])
            failed.append(f"server exit {code} ({label})")
    if failed:
        print("FAILED: " + ", ".join(failed))
        return 1
    print("contract: no findings")
    return 0


if __name__ == "__main__":
    sys.exit(main())
