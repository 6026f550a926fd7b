"""The web page at / in a real browser: Debian's chromium, headless, driven through chromium-driver
by Selenium (nothing is downloaded). Against a real `specula serve` on loopback, once without and
once with an API token:

- the page loads and lists the bundled scenes;
- a bundled scene, picked from the list, validates, renders to 100%, and the image the page shows
  decodes to the scene's size and is byte for byte GET /v1/jobs/{id}/image;
- a bad scene shows the offending field's JSON Pointer as you type;
- a long job shows progress and is canceled from the page;
- the job list shows the jobs with their states and a thumbnail of the finished one;
- with a token: the page asks for it once, keeps it in sessionStorage (never in a URL), and works.

Screenshots of each step go to --screenshots (look at them).

    browser_test.py --specula BUILD/server/specula --source REPO --screenshots DIR
Exits 77 (skipped) without chromium or chromium-driver, unless CI is set.
"""
import argparse
import base64
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.request

CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"
TOKEN = "browser-test-token-0123456789"


class Server:
    """`specula serve` on a free loopback port, with the bundled scenes as its asset folder."""

    def __init__(self, specula, source, token=None):
        self.log = tempfile.NamedTemporaryFile(prefix="specula-browser-", suffix=".log", delete=False)
        env = {k: v for k, v in os.environ.items() if not k.startswith("SPECULA_")}
        if token:
            env["SPECULA_API_TOKEN"] = token
        self.token = token
        self.data = tempfile.mkdtemp(prefix="specula-browser-data-")
        self.proc = subprocess.Popen(
            [specula, "serve", "--port", "0", "--assets-dir", os.path.join(source, "scenes"), "--data-dir", self.data],
            stdout=self.log, stderr=subprocess.STDOUT, env=env)
        deadline = time.time() + 20
        self.port = None
        while time.time() < deadline and self.port is None:
            with open(self.log.name) as f:
                m = re.search(r"listening on http://127\.0\.0\.1:(\d+)", f.read())
            if m:
                self.port = int(m.group(1))
            else:
                time.sleep(0.05)
        if self.port is None:
            raise RuntimeError("the server did not start:\n" + open(self.log.name).read())
        self.url = f"http://127.0.0.1:{self.port}"

    def get(self, path):
        req = urllib.request.Request(self.url + path)
        if self.token:
            req.add_header("Authorization", "Bearer " + self.token)
        with urllib.request.urlopen(req, timeout=30) as res:
            return res.read()

    def log_text(self):
        with open(self.log.name) as f:
            return f.read()

    def stop(self):
        self.proc.terminate()
        self.proc.wait(timeout=30)
        shutil.rmtree(self.data, ignore_errors=True)
        os.unlink(self.log.name)


class Page:
    def __init__(self, url, screenshots, tag):
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service

        options = webdriver.ChromeOptions()
        options.binary_location = CHROMIUM
        for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                     "--window-size=1280,1100", "--no-first-run", "--disable-extensions"):
            options.add_argument(flag)
        self.driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
        self.driver.set_script_timeout(30)
        self.url, self.screenshots, self.tag, self.shots = url, screenshots, tag, 0
        self.driver.get(url + "/")

    def js(self, script, *args):
        return self.driver.execute_script(script, *args)

    def wait(self, what, condition, limit=60):
        deadline = time.time() + limit
        while time.time() < deadline:
            value = condition()
            if value:
                return value
            time.sleep(0.1)
        self.shot("timeout")
        raise AssertionError(f"{self.tag}: timed out waiting for {what}")

    def text(self, element_id):
        return self.js("return document.getElementById(arguments[0]).textContent", element_id)

    def shot(self, name):
        self.shots += 1
        path = os.path.join(self.screenshots, f"{self.tag}-{self.shots:02d}-{name}.png")
        self.driver.save_screenshot(path)
        print(f"browser_test: screenshot {path}")

    def set_scene(self, text):
        self.js("const t = document.getElementById('scene'); t.value = arguments[0];"
                "t.dispatchEvent(new Event('input'));", text)

    def quit(self):
        self.driver.quit()


def check(condition, message):
    if not condition:
        raise AssertionError(message)


def shown_image_bytes(page):
    """The bytes behind the preview <img> (a blob: URL), read in the page."""
    return base64.b64decode(page.driver.execute_async_script("""
        const done = arguments[arguments.length - 1];
        fetch(document.getElementById('preview').src).then(r => r.blob()).then(b => {
          const reader = new FileReader();
          reader.onload = () => done(reader.result.split(',')[1]);
          reader.readAsDataURL(b);
        });"""))


