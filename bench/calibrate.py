"""Does the mimic rank candidates the way real RTAB-Map 0.23.8 does? Both back-ends, the same worlds and seeds.

    python bench/calibrate.py [--worlds roboticslab qbot2_room office_partition] [--sets 40] [--seeds 3]
                              [--setups replay deterministic noisy] [--jobs 2] [--out calibration]

Parameter sets: a Latin hypercube of `--sets` points over the thesis's space (seeded, so every run uses the same
points), plus the default and every best/worst set of the thesis's Tables 13–21. Each set runs in each setup
through both back-ends with the same world, odometry model and seeds: replay (setup 1) once on each back-end's
recording of a default-parameter exploration (seed 0), deterministic (setup 2) once, noisy (setup 3) on seeds
0..N-1. Per world and setup it prints, per objective (n_c, n_e, η, ATE), Spearman ρ and Kendall τ between the
back-ends' per-set means, the top-10 overlap (by dominance rank on n_c, n_e, η), the noise ceiling (ρ between
two seeds of the same back-end: no model can agree with real RTAB-Map better than real RTAB-Map agrees with
itself), and side by side the statistics of the runs. It writes `calibration.json` (every run, every figure)
and one scatter figure per world (mimic vs real per objective and setup).

Real runs cost seconds each; their summaries are cached in ~/.mogaslam/calibration/, keyed by the run and by a
digest of every source file a real run executes, so changing the mimic re-runs only the mimic.
The worlds: calibrate on `roboticslab`; `qbot2_room` and `office_partition` (written for this and never tuned
on) are held out.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np
from scipy import stats as scipy_stats
from tqdm import tqdm

from ga import dominance_rank
from slam_runner.backends.rtabmap.locate import mogaslam_home

SPACE = {"Mem/RehearsalSimilarity": (0.0, 1.0), "Kp/MaxDepth": (0.0, 10.0), "Vis/MinInliers": (10, 20)}
DEFAULT = {"Mem/RehearsalSimilarity": 0.3, "Kp/MaxDepth": 4.0, "Vis/MinInliers": 15}
THESIS_SETS = {  # (RehearsalSimilarity, MaxDepth, MinInliers) of Tables 13–21, best and worst
    "T13 best": (0.77, 3.77, 13), "T13 worst": (0.57, 4.46, 10),
    "T14 best": (0.41, 8.11, 14), "T14 worst": (0.77, 4.23, 14),
    "T15 best": (0.5, 2.52, 10), "T15 worst": (0.44, 2.96, 20),
    "T16 best": (0.72, 1.98, 18), "T16 worst": (0.72, 4.17, 13),
    "T17 best": (0.28, 9.08, 14), "T17 worst": (0.11, 7.32, 13),
    "T18 best": (0.17, 9.66, 18), "T18 worst": (0.02, 5.34, 13),
    "T19 best": (0.55, 5.2, 17), "T19 worst": (0.67, 9.9, 15),
    "T20 best": (0.4, 9.67, 16), "T20 worst": (0.81, 4.24, 15),
    "T21 best": (0.42, 0.58, 11), "T21 worst": (0.12, 3.79, 17),
}  # fmt: skip
OBJECTIVES = ("n_c", "n_e", "eta", "ate_cm")
RANKED = ("n_c", "n_e", "eta")  # the thesis's objectives, as the GA ranks them
RUN_STATS = ("words_per_frame", "inliers_per_closure", "closures", "wrong", "nodes", "seconds")
WORLDS = ("roboticslab", "qbot2_room", "office_partition")
BACKENDS = ("mimic", "rtabmap")
SETUPS = ("replay", "deterministic", "noisy")
LHS_SEED = 2020
TOP_K = 10
REAL_CACHE_FORMAT = 1
# Sources that cannot change a real run's result, so changing them keeps the cached real runs: the mimic's
# back-end and its run (never executed by a real run), and sensors/features.py (a real run still observes the
# feature bank, but after the scan has drawn its noise, and nothing of the real path reads the observation). By
# path: a name alone also matched backends/rtabmap/backend.py, so changes to real RTAB-Map's back-end kept stale runs.
MIMIC_ONLY = ("backends/mimic/", "runs/mimic.py", "sensors/features.py")


def latin_hypercube(count: int, rng: np.random.Generator) -> list[dict[str, float | int]]:
    """`count` points, one per stratum of every parameter (Vis/MinInliers rounded to its integers)."""
    columns = []
    for low, high in SPACE.values():
        strata = (rng.permutation(count) + rng.random(count)) / count  # one point in each 1/count slice
        columns.append(low + strata * (high - low))
    sets = []
    for similarity, depth, inliers in zip(*columns, strict=True):
        sets.append(
            {
                "Mem/RehearsalSimilarity": round(float(similarity), 3),
                "Kp/MaxDepth": round(float(depth), 2),
                "Vis/MinInliers": int(np.clip(np.floor(inliers + 0.5), 10, 20)),
            }
        )
    return sets


def parameter_sets(count: int, thesis: bool = True) -> dict[str, dict[str, float | int]]:
    named = {"default": dict(DEFAULT)}
    for name, values in THESIS_SETS.items() if thesis else ():
        named[name] = dict(zip(SPACE, values, strict=True))
    for k, params in enumerate(latin_hypercube(count, np.random.default_rng(LHS_SEED))):
        named[f"LHS {k:02d}"] = params
    return named


# --- one run ------------------------------------------------------------------------------------------------


SLAM_RUNNER = Path(__file__).resolve().parent.parent / "slam_runner"


def real_sources() -> list[Path]:
    """Every slam_runner source a real run executes (all but the mimic's own), in a stable order."""
    return [
        path
        for path in sorted(SLAM_RUNNER.rglob("*"))
        if path.suffix in {".py", ".yaml", ".cpp", ".txt"}
        and not path.relative_to(SLAM_RUNNER).as_posix().startswith(MIMIC_ONLY)
    ]


def _sources_digest(paths: list[Path]) -> str:
    """16 hex digits of the sources' paths and contents: a cached run is reused only while none changed."""
    digest = hashlib.sha256()
    for path in paths:
        digest.update(str(path.relative_to(SLAM_RUNNER)).encode() + path.read_bytes())
    return digest.hexdigest()[:16]


def mimic_source_digest() -> str:
    """A digest of every slam_runner Python source (a mimic run may execute any of them)."""
    return _sources_digest(sorted(SLAM_RUNNER.rglob("*.py")))


def real_source_digest() -> str:
    """A digest of real_sources()."""
    return _sources_digest(real_sources())


def run_one(task: dict) -> dict:
    """One run's summary (executed in a pool process)."""
    from slam_runner import simulate

    started = time.perf_counter()
    try:
        result = simulate(
            task["params"], world=task["world"], mode=task["mode"], odometry=task["odometry"], seed=task["seed"],
            backend=task["backend"],
        )  # fmt: skip
    except Exception as error:  # a failed run is a data point (recorded with its reason), not the end
        return {**task, "failed": f"{type(error).__name__}: {error}"}
    gt, s = result.ground_truth, result.stats
    logged = "words_per_frame" in s  # rtabmap-reprocess logs no per-frame statistics
    return {
        **task,
        "n_c": result.metrics.n_c,
        "n_e": result.metrics.n_e,
        "eta": result.objectives["eta"],
        "ate_cm": gt.ate_m * 100,
        "words_per_frame": float(s["words_per_frame"]) if logged else float("nan"),
        "inliers_per_closure": float(s["inliers_per_closure"]) if logged else float("nan"),
        "closures": gt.closures_accepted,
        "wrong": gt.closures_wrong,
        "nodes": int(s.get("nodes", 0)),
        "seconds": time.perf_counter() - started,
    }


def _cache_path(task: dict, digest: str) -> Path:
    run = {k: v for k, v in task.items() if k != "set"}  # the run, not what this script calls it
    key = json.dumps({**run, "format": REAL_CACHE_FORMAT, "sources": digest}, sort_keys=True)
    return mogaslam_home() / "calibration" / f"{hashlib.sha256(key.encode()).hexdigest()[:24]}.json"


def run_cached(tasks: list[dict], jobs: int, run, path_of) -> list[dict]:
    """Every task's summary: read from `path_of(task)` where that file exists (None: never cached), the rest made
    by `run` in a pool of `jobs` processes, the real runs first so the pool ends together; a failed run's
    summary (with "failed") is returned but not cached, so the next sitting tries it again."""
    done, todo = [], []
    for task in tasks:
        path = path_of(task)
        if path is not None and path.is_file():
            done.append(json.loads(path.read_text()))
        else:
            todo.append(task)
    todo.sort(key=lambda t: t["backend"] != "rtabmap")
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        futures = {pool.submit(run, task): task for task in todo}
        for future in tqdm(as_completed(futures), total=len(futures), desc="runs", unit="run", smoothing=0.05):
            summary, path = future.result(), path_of(futures[future])
            if "failed" in summary:
                print(f"a run failed: {summary['failed']}", file=sys.stderr)
            elif path is not None:
                path.parent.mkdir(parents=True, exist_ok=True)
                path.write_text(json.dumps(summary))
            done.append(summary)
    return done


def run_all(tasks: list[dict], jobs: int) -> list[dict]:
    """Every task's summary: real runs from the cache where present, the rest in a pool of `jobs` processes."""
    digest = real_source_digest()
    return run_cached(tasks, jobs, run_one, lambda t: _cache_path(t, digest) if t["backend"] == "rtabmap" else None)


# --- comparison -----------------------------------------------------------------------------------------------


def values_by_set(runs: list[dict], names: list[str], key: str) -> list[np.ndarray]:
    """Per set (in `names` order), the values of `key` over its runs that did not fail."""
    by_set: dict[str, list[float]] = {}
    for run in runs:
        if "failed" not in run:
            by_set.setdefault(run["set"], []).append(run[key])
    return [np.array(by_set.get(name, []), dtype=float) for name in names]


def per_set(runs: list[dict], names: list[str], key: str) -> np.ndarray:
    """(S,) the mean of `key` over each set's runs (NaN for a set whose runs all failed)."""
    return np.array([v.mean() if v.size else np.nan for v in values_by_set(runs, names, key)])


def rank_agreement(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """Spearman ρ and Kendall τ over the sets both back-ends ran (NaN if either side is constant)."""
    ok = np.isfinite(a) & np.isfinite(b)
    if ok.sum() < 3 or np.ptp(a[ok]) == 0 or np.ptp(b[ok]) == 0:
        return float("nan"), float("nan")
    return float(scipy_stats.spearmanr(a[ok], b[ok])[0]), float(scipy_stats.kendalltau(a[ok], b[ok])[0])


def top_sets(objectives: np.ndarray, k: int) -> set[int]:
    """The k best sets: lowest dominance rank on (n_c, n_e, η), ties broken by n_c + n_e."""
    ok = np.flatnonzero(np.isfinite(objectives).all(axis=1))
    ranks = dominance_rank(objectives[ok])
    order = np.lexsort((objectives[ok, 0] + objectives[ok, 1], ranks))
    return set(ok[order[:k]].tolist())


def seed_ceiling(runs: list[dict], names: list[str], key: str) -> float:
    """Spearman ρ between seed 0 and seed 1 of one back-end: how well a back-end agrees with itself."""
    first = per_set([r for r in runs if r["seed"] == 0], names, key)
    second = per_set([r for r in runs if r["seed"] == 1], names, key)
    return rank_agreement(first, second)[0]


def coefficient_of_variation(runs: list[dict], names: list[str], key: str) -> np.ndarray:
    """(S,) std/mean over each set's seeds (ddof 1, as the thesis's three-run figures)."""
    return np.array(
        [v.std(ddof=1) / v.mean() if v.size > 1 and v.mean() > 0 else np.nan for v in values_by_set(runs, names, key)]
    )


def compare(runs: list[dict], names: list[str], world: str, mode: str) -> dict:
    """Every figure of one world and setup."""
    mine = {b: [r for r in runs if (r["world"], r["mode"], r["backend"]) == (world, mode, b)] for b in BACKENDS}
    table: dict = {"world": world, "setup": mode, "sets": len(names)}
    means = {b: {key: per_set(mine[b], names, key) for key in (*OBJECTIVES, *RUN_STATS)} for b in BACKENDS}
    for key in OBJECTIVES:
        rho, tau = rank_agreement(means["mimic"][key], means["rtabmap"][key])
        table[key] = {"spearman": rho, "kendall": tau}
        if mode == "noisy":
            table[key]["ceiling_real"] = seed_ceiling(mine["rtabmap"], names, key)
            table[key]["ceiling_mimic"] = seed_ceiling(mine["mimic"], names, key)
    tops = [top_sets(np.column_stack([means[b][k] for k in RANKED]), TOP_K) for b in BACKENDS]
    table["top10_overlap"] = len(tops[0] & tops[1])
    for b in BACKENDS:
        ok = [r for r in mine[b] if "failed" not in r]
        closing = [r["inliers_per_closure"] for r in ok if r["closures"] > 0 and r["inliers_per_closure"] > 0]
        logged = [r for r in ok if np.isfinite(r["words_per_frame"])]
        table[b] = {
            "runs": len(ok),
            "failed": len(mine[b]) - len(ok),
            **{key: float(np.mean([r[key] for r in ok])) if ok else float("nan") for key in RUN_STATS},
            "words_per_frame": float(np.mean([r["words_per_frame"] for r in logged])) if logged else float("nan"),
            "inliers_per_closure": float(np.median(closing)) if closing else float("nan"),
            "runs_with_wrong_closure": sum(r["wrong"] > 0 for r in ok),
        }
        if mode == "noisy":
            for key in ("n_c", "n_e"):
                cv = coefficient_of_variation(mine[b], names, key)
                table[b][f"cv_{key}_median"] = float(np.nanmedian(cv))
                table[b][f"cv_{key}_default"] = float(cv[names.index("default")])
    table["means"] = {b: {k: v.tolist() for k, v in means[b].items()} for b in BACKENDS}
    return table


# --- output -------------------------------------------------------------------------------------------------------


def print_table(table: dict) -> None:
    noisy = table["setup"] == "noisy"
    print(f"\n{table['world']} / {table['setup']}  ({table['sets']} sets; top-10 overlap {table['top10_overlap']}/10)")
    head = f"{'objective':>10} {'spearman':>9} {'kendall':>8}"
    print(head + (f" {'ceiling real':>13} {'ceiling mimic':>13}" if noisy else ""))
    for key in OBJECTIVES:
        cell = table[key]
        line = f"{key:>10} {cell['spearman']:>9.2f} {cell['kendall']:>8.2f}"
        if noisy:
            line += f" {cell['ceiling_real']:>13.2f} {cell['ceiling_mimic']:>13.2f}"
        print(line)
    extra = ("cv_n_c_median", "cv_n_e_median", "cv_n_c_default", "cv_n_e_default") if noisy else ()
    columns = (*RUN_STATS, "runs_with_wrong_closure", *extra)
    print(f"{'':>10} " + " ".join(f"{c[:13]:>13}" for c in columns))
    for b in BACKENDS:
        print(f"{b:>10} " + " ".join(f"{table[b][c]:>13.2f}" for c in columns))


def plot(tables: list[dict], world: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    mine = [t for t in tables if t["world"] == world]
    figure = Figure(figsize=(3.2 * len(OBJECTIVES), 3.0 * len(mine)), layout="constrained")
    axes = figure.subplots(len(mine), len(OBJECTIVES), squeeze=False)
    for row, table in zip(axes, mine, strict=True):
        for ax, key in zip(row, OBJECTIVES, strict=True):
            x, y = np.array(table["means"]["mimic"][key]), np.array(table["means"]["rtabmap"][key])
            ax.scatter(x, y, s=12, alpha=0.7)
            ax.set_title(f"{table['setup']}: {key}  ρ={table[key]['spearman']:.2f}", fontsize=9)
            ax.set_xlabel("mimic", fontsize=8)
            ax.set_ylabel("real RTAB-Map", fontsize=8)
    figure.suptitle(f"{world}: per-set means, mimic vs real RTAB-Map 0.23.8")
    figure.savefig(path, dpi=90)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--worlds", nargs="+", default=list(WORLDS))
    parser.add_argument("--setups", nargs="+", choices=SETUPS, default=list(SETUPS))
    parser.add_argument("--sets", type=int, default=40, help="Latin-hypercube sets beside the thesis's 19")
    parser.add_argument("--thesis-sets", action=argparse.BooleanOptionalAction, default=True)
    parser.add_argument("--seeds", type=int, default=3, help="noisy-setup seeds per set (≥ 2 for the ceiling)")
    parser.add_argument("--odometry", default="gazebo", choices=("gazebo", "kobuki"))
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("calibration"))
    args = parser.parse_args()
    from slam_runner.backends.rtabmap.locate import require_rtabmap

    require_rtabmap()  # fail now, with the install command, rather than after the mimic's runs
    started = time.perf_counter()
    sets = parameter_sets(args.sets, args.thesis_sets)
    names = list(sets)
    tasks = []
    for world in args.worlds:
        for mode in args.setups:
            for seed in range(args.seeds if mode == "noisy" else 1):
                for name in names:
                    for backend in BACKENDS:
                        tasks.append(
                            {"backend": backend, "world": world, "mode": mode, "seed": seed, "set": name,
                             "params": sets[name], "odometry": args.odometry}
                        )  # fmt: skip
    runs = run_all(tasks, args.jobs)
    tables = [compare(runs, names, world, mode) for world in args.worlds for mode in args.setups]
    for table in tables:
        print_table(table)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "calibration.json").write_text(json.dumps({"sets": sets, "tables": tables, "runs": runs}, indent=1))
    for world in args.worlds:
        plot(tables, world, args.out / f"calibration-{world}.png")
    print(f"\nwrote {args.out}/calibration.json and calibration-<world>.png; {time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
