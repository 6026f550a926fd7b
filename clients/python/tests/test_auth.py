"""A server with an API token (SPECULA_API_TOKEN): the client sends it as a bearer token."""
import pytest

from specula_client import AuthenticationError, Client

from conftest import MEDIUM, TOKEN, scene


def test_no_token_or_a_wrong_one_is_401(auth_server):
    for token in (None, "wrong-token"):
        c = Client(auth_server.url, token=token, timeout=10)
        for call in (c.jobs, lambda: c.validate(scene()), lambda: c.render(scene()), lambda: c.submit(scene())):
            with pytest.raises(AuthenticationError) as e:
                call()
            assert e.value.status == 401 and e.value.slug == "unauthorized"


def test_with_the_token_everything_works(auth_server):
    c = Client(auth_server.url, token=TOKEN, timeout=10)
    c.validate(scene())
    assert c.render(scene(16, 8))[:4] == b"\x89PNG"
    job = c.submit(MEDIUM)
    events = list(c.events(job))
    assert events[-1].event == "done" and events[-1].status["state"] == "succeeded"
    assert c.wait(job, progress=False)["state"] == "succeeded"
    assert c.status(job)["state"] == "succeeded"
    assert c.image(job)[:4] == b"\x89PNG"
    assert job["id"] in [j["id"] for j in c.jobs()]
    c.delete(job)
    with pytest.raises(AuthenticationError):
        Client(auth_server.url).events(job).__next__()  # the stream too
