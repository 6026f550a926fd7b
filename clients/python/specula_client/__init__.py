"""A Python client for the Specula render server (api/openapi.yaml).

    from specula_client import Client
    client = Client("http://localhost:8080", token=None)
    png = client.render("scenes/soft_shadows.json")
"""
from .client import Client, decode_png, scene_body
from .errors import (AuthenticationError, BadRequestError, ClientError, ConflictError, IdempotencyKeyReusedError,
                     InvalidSceneError, NotAcceptableError, NotFoundError, PayloadTooLargeError, QueueFullError,
                     ServerError, ServiceUnavailableError, SpeculaError)
from .sse import Event

__version__ = "0.1.0"

__all__ = [
    "Client", "Event", "decode_png", "scene_body",
    "SpeculaError", "ClientError", "BadRequestError", "InvalidSceneError", "AuthenticationError", "NotFoundError",
    "NotAcceptableError", "ConflictError", "PayloadTooLargeError", "IdempotencyKeyReusedError", "QueueFullError",
    "ServerError", "ServiceUnavailableError",
]
