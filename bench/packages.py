"""Two SLAM packages, two robots, the buildings TurtleBot3s really mapped: real GMapping on a TurtleBot3's LiDAR
(its launch's defaults, and a set a short study tuned), real RTAB-Map on the same LiDAR alone (its TurtleBot3
launch's defaults, and a set the same short study tuned in space rtabmap-lidar), and real RTAB-Map on a
TurtleBot2's Kinect.

    python bench/packages.py [--seeds 5] [--lidar-seeds 20] [--jobs 2] [--office-cap 240]
                             [--study-population 6 --study-generations 2]

Worlds: `tb3_world` derived from ../shared/data/real-maps/tb3_world.yaml (as `mogaslam world from-map` derives it)
and the built-in `tb3_office` (derived from tb3_office_raw), its exploration capped at --office-cap simulated
seconds (its own cap is 1150 s; 240 s already take GMapping 2–3 minutes of wall time a run here). Both robots with
a real robot's odometry drift (TurtleBot3 `real`, TurtleBot2 `kobuki`), setup 3.

Each tuned set comes from an in-process study (ga's ask/tell, DR, objectives ATE and occupied error, the
constraint coverage loss ≤ 0.5) on tb3_world ("tuned"; RTAB-Map on the TurtleBot3, whose runs take seconds, also
on the office: "office-tuned"); every configuration is then run on `--seeds` held-out seeds no study run used
(ga.seeds.held_out_seeds), the same seeds for each — RTAB-Map on the TurtleBot3 on the first `--lidar-seeds` of
that sequence — so tuned and default compare paired (api.comparison: mean difference, t interval, Wilcoxon
signed-rank p). Every run is cached (resumable across sittings); the first seed's maps are drawn next to the cache
as PNGs. Prints wall time, ATE, occupied precision/recall against the world, and the aligned agreement with the
real source map.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import statistics
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from api.comparison import compare_paired
from ga import Constraint, Evaluation, EvaluationPolicy, MogaConfig, ask, start, tell
from ga.seeds import held_out_seeds
from ga.space import GMAPPING, RTABMAP_LIDAR, ParameterSpace
from slam_runner import ROBOT_OF_BACKEND, run_measures, simulate
from slam_runner.backends.rtabmap.locate import mogaslam_home
from slam_runner.maps.render import map_picture
from slam_runner.world.from_map import derive_world_file

REAL_MAPS = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "real-maps"
STUDY_SEED = 11
OBJECTIVES = ["ate", "occupied_error"]
MERGED_SCAN_PROXIMITY = {"RGBD/ProximityPathMaxNeighbors": 10}
"""Not a study's: the one change the TurtleBot3 launch's RTAB-Map lacks to close loops at all (one-to-many
proximity over merged scans; docs/design.md "Real GMapping on a TurtleBot3"), as a yardstick for the studies."""
COVERAGE = Constraint(measure="coverage_loss", max=0.5)
"""The map must cover at least half of what the world's floor offers: ATE and occupied error alone reward a set
whose robot maps a corner and stops (RTAB-Map's office study without it chose Grid/RangeMax 1.03 m: an empty map,
ATE 1.9 cm)."""


def cache_dir() -> Path:
    folder = mogaslam_home() / "bench" / "packages"
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def tb3_world() -> str:
    """tb3_world derived from the real TurtleBot3's map, once."""
    out = cache_dir() / "tb3_world.yaml"
    if not out.is_file():
        derive_world_file(REAL_MAPS / "tb3_world.yaml", out)
    return str(out)


def _key(task: dict) -> str:
    return hashlib.sha256(json.dumps(task, sort_keys=True).encode()).hexdigest()[:16]


def run(task: dict) -> dict:
    """One run (cached by its task): what the table needs, and the map for the pictures."""
    path = cache_dir() / "runs" / f"{_key(task)}.json"
    if path.is_file():
        return json.loads(path.read_text())
    started = time.perf_counter()
    result = simulate(
        task["params"], world=task["world"], mode="noisy", odometry=task["odometry"], seed=task["seed"],
        backend=task["backend"], time_cap_s=task["time_cap_s"], platform=task.get("platform"),
    )  # fmt: skip
    gt = result.ground_truth
    aligned = gt.source_map.aligned if gt.source_map and gt.source_map.aligned else None
    summary = {
        "task": task,
        "wall_s": time.perf_counter() - started,
        "ate_m": gt.ate_m,
        "occupied_precision": gt.occupied_precision,
        "occupied_recall": gt.occupied_recall,
        "source_precision": aligned.occupied_precision if aligned else None,
        "source_recall": aligned.occupied_recall if aligned else None,
        "measures": run_measures(gt),
        "objectives": result.objectives,
        "nodes": result.stats["nodes"],
        "simulated_s": gt.exploration_time_s,
        "map_yaml": result.map_yaml,
        "map_pgm_zlib": result.map_pgm_zlib,
        "estimated_path": result.estimated_path,
        "true_path": result.true_path,
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(summary))
    return summary


