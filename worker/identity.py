"""Who a worker is: the Valkey user its connection is logged in as.

The name is not the worker's to choose. The stack gives every worker credential its own Valkey user whose ACL
lets it write only under its own name (worker.keys.worker_namespace, rq's `rq:worker:<user>.*`, the pub/sub
channel `rq:pubsub:<user>.*`), so what a worker writes is known to be its own. A server without users (a bare
Valkey in tests, Redis before 6) logs every client in as `default`: one identity for all, as before.
"""

from __future__ import annotations

import re

import redis

USER_PATTERN = re.compile(r"[A-Za-z0-9_-]{1,64}")
"""Names the stack issues: no `:`, `.`, `*` or space, so a user's key and channel patterns never reach another's."""

ANONYMOUS = "default"


def whoami(connection: redis.Redis) -> str:
    """The connection's Valkey user (`ACL WHOAMI`); `default` on a server that has no ACL."""
    try:
        name = connection.execute_command("ACL", "WHOAMI")
    except redis.exceptions.ResponseError:  # no ACL command (Redis < 6)
        return ANONYMOUS
    return name.decode() if isinstance(name, bytes) else str(name)


def worker_name(user: str, suffix: str) -> str:
    """An rq worker name under the user's own prefix (`user.suffix`): the only names its ACL lets it register."""
    return f"{user}.{suffix}"
