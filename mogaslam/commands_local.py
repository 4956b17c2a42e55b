"""Commands that need no service: a map's metrics, one simulated mapping run."""

from __future__ import annotations

import argparse
import json
import math
import sys


def _metrics(args: argparse.Namespace) -> int:
    from slam_runner.maps.files import MapFileError, read_map
    from slam_runner.maps.metrics import map_metrics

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
    print(f"  eta_canvas (occ / all)   {metrics.eta_canvas:.5f}")
    print(f"  eta_known (occ / known)  {metrics.eta_known:.5f}")
    print("  (the thesis's eta averages the run's local maps: a saved map alone cannot give it)")
    print(f"  coverage                 {metrics.coverage_m2:.2f} m² known")
    return 0


def add_metrics(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("metrics", help="print the thesis map-quality metrics of a map_server map")
    p.add_argument("map", help="a map_server YAML, or a bare PGM/PNG")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--resolution", type=_positive_metres, default=0.05, help="metres per cell for a bare image (0.05)")
    p.set_defaults(handler=_metrics)


def _positive_metres(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not 0 < value < 100:  # NaN and infinity fail too
        raise argparse.ArgumentTypeError(f"must be a positive number of metres (below 100), got {text}")
    return value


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
    from slam_runner.backends.gmapping.locate import GmappingMissing
    from slam_runner.backends.rtabmap.locate import RtabmapMissing
    from slam_runner.maps.render import map_picture
    from slam_runner.process import RunFailed
    from slam_runner.world.model import WorldError

    try:
        params = dict(args.param) if args.backend == "gmapping" else _checked_params(dict(args.param))
        result = simulate(
            params,
            world=args.world,
            mode=args.mode,
            odometry=args.odometry,
            seed=args.seed,
            time_cap_s=args.time_cap,
            backend=args.backend,
            platform=args.platform,
        )
    except (ValueError, WorldError, RtabmapMissing, GmappingMissing) as exc:
        print(f"mogaslam run: {exc}", file=sys.stderr)
        return 2
    except RunFailed as exc:
        print(f"mogaslam run: the mapping run failed: {exc}", file=sys.stderr)
        return 1
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "map.pgm").write_bytes(result.pgm_bytes())
    (out / "map.yaml").write_text(result.map_yaml)
    picture = map_picture(
        result.occupancy(), np.array(result.estimated_path), np.array(result.true_path), result.closures
    )
    (out / "map.png").write_bytes(picture)
    _write_source_picture(result, out)
    summary = result.model_dump(exclude={"map_pgm_zlib", "estimated_path", "true_path"})
    (out / "metrics.json").write_text(json.dumps(summary, indent=2))
    gt = result.ground_truth
    print(
        f"{args.world} / {args.mode} / {args.odometry} / seed {args.seed}: {result.duration_s:.2f} s wall, "
        f"{gt.exploration_time_s:.0f} s simulated ({result.stats['stop_reason']})"
    )
    print(
        f"  objectives  n_c {result.metrics.n_c}  n_e {result.metrics.n_e}  eta {result.objectives['eta']:.5f} "
        f"(local maps)  eta_canvas {result.metrics.eta_canvas:.5f}  coverage {result.metrics.coverage_m2:.1f} m²"
    )
    print(
        f"  truth       ATE {gt.ate_m * 100:.1f} cm  occupied precision {gt.occupied_precision:.3f}  "
        f"recall {gt.occupied_recall:.3f}  free IoU {gt.free_iou:.3f}"
    )
    print(f"  closures    {gt.closures_accepted} accepted ({gt.closures_wrong} wrong), {gt.closures_rejected} rejected")
    print(f"  run         {result.stats['nodes']} nodes, {gt.coverage:.1%} of the reachable floor seen free")
    if gt.source_map is not None:
        agreement = gt.source_map
        print(f"  source map  (within {agreement.tolerance_m * 100:.0f} cm; side by side in {out}/source_vs_run.png)")
        print(f"    as saved  {_agreement_line(agreement)}")
        if agreement.aligned is not None:
            x, y, yaw = agreement.alignment
            print(
                f"    aligned   {_agreement_line(agreement.aligned)}  (the path's best fit: "
                f"{math.hypot(x, y) * 100:.1f} cm, {math.degrees(yaw):.2f}°)"
            )
    if args.backend == "gmapping":
        s = result.stats
        processed = f"{s['scans_processed']} of {s['scans']} scans processed, {s['map_updates']} map updates"
        print(f"  GMapping    {s['backend']}: {processed}")
    if args.backend == "rtabmap":
        print(
            f"  RTAB-Map    {result.stats['backend']}: {result.stats.get('words_per_frame', 0):.0f} words/frame, "
            f"{result.stats['nodes']} nodes, map from {result.stats.get('map_from', 'the bridge (OccupancyGrid)')}"
        )
    print(f"  wrote {out}/map.pgm, map.yaml, map.png, metrics.json")
    return 0


def _agreement_line(agreement) -> str:
    return (
        f"occupied precision {agreement.occupied_precision:.3f}  recall {agreement.occupied_recall:.3f}  "
        f"free IoU {agreement.free_iou:.3f}"
    )


def _checked_params(params: dict[str, float | int]) -> dict[str, float | int]:
    """The parameters as a study would take them: the thesis's three within their ranges (as the default
    `rtabmap` space checks them), any other known RTAB-Map parameter a finite number of its type."""
    import math

    from ga.space import RTABMAP
    from slam_runner import MIMIC_PARAMETERS as NAMES

    thesis = RTABMAP.validate_params({k: v for k, v in params.items() if k in RTABMAP.names}, complete=False)
    others = {k: v for k, v in params.items() if k not in RTABMAP.names}
    unknown = sorted(set(others) - set(NAMES))
    if unknown:
        raise ValueError(f"unknown RTAB-Map parameter(s) {', '.join(unknown)}; known: {', '.join(NAMES)}")
    for name, value in others.items():
        kind = NAMES[name][1]
        if not math.isfinite(value) or (kind is not float and value != int(value)):
            raise ValueError(f"parameter {name!r}: expected a finite {kind.__name__}, got {value}")
    return {**others, **thesis}


def _write_source_picture(result, out) -> None:
    """For a world derived from a real map: the source map and the run's map (aligned on its path) side by side."""
    import numpy as np

    from slam_runner.maps.occupancy import OccupancyMap
    from slam_runner.maps.render import agreement_picture
    from slam_runner.runs.world_cache import world_and_bank
    from slam_runner.truth.groundtruth import on_source_cells

    agreement = result.ground_truth.source_map
    world = world_and_bank(result.world)[0]
    source = world.source_map
    if agreement is None or source is None:
        return
    aligned = agreement.aligned or agreement
    resampled = on_source_cells(result.occupancy(), source, np.array(world.start_pose), np.array(agreement.alignment))
    caption = (
        f"run aligned on its path: occupied precision {aligned.occupied_precision:.3f}, recall "
        f"{aligned.occupied_recall:.3f} (within {agreement.tolerance_m * 100:.0f} cm), free IoU "
        f"{aligned.free_iou:.3f}; as saved {agreement.occupied_precision:.3f} / {agreement.occupied_recall:.3f}"
    )
    picture = agreement_picture(source, OccupancyMap(resampled, source.resolution_m, source.origin_m), caption)
    (out / "source_vs_run.png").write_bytes(picture)


def add_run(sub: argparse._SubParsersAction) -> None:
    from slam_runner.runs.setups import MODES
    from slam_runner.runs.simulate import BACKENDS
    from slam_runner.runs.world_cache import DEFAULT_TIME_CAP_S
    from slam_runner.world.model import BUILTIN_WORLDS

    p = sub.add_parser("run", help="one simulated mapping run; writes map.pgm, map.yaml, map.png, metrics.json")
    p.add_argument(
        "--backend",
        choices=BACKENDS,
        default="mimic",
        help="who makes the map: the fast built-in mimic, real RTAB-Map 0.23.8 (mogaslam rtabmap install), or real "
        "GMapping on a TurtleBot3 (mogaslam gmapping install)",
    )
    p.add_argument(
        "--platform",
        choices=("turtlebot2", "turtlebot3"),
        help="the robot: a TurtleBot2 with a Kinect (mimic, rtabmap) or a TurtleBot3 with its LDS-01 LiDAR "
        "(gmapping, or rtabmap in its LiDAR-only mode); default: the back-end's first",
    )
    p.add_argument(
        "--world",
        default="roboticslab",
        help=f"a built-in world ({', '.join(BUILTIN_WORLDS)}) or a world YAML file "
        "(e.g. from `mogaslam world from-map`)",
    )
    p.add_argument(
        "--mode",
        choices=MODES,
        default="deterministic",
        help="replay (one recording reprocessed, setup 1), deterministic (setup 2) or noisy (setup 3)",
    )
    p.add_argument(
        "--odometry",
        choices=("gazebo", "kobuki", "real"),
        default="gazebo",
        help="odometry error model: gazebo (near-perfect), kobuki (a TurtleBot2's drift), real (a TurtleBot3's)",
    )
    p.add_argument("--seed", type=int, default=0, help="the run's seed: the same seed gives the same map (0)")
    p.add_argument(
        "--param",
        type=_parse_param,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a parameter of the back-end, e.g. Vis/MinInliers=12 or particles=30 (repeatable)",
    )
    p.add_argument(
        "--time-cap",
        type=float,
        help=f"simulated seconds at most (default: the world's time_cap_s, else {DEFAULT_TIME_CAP_S:g})",
    )
    p.add_argument("--out", required=True, help="output directory")
    p.set_defaults(handler=_run)


def _rtabmap_install(args: argparse.Namespace) -> int:
    from pathlib import Path

    from slam_runner.backends.rtabmap.install import InstallError, install
    from slam_runner.backends.rtabmap.locate import RtabmapMissing

    try:
        install(
            src=Path(args.src) if args.src else None,
            prefix=Path(args.prefix) if args.prefix else None,
            jobs=args.jobs,
        )
    except (InstallError, RtabmapMissing) as exc:
        print(f"mogaslam rtabmap install: {exc}", file=sys.stderr)
        return 1
    return 0


def add_rtabmap(sub: argparse._SubParsersAction) -> None:
    from slam_runner.backends.rtabmap.locate import RTABMAP_VERSION

    p = sub.add_parser("rtabmap", help=f"real RTAB-Map {RTABMAP_VERSION}: install it and mogaslam's bridge")
    actions = p.add_subparsers(dest="action", required=True)
    i = actions.add_parser("install", help="build and install RTAB-Map and the bridge (does nothing if done)")
    i.add_argument("--src", help=f"the rtabmap-{RTABMAP_VERSION} source tarball (default: download the release)")
    i.add_argument("--prefix", help="install prefix (default: $MOGASLAM_RTABMAP_PREFIX or ~/.mogaslam/rtabmap)")
    i.add_argument("--jobs", type=int, help="parallel compile jobs (default: one per core)")
    i.set_defaults(handler=_rtabmap_install)


def _gmapping_install(args: argparse.Namespace) -> int:
    from pathlib import Path

    from slam_runner.backends.build import InstallError
    from slam_runner.backends.gmapping.install import install

    try:
        install(Path(args.src) if args.src else None, Path(args.prefix) if args.prefix else None, args.jobs)
    except InstallError as exc:
        print(f"mogaslam gmapping install: {exc}", file=sys.stderr)
        return 1
    return 0


def add_gmapping(sub: argparse._SubParsersAction) -> None:
    from slam_runner.backends.gmapping.locate import GMAPPING_SOURCE

    p = sub.add_parser("gmapping", help="real GMapping (openslam_gmapping): install it and mogaslam's bridge")
    actions = p.add_subparsers(dest="action", required=True)
    i = actions.add_parser("install", help="build GMapping and the bridge (does nothing if done)")
    i.add_argument("--src", help=f"the {GMAPPING_SOURCE}-src.tar.gz source tarball (needed the first time)")
    i.add_argument("--prefix", help="install prefix (default: $MOGASLAM_GMAPPING_PREFIX or ~/.mogaslam/gmapping)")
    i.add_argument("--jobs", type=int, help="parallel compile jobs (default: one per core)")
    i.set_defaults(handler=_gmapping_install)
