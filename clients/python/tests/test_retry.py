"""Retries on 429 and 503: a real server whose queue is full, and a stub for exact answers."""
import threading
import time

import pytest

from specula_client import Client, QueueFullError, ServerError, ServiceUnavailableError, SpeculaError

from conftest import MEDIUM, scene

PROBLEM = {"Content-Type": "application/problem+json"}
QUEUE_FULL = {"type": "https://specula.dev/problems/queue-full", "title": "Job queue is full", "status": 429,
              "detail": "too many jobs are queued or running; retry later"}
DRAINING = {"type": "https://specula.dev/problems/shutting-down", "title": "Shutting down", "status": 503}
JOB = {"id": "0" * 32, "state": "queued"}


def test_queue_full_then_retried_until_there_is_room(one_slot_server):
    first = Client(one_slot_server.url, timeout=10).submit(MEDIUM)
    with pytest.raises(QueueFullError) as e:
        Client(one_slot_server.url, retries=0).submit(scene())
    assert e.value.status == 429 and e.value.slug == "queue-full" and e.value.retry_after >= 1

    c = Client(one_slot_server.url, timeout=10, retries=30)  # 1 s apart: room for a slow first job
    started = time.monotonic()
    second = c.submit(scene())  # waits the server's Retry-After (1 s) until the first job is done
    assert time.monotonic() - started >= 0.9
    assert c.status(first)["state"] == "succeeded"
    assert c.wait(second, progress=False)["state"] == "succeeded"


def test_retry_after_is_honoured_and_the_idempotency_key_kept(stub):
    s = stub([(503, {"Retry-After": "1", **PROBLEM}, DRAINING),
              (429, PROBLEM, QUEUE_FULL),  # no Retry-After: the backoff (0.05-0.1 s here)
              (202, {"Content-Type": "application/json"}, JOB)])
    c = Client(s.url, token="t0k", backoff=0.1)
    assert c.submit(scene())["id"] == JOB["id"]
    assert len(s.requests) == 3
    times = [r[3] for r in s.requests]
    assert 0.95 <= times[1] - times[0] < 1.5  # Retry-After: 1
    assert 0.04 <= times[2] - times[1] < 0.5  # backoff * 2^1 * [0.5, 1]
    keys = {r[2].get("Idempotency-Key") for r in s.requests}
    assert len(keys) == 1 and None not in keys and len(keys.pop()) >= 16
    assert all(r[2].get("Authorization") == "Bearer t0k" for r in s.requests)


def test_retries_are_bounded(stub):
    s = stub([(429, {"Retry-After": "120", **PROBLEM}, QUEUE_FULL)])  # max_backoff caps the wait
    c = Client(s.url, retries=3, max_backoff=0.05)
    started = time.monotonic()
    with pytest.raises(QueueFullError) as e:
        c.render(scene())
    assert time.monotonic() - started < 1
    assert len(s.requests) == 4 and e.value.retry_after == 120 and e.value.title == "Job queue is full"

    s = stub([(503, {"Retry-After": "0", **PROBLEM}, DRAINING)])
    with pytest.raises(ServiceUnavailableError) as e:
        Client(s.url, retries=2).status("0" * 32)
    assert len(s.requests) == 3 and e.value.slug == "shutting-down" and isinstance(e.value, ServerError)


def test_an_http_date_retry_after(stub):
    from email.utils import formatdate

    s = stub([(429, {"Retry-After": formatdate(time.time() + 1, usegmt=True), **PROBLEM}, QUEUE_FULL),
              (202, {"Content-Type": "application/json"}, JOB)])
    Client(s.url).submit(scene())
    assert 0.0 <= s.requests[1][3] - s.requests[0][3] < 2.1  # to the second the date names


def test_other_errors_are_not_retried_and_need_not_be_problems(stub):
    s = stub([(502, {"Content-Type": "text/html"}, b"<html>Bad Gateway</html>")])
    with pytest.raises(ServerError) as e:
        Client(s.url).jobs()
    assert len(s.requests) == 1 and e.value.status == 502 and e.value.type is None
    assert "Bad Gateway" in e.value.detail

    s = stub([(418, {"Content-Type": "application/problem+json"}, {"title": "teapot", "status": 418})])
    with pytest.raises(SpeculaError) as e:
        Client(s.url).jobs()
    assert e.value.status == 418 and e.value.title == "teapot"
