"""The server's problem documents (RFC 9457, application/problem+json) as exceptions.

Every error answer becomes a SpeculaError, or the subclass for its problem type or HTTP status,
carrying the document's fields: `type`, `status`, `title`, `detail`, `pointer` (the JSON Pointer
of the first offending value) and `errors` (every offending value: dicts with `pointer` and
`message`). `problem` is the whole document, `retry_after` the Retry-After seconds if any.
"""
from __future__ import annotations

PROBLEM_BASE = "https://specula.dev/problems/"


class SpeculaError(Exception):
    """An error answer of the server (or one that is not a problem document at all)."""

    def __init__(self, status, type=None, title=None, detail=None, pointer=None, errors=None,
                 problem=None, retry_after=None):
        self.status = status
        self.type = type
        self.title = title
        self.detail = detail
        self.pointer = pointer
        self.errors = list(errors or [])
        self.problem = dict(problem or {})
        self.retry_after = retry_after
        super().__init__(self._message())

    @property
    def slug(self):
        """The last part of `type`, e.g. "invalid-scene"."""
        return self.type[len(PROBLEM_BASE):] if self.type and self.type.startswith(PROBLEM_BASE) else self.type

    @property
    def request_id(self):
        return self.problem.get("request_id")

    def _message(self):
        text = f"{self.status} {self.title or 'error'}"
        if self.detail:
            text += f": {self.detail}"
        if len(self.errors) > 1:
            text += "".join(f"\n  {e.get('pointer', '')}: {e.get('message', '')}" for e in self.errors)
        return text


class ClientError(SpeculaError):
    """4xx: the request was refused."""


class BadRequestError(ClientError):
    """400: a malformed parameter or header."""


class InvalidSceneError(BadRequestError):
    """400 invalid-scene or invalid-json: `errors` names every offending value by its pointer."""


class AuthenticationError(ClientError):
    """401: a missing or wrong bearer token."""


class NotFoundError(ClientError):
    """404: no such job (or path)."""


class NotAcceptableError(ClientError):
    """406: the image is not in the format asked for."""


class ConflictError(ClientError):
    """409: image-not-ready, no-image or job-finished (see `slug`)."""


class PayloadTooLargeError(ClientError):
    """413: payload-too-large, image-too-large or scene-too-large."""


class IdempotencyKeyReusedError(ClientError):
    """422: the Idempotency-Key was used before for a different body."""


class QueueFullError(ClientError):
    """429: the job queue is full (raised once the retries are used up)."""


class ServerError(SpeculaError):
    """5xx."""


class ServiceUnavailableError(ServerError):
    """503: shutting-down or storage-unavailable (raised once the retries are used up)."""


_BY_TYPE = {
    "invalid-scene": InvalidSceneError,
    "invalid-json": InvalidSceneError,
    "idempotency-key-reused": IdempotencyKeyReusedError,
}
_BY_STATUS = {
    400: BadRequestError,
    401: AuthenticationError,
    404: NotFoundError,
    406: NotAcceptableError,
    409: ConflictError,
    413: PayloadTooLargeError,
    422: IdempotencyKeyReusedError,
    429: QueueFullError,
    503: ServiceUnavailableError,
}


def error_class(status, type_uri=None):
    slug = type_uri[len(PROBLEM_BASE):] if type_uri and type_uri.startswith(PROBLEM_BASE) else None
    if slug in _BY_TYPE:
        return _BY_TYPE[slug]
    if status in _BY_STATUS:
        return _BY_STATUS[status]
    if 400 <= status < 500:
        return ClientError
    if 500 <= status < 600:
        return ServerError
    return SpeculaError


def from_response(response, retry_after=None):
    """The exception for an error answer (a requests.Response)."""
    problem = None
    content_type = response.headers.get("Content-Type", "")
    if "json" in content_type:
        try:
            problem = response.json()
        except ValueError:
            problem = None
    if not isinstance(problem, dict):
        problem = {"title": response.reason or f"HTTP {response.status_code}",
                   "detail": response.text[:500] if response.text else None}
    status = problem.get("status") if isinstance(problem.get("status"), int) else response.status_code
    cls = error_class(status, problem.get("type"))
    return cls(status=status, type=problem.get("type"), title=problem.get("title"), detail=problem.get("detail"),
               pointer=problem.get("pointer"), errors=problem.get("errors"), problem=problem,
               retry_after=retry_after)
