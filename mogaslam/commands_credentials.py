"""`mogaslam worker-credential NAME [--revoke]`: one Valkey user per worker machine, added or revoked alone.

Each credential is its own identity: what its worker posts is known to be its own (api.custody), and revoking
it cuts that machine off — its connections are closed, its outcomes no longer collected — without a new secret
for anyone else. The change goes to the home's credentials and ACL file, and, while the stack runs, to its Valkey
at once (`ACL LOAD`).
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path

from mogaslam.credentials import (
    CredentialError,
    Credentials,
    load_or_create,
    save,
    write_acl,
    write_private_file,
)
from mogaslam.embedded import DEFAULT_HOME, acl_path, running_valkey_port


def _worker_credential(args: argparse.Namespace) -> int:
    home = Path(args.home)
    try:
        before = load_or_create(home)
        after = before.without_worker(args.name) if args.revoke else before.with_worker(args.name)
    except (CredentialError, RuntimeError) as exc:
        print(f"mogaslam worker-credential: {exc}", file=sys.stderr)
        return 2
    save(home, after)
    write_acl(after, acl_path(home))
    port = running_valkey_port(home)
    live = port is not None and _apply(after, port, revoked=args.name if args.revoke else None)
    where = "the running stack's Valkey took it" if live else "the stack takes it when it starts"
    if args.revoke:
        (home / _url_file_name(args.name)).unlink(missing_ok=True)
        print(f"worker credential {args.name!r} revoked ({where}); its outcomes are no longer collected")
        return 0
    if port is None and args.valkey_port is None:
        print(f"worker credential {args.name!r} added; start the stack (or give --valkey-port) for its URL file")
        return 0
    url = after.worker_url(args.host, args.valkey_port or port, args.name)
    path = write_private_file(home / _url_file_name(args.name), url + "\n")
    print(f"worker credential {args.name!r} added ({where}); its URL (with the password) is in {path} (0600):")
    print(f"  copy it to that machine and run `mogaslam worker --url-file {path.name}`")
    return 0


def _url_file_name(user: str) -> str:
    return f"worker-credential-{user}.txt"


def _apply(credentials: Credentials, port: int, revoked: str | None) -> bool:
    """Make the running Valkey reload its ACL file; a revoked user's open connections are closed."""
    import redis

    connection = redis.Redis.from_url(credentials.controller_url("127.0.0.1", port), socket_timeout=5)
    try:
        connection.execute_command("ACL", "LOAD")
        if revoked is not None:
            with contextlib.suppress(redis.exceptions.ResponseError):  # no such user: its connections went with it
                connection.execute_command("CLIENT", "KILL", "USER", revoked)
    except redis.exceptions.RedisError as exc:
        print(f"mogaslam worker-credential: the stack's Valkey on port {port} did not take it ({exc})", file=sys.stderr)
        return False
    finally:
        connection.close()
    return True


def add_worker_credential(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "worker-credential",
        help="add (or --revoke) a worker machine's own Valkey user",
        description="One Valkey user per worker machine: it may take jobs and post their outcomes under its own "
        "name only, so a leaked credential forges nothing for other workers, and is revoked alone.",
    )
    p.add_argument("name", help="the credential's name: 1 to 64 letters, digits, '_' or '-'")
    p.add_argument("--revoke", action="store_true", help="delete it: its connections are closed at once")
    p.add_argument("--home", default=str(DEFAULT_HOME), help="the stack's home (default ~/.mogaslam)")
    p.add_argument("--host", default="127.0.0.1", help="the address the worker reaches Valkey at (its URL file)")
    p.add_argument("--valkey-port", type=int, help="the stack's Valkey port (default: the running stack's)")
    p.set_defaults(handler=_worker_credential)
