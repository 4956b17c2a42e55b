"""A bridge process: a native program spoken to in framed binary messages over its stdin/stdout (a request
{u32 type, u64 length, payload}, a reply {u32 status, u64 length, payload}, status 0 for success, else an error
text). One per mapping run, or — where the bridge serves many sessions (bridge_pool) — one per worker process.

Every reply has a deadline. A bridge that crashes, hangs or answers an error raises its back-end's failure with
the reason and the tail of its stderr, and its whole process group is killed: the evaluation fails, the worker
lives on. Each back-end's bridge is a small subclass that names itself and adds its requests.
"""

from __future__ import annotations

import contextlib
import os
import selectors
import signal
import struct
import subprocess
import tempfile
import time
from pathlib import Path

from slam_runner.process import RunFailed

HEADER = struct.Struct("<IQ")  # u32 type or status, u64 payload length
DEFAULT_REPLY_TIMEOUT_S = 120.0
EXIT_GRACE_S = 10.0  # how long a bridge that closed its pipes gets to exit before it is killed


class BridgeProcess:
    """One running bridge (a context manager: leaving it kills whatever is left)."""

    NAME = "bridge"
    """How failures name it ("RTAB-Map bridge exited with signal SIGSEGV")."""
    failure: type[RunFailed] = RunFailed

    def __init__(
        self, binary: Path, env: dict[str, str], timeout_s: float = DEFAULT_REPLY_TIMEOUT_S, args: tuple[str, ...] = ()
    ) -> None:
        self.timeout_s = timeout_s
        self._stderr = tempfile.TemporaryFile()  # noqa: SIM115 — closed by close(), after the process
        self._process = subprocess.Popen(
            [str(binary), *args],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=self._stderr,
            env=env,
            start_new_session=True,
        )

    def __enter__(self):
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def alive(self) -> bool:
        return self._process.poll() is None

    def wait_exit(self) -> None:
        """After the last request: the bridge exits by itself."""
        self._process.wait(timeout=self.timeout_s)

    def close(self) -> None:
        if self._process.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(self._process.pid, signal.SIGKILL)
            self._process.wait()
        for pipe in (self._process.stdin, self._process.stdout):
            if pipe is not None:
                pipe.close()
        self._stderr.close()

    def stderr_tail(self, lines: int = 12) -> str:
        if self._stderr.closed:
            return ""
        self._stderr.seek(0)
        text = self._stderr.read().decode(errors="replace")
        return "\n".join(text.strip().splitlines()[-lines:])

    # --- framing -----------------------------------------------------------------------------------------

    def _request(self, kind: int, payload: bytes) -> bytes:
        deadline = time.monotonic() + self.timeout_s
        self._send(HEADER.pack(kind, len(payload)) + payload, deadline)
        status, length = HEADER.unpack(self._receive(HEADER.size, deadline))
        body = self._receive(length, deadline)
        if status != 0:
            stderr = self.stderr_tail()
            self.close()
            detail = f"; stderr: {stderr}" if stderr else ""
            raise self.failure(f"{self.NAME} refused the request: {body.decode(errors='replace')}{detail}")
        return body

    def _fail(self, what: str, hung: bool = False) -> RunFailed:
        """The failure, with the exit status and stderr tail. A closed pipe usually means the bridge is dying:
        its pipes close a moment before its exit status can be read, so wait for it (a bridge that closed its
        pipes and lives on is killed after EXIT_GRACE_S); a hung bridge is killed at once."""
        if not hung:
            with contextlib.suppress(subprocess.TimeoutExpired):
                self._process.wait(timeout=EXIT_GRACE_S)
        code = self._process.poll()
        if code is None:
            os.killpg(self._process.pid, signal.SIGKILL)  # and anything it started
            self._process.wait()
        stderr = self.stderr_tail() or "(empty)"
        self.close()
        how = f"exited with {_describe_exit(code)}" if code is not None else what
        return self.failure(f"{self.NAME} {how}; stderr: {stderr}")

    def _send(self, data: bytes, deadline: float) -> None:
        assert self._process.stdin is not None
        fd = self._process.stdin.fileno()
        view = memoryview(data)
        with selectors.DefaultSelector() as selector:
            selector.register(fd, selectors.EVENT_WRITE)
            while view:
                if not selector.select(max(0.0, deadline - time.monotonic())):
                    raise self._fail(f"did not read its input within {self.timeout_s:g} s (hung)", hung=True)
                try:
                    written = os.write(fd, view[: 1 << 16])
                except BrokenPipeError:
                    raise self._fail("closed its input") from None
                view = view[written:]

    def _receive(self, size: int, deadline: float) -> bytes:
        assert self._process.stdout is not None
        fd = self._process.stdout.fileno()
        chunks, remaining = [], size
        with selectors.DefaultSelector() as selector:
            selector.register(fd, selectors.EVENT_READ)
            while remaining:
                if not selector.select(max(0.0, deadline - time.monotonic())):
                    raise self._fail(f"did not answer within {self.timeout_s:g} s (hung)", hung=True)
                chunk = os.read(fd, min(remaining, 1 << 20))
                if not chunk:
                    raise self._fail("closed its output")
                chunks.append(chunk)
                remaining -= len(chunk)
        return b"".join(chunks)


def _describe_exit(code: int) -> str:
    if code < 0:
        return f"signal {signal.Signals(-code).name}"
    return f"exit code {code}"
