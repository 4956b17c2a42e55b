"""How real RTAB-Map's maps break, and whether the mimic's break the same way: closures, wrong closures, broken maps.

    python bench/failures.py [--plan roboticslab:kobuki:10 roboticslab:gazebo:8 qbot2_room:kobuki:6 ...]
                             [--lhs 0] [--jobs 2] [--out failures]

Both back-ends run the same runs — setup 3 (noisy), the same world, odometry model, seed and parameter set — over
the default, the thesis's 18 best/worst sets (Tables 13–21) and `--lhs` Latin-hypercube sets of the thesis's space
(calibrate.py's, the same points); `--plan` says per world and odometry how many seeds each set gets. Calibrate on
`roboticslab`; `qbot2_room` and `office_partition` are held out. It prints, per world × odometry × back-end:
closures per run, wrong-closure runs per 100 (a closure off the truth by > 0.2 m or 5°), broken-map runs per 100
(ATE > 10 cm, or n_c > 1.5 × that back-end's median n_c in that world and odometry), the same run's n_c and n_e
of the mimic against real RTAB-Map's, and per parameter set the broken-run rates of both side by side with
Spearman ρ (sets with ≥ 10 runs on each back-end).

Every wrong closure is traced (truth.closures.ClosureRecord): which node matched which, how far apart the two
places really were, how far off the closure was, RTAB-Map's own figures for it (the hypothesis against
`Rtabmap/LoopThr` 0.11, matched words, inliers after RANSAC, the optimisation error ratio against
`RGBD/OptimizeMaxError` 3.0), how much of one view the other shows (sensors.views.view_overlap), the displacement
it carries, and a mechanism by a stated rule (`mechanism`): the spacing of two identical objects, a whole number of
a tiled texture's tiles, else look-alike places (views sharing < 10 % of their surfaces) or one place
mis-registered; prefixed by the closure's kind (global loop or proximity by space). The two views, re-rendered at
the true poses, are saved side by side in `--out`/pairs/.

Every run is cached in ~/.mogaslam/failures-bench, keyed by the run and a digest of the sources it executes, so
the bench resumes where it stopped; it prints the CPU-hours its runs took.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
from collections import defaultdict
from pathlib import Path

import numpy as np
from calibrate import mimic_source_digest, parameter_sets, real_source_digest, run_cached
from proc_cpu import tree_cpu_s
from scipy import stats as scipy_stats

from slam_runner.backends.rtabmap.locate import mogaslam_home

DEFAULT_PLAN = ("roboticslab:kobuki:10", "roboticslab:gazebo:8", "qbot2_room:kobuki:6", "office_partition:kobuki:6")
BACKENDS = ("rtabmap", "mimic")
BROKEN_ATE_CM = 10.0
BROKEN_N_C_FACTOR = 1.5
LOOK_ALIKE_OVERLAP = 0.1
TWIN_TOLERANCE_M = 0.25
TILE_TOLERANCE_M = 0.15
MIN_RUNS_PER_SET = 10
CACHE_FORMAT = 1
EVIDENCE_SHOWN = ("Highest_hypothesis_value", "Visual_matches", "Visual_inliers", "Optimization_max_error_ratio")


def run_one(task: dict) -> dict:
    """One run's summary with its closures traced (executed in a pool process); a failure is recorded."""
    from slam_runner import simulate

    started = tree_cpu_s()
    try:
        result = simulate(
            task["params"], world=task["world"], mode="noisy", odometry=task["odometry"], seed=task["seed"],
            backend=task["backend"],
        )  # fmt: skip
    except Exception as error:  # a data point, with its reason
        return {**task, "failed": f"{type(error).__name__}: {error}", "cpu_s": tree_cpu_s() - started}
    path = result.true_path
    records = [
        {**r.model_dump(), "older_pose": path[r.older], "newer_pose": path[r.newer]} for r in result.closure_records
    ]
    return {
        **task,
        "n_c": result.metrics.n_c,
        "n_e": result.metrics.n_e,
        "ate_cm": result.ground_truth.ate_m * 100,
        "closures": result.ground_truth.closures_accepted,
        "wrong": result.ground_truth.closures_wrong,
        "records": records,
        "cpu_s": tree_cpu_s() - started,
    }


