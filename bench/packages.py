"""Two SLAM packages, two robots, the buildings TurtleBot3s really mapped: real GMapping on a TurtleBot3's LiDAR
(its launch's defaults, and a set a short study tuned) beside real RTAB-Map on a TurtleBot2's Kinect.

    python bench/packages.py [--seeds 5] [--jobs 2] [--office-cap 240] [--study-population 6 --study-generations 2]

Worlds: `tb3_world` derived from ../shared/data/real-maps/tb3_world.yaml (as `mogaslam world from-map` derives it)
and the built-in `tb3_office` (derived from tb3_office_raw), its exploration capped at --office-cap simulated
seconds (its own cap is 1150 s; 240 s already take GMapping 2–3 minutes of wall time a run here). Both robots with
a real robot's odometry drift (TurtleBot3 `real`, TurtleBot2 `kobuki`), setup 3.

The tuned GMapping set comes from an in-process study (ga's ask/tell, DR, objectives ATE and occupied error) on
tb3_world; every configuration is then run on `--seeds` held-out seeds no study run used (ga.seeds.held_out_seeds),
the same seeds for each, so tuned and default compare paired (api.comparison: mean difference, t interval,
Wilcoxon signed-rank p). Every run is cached (resumable across sittings); the first seed's maps are drawn next to
the cache as PNGs. Prints wall time, ATE, occupied precision/recall against the world, and the aligned agreement
with the real source map.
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
from ga import Evaluation, EvaluationPolicy, MogaConfig, ask, start, tell
from ga.seeds import held_out_seeds
from ga.space import GMAPPING
from slam_runner import run_measures, simulate
from slam_runner.backends.rtabmap.locate import mogaslam_home
from slam_runner.maps.render import map_picture
from slam_runner.world.from_map import derive_world_file

REAL_MAPS = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "real-maps"
STUDY_SEED = 11
OBJECTIVES = ["ate", "occupied_error"]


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
        backend=task["backend"], time_cap_s=task["time_cap_s"],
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


def tuned_gmapping(pool: ProcessPoolExecutor, world: str, population: int, generations: int) -> tuple[dict, set]:
    """The fittest set of a short DR study on `world` (truth objectives), and every seed its runs used."""
    config = MogaConfig(
        space=GMAPPING, objectives=OBJECTIVES, ranking="dr", policy=EvaluationPolicy.EVERY_GENERATION,
        population_size=population, generations=generations, seed=STUDY_SEED, paired=True,
    )  # fmt: skip
    state, used = start(config), set()
    while not state.finished:
        requests = ask(state)
        tasks = [_task(world, "gmapping", dict(r.params), r.seed, None) for r in requests]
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


def _task(world: str, backend: str, params: dict, seed: int, cap: float | None) -> dict:
    odometry = "real" if backend == "gmapping" else "kobuki"
    return {"world": world, "backend": backend, "params": params, "seed": seed, "odometry": odometry, "time_cap_s": cap}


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
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--office-cap", type=float, default=240.0)
    parser.add_argument("--study-population", type=int, default=6)
    parser.add_argument("--study-generations", type=int, default=2)
    args = parser.parse_args()
    started = time.perf_counter()
    worlds = {"tb3_world": (tb3_world(), None), "tb3_office": ("tb3_office", args.office_cap)}
    with ProcessPoolExecutor(args.jobs) as pool:
        print(f"tuning GMapping on tb3_world: population {args.study_population}, {args.study_generations} generations")
        tuned, used = tuned_gmapping(pool, worlds["tb3_world"][0], args.study_population, args.study_generations)
        print(f"  tuned set: {json.dumps({k: round(v, 4) for k, v in tuned.items()})}")
        seeds = held_out_seeds(STUDY_SEED, 1, args.seeds, used)
        configs = {
            "TB3 + GMapping, defaults": ("gmapping", {}),
            "TB3 + GMapping, tuned": ("gmapping", tuned),
            "TB2 + RTAB-Map, defaults": ("rtabmap", {}),
        }
        tasks = {
            (w, c, s): _task(path, backend, params, s, cap)
            for w, (path, cap) in worlds.items()
            for c, (backend, params) in configs.items()
            for s in seeds
        }
        results = dict(zip(tasks, pool.map(run, tasks.values()), strict=True))
    print(f"\nheld-out seeds {seeds}; noisy runs (real-robot odometry); mean ± sd over {len(seeds)} runs")
    print(f"{'world':<11}{'configuration':<27}{'wall s':>15}{'ATE cm':>15}{'occ. P/R (world)':>20}{'source P/R':>16}")
    for w in worlds:
        for c in configs:
            rs = [results[(w, c, s)] for s in seeds]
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
                f"{w:<11}{c:<27}{_mean_sd([r['wall_s'] for r in rs]):>15}"
                f"{_mean_sd([r['ate_m'] for r in rs], 100):>15}{pr:>20}{spr:>16}"
            )
            picture(rs[0], f"{w}-{c.split(',')[0].replace(' + ', '-').replace(' ', '')}-{c.split(', ')[1]}")
    print("\ntuned against default GMapping, paired on the same seeds (Wilcoxon signed-rank; t interval):")
    for w in worlds:
        for measure in OBJECTIVES:
            tuned_values = [results[(w, "TB3 + GMapping, tuned", s)]["measures"][measure] for s in seeds]
            default_values = [results[(w, "TB3 + GMapping, defaults", s)]["measures"][measure] for s in seeds]
            c = compare_paired(measure, tuned_values, default_values)
            interval = f"[{c.ci_low:+.4f}, {c.ci_high:+.4f}]" if c.ci_low is not None else "–"
            p = f"{c.p_value:.3f}" if c.p_value is not None else "–"
            print(
                f"  {w:<11}{measure:<16} n={c.n}  tuned {c.candidate_mean:.4f}  default {c.default_mean:.4f}  "
                f"difference {c.difference_mean:+.4f} {interval}  p={p}: {c.verdict}"
            )
    print(f"\npictures in {cache_dir()}; {time.perf_counter() - started:.0f} s wall")


if __name__ == "__main__":
    main()
