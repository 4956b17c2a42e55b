"""The `mogaslam` command: one subcommand per job, each importing only what it needs."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence

Command = Callable[[argparse.Namespace], int]


def _metrics(args: argparse.Namespace) -> int:
    from slam_runner.mapio import MapFileError, read_map
    from slam_runner.metrics import map_metrics

    try:
        metrics = map_metrics(read_map(args.map, resolution_m=args.resolution))
    except MapFileError as exc:
        print(f"mogaslam metrics: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(metrics.model_dump(), indent=2))
        return 0
    print(f"{args.map}: {metrics.width}x{metrics.height} cells at {metrics.resolution_m:g} m")
    print(f"  n_c (Harris corners)     {metrics.n_c}")
    print(f"  n_e (contours)           {metrics.n_e}")
    print(f"  eta (occupied / all)     {metrics.eta:.5f}")
    print(f"  eta_known (occ / known)  {metrics.eta_known:.5f}")
    print(f"  coverage                 {metrics.coverage_m2:.2f} m² known")
    return 0


def _add_metrics(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("metrics", help="print the thesis map-quality metrics of a map_server map")
    p.add_argument("map", help="a map_server YAML, or a bare PGM/PNG")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--resolution", type=float, default=0.05, help="metres per cell for a bare image (0.05)")
    p.set_defaults(handler=_metrics)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="mogaslam", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    for add in (_add_metrics,):
        add(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    handler: Command = args.handler
    return handler(args)


if __name__ == "__main__":
    raise SystemExit(main())