class Cache:
    """One JSON file per run of either back-end, keyed by the run and a digest of the sources it executes."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        folder.mkdir(parents=True, exist_ok=True)
        self.digests = {"rtabmap": real_source_digest(), "mimic": mimic_source_digest()}

    def path(self, task: dict) -> Path:
        run = {k: v for k, v in task.items() if k != "set"}
        key = json.dumps({**run, "format": CACHE_FORMAT, "sources": self.digests[task["backend"]]}, sort_keys=True)
        return self.folder / f"{hashlib.sha256(key.encode()).hexdigest()[:24]}.json"

    def run_all(self, tasks: list[dict], jobs: int) -> list[dict]:
        return run_cached(tasks, jobs, run_one, self.path)


def tasks_of(plan: list[str], sets: dict[str, dict]) -> list[dict]:
    tasks = []
    for entry in plan:
        world, odometry, seeds = entry.split(":")
        for name, params in sets.items():
            for seed in range(int(seeds)):
                for backend in BACKENDS:
                    tasks.append(
                        {"backend": backend, "world": world, "odometry": odometry, "seed": seed, "set": name,
                         "params": params}
                    )  # fmt: skip
    return tasks


# --- what the runs say ------------------------------------------------------------------------------------------


def mark_broken(runs: list[dict]) -> None:
    """Each run's `broken`: ATE > 10 cm, or n_c > 1.5 × its back-end's median n_c in its world and odometry."""
    groups: dict[tuple, list[dict]] = defaultdict(list)
    for run in runs:
        groups[(run["world"], run["odometry"], run["backend"])].append(run)
    for group in groups.values():
        median = float(np.median([r["n_c"] for r in group]))
        for run in group:
            run["broken"] = run["ate_cm"] > BROKEN_ATE_CM or run["n_c"] > BROKEN_N_C_FACTOR * median


def rates_table(runs: list[dict], plan: list[str]) -> None:
    print("\nPer world × odometry × back-end (setup 3):")
    print(f"{'world':18}{'odometry':10}{'back-end':9}{'runs':>6}{'closures/run':>14}{'global + proximity':>20}"
          f"{'wrong-closure runs/100':>24}{'broken runs/100':>17}{'median n_c':>12}{'median ATE':>12}")  # fmt: skip
    for world, odometry in _worlds(plan):
        for backend in BACKENDS:
            group = [r for r in runs if (r["world"], r["odometry"], r["backend"]) == (world, odometry, backend)]
            if not group:
                continue
            closures = np.mean([r["closures"] for r in group])
            kinds = "{:.2f} + {:.2f}".format(*(_per_run(group, kind) for kind in ("global", "proximity")))
            wrong, broken = (100 * np.mean([r[key] > 0 for r in group]) for key in ("wrong", "broken"))
            n_c, ate = (np.median([r[key] for r in group]) for key in ("n_c", "ate_cm"))
            print(f"{world:18}{odometry:10}{backend:9}{len(group):>6}{closures:>14.2f}{kinds:>20}{wrong:>24.1f}"
                  f"{broken:>17.1f}{n_c:>12.0f}{ate:>9.2f} cm")  # fmt: skip


def _per_run(group: list[dict], kind: str) -> float:
    """Closures of one kind per run, from the closures traced on the path (a run's count includes any
    RTAB-Map left off it, so the two kinds can sum to a little less)."""
    return float(np.mean([sum(c["kind"] == kind for c in r["records"]) for r in group]))


def same_run_table(runs: list[dict], plan: list[str]) -> None:
    """The mimic's n_c and n_e against real RTAB-Map's on the same run (world, odometry, seed, set)."""
    print("\nThe same run on both back-ends: mimic ÷ real, mean over runs (and the mean |relative difference|):")
    for world, odometry in _worlds(plan):
        pairs = _paired(runs, world, odometry)
        if not pairs:
            continue
        cells = []
        for key in ("n_c", "n_e"):
            ratio = [m[key] / r[key] for r, m in pairs if r[key] > 0]
            diff = [abs(m[key] - r[key]) / r[key] for r, m in pairs if r[key] > 0]
            cells.append(f"{key} {np.mean(ratio):.2f} ({np.mean(diff):.0%})")
        print(f"  {world:18}{odometry:10}{len(pairs):>4} pairs   " + "   ".join(cells))


def per_set_table(runs: list[dict], world: str, odometry: str) -> None:
    """Per parameter set, the broken-run rate of each back-end; Spearman ρ over sets with ≥ 10 runs on each."""
    rates: dict[str, dict[str, list[bool]]] = defaultdict(lambda: defaultdict(list))
    for run in runs:
        if (run["world"], run["odometry"]) == (world, odometry):
            rates[run["set"]][run["backend"]].append(run["broken"])
    print(f"\nBroken-run rate per set, {world} with {odometry} odometry (real | mimic, runs):")
    kept = []
    for name, by in rates.items():
        real, mimic = by.get("rtabmap", []), by.get("mimic", [])
        print(f"  {name:12}{_share(real):>6.2f} |{_share(mimic):>5.2f}   ({len(real)} | {len(mimic)})")
        if len(real) >= MIN_RUNS_PER_SET and len(mimic) >= MIN_RUNS_PER_SET:
            kept.append((np.mean(real), np.mean(mimic)))
    if len(kept) >= 3:
        real, mimic = np.array(kept).T
        if np.ptp(real) == 0 or np.ptp(mimic) == 0:
            which = "real RTAB-Map's" if np.ptp(real) == 0 else "the mimic's"
            print(f"  Spearman ρ undefined over {len(kept)} sets: {which} rate is the same for every set")
        else:
            rho = scipy_stats.spearmanr(real, mimic).statistic
            print(f"  Spearman ρ {rho:.2f} over {len(kept)} sets with ≥ {MIN_RUNS_PER_SET} runs each")
    else:
        print(f"  Spearman ρ: fewer than 3 sets with ≥ {MIN_RUNS_PER_SET} runs on each back-end")


def _share(flags: list[bool]) -> float:
    return float(np.mean(flags)) if flags else float("nan")


def _worlds(plan: list[str]) -> list[tuple[str, str]]:
    return [tuple(entry.split(":")[:2]) for entry in plan]  # type: ignore[misc]


def _paired(runs: list[dict], world: str, odometry: str) -> list[tuple[dict, dict]]:
    by_key = {}
    for run in runs:
        if (run["world"], run["odometry"]) == (world, odometry):
            by_key[(run["seed"], run["set"], run["backend"])] = run
    return [
        (by_key[(seed, name, "rtabmap")], by_key[(seed, name, "mimic")])
        for seed, name, backend in by_key
        if backend == "rtabmap" and (seed, name, "mimic") in by_key
    ]


# --- the wrong closures, traced ---------------------------------------------------------------------------------


def twins_of(world) -> list[tuple[str, np.ndarray]]:
    """Every pair of identical objects (one layout, one heading) with the displacement from one to the other in
    the world frame: the offset a match carries when it takes one for the other."""
    from slam_runner.world.model import layout_key

    twins = []
    objects = world.spec.objects
    for i, a in enumerate(objects):
        for b in objects[i + 1 :]:
            if layout_key(a) == layout_key(b) and a.yaw_deg == b.yaw_deg:
                twins.append((f"{a.name} / {b.name}", np.subtract(b.at, a.at, dtype=float)))
    return twins


def mechanism(kind: str, offset: np.ndarray, overlap: float, world) -> str:
    """The stated rule, first match wins: the closure's offset is (±) the spacing of two identical objects
    (within 0.25 m): "repeated object"; a whole number of a tiled texture's tiles (within 0.15 m): "tiled
    texture"; else "look-alike places" when the views share < 10 % of their surfaces, else "one place,
    mis-registered"."""
    for name, spacing in twins_of(world):
        if min(np.hypot(*(offset - spacing)), np.hypot(*(offset + spacing))) < TWIN_TOLERANCE_M:
            return f"{kind}: repeated object ({name})"
    size = float(np.hypot(*offset))
    for name, texture in world.spec.textures.items():
        tiles = round(size / texture.tile_m) if texture.tile_m > 0 else 0
        if tiles >= 1 and abs(size - tiles * texture.tile_m) < TILE_TOLERANCE_M:
            return f"{kind}: tiled texture ({name}, {tiles} × {texture.tile_m} m)"
    return f"{kind}: {'look-alike places' if overlap < LOOK_ALIKE_OVERLAP else 'one place, mis-registered'}"


