"""Jobs sealed by the controller, so a job altered in the queue cannot pass for the one it enqueued.

Any worker credential may write rq's job hashes (rq's workers need that), so one could rewrite a queued job —
another candidate's parameters, a cheaper runner — and an honest worker would run it and post the outcome. The
controller therefore seals every member it enqueues: an HMAC-SHA256, under a key kept in Valkey where no worker
user may read (worker.keys.SEAL_KEY), over the member's EvaluationJob exactly as the worker will run it. The
worker echoes the job and the seal with its outcome; the controller records the outcome only if the seal is its
own over that job and the job is the member it has in flight. (On a server without users every client may read
the key: the seal then guards against nothing but accidents, as the trust model says.)
"""

from __future__ import annotations

import hashlib
import hmac
import secrets

import redis

from api.store import InFlight
from worker import keys
from worker.protocol import EvaluationJob, EvaluationOutcome

KEY_BYTES = 32


def seal_key(connection: redis.Redis) -> bytes:
    """The controllers' shared key: made once (SET NX, so two controllers starting together agree), then kept."""
    connection.set(keys.SEAL_KEY, secrets.token_hex(KEY_BYTES), nx=True)
    key = connection.get(keys.SEAL_KEY)
    if key is None:  # deleted between the two calls: make it again
        return seal_key(connection)
    return key if isinstance(key, bytes) else key.encode()


def seal(key: bytes, job: EvaluationJob) -> str:
    return hmac.new(key, job.model_dump_json().encode(), hashlib.sha256).hexdigest()


def broken_seal(key: bytes, outcome: EvaluationOutcome, member: str, entry: InFlight) -> str | None:
    """Why the outcome's job is not the member the controller sealed and has in flight, or None."""
    job = outcome.job
    if job is None or not outcome.seal:
        return "it carries no sealed job"
    if not hmac.compare_digest(seal(key, job), outcome.seal):
        return "its job does not match its seal (altered in the queue?)"
    if job.job_id != member or job.request != entry.request:
        return f"its sealed job is {job.job_id!r}, not the member in flight {member!r}"
    return None
