"""Bridges kept between runs: starting a bridge (loading RTAB-Map's libraries, its parameter table) is a fixed
cost of a few hundred milliseconds per run, paid once per worker process instead.

A bridge that serves many sessions makes its library state afresh at each INIT (a new `Rtabmap`, cache and grid);
a pooled bridge is handed to one run at a time and goes back only after a FINISH that succeeded. Anything else —
a failure, a run abandoned halfway, a bridge that died — closes it, so a broken bridge never serves another run.
A forked child starts with an empty pool (its parent's bridges are the parent's), and a bridge is retired after
`max_sessions` runs so whatever a library leaks stays bounded.
"""

from __future__ import annotations

import atexit
import os
import threading
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from typing import Protocol, TypeVar


class Reusable(Protocol):
    timeout_s: float
    finished: bool

    def alive(self) -> bool: ...

    def close(self) -> None: ...


B = TypeVar("B", bound=Reusable)


class BridgePool:
    """At most one idle bridge per key (a key names the binary and its environment)."""

    def __init__(self, max_sessions: int = 50) -> None:
        self.max_sessions = max_sessions
        self._idle: dict[object, tuple[Reusable, int]] = {}
        self._lock = threading.Lock()
        self._pid = os.getpid()
        atexit.register(self.close_all)

    @contextmanager
    def session(self, key: object, start: Callable[[], B], timeout_s: float) -> Iterator[B]:
        """A bridge for one run: the idle one for `key` if it is alive, else `start()`."""
        bridge, sessions = self._take(key)
        if bridge is None or not bridge.alive():
            if bridge is not None:
                bridge.close()
            bridge, sessions = start(), 0
        bridge.timeout_s = timeout_s
        bridge.finished = False
        try:
            yield bridge  # type: ignore[misc]
        except BaseException:
            bridge.close()
            raise
        if bridge.finished and bridge.alive() and sessions + 1 < self.max_sessions:
            self._give_back(key, bridge, sessions + 1)
        else:
            bridge.close()

    def idle(self) -> Mapping[object, Reusable]:
        """The bridges waiting for a run, by key (for tests and benches)."""
        with self._lock:
            return {key: bridge for key, (bridge, _) in self._idle.items()}

    def close_all(self) -> None:
        with self._lock:
            idle, self._idle = self._idle, {}
        if self._pid == os.getpid():
            for bridge, _ in idle.values():
                bridge.close()

    def _take(self, key: object) -> tuple[Reusable | None, int]:
        with self._lock:
            if self._pid != os.getpid():  # a forked child: the parent's bridges are not ours to use or kill
                self._idle, self._pid = {}, os.getpid()
            return self._idle.pop(key, (None, 0))

    def _give_back(self, key: object, bridge: Reusable, sessions: int) -> None:
        with self._lock:
            previous = self._idle.pop(key, None)
            self._idle[key] = (bridge, sessions)
        if previous is not None:  # two runs of one key at once (threads): keep one
            previous[0].close()