def trace_wrong_closures(runs: list[dict], out: Path) -> list[dict]:
    """Every wrong closure with its views' overlap and mechanism; the view pairs saved as pictures."""
    from slam_runner.runs.world_cache import world_and_bank
    from slam_runner.sensors.platform import platform
    from slam_runner.sensors.views import camera_pose, render_view, view_overlap

    traces = []
    (out / "pairs").mkdir(parents=True, exist_ok=True)
    for run in runs:
        for k, record in enumerate(r for r in run["records"] if r["wrong"]):
            world = world_and_bank(run["world"])[0]
            camera = platform(run["odometry"]).require_camera("the Kinect")
            older, newer = np.array(record["older_pose"]), np.array(record["newer_pose"])
            view_a, view_b = render_view(world, camera, older), render_view(world, camera, newer)
            pose_a, pose_b = camera_pose(world, older), camera_pose(world, newer)
            overlap = min(
                view_overlap(camera, pose_a, view_a, pose_b, view_b),
                view_overlap(camera, pose_b, view_b, pose_a, view_a),
            )
            start_yaw = world.start_pose[2]  # the record's offset is in the run's start frame
            c, s = math.cos(start_yaw), math.sin(start_yaw)
            offset = np.array([[c, -s], [s, c]]) @ np.array(record["offset_m"])
            trace = {
                **{key: run[key] for key in ("backend", "world", "odometry", "seed", "set", "ate_cm", "n_c")},
                **{key: record[key] for key in ("older", "newer", "kind", "error_m", "error_deg", "apart_m")},
                "offset_m": offset.tolist(),
                "evidence": record["evidence"],
                "overlap": overlap,
                "mechanism": mechanism(record["kind"], offset, overlap, world),
            }
            name = f"{run['backend']}-{run['world']}-{run['odometry']}-s{run['seed']}-{run['set'].replace(' ', '')}-{k}"
            trace["picture"] = str(_save_pair(out / "pairs" / f"{name}.png", view_a.bgr, view_b.bgr, trace))
            traces.append(trace)
    return traces


