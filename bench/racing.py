"""Racing against `repeats: max_runs` and one run each: the verified improvement each reaches, and its cost.

    python bench/racing.py [--backend mimic|rtabmap] [--world roboticslab] [--study-seeds 0 1] [--size 10x10]
                           [--runs 2:8] [--alpha 0.05] [--seeds 20] [--space thesis|short-depth|loop|loop-modelled]
                           [--objectives truth|proxies] [--arms ...] [--jobs 2] [--cache DIR] [--out racing.json]

Five arms of one study (setup 3, DR, paired seeds, objectives ATE and occupied error — or the thesis's proxies
n_c, n_e, η —, roboticslab or `--world`, Kobuki odometry), in-process through `ga`'s ask/tell as the service
runs them: `single` (one run per member and generation, the thesis's), `repeats` (`repeats: max_runs`: every
member max_runs runs, their mean ranked) and `racing` (`racing: {min_runs, max_runs, alpha}`: the same seeds run
for run, but only the members still in contention run on); and, with policy `once` (members keep their
evaluations across generations), `repeats-once` (`repeats: max_runs` for each new member only) and
`racing-elitist` (`racing: {..., elitist: true}`: every generation races on the same seeds, a member keeps its
runs). Each arm runs on every study seed; its recommendation (the last generation's best) and the defaults then
run on `--seeds` held-out seeds — apart from every seed any arm ran — and api.comparison says better, worse or
not distinguishable; each race's recommendation is also compared with repeats' (and the elitist race's with
repeats-once's) on the same seeds.

`--space short-depth` is the thesis's space with `Kp/MaxDepth` defaulting to 2 m (a launch file with a short depth
range, worse on both back-ends): a space with something to find, so that "the same improvement" is not two zeros.
`--space loop` is `rtabmap-loop` (real RTAB-Map only); `loop-modelled` its genes the mimic models (the others keep
their defaults) — on `--world twin_shelves`, where the defaults take one twin for its sibling, what a race decides
is whether a member refuses those closures, and that differs from seed to seed.

Every run is cached (bench/verify.py's RunCache), so the bench resumes; it prints its CPU-hours.
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from tqdm import tqdm
from verify import RunCache, difference_text

from api.comparison import PairedComparison, compare_paired
from ga import Aggregate, Evaluation, Gene, MogaConfig, ParameterSpace, Racing, StudyState, ask, start, tell
from ga.seeds import held_out_seeds, repeat_seed
from slam_runner import MIMIC_PARAMETERS
from slam_runner.backends.rtabmap.locate import mogaslam_home

OBJECTIVES = {"truth": ["ate", "occupied_error"], "proxies": ["n_c", "n_e", "eta"]}
VERIFIED = ["ate", "occupied_error"]
HELD_OUT_KEY = 0x7261  # the bench's own stream of held-out seeds
ARMS = ("single", "repeats", "racing", "repeats-once", "racing-elitist")
RIVALS = {"racing": ["repeats"], "racing-elitist": ["repeats", "repeats-once"]}
"""The arms each race's recommendation is compared with, on the same held-out seeds."""


SPACES = ("thesis", "short-depth", "loop", "loop-modelled")


def space(name: str) -> ParameterSpace:
    """thesis: the preset `rtabmap`; loop: `rtabmap-loop` (real RTAB-Map only); loop-modelled: its genes the mimic
    models; short-depth: below."""
    thesis = ParameterSpace.preset("rtabmap")
    if name == "thesis":
        return thesis
    if name in ("loop", "loop-modelled"):
        loop = ParameterSpace.preset("rtabmap-loop")
        modelled = [g for g in loop.genes if name == "loop" or g.name in MIMIC_PARAMETERS]
        return ParameterSpace(genes=modelled)
    genes = [g.model_copy(update={"default": 2.0}) if g.name == "Kp/MaxDepth" else g for g in thesis.genes]
    return ParameterSpace(genes=[Gene.model_validate(g.model_dump()) for g in genes])


