"""The thesis-style report of a study: default / best / worst (Tables 13–21), convergence, and whether the proxy
objectives track the ground truth the simulator knows (the question the thesis could not answer)."""

from __future__ import annotations

import itertools
import math
from typing import Literal

import numpy as np
from pydantic import BaseModel
from scipy.stats import spearmanr

from api.schemas import StudyCreate
from api.store import EvaluationRecord, StudyStore
from api.verification import VerificationPublic, VerificationStore
from ga import GenerationRecord
from slam_runner import TRUTH_RUNNERS

PROXIES = ("n_c", "n_e", "eta")
TRUTHS = {"ate_m": ("ATE", +1), "occupied_precision": ("occupied precision", -1)}
"""truth metric → (label, the sign of ρ a proxy has when lower proxy means a truer map)."""
TRUTH_COLUMNS = ("ate_m", "occupied_precision", "occupied_recall", "free_iou", "closures_accepted", "closures_wrong")
SOURCE_COLUMNS = {"occupied_precision_vs_source": "occupied_precision", "occupied_recall_vs_source": "occupied_recall"}
"""On a world derived from a user's map: report key → the field of the run's agreement with that map (aligned
on the run's path, slam_runner.truth.groundtruth.SourceAgreement), what a user tuning for their building reads first."""


class ReportRow(BaseModel):
    role: Literal["default", "best", "worst"]
    candidate: int | None
    params: dict[str, float | int]
    objectives: dict[str, float] | None
    ground_truth: dict[str, float] | None
    objectives_std: dict[str, float] | None = None
    """With repeats > 1: each objective's standard deviation over the runs (objectives are their mean)."""


class Correlation(BaseModel):
    proxy: str
    truth: str
    rho: float | None
    p_value: float | None
    n: int


class Report(BaseModel):
    study: str
    name: str
    setup: int
    ranking: str
    strategy: str = "ga"
    """ga: the GA's children; random: random search (its children drawn at random); tpe, gp: Optuna's."""
    objectives: list[str]
    generation: int | None
    """The generation the table describes (the last finished)."""
    converged_generation: int | None
    """The first generation from which the fittest candidate stayed the fittest to the end."""
    table: list[ReportRow]
    proxy_vs_truth: list[Correlation]
    verdicts: list[str]
    evaluations_with_truth: int
    chosen_by: str = ""
    """How the table's best and worst were chosen, in words."""
    warnings: list[str] = []
    """Plain-words warnings, e.g. the recommended set is worse than the default on ground truth."""
    repeats: int = 1
    """Runs per evaluation (their mean is ranked)."""
    front_noise: str = ""
    """With repeats > 1: whether the last front's members differ by more than their noise, in words."""
    racing: str = ""
    """With racing: how each generation raced, and the runs it spent and saved, in words."""
    min_coverage_m2: float | None = None
    """The study's constraint, if any: maps knowing less are infeasible (with min_coverage_fraction: the bound
    it gave, from the default run's coverage)."""
    min_coverage_fraction: float | None = None
    """The constraint as a share of the default run's coverage, if the spec gave it so."""
    infeasible: int = 0
    """Members of the table's generation that broke the constraint."""
    verification: VerificationPublic | None = None
    """The newest finished verification of the recommended candidate (its runs left out), if any."""
    status: str = "finished"
    reason: str | None = None
    """Why a failed study stopped (its status `failed`), in one line."""
    runner_knows_truth: bool = True
    """Whether the study's runner reports ground truth at all (a command runner does not)."""

    def markdown(self) -> str:
        return render_markdown(self)


def _truth(record: EvaluationRecord | None) -> dict[str, float] | None:
    if record is None or not record.outcome.ground_truth:
        return None
    truth = record.outcome.ground_truth
    flat = {k: float(truth[k]) for k in TRUTH_COLUMNS if k in truth}
    aligned = (truth.get("source_map") or {}).get("aligned") or {}
    return flat | {key: float(aligned[field]) for key, field in SOURCE_COLUMNS.items() if field in aligned}


def converged_generation(records: list[GenerationRecord]) -> int | None:
    if not records or records[-1].fittest is None:
        return None
    final = records[-1].fittest
    generation = records[-1].generation
    for record in reversed(records):
        if record.fittest != final:
            break
        generation = record.generation
    return generation


def _strength(rho: float) -> str:
    magnitude = abs(rho)
    return (
        "barely"
        if magnitude < 0.2
        else "weakly"
        if magnitude < 0.4
        else "moderately"
        if magnitude < 0.6
        else "strongly"
    )


