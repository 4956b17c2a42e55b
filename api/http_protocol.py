"""The HTTP server's own protocol: uvicorn's h11 implementation, its request headers capped and its 400s problems.

uvicorn answers a request it cannot parse (a malformed request line, `Content-Length: abc`, headers beyond the
cap) itself, before the application sees it, with a text/plain 400. Every other error of the API is an RFC 9457
problem, so this one is too. h11, not httptools: httptools reads headers of any size (a 50 MB header was
accepted), h11 stops at MAX_HEADER_BYTES. Served with `uvicorn --http api.http_protocol:ProblemH11Protocol`.
"""

from __future__ import annotations

import h11
from uvicorn.protocols.http.h11_impl import H11Protocol

from api.problems import MEDIA_TYPE
from api.schemas import Problem

MAX_HEADER_BYTES = 64 * 1024
"""A request's line and headers together (uvicorn's h11 default is 16 KiB; a browser's cookies fit in 64)."""
UVICORN_HTTP = "api.http_protocol:ProblemH11Protocol"
"""The `--http` value every API process is started with."""


class ProblemH11Protocol(H11Protocol):
    def __init__(self, config, *args, **kwargs) -> None:
        config.h11_max_incomplete_event_size = MAX_HEADER_BYTES
        super().__init__(config, *args, **kwargs)

    def send_400_response(self, msg: str) -> None:
        body = Problem(title="Bad Request", status=400, detail=msg).model_dump_json(exclude_none=True).encode()
        headers = [
            (b"content-type", MEDIA_TYPE.encode()),
            (b"content-length", str(len(body)).encode()),
            (b"connection", b"close"),
        ]
        for event in (h11.Response(status_code=400, headers=headers, reason=b"Bad Request"), h11.Data(data=body)):
            self.transport.write(self.conn.send(event))
        self.transport.write(self.conn.send(h11.EndOfMessage()))
        self.transport.close()
