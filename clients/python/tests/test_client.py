"""Every method of specula_client.Client against a real `specula serve` (no authentication)."""
import json
import os
import struct
import time

import numpy
import pytest

import specula_client
from specula_client import (Client, ConflictError, IdempotencyKeyReusedError, InvalidSceneError, NotAcceptableError,
                            NotFoundError, BadRequestError, SpeculaError)

from conftest import LONG, MEDIUM, scene

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
EXR_MAGIC = b"\x76\x2f\x31\x01"
PROBLEMS = "https://specula.dev/problems/"


def png_size(data):
    assert data[:8] == PNG_MAGIC, data[:16]
    return struct.unpack(">II", data[16:24])


@pytest.fixture
def client(server):
    with Client(server.url, timeout=10) as c:
        yield c


def wait_running(client, job):
    for ev in client.events(job):
        if ev.status["state"] == "running" and ev.status["progress"]["samples_done"] > 0:
            return ev.status
    pytest.fail("the job finished before it was seen running")


def test_the_installed_package_is_tested():
    # ctest runs from the build tree against the venv's installed copy, not the source folder
    if os.environ.get("SPECULA_CLIENT_INSTALLED"):
        assert "site-packages" in specula_client.__file__, specula_client.__file__


def test_render_png(client):
    assert png_size(client.render(scene(32, 24))) == (32, 24)


def test_render_exr(client):
    assert client.render(scene(16, 8), format="exr")[:4] == EXR_MAGIC


def test_render_array(client):
    a = client.render(scene(32, 24), as_array=True)
    assert isinstance(a, numpy.ndarray) and a.dtype == numpy.uint8
    assert a.shape[:2] == (24, 32) and a.shape[2] in (3, 4)
    assert a[..., :3].max() > 0  # the lit sphere and floor


def test_scene_from_a_file_json_text_and_bytes(client, tmp_path):
    path = tmp_path / "tiny.json"
    path.write_text(json.dumps(scene(20, 10)))
    assert png_size(client.render(path)) == (20, 10)
    assert png_size(client.render(str(path))) == (20, 10)
    assert png_size(client.render(json.dumps(scene(12, 6)))) == (12, 6)
    assert png_size(client.render(json.dumps(scene(8, 4)).encode())) == (8, 4)


def test_validate(client):
    assert client.validate(scene()) is None
    bad = scene()
    bad["objects"][1]["radius"] = -1
    with pytest.raises(InvalidSceneError) as e:
        client.validate(bad)
    err = e.value
    assert err.status == 400 and err.type == PROBLEMS + "invalid-scene" and err.slug == "invalid-scene"
    assert err.pointer == "/objects/1/radius"
    assert [x["pointer"] for x in err.errors] == ["/objects/1/radius"]
    assert err.title and "/objects/1/radius" in err.detail
    assert err.request_id and isinstance(err, SpeculaError)


def test_every_error_is_listed(client):
    with pytest.raises(InvalidSceneError) as e:
        client.validate({"image": {"width": -1}})
    pointers = [x["pointer"] for x in e.value.errors]
    assert e.value.pointer == "/image/width" and pointers[0] == "/image/width"
    assert {"/image/height", "/camera", "/objects"} <= set(pointers)
    assert all(p in str(e.value) for p in pointers)


def test_invalid_json(client):
    with pytest.raises(InvalidSceneError) as e:
        client.submit(b'{"image": ')
    assert e.value.slug == "invalid-json" and e.value.status == 400 and e.value.pointer is not None