def verdicts(correlations: list[Correlation]) -> list[str]:
    """Plain words: does minimising each proxy give truer maps?"""
    lines = []
    for proxy in PROXIES:
        mine = [c for c in correlations if c.proxy == proxy and c.rho is not None]
        if not mine:
            continue
        parts = []
        for c in mine:
            label, good_sign = next((lbl, s) for key, (lbl, s) in TRUTHS.items() if lbl == c.truth)
            direction = "truer" if c.rho * good_sign > 0 else "worse"
            parts.append(f"{_strength(c.rho)} tracks {label} (ρ = {c.rho:+.2f}; lower {proxy} → {direction} maps)")
        lines.append(f"{proxy} " + "; ".join(parts) + ".")
    return lines


def _proxy(record: EvaluationRecord, proxy: str) -> float:
    """A proxy's value in one evaluation: the run's objectives (η comes from its local maps), else its map's."""
    value = (record.outcome.objectives or {}).get(proxy, record.outcome.metrics.get(proxy))
    return np.nan if value is None else float(value)


def proxy_correlations(records: list[EvaluationRecord]) -> tuple[list[Correlation], int]:
    rows = [r for r in records if r.evaluation.ok and r.outcome.ground_truth]
    result = []
    for proxy in PROXIES:
        x = np.array([_proxy(r, proxy) for r in rows], dtype=float)
        for key, (label, _) in TRUTHS.items():
            y = np.array([r.outcome.ground_truth.get(key, np.nan) for r in rows], dtype=float)
            ok = np.isfinite(x) & np.isfinite(y)
            rho = p = None
            if ok.sum() >= 3 and np.ptp(x[ok]) > 0 and np.ptp(y[ok]) > 0:
                statistic = spearmanr(x[ok], y[ok])
                rho, p = float(statistic.statistic), float(statistic.pvalue)
                rho = rho if math.isfinite(rho) else None
            result.append(Correlation(proxy=proxy, truth=label, rho=rho, p_value=p, n=int(ok.sum())))
    return result, len(rows)


HOW_BEST_IS_CHOSEN = {
    "dc": "the highest dominance count (it dominates the most members of the pool)",
    "dr": "dominated by no member of the pool (dominance rank 0)",
    "sf": "the lowest {objective}, the objective that generation optimised (switching fitness)",
    "nsga2": "on the first non-dominated front, with the largest crowding distance",
}
ATE_WORSE_FACTOR = 1.1
PRECISION_WORSE_BY = 0.02


def chosen_by(ranking: str, record: GenerationRecord | None, constrained: bool = False) -> str:
    if record is None:
        return ""
    rule = HOW_BEST_IS_CHOSEN[ranking].format(objective=record.current_objective or "objective")
    if constrained:
        rule += ", among the members that keep the study's constraint"
    return (
        f"Best: candidate #{record.best}, first in generation {record.generation}'s ranking: {rule}; ties go to "
        f"the older candidate. Worst: candidate #{record.worst}, the last member of that generation's pool with a "
        "successful evaluation."
    )


NOISE_Z = 2.0
"""Two means differ by more than their noise when they are further apart than 2 standard errors of the
difference (≈ 95 %)."""


def _std_of(record: EvaluationRecord | None) -> dict[str, float] | None:
    return record.outcome.metrics.get("objectives_std") if record is not None else None


def front_noise(
    last: GenerationRecord, records: dict[str, EvaluationRecord], repeats: int, objectives: list[str]
) -> str:
    """Do the last front's members differ by more than their noise? Pairs apart by more than NOISE_Z standard
    errors on at least one objective, in words."""
    if repeats < 2 or len(last.front) < 2:
        return ""
    stats = []
    for cid in last.front:
        member, std = last.member(cid), _std_of(_success_of(records, cid, last.generation))
        if member.objectives is None or std is None:
            return ""
        stats.append((member.objectives, std))
    pairs = list(itertools.combinations(stats, 2))
    apart = sum(
        any(abs(a[o] - b[o]) > NOISE_Z * math.sqrt((sa[o] ** 2 + sb[o] ** 2) / repeats) for o in objectives)
        for (a, sa), (b, sb) in pairs
    )
    if apart == 0:
        return (
            f"The {len(last.front)} members of the last front lie within each other's noise ({repeats} runs each): "
            "as far as the runs can tell, any of them is as good as the others. More repeats would separate them."
        )
    return (
        f"{apart} of the {len(pairs)} pairs of the last front's members differ by more than their noise on at least "
        f"one objective (means over {repeats} runs, {NOISE_Z:g} standard errors); the others are within it."
    )


