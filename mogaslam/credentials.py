"""The embedded stack's secrets: an API token and Valkey users, made on first start, kept 0600 in its home.

Valkey's users (an ACL file beside its data):
- `default` (no password) may only PING: nobody reads or writes anything without credentials;
- `mogaslam` (the API and its controller) may do everything;
- one user per worker credential — `local` for the stack's own workers, `worker` for the files `up` writes for
  other machines, and one per `mogaslam worker-credential NAME` — each allowed exactly what an rq worker and a
  mogaslam job need (WORKER_COMMANDS; no script, no SCAN, no SELECT, no PUBLISH), on rq's keys, its own rq
  registration and pub/sub channel, and its own namespace (worker.keys.worker_namespace): it can read or write
  no study, and write nothing in another worker's name.
"""

from __future__ import annotations

import json
import os
import secrets
import stat
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

from worker import keys
from worker.identity import USER_PATTERN

FILE_NAME = "credentials.json"
LOCAL_WORKER = "local"
"""The user the stack's own workers connect as."""
SHARED_WORKER = "worker"
"""The user of the worker URL files `up --valkey-listen` writes: one identity for every machine given that file."""
RESERVED_USERS = ("default", "mogaslam")

RQ_KEYS = (
    "rq:queue:*", "rq:queues", "rq:job:*", "rq:results:*", "rq:execution:*", "rq:executions:*", "rq:registry:*",
    "rq:wip:*", "rq:finished:*", "rq:failed:*", "rq:deferred:*", "rq:ready:*", "rq:scheduled:*", "rq:canceled:*",
    "rq:clean_registries:*", "rq:clean_started_registry:*", "rq:clean_groups", "rq:groups", "rq:group:*",
    "rq:rl-keys", "rq:workers", "rq:workers:*",
)  # fmt: skip
"""rq's keys a worker reads and writes; other workers' registrations (`rq:worker:*`) and the suspension flag it
may only read."""
WORKER_COMMANDS = (
    "+ping +echo +info +hello +client|setname +client|getname +client|id +client|info +client|setinfo +acl|whoami "
    "+multi +exec +discard +watch +unwatch "
    "+exists +type +del +unlink +expire +pexpire +expireat +pexpireat +persist +ttl +pttl "
    "+get +set +setex +psetex +setnx +mget +incr +incrby "
    "+hset +hsetnx +hmset +hget +hmget +hgetall +hdel +hexists +hincrby +hincrbyfloat +hkeys +hvals +hlen "
    "+lpush +rpush +lpop +rpop +blpop +lmove +blmove +lrange +ltrim +lrem +llen +lpos +lindex "
    "+sadd +srem +smembers +sismember +scard "
    "+zadd +zrem +zrange +zrangebyscore +zrevrangebyscore +zremrangebyscore +zscore +zcard +zcount "
    "+xadd +xrange +xrevrange +xtrim +xlen "
    "+subscribe +unsubscribe"
)
"""What rq's worker and a mogaslam job send (read from a MONITOR of a study and from rq 3.1's source), and nothing
else: no EVAL/EVALSHA/FCALL or SCRIPT/FUNCTION (a worker runs no script), no SCAN or KEYS, no SELECT, no PUBLISH
(rq's commands to a worker come from the controller), no CONFIG, FLUSH*, MONITOR, CLIENT KILL or SHUTDOWN."""


def worker_acl(user: str, password: str) -> str:
    """The ACL line of a worker user: its commands on rq's keys, its own registration, channel and namespace."""
    own = f"~rq:worker:{user}.* ~{keys.worker_namespace(user)}* ~{keys.WAKE}"
    rq = " ".join(f"~{pattern}" for pattern in RQ_KEYS)
    return (
        f"user {user} on >{password} resetkeys {rq} {own} %R~rq:worker:* %R~rq:suspended "
        f"resetchannels &rq:pubsub:{user}.* -@all {WORKER_COMMANDS}"
    )


class CredentialError(ValueError):
    """A worker credential that cannot be added or revoked (its name, a reserved user, one that does not exist)."""


