"""The Specula render server's HTTP API (api/openapi.yaml), by hand, over requests."""
from __future__ import annotations

import email.utils
import io
import json
import os
import random
import time
import uuid
from typing import Iterator, Optional, Union

import requests

from . import errors, sse

RETRY_STATUSES = (429, 503)
_MEDIA_TYPES = {"png": "image/png", "exr": "image/x-exr"}

Scene = Union[dict, str, bytes, "os.PathLike[str]"]


def scene_body(scene: Scene) -> bytes:
    """The request body for a scene: a dict is sent as JSON, bytes as they are, a str or path names a
    JSON file whose bytes are sent unchanged (a str starting with "{" is taken as JSON text)."""
    if isinstance(scene, dict):
        return json.dumps(scene).encode()
    if isinstance(scene, (bytes, bytearray)):
        return bytes(scene)
    if isinstance(scene, str) and scene.lstrip().startswith("{"):
        return scene.encode()
    if isinstance(scene, (str, os.PathLike)):
        with open(scene, "rb") as f:
            return f.read()
    raise TypeError(f"a scene is a dict, JSON bytes or the path of a JSON file, not {type(scene).__name__}")


def decode_png(data: bytes):
    """A PNG as a NumPy array (height x width x channels, uint8). Needs numpy and Pillow
    (`pip install specula-client[numpy]`)."""
    try:
        import numpy
        from PIL import Image
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("as_array needs numpy and Pillow: pip install 'specula-client[numpy]'") from e
    with Image.open(io.BytesIO(data)) as im:
        return numpy.asarray(im)


def _job_id(job) -> str:
    """A job id, or a status document's id."""
    return job["id"] if isinstance(job, dict) else str(job)


def _retry_after(response) -> Optional[float]:
    """Retry-After in seconds: delta-seconds or an HTTP date."""
    value = response.headers.get("Retry-After")
    if not value:
        return None
    value = value.strip()
    if value.isdigit():
        return float(value)
    try:
        when = email.utils.parsedate_to_datetime(value)
    except (TypeError, ValueError):
        return None
    return max(0.0, when.timestamp() - time.time())