def truth_warnings(table: list[ReportRow]) -> list[str]:
    """The recommended (best) set against the default on ground truth: worse in plain words, else nothing."""
    rows = {row.role: row for row in table}
    best, default = rows.get("best"), rows.get("default")
    if best is None or default is None or not best.ground_truth or not default.ground_truth:
        return []
    warnings = []
    ate_best, ate_default = best.ground_truth.get("ate_m"), default.ground_truth.get("ate_m")
    if ate_best is not None and ate_default is not None and ate_best > ATE_WORSE_FACTOR * ate_default:
        warnings.append(
            f"On one run each, the recommended parameters look worse than the defaults on ground truth: the "
            f"robot's estimated path is off by {ate_best * 100:.1f} cm (ATE) against the defaults' "
            f"{ate_default * 100:.1f} cm. One run proves nothing either way: verify them on held-out seeds."
        )
    p_best, p_default = best.ground_truth.get("occupied_precision"), default.ground_truth.get("occupied_precision")
    if p_best is not None and p_default is not None and p_best < p_default - PRECISION_WORSE_BY:
        warnings.append(
            f"On one run each, the recommended parameters draw walls less truly than the defaults: occupied "
            f"precision {p_best:.3f} against {p_default:.3f}."
        )
    return warnings


def build_report(store: StudyStore, study: str) -> Report:
    spec = store.spec(study)
    meta = store.meta(study)
    count = int(meta.get("generations_done", 0))
    generations = store.generations(study, count)
    records = store.records(study)
    table = []
    baseline = store.baseline(study)
    table.append(
        ReportRow(
            role="default",
            candidate=None,
            params=spec.parameter_space().defaults(),
            objectives=baseline.evaluation.objectives if baseline else None,
            ground_truth=_truth(baseline),
            objectives_std=_std_of(baseline),
        )
    )
    last = generations[-1] if generations else None
    if last is not None:
        for role, cid in (("best", last.best), ("worst", last.worst)):
            if cid is None:
                continue
            member = last.member(cid)
            record = _success_of(records, cid, last.generation)
            table.append(
                ReportRow(
                    role=role,
                    candidate=cid,
                    params=store.candidate(study, cid).params,
                    objectives=member.objectives,
                    ground_truth=_truth(record),
                    objectives_std=_std_of(record),
                )
            )
    best = next((row.candidate for row in table if row.role == "best"), None)
    verification = VerificationStore(store.redis).latest(study, best) if best is not None else None
    correlations, with_truth = proxy_correlations(list(records.values()))
    bounds = [c.min for c in store.state(study).config.constraints if c.measure == "coverage_m2"]
    min_coverage = bounds[0] if bounds else None  # the engine's own: min_coverage_fraction's resolved
    return Report(
        study=study,
        name=spec.name,
        setup=spec.setup,
        ranking=spec.ranking,
        strategy=spec.strategy,
        objectives=list(spec.objectives),
        generation=last.generation if last else None,
        converged_generation=converged_generation(generations),
        table=table,
        proxy_vs_truth=correlations,
        verdicts=verdicts(correlations),
        evaluations_with_truth=with_truth,
        chosen_by=chosen_by(spec.ranking, last, constrained=min_coverage is not None),
        warnings=[] if verification else truth_warnings(table),
        repeats=spec.repeats,
        front_noise=front_noise(last, records, spec.repeats, list(spec.objectives)) if last else "",
        racing=racing_summary(spec, generations),
        min_coverage_m2=min_coverage,
        min_coverage_fraction=spec.min_coverage_fraction,
        infeasible=last.infeasible if last else 0,
        verification=verification.model_copy(update={"runs": []}) if verification else None,
        status=meta["status"],
        reason=meta.get("reason"),
        runner_knows_truth=spec.runner.name in TRUTH_RUNNERS,
    )


def racing_summary(spec: StudyCreate, generations: list[GenerationRecord]) -> str:
    """What racing did, in words: its rule, and the runs the finished generations spent against max_runs each."""
    racing = spec.racing
    if racing is None:
        return ""
    raced = [g for g in generations if g.runs is not None]
    spent, saved = sum(g.runs or 0 for g in raced), sum(g.runs_saved for g in raced)
    eliminated = sum(g.eliminated for g in raced)
    combined = "mean" if spec.aggregate.how == "mean" else spec.aggregate.label()
    seeds = "the study's shared seeds, keeping its runs" if racing.elitist else "its generation's shared seeds"
    text = (
        f"Racing: every member ran {racing.min_runs} times on {seeds}, then only the members no "
        f"incumbent statistically dominated (paired t-tests at α = {racing.alpha:g}) ran on, up to {racing.max_runs}; "
        f"each member is ranked on the {combined} of its runs, the eliminated after the rest."
    )
    if raced:
        text += (
            f" Over {len(raced)} generation(s): {spent} runs spent, {eliminated} member(s) eliminated, "
            f"{saved} runs saved against {racing.max_runs} each ({saved / (spent + saved):.0%})."
        )
    return text


