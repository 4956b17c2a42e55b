"""Finished generations served from memory: a generation's record never changes once it is ranked.

A dashboard polls every two seconds, a lab has many of them, and each `GET /studies/{id}/generations/{g}` used to
re-read the pool's candidates and evaluation records from Valkey and re-serialise them — work that competed with
the controller for the same cores and slowed the study it was watching. Once the controller has written
generation g, every byte of its view is fixed (the members' parameters, objectives, evaluations and ground truth
are all committed with or before it), so each API process keeps the serialised JSON of the generations it served
(bounded in bytes, least recently used out first) and names each with an ETag: a client that sends
`If-None-Match` gets a 304 without the body. A deleted study's entries are never served again: a study id is
never reused and every route checks that the study exists first.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable
from importlib.metadata import PackageNotFoundError, version

MAX_BYTES = 32 * 2**20
"""What one API process may hold (a population-50 generation is ~60 KB)."""


def _release() -> str:
    try:
        return version("mogaslam")
    except PackageNotFoundError:
        return "dev"


RELEASE = _release()
"""Part of every ETag: another release may serialise the same generation differently."""


class GenerationCache:
    """Serialised views of finished generations, by (study, generation), and per-generation summaries."""

    def __init__(self, max_bytes: int = MAX_BYTES) -> None:
        self.max_bytes = max_bytes
        self._bodies: OrderedDict[tuple[str, int], bytes] = OrderedDict()
        self._size = 0
        self._summaries: OrderedDict[tuple[str, int], object] = OrderedDict()
        self._lock = threading.Lock()  # routes run in a thread pool
        self._building: dict[tuple[str, int], threading.Lock] = {}

    @staticmethod
    def etag(study: str, generation: int) -> str:
        return f'"{study}-g{generation}-{RELEASE}"'

    @staticmethod
    def list_etag(study: str, done: int) -> str:
        """The list of summaries changes only when a generation finishes."""
        return f'"{study}-n{done}-{RELEASE}"'

    def body(self, study: str, generation: int, build: Callable[[], bytes]) -> bytes:
        """The generation's body, built once: when a generation finishes, every dashboard asks for it at once, and
        the first request builds it while the others wait for that body (instead of each reading and
        serialising the same records from Valkey)."""
        key = (study, generation)
        held = self._held(key)
        if held is not None:
            return held
        with self._lock:
            gate = self._building.setdefault(key, threading.Lock())
        with gate:
            held = self._held(key)
            if held is not None:
                return held
            try:
                body = build()
                self._keep(key, body)
            finally:
                with self._lock:
                    self._building.pop(key, None)
        return body

    def _held(self, key: tuple[str, int]) -> bytes | None:
        with self._lock:
            body = self._bodies.get(key)
            if body is not None:
                self._bodies.move_to_end(key)
            return body

    def _keep(self, key: tuple[str, int], body: bytes) -> None:
        if len(body) > self.max_bytes:
            return
        with self._lock:
            if key not in self._bodies:
                self._bodies[key] = body
                self._size += len(body)
            while self._size > self.max_bytes:
                _, dropped = self._bodies.popitem(last=False)
                self._size -= len(dropped)

    def summaries(self, study: str, done: int, build: Callable[[list[int]], list[object]]) -> list[object]:
        """The summaries of generations 0..done-1, building only those not yet held."""
        with self._lock:
            missing = [g for g in range(done) if (study, g) not in self._summaries]
        built = build(missing) if missing else []
        with self._lock:
            for g, summary in zip(missing, built, strict=True):
                self._summaries[(study, g)] = summary
            for g in range(done):
                self._summaries.move_to_end((study, g))
            while len(self._summaries) > 100_000:  # a summary is ~300 B: 30 MB at most
                self._summaries.popitem(last=False)
            return [self._summaries[(study, g)] for g in range(done)]
