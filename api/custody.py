"""Who holds a job: the worker whose taken list it was moved into.

A worker takes a job by moving its id from the queue into its own taken list in one atomic LMOVE
(worker.rqworker.TakingQueue), and posts its beat and outcomes under its own namespace; the stack's ACL lets a
Valkey user write only there (worker.identity). So the controller reads a job's holder from where its id lies,
and its outcome and beat only from that holder's keys. Another credential can push the id into its own list, but
not take it from the holder's: the job then has two holders, and the controller records neither's outcome for it
(the members fail saying so, and are retried). A job still in its queue, or in nobody's list, was not taken yet.
"""

from __future__ import annotations

import time

import redis

from worker import keys
from worker.identity import ANONYMOUS
from worker.protocol import EvaluationOutcome

USERS_TTL_S = 5.0
"""How long the controller trusts its list of Valkey users (a credential added or revoked shows within this)."""


class Custody:
    """The holders of jobs, read from the users' taken lists (one round trip for any number of jobs)."""

    def __init__(self, connection: redis.Redis) -> None:
        self.redis = connection
        self._users: tuple[float, list[str]] = (-USERS_TTL_S, [])

    def users(self) -> list[str]:
        """Valkey's users (`ACL USERS`, re-read every USERS_TTL_S); `default` alone on a server without users."""
        read_at, users = self._users
        if time.monotonic() - read_at >= USERS_TTL_S:
            try:
                users = sorted(u.decode() if isinstance(u, bytes) else str(u) for u in self.redis.acl_users())
            except redis.exceptions.ResponseError:
                users = [ANONYMOUS]
            self._users = (time.monotonic(), users)
        return users

    def holders(self, job_ids: list[str], queue_key: str) -> dict[str, tuple[str, ...]]:
        """Each job's holders: none (still in its queue `queue_key`, or in nobody's list: not taken), one (its
        worker), or several (a credential claims another's job). A claim on a job still queued holds nothing:
        only the worker that moved it out of the queue took it."""
        users = self.users()
        with self.redis.pipeline(transaction=False) as pipe:
            for job in job_ids:
                pipe.lpos(queue_key, job)
                for user in users:
                    pipe.lpos(keys.worker_taken(user), job)
            found = pipe.execute()
        width = 1 + len(users)
        held: dict[str, tuple[str, ...]] = {}
        for i, job in enumerate(job_ids):
            queued, *places = found[i * width : (i + 1) * width]
            held[job] = (
                () if queued is not None else tuple(u for u, at in zip(users, places, strict=True) if at is not None)
            )
        return held


def contested(holders: tuple[str, ...]) -> str:
    """The failure reason of a job in more than one taken list."""
    return f"refused: the job was taken by more than one worker credential ({', '.join(holders)})"


def attributed(outcome: EvaluationOutcome, holder: str) -> EvaluationOutcome:
    """The outcome under the name of the worker that holds its job: the rq worker name it reports if that name is
    the holder's own (`holder.…`), else the holder's credential — never a name the outcome merely claims."""
    if outcome.worker.startswith(f"{holder}."):
        return outcome
    return outcome.model_copy(update={"worker": holder})