def config(arm: str, args: argparse.Namespace, seed: int) -> MogaConfig:
    population, generations = (int(v) for v in args.size.split("x"))
    low, high = (int(v) for v in args.runs.split(":"))
    return MogaConfig(
        space=space(args.space),
        objectives=OBJECTIVES[args.objectives],
        ranking="dr",
        policy="once" if arm.endswith(("-once", "-elitist")) else "every_generation",
        population_size=population,
        generations=generations,
        seed=seed,
        paired=True,
        racing=Racing(min_runs=low, max_runs=high, alpha=args.alpha, elitist=arm == "racing-elitist")
        if arm.startswith("racing")
        else None,
    )


def run_arm(arm: str, config: MogaConfig, runs: int, ctx: dict, label: str) -> tuple[StudyState, int]:
    """The study to its end; returns its state and the mapping runs it made (`repeats`: `runs` per request)."""
    state, made = start(config), 0
    repeats = runs if arm.startswith("repeats") else 1
    while not state.finished:
        requests = ask(state)
        tasks = [
            {"backend": ctx["backend"], "params": dict(r.params), "seed": repeat_seed(r.seed, k), "world": ctx["world"]}
            for r in requests
            for k in range(repeats)
        ]
        results = ctx["cache"].run(tasks, ctx["pool"], f"{label} generation {state.generation}")
        made += len(tasks)
        state = tell(state, [_evaluation(r, results[i * repeats : (i + 1) * repeats]) for i, r in enumerate(requests)])
    return state, made


def _evaluation(request, outs: list[dict]) -> Evaluation:
    failed = [o["failed"] for o in outs if "failed" in o]
    if failed:
        return Evaluation.failure(request, failed[0])
    mean = Aggregate()  # what worker.repeats ranks on
    return Evaluation.success(
        request,
        mean.of_runs([o["objectives"] for o in outs]),
        measures=mean.of_runs([o["measures"] for o in outs]),
    )


def paired_values(params: dict, seeds: list[int], ctx: dict, label: str) -> dict[str, list[float]]:
    tasks = [{"backend": ctx["backend"], "params": params, "seed": s, "world": ctx["world"]} for s in seeds]
    runs = ctx["cache"].run(tasks, ctx["pool"], label)
    if any("failed" in r for r in runs):
        raise RuntimeError(f"{label}: a held-out run failed")
    return {name: [r["measures"][name] for r in runs] for name in (*VERIFIED, "broken_runs", "wrong_closures")}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--backend", default="mimic", choices=("mimic", "rtabmap"))
    parser.add_argument("--world", default="roboticslab")
    parser.add_argument("--study-seeds", nargs="+", type=int, default=[0, 1])
    parser.add_argument("--size", default="10x10", help="population x generations (10x10)")
    parser.add_argument("--runs", default="2:8", help="racing's min_runs:max_runs; repeats runs max_runs (2:8)")
    parser.add_argument("--alpha", type=float, default=0.05, help="racing's significance level (0.05)")
    parser.add_argument("--seeds", type=int, default=20, help="held-out seeds per verification (20)")
    parser.add_argument("--space", default="thesis", choices=SPACES)
    parser.add_argument("--objectives", default="truth", choices=tuple(OBJECTIVES), help="what the studies rank on")
    parser.add_argument("--arms", nargs="+", default=list(ARMS), choices=ARMS)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--cache", type=Path, default=mogaslam_home() / "racing-bench")
    parser.add_argument("--out", type=Path, default=Path("racing.json"))
    args = parser.parse_args(argv)
    max_runs = int(args.runs.split(":")[1])
    cache = RunCache(args.cache)
    studies: dict[tuple[str, int], tuple[StudyState, int]] = {}
    with ProcessPoolExecutor(args.jobs) as pool:
        ctx = {"backend": args.backend, "world": args.world, "cache": cache, "pool": pool}
        for seed in tqdm(args.study_seeds, desc="study seeds"):
            for arm in args.arms:
                studies[(arm, seed)] = run_arm(arm, config(arm, args, seed), max_runs, ctx, f"{arm}/seed {seed}")
        used = {repeat_seed(e.seed, k) for s, _ in studies.values() for es in s.evaluations.values() for e in es
                for k in range(max_runs)}  # fmt: skip
        seeds = held_out_seeds(HELD_OUT_KEY, 1, args.seeds, used)
        defaults = paired_values(space(args.space).defaults(), seeds, ctx, "defaults")
        rows = []
        for (arm, seed), (state, made) in studies.items():
            best = state.history[-1].best
            params = dict(state.candidates[best].params)
            values = paired_values(params, seeds, ctx, f"verify {arm}/seed {seed}")
            rows.append(_row(arm, seed, made, params, values, defaults))
            for rival in (r for r in RIVALS.get(arm, []) if (r, seed) in studies):
                theirs = paired_values(dict(_best(studies[(rival, seed)][0]).params), seeds, ctx, rival)
                rows[-1][f"against_{rival}"] = compare_paired("ate", values["ate"], theirs["ate"]).model_dump()
    print_table(rows, args, len(seeds))
    total, count = sum(cache.cpu_s_by_run.values()), len(cache.cpu_s_by_run)
    print(f"\nCPU-hours: {cache.cpu_s_now / 3600:.3f} this sitting, {total / 3600:.3f} for the {count} runs")
    args.out.write_text(json.dumps({"held_out_seeds": seeds, "rows": rows}, indent=1))
    return 0