def test_submit_wait_image_jobs_delete(client, capsys):
    job = client.submit(MEDIUM)
    assert job["state"] in ("queued", "running") and len(job["id"]) == 32
    assert client.status(job["id"])["id"] == job["id"]
    final = client.wait(job, progress=True)
    assert final["state"] == "succeeded" and final["progress"]["fraction"] == 1
    bar = capsys.readouterr().err
    assert "100%" in bar and "ETA" in bar and "error" in bar, bar  # the random sampler has an estimate

    assert png_size(client.image(job)) == (160, 160)
    assert client.image(job["id"], as_array=True).shape[:2] == (160, 160)
    with pytest.raises(NotAcceptableError) as e:
        client.image(job, format="exr")  # the scene says png
    assert e.value.status == 406

    assert job["id"] in [j["id"] for j in client.jobs()]
    assert job["id"] in [j["id"] for j in client.jobs(state="succeeded")]
    assert job["id"] not in [j["id"] for j in client.jobs(state="failed")]
    with pytest.raises(BadRequestError) as e:
        client.jobs(state="bogus")
    assert e.value.slug == "invalid-parameter"

    client.delete(job)
    with pytest.raises(NotFoundError) as e:
        client.status(job)
    assert e.value.status == 404 and e.value.slug == "not-found" and e.value.pointer is None


def test_exr_job(client):
    s = scene(16, 8)
    s["image"]["format"] = "exr"
    job = client.submit(s)
    assert client.wait(job, progress=False)["state"] == "succeeded"
    assert client.image(job)[:4] == EXR_MAGIC


def test_idempotency_key(client):
    key = f"client-test-{time.time_ns()}"
    first = client.submit(scene(8, 8), idempotency_key=key)
    again = client.submit(scene(8, 8), idempotency_key=key)
    assert again["id"] == first["id"]
    with pytest.raises(IdempotencyKeyReusedError) as e:
        client.submit(scene(9, 9), idempotency_key=key)
    assert e.value.status == 422 and e.value.problem["job_id"] == first["id"]
    # without a key each submission gets a new one
    assert client.submit(scene(8, 8))["id"] != client.submit(scene(8, 8))["id"]


def test_events_in_order_ending_with_the_final_state(client):
    job = client.submit(MEDIUM)
    events = list(client.events(job))
    assert len(events) >= 3, events
    assert [e.event for e in events] == ["status"] * (len(events) - 1) + ["done"]
    assert [int(e.id) for e in events] == list(range(1, len(events) + 1))
    order = {"queued": 0, "running": 1, "succeeded": 2}
    states = [order[e.status["state"]] for e in events]
    assert states == sorted(states) and states[-1] == 2
    fractions = [e.status["progress"]["fraction"] for e in events]
    assert fractions == sorted(fractions) and fractions[-1] == 1
    assert events[-1].status["result"]["samples"] == 160 * 160 * 512
    assert all(e.status["id"] == job["id"] for e in events)


def test_cancel_a_long_job(client):
    job = client.submit(LONG)
    running = wait_running(client, job)
    assert running["progress"]["fraction"] < 0.5
    with pytest.raises(ConflictError) as e:
        client.image(job)
    assert e.value.slug == "image-not-ready" and e.value.status == 409
    assert png_size(client.image(job, partial=True)) == (512, 512)
    assert client.image(job, partial=True, format="exr")[:4] == EXR_MAGIC

    started = time.monotonic()
    assert client.cancel(job)["id"] == job["id"]
    final = client.wait(job, progress=False, timeout=20)
    assert time.monotonic() - started < 5
    assert final["state"] == "canceled" and final["error"]["reason"] == "canceled"
    with pytest.raises(ConflictError) as e:
        client.image(job)
    assert e.value.slug == "no-image"
    with pytest.raises(ConflictError) as e:
        client.cancel(job)
    assert e.value.slug == "job-finished" and e.value.problem["state"] == "canceled"


def test_wait_timeout(client):
    job = client.submit(LONG)
    try:
        with pytest.raises(TimeoutError):
            client.wait(job, progress=False, timeout=0.5)
    finally:
        client.cancel(job)
        assert client.wait(job, progress=False, timeout=20)["state"] == "canceled"


def test_connection_refused_is_not_swallowed():
    import requests

    with pytest.raises(requests.ConnectionError):
        Client("http://127.0.0.1:9", timeout=2).jobs()
