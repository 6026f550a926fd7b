"""Server-sent events (the WHATWG event-stream format), parsed from a stream of byte chunks.

The server sends `event: status` / `event: done`, `id: N` and one `data:` line of JSON per event,
and `: keep-alive` comments when idle; the parser takes the general format (CRLF, CR or LF line
ends, several data lines, fields without a value, comments) so that a proxy's reframing does no harm.
"""
from __future__ import annotations

import codecs
import json
from dataclasses import dataclass, field
from typing import Iterable, Iterator, Optional


@dataclass
class Event:
    event: str
    data: str
    id: Optional[str] = None
    retry: Optional[int] = None
    _json: object = field(default=None, repr=False, compare=False)

    @property
    def status(self):
        """The data as JSON: for the server's events, the job's status document."""
        if self._json is None:
            self._json = json.loads(self.data)
        return self._json


def _lines(chunks: Iterable[bytes]) -> Iterator[str]:
    decoder = codecs.getincrementaldecoder("utf-8")(errors="replace")
    buf = ""
    first = True
    for chunk in chunks:
        buf += decoder.decode(chunk)
        if first and buf:
            buf = buf.lstrip("\ufeff")
            first = False
        start = 0
        while True:
            cr, lf = buf.find("\r", start), buf.find("\n", start)
            ends = [i for i in (cr, lf) if i >= 0]
            if not ends:
                break
            end = min(ends)
            if buf[end] == "\r":
                if end + 1 == len(buf):
                    break  # a CR at the end of the chunk: the LF of a CRLF may follow
                step = 2 if buf[end + 1] == "\n" else 1
            else:
                step = 1
            yield buf[start:end]
            start = end + step
        buf = buf[start:]
    buf += decoder.decode(b"", final=True)
    if buf.endswith("\r"):
        yield buf[:-1]
    # an unterminated last line is dropped, as an unterminated last event is


def parse(chunks: Iterable[bytes]) -> Iterator[Event]:
    """The events of a stream, in order; an event cut off by the end of the stream is dropped."""
    event, data, last_id, retry = "", [], None, None
    for line in _lines(chunks):
        if line == "":
            if data:
                yield Event(event or "message", "\n".join(data), last_id, retry)
            event, data = "", []
            continue
        if line.startswith(":"):
            continue  # a comment (the server's keep-alive)
        name, sep, value = line.partition(":")
        if sep and value.startswith(" "):
            value = value[1:]
        if name == "event":
            event = value
        elif name == "data":
            data.append(value)
        elif name == "id":
            if "\0" not in value:
                last_id = value
        elif name == "retry":
            if value.isdigit():
                retry = int(value)
