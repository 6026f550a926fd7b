"""The event-stream parser on the server's framing and on the general format."""
from specula_client import sse

SERVER = b'event: status\nid: 1\ndata: {"state":"running"}\n\n: keep-alive\n\nevent: done\nid: 2\ndata: {"state":"succeeded"}\n\n'


def events(chunks):
    return [(e.event, e.id, e.data) for e in sse.parse(chunks)]


def test_the_server_framing_in_any_chunking():
    want = [("status", "1", '{"state":"running"}'), ("done", "2", '{"state":"succeeded"}')]
    assert events([SERVER]) == want
    assert events([SERVER[i:i + 1] for i in range(len(SERVER))]) == want
    assert [e.status["state"] for e in sse.parse([SERVER])] == ["running", "succeeded"]


def test_the_general_format():
    text = "\ufeffdata: a\r\ndata:b\r\n\r\nevent: x\rdata\r\rretry: 5\nid: 7\ndata:  c\n\ndata: cut off"
    raw = text.encode()
    got = [(e.event, e.id, e.data, e.retry) for e in sse.parse([raw[:17], raw[17:18], raw[18:]])]
    assert got == [("message", None, "a\nb", None), ("x", None, "", None), ("message", "7", " c", 5)]
