"""The `mogaslam` command: one subcommand per job, each importing only what it needs."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Sequence

from mogaslam import commands_credentials, commands_local, commands_service, commands_world

Command = Callable[[argparse.Namespace], int]
ADDERS = (
    commands_local.add_metrics,
    commands_local.add_run,
    commands_local.add_rtabmap,
    commands_local.add_gmapping,
    commands_world.add_world,
    commands_service.add_worker,
    commands_service.add_up,
    commands_service.add_controller,
    commands_service.add_submit,
    commands_service.add_status,
    commands_service.add_results,
    commands_service.add_report,
    commands_service.add_cancel,
    commands_service.add_validate,
    commands_service.add_verify,
    commands_service.add_export,
    commands_service.add_demo,
    commands_credentials.add_worker_credential,
)


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("mogaslam")
    except PackageNotFoundError:  # run from a checkout that was never installed
        return "(not installed)"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="mogaslam", description="Multi-objective genetic tuning of SLAM parameters.")
    parser.add_argument("--version", action="version", version=f"mogaslam {_version()}")
    sub = parser.add_subparsers(dest="command", required=True)
    for add in ADDERS:
        add(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    from mogaslam.client import ApiError

    args = build_parser().parse_args(argv)
    handler: Command = args.handler
    try:
        return handler(args)
    except ApiError as exc:  # the API said no, or cannot be reached: one line, no traceback
        print(f"mogaslam {args.command}: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # `mogaslam report ID | head`: the reader has gone, nothing is wrong
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no second error flushing stdout at exit
        return 0
    except OSError as exc:  # a file it cannot write or read (--out on a file, an unwritable directory): one line
        where = f" {exc.filename}" if exc.filename else ""
        print(f"mogaslam {args.command}:{where}: {exc.strerror or exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
