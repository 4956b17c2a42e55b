"""Do a study's recommendations beat the defaults on runs the search never saw? Proxies-only against truth-aware.

    python bench/verify.py [--backends mimic rtabmap] [--study-seeds 0 1 2] [--seeds 20] [--jobs 2]
                           [--mimic-size 20x30] [--rtabmap-size 10x6] [--grid] [--cache DIR] [--out verify.json]

Two specs, both setup 3 (noisy, everyone every generation), Dominance Rank, paired seeds, Kobuki odometry in
roboticslab: `proxies` (the thesis's n_c, n_e, η) and `truth` (ATE and occupied error, the map's 1 − precision).
Each runs on every study seed and search back-end (the mimic at the demo's size, real RTAB-Map at a size this
machine affords), in-process through `ga`'s ask/tell as the service would; then each study's recommendation (its
last generation's best, as the report recommends it) and the defaults run on `--seeds` held-out seeds — drawn
apart from every seed any of the studies ran (ga.seeds.held_out_seeds) — with real RTAB-Map (and, for the
mimic's studies, on the mimic too), and api.comparison says better, worse or not distinguishable.

Every run is cached in `--cache` (default ~/.mogaslam/verify-bench), keyed by the run and by a digest of the
sources that run executes, so the bench resumes where it stopped. It prints the CPU-hours its runs took.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from calibrate import mimic_source_digest, real_source_digest
from proc_cpu import tree_cpu_s
from tqdm import tqdm

from api.comparison import PairedComparison, compare_paired
from ga import Evaluation, MogaConfig, ParameterSpace, ask, start, tell
from ga.seeds import held_out_seeds
from slam_runner.backends.rtabmap.locate import mogaslam_home

WORLD, ODOMETRY, MODE = "roboticslab", "kobuki", "noisy"
SPECS = {"proxies": ["n_c", "n_e", "eta"], "truth": ["ate", "occupied_error"]}
HELD_OUT_KEY = 0x7665  # the bench's own stream of held-out seeds
SHOWN_PARAMETERS = ("Mem/RehearsalSimilarity", "Kp/MaxDepth", "Vis/MinInliers")
GRID_SWEEP = {
    "Kp/MaxDepth": [1.0, 2.0, 3.0, 6.0, 10.0],
    "Vis/MinInliers": [10, 20],
    "Mem/RehearsalSimilarity": [0.0, 0.9],
}
"""--grid: one parameter at a time away from the defaults across its range, the others at their defaults: what the
space can give at all, verified like a recommendation (the studies' own seeds excluded, the same held-out seeds)."""
SHOWN = (("ate", "ATE", 100.0, " cm"), ("occupied_error", "occupied error", 1.0, ""))


def _digest(backend: str) -> str:
    return real_source_digest() if backend == "rtabmap" else mimic_source_digest()


def run_one(task: dict) -> dict:
    """One run's objectives and truth measures (executed in a pool process); a failure is recorded, not raised."""
    from slam_runner import simulate
    from slam_runner.truth.measures import run_measures

    started = tree_cpu_s()
    try:
        result = simulate(
            task["params"],
            world=task.get("world", WORLD),
            mode=MODE,
            odometry=ODOMETRY,
            seed=task["seed"],
            backend=task["backend"],
        )
    except Exception as error:
        return {"failed": f"{type(error).__name__}: {error}", "cpu_s": tree_cpu_s() - started}
    return {
        "objectives": result.objectives,
        "measures": run_measures(result.ground_truth),
        "cpu_s": tree_cpu_s() - started,
        "wall_s": result.duration_s,
    }


class RunCache:
    """One JSON file per run, keyed by back-end, parameters, seed and the sources the run executes."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        folder.mkdir(parents=True, exist_ok=True)
        self.digests = {b: _digest(b) for b in ("mimic", "rtabmap")}
        self.cpu_s_now = 0.0
        self.cpu_s_by_run: dict[Path, float] = {}
        """Each run read or made once, however many studies and verifications share it."""

    def _path(self, task: dict) -> Path:
        key = json.dumps({"world": WORLD, **task, "digest": self.digests[task["backend"]]}, sort_keys=True)
        return self.folder / f"{hashlib.sha256(key.encode()).hexdigest()[:24]}.json"

    def run(self, tasks: list[dict], pool: ProcessPoolExecutor, label: str) -> list[dict]:
        """Every task's run, the cached ones read and the others run in the pool (in order)."""
        results: list[dict | None] = []
        for task in tasks:
            path = self._path(task)
            results.append(json.loads(path.read_text()) if path.is_file() else None)
        todo = [i for i, r in enumerate(results) if r is None]
        futures = {i: pool.submit(run_one, tasks[i]) for i in todo}
        for i in tqdm(todo, desc=label, leave=False, disable=not todo):
            result = futures[i].result()
            if "failed" in result:  # not cached: the next sitting tries it again
                print(f"{label}: a run failed: {result['failed']}", file=sys.stderr)
            else:
                self._path(tasks[i]).write_text(json.dumps(result))
            self.cpu_s_now += result["cpu_s"]
            results[i] = result
        self.cpu_s_by_run |= {self._path(t): r["cpu_s"] for t, r in zip(tasks, results, strict=True) if r}
        return [r for r in results if r is not None]


def _config(objectives: list[str], population: int, generations: int, seed: int) -> MogaConfig:
    return MogaConfig(
        space=ParameterSpace.preset("rtabmap"),
        objectives=objectives,
        ranking="dr",
        policy="every_generation",
        population_size=population,
        generations=generations,
        seed=seed,
        paired=True,
    )


def run_study(config: MogaConfig, backend: str, cache: RunCache, pool: ProcessPoolExecutor, label: str):
    """The study to its end in-process (the service's loop without the queue); returns its final state."""
    state = start(config)
    while not state.finished:
        requests = ask(state)
        tasks = [{"backend": backend, "params": dict(r.params), "seed": r.seed} for r in requests]
        results = cache.run(tasks, pool, f"{label} generation {state.generation}")
        evaluations = [
            Evaluation.failure(r, out["failed"])
            if "failed" in out
            else Evaluation.success(r, out["objectives"], measures=out["measures"])
            for r, out in zip(requests, results, strict=True)
        ]
        state = tell(state, evaluations)
    return state


def used_seeds(state) -> set[int]:
    return {e.seed for evaluations in state.evaluations.values() for e in evaluations}


def verify(params: dict, seeds: list[int], backend: str, cache: RunCache, pool, label: str) -> dict[str, list]:
    """Candidate and defaults on the held-out seeds: measure → (candidate values, default values), paired."""
    defaults = ParameterSpace.preset("rtabmap").defaults()
    runs = cache.run(
        [{"backend": backend, "params": p, "seed": s} for p in (params, defaults) for s in seeds], pool, label
    )
    mine, theirs = runs[: len(seeds)], runs[len(seeds) :]
    pairs = [(a, b) for a, b in zip(mine, theirs, strict=True) if "failed" not in a and "failed" not in b]
    names = sorted(set(pairs[0][0]["measures"]) | {"n_c", "n_e", "eta"}) if pairs else []

    def value(run: dict, name: str) -> float:
        return run["measures"][name] if name in run["measures"] else run["objectives"][name]

    return {n: ([value(a, n) for a, _ in pairs], [value(b, n) for _, b in pairs]) for n in names}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--backends", nargs="+", default=["mimic", "rtabmap"], choices=("mimic", "rtabmap"))
    parser.add_argument("--specs", nargs="+", default=list(SPECS), choices=list(SPECS))
    parser.add_argument("--study-seeds", nargs="+", type=int, default=[0, 1, 2])
    parser.add_argument(
        "--verify-on",
        nargs="+",
        default=["rtabmap", "search"],
        choices=("rtabmap", "search"),
        help="back-ends the recommendations are verified on: real RTAB-Map, and the one the study searched on",
    )
    parser.add_argument("--seeds", type=int, default=20, help="held-out seeds per verification (20)")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--mimic-size", default="20x30", help="population x generations on the mimic (20x30)")
    parser.add_argument("--rtabmap-size", default="10x6", help="population x generations on real RTAB-Map (10x6)")
    parser.add_argument("--grid", action="store_true", help="also verify GRID_SWEEP's sets on real RTAB-Map")
    parser.add_argument("--cache", type=Path, default=mogaslam_home() / "verify-bench")
    parser.add_argument("--out", type=Path, default=Path("verify.json"))
    args = parser.parse_args(argv)
    cache = RunCache(args.cache)
    sizes = {"mimic": args.mimic_size, "rtabmap": args.rtabmap_size}
    studies = {}
    with ProcessPoolExecutor(args.jobs) as pool:
        for backend in args.backends:
            population, generations = (int(v) for v in sizes[backend].split("x"))
            for spec in args.specs:
                for seed in args.study_seeds:
                    label = f"{spec}/{backend}/seed {seed}"
                    state = run_study(_config(SPECS[spec], population, generations, seed), backend, cache, pool, label)
                    best = state.history[-1].best
                    studies[(spec, backend, seed)] = (
                        state,
                        dict(state.candidates[best].params) if best is not None else None,
                    )
                    print(f"{label}: recommends {studies[(spec, backend, seed)][1]}", flush=True)
        used = set().union(*(used_seeds(s) for s, _ in studies.values()))
        seeds = held_out_seeds(HELD_OUT_KEY, 1, args.seeds, used)
        assert not used & set(seeds)
        rows = []
        for (spec, backend, seed), (_, params) in studies.items():
            if params is None:
                continue
            for verifier in sorted({backend if v == "search" else v for v in args.verify_on}):
                label = f"verify {spec}/{backend}/seed {seed} on {verifier}"
                paired = verify(params, seeds, verifier, cache, pool, label)
                rows.append(_row(spec, backend, verifier, seed, params, paired))
        for name, values in GRID_SWEEP.items() if args.grid else ():
            for value in values:
                params = {**ParameterSpace.preset("rtabmap").defaults(), name: value}
                paired = verify(params, seeds, "rtabmap", cache, pool, f"verify grid {name}={value:g}")
                rows.append(_row(f"grid {name}={value:g}", "–", "rtabmap", "–", params, paired))
    print_table(rows, len(seeds))
    runs, total = len(cache.cpu_s_by_run), sum(cache.cpu_s_by_run.values())
    print(f"\nCPU-hours: {cache.cpu_s_now / 3600:.2f} this sitting, {total / 3600:.2f} for the {runs} runs")
    args.out.write_text(json.dumps({"held_out_seeds": seeds, "rows": rows}, indent=1))
    print(f"wrote {args.out}")
    return 0


def _row(spec: str, search: str, verifier: str, seed: int | str, params: dict, paired: dict[str, tuple]) -> dict:
    """One line of the table: who searched, who verified, and every measure's paired comparison."""
    comparisons = {n: compare_paired(n, *values) for n, values in paired.items()}
    return {
        "spec": spec,
        "search": search,
        "verified_on": verifier,
        "study_seed": seed,
        "params": params,
        "pairs": len(paired.get("ate", ([], []))[0]),
        "comparisons": {n: c.model_dump() for n, c in comparisons.items()},
    }


def print_table(rows: list[dict], n: int) -> None:
    print(f"\nRecommended against defaults on {n} held-out seeds (paired; difference = recommended − defaults;")
    print(f"parameters: {', '.join(SHOWN_PARAMETERS)}):")
    header = "| spec | search on | verified on | study seed | parameters | pairs |"
    for _, label, _, _ in SHOWN:
        header += f" {label}: recommended / defaults | difference (95 % CI) | p | verdict |"
    print(header)
    print("|---" * (6 + 4 * len(SHOWN)) + "|")
    for row in rows:
        values = " / ".join(f"{row['params'][p]:.3g}" for p in SHOWN_PARAMETERS)
        cells = (row["spec"], row["search"], row["verified_on"], row["study_seed"], values, row["pairs"])
        line = "| " + " | ".join(str(c) for c in cells) + " |"
        for name, _, scale, unit in SHOWN:
            c = row["comparisons"].get(name)
            if c is None:
                line += " – | – | – | – |"
                continue
            c = PairedComparison.model_validate(c)
            ci = f"[{c.ci_low * scale:+.3g}, {c.ci_high * scale:+.3g}]" if c.ci_low is not None else ""
            line += (
                f" {c.candidate_mean * scale:.3g} / {c.default_mean * scale:.3g}{unit} |"
                f" {c.difference_mean * scale:+.3g}{unit} {ci} | {c.p_value:.2g} | {c.verdict} |"
            )
        print(line)


def difference_text(raw: dict | None) -> str:
    """A paired comparison (api.comparison, dumped) as "difference [95 % CI], p" in cm; "" for none."""
    if raw is None:
        return ""
    c = PairedComparison.model_validate(raw)
    return f"{c.difference_mean * 100:+.2f} [{c.ci_low * 100:+.2f}, {c.ci_high * 100:+.2f}], {c.p_value:.2g}"


if __name__ == "__main__":
    sys.exit(main())