def constraint_lines(report: Report) -> list[str]:
    fraction = report.min_coverage_fraction
    if report.min_coverage_m2 is None:
        if fraction is None:
            return []
        return [
            "",
            f"Constraint not applied: min_coverage_fraction {fraction:g} is a share of the default run's coverage, "
            "and the default parameters' run failed (or measured no coverage), so the study ran unconstrained.",
        ]
    share = f" ({fraction:.0%} of the default run's coverage)" if fraction is not None else ""
    return [
        "",
        f"Constraint: a map must know at least {report.min_coverage_m2:.3g} m²{share}; {report.infeasible} member(s) "
        "of the table's generation did not and ranked after every feasible one.",
    ]


def _success_of(records: dict[str, EvaluationRecord], cid: int, generation: int) -> EvaluationRecord | None:
    """A candidate's successful evaluation: in `generation` if it ran there, else its first anywhere."""
    mine = [r for r in records.values() if r.evaluation.candidate == cid and r.evaluation.ok]
    here = [r for r in mine if r.evaluation.generation == generation]
    return (here or mine or [None])[0]


def _cell(value: float | int | None, name: str = "") -> str:
    if value is None:
        return "–"
    if name.startswith("eta") or name.startswith("occupied") or name == "free_iou":
        return f"{value:.4f}" if name.startswith("eta") else f"{value:.3f}"
    if name == "ate_m":
        return f"{value * 100:.1f} cm"
    return f"{value:.3g}" if isinstance(value, float) and not float(value).is_integer() else f"{value:g}"


def _objective_cell(row: ReportRow, name: str) -> str:
    """The objective, as mean ± standard deviation when the study repeats its runs."""
    value = _cell((row.objectives or {}).get(name), name)
    std = (row.objectives_std or {}).get(name)
    return value if std is None or value == "–" else f"{value} ± {_cell(std, name)}"


def _recommendation(report: Report, roles: dict[str, ReportRow]) -> list[str]:
    """What to put on the robot: the best set beside the default, how it was chosen, what convergence means,
    and any warning in plain words."""
    best, default = roles.get("best"), roles.get("default")
    if report.status == "failed":
        return [
            "",
            "## This study failed",
            "",
            f"This study failed: {(report.reason or 'it stopped early').rstrip('.')}. Nothing to recommend. Every "
            f"failed attempt and its reason: `GET /studies/{report.study}/failures`.",
        ]
    if best is None and report.generation is None:
        return ["", "No generation has finished yet: nothing to recommend."]
    if best is None:
        return ["", f"No candidate of generation {report.generation} succeeded: nothing to recommend."]
    lines = ["", "## Recommended parameters", "", *_verified(report), "", "| parameter | recommended | default |"]
    lines.append("|---|---|---|")
    for name, value in best.params.items():
        lines.append(f"| {name} | {_cell(value)} | {_cell(default.params.get(name) if default else None)} |")
    lines += [
        "",
        f"Put them on the robot with `mogaslam export {report.study}` (RTAB-Map's INI: `rtabmap -c FILE`), "
        "`--format ros-params` (ROS 2) or `--format launch-args` (ROS 1).",
        "",
        report.chosen_by,
    ]
    converged = report.converged_generation
    if converged is not None and converged == report.generation and converged > 0:
        lines += [
            "",
            f"Not converged: the fittest candidate changed in the last generation ({converged}); more generations "
            "may still improve it.",
        ]
    elif converged is not None:
        lines += [
            "",
            f"Converged in generation {converged}: from generation {converged} to the last, every generation's "
            "fittest candidate is the same one — found then, not beaten since.",
        ]
    if report.racing:
        lines += ["", report.racing]
    if report.repeats > 1:
        lines += [
            "",
            f"Each evaluation is the mean of {report.repeats} runs with their own seeds (objectives below: "
            "mean ± standard deviation). " + report.front_noise,
        ]
    for warning in report.warnings:
        lines += ["", f"**Warning:** {warning}"]
    return [
        *lines,
        "",
        f"## Generation {report.generation}: default, best and worst",
        "",
        (
            "Best and worst as the race ranked them (their runs combined), the default on one run"
            if report.racing
            else "One run each, as the search saw them (in setup 3 a noisy draw)"
        )
        + ": their difference is not the improvement — the verification above is.",
    ]