class Client:
    """A client of one Specula server.

    url: the server's base URL; token: the API token (sent as `Authorization: Bearer`) if the
    server was started with --api-token; timeout: seconds for each ordinary request (the
    synchronous render and the event stream wait as long as the job takes). Answers 429 (queue full)
    and 503 (draining, storage unavailable) are retried up to `retries` times, after the
    Retry-After the server sends or else an exponential backoff from `backoff` seconds, each wait at
    most `max_backoff` seconds; then the error is raised.
    """

    def __init__(self, url: str = "http://localhost:8080", token: Optional[str] = None, timeout: float = 30.0,
                 retries: int = 5, backoff: float = 0.5, max_backoff: float = 30.0,
                 session: Optional[requests.Session] = None):
        self.url = url.rstrip("/")
        self.timeout = timeout
        self.retries = retries
        self.backoff = backoff
        self.max_backoff = max_backoff
        self.session = session or requests.Session()
        if token:
            self.session.headers["Authorization"] = f"Bearer {token}"

    def close(self):
        self.session.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # --- the wire ---------------------------------------------------------------------------

    def _delay(self, attempt: int, response) -> float:
        after = _retry_after(response)
        if after is None:
            after = self.backoff * (2 ** attempt) * random.uniform(0.5, 1.0)
        return min(after, self.max_backoff)

    def _request(self, method: str, path: str, *, ok=(200,), timeout=None, **kwargs) -> requests.Response:
        timeout = self.timeout if timeout is None else timeout
        attempt = 0
        while True:
            response = self.session.request(method, self.url + path, timeout=timeout, **kwargs)
            if response.status_code in ok:
                return response
            if response.status_code in RETRY_STATUSES and attempt < self.retries:
                delay = self._delay(attempt, response)
                response.close()
                time.sleep(delay)
                attempt += 1
                continue
            if kwargs.get("stream"):
                response.content  # read the problem document of a streamed request
            raise errors.from_response(response, _retry_after(response))

    def _post_scene(self, path: str, scene: Scene, headers: dict, **kwargs) -> requests.Response:
        headers = {"Content-Type": "application/json", **headers}
        return self._request("POST", path, data=scene_body(scene), headers=headers, **kwargs)

    @staticmethod
    def _accept(format: Optional[str]) -> dict:
        if format is None:
            return {}
        if format not in _MEDIA_TYPES:
            raise ValueError(f"format is 'png' or 'exr', not {format!r}")
        return {"Accept": _MEDIA_TYPES[format]}

    # --- the API ----------------------------------------------------------------------------

    def render(self, scene: Scene, format: Optional[str] = None, as_array: bool = False,
               timeout: Optional[float] = None):
        """POST /v1/render: the image (PNG bytes by default; format='exr' for EXR, default the scene's
        image.format), or with as_array=True the PNG decoded into a NumPy array. Waits for the render
        (timeout: seconds, default none)."""
        if as_array and format == "exr":
            raise ValueError("as_array decodes PNG only")
        headers = self._accept("png" if as_array else format)
        response = self._post_scene("/v1/render", scene, headers, timeout=(self.timeout, timeout))
        return decode_png(response.content) if as_array else response.content

    def submit(self, scene: Scene, idempotency_key: Optional[str] = None) -> dict:
        """POST /v1/jobs: the new job's status. The Idempotency-Key (a random one if not given) is
        the same on every retry, so a retried submission is never rendered twice."""
        key = idempotency_key or uuid.uuid4().hex
        return self._post_scene("/v1/jobs", scene, {"Idempotency-Key": key}, ok=(200, 202)).json()

    def status(self, job) -> dict:
        """GET /v1/jobs/{id}."""
        return self._request("GET", f"/v1/jobs/{_job_id(job)}").json()

    def jobs(self, state: Optional[str] = None) -> list:
        """GET /v1/jobs: the jobs the server holds, oldest first (only those in `state` if given)."""
        params = {"state": state} if state else None
        return self._request("GET", "/v1/jobs", params=params).json()["jobs"]

    def cancel(self, job) -> dict:
        """POST /v1/jobs/{id}/cancel: the status (the state says canceled once the job has stopped;
        a running job stops within one tile). A finished job raises ConflictError (job-finished)."""
        return self._request("POST", f"/v1/jobs/{_job_id(job)}/cancel", ok=(202,)).json()

    def delete(self, job) -> None:
        """DELETE /v1/jobs/{id}: forget the job (canceling it first) and its image."""
        self._request("DELETE", f"/v1/jobs/{_job_id(job)}", ok=(204,))

    def validate(self, scene: Scene) -> None:
        """POST /v1/validate: returns if the scene is valid, raises InvalidSceneError (every error's
        pointer in `errors`) if not."""
        self._post_scene("/v1/validate", scene, {}, ok=(204,))

    def image(self, job, partial: bool = False, format: Optional[str] = None, as_array: bool = False):
        """GET /v1/jobs/{id}/image: the finished image (in the scene's format; asking for the other
        raises NotAcceptableError), or with partial=True a running job's preview (png or exr)."""
        if as_array and format == "exr":
            raise ValueError("as_array decodes PNG only")
        params = {"partial": "1"} if partial else None
        headers = self._accept("png" if as_array else format)
        data = self._request("GET", f"/v1/jobs/{_job_id(job)}/image", params=params, headers=headers).content
        return decode_png(data) if as_array else data

    def events(self, job, timeout: Optional[float] = None) -> Iterator[sse.Event]:
        """GET /v1/jobs/{id}/events: the job's server-sent events as they come, `status` events
        (each event's `.status` is the job's status document) and a last `done` with the final
        status, after which the iterator ends. timeout: seconds without a byte (the server sends a
        keep-alive every 15 s) before requests raises ReadTimeout."""
        read_timeout = timeout if timeout is not None else max(self.timeout, 60.0)
        response = self._request("GET", f"/v1/jobs/{_job_id(job)}/events", stream=True,
                                 headers={"Accept": "text/event-stream"}, timeout=(self.timeout, read_timeout))
        try:
            yield from sse.parse(response.iter_content(chunk_size=None))
        finally:
            response.close()

    def wait(self, job, progress: bool = True, timeout: Optional[float] = None) -> dict:
        """Follows the job's event stream until it has finished and returns its final status
        (succeeded, failed or canceled: check `state`). progress=True draws a tqdm bar on stderr with
        the fraction done, the server's ETA and error estimate (or the queue position). timeout:
        seconds; TimeoutError once passed."""
        job_id = _job_id(job)
        deadline = None if timeout is None else time.monotonic() + timeout
        bar = _ProgressBar(job_id) if progress else None
        try:
            while True:
                remaining = None if deadline is None else deadline - time.monotonic()
                if remaining is not None and remaining <= 0:
                    raise TimeoutError(f"job {job_id} not finished within {timeout} s")
                try:
                    for ev in self.events(job_id, timeout=remaining):
                        if bar:
                            bar.show(ev.status)
                        if ev.event == "done":
                            return ev.status
                        if deadline is not None and time.monotonic() > deadline:
                            raise TimeoutError(f"job {job_id} not finished within {timeout} s")
                except (requests.exceptions.Timeout, requests.exceptions.ConnectionError) as e:
                    # the stream went quiet (a read timeout mid-stream is a ConnectionError) or broke off
                    if deadline is not None and time.monotonic() >= deadline - 0.01:
                        raise TimeoutError(f"job {job_id} not finished within {timeout} s") from e
                status = self.status(job_id)
                if status["state"] in ("succeeded", "failed", "canceled"):
                    if bar:
                        bar.show(status)
                    return status
                time.sleep(0.2)
        finally:
            if bar:
                bar.close()


class _ProgressBar:
    """A tqdm bar of a job's status: percent done, then the server's ETA and error estimate."""

    def __init__(self, job_id: str):
        from tqdm import tqdm

        self.bar = tqdm(total=100, desc=f"job {job_id[:8]}", unit="%",
                        bar_format="{desc}: {percentage:3.0f}%|{bar}| [{elapsed}{postfix}]")

    def show(self, status: dict):
        p = status.get("progress") or {}
        state = status.get("state")
        parts = []
        if state == "queued":
            parts.append(f"queued #{status.get('queue_position', '?')}")
            if status.get("queue_eta_s") is not None:
                parts.append(f"starts in {status['queue_eta_s']:.1f} s")
        elif state == "running":
            parts.append("ETA " + (f"{p['eta_s']:.1f} s" if p.get("eta_s") is not None else "?"))
        else:
            parts.append(state)
        error = p.get("error_estimate")
        if state == "succeeded":
            error = (status.get("result") or {}).get("error_estimate", error)
        if error is not None:
            parts.append(f"error {100 * error:.2g}%")
        self.bar.set_postfix_str(", ".join(parts), refresh=False)
        self.bar.n = max(self.bar.n, 100.0 * float(p.get("fraction") or 0.0))  # never decreases
        self.bar.refresh()

    def close(self):
        self.bar.close()
