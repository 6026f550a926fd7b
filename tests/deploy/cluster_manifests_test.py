"""The cluster's deployment files, checked offline: the Kubernetes manifests against the API's
schemas in strict mode (kubernetes-validate, pinned in scripts/requirements-test.txt), and what
both the manifests and the compose file must say for a replica to work: the database URL and the
token from a Secret, no data dir, the probes on /livez and /readyz, a grace period longer than the
server's drain, three replicas.

    cluster_manifests_test.py VENV_BIN SOURCE_DIR
"""
import pathlib
import subprocess
import sys

import yaml

venv_bin, source = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
kube = sorted((source / "deploy" / "kubernetes").glob("*.yaml"))
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


run = subprocess.run([str(venv_bin / "kubernetes-validate"), "--strict", "-k", "1.29.0", *map(str, kube)],
                     capture_output=True, text=True)
print(run.stdout + run.stderr)
check(run.returncode == 0 and "ERROR" not in run.stdout + run.stderr, "kubernetes-validate --strict: %d files" % len(kube))

docs = {d["kind"]: d for f in kube for d in yaml.safe_load_all(f.read_text()) if d}
check({"Deployment", "Service", "Secret"} <= docs.keys(), "a Deployment, a Service and a Secret")
dep = docs["Deployment"]
pod = dep["spec"]["template"]["spec"]
c = pod["containers"][0]
env = {e["name"]: e for e in c["env"]}
check(env["SPECULA_CLUSTER_URL"]["valueFrom"]["secretKeyRef"]["name"] == docs["Secret"]["metadata"]["name"],
      "the database URL from the Secret")
check(env["SPECULA_API_TOKEN"]["valueFrom"]["secretKeyRef"]["key"] in docs["Secret"]["stringData"],
      "the API token from the Secret")
check(env["SPECULA_DATA_DIR"]["value"] == "", "no data dir (the image's default is cleared)")
check(c["livenessProbe"]["httpGet"]["path"] == "/livez" and c["readinessProbe"]["httpGet"]["path"] == "/readyz",
      "liveness on /livez, readiness on /readyz")
check(pod["terminationGracePeriodSeconds"] > int(env["SPECULA_GRACE_SECONDS"]["value"]),
      "the termination grace outlasts the drain")
check(dep["spec"]["replicas"] == 3, "three replicas")
svc = docs["Service"]
check(svc["spec"]["selector"] == dep["spec"]["selector"]["matchLabels"], "the Service selects the replicas")
check(svc["spec"]["ports"][0]["targetPort"] in (c["ports"][0]["name"], c["ports"][0]["containerPort"]),
      "the Service targets the container's port")

compose = yaml.safe_load((source / "deploy" / "cluster" / "compose.yaml").read_text())
s = compose["services"]
check({"postgres", "specula", "nginx"} <= s.keys(), "compose: postgres, specula and nginx")
check(s["specula"]["deploy"]["replicas"] == 3, "compose: three replicas")
check(s["specula"]["depends_on"]["postgres"]["condition"] == "service_healthy", "compose: replicas wait for the database")
check(s["specula"]["environment"]["SPECULA_DATA_DIR"] == "", "compose: no data dir")
check("@postgres:5432/" in s["specula"]["environment"]["SPECULA_CLUSTER_URL"], "compose: the URL names the postgres service")
grace = int(s["specula"]["environment"]["SPECULA_GRACE_SECONDS"])
check(int(s["specula"]["stop_grace_period"].rstrip("s")) > grace, "compose: stop_grace_period outlasts the drain")
check("ports" not in s["specula"] and "ports" not in s["postgres"], "compose: only nginx publishes a port")

# nginx's own check of the front's configuration, inside a minimal main file.
import shutil, tempfile
nginx = shutil.which("nginx") or ("/usr/sbin/nginx" if pathlib.Path("/usr/sbin/nginx").exists() else None)
if nginx:
    with tempfile.TemporaryDirectory() as d:
        main = pathlib.Path(d) / "nginx.conf"
        main.write_text("pid %s/nginx.pid;\nerror_log stderr;\nevents {}\nhttp {\n include %s;\n}\n"
                        % (d, source / "deploy" / "cluster" / "nginx.conf"))
        t = subprocess.run([nginx, "-t", "-c", str(main), "-p", d], capture_output=True, text=True)
        print(t.stderr)
        check(t.returncode == 0, "nginx -t of deploy/cluster/nginx.conf")
else:
    check(False, "nginx -t: no nginx here (scripts/install-deps.sh installs it)")

sys.exit(1 if failures else 0)