@dataclass(frozen=True)
class Credentials:
    api_token: str
    controller_password: str
    worker_password: str
    """The SHARED_WORKER user's (the field name kept from when it was the only worker user)."""
    workers: dict[str, str] = field(default_factory=dict)
    """Every other worker user's password by name (LOCAL_WORKER's among them)."""

    def worker_users(self) -> dict[str, str]:
        return {SHARED_WORKER: self.worker_password, **self.workers}

    def acl(self) -> str:
        """The Valkey ACL file's text."""
        lines = [
            "user default on nopass resetkeys resetchannels -@all +ping",
            f"user mogaslam on >{self.controller_password} ~* &* +@all",
            *(worker_acl(user, password) for user, password in sorted(self.worker_users().items())),
        ]
        return "\n".join(lines) + "\n"

    def controller_url(self, host: str, port: int) -> str:
        return f"redis://mogaslam:{self.controller_password}@{host}:{port}/0"

    def worker_url(self, host: str, port: int, user: str = SHARED_WORKER) -> str:
        return f"redis://{user}:{self.worker_users()[user]}@{host}:{port}/0"

    def with_worker(self, user: str) -> Credentials:
        """These credentials with a new worker user (a fresh random password)."""
        _check_name(user)
        if user in self.worker_users():
            raise CredentialError(f"worker credential {user!r} exists already (revoke it first for a new password)")
        return replace(self, workers={**self.workers, user: secrets.token_urlsafe(32)})

    def without_worker(self, user: str) -> Credentials:
        if user not in self.workers:
            known = ", ".join(sorted(self.workers)) or "none"
            raise CredentialError(f"no worker credential {user!r} to revoke (revocable: {known})")
        return replace(self, workers={u: p for u, p in self.workers.items() if u != user})


def _check_name(user: str) -> None:
    if not USER_PATTERN.fullmatch(user):
        raise CredentialError(f"worker credential name {user!r}: 1 to 64 letters, digits, '_' or '-'")
    if user in RESERVED_USERS:
        raise CredentialError(f"worker credential name {user!r} is reserved")


def write_private_file(path: Path, text: str) -> Path:
    """Create or replace `path` readable by its owner only (never world-readable, not even for a moment)."""
    temporary = path.with_suffix(path.suffix + ".tmp")
    temporary.unlink(missing_ok=True)
    descriptor = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(descriptor, "w") as out:
        out.write(text)
    os.replace(temporary, path)
    return path


def load_or_create(home: Path) -> Credentials:
    """The home's credentials, made (random, 256 bits each) on first use; a home from before per-worker users gets
    its LOCAL_WORKER user added."""
    path = home / FILE_NAME
    if path.is_file():
        mode = stat.S_IMODE(path.lstat().st_mode)
        if mode & 0o077 or path.is_symlink():
            raise RuntimeError(
                f"{path} is open to other users (mode {mode:04o}{', a symlink' if path.is_symlink() else ''}): "
                f"`chmod 600 {path}` if nobody else could have read it, else delete it for new secrets"
            )
        credentials = Credentials(**json.loads(path.read_text()))
        if LOCAL_WORKER in credentials.workers:
            return credentials
        return save(home, credentials.with_worker(LOCAL_WORKER))
    home.mkdir(parents=True, exist_ok=True)
    made = Credentials(*(secrets.token_urlsafe(32) for _ in range(3)))
    return save(home, made.with_worker(LOCAL_WORKER))


def save(home: Path, credentials: Credentials) -> Credentials:
    write_private_file(home / FILE_NAME, json.dumps(asdict(credentials), indent=2))
    return credentials


def write_acl(credentials: Credentials, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    write_private_file(path, credentials.acl())
    return path


def api_token_from_home(home: Path) -> str | None:
    """The API token `mogaslam up` made in this home, if any (the CLI uses it without being told)."""
    path = home / FILE_NAME
    try:
        return json.loads(path.read_text())["api_token"]
    except (OSError, ValueError, KeyError):
        return None
