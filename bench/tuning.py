"""What the search is worth: strategies at one budget of runs, every recommendation verified on held-out seeds.

    python bench/tuning.py [--backend mimic|rtabmap] [--budget 150] [--study-seeds 0 1] [--seeds 20] [--verification 1]
                           [--methods dr-racing nsga2 random tpe gp] [--world roboticslab] [--jobs 2]
                           [--space thesis|short-depth|loop] [--batch P] [--max-coverage-loss 0.5]
                           [--rival random] [--cache DIR] [--out tuning.json]

Each method is one study spec (setup 3: noisy runs, Kobuki odometry, paired seeds; objectives ATE and occupied
error, the truth), sized so that its runs come to about `--budget`: DR with racing, NSGA-II, random search, and
Optuna's TPE and GP, in-process through `ga`'s ask/tell as the service runs them. Each runs on every study seed;
its recommendation (the last generation's best) and the defaults then run on `--seeds` held-out seeds — apart
from every seed any study ran (`--verification 2` and on: fresh seeds, apart from the earlier verifications' too)
— and api.comparison says better, worse or not distinguishable. The table: method ×
world × back-end → runs spent, the verified ATE and occupied-error improvement over the defaults (mean, 95 % CI,
Wilcoxon p), wrong closures a run, the verdict, and the hypervolume of the recommendation's verified means of the
truth objectives (one reference point for every row and the defaults: 1.1 × the worst verified mean; a study's
own last front is one noisy draw of its last seed, comparable with no other study's). With two or more study
seeds it also pools each method's held-out ATE against `--rival`'s (random search's by default), every study
seed's pairs together.

Every run is cached (bench/verify.py's RunCache), so the bench resumes; it prints its CPU-hours and the time the
samplers themselves took (GP's model fitting is not free).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from racing import SPACES, space
from tqdm import tqdm
from verify import RunCache, difference_text

from api.comparison import PairedComparison, compare_paired
from ga import Constraint, Evaluation, MogaConfig, Racing, StudyState, ask, hypervolume, start, tell
from ga.seeds import held_out_seeds
from slam_runner.backends.rtabmap.locate import mogaslam_home

OBJECTIVES = ["ate", "occupied_error"]
HELD_OUT_KEY = 0x7475  # the bench's own stream of held-out seeds
EARLIER_SEEDS_KEPT = 1000
METHODS = ("dr-racing", "nsga2", "random", "tpe", "gp")
RACING = Racing(min_runs=2, max_runs=4, alpha=0.1)


def config(
    method: str,
    budget: int,
    seed: int,
    space_name: str,
    batch: int | None = None,
    max_coverage_loss: float | None = None,
) -> MogaConfig:
    """The method's spec at about `budget` runs: setup 3 spends 2·P runs a generation (racing: 2·P·min_runs at
    least, 2·P·max_runs at most; sized for the middle). `batch` sets P (the children asked at once) instead."""
    population = batch or max(3, round(budget / 30))
    per_generation = 2 * population * ((RACING.min_runs + RACING.max_runs) / 2 if method == "dr-racing" else 1)
    generations = max(2, round(budget / per_generation))
    return MogaConfig(
        space=space(space_name),
        objectives=OBJECTIVES,
        ranking="nsga2" if method == "nsga2" else "dr",
        strategy={"random": "random", "tpe": "tpe", "gp": "gp"}.get(method, "ga"),
        policy="every_generation",
        population_size=population,
        generations=generations,
        seed=seed,
        paired=True,
        racing=RACING if method == "dr-racing" else None,
        constraints=[] if max_coverage_loss is None else [Constraint(measure="coverage_loss", max=max_coverage_loss)],
    )


def run_study(config: MogaConfig, ctx: dict, label: str) -> tuple[StudyState, int, float]:
    """The study to its end; (its final state, the runs it made, the seconds its strategy and ranking took)."""
    state, runs, engine_s = start(config), 0, 0.0
    while not state.finished:
        requests = ask(state)
        tasks = [{"backend": ctx["backend"], "params": dict(r.params), "seed": r.seed, "world": ctx["world"]}
                 for r in requests]  # fmt: skip
        results = ctx["cache"].run(tasks, ctx["pool"], f"{label} generation {state.generation}")
        runs += len(tasks)
        evaluations = [
            Evaluation.failure(r, out["failed"])
            if "failed" in out
            else Evaluation.success(r, out["objectives"], measures=out["measures"])
            for r, out in zip(requests, results, strict=True)
        ]
        started = time.process_time()
        state = tell(state, evaluations)
        engine_s += time.process_time() - started
    return state, runs, engine_s


def verification_seeds(number: int, count: int, used: set[int]) -> list[int]:
    """Verification `number`'s held-out seeds: apart from every seed a study ran and from every earlier
    verification's (the first EARLIER_SEEDS_KEPT of each earlier stream, which holds any earlier count up to it:
    a stream's seeds for a smaller count are the first of a larger one's). A second verification on fresh seeds,
    its size fixed before it runs, tests anew what the first could not tell; the two are never pooled."""
    earlier = {s for k in range(1, number) for s in held_out_seeds(HELD_OUT_KEY, k, EARLIER_SEEDS_KEPT, used)}
    return held_out_seeds(HELD_OUT_KEY, number, count, used | earlier)


def held_out(params: dict, seeds: list[int], ctx: dict, label: str) -> dict[str, list[float]]:
    tasks = [{"backend": ctx["backend"], "params": params, "seed": s, "world": ctx["world"]} for s in seeds]
    runs = ctx["cache"].run(tasks, ctx["pool"], label)
    if any("failed" in r for r in runs):
        raise RuntimeError(f"{label}: a held-out run failed")
    return {name: [r["measures"][name] for r in runs] for name in (*OBJECTIVES, "wrong_closures", "coverage_loss")}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--backend", default="mimic", choices=("mimic", "rtabmap"))
    parser.add_argument("--world", default="roboticslab")
    parser.add_argument("--budget", type=int, default=150, help="runs per study, about (150)")
    parser.add_argument("--methods", nargs="+", default=list(METHODS), choices=METHODS)
    parser.add_argument("--study-seeds", nargs="+", type=int, default=[0, 1])
    parser.add_argument("--seeds", type=int, default=20, help="held-out seeds per verification (20)")
    parser.add_argument(
        "--verification", type=int, default=1, help="which verification (1): a later one has fresh seeds of its own"
    )
    parser.add_argument("--space", default="thesis", choices=SPACES)
    parser.add_argument("--batch", type=int, help="population (children asked at once); default: budget / 30")
    parser.add_argument(
        "--max-coverage-loss", type=float, help="bound coverage_loss (a map that sees less is infeasible); default none"
    )
    parser.add_argument(
        "--rival", default="random", choices=METHODS, help="the method the pooled lines compare with (random)"
    )
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--cache", type=Path, default=mogaslam_home() / "tuning-bench")
    parser.add_argument("--out", type=Path, default=Path("tuning.json"))
    args = parser.parse_args(argv)
    cache = RunCache(args.cache)
    studies: dict[tuple[str, int], tuple[StudyState, int, float]] = {}
    with ProcessPoolExecutor(args.jobs) as pool:
        ctx = {"backend": args.backend, "cache": cache, "pool": pool, "world": args.world}
        for method in tqdm(args.methods, desc="methods"):
            for seed in args.study_seeds:
                spec = config(method, args.budget, seed, args.space, args.batch, args.max_coverage_loss)
                studies[(method, seed)] = run_study(spec, ctx, method)
        used = {e.seed for s, _, _ in studies.values() for es in s.evaluations.values() for e in es}
        seeds = verification_seeds(args.verification, args.seeds, used)
        defaults = held_out(space(args.space).defaults(), seeds, ctx, "defaults")
        rows = []
        for (method, seed), (state, runs, engine_s) in studies.items():
            params = dict(state.candidates[state.history[-1].best].params)
            values = held_out(params, seeds, ctx, f"verify {method}/seed {seed}")
            rows.append(
                {
                    "method": method,
                    "study_seed": seed,
                    "runs": runs,
                    "engine_s": engine_s,
                    "params": params,
                    "verified": [float(np.mean(values[o])) for o in OBJECTIVES],
                    "_values": values,
                    "comparisons": {n: compare_paired(n, values[n], defaults[n]).model_dump() for n in values},
                }
            )
        values = {(r["method"], r["study_seed"]): r.pop("_values") for r in rows}
        _against_random(rows, values)
        pooled = _pooled_against(values, args.study_seeds, args.rival)
        defaults_point = [float(np.mean(defaults[o])) for o in OBJECTIVES]
        reference = [float(v) for v in 1.1 * np.max([defaults_point, *(r["verified"] for r in rows)], axis=0)]
        for row in rows:
            row["hypervolume"] = hypervolume(np.array([row["verified"]]), reference)
    print_table(rows, args, len(seeds))
    print_pooled(pooled, len(seeds), args.rival)
    shown = ", ".join(f"{v:.4g}" for v in reference)
    print(f"defaults' hypervolume: {hypervolume(np.array([defaults_point]), reference):.4g} (reference {shown})")
    total, count = sum(cache.cpu_s_by_run.values()), len(cache.cpu_s_by_run)
    print(f"\nCPU-hours: {cache.cpu_s_now / 3600:.3f} this sitting, {total / 3600:.3f} for the {count} runs")
    out = {"held_out_seeds": seeds, "reference": reference, "rows": rows, f"pooled_against_{args.rival}": pooled}
    args.out.write_text(json.dumps(out, indent=1))
    return 0


def _against_random(rows: list[dict], values: dict[tuple[str, int], dict[str, list[float]]]) -> None:
    """Each recommendation's ATE against random search's of the same study seed, paired on the held-out seeds."""
    for row in rows:
        seed = row["study_seed"]
        if ("random", seed) in values and row["method"] != "random":
            row["against_random"] = _ate_against(values, row["method"], "random", [seed])


def _pooled_against(
    values: dict[tuple[str, int], dict[str, list[float]]], study_seeds: list[int], rival: str = "random"
) -> dict:
    """Each method's ATE against `rival`'s (random search's by default) over every study seed: the pairs
    (held-out seed, study seed) of all studies taken together. Which method wins, and by how much, over these
    studies — not over study seeds in general, which needs many of them."""
    if len(study_seeds) < 2 or any((rival, s) not in values for s in study_seeds):
        return {}
    return {
        method: _ate_against(values, method, rival, study_seeds)
        for method in sorted({m for m, _ in values} - {rival})
        if all((method, s) in values for s in study_seeds)
    }


def _ate_against(
    values: dict[tuple[str, int], dict[str, list[float]]], method: str, rival: str, seeds: list[int]
) -> dict:
    """`method`'s held-out ATE against `rival`'s over these study seeds' pairs, as a dumped PairedComparison."""
    mine = [a for s in seeds for a in values[(method, s)]["ate"]]
    theirs = [a for s in seeds for a in values[(rival, s)]["ate"]]
    return compare_paired("ate", mine, theirs).model_dump()


def print_pooled(pooled: dict, n: int, rival: str = "random") -> None:
    if not pooled:
        return
    print(f"\nATE − {rival}'s, the {n} held-out seeds of every study seed together (paired; Wilcoxon p):")
    for method, raw in pooled.items():
        c = PairedComparison.model_validate(raw)
        print(
            f"  {method}: {c.candidate_mean * 100:.2f} against {c.default_mean * 100:.2f} cm, {difference_text(raw)} "
            f"(n = {c.n})"
        )


def print_table(rows: list[dict], args: argparse.Namespace, n: int) -> None:
    batch = f", population {args.batch}" if args.batch else ""
    batch += f", coverage_loss ≤ {args.max_coverage_loss:g}" if args.max_coverage_loss is not None else ""
    print(f"\n{args.backend}, {args.world}, space {args.space}, budget ~{args.budget} runs a study{batch};")
    print(f"recommendation − defaults on {n} held-out seeds (paired; Wilcoxon p); hypervolume of the verified means,")
    print("one reference:")
    print("| method | study seed | runs | sampler s | ATE cm: rec. / defaults | difference (95 % CI) | p | verdict "
          "| occupied error: rec. / defaults | p | wrong closures a run | coverage loss | hypervolume "
          "| ATE − random's (95 % CI), p |")  # fmt: skip
    print("|---" * 14 + "|")
    for row in rows:
        ate, occ, wrong, coverage = (
            PairedComparison.model_validate(row["comparisons"][k])
            for k in (*OBJECTIVES, "wrong_closures", "coverage_loss")
        )
        ci = f"[{ate.ci_low * 100:+.2f}, {ate.ci_high * 100:+.2f}]" if ate.ci_low is not None else ""
        print(
            f"| {row['method']} | {row['study_seed']} | {row['runs']} | {row['engine_s']:.1f} "
            f"| {ate.candidate_mean * 100:.2f} / {ate.default_mean * 100:.2f} | {ate.difference_mean * 100:+.2f} {ci} "
            f"| {ate.p_value:.2g} | {ate.verdict} | {occ.candidate_mean:.3f} / {occ.default_mean:.3f} "
            f"| {occ.p_value:.2g} | {wrong.candidate_mean:.2f} / {wrong.default_mean:.2f} "
            f"| {coverage.candidate_mean:.3f} / {coverage.default_mean:.3f} | {row['hypervolume']:.4g} "
            f"| {difference_text(row.get('against_random'))} |"
        )


if __name__ == "__main__":
    sys.exit(main())
