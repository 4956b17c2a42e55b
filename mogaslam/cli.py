"""The `mogaslam` command: one subcommand per job, each importing only what it needs."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

from mogaslam import commands_local, commands_service, commands_world

Command = Callable[[argparse.Namespace], int]
ADDERS = (
    commands_local.add_metrics,
    commands_local.add_run,
    commands_local.add_rtabmap,
    commands_world.add_world,
    commands_service.add_worker,
    commands_service.add_up,
    commands_service.add_submit,
    commands_service.add_status,
    commands_service.add_results,
    commands_service.add_report,
    commands_service.add_export,
    commands_service.add_demo,
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="mogaslam", description="Multi-objective genetic tuning of SLAM parameters.")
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


if __name__ == "__main__":
    raise SystemExit(main())
