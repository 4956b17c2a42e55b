"""`mogaslam world ...`: worlds for the simulator, derived from what the user already has (a robot's map)."""

from __future__ import annotations

import argparse
import sys


def _from_map(args: argparse.Namespace) -> int:
    from pathlib import Path

    from slam_runner.maps.files import MapFileError
    from slam_runner.world.from_map import FromMapOptions, derive_world_file
    from slam_runner.world.model import WorldError, load_world

    try:
        options = FromMapOptions(
            tolerance_m=args.tolerance,
            speckle_m2=args.speckle,
            furniture_max_m=args.furniture_max,
            furniture_height_m=args.furniture_height,
            wall_height_m=args.wall_height,
            wall_features_per_m2=args.wall_features,
            unseen_features_per_m2=args.unseen_features,
            furniture_features_per_m2=args.furniture_features,
            close_unknown=not args.keep_open,
        )
    except ValueError as exc:
        print(f"mogaslam world from-map: {exc}", file=sys.stderr)
        return 2
    out = Path(args.out)
    if not out.parent.is_dir():
        print(f"mogaslam world from-map: --out {out}: no directory {out.parent}", file=sys.stderr)
        return 2
    try:
        summary = derive_world_file(Path(args.map), out, options, name=args.name)
        world = load_world(out)
    except (MapFileError, WorldError) as exc:
        print(f"mogaslam world from-map: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"mogaslam world from-map: cannot write {out} ({exc.strerror})", file=sys.stderr)
        return 2
    x, y, _ = world.spec.start
    print(
        f"{out}: world {world.name!r} from {args.map}: {summary['wall_lines']} wall lines "
        f"({summary['wall_segments']} points), {summary['furniture']} furniture boxes, "
        f"{summary['speckle_dropped']} specks dropped; {summary['free_area_m2']} m² free, "
        f"start ({x:.2f}, {y:.2f}), time cap {summary['time_cap_s']:.0f} s simulated"
    )
    print(f"  try it: mogaslam run --world {out} --mode noisy --odometry kobuki --seed 1 --out run-{world.name}")
    return 0


def add_world(sub: argparse._SubParsersAction) -> None:
    from slam_runner.world.from_map import FromMapOptions

    d = FromMapOptions()
    world = sub.add_parser("world", help="make simulator worlds (from a real occupancy map)")
    commands = world.add_subparsers(dest="world_command", required=True)
    p = commands.add_parser(
        "from-map",
        help="a world from a map_server map (PGM + YAML): occupied structure becomes walls and furniture",
        description="Turn a robot's saved map into a simulator world in the map's own coordinates. The rule "
        "(slam_runner/world_from_map.py): occupied cells, and unknown cells next to free ones, are solid; specks "
        "are dropped; small blobs become furniture boxes; every other blob's outlines become walls.",
    )
    p.add_argument("map", help="the map_server YAML (its image beside it)")
    p.add_argument("--out", required=True, help="the world YAML to write")
    p.add_argument("--name", help="the world's name (default: the map's file name)")
    p.add_argument("--tolerance", type=float, default=d.tolerance_m, help="wall simplification tolerance, m")
    p.add_argument("--speckle", type=float, default=d.speckle_m2, help="blobs smaller than this (m²) are dropped")
    p.add_argument(
        "--furniture-max", type=float, default=d.furniture_max_m, help="blobs up to this long (m) become boxes"
    )
    p.add_argument("--furniture-height", type=float, default=d.furniture_height_m, help="box height, m")
    p.add_argument("--wall-height", type=float, default=d.wall_height_m, help="wall height, m")
    p.add_argument(
        "--wall-features", type=float, default=d.wall_features_per_m2, help="visual features per m² on walls"
    )
    p.add_argument(
        "--unseen-features",
        type=float,
        default=d.unseen_features_per_m2,
        help="features per m² on walls closing off unknown space",
    )
    p.add_argument(
        "--furniture-features", type=float, default=d.furniture_features_per_m2, help="features per m² on boxes"
    )
    p.add_argument(
        "--keep-open",
        action="store_true",
        help="do not wall off free space that ends in unknown (the robot may then leave the map)",
    )
    p.set_defaults(handler=_from_map)