def _save_pair(path: Path, older, newer, trace: dict) -> Path:
    import cv2

    pair = np.hstack([older, np.full((older.shape[0], 8, 3), 255, np.uint8), newer])
    caption = np.full((56, pair.shape[1], 3), 255, np.uint8)
    hyp, matches, inliers, ratio = (trace["evidence"].get(f"Loop/{name}/", math.nan) for name in EVIDENCE_SHOWN)
    lines = [
        f"{trace['backend']} {trace['world']} {trace['odometry']} seed {trace['seed']} {trace['set']}: node "
        f"{trace['older']} (left) ~ node {trace['newer']} (right), {trace['mechanism']}",
        f"apart {trace['apart_m']:.2f} m, off {trace['error_m']:.2f} m / {trace['error_deg']:.1f} deg, overlap "
        f"{trace['overlap']:.0%}, hypothesis {hyp:.3f}, inliers {inliers:.0f} of {matches:.0f}, "
        f"optimisation error ratio {ratio:.2f}",
    ]
    for row, text in enumerate(lines):
        cv2.putText(caption, text, (6, 22 + 24 * row), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.imwrite(str(path), np.vstack([pair, caption]))
    return path


def traces_table(traces: list[dict]) -> None:
    print(f"\nWrong closures traced: {len(traces)} (pictures in pairs/)")
    print(f"{'back-end':9}{'world':18}{'odom':8}{'seed':>5} {'set':12}{'nodes':>10}{'kind':>11}{'apart':>8}{'off':>13}"
          f"{'offset':>15}{'overlap':>9}{'hyp':>7}{'match':>7}{'inl':>5}{'opt ratio':>10}{'ATE':>8}")  # fmt: skip
    for t in traces:
        hyp, matches, inliers, ratio = (t["evidence"].get(f"Loop/{name}/", math.nan) for name in EVIDENCE_SHOWN)
        print(
            f"{t['backend']:9}{t['world']:18}{t['odometry']:8}{t['seed']:>5} {t['set']:12}"
            f"{t['older']:>4}~{t['newer']:<5}{t['kind']:>11}{t['apart_m']:>6.2f} m{t['error_m']:>6.2f} m "
            f"{t['error_deg']:>4.0f}°  ({t['offset_m'][0]:+.2f}, {t['offset_m'][1]:+.2f}){t['overlap']:>8.0%}"
            f"{hyp:>7.3f}{matches:>7.0f}{inliers:>5.0f}{ratio:>10.2f}"
            f"{t['ate_cm']:>6.1f}cm"
        )
    counts: dict[tuple[str, str], int] = defaultdict(int)
    for t in traces:
        counts[(t["backend"], t["mechanism"])] += 1
    print("\nMechanisms (wrong closures):")
    for (backend, mechanism), count in sorted(counts.items()):
        print(f"  {backend:9}{mechanism:40}{count:>4}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--plan", nargs="+", default=list(DEFAULT_PLAN), help="world:odometry:seeds per set")
    parser.add_argument("--lhs", type=int, default=0, help="Latin-hypercube sets beside the default and the thesis's")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--cache", type=Path, default=mogaslam_home() / "failures-bench")
    parser.add_argument("--out", type=Path, default=Path("failures"))
    args = parser.parse_args()

    sets = parameter_sets(args.lhs)
    cache = Cache(args.cache)
    runs = [r for r in cache.run_all(tasks_of(args.plan, sets), args.jobs) if "failed" not in r]
    mark_broken(runs)
    rates_table(runs, args.plan)
    same_run_table(runs, args.plan)
    world, odometry = _worlds(args.plan)[0]
    per_set_table(runs, world, odometry)
    traces = trace_wrong_closures(runs, args.out)
    traces_table(traces)
    cpu = sum(r["cpu_s"] for r in runs)
    real = sum(r["cpu_s"] for r in runs if r["backend"] == "rtabmap")
    print(f"\nCPU-hours of these runs: {cpu / 3600:.2f} ({real / 3600:.2f} real RTAB-Map)")
    (args.out / "failures.json").write_text(json.dumps({"runs": runs, "traces": traces}, indent=1))


if __name__ == "__main__":
    main()