def _best(state: StudyState):
    return state.candidates[state.history[-1].best]


def _row(arm: str, seed: int, made: int, params: dict, values: dict, defaults: dict) -> dict:
    return {
        "arm": arm,
        "study_seed": seed,
        "runs": made,
        "params": params,
        "comparisons": {n: compare_paired(n, values[n], defaults[n]).model_dump() for n in values},
    }


def print_table(rows: list[dict], args: argparse.Namespace, n: int) -> None:
    low, high = args.runs.split(":")
    print(
        f"\n{args.backend}, space {args.space}, objectives {args.objectives}, {args.size} (population x generations),"
    )
    print(f"racing {low}..{high} runs at alpha {args.alpha:g},")
    print(f"repeats {high}; recommendation − defaults on {n} held-out seeds (paired; Wilcoxon p):")
    print("| arm | study seed | runs | Kp/MaxDepth | ATE cm: rec. / defaults | difference (95 % CI) | p | verdict "
          "| occupied error | p | broken runs | wrong closures a run (p) "
          "| race − repeats ATE (95 % CI), p | race − repeats-once |")  # fmt: skip
    print("|---" * 14 + "|")
    for row in rows:
        ate, occ, broken, wrong = (
            PairedComparison.model_validate(row["comparisons"][k]) for k in (*VERIFIED, "broken_runs", "wrong_closures")
        )
        ci = f"[{ate.ci_low * 100:+.2f}, {ate.ci_high * 100:+.2f}]" if ate.ci_low is not None else ""
        versus = " | ".join(difference_text(row.get(f"against_{rival}")) for rival in ("repeats", "repeats-once"))
        print(
            f"| {row['arm']} | {row['study_seed']} | {row['runs']} | {row['params']['Kp/MaxDepth']:.3g} "
            f"| {ate.candidate_mean * 100:.2f} / {ate.default_mean * 100:.2f} | {ate.difference_mean * 100:+.2f} {ci} "
            f"| {ate.p_value:.2g} | {ate.verdict} | {occ.candidate_mean:.3f} / {occ.default_mean:.3f} "
            f"| {occ.p_value:.2g} | {broken.candidate_mean:.2f} / {broken.default_mean:.2f} "
            f"| {wrong.candidate_mean:.2f} / {wrong.default_mean:.2f} ({wrong.p_value:.2g}) | {versus} |"
        )
    by_arm = {arm: sum(r["runs"] for r in rows if r["arm"] == arm) for arm in args.arms}
    ratios = [
        f"{race} / {rival} = {by_arm[race] / by_arm[rival]:.2f}"
        for race, rivals in RIVALS.items()
        for rival in rivals
        if race in by_arm and rival in by_arm
    ]
    print(f"\nruns per arm: {by_arm}; {'; '.join(ratios)}")


if __name__ == "__main__":
    sys.exit(main())