def tuned(
    pool: ProcessPoolExecutor,
    world: tuple[str, float | None],
    space: ParameterSpace,
    backend: str,
    robot: str | None,
    size: tuple[int, int],
) -> tuple[dict, set]:
    """The fittest set of a short DR study on `world` (truth objectives), and every seed its runs used."""
    population, generations = size
    config = MogaConfig(
        space=space, objectives=OBJECTIVES, ranking="dr", policy=EvaluationPolicy.EVERY_GENERATION,
        population_size=population, generations=generations, seed=STUDY_SEED, paired=True,
        constraints=[COVERAGE],
    )  # fmt: skip
    state, used = start(config), set()
    while not state.finished:
        requests = ask(state)
        tasks = [_task(*world[:1], backend, dict(r.params), r.seed, world[1], robot) for r in requests]
        done = list(pool.map(run, tasks))
        used |= {r.seed for r in requests}
        state = tell(state, [_evaluation(r, d) for r, d in zip(requests, done, strict=True)])
        print(f"  study generation {requests[0].generation}: {len(requests)} runs", flush=True)
    fittest = state.history[-1].fittest
    return dict(state.candidates[fittest].params), used


def _evaluation(request, done: dict) -> Evaluation:
    measures = done["measures"]
    return Evaluation(
        candidate=request.candidate, generation=request.generation, attempt=request.attempt, seed=request.seed,
        objectives={name: measures[name] for name in OBJECTIVES}, measures=measures,
    )  # fmt: skip


def _task(world: str, backend: str, params: dict, seed: int, cap: float | None, robot: str | None = None) -> dict:
    """One run's identity (its cache key): `robot` None is the back-end's own, and is left out of the key."""
    robot = robot or ROBOT_OF_BACKEND[backend]
    odometry = "real" if robot == "turtlebot3" else "kobuki"
    task = {"world": world, "backend": backend, "params": params, "seed": seed, "odometry": odometry, "time_cap_s": cap}
    return task if robot == ROBOT_OF_BACKEND[backend] else {**task, "platform": robot}


def _mean_sd(values: list[float], scale: float = 1.0) -> str:
    values = [v * scale for v in values if v is not None]
    if not values:
        return "–"
    sd = statistics.stdev(values) if len(values) > 1 else 0.0
    return f"{statistics.fmean(values):.2f} ± {sd:.2f}"


