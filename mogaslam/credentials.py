"""The embedded stack's secrets: an API token and two Valkey users, made on first start, kept 0600 in its home.

Valkey's users (an ACL file beside its data):
- `default` (no password) may only PING: nobody reads or writes anything without credentials;
- `mogaslam` (the API and its controller) may do everything;
- `worker` may touch rq's keys (`rq:*`) and the three keys a job writes — its outcome, its beat and the wake
  list — and nothing else: a worker credential cannot read or write any study.
"""

from __future__ import annotations

import json
import os
import secrets
import stat
from dataclasses import asdict, dataclass
from pathlib import Path

from worker import keys

FILE_NAME = "credentials.json"
WORKER_KEYS = ("rq:*", keys.job_outcome("*"), keys.job_beat("*"), keys.WAKE)
WORKER_COMMANDS = "+@all -@dangerous +info +client|setname +client|getname +client|id"
"""rq reads INFO (the server's version) and names its connections; nothing else of @dangerous (KEYS, CONFIG,
FLUSHALL, MONITOR, ...)."""


@dataclass(frozen=True)
class Credentials:
    api_token: str
    controller_password: str
    worker_password: str

    def acl(self) -> str:
        """The Valkey ACL file's text."""
        worker_keys = " ".join(f"~{pattern}" for pattern in WORKER_KEYS)
        return (
            "user default on nopass resetkeys resetchannels -@all +ping\n"
            f"user mogaslam on >{self.controller_password} ~* &* +@all\n"
            f"user worker on >{self.worker_password} resetkeys {worker_keys} resetchannels &rq:* {WORKER_COMMANDS}\n"
        )

    def controller_url(self, host: str, port: int) -> str:
        return f"redis://mogaslam:{self.controller_password}@{host}:{port}/0"

    def worker_url(self, host: str, port: int) -> str:
        return f"redis://worker:{self.worker_password}@{host}:{port}/0"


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
    """The home's credentials, made (random, 256 bits each) on first use."""
    path = home / FILE_NAME
    if path.is_file():
        mode = stat.S_IMODE(path.lstat().st_mode)
        if mode & 0o077 or path.is_symlink():
            raise RuntimeError(
                f"{path} is open to other users (mode {mode:04o}{', a symlink' if path.is_symlink() else ''}): "
                f"`chmod 600 {path}` if nobody else could have read it, else delete it for new secrets"
            )
        return Credentials(**json.loads(path.read_text()))
    home.mkdir(parents=True, exist_ok=True)
    made = Credentials(*(secrets.token_urlsafe(32) for _ in range(3)))
    write_private_file(path, json.dumps(asdict(made), indent=2))
    return made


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
