"""Validation runs (the thesis's QBot2 step, Table 23): a generation's default, best and worst candidates run again,
`repeats` times each, on another runner or world (by default the QBot2 room with real-Kobuki odometry)."""

from __future__ import annotations

import statistics
import time
import uuid
from typing import Literal

import redis
from pydantic import BaseModel, ConfigDict, Field

from api.baseline import BASELINE_CANDIDATE
from api.comparison import UnpairedComparison, compare_unpaired
from api.dispatch import Dispatcher
from api.schemas import StudyCreate
from api.store import EvaluationRecord, InFlight, StudyStore
from ga import EvaluationRequest, evaluation_seed
from ga.numbers import JsonInt, json_int
from worker import keys
from worker.protocol import RunnerChoice, SimulatorOptions

Role = Literal["default", "best", "worst"]
VALIDATION_STREAM = 0x76616C  # keeps validation seeds apart from the study's own


class ValidationCreate(BaseModel):
    """Run the default, best and worst candidates again somewhere else (the thesis's Table 23)."""

    model_config = ConfigDict(extra="forbid", frozen=True, use_attribute_docstrings=True)

    runner: RunnerChoice = RunnerChoice(simulator=SimulatorOptions(world="qbot2_room", odometry="kobuki"))
    """Where to run them (default: the simulator in qbot2_room with Kobuki odometry, as the thesis's QBot2)."""
    repeats: JsonInt = Field(default=3, ge=1, le=20, examples=[3])
    """Runs per candidate: the table shows mean ± standard deviation over them."""
    generation: json_int(ge=0) | None = Field(  # type: ignore[valid-type]
        default=None, description="whose best and worst (default: the last)"
    )


class ValidationRun(BaseModel):
    role: Role
    candidate: int
    repeat: int
    objectives: dict[str, float] | None
    error: str | None
    ground_truth: dict[str, float] | None


class ValidationRow(BaseModel):
    role: Role
    candidate: int
    params: dict[str, float | int]
    mean: dict[str, float]
    std: dict[str, float]
    runs: int
    failed: int


class ValidationPublic(BaseModel):
    id: str
    study: str
    status: Literal["running", "finished"]
    generation: int
    spec: ValidationCreate
    rows: list[ValidationRow]
    runs: list[ValidationRun]
    best_vs_default: list[UnpairedComparison] = []
    """Per measure: is the best's difference from the defaults more than the runs' noise (Welch, α = 0.05)?"""

    def markdown(self) -> str:
        cols = [r.role for r in self.rows]
        by_role = {r.role: r for r in self.rows}
        where = self.spec.runner.name
        if where == "simulator":
            where += f" ({self.spec.runner.simulator.world_name}, {self.spec.runner.simulator.odometry} odometry)"
        lines = [
            f"## Validation {self.id} of generation {self.generation} on {where}",
            "",
            f"{self.spec.repeats} run(s) each; mean ± standard deviation over the repeats.",
            "",
            "| | " + " | ".join(c.capitalize() for c in cols) + " |",
            "|---" * (len(cols) + 1) + "|",
        ]
        for name in self.rows[0].params if self.rows else []:
            lines.append(f"| {name} | " + " | ".join(f"{by_role[c].params[name]:.3g}" for c in cols) + " |")
        metrics = sorted({k for r in self.rows for k in r.mean})
        for name in metrics:
            cells = []
            for c in cols:
                row = by_role[c]
                cells.append("–" if name not in row.mean else f"{row.mean[name]:.4g} ± {row.std[name]:.2g}")
            lines.append(f"| {name} | " + " | ".join(cells) + " |")
        if self.best_vs_default:
            lines += ["", "Best against default — is the difference more than the noise of the repeats?", ""]
            lines += [f"- {c.sentence('best', 'default')}" for c in self.best_vs_default]
        failed = sum(r.failed for r in self.rows)
        if failed:
            lines += ["", f"**{failed} run(s) failed** (their reasons: `runs` in this validation's JSON)."]
        return "\n".join(lines) + "\n"