def picture(summary: dict, name: str) -> Path:
    import yaml

    from slam_runner.maps.codec import occupancy_from_zlib

    meta = yaml.safe_load(summary["map_yaml"])
    occupancy = occupancy_from_zlib(summary["map_pgm_zlib"], meta["resolution"], tuple(meta["origin"]))
    out = cache_dir() / f"{name}.png"
    paths = (np.array(summary["estimated_path"]), np.array(summary["true_path"]))
    out.write_bytes(map_picture(occupancy, *paths, []))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--lidar-seeds", type=int, default=20, help="seeds of the TB3 + RTAB-Map rows")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--office-cap", type=float, default=240.0)
    parser.add_argument("--study-population", type=int, default=6)
    parser.add_argument("--study-generations", type=int, default=2)
    args = parser.parse_args()
    started = time.perf_counter()
    worlds = {"tb3_world": (tb3_world(), None), "tb3_office": ("tb3_office", args.office_cap)}
    with ProcessPoolExecutor(args.jobs) as pool:
        size = (args.study_population, args.study_generations)
        print(f"tuning GMapping on tb3_world: population {size[0]}, {size[1]} generations")
        tuned_gmapping, used = tuned(pool, worlds["tb3_world"], GMAPPING, "gmapping", None, size)
        print(f"  tuned set: {json.dumps({k: round(v, 4) for k, v in tuned_gmapping.items()})}")
        tuned_rtabmap, used_too = {}, set()
        for w in worlds:  # its runs take seconds: a study in each world
            print(f"tuning RTAB-Map on the TurtleBot3 (space rtabmap-lidar) on {w}: the same study")
            tuned_rtabmap[w], seeds = tuned(pool, worlds[w], RTABMAP_LIDAR, "rtabmap", "turtlebot3", size)
            used_too |= seeds
            print(f"  tuned set: {json.dumps({k: round(v, 4) for k, v in tuned_rtabmap[w].items()})}")
        every = held_out_seeds(STUDY_SEED, 1, max(args.seeds, args.lidar_seeds), used | used_too)
        configs = {
            "TB3 + GMapping, defaults": ("gmapping", {}, None),
            "TB3 + GMapping, tuned": ("gmapping", tuned_gmapping, None),
            "TB3 + RTAB-Map, defaults": ("rtabmap", {}, "turtlebot3"),
            "TB3 + RTAB-Map, tuned": ("rtabmap", tuned_rtabmap["tb3_world"], "turtlebot3"),
            "TB3 + RTAB-Map, office-tuned": ("rtabmap", tuned_rtabmap["tb3_office"], "turtlebot3"),
            "TB3 + RTAB-Map, proximity10": ("rtabmap", MERGED_SCAN_PROXIMITY, "turtlebot3"),
            "TB2 + RTAB-Map, defaults": ("rtabmap", {}, None),
        }

        def seeds_of(config: str) -> int:
            return args.lidar_seeds if config.startswith("TB3 + RTAB-Map") else args.seeds

        tasks = {
            (w, c, s): _task(path, backend, params, s, cap, robot)
            for w, (path, cap) in worlds.items()
            for c, (backend, params, robot) in configs.items()
            for s in every[: seeds_of(c)]
        }
        results = dict(zip(tasks, pool.map(run, tasks.values()), strict=True))
    print(f"\nheld-out seeds: the first n of {every}; noisy runs (real-robot odometry); mean ± sd over n runs")
    head = f"{'world':<11}{'configuration':<27}{'n':>3}{'wall s':>15}{'ATE cm':>15}"
    print(f"{head}{'occ. P/R (world)':>20}{'source P/R':>16}")
    for w in worlds:
        for c in configs:
            rs = [results[(w, c, s)] for s in every[: seeds_of(c)]]
            precision = statistics.fmean(r["occupied_precision"] for r in rs)
            pr = f"{precision:.3f}/{statistics.fmean(r['occupied_recall'] for r in rs):.3f}"
            src = [r for r in rs if r["source_precision"] is not None]
            spr = (
                f"{statistics.fmean(r['source_precision'] for r in src):.3f}/"
                f"{statistics.fmean(r['source_recall'] for r in src):.3f}"
                if src
                else "–"
            )
            print(
                f"{w:<11}{c:<27}{len(rs):>3}{_mean_sd([r['wall_s'] for r in rs]):>15}"
                f"{_mean_sd([r['ate_m'] for r in rs], 100):>15}{pr:>20}{spr:>16}"
            )
            picture(rs[0], f"{w}-{c.split(',')[0].replace(' + ', '-').replace(' ', '')}-{c.split(', ')[1]}")
    for package, tuned_config in (
        ("GMapping", "TB3 + GMapping, tuned"),
        ("RTAB-Map", "TB3 + RTAB-Map, tuned"),
        ("RTAB-Map", "TB3 + RTAB-Map, office-tuned"),
        ("RTAB-Map", "TB3 + RTAB-Map, proximity10"),
    ):
        seeds = every[: seeds_of(tuned_config)]
        print(f"\n{tuned_config} against its defaults, paired on the same {len(seeds)} seeds (Wilcoxon; t interval):")
        for w in worlds:
            for measure in OBJECTIVES:
                tuned_values = [results[(w, tuned_config, s)]["measures"][measure] for s in seeds]
                default_values = [results[(w, f"TB3 + {package}, defaults", s)]["measures"][measure] for s in seeds]
                c = compare_paired(measure, tuned_values, default_values)
                interval = f"[{c.ci_low:+.4f}, {c.ci_high:+.4f}]" if c.ci_low is not None else "–"
                p = f"{c.p_value:.3g}" if c.p_value is not None else "–"
                print(
                    f"  {w:<11}{measure:<16} this set {c.candidate_mean:.4f}  default {c.default_mean:.4f}  "
                    f"difference {c.difference_mean:+.4f} {interval}  p={p}: {c.verdict}"
                )
    print(f"\npictures in {cache_dir()}; {time.perf_counter() - started:.0f} s wall")


if __name__ == "__main__":
    main()
