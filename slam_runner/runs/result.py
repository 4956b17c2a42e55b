"""A run's result, and the one function that builds it from any back-end's `BackendResult`."""

from __future__ import annotations

import math
import time
from typing import ClassVar

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict

from slam_runner.backends.base import BackendResult
from slam_runner.maps.codec import occupancy_from_zlib, pgm_from_zlib, zlib_from_map, zlib_from_pgm
from slam_runner.maps.files import map_yaml
from slam_runner.maps.grid import local_map_eta
from slam_runner.maps.metrics import MapMetrics, map_metrics
from slam_runner.maps.occupancy import OccupancyMap
from slam_runner.runs.request import RunRequest
from slam_runner.runs.setups import Mode
from slam_runner.truth.closures import ClosureRecord
from slam_runner.truth.groundtruth import (
    GroundTruth,
    absolute_trajectory_error,
    final_error,
    map_errors,
    source_agreement,
)
from slam_runner.world.model import World


class RunResult(BaseModel):
    """Everything one run produced: the thesis objectives, the map, the ground truth and the paths."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    MACHINE_FIELDS: ClassVar[frozenset[str]] = frozenset({"duration_s", "timings"})
    """What measures the machine rather than the run: left out wherever two runs' results are compared."""

    params: dict[str, float | int | bool]
    world: str
    mode: Mode
    odometry: str
    seed: int
    objectives: dict[str, float]
    metrics: MapMetrics
    ground_truth: GroundTruth
    map_pgm_zlib: str
    """The map_saver PGM, zlib-compressed and base64-encoded (a 400×400 map shrinks to a few kB)."""
    map_yaml: str
    estimated_path: list[tuple[float, float, float]]
    true_path: list[tuple[float, float, float]]
    closures: list[tuple[int, int]]
    """Accepted loop closures as (older node, newer node), by their positions on the path."""
    closure_records: list[ClosureRecord] = []
    """The same closures traced: how far off the truth, how far apart the places, the back-end's figures."""
    stats: dict[str, float | int | str]
    duration_s: float
    timings: dict[str, float] = {}
    """Where the wall time went (seconds by part, and per node along the run), where the back-end measures it: the
    machine's figures, like `duration_s`, never part of what the run's result is."""

    def pgm_bytes(self) -> bytes:
        return pgm_from_zlib(self.map_pgm_zlib)

    def occupancy(self) -> OccupancyMap:
        x, y, yaw = yaml.safe_load(self.map_yaml)["origin"]
        return occupancy_from_zlib(self.map_pgm_zlib, self.metrics.resolution_m, (float(x), float(y), float(yaw)))


def run_result(
    outcome: BackendResult,
    request: RunRequest,
    *,
    loaded: World,
    sim_time_s: float,
    stats: dict[str, float | int | str],
    timings: dict[str, float] | None = None,
) -> RunResult:
    """The result of the run `request` asked for: objectives and ground truth on the back-end's map (against
    `loaded`), and the run's `stats` (how it ended) beside the back-end's (what it did)."""
    saved_map = outcome.estimated_map
    metrics = map_metrics(saved_map)
    estimated, truth = outcome.estimated, outcome.truth
    ate, ate_aligned = absolute_trajectory_error(estimated, truth)
    ground_truth = GroundTruth(
        ate_m=ate,
        ate_aligned_m=ate_aligned,
        final_error_m=final_error(estimated, truth),
        **map_errors(outcome.estimated_map, outcome.reference_map, loaded),
        closures_accepted=outcome.closures_accepted,
        closures_rejected=outcome.closures_rejected,
        closures_wrong=sum(c.wrong for c in outcome.closures),
        exploration_time_s=sim_time_s,
        source_map=source_agreement(outcome.estimated_map, loaded, estimated, truth),
    )
    kinds = [c.kind for c in outcome.closures]
    return RunResult(
        params=request.params,
        world=request.world,
        mode=request.mode,
        odometry=request.odometry,
        seed=request.seed,
        objectives={**metrics.objectives(), "eta": local_map_eta(outcome.local_grids)},
        metrics=metrics,
        ground_truth=ground_truth,
        map_pgm_zlib=zlib_from_pgm(outcome.map_file) if outcome.map_file is not None else zlib_from_map(saved_map),
        map_yaml=map_yaml(saved_map, "map.pgm"),
        estimated_path=_path(estimated),
        true_path=_path(truth),
        closures=_on_path(outcome),
        closure_records=_records(outcome),
        stats={
            **stats,
            **outcome.stats,
            "global_accepted": kinds.count("global"),
            "proximity_accepted": kinds.count("proximity"),
        },
        duration_s=time.perf_counter() - request.started,
        timings=timings or {},
    )


def _path(poses: np.ndarray) -> list[tuple[float, float, float]]:
    return [tuple(map(float, p)) for p in poses]


def _on_path(outcome: BackendResult) -> list[tuple[int, int]]:
    """The closures between nodes still on the path, as (older, newer) positions on it."""
    index = {node: k for k, node in enumerate(outcome.node_ids)}
    return [(index[c.older], index[c.newer]) for c in outcome.closures if c.older in index and c.newer in index]


def _records(outcome: BackendResult) -> list[ClosureRecord]:
    """The closures between nodes still on the path, traced (truth.closures.ClosureRecord)."""
    index = {node: k for k, node in enumerate(outcome.node_ids)}
    records = []
    for c in outcome.closures:
        if c.older in index and c.newer in index:
            older, newer = index[c.older], index[c.newer]
            apart = float(np.hypot(*(outcome.truth[older, :2] - outcome.truth[newer, :2])))
            judged = c.judgement
            record = ClosureRecord(
                older=older, newer=newer, kind=c.kind, wrong=c.wrong,
                error_m=judged.error_m if judged else math.nan,
                error_deg=math.degrees(judged.error_rad) if judged else math.nan,
                offset_m=judged.offset_xy if judged else (math.nan, math.nan),
                apart_m=apart, evidence=c.evidence,
            )  # fmt: skip
            records.append(record)
    return records