def png_size(data):
    check(data[:8] == b"\x89PNG\r\n\x1a\n", "the shown image is not a PNG")
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def run(server, screenshots, tag, with_token):
    page = Page(server.url, screenshots, tag)
    try:
        check(page.driver.title == "Specula", f"title {page.driver.title!r}")
        if with_token:
            page.wait("the token form", lambda: page.js("return !document.getElementById('token-form').hidden"))
            page.shot("asks-for-token")
            page.driver.find_element("id", "token").send_keys(TOKEN)
            page.driver.find_element("css selector", "#token-form button").click()
        # The bundled scenes are listed.
        names = page.wait("the bundled scenes", lambda: page.js(
            "return Array.from(document.querySelectorAll('#scene-pick option')).map(o => o.value).filter(v => v)"))
        check("two_mirrors" in names, f"bundled scenes listed: {names}")
        page.shot("loaded")

        # A bundled scene: picked, valid, rendered to 100%, shown as the server's image.
        from selenium.webdriver.support.ui import Select
        Select(page.driver.find_element("id", "scene-pick")).select_by_value("two_mirrors")
        page.wait("the scene to validate", lambda: page.text("validation") == "valid scene")
        scene = json.loads(page.js("return document.getElementById('scene').value"))
        page.driver.find_element("id", "submit").click()
        page.wait("100%", lambda: page.text("bar-text") == "100%" and
                  page.js("return document.getElementById('preview').dataset.final") == "true", limit=120)
        job_id = page.text("job-id")
        check(page.text("st-state") == "succeeded", f"state {page.text('st-state')!r}")
        check(page.text("st-rays").endswith(" M"), f"rays/s {page.text('st-rays')!r}")
        page.shot("rendered")
        shown = shown_image_bytes(page)
        width, height = png_size(shown)
        check((width, height) == (scene["image"]["width"], scene["image"]["height"]),
              f"shown image {width}x{height}, scene {scene['image']}")
        check(shown == server.get(f"/v1/jobs/{job_id}/image"), "the shown image differs from GET /v1/jobs/{id}/image")

        # A bad scene: the offending field's pointer, as you type.
        bad = dict(scene)
        bad["objects"] = [dict(o) for o in scene["objects"]]
        index = next(i for i, o in enumerate(bad["objects"]) if o.get("type") == "sphere")
        bad["objects"][index]["radius"] = -1
        page.set_scene(json.dumps(bad, indent=2))
        pointer = f"/objects/{index}/radius"
        page.wait("the pointer of the bad radius", lambda: pointer in page.js(
            "return Array.from(document.querySelectorAll('#validation code.pointer')).map(c => c.textContent)"))
        check(page.js("return document.getElementById('submit').disabled"), "Render stays enabled for a bad scene")
        page.shot("bad-scene")
        page.set_scene("{\"image\": ")
        page.wait("invalid JSON shown", lambda: "JSON" in page.text("validation") or "json" in page.text("validation"))

        # A long job: progress shows, then Cancel cancels it.
        long_scene = dict(scene)
        long_scene["image"] = {"width": 320, "height": 240}
        long_scene["render"] = dict(scene.get("render", {}), spp=4096)
        page.set_scene(json.dumps(long_scene, indent=2))
        page.wait("the long scene to validate", lambda: page.text("validation") == "valid scene")
        page.driver.find_element("id", "submit").click()
        page.wait("progress on the long job", lambda: page.text("st-state") == "running" and
                  page.js("return document.getElementById('preview').getAttribute('src') !== null"), limit=60)
        long_id = page.text("job-id")
        check(long_id != job_id, "the long job has its own id")
        page.shot("running")
        page.driver.find_element("id", "cancel").click()
        page.wait("canceled", lambda: page.text("st-state") == "canceled", limit=30)
        check(json.loads(server.get(f"/v1/jobs/{long_id}"))["state"] == "canceled", "the server did not cancel it")
        page.shot("canceled")

        # The job list: both jobs with their states, a thumbnail of the finished one.
        page.driver.find_element("id", "refresh").click()
        def listed():
            return page.js("""return Array.from(document.querySelectorAll('#jobs li')).map(li => ({
                id: li.dataset.id, state: li.dataset.state,
                thumb: (li.querySelector('img') || {}).naturalWidth || 0}))""")
        def both():
            jobs = {j["id"]: j for j in listed()}
            return (job_id in jobs and jobs[job_id]["state"] == "succeeded" and jobs[job_id]["thumb"] == width and
                    long_id in jobs and jobs[long_id]["state"] == "canceled")
        page.wait("both jobs in the list, the finished one with its thumbnail", both)
        page.shot("jobs")

        if with_token:
            check(page.js("return sessionStorage.getItem('specula-token')") == TOKEN, "the token is not in sessionStorage")
            check(TOKEN not in page.driver.current_url, "the token is in the page's URL")
            check(TOKEN not in server.log_text(), "the token reached the server's log")
    finally:
        page.quit()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--specula", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("--screenshots", required=True)
    args = ap.parse_args()
    if not (os.access(CHROMIUM, os.X_OK) and os.access(CHROMEDRIVER, os.X_OK)):
        print("browser_test: chromium and chromium-driver are not installed (scripts/install-deps.sh installs them)")
        return 1 if os.environ.get("CI") else 77
    os.makedirs(args.screenshots, exist_ok=True)
    for tag, token in (("no-auth", None), ("auth", TOKEN)):
        server = Server(args.specula, args.source, token)
        try:
            t0 = time.time()
            run(server, args.screenshots, tag, token is not None)
            print(f"browser_test: {tag}: ok in {time.time() - t0:.1f} s")
        except Exception:
            print("--- server log\n" + server.log_text()[-3000:])
            raise
        finally:
            server.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