class ValidationStore:
    def __init__(self, connection: redis.Redis) -> None:
        self.redis = connection
        self.studies = StudyStore(connection)

    def create(self, study: str, spec: ValidationCreate, generation: int, candidates: dict[Role, int]) -> str:
        vid = uuid.uuid4().hex[:8]
        record = {
            "spec": spec.model_dump(mode="json"),
            "generation": generation,
            "candidates": candidates,
            "status": "running",
            "created_at": time.time(),
        }
        with self.redis.pipeline() as pipe:
            pipe.hset(keys.study_validations(study), vid, ValidationMeta.model_validate(record).model_dump_json())
            pipe.sadd(keys.VALIDATIONS_RUNNING, f"{study}/{vid}")
            keys.wake(pipe)  # its runs are enqueued now, not at the controller's next interval
            pipe.execute()
        return vid

    def meta(self, study: str, vid: str) -> ValidationMeta | None:
        raw = self.redis.hget(keys.study_validations(study), vid)
        return ValidationMeta.model_validate_json(raw) if raw else None

    def ids(self, study: str) -> list[str]:
        return sorted(k.decode() for k in self.redis.hkeys(keys.study_validations(study)))

    def requests(self, study: str, vid: str) -> dict[str, tuple[Role, EvaluationRequest]]:
        """job id → (role, request) for every run the validation asks for."""
        meta = self.meta(study, vid)
        assert meta is not None
        spec = self.studies.spec(study)
        out: dict[str, tuple[Role, EvaluationRequest]] = {}
        for role, cid in meta.candidates.items():
            params = (
                spec.parameter_space().defaults()
                if cid == BASELINE_CANDIDATE
                else self.studies.candidate(study, cid).params
            )
            for repeat in range(meta.spec.repeats):
                seed = evaluation_seed(spec.seed + VALIDATION_STREAM, meta.generation, (cid + 1) * 1000 + repeat)
                request = EvaluationRequest(
                    candidate=cid, generation=meta.generation, attempt=repeat, seed=seed, params=params
                )
                out.setdefault(f"{study}-v{vid}-{request.key}", (role, request))
        return out

    def public(self, study: str, vid: str) -> ValidationPublic | None:
        meta = self.meta(study, vid)
        if meta is None:
            return None
        results = {
            k.decode(): EvaluationRecord.model_validate_json(v)
            for k, v in self.redis.hgetall(keys.study_validation_results(study, vid)).items()
        }
        runs, rows = [], []
        by_role: dict[Role, dict[str, list[float]]] = {}  # each role's successful runs' values, per measure
        requests = self.requests(study, vid)
        for role, cid in meta.candidates.items():
            mine = [(j, r) for j, (ro, r) in requests.items() if r.candidate == cid]
            done = [results[j] for j, _ in mine if j in results]
            for record in done:
                gt = record.outcome.ground_truth
                runs.append(
                    ValidationRun(
                        role=role,
                        candidate=cid,
                        repeat=record.evaluation.attempt,
                        objectives=record.evaluation.objectives,
                        error=record.evaluation.error,
                        ground_truth={k: float(v) for k, v in gt.items() if isinstance(v, int | float)} or None,
                    )
                )
            values = by_role[role] = {}
            for record in done:
                if record.evaluation.ok:
                    for k, v in (record.evaluation.objectives or {}).items():
                        values.setdefault(k, []).append(v)
                    for k in ("ate_m", "occupied_precision"):
                        if k in record.outcome.ground_truth:
                            values.setdefault(k, []).append(float(record.outcome.ground_truth[k]))
            params = mine[0][1].params if mine else {}
            rows.append(
                ValidationRow(
                    role=role,
                    candidate=cid,
                    params=params,
                    mean={k: statistics.fmean(v) for k, v in values.items()},
                    std={k: statistics.pstdev(v) if len(v) > 1 else 0.0 for k, v in values.items()},
                    runs=sum(r.evaluation.ok for r in done),
                    failed=sum(not r.evaluation.ok for r in done),
                )
            )
        return ValidationPublic(
            id=vid,
            study=study,
            status=meta.status,
            generation=meta.generation,
            spec=meta.spec,
            rows=rows,
            runs=runs,
            best_vs_default=_best_vs_default(by_role.get("best", {}), by_role.get("default", {})),
        )


def _best_vs_default(best: dict[str, list[float]], default: dict[str, list[float]]) -> list[UnpairedComparison]:
    """Each measure both roles' successful runs have (the values the table's means are of), compared."""
    return [compare_unpaired(name, best[name], default[name]) for name in best if name in default]


class ValidationMeta(BaseModel):
    spec: ValidationCreate
    generation: int
    candidates: dict[Role, int]
    status: Literal["running", "finished"]
    created_at: float


def drive(controller: Dispatcher, connection: redis.Redis) -> None:
    """One pass over the running validations: collect outcomes, enqueue what is missing, finish when done."""
    store = ValidationStore(connection)
    for member in connection.smembers(keys.VALIDATIONS_RUNNING):
        study, vid = member.decode().split("/")
        if not controller.hold_lease(f"validation:{study}:{vid}"):
            continue
        meta = store.meta(study, vid)
        if meta is None:
            connection.srem(keys.VALIDATIONS_RUNNING, member)
            continue
        spec: StudyCreate = store.studies.spec(study)
        run_spec = spec.model_copy(update={"runner": meta.spec.runner, "setup": 3, "name": f"{spec.name} validation"})
        requests = store.requests(study, vid)
        results_key, inflight_key = (
            keys.study_validation_results(study, vid),
            keys.study_validation_inflight(study, vid),
        )
        results = {k.decode() for k in connection.hkeys(results_key)}
        inflight = {k.decode(): InFlight.model_validate_json(v) for k, v in connection.hgetall(inflight_key).items()}
        collected = controller.collect(f"validation:{vid}", meta.spec.runner.name, inflight)
        by_request = {e.request.key: j for j, e in inflight.items()}
        recorded = {by_request[k]: r for k, r in collected.records.items() if k in by_request}
        fresh = {j: r for j, (_, r) in requests.items() if j not in results and j not in inflight}
        with connection.pipeline() as pipe:
            if recorded:
                pipe.hset(results_key, mapping={j: r.model_dump_json() for j, r in recorded.items()})
                pipe.hdel(inflight_key, *recorded)
            if fresh:
                pipe.hset(inflight_key, mapping={j: r.model_dump_json() for j, r in fresh.items()})
            if len(results) + len(recorded) >= len(requests):
                finished = meta.model_copy(update={"status": "finished"})
                pipe.hset(keys.study_validations(study), vid, finished.model_dump_json())
                pipe.srem(keys.VALIDATIONS_RUNNING, member)
            pipe.execute()
        reconcile = {j: inflight[j] for j in collected.missing}
        entries = {**{j: InFlight(request=r) for j, r in fresh.items()}, **reconcile}
        controller.enqueue(study, run_spec, entries, maybe_enqueued=set(reconcile))
        controller.discard(list(recorded), collected)