def _verified(report: Report) -> list[str]:
    """The verdict first, with its numbers; or, before any verification, that there is none."""
    verification = report.verification
    if verification is None:
        return [
            f"**Not verified.** Nothing below compares the recommendation with the defaults beyond single runs. "
            f"`mogaslam verify {report.study}` runs both on 20 held-out seeds (seeds no run of this study used) "
            "and says whether it is better, worse or not distinguishable from the defaults, with the numbers."
        ]
    return [
        f"**Verified** (verification {verification.id}: candidate #{verification.candidate} and the defaults on "
        f"{len(verification.seeds)} held-out seeds, paired, runner {verification.runner}):",
        "",
        *[f"- {world.headline}" for world in verification.verdicts],
    ]


STRATEGY_WORDS = {
    "random": ", children drawn at random (random search)",
    "tpe": ", children asked of Optuna's TPE sampler",
    "gp": ", children asked of Optuna's Gaussian-process sampler",
}
"""How the report's first line names a strategy other than the thesis's GA."""


def render_markdown(report: Report) -> str:
    roles = {row.role: row for row in report.table}
    columns = [r for r in ("default", "best", "worst") if r in roles]
    lines = [
        f"# {report.name}",
        "",
        f"Study `{report.study}`: thesis setup {report.setup}, ranking {report.ranking.upper()}"
        f"{STRATEGY_WORDS.get(report.strategy, '')}, objectives "
        f"{', '.join(report.objectives)}.",
    ]
    lines += _recommendation(report, roles)
    lines += constraint_lines(report)
    lines += ["", "| | " + " | ".join(c.capitalize() for c in columns) + " |", "|---" * (len(columns) + 1) + "|"]
    params = list(roles[columns[0]].params) if columns else []
    for name in params:
        lines.append(f"| {name} | " + " | ".join(_cell(roles[c].params.get(name)) for c in columns) + " |")
    symbols = {
        "n_c": "n_c (corners)",
        "n_e": "n_e (contours)",
        "eta": "η (occupied share of the local maps)",
        "eta_canvas": "η_canvas (occupied share of the saved map)",
    }
    for name in PROXIES:
        lines.append(f"| {symbols[name]} | " + " | ".join(_objective_cell(roles[c], name) for c in columns) + " |")
    if any(roles[c].ground_truth for c in columns):
        labels = {
            "ate_m": "ATE (truth)",
            "occupied_precision": "occupied precision (truth)",
            "occupied_recall": "occupied recall (truth)",
            "free_iou": "free-space IoU (truth)",
            "closures_accepted": "loop closures",
            "closures_wrong": "wrong loop closures",
        }
        if any(key in (roles[c].ground_truth or {}) for c in columns for key in SOURCE_COLUMNS):
            labels |= {
                "occupied_precision_vs_source": "your map: occupied precision (aligned)",
                "occupied_recall_vs_source": "your map: occupied recall (aligned)",
            }
        for key, label in labels.items():
            lines.append(
                f"| {label} | " + " | ".join(_cell((roles[c].ground_truth or {}).get(key), key) for c in columns) + " |"
            )
    lines += ["", "## Do the proxies track the truth?", ""]
    if not report.runner_knows_truth:
        lines.append("No ground truth: this study's runner reports none (only simulated runs know the truth).")
    elif report.evaluations_with_truth < 3:
        lines.append(
            f"Too few evaluations to tell: {report.evaluations_with_truth} succeeded with ground truth "
            "(a correlation needs at least 3)."
        )
    else:
        lines.append(
            f"Spearman correlation over all {report.evaluations_with_truth} evaluations of this study "
            "(a proxy that tracks the truth has ρ > 0 with ATE and ρ < 0 with occupied precision):"
        )
        lines += ["", "| proxy | vs ATE | vs occupied precision |", "|---|---|---|"]
        for proxy in PROXIES:
            cells = []
            for label in ("ATE", "occupied precision"):
                c = next(c for c in report.proxy_vs_truth if c.proxy == proxy and c.truth == label)
                cells.append("–" if c.rho is None else f"ρ = {c.rho:+.2f} (p = {c.p_value:.2g})")
            lines.append(f"| {proxy} | " + " | ".join(cells) + " |")
        lines += ["", *[f"- {v}" for v in report.verdicts]]
    if report.verification is not None:
        lines += ["", report.verification.markdown().rstrip()]
    return "\n".join(lines) + "\n"
