"""Commands that need no service: a map's metrics, one simulated mapping run."""

from __future__ import annotations

import argparse
import json
import sys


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


def add_metrics(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("metrics", help="print the thesis map-quality metrics of a map_server map")
    p.add_argument("map", help="a map_server YAML, or a bare PGM/PNG")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--resolution", type=float, default=0.05, help="metres per cell for a bare image (0.05)")
    p.set_defaults(handler=_metrics)


def _parse_param(text: str) -> tuple[str, float | int]:
    name, sep, value = text.partition("=")
    if not sep or not name:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    try:
        number: float | int = int(value)
    except ValueError:
        try:
            number = float(value)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name}: {value!r} is not a number") from None
    return name, number


def _run(args: argparse.Namespace) -> int:
    from pathlib import Path

    import numpy as np

    from slam_runner import simulate
    from slam_runner.render import map_picture
    from slam_runner.world import WorldError

    try:
        result = simulate(
            dict(args.param),
            world=args.world,
            mode=args.mode,
            odometry=args.odometry,
            seed=args.seed,
            time_cap_s=args.time_cap,
        )
    except (ValueError, WorldError) as exc:
        print(f"mogaslam run: {exc}", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "map.pgm").write_bytes(result.pgm_bytes())
    (out / "map.yaml").write_text(result.map_yaml)
    picture = map_picture(
        result.occupancy(), np.array(result.estimated_path), np.array(result.true_path), result.closures
    )
    (out / "map.png").write_bytes(picture)
    summary = result.model_dump(exclude={"map_pgm_zlib", "estimated_path", "true_path"})
    (out / "metrics.json").write_text(json.dumps(summary, indent=2))
    gt = result.ground_truth
    print(
        f"{args.world} / {args.mode} / {args.odometry} / seed {args.seed}: {result.duration_s:.2f} s wall, "
        f"{gt.exploration_time_s:.0f} s simulated ({result.stats['stop_reason']})"
    )
    print(
        f"  objectives  n_c {result.metrics.n_c}  n_e {result.metrics.n_e}  eta {result.metrics.eta:.5f}  "
        f"coverage {result.metrics.coverage_m2:.1f} m²"
    )
    print(
        f"  truth       ATE {gt.ate_m * 100:.1f} cm  occupied precision {gt.occupied_precision:.3f}  "
        f"recall {gt.occupied_recall:.3f}  free IoU {gt.free_iou:.3f}"
    )
    print(f"  closures    {gt.closures_accepted} accepted ({gt.closures_wrong} wrong), {gt.closures_rejected} rejected")
    print(f"  wrote {out}/map.pgm, map.yaml, map.png, metrics.json")
    return 0


def add_run(sub: argparse._SubParsersAction) -> None:
    from slam_runner.simulate import DEFAULT_TIME_CAP_S, MODES

    p = sub.add_parser("run", help="one simulated mapping run; writes map.pgm, map.yaml, map.png, metrics.json")
    p.add_argument("--world", default="roboticslab", help="built-in world (roboticslab, qbot2_room) or a YAML file")
    p.add_argument("--mode", choices=MODES, default="deterministic")
    p.add_argument("--odometry", choices=("gazebo", "kobuki"), default="gazebo")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--param",
        type=_parse_param,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="an RTAB-Map parameter, e.g. Vis/MinInliers=12 (repeatable)",
    )
    p.add_argument("--time-cap", type=float, default=DEFAULT_TIME_CAP_S, help="simulated seconds at most")
    p.add_argument("--out", required=True, help="output directory")
    p.set_defaults(handler=_run)
