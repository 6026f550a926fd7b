#!/usr/bin/env python3
"""Start-up times of the `specula` executable (docs/performance.md, "Start-up"): the median, min and
max wall time of N runs (after one warm-up run) of --help, validate, healthcheck against a closed
port and against a running server, and 64x64 1-spp renders to PNG and EXR (two_mirrors.json at
64x64). Not a ctest: the machine's noise would make any bound either loose or flaky.

    tests/bench/startup_times.py --specula build/server/specula [--runs 10]
"""
import argparse
import json
import os
import socket
import statistics
import subprocess
import tempfile
import time

ap = argparse.ArgumentParser()
ap.add_argument("--specula", required=True)
ap.add_argument("--source", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
ap.add_argument("--runs", type=int, default=10)
a = ap.parse_args()

tmp = tempfile.mkdtemp(prefix="specula-startup-")
scene = json.load(open(os.path.join(a.source, "scenes", "two_mirrors.json")))
scene["image"]["width"] = scene["image"]["height"] = 64
small = os.path.join(tmp, "small64.json")
json.dump(scene, open(small, "w"))


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def timed(args, ok):
    times = []
    for i in range(a.runs + 1):
        t0 = time.perf_counter()
        r = subprocess.run([a.specula] + args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        dt = time.perf_counter() - t0
        if r.returncode != ok:
            raise SystemExit(f"{args}: exit {r.returncode}, expected {ok}")
        if i:  # the first run warms the page cache
            times.append(dt)
    return times


port, closed = free_port(), free_port()
server = subprocess.Popen([a.specula, "serve", "--host", "127.0.0.1", "--port", str(port), "--data-dir",
                           os.path.join(tmp, "data")], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
for _ in range(200):
    try:
        socket.create_connection(("127.0.0.1", port), 0.1).close()
        break
    except OSError:
        time.sleep(0.05)
rows = [
    ("--help", ["--help"], 0),
    ("validate two_mirrors.json", ["validate", os.path.join(a.source, "scenes", "two_mirrors.json")], 0),
    ("healthcheck, nothing listening", ["healthcheck", "--port", str(closed)], 1),
    ("healthcheck, server up", ["healthcheck", "--port", str(port)], 0),
    ("render 64x64 1 spp to PNG", ["render", small, "-o", os.path.join(tmp, "s.png"), "--spp", "1", "--quiet"], 0),
    ("render 64x64 1 spp to EXR", ["render", small, "-o", os.path.join(tmp, "s.exr"), "--spp", "1", "--quiet"], 0),
]
try:
    print(f"{'command':32s} {'median ms':>9s} {'min':>7s} {'max':>7s}   ({a.runs} runs)")
    for name, args, ok in rows:
        t = timed(args, ok)
        print(f"{name:32s} {statistics.median(t) * 1000:9.1f} {min(t) * 1000:7.1f} {max(t) * 1000:7.1f}")
finally:
    server.terminate()
    server.wait()
